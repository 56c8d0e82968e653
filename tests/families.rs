//! Every exported scene family (feature `proptest`) generates valid scenes,
//! and every invariant holds on them: the constructions agree, umbra ⊆
//! penumbra, loops canonical, the four independent paths agree on sampled
//! points (tests/common), and the filtered kernel's pairs are identical to
//! the exact kernel's for every construction.

#![cfg(feature = "proptest")]

mod common;

use penumbra::strategies::{family, FAMILIES};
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

macro_rules! family_tests {
    ($($test:ident => $name:literal),* $(,)?) => {
        $( #[test] fn $test() { run_family($name, if $name == "nearly-coplanar" { 6 } else { 24 }); } )*
        #[test]
        fn every_family_has_a_test() {
            let tested = [$($name),*];
            for (n, _) in FAMILIES {
                assert!(tested.contains(n), "family {n} has no test");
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
}
