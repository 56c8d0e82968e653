//! Direct point classification, by the definitions, independent of the
//! shadow volumes and of the loops.
//!
//! For a point P and an occluder V under the light Q1-Q2:
//! * *umbra* when both segments [P, Q1] and [P, Q2] meet V (for convex V this
//!   is "every [P, Q(t)] meets V": if [P, Q1] meets V in x1 and [P, Q2] in x2,
//!   the segment [x1, x2] in V cuts every [P, Q(t)]; docs/geometry.md, section 1);
//! * *penumbra* when the triangle (Q1, Q2, P) meets V but not both segments;
//! * *lit* otherwise.
//!
//! Segments are clipped against V's face planes exactly. The triangle test is
//! the separating-axis theorem for convex polytopes (Gottschalk, Lin and
//! Manocha, "OBBTree", SIGGRAPH 1996, for the axis set): two closed convex
//! polytopes are disjoint exactly when their projections on one of the
//! candidate axes (face normals of either, cross products of an edge of each)
//! are disjoint intervals. A degenerate triangle (P on the light's line, or a
//! point light) is a segment and is clipped instead.
//!
//! Predicates: exact signs of dot products and plane evaluations only.

use crate::kernel::{Interval, Point3, Rational, Scalar, Sign};
use crate::model::polyhedron::ConvexPolyhedron;
use std::cmp::Ordering;

/// The class of a point for one occluder.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PointClass {
    /// Sees the whole light.
    Lit,
    /// Sees part of the light.
    Penumbra,
    /// Sees none of the light.
    Umbra,
}

impl PointClass {
    /// "lit", "penumbra" or "umbra".
    pub fn as_str(self) -> &'static str {
        match self {
            PointClass::Lit => "lit",
            PointClass::Penumbra => "penumbra",
            PointClass::Umbra => "umbra",
        }
    }
}

/// Whether the closed segment `[a, b]` meets the closed polyhedron.
pub fn segment_meets<N: Scalar>(poly: &ConvexPolyhedron<N>, a: &Point3<N>, b: &Point3<N>) -> bool {
    !boxes_apart(poly, a, b) && segment_meets_by_planes(poly, a, b)
}

/// [`segment_meets`] without the bounding-box test: the segment clipped
/// by every face plane.
fn segment_meets_by_planes<N: Scalar>(
    poly: &ConvexPolyhedron<N>,
    a: &Point3<N>,
    b: &Point3<N>,
) -> bool {
    if a == b {
        return (0..poly.faces().len()).all(|f| poly.face_side(f, a) != Sign::Positive);
    }
    match poly.line_interval(a, b) {
        None => false,
        Some((lo, hi)) => {
            lo.is_none_or(|l| l.cmp_to(&N::one()) != Ordering::Greater)
                && hi.is_none_or(|h| h.sign() != Sign::Negative)
        }
    }
}

/// Whether some axis separates the bounding box of the segment `[a, b]`
/// from the polyhedron's vertices: every vertex strictly below both ends,
/// or strictly above both. The polyhedron, the hull of its vertices, then
/// lies in an open half-space the segment does not reach, so they are
/// disjoint. Exact comparisons of coordinates only, no plane is needed: in
/// a large scene this decides the light against almost every occluder.
fn boxes_apart<N: Scalar>(poly: &ConvexPolyhedron<N>, a: &Point3<N>, b: &Point3<N>) -> bool {
    let verts = poly.vertices();
    (0..3).any(|i| {
        let (lo, hi) = match a.coord(i).cmp_to(b.coord(i)) {
            Ordering::Greater => (b.coord(i), a.coord(i)),
            _ => (a.coord(i), b.coord(i)),
        };
        verts
            .iter()
            .all(|v| v.coord(i).cmp_to(lo) == Ordering::Less)
            || verts
                .iter()
                .all(|v| v.coord(i).cmp_to(hi) == Ordering::Greater)
    })
}

