//! Interreflection by the method of Nishita and Nakamae (seed section 9.6.4;
//! T. Nishita, E. Nakamae, "Continuous tone representation of
//! three-dimensional objects taking account of shadows and interreflection",
//! SIGGRAPH 1985).
//!
//! Every receiver and every occluder face is a *patch*. Each patch is cut into
//! subfaces ([`crate::light::mesh`]); all quantities live at the subfaces' corner
//! points P_i, and corner point j stands for the area `A_j` given by the
//! mesh (on a grid: the seed's weight w_j = 1/4, 1/2 or 1 times the cell area).
//!
//! - **Form factors** (seed Eq. 9.1): from corner point i on face F_A to the
//!   subface around corner point j on face F_B,
//!   `F_ij = d_Aj d_Bi A_j / (pi r_ij^4)`, where `d_Aj` is the distance of
//!   P_j from F_A's plane and `d_Bi` that of P_i from F_B's plane. Since
//!   `d_Aj = r cos(theta_i)` and `d_Bi = r cos(theta_j)` this is the
//!   differential-area-to-small-area factor `cos cos A_j / (pi r^2)`. It is 0
//!   when either point is behind (or on) the other's plane.
//! - **Reciprocity**: `A_i F_ij = A_j F_ji` holds by construction (the same
//!   product `d_Aj d_Bi / (pi r^4)` times `A_i A_j`).
//! - **Coarse meshes**: a point sees at most its hemisphere, so
//!   `sum_j F_ij <= 1`; Eq. 9.1 can exceed that when a subface is large
//!   next to its distance from P_i (two faces close together on a coarse
//!   mesh). Such rows are scaled to sum to 1 and counted
//!   ([`Coupling::clamped_rows`]); this keeps the sweeps contracting and
//!   gives up reciprocity on those rows only. A non-zero count means the
//!   subfaces are too large for the geometry.
//! - **Shared edges**: for faces meeting at an edge, corner points on that
//!   edge lie on both planes, so `d = 0` and the pair contributes nothing;
//!   a pair at distance `r = 0` (the same point on two faces) is given 0
//!   explicitly. The integrand `cos cos / r^2` is integrable but unbounded
//!   near the edge, so the corner-point sum converges more slowly there
//!   (docs/interreflection.md measures the order).
//! - **Shadow functions** `v_ij` are decided exactly, the seed's way: a row of
//!   collinear corner points `P_m .. P_n` on F_B is a linear light source seen
//!   from P_i, and its hidden part behind each occluder is the exact
//!   parameter interval of [`PointVolume::hidden`]. Corner point j of the row
//!   is the exact point `P_m + k/K (P_n - P_m)` (its binary64 coordinates in
//!   the mesh are that point rounded), and `v_ij = 0` exactly when `k/K` lies
//!   in a hidden interval (closed: grazing blocks). Occluders behind F_A or
//!   F_B, or outside the bounding box of the triangle `P_i P_m P_n`, are
//!   skipped first (seed: "remove polyhedra behind F_A and F_B", "remove the
//!   polyhedra not intersecting the triangle"); those tests are conservative
//!   binary64 tests, so they never change an exact answer. The occluders a
//!   patch belongs to are skipped for its own points (a point on a face of a
//!   convex polyhedron sees everything in front of that face past it).
//!   Receivers do not block.
//! - **Solve**: with direct irradiance `Ed_i` ([`crate::light::direct_light`]),
//!   emission `e_i` and reflectance `rho_i`, radiosity (exitance) satisfies
//!   `M_i = e_i + rho_i (Ed_i + sum_j F_ij v_ij M_j)`. Gauss-Seidel sweeps
//!   until the largest change of a sweep is at most `tolerance` times the
//!   largest radiosity (or `max_iterations` sweeps: then `converged` is false).
//!   The sweep contracts when every reflectance is below 1 or light escapes.
//! - **Energy**: emitted = the light's flux ([`LineLight::power`]) plus
//!   `sum e_i A_i`; absorbed = `sum (1 - rho_i) E_i A_i` with
//!   `E_i = Ed_i + sum_j F_ij v_ij M_j`; escaped = emitted - absorbed (light
//!   leaving through openings, plus the discretisation error);
//!   remaining = `sum rho_i |E_i - E_i'| A_i` over the last sweep's change
//!   (what the iteration has not yet distributed).
//!
//! Geometry here is binary64 (this is a numerical integration); only the
//! visibility is exact.

