//! Preparing and making a sweep's runs: the scene is read once, loaded without the varied
//! values (its results fix the row schema), each varied path is checked, then the runs are
//! made on all cores and their rows passed to the sinks in run order.
//!
//! A run is the scene loaded with the fixed `--set` overrides and one `PATH=VALUE` per axis
//! ([`crate::scene::load_str`], the same code `nhsim run` uses); its row is the varied values
//! and [`crate::scene::LoadedScene::summary_json`] flattened. A run that fails to load or
//! simulate, or panics, is a row with its error.

use std::ops::Range;
use std::panic::{catch_unwind, AssertUnwindSafe};

use super::plan::{Plan, Shard};
use super::pool::run_ordered;
use super::row::{Cell, Schema};
use super::sink::RowSink;
use super::SweepError;
use crate::scene::{self, Origin, SceneError, SceneSource};

/// What a sweep is: a scene, fixed overrides, the plan of runs and the shard this process makes.
#[derive(Debug, Clone)]
pub struct SweepSpec {
    /// The scene.
    pub scene: SceneSource,
    /// Fixed `--set` overrides (and `sim.duration=` for `--duration`), applied before the varied values.
    pub set: Vec<String>,
    /// The runs.
    pub plan: Plan,
    /// The part this process makes (`None`: all).
    pub shard: Option<Shard>,
}

/// A scene's text, read once for every run.
#[derive(Debug, Clone)]
pub struct SceneText {
    /// The TOML text.
    pub text: String,
    /// How errors name it (the path, or `scenes/<name>.toml`).
    pub label: String,
    /// The scene's name (file stem or shipped name).
    pub name: String,
}

impl SceneText {
    /// Reads `source` once.
    pub fn read(source: &SceneSource) -> Result<SceneText, SceneError> {
        let text = match source {
            SceneSource::File(p) => scene::read_scene_text(p)?,
            SceneSource::Shipped(s) => s.text.to_string(),
            SceneSource::Text(t) => t.text.clone(),
        };
        Ok(SceneText { text, label: source.label(), name: source.name() })
    }

    /// Loads it with `set`: the `run --json` object, or the error.
    pub fn results(&self, set: &[String]) -> Result<serde_json::Value, SceneError> {
        let mut loaded = scene::load_str(&self.text, &self.label, set)?;
        loaded.name = self.name.clone();
        Ok(loaded.summary_json())
    }

    /// [`SceneText::results`], with a panic of the scenario caught as [`RunError::Panic`].
    pub fn results_guarded(&self, set: &[String]) -> Result<serde_json::Value, RunError> {
        match catch_unwind(AssertUnwindSafe(|| self.results(set))) {
            Ok(Ok(j)) => Ok(j),
            Ok(Err(e)) => Err(RunError::Scene(e)),
            Err(panic) => {
                let what = panic
                    .downcast_ref::<&str>()
                    .map(|s| s.to_string())
                    .or_else(|| panic.downcast_ref::<String>().cloned())
                    .unwrap_or_else(|| "no message".into());
                Err(RunError::Panic(what))
            }
        }
    }
}

/// Why one run has no results.
#[derive(Debug)]
pub enum RunError {
    /// The scene did not load or simulate with the run's values.
    Scene(SceneError),
    /// The scenario panicked (a bug in nhsim: the row says so rather than ending the sweep).
    Panic(String),
}

impl std::fmt::Display for RunError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RunError::Scene(e) => write!(f, "{e}"),
            RunError::Panic(m) => write!(f, "the run panicked (a bug in nhsim, please report it): {m}"),
        }
    }
}

/// A sweep ready to run: its scene read, its schema fixed.
#[derive(Debug, Clone)]
pub struct Prepared {
    /// What was asked.
    pub spec: SweepSpec,
    /// The scene.
    pub scene: SceneText,
    /// The scenario family (`smooth_stabiliser`).
    pub scenario: String,
    /// The row columns.
    pub schema: Schema,
    /// The runs this process makes.
    pub range: Range<usize>,
}

