//! Shadow volumes as half-spaces (docs/geometry.md, section 1), as far as the
//! projection method needs them: the supporting pencil planes (P_L, P_R) and
//! the bounding planes of the penumbra volume conv(U(Q1) u U(Q2)), used to
//! reject a receiver without projecting anything and, traced on the receiver
//! plane by `halfplanes`, to give the exact loops outside the projection
//! regime.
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
//! converse needs the intersection of all of them, which `halfplanes`
//! traces; the pipeline finds a miss that no single plane proves after
//! projecting or tracing.)
//!
//! Predicates: `orient3d` (pencil order, plane sides of input points) and
//! exact plane evaluation on receiver vertices.

use crate::kernel::constructions::Plane;
use crate::kernel::{orient3d, Point3, Scalar, Sign};
use crate::model::polyhedron::ConvexPolyhedron;
use crate::shadow::silhouette::Silhouette;

/// A light endpoint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Endpoint {
    /// Q1.
    Q1,
    /// Q2.
    Q2,
}

impl Endpoint {
    /// "q1" or "q2".
    pub fn as_str(self) -> &'static str {
        match self {
            Endpoint::Q1 => "q1",
            Endpoint::Q2 => "q2",
        }
    }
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
        /// The endpoint (`None`: a point light elsewhere, for per-point visibility).
        endpoint: Option<Endpoint>,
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
    if q1 == q2 || line_meets(poly, q1, q2) {
        return None;
    }
    let v = poly.vertices();
    // V lies in a wedge of less than half a turn around the line, where
    // "w is clockwise of c" is a total preorder: one pass finds each extreme
    // c, and a second pass both verifies it (every vertex on the `want` side
    // of the plane through the line and c, or on it) and collects the
    // vertices on that plane (c among them).
    let extreme = |want: Sign| -> Option<Vec<usize>> {
        let mut c = 0;
        for w in 1..v.len() {
            if orient3d(q1, q2, &v[c], &v[w]) == want.flip() {
                c = w;
            }
        }
        let mut on = Vec::new();
        for w in 0..v.len() {
            let side = if w == c {
                Sign::Zero
            } else {
                orient3d(q1, q2, &v[c], &v[w])
            };
            if side == want.flip() {
                return None;
            }
            if side == Sign::Zero {
                on.push(w);
            }
        }
        Some(on)
    };
    Some(Tangency {
        left: extreme(Sign::Positive)?,
        right: extreme(Sign::Negative)?,
    })
}

/// Orients `plane` so that a vertex of V on side `side` of it (not zero)
/// is on the negative side. The callers know that side already: for
/// `Plane::through(a, b, c)`, the side of `d` is `orient3d(a, b, c, d)`.
/// Whether the line through `q1 != q2` meets the closed polyhedron: the
/// answer of `poly.line_interval(q1, q2).is_some()`, decided by
/// orientations of the points alone (so exactly, and on probes of binary64
/// points also when the line is parallel to a face, which the face planes'
/// constructed coefficients could not decide).
///
/// Seen along the line, the line is a point `p` and the polyhedron the
/// convex hull of its projected vertices; `orient3d(q1, q2, a, b)` is the
/// orientation of `(p, a', b')`. The line misses the polyhedron exactly
/// when the projected vertices lie in an open half-plane bounded by a line
/// through `p`, together with one open ray from `p` on that line: when some
/// vertex `c` has every other vertex `w` strictly on one side of the plane
/// through the line and `c`, or in that plane on `c`'s side of the line.
/// The candidate `c` is the extreme one found by one pass (if the vertices
/// lie in such a half-plane, the pass ends on its bounding ray); the second
/// pass checks it. Two vertices in the plane through the line and `c` are
/// on the same side of the line when a vertex `u` off that plane sees them
/// on the same side (`orient3d(q1, q2, c, u) == orient3d(q1, q2, w, u)`);
/// a vertex on the line sees every vertex at zero, so it is never on a
/// side, as it should not be.
fn line_meets<N: Scalar>(poly: &ConvexPolyhedron<N>, q1: &Point3<N>, q2: &Point3<N>) -> bool {
    let v = poly.vertices();
    let mut c = 0;
    for w in 1..v.len() {
        if orient3d(q1, q2, &v[c], &v[w]) == Sign::Negative {
            c = w;
        }
    }
    // a vertex off the plane through the line and c (none: c is on the line)
    let Some(u) = (0..v.len()).find(|&u| u != c && orient3d(q1, q2, &v[c], &v[u]) != Sign::Zero)
    else {
        return true;
    };
    let c_side = orient3d(q1, q2, &v[c], &v[u]);
    let misses = (0..v.len()).all(|w| {
        w == c
            || match orient3d(q1, q2, &v[c], &v[w]) {
                Sign::Positive => true,
                Sign::Negative => false,
                Sign::Zero => orient3d(q1, q2, &v[w], &v[u]) == c_side,
            }
    });
    !misses
}

