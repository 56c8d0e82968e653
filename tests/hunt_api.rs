//! The hunt from Rust: the crate's own plain binary64 pipeline
//! (`testing::candidate::binary64`) as the implementation under test.
//! On the `critical-umbra` family (an umbra a few ulps from a segment) and
//! at coordinates near 2^±400 (`huge-tiny`) it is wrong; the minimal scene
//! must still fail the same way when judged again here, be no larger than
//! the first failing scene, and be the same on a second run.

use penumbra::io::scene::SceneDesc;
use penumbra::oracle::{check, Tolerances};
use penumbra::testing::candidate::binary64;
use penumbra::testing::families::Family;
use penumbra::testing::hunt::{hunt_fn, FailureKind, HuntConfig, HuntResult};
use penumbra::Scene;

fn config() -> HuntConfig {
    HuntConfig {
        families: vec![Family::CriticalUmbra, Family::HugeTiny],
        cases: 20,
        seed: 5,
        jobs: 2,
        ..HuntConfig::default()
    }
}

fn tol() -> Tolerances {
    Tolerances {
        samples: 100,
        ..Tolerances::default()
    }
}

fn points(d: &SceneDesc) -> usize {
    d.occluders.iter().map(|o| o.vertices.len()).sum::<usize>()
        + d.receivers.iter().map(|r| r.vertices.len()).sum::<usize>()
}

#[test]
fn the_binary64_pipeline_is_caught_and_its_failure_shrunk() {
    let HuntResult::Found(found) = hunt_fn(&config(), &tol(), binary64) else {
        panic!("binary64 fails on huge-tiny scenes");
    };
    eprintln!(
        "{} on {}: {}",
        found.kind, found.first.origin, found.minimal_failure.detail
    );
    // judged again, independently of the hunt's own bookkeeping
    let scene = Scene::from_desc(&found.minimal).expect("a valid minimal scene");
    match &found.kind {
        FailureKind::Defect { kind, region, .. } => {
            let doc = binary64(&scene).expect("a document");
            let report = check(&scene, &doc, &tol());
            assert!(
                report
                    .all_defects()
                    .any(|d| d.kind() == kind && d.region() == *region),
                "the minimal scene fails with {} again:\n{}",
                found.kind,
                report.summary()
            );
        }
        // a coordinate that is not finite: no document
        FailureKind::NotDocument => assert!(binary64(&scene).is_none()),
        other => panic!("binary64 neither crashes nor hangs, yet {other}"),
    }
    let (m, f) = (&found.minimal, &found.first.desc);
    assert!(m.receivers.len() <= f.receivers.len());
    assert!(m.occluders.len() <= f.occluders.len());
    assert!(points(m) <= points(f));
    assert!(
        m.receivers.len() + m.occluders.len() < f.receivers.len() + f.occluders.len()
            || points(m) < points(f),
        "something was shrunk"
    );
    // the same answer on a second run, with one job
    let again = hunt_fn(
        &HuntConfig {
            jobs: 1,
            ..config()
        },
        &tol(),
        binary64,
    );
    let HuntResult::Found(again) = again else {
        panic!("found again")
    };
    assert_eq!(again.minimal, found.minimal);
}

#[test]
fn a_panicking_implementation_is_a_crash() {
    let panicky = |s: &Scene<penumbra::kernel::Rational>| {
        assert!(s.occluders.len() < 2, "too many occluders");
        binary64(s)
    };
    // boxes scenes have one occluder; the planted panic needs two, so this
    // exercises the search over passing scenes and nothing else
    let config = HuntConfig {
        families: vec![Family::Touching],
        cases: 4,
        ..HuntConfig::default()
    };
    assert!(matches!(
        hunt_fn(&config, &tol(), panicky),
        HuntResult::NotFound { cases_run: 4, .. }
    ));
    let always = |_: &Scene<penumbra::kernel::Rational>| -> Option<_> { panic!("planted") };
    let HuntResult::Found(found) = hunt_fn(&config, &tol(), always) else {
        panic!("a panic is a failure")
    };
    assert_eq!(found.kind, FailureKind::Crash);
    assert!(found.minimal_failure.detail.contains("planted"));
    // nothing is needed to panic: every receiver and occluder goes
    assert!(found.minimal.receivers.is_empty() && found.minimal.occluders.is_empty());
}
