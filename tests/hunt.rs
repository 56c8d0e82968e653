//! `penumbra hunt` against candidates with planted defects.
//!
//! The candidates are this test binary itself: run with the environment
//! variable `PENUMBRA_PLANTED` set, its test `planted_candidate` reads the
//! scene named by `PENUMBRA_PLANTED_SCENE`, computes the exact loops, plants
//! the named defect and writes the document to `PENUMBRA_PLANTED_OUT` (the
//! hunt's `{out}`, since the test harness writes to standard output). Every
//! other test runs the real `penumbra hunt` on one of them and checks what
//! it wrote: the defect found, the minimal scene (valid, failing the same way
//! when checked again, and no larger than the first failing scene in any
//! measure, computed here), and the reproduction command.

use penumbra::io::output::shadows_json;
use penumbra::io::scene::{parse_scene, SceneDesc};
use penumbra::kernel::{Filtered, Rational};
use penumbra::{scene_shadows, Case, Construction, PairOptions, Scene};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_penumbra");

/// The planted candidate (does nothing unless `PENUMBRA_PLANTED` is set).
#[test]
fn planted_candidate() {
    let Ok(defect) = std::env::var("PENUMBRA_PLANTED") else {
        return;
    };
    let var = |name: &str| std::env::var(name).unwrap_or_default();
    let text = std::fs::read_to_string(var("PENUMBRA_PLANTED_SCENE")).unwrap_or_default();
    let Ok(scene) = Scene::from_json(&text) else {
        eprintln!("planted: not a valid scene");
        std::process::exit(2);
    };
    if defect == "point-light-crash" && scene.light.q1 == scene.light.q2 {
        eprintln!("planted: a point light is not supported");
        std::process::exit(3);
    }
    if defect == "point-light-garbage" && scene.light.q1 == scene.light.q2 {
        std::fs::write(var("PENUMBRA_PLANTED_OUT"), "{\"pairs\": 7}").expect("writable");
        std::process::exit(0);
    }
    if defect == "hang"
        && scene
            .occluders
            .iter()
            .any(|o| o.polyhedron.vertices().len() > 8)
    {
        std::thread::sleep(std::time::Duration::from_secs(60));
    }
    let fast = scene.convert::<Filtered>();
    let mut pairs = scene_shadows(&fast, PairOptions::loops(Construction::HullIntersection))
        .expect("exact shadows");
    for p in &mut pairs {
        match defect.as_str() {
            "drop-umbra-vertex" if p.umbra.len() >= 3 => {
                p.umbra.pop();
            }
            "clockwise" if p.penumbra.len() >= 3 => p.penumbra.reverse(),
            "wrong-case" if p.case == Case::Nested => p.case = Case::Crossing,
            // a rare defect (about one scene in 180 of the families other
            // than critical-umbra, huge-tiny, tall and crossing-floor), for
            // measuring search and shrink times by hand (docs/hunt.md)
            "truncate-10" => {
                p.penumbra.truncate(10);
                p.umbra.truncate(10);
            }
            _ => {}
        }
    }
    let doc = shadows_json(&fast, &pairs, "planted");
    std::fs::write(var("PENUMBRA_PLANTED_OUT"), doc.to_string()).expect("writable output");
    std::process::exit(0);
}

