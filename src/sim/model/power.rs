//! The power form (1.3.2) and its transform from the chained form (1.3.1).
//!
//! Power form (1.3.2): ξ̇₁ = u₁, ξ̇ₖ = ξ₁^{k−2}/(k−2)! · u₂ for k = 2, …, n.
//!
//! **Transform used here (1-based):** ξ₁ = x₁ and, for k = 2, …, n,
//! ξₖ = Σ_{i=2}^{k} (−1)^i x₁^{k−i}/(k−i)! · xᵢ, i.e.
//! ξₖ = (−1)^k xₖ + Σ_{i=2}^{k−1} (−1)^i x₁^{k−i}/(k−i)! · **xᵢ**.
//!
//! The text prints the sum with ξᵢ in place of xᵢ. That reading is garbled: it does not
//! reproduce the text's own explicit ξ₄ = x₄ − x₁x₃ + ½x₁²x₂ (it gives x₄ + x₁x₃ − ½x₁²x₂) and
//! does not yield (1.3.2). With xᵢ the sum telescopes: differentiating, the u₁ terms of the
//! i-th summand cancel those of the (i+1)-th, leaving ξ̇ₖ = x₁^{k−2}/(k−2)! · u₂ exactly, for
//! every n (tested below by integration side by side for n = 3..6 and symbolically).

use crate::sim::math::expr::{Expr, ExprVec};
use crate::sim::model::ControlAffine;
use crate::sim::SimError;

/// x^k / k! computed stably by a running product.
fn pow_over_factorial(x: f64, k: usize) -> f64 {
    let mut acc = 1.0;
    for j in 1..=k {
        acc *= x / j as f64;
    }
    acc
}

/// (−1)^i as a float.
fn sign(i: usize) -> f64 {
    if i % 2 == 0 {
        1.0
    } else {
        -1.0
    }
}

/// Power-form state ξ from chained state x (see the module doc for the formula).
pub fn power_from_chained(x: &[f64]) -> Vec<f64> {
    let mut xi = vec![0.0; x.len()];
    power_from_chained_into(x, &mut xi);
    xi
}

/// [`power_from_chained`] into `xi` (same length as `x`), without allocating.
pub fn power_from_chained_into(x: &[f64], xi: &mut [f64]) {
    let n = x.len();
    if n == 0 {
        return;
    }
    let x1 = x[0];
    xi[0] = x1;
    // 1-based k = 2..n is zero-based kk = 1..n−1; 1-based i is zero-based ii = i − 1.
    for kk in 1..n {
        let k = kk + 1;
        xi[kk] = (2..=k).map(|i| sign(i) * pow_over_factorial(x1, k - i) * x[i - 1]).sum();
    }
}

/// Chained state x from power-form state ξ, the inverse of [`power_from_chained`].
///
/// Solves ξₖ = (−1)^k xₖ + Σ_{i<k} … for xₖ, k = 2, 3, … in turn.
pub fn chained_from_power(xi: &[f64]) -> Vec<f64> {
    let mut x = vec![0.0; xi.len()];
    chained_from_power_into(xi, &mut x);
    x
}

/// [`chained_from_power`] into `x` (same length as `xi`), without allocating.
pub fn chained_from_power_into(xi: &[f64], x: &mut [f64]) {
    let n = xi.len();
    if n == 0 {
        return;
    }
    let x1 = xi[0];
    x[0] = x1;
    for kk in 1..n {
        let k = kk + 1;
        let lower: f64 = (2..k).map(|i| sign(i) * pow_over_factorial(x1, k - i) * x[i - 1]).sum();
        x[kk] = sign(k) * (xi[kk] - lower);
    }
}

/// Power form (1.3.2): writes ξ̇ into `dxi` (over the common length of `xi` and `dxi`).
#[inline]
pub fn rhs(xi: &[f64], u1: f64, u2: f64, dxi: &mut [f64]) {
    let n = xi.len().min(dxi.len());
    if n == 0 {
        return;
    }
    dxi[0] = u1;
    let x1 = xi[0];
    let mut c = u2; // ξ₁^{k−2}/(k−2)! · u₂, updated incrementally.
    for (kk, d) in dxi.iter_mut().enumerate().take(n).skip(1) {
        if kk >= 2 {
            c *= x1 / (kk - 1) as f64;
        }
        *d = c;
    }
}

/// The n-dimensional power form (1.3.2) as a control-affine system.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Power {
    /// Number of states n, n ≥ 3.
    pub n: usize,
}

impl Power {
    /// A power form of order `n`; errors unless n ≥ 3.
    pub fn new(n: usize) -> Result<Self, SimError> {
        if n < 3 {
            return Err(SimError::invalid("n", "a power-form order n ≥ 3", n));
        }
        Ok(Power { n })
    }
}

/// ξ₁^k / k! as an expression.
fn pow_over_factorial_expr(k: usize) -> Expr {
    let f: f64 = (1..=k).map(|j| j as f64).product();
    Expr::Var(0).powi(k as i32).mul(Expr::Const(1.0 / f))
}

