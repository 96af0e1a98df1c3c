//! The scene file of the Lie-bracket scenario (`scenario = "lie_bracket"`, section 2.2).

use super::SceneConfig;
use crate::sim::scenario::lie_bracket::{LieBracket, LieBracketParams};
use crate::sim::scenario::{Scenario, SimSettings};
use crate::sim::SimError;
use serde::Deserialize;

/// The scene file of the Lie-bracket scenario.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LieBracketScene {
    /// Always `"lie_bracket"`.
    pub scenario: String,
    /// Optional window title.
    #[serde(default)]
    pub title: Option<String>,
    /// Step and horizon.
    pub sim: SimSettings,
    /// The scenario's parameters.
    #[serde(default)]
    pub lie_bracket: LieBracketParams,
}

impl SceneConfig for LieBracketScene {
    const KIND: &'static str = LieBracket::KIND;
    fn into_scenario(self) -> Result<Box<dyn Scenario>, SimError> {
        Ok(Box::new(LieBracket::new(self.sim, self.lie_bracket, self.title)))
    }
}
