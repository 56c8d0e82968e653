//! The combined shadow of all occluders on each receiver as exact regions
//! (issue 20, docs/regions.md): the partition of the receiver polygon into
//! lit, penumbra and umbra, where a point's class is that of the union of
//! its hidden parameter intervals (docs/geometry.md, section 4), bounded by
//! line segments and conic arcs.
//!
//! * `algebra`: exact numbers `a + b sqrt(d)` and binary64 enclosures (the
//!   curve kernel's numbers; no geometry);
//! * `algebraic`: real algebraic numbers of any degree (a square-free
//!   polynomial and an isolating interval), for the conic-conic meets;
//! * `curves`: lines and conics, branches, meets, antiderivatives;
//! * `precise`: certified enclosures at any precision (rational interval
//!   ends, `ln`, `atan`, `asin` by series with bounded tails), for areas;
//! * `decompose`: the algorithm (the two-level vertical decomposition, the
//!   components, point location).

pub mod algebra;
pub mod algebraic;
pub mod curves;
mod decompose;
pub mod precise;

pub use decompose::{
    class_at, class_rank, closure_class, receiver_regions, scene_regions, Cell, Component,
    Location, Piece, ReceiverRegions, RegionsError,
};
