//! The reference a vehicle tracks, in the vehicle's convention ([`ReferenceSample`]): anything
//! that gives one at time t ([`AuvReference`]), the reference along a path with its derivatives
//! ([`reference_from_path`]), a plan of section 6.2 as one, and a mission's plans one after the
//! other ([`Schedule`]).

use serde::Serialize;

use crate::sim::math::dual::Dual;
use crate::sim::model::auv_kinematics::{s2_inv, PITCH_GUARD};
use crate::sim::plan::auv_poly::Plan;
use crate::sim::SimError;

/// The reference at one time, in the vehicle's convention (θ > 0 nose up, `ż = −v sin θ`).
///
/// It must be feasible for (6.4.1): `ẋ̄_d = S1(θ̄_d) v_d` and `θ̄̇_d = S2(θ̄_d) ω̄_d`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct ReferenceSample {
    /// `x̄_d = (x_d, y_d, z_d)`, m.
    pub position: [f64; 3],
    /// `ẋ̄_d`, m/s.
    pub velocity: [f64; 3],
    /// `θ̄_d = (φ_d, θ_d, ψ_d)`, rad.
    pub angles: [f64; 3],
    /// `θ̄̇_d`, rad/s.
    pub angle_rates: [f64; 3],
    /// `θ̄̈_d`, rad/s².
    pub angle_accels: [f64; 3],
    /// `u1d = v_d`, m/s.
    pub speed: f64,
    /// `u̇1d`, m/s².
    pub speed_rate: f64,
    /// `u2d = ω̄_d = S2⁻¹(θ̄_d) θ̄̇_d`, rad/s.
    pub body_rates: [f64; 3],
}

/// A reference trajectory for the tracker: anything that gives a [`ReferenceSample`] at time t.
pub trait AuvReference {
    /// The reference at `t`; errors where it is singular (vertical motion, θ = ±π/2).
    fn sample(&self, t: f64) -> Result<ReferenceSample, SimError>;
}

impl<T: AuvReference + ?Sized> AuvReference for &T {
    fn sample(&self, t: f64) -> Result<ReferenceSample, SimError> {
        (**self).sample(t)
    }
}

/// The reference along a path `p(t)` given with its first three derivatives, and a roll
/// `(φ, φ̇, φ̈)`: `ψ = atan2(ẏ, ẋ)` (6.2.7), `θ = atan2(−ż, √(ẋ² + ẏ²))` ((6.2.8) in the vehicle's
/// sign), `v = |ṗ|` (6.2.4), `ω̄ = S2⁻¹(θ̄) θ̄̇` (6.2.5), with their time derivatives.
///
/// Errors with [`SimError::Singular`] when the path is vertical or its pitch within
/// [`PITCH_GUARD`] of ±π/2.
pub fn reference_from_path(
    p: [f64; 3],
    dp: [f64; 3],
    ddp: [f64; 3],
    dddp: [f64; 3],
    roll: [f64; 3],
) -> Result<ReferenceSample, SimError> {
    let vel = [Dual::new(dp[0], ddp[0]), Dual::new(dp[1], ddp[1]), Dual::new(dp[2], ddp[2])];
    let acc = [Dual::new(ddp[0], dddp[0]), Dual::new(ddp[1], dddp[1]), Dual::new(ddp[2], dddp[2])];
    let h2 = vel[0] * vel[0] + vel[1] * vel[1];
    let v2 = h2 + vel[2] * vel[2];
    let theta = (-dp[2]).atan2(h2.value.sqrt());
    let regular = h2.value > 0.0 && theta.abs() < std::f64::consts::FRAC_PI_2 - PITCH_GUARD;
    if !regular {
        return Err(SimError::Singular {
            what: "vertical reference motion: θ = ±π/2 (Assumption 3)".into(),
            at: format!("ṗ = {dp:?}"),
        });
    }
    let h = h2.sqrt();
    let v = v2.sqrt();
    let psi_dot = (vel[0] * acc[1] - vel[1] * acc[0]) / h2; // d/dt atan2(ẏ, ẋ)
    let h_dot = (vel[0] * acc[0] + vel[1] * acc[1]) / h;
    let theta_dot = (vel[2] * h_dot - acc[2] * h) / v2; // d/dt atan2(−ż, h)
    let (sf, cf) = roll[0].sin_cos();
    let (st, ct) = (-dp[2] / v.value, h.value / v.value);
    let rates = [roll[1], theta_dot.value, psi_dot.value];
    Ok(ReferenceSample {
        position: p,
        velocity: dp,
        angles: [roll[0], theta, dp[1].atan2(dp[0])],
        angle_rates: rates,
        angle_accels: [roll[2], theta_dot.deriv, psi_dot.deriv],
        speed: v.value,
        speed_rate: v.deriv,
        body_rates: s2_inv(sf, cf, st, ct, rates),
    })
}