/// Whether the closed triangle `(a, b, c)` meets the closed polyhedron.
pub fn triangle_meets<N: Scalar>(
    poly: &ConvexPolyhedron<N>,
    a: &Point3<N>,
    b: &Point3<N>,
    c: &Point3<N>,
) -> bool {
    let normal = b.sub(a).cross(&c.sub(a));
    if normal.is_zero() {
        // Collinear: the triangle is the segment between its two extreme points.
        let pts = [a, b, c];
        let dir = if a != b { b.sub(a) } else { c.sub(a) };
        let key = |p: &Point3<N>| dir.dot(p);
        let lo = pts
            .iter()
            .min_by(|p, q| key(p).cmp_to(&key(q)))
            .copied()
            .unwrap_or(a);
        let hi = pts
            .iter()
            .max_by(|p, q| key(p).cmp_to(&key(q)))
            .copied()
            .unwrap_or(a);
        return segment_meets(poly, lo, hi);
    }
    let tri = [a.clone(), b.clone(), c.clone()];
    let verts = poly.vertices();
    let mut axes: Vec<Point3<N>> = vec![normal];
    for f in poly.faces() {
        axes.push(f.plane().normal.clone());
    }
    let tri_edges = [b.sub(a), c.sub(b), a.sub(c)];
    for (i, j) in undirected_edges(poly) {
        let e = verts[j].sub(&verts[i]);
        for te in &tri_edges {
            let ax = te.cross(&e);
            if !ax.is_zero() {
                axes.push(ax);
            }
        }
    }
    let range = |pts: &mut dyn Iterator<Item = &Point3<N>>, ax: &Point3<N>| -> Option<(N, N)> {
        let mut lo: Option<N> = None;
        let mut hi: Option<N> = None;
        for p in pts {
            let d = ax.dot(p);
            if lo.as_ref().is_none_or(|l| d.cmp_to(l) == Ordering::Less) {
                lo = Some(d.clone());
            }
            if hi.as_ref().is_none_or(|h| d.cmp_to(h) == Ordering::Greater) {
                hi = Some(d);
            }
        }
        Some((lo?, hi?))
    };
    for ax in &axes {
        let (Some((tl, th)), Some((vl, vh))) =
            (range(&mut tri.iter(), ax), range(&mut verts.iter(), ax))
        else {
            continue;
        };
        if th.cmp_to(&vl) == Ordering::Less || vh.cmp_to(&tl) == Ordering::Less {
            return false; // a separating axis
        }
    }
    true
}

/// The class of `p` for one occluder under the light `q1`-`q2`, by the
/// definitions.
pub fn classify_direct<N: Scalar>(
    poly: &ConvexPolyhedron<N>,
    p: &Point3<N>,
    q1: &Point3<N>,
    q2: &Point3<N>,
) -> PointClass {
    classify_direct_given(poly, p, q1, q2, None)
}

/// [`classify_direct`], with the answer of [`triangle_meets`] for the
/// triangle `(q1, q2, p)` when it is already known (a [`TriangleFilter`]
/// decided it).
pub fn classify_direct_given<N: Scalar>(
    poly: &ConvexPolyhedron<N>,
    p: &Point3<N>,
    q1: &Point3<N>,
    q2: &Point3<N>,
    triangle: Option<bool>,
) -> PointClass {
    if triangle == Some(false) {
        // the segments [p, q1] and [p, q2] lie in the triangle
        return PointClass::Lit;
    }
    if segment_meets(poly, p, q1) && segment_meets(poly, p, q2) {
        PointClass::Umbra
    } else if triangle.unwrap_or_else(|| triangle_meets(poly, q1, q2, p)) {
        PointClass::Penumbra
    } else {
        PointClass::Lit
    }
}

/// A binary64 enclosure of a 3D vector.
type Iv3 = [Interval; 3];

fn iv3(p: &Point3<Rational>) -> Iv3 {
    [
        Interval::of_rational(&p.x),
        Interval::of_rational(&p.y),
        Interval::of_rational(&p.z),
    ]
}

fn sub3(a: Iv3, b: Iv3) -> Iv3 {
    [a[0].sub(b[0]), a[1].sub(b[1]), a[2].sub(b[2])]
}

fn cross3(a: Iv3, b: Iv3) -> Iv3 {
    [
        a[1].mul(b[2]).sub(a[2].mul(b[1])),
        a[2].mul(b[0]).sub(a[0].mul(b[2])),
        a[0].mul(b[1]).sub(a[1].mul(b[0])),
    ]
}

fn dot3(a: Iv3, b: Iv3) -> Interval {
    a[0].mul(b[0]).add(a[1].mul(b[1])).add(a[2].mul(b[2]))
}

/// Enclosures of the least and the greatest of several values, each given
/// by an enclosure: `(min, max)` with `min` enclosing the exact minimum and
/// `max` the exact maximum. Nothing is decided, so exact ties cost nothing.
#[derive(Clone, Copy)]
struct Range {
    min: Interval,
    max: Interval,
}

