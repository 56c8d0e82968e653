//! Pictures of a scene: a shaded perspective rendering ([`render_scene`]) and
//! a false-colour illuminance map of one receiver ([`map_receiver`]).
//!
//! Both sit on the inexact picture path of [`crate::render`] (a z-buffer in
//! binary64), but every shaded sample is turned into an *exact* point of the
//! face it lies on before anything is decided about it:
//!
//! 1. the visible face's plane has a chart (a receiver's own
//!    [`Receiver::chart`](crate::Receiver), or [`Chart::new`] of an occluder
//!    face's plane); the binary64 hit point is mapped to the chart, its two
//!    chart coordinates (binary64 numbers) are taken as exact rationals and
//!    [`Chart::lift`]ed, which gives a rational point exactly on the plane,
//!    within rounding of the pixel-centre hit;
//! 2. its exact shadow function (the hidden interval of the light past each
//!    occluder, [`crate::shadow::hidden_interval`], plus the part behind the face's
//!    plane, [`crate::shadow::back_interval`]) gives the lit / penumbra / umbra class
//!    of that point, per occluder and combined, with no rounding;
//! 3. the closed-form illuminance over the visible parts
//!    ([`LineLight::illuminance`](crate::light::illuminance::LineLight::illuminance))
//!    gives `E_direct`; with interreflection, `E_reflected` is the radiosity
//!    solution's `irradiance − direct` interpolated barycentrically in the
//!    face's mesh; the radiance is
//!    `L = ρ/π · (E_direct + E_reflected) + M_emit/π`.
//!
//! Occluders whose bounding sphere is farther from the triangle
//! `(P, Q1, Q2)` than a generous rounding margin cannot hide any part of the
//! light from `P` and are skipped without the exact test (the union of the
//! segments `[P, Q(t)]` is that triangle); this changes no answer.
//!
//! So the shading class of a pixel changes exactly where the exact loops
//! say it does, for the point the pixel stands for (tests/pictures.rs checks
//! this pixel by pixel against [`crate::scene_shadows`]). docs/pictures.md
//! describes the commands, the camera defaults and the tone mapping.

use crate::io::number::nearest_f64;
use crate::kernel::constructions::Chart;
use crate::kernel::{Filtered, Point2, Point3, Rational, Scalar};
use crate::light::direct_light::{dvec, line_light, site_plane, unit_normal, visible_f64, Site};
use crate::light::illuminance::LineLight;
use crate::light::mesh::segment_distance2;
use crate::light::radiosity::{self, RadiosityError, Solution};
use crate::model::scene::{Scene, Surface};
use crate::progress::{Progress, Silent};
use crate::render::{
    draw_polyline_3d, map_image, map_svg, rasterize, Camera, Frame, Image, MapView, Polygon3,
    RenderError, ToneMap,
};
use crate::shadow::direct::PointClass;
use crate::shadow::pipeline::{
    scene_shadows, Case, Construction, PairOptions, PairShadow, ShadowError,
};
use crate::shadow::visibility::{back_interval, hidden_interval, Hidden, ShadowFunction};
use glam::DVec3;

/// Default vertical field of view of a scene camera without `fov`, degrees.
pub const DEFAULT_FOV: f64 = 45.0;
/// Default image width of a scene camera without `width`.
pub const DEFAULT_WIDTH: u32 = 640;
/// Default image height of a scene camera without `height`.
pub const DEFAULT_HEIGHT: u32 = 480;

