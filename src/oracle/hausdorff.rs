//! Directed Hausdorff distances between the candidate region C (its trace
//! together with the points of nonzero winding number) and the exact region
//! E (a closed convex polygon, segment or point), in the Euclidean metric of
//! the receiver plane. All distances are exact squared rationals.
//!
//! * C -> E: `max over c in C of d(c, E)`. The distance to a convex set is a
//!   convex function and C lies in the convex hull of its vertices, so the
//!   maximum is attained at a vertex of C: the maximum over C's vertices of
//!   the exact distance to E is the exact value.
//! * E -> C when C is convex (a simple convex loop, or a degenerate one):
//!   by the same argument, the maximum over E's vertices. Exact.
//! * E -> C otherwise: branch and bound. E minus C is covered by the
//!   trapezoids of the slab decomposition ([`super::slabs`]) in which the
//!   winding number of C is zero (or, for a segment E, by its pieces between
//!   crossings with C). For a convex piece T and any edge s of C,
//!   `d(x, C) <= d(x, s)` and `d(., s)` is convex, so
//!   `max over T of d(., C) <= min over s of max over the corners of T of d(corner, s)`:
//!   a certified upper bound. Every corner is a point of E, so its exact
//!   distance to C is a certified lower bound. The piece with the largest
//!   upper bound is split in four (a segment in two) until that bound is at
//!   most the best lower bound (the value is then exact), or within a
//!   relative 10^-6 of it (on squares), or the split budget is spent. The
//!   result is an interval `[lower, upper]` containing the true value.

use super::geom::{in_candidate, mid, on_segment, segments_meet, winding, Metric, P2};
use super::slabs::{decompose, Piece};
use crate::kernel::constructions::line_intersection;
use crate::kernel::{orient2d, Rational, Sign};
use crate::model::polygon::contains;
use num_traits::Zero;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// How a directed distance was obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HausdorffMethod {
    /// Exact: the maximum over the vertices of the first region of the exact
    /// distance to the second, which is convex.
    Vertices,
    /// Certified interval from the subdivision of the exact region minus the
    /// candidate region (exact when its bounds are equal).
    Subdivision {
        /// Number of pieces split.
        splits: usize,
        /// True when the split budget ran out before the bounds met.
        budget_exhausted: bool,
    },
    /// One region is empty and the other a segment or a point: by
    /// convention the distance is 0+ (reported as 0): within every positive
    /// tolerance, beyond a zero one (docs/oracle.md, section 4.6).
    EmptyRegion,
}

/// A directed distance: exact squared bounds `lower <= d^2 <= upper`.
#[derive(Debug, Clone)]
pub(crate) struct Directed {
    pub lower: Rational,
    pub upper: Rational,
    pub method: HausdorffMethod,
}

fn exact_value(v: Rational, method: HausdorffMethod) -> Directed {
    Directed {
        lower: v.clone(),
        upper: v,
        method,
    }
}

/// Squared distance from `p` to the exact region (canonical convex, not empty).
pub(crate) fn d2_exact(m: &Metric, e: &[P2], p: &P2) -> Rational {
    match e.len() {
        0 => Rational::zero(),
        1 => m.dist2(&e[0], p),
        2 => m.seg_dist2(p, &e[0], &e[1]),
        n => {
            if contains(e, p) {
                return Rational::zero();
            }
            (0..n)
                .map(|i| m.seg_dist2(p, &e[i], &e[(i + 1) % n]))
                .min()
                .unwrap_or_else(Rational::zero)
        }
    }
}

/// Squared distance from `p` to the candidate region (not empty), with the
/// nearest edge when `p` is not inside.
pub(crate) fn d2_candidate(m: &Metric, c: &[P2], p: &P2) -> (Rational, Option<usize>) {
    let n = c.len();
    if n == 1 {
        return (m.dist2(&c[0], p), None);
    }
    if n >= 3 && winding(c, p) != 0 {
        return (Rational::zero(), None);
    }
    let mut best: Option<(Rational, usize)> = None;
    for i in 0..n {
        let d = m.seg_dist2(p, &c[i], &c[(i + 1) % n]);
        if best.as_ref().is_none_or(|(b, _)| &d < b) {
            best = Some((d, i));
        }
    }
    match best {
        Some((d, i)) => (d, Some(i)),
        None => (Rational::zero(), None),
    }
}

