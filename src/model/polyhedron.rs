//! Convex polyhedra: the occluder model and its validation.
//!
//! A [`ConvexPolyhedron`] is built from vertices and faces (vertex-index loops,
//! counter-clockwise seen from outside). Validation is exact and reports the
//! first broken rule as a [`PolyhedronError`] naming the face, edge or vertex at
//! fault. The rules, in the order they are checked:
//!
//! 1. at least 4 vertices and 4 faces; every coordinate in range
//!    ([`crate::io::number::MAX_LOG2`]);
//! 2. every face has at least 3 indices, all in range, none repeated;
//! 3. no two vertices at the same position, every vertex used by a face;
//! 4. every undirected edge in exactly two faces, traversed in opposite
//!    directions (closed, manifold, consistently oriented), Euler's
//!    `V - E + F = 2`;
//! 5. not all vertices coplanar (non-zero volume);
//! 6. every face planar (exact), of non-zero area and convex in its plane;
//! 7. outward orientation (positive signed volume), and convexity: no vertex
//!    strictly outside any face plane.
//!
//! Valid degenerate input is accepted: adjacent coplanar faces, collinear
//! vertices on a face (and on its edges), tiny and sliver faces.
//!
//! Topology (indices, edges, adjacency) is checked without reading coordinates;
//! geometry uses only the kernel's `orient3d` and exact plane evaluation.

use crate::kernel::constructions::{Chart, Plane};
use crate::kernel::{
    certified, orient2d, orient3d, Filtered, Point3, Probe, ProbePlane, Rational, Scalar, Sign,
};
use crate::model::hull3d::filtered_points;
use crate::model::polygon::is_convex_loop;
use std::cmp::Ordering;
use std::sync::{Arc, OnceLock};

/// Why a set of vertices and faces is not a valid convex polyhedron.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PolyhedronError {
    /// Fewer than 4 vertices.
    #[error("a polyhedron needs at least 4 vertices, got {count}")]
    TooFewVertices {
        /// Number of vertices given.
        count: usize,
    },
    /// Fewer than 4 faces.
    #[error("a polyhedron needs at least 4 faces, got {count}")]
    TooFewFaces {
        /// Number of faces given.
        count: usize,
    },
    /// A coordinate is outside the accepted range.
    #[error("vertex {vertex}: coordinate {axis} is out of range (0 or 2^-512 <= |x| <= 2^512)")]
    CoordinateOutOfRange {
        /// Vertex index.
        vertex: usize,
        /// Axis (0 = x, 1 = y, 2 = z).
        axis: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("vertex {vertex}: coordinate {axis} is not finite")]
    NonFinite {
        /// Vertex index.
        vertex: usize,
        /// Axis (0 = x, 1 = y, 2 = z).
        axis: usize,
    },
    /// A face has fewer than 3 indices.
    #[error("face {face} has {count} vertices; a face needs at least 3")]
    FaceTooSmall {
        /// Face index.
        face: usize,
        /// Number of indices.
        count: usize,
    },
    /// A face index points past the vertex list.
    #[error("face {face}, position {position}: vertex index {index} is out of range (there are {vertex_count} vertices)")]
    IndexOutOfRange {
        /// Face index.
        face: usize,
        /// Position in the face loop.
        position: usize,
        /// The offending index.
        index: usize,
        /// Number of vertices.
        vertex_count: usize,
    },
    /// A face lists a vertex twice.
    #[error("face {face} lists vertex {index} more than once")]
    RepeatedIndex {
        /// Face index.
        face: usize,
        /// The repeated vertex index.
        index: usize,
    },
    /// Two vertices share a position.
    #[error("vertices {first} and {second} are at the same position")]
    DuplicateVertex {
        /// Lower index.
        first: usize,
        /// Higher index.
        second: usize,
    },
    /// A vertex is used by no face.
    #[error("vertex {vertex} is not used by any face")]
    UnusedVertex {
        /// Vertex index.
        vertex: usize,
    },
    /// An edge belongs to only one face.
    #[error("edge {a}-{b} of face {face} is open: no other face has the edge {b}-{a}")]
    OpenEdge {
        /// Edge start (as traversed by `face`).
        a: usize,
        /// Edge end.
        b: usize,
        /// The only face with this edge.
        face: usize,
    },
    /// An edge belongs to more than two faces.
    #[error("edge {a}-{b} is shared by {count} faces (first: {first_face}); each edge must be in exactly two")]
    NonManifoldEdge {
        /// One end.
        a: usize,
        /// Other end.
        b: usize,
        /// Number of faces using it.
        count: usize,
        /// First face using it.
        first_face: usize,
    },
    /// Two faces traverse an edge in the same direction.
    #[error("faces {face1} and {face2} both traverse edge {a}-{b} in the same direction: inconsistent orientation")]
    InconsistentOrientation {
        /// Edge start.
        a: usize,
        /// Edge end.
        b: usize,
        /// First face.
        face1: usize,
        /// Second face.
        face2: usize,
    },
    /// The surface is not a topological sphere.
    #[error("Euler characteristic V - E + F = {vertices} - {edges} + {faces} is not 2: the surface is not a single closed sphere-like shell")]
    EulerCharacteristic {
        /// Vertex count.
        vertices: usize,
        /// Edge count.
        edges: usize,
        /// Face count.
        faces: usize,
    },
    /// All vertices are coplanar.
    #[error("all vertices are coplanar: the polyhedron has zero volume")]
    ZeroVolume,
    /// All vertices of a face are collinear.
    #[error("face {face} has zero area (its vertices are collinear)")]
    DegenerateFace {
        /// Face index.
        face: usize,
    },
    /// A face vertex is off the face plane.
    #[error("face {face} is not planar: vertex {vertex} is off the plane of the others (geometry from floating-point arithmetic is rarely exactly planar: give such an occluder as {{\"hull\": [points]}}, the exact convex hull of its points, docs/formats.md)")]
    NonPlanarFace {
        /// Face index.
        face: usize,
        /// A vertex off the plane.
        vertex: usize,
    },
    /// A face polygon is not convex (or self-intersecting) in its plane.
    #[error("face {face} is not a convex polygon: vertex {vertex} lies strictly outside its edge {a}-{b}")]
    NonConvexFace {
        /// Face index.
        face: usize,
        /// A vertex on the wrong side.
        vertex: usize,
        /// Edge start.
        a: usize,
        /// Edge end.
        b: usize,
    },
    /// The faces are oriented inward.
    #[error("faces are clockwise seen from outside (the signed volume is negative); reverse every face loop")]
    InwardOrientation,
    /// A vertex lies strictly outside a face plane.
    #[error("not convex: vertex {vertex} lies strictly outside the plane of face {face}")]
    NonConvex {
        /// Vertex index.
        vertex: usize,
        /// Face index.
        face: usize,
    },
}

