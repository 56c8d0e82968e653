//! The shadow pipeline: umbra and penumbra loops for every (receiver,
//! occluder) pair, by the seed's method (section 9.6.3).
//!
//! Per occluder (once, shared by all receivers): the silhouettes C1, C2 from
//! Q1 and Q2, the supporting pencil planes (P_L, P_R) and the bounding planes
//! of the penumbra volume. Per pair, in this order (the first matching case
//! label of the shadow format wins):
//!
//! 1. `facing-away`: no light endpoint strictly on the receiver's lit side;
//! 2. `none` without projecting: one bounding plane of the penumbra volume
//!    has the whole receiver polygon strictly outside;
//! 3. a light with one endpoint not strictly on the lit side is clipped to
//!    its part on the lit side (docs/geometry.md, section 1.5) and the
//!    volumes of the clipped light are traced on the receiver plane; the one
//!    `unsupported` pair is such a light with an occluder vertex on or behind
//!    the receiver plane (the grazing light from the plane itself is not
//!    modelled);
//! 4. `none` when the occluder lies strictly behind the receiver plane;
//!    outside the projection regime (see [`crate::shadow::projection`]), or
//!    for [`Construction::Volumes`], the shadow volumes traced on the
//!    receiver plane (`halfplanes`);
//! 5. inside the projection regime: C1', C2'; then penumbra =
//!    conv(C1' u C2') and umbra = C1' n C2'
//!    ([`Construction::HullIntersection`]) or the P_L/P_R strings
//!    ([`Construction::Strings`]); both clipped to the receiver;
//! 6. the label: `none` if the clipped penumbra is empty, `point` if
//!    Q1 = Q2, `nested` if one of C1', C2' contains the other, `separate` if
//!    their intersection has zero area, `crossing` otherwise.
//!
//! Loops are returned as canonical convex regions of the receiver chart
//! (counter-clockwise seen from the lit side) and lifted to space, starting at
//! the lexicographically smallest vertex.

use crate::kernel::{Homogeneous2, Point2, Point3, Scalar, Sign};
use crate::model::polygon::simplified_indices;
use crate::model::polygon::{region_contains, simplify_convex};
use crate::model::polyhedron::ConvexPolyhedron;
use crate::model::scene::{Light, Receiver, Scene};
use crate::shadow::clip::{intersect_traced, ClipVertex};
use crate::shadow::halfplanes::{arrangement_box, clip_all, traces, HalfPlane};
use crate::shadow::hull::hull_indices;
use crate::shadow::origins::{LoopOrigins, Origin};
use crate::shadow::projection::{project_contour, regime, ProjectedContour, Regime};
use crate::shadow::silhouette::{silhouette, Silhouette, SilhouetteError};
use crate::shadow::strings::{string_loops, StringError, StringInput};
use crate::shadow::volumes::{
    separating, shadow_volumes, tangency, Endpoint, ShadowVolumes, Tangency,
};

/// The case of a pair (shadow format, `case`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Case {
    /// The receiver's lit side faces away from the whole light.
    FacingAway,
    /// This pair cannot be computed by the projection method (see `reason`).
    Unsupported,
    /// No shadow reaches the receiver polygon.
    None,
    /// Point light (q1 == q2).
    Point,
    /// One endpoint's shadow encloses the other's.
    Nested,
    /// The endpoint shadows do not overlap (empty umbra).
    Separate,
    /// The endpoint shadows cross.
    Crossing,
}

impl Case {
    /// The label used in the shadow format.
    pub fn as_str(self) -> &'static str {
        match self {
            Case::FacingAway => "facing-away",
            Case::Unsupported => "unsupported",
            Case::None => "none",
            Case::Point => "point",
            Case::Nested => "nested",
            Case::Separate => "separate",
            Case::Crossing => "crossing",
        }
    }

    /// Parses a label of the shadow format.
    pub fn parse(s: &str) -> Option<Case> {
        [
            Case::FacingAway,
            Case::Unsupported,
            Case::None,
            Case::Point,
            Case::Nested,
            Case::Separate,
            Case::Crossing,
        ]
        .into_iter()
        .find(|c| c.as_str() == s)
    }
}

