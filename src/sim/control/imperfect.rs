//! Chapters 4–5's stabilisers on an imperfect vehicle (issue 18): a sampled-data loop
//! ([`simulate_vehicle`]) in which the law reads a noisy chained state or an extended Kalman
//! filter's estimate, its inputs pass a first-order lag and a rate limit
//! ([`crate::sim::robust::actuator`]), and the plant's parameters differ from the model's.
//!
//! Each step `dt`: the controller reads its state (the truth through the transform of section 1.3,
//! the same plus the seeded noise of [`StateNoise`], or the transform of the EKF's estimate);
//! its chained inputs (u1, u2) pass the actuators and are held over the step; they become the
//! vehicle's inputs through the *model's* inverse transform at the pose the controller believes
//! (unicycle: v1 = u1 sec θ, v2 = u2 cos²θ; car: v1 = u1/cos θ, v2 = −(3 sin θ/(l cos²θ)) sin²φ
//! u1 + l cos³θ cos²φ u2, section 1.3); the plant integrates by RK4 with its *own* parameters:
//!
//! - unicycle (1.2.1) `ẋ = g v1 cos θ, ẏ = g v1 sin θ, θ̇ = g v2`, with `g` the wheel-radius
//!   ratio r_plant / r_model (both wheel speeds scale);
//! - car (1.2.2) `ẋ = v1 cos θ, ẏ = v1 sin θ, θ̇ = v1 tan φ / l_plant, φ̇ = v2`;
//! - the chain (4.1.1) itself, where no parameter differs.
//!
//! With a wheelbase error the car's chained form in the model's coordinates is no longer (4.1.1):
//! with ρ = l_model/l_plant, `x3' = ρ x4 u1` and `x4' = u2 + 3(ρ − 1) u1 x4² x3/(1 + x3²)`
//! (derived from (1.2.2) and the transform; tested against the loop), so Theorem 3's and
//! Theorem 5's proofs no longer apply.
//!
//! The EKF ([`VehicleEstimator`]) predicts with the model (the model's parameters, the inputs
//! sent; its mean by the midpoint rule, `midpoint_carried`) and is updated by position fixes
//! (and, where set, heading and the car's steering angle) every `fix_period`; its equations are
//! [`crate::sim::robust::ekf`]'s.

use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};

use crate::sim::control::chained::measured::StateNoise;
use crate::sim::control::chained::sampled::SampledLaw;
use crate::sim::control::chained::saturated::SaturatedFeedback;
use crate::sim::control::chained::{ChainedLaw, Coords, States};
use crate::sim::math::trig::{rotate_short, sin_cos2};
use crate::sim::model::car::{car_from_chained, car_inputs_at_chained, chained_from_car, chained_from_car_at};
use crate::sim::model::chained::{chained_from_reordered, reordered_from_chained};
#[cfg(test)]
use crate::sim::model::unicycle::unicycle_inputs_from_chained;
use crate::sim::model::unicycle::{
    chained_from_unicycle, chained_from_unicycle_at, unicycle_from_chained, unicycle_inputs_at_chained,
};
use crate::sim::params::{ParamMeta, ParamVisitor, Tunable};
use crate::sim::robust::actuator::{ActuatorDynamics, LaggedInput};
use crate::sim::robust::ekf::Ekf;
use crate::sim::robust::noise::Noise;
use crate::sim::SimError;

/// `[plant]`: where the vehicle differs from the controller's model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlantError {
    /// The car's true wheelbase l, m (0: the model's).
    pub wheelbase: f64,
    /// The unicycle's wheel-radius ratio r_plant / r_model: both its speeds scale by it.
    pub speed_gain: f64,
}

impl Default for PlantError {
    fn default() -> Self {
        PlantError { wheelbase: 0.0, speed_gain: 1.0 }
    }
}

impl Tunable for PlantError {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        v.real(
            ParamMeta::new("wheelbase", "m", 0.0, 100.0, "the car's true wheelbase (0: the model's)"),
            &mut self.wheelbase,
        );
        v.real(
            ParamMeta::positive("speed_gain", "", 0.0, 10.0, "unicycle: true/model wheel radius (scales v and ω)"),
            &mut self.speed_gain,
        );
    }
}

/// `[actuator]`: the lag and rate limit of each chained input.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct InputDynamics {
    /// On u1.
    pub u1: ActuatorDynamics,
    /// On u2.
    pub u2: ActuatorDynamics,
}

