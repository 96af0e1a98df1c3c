//! The NPS AUV II under the torque-level tracker of section 6.4 as a mission's vehicle
//! ([`TrackerFollower`]).

use super::follower::{Follower, FollowerState};
use crate::sim::control::auv_tracking::{
    ActuatorCheck, FeasibilityParams, Tracker, TrackerWorld, TrackingParams, TrackingSample,
};
use crate::sim::model::auv_kinematics::{plan_pitch, AuvPose, PitchSign};
use crate::sim::model::nps_auv::{AuvState, NpsAuv, PHI, PSI, THETA, U, X, Y, Z};
use crate::sim::plan::auv_poly::{Boundary, Plan};
use crate::sim::SimError;

/// The NPS AUV II under [`Tracker`] as the mission loop's vehicle ([`Follower`]): every step it
/// tracks the mission's current plan at the torque level; replans start from the state it
/// reports. Poses are converted between the vehicle's pitch (θ > 0 nose up, as (6.1.1) prints it)
/// and the plan's ([`plan_pitch`]).
#[derive(Debug, Clone)]
pub struct TrackerFollower {
    auv: NpsAuv,
    params: TrackingParams,
    pitch: PitchSign,
    /// The vehicle's state at the mission start; `None`: the start boundary at its speed.
    initial: Option<AuvState>,
    tracker: Option<Tracker>,
    /// One sample per step, at each step's start.
    pub samples: Vec<TrackingSample>,
    /// The planner's judge of what this vehicle can fly (issue 18), when set.
    check: Option<ActuatorCheck>,
    /// The imperfect world the vehicle flies in (issue 18), when set.
    world: Option<TrackerWorld>,
}

impl TrackerFollower {
    /// A follower for plans of pitch sign `pitch`, starting in `initial` (or on the mission's
    /// start boundary).
    pub fn new(auv: NpsAuv, params: TrackingParams, pitch: PitchSign, initial: Option<AuvState>) -> TrackerFollower {
        TrackerFollower { auv, params, pitch, initial, tracker: None, samples: Vec::new(), check: None, world: None }
    }

    /// The follower with the planner asked to respect its actuators under `settings`
    /// ([`ActuatorCheck`]; off when `settings.enabled` is false).
    pub fn with_feasibility(mut self, settings: FeasibilityParams) -> TrackerFollower {
        self.check = Some(ActuatorCheck::new(self.auv, self.params, settings));
        self
    }

    /// The follower flying in `world` (noise and its filter, a current, lags, a different plant):
    /// every reset starts from a copy of it.
    pub fn in_world(mut self, world: Option<TrackerWorld>) -> TrackerFollower {
        self.world = world;
        self
    }

    /// The vehicle's state at the mission's `start`: its own initial state, or the start
    /// boundary at its speed.
    pub fn initial_state(&self, start: &Boundary) -> AuvState {
        let p = &start.pose;
        self.initial.unwrap_or_else(|| {
            NpsAuv::state([p.x, p.y, p.z, p.phi, plan_pitch(p.theta, self.pitch), p.psi], start.speed)
        })
    }

    /// The vehicle's state now, if started.
    pub fn state(&self) -> Option<&AuvState> {
        self.tracker.as_ref().map(Tracker::state)
    }

    fn report(&self, s: &AuvState) -> FollowerState {
        FollowerState {
            pose: AuvPose {
                x: s[X],
                y: s[Y],
                z: s[Z],
                phi: s[PHI],
                theta: plan_pitch(s[THETA], self.pitch),
                psi: s[PSI],
            },
            speed: s[U],
        }
    }
}

impl Follower for TrackerFollower {
    fn reset(&mut self, start: &Boundary) -> Result<FollowerState, SimError> {
        let state = self.initial_state(start);
        let mut tracker = Tracker::new(self.auv, self.params, start.t, state)?;
        if let Some(w) = &self.world {
            tracker = tracker.in_world(w.clone());
        }
        self.tracker = Some(tracker);
        self.samples.clear();
        Ok(self.report(&state))
    }

    fn step(&mut self, reference: &Plan, _t: f64, dt: f64) -> Result<FollowerState, SimError> {
        let Some(tracker) = self.tracker.as_mut() else {
            return Err(SimError::invalid("tracking", "a follower reset before its first step", "not started"));
        };
        let sample = tracker.step(reference, dt)?;
        self.samples.push(sample);
        let s = *tracker.state();
        Ok(self.report(&s))
    }

    fn plan_check(&self) -> Option<&ActuatorCheck> {
        self.check.as_ref()
    }
}
