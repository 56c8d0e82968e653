//! `accuracy`: the interreflection accuracy report (docs/interreflection.md).
//!
//! Three measurements, each against an independent reference:
//!
//! 1. form factors of the subface discretisation (seed Eq. 9.1 between
//!    corner points) against the closed-form configuration factors of
//!    [`penumbra::light::config_factors`], for decreasing subface sizes `h`, with the
//!    observed convergence order;
//! 2. a closed box (six inward walls of a unit cube): the row sum of one wall
//!    (exactly 1), its Richardson extrapolation, and the furnace test
//!    (emission 1, reflectance 1/2 everywhere: radiosity exactly 2);
//! 3. the direct illuminance of a line light: closed form against adaptive
//!    quadrature and Monte Carlo.
//!
//! The Markdown is written to the report path (plots beside it, named after
//! it) or printed to standard output.

use crate::plot::{esc, median, sci, slope, Frame};
use crate::progress::Steps;
use glam::DVec3;
use penumbra::kernel::Rational;
use penumbra::light::config_factors::{
    differential_to_parallel_rectangle, parallel_rectangles, perpendicular_rectangles_common_edge,
};
use penumbra::light::illuminance::{Distribution, LineLight};
use penumbra::light::radiosity::{self, Discretisation, Options};
use penumbra::Scene;
use std::fmt::Write as _;
use std::hint::black_box;
use std::path::Path;
use std::process::ExitCode;
use std::time::Instant;

// ------------------------------------------------------------ settings

/// What a run measures.
struct Plan {
    quick: bool,
    /// Subface sizes `1/k` for the two-patch form factors.
    pair_sizes: Vec<u32>,
    /// Subface sizes for the differential element.
    point_sizes: Vec<u32>,
    /// Subface sizes for the box row sum (patch pairs).
    row_sizes: Vec<u32>,
    /// Subface sizes for the furnace solve (all six walls at once).
    furnace_sizes: Vec<u32>,
    /// Monte-Carlo sample counts.
    samples: Vec<usize>,
    /// Monte-Carlo seeds per sample count.
    seeds: u64,
    /// Least total time of the repetitions of one timing (seconds).
    budget: f64,
    /// Most repetitions of one timing.
    max_reps: usize,
}

impl Plan {
    fn new(quick: bool) -> Plan {
        if quick {
            Plan {
                quick,
                pair_sizes: vec![2, 4, 8],
                point_sizes: vec![2, 4, 8],
                row_sizes: vec![2, 4, 8],
                furnace_sizes: vec![2, 4, 8],
                samples: vec![1, 4, 16, 64, 256],
                seeds: 8,
                budget: 0.0,
                max_reps: 1,
            }
        } else {
            Plan {
                quick,
                // Two unit squares at h = 1/32: 2 x 33^2 = 2178 corner points;
                // 1/64 would need 8450 (over radiosity::MAX_POINTS).
                pair_sizes: vec![2, 4, 8, 16, 32],
                point_sizes: vec![2, 4, 8, 16, 32, 64],
                row_sizes: vec![2, 4, 8, 16, 32],
                // Six walls at 1/16: 1734 points; 1/32 would need 6534.
                furnace_sizes: vec![2, 4, 8, 16],
                samples: vec![1, 4, 16, 64, 256, 1024, 4096],
                seeds: 64,
                budget: 1.0,
                max_reps: 31,
            }
        }
    }
}

/// Runs `f` repeatedly (at least `min` times, then until `budget` seconds
/// have passed or `max` runs were made); the last value and the median time.
fn timed<T>(min: usize, max: usize, budget: f64, mut f: impl FnMut() -> T) -> (T, f64) {
    let start = Instant::now();
    let mut times = Vec::new();
    let mut value;
    loop {
        let t = Instant::now();
        value = f();
        times.push(t.elapsed().as_secs_f64());
        let n = times.len();
        if n >= max.max(1) || (n >= min && start.elapsed().as_secs_f64() >= budget) {
            break;
        }
    }
    (value, median(&mut times))
}

/// A run at each subface size `h = 1/k` of `sizes`: `run(h)` timed (3 to
/// `max_reps` times within the plan's budget), then `row(k, its value, the
/// time)`, with the progress shown as `label`; an error names `what` and
/// the size.
fn at_sizes<T, E: std::fmt::Display, R>(
    plan: &Plan,
    progress: &mut Steps,
    sizes: &[u32],
    max_reps: usize,
    (what, label): (&str, &str),
    mut run: impl FnMut(f64) -> Result<T, E>,
    mut row: impl FnMut(u32, T, f64) -> R,
) -> Result<Vec<R>, String> {
    let mut rows = Vec::new();
    for &k in sizes {
        progress.show(0.0, &format!("{label}: h = 1/{k}"));
        let h = 1.0 / k as f64;
        let (res, time) = timed(3, max_reps, plan.budget, || run(h));
        let value = res.map_err(|e| format!("{what}, h = 1/{k}: {e}"))?;
        rows.push(row(k, value, time));
        progress.step(label);
    }
    Ok(rows)
}

/// The sizes the order is fitted over: the finest three.
fn fit_range(n: usize) -> std::ops::Range<usize> {
    n - 3.min(n)..n
}

// ------------------------------------------------------------ scenes

type V3 = [f64; 3];

fn receiver_json(name: &str, verts: &[V3], optics: &str) -> String {
    let vs: Vec<String> = verts
        .iter()
        .map(|v| format!("[{},{},{}]", v[0], v[1], v[2]))
        .collect();
    format!(
        "{{\"name\":\"{name}\",\"vertices\":[{}]{optics}}}",
        vs.join(",")
    )
}

/// A scene of receivers only, lit by a tube of intensity 0 far away.
fn scene_of(receivers: &[String]) -> Result<Scene<Rational>, String> {
    let text = format!(
        "{{\"light\":{{\"q1\":[5,5,5],\"q2\":[6,5,5],\"intensity\":\"0\"}},\"occluders\":[],\"receivers\":[{}]}}",
        receivers.join(",")
    );
    Scene::from_json(&text).map_err(|p| format!("internal scene rejected: {p:?}"))
}

/// The `a x b` rectangle at height `z`, facing up (`up`) or down.
fn horizontal(a: f64, b: f64, z: f64, up: bool) -> Vec<V3> {
    let mut v = vec![[0.0, 0.0, z], [a, 0.0, z], [a, b, z], [0.0, b, z]];
    if !up {
        v.reverse();
    }
    v
}

/// The six walls of the unit cube, facing inward, named `x0 x1 y0 y1 z0 z1`.
fn cube_walls() -> Vec<(String, Vec<V3>)> {
    let mut out = Vec::new();
    for axis in 0..3 {
        for side in 0..2 {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let mut verts: Vec<V3> = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
                .iter()
                .map(|&(a, b)| {
                    let mut p = [0.0; 3];
                    p[axis] = side as f64;
                    p[u] = a;
                    p[v] = b;
                    p
                })
                .collect();
            // e_u x e_v = e_axis points inward on the side at 0.
            if side == 1 {
                verts.reverse();
            }
            out.push((format!("{}{}", ["x", "y", "z"][axis], side), verts));
        }
    }
    out
}