impl Tunable for InputDynamics {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        v.begin_group("u1");
        self.u1.visit(v);
        v.end_group();
        v.begin_group("u2");
        self.u2.visit(v);
        v.end_group();
    }
}

/// `[estimator]`: the vehicle's sensors and its EKF.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VehicleEstimator {
    /// Seed of the sensors' noise and of the initial estimate's error.
    pub seed: u64,
    /// Time between fixes, s.
    pub fix_period: f64,
    /// σ of a position fix (each of x, y), m.
    pub sigma_pos: f64,
    /// σ of a heading measurement, rad (0: none).
    pub sigma_heading: f64,
    /// σ of the car's steering-angle measurement, rad (0: none).
    pub sigma_steer: f64,
    /// Process noise the filter assumes on x and y, m/√s.
    pub q_pos: f64,
    /// Process noise the filter assumes on the angles, rad/√s.
    pub q_angle: f64,
    /// σ of the initial estimate's position error, m (drawn from it).
    pub init_sigma_pos: f64,
    /// σ of the initial estimate's angle errors, rad (drawn from it).
    pub init_sigma_angle: f64,
    /// The controller reads the estimate (else the truth, or the `[noise]` sensor).
    pub use_estimate: bool,
}

impl Default for VehicleEstimator {
    fn default() -> Self {
        VehicleEstimator {
            seed: 1,
            fix_period: 0.1,
            sigma_pos: 0.05,
            sigma_heading: 0.02,
            sigma_steer: 0.01,
            q_pos: 0.002,
            q_angle: 0.002,
            init_sigma_pos: 0.05,
            init_sigma_angle: 0.02,
            use_estimate: true,
        }
    }
}

impl Tunable for VehicleEstimator {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        let mut seed = self.seed as usize;
        v.integer(ParamMeta::new("seed", "", 0.0, 1e15, "seed of the fixes' noise"), &mut seed);
        self.seed = seed as u64;
        v.real(ParamMeta::positive("fix_period", "s", 0.0, 1e3, "time between position fixes"), &mut self.fix_period);
        v.real(ParamMeta::positive("sigma_pos", "m", 0.0, 100.0, "σ of a position fix"), &mut self.sigma_pos);
        v.real(
            ParamMeta::new("sigma_heading", "rad", 0.0, 10.0, "σ of the heading (0: none)"),
            &mut self.sigma_heading,
        );
        v.real(
            ParamMeta::new("sigma_steer", "rad", 0.0, 10.0, "σ of the car's steering angle (0: none)"),
            &mut self.sigma_steer,
        );
        v.real(
            ParamMeta::new("q_pos", "m/√s", 0.0, 100.0, "process noise the filter assumes on x, y"),
            &mut self.q_pos,
        );
        v.real(
            ParamMeta::new("q_angle", "rad/√s", 0.0, 100.0, "process noise the filter assumes on angles"),
            &mut self.q_angle,
        );
        v.real(
            ParamMeta::new("init_sigma_pos", "m", 0.0, 100.0, "σ of the initial position error"),
            &mut self.init_sigma_pos,
        );
        v.real(
            ParamMeta::new("init_sigma_angle", "rad", 0.0, 1.0, "σ of the initial angle errors"),
            &mut self.init_sigma_angle,
        );
        v.flag(
            ParamMeta::new("use_estimate", "", 0.0, 1.0, "the controller reads the estimate"),
            &mut self.use_estimate,
        );
    }
}

/// The vehicle the chained state stands for, with the model's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Vehicle {
    /// The chained system (4.1.1) itself, of order n.
    Chain(usize),
    /// The unicycle (1.2.1), n = 3.
    Unicycle,
    /// The car (1.2.2) with the model's wheelbase l, n = 4.
    Car(f64),
}

impl Vehicle {
    /// The order of the chained form (the pose's length).
    pub fn order(self) -> usize {
        match self {
            Vehicle::Chain(n) => n,
            Vehicle::Unicycle => 3,
            Vehicle::Car(_) => 4,
        }
    }

    /// The reordered chained state (4.1.1) of pose `q` (the model's transform).
    pub fn chained(self, q: &[f64]) -> Result<Vec<f64>, SimError> {
        Ok(match self {
            Vehicle::Chain(_) => q.to_vec(),
            Vehicle::Unicycle => reordered_from_chained(&chained_from_unicycle([q[0], q[1], q[2]])?),
            Vehicle::Car(l) => reordered_from_chained(&chained_from_car([q[0], q[1], q[2], q[3]], l)?),
        })
    }

