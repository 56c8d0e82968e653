//! Exact areas by vertical slabs (a trapezoidal decomposition).
//!
//! The edges of the candidate cycle and of the exact region are cut at the
//! x coordinates of every vertex and of every point where two edges meet
//! (exact rational intersection points). Inside one open slab no two edges
//! cross, so the edges spanning it are ordered by height, and between two
//! consecutive edges both winding numbers are constant: the winding number
//! of the candidate, w_C, and that of the exact region, w_E (0 or 1, the
//! exact region being convex and counter-clockwise). Each such trapezoid has
//! an exact rational area. Summing them gives, exactly and for any candidate
//! (non-convex, self-intersecting, clockwise):
//!
//! * the area of the candidate region {w_C != 0},
//! * the area of its intersection with the exact region,
//! * the area of the symmetric difference {w_C != 0} xor {w_E != 0}.
//!
//! The trapezoids of the exact region outside the candidate region are the
//! starting pieces of the Hausdorff subdivision ([`super::hausdorff`]).
//! Predicates: `orient2d` (through the segment test); constructions: line
//! intersections and points on edges at a given x, all exact.

use super::geom::{rat, segments_meet, P2};
use crate::kernel::constructions::line_intersection;
use crate::kernel::Rational;
use num_traits::Zero;

/// Chart areas of the regions.
#[derive(Debug, Clone)]
pub(crate) struct Areas {
    /// Area of {w_C != 0}.
    pub candidate: Rational,
    /// Area of {w_C != 0} and {w_E != 0}.
    pub intersection: Rational,
    /// Area of the symmetric difference.
    pub sym_diff: Rational,
}

/// A convex piece of the exact region outside the candidate region: a
/// trapezoid with vertical sides (four corners, two may coincide) or a
/// segment (two corners), with candidate edges that bound it.
#[derive(Debug, Clone)]
pub(crate) struct Piece {
    pub corners: Vec<P2>,
    pub hints: Vec<usize>,
}

struct Edge<'a> {
    a: &'a P2,
    b: &'a P2,
    candidate: bool,
    index: usize,
}

impl Edge<'_> {
    fn y_at(&self, x: &Rational) -> Rational {
        let (a, b) = (self.a, self.b);
        &a.y + (&b.y - &a.y) * (x - &a.x) / (&b.x - &a.x)
    }
    fn spans(&self, x0: &Rational, x1: &Rational) -> bool {
        let (lo, hi) = if self.a.x < self.b.x {
            (&self.a.x, &self.b.x)
        } else {
            (&self.b.x, &self.a.x)
        };
        lo <= x0 && hi >= x1
    }
    fn dir(&self) -> i64 {
        if self.a.x < self.b.x {
            1
        } else {
            -1
        }
    }
}

fn cycle_edges(pts: &[P2], candidate: bool, min_len: usize) -> Vec<Edge<'_>> {
    let n = pts.len();
    if n < min_len {
        return vec![];
    }
    (0..n)
        .map(|i| Edge {
            a: &pts[i],
            b: &pts[(i + 1) % n],
            candidate,
            index: i,
        })
        .collect()
}

