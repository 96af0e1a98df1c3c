//! The scene file of chapter-7 formation flight (`scenario = "uav_formation"`).

use std::collections::BTreeMap;

use super::SceneConfig;
use crate::sim::scenario::uav::formation::UavFormation;
use crate::sim::scenario::uav::map::MapView;
use crate::sim::scenario::uav::settings::UavSimSettings;
use crate::sim::scenario::Scenario;
use crate::sim::uav::coverage::Rect;
use crate::sim::uav::formation::params::FormationParams;
use crate::sim::uav::Vec2;
use crate::sim::SimError;
use serde::Deserialize;

/// The scene file of formation flight (section 7.3, Figs. 7.9–7.11).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UavFormationScene {
    /// Always `"uav_formation"`.
    pub scenario: String,
    /// Optional window title.
    #[serde(default)]
    pub title: Option<String>,
    /// Step, horizon, recording stride.
    pub sim: UavSimSettings,
    /// The map drawn under the flight (Table 7.1 by default).
    #[serde(default)]
    pub region: Rect,
    /// Targets drawn on the map (markers), miles.
    #[serde(default)]
    pub targets: Vec<Vec2>,
    /// Fly only the first `uav_count` starts of every group (all when absent or 0; the
    /// switching matrices S1–S3 need 6).
    #[serde(default)]
    pub uav_count: usize,
    /// Independent formations by name (`[groups.team]`); UAVs are numbered through them in
    /// name order.
    pub groups: BTreeMap<String, FormationParams>,
    /// What the map shows.
    #[serde(default)]
    pub view: MapView,
}

impl SceneConfig for UavFormationScene {
    const KIND: &'static str = UavFormation::KIND;
    fn into_scenario(self) -> Result<Box<dyn Scenario>, SimError> {
        let s =
            UavFormation::new(self.sim, self.region, self.targets, self.uav_count, self.groups, self.view, self.title);
        Ok(Box::new(s))
    }
}
