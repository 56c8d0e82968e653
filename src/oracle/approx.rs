//! Floating-point filters of the oracle's exact geometry.
//!
//! The oracle's loops are exact chart points (`Point2<Rational>`): the exact
//! answer's vertices, with long numerators and denominators, and the
//! candidate's, usually binary64 values. Deciding every predicate of a
//! check on those rationals makes the quadratic parts of the check (the
//! simplicity test, the edge pairs of the slab decomposition, the distance
//! of a point to the nearest edge) cost a big-integer product per pair.
//!
//! Here every point gets, once, an enclosure of each coordinate (a binary64
//! interval, [`Interval::of_rational`]); an edge gets the box of its two
//! endpoints. Predicates are evaluated on the enclosures first, with
//! outward-rounded interval arithmetic, and only a result the intervals
//! cannot decide is recomputed from the exact values:
//!
//! * two edges whose boxes are disjoint (strictly, on the enclosures) have
//!   no common point;
//! * `orient2d` and comparisons of coordinates take the interval's sign
//!   when it has one;
//! * the nearest edge to a point: each edge's squared distance is enclosed,
//!   and only the edges whose lower bound does not exceed the smallest upper
//!   bound are measured exactly (the others are certainly farther).
//!
//! So every answer is the exact one, bit for bit, whatever the filters
//! decide; the filters only choose which exact computations are needed.

use super::edge_index::EdgeIndex;
use super::geom::{fr2, Fr2, Metric, P2, P3};
use crate::kernel::{Fraction, Interval, Rational, Sign};
use std::cmp::Ordering;

/// Enclosures of a chart point's coordinates.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Approx {
    pub x: Interval,
    pub y: Interval,
}

impl Approx {
    pub(crate) fn of(p: &P2) -> Approx {
        Approx {
            x: Interval::of_rational(&p.x),
            y: Interval::of_rational(&p.y),
        }
    }
}

/// The enclosures of a list of points.
pub(crate) fn approx_all(pts: &[P2]) -> Vec<Approx> {
    pts.iter().map(Approx::of).collect()
}

/// An enclosure of the box of a segment.
#[derive(Debug, Clone, Copy)]
pub(crate) struct EdgeBox {
    lo: [f64; 2],
    hi: [f64; 2],
}

impl EdgeBox {
    pub(crate) fn of(a: &Approx, b: &Approx) -> EdgeBox {
        EdgeBox {
            lo: [a.x.lo.min(b.x.lo), a.y.lo.min(b.y.lo)],
            hi: [a.x.hi.max(b.x.hi), a.y.hi.max(b.y.hi)],
        }
    }

    /// The smallest box holding both.
    pub(crate) fn union(&self, o: &EdgeBox) -> EdgeBox {
        EdgeBox {
            lo: [self.lo[0].min(o.lo[0]), self.lo[1].min(o.lo[1])],
            hi: [self.hi[0].max(o.hi[0]), self.hi[1].max(o.hi[1])],
        }
    }

    /// The box holding nothing (the neutral element of [`EdgeBox::union`]).
    pub(crate) fn empty() -> EdgeBox {
        EdgeBox {
            lo: [f64::INFINITY; 2],
            hi: [f64::NEG_INFINITY; 2],
        }
    }

    /// The low end along axis `k` (0: x, 1: y).
    pub(crate) fn lo_k(&self, k: usize) -> f64 {
        self.lo[k & 1]
    }

    /// The high end along axis `k` (0: x, 1: y).
    pub(crate) fn hi_k(&self, k: usize) -> f64 {
        self.hi[k & 1]
    }

    /// True only when the two segments certainly have no common point.
    pub(crate) fn apart(&self, o: &EdgeBox) -> bool {
        self.hi[0] < o.lo[0] || o.hi[0] < self.lo[0] || self.hi[1] < o.lo[1] || o.hi[1] < self.lo[1]
    }
}

/// A binary64 value at most `x` (for `x >= 0` computed with one rounding):
/// four ulps below, and below the normal range by its smallest step.
fn below(x: f64) -> f64 {
    (x * (1.0 - 4.0 * f64::EPSILON) - f64::MIN_POSITIVE).max(0.0)
}

impl EdgeBox {
    /// A lower bound of the squared *chart* distance from the point `p` to
    /// the box (zero when they overlap). The receiver chart is the
    /// projection along a coordinate axis, so a chart displacement lifts to
    /// a plane displacement with the same two coordinates and one more:
    /// plane distances are never shorter than chart distances, and this is
    /// a lower bound of the squared plane distance to the segment too.
    pub(crate) fn dist2_lower(&self, p: &Approx) -> f64 {
        let gap = |lo: f64, hi: f64, plo: f64, phi: f64| below((lo - phi).max(plo - hi).max(0.0));
        let dx = gap(self.lo[0], self.hi[0], p.x.lo, p.x.hi);
        let dy = gap(self.lo[1], self.hi[1], p.y.lo, p.y.hi);
        below(below(dx * dx) + below(dy * dy))
    }
}

