//! The tracker ([`Tracker`]): the vehicle, the gains, the time and the state, stepped against any
//! reference with the law held over each RK4 step; a whole run ([`simulate_tracking`],
//! [`TrackingRun`] and its figures of merit [`TrackingSummary`]); section 6.4.3's scene.

use serde::Serialize;

use super::actuators::actuators_for_torques_with_attitude;
use super::law::{backstepping_torques_with_attitude, kinematic_control_with_attitude, KinematicCommand};
use super::params::TrackingParams;
use super::reference::AuvReference;
use crate::sim::model::auv_kinematics::{check_pitch, plan_pitch, Attitude, PitchSign, RotatedTrig, StageTrig};
use crate::sim::model::nps_auv::{
    Actuators, AuvState, NpsAuv, Saturation, P, PHI, PSI, Q, R, STATE_NAMES, THETA, U, X, Y, Z,
};
use crate::sim::plan::auv_poly::Boundary;
use crate::sim::robust::actuator::LaggedInput;
use crate::sim::robust::auv_nav::{AuvNavigator, NavSample};
use crate::sim::robust::field::FlowField;
use crate::sim::run::Run;
use crate::sim::SimError;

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
    /// The navigation filter's estimate at the step's start, when the sensors are noisy.
    pub nav: Option<NavSample>,
}

/// What the ideal world of section 6.4.3 leaves out (issue 18), for a [`Tracker`]: a plant that
/// differs from the controller's model, a current, lagging and rate-limited actuators, noisy
/// sensors with a navigation filter.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackerWorld {
    /// The vehicle simulated (the controller's model is the tracker's own).
    pub plant: NpsAuv,
    /// The current the vehicle moves in.
    pub current: Option<FlowField>,
    /// Thrust, rudder and stern planes through their lags and rate limits (δb = −δs follows).
    pub actuators: Option<[LaggedInput; 3]>,
    /// The sensors and the filter.
    pub nav: Option<AuvNavigator>,
}

impl TrackerWorld {
    /// The current at `p` (zero without one), horizontal part.
    fn current_at(&self, p: [f64; 3]) -> [f64; 2] {
        self.current.map_or([0.0; 2], |c| {
            let v = c.velocity(p);
            [v[0], v[1]]
        })
    }
}

/// The tracker: the vehicle, the gains and the current time and state; steps against any reference.
#[derive(Debug, Clone, PartialEq)]
pub struct Tracker {
    auv: NpsAuv,
    params: TrackingParams,
    t: f64,
    state: AuvState,
    world: Option<Box<TrackerWorld>>,
}

impl Tracker {
    /// A tracker at time `t0` in `state`; errors for invalid gains or state (named).
    pub fn new(auv: NpsAuv, params: TrackingParams, t0: f64, state: AuvState) -> Result<Tracker, SimError> {
        params.validate()?;
        if !t0.is_finite() {
            return Err(SimError::invalid("t0", "a finite time", t0));
        }
        NpsAuv::check_state(&state)?;
        Ok(Tracker { auv, params, t: t0, state, world: None })
    }

    /// The tracker in an imperfect world ([`TrackerWorld`]); the ideal one is the default.
    pub fn in_world(mut self, world: TrackerWorld) -> Tracker {
        self.world = Some(Box::new(world));
        self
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
        self.sample_with_attitude(reference, &NpsAuv::attitude(&self.state))
    }

    /// [`Tracker::sample`] with the sines and cosines of the state's angles given (`att`).
    fn sample_with_attitude(&self, reference: &dyn AuvReference, att: &Attitude) -> Result<TrackingSample, SimError> {
        self.sample_of(&self.state, reference, att)
    }