// ------------------------------------------------------------ section 1

struct FfRow {
    k: u32,
    points: usize,
    value: f64,
    time: f64,
    /// `|A_a F_ab - A_b F_ba|` (None for the differential element).
    gap: Option<f64>,
}

struct FfCase {
    name: &'static str,
    short: &'static str,
    exact: f64,
    rows: Vec<FfRow>,
}

impl FfCase {
    fn err(&self, r: &FfRow) -> f64 {
        (r.value - self.exact).abs()
    }
    fn rel(&self, r: &FfRow) -> f64 {
        self.err(r) / self.exact
    }
    fn order(&self) -> f64 {
        let pts: Vec<(f64, f64)> = self.rows[fit_range(self.rows.len())]
            .iter()
            .map(|r| (1.0 / r.k as f64, self.err(r)))
            .collect();
        slope(&pts)
    }
}

fn pair_case(
    plan: &Plan,
    progress: &mut Steps,
    name: &'static str,
    short: &'static str,
    exact: f64,
    a: Vec<V3>,
    b: Vec<V3>,
) -> Result<FfCase, String> {
    let scene = scene_of(&[receiver_json("a", &a, ""), receiver_json("b", &b, "")])?;
    let rows = at_sizes(
        plan,
        progress,
        &plan.pair_sizes,
        plan.max_reps,
        (name, short),
        |h| radiosity::patch_form_factor(&scene, 0, 1, h),
        |k, f, time| FfRow {
            k,
            points: f.points.0 + f.points.1,
            value: f.ab,
            time,
            gap: Some((f.area_a * f.ab - f.area_b * f.ba).abs()),
        },
    )?;
    Ok(FfCase {
        name,
        short,
        exact,
        rows,
    })
}

fn point_case(plan: &Plan, progress: &mut Steps) -> Result<FfCase, String> {
    let name = "differential element at distance 1 below a corner of a unit square";
    let short = "corner element";
    let scene = scene_of(&[receiver_json("b", &horizontal(1.0, 1.0, 1.0, false), "")])?;
    let rows = at_sizes(
        plan,
        progress,
        &plan.point_sizes,
        plan.max_reps,
        (name, short),
        |h| radiosity::point_form_factor(&scene, DVec3::ZERO, DVec3::Z, 0, h),
        |k, value, time| FfRow {
            k,
            points: ((k + 1) * (k + 1)) as usize,
            value,
            time,
            gap: None,
        },
    )?;
    Ok(FfCase {
        name,
        short,
        exact: differential_to_parallel_rectangle(1.0, 1.0, 1.0),
        rows,
    })
}

// ------------------------------------------------------------ section 2

struct RowSum {
    k: u32,
    /// F to the opposite wall and to the first adjacent one.
    opposite: f64,
    adjacent: f64,
    sum: f64,
    time: f64,
}

struct Furnace {
    k: u32,
    points: usize,
    mean: f64,
    /// Area-weighted mean row sum `sum_j K_ij` over all corner points.
    mean_row: f64,
    /// Area-weighted mean of the local predictions `e / (1 - rho S_i)`.
    mean_local: f64,
    /// `sum_j A_j M_j (1 - S_j)`: what the discrete system loses.
    lost: f64,
    worst: f64,
    /// `1 / (1 - rho S_i)` at the worst interior point.
    worst_pred: f64,
    worst_at: DVec3,
    iterations: usize,
    converged: bool,
    energy: radiosity::Energy,
    time: f64,
}

const RHO: f64 = 0.5;
const EMISSION: f64 = 1.0;

fn row_sums(plan: &Plan, progress: &mut Steps) -> Result<Vec<RowSum>, String> {
    let walls: Vec<String> = cube_walls()
        .iter()
        .map(|(n, v)| receiver_json(n, v, ""))
        .collect();
    let scene = scene_of(&walls)?;
    let all = radiosity::patches(&scene);
    let a = radiosity::find_patch(&all, "z0").ok_or("no wall z0")?;
    let opposite = radiosity::find_patch(&all, "z1").ok_or("no wall z1")?;
    at_sizes(
        plan,
        progress,
        &plan.row_sizes,
        plan.max_reps.min(5),
        ("box row sum", "box row sum"),
        |h| {
            (0..all.len())
                .filter(|&b| b != a)
                .map(|b| radiosity::patch_form_factor(&scene, a, b, h).map(|f| (b, f.ab)))
                .collect::<Result<Vec<_>, _>>()
        },
        |k, fs, time| {
            let get = |p: usize| fs.iter().find(|(b, _)| *b == p).map_or(f64::NAN, |x| x.1);
            let adjacent = fs
                .iter()
                .find(|(b, _)| *b != opposite)
                .map_or(f64::NAN, |x| x.1);
            RowSum {
                k,
                opposite: get(opposite),
                adjacent,
                sum: fs.iter().map(|x| x.1).sum(),
                time,
            }
        },
    )
}

fn furnace(plan: &Plan, progress: &mut Steps) -> Result<Vec<Furnace>, String> {
    let optics = format!(",\"reflectance\":\"1/2\",\"emission\":\"{EMISSION}\"");
    let walls: Vec<String> = cube_walls()
        .iter()
        .map(|(n, v)| receiver_json(n, v, &optics))
        .collect();
    let scene = scene_of(&walls)?;
    at_sizes(
        plan,
        progress,
        &plan.furnace_sizes,
        plan.max_reps.min(5),
        ("furnace", "furnace"),
        |h| {
            let options = Options {
                size: h,
                tolerance: 1e-13,
                ..Options::default()
            };
            let d = Discretisation::new(&scene, &options, None)?;
            let c = radiosity::coupling(&scene, &d, &penumbra::progress::Silent);
            let direct = radiosity::direct_at_points(&scene, &d);
            let rows: Vec<f64> = (0..c.n)
                .map(|i| c.k[i * c.n..(i + 1) * c.n].iter().sum())
                .collect();
            Ok::<_, radiosity::RadiosityError>((
                radiosity::solve_with(d, &c, direct, 0.0, &options),
                rows,
            ))
        },
        |k, (sol, rows), time| {
            let d = &sol.discretisation;
            let area: f64 = d.areas.iter().sum();
            let mean = d
                .areas
                .iter()
                .zip(&sol.radiosity)
                .map(|(a, m)| a * m)
                .sum::<f64>()
                / area;
            let mean_row = d.areas.iter().zip(&rows).map(|(a, s)| a * s).sum::<f64>() / area;
            let mean_local = d
                .areas
                .iter()
                .zip(&rows)
                .map(|(a, s)| a * EMISSION / (1.0 - RHO * s))
                .sum::<f64>()
                / area;
            let lost: f64 = (0..d.len())
                .map(|i| d.areas[i] * sol.radiosity[i] * (1.0 - rows[i]))
                .sum();
            let exact = EMISSION / (1.0 - RHO);
            let mut worst = (exact, exact, DVec3::ZERO);
            for (i, (&p, &m)) in d.points.iter().zip(&sol.radiosity).enumerate() {
                let n = d.patches[d.owner[i]].normal;
                // Distance to every edge of the wall: the two in-plane coordinates.
                let inner = (0..3)
                    .filter(|&ax| n[ax].abs() < 0.5)
                    .all(|ax| p[ax].min(1.0 - p[ax]) >= 0.25 - 1e-12);
                if inner && (m - exact).abs() > (worst.0 - exact).abs() {
                    worst = (m, EMISSION / (1.0 - RHO * rows[i]), p);
                }
            }
            Furnace {
                k,
                points: d.len(),
                mean,
                mean_row,
                mean_local,
                lost,
                worst: worst.0,
                worst_pred: worst.1,
                worst_at: worst.2,
                iterations: sol.iterations,
                converged: sol.converged,
                energy: sol.energy,
                time,
            }
        },
    )
}

