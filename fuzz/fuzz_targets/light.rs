//! Fuzz target `light`: see `penumbra_fuzz::fuzz_light`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| penumbra_fuzz::fuzz_light(data));
