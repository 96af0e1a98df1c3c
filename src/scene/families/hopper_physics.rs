//! The scene file of the hopping robot in flight on physics (`scenario = "hopper_physics"`,
//! section 1.2.3).

use super::SceneConfig;
use crate::sim::physics::hopper::HopperBody;
use crate::sim::scenario::physics::hopper::{HopperPhysics, Stroke};
use crate::sim::scenario::{Scenario, SimSettings};
use crate::sim::SimError;
use serde::Deserialize;

/// The scene file of the hopper on physics.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HopperPhysicsScene {
    /// Always `"hopper_physics"`.
    pub scenario: String,
    /// Optional window title.
    #[serde(default)]
    pub title: Option<String>,
    /// The physics step and the horizon.
    pub sim: SimSettings,
    /// Start (θ rad, l_l m, φ rad) of (1.2.3).
    pub start: [f64; 3],
    /// The shape loop.
    #[serde(default)]
    pub stroke: Stroke,
    /// Masses, lengths, motors.
    #[serde(default)]
    pub hopper: HopperBody,
}

impl SceneConfig for HopperPhysicsScene {
    const KIND: &'static str = HopperPhysics::KIND;
    fn into_scenario(self) -> Result<Box<dyn Scenario>, SimError> {
        Ok(Box::new(HopperPhysics::new(self.sim, self.start, self.stroke, self.hopper, self.title)))
    }
}
