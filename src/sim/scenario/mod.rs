//! Scenarios: a configured system, simulated over its whole horizon, that can be drawn at any time.
//!
//! A scenario owns its parameters (plain `pub` structs, see [`crate::sim::params`]). The app edits
//! them through [`Scenario::params`] and calls [`Scenario::simulate`] again: the whole horizon is
//! re-simulated at once, so the timeline and the plots always show the full run.

pub mod auv;
pub mod brockett;
pub mod chained;
pub mod chained_imperfect;
pub mod comparison;
pub mod explain;
pub mod lie_arrows;
pub mod lie_bracket;
pub mod marks;
pub mod parking;
pub mod parking_views;
pub mod physics;
pub mod results;
pub mod saturated;
pub mod smooth;
pub mod uav;

use crate::sim::draw::{Diagram, DrawList};
use crate::sim::params::Tunable;
use crate::sim::run::Run;
use crate::sim::SimError;
pub use explain::Explanation;
pub use results::Results;

/// One plot of a scenario's signals.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotSpec {
    /// Title shown above the plot.
    pub title: String,
    /// Label of the vertical axis (with unit).
    pub y_label: String,
    /// Signals drawn against time, by name.
    pub signals: Vec<String>,
    /// When set, an x–y plot: `(x signal, y signal)` pairs instead of time series.
    pub xy: Vec<(String, String)>,
    /// Line colours, one per signal (or per x–y pair), matching the vehicles in the view; empty
    /// for the plot's default palette.
    pub colors: Vec<crate::sim::draw::Rgba>,
    /// When set, a diagram the scenario computes (not drawn from the run's signals), one per time
    /// window: the app shows the last whose `from` is at or before the time cursor. Shared, so
    /// that the plots asked for every frame do not copy them.
    pub diagrams: std::sync::Arc<[Diagram]>,
    /// Computed curves, bands, levels and marked points drawn with the signals.
    pub marks: marks::PlotMarks,
    /// The tab the plot is shown under when a scenario's plots come in several groups (empty:
    /// the first group); `record --ui` and the figures show the first group.
    pub group: String,
}

impl PlotSpec {
    /// A time-series plot of `<prefix>.<signal>` for every prefix (one vehicle, method or
    /// controller each), in `colors`.
    pub fn per_prefix(
        title: &str,
        y_label: &str,
        prefixes: &[&str],
        signal: &str,
        colors: &[crate::sim::draw::Rgba],
    ) -> Self {
        PlotSpec {
            title: title.to_string(),
            y_label: y_label.to_string(),
            signals: prefixes.iter().map(|p| format!("{p}.{signal}")).collect(),
            xy: Vec::new(),
            colors: colors.to_vec(),
            diagrams: std::sync::Arc::default(),
            marks: marks::PlotMarks::default(),
            group: String::new(),
        }
    }

    /// A time-series plot of `signals`.
    pub fn time(title: &str, y_label: &str, signals: &[&str]) -> Self {
        PlotSpec {
            title: title.to_string(),
            y_label: y_label.to_string(),
            signals: signals.iter().map(|s| s.to_string()).collect(),
            xy: Vec::new(),
            colors: Vec::new(),
            diagrams: std::sync::Arc::default(),
            marks: marks::PlotMarks::default(),
            group: String::new(),
        }
    }

    /// A plot of `diagrams` (one per time window, in time order).
    pub fn diagrams(title: &str, y_label: &str, diagrams: std::sync::Arc<[Diagram]>) -> Self {
        PlotSpec { diagrams, ..PlotSpec::time(title, y_label, &[]) }
    }

    /// The plot under the tab `group`.
    pub fn in_group(self, group: &str) -> Self {
        PlotSpec { group: group.to_string(), ..self }
    }

    /// The plot with `marks`.
    pub fn with_marks(self, marks: marks::PlotMarks) -> Self {
        PlotSpec { marks, ..self }
    }

    /// The diagram shown at time `t`: the last whose `from` ≤ t (the first before any).
    pub fn diagram_at(&self, t: f64) -> Option<&Diagram> {
        self.diagrams.iter().rev().find(|d| d.from <= t).or(self.diagrams.first())
    }
}

