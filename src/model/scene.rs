//! The validated scene: a linear light, convex occluders and convex receivers.
//!
//! [`Scene::from_desc`] turns the parsed JSON description
//! ([`crate::io::scene::SceneDesc`]) into exact, validated geometry and reports
//! every problem it finds, each with the JSON path of the object at fault.

use crate::io::number::nearest_f64;
use crate::io::scene::{
    parse_scene_with, CameraDesc, LightDesc, OccluderDesc, OpticsDesc, PerFace, SceneDesc,
    SceneError, SurfaceDesc,
};
use crate::kernel::constructions::{Chart, Plane};
use crate::kernel::{certified, orient2d, Filtered, Point2, Point3, Probe, Rational, Scalar, Sign};
use crate::light::illuminance::Distribution;
use crate::model::polyhedron::{ConvexPolyhedron, PolyhedronError, Twin};
use crate::shadow::silhouette::{silhouette, SilhouetteError};

/// The linear light source: the segment from `q1` to `q2` (a point if equal).
#[derive(Debug, Clone)]
pub struct Light<N> {
    /// First endpoint.
    pub q1: Point3<N>,
    /// Second endpoint.
    pub q2: Point3<N>,
}

impl<N: Scalar> PartialEq for Light<N> {
    fn eq(&self, o: &Self) -> bool {
        self.q1 == o.q1 && self.q2 == o.q2
    }
}

/// A named convex occluder.
#[derive(Debug, Clone)]
pub struct Occluder<N> {
    /// Unique name.
    pub name: String,
    /// Its validated geometry.
    pub polyhedron: ConvexPolyhedron<N>,
}

/// A named convex receiver polygon.
#[derive(Debug, Clone)]
pub struct Receiver<N> {
    /// Unique name.
    pub name: String,
    /// Vertices in space, counter-clockwise seen from the lit side.
    pub vertices: Vec<Point3<N>>,
    /// The chart of its plane (the plane's normal points to the lit side).
    pub chart: Chart<N>,
    /// The vertices in the chart (counter-clockwise, convex, possibly with
    /// collinear vertices).
    pub polygon: Vec<Point2<N>>,
}

/// A validated scene over the scalar `N`.
#[derive(Debug, Clone)]
pub struct Scene<N> {
    /// The light.
    pub light: Light<N>,
    /// Occluders, in input order.
    pub occluders: Vec<Occluder<N>>,
    /// Receivers, in input order.
    pub receivers: Vec<Receiver<N>>,
    /// Photometry and camera (binary64: these feed the inexact radiometric
    /// path, never a predicate).
    pub optics: Optics,
}

/// The diffuse surface properties of one face.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Surface {
    /// Diffuse reflectance in [0, 1] (default [`Surface::DEFAULT_REFLECTANCE`]).
    pub reflectance: f64,
    /// Emitted radiant exitance, >= 0 (default 0).
    pub emission: f64,
}

impl Surface {
    /// The reflectance of a face that gives none.
    pub const DEFAULT_REFLECTANCE: f64 = 0.5;
}

impl Default for Surface {
    fn default() -> Self {
        Surface {
            reflectance: Self::DEFAULT_REFLECTANCE,
            emission: 0.0,
        }
    }
}

/// The optional photometric fields of a scene, with their defaults filled
/// in: light intensity 1 per unit length, Lambertian distribution, every face
/// of reflectance 1/2 and emission 0, no camera.
#[derive(Debug, Clone, PartialEq)]
pub struct Optics {
    /// The light's intensity per unit length.
    pub intensity: f64,
    /// The light's angular distribution.
    pub distribution: Distribution,
    /// Per occluder, per face (missing entries take the default).
    pub occluder_faces: Vec<Vec<Surface>>,
    /// Per receiver (missing entries take the default).
    pub receivers: Vec<Surface>,
    /// The camera, if the scene gives one.
    pub camera: Option<CameraDesc>,
}

impl Default for Optics {
    fn default() -> Self {
        Optics {
            intensity: 1.0,
            distribution: Distribution::Lambertian,
            occluder_faces: Vec::new(),
            receivers: Vec::new(),
            camera: None,
        }
    }
}

impl Optics {
    /// The surface of face `face` of occluder `occluder`.
    pub fn occluder_face(&self, occluder: usize, face: usize) -> Surface {
        self.occluder_faces
            .get(occluder)
            .and_then(|f| f.get(face))
            .copied()
            .unwrap_or_default()
    }

    /// The surface of receiver `receiver`.
    pub fn receiver(&self, receiver: usize) -> Surface {
        self.receivers.get(receiver).copied().unwrap_or_default()
    }