/// Background colour of [`render_scene`] (dark blue-grey).
pub const BACKGROUND: [u8; 3] = [28, 32, 44];
/// Colour of back faces seen by the camera.
pub const BACK_FACE: [u8; 3] = [48, 48, 48];
/// Colour of the light tube.
pub const TUBE: [u8; 3] = [255, 246, 200];
/// Overlay colour of umbra loops in [`render_scene`].
pub const UMBRA_COLOUR: [u8; 3] = [230, 30, 30];
/// Overlay colour of penumbra loops in [`render_scene`].
pub const PENUMBRA_COLOUR: [u8; 3] = [255, 215, 0];
/// Umbra loop colour on illuminance maps (cyan: distinct from the ramp).
pub const MAP_UMBRA_COLOUR: [u8; 3] = [0, 190, 255];
/// Penumbra loop colour on illuminance maps (green: distinct from the ramp).
pub const MAP_PENUMBRA_COLOUR: [u8; 3] = [0, 220, 90];

/// What went wrong making a picture.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PictureError {
    /// A camera field is unusable (`field` names it as in the scene's
    /// `camera` object, or `width` / `height`).
    #[error("invalid camera field `{field}`: {reason}")]
    InvalidCamera {
        /// The field.
        field: String,
        /// Why.
        reason: String,
    },
    /// The exposure is not a positive finite number.
    #[error("exposure must be a positive finite number, got {0}")]
    BadExposure(f64),
    /// No receiver has this name.
    #[error("no receiver named {name:?}; known receivers: {}", known.join(", "))]
    UnknownReceiver {
        /// The name asked for.
        name: String,
        /// The scene's receiver names.
        known: Vec<String>,
    },
    /// A receiver index out of range.
    #[error("receiver index {index} out of range (the scene has {count})")]
    NoReceiver {
        /// The index asked for.
        index: usize,
        /// The number of receivers.
        count: usize,
    },
    /// The map view could not be set up (size too small, degenerate polygon).
    #[error("{0}")]
    Render(#[from] RenderError),
    /// The interreflection solve failed (bad subface size, too many points).
    #[error("interreflection: {0}")]
    Radiosity(#[from] RadiosityError),
    /// The exact loops could not be computed (never expected).
    #[error("shadow loops: {0}")]
    Shadow(#[from] ShadowError),
    /// The combined regions could not be computed (a configuration the
    /// regions do not handle, docs/regions.md).
    #[error("regions: {0}")]
    Regions(#[from] crate::regions::RegionsError),
}

impl PictureError {
    /// True for errors caused by the request (exit code 2 of the CLI), false
    /// for internal failures (exit code 3).
    pub fn is_input(&self) -> bool {
        match self {
            PictureError::InvalidCamera { .. }
            | PictureError::BadExposure(_)
            | PictureError::UnknownReceiver { .. }
            | PictureError::NoReceiver { .. } => true,
            PictureError::Render(e) => !matches!(e, RenderError::DegeneratePolygon(_)),
            PictureError::Radiosity(e) => !matches!(e, RadiosityError::Mesh { .. }),
            PictureError::Shadow(_) | PictureError::Regions(_) => false,
        }
    }
}

/// What [`render_scene`] draws over the picture.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Overlay {
    /// Nothing.
    None,
    /// Each pair's umbra (red) and penumbra (yellow) loop.
    Loops,
    /// The combined regions of all occluders on each receiver
    /// ([`crate::regions`]): the umbra's boundary red, the penumbra's
    /// yellow ([`super::regions`]).
    Regions,
}

/// What [`render_scene`] is asked for.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderOptions {
    /// The camera (its size is the image size).
    pub camera: Camera,
    /// What to draw over the picture.
    pub overlay: Overlay,
    /// Add interreflection from a radiosity solve with this subface size.
    pub interreflection: Option<f64>,
    /// Tone-mapping exposure; `None` picks it from the radiances
    /// ([`ToneMap::auto`]).
    pub exposure: Option<f64>,
}

/// What one shaded pixel stands for.
#[derive(Debug, Clone, PartialEq)]
pub struct PixelInfo {
    /// The face seen.
    pub site: Site,
    /// The exact point of the face the pixel stands for (on its plane).
    pub point: Point3<Rational>,
    /// Combined class (every occluder and the face's own back side).
    pub class: PointClass,
    /// Class per occluder, in scene order (the face's own occluder: lit).
    pub per_occluder: Vec<PointClass>,
    /// Direct illuminance (closed form over the exactly visible parts).
    pub direct: f64,
    /// Interpolated reflected illuminance (0 without interreflection).
    pub reflected: f64,
    /// Radiance `ρ/π (direct + reflected) + emission/π`.
    pub radiance: f64,
}

/// Pixel counts of a rendering.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ClassCounts {
    /// Front-facing pixels seeing the whole light.
    pub lit: usize,
    /// Front-facing pixels seeing part of the light.
    pub penumbra: usize,
    /// Front-facing pixels seeing none of the light.
    pub umbra: usize,
    /// Pixels showing a back face.
    pub back: usize,
    /// Pixels showing nothing.
    pub background: usize,
}