    /// The pose of a reordered chained state (the model's inverse transform).
    pub fn pose(self, x: &[f64]) -> Vec<f64> {
        match self {
            Vehicle::Chain(_) => x.to_vec(),
            Vehicle::Unicycle => {
                let z = chained_from_reordered(x);
                unicycle_from_chained([z[0], z[1], z[2]]).to_vec()
            }
            Vehicle::Car(l) => {
                let z = chained_from_reordered(x);
                car_from_chained([z[0], z[1], z[2], z[3]], l).to_vec()
            }
        }
    }

    /// The vehicle's inputs for chained inputs `u` at pose `q` (section 1.3, the model's).
    /// [`Vehicle::chained`] of the pose `q` into `out[..n]`, with the sines and cosines of its
    /// angles given (`trig`): the same numbers, no allocation.
    fn chained_at(self, q: &[f64], trig: &PoseTrig, out: &mut Buf) -> Result<(), SimError> {
        match self {
            Vehicle::Chain(_) => out[..q.len()].copy_from_slice(q),
            Vehicle::Unicycle => {
                let z = chained_from_unicycle_at([q[0], q[1], q[2]], trig.theta)?;
                // Reordered (4.1.1): x_i = chained z_{n+2−i}.
                out[..3].copy_from_slice(&[z[0], z[2], z[1]]);
            }
            Vehicle::Car(l) => {
                let z = chained_from_car_at([q[0], q[1], q[2], q[3]], l, trig.theta, trig.phi)?;
                out[..4].copy_from_slice(&[z[0], z[3], z[2], z[1]]);
            }
        }
        Ok(())
    }

    /// The vehicle's inputs for the chained inputs `u` at the pose whose reordered chained state
    /// is `y`, through the model (section 1.3), without its angles: the unicycle's and the car's
    /// cos θ, sin θ and tan φ follow from tan θ = z₂ (z₃) and z₂ by square roots.
    fn inputs_at(self, y: &[f64], u: [f64; 2]) -> Result<[f64; 2], SimError> {
        match self {
            Vehicle::Chain(_) => Ok(u),
            Vehicle::Unicycle => unicycle_inputs_at_chained([y[0], y[2], y[1]], u),
            Vehicle::Car(l) => car_inputs_at_chained([y[0], y[3], y[2], y[1]], u, l),
        }
    }
}

/// The plant's right-hand side (module docs): `l` the car's wheelbase, `g` the unicycle's gain.
fn plant_rhs(vehicle: Vehicle, l: f64, g: f64, q: &[f64], v: [f64; 2], dq: &mut [f64]) {
    match vehicle {
        Vehicle::Chain(_) => Coords::Reordered.rhs(q, v[0], v[1], dq),
        Vehicle::Unicycle => {
            let (s, c) = q[2].sin_cos();
            dq[0] = g * v[0] * c;
            dq[1] = g * v[0] * s;
            dq[2] = g * v[1];
        }
        Vehicle::Car(_) => {
            let (s, c) = q[2].sin_cos();
            dq[0] = v[0] * c;
            dq[1] = v[0] * s;
            dq[2] = v[0] * q[3].tan() / l;
            dq[3] = v[1];
        }
    }
}

