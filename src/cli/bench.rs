//! `penumbra bench`: speed against error of the three kernels.
//!
//! Workloads (generated deterministically from the seed by
//! `penumbra::testing::families`, in every build):
//!
//! * `size`: one occluder, the exact hull of `n` binary64 points on a sphere
//!   (Fibonacci lattice), over three receivers;
//! * `count`: `n` small random boxes over three receivers;
//! * `family`: the named families of `penumbra::testing::families` (the
//!   hard families, `random`, hulls of random binary64 points, the
//!   non-degenerate case, and the two `classroom` families built from the
//!   orient2d example of Kettner, Mehlhorn, Pion, Schirra and Yap,
//!   "Classroom examples of robustness problems in geometric computations",
//!   Computational Geometry 40 (2008)), drawn from the seed.
//!
//! Every workload is run by the three kernels interleaved, one scene at a
//! time on one thread (the pairs of a scene in the order of
//! `scene_shadows`: occluder views first, then receiver-major pairs); the time
//! per pair is the median over the repetitions, reported as a ratio to the
//! `f64` kernel of the same run. A timed run includes dropping the results,
//! and a run shorter than a second is timed on its immediate repetition (a
//! warm run, as criterion measures), repeated to last at least 2 ms per
//! sample. The outputs of a first, untimed run
//! are compared with the exact kernel's, exactly (rational arithmetic on the
//! binary64 outputs taken as their exact values).

use crate::plot::{median_duration, sci, slope, Frame};
use crate::progress::Steps;
use penumbra::io::output::sqrt_nearest;
use penumbra::kernel::{
    filter_stats, orient2d, reset_filter_stats, Filtered, Point2, Point3, Rational, Scalar, Sign,
};
use penumbra::model::{is_canonical_convex, twice_signed_area};
use penumbra::shadow::intersect_convex;
use penumbra::testing::families::{
    self, sample, sphere_scene, Draw, Family, Rng, CLASSROOM_UNIT as U,
};
use penumbra::{take_pass_stats, Construction, PairOptions, PairShadow, Scene};
use std::fmt::Write as _;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::process::ExitCode;
use std::sync::Mutex;
use std::time::{Duration, Instant};

fn rf(v: f64) -> Rational {
    Rational::from_float(v).unwrap_or_default()
}

/// `count` validated scenes of a family.
pub fn family_scenes(family: Family, count: usize, seed: u64) -> Vec<Scene<Rational>> {
    sample(family, count, seed)
        .iter()
        .map(|g| Scene::from_desc(&g.desc).expect("sample returns valid scenes"))
        .collect()
}

/// `n` small boxes over three receivers (`families::boxes_scene`), validated.
pub fn boxes_scene(n: usize, seed: u64) -> Scene<Rational> {
    Scene::from_desc(&families::boxes_scene(n, seed)).expect("a valid box scene")
}

// ------------------------------------------------------------ running

/// All pairs of a scene in `scene_shadows` order, on this thread.
/// Like `scene_shadows`, a kernel with `UNIT_SCALE` runs on the scene
/// rescaled by a power of two, results scaled back (timed with the rest).
pub fn scene_pairs<N: Scalar>(scene: &Scene<N>) -> Result<Vec<PairShadow<N>>, String> {
    penumbra::at_kernel_scale(scene, scene_pairs_as_given)
}

fn scene_pairs_as_given<N: Scalar>(scene: &Scene<N>) -> Result<Vec<PairShadow<N>>, String> {
    penumbra::scene_pairs(
        scene,
        PairOptions::loops(Construction::HullIntersection),
        false,
    )
    .map_err(|e| e.to_string())
}

enum Outcome<N> {
    Ok(Vec<PairShadow<N>>),
    Err(String),
    Panic(String),
}

static PANIC_MESSAGE: Mutex<Option<String>> = Mutex::new(None);

/// Runs a scene; panics are caught (the hook is silenced in `run`).
fn run_scene<N: Scalar>(scene: &Scene<N>) -> Outcome<N> {
    let r = catch_unwind(AssertUnwindSafe(|| scene_pairs(scene)));
    match r {
        Ok(Ok(p)) => Outcome::Ok(p),
        Ok(Err(e)) => Outcome::Err(e),
        Err(_) => {
            let m = PANIC_MESSAGE.lock().map(|mut g| g.take()).ok().flatten();
            Outcome::Panic(m.unwrap_or_else(|| "panic".into()))
        }
    }
}

/// Runs every scene, keeping the outcomes (untimed: the outputs for the
/// error pass).
fn outcomes<N: Scalar>(scenes: &[Scene<N>]) -> Vec<Outcome<N>> {
    scenes.iter().map(run_scene).collect()
}

/// The time of one run of every scene, each result dropped inside the
/// timing (as a caller pays for it). A run that took less than a second is
/// repeated at once and the repetition is timed: the other kernels ran just
/// before, so the first run finds the caches and the allocator in their
/// state, which costs a fast kernel relatively more than a slow one. A run
/// shorter than [`BATCH`] is repeated enough times to last about that long,
/// and the sample is their mean (a single run of a few microseconds is
/// mostly timer and interrupt noise).
fn timed_run<N: Scalar>(scenes: &[Scene<N>]) -> Duration {
    let runs = |k: u32| {
        let t = Instant::now();
        for _ in 0..k {
            for s in scenes {
                drop(run_scene(s));
            }
        }
        t.elapsed()
    };
    let first = runs(1);
    if first >= Duration::from_secs(1) {
        return first;
    }
    let k = (BATCH.as_secs_f64() / first.as_secs_f64().max(1e-9))
        .ceil()
        .clamp(1.0, 100_000.0) as u32;
    runs(k) / k
}

/// The least duration of one timed sample (see [`timed_run`]).
const BATCH: Duration = Duration::from_millis(2);

// ------------------------------------------------------------ error metrics

/// Errors of one kernel against the exact kernel over a workload.
#[derive(Debug, Clone, Default)]
pub struct Errors {
    /// Scenes compared.
    pub scenes: usize,
    /// Pairs compared.
    pub pairs: usize,
    /// Scenes whose run panicked.
    pub panics: usize,
    /// Scenes whose run returned an error.
    pub failures: usize,
    /// Pairs with a different case label.
    pub wrong_case: usize,
    /// Pairs whose loops have different vertex counts (same label).
    pub topology: usize,
    /// Pairs with a loop that is not canonical convex (or not finite).
    pub invalid: usize,
    /// Pairs with any of the above (failed scenes count all their pairs).
    pub wrong_pairs: usize,
    /// Scenes with at least one wrong pair.
    pub wrong_scenes: usize,
    /// Pairs whose output is not identical to the exact kernel's.
    pub differs: usize,
    /// Worst symmetric vertex distance relative to the loop's magnitude.
    pub worst_vertex: f64,
    /// Worst relative area of the symmetric difference.
    pub worst_area: f64,
    /// First panic or error message.
    pub message: Option<String>,
}

fn abs_q(v: Rational) -> Rational {
    if v.sign() == Sign::Negative {
        -v
    } else {
        v
    }
}

fn area(pts: &[Point2<Rational>]) -> Rational {
    if pts.len() < 3 {
        return Rational::zero();
    }
    abs_q(twice_signed_area(pts))
}

/// Area of the symmetric difference of two canonical convex regions relative
/// to the larger area, exactly: `|A| + |B| - 2 |A n B|` over `max(|A|, |B|)`.
pub fn relative_symmetric_difference(a: &[Point2<Rational>], b: &[Point2<Rational>]) -> f64 {
    let (aa, ab) = (area(a), area(b));
    let inter = if a.len() >= 3 && b.len() >= 3 {
        area(&intersect_convex(b, a))
    } else {
        Rational::zero()
    };
    let two = Rational::from_integer(2.into());
    let sym = aa.clone() + ab.clone() - two * inter;
    let den = if aa > ab { aa } else { ab };
    if den.sign() == Sign::Zero {
        0.0
    } else {
        (sym / den).to_f64()
    }
}

