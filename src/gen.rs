//! `penumbra gen`: corpora of hard scenes with their exact expected shadows
//! (feature `proptest`, which holds the scene families).

use penumbra::io::{output, pretty};
use penumbra::kernel::{Filtered, Rational};
use penumbra::strategies::{sample, FAMILIES};
use penumbra::{scene_shadows, Construction, PairOptions, Scene};
use std::process::ExitCode;

/// Lists the families, one line each.
pub fn list() -> ExitCode {
    for (name, what) in FAMILIES {
        println!("{name:20} {what}");
    }
    ExitCode::SUCCESS
}

/// Writes `count` scenes of `family` (or of every family for `all`) to `out`
/// as `FAMILY-NNNN.scene.json` with `FAMILY-NNNN.shadows.json` beside each.
pub fn run(family: &str, count: usize, seed: u64, out: &str) -> ExitCode {
    let names: Vec<&str> = if family == "all" {
        FAMILIES.iter().map(|(n, _)| *n).collect()
    } else if FAMILIES.iter().any(|(n, _)| *n == family) {
        vec![family]
    } else {
        eprintln!("error: unknown family {family:?}; `penumbra gen --list` lists them");
        return ExitCode::from(2);
    };
    if let Err(e) = std::fs::create_dir_all(out) {
        eprintln!("error: {out}: {e}");
        return ExitCode::from(2);
    }
    let mut written = 0usize;
    for name in names {
        let Some(scenes) = sample(name, count, seed) else {
            continue;
        };
        for (i, g) in scenes.iter().enumerate() {
            let scene: Scene<Rational> = match Scene::from_desc(&g.desc) {
                Ok(s) => s,
                Err(p) => {
                    eprintln!("error: internal: family {name} generated an invalid scene: {p:?}");
                    return ExitCode::from(3);
                }
            };
            let fast = scene.convert::<Filtered>();
            let pairs =
                match scene_shadows(&fast, PairOptions::loops(Construction::HullIntersection)) {
                    Ok(p) => p,
                    Err(e) => {
                        eprintln!("error: {e}");
                        return ExitCode::from(3);
                    }
                };
            let stem = format!("{out}/{name}-{:04}", i + 1);
            let scene_text = pretty::to_pretty(&g.desc.to_json());
            let shadows_text = pretty::to_pretty(&output::shadows_json(&fast, &pairs, "filtered"));
            for (path, text) in [
                (format!("{stem}.scene.json"), scene_text),
                (format!("{stem}.shadows.json"), shadows_text),
            ] {
                if let Err(e) = std::fs::write(&path, text + "\n") {
                    eprintln!("error: {path}: {e}");
                    return ExitCode::from(2);
                }
            }
            written += 1;
        }
        eprintln!("gen: {name}: {} scenes", scenes.len());
    }
    eprintln!("gen: {written} scenes with expected shadows in {out}");
    ExitCode::SUCCESS
}
