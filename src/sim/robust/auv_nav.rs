//! The AUV's sensors and navigation filter (issue 18, §1–2; [`AuvNavigator`]): acoustic position
//! fixes, a depth sensor, attitude and rate sensors, all noisy, fused by an EKF ([`super::ekf`])
//! whose estimate the tracker may use instead of the truth.
//!
//! # Sensors (`[noise]` of an AUV scene, [`AuvSensorParams`])
//!
//! - a position fix `(x, y, z) + b + N(0, σ_fix² I)` every `fix_period` (an acoustic USBL/LBL fix;
//!   `b` an optional bias, a miscalibrated transponder, which the filter does not know of);
//! - depth `z + N(0, σ_depth²)` every step (a pressure sensor);
//! - attitude `(φ, θ, ψ) + N(0, σ_att²)` and body rates `(p, q, r) + N(0, σ_rate²)` every step
//!   (an AHRS): the controller reads these directly.
//!
//! A step's depth, attitude, rate and thrust draws are one block of eight standard normals
//! ([`Noise::fill`], the polar method); the fixes and the first estimate have streams of their own.
//!
//! # The filter
//!
//! State `(x, y, z, u, c_x, c_y)`: the position, the speed through the water and a horizontal
//! current. Between samples (one step with the attitude at mid-step, extrapolated from the one
//! measured at its start by the measured rates through (6.1.2), and the thrust applied over it) `ṗ = R₁(θ̄) u + (c_x, c_y, 0)`, `u̇ = r2 X_vv u|u|/m′ + T/m′`
//! ((6.1.1) with the current as Fossen adds it, and the surge row of (6.4.6)), `ċ = 0`.
//! `R₁ = (cψ cθ, sψ cθ, −sθ)` is the body x axis (θ > 0 nose up, the vehicle's sign). The attitude
//! noise enters the position rate through `∂R₁/∂(θ, ψ)`: `Q_pp = dt² u² σ_att² (J_θ J_θᵀ + J_ψ J_ψᵀ)`;
//! the thrust's fluctuation (σ_T, white per step, a process noise of the plant) gives
//! `Q_uu = (σ_T dt/m′)²`; small white terms on the position and the speed cover the step's
//! integration error, and the current's random walk a current that changes along the path. Fixes and depth update the estimate (Joseph form).

use nalgebra::{Matrix3, Matrix3x6, Matrix6, Vector3, Vector6};
use serde::{Deserialize, Serialize};

use super::ekf::Ekf;
use super::noise::Noise;
use crate::sim::model::auv_kinematics::{Attitude, RotatedTrig, StageTrig};
use crate::sim::model::nps_auv::{AuvState, NpsAuv, P, PHI, PSI, Q, R, THETA, U, X, Y, Z};
use crate::sim::params::{ParamMeta, ParamVisitor, Tunable};

/// The AUV's sensors (`[noise]` in an AUV scene with `[tracking]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AuvSensorParams {
    /// Seed of every draw.
    pub seed: u64,
    /// σ of each coordinate of a position fix, m.
    pub fix_sigma: f64,
    /// Time between position fixes, s.
    pub fix_period: f64,
    /// Bias of the fixes (unknown to the filter), m.
    pub fix_bias: [f64; 3],
    /// σ of the depth sensor (every step), m (0: no depth sensor).
    pub depth_sigma: f64,
    /// σ of each Euler angle, rad.
    pub attitude_sigma: f64,
    /// σ of each body rate, rad/s.
    pub rate_sigma: f64,
    /// σ of the propeller's thrust about its command, white from step to step, N: the plant's
    /// process noise, which the filter knows.
    pub thrust_sigma: f64,
    /// The filter's random walk of the current, m/s/√s: how fast it believes the current it
    /// meets changes (a sheared or rotating field changes along the path).
    pub current_walk: f64,
    /// The tracker uses the filter's estimate (true) or the true position and speed with the
    /// noisy attitude and rates (false).
    pub use_estimate: bool,
}

impl Default for AuvSensorParams {
    fn default() -> Self {
        AuvSensorParams {
            seed: 1,
            fix_sigma: 1.0,
            fix_period: 1.0,
            fix_bias: [0.0; 3],
            depth_sigma: 0.1,
            attitude_sigma: 0.005,
            rate_sigma: 0.002,
            thrust_sigma: 200.0,
            current_walk: 0.005,
            use_estimate: true,
        }
    }
}

