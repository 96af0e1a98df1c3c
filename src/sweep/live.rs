//! Sweeps while the app runs: a map of a metric over two parameters, filled on background
//! threads, coarse cells first, restarted whenever the parameters change.
//!
//! The app edits a scenario's parameter structs, not its scene file, so a live sweep works on
//! [`Tunable`] values: a [`Snapshot`] of every field in visit order is taken from the app's
//! scenario; each worker loads the scene once per job, then for every cell writes the snapshot
//! and the cell's two values into its own scenario ([`apply`]), simulates, and reads the metric
//! from the `run --json` object ([`crate::scene::scenario_summary`], flattened as a sweep's
//! rows are). The parameters' names are their scene paths (`initial_state.1`,
//! `controller.alpha`), so a cell is the `nhsim run --set` of those values.

use std::sync::mpsc::{channel, Receiver, Sender};
use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;
use std::time::Instant;

use super::engine::SceneText;
use super::row::{flatten, Cell};
use crate::sim::params::{ParamMeta, ParamVisitor, Tunable};

/// One field's value, as a snapshot holds it.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamValue {
    /// A real field.
    Real(f64),
    /// An integer field.
    Integer(usize),
    /// A choice.
    Choice(String),
    /// A switch.
    Flag(bool),
}

/// Every field of a scenario's parameters, in visit order.
pub type Snapshot = Vec<ParamValue>;

/// A real parameter a map can sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct RealParam {
    /// Its place among the real fields, in visit order.
    pub index: usize,
    /// Its scene path (`controller.alpha`).
    pub path: String,
    /// What the panel calls it.
    pub label: String,
    /// Its valid range.
    pub min: f64,
    /// Its valid range.
    pub max: f64,
    /// Its current value.
    pub value: f64,
}

#[derive(Default)]
struct Collect {
    prefix: Vec<String>,
    snapshot: Snapshot,
    reals: Vec<RealParam>,
}

impl ParamVisitor for Collect {
    fn real(&mut self, meta: ParamMeta<'_>, value: &mut f64) {
        let mut path = self.prefix.join(".");
        if !path.is_empty() {
            path.push('.');
        }
        path.push_str(meta.name);
        let label = meta.label.map_or_else(|| path.clone(), |l| format!("{l} ({path})"));
        let index = self.reals.len();
        self.reals.push(RealParam { index, path, label, min: meta.min, max: meta.max, value: *value });
        self.snapshot.push(ParamValue::Real(*value));
    }
    fn integer(&mut self, _meta: ParamMeta<'_>, value: &mut usize) {
        self.snapshot.push(ParamValue::Integer(*value));
    }
    fn choice(&mut self, _meta: ParamMeta<'_>, _options: &[&str], value: &mut String) {
        self.snapshot.push(ParamValue::Choice(value.clone()));
    }
    fn flag(&mut self, _meta: ParamMeta<'_>, value: &mut bool) {
        self.snapshot.push(ParamValue::Flag(*value));
    }
    fn begin_group(&mut self, name: &str) {
        self.prefix.push(name.to_string());
    }
    fn end_group(&mut self) {
        self.prefix.pop();
    }
}

/// The snapshot of `t` and its real parameters.
pub fn snapshot(t: &mut dyn Tunable) -> (Snapshot, Vec<RealParam>) {
    let mut c = Collect::default();
    t.visit(&mut c);
    (c.snapshot, c.reals)
}

struct Apply<'a> {
    values: Option<&'a [ParamValue]>,
    set: &'a [(usize, f64)],
    field: usize,
    real: usize,
    mismatch: bool,
}

impl Apply<'_> {
    fn next(&mut self) -> Option<&ParamValue> {
        let v = self.values.and_then(|v| v.get(self.field));
        self.field += 1;
        if self.values.is_some() && v.is_none() {
            self.mismatch = true;
        }
        v
    }
}