use crate::kernel::{Filtered, Point3, Rational, Scalar};
use crate::light::direct_light::{direct_illuminance, dvec, line_light, unit_normal, Site};
use crate::light::illuminance::LineLight;
use crate::light::mesh::{self, FaceMesh, MeshError, MeshKind, Region};
use crate::model::scene::{Scene, Surface};
use crate::progress::Progress;
use crate::shadow::visibility::{Hidden, PointVolume};
use glam::DVec3;
use rayon::prelude::*;
use std::cmp::Ordering;

/// The largest number of corner points a solve accepts (the coupling matrix
/// is dense: this many points take about 290 MB).
pub const MAX_POINTS: usize = 6000;

/// A face of the scene that takes part in interreflection.
#[derive(Debug, Clone)]
pub struct Patch {
    /// `receiver-name`, or `occluder-name/face-index`.
    pub label: String,
    /// Where it is in the scene.
    pub site: Site,
    /// Its vertices (binary64), counter-clockwise seen from the front.
    pub polygon: Vec<DVec3>,
    /// Unit front normal.
    pub normal: DVec3,
    /// Reflectance and emission.
    pub surface: Surface,
}

/// Every receiver, then every face of every occluder, in scene order.
pub fn patches(scene: &Scene<Rational>) -> Vec<Patch> {
    let mut out = Vec::new();
    for (r, rec) in scene.receivers.iter().enumerate() {
        out.push(Patch {
            label: rec.name.clone(),
            site: Site::Receiver(r),
            polygon: rec.vertices.iter().map(dvec).collect(),
            normal: unit_normal(rec.chart.plane()),
            surface: scene.optics.receiver(r),
        });
    }
    for (o, occ) in scene.occluders.iter().enumerate() {
        let verts = occ.polyhedron.vertices();
        for (f, face) in occ.polyhedron.faces().iter().enumerate() {
            out.push(Patch {
                label: format!("{}/{}", occ.name, f),
                site: Site::OccluderFace {
                    occluder: o,
                    face: f,
                },
                polygon: face.vertices.iter().map(|&v| dvec(&verts[v])).collect(),
                normal: unit_normal(face.plane()),
                surface: scene.optics.occluder_face(o, f),
            });
        }
    }
    out
}

/// The patch with this label: a receiver's name, or `occluder/face`.
pub fn find_patch(patches: &[Patch], label: &str) -> Option<usize> {
    patches.iter().position(|p| p.label == label)
}

/// Why interreflection cannot be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RadiosityError {
    /// A patch cannot be meshed.
    #[error("face {label}: {error}")]
    Mesh {
        /// The patch's label.
        label: String,
        /// What the mesher said.
        error: MeshError,
    },
    /// Too many corner points.
    #[error("{count} corner points; at most {MAX_POINTS} are supported (use a larger size)")]
    TooManyPoints {
        /// The number of corner points the meshes have.
        count: usize,
    },
    /// A size is not a positive finite number.
    #[error("the subface size must be a positive finite number, got {0}")]
    BadSize(f64),
}

/// How to mesh and solve.
#[derive(Debug, Clone)]
pub struct Options {
    /// Subface size on every patch.
    pub size: f64,
    /// When set, receivers are meshed adaptively: shadow loops become
    /// constraint edges and penumbrae are refined to this size.
    pub refine: Option<f64>,
    /// Relative convergence tolerance of the sweeps.
    pub tolerance: f64,
    /// Largest number of Gauss-Seidel sweeps.
    pub max_iterations: usize,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            size: 1.0,
            refine: None,
            tolerance: 1e-9,
            max_iterations: 10_000,
        }
    }
}