/// Which construction builds the loops from C1' and C2'.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Construction {
    /// Convex hull and convex intersection ([`crate::shadow::convex_hull`],
    /// [`crate::shadow::intersect_convex`]).
    #[default]
    HullIntersection,
    /// The seed's P_L / P_R strings ([`crate::shadow::string_loops`]).
    Strings,
    /// The shadow volumes traced on the receiver plane
    /// ([`crate::shadow::trace`], [`crate::shadow::clip_to`]); the method used
    /// outside the projection regime.
    Volumes,
}

/// What each pair computes: the construction, and whether it keeps the
/// unclipped construction ([`PairShadow::detail`]: C1', C2' and the loops
/// before clipping), which only checks and diagnostics read.
///
/// A bare [`Construction`] converts to options that keep the detail; the
/// shadow command, the bench and the other pipelines that read only the
/// clipped loops use [`PairOptions::loops`], which skips copying it into
/// the result (for the filtered kernel, about half the values of a pair).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PairOptions {
    /// The construction of the loops.
    pub construction: Construction,
    /// Whether [`PairShadow::detail`] is filled for projected pairs.
    pub detail: bool,
}

impl PairOptions {
    /// The clipped loops alone (`detail` is `None` in every pair).
    pub fn loops(construction: Construction) -> PairOptions {
        PairOptions {
            construction,
            detail: false,
        }
    }
}

impl From<Construction> for PairOptions {
    /// The loops and the detail.
    fn from(construction: Construction) -> PairOptions {
        PairOptions {
            construction,
            detail: true,
        }
    }
}

/// What went wrong inside the pipeline (never expected on a validated scene).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ShadowError {
    /// A silhouette could not be extracted.
    #[error("occluder {occluder}: silhouette from {endpoint}: {error}")]
    Silhouette {
        /// Occluder index.
        occluder: usize,
        /// "q1" or "q2".
        endpoint: &'static str,
        /// The cause.
        error: SilhouetteError,
    },
    /// A contour could not be projected although the regime allows it.
    #[error("internal error: receiver {receiver}, occluder {occluder}: the projected contour is not a convex polygon")]
    Projection {
        /// Receiver index.
        receiver: usize,
        /// Occluder index.
        occluder: usize,
    },
    /// The string construction failed.
    #[error("internal error: receiver {receiver}, occluder {occluder}: {error}")]
    Strings {
        /// Receiver index.
        receiver: usize,
        /// Occluder index.
        occluder: usize,
        /// The cause.
        error: StringError,
    },
}

impl ShadowError {
    /// The same error with `offset` added to its occluder index (for a
    /// scene whose occluders are a block of another's, numbered from 0).
    pub(crate) fn renumbered(mut self, offset: usize) -> Self {
        match &mut self {
            ShadowError::Silhouette { occluder, .. }
            | ShadowError::Projection { occluder, .. }
            | ShadowError::Strings { occluder, .. } => *occluder += offset,
        }
        self
    }
}

/// Per-occluder data shared by all receivers.
#[derive(Debug, Clone)]
pub struct OccluderView<N> {
    /// Silhouette seen from Q1.
    pub sil1: Silhouette,
    /// Silhouette seen from Q2.
    pub sil2: Silhouette,
    /// Supporting pencil planes (`None` for a point light or when the light's
    /// line meets the occluder).
    pub tangency: Option<Tangency>,
    /// The shadow volumes U(Q1), U(Q2) and the penumbra volume as half-spaces.
    pub volumes: ShadowVolumes<N>,
}