/// The result of [`render_scene`].
#[derive(Debug, Clone)]
pub struct Rendered {
    /// The picture.
    pub image: Image,
    /// The z-buffer it was shaded from (polygon ids: see [`scene_polygons`]).
    pub frame: Frame,
    /// Per pixel (row-major): what a front-facing hit stands for; `None` for
    /// background and back faces.
    pub pixels: Vec<Option<PixelInfo>>,
    /// The tone map used.
    pub tone: ToneMap,
}

impl Rendered {
    /// Pixels per class.
    pub fn counts(&self) -> ClassCounts {
        let mut c = ClassCounts::default();
        for (hit, px) in self.frame.hits.iter().zip(&self.pixels) {
            match (hit, px) {
                (None, _) => c.background += 1,
                (Some(_), None) => c.back += 1,
                (Some(_), Some(p)) => match p.class {
                    PointClass::Lit => c.lit += 1,
                    PointClass::Penumbra => c.penumbra += 1,
                    PointClass::Umbra => c.umbra += 1,
                },
            }
        }
        c
    }
}

/// The camera of a scene: its `camera` field when present (defaults: up
/// `(0, 0, 1)`, fov [`DEFAULT_FOV`], [`DEFAULT_WIDTH`] × [`DEFAULT_HEIGHT`]),
/// otherwise [`Camera::framing`] of every vertex and both light end points.
/// `width` / `height` override the image size. The result is not validated
/// ([`render_scene`] does that).
pub fn default_camera(scene: &Scene<Rational>, width: Option<u32>, height: Option<u32>) -> Camera {
    let v =
        |p: &[Rational; 3]| DVec3::new(nearest_f64(&p[0]), nearest_f64(&p[1]), nearest_f64(&p[2]));
    match &scene.optics.camera {
        Some(c) => Camera {
            eye: v(&c.eye),
            target: v(&c.target),
            up: c.up.as_ref().map(v).unwrap_or(DVec3::Z),
            fov_y_degrees: c.fov.as_ref().map(nearest_f64).unwrap_or(DEFAULT_FOV),
            width: width.or(c.width).unwrap_or(DEFAULT_WIDTH),
            height: height.or(c.height).unwrap_or(DEFAULT_HEIGHT),
        },
        None => {
            let mut pts: Vec<DVec3> = vec![dvec(&scene.light.q1), dvec(&scene.light.q2)];
            for r in &scene.receivers {
                pts.extend(r.vertices.iter().map(dvec));
            }
            for o in &scene.occluders {
                pts.extend(o.polyhedron.vertices().iter().map(dvec));
            }
            Camera::framing(
                &pts,
                width.unwrap_or(DEFAULT_WIDTH),
                height.unwrap_or(DEFAULT_HEIGHT),
            )
        }
    }
}

/// The polygons of the scene for [`rasterize`]: every receiver, then every
/// face of every occluder, with ids `0, 1, ...` in that order (the order of
/// [`radiosity::patches`]).
pub fn scene_polygons(scene: &Scene<Rational>) -> Vec<Polygon3> {
    let mut out = Vec::new();
    for r in &scene.receivers {
        out.push(Polygon3 {
            vertices: r.vertices.iter().map(dvec).collect(),
            id: out.len(),
        });
    }
    for o in &scene.occluders {
        let verts = o.polyhedron.vertices();
        for f in o.polyhedron.faces() {
            out.push(Polygon3 {
                vertices: f.vertices.iter().map(|&i| dvec(&verts[i])).collect(),
                id: out.len(),
            });
        }
    }
    out
}