/// Corner points of all patches, with their exact counterparts.
#[derive(Debug, Clone)]
pub struct Discretisation {
    /// The patches.
    pub patches: Vec<Patch>,
    /// One mesh per patch.
    pub meshes: Vec<FaceMesh>,
    /// `offsets[p]` is the global index of patch p's first corner point.
    pub offsets: Vec<usize>,
    /// Per global corner point: its patch.
    pub owner: Vec<usize>,
    /// Per global corner point: binary64 position.
    pub points: Vec<DVec3>,
    /// Per global corner point: area `A_j`.
    pub areas: Vec<f64>,
    /// Per global corner point: the exact point the visibility tests use.
    exact: Vec<Point3<Filtered>>,
    /// Per patch: rows as (exact first point, exact last point, global
    /// indices in order).
    rows: Vec<Vec<Row>>,
}

#[derive(Debug, Clone)]
struct Row {
    a: Point3<Filtered>,
    b: Point3<Filtered>,
    members: Vec<usize>,
    lo: DVec3,
    hi: DVec3,
}

fn exact_point(p: DVec3) -> Point3<Filtered> {
    let r = |x: f64| Filtered::from_rational(&Rational::from_float(x).unwrap_or_default());
    Point3::new(r(p.x), r(p.y), r(p.z))
}

/// `a + k/n (b - a)`, exactly.
fn interpolate(a: &Point3<Filtered>, b: &Point3<Filtered>, k: usize, n: usize) -> Point3<Filtered> {
    if k == 0 || n == 0 {
        return a.clone();
    }
    if k == n {
        return b.clone();
    }
    let t = Filtered::from_rational(&Rational::new((k as i64).into(), (n as i64).into()));
    let c = |x: &Filtered, y: &Filtered| x.clone() + t.clone() * (y.clone() - x.clone());
    Point3::new(c(&a.x, &b.x), c(&a.y, &b.y), c(&a.z, &b.z))
}

impl Discretisation {
    /// Meshes the selected patches (`which = None`: all of them).
    pub fn new(
        scene: &Scene<Rational>,
        options: &Options,
        which: Option<&[usize]>,
    ) -> Result<Discretisation, RadiosityError> {
        for s in std::iter::once(options.size).chain(options.refine) {
            if !(s.is_finite() && s > 0.0) {
                return Err(RadiosityError::BadSize(s));
            }
        }
        let all = patches(scene);
        let chosen: Vec<Patch> = match which {
            None => all,
            Some(ix) => ix.iter().map(|&i| all[i].clone()).collect(),
        };
        let loops = match options.refine {
            Some(_) => receiver_loops(scene),
            None => Vec::new(),
        };
        let mut meshes = Vec::with_capacity(chosen.len());
        let mut total = 0usize;
        for p in &chosen {
            let m = match (options.refine, p.site) {
                (Some(fine), Site::Receiver(r)) => {
                    let (ls, regions) = loops.get(r).cloned().unwrap_or_default();
                    mesh::adaptive(&p.polygon, options.size, &ls, &regions, fine)
                }
                _ => mesh::uniform(&p.polygon, options.size),
            }
            .map_err(|error| RadiosityError::Mesh {
                label: p.label.clone(),
                error,
            })?;
            total += m.points.len();
            if total > MAX_POINTS {
                return Err(RadiosityError::TooManyPoints { count: total });
            }
            meshes.push(m);
        }
        let mut offsets = Vec::new();
        let mut owner = Vec::new();
        let mut points = Vec::new();
        let mut areas = Vec::new();
        let mut exact: Vec<Option<Point3<Filtered>>> = Vec::new();
        let mut rows = Vec::new();
        for (pi, m) in meshes.iter().enumerate() {
            let base = points.len();
            offsets.push(base);
            owner.extend(std::iter::repeat_n(pi, m.points.len()));
            points.extend_from_slice(&m.points);
            areas.extend_from_slice(&m.weights);
            exact.extend(std::iter::repeat_n(None, m.points.len()));
            let mut prow = Vec::new();
            let row_lists: Vec<Vec<usize>> = if m.kind == MeshKind::Grid && !m.rows.is_empty() {
                m.rows.clone()
            } else {
                (0..m.points.len()).map(|i| vec![i]).collect()
            };
            for r in row_lists {
                if r.is_empty() {
                    continue;
                }
                let a = exact_point(m.points[r[0]]);
                let b = exact_point(m.points[*r.last().unwrap_or(&r[0])]);
                let n = r.len() - 1;
                for (k, &local) in r.iter().enumerate() {
                    exact[base + local] = Some(interpolate(&a, &b, k, n));
                }
                let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(-f64::INFINITY));
                for &local in &r {
                    lo = lo.min(m.points[local]);
                    hi = hi.max(m.points[local]);
                }
                prow.push(Row {
                    a,
                    b,
                    members: r.iter().map(|&l| base + l).collect(),
                    lo,
                    hi,
                });
            }
            rows.push(prow);
        }
        let exact = exact
            .into_iter()
            .zip(&points)
            .map(|(e, p)| e.unwrap_or_else(|| exact_point(*p)))
            .collect();
        offsets.push(points.len());
        Ok(Discretisation {
            patches: chosen,
            meshes,
            offsets,
            owner,
            points,
            areas,
            exact,
            rows,
        })
    }

    /// The number of corner points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// True when there are no corner points.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The global corner points of patch `p`.
    pub fn range(&self, p: usize) -> std::ops::Range<usize> {
        self.offsets[p]..self.offsets[p + 1]
    }
}

