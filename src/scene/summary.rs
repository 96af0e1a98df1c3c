//! The run's results as `run --json` writes them: `scenario`, `scene`, `duration`, `steps`,
//! `final_state`, then the scenario's own results. Lessons, sweeps and the app's sweep panel
//! read their answers and metrics from it.

use super::LoadedScene;
use crate::sim::scenario::Scenario;

impl LoadedScene {
    /// The `run --json` object: `scenario`, `scene`, `duration`, `steps`, `final_state`, then
    /// the scenario's own results (keys in sorted order, as serde_json's map keeps them).
    pub fn summary_json(&self) -> serde_json::Value {
        scenario_summary(self.scenario.as_ref(), &self.name)
    }
}

/// The `run --json` object of a simulated `scenario` of the scene called `name`
/// ([`LoadedScene::summary_json`]).
pub fn scenario_summary(sc: &dyn Scenario, name: &str) -> serde_json::Value {
    let mut m = serde_json::Map::new();
    m.insert("scenario".into(), serde_json::json!(sc.kind()));
    m.insert("scene".into(), serde_json::json!(name));
    m.insert("duration".into(), serde_json::json!(sc.duration()));
    m.insert("steps".into(), serde_json::json!(sc.run().len().saturating_sub(1)));
    m.insert("final_state".into(), serde_json::json!(sc.final_state()));
    for (k, v) in sc.results().to_json_map() {
        m.insert(k, v);
    }
    serde_json::Value::Object(m)
}

impl LoadedScene {
    /// [`LoadedScene::summary_json`] as `run --json` writes it: pretty, with a final newline.
    pub fn summary_json_text(&self) -> String {
        // (A `Value` with string keys always serialises.)
        let mut text = serde_json::to_string_pretty(&self.summary_json()).unwrap_or_default();
        text.push('\n');
        text
    }
}
