//! The filtered kernel against the exact kernel: identical pairs, field by
//! field, for every construction (`penumbra::testing::verify`).

use penumbra::kernel::{Filtered, Rational};
use penumbra::testing::verify::{self, Path};
use penumbra::{scene_shadows, Construction, PairShadow, Scene};

pub use penumbra::testing::verify::CONSTRUCTIONS;

/// Asserts that the filtered pairs of construction `c` equal the exact
/// ones, field by field.
pub fn assert_same(
    what: &str,
    c: Construction,
    f: &[PairShadow<Filtered>],
    e: &[PairShadow<Rational>],
) {
    let filtered = Path::Filtered {
        construction: c,
        loops_only: false,
    };
    verify::same_pairs(Path::Exact(c), filtered, f, e).unwrap_or_else(|d| panic!("{what}: {d}"));
}

/// Runs every construction in both kernels; returns the case labels seen.
pub fn compare_scene(what: &str, scene: &Scene<Rational>) -> Vec<String> {
    let mut cases = Vec::new();
    for c in CONSTRUCTIONS {
        let e = scene_shadows(scene, c);
        verify::filtered_against(scene, c, e.as_deref())
            .unwrap_or_else(|d| panic!("{what} ({c:?}): {d}"));
        if let Ok(e) = &e {
            cases.extend(e.iter().map(|p| p.case.as_str().to_string()));
        }
    }
    cases
}
