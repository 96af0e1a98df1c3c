//! Real polynomials in one variable with exact algebra: evaluation, products, derivatives and
//! antiderivatives.
//!
//! "Exact" means closed form: an integral of a polynomial is another polynomial whose coefficients
//! are computed by the power rule, never by quadrature. The open-loop planners of section 3.1 use
//! it to integrate the chained form (1.3.1) under constant `u1` and polynomial `u2`.
//!
//! Beside [`Poly`], fixed-size helpers for the inner loops of chapter 6's planner (no allocation):
//! a cubic with its slope ([`cubic_with_slope`]), the largest magnitude of a quadratic on an
//! interval ([`max_abs_quadratic`]) and the real roots of a cubic in an interval
//! ([`cubic_roots_in`]).

use std::ops::{Add, Mul, Neg, Sub};

/// Coefficients kept inline (no allocation) up to this many; longer polynomials use the heap.
/// The planners' polynomials (chapter 6's family and its squared products, degree ≤ 11) fit.
const INLINE: usize = 12;

/// The coefficient storage of a [`Poly`].
#[derive(Clone)]
enum Coeffs {
    Inline { len: u8, c: [f64; INLINE] },
    Heap(Vec<f64>),
}

/// A real polynomial `c0 + c1 t + c2 t^2 + …`, stored by ascending powers.
///
/// The zero polynomial has no coefficients. Trailing zero coefficients are kept as given (they do
/// not change any value); [`Poly::degree`] ignores them.
#[derive(Clone)]
pub struct Poly {
    coeffs: Coeffs,
}

impl Default for Poly {
    fn default() -> Self {
        Poly::zero()
    }
}

impl PartialEq for Poly {
    fn eq(&self, other: &Poly) -> bool {
        self.coeffs() == other.coeffs()
    }
}

impl std::fmt::Debug for Poly {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Poly").field("coeffs", &self.coeffs()).finish()
    }
}

impl Poly {
    /// `len` zero coefficients.
    fn zeros(len: usize) -> Poly {
        let coeffs = if len <= INLINE {
            Coeffs::Inline { len: len as u8, c: [0.0; INLINE] }
        } else {
            Coeffs::Heap(vec![0.0; len])
        };
        Poly { coeffs }
    }

    /// The polynomial whose coefficient `k` is `f(k)`, `k = 0..len`.
    fn from_fn(len: usize, f: impl FnMut(usize) -> f64) -> Poly {
        let mut p = Poly::zeros(len);
        for (k, v) in (0..len).map(f).enumerate() {
            p.coeffs_mut()[k] = v;
        }
        p
    }

    fn coeffs_mut(&mut self) -> &mut [f64] {
        match &mut self.coeffs {
            Coeffs::Inline { len, c } => &mut c[..*len as usize],
            Coeffs::Heap(v) => v,
        }
    }

    /// The polynomial with the given coefficients, lowest power first.
    pub fn new(coeffs: Vec<f64>) -> Self {
        if coeffs.len() <= INLINE {
            Poly::from_slice(&coeffs)
        } else {
            Poly { coeffs: Coeffs::Heap(coeffs) }
        }
    }

    /// The polynomial with the given coefficients, lowest power first (no allocation when they
    /// fit inline).
    pub fn from_slice(coeffs: &[f64]) -> Self {
        if coeffs.len() <= INLINE {
            Poly::from_fn(coeffs.len(), |k| coeffs[k])
        } else {
            Poly { coeffs: Coeffs::Heap(coeffs.to_vec()) }
        }
    }

    /// The zero polynomial.
    pub fn zero() -> Self {
        Poly::zeros(0)
    }

    /// The constant polynomial `c`.
    pub fn constant(c: f64) -> Self {
        Poly::from_fn(1, |_| c)
    }

    /// The affine polynomial `c0 + c1 t`.
    pub fn linear(c0: f64, c1: f64) -> Self {
        Poly::from_fn(2, |k| if k == 0 { c0 } else { c1 })
    }

    /// The monomial `c t^k`.
    pub fn monomial(c: f64, k: usize) -> Self {
        Poly::from_fn(k + 1, |j| if j == k { c } else { 0.0 })
    }

    /// The coefficients, lowest power first.
    pub fn coeffs(&self) -> &[f64] {
        match &self.coeffs {
            Coeffs::Inline { len, c } => &c[..*len as usize],
            Coeffs::Heap(v) => v,
        }
    }