/// A named quantity of the chapter shown in the app's quantities panel (constraint test, bracket
/// rank, displacement against ε²[g1, g2], final error, ...).
#[derive(Debug, Clone, PartialEq)]
pub struct Quantity {
    /// What it is.
    pub name: String,
    /// Its value, formatted for display.
    pub value: String,
}

impl Quantity {
    /// A quantity from a name and any displayable value.
    pub fn new(name: impl Into<String>, value: impl std::fmt::Display) -> Self {
        Quantity { name: name.into(), value: value.to_string() }
    }
}

/// A table the app shows beside the plots and `run --json` mirrors (e.g. Table 4.1 measured).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Table {
    /// Title above the table.
    pub title: String,
    /// Column headers.
    pub columns: Vec<String>,
    /// Rows of formatted cells, each as long as `columns`.
    pub rows: Vec<Vec<String>>,
    /// A line under the table (readings, units).
    pub note: String,
}

/// One input's value against its bound at the displayed time, for the input bars panel.
#[derive(Debug, Clone, PartialEq)]
pub struct InputBar {
    /// Input name (`u1`).
    pub name: String,
    /// Value at the displayed time.
    pub value: f64,
    /// The bound δ > 0: the bar spans [−limit, limit].
    pub limit: f64,
    /// True when |value| has reached the bound (within 1e-9 of it).
    pub at_limit: bool,
}

impl InputBar {
    /// A bar for `value` against `limit`, marked when the bound is hit.
    pub fn new(name: &str, value: f64, limit: f64) -> Self {
        InputBar { name: name.to_string(), value, limit, at_limit: value.abs() >= limit * (1.0 - 1e-9) }
    }
}

/// A point of the scene the user may drag in the view (a vehicle's start, a hill, a waypoint).
#[derive(Debug, Clone, PartialEq)]
pub struct Handle {
    /// Identifier passed back to [`Scenario::drag_handle`].
    pub id: usize,
    /// What dragging it changes, for the tooltip.
    pub label: String,
    /// Where it is, in display coordinates; it is dragged in the horizontal plane through it.
    pub position: glam::DVec3,
}

/// A button the panel shows for a scenario: an edit that is not one number (add or remove an
/// obstacle). [`Scenario::act`] performs it.
#[derive(Debug, Clone, PartialEq)]
pub struct Action {
    /// Identifier passed back to [`Scenario::act`].
    pub id: usize,
    /// The button's text.
    pub label: String,
}

/// How far a run that streams in has got ([`Scenario::begin_streaming`]), s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// Simulated so far.
    pub simulated: f64,
    /// The horizon.
    pub duration: f64,
}

impl Progress {
    /// A complete run of `duration` s.
    pub fn complete(duration: f64) -> Self {
        Progress { simulated: duration, duration }
    }

    /// Complete (simulated = duration) when `done`: a run whose last step time rounds short of
    /// the horizon is still complete once every step is taken.
    pub fn complete_if(self, done: bool) -> Self {
        if done {
            Progress::complete(self.duration)
        } else {
            self
        }
    }

    /// True once the whole horizon is simulated.
    pub fn is_complete(&self) -> bool {
        self.simulated >= self.duration
    }

    /// The fraction simulated, in [0, 1].
    pub fn fraction(&self) -> f64 {
        if self.duration > 0.0 {
            (self.simulated / self.duration).clamp(0.0, 1.0)
        } else {
            1.0
        }
    }
}