/// One RK4 step of the plant with the inputs `v` held.
fn rk4(vehicle: Vehicle, l: f64, g: f64, q: &mut [f64], v: [f64; 2], h: f64) {
    let n = q.len();
    let (mut k1, mut k2, mut k3, mut k4, mut tmp) = ([0.0; 16], [0.0; 16], [0.0; 16], [0.0; 16], [0.0; 16]);
    plant_rhs(vehicle, l, g, q, v, &mut k1[..n]);
    for i in 0..n {
        tmp[i] = q[i] + 0.5 * h * k1[i];
    }
    plant_rhs(vehicle, l, g, &tmp[..n], v, &mut k2[..n]);
    for i in 0..n {
        tmp[i] = q[i] + 0.5 * h * k2[i];
    }
    plant_rhs(vehicle, l, g, &tmp[..n], v, &mut k3[..n]);
    for i in 0..n {
        tmp[i] = q[i] + h * k3[i];
    }
    plant_rhs(vehicle, l, g, &tmp[..n], v, &mut k4[..n]);
    for i in 0..n {
        q[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
}

/// A state of at most 16 numbers on the stack (the loop's chained states).
type Buf = [f64; 16];

/// `[sin, cos]` of a pose's angles: θ (unicycle and car) and φ (car); the chain has none.
#[derive(Debug, Clone, Copy, PartialEq)]
struct PoseTrig {
    theta: [f64; 2],
    phi: [f64; 2],
}

impl PoseTrig {
    /// The library's sines and cosines of `q`'s angles.
    fn of(vehicle: Vehicle, q: &[f64]) -> Self {
        match vehicle {
            Vehicle::Chain(_) => PoseTrig { theta: [0.0, 1.0], phi: [0.0, 1.0] },
            Vehicle::Unicycle => PoseTrig { theta: sin_cos2(q[2]), phi: [0.0, 1.0] },
            Vehicle::Car(_) => PoseTrig { theta: sin_cos2(q[2]), phi: sin_cos2(q[3]) },
        }
    }
}

/// The sines and cosines of a pose's angles carried from one step to the next: turned by the
/// step's change of angle ([`rotate_short`]: short polynomials, the library beyond 0.1 rad) and
/// taken from the library again every [`REANCHOR`] steps, so that rounding cannot build up (at most 63 turns
/// of about an ulp each; within 1e-14 of the library, tested). A pose's sine and cosine were two
/// library calls per angle and step.
#[derive(Debug, Clone, Copy, PartialEq)]
struct CarriedTrig {
    /// (θ, φ) of the pose they belong to.
    angles: [f64; 2],
    trig: PoseTrig,
    /// Turns since the library's.
    age: u32,
}

/// Steps between two library evaluations of a [`CarriedTrig`].
const REANCHOR: u32 = 64;

impl CarriedTrig {
    /// The sines and cosines at the pose `q`, from those carried in `carried` (updated).
    fn at(carried: &mut Option<CarriedTrig>, vehicle: Vehicle, q: &[f64]) -> PoseTrig {
        let angles = match vehicle {
            Vehicle::Chain(_) => return PoseTrig::of(vehicle, q),
            Vehicle::Unicycle => [q[2], 0.0],
            Vehicle::Car(_) => [q[2], q[3]],
        };
        let next = match carried {
            Some(c) if c.age + 1 < REANCHOR => {
                let theta = rotate_short(c.trig.theta, c.angles[0], angles[0] - c.angles[0]);
                let phi = match vehicle {
                    Vehicle::Car(_) => rotate_short(c.trig.phi, c.angles[1], angles[1] - c.angles[1]),
                    _ => c.trig.phi,
                };
                CarriedTrig { angles, trig: PoseTrig { theta, phi }, age: c.age + 1 }
            }
            _ => CarriedTrig { angles, trig: PoseTrig::of(vehicle, q), age: 0 },
        };
        *carried = Some(next);
        next.trig
    }
}

/// [`rk4`] with the sines and cosines of the start's angles given (`trig`, those of `q`) and each
/// stage's turned from them by the stage's small turn ([`rotate_short`]: angle addition with
/// Taylor polynomials, the library beyond 0.1 rad): no library call inside the step, where [`rk4`] makes
/// twelve for the car (sin, cos, tan at four stages). The same stages and weights; agrees with
/// [`rk4`] to 1e-14 (tested).
fn rk4_carried(vehicle: Vehicle, l: f64, g: f64, q: &mut [f64], v: [f64; 2], h: f64, trig: &PoseTrig) {
    let n = q.len();
    let mut k = [[0.0f64; 4]; 4];
    match vehicle {
        Vehicle::Chain(_) => return rk4(vehicle, l, g, q, v, h),
        Vehicle::Unicycle => {
            // θ' = g v2 at every stage: stages 2 and 3 share their angle.
            let w = g * v[1];
            let half = rotate_short(trig.theta, q[2], 0.5 * h * w);
            let full = rotate_short(trig.theta, q[2], h * w);
            for (ki, [s, c]) in k.iter_mut().zip([trig.theta, half, half, full]) {
                *ki = [g * v[0] * c, g * v[0] * s, w, 0.0];
            }
        }
        Vehicle::Car(_) => {
            // φ' = v2 at every stage (stages 2 and 3 share φ, so tan φ three times); θ turns by
            // the previous stage's θ' = v1 tan φ / l.
            let phis = [trig.phi, rotate_short(trig.phi, q[3], 0.5 * h * v[1]), rotate_short(trig.phi, q[3], h * v[1])];
            let tans = phis.map(|[s, c]| s / c);
            let stage = |[s, c]: [f64; 2], tan_phi: f64| [v[0] * c, v[0] * s, v[0] * tan_phi / l, v[1]];
            k[0] = stage(trig.theta, tans[0]);
            k[1] = stage(rotate_short(trig.theta, q[2], 0.5 * h * k[0][2]), tans[1]);
            k[2] = stage(rotate_short(trig.theta, q[2], 0.5 * h * k[1][2]), tans[1]);
            k[3] = stage(rotate_short(trig.theta, q[2], h * k[2][2]), tans[2]);
        }
    }
    for i in 0..n {
        q[i] += h / 6.0 * (k[0][i] + 2.0 * k[1][i] + 2.0 * k[2][i] + k[3][i]);
    }
}

/// The EKF's prediction of its mean over one step `h` (inputs `v` held, model parameters `l`):
/// the explicit midpoint rule, `q ← q + h f(q + h/2 f(q))`, second order (local error O(h³);
/// against [`rk4`] within 1e-8 of the state a step at the shipped 1 ms, tested), its one stage's
/// sines and cosines turned from `trig` (those of `q`) as in [`rk4_carried`]. A filter's model
/// is an approximation its process noise covers (the default q_pos = 0.002 m/√s spreads 6e-5 m
/// over a 1 ms step, far above the rule's error); the plant keeps RK4. Half RK4's stages: the
/// prediction was the largest part of what the EKF adds to a run (issue 18 §6).
fn midpoint_carried(vehicle: Vehicle, l: f64, q: &mut [f64], v: [f64; 2], h: f64, trig: &PoseTrig) {
    match vehicle {
        Vehicle::Chain(_) => {
            let n = q.len();
            let (mut k1, mut k2, mut mid) = ([0.0; 16], [0.0; 16], [0.0; 16]);
            plant_rhs(vehicle, l, 1.0, q, v, &mut k1[..n]);
            for i in 0..n {
                mid[i] = q[i] + 0.5 * h * k1[i];
            }
            plant_rhs(vehicle, l, 1.0, &mid[..n], v, &mut k2[..n]);
            for i in 0..n {
                q[i] += h * k2[i];
            }
        }
        Vehicle::Unicycle => {
            let [s, c] = rotate_short(trig.theta, q[2], 0.5 * h * v[1]);
            q[0] += h * v[0] * c;
            q[1] += h * v[0] * s;
            q[2] += h * v[1];
        }
        Vehicle::Car(_) => {
            let k1_theta = v[0] * trig.phi[0] / trig.phi[1] / l;
            let [sp, cp] = rotate_short(trig.phi, q[3], 0.5 * h * v[1]);
            let [s, c] = rotate_short(trig.theta, q[2], 0.5 * h * k1_theta);
            q[0] += h * v[0] * c;
            q[1] += h * v[0] * s;
            q[2] += h * v[0] * (sp / cp) / l;
            q[3] += h * v[1];
        }
    }
}

/// A feedback sampled at a measured reordered chained state, one call per sample.
pub trait SampledFeedback {
    /// (u1, u2) at time `t` for the measured state `x`.
    fn control(&mut self, t: f64, x: &[f64]) -> [f64; 2];
}

impl<L: ChainedLaw> SampledFeedback for SampledLaw<L> {
    fn control(&mut self, t: f64, x: &[f64]) -> [f64; 2] {
        SampledLaw::control(self, t, x)
    }
}

impl SampledFeedback for SaturatedFeedback {
    fn control(&mut self, t: f64, x: &[f64]) -> [f64; 2] {
        SaturatedFeedback::control(self, t, x)
    }
}

/// What is imperfect in a run; every part `None` (or ideal) is the ideal world.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Imperfections {
    /// The chained-state sensor (read when the estimate is not).
    pub noise: Option<StateNoise>,
    /// The plant's parameters.
    pub plant: Option<PlantError>,
    /// The actuators.
    pub actuator: Option<InputDynamics>,
    /// The EKF.
    pub estimator: Option<VehicleEstimator>,
}

impl Imperfections {
    /// True when a part is switched on that [`simulate_vehicle`] must run (beyond a state sensor,
    /// which the ideal integrator reads through [`crate::sim::control::chained::measured`]).
    pub fn needs_vehicle_loop(&self) -> bool {
        self.plant.is_some() || self.actuator.is_some() || self.estimator.is_some()
    }

    /// Checks the parts against the vehicle (scene paths in the errors).
    pub fn check(&self, vehicle: Vehicle, dt: f64) -> Result<(), SimError> {
        if let Some(p) = &self.plant {
            if matches!(vehicle, Vehicle::Chain(_)) {
                return Err(SimError::invalid("plant", "a unicycle or car view (vehicle.kind)", "the chain"));
            }
            if !(p.wheelbase >= 0.0 && p.wheelbase.is_finite()) {
                return Err(SimError::invalid("plant.wheelbase", "0 (the model's) or a positive length", p.wheelbase));
            }
            if !(p.speed_gain > 0.0 && p.speed_gain.is_finite()) {
                return Err(SimError::invalid("plant.speed_gain", "a positive ratio", p.speed_gain));
            }
        }
        if let Some(a) = &self.actuator {
            for (name, d) in [("actuator.u1", a.u1), ("actuator.u2", a.u2)] {
                if !(d.tau >= 0.0 && d.tau.is_finite() && d.rate >= 0.0 && d.rate.is_finite()) {
                    return Err(SimError::invalid(name, "tau ≥ 0 and rate ≥ 0", format!("{d:?}")));
                }
            }
        }
        if let Some(e) = &self.estimator {
            if matches!(vehicle, Vehicle::Chain(_)) {
                return Err(SimError::invalid("estimator", "a unicycle or car view (vehicle.kind)", "the chain"));
            }
            if !(e.fix_period >= dt && e.fix_period.is_finite()) {
                return Err(SimError::invalid(
                    "estimator.fix_period",
                    &format!("at least sim.dt = {dt} s"),
                    e.fix_period,
                ));
            }
            if !(e.sigma_pos > 0.0 && e.sigma_pos.is_finite()) {
                return Err(SimError::invalid("estimator.sigma_pos", "a positive σ (m)", e.sigma_pos));
            }
        }
        if let Some(n) = &self.noise {
            if !(n.period > 0.0 && n.period.is_finite()) {
                return Err(SimError::invalid("noise.period", "a positive time (s)", n.period));
            }
        }
        Ok(())
    }

    /// The seed reported as `noise_seed`: the estimator's, else the state sensor's.
    pub fn seed(&self) -> Option<u64> {
        self.estimator.map(|e| e.seed).or(self.noise.map(|n| n.seed))
    }
}

/// One sample of the filter.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EstimateSample {
    /// The estimated pose (unicycle: the first three).
    pub x: [f64; 4],
    /// √P_ii.
    pub sigma: [f64; 4],
    /// The position block of P: P_xx, P_xy, P_yy.
    pub p_xy: [f64; 3],
    /// The NEES of the truth.
    pub nees: f64,
}

