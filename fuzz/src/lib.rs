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

mod checks;
mod differential;
mod inputs;
mod targets;

pub use checks::*;
pub use differential::*;
pub use inputs::*;
pub use targets::*;
