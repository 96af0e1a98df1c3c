//! Standard normal samples by Marsaglia and Tsang's ziggurat (G. Marsaglia, W. W. Tsang, "The
//! Ziggurat Method for Generating Random Variables", Journal of Statistical Software 5(8),
//! 2000): 128 layers of equal area under the density e^{−x²/2}; a sample is one 32-bit draw, a
//! table look-up and a comparison 98.8 % of the time, and otherwise the paper's wedge or tail
//! test (a logarithm or an exponential), so there is no logarithm, root or cosine per sample as
//! in Box–Muller. The tables follow the paper's set-up (`r` = 3.442619855899, the area `v` =
//! 9.91256303526217e-3 of each layer), computed once.
//!
//! [`crate::sim::math::rng::Rng::gaussian`] (Box–Muller) stays the plain path; the two are tested
//! against the normal distribution below.

use super::rng::Rng;
use std::sync::OnceLock;

/// The right edge of the base layer.
const R: f64 = 3.442619855899;
/// The area of each layer.
const V: f64 = 9.91256303526217e-3;
/// 2^31.
const M: f64 = 2_147_483_648.0;

/// The paper's tables: `k` (acceptance bounds on |hz|), `w` (hz to x) and `f` (the density at
/// each layer's edge).
struct Tables {
    k: [u32; 128],
    w: [f64; 128],
    f: [f64; 128],
}

fn tables() -> &'static Tables {
    static T: OnceLock<Tables> = OnceLock::new();
    T.get_or_init(|| {
        let (mut k, mut w, mut f) = ([0u32; 128], [0.0f64; 128], [0.0f64; 128]);
        let mut dn = R;
        let mut tn = dn;
        let q = V / (-0.5 * dn * dn).exp();
        k[0] = ((dn / q) * M) as u32;
        k[1] = 0;
        w[0] = q / M;
        w[127] = dn / M;
        f[0] = 1.0;
        f[127] = (-0.5 * dn * dn).exp();
        for i in (1..=126).rev() {
            dn = (-2.0 * (V / dn + (-0.5 * dn * dn).exp()).ln()).sqrt();
            k[i + 1] = ((dn / tn) * M) as u32;
            tn = dn;
            f[i] = (-0.5 * dn * dn).exp();
            w[i] = dn / M;
        }
        Tables { k, w, f }
    })
}

/// A signed 32-bit draw.
fn draw(rng: &mut Rng) -> i32 {
    (rng.next_u64() >> 32) as u32 as i32
}

/// A standard normal sample from `rng` (module docs). The rejection loop ends with probability
/// one; it is bounded at 64 rounds (each accepts with probability above 0.98), after which a
/// Box–Muller sample is returned, so the work is bounded.
pub fn standard_normal(rng: &mut Rng) -> f64 {
    sample(tables(), rng)
}

/// Fills `out` with standard normal samples from `rng` ([`standard_normal`] one after another,
/// the tables fetched once).
pub fn fill_standard_normal(rng: &mut Rng, out: &mut [f64]) {
    let t = tables();
    for v in out.iter_mut() {
        *v = sample(t, rng);
    }
}

/// One sample: the layer's rectangle at once, or [`slow`].
#[inline(always)]
fn sample(t: &Tables, rng: &mut Rng) -> f64 {
    let hz = draw(rng);
    let iz = (hz & 127) as usize;
    if hz.unsigned_abs() < t.k[iz] {
        return f64::from(hz) * t.w[iz];
    }
    slow(t, rng, hz, iz)
}