/// A run of [`simulate_vehicle`], one entry per sample `k dt`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct VehicleRun {
    /// Times.
    pub t: Vec<f64>,
    /// The true pose (the chain: the state).
    pub pose: States,
    /// The true state in the model's chained coordinates (4.1.1).
    pub x: States,
    /// The commanded chained inputs.
    pub u_cmd: Vec<[f64; 2]>,
    /// The chained inputs the actuators applied.
    pub u1: Vec<f64>,
    /// The chained inputs the actuators applied.
    pub u2: Vec<f64>,
    /// The filter, when on.
    pub estimate: Vec<EstimateSample>,
}

/// The EKF of a unicycle (N = 3) or a car (N = 4) (module docs).
struct Filter<const N: usize> {
    ekf: Ekf<N>,
    q: SMatrix<f64, N, N>,
}

impl<const N: usize> Filter<N> {
    fn new(p: &VehicleEstimator, truth: &[f64], dt: f64, noise: &Noise) -> Self {
        let mut x0 = SVector::<f64, N>::zeros();
        let mut p0 = SMatrix::<f64, N, N>::zeros();
        let mut q = SMatrix::<f64, N, N>::zeros();
        for i in 0..N {
            let (s0, qi) = if i < 2 { (p.init_sigma_pos, p.q_pos) } else { (p.init_sigma_angle, p.q_angle) };
            // The initial estimate is drawn from N(truth, P0), as the filter assumes.
            x0[i] = truth[i] + noise.sample(80 + i as u64, 0, s0, 0.0);
            p0[(i, i)] = (s0 * s0).max(1e-12);
            q[(i, i)] = qi * qi * dt;
        }
        Filter { ekf: Ekf::new(x0, p0), q }
    }

