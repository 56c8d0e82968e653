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
//!
//! The work is bounded: the crossings (pairs of edges crossing strictly,
//! the only pairs that add slab boundaries) are counted on the filters
//! before any exact work, and beyond [`CROSSING_LIMIT`] of them, or
//! [`SLAB_EDGE_LIMIT`] edge pieces in the slabs, the decomposition is not
//! done ([`Tangled`]): the caller reports the areas as not computed, and
//! the subdivision starts from [`region_pieces`].
//! Predicates: `orient2d` (through the segment test); constructions: line
//! intersections and points on edges at a given x, all exact.

use super::approx::{approx_all, orient2d_f, Approx, Cycle, EdgeBox};
use super::geom::{fr2, line_meet_fr, sum_fr, twice_area_fr, HALF, P2};
use crate::kernel::Fraction;
use crate::kernel::{Interval, Rational, Sign};
use num_traits::Signed;
use std::cmp::Ordering;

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
    ia: &'a Approx,
    ib: &'a Approx,
    bbox: EdgeBox,
    candidate: bool,
    index: usize,
    /// `a.y`, `a.x` and the slope `(b.y - a.y) / (b.x - a.x)` as unreduced
    /// fractions (for the heights; `None` for a vertical edge).
    line: Option<[Fraction; 3]>,
}

impl Edge<'_> {
    /// The height of the edge's line at `x` (not vertical), exactly.
    fn y_at(&self, x: &Fraction) -> Fraction {
        match &self.line {
            Some([ay, ax, slope]) => ay.add(&slope.mul(&x.sub(ax))),
            None => Fraction::zero(),
        }
    }
    /// An enclosure of the height of the edge's line at any `x` in the
    /// interval `x` (the whole line when the enclosures cannot bound it).
    fn y_at_f(&self, x: Interval) -> Interval {
        let (a, b) = (self.ia, self.ib);
        let slope = b.y.sub(a.y).div(b.x.sub(a.x));
        a.y.add(slope.mul(x.sub(a.x)))
    }
    /// The abscissae of the left and right ends.
    fn x_range(&self) -> (&Rational, &Rational) {
        if self.a.x < self.b.x {
            (&self.a.x, &self.b.x)
        } else {
            (&self.b.x, &self.a.x)
        }
    }
    fn dir(&self) -> i64 {
        if self.a.x < self.b.x {
            1
        } else {
            -1
        }
    }
}

fn cycle_edges<'a>(
    pts: &'a [P2],
    apx: &'a [Approx],
    candidate: bool,
    min_len: usize,
) -> Vec<Edge<'a>> {
    let n = pts.len();
    if n < min_len {
        return vec![];
    }
    (0..n)
        .map(|i| {
            let j = (i + 1) % n;
            Edge {
                a: &pts[i],
                b: &pts[j],
                ia: &apx[i],
                ib: &apx[j],
                bbox: EdgeBox::of(&apx[i], &apx[j]),
                candidate,
                index: i,
                line: (pts[i].x != pts[j].x).then(|| {
                    let ([ax, ay], [bx, by]) = (fr2(&pts[i]), fr2(&pts[j]));
                    let slope = by.sub(&ay).div(&bx.sub(&ax));
                    [ay, ax, slope]
                }),
            }
        })
        .collect()
}

/// The most edge crossings a decomposition computes: beyond it, the
/// areas are not computed (their exact values would be megabit rationals,
/// and the slabs as many as the crossings) and the decomposition stops
/// before any exact work ([`Tangled`]).
pub(crate) const CROSSING_LIMIT: usize = 1000;

/// The most edge pieces (an edge within one slab, each with two exact
/// heights) a decomposition computes: a loop with few crossings can still
/// have slabs spanned by hundreds of edges (a star-shaped loop's thin
/// spikes), and as many trapezoids.
pub(crate) const SLAB_EDGE_LIMIT: usize = 200_000;

/// A decomposition not done: the candidate's edges cross each other or the
/// exact region's edges `crossings` times, more than `limit`; or, within
/// that, the slabs would hold `slab_edges` edge pieces, more than
/// [`SLAB_EDGE_LIMIT`] (for a decomposition without areas, possibly a
/// lower bound of them, found before the crossings are counted).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Tangled {
    pub crossings: usize,
    pub limit: usize,
    pub slab_edges: Option<usize>,
}

