//! The scene-file schema of each scenario family: one `#[serde(deny_unknown_fields)]` struct
//! per family holding `scenario`, `title`, `[sim]` and the family's own tables, which are the
//! core's `pub` parameter structs. [`SceneConfig::into_scenario`] hands them to the scenario's
//! constructor; the core never sees the schema (it does not import `scene`).

pub mod auv;
pub mod car_physics;
pub mod comparison;
pub mod hopper_physics;
pub mod lie_bracket;
pub mod parking;
pub mod saturated;
pub mod smooth;
pub mod uav_formation;
pub mod uav_search;
pub mod unicycle_physics;

use crate::sim::scenario::Scenario;
use crate::sim::SimError;
use serde::de::DeserializeOwned;

/// A scene file's whole content for one scenario family, deserialised from TOML.
pub trait SceneConfig: DeserializeOwned {
    /// The value of the scene's top-level `scenario` key (the scenario's own `KIND`).
    const KIND: &'static str;
    /// Builds the scenario (not yet simulated) from the file's tables. Errors name the dotted
    /// field.
    fn into_scenario(self) -> Result<Box<dyn Scenario>, SimError>;
}