/// Per receiver: its clipped shadow loops (as constraints) and penumbra
/// regions, in binary64, from the exact pipeline.
fn receiver_loops(scene: &Scene<Rational>) -> Vec<(Vec<Vec<DVec3>>, Vec<Region>)> {
    let mut out: Vec<(Vec<Vec<DVec3>>, Vec<Region>)> =
        vec![Default::default(); scene.receivers.len()];
    let Ok(pairs) = crate::scene_shadows(
        scene,
        crate::PairOptions::loops(crate::Construction::HullIntersection),
    ) else {
        return out;
    };
    for pair in pairs {
        let r = pair.receiver;
        if r >= out.len() {
            continue;
        }
        let pen: Vec<DVec3> = pair.penumbra.iter().map(dvec).collect();
        let umb: Vec<DVec3> = pair.umbra.iter().map(dvec).collect();
        if pen.len() >= 3 {
            out[r].0.push(pen.clone());
            if umb.len() >= 3 {
                out[r].0.push(umb.clone());
            }
            out[r].1.push(Region {
                outer: pen,
                inner: umb,
            });
        }
    }
    out
}

/// The coupling `K_ij = F_ij v_ij` between all corner points (dense,
/// row-major), with exact shadow functions.
#[derive(Debug, Clone)]
pub struct Coupling {
    /// Number of corner points.
    pub n: usize,
    /// `k[i * n + j] = F_ij v_ij`.
    pub k: Vec<f64>,
    /// Pairs with a positive form factor whose segment is blocked.
    pub blocked_pairs: usize,
    /// Pairs with a positive form factor.
    pub facing_pairs: usize,
    /// Corner points whose form factors summed to more than 1 and were
    /// scaled down to sum to 1 (see [`coupling`]).
    pub clamped_rows: usize,
}

impl Coupling {
    /// The form factor from patch `a` to patch `b`:
    /// `(1 / A_a) sum_{i in a} A_i sum_{j in b} K_ij`.
    pub fn patch_factor(&self, d: &Discretisation, a: usize, b: usize) -> f64 {
        let mut num = 0.0;
        let mut area = 0.0;
        for i in d.range(a) {
            let row = &self.k[i * self.n..(i + 1) * self.n];
            let s: f64 = d.range(b).map(|j| row[j]).sum();
            num += d.areas[i] * s;
            area += d.areas[i];
        }
        if area > 0.0 {
            num / area
        } else {
            0.0
        }
    }
}