/// Value and first three derivatives of the polynomial with coefficients `c` (lowest first) at `t`.
fn poly_derivs3(c: &[f64], t: f64) -> [f64; 4] {
    let mut b = [0.0; 4];
    for &ck in c.iter().rev() {
        b[3] = b[3] * t + b[2];
        b[2] = b[2] * t + b[1];
        b[1] = b[1] * t + b[0];
        b[0] = b[0] * t + ck;
    }
    [b[0], b[1], 2.0 * b[2], 6.0 * b[3]]
}

/// The plan's position and its first three time derivatives at `t ∈ [t0, tf]`, (6.2.2):
/// `x(t)`, `y(x(t)) = f2 + b4 f1`, `z(t) = f4 + c4 f3` (chain rule through y(x)). Allocation-free.
fn plan_path(plan: &Plan, t: f64) -> [[f64; 3]; 4] {
    let f = &plan.family;
    let xs = poly_derivs3(f.x_of_t.coeffs(), t);
    let (f1, f2) = (poly_derivs3(f.f1.coeffs(), xs[0]), poly_derivs3(f.f2.coeffs(), xs[0]));
    let (f3, f4) = (poly_derivs3(f.f3.coeffs(), t), poly_derivs3(f.f4.coeffs(), t));
    let y: [f64; 4] = std::array::from_fn(|i| f2[i] + plan.b4 * f1[i]); // y and its x-derivatives
    let z: [f64; 4] = std::array::from_fn(|i| f4[i] + plan.c4 * f3[i]);
    let (x1, x2, x3) = (xs[1], xs[2], xs[3]);
    [
        [xs[0], y[0], z[0]],
        [x1, y[1] * x1, z[1]],
        [x2, y[2] * x1 * x1 + y[1] * x2, z[2]],
        [x3, y[3] * x1 * x1 * x1 + 3.0 * y[2] * x1 * x2 + y[1] * x3, z[3]],
    ]
}

/// A plan of section 6.2 as a reference. Outside `[t0, tf]` it continues along the end tangent at
/// the end speed (straight, ω = 0 apart from the roll decay (6.2.6)), so a mission may run past `tf`.
impl AuvReference for Plan {
    fn sample(&self, t: f64) -> Result<ReferenceSample, SimError> {
        let tc = t.clamp(self.t0(), self.tf());
        let [mut p, dp, mut ddp, mut dddp] = plan_path(self, tc);
        if t != tc {
            for i in 0..3 {
                p[i] += dp[i] * (t - tc);
            }
            ddp = [0.0; 3];
            dddp = [0.0; 3];
        }
        let (phi, k) = (self.roll(t), self.roll_gain);
        reference_from_path(p, dp, ddp, dddp, [phi, -k * phi, k * k * phi])
    }
}

/// A mission: references that take over at given times (a replan switches to a new plan from its
/// start time on). Each segment is active from its time until the next one's.
#[derive(Debug, Clone, PartialEq)]
pub struct Schedule<Ref> {
    /// `(t_from, reference)`, in increasing `t_from`; before the first time the first one is used.
    pub segments: Vec<(f64, Ref)>,
}

impl<Ref: AuvReference> Schedule<Ref> {
    /// A mission that starts with `first`.
    pub fn new(first: Ref) -> Self {
        Schedule { segments: vec![(f64::NEG_INFINITY, first)] }
    }

    /// Switches to `next` from `t_from` on; errors unless `t_from` is later than the last switch.
    pub fn switch_at(&mut self, t_from: f64, next: Ref) -> Result<(), SimError> {
        let last = self.segments.last().map_or(f64::NEG_INFINITY, |s| s.0);
        if !(t_from.is_finite() && t_from > last) {
            return Err(SimError::invalid("t_from", &format!("a finite time after the last switch ({last})"), t_from));
        }
        self.segments.push((t_from, next));
        Ok(())
    }

    /// The reference active at `t`.
    pub fn active(&self, t: f64) -> Option<&Ref> {
        let i = self.segments.partition_point(|s| s.0 <= t);
        self.segments.get(i.saturating_sub(1)).map(|s| &s.1)
    }
}

impl<Ref: AuvReference> AuvReference for Schedule<Ref> {
    fn sample(&self, t: f64) -> Result<ReferenceSample, SimError> {
        match self.active(t) {
            Some(r) => r.sample(t),
            None => Err(SimError::NoSolution("an empty schedule has no reference".into())),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::math::poly::Poly;

    #[test]
    fn poly_derivs3_matches_poly_derivatives() {
        let p = Poly::new(vec![0.3, -1.2, 0.7, 2.5, -0.4]);
        let (d1, d2) = (p.derivative(), p.derivative().derivative());
        for t in [-2.0, 0.0, 0.7, 3.1] {
            let got = poly_derivs3(p.coeffs(), t);
            let want = [p.eval(t), d1.eval(t), d2.eval(t), d2.derivative().eval(t)];
            for i in 0..4 {
                assert!((got[i] - want[i]).abs() < 1e-9 * want[i].abs().max(1.0), "{i}: {got:?} vs {want:?}");
            }
        }
    }
}
