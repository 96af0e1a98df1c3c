//! The scene file of the chapter-6 mission (`scenario = "auv_mission"`).

use super::SceneConfig;
use crate::sim::mission::auv::AuvMissionParams;
use crate::sim::plan::auv_poly::Boundary;
use crate::sim::robust::auv_nav::AuvSensorParams;
use crate::sim::robust::field::FlowField;
use crate::sim::scenario::auv::imperfect::{AuvActuators, AuvImperfections, NpsParameterError};
use crate::sim::scenario::auv::{Auv, ObstacleSpec, TrackingTable};
use crate::sim::scenario::Scenario;
use crate::sim::SimError;
use serde::Deserialize;

/// The `[world]` table.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldTable {
    /// Seabed depth d, m (z points down; 0 is the surface).
    pub depth: f64,
}

/// The scene file of the chapter-6 mission.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AuvScene {
    /// Always `"auv_mission"`.
    pub scenario: String,
    /// Optional window title.
    #[serde(default)]
    pub title: Option<String>,
    /// T, T_s, R_s, dt, the sensing reading and `[mission.plan]` (δ, angle steps, roll gain k, ...).
    #[serde(default)]
    pub mission: AuvMissionParams,
    /// Start time, pose (x, y, z, phi, theta, psi) and speed.
    pub start: Boundary,
    /// Goal pose and speed; its time is `start.t + mission.duration` (a `t` given here is ignored).
    pub goal: Boundary,
    /// The water column.
    pub world: WorldTable,
    /// Hills and spheres (unknown to the AUV until sensed, unless listed in `a_priori`).
    #[serde(default)]
    pub obstacles: Vec<ObstacleSpec>,
    /// Indices into `obstacles` known before the start.
    #[serde(default)]
    pub a_priori: Vec<usize>,
    /// Torque-level tracking on the NPS AUV II (section 6.4); absent: kinematic following.
    #[serde(default)]
    pub tracking: Option<TrackingTable>,
    /// Noisy sensors and the navigation EKF (issue 18; needs `[tracking]`).
    #[serde(default)]
    pub noise: Option<AuvSensorParams>,
    /// The plant differs from the controller's model (issue 18).
    #[serde(default)]
    pub parameter_error: Option<NpsParameterError>,
    /// Actuator lags and rate limits (issue 18).
    #[serde(default)]
    pub actuators: Option<AuvActuators>,
    /// An ocean current (issue 18).
    #[serde(default)]
    pub current: Option<FlowField>,
}

impl SceneConfig for AuvScene {
    const KIND: &'static str = Auv::KIND;
    fn into_scenario(self) -> Result<Box<dyn Scenario>, SimError> {
        Ok(Box::new(
            Auv::new(
                self.mission,
                self.start,
                self.goal,
                self.world.depth,
                self.obstacles,
                self.a_priori,
                self.tracking,
                self.title,
            )
            .with_imperfections(AuvImperfections {
                noise: self.noise,
                parameter_error: self.parameter_error,
                actuators: self.actuators,
                current: self.current,
            }),
        ))
    }
}