/// One face: its vertex loop and its plane.
#[derive(Debug, Clone)]
pub struct Face<N> {
    /// Vertex indices, counter-clockwise seen from outside.
    pub vertices: Arc<[usize]>,
    /// Three consecutive vertices `(a, b, c)` of the loop making a strict left
    /// turn: `orient3d(a, b, c, p)` is positive exactly when `p` is outside
    /// the face plane.
    pub triple: [usize; 3],
    /// The face plane, set when it was built or first asked for. (Boxed: an
    /// exact plane is four rationals, 256 bytes, and most faces of a large
    /// scene never need theirs.)
    plane: OnceLock<Box<Plane<N>>>,
    /// What the plane is evaluated from on first demand.
    plane_from: PlaneFrom<N>,
}

/// The vertices a face plane not built yet is evaluated from.
#[derive(Debug, Clone)]
enum PlaneFrom<N> {
    /// None: the plane was built with the face.
    Built,
    /// The exact vertices of a validated exact polyhedron (the plane is the
    /// filtered kernel's expression through the triple, reduced once).
    Exact(Arc<[Point3<Rational>]>),
    /// The polyhedron's own vertices (the plane through the triple in `N`,
    /// the value an eager construction would have had).
    Own(Arc<[Point3<N>]>),
}

impl<N: Scalar> Face<N> {
    fn with_plane(vertices: Arc<[usize]>, triple: [usize; 3], plane: Plane<N>) -> Face<N> {
        Face {
            vertices,
            triple,
            plane: OnceLock::from(Box::new(plane)),
            plane_from: PlaneFrom::Built,
        }
    }

    /// The same loop and triple, its plane evaluated on first demand from
    /// `from`.
    fn lazy<M>(&self, plane_from: PlaneFrom<M>) -> Face<M> {
        Face {
            vertices: Arc::clone(&self.vertices),
            triple: self.triple,
            plane: OnceLock::new(),
            plane_from,
        }
    }

    /// The face plane with outward normal: `plane().side(p)` is
    /// `orient3d` of the triple and `p`.
    ///
    /// Converted polyhedra and validated exact ones evaluate it on first
    /// demand (most runs never ask for most faces' planes). A validated
    /// exact polyhedron computes the plane through the triple as the
    /// filtered kernel's expression and reduces it once, the value the
    /// eager construction had.
    pub fn plane(&self) -> &Plane<N> {
        self.plane.get_or_init(|| {
            let [a, b, c] = self.triple;
            Box::new(match &self.plane_from {
                PlaneFrom::Own(v) => Plane::through(&v[a], &v[b], &v[c]),
                PlaneFrom::Exact(v) => {
                    let p = |i: usize| v[i].map(Filtered::from_rational);
                    let exact = |x: &Filtered| {
                        let q = x.to_rational().expect("a filtered value is finite");
                        N::from_rational(&q)
                    };
                    Plane::through(&p(a), &p(b), &p(c)).map(exact)
                }
                PlaneFrom::Built => unreachable!("a built face has its plane"),
            })
        })
    }
}

/// A validated convex polyhedron over the scalar `N`.
#[derive(Debug, Clone)]
pub struct ConvexPolyhedron<N> {
    /// (Shared by clones: copies of a scene, such as the one the filtered
    /// kernel's deferred values keep, cost a reference count per occluder.)
    vertices: Arc<[Point3<N>]>,
    faces: Arc<[Face<N>]>,
    /// Directed edge `(a, b)` -> the face whose loop contains `a -> b`.
    /// (Shared by copies over other scalars: it is combinatorial.)
    edge_face: Arc<EdgeFaces>,
}

/// Directed edge `(a, b)` -> the face whose loop contains `a -> b`: the
/// pairs sorted by edge, for binary search (deterministic time, whatever
/// the indices; smaller than a hash map).
#[derive(Debug)]
struct EdgeFaces(Box<[((usize, usize), usize)]>);

impl EdgeFaces {
    fn get(&self, a: usize, b: usize) -> Option<usize> {
        let i = self.0.binary_search_by_key(&(a, b), |e| e.0).ok()?;
        Some(self.0[i].1)
    }
}

/// The twin of a validated exact polyhedron over a fast scalar (see
/// [`ConvexPolyhedron::validated`]): the same topology, face triples and
/// vertex values, for the scene's further rules.
#[derive(Debug, Clone)]
pub(crate) enum Twin {
    /// Every decision of validation was certain on probes.
    Probe(ConvexPolyhedron<Probe>),
    /// Some were not: the filtered polyhedron that decided them.
    Filtered(ConvexPolyhedron<Filtered>),
}

impl ConvexPolyhedron<Rational> {
    /// Validates exact vertices and faces (see the module docs for the rules).
    pub fn new(
        vertices: Vec<Point3<Rational>>,
        faces: Vec<Vec<usize>>,
    ) -> Result<Self, PolyhedronError> {
        Self::validated(vertices, faces).map(|(exact, _)| exact)
    }

