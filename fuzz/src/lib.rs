//! Shared inputs and invariant checks of the penumbra fuzz targets.
//!
//! Every target is a thin wrapper around one `check_*` function here, so a
//! crashing input can be replayed from a test (`fuzz/tests/regressions.rs`)
//! without libFuzzer. The structured inputs ([`SmallScene`], [`Classify`])
//! print, with `{:?}`, as Rust constructor syntax: with
//! `use penumbra_fuzz::*;` in scope the printed text is an expression that
//! rebuilds the input, e.g.
//!
//! ```
//! use penumbra_fuzz::*;
//! let input = SmallScene {
//!     shape: Shape::Cuboid { x: [H(0), H(2)], y: [H(0), H(2)], z: [Z(2), Z(4)] },
//!     shear: None,
//!     bump: None,
//!     edit: None,
//!     light: LightSpec { q1: LP(L(0), L(0), LZ(12)), kind: LightKind::Parallel(L(4), L(0)) },
//!     small: SmallRec { cx: L(0), cy: L(0), r: 2, z: Z(0), triangle: false, flipped: false },
//! };
//! check_small_scene(&input);
//! ```
//!
//! Coordinates come from tiny sets of integers and halves (`H(n)` is `n / 2`)
//! so that coplanar and collinear configurations, light endpoints in face
//! planes, lights through vertices and lights parallel to the floor are
//! frequent.

use arbitrary::{Arbitrary, Result as AResult, Unstructured};
use penumbra::io::scene::{parse_scene, LightDesc, OccluderDesc, ReceiverDesc, SceneDesc};
use penumbra::kernel::constructions::central_projection;
use penumbra::kernel::{Point2, Point3, Rational, Scalar, Sign};
use penumbra::{
    contains, hidden_interval, is_canonical_convex, lift_canonical, region_contains,
    scene_shadows, silhouette, Case, Construction, ConvexPolyhedron, Hidden, PairShadow, Scene,
    SceneProblem, SilhouetteError,
};
use std::cell::RefCell;
use std::cmp::Ordering;
use std::fmt;

// ---------------------------------------------------------------------------
// Crash context: print the input (as Debug) when a check panics.

thread_local! {
    static CONTEXT: RefCell<Option<Box<dyn fmt::Debug>>> = const { RefCell::new(None) };
}

/// Runs `f` with a copy of `input` registered as the current input: if `f`
/// panics, the panic hook prints the input's `Debug` (Rust constructor
/// syntax) before the libFuzzer hook aborts. Formatting happens only on panic.
pub fn with_input<T: fmt::Debug + Clone + 'static>(input: &T, f: impl FnOnce()) {
    static HOOK: std::sync::Once = std::sync::Once::new();
    HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            CONTEXT.with(|c| {
                if let Ok(c) = c.try_borrow() {
                    if let Some(input) = c.as_ref() {
                        eprintln!("\n==== penumbra-fuzz input (Debug) ====\n{input:#?}\n====");
                    }
                }
            });
            previous(info);
        }));
    });
    struct Reset;
    impl Drop for Reset {
        fn drop(&mut self) {
            CONTEXT.with(|c| *c.borrow_mut() = None);
        }
    }
    CONTEXT.with(|c| *c.borrow_mut() = Some(Box::new(input.clone())));
    let _reset = Reset;
    f();
}