impl Range {
    fn of(v: Interval) -> Range {
        Range { min: v, max: v }
    }

    fn with(self, v: Interval) -> Range {
        Range {
            min: Interval::new(self.min.lo.min(v.lo), self.min.hi.min(v.hi)),
            max: Interval::new(self.max.lo.max(v.lo), self.max.hi.max(v.hi)),
        }
    }

    /// Whether the two closed ranges meet, when the enclosures can tell:
    /// `Some(false)` when every value of one is certainly below every value
    /// of the other, `Some(true)` when each one's least value is certainly
    /// below the other's greatest (a strict overlap), `None` otherwise.
    fn meets(self, o: Range) -> Option<bool> {
        if self.max.hi < o.min.lo || o.max.hi < self.min.lo {
            Some(false)
        } else if self.min.hi < o.max.lo && o.min.hi < self.max.lo {
            Some(true)
        } else {
            None
        }
    }
}

/// An axis that does not depend on the point: its exact vector (enclosed)
/// with the exact ranges of the occluder and of the light on it.
struct FixedAxis {
    axis: Iv3,
    occluder: Range,
    light: Range,
}

/// A certified binary64 filter for [`triangle_meets`] on the triangles
/// `(q1, q2, p)` of one light and one occluder, for many points `p`.
///
/// [`TriangleFilter::apart`] answers `true` only when one of the separating
/// axes of [`triangle_meets`] separates the triangle from the occluder with
/// every rounding error accounted for: then the closed triangle certainly
/// misses the closed occluder, so does every segment `[p, Q(t)]` in it, and
/// the point is lit for this occluder by both per-point definitions. It
/// answers `false` when it cannot tell; the exact tests decide then.
///
/// The axes that do not depend on the point (the occluder's face normals
/// and `(q2 - q1) x e` for its edges e) are computed exactly once, exact
/// zeros dropped, with the exact ranges of the occluder and the light on
/// them; the point's own axes (the triangle's normal, `(p - q2) x e` and
/// `(q1 - p) x e`) are enclosed per point. Ranges are enclosed without
/// comparing values, so the exact ties of axis-aligned scenes (an axis
/// orthogonal to an edge, a face parallel to the light) never make the
/// filter give up.
pub struct TriangleFilter {
    fixed: Vec<FixedAxis>,
    vertices: Vec<Iv3>,
    edges: Vec<Iv3>,
    q1: Iv3,
    q2: Iv3,
    dir: Iv3,
}

impl TriangleFilter {
    /// The filter of `poly` under the light `q1`-`q2`.
    pub fn new(
        poly: &ConvexPolyhedron<Rational>,
        q1: &Point3<Rational>,
        q2: &Point3<Rational>,
    ) -> Self {
        let verts = poly.vertices();
        let dir = q2.sub(q1);
        let exact_range =
            |ax: &Point3<Rational>, pts: &mut dyn Iterator<Item = &Point3<Rational>>| {
                let mut it = pts.map(|p| ax.dot(p));
                let first = it.next().unwrap_or_default();
                let (lo, hi) = it.fold((first.clone(), first), |(lo, hi), d| {
                    (
                        if d < lo { d.clone() } else { lo },
                        if d > hi { d } else { hi },
                    )
                });
                Range {
                    min: Interval::of_rational(&lo),
                    max: Interval::of_rational(&hi),
                }
            };
        let mut fixed = Vec::new();
        let mut add = |ax: Point3<Rational>| {
            if ax.is_zero() {
                return;
            }
            fixed.push(FixedAxis {
                axis: iv3(&ax),
                occluder: exact_range(&ax, &mut verts.iter()),
                light: exact_range(&ax, &mut [q1, q2].into_iter()),
            });
        };
        for f in poly.faces() {
            add(f.plane().normal.clone());
        }
        let mut edges = Vec::new();
        for (i, j) in undirected_edges(poly) {
            let e = verts[j].sub(&verts[i]);
            add(dir.cross(&e));
            edges.push(iv3(&e));
        }
        TriangleFilter {
            fixed,
            vertices: verts.iter().map(iv3).collect(),
            edges,
            q1: iv3(q1),
            q2: iv3(q2),
            dir: iv3(&dir),
        }
    }

    /// True when the triangle `(q1, q2, p)` certainly misses the occluder.
    pub fn apart(&self, p: &Point3<Rational>) -> bool {
        self.decide(p) == Some(false)
    }