    /// Reads the optional fields of a parsed scene; `faces[i]` is the face
    /// count of occluder `i`, `receivers` the number of receivers.
    pub fn from_desc(desc: &OpticsDesc, faces: &[usize], receivers: usize) -> Optics {
        let value = |v: &Option<PerFace>, face: usize, default: f64| match v {
            None => default,
            Some(PerFace::All(q)) => nearest_f64(q),
            Some(PerFace::Each(qs)) => qs.get(face).map(nearest_f64).unwrap_or(default),
        };
        let surface = |s: Option<&SurfaceDesc>, face: usize| match s {
            None => Surface::default(),
            Some(s) => Surface {
                reflectance: value(&s.reflectance, face, Surface::DEFAULT_REFLECTANCE),
                emission: value(&s.emission, face, 0.0),
            },
        };
        Optics {
            intensity: desc.intensity.as_ref().map(nearest_f64).unwrap_or(1.0),
            distribution: desc
                .distribution
                .as_deref()
                .and_then(Distribution::parse)
                .unwrap_or(Distribution::Lambertian),
            occluder_faces: faces
                .iter()
                .enumerate()
                .map(|(o, &n)| (0..n).map(|f| surface(desc.occluders.get(o), f)).collect())
                .collect(),
            receivers: (0..receivers)
                .map(|r| surface(desc.receivers.get(r), 0))
                .collect(),
            camera: desc.camera.clone(),
        }
    }
}

/// Why a receiver polygon is invalid.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ReceiverError {
    /// An index of `plane_through` is past the vertex list.
    #[error("plane_through: vertex index {index} is out of range (there are {count} vertices)")]
    PlaneThroughIndex {
        /// The index.
        index: usize,
        /// Number of vertices.
        count: usize,
    },
    /// The three vertices of `plane_through` are collinear.
    #[error("plane_through: vertices {0}, {1} and {2} are collinear and span no plane")]
    PlaneThroughCollinear(usize, usize, usize),
    /// Fewer than three vertices.
    #[error("a receiver needs at least 3 vertices, got {count}")]
    TooFewVertices {
        /// Number given.
        count: usize,
    },
    /// Two vertices share a position.
    #[error("vertices {first} and {second} are at the same position")]
    DuplicateVertex {
        /// Lower index.
        first: usize,
        /// Higher index.
        second: usize,
    },
    /// All vertices collinear.
    #[error("the receiver has zero area (its vertices are collinear)")]
    ZeroArea,
    /// A vertex is off the plane of the others.
    #[error("the receiver is not planar: vertex {vertex} is off the plane of the others (for vertices from floating-point arithmetic, \"plane_through\": [i, j, k] takes the plane through three of them and projects the others onto it exactly, docs/formats.md)")]
    NonPlanar {
        /// The vertex off the plane.
        vertex: usize,
    },
    /// Not a convex polygon.
    #[error("the receiver is not a convex polygon: vertex {vertex} lies strictly outside its edge {a}-{b}")]
    NonConvex {
        /// The vertex on the wrong side.
        vertex: usize,
        /// Edge start.
        a: usize,
        /// Edge end.
        b: usize,
    },
}

/// One problem of a scene, with the JSON path of the object at fault.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SceneProblem {
    /// The JSON could not be read as a scene.
    #[error("{0}")]
    Parse(SceneError),
    /// An occluder is not a valid convex polyhedron.
    #[error("occluders[{index}] ({name:?}): {error}")]
    Occluder {
        /// Index in `occluders`.
        index: usize,
        /// Its name.
        name: String,
        /// What is wrong.
        error: PolyhedronError,
    },
    /// A hull occluder's points have no convex hull of positive volume.
    #[error("occluders[{index}] ({name:?}): hull: {error}")]
    Hull {
        /// Index in `occluders`.
        index: usize,
        /// Its name.
        name: String,
        /// What is wrong.
        error: crate::model::hull3d::HullError,
    },
    /// A receiver is not a valid convex polygon.
    #[error("receivers[{index}] ({name:?}): {error}")]
    Receiver {
        /// Index in `receivers`.
        index: usize,
        /// Its name.
        name: String,
        /// What is wrong.
        error: ReceiverError,
    },
    /// A light endpoint is inside or on an occluder.
    #[error("light.{endpoint}: the light endpoint is {what} occluders[{index}] ({name:?}); the light must be outside every occluder")]
    LightInOccluder {
        /// "q1" or "q2".
        endpoint: &'static str,
        /// "inside" or "on the surface of".
        what: &'static str,
        /// Occluder index.
        index: usize,
        /// Occluder name.
        name: String,
    },
    /// A light endpoint lies on a receiver polygon.
    #[error("light.{endpoint}: the light endpoint lies on receivers[{index}] ({name:?}); a light on a receiver has no lit side")]
    LightOnReceiver {
        /// "q1" or "q2".
        endpoint: &'static str,
        /// Receiver index.
        index: usize,
        /// Receiver name.
        name: String,
    },
    /// The light segment passes through an occluder.
    #[error("light: the light segment passes through occluders[{index}] ({name:?}); the light must not meet any occluder")]
    LightThroughOccluder {
        /// Occluder index.
        index: usize,
        /// Occluder name.
        name: String,
    },
}