/// The index of the receiver called `name`.
pub fn find_receiver<N>(scene: &Scene<N>, name: &str) -> Result<usize, PictureError> {
    scene
        .receivers
        .iter()
        .position(|r| r.name == name)
        .ok_or_else(|| PictureError::UnknownReceiver {
            name: name.to_string(),
            known: scene.receivers.iter().map(|r| r.name.clone()).collect(),
        })
}

/// One face of the scene as the shader sees it.
struct FaceInfo {
    site: Site,
    chart: Chart<Rational>,
    normal: DVec3,
    surface: Surface,
}

/// A conservative bounding sphere of an occluder.
struct Sphere {
    centre: DVec3,
    radius: f64,
}

/// Everything per-scene the per-point evaluation needs.
struct Shader<'a> {
    scene: &'a Scene<Rational>,
    fscene: Scene<Filtered>,
    light: LineLight,
    q1: DVec3,
    q2: DVec3,
    faces: Vec<FaceInfo>,
    spheres: Vec<Sphere>,
    solution: Option<Solution>,
}

/// Distance from `c` to the closed triangle `(a, b, q)` (degenerate ones
/// included), in binary64.
fn triangle_distance(c: DVec3, a: DVec3, b: DVec3, q: DVec3) -> f64 {
    let mut d2 = segment_distance2(c, a, b)
        .min(segment_distance2(c, b, q))
        .min(segment_distance2(c, q, a));
    let n = (b - a).cross(q - a);
    let nl = n.length();
    if nl > 0.0 && nl.is_finite() {
        let n = n / nl;
        let h = (c - a).dot(n);
        let pc = c - n * h;
        let inside = [(a, b), (b, q), (q, a)]
            .iter()
            .all(|&(u, v)| n.cross(v - u).dot(pc - u) >= 0.0);
        if inside {
            d2 = d2.min(h * h);
        }
    }
    d2.sqrt()
}

impl<'a> Shader<'a> {
    fn new(scene: &'a Scene<Rational>, interreflection: Option<f64>) -> Result<Self, PictureError> {
        let mut faces = Vec::new();
        for (r, rec) in scene.receivers.iter().enumerate() {
            faces.push(FaceInfo {
                site: Site::Receiver(r),
                chart: rec.chart.clone(),
                normal: unit_normal(rec.chart.plane()),
                surface: scene.optics.receiver(r),
            });
        }
        for (o, occ) in scene.occluders.iter().enumerate() {
            for (f, face) in occ.polyhedron.faces().iter().enumerate() {
                // A validated face has a non-zero normal.
                let chart = Chart::new(face.plane().clone()).ok_or_else(|| {
                    PictureError::Render(RenderError::DegeneratePolygon(format!(
                        "occluder {} face {f} has a zero normal",
                        occ.name
                    )))
                })?;
                faces.push(FaceInfo {
                    site: Site::OccluderFace {
                        occluder: o,
                        face: f,
                    },
                    chart,
                    normal: unit_normal(face.plane()),
                    surface: scene.optics.occluder_face(o, f),
                });
            }
        }
        let spheres = scene
            .occluders
            .iter()
            .map(|o| {
                let vs: Vec<DVec3> = o.polyhedron.vertices().iter().map(dvec).collect();
                let (lo, hi) = super::bounds(&vs, DVec3::splat, DVec3::min, DVec3::max);
                let centre = (lo + hi) * 0.5;
                let radius = vs
                    .iter()
                    .map(|v| (*v - centre).length())
                    .fold(0.0, f64::max);
                Sphere { centre, radius }
            })
            .collect();
        let solution = match interreflection {
            Some(size) => Some(radiosity::solve(
                scene,
                &radiosity::Options {
                    size,
                    ..Default::default()
                },
                &Silent,
            )?),
            None => None,
        };
        Ok(Shader {
            scene,
            fscene: scene.convert(),
            light: line_light(scene),
            q1: dvec(&scene.light.q1),
            q2: dvec(&scene.light.q2),
            faces,
            spheres,
            solution,
        })
    }

