//! The unicycle / UAV kinematic model (1.2.1) and its chained form (section 1.3).
//!
//! State q = (x, y, θ), inputs v₁ (forward speed), v₂ (turning rate).
//! Chained coordinates: z₁ = x, z₂ = tan θ, z₃ = y; inputs v₁ = u₁ sec θ, v₂ = u₂ cos²θ.
//! The transform is singular on θ = ±π/2 (mod π), reported as [`SimError::Singular`] when
//! |cos θ| < [`SINGULAR_COS`] = 1e-9. Its inverse returns θ = atan z₂ ∈ (−π/2, π/2): the
//! chart covers headings with cos θ > 0 (a heading θ + π has the same z₂ but the opposite
//! direction of travel).

use crate::sim::math::expr::{Expr, ExprVec};
use crate::sim::model::{ControlAffine, SINGULAR_COS};
use crate::sim::SimError;

/// The unicycle (1.2.1): ẋ = v₁ cos θ, ẏ = v₁ sin θ, θ̇ = v₂.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Unicycle;

/// cos θ, or `Singular` on θ = ±π/2 and `InvalidParameter` for a non-finite state.
fn checked_cos(q: &[f64; 3]) -> Result<f64, SimError> {
    checked_given_cos(q, q[2].cos())
}

/// [`checked_cos`] with cos θ given.
fn checked_given_cos(q: &[f64; 3], c: f64) -> Result<f64, SimError> {
    if q.iter().any(|v| !v.is_finite()) {
        return Err(SimError::invalid("q", "a finite unicycle state (x, y, θ)", format!("{q:?}")));
    }
    if c.abs() < SINGULAR_COS {
        return Err(SimError::Singular {
            what: "unicycle chained transform at θ = ±π/2 (|cos θ| < 1e-9)".into(),
            at: format!("θ = {}", q[2]),
        });
    }
    Ok(c)
}

/// Chained coordinates (section 1.3): z₁ = x, z₂ = tan θ, z₃ = y.
pub fn chained_from_unicycle(q: [f64; 3]) -> Result<[f64; 3], SimError> {
    let c = checked_cos(&q)?;
    Ok([q[0], q[2].sin() / c, q[1]])
}

/// [`chained_from_unicycle`] with `[sin θ, cos θ]` of `q` given: the same bits when they are the
/// library's.
pub fn chained_from_unicycle_at(q: [f64; 3], theta: [f64; 2]) -> Result<[f64; 3], SimError> {
    let c = checked_given_cos(&q, theta[1])?;
    Ok([q[0], theta[0] / c, q[1]])
}

/// The inputs of [`unicycle_inputs_from_chained`] at the pose whose chained coordinates are `z`,
/// without its angle: cos θ = 1/√(1 + z₂²) on the chart θ ∈ (−π/2, π/2).
pub fn unicycle_inputs_at_chained(z: [f64; 3], u: [f64; 2]) -> Result<[f64; 2], SimError> {
    if z.iter().chain(&u).any(|v| !v.is_finite()) {
        return Err(SimError::invalid("z", "a finite chained state and input", format!("{z:?}, {u:?}")));
    }
    let c = 1.0 / (1.0 + z[1] * z[1]).sqrt();
    if c < SINGULAR_COS {
        return Err(SimError::Singular {
            what: "unicycle chained transform at θ = ±π/2 (|cos θ| < 1e-9)".into(),
            at: format!("z = {z:?}"),
        });
    }
    Ok([u[0] / c, u[1] * c * c])
}

/// Inverse of [`chained_from_unicycle`]: x = z₁, y = z₃, θ = atan z₂ ∈ (−π/2, π/2).
pub fn unicycle_from_chained(z: [f64; 3]) -> [f64; 3] {
    [z[0], z[2], z[1].atan()]
}

/// Unicycle inputs from chained inputs (section 1.3): v₁ = u₁ sec θ, v₂ = u₂ cos²θ.
pub fn unicycle_inputs_from_chained(q: [f64; 3], u: [f64; 2]) -> Result<[f64; 2], SimError> {
    let c = checked_cos(&q)?;
    Ok([u[0] / c, u[1] * c * c])
}

/// Chained inputs from unicycle inputs: u₁ = v₁ cos θ, u₂ = v₂ sec²θ.
pub fn chained_inputs_from_unicycle(q: [f64; 3], v: [f64; 2]) -> Result<[f64; 2], SimError> {
    let c = checked_cos(&q)?;
    Ok([v[0] * c, v[1] / (c * c)])
}

