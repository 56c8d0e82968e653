//! Time per input of each target's checks on its seed corpus, outside
//! libFuzzer (no coverage instrumentation): `cargo run --release --example
//! throughput [TARGET] [ROUNDS]`. What a target costs by itself, next to the
//! executions per second of a fuzzing run (docs/fuzzing.md).

use std::time::Instant;

fn main() {
    let mut args = std::env::args().skip(1);
    let only = args.next().filter(|a| a != "all");
    let rounds: usize = args.next().and_then(|r| r.parse().ok()).unwrap_or(20);
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("corpus");
    for t in ["scene_json", "small_polyhedra", "classification", "light"] {
        if only.as_deref().is_some_and(|o| o != t) {
            continue;
        }
        let mut seeds: Vec<Vec<u8>> = std::fs::read_dir(root.join(t))
            .expect("corpus folder")
            .filter_map(|e| e.ok())
            .filter(|e| e.path().is_file())
            .map(|e| std::fs::read(e.path()).expect("seed"))
            .collect();
        seeds.sort();
        let run = |data: &[u8]| match t {
            "scene_json" => penumbra_fuzz::fuzz_scene_json(data),
            "small_polyhedra" => penumbra_fuzz::fuzz_small_polyhedra(data),
            "classification" => penumbra_fuzz::fuzz_classification(data),
            _ => penumbra_fuzz::fuzz_light(data),
        };
        let start = Instant::now();
        for _ in 0..rounds {
            for s in &seeds {
                run(s);
            }
        }
        let n = rounds * seeds.len();
        let secs = start.elapsed().as_secs_f64();
        println!(
            "{t}: {n} inputs, {:.3} ms an input, {:.0} inputs per second",
            1e3 * secs / n as f64,
            n as f64 / secs
        );
    }
}
