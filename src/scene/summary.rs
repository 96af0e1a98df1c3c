//! The `run --json` object of a loaded scene, shared by the command line and the web page's
//! `window.nhsim.results()`.

use super::LoadedScene;

impl LoadedScene {
    /// The `run --json` object: scenario, scene, duration, steps, final_state, then the
    /// scenario's results.
    pub fn summary_json(&self) -> serde_json::Value {
        let sc = &self.scenario;
        let mut m = serde_json::Map::new();
        m.insert("scenario".into(), serde_json::json!(sc.kind()));
        m.insert("scene".into(), serde_json::json!(self.name));
        m.insert("duration".into(), serde_json::json!(sc.duration()));
        m.insert("steps".into(), serde_json::json!(sc.run().len().saturating_sub(1)));
        m.insert("final_state".into(), serde_json::json!(sc.final_state()));
        for (k, v) in sc.results().to_json_map() {
            m.insert(k, v);
        }
        serde_json::Value::Object(m)
    }

    /// [`LoadedScene::summary_json`] as `run --json` writes it: pretty, with a final newline.
    pub fn summary_json_text(&self) -> String {
        // (A `Value` with string keys always serialises.)
        let mut text = serde_json::to_string_pretty(&self.summary_json()).unwrap_or_default();
        text.push('\n');
        text
    }
}
