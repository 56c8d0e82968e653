//! A differential target template: fuzz *another* implementation against
//! the oracle. The implementation is linked in through [`Implementation`];
//! every decoded [`SmallScene`] that is a valid scene is handed to it, its
//! document is judged by `penumbra::oracle::check`, and any disagreement
//! beyond the tolerances (or no document at all) panics, which libFuzzer
//! reports as a crash with the input printed as Rust constructor syntax.
//!
//! To fuzz your own implementation, copy `fuzz_targets/differential.rs`,
//! replace its `impl Implementation` by a call into your code (a Rust
//! crate, or C/C++ through its FFI), and run it with `cargo fuzz run`.

use crate::inputs::SmallScene;
use crate::targets::{decode, with_input_here};
use penumbra::io::scene::ShadowsDoc;
use penumbra::kernel::Rational;
use penumbra::oracle::{check, Tolerances};
use penumbra::Scene;

/// An implementation under test.
pub trait Implementation {
    /// Its shadow document for a validated scene (`None`: it gives none,
    /// which fails the target).
    fn shadows(&self, scene: &Scene<Rational>) -> Option<ShadowsDoc>;

    /// The tolerances it is judged with (default: `check`'s defaults, 1e-9,
    /// with 200 sample points per receiver, not judged).
    fn tolerances(&self) -> Tolerances {
        Tolerances {
            samples: 200,
            ..Tolerances::default()
        }
    }
}

/// Judges `imp` on one input: nothing for an invalid scene, a panic (with
/// the oracle's summary) for a disagreement beyond tolerance.
pub fn check_differential(imp: &impl Implementation, input: &SmallScene) {
    let Ok(scene) = Scene::from_desc(&input.desc()) else {
        return;
    };
    let Some(doc) = imp.shadows(&scene) else {
        panic!("the implementation gave no shadow document");
    };
    let report = check(&scene, &doc, &imp.tolerances());
    assert!(
        report.passed(),
        "the implementation disagrees with the oracle:\n{}",
        report.summary()
    );
}

/// The differential target on raw bytes.
pub fn fuzz_differential(imp: &impl Implementation, data: &[u8]) {
    if let Some(input) = decode::<SmallScene>(data) {
        with_input_here(&input, || check_differential(imp, &input));
    }
}