    /// Validates exact vertices and faces, returning the polyhedron and a
    /// twin over a fast scalar (for the scene's further rules).
    ///
    /// Every rule is decided first on [`Probe`]s (binary64 enclosures, no
    /// allocation) inside [`certified`]: when every decision was certain,
    /// the probes took the exact branches, so the answer (and the face or
    /// vertex an error names) is the exact one, and the twin is the probe
    /// polyhedron. Otherwise (ties the enclosures cannot decide: a quad face
    /// with coordinates that are not binary64, a vertex next to a plane) the
    /// rules run again on [`Filtered`] copies, whose uncertain signs are
    /// decided exactly, and the twin is the filtered polyhedron. The exact
    /// face planes are evaluated on first demand ([`Face::plane`]).
    pub(crate) fn validated(
        vertices: Vec<Point3<Rational>>,
        faces: Vec<Vec<usize>>,
    ) -> Result<(Self, Twin), PolyhedronError> {
        Self::validated_with(vertices, faces, true)
    }

    /// [`validated`](Self::validated) for the output of the exact hull
    /// builder (`model::hull3d`): every rule but convexity is checked as
    /// usual; convexity holds by construction (each facet of the builder is
    /// a supporting plane of the points, decided exactly), so the hull is
    /// not built a second time to check it. tests/hull3d.rs checks hulls
    /// with the full rules.
    pub(crate) fn validated_hull(
        vertices: Vec<Point3<Rational>>,
        faces: Vec<Vec<usize>>,
    ) -> Result<(Self, Twin), PolyhedronError> {
        Self::validated_with(vertices, faces, false)
    }

    /// The rules, convexity included when `check_convexity`.
    fn validated_with(
        vertices: Vec<Point3<Rational>>,
        faces: Vec<Vec<usize>>,
        check_convexity: bool,
    ) -> Result<(Self, Twin), PolyhedronError> {
        for (i, v) in vertices.iter().enumerate() {
            for axis in 0..3 {
                if crate::io::number::check_range(v.coord(axis)).is_err() {
                    return Err(PolyhedronError::CoordinateOutOfRange { vertex: i, axis });
                }
            }
        }
        let scan = vertices.len() * faces.len() <= SCAN_LIMIT;
        // First pass: probes. Convexity by the scan only (the climb on the
        // hull graph needs the exact hull builder: it runs on the filtered
        // twin below).
        if scan || !check_convexity {
            let probes = vertices
                .iter()
                .map(|p| p.map(Probe::from_rational))
                .collect();
            let (first, sure) = certified(|| {
                let poly = build_unchecked(probes, &faces)?;
                if check_convexity {
                    check_convex_off_faces(&poly)?;
                }
                Ok(poly)
            });
            if sure {
                let probe = first?;
                return Ok((exact_twin(&probe, vertices), Twin::Probe(probe)));
            }
        }
        let fast = build_unchecked(filtered_points(&vertices), &faces)?;
        if check_convexity {
            if scan {
                check_convex_by_filtered_scan(&fast)?;
            } else {
                check_convex(&fast, &vertices)?;
            }
        }
        Ok((exact_twin(&fast, vertices), Twin::Filtered(fast)))
    }

    /// Validates binary64 vertices (each taken as its exact value).
    pub fn from_f64(
        vertices: &[[f64; 3]],
        faces: Vec<Vec<usize>>,
    ) -> Result<Self, PolyhedronError> {
        let mut exact = Vec::with_capacity(vertices.len());
        for (i, v) in vertices.iter().enumerate() {
            let mut c = Vec::with_capacity(3);
            for (axis, x) in v.iter().enumerate() {
                match Rational::from_float(*x) {
                    Some(q) => c.push(q),
                    None => return Err(PolyhedronError::NonFinite { vertex: i, axis }),
                }
            }
            let [x, y, z]: [Rational; 3] = c
                .try_into()
                .map_err(|_| PolyhedronError::NonFinite { vertex: i, axis: 0 })?;
            exact.push(Point3::new(x, y, z));
        }
        Self::new(exact, faces)
    }

    /// The same polyhedron over another scalar (for the exact scalar, a copy;
    /// for `f64`, every coordinate rounded to nearest). The topology and the
    /// face triples are kept; planes are rebuilt in the new scalar on first
    /// demand.
    pub fn convert<M: Scalar>(&self) -> ConvexPolyhedron<M> {
        let vertices: Vec<Point3<M>> = self
            .vertices
            .iter()
            .map(|p| {
                Point3::new(
                    M::from_rational(&p.x),
                    M::from_rational(&p.y),
                    M::from_rational(&p.z),
                )
            })
            .collect();
        self.with_vertices(vertices)
    }
}

impl<N: Scalar> ConvexPolyhedron<N> {
    /// The same polyhedron with `f` applied to every number, nothing
    /// rebuilt or decided again: `f` maps the vertex coordinates and the
    /// face planes already evaluated; a plane not evaluated yet is
    /// evaluated on first demand through the mapped vertices. (For `f` a
    /// conversion to another kernel's numbers, such as enclosures of the
    /// same values, both are the plane of the mapped polyhedron.)
    pub fn map<M: Scalar>(&self, mut f: impl FnMut(&N) -> M) -> ConvexPolyhedron<M> {
        let vertices = self.vertices.iter().map(|v| v.map(&mut f)).collect();
        self.with_faces(vertices, |face, vertices| match face.plane.get() {
            Some(plane) => {
                Face::with_plane(Arc::clone(&face.vertices), face.triple, plane.map(&mut f))
            }
            None => face.lazy(PlaneFrom::Own(Arc::clone(vertices))),
        })
    }

