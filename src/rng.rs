//! The crate's one small pseudorandom generator: SplitMix64 (Steele, Lea and
//! Flood, "Fast splittable pseudorandom number generators", OOPSLA 2014).
//!
//! It draws the oracle's sample points and the Monte Carlo estimates of
//! illuminance, and the inputs of the randomised unit tests; its streams are
//! fixed, so results are the same on every platform. The scene families
//! draw from their own generator ([`crate::testing::families::Rng`]): its
//! streams define the generated corpora, so it stays as it is.

/// SplitMix64: a 64-bit state advanced by a Weyl sequence, each output mixed.
#[derive(Clone, Debug)]
pub(crate) struct SplitMix64(pub(crate) u64);

impl SplitMix64 {
    /// The next 64 random bits.
    pub(crate) fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1) with 53 random bits.
    #[allow(dead_code)] // used by `light` and by tests
    pub(crate) fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in `0..m` (`m > 0`; the bias of the remainder, below
    /// `m / 2^64`, does not matter for test inputs).
    #[cfg(test)]
    pub(crate) fn below(&mut self, m: u64) -> u64 {
        self.next_u64() % m
    }

    /// Uniform in `-m..=m` (`m >= 0`; the same small bias as [`Self::below`]).
    #[cfg(test)]
    pub(crate) fn within(&mut self, m: i64) -> i64 {
        self.below(2 * m as u64 + 1) as i64 - m
    }
}

/// Uniform draws in `0..m` as `i64` (as [`SplitMix64::below`]) from the
/// stream of `seed`: the small lattice coordinates of randomised tests.
#[cfg(test)]
pub(crate) fn small_ints(seed: u64) -> impl FnMut(u64) -> i64 {
    let mut rng = SplitMix64(seed);
    move |m| rng.below(m) as i64
}

#[cfg(test)]
mod tests {
    use super::SplitMix64;

    #[test]
    fn first_outputs_of_the_reference_stream() {
        // The published reference values of splitmix64 seeded with 0
        // (the Weyl increment is added before mixing).
        let mut r = SplitMix64(0);
        assert_eq!(r.next_u64(), 0xe220_a839_7b1d_cdaf);
        assert_eq!(r.next_u64(), 0x6e78_9e6a_a1b9_65f4);
        assert_eq!(r.next_u64(), 0x06c4_5d18_8009_454f);
    }

    #[test]
    fn unit_draws_stay_in_range() {
        let mut r = SplitMix64(42);
        for _ in 0..10_000 {
            let u = r.next_f64();
            assert!((0.0..1.0).contains(&u));
            assert!(r.below(7) < 7);
            assert!((-3..=3).contains(&r.within(3)));
        }
    }
}