    /// Prediction with the model over `dt` (the midpoint rule for the mean, [`midpoint_carried`];
    /// F = I + dt ∂f/∂x).
    /// The model's step from the estimate x̂, whose angles' sines and cosines are `trig`:
    /// `F = I + dt ∂f/∂x` at x̂ (x' = v1 cos θ, y' = v1 sin θ, θ' = v1 tan φ / l).
    fn predict(&mut self, vehicle: Vehicle, v: [f64; 2], dt: f64, trig: &PoseTrig) {
        let mut x: [f64; N] = self.ekf.x.into();
        let l = match vehicle {
            Vehicle::Car(l) => l,
            _ => 1.0,
        };
        let [s, c] = trig.theta;
        let mut f_off = [(0, 2, -dt * v[0] * s), (1, 2, dt * v[0] * c), (2, 3, 0.0)];
        let entries = if N == 4 {
            let t = trig.phi[0] / trig.phi[1];
            f_off[2].2 = dt * v[0] * (1.0 + t * t) / l;
            3
        } else {
            2
        };
        midpoint_carried(vehicle, l, &mut x, v, dt, trig);
        self.ekf.predict_near_identity(SVector::from(x), &f_off[..entries], &self.q);
    }

    fn update(&mut self, p: &VehicleEstimator, truth: &[f64], noise: &Noise, k: u64) {
        let sig = [p.sigma_pos, p.sigma_pos, p.sigma_heading, p.sigma_steer];
        for (i, &s) in sig.iter().enumerate().take(N) {
            if s > 0.0 {
                let z = truth[i] + noise.sample(64 + i as u64, k, s, 0.0);
                self.ekf.update_state(i, z - self.ekf.x[i], s * s);
            }
        }
    }