fn bbox_of(points: &[DVec3]) -> (DVec3, DVec3) {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(-f64::INFINITY);
    for p in points {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    (lo, hi)
}

/// Occluder data for the conservative culling tests.
struct Blocker {
    vertices: Vec<DVec3>,
    lo: DVec3,
    hi: DVec3,
    margin: f64,
}

impl Blocker {
    /// True when every vertex is certainly strictly behind the plane through
    /// `p` with normal `n` (so no segment in front of it can touch V).
    fn behind(&self, p: DVec3, n: DVec3) -> bool {
        self.vertices.iter().all(|v| n.dot(*v - p) < -self.margin)
    }

    /// True when the boxes certainly do not overlap.
    fn misses(&self, lo: DVec3, hi: DVec3) -> bool {
        let m = self.margin;
        (lo.x > self.hi.x + m || hi.x < self.lo.x - m)
            || (lo.y > self.hi.y + m || hi.y < self.lo.y - m)
            || (lo.z > self.hi.z + m || hi.z < self.lo.z - m)
    }
}

/// The occluders as conservative binary64 blockers.
fn blockers(scene: &Scene<Rational>) -> Vec<Blocker> {
    scene
        .occluders
        .iter()
        .map(|o| {
            let vertices: Vec<DVec3> = o.polyhedron.vertices().iter().map(dvec).collect();
            let (lo, hi) = bbox_of(&vertices);
            let scale = lo.abs().max(hi.abs()).max_element().max(1.0);
            Blocker {
                vertices,
                lo,
                hi,
                margin: 1e-9 * scale,
            }
        })
        .collect()
}

/// The occluder a patch belongs to, if any.
fn own_occluder(site: Site) -> Option<usize> {
    match site {
        Site::OccluderFace { occluder, .. } => Some(occluder),
        Site::Receiver(_) => None,
    }
}

/// A point P_i as it looks at the scene: where it is (in binary64 and
/// exactly), the unit normal of its face and the occluder the face belongs
/// to, if any.
struct Eye<'a> {
    point: DVec3,
    exact: &'a Point3<Filtered>,
    normal: DVec3,
    own: Option<usize>,
}

/// One point P_i looking at rows of corner points: the seed's row test,
/// with P_i's shadow volume of each occluder computed once.
struct Viewer<'a> {
    fscene: &'a Scene<Filtered>,
    blockers: &'a [Blocker],
    eye: Eye<'a>,
    volumes: Vec<Option<PointVolume<Filtered>>>,
}

impl<'a> Viewer<'a> {
    fn new(fscene: &'a Scene<Filtered>, blockers: &'a [Blocker], eye: Eye<'a>) -> Self {
        Viewer {
            fscene,
            blockers,
            eye,
            volumes: vec![None; blockers.len()],
        }
    }