/// Symmetric vertex distance (every vertex of either loop to the other loop's
/// nearest vertex, the worst of these), relative to the exact loop's largest
/// coordinate magnitude. `None` if either loop is empty.
pub fn relative_vertex_distance(a: &[Point3<Rational>], e: &[Point3<Rational>]) -> Option<f64> {
    if a.is_empty() || e.is_empty() {
        return None;
    }
    let f = |p: &Point3<Rational>| [p.x.to_f64(), p.y.to_f64(), p.z.to_f64()];
    let (af, ef): (Vec<[f64; 3]>, Vec<[f64; 3]>) =
        (a.iter().map(f).collect(), e.iter().map(f).collect());
    let d2f =
        |u: &[f64; 3], v: &[f64; 3]| (0..3).map(|i| (u[i] - v[i]) * (u[i] - v[i])).sum::<f64>();
    let d2 = |u: &Point3<Rational>, v: &Point3<Rational>| {
        let d = u.sub(v);
        d.dot(&d)
    };
    let mut worst = Rational::zero();
    for (xs, xf, ys, yf) in [(a, &af, e, &ef), (e, &ef, a, &af)] {
        for (i, x) in xs.iter().enumerate() {
            let j = (0..ys.len())
                .min_by(|&j, &k| d2f(&xf[i], &yf[j]).total_cmp(&d2f(&xf[i], &yf[k])))
                .unwrap_or(0);
            let d = d2(x, &ys[j]);
            if d > worst {
                worst = d;
            }
        }
    }
    let mut scale = Rational::zero();
    for p in e {
        for c in [&p.x, &p.y, &p.z] {
            let m = abs_q(c.clone());
            if m > scale {
                scale = m;
            }
        }
    }
    if scale.sign() == Sign::Zero {
        scale = Rational::one();
    }
    Some(sqrt_nearest(&(worst / (scale.clone() * scale))))
}

fn compare_pair<N: Scalar>(got: &PairShadow<N>, exact: &PairShadow<Rational>, e: &mut Errors) {
    let mut wrong = false;
    if got.case != exact.case {
        e.wrong_case += 1;
        wrong = true;
    }
    let mut topo = false;
    let mut invalid = false;
    let mut identical = got.case == exact.case;
    for (gc, ec, gs, es) in [
        (
            &got.penumbra_chart,
            &exact.penumbra_chart,
            &got.penumbra,
            &exact.penumbra,
        ),
        (
            &got.umbra_chart,
            &exact.umbra_chart,
            &got.umbra,
            &exact.umbra,
        ),
    ] {
        if gc.len() != ec.len() {
            topo = true;
        }
        let (Some(c), Some(s)) = (
            gc.iter()
                .map(Point2::to_rational)
                .collect::<Option<Vec<_>>>(),
            gs.iter()
                .map(Point3::to_rational)
                .collect::<Option<Vec<_>>>(),
        ) else {
            invalid = true;
            identical = false;
            continue;
        };
        if identical && (&s != es || &c != ec) {
            identical = false;
        }
        if let Some(d) = relative_vertex_distance(&s, es) {
            e.worst_vertex = e.worst_vertex.max(d);
        }
        if !is_canonical_convex(&c) {
            invalid = true;
            continue;
        }
        if c != *ec {
            e.worst_area = e.worst_area.max(relative_symmetric_difference(&c, ec));
        }
    }
    if topo && !wrong {
        e.topology += 1;
        wrong = true;
    }
    if invalid {
        e.invalid += 1;
        wrong = true;
    }
    if wrong {
        e.wrong_pairs += 1;
    }
    if !identical {
        e.differs += 1;
    }
}

fn compare<N: Scalar>(got: &[Outcome<N>], exact: &[Outcome<Rational>]) -> Errors {
    let mut e = Errors::default();
    for (g, x) in got.iter().zip(exact) {
        let Outcome::Ok(xp) = x else { continue };
        e.scenes += 1;
        e.pairs += xp.len();
        let before = e.wrong_pairs;
        match g {
            Outcome::Ok(gp) => {
                for (a, b) in gp.iter().zip(xp) {
                    compare_pair(a, b, &mut e);
                }
            }
            Outcome::Err(m) | Outcome::Panic(m) => {
                if matches!(g, Outcome::Panic(_)) {
                    e.panics += 1;
                } else {
                    e.failures += 1;
                }
                e.message.get_or_insert_with(|| m.clone());
                e.wrong_pairs += xp.len();
                e.differs += xp.len();
            }
        }
        if e.wrong_pairs > before {
            e.wrong_scenes += 1;
        }
    }
    e
}

fn self_errors(exact: &[Outcome<Rational>]) -> Errors {
    let mut e = Errors::default();
    for x in exact {
        e.scenes += 1;
        match x {
            Outcome::Ok(p) => e.pairs += p.len(),
            Outcome::Err(m) => {
                e.failures += 1;
                e.message.get_or_insert_with(|| m.clone());
            }
            Outcome::Panic(m) => {
                e.panics += 1;
                e.message.get_or_insert_with(|| m.clone());
            }
        }
    }
    e
}

// ------------------------------------------------------------ workloads

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Group {
    Size,
    Count,
    Family,
}

struct Workload {
    group: Group,
    name: String,
    /// Vertices (size) or occluders (count).
    param: f64,
    scenes: Vec<Scene<Rational>>,
    setup: Duration,
}

impl Workload {
    /// The workload of the scenes `build` makes, its time as the setup.
    fn built(
        group: Group,
        name: String,
        param: f64,
        build: impl FnOnce() -> Vec<Scene<Rational>>,
    ) -> Workload {
        let t = Instant::now();
        let scenes = build();
        Workload {
            group,
            name,
            param,
            scenes,
            setup: t.elapsed(),
        }
    }
}

/// Measurements of one kernel on one workload.
#[derive(Debug, Clone, Default)]
struct KernelResult {
    /// Median time of a whole repetition (all scenes).
    median: Duration,
    errors: Errors,
    /// Filter decisions (by interval, not by interval), filtered kernel only.
    stats: (u64, u64),
    /// Pairs (certified by the first pass, redone by the second), filtered
    /// kernel only (`penumbra::take_pass_stats`).
    passes: (u64, u64),
    /// Output chart coordinates of the first run: (count, already evaluated
    /// exactly, largest DAG depth), filtered kernel only.
    outputs: (usize, usize, u32),
}

struct Measured {
    group: Group,
    name: String,
    param: f64,
    scenes: usize,
    pairs: usize,
    vertices: usize,
    setup: Duration,
    /// f64, filtered, exact.
    k: [KernelResult; 3],
}

const KERNELS: [&str; 3] = ["f64", "filtered", "exact"];

struct Config {
    quick: bool,
    /// The report path (for the report's own header).
    report: String,
    seed: u64,
    sizes: Vec<usize>,
    counts: Vec<usize>,
    family_scenes: usize,
    classroom_scenes: usize,
    /// Occluder counts of the whole-run series (`crate::whole`).
    whole: Vec<usize>,
    /// Prism sides of the check series (`crate::check_series`).
    check: Vec<usize>,
    /// Occluder counts of the regions series (`crate::regions_series`),
    /// and its repetitions.
    regions_k: Vec<usize>,
    /// Points per hull of the regions series against the vertices.
    regions_m: Vec<usize>,
    regions_reps: usize,
    /// Target wall time of the repetitions of one workload.
    budget: Duration,
    min_reps: usize,
    max_reps: usize,
}

impl Config {
    fn new(quick: bool, seed: u64) -> Config {
        if quick {
            Config {
                quick,
                report: String::new(),
                seed,
                sizes: vec![8, 64, 256],
                counts: vec![1, 10, 100],
                family_scenes: 4,
                classroom_scenes: 32,
                whole: vec![1, 10, 100],
                check: vec![10, 100],
                regions_k: vec![1, 2, 3],
                regions_m: vec![6, 12],
                regions_reps: 1,
                budget: Duration::from_millis(150),
                min_reps: 3,
                max_reps: 7,
            }
        } else {
            Config {
                quick,
                report: String::new(),
                seed,
                sizes: vec![8, 32, 100, 316, 1000, 3162, 10000],
                counts: vec![1, 10, 100, 1000, 10000],
                family_scenes: 40,
                classroom_scenes: 2048,
                whole: vec![1, 10, 100, 400, 1000, 10000],
                check: vec![10, 32, 100, 316, 1000],
                regions_k: vec![1, 2, 3, 4, 6, 8],
                regions_m: vec![6, 10, 16, 22, 32],
                regions_reps: 3,
                budget: Duration::from_secs(4),
                min_reps: 3,
                max_reps: 21,
            }
        }
    }
}

// ------------------------------------------------------------ measuring

