//! Property-test CI with the oracle, the way a downstream project would wire
//! it (docs/oracle.md): a deliberately inexact implementation, this crate's
//! own plain-binary64 loops (`scene.convert::<f64>()` then `scene_shadows`),
//! is checked against the exact loops on random scenes.
//!
//! * With tolerances suited to binary64 (1e-9), every generated scene passes.
//! * With zero tolerances the same implementation fails, and proptest
//!   reports the shrunk scene together with the oracle's summary: the second
//!   test shows (and checks) what such a failure looks like.

use penumbra::io::scene::{PairDoc, RegionDoc, ShadowsDoc};
use penumbra::kernel::{Point3, Rational, Scalar};
use penumbra::oracle::{check, Report, Tolerances};
use penumbra::{scene_shadows, Construction, Scene};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestError, TestRng, TestRunner};

/// A random scene: a tetrahedron with generic rational vertices (thirds,
/// sevenths, elevenths) between heights 1 and 4, a tube light at heights 8
/// to 12 (sometimes a point light), the floor z = 0 and a tilted receiver.
#[derive(Debug, Clone)]
struct SceneSpec {
    tetra: [[(i64, i64); 3]; 4],
    q1: [i64; 3],
    q2: [i64; 3],
    point_light: bool,
}

fn coord() -> impl Strategy<Value = (i64, i64)> {
    (-40i64..40, prop::sample::select(vec![3i64, 7, 11]))
}

fn vertex() -> impl Strategy<Value = ((i64, i64), (i64, i64), (i64, i64))> {
    (coord(), coord(), (11i64..44, Just(11i64)))
}

fn spec() -> impl Strategy<Value = SceneSpec> {
    (
        [vertex(), vertex(), vertex(), vertex()],
        [-8i64..8, -8i64..8, 8i64..12],
        [-8i64..8, -8i64..8, 8i64..12],
        prop::bool::weighted(0.1),
    )
        .prop_map(|(t, q1, q2, point_light)| SceneSpec {
            tetra: t.map(|(x, y, z)| [x, y, z]),
            q1,
            q2,
            point_light,
        })
}

fn frac((n, d): (i64, i64)) -> String {
    format!("\"{n}/{d}\"")
}

/// The scene's JSON text, or `None` for a flat tetrahedron.
fn scene_text(s: &SceneSpec) -> Option<String> {
    let r = |(n, d): (i64, i64)| Rational::new(n.into(), d.into());
    let p: Vec<Point3<Rational>> = s
        .tetra
        .iter()
        .map(|v| Point3::new(r(v[0]), r(v[1]), r(v[2])))
        .collect();
    let vol = p[1]
        .sub(&p[0])
        .cross(&p[2].sub(&p[0]))
        .dot(&p[3].sub(&p[0]));
    let faces = match vol.sign() {
        penumbra::kernel::Sign::Zero => return None,
        penumbra::kernel::Sign::Positive => "[[0,2,1],[0,1,3],[1,2,3],[0,3,2]]",
        penumbra::kernel::Sign::Negative => "[[0,1,2],[0,3,1],[1,3,2],[0,2,3]]",
    };
    let verts: Vec<String> = s
        .tetra
        .iter()
        .map(|v| format!("[{},{},{}]", frac(v[0]), frac(v[1]), frac(v[2])))
        .collect();
    let q2 = if s.point_light { s.q1 } else { s.q2 };
    Some(format!(
        r#"{{"light": {{"q1": {:?}, "q2": {:?}}},
  "occluders": [{{"name": "t", "vertices": [{}], "faces": {faces}}}],
  "receivers": [{{"name": "floor", "vertices": [[-30,-30,0],[30,-30,0],[30,30,0],[-30,30,0]]}},
                {{"name": "slope", "vertices": [[-30,-30,-5],[30,-30,-2],[30,30,-2],[-30,30,-5]]}}]}}"#,
        s.q1,
        q2,
        verts.join(",")
    ))
}

