//! The vehicles of chapter 1 on rigid-body physics ([`crate::sim::physics`]), driven by the
//! dissertation's controllers beside their kinematic ghosts: `car_physics` (section 3.1's
//! open-loop parking or chapter 5's saturated parking, one lane per μ), `unicycle_physics`
//! (chapter 4's smooth stabiliser on a differential drive) and `hopper_physics` (the hopping
//! robot in flight, (1.2.3)).

pub mod car;
pub mod car_lane;
pub mod draw;
pub mod hopper;
pub mod unicycle;
pub mod unicycle_lane;

use crate::sim::params::{ParamMeta, ParamVisitor};
use crate::sim::scenario::{Progress, Scenario};
use crate::sim::SimError;
use car::Lane;

/// Visits each lane's μ as `lanes.I.mu`, labelled `μ LABEL` (the car and the unicycle scenes).
pub(crate) fn visit_lane_mus(lanes: &mut [Lane], help: &'static str, v: &mut dyn ParamVisitor) {
    for (i, lane) in lanes.iter_mut().enumerate() {
        v.begin_group(&format!("lanes.{i}"));
        let label = format!("μ {}", lane.label);
        v.real(ParamMeta::new("mu", "", 0.0, 2.0, help).labelled(&label), &mut lane.mu);
        v.end_group();
    }
}

/// Simulates one independent world per lane with `simulate`, on the machine's threads through
/// [`crate::sim::parallel::map`] (one thread on wasm32; the same numbers as one by one). A lane's
/// error, or its panic, is returned with the lane's label.
pub(crate) fn simulate_lanes<S: Sync, R: Send>(
    lanes: &[Lane],
    setups: &[S],
    simulate: impl Fn(&S) -> Result<R, SimError> + Sync,
) -> Result<Vec<R>, SimError> {
    each_lane(lanes, setups.iter().collect(), simulate)
}

/// [`simulate_lanes`] over owned jobs (a streaming run's lanes in progress, moved to their
/// threads and back).
pub(crate) fn each_lane<S: Send, R: Send>(
    lanes: &[Lane],
    jobs: Vec<S>,
    simulate: impl Fn(S) -> Result<R, SimError> + Sync,
) -> Result<Vec<R>, SimError> {
    let results = crate::sim::parallel::map(jobs, |setup| {
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| simulate(setup)))
            .unwrap_or_else(|_| Err(SimError::NoSolution("a lane's simulation panicked".into())))
    });
    lanes
        .iter()
        .zip(results)
        .map(|(lane, r)| {
            r.map_err(|e| match e {
                SimError::NoSolution(m) => SimError::NoSolution(format!("lane {}: {m}", lane.label)),
                other => other,
            })
        })
        .collect()
}

/// A lane's world that records in chunks, so that a run can stream in (the car's [`LaneSim`] and
/// the differential drive's [`UnicycleLaneSim`]).
///
/// [`LaneSim`]: car_lane::LaneSim
/// [`UnicycleLaneSim`]: unicycle_lane::UnicycleLaneSim
pub(crate) trait LaneStream: Send + Sized {
    /// What the lane is made from.
    type Setup: Sync;
    /// Its recorded samples.
    type Run: Send;
    /// The lane's world, settled, before its first sample.
    fn start(setup: &Self::Setup) -> Result<Self, SimError>;
    /// Records up to `samples` more; true once the horizon is recorded.
    fn advance(&mut self, samples: usize) -> Result<bool, SimError>;
    /// The samples recorded since the last call, moved out.
    fn take_new(&mut self) -> Self::Run;
    /// Appends `more` (the next samples) to `run`.
    fn append(run: &mut Self::Run, more: Self::Run);
}

/// The lanes of a run streaming in, each on the machine's threads as [`simulate_lanes`] runs
/// them; empty when no run is streaming.
#[derive(Debug)]
pub(crate) struct Streams<L> {
    sims: Vec<L>,
}

impl<L> Default for Streams<L> {
    fn default() -> Self {
        Streams { sims: Vec::new() }
    }
}

impl<L: LaneStream> Streams<L> {
    /// Sets up every lane and records its first `first` seconds of a horizon of `steps` steps of
    /// `dt` (the samples at 0, dt, …, up to and including `first`): the streams and the runs so far.
    pub fn begin_lanes(
        lanes: &[Lane],
        setups: &[L::Setup],
        first: f64,
        dt: f64,
        steps: usize,
    ) -> Result<(Self, Vec<L::Run>), SimError> {
        let total = steps + 1;
        let samples = (samples_in(first, dt, total) + 1).min(total);
        let mut sims = simulate_lanes(lanes, setups, |setup| {
            let mut sim = L::start(setup)?;
            sim.advance(samples)?;
            Ok(sim)
        })?;
        let runs = sims.iter_mut().map(L::take_new).collect();
        Ok((Streams { sims }, runs))
    }

