//! Subdivision of planar convex faces into subfaces for the interreflection
//! (radiosity-like) method of Nishita and Nakamae.
//!
//! The seed (Nishita & Nakamae, "Continuous tone representation of
//! three-dimensional objects taking account of shadows and interreflection",
//! SIGGRAPH 1985) divides every face into small subfaces and evaluates
//! illuminance, form factors and so on only at the subfaces' corner points
//! `P_i`; an integral over the face becomes `sum_i w_i h^2 f(P_i)` where `h^2`
//! is the area of one (grid) cell and `w_j` is `1/4` at the corners of the
//! face, `1/2` on its edges and `1` inside (the two dimensional trapezoidal
//! rule). This module builds those point sets, as a [`FaceMesh`]:
//!
//! * [`uniform`]: a parallelogram face gets the seed's regular grid of
//!   `n x m` cells ([`MeshKind::Grid`]), weight `w_j x cell area`; any other
//!   convex face gets a constrained Delaunay triangulation
//!   ([`MeshKind::Triangulated`]) of its boundary (split into pieces of length
//!   `<= size`) and of the nodes of a square grid of spacing `size` clipped to
//!   the face, refined so that no triangle edge exceeds `sqrt(2) size` (the
//!   diagonal of a grid cell) except for rare slivers along the boundary.
//! * [`adaptive`]: the same triangulation, with umbra and penumbra loops as
//!   constraint edges (split into pieces `<= fine_size`), a triangular
//!   lattice of spacing `0.9 fine_size` inside each penumbra [`Region`], and
//!   longest edge bisection until every triangle edge inside a region is
//!   `<= fine_size` (constraint edges are never split by the refinement).
//!
//! On a triangle mesh the weight of a point is its *barycentric dual area*:
//! one third of the area of the triangles incident to it. This is the
//! analogue of the seed's `w_j h^2`: on a square grid whose cells are split by
//! a diagonal, an inside node touches six half cells (`6 x h^2/2 / 3 = h^2`,
//! `w = 1`) and an edge node three (`h^2 / 2`, `w = 1/2`), exactly as in the
//! seed; a corner node touches one or two half cells (`h^2/6` or `h^2/3`
//! instead of `h^2/4`; the four corners still sum to `h^2`). Integrating the
//! piecewise linear interpolant of the point values over the triangles gives
//! exactly `sum_i A_i f(P_i)`.
//!
//! Invariants of every [`FaceMesh`] built here:
//! * the weights sum to the polygon area (up to rounding;
//!   exactly for a dyadic grid);
//! * the triangles are counter-clockwise seen from the front (`normal`), and
//!   they tile the polygon; every point is a vertex of some triangle;
//! * every point lies on the face plane and in the polygon (up to rounding);
//! * every point is in exactly one row; a row is a run of collinear points
//!   in increasing order (grid lines along the first edge; singletons for a
//!   triangulation).
//!
//! The triangulations use the [spade](https://docs.rs/spade) crate
//! (robust constrained Delaunay triangulation). The triangulation is made in a
//! two dimensional orthonormal chart of the face plane scaled to the face's
//! diameter, so coordinates are of order one whatever the scene units.

use crate::light::quadrature::compensated_sum;
use glam::{DVec2, DVec3};
use spade::handles::FixedVertexHandle;
use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};

/// The largest number of points a mesh may have; a smaller `size` fails with
/// [`MeshError::TooManyPoints`] instead of exhausting memory or time.
pub const MAX_POINTS: usize = 2_000_000;

/// Relative tolerance for collinear vertices and parallelogram sides.
const REL_TOL: f64 = 1e-12;
/// Tolerance (in chart units, i.e. relative to the face diameter) for
/// snapping loop points to the face boundary.
const SNAP_TOL: f64 = 1e-9;
/// Largest distance from the face plane of an input vertex, relative to the
/// face diameter.
const PLANE_TOL: f64 = 1e-9;

/// How a [`FaceMesh`] was built.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeshKind {
    /// A regular grid of a parallelogram face (the seed's subdivision).
    Grid,
    /// A constrained Delaunay triangulation of the face.
    Triangulated,
}

/// The corner points of a face's subfaces, with their weights.
#[derive(Debug, Clone, PartialEq)]
pub struct FaceMesh {
    /// Corner points `P_i` in space, on the face plane.
    pub points: Vec<DVec3>,
    /// Area attributed to each point (`A_i`); they sum to the polygon area.
    pub weights: Vec<f64>,
    /// Triangles (indices into `points`), counter-clockwise seen from the
    /// front, tiling the polygon.
    pub triangles: Vec<[usize; 3]>,
    /// Runs of collinear points in increasing order; every point is in
    /// exactly one row.
    pub rows: Vec<Vec<usize>>,
    /// How the mesh was built.
    pub kind: MeshKind,
    /// Unit front normal of the face.
    pub normal: DVec3,
}

/// A penumbra region on a face: the points inside `outer` (the penumbra loop)
/// and not strictly inside `inner` (the umbra loop, possibly empty).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Region {
    /// The penumbra loop (closed convex polygon on the face plane).
    pub outer: Vec<DVec3>,
    /// The umbra loop (closed convex polygon, may be empty).
    pub inner: Vec<DVec3>,
}

/// Why a mesh could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeshError {
    /// Fewer than three vertices, non-finite coordinates, zero area, or
    /// fewer than three non-collinear vertices.
    #[error("degenerate polygon: {0}")]
    DegeneratePolygon(String),
    /// The polygon's vertices are not on one plane.
    #[error("polygon is not planar (a vertex is {distance} from its plane)")]
    NotPlanar {
        /// Largest distance of a vertex from the fitted plane.
        distance: f64,
    },
    /// The polygon is not convex (a reflex vertex).
    #[error("polygon is not convex")]
    NotConvex,
    /// A mesh size is zero, negative or not finite.
    #[error("mesh size must be positive and finite, got {0}")]
    InvalidSize(f64),
    /// The mesh would need more than [`MAX_POINTS`] points.
    #[error("mesh would need about {needed} points, more than the limit of {limit}")]
    TooManyPoints {
        /// Estimated (or reached) number of points.
        needed: f64,
        /// The limit ([`MAX_POINTS`]).
        limit: usize,
    },
    /// The triangulation library refused a vertex.
    #[error("triangulation failed: {0}")]
    Triangulation(String),
}

/// Area of a planar polygon in space (half the length of its Newell vector);
/// zero for fewer than three vertices.
pub fn polygon_area(polygon: &[DVec3]) -> f64 {
    newell(polygon).length() * 0.5
}