fn measure(w: Workload, cfg: &Config, progress: &mut Steps) -> Measured {
    let label = format!("{} {}", group_name(w.group), w.name);
    progress.show(0.0, &format!("{label}: converting"));
    let exact = &w.scenes;
    let filtered: Vec<Scene<Filtered>> = exact.iter().map(|s| s.convert()).collect();
    let float: Vec<Scene<f64>> = exact.iter().map(|s| s.convert()).collect();
    let pairs: usize = exact
        .iter()
        .map(|s| s.occluders.len() * s.receivers.len())
        .sum();
    let vertices = exact
        .iter()
        .flat_map(|s| s.occluders.iter())
        .map(|o| o.polyhedron.vertices().len())
        .max()
        .unwrap_or(0);
    let mut times: [Vec<Duration>; 3] = Default::default();
    // A first, untimed run of each kernel: the outputs for the error pass,
    // the filter counters, and the length of a round.
    let t = Instant::now();
    progress.show(0.0, &format!("{label}: f64"));
    let out_f = outcomes(&float);
    progress.show(0.05, &format!("{label}: filtered"));
    reset_filter_stats();
    take_pass_stats();
    let out_l = outcomes(&filtered);
    let (stats, passes) = (filter_stats(), take_pass_stats());
    progress.show(0.2, &format!("{label}: exact"));
    let out_e = outcomes(exact);
    let round = t.elapsed();
    // (a timed run of a short round is two runs)
    let reps = if round.is_zero() {
        cfg.max_reps
    } else {
        ((cfg.budget.as_secs_f64() / (2.0 * round.as_secs_f64())) as usize)
            .clamp(cfg.min_reps, cfg.max_reps)
    };
    for rep in 0..reps {
        progress.show(
            0.3 + 0.5 * rep as f64 / reps as f64,
            &format!("{label}: rep {}/{reps}", rep + 1),
        );
        for j in 0..3 {
            match (rep + j) % 3 {
                0 => times[0].push(timed_run(&float)),
                1 => times[1].push(timed_run(&filtered)),
                _ => times[2].push(timed_run(exact)),
            }
        }
    }
    progress.show(0.85, &format!("{label}: errors"));
    let outputs = output_evaluation(&out_l);
    let errors = [
        compare(&out_f, &out_e),
        compare(&out_l, &out_e),
        self_errors(&out_e),
    ];
    drop((out_f, out_l, out_e));
    let mut k: [KernelResult; 3] = Default::default();
    for (i, kr) in k.iter_mut().enumerate() {
        kr.median = median_duration(&times[i]);
        kr.errors = errors[i].clone();
    }
    k[1].stats = stats;
    k[1].passes = passes;
    k[1].outputs = outputs;
    progress.step(&label);
    Measured {
        group: w.group,
        name: w.name,
        param: w.param,
        scenes: exact.len(),
        pairs,
        vertices,
        setup: w.setup,
        k,
    }
}

fn group_name(g: Group) -> &'static str {
    match g {
        Group::Size => "size",
        Group::Count => "count",
        Group::Family => "family",
    }
}

/// Per-pair time in microseconds.
fn per_pair(m: &Measured, k: usize) -> f64 {
    m.k[k].median.as_secs_f64() * 1e6 / m.pairs.max(1) as f64
}

fn ratio(m: &Measured, k: usize) -> f64 {
    let f = m.k[0].median.as_secs_f64();
    if f > 0.0 {
        m.k[k].median.as_secs_f64() / f
    } else {
        f64::NAN
    }
}

// ------------------------------------------------------------ probes

