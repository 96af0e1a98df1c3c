//! The hopping robot in flight (1.2.3): conservation of angular momentum as a nonholonomic constraint.
//!
//! State q = (θ, l_l, φ): hip angle, lower-leg length, leg angle to the horizontal.
//! Inputs v₁ = θ̇ (hip rate), v₂ = l̇_l (leg extension rate).
//! θ̇ = v₁, l̇_l = v₂, φ̇ = I/(I + m(l_u + l_l)²) v₁; constraint −I θ̇ + (I + m(l_u + l_l)²) φ̇ = 0.

use crate::sim::math::expr::{Expr, ExprVec};
use crate::sim::model::ControlAffine;
use crate::sim::SimError;

/// The hopping robot of section 1.2.3.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hopper {
    /// Moment of inertia I of the body, kg·m² (> 0); larger I makes the leg swing follow the hip more closely.
    pub inertia: f64,
    /// Leg mass m concentrated at the foot, kg (≥ 0); m = 0 removes the nonholonomy.
    pub mass: f64,
    /// Upper-leg length l_u, m (≥ 0).
    pub upper_leg: f64,
}

impl Default for Hopper {
    /// I = 1 kg·m², m = 1 kg, l_u = 0.5 m.
    fn default() -> Self {
        Hopper { inertia: 1.0, mass: 1.0, upper_leg: 0.5 }
    }
}

impl Hopper {
    /// A hopper with validated parameters (I > 0, m ≥ 0, l_u ≥ 0, all finite).
    pub fn new(inertia: f64, mass: f64, upper_leg: f64) -> Result<Self, SimError> {
        if !(inertia.is_finite() && inertia > 0.0) {
            return Err(SimError::invalid("inertia", "a finite moment of inertia I > 0 (kg·m²)", inertia));
        }
        if !(mass.is_finite() && mass >= 0.0) {
            return Err(SimError::invalid("mass", "a finite leg mass m ≥ 0 (kg)", mass));
        }
        if !(upper_leg.is_finite() && upper_leg >= 0.0) {
            return Err(SimError::invalid("upper_leg", "a finite upper-leg length l_u ≥ 0 (m)", upper_leg));
        }
        Ok(Hopper { inertia, mass, upper_leg })
    }

    /// I + m(l_u + l_l)² as an expression in q₁ = l_l.
    fn total_inertia_expr(&self) -> Expr {
        Expr::Const(self.inertia) + self.mass * (Expr::Const(self.upper_leg) + Expr::Var(1)).powi(2)
    }
}

impl ControlAffine for Hopper {
    fn name(&self) -> &'static str {
        "hopping robot"
    }

    fn state_names(&self) -> Vec<String> {
        vec!["theta".into(), "l_l".into(), "phi".into()]
    }

    fn input_names(&self) -> Vec<String> {
        vec!["v1".into(), "v2".into()]
    }

    /// g₁ = (1, 0, I/(I + m(l_u + l_l)²)), g₂ = (0, 1, 0), (1.2.3).
    fn fields(&self) -> Vec<ExprVec> {
        let ratio = Expr::Const(self.inertia) / self.total_inertia_expr();
        vec![vec![Expr::one(), Expr::zero(), ratio], vec![Expr::zero(), Expr::one(), Expr::zero()]]
    }

    /// Aᵀ = [−I, 0, I + m(l_u + l_l)²] (angular momentum is conserved in flight), section 1.2.3.
    fn constraints(&self) -> Vec<ExprVec> {
        vec![vec![Expr::Const(-self.inertia), Expr::zero(), self.total_inertia_expr()]]
    }

    fn rhs(&self, q: &[f64], u: &[f64], dq: &mut [f64]) {
        let ll = q.get(1).copied().unwrap_or(0.0);
        let v1 = u.first().copied().unwrap_or(0.0);
        let v2 = u.get(1).copied().unwrap_or(0.0);
        let r = self.upper_leg + ll;
        let ratio = self.inertia / (self.inertia + self.mass * r * r);
        for (d, val) in dq.iter_mut().zip([v1, v2, ratio * v1]) {
            *d = val;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::math::expr::eval_vec;
    use crate::sim::math::lie::{bracket, check_1_1_3, closure_rank, frobenius_nonholonomic};
    use crate::sim::model::test_util::{check_model_consistency, Rng};

    #[test]
    fn model_is_consistent() {
        let h = Hopper::new(0.8, 1.5, 0.4).unwrap();
        let mut rng = Rng::new(41);
        for _ in 0..20 {
            let q = [rng.uniform(-3.0, 3.0), rng.uniform(0.0, 1.0), rng.uniform(-3.0, 3.0)];
            check_model_consistency(&h, &q, &[rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)]);
        }
    }

    #[test]
    fn fails_1_1_3_and_is_nonholonomic() {
        let h = Hopper::default();
        let q = [0.2, 0.3, -0.1];
        let r = check_1_1_3(&h.constraints(), &q);
        // ∂A₁₃/∂l_l = 2m(l_u + l_l) = 1.6 while ∂A₁₂/∂φ = 0.
        assert!(!r.holds);
        assert!((r.max_asymmetry - 1.6).abs() < 1e-12, "{r:?}");
        assert_eq!(r.worst, Some((0, 1, 2)));
        assert!(frobenius_nonholonomic(&h.fields(), &q));
        let c = closure_rank(&h.fields(), &q, 3);
        assert_eq!((c.rank, c.degree_of_nonholonomy), (3, Some(2)));
        // [g1, g2] = −∂g1/∂l_l = (0, 0, 2mI(l_u + l_l)/(I + m(l_u + l_l)²)²).
        let g = h.fields();
        let b = eval_vec(&bracket(&g[0], &g[1]), &q);
        let expected = 2.0 * 1.0 * 0.8 / (1.0 + 0.64_f64).powi(2);
        assert!(b[0] == 0.0 && b[1] == 0.0 && (b[2] - expected).abs() < 1e-12, "{b:?}");
    }

    #[test]
    fn massless_leg_is_holonomic() {
        let h = Hopper::new(1.0, 0.0, 0.5).unwrap();
        let q = [0.2, 0.3, -0.1];
        assert!(check_1_1_3(&h.constraints(), &q).holds);
        assert!(!frobenius_nonholonomic(&h.fields(), &q));
    }

    #[test]
    fn bad_parameters_are_rejected() {
        assert!(Hopper::new(0.0, 1.0, 0.5).is_err());
        assert!(Hopper::new(1.0, -1.0, 0.5).is_err());
        assert!(Hopper::new(1.0, 1.0, f64::NAN).is_err());
    }
}
