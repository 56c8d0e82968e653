//! Every named scene family (through its proptest strategy, feature
//! `proptest`) generates valid scenes,
//! and every invariant holds on them: the constructions agree, umbra ⊆
//! penumbra, loops canonical, the four independent paths agree on sampled
//! points (tests/common), and the filtered kernel's pairs are identical to
//! the exact kernel's for every construction.

mod common;

use penumbra::testing::families::Family;
use penumbra::testing::strategies::family;
use penumbra::Scene;
use proptest::test_runner::{Config, TestRunner};

fn run_family(name: &str, default_cases: u32) {
    let strategy = family(name).expect("family exists");
    let mut runner = TestRunner::new(Config {
        cases: common::cases(default_cases),
        ..Config::default()
    });
    runner
        .run(&strategy, |g| {
            let scene = Scene::from_desc(&g.desc).map_err(|p| {
                proptest::test_runner::TestCaseError::fail(format!(
                    "generated scene invalid: {p:?}"
                ))
            })?;
            common::check_invariants(&scene);
            // the filtered kernel's output is identical to the exact one's
            common::kernels::compare_scene(name, &scene);
            Ok(())
        })
        .unwrap_or_else(|e| panic!("family {name}: {e}"));
}

/// Cases per family: fewer where one case is slow (exact arithmetic on
/// hulls of many binary64 points: `random` takes about 15 s a case, and
/// `penumbra bench` runs 40 more of its scenes, filtered against exact, on
/// every report).
fn default_cases(name: &str) -> u32 {
    match name {
        "random" => 2,
        "nearly-coplanar" => 6,
        _ => 24,
    }
}

macro_rules! family_tests {
    ($($test:ident => $name:literal),* $(,)?) => {
        $( #[test] fn $test() { run_family($name, default_cases($name)); } )*
        #[test]
        fn every_family_has_a_test() {
            let tested = [$($name),*];
            for f in Family::ALL {
                assert!(tested.contains(&f.name()), "family {} has no test", f.name());
            }
        }
    };
}

family_tests! {
    random_hull => "random-hull",
    coplanar_faces => "coplanar-faces",
    collinear_vertices => "collinear-vertices",
    nearly_coplanar => "nearly-coplanar",
    flat => "flat",
    needle => "needle",
    sliver => "sliver",
    edge_on => "edge-on",
    edge_line => "edge-line",
    through_vertex => "through-vertex",
    point_light => "point-light",
    nested => "nested",
    parallel => "parallel",
    critical_umbra => "critical-umbra",
    touching => "touching",
    huge_tiny => "huge-tiny",
    decimal_strings => "decimal-strings",
    tall => "tall",
    crossing_floor => "crossing-floor",
    random => "random",
    classroom_a => "classroom-a",
    classroom_b => "classroom-b",
}
