//! Dual numbers: a value with its first derivative, carried through arithmetic by the chain rule
//! (forward-mode differentiation). The tracking law of section 6.4 differentiates (6.4.5) in time
//! with them: every quantity carries its time derivative, exactly, with no finite differences.

use std::ops::{Add, Div, Mul, Neg, Sub};

use crate::sim::math::trig::sin_cos2;

/// A number `value` with its derivative `deriv` (with respect to time, in the tracking law).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dual {
    /// The value.
    pub value: f64,
    /// Its derivative.
    pub deriv: f64,
}

impl Dual {
    /// The value `value` with derivative `deriv`.
    #[inline]
    pub const fn new(value: f64, deriv: f64) -> Dual {
        Dual { value, deriv }
    }

    /// A constant: derivative 0.
    #[inline]
    pub const fn constant(value: f64) -> Dual {
        Dual { value, deriv: 0.0 }
    }

    /// `(sin, cos)` (one library call).
    #[inline]
    pub fn sin_cos(self) -> (Dual, Dual) {
        Dual::sin_cos_of(sin_cos2(self.value), self.deriv)
    }

    /// `(sin, cos)` of an angle whose `[sin, cos]` is `sc` (already known) and whose derivative is
    /// `rate`.
    #[inline]
    pub fn sin_cos_of(sc: [f64; 2], rate: f64) -> (Dual, Dual) {
        (Dual::new(sc[0], sc[1] * rate), Dual::new(sc[1], -sc[0] * rate))
    }

    /// The square root (the derivative is infinite at 0).
    #[inline]
    pub fn sqrt(self) -> Dual {
        let r = self.value.sqrt();
        Dual::new(r, 0.5 * self.deriv / r)
    }
}

impl Add for Dual {
    type Output = Dual;
    #[inline]
    fn add(self, o: Dual) -> Dual {
        Dual::new(self.value + o.value, self.deriv + o.deriv)
    }
}

impl Sub for Dual {
    type Output = Dual;
    #[inline]
    fn sub(self, o: Dual) -> Dual {
        Dual::new(self.value - o.value, self.deriv - o.deriv)
    }
}

impl Mul for Dual {
    type Output = Dual;
    /// The product rule.
    #[inline]
    fn mul(self, o: Dual) -> Dual {
        Dual::new(self.value * o.value, self.value * o.deriv + self.deriv * o.value)
    }
}

impl Mul<f64> for Dual {
    type Output = Dual;
    #[inline]
    fn mul(self, k: f64) -> Dual {
        Dual::new(self.value * k, self.deriv * k)
    }
}

impl Div for Dual {
    type Output = Dual;
    /// The quotient rule, `(a/b)' = (a' − (a/b) b')/b`.
    #[inline]
    fn div(self, o: Dual) -> Dual {
        let q = self.value / o.value;
        Dual::new(q, (self.deriv - q * o.deriv) / o.value)
    }
}

impl Neg for Dual {
    type Output = Dual;
    #[inline]
    fn neg(self) -> Dual {
        Dual::new(-self.value, -self.deriv)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The time derivative of an expression of `t` built from every operation, against its closed
    /// form and a central difference.
    #[test]
    fn derivatives_follow_the_chain_rule() {
        // f(t) = sin(t²) · √(1 + t) / (2 − cos t) − 3t, with t carried as Dual(t, 1).
        let f = |t: Dual| {
            let (s, _) = (t * t).sin_cos();
            let (_, c) = t.sin_cos();
            s * (Dual::constant(1.0) + t).sqrt() / (Dual::constant(2.0) - c) + -(t * 3.0)
        };
        let closed = |t: f64| {
            let (g, h) = ((t * t).sin() * (1.0 + t).sqrt(), 2.0 - t.cos());
            let dg = 2.0 * t * (t * t).cos() * (1.0 + t).sqrt() + (t * t).sin() * 0.5 / (1.0 + t).sqrt();
            (dg * h - g * t.sin()) / (h * h) - 3.0
        };
        for t in [0.1, 0.7, 1.3, 2.9] {
            let d = f(Dual::new(t, 1.0));
            let h = 1e-6;
            let fd = (f(Dual::constant(t + h)).value - f(Dual::constant(t - h)).value) / (2.0 * h);
            assert!((d.deriv - closed(t)).abs() < 1e-13, "t = {t}: {} vs {}", d.deriv, closed(t));
            assert!((d.deriv - fd).abs() < 1e-8, "t = {t}: {} vs {fd}", d.deriv);
        }
    }

    /// The values are the plain f64 operations', bit for bit; `sin_cos_of` with the library's
    /// sine and cosine is `sin_cos`.
    #[test]
    fn values_are_the_plain_arithmetic() {
        let (a, b) = (Dual::new(0.3, -1.7), Dual::new(-2.1, 0.4));
        assert_eq!((a + b).value, 0.3 + -2.1);
        assert_eq!((a * b).value, 0.3 * -2.1);
        assert_eq!((a / b).value, 0.3 / -2.1);
        assert_eq!((a * b).deriv, 0.3 * 0.4 + -1.7 * -2.1);
        assert_eq!(a.sin_cos(), Dual::sin_cos_of([0.3f64.sin(), 0.3f64.cos()], -1.7));
        assert_eq!(Dual::constant(4.0).sqrt(), Dual::new(2.0, 0.0));
    }
}