impl SceneProblem {
    /// The JSON path of the object at fault (`$` for the whole document).
    pub fn path(&self) -> String {
        match self {
            SceneProblem::Parse(e) => e.path.clone(),
            SceneProblem::Occluder { index, .. } | SceneProblem::Hull { index, .. } => {
                format!("occluders[{index}]")
            }
            SceneProblem::Receiver { index, .. } => format!("receivers[{index}]"),
            SceneProblem::LightInOccluder { endpoint, .. }
            | SceneProblem::LightOnReceiver { endpoint, .. } => {
                format!("light.{endpoint}")
            }
            SceneProblem::LightThroughOccluder { .. } => "light".into(),
        }
    }
}

fn point([x, y, z]: [Rational; 3]) -> Point3<Rational> {
    Point3::new(x, y, z)
}

/// The vertices with every one but `ijk` replaced by its exact orthogonal
/// projection onto the plane through the vertices `ijk`: `p - ((n . p - d) /
/// (n . n)) n`, a rational point.
fn project_onto_plane_through(
    mut vertices: Vec<Point3<Rational>>,
    ijk: [usize; 3],
) -> Result<Vec<Point3<Rational>>, ReceiverError> {
    let count = vertices.len();
    if let Some(&index) = ijk.iter().find(|&&i| i >= count) {
        return Err(ReceiverError::PlaneThroughIndex { index, count });
    }
    let [i, j, k] = ijk;
    let plane = Plane::through(&vertices[i], &vertices[j], &vertices[k]);
    if plane.normal.is_zero() {
        return Err(ReceiverError::PlaneThroughCollinear(i, j, k));
    }
    let nn = plane.normal.dot(&plane.normal);
    for (m, v) in vertices.iter_mut().enumerate() {
        if m != i && m != j && m != k {
            let t = plane.eval(v) / nn.clone();
            *v = v.sub(&plane.normal.scale(&t));
        }
    }
    Ok(vertices)
}

/// Validates a receiver polygon (exactly): at least three vertices, no two
/// equal, a nonzero Newell normal, every vertex on the plane of that normal
/// through the first, and every vertex on or left of every edge in the
/// plane's chart. The rules are decided first on interval probes of the
/// vertices; when every decision there is certain (almost always), that is
/// the verdict and the exact receiver is only built (its plane, chart and
/// chart polygon), without deciding the rules again on rationals; otherwise
/// the rules run on the rationals. Either way the first broken rule, in the
/// order above, is the one reported.
pub fn validate_receiver(
    name: &str,
    vertices: Vec<Point3<Rational>>,
) -> Result<Receiver<Rational>, ReceiverError> {
    let probes: Vec<Point3<Probe>> = vertices
        .iter()
        .map(|p| p.map(Probe::from_rational))
        .collect();
    let (verdict, sure) = certified(|| receiver_rules(&probes).map(|_| ()));
    let (chart, polygon) = if sure {
        verdict?;
        let plane = Plane::with_normal(newell_normal(&vertices), &vertices[0]);
        let chart = Chart::new(plane).ok_or(ReceiverError::ZeroArea)?;
        let polygon = vertices.iter().map(|p| chart.to_chart(p)).collect();
        (chart, polygon)
    } else {
        receiver_rules(&vertices)?
    };
    Ok(Receiver {
        name: name.to_string(),
        vertices,
        chart,
        polygon,
    })
}

/// The Newell normal of a closed polygon: the sum of the cross products of
/// consecutive vertices (twice the vector area).
fn newell_normal<N: Scalar>(vertices: &[Point3<N>]) -> Point3<N> {
    let n = vertices.len();
    let mut newell = Point3::new(N::zero(), N::zero(), N::zero());
    for i in 0..n {
        newell = newell.add(&vertices[i].cross(&vertices[(i + 1) % n]));
    }
    newell
}

