//! Loops for any configuration: shadow volumes traced on the receiver plane.
//!
//! docs/geometry.md, section 1: every half-space of a shadow volume meets the
//! receiver plane in a half-plane, all of it, or nothing; so the umbra and
//! penumbra on a receiver polygon F are exact half-plane intersections clipped
//! to F, whatever the occluder's position (resting on the plane, crossing it,
//! reaching above the light: then the region is unbounded in the plane and F
//! bounds it). This module traces the planes of [`crate::shadow::volumes`] on the
//! receiver chart and clips.
//!
//! The case labels compare U(Q1) and U(Q2) on the whole receiver plane, where
//! they may be unbounded. Both are clipped to a box that holds every vertex of
//! the arrangement of their boundary lines and a point of every line, strictly
//! inside: a convex cell of that arrangement (such as a part of one region
//! outside the other, or their common part) that is non-empty, or of positive
//! area, then meets the box in the same way, so containment and zero-area
//! tests on the clipped regions decide the labels exactly.
//!
//! The clipping here (`clip_all`) repeats what [`crate::shadow::clip`] does
//! for the projection loops, on purpose: the two are independent paths to
//! the same loops, checked against each other by the tests, so they share no
//! clipping code.
//!
//! # Invariants
//! Regions are canonical convex regions ([`crate::model::polygon`]).
//!
//! # Predicates and constructions
//! Exact evaluation of affine functions, line intersection.

use crate::kernel::constructions::{Chart, Plane};
use crate::kernel::{max_of, min_of, Point2, Scalar, Sign};
use crate::model::polygon::simplify_convex;
use crate::shadow::volumes::BoundingPlane;

/// The closed half-plane `a u + b v + c <= 0` of a chart.
#[derive(Debug, Clone, PartialEq)]
pub struct HalfPlane<N> {
    /// Coefficient of u.
    pub a: N,
    /// Coefficient of v.
    pub b: N,
    /// Constant.
    pub c: N,
}

/// What a closed half-space `g <= 0` leaves of a plane.
#[derive(Debug, Clone, PartialEq)]
pub enum Trace<N> {
    /// The whole plane.
    All,
    /// Nothing.
    Empty,
    /// A half-plane of the chart.
    HalfPlane(HalfPlane<N>),
}

impl<N: Scalar> HalfPlane<N> {
    /// `a u + b v + c` at `p`.
    pub fn eval(&self, p: &Point2<N>) -> N {
        self.a.clone() * p.x.clone() + self.b.clone() * p.y.clone() + self.c.clone()
    }

    /// Where the boundary lines of two half-planes meet (`None` if parallel).
    pub fn meet(&self, o: &Self) -> Option<Point2<N>> {
        let det = self.a.clone() * o.b.clone() - self.b.clone() * o.a.clone();
        if det.sign() == Sign::Zero {
            return None;
        }
        let u = (self.b.clone() * o.c.clone() - self.c.clone() * o.b.clone()) / det.clone();
        let v = (self.c.clone() * o.a.clone() - self.a.clone() * o.c.clone()) / det;
        Some(Point2::new(u, v))
    }

    /// A point of the boundary line.
    pub fn point_on_line(&self) -> Point2<N> {
        if self.b.sign() != Sign::Zero {
            Point2::new(N::zero(), -self.c.clone() / self.b.clone())
        } else {
            Point2::new(-self.c.clone() / self.a.clone(), N::zero())
        }
    }
}

/// The trace of the half-space `plane <= 0` on the chart's plane.
pub fn trace<N: Scalar>(plane: &Plane<N>, chart: &Chart<N>) -> Trace<N> {
    let o = Point2::new(N::zero(), N::zero());
    let e1 = Point2::new(N::one(), N::zero());
    let e2 = Point2::new(N::zero(), N::one());
    let g0 = plane.eval(&chart.lift(&o));
    let a = plane.eval(&chart.lift(&e1)) - g0.clone();
    let b = plane.eval(&chart.lift(&e2)) - g0.clone();
    if a.sign() == Sign::Zero && b.sign() == Sign::Zero {
        if g0.sign() == Sign::Positive {
            Trace::Empty
        } else {
            Trace::All
        }
    } else {
        Trace::HalfPlane(HalfPlane { a, b, c: g0 })
    }
}