// ------------------------------------------------------------ section 3

struct LightCase {
    name: &'static str,
    short: &'static str,
    p: DVec3,
    n: DVec3,
    visible: Vec<(f64, f64)>,
}

fn light_cases() -> Vec<LightCase> {
    vec![
        LightCase {
            name: "under the middle of the tube, normal towards it",
            short: "under",
            p: DVec3::new(1.0, 0.0, 0.0),
            n: DVec3::Z,
            visible: vec![(0.0, 1.0)],
        },
        LightCase {
            name: "off to the side, tilted normal (1,1,2)/sqrt 6",
            short: "side",
            p: DVec3::new(3.0, -1.5, 0.0),
            n: DVec3::new(1.0, 1.0, 2.0).normalize(),
            visible: vec![(0.0, 1.0)],
        },
        LightCase {
            name: "off to the side, normal (1,0,2)/sqrt 5: the tube crosses the horizon at t = 1/2",
            short: "horizon",
            p: DVec3::new(3.0, 1.5, 0.0),
            n: DVec3::new(1.0, 0.0, 2.0).normalize(),
            visible: vec![(0.0, 1.0)],
        },
        LightCase {
            name: "under the tube, partly occluded: visible t in [0, 0.3] and [0.55, 0.8]",
            short: "occluded",
            p: DVec3::new(1.0, 0.0, 0.0),
            n: DVec3::Z,
            visible: vec![(0.0, 0.3), (0.55, 0.8)],
        },
    ]
}

struct LightResult {
    case: usize,
    dist: Distribution,
    closed: f64,
    quad: f64,
    closed_time: f64,
    quad_time: f64,
    /// Per sample count: (samples, mean relative error, time per evaluation).
    mc: Vec<(usize, f64, f64)>,
}

impl LightResult {
    fn closed_rel(&self) -> f64 {
        (self.closed - self.quad).abs() / self.quad
    }
}

fn illuminance_runs(plan: &Plan, progress: &mut Steps) -> Vec<LightResult> {
    let mut out = Vec::new();
    for (ci, c) in light_cases().iter().enumerate() {
        for dist in [Distribution::Lambertian, Distribution::Isotropic] {
            progress.show(0.0, &format!("illuminance: {} {}", c.short, dist.as_str()));
            let light = LineLight {
                q1: DVec3::new(0.0, 0.0, 1.0),
                q2: DVec3::new(2.0, 0.0, 1.0),
                intensity: 1.0,
                distribution: dist,
            };
            let vis = c.visible.as_slice();
            let (closed, closed_time) = timed(5, 15, plan.budget / 4.0, || {
                let mut e = 0.0;
                for _ in 0..1000 {
                    e = light.illuminance(black_box(c.p), black_box(c.n), black_box(vis));
                }
                e
            });
            let (quad, quad_time) = timed(3, 15, plan.budget / 4.0, || {
                let mut e = 0.0;
                for _ in 0..10 {
                    e = light.illuminance_quadrature(black_box(c.p), black_box(c.n), vis);
                }
                e
            });
            let mut mc = Vec::new();
            for &s in &plan.samples {
                let (errs, time) = timed(3, 15, plan.budget / 4.0, || {
                    (0..plan.seeds)
                        .map(|seed| {
                            let e = light.illuminance_monte_carlo(c.p, c.n, vis, s, seed);
                            (e - closed).abs() / closed
                        })
                        .sum::<f64>()
                });
                mc.push((s, errs / plan.seeds as f64, time / plan.seeds as f64));
            }
            out.push(LightResult {
                case: ci,
                dist,
                closed,
                quad,
                closed_time: closed_time / 1000.0,
                quad_time: quad_time / 10.0,
                mc,
            });
            progress.step("illuminance");
        }
    }
    out
}

// ------------------------------------------------------------ plots

#[derive(Clone, Copy, PartialEq)]
enum Marker {
    Circle,
    Square,
    Triangle,
    None,
}

struct Series {
    label: String,
    color: &'static str,
    dashed: bool,
    line: bool,
    marker: Marker,
    points: Vec<(f64, f64)>,
}

struct Axes {
    title: String,
    xlabel: String,
    ylabel: String,
    /// Custom x ticks (value, label); decades when None.
    xticks: Option<Vec<(f64, String)>>,
}

const COLORS: [&str; 8] = [
    "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf",
];

fn marker_svg(m: Marker, x: f64, y: f64, color: &str, title: &str) -> String {
    let t = format!("<title>{}</title>", esc(title));
    match m {
        Marker::Circle => {
            format!("<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"3.5\" fill=\"{color}\">{t}</circle>")
        }
        Marker::Square => format!(
            "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"8\" height=\"8\" fill=\"{color}\">{t}</rect>",
            x - 4.0,
            y - 4.0
        ),
        Marker::Triangle => format!(
            "<polygon points=\"{:.1},{:.1} {:.1},{:.1} {:.1},{:.1}\" fill=\"{color}\">{t}</polygon>",
            x,
            y - 5.0,
            x - 4.5,
            y + 4.0,
            x + 4.5,
            y + 4.0
        ),
        Marker::None => String::new(),
    }
}