/// The receiver rules of [`validate_receiver`] in any kernel, returning the
/// chart of the receiver's plane and the polygon in it.
fn receiver_rules<N: Scalar>(
    vertices: &[Point3<N>],
) -> Result<(Chart<N>, Vec<Point2<N>>), ReceiverError> {
    use ReceiverError as E;
    let n = vertices.len();
    if n < 3 {
        return Err(E::TooFewVertices { count: n });
    }
    for i in 0..n {
        for j in i + 1..n {
            if vertices[i] == vertices[j] {
                return Err(E::DuplicateVertex {
                    first: i,
                    second: j,
                });
            }
        }
    }
    let newell = newell_normal(vertices);
    if newell.is_zero() {
        return Err(E::ZeroArea);
    }
    let plane = Plane::with_normal(newell, &vertices[0]);
    if let Some(v) = (0..n).find(|&i| plane.side(&vertices[i]) != Sign::Zero) {
        return Err(E::NonPlanar { vertex: v });
    }
    let chart = Chart::new(plane).ok_or(E::ZeroArea)?;
    let polygon: Vec<Point2<N>> = vertices.iter().map(|p| chart.to_chart(p)).collect();
    for k in 0..n {
        for m in 0..n {
            if orient2d(&polygon[k], &polygon[(k + 1) % n], &polygon[m]) == Sign::Negative {
                return Err(E::NonConvex {
                    vertex: m,
                    a: k,
                    b: (k + 1) % n,
                });
            }
        }
    }
    Ok((chart, polygon))
}

impl<N: Scalar> Receiver<N> {
    /// A receiver from vertices already known to be valid on `plane` (a
    /// conversion or scaling of a validated receiver): the chart of the plane
    /// and the vertices in it. `None` if the plane's normal is zero.
    fn on_plane(name: &str, vertices: Vec<Point3<N>>, plane: Plane<N>) -> Option<Receiver<N>> {
        let chart = Chart::new(plane)?;
        let polygon = vertices.iter().map(|v| chart.to_chart(v)).collect();
        Some(Receiver {
            name: name.to_string(),
            vertices,
            chart,
            polygon,
        })
    }
}

impl<N: Scalar> Scene<N> {
    /// The geometry of the scene with `f` applied to every number (points,
    /// planes and charts), nothing rebuilt or decided again: for a kernel's
    /// first pass on enclosures of the same values. The optics and the
    /// names are not copied (the copy has the default optics and empty
    /// names: it is for computing, and a name costs an allocation).
    pub fn map_geometry<M: Scalar>(&self, mut f: impl FnMut(&N) -> M) -> Scene<M> {
        Scene {
            light: Light {
                q1: self.light.q1.map(&mut f),
                q2: self.light.q2.map(&mut f),
            },
            occluders: self
                .occluders
                .iter()
                .map(|o| Occluder {
                    name: String::new(),
                    polyhedron: o.polyhedron.map(&mut f),
                })
                .collect(),
            receivers: self
                .receivers
                .iter()
                .map(|r| Receiver {
                    name: String::new(),
                    vertices: r.vertices.iter().map(|v| v.map(&mut f)).collect(),
                    chart: r.chart.map(&mut f),
                    polygon: r.polygon.iter().map(|v| v.map(&mut f)).collect(),
                })
                .collect(),
            optics: Optics::default(),
        }
    }

    /// A copy of the geometry (light, occluders, receivers) with the
    /// default optics and empty names (see [`Scene::map_geometry`]).
    pub fn geometry(&self) -> Scene<N> {
        self.geometry_of(0..self.occluders.len())
    }

    /// [`Scene::geometry`] with only the occluders of `range` (the first of
    /// them is the copy's occluder 0).
    pub fn geometry_of(&self, range: std::ops::Range<usize>) -> Scene<N> {
        Scene {
            light: self.light.clone(),
            occluders: self.occluders[range]
                .iter()
                .map(|o| Occluder {
                    name: String::new(),
                    polyhedron: o.polyhedron.clone(),
                })
                .collect(),
            receivers: self
                .receivers
                .iter()
                .map(|r| Receiver {
                    name: String::new(),
                    vertices: r.vertices.clone(),
                    chart: r.chart.clone(),
                    polygon: r.polygon.clone(),
                })
                .collect(),
            optics: Optics::default(),
        }
    }

