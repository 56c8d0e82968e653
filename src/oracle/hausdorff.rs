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
//!   For a candidate beyond the decomposition's limits the search starts
//!   from the exact region's own trapezoids (they cover E minus C too),
//!   with the splits also bounded by work (`REGION_WORK / edges`).

use super::approx::{on_segment_f, orient2d_f, segments_meet_f, Approx, Cycle, EdgeBox, MetricF};
use super::geom::{fr2, mid, Fr2, Metric, P2};
use super::slabs::{decompose, region_pieces, Piece};
use crate::kernel::constructions::line_intersection;
use crate::kernel::{Fraction, Rational, Sign};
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
        /// True when the search started from the exact region's own
        /// trapezoids, the candidate's slab decomposition being beyond its
        /// limits (the interval is then usually wider).
        region_pieces: bool,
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

/// The metric and its enclosure, for the filtered distance queries.
pub(crate) struct Dist<'a> {
    m: &'a Metric,
    mf: MetricF,
}

impl<'a> Dist<'a> {
    pub(crate) fn new(m: &'a Metric) -> Dist<'a> {
        Dist {
            m,
            mf: MetricF::of(m),
        }
    }
}

/// Exact squared distance from `p` to the exact region `e` (a convex
/// polygon, segment or point).
pub(crate) fn d2_exact(g: &Dist<'_>, e: &Cycle, p: &P2) -> Rational {
    match e.len() {
        0 => Rational::zero(),
        1 => g.m.dist2(&e.pts[0], p),
        2 => g.m.seg_dist2(p, &e.pts[0], &e.pts[1]),
        _ => {
            let pa = Approx::of(p);
            if e.contains(p, &pa) {
                return Rational::zero();
            }
            e.nearest_dist2(g.m, &g.mf, p, &pa)
                .unwrap_or_else(Rational::zero)
        }
    }
}

/// Exact squared distance from `p` to the candidate region.
pub(crate) fn d2_candidate(g: &Dist<'_>, c: &Cycle, p: &P2) -> Rational {
    let n = c.len();
    if n == 1 {
        return g.m.dist2(&c.pts[0], p);
    }
    let pa = Approx::of(p);
    if n >= 3 && c.winding(p, &pa) != 0 {
        return Rational::zero();
    }
    c.nearest_dist2(g.m, &g.mf, p, &pa)
        .unwrap_or_else(Rational::zero)
}

/// C -> E, both non-empty: exact.
pub(crate) fn candidate_to_exact(m: &Metric, c: &[P2], e: &[P2]) -> Directed {
    let g = Dist::new(m);
    let e = Cycle::new(e.to_vec());
    exact_value(
        largest_d2(c, |p| d2_exact(&g, &e, p)),
        HausdorffMethod::Vertices,
    )
}

/// The largest squared distance `d2` of the points `ps` (zero when there
/// are none): the directed distance at the vertices.
fn largest_d2(ps: &[P2], d2: impl Fn(&P2) -> Rational) -> Rational {
    ps.iter().map(d2).max().unwrap_or_else(Rational::zero)
}

/// A piece in the queue, by its upper bound; `evaluated` when the bound is
/// [`evaluate`]'s (else the cheaper [`quick_upper`]).
struct Item {
    ub: f64,
    piece: Piece,
    evaluated: bool,
}

impl PartialEq for Item {
    fn eq(&self, o: &Self) -> bool {
        self.ub.total_cmp(&o.ub) == Ordering::Equal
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
        self.ub.total_cmp(&o.ub)
    }
}

/// Enclosure `(lower, upper)` of the squared distance from `p` to the
/// candidate region, and the candidate edge with the smallest upper bound
/// when `p` is outside. Inside (a nonzero winding number, decided exactly)
/// the distance is zero.
///
/// `off_interior`: `p` is known to be no interior point of C, only
/// possibly on its trace (a point of a piece of E minus C: see
/// [`exact_to_candidate`]); then the winding number is not needed, the
/// distance being the one to the nearest edge.
fn d2_candidate_bounds(
    g: &Dist<'_>,
    c: &Cycle,
    p: &P2,
    pa: &Approx,
    hints: &[usize],
    off_interior: bool,
) -> ((f64, f64), Option<usize>) {
    let n = c.len();
    if !off_interior && n >= 3 && c.winding(p, pa) != 0 {
        return ((0.0, 0.0), None);
    }
    // An edge left out by its box is farther than the nearest upper bound,
    // so the smallest lower bound is among the measured edges.
    let (lo, hi, edge) = c.nearest_bounds(&g.mf, pa, hints);
    ((lo, hi), edge)
}

/// Certified binary64 bounds of a piece: `lower` is a lower bound of the
/// largest distance from its corners to C (and `corner` the corner giving
/// it), `ub` an upper bound of the distance to C over the whole piece
/// (`min over edges s of max over corners of d(corner, s)`, on enclosures).
/// Edges attaining the corners' distances become hints.
fn evaluate(g: &Dist<'_>, c: &Cycle, piece: &mut Piece, off_interior: bool) -> (f64, usize, f64) {
    let corners: Vec<Approx> = piece.corners.iter().map(Approx::of).collect();
    let (mut lower, mut corner) = (0.0f64, 0);
    let hints = piece.hints.clone();
    for (k, (p, pa)) in piece.corners.iter().zip(&corners).enumerate() {
        let ((lo, _), edge) = d2_candidate_bounds(g, c, p, pa, &hints, off_interior);
        if let Some(i) = edge {
            if !piece.hints.contains(&i) {
                piece.hints.push(i);
            }
        }
        if lo > lower {
            lower = lo;
            corner = k;
        }
    }
    let ub = if piece.hints.is_empty() {
        c.min_max_dist2_all(&g.mf, &corners)
    } else {
        min_max_dist2(g, c, &piece.hints, &corners)
    };
    (
        lower,
        corner,
        if ub.is_finite() { ub } else { f64::INFINITY },
    )
}

/// A certified upper bound of the distance to C over a piece, in time
/// independent of C's size when the piece has hint edges: `min over its
/// hints s of max over its corners of d(corner, s)` on enclosures. A piece
/// with no hint gets the edge nearest to its first corner as its hint (so
/// that its exact bound, if it is refined, is measured against one edge,
/// not all).
fn quick_upper(g: &Dist<'_>, c: &Cycle, piece: &mut Piece) -> f64 {
    let corners: Vec<Approx> = piece.corners.iter().map(Approx::of).collect();
    if piece.hints.is_empty() {
        match c.nearest_bounds(&g.mf, &corners[0], &[]).2 {
            Some(i) => piece.hints.push(i),
            None => return f64::INFINITY,
        }
    }
    min_max_dist2(g, c, &piece.hints, &corners)
}

/// `min over the edges s of max over the corners of d(corner, s)^2`, on
/// enclosures (the upper ends): a certified upper bound of the squared
/// distance to C over a piece whose corners these are (infinite with no
/// edge).
fn min_max_dist2(g: &Dist<'_>, c: &Cycle, edges: &[usize], corners: &[Approx]) -> f64 {
    edges
        .iter()
        .map(|&i| {
            let (a, b) = (&c.apx[i], &c.apx[c.next(i)]);
            corners
                .iter()
                .map(|p| g.mf.seg_dist2(p, a, b).1)
                .fold(0.0f64, f64::max)
        })
        .fold(f64::INFINITY, f64::min)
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

/// The pieces of a segment E outside C: E cut at its crossings with C's
/// edges (the predicates filtered, as everywhere).
fn segment_pieces(c: &Cycle, e0: &P2, e1: &P2) -> Vec<Piece> {
    let n = c.len();
    let (a0, a1) = (Approx::of(e0), Approx::of(e1));
    let span = EdgeBox::of(&a0, &a1);
    let (s0, s1) = ((e0, &a0), (e1, &a1));
    let mut pts = vec![e0.clone(), e1.clone()];
    for i in 0..n {
        let (j, bx) = (c.next(i), &c.boxes[i]);
        if bx.apart(&span) {
            continue;
        }
        let (a, b) = ((&c.pts[i], &c.apx[i]), (&c.pts[j], &c.apx[j]));
        if !segments_meet_f(s0, s1, a, b) {
            continue;
        }
        if orient2d_f(s0, s1, a) == Sign::Zero && orient2d_f(s0, s1, b) == Sign::Zero {
            pts.extend(
                [a, b]
                    .into_iter()
                    .filter(|q| on_segment_f(s0, s1, *q))
                    .map(|q| q.0.clone()),
            );
        } else if let Some(x) = line_intersection(e0, e1, a.0, b.0) {
            pts.push(x);
        }
    }
    let dir = e1.sub(e0);
    pts.sort_by_cached_key(|p| dir.dot(&p.sub(e0)));
    pts.dedup();
    pts.windows(2)
        .filter(|w| {
            let m = mid(&w[0], &w[1]);
            !c.in_candidate(&m, &Approx::of(&m))
        })
        .map(|w| Piece {
            corners: w.to_vec(),
            hints: vec![],
        })
        .collect()
}

/// The work of a search from the exact region's own pieces, in splits
/// times candidate edges.
const REGION_WORK: usize = 500_000;

/// The most starting pieces evaluated up front (and, beyond it, the most
/// evaluated lazily) for a split budget.
fn eager_limit(budget: usize) -> usize {
    4 * budget.max(1024)
}

/// The work bounds of the E -> C search: at most `splits` splits, and
/// the starting pieces evaluated up front when there are at most `eager`
/// of them (beyond it, lazily, at most that many). From a split budget
/// alone, `eager` is its [`eager_limit`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct Work {
    pub splits: usize,
    pub eager: usize,
}

impl From<usize> for Work {
    fn from(splits: usize) -> Work {
        Work {
            splits,
            eager: eager_limit(splits),
        }
    }
}

/// Whether [`exact_to_candidate`] needs the trapezoids of E minus C (it
/// takes them already computed, when the areas' decomposition made them).
pub(crate) fn needs_pieces(c: &[P2], candidate_convex: bool, e: &[P2]) -> bool {
    !candidate_convex && c.len() > 2 && e.len() > 2
}

/// E -> C, both non-empty, within the bounds `work` (a split budget, or
/// [`Work`] in full). `pieces`: the trapezoids of E minus C when the
/// caller has them ([`needs_pieces`]), with `true` when they are instead
/// the exact region's own ([`region_pieces`]: the decomposition beyond its
/// limits); else they are computed here.
pub(crate) fn exact_to_candidate(
    m: &Metric,
    c: &[P2],
    candidate_convex: bool,
    e: &[P2],
    work: impl Into<Work>,
    pieces: Option<(Vec<Piece>, bool)>,
) -> Directed {
    let Work {
        splits: budget,
        eager,
    } = work.into();
    let g = Dist::new(m);
    let cycle = Cycle::new(c.to_vec());
    let lower = largest_d2(e, |p| d2_candidate(&g, &cycle, p));
    if candidate_convex || e.len() == 1 || c.len() <= 2 {
        return exact_value(lower, HausdorffMethod::Vertices);
    }
    let (pieces, from_region) = match pieces {
        Some(p) => p,
        None if e.len() == 2 => (segment_pieces(&cycle, &e[0], &e[1]), false),
        None => match decompose(c, e, false, true) {
            Ok((_, p)) => (p, false),
            Err(_) => (region_pieces(e), true),
        },
    };
    // From the exact region's own pieces (a candidate beyond the
    // decomposition's limits: a long, tangled loop), a split costs a few
    // corners measured against every edge, so the splits are bounded by
    // work too: at most `REGION_WORK / edges`.
    let budget = if from_region {
        budget.min(REGION_WORK / c.len().max(1))
    } else {
        budget
    };
    // The search runs on certified binary64 bounds: the exact distance is
    // evaluated only at the end, at the corner that gave the best lower
    // bound, so the work per split does not grow with the size of the
    // exact numbers.
    //
    // The work is bounded whatever the candidate: each evaluation measures
    // a few corners against C (box-pruned), the splits are at most
    // `budget`, and when there are more than `eager` starting pieces
    // (`eager_limit(budget)` unless given; a tangled candidate) they start
    // with the cheap [`quick_upper`] and are evaluated only when they
    // reach the top of the queue, at most that many times; a queue left
    // with unevaluated pieces reports their certified bounds (a wider
    // interval).
    //
    // The pieces of E minus C (from the decomposition, or a segment E's
    // pieces) and their parts lie in the closure of the points of winding
    // number zero off the trace, where the winding number is locally
    // constant: so each of their points is either on the trace or of
    // winding number zero, and its distance to C is the distance to the
    // nearest edge (0 on the trace). Their corners are measured without the
    // winding number; the exact region's own pieces (`from_region`) can
    // reach into C and are not.
    let lower_exact = lower;
    let mut heap = BinaryHeap::new();
    let mut best: (f64, Option<P2>) = (0.0, None);
    let push = |mut piece: Piece, best: &mut (f64, Option<P2>), heap: &mut BinaryHeap<Item>| {
        let (lo, k, ub) = evaluate(&g, &cycle, &mut piece, !from_region);
        if lo > best.0 {
            *best = (lo, Some(piece.corners[k].clone()));
        }
        heap.push(Item {
            ub,
            piece,
            evaluated: true,
        });
    };
    let lazy = pieces.len() > eager;
    for mut piece in pieces {
        if lazy {
            let ub = quick_upper(&g, &cycle, &mut piece);
            heap.push(Item {
                ub,
                piece,
                evaluated: false,
            });
        } else {
            push(piece, &mut best, &mut heap);
        }
    }
    let (mut splits, mut evaluations) = (0, 0);
    let (upper, exhausted) = loop {
        let Some(top) = heap.pop() else {
            break (None, false);
        };
        let lower_f = best.0;
        if top.ub <= lower_f {
            break (Some(top), false);
        }
        let close = (top.ub - lower_f) * 1e6 <= top.ub;
        if !close && !top.evaluated && evaluations < eager {
            evaluations += 1;
            let mut piece = top.piece;
            let (lo, k, ub) = evaluate(&g, &cycle, &mut piece, !from_region);
            if lo > best.0 {
                best = (lo, Some(piece.corners[k].clone()));
            }
            // both bounds are certified: the smaller one is kept
            heap.push(Item {
                ub: ub.min(top.ub),
                piece,
                evaluated: true,
            });
            continue;
        }
        if close || splits >= budget || !top.evaluated {
            break (Some(top), !close);
        }
        splits += 1;
        for child in split(&top.piece) {
            push(child, &mut best, &mut heap);
        }
    };
    // The exact lower bound: the best corner's distance (a point of E), or
    // the vertices' maximum found above.
    let mut lower = lower_exact;
    if let Some(p) = &best.1 {
        let d = d2_candidate(&g, &cycle, p);
        if d > lower {
            lower = d;
        }
    }
    let method = HausdorffMethod::Subdivision {
        splits,
        budget_exhausted: exhausted,
        region_pieces: from_region,
    };
    // The upper bound: the largest piece bound. The pieces whose binary64
    // bound exceeds the exact lower bound (usually a few, within rounding
    // of it) get their exact bound instead, at most `REFINE` of them, so
    // that a bound met exactly is reported exact.
    const REFINE: usize = 64;
    let mut next = upper;
    let mut refined: Option<Fraction> = None;
    let lower_fr = Fraction::from_rational(&lower);
    let mut rest: Option<Rational> = None;
    let mut done = 0;
    while let Some(top) = next {
        let float = Rational::from_float(top.ub);
        if float.as_ref().is_some_and(|u| u <= &lower) {
            break; // this piece and every one after it are within the bound
        }
        if done == REFINE && float.is_some() {
            rest = float;
            break;
        }
        done += 1;
        let u = exact_upper(&g, &cycle, &top.piece);
        if u.cmp(&lower_fr) == Ordering::Greater
            && refined
                .as_ref()
                .is_none_or(|r| u.cmp(r) == Ordering::Greater)
        {
            refined = Some(u);
        }
        next = heap.pop();
    }
    let refined = refined.map(|u| u.to_rational());
    match [refined, rest].into_iter().flatten().max() {
        Some(u) if u > lower => Directed {
            lower,
            upper: u,
            method,
        },
        // every piece is within the lower bound: the value is exact
        _ => exact_value(lower, method),
    }
}

/// The exact counterpart of a piece's upper bound (`min over its hint
/// edges, or all edges, of max over corners of d(corner, s)`), on unreduced
/// fractions (compared without reducing; the caller reduces the one kept).
/// Over all edges, only those whose certified lower bound (the largest
/// over the corners of [`Cycle::nearest_bounds`]' per-edge lower bound) is
/// at most the binary64 upper bound of the minimum are measured exactly:
/// the others are certainly above it, so the minimum is the same.
fn exact_upper(g: &Dist<'_>, c: &Cycle, piece: &Piece) -> Fraction {
    let corners: Vec<Fr2> = piece.corners.iter().map(fr2).collect();
    let max = |a: Fraction, b: Fraction| if b.cmp(&a) == Ordering::Greater { b } else { a };
    let min = |a: Fraction, b: Fraction| if b.cmp(&a) == Ordering::Less { b } else { a };
    let measure = |i: usize| {
        let (a, b) = (&c.fr[i], &c.fr[c.next(i)]);
        corners
            .iter()
            .map(|p| g.m.seg_dist2_fr(p, a, b))
            .reduce(max)
            .unwrap_or_else(Fraction::zero)
    };
    if !piece.hints.is_empty() {
        return piece
            .hints
            .iter()
            .map(|&i| measure(i))
            .reduce(min)
            .unwrap_or_else(Fraction::zero);
    }
    let apx: Vec<Approx> = piece.corners.iter().map(Approx::of).collect();
    let ub = c.min_max_dist2_all(&g.mf, &apx);
    (0..c.len())
        .filter(|&i| {
            let (a, b) = (&c.apx[i], &c.apx[c.next(i)]);
            let lower = apx
                .iter()
                .map(|p| g.mf.seg_dist2(p, a, b).0.max(c.edge_lower(i, p)))
                .fold(0.0f64, f64::max);
            super::approx::not_above(lower, ub)
        })
        .map(measure)
        .reduce(min)
        .unwrap_or_else(Fraction::zero)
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

    /// The square [0,8]^2, counter-clockwise from the origin.
    fn square8() -> [P2; 4] {
        [p(0, 0), p(8, 0), p(8, 8), p(0, 8)]
    }

    /// The square [0,8]^2 with a notch cut from its top edge: `notch` lists
    /// the notch's corners from right to left, (x, 8) first and last.
    fn notched_from_the_top(notch: &[P2]) -> Vec<P2> {
        let [a, b, c, d] = square8();
        let mut v = vec![a, b, c];
        v.extend_from_slice(notch);
        v.push(d);
        v
    }

    #[test]
    fn notch_is_found_by_subdivision() {
        // E: the square [0,8]^2; C: the square with a rectangular notch
        // [3,5] x [4,8] cut from the top. The farthest point of E from C is
        // (4, 8), at distance 1 (to the notch's walls x = 3 and x = 5), and
        // also (4, y) for y in [5, 8]: a ridge, yet the bound is exact since
        // the corners on the ridge realise it.
        let m = floor_metric();
        let e = square8();
        let c = notched_from_the_top(&[p(5, 8), p(5, 4), p(3, 4), p(3, 8)]);
        let d = exact_to_candidate(&m, &c, false, &e, 1000, None);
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
        let e = square8();
        let c = notched_from_the_top(&[p(6, 8), p(4, 2), p(2, 8)]);
        let d = exact_to_candidate(&m, &c, false, &e, 2000, None);
        // distance from (4, 8) to the line through (4, 2) and (6, 8):
        // |(2, 6) x (0, 6)| / |(2, 6)| = 12 / sqrt 40, squared 144 / 40
        let want = Rational::new(144.into(), 40.into());
        assert!(d.lower <= want && want <= d.upper, "{d:?}");
        assert_eq!(d.lower, want);
    }

    /// Self-intersecting loops: integer points around the square
    /// [0,8]^2, in a shuffled order.
    fn tangled_loops(count: usize) -> Vec<Vec<P2>> {
        let mut next = crate::rng::small_ints(0x7a9e);
        (0..count)
            .map(|k| {
                let n = 4 + k % 9;
                let mut pts: Vec<P2> = (0..n).map(|_| p(next(13) - 2, next(13) - 2)).collect();
                pts.dedup();
                pts
            })
            .filter(|c| c.len() >= 3)
            .collect()
    }

    #[test]
    fn shared_pieces_give_the_same_distance() {
        // the trapezoids handed over by the areas' decomposition are the
        // ones computed here otherwise
        let m = floor_metric();
        let e = square8();
        for c in tangled_loops(60) {
            let (areas, shared) = decompose(&c, &e, true, true).unwrap();
            let (none, alone) = decompose(&c, &e, false, true).unwrap();
            assert!(areas.is_some() && none.is_none());
            assert_eq!(shared.len(), alone.len());
            for (a, b) in shared.iter().zip(&alone) {
                assert_eq!((&a.corners, &a.hints), (&b.corners, &b.hints));
            }
            let with = exact_to_candidate(&m, &c, false, &e, 300, Some((shared, false)));
            let without = exact_to_candidate(&m, &c, false, &e, 300, None);
            assert_eq!((&with.lower, &with.upper), (&without.lower, &without.upper));
            assert_eq!(with.method, without.method);
        }
    }

    #[test]
    fn bounded_work_intervals_contain_the_distance() {
        // Lazy starting pieces (a tiny eager limit) and tiny budgets: the
        // certified interval may widen, but must contain the value found
        // with a large budget, and every interval must bound the largest
        // distance to C over a grid of points of E (a lower estimate).
        let m = floor_metric();
        let g = Dist::new(&m);
        let e = square8();
        let grid: Vec<P2> = (0..=16)
            .flat_map(|i| (0..=16).map(move |j| P2::new(rat(i) / rat(2), rat(j) / rat(2))))
            .collect();
        let (mut lazy_runs, mut widened) = (0, 0);
        for c in tangled_loops(24) {
            let cycle = Cycle::new(c.clone());
            let floor = largest_d2(&grid, |q| d2_candidate(&g, &cycle, q));
            let reference = exact_to_candidate(&m, &c, false, &e, 1500, None);
            assert!(reference.lower <= reference.upper);
            assert!(floor <= reference.upper, "{c:?}");
            for (budget, eager) in [(0, 0), (3, 1), (20, 2), (200, 5), (2000, 1000)] {
                let pieces = decompose(&c, &e, false, true).unwrap().1;
                let lazy = pieces.len() > eager;
                let work = Work {
                    splits: budget,
                    eager,
                };
                let d = exact_to_candidate(&m, &c, false, &e, work, Some((pieces, false)));
                assert!(d.lower <= d.upper, "{c:?}");
                assert!(floor <= d.upper, "{c:?} {budget} {eager}");
                assert!(d.lower <= reference.upper && reference.lower <= d.upper);
                if reference.lower == reference.upper {
                    assert!(d.lower <= reference.lower && reference.upper <= d.upper);
                }
                lazy_runs += usize::from(lazy);
                widened += usize::from(d.upper > reference.upper);
            }
        }
        assert!(lazy_runs > 30 && widened > 3, "{lazy_runs} {widened}");
    }

    #[test]
    fn pieces_of_the_exact_region_alone_give_intervals_containing_the_distance() {
        // What a candidate beyond the crossing limit gets: the subdivision
        // from the exact region's own trapezoids. Its interval must contain
        // the value found from the decomposition's pieces (when that one is
        // exact), whatever the budget.
        let m = floor_metric();
        let e = square8();
        let (mut exact_refs, mut checked) = (0, 0);
        for c in tangled_loops(40) {
            let reference = exact_to_candidate(&m, &c, false, &e, 3000, None);
            for budget in [0, 10, 300, 3000] {
                let d =
                    exact_to_candidate(&m, &c, false, &e, budget, Some((region_pieces(&e), true)));
                assert!(d.lower <= d.upper, "{c:?}");
                assert!(
                    d.lower <= reference.upper && reference.lower <= d.upper,
                    "{c:?}"
                );
                if reference.lower == reference.upper {
                    assert!(d.lower <= reference.lower && reference.lower <= d.upper);
                }
                checked += 1;
            }
            exact_refs += usize::from(reference.lower == reference.upper);
        }
        assert!(checked > 100 && exact_refs > 5, "{checked} {exact_refs}");
    }

    /// Random loops for the property tests: `n` points on integer
    /// coordinates scaled by `1/s`, with every `k`-th point pushed out by
    /// `far` (spikes) when `far > 1`.
    #[cfg(feature = "proptest")]
    fn loop_of(raw: &[(i32, i32)], s: i32, k: usize, far: i64) -> Vec<P2> {
        let mut pts: Vec<P2> = raw
            .iter()
            .enumerate()
            .map(|(i, &(x, y))| {
                let f = if far > 1 && k > 0 && i % k == 0 {
                    far
                } else {
                    1
                };
                P2::new(
                    Rational::new((i64::from(x) * f).into(), i64::from(s).into()),
                    Rational::new((i64::from(y) * f).into(), i64::from(s).into()),
                )
            })
            .collect();
        pts.dedup();
        while pts.len() > 1 && pts.first() == pts.last() {
            pts.pop();
        }
        pts
    }

    #[cfg(feature = "proptest")]
    mod property {
        use super::*;
        use crate::oracle::edge_index::scanning;
        use crate::oracle::geom::{in_candidate, winding};
        use proptest::prelude::*;

        fn tilted() -> Metric {
            use crate::kernel::constructions::{Chart, Plane};
            use crate::kernel::Point3;
            let q = |x: i64, y: i64| {
                Point3::new(
                    rat(x),
                    rat(y),
                    Rational::new((2 * x - 3 * y).into(), 7.into()),
                )
            };
            Metric::of(&Chart::new(Plane::through(&q(0, 0), &q(1, 0), &q(0, 1))).unwrap())
        }

        fn pts() -> impl Strategy<Value = Vec<(i32, i32)>> {
            proptest::collection::vec((-40i32..40, -40i32..40), 3..60)
        }

        proptest! {
            #![proptest_config(ProptestConfig {
                cases: 96,
                failure_persistence: None,
                ..ProptestConfig::default()
            })]

