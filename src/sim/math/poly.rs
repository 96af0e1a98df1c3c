//! Real polynomials in one variable with exact algebra: evaluation, products, derivatives and
//! antiderivatives.
//!
//! "Exact" means closed form: an integral of a polynomial is another polynomial whose coefficients
//! are computed by the power rule, never by quadrature. The open-loop planners of section 3.1 use
//! it to integrate the chained form (1.3.1) under constant `u1` and polynomial `u2`.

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
}