    /// The controller's sample from the state `s` it sees (the truth, or what the sensors and
    /// the filter make of it; `att` its attitude), the error against the true state.
    fn sample_of(
        &self,
        s: &AuvState,
        reference: &dyn AuvReference,
        att: &Attitude,
    ) -> Result<TrackingSample, SimError> {
        let r = reference.sample(self.t)?;
        let q = [s[X], s[Y], s[Z], s[PHI], s[THETA], s[PSI]];
        let kc = kinematic_control_with_attitude(&self.params, &q, s[U], [s[P], s[Q], s[R]], &r, att)?;
        let tau = backstepping_torques_with_attitude(&self.auv, &self.params, s, &kc, att);
        let command = actuators_for_torques_with_attitude(&self.auv, self.params.speed_floor, s, tau, att);
        let (inputs, saturation) = self.auv.saturate(&command);
        let c = [command.thrust, command.rudder, command.stern, command.bow];
        if let Some(i) = c.iter().position(|x| !x.is_finite()) {
            return Err(SimError::Diverged { t: self.t, what: format!("{} command", ["T", "δr", "δs", "δb"][i]) });
        }
        let truth = &self.state;
        let d = [r.position[0] - truth[X], r.position[1] - truth[Y], r.position[2] - truth[Z]];
        Ok(TrackingSample {
            t: self.t,
            state: *truth,
            desired_position: r.position,
            desired_angles: r.angles,
            desired_speed: r.speed,
            kinematic: kc,
            command,
            inputs,
            saturation,
            position_error: (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt(),
            nav: None,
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
        if self.world.is_some() {
            return self.step_in_world(reference, dt);
        }
        // One evaluation of sin and cos of the angles serves the law and the RK4 step.
        let att = NpsAuv::attitude(&self.state);
        let sample = self.sample_with_attitude(reference, &att)?;
        let mut next = self.state;
        self.auv.step_with_attitude(&mut next, &att, &sample.inputs, dt);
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

impl Tracker {
    /// [`Tracker::step`] in the [`TrackerWorld`]: the sensors and the filter give the state the
    /// controller sees, the command goes through the actuators' lags, the plant (with its own
    /// parameters) moves in the current; then the filter predicts over the step.
    fn step_in_world(&mut self, reference: &dyn AuvReference, dt: f64) -> Result<TrackingSample, SimError> {
        let Some(mut world) = self.world.take() else { return Err(SimError::invalid("tracking", "a world", "none")) };
        let result = self.step_with(&mut world, reference, dt);
        self.world = Some(world);
        result
    }

    fn step_with(
        &mut self,
        w: &mut TrackerWorld,
        reference: &dyn AuvReference,
        dt: f64,
    ) -> Result<TrackingSample, SimError> {
        let truth = self.state;
        let here = w.current_at([truth[X], truth[Y], truth[Z]]);
        let seen = match &mut w.nav {
            Some(nav) => nav.observe(self.t, &truth),
            None => truth,
        };
        // The sensed attitude from the true one turned by the sensors' small errors (one library
        // call per angle a step, as without sensors; `RotatedTrig` falls back to the library
        // beyond 0.1 rad).
        let att = NpsAuv::attitude(&truth);
        let seen_att = if seen[PHI] == truth[PHI] && seen[THETA] == truth[THETA] && seen[PSI] == truth[PSI] {
            att
        } else {
            RotatedTrig::stage(
                &att,
                [truth[PHI], truth[THETA], truth[PSI]],
                [seen[PHI] - truth[PHI], seen[THETA] - truth[THETA], seen[PSI] - truth[PSI]],
            )
        };
        let mut sample = self.sample_of(&seen, reference, &seen_att)?;
        if let Some(nav) = &w.nav {
            sample.nav = Some(nav.sample(&truth, here));
        }
        if let Some([thrust, rudder, stern]) = &mut w.actuators {
            let a = &sample.inputs;
            let (t, r, s) = (thrust.step(a.thrust, dt), rudder.step(a.rudder, dt), stern.step(a.stern, dt));
            sample.inputs = Actuators { thrust: t, rudder: r, stern: s, bow: -s };
        }
        // The propeller's fluctuation about its command (the plant's process noise).
        let mut applied = sample.inputs;
        if let Some(nav) = &w.nav {
            applied.thrust = nav.delivered_thrust(applied.thrust);
        }
        let mut next = truth;
        match &w.current {
            Some(c) => w.plant.step_in_current(&mut next, &att, &applied, dt, |p| c.velocity(p)),
            None => w.plant.step_with_attitude(&mut next, &att, &applied, dt),
        }
        if let Some(nav) = &mut w.nav {
            nav.predict_with(&seen, &seen_att, sample.inputs.thrust, dt);
        }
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
