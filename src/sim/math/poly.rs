//! Real polynomials in one variable with exact algebra: evaluation, products, derivatives and
//! antiderivatives.
//!
//! "Exact" means closed form: an integral of a polynomial is another polynomial whose coefficients
//! are computed by the power rule, never by quadrature. The open-loop planners of section 3.1 use
//! it to integrate the chained form (1.3.1) under constant `u1` and polynomial `u2`.

use std::ops::{Add, Mul, Neg, Sub};

/// A real polynomial `c0 + c1 t + c2 t^2 + …`, stored by ascending powers.
///
/// The zero polynomial has no coefficients. Trailing zero coefficients are kept as given (they do
/// not change any value); [`Poly::degree`] ignores them.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Poly {
    coeffs: Vec<f64>,
}

impl Poly {
    /// The polynomial with the given coefficients, lowest power first.
    pub fn new(coeffs: Vec<f64>) -> Self {
        Poly { coeffs }
    }

    /// The zero polynomial.
    pub fn zero() -> Self {
        Poly { coeffs: Vec::new() }
    }

    /// The constant polynomial `c`.
    pub fn constant(c: f64) -> Self {
        Poly { coeffs: vec![c] }
    }

    /// The affine polynomial `c0 + c1 t`.
    pub fn linear(c0: f64, c1: f64) -> Self {
        Poly { coeffs: vec![c0, c1] }
    }

    /// The monomial `c t^k`.
    pub fn monomial(c: f64, k: usize) -> Self {
        let mut coeffs = vec![0.0; k + 1];
        coeffs[k] = c;
        Poly { coeffs }
    }

    /// The coefficients, lowest power first.
    pub fn coeffs(&self) -> &[f64] {
        &self.coeffs
    }

    /// The degree, ignoring trailing zero coefficients (0 for constants and for the zero polynomial).
    pub fn degree(&self) -> usize {
        self.coeffs.iter().rposition(|&c| c != 0.0).unwrap_or(0)
    }

    /// The value at `t` (Horner's scheme).
    pub fn eval(&self, t: f64) -> f64 {
        self.coeffs.iter().rev().fold(0.0, |acc, &c| acc * t + c)
    }

    /// The derivative `d/dt`.
    pub fn derivative(&self) -> Poly {
        Poly { coeffs: self.coeffs.iter().enumerate().skip(1).map(|(k, &c)| c * k as f64).collect() }
    }

    /// The antiderivative that vanishes at `t = 0`: `∫_0^t p(τ) dτ`.
    pub fn antiderivative(&self) -> Poly {
        let mut coeffs = Vec::with_capacity(self.coeffs.len() + 1);
        coeffs.push(0.0);
        coeffs.extend(self.coeffs.iter().enumerate().map(|(k, &c)| c / (k + 1) as f64));
        Poly { coeffs }
    }

    /// The definite integral `∫_a^b p(τ) dτ`, in closed form.
    pub fn integral(&self, a: f64, b: f64) -> f64 {
        let q = self.antiderivative();
        q.eval(b) - q.eval(a)
    }

    /// The polynomial multiplied by the scalar `k`.
    pub fn scale(&self, k: f64) -> Poly {
        Poly { coeffs: self.coeffs.iter().map(|&c| c * k).collect() }
    }

    /// The polynomial plus the constant `c`.
    pub fn add_constant(&self, c: f64) -> Poly {
        let mut coeffs = self.coeffs.clone();
        if coeffs.is_empty() {
            coeffs.push(c);
        } else {
            coeffs[0] += c;
        }
        Poly { coeffs }
    }

    /// The composition `p(a t + b)`, expanded by Horner's scheme.
    pub fn compose_affine(&self, a: f64, b: f64) -> Poly {
        let inner = Poly::linear(b, a);
        self.coeffs.iter().rev().fold(Poly::zero(), |acc, &c| (&acc * &inner).add_constant(c))
    }
}

impl Add for &Poly {
    type Output = Poly;
    fn add(self, rhs: &Poly) -> Poly {
        let len = self.coeffs.len().max(rhs.coeffs.len());
        let coeffs = (0..len)
            .map(|k| self.coeffs.get(k).copied().unwrap_or(0.0) + rhs.coeffs.get(k).copied().unwrap_or(0.0))
            .collect();
        Poly { coeffs }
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
        if self.coeffs.is_empty() || rhs.coeffs.is_empty() {
            return Poly::zero();
        }
        let mut coeffs = vec![0.0; self.coeffs.len() + rhs.coeffs.len() - 1];
        for (i, &a) in self.coeffs.iter().enumerate() {
            for (j, &b) in rhs.coeffs.iter().enumerate() {
                coeffs[i + j] += a * b;
            }
        }
        Poly { coeffs }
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
}