/// A closed cycle of exact chart points with the enclosures of its points
/// and edges (edge `i` runs from point `i` to point `i + 1`, cyclically).
#[derive(Debug, Clone)]
pub(crate) struct Cycle {
    pub pts: Vec<P2>,
    pub apx: Vec<Approx>,
    pub boxes: Vec<EdgeBox>,
    /// The points as unreduced fractions, for exact distances.
    pub fr: Vec<Fr2>,
    /// The hierarchy of the edge boxes, for the local queries.
    index: EdgeIndex,
    /// Per edge: the enclosure of its chart direction `b - a`, and an upper
    /// bound of its squared chart length (for [`Cycle::line_lower`]).
    lines: Vec<(Interval, Interval, f64)>,
}

impl Cycle {
    pub(crate) fn new(pts: Vec<P2>) -> Cycle {
        let apx = approx_all(&pts);
        let n = apx.len();
        let boxes: Vec<EdgeBox> = (0..n)
            .map(|i| EdgeBox::of(&apx[i], &apx[(i + 1) % n]))
            .collect();
        let fr = pts.iter().map(fr2).collect();
        let index = EdgeIndex::new(&boxes);
        let lines = (0..n)
            .map(|i| {
                let (a, b) = (&apx[i], &apx[(i + 1) % n]);
                let (dx, dy) = (b.x.sub(a.x), b.y.sub(a.y));
                (dx, dy, dx.mul(dx).add(dy.mul(dy)).hi)
            })
            .collect();
        Cycle {
            pts,
            apx,
            boxes,
            fr,
            index,
            lines,
        }
    }

    pub(crate) fn len(&self) -> usize {
        self.pts.len()
    }

    /// The point after `i`, cyclically.
    pub(crate) fn next(&self, i: usize) -> usize {
        (i + 1) % self.pts.len()
    }
}

/// `orient2d(a, b, c)`, filtered by the enclosures of the three points.
pub(crate) fn orient2d_f(a: (&P2, &Approx), b: (&P2, &Approx), c: (&P2, &Approx)) -> Sign {
    let (ia, ib, ic) = (a.1, b.1, c.1);
    let d =
        ib.x.sub(ia.x)
            .mul(ic.y.sub(ia.y))
            .sub(ib.y.sub(ia.y).mul(ic.x.sub(ia.x)));
    match d.sign() {
        Some(s) => s,
        None => super::geom::orient2d_fr(a.0, b.0, c.0),
    }
}

/// Compares two exact numbers, filtered by their enclosures.
pub(crate) fn cmp_f(a: (&Rational, Interval), b: (&Rational, Interval)) -> Ordering {
    if a.1.hi < b.1.lo {
        Ordering::Less
    } else if a.1.lo > b.1.hi {
        Ordering::Greater
    } else {
        a.0.cmp(b.0)
    }
}

fn between_f(a: (&Rational, Interval), b: (&Rational, Interval), c: (&Rational, Interval)) -> bool {
    let (ac, cb) = (cmp_f(a, c), cmp_f(c, b));
    (ac != Ordering::Greater && cb != Ordering::Greater)
        || (cmp_f(b, c) != Ordering::Greater && cmp_f(c, a) != Ordering::Greater)
}

/// Whether `p` lies on the closed segment `a b` (as `geom::on_segment`).
pub(crate) fn on_segment_f(a: (&P2, &Approx), b: (&P2, &Approx), p: (&P2, &Approx)) -> bool {
    between_f((&a.0.x, a.1.x), (&b.0.x, b.1.x), (&p.0.x, p.1.x))
        && between_f((&a.0.y, a.1.y), (&b.0.y, b.1.y), (&p.0.y, p.1.y))
        && orient2d_f(a, b, p) == Sign::Zero
}

/// Whether the closed segments `a b` and `c d` have a common point (as
/// `geom::segments_meet`), filtered.
pub(crate) fn segments_meet_f(
    a: (&P2, &Approx),
    b: (&P2, &Approx),
    c: (&P2, &Approx),
    d: (&P2, &Approx),
) -> bool {
    super::geom::segments_meet_by(a, b, c, d, orient2d_f, on_segment_f)
}

impl Cycle {
    fn at(&self, i: usize) -> (&P2, &Approx) {
        (&self.pts[i], &self.apx[i])
    }

    /// Whether edges `i` and `j` have a common point.
    pub(crate) fn edges_meet(&self, i: usize, j: usize) -> bool {
        !self.boxes[i].apart(&self.boxes[j])
            && segments_meet_f(
                self.at(i),
                self.at(self.next(i)),
                self.at(j),
                self.at(self.next(j)),
            )
    }