/// The unclipped loops of a pair computed by projection, in the receiver chart.
#[derive(Debug, Clone)]
pub struct PairDetail<N> {
    /// C1'.
    pub c1: ProjectedContour<N>,
    /// C2'.
    pub c2: ProjectedContour<N>,
    /// Unclipped penumbra.
    pub penumbra: Vec<Point2<N>>,
    /// Unclipped umbra.
    pub umbra: Vec<Point2<N>>,
}

/// The shadow of one occluder on one receiver.
#[derive(Debug, Clone)]
pub struct PairShadow<N> {
    /// Receiver index.
    pub receiver: usize,
    /// Occluder index.
    pub occluder: usize,
    /// The case label.
    pub case: Case,
    /// Why the pair is `unsupported` (or how `none` was decided early).
    pub reason: Option<String>,
    /// Penumbra clipped to the receiver, in the chart.
    pub penumbra_chart: Vec<Point2<N>>,
    /// Umbra clipped to the receiver, in the chart.
    pub umbra_chart: Vec<Point2<N>>,
    /// Penumbra in space, canonical order.
    pub penumbra: Vec<Point3<N>>,
    /// Umbra in space, canonical order.
    pub umbra: Vec<Point3<N>>,
    /// The unclipped construction, when the pair was projected and the
    /// options asked for it ([`PairOptions::detail`]).
    pub detail: Option<PairDetail<N>>,
}

impl<N: Scalar> PairShadow<N> {
    /// The same shadow with `f` applied to every number, in a fixed order
    /// (chart loops, the detail's contours and loops, then the space loops;
    /// points in order, coordinates in order).
    pub fn map<M: Scalar>(&self, mut f: impl FnMut(&N) -> M) -> PairShadow<M> {
        let mut f2 = |v: &[Point2<N>]| v.iter().map(|p| p.map(&mut f)).collect::<Vec<_>>();
        let penumbra_chart = f2(&self.penumbra_chart);
        let umbra_chart = f2(&self.umbra_chart);
        let detail = self.detail.as_ref().map(|d| {
            let mut contour = |c: &ProjectedContour<N>| ProjectedContour {
                points: f2(&c.points),
                sources: c.sources.clone(),
            };
            let (c1, c2) = (contour(&d.c1), contour(&d.c2));
            PairDetail {
                c1,
                c2,
                penumbra: f2(&d.penumbra),
                umbra: f2(&d.umbra),
            }
        });
        let mut f3 = |v: &[Point3<N>]| v.iter().map(|p| p.map(&mut f)).collect::<Vec<_>>();
        PairShadow {
            receiver: self.receiver,
            occluder: self.occluder,
            case: self.case,
            reason: self.reason.clone(),
            penumbra_chart,
            umbra_chart,
            penumbra: f3(&self.penumbra),
            umbra: f3(&self.umbra),
            detail,
        }
    }

    /// Whether [`PairShadow::map`] visits no number (no loop, no detail).
    pub fn has_no_numbers(&self) -> bool {
        self.penumbra_chart.is_empty()
            && self.umbra_chart.is_empty()
            && self.penumbra.is_empty()
            && self.umbra.is_empty()
            && self.detail.is_none()
    }

    /// The shadow scaled by `f` about the origin (every point of it).
    pub fn scaled(self, f: &N) -> PairShadow<N> {
        self.map(|v| v.clone() * f.clone())
    }
}

/// Computes the per-occluder data.
pub fn occluder_view<N: Scalar>(
    index: usize,
    poly: &ConvexPolyhedron<N>,
    light: &Light<N>,
) -> Result<OccluderView<N>, ShadowError> {
    let (sil1, sil2) = silhouettes(index, poly, light)?;
    let tangency = tangency(poly, &light.q1, &light.q2);
    let volumes = shadow_volumes(poly, &light.q1, &light.q2, &sil1, &sil2, tangency.as_ref());
    Ok(OccluderView {
        sil1,
        sil2,
        tangency,
        volumes,
    })
}

