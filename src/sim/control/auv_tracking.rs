//! Section 6.4: torque-level tracking of the planned 3D trajectories by the NPS AUV II.
//!
//! # The two steps
//!
//! 1. The kinematic law (6.4.5) on the error model (6.4.4) gives the speed `u1 = v_d` and body
//!    rates `u2 = ω̄_d` that would drive the kinematic errors to zero (`x̄_e = Rᵀ(θ̄)(x̄_d − x̄)`,
//!    `θ̄_e = θ̄_d − θ̄`, Lyapunov function `V = ½|x̄_e|² + k̄ᵀ f(θ̄_e)`).
//! 2. The backstepping law (6.4.8) makes the dynamic model track them: `τ_v = v̇_d − h1 v_e + τ′_v`,
//!    `τ_y = ω̇ʸ_d − h2 ωʸ_e + τ′_y`, `τ_z = ω̇ᶻ_d − h3 ωᶻ_e + τ′_z` with the supplemental terms of
//!    section 6.4.2, mapped to `T, δs = −δb, δr` through the partial linearisation (6.4.7).
//!
//! `v̇_d, ω̄̇_d` are the time derivatives of (6.4.5) along the motion. They are computed exactly by
//! forward-mode differentiation ([`Dual`] numbers): every quantity of (6.4.5) carries its
//! time derivative, seeded with the vehicle's kinematic rates (6.1.1)–(6.1.2) and the reference's
//! rates ([`ReferenceSample`]).
//!
//! # Readings
//!
//! - **Pitch sign.** The vehicle is simulated in the convention of (6.1.1) as printed (θ > 0 nose
//!   up, `ż = −v sin θ`; see [`crate::sim::model::nps_auv`]), in which `R(θ̄)` and the proof of
//!   (6.4.5) are written. A [`Plan`] of section 6.2 is followed as a *path*: its position and
//!   derivatives are used as they are, and the reference attitude is rebuilt from them in the
//!   vehicle's convention, `ψ_d = atan2(ẏ, ẋ)`, `θ_d = atan2(−ż, √(ẋ² + ẏ²))` (= `−σ θ_plan`, the
//!   plan's (6.2.8) with its [`PitchSign`] undone), `φ_d` = the plan's roll (6.2.6). So the
//!   reference is the plan's pose with θ negated for [`PitchSign::NoseDown`] and unchanged for
//!   [`PitchSign::NoseUp`] (tested). [`plan_pitch`] converts a recorded θ back to the plan's sign.
//! - **(6.4.3) and `u2`.** With a feasible reference `S2(θ̄_d) u2d = θ̄̇_d`, so (6.4.5) is
//!   `u2 = S2⁻¹(θ̄)(θ̄̇_d + q + p)` exactly; `S2⁻¹` has no singularity (it is the matrix of
//!   [`crate::sim::plan::auv_poly::Plan::controls`]), only `S2` does.
//! - **(6.4.7) as printed is garbled**: δs appears on both sides and the factor `1/(r3 v²)(M_ds − 2M_db)`
//!   multiplies instead of dividing. We use the exact inverse of (6.4.6) with `δb = −δs`:
//!   `δs = [I′_y τ_y − (r5 M_ωxωz + I_z − I_x) ωx ωz − r4 M_vωy v ωy − z_CB B sin θ] / (r3 v² (M_ds − 2 M_db))`,
//!   `δr = [I′_z τ_z − (r5 N_ωxωy + I_x − I_y) ωx ωy − r4 N_ωz v ωz] / (r3 v² N_dr)`,
//!   `T = −r2 X_vv v|v| + (m − r3 X_v̇) τ_v`.
//! - **Low speed.** The planes and the rudder act through `v²`, so (6.4.7) divides by `v²`. Below
//!   [`TrackingParams::speed_floor`] the division uses the floor instead: the surfaces are commanded
//!   as if the vehicle moved at the floor speed (then clipped at their limits); at rest they do
//!   nothing, as in the model.
//! - **γ** is not given in section 6.4.3 ("chosen appropriately"); the default is 0.5 (see
//!   [`TrackingParams`]). The other gains are the text's, `k1 = k2 = k3 = 1`, `h1 = h2 = h3 = 5`.
//! - **The weight of the position error.** `V = ½|x̄_e|² + k̄ᵀf(θ̄_e)` adds m² to a pure number, so
//!   it carries an implicit weight of 1 m⁻². We make it `1/ℓ²` ([`TrackingParams::position_scale`])
//!   and let the position pull saturate at a radius L ([`TrackingParams::position_saturation`],
//!   a Huber-shaped V); both leave the proof of (6.4.5) and (6.4.8) intact (x̄_e enters only as
//!   `∂V/∂x̄_e`). [`TrackingParams::printed`] is the text's law (ℓ = 1 m, L = ∞): it tracks from
//!   1 cm but, under ±20° planes, swings into a growing bang-bang oscillation from 10 cm and pitches
//!   the 6.4.3 vehicle through θ = −π/2 (tested); the defaults ℓ = 7 m, L = 10 m track the scene.
//! - **Sampling.** The controller is evaluated once per step and its (saturated) output held over
//!   the RK4 step, as a digital controller at `1/dt` would.
//! - **Roll** is not actuated ((6.4.6) has no roll input); its error is only bounded ((6.4.9)).

use serde::{Deserialize, Serialize};

use crate::sim::math::dual::Dual;
use crate::sim::model::auv_kinematics::{
    check_pitch, kinematics_with_attitude, plan_pitch, s2_inv, Attitude, AuvControls, PitchSign, PITCH_GUARD,
};
use crate::sim::model::nps_auv::{
    Actuators, AuvState, NpsAuv, Saturation, P, PHI, PSI, Q, R, STATE_NAMES, THETA, U, X, Y, Z,
};
use crate::sim::params::{check_ranges, ParamMeta, ParamVisitor, Tunable};
use crate::sim::plan::auv_poly::{Boundary, Plan};
use crate::sim::run::Run;
use crate::sim::SimError;

/// Gains of (6.4.5) and (6.4.8), and the low-speed guard of (6.4.7).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrackingParams {
    /// k1 of (6.4.5): roll error gain, 1/s (the text: 1).
    pub k1: f64,
    /// k2 of (6.4.5): pitch error gain, 1/s (1).
    pub k2: f64,
    /// k3 of (6.4.5): yaw error gain, 1/s (1).
    pub k3: f64,
    /// γ of (6.4.5): `u1 = u1d cos ψe cos θe + γ² x_e`, 1/√s. Not given by the text; 0.5 lets the
    /// 6.4.3 vehicle, 26 m ahead of the plan's start, wait for it rather than back up at speed.
    pub gamma: f64,
    /// h1 of (6.4.8): surge speed error gain, 1/s (5).
    pub h1: f64,
    /// h2 of (6.4.8): pitch rate error gain, 1/s (5).
    pub h2: f64,
    /// h3 of (6.4.8): yaw rate error gain, 1/s (5).
    pub h3: f64,
    /// Length ℓ weighting the position error in `V = |x̄_e|²/(2ℓ²) + k̄ᵀ f(θ̄_e)`, m: `q` of (6.4.5)
    /// and τ′_v scale with `1/ℓ²`. The text's V adds m² to a pure number, i.e. ℓ = 1 m. Linearised,
    /// the lateral loop is `s² + k3 s + u1d²/(k3 ℓ²)`: with ℓ = 1 m, ω_n = 5 rad/s and ζ = 0.1 at
    /// 5 m/s, which ±20° fins follow only for centimetre errors (tested); ℓ = 7 m (default) gives
    /// ω_n = 0.5–0.7 rad/s, ζ = 1–0.7 over the plan's 3.5–5 m/s.
    pub position_scale: f64,
    /// Radius L at which the position error's pull saturates, m: V's position term is
    /// `H_L(|x̄_e|)/ℓ²` with `H_L(r) = r²/2` for `r ≤ L` and `L r − L²/2` beyond (Huber), so x̄_e
    /// enters (6.4.5) and τ′_v as `σ = x̄_e min(1, L/|x̄_e|)`. The proof of (6.4.5) is unchanged
    /// (σ ∥ x̄_e, so σ ⊥ u2 × x̄_e); the text's law is L = ∞ (any L ≥ 1e6 here). The default 10 m
    /// bounds the attitude the law asks for far from the plan (`|sin θe| ≲ L u1d/(k ℓ²) ≈ 1`), which
    /// otherwise pitches the 6.4.3 vehicle through θ = −π/2.
    pub position_saturation: f64,
    /// Speed below which (6.4.7) divides by this speed squared instead of v², m/s.
    pub speed_floor: f64,
}