    /// The same topology on `vertices`, each face made by `face` from this
    /// one's face and the new vertices: what [`ConvexPolyhedron::map`],
    /// `with_vertices` and the exact twin of validation share.
    fn with_faces<M: Scalar>(
        &self,
        vertices: Arc<[Point3<M>]>,
        mut face: impl FnMut(&Face<N>, &Arc<[Point3<M>]>) -> Face<M>,
    ) -> ConvexPolyhedron<M> {
        let faces = self.faces.iter().map(|f| face(f, &vertices)).collect();
        ConvexPolyhedron {
            vertices,
            faces,
            edge_face: Arc::clone(&self.edge_face),
        }
    }

    /// The polyhedron scaled by `f > 0` about the origin: vertices times `f`,
    /// face planes rebuilt through the scaled vertices (same topology).
    pub fn scaled(&self, f: &N) -> ConvexPolyhedron<N> {
        self.with_vertices(self.vertices.iter().map(|v| v.scale(f)).collect())
    }

    /// The same topology and face triples on new vertex positions (one per
    /// vertex, in order), face planes rebuilt through them on first demand
    /// ([`Face::plane`]). The caller
    /// guarantees that the positions keep the polyhedron valid (a conversion
    /// or a positive scaling of valid positions).
    fn with_vertices<M: Scalar>(&self, vertices: Vec<Point3<M>>) -> ConvexPolyhedron<M> {
        self.with_faces(vertices.into(), |face, vertices| {
            face.lazy(PlaneFrom::Own(Arc::clone(vertices)))
        })
    }

    /// The vertices.
    pub fn vertices(&self) -> &[Point3<N>] {
        &self.vertices
    }

    /// The faces.
    pub fn faces(&self) -> &[Face<N>] {
        &self.faces
    }

    /// The face whose loop traverses the directed edge `a -> b`.
    pub fn face_of_edge(&self, a: usize, b: usize) -> Option<usize> {
        self.edge_face.get(a, b)
    }

    /// Side of `p` against face `f`'s plane: positive outside, zero on it.
    pub fn face_side(&self, f: usize, p: &Point3<N>) -> Sign {
        let [a, b, c] = self.faces[f].triple;
        orient3d(&self.vertices[a], &self.vertices[b], &self.vertices[c], p)
    }

    /// The parameter interval `{ t : p + t (q - p) in V }` of the whole line
    /// through `p` and `q` (not only the segment), or `None` if the line misses
    /// the closed polyhedron. Bounds are `None` when unbounded (only possible if
    /// `p == q`). Exact for the exact scalar.
    pub fn line_interval(&self, p: &Point3<N>, q: &Point3<N>) -> Option<(Option<N>, Option<N>)> {
        let mut lo: Option<N> = None;
        let mut hi: Option<N> = None;
        for f in self.faces.iter() {
            // g(t) = a + t (b - a) <= 0 is the constraint of this face.
            let a = f.plane().eval(p);
            let b = f.plane().eval(q);
            let slope = b - a.clone();
            match slope.sign() {
                Sign::Zero => {
                    if a.sign() == Sign::Positive {
                        return None;
                    }
                }
                s => {
                    let t = -a / slope;
                    if s == Sign::Positive {
                        // t' <= t
                        if hi
                            .as_ref()
                            .is_none_or(|h| t.cmp_to(h) == std::cmp::Ordering::Less)
                        {
                            hi = Some(t);
                        }
                    } else if lo
                        .as_ref()
                        .is_none_or(|l| t.cmp_to(l) == std::cmp::Ordering::Greater)
                    {
                        lo = Some(t);
                    }
                }
            }
        }
        if let (Some(l), Some(h)) = (&lo, &hi) {
            if l.cmp_to(h) == std::cmp::Ordering::Greater {
                return None;
            }
        }
        Some((lo, hi))
    }
}

/// Convexity: no vertex strictly outside any face plane.
///
/// The largest value of a face's linear function over all vertices is taken
/// at a vertex of their convex hull, and on the hull's edge graph a vertex
/// with no strictly better neighbour is a global maximum (the simplex
/// method's optimality rule). So each face needs only a short climb on the
/// hull graph from one of its own vertices, instead of a scan of every vertex.
/// On failure the reported vertex is the smallest index strictly outside the
/// first failing face, as a full scan would report.
///
/// `exact` holds the exact positions of `poly`'s vertices (for the hull
/// builder); the decisions are made on `poly`'s own numbers.
fn check_convex<N: Scalar>(
    poly: &ConvexPolyhedron<N>,
    exact: &[Point3<Rational>],
) -> Result<(), PolyhedronError> {
    use crate::model::hull3d::{hull_loops, HullFaces};
    let v = &poly.vertices;
    let Ok((hull_pts, loops)) = hull_loops(exact, HullFaces::Triangulated) else {
        return check_convex_by_scan(poly);
    };
    // hull vertex -> input index (hull vertices are input points)
    let mut sorted: Vec<usize> = (0..exact.len()).collect();
    sorted.sort_by(|&a, &b| exact[a].lex_cmp(&exact[b]));
    let mut to_input = Vec::with_capacity(hull_pts.len());
    for p in &hull_pts {
        match sorted.binary_search_by(|&i| exact[i].lex_cmp(p)) {
            Ok(k) => to_input.push(sorted[k]),
            Err(_) => return check_convex_by_scan(poly),
        }
    }
    let mut from_input: Vec<Option<usize>> = vec![None; v.len()];
    for (h, &i) in to_input.iter().enumerate() {
        from_input[i] = Some(h);
    }
    let mut adj: Vec<Vec<usize>> = vec![Vec::new(); hull_pts.len()];
    for l in &loops {
        for k in 0..l.len() {
            let (a, b) = (l[k], l[(k + 1) % l.len()]);
            if !adj[a].contains(&b) {
                adj[a].push(b);
                adj[b].push(a);
            }
        }
    }
    for (fi, face) in poly.faces.iter().enumerate() {
        let normal = &face.plane().normal;
        let mut cur = face
            .vertices
            .iter()
            .find_map(|&i| from_input[i])
            .unwrap_or(0);
        let mut steps = 0usize;
        loop {
            // At a vertex of the face, its neighbours on the face tie with it
            // (the face is planar) and cannot be better: they are skipped, so
            // no exact tie is ever evaluated on a convex polyhedron.
            let on_face = face.vertices.contains(&to_input[cur]);
            let here = normal.dot(&v[to_input[cur]]);
            let better = adj[cur]
                .iter()
                .copied()
                .filter(|&n| !(on_face && face.vertices.contains(&to_input[n])))
                .find(|&n| normal.dot(&v[to_input[n]]).cmp_to(&here) == Ordering::Greater);
            match better {
                Some(n) if steps <= hull_pts.len() => {
                    cur = n;
                    steps += 1;
                }
                // values strictly increase, so this cannot happen; stay safe
                Some(_) => return check_convex_by_scan(poly),
                None => break,
            }
        }
        if poly.face_side(fi, &v[to_input[cur]]) == Sign::Positive {
            let vertex = (0..v.len())
                .find(|&i| poly.face_side(fi, &v[i]) == Sign::Positive)
                .unwrap_or(to_input[cur]);
            return Err(PolyhedronError::NonConvex { vertex, face: fi });
        }
    }
    Ok(())
}

