//! Fuzz target `differential`: a template for fuzzing another
//! implementation against the oracle (`penumbra_fuzz::Implementation`,
//! fuzz/README.md). The implementation linked here is penumbra's own plain
//! binary64 pipeline, standing for yours: replace `Candidate::shadows` by a
//! call into your code. Not in the CI run (a float implementation is
//! expected to disagree somewhere; that is what the target is for).
#![no_main]

use penumbra::io::scene::ShadowsDoc;
use penumbra::kernel::Rational;
use penumbra::Scene;

struct Candidate;

impl penumbra_fuzz::Implementation for Candidate {
    fn shadows(&self, scene: &Scene<Rational>) -> Option<ShadowsDoc> {
        penumbra::testing::candidate::binary64(scene)
    }
}

libfuzzer_sys::fuzz_target!(|data: &[u8]| penumbra_fuzz::fuzz_differential(&Candidate, data));