impl ControlAffine for Power {
    fn name(&self) -> &'static str {
        "power form"
    }

    fn state_names(&self) -> Vec<String> {
        (1..=self.n).map(|i| format!("xi{i}")).collect()
    }

    fn input_names(&self) -> Vec<String> {
        vec!["u1".into(), "u2".into()]
    }

    /// g1 = e1, g2 = [0, 1, ξ₁, ξ₁²/2!, …, ξ₁^{n−2}/(n−2)!]ᵀ.
    fn fields(&self) -> Vec<ExprVec> {
        let n = self.n;
        let g1 = (0..n).map(|i| if i == 0 { Expr::one() } else { Expr::zero() }).collect();
        let g2 = (0..n).map(|i| if i == 0 { Expr::zero() } else { pow_over_factorial_expr(i - 1) }).collect();
        vec![g1, g2]
    }

    /// Rows ξ̇ₖ − ξ₁^{k−2}/(k−2)! ξ̇₂ = 0 for k = 3, …, n.
    fn constraints(&self) -> Vec<ExprVec> {
        let n = self.n;
        (2..n)
            .map(|kk| {
                (0..n)
                    .map(|j| {
                        if j == 1 {
                            pow_over_factorial_expr(kk - 1).neg()
                        } else if j == kk {
                            Expr::one()
                        } else {
                            Expr::zero()
                        }
                    })
                    .collect()
            })
            .collect()
    }

    fn rhs(&self, q: &[f64], u: &[f64], dq: &mut [f64]) {
        let u1 = u.first().copied().unwrap_or(0.0);
        let u2 = u.get(1).copied().unwrap_or(0.0);
        rhs(q, u1, u2, dq);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::math::expr::var;
    use crate::sim::math::lie::closure_rank;
    use crate::sim::math::ode::integrate;
    use crate::sim::model::chained;
    use crate::sim::model::test_util::{assert_close, check_model_consistency, Rng};

    #[test]
    fn matches_the_printed_xi3_and_xi4() {
        let x = [0.7, -0.4, 1.3, 0.9];
        let xi = power_from_chained(&x);
        assert_eq!(xi[0], x[0]);
        assert_eq!(xi[1], x[1]);
        assert!((xi[2] - (-x[2] + x[0] * x[1])).abs() < 1e-15);
        assert!((xi[3] - (x[3] - x[0] * x[2] + 0.5 * x[0] * x[0] * x[1])).abs() < 1e-15);
    }

    #[test]
    fn round_trips_are_identity() {
        let mut rng = Rng::new(3);
        for n in 1..=9 {
            for _ in 0..20 {
                let x: Vec<f64> = (0..n).map(|_| rng.uniform(-3.0, 3.0)).collect();
                let back = chained_from_power(&power_from_chained(&x));
                let xi: Vec<f64> = (0..n).map(|_| rng.uniform(-3.0, 3.0)).collect();
                let fwd = power_from_chained(&chained_from_power(&xi));
                assert_close(&back, &x, 1e-12, 1e-12, &format!("chained round trip, n = {n}"));
                assert_close(&fwd, &xi, 1e-12, 1e-12, &format!("power round trip, n = {n}"));
            }
        }
    }

    #[test]
    fn transform_maps_chained_flow_to_power_flow_exactly() {
        // Symbolic check: d/dt ξ_k(x) along (1.3.1) equals ξ1^{k−2}/(k−2)! u2, with u1, u2
        // as extra variables q_n, q_{n+1}.
        for n in 3..=8 {
            let (u1, u2) = (var(n), var(n + 1));
            let mut xdot: Vec<Expr> = vec![u1.clone(), u2.clone()];
            for i in 2..n {
                xdot.push(var(i - 1) * u1.clone());
            }
            for k in 2..=n {
                let mut xik = Expr::zero();
                for i in 2..=k {
                    xik = xik + sign(i) * pow_over_factorial_expr(k - i) * var(i - 1);
                }
                let mut d = Expr::zero();
                for (j, xd) in xdot.iter().enumerate() {
                    d = d + xik.diff(j) * xd.clone();
                }
                let expected = pow_over_factorial_expr(k - 2) * u2.clone();
                assert_eq!(d, expected, "n={n} k={k}: {d}");
            }
        }
    }

    #[test]
    fn integrated_side_by_side_with_chained_form() {
        let u = |t: f64| (t.cos(), (2.0 * t).sin());
        let mut rng = Rng::new(5);
        for n in 3..=6 {
            let x0: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
            let xi0 = power_from_chained(&x0);
            let steps = 4000; // 4 s at dt = 1e-3
            let x = integrate(|t, x, d| chained::rhs(x, u(t).0, u(t).1, d), 0.0, &x0, 1e-3, steps);
            let xi = integrate(|t, x, d| rhs(x, u(t).0, u(t).1, d), 0.0, &xi0, 1e-3, steps);
            let mapped = power_from_chained(&x);
            assert_close(&mapped, &xi, 1e-9, 0.0, &format!("power vs chained after 4 s, n = {n}"));
        }
    }

    #[test]
    fn model_is_consistent_and_controllable() {
        let mut rng = Rng::new(9);
        for n in 3..=6 {
            let p = Power::new(n).unwrap();
            let q: Vec<f64> = (0..n).map(|_| rng.uniform(-1.5, 1.5)).collect();
            check_model_consistency(&p, &q, &[0.4, -0.8]);
            assert_eq!(closure_rank(&p.fields(), &q, n).rank, n);
        }
        assert!(Power::new(2).is_err());
    }
}