            /// The indexed queries against independent exact scans: the
            /// winding number, membership and the distance to the candidate
            /// region, each computed from the rationals over every edge
            /// (`geom`, no filter, no index).
            #[test]
            fn indexed_distances_are_the_exact_scans(
                raw in pts(), s in 1i32..9, k in 0usize..5, far in 1i64..1_000_000_000,
                probes in proptest::collection::vec((-90i32..90, -90i32..90), 1..12),
            ) {
                let m = tilted();
                let g = Dist::new(&m);
                let c = loop_of(&raw, s, k, far);
                prop_assume!(c.len() >= 3);
                let cycle = Cycle::new(c.clone());
                for &(x, y) in &probes {
                    let q = P2::new(Rational::new(x.into(), 3.into()), Rational::new(y.into(), 2.into()));
                    let qa = Approx::of(&q);
                    prop_assert_eq!(cycle.winding(&q, &qa), winding(&c, &q));
                    prop_assert_eq!(cycle.in_candidate(&q, &qa), in_candidate(&c, &q));
                    let want = if winding(&c, &q) != 0 {
                        Rational::zero()
                    } else {
                        (0..c.len())
                            .map(|i| m.seg_dist2(&q, &c[i], &c[(i + 1) % c.len()]))
                            .min()
                            .unwrap()
                    };
                    prop_assert_eq!(d2_candidate(&g, &cycle, &q), want);
                }
            }