/// A simulated scenario.
pub trait Scenario {
    /// The scenario family as `run --json` reports it (e.g. `"lie_bracket"`).
    fn kind(&self) -> &'static str;
    /// A human title for the window and figures.
    fn title(&self) -> String;
    /// The parameters the panel may edit. After editing, call [`Scenario::simulate`].
    fn params(&mut self) -> &mut dyn Tunable;
    /// Checks what the declared ranges of [`Scenario::params`] cannot: relations between fields,
    /// the work budget ([`crate::sim::budget`]), physically impossible input (a start below the
    /// seabed or inside an obstacle). The one place a scenario's parameters are validated, for a
    /// scene file and a panel edit alike; errors name the field by its scene path.
    fn validate(&self) -> Result<(), SimError>;
    /// Simulates the whole horizon from parameters that passed [`Scenario::validate`], replacing
    /// the previous run. Call [`Scenario::simulate`] instead.
    fn simulate_validated(&mut self) -> Result<(), SimError>;
    /// Checks the parameters against their declared ranges, then [`Scenario::validate`], then
    /// simulates the whole horizon ([`Scenario::simulate_validated`]), replacing the previous run.
    fn simulate(&mut self) -> Result<(), SimError> {
        self.check_params()?;
        self.simulate_validated()
    }
    /// The checks [`Scenario::simulate`] makes before it simulates: the declared ranges, then
    /// [`Scenario::validate`].
    fn check_params(&mut self) -> Result<(), SimError> {
        if let Some((name, expected, got)) = crate::sim::params::check_ranges(self.params()).into_iter().next() {
            return Err(SimError::InvalidParameter { name, expected, got });
        }
        self.validate()
    }
    /// Starts a simulation that streams in (after a slider change, so that the view follows at
    /// once): checks as [`Scenario::simulate`] does, simulates at least the first `first` seconds
    /// and returns how far it got; [`Scenario::stream`] adds the rest, and the run, plots and
    /// drawing show what is there so far. Streamed to its end, the run is the one
    /// [`Scenario::simulate`] gives, bit for bit. A scenario that does not stream (the default)
    /// simulates the whole horizon here.
    fn begin_streaming(&mut self, _first: f64) -> Result<Progress, SimError> {
        self.simulate()?;
        Ok(Progress::complete(self.duration()))
    }
    /// Simulates about `seconds` more of a run begun by [`Scenario::begin_streaming`] (at least one
    /// step; nothing once it is complete) and returns how far it has got.
    fn stream(&mut self, _seconds: f64) -> Result<Progress, SimError> {
        Ok(Progress::complete(self.duration()))
    }
    /// The recorded run (empty before the first successful [`Scenario::simulate`]).
    fn run(&self) -> &Run;
    /// The horizon in seconds.
    fn duration(&self) -> f64;
    /// Fills `out` with what the scene shows at time `t` (clamped to the run).
    fn draw(&self, t: f64, out: &mut DrawList);
    /// The plots the app shows and `figures` renders.
    fn plots(&self) -> Vec<PlotSpec>;
    /// The chapter's quantities, for the quantities panel.
    fn quantities(&self) -> Vec<Quantity>;
    /// The final state reported by `run --json`.
    fn final_state(&self) -> Vec<f64>;
    /// The scenario's own results for `run --json` (merged into the top-level object).
    fn results(&self) -> Results;
    /// The "What you see" panel: a caption, the model, the law with its current values. None
    /// by default.
    fn explanation(&self) -> Option<Explanation> {
        None
    }
    /// Instants where a flow leg or a stage begins or ends, in time order, for stepping the
    /// timeline by stage. None by default.
    fn stage_times(&self) -> Vec<f64> {
        Vec::new()
    }
    /// Tables for the app (e.g. the measured Table 4.1). None by default.
    fn tables(&self) -> Vec<Table> {
        Vec::new()
    }
    /// Inputs against their bounds at time `t`, for the input bars. None by default.
    fn input_bars(&self, _t: f64) -> Vec<InputBar> {
        Vec::new()
    }
    /// Draggable points. None by default.
    fn handles(&self) -> Vec<Handle> {
        Vec::new()
    }
    /// Moves handle `id` to `to` (display coordinates) by editing the parameters; returns true
    /// when a parameter changed (the caller then calls [`Scenario::simulate`]).
    fn drag_handle(&mut self, _id: usize, _to: glam::DVec3) -> bool {
        false
    }
    /// The scene values that handles, actions or panels change and that [`Scenario::params`]
    /// does not visit under their scene path, as `(dotted scene path, TOML value)`; an entry
    /// replaces every visited field below its path. With the visited fields, what a link or a
    /// saved scene needs to reproduce the state (`scene::link`). None by default.
    fn scene_values(&self) -> Vec<(String, String)> {
        Vec::new()
    }
    /// Edits the panel offers as buttons. None by default.
    fn actions(&self) -> Vec<Action> {
        Vec::new()
    }
    /// Performs action `id`; returns true when a parameter changed (the caller then calls
    /// [`Scenario::simulate`]).
    fn act(&mut self, _id: usize) -> bool {
        false
    }
    /// An independent check of the last run (`run --verify`): `None` for a family without one.
    fn verify(&self) -> Option<Result<Verification, SimError>> {
        None
    }
}

