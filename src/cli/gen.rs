//! `penumbra gen`: corpora of hard scenes with their exact expected shadows,
//! drawn from a seed by the families of `penumbra::testing::families`.

use penumbra::io::{output, pretty};
use penumbra::kernel::{Filtered, Rational};
use penumbra::oracle::corpus::Shard;
use penumbra::testing::families::{sample, Family};
use penumbra::{scene_shadows, Construction, PairOptions, Scene};
use std::process::ExitCode;

/// Lists the families, one line each.
pub fn list() -> ExitCode {
    for f in Family::ALL {
        println!("{:20} {}", f.name(), f.description());
    }
    ExitCode::SUCCESS
}

/// Writes `count` scenes of `family` (or of every family for `all`) to `out`
/// as `FAMILY-NNNN.scene.json` with `FAMILY-NNNN.shadows.json` beside each.
///
/// With a shard `K/N`, only the scenes of index `i` (counted over every
/// family in order, as `all` writes them) with `i % N == K - 1` are written:
/// the parts are disjoint and together the whole corpus.
pub fn run(family: &str, count: usize, seed: u64, out: &str, shard: Option<Shard>) -> ExitCode {
    let families: Vec<Family> = if family == "all" {
        Family::ALL.to_vec()
    } else if let Some(f) = Family::from_name(family) {
        vec![f]
    } else {
        eprintln!("error: unknown family {family:?}; `penumbra gen --list` lists them");
        return ExitCode::from(2);
    };
    if let Err(e) = std::fs::create_dir_all(out) {
        eprintln!("error: {out}: {e}");
        return ExitCode::from(2);
    }
    let mut written = 0usize;
    let mut index = 0usize;
    for family in families {
        let name = family.name();
        let scenes = sample(family, count, seed);
        let mut mine = 0usize;
        for (i, g) in scenes.iter().enumerate() {
            index += 1;
            if shard.is_some_and(|s| !s.contains(index - 1)) {
                continue;
            }
            mine += 1;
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
        eprintln!("gen: {name}: {mine} scenes");
    }
    eprintln!("gen: {written} scenes with expected shadows in {out}");
    ExitCode::SUCCESS
}
