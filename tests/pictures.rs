//! The pictures (`penumbra render`, `penumbra map`): pixel classes
//! against the exact loops, pixel radiance against an independent quadrature,
//! determinism, and the command line.
//!
//! * `pixel_classes_match_the_exact_loops`: every floor pixel of a small
//!   rendering whose exact point is strictly inside the floor and on no loop
//!   boundary is shaded with the class its membership in the exact umbra and
//!   penumbra loops ([`penumbra::scene_shadows`]) gives;
//! * `pixel_radiance_matches_sampled_visibility`: the radiance of chosen
//!   pixels equals `ρ/π` times the illuminance by adaptive quadrature over
//!   visible intervals found by sampling the light with exact segment tests
//!   ([`penumbra::shadow::segment_meets`]) and bisection, not by the shadow volumes;
//! * `renders_are_deterministic`: equal PNG bytes for two runs, one of them
//!   on a one-thread pool;
//! * the CLI tests run the real binary on the examples.

use glam::DVec3;
use penumbra::kernel::{orient2d, Point2, Point3, Rational, Sign};
use penumbra::light::direct_light::{dvec, line_light, Site};
use penumbra::model::contains;
use penumbra::progress::Silent;
use penumbra::render::picture::{default_camera, render_scene, Overlay, RenderOptions, Rendered};
use penumbra::render::Camera;
use penumbra::shadow::{segment_meets, PointClass};
use penumbra::{scene_shadows, Construction, Scene};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The unit cube `[0,1]^2 x [1,2]` over a floor, under a 4-long tube at
/// height 6 (penumbra and umbra both reach the floor).
const SCENE: &str = r#"{
  "light": { "q1": [0, 0, 6], "q2": [4, "0.5", 6], "intensity": 10 },
  "occluders": [
    { "name": "box", "reflectance": "0.5",
      "vertices": [[0,0,1],[1,0,1],[1,1,1],[0,1,1],[0,0,2],[1,0,2],[1,1,2],[0,1,2]],
      "faces": [[0,3,2,1],[4,5,6,7],[0,1,5,4],[1,2,6,5],[2,3,7,6],[3,0,4,7]] }
  ],
  "receivers": [
    { "name": "floor", "reflectance": "0.8",
      "vertices": [[-4,-3,0],[4,-3,0],[4,4,0],[-4,4,0]] }
  ]
}"#;

fn scene() -> Scene<Rational> {
    Scene::from_json(SCENE).unwrap()
}

fn camera(w: u32, h: u32) -> Camera {
    Camera {
        eye: DVec3::new(-2.5, 0.4, 4.0),
        target: DVec3::new(-0.2, 0.6, 0.0),
        up: DVec3::Z,
        fov_y_degrees: 45.0,
        width: w,
        height: h,
    }
}

fn render(scene: &Scene<Rational>, w: u32, h: u32) -> Rendered {
    let options = RenderOptions {
        camera: camera(w, h),
        overlay: Overlay::None,
        interreflection: None,
        exposure: None,
    };
    render_scene(scene, &options, &Silent).unwrap()
}

/// Whether `p` (in the closed convex `region`) lies on its boundary, or the
/// region is degenerate (fewer than 3 vertices) and contains `p`.
fn on_boundary(region: &[Point2<Rational>], p: &Point2<Rational>) -> bool {
    if !contains(region, p) {
        return false;
    }
    let n = region.len();
    n < 3 || (0..n).any(|i| orient2d(&region[i], &region[(i + 1) % n], p) == Sign::Zero)
}

