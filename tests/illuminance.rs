//! Direct illuminance at scene points (src/direct_light.rs) against an
//! independent route, the optional photometric scene fields, and the
//! `illuminance`, `radiosity` and `form-factor` commands.

use glam::DVec3;
use penumbra::kernel::{Point3, Rational};
use penumbra::light::direct_light::{direct_illuminance, line_light, unit_normal, Site};
use penumbra::light::illuminance::Distribution;
use penumbra::shadow::{segment_meets, PointClass};
use penumbra::Scene;
use std::process::Command;

fn r(x: f64) -> Rational {
    Rational::from_float(x).unwrap()
}

/// The visible parameter set of the light from `p` found without the
/// shadow volumes: is Q(t) visible (segment [p, Q(t)] misses every
/// occluder and Q(t) is strictly in front of the receiver plane)? Sampled
/// at 512 points, each change of state located by 60 bisection steps.
fn visible_by_sampling(
    scene: &Scene<Rational>,
    p: &Point3<Rational>,
    r_idx: usize,
) -> Vec<(f64, f64)> {
    let (q1, q2) = (&scene.light.q1, &scene.light.q2);
    let plane = scene.receivers[r_idx].chart.plane();
    let seen = |t: f64| {
        let t = r(t);
        let one_minus = Rational::from_integer(1.into()) - &t;
        let q = Point3::new(
            &q1.x * &one_minus + &q2.x * &t,
            &q1.y * &one_minus + &q2.y * &t,
            &q1.z * &one_minus + &q2.z * &t,
        );
        plane.side(&q) == penumbra::kernel::Sign::Positive
            && scene
                .occluders
                .iter()
                .all(|o| !segment_meets(&o.polyhedron, p, &q))
    };
    let n = 512;
    let mut out = Vec::new();
    let mut start: Option<f64> = None;
    let mut prev = (0.0, seen(0.0));
    if prev.1 {
        start = Some(0.0);
    }
    for k in 1..=n {
        let t = k as f64 / n as f64;
        let s = seen(t);
        if s != prev.1 {
            let (mut lo, mut hi) = (prev.0, t);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if seen(mid) == prev.1 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            if s {
                start = Some(hi);
            } else if let Some(a) = start.take() {
                out.push((a, lo));
            }
        }
        prev = (t, s);
    }
    if let Some(a) = start {
        out.push((a, 1.0));
    }
    out
}

#[test]
fn direct_illuminance_matches_sampled_visibility_and_quadrature() {
    for distribution in ["lambertian", "isotropic"] {
        let text = penumbra::DEFAULT_SCENE.replace(
            r#""q2": [3, 0.5, 6] }"#,
            &format!(
                r#""q2": [3, 0.5, 6], "intensity": "5/2", "distribution": "{distribution}" }}"#
            ),
        );
        let scene = Scene::from_json(&text).unwrap();
        assert_eq!(scene.optics.intensity, 2.5);
        let light = line_light(&scene);
        let normal = unit_normal(scene.receivers[0].chart.plane());
        let mut classes = [0usize; 3];
        // A line of floor points crossing both boxes' shadows.
        for k in 0..=40 {
            let x = -2.0 + 7.0 * k as f64 / 40.0;
            for y in [-1.5, 0.25, 0.5, 1.25] {
                let p = Point3::new(r(x), r(y), r(0.0));
                let (sf, e) =
                    direct_illuminance(&scene, &light, &p, Some(Site::Receiver(0)), normal);
                let sampled = visible_by_sampling(&scene, &p, 0);
                let pf = DVec3::new(x, y, 0.0);
                let reference = light.illuminance_quadrature(pf, normal, &sampled);
                let tol = 1e-9 * light.illuminance_unoccluded(pf, normal);
                assert!(
                    (e - reference).abs() <= tol,
                    "{distribution} at ({x}, {y}): closed form {e}, sampled {reference}"
                );
                let class = sf.class();
                classes[class as usize] += 1;
                match class {
                    PointClass::Lit => assert!(sampled == vec![(0.0, 1.0)]),
                    PointClass::Umbra => assert!(sampled.is_empty() && e == 0.0),
                    PointClass::Penumbra => assert!(!sampled.is_empty() && e > 0.0),
                }
            }
        }
        assert!(classes.iter().all(|&c| c > 0), "classes {classes:?}");
        let expected = if distribution == "lambertian" {
            Distribution::Lambertian
        } else {
            Distribution::Isotropic
        };
        assert_eq!(light.distribution, expected);
    }
}

