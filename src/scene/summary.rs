//! The run's results as `run --json` writes them: `scenario`, `scene`, `duration`, `steps`,
//! `final_state`, then the scenario's own results. Lessons read their answers from it.

use super::LoadedScene;
use crate::sim::scenario::Scenario;

/// The `run --json` object of a loaded (simulated) scene.
pub fn summary_json(loaded: &LoadedScene) -> serde_json::Value {
    summary_of(loaded.scenario.as_ref(), &loaded.name)
}

/// The `run --json` object of a simulated `scenario` loaded from the scene called `name`.
pub fn summary_of(sc: &dyn Scenario, name: &str) -> serde_json::Value {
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