/// The silhouettes of occluder `index` seen from Q1 and from Q2.
fn silhouettes<N: Scalar>(
    index: usize,
    poly: &ConvexPolyhedron<N>,
    light: &Light<N>,
) -> Result<(Silhouette, Silhouette), ShadowError> {
    let sil = |q: &Point3<N>, endpoint: &'static str| {
        silhouette(poly, q).map_err(|error| ShadowError::Silhouette {
            occluder: index,
            endpoint,
            error,
        })
    };
    Ok((sil(&light.q1, "q1")?, sil(&light.q2, "q2")?))
}

fn empty_pair<N>(
    receiver: usize,
    occluder: usize,
    case: Case,
    reason: Option<String>,
) -> PairShadow<N> {
    PairShadow {
        receiver,
        occluder,
        case,
        reason,
        penumbra_chart: vec![],
        umbra_chart: vec![],
        penumbra: vec![],
        umbra: vec![],
        detail: None,
    }
}

/// Lifts a chart region to space and rotates it to start at its
/// lexicographically smallest vertex.
pub fn lift_canonical<N: Scalar>(rec: &Receiver<N>, region: &[Point2<N>]) -> Vec<Point3<N>> {
    let mut pts: Vec<Point3<N>> = region.iter().map(|p| rec.chart.lift(p)).collect();
    if let Some(k) = (0..pts.len()).min_by(|&a, &b| pts[a].lex_cmp(&pts[b])) {
        pts.rotate_left(k);
    }
    pts
}

/// The shadow of occluder `oi` on receiver `ri`.
pub fn pair_shadow<N: Scalar>(
    scene: &Scene<N>,
    ri: usize,
    oi: usize,
    view: &OccluderView<N>,
    options: impl Into<PairOptions>,
) -> Result<PairShadow<N>, ShadowError> {
    pair_shadow_traced(scene, ri, oi, view, options.into(), false).map(|(p, _)| p)
}

/// [`pair_shadow`], and with `trace`, where the vertices of its clipped
/// loops come from when the pair took the common path (the projection
/// regime, both light ends lit, [`Construction::HullIntersection`], no
/// detail; `None` otherwise): `crate::shadow::origins`.
pub(crate) fn pair_shadow_traced<N: Scalar>(
    scene: &Scene<N>,
    ri: usize,
    oi: usize,
    view: &OccluderView<N>,
    options: PairOptions,
    trace: bool,
) -> Result<(PairShadow<N>, Option<LoopOrigins>), ShadowError> {
    let untraced = |p: PairShadow<N>| (p, None);
    let rec = &scene.receivers[ri];
    let poly = &scene.occluders[oi].polyhedron;
    let (q1, q2) = (&scene.light.q1, &scene.light.q2);
    let plane = rec.chart.plane();
    let (h1, h2) = (plane.eval(q1), plane.eval(q2));
    let lit = |h: &N| h.sign() == Sign::Positive;
    if !lit(&h1) && !lit(&h2) {
        return Ok(untraced(empty_pair(ri, oi, Case::FacingAway, None)));
    }
    if let Some(bp) = separating(&view.volumes.penumbra, &rec.vertices) {
        let reason = format!(
            "the receiver lies outside the penumbra volume plane {:?}",
            bp.source
        );
        return Ok(untraced(empty_pair(ri, oi, Case::None, Some(reason))));
    }
    if !lit(&h1) || !lit(&h2) {
        return clipped_light_pair(scene, ri, oi, &h1, &h2).map(untraced);
    }
    match regime(&rec.chart, poly, q1, q2) {
        Regime::Behind => {
            let reason = "the occluder lies strictly behind the receiver plane".to_string();
            Ok(untraced(empty_pair(ri, oi, Case::None, Some(reason))))
        }
        Regime::Outside(_) => Ok(untraced(volume_pair(rec, ri, oi, &view.volumes, q1 == q2))),
        Regime::Projection if options.construction == Construction::Volumes => {
            Ok(untraced(volume_pair(rec, ri, oi, &view.volumes, q1 == q2)))
        }
        Regime::Projection => projection_pair(scene, ri, oi, view, options, &h1, &h2, trace),
    }
}