/// The predicate alone on the classroom grid: `(wrong, of which opposite sign)`
/// for the three evaluation orders of orient(p, q, r).
fn classroom_predicate() -> [(&'static str, usize, usize); 3] {
    let mut out = [
        ("orient2d(p, q, r)", 0, 0),
        ("orient2d(q, r, p)", 0, 0),
        ("orient2d(r, p, q)", 0, 0),
    ];
    let pf = |x: f64, y: f64| Point2::new(x, y);
    let pe = |x: f64, y: f64| Point2::new(rf(x), rf(y));
    for x in 0..256 {
        for y in 0..256 {
            let p = (0.5 + x as f64 * U, 0.5 + y as f64 * U);
            let pts = [p, (12.0, 12.0), (24.0, 24.0)];
            for (k, o) in out.iter_mut().enumerate() {
                let (a, b, c) = (pts[k], pts[(k + 1) % 3], pts[(k + 2) % 3]);
                let f = orient2d(&pf(a.0, a.1), &pf(b.0, b.1), &pf(c.0, c.1));
                let e = orient2d(&pe(a.0, a.1), &pe(b.0, b.1), &pe(c.0, c.1));
                if f != e {
                    o.1 += 1;
                    if f == e.flip() && e != Sign::Zero {
                        o.2 += 1;
                    }
                }
            }
        }
    }
    out
}

/// The same binary64 points as `Filtered` values.
fn filtered_points(pf: &[Point2<f64>]) -> Vec<Point2<Filtered>> {
    pf.iter()
        .map(|p| {
            Point2::new(
                Filtered::from_rational(&rf(p.x)),
                Filtered::from_rational(&rf(p.y)),
            )
        })
        .collect()
}

/// Time of one `orient2d` on three binary64 points (random, in [-4, 4]^2),
/// in ns: (f64, filtered).
fn orient_probe(seed: u64) -> (f64, f64) {
    let mut r = Rng::new(seed, "orient-probe");
    let pf: Vec<Point2<f64>> = (0..3000)
        .map(|_| Point2::new(r.unit(-4.0, 4.0), r.unit(-4.0, 4.0)))
        .collect();
    let pl = filtered_points(&pf);
    fn time<N: Scalar>(pts: &[Point2<N>]) -> f64 {
        let mut ts = Vec::new();
        for _ in 0..7 {
            let t = Instant::now();
            for c in pts.chunks_exact(3) {
                std::hint::black_box(orient2d(&c[0], &c[1], &c[2]));
            }
            ts.push(t.elapsed());
        }
        median_duration(&ts).as_secs_f64() * 1e9 / (pts.len() / 3) as f64
    }
    (time(&pf), time(&pl))
}

/// Time of `twice_signed_area` (as used by `simplify_convex` on every clip
/// step) on an n-gon of binary64 points: (n, f64 ns, filtered ns, DAG depth
/// of the filtered sum).
fn area_probe(quick: bool) -> Vec<(usize, f64, f64, u32)> {
    let sizes: &[usize] = if quick {
        &[16, 64, 256]
    } else {
        &[8, 16, 32, 48, 64, 128, 256, 1024]
    };
    sizes
        .iter()
        .map(|&n| {
            let pf: Vec<Point2<f64>> = (0..n)
                .map(|i| {
                    let a = i as f64 * std::f64::consts::TAU / n as f64;
                    Point2::new(3.0 * a.cos() + 0.1, 3.0 * a.sin() - 0.2)
                })
                .collect();
            let pl = filtered_points(&pf);
            let reps = (20_000 / n).max(5);
            let time = |f: &mut dyn FnMut() -> Sign| {
                let mut ts = Vec::new();
                for _ in 0..5 {
                    let t = Instant::now();
                    for _ in 0..reps {
                        std::hint::black_box(f());
                    }
                    ts.push(t.elapsed() / reps as u32);
                }
                median_duration(&ts).as_secs_f64() * 1e9
            };
            let tf = time(&mut || twice_signed_area(std::hint::black_box(&pf)).sign());
            let tl = time(&mut || twice_signed_area(std::hint::black_box(&pl)).sign());
            let depth = twice_signed_area(&pl).depth();
            (n, tf, tl, depth)
        })
        .collect()
}

// ------------------------------------------------------------ report

fn fmt_us(v: f64) -> String {
    if v >= 1000.0 {
        format!("{:.0}", v)
    } else if v >= 10.0 {
        format!("{:.1}", v)
    } else {
        format!("{:.2}", v)
    }
}

/// The items joined by commas, or "none" for no items (the report's lists).
fn list_or_none(items: &[String]) -> String {
    if items.is_empty() {
        "none".to_string()
    } else {
        items.join(", ")
    }
}

fn fmt_ratio(v: f64) -> String {
    if v >= 100.0 {
        format!("{v:.0}x")
    } else {
        format!("{v:.1}x")
    }
}

/// How many constructed output coordinates of the filtered kernel (those not
/// known to be a binary64 value) were already evaluated exactly (forced by an
/// undecided sign or by the depth cap), and the largest DAG depth among them.
fn output_evaluation(out: &[Outcome<Filtered>]) -> (usize, usize, u32) {
    let (mut n, mut ev, mut depth) = (0, 0, 0);
    for o in out {
        let Outcome::Ok(pairs) = o else { continue };
        for p in pairs {
            for q in p.penumbra_chart.iter().chain(&p.umbra_chart) {
                for c in [&q.x, &q.y] {
                    let (lo, hi) = c.interval();
                    if lo == hi {
                        continue; // a binary64 value: an input, or exact
                    }
                    n += 1;
                    ev += c.is_evaluated() as usize;
                    depth = depth.max(c.depth());
                }
            }
        }
    }
    (n, ev, depth)
}

fn evaluated_share(m: &Measured) -> String {
    let (n, ev, d) = m.k[1].outputs;
    if n == 0 {
        "-".into()
    } else {
        format!("{:.0}% (depth {d})", 100.0 * ev as f64 / n as f64)
    }
}

/// `part` as a percentage of `total` with `digits` decimals, `-` for none.
fn percent(part: u64, total: u64, digits: usize) -> String {
    if total == 0 {
        "-".into()
    } else {
        format!("{:.*}%", digits, 100.0 * part as f64 / total as f64)
    }
}

fn first_pass_share(m: &Measured) -> String {
    let (a, b) = m.k[1].passes;
    percent(a, a + b, 0)
}

fn exact_share(m: &Measured) -> String {
    let (a, b) = m.k[1].stats;
    percent(b, a + b, 2)
}

fn err_cell(e: &Errors) -> String {
    let mut parts = Vec::new();
    if e.wrong_case > 0 {
        parts.push(format!("{} case", e.wrong_case));
    }
    if e.topology > 0 {
        parts.push(format!("{} topo", e.topology));
    }
    if e.invalid > 0 {
        parts.push(format!("{} invalid", e.invalid));
    }
    if e.panics > 0 {
        parts.push(format!("{} panic", e.panics));
    }
    if e.failures > 0 {
        parts.push(format!("{} error", e.failures));
    }
    if parts.is_empty() {
        "0".into()
    } else {
        parts.join(", ")
    }
}

struct Verdict {
    random_worst: (f64, String),
    family_worst: (f64, String),
    random_ok: bool,
    family_ok: bool,
    bugs: Vec<String>,
}

impl Verdict {
    /// The two speed targets, each as (long description, short one, met,
    /// worst ratio and where), for the report and the summary.
    fn targets(&self) -> [(&'static str, &'static str, bool, &(f64, String)); 2] {
        [
            (
                "Filtered within 3x of f64 per pair on non-degenerate random scenes (the `random` family, the sphere hulls, the box counts)",
                "target filtered <= 3x f64 on random scenes",
                self.random_ok,
                &self.random_worst,
            ),
            (
                "Filtered never more than 50x f64 on any hard family",
                "target filtered <= 50x f64 on hard families",
                self.family_ok,
                &self.family_worst,
            ),
        ]
    }
}

fn verdict(ms: &[Measured]) -> Verdict {
    let mut random_worst = (0.0f64, String::new());
    let mut family_worst = (0.0f64, String::new());
    let mut bugs = Vec::new();
    for m in ms {
        let r = ratio(m, 1);
        let nondegenerate = m.group != Group::Family || m.name == "random";
        let label = format!("{} {}", group_name(m.group), m.name);
        if nondegenerate && r > random_worst.0 {
            random_worst = (r, label.clone());
        }
        if m.group == Group::Family && m.name != "random" && r > family_worst.0 {
            family_worst = (r, label.clone());
        }
        let (l, x) = (&m.k[1].errors, &m.k[2].errors);
        if l.differs > 0 || l.panics > 0 || l.failures > 0 {
            bugs.push(format!(
                "{label}: filtered differs from exact on {} of {} pairs ({} panics, {} errors){}",
                l.differs,
                l.pairs,
                l.panics,
                l.failures,
                l.message
                    .as_ref()
                    .map(|s| format!(": {s}"))
                    .unwrap_or_default()
            ));
        }
        if x.panics > 0 || x.failures > 0 {
            bugs.push(format!(
                "{label}: exact kernel failed on {} scenes ({} panics){}",
                x.panics + x.failures,
                x.panics,
                x.message
                    .as_ref()
                    .map(|s| format!(": {s}"))
                    .unwrap_or_default()
            ));
        }
    }
    Verdict {
        random_ok: random_worst.0 <= 3.0,
        family_ok: family_worst.0 <= 50.0,
        random_worst,
        family_worst,
        bugs,
    }
}

fn table(ms: &[Measured], group: Group, out: &mut String) {
    let _ = writeln!(
        out,
        "| workload | scenes | pairs | f64 µs/pair | filtered | exact | filtered: first pass | filtered: undecided signs | filtered: outputs evaluated | f64 wrong pairs | f64 errors | f64 worst vertex distance | f64 worst area error | filtered = exact |"
    );
    let _ = writeln!(
        out,
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|---:|---|"
    );
    for m in ms.iter().filter(|m| m.group == group) {
        let (f, l) = (&m.k[0].errors, &m.k[1].errors);
        let name = match group {
            Group::Size => format!("{} vertices", m.vertices),
            Group::Count => format!("{} boxes", m.param),
            Group::Family => m.name.clone(),
        };
        let same = if l.differs == 0 && l.panics == 0 && l.failures == 0 {
            "yes".to_string()
        } else {
            format!("**no: {} pairs**", l.differs)
        };
        let _ = writeln!(
            out,
            "| {name} | {} | {} | {} | {} | {} | {} | {} | {} | {} ({} scenes) | {} | {} | {} | {same} |",
            m.scenes,
            m.pairs,
            fmt_us(per_pair(m, 0)),
            fmt_ratio(ratio(m, 1)),
            fmt_ratio(ratio(m, 2)),
            first_pass_share(m),
            exact_share(m),
            evaluated_share(m),
            f.wrong_pairs,
            f.wrong_scenes,
            err_cell(f),
            sci(f.worst_vertex, 1),
            sci(f.worst_area, 1),
        );
    }
}

fn svg_plot(ms: &[Measured]) -> String {
    let (w, h) = (800.0, 460.0);
    let (l, r, t, b) = (105.0, 170.0, 20.0, 50.0);
    let pts: Vec<(f64, f64, usize, String)> = ms
        .iter()
        .flat_map(|m| {
            (0..3).map(move |k| {
                let e = &m.k[k].errors;
                let y = if k == 2 {
                    -19.0
                } else if e.panics + e.failures + e.invalid > 0 {
                    1.0
                } else if e.worst_area == 0.0 {
                    -19.0
                } else {
                    e.worst_area.log10().clamp(-18.0, 0.0)
                };
                let label = format!("{} {} ({})", group_name(m.group), m.name, KERNELS[k]);
                (per_pair(m, k).max(1e-3).log10(), y, k, label)
            })
        })
        .collect();
    let xmin = pts
        .iter()
        .map(|p| p.0)
        .fold(f64::INFINITY, f64::min)
        .floor();
    let xmax = pts
        .iter()
        .map(|p| p.0)
        .fold(f64::NEG_INFINITY, f64::max)
        .ceil()
        .max(xmin + 1.0);
    let (ymin, ymax) = (-19.5, 1.5);
    let sx = |x: f64| l + (x - xmin) / (xmax - xmin) * (w - l - r);
    let sy = |y: f64| t + (ymax - y) / (ymax - ymin) * (h - t - b);
    let colors = ["#d62728", "#1f77b4", "#2ca02c"];
    let frame = Frame { w, h, l, r, t, b };
    let mut s = String::new();
    frame.open(&mut s);
    for xi in (xmin as i64)..=(xmax as i64) {
        frame.x_tick(&mut s, sx(xi as f64), &format!("1e{xi}"));
    }
    for yi in (-18..=0).step_by(3) {
        frame.y_tick(&mut s, sy(yi as f64), &format!("1e{yi}"), "stroke=\"#ddd\"");
    }
    for (yv, text) in [(-19.0, "0 (exact)"), (1.0, "invalid/failed")] {
        let style = "stroke=\"#999\" stroke-dasharray=\"4 3\"";
        frame.y_tick(&mut s, sy(yv), text, style);
    }
    frame.x_label(&mut s, "time per pair (µs, median, log scale)");
    frame.y_label(
        &mut s,
        14.0,
        "worst relative area error of the symmetric difference",
    );
    for (x, y, k, label) in &pts {
        let _ = writeln!(
            s,
            "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"4\" fill=\"{}\" fill-opacity=\"0.6\"><title>{label}</title></circle>",
            sx(*x),
            sy(*y),
            colors[*k]
        );
    }
    for (k, name) in KERNELS.iter().enumerate() {
        let y = t + 20.0 + 18.0 * k as f64;
        let _ = writeln!(
            s,
            "<circle cx=\"{:.1}\" cy=\"{y:.1}\" r=\"5\" fill=\"{}\"/><text x=\"{:.1}\" y=\"{:.1}\">{name}</text>",
            w - r + 20.0,
            colors[k],
            w - r + 30.0,
            y + 4.0
        );
    }
    let _ = writeln!(
        s,
        "<text x=\"{:.1}\" y=\"{:.1}\">one point per workload</text>",
        w - r + 14.0,
        t + 84.0
    );
    let _ = writeln!(s, "</svg>");
    s
}

#[allow(clippy::too_many_arguments)]
fn report_markdown(
    cfg: &Config,
    ms: &[Measured],
    whole: &[crate::whole::WholeRun],
    checks: &[crate::check_series::CheckRun],
    regions: &[crate::regions_series::RegionsRun],
    v: &Verdict,
    pred: &[(&str, usize, usize); 3],
    probe: &[(usize, f64, f64, u32)],
    op: (f64, f64),
    svg_name: &str,
    wall: Duration,
) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "# Speed against error of the three kernels\n");
    let _ = writeln!(
        o,
        "Generated by `penumbra bench --report {}{} --seed {}` ({} mode, {:.0} s wall time). \
         Machine: {} cores, shared and noisy (other jobs run beside it), so ratios measured in the same run matter, \
         not absolute times. Each workload is run by the three kernels interleaved, one scene at a time on one thread \
         (occluder views, then every pair, in the order of `scene_shadows`, with `PairOptions::loops(Construction::HullIntersection)`: the clipped loops, without the unclipped detail); \
         time per pair is the median of the repetitions (at least {}), ratios are to the f64 kernel of the same run. \
         A timed run includes dropping its results; a run shorter than a second is timed on its immediate repetition, \
         so that it finds warm caches as in a criterion loop, and a run shorter than 2 ms is repeated to last about 2 ms \
         (the sample is the mean). Earlier versions timed first runs after the other kernels, which slowed the fast \
         kernels most and understated the ratios to f64 by up to a third, and then single runs of a few microseconds \
         on the smallest workloads, whose noise moved their ratios by up to 0.5x.\n",
        cfg.report,
        if cfg.quick { " --quick" } else { "" },
        cfg.seed,
        if cfg.quick { "quick" } else { "full" },
        wall.as_secs_f64(),
        std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1),
        cfg.min_reps
    );
    let _ = writeln!(o, "## Targets\n");
    for (long, _, ok, (worst, at)) in v.targets() {
        let met = if ok { "met" } else { "not met" };
        let _ = writeln!(
            o,
            "* {long}: **{met}**, worst {} ({at}).",
            fmt_ratio(*worst)
        );
    }
    if v.bugs.is_empty() {
        let _ = writeln!(
            o,
            "* The filtered kernel's output was identical to the exact kernel's on every pair, and neither panicked or failed."
        );
    } else {
        for b in &v.bugs {
            let _ = writeln!(o, "* **Bug:** {b}");
        }
    }
    let _ = writeln!(o);
    // Where the time goes.
    let _ = writeln!(o, "### Where the filtered kernel's time goes\n");
    let op_ratio = op.1 / op.0.max(1e-9);
    let _ = writeln!(
        o,
        "Measured by probes in this run (medians of repeated runs) and by the counters of the filtered kernel:\n\n\
         1. **Every operation.** The filtered pipeline runs each pair twice at most. The first pass uses `Probe`s: \
         certified binary64 enclosures alone, no DAG, no allocation; when every decision in it was certain (column *first pass*), \
         it took the exact kernel's branches, and its result is kept, with each exact value deferred to a \
         recomputation of that pair on demand (one reference count per value: converting the values and dropping them, \
         atomic counts included, and the scene copies: about a twentieth of a pair of the small sphere hulls in a hot loop, since pairs \
         hand out their clipped loops alone, half the values they had with the unclipped detail). Otherwise the second pass redoes the \
         pair in `Filtered` values (and the occluder's later pairs skip the first pass). Probes are centre-radius \
         pairs of 16 bytes (branch-free arithmetic; exact binary64 results stay exact; 2x2 determinants, dot products \
         and `a + b c` of inexact values get one radius each), and a coordinate of a central projection \
         fixed by binary64 inputs carries a tag naming them, so the ties of box vertices' images are decided in the \
         first pass too. Either way each operation costs several where f64 does one instruction: \
         in the first pass a centre and a radius; in the second an outward-rounded interval (the rounded bound \
         stepped out by `|x| 2^-52 + 2^-1074`, at least one ulp; sums and products of binary64 values that are exact \
         stay points) and, unless the result is a binary64 point, one reference-counted DAG node. Frequent expressions are one node each: 2x2 determinants, dot products, `a + b c`, \
         and whole constructions (a line intersection or a central projection is one shared record, one node per \
         coordinate). The orientation predicates build no nodes (Shewchuk's static error bound on binary64 points, \
         intervals otherwise), yet one `orient2d` on three binary64 points costs {:.1} ns in f64 and {:.0} ns in the \
         filtered kernel ({}), although the intervals decide it.{}\n",
        op.0,
        op.1,
        fmt_ratio(op_ratio),
        if op_ratio > 3.0 {
            " A whole pair comes much closer than this factor, because much of its time (allocation, control flow, the hash maps of the silhouette) is the same in both kernels."
        } else {
            ""
        }
    );
    let ratio_of = |p: &(usize, f64, f64, u32)| p.2 / p.1.max(1e-9);
    let (first, last) = (probe.first(), probe.last());
    let growth = match (first, last) {
        (Some(a), Some(b)) => ratio_of(b) / ratio_of(a),
        _ => 1.0,
    };
    let worst_eval = ms
        .iter()
        .filter(|m| m.group == Group::Size)
        .map(|m| {
            let (n, ev, _) = m.k[1].outputs;
            (ev as f64 / n.max(1) as f64, m.vertices)
        })
        .fold((0.0, 0), |a, b| if b.0 > a.0 { b } else { a });
    let _ = writeln!(
        o,
        "2. **Expression depth.** `intersect_convex` (Sutherland-Hodgman) builds every new vertex as the intersection \
         of two *original* edge lines, so output coordinates have constant depth (column *outputs evaluated*: the \
         largest depth in brackets) instead of a depth growing with the number of clipping steps; with growing depth \
         the intervals widened, signs went undecided and deep DAGs were evaluated in rationals (up to 79% of the \
         outputs on the sphere hulls, 375x f64, before this change). The DAG is evaluated and dropped with explicit \
         stacks; a node deeper than 2^16 is evaluated at once. The column shows the share of output coordinates that \
         ended evaluated in rationals (because a sign on them was undecided): {} on the sphere hulls. `simplify_convex` takes a convex cycle's orientation from one turn, not from the sign of its area; \
         that sum alone (`twice_signed_area`), on an n-gon \
         of binary64 points (leaves, so only the sum's own depth counts), against f64 (the ratio grows {:.1}x from the \
         smallest to the largest n{}):\n",
        if worst_eval.0 > 0.0 {
            format!("up to {:.0}% ({} vertices)", 100.0 * worst_eval.0, worst_eval.1)
        } else {
            "none".to_string()
        },
        growth,
        if growth > 5.0 {
            ": past the cap the sum is evaluated exactly"
        } else {
            ": no cliff at the depth cap for the sum itself"
        }
    );
    let _ = writeln!(
        o,
        "| n | f64 ns | filtered ns | ratio | DAG depth of the sum |"
    );
    let _ = writeln!(o, "|---:|---:|---:|---:|---:|");
    for p in probe {
        let _ = writeln!(
            o,
            "| {} | {:.0} | {:.0} | {} | {} |",
            p.0,
            p.1,
            p.2,
            fmt_ratio(ratio_of(p)),
            p.3
        );
    }
    let high: Vec<String> = ms
        .iter()
        .filter_map(|m| {
            let (a, b) = m.k[1].stats;
            let share = b as f64 / (a + b).max(1) as f64;
            (share > 0.2).then(|| format!("`{}` {:.0}%", m.name, 100.0 * share))
        })
        .collect();
    let _ = writeln!(
        o,
        "\n3. **Undecided signs.** The column *undecided* of the tables below is the share of sign decisions that the \
         intervals could not decide and that went to the exact values (or, for `orient3d` on binary64 inputs, to the \
         adaptive predicate). Above 20% on: {}. On `huge-tiny` (coordinates near 2^±400) the products of the \
         predicates would overflow or underflow binary64 and the intervals would decide nothing, so the filtered shadow \
         pipeline computes such scenes on a copy rescaled by a power of two (exact; results scaled back, identical). A \
         scene that mixes huge and tiny coordinates would still fall back.\n\n\
         4. **Exact fallbacks.** An undecided sign is decided on unreduced dyadic fractions (`num 2^e / odd`, no gcd; \
         reduced to a rational once, when a value leaves the kernel), which made the exact fallbacks of the \
         critical-umbra and classroom families 3-4x cheaper than with reduced rationals. Ties that hold by construction \
         are recognised without them: the same coordinate of two central projections from the same point whose \
         sources share that coordinate and their height over the plane (box vertices), the known coordinate of a \
         meet with an axis-parallel line, and points told apart by one coordinate before the other is compared.\n",
        list_or_none(&high)
    );
    // Tables.
    for (g, title, what) in [
        (
            Group::Size,
            "Occluder size",
            "One occluder, the exact hull of binary64 points on a unit sphere (Fibonacci lattice), over three receivers (a floor and two tiles cutting the shadows).",
        ),
        (
            Group::Count,
            "Occluder count",
            "Small random boxes (coordinates multiples of 1/64) between the floor and the light, over three receivers.",
        ),
        (
            Group::Family,
            "Hard families",
            "Scenes of the named families (src/testing/families.rs: the one generator behind `penumbra gen` and the proptest strategies, here drawn from the seed), each over a floor and a tile; `random` is the non-degenerate reference; `classroom-a`/`-b` are described under numerical stability.",
        ),
    ] {
        let _ = writeln!(o, "## {title}\n\n{what}\n");
        table(ms, g, &mut o);
        let _ = writeln!(o);
        if g != Group::Family {
            let setup: Vec<String> = ms
                .iter()
                .filter(|m| m.group == g)
                .map(|m| format!("{:.1} s", m.setup.as_secs_f64()))
                .collect();
            let _ = writeln!(
                o,
                "Scene setup (hull construction and validation, not timed above): {}.\n",
                setup.join(", ")
            );
        }
    }
    let _ = writeln!(
        o,
        "Columns: *filtered*, *exact*: median time per pair as a ratio to f64. *first pass*: share of the filtered kernel's pairs \
         that its interval-only first pass certified (the others were redone with the exact DAG; after one pair of an occluder \
         was redone, its later pairs skip the first pass). *undecided*: share of the filtered kernel's sign \
         decisions (of both passes) that the intervals could not decide (exact or adaptive-predicate fallback). *outputs evaluated*: share of the \
         filtered kernel's constructed output chart coordinates (not binary64 values) whose exact value had been computed by the end of the run (by an undecided sign, \
         or eagerly at the depth cap, which the decision counters do not count), and the largest DAG depth among them. *f64 wrong pairs*: pairs with a wrong case \
         label, a loop whose vertex count differs from the exact loop's (*topo*), an invalid loop (not canonical convex in exact \
         arithmetic, or not finite), or from a run that panicked or failed. *worst vertex distance*: over both loops of every pair, \
         the largest distance from a vertex of either loop (f64, exact) to the nearest vertex of the other, relative to the largest \
         coordinate magnitude of the exact loop. *worst area error*: area of the symmetric difference `|A| + |B| - 2|A ∩ B|` over \
         `max(|A|, |B|)`, computed exactly (A ∩ B by `intersect_convex` in rationals on the f64 loop taken as its exact value), \
         for valid loops only. *filtered = exact*: the filtered loops and labels are identical to the exact ones.\n"
    );
    // Scaling.
    let _ = writeln!(o, "## Scaling exponents\n");
    let _ = writeln!(
        o,
        "Least-squares slope of log time against log size: time per pair against occluder vertices, and time of the whole scene against occluder count.\n"
    );
    let _ = writeln!(o, "| | f64 | filtered | exact |");
    let _ = writeln!(o, "|---|---:|---:|---:|");
    for (g, label) in [
        (Group::Size, "time per pair ~ vertices^e"),
        (Group::Count, "scene time ~ occluders^e"),
    ] {
        let cells: Vec<String> = (0..3)
            .map(|k| {
                let pts: Vec<(f64, f64)> = ms
                    .iter()
                    .filter(|m| m.group == g)
                    .map(|m| {
                        let x = if g == Group::Size {
                            m.vertices as f64
                        } else {
                            m.param
                        };
                        (x, m.k[k].median.as_secs_f64() / m.scenes.max(1) as f64)
                    })
                    .collect();
                format!("{:.2}", slope(&pts))
            })
            .collect();
        let _ = writeln!(o, "| {label} | {} |", cells.join(" | "));
    }
    let _ = writeln!(o);
    // Stability.
    whole_section(&mut o, whole);
    check_section(&mut o, checks);
    regions_section(&mut o, regions);
    let _ = writeln!(o, "## Numerical stability\n");
    let _ = writeln!(
        o,
        "Families where the f64 kernel gives a wrong topology (wrong case label, different vertex count, invalid loop, panic or \
         failure) on at least one pair, against the filtered kernel on the same scenes:\n"
    );
    let _ = writeln!(
        o,
        "| family | f64 wrong scenes | f64 wrong pairs | f64 worst vertex distance | f64 worst area error | filtered wrong pairs |"
    );
    let _ = writeln!(o, "|---|---:|---:|---:|---:|---:|");
    let mut clean = Vec::new();
    for m in ms {
        let (f, l) = (&m.k[0].errors, &m.k[1].errors);
        let label = match m.group {
            Group::Family => m.name.clone(),
            _ => format!("{} {}", group_name(m.group), m.param),
        };
        if f.wrong_pairs == 0 {
            if m.group == Group::Family {
                clean.push(label);
            }
            continue;
        }
        let _ = writeln!(
            o,
            "| {label} | {} of {} ({:.1}%) | {} of {} | {} | {} | {} |",
            f.wrong_scenes,
            f.scenes,
            100.0 * f.wrong_scenes as f64 / f.scenes.max(1) as f64,
            f.wrong_pairs,
            f.pairs,
            sci(f.worst_vertex, 1),
            sci(f.worst_area, 1),
            l.wrong_pairs
        );
    }
    let _ = writeln!(
        o,
        "\nf64 had the right topology on every pair of: {}.\n",
        list_or_none(&clean)
    );
    let nondeg: Vec<String> = ms
        .iter()
        .filter(|m| {
            (m.group != Group::Family || m.name == "random") && m.k[0].errors.wrong_pairs > 0
        })
        .map(|m| format!("{} {}", group_name(m.group), m.name))
        .collect();
    let _ = writeln!(
        o,
        "Non-degenerate workloads (random scenes, sphere hulls, boxes) where f64 was wrong: {}.\n",
        list_or_none(&nondeg)
    );
    let _ = writeln!(o, "### Classroom examples\n");
    let _ = writeln!(
        o,
        "Kettner, Mehlhorn, Pion, Schirra and Yap, \"Classroom examples of robustness problems in geometric computations\", \
         Computational Geometry 40 (2008): p = (0.5 + x·u, 0.5 + y·u) for 0 ≤ x, y < 256, u = 2^-53, q = (12, 12), r = (24, 24). \
         The predicate alone, the crate's `orient2d` (which takes its first argument as the pivot) in f64 against exact, on the \
         65,536 grid points:\n"
    );
    let _ = writeln!(o, "| evaluation | wrong | of which the opposite sign |");
    let _ = writeln!(o, "|---|---:|---:|");
    for (name, wrong, flips) in pred {
        let _ = writeln!(o, "| `{name}` | {wrong} | {flips} |");
    }
    let _ = writeln!(
        o,
        "\nIn a shadow loop (scenes drawn uniformly from the grid; every coordinate is a binary64 value, so all three kernels see the \
         same scene, and the light is placed so that the box's bottom corner is projected onto itself exactly in binary64):\n\n\
         * `classroom-a`: a box `[p, 1.5]² × [0, 1]` resting on the floor with its corner at p; receiver `(-24,-24) (12,12) (24,24) (-24,24)`, \
         whose edge q → r makes the clipping of the penumbra and umbra evaluate `orient2d(q, r, p)`;\n\
         * `classroom-b`: the paper's evaluation order with pivot p: receiver triangle `p (24,24) (-24,24)`, box `[q, 13]² × [0, 1]` resting \
         with its corner at q, so clipping evaluates `orient2d(p, r, q)`, which binary64 computes as exactly the negation of the paper's \
         `orient2d(p, q, r)`.\n"
    );
    for m in ms.iter().filter(|m| m.name.starts_with("classroom")) {
        let (f, l) = (&m.k[0].errors, &m.k[1].errors);
        let _ = writeln!(
            o,
            "* `{}`: f64 wrong on {} of {} scenes ({:.1}%): {}; worst vertex distance {}, worst area error {}. Filtered: {} wrong pairs, {} pairs differing from exact, at {} the f64 time.",
            m.name,
            f.wrong_scenes,
            f.scenes,
            100.0 * f.wrong_scenes as f64 / f.scenes.max(1) as f64,
            err_cell(f),
            sci(f.worst_vertex, 1),
            sci(f.worst_area, 1),
            l.wrong_pairs,
            l.differs,
            fmt_ratio(ratio(m, 1))
        );
    }
    let _ = writeln!(o, "\n## Time against error\n");
    let _ = writeln!(
        o,
        "![time per pair against the worst relative area error, one point per workload and kernel]({svg_name})\n"
    );
    let _ = writeln!(
        o,
        "The filtered and exact kernels sit on the zero-error line by construction (filtered output is identical to exact, checked above); \
         the f64 points above it are the workloads where f64 loops differ from the exact ones, on the top line where f64 gave an invalid \
         loop, panicked or failed."
    );
    o
}