/// The implementation under test: the plain binary64 pipeline, its output
/// turned into a shadow document (each binary64 value taken exactly, as a
/// JSON reader would). `None` if it produced a non-finite coordinate.
fn f64_candidate(scene: &Scene<Rational>) -> Option<ShadowsDoc> {
    let sf = scene.convert::<f64>();
    let pairs = scene_shadows(&sf, Construction::HullIntersection).ok()?;
    let region = |pts: &[Point3<f64>]| -> Option<RegionDoc> {
        let vertices = pts
            .iter()
            .map(|p| Some([p.x.to_rational()?, p.y.to_rational()?, p.z.to_rational()?]))
            .collect::<Option<Vec<_>>>()?;
        Some(RegionDoc {
            bad_coordinate: None,
            bad_area_sq: None,
            vertices,
            area_sq: None,
        })
    };
    let pairs = pairs
        .iter()
        .map(|p| {
            Some(PairDoc {
                receiver: sf.receivers[p.receiver].name.clone(),
                occluder: sf.occluders[p.occluder].name.clone(),
                case: p.case.as_str().to_string(),
                reason: p.reason.clone(),
                penumbra: region(&p.penumbra)?,
                umbra: region(&p.umbra)?,
            })
        })
        .collect::<Option<Vec<_>>>()?;
    Some(ShadowsDoc { pairs })
}

/// Runs the implementation and the oracle on one scene.
fn judge(s: &SceneSpec, tol: &Tolerances) -> Option<Report> {
    let scene = Scene::from_json(&scene_text(s)?).ok()?;
    let candidate = f64_candidate(&scene)?;
    Some(check(&scene, &candidate, tol))
}

fn binary64_tolerances() -> Tolerances {
    Tolerances {
        area_rel: 1e-9,
        dist: 1e-9,
        samples: 200,
        ..Tolerances::default()
    }
}

fn cases() -> u32 {
    std::env::var("PENUMBRA_PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(64)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), ..ProptestConfig::default() })]

    /// The binary64 loops are within 1e-9 of the exact ones, with the exact
    /// cases, on every generated scene.
    #[test]
    fn binary64_loops_are_within_1e_minus_9(s in spec()) {
        let report = judge(&s, &binary64_tolerances());
        prop_assume!(report.is_some());
        let report = report.unwrap();
        prop_assert!(report.passed(), "{}", report.summary());
    }
}

/// The same implementation judged with zero tolerances: proptest finds a
/// failing scene, shrinks it, and its message carries the oracle's summary.
/// Run with `--nocapture` to see it.
#[test]
fn a_failure_report_from_proptest() {
    let config = Config {
        cases: 64,
        max_shrink_iters: 200,
        failure_persistence: None,
        ..Config::default()
    };
    let rng = TestRng::deterministic_rng(RngAlgorithm::ChaCha);
    let mut runner = TestRunner::new_with_rng(config, rng);
    let result = runner.run(&spec(), |s| {
        let Some(report) = judge(&s, &Tolerances::exact()) else {
            return Err(TestCaseError::reject("not a valid scene"));
        };
        prop_assert!(report.passed(), "{}", report.summary());
        Ok(())
    });
    let Err(TestError::Fail(message, scene)) = result else {
        panic!("the binary64 loops should not be exact: {result:?}");
    };
    let message = message.to_string();
    eprintln!(
        "shrunk scene: {}\n{message}",
        scene_text(&scene).unwrap_or_default()
    );
    // The failing pair is listed with its figures and the reason it fails.
    assert!(message.contains("FAIL "), "{message}");
    assert!(message.contains("Hausdorff"), "{message}");
    assert!(message.contains("defect: "), "{message}");
    // And the shrunk scene does fail, while binary64 tolerances accept it.
    let strict = judge(&scene, &Tolerances::exact()).unwrap();
    assert!(!strict.passed());
    assert!(strict.all_defects().all(|d| matches!(
        d.kind(),
        "area" | "distance" | "vertex-deviation" | "samples" | "off-plane" | "non-convex"
    )));
    assert!(judge(&scene, &binary64_tolerances()).unwrap().passed());
}
