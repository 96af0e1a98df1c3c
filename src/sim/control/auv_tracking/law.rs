//! The two steps of the tracking law: the kinematic law (6.4.5) on the error model (6.4.4)
//! ([`kinematic_control`], differentiated in time with [`Dual`] numbers) and the backstepping law
//! (6.4.8) with the supplemental terms of section 6.4.2 ([`backstepping_torques`]).

use serde::Serialize;

use super::params::TrackingParams;
use super::reference::ReferenceSample;
use crate::sim::math::dual::Dual;
use crate::sim::model::auv_kinematics::{
    kinematics_with_attitude, s2_inv, Attitude, AuvControls, PitchSign, PITCH_GUARD,
};
use crate::sim::model::nps_auv::{AuvState, NpsAuv, P, Q, R, U};
use crate::sim::SimError;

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
    kinematic_control_with_attitude(params, q, v, w, r, &Attitude::of_angles(q[3], q[4], q[5]))
}

/// [`kinematic_control`] with the sines and cosines of `q`'s angles given (`att`).
pub(super) fn kinematic_control_with_attitude(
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
    backstepping_torques_with_attitude(auv, params, s, kc, &NpsAuv::attitude(s))
}

/// [`backstepping_torques`] with the sines and cosines of `s`'s angles given (`att`).
pub(super) fn backstepping_torques_with_attitude(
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