    /// The exact point of face `id` standing for the binary64 point `p`.
    fn exact_point(&self, id: usize, p: DVec3) -> Point3<Rational> {
        let r = |x: f64| Rational::from_float(x).unwrap_or_default();
        let chart = &self.faces[id].chart;
        let c = chart.to_chart(&Point3::new(r(p.x), r(p.y), r(p.z)));
        // The chart coordinates are coordinates of p: binary64 already.
        chart.lift(&Point2::new(c.x, c.y))
    }

    /// Whether occluder `k` certainly hides nothing of the light from `p`.
    fn surely_clear(&self, k: usize, p: DVec3) -> bool {
        let s = &self.spheres[k];
        let d = triangle_distance(s.centre, p, self.q1, self.q2);
        let scale = s.centre.abs().max_element()
            + s.radius
            + p.abs().max_element()
            + self.q1.abs().max_element()
            + self.q2.abs().max_element();
        d.is_finite() && d > s.radius + 1e-7 * scale
    }

    /// The exact shadow function of the exact point `p` on face `id`.
    fn shadow_function(
        &self,
        id: usize,
        p: &Point3<Rational>,
        pf: DVec3,
    ) -> ShadowFunction<Filtered> {
        let site = self.faces[id].site;
        let own = match site {
            Site::OccluderFace { occluder, .. } => Some(occluder),
            Site::Receiver(_) => None,
        };
        let fp = Point3::new(
            Filtered::from_rational(&p.x),
            Filtered::from_rational(&p.y),
            Filtered::from_rational(&p.z),
        );
        let (q1, q2) = (&self.fscene.light.q1, &self.fscene.light.q2);
        let mut hidden: Vec<Hidden<Filtered>> = self
            .fscene
            .occluders
            .iter()
            .enumerate()
            .map(|(k, o)| {
                if Some(k) == own || self.surely_clear(k, pf) {
                    Hidden::Nothing
                } else {
                    hidden_interval(&o.polyhedron, &fp, q1, q2)
                }
            })
            .collect();
        hidden.push(
            back_interval(&site_plane(&self.fscene, site), q1, q2).unwrap_or(Hidden::Nothing),
        );
        ShadowFunction::from_hidden(hidden)
    }

    /// Reflected irradiance at `p` on face `id`, interpolated in its mesh.
    fn reflected(&self, id: usize, p: DVec3) -> f64 {
        let Some(sol) = &self.solution else {
            return 0.0;
        };
        let d = &sol.discretisation;
        let Some((tri, bary)) = d.meshes.get(id).and_then(|m| m.locate(p)) else {
            return 0.0;
        };
        let base = d.offsets[id];
        let e: f64 = (0..3)
            .map(|k| {
                let g = base + tri[k];
                bary[k] * (sol.irradiance[g] - sol.direct[g])
            })
            .sum();
        e.max(0.0)
    }

    /// Everything about the point of face `id` under the binary64 point `p`.
    fn evaluate(&self, id: usize, p: DVec3) -> PixelInfo {
        let point = self.exact_point(id, p);
        let pf = DVec3::from(point.to_f64());
        let sf = self.shadow_function(id, &point, pf);
        let per_occluder = sf.per_occluder[..self.scene.occluders.len()]
            .iter()
            .map(Hidden::class)
            .collect();
        let face = &self.faces[id];
        let direct = self.light.illuminance(pf, face.normal, &visible_f64(&sf));
        let reflected = self.reflected(id, pf);
        let radiance = face.surface.reflectance / std::f64::consts::PI * (direct + reflected)
            + face.surface.emission / std::f64::consts::PI;
        PixelInfo {
            site: face.site,
            point,
            class: sf.class(),
            per_occluder,
            direct,
            reflected,
            radiance,
        }
    }
}

