//! `illuminance`, `radiosity` and `form-factor`: how much light arrives.

use crate::progress::Stages;
use crate::{load, print_json};
use glam::DVec3;
use penumbra::io::number::to_exact_string;
use penumbra::io::report::point_json;
use penumbra::kernel::{Point3, Rational, Scalar, Sign};
use penumbra::light::direct_light::{direct_illuminance, line_light, unit_normal, Site};
use penumbra::light::radiosity::{self, Options};
use penumbra::Scene;
use serde_json::{json, Value};
use std::process::ExitCode;

/// Format tag of `penumbra illuminance`.
pub const ILLUMINANCE_FORMAT: &str = "penumbra-illuminance/1";
/// Format tag of `penumbra radiosity`.
pub const RADIOSITY_FORMAT: &str = "penumbra-radiosity/1";
/// Format tag of `penumbra form-factor`.
pub const FORM_FACTOR_FORMAT: &str = "penumbra-form-factor/1";

/// The receiver a point lies on (exactly on its plane and inside or on its
/// polygon), if any.
pub fn receiver_of(scene: &Scene<Rational>, p: &Point3<Rational>) -> Option<usize> {
    scene.receivers.iter().position(|r| {
        r.chart.plane().side(p) == Sign::Zero
            && penumbra::model::contains(&r.polygon, &r.chart.to_chart(p))
    })
}

fn parse_normal(text: &str) -> Result<DVec3, String> {
    let parts: Vec<f64> = text
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| format!("--normal {text:?}: {e}"))?;
    let [x, y, z] = parts[..] else {
        return Err(format!("--normal {text:?}: give three numbers X,Y,Z"));
    };
    let n = DVec3::new(x, y, z);
    if !n.is_finite() || n.length_squared() == 0.0 {
        return Err(format!(
            "--normal {text:?}: must be a finite non-zero vector"
        ));
    }
    Ok(n.normalize())
}

/// `penumbra illuminance`.
pub fn run_illuminance(
    scene_path: Option<&str>,
    points: Option<&str>,
    grid: Option<u32>,
    normal: Option<&str>,
    out: Option<&str>,
) -> ExitCode {
    let scene = match load(scene_path) {
        Ok(s) => s,
        Err(code) => return code,
    };
    let normal = match normal.map(parse_normal).transpose() {
        Ok(n) => n,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    // (point, site, unit normal)
    let mut todo: Vec<(Point3<Rational>, Option<Site>, DVec3)> = Vec::new();
    if let Some(path) = points {
        let list = match crate::read_points(path) {
            Ok(l) => l,
            Err(code) => return code,
        };
        for (i, p) in list.into_iter().enumerate() {
            match (receiver_of(&scene, &p), normal) {
                (Some(r), _) => {
                    let n = unit_normal(scene.receivers[r].chart.plane());
                    todo.push((p, Some(Site::Receiver(r)), n));
                }
                (None, Some(n)) => todo.push((p, None, n)),
                (None, None) => {
                    eprintln!(
                        "error: {path}: points[{i}] lies on no receiver; give --normal X,Y,Z \
                         to orient points off the receivers"
                    );
                    return ExitCode::from(2);
                }
            }
        }
    }
    if let Some(n) = grid {
        for (ri, rec) in scene.receivers.iter().enumerate() {
            let nrm = unit_normal(rec.chart.plane());
            for c in grid_points(&rec.polygon, n) {
                todo.push((rec.chart.lift(&c), Some(Site::Receiver(ri)), nrm));
            }
        }
    }
    let light = line_light(&scene);
    let fscene: Scene<penumbra::kernel::Filtered> = scene.convert();
    // The same scene without occluders: what each point would get unshadowed.
    let empty: Scene<penumbra::kernel::Filtered> = Scene {
        occluders: Vec::new(),
        ..fscene.clone()
    };
    let rows: Vec<Value> = todo
        .iter()
        .map(|(p, site, n)| {
            let fp = Point3::new(
                Scalar::from_rational(&p.x),
                Scalar::from_rational(&p.y),
                Scalar::from_rational(&p.z),
            );
            let (sf, e) = direct_illuminance(&fscene, &light, &fp, *site, *n);
            let unoccluded = direct_illuminance(&empty, &light, &fp, *site, *n).1;
            let exact_iv = |v: &[(penumbra::kernel::Filtered, penumbra::kernel::Filtered)]| {
                Value::Array(
                    v.iter()
                        .map(|(a, b)| {
                            json!([
                                a.to_rational().map(|q| to_exact_string(&q)),
                                b.to_rational().map(|q| to_exact_string(&q))
                            ])
                        })
                        .collect(),
                )
            };
            let f64_iv = |v: &[(penumbra::kernel::Filtered, penumbra::kernel::Filtered)]| {
                Value::Array(
                    v.iter()
                        .map(|(a, b)| json!([a.to_f64(), b.to_f64()]))
                        .collect(),
                )
            };
            let receiver = match site {
                Some(Site::Receiver(r)) => Value::String(scene.receivers[*r].name.clone()),
                _ => Value::Null,
            };
            json!({
                "point": point_json(p),
                "receiver": receiver,
                "normal": [n.x, n.y, n.z],
                "class": sf.class().as_str(),
                "visible": exact_iv(&sf.visible),
                "visible_f64": f64_iv(&sf.visible),
                "visible_fraction": sf.visible_fraction.to_rational().map(|q| to_exact_string(&q)),
                "illuminance": e,
                "unoccluded": unoccluded,
            })
        })
        .collect();
    let doc = json!({
        "format": ILLUMINANCE_FORMAT,
        "light": {
            "intensity": scene.optics.intensity,
            "distribution": scene.optics.distribution.as_str(),
            "power": light.power(),
        },
        "points": rows,
    });
    print_json(&doc, out)
}

pub use penumbra::model::grid_points;

/// `v` when it is positive and finite; else the usage error of option
/// `name`.
fn check_positive(name: &str, v: f64) -> Result<f64, ExitCode> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        eprintln!("error: {name} must be a positive finite number, got {v}");
        Err(ExitCode::from(2))
    }
}