/// A log-log plot of the series (non-positive values are left out).
fn loglog(axes: &Axes, series: &[Series]) -> String {
    let (w, h) = (860.0, 480.0);
    let (l, r, t, b) = (70.0, 300.0, 34.0, 48.0);
    let logs = |f: fn(&(f64, f64)) -> f64| -> Vec<f64> {
        series
            .iter()
            .flat_map(|s| s.points.iter().map(f))
            .filter(|v| *v > 0.0 && v.is_finite())
            .map(f64::log10)
            .collect()
    };
    let (xs, ys) = (logs(|p| p.0), logs(|p| p.1));
    let lo = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let (mut xmin, mut xmax) = (lo(&xs).floor(), hi(&xs).ceil());
    if let Some(ticks) = &axes.xticks {
        let tl: Vec<f64> = ticks.iter().map(|t| t.0.log10()).collect();
        xmin = lo(&tl).min(lo(&xs)) - 0.1;
        xmax = hi(&tl).max(hi(&xs)) + 0.1;
    }
    if xmax.partial_cmp(&xmin) != Some(std::cmp::Ordering::Greater) {
        (xmin, xmax) = (-1.0, 0.0);
    }
    let (mut ymin, mut ymax) = (lo(&ys).floor(), hi(&ys).ceil());
    if ymax.partial_cmp(&ymin) != Some(std::cmp::Ordering::Greater) {
        (ymin, ymax) = (ymin - 1.0, ymin + 1.0);
    }
    let sx = |x: f64| l + (x.log10() - xmin) / (xmax - xmin) * (w - l - r);
    let sy = |y: f64| t + (ymax - y.log10()) / (ymax - ymin) * (h - t - b);
    let frame = Frame { w, h, l, r, t, b };
    let mut s = String::new();
    frame.open(&mut s);
    let _ = writeln!(
        s,
        "<text x=\"{:.1}\" y=\"20\" text-anchor=\"middle\" font-size=\"13\">{}</text>",
        (l + w - r) / 2.0,
        esc(&axes.title)
    );
    let xt: Vec<(f64, String)> = match &axes.xticks {
        Some(v) => v.clone(),
        None => (xmin as i64..=xmax as i64)
            .map(|e| (10f64.powi(e as i32), format!("1e{e}")))
            .collect(),
    };
    for (v, label) in xt {
        frame.x_tick(&mut s, sx(v), &label);
    }
    let step = ((ymax - ymin) / 10.0).ceil().max(1.0) as usize;
    for e in (ymin as i64..=ymax as i64).step_by(step) {
        let y = sy(10f64.powi(e as i32));
        frame.y_tick(&mut s, y, &format!("1e{e}"), "stroke=\"#ddd\"");
    }
    let _ = writeln!(
        s,
        "<rect x=\"{l}\" y=\"{t}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"none\" stroke=\"#888\"/>",
        w - l - r,
        h - t - b
    );
    frame.x_label(&mut s, &esc(&axes.xlabel));
    frame.y_label(&mut s, 16.0, &esc(&axes.ylabel));
    for (k, se) in series.iter().enumerate() {
        let pts: Vec<(f64, f64)> = se
            .points
            .iter()
            .copied()
            .filter(|(x, y)| *x > 0.0 && *y > 0.0 && x.is_finite() && y.is_finite())
            .collect();
        let dash = if se.dashed {
            " stroke-dasharray=\"6 4\""
        } else {
            ""
        };
        if se.line && pts.len() > 1 {
            let path: Vec<String> = pts
                .iter()
                .map(|&(x, y)| format!("{:.1},{:.1}", sx(x), sy(y)))
                .collect();
            let _ = writeln!(
                s,
                "<polyline points=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"1.5\"{dash}/>",
                path.join(" "),
                se.color
            );
        }
        for &(x, y) in &pts {
            let title = format!("{}: ({x:.3e}, {y:.3e})", se.label);
            let _ = writeln!(
                s,
                "{}",
                marker_svg(se.marker, sx(x), sy(y), se.color, &title)
            );
        }
        // Legend.
        let ly = t + 10.0 + 17.0 * k as f64;
        let lx = w - r + 14.0;
        if se.line {
            let _ = writeln!(
                s,
                "<line x1=\"{lx:.1}\" y1=\"{ly:.1}\" x2=\"{:.1}\" y2=\"{ly:.1}\" stroke=\"{}\" stroke-width=\"1.5\"{dash}/>",
                lx + 24.0,
                se.color
            );
        }
        let _ = writeln!(
            s,
            "{}",
            marker_svg(se.marker, lx + 12.0, ly, se.color, &se.label)
        );
        let _ = writeln!(
            s,
            "<text x=\"{:.1}\" y=\"{:.1}\">{}</text>",
            lx + 30.0,
            ly + 4.0,
            esc(&se.label)
        );
    }
    let _ = writeln!(s, "</svg>");
    s
}

fn h_ticks(ks: &[u32]) -> Vec<(f64, String)> {
    let mut ks = ks.to_vec();
    ks.sort_unstable();
    ks.dedup();
    ks.iter()
        .map(|&k| (1.0 / k as f64, format!("1/{k}")))
        .collect()
}

// ------------------------------------------------------------ report

struct Results {
    cases: Vec<FfCase>,
    rows: Vec<RowSum>,
    furnace: Vec<Furnace>,
    light: Vec<LightResult>,
    wall: f64,
}

fn ms(v: f64) -> String {
    if v >= 1.0 {
        format!("{v:.2} s")
    } else if v >= 1e-3 {
        format!("{:.2} ms", v * 1e3)
    } else if v >= 1e-6 {
        format!("{:.2} µs", v * 1e6)
    } else {
        format!("{:.0} ns", v * 1e9)
    }
}

/// `YYYY-MM-DD` (UTC) of the current time.
fn today() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs()) as i64;
    // Days to civil date (H. Hinnant's algorithm).
    let z = secs.div_euclid(86_400) + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02}")
}

/// The largest listed `h` with relative error at most `target` from there
/// on, or an extrapolation from the finest size with order `p`.
fn size_for(case: &FfCase, target: f64) -> String {
    let ok: Vec<&FfRow> = case
        .rows
        .iter()
        .rev()
        .take_while(|r| case.rel(r) <= target)
        .collect();
    if let Some(r) = ok.last() {
        return format!("h = 1/{} (measured)", r.k);
    }
    let last = &case.rows[case.rows.len() - 1];
    let p = case.order();
    let rel = case.rel(last);
    if p.is_nan() || p <= 0.0 {
        return "not reached".into();
    }
    let h = (1.0 / last.k as f64) * (target / rel).powf(1.0 / p);
    format!("h ≈ 1/{:.0} (extrapolated with p = {p:.2})", 1.0 / h)
}