#[test]
fn pixel_classes_match_the_exact_loops() {
    let scene = scene();
    let pairs = scene_shadows(&scene, Construction::HullIntersection).unwrap();
    assert_eq!(pairs.len(), 1);
    let pair = &pairs[0];
    let floor = &scene.receivers[0];
    let r = render(&scene, 96, 72);
    let mut seen = [0usize; 3];
    let mut skipped = 0;
    for info in r.pixels.iter().flatten() {
        if info.site != Site::Receiver(0) {
            continue;
        }
        let c = floor.chart.to_chart(&info.point);
        let strictly_inside = contains(&floor.polygon, &c) && !on_boundary(&floor.polygon, &c);
        if !strictly_inside
            || on_boundary(&pair.penumbra_chart, &c)
            || on_boundary(&pair.umbra_chart, &c)
        {
            skipped += 1;
            continue;
        }
        let expected = if contains(&pair.umbra_chart, &c) {
            PointClass::Umbra
        } else if contains(&pair.penumbra_chart, &c) {
            PointClass::Penumbra
        } else {
            PointClass::Lit
        };
        assert_eq!(
            info.per_occluder[0],
            expected,
            "point {:?}",
            info.point.to_f64()
        );
        // One occluder and the whole light above the floor: combined = per occluder.
        assert_eq!(info.class, expected);
        seen[expected as usize] += 1;
    }
    eprintln!("lit/penumbra/umbra pixels {seen:?}, skipped {skipped}");
    assert!(
        seen.iter().all(|&n| n >= 20),
        "lit/penumbra/umbra pixels {seen:?}, skipped {skipped}"
    );
}

/// The visible parameter intervals of the light seen from `p`, found by
/// sampling the light with exact segment tests and bisecting every change;
/// `None` when a run of hidden or visible samples is a single sample (an
/// interval too small for the sampling to trust).
fn sampled_visible(scene: &Scene<Rational>, p: &Point3<Rational>) -> Option<Vec<(f64, f64)>> {
    let (q1, q2) = (&scene.light.q1, &scene.light.q2);
    let at = |t: f64| {
        let t = Rational::from_float(t).unwrap();
        let d = q2.sub(q1);
        q1.add(&d.scale(&t))
    };
    let hidden = |t: f64| {
        let q = at(t);
        scene
            .occluders
            .iter()
            .any(|o| segment_meets(&o.polyhedron, p, &q))
    };
    let n = 400;
    let ts: Vec<f64> = (0..=n).map(|k| k as f64 / n as f64).collect();
    let hs: Vec<bool> = ts.iter().map(|&t| hidden(t)).collect();
    // Runs of equal samples.
    let mut runs: Vec<(usize, usize)> = Vec::new();
    let mut start = 0;
    for k in 1..=n {
        if hs[k] != hs[start] {
            runs.push((start, k - 1));
            start = k;
        }
    }
    runs.push((start, n));
    if runs.len() > 1 && runs.iter().any(|(a, b)| a == b) {
        return None;
    }
    let boundary = |a: f64, b: f64| {
        // hidden(a) != hidden(b): bisect to the change.
        let ha = hidden(a);
        let (mut lo, mut hi) = (a, b);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if hidden(mid) == ha {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    };
    let mut visible = Vec::new();
    for (i, &(a, b)) in runs.iter().enumerate() {
        if hs[a] {
            continue;
        }
        let t0 = if i == 0 {
            0.0
        } else {
            boundary(ts[a - 1], ts[a])
        };
        let t1 = if b == n {
            1.0
        } else {
            boundary(ts[b], ts[b + 1])
        };
        visible.push((t0, t1));
    }
    Some(visible)
}

#[test]
fn pixel_radiance_matches_sampled_visibility() {
    let scene = scene();
    let light = line_light(&scene);
    let rho = scene.optics.receiver(0).reflectance;
    let r = render(&scene, 96, 72);
    let floor: Vec<_> = r
        .pixels
        .iter()
        .flatten()
        .filter(|i| i.site == Site::Receiver(0))
        .collect();
    // A spread of pixels of each class, penumbra ones (the interesting ones)
    // most densely.
    let every = |c: PointClass| match c {
        PointClass::Penumbra => 13,
        PointClass::Umbra => 15,
        PointClass::Lit => 97,
    };
    let mut count = [0usize; 3];
    let chosen: Vec<_> = floor
        .iter()
        .filter(|i| {
            count[i.class as usize] += 1;
            count[i.class as usize] % every(i.class) == 1
        })
        .copied()
        .collect();
    let mut compared = [0usize; 3];
    for info in chosen {
        let Some(visible) = sampled_visible(&scene, &info.point) else {
            continue;
        };
        let e = light.illuminance_quadrature(dvec(&info.point), DVec3::Z, &visible);
        let expected = rho / std::f64::consts::PI * e;
        let err = (info.radiance - expected).abs();
        assert!(
            err <= 1e-6 * expected.abs() || (expected == 0.0 && info.radiance == 0.0),
            "point {:?}: radiance {} vs {} (visible {visible:?})",
            info.point.to_f64(),
            info.radiance,
            expected
        );
        compared[info.class as usize] += 1;
    }
    eprintln!("compared lit/penumbra/umbra {compared:?}");
    assert!(
        compared[PointClass::Penumbra as usize] >= 10 && compared.iter().all(|&n| n >= 1),
        "compared lit/penumbra/umbra {compared:?}"
    );
}

#[test]
fn renders_are_deterministic() {
    let scene = scene();
    let options = RenderOptions {
        camera: camera(120, 90),
        overlay: Overlay::Loops,
        interreflection: Some(1.0),
        exposure: None,
    };
    let a = render_scene(&scene, &options, &Silent)
        .unwrap()
        .image
        .encode_png();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let b = pool.install(|| {
        render_scene(&scene, &options, &Silent)
            .unwrap()
            .image
            .encode_png()
    });
    assert!(a == b, "two renders differ");
    // The default camera of a scene without one frames it.
    let cam = default_camera(&scene, Some(50), None);
    assert_eq!((cam.width, cam.height), (50, 480));
    cam.validate().unwrap();
}

// ---------------------------------------------------------------- CLI

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_penumbra"))
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("penumbra-pictures-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn example(name: &str) -> String {
    format!("{}/examples/scenes/{name}.json", env!("CARGO_MANIFEST_DIR"))
}

/// Width and height from a PNG's IHDR chunk, after checking the signature.
fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{path:?}: not a PNG");
    assert_eq!(&bytes[12..16], b"IHDR");
    let be = |i: usize| u32::from_be_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
    (be(16), be(20))
}