/// [`pair_shadow`] with its own occluder view, for the recomputation of a
/// pair whose certified first pass found it inside the penumbra volume and
/// took the same branches (`crate::shadow::two_pass`): on the common path
/// (both light endpoints lit, the projection regime, the default
/// construction) the loops need only the silhouettes, so the tangency and
/// the shadow volumes (most of the view's work) are not computed and the
/// test against the penumbra volume, already decided, is not asked again.
/// Every other path computes the whole view and runs [`pair_shadow`].
/// Either way the result is [`pair_shadow`]'s, value for value.
///
/// `known`, when given, is the pair of silhouettes (seen from Q1 and Q2)
/// that the certified first pass found: combinatorial, so the exact ones,
/// and not decided again.
pub(crate) fn pair_shadow_recomputed<N: Scalar>(
    scene: &Scene<N>,
    ri: usize,
    oi: usize,
    options: PairOptions,
    known: Option<(Silhouette, Silhouette)>,
) -> Result<PairShadow<N>, ShadowError> {
    let rec = &scene.receivers[ri];
    let poly = &scene.occluders[oi].polyhedron;
    let light = &scene.light;
    let whole =
        || occluder_view(oi, poly, light).and_then(|v| pair_shadow(scene, ri, oi, &v, options));
    if options.construction != Construction::HullIntersection {
        return whole();
    }
    let plane = rec.chart.plane();
    let (h1, h2) = (plane.eval(&light.q1), plane.eval(&light.q2));
    let lit = |h: &N| h.sign() == Sign::Positive;
    if !lit(&h1)
        || !lit(&h2)
        || regime(&rec.chart, poly, &light.q1, &light.q2) != Regime::Projection
    {
        return whole();
    }
    let (sil1, sil2) = match known {
        Some(sils) => sils,
        None => silhouettes(oi, poly, light)?,
    };
    let view = OccluderView {
        sil1,
        sil2,
        // (read by the strings construction and the volume paths only)
        tangency: None,
        volumes: ShadowVolumes {
            u1: Vec::new(),
            u2: Vec::new(),
            penumbra: Vec::new(),
        },
    };
    projection_pair(scene, ri, oi, &view, options, &h1, &h2, false).map(|(p, _)| p)
}

/// A pair whose light segment reaches the receiver plane: the light is
/// clipped to its closed part on the lit side (docs/geometry.md, section 1).
fn clipped_light_pair<N: Scalar>(
    scene: &Scene<N>,
    ri: usize,
    oi: usize,
    h1: &N,
    h2: &N,
) -> Result<PairShadow<N>, ShadowError> {
    let rec = &scene.receivers[ri];
    let poly = &scene.occluders[oi].polyhedron;
    let plane = rec.chart.plane();
    let reaches = poly
        .vertices()
        .iter()
        .any(|v| plane.side(v) != Sign::Positive);
    if reaches {
        let reason = "the light reaches the receiver plane and an occluder vertex lies on or behind it: the grazing \
                      light from the plane itself is not modelled"
            .to_string();
        return Ok(empty_pair(ri, oi, Case::Unsupported, Some(reason)));
    }
    let (q1, q2) = (&scene.light.q1, &scene.light.q2);
    // Q* = the light's point on the plane: Q1 + t (Q2 - Q1), t = h1 / (h1 - h2).
    let t = h1.clone() / (h1.clone() - h2.clone());
    let qs = q1.add(&q2.sub(q1).scale(&t));
    let light = if h1.sign() == Sign::Positive {
        Light {
            q1: q1.clone(),
            q2: qs,
        }
    } else {
        Light {
            q1: qs,
            q2: q2.clone(),
        }
    };
    let view = occluder_view(oi, poly, &light)?;
    let point = light.q1 == light.q2;
    Ok(volume_pair(rec, ri, oi, &view.volumes, point))
}