fn markdown(plan: &Plan, res: &Results, plots: Option<[&str; 3]>, command: &str) -> String {
    let mut s = String::new();
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let _ = writeln!(s, "# Interreflection accuracy\n");
    let _ = writeln!(
        s,
        "Generated by `{command}` ({} mode) on {}, on a machine with {cores} cores (`nproc`), in {:.0} s wall time. \
         Regenerate with `cargo run --release -- accuracy --report docs/interreflection.md` \
         (`--quick` for a few-second smoke run with coarse sizes only). \
         All times are medians of repeated runs in one process (form factors use all cores through rayon; \
         the machine is shared, so compare times within this report, not across machines).\n",
        if plan.quick { "quick" } else { "full" },
        today(),
        res.wall
    );
    let _ = writeln!(
        s,
        "Form factors here are the seed's Eq. 9.1, `F_ij = d_Aj d_Bi A_j / (pi r^4)`, between the corner points of \
         uniform subface grids of size `h` (corner weights 1/4, 1/2, 1 times the cell area: the trapezoidal rule on each face), \
         `F_AB = (1/A_A) sum_i A_i sum_j F_ij`. Visibility is exact, and none of these scenes has an occluder, \
         so every error below is discretisation (plus binary64 rounding).\n"
    );

    // ---- section 1
    let _ = writeln!(s, "## 1. Form factors against closed forms\n");
    let _ = writeln!(
        s,
        "References: `penumbra::light::config_factors` (Howell's catalog C-11, C-14, B-3), accurate to a few ulps. \
         The finest size is the finest dyadic one that radiosity::MAX_POINTS (6000 corner points) allows. \
         The order `p` is the least-squares slope of log |error| against log h over the finest {} sizes. \
         For the differential element the element is a single point (`radiosity::point_form_factor`, the sum of `F_ij` over \
         the square's corner points), so it has no reciprocity gap.\n",
        fit_range(res.cases[0].rows.len()).len()
    );
    for c in &res.cases {
        let _ = writeln!(
            s,
            "### {}\n\nclosed form {:.12}; observed order p = {:.2}\n",
            c.name,
            c.exact,
            c.order()
        );
        let _ = writeln!(
            s,
            "| h | corner points | F | abs error | rel error | signed error | time | reciprocity gap |A_a F_ab − A_b F_ba| |"
        );
        let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|---:|---:|");
        for r in &c.rows {
            let _ = writeln!(
                s,
                "| 1/{} | {} | {:.10} | {} | {} | {:+.2e} | {} | {} |",
                r.k,
                r.points,
                r.value,
                sci(c.err(r), 2),
                sci(c.rel(r), 2),
                r.value - c.exact,
                ms(r.time),
                r.gap.map_or("—".into(), |g| sci(g, 2))
            );
        }
        let _ = writeln!(s);
    }
    let _ = writeln!(s, "Observed orders:\n");
    for c in &res.cases {
        let _ = writeln!(s, "* {}: p = {:.2}", c.short, c.order());
    }
    let _ = writeln!(
        s,
        "\nThe plates and the corner element have smooth integrands, and the corner-point sums are the trapezoidal rule, \
         so the error is O(h^2). For the perpendicular squares the integrand `cos θ_i cos θ_j / (π r^2)` is unbounded near the \
         shared edge (it behaves like `x y / (π (x^2 + y^2)^2)` in the distances x, y from the edge), while the corner points \
         on the edge contribute 0 (`d = 0` there); the first row of cells next to the edge then carries an O(h) error, \
         and the sum converges only to first order, from below.\n"
    );
    let _ = writeln!(
        s,
        "Times are for one `patch_form_factor` call (meshing both patches, building the coupling, summing); \
         the work grows like h^-4 (corner points on A times corner points on B), and the dense \
         (n_a + n_b)^2 coupling matrix it allocates adds to the finest sizes. The differential element \
         (`point_form_factor`) is a single sum over the square's points, O(h^-2).\n"
    );
    let _ = writeln!(
        s,
        "Reciprocity `A_a F_ab = A_b F_ba` holds by construction (the same product `d_Aj d_Bi / (pi r^4)` times `A_i A_j` is \
         summed both ways); the gap is summation rounding only.\n"
    );
    if let Some(p) = plots {
        let _ = writeln!(
            s,
            "![absolute error against subface size h, log-log, one line per configuration]({})\n",
            p[0]
        );
        let _ = writeln!(
            s,
            "![absolute error against time per form factor, log-log]({})\n",
            p[1]
        );
    } else {
        let _ = writeln!(s, "(The plots are written only with `--report`.)\n");
    }

    // ---- section 2
    let _ = writeln!(s, "## 2. Closed box\n");
    let _ = writeln!(
        s,
        "The six walls of the unit cube, facing inward (receivers `x0 x1 y0 y1 z0 z1`). Every ray leaving a wall hits \
         another, so the row sum `S = sum_B F_AB` of a wall is exactly 1 ({:.12} = F_opposite + 4 F_adjacent from the \
         closed forms). S is the sum of five patch-pair form factors of wall z0, each computed with `patch_form_factor`; \
         it contains four shared-edge pairs, so it inherits their first-order error.\n",
        parallel_rectangles(1.0, 1.0, 1.0) + 4.0 * perpendicular_rectangles_common_edge(1.0, 1.0, 1.0)
    );
    let rp: Vec<(f64, f64)> = res.rows[fit_range(res.rows.len())]
        .iter()
        .map(|r| (1.0 / r.k as f64, (r.sum - 1.0).abs()))
        .collect();
    let p_row = slope(&rp);
    let _ = writeln!(
        s,
        "Observed order of the row sum: p = {p_row:.2}. Richardson extrapolation from sizes h and h/2: \
         `S* = (2^p S(h/2) − S(h)) / (2^p − 1)`, with the observed p and with p = 1.\n"
    );
    let _ = writeln!(
        s,
        "| h | F opposite | F adjacent | S | 1 − S | time (5 pairs) | S* (p = {p_row:.2}) from h, h/2 | 1 − S* | S* (p = 1) | 1 − S* (p = 1) |"
    );
    let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for (i, r) in res.rows.iter().enumerate() {
        let rich = |p: f64| {
            (i > 0).then(|| {
                let prev = &res.rows[i - 1];
                let q = 2f64.powf(p);
                (q * r.sum - prev.sum) / (q - 1.0)
            })
        };
        let cell = |v: Option<f64>| v.map_or("—".into(), |v| format!("{v:.8}"));
        let ecell = |v: Option<f64>| v.map_or("—".into(), |v| format!("{:+.2e}", 1.0 - v));
        let _ = writeln!(
            s,
            "| 1/{} | {:.8} | {:.8} | {:.8} | {:.2e} | {} | {} | {} | {} | {} |",
            r.k,
            r.opposite,
            r.adjacent,
            r.sum,
            1.0 - r.sum,
            ms(r.time),
            cell(rich(p_row)),
            ecell(rich(p_row)),
            cell(rich(1.0)),
            ecell(rich(1.0)),
        );
    }
    let _ = writeln!(
        s,
        "\n(Richardson's S* at row h uses S(h) and S(2h), the row above. The references: F opposite {:.10}, F adjacent {:.10}.)\n",
        parallel_rectangles(1.0, 1.0, 1.0),
        perpendicular_rectangles_common_edge(1.0, 1.0, 1.0)
    );
    let _ = writeln!(s, "### Furnace test\n");
    let exact = EMISSION / (1.0 - RHO);
    let _ = writeln!(
        s,
        "All six walls emit e = {EMISSION} and reflect ρ = {RHO}; the tube has intensity 0. In the closed box the radiosity \
         is M = e/(1 − ρ) = {exact} everywhere. The discrete system `M_i = e + ρ sum_j K_ij M_j` loses the fraction \
         1 − S_i of what point i gathers, so with a row sum S the prediction is M ≈ e / (1 − ρ S): the area-mean row sum \
         `S̄ = sum_i A_i S_i / sum_i A_i` (all walls, from the coupling matrix) predicts the area-mean M, and a point's own \
         row sum S_i gives a local prediction. \"Interior\" points are at least 0.25 from every edge of their wall. \
         Gauss-Seidel tolerance 1e-13; the whole solve (mesh, coupling, direct light, sweeps) is timed.\n"
    );
    let _ = writeln!(
        s,
        "| h | points | mean M | 2 − mean M | predicted e/(1−ρS̄) | mean of e/(1−ρS_i) | S̄ | worst interior M | at | 2 − M | predicted e/(1−ρS_i) | sweeps | time |"
    );
    let _ = writeln!(
        s,
        "|---|---:|---:|---:|---:|---:|---:|---:|---|---:|---:|---:|---:|"
    );
    for f in &res.furnace {
        let _ = writeln!(
            s,
            "| 1/{} | {} | {:.8} | {:.2e} | {:.8} | {:.8} | {:.8} | {:.8} | ({:.3}, {:.3}, {:.3}) | {:.2e} | {:.8} | {}{} | {} |",
            f.k,
            f.points,
            f.mean,
            exact - f.mean,
            EMISSION / (1.0 - RHO * f.mean_row),
            f.mean_local,
            f.mean_row,
            f.worst,
            f.worst_at.x,
            f.worst_at.y,
            f.worst_at.z,
            exact - f.worst,
            f.worst_pred,
            f.iterations,
            if f.converged { "" } else { " (not converged)" },
            ms(f.time)
        );
    }
    let fp: Vec<(f64, f64)> = res.furnace[fit_range(res.furnace.len())]
        .iter()
        .map(|f| (1.0 / f.k as f64, (exact - f.mean).abs()))
        .collect();
    let bracketed = res
        .furnace
        .iter()
        .all(|f| EMISSION / (1.0 - RHO * f.mean_row) <= f.mean && f.mean <= f.mean_local);
    let _ = writeln!(
        s,
        "\nObserved order of the mean radiosity error: p = {:.2}. The two predictions {} the mean at every size: \
         e/(1−ρS̄) ignores that M is itself lower where S_i is lower (near the edges), \
         the mean of the local predictions ignores that a point gathers from lower neighbours.\n",
        slope(&fp),
        if bracketed { "bracket" } else { "do not always bracket" }
    );
    let _ = writeln!(
        s,
        "Energy bookkeeping (`Solution.energy`, units of flux; exact: emitted 6 = absorbed, nothing escapes). \
         Summing the discrete equations with reciprocity (`A_i K_ij = A_j K_ji`) gives the identity \
         escaped = `sum_j A_j M_j (1 − S_j)`: the flux each point sends that its row does not account for \
         (a check of the bookkeeping, independent of `Solution.energy`).\n"
    );
    let _ = writeln!(
        s,
        "| h | emitted (surfaces) | emitted (light) | absorbed | escaped | sum A_j M_j (1 − S_j) | difference | escaped / emitted | remaining |"
    );
    let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    for f in &res.furnace {
        let e = &f.energy;
        let emitted = e.light + e.surfaces;
        let _ = writeln!(
            s,
            "| 1/{} | {:.8} | {} | {:.8} | {:.8} | {:.8} | {:.1e} | {:.2e} | {:.1e} |",
            f.k,
            e.surfaces,
            e.light,
            e.absorbed,
            e.escaped,
            f.lost,
            e.escaped - f.lost,
            e.escaped / emitted,
            e.remaining
        );
    }
    let _ = writeln!(s);

    // ---- section 3
    let _ = writeln!(s, "## 3. Direct illuminance\n");
    let _ = writeln!(
        s,
        "The tube (0,0,1)–(2,0,1), intensity 1 per unit length, both distributions. Closed form: \
         `LineLight::illuminance`; quadrature: `illuminance_quadrature` (adaptive Gauss–Kronrod, tolerance 3e-14); \
         Monte Carlo: `illuminance_monte_carlo` with N uniform samples over the visible set, the mean relative error \
         against the closed form over {} seeds. The closed form's error is its relative difference from the quadrature.\n",
        plan.seeds
    );
    let cases = light_cases();
    for c in &cases {
        let _ = writeln!(
            s,
            "* **{}**: {}; P = ({}, {}, {}), n = ({:.4}, {:.4}, {:.4}), visible {:?}",
            c.short, c.name, c.p.x, c.p.y, c.p.z, c.n.x, c.n.y, c.n.z, c.visible
        );
    }
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "| configuration | distribution | closed form E | quadrature E | relative difference | closed form time | quadrature time |"
    );
    let _ = writeln!(s, "|---|---|---:|---:|---:|---:|---:|");
    for r in &res.light {
        let _ = writeln!(
            s,
            "| {} | {} | {:.15} | {:.15} | {} | {} | {} |",
            cases[r.case].short,
            r.dist.as_str(),
            r.closed,
            r.quad,
            sci(r.closed_rel(), 2),
            ms(r.closed_time),
            ms(r.quad_time)
        );
    }
    let _ = writeln!(
        s,
        "\nMonte Carlo, mean relative error (time per evaluation):\n"
    );
    let mut head = "| configuration | distribution |".to_string();
    let mut rule = "|---|---|".to_string();
    for &n in &plan.samples {
        let _ = write!(head, " N = {n} |");
        rule.push_str("---:|");
    }
    let _ = writeln!(s, "{head}\n{rule}");
    for r in &res.light {
        let _ = write!(s, "| {} | {} |", cases[r.case].short, r.dist.as_str());
        for &(_, e, t) in &r.mc {
            let _ = write!(s, " {} ({}) |", sci(e, 2), ms(t));
        }
        let _ = writeln!(s);
    }
    let mcp: Vec<f64> = res
        .light
        .iter()
        .map(|r| {
            let pts: Vec<(f64, f64)> = r.mc.iter().map(|&(n, e, _)| (n as f64, e)).collect();
            slope(&pts)
        })
        .collect();
    let (lo, hi) = (
        mcp.iter().copied().fold(f64::INFINITY, f64::min),
        mcp.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    );
    let worst_closed = res
        .light
        .iter()
        .map(LightResult::closed_rel)
        .fold(0.0, f64::max);
    let _ = writeln!(
        s,
        "\nThe Monte-Carlo error falls like N^q with q between {lo:.2} and {hi:.2} (fitted over all N; −1/2 expected). \
         The closed form agrees with the quadrature to {} relative or better in every case.\n",
        sci(worst_closed, 2)
    );
    if let Some(p) = plots {
        let _ = writeln!(
            s,
            "![relative error against time per evaluation: Monte Carlo lines, closed form squares, quadrature triangles]({})\n",
            p[2]
        );
        let _ = writeln!(
            s,
            "In the plot a closed-form or quadrature error of 0 (identical results) is drawn at 1e-16 (errors are plotted as max(error, 1e-16) on the log axis).\n"
        );
    }

    // ---- section 4
    let _ = writeln!(s, "## 4. What this means\n");
    let _ = writeln!(s, "Subface size for a given relative form-factor error (the largest measured h from which on the error stays below the target, or an extrapolation from the finest size):\n");
    let _ = writeln!(s, "| configuration | order p | 1% | 0.1% |");
    let _ = writeln!(s, "|---|---:|---|---|");
    for c in &res.cases {
        let _ = writeln!(
            s,
            "| {} | {:.2} | {} | {} |",
            c.short,
            c.order(),
            size_for(c, 1e-2),
            size_for(c, 1e-3)
        );
    }
    let row_case = FfCase {
        name: "box row sum",
        short: "box row sum",
        exact: 1.0,
        rows: res
            .rows
            .iter()
            .map(|r| FfRow {
                k: r.k,
                points: 0,
                value: r.sum,
                time: r.time,
                gap: None,
            })
            .collect(),
    };
    let _ = writeln!(
        s,
        "| {} | {:.2} | {} | {} |",
        row_case.short,
        row_case.order(),
        size_for(&row_case, 1e-2),
        size_for(&row_case, 1e-3)
    );
    let _ = writeln!(s);
    let finest = |c: &FfCase| c.rows.last().map_or(f64::NAN, |r| c.rel(r));
    let fin_k = |c: &FfCase| c.rows.last().map_or(0, |r| r.k);
    let sep = &res.cases[0];
    let edge = &res.cases[2];
    let last_row = &res.rows[res.rows.len() - 1];
    let rich_last = (res.rows.len() >= 2).then(|| {
        let prev = &res.rows[res.rows.len() - 2];
        (2.0 * last_row.sum - prev.sum, {
            let q = 2f64.powf(p_row);
            (q * last_row.sum - prev.sum) / (q - 1.0)
        })
    });
    let last_f = &res.furnace[res.furnace.len() - 1];
    let _ = writeln!(
        s,
        "* **Separated faces** (no shared edge) converge at second order, from below: at h = 1/{} the parallel unit \
         squares are off by {} relative, the corner element at h = 1/{} by {}. The error depends on h relative to the \
         distance between the faces (compare the 2 × 1 pair at distance 1/2), so faces close together need \
         proportionally smaller subfaces.",
        fin_k(sep),
        sci(finest(sep), 2),
        fin_k(&res.cases[3]),
        sci(finest(&res.cases[3]), 2)
    );
    let _ = writeln!(
        s,
        "* **Faces sharing an edge** (every corner of a room, adjacent faces of an occluder, an occluder standing on a \
         receiver) converge only at first order and always from below: the corner points on the edge contribute 0 \
         where the integrand is unbounded, and the cells next to the edge are under-resolved. At the finest size \
         the two-patch scheme allows (h = 1/{}) the shared-edge factor is still {} low; 1% would need {}, \
         far past what MAX_POINTS allows for a dense coupling.",
        fin_k(edge),
        sci(finest(edge), 2),
        size_for(edge, 1e-2)
    );
    let _ = writeln!(
        s,
        "* **Closed box**: the row sum misses 1 − S = {} at h = 1/{}, and in the furnace the mean radiosity is \
         {} low (relative) at h = 1/{}: with reflectance ρ a row-sum deficit 1 − S lowers M by about \
         ρ (1 − S) / (1 − ρ S) relative, and the lost flux appears as \"escaped\" in the energy bookkeeping \
         although the box is closed. {}The solver does not extrapolate.",
        sci(1.0 - last_row.sum, 2),
        last_row.k,
        sci((exact - last_f.mean) / exact, 2),
        last_f.k,
        rich_last.map_or(String::new(), |(r1, rp)| format!(
            "Richardson extrapolation of the row sum from h = 1/{} and 1/{} leaves 1 − S* = {:+.1e} with p = 1 \
             and {:+.1e} with the observed p = {p_row:.2} (fitted on these same sizes, so partly circular). ",
            res.rows[res.rows.len() - 2].k,
            last_row.k,
            1.0 - r1,
            1.0 - rp
        ))
    );
    let worst_closed = res
        .light
        .iter()
        .map(LightResult::closed_rel)
        .fold(0.0, f64::max);
    let slow_closed = res.light.iter().map(|r| r.closed_time).fold(0.0, f64::max);
    let n_for_1 = res
        .light
        .iter()
        .filter_map(|r| r.mc.last().map(|&(n, e, _)| n as f64 * (e / 1e-2).powi(2)))
        .fold(0.0, f64::max);
    let _ = writeln!(
        s,
        "* **Visibility is exact** (the shadow functions are decided in exact arithmetic), so with occluders the only \
         errors are still the discretisation of the form-factor integrals and binary64 rounding. The direct term is \
         a closed form that agrees with adaptive quadrature to {} relative here, in at most {} per evaluation; \
         Monte Carlo would need about {:.0} samples per point for a mean error of 1% in the worst of these \
         configurations (extrapolated from N = {} with N^(−1/2)). At any practical subface size the form factors, \
         not the direct light, dominate the error of a radiosity solution.",
        sci(worst_closed, 2),
        ms(slow_closed),
        n_for_1,
        plan.samples.last().copied().unwrap_or(0)
    );
    s
}

