//! Fuzz target `small_polyhedra`: see `penumbra_fuzz::fuzz_small_polyhedra`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| penumbra_fuzz::fuzz_small_polyhedra(data));