impl Default for TrackingParams {
    fn default() -> Self {
        TrackingParams {
            k1: 1.0,
            k2: 1.0,
            k3: 1.0,
            gamma: 0.5,
            h1: 5.0,
            h2: 5.0,
            h3: 5.0,
            position_scale: 7.0,
            position_saturation: 10.0,
            speed_floor: 0.5,
        }
    }
}

impl Tunable for TrackingParams {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        v.real(ParamMeta::positive("k1", "1/s", 0.0, 100.0, "roll error gain k1 of (6.4.5)"), &mut self.k1);
        v.real(ParamMeta::positive("k2", "1/s", 0.0, 100.0, "pitch error gain k2 of (6.4.5)"), &mut self.k2);
        v.real(ParamMeta::positive("k3", "1/s", 0.0, 100.0, "yaw error gain k3 of (6.4.5)"), &mut self.k3);
        v.real(
            ParamMeta::positive("gamma", "1/√s", 0.0, 10.0, "γ of (6.4.5): u1 gains γ² x_e").labelled("γ"),
            &mut self.gamma,
        );
        v.real(ParamMeta::positive("h1", "1/s", 0.0, 1000.0, "speed error gain h1 of (6.4.8)"), &mut self.h1);
        v.real(ParamMeta::positive("h2", "1/s", 0.0, 1000.0, "pitch rate error gain h2 of (6.4.8)"), &mut self.h2);
        v.real(ParamMeta::positive("h3", "1/s", 0.0, 1000.0, "yaw rate error gain h3 of (6.4.8)"), &mut self.h3);
        v.real(
            ParamMeta::positive("position_scale", "m", 0.0, 1e4, "ℓ weighting |x_e|²/(2ℓ²) in V: q of (6.4.5) ∝ 1/ℓ²")
                .labelled("ℓ"),
            &mut self.position_scale,
        );
        v.real(
            ParamMeta::positive(
                "position_saturation",
                "m",
                0.0,
                1e6,
                "radius L where the position error's pull saturates",
            )
            .labelled("L"),
            &mut self.position_saturation,
        );
        v.real(
            ParamMeta::positive("speed_floor", "m/s", 0.0, 10.0, "floor on v in the 1/v² of (6.4.7)"),
            &mut self.speed_floor,
        );
    }
}

impl TrackingParams {
    /// The law exactly as printed: the default gains (the text's k and h, γ = 0.5) with ℓ = 1 m, L = ∞.
    pub fn printed() -> Self {
        TrackingParams { position_scale: 1.0, position_saturation: 1e6, ..Default::default() }
    }

    /// Checks every field against its range; the first violation as an error naming the field.
    pub fn validate(&self) -> Result<(), SimError> {
        let mut copy = *self;
        match check_ranges(&mut copy).into_iter().next() {
            Some((name, expected, got)) => Err(SimError::invalid(&name, &expected, got)),
            None => Ok(()),
        }
    }
}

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

/// The output of the kinematic law (6.4.5) with its time derivative, and the errors of (6.4.4).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct KinematicCommand {
    /// `u1 = v_d`, m/s.
    pub speed: f64,
    /// `v̇_d`, m/s².
    pub speed_rate: f64,
    /// `u2 = ω̄_d`, rad/s.
    pub rates: [f64; 3],
    /// `ω̄̇_d`, rad/s².
    pub rates_rate: [f64; 3],
    /// `x̄_e = Rᵀ(θ̄)(x̄_d − x̄)`, m (body frame).
    pub body_error: [f64; 3],
    /// `θ̄_e = θ̄_d − θ̄`, wrapped to (−π, π], rad.
    pub angle_error: [f64; 3],
    /// `∂V/∂x̄_e = σ/ℓ²` (σ: the error saturated at radius L), 1/m.
    pub error_gradient: [f64; 3],
    /// `p = (k1 sin φe, k2 sin θe, k3 sin ψe)` of (6.4.5), rad/s.
    pub p: [f64; 3],
    /// `V = ½|x̄_e|² + Σ k_i (1 − cos θ̄_e,i)`.
    pub lyapunov: f64,
}

/// The kinematic tracking law (6.4.5) at pose `q`, moving with speed `v` and body rates `w`
/// (used only to differentiate the law in time), against the reference `r`.
pub fn kinematic_control(
    params: &TrackingParams,
    q: &[f64; 6],
    v: f64,
    w: [f64; 3],
    r: &ReferenceSample,
) -> Result<KinematicCommand, SimError> {
    kinematic_control_at(params, q, v, w, r, &Attitude::of_angles(q[3], q[4], q[5]))
}

/// [`kinematic_control`] with the sines and cosines of `q`'s angles given (`att`).
fn kinematic_control_at(
    params: &TrackingParams,
    q: &[f64; 6],
    v: f64,
    w: [f64; 3],
    r: &ReferenceSample,
    att: &Attitude,
) -> Result<KinematicCommand, SimError> {
    // (6.1.1)–(6.1.2) in the vehicle's convention (ż = −v sin θ).
    let controls = AuvControls { v, wx: w[0], wy: w[1], wz: w[2] };
    let dq = kinematics_with_attitude(q, &controls, PitchSign::NoseUp, att)?;
    let qd: [Dual; 6] = std::array::from_fn(|i| Dual::new(q[i], dq[i]));
    let (sf, cf) = Dual::sin_cos_of(att.phi, dq[3]);
    let (st, ct) = Dual::sin_cos_of(att.theta, dq[4]);
    let (sp, cp) = Dual::sin_cos_of(att.psi, dq[5]);
    // x̄_e = Rᵀ(θ̄)(x̄_d − x̄), R of section 6.4.1 (columns are the body axes).
    let dx: [Dual; 3] = std::array::from_fn(|i| Dual::new(r.position[i], r.velocity[i]) - qd[i]);
    let rot = [
        [cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf],
        [sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf],
        [-st, ct * sf, ct * cf],
    ];
    let xe: [Dual; 3] = std::array::from_fn(|j| rot[0][j] * dx[0] + rot[1][j] * dx[1] + rot[2][j] * dx[2]);
    // θ̄_e = θ̄_d − θ̄.
    let e: [Dual; 3] = std::array::from_fn(|i| Dual::new(r.angles[i], r.angle_rates[i]) - qd[3 + i]);
    let (s_fe, c_fe) = e[0].sin_cos();
    let (s_te, c_te) = e[1].sin_cos();
    let (s_pe, c_pe) = e[2].sin_cos();
    let u1d = Dual::new(r.speed, r.speed_rate);
    let (k1, k2, k3) = (params.k1, params.k2, params.k3);
    // σ = x̄_e min(1, L/|x̄_e|), the gradient of H_L(|x̄_e|) (TrackingParams::position_saturation).
    let norm = (xe[0] * xe[0] + xe[1] * xe[1] + xe[2] * xe[2]).sqrt();
    let big_l = params.position_saturation;
    let sig: [Dual; 3] =
        if norm.value > big_l { std::array::from_fn(|i| xe[i] * (Dual::constant(big_l) / norm)) } else { xe };
    // (6.4.5): u1 = u1d + u1d (cos ψe cos θe − 1) + γ² x_e (x_e → σ_x).
    let u1 = u1d * c_pe * c_te + sig[0] * (params.gamma * params.gamma);
    // p and q of (6.4.5).
    let p = [s_fe * k1, s_te * k2, s_pe * k3];
    // q of (6.4.5) with the weight 1/ℓ² of V and x̄_e → σ.
    let c = 1.0 / (params.position_scale * params.position_scale);
    let qv = [Dual::constant(0.0), -(sig[2] * u1d) * (c / k2), sig[1] * u1d * c_te * (c / k3)];
    // u2 = u2d + S2⁻¹(θ̄){q + [S2(θ̄_d) − S2(θ̄)] u2d + p} = S2⁻¹(θ̄)(θ̄̇_d + q + p), S2(θ̄_d) u2d = θ̄̇_d.
    let a: [Dual; 3] = std::array::from_fn(|i| Dual::new(r.angle_rates[i], r.angle_accels[i]) + qv[i] + p[i]);
    let u2 = s2_inv(sf, cf, st, ct, a);
    let huber =
        if norm.value > big_l { big_l * norm.value - 0.5 * big_l * big_l } else { 0.5 * norm.value * norm.value };
    let lyapunov = c * huber + k1 * (1.0 - c_fe.value) + k2 * (1.0 - c_te.value) + k3 * (1.0 - c_pe.value);
    Ok(KinematicCommand {
        speed: u1.value,
        speed_rate: u1.deriv,
        rates: [u2[0].value, u2[1].value, u2[2].value],
        rates_rate: [u2[0].deriv, u2[1].deriv, u2[2].deriv],
        body_error: [xe[0].value, xe[1].value, xe[2].value],
        angle_error: [wrap(e[0].value), wrap(e[1].value), wrap(e[2].value)],
        error_gradient: [c * sig[0].value, c * sig[1].value, c * sig[2].value],
        p: [p[0].value, p[1].value, p[2].value],
        lyapunov,
    })
}

