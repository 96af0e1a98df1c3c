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
    /// Issue 18: a noisy state sensor the law reads through (absent: the exact state).
    #[serde(default)]
    pub noise: Option<crate::sim::control::chained::measured::StateNoise>,
    /// Issue 18: the plant's true parameters (absent: the model's).
    #[serde(default)]
    pub plant: Option<crate::sim::control::imperfect::PlantError>,
    /// Issue 18: a lag and rate limit on u1, u2 (absent: none).
    #[serde(default)]
    pub actuator: Option<crate::sim::control::imperfect::InputDynamics>,
    /// Issue 18: noisy fixes and an EKF the law can read (absent: none).
    #[serde(default)]
    pub estimator: Option<crate::sim::control::imperfect::VehicleEstimator>,
}

impl SceneConfig for SaturatedScene {
    const KIND: &'static str = Saturated::KIND;
    fn into_scenario(self) -> Result<Box<dyn Scenario>, SimError> {
        let start = Start::new(self.initial_state, self.vehicle)?;
        let mut s = Saturated::new(self.sim, start, self.controller, self.title);
        s.imperfect = crate::sim::control::imperfect::Imperfections {
            noise: self.noise,
            plant: self.plant,
            actuator: self.actuator,
            estimator: self.estimator,
        };
        Ok(Box::new(s))
    }
}
