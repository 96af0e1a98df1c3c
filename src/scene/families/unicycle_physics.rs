//! The scene file of the unicycle on physics (`scenario = "unicycle_physics"`, chapter 1 with
//! chapter 4's smooth stabiliser).

use super::SceneConfig;
use crate::sim::control::chained::smooth::SmoothParams;
use crate::sim::physics::diff_drive::DiffDriveBody;
use crate::sim::physics::ground::Ground;
use crate::sim::scenario::physics::car::Lane;
use crate::sim::scenario::physics::unicycle::UnicyclePhysics;
use crate::sim::scenario::{Scenario, SimSettings};
use crate::sim::SimError;
use serde::Deserialize;

/// The scene file of the unicycle on physics.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UnicyclePhysicsScene {
    /// Always `"unicycle_physics"`.
    pub scenario: String,
    /// Optional window title.
    #[serde(default)]
    pub title: Option<String>,
    /// The physics step and the horizon.
    pub sim: SimSettings,
    /// Start pose (x m, y m, θ rad); the law parks at the origin.
    pub start: [f64; 3],
    /// The chapter-4 law (`[controller]` as in `ch4_smooth.toml`).
    #[serde(default)]
    pub controller: SmoothParams,
    /// The robot.
    #[serde(default)]
    pub robot: DiffDriveBody,
    /// The ground.
    #[serde(default)]
    pub ground: Ground,
    /// Lanes side by side (none: one lane "robot" on the ground's μ).
    #[serde(default)]
    pub lanes: Vec<Lane>,
}

impl SceneConfig for UnicyclePhysicsScene {
    const KIND: &'static str = UnicyclePhysics::KIND;
    fn into_scenario(self) -> Result<Box<dyn Scenario>, SimError> {
        let lanes =
            if self.lanes.is_empty() { vec![Lane { label: "robot".into(), mu: self.ground.mu }] } else { self.lanes };
        Ok(Box::new(UnicyclePhysics::new(
            self.sim,
            self.start,
            self.robot,
            self.ground,
            lanes,
            self.controller,
            self.title,
        )))
    }
}
