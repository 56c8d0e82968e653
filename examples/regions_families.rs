//! The combined regions (`penumbra regions`) against `penumbra classify` on
//! the multi-occluder scene families (`testing::families::boxes_scene` and
//! `hulls_scene`): for each size and seed, the regions of every receiver,
//! timed, then point location against `classify` and the certified areas
//! against its Monte Carlo estimate (`testing::regions_check`).
//!
//! ```text
//! cargo run --release --example regions_families FAMILY SIZES SEEDS [RANDOM] [MONTE_CARLO]
//! ```
//!
//! FAMILY is `boxes` or `hulls`, SIZES and SEEDS comma-separated lists
//! (`1,2,3`); or `gen`, the one-occluder families of `penumbra gen`, SIZES
//! then the number of scenes of each. Exits with status 1 when anything
//! disagrees.

use penumbra::kernel::Rational;
use penumbra::regions::scene_regions;
use penumbra::shadow::{PointClass, PointClassifier};
use penumbra::testing::families::{boxes_scene, hulls_scene, sample, Family};
use penumbra::testing::regions_check::{check_receiver, CheckOptions};
use penumbra::Scene;
use std::time::Instant;

fn list(s: &str) -> Vec<u64> {
    s.split(',').map(|x| x.parse().expect("a number")).collect()
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let family = args.first().map_or("boxes", String::as_str).to_string();
    let sizes = list(args.get(1).map_or("2", String::as_str));
    let seeds = list(args.get(2).map_or("1", String::as_str));
    let random: usize = args.get(3).map_or(1500, |a| a.parse().expect("a count"));
    let monte_carlo: usize = args.get(4).map_or(4000, |a| a.parse().expect("a count"));
    let mut failed = false;
    for &n in &sizes {
        for &seed in &seeds {
            let descs = match family.as_str() {
                "boxes" => vec![("boxes".to_string(), boxes_scene(n as usize, seed))],
                "hulls" => vec![("hulls".to_string(), hulls_scene(n as usize, seed))],
                // the one-occluder families of `penumbra gen`: n scenes each
                "gen" => Family::ALL
                    .iter()
                    .flat_map(|&f| {
                        sample(f, n as usize, seed)
                            .into_iter()
                            .enumerate()
                            .map(move |(i, g)| (format!("{}#{}", f.name(), i + 1), g.desc))
                    })
                    .collect(),
                f => panic!("unknown family {f}"),
            };
            for (family, desc) in descs {
                let scene: Scene<Rational> = Scene::from_desc(&desc).expect("a valid scene");
                let classifier = PointClassifier::new(&scene);
                for ri in 0..scene.receivers.len() {
                    let name = &scene.receivers[ri].name;
                    let t = Instant::now();
                    let r = scene_regions(&scene, Some(ri)).map(|mut v| v.remove(0));
                    let secs = t.elapsed().as_secs_f64();
                    match r {
                        Err(e) => {
                            failed = true;
                            println!("{family}({n}, {seed}) {name}: ERROR after {secs:.2} s: {e}");
                        }
                        Ok(r) => {
                            let t = Instant::now();
                            let opts = CheckOptions {
                                random,
                                monte_carlo,
                                seed,
                                ..CheckOptions::default()
                            };
                            let rep = check_receiver(&scene, &classifier, &r, opts)
                                .expect("classify's own check");
                            let umbra = r.of_class(PointClass::Umbra).count();
                            println!(
                            "{family}({n}, {seed}) {name}: {} curves, {} cells, {} components ({umbra} umbra), regions {secs:.2} s, check {:.2} s: {rep}",
                            r.curves.len(),
                            r.cells.len(),
                            r.components.len(),
                            t.elapsed().as_secs_f64()
                        );
                            for m in rep.mismatches.iter().take(5) {
                                println!("  MISMATCH {m:?}");
                            }
                            if !rep.passed(4.0) {
                                failed = true;
                                println!("  FAILED");
                            }
                        }
                    }
                }
            }
        }
    }
    std::process::exit(i32::from(failed));
}
