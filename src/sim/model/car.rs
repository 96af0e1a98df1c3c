//! The car-like robot (1.2.2) and the chained form of the rear-drive car (section 1.3).
//!
//! State q = (x, y, θ, φ): rear-axle midpoint, heading, steering angle. Inputs v₁ (driving
//! wheel speed), v₂ (steering rate).
//!
//! * Rear drive, as printed: ẋ = v₁ cos θ, ẏ = v₁ sin θ, θ̇ = v₁ tan φ / l, φ̇ = v₂.
//! * Front drive: ẋ = v₁ cos θ cos φ, ẏ = v₁ sin θ cos φ, θ̇ = v₁ sin φ / l, φ̇ = v₂.
//!   The text says only "tan φ / l is replaced by sin φ / l". Taken literally (keeping
//!   ẋ = v₁ cos θ) that model violates the printed front-wheel no-slip row (Aᵀ G ≠ 0: the row
//!   gives sin φ − sin φ cos φ). With v₁ the front-wheel speed the rear axle moves at v₁ cos φ,
//!   which is the model used here: its g₁ is cos φ times the rear-drive g₁, so both printed
//!   constraint rows hold for both drives (tested).
//!
//! Constraints (1.2.2), checked: rows [sin θ, −cos θ, 0, 0] (rear wheels do not slip) and
//! [sin(θ+φ), −cos(θ+φ), −l cos φ, 0] (front wheels do not slip) are correct as printed:
//! Aᵀ G = 0 for both drives.
//!
//! Chained form of the rear-drive car: z₁ = x, z₂ = tan φ / (l cos³θ), z₃ = tan θ, z₄ = y,
//! v₁ = u₁ / cos θ, v₂ = −(3 sin θ / (l cos²θ)) sin²φ u₁ + l cos³θ cos²φ u₂. The printed v₂
//! is correct: differentiating z₂ along the car gives
//! ż₂ = sec²φ v₂ / (l cos³θ) + 3 sin θ tan²φ u₁ / (l² cos⁵θ), and setting ż₂ = u₂ and solving
//! for v₂ gives exactly the printed formula (also verified symbolically in the tests).
//! Singular sets: θ = ±π/2 and φ = ±π/2, reported as [`SimError::Singular`] when the cosine
//! is below [`SINGULAR_COS`] = 1e-9 in magnitude.

use crate::sim::math::expr::{Expr, ExprVec};
use crate::sim::model::{ControlAffine, SINGULAR_COS};
use crate::sim::SimError;

/// Which axle drives the car.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Drive {
    /// Rear-wheel drive: v₁ is the rear-axle speed, θ̇ = v₁ tan φ / l.
    #[default]
    Rear,
    /// Front-wheel drive: v₁ is the front-wheel speed, θ̇ = v₁ sin φ / l.
    Front,
}

/// The car-like robot (1.2.2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Car {
    /// Distance l between the axles, in m (> 0); a longer car turns more slowly.
    pub wheelbase: f64,
    /// Which axle drives.
    pub drive: Drive,
}

impl Default for Car {
    /// A rear-drive car with a 1 m wheelbase.
    fn default() -> Self {
        Car { wheelbase: 1.0, drive: Drive::Rear }
    }
}

/// Checks that the wheelbase is finite and positive.
fn check_wheelbase(l: f64) -> Result<(), SimError> {
    if l.is_finite() && l > 0.0 {
        Ok(())
    } else {
        Err(SimError::invalid("wheelbase", "a finite wheelbase l > 0 (m)", l))
    }
}

impl Car {
    /// A car with the given wheelbase (m, > 0) and drive.
    pub fn new(wheelbase: f64, drive: Drive) -> Result<Self, SimError> {
        check_wheelbase(wheelbase)?;
        Ok(Car { wheelbase, drive })
    }
}

/// (cos θ, cos φ) after checking the state, the wheelbase and both singular sets.
fn checked_cosines(q: &[f64; 4], l: f64) -> Result<(f64, f64), SimError> {
    checked_given_cosines(q, l, q[2].cos(), q[3].cos())
}

/// [`checked_cosines`] with cos θ and cos φ of `q` given.
fn checked_given_cosines(q: &[f64; 4], l: f64, ct: f64, cp: f64) -> Result<(f64, f64), SimError> {
    check_wheelbase(l)?;
    if q.iter().any(|v| !v.is_finite()) {
        return Err(SimError::invalid("q", "a finite car state (x, y, θ, φ)", format!("{q:?}")));
    }
    if ct.abs() < SINGULAR_COS {
        return Err(SimError::Singular {
            what: "car chained transform at θ = ±π/2 (|cos θ| < 1e-9)".into(),
            at: format!("θ = {}", q[2]),
        });
    }
    if cp.abs() < SINGULAR_COS {
        return Err(SimError::Singular {
            what: "car chained transform at φ = ±π/2 (|cos φ| < 1e-9)".into(),
            at: format!("φ = {}", q[3]),
        });
    }
    Ok((ct, cp))
}