    /// Whether the closed triangle `(q1, q2, p)` meets the closed occluder
    /// (the answer of [`triangle_meets`]), when the enclosures can tell:
    /// `Some(false)` when one axis certainly separates them, `Some(true)`
    /// when on every axis of [`triangle_meets`] the two ranges certainly
    /// overlap (so none separates), `None` otherwise.
    pub fn decide(&self, p: &Point3<Rational>) -> Option<bool> {
        let p = iv3(p);
        // every axis so far certainly overlapping
        let mut overlap = true;
        for a in &self.fixed {
            match a.light.with(dot3(a.axis, p)).meets(a.occluder) {
                Some(false) => return Some(false),
                Some(true) => {}
                None => overlap = false,
            }
        }
        let occluder_range = |ax: Iv3| {
            let mut r = Range::of(dot3(ax, self.vertices[0]));
            for v in &self.vertices[1..] {
                r = r.with(dot3(ax, *v));
            }
            r
        };
        let tri_range = |ax: Iv3| {
            Range::of(dot3(ax, self.q1))
                .with(dot3(ax, self.q2))
                .with(dot3(ax, p))
        };
        let mut try_axis = |ax: Iv3| match tri_range(ax).meets(occluder_range(ax)) {
            Some(false) => true,
            Some(true) => false,
            None => {
                overlap = false;
                false
            }
        };
        if try_axis(cross3(self.dir, sub3(p, self.q1))) {
            return Some(false);
        }
        let (a, b) = (sub3(p, self.q2), sub3(self.q1, p));
        for e in &self.edges {
            if try_axis(cross3(a, *e)) || try_axis(cross3(b, *e)) {
                return Some(false);
            }
        }
        overlap.then_some(true)
    }
}

/// Each undirected edge `(i, j)` of `poly` once, `i < j`.
fn undirected_edges<N: Scalar>(poly: &ConvexPolyhedron<N>) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    for f in poly.faces() {
        let n = f.vertices.len();
        for k in 0..n {
            let (i, j) = (f.vertices[k], f.vertices[(k + 1) % n]);
            if i < j {
                out.push((i, j));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::Filtered;

    /// The bounding-box test never changes the answer: on segments of a
    /// small lattice around a tetrahedron and a box (ends on faces, edges
    /// and vertices, segments along the faces' planes, points), in the
    /// exact and the filtered kernel, `segment_meets` agrees with the
    /// clipping by the face planes alone, and both answers occur.
    #[test]
    fn box_test_agrees_with_the_face_planes() {
        let tetra = ConvexPolyhedron::from_f64(
            &[
                [0.0, 0.0, 0.0],
                [2.0, 0.0, 0.0],
                [0.0, 2.0, 0.0],
                [0.0, 0.0, 2.0],
            ],
            vec![vec![0, 2, 1], vec![0, 1, 3], vec![0, 3, 2], vec![1, 2, 3]],
        )
        .unwrap();
        let two = || Rational::from_integer(2.into());
        let zero = || Rational::from_integer(0.into());
        let desc =
            crate::testing::families::cuboid([zero(), zero(), zero()], [two(), two(), two()]);
        let corners = desc
            .vertices
            .iter()
            .map(|v| Point3::new(v[0].clone(), v[1].clone(), v[2].clone()));
        let cube = ConvexPolyhedron::new(corners.collect(), desc.faces).unwrap();
        let mut next = crate::rng::small_ints(17);
        let mut met = [0usize; 2];
        for poly in [&tetra, &cube] {
            let fast: ConvexPolyhedron<Filtered> = poly.convert();
            for _ in 0..3000 {
                // coordinates in {-1, -1/2, ..., 3}
                let mut c = || Rational::new((next(9) - 2).into(), 2.into());
                let a = Point3::new(c(), c(), c());
                let b = Point3::new(c(), c(), c());
                // one segment in eight is a point
                let b = if b.x == Rational::from_integer((-1).into()) {
                    a.clone()
                } else {
                    b
                };
                let exact = segment_meets(poly, &a, &b);
                assert_eq!(exact, segment_meets_by_planes(poly, &a, &b), "{a:?} {b:?}");
                let (fa, fb) = (
                    a.map(Filtered::from_rational),
                    b.map(Filtered::from_rational),
                );
                assert_eq!(exact, segment_meets(&fast, &fa, &fb), "{a:?} {b:?}");
                met[usize::from(exact)] += 1;
            }
        }
        assert!(met[0] > 100 && met[1] > 100, "{met:?}");
    }
}