/// The hunt's candidate command for a planted defect.
fn planted(defect: &str) -> String {
    let me = std::env::current_exe().expect("the test binary");
    format!(
        "PENUMBRA_PLANTED={defect} PENUMBRA_PLANTED_SCENE={{scene}} PENUMBRA_PLANTED_OUT={{out}} \
         '{}' planted_candidate --exact --quiet --nocapture --test-threads=1",
        me.display()
    )
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("penumbra-hunt-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run_hunt(candidate: &str, out: &Path, extra: &[&str]) -> Output {
    let out = out.to_str().unwrap();
    let mut args = vec![
        "hunt",
        "--candidate",
        candidate,
        "--out",
        out,
        "--seed",
        "3",
        "--samples",
        "100",
    ];
    if !extra.contains(&"--jobs") {
        args.extend(["--jobs", "2"]);
    }
    args.extend_from_slice(extra);
    Command::new(BIN)
        .args(&args)
        .output()
        .expect("penumbra runs")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn read_scene(p: &Path) -> SceneDesc {
    parse_scene(&std::fs::read_to_string(p).expect("a scene file")).expect("a scene")
}

/// The measures the minimal scene must not exceed, computed here.
#[derive(Debug)]
struct Measures {
    receivers: usize,
    occluders: usize,
    vertices: usize,
    bits_sum: u64,
    bits_max: u64,
    light_sq: Rational,
}

fn measures(d: &SceneDesc) -> Measures {
    let mut coords: Vec<&Rational> = Vec::new();
    let mut vertices = 0;
    for o in &d.occluders {
        vertices += o.vertices.len();
        coords.extend(o.vertices.iter().flatten());
    }
    for r in &d.receivers {
        vertices += r.vertices.len();
        coords.extend(r.vertices.iter().flatten());
    }
    coords.extend(d.light.q1.iter().chain(d.light.q2.iter()));
    let bits: Vec<u64> = coords
        .iter()
        .map(|q| q.numer().bits() + q.denom().bits())
        .collect();
    let light_sq = (0..3)
        .map(|a| {
            let v = &d.light.q2[a] - &d.light.q1[a];
            &v * &v
        })
        .sum();
    Measures {
        receivers: d.receivers.len(),
        occluders: d.occluders.len(),
        vertices,
        bits_sum: bits.iter().sum(),
        bits_max: bits.iter().copied().max().unwrap_or(0),
        light_sq,
    }
}

fn assert_no_larger(min: &SceneDesc, first: &SceneDesc) {
    let (m, f) = (measures(min), measures(first));
    assert!(
        m.receivers <= f.receivers
            && m.occluders <= f.occluders
            && m.vertices <= f.vertices
            && m.bits_sum <= f.bits_sum
            && m.bits_max <= f.bits_max
            && m.light_sq <= f.light_sq,
        "minimal {m:?} larger than first {f:?} in some measure"
    );
}

/// The measures of the minimal and of the first failing scene of `dir`.
fn sizes(dir: &Path) -> (Measures, Measures) {
    (
        measures(&read_scene(&dir.join("minimal.scene.json"))),
        measures(&read_scene(&dir.join("first.scene.json"))),
    )
}

/// `(kind, region)` of every defect of a `penumbra-check/1` report.
fn defects(report: &Value) -> Vec<(String, Option<String>)> {
    let mut out = Vec::new();
    let mut take = |ds: &Value| {
        for d in ds.as_array().into_iter().flatten() {
            out.push((
                d["kind"].as_str().unwrap_or("").to_string(),
                d.get("region").and_then(|r| r.as_str()).map(String::from),
            ));
        }
    };
    take(&report["defects"]);
    for p in report["pairs"].as_array().into_iter().flatten() {
        take(&p["defects"]);
    }
    out
}

/// Checks a found failure: exit 1, the defect line, the files, the minimal
/// scene valid and no larger, and the reproduction command failing again
/// with the exit status `repro_status`. Returns the minimal scene's text.
fn assert_found(out: &Output, dir: &Path, defect_line: &str, repro_status: i32) -> String {
    let stdout = text(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(1),
        "stdout:\n{stdout}\nstderr:\n{}",
        text(&out.stderr)
    );
    assert!(
        stdout
            .lines()
            .any(|l| l == format!("defect: {defect_line}")),
        "expected `defect: {defect_line}` in\n{stdout}"
    );
    let minimal = dir.join("minimal.scene.json");
    let min_text = std::fs::read_to_string(&minimal).unwrap();
    assert!(Scene::from_json(&min_text).is_ok(), "a valid minimal scene");
    assert_no_larger(
        &read_scene(&minimal),
        &read_scene(&dir.join("first.scene.json")),
    );
    let line = std::fs::read_to_string(dir.join("repro.sh")).unwrap();
    assert_eq!(line.trim_end().lines().count(), 1, "one line: {line}");
    assert!(stdout.contains(line.trim_end()), "the command is printed");
    let again = Command::new("sh")
        .arg("-c")
        .arg(line.trim_end())
        .output()
        .unwrap();
    assert_eq!(
        again.status.code(),
        Some(repro_status),
        "the reproduction command fails again: {}",
        text(&again.stderr)
    );
    min_text
}

/// For a defect of the document: the saved candidate output checked again
/// by `penumbra check` shows the same defect kind (and loop).
fn assert_checks_again(dir: &Path, kind: &str, region: Option<&str>) {
    let check = Command::new(BIN)
        .args(["check", "--samples", "100", "--report", "-"])
        .arg(dir.join("minimal.scene.json"))
        .arg(dir.join("minimal.shadows.json"))
        .output()
        .unwrap();
    assert_eq!(check.status.code(), Some(1), "{}", text(&check.stderr));
    let report: Value = serde_json::from_slice(&check.stdout).unwrap();
    let found = defects(&report);
    assert!(
        found
            .iter()
            .any(|(k, r)| k == kind && (region.is_none() || r.as_deref() == region)),
        "{kind} {region:?} not among {found:?}"
    );
}

#[test]
fn a_dropped_umbra_vertex_is_found_and_shrunk() {
    let dir = tmp("umbra");
    let out = run_hunt(
        &planted("drop-umbra-vertex"),
        &dir,
        &[
            "--family",
            "random-hull",
            "--family",
            "flat",
            "--cases",
            "20",
        ],
    );
    let stdout = text(&out.stdout);
    let kind = stdout
        .lines()
        .find_map(|l| l.strip_prefix("defect: umbra: "))
        .unwrap_or_else(|| panic!("an umbra defect in\n{stdout}\n{}", text(&out.stderr)))
        .to_string();
    assert_found(&out, &dir, &format!("umbra: {kind}"), 1);
    assert_checks_again(&dir, &kind, Some("umbra"));
    let (m, f) = sizes(&dir);
    assert!(
        m.receivers < f.receivers && m.bits_sum < f.bits_sum,
        "{m:?} {f:?}"
    );
}

#[test]
fn a_clockwise_loop_is_found_shrunk_deterministically_and_replayed() {
    let dir = tmp("cw");
    let args = [
        "--family",
        "random-hull",
        "--family",
        "touching",
        "--cases",
        "10",
    ];
    let out = run_hunt(&planted("clockwise"), &dir, &args);
    let first = assert_found(&out, &dir, "penumbra: clockwise", 1);
    assert_checks_again(&dir, "clockwise", Some("penumbra"));
    let (m, f) = sizes(&dir);
    assert!(
        m.vertices < f.vertices && m.bits_sum < f.bits_sum,
        "{m:?} {f:?}"
    );
    // the first failing scene is `penumbra gen`'s scene of that family and
    // index, for the same seed
    let summary = std::fs::read_to_string(dir.join("summary.txt")).unwrap();
    let origin = summary
        .split("first failing scene: ")
        .nth(1)
        .and_then(|r| r.split(" (").next())
        .unwrap()
        .to_string();
    let (family, k) = origin.split_once(" #").expect("FAMILY #k");
    let corpus = tmp("cw-gen");
    let gen = Command::new(BIN)
        .args(["gen", family, "--count", k, "--seed", "3", "--out"])
        .arg(&corpus)
        .output()
        .unwrap();
    assert!(gen.status.success(), "{}", text(&gen.stderr));
    let json =
        |p: &Path| -> Value { serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap() };
    assert_eq!(
        json(&corpus.join(format!(
            "{family}-{:04}.scene.json",
            k.parse::<usize>().unwrap()
        ))),
        json(&dir.join("first.scene.json"))
    );
    // the same seed gives the same minimal scene, whatever the jobs
    let dir2 = tmp("cw2");
    let mut args1 = args.to_vec();
    args1.extend(["--jobs", "1"]);
    let out2 = run_hunt(&planted("clockwise"), &dir2, &args1);
    let second = assert_found(&out2, &dir2, "penumbra: clockwise", 1);
    assert_eq!(first, second, "shrinking is deterministic");
    // the minimal scene, as a regression, is found again first
    let regs = tmp("cw-regressions");
    std::fs::copy(dir.join("minimal.scene.json"), regs.join("old.scene.json")).unwrap();
    let dir3 = tmp("cw3");
    let out3 = run_hunt(
        &planted("clockwise"),
        &dir3,
        &["--cases", "0", "--regressions", regs.to_str().unwrap()],
    );
    assert_found(&out3, &dir3, "penumbra: clockwise", 1);
    let summary = std::fs::read_to_string(dir3.join("summary.txt")).unwrap();
    assert!(summary.contains("old.scene.json"), "{summary}");
}

#[test]
fn a_wrong_case_label_on_enclosure_is_found() {
    let dir = tmp("case");
    let out = run_hunt(
        &planted("wrong-case"),
        &dir,
        &["--family", "nested", "--family", "random", "--cases", "10"],
    );
    assert_found(&out, &dir, "wrong-case (expected nested)", 1);
    assert_checks_again(&dir, "wrong-case", None);
    let (m, f) = sizes(&dir);
    assert!(
        m.receivers < f.receivers && m.vertices < f.vertices,
        "{m:?} {f:?}"
    );
}

#[test]
fn a_crash_on_a_point_light_is_found() {
    let dir = tmp("crash");
    let out = run_hunt(
        &planted("point-light-crash"),
        &dir,
        &[
            "--family",
            "flat",
            "--family",
            "point-light",
            "--cases",
            "10",
        ],
    );
    assert_found(&out, &dir, "crash", 3);
    let min = read_scene(&dir.join("minimal.scene.json"));
    assert_eq!(min.light.q1, min.light.q2);
    // nothing but the point light is needed to crash
    assert!(min.receivers.is_empty() && min.occluders.is_empty());
    let stderr = std::fs::read_to_string(dir.join("minimal.stderr.txt")).unwrap();
    assert!(stderr.contains("point light"), "{stderr}");
}

#[test]
fn output_that_is_not_a_document_is_found() {
    let dir = tmp("garbage");
    let out = run_hunt(
        &planted("point-light-garbage"),
        &dir,
        &["--family", "point-light", "--cases", "4"],
    );
    // `check` on the saved output exits 2: not a shadows document
    assert_found(&out, &dir, "not-a-document", 2);
    assert!(!dir.join("minimal.report.json").exists());
}

#[test]
fn the_time_budget_ends_the_search() {
    let dir = tmp("time");
    let cmd = format!("'{BIN}' shadow {{scene}}");
    let start = std::time::Instant::now();
    let out = run_hunt(&cmd, &dir, &["--cases", "100000", "--time", "1"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(start.elapsed().as_secs() < 30, "took {:?}", start.elapsed());
    let stderr = text(&out.stderr);
    let n: usize = stderr
        .split("no failure in ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("a count in {stderr}"));
    assert!(n < 100000);
}

#[test]
fn a_hang_is_stopped_and_found() {
    let dir = tmp("hang");
    let start = std::time::Instant::now();
    let out = run_hunt(
        &planted("hang"),
        &dir,
        &[
            "--family",
            "collinear-vertices",
            "--cases",
            "4",
            "--candidate-timeout",
            "1",
        ],
    );
    assert_found(&out, &dir, "timeout", 124);
    // each hanging run was stopped (they would sleep a minute)
    assert!(start.elapsed().as_secs() < 55, "took {:?}", start.elapsed());
}

#[test]
fn the_exact_candidate_passes() {
    let dir = tmp("exact");
    let cmd = format!("'{BIN}' shadow {{scene}}");
    let out = run_hunt(
        &cmd,
        &dir.join("never"),
        &[
            "--family",
            "critical-umbra",
            "--family",
            "nested",
            "--family",
            "huge-tiny",
            "--cases",
            "6",
        ],
    );
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("no failure in 6 scene"));
    assert!(!dir.join("never").exists(), "nothing written");
}

#[test]
fn a_command_that_cannot_run_is_unusable_input() {
    let dir = tmp("unusable");
    let out = run_hunt("no-such-command-penumbra {scene}", &dir, &["--cases", "3"]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = text(&out.stderr);
    assert!(stderr.contains("cannot run"), "{stderr}");
    assert!(stderr.contains("not found"), "its standard error: {stderr}");
}

#[test]
fn bad_options_are_unusable_input() {
    let dir = tmp("bad");
    for extra in [
        &["--family", "no-such-family"][..],
        &["--candidate-timeout", "0"],
        &["--dist", "-1"],
        &["--jobs", "0"],
    ] {
        let out = run_hunt("true", &dir, extra);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{extra:?}: {}",
            text(&out.stderr)
        );
    }
}