/// Decomposes the plane by the candidate cycle and the exact region (a
/// canonical convex region: a polygon contributes its edges, a segment or a
/// point has no area). With `pieces`, also returns the trapezoids of
/// {w_E != 0, w_C == 0} with positive area.
pub(crate) fn decompose(candidate: &[P2], exact: &[P2], pieces: bool) -> (Areas, Vec<Piece>) {
    let mut edges = cycle_edges(candidate, true, 2);
    edges.extend(cycle_edges(exact, false, 3));
    edges.retain(|e| e.a.x != e.b.x);
    let mut xs: Vec<Rational> = candidate.iter().chain(exact).map(|p| p.x.clone()).collect();
    for i in 0..edges.len() {
        for j in i + 1..edges.len() {
            let (e, f) = (&edges[i], &edges[j]);
            if !(e.candidate || f.candidate) {
                continue; // edges of a convex polygon meet only at its vertices
            }
            if segments_meet(e.a, e.b, f.a, f.b) {
                if let Some(x) = line_intersection(e.a, e.b, f.a, f.b) {
                    xs.push(x.x);
                }
            }
        }
    }
    xs.sort();
    xs.dedup();
    let half = Rational::new(1.into(), 2.into());
    let mut areas = Areas {
        candidate: rat(0),
        intersection: rat(0),
        sym_diff: rat(0),
    };
    let mut out = Vec::new();
    for k in 0..xs.len().saturating_sub(1) {
        let (x0, x1) = (&xs[k], &xs[k + 1]);
        let mut active: Vec<(Rational, Rational, &Edge<'_>)> = edges
            .iter()
            .filter(|e| e.spans(x0, x1))
            .map(|e| (e.y_at(x0), e.y_at(x1), e))
            .collect();
        // No two edges cross inside the slab, so the order by the height at
        // the middle is the order everywhere in it (ties: the same line).
        active.sort_by(|p, q| {
            (&p.0 + &p.1)
                .cmp(&(&q.0 + &q.1))
                .then_with(|| p.0.cmp(&q.0))
        });
        let width = x1 - x0;
        let (mut wc, mut we) = (0i64, 0i64);
        for m in 0..active.len().saturating_sub(1) {
            let e = active[m].2;
            if e.candidate {
                wc += e.dir();
            } else {
                we += e.dir();
            }
            let (lo, hi) = (&active[m], &active[m + 1]);
            let h = (&hi.0 - &lo.0) + (&hi.1 - &lo.1);
            if h.is_zero() {
                continue;
            }
            let area = &width * &h * &half;
            let (in_c, in_e) = (wc != 0, we != 0);
            if in_c {
                areas.candidate += &area;
            }
            if in_c && in_e {
                areas.intersection += &area;
            }
            if in_c != in_e {
                areas.sym_diff += &area;
            }
            if pieces && in_e && !in_c {
                let hints = [lo.2, hi.2]
                    .iter()
                    .filter(|e| e.candidate)
                    .map(|e| e.index)
                    .collect();
                out.push(Piece {
                    corners: vec![
                        P2::new(x0.clone(), lo.0.clone()),
                        P2::new(x1.clone(), lo.1.clone()),
                        P2::new(x1.clone(), hi.1.clone()),
                        P2::new(x0.clone(), hi.0.clone()),
                    ],
                    hints,
                });
            }
        }
    }
    (areas, out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::oracle::geom::twice_area;

    fn p(x: i64, y: i64) -> P2 {
        P2::new(rat(x), rat(y))
    }

    /// Sutherland-Hodgman clipping of any cycle by a counter-clockwise convex
    /// polygon, without any simplification: the winding-number integral over
    /// the clipper is preserved, so for a simple subject the signed area of
    /// the result is plus or minus the intersection area.
    fn clip_by_convex(subject: &[P2], clipper: &[P2]) -> Vec<P2> {
        use crate::kernel::{orient2d, Sign};
        let mut cur = subject.to_vec();
        for i in 0..clipper.len() {
            let (a, b) = (&clipper[i], &clipper[(i + 1) % clipper.len()]);
            let n = cur.len();
            let mut next = Vec::new();
            for k in 0..n {
                let (c, d) = (&cur[k], &cur[(k + 1) % n]);
                let (sc, sd) = (orient2d(a, b, c), orient2d(a, b, d));
                if sc != Sign::Negative {
                    next.push(c.clone());
                }
                if sc.times(sd) == Sign::Negative {
                    next.push(line_intersection(c, d, a, b).unwrap());
                }
            }
            cur = next;
        }
        cur
    }

    #[test]
    fn shifted_square() {
        let e = [p(0, 0), p(8, 0), p(8, 8), p(0, 8)];
        let c = [p(1, 0), p(9, 0), p(9, 8), p(1, 8)];
        let (a, pieces) = decompose(&c, &e, true);
        assert_eq!(a.candidate, rat(64));
        assert_eq!(a.intersection, rat(56));
        assert_eq!(a.sym_diff, rat(16));
        assert_eq!(pieces.len(), 1);
    }

    #[test]
    fn bow_tie_and_clockwise() {
        let e = [p(0, 0), p(4, 0), p(4, 4), p(0, 4)];
        // vertices 2 and 3 swapped: two triangles meeting at (2, 2)
        let c = [p(0, 0), p(4, 0), p(0, 4), p(4, 4)];
        let (a, _) = decompose(&c, &e, false);
        assert_eq!(a.candidate, rat(8));
        assert_eq!(a.intersection, rat(8));
        assert_eq!(a.sym_diff, rat(8));
        let mut cw = e.to_vec();
        cw.reverse();
        let (a, _) = decompose(&cw, &e, false);
        assert_eq!((a.candidate, a.sym_diff), (rat(16), rat(0)));
    }

    #[test]
    fn agrees_with_sutherland_hodgman_on_simple_candidates() {
        let e = [p(0, 0), p(10, 0), p(13, 6), p(4, 11), p(-2, 5)];
        let cands: Vec<Vec<P2>> = vec![
            vec![p(-3, -1), p(7, 2), p(2, 3), p(11, 9), p(1, 14)], // non-convex
            vec![p(1, 1), p(20, 2), p(5, 4)],
            vec![p(5, 5), p(4, 12), p(14, 5)], // clockwise
            vec![p(-5, -5), p(30, -5), p(30, 30), p(-5, 30)],
        ];
        for c in cands {
            let (a, _) = decompose(&c, &e, false);
            let inter = twice_area(&clip_by_convex(&c, &e)).abs_sub_zero() / rat(2);
            let ca = twice_area(&c).abs_sub_zero() / rat(2);
            let ea = twice_area(&e) / rat(2);
            assert_eq!(a.intersection, inter, "{c:?}");
            assert_eq!(a.candidate, ca);
            assert_eq!(a.sym_diff, ca + ea - rat(2) * inter);
        }
    }

    trait AbsZ {
        fn abs_sub_zero(self) -> Self;
    }
    impl AbsZ for Rational {
        fn abs_sub_zero(self) -> Self {
            num_traits::Signed::abs(&self)
        }
    }
}