/// Squared distance from `c` to the segment `[a, b]` (a point for
/// `a = b`), in binary64.
pub(crate) fn segment_distance2(c: DVec3, a: DVec3, b: DVec3) -> f64 {
    let d = b - a;
    let l2 = d.length_squared();
    let t = if l2 > 0.0 {
        ((c - a).dot(d) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + d * t - c).length_squared()
}

/// Twice the vector area of a polygon (Newell's method, relative to the
/// first vertex for accuracy).
fn newell(polygon: &[DVec3]) -> DVec3 {
    if polygon.len() < 3 {
        return DVec3::ZERO;
    }
    let c = polygon[0];
    let mut n = DVec3::ZERO;
    for i in 1..polygon.len() - 1 {
        n += (polygon[i] - c).cross(polygon[i + 1] - c);
    }
    n
}

impl FaceMesh {
    /// Sum of the weights (compensated summation): the face area.
    pub fn area(&self) -> f64 {
        compensated_sum(self.weights.iter().copied())
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether the mesh has no points.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The triangle containing `p` (projected along the normal onto the face
    /// plane) and the barycentric coordinates of `p` in it (summing to one, in
    /// the triangle's vertex order), so a per-point value interpolates as
    /// `sum_k b[k] * value[t[k]]`. Points on the polygon boundary (within a
    /// relative 1e-9) are found; points outside give `None`.
    ///
    /// Constant time for a [`MeshKind::Grid`], a linear scan of the triangles
    /// otherwise.
    pub fn locate(&self, p: DVec3) -> Option<([usize; 3], [f64; 3])> {
        if self.kind == MeshKind::Grid {
            if let Some(found) = self.locate_grid(p) {
                return Some(found);
            }
        }
        self.locate_scan(p, 0..self.triangles.len())
    }

    /// Barycentric coordinates of `p` in triangle `t` (along the normal).
    fn barycentric(&self, t: [usize; 3], p: DVec3) -> Option<[f64; 3]> {
        let [a, b, c] = t.map(|i| self.points[i]);
        let n = self.normal;
        let det = (b - a).cross(c - a).dot(n);
        if det.abs() <= 0.0 || !det.is_finite() {
            return None;
        }
        let la = (b - p).cross(c - p).dot(n) / det;
        let lb = (c - p).cross(a - p).dot(n) / det;
        let lc = 1.0 - la - lb;
        Some([la, lb, lc])
    }

    fn locate_scan(
        &self,
        p: DVec3,
        range: impl Iterator<Item = usize>,
    ) -> Option<([usize; 3], [f64; 3])> {
        let mut best: Option<([usize; 3], [f64; 3])> = None;
        let mut best_min = f64::NEG_INFINITY;
        for k in range {
            let t = self.triangles[k];
            if let Some(b) = self.barycentric(t, p) {
                let m = b[0].min(b[1]).min(b[2]);
                if m > best_min {
                    best_min = m;
                    best = Some((t, b));
                    if m >= 0.0 {
                        break;
                    }
                }
            }
        }
        if best_min >= -1e-9 {
            best
        } else {
            None
        }
    }

    fn locate_grid(&self, p: DVec3) -> Option<([usize; 3], [f64; 3])> {
        let m = self.rows.len().checked_sub(1)?;
        let n = self.rows.first()?.len().checked_sub(1)?;
        if n == 0 || m == 0 || self.triangles.len() != 2 * n * m {
            return None;
        }
        let a = self.points[self.rows[0][0]];
        let e1 = self.points[self.rows[0][n]] - a;
        let e2 = self.points[self.rows[m][0]] - a;
        let d = p - a;
        let (g11, g12, g22) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
        let (r1, r2) = (d.dot(e1), d.dot(e2));
        let det = g11 * g22 - g12 * g12;
        if det <= 0.0 {
            return None;
        }
        let s = (r1 * g22 - r2 * g12) / det;
        let t = (r2 * g11 - r1 * g12) / det;
        if !(s.is_finite() && t.is_finite()) {
            return None;
        }
        let i = ((s * n as f64).floor().max(0.0) as usize).min(n - 1);
        let j = ((t * m as f64).floor().max(0.0) as usize).min(m - 1);
        let k = 2 * (j * n + i);
        self.locate_scan(p, k..k + 2)
    }
}

/// A face prepared for meshing: its chart and simplified vertices.
struct Prepared {
    /// Simplified (no collinear vertices) vertices in space, CCW.
    verts3: Vec<DVec3>,
    /// The same in the chart.
    verts2: Vec<DVec2>,
    chart: Chart,
}

/// Orthonormal frame of the face plane, scaled by the face diameter.
struct Chart {
    origin: DVec3,
    u: DVec3,
    v: DVec3,
    normal: DVec3,
    scale: f64,
}

impl Chart {
    fn to2(&self, p: DVec3) -> DVec2 {
        let d = p - self.origin;
        DVec2::new(d.dot(self.u) / self.scale, d.dot(self.v) / self.scale)
    }

    fn to3(&self, q: DVec2) -> DVec3 {
        self.origin + (self.u * q.x + self.v * q.y) * self.scale
    }
}

fn check_size(size: f64) -> Result<(), MeshError> {
    if size.is_finite() && size > 0.0 {
        Ok(())
    } else {
        Err(MeshError::InvalidSize(size))
    }
}

fn cross2(a: DVec2, b: DVec2) -> f64 {
    a.perp_dot(b)
}

fn prepare(polygon: &[DVec3]) -> Result<Prepared, MeshError> {
    if polygon.len() < 3 {
        return Err(MeshError::DegeneratePolygon(format!(
            "{} vertices",
            polygon.len()
        )));
    }
    if polygon.iter().any(|p| !p.is_finite()) {
        return Err(MeshError::DegeneratePolygon("non-finite coordinate".into()));
    }
    let origin = polygon[0];
    let diameter = polygon
        .iter()
        .map(|p| (*p - origin).length())
        .fold(0.0, f64::max);
    let big_n = newell(polygon);
    let len_n = big_n.length();
    let too_small =
        len_n.partial_cmp(&(1e-14 * diameter * diameter)) != Some(std::cmp::Ordering::Greater);
    if diameter.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater)
        || too_small
        || !len_n.is_finite()
    {
        return Err(MeshError::DegeneratePolygon("zero area".into()));
    }
    let normal = big_n / len_n;
    let distance = polygon
        .iter()
        .map(|p| (*p - origin).dot(normal).abs())
        .fold(0.0, f64::max);
    if distance > PLANE_TOL * diameter {
        return Err(MeshError::NotPlanar { distance });
    }
    // First edge of significant length gives the chart's u axis.
    let far = polygon
        .iter()
        .copied()
        .max_by(|a, b| (*a - origin).length().total_cmp(&(*b - origin).length()))
        .unwrap_or(origin);
    let w = far - origin;
    let u = (w - normal * w.dot(normal)).normalize();
    let v = normal.cross(u);
    let chart = Chart {
        origin,
        u,
        v,
        normal,
        scale: diameter,
    };
    // Simplify: drop repeated and collinear vertices.
    let mut verts3: Vec<DVec3> = polygon.to_vec();
    let mut verts2: Vec<DVec2> = polygon.iter().map(|p| chart.to2(*p)).collect();
    loop {
        let k = verts2.len();
        if k < 3 {
            return Err(MeshError::DegeneratePolygon(
                "fewer than three non-collinear vertices".into(),
            ));
        }
        let mut removed = None;
        for i in 0..k {
            let prev = verts2[(i + k - 1) % k];
            let next = verts2[(i + 1) % k];
            let a = verts2[i] - prev;
            let b = next - verts2[i];
            let la = a.length();
            let lb = b.length();
            if la <= REL_TOL || lb <= REL_TOL || cross2(a, b).abs() <= REL_TOL * la * lb {
                removed = Some(i);
                break;
            }
        }
        match removed {
            Some(i) => {
                verts2.remove(i);
                verts3.remove(i);
            }
            None => break,
        }
    }
    let k = verts2.len();
    for i in 0..k {
        let a = verts2[i] - verts2[(i + k - 1) % k];
        let b = verts2[(i + 1) % k] - verts2[i];
        if cross2(a, b) <= 0.0 {
            return Err(MeshError::NotConvex);
        }
    }
    Ok(Prepared {
        verts3,
        verts2,
        chart,
    })
}

/// The seed's subdivision: a regular grid for a parallelogram face, a
/// constrained Delaunay triangulation with nodes about `size` apart
/// otherwise (see the module documentation).
///
/// For a parallelogram `a b c d` (after dropping collinear vertices) the grid
/// has `n = ceil(|b - a| / size)` by `m = ceil(|d - a| / size)` cells; point
/// `(i, j)` is `a + i/n (b - a) + j/m (d - a)` with index `j (n + 1) + i`,
/// row `j` holds points `(0..=n, j)`, and cell `(i, j)` is split into
/// triangles `2 (j n + i)` and `2 (j n + i) + 1`.
pub fn uniform(polygon: &[DVec3], size: f64) -> Result<FaceMesh, MeshError> {
    check_size(size)?;
    let prep = prepare(polygon)?;
    if let Some(mesh) = parallelogram_grid(&prep, size)? {
        return Ok(mesh);
    }
    build_cdt(&prep, size, size, &[], &[])
}

/// A triangulated mesh with the given loops (umbra and penumbra boundaries
/// on the face, closed convex polygons) as constraint edges, and with
/// triangle edges at most `fine_size` inside every [`Region`] (and about
/// `size` elsewhere, as in [`uniform`]).
///
/// Loops are projected onto the face plane and clipped to the polygon;
/// empty or degenerate loops (points, segments) and loops outside the face
/// are accepted. The regions' loops are constraint edges too. Every loop
/// vertex inside the polygon is a mesh point and every clipped loop edge is a
/// union of mesh edges (crossing loops are split at their intersections).
pub fn adaptive(
    polygon: &[DVec3],
    size: f64,
    loops: &[Vec<DVec3>],
    refine: &[Region],
    fine_size: f64,
) -> Result<FaceMesh, MeshError> {
    check_size(size)?;
    check_size(fine_size)?;
    if loops.iter().flatten().any(|p| !p.is_finite())
        || refine
            .iter()
            .flat_map(|r| r.outer.iter().chain(&r.inner))
            .any(|p| !p.is_finite())
    {
        return Err(MeshError::DegeneratePolygon(
            "non-finite loop coordinate".into(),
        ));
    }
    let prep = prepare(polygon)?;
    build_cdt(&prep, size, fine_size.min(size), loops, refine)
}

fn parallelogram_grid(prep: &Prepared, size: f64) -> Result<Option<FaceMesh>, MeshError> {
    if prep.verts3.len() != 4 {
        return Ok(None);
    }
    let [a, b, c, d] = [0, 1, 2, 3].map(|i| prep.verts3[i]);
    let (e1, e2) = (b - a, d - a);
    let same = |x: DVec3, y: DVec3| (x - y).length() <= REL_TOL * x.length().max(y.length());
    if !same(e1, c - d) || !same(e2, c - b) {
        return Ok(None);
    }
    let nf = (e1.length() / size).ceil().max(1.0);
    let mf = (e2.length() / size).ceil().max(1.0);
    let needed = (nf + 1.0) * (mf + 1.0);
    if needed.is_nan() || needed > MAX_POINTS as f64 {
        return Err(MeshError::TooManyPoints {
            needed,
            limit: MAX_POINTS,
        });
    }
    let (n, m) = (nf as usize, mf as usize);
    let cell = e1.cross(e2).length() / (nf * mf);
    let mut points = Vec::with_capacity((n + 1) * (m + 1));
    let mut weights = Vec::with_capacity((n + 1) * (m + 1));
    let mut rows = Vec::with_capacity(m + 1);
    for j in 0..=m {
        let wj = if j == 0 || j == m { 0.5 } else { 1.0 };
        let mut row = Vec::with_capacity(n + 1);
        for i in 0..=n {
            let wi = if i == 0 || i == n { 0.5 } else { 1.0 };
            row.push(points.len());
            points.push(a + e1 * (i as f64 / nf) + e2 * (j as f64 / mf));
            weights.push(wi * wj * cell);
        }
        rows.push(row);
    }
    let idx = |i: usize, j: usize| j * (n + 1) + i;
    let mut triangles = Vec::with_capacity(2 * n * m);
    for j in 0..m {
        for i in 0..n {
            triangles.push([idx(i, j), idx(i + 1, j), idx(i + 1, j + 1)]);
            triangles.push([idx(i, j), idx(i + 1, j + 1), idx(i, j + 1)]);
        }
    }
    Ok(Some(FaceMesh {
        points,
        weights,
        triangles,
        rows,
        kind: MeshKind::Grid,
        normal: prep.chart.normal,
    }))
}

type Cdt = ConstrainedDelaunayTriangulation<Point2<f64>>;

fn flush(x: f64) -> f64 {
    if x.abs() < 1e-100 {
        0.0
    } else {
        x
    }
}

fn insert(cdt: &mut Cdt, p: DVec2) -> Result<FixedVertexHandle, MeshError> {
    cdt.insert(Point2::new(flush(p.x), flush(p.y)))
        .map_err(|e| MeshError::Triangulation(e.to_string()))
}

fn dv(p: Point2<f64>) -> DVec2 {
    DVec2::new(p.x, p.y)
}

/// A convex polygon in the chart, normalised counter-clockwise; `None` when
/// its area is negligible.
fn convex2(loop2: &[DVec2]) -> Option<Vec<DVec2>> {
    if loop2.len() < 3 {
        return None;
    }
    let mut a2 = 0.0;
    for i in 0..loop2.len() {
        a2 += cross2(loop2[i], loop2[(i + 1) % loop2.len()]);
    }
    if a2.is_nan() || a2.abs() <= 1e-20 {
        return None;
    }
    let mut out = loop2.to_vec();
    if a2 < 0.0 {
        out.reverse();
    }
    Some(out)
}

/// Whether `p` is inside the CCW convex polygon (signed distance to every
/// edge `>= -tol`; `tol < 0` asks for strictly inside).
fn inside_convex(poly: &[DVec2], p: DVec2, tol: f64) -> bool {
    let k = poly.len();
    (0..k).all(|i| {
        let a = poly[i];
        let e = poly[(i + 1) % k] - a;
        let l = e.length();
        l == 0.0 || cross2(e, p - a) / l >= -tol
    })
}

/// Sutherland-Hodgman clip of a closed polyline to the CCW convex polygon,
/// keeping points within `tol` outside.
fn clip_loop(loop2: &[DVec2], poly: &[DVec2], tol: f64) -> Vec<DVec2> {
    let mut cur = loop2.to_vec();
    let k = poly.len();
    for i in 0..k {
        if cur.is_empty() {
            break;
        }
        let a = poly[i];
        let e = poly[(i + 1) % k] - a;
        let l = e.length();
        let dist = |p: DVec2| cross2(e, p - a) / l + tol;
        let mut next = Vec::with_capacity(cur.len() + 2);
        for j in 0..cur.len() {
            let p = cur[j];
            let q = cur[(j + 1) % cur.len()];
            let (dp, dq) = (dist(p), dist(q));
            if dp >= 0.0 {
                next.push(p);
            }
            if (dp >= 0.0) != (dq >= 0.0) {
                let t = dp / (dp - dq);
                next.push(p + (q - p) * t);
            }
        }
        cur = next;
    }
    // Drop repeated points.
    let mut out: Vec<DVec2> = Vec::with_capacity(cur.len());
    for p in cur {
        if out.last().is_none_or(|q| (*q - p).length() > SNAP_TOL) {
            out.push(p);
        }
    }
    while out.len() > 1 && (out[0] - out[out.len() - 1]).length() <= SNAP_TOL {
        out.pop();
    }
    out
}

/// A point of a loop after snapping: on boundary edge `edge` at parameter
/// `t`, or interior.
#[derive(Clone, Copy)]
enum Snap {
    Boundary(usize, f64),
    Interior(DVec2),
}

struct Regions2 {
    /// (outer, inner) CCW, inner `None` if empty.
    regions: Vec<(Vec<DVec2>, Option<Vec<DVec2>>)>,
}

impl Regions2 {
    fn contains(&self, p: DVec2) -> bool {
        self.regions.iter().any(|(outer, inner)| {
            inside_convex(outer, p, 1e-12)
                && !inner.as_ref().is_some_and(|i| inside_convex(i, p, -1e-12))
        })
    }
}

fn build_cdt(
    prep: &Prepared,
    size: f64,
    fine: f64,
    loops: &[Vec<DVec3>],
    regions: &[Region],
) -> Result<FaceMesh, MeshError> {
    let chart = &prep.chart;
    let poly = &prep.verts2;
    let k = poly.len();
    let h = size / chart.scale;
    let hf = fine / chart.scale;
    if !(h > 0.0 && hf > 0.0 && h.is_finite()) {
        return Err(MeshError::InvalidSize(size));
    }
    let edge_len: Vec<f64> = (0..k)
        .map(|i| (poly[(i + 1) % k] - poly[i]).length())
        .collect();
    let bound_pos = |i: usize, t: f64| -> DVec2 {
        if t == 0.0 {
            poly[i]
        } else {
            poly[i] + (poly[(i + 1) % k] - poly[i]) * t
        }
    };

    let regions2 = Regions2 {
        regions: regions
            .iter()
            .filter_map(|r| {
                let outer = convex2(&r.outer.iter().map(|p| chart.to2(*p)).collect::<Vec<_>>())?;
                let inner = convex2(&r.inner.iter().map(|p| chart.to2(*p)).collect::<Vec<_>>());
                Some((outer, inner))
            })
            .collect(),
    };

    // Size estimate before any allocation.
    let (mut lo, mut hi) = (poly[0], poly[0]);
    for p in poly {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    let perimeter: f64 = edge_len.iter().sum();
    let mut needed = ((hi.x - lo.x) / h + 2.0) * ((hi.y - lo.y) / h + 2.0) + perimeter / h;
    let all_loops: Vec<&[DVec3]> = loops
        .iter()
        .map(|l| l.as_slice())
        .chain(
            regions
                .iter()
                .flat_map(|r| [r.outer.as_slice(), r.inner.as_slice()]),
        )
        .collect();
    for l in &all_loops {
        let l2: Vec<DVec2> = l.iter().map(|p| chart.to2(*p)).collect();
        let mut len = 0.0;
        for i in 0..l2.len() {
            len += (l2[(i + 1) % l2.len()] - l2[i])
                .length()
                .min(2.0 * perimeter);
        }
        needed += len / hf + l2.len() as f64;
    }
    if hf < h {
        for (outer, _) in &regions2.regions {
            let clipped = clip_loop(outer, poly, 0.0);
            if clipped.len() >= 3 {
                let mut a2 = 0.0;
                for i in 0..clipped.len() {
                    a2 += cross2(clipped[i], clipped[(i + 1) % clipped.len()]);
                }
                needed += 1.2 * a2.abs() / (hf * hf);
            }
        }
    }
    if needed.is_nan() || needed > MAX_POINTS as f64 {
        return Err(MeshError::TooManyPoints {
            needed,
            limit: MAX_POINTS,
        });
    }

    // Clip and snap the loops.
    let mut snapped_loops: Vec<Vec<Snap>> = Vec::new();
    let mut breaks: Vec<Vec<f64>> = vec![vec![0.0]; k];
    for l in &all_loops {
        let l2: Vec<DVec2> = l.iter().map(|p| chart.to2(*p)).collect();
        let clipped = clip_loop(&l2, poly, 0.0);
        if clipped.is_empty() {
            continue;
        }
        let snaps: Vec<Snap> = clipped
            .iter()
            .map(|&p| {
                for i in 0..k {
                    let a = poly[i];
                    let e = poly[(i + 1) % k] - a;
                    let d = cross2(e, p - a) / edge_len[i];
                    if d.abs() <= SNAP_TOL {
                        let t = ((p - a).dot(e) / (edge_len[i] * edge_len[i])).clamp(0.0, 1.0);
                        if t * edge_len[i] <= SNAP_TOL {
                            return Snap::Boundary(i, 0.0);
                        }
                        if (1.0 - t) * edge_len[i] <= SNAP_TOL {
                            return Snap::Boundary((i + 1) % k, 0.0);
                        }
                        return Snap::Boundary(i, t);
                    }
                }
                Snap::Interior(p)
            })
            .collect();
        for s in &snaps {
            if let Snap::Boundary(i, t) = *s {
                breaks[i].push(t);
            }
        }
        snapped_loops.push(snaps);
    }
    for (i, b) in breaks.iter_mut().enumerate() {
        b.sort_by(f64::total_cmp);
        let len = edge_len[i];
        b.dedup_by(|x, y| (*x - *y) * len <= SNAP_TOL);
    }
    let canonical = |i: usize, t: f64| -> f64 {
        breaks[i]
            .iter()
            .copied()
            .min_by(|a, b| (a - t).abs().total_cmp(&(b - t).abs()))
            .unwrap_or(t)
    };

    let mut cdt = Cdt::new();

    // Boundary chain.
    let mut chain: Vec<DVec2> = Vec::new();
    for i in 0..k {
        let b = &breaks[i];
        for (s, &t0) in b.iter().enumerate() {
            let t1 = b.get(s + 1).copied().unwrap_or(1.0);
            let p0 = bound_pos(i, t0);
            chain.push(p0);
            let mid = bound_pos(i, 0.5 * (t0 + t1));
            let step = if hf < h && regions2.contains(mid) {
                hf
            } else {
                h
            };
            let pieces = ((t1 - t0) * edge_len[i] / step).ceil().max(1.0) as usize;
            for q in 1..pieces {
                chain.push(bound_pos(i, t0 + (t1 - t0) * (q as f64 / pieces as f64)));
            }
        }
    }
    let handles: Vec<FixedVertexHandle> = chain
        .iter()
        .map(|p| insert(&mut cdt, *p))
        .collect::<Result<_, _>>()?;
    for i in 0..handles.len() {
        let (a, b) = (handles[i], handles[(i + 1) % handles.len()]);
        if a != b {
            cdt.add_constraint_and_split(a, b, |p| p);
        }
    }

    // Loop constraints, split into pieces of length <= fine.
    let mut segments: Vec<(DVec2, DVec2)> = Vec::new();
    for snaps in &snapped_loops {
        let pos: Vec<DVec2> = snaps
            .iter()
            .map(|s| match *s {
                Snap::Boundary(i, t) => bound_pos(i, canonical(i, t)),
                Snap::Interior(p) => p,
            })
            .collect();
        if pos.len() == 1 {
            insert(&mut cdt, pos[0])?;
            segments.push((pos[0], pos[0]));
            continue;
        }
        let count = if pos.len() == 2 { 1 } else { pos.len() };
        for j in 0..count {
            let jn = (j + 1) % pos.len();
            // An edge along the face boundary is already covered by the chain.
            let on_boundary = match (snaps[j], snaps[jn]) {
                (Snap::Boundary(i1, t1), Snap::Boundary(i2, t2)) => {
                    // Corner `c` (t = 0 of edge `c`) ends edge `c - 1`.
                    i1 == i2
                        || (t2 == 0.0 && i2 == (i1 + 1) % k)
                        || (t1 == 0.0 && i1 == (i2 + 1) % k)
                }
                _ => false,
            };
            let (p, q) = (pos[j], pos[jn]);
            let first = insert(&mut cdt, p)?;
            if on_boundary || (q - p).length() <= SNAP_TOL {
                continue;
            }
            let pieces = ((q - p).length() / hf).ceil().max(1.0) as usize;
            let mut prev = first;
            let mut prev_p = p;
            for s in 1..=pieces {
                let r = if s == pieces {
                    q
                } else {
                    p + (q - p) * (s as f64 / pieces as f64)
                };
                let hr = insert(&mut cdt, r)?;
                if hr != prev {
                    cdt.add_constraint_and_split(prev, hr, |p| p);
                }
                segments.push((prev_p, r));
                prev = hr;
                prev_p = r;
            }
        }
    }

    // Interior grid nodes, away from the boundary and from the loops.
    let buckets = Buckets::new(&segments, lo, h);
    let i0 = (lo.x / h).floor() as i64;
    let i1 = (hi.x / h).ceil() as i64;
    let j0 = (lo.y / h).floor() as i64;
    let j1 = (hi.y / h).ceil() as i64;
    for j in j0..=j1 {
        for i in i0..=i1 {
            let p = DVec2::new(i as f64 * h, j as f64 * h);
            if !inside_convex(poly, p, -0.25 * h) {
                continue;
            }
            if buckets.near(&segments, p, 0.25 * h) {
                continue;
            }
            if hf < h && regions2.contains(p) {
                continue;
            }
            insert(&mut cdt, p)?;
        }
    }
    // A triangular lattice (edges 0.9 fine) inside the regions, anchored at
    // the chart origin so that overlapping regions share their nodes.
    if hf < h {
        let s = 0.9 * hf;
        let dy = s * 0.75f64.sqrt();
        for (outer, _) in &regions2.regions {
            let clipped = clip_loop(outer, poly, 0.0);
            if clipped.len() < 3 {
                continue;
            }
            let (mut rlo, mut rhi) = (clipped[0], clipped[0]);
            for p in &clipped {
                rlo = rlo.min(*p);
                rhi = rhi.max(*p);
            }
            for r in (rlo.y / dy).floor() as i64..=(rhi.y / dy).ceil() as i64 {
                let shift = if r.rem_euclid(2) == 1 { 0.5 } else { 0.0 };
                let c0 = (rlo.x / s - shift).floor() as i64;
                let c1 = (rhi.x / s - shift).ceil() as i64;
                for c in c0..=c1 {
                    let p = DVec2::new((c as f64 + shift) * s, r as f64 * dy);
                    if inside_convex(poly, p, -0.25 * s)
                        && regions2.contains(p)
                        && !buckets.near(&segments, p, 0.25 * s)
                    {
                        insert(&mut cdt, p)?;
                    }
                }
            }
        }
    }

    // Longest edge bisection.
    let coarse_limit = h * std::f64::consts::SQRT_2 * (1.0 + 1e-9);
    let fine_limit = hf * (1.0 + 1e-9);
    for _pass in 0..200 {
        let inside = inside_faces(&cdt);
        let mut seen = std::collections::HashSet::new();
        let mut todo: Vec<DVec2> = Vec::new();
        for face in cdt.inner_faces() {
            if !inside[face.fix().index()] {
                continue;
            }
            let ps = face.positions().map(dv);
            let centroid = (ps[0] + ps[1] + ps[2]) / 3.0;
            let limit = if hf < h && regions2.contains(centroid) {
                fine_limit
            } else {
                coarse_limit
            };
            let mut best = None;
            let mut best_len = limit * limit;
            for e in face.adjacent_edges() {
                let l2 = e.length_2();
                if !e.is_constraint_edge() && l2 > best_len {
                    best_len = l2;
                    best = Some(e);
                }
            }
            let Some(e) = best else { continue };
            let [a, b] = e.positions().map(dv);
            let m = (a + b) * 0.5;
            let l = best_len.sqrt();
            let near_opposite = [e.opposite_position(), e.rev().opposite_position()]
                .into_iter()
                .flatten()
                .any(|o| (dv(o) - m).length() < 1e-3 * l);
            if near_opposite {
                continue;
            }
            if seen.insert(e.fix().as_undirected().index()) {
                todo.push(m);
            }
        }
        if todo.is_empty() {
            break;
        }
        if cdt.num_vertices() + todo.len() > MAX_POINTS {
            return Err(MeshError::TooManyPoints {
                needed: (cdt.num_vertices() + todo.len()) as f64,
                limit: MAX_POINTS,
            });
        }
        for m in todo {
            insert(&mut cdt, m)?;
        }
    }

    // Extract the faces inside the boundary chain.
    let inside = inside_faces(&cdt);
    let mut map = vec![usize::MAX; cdt.num_vertices()];
    let mut points = Vec::new();
    let mut triangles = Vec::new();
    for face in cdt.inner_faces() {
        if !inside[face.fix().index()] {
            continue;
        }
        let t = face.vertices().map(|vh| {
            let i = vh.fix().index();
            if map[i] == usize::MAX {
                map[i] = points.len();
                points.push(chart.to3(dv(vh.position())));
            }
            map[i]
        });
        triangles.push(t);
    }
    let mut weights = vec![0.0; points.len()];
    for t in &triangles {
        let [a, b, c] = t.map(|i| points[i]);
        let third = (b - a).cross(c - a).length() / 6.0;
        for &i in t {
            weights[i] += third;
        }
    }
    let rows = (0..points.len()).map(|i| vec![i]).collect();
    Ok(FaceMesh {
        points,
        weights,
        triangles,
        rows,
        kind: MeshKind::Triangulated,
        normal: chart.normal,
    })
}

/// Flags (by face index) of the inner faces enclosed by the constraint
/// boundary: flood fill from the outer face across non-constraint edges.
fn inside_faces(cdt: &Cdt) -> Vec<bool> {
    let n = cdt.num_all_faces();
    let mut outside = vec![false; n];
    let mut stack = Vec::new();
    for e in cdt.directed_edges() {
        if e.face().is_outer() && !e.is_constraint_edge() {
            if let Some(f) = e.rev().face().as_inner() {
                if !outside[f.fix().index()] {
                    outside[f.fix().index()] = true;
                    stack.push(f.fix());
                }
            }
        }
    }
    while let Some(f) = stack.pop() {
        for e in cdt.face(f).adjacent_edges() {
            if e.is_constraint_edge() {
                continue;
            }
            if let Some(g) = e.rev().face().as_inner() {
                if !outside[g.fix().index()] {
                    outside[g.fix().index()] = true;
                    stack.push(g.fix());
                }
            }
        }
    }
    let mut inside: Vec<bool> = outside.iter().map(|o| !o).collect();
    inside[cdt.outer_face().fix().index()] = false;
    inside
}

/// A uniform bucket grid of segments for nearness queries.
struct Buckets {
    origin: DVec2,
    cell: f64,
    map: std::collections::HashMap<(i64, i64), Vec<usize>>,
}

impl Buckets {
    fn new(segments: &[(DVec2, DVec2)], origin: DVec2, cell: f64) -> Self {
        let mut map: std::collections::HashMap<(i64, i64), Vec<usize>> =
            std::collections::HashMap::new();
        let pad = 0.25 * cell;
        for (s, (a, b)) in segments.iter().enumerate() {
            let lo = (a.min(*b) - DVec2::splat(pad) - origin) / cell;
            let hi = (a.max(*b) + DVec2::splat(pad) - origin) / cell;
            for j in lo.y.floor() as i64..=hi.y.floor() as i64 {
                for i in lo.x.floor() as i64..=hi.x.floor() as i64 {
                    map.entry((i, j)).or_default().push(s);
                }
            }
        }
        Buckets { origin, cell, map }
    }

    fn near(&self, segments: &[(DVec2, DVec2)], p: DVec2, dist: f64) -> bool {
        let c = ((p - self.origin) / self.cell).floor();
        let Some(list) = self.map.get(&(c.x as i64, c.y as i64)) else {
            return false;
        };
        // in the plane z = 0 (the same values as in two dimensions)
        list.iter().any(|&s| {
            let (a, b) = segments[s];
            segment_distance2(p.extend(0.0), a.extend(0.0), b.extend(0.0)).sqrt() < dist
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn v(x: f64, y: f64, z: f64) -> DVec3 {
        DVec3::new(x, y, z)
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    /// Checks shared by every mesh: weights, orientation, plane, inside,
    /// rows, every point used.
    fn check_mesh(mesh: &FaceMesh, polygon: &[DVec3], tol: f64) {
        let area = polygon_area(polygon);
        assert!(rel(mesh.area(), area) <= tol, "{} vs {}", mesh.area(), area);
        assert_eq!(mesh.points.len(), mesh.weights.len());
        assert!((mesh.normal.length() - 1.0).abs() < 1e-12);
        assert!(newell(polygon).normalize().dot(mesh.normal) > 1.0 - 1e-12);
        let scale = polygon
            .iter()
            .map(|p| (*p - polygon[0]).length())
            .fold(0.0, f64::max);
        let mut tri_area = 0.0;
        let mut used = vec![false; mesh.len()];
        for t in &mesh.triangles {
            let [a, b, c] = t.map(|i| mesh.points[i]);
            let s = (b - a).cross(c - a).dot(mesh.normal);
            assert!(s >= -1e-12 * scale * scale, "clockwise triangle {t:?}");
            tri_area += 0.5 * s;
            for &i in t {
                used[i] = true;
            }
        }
        assert!(rel(tri_area, area) <= tol);
        assert!(used.iter().all(|u| *u), "a point is in no triangle");
        let n = mesh.normal;
        let k = polygon.len();
        for p in &mesh.points {
            assert!((*p - polygon[0]).dot(n).abs() <= 1e-9 * scale, "off plane");
            for i in 0..k {
                let a = polygon[i];
                let b = polygon[(i + 1) % k];
                let d = (b - a).cross(*p - a).dot(n) / (b - a).length().max(1e-300);
                assert!(
                    d >= -1e-9 * scale,
                    "point {p} outside the polygon by {d} (edge {i})"
                );
            }
        }
        assert!(mesh.weights.iter().all(|w| *w > 0.0));
        // Rows: cover every point once, collinear and ordered.
        let mut count = vec![0usize; mesh.len()];
        for row in &mesh.rows {
            for &i in row {
                count[i] += 1;
            }
            if row.len() >= 2 {
                let a = mesh.points[row[0]];
                let dir = mesh.points[row[row.len() - 1]] - a;
                let mut last = -1.0;
                for &i in row {
                    let d = mesh.points[i] - a;
                    assert!(d.cross(dir).length() <= 1e-9 * dir.length() * scale);
                    let t = d.dot(dir) / dir.length_squared();
                    assert!(t > last);
                    last = t;
                }
            }
        }
        assert!(count.iter().all(|c| *c == 1));
    }

    fn rect(w: f64, h: f64) -> Vec<DVec3> {
        vec![v(0., 0., 0.), v(w, 0., 0.), v(w, h, 0.), v(0., h, 0.)]
    }

    #[test]
    fn grid_dyadic_rectangle_exact() {
        let poly = rect(2.0, 1.0);
        let mesh = uniform(&poly, 0.25).unwrap();
        assert_eq!(mesh.kind, MeshKind::Grid);
        assert_eq!(mesh.len(), 9 * 5);
        assert_eq!(mesh.area(), 2.0);
        assert_eq!(mesh.weights.iter().sum::<f64>(), 2.0);
        let cell = 0.0625;
        let corners = mesh.weights.iter().filter(|w| **w == cell / 4.0).count();
        let edges = mesh.weights.iter().filter(|w| **w == cell / 2.0).count();
        let inner = mesh.weights.iter().filter(|w| **w == cell).count();
        assert_eq!((corners, edges, inner), (4, 2 * 7 + 2 * 3, 7 * 3));
        // Specific points.
        assert_eq!(mesh.points[0], v(0., 0., 0.));
        assert_eq!(mesh.weights[0], cell / 4.0);
        assert_eq!(mesh.weights[1], cell / 2.0);
        assert_eq!(mesh.weights[9 + 1], cell);
        assert_eq!(mesh.rows.len(), 5);
        assert!(mesh.rows.iter().all(|r| r.len() == 9));
        check_mesh(&mesh, &poly, 0.0);
    }

    #[test]
    fn grid_non_dyadic_and_collinear_vertices() {
        // A rectangle with an extra vertex in the middle of an edge.
        let poly = vec![
            v(0., 0., 1.),
            v(0.7, 0., 1.),
            v(1.3, 0., 1.),
            v(1.3, 0.9, 1.),
            v(0., 0.9, 1.),
        ];
        let mesh = uniform(&poly, 0.1).unwrap();
        assert_eq!(mesh.kind, MeshKind::Grid);
        assert_eq!(mesh.rows.len(), 10);
        assert_eq!(mesh.rows[0].len(), 14);
        check_mesh(&mesh, &poly, 1e-12);
    }

    #[test]
    fn grid_sheared_parallelogram_in_space() {
        let a = v(1., 2., 3.);
        let e1 = v(2., 0.5, -0.3);
        let e2 = v(0.4, 1.0, 0.8);
        let poly = vec![a, a + e1, a + e1 + e2, a + e2];
        let size = 0.3;
        let mesh = uniform(&poly, size).unwrap();
        assert_eq!(mesh.kind, MeshKind::Grid);
        let n = (e1.length() / size).ceil() as usize;
        let m = (e2.length() / size).ceil() as usize;
        assert_eq!(mesh.len(), (n + 1) * (m + 1));
        let cell = e1.cross(e2).length() / (n * m) as f64;
        for j in 0..=m {
            for i in 0..=n {
                let w = mesh.weights[j * (n + 1) + i];
                let c = match (i == 0 || i == n, j == 0 || j == m) {
                    (true, true) => 0.25,
                    (true, false) | (false, true) => 0.5,
                    _ => 1.0,
                };
                assert!(rel(w, c * cell) < 1e-14);
            }
        }
        check_mesh(&mesh, &poly, 1e-12);
        for (i, p) in mesh.points.iter().enumerate() {
            let (t, b) = mesh.locate(*p).expect("grid point located");
            let back =
                b[0] * mesh.points[t[0]] + b[1] * mesh.points[t[1]] + b[2] * mesh.points[t[2]];
            assert!((back - *p).length() < 1e-12, "point {i}");
        }
        assert!(mesh.locate(a - e1 * 0.1).is_none());
        // Interpolating a linear function is exact.
        let f = |p: DVec3| p.x - 2.0 * p.y + 0.5 * p.z;
        let q = a + e1 * 0.37 + e2 * 0.61;
        let (t, b) = mesh.locate(q).unwrap();
        let val: f64 = (0..3).map(|k| b[k] * f(mesh.points[t[k]])).sum();
        assert!((val - f(q)).abs() < 1e-12);
    }

    #[test]
    fn cdt_triangle_hexagon_tilted_pentagon() {
        let tri = vec![v(0., 0., 0.), v(3., 0., 0.), v(0.5, 2., 0.)];
        let hex: Vec<DVec3> = (0..6)
            .map(|i| {
                let a = i as f64 * std::f64::consts::PI / 3.0;
                v(2.0 * a.cos(), 2.0 * a.sin(), -1.0)
            })
            .collect();
        // A pentagon in a tilted plane.
        let (u, w) = (v(1., 0.3, 0.5).normalize(), v(-0.2, 1., 0.4));
        let w = (w - u * w.dot(u)).normalize();
        let o = v(5., -3., 2.);
        let pent: Vec<DVec3> = (0..5)
            .map(|i| {
                let a = i as f64 * 2.0 * std::f64::consts::PI / 5.0 + 0.1;
                o + u * (1.5 * a.cos()) + w * (1.1 * a.sin())
            })
            .collect();
        for (poly, size) in [(&tri, 0.2), (&hex, 0.25), (&pent, 0.15), (&pent, 10.0)] {
            let mesh = uniform(poly, size).unwrap();
            assert_eq!(mesh.kind, MeshKind::Triangulated);
            check_mesh(&mesh, poly, 1e-9);
            // Polygon vertices are points.
            for c in poly.iter() {
                assert!(mesh.points.iter().any(|p| (*p - *c).length() < 1e-12));
            }
            // Edge lengths about size.
            for t in &mesh.triangles {
                for k in 0..3 {
                    let l = (mesh.points[t[k]] - mesh.points[t[(k + 1) % 3]]).length();
                    assert!(l <= 2.0 * size, "edge {l} size {size}");
                }
            }
            for p in &mesh.points {
                assert!(mesh.locate(*p).is_some());
            }
        }
    }

    #[test]
    fn cdt_interior_weights_match_seed() {
        // A triangle large enough to have interior grid nodes with the
        // regular six-triangle star: weight size^2 like the seed's w = 1.
        let poly = vec![v(0., 0., 0.), v(4., 0., 0.), v(0., 4., 0.)];
        let size = 0.25;
        let mesh = uniform(&poly, size).unwrap();
        let p = v(1.0, 1.0, 0.0);
        let i = mesh
            .points
            .iter()
            .position(|q| (*q - p).length() < 1e-12)
            .unwrap();
        assert!(rel(mesh.weights[i], size * size) < 1e-9);
    }

    /// Whether the segment p-q is a union of mesh edges.
    fn segment_is_union_of_edges(mesh: &FaceMesh, p: DVec3, q: DVec3, tol: f64) -> bool {
        let find = |x: DVec3| mesh.points.iter().position(|y| (*y - x).length() < tol);
        let (Some(mut cur), Some(end)) = (find(p), find(q)) else {
            return false;
        };
        let dir = q - p;
        let len2 = dir.length_squared();
        let mut adj: std::collections::HashMap<usize, Vec<usize>> = Default::default();
        for t in &mesh.triangles {
            for k in 0..3 {
                adj.entry(t[k]).or_default().push(t[(k + 1) % 3]);
                adj.entry(t[(k + 1) % 3]).or_default().push(t[k]);
            }
        }
        let param = |x: DVec3| (x - p).dot(dir) / len2;
        let off = |x: DVec3| (x - p).cross(dir).length() / len2.sqrt();
        while cur != end {
            let t0 = param(mesh.points[cur]);
            let next = adj[&cur]
                .iter()
                .copied()
                .filter(|&j| off(mesh.points[j]) < tol && param(mesh.points[j]) > t0 + 1e-12)
                .min_by(|&a, &b| param(mesh.points[a]).total_cmp(&param(mesh.points[b])));
            match next {
                Some(j) => cur = j,
                None => return false,
            }
        }
        true
    }

    #[test]
    fn adaptive_loops_and_regions() {
        let poly = vec![v(0., 0., 0.), v(4., 0., 0.), v(5., 3., 0.), v(1., 3.5, 0.)];
        let penumbra = vec![
            v(1., 0.5, 0.),
            v(3.2, 0.8, 0.),
            v(3.5, 2.5, 0.),
            v(1.2, 2.6, 0.),
        ];
        let umbra = vec![v(1.8, 1.3, 0.), v(2.6, 1.4, 0.), v(2.4, 2.0, 0.)];
        // A loop crossing the boundary, one outside, a segment and a point.
        let crossing = vec![v(3.8, -0.5, 0.), v(4.8, 0.5, 0.), v(4.0, 1.0, 0.)];
        let outside = vec![v(10., 10., 0.), v(11., 10., 0.), v(11., 11., 0.)];
        let segment = vec![v(1.5, 3.0, 0.), v(2.0, 3.1, 0.)];
        let point = vec![v(0.3, 0.2, 0.)];
        let loops = vec![
            penumbra.clone(),
            umbra.clone(),
            crossing.clone(),
            outside,
            segment.clone(),
            point.clone(),
            vec![],
        ];
        let region = Region {
            outer: penumbra.clone(),
            inner: umbra.clone(),
        };
        let (size, fine) = (0.5, 0.1);
        let mesh = adaptive(&poly, size, &loops, &[region], fine).unwrap();
        assert_eq!(mesh.kind, MeshKind::Triangulated);
        check_mesh(&mesh, &poly, 1e-9);
        let coarse = uniform(&poly, size).unwrap();
        assert!(mesh.len() > 2 * coarse.len());
        // Loop vertices inside the polygon are points; loop edges are unions
        // of mesh edges.
        for l in [&penumbra, &umbra, &segment, &point] {
            for (j, p) in l.iter().enumerate() {
                assert!(
                    mesh.points.iter().any(|q| (*q - *p).length() < 1e-12),
                    "loop vertex {p}"
                );
                if l.len() >= 2 {
                    let q = l[(j + 1) % l.len()];
                    assert!(segment_is_union_of_edges(&mesh, *p, q, 1e-9), "{p} {q}");
                }
            }
        }
        // The crossing loop: its inside vertex and its clipped edges.
        assert!(mesh
            .points
            .iter()
            .any(|q| (*q - crossing[2]).length() < 1e-12));
        // Its clipped edges: (4, 1) to the bottom side at (3.8 + 0.2/3, 0)
        // and to the slanted side (4,0)-(5,3) at s = 19/29 along
        // (4.8, 0.5)-(4, 1).
        let s = 19.0 / 29.0;
        let bottom = v(4.0 - 0.2 * 2.0 / 3.0, 0.0, 0.0);
        let slanted = v(4.8 - 0.8 * s, 0.5 + 0.5 * s, 0.0);
        for a in [bottom, slanted] {
            assert!(mesh.points.iter().any(|q| (*q - a).length() < 1e-9), "{a}");
            assert!(segment_is_union_of_edges(&mesh, crossing[2], a, 1e-9));
        }
        // Fine triangles inside the region.
        let in_convex = |poly: &[DVec3], p: DVec3| {
            (0..poly.len()).all(|i| {
                let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
                (b - a).cross(p - a).z > 1e-9
            })
        };
        let mut fine_count = 0;
        for t in &mesh.triangles {
            let c = (mesh.points[t[0]] + mesh.points[t[1]] + mesh.points[t[2]]) / 3.0;
            if in_convex(&penumbra, c) && !in_convex(&umbra, c) {
                fine_count += 1;
                for k in 0..3 {
                    let l = (mesh.points[t[k]] - mesh.points[t[(k + 1) % 3]]).length();
                    assert!(l <= fine * (1.0 + 1e-6), "edge {l} in the region");
                }
            }
        }
        assert!(fine_count > 100);
        for p in &mesh.points {
            assert!(mesh.locate(*p).is_some());
        }
    }

    #[test]
    fn adaptive_loop_on_boundary_and_tilted() {
        // A region touching the boundary of a tilted triangle.
        let o = v(1., 1., 1.);
        let (u, w) = (v(1., 1., 0.).normalize(), v(0., 0., 1.));
        let at = |x: f64, y: f64| o + u * x + w * y;
        let poly = vec![at(0., 0.), at(3., 0.), at(1., 2.)];
        let pen = vec![at(0.5, 0.), at(2.0, 0.), at(1.5, 0.8), at(0.6, 0.5)];
        let umb = vec![at(1.0, 0.0), at(1.5, 0.0), at(1.2, 0.3)];
        let region = Region {
            outer: pen.clone(),
            inner: umb.clone(),
        };
        let mesh = adaptive(&poly, 0.4, &[pen.clone(), umb.clone()], &[region], 0.05).unwrap();
        check_mesh(&mesh, &poly, 1e-9);
        for l in [&pen, &umb] {
            for j in 0..l.len() {
                assert!(segment_is_union_of_edges(
                    &mesh,
                    l[j],
                    l[(j + 1) % l.len()],
                    1e-9
                ));
            }
        }
    }

    #[test]
    fn degenerate_inputs_are_errors() {
        let tri = vec![v(0., 0., 0.), v(1., 0., 0.), v(0., 1., 0.)];
        assert!(matches!(
            uniform(&tri[..2], 0.1),
            Err(MeshError::DegeneratePolygon(_))
        ));
        let line = vec![v(0., 0., 0.), v(1., 0., 0.), v(2., 0., 0.)];
        assert!(matches!(
            uniform(&line, 0.1),
            Err(MeshError::DegeneratePolygon(_))
        ));
        let same = vec![v(1., 1., 1.); 4];
        assert!(matches!(
            uniform(&same, 0.1),
            Err(MeshError::DegeneratePolygon(_))
        ));
        let nan = vec![v(0., 0., 0.), v(f64::NAN, 0., 0.), v(0., 1., 0.)];
        assert!(matches!(
            uniform(&nan, 0.1),
            Err(MeshError::DegeneratePolygon(_))
        ));
        for s in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(uniform(&tri, s), Err(MeshError::InvalidSize(_))));
            assert!(matches!(
                adaptive(&tri, 0.1, &[], &[], s),
                Err(MeshError::InvalidSize(_))
            ));
        }
        assert!(matches!(
            uniform(&tri, 1e-6),
            Err(MeshError::TooManyPoints { .. })
        ));
        assert!(matches!(
            uniform(&rect(1.0, 1.0), 1e-6),
            Err(MeshError::TooManyPoints { .. })
        ));
        assert!(matches!(
            adaptive(
                &tri,
                0.1,
                std::slice::from_ref(&tri),
                &[Region {
                    outer: tri.clone(),
                    inner: vec![]
                }],
                1e-7
            ),
            Err(MeshError::TooManyPoints { .. })
        ));
        let bent = vec![v(0., 0., 0.), v(1., 0., 0.), v(1., 1., 0.5), v(0., 1., 0.)];
        assert!(matches!(
            uniform(&bent, 0.1),
            Err(MeshError::NotPlanar { .. })
        ));
        let reflex = vec![
            v(0., 0., 0.),
            v(2., 0., 0.),
            v(1., 0.5, 0.),
            v(2., 2., 0.),
            v(0., 2., 0.),
        ];
        assert_eq!(uniform(&reflex, 0.1), Err(MeshError::NotConvex));
        // Degenerate loops and regions are tolerated.
        let weird = vec![
            vec![v(0.2, 0.2, 0.); 3],
            vec![v(0., 0., 0.), v(1., 0., 0.)],
            vec![v(0., 0., 0.), v(1., 0., 0.), v(0., 1., 0.)],
            vec![v(-5., -5., 0.), v(5., -5., 0.), v(-5., 5., 0.)],
            vec![
                v(0.1, 0.1, 0.),
                v(0.1 + 1e-15, 0.1, 0.),
                v(0.1, 0.1 + 1e-15, 0.),
            ],
        ];
        let regions = vec![
            Region::default(),
            Region {
                outer: weird[3].clone(),
                inner: weird[0].clone(),
            },
            Region {
                outer: weird[2].clone(),
                inner: weird[2].clone(),
            },
        ];
        let mesh = adaptive(&tri, 0.1, &weird, &regions, 0.05).unwrap();
        check_mesh(&mesh, &tri, 1e-9);
    }

    fn hull(mut pts: Vec<DVec2>) -> Vec<DVec2> {
        pts.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
        let mut lower: Vec<DVec2> = Vec::new();
        for &p in pts.iter().chain(pts.iter().rev()) {
            while lower.len() >= 2 {
                let (a, b) = (lower[lower.len() - 2], lower[lower.len() - 1]);
                if (b - a).perp_dot(p - b) <= 0.0 {
                    lower.pop();
                } else {
                    break;
                }
            }
            lower.push(p);
        }
        lower.pop();
        lower
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 256,
            failure_persistence: None,
            ..ProptestConfig::default()
        })]
        #[test]
        fn random_convex_polygons(
            pts in proptest::collection::vec((-1.0f64..1.0, -1.0f64..1.0), 3..12),
            tilt in (-1.0f64..1.0, -1.0f64..1.0, 0.2f64..1.0),
            shift in (-10.0f64..10.0, -10.0f64..10.0, -10.0f64..10.0),
            div in 2.0f64..12.0,
            shrink in 0.2f64..0.8,
        ) {
            let h2 = hull(pts.into_iter().map(|(x, y)| DVec2::new(x, y)).collect());
            prop_assume!(h2.len() >= 3);
            let mut a2 = 0.0;
            for i in 0..h2.len() { a2 += h2[i].perp_dot(h2[(i + 1) % h2.len()]); }
            prop_assume!(a2 > 0.05);
            let n = DVec3::new(tilt.0, tilt.1, tilt.2).normalize();
            let u = n.any_orthonormal_vector();
            let w = n.cross(u);
            let o = DVec3::new(shift.0, shift.1, shift.2);
            let lift = |p: DVec2| o + u * p.x + w * p.y;
            let poly: Vec<DVec3> = h2.iter().map(|p| lift(*p)).collect();
            let size = 2.0 / div;
            let mesh = uniform(&poly, size).unwrap();
            check_mesh(&mesh, &poly, 1e-9);
            for p in &mesh.points {
                prop_assert!(mesh.locate(*p).is_some());
            }
            // Adaptive with a shrunk copy as penumbra.
            let c = h2.iter().fold(DVec2::ZERO, |s, p| s + *p) / h2.len() as f64;
            let pen: Vec<DVec3> = h2.iter().map(|p| lift(c + (*p - c) * shrink + DVec2::new(0.3, 0.0))).collect();
            let umb: Vec<DVec3> = h2.iter().map(|p| lift(c + (*p - c) * (0.5 * shrink) + DVec2::new(0.3, 0.0))).collect();
            let region = Region { outer: pen.clone(), inner: umb.clone() };
            let mesh = adaptive(&poly, size, &[pen, umb], &[region], size / 3.0).unwrap();
            check_mesh(&mesh, &poly, 1e-9);
            for p in &mesh.points {
                prop_assert!(mesh.locate(*p).is_some());
            }
        }
    }
}
