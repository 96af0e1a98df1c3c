//! The scenario families a scene may name, and the generic load path they share.

use super::families::car_physics;
use super::families::hopper_physics;
use super::families::unicycle_physics;
use super::families::{
    auv, comparison, lie_bracket, parking, saturated, smooth, uav_formation, uav_search, SceneConfig,
};
use super::{sim_error, Origin, SceneError};
use crate::sim::scenario::Scenario;

/// The scenario families, as scene files name them.
pub fn scenario_kinds() -> &'static [&'static str] {
    &[
        lie_bracket::LieBracketScene::KIND,
        parking::ParkingScene::KIND,
        smooth::SmoothScene::KIND,
        comparison::ComparisonScene::KIND,
        saturated::SaturatedScene::KIND,
        auv::AuvScene::KIND,
        uav_search::UavSearchScene::KIND,
        uav_formation::UavFormationScene::KIND,
        car_physics::CarPhysicsScene::KIND,
        unicycle_physics::UnicyclePhysicsScene::KIND,
        hopper_physics::HopperPhysicsScene::KIND,
    ]
}

pub(super) fn kinds_in_words() -> String {
    scenario_kinds().iter().map(|k| format!("\"{k}\"")).collect::<Vec<_>>().join(", ")
}

/// Builds and simulates the scenario of family `kind` from a parsed document.
pub(super) fn build(
    kind: &str,
    doc: &toml::Table,
    locate: &dyn Fn(&str) -> Origin,
) -> Result<Box<dyn Scenario>, SceneError> {
    match kind {
        lie_bracket::LieBracketScene::KIND => build_as::<lie_bracket::LieBracketScene>(doc, locate),
        parking::ParkingScene::KIND => build_as::<parking::ParkingScene>(doc, locate),
        smooth::SmoothScene::KIND => build_as::<smooth::SmoothScene>(doc, locate),
        comparison::ComparisonScene::KIND => build_as::<comparison::ComparisonScene>(doc, locate),
        saturated::SaturatedScene::KIND => build_as::<saturated::SaturatedScene>(doc, locate),
        auv::AuvScene::KIND => build_as::<auv::AuvScene>(doc, locate),
        uav_search::UavSearchScene::KIND => build_as::<uav_search::UavSearchScene>(doc, locate),
        uav_formation::UavFormationScene::KIND => build_as::<uav_formation::UavFormationScene>(doc, locate),
        car_physics::CarPhysicsScene::KIND => build_as::<car_physics::CarPhysicsScene>(doc, locate),
        unicycle_physics::UnicyclePhysicsScene::KIND => build_as::<unicycle_physics::UnicyclePhysicsScene>(doc, locate),
        hopper_physics::HopperPhysicsScene::KIND => build_as::<hopper_physics::HopperPhysicsScene>(doc, locate),
        other => Err(SceneError::Field {
            origin: locate("scenario"),
            field: "scenario".into(),
            message: format!("unknown scenario \"{other}\"; expected one of {}", kinds_in_words()),
        }),
    }
}

fn build_as<C: SceneConfig>(
    doc: &toml::Table,
    locate: &dyn Fn(&str) -> Origin,
) -> Result<Box<dyn Scenario>, SceneError> {
    let value = toml::Value::Table(doc.clone());
    let cfg: C = serde_path_to_error::deserialize(value).map_err(|e| {
        let mut field = e.path().to_string();
        let message = one_line(e.inner().message());
        if field == "." {
            field.clear();
        }
        // An unknown key: point at the key itself.
        if let Some(name) = message.strip_prefix("unknown field `").and_then(|r| r.split('`').next()) {
            if !field.ends_with(name) {
                field = if field.is_empty() { name.to_string() } else { format!("{field}.{name}") };
            }
        }
        let shown = if field.is_empty() { "(top level)".to_string() } else { field.clone() };
        SceneError::Field { origin: locate(&field), field: shown, message }
    })?;
    let mut scenario = cfg.into_scenario().map_err(|e| sim_error(e, locate))?;
    // Ranges, the scenario's own checks, then the run: the one path a panel edit takes too.
    scenario.simulate().map_err(|e| sim_error(e, locate))?;
    Ok(scenario)
}

/// Collapses a multi-line message into one line.
fn one_line(m: &str) -> String {
    m.lines().map(str::trim).filter(|l| !l.is_empty()).collect::<Vec<_>>().join("; ")
}
