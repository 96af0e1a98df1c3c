//! A smooth *static* feedback u = −K x from the linearisation of the chained form, by LQR: the
//! controller Brockett's condition rules out (section 2.4, the obstruction chapter 4 works around).
//!
//! The chained form (1.3.1) linearised at the origin is ẋ = A x + B u with A = 0 and
//! B = [e1, e2]: the inputs reach x1 and x2 only, and x3..xn are uncontrollable modes at
//! eigenvalue 0. So the algebraic Riccati equation of the whole linearisation has no stabilising
//! solution ([`StaticLqr::full_are_error`] keeps what [`solve_are`] says), and LQR can only be
//! solved on the controllable part (x1, x2): with Q = diag(q1, q2) and R = r I the ARE
//! 0 = Q − P R⁻¹ P gives P = diag(√(q_i r)) and K = R⁻¹ Bᵀ P, so
//!
//! ```text
//! u1 = −√(q1/r) x1,   u2 = −√(q2/r) x2,   gain 0 on x3..xn.
//! ```
//!
//! Whatever Q and R, the gain on x3..xn is zero: this is no weakness of the design. By Brockett's
//! condition (section 2.4, \[9\]) no continuous u(x) can stabilise the chained form, because
//! (u1, u2, x2 u1, …) never equals (0, 0, ε) near the origin: the direction [g1, g2] cannot be
//! produced by any constant input at any nearby state. From the lateral offset (0, 0, 1) of
//! (1.3.1) (the unicycle at y = 1) the static law gives u = 0 and never moves.

use serde::{Deserialize, Serialize};

use super::sigma::{check_finite_state, validate_prefixed};
use super::{ChainedLaw, Coords};
use crate::sim::math::riccati::solve_are;
use crate::sim::params::{ParamMeta, ParamVisitor, Tunable};
use crate::sim::SimError;
use nalgebra::DMatrix;

/// Weights of the LQR design on the linearisation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StaticLqrParams {
    /// State weight q1 on x1 (dimensionless, > 0): larger makes u1 = −√(q1/r) x1 stronger.
    pub q1: f64,
    /// State weight q2 on x2 (dimensionless, > 0): larger makes u2 = −√(q2/r) x2 stronger.
    pub q2: f64,
    /// Input weight r (dimensionless, > 0): larger makes both gains weaker.
    pub r: f64,
}

impl Default for StaticLqrParams {
    fn default() -> Self {
        StaticLqrParams { q1: 1.0, q2: 1.0, r: 1.0 }
    }
}

impl Tunable for StaticLqrParams {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        v.real(ParamMeta::positive("q1", "", 0.0, 100.0, "LQR state weight on x1"), &mut self.q1);
        v.real(ParamMeta::positive("q2", "", 0.0, 100.0, "LQR state weight on x2"), &mut self.q2);
        v.real(ParamMeta::positive("r", "", 0.0, 100.0, "LQR input weight"), &mut self.r);
    }
}

/// u = −K x, K from LQR on the linearisation of (1.3.1) at the origin (module docs).
#[derive(Debug, Clone, Default)]
pub struct StaticLqr {
    /// Weights.
    pub params: StaticLqrParams,
    /// (k1, k2) of u1 = −k1 x1, u2 = −k2 x2, set by `start`.
    gains: [f64; 2],
    /// Why the whole linearisation's ARE has no stabilising solution, set by `start`.
    full_are_error: Option<String>,
}

impl StaticLqr {
    /// The law with the given weights.
    pub fn new(params: StaticLqrParams) -> Self {
        StaticLqr { params, gains: [0.0; 2], full_are_error: None }
    }

    /// (k1, k2) after `start`.
    pub fn gains(&self) -> [f64; 2] {
        self.gains
    }

    /// What the ARE of the whole n-state linearisation said (after `start`): `None` would mean
    /// it had a stabilising solution, which the chained form never allows.
    pub fn full_are_error(&self) -> Option<&str> {
        self.full_are_error.as_deref()
    }
}