/// Loops by tracing the shadow volumes on the receiver plane (any
/// configuration), with the case labels decided on the whole plane.
fn volume_pair<N: Scalar>(
    rec: &Receiver<N>,
    ri: usize,
    oi: usize,
    vols: &ShadowVolumes<N>,
    point_light: bool,
) -> PairShadow<N> {
    let chart = &rec.chart;
    let pen_hp = traces(&vols.penumbra, chart);
    let u1_hp = traces(&vols.u1, chart);
    let u2_hp = traces(&vols.u2, chart);
    let umb_hp: Option<Vec<HalfPlane<N>>> = match (&u1_hp, &u2_hp) {
        (Some(a), Some(b)) => Some(a.iter().chain(b.iter()).cloned().collect()),
        _ => None,
    };
    let pen = clip_all(&rec.polygon, pen_hp.as_deref());
    let umb = clip_all(&rec.polygon, umb_hp.as_deref());
    let case = pair_case(pen.is_empty(), point_light, || {
        let mut lines: Vec<&HalfPlane<N>> = Vec::new();
        for hp in u1_hp.iter().chain(u2_hp.iter()) {
            lines.extend(hp.iter());
        }
        let bx = arrangement_box(&lines, &rec.polygon);
        let a = clip_all(&bx, u1_hp.as_deref());
        let c = clip_all(&bx, u2_hp.as_deref());
        let both = clip_all(&a, u2_hp.as_deref());
        (
            region_contains(&a, &c) || region_contains(&c, &a),
            both.len() >= 3,
        )
    });
    loops_pair(rec, ri, oi, case, pen, umb)
}

/// The case of a pair: `None` when its clipped penumbra is empty, `Point`
/// under a point light, otherwise from `regions`, which tells whether the
/// shadow regions of the light's two ends are nested and whether they
/// overlap (their intersection has an interior).
fn pair_case(
    penumbra_empty: bool,
    point_light: bool,
    regions: impl FnOnce() -> (bool, bool),
) -> Case {
    if penumbra_empty {
        return Case::None;
    }
    if point_light {
        return Case::Point;
    }
    match regions() {
        (true, _) => Case::Nested,
        (false, false) => Case::Separate,
        (false, true) => Case::Crossing,
    }
}

/// A pair with its clipped chart loops (dropped when the case is `None`)
/// lifted to space, without the unclipped detail.
pub(crate) fn loops_pair<N: Scalar>(
    rec: &Receiver<N>,
    ri: usize,
    oi: usize,
    case: Case,
    pen: Vec<Point2<N>>,
    umb: Vec<Point2<N>>,
) -> PairShadow<N> {
    let (pen, umb) = if case == Case::None {
        (vec![], vec![])
    } else {
        (pen, umb)
    };
    PairShadow {
        receiver: ri,
        occluder: oi,
        case,
        reason: None,
        penumbra: lift_canonical(rec, &pen),
        umbra: lift_canonical(rec, &umb),
        penumbra_chart: pen,
        umbra_chart: umb,
        detail: None,
    }
}

