//! The scene file of the parking scenario (`scenario = "parallel_parking"`, section 3.1).

use super::SceneConfig;
use crate::sim::control::open_loop::{Method, OpenLoopParams};
use crate::sim::scenario::parking::{CarTask, Parking};
use crate::sim::scenario::{Scenario, SimSettings};
use crate::sim::SimError;
use serde::Deserialize;

/// The scene file of the parking scenario.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParkingScene {
    /// Always `"parallel_parking"`.
    pub scenario: String,
    /// Optional window title.
    #[serde(default)]
    pub title: Option<String>,
    /// Step and horizon.
    pub sim: SimSettings,
    /// The car and its task.
    #[serde(default)]
    pub car: CarTask,
    /// Open-loop steering parameters shared by the methods.
    #[serde(default)]
    pub open_loop: OpenLoopParams,
    /// Methods to compare, one car each: `"sinusoids"`, `"piecewise_constant"`, `"polynomial"`.
    #[serde(default = "all_methods")]
    pub methods: Vec<String>,
}

fn all_methods() -> Vec<String> {
    ["sinusoids", "piecewise_constant", "polynomial"].iter().map(|s| s.to_string()).collect()
}

impl SceneConfig for ParkingScene {
    const KIND: &'static str = Parking::KIND;
    fn into_scenario(self) -> Result<Box<dyn Scenario>, SimError> {
        if self.methods.is_empty() {
            return Err(SimError::invalid("methods", "at least one method", "an empty list"));
        }
        let mut methods = Vec::new();
        for (i, m) in self.methods.iter().enumerate() {
            let parsed = m.parse::<Method>().map_err(|_| {
                SimError::invalid(
                    &format!("methods.{i}"),
                    "one of \"sinusoids\", \"piecewise_constant\", \"polynomial\"",
                    format!("\"{m}\""),
                )
            })?;
            methods.push(parsed);
        }
        Ok(Box::new(Parking::new(self.sim, self.car, self.open_loop, methods, self.title)))
    }
}