/// True when `e`, from loading with `arg` set, says the path itself is wrong (no such field,
/// not a table, an index past the end, a value of the wrong type), not the value.
fn path_error(e: &SceneError, arg: &str) -> Option<String> {
    match e {
        SceneError::Override { message, .. } => Some(message.clone()),
        SceneError::Field { origin: Origin::Override(a), field, message }
            if a == arg && (message.starts_with("unknown field") || message.starts_with("invalid type")) =>
        {
            Some(format!("field `{field}`: {message}"))
        }
        _ => None,
    }
}

/// Reads the scene, loads it without the varied values (its results fix the columns) and
/// checks that every varied path exists (loading it at its first value).
pub fn prepare(spec: SweepSpec) -> Result<Prepared, SweepError> {
    let scene = SceneText::read(&spec.scene)?;
    let reference = match scene.results_guarded(&spec.set) {
        Ok(j) => j,
        Err(RunError::Scene(e)) => return Err(e.into()),
        Err(e) => return Err(SweepError::Panic { scene: scene.label.clone(), message: e.to_string() }),
    };
    let scenario = reference.get("scenario").and_then(|s| s.as_str()).unwrap_or_default().to_string();
    for axis in &spec.plan.axes {
        let probe = format!("{}={}", axis.path, axis.first().toml);
        let mut set = spec.set.clone();
        set.push(probe.clone());
        if let Err(RunError::Scene(e)) = scene.results_guarded(&set) {
            if let Some(why) = path_error(&e, &probe) {
                return Err(SweepError::arg(
                    "--vary",
                    &axis.arg,
                    format!("`{}` cannot be set in {}: {why}", axis.path, scene.label),
                ));
            }
        }
    }
    let varied: Vec<(String, _)> = spec.plan.axes.iter().map(|a| (a.path.clone(), a.column_type())).collect();
    let schema = Schema::new(&varied, &reference);
    let total = spec.plan.total;
    let range = spec.shard.map_or(0..total, |s| s.range(total));
    Ok(Prepared { spec, scene, scenario, schema, range })
}

impl Prepared {
    /// The row of run `r`, made now on the calling thread, reusing what the previous run on this
    /// thread built from the same inputs (`sim::math::reuse`: the chapter-4 law's DRE table, when
    /// only the initial state beyond x1 varies): bit for bit [`Prepared::make_row_plain`]
    /// (`tests/sweep_speed.rs`).
    pub fn make_row(&self, r: usize) -> Vec<Cell> {
        crate::sim::math::reuse::with_reuse(|| self.make_row_plain(r))
    }

    /// The row of run `r` as `nhsim run` makes it: everything built anew.
    pub fn make_row_plain(&self, r: usize) -> Vec<Cell> {
        let plan = &self.spec.plan;
        let point = plan.point(r);
        let set = plan.overrides(&self.spec.set, &point);
        let cells: Vec<Cell> = point.into_iter().map(|v| v.cell).collect();
        match self.scene.results_guarded(&set) {
            Ok(results) => self.schema.row(r, cells, Ok(&results)),
            Err(e) => self.schema.row(r, cells, Err(&e.to_string())),
        }
    }

    /// Makes runs `from..self.range.end` on `threads` threads and passes their rows in order to
    /// every sink and then to `progress(run)`. Stops handing out runs when `stop()` is true;
    /// returns the end of the runs written (a prefix: `self.range.end` when all were).
    pub fn execute(
        &self,
        from: usize,
        threads: usize,
        sinks: &mut [Box<dyn RowSink + '_>],
        stop: &(dyn Fn() -> bool + Sync),
        progress: &mut dyn FnMut(usize),
    ) -> Result<usize, SweepError> {
        // The runs fill the threads: a run's own second thread (the chapter-4 analysis beside its
        // simulation, `sim::parallel::pipeline`) would only compete with them. One thread gives
        // the same bits (`tests/one_thread.rs`).
        super::pool::keep_freed_memory();
        let inner = if threads > 1 { 1 } else { crate::sim::parallel::threads() };
        let work = |r: usize| crate::sim::parallel::with_threads(inner, || self.make_row(r));
        let window = threads.max(1) * 64;
        run_ordered(from..self.range.end, threads, window, &work, stop, &mut |r, row: Vec<Cell>| {
            for s in sinks.iter_mut() {
                s.write_row(&row)?;
            }
            progress(r);
            Ok(())
        })
    }
}