    fn sample(&self, truth: &[f64]) -> EstimateSample {
        let mut e = EstimateSample::default();
        for i in 0..N {
            e.x[i] = self.ekf.x[i];
            e.sigma[i] = self.ekf.sigma(i);
        }
        e.p_xy = [self.ekf.p[(0, 0)], self.ekf.p[(0, 1)], self.ekf.p[(1, 1)]];
        e.nees = self.ekf.nees(&SVector::from_column_slice(&truth[..N]));
        e
    }
}

/// The unicycle's or the car's filter.
enum AnyFilter {
    Three(Filter<3>),
    Four(Filter<4>),
}

impl AnyFilter {
    fn predict(&mut self, vehicle: Vehicle, v: [f64; 2], dt: f64, trig: &PoseTrig) {
        match self {
            AnyFilter::Three(f) => f.predict(vehicle, v, dt, trig),
            AnyFilter::Four(f) => f.predict(vehicle, v, dt, trig),
        }
    }
    fn update(&mut self, p: &VehicleEstimator, truth: &[f64], noise: &Noise, k: u64) {
        match self {
            AnyFilter::Three(f) => f.update(p, truth, noise, k),
            AnyFilter::Four(f) => f.update(p, truth, noise, k),
        }
    }
    fn sample(&self, truth: &[f64]) -> EstimateSample {
        match self {
            AnyFilter::Three(f) => f.sample(truth),
            AnyFilter::Four(f) => f.sample(truth),
        }
    }
}