impl Tunable for AuvSensorParams {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        let mut seed = self.seed as usize;
        v.integer(ParamMeta::new("seed", "", 0.0, 1e15, "seed of the sensor noise"), &mut seed);
        self.seed = seed as u64;
        v.real(ParamMeta::new("fix_sigma", "m", 0.0, 100.0, "σ of a position fix"), &mut self.fix_sigma);
        v.real(ParamMeta::positive("fix_period", "s", 0.0, 1e4, "time between position fixes"), &mut self.fix_period);
        for (k, n) in ["fix_bias.0", "fix_bias.1", "fix_bias.2"].iter().enumerate() {
            v.real(
                ParamMeta::new(n, "m", -100.0, 100.0, "bias of the fixes (unknown to the filter)"),
                &mut self.fix_bias[k],
            );
        }
        v.real(
            ParamMeta::new("depth_sigma", "m", 0.0, 100.0, "σ of the depth sensor (0: none)"),
            &mut self.depth_sigma,
        );
        v.real(ParamMeta::new("attitude_sigma", "rad", 0.0, 1.0, "σ of each Euler angle"), &mut self.attitude_sigma);
        v.real(ParamMeta::new("rate_sigma", "rad/s", 0.0, 1.0, "σ of each body rate"), &mut self.rate_sigma);
        v.real(
            ParamMeta::new("thrust_sigma", "N", 0.0, 1e6, "σ of the thrust about its command"),
            &mut self.thrust_sigma,
        );
        v.real(
            ParamMeta::new("current_walk", "m/s/√s", 0.0, 10.0, "the filter's random walk of the current"),
            &mut self.current_walk,
        );
        v.flag(
            ParamMeta::new("use_estimate", "", 0.0, 0.0, "the tracker flies on the filter's estimate"),
            &mut self.use_estimate,
        );
    }
}

/// Small white process noise of the filter beside the thrust's: position (m/√s), speed (m/s/√s).
const PROCESS_NOISE: [f64; 2] = [1e-4, 1e-4];

/// One step's estimate and how it compares with the truth.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct NavSample {
    /// `(x̂, ŷ, ẑ, û, ĉ_x, ĉ_y)`.
    pub estimate: [f64; 6],
    /// Their standard deviations √P_ii.
    pub sigma: [f64; 6],
    /// The NEES of the truth (position, speed, and the current at the vehicle), 6 degrees of freedom.
    pub nees: f64,
    /// |p̂ − p|, m.
    pub position_error: f64,
}

/// The AUV's sensors and filter (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct AuvNavigator {
    params: AuvSensorParams,
    noise: Noise,
    ekf: Ekf<6>,
    /// `r2 X_vv / m′` and `1/m′` of the model's surge row.
    surge: [f64; 2],
    /// Steps taken (the noise streams' sample index).
    k: u64,
    /// Fixes taken.
    fixes: u64,
    /// When the next fix is due, s.
    next_fix: f64,
    /// The step's standard normal draws (depth, three angles, three rates, thrust: one block of
    /// [`STREAM_STEP`]), drawn by [`AuvNavigator::observe`] for step `k`.
    draws: [f64; 8],
}

/// Noise streams.
const STREAM_FIX: u64 = 0;
const STREAM_INIT: u64 = 10;
/// The block stream ([`Noise::fill`]) of each step's sensor and thrust draws.
const STREAM_STEP: u64 = 20;

impl AuvNavigator {
    /// The navigator of the `model` (the vehicle the filter believes in) from the truth `s0` at
    /// `t0`: the first estimate is drawn about the truth with the initial covariance
    /// (σ_fix on the position, 0.5 m/s on the speed and on the current), so that it is consistent.
    pub fn new(params: AuvSensorParams, model: &NpsAuv, t0: f64, s0: &AuvState, current0: [f64; 2]) -> Self {
        let noise = Noise::new(params.seed);
        let sp = params.fix_sigma.max(0.05);
        let sd = [sp, sp, sp, 0.5, 0.5, 0.5];
        let truth = [s0[X], s0[Y], s0[Z], s0[U], current0[0], current0[1]];
        let x0 = Vector6::from_fn(|i, _| truth[i] + sd[i] * noise.standard(STREAM_INIT + i as u64, 0));
        let p0 = Matrix6::from_diagonal(&Vector6::from_fn(|i, _| sd[i] * sd[i]));
        let [mu, ..] = model.effective_inertia();
        let surge = [model.r(2) * model.params().x_vv / mu, 1.0 / mu];
        let draws = noise.block(STREAM_STEP, 0);
        AuvNavigator { params, noise, ekf: Ekf::new(x0, p0), surge, k: 0, fixes: 0, next_fix: t0, draws }
    }

    /// The settings.
    pub fn params(&self) -> &AuvSensorParams {
        &self.params
    }

    /// The measurements at `t` of the true state `truth`: updates the filter with the depth and
    /// (when due) a fix, and returns the state the controller sees: the estimated position and
    /// speed (or the true ones, without `use_estimate`), the measured attitude and rates.
    pub fn observe(&mut self, t: f64, truth: &AuvState) -> AuvState {
        let pr = self.params;
        self.draws = self.noise.block(STREAM_STEP, self.k);
        let w = self.draws;
        if pr.depth_sigma > 0.0 {
            let z = truth[Z] + pr.depth_sigma * w[0];
            self.ekf.update_state(2, z - self.ekf.x[2], pr.depth_sigma * pr.depth_sigma);
        }
        if t >= self.next_fix - 1e-9 {
            let f = self.fixes;
            let z = Vector3::from_fn(|i, _| {
                truth[i] + self.noise.sample(STREAM_FIX + i as u64, f, pr.fix_sigma, pr.fix_bias[i])
            });
            let mut h = Matrix3x6::zeros();
            h[(0, 0)] = 1.0;
            h[(1, 1)] = 1.0;
            h[(2, 2)] = 1.0;
            let s2 = pr.fix_sigma.max(1e-6).powi(2);
            let innovation = z - Vector3::new(self.ekf.x[0], self.ekf.x[1], self.ekf.x[2]);
            self.ekf.update(innovation, &h, &(Matrix3::identity() * s2));
            self.fixes += 1;
            self.next_fix += pr.fix_period;
        }
        let mut seen = *truth;
        for (j, i) in [PHI, THETA, PSI].into_iter().enumerate() {
            seen[i] += pr.attitude_sigma * w[1 + j];
        }
        for (j, i) in [P, Q, R].into_iter().enumerate() {
            seen[i] += pr.rate_sigma * w[4 + j];
        }
        if pr.use_estimate {
            let x = &self.ekf.x;
            seen[X] = x[0];
            seen[Y] = x[1];
            seen[Z] = x[2];
            seen[U] = x[3];
        }
        seen
    }

