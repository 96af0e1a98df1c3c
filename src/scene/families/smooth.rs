//! The scene file of the chapter-4 scenario (`scenario = "smooth_stabiliser"`).

use super::SceneConfig;
use crate::sim::control::chained::smooth::SmoothParams;
use crate::sim::scenario::chained::{Start, VehicleView};
use crate::sim::scenario::smooth::Smooth;
use crate::sim::scenario::{Scenario, SimSettings};
use crate::sim::SimError;
use serde::Deserialize;

/// The scene file of the chapter-4 scenario.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SmoothScene {
    /// Always `"smooth_stabiliser"`.
    pub scenario: String,
    /// Optional window title.
    #[serde(default)]
    pub title: Option<String>,
    /// Step and horizon.
    pub sim: SimSettings,
    /// x(t0) in the order (4.1.1); its length is the order n.
    #[serde(default)]
    pub initial_state: Option<Vec<f64>>,
    /// The controller.
    #[serde(default)]
    pub controller: SmoothParams,
    /// How the state is shown.
    #[serde(default)]
    pub vehicle: VehicleView,
    /// A noisy state sensor the law reads through (issue 18; absent: the exact state).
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

impl SceneConfig for SmoothScene {
    const KIND: &'static str = Smooth::KIND;
    fn into_scenario(self) -> Result<Box<dyn Scenario>, SimError> {
        let start = Start::new(self.initial_state, self.vehicle)?;
        let mut s = Smooth::new(self.sim, start, self.controller, self.title);
        s.noise = self.noise;
        s.imperfect = crate::sim::control::imperfect::Imperfections {
            noise: None,
            plant: self.plant,
            actuator: self.actuator,
            estimator: self.estimator,
        };
        Ok(Box::new(s))
    }
}