/// The check section: `check` against the candidate's size.
fn check_section(o: &mut String, checks: &[crate::check_series::CheckRun]) {
    use crate::check_series::{exponent, table, Candidate};
    o.push_str("## Check runs\n\n");
    o.push_str(
        "`penumbra check` of one pair, from the texts to the verdict (the exact pairs on the filtered kernel, the \
         candidate's parsing, every measure, 1000 samples), after the scene is read and validated (its own column): a \
         tilted prism of n sides (a hull of binary64 points) over a floor, with the f64 kernel's loops as the \
         candidate, the same loops with two vertices swapped (self-intersecting: the slab decomposition and the \
         Hausdorff branch and bound, default budget), and the same loops shuffled (badly tangled: beyond the \
         decomposition's crossing limit the areas are not computed and the Hausdorff interval comes from the \
         bounded subdivision of the exact region).\n\n",
    );
    o.push_str(&table(checks));
    if checks.len() >= 2 {
        let _ = writeln!(
            o,
            "\nScaling exponents of the check time against the exact loops' vertices: f64 loops {:.2}, \
             self-intersecting {:.2}, shuffled {:.2}.\n",
            exponent(checks, Candidate::Convex),
            exponent(checks, Candidate::Crossed),
            exponent(checks, Candidate::Shuffled)
        );
    }
}

