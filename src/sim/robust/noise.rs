//! Seeded Gaussian sensor noise ([`Noise`]): sample `k` of stream `s` is a fixed function of
//! `(seed, s, k)` ([`Rng::keyed`]), so that the same seed gives the same run bit for bit, a
//! different seed a different one, and two sensors never share draws.

use crate::sim::math::rng::Rng;

/// A source of independent standard normal samples, one stream per signal.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Noise {
    seed: u64,
}

impl Noise {
    /// The source for `seed`.
    pub fn new(seed: u64) -> Self {
        Noise { seed }
    }

    /// The seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Sample `k` of stream `stream`, N(0, 1).
    pub fn standard(&self, stream: u64, k: u64) -> f64 {
        Rng::keyed(self.seed, (stream << 40) ^ k).gaussian()
    }

    /// `bias + sigma · N(0, 1)`: sample `k` of the noise on signal `stream`.
    pub fn sample(&self, stream: u64, k: u64, sigma: f64, bias: f64) -> f64 {
        if sigma == 0.0 {
            bias
        } else {
            bias + sigma * self.standard(stream, k)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Noise;

    #[test]
    fn same_seed_same_samples_other_seed_other_samples() {
        let (a, b, c) = (Noise::new(3), Noise::new(3), Noise::new(4));
        let xs: Vec<f64> = (0..50).map(|k| a.sample(1, k, 0.5, 0.1)).collect();
        let ys: Vec<f64> = (0..50).map(|k| b.sample(1, k, 0.5, 0.1)).collect();
        let zs: Vec<f64> = (0..50).map(|k| c.sample(1, k, 0.5, 0.1)).collect();
        assert_eq!(xs, ys);
        assert_ne!(xs, zs);
        // Streams differ; the order of the draws does not matter.
        assert_ne!(a.standard(1, 7), a.standard(2, 7));
        assert_eq!(a.standard(2, 7), Noise::new(3).standard(2, 7));
        // Zero σ is the bias exactly.
        assert_eq!(a.sample(9, 9, 0.0, 0.25), 0.25);
    }
}
