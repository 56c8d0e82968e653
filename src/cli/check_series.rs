//! `penumbra bench`, the check series: what a user of `penumbra check`
//! waits for, from the two texts to the verdict, against the size of the
//! candidate's loops.
//!
//! The workload: one tilted prism of `n` sides (a hull occluder of binary64
//! points) over a floor under a segment light, so the exact penumbra has
//! about `n` vertices and the umbra about `n / 2`. Three candidates per
//! size: the f64 kernel's loops as `penumbra shadow --kernel f64` writes
//! them (simple and convex; within tolerance), the same with two
//! consecutive penumbra and umbra vertices swapped (self-intersecting; out
//! of tolerance, and judged through the slab decomposition and the
//! Hausdorff branch and bound), and the same with every loop's vertices
//! shuffled (badly tangled: about a sixth of all edge pairs cross, so
//! beyond a few dozen vertices the decomposition's crossing limit stops
//! it and the Hausdorff interval comes from the bounded subdivision of the
//! exact region). Each run is `oracle::check_text` on the texts after the scene is
//! read and validated: the exact pairs, the candidate's parsing and every
//! measure (samples included, at the default 1000 per receiver). Scene
//! validation is timed apart.

use penumbra::io::{output, pretty, scene::parse_scene};
use penumbra::oracle::{check_text, Tolerances};
use penumbra::{scene_shadows, Construction, PairOptions, Scene};
use std::time::{Duration, Instant};

/// One size of the series.
pub struct CheckRun {
    /// Sides of the prism.
    pub sides: usize,
    /// Vertices of the exact penumbra and umbra loops.
    pub exact_vertices: (usize, usize),
    /// Reading and validating the scene.
    pub setup: Duration,
    /// The check of the f64 kernel's loops, and whether it passed.
    pub convex: (Duration, bool),
    /// The check of the self-intersecting candidate, and whether it passed.
    pub crossed: (Duration, bool),
    /// The check of the shuffled candidate, and whether it passed.
    pub shuffled: (Duration, bool),
}

/// The scene text of a prism of `n` sides.
fn prism_text(n: usize) -> String {
    let mut pts = Vec::with_capacity(2 * n);
    for (dx, dy, z) in [(0.0, 0.0, 1.0), (0.2, 0.1, 1.5)] {
        for i in 0..n {
            let t = std::f64::consts::TAU * i as f64 / n as f64;
            pts.push(format!(
                "[{:?}, {:?}, {z:?}]",
                0.5 * t.cos() + dx,
                0.5 * t.sin() + dy
            ));
        }
    }
    format!(
        "{{\"format\": \"penumbra-scene/1\",\n \"light\": {{\"q1\": [-1, -0.5, 3], \"q2\": [1.2, 0.4, 3.1]}},\n \
         \"occluders\": [{{\"name\": \"prism\", \"hull\": [{}]}}],\n \
         \"receivers\": [{{\"name\": \"floor\", \"vertices\": [[-5, -5, 0], [5, -5, 0], [5, 5, 0], [-5, 5, 0]]}}]}}\n",
        pts.join(", ")
    )
}

/// The document with every loop's vertex list changed by `change` (and
/// its declared areas, now stale, removed).
fn altered(
    doc: &serde_json::Value,
    mut change: impl FnMut(&mut Vec<serde_json::Value>),
) -> serde_json::Value {
    let mut doc = doc.clone();
    if let Some(pairs) = doc["pairs"].as_array_mut() {
        for p in pairs {
            for region in ["penumbra", "umbra"] {
                let r = &mut p[region];
                if let Some(o) = r.as_object_mut() {
                    o.remove("area_sq");
                    o.remove("area");
                }
                for key in ["vertices", "vertices_f64"] {
                    if let Some(v) = r[key].as_array_mut() {
                        change(v);
                    }
                }
            }
        }
    }
    doc
}

/// Swaps the vertices 1 and 2 of every loop with at least four vertices.
fn crossed(doc: &serde_json::Value) -> serde_json::Value {
    altered(doc, |v| {
        if v.len() >= 4 {
            v.swap(1, 2);
        }
    })
}

/// Shuffles the vertices of every loop (Fisher-Yates on a fixed seed, the
/// same permutation for both vertex lists of a loop).
fn shuffled(doc: &serde_json::Value) -> serde_json::Value {
    let mut seed = 0x9e37_79b9_u64;
    let mut perm: Vec<usize> = Vec::new();
    altered(doc, |v| {
        if perm.len() != v.len() {
            perm = (0..v.len()).collect();
            for i in (1..v.len()).rev() {
                seed ^= seed << 13;
                seed ^= seed >> 7;
                seed ^= seed << 17;
                perm.swap(i, (seed % (i as u64 + 1)) as usize);
            }
        }
        let old = v.clone();
        for (slot, &k) in v.iter_mut().zip(&perm) {
            *slot = old[k].clone();
        }
    })
}