/// The regions section: `penumbra regions` against k and n.
fn regions_section(o: &mut String, runs: &[crate::regions_series::RegionsRun]) {
    use crate::regions_series::{exponent, table};
    o.push_str("## Combined regions\n\n");
    o.push_str(
        "`penumbra regions` on the floor of the boxes family (docs/regions.md), the least of the repetitions, \
         against the number of occluders k (the total complexity is n = 8 k). Demouth et al. (SoCG 2007) bound the \
         umbra's complexity by O(n k^3) and its components from below by Omega(n k^2 + k^4) in the worst case.\n\n",
    );
    o.push_str(
        "The series \"vertices\" keeps k fixed and grows n: two hulls of m points each \
         (`testing::families::hulls_scene_of`, the same places, sizes and light for every m).\n\n",
    );
    o.push_str(&table(runs));
    let _ = writeln!(
        o,
        "\nScaling exponent of the time against k (and n = 8 k): {:.2}; against n at k = {}: {:.2}.\n",
        exponent(runs, "occluders"),
        crate::regions_series::VERTICES_K,
        exponent(runs, "vertices")
    );
}

/// The whole-run section: the end-to-end series, its exponents and the
/// figures the whole-run targets name.
fn whole_section(o: &mut String, whole: &[crate::whole::WholeRun]) {
    use crate::whole::{exponent, table, KERNELS};
    let _ = writeln!(o, "## Whole runs\n");
    let _ = writeln!(
        o,
        "What a user of `penumbra shadow` waits for: the scene text in, the shadows text out, per kernel, \
         split into parse (JSON to a scene description), validate (every scene rule, exactly), pairs (the scene in \
         the kernel's numbers and every pair's loops) and output (the `penumbra-shadows/1` document with its exact \
         values, as text). The scenes: `n` hulls of 22 vertices each with dyadic coordinates that binary64 cannot \
         hold (`testing::families::hulls_scene`), over one floor; generating the text is not timed. Each kernel runs \
         each scene once, on the same thread as the rest of the bench (`scene_shadows` may use the other core). \
         \"output = exact\" compares each kernel's pairs with the exact kernel's, field by field.\n"
    );
    o.push_str(&table(whole));
    o.push('\n');
    if whole.len() >= 2 {
        let from = whole
            .iter()
            .map(|r| r.occluders)
            .filter(|&n| n >= 10)
            .min()
            .unwrap_or(1);
        let e: Vec<String> = (0..3)
            .map(|k| format!("{} {:.2}", KERNELS[k], exponent(whole, k, from)))
            .collect();
        let _ = writeln!(
            o,
            "Scaling exponents of the whole time (setup included), from {from} occluders on: {}.\n",
            e.join(", ")
        );
    }
    if let Some(r) = whole.iter().find(|r| r.occluders == 400) {
        let (f, x) = (r.total(1).as_secs_f64(), r.total(0).as_secs_f64());
        let _ = writeln!(
            o,
            "400 hulls: filtered {:.2} s end to end (validation {:.2} s), {:.1}x the f64 kernel's whole run.\n",
            f,
            r.times[1][1].as_secs_f64(),
            f / x
        );
    }
}

