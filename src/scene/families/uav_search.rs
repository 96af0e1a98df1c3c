//! The scene file of the chapter-7 search mission (`scenario = "uav_search"`).

use super::SceneConfig;
use crate::sim::scenario::uav::map::MapView;
use crate::sim::scenario::uav::search::UavSearch;
use crate::sim::scenario::uav::settings::UavSimSettings;
use crate::sim::scenario::Scenario;
use crate::sim::uav::mission::SearchParams;
use crate::sim::SimError;
use serde::Deserialize;

/// The scene file of the search mission (section 7.4, Figs. 7.7–7.8).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UavSearchScene {
    /// Always `"uav_search"`.
    pub scenario: String,
    /// Optional window title.
    #[serde(default)]
    pub title: Option<String>,
    /// Step and horizon.
    pub sim: UavSimSettings,
    /// Fly only the first `uav_count` starts (all when absent).
    #[serde(default)]
    pub uav_count: Option<usize>,
    /// The mission (region, starts, polygons, targets, R_s, planner).
    #[serde(default)]
    pub search: SearchParams,
    /// What the map shows.
    #[serde(default)]
    pub view: MapView,
}

impl SceneConfig for UavSearchScene {
    const KIND: &'static str = UavSearch::KIND;
    fn into_scenario(self) -> Result<Box<dyn Scenario>, SimError> {
        Ok(Box::new(UavSearch::new(self.sim, self.uav_count, self.search, self.view, self.title)))
    }
}