    /// A copy scaled by the power of two `2^-e` that brings the largest
    /// coordinate magnitude near 1, with the factor `2^e` that scales results
    /// back; `None` when that magnitude is already within 2^±100 of 1 (or
    /// every coordinate is zero).
    ///
    /// Shadows commute with scaling about the origin: every construction
    /// of the pipeline is homogeneous of degree 1 in the coordinates and
    /// every predicate is a sign that a positive factor keeps. So the shadows
    /// of the copy, times `2^e`, are exactly those of the scene. The copy's
    /// face planes are rebuilt through its vertices; a receiver keeps its
    /// plane's normal and scales its offset.
    pub fn unit_scaled(&self) -> Option<(Scene<N>, N)> {
        // The magnitude needs no exactness (any power of two scales
        // exactly), so it is read from the first-pass enclosures, which
        // costs nothing even for values that are not binary64.
        let mut m = 0f64;
        let mut see = |p: &Point3<N>| {
            for c in [&p.x, &p.y, &p.z] {
                let c = c.to_probe().to_f64();
                if c.is_finite() {
                    m = m.max(c.abs());
                }
            }
        };
        see(&self.light.q1);
        see(&self.light.q2);
        self.occluders
            .iter()
            .flat_map(|o| o.polyhedron.vertices())
            .for_each(&mut see);
        self.receivers
            .iter()
            .flat_map(|r| &r.vertices)
            .for_each(&mut see);
        if m == 0.0 {
            return None;
        }
        let e = ((m.to_bits() >> 52) & 0x7ff) as i64 - 1023;
        if e.abs() <= 100 {
            return None;
        }
        let pow2 = |k: i64| {
            let one = num_bigint::BigInt::from(1);
            let p = one.clone() << k.unsigned_abs();
            N::from_rational(&if k >= 0 {
                Rational::from_integer(p)
            } else {
                Rational::new(one, p)
            })
        };
        let (down, up) = (pow2(-e), pow2(e));
        let receivers = self
            .receivers
            .iter()
            .map(|r| {
                let plane = r.chart.plane();
                let plane = Plane {
                    normal: plane.normal.clone(),
                    offset: plane.offset.clone() * down.clone(),
                };
                let vertices = r.vertices.iter().map(|v| v.scale(&down)).collect();
                Receiver::on_plane(&r.name, vertices, plane)
            })
            .collect::<Option<Vec<_>>>()?;
        let scene = Scene {
            light: Light {
                q1: self.light.q1.scale(&down),
                q2: self.light.q2.scale(&down),
            },
            occluders: self
                .occluders
                .iter()
                .map(|o| Occluder {
                    name: o.name.clone(),
                    polyhedron: o.polyhedron.scaled(&down),
                })
                .collect(),
            receivers,
            optics: self.optics.clone(),
        };
        Some((scene, up))
    }
}

/// What the light's rules find on one occluder: each endpoint inside or on
/// its surface (`(endpoint, what)` as [`SceneProblem::LightInOccluder`]
/// words it), and whether the segment between them, when neither is, passes
/// through it.
struct LightRules {
    inside: Vec<(&'static str, &'static str)>,
    through: bool,
}

/// The light's rules on one occluder, on any scalar (exact answers on the
/// filtered kernel; on probes, when [`certified`]).
fn light_rules<N: Scalar>(poly: &ConvexPolyhedron<N>, light: &[Point3<N>; 2]) -> LightRules {
    let mut inside = Vec::new();
    for (endpoint, q) in [("q1", &light[0]), ("q2", &light[1])] {
        if let Err(e) = silhouette(poly, q) {
            let what = match e {
                SilhouetteError::OnSurface { .. } => "on the surface of",
                _ => "inside",
            };
            inside.push((endpoint, what));
        }
    }
    let through =
        inside.is_empty() && crate::shadow::direct::segment_meets(poly, &light[0], &light[1]);
    LightRules { inside, through }
}

/// Validates occluder `index` of a scene: the polyhedron (or the hull of its
/// points) and the light's rules against it, decided on the fast twins.
fn occluder_from_desc(
    index: usize,
    o: OccluderDesc,
    fast_light: &[Point3<Filtered>; 2],
) -> Validated {
    let mut problems = Vec::new();
    let verts: Vec<Point3<Rational>> = o.vertices.into_iter().map(point).collect();
    let built = if o.hull {
        // the exact hull of the points, validated by the builder
        match crate::model::hull3d::convex_hull_both(
            &verts,
            crate::model::hull3d::HullFaces::Merged,
        ) {
            Ok(both) => Ok(both),
            Err(error) => {
                problems.push(SceneProblem::Hull {
                    index,
                    name: o.name.clone(),
                    error,
                });
                return (None, problems);
            }
        }
    } else {
        ConvexPolyhedron::validated(verts, o.faces)
    };
    match built {
        Ok((polyhedron, twin)) => {
            let rules = match &twin {
                Twin::Probe(probe) => {
                    let light = fast_light.clone().map(|q| q.map(|x| x.to_probe()));
                    match certified(|| light_rules(probe, &light)) {
                        (rules, true) => rules,
                        (_, false) => light_rules(&polyhedron.convert(), fast_light),
                    }
                }
                Twin::Filtered(fast) => light_rules(fast, fast_light),
            };
            for (endpoint, what) in rules.inside {
                problems.push(SceneProblem::LightInOccluder {
                    endpoint,
                    what,
                    index,
                    name: o.name.clone(),
                });
            }
            if rules.through {
                problems.push(SceneProblem::LightThroughOccluder {
                    index,
                    name: o.name.clone(),
                });
            }
            (
                Some(Occluder {
                    name: o.name,
                    polyhedron,
                }),
                problems,
            )
        }
        Err(error) => {
            problems.push(SceneProblem::Occluder {
                index,
                name: o.name,
                error,
            });
            (None, problems)
        }
    }
}

