//! What both chapter-7 scenarios share besides the map: the `[sim]` table ([`UavSimSettings`])
//! and the renaming of a core error's field into the scene's dotted path.

use crate::sim::params::{ParamMeta, ParamVisitor, Tunable};
use crate::sim::SimError;
use serde::Deserialize;

/// The `[sim]` table of the chapter-7 scenes.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct UavSimSettings {
    /// Fixed step (s): the planner's step (search) or the RK4 step and sensing sampling period
    /// (formation).
    pub dt: f64,
    /// Horizon (s).
    pub duration: f64,
    /// Formation: record every this many steps (the search records every step).
    pub record_every: usize,
}

impl Default for UavSimSettings {
    fn default() -> Self {
        UavSimSettings { dt: 0.05, duration: 60.0, record_every: 1 }
    }
}

impl Tunable for UavSimSettings {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        v.begin_group("sim");
        v.real(
            ParamMeta::positive("dt", "s", 0.0, 10.0, "fixed step (formation: sensing sampling period)"),
            &mut self.dt,
        );
        v.real(ParamMeta::positive("duration", "s", 0.0, 1e6, "horizon of the run"), &mut self.duration);
        v.integer(
            ParamMeta::new("record_every", "", 1.0, 1e6, "formation: steps per recorded sample"),
            &mut self.record_every,
        );
        v.end_group();
    }
}

impl UavSimSettings {
    /// Checks that the horizon holds at least one step and at most
    /// [`crate::sim::budget::MAX_STEPS`]; returns the number of steps.
    pub(super) fn check(&self) -> Result<u64, SimError> {
        crate::sim::budget::check_horizon("sim.dt", "sim.duration", self.dt, self.duration)
    }
}

/// Renames a core error's field into the scene's dotted path: `dt`/`horizon`/`record_every`
/// live in `[sim]`, everything else under `group`.
pub(super) fn in_scene(e: SimError, group: &str) -> SimError {
    match e {
        SimError::InvalidParameter { name, expected, got } => {
            let name = match name.as_str() {
                "dt" => "sim.dt".to_string(),
                "horizon" => "sim.duration".to_string(),
                "record_every" => "sim.record_every".to_string(),
                _ => format!("{group}.{name}"),
            };
            SimError::InvalidParameter { name, expected, got }
        }
        SimError::Singular { what, at } => SimError::Singular { what, at: format!("{group}.{at}") },
        other => other,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn core_errors_get_scene_paths() {
        let e = in_scene(SimError::invalid("alpha", "x", 1), "groups.team");
        assert!(matches!(e, SimError::InvalidParameter { ref name, .. } if name == "groups.team.alpha"));
        let e = in_scene(SimError::invalid("horizon", "x", 1), "search");
        assert!(matches!(e, SimError::InvalidParameter { ref name, .. } if name == "sim.duration"));
    }
}