            /// The whole E -> C search with the index and with every
            /// query a plain scan: the same certified interval, the same
            /// splits; and it contains the distance at the exact region's
            /// vertices (a lower estimate) and the farthest probe points.
            #[test]
            fn indexed_search_is_the_scanned_search(
                raw in pts(), s in 1i32..9, k in 0usize..5, far in 1i64..1000,
                budget in 0usize..400,
            ) {
                let m = tilted();
                let g = Dist::new(&m);
                let e = square8();
                let c = loop_of(&raw, s, k, far);
                prop_assume!(c.len() >= 3);
                let indexed = exact_to_candidate(&m, &c, false, &e, budget, None);
                let scanned = scanning(|| exact_to_candidate(&m, &c, false, &e, budget, None));
                prop_assert_eq!(&indexed.lower, &scanned.lower);
                prop_assert_eq!(&indexed.upper, &scanned.upper);
                prop_assert_eq!(indexed.method, scanned.method);
                prop_assert!(indexed.lower <= indexed.upper);
                let cycle = Cycle::new(c.clone());
                for i in 0..=8 {
                    for j in 0..=8 {
                        let q = P2::new(rat(i), rat(j));
                        prop_assert!(d2_candidate(&g, &cycle, &q) <= indexed.upper);
                    }
                }
                let ce = candidate_to_exact(&m, &c, &e);
                let ce_scan = scanning(|| candidate_to_exact(&m, &c, &e));
                prop_assert_eq!(ce.lower, ce_scan.lower);
            }
        }
    }

    #[test]
    fn segment_exact_region() {
        let m = floor_metric();
        let e = [p(0, 0), p(8, 0)];
        // a square covering the first part of the segment
        let c = [p(-1, -1), p(3, -1), p(3, 1), p(-1, 1)];
        let d = exact_to_candidate(&m, &c, false, &e, 1000, None);
        assert_eq!(d.lower, rat(25));
        assert_eq!(d.upper, rat(25));
    }
}