    /// The winding number around `p` (as `geom::winding`), filtered. Only
    /// the edges whose boxes the rightward ray from `p` can meet are
    /// examined (through the edge index); the others count nothing.
    pub(crate) fn winding(&self, p: &P2, pa: &Approx) -> i64 {
        // An edge wholly above or below p, or wholly left of it, counts
        // nothing under the exact rule below (it needs one end at or
        // below p and the other above, and p on the edge's left when it
        // rises, on its right when it falls); so does every edge of a node
        // whose box is so.
        let off_ray = |bx: &EdgeBox| bx.lo[1] > pa.y.hi || bx.hi[1] < pa.y.lo || bx.hi[0] < pa.x.lo;
        let py = (&p.y, pa.y);
        let mut w = 0i64;
        self.index.search(
            &mut w,
            |_, bx| (!off_ray(bx)).then_some(0.0),
            |w, i| {
                if off_ray(&self.boxes[i]) {
                    return;
                }
                let j = self.next(i);
                let (a, b) = (self.at(i), self.at(j));
                let ay = (&a.0.y, a.1.y);
                let by = (&b.0.y, b.1.y);
                if cmp_f(ay, py) != Ordering::Greater {
                    if cmp_f(by, py) == Ordering::Greater
                        && orient2d_f(a, b, (p, pa)) == Sign::Positive
                    {
                        *w += 1;
                    }
                } else if cmp_f(by, py) != Ordering::Greater
                    && orient2d_f(a, b, (p, pa)) == Sign::Negative
                {
                    *w -= 1;
                }
            },
        );
        w
    }

    /// Whether `p` lies on the trace (as `geom::on_trace`); only the edges
    /// whose boxes hold `p` are examined.
    pub(crate) fn on_trace(&self, p: &P2, pa: &Approx) -> bool {
        let outside = |bx: &EdgeBox| {
            bx.hi[0] < pa.x.lo || bx.lo[0] > pa.x.hi || bx.hi[1] < pa.y.lo || bx.lo[1] > pa.y.hi
        };
        match self.len() {
            0 => false,
            1 => &self.pts[0] == p,
            _ => {
                let mut found = false;
                self.index.search(
                    &mut found,
                    |found, bx| (!*found && !outside(bx)).then_some(0.0),
                    |found, i| {
                        if !*found
                            && !outside(&self.boxes[i])
                            && on_segment_f(self.at(i), self.at(self.next(i)), (p, pa))
                        {
                            *found = true;
                        }
                    },
                );
                found
            }
        }
    }

    /// Membership in the candidate region (as `geom::in_candidate`).
    pub(crate) fn in_candidate(&self, p: &P2, pa: &Approx) -> bool {
        (self.len() >= 3 && self.winding(p, pa) != 0) || self.on_trace(p, pa)
    }

    /// Membership in a convex region given counter-clockwise (as
    /// `model::polygon::contains`), filtered.
    pub(crate) fn contains(&self, p: &P2, pa: &Approx) -> bool {
        match self.len() {
            0..=2 => crate::model::polygon::contains(&self.pts, p),
            n => (0..n)
                .all(|i| orient2d_f(self.at(i), self.at(self.next(i)), (p, pa)) != Sign::Negative),
        }
    }

    /// The smallest exact squared distance from `p` to an edge of the cycle,
    /// with the first edge attaining it: every candidate of
    /// [`Cycle::near_candidates`] measured exactly (the reference of
    /// [`Cycle::nearest_dist2`] in the tests).
    #[cfg(test)]
    pub(crate) fn nearest_edge(
        &self,
        m: &Metric,
        mf: &MetricF,
        p: &P2,
        pa: &Approx,
    ) -> Option<(Rational, usize)> {
        let pf = fr2(p);
        let mut near = self.near_candidates(mf, pa);
        near.sort_unstable();
        near.into_iter()
            .map(|i| (m.seg_dist2_fr(&pf, &self.fr[i], &self.fr[self.next(i)]), i))
            .reduce(|a, b| {
                if b.0.cmp(&a.0) == Ordering::Less {
                    b
                } else {
                    a
                }
            })
            .map(|(d, i)| (d.to_rational(), i))
    }

