//! Testing support for this crate and for other crates' test suites: the
//! named scene families ([`families`], one generator for `penumbra gen`,
//! the bench and the tests), their proptest strategies (`strategies`,
//! feature `proptest`) and the agreement checks of the independent paths
//! ([`verify`]), and [`candidate`], another kernel's loops as a candidate
//! for the oracle; [`hunt`], the search for a failing scene of another
//! implementation and its shrinking; [`regions_check`], the combined
//! regions' point location and areas against `penumbra classify`.

pub mod candidate;
pub mod families;
pub mod hunt;
pub mod regions_check;
#[cfg(feature = "proptest")]
pub mod strategies;
pub mod verify;