/// Clips a canonical convex region to a closed half-plane.
pub fn clip_to<N: Scalar>(subject: &[Point2<N>], hp: &HalfPlane<N>) -> Vec<Point2<N>> {
    let n = subject.len();
    let mut out = Vec::with_capacity(n + 1);
    for i in 0..n {
        let cur = &subject[i];
        let next = &subject[(i + 1) % n];
        let gc = hp.eval(cur);
        let gn = hp.eval(next);
        let (sc, sn) = (gc.sign(), gn.sign());
        if sc != Sign::Positive {
            out.push(cur.clone());
        }
        if sc.times(sn) == Sign::Negative {
            // the crossing point cur + t (next - cur) with g = 0
            let t = gc.clone() / (gc - gn);
            out.push(cur.add(&next.sub(cur).scale(&t)));
        }
    }
    simplify_convex(&out)
}

/// The traces of a list of half-spaces: `None` if one of them is empty on the
/// plane, otherwise the proper half-planes.
pub fn traces<'a, N: Scalar + 'a>(
    planes: impl IntoIterator<Item = &'a BoundingPlane<N>>,
    chart: &Chart<N>,
) -> Option<Vec<HalfPlane<N>>> {
    let mut out = Vec::new();
    for bp in planes {
        match trace(&bp.plane, chart) {
            Trace::All => {}
            Trace::Empty => return None,
            Trace::HalfPlane(h) => out.push(h),
        }
    }
    Some(out)
}

/// The original line an edge of the working polygon of [`clip_all`] lies on.
#[derive(Clone, Copy)]
enum EdgeLine {
    /// Edge `i -> i + 1` of the (simplified) base region.
    Base(usize),
    /// The boundary line of half-plane `i`.
    Half(usize),
}

/// `base` (a canonical convex region) clipped to every half-plane.
///
/// As in [`crate::intersect_convex`], every working edge remembers the
/// original line it lies on (an edge of `base` or a half-plane's boundary),
/// and a new vertex is computed from the clipping line and that original
/// line, so expression depth does not grow with the number of half-planes.
/// The result is simplified once, at the end; it is the same region as
/// clipping step by step with [`clip_to`].
pub fn clip_all<N: Scalar>(base: &[Point2<N>], hps: Option<&[HalfPlane<N>]>) -> Vec<Point2<N>> {
    let Some(hps) = hps else { return vec![] };
    let base = simplify_convex(base);
    let nb = base.len();
    let mut verts = base.clone();
    let mut lines: Vec<EdgeLine> = (0..nb).map(EdgeLine::Base).collect();
    for (i, hp) in hps.iter().enumerate() {
        if verts.is_empty() {
            break;
        }
        let n = verts.len();
        let signs: Vec<Sign> = verts.iter().map(|v| hp.eval(v).sign()).collect();
        let mut next_verts = Vec::with_capacity(n + 1);
        let mut next_lines = Vec::with_capacity(n + 1);
        for k in 0..n {
            let (sc, sn) = (signs[k], signs[(k + 1) % n]);
            if sc != Sign::Positive {
                next_verts.push(verts[k].clone());
                next_lines.push(if sc == Sign::Zero && sn == Sign::Positive {
                    EdgeLine::Half(i)
                } else {
                    lines[k]
                });
            }
            if sc.times(sn) == Sign::Negative {
                let x = match lines[k] {
                    EdgeLine::Base(j) => {
                        // p + t (q - p) with g = 0 on the original base edge
                        let (p, q) = (&base[j], &base[(j + 1) % nb]);
                        let (gp, gq) = (hp.eval(p), hp.eval(q));
                        let t = gp.clone() / (gp - gq);
                        Some(p.add(&q.sub(p).scale(&t)))
                    }
                    EdgeLine::Half(j) => hp.meet(&hps[j]),
                };
                if let Some(x) = x {
                    next_verts.push(x);
                    // Leaving the half-plane: along its boundary; entering
                    // it: along the edge's line.
                    next_lines.push(if sc == Sign::Negative {
                        EdgeLine::Half(i)
                    } else {
                        lines[k]
                    });
                }
            }
        }
        verts = next_verts;
        lines = next_lines;
    }
    simplify_convex(&verts)
}

