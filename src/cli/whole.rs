//! `penumbra bench`, whole runs: what a user of `penumbra shadow` waits for,
//! from the scene file's text to the shadows' text, per kernel, split into
//! its four phases:
//!
//! 1. parse: the JSON text to a scene description (`parse_scene`);
//! 2. validate: every scene rule, exactly (`Scene::from_desc`);
//! 3. pairs: the scene in the kernel's numbers and every pair's loops
//!    (`convert`, `scene_shadows`, as the command runs them);
//! 4. output: the `penumbra-shadows/1` document with its exact values, as
//!    text (`shadows_text`).
//!
//! (The command interleaves phases 3 and 4, a chunk of pairs at a time,
//! `scene_shadows_each`; here all pairs are held so that the two phases are
//! timed apart. The work is the same, the memory is not.)
//!
//! The workload is the hull-count series: `n` occluders of 22 vertices with
//! dyadic coordinates binary64 cannot hold (`testing::families::hulls_scene`)
//! over one floor. Generating the scene text is not timed. Each kernel's
//! output is compared with the exact kernel's (the `pairs` of the document,
//! which carry every exact vertex and area).

use penumbra::io::{output, pretty, scene::parse_scene};
use penumbra::kernel::{Filtered, Rational, Scalar};
use penumbra::testing::families::hulls_scene;
use penumbra::{scene_shadows, Construction, PairOptions, Scene};
use std::time::{Duration, Instant};

/// The kernels of a whole run, in order.
pub const KERNELS: [&str; 3] = ["f64", "filtered", "exact"];

/// One scene of the series, run by every kernel.
pub struct WholeRun {
    /// Occluders in the scene.
    pub occluders: usize,
    /// Pairs computed (occluders times receivers).
    pub pairs: usize,
    /// Size of the scene text in bytes.
    pub scene_bytes: usize,
    /// Per kernel, the time of each phase.
    pub times: [[Duration; 4]; 3],
    /// Per kernel, whether its output equals the exact kernel's.
    pub identical: [bool; 3],
}

impl WholeRun {
    /// The whole time of a kernel.
    pub fn total(&self, kernel: usize) -> Duration {
        self.times[kernel].iter().sum()
    }
}

/// One whole run of `text` in the kernel `N`: the phase times and the
/// output document.
fn run<N: Scalar>(text: &str) -> Result<([Duration; 4], serde_json::Value), String> {
    let t = Instant::now();
    let desc = parse_scene(text).map_err(|e| e.to_string())?;
    let parse = t.elapsed();
    let t = Instant::now();
    let scene = Scene::from_desc(&desc).map_err(|p| format!("{p:?}"))?;
    let validate = t.elapsed();
    let t = Instant::now();
    let fast: Scene<N> = scene.convert();
    let pairs = scene_shadows(&fast, PairOptions::loops(Construction::HullIntersection))
        .map_err(|e| e.to_string())?;
    let pairs_time = t.elapsed();
    let t = Instant::now();
    let text_out = output::shadows_text(&fast, &pairs, N::NAME);
    let output_time = t.elapsed();
    drop(text_out);
    // the document again, untimed, for the kernels' comparison
    let doc = output::shadows_json(&fast, &pairs, N::NAME);
    Ok(([parse, validate, pairs_time, output_time], doc))
}

/// The series over `counts` occluders, each kernel once per scene (a whole
/// run is long enough to time alone), in the order f64, filtered, exact.
/// `show` is told what is being run.
pub fn whole_runs(
    counts: &[usize],
    seed: u64,
    mut show: impl FnMut(&str),
) -> Result<Vec<WholeRun>, String> {
    let mut out = Vec::new();
    for &n in counts {
        show(&format!("whole run {n}: generating"));
        let text = pretty::to_pretty(&hulls_scene(n, seed).to_json());
        let mut times = [[Duration::ZERO; 4]; 3];
        let mut docs = Vec::new();
        for (k, name) in KERNELS.iter().enumerate() {
            show(&format!("whole run {n}: {name}"));
            let (t, doc) = match k {
                0 => run::<f64>(&text)?,
                1 => run::<Filtered>(&text)?,
                _ => run::<Rational>(&text)?,
            };
            times[k] = t;
            docs.push(doc);
        }
        let exact = &docs[2]["pairs"];
        let identical = [0, 1, 2].map(|k| &docs[k]["pairs"] == exact);
        let pairs = docs[2]["pairs"].as_array().map_or(0, |a| a.len());
        out.push(WholeRun {
            occluders: n,
            pairs,
            scene_bytes: text.len(),
            times,
            identical,
        });
    }
    Ok(out)
}

/// The scaling exponent of a kernel's whole time: the least-squares slope
/// of log(time) against log(occluders), over the runs with at least `from`
/// occluders.
pub fn exponent(runs: &[WholeRun], kernel: usize, from: usize) -> f64 {
    let pts: Vec<(f64, f64)> = runs
        .iter()
        .filter(|r| r.occluders >= from)
        .map(|r| (r.occluders as f64, r.total(kernel).as_secs_f64()))
        .collect();
    crate::plot::slope(&pts)
}

fn ms(d: Duration) -> String {
    let v = d.as_secs_f64() * 1e3;
    if v >= 100.0 {
        format!("{v:.0}")
    } else if v >= 10.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.2}")
    }
}

/// The markdown table of the series: per scene and kernel, the whole time
/// and its split, and whether the output equals the exact one.
pub fn table(runs: &[WholeRun]) -> String {
    let mut s = String::from(
        "| occluders | pairs | scene text | kernel | whole (ms) | parse | validate | pairs | output | output = exact |\n\
         |---:|---:|---:|---|---:|---:|---:|---:|---:|---|\n",
    );
    for r in runs {
        for (k, name) in KERNELS.iter().enumerate() {
            let t = &r.times[k];
            s += &format!(
                "| {} | {} | {:.1} MB | {} | {} | {} | {} | {} | {} | {} |\n",
                r.occluders,
                r.pairs,
                r.scene_bytes as f64 / 1e6,
                name,
                ms(r.total(k)),
                ms(t[0]),
                ms(t[1]),
                ms(t[2]),
                ms(t[3]),
                if r.identical[k] { "yes" } else { "**no**" },
            );
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_small_series_runs_and_filtered_equals_exact() {
        let runs = whole_runs(&[1, 4], 3, |_| {}).expect("runs");
        assert_eq!(runs.len(), 2);
        assert_eq!(runs[1].occluders, 4);
        assert_eq!(runs[1].pairs, 4);
        // the filtered kernel's output is the exact one, and so is the
        // exact kernel's own
        assert!(runs.iter().all(|r| r.identical[1] && r.identical[2]));
        assert!(table(&runs).contains("| 4 | 4 |"));
    }

    #[test]
    fn exponent_of_a_power_law() {
        let run = |n: usize, secs: f64| WholeRun {
            occluders: n,
            pairs: n,
            scene_bytes: 0,
            times: [[
                Duration::from_secs_f64(secs),
                Duration::ZERO,
                Duration::ZERO,
                Duration::ZERO,
            ]; 3],
            identical: [true; 3],
        };
        // time = n^1.5 / 1000
        let runs: Vec<WholeRun> = [10usize, 100, 1000]
            .iter()
            .map(|&n| run(n, (n as f64).powf(1.5) / 1000.0))
            .collect();
        // (the durations are whole nanoseconds: a relative error near 1e-8)
        assert!((exponent(&runs, 1, 1) - 1.5).abs() < 1e-6);
        assert!(exponent(&runs, 1, 1000).is_nan());
    }
}