    /// Every member j of `row` (on a face with unit normal `nb` belonging to
    /// occluder `own_b`) that faces P_i, as `(j, d_Aj d_Bi / (pi r^4),
    /// blocked)`. Form factors come first: only facing pairs need the exact
    /// visibility.
    fn row(
        &mut self,
        points: &[DVec3],
        row: &Row,
        nb: DVec3,
        own_b: Option<usize>,
    ) -> Vec<(usize, f64, bool)> {
        let (pi, na) = (self.eye.point, self.eye.normal);
        let mut facing = Vec::new();
        for (k, &j) in row.members.iter().enumerate() {
            let r = points[j] - pi;
            let r2 = r.length_squared();
            let daj = na.dot(r);
            let dbi = -nb.dot(r);
            if r2 > 0.0 && daj > 0.0 && dbi > 0.0 {
                facing.push((k, j, daj * dbi / (std::f64::consts::PI * r2 * r2)));
            }
        }
        if facing.is_empty() {
            return Vec::new();
        }
        let mut hidden: Vec<(Filtered, Filtered)> = Vec::new();
        let (tlo, thi) = (pi.min(row.lo), pi.max(row.hi));
        for (o, b) in self.blockers.iter().enumerate() {
            if Some(o) == self.eye.own || Some(o) == own_b {
                continue;
            }
            if b.misses(tlo, thi) || b.behind(pi, na) {
                continue;
            }
            if row.members.len() == 1 && b.behind(row.lo, nb) {
                continue;
            }
            let (fscene, exact) = (self.fscene, self.eye.exact);
            let vol = self.volumes[o]
                .get_or_insert_with(|| PointVolume::new(&fscene.occluders[o].polyhedron, exact));
            if let Hidden::Interval(t0, t1) = vol.hidden(&row.a, &row.b) {
                hidden.push((t0, t1));
            }
        }
        let m = row.members.len().saturating_sub(1);
        facing
            .into_iter()
            .map(|(k, j, g)| {
                let blocked = !hidden.is_empty() && {
                    let t = if m == 0 {
                        Filtered::zero()
                    } else {
                        Filtered::from_rational(&Rational::new(
                            (k as i64).into(),
                            (m as i64).into(),
                        ))
                    };
                    hidden.iter().any(|(t0, t1)| {
                        t0.cmp_to(&t) != Ordering::Greater && t.cmp_to(t1) != Ordering::Greater
                    })
                };
                (j, g, blocked)
            })
            .collect()
    }
}

/// Builds the coupling matrix. Visibility is decided exactly. Reports the
/// stage `"form factors"` to `progress`, one corner point at a time.
pub fn coupling(scene: &Scene<Rational>, d: &Discretisation, progress: &dyn Progress) -> Coupling {
    let n = d.len();
    let fscene: Scene<Filtered> = scene.convert();
    let blockers = blockers(scene);
    // For each point i: the (j, F_ij, F_ji, blocked) entries with j on a
    // later patch.
    let chunks: Vec<Vec<(usize, f64, f64, bool)>> = (0..n)
        .into_par_iter()
        .map(|i| {
            let pa = d.owner[i];
            let patch = &d.patches[pa];
            let eye = Eye {
                point: d.points[i],
                exact: &d.exact[i],
                normal: patch.normal,
                own: own_occluder(patch.site),
            };
            let mut viewer = Viewer::new(&fscene, &blockers, eye);
            let mut out = Vec::new();
            for pb in pa + 1..d.patches.len() {
                let (nb, own_b) = (d.patches[pb].normal, own_occluder(d.patches[pb].site));
                for row in &d.rows[pb] {
                    for (j, g, blocked) in viewer.row(&d.points, row, nb, own_b) {
                        out.push((j, g * d.areas[j], g * d.areas[i], blocked));
                    }
                }
            }
            out
        })
        .collect();
    let mut k = vec![0.0; n * n];
    let mut blocked_pairs = 0;
    let mut facing_pairs = 0;
    for (i, entries) in chunks.into_iter().enumerate() {
        for (j, fij, fji, blocked) in entries {
            facing_pairs += 1;
            if blocked {
                blocked_pairs += 1;
            } else {
                k[i * n + j] = fij;
                k[j * n + i] = fji;
            }
        }
        progress.update((i + 1) as f64 / n as f64, "form factors");
    }
    progress.finish("form factors");
    // A point sees at most its hemisphere: sum_j F_ij <= 1. Eq. 9.1 treats
    // each subface as a point, which overestimates wildly when a subface is
    // large next to its distance (a face close to another one, on a coarse
    // mesh); rows that sum to more than 1 are scaled to 1, which keeps the
    // sweeps contracting (and gives up reciprocity on those rows only).
    let mut clamped_rows = 0;
    for row in k.chunks_mut(n.max(1)) {
        let sum: f64 = row.iter().sum();
        if sum > 1.0 {
            clamped_rows += 1;
            for x in row.iter_mut() {
                *x /= sum;
            }
        }
    }
    Coupling {
        n,
        k,
        blocked_pairs,
        facing_pairs,
        clamped_rows,
    }
}

