//! proptest strategies for the named scene families (feature `proptest`),
//! for this crate's tests and for other crates' property-test CI.
//!
//! Each strategy draws a list of [`TAPE_LEN`] raw values and runs the
//! family's generator ([`Family::draw`]) on it as a [`Tape`]: the scenes are
//! drawn by the code of `penumbra gen`, and proptest shrinks a failure by shrinking the
//! values towards zero, which moves every parameter towards the low end of
//! its range (fewer hull points, small integers, the least exponent). A
//! draw that gives no occluder (hull points that span no volume) is rejected
//! and drawn again; the scenes are not validated here, so a test that
//! validates them catches a family that generates invalid scenes.

use super::families::{Family, GenScene, Tape, TAPE_LEN};
use proptest::prelude::*;

/// The strategy of a family.
pub fn family_strategy(family: Family) -> BoxedStrategy<GenScene> {
    proptest::collection::vec(any::<u64>(), TAPE_LEN)
        .prop_filter_map("the draw gives no valid occluder", move |values| {
            let desc = family.draw(&mut Tape::new(&values))?;
            Some(GenScene { family, desc })
        })
        .boxed()
}

/// The strategy of a family by name (`None` for an unknown name).
pub fn family(name: &str) -> Option<BoxedStrategy<GenScene>> {
    Family::from_name(name).map(family_strategy)
}

/// Any hard family ([`Family::hard`]).
pub fn any_scene() -> BoxedStrategy<GenScene> {
    let all: Vec<BoxedStrategy<GenScene>> = Family::hard().map(family_strategy).collect();
    proptest::strategy::Union::new(all).boxed()
}
