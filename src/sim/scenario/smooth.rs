//! The chapter-4 scenario (`smooth_stabiliser`): the smooth time-varying pure-feedback stabiliser
//! (4.2.1) + (4.2.8) from one initial state, with the memory function, the model difference of
//! Fig. 4.1e and the cost of Theorem 4 (its analysis runs on a second thread on the samples recorded
//! so far).

use crate::sim::control::chained::measured::{Measured, StateNoise};
use crate::sim::control::chained::metrics::settling_time;
use crate::sim::control::chained::sampled::SampledLaw;
use crate::sim::control::chained::smooth::{
    analyse, AnalysisStream, SmoothAnalysis, SmoothLaw, SmoothParams, U2Variant,
};
use crate::sim::control::chained::{simulate_law_observed, LawRun, States};
use crate::sim::control::imperfect::{simulate_vehicle, Imperfections, Vehicle, VehicleRun};
use crate::sim::draw::{palette, DrawList};
use crate::sim::params::{ParamVisitor, Tunable};
use crate::sim::run::{Run, Signal};
use crate::sim::scenario::chained::{draw_actors, peak, Actor, Start};
use crate::sim::scenario::chained_imperfect as ci;
use crate::sim::scenario::{check_sim, fmt_vec, Handle, PlotSpec, Quantity, Scenario, SimSettings};
use crate::sim::SimError;
use glam::DVec3;

/// What `run --json` reports for the chapter-4 scene.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SmoothResults {
    /// Earliest time after which ‖x‖ ≤ 2 % of ‖x(0)‖ (s).
    pub settling_time_2pct: Option<f64>,
    /// Earliest time after which ‖x‖ ≤ 5 % of ‖x(0)‖ (s).
    pub settling_time_5pct: Option<f64>,
    /// max |u1|.
    pub peak_u1: f64,
    /// max |u2|.
    pub peak_u2: f64,
    /// The u2 variant.
    pub u2: U2Variant,
    /// x(0) in the order (4.1.1).
    pub initial_state: Vec<f64>,
    /// x(T) in the order (4.1.1).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub final_chained_state: Option<Vec<f64>>,
    /// Residual of the ARE solution.
    pub are_residual: Option<f64>,
    /// Residual of the DRE table (DRE variants).
    pub dre_residual: Option<f64>,
    /// ‖x‖ at 5, 10, 15 and 20 s (those within the horizon).
    pub norm_at: Vec<NormAt>,
    /// The cost of Theorem 4.
    pub cost: Cost,
    /// ‖F_t − F̂_t‖ in L² over the run (Fig. 4.1e).
    pub model_difference_l2: f64,
    /// The seed of the state sensor's noise (`[noise]` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub noise_seed: Option<u64>,
    /// The EKF's position error |p̂ − p| over the run, m (`[estimator]` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub estimation_error: Option<crate::sim::robust::ErrorStats>,
    /// Fraction of the samples whose NEES lies within its 95 % χ² bounds (`[estimator]` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nees_within_bounds: Option<f64>,
}

/// ‖x(t)‖ at one time.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct NormAt {
    /// The time (s).
    pub t: f64,
    /// ‖x(t)‖.
    pub norm: Option<f64>,
}

/// The cost J = J1 + J2 of Theorem 4 against the value functions.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Cost {
    /// J = J1(t0) + J2(t0).
    #[serde(rename = "J")]
    pub j: f64,
    /// J1(t0).
    #[serde(rename = "J1")]
    pub j1: Option<f64>,
    /// J2(t0).
    #[serde(rename = "J2")]
    pub j2: Option<f64>,
    /// k of Theorem 4.
    pub k: f64,
    /// V1′(t0).
    #[serde(rename = "V1_0")]
    pub v1_0: f64,
    /// V2(t0).
    #[serde(rename = "V2_0")]
    pub v2_0: f64,
    /// |J − V| relative.
    pub optimality_gap: f64,
}

