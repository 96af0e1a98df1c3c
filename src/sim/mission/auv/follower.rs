//! The vehicle of a mission ([`Follower`]), and the one that follows the plan by its kinematics
//! ([`KinematicFollower`]).

use crate::sim::control::auv_tracking::ActuatorCheck;
use crate::sim::math::ode::Rk4;
use crate::sim::model::auv_kinematics::{kinematics, AuvControls, AuvPose};
use crate::sim::plan::auv_poly::{Boundary, Plan};
use crate::sim::SimError;

/// The state a follower reports: its pose and speed.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FollowerState {
    /// Pose `(x, y, z, φ, θ, ψ)`.
    pub pose: AuvPose,
    /// Longitudinal speed v, m/s.
    pub speed: f64,
}

/// A vehicle that follows a reference plan: the kinematics under the reference controls by
/// default ([`KinematicFollower`]), a dynamics tracker later.
pub trait Follower {
    /// Places the vehicle at the mission's `start` (or where it really starts, for a vehicle with
    /// its own initial state); returns its state there.
    fn reset(&mut self, start: &Boundary) -> Result<FollowerState, SimError>;
    /// Advances from `t` to `t + dt` following `reference`; the state at `t + dt`.
    fn step(&mut self, reference: &Plan, t: f64, dt: f64) -> Result<FollowerState, SimError>;
    /// The judge of which plans this vehicle can fly (issue 18), when it has actuator limits the
    /// planner should respect; `None` (the default): every collision-free plan is flown.
    fn plan_check(&self) -> Option<&ActuatorCheck> {
        None
    }
}

/// Integrates (6.1.1)–(6.1.2) under the plan's reference controls (6.2.4)–(6.2.5) with RK4.
#[derive(Debug, Clone)]
pub struct KinematicFollower {
    q: [f64; 6],
    controls: AuvControls,
    rk: Rk4,
}

impl Default for KinematicFollower {
    fn default() -> Self {
        KinematicFollower { q: [0.0; 6], controls: AuvControls::default(), rk: Rk4::new(6) }
    }
}

impl Follower for KinematicFollower {
    fn reset(&mut self, start: &Boundary) -> Result<FollowerState, SimError> {
        self.q = start.pose.to_array();
        self.controls = AuvControls { v: start.speed, ..AuvControls::default() };
        Ok(FollowerState { pose: start.pose, speed: start.speed })
    }

    fn step(&mut self, reference: &Plan, t: f64, dt: f64) -> Result<FollowerState, SimError> {
        let pitch = reference.family.pitch;
        let mut err = None;
        let mut f = |tt: f64, x: &[f64], dx: &mut [f64]| {
            let r = reference.controls(tt).and_then(|c| kinematics(&[x[0], x[1], x[2], x[3], x[4], x[5]], &c, pitch));
            match r {
                Ok(qd) => dx.copy_from_slice(&qd),
                Err(e) => {
                    dx.iter_mut().for_each(|d| *d = 0.0);
                    err.get_or_insert(e);
                }
            }
        };
        self.rk.step(&mut f, t, &mut self.q, dt);
        if let Some(e) = err {
            return Err(e);
        }
        if self.q.iter().any(|v| !v.is_finite()) {
            return Err(SimError::Diverged { t: t + dt, what: "AUV pose".into() });
        }
        self.controls = reference.controls(t + dt)?;
        Ok(FollowerState { pose: AuvPose::from_array(self.q), speed: self.controls.v })
    }
}