    /// A lower bound of the squared *chart* distance from `p` to the line
    /// of edge `i` (0 when the enclosures cannot tell it from 0): the
    /// cross product `(b - a) x (p - a)` away from zero, squared, over an
    /// upper bound of `|b - a|^2`, every step rounded down. Cheaper than
    /// [`MetricF::seg_dist2`], and like [`EdgeBox::dist2_lower`] a lower
    /// bound of the squared plane distance to the segment too (the line is
    /// nearer than the segment, the chart shorter than the plane).
    pub(crate) fn line_lower(&self, i: usize, pa: &Approx) -> f64 {
        let (dx, dy, len2) = self.lines[i];
        if !(len2 > 0.0 && len2.is_finite()) {
            return 0.0;
        }
        let a = &self.apx[i];
        let c = dx.mul(pa.y.sub(a.y)).sub(dy.mul(pa.x.sub(a.x)));
        let m = if !c.is_finite() {
            return 0.0;
        } else if c.lo > 0.0 {
            c.lo
        } else if c.hi < 0.0 {
            -c.hi
        } else {
            return 0.0;
        };
        let q = below(below(m * m) / len2);
        if q.is_finite() {
            q
        } else {
            0.0
        }
    }

    /// The cheap lower bound of the squared distance from `p` to edge `i`:
    /// the larger of its box's and its line's.
    pub(crate) fn edge_lower(&self, i: usize, pa: &Approx) -> f64 {
        self.boxes[i].dist2_lower(pa).max(self.line_lower(i, pa))
    }

    /// The edges that may be the nearest to `p`: those whose lower bound
    /// (the larger of [`Cycle::edge_lower`] and [`MetricF::seg_dist2`]'s)
    /// does not exceed the smallest upper bound over every edge. Every edge
    /// at the exact minimum distance is among them.
    fn near_candidates(&self, mf: &MetricF, pa: &Approx) -> Vec<usize> {
        let best_hi = self.nearest_bounds(mf, pa, &[]).1;
        let mut out = Vec::new();
        self.index.search(
            &mut out,
            |_, bx| (bx.dist2_lower(pa) <= best_hi).then_some(0.0),
            |out, i| {
                if self.boxes[i].dist2_lower(pa) > best_hi {
                    return;
                }
                let bl = self.edge_lower(i, pa);
                if bl > best_hi {
                    return;
                }
                let lo = mf.seg_dist2(pa, &self.apx[i], &self.apx[self.next(i)]).0;
                if lo.max(bl) <= best_hi {
                    out.push(i);
                }
            },
        );
        out
    }

    /// The smallest exact squared distance from `p` to an edge of the
    /// cycle (the value of [`Cycle::nearest_edge`], without the edge),
    /// measuring exactly fewer edges when `p` is far. Of the candidates
    /// the enclosures leave, an edge whose projection parameter is
    /// certainly beyond its end `b` (`t > l`) is at the distance of `b`,
    /// so no nearer than the next edge, which starts at `b`; one certainly
    /// before its start is no nearer than the previous edge. Such an edge
    /// is left out unless its neighbour is dominated the other way (then
    /// the two share the nearest vertex). An edge at the minimum left out
    /// has its dominating neighbour at the minimum too (so a candidate),
    /// along a chain in one direction that ends at an edge kept; so the
    /// minimum over the edges kept is the minimum over all (and every
    /// candidate is measured if none is kept). Seen from afar, where the
    /// enclosures cannot order the distances of most edges, only the one or
    /// two edges facing `p` are measured exactly.
    pub(crate) fn nearest_dist2(
        &self,
        m: &Metric,
        mf: &MetricF,
        p: &P2,
        pa: &Approx,
    ) -> Option<Rational> {
        let n = self.len();
        if n == 0 {
            return None;
        }
        let near = self.near_candidates(mf, pa);
        let along = |i: usize| mf.along(pa, &self.apx[i], &self.apx[self.next(i)]);
        let beyond = |i: usize| {
            let (t, l) = along(i);
            t.is_finite() && l.is_finite() && t.lo > l.hi
        };
        let before = |i: usize| {
            let (t, _) = along(i);
            t.is_finite() && t.hi < 0.0
        };
        let dominated = |i: usize| {
            let (next, prev) = (self.next(i), (i + n - 1) % n);
            (beyond(i) && !before(next)) || (before(i) && !beyond(prev))
        };
        let kept: Vec<usize> = near.iter().copied().filter(|&i| !dominated(i)).collect();
        let measured = if kept.is_empty() { near } else { kept };
        let pf = fr2(p);
        measured
            .iter()
            .map(|&i| m.seg_dist2_fr(&pf, &self.fr[i], &self.fr[self.next(i)]))
            .reduce(|a, b| if b.cmp(&a) == Ordering::Less { b } else { a })
            .map(|d| d.to_rational())
    }