fn plots(res: &Results) -> [String; 3] {
    let mut series = Vec::new();
    let mut ks: Vec<u32> = Vec::new();
    for (i, c) in res.cases.iter().enumerate() {
        ks.extend(c.rows.iter().map(|r| r.k));
        series.push(Series {
            label: format!("{} (p = {:.2})", c.short, c.order()),
            color: COLORS[i],
            dashed: false,
            line: true,
            marker: Marker::Circle,
            points: c
                .rows
                .iter()
                .map(|r| (1.0 / r.k as f64, c.err(r)))
                .collect(),
        });
    }
    series.push(Series {
        label: "box row sum 1 − S".into(),
        color: COLORS[4],
        dashed: true,
        line: true,
        marker: Marker::Square,
        points: res
            .rows
            .iter()
            .map(|r| (1.0 / r.k as f64, (1.0 - r.sum).abs()))
            .collect(),
    });
    series.push(Series {
        label: "furnace 2 − mean M".into(),
        color: COLORS[5],
        dashed: true,
        line: true,
        marker: Marker::Triangle,
        points: res
            .furnace
            .iter()
            .map(|f| (1.0 / f.k as f64, (2.0 - f.mean).abs()))
            .collect(),
    });
    // Reference slopes through the finest parallel-plate and shared-edge points.
    for (p, case, color) in [(2, 0usize, "#999"), (1, 2usize, "#bbb")] {
        if let Some(c) = res.cases.get(case) {
            if let Some(last) = c.rows.last() {
                let e = c.err(last);
                let h0 = 1.0 / last.k as f64;
                let pts = c
                    .rows
                    .iter()
                    .map(|r| {
                        let h = 1.0 / r.k as f64;
                        (h, e * (h / h0).powi(p) * 0.5)
                    })
                    .collect();
                series.push(Series {
                    label: format!("slope {p} (reference)"),
                    color,
                    dashed: true,
                    line: true,
                    marker: Marker::None,
                    points: pts,
                });
            }
        }
    }
    ks.extend(res.furnace.iter().map(|f| f.k));
    let vs_h = loglog(
        &Axes {
            title: "Form factors, box row sum, furnace: error against subface size".into(),
            xlabel: "subface size h".into(),
            ylabel: "absolute error".into(),
            xticks: Some(h_ticks(&ks)),
        },
        &series,
    );
    let series_t: Vec<Series> = res
        .cases
        .iter()
        .enumerate()
        .map(|(i, c)| Series {
            label: c.short.to_string(),
            color: COLORS[i],
            dashed: false,
            line: true,
            marker: Marker::Circle,
            points: c.rows.iter().map(|r| (r.time * 1e3, c.err(r))).collect(),
        })
        .collect();
    let vs_t = loglog(
        &Axes {
            title: "Form factors: error against time".into(),
            xlabel: "time per form factor (ms, median)".into(),
            ylabel: "absolute error".into(),
            xticks: None,
        },
        &series_t,
    );
    let cases = light_cases();
    let mut series_l = Vec::new();
    for r in &res.light {
        let color = COLORS[r.case];
        let dashed = r.dist == Distribution::Isotropic;
        let name = format!("{} {}", cases[r.case].short, r.dist.as_str());
        series_l.push(Series {
            label: format!("{name}: Monte Carlo"),
            color,
            dashed,
            line: true,
            marker: Marker::Circle,
            points: r.mc.iter().map(|&(_, e, t)| (t * 1e6, e)).collect(),
        });
    }
    for r in &res.light {
        let name = format!("{} {}", cases[r.case].short, r.dist.as_str());
        series_l.push(Series {
            label: format!("{name}: closed form"),
            color: COLORS[r.case],
            dashed: false,
            line: false,
            marker: Marker::Square,
            points: vec![(r.closed_time * 1e6, r.closed_rel().max(1e-16))],
        });
    }
    series_l.push(Series {
        label: "quadrature (all)".into(),
        color: "#555",
        dashed: false,
        line: false,
        marker: Marker::Triangle,
        points: res
            .light
            .iter()
            .map(|r| (r.quad_time * 1e6, r.closed_rel().max(1e-16)))
            .collect(),
    });
    let light = loglog(
        &Axes {
            title: "Direct illuminance: relative error against time per evaluation".into(),
            xlabel: "time per evaluation (µs, median)".into(),
            ylabel: "relative error (floor 1e-16)".into(),
            xticks: None,
        },
        &series_l,
    );
    [vs_h, vs_t, light]
}