/// The angle `a` wrapped to (−π, π].
fn wrap(a: f64) -> f64 {
    let w = a.rem_euclid(std::f64::consts::TAU);
    if w > std::f64::consts::PI {
        w - std::f64::consts::TAU
    } else {
        w
    }
}

/// The torques `(τ_v, τ_y, τ_z)` of the backstepping law (6.4.8) with the supplemental terms of
/// section 6.4.2, for the vehicle state `s` and the kinematic command `kc`.
pub fn backstepping_torques(auv: &NpsAuv, params: &TrackingParams, s: &AuvState, kc: &KinematicCommand) -> [f64; 3] {
    backstepping_torques_at(auv, params, s, kc, &NpsAuv::attitude(s))
}

/// [`backstepping_torques`] with the sines and cosines of `s`'s angles given (`att`).
fn backstepping_torques_at(
    auv: &NpsAuv,
    params: &TrackingParams,
    s: &AuvState,
    kc: &KinematicCommand,
    att: &Attitude,
) -> [f64; 3] {
    let [sf, cf] = att.phi;
    let [st, ct] = att.theta;
    let ct = ct.max(PITCH_GUARD.sin());
    let (tt, sec) = (st / ct, 1.0 / ct);
    let [_, ix_eff, _, _] = auv.effective_inertia();
    let ve = s[U] - kc.speed;
    let we = [s[P] - kc.rates[0], s[Q] - kc.rates[1], s[R] - kc.rates[2]];
    let p = kc.p;
    // τ′_v = x_e − r4 K_ωx/(I_x − r5 K_ω̇x) ωx ωx^e (x_e → ∂V/∂x_e, the weighted, saturated error);
    // τ′_y, τ′_z = the ωy, ωz columns of S2ᵀ p.
    let tv_sup = kc.error_gradient[0] - auv.r(4) * auv.params().k_wx / ix_eff * s[P] * we[0];
    let ty_sup = p[0] * sf * tt + p[1] * cf + p[2] * sf * sec;
    let tz_sup = p[0] * cf * tt - p[1] * sf + p[2] * cf * sec;
    [
        kc.speed_rate - params.h1 * ve + tv_sup,
        kc.rates_rate[1] - params.h2 * we[1] + ty_sup,
        kc.rates_rate[2] - params.h3 * we[2] + tz_sup,
    ]
}

/// The actuators that realise the torques `tau = (τ_v, τ_y, τ_z)` at state `s`: the partial
/// linearisation (6.4.7) inverted exactly (module docs), `δb = −δs`, `v²` floored at `speed_floor²`.
pub fn actuators_for_torques(auv: &NpsAuv, speed_floor: f64, s: &AuvState, tau: [f64; 3]) -> Actuators {
    actuators_for_torques_at(auv, speed_floor, s, tau, s[THETA].sin())
}

/// [`actuators_for_torques`] with `sin θ` of `s` given.
fn actuators_for_torques_at(auv: &NpsAuv, speed_floor: f64, s: &AuvState, tau: [f64; 3], sin_theta: f64) -> Actuators {
    let pr = auv.params();
    let [mu, _, mq, mr] = auv.effective_inertia();
    let (r2, r3, r4, r5) = (auv.r(2), auv.r(3), auv.r(4), auv.r(5));
    let (u, p, q, r) = (s[U], s[P], s[Q], s[R]);
    let u2 = (u * u).max(speed_floor * speed_floor);
    let thrust = -r2 * pr.x_vv * u * u.abs() + mu * tau[0];
    let stern = (mq * tau[1]
        - (r5 * pr.m_wxwz + pr.iz - pr.ix) * p * r
        - r4 * pr.m_vwy * u * q
        - pr.z_cb * pr.buoyancy * sin_theta)
        / (r3 * u2 * (pr.m_ds - 2.0 * pr.m_db));
    let rudder = (mr * tau[2] - (r5 * pr.n_wxwy + pr.ix - pr.iy) * p * q - r4 * pr.n_wz * u * r) / (r3 * u2 * pr.n_dr);
    Actuators { thrust, rudder, stern, bow: -stern }
}

/// One recorded sample: the state at `t`, the reference, and the inputs applied over `[t, t + dt)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TrackingSample {
    /// Time, s.
    pub t: f64,
    /// The vehicle state ([`STATE_NAMES`]; θ > 0 nose up).
    pub state: AuvState,
    /// `x̄_d`, m.
    pub desired_position: [f64; 3],
    /// `θ̄_d = (φ_d, θ_d, ψ_d)` in the vehicle's convention, rad.
    pub desired_angles: [f64; 3],
    /// The reference speed `u1d`, m/s.
    pub desired_speed: f64,
    /// The kinematic law's output `(v_d, ω̄_d)` of (6.4.5).
    pub kinematic: KinematicCommand,
    /// The controller's command before the limits.
    pub command: Actuators,
    /// The inputs applied (command clipped to the limits).
    pub inputs: Actuators,
    /// Which inputs were at their limits.
    pub saturation: Saturation,
    /// `|x̄_d − x̄|`, m.
    pub position_error: f64,
}

/// The tracker: the vehicle, the gains and the current time and state; steps against any reference.
#[derive(Debug, Clone, PartialEq)]
pub struct Tracker {
    auv: NpsAuv,
    params: TrackingParams,
    t: f64,
    state: AuvState,
}

impl Tracker {
    /// A tracker at time `t0` in `state`; errors for invalid gains or state (named).
    pub fn new(auv: NpsAuv, params: TrackingParams, t0: f64, state: AuvState) -> Result<Tracker, SimError> {
        params.validate()?;
        if !t0.is_finite() {
            return Err(SimError::invalid("t0", "a finite time", t0));
        }
        NpsAuv::check_state(&state)?;
        Ok(Tracker { auv, params, t: t0, state })
    }

    /// The current time, s.
    pub fn time(&self) -> f64 {
        self.t
    }

    /// The current state.
    pub fn state(&self) -> &AuvState {
        &self.state
    }

    /// The vehicle.
    pub fn vehicle(&self) -> &NpsAuv {
        &self.auv
    }

    /// The gains.
    pub fn params(&self) -> &TrackingParams {
        &self.params
    }

    /// The controller's sample at the current time and state (nothing moves).
    pub fn sample(&self, reference: &dyn AuvReference) -> Result<TrackingSample, SimError> {
        self.sample_at(reference, &NpsAuv::attitude(&self.state))
    }

