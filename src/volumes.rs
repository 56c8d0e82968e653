//! Shadow volumes as half-spaces (geometry.md, section 1), as far as the
//! projection method needs them: the supporting pencil planes (P_L, P_R) and
//! the bounding planes of the penumbra volume conv(U(Q1) u U(Q2)), used to
//! reject a receiver without projecting anything.
//!
//! Every plane is oriented so that V lies on its non-positive side. Each
//! family below contains the whole penumbra volume (proof: for a plane with
//! V inside and a light endpoint Q outside or on it, every point
//! `Q + s (x - Q)` with `x` in V and `s >= 1` is inside too; the half-space is
//! convex, so it holds the convex hull of both cones):
//! (i) faces front-facing from both endpoints; (ii) planes through Q1 and a
//! silhouette edge from Q1 that leave Q2 outside or on them; (iii) the same
//! with Q1 and Q2 swapped; (iv) the planes through Q1, Q2 and P_L or P_R.
//! A receiver polygon strictly outside one of them cannot be shadowed. (The
//! converse needs the intersection of all of them, which the later
//! general-configuration work builds; here a miss that no single plane proves
//! is found after projection.)
//!
//! Predicates: `orient3d` (pencil order, plane sides of input points) and
//! exact plane evaluation on receiver vertices.

use crate::kernel::constructions::Plane;
use crate::kernel::{orient3d, Point3, Scalar, Sign};
use crate::polyhedron::ConvexPolyhedron;
use crate::silhouette::Silhouette;

/// Which light endpoint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Endpoint {
    /// Q1.
    Q1,
    /// Q2.
    Q2,
}

/// The contacts of the two pencil planes (planes through the light's line)
/// that support V: the sets P_L and P_R of the seed (a vertex, an edge or a
/// face each).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Tangency {
    /// Vertices of V in the first supporting pencil plane (P_L).
    pub left: Vec<usize>,
    /// Vertices of V in the second supporting pencil plane (P_R).
    pub right: Vec<usize>,
}

/// Where a bounding plane comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlaneSource {
    /// Through a light endpoint and a silhouette edge `a -> b` seen from it.
    SilhouetteEdge {
        /// The endpoint.
        endpoint: Endpoint,
        /// Edge start.
        a: usize,
        /// Edge end.
        b: usize,
    },
    /// Through Q1, Q2 and a contact vertex of a supporting pencil plane.
    Bridge {
        /// The vertex.
        vertex: usize,
    },
    /// A face of V front-facing from both endpoints.
    FrontFace {
        /// The face.
        face: usize,
    },
}

/// An oriented plane with V on its non-positive side, tagged with its origin.
#[derive(Debug, Clone)]
pub struct BoundingPlane<N> {
    /// The plane.
    pub plane: Plane<N>,
    /// Where it comes from.
    pub source: PlaneSource,
}

/// The supporting pencil planes of V for the light's line, or `None` when
/// `q1 == q2` or the line meets V (then no pencil plane misses V).
pub fn tangency<N: Scalar>(
    poly: &ConvexPolyhedron<N>,
    q1: &Point3<N>,
    q2: &Point3<N>,
) -> Option<Tangency> {
    if q1 == q2 || poly.line_interval(q1, q2).is_some() {
        return None;
    }
    let v = poly.vertices();
    // V lies in a wedge of less than half a turn around the line, where
    // "w is clockwise of c" is a total preorder: one pass finds each extreme.
    let extreme = |want: Sign| -> Option<usize> {
        let mut c = 0;
        for w in 1..v.len() {
            if orient3d(q1, q2, &v[c], &v[w]) == want.flip() {
                c = w;
            }
        }
        // verify: every vertex on the `want` side of (or on) the plane.
        (0..v.len())
            .all(|w| orient3d(q1, q2, &v[c], &v[w]) != want.flip())
            .then_some(c)
    };
    let cl = extreme(Sign::Positive)?;
    let cr = extreme(Sign::Negative)?;
    let on = |c: usize| -> Vec<usize> {
        (0..v.len())
            .filter(|&w| w == c || orient3d(q1, q2, &v[c], &v[w]) == Sign::Zero)
            .collect()
    };
    Some(Tangency {
        left: on(cl),
        right: on(cr),
    })
}

/// Orients `plane` so that vertex `inside` of V (not on the plane) is on the
/// negative side.
fn oriented<N: Scalar>(plane: Plane<N>, inside: &Point3<N>) -> Plane<N> {
    if plane.side(inside) == Sign::Positive {
        plane.flipped()
    } else {
        plane
    }
}

/// The bounding planes (i)-(iv) of the penumbra volume (see the module docs).
pub fn penumbra_planes<N: Scalar>(
    poly: &ConvexPolyhedron<N>,
    q1: &Point3<N>,
    q2: &Point3<N>,
    sil1: &Silhouette,
    sil2: &Silhouette,
    tangency: Option<&Tangency>,
) -> Vec<BoundingPlane<N>> {
    let v = poly.vertices();
    let mut out = Vec::new();
    for (f, face) in poly.faces().iter().enumerate() {
        if sil1.is_front(f) && sil2.is_front(f) {
            out.push(BoundingPlane {
                plane: face.plane.clone(),
                source: PlaneSource::FrontFace { face: f },
            });
        }
    }
    for (endpoint, q, other, sil) in [(Endpoint::Q1, q1, q2, sil1), (Endpoint::Q2, q2, q1, sil2)] {
        let n = sil.loop_vertices.len();
        for k in 0..n {
            let (a, b) = (sil.loop_vertices[k], sil.loop_vertices[(k + 1) % n]);
            let Some(f) = poly.face_of_edge(a, b) else {
                continue;
            };
            let inside = poly.faces()[f]
                .vertices
                .iter()
                .find(|&&c| orient3d(q, &v[a], &v[b], &v[c]) != Sign::Zero);
            let Some(&c) = inside else { continue };
            let plane = oriented(Plane::through(q, &v[a], &v[b]), &v[c]);
            if plane.side(other) != Sign::Negative {
                out.push(BoundingPlane {
                    plane,
                    source: PlaneSource::SilhouetteEdge { endpoint, a, b },
                });
            }
        }
    }
    if let Some(t) = tangency {
        for set in [&t.left, &t.right] {
            let Some(&c) = set.first() else { continue };
            let inside = (0..v.len()).find(|&w| orient3d(q1, q2, &v[c], &v[w]) != Sign::Zero);
            if let Some(w) = inside {
                let plane = oriented(Plane::through(q1, q2, &v[c]), &v[w]);
                out.push(BoundingPlane {
                    plane,
                    source: PlaneSource::Bridge { vertex: c },
                });
            }
        }
    }
    out
}

/// A plane of `planes` with every point of `points` strictly on its positive
/// (outer) side, if there is one.
pub fn separating<'a, N: Scalar>(
    planes: &'a [BoundingPlane<N>],
    points: &[Point3<N>],
) -> Option<&'a BoundingPlane<N>> {
    planes
        .iter()
        .find(|bp| points.iter().all(|p| bp.plane.side(p) == Sign::Positive))
}