fn oriented<N: Scalar>(plane: Plane<N>, side: Sign) -> Plane<N> {
    if side == Sign::Positive {
        plane.flipped()
    } else {
        plane
    }
}

/// The shadow volume U(Q) of a point light at `q` as half-spaces
/// (docs/geometry.md, section 1): the planes through `q` and each silhouette edge
/// seen from `q` (V's side), and the faces front-facing from `q`.
pub fn point_volume<N: Scalar>(
    poly: &ConvexPolyhedron<N>,
    q: &Point3<N>,
    sil: &Silhouette,
    endpoint: Option<Endpoint>,
) -> Vec<BoundingPlane<N>> {
    let mut out = Vec::new();
    for (f, face) in poly.faces().iter().enumerate() {
        if sil.is_front(f) {
            out.push(BoundingPlane {
                plane: face.plane().clone(),
                source: PlaneSource::FrontFace { face: f },
            });
        }
    }
    let n = sil.loop_vertices.len();
    for k in 0..n {
        let (a, b) = (sil.loop_vertices[k], sil.loop_vertices[(k + 1) % n]);
        if let Some(plane) = edge_plane(poly, q, a, b) {
            out.push(BoundingPlane {
                plane,
                source: PlaneSource::SilhouetteEdge { endpoint, a, b },
            });
        }
    }
    out
}

/// The plane through `q` and the silhouette edge `a -> b`, oriented with V on
/// its non-positive side (`None` if `q`, `a`, `b` are collinear, which never
/// happens for a silhouette edge).
fn edge_plane<N: Scalar>(
    poly: &ConvexPolyhedron<N>,
    q: &Point3<N>,
    a: usize,
    b: usize,
) -> Option<Plane<N>> {
    let v = poly.vertices();
    let side = edge_inside(poly, q, a, b)?;
    Some(oriented(Plane::through(q, &v[a], &v[b]), side))
}

/// The side of the edge's face for the plane through `q` and the edge `ab`:
/// `orient3d(q, a, b, c)` for the first vertex `c` of that face off the
/// plane (the sign of `c` for `Plane::through(q, a, b)`); `None` if the
/// edge has no face or its face lies in that plane.
fn edge_inside<N: Scalar>(
    poly: &ConvexPolyhedron<N>,
    q: &Point3<N>,
    a: usize,
    b: usize,
) -> Option<Sign> {
    let v = poly.vertices();
    let f = poly.face_of_edge(a, b)?;
    poly.faces()[f]
        .vertices
        .iter()
        .filter(|&&c| c != a && c != b)
        .map(|&c| orient3d(q, &v[a], &v[b], &v[c]))
        .find(|&s| s != Sign::Zero)
}

/// The side of `x` for the plane [`edge_plane`] builds through `q` and the
/// edge `ab` (`None` where it builds none), decided by orientations of the
/// points themselves instead of the plane's coefficients: the plane's
/// linear function is a non-zero multiple of `orient3d(q, a, b, .)`, and
/// the face's other vertex it was oriented by lies on its negative side.
/// The answer is the same on every kernel; on probes of binary64 points it
/// is also decided when `x` lies on the plane (a light parallel to a
/// silhouette edge), where the constructed coefficients could not say zero.
fn edge_plane_side<N: Scalar>(
    poly: &ConvexPolyhedron<N>,
    q: &Point3<N>,
    a: usize,
    b: usize,
    x: &Point3<N>,
) -> Option<Sign> {
    let v = poly.vertices();
    let inside = edge_inside(poly, q, a, b)?;
    Some(match orient3d(q, &v[a], &v[b], x) {
        Sign::Zero => Sign::Zero,
        s if s == inside => Sign::Negative,
        _ => Sign::Positive,
    })
}