    /// [`Tracker::sample`] with the sines and cosines of the state's angles given (`att`).
    fn sample_at(&self, reference: &dyn AuvReference, att: &Attitude) -> Result<TrackingSample, SimError> {
        let s = &self.state;
        let r = reference.sample(self.t)?;
        let q = [s[X], s[Y], s[Z], s[PHI], s[THETA], s[PSI]];
        let kc = kinematic_control_at(&self.params, &q, s[U], [s[P], s[Q], s[R]], &r, att)?;
        let tau = backstepping_torques_at(&self.auv, &self.params, s, &kc, att);
        let command = actuators_for_torques_at(&self.auv, self.params.speed_floor, s, tau, att.theta[0]);
        let (inputs, saturation) = self.auv.saturate(&command);
        let c = [command.thrust, command.rudder, command.stern, command.bow];
        if let Some(i) = c.iter().position(|x| !x.is_finite()) {
            return Err(SimError::Diverged { t: self.t, what: format!("{} command", ["T", "δr", "δs", "δb"][i]) });
        }
        let d = [r.position[0] - s[X], r.position[1] - s[Y], r.position[2] - s[Z]];
        Ok(TrackingSample {
            t: self.t,
            state: *s,
            desired_position: r.position,
            desired_angles: r.angles,
            desired_speed: r.speed,
            kinematic: kc,
            command,
            inputs,
            saturation,
            position_error: (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt(),
        })
    }

    /// Computes the control at the current state against `reference`, holds it over one RK4 step
    /// of `dt` and advances; returns the sample at the step's start.
    ///
    /// The reference may change from one call to the next (a replan).
    pub fn step(&mut self, reference: &dyn AuvReference, dt: f64) -> Result<TrackingSample, SimError> {
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(SimError::invalid("dt", "a time step > 0 s", dt));
        }
        // One evaluation of sin and cos of the angles serves the law and the RK4 step.
        let att = NpsAuv::attitude(&self.state);
        let sample = self.sample_at(reference, &att)?;
        let mut next = self.state;
        self.auv.step_at(&mut next, &att, &sample.inputs, dt);
        let t = self.t + dt;
        if let Some(i) = next.iter().position(|x| !x.is_finite()) {
            return Err(SimError::Diverged { t, what: format!("state {}", STATE_NAMES[i]) });
        }
        check_pitch(next[THETA])?;
        self.state = next;
        self.t = t;
        Ok(sample)
    }
}

/// A recorded tracking run: one [`TrackingSample`] per step, the last at the final time.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct TrackingRun {
    /// The samples, at `t0, t0 + dt, …, t0 + n dt`.
    pub samples: Vec<TrackingSample>,
}

/// Figures of merit of a run (Fig. 6.11's claims made measurable).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct TrackingSummary {
    /// `|x̄_d − x̄|` at the end, m.
    pub final_position_error: f64,
    /// `|θ̄_e|` per angle (φ, θ, ψ) at the end, rad.
    pub final_angle_error: [f64; 3],
    /// First time after which `|x̄_d − x̄|` stays below 1 m (NaN if never), s.
    pub settle_time_1m: f64,
    /// Largest `|x̄_d − x̄|` over the last quarter of the run, m.
    pub tail_max_position_error: f64,
    /// Largest `|T|`, N; `|δr|`, `|δs|`, `|δb|`, rad.
    pub max_abs_inputs: [f64; 4],
    /// Fraction of samples at a limit: T, δr, δs, δb.
    pub saturated_fraction: [f64; 4],
    /// Largest |φ| over the run, rad (roll is unactuated).
    pub max_abs_roll: f64,
    /// Sign changes of δr after the first quarter of the run (oscillation, "bounded error").
    pub rudder_sign_changes: usize,
    /// True when every recorded number is finite.
    pub finite: bool,
}

impl TrackingRun {
    /// The last sample.
    pub fn last(&self) -> Option<&TrackingSample> {
        self.samples.last()
    }

    /// The figures of merit.
    pub fn summary(&self) -> TrackingSummary {
        let n = self.samples.len();
        let Some(last) = self.samples.last() else { return TrackingSummary::default() };
        let mut out = TrackingSummary {
            final_position_error: last.position_error,
            final_angle_error: last.kinematic.angle_error.map(f64::abs),
            settle_time_1m: f64::NAN,
            finite: true,
            ..Default::default()
        };
        let mut settled_from = None;
        let mut last_sign = 0.0;
        for (k, s) in self.samples.iter().enumerate() {
            let i = [s.inputs.thrust, s.inputs.rudder, s.inputs.stern, s.inputs.bow];
            let sat = [s.saturation.thrust, s.saturation.rudder, s.saturation.stern, s.saturation.bow];
            for j in 0..4 {
                out.max_abs_inputs[j] = out.max_abs_inputs[j].max(i[j].abs());
                out.saturated_fraction[j] += if sat[j] { 1.0 / n as f64 } else { 0.0 };
            }
            out.max_abs_roll = out.max_abs_roll.max(s.state[PHI].abs());
            if s.position_error < 1.0 {
                settled_from.get_or_insert(s.t);
            } else {
                settled_from = None;
            }
            if 4 * k >= 3 * n {
                out.tail_max_position_error = out.tail_max_position_error.max(s.position_error);
            }
            if 4 * k >= n && s.inputs.rudder != 0.0 {
                let sign = s.inputs.rudder.signum();
                if last_sign != 0.0 && sign != last_sign {
                    out.rudder_sign_changes += 1;
                }
                last_sign = sign;
            }
            out.finite &= s.state.iter().chain(&i).chain(&s.desired_position).all(|x| x.is_finite());
        }
        out.settle_time_1m = settled_from.unwrap_or(f64::NAN);
        out
    }

    /// The run as named signals: `auv.<state>`, `auv.x_d|y_d|z_d|phi_d|theta_d|psi_d`, `auv.v_d`,
    /// `auv.T|delta_r|delta_s|delta_b`, `auv.sat_T|…` (1 at a limit), `auv.error` (|x̄_d − x̄|).
    pub fn to_run(&self) -> Run {
        let mut names: Vec<(String, &str)> = STATE_NAMES.iter().map(|n| (format!("auv.{n}"), "state")).collect();
        for n in ["x_d", "y_d", "z_d", "phi_d", "theta_d", "psi_d", "v_d"] {
            names.push((format!("auv.{n}"), "reference"));
        }
        for n in ["T", "delta_r", "delta_s", "delta_b"] {
            names.push((format!("auv.{n}"), "input"));
        }
        for n in ["sat_T", "sat_delta_r", "sat_delta_s", "sat_delta_b", "error"] {
            names.push((format!("auv.{n}"), "tracking"));
        }
        let mut run = Run::with_signals(names.iter().map(|(n, g)| (n.as_str(), *g)));
        let mut row = Vec::with_capacity(names.len());
        for s in &self.samples {
            row.clear();
            row.extend_from_slice(&s.state);
            row.extend_from_slice(&s.desired_position);
            row.extend_from_slice(&s.desired_angles);
            row.push(s.kinematic.speed);
            row.extend([s.inputs.thrust, s.inputs.rudder, s.inputs.stern, s.inputs.bow]);
            let b = |x: bool| if x { 1.0 } else { 0.0 };
            let sat = &s.saturation;
            row.extend([b(sat.thrust), b(sat.rudder), b(sat.stern), b(sat.bow), s.position_error]);
            run.push(s.t, &row);
        }
        run
    }
}

/// Follows `reference` from `state` at `t0` for `duration` with fixed steps `dt` (the last step is
/// shortened to end exactly at `t0 + duration`); records every step and the final state.
pub fn simulate_tracking(
    auv: &NpsAuv,
    params: &TrackingParams,
    reference: &dyn AuvReference,
    t0: f64,
    state: AuvState,
    dt: f64,
    duration: f64,
) -> Result<TrackingRun, SimError> {
    if !(dt > 0.0 && dt.is_finite()) {
        return Err(SimError::invalid("dt", "a time step > 0 s", dt));
    }
    if !(duration >= 0.0 && duration.is_finite() && duration / dt < 1e8) {
        return Err(SimError::invalid("duration", "a duration ≥ 0 s of at most 1e8 steps", duration));
    }
    let mut tracker = Tracker::new(*auv, *params, t0, state)?;
    let n = (duration / dt - 1e-9).ceil().max(0.0) as usize;
    let mut samples = Vec::with_capacity(n + 1);
    for k in 0..n {
        let h = if k + 1 == n { t0 + duration - tracker.time() } else { dt };
        samples.push(tracker.step(reference, h)?);
    }
    samples.push(tracker.sample(reference)?);
    Ok(TrackingRun { samples })
}