/// The chapter-4 scenario.
#[derive(Debug, Clone)]
pub struct Smooth {
    /// Step and horizon.
    pub sim: SimSettings,
    /// Initial state and view.
    pub start: Start,
    /// Controller parameters.
    pub controller: SmoothParams,
    title: Option<String>,
    run: Run,
    law_run: LawRun,
    analysis: SmoothAnalysis,
    law: Option<SmoothLaw>,
    /// A noisy state sensor the law reads through (issue 18), when on.
    pub noise: Option<StateNoise>,
    /// Issue 18's `[plant]`, `[actuator]`, `[estimator]` (its `noise` unused: that is
    /// [`Smooth::noise`]); any one on runs the sampled loop of [`crate::sim::control::imperfect`].
    pub imperfect: Imperfections,
    vehicle_run: VehicleRun,
}

impl Smooth {
    /// The family name scene files give in `scenario`.
    pub const KIND: &'static str = "smooth_stabiliser";

    /// The scenario from its parameters, not yet simulated (nor validated: see
    /// [`Scenario::simulate`]).
    pub fn new(sim: SimSettings, start: Start, controller: SmoothParams, title: Option<String>) -> Self {
        Smooth {
            sim,
            start,
            controller,
            title,
            run: Run::default(),
            law_run: LawRun::default(),
            analysis: SmoothAnalysis::default(),
            law: None,
            noise: None,
            imperfect: Imperfections::default(),
            vehicle_run: VehicleRun::default(),
        }
    }

    /// The run in the controller's terms (after `simulate`).
    pub fn law_run(&self) -> &LawRun {
        &self.law_run
    }

    /// Memory, model difference and cost (after `simulate`).
    pub fn analysis(&self) -> &SmoothAnalysis {
        &self.analysis
    }

    /// The law as simulated (its Riccati solutions).
    pub fn law(&self) -> Option<&SmoothLaw> {
        self.law.as_ref()
    }

    /// ‖x‖ per sample: the run's `norm` signal (computed once, when simulated).
    /// The run's results (after `simulate`).
    pub fn typed_results(&self) -> SmoothResults {
        let r = &self.law_run;
        let norms = self.norms();
        let a = &self.analysis;
        let l2 = r.t.windows(2).enumerate().map(|(k, w)| a.model_difference[k].powi(2) * (w[1] - w[0])).sum::<f64>();
        SmoothResults {
            noise_seed: self.all_imperfections().seed(),
            estimation_error: ci::estimation_error(&self.vehicle_run),
            nees_within_bounds: self.vehicle().and_then(|v| ci::nees_within_bounds(&self.vehicle_run, v)),
            settling_time_2pct: self.settling(0.02),
            settling_time_5pct: self.settling(0.05),
            peak_u1: Self::peak(&r.u1),
            peak_u2: Self::peak(&r.u2),
            u2: self.controller.u2,
            initial_state: self.start.initial_state.clone(),
            final_chained_state: r.x.last().map(<[f64]>::to_vec),
            are_residual: self.law.as_ref().and_then(|l| l.are().map(|a| a.residual)),
            dre_residual: self.law.as_ref().and_then(|l| l.dre().map(|d| d.residual())),
            norm_at: [5.0, 10.0, 15.0, 20.0]
                .iter()
                .filter(|&&t| t <= self.sim.duration + 1e-9)
                .map(|&t| NormAt { t, norm: norms.get(self.run.index_at(t)).copied() })
                .collect(),
            cost: Cost {
                j: a.cost(),
                j1: a.j1.first().copied(),
                j2: a.j2.first().copied(),
                k: a.k,
                v1_0: a.v1.0,
                v2_0: a.v2.0,
                optimality_gap: a.optimality_gap(),
            },
            model_difference_l2: l2.sqrt(),
        }
    }

    fn norms(&self) -> &[f64] {
        self.run.signal("norm").map_or(&[], |s| s.values.as_slice())
    }

    /// Settling time at `fraction` of ‖x(0)‖.
    pub fn settling(&self, fraction: f64) -> Option<f64> {
        settling_time(&self.run.t, self.norms(), fraction)
    }

    fn peak(v: &[f64]) -> f64 {
        peak(v)
    }

    fn n(&self) -> usize {
        self.start.initial_state.len()
    }

    /// Every imperfection, the state sensor included.
    fn all_imperfections(&self) -> Imperfections {
        Imperfections { noise: self.noise, ..self.imperfect }
    }

    /// One line per imperfection that is on (the panel's explanation tells them).
    pub fn imperfections_described(&self) -> Vec<String> {
        self.vehicle().map_or(Vec::new(), |v| ci::describe(&self.all_imperfections(), v))
    }