/// The series over `sizes` prism sides. `show` is told what is run.
pub fn check_runs(sizes: &[usize], mut show: impl FnMut(&str)) -> Result<Vec<CheckRun>, String> {
    let mut out = Vec::new();
    for &n in sizes {
        show(&format!("check series {n}: setting up"));
        let text = prism_text(n);
        let t = Instant::now();
        let desc = parse_scene(&text).map_err(|e| e.to_string())?;
        let scene = Scene::from_desc(&desc).map_err(|p| format!("{p:?}"))?;
        let setup = t.elapsed();
        let float: Scene<f64> = scene.convert();
        let pairs = scene_shadows(&float, PairOptions::loops(Construction::HullIntersection))
            .map_err(|e| e.to_string())?;
        let doc = output::shadows_json(&float, &pairs, "f64");
        let tol = Tolerances::default();
        let mut timed = |doc: &serde_json::Value,
                         what: &str|
         -> Result<(Duration, bool, (usize, usize)), String> {
            show(&format!("check series {n}: {what}"));
            let cand = pretty::to_pretty(doc);
            let t = Instant::now();
            let report = check_text(&scene, &cand, &tol).map_err(|e| e.to_string())?;
            let time = t.elapsed();
            let sizes = report
                .pairs
                .first()
                .map(|p| {
                    let v = |l: &Option<penumbra::oracle::LoopReport>| {
                        l.as_ref().map_or(0, |l| l.exact_vertices)
                    };
                    (v(&p.penumbra), v(&p.umbra))
                })
                .unwrap_or((0, 0));
            Ok((time, report.passed(), sizes))
        };
        let (ct, cp, exact_vertices) = timed(&doc, "convex candidate")?;
        let (xt, xp, _) = timed(&crossed(&doc), "self-intersecting candidate")?;
        let (st, sp, _) = timed(&shuffled(&doc), "shuffled candidate")?;
        out.push(CheckRun {
            sides: n,
            exact_vertices,
            setup,
            convex: (ct, cp),
            crossed: (xt, xp),
            shuffled: (st, sp),
        });
    }
    Ok(out)
}

/// Which candidate of the series.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Candidate {
    /// The f64 kernel's loops.
    Convex,
    /// Two vertices swapped.
    Crossed,
    /// Every loop shuffled.
    Shuffled,
}

impl CheckRun {
    /// The time and verdict of one candidate.
    pub fn of(&self, which: Candidate) -> (Duration, bool) {
        match which {
            Candidate::Convex => self.convex,
            Candidate::Crossed => self.crossed,
            Candidate::Shuffled => self.shuffled,
        }
    }
}

/// The least-squares slope of log(check time) against log(exact vertices).
pub fn exponent(runs: &[CheckRun], which: Candidate) -> f64 {
    let pts: Vec<(f64, f64)> = runs
        .iter()
        .map(|r| {
            (
                (r.exact_vertices.0 + r.exact_vertices.1) as f64,
                r.of(which).0.as_secs_f64(),
            )
        })
        .collect();
    crate::plot::slope(&pts)
}

/// The markdown table of the series.
pub fn table(runs: &[CheckRun]) -> String {
    let mut s = String::from(
        "| prism sides | exact vertices (penumbra, umbra) | scene setup (ms) | check, f64 loops (ms) | verdict | check, self-intersecting (ms) | verdict | check, shuffled (ms) | verdict |\n\
         |---:|---:|---:|---:|---|---:|---|---:|---|\n",
    );
    let ms = |d: Duration| format!("{:.1}", d.as_secs_f64() * 1e3);
    let verdict = |p: bool| if p { "pass" } else { "fail" };
    for r in runs {
        s.push_str(&format!(
            "| {} | {}, {} | {} | {} | {} | {} | {} | {} | {} |\n",
            r.sides,
            r.exact_vertices.0,
            r.exact_vertices.1,
            ms(r.setup),
            ms(r.convex.0),
            verdict(r.convex.1),
            ms(r.crossed.0),
            verdict(r.crossed.1),
            ms(r.shuffled.0),
            verdict(r.shuffled.1),
        ));
    }
    s
}