#[test]
fn cli_renders_every_example() {
    let dir = temp_dir("render");
    for name in ["desk", "room", "stack"] {
        let out = dir.join(format!("{name}.png"));
        let o = bin()
            .args([
                "render",
                &example(name),
                "--width",
                "96",
                "--height",
                "72",
                "-o",
            ])
            .arg(&out)
            .arg("--overlay")
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{name}: {stderr}");
        assert!(
            stderr.contains("96x72") && stderr.contains("penumbra"),
            "{stderr}"
        );
        assert_eq!(png_size(&out), (96, 72));
    }
    // The embedded default scene, size from the defaults overridden in part.
    let out = dir.join("default.png");
    let o = bin()
        .args(["render", "--width", "64", "-o"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(png_size(&out), (64, 480));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn cli_map_writes_png_and_svg() {
    let dir = temp_dir("map");
    let (png, svg) = (dir.join("floor.png"), dir.join("floor.svg"));
    let o = bin()
        .args([
            "map",
            &example("desk"),
            "floor",
            "--width",
            "200",
            "--height",
            "150",
            "-o",
        ])
        .arg(&png)
        .arg("--svg")
        .arg(&svg)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(png_size(&png), (200, 150));
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg") && text.contains("href=\"floor.png\""));
    assert!(text.contains("umbra of desk-top") && text.contains("penumbra of desk-top"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn cli_reports_bad_requests() {
    let dir = temp_dir("bad");
    let out = dir.join("x.png");
    // Unknown receiver: exit 2, the known ones listed.
    let o = bin()
        .args(["map", &example("room"), "attic", "-o"])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.starts_with("error: ") && stderr.contains("\"attic\""),
        "{stderr}"
    );
    for known in ["floor", "back-wall", "left-wall", "right-wall", "ceiling"] {
        assert!(stderr.contains(known), "{stderr}");
    }
    assert!(!out.exists());
    // A camera looking along its up direction: the field is named.
    let bad = dir.join("bad-camera.json");
    let text = SCENE.trim_end().trim_end_matches('}').to_string()
        + r#", "camera": { "eye": [0, 0, 9], "target": [0, 0, 0] } }"#;
    std::fs::write(&bad, text).unwrap();
    let o = bin()
        .arg("render")
        .arg(&bad)
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("camera.up"), "{stderr}");
    // Non-positive exposure and interreflection size.
    for arg in ["--exposure=0", "--interreflection=-1"] {
        let o = bin()
            .args(["render", "--width", "16", "--height", "16"])
            .arg(arg)
            .arg("-o")
            .arg(&out)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{arg}: {stderr}");
        assert!(stderr.starts_with("error: "), "{stderr}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// `render --overlay --regions` draws the combined regions: on the
/// two-blades scene (examples/scenes/two-blades.json, docs/regions.md), the
/// boundary of every umbra component is drawn in the umbra colour and of
/// every penumbra component in the penumbra colour, near the projection of
/// a point of one of its pieces; two of the umbra components are umbra only
/// jointly (no blade alone hides the whole light at their samples, by the
/// per-point definition with that blade alone), and each has a piece the
/// regions' overlay draws in the umbra colour where the per-pair loops'
/// overlay has none.
#[test]
fn render_overlay_draws_the_combined_regions() {
    use penumbra::kernel::Filtered;
    use penumbra::render::picture::{PENUMBRA_COLOUR, UMBRA_COLOUR};
    let scene = Scene::from_json(&std::fs::read_to_string(example("two-blades")).unwrap()).unwrap();
    let camera = default_camera(&scene, Some(400), Some(300));
    let draw = |overlay| {
        let options = RenderOptions {
            camera,
            overlay,
            interreflection: None,
            exposure: None,
        };
        render_scene(&scene, &options, &Silent).unwrap().image
    };
    let (regions_img, loops_img) = (draw(Overlay::Regions), draw(Overlay::Loops));
    let near = |img: &penumbra::render::Image, p: glam::DVec2, c: [u8; 3]| {
        (-2..=2).any(|dx: i64| {
            (-2..=2).any(|dy: i64| {
                let (x, y) = (p.x.floor() as i64 + dx, p.y.floor() as i64 + dy);
                x >= 0 && y >= 0 && img.get(x as u32, y as u32) == Some(c)
            })
        })
    };
    let regions = penumbra::regions::scene_regions(&scene, None).unwrap();
    let r = &regions[0];
    let chart = &scene.receivers[0].chart;
    let k = penumbra::io::number::nearest_f64(&r.shear);
    // the projections of the midpoints of a component's pieces
    let marks = |ci: usize| -> Vec<glam::DVec2> {
        r.components[ci]
            .pieces
            .iter()
            .filter_map(|&pi| {
                let (x, y) = r.piece_points(&r.pieces[pi], 2)[1];
                let c = Point2::new(
                    Rational::from_float(x - k * y).unwrap(),
                    Rational::from_float(y).unwrap(),
                );
                camera.project(dvec(&chart.lift(&c)))
            })
            .collect()
    };
    let fast = scene.convert::<Filtered>();
    let alone = |p: &Point3<Rational>, i: usize| {
        penumbra::regions::class_at(
            &[&fast.occluders[i].polyhedron],
            &fast.light.q1,
            &fast.light.q2,
            &None,
            p,
        )
    };
    let mut joint = 0;
    for (ci, comp) in r.components.iter().enumerate() {
        let colour = match comp.class {
            PointClass::Umbra => UMBRA_COLOUR,
            PointClass::Penumbra => PENUMBRA_COLOUR,
            PointClass::Lit => continue,
        };
        let m = marks(ci);
        assert!(
            m.iter().any(|&p| near(&regions_img, p, colour)),
            "{:?} component {ci} not drawn",
            comp.class
        );
        if comp.class == PointClass::Umbra
            && (0..scene.occluders.len()).all(|i| alone(&comp.sample, i) != PointClass::Umbra)
        {
            joint += 1;
            assert!(
                m.iter()
                    .any(|&p| near(&regions_img, p, UMBRA_COLOUR)
                        && !near(&loops_img, p, UMBRA_COLOUR)),
                "joint umbra component {ci}: drawn by the pairs' loops too"
            );
        }
    }
    assert_eq!(joint, 2, "two umbra components cast jointly");
}