/// A box (counter-clockwise square region) strictly containing every vertex
/// of the arrangement of the given half-planes' lines, a point of every line,
/// and the extra points.
pub fn arrangement_box<N: Scalar>(hps: &[&HalfPlane<N>], extra: &[Point2<N>]) -> Vec<Point2<N>> {
    let mut pts: Vec<Point2<N>> = extra.to_vec();
    for (i, h) in hps.iter().enumerate() {
        pts.push(h.point_on_line());
        for g in &hps[i + 1..] {
            if let Some(p) = h.meet(g) {
                pts.push(p);
            }
        }
    }
    let one = N::one();
    let (mut x0, mut y0, mut x1, mut y1) = (-one.clone(), -one.clone(), one.clone(), one.clone());
    for p in &pts {
        x0 = min_of(x0, p.x.clone());
        y0 = min_of(y0, p.y.clone());
        x1 = max_of(x1, p.x.clone());
        y1 = max_of(y1, p.y.clone());
    }
    let (x0, y0) = (x0 - one.clone(), y0 - one.clone());
    let (x1, y1) = (x1 + one.clone(), y1 + one);
    vec![
        Point2::new(x0.clone(), y0.clone()),
        Point2::new(x1.clone(), y0),
        Point2::new(x1, y1.clone()),
        Point2::new(x0, y1),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::{Filtered, Rational};

    fn q(n: i64, d: i64) -> Rational {
        Rational::new(n.into(), d.into())
    }

    /// Tangent half-planes of a circle-like convex curve: n lines whose
    /// intersection is a convex n-gon, listed in a scrambled order.
    fn tangents(n: i64) -> Vec<HalfPlane<Rational>> {
        (0..n)
            .map(|k| {
                let k = (k * 7) % n; // scrambled
                let (a, b) = (
                    q(2 * k - n, n),
                    q(n * n - (2 * k - n) * (2 * k - n), 3 * n * n),
                );
                HalfPlane {
                    a,
                    b: b + q(1, 5),
                    c: q(-1, 1),
                }
            })
            .collect()
    }

    #[test]
    fn clip_all_equals_step_by_step_clipping_with_bounded_depth() {
        let square = vec![
            Point2::new(q(-50, 1), q(-50, 1)),
            Point2::new(q(50, 1), q(-50, 1)),
            Point2::new(q(50, 1), q(50, 1)),
            Point2::new(q(-50, 1), q(50, 1)),
        ];
        for n in [3, 12, 40] {
            let hps = tangents(n);
            let mut stepwise = simplify_convex(&square);
            for h in &hps {
                stepwise = clip_to(&stepwise, h);
            }
            let all = clip_all(&square, Some(&hps));
            assert_eq!(all, stepwise, "n = {n}");
            assert!(all.len() >= 3, "n = {n}: {all:?}");
            let f = |x: &Rational| Filtered::from_rational(x);
            let fsq: Vec<Point2<Filtered>> = square
                .iter()
                .map(|p| Point2::new(f(&p.x), f(&p.y)))
                .collect();
            let fh: Vec<HalfPlane<Filtered>> = hps
                .iter()
                .map(|h| HalfPlane {
                    a: f(&h.a),
                    b: f(&h.b),
                    c: f(&h.c),
                })
                .collect();
            let out = clip_all(&fsq, Some(&fh));
            let depth = out.iter().map(|p| p.x.depth().max(p.y.depth())).max();
            assert!(depth.unwrap_or(0) <= 12, "n = {n}: depth {depth:?}");
        }
        assert!(clip_all(&square, None).is_empty());
    }
}
