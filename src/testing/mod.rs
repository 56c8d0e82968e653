//! Testing support for this crate and for other crates' test suites: the
//! named scene families ([`families`], one generator for `penumbra gen`,
//! the bench and the tests) and their proptest strategies ([`strategies`],
//! feature `proptest`).

pub mod families;
#[cfg(feature = "proptest")]
pub mod strategies;