/// C -> E, both non-empty: exact.
pub(crate) fn candidate_to_exact(m: &Metric, c: &[P2], e: &[P2]) -> Directed {
    let v = c
        .iter()
        .map(|p| d2_exact(m, e, p))
        .max()
        .unwrap_or_else(Rational::zero);
    exact_value(v, HausdorffMethod::Vertices)
}

struct Item {
    ub: Rational,
    piece: Piece,
}

impl PartialEq for Item {
    fn eq(&self, o: &Self) -> bool {
        self.ub == o.ub
    }
}
impl Eq for Item {}
impl PartialOrd for Item {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Item {
    fn cmp(&self, o: &Self) -> Ordering {
        self.ub.cmp(&o.ub)
    }
}

/// Evaluates a piece: the largest exact corner distance and the upper bound.
fn evaluate(m: &Metric, c: &[P2], piece: &mut Piece) -> (Rational, Rational) {
    let mut lower = Rational::zero();
    for p in &piece.corners {
        let (d, edge) = d2_candidate(m, c, p);
        if let Some(i) = edge {
            if !piece.hints.contains(&i) {
                piece.hints.push(i);
            }
        }
        if d > lower {
            lower = d;
        }
    }
    let n = c.len();
    let all: Vec<usize>;
    let edges: &[usize] = if piece.hints.is_empty() {
        all = (0..n).collect();
        &all
    } else {
        &piece.hints
    };
    let ub = edges
        .iter()
        .map(|&i| {
            let (a, b) = (&c[i], &c[(i + 1) % n]);
            piece
                .corners
                .iter()
                .map(|p| m.seg_dist2(p, a, b))
                .max()
                .unwrap_or_else(Rational::zero)
        })
        .min()
        .unwrap_or_else(Rational::zero);
    (lower, ub)
}

fn split(piece: &Piece) -> Vec<Piece> {
    let k = &piece.corners;
    let child = |corners: Vec<P2>| Piece {
        corners,
        hints: piece.hints.clone(),
    };
    if k.len() == 4 {
        let (m01, m12, m23, m30) = (
            mid(&k[0], &k[1]),
            mid(&k[1], &k[2]),
            mid(&k[2], &k[3]),
            mid(&k[3], &k[0]),
        );
        let ctr = mid(&m01, &m23);
        vec![
            child(vec![k[0].clone(), m01.clone(), ctr.clone(), m30.clone()]),
            child(vec![m01, k[1].clone(), m12.clone(), ctr.clone()]),
            child(vec![ctr.clone(), m12, k[2].clone(), m23.clone()]),
            child(vec![m30, ctr, m23, k[3].clone()]),
        ]
    } else if k.len() == 2 {
        let m = mid(&k[0], &k[1]);
        vec![
            child(vec![k[0].clone(), m.clone()]),
            child(vec![m, k[1].clone()]),
        ]
    } else {
        vec![]
    }
}

/// The pieces of a segment E outside C: E cut at its crossings with C's edges.
fn segment_pieces(c: &[P2], e0: &P2, e1: &P2) -> Vec<Piece> {
    let n = c.len();
    let mut pts = vec![e0.clone(), e1.clone()];
    for i in 0..n {
        let (a, b) = (&c[i], &c[(i + 1) % n]);
        if !segments_meet(e0, e1, a, b) {
            continue;
        }
        if orient2d(e0, e1, a) == Sign::Zero && orient2d(e0, e1, b) == Sign::Zero {
            pts.extend(
                [a, b]
                    .into_iter()
                    .filter(|q| on_segment(e0, e1, q))
                    .cloned(),
            );
        } else if let Some(x) = line_intersection(e0, e1, a, b) {
            pts.push(x);
        }
    }
    let dir = e1.sub(e0);
    pts.sort_by_cached_key(|p| dir.dot(&p.sub(e0)));
    pts.dedup();
    pts.windows(2)
        .filter(|w| !in_candidate(c, &mid(&w[0], &w[1])))
        .map(|w| Piece {
            corners: w.to_vec(),
            hints: vec![],
        })
        .collect()
}

/// E -> C, both non-empty.
pub(crate) fn exact_to_candidate(
    m: &Metric,
    c: &[P2],
    candidate_convex: bool,
    e: &[P2],
    budget: usize,
) -> Directed {
    let mut lower = e
        .iter()
        .map(|p| d2_candidate(m, c, p).0)
        .max()
        .unwrap_or_else(Rational::zero);
    if candidate_convex || e.len() == 1 || c.len() <= 2 {
        return exact_value(lower, HausdorffMethod::Vertices);
    }
    let pieces = if e.len() == 2 {
        segment_pieces(c, &e[0], &e[1])
    } else {
        decompose(c, e, true).1
    };
    let mut heap = BinaryHeap::new();
    let push = |mut piece: Piece, lower: &mut Rational, heap: &mut BinaryHeap<Item>| {
        let (lo, ub) = evaluate(m, c, &mut piece);
        if lo > *lower {
            *lower = lo;
        }
        heap.push(Item { ub, piece });
    };
    for piece in pieces {
        push(piece, &mut lower, &mut heap);
    }
    let million = Rational::from_integer(1_000_000.into());
    let mut splits = 0;
    loop {
        let Some(top) = heap.pop() else {
            let method = HausdorffMethod::Subdivision {
                splits,
                budget_exhausted: false,
            };
            return exact_value(lower, method);
        };
        if top.ub <= lower {
            let method = HausdorffMethod::Subdivision {
                splits,
                budget_exhausted: false,
            };
            return exact_value(lower, method);
        }
        let close = (&top.ub - &lower) * &million <= top.ub;
        if close || splits >= budget {
            return Directed {
                lower,
                upper: top.ub,
                method: HausdorffMethod::Subdivision {
                    splits,
                    budget_exhausted: !close,
                },
            };
        }
        splits += 1;
        for child in split(&top.piece) {
            push(child, &mut lower, &mut heap);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::constructions::{Chart, Plane};
    use crate::kernel::Point3;
    use crate::oracle::geom::rat;

    fn p(x: i64, y: i64) -> P2 {
        P2::new(rat(x), rat(y))
    }

    fn floor_metric() -> Metric {
        let o = Point3::new(rat(0), rat(0), rat(0));
        let plane = Plane::through(
            &o,
            &Point3::new(rat(1), rat(0), rat(0)),
            &Point3::new(rat(0), rat(1), rat(0)),
        );
        Metric::of(&Chart::new(plane).unwrap())
    }

    #[test]
    fn notch_is_found_by_subdivision() {
        // E: the square [0,8]^2; C: the square with a rectangular notch
        // [3,5] x [4,8] cut from the top. The farthest point of E from C is
        // (4, 8), at distance 1 (to the notch's walls x = 3 and x = 5), and
        // also (4, y) for y in [5, 8]: a ridge, yet the bound is exact since
        // the corners on the ridge realise it.
        let m = floor_metric();
        let e = [p(0, 0), p(8, 0), p(8, 8), p(0, 8)];
        let c = [
            p(0, 0),
            p(8, 0),
            p(8, 8),
            p(5, 8),
            p(5, 4),
            p(3, 4),
            p(3, 8),
            p(0, 8),
        ];
        let d = exact_to_candidate(&m, &c, false, &e, 1000);
        assert_eq!(d.lower, rat(1));
        assert!(d.upper >= rat(1));
        assert!(&d.upper - rat(1) <= Rational::new(1.into(), 100_000.into()));
        assert_eq!(candidate_to_exact(&m, &c, &e).upper, rat(0));
    }

    #[test]
    fn deep_notch_vertex_maximum() {
        // A V-shaped notch from the top edge down to (4, 2): the farthest
        // point of E = [0,8]^2 from C is (4, 8), the top edge's point
        // equidistant from the notch's two sides.
        let m = floor_metric();
        let e = [p(0, 0), p(8, 0), p(8, 8), p(0, 8)];
        let c = [
            p(0, 0),
            p(8, 0),
            p(8, 8),
            p(6, 8),
            p(4, 2),
            p(2, 8),
            p(0, 8),
        ];
        let d = exact_to_candidate(&m, &c, false, &e, 2000);
        // distance from (4, 8) to the line through (4, 2) and (6, 8):
        // |(2, 6) x (0, 6)| / |(2, 6)| = 12 / sqrt 40, squared 144 / 40
        let want = Rational::new(144.into(), 40.into());
        assert!(d.lower <= want && want <= d.upper, "{d:?}");
        assert_eq!(d.lower, want);
    }

    #[test]
    fn segment_exact_region() {
        let m = floor_metric();
        let e = [p(0, 0), p(8, 0)];
        // a square covering the first part of the segment
        let c = [p(-1, -1), p(3, -1), p(3, 1), p(-1, 1)];
        let d = exact_to_candidate(&m, &c, false, &e, 1000);
        assert_eq!(d.lower, rat(25));
        assert_eq!(d.upper, rat(25));
    }
}
