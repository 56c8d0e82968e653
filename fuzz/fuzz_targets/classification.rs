//! Fuzz target `classification`: see `penumbra_fuzz::fuzz_classification`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| penumbra_fuzz::fuzz_classification(data));