/// The JSON name of a [`Camera`] field.
fn camera_field(field: &str) -> String {
    match field {
        "fov_y_degrees" => "camera.fov".to_string(),
        "width" | "height" => field.to_string(),
        f => format!("camera.{f}"),
    }
}

/// Draws the light tube, hidden where a nearer surface covers it.
fn draw_tube(img: &mut Image, frame: &Frame, camera: &Camera, q1: DVec3, q2: DVec3) {
    let (w, h) = (img.width as f64, img.height as f64);
    let n = match (camera.project(q1), camera.project(q2)) {
        (Some(a), Some(b)) => ((a - b).length() * 2.0).min(4.0 * (w + h)),
        _ => 4.0 * (w + h),
    };
    let n = (n.ceil() as usize).clamp(1, 40_000);
    for k in 0..=n {
        let t = k as f64 / n as f64;
        let q = q1 + (q2 - q1) * t;
        let Some(px) = camera.project(q) else {
            continue;
        };
        let dist = (q - camera.eye).length();
        for dy in -1..=1_i64 {
            for dx in -1..=1_i64 {
                let (x, y) = (px.x.floor() as i64 + dx, px.y.floor() as i64 + dy);
                if x < 0 || y < 0 || x as f64 >= w || y as f64 >= h {
                    continue;
                }
                let hidden = frame
                    .get(x as u32, y as u32)
                    .is_some_and(|hit| hit.depth < dist * (1.0 - 1e-9));
                if !hidden {
                    img.set(x as u32, y as u32, TUBE);
                }
            }
        }
    }
}

/// The pairs whose loops are drawn (all but the unsupported and empty ones).
fn drawable(pairs: &[PairShadow<Rational>]) -> impl Iterator<Item = &PairShadow<Rational>> {
    pairs
        .iter()
        .filter(|p| !matches!(p.case, Case::Unsupported | Case::None | Case::FacingAway))
}