    /// Records `samples` more of every lane and appends them to `runs` (nothing when empty).
    pub fn more(&mut self, lanes: &[Lane], runs: &mut [L::Run], samples: usize) -> Result<(), SimError> {
        if self.sims.is_empty() {
            return Ok(());
        }
        let sims = each_lane(lanes, std::mem::take(&mut self.sims), |mut sim: L| {
            sim.advance(samples)?;
            Ok(sim)
        })?;
        self.sims = sims;
        for (run, sim) in runs.iter_mut().zip(&mut self.sims) {
            L::append(run, sim.take_new());
        }
        Ok(())
    }

    /// Drops the lanes (the run is complete, or replaced).
    pub fn clear(&mut self) {
        self.sims.clear();
    }

    /// True when no run is streaming.
    pub fn is_empty(&self) -> bool {
        self.sims.is_empty()
    }
}

/// Samples in `seconds` at step `dt`, at least one and at most `total`.
pub(crate) fn samples_in(seconds: f64, dt: f64, total: usize) -> usize {
    let n = (seconds.max(0.0) / dt).ceil();
    if n.is_finite() && n < total as f64 {
        (n as usize).max(1)
    } else {
        total
    }
}

/// How far a run of `recorded` samples at step `dt` has got of `steps + 1` over `duration`.
pub(crate) fn progress(recorded: usize, dt: f64, steps: usize, duration: f64) -> crate::sim::scenario::Progress {
    crate::sim::scenario::Progress { simulated: recorded.saturating_sub(1) as f64 * dt, duration }
        .complete_if(recorded > steps)
}

/// The lanes, the streams and the runs so far of a [`LaneScenario`].
pub(crate) type LaneState<'a, L> = (&'a [Lane], &'a mut Streams<L>, &'a mut Vec<<L as LaneStream>::Run>);

/// A scenario of independent lanes that streams (the car's and the differential drive's): its
/// lanes' setups, its streams and runs, its horizon, and its run rebuilt from the runs.
/// [`begin_lane_stream`] and [`stream_lanes`] are its [`Scenario::begin_streaming`] and
/// [`Scenario::stream`].
pub(crate) trait LaneScenario: Scenario {
    /// The lane's world.
    type Lane: LaneStream;
    /// Every lane's setup.
    fn lane_setups(&self) -> Vec<<Self::Lane as LaneStream>::Setup>;
    /// The lanes, the streams and the runs so far.
    fn lane_state(&mut self) -> LaneState<'_, Self::Lane>;
    /// (dt, steps, duration).
    fn horizon(&self) -> (f64, usize, f64);
    /// Rebuilds the run from the runs so far; its samples.
    fn rebuild_run(&mut self) -> Result<usize, SimError>;
}

/// Checks as [`Scenario::simulate`] does, sets every lane up and simulates its first `first`
/// seconds (on the machine's threads).
pub(crate) fn begin_lane_stream<S: LaneScenario>(s: &mut S, first: f64) -> Result<Progress, SimError> {
    s.check_params()?;
    let setups = s.lane_setups();
    let (dt, steps, _) = s.horizon();
    let (lanes, streams, runs) = s.lane_state();
    streams.clear();
    runs.clear();
    match Streams::begin_lanes(lanes, &setups, first, dt, steps) {
        Ok((begun, first_runs)) => {
            *streams = begun;
            *runs = first_runs;
            after_lane_chunk(s)
        }
        Err(e) => {
            // No lanes: an empty run.
            let _ = s.rebuild_run();
            Err(e)
        }
    }
}

/// About `seconds` more of every lane of a run begun by [`begin_lane_stream`].
pub(crate) fn stream_lanes<S: LaneScenario>(s: &mut S, seconds: f64) -> Result<Progress, SimError> {
    let (dt, steps, duration) = s.horizon();
    let (lanes, streams, runs) = s.lane_state();
    if streams.is_empty() {
        return Ok(progress(s.run().len(), dt, steps, duration));
    }
    streams.more(lanes, runs, samples_in(seconds, dt, steps + 1))?;
    after_lane_chunk(s)
}

/// The run rebuilt; the streams dropped once it is complete.
fn after_lane_chunk<S: LaneScenario>(s: &mut S) -> Result<Progress, SimError> {
    let n = s.rebuild_run()?;
    let (dt, steps, duration) = s.horizon();
    if n > steps {
        s.lane_state().1.clear();
    }
    Ok(progress(n, dt, steps, duration))
}