/// The linearisation of (1.3.1) at the origin: A = 0 (n × n), G = B R⁻¹ Bᵀ with B = [e1, e2].
fn linearisation(n: usize, r: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let mut g = DMatrix::zeros(n, n);
    g[(0, 0)] = 1.0 / r;
    g[(1, 1)] = 1.0 / r;
    (DMatrix::zeros(n, n), g)
}

impl ChainedLaw for StaticLqr {
    fn id(&self) -> &'static str {
        "static_lqr"
    }
    fn label(&self) -> String {
        "static LQR u = −Kx of the linearisation".into()
    }
    fn coords(&self) -> Coords {
        Coords::Chained
    }
    fn pure_feedback(&self) -> bool {
        true
    }
    fn start(&mut self, x0: &[f64], _horizon: f64, _internal0: &mut [f64]) -> Result<(), SimError> {
        let n = x0.len();
        if n < 3 {
            return Err(SimError::Dimension(format!("static LQR: needs a chained state of order n ≥ 3, got n = {n}")));
        }
        check_finite_state(x0)?;
        let mut p = self.params.clone();
        validate_prefixed("static_lqr", &mut p)?;
        // The whole linearisation first: its ARE must fail (x3..xn are uncontrollable).
        let (a, g) = linearisation(n, p.r);
        let q = DMatrix::identity(n, n);
        self.full_are_error = solve_are(&a, &g, &q).err().map(|e| e.to_string());
        // LQR on the controllable part (x1, x2).
        let a2 = DMatrix::zeros(2, 2);
        let g2 = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0 / p.r, 1.0 / p.r]));
        let q2 = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![p.q1, p.q2]));
        let sol = solve_are(&a2, &g2, &q2)?;
        // K = R⁻¹ Bᵀ P on the controllable part.
        self.gains = [sol.p[(0, 0)] / p.r, sol.p[(1, 1)] / p.r];
        self.params = p;
        Ok(())
    }
    fn control(&self, _t: f64, _t_seg: f64, x: &[f64], _internal: &[f64], _dinternal: &mut [f64]) -> [f64; 2] {
        [-self.gains[0] * x[0], -self.gains[1] * x[1]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::control::chained::simulate_law;

    #[test]
    fn the_gains_are_lqr_of_the_controllable_part_and_the_full_are_fails() {
        let mut law = StaticLqr::new(StaticLqrParams { q1: 4.0, q2: 9.0, r: 1.0 });
        law.start(&[0.0, 0.0, 1.0], 10.0, &mut []).unwrap();
        let [k1, k2] = law.gains();
        assert!((k1 - 2.0).abs() < 1e-9 && (k2 - 3.0).abs() < 1e-9, "{k1} {k2}");
        assert!(law.full_are_error().is_some_and(|e| e.contains("imaginary axis")), "{:?}", law.full_are_error());
    }

    #[test]
    fn from_the_lateral_offset_the_static_law_never_moves() {
        // Brockett: (0, 0, 1) of (1.3.1) is the unicycle beside its goal; u = −Kx = 0 there.
        let mut law = StaticLqr::default();
        let r = simulate_law(&mut law, &[0.0, 0.0, 1.0], 0.01, 10.0).unwrap();
        let last = r.x.last().unwrap();
        assert!(r.norms().last().unwrap() > &0.99, "{last:?}");
        // From elsewhere it drives x1, x2 to zero and freezes x3 wherever it is then.
        let r = simulate_law(&mut law, &[1.0, -0.5, 0.3], 0.01, 20.0).unwrap();
        let x = r.x.last().unwrap();
        // (4.1.1) order: x1, then chained x3 at index 1, chained x2 at index 2.
        assert!(x[0].abs() < 1e-6 && x[2].abs() < 1e-6, "{x:?}");
        assert!(x[1].abs() > 0.1, "x3 freezes away from 0: {x:?}");
    }
}