/// The scene and the checked `--size` of the meshing commands.
fn load_with_size(scene_path: Option<&str>, size: f64) -> Result<(Scene<Rational>, f64), ExitCode> {
    let scene = load(scene_path)?;
    Ok((scene, check_positive("--size", size)?))
}

/// `penumbra radiosity`.
pub fn run_radiosity(
    scene_path: Option<&str>,
    size: f64,
    refine: Option<f64>,
    tolerance: f64,
    max_iterations: usize,
    out: Option<&str>,
) -> ExitCode {
    let (scene, size) = match load_with_size(scene_path, size) {
        Ok(x) => x,
        Err(code) => return code,
    };
    if let Some(r) = refine {
        if let Err(c) = check_positive("--refine", r) {
            return c;
        }
    }
    if let Err(c) = check_positive("--tolerance", tolerance) {
        return c;
    }
    let options = Options {
        size,
        refine,
        tolerance,
        max_iterations,
    };
    let sol = match radiosity::solve(&scene, &options, &Stages::default()) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let d = &sol.discretisation;
    let faces: Vec<Value> = d
        .patches
        .iter()
        .enumerate()
        .map(|(p, patch)| {
            let r = d.range(p);
            let pts: Vec<Value> = r
                .clone()
                .map(|i| json!([d.points[i].x, d.points[i].y, d.points[i].z]))
                .collect();
            json!({
                "face": patch.label,
                "reflectance": patch.surface.reflectance,
                "emission": patch.surface.emission,
                "mesh": match d.meshes[p].kind {
                    penumbra::light::mesh::MeshKind::Grid => "grid",
                    penumbra::light::mesh::MeshKind::Triangulated => "triangulated",
                },
                "points": pts,
                "areas": &d.areas[r.clone()],
                "direct": &sol.direct[r.clone()],
                "irradiance": &sol.irradiance[r.clone()],
                "radiosity": &sol.radiosity[r],
            })
        })
        .collect();
    let e = &sol.energy;
    let doc = json!({
        "format": RADIOSITY_FORMAT,
        "size": size,
        "refine": refine,
        "points": d.len(),
        "iterations": sol.iterations,
        "converged": sol.converged,
        "tolerance": tolerance,
        "last_change": sol.last_change,
        "pairs": { "facing": sol.pairs.0, "blocked": sol.pairs.1 },
        "clamped_rows": sol.clamped_rows,
        "energy": {
            "emitted_light": e.light,
            "emitted_surfaces": e.surfaces,
            "direct": e.direct,
            "absorbed": e.absorbed,
            "escaped": e.escaped,
            "remaining": e.remaining,
        },
        "faces": faces,
    });
    let code = print_json(&doc, out);
    if sol.clamped_rows > 0 {
        eprintln!(
            "warning: at {} corner points the form factors summed to more than 1 and were \
             scaled to 1: the subfaces are too large for how close the faces are (use a \
             smaller --size)",
            sol.clamped_rows
        );
    }
    if code == ExitCode::SUCCESS && !sol.converged {
        eprintln!(
            "warning: not converged after {} sweeps (last relative change {:e}); \
             raise --max-iterations or lower the reflectances",
            sol.iterations, sol.last_change
        );
        return ExitCode::from(1);
    }
    code
}

/// `penumbra form-factor`.
pub fn run_form_factor(
    scene_path: Option<&str>,
    a: &str,
    b: &str,
    size: f64,
    out: Option<&str>,
) -> ExitCode {
    let (scene, size) = match load_with_size(scene_path, size) {
        Ok(x) => x,
        Err(code) => return code,
    };
    let patches = radiosity::patches(&scene);
    let find = |label: &str| {
        radiosity::find_patch(&patches, label).ok_or_else(|| {
            let names: Vec<&str> = patches.iter().map(|p| p.label.as_str()).collect();
            eprintln!(
                "error: no face {label:?}; faces are receiver names and occluder/face-index: {}",
                names.join(", ")
            );
            ExitCode::from(2)
        })
    };
    let (ia, ib) = match (find(a), find(b)) {
        (Ok(x), Ok(y)) => (x, y),
        (Err(c), _) | (_, Err(c)) => return c,
    };
    let ff = match radiosity::patch_form_factor(&scene, ia, ib, size) {
        Ok(f) => f,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let doc = json!({
        "format": FORM_FACTOR_FORMAT,
        "from": a,
        "to": b,
        "size": size,
        "points": [ff.points.0, ff.points.1],
        "area_from": ff.area_a,
        "area_to": ff.area_b,
        "factor": ff.ab,
        "reverse_factor": ff.ba,
        "reciprocity_gap": ff.area_a * ff.ab - ff.area_b * ff.ba,
    });
    print_json(&doc, out)
}