#[test]
fn optional_fields_round_trip_and_default() {
    let text = r#"{
      "light": { "q1": [0,0,5], "q2": [1,0,5], "intensity": "3/2", "distribution": "isotropic" },
      "occluders": [{ "name": "t",
        "vertices": [[0,0,1],[1,0,1],[0,1,1],[0,0,2]],
        "faces": [[0,2,1],[0,1,3],[1,2,3],[0,3,2]],
        "reflectance": ["0.1", "0.2", "0.3", "0.4"], "emission": 2 }],
      "receivers": [{ "name": "floor", "vertices": [[-5,-5,0],[5,-5,0],[5,5,0],[-5,5,0]],
        "reflectance": "1/4" }],
      "camera": { "eye": [3,-6,4], "target": [0,0,0], "fov": 50, "width": 320, "height": 200 }
    }"#;
    let desc = penumbra::io::scene::parse_scene(text).unwrap();
    let again = penumbra::io::scene::parse_scene(&desc.to_json().to_string()).unwrap();
    assert_eq!(desc, again);
    let scene = Scene::from_desc(&desc).unwrap();
    assert_eq!(scene.optics.intensity, 1.5);
    assert_eq!(scene.optics.occluder_face(0, 2).reflectance, 0.3);
    assert_eq!(scene.optics.occluder_face(0, 3).emission, 2.0);
    assert_eq!(scene.optics.receiver(0).reflectance, 0.25);
    assert_eq!(scene.optics.receiver(0).emission, 0.0);
    let cam = scene.optics.camera.as_ref().unwrap();
    assert_eq!((cam.width, cam.height), (Some(320), Some(200)));
    // Defaults.
    let plain = Scene::from_json(penumbra::DEFAULT_SCENE).unwrap();
    assert_eq!(plain.optics.intensity, 1.0);
    assert_eq!(plain.optics.distribution, Distribution::Lambertian);
    assert_eq!(plain.optics.receiver(0).reflectance, 0.5);
    assert!(plain.optics.camera.is_none());
    let plain_json = penumbra::io::scene::parse_scene(penumbra::DEFAULT_SCENE)
        .unwrap()
        .to_json()
        .to_string();
    for field in [
        "intensity",
        "reflectance",
        "emission",
        "camera",
        "distribution",
    ] {
        assert!(
            !plain_json.contains(field),
            "{field} written without being given"
        );
    }
}

