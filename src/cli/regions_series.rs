//! `penumbra bench`, the regions series: the time of `penumbra regions`
//! (`penumbra::regions::scene_regions`, the floor) against the number of
//! occluders k and against the number of vertices n at a fixed k, with the
//! fitted exponents. The series against k ("occluders") is the bench's
//! boxes family (`testing::families::boxes_scene`: k axis-aligned boxes of
//! random size over a floor, a diagonal segment light), so the total
//! complexity is n = 8 k and it measures k and n together. The series
//! against n ("vertices") is [`VERTICES_K`] hulls of m points each
//! (`testing::families::hulls_scene_of`: the same positions, sizes and
//! light for every m), n = k m.
//!
//! Each run is timed on the bench's thread as the least of `reps` runs. A
//! run that fails (a configuration the method does not support) is listed
//! with its error and left out of the fits.

use penumbra::kernel::Rational;
use penumbra::regions::scene_regions;
use penumbra::shadow::PointClass;
use penumbra::Scene;
use std::time::{Duration, Instant};

/// The occluder count of the series against the vertices.
pub const VERTICES_K: usize = 2;

/// One run of the series.
pub struct RegionsRun {
    /// The workload ("occluders" or "vertices").
    pub series: &'static str,
    /// Occluders k.
    pub occluders: usize,
    /// Vertices of all occluders, n.
    pub vertices: usize,
    /// Curves, cells and components of the regions (umbra components
    /// apart), or the error.
    pub outcome: Result<(usize, usize, usize, usize), String>,
    /// The least time of the repetitions.
    pub time: Duration,
}

fn run(
    series: &'static str,
    scene: &Scene<Rational>,
    reps: usize,
    show: &mut impl FnMut(&str),
) -> RegionsRun {
    let occluders = scene.occluders.len();
    let vertices = scene
        .occluders
        .iter()
        .map(|o| o.polyhedron.vertices().len())
        .sum();
    show(&format!(
        "regions series, {series}: {occluders} occluders, {vertices} vertices"
    ));
    let mut best = Duration::MAX;
    let mut outcome = Err(String::from("not run"));
    for _ in 0..reps.max(1) {
        let t = Instant::now();
        let r = scene_regions(scene, Some(0));
        best = best.min(t.elapsed());
        outcome = match r {
            Ok(rs) => {
                let r = &rs[0];
                Ok((
                    r.curves.len(),
                    r.cells.len(),
                    r.components.len(),
                    r.of_class(PointClass::Umbra).count(),
                ))
            }
            Err(e) => Err(e.to_string()),
        };
        if outcome.is_err() {
            break;
        }
    }
    RegionsRun {
        series,
        occluders,
        vertices,
        outcome,
        time: best,
    }
}

/// Boxes scenes of `ks` occluders, then [`VERTICES_K`] hulls of each of
/// `points` points (all from `seed`), each timed as the least of `reps`
/// runs.
pub fn regions_runs(
    ks: &[usize],
    points: &[usize],
    seed: u64,
    reps: usize,
    mut show: impl FnMut(&str),
) -> Result<Vec<RegionsRun>, String> {
    use penumbra::testing::families::{boxes_scene, hulls_scene_of};
    let mut out = Vec::new();
    for &k in ks {
        let scene = Scene::from_desc(&boxes_scene(k, seed)).map_err(|p| format!("{p:?}"))?;
        out.push(run("occluders", &scene, reps, &mut show));
    }
    for &m in points {
        let desc = hulls_scene_of(VERTICES_K, m, seed);
        let scene = Scene::from_desc(&desc).map_err(|p| format!("{p:?}"))?;
        out.push(run("vertices", &scene, reps, &mut show));
    }
    Ok(out)
}

/// The least-squares slope of log(time) against log(k) (series
/// "occluders") or log(n), over the runs that succeeded.
pub fn exponent(runs: &[RegionsRun], series: &str) -> f64 {
    let pts: Vec<(f64, f64)> = runs
        .iter()
        .filter(|r| r.series == series && r.outcome.is_ok())
        .map(|r| {
            let x = if series == "occluders" {
                r.occluders
            } else {
                r.vertices
            };
            (x as f64, r.time.as_secs_f64())
        })
        .collect();
    crate::plot::slope(&pts)
}

/// The markdown table of the series.
pub fn table(runs: &[RegionsRun]) -> String {
    let mut s = String::from(
        "| series | occluders k | vertices n | curves | cells | components (umbra) | time (ms) |\n\
         |---|---:|---:|---:|---:|---:|---:|\n",
    );
    for r in runs {
        let (c, cells, comps) = match &r.outcome {
            Ok((c, cells, comps, umbra)) => (
                c.to_string(),
                cells.to_string(),
                format!("{comps} ({umbra})"),
            ),
            Err(e) => (String::from("-"), String::from("-"), format!("failed: {e}")),
        };
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {:.1} |\n",
            r.series,
            r.occluders,
            r.vertices,
            c,
            cells,
            comps,
            r.time.as_secs_f64() * 1e3
        ));
    }
    s
}