/// What `run --verify` reports: the travelled path checked against the obstacles by a second,
/// independent geometry code (parry3d-f64's meshes and balls, not the planner's (6.1.3) nor the
/// formation's clearance). For the chapter-7 formations `min_distance` is the clearance, the
/// distance to a disc less the UAV's radius, miles.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Verification {
    /// Which checker ran.
    pub checker: String,
    /// Path samples checked.
    pub samples: usize,
    /// Smallest distance from a sample to an obstacle's shape, m (0 inside).
    pub min_distance: f64,
    /// Samples not provably clear of every obstacle (inside, or nearer a hill's mesh than its
    /// tessellation error).
    pub not_clear: usize,
    /// The largest hill tessellation error, m.
    pub tessellation_error: f64,
    /// Smallest and largest depth of the samples, m (the chapter-6 missions; none in the plane).
    pub depth_range: Option<(f64, f64)>,
}

/// The `[sim]` table every scene has: the fixed step and the horizon.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct SimSettings {
    /// Integration step (s). Smaller is more accurate and slower.
    pub dt: f64,
    /// Horizon (s): the whole run is simulated at once over `[0, duration]`.
    pub duration: f64,
}

impl Default for SimSettings {
    fn default() -> Self {
        SimSettings { dt: 1e-3, duration: 10.0 }
    }
}

impl SimSettings {
    /// Number of fixed steps covering the horizon (at least one).
    pub fn steps(&self) -> usize {
        ((self.duration / self.dt).round() as usize).max(1)
    }
}

impl Tunable for SimSettings {
    fn visit(&mut self, v: &mut dyn crate::sim::params::ParamVisitor) {
        use crate::sim::params::ParamMeta;
        v.begin_group("sim");
        v.real(ParamMeta::positive("dt", "s", 0.0, 0.1, "integration step"), &mut self.dt);
        v.real(ParamMeta::positive("duration", "s", 0.0, 3600.0, "horizon of the run"), &mut self.duration);
        v.end_group();
    }
}

/// Checks `[sim]` beyond the per-field ranges: the horizon must hold at least one step and at
/// most [`crate::sim::budget::MAX_STEPS`]. Returns the number of steps.
pub fn check_sim(s: &SimSettings) -> Result<u64, SimError> {
    crate::sim::budget::check_horizon("sim.dt", "sim.duration", s.dt, s.duration)
}

/// Most points of a drawn path; longer runs are thinned evenly (the view is a few hundred pixels).
const PATH_POINTS: usize = 2000;

/// The ground path of signals `x`, `y` over samples `0..end`, thinned evenly over the whole run
/// (so a growing trail does not flicker) and always ending at sample `end − 1`, at height `z`,
/// shifted by `off`. Empty when a signal is missing or `end` is 0.
pub(crate) fn xy_path(run: &Run, x: &str, y: &str, end: usize, z: f64, off: glam::DVec3) -> Vec<glam::DVec3> {
    let (Some(xs), Some(ys)) = (run.signal(x), run.signal(y)) else { return Vec::new() };
    let end = end.min(xs.values.len()).min(ys.values.len());
    if end == 0 {
        return Vec::new();
    }
    let stride = (xs.values.len() / PATH_POINTS).max(1);
    (0..end)
        .step_by(stride)
        .chain(((end - 1) % stride != 0).then_some(end - 1))
        .map(|k| glam::DVec3::new(xs.values[k], ys.values[k], z) + off)
        .collect()
}

/// `[a, b, c]` with four decimals, for the quantities panel.
pub(crate) fn fmt_vec(v: &[f64]) -> String {
    format!("[{}]", v.iter().map(|x| format!("{x:.4}")).collect::<Vec<_>>().join(", "))
}
