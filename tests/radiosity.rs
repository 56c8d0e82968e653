//! Interreflection: form-factor sums, reciprocity and the furnace test.

use penumbra::radiosity::{coupling, solve, Discretisation, Options};
use penumbra::Scene;

/// A closed unit box made of six inward-facing receivers, with the given
/// reflectance and emission on every wall and a dark light inside.
fn closed_box(
    reflectance: &str,
    emission: &str,
    intensity: &str,
) -> Scene<penumbra::kernel::Rational> {
    // Inward-facing walls: counter-clockwise seen from inside the box.
    let walls = [
        ("floor", "[[1,0,0],[1,1,0],[0,1,0],[0,0,0]]"),
        ("ceiling", "[[0,1,1],[1,1,1],[1,0,1],[0,0,1]]"),
        ("south", "[[0,0,1],[1,0,1],[1,0,0],[0,0,0]]"),
        ("north", "[[1,1,0],[1,1,1],[0,1,1],[0,1,0]]"),
        ("west", "[[0,1,0],[0,1,1],[0,0,1],[0,0,0]]"),
        ("east", "[[1,0,1],[1,1,1],[1,1,0],[1,0,0]]"),
    ];
    let receivers: Vec<String> = walls
        .iter()
        .map(|(n, v)| {
            format!(r#"{{"name":"{n}","vertices":{v},"reflectance":"{reflectance}","emission":"{emission}"}}"#)
        })
        .collect();
    let text = format!(
        r#"{{"light":{{"q1":["1/4","1/2","1/2"],"q2":["3/4","1/2","1/2"],"intensity":"{intensity}"}},
            "occluders":[],"receivers":[{}]}}"#,
        receivers.join(",")
    );
    Scene::from_json(&text).expect("closed box scene")
}

#[test]
fn closed_box_row_sums() {
    let scene = closed_box("1/2", "1", "0");
    let opts = Options {
        size: 1.0 / 8.0,
        ..Options::default()
    };
    let d = Discretisation::new(&scene, &opts, None).unwrap();
    let c = coupling(&scene, &d, false);
    let n = d.len();
    let mut worst_interior: f64 = 0.0;
    for i in 0..n {
        let s: f64 = c.k[i * n..(i + 1) * n].iter().sum();
        let p = d.points[i];
        let on_edge = [p.x, p.y, p.z]
            .iter()
            .filter(|&&x| x == 0.0 || x == 1.0)
            .count()
            >= 2;
        if !on_edge {
            worst_interior = worst_interior.max((s - 1.0).abs());
        }
    }
    eprintln!("n = {n}, worst interior row-sum error {worst_interior}");
    for a in 0..6 {
        let total: f64 = (0..6).map(|b| c.patch_factor(&d, a, b)).sum();
        eprintln!("patch {a}: sum F = {total}");
    }
}

#[test]
fn furnace() {
    let scene = closed_box("1/2", "1", "0");
    let opts = Options {
        size: 1.0 / 8.0,
        ..Options::default()
    };
    let s = solve(&scene, &opts).unwrap();
    let d = &s.discretisation;
    let mut worst: f64 = 0.0;
    let mut mean = 0.0;
    let mut area = 0.0;
    for i in 0..d.len() {
        mean += s.radiosity[i] * d.areas[i];
        area += d.areas[i];
        let p = d.points[i];
        let inside = [p.x, p.y, p.z]
            .iter()
            .filter(|&&x| x > 0.2 && x < 0.8)
            .count()
            >= 2;
        if inside {
            worst = worst.max((s.radiosity[i] - 2.0).abs());
        }
    }
    eprintln!(
        "iterations {} converged {} worst interior {worst} mean {}",
        s.iterations,
        s.converged,
        mean / area
    );
    eprintln!("{:?}", s.energy);
}
#[test]
fn debug_normals() {
    let scene = closed_box("1/2", "1", "0");
    for p in penumbra::radiosity::patches(&scene) {
        eprintln!("{} {:?} {:?}", p.label, p.normal, p.polygon);
    }
}
#[test]
fn debug_convergence() {
    let scene = closed_box("1/2", "1", "0");
    for k in [2usize, 4, 8, 16] {
        let opts = Options {
            size: 1.0 / k as f64,
            ..Options::default()
        };
        let d = Discretisation::new(&scene, &opts, None).unwrap();
        let c = coupling(&scene, &d, false);
        let total: f64 = (0..6).map(|b| c.patch_factor(&d, 0, b)).sum();
        eprintln!(
            "h=1/{k}: sum {total} err {} opp {} adj {}",
            1.0 - total,
            c.patch_factor(&d, 0, 1),
            c.patch_factor(&d, 0, 2)
        );
    }
}