    /// The loop's vehicle (None when the view does not parse).
    fn vehicle(&self) -> Option<Vehicle> {
        self.start.view().ok().map(|v| ci::vehicle_of(v, self.n()))
    }

    /// The chapter-4 law sampled on the imperfect vehicle ([`crate::sim::control::imperfect`]; its
    /// memory advances by Euler between samples, [`SampledLaw`]), analysed as the ideal run is: on
    /// a second thread, piece by piece as the loop records its samples ([`Piece`]).
    fn simulate_imperfect(&mut self) -> Result<(), SimError> {
        let x0 = self.start.initial_state.clone();
        let n = x0.len();
        let vehicle = ci::vehicle_of(self.start.view()?, n);
        let (dt, duration) = (self.sim.dt, self.sim.duration);
        let expected = ((duration / dt).round() as usize).max(1) + 1;
        let mut law = SampledLaw::new(SmoothLaw::new(self.controller.clone())?, &x0, duration)?;
        let imperfect = self.all_imperfections();
        let state = (None::<AnalysisStream>, SmoothColumns::new(n, expected));
        let ((vr, internal), (stream, cols)) = crate::sim::parallel::pipeline(state, analyse_piece, |sink| {
            let mut internal = States::with_capacity(law.internal().len(), expected);
            let mut sent = 0;
            // `run` holds the samples before the current one; `internal` the current one too.
            let vr = simulate_vehicle(&mut law, vehicle, &x0, dt, duration, &imperfect, |l, run| {
                if run.t.is_empty() {
                    sink(Piece::Start(Box::new(AnalysisStream::new(l.law(), dt, expected))));
                }
                internal.push(l.internal());
                if run.t.len() - sent >= CHUNK {
                    sink(Piece::Samples(Samples::of_parts(
                        &run.t,
                        &run.x,
                        &internal,
                        &run.u1,
                        &run.u2,
                        sent..run.t.len(),
                    )));
                    sent = run.t.len();
                }
            });
            if let Ok(vr) = &vr {
                if sent < vr.t.len() {
                    sink(Piece::Samples(Samples::of_parts(&vr.t, &vr.x, &internal, &vr.u1, &vr.u2, sent..vr.t.len())));
                }
            }
            (vr, internal)
        });
        let vr = vr?;
        let r = LawRun { t: vr.t.clone(), x: vr.x.clone(), u1: vr.u1.clone(), u2: vr.u2.clone(), internal };
        let (a, run) = finish_analysis(stream, cols, law.law(), &r);
        let mut run = run?;
        run.signals.extend(ci::estimate_columns(&vr, vehicle));
        self.run = run.into_finite()?;
        self.law_run = r;
        self.analysis = a;
        self.law = Some(law.law().clone());
        self.vehicle_run = vr;
        Ok(())
    }
}

impl Tunable for Smooth {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        self.sim.visit(v);
        self.start.visit(v);
        v.begin_group("controller");
        self.controller.visit(v);
        v.end_group();
        if let Some(n) = &mut self.noise {
            v.begin_group("noise");
            n.visit(v);
            v.end_group();
        }
        ci::visit(&mut self.imperfect, false, v);
    }
}

/// Samples handed to the analysis thread at a time: only the last piece and the cost-to-go sums
/// wait for the simulation's end.
const CHUNK: usize = 1024;

/// The analysis thread's fold: the stream set up by the first piece, each later piece analysed
/// and appended to the run's columns with its g and model difference.
fn analyse_piece((stream, cols): &mut (Option<AnalysisStream>, SmoothColumns), piece: Piece) {
    match piece {
        Piece::Start(st) => *stream = Some(*st),
        Piece::Samples(p) => {
            if let Some(st) = stream.as_mut() {
                let from = st.g().len();
                st.push(&p.t, &p.x, &p.internal, &p.u1, &p.u2);
                let (g, diff) = (&st.g()[from..], &st.model_difference()[from..]);
                cols.extend(&p.t, &p.x, &p.u1, &p.u2, g, diff);
            }
        }
    }
}