/// Energy bookkeeping of a solve (units of flux).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Energy {
    /// Flux emitted by the linear light.
    pub light: f64,
    /// Flux emitted by self-luminous faces.
    pub surfaces: f64,
    /// Direct flux arriving on the faces from the light.
    pub direct: f64,
    /// Flux absorbed by the faces.
    pub absorbed: f64,
    /// Emitted minus absorbed: what leaves the scene (plus discretisation
    /// error).
    pub escaped: f64,
    /// What the last sweep still moved (an upper estimate of what is left
    /// to distribute).
    pub remaining: f64,
}

/// The result of a radiosity solve.
#[derive(Debug, Clone)]
pub struct Solution {
    /// The mesh.
    pub discretisation: Discretisation,
    /// Direct irradiance per corner point.
    pub direct: Vec<f64>,
    /// Total irradiance per corner point (direct + reflected).
    pub irradiance: Vec<f64>,
    /// Radiosity (exitance) per corner point.
    pub radiosity: Vec<f64>,
    /// Sweeps done.
    pub iterations: usize,
    /// Whether the tolerance was met.
    pub converged: bool,
    /// The last sweep's largest change relative to the largest radiosity.
    pub last_change: f64,
    /// Energy bookkeeping.
    pub energy: Energy,
    /// Facing pairs and blocked ones (visibility statistics).
    pub pairs: (usize, usize),
    /// Corner points whose form factors were scaled to sum to 1.
    pub clamped_rows: usize,
}

/// Direct irradiance at every corner point (exact visibility, closed form).
pub fn direct_at_points(scene: &Scene<Rational>, d: &Discretisation) -> Vec<f64> {
    let fscene: Scene<Filtered> = scene.convert();
    let light = line_light(scene);
    (0..d.len())
        .into_par_iter()
        .map(|i| {
            let patch = &d.patches[d.owner[i]];
            direct_illuminance(&fscene, &light, &d.exact[i], Some(patch.site), patch.normal).1
        })
        .collect()
}

/// Meshes the scene, builds the coupling (reporting to `progress`) and
/// solves for radiosity.
pub fn solve(
    scene: &Scene<Rational>,
    options: &Options,
    progress: &dyn Progress,
) -> Result<Solution, RadiosityError> {
    let d = Discretisation::new(scene, options, None)?;
    let c = coupling(scene, &d, progress);
    let direct = direct_at_points(scene, &d);
    let light: LineLight = line_light(scene);
    Ok(solve_with(d, &c, direct, light.power(), options))
}

/// The Gauss-Seidel solve on a given coupling and direct irradiance.
pub fn solve_with(
    d: Discretisation,
    c: &Coupling,
    direct: Vec<f64>,
    light_power: f64,
    options: &Options,
) -> Solution {
    let n = d.len();
    let rho: Vec<f64> = d
        .owner
        .iter()
        .map(|&p| d.patches[p].surface.reflectance)
        .collect();
    let emit: Vec<f64> = d
        .owner
        .iter()
        .map(|&p| d.patches[p].surface.emission)
        .collect();
    let mut m: Vec<f64> = (0..n).map(|i| emit[i] + rho[i] * direct[i]).collect();
    let mut iterations = 0;
    let mut converged = n == 0;
    let mut last_change = 0.0;
    let mut remaining = 0.0;
    while !converged && iterations < options.max_iterations {
        iterations += 1;
        let mut change: f64 = 0.0;
        let mut moved = 0.0;
        for i in 0..n {
            let row = &c.k[i * n..(i + 1) * n];
            let gathered: f64 = row.iter().zip(&m).map(|(k, mj)| k * mj).sum();
            let new = emit[i] + rho[i] * (direct[i] + gathered);
            let delta = (new - m[i]).abs();
            change = change.max(delta);
            moved += delta * d.areas[i];
            m[i] = new;
        }
        let scale = m.iter().fold(0.0f64, |a, &b| a.max(b.abs()));
        last_change = if scale > 0.0 { change / scale } else { 0.0 };
        remaining = moved;
        converged = last_change <= options.tolerance;
    }
    let irradiance: Vec<f64> = (0..n)
        .map(|i| {
            let row = &c.k[i * n..(i + 1) * n];
            direct[i] + row.iter().zip(&m).map(|(k, mj)| k * mj).sum::<f64>()
        })
        .collect();
    let surfaces: f64 = (0..n).map(|i| emit[i] * d.areas[i]).sum();
    let direct_flux: f64 = (0..n).map(|i| direct[i] * d.areas[i]).sum();
    let absorbed: f64 = (0..n)
        .map(|i| (1.0 - rho[i]) * irradiance[i] * d.areas[i])
        .sum();
    let energy = Energy {
        light: light_power,
        surfaces,
        direct: direct_flux,
        absorbed,
        escaped: light_power + surfaces - absorbed,
        remaining,
    };
    Solution {
        discretisation: d,
        direct,
        irradiance,
        radiosity: m,
        iterations,
        converged,
        last_change,
        energy,
        pairs: (c.facing_pairs, c.blocked_pairs),
        clamped_rows: c.clamped_rows,
    }
}