/// The three shadow volumes of an occluder under the light, as half-spaces.
#[derive(Debug, Clone)]
pub struct ShadowVolumes<N> {
    /// U(Q1).
    pub u1: Vec<BoundingPlane<N>>,
    /// U(Q2).
    pub u2: Vec<BoundingPlane<N>>,
    /// The penumbra volume conv(U(Q1) u U(Q2)), planes (i)-(iv).
    pub penumbra: Vec<BoundingPlane<N>>,
}

impl<N: Scalar> ShadowVolumes<N> {
    /// The umbra volume U(Q1) n U(Q2): both plane lists.
    pub fn umbra(&self) -> impl Iterator<Item = &BoundingPlane<N>> {
        self.u1.iter().chain(self.u2.iter())
    }
}

/// All three volumes.
pub fn shadow_volumes<N: Scalar>(
    poly: &ConvexPolyhedron<N>,
    q1: &Point3<N>,
    q2: &Point3<N>,
    sil1: &Silhouette,
    sil2: &Silhouette,
    tangency: Option<&Tangency>,
) -> ShadowVolumes<N> {
    let u1 = point_volume(poly, q1, sil1, Some(Endpoint::Q1));
    let u2 = point_volume(poly, q2, sil2, Some(Endpoint::Q2));
    let penumbra = penumbra_from_cones(poly, q1, q2, &u1, &u2, tangency);
    ShadowVolumes { u1, u2, penumbra }
}

/// Whether `p` is in the closed intersection of the half-spaces.
pub fn inside_all<'a, N: Scalar + 'a>(
    planes: impl IntoIterator<Item = &'a BoundingPlane<N>>,
    p: &Point3<N>,
) -> bool {
    planes
        .into_iter()
        .all(|bp| bp.plane.side(p) != Sign::Positive)
}