    /// The degree, ignoring trailing zero coefficients (0 for constants and for the zero polynomial).
    pub fn degree(&self) -> usize {
        self.coeffs().iter().rposition(|&c| c != 0.0).unwrap_or(0)
    }

    /// The value at `t` (Horner's scheme).
    pub fn eval(&self, t: f64) -> f64 {
        self.coeffs().iter().rev().fold(0.0, |acc, &c| acc * t + c)
    }

    /// The derivative `d/dt`.
    pub fn derivative(&self) -> Poly {
        let c = self.coeffs();
        Poly::from_fn(c.len().saturating_sub(1), |k| c[k + 1] * (k + 1) as f64)
    }

    /// The antiderivative that vanishes at `t = 0`: `∫_0^t p(τ) dτ`.
    pub fn antiderivative(&self) -> Poly {
        let c = self.coeffs();
        Poly::from_fn(c.len() + 1, |k| if k == 0 { 0.0 } else { c[k - 1] / k as f64 })
    }

    /// The definite integral `∫_a^b p(τ) dτ`, in closed form.
    pub fn integral(&self, a: f64, b: f64) -> f64 {
        let q = self.antiderivative();
        q.eval(b) - q.eval(a)
    }

    /// The polynomial multiplied by the scalar `k`.
    pub fn scale(&self, k: f64) -> Poly {
        let c = self.coeffs();
        Poly::from_fn(c.len(), |j| c[j] * k)
    }

    /// The polynomial plus the constant `c`.
    pub fn add_constant(&self, c: f64) -> Poly {
        if self.coeffs().is_empty() {
            return Poly::constant(c);
        }
        let mut p = self.clone();
        p.coeffs_mut()[0] += c;
        p
    }

    /// The composition `p(a t + b)`, expanded by Horner's scheme.
    pub fn compose_affine(&self, a: f64, b: f64) -> Poly {
        let c = self.coeffs();
        if c.len() > INLINE {
            let inner = Poly::linear(b, a);
            return c.iter().rev().fold(Poly::zero(), |acc, &c| (&acc * &inner).add_constant(c));
        }
        // The same steps on a buffer: acc ← acc·(b + a t) + c, with the products summed in the
        // order `Mul` sums them (so the coefficients are the same to the bit).
        let (mut acc, mut len) = ([0.0f64; INLINE], 0usize);
        for &ck in c.iter().rev() {
            if len == 0 {
                (acc[0], len) = (ck, 1);
                continue;
            }
            let mut next = [0.0f64; INLINE];
            for i in 0..len {
                next[i] += acc[i] * b;
                next[i + 1] += acc[i] * a;
            }
            next[0] += ck;
            (acc, len) = (next, len + 1);
        }
        Poly::from_fn(len, |k| acc[k])
    }
}

impl Add for &Poly {
    type Output = Poly;
    fn add(self, rhs: &Poly) -> Poly {
        let (a, b) = (self.coeffs(), rhs.coeffs());
        Poly::from_fn(a.len().max(b.len()), |k| a.get(k).copied().unwrap_or(0.0) + b.get(k).copied().unwrap_or(0.0))
    }
}

impl Sub for &Poly {
    type Output = Poly;
    fn sub(self, rhs: &Poly) -> Poly {
        self + &(-rhs)
    }
}

impl Neg for &Poly {
    type Output = Poly;
    fn neg(self) -> Poly {
        self.scale(-1.0)
    }
}

impl Mul for &Poly {
    type Output = Poly;
    fn mul(self, rhs: &Poly) -> Poly {
        let (a, b) = (self.coeffs(), rhs.coeffs());
        if a.is_empty() || b.is_empty() {
            return Poly::zero();
        }
        let mut p = Poly::zeros(a.len() + b.len() - 1);
        let c = p.coeffs_mut();
        for (i, &x) in a.iter().enumerate() {
            for (j, &y) in b.iter().enumerate() {
                c[i + j] += x * y;
            }
        }
        p
    }
}