/// Up to this many (face, vertex) pairs, convexity is checked by the
/// filtered scan (bounded work per occluder, a few binary64 interval
/// operations per pair); above it, by the climb on the hull graph.
const SCAN_LIMIT: usize = 4096;

/// The O(V F) convexity check of a small polyhedron on enclosures: each
/// vertex against each face plane in binary64 interval arithmetic (the
/// plane's and the vertex's enclosures), the exact side decided only for the
/// pairs the intervals cannot tell (a vertex on or next to the plane). The
/// vertices of the face itself are on its plane (checked before) and are
/// skipped. The error names the first face, in face order, with a vertex
/// strictly outside, and its first such vertex, as [`check_convex`] and
/// [`check_convex_by_scan`] do.
fn check_convex_by_filtered_scan(poly: &ConvexPolyhedron<Filtered>) -> Result<(), PolyhedronError> {
    use crate::kernel::Interval;
    let iv = |x: &Filtered| {
        let (lo, hi) = x.interval();
        Interval::new(lo, hi)
    };
    let verts: Vec<[Interval; 3]> = poly
        .vertices
        .iter()
        .map(|p| [iv(&p.x), iv(&p.y), iv(&p.z)])
        .collect();
    for (fi, face) in poly.faces.iter().enumerate() {
        let n = &face.plane().normal;
        let (nx, ny, nz, d) = (iv(&n.x), iv(&n.y), iv(&n.z), iv(&face.plane().offset));
        for (vi, v) in verts.iter().enumerate() {
            let g = nx.mul(v[0]).add(ny.mul(v[1])).add(nz.mul(v[2])).sub(d);
            if g.hi < 0.0 || face.vertices.contains(&vi) {
                continue;
            }
            if poly.face_side(fi, &poly.vertices[vi]) == Sign::Positive {
                return Err(PolyhedronError::NonConvex {
                    vertex: vi,
                    face: fi,
                });
            }
        }
    }
    Ok(())
}

/// The O(V F) convexity check on probes, skipping each face's own
/// vertices (on its plane, checked before: on probes, deciding those exact
/// ties would need exact arithmetic). Names the first face, in face order,
/// with a vertex strictly outside, and its first such vertex, as the other
/// checks do. Each face's normal is computed once ([`ProbePlane`]); a
/// vertex whose side it cannot decide is asked of [`Probe::orient3d`],
/// which decides it or reports it undecided.
fn check_convex_off_faces(poly: &ConvexPolyhedron<Probe>) -> Result<(), PolyhedronError> {
    let v = &poly.vertices;
    for (fi, face) in poly.faces.iter().enumerate() {
        let [a, b, c] = face.triple;
        let plane = ProbePlane::through(&v[a], &v[b], &v[c]);
        for (vi, p) in v.iter().enumerate() {
            if face.vertices.contains(&vi) {
                continue;
            }
            let side = plane.side(p).unwrap_or_else(|| poly.face_side(fi, p));
            if side == Sign::Positive {
                return Err(PolyhedronError::NonConvex {
                    vertex: vi,
                    face: fi,
                });
            }
        }
    }
    Ok(())
}

/// The plain O(V F) convexity check (fallback).
fn check_convex_by_scan<N: Scalar>(poly: &ConvexPolyhedron<N>) -> Result<(), PolyhedronError> {
    for fi in 0..poly.faces.len() {
        for vi in 0..poly.vertices.len() {
            if poly.face_side(fi, &poly.vertices[vi]) == Sign::Positive {
                return Err(PolyhedronError::NonConvex {
                    vertex: vi,
                    face: fi,
                });
            }
        }
    }
    Ok(())
}

/// The exact polyhedron of a validated fast one (probes or filtered): the
/// same topology and face triples on the exact `vertices` (the values the
/// fast ones enclose or hold),
/// each face plane evaluated on first demand ([`Face::plane`]) as the exact
/// value of the filtered plane through the same triple: each coefficient
/// from its expression over the input coordinates (unreduced dyadic
/// fractions), reduced once.
fn exact_twin<M: Scalar>(
    fast: &ConvexPolyhedron<M>,
    vertices: Vec<Point3<Rational>>,
) -> ConvexPolyhedron<Rational> {
    fast.with_faces(vertices.into(), |face, vertices| {
        face.lazy(PlaneFrom::Exact(Arc::clone(vertices)))
    })
}