/// What validating one occluder gives: the occluder if it is valid, and the
/// problems found.
type Validated = (Option<Occluder<Rational>>, Vec<SceneProblem>);

/// The light's end points on the filtered kernel, against which each
/// occluder's light rules are decided.
fn fast_light(light: &LightDesc) -> [Point3<Filtered>; 2] {
    let f = Filtered::from_rational;
    [&light.q1, &light.q2].map(|[x, y, z]| Point3::new(f(x), f(y), f(z)))
}

impl Scene<Rational> {
    /// Parses and validates a scene from JSON text.
    ///
    /// Each occluder is validated as soon as it is parsed, on the thread
    /// that parsed it (the occluders of a long list on the rayon pool:
    /// `io::scene::parse_scene_with`); the problems are those of
    /// [`Scene::from_desc`] on the parsed description, in the same order.
    pub fn from_json(text: &str) -> Result<Self, Vec<SceneProblem>> {
        let (desc, validated, duplicates) =
            parse_scene_with(text, fast_light, |light, index, o| {
                occluder_from_desc(index, o, light)
            })
            .map_err(|e| vec![SceneProblem::Parse(e)])?;
        let mut problems: Vec<SceneProblem> =
            duplicates.into_iter().map(SceneProblem::Parse).collect();
        match Self::assembled(desc, validated) {
            Ok(scene) if problems.is_empty() => Ok(scene),
            Ok(_) => Err(problems),
            Err(more) => {
                problems.extend(more);
                Err(problems)
            }
        }
    }

    /// Validates a parsed scene, reporting every problem found.
    pub fn from_desc(desc: &SceneDesc) -> Result<Self, Vec<SceneProblem>> {
        Self::from_desc_owned(desc.clone())
    }

    /// [`Scene::from_desc`] on a description it may take apart: the
    /// coordinates move into the scene instead of being copied (a large
    /// scene is held once, not twice, while it is validated).
    pub fn from_desc_owned(mut desc: SceneDesc) -> Result<Self, Vec<SceneProblem>> {
        let light = fast_light(&desc.light);
        let validated = std::mem::take(&mut desc.occluders)
            .into_iter()
            .enumerate()
            .map(|(index, o)| occluder_from_desc(index, o, &light))
            .collect();
        Self::assembled(desc, validated)
    }

    /// The scene of a description whose occluders are validated already
    /// (`validated`, in scene order; `desc.occluders` is not read): the
    /// receivers validated, the light's rules against them decided, and
    /// every problem reported.
    fn assembled(desc: SceneDesc, validated: Vec<Validated>) -> Result<Self, Vec<SceneProblem>> {
        let SceneDesc {
            light,
            occluders: _,
            receivers: receiver_descs,
            optics,
        } = desc;
        let mut problems = Vec::new();
        let light = Light {
            q1: point(light.q1),
            q2: point(light.q2),
        };
        let receiver_count = receiver_descs.len();
        let mut occluders = Vec::with_capacity(validated.len());
        for (occluder, found) in validated {
            problems.extend(found);
            occluders.extend(occluder);
        }
        let mut receivers = Vec::new();
        for (index, r) in receiver_descs.into_iter().enumerate() {
            let vertices: Vec<Point3<Rational>> = r.vertices.into_iter().map(point).collect();
            let vertices = match r.plane_through {
                None => Ok(vertices),
                Some(ijk) => project_onto_plane_through(vertices, ijk),
            };
            match vertices.and_then(|v| validate_receiver(&r.name, v)) {
                Ok(rec) => {
                    for (endpoint, q) in [("q1", &light.q1), ("q2", &light.q2)] {
                        let on_plane = rec.chart.plane().side(q) == Sign::Zero;
                        if on_plane
                            && crate::model::polygon::contains(&rec.polygon, &rec.chart.to_chart(q))
                        {
                            problems.push(SceneProblem::LightOnReceiver {
                                endpoint,
                                index,
                                name: r.name.clone(),
                            });
                        }
                    }
                    receivers.push(rec)
                }
                Err(error) => problems.push(SceneProblem::Receiver {
                    index,
                    name: r.name.clone(),
                    error,
                }),
            }
        }
        if problems.is_empty() {
            let faces: Vec<usize> = occluders
                .iter()
                .map(|o| o.polyhedron.faces().len())
                .collect();
            Ok(Scene {
                light,
                occluders,
                receivers,
                optics: Optics::from_desc(&optics, &faces, receiver_count),
            })
        } else {
            Err(problems)
        }
    }