    /// Certified binary64 bounds on the squared distance from `p` to the
    /// nearest edge, and that edge:
    ///
    /// * `lower = min over every edge e of max(box(e), line(e))`, where
    ///   `box(e)` is [`Cycle::edge_lower`] (the lower bounds of the
    ///   distances to e's box and to its line in the chart) and `line(e)`
    ///   the lower bound of [`MetricF::seg_dist2`];
    /// * `upper = min over every edge of its upper bound`, with the first
    ///   edge (by index) attaining it (`None` when every upper bound is
    ///   infinite).
    ///
    /// Both are minima over every edge, whatever the order the edges are
    /// measured in: the edges of `first` (likely near ones) are measured
    /// first, then the index is searched nearest box first, and an edge or
    /// node whose box lies beyond the smallest upper bound found is skipped
    /// (its bounds are at least its box's, so it could attain neither
    /// minimum). Near the query only a few leaves are visited.
    pub(crate) fn nearest_bounds(
        &self,
        mf: &MetricF,
        pa: &Approx,
        first: &[usize],
    ) -> (f64, f64, Option<usize>) {
        struct Best {
            lo: f64,
            hi: f64,
            edge: Option<usize>,
        }
        let mut best = Best {
            lo: f64::INFINITY,
            hi: f64::INFINITY,
            edge: None,
        };
        let measure = |b: &mut Best, i: usize| {
            if self.boxes[i].dist2_lower(pa) > b.hi {
                return;
            }
            let bl = self.edge_lower(i, pa);
            if bl > b.hi {
                return;
            }
            let (lo, hi) = mf.seg_dist2(pa, &self.apx[i], &self.apx[self.next(i)]);
            b.lo = b.lo.min(lo.max(bl));
            let earlier = b.edge.is_some_and(|e| i < e);
            if hi < b.hi || (hi == b.hi && earlier) {
                b.hi = hi;
                b.edge = Some(i);
            }
        };
        for &i in first {
            if i < self.len() {
                measure(&mut best, i);
            }
        }
        self.index.search(
            &mut best,
            |b, bx| {
                let d = bx.dist2_lower(pa);
                (d <= b.hi).then_some(d)
            },
            measure,
        );
        (best.lo, best.hi, best.edge)
    }

    /// `min over every edge s of max over the corners of d(corner, s)^2`,
    /// on enclosures (the upper ends): a certified upper bound of the
    /// squared distance to the cycle's trace over a convex piece with
    /// these corners (infinite with no edge). The same value as a scan
    /// over every edge: the index skips the nodes whose boxes are farther
    /// from some corner than the best value found (each of their edges
    /// would give more).
    pub(crate) fn min_max_dist2_all(&self, mf: &MetricF, corners: &[Approx]) -> f64 {
        let far = |bx: &EdgeBox| {
            corners
                .iter()
                .map(|p| bx.dist2_lower(p))
                .fold(0.0f64, f64::max)
        };
        let far_edge = |i: usize| {
            corners
                .iter()
                .map(|p| self.edge_lower(i, p))
                .fold(0.0f64, f64::max)
        };
        let mut best = f64::INFINITY;
        self.index.search(
            &mut best,
            |b, bx| {
                let d = far(bx);
                (d <= *b).then_some(d)
            },
            |b, i| {
                if far(&self.boxes[i]) > *b || far_edge(i) > *b {
                    return;
                }
                let (a, c) = (&self.apx[i], &self.apx[self.next(i)]);
                let v = corners
                    .iter()
                    .map(|p| mf.seg_dist2(p, a, c).1)
                    .fold(0.0f64, f64::max);
                *b = b.min(v);
            },
        );
        best
    }
}

/// The receiver plane's metric ([`Metric`]) on enclosures.
#[derive(Debug, Clone, Copy)]
pub(crate) struct MetricF {
    g11: Interval,
    g12: Interval,
    g22: Interval,
}

impl MetricF {
    pub(crate) fn of(m: &Metric) -> MetricF {
        let [g11, g12, g22] = m.coefficients().map(Interval::of_rational);
        MetricF { g11, g12, g22 }
    }

    fn dot(&self, a: (Interval, Interval), b: (Interval, Interval)) -> Interval {
        let cross = a.0.mul(b.1).add(a.1.mul(b.0));
        self.g11
            .mul(a.0.mul(b.0))
            .add(self.g12.mul(cross))
            .add(self.g22.mul(a.1.mul(b.1)))
    }

    /// Enclosures of `t = (p - a) . (b - a)` and `l = |b - a|^2`: the
    /// projection of `p` on the segment's line is `a + (t / l) (b - a)`.
    pub(crate) fn along(&self, p: &Approx, a: &Approx, b: &Approx) -> (Interval, Interval) {
        let ab = (b.x.sub(a.x), b.y.sub(a.y));
        let ap = (p.x.sub(a.x), p.y.sub(a.y));
        (self.dot(ap, ab), self.dot(ab, ab))
    }