// ------------------------------------------------------------ command

fn measure(plan: &Plan) -> Result<Results, String> {
    let wall = Instant::now();
    let steps = 3 * plan.pair_sizes.len()
        + plan.point_sizes.len()
        + plan.row_sizes.len()
        + plan.furnace_sizes.len()
        + 2 * light_cases().len();
    let mut progress = Steps::new(steps as f64);
    let mut cases = vec![
        pair_case(
            plan,
            &mut progress,
            "parallel opposed unit squares at distance 1",
            "parallel squares",
            parallel_rectangles(1.0, 1.0, 1.0),
            horizontal(1.0, 1.0, 0.0, true),
            horizontal(1.0, 1.0, 1.0, false),
        )?,
        pair_case(
            plan,
            &mut progress,
            "parallel opposed 2 × 1 rectangles at distance 1/2",
            "parallel 2×1",
            parallel_rectangles(2.0, 1.0, 0.5),
            horizontal(2.0, 1.0, 0.0, true),
            horizontal(2.0, 1.0, 0.5, false),
        )?,
        pair_case(
            plan,
            &mut progress,
            "perpendicular unit squares sharing an edge",
            "shared edge",
            perpendicular_rectangles_common_edge(1.0, 1.0, 1.0),
            horizontal(1.0, 1.0, 0.0, true),
            // The wall y = 0, facing +y (towards the floor square).
            vec![
                [0.0, 0.0, 0.0],
                [0.0, 0.0, 1.0],
                [1.0, 0.0, 1.0],
                [1.0, 0.0, 0.0],
            ],
        )?,
    ];
    cases.push(point_case(plan, &mut progress)?);
    let rows = row_sums(plan, &mut progress)?;
    let furnace = furnace(plan, &mut progress)?;
    let light = illuminance_runs(plan, &mut progress);
    progress.finish();
    Ok(Results {
        cases,
        rows,
        furnace,
        light,
        wall: wall.elapsed().as_secs_f64(),
    })
}