/// The penumbra volume's planes from the two cones U(Q1), U(Q2): (i) the
/// faces in both, (ii)/(iii) the silhouette-edge planes of one cone that leave
/// the other endpoint outside or on them, (iv) the bridge planes.
fn penumbra_from_cones<N: Scalar>(
    poly: &ConvexPolyhedron<N>,
    q1: &Point3<N>,
    q2: &Point3<N>,
    u1: &[BoundingPlane<N>],
    u2: &[BoundingPlane<N>],
    tangency: Option<&Tangency>,
) -> Vec<BoundingPlane<N>> {
    let v = poly.vertices();
    let is_face = |bp: &BoundingPlane<N>| matches!(bp.source, PlaneSource::FrontFace { .. });
    let mut out: Vec<BoundingPlane<N>> = u1
        .iter()
        .filter(|bp| is_face(bp) && u2.iter().any(|o| o.source == bp.source))
        .cloned()
        .collect();
    for (cone, q, other) in [(u1, q1, q2), (u2, q2, q1)] {
        out.extend(
            cone.iter()
                .filter(|bp| match bp.source {
                    PlaneSource::SilhouetteEdge { a, b, .. } => {
                        edge_plane_side(poly, q, a, b, other) != Some(Sign::Negative)
                    }
                    _ => false,
                })
                .cloned(),
        );
    }
    if let Some(t) = tangency {
        for set in [&t.left, &t.right] {
            let Some(&c) = set.first() else { continue };
            // a vertex w off the plane through Q1, Q2 and c, and its side
            // (orient3d(q1, q2, c, w) is the sign of w for that plane)
            let inside = (0..v.len())
                .filter(|&w| w != c)
                .map(|w| orient3d(q1, q2, &v[c], &v[w]))
                .find(|&s| s != Sign::Zero);
            if let Some(side) = inside {
                let plane = oriented(Plane::through(q1, q2, &v[c]), side);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::Rational;
    use crate::model::scene::Scene;
    use crate::shadow::silhouette::silhouette;
    use crate::testing::families::{sample, Family};

    /// `edge_plane_side` is the side the constructed plane gives, exactly:
    /// on the exact kernel, for every silhouette edge of occluders of the
    /// degenerate families, at the other light endpoint, at every vertex,
    /// and at points built on the plane (q + s (a - q) + t (b - q)), where
    /// the answer must be zero.
    #[test]
    fn edge_plane_side_is_the_planes_side() {
        let (mut compared, mut zeros) = (0, 0);
        for name in [
            "edge-line",
            "through-vertex",
            "edge-on",
            "random",
            "coplanar-faces",
        ] {
            for g in sample(Family::from_name(name).unwrap(), 3, 5) {
                let Ok(scene) = Scene::<Rational>::from_desc(&g.desc) else {
                    continue;
                };
                let (q1, q2) = (&scene.light.q1, &scene.light.q2);
                for o in &scene.occluders {
                    let poly = &o.polyhedron;
                    for (q, other) in [(q1, q2), (q2, q1)] {
                        let Ok(sil) = silhouette(poly, q) else {
                            continue;
                        };
                        for bp in point_volume(poly, q, &sil, None) {
                            let PlaneSource::SilhouetteEdge { a, b, .. } = bp.source else {
                                continue;
                            };
                            let v = poly.vertices();
                            let half = Rational::new(1.into(), 2.into());
                            let third = Rational::new(1.into(), 3.into());
                            let on = q
                                .add(&v[a].sub(q).scale(&half))
                                .add(&v[b].sub(q).scale(&third));
                            let mut points: Vec<&Point3<Rational>> = vec![other, &on];
                            points.extend(v.iter());
                            for x in points {
                                let want = bp.plane.side(x);
                                assert_eq!(edge_plane_side(poly, q, a, b, x), Some(want), "{name}");
                                compared += 1;
                                zeros += usize::from(want == Sign::Zero);
                            }
                        }
                    }
                }
            }
        }
        assert!(
            compared > 200 && zeros > 50,
            "{compared} compared, {zeros} zeros"
        );
    }

    /// `line_meets` is `line_interval(..).is_some()`, on the exact kernel:
    /// for the light of every family scene, and for lines through pairs of
    /// vertices, along edges moved by small lattice offsets, and through a
    /// vertex or the light's Q1 and a face's centre.
    #[test]
    fn line_meets_is_the_line_interval_test() {
        let int = |k: i64| Rational::from_integer(k.into());
        let (mut meets, mut misses) = (0, 0);
        let mut rng = crate::rng::SplitMix64(0x11ae);
        for &family in Family::ALL {
            for g in sample(family, 2, 9) {
                let Ok(scene) = Scene::<Rational>::from_desc(&g.desc) else {
                    continue;
                };
                for o in &scene.occluders {
                    let poly = &o.polyhedron;
                    let v = poly.vertices();
                    let mut lines = vec![(scene.light.q1.clone(), scene.light.q2.clone())];
                    let n = v.len();
                    for i in 0..n.min(6) {
                        lines.push((v[i].clone(), v[(i + 1) % n].clone()));
                        lines.push((v[i].clone(), v[(i + 2) % n].clone()));
                        let mut step = || int((rng.next_u64() % 5) as i64 - 2) / int(64);
                        let d = Point3::new(step(), step(), step());
                        lines.push((v[i].add(&d), v[(i + 1) % n].add(&d)));
                    }
                    for f in poly.faces().iter().take(4) {
                        let mut centre = Point3::new(int(0), int(0), int(0));
                        for &i in f.vertices.iter() {
                            centre = centre.add(&v[i]);
                        }
                        let centre = centre.scale(&(int(1) / int(f.vertices.len() as i64)));
                        lines.push((v[0].clone(), centre.clone()));
                        lines.push((scene.light.q1.clone(), centre));
                    }
                    for (a, b) in lines {
                        if a == b {
                            continue;
                        }
                        let want = poly.line_interval(&a, &b).is_some();
                        assert_eq!(line_meets(poly, &a, &b), want, "{}", family.name());
                        if want {
                            meets += 1;
                        } else {
                            misses += 1;
                        }
                    }
                }
            }
        }
        assert!(meets > 100 && misses > 100, "{meets} meet, {misses} miss");
    }
}