/// Section 6.4.3's scene: the plan's start and goal (t = 0 → 40 s, the operation time of Table 6.1,
/// which 6.4.3 does not restate) and the vehicle's initial state.
///
/// The plan: `(10, 10, 10)`, `(φ, θ, ψ) = (0, π/6, π/4)`, 5 m/s → `(90, 90, 90)`, `(0, −π/6, π/3)`,
/// 4 m/s, in the planner's default sign ([`PitchSign::NoseDown`]: θ = π/6 dives, as the plan
/// must to go from 10 m to 90 m deep). The vehicle: `(40, 30, 0)`, `(0, π/6, π/4)` read in the same
/// sign as the plan's start (a 30° dive, θ = −π/6 here), at rest.
pub fn scene_6_4_3() -> (Boundary, Boundary, AuvState) {
    use std::f64::consts::PI;
    let mut start = Boundary::table_6_1_start();
    start.pose.phi = 0.0;
    let goal = Boundary::table_6_1_goal();
    let vehicle = NpsAuv::state([40.0, 30.0, 0.0, 0.0, plan_pitch(PI / 6.0, PitchSign::NoseDown), PI / 4.0], 0.0);
    (start, goal, vehicle)
}

/// The inputs that keep the vehicle exactly on the reference: (6.4.5), (6.4.8) and (6.4.7) at the
/// reference's own state (zero errors), before the limits. Where they exceed the limits, the
/// reference cannot be followed exactly.
pub fn feedforward(auv: &NpsAuv, params: &TrackingParams, r: &ReferenceSample) -> Result<Actuators, SimError> {
    let q = [r.position[0], r.position[1], r.position[2], r.angles[0], r.angles[1], r.angles[2]];
    let mut s = NpsAuv::state(q, r.speed);
    s[P..=R].copy_from_slice(&r.body_rates);
    let kc = kinematic_control(params, &q, r.speed, r.body_rates, r)?;
    Ok(actuators_for_torques(auv, params.speed_floor, &s, backstepping_torques(auv, params, &s, &kc)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::math::poly::Poly;
    use crate::sim::model::auv_kinematics::kinematics;
    use crate::sim::model::nps_auv::{NpsAuvParams, V};
    use crate::sim::model::test_util::Rng;
    use crate::sim::plan::auv_poly::{plan, AuvPlanParams};
    use crate::sim::world::{Hill, World};
    use std::f64::consts::PI;

    /// (6.1.1)–(6.1.2) in the vehicle's convention (ż = −v sin θ).
    fn vehicle_kinematics(q: &[f64; 6], v: f64, w: [f64; 3]) -> [f64; 6] {
        kinematics(q, &AuvControls { v, wx: w[0], wy: w[1], wz: w[2] }, PitchSign::NoseUp).unwrap()
    }

    fn empty_world() -> World {
        World { depth: 100.0, hills: vec![], spheres: vec![] }
    }

    fn scene_plan() -> (Plan, AuvState) {
        let (start, goal, s0) = scene_6_4_3();
        (plan(&start, &goal, &empty_world(), &AuvPlanParams::default()).unwrap(), s0)
    }

    fn auv_with_fins(deg: f64) -> NpsAuv {
        NpsAuv::new(NpsAuvParams { fin_max: deg.to_radians(), ..Default::default() }).unwrap()
    }

    /// The vehicle exactly on the reference at `t`, moved by `offset` (world frame).
    fn on_reference(r: &dyn AuvReference, t: f64, offset: [f64; 3]) -> AuvState {
        let r = r.sample(t).unwrap();
        let p = r.position;
        let mut s = NpsAuv::state(
            [p[0] + offset[0], p[1] + offset[1], p[2] + offset[2], r.angles[0], r.angles[1], r.angles[2]],
            r.speed,
        );
        s[P..=R].copy_from_slice(&r.body_rates);
        s
    }

    fn sample_at(run: &TrackingRun, t: f64) -> &TrackingSample {
        run.samples.iter().min_by(|a, b| (a.t - t).abs().total_cmp(&(b.t - t).abs())).unwrap()
    }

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

    #[test]
    fn plan_reference_is_the_plan_with_the_vehicle_pitch_sign() {
        let (pl, _) = scene_plan();
        let mut nose_up_params = AuvPlanParams { pitch: PitchSign::NoseUp, ..Default::default() };
        nose_up_params.samples = 400;
        let (mut start, mut goal, _) = scene_6_4_3();
        start.pose.theta = -start.pose.theta; // the same dive in the other sign
        goal.pose.theta = -goal.pose.theta;
        let up = plan(&start, &goal, &empty_world(), &nose_up_params).unwrap();
        for t in [0.0, 3.3, 17.0, 29.9, 40.0] {
            let r = pl.sample(t).unwrap();
            let (d, _) = pl.derivatives(t);
            let (p, pose) = (pl.position(t), pl.pose(t).unwrap());
            for i in 0..3 {
                assert!((r.position[i] - p[i]).abs() < 1e-9 && (r.velocity[i] - d[i]).abs() < 1e-9);
            }
            assert!((r.angles[0] - pose.phi).abs() < 1e-12);
            assert!((r.angles[1] + pose.theta).abs() < 1e-12, "NoseDown: θ negated");
            assert!((r.angles[2] - pose.psi).abs() < 1e-12);
            assert!((plan_pitch(r.angles[1], PitchSign::NoseDown) - pose.theta).abs() < 1e-12);
            // Under NoseUp the plan's sign is the vehicle's: pose and controls agree as they are.
            let ru = up.sample(t).unwrap();
            let (pu, cu) = (up.pose(t).unwrap(), up.controls(t).unwrap());
            assert!((ru.angles[1] - pu.theta).abs() < 1e-12);
            for (a, b) in
                [(ru.speed, cu.v), (ru.body_rates[0], cu.wx), (ru.body_rates[1], cu.wy), (ru.body_rates[2], cu.wz)]
            {
                assert!((a - b).abs() < 1e-9, "{a} vs {b}");
            }
            // Both plans are the same path.
            assert!((0..3).all(|i| (ru.position[i] - r.position[i]).abs() < 1e-6));
        }
    }

    #[test]
    fn plan_reference_is_feasible_and_its_rates_are_derivatives() {
        let (pl, _) = scene_plan();
        let h = 1e-4;
        for t in [0.5, 7.0, 21.3, 36.0, 39.5, 43.0] {
            let (r, rp, rm) = (pl.sample(t).unwrap(), pl.sample(t + h).unwrap(), pl.sample(t - h).unwrap());
            let fd = |a: f64, b: f64| (a - b) / (2.0 * h);
            let (st, ct) = r.angles[1].sin_cos();
            let (sp, cp) = r.angles[2].sin_cos();
            let s1 = [ct * cp, ct * sp, -st];
            let q = [r.position[0], r.position[1], r.position[2], r.angles[0], r.angles[1], r.angles[2]];
            let dq = vehicle_kinematics(&q, r.speed, r.body_rates);
            for i in 0..3 {
                assert!((r.velocity[i] - s1[i] * r.speed).abs() < 1e-9, "(6.1.1) at t = {t}");
                assert!((r.angle_rates[i] - dq[3 + i]).abs() < 1e-9, "(6.1.2) at t = {t}");
                assert!((fd(rp.position[i], rm.position[i]) - r.velocity[i]).abs() < 1e-6);
                assert!((fd(rp.angles[i], rm.angles[i]) - r.angle_rates[i]).abs() < 1e-6, "t = {t}, {i}");
                assert!((fd(rp.angle_rates[i], rm.angle_rates[i]) - r.angle_accels[i]).abs() < 1e-6, "t = {t}, {i}");
            }
            assert!((fd(rp.speed, rm.speed) - r.speed_rate).abs() < 1e-6);
        }
        // Past tf: straight on at the end speed.
        let (r40, r45) = (pl.sample(40.0).unwrap(), pl.sample(45.0).unwrap());
        assert!((r45.speed - 4.0).abs() < 1e-9 && r45.speed_rate == 0.0);
        assert!((0..3).all(|i| (r45.position[i] - r40.position[i] - 5.0 * r40.velocity[i]).abs() < 1e-9));
    }

    #[test]
    fn law_rates_are_time_derivatives_along_the_motion() {
        let (pl, _) = scene_plan();
        let params = TrackingParams { position_saturation: 3.0, ..Default::default() };
        let mut rng = Rng::new(42);
        for _ in 0..50 {
            let t = rng.uniform(0.1, 39.9); // away from t0, tf where the reference's acceleration jumps
            let r = pl.sample(t).unwrap();
            let q: [f64; 6] = std::array::from_fn(|i| {
                if i < 3 {
                    r.position[i] + rng.uniform(-5.0, 5.0)
                } else {
                    r.angles[i - 3] + rng.uniform(-0.4, 0.4)
                }
            });
            let (v, w) =
                (rng.uniform(0.5, 6.0), [rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2)]);
            let kc = kinematic_control(&params, &q, v, w, &r).unwrap();
            let dq = vehicle_kinematics(&q, v, w);
            let h = 1e-5;
            let at = |sign: f64| {
                let qh: [f64; 6] = std::array::from_fn(|i| q[i] + sign * h * dq[i]);
                kinematic_control(&params, &qh, v, w, &pl.sample(t + sign * h).unwrap()).unwrap()
            };
            let (kp, km) = (at(1.0), at(-1.0));
            let fd = |a: f64, b: f64| (a - b) / (2.0 * h);
            assert!(
                (fd(kp.speed, km.speed) - kc.speed_rate).abs() < 1e-5 * kc.speed_rate.abs().max(1.0),
                "v̇_d at t = {t}"
            );
            for i in 0..3 {
                let want = fd(kp.rates[i], km.rates[i]);
                assert!(
                    (want - kc.rates_rate[i]).abs() < 1e-5 * want.abs().max(1.0),
                    "ω̇_d[{i}]: {want} vs {}",
                    kc.rates_rate[i]
                );
            }
        }
    }

    /// The kinematic model (6.1.1)–(6.1.2) under (6.4.5), RK4 with the law at every stage.
    fn run_kinematic(
        params: &TrackingParams,
        r: &dyn AuvReference,
        q0: [f64; 6],
        dt: f64,
        t_end: f64,
    ) -> Vec<(f64, [f64; 6], KinematicCommand)> {
        let f = |t: f64, q: &[f64; 6]| {
            let kc = kinematic_control(params, q, 0.0, [0.0; 3], &r.sample(t).unwrap()).unwrap();
            (vehicle_kinematics(q, kc.speed, kc.rates), kc)
        };
        let (mut q, mut t) = (q0, 0.0);
        let mut out = Vec::new();
        while t < t_end - 1e-9 {
            let (k1, kc) = f(t, &q);
            out.push((t, q, kc));
            let add = |a: &[f64; 6], k: &[f64; 6], h: f64| -> [f64; 6] { std::array::from_fn(|i| a[i] + h * k[i]) };
            let (k2, _) = f(t + dt / 2.0, &add(&q, &k1, dt / 2.0));
            let (k3, _) = f(t + dt / 2.0, &add(&q, &k2, dt / 2.0));
            let (k4, _) = f(t + dt, &add(&q, &k3, dt));
            q = std::array::from_fn(|i| q[i] + dt / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]));
            t += dt;
        }
        out.push((t, q, f(t, &q).1));
        out
    }

    #[test]
    fn kinematic_law_drives_the_errors_of_6_4_4_to_zero() {
        let (pl, _) = scene_plan();
        let r0 = pl.sample(0.0).unwrap();
        let q0 = [
            r0.position[0] - 2.0,
            r0.position[1] + 3.0,
            r0.position[2] + 1.5,
            0.3,
            r0.angles[1] - 0.3,
            r0.angles[2] + 0.4,
        ];
        // The text's law (ℓ = 1 m, L = ∞) and the default weighting both converge on the kinematic model.
        for params in [TrackingParams::printed(), TrackingParams::default()] {
            let out = run_kinematic(&params, &pl, q0, 5e-3, 40.0);
            let v0 = out[0].2.lyapunov;
            let at = |t: f64| out.iter().find(|o| o.0 >= t - 1e-9).unwrap().2;
            let last = out.last().unwrap().2;
            assert!(at(10.0).lyapunov < 0.05 * v0, "{params:?}: V(10) = {} vs V(0) = {v0}", at(10.0).lyapunov);
            assert!(last.lyapunov < 1e-6 * v0, "V(40) = {}", last.lyapunov);
            let e = last.body_error;
            assert!((e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt() < 1e-3, "{e:?}");
            assert!(last.angle_error.iter().all(|a| a.abs() < 1e-3), "{:?}", last.angle_error);
            // V̇ ≤ 0 up to the approximation (6.4.3): V never rises much above its lowest value so far.
            let (mut vmin, mut rise) = (v0, 0.0f64);
            for o in &out {
                rise = rise.max(o.2.lyapunov - vmin);
                vmin = vmin.min(o.2.lyapunov);
            }
            eprintln!(
                "ℓ = {}: V(0) = {v0:.4}, V(10) = {:.3e}, V(40) = {:.3e}, largest rise {rise:.3e}",
                params.position_scale,
                at(10.0).lyapunov,
                last.lyapunov
            );
            assert!(rise < 0.05 * v0, "V rose by {rise} (V(0) = {v0})");
        }
    }

    #[test]
    fn scene_6_4_3_reaches_the_plan_within_the_actuator_limits() {
        // Section 6.4.3 with ±20° planes and rudder, ±40 kN: the vehicle starts 37.4 m from the plan,
        // at rest, and is on the plan (< 1 m) from about 30 s until the plan's final pull-up, which
        // needs up to 29.9° of stern plane (the next test) and leaves it ~2.3 m behind at 40 s.
        let (pl, s0) = scene_plan();
        let auv = auv_with_fins(20.0);
        let run = simulate_tracking(&auv, &TrackingParams::default(), &pl, 0.0, s0, 1e-3, 40.0).unwrap();
        let sum = run.summary();
        eprintln!("6.4.3, ±20°: {sum:?}");
        for t in [0.0, 5.0, 10.0, 20.0, 30.0, 33.0, 36.0, 38.0, 40.0] {
            let s = sample_at(&run, t);
            eprintln!(
                "  t = {t:4.1}: |e| = {:7.3} m, x = {:6.2}/{:6.2}, y = {:6.2}/{:6.2}, z = {:6.2}/{:6.2}, φ = {:6.3}, θ = {:6.3}/{:6.3}, ψ = {:6.3}/{:6.3}, u = {:5.2}, T = {:7.0}, δr = {:6.2}°, δs = {:6.2}°, δb = {:6.2}°",
                s.position_error, s.state[X], s.desired_position[0], s.state[Y], s.desired_position[1], s.state[Z],
                s.desired_position[2], s.state[PHI], s.state[THETA], s.desired_angles[1], s.state[PSI],
                s.desired_angles[2], s.state[U], s.inputs.thrust, s.inputs.rudder.to_degrees(),
                s.inputs.stern.to_degrees(), s.inputs.bow.to_degrees()
            );
        }
        assert_eq!(run.samples.len(), 40_001);
        assert!(sum.finite);
        let p = auv.params();
        for s in &run.samples {
            let i = &s.inputs;
            assert!(i.thrust >= p.thrust_min && i.thrust <= p.thrust_max);
            assert!([i.rudder, i.stern, i.bow].iter().all(|d| d.abs() <= p.fin_max));
            assert_eq!(i.bow, -i.stern, "δb = −δs");
            assert_eq!(s.saturation.thrust, s.command.thrust >= p.thrust_max || s.command.thrust <= p.thrust_min);
        }
        // The approach: 37.4 m → < 1 m before the pull-up (30–34 s), never singular.
        assert!((run.samples[0].position_error - 37.417).abs() < 1e-3);
        let on_plan = run.samples.iter().filter(|s| s.t >= 30.0 && s.t <= 34.0).all(|s| s.position_error < 1.2);
        assert!(on_plan && sample_at(&run, 33.0).position_error < 1.0);
        // The end: within 3 m and 12° of pitch (the lag the ±20° planes leave); yaw within 2°.
        assert!(sum.final_position_error < 3.0, "{}", sum.final_position_error);
        assert!(sum.final_angle_error[1] < 12f64.to_radians() && sum.final_angle_error[2] < 2f64.to_radians());
        // Roll is unactuated and bounded ((6.4.9)).
        assert!(sum.max_abs_roll < 0.2, "{}", sum.max_abs_roll);
        // The stern planes are at their limit through the pull-up.
        assert!(run.samples.iter().filter(|s| s.t > 35.0 && s.t < 39.0).all(|s| s.saturation.stern));
    }

    #[test]
    fn the_planned_pull_up_needs_more_than_20_degrees_of_stern_plane() {
        let (pl, _) = scene_plan();
        let auv = auv_with_fins(20.0);
        let params = TrackingParams::default();
        let (mut peak, mut at, mut over) = (0.0f64, 0.0, (f64::NAN, f64::NAN));
        for k in 0..=4000 {
            let t = k as f64 * 0.01;
            let a = feedforward(&auv, &params, &pl.sample(t).unwrap()).unwrap();
            assert!(a.thrust > 0.0 && a.thrust < 20e3 && a.rudder.abs() < 6f64.to_radians());
            if a.stern.abs() > peak {
                (peak, at) = (a.stern.abs(), t);
            }
            if a.stern.abs() > 20f64.to_radians() {
                over = (if over.0.is_nan() { t } else { over.0 }, t);
            }
        }
        eprintln!(
            "feedforward |δs| peak {:.2}° at t = {at:.2} s; above 20° on [{:.2}, {:.2}] s",
            peak.to_degrees(),
            over.0,
            over.1
        );
        assert!((peak.to_degrees() - 29.9).abs() < 0.1 && (at - 36.0).abs() < 0.3);
        assert!((over.0 - 33.2).abs() < 0.1 && (over.1 - 38.5).abs() < 0.1);
    }

    #[test]
    fn scene_6_4_3_with_planes_that_can_fly_the_plan_ends_on_it() {
        // With ±35° (more than the 29.9° the plan needs) the vehicle ends on the plan.
        let (pl, s0) = scene_plan();
        let run =
            simulate_tracking(&auv_with_fins(35.0), &TrackingParams::default(), &pl, 0.0, s0, 1e-3, 40.0).unwrap();
        let sum = run.summary();
        eprintln!("6.4.3, ±35°: {sum:?}");
        // 0.5 m is a tenth of the vehicle's length; 1° of pitch and yaw; roll (unactuated) within 0.1 rad.
        assert!(sum.finite && sum.final_position_error < 0.5, "{}", sum.final_position_error);
        assert!(sum.final_angle_error[1] < 1f64.to_radians() && sum.final_angle_error[2] < 1f64.to_radians());
        assert!(sum.final_angle_error[0] < 0.1 && sum.settle_time_1m < 32.0);
    }

    #[test]
    fn dynamic_law_converges_from_near_the_plan() {
        // 2.2 m off the plan at its speed and attitude: the velocity errors of (6.4.8) vanish and the
        // position error falls below 10 cm in 10 s; after that the unactuated roll drifts (the plan's
        // yaw at pitch needs ωx = −ψ̇ sin θ, which (6.4.6) cannot produce) and the error stays
        // bounded, as (6.4.9) says, not zero.
        let (pl, _) = scene_plan();
        let s0 = on_reference(&pl, 0.0, [0.0, 2.0, -1.0]);
        let run =
            simulate_tracking(&auv_with_fins(20.0), &TrackingParams::default(), &pl, 0.0, s0, 1e-3, 30.0).unwrap();
        let last = run.last().unwrap();
        let k = &last.kinematic;
        let e10 = sample_at(&run, 10.0).position_error;
        let tail = run.samples.iter().filter(|s| s.t >= 10.0).map(|s| s.position_error).fold(0.0, f64::max);
        eprintln!("from 2.2 m: |e|(10 s) = {e10:.3} m, max |e| after 10 s = {tail:.3} m, |e|(30 s) = {:.3} m, θ̄_e(30 s) = {:?}, φ(30 s) = {:.3}", last.position_error, k.angle_error, last.state[PHI]);
        assert!(e10 < 0.1 && tail < 0.5 && k.angle_error[1].abs() < 0.01 && k.angle_error[2].abs() < 0.01);
        assert!((last.state[U] - k.speed).abs() < 1e-3 && (last.state[Q] - k.rates[1]).abs() < 1e-3);
        assert!(!run.samples.iter().any(|s| s.saturation.thrust));
    }

    #[test]
    fn the_printed_weighting_oscillates_under_the_fin_limits() {
        // ℓ = 1 m (the text's V): from 1 cm off the plan it tracks; from 10 cm the ±20° fins
        // saturate and the errors swing in a growing oscillation (Fig. 6.11's "oscillations").
        let (pl, _) = scene_plan();
        let auv = auv_with_fins(20.0);
        let run_from = |dy: f64| {
            simulate_tracking(
                &auv,
                &TrackingParams::printed(),
                &pl,
                0.0,
                on_reference(&pl, 0.0, [0.0, dy, 0.0]),
                1e-3,
                20.0,
            )
            .unwrap()
        };
        let (near, far) = (run_from(0.01), run_from(0.1));
        let max_err = |r: &TrackingRun| r.samples.iter().map(|s| s.position_error).fold(0.0, f64::max);
        let (sn, sf) = (near.summary(), far.summary());
        eprintln!("printed ℓ = 1 m: from 1 cm max |e| = {:.4} m, δr sign changes {}; from 10 cm max |e| = {:.3} m, δr sign changes {}, δr saturated {:.0} %",
            max_err(&near), sn.rudder_sign_changes, max_err(&far), sf.rudder_sign_changes, 100.0 * sf.saturated_fraction[1]);
        assert!(max_err(&near) < 0.02 && sn.saturated_fraction[1] == 0.0);
        assert!(max_err(&far) > 1.0 && sf.rudder_sign_changes >= 3 && sf.saturated_fraction[1] > 0.3);
        // The default weighting from the same 10 cm does not oscillate.
        let calm = simulate_tracking(
            &auv,
            &TrackingParams::default(),
            &pl,
            0.0,
            on_reference(&pl, 0.0, [0.0, 0.1, 0.0]),
            1e-3,
            20.0,
        )
        .unwrap();
        // (It drifts a little with the unactuated roll, see the previous test.)
        assert!(max_err(&calm) < 0.25 && calm.summary().saturated_fraction == [0.0; 4]);
    }

    #[test]
    fn the_printed_law_from_the_6_4_3_start_reports_the_pitch_singularity() {
        // ℓ = 1 m, L = ∞ asks for pitch rates of 130 rad/s at the start (z_e = 26 m); the vehicle
        // noses over through θ = −π/2, which is reported, not integrated into NaNs.
        let (pl, s0) = scene_plan();
        let r = simulate_tracking(&auv_with_fins(20.0), &TrackingParams::printed(), &pl, 0.0, s0, 1e-3, 40.0);
        assert!(matches!(r, Err(SimError::Singular { .. })), "{r:?}");
        let k = Tracker::new(auv_with_fins(20.0), TrackingParams::printed(), 0.0, s0)
            .unwrap()
            .sample(&pl)
            .unwrap()
            .kinematic;
        assert!(k.rates[1] < -100.0, "{:?}", k.rates);
    }

    #[test]
    fn a_replanned_mission_switches_references_mid_run() {
        // Table 6.1: planned without the hill; at 11 s the hill is sensed and the plan replanned
        // from the first plan's state at 11 s (section 6.3.1). The tracker follows the new plan.
        let (start, goal) = (Boundary::table_6_1_start(), Boundary::table_6_1_goal());
        let pr = AuvPlanParams::default();
        let first = plan(&start, &goal, &empty_world(), &pr).unwrap();
        let hill = World { depth: 100.0, hills: vec![Hill::new(50.0, 50.0, 36.0, 4.0, 2.0)], spheres: vec![] };
        assert!(first.first_collision(&hill, &pr).is_some(), "the first plan runs through the hill");
        let second = plan(&first.boundary_at(11.0).unwrap(), &goal, &hill, &pr).unwrap();
        let mut mission = Schedule::new(first.clone());
        mission.switch_at(11.0, second.clone()).unwrap();
        assert!(mission.switch_at(5.0, first.clone()).is_err(), "switches must be in time order");
        let auv = auv_with_fins(20.0);
        let mut tracker =
            Tracker::new(auv, TrackingParams::default(), 0.0, on_reference(&first, 0.0, [0.0; 3])).unwrap();
        let mut samples = Vec::new();
        while tracker.time() < 40.0 - 1e-9 {
            samples.push(tracker.step(&mission, 1e-3).unwrap());
        }
        let at = |t: f64| samples.iter().find(|s| s.t >= t - 1e-9).unwrap();
        // Before 11 s it follows the first plan, after it the second; the two differ by metres at 25 s.
        assert!((0..3).all(|i| (at(5.0).desired_position[i] - first.position(5.0)[i]).abs() < 1e-9));
        assert!((0..3).all(|i| (at(25.0).desired_position[i] - second.position(25.0)[i]).abs() < 1e-9));
        let d = (0..3).map(|i| (first.position(25.0)[i] - second.position(25.0)[i]).powi(2)).sum::<f64>().sqrt();
        // The replanned detour is steep: holding it exactly needs up to 79° of stern plane.
        let ff =
            |t: f64| feedforward(&auv, &TrackingParams::default(), &second.sample(t).unwrap()).unwrap().stern.abs();
        let ff_peak = (0..=290).map(|k| ff(11.0 + k as f64 * 0.1)).fold(0.0f64, f64::max);
        let worst = samples.iter().map(|s| s.position_error).fold(0.0, f64::max);
        let before = samples.iter().filter(|s| s.t < 11.0).map(|s| s.position_error).fold(0.0, f64::max);
        eprintln!(
            "replan at 11 s: plans {d:.1} m apart at 25 s; second plan needs |δs| up to {:.1}°; max |e| before the switch {before:.3} m, overall {worst:.3} m, at 40 s {:.3} m",
            ff_peak.to_degrees(),
            samples.last().unwrap().position_error
        );
        // Bounded, not exact: the ±20° planes cannot hold the detour (and the plan's initial roll of
        // π/6, decaying by (6.2.6), cannot be followed without a roll actuator).
        assert!(d > 5.0 && ff_peak > 60f64.to_radians() && before < 0.6 && worst < 5.5, "{d}, {worst}");
        let lim = auv.params().fin_max;
        assert!(samples.iter().all(|s| s.inputs.stern.abs() <= lim && s.state.iter().all(|x| x.is_finite())));
        let s_min =
            samples.iter().map(|s| hill.hills[0].s([s.state[X], s.state[Y], s.state[Z]])).fold(f64::INFINITY, f64::min);
        let s_plan =
            (0..=2900).map(|k| hill.hills[0].s(second.position(11.0 + k as f64 * 0.01))).fold(f64::INFINITY, f64::min);
        eprintln!("hill clearance s: vehicle min {s_min:.3}, plan min {s_plan:.3}");
        // The plan clears the hill by the planner's margin (0.1 m), but the vehicle, metres behind on
        // the steep detour, grazes it: a margin that covers the tracking error is needed.
        assert!(s_plan > 0.0 && s_min > -1.5 && s_min < 0.0);
    }

    #[test]
    fn runs_are_deterministic() {
        let (pl, s0) = scene_plan();
        let auv = auv_with_fins(20.0);
        let a = simulate_tracking(&auv, &TrackingParams::default(), &pl, 0.0, s0, 1e-3, 3.0).unwrap();
        let b = simulate_tracking(&auv, &TrackingParams::default(), &pl, 0.0, s0, 1e-3, 3.0).unwrap();
        assert!(a == b && a.samples.len() == 3001);
        assert_eq!(a.last().unwrap().t, 3.0);
        // A duration that is not a whole number of steps ends exactly at t0 + duration.
        let c = simulate_tracking(&auv, &TrackingParams::default(), &pl, 0.0, s0, 1e-3, 0.0105).unwrap();
        assert_eq!(c.samples.len(), 12);
        assert!((c.last().unwrap().t - 0.0105).abs() < 1e-15);
    }

    #[test]
    fn at_rest_the_surfaces_are_commanded_at_the_floor_speed() {
        let (pl, s0) = scene_plan();
        let auv = auv_with_fins(20.0);
        let params = TrackingParams::default();
        let tr = Tracker::new(auv, params, 0.0, s0).unwrap();
        let s = tr.sample(&pl).unwrap();
        assert!([s.command.thrust, s.command.rudder, s.command.stern].iter().all(|x| x.is_finite()));
        // The same command as at the floor speed's v² in (6.4.7): halving the floor quadruples δ.
        let half =
            Tracker::new(auv, TrackingParams { speed_floor: 0.25, ..params }, 0.0, s0).unwrap().sample(&pl).unwrap();
        assert!((half.command.rudder - 4.0 * s.command.rudder).abs() < 1e-9 * s.command.rudder.abs());
        assert!((half.command.stern - 4.0 * s.command.stern).abs() < 1e-9 * s.command.stern.abs());
        // Above the floor the floor does not matter.
        let moving = on_reference(&pl, 0.0, [0.0, 1.0, 0.0]);
        let a = Tracker::new(auv, params, 0.0, moving).unwrap().sample(&pl).unwrap();
        let b = Tracker::new(auv, TrackingParams { speed_floor: 0.25, ..params }, 0.0, moving)
            .unwrap()
            .sample(&pl)
            .unwrap();
        assert_eq!(a.command, b.command);
    }

    #[test]
    fn bad_input_is_rejected_with_a_named_error() {
        let (pl, s0) = scene_plan();
        let auv = auv_with_fins(20.0);
        let name = |p: TrackingParams| match p.validate() {
            Err(SimError::InvalidParameter { name, .. }) => name,
            other => panic!("{other:?}"),
        };
        let d = TrackingParams::default();
        assert_eq!(name(TrackingParams { k1: 0.0, ..d }), "k1");
        assert_eq!(name(TrackingParams { k3: -1.0, ..d }), "k3");
        assert_eq!(name(TrackingParams { gamma: f64::NAN, ..d }), "gamma");
        assert_eq!(name(TrackingParams { h2: 0.0, ..d }), "h2");
        assert_eq!(name(TrackingParams { position_scale: 0.0, ..d }), "position_scale");
        assert_eq!(name(TrackingParams { position_saturation: -1.0, ..d }), "position_saturation");
        assert_eq!(name(TrackingParams { speed_floor: 0.0, ..d }), "speed_floor");
        assert!(matches!(
            simulate_tracking(&auv, &TrackingParams { h1: 0.0, ..d }, &pl, 0.0, s0, 1e-3, 1.0),
            Err(SimError::InvalidParameter { name, .. }) if name == "h1"
        ));
        for dt in [0.0, -1e-3, f64::NAN] {
            assert!(
                matches!(simulate_tracking(&auv, &d, &pl, 0.0, s0, dt, 1.0), Err(SimError::InvalidParameter { name, .. }) if name == "dt")
            );
        }
        assert!(
            matches!(simulate_tracking(&auv, &d, &pl, 0.0, s0, 1e-3, -1.0), Err(SimError::InvalidParameter { name, .. }) if name == "duration")
        );
        let mut sway = s0;
        sway[V] = 0.2;
        assert!(
            matches!(Tracker::new(auv, d, 0.0, sway), Err(SimError::InvalidParameter { name, .. }) if name == "state.v")
        );
        assert!(Tracker::new(auv, d, f64::INFINITY, s0).is_err());
        let mut vertical = s0;
        vertical[THETA] = -PI / 2.0;
        assert!(matches!(Tracker::new(auv, d, 0.0, vertical), Err(SimError::Singular { .. })));
        // A vertical reference is singular (Assumption 3), not NaN.
        assert!(matches!(
            reference_from_path([0.0; 3], [0.0, 0.0, 3.0], [0.0; 3], [0.0; 3], [0.0; 3]),
            Err(SimError::Singular { .. })
        ));
        assert!(Schedule::<Plan> { segments: vec![] }.sample(0.0).is_err());
        let p: TrackingParams = toml::from_str("k1 = 2.0").unwrap();
        assert_eq!(p, TrackingParams { k1: 2.0, ..d });
        assert!(toml::from_str::<TrackingParams>("kappa = 2.0").is_err());
    }

    #[test]
    fn a_run_exports_every_signal() {
        let (pl, s0) = scene_plan();
        let run = simulate_tracking(&auv_with_fins(20.0), &TrackingParams::default(), &pl, 0.0, s0, 1e-2, 1.0).unwrap();
        let r = run.to_run();
        assert_eq!(r.len(), 101);
        for n in [
            "auv.x",
            "auv.r",
            "auv.x_d",
            "auv.psi_d",
            "auv.v_d",
            "auv.T",
            "auv.delta_b",
            "auv.sat_delta_s",
            "auv.error",
        ] {
            assert!(r.signal(n).is_some(), "{n}");
        }
        let last = run.last().unwrap();
        assert_eq!(r.signal("auv.delta_b").unwrap().values[100], last.inputs.bow);
        assert_eq!(r.signal("auv.z_d").unwrap().values[100], last.desired_position[2]);
    }
}
