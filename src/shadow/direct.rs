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

use crate::kernel::{Point3, Scalar, Sign};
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
        axes.push(f.plane.normal.clone());
    }
    let tri_edges = [b.sub(a), c.sub(b), a.sub(c)];
    for f in poly.faces() {
        let n = f.vertices.len();
        for k in 0..n {
            let (i, j) = (f.vertices[k], f.vertices[(k + 1) % n]);
            if i > j {
                continue; // each undirected edge once
            }
            let e = verts[j].sub(&verts[i]);
            for te in &tri_edges {
                let ax = te.cross(&e);
                if !ax.is_zero() {
                    axes.push(ax);
                }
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
    if segment_meets(poly, p, q1) && segment_meets(poly, p, q2) {
        PointClass::Umbra
    } else if triangle_meets(poly, q1, q2, p) {
        PointClass::Penumbra
    } else {
        PointClass::Lit
    }
}
