//! Criterion benchmarks of the shadow pipeline, for each kernel (`f64`,
//! `filtered`, `exact`): per occluder size (hulls of 8 to 10,000 points on a
//! sphere over three receivers), per occluder count (1 to 10,000 small boxes
//! over three receivers) and per named scene family. The scenes are those of
//! `penumbra bench` (both draw them from `penumbra::testing::families`), so
//! the two agree.
//!
//! Each measured iteration computes every pair of the workload's scenes on
//! one thread (`scene_pairs`, the order of `scene_shadows`); the throughput is
//! given in pairs. Building the 10,000-vertex hull (exact construction and
//! validation) takes minutes, and one exact iteration on it tens of seconds:
//! set `PENUMBRA_BENCH_MAX_VERTICES` (default 10000) and
//! `PENUMBRA_BENCH_MAX_OCCLUDERS` (default 10000) to leave out the largest
//! sizes, e.g. `PENUMBRA_BENCH_MAX_VERTICES=1000 cargo bench --bench shadows`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use penumbra::kernel::{Filtered, Rational, Scalar};
use penumbra::testing::families::{boxes_scene, sample, sphere_scene, Family};
use penumbra::{at_kernel_scale, Construction, PairOptions, Scene};
use std::hint::black_box;
use std::time::Duration;

fn limit(var: &str, default: usize) -> usize {
    std::env::var(var)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn pairs(scenes: &[Scene<Rational>]) -> u64 {
    scenes
        .iter()
        .map(|s| (s.occluders.len() * s.receivers.len()) as u64)
        .sum()
}

/// Every pair of each scene on this thread, in the order of `scene_shadows`
/// (as `penumbra bench` runs them).
fn run<N: Scalar>(scenes: &[Scene<N>]) {
    let options = PairOptions::loops(Construction::HullIntersection);
    for s in scenes {
        let _ = black_box(at_kernel_scale(black_box(s), |s| {
            penumbra::scene_pairs(s, options, false)
        }));
    }
}

/// The three kernels on one workload, in one group.
fn kernels(c: &mut Criterion, group: &str, id: &str, scenes: &[Scene<Rational>], big: bool) {
    let f64s: Vec<Scene<f64>> = scenes.iter().map(|s| s.convert()).collect();
    let filtered: Vec<Scene<Filtered>> = scenes.iter().map(|s| s.convert()).collect();
    let mut g = c.benchmark_group(group);
    g.throughput(Throughput::Elements(pairs(scenes)));
    if big {
        g.sample_size(10);
        g.warm_up_time(Duration::from_millis(100));
        g.measurement_time(Duration::from_secs(1));
    } else {
        g.warm_up_time(Duration::from_millis(500));
        g.measurement_time(Duration::from_secs(2));
    }
    g.bench_function(BenchmarkId::new("f64", id), |b| b.iter(|| run(&f64s)));
    g.bench_function(BenchmarkId::new("filtered", id), |b| {
        b.iter(|| run(&filtered))
    });
    g.bench_function(BenchmarkId::new("exact", id), |b| b.iter(|| run(scenes)));
    g.finish();
}

fn occluder_size(c: &mut Criterion) {
    let max = limit("PENUMBRA_BENCH_MAX_VERTICES", 10_000);
    for n in [8usize, 100, 1000, 10_000] {
        if n > max {
            continue;
        }
        let scene = sphere_scene(n);
        kernels(c, "occluder_size", &n.to_string(), &[scene], n >= 1000);
    }
}

fn occluder_count(c: &mut Criterion) {
    let max = limit("PENUMBRA_BENCH_MAX_OCCLUDERS", 10_000);
    for n in [1usize, 100, 1000, 10_000] {
        if n > max {
            continue;
        }
        let scene = Scene::from_desc(&boxes_scene(n, 1)).expect("a valid box scene");
        kernels(c, "occluder_count", &n.to_string(), &[scene], n >= 1000);
    }
}

fn family(c: &mut Criterion) {
    for &f in Family::ALL {
        let scenes: Vec<Scene<Rational>> = sample(f, 8, 1)
            .iter()
            .map(|g| Scene::from_desc(&g.desc).expect("sample returns valid scenes"))
            .collect();
        kernels(c, "family", f.name(), &scenes, false);
    }
}

criterion_group!(benches, occluder_size, occluder_count, family);
criterion_main!(benches);
