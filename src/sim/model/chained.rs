//! The (2, n) chained form (1.3.1) and its reordering (4.1.1) used in chapters 4–5.
//!
//! Chained form (1.3.1): ẋ₁ = u₁, ẋ₂ = u₂, ẋᵢ = x_{i−1} u₁ for i = 3, …, n.
//!
//! Reordered form (4.1.1): ż₁ = u₁, żᵢ = z_{i+1} u₁ for i = 2, …, n − 1, ż_n = u₂.
//!
//! **Index mapping (1-based, same inputs u₁, u₂):** reordered z₁ = chained x₁, and
//! reordered zᵢ = chained x_{n+2−i} for i = 2, …, n (so z_n = x₂, z_{n−1} = x₃, …, z₂ = x_n).
//! The map is its own inverse. In zero-based code indices: `z[0] = x[0]`, `z[i] = x[n − i]`
//! for i ≥ 1.

use crate::sim::math::expr::{Expr, ExprVec};
use crate::sim::model::ControlAffine;
use crate::sim::SimError;

/// The n-dimensional two-input chained system (1.3.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Chained {
    /// Order n of the chain (number of states), n ≥ 3.
    pub n: usize,
}

impl Chained {
    /// A chain of order `n`; errors unless n ≥ 3.
    pub fn new(n: usize) -> Result<Self, SimError> {
        if n < 3 {
            return Err(SimError::invalid("n", "a chain order n ≥ 3", n));
        }
        Ok(Chained { n })
    }
}

impl Default for Chained {
    /// The third-order chain (the unicycle's chained form).
    fn default() -> Self {
        Chained { n: 3 }
    }
}

/// Chained form (1.3.1): writes ẋ into `dx` (over the common length of `x` and `dx`).
#[inline]
pub fn rhs(x: &[f64], u1: f64, u2: f64, dx: &mut [f64]) {
    let n = x.len().min(dx.len());
    if n > 0 {
        dx[0] = u1;
    }
    if n > 1 {
        dx[1] = u2;
    }
    if n > 2 {
        for (d, xp) in dx[2..n].iter_mut().zip(&x[1..n - 1]) {
            *d = xp * u1;
        }
    }
}

/// Reordered form (4.1.1): writes ż into `dz` (over the common length of `z` and `dz`).
#[inline]
pub fn rhs_reordered(z: &[f64], u1: f64, u2: f64, dz: &mut [f64]) {
    let n = z.len().min(dz.len());
    if n == 0 {
        return;
    }
    dz[0] = u1;
    if n > 2 {
        for (d, zn) in dz[1..n - 1].iter_mut().zip(&z[2..n]) {
            *d = zn * u1;
        }
    }
    if n > 1 {
        dz[n - 1] = u2;
    }
}

/// Reordered state (4.1.1) from chained state (1.3.1): z₁ = x₁, zᵢ = x_{n+2−i} (see module doc).
pub fn reordered_from_chained(x: &[f64]) -> Vec<f64> {
    let n = x.len();
    (0..n).map(|i| if i == 0 { x[0] } else { x[n - i] }).collect()
}

/// Chained state (1.3.1) from reordered state (4.1.1): the same involution as [`reordered_from_chained`].
pub fn chained_from_reordered(z: &[f64]) -> Vec<f64> {
    reordered_from_chained(z)
}

impl ControlAffine for Chained {
    fn name(&self) -> &'static str {
        "chained"
    }

    fn state_names(&self) -> Vec<String> {
        (1..=self.n).map(|i| format!("x{i}")).collect()
    }

    fn input_names(&self) -> Vec<String> {
        vec!["u1".into(), "u2".into()]
    }

    /// g1 = [1, 0, x2, …, x_{n−1}]ᵀ, g2 = e2 (section 2.3).
    fn fields(&self) -> Vec<ExprVec> {
        let (g1, g2) = crate::sim::math::lie::chained_fields(self.n);
        vec![g1, g2]
    }

    /// Rows ẋᵢ − x_{i−1} ẋ₁ = 0 for i = 3, …, n: aᵢᵀ = e_i − x_{i−1} e₁.
    fn constraints(&self) -> Vec<ExprVec> {
        let n = self.n;
        (2..n)
            .map(|i| {
                (0..n)
                    .map(|j| {
                        if j == 0 {
                            Expr::Var(i - 1).neg()
                        } else if j == i {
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
    use crate::sim::math::lie::{closure_rank, frobenius_nonholonomic};
    use crate::sim::math::ode::integrate;
    use crate::sim::model::test_util::{check_model_consistency, Rng};

    #[test]
    fn new_rejects_short_chains() {
        assert!(matches!(Chained::new(2), Err(SimError::InvalidParameter { .. })));
        assert_eq!(Chained::new(5).unwrap().n, 5);
    }

    #[test]
    fn fields_constraints_and_rhs_agree() {
        let mut rng = Rng::new(7);
        for n in 3..=7 {
            let c = Chained::new(n).unwrap();
            let q: Vec<f64> = (0..n).map(|_| rng.uniform(-2.0, 2.0)).collect();
            check_model_consistency(&c, &q, &[0.7, -1.3]);
            assert_eq!(c.constraints().len(), n - 2);
            assert!(frobenius_nonholonomic(&c.fields(), &q));
            assert_eq!(closure_rank(&c.fields(), &q, n).degree_of_nonholonomy, Some(n - 1));
        }
    }

    #[test]
    fn reordering_is_an_involution_with_documented_indices() {
        let x = [1.0, 2.0, 3.0, 4.0, 5.0];
        let z = reordered_from_chained(&x);
        // z1 = x1, z2 = x5, z3 = x4, z4 = x3, z5 = x2.
        assert_eq!(z, vec![1.0, 5.0, 4.0, 3.0, 2.0]);
        assert_eq!(chained_from_reordered(&z), x.to_vec());
        assert!(reordered_from_chained(&[]).is_empty());
    }

    #[test]
    fn reordered_dynamics_match_chained_dynamics() {
        let mut rng = Rng::new(11);
        for n in 3..=7 {
            let x: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
            let (u1, u2) = (rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0));
            let mut dx = vec![0.0; n];
            rhs(&x, u1, u2, &mut dx);
            let z = reordered_from_chained(&x);
            let mut dz = vec![0.0; n];
            rhs_reordered(&z, u1, u2, &mut dz);
            assert_eq!(reordered_from_chained(&dx), dz, "n = {n}");
            // Integrated trajectories agree too.
            let u = |t: f64| (t.cos(), (2.0 * t).sin());
            let xt = integrate(|t, x, d| rhs(x, u(t).0, u(t).1, d), 0.0, &x, 1e-3, 2000);
            let zt = integrate(|t, z, d| rhs_reordered(z, u(t).0, u(t).1, d), 0.0, &z, 1e-3, 2000);
            for (a, b) in reordered_from_chained(&xt).iter().zip(&zt) {
                assert!((a - b).abs() < 1e-12);
            }
        }
    }
}