/// Largest `|a|` over `[lo, hi]` of the quadratic `c0 + c1 v + c2 v²`: at the ends or the vertex.
#[inline]
pub fn max_abs_quadratic(c: [f64; 3], lo: f64, hi: f64) -> f64 {
    let f = |v: f64| c[0] + v * (c[1] + v * c[2]);
    let mut m = f(lo).abs().max(f(hi).abs());
    if c[2] != 0.0 {
        let v = -c[1] / (2.0 * c[2]);
        if v > lo && v < hi {
            m = m.max(f(v).abs());
        }
    }
    m
}

/// `c0 + c1 v + c2 v² + c3 v³` and its derivative at `v` (Horner's scheme on a fixed array).
#[inline]
pub fn cubic_with_slope(c: &[f64; 4], v: f64) -> (f64, f64) {
    (c[0] + v * (c[1] + v * (c[2] + v * c[3])), c[1] + v * (2.0 * c[2] + v * 3.0 * c[3]))
}

/// The real roots of the cubic `c0 + c1 v + c2 v² + c3 v³` in `[lo, hi]`, ascending: the cubic is
/// split into monotone pieces at the roots of its derivative (a quadratic, closed form) and the
/// root in each piece with a sign change is found to `1e-15` of the interval's scale by Newton's
/// method kept inside the bracket (bisection where a step would leave it). Returns how many were
/// written into `out`.
pub fn cubic_roots_in(c: [f64; 4], lo: f64, hi: f64, out: &mut [f64; 3]) -> usize {
    let f = |v: f64| c[0] + v * (c[1] + v * (c[2] + v * c[3]));
    // Breakpoints: lo, roots of c1 + 2c2 v + 3c3 v² inside (lo, hi), hi.
    let mut br = [lo, hi, hi, hi];
    let mut nb = 1;
    let (a, b, q) = (3.0 * c[3], 2.0 * c[2], c[1]);
    let mut crit = [f64::NAN; 2];
    if a != 0.0 {
        let disc = b * b - 4.0 * a * q;
        if disc >= 0.0 {
            let sq = disc.sqrt();
            let r = -0.5 * (b + b.signum() * sq);
            crit = if r != 0.0 { [r / a, q / r] } else { [0.0, 0.0] };
        }
    } else if b != 0.0 {
        crit[0] = -q / b;
    }
    if crit[0] > crit[1] {
        crit.swap(0, 1);
    }
    for v in crit {
        if v > lo && v < hi {
            br[nb] = v;
            nb += 1;
        }
    }
    br[nb] = hi;
    // To a few ulps of the interval's scale (not to adjacent floats, which near zero would take a
    // thousand halvings).
    let tol = 1e-15 * (hi - lo).abs().max(lo.abs()).max(hi.abs());
    let mut n = 0;
    for k in 0..nb {
        let (mut a, mut b) = (br[k], br[k + 1]);
        let (fa, fb) = (f(a), f(b));
        if fa == 0.0 {
            if n == 0 || out[n - 1] != a {
                out[n] = a;
                n += 1;
            }
            continue;
        }
        if fb == 0.0 || fa.signum() == fb.signum() {
            if fb == 0.0 && k + 1 == nb && (n == 0 || out[n - 1] != b) {
                out[n] = b;
                n += 1;
            }
            continue;
        }
        // Newton's method kept inside the bracket: a step that would leave it, or that does not
        // at least halve the step before last (slow convergence), is replaced by bisection.
        let sa = fa.signum();
        let df = |v: f64| c[1] + v * (2.0 * c[2] + v * 3.0 * c[3]);
        let (mut x, mut dx, mut dx_old) = (0.5 * (a + b), 0.5 * (b - a), b - a);
        for _ in 0..200 {
            let fx = f(x);
            // At the rounding level of the sum the sign of f says nothing more: x is the root to
            // within the cubic's conditioning, as close as any bisection could get it.
            let noise = 8.0
                * f64::EPSILON
                * (c[0].abs() + x.abs() * (c[1].abs() + x.abs() * (c[2].abs() + x.abs() * c[3].abs())));
            if fx.abs() <= noise {
                (a, b) = (x, x);
                break;
            }
            if fx.signum() == sa {
                a = x;
            } else {
                b = x;
            }
            let d = df(x);
            let newton = x - fx / d;
            if newton > a && newton < b && (2.0 * fx).abs() <= (dx_old * d).abs() {
                (dx_old, dx) = (dx, fx / d);
                x = newton;
            } else {
                (dx_old, dx) = (dx, 0.5 * (b - a));
                x = a + dx;
            }
            if dx.abs() <= 0.5 * tol || x <= a || x >= b {
                (a, b) = (x.clamp(a, b), x.clamp(a, b));
                break;
            }
        }
        if n < 3 {
            out[n] = 0.5 * (a + b);
            n += 1;
        }
    }
    n
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eval_uses_ascending_coefficients() {
        let p = Poly::new(vec![1.0, -2.0, 3.0]); // 1 - 2t + 3t^2
        assert_eq!(p.eval(0.0), 1.0);
        assert_eq!(p.eval(2.0), 9.0);
        assert_eq!(p.degree(), 2);
        assert_eq!(Poly::zero().eval(3.0), 0.0);
        assert_eq!(Poly::new(vec![4.0, 0.0, 0.0]).degree(), 0);
    }

    #[test]
    fn antiderivative_and_derivative_are_inverse() {
        let p = Poly::new(vec![0.5, 1.0, -3.0, 2.0]);
        let q = p.antiderivative();
        assert_eq!(q.eval(0.0), 0.0);
        assert_eq!(q.derivative(), p);
        // ∫_0^2 (0.5 + t - 3t^2 + 2t^3) dt = 1 + 2 - 8 + 8 = 3.
        assert!((p.integral(0.0, 2.0) - 3.0).abs() < 1e-14);
        assert!((p.integral(2.0, 0.0) + 3.0).abs() < 1e-14);
    }

    #[test]
    fn products_sums_and_compositions_expand_exactly() {
        let a = Poly::linear(1.0, 1.0); // 1 + t
        let b = Poly::linear(-1.0, 1.0); // -1 + t
        assert_eq!(&a * &b, Poly::new(vec![-1.0, 0.0, 1.0]));
        assert_eq!(&a + &b, Poly::new(vec![0.0, 2.0]));
        assert_eq!(&a - &b, Poly::new(vec![2.0, 0.0]));
        assert_eq!(&a * &Poly::zero(), Poly::zero());
        assert_eq!(Poly::monomial(2.0, 3).eval(2.0), 16.0);
        // (t^2)(2t + 1) = 4t^2 + 4t + 1.
        let c = Poly::monomial(1.0, 2).compose_affine(2.0, 1.0);
        assert_eq!(c, Poly::new(vec![1.0, 4.0, 4.0]));
        assert_eq!(Poly::zero().add_constant(3.0), Poly::constant(3.0));
    }

    /// The buffered Horner of `compose_affine` gives `Mul` and `add_constant`'s coefficients to the
    /// bit, inline and spilled.
    #[test]
    fn composition_matches_horner_by_products_bit_for_bit() {
        let reference = |p: &Poly, a: f64, b: f64| {
            let inner = Poly::linear(b, a);
            p.coeffs().iter().rev().fold(Poly::zero(), |acc, &c| (&acc * &inner).add_constant(c))
        };
        for len in [1, 2, 4, 7, 12, 15] {
            let p = Poly::new((0..len).map(|k| (k as f64 * 0.7 - 1.3).sin() * 10f64.powi(k % 5 - 2)).collect());
            for (a, b) in [(1.0 / 29.0, -11.0 / 29.0), (-2.5, 0.1), (1e-3, 7.0)] {
                let (got, want) = (p.compose_affine(a, b), reference(&p, a, b));
                let bits = |q: &Poly| q.coeffs().iter().map(|c| c.to_bits()).collect::<Vec<u64>>();
                assert_eq!(bits(&got), bits(&want), "len {len}, a = {a}, b = {b}");
            }
        }
        assert_eq!(Poly::zero().compose_affine(2.0, 1.0), Poly::zero());
    }

    #[test]
    fn long_polynomials_spill_to_the_heap_with_the_same_algebra() {
        // (1 + t)^20 has 21 coefficients: past the inline storage.
        let one_t = Poly::linear(1.0, 1.0);
        let mut p = Poly::constant(1.0);
        for _ in 0..20 {
            p = &p * &one_t;
        }
        assert_eq!(p.coeffs().len(), 21);
        assert_eq!(p.coeffs()[10], 184_756.0); // C(20, 10)
        assert_eq!(p.eval(1.0), 1_048_576.0);
        assert_eq!(p.derivative().eval(0.0), 20.0);
        assert_eq!(p.antiderivative().derivative(), p);
        let q = Poly::new(p.coeffs().to_vec());
        assert_eq!(q, p);
        assert_eq!((&q - &p).degree(), 0);
        assert_eq!(p.scale(2.0).coeffs()[20], 2.0);
    }

    /// The roots of cubics with known roots: simple, double (no sign change), at an end, none, and
    /// a cubic that is really a quadratic or a line.
    #[test]
    fn cubic_roots_in_finds_every_real_root_in_the_interval() {
        // (v − 1)(v − 2)(v − 3) = −6 + 11v − 6v² + v³.
        let c = [-6.0, 11.0, -6.0, 1.0];
        let mut out = [0.0; 3];
        let n = cubic_roots_in(c, 0.0, 4.0, &mut out);
        assert_eq!(n, 3);
        for (got, want) in out.iter().zip([1.0, 2.0, 3.0]) {
            assert!((got - want).abs() < 1e-14, "{out:?}");
        }
        assert_eq!(cubic_roots_in(c, 1.5, 2.5, &mut out), 1);
        assert!((out[0] - 2.0).abs() < 1e-14);
        assert_eq!(cubic_roots_in(c, 3.5, 9.0, &mut out), 0);
        // A root at the upper end is reported once.
        assert_eq!(cubic_roots_in(c, 2.5, 3.0, &mut out), 1);
        assert_eq!(out[0], 3.0);
        // (v − 1)²(v − 2) = −2 + 5v − 4v² + v³: the double root touches zero without a sign change.
        let n = cubic_roots_in([-2.0, 5.0, -4.0, 1.0], 0.0, 3.0, &mut out);
        assert_eq!(n, 2, "{out:?}");
        assert!((out[0] - 1.0).abs() < 1e-7 && (out[1] - 2.0).abs() < 1e-14, "{out:?}");
        // A quadratic (v − 0.5)(v + 0.25) and a line 2v − 1.
        let n = cubic_roots_in([-0.125, -0.25, 1.0, 0.0], -1.0, 1.0, &mut out);
        assert_eq!(n, 2);
        assert!((out[0] + 0.25).abs() < 1e-15 && (out[1] - 0.5).abs() < 1e-15, "{out:?}");
        assert_eq!(cubic_roots_in([-1.0, 2.0, 0.0, 0.0], -1.0, 1.0, &mut out), 1);
        assert!((out[0] - 0.5).abs() < 1e-15);
        // Random cubics: every root found is a root, and between the roots the sign holds.
        let mut rng = crate::sim::math::rng::Rng::new(3);
        for _ in 0..500 {
            let r: [f64; 3] = std::array::from_fn(|_| rng.uniform(-5.0, 5.0));
            let k = rng.uniform(0.1, 3.0);
            let c =
                [-k * r[0] * r[1] * r[2], k * (r[0] * r[1] + r[0] * r[2] + r[1] * r[2]), -k * (r[0] + r[1] + r[2]), k];
            let n = cubic_roots_in(c, -6.0, 6.0, &mut out);
            let mut want = r;
            want.sort_by(f64::total_cmp);
            assert_eq!(n, 3, "{r:?}: {out:?}");
            for (got, want) in out.iter().zip(want) {
                assert!((got - want).abs() < 1e-6, "{r:?}: {out:?}");
            }
        }
    }

    #[test]
    fn fixed_size_helpers_agree_with_poly() {
        let c = [0.3, -1.2, 0.7, 2.5];
        let p = Poly::from_slice(&c);
        for v in [-2.0, -0.3, 0.0, 1.7] {
            let (value, slope) = cubic_with_slope(&c, v);
            assert_eq!(value, p.eval(v));
            assert!((slope - p.derivative().eval(v)).abs() < 1e-14);
        }
        // |1 − 4v + 2v²|: 7 at the end v = 3 of [0, 3]; 1 at the vertex v = 1 inside [0.5, 1.5].
        assert_eq!(max_abs_quadratic([1.0, -4.0, 2.0], 0.0, 3.0), 7.0);
        assert_eq!(max_abs_quadratic([1.0, -4.0, 2.0], 0.5, 1.5), 1.0);
        assert_eq!(max_abs_quadratic([1.0, -4.0, 0.0], 0.0, 1.0), 3.0);
    }
}
