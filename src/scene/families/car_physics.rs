//! The scene file of the car on physics (`scenario = "car_physics"`, chapter 1 with section 3.1
//! or chapter 5 driving).

use super::SceneConfig;
use crate::sim::control::chained::saturated::SaturatedParams;
use crate::sim::control::open_loop::{Method, OpenLoopParams};
use crate::sim::physics::car::CarBody;
use crate::sim::physics::ground::Ground;
use crate::sim::scenario::parking::CarTask;
use crate::sim::scenario::physics::car::{CarPhysics, Lane};
use crate::sim::scenario::physics::car_lane::CarController;
use crate::sim::scenario::{Scenario, SimSettings};
use crate::sim::SimError;
use serde::Deserialize;

/// The scene file of the car on physics.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CarPhysicsScene {
    /// Always `"car_physics"`.
    pub scenario: String,
    /// Optional window title.
    #[serde(default)]
    pub title: Option<String>,
    /// The physics step and the horizon.
    pub sim: SimSettings,
    /// `"open_loop"` (section 3.1, with `method`) or `"saturated"` (chapter 5, parks at the origin).
    pub controller: String,
    /// The open-loop method: `"sinusoids"`, `"piecewise_constant"` or `"polynomial"`.
    #[serde(default = "default_method")]
    pub method: String,
    /// Time scaling of the open-loop plan (2: twice as fast).
    #[serde(default = "one")]
    pub speed_scale: f64,
    /// Wheelbase, start, goal.
    #[serde(default)]
    pub car: CarTask,
    /// The physical car.
    #[serde(default)]
    pub car_body: CarBody,
    /// The ground.
    #[serde(default)]
    pub ground: Ground,
    /// Lanes side by side (none: one lane "car" on the ground's μ).
    #[serde(default)]
    pub lanes: Vec<Lane>,
    /// Open-loop parameters.
    #[serde(default)]
    pub open_loop: OpenLoopParams,
    /// The saturated law's parameters (n = 4: three ε).
    #[serde(default)]
    pub saturated: Option<SaturatedParams>,
}

fn default_method() -> String {
    "sinusoids".into()
}

fn one() -> f64 {
    1.0
}

impl SceneConfig for CarPhysicsScene {
    const KIND: &'static str = CarPhysics::KIND;
    fn into_scenario(self) -> Result<Box<dyn Scenario>, SimError> {
        let controller = match self.controller.as_str() {
            "open_loop" => {
                let method = self.method.parse::<Method>().map_err(|_| {
                    SimError::invalid(
                        "method",
                        "one of \"sinusoids\", \"piecewise_constant\", \"polynomial\"",
                        format!("\"{}\"", self.method),
                    )
                })?;
                CarController::open_loop(method, self.open_loop, self.speed_scale)
            }
            "saturated" => CarController::saturated(
                self.saturated
                    .unwrap_or(SaturatedParams { epsilon: vec![0.1428, 0.2857, 0.5714], ..SaturatedParams::default() }),
            ),
            other => {
                return Err(SimError::invalid("controller", "\"open_loop\" or \"saturated\"", format!("\"{other}\"")))
            }
        };
        let lanes =
            if self.lanes.is_empty() { vec![Lane { label: "car".into(), mu: self.ground.mu }] } else { self.lanes };
        Ok(Box::new(CarPhysics::new(self.sim, self.car, self.car_body, self.ground, lanes, controller, self.title)))
    }
}