/// Decomposes the plane by the candidate cycle and the exact region (a
/// canonical convex region: a polygon contributes its edges, a segment or a
/// point has no area). With `areas`, returns the three areas; with
/// `pieces`, the trapezoids of {w_E != 0, w_C == 0} with positive area.
/// `Err` when the edges cross more than [`CROSSING_LIMIT`] times (pairs of
/// edges crossing strictly, each one's ends on both sides of the other's
/// line: the pairs that add slab boundaries), or the slabs would hold more
/// than [`SLAB_EDGE_LIMIT`] edge pieces.
pub(crate) fn decompose(
    candidate: &[P2],
    exact: &[P2],
    areas: bool,
    pieces: bool,
) -> Result<(Option<Areas>, Vec<Piece>), Tangled> {
    decompose_within(
        candidate,
        exact,
        areas,
        pieces,
        (CROSSING_LIMIT, SLAB_EDGE_LIMIT),
    )
}

/// [`decompose`] with the limits given: crossings, edge pieces.
pub(crate) fn decompose_within(
    candidate: &[P2],
    exact: &[P2],
    areas: bool,
    pieces: bool,
    (limit, slab_edge_limit): (usize, usize),
) -> Result<(Option<Areas>, Vec<Piece>), Tangled> {
    let (ca, ea) = (approx_all(candidate), approx_all(exact));
    let mut edges = cycle_edges(candidate, &ca, true, 2);
    edges.extend(cycle_edges(exact, &ea, false, 3));
    edges.retain(|e| e.a.x != e.b.x);
    let n = candidate.len();
    let consecutive = |e: &Edge<'_>, f: &Edge<'_>| {
        e.candidate && f.candidate && ((e.index + 1) % n == f.index || (f.index + 1) % n == e.index)
    };
    // For the pieces alone (the areas' decomposition reports its exact
    // figures, so it does not take this shortcut): the edge pieces counted
    // on the vertices' abscissae alone are at most the real ones (the
    // crossings only add boundaries), so a loop already beyond the limit
    // by them stops here, before its crossings and their exact meets
    // (`crossings` then 0: not counted).
    if !areas {
        let mut vx: Vec<&Rational> = candidate.iter().chain(exact).map(|p| &p.x).collect();
        vx.sort_unstable();
        vx.dedup();
        let at = |x: &Rational| vx.partition_point(|v| *v < x);
        let lower: usize = edges
            .iter()
            .map(|e| {
                let (lo, hi) = e.x_range();
                at(hi) - at(lo)
            })
            .sum();
        if lower > slab_edge_limit {
            return Err(Tangled {
                crossings: 0,
                limit,
                slab_edges: Some(lower),
            });
        }
    }
    // The crossings first, on the filters alone; the exact meets only
    // within the limit. A pair of edges that meets without crossing
    // strictly (an end of one on the other, a common vertex, collinear
    // overlap) meets at an end of one of them or along a segment: no new
    // slab boundary.
    let mut crossings: Vec<(usize, usize)> = Vec::new();
    for i in 0..edges.len() {
        for j in i + 1..edges.len() {
            let (e, f) = (&edges[i], &edges[j]);
            if !(e.candidate || f.candidate) {
                continue; // edges of a convex polygon meet only at its vertices
            }
            if e.bbox.apart(&f.bbox) || consecutive(e, f) {
                continue; // certainly no common point; or only a vertex
            }
            let (a, b, c, d) = ((e.a, e.ia), (e.b, e.ib), (f.a, f.ia), (f.b, f.ib));
            if orient2d_f(a, b, c).times(orient2d_f(a, b, d)) == Sign::Negative
                && orient2d_f(c, d, a).times(orient2d_f(c, d, b)) == Sign::Negative
            {
                crossings.push((i, j));
            }
        }
    }
    if crossings.len() > limit {
        return Err(Tangled {
            crossings: crossings.len(),
            limit,
            slab_edges: None,
        });
    }
    let crossing_count = crossings.len();
    let mut xs: Vec<Rational> = candidate.iter().chain(exact).map(|p| p.x.clone()).collect();
    for (i, j) in crossings {
        let (e, f) = (&edges[i], &edges[j]);
        if let Some(x) = line_meet_fr(e.a, e.b, f.a, f.b) {
            xs.push(x.x);
        }
    }
    xs.sort();
    xs.dedup();
    // Heights, widths and areas on unreduced fractions (no gcd per
    // operation); each area reduced once at the end.
    let xf: Vec<Fraction> = xs.iter().map(Fraction::from_rational).collect();
    let xi: Vec<Interval> = xs.iter().map(Interval::of_rational).collect();
    let mut terms: [Vec<Fraction>; 3] = Default::default();
    let mut out = Vec::new();
    // The slabs each edge spans: from the slab starting at its left end to
    // the one ending at its right end (both ends are in `xs`). Each slab's
    // list keeps the order of `edges`.
    let slabs = xs.len().saturating_sub(1);
    let ranges: Vec<(usize, usize)> = edges
        .iter()
        .map(|e| {
            let (lo, hi) = e.x_range();
            match (xs.binary_search(lo), xs.binary_search(hi)) {
                (Ok(k0), Ok(k1)) => (k0, k1),
                _ => unreachable!("every vertex abscissa is a slab boundary"),
            }
        })
        .collect();
    let slab_edges: usize = ranges.iter().map(|(k0, k1)| k1 - k0).sum();
    if slab_edges > slab_edge_limit {
        return Err(Tangled {
            crossings: crossing_count,
            limit,
            slab_edges: Some(slab_edges),
        });
    }
    let mut spanning: Vec<Vec<usize>> = vec![Vec::new(); slabs];
    for (i, &(k0, k1)) in ranges.iter().enumerate() {
        for list in &mut spanning[k0..k1] {
            list.push(i);
        }
    }
    for (k, span) in spanning.iter().enumerate() {
        let (x0, x1) = (&xs[k], &xs[k + 1]);
        let (f0, f1) = (&xf[k], &xf[k + 1]);
        let (i0, i1) = (xi[k], xi[k + 1]);
        let mut keyed: Vec<(Interval, Fraction, (Fraction, Fraction, &Edge<'_>))> = span
            .iter()
            .map(|&i| &edges[i])
            .map(|e| {
                let (y0, y1) = (e.y_at(f0), e.y_at(f1));
                (e.y_at_f(i0).add(e.y_at_f(i1)), y0.add(&y1), (y0, y1, e))
            })
            .collect();
        // No two edges cross inside the slab, so the order by the height at
        // the middle is the order everywhere in it (ties: the same line).
        // The enclosures of the doubled middle heights decide most
        // comparisons; the exact values the rest (the same order).
        keyed.sort_by(|p, q| {
            if p.0.hi < q.0.lo {
                Ordering::Less
            } else if q.0.hi < p.0.lo {
                Ordering::Greater
            } else {
                p.1.cmp(&q.1).then_with(|| p.2 .0.cmp(&q.2 .0))
            }
        });
        let active: Vec<(Fraction, Fraction, &Edge<'_>)> =
            keyed.into_iter().map(|(_, _, a)| a).collect();
        let width = f1.sub(f0);
        let mut heights: [Vec<Fraction>; 3] = Default::default();
        let (mut wc, mut we) = (0i64, 0i64);
        for m in 0..active.len().saturating_sub(1) {
            let e = active[m].2;
            if e.candidate {
                wc += e.dir();
            } else {
                we += e.dir();
            }
            let (lo, hi) = (&active[m], &active[m + 1]);
            let h = hi.0.sub(&lo.0).add(&hi.1.sub(&lo.1));
            if h.signum() == std::cmp::Ordering::Equal {
                continue;
            }
            let (in_c, in_e) = (wc != 0, we != 0);
            if areas {
                if in_c {
                    heights[0].push(h.clone());
                }
                if in_c && in_e {
                    heights[1].push(h.clone());
                }
                if in_c != in_e {
                    heights[2].push(h.clone());
                }
            }
            if pieces && in_e && !in_c {
                let hints = [lo.2, hi.2]
                    .iter()
                    .filter(|e| e.candidate)
                    .map(|e| e.index)
                    .collect();
                out.push(Piece {
                    corners: vec![
                        P2::new(x0.clone(), lo.0.to_rational()),
                        P2::new(x1.clone(), lo.1.to_rational()),
                        P2::new(x1.clone(), hi.1.to_rational()),
                        P2::new(x0.clone(), hi.0.to_rational()),
                    ],
                    hints,
                });
            }
        }
        // The slab's part of each area: its width times half the sum of the
        // trapezoids' heights, kept as terms summed once at the end.
        if areas {
            for (acc, hs) in terms.iter_mut().zip(heights) {
                if !hs.is_empty() {
                    acc.push(width.mul(&sum_fr(hs)).mul(&HALF));
                }
            }
        }
    }
    let areas = areas.then(|| {
        let [candidate, intersection, sym_diff] = terms.map(|t| sum_fr(t).to_rational());
        Areas {
            candidate,
            intersection,
            sym_diff,
        }
    });
    Ok((areas, out))
}

/// The trapezoids of the exact region alone (cut at its own vertices; no
/// hint edges): the Hausdorff subdivision's starting pieces when the
/// candidate's decomposition is beyond its limit. They cover the region,
/// so they cover the part of it outside the candidate.
pub(crate) fn region_pieces(exact: &[P2]) -> Vec<Piece> {
    match decompose_within(&[], exact, false, true, (usize::MAX, usize::MAX)) {
        Ok((_, pieces)) => pieces,
        Err(_) => unreachable!("no candidate edge, so no crossing"),
    }
}

/// The order in which [`simple_areas`] clips by the exact region's `m`
/// edge lines: by repeated halving (0, m/2, m/4, 3m/4, m/8, ...,
/// breadth first), so that every prefix is spread around the region. The
/// clipped area does not depend on the order, but the work does: a
/// candidate reaching far outside (a spike) is cut down to a circumscribed
/// polygon of the region by the first few lines, instead of being cut again
/// by every one of hundreds of nearly parallel neighbouring lines, each cut
/// making new vertices.
fn clip_order(m: usize) -> Vec<usize> {
    let mut order = Vec::with_capacity(m);
    if m == 0 {
        return order;
    }
    order.push(0);
    let mut queue = std::collections::VecDeque::from([(0, m)]);
    while let Some((lo, hi)) = queue.pop_front() {
        let mid = lo + (hi - lo) / 2;
        if mid > lo {
            order.push(mid);
            queue.push_back((lo, mid));
            queue.push_back((mid, hi));
        }
    }
    order
}

/// The areas for a *simple* candidate cycle `c` (of either orientation,
/// at least three points) and an exact convex polygon `e` (counter-clockwise,
/// at least three points), the same values [`decompose`] gives, computed
/// in time proportional to the product of the sizes but with exact
/// arithmetic only near the boundaries.
///
/// For a simple cycle, {w_C != 0} is its interior, so its area is the
/// shoelace area, and the intersection is found by clipping `c` by each
/// edge line of `e` in turn (Sutherland-Hodgman). Clipping a closed cycle
/// by a half-plane keeps its winding number at every point inside the
/// half-plane and makes it zero outside, so the clipped cycle's signed area
/// is plus or minus the intersection's area. Every new vertex is the meet of
/// two *original* edge lines (the cycle's edge it lies on and the clipping
/// line), recorded per edge, so the numbers do not grow from clip to clip.
/// Then `sym_diff = area(C) + area(E) - 2 area(C and E)`.
pub(crate) fn simple_areas(c: &Cycle, e: &Cycle) -> Areas {
    #[derive(Clone, Copy)]
    enum Line {
        Candidate(usize),
        Exact(usize),
    }
    struct Vertex {
        p: P2,
        a: Approx,
        /// The original line of the edge from this vertex to the next.
        line: Line,
    }
    let ends = |l: Line| -> (&P2, &P2) {
        match l {
            Line::Candidate(i) => (&c.pts[i], &c.pts[c.next(i)]),
            Line::Exact(j) => (&e.pts[j], &e.pts[e.next(j)]),
        }
    };
    let mut cur: Vec<Vertex> = (0..c.len())
        .map(|i| Vertex {
            p: c.pts[i].clone(),
            a: c.apx[i],
            line: Line::Candidate(i),
        })
        .collect();
    for j in clip_order(e.len()) {
        if cur.is_empty() {
            break;
        }
        let (a, b) = (
            (&e.pts[j], &e.apx[j]),
            (&e.pts[e.next(j)], &e.apx[e.next(j)]),
        );
        let sides: Vec<Sign> = cur.iter().map(|v| orient2d_f(a, b, (&v.p, &v.a))).collect();
        if sides.iter().all(|s| *s != Sign::Negative) {
            continue; // nothing outside this edge's half-plane
        }
        let n = cur.len();
        let mut next: Vec<Vertex> = Vec::with_capacity(n + 2);
        for k in 0..n {
            let k1 = (k + 1) % n;
            let (sk, sk1) = (sides[k], sides[k1]);
            let v = &cur[k];
            if sk != Sign::Negative {
                // leaving the half-plane from a point on its line: the edge
                // to the next kept vertex runs along the clipping line
                let line = if sk == Sign::Zero && sk1 == Sign::Negative {
                    Line::Exact(j)
                } else {
                    v.line
                };
                next.push(Vertex {
                    p: v.p.clone(),
                    a: v.a,
                    line,
                });
            }
            if sk.times(sk1) == Sign::Negative {
                let (p, q) = ends(v.line);
                let x = line_meet_fr(p, q, a.0, b.0)
                    .expect("an edge crossing a line strictly is not parallel to it");
                let line = if sk == Sign::Positive {
                    Line::Exact(j)
                } else {
                    v.line
                };
                next.push(Vertex {
                    a: Approx::of(&x),
                    p: x,
                    line,
                });
            }
        }
        cur = next;
    }
    let twice = |pts: &[&P2]| twice_area_fr(pts);
    let half = Rational::new(1.into(), 2.into());
    let clipped: Vec<&P2> = cur.iter().map(|v| &v.p).collect();
    let intersection = twice(&clipped).abs() * &half;
    let candidate = twice(&c.pts.iter().collect::<Vec<_>>()).abs() * &half;
    let exact = twice(&e.pts.iter().collect::<Vec<_>>()).abs() * &half;
    let sym_diff = &candidate + &exact - &intersection - &intersection;
    Areas {
        candidate,
        intersection,
        sym_diff,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::constructions::line_intersection;

    #[test]
    fn pieces_alone_stop_early_only_beyond_the_limit() {
        // the shortcut of a decomposition without areas (edge pieces
        // counted on the vertices' abscissae) stops exactly the loops the
        // full count stops, and changes nothing else
        let mut draw = crate::rng::small_ints(0x51ab);
        let mut next = move || draw(23) - 6;
        let square = vec![
            P2::new(rat(0), rat(0)),
            P2::new(rat(8), rat(0)),
            P2::new(rat(8), rat(8)),
            P2::new(rat(0), rat(8)),
        ];
        let (mut stopped, mut kept) = (0, 0);
        for k in 0..60 {
            let mut c: Vec<P2> = (0..5 + k % 20)
                .map(|_| P2::new(rat(next()), rat(next())))
                .collect();
            c.dedup();
            if c.len() < 3 {
                continue;
            }
            for limit in [0, 3, 10, 40, 150, usize::MAX] {
                let with = decompose_within(&c, &square, true, true, (usize::MAX, limit));
                let without = decompose_within(&c, &square, false, true, (usize::MAX, limit));
                assert_eq!(with.is_ok(), without.is_ok(), "{c:?} {limit}");
                match (with, without) {
                    (Ok((_, a)), Ok((_, b))) => {
                        kept += 1;
                        assert_eq!(a.len(), b.len());
                        for (x, y) in a.iter().zip(&b) {
                            assert_eq!((&x.corners, &x.hints), (&y.corners, &y.hints));
                        }
                    }
                    (Err(w), Err(o)) => {
                        stopped += 1;
                        // a lower bound of the real count, still beyond the limit
                        if let (Some(ws), Some(os)) = (w.slab_edges, o.slab_edges) {
                            assert!(os <= ws && os > limit);
                        }
                    }
                    _ => unreachable!(),
                }
            }
        }
        assert!(stopped > 20 && kept > 20, "{stopped} {kept}");
    }

    #[test]
    fn clip_order_is_a_permutation_spread_around() {
        for m in 0..300 {
            let order = clip_order(m);
            let mut sorted = order.clone();
            sorted.sort_unstable();
            assert_eq!(sorted, (0..m).collect::<Vec<_>>());
            if m >= 4 {
                // the first lines are spread around: 0, m/2, m/4, 3m/4
                assert_eq!(
                    order[..4],
                    [0, m / 2, m / 4, m / 2 + (m - m / 2) / 2],
                    "{m}"
                );
            }
        }
    }
    use crate::oracle::geom::rat;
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
        let (a, pieces) = decompose(&c, &e, true, true).unwrap();
        let a = a.unwrap();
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
        let a = decompose(&c, &e, true, false).unwrap().0.unwrap();
        assert_eq!(a.candidate, rat(8));
        assert_eq!(a.intersection, rat(8));
        assert_eq!(a.sym_diff, rat(8));
        let mut cw = e.to_vec();
        cw.reverse();
        let a = decompose(&cw, &e, true, false).unwrap().0.unwrap();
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
            let a = decompose(&c, &e, true, false).unwrap().0.unwrap();
            let inter = twice_area(&clip_by_convex(&c, &e)).abs_sub_zero() / rat(2);
            let ca = twice_area(&c).abs_sub_zero() / rat(2);
            let ea = twice_area(&e) / rat(2);
            assert_eq!(a.intersection, inter, "{c:?}");
            assert_eq!(a.candidate, ca);
            assert_eq!(a.sym_diff, ca + ea - rat(2) * inter);
        }
    }

    /// A star-shaped polygon around `centre`: simple, with its vertices at
    /// increasing angles (counter-clockwise) and the given radii.
    fn star(centre: (i64, i64), radii: &[i64], cw: bool) -> Vec<P2> {
        let n = radii.len();
        let mut pts: Vec<P2> = (0..n)
            .map(|k| {
                let t = std::f64::consts::TAU * k as f64 / n as f64;
                let r = radii[k] as f64;
                p(
                    centre.0 + (r * t.cos()).round() as i64,
                    centre.1 + (r * t.sin()).round() as i64,
                )
            })
            .collect();
        pts.dedup();
        if cw {
            pts.reverse();
        }
        pts
    }

    #[test]
    fn clipping_agrees_with_slabs_on_simple_candidates() {
        // Two independent constructions of the same three areas: the slab
        // decomposition, and the clipping of `simple_areas`.
        let e = [p(0, 0), p(10, 0), p(13, 6), p(4, 11), p(-2, 5)];
        let mut cands: Vec<Vec<P2>> = vec![
            e.to_vec(),                                       // identical
            vec![p(0, 0), p(10, 0), p(4, 11)],                // shares edges and vertices
            vec![p(10, 0), p(20, 0), p(20, 5), p(13, 6)],     // touches along an edge
            vec![p(30, 30), p(40, 30), p(35, 40)],            // disjoint
            vec![p(-5, -5), p(30, -5), p(30, 30), p(-5, 30)], // contains E
        ];
        let mut draw = crate::rng::small_ints(7);
        for k in 0..40 {
            let radii: Vec<i64> = (0..(5 + k % 9)).map(|_| 2 + draw(9)).collect();
            cands.push(star((k % 7 - 1, k / 7), &radii, k % 3 == 0));
        }
        let simple = |c: &[P2]| {
            let n = c.len();
            (0..n).all(|i| {
                (i + 2..n).all(|j| {
                    (i == 0 && j == n - 1)
                        || !crate::oracle::geom::segments_meet(
                            &c[i],
                            &c[(i + 1) % n],
                            &c[j],
                            &c[(j + 1) % n],
                        )
                })
            })
        };
        let mut tried = 0;
        for c in cands {
            if c.len() < 3 || !simple(&c) {
                continue;
            }
            tried += 1;
            let want = decompose(&c, &e, true, false).unwrap().0.unwrap();
            let got = simple_areas(&Cycle::new(c.clone()), &Cycle::new(e.to_vec()));
            assert_eq!(got.candidate, want.candidate, "{c:?}");
            assert_eq!(got.intersection, want.intersection, "{c:?}");
            assert_eq!(got.sym_diff, want.sym_diff, "{c:?}");
        }
        assert!(tried >= 30, "only {tried} simple candidates");
    }

    /// Self-intersecting loops of integer points in [-2, 10]^2, in a
    /// scrambled order.
    fn scrambled(count: usize, seed: u64) -> Vec<Vec<P2>> {
        let mut next = crate::rng::small_ints(seed);
        (0..count)
            .map(|k| {
                let n = 5 + k % 11;
                let mut v: Vec<P2> = (0..n).map(|_| p(next(13) - 2, next(13) - 2)).collect();
                v.dedup();
                v
            })
            .filter(|c| c.len() >= 3)
            .collect()
    }

    #[test]
    fn the_crossing_limit_counts_crossings_and_stops_before_exact_work() {
        let e = [p(0, 0), p(10, 0), p(13, 6), p(4, 11), p(-2, 5)];
        let mut beyond = 0;
        for c in scrambled(40, 0x51ab) {
            // the count, by brute force on the exact predicate: pairs of
            // non-vertical edges crossing strictly, a candidate edge among
            // them
            let n = c.len();
            let mut edges: Vec<(&P2, &P2, bool)> =
                (0..n).map(|i| (&c[i], &c[(i + 1) % n], true)).collect();
            edges.extend((0..e.len()).map(|i| (&e[i], &e[(i + 1) % e.len()], false)));
            edges.retain(|(a, b, _)| a.x != b.x);
            let strictly = |a, b, c, d| {
                use crate::kernel::orient2d;
                orient2d(a, b, c).times(orient2d(a, b, d)) == Sign::Negative
                    && orient2d(c, d, a).times(orient2d(c, d, b)) == Sign::Negative
            };
            let mut want = 0;
            for (k, (a, b, i)) in edges.iter().enumerate() {
                for (c2, d, j) in &edges[k + 1..] {
                    if (*i || *j) && strictly(*a, *b, *c2, *d) {
                        want += 1;
                    }
                }
            }
            let full = decompose_within(&c, &e, true, true, (usize::MAX, usize::MAX));
            let (areas, pieces) = full.clone().expect("no limit");
            match decompose_within(&c, &e, true, true, (want, usize::MAX)) {
                Ok((a, q)) => {
                    let (a, b) = (a.unwrap(), areas.clone().unwrap());
                    assert_eq!((a.candidate, a.sym_diff), (b.candidate, b.sym_diff));
                    assert_eq!(q.len(), pieces.len());
                }
                Err(t) => panic!("{t:?} within its own count {want}: {c:?}"),
            }
            if want > 0 {
                let t = decompose_within(&c, &e, true, true, (want - 1, usize::MAX)).unwrap_err();
                let slab_edges = None;
                assert_eq!(
                    t,
                    Tangled {
                        crossings: want,
                        limit: want - 1,
                        slab_edges
                    },
                    "{c:?}"
                );
                // within the crossings, a zero edge-piece limit stops it
                let w = decompose_within(&c, &e, true, true, (want, 0)).unwrap_err();
                assert!(w.slab_edges.is_some_and(|k| k > 0), "{c:?}");
                beyond += 1;
            }
        }
        assert!(beyond > 30, "{beyond}");
    }

    #[test]
    fn the_exact_regions_own_pieces_cover_it() {
        let e = [p(0, 0), p(10, 0), p(13, 6), p(4, 11), p(-2, 5)];
        let pieces = region_pieces(&e);
        assert_eq!(pieces.len(), 4); // slabs at x = -2, 0, 4, 10, 13
        let total: Rational = pieces
            .iter()
            .map(|q| twice_area_fr(&q.corners.iter().collect::<Vec<_>>()).abs() / rat(2))
            .sum();
        assert_eq!(total, twice_area_fr(&e.iter().collect::<Vec<_>>()) / rat(2));
        assert!(pieces.iter().all(|q| q.hints.is_empty()));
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