/// `penumbra accuracy`.
pub fn run_accuracy(report: Option<&str>, quick: bool) -> ExitCode {
    let plan = Plan::new(quick);
    let res = match measure(&plan) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(3);
        }
    };
    let mut command = "penumbra accuracy".to_string();
    if quick {
        command.push_str(" --quick");
    }
    match report {
        None => {
            print!("{}", markdown(&plan, &res, None, &command));
            ExitCode::SUCCESS
        }
        Some(path) => {
            let p = Path::new(path);
            let _ = write!(command, " --report {path}");
            let stem = p.file_stem().map_or("interreflection".into(), |s| {
                s.to_string_lossy().to_string()
            });
            let names = [
                format!("{stem}-error-vs-h.svg"),
                format!("{stem}-error-vs-time.svg"),
                format!("{stem}-illuminance.svg"),
            ];
            let md = markdown(
                &plan,
                &res,
                Some([&names[0], &names[1], &names[2]]),
                &command,
            );
            let dir = p.parent().unwrap_or(Path::new(""));
            let written = std::fs::write(p, md).and_then(|_| {
                plots(&res)
                    .iter()
                    .zip(&names)
                    .try_for_each(|(svg, n)| std::fs::write(dir.join(n), svg))
            });
            if let Err(e) = written {
                eprintln!("error: {path}: {e}");
                return ExitCode::from(2);
            }
            eprintln!("wrote {path} and its plots {}", names.join(", "));
            ExitCode::SUCCESS
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slope_of_a_power_law() {
        let pts: Vec<(f64, f64)> = [0.5, 0.25, 0.125]
            .iter()
            .map(|&h| (h, 3.0 * h * h))
            .collect();
        assert!((slope(&pts) - 2.0).abs() < 1e-12);
        assert_eq!(fit_range(5), 2..5);
        assert_eq!(fit_range(2), 0..2);
    }

    #[test]
    fn cube_walls_face_inward() {
        let walls: Vec<String> = cube_walls()
            .iter()
            .map(|(n, v)| receiver_json(n, v, ""))
            .collect();
        let scene = scene_of(&walls).unwrap();
        let centre = DVec3::splat(0.5);
        for p in radiosity::patches(&scene) {
            assert!(p.normal.dot(centre - p.polygon[0]) > 0.0, "{}", p.label);
        }
    }

    #[test]
    fn corner_element_converges_to_the_closed_form() {
        let scene = scene_of(&[receiver_json("b", &horizontal(1.0, 1.0, 1.0, false), "")]).unwrap();
        let exact = differential_to_parallel_rectangle(1.0, 1.0, 1.0);
        let e = |k: f64| {
            let f =
                radiosity::point_form_factor(&scene, DVec3::ZERO, DVec3::Z, 0, 1.0 / k).unwrap();
            (f - exact).abs()
        };
        let (e8, e16) = (e(8.0), e(16.0));
        assert!(e16 < 1e-4, "{e16}");
        // Second order: halving h quarters the error.
        assert!((e8 / e16 - 4.0).abs() < 0.1, "{}", e8 / e16);
    }

    #[test]
    fn civil_date_has_the_iso_shape() {
        let d = today();
        assert_eq!(d.len(), 10);
        assert_eq!(&d[4..5], "-");
        assert_eq!(&d[7..8], "-");
    }
}