/// The form factor between two patches at subface size `size`, both ways.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PatchFormFactor {
    /// F_AB.
    pub ab: f64,
    /// F_BA.
    pub ba: f64,
    /// Area of A (sum of its corner-point areas).
    pub area_a: f64,
    /// Area of B.
    pub area_b: f64,
    /// Corner points on A and on B.
    pub points: (usize, usize),
}

/// The discretisation of the patches `only` alone at subface size `size`,
/// the other options at their defaults.
fn discretise_patches(
    scene: &Scene<Rational>,
    size: f64,
    only: &[usize],
) -> Result<Discretisation, RadiosityError> {
    let options = Options {
        size,
        ..Options::default()
    };
    Discretisation::new(scene, &options, Some(only))
}

/// Computes F_AB and F_BA with exact visibility against every occluder.
pub fn patch_form_factor(
    scene: &Scene<Rational>,
    a: usize,
    b: usize,
    size: f64,
) -> Result<PatchFormFactor, RadiosityError> {
    let d = discretise_patches(scene, size, &[a, b])?;
    let c = coupling(scene, &d, &crate::progress::Silent);
    let area = |p: usize| d.range(p).map(|i| d.areas[i]).sum::<f64>();
    Ok(PatchFormFactor {
        ab: c.patch_factor(&d, 0, 1),
        ba: c.patch_factor(&d, 1, 0),
        area_a: area(0),
        area_b: area(1),
        points: (d.range(0).len(), d.range(1).len()),
    })
}

/// The form factor from a differential element at `point` (unit normal
/// `normal`) to patch `b` at subface size `size`: seed Eq. 9.1 with the
/// element as point i, summed over b's corner points,
/// `sum_j d_Aj d_Bi A_j / (pi r^4)`, with the same exact row visibility as
/// [`coupling`] against every occluder except the one `b` belongs to.
pub fn point_form_factor(
    scene: &Scene<Rational>,
    point: DVec3,
    normal: DVec3,
    b: usize,
    size: f64,
) -> Result<f64, RadiosityError> {
    let d = discretise_patches(scene, size, &[b])?;
    let fscene: Scene<Filtered> = scene.convert();
    let blockers = blockers(scene);
    let exact = exact_point(point);
    let eye = Eye {
        point,
        exact: &exact,
        normal,
        own: None,
    };
    let mut viewer = Viewer::new(&fscene, &blockers, eye);
    let (nb, own_b) = (d.patches[0].normal, own_occluder(d.patches[0].site));
    let mut total = 0.0;
    for row in &d.rows[0] {
        for (j, g, blocked) in viewer.row(&d.points, row, nb, own_b) {
            if !blocked {
                total += g * d.areas[j];
            }
        }
    }
    Ok(total)
}