fn summary(
    ms: &[Measured],
    whole: &[crate::whole::WholeRun],
    checks: &[crate::check_series::CheckRun],
    regions: &[crate::regions_series::RegionsRun],
    v: &Verdict,
) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "{:<28} {:>7} {:>11} {:>9} {:>9} {:>10}",
        "workload", "pairs", "f64 µs/pair", "filtered", "exact", "f64 wrong"
    );
    for m in ms {
        let _ = writeln!(
            o,
            "{:<28} {:>7} {:>11} {:>9} {:>9} {:>10}",
            format!("{} {}", group_name(m.group), m.name),
            m.pairs,
            fmt_us(per_pair(m, 0)),
            fmt_ratio(ratio(m, 1)),
            fmt_ratio(ratio(m, 2)),
            m.k[0].errors.wrong_pairs
        );
    }
    for r in whole {
        let t = |k: usize| r.total(k).as_secs_f64() * 1e3;
        let _ = writeln!(
            o,
            "whole run, {} hulls (parse, validate, pairs, output): f64 {:.1} ms, filtered {:.1} ms ({}), exact {:.1} ms",
            r.occluders,
            t(0),
            t(1),
            fmt_ratio(t(1) / t(0)),
            t(2)
        );
    }
    for r in checks {
        let _ = writeln!(
            o,
            "check of a {}-sided prism's pair ({} + {} exact vertices): f64 loops {:.1} ms, self-intersecting {:.1} ms, shuffled {:.1} ms",
            r.sides,
            r.exact_vertices.0,
            r.exact_vertices.1,
            r.convex.0.as_secs_f64() * 1e3,
            r.crossed.0.as_secs_f64() * 1e3,
            r.shuffled.0.as_secs_f64() * 1e3
        );
    }
    for r in regions {
        let what = match &r.outcome {
            Ok((curves, cells, comps, _)) => {
                format!("{curves} curves, {cells} cells, {comps} components")
            }
            Err(e) => format!("failed: {e}"),
        };
        let _ = writeln!(
            o,
            "regions, {} series, k = {}, n = {}: {:.1} ms ({what})",
            r.series,
            r.occluders,
            r.vertices,
            r.time.as_secs_f64() * 1e3
        );
    }
    if !regions.is_empty() {
        let _ = writeln!(
            o,
            "regions exponent: {:.2} against k (n = 8 k); {:.2} against n at k = {}",
            crate::regions_series::exponent(regions, "occluders"),
            crate::regions_series::exponent(regions, "vertices"),
            crate::regions_series::VERTICES_K
        );
    }
    for (_, short, ok, (worst, at)) in v.targets() {
        let met = if ok { "met" } else { "NOT met" };
        let _ = writeln!(o, "{short}: {met} (worst {} on {at})", fmt_ratio(*worst));
    }
    for b in &v.bugs {
        let _ = writeln!(o, "BUG: {b}");
    }
    o
}

// ------------------------------------------------------------ entry point

/// A section of the bench run alone (`penumbra bench --only SECTION`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Section {
    /// The check series: `penumbra check` against the candidate's size.
    Check,
    /// The whole runs: `penumbra shadow` end to end, per kernel.
    Whole,
    /// The regions series: `penumbra regions` against k and against n.
    Regions,
}

/// The check runs whose verdicts are not the expected ones (the f64 loops
/// pass, the self-intersecting and the shuffled loops fail).
fn check_bugs(checks: &[crate::check_series::CheckRun]) -> Vec<String> {
    checks
        .iter()
        .filter(|r| !r.convex.1 || r.crossed.1 || r.shuffled.1)
        .map(|r| {
            format!(
                "check series, {} sides: the f64 loops should pass and the self-intersecting and shuffled ones fail",
                r.sides
            )
        })
        .collect()
}

/// The whole runs whose filtered output differs from the exact one.
fn whole_bugs(whole: &[crate::whole::WholeRun]) -> Vec<String> {
    whole
        .iter()
        .filter(|r| !r.identical[1])
        .map(|r| {
            format!(
                "whole run of {} occluders: filtered output differs from exact",
                r.occluders
            )
        })
        .collect()
}