impl ParamVisitor for Apply<'_> {
    fn real(&mut self, _meta: ParamMeta<'_>, value: &mut f64) {
        let k = self.real;
        self.real += 1;
        match self.next().cloned() {
            Some(ParamValue::Real(x)) => *value = x,
            Some(_) => self.mismatch = true,
            None => {}
        }
        if let Some(&(_, x)) = self.set.iter().find(|(i, _)| *i == k) {
            *value = x;
        }
    }
    fn integer(&mut self, _meta: ParamMeta<'_>, value: &mut usize) {
        match self.next().cloned() {
            Some(ParamValue::Integer(x)) => *value = x,
            Some(_) => self.mismatch = true,
            None => {}
        }
    }
    fn choice(&mut self, _meta: ParamMeta<'_>, _options: &[&str], value: &mut String) {
        match self.next().cloned() {
            Some(ParamValue::Choice(x)) => *value = x,
            Some(_) => self.mismatch = true,
            None => {}
        }
    }
    fn flag(&mut self, _meta: ParamMeta<'_>, value: &mut bool) {
        match self.next().cloned() {
            Some(ParamValue::Flag(x)) => *value = x,
            Some(_) => self.mismatch = true,
            None => {}
        }
    }
}

/// Writes `snapshot` (when given) into `t`, then the real parameters `set` (`(index, value)`);
/// false when the snapshot does not fit `t`'s fields.
pub fn apply(t: &mut dyn Tunable, snapshot: Option<&[ParamValue]>, set: &[(usize, f64)]) -> bool {
    let mut a = Apply { values: snapshot, set, field: 0, real: 0, mismatch: false };
    t.visit(&mut a);
    !a.mismatch && snapshot.is_none_or(|s| a.field == s.len())
}

/// The order a `nx × ny` map is filled in: every 8th cell of every 8th row first, then every
/// 4th, 2nd, and the rest, so the whole map shows early and sharpens.
pub fn coarse_to_fine(nx: usize, ny: usize) -> Vec<usize> {
    let mut order = Vec::with_capacity(nx * ny);
    let mut seen = vec![false; nx * ny];
    for s in [8, 4, 2, 1] {
        for j in (0..ny).step_by(s) {
            for i in (0..nx).step_by(s) {
                let k = j * nx + i;
                if !seen[k] {
                    seen[k] = true;
                    order.push(k);
                }
            }
        }
    }
    order
}

/// What a map is of.
#[derive(Debug, Clone)]
pub struct LiveSpec {
    /// The scene (read once).
    pub scene: Arc<SceneText>,
    /// The app's parameters.
    pub snapshot: Arc<Snapshot>,
    /// The horizontal parameter (real index) and its values.
    pub x: (usize, Vec<f64>),
    /// The vertical parameter and its values.
    pub y: (usize, Vec<f64>),
    /// The flattened result key shown (`settling_time_2pct`).
    pub metric: String,
}

struct Job {
    gen: u64,
    spec: LiveSpec,
    order: Vec<usize>,
    next: usize,
}

struct Shared {
    job: Mutex<(Option<Job>, bool)>,
    wake: Condvar,
}

/// One cell's outcome: the metric, or why there is none.
type Outcome = Result<f64, String>;

/// A map being filled on background threads.
pub struct LiveSweep {
    shared: Arc<Shared>,
    rx: Receiver<(u64, usize, Outcome)>,
    workers: Vec<JoinHandle<()>>,
    gen: u64,
    /// Cells across.
    pub nx: usize,
    /// Cells up.
    pub ny: usize,
    /// Each cell's metric once made (row-major from the bottom row).
    pub values: Vec<Option<Outcome>>,
    /// Cells made.
    pub done: usize,
    started: Instant,
    /// Seconds from the start until the first cell arrived, and until the last.
    pub first_s: Option<f64>,
    /// Seconds until the map was full.
    pub full_s: Option<f64>,
}

fn cell_value(scene: &SceneText, loaded: &mut crate::scene::LoadedScene, spec: &LiveSpec, cell: usize) -> Outcome {
    let nx = spec.x.1.len();
    let (i, j) = (cell % nx, cell / nx);
    let set = [(spec.x.0, spec.x.1[i]), (spec.y.0, spec.y.1[j])];
    let sc = loaded.scenario.as_mut();
    if !apply(sc.params(), Some(&spec.snapshot), &set) {
        return Err("the scene's parameters changed shape".into());
    }
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| sc.simulate()));
    match result {
        Ok(Ok(())) => {}
        Ok(Err(e)) => return Err(e.to_string()),
        Err(_) => return Err("the run panicked".into()),
    }
    let json = crate::scene::scenario_summary(sc, &scene.name);
    match flatten(&json).into_iter().find(|(k, _)| *k == spec.metric).map(|(_, c)| c) {
        Some(Cell::Bool(b)) => Ok(b as u8 as f64),
        Some(c) => c.number().ok_or_else(|| format!("{} is empty", spec.metric)),
        None => Err(format!("no result {}", spec.metric)),
    }
}