    /// The same scene over another scalar (see [`ConvexPolyhedron::convert`]).
    pub fn convert<M: Scalar>(&self) -> Scene<M> {
        let p = |q: &Point3<Rational>| {
            Point3::new(
                M::from_rational(&q.x),
                M::from_rational(&q.y),
                M::from_rational(&q.z),
            )
        };
        Scene {
            light: Light {
                q1: p(&self.light.q1),
                q2: p(&self.light.q2),
            },
            occluders: self
                .occluders
                .iter()
                .map(|o| Occluder {
                    name: o.name.clone(),
                    polyhedron: o.polyhedron.convert(),
                })
                .collect(),
            receivers: self
                .receivers
                .iter()
                .filter_map(|r| {
                    let plane = r.chart.plane();
                    let plane = Plane {
                        normal: p(&plane.normal),
                        offset: M::from_rational(&plane.offset),
                    };
                    Receiver::on_plane(&r.name, r.vertices.iter().map(p).collect(), plane)
                })
                .collect(),
            optics: self.optics.clone(),
        }
    }
}

#[cfg(test)]
mod receiver_tests {
    use super::*;

    fn q(n: i64, d: i64) -> Rational {
        Rational::new(n.into(), d.into())
    }

    fn p(x: Rational, y: Rational, z: Rational) -> Point3<Rational> {
        Point3::new(x, y, z)
    }

    /// `validate_receiver` (the probe pass, then only the construction when
    /// it is sure) gives what the rules give on the rationals alone: the same
    /// plane and chart polygon, or the same first error, on valid receivers
    /// and on every rule broken clearly and by 2^-80 (where the probes
    /// cannot decide and the rules run on the rationals). Both paths are
    /// reached.
    #[test]
    fn probe_first_validation_is_the_exact_rules() {
        let tiny = q(1, 1) / Rational::from_integer(num_bigint::BigInt::from(2).pow(80));
        let (zero, one, two) = (q(0, 1), q(1, 1), q(2, 1));
        let square = |z: Rational| {
            vec![
                p(zero.clone(), zero.clone(), z.clone()),
                p(two.clone(), zero.clone(), z.clone()),
                p(two.clone(), two.clone(), z.clone()),
                p(zero.clone(), two.clone(), z),
            ]
        };
        let tilted = vec![
            p(q(0, 1), q(0, 1), q(0, 1)),
            p(q(3, 1), q(0, 1), q(1, 1)),
            p(q(3, 1), q(2, 1), q(3, 1)),
            p(q(0, 1), q(2, 1), q(2, 1)),
        ];
        let mut cases: Vec<Vec<Point3<Rational>>> = vec![
            square(zero.clone()),
            square(q(-7, 3)),
            tilted.clone(),
            {
                let mut t = tilted.clone();
                // the other way round: the Newell normal turns over with
                // it, so the chart polygon is counter-clockwise again
                t.reverse();
                t
            },
            vec![p(zero.clone(), zero.clone(), zero.clone())],
            square(zero.clone())[..2].to_vec(),
        ];
        // a duplicate vertex, exact and off by 2^-80
        let mut dup = square(zero.clone());
        dup[2] = dup[0].clone();
        cases.push(dup);
        let mut near_dup = square(zero.clone());
        near_dup.insert(1, p(tiny.clone(), zero.clone(), zero.clone()));
        cases.push(near_dup);
        // collinear: zero area, exactly and nearly
        cases.push(vec![
            p(zero.clone(), zero.clone(), zero.clone()),
            p(one.clone(), one.clone(), zero.clone()),
            p(two.clone(), two.clone(), zero.clone()),
        ]);
        cases.push(vec![
            p(zero.clone(), zero.clone(), zero.clone()),
            p(one.clone(), &one + &tiny, zero.clone()),
            p(two.clone(), two.clone(), zero.clone()),
        ]);
        // one vertex off the plane, clearly and by 2^-80
        for off in [q(1, 10), tiny.clone(), -tiny.clone()] {
            let mut s = square(zero.clone());
            s[2].z = off.clone();
            cases.push(s);
            let mut t = tilted.clone();
            t[3].z = &t[3].z + &off;
            cases.push(t);
        }
        // a fifth vertex on the top edge moved in (reflex: clearly and by
        // 2^-80), left on it, and moved out (convex again); and the same
        // vertex put second, which makes the loop cross itself
        for dent in [q(1, 2), tiny.clone(), q(0, 1), -tiny.clone()] {
            let mut s = square(zero.clone());
            s.insert(1, p(q(1, 1), &two - &dent, zero.clone()));
            cases.push(s);
            let mut s = square(zero.clone());
            s.insert(3, p(q(1, 1), &two - &dent, zero.clone()));
            cases.push(s);
        }
        // clockwise
        let mut cw = square(zero.clone());
        cw.reverse();
        cases.push(cw);
        let (mut sure_seen, mut unsure_seen) = (false, false);
        for (i, v) in cases.into_iter().enumerate() {
            let probes: Vec<Point3<Probe>> =
                v.iter().map(|x| x.map(Probe::from_rational)).collect();
            let (_, sure) = certified(|| receiver_rules(&probes).map(|_| ()));
            sure_seen |= sure;
            unsure_seen |= !sure;
            let exact = receiver_rules(&v);
            let got = validate_receiver("r", v);
            match (&got, &exact) {
                (Ok(r), Ok((chart, polygon))) => {
                    assert_eq!(r.chart.plane(), chart.plane(), "case {i}: plane");
                    assert_eq!(&r.polygon, polygon, "case {i}: chart polygon");
                }
                (Err(a), Err(b)) => assert_eq!(a, b, "case {i}: error"),
                _ => panic!(
                    "case {i}: {:?} against {:?}",
                    got.as_ref().err(),
                    exact.as_ref().err()
                ),
            }
        }
        assert!(
            sure_seen && unsure_seen,
            "both paths: {sure_seen} {unsure_seen}"
        );
    }
}