/// Renders the scene (module documentation): z-buffer, exact per-pixel
/// visibility of the light, closed-form direct illuminance, optional
/// interreflection, tone mapping, the light tube, and with `overlay` the
/// exact loops. Deterministic: the same scene and options give the same
/// image, whatever the number of threads. Reports the stages `"rasterize"`
/// and `"shade"` to `progress`.
pub fn render_scene(
    scene: &Scene<Rational>,
    options: &RenderOptions,
    progress: &dyn Progress,
) -> Result<Rendered, PictureError> {
    let camera = options.camera;
    camera.validate().map_err(|e| match e {
        RenderError::InvalidCamera { field, reason } => PictureError::InvalidCamera {
            field: camera_field(field),
            reason,
        },
        other => PictureError::Render(other),
    })?;
    if let Some(e) = options.exposure {
        if !(e.is_finite() && e > 0.0) {
            return Err(PictureError::BadExposure(e));
        }
    }
    let shader = Shader::new(scene, options.interreflection)?;
    let frame = rasterize(&camera, &scene_polygons(scene), progress);
    let w = frame.width as usize;
    let mut pixels: Vec<Option<PixelInfo>> = vec![None; frame.hits.len()];
    crate::render::par_rows(&mut pixels, w, "shade", progress, |y, row| {
        for (x, px) in row.iter_mut().enumerate() {
            if let Some(hit) = &frame.hits[y * w + x] {
                if hit.front {
                    *px = Some(shader.evaluate(hit.id, hit.point));
                }
            }
        }
    });
    let tone = match options.exposure {
        Some(exposure) => ToneMap {
            exposure,
            ..ToneMap::default()
        },
        None => {
            let values: Vec<f64> = pixels.iter().flatten().map(|p| p.radiance).collect();
            ToneMap::auto(&values)
        }
    };
    let mut image = Image::new(frame.width, frame.height, BACKGROUND);
    for ((out, hit), px) in image.rgb.iter_mut().zip(&frame.hits).zip(&pixels) {
        match (hit, px) {
            (None, _) => {}
            (Some(_), None) => *out = BACK_FACE,
            (Some(_), Some(p)) => {
                let g = tone.grey(p.radiance);
                *out = [g, g, g];
            }
        }
    }
    draw_tube(&mut image, &frame, &camera, shader.q1, shader.q2);
    if options.overlay == Overlay::Regions {
        let regions = crate::regions::scene_regions(scene, None)?;
        super::regions::draw_regions(&mut image, &frame, &camera, scene, &regions, |c| {
            if c == PointClass::Umbra {
                UMBRA_COLOUR
            } else {
                PENUMBRA_COLOUR
            }
        });
    }
    if options.overlay == Overlay::Loops {
        let pairs = scene_shadows(scene, PairOptions::loops(Construction::HullIntersection))?;
        for pair in drawable(&pairs) {
            for (lp, colour) in [
                (&pair.penumbra, PENUMBRA_COLOUR),
                (&pair.umbra, UMBRA_COLOUR),
            ] {
                if lp.is_empty() {
                    continue;
                }
                let pts: Vec<DVec3> = lp.iter().map(dvec).collect();
                draw_polyline_3d(
                    &mut image,
                    &frame,
                    &camera,
                    &pts,
                    true,
                    Some(pair.receiver),
                    colour,
                );
            }
        }
    }
    Ok(Rendered {
        image,
        frame,
        pixels,
        tone,
    })
}

/// The result of [`map_receiver`].
#[derive(Debug, Clone)]
pub struct IlluminanceMap {
    /// The false-colour PNG raster with the loops and the colour bar.
    pub image: Image,
    /// The SVG: the PNG as background (when a file name was given), the
    /// receiver outline and every loop as a vector polygon.
    pub svg: String,
    /// Smallest illuminance over the receiver's pixels.
    pub min: f64,
    /// Largest illuminance over the receiver's pixels.
    pub max: f64,
    /// Number of loops drawn.
    pub loops: usize,
}