/// The analysis and the run's columns once the simulation has ended: the stream's, or (when the
/// simulation stopped before its first sample and none was set up) [`analyse`] on the run `r`.
fn finish_analysis(
    stream: Option<AnalysisStream>,
    cols: SmoothColumns,
    law: &SmoothLaw,
    r: &LawRun,
) -> (SmoothAnalysis, Result<Run, SimError>) {
    match stream {
        Some(st) => {
            let a = st.finish();
            let run = cols.finish(a.j1.clone(), a.j2.clone());
            (a, run)
        }
        None => {
            let a = analyse(law, r);
            let mut cols = SmoothColumns::new(r.x.dim(), r.t.len());
            cols.extend(&r.t, r.x.as_flat(), &r.u1, &r.u2, &a.g, &a.model_difference);
            let run = cols.finish(a.j1.clone(), a.j2.clone());
            (a, run)
        }
    }
}

/// What the simulation hands the analysis thread of [`Smooth::simulate`].
enum Piece {
    /// The analysis, set up from the started law.
    Start(Box<AnalysisStream>),
    /// The next recorded samples.
    Samples(Samples),
}

/// A copy of samples `range` of a [`LawRun`].
struct Samples {
    t: Vec<f64>,
    x: Vec<f64>,
    internal: Vec<f64>,
    u1: Vec<f64>,
    u2: Vec<f64>,
}

impl Samples {
    fn of(r: &LawRun, range: std::ops::Range<usize>) -> Self {
        Self::of_parts(&r.t, &r.x, &r.internal, &r.u1, &r.u2, range)
    }

    /// Samples `range` of a run's columns (the imperfect loop's record, the law's memory beside).
    fn of_parts(
        t: &[f64],
        x: &States,
        internal: &States,
        u1: &[f64],
        u2: &[f64],
        range: std::ops::Range<usize>,
    ) -> Self {
        let (n, q) = (x.dim(), internal.dim());
        Samples {
            t: t[range.clone()].to_vec(),
            x: x.as_flat()[range.start * n..range.end * n].to_vec(),
            internal: internal.as_flat()[range.start * q..range.end * q].to_vec(),
            u1: u1[range.clone()].to_vec(),
            u2: u2[range].to_vec(),
        }
    }
}

/// The chapter-4 scene's run columns `x1..xn, u1, u2, g, model_difference, norm` (then `J1`,
/// `J2`), appended piece by piece as the samples and their analysis arrive, each with the index
/// of its first non-finite value (what [`Run::into_finite`] would find, without a second pass).
struct SmoothColumns {
    t: Vec<f64>,
    cols: Vec<Column>,
}

/// One column being filled, and the index of its first non-finite value.
struct Column {
    signal: Signal,
    first_bad: Option<usize>,
}

impl Column {
    fn new(name: impl Into<String>, group: &str, len: usize) -> Self {
        Column { signal: Signal::new(name, group, Vec::with_capacity(len)), first_bad: None }
    }
}

impl SmoothColumns {
    fn new(n: usize, len: usize) -> Self {
        let mut cols: Vec<Column> = (1..=n).map(|i| Column::new(format!("x{i}"), "state", len)).collect();
        for (name, group) in [("u1", "input"), ("u2", "input"), ("g", "memory"), ("model_difference", "model")] {
            cols.push(Column::new(name, group, len));
        }
        cols.push(Column::new("norm", "norm", len));
        SmoothColumns { t: Vec::with_capacity(len), cols }
    }

    /// Appends to column `c` (recording its first non-finite value).
    fn append(&mut self, c: usize, values: impl Iterator<Item = f64>) {
        let Column { signal, first_bad } = &mut self.cols[c];
        for v in values {
            if first_bad.is_none() && !v.is_finite() {
                *first_bad = Some(signal.values.len());
            }
            signal.values.push(v);
        }
    }

    /// The samples `t, x (n each), u1, u2` and their `g`, model difference.
    fn extend(&mut self, t: &[f64], x: &[f64], u1: &[f64], u2: &[f64], g: &[f64], diff: &[f64]) {
        let n = self.cols.len() - 5;
        self.t.extend_from_slice(t);
        for i in 0..n {
            self.append(i, x.iter().skip(i).step_by(n).copied());
        }
        self.append(n, u1.iter().copied());
        self.append(n + 1, u2.iter().copied());
        self.append(n + 2, g.iter().copied());
        self.append(n + 3, diff.iter().copied());
        self.append(n + 4, x.chunks_exact(n).map(|x| x.iter().map(|v| v * v).sum::<f64>().sqrt()));
    }