#[cfg(test)]
mod long_list_tests {
    use super::*;
    use crate::io::scene::{parse_scene_all, SceneErrorKind};
    use crate::testing::families::boxes_scene;

    /// A scene of 200 occluders: the lists are parsed and validated on the
    /// rayon pool (`parse_scene_with`).
    fn long() -> SceneDesc {
        boxes_scene(200, 7)
    }

    fn text(desc: &SceneDesc) -> String {
        desc.to_json().to_string()
    }

    /// The problems of a long scene read by `from_json` (each occluder
    /// validated where it was parsed) are those of the serial rules: the
    /// duplicate names found by hand below, then `from_desc_owned` (one
    /// occluder after the other) on the parsed description.
    #[test]
    fn long_lists_report_the_serial_problems_in_order() {
        let valid = long();
        let scene = Scene::from_json(&text(&valid)).unwrap();
        let names: Vec<&str> = scene.occluders.iter().map(|o| o.name.as_str()).collect();
        let expected: Vec<&str> = valid.occluders.iter().map(|o| o.name.as_str()).collect();
        assert_eq!(names, expected);

        let mut broken = long();
        let name3 = broken.occluders[3].name.clone();
        let name40 = broken.occluders[40].name.clone();
        broken.occluders[180].name = name3.clone();
        broken.occluders[90].name = name40.clone();
        broken.occluders[120].name = name3.clone();
        broken.occluders[7].faces[0].reverse(); // inconsistent orientation
        let v = broken.occluders[150].vertices[0].clone();
        broken.occluders[150].vertices[1] = v; // a repeated vertex
        broken.occluders[199].faces.truncate(3); // too few faces
        let found = Scene::from_json(&text(&broken)).unwrap_err();
        let dup = |at: usize, first: usize, name: &str| {
            SceneProblem::Parse(SceneError {
                path: format!("occluders[{at}].name"),
                kind: SceneErrorKind::DuplicateName {
                    name: name.to_string(),
                    first: format!("occluders[{first}]"),
                },
            })
        };
        let (desc, _) = parse_scene_all(&text(&broken)).unwrap();
        let serial = Scene::from_desc_owned(desc).unwrap_err();
        let mut expected = vec![
            dup(90, 40, &name40),
            dup(120, 3, &name3),
            dup(180, 3, &name3),
        ];
        expected.extend(serial.iter().cloned());
        assert_eq!(found, expected);
        // the serial rules name the three broken occluders, in order
        let named: Vec<usize> = serial
            .iter()
            .map(|p| match p {
                SceneProblem::Occluder { index, .. } => *index,
                other => panic!("unexpected {other}"),
            })
            .collect();
        assert_eq!(named, vec![7, 150, 199]);
    }

    /// With parse errors in several occluders of a long list, the one
    /// reported is the first in list order.
    #[test]
    fn long_lists_report_their_first_parse_error() {
        let desc = long();
        let mut value = desc.to_json();
        value["occluders"][150]["vertices"][2][1] = "abc".into();
        value["occluders"][90]["faces"][1][1] = "x".into();
        value["occluders"][120]["extra"] = 1.into();
        let found = Scene::from_json(&value.to_string()).unwrap_err();
        assert_eq!(found.len(), 1, "{found:?}");
        match &found[0] {
            SceneProblem::Parse(e) => assert_eq!(e.path, "occluders[90].faces[1][1]", "{e}"),
            other => panic!("unexpected {other}"),
        }
    }
}