/// A false-colour map of the illuminance (direct, plus the interpolated
/// reflected irradiance with `interreflection`) over receiver `receiver`,
/// seen orthographically from its lit side, in the scene's units (the light's
/// `intensity` per unit length over squared length: lux when lengths are
/// metres and the intensity is in candela per metre). Each pixel centre
/// inside the polygon is lifted to an exact point of the receiver's plane
/// and evaluated as in [`render_scene`]. The umbra (cyan) and penumbra
/// (green) loops of every pair on that receiver are drawn; the SVG references
/// `png_href` (the PNG's file name, as the caller will write it). Reports the
/// stage `"map"` to `progress`.
pub fn map_receiver(
    scene: &Scene<Rational>,
    receiver: usize,
    width: u32,
    height: u32,
    interreflection: Option<f64>,
    png_href: Option<&str>,
    progress: &dyn Progress,
) -> Result<IlluminanceMap, PictureError> {
    let Some(rec) = scene.receivers.get(receiver) else {
        return Err(PictureError::NoReceiver {
            index: receiver,
            count: scene.receivers.len(),
        });
    };
    let polygon: Vec<DVec3> = rec.vertices.iter().map(dvec).collect();
    let view = MapView::new(&polygon, width, height)?;
    let shader = Shader::new(scene, interreflection)?;
    let pairs = scene_shadows(scene, PairOptions::loops(Construction::HullIntersection))?;
    let mut loops: Vec<(Vec<DVec3>, [u8; 3])> = Vec::new();
    let mut svg_loops: Vec<(Vec<DVec3>, &str, String)> = Vec::new();
    for pair in drawable(&pairs).filter(|p| p.receiver == receiver) {
        let name = &scene.occluders[pair.occluder].name;
        for (lp, colour, css, what) in [
            (&pair.penumbra, MAP_PENUMBRA_COLOUR, "#00dc5a", "penumbra"),
            (&pair.umbra, MAP_UMBRA_COLOUR, "#00beff", "umbra"),
        ] {
            if lp.is_empty() {
                continue;
            }
            let pts: Vec<DVec3> = lp.iter().map(dvec).collect();
            loops.push((pts.clone(), colour));
            svg_loops.push((pts, css, format!("{what} of {name}")));
        }
    }
    let (image, min, max) = map_image(
        &view,
        |p| {
            let info = shader.evaluate(receiver, p);
            info.direct + info.reflected
        },
        &loops,
        progress,
    );
    let refs: Vec<(Vec<DVec3>, &str, &str)> = svg_loops
        .iter()
        .map(|(p, c, l)| (p.clone(), *c, l.as_str()))
        .collect();
    let svg = map_svg(&view, &polygon, &refs, png_href);
    Ok(IlluminanceMap {
        image,
        svg,
        min,
        max,
        loops: loops.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn triangle_distance_cases() {
        let (a, b, c) = (DVec3::ZERO, DVec3::X, DVec3::Y);
        assert!((triangle_distance(DVec3::new(0.2, 0.2, 3.0), a, b, c) - 3.0).abs() < 1e-15);
        assert!((triangle_distance(DVec3::new(2.0, 0.0, 0.0), a, b, c) - 1.0).abs() < 1e-15);
        // Degenerate triangle: a segment.
        let d = triangle_distance(DVec3::new(0.5, 1.0, 0.0), a, b, b * 2.0);
        assert!((d - 1.0).abs() < 1e-15);
    }

    #[test]
    fn default_scene_renders_with_all_classes() {
        let scene = Scene::from_json(crate::DEFAULT_SCENE).unwrap();
        let camera = default_camera(&scene, Some(80), Some(60));
        assert_eq!((camera.width, camera.height), (80, 60));
        let r = render_scene(
            &scene,
            &RenderOptions {
                camera,
                overlay: Overlay::Loops,
                interreflection: None,
                exposure: None,
            },
            &Silent,
        )
        .unwrap();
        let c = r.counts();
        assert!(c.lit > 0 && c.penumbra > 0 && c.umbra > 0, "{c:?}");
        assert_eq!(
            c.lit + c.penumbra + c.umbra + c.back + c.background,
            80 * 60
        );
        // Every exact point lies on its face's plane.
        for p in r.pixels.iter().flatten() {
            let plane = site_plane(&scene, p.site);
            assert_eq!(plane.side(&p.point), crate::kernel::Sign::Zero);
        }
    }

    #[test]
    fn bad_requests_are_input_errors() {
        let scene = Scene::from_json(crate::DEFAULT_SCENE).unwrap();
        let mut camera = default_camera(&scene, Some(20), Some(20));
        camera.up = camera.target - camera.eye;
        let opts = RenderOptions {
            camera,
            overlay: Overlay::None,
            interreflection: None,
            exposure: None,
        };
        let e = render_scene(&scene, &opts, &Silent).unwrap_err();
        assert!(e.is_input());
        assert!(e.to_string().contains("camera.up"), "{e}");
        let e = render_scene(
            &scene,
            &RenderOptions {
                camera: default_camera(&scene, Some(20), Some(20)),
                exposure: Some(-1.0),
                ..opts
            },
            &Silent,
        )
        .unwrap_err();
        assert_eq!(e, PictureError::BadExposure(-1.0));
        let e = find_receiver(&scene, "ceiling").unwrap_err();
        assert!(e.is_input() && e.to_string().contains("floor"), "{e}");
        assert!(map_receiver(&scene, 5, 200, 100, None, None, &Silent).is_err());
    }
}