/// Every rule but the last (convexity), decided on the numbers of `N`.
fn build_unchecked<N: Scalar>(
    vertices: Vec<Point3<N>>,
    faces: &[Vec<usize>],
) -> Result<ConvexPolyhedron<N>, PolyhedronError> {
    use PolyhedronError as E;
    let nv = vertices.len();
    if nv < 4 {
        return Err(E::TooFewVertices { count: nv });
    }
    if faces.len() < 4 {
        return Err(E::TooFewFaces { count: faces.len() });
    }
    // Topology: indices.
    for (fi, f) in faces.iter().enumerate() {
        if f.len() < 3 {
            return Err(E::FaceTooSmall {
                face: fi,
                count: f.len(),
            });
        }
        for (pos, &i) in f.iter().enumerate() {
            if i >= nv {
                return Err(E::IndexOutOfRange {
                    face: fi,
                    position: pos,
                    index: i,
                    vertex_count: nv,
                });
            }
        }
        let mut seen = f.clone();
        seen.sort_unstable();
        if let Some(w) = seen.windows(2).find(|w| w[0] == w[1]) {
            return Err(E::RepeatedIndex {
                face: fi,
                index: w[0],
            });
        }
    }
    // Duplicate positions.
    let mut order: Vec<usize> = (0..nv).collect();
    order.sort_by(|&a, &b| vertices[a].lex_cmp(&vertices[b]).then(a.cmp(&b)));
    for w in order.windows(2) {
        if vertices[w[0]] == vertices[w[1]] {
            return Err(E::DuplicateVertex {
                first: w[0].min(w[1]),
                second: w[0].max(w[1]),
            });
        }
    }
    let mut used = vec![false; nv];
    for f in faces {
        for &i in f {
            used[i] = true;
        }
    }
    if let Some(v) = used.iter().position(|u| !u) {
        return Err(E::UnusedVertex { vertex: v });
    }
    // Topology: edges, as sorted lists (no hashing: the time is
    // O(E log E) whatever the indices).
    let mut directed: Vec<((usize, usize), usize)> = Vec::new(); // (edge, face), in face order
    for (fi, f) in faces.iter().enumerate() {
        for k in 0..f.len() {
            directed.push(((f[k], f[(k + 1) % f.len()]), fi));
        }
    }
    // undirected edges: (count, first face) of each, in edge order
    let mut undirected: Vec<((usize, usize), usize)> = directed
        .iter()
        .map(|&((a, b), fi)| ((a.min(b), a.max(b)), fi))
        .collect();
    undirected.sort_by_key(|e| e.0); // stable: faces in order within an edge
    let mut ne = 0;
    for run in undirected.chunk_by(|x, y| x.0 == y.0) {
        ne += 1;
        if run.len() > 2 {
            let ((a, b), first_face) = run[0];
            return Err(E::NonManifoldEdge {
                a,
                b,
                count: run.len(),
                first_face,
            });
        }
    }
    drop(undirected);
    // a directed edge twice: the first repeat in face order is named, with
    // the face of its first occurrence
    let mut order: Vec<usize> = (0..directed.len()).collect();
    order.sort_by_key(|&i| directed[i].0); // stable: repeats in face order
    if let Some((first, repeat)) = order
        .chunk_by(|&x, &y| directed[x].0 == directed[y].0)
        .filter(|run| run.len() > 1)
        .map(|run| (run[0], run[1]))
        .min_by_key(|&(_, repeat)| repeat)
    {
        let ((a, b), face1) = directed[first];
        return Err(E::InconsistentOrientation {
            a,
            b,
            face1,
            face2: directed[repeat].1,
        });
    }
    let edge_face = EdgeFaces(order.iter().map(|&i| directed[i]).collect());
    if let Some(&((a, b), face)) = directed
        .iter()
        .find(|&&((a, b), _)| edge_face.get(b, a).is_none())
    {
        return Err(E::OpenEdge { a, b, face });
    }
    drop(directed);
    if nv + faces.len() != ne + 2 {
        return Err(E::EulerCharacteristic {
            vertices: nv,
            edges: ne,
            faces: faces.len(),
        });
    }
    // Geometry: non-zero volume.
    let v = &vertices;
    let mut basis: Option<(usize, usize, usize, usize)> = None;
    'outer: for j in 1..nv {
        if v[j] == v[0] {
            continue;
        }
        for k in j + 1..nv {
            if v[k].sub(&v[0]).cross(&v[j].sub(&v[0])).is_zero() {
                continue;
            }
            // (the three points themselves are on their plane: skipped, an
            // exact tie the probes could not decide)
            for l in (0..nv).filter(|&l| l != 0 && l != j && l != k) {
                if orient3d(&v[0], &v[j], &v[k], &v[l]) != Sign::Zero {
                    basis = Some((0, j, k, l));
                    break 'outer;
                }
            }
            break 'outer;
        }
    }
    if basis.is_none() {
        return Err(E::ZeroVolume);
    }
    // Geometry: faces.
    let mut built = Vec::with_capacity(faces.len());
    for (fi, f) in faces.iter().enumerate() {
        let mut newell = Point3::new(N::zero(), N::zero(), N::zero());
        for k in 0..f.len() {
            newell = newell.add(&v[f[k]].cross(&v[f[(k + 1) % f.len()]]));
        }
        if newell.is_zero() {
            return Err(E::DegenerateFace { face: fi });
        }
        let plane = Plane::with_normal(newell, &v[f[0]]);
        // Planar when every vertex lies in the plane of three consecutive
        // non-collinear ones (nothing to check for a triangle); the Newell
        // plane is then that plane, so its scan below would find nothing. The
        // scan runs otherwise, to name the first vertex off the Newell plane.
        let planar = (0..f.len())
            .map(|k| [f[k], f[(k + 1) % f.len()], f[(k + 2) % f.len()]])
            .find(|&[a, b, c]| !v[b].sub(&v[a]).cross(&v[c].sub(&v[b])).is_zero())
            .is_some_and(|[a, b, c]| {
                f.iter().all(|&i| {
                    i == a || i == b || i == c || orient3d(&v[a], &v[b], &v[c], &v[i]) == Sign::Zero
                })
            });
        if let Some(&off) = f
            .iter()
            .find(|&&i| !planar && plane.side(&v[i]) != Sign::Zero)
        {
            return Err(E::NonPlanarFace {
                face: fi,
                vertex: off,
            });
        }
        // (only orientations are asked of the chart: see `for_orientations`)
        let chart = Chart::for_orientations(plane.clone()).ok_or(E::DegenerateFace { face: fi })?;
        let pts: Vec<_> = f.iter().map(|&i| chart.to_chart(&v[i])).collect();
        let n = f.len();
        // linear time when the face is convex; the scan names the first
        // (edge, vertex) at fault otherwise
        for k in 0..if is_convex_loop(&pts) { 0 } else { n } {
            for m in 0..n {
                if orient2d(&pts[k], &pts[(k + 1) % n], &pts[m]) == Sign::Negative {
                    return Err(E::NonConvexFace {
                        face: fi,
                        vertex: f[m],
                        a: f[k],
                        b: f[(k + 1) % n],
                    });
                }
            }
        }
        let mut triple = None;
        for k in 0..n {
            let (p, q, r) = ((k + n - 1) % n, k, (k + 1) % n);
            if orient2d(&pts[p], &pts[q], &pts[r]) == Sign::Positive {
                triple = Some([f[p], f[q], f[r]]);
                break;
            }
        }
        let triple = triple.ok_or(E::DegenerateFace { face: fi })?;
        let plane = Plane::through(&v[triple[0]], &v[triple[1]], &v[triple[2]]);
        built.push(Face::with_plane(f.as_slice().into(), triple, plane));
    }
    // Orientation: signed volume (six times), by fans from vertex 0.
    let mut vol = N::zero();
    for f in &built {
        let a = &v[f.vertices[0]];
        for k in 1..f.vertices.len() - 1 {
            let b = &v[f.vertices[k]];
            let c = &v[f.vertices[k + 1]];
            vol = vol + a.sub(&v[0]).cross(&b.sub(&v[0])).dot(&c.sub(&v[0]));
        }
    }
    if vol.sign() == Sign::Negative {
        return Err(E::InwardOrientation);
    }
    Ok(ConvexPolyhedron {
        vertices: vertices.into(),
        faces: built.into(),
        edge_face: Arc::new(edge_face),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Planes evaluated on first demand are the planes through each face's
    /// triple, constructed directly in the converted scalar (f64, filtered)
    /// and exactly (validated rationals); `map` keeps a plane already
    /// evaluated and evaluates the others through the mapped vertices; and
    /// the edge -> face table names, for every directed edge of every face
    /// loop, that face (found here by a search of the loops), and no face
    /// for the pairs that are no edge.
    #[test]
    fn lazy_planes_and_the_edge_table_are_the_direct_constructions() {
        let mut rng = crate::rng::SplitMix64(0x9e3779b97f4a7c15);
        let mut next = |m: i64| rng.within(m);
        let third = |x: i64| Rational::new(x.into(), 3.into());
        let mut checked = 0;
        for _ in 0..60 {
            let pts: Vec<Point3<Rational>> = (0..10)
                .map(|_| Point3::new(third(next(30)), third(next(30)), third(next(30))))
                .collect();
            let Ok((verts, loops)) =
                crate::model::hull3d::hull_loops(&pts, crate::model::hull3d::HullFaces::Merged)
            else {
                continue;
            };
            let exact = ConvexPolyhedron::new(verts.clone(), loops.clone()).expect("a hull");
            let through = |v: &[Point3<Rational>], t: [usize; 3]| {
                Plane::through(&v[t[0]], &v[t[1]], &v[t[2]])
            };
            let f64s: ConvexPolyhedron<f64> = exact.convert();
            let filtered: ConvexPolyhedron<Filtered> = exact.convert();
            // one plane asked for before the copy, the others after it
            let _ = filtered.faces()[0].plane();
            let mapped = filtered.map(|x| x.to_probe());
            for (fi, face) in exact.faces().iter().enumerate() {
                let t = face.triple;
                let direct = through(&verts, t);
                assert_eq!(face.plane(), &direct);
                let fv: Vec<Point3<f64>> = verts.iter().map(|p| p.map(|x| x.to_f64())).collect();
                let fp = f64s.faces()[fi].plane();
                let fd = Plane::through(&fv[t[0]], &fv[t[1]], &fv[t[2]]);
                assert_eq!(
                    (fp.normal.x, fp.normal.y, fp.normal.z, fp.offset),
                    (fd.normal.x, fd.normal.y, fd.normal.z, fd.offset)
                );
                let q = filtered.faces()[fi]
                    .plane()
                    .map(|x| x.to_rational().expect("finite"));
                assert_eq!(q, direct);
                // the probe plane encloses the exact one, whichever way it came
                let pp = mapped.faces()[fi].plane();
                for (p, e) in [
                    (&pp.normal.x, &direct.normal.x),
                    (&pp.offset, &direct.offset),
                ] {
                    let (lo, hi) = p.interval();
                    assert!(Rational::from_float(lo).is_none_or(|l| &l <= e));
                    assert!(Rational::from_float(hi).is_none_or(|h| &h >= e));
                }
            }
            let n = verts.len();
            for a in 0..n {
                for b in 0..n {
                    let owner = loops
                        .iter()
                        .position(|l| (0..l.len()).any(|k| l[k] == a && l[(k + 1) % l.len()] == b));
                    assert_eq!(exact.face_of_edge(a, b), owner, "edge {a}-{b}");
                    assert_eq!(f64s.face_of_edge(a, b), owner);
                }
            }
            checked += 1;
        }
        assert!(checked > 40, "{checked}");
    }

    /// The hull-graph convexity check, the full scan and the filtered scan
    /// agree on polyhedra with one vertex of a triangulated hull moved
    /// (faces stay planar), and report the same (face, vertex), on exact
    /// and on filtered numbers.
    #[test]
    fn convexity_by_hull_climb_equals_full_scan() {
        let mut rng = crate::rng::SplitMix64(0x2545f4914f6cdd1d);
        let mut next = |m: i64| rng.within(m);
        let r = |x: i64| Rational::from_integer(x.into());
        let mut compared = 0;
        let mut rejected = 0;
        for _ in 0..300 {
            let pts: Vec<Point3<Rational>> = (0..12)
                .map(|_| Point3::new(r(next(6)), r(next(6)), r(next(6))))
                .collect();
            let Ok((verts, loops)) = crate::model::hull3d::hull_loops(
                &pts,
                crate::model::hull3d::HullFaces::Triangulated,
            ) else {
                continue;
            };
            let mut verts = verts;
            let k = (next(100).unsigned_abs() as usize) % verts.len();
            verts[k] = verts[k].add(&Point3::new(r(next(3)), r(next(3)), r(next(3))));
            let Ok(poly) = build_unchecked(verts.clone(), &loops) else {
                continue;
            };
            let fast = check_convex(&poly, &verts);
            let slow = check_convex_by_scan(&poly);
            assert_eq!(fast, slow);
            // the same decisions on filtered numbers (what `new` runs)
            let filtered = build_unchecked(filtered_points(&verts), &loops).expect("valid");
            assert_eq!(check_convex(&filtered, &verts), slow);
            assert_eq!(check_convex_by_scan(&filtered), slow);
            assert_eq!(check_convex_by_filtered_scan(&filtered), slow);
            compared += 1;
            if slow.is_err() {
                rejected += 1;
            }
        }
        assert!(
            compared > 50 && rejected > 10 && rejected < compared,
            "{compared} {rejected}"
        );
    }

    /// The rules decided on filtered numbers (what `new` runs) name the same
    /// rule, face and vertex as the same rules decided on exact rationals,
    /// on boxes with one vertex moved by amounts from 2^-70 to 1 in every
    /// direction (non-planar faces, reflex edges, inward turns, and moves
    /// small enough that only the exact fallback can decide them), and with
    /// coordinates that binary64 cannot hold.
    #[test]
    fn filtered_rules_answer_as_the_exact_rules() {
        let q = |n: i64, d: i64| Rational::new(n.into(), d.into());
        let pow2 = |k: u32| Rational::new(1.into(), num_bigint::BigInt::from(1) << k);
        let quads: Vec<Vec<usize>> = crate::testing::families::BOX_FACES
            .iter()
            .map(|f| f.to_vec())
            .collect();
        // the same box triangulated: moving one vertex keeps every face
        // planar, so the later rules (convexity, orientation) are reached
        let triangles: Vec<Vec<usize>> = quads
            .iter()
            .flat_map(|f| [vec![f[0], f[1], f[2]], vec![f[0], f[2], f[3]]])
            .collect();
        let corners = |o: &Rational| -> Vec<Point3<Rational>> {
            (0..8)
                .map(|i| {
                    // vertex numbering of BOX_FACES: bottom 0-3, top 4-7
                    let (x, y) = [(0, 0), (1, 0), (1, 1), (0, 1)][i % 4];
                    Point3::new(
                        q(x, 1) + o.clone(),
                        q(y, 1) + o.clone() / q(3, 1),
                        q((i / 4) as i64, 1),
                    )
                })
                .collect()
        };
        let mut outcomes = std::collections::HashSet::new();
        // accepted polyhedra whose rules the probes decided, and those
        // that needed the filtered kernel
        let mut twins = [0usize; 2];
        for (faces, offset) in [
            (&quads, q(0, 1)),
            (&quads, q(1, 10)),
            (&triangles, q(0, 1)),
            (&triangles, q(1, 10)),
        ] {
            for k in [0u32, 1, 20, 52, 53, 70] {
                for v in 0..8 {
                    for axis in 0..3 {
                        for sign in [1i64, -1] {
                            let mut pts = corners(&offset);
                            let d = pow2(k) * q(sign, 1);
                            let p = &mut pts[v];
                            match axis {
                                0 => p.x = p.x.clone() + d,
                                1 => p.y = p.y.clone() + d,
                                _ => p.z = p.z.clone() + d,
                            }
                            let exact = build_unchecked(pts.clone(), faces)
                                .and_then(|poly| check_convex(&poly, &pts));
                            let fast = build_unchecked(filtered_points(&pts), faces)
                                .and_then(|poly| check_convex(&poly, &pts));
                            assert_eq!(fast, exact, "vertex {v} axis {axis} by {sign} 2^-{k}");
                            // validation itself (probes first, filtered when
                            // they cannot decide) answers as the exact rules
                            let validated =
                                ConvexPolyhedron::validated(pts.clone(), faces.to_vec());
                            match &validated {
                                Ok((_, Twin::Probe(_))) => twins[0] += 1,
                                Ok((_, Twin::Filtered(_))) => twins[1] += 1,
                                Err(_) => {}
                            }
                            assert_eq!(
                                validated.map(|_| ()),
                                exact.clone(),
                                "validated: vertex {v} axis {axis} by {sign} 2^-{k}"
                            );
                            outcomes.insert(
                                format!("{:?}", exact.err())
                                    .chars()
                                    .take(12)
                                    .collect::<String>(),
                            );
                        }
                    }
                }
            }
        }
        // accepted boxes and several kinds of rejection were compared
        assert!(outcomes.len() >= 4, "{outcomes:?}");
        assert!(twins[0] > 10 && twins[1] > 10, "{twins:?}");
    }
}