/// Runs `ctl` on `vehicle` from the reordered chained state `x0` (the model's coordinates) over
/// `[0, duration]` with step `dt` under `imp` (module docs), calling `after(ctl, run)` after each
/// control, `run` holding the samples before this one (for an analysis that follows the run).
/// Errors: the truth or the estimate on the transform's singular set, a non-finite state.
pub fn simulate_vehicle<C: SampledFeedback, F: FnMut(&C, &VehicleRun)>(
    ctl: &mut C,
    vehicle: Vehicle,
    x0: &[f64],
    dt: f64,
    duration: f64,
    imp: &Imperfections,
    mut after: F,
) -> Result<VehicleRun, SimError> {
    imp.check(vehicle, dt)?;
    let n = x0.len();
    if n > 16 || n != vehicle.order() {
        return Err(SimError::invalid("initial_state", "an order the vehicle has, at most 16", n));
    }
    let steps = ((duration / dt).round() as usize).max(1);
    let plant = imp.plant.unwrap_or_default();
    let l_plant = match vehicle {
        Vehicle::Car(_) if plant.wheelbase > 0.0 => plant.wheelbase,
        Vehicle::Car(l) => l,
        _ => 1.0,
    };
    let gain = if vehicle == Vehicle::Unicycle { plant.speed_gain } else { 1.0 };
    let act = imp.actuator.unwrap_or_default();
    let (mut a1, mut a2) = (LaggedInput::new(act.u1, 0.0), LaggedInput::new(act.u2, 0.0));
    let mut q = vehicle.pose(x0);
    let est_params = imp.estimator;
    let est_noise = Noise::new(est_params.map_or(1, |e| e.seed));
    let mut filter = est_params.map(|p| match vehicle {
        Vehicle::Car(_) => AnyFilter::Four(Filter::new(&p, &q, dt, &est_noise)),
        _ => AnyFilter::Three(Filter::new(&p, &q, dt, &est_noise)),
    });
    let fix_every = est_params.map_or(1, |p| ((p.fix_period / dt).round() as usize).max(1));
    let sensor = imp.noise.map(|p| (p, Noise::new(p.seed)));
    let mut out = VehicleRun {
        t: Vec::with_capacity(steps + 1),
        pose: States::with_capacity(q.len(), steps + 1),
        x: States::with_capacity(n, steps + 1),
        u_cmd: Vec::with_capacity(steps + 1),
        u1: Vec::with_capacity(steps + 1),
        u2: Vec::with_capacity(steps + 1),
        estimate: Vec::with_capacity(if filter.is_some() { steps + 1 } else { 0 }),
    };
    let mut y: Buf = [0.0; 16];
    let mut x: Buf = [0.0; 16];
    // The sensor's held measurement noise and the period it belongs to.
    let (mut held, mut held_period): (Buf, Option<u64>) = ([0.0; 16], None);
    let singular = |t: f64, what: &str, e: SimError| {
        SimError::NoSolution(format!("the {what} reached the chained form's singular set at t = {t:.3} s: {e}"))
    };
    let (mut truth_trig, mut filter_trig) = (None, None);
    for k in 0..=steps {
        let t = k as f64 * dt;
        if let Some(i) = q.iter().position(|v| !v.is_finite()) {
            return Err(SimError::Diverged { t, what: format!("vehicle state {}", i + 1) });
        }
        // One library sine and cosine of each angle a step serve the transform and the RK4 step.
        let trig = CarriedTrig::at(&mut truth_trig, vehicle, &q);
        vehicle.chained_at(&q, &trig, &mut x).map_err(|e| singular(t, "vehicle", e))?;
        // The filter's estimate after this step's fix, and its angles' sines and cosines.
        let mut estimate = None;
        if let (Some(f), Some(p)) = (filter.as_mut(), est_params.as_ref()) {
            if k % fix_every == 0 {
                f.update(p, &q, &est_noise, (k / fix_every) as u64);
            }
            let e = f.sample(&q);
            estimate = Some((e.x, CarriedTrig::at(&mut filter_trig, vehicle, &e.x[..q.len()])));
            out.estimate.push(e);
        }
        // What the controller reads.
        match (&estimate, est_params, &sensor) {
            (Some((e, te)), Some(p), _) if p.use_estimate => {
                vehicle.chained_at(&e[..q.len()], te, &mut y).map_err(|e| singular(t, "estimate", e))?;
            }
            (_, _, Some((p, noise))) if p.sigma != 0.0 || p.bias != 0.0 => {
                // Each coordinate's draw for the sensor period (held over it: drawn once).
                let period = (t / p.period).floor().max(0.0) as u64;
                if held_period != Some(period) {
                    for (i, h) in held[..n].iter_mut().enumerate() {
                        *h = noise.sample(i as u64, period, p.sigma, p.bias);
                    }
                    held_period = Some(period);
                }
                for i in 0..n {
                    y[i] = x[i] + held[i];
                }
            }
            _ => y[..n].copy_from_slice(&x[..n]),
        }
        let u = ctl.control(t, &y[..n]);
        after(ctl, &out);
        if !(u[0].is_finite() && u[1].is_finite()) {
            return Err(SimError::Diverged { t, what: "vehicle input".into() });
        }
        let ua = if k == steps { [a1.applied, a2.applied] } else { [a1.step(u[0], dt), a2.step(u[1], dt)] };
        out.t.push(t);
        out.pose.push(&q);
        out.x.push(&x[..n]);
        out.u_cmd.push(u);
        out.u1.push(ua[0]);
        out.u2.push(ua[1]);
        if k == steps {
            break;
        }
        // The vehicle's inputs, through the model at the pose the controller believes.
        let v = vehicle.inputs_at(&y[..n], ua).map_err(|e| singular(t, "controller's pose", e))?;
        rk4_carried(vehicle, l_plant, gain, &mut q, v, dt, &trig);
        if let (Some(f), Some((_, te))) = (filter.as_mut(), estimate.as_ref()) {
            f.predict(vehicle, v, dt, te);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests;