/// Loops by the seed's projection method (inside the projection regime);
/// with `trace`, and on the hull-and-intersection construction without the
/// detail, also where each vertex of the clipped loops comes from.
#[allow(clippy::too_many_arguments)]
fn projection_pair<N: Scalar>(
    scene: &Scene<N>,
    ri: usize,
    oi: usize,
    view: &OccluderView<N>,
    options: PairOptions,
    h1: &N,
    h2: &N,
    trace: bool,
) -> Result<(PairShadow<N>, Option<LoopOrigins>), ShadowError> {
    let construction = options.construction;
    let rec = &scene.receivers[ri];
    let poly = &scene.occluders[oi].polyhedron;
    let (q1, q2) = (&scene.light.q1, &scene.light.q2);
    let proj_err = || ShadowError::Projection {
        receiver: ri,
        occluder: oi,
    };
    let c1 = project_contour(&rec.chart, poly, &view.sil1, q1).ok_or_else(proj_err)?;
    let c2 = project_contour(&rec.chart, poly, &view.sil2, q2).ok_or_else(proj_err)?;
    let point_light = q1 == q2;
    let hull_path = !point_light && construction == Construction::HullIntersection;
    // (the hull's and the intersection's vertices by where they come from:
    // hull indices into C1' then C2'; C1' as the intersection's subject)
    let mut traced: Option<(Vec<usize>, Vec<usize>, Vec<ClipVertex>)> = None;
    let (pen, umb) = if point_light {
        (c1.points.clone(), c1.points.clone())
    } else if construction == Construction::Strings {
        let (o, nearer) = pencil_centre(rec, q1, q2, h1, h2);
        let input = StringInput {
            c1: &c1,
            c2: &c2,
            tangency: view.tangency.as_ref(),
            o,
            nearer,
        };
        string_loops(&input).map_err(|error| ShadowError::Strings {
            receiver: ri,
            occluder: oi,
            error,
        })?
    } else {
        let mut all = c1.points.clone();
        all.extend(c2.points.iter().cloned());
        let hull = hull_indices(&all);
        let pen = hull.iter().map(|&i| all[i].clone()).collect();
        let subject = simplified_indices(&c1.points);
        let base: Vec<Point2<N>> = subject.iter().map(|&i| c1.points[i].clone()).collect();
        let (umb, umb_from) = intersect_traced(&base, &c2.points);
        traced = Some((hull, subject, umb_from));
        (pen, umb)
    };
    // The loops in canonical shape: the hull and the intersection have it
    // already; the other constructions' loops are simplified (once).
    let umb_len = umb.len();
    let (pen, umb) = if hull_path {
        (pen, umb)
    } else {
        (simplify_convex(&pen), simplify_convex(&umb))
    };
    let (pen_clip, pen_from) = intersect_traced(&pen, &rec.polygon);
    let (umb_clip, umb_from) = intersect_traced(&umb, &rec.polygon);
    let origins = match traced {
        Some((hull, subject, umb_from0)) if trace && !options.detail => {
            // nodes: C1' (0..n1), C2' (n1..n1 + n2), the receiver's corners
            let (n1, n2, m) = (c1.points.len(), c2.points.len(), rec.polygon.len());
            let images = |end: u8, sources: &[usize]| -> Vec<Origin> {
                sources
                    .iter()
                    .map(|&vertex| Origin::Image { end, vertex })
                    .collect()
            };
            let mut nodes = images(0, &c1.sources);
            nodes.extend(images(1, &c2.sources));
            nodes.extend((0..m).map(Origin::Receiver));
            let mut o = LoopOrigins::starting_with(nodes);
            let umb_o = o.through_clip(&umb_from0, &subject, n2, |i| n1 + i);
            let receiver = |i: usize| n1 + n2 + i;
            o.penumbra = o.through_clip(&pen_from, &hull, m, receiver);
            o.umbra = o.through_clip(&umb_from, &umb_o, m, receiver);
            Some(o)
        }
        _ => None,
    };
    let case = pair_case(pen_clip.is_empty(), point_light, || {
        (
            region_contains(&c1.points, &c2.points) || region_contains(&c2.points, &c1.points),
            umb_len >= 3,
        )
    });
    let mut pair = loops_pair(rec, ri, oi, case, pen_clip, umb_clip);
    pair.detail = options.detail.then_some(PairDetail {
        c1,
        c2,
        penumbra: pen,
        umbra: umb,
    });
    Ok((pair, origins))
}

