//! Silhouette contours of a convex polyhedron seen from a point.
//!
//! Nishita, Okamura and Nakamae (1985), as summarised in the seed text
//! (section 9.6.3): C_k is the silhouette contour of V seen from the light
//! endpoint Q_k.
//!
//! # Rule for edge-on faces
//! A face is *front* when the viewpoint is strictly outside its plane
//! (`orient3d` of its plane triple and the point is positive), otherwise *back*
//! (including *edge-on*, the point exactly in the face plane). The silhouette
//! is the boundary of the union of front faces: the directed edges `a -> b` of
//! front faces whose neighbouring face across the edge is not front. For a
//! convex polyhedron seen from outside, the front faces form one disk (around a
//! vertex the front faces are consecutive, since the face normals there form a
//! convex spherical polygon and the front ones are those in an open
//! hemisphere), so the boundary is one closed loop; this is checked and an
//! internal error is returned if it ever fails.
//!
//! # Invariants
//! The loop is closed (last vertex joins the first), lists each vertex once,
//! and runs counter-clockwise as seen from the viewpoint (front faces are
//! counter-clockwise seen from outside). It may contain consecutive collinear
//! vertices (collinear vertices of the input, or edges of edge-on faces).
//!
//! # Predicates
//! `orient3d` (exact in the exact kernel) only.

use crate::kernel::{Point3, Scalar, Sign};
use crate::model::polyhedron::ConvexPolyhedron;

/// Why no silhouette exists.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SilhouetteError {
    /// The point is strictly inside the polyhedron.
    #[error("the viewpoint is inside the polyhedron")]
    Inside,
    /// The point lies on the polyhedron's surface.
    #[error("the viewpoint lies on the polyhedron's surface (in the plane of face {face} and inside all others)")]
    OnSurface {
        /// A face whose plane contains the point.
        face: usize,
    },
    /// The front faces did not form one disk (a bug; please report the scene).
    #[error("internal error: the silhouette is not one closed loop ({reason})")]
    NotOneLoop {
        /// What went wrong.
        reason: String,
    },
}

/// Classification of one face as seen from a point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FaceClass {
    /// The point is strictly outside the face plane.
    Front,
    /// The point is exactly in the face plane.
    EdgeOn,
    /// The point is strictly inside the face plane.
    Back,
}

/// A silhouette contour: a closed loop of vertex indices.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Silhouette {
    /// Vertex indices of the loop, starting at the smallest index.
    pub loop_vertices: Vec<usize>,
    /// Classification of every face.
    pub faces: Vec<FaceClass>,
}

impl Silhouette {
    /// True if face `f` is front-facing.
    pub fn is_front(&self, f: usize) -> bool {
        self.faces[f] == FaceClass::Front
    }
}

/// Classifies every face of `poly` as seen from `q`.
pub fn classify_faces<N: Scalar>(poly: &ConvexPolyhedron<N>, q: &Point3<N>) -> Vec<FaceClass> {
    (0..poly.faces().len())
        .map(|f| match poly.face_side(f, q) {
            Sign::Positive => FaceClass::Front,
            Sign::Zero => FaceClass::EdgeOn,
            Sign::Negative => FaceClass::Back,
        })
        .collect()
}

/// The silhouette of `poly` seen from `q`.
pub fn silhouette<N: Scalar>(
    poly: &ConvexPolyhedron<N>,
    q: &Point3<N>,
) -> Result<Silhouette, SilhouetteError> {
    let faces = classify_faces(poly, q);
    if !faces.contains(&FaceClass::Front) {
        return Err(match faces.iter().position(|c| *c == FaceClass::EdgeOn) {
            Some(face) => SilhouetteError::OnSurface { face },
            None => SilhouetteError::Inside,
        });
    }
    // next[a] = b for each silhouette edge a -> b (`NONE` elsewhere): a
    // table over the vertices, not a hash map
    const NONE: usize = usize::MAX;
    let mut next = vec![NONE; poly.vertices().len()];
    let (mut edges, mut start) = (0usize, NONE);
    for (fi, f) in poly.faces().iter().enumerate() {
        if faces[fi] != FaceClass::Front {
            continue;
        }
        let n = f.vertices.len();
        for k in 0..n {
            let (a, b) = (f.vertices[k], f.vertices[(k + 1) % n]);
            let across = poly
                .face_of_edge(b, a)
                .ok_or_else(|| SilhouetteError::NotOneLoop {
                    reason: format!("edge {b}-{a} has no face"),
                })?;
            if faces[across] != FaceClass::Front {
                if next[a] != NONE {
                    return Err(SilhouetteError::NotOneLoop {
                        reason: format!("vertex {a} starts two silhouette edges"),
                    });
                }
                next[a] = b;
                edges += 1;
                start = start.min(a);
            }
        }
    }
    if start == NONE {
        return Err(SilhouetteError::NotOneLoop {
            reason: "no silhouette edge".into(),
        });
    }
    let mut loop_vertices = vec![start];
    let mut cur = start;
    loop {
        let nx = next[cur];
        if nx == NONE {
            return Err(SilhouetteError::NotOneLoop {
                reason: format!("the loop stops at vertex {cur}"),
            });
        }
        if nx == start {
            break;
        }
        if loop_vertices.len() >= edges {
            return Err(SilhouetteError::NotOneLoop {
                reason: "the walk does not return to its start".into(),
            });
        }
        loop_vertices.push(nx);
        cur = nx;
    }
    if loop_vertices.len() != edges {
        return Err(SilhouetteError::NotOneLoop {
            reason: format!("{edges} silhouette edges form more than one loop"),
        });
    }
    Ok(Silhouette {
        loop_vertices,
        faces,
    })
}