    /// Bounds `(lower, upper)` on the squared distance from `p` to the
    /// closed segment `a b`. The upper bound is the one of the case the
    /// enclosures decide, else the smaller squared endpoint distance (never
    /// below the true distance); the lower bound is the distance to the
    /// line (never above it), or 0.
    pub(crate) fn seg_dist2(&self, p: &Approx, a: &Approx, b: &Approx) -> (f64, f64) {
        let ab = (b.x.sub(a.x), b.y.sub(a.y));
        let ap = (p.x.sub(a.x), p.y.sub(a.y));
        let bp = (p.x.sub(b.x), p.y.sub(b.y));
        let l = self.dot(ab, ab);
        let t = self.dot(ap, ab);
        let nap = self.dot(ap, ap);
        let nbp = self.dot(bp, bp);
        let line = if l.lo > 0.0 {
            nap.sub(t.mul(t).div(l))
        } else {
            Interval::ENTIRE
        };
        let lower = if line.is_finite() {
            line.lo.max(0.0)
        } else {
            0.0
        };
        let upper = if l.hi == 0.0 || t.hi <= 0.0 {
            nap.hi
        } else if t.lo >= l.hi {
            nbp.hi
        } else if t.lo > 0.0 && t.hi < l.lo && line.is_finite() {
            line.hi
        } else {
            nap.hi.min(nbp.hi)
        };
        (lower, upper)
    }
}

/// Enclosures of a point's coordinates in space.
pub(crate) type Approx3 = [Interval; 3];

/// The enclosures of a list of points in space.
pub(crate) fn approx3_all(pts: &[P3]) -> Vec<Approx3> {
    pts.iter()
        .map(|p| [&p.x, &p.y, &p.z].map(Interval::of_rational))
        .collect()
}

/// The smallest exact squared distance from `p` to a point of `to` (`None`
/// when `to` is empty); only the points the enclosures cannot rule out are
/// measured exactly.
pub(crate) fn nearest_point3(p: &P3, pa: &Approx3, to: &[P3], ta: &[Approx3]) -> Option<Rational> {
    let bounds: Vec<Interval> = ta
        .iter()
        .map(|q| {
            let d = [0, 1, 2].map(|k| pa[k].sub(q[k]));
            d[0].mul(d[0]).add(d[1].mul(d[1])).add(d[2].mul(d[2]))
        })
        .collect();
    let best_hi = bounds.iter().map(|b| b.hi).fold(f64::INFINITY, f64::min);
    // the few points left measured on unreduced fractions, the nearest one
    // reduced (the same value as `dist2_3`)
    let fr3 = |q: &P3| [&q.x, &q.y, &q.z].map(Fraction::from_rational);
    let pf = fr3(p);
    to.iter()
        .zip(&bounds)
        .filter(|(_, b)| b.lo <= best_hi)
        .map(|(q, _)| {
            let d = pf.iter().zip(fr3(q)).map(|(a, b)| a.sub(&b));
            d.map(|c| c.mul(&c))
                .reduce(|a, b| a.add(&b))
                .unwrap_or_else(Fraction::zero)
        })
        .reduce(|a, b| if b.cmp(&a) == Ordering::Less { b } else { a })
        .map(|d| d.to_rational())
}

/// `!(x > y)`: true also when either is NaN (the bound then prunes
/// nothing).
pub(crate) fn not_above(x: f64, y: f64) -> bool {
    x.partial_cmp(&y) != Some(Ordering::Greater)
}

/// Points in space sorted by the low ends of their x enclosures, for
/// [`nearest_point3_sorted`]: a sweep outward from the query's abscissa
/// meets the near points first and stops where the x gap alone exceeds
/// the nearest upper bound.
pub(crate) struct SortedPoints3 {
    order: Vec<usize>,
    /// `x.lo` of the points, in `order`.
    xlo: Vec<f64>,
    /// The widest x enclosure.
    width: f64,
}

impl SortedPoints3 {
    pub(crate) fn new(ta: &[Approx3]) -> SortedPoints3 {
        let mut order: Vec<usize> = (0..ta.len()).collect();
        order.sort_by(|&a, &b| ta[a][0].lo.total_cmp(&ta[b][0].lo).then(a.cmp(&b)));
        let xlo = order.iter().map(|&i| ta[i][0].lo).collect();
        let width = ta
            .iter()
            .map(|q| q[0].hi - q[0].lo)
            .fold(0.0f64, |w, d| if d > w { d } else { w });
        SortedPoints3 { order, xlo, width }
    }
}