    /// The run with the cost-to-go columns J1, J2 appended, or the first non-finite value's error.
    /// Without a cost (a start with z(t0) = 0, where g ≡ 0 and Theorem 4 measures nothing) the two
    /// columns are left out.
    fn finish(mut self, j1: Vec<f64>, j2: Vec<f64>) -> Result<Run, SimError> {
        for (name, v) in [("J1", j1), ("J2", j2)].into_iter().filter(|(_, v)| !v.is_empty()) {
            let first_bad = v.iter().position(|x| !x.is_finite());
            self.cols.push(Column { signal: Signal::new(name, "cost", v), first_bad });
        }
        if let Some(Column { signal, first_bad: Some(i) }) = self.cols.iter().find(|c| c.first_bad.is_some()) {
            return Err(SimError::Diverged { t: self.t[*i], what: signal.name.clone() });
        }
        Ok(Run::from_signals(self.t, self.cols.into_iter().map(|c| c.signal).collect()))
    }
}

impl Scenario for Smooth {
    fn kind(&self) -> &'static str {
        Self::KIND
    }

    fn title(&self) -> String {
        let title = self.title.clone().unwrap_or_else(|| "Smooth pure-feedback stabiliser (chapter 4)".into());
        crate::sim::scenario::chained::title_following_start(&title, &self.start.initial_state)
    }

    fn params(&mut self) -> &mut dyn Tunable {
        self
    }

    fn validate(&self) -> Result<(), SimError> {
        let steps = check_sim(&self.sim)?;
        let mut start = self.start.clone();
        start.resolve()?;
        self.controller.validate()?;
        // The run's columns (t, x1..xn, u1, u2, g, model difference, norm, J1, J2) and the law's
        // own record of the state and inputs beside them.
        let n = start.initial_state.len();
        if self.imperfect.needs_vehicle_loop() {
            self.all_imperfections().check(ci::vehicle_of(start.view()?, n), self.sim.dt)?;
        }
        let extra = ci::columns(&self.imperfect);
        crate::sim::budget::check_recording("sim.dt", steps as f64 + 1.0, (n + 8) + (n + 2) + extra, self.sim.dt)
    }

    fn simulate_validated(&mut self) -> Result<(), SimError> {
        self.start.resolve()?;
        if self.imperfect.needs_vehicle_loop() {
            return self.simulate_imperfect();
        }
        self.vehicle_run = VehicleRun::default();
        // The law behind its sensor: a silent one (no `[noise]`) hands it the state itself.
        let silent = StateNoise { sigma: 0.0, bias: 0.0, ..Default::default() };
        let mut law = Measured::new(Box::new(SmoothLaw::new(self.controller.clone())?), self.noise.unwrap_or(silent));
        let (dt, duration) = (self.sim.dt, self.sim.duration);
        // The analysis (g, model difference, Theorem 4's cost) runs on a second thread, on the
        // samples the simulation has recorded so far, handed over in pieces of `CHUNK` (on this
        // 2-vCPU machine 5.9 ms instead of 6.8 for the scene; the simulation thread itself slows
        // by ~10 % while the other vCPU works).
        let n = self.start.initial_state.len();
        let expected = ((duration / dt).round() as usize).max(1) + 1;
        // The analysis folds the pieces as they arrive (`sim::parallel::pipeline`: on a second
        // thread where there is one, here on wasm32), building the run's columns beside it.
        let state = (None::<AnalysisStream>, SmoothColumns::new(n, expected));
        let (r, (stream, cols)) = crate::sim::parallel::pipeline(state, analyse_piece, |sink| {
            let mut sent = 0;
            let r = simulate_law_observed(&mut law, &self.start.initial_state, dt, duration, |law, run| {
                if run.t.len() == 1 {
                    sink(Piece::Start(Box::new(AnalysisStream::new(law.inner(), dt, expected))));
                }
                if run.t.len() - sent >= CHUNK {
                    sink(Piece::Samples(Samples::of(run, sent..run.t.len())));
                    sent = run.t.len();
                }
            });
            if let Ok(r) = &r {
                if sent < r.t.len() {
                    sink(Piece::Samples(Samples::of(r, sent..r.t.len())));
                }
            }
            r
        });
        let r = r?;
        let (a, run) = finish_analysis(stream, cols, law.inner(), &r);
        self.run = run?;
        self.law_run = r;
        self.analysis = a;
        self.law = Some(*law.into_inner());
        Ok(())
    }

    fn run(&self) -> &Run {
        &self.run
    }

    fn duration(&self) -> f64 {
        self.sim.duration
    }

    fn draw(&self, t: f64, out: &mut DrawList) {
        let Ok(view) = self.start.view() else {
            out.clear();
            return;
        };
        let k = self.run.index_at(t);
        draw_actors(view, &[Actor { name: "smooth", color: palette::BLUE, x: &self.law_run.x }], k, out);
        ci::draw(&self.vehicle_run, k, out);
    }

    fn plots(&self) -> Vec<PlotSpec> {
        let n = self.n();
        let xs: Vec<String> = (1..=n).map(|i| format!("x{i}")).collect();
        let xs: Vec<&str> = xs.iter().map(String::as_str).collect();
        let mut p = vec![
            PlotSpec::time("States (4.1.1)", "x", &xs),
            PlotSpec::time("Inputs u1 (4.2.1), u2", "u", &["u1", "u2"]),
            PlotSpec::time("‖x‖", "‖x‖", &["norm"]),
            PlotSpec::time("Model difference (Fig. 4.1e)", "‖F_t − F̂_t‖", &["model_difference"]),
            PlotSpec::time("Memory function g (4.4.1)", "g", &["g"]),
            PlotSpec::time("Cost to go (Theorem 4)", "J", &["J1", "J2"]),
        ];
        if let Some(v) = self.vehicle() {
            p.extend(ci::plots(&self.imperfect, v));
        }
        p
    }

    fn quantities(&self) -> Vec<Quantity> {
        let fmt_t = |s: Option<f64>| s.map_or("not within the horizon".to_string(), |t| format!("{t:.3} s"));
        let mut q = vec![
            Quantity::new("initial state x(0)", fmt_vec(&self.start.initial_state)),
            Quantity::new("settling time (2 %)", fmt_t(self.settling(0.02))),
            Quantity::new("settling time (5 %)", fmt_t(self.settling(0.05))),
            Quantity::new("peak |u1|", format!("{:.4}", Self::peak(&self.law_run.u1))),
            Quantity::new("peak |u2|", format!("{:.4}", Self::peak(&self.law_run.u2))),
        ];
        if let Some(x) = self.law_run.x.last() {
            q.push(Quantity::new("final ‖x‖", format!("{:.3e}", x.iter().map(|v| v * v).sum::<f64>().sqrt())));
        }
        if let Some(l) = &self.law {
            if let Some(a) = l.are() {
                q.push(Quantity::new("ARE residual", format!("{:.2e}", a.residual)));
            }
            if let Some(d) = l.dre() {
                q.push(Quantity::new("DRE residual", format!("{:.2e}", d.residual())));
            }
        }
        let a = &self.analysis;
        q.push(Quantity::new("cost J = J1 + J2 (Theorem 4)", format!("{:.5}", a.cost())));
        q.push(Quantity::new("k (lower bound of Theorem 4)", format!("{:.4}", a.k)));
        q.push(Quantity::new("J vs V1′(0) + V2(0) (relative gap)", format!("{:.1e}", a.optimality_gap())));
        if let (true, Some(v)) = (self.imperfect.needs_vehicle_loop(), self.vehicle()) {
            q.extend(ci::quantities(&self.all_imperfections(), &self.vehicle_run, v));
        }
        q
    }

    fn final_state(&self) -> Vec<f64> {
        let Some(x) = self.law_run.x.last() else { return Vec::new() };
        match self.start.view() {
            Ok(v) => v.pose(x),
            Err(_) => x.to_vec(),
        }
    }

    fn results(&self) -> crate::sim::scenario::Results {
        crate::sim::scenario::Results::Smooth(self.typed_results())
    }

    fn explanation(&self) -> Option<crate::sim::scenario::Explanation> {
        Some(crate::sim::scenario::explain::chained::smooth(self))
    }

    fn handles(&self) -> Vec<Handle> {
        self.start.handle().into_iter().collect()
    }

    fn drag_handle(&mut self, id: usize, to: DVec3) -> bool {
        id == 0 && self.start.drag(to)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::control::chained::smooth::analyse;
    use crate::sim::scenario::chained::VehicleView;

    /// A chapter-4 scene over `sim` from `start` under `controller` and `imperfect`, not yet run.
    fn scene(sim: SimSettings, start: Start, controller: SmoothParams, imperfect: Imperfections) -> Smooth {
        Smooth {
            sim,
            start,
            controller,
            title: None,
            run: Run::default(),
            law_run: LawRun::default(),
            analysis: SmoothAnalysis::default(),
            law: None,
            noise: None,
            imperfect,
            vehicle_run: VehicleRun::default(),
        }
    }

    /// The analysis the scenario builds on its second thread, piece by piece while the run is
    /// simulated, is the one `analyse` computes from the finished run, bit for bit, for each u2
    /// variant and memory function; the run's columns carry it.
    #[test]
    fn pipelined_analysis_matches_analyse() {
        use crate::sim::control::chained::smooth::{Memory, U2Variant};
        for (u2, memory) in
            [(U2Variant::Dre, Memory::Integral), (U2Variant::Are, Memory::Min), (U2Variant::DrePrinted, Memory::Max)]
        {
            let controller = SmoothParams { u2, memory, ..SmoothParams::default() };
            let start = Start::new(Some(vec![0.3, -0.2, 1.0, 0.5]), VehicleView::default()).expect("start");
            let mut sm = scene(SimSettings { dt: 1e-3, duration: 7.3 }, start, controller, Imperfections::default());
            sm.simulate().expect("simulates");
            let want = analyse(sm.law().expect("law"), sm.law_run());
            assert_eq!(sm.analysis(), &want, "{u2:?}/{memory:?}");
            assert!(want.j1[0] > 0.0 && want.k > 0.0);
            let run = sm.run();
            for (name, v) in [("g", &want.g), ("model_difference", &want.model_difference), ("J1", &want.j1)] {
                assert_eq!(&run.signal(name).expect(name).values, v, "{u2:?}/{memory:?}: {name}");
            }
            let names: Vec<&str> = run.signals.iter().map(|s| s.name.as_str()).collect();
            assert_eq!(names, ["x1", "x2", "x3", "x4", "u1", "u2", "g", "model_difference", "norm", "J1", "J2"]);
        }
    }

    /// The same on the imperfect loop (a unicycle on its EKF's estimate through a lagged u1): the
    /// analysis built on the second thread while the loop runs is `analyse` of the finished run,
    /// bit for bit, and the run's columns carry it; runs of a length that is and is not a whole
    /// number of pieces.
    #[test]
    fn pipelined_analysis_matches_analyse_on_the_imperfect_loop() {
        use crate::sim::control::imperfect::{InputDynamics, VehicleEstimator};
        use crate::sim::robust::actuator::ActuatorDynamics;
        for duration in [3.0, 2.047] {
            let view = VehicleView { kind: "unicycle".into(), start: Some(vec![0.0, 1.0, 0.0]), ..Default::default() };
            let lag = InputDynamics { u1: ActuatorDynamics { tau: 0.1, rate: 0.0 }, ..Default::default() };
            let imperfect = Imperfections {
                estimator: Some(VehicleEstimator::default()),
                actuator: Some(lag),
                ..Default::default()
            };
            let start = Start::new(None, view).expect("start");
            let mut sm = scene(SimSettings { dt: 1e-3, duration }, start, SmoothParams::default(), imperfect);
            sm.simulate().expect("simulates");
            assert!(!sm.vehicle_run.estimate.is_empty(), "the loop ran on the estimate");
            let want = analyse(sm.law().expect("law"), sm.law_run());
            assert_eq!(sm.analysis(), &want, "{duration} s");
            assert!(want.j1[0] > 0.0 && want.g.len() == sm.law_run().t.len());
            let run = sm.run();
            for (name, v) in [("g", &want.g), ("model_difference", &want.model_difference), ("J1", &want.j1)] {
                assert_eq!(&run.signal(name).expect(name).values, v, "{duration} s: {name}");
            }
        }
    }
}