fn worker(shared: Arc<Shared>, tx: Sender<(u64, usize, Outcome)>) {
    let mut cached: Option<(u64, crate::scene::LoadedScene)> = None;
    loop {
        let (gen, spec, cell) = {
            let mut g = shared.job.lock().unwrap_or_else(|p| p.into_inner());
            loop {
                if g.1 {
                    return;
                }
                if let Some(job) = g.0.as_mut().filter(|j| j.next < j.order.len()) {
                    job.next += 1;
                    break (job.gen, job.spec.clone(), job.order[job.next - 1]);
                }
                g = shared.wake.wait(g).unwrap_or_else(|p| p.into_inner());
            }
        };
        if cached.as_ref().is_none_or(|(g, _)| *g != gen) {
            cached = crate::scene::load_str(&spec.scene.text, &spec.scene.label, &[]).ok().map(|l| (gen, l));
        }
        // One run per worker thread (a run's own second thread would compete with the other
        // workers; the same bits), reusing the DRE table of the previous cell when only the
        // initial state moved (`sim::math::reuse`).
        let outcome = match cached.as_mut() {
            Some((_, loaded)) => crate::sim::parallel::with_threads(1, || {
                crate::sim::math::reuse::with_reuse(|| cell_value(&spec.scene, loaded, &spec, cell))
            }),
            None => Err("the scene does not load".into()),
        };
        if tx.send((gen, cell, outcome)).is_err() {
            return;
        }
    }
}

impl LiveSweep {
    /// A sweep with `threads` workers (started now, idle until [`LiveSweep::start`]).
    pub fn new(threads: usize) -> LiveSweep {
        let shared = Arc::new(Shared { job: Mutex::new((None, false)), wake: Condvar::new() });
        let (tx, rx) = channel();
        let workers = (0..threads.max(1))
            .filter_map(|k| {
                let (shared, tx) = (shared.clone(), tx.clone());
                std::thread::Builder::new().name(format!("nhsim sweep {k}")).spawn(move || worker(shared, tx)).ok()
            })
            .collect();
        LiveSweep {
            shared,
            rx,
            workers,
            gen: 0,
            nx: 0,
            ny: 0,
            values: Vec::new(),
            done: 0,
            started: Instant::now(),
            first_s: None,
            full_s: None,
        }
    }

    /// Starts (or restarts) the map of `spec`; cells of an earlier map are dropped.
    pub fn start(&mut self, spec: LiveSpec) {
        self.gen += 1;
        self.nx = spec.x.1.len();
        self.ny = spec.y.1.len();
        self.values = vec![None; self.nx * self.ny];
        self.done = 0;
        self.started = Instant::now();
        self.first_s = None;
        self.full_s = None;
        let order = coarse_to_fine(self.nx, self.ny);
        let mut g = self.shared.job.lock().unwrap_or_else(|p| p.into_inner());
        g.0 = Some(Job { gen: self.gen, spec, order, next: 0 });
        self.shared.wake.notify_all();
    }

    /// Takes the cells made since the last call; true when some arrived.
    pub fn poll(&mut self) -> bool {
        let mut any = false;
        while let Ok((gen, cell, outcome)) = self.rx.try_recv() {
            if gen != self.gen || cell >= self.values.len() {
                continue;
            }
            if self.values[cell].is_none() {
                self.done += 1;
            }
            self.values[cell] = Some(outcome);
            any = true;
            let t = self.started.elapsed().as_secs_f64();
            self.first_s.get_or_insert(t);
            if self.done == self.values.len() {
                self.full_s = Some(t);
            }
        }
        any
    }