/// `penumbra bench --only SECTION`: one section alone, with the sizes of
/// the full or the quick run and the workloads drawn from `seed` (the check
/// series does not use it), its markdown (as in the full report) on
/// standard output and the progress on standard error. Exit code 0, or 3
/// under the full run's rules for that section: the series could not run,
/// a check verdict is not the expected one, or the filtered output of a
/// whole run differs from the exact one.
pub fn run_section(section: Section, quick: bool, seed: u64) -> ExitCode {
    let cfg = Config::new(quick, seed);
    let show = |what: &str| eprintln!("{what}");
    let mut o = String::new();
    let bugs = match section {
        Section::Check => crate::check_series::check_runs(&cfg.check, show)
            .map_err(|e| format!("check series: {e}"))
            .map(|c| {
                check_section(&mut o, &c);
                check_bugs(&c)
            }),
        Section::Whole => crate::whole::whole_runs(&cfg.whole, seed, show)
            .map_err(|e| format!("whole run: {e}"))
            .map(|w| {
                whole_section(&mut o, &w);
                whole_bugs(&w)
            }),
        Section::Regions => crate::regions_series::regions_runs(
            &cfg.regions_k,
            &cfg.regions_m,
            seed,
            cfg.regions_reps,
            show,
        )
        .map_err(|e| format!("regions series: {e}"))
        .map(|r| {
            regions_section(&mut o, &r);
            Vec::new()
        }),
    };
    match bugs {
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(3)
        }
        Ok(bugs) => {
            print!("{o}");
            for b in &bugs {
                eprintln!("BUG: {b}");
            }
            if bugs.is_empty() {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(3)
            }
        }
    }
}

/// Runs one of the series after the workloads with its panics caught (the
/// hook is silenced in `run`): a panic becomes the series' error, with the
/// panic's message and place, which the verdict reports as a bug (exit 3)
/// instead of the whole run ending with no report.
fn guarded<T>(series: impl FnOnce() -> Result<T, String>) -> Result<T, String> {
    match catch_unwind(AssertUnwindSafe(series)) {
        Ok(r) => r,
        Err(_) => {
            let m = PANIC_MESSAGE.lock().map(|mut g| g.take()).ok().flatten();
            Err(format!("panicked: {}", m.unwrap_or_else(|| "panic".into())))
        }
    }
}

/// Runs every workload (see the module docs); writes the markdown report and
/// an SVG plot beside it when `report` is given, else prints a summary.
/// Exit code 0, 2 if the report cannot be written, 3 if the filtered kernel
/// differed from the exact one or an exact or filtered run panicked or failed.
pub fn run(report: Option<&str>, quick: bool, seed: u64) -> ExitCode {
    let mut cfg = Config::new(quick, seed);
    cfg.report = report.unwrap_or_default().to_string();
    let wall = Instant::now();
    let steps = cfg.sizes.len() + cfg.counts.len() + Family::ALL.len() + 4;
    let mut progress = Steps::new(steps as f64);
    let previous_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|info| {
        if let Ok(mut g) = PANIC_MESSAGE.lock() {
            let loc = info
                .location()
                .map(|l| format!(" at {l}"))
                .unwrap_or_default();
            let msg = info
                .payload()
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| info.payload().downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "panic".into());
            *g = Some(format!("{msg}{loc}"));
        }
    }));
    let mut ms = Vec::new();
    for &n in &cfg.sizes {
        progress.show(0.0, &format!("size {n}: building the hull"));
        let w = Workload::built(Group::Size, n.to_string(), n as f64, || {
            vec![sphere_scene(n)]
        });
        ms.push(measure(w, &cfg, &mut progress));
    }
    for &n in &cfg.counts {
        progress.show(0.0, &format!("count {n}: building"));
        let w = Workload::built(Group::Count, n.to_string(), n as f64, || {
            vec![boxes_scene(n, seed)]
        });
        ms.push(measure(w, &cfg, &mut progress));
    }
    for &family in Family::ALL {
        let name = family.name();
        progress.show(0.0, &format!("family {name}: generating"));
        let count = if name.starts_with("classroom") {
            cfg.classroom_scenes
        } else {
            cfg.family_scenes
        };
        let w = Workload::built(Group::Family, name.to_string(), 0.0, || {
            family_scenes(family, count, seed)
        });
        ms.push(measure(w, &cfg, &mut progress));
    }
    let whole =
        guarded(|| crate::whole::whole_runs(&cfg.whole, seed, |what| progress.show(0.0, what)));
    progress.step("whole runs");
    let checks =
        guarded(|| crate::check_series::check_runs(&cfg.check, |what| progress.show(0.0, what)));
    progress.step("check series");
    let regions = guarded(|| {
        crate::regions_series::regions_runs(
            &cfg.regions_k,
            &cfg.regions_m,
            seed,
            cfg.regions_reps,
            |what| progress.show(0.0, what),
        )
    });
    progress.step("regions series");
    progress.show(0.0, "probes");
    let pred = classroom_predicate();
    progress.step("probes");
    let probe = area_probe(quick);
    let op = orient_probe(seed);
    progress.finish();
    std::panic::set_hook(previous_hook);
    let mut v = verdict(&ms);
    let whole = match whole {
        Ok(w) => w,
        Err(e) => {
            v.bugs.push(format!("whole run: {e}"));
            Vec::new()
        }
    };
    let checks = match checks {
        Ok(c) => c,
        Err(e) => {
            v.bugs.push(format!("check series: {e}"));
            Vec::new()
        }
    };
    let regions = match regions {
        Ok(r) => r,
        Err(e) => {
            v.bugs.push(format!("regions series: {e}"));
            Vec::new()
        }
    };
    v.bugs.extend(check_bugs(&checks));
    v.bugs.extend(whole_bugs(&whole));
    let code = if v.bugs.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(3)
    };
    match report {
        Some(path) => {
            let p = std::path::Path::new(path);
            let svg_path = p.with_extension("svg");
            let svg_name = svg_path
                .file_name()
                .map(|s| s.to_string_lossy().to_string())
                .unwrap_or_else(|| "speed-vs-error.svg".into());
            let md = report_markdown(
                &cfg,
                &ms,
                &whole,
                &checks,
                &regions,
                &v,
                &pred,
                &probe,
                op,
                &svg_name,
                wall.elapsed(),
            );
            if let Err(e) =
                std::fs::write(p, md).and_then(|_| std::fs::write(&svg_path, svg_plot(&ms)))
            {
                eprintln!("error: {path}: {e}");
                return ExitCode::from(2);
            }
            eprint!("{}", summary(&ms, &whole, &checks, &regions, &v));
            eprintln!("wrote {} and {}", p.display(), svg_path.display());
        }
        None => print!("{}", summary(&ms, &whole, &checks, &regions, &v)),
    }
    code
}

#[cfg(test)]
mod tests {
    use super::*;

    fn q(n: i64, d: i64) -> Rational {
        Rational::new(n.into(), d.into())
    }

    fn sq(x0: i64, y0: i64, s: i64) -> Vec<Point2<Rational>> {
        [(x0, y0), (x0 + s, y0), (x0 + s, y0 + s), (x0, y0 + s)]
            .iter()
            .map(|&(x, y)| Point2::new(q(x, 1), q(y, 1)))
            .collect()
    }

    /// A series that panics becomes an error (the run goes on to its
    /// report); one that returns passes its result through unchanged.
    #[test]
    fn a_panicking_series_is_an_error_not_the_end_of_the_run() {
        let r: Result<u32, String> = guarded(|| panic!("a series broke"));
        assert!(
            r.as_ref().is_err_and(|e| e.starts_with("panicked")),
            "{r:?}"
        );
        assert_eq!(guarded(|| Ok::<u32, String>(7)), Ok(7));
        assert_eq!(
            guarded(|| Err::<u32, String>("no scene".into())),
            Err("no scene".to_string())
        );
    }

    #[test]
    fn symmetric_difference_of_shifted_squares() {
        // [0,2]^2 and [1,3]^2: each area 4, common 1, difference 6, relative 6/4.
        assert_eq!(
            relative_symmetric_difference(&sq(0, 0, 2), &sq(1, 1, 2)),
            1.5
        );
        assert_eq!(
            relative_symmetric_difference(&sq(0, 0, 2), &sq(0, 0, 2)),
            0.0
        );
    }

    #[test]
    fn vertex_distance_is_symmetric_and_relative() {
        let p = |x: i64, y: i64| Point3::new(q(x, 1), q(y, 1), q(0, 1));
        let a = vec![p(0, 0), p(4, 0), p(0, 4)];
        let b = vec![p(0, 0), p(4, 0), p(0, 4), p(4, 3)];
        // the extra vertex (4, 3) is 3 from (4, 0); the largest coordinate is 4
        assert_eq!(relative_vertex_distance(&a, &b), Some(0.75));
    }

    #[test]
    fn generators_give_valid_scenes() {
        for &f in Family::ALL {
            let s = family_scenes(f, 2, 7);
            assert_eq!(s.len(), 2, "{}", f.name());
        }
        assert_eq!(boxes_scene(5, 1).occluders.len(), 5);
        assert_eq!(
            sphere_scene(20).occluders[0].polyhedron.vertices().len(),
            20
        );
    }
}