impl ControlAffine for Unicycle {
    fn name(&self) -> &'static str {
        "unicycle"
    }

    fn state_names(&self) -> Vec<String> {
        vec!["x".into(), "y".into(), "theta".into()]
    }

    fn input_names(&self) -> Vec<String> {
        vec!["v1".into(), "v2".into()]
    }

    /// g₁ = (cos θ, sin θ, 0), g₂ = (0, 0, 1), (1.2.1).
    fn fields(&self) -> Vec<ExprVec> {
        let th = Expr::Var(2);
        vec![vec![th.clone().cos(), th.sin(), Expr::zero()], vec![Expr::zero(), Expr::zero(), Expr::one()]]
    }

    /// Aᵀ = [−sin θ, cos θ, 0] (no side slip), section 1.2.1.
    fn constraints(&self) -> Vec<ExprVec> {
        let th = Expr::Var(2);
        vec![vec![th.clone().sin().neg(), th.cos(), Expr::zero()]]
    }

    fn rhs(&self, q: &[f64], u: &[f64], dq: &mut [f64]) {
        let th = q.get(2).copied().unwrap_or(0.0);
        let v1 = u.first().copied().unwrap_or(0.0);
        let v2 = u.get(1).copied().unwrap_or(0.0);
        let (s, c) = th.sin_cos();
        for (d, val) in dq.iter_mut().zip([v1 * c, v1 * s, v2]) {
            *d = val;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::math::lie::{check_1_1_3, closure_rank, frobenius_nonholonomic};
    use crate::sim::math::ode::Rk4;
    use crate::sim::model::chained;
    use crate::sim::model::test_util::{assert_close, check_model_consistency, Rng};

    #[test]
    fn model_is_consistent() {
        let mut rng = Rng::new(21);
        for _ in 0..20 {
            let q = [rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0), rng.uniform(-7.0, 7.0)];
            check_model_consistency(&Unicycle, &q, &[rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)]);
        }
    }

    #[test]
    fn fails_1_1_3_and_is_nonholonomic() {
        let q = [0.3, -0.2, 0.8];
        let r = check_1_1_3(&Unicycle.constraints(), &q);
        assert!(!r.holds && r.max_asymmetry > 0.1, "{r:?}");
        assert!(frobenius_nonholonomic(&Unicycle.fields(), &q));
        assert_eq!(closure_rank(&Unicycle.fields(), &q, 4).rank, 3);
    }

    #[test]
    fn round_trips_are_identity() {
        let mut rng = Rng::new(1);
        for _ in 0..100 {
            let q = [rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0), rng.uniform(-1.5, 1.5)];
            let back = unicycle_from_chained(chained_from_unicycle(q).unwrap());
            assert_close(&back, &q, 1e-12, 0.0, "unicycle state round trip");
            let z = [rng.uniform(-5.0, 5.0), rng.uniform(-20.0, 20.0), rng.uniform(-5.0, 5.0)];
            let fwd = chained_from_unicycle(unicycle_from_chained(z)).unwrap();
            assert_close(&fwd, &z, 1e-12, 1e-12, "chained state round trip");
            let u = [rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0)];
            let uu = chained_inputs_from_unicycle(q, unicycle_inputs_from_chained(q, u).unwrap()).unwrap();
            assert_close(&uu, &u, 1e-12, 1e-12, "input round trip");
        }
    }

    #[test]
    fn singular_heading_is_an_error_not_nan() {
        for th in [std::f64::consts::FRAC_PI_2, -std::f64::consts::FRAC_PI_2, 3.0 * std::f64::consts::FRAC_PI_2] {
            let q = [0.0, 0.0, th];
            match chained_from_unicycle(q) {
                Err(SimError::Singular { what, .. }) => {
                    assert!(what.contains("θ = ±π/2"), "{what}")
                }
                other => panic!("expected Singular, got {other:?}"),
            }
            assert!(matches!(unicycle_inputs_from_chained(q, [1.0, 1.0]), Err(SimError::Singular { .. })));
            assert!(matches!(chained_inputs_from_unicycle(q, [1.0, 1.0]), Err(SimError::Singular { .. })));
        }
        assert!(matches!(chained_from_unicycle([f64::NAN, 0.0, 0.0]), Err(SimError::InvalidParameter { .. })));
        // Just outside the threshold still works and is finite.
        let z = chained_from_unicycle([0.0, 0.0, std::f64::consts::FRAC_PI_2 - 1e-6]).unwrap();
        assert!(z.iter().all(|v| v.is_finite()));
    }

    #[test]
    fn mapped_inputs_reproduce_the_chained_flow() {
        let u = |t: f64| [t.cos(), (2.0 * t).sin()];
        let q0 = [0.5, -0.3, 0.3];
        let z0 = chained_from_unicycle(q0).unwrap();
        let dt = 1e-3;
        let steps = 3000;
        let mut q = q0.to_vec();
        let mut z = z0.to_vec();
        let mut rk_q = Rk4::new(3);
        let mut rk_z = Rk4::new(3);
        let mut fq = |t: f64, q: &[f64], d: &mut [f64]| {
            // q stays off the singular set along this run (θ within about ±0.93 rad).
            let v = unicycle_inputs_from_chained([q[0], q[1], q[2]], u(t)).unwrap();
            Unicycle.rhs(q, &v, d);
        };
        let mut fz = |t: f64, z: &[f64], d: &mut [f64]| {
            let uu = u(t);
            chained::rhs(z, uu[0], uu[1], d);
        };
        for k in 0..steps {
            let t = k as f64 * dt;
            rk_q.step(&mut fq, t, &mut q, dt);
            rk_z.step(&mut fz, t, &mut z, dt);
        }
        let mapped = chained_from_unicycle([q[0], q[1], q[2]]).unwrap();
        assert_close(&mapped, &z, 1e-9, 0.0, "unicycle vs chained after 3 s");
        // The run did move: not a trivially satisfied comparison.
        assert!((z[1] - z0[1]).abs() > 0.01 || (z[0] - z0[0]).abs() > 0.01);
    }
}