    /// True while cells are missing.
    pub fn running(&self) -> bool {
        self.done < self.values.len()
    }

    /// Waits for the map to be full (tests, benches); false after `timeout_s`.
    pub fn wait(&mut self, timeout_s: f64) -> bool {
        let t = Instant::now();
        while self.running() && t.elapsed().as_secs_f64() < timeout_s {
            if !self.poll() {
                std::thread::sleep(std::time::Duration::from_millis(2));
            }
        }
        !self.running()
    }

    /// What the map shows: each cell's value, or while it is missing the value of the coarse
    /// cell it will refine (the nearest made cell at a multiple of 2, 4 or 8 below it).
    pub fn display(&self) -> Vec<Option<f64>> {
        let value = |k: usize| self.values[k].as_ref().and_then(|o| o.as_ref().ok().copied());
        (0..self.values.len())
            .map(|k| {
                if self.values[k].is_some() {
                    return value(k);
                }
                let (i, j) = (k % self.nx, k / self.nx);
                [2, 4, 8].iter().find_map(|s| {
                    let c = (j - j % s) * self.nx + (i - i % s);
                    self.values[c].as_ref().map(|_| value(c))
                })?
            })
            .collect()
    }
}

impl Drop for LiveSweep {
    fn drop(&mut self) {
        {
            let mut g = self.shared.job.lock().unwrap_or_else(|p| p.into_inner());
            g.1 = true;
            self.shared.wake.notify_all();
        }
        for w in self.workers.drain(..) {
            let _ = w.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::SceneSource;

    #[test]
    fn the_fill_order_covers_every_cell_once_coarse_first() {
        let o = coarse_to_fine(20, 9);
        let mut sorted = o.clone();
        sorted.sort();
        assert_eq!(sorted, (0..180).collect::<Vec<_>>());
        assert_eq!(&o[..3], &[0, 8, 16]);
        assert_eq!(o[3], 8 * 20);
    }

    #[test]
    fn a_live_map_agrees_with_single_runs_and_restarts() {
        let source = SceneSource::shipped("ch4_smooth").unwrap();
        let mut loaded = source.load(&["sim.dt=0.01".into(), "sim.duration=5".into()]).unwrap();
        let (snap, reals) = snapshot(loaded.scenario.params());
        let x = reals.iter().find(|p| p.path == "initial_state.1").unwrap().index;
        let y = reals.iter().find(|p| p.path == "initial_state.2").unwrap().index;
        let scene = Arc::new(SceneText::read(&source).unwrap());
        let spec = LiveSpec {
            scene,
            snapshot: Arc::new(snap),
            x: (x, vec![-1.0, 0.5, 1.0]),
            y: (y, vec![0.5, 1.5]),
            metric: "cost.J".into(),
        };
        let mut live = LiveSweep::new(2);
        live.start(spec.clone());
        assert!(live.wait(60.0));
        // Each cell is the run with those two values set (the snapshot's dt and horizon kept).
        for (k, (xv, yv)) in [(0, (-1.0, 0.5)), (2, (1.0, 0.5)), (4, (0.5, 1.5))] {
            let set = [
                "sim.dt=0.01".to_string(),
                "sim.duration=5".into(),
                format!("initial_state.1={xv:?}"),
                format!("initial_state.2={yv:?}"),
            ];
            let j = source.load(&set).unwrap().summary_json();
            assert_eq!(live.values[k].clone().unwrap().unwrap(), j["cost"]["J"].as_f64().unwrap(), "cell {k}");
        }
        // A restart drops the old cells; a metric that is not there is an error per cell.
        live.start(LiveSpec { metric: "nope".into(), ..spec });
        assert!(live.wait(60.0));
        assert!(live.values.iter().all(|v| matches!(v, Some(Err(e)) if e.contains("nope"))));
        // The snapshot round-trips through apply.
        let (snap, _) = snapshot(loaded.scenario.params());
        assert!(apply(loaded.scenario.params(), Some(&snap), &[(x, 0.25)]));
        assert_eq!(snapshot(loaded.scenario.params()).1[x].value, 0.25);
        assert!(!apply(loaded.scenario.params(), Some(&snap[..2]), &[]), "a snapshot of another shape is refused");
    }
}