    /// The thrust the propeller gives this step for the command `thrust` (σ = `thrust_sigma`
    /// about it; the step's draw, taken by [`AuvNavigator::observe`]).
    pub fn delivered_thrust(&self, thrust: f64) -> f64 {
        thrust + self.params.thrust_sigma * self.draws[7]
    }

    /// The prediction over `dt` with the attitude the sensors measured (`seen`, from
    /// [`AuvNavigator::observe`]) and the thrust applied over the step.
    pub fn predict(&mut self, seen: &AuvState, thrust: f64, dt: f64) {
        self.predict_with(seen, &NpsAuv::attitude(seen), thrust, dt);
    }

    /// [`AuvNavigator::predict`] with the sines and cosines of `seen`'s angles given (`att`; the
    /// tracker has them from the controller): the mid-step attitude is theirs turned by the
    /// half-step's small turn ([`RotatedTrig`]), no library call.
    pub fn predict_with(&mut self, seen: &AuvState, att: &Attitude, thrust: f64, dt: f64) {
        let x = self.ekf.x;
        // The attitude at mid-step from the measured rates through (6.1.2): a second-order step.
        let [sf, cf] = att.phi;
        let ct0 = att.theta[1].max(1e-3);
        let d_theta = 0.5 * dt * (cf * seen[Q] - sf * seen[R]);
        let d_psi = 0.5 * dt * (sf * seen[Q] + cf * seen[R]) / ct0;
        let mid = RotatedTrig::stage(att, [seen[PHI], seen[THETA], seen[PSI]], [0.0, d_theta, d_psi]);
        let [st, ct] = mid.theta;
        let [sp, cp] = mid.psi;
        let r1 = [cp * ct, sp * ct, -st];
        let u = x[3];
        let [cd, ct_] = self.surge;
        let next = Vector6::new(
            x[0] + dt * (r1[0] * u + x[4]),
            x[1] + dt * (r1[1] * u + x[5]),
            x[2] + dt * r1[2] * u,
            u + dt * (cd * u * u.abs() + ct_ * thrust),
            x[4],
            x[5],
        );
        // F = I + these entries (∂next/∂x − I).
        let f_off = [
            (0, 3, dt * r1[0]),
            (1, 3, dt * r1[1]),
            (2, 3, dt * r1[2]),
            (0, 4, dt),
            (1, 5, dt),
            (3, 3, dt * 2.0 * cd * u.abs()),
        ];
        self.ekf.propagate_near_identity(next, &f_off);
        // Q, added where it is not zero: the attitude noise through ∂R₁/∂θ and ∂R₁/∂ψ on the
        // position block, and the small white terms on the diagonal.
        let jt = [-cp * st, -sp * st, -ct];
        let jp = [-sp * ct, cp * ct, 0.0];
        let sa = dt * u * self.params.attitude_sigma;
        let sa2 = sa * sa;
        let p = &mut self.ekf.p;
        for r in 0..3 {
            for c in 0..3 {
                p[(r, c)] += (jt[r] * jt[c] + jp[r] * jp[c]) * sa2;
            }
        }
        let [wp, wu] = PROCESS_NOISE;
        let wc = self.params.current_walk;
        for i in 0..3 {
            p[(i, i)] += wp * wp * dt;
        }
        let st_u = self.surge[1] * self.params.thrust_sigma * dt;
        p[(3, 3)] += wu * wu * dt + st_u * st_u;
        p[(4, 4)] += wc * wc * dt;
        p[(5, 5)] += wc * wc * dt;
        self.k += 1;
    }

    /// The estimate against the truth `truth` in the current `current` (at the vehicle).
    pub fn sample(&self, truth: &AuvState, current: [f64; 2]) -> NavSample {
        let x = &self.ekf.x;
        let t = Vector6::new(truth[X], truth[Y], truth[Z], truth[U], current[0], current[1]);
        let d = [x[0] - t[0], x[1] - t[1], x[2] - t[2]];
        NavSample {
            estimate: std::array::from_fn(|i| x[i]),
            sigma: std::array::from_fn(|i| self.ekf.sigma(i)),
            nees: self.ekf.nees(&t),
            position_error: (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt(),
        }
    }
}
