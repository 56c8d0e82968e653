//! Fuzz target `scene_json`: see `penumbra_fuzz::fuzz_scene_json`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| penumbra_fuzz::fuzz_scene_json(data));