/// The wedge and tail tests of a draw outside its layer's rectangle, and the draws after it.
#[inline(never)]
fn slow(t: &Tables, rng: &mut Rng, mut hz: i32, mut iz: usize) -> f64 {
    for _ in 0..64 {
        let x = f64::from(hz) * t.w[iz];
        if iz == 0 {
            // The tail beyond R (Marsaglia 1964).
            for _ in 0..64 {
                let xt = -(1.0 - rng.uniform(0.0, 1.0)).ln() / R;
                let y = -(1.0 - rng.uniform(0.0, 1.0)).ln();
                if y + y >= xt * xt {
                    return if hz > 0 { R + xt } else { -R - xt };
                }
            }
            return rng.gaussian();
        }
        // The wedge between the layer's rectangle and the density.
        if t.f[iz] + rng.uniform(0.0, 1.0) * (t.f[iz - 1] - t.f[iz]) < (-0.5 * x * x).exp() {
            return x;
        }
        hz = draw(rng);
        iz = (hz & 127) as usize;
        if hz.unsigned_abs() < t.k[iz] {
            return f64::from(hz) * t.w[iz];
        }
    }
    rng.gaussian()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Φ(x) by the complementary error function's continued fraction / series (Abramowitz &
    /// Stegun 7.1.26 is too coarse for a 200,000-sample test; this is 26.2.17, |error| < 7.5e-8).
    fn phi(x: f64) -> f64 {
        let t = 1.0 / (1.0 + 0.2316419 * x.abs());
        let poly = t * (0.319381530 + t * (-0.356563782 + t * (1.781477937 + t * (-1.821255978 + t * 1.330274429))));
        let tail = (-0.5 * x * x).exp() / (2.0 * std::f64::consts::PI).sqrt() * poly;
        if x >= 0.0 {
            1.0 - tail
        } else {
            tail
        }
    }

    /// 400,000 ziggurat samples against the normal distribution: mean, variance, the fraction
    /// beyond ±1, ±2, ±3 and ±R (the tail algorithm), and the Kolmogorov–Smirnov distance below
    /// its 1 % critical value 1.63/√n; Box–Muller (the plain path) passes the same test.
    #[test]
    fn ziggurat_samples_are_standard_normal() {
        for plain in [false, true] {
            let mut rng = Rng::new(2024);
            let n = 400_000;
            let mut xs: Vec<f64> =
                (0..n).map(|_| if plain { rng.gaussian() } else { standard_normal(&mut rng) }).collect();
            let m = n as f64;
            let mean = xs.iter().sum::<f64>() / m;
            let var = xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / m;
            assert!(mean.abs() < 4.0 / m.sqrt(), "{plain}: mean {mean}");
            assert!((var - 1.0).abs() < 4.0 * (2.0 / m).sqrt(), "{plain}: variance {var}");
            for c in [1.0, 2.0, 3.0, R] {
                let want = 2.0 * (1.0 - phi(c));
                let got = xs.iter().filter(|x| x.abs() > c).count() as f64 / m;
                let se = (want * (1.0 - want) / m).sqrt();
                assert!((got - want).abs() < 5.0 * se + 1e-6, "{plain}: beyond {c}: {got} vs {want}");
            }
            xs.sort_by(f64::total_cmp);
            let ks = xs
                .iter()
                .enumerate()
                .map(|(i, &x)| {
                    let p = phi(x);
                    (p - i as f64 / m).abs().max(((i + 1) as f64 / m - p).abs())
                })
                .fold(0.0, f64::max);
            assert!(ks < 1.63 / m.sqrt(), "{plain}: KS distance {ks}");
        }
    }

    /// The tables hold the paper's shape: the layers' edges grow towards the base (index 127, at
    /// R), the density at them falls from 1.
    #[test]
    fn the_tables_are_the_papers() {
        let t = tables();
        assert!((t.w[127] * M - R).abs() < 1e-12);
        assert!(t.f.windows(2).all(|p| p[0] > p[1]), "the density falls from the top layer to the base");
        assert!(t.w[1..].windows(2).all(|p| p[0] < p[1]), "w grows with the layer index");
        // The top layer's edge is about 0.27 (the paper's x_1 = 0.2723...).
        assert!((t.w[1] * M - 0.2723).abs() < 1e-3, "{}", t.w[1] * M);
    }
}
