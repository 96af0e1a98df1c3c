//! Random samples that are the same on every machine.
//!
//! The generator is the crate's one seeded [`Rng`] (xorshift64*). Sample `j` of a sweep seeded
//! `s` draws from `Rng::new(s + j·γ)` (γ = 0x9E37_79B9_7F4A_7C15: SplitMix64's stream, which
//! `Rng::new` finalises), so every sample is independent of the others, of the shard and of the
//! order the runs are made in. Uniform samples use only `+`, `−`, `×`; normal samples
//! (Marsaglia's polar method) need a logarithm, and a library `ln` may differ in the last bit
//! between platforms, so [`ln`] here is written with IEEE-754 arithmetic alone (`+ − × ÷`
//! and `sqrt`, each correctly rounded everywhere): the same bits on every machine.

use crate::sim::math::rng::Rng;

/// SplitMix64's increment (the golden ratio in 64 bits).
const GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// The generator of Monte-Carlo sample `j` of a sweep seeded `seed`.
pub fn sample_rng(seed: u64, j: usize) -> Rng {
    Rng::new(seed.wrapping_add((j as u64).wrapping_mul(GAMMA)))
}

/// A uniform sample in `[lo, hi)`.
pub fn uniform(rng: &mut Rng, lo: f64, hi: f64) -> f64 {
    rng.uniform(lo, hi)
}

/// A normal sample (mean `mu`, standard deviation `sigma`) by Marsaglia's polar method.
pub fn normal(rng: &mut Rng, mu: f64, sigma: f64) -> f64 {
    loop {
        let u = rng.uniform(-1.0, 1.0);
        let v = rng.uniform(-1.0, 1.0);
        let s = u * u + v * v;
        if s > 0.0 && s < 1.0 {
            return mu + sigma * (u * (-2.0 * ln(s) / s).sqrt());
        }
    }
}

/// ln 2 split in two (fdlibm's): the high part has 32 significant bits, so `e · LN2_HI` is
/// exact.
const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
/// The rest of ln 2.
const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);

/// The natural logarithm of a positive finite `x` with `+ − × ÷` alone: `x = m·2^e` with
/// m ∈ [√½, √2), ln m = 2 atanh t = 2(t + t³/3 + t⁵/5 + …) with t = (m − 1)/(m + 1), |t| < 0.172,
/// summed to t²⁷ (the next term is below 10⁻²¹ of the sum). Within 2 ulp of the true value;
/// NaN for x ≤ 0 or NaN, +∞ for +∞.
pub fn ln(x: f64) -> f64 {
    if x.is_nan() || x <= 0.0 {
        return f64::NAN;
    }
    if x.is_infinite() {
        return f64::INFINITY;
    }
    let (mut x, mut e) = (x, 0i64);
    if x < f64::MIN_POSITIVE {
        x *= (1u64 << 54) as f64;
        e -= 54;
    }
    let bits = x.to_bits();
    e += ((bits >> 52) & 0x7ff) as i64 - 1023;
    let mut m = f64::from_bits((bits & ((1u64 << 52) - 1)) | (1023u64 << 52));
    if m >= std::f64::consts::SQRT_2 {
        m *= 0.5;
        e += 1;
    }
    let t = (m - 1.0) / (m + 1.0);
    let t2 = t * t;
    // Horner from the highest odd power: 1/27, 1/25, …, 1/3, 1.
    let mut sum = 0.0;
    for k in (1..=13).rev() {
        sum = sum * t2 + 1.0 / (2 * k + 1) as f64;
    }
    let ln_m = 2.0 * t + 2.0 * t * t2 * sum;
    let ef = e as f64;
    ef * LN2_HI + (ef * LN2_LO + ln_m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ln_agrees_with_the_library_within_two_ulp() {
        let mut rng = Rng::new(5);
        let mut worst = 0.0f64;
        for k in 0..20000 {
            let x = match k % 4 {
                0 => rng.uniform(0.0, 1.0),
                1 => rng.uniform(0.5, 2.0),
                2 => rng.uniform(0.0, 1e-300),
                _ => rng.uniform(1.0, 1e300),
            };
            if x <= 0.0 {
                continue;
            }
            let (mine, lib) = (ln(x), x.ln());
            let ulp = (lib.abs() * f64::EPSILON).max(f64::MIN_POSITIVE);
            worst = worst.max((mine - lib).abs() / ulp);
        }
        assert!(worst <= 2.0, "worst error {worst} ulp");
        assert_eq!(ln(1.0), 0.0);
        assert!(ln(0.0).is_nan() && ln(-1.0).is_nan());
        assert!((ln(5e-324) - (5e-324f64).ln()).abs() < 1e-12);
    }

    #[test]
    fn samples_are_fixed_bits() {
        // These bits are the contract "the same runs on every machine": a change of the
        // generator, the seeding or the arithmetic shows here.
        let mut r = sample_rng(42, 0);
        let a = normal(&mut r, 0.0, 1.0);
        let b = uniform(&mut r, -1.0, 1.0);
        let mut r3 = sample_rng(42, 3);
        let c = normal(&mut r3, 0.0, 1.0);
        assert_eq!(
            [a.to_bits(), b.to_bits(), c.to_bits()],
            [13832105750600336092, 13807038524571263232, 4609163392699606674],
            "{a:?} {b:?} {c:?}"
        );
    }

    #[test]
    fn normal_samples_have_the_asked_moments() {
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|j| normal(&mut sample_rng(7, j), 2.0, 0.5)).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n as f64;
        assert!((mean - 2.0).abs() < 0.005, "{mean}");
        assert!((var.sqrt() - 0.5).abs() < 0.005, "{}", var.sqrt());
        let within = xs.iter().filter(|x| (*x - 2.0).abs() < 0.5).count() as f64 / n as f64;
        assert!((within - 0.6827).abs() < 0.005, "{within}");
    }
}
