//! A small seeded random generator (xorshift64* with a SplitMix64 seed finaliser), so that every
//! randomised run and test is bit-reproducible without a dependency: the switching sensing of
//! chapter 7, random layouts and states in the tests.

/// A small seeded generator (xorshift64*), so that runs are bit-reproducible without a dependency.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rng(u64);

impl Rng {
    /// A generator from `seed` (any value; zero is remapped, xorshift needs a non-zero state).
    pub fn new(seed: u64) -> Self {
        // SplitMix64 finaliser spreads small seeds over the whole state.
        let mut z = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        Rng(if z == 0 { 0x2545_F491_4F6C_DD1D } else { z })
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }

    /// Uniform integer in [0, n) (n > 0).
    pub fn below(&mut self, n: usize) -> usize {
        (((self.next_u64() >> 32) * n as u64) >> 32) as usize
    }

    /// A generator for the stream `key` of `seed`: independent streams (one per sensor, link or
    /// sampling period) that do not depend on the order in which they are drawn.
    pub fn keyed(seed: u64, key: u64) -> Self {
        Rng::new(seed ^ key.wrapping_mul(0xD1B5_4A32_D192_ED03).rotate_left(17))
    }

    /// A standard normal sample (Box–Muller on two uniforms in (0, 1]; one of the pair is used,
    /// so that each call consumes exactly two draws).
    pub fn gaussian(&mut self) -> f64 {
        let u1 = 1.0 - self.uniform(0.0, 1.0); // (0, 1]: ln is finite
        let u2 = self.uniform(0.0, 1.0);
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

#[cfg(test)]
mod tests {
    use super::Rng;

    /// The normal samples have mean 0 and variance 1 (within 4 standard errors over 200,000).
    #[test]
    fn gaussian_has_unit_variance() {
        let mut r = Rng::new(7);
        let n = 200_000;
        let (mut s, mut s2, mut beyond3) = (0.0, 0.0, 0usize);
        for _ in 0..n {
            let g = r.gaussian();
            assert!(g.is_finite());
            s += g;
            s2 += g * g;
            beyond3 += usize::from(g.abs() > 3.0);
        }
        let (mean, var) = (s / n as f64, s2 / n as f64);
        assert!(mean.abs() < 4.0 / (n as f64).sqrt(), "{mean}");
        assert!((var - 1.0).abs() < 4.0 * (2.0 / n as f64).sqrt(), "{var}");
        // P(|g| > 3) = 0.27 %.
        assert!((beyond3 as f64 / n as f64 - 0.0027).abs() < 0.0006, "{beyond3}");
    }

    /// Keyed streams differ by key and by seed, and repeat for the same pair.
    #[test]
    fn keyed_streams_are_independent_and_repeatable() {
        let a = Rng::keyed(1, 5).next_u64();
        assert_eq!(a, Rng::keyed(1, 5).next_u64());
        assert_ne!(a, Rng::keyed(1, 6).next_u64());
        assert_ne!(a, Rng::keyed(2, 5).next_u64());
    }
}
