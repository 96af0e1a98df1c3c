//! Seeded Gaussian sensor noise ([`Noise`]): sample `k` of stream `s` is a fixed function of
//! `(seed, s, k)` ([`Rng::keyed`]), so that the same seed gives the same run bit for bit, a
//! different seed a different one, and two sensors never share draws.

use crate::sim::math::rng::Rng;
use crate::sim::math::ziggurat::fill_standard_normal;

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

    /// Sample `k` of the block stream `stream`: `out.len()` independent N(0, 1) values at once
    /// (the sensors read together each step), from one keyed generator by the ziggurat
    /// ([`crate::sim::math::ziggurat`]: a table look-up per value nearly always, where
    /// [`Noise::standard`] takes a keyed generator, a logarithm, a root and a cosine per value; a
    /// sensor suite drawn every step spent a third of an imperfect run there). Block streams are
    /// their own family: block `stream` shares nothing with [`Noise::standard`]'s stream of the
    /// same number. The work per value is bounded (the ziggurat's rejections are).
    pub fn fill(&self, stream: u64, k: u64, out: &mut [f64]) {
        let mut rng = Rng::keyed(self.seed ^ 0x9E37_79B9_7F4A_7C15, (stream << 40) ^ k);
        fill_standard_normal(&mut rng, out);
    }

    /// [`Noise::fill`] into an array.
    pub fn block<const M: usize>(&self, stream: u64, k: u64) -> [f64; M] {
        let mut out = [0.0; M];
        self.fill(stream, k, &mut out);
        out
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

    /// The block draws are standard normal: mean 0, variance 1, no correlation between the two
    /// values of a pair or between neighbouring blocks (4 standard errors over 100,000 values),
    /// and the tails are the normal's (|x| > 1.96 on 5 % ± 0.3 %); seeded, keyed by (stream, k).
    #[test]
    fn block_draws_are_standard_normal_and_keyed() {
        let n = Noise::new(11);
        let mut xs = Vec::new();
        for k in 0..12_500u64 {
            xs.extend(n.block::<8>(3, k));
        }
        let m = xs.len() as f64;
        let mean = xs.iter().sum::<f64>() / m;
        let var = xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / m;
        assert!(mean.abs() < 4.0 / m.sqrt(), "mean {mean}");
        assert!((var - 1.0).abs() < 4.0 * (2.0 / m).sqrt(), "variance {var}");
        let pair: f64 = xs.chunks(2).map(|p| p[0] * p[1]).sum::<f64>() / (m / 2.0); // neighbours
        let next: f64 = xs.chunks(8).zip(xs.chunks(8).skip(1)).map(|(a, b)| a[7] * b[0]).sum::<f64>() / (m / 8.0);
        assert!(pair.abs() < 4.0 / (m / 2.0).sqrt() && next.abs() < 4.0 / (m / 8.0).sqrt(), "{pair} {next}");
        let tails = xs.iter().filter(|x| x.abs() > 1.959_964).count() as f64 / m;
        assert!((tails - 0.05).abs() < 0.003, "tails {tails}");
        assert_eq!(n.block::<5>(3, 7), Noise::new(11).block::<5>(3, 7));
        assert_ne!(n.block::<5>(3, 7), n.block::<5>(4, 7));
        assert_ne!(n.block::<5>(3, 7), Noise::new(12).block::<5>(3, 7));
        // A shorter block is the first values of a longer one.
        assert_eq!(n.block::<3>(2, 9)[..], n.block::<4>(2, 9)[..3]);
    }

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