fn penumbra_cmd(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_penumbra"))
        .args(args)
        .output()
        .expect("run penumbra");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn temp_file(name: &str, text: &str) -> String {
    let dir = std::env::temp_dir().join(format!("penumbra-illum-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.to_string_lossy().into_owned()
}

#[test]
fn bad_optional_fields_are_named() {
    let cases = [
        (
            r#""reflectance": "3/2""#,
            "receivers[0].reflectance",
            "[0, 1]",
        ),
        (r#""reflectance": -1"#, "receivers[0].reflectance", "[0, 1]"),
        (r#""emission": "-1/2""#, "receivers[0].emission", ">= 0"),
        (
            r#""reflectance": [0.5]"#,
            "receivers[0].reflectance",
            "a number or a string",
        ),
        (r#""glow": 1"#, "receivers[0]", "unknown field"),
    ];
    for (field, path, words) in cases {
        let text =
            penumbra::DEFAULT_SCENE.replace(r#"[-6,6,0]] }"#, &format!(r#"[-6,6,0]], {field} }}"#));
        let file = temp_file("bad.json", &text);
        let (code, _, err) = penumbra_cmd(&["validate", &file]);
        assert_eq!(code, 1, "{field}: {err}");
        assert!(err.contains(path) && err.contains(words), "{field}: {err}");
    }
    let light_cases = [
        (
            r#""distribution": "cosine""#,
            "light.distribution",
            "lambertian",
        ),
        (r#""intensity": "-1""#, "light.intensity", ">= 0"),
    ];
    for (field, path, words) in light_cases {
        let text = penumbra::DEFAULT_SCENE.replace(
            r#""q2": [3, 0.5, 6] }"#,
            &format!(r#""q2": [3, 0.5, 6], {field} }}"#),
        );
        let file = temp_file("bad-light.json", &text);
        let (code, _, err) = penumbra_cmd(&["validate", &file]);
        assert_eq!(code, 1, "{field}: {err}");
        assert!(err.contains(path) && err.contains(words), "{field}: {err}");
    }
    let text = penumbra::DEFAULT_SCENE.replace(
        r#""faces": [[0,3,2,1],[4,5,6,7],[0,1,5,4],[1,2,6,5],[2,3,7,6],[3,0,4,7]] },"#,
        r#""faces": [[0,3,2,1],[4,5,6,7],[0,1,5,4],[1,2,6,5],[2,3,7,6],[3,0,4,7]], "reflectance": [1, 0] },"#,
    );
    let file = temp_file("bad-arity.json", &text);
    let (code, _, err) = penumbra_cmd(&["validate", &file]);
    assert_eq!(code, 1);
    assert!(
        err.contains("occluders[0].reflectance") && err.contains("6 faces, 2 values"),
        "{err}"
    );
    for (cam, path) in [
        (
            r#"{"eye":[1,1,1],"target":[0,0,0],"fov":180}"#,
            "camera.fov",
        ),
        (
            r#"{"eye":[1,1,1],"target":[0,0,0],"width":0}"#,
            "camera.width",
        ),
        (r#"{"eye":[1,1,1]}"#, "camera"),
    ] {
        let text = penumbra::DEFAULT_SCENE.replacen('{', &format!(r#"{{ "camera": {cam},"#), 1);
        let file = temp_file("bad-camera.json", &text);
        let (code, _, err) = penumbra_cmd(&["validate", &file]);
        assert_eq!(code, 1, "{cam}: {err}");
        assert!(err.contains(path), "{cam}: {err}");
    }
}

#[test]
fn illuminance_command() {
    let (code, out, err) = penumbra_cmd(&["illuminance", "--grid", "4"]);
    assert_eq!(code, 0, "{err}");
    let doc: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(doc["format"], "penumbra-illuminance/1");
    let points = doc["points"].as_array().unwrap();
    assert_eq!(points.len(), 16);
    for p in points {
        let e = p["illuminance"].as_f64().unwrap();
        let e0 = p["unoccluded"].as_f64().unwrap();
        assert!(e >= 0.0 && e <= e0 * (1.0 + 1e-12));
        match p["class"].as_str().unwrap() {
            "lit" => assert_eq!(e, e0),
            "umbra" => assert_eq!(e, 0.0),
            _ => assert!(e > 0.0 && e < e0),
        }
    }
    // A point off every receiver needs a normal.
    let pts = temp_file("pts.json", "[[0, 0, 1], [0.5, 0.5, 0]]");
    let (code, _, err) = penumbra_cmd(&["illuminance", "--points", &pts]);
    assert_eq!(code, 2);
    assert!(
        err.contains("points[0]") && err.contains("--normal"),
        "{err}"
    );
    let (code, out, err) = penumbra_cmd(&["illuminance", "--points", &pts, "--normal", "0,0,1"]);
    assert_eq!(code, 0, "{err}");
    let doc: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(doc["points"][0]["receiver"], serde_json::Value::Null);
    assert_eq!(doc["points"][1]["receiver"], "floor");
    let (code, _, err) = penumbra_cmd(&["illuminance", "--points", &pts, "--normal", "0,0"]);
    assert_eq!(code, 2);
    assert!(err.contains("--normal"), "{err}");
}

#[test]
fn radiosity_and_form_factor_commands() {
    let (code, out, err) = penumbra_cmd(&["radiosity", "--size", "2"]);
    assert_eq!(code, 0, "{err}");
    let doc: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(doc["format"], "penumbra-radiosity/1");
    assert_eq!(doc["converged"], true);
    let faces = doc["faces"].as_array().unwrap();
    assert_eq!(faces.len(), 13);
    for f in faces {
        let n = f["points"].as_array().unwrap().len();
        for key in ["areas", "direct", "irradiance", "radiosity"] {
            assert_eq!(f[key].as_array().unwrap().len(), n, "{key}");
        }
    }
    let e = &doc["energy"];
    let emitted = e["emitted_light"].as_f64().unwrap();
    let absorbed = e["absorbed"].as_f64().unwrap();
    assert!(absorbed > 0.0 && absorbed < emitted);
    let (code, _, err) = penumbra_cmd(&["radiosity", "--size", "0"]);
    assert_eq!(code, 2);
    assert!(err.contains("--size"), "{err}");

    let scene = temp_file("scene.json", penumbra::DEFAULT_SCENE);
    let (code, out, err) = penumbra_cmd(&[
        "form-factor",
        &scene,
        "floor",
        "floating-box/0",
        "--size",
        "0.5",
    ]);
    assert_eq!(code, 0, "{err}");
    let doc: serde_json::Value = serde_json::from_str(&out).unwrap();
    let f = doc["factor"].as_f64().unwrap();
    let b = doc["reverse_factor"].as_f64().unwrap();
    assert!(f > 0.0 && b > 0.0 && b > f);
    assert!(doc["reciprocity_gap"].as_f64().unwrap().abs() < 1e-12);
    let (code, _, err) = penumbra_cmd(&["form-factor", &scene, "floor", "ceiling", "--size", "1"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("\"ceiling\"") && err.contains("floating-box/0"),
        "{err}"
    );
}