/// Chained coordinates of the rear-drive car: z = (x, tan φ/(l cos³θ), tan θ, y), section 1.3.
pub fn chained_from_car(q: [f64; 4], l: f64) -> Result<[f64; 4], SimError> {
    let (ct, cp) = checked_cosines(&q, l)?;
    let tan_phi = q[3].sin() / cp;
    Ok([q[0], tan_phi / (l * ct * ct * ct), q[2].sin() / ct, q[1]])
}

/// [`chained_from_car`] with `[sin θ, cos θ]` and `[sin φ, cos φ]` of `q` given (a loop that
/// has them from its integrator): the same numbers bit for bit when they are the library's.
pub fn chained_from_car_at(q: [f64; 4], l: f64, theta: [f64; 2], phi: [f64; 2]) -> Result<[f64; 4], SimError> {
    let (ct, cp) = checked_given_cosines(&q, l, theta[1], phi[1])?;
    let tan_phi = phi[0] / cp;
    Ok([q[0], tan_phi / (l * ct * ct * ct), theta[0] / ct, q[1]])
}

/// Inverse of [`chained_from_car`]: θ = atan z₃ ∈ (−π/2, π/2), φ = atan(l z₂ cos³θ).
pub fn car_from_chained(z: [f64; 4], l: f64) -> [f64; 4] {
    let th = z[2].atan();
    let c = th.cos();
    [z[0], z[3], th, (l * z[1] * c * c * c).atan()]
}

/// Rear-drive car inputs from chained inputs (section 1.3, correct as printed):
/// v₁ = u₁/cos θ, v₂ = −(3 sin θ/(l cos²θ)) sin²φ u₁ + l cos³θ cos²φ u₂.
pub fn car_inputs_from_chained(q: [f64; 4], u: [f64; 2], l: f64) -> Result<[f64; 2], SimError> {
    let (ct, cp) = checked_cosines(&q, l)?;
    let (st, sp) = (q[2].sin(), q[3].sin());
    let v1 = u[0] / ct;
    let v2 = -(3.0 * st / (l * ct * ct)) * sp * sp * u[0] + l * ct * ct * ct * cp * cp * u[1];
    Ok([v1, v2])
}

/// [`car_from_chained`] and [`car_inputs_from_chained`] in one pass, without sin/cos: on the chart
/// θ ∈ (−π/2, π/2) the identities cos θ = 1/√(1 + z3²), sin θ = z3 cos θ, tan φ = l z2 cos³θ,
/// cos²φ = 1/(1 + tan²φ) give the same numbers (to rounding) at a third of the cost. Used where a
/// scenario maps every step of a chained trajectory to a car.
pub fn car_and_inputs_from_chained(z: [f64; 4], u: [f64; 2], l: f64) -> Result<([f64; 4], [f64; 2]), SimError> {
    let v = car_inputs_at_chained(z, u, l)?;
    let ct = 1.0 / (1.0 + z[2] * z[2]).sqrt();
    let tan_phi = l * z[1] * ct * ct * ct;
    Ok(([z[0], z[3], z[2].atan(), tan_phi.atan()], v))
}

/// The car's inputs of [`car_and_inputs_from_chained`] alone (no pose, so no arctangent): the
/// inputs at the pose whose chained coordinates are `z`.
pub fn car_inputs_at_chained(z: [f64; 4], u: [f64; 2], l: f64) -> Result<[f64; 2], SimError> {
    check_wheelbase(l)?;
    if z.iter().chain(&u).any(|v| !v.is_finite()) {
        return Err(SimError::invalid("z", "a finite chained state and input", format!("{z:?}, {u:?}")));
    }
    let ct = 1.0 / (1.0 + z[2] * z[2]).sqrt();
    let st = z[2] * ct;
    let tan_phi = l * z[1] * ct * ct * ct;
    let cp2 = 1.0 / (1.0 + tan_phi * tan_phi);
    let sp2 = tan_phi * tan_phi * cp2;
    if ct < SINGULAR_COS || cp2 < SINGULAR_COS * SINGULAR_COS {
        return Err(SimError::Singular {
            what: "car chained transform at θ = ±π/2 or φ = ±π/2".into(),
            at: format!("z = {z:?}"),
        });
    }
    let v1 = u[0] / ct;
    let v2 = -(3.0 * st / (l * ct * ct)) * sp2 * u[0] + l * ct * ct * ct * cp2 * u[1];
    Ok([v1, v2])
}