/// [`nearest_point3`] by a sweep over `sorted` (the points of `to`): the
/// same value, measuring only the points whose x gap to `p` does not
/// already exceed the nearest upper bound found. A point left out is
/// certainly farther than that bound, so it is not the nearest and the
/// exact minimum over the points measured is the one over all.
pub(crate) fn nearest_point3_sorted(
    p: &P3,
    pa: &Approx3,
    to: &[P3],
    ta: &[Approx3],
    sorted: &SortedPoints3,
) -> Option<Rational> {
    let n = to.len();
    if n == 0 || !(sorted.width.is_finite() && pa[0].is_finite()) {
        return nearest_point3(p, pa, to, ta);
    }
    let bound = |q: &Approx3| {
        let d = [0, 1, 2].map(|k| pa[k].sub(q[k]));
        d[0].mul(d[0]).add(d[1].mul(d[1])).add(d[2].mul(d[2]))
    };
    // a lower bound of the squared x gap, from a lower bound of the gap
    let gap2 = |g: f64| {
        if g > 0.0 {
            below(below(g) * below(g))
        } else {
            0.0
        }
    };
    let start = sorted.xlo.partition_point(|&x| x < pa[0].lo);
    let mut best_hi = f64::INFINITY;
    let mut seen: Vec<(usize, f64)> = Vec::new();
    let (mut left, mut right) = (start, start);
    let (mut left_open, mut right_open) = (true, true);
    while left_open || right_open {
        if right_open {
            if right < n && not_above(gap2(sorted.xlo[right] - pa[0].hi), best_hi) {
                let i = sorted.order[right];
                let b = bound(&ta[i]);
                best_hi = best_hi.min(b.hi);
                seen.push((i, b.lo));
                right += 1;
            } else {
                right_open = false;
            }
        }
        if left_open {
            // each subtraction rounded down (`below`): a lower bound of the gap
            let g = (left > 0)
                .then(|| pa[0].lo - sorted.xlo[left - 1])
                .map_or(0.0, |g| {
                    if g > 0.0 {
                        below(g) - sorted.width
                    } else {
                        0.0
                    }
                });
            if left > 0 && not_above(gap2(g), best_hi) {
                left -= 1;
                let i = sorted.order[left];
                let b = bound(&ta[i]);
                best_hi = best_hi.min(b.hi);
                seen.push((i, b.lo));
            } else {
                left_open = false;
            }
        }
    }
    let fr3 = |q: &P3| [&q.x, &q.y, &q.z].map(Fraction::from_rational);
    let pf = fr3(p);
    seen.iter()
        .filter(|(_, lo)| *lo <= best_hi)
        .map(|&(i, _)| {
            let d = pf.iter().zip(fr3(&to[i])).map(|(a, b)| a.sub(&b));
            d.map(|c| c.mul(&c))
                .reduce(|a, b| a.add(&b))
                .unwrap_or_else(Fraction::zero)
        })
        .reduce(|a, b| if b.cmp(&a) == Ordering::Less { b } else { a })
        .map(|d| d.to_rational())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::constructions::{Chart, Plane};
    use crate::kernel::Point3;
    use crate::oracle::geom::{rat, segments_meet, winding};

    /// Points on a small grid of thirds (not binary64 values, so the
    /// enclosures are not points), with many exact ties: collinear
    /// triples, repeated points, touching segments.
    fn points(seed: u64, n: usize) -> Vec<P2> {
        let mut draw = crate::rng::small_ints(seed);
        let mut next = move || draw(7) - 3;
        (0..n)
            .map(|_| P2::new(Rational::new(next().into(), 3.into()), rat(next())))
            .collect()
    }

    fn tilted_metric() -> Metric {
        // the plane z = x/3 + y/5: its chart stretches both axes
        let p = |x: i64, y: i64| {
            Point3::new(
                rat(x),
                rat(y),
                Rational::new((5 * x + 3 * y).into(), 15.into()),
            )
        };
        Metric::of(&Chart::new(Plane::through(&p(0, 0), &p(1, 0), &p(0, 1))).unwrap())
    }

    #[test]
    fn filtered_predicates_are_the_exact_ones() {
        let m = tilted_metric();
        let mf = MetricF::of(&m);
        for seed in 1..60 {
            let pts = points(seed, 9);
            let cycle = Cycle::new(pts[..6].to_vec());
            for q in &pts {
                let qa = Approx::of(q);
                assert_eq!(cycle.winding(q, &qa), winding(&cycle.pts, q));
                assert_eq!(
                    cycle.in_candidate(q, &qa),
                    crate::oracle::geom::in_candidate(&cycle.pts, q)
                );
                // the nearest edge, against every edge measured exactly
                let brute = (0..6)
                    .map(|i| (m.seg_dist2(q, &cycle.pts[i], &cycle.pts[(i + 1) % 6]), i))
                    .min_by(|a, b| a.0.cmp(&b.0).then(a.1.cmp(&b.1)));
                assert_eq!(cycle.nearest_edge(&m, &mf, q, &qa), brute);
                assert_eq!(cycle.nearest_dist2(&m, &mf, q, &qa), brute.map(|b| b.0));
                for i in 0..6 {
                    let (a, b) = (&cycle.pts[i], &cycle.pts[(i + 1) % 6]);
                    let exact = m.seg_dist2(q, a, b);
                    let (lo, hi) = mf.seg_dist2(&qa, &cycle.apx[i], &cycle.apx[(i + 1) % 6]);
                    let (lo, hi) = (
                        Rational::from_float(lo).unwrap(),
                        Rational::from_float(hi).unwrap(),
                    );
                    assert!(lo <= exact && exact <= hi, "{lo} <= {exact} <= {hi}");
                    // the chart box bound never exceeds the plane distance
                    let bl = Rational::from_float(cycle.boxes[i].dist2_lower(&qa)).unwrap();
                    assert!(bl <= exact);
                    // and neither does the line's chart bound
                    let ll = Rational::from_float(cycle.line_lower(i, &qa)).unwrap();
                    assert!(ll <= exact, "{ll} <= {exact}");
                }
            }
            for i in 0..6 {
                for j in 0..6 {
                    let (a, b) = (&cycle.pts[i], &cycle.pts[(i + 1) % 6]);
                    let (c, d) = (&cycle.pts[j], &cycle.pts[(j + 1) % 6]);
                    assert_eq!(cycle.edges_meet(i, j), segments_meet(a, b, c, d));
                }
            }
        }
    }

    /// The definition of [`Cycle::nearest_bounds`], by a scan over every
    /// edge (no index, no pruning).
    fn nearest_bounds_by_scan(c: &Cycle, mf: &MetricF, pa: &Approx) -> (f64, f64, Option<usize>) {
        let mut want = (f64::INFINITY, f64::INFINITY, None);
        for i in 0..c.len() {
            let (lo, hi) = mf.seg_dist2(pa, &c.apx[i], &c.apx[c.next(i)]);
            want.0 = want.0.min(lo.max(c.edge_lower(i, pa)));
            if hi < want.1 {
                want.1 = hi;
                want.2 = Some(i);
            }
        }
        want
    }

    #[test]
    fn indexed_queries_are_the_scans_over_every_edge() {
        // the index's answers against scans over every edge, with hints
        // first (some repeated, some far away)
        let m = tilted_metric();
        let mf = MetricF::of(&m);
        let mut checked = 0;
        for seed in 1..80 {
            let pts = points(seed, 40);
            let cycle = Cycle::new(pts[..30].to_vec());
            for (k, q) in pts.iter().enumerate() {
                let qa = Approx::of(q);
                let hints: Vec<usize> =
                    [k % 30, (k * 7) % 30, k % 30, (k * 13 + 5) % 30][..k % 5].to_vec();
                let want = nearest_bounds_by_scan(&cycle, &mf, &qa);
                let got = cycle.nearest_bounds(&mf, &qa, &hints);
                assert_eq!(
                    (got.0.to_bits(), got.1.to_bits(), got.2),
                    (want.0.to_bits(), want.1.to_bits(), want.2)
                );
                let corners = [
                    qa,
                    Approx::of(&pts[(k + 3) % 40]),
                    Approx::of(&pts[(k + 11) % 40]),
                ];
                let scan = (0..30)
                    .map(|i| {
                        let (a, b) = (&cycle.apx[i], &cycle.apx[(i + 1) % 30]);
                        corners
                            .iter()
                            .map(|p| mf.seg_dist2(p, a, b).1)
                            .fold(0.0f64, f64::max)
                    })
                    .fold(f64::INFINITY, f64::min);
                assert_eq!(
                    cycle.min_max_dist2_all(&mf, &corners).to_bits(),
                    scan.to_bits()
                );
                checked += 1;
            }
        }
        assert!(checked > 3000);
    }

    #[test]
    fn nearest_point3_is_the_exact_minimum() {
        use crate::oracle::geom::dist2_3;
        let mut checked = 0;
        for seed in 1..40 {
            let a = points(seed, 24);
            let b = points(seed + 100, 24);
            let pts: Vec<P3> = a
                .iter()
                .zip(&b)
                .map(|(u, v)| P3::new(u.x.clone(), u.y.clone(), v.x.clone() + &v.y))
                .collect();
            let (from, to) = pts.split_at(8);
            let ta = approx3_all(to);
            for (p, pa) in from.iter().zip(approx3_all(from)) {
                let want = to.iter().map(|q| dist2_3(p, q)).min().unwrap();
                let got = nearest_point3(p, &pa, to, &ta).unwrap();
                assert_eq!((got.numer(), got.denom()), (want.numer(), want.denom()));
                let swept = nearest_point3_sorted(p, &pa, to, &ta, &SortedPoints3::new(&ta));
                assert_eq!(swept, Some(want));
                checked += 1;
            }
            assert_eq!(
                nearest_point3(&pts[0], &approx3_all(&pts[..1])[0], &[], &[]),
                None
            );
        }
        assert!(checked > 300);
    }
}