/// O, where the light's line meets the receiver plane, in homogeneous chart
/// coordinates (weight 0: at infinity in the direction Q2 - Q1), and the
/// endpoint nearer to it (docs/geometry.md, section 3).
pub fn pencil_centre<N: Scalar>(
    rec: &Receiver<N>,
    q1: &Point3<N>,
    q2: &Point3<N>,
    h1: &N,
    h2: &N,
) -> (Homogeneous2<N>, Endpoint) {
    let w = h2.clone() - h1.clone();
    let (v, w, nearer) = match w.sign() {
        Sign::Zero => (q2.sub(q1), w, Endpoint::Q2),
        s => {
            // O = (h2 Q1 - h1 Q2) / (h2 - h1)
            let mut v = q1.scale(h2).sub(&q2.scale(h1));
            let mut w = w;
            if s == Sign::Negative {
                v = v.scale(&-N::one());
                w = -w;
            }
            let nearer = if h1.cmp_to(h2) == std::cmp::Ordering::Less {
                Endpoint::Q1
            } else {
                Endpoint::Q2
            };
            (v, w, nearer)
        }
    };
    let c = rec.chart.to_chart(&v);
    (Homogeneous2 { x: c.x, y: c.y, w }, nearer)
}

/// All pairs of a scene, receivers in scene order, occluders in scene order.
///
/// A kernel that asks for it ([`Scalar::UNIT_SCALE`]: the filtered kernel)
/// computes on [`Scene::unit_scaled`] and scales the results back, which
/// gives identical shadows.
pub fn scene_shadows<N: Scalar>(
    scene: &Scene<N>,
    options: impl Into<PairOptions>,
) -> Result<Vec<PairShadow<N>>, ShadowError> {
    crate::shadow::two_pass::collected(|sink| scene_shadows_each(scene, options, usize::MAX, sink))
}

/// The pairs of [`scene_shadows`], in the same order, handed to `sink` in
/// consecutive chunks of at most `chunk` pairs: a caller that writes each
/// chunk and drops it (the `shadow` command) holds one chunk of pairs at a
/// time, however many pairs the scene has. Each chunk is computed in
/// parallel. Stops at the first error in pair order (a shadow error or the
/// sink's own), after handing over the chunks before it.
pub fn scene_shadows_each<N: Scalar, E: From<ShadowError>>(
    scene: &Scene<N>,
    options: impl Into<PairOptions>,
    chunk: usize,
    sink: impl FnMut(Vec<PairShadow<N>>) -> Result<(), E>,
) -> Result<(), E> {
    scene_shadows_mapped(scene, options, chunk, |p| p, sink)
}

/// [`scene_shadows_each`] with each pair turned into `map(pair)` on the
/// thread that computed it, as soon as it is computed (the `shadow`
/// command makes each pair's text there): the sink receives the mapped
/// chunks, in pair order.
pub fn scene_shadows_mapped<N: Scalar, T: Send, E: From<ShadowError>>(
    scene: &Scene<N>,
    options: impl Into<PairOptions>,
    chunk: usize,
    map: impl Fn(PairShadow<N>) -> T + Sync,
    sink: impl FnMut(Vec<T>) -> Result<(), E>,
) -> Result<(), E> {
    use crate::shadow::two_pass::scene_pairs_mapped;
    let options = options.into();
    if N::UNIT_SCALE {
        if let Some((unit, back)) = scene.unit_scaled() {
            let map = |p: PairShadow<N>| map(p.scaled(&back));
            return scene_pairs_mapped(&unit, options, true, chunk, map, sink);
        }
    }
    scene_pairs_mapped(scene, options, true, chunk, map, sink)
}

/// Runs `pairs` on the scene, or, for a kernel with [`Scalar::UNIT_SCALE`],
/// on [`Scene::unit_scaled`] with the results scaled back (identical
/// shadows, see there).
pub fn at_kernel_scale<N: Scalar, E>(
    scene: &Scene<N>,
    pairs: impl Fn(&Scene<N>) -> Result<Vec<PairShadow<N>>, E>,
) -> Result<Vec<PairShadow<N>>, E> {
    if N::UNIT_SCALE {
        if let Some((unit, back)) = scene.unit_scaled() {
            let out = pairs(&unit)?;
            return Ok(out.into_iter().map(|p| p.scaled(&back)).collect());
        }
    }
    pairs(scene)
}