/// Chained inputs from rear-drive car inputs, the inverse of [`car_inputs_from_chained`]:
/// u₁ = v₁ cos θ, u₂ = (v₂ + 3 sin θ sin²φ u₁/(l cos²θ)) / (l cos³θ cos²φ).
pub fn chained_inputs_from_car(q: [f64; 4], v: [f64; 2], l: f64) -> Result<[f64; 2], SimError> {
    let (ct, cp) = checked_cosines(&q, l)?;
    let (st, sp) = (q[2].sin(), q[3].sin());
    let u1 = v[0] * ct;
    let u2 = (v[1] + 3.0 * st * sp * sp * u1 / (l * ct * ct)) / (l * ct * ct * ct * cp * cp);
    Ok([u1, u2])
}

impl ControlAffine for Car {
    fn name(&self) -> &'static str {
        match self.drive {
            Drive::Rear => "car (rear drive)",
            Drive::Front => "car (front drive)",
        }
    }

    fn state_names(&self) -> Vec<String> {
        vec!["x".into(), "y".into(), "theta".into(), "phi".into()]
    }

    fn input_names(&self) -> Vec<String> {
        vec!["v1".into(), "v2".into()]
    }

    /// Rear: g₁ = (cos θ, sin θ, tan φ/l, 0); front: g₁ = (cos θ cos φ, sin θ cos φ, sin φ/l, 0); g₂ = e₄.
    fn fields(&self) -> Vec<ExprVec> {
        let (th, ph) = (Expr::Var(2), Expr::Var(3));
        let l = Expr::Const(self.wheelbase);
        let g1 = match self.drive {
            Drive::Rear => vec![th.clone().cos(), th.sin(), ph.tan() / l, Expr::zero()],
            Drive::Front => {
                vec![th.clone().cos() * ph.clone().cos(), th.sin() * ph.clone().cos(), ph.sin() / l, Expr::zero()]
            }
        };
        vec![g1, vec![Expr::zero(), Expr::zero(), Expr::zero(), Expr::one()]]
    }

    /// Rows [sin θ, −cos θ, 0, 0] and [sin(θ+φ), −cos(θ+φ), −l cos φ, 0] (1.2.2), both drives.
    fn constraints(&self) -> Vec<ExprVec> {
        let (th, ph) = (Expr::Var(2), Expr::Var(3));
        let sum = th.clone() + ph.clone();
        vec![
            vec![th.clone().sin(), th.cos().neg(), Expr::zero(), Expr::zero()],
            vec![sum.clone().sin(), sum.cos().neg(), (-self.wheelbase) * ph.cos(), Expr::zero()],
        ]
    }

    fn rhs(&self, q: &[f64], u: &[f64], dq: &mut [f64]) {
        let th = q.get(2).copied().unwrap_or(0.0);
        let ph = q.get(3).copied().unwrap_or(0.0);
        let v1 = u.first().copied().unwrap_or(0.0);
        let v2 = u.get(1).copied().unwrap_or(0.0);
        let (st, ct) = th.sin_cos();
        let vals = match self.drive {
            Drive::Rear => [v1 * ct, v1 * st, v1 * ph.tan() / self.wheelbase, v2],
            Drive::Front => {
                let (sp, cp) = ph.sin_cos();
                [v1 * ct * cp, v1 * st * cp, v1 * sp / self.wheelbase, v2]
            }
        };
        for (d, val) in dq.iter_mut().zip(vals) {
            *d = val;
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn one_pass_transform_matches_the_separate_ones() {
        let mut rng = crate::sim::model::test_util::Rng::new(7);
        for _ in 0..500 {
            let z = [rng.uniform(-3.0, 3.0), rng.uniform(-2.0, 2.0), rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0)];
            let u = [rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0)];
            let l = rng.uniform(0.5, 4.0);
            let q = car_from_chained(z, l);
            let v = car_inputs_from_chained(q, u, l).unwrap();
            let (q2, v2) = car_and_inputs_from_chained(z, u, l).unwrap();
            for k in 0..4 {
                assert!((q[k] - q2[k]).abs() <= 1e-12 * (1.0 + q[k].abs()), "{q:?} {q2:?}");
            }
            for k in 0..2 {
                assert!((v[k] - v2[k]).abs() <= 1e-10 * (1.0 + v[k].abs()), "{v:?} {v2:?}");
            }
        }
        assert!(car_and_inputs_from_chained([0.0, 0.0, 1e12, 0.0], [1.0, 0.0], 1.0).is_err());
        assert!(car_and_inputs_from_chained([0.0, f64::NAN, 0.0, 0.0], [1.0, 0.0], 1.0).is_err());
    }

    use super::*;
    use crate::sim::math::expr::{eval_vec, var};
    use crate::sim::math::lie::{check_1_1_3, closure_rank, frobenius_nonholonomic};
    use crate::sim::math::ode::Rk4;
    use crate::sim::model::chained;
    use crate::sim::model::test_util::{assert_close, check_model_consistency, Rng};

    const L: f64 = 0.5;

    fn random_q(rng: &mut Rng) -> [f64; 4] {
        [rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0), rng.uniform(-1.4, 1.4), rng.uniform(-1.4, 1.4)]
    }

    #[test]
    fn printed_constraints_annihilate_both_drives() {
        let mut rng = Rng::new(17);
        for drive in [Drive::Rear, Drive::Front] {
            let car = Car::new(L, drive).unwrap();
            for _ in 0..20 {
                let q = random_q(&mut rng);
                check_model_consistency(&car, &q, &[rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)]);
            }
        }
    }

    #[test]
    fn literal_front_drive_reading_violates_front_no_slip_row() {
        // ẋ = v1 cos θ, ẏ = v1 sin θ, θ̇ = v1 sin φ / l: row 2 · g1 = sin φ − sin φ cos φ ≠ 0.
        let (th, ph) = (0.3_f64, 0.6_f64);
        let g1 = [th.cos(), th.sin(), ph.sin() / L, 0.0];
        let car = Car::new(L, Drive::Front).unwrap();
        let row = eval_vec(&car.constraints()[1], &[0.0, 0.0, th, ph]);
        let dot: f64 = row.iter().zip(&g1).map(|(a, b)| a * b).sum();
        assert!((dot - (ph.sin() - ph.sin() * ph.cos())).abs() < 1e-12);
        assert!(dot.abs() > 0.05);
    }

    #[test]
    fn both_drives_fail_1_1_3_and_are_nonholonomic() {
        let q = [0.1, 0.2, 0.7, 0.3];
        for drive in [Drive::Rear, Drive::Front] {
            let car = Car::new(L, drive).unwrap();
            assert!(!check_1_1_3(&car.constraints(), &q).holds, "{drive:?}");
            assert!(frobenius_nonholonomic(&car.fields(), &q), "{drive:?}");
            let r = closure_rank(&car.fields(), &q, 4);
            assert_eq!((r.rank, r.degree_of_nonholonomy), (4, Some(3)), "{drive:?}");
        }
    }

    #[test]
    fn bad_wheelbase_is_rejected() {
        for l in [0.0, -1.0, f64::NAN] {
            assert!(matches!(Car::new(l, Drive::Rear), Err(SimError::InvalidParameter { .. })));
            assert!(matches!(chained_from_car([0.0; 4], l), Err(SimError::InvalidParameter { .. })));
        }
    }

    #[test]
    fn round_trips_are_identity() {
        let mut rng = Rng::new(29);
        for _ in 0..100 {
            let q = random_q(&mut rng);
            let back = car_from_chained(chained_from_car(q, L).unwrap(), L);
            assert_close(&back, &q, 1e-12, 0.0, "car state round trip");
            let z = [rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0)];
            let fwd = chained_from_car(car_from_chained(z, L), L).unwrap();
            assert_close(&fwd, &z, 1e-12, 1e-12, "chained state round trip");
            // Inputs: away from the singular sets (near them the map v ↦ u is ill-conditioned,
            // l cos³θ cos²φ → 0, and round trips lose digits to cancellation).
            let q = [q[0], q[1], rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)];
            let u = [rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0)];
            let uu = chained_inputs_from_car(q, car_inputs_from_chained(q, u, L).unwrap(), L).unwrap();
            assert_close(&uu, &u, 1e-12, 1e-12, "input round trip");
        }
    }

    #[test]
    fn printed_v2_makes_z_follow_the_chained_form() {
        // Symbolic: ż = (∂z/∂q) G(q) v(q, u) with the printed v, u1 = q4 and u2 = q5 as variables.
        let (x, y, th, ph, u1, u2) = (var(0), var(1), var(2), var(3), var(4), var(5));
        let z = [x, ph.clone().tan() / (L * th.clone().cos().powi(3)), th.clone().tan(), y];
        let v1 = u1.clone() / th.clone().cos();
        let v2 = -(3.0 * th.clone().sin() / (L * th.clone().cos().powi(2))) * ph.clone().sin().powi(2) * u1.clone()
            + L * th.clone().cos().powi(3) * ph.clone().cos().powi(2) * u2.clone();
        let car = Car::new(L, Drive::Rear).unwrap();
        let g = car.fields();
        let qdot: Vec<Expr> = (0..4).map(|k| g[0][k].clone() * v1.clone() + g[1][k].clone() * v2.clone()).collect();
        let zdot: Vec<Expr> =
            z.iter().map(|zi| (0..4).fold(Expr::zero(), |acc, j| acc + zi.diff(j) * qdot[j].clone())).collect();
        let mut rng = Rng::new(31);
        for _ in 0..50 {
            let q = random_q(&mut rng);
            let p = [q[0], q[1], q[2], q[3], rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0)];
            let zq: Vec<f64> = z.iter().map(|e| e.eval(&p)).collect();
            let expected = [p[4], p[5], zq[1] * p[4], zq[2] * p[4]];
            let got: Vec<f64> = zdot.iter().map(|e| e.eval(&p)).collect();
            assert_close(&got, &expected, 1e-9, 1e-9, "ż along the car with the printed v");
            // The numeric input map agrees with the symbolic one.
            let v = car_inputs_from_chained(q, [p[4], p[5]], L).unwrap();
            assert!((v[0] - v1.eval(&p)).abs() < 1e-12 * (1.0 + v[0].abs()));
            assert!((v[1] - v2.eval(&p)).abs() < 1e-12 * (1.0 + v[1].abs()));
        }
    }

    #[test]
    fn singular_sets_are_errors_not_nan() {
        use std::f64::consts::FRAC_PI_2;
        for q in [[0.0, 0.0, FRAC_PI_2, 0.1], [0.0, 0.0, -FRAC_PI_2, 0.1]] {
            match chained_from_car(q, L) {
                Err(SimError::Singular { what, .. }) => {
                    assert!(what.contains("θ = ±π/2"), "{what}")
                }
                other => panic!("expected Singular, got {other:?}"),
            }
            assert!(matches!(car_inputs_from_chained(q, [1.0, 1.0], L), Err(SimError::Singular { .. })));
            assert!(matches!(chained_inputs_from_car(q, [1.0, 1.0], L), Err(SimError::Singular { .. })));
        }
        for q in [[0.0, 0.0, 0.2, FRAC_PI_2], [0.0, 0.0, 0.2, -FRAC_PI_2]] {
            match chained_from_car(q, L) {
                Err(SimError::Singular { what, .. }) => {
                    assert!(what.contains("φ = ±π/2"), "{what}")
                }
                other => panic!("expected Singular, got {other:?}"),
            }
            assert!(matches!(chained_inputs_from_car(q, [1.0, 1.0], L), Err(SimError::Singular { .. })));
        }
    }

    #[test]
    fn mapped_inputs_reproduce_the_chained_flow() {
        let u = |t: f64| [t.cos(), (2.0 * t).sin()];
        let car = Car::new(L, Drive::Rear).unwrap();
        let q0 = [0.2, -0.1, 0.2, 0.1];
        let z0 = chained_from_car(q0, L).unwrap();
        let dt = 1e-3;
        let mut q = q0.to_vec();
        let mut z = z0.to_vec();
        let (mut rk_q, mut rk_z) = (Rk4::new(4), Rk4::new(4));
        let mut fq = |t: f64, q: &[f64], d: &mut [f64]| {
            // Off the singular sets along this run (|θ| < 0.7, |φ| < 0.6).
            let v = car_inputs_from_chained([q[0], q[1], q[2], q[3]], u(t), L).unwrap();
            car.rhs(q, &v, d);
        };
        let mut fz = |t: f64, z: &[f64], d: &mut [f64]| {
            let uu = u(t);
            chained::rhs(z, uu[0], uu[1], d);
        };
        for k in 0..3000 {
            let t = k as f64 * dt;
            rk_q.step(&mut fq, t, &mut q, dt);
            rk_z.step(&mut fz, t, &mut z, dt);
        }
        let mapped = chained_from_car([q[0], q[1], q[2], q[3]], L).unwrap();
        assert_close(&mapped, &z, 1e-9, 0.0, "car vs chained after 3 s");
        assert!((z[1] - z0[1]).abs() > 0.01);
    }
}
