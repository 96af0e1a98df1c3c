//! The scene file of the chapter-5 scenario (`scenario = "saturated_stabiliser"`).

use super::SceneConfig;
use crate::sim::control::chained::saturated::SaturatedParams;
use crate::sim::scenario::chained::{Start, VehicleView};
use crate::sim::scenario::saturated::Saturated;
use crate::sim::scenario::{Scenario, SimSettings};
use crate::sim::SimError;
use serde::Deserialize;

/// The scene file of the chapter-5 scenario.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SaturatedScene {
    /// Always `"saturated_stabiliser"`.
    pub scenario: String,
    /// Optional window title.
    #[serde(default)]
    pub title: Option<String>,
    /// Step and horizon.
    pub sim: SimSettings,
    /// x(t0) in the order (4.1.1) (or give `vehicle.start`).
    #[serde(default)]
    pub initial_state: Option<Vec<f64>>,
    /// The controller (`k`, `d`, `epsilon`, `delta1`, `delta2`, `t_m`).
    #[serde(default)]
    pub controller: SaturatedParams,
    /// How the state is shown.
    #[serde(default)]
    pub vehicle: VehicleView,
}

impl SceneConfig for SaturatedScene {
    const KIND: &'static str = Saturated::KIND;
    fn into_scenario(self) -> Result<Box<dyn Scenario>, SimError> {
        let start = Start::new(self.initial_state, self.vehicle)?;
        Ok(Box::new(Saturated::new(self.sim, start, self.controller, self.title)))
    }
}
