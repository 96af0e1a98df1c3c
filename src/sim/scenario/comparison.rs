//! Section 4.5 and Table 4.1 made measurable: every controller chapter 4 is compared with, on the
//! same chained system from the same initial state, side by side (`stabiliser_comparison`).
//!
//! **Which initial state** (`initial_state_reading`). The text simulates all controllers "for the
//! same system with the same initial condition" x(0) = (0, 0, 1), but (4.5.1) orders the states as
//! (1.3.1) does while chapter 4 uses (4.1.1). `"literal"` (the text's reading) hands the
//! numbers of `initial_state` to each law in its own coordinates (chained (1.3.1) for σ-process,
//! Pomet and ρ-exp; power form for the periodic law; (4.1.1) for the others), so the physical
//! starting points differ. `"mapped"` (the scene's default since issue 21: the literal reading hands
//! every law written in another ordering its hard direction) converts the (4.1.1) state to each law's coordinates, so all
//! start from one physical state (from (0, 0, 1) the mapped chained state is (0, 1, 0), where
//! Pomet's, ρ-exp's and the periodic law's time-varying terms vanish).
//!
//! Signals: `<id>.x1..xn` in the law's own coordinates (as the text plots them), `<id>.u1`,
//! `<id>.u2`, and `<id>.norm` = ‖x‖ of the state in chained coordinates (the same physical
//! quantity for every law; the settling times are measured on it).

use crate::sim::control::chained::aperiodic::{DynamicU1, DynamicU1Params, TianLi, TianLiParams};
use crate::sim::control::chained::measured::{Measured, StateNoise};
use crate::sim::control::chained::metrics::{measure_with_norms, ControllerMetrics};
use crate::sim::control::chained::periodic::{Periodic, PeriodicParams};
use crate::sim::control::chained::pomet::{Pomet, RhoExp, RhoExpParams};
use crate::sim::control::chained::sigma::{SigmaParams, SigmaProcess};
use crate::sim::control::chained::smooth::{SmoothLaw, SmoothParams};
use crate::sim::control::chained::static_lqr::{StaticLqr, StaticLqrParams};
use crate::sim::control::chained::{simulate_law, ChainedLaw, Coords, LawRun};
use crate::sim::draw::{DrawList, Rgba};
use crate::sim::params::{ParamMeta, ParamVisitor, Tunable};
use crate::sim::run::{Run, Signal};
use crate::sim::scenario::chained::{draw_actors, Actor, Start};
use crate::sim::scenario::{check_sim, fmt_vec, Handle, PlotSpec, Quantity, Scenario, SimSettings, Table};
use crate::sim::SimError;
use glam::DVec3;

/// Controller ids, in the order the table lists them.
pub const CONTROLLERS: [&str; 7] = ["smooth", "sigma", "pomet", "rho_exp", "periodic", "dynamic_u1", "tian_li"];
/// Controllers a scene may add that Table 4.1 does not compare: the static LQR of the
/// linearisation (`ch4_brockett`, the law Brockett's condition rules out).
pub const EXTRA_CONTROLLERS: [&str; 1] = ["static_lqr"];
/// The colour of the static LQR (magenta: apart from every Table 4.1 law and the red goal).
pub const STATIC_LQR_COLOR: Rgba = [0.80, 0.15, 0.60, 1.0];
/// The readings of the initial state.
pub const READINGS: [&str; 2] = ["literal", "mapped"];

/// One colour per controller (the view's ghosts and the plots' lines).
pub const COLORS: [Rgba; 7] = [
    [0.20, 0.45, 0.85, 1.0],
    [0.85, 0.20, 0.20, 1.0],
    [0.95, 0.55, 0.15, 1.0],
    [0.20, 0.70, 0.35, 1.0],
    [0.60, 0.35, 0.80, 1.0],
    [0.55, 0.40, 0.25, 1.0],
    [0.10, 0.65, 0.70, 1.0],
];

/// A law's outcome and its run's columns, or why it failed.
type LawResult = Result<(Outcome, Vec<Signal>), SimError>;

/// Measures a law's run and turns it into columns (on the worker thread that simulated it): the
/// states in the law's own coordinates, the inputs, ‖x‖. The outcome keeps the (4.1.1) states
/// for the view; the inputs move into the columns.
fn finish(id: &str, law: &(dyn ChainedLaw + Send), native: &[f64], mut r: LawRun) -> (Outcome, Vec<Signal>) {
    let norms = r.norms();
    let metrics = measure_with_norms(&r, &norms, id, &law.label(), law.pure_feedback());
    let coords = law.coords();
    let n = r.x.dim();
    let mut native_cols: Vec<Vec<f64>> = (0..n).map(|_| Vec::with_capacity(r.t.len())).collect();
    let (mut chained_buf, mut power_buf) = (vec![0.0; n], vec![0.0; n]);
    for x in r.x.iter() {
        match coords {
            Coords::Reordered => native_cols.iter_mut().zip(x).for_each(|(c, v)| c.push(*v)),
            // (1.3.1) x_1 = (4.1.1) x_1, x_i = (4.1.1) x_{n+2−i}: a permutation.
            Coords::Chained => {
                native_cols[0].push(x[0]);
                for i in 1..n {
                    native_cols[i].push(x[n - i]);
                }
            }
            Coords::Power => {
                // (4.1.1) → (1.3.1) (a permutation) → power form, in scratch buffers.
                chained_buf[0] = x[0];
                for i in 1..n {
                    chained_buf[i] = x[n - i];
                }
                crate::sim::model::power::power_from_chained_into(&chained_buf, &mut power_buf);
                native_cols.iter_mut().zip(&power_buf).for_each(|(c, v)| c.push(*v));
            }
        }
    }
    let mut columns: Vec<Signal> =
        native_cols.into_iter().enumerate().map(|(i, c)| Signal::new(format!("{id}.x{}", i + 1), "state", c)).collect();
    columns.push(Signal::new(format!("{id}.u1"), "input", std::mem::take(&mut r.u1)));
    columns.push(Signal::new(format!("{id}.u2"), "input", std::mem::take(&mut r.u2)));
    let decay = decay_rate(&r.t, &norms);
    let final_norm = norms.last().copied().unwrap_or(0.0);
    columns.push(Signal::new(format!("{id}.norm"), "norm", norms));
    let outcome =
        Outcome { id: id.to_string(), native_start: native.to_vec(), decay_rate: decay, final_norm, run: r, metrics };
    (outcome, columns)
}

/// The parameters of each law the comparison may run.
#[derive(Debug, Clone, Default)]
pub struct ComparisonLaws {
    /// The chapter-4 controller.
    pub smooth: SmoothParams,
    /// σ-process (section 3.2).
    pub sigma: SigmaParams,
    /// ρ-exponential stabiliser (4.5.2).
    pub rho_exp: RhoExpParams,
    /// Periodic time-varying control (section 3.3).
    pub periodic: PeriodicParams,
    /// Dynamic u1 of \[58\].
    pub dynamic_u1: DynamicU1Params,
    /// Tian–Li \[70\].
    pub tian_li: TianLiParams,
    /// The static LQR of the linearisation (not in Table 4.1).
    pub static_lqr: StaticLqrParams,
}

/// One controller's run and measures.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The law's id.
    pub id: String,
    /// The initial state in the law's own coordinates.
    pub native_start: Vec<f64>,
    /// The run's states in (4.1.1) order (its time and inputs move into the scenario's `Run`).
    pub run: LawRun,
    /// ‖x‖ at the end of the run.
    pub final_norm: f64,
    /// Table 4.1 measured.
    pub metrics: ControllerMetrics,
    /// −d ln‖x‖/dt fitted over the second half of the run (1/s): exponential convergence gives
    /// a clear positive rate, asymptotic (algebraic) convergence a rate that tends to zero.
    pub decay_rate: f64,
}

/// What `run --json` reports for the comparison.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ComparisonResults {
    /// One entry per controller, in the scene's order.
    pub controllers: Vec<ControllerResults>,
    /// `"literal"` or `"mapped"`.
    pub initial_state_reading: String,
    /// The seed of the state sensor's noise (`[noise]` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub noise_seed: Option<u64>,
}

/// One controller's measured Table 4.1 row.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ControllerResults {
    /// Settling times, peaks, jumps, sign changes.
    #[serde(flatten)]
    pub metrics: ControllerMetrics,
    /// −d ln‖x‖/dt over the second half (1/s), when it is defined.
    pub decay_rate: Option<f64>,
    /// x(0) in the law's own coordinates.
    pub initial_state_native: Vec<f64>,
    /// ‖x(T)‖.
    pub final_norm: f64,
}

/// The comparison scenario.
#[derive(Debug, Clone)]
pub struct Comparison {
    /// Step and horizon.
    pub sim: SimSettings,
    /// The common initial state and the view.
    pub start: Start,
    /// `"literal"` or `"mapped"`.
    pub reading: String,
    /// Controllers, by id.
    pub controllers: Vec<String>,
    /// Parameters of each controller.
    pub smooth: SmoothParams,
    /// σ-process.
    pub sigma: SigmaParams,
    /// ρ-exponential.
    pub rho_exp: RhoExpParams,
    /// Periodic.
    pub periodic: PeriodicParams,
    /// The dynamic-u1 control of \[58\].
    pub dynamic_u1: DynamicU1Params,
    /// Tian–Li \[70\].
    pub tian_li: TianLiParams,
    /// The static LQR of the linearisation.
    pub static_lqr: StaticLqrParams,
    /// A noisy state sensor every law reads through (issue 18), when on.
    pub noise: Option<StateNoise>,
    title: Option<String>,
    run: Run,
    outcomes: Vec<Outcome>,
}

impl Comparison {
    /// The family name scene files give in `scenario`.
    pub const KIND: &'static str = "stabiliser_comparison";

    /// The scenario from its parameters, not yet simulated (and not yet validated:
    /// [`Scenario::simulate`] checks `controllers` by id ([`CONTROLLERS`]) and `reading`, one of
    /// [`READINGS`]).
    pub fn new(
        sim: SimSettings,
        start: Start,
        reading: String,
        controllers: Vec<String>,
        laws: ComparisonLaws,
        title: Option<String>,
    ) -> Self {
        let ComparisonLaws { smooth, sigma, rho_exp, periodic, dynamic_u1, tian_li, static_lqr } = laws;
        Comparison {
            sim,
            start,
            reading,
            controllers,
            smooth,
            sigma,
            rho_exp,
            periodic,
            dynamic_u1,
            tian_li,
            static_lqr,
            noise: None,
            title,
            run: Run::default(),
            outcomes: Vec::new(),
        }
    }

    /// The comparison with every law reading its state through `noise` (issue 18).
    pub fn with_noise(mut self, noise: Option<StateNoise>) -> Self {
        self.noise = noise;
        self
    }

    /// The runs and measures (after `simulate`).
    pub fn outcomes(&self) -> &[Outcome] {
        &self.outcomes
    }

    /// The run's results (after `simulate`).
    pub fn typed_results(&self) -> ComparisonResults {
        ComparisonResults {
            controllers: self
                .outcomes
                .iter()
                .map(|o| ControllerResults {
                    metrics: o.metrics.clone(),
                    decay_rate: o.decay_rate.is_finite().then_some(o.decay_rate),
                    initial_state_native: o.native_start.clone(),
                    final_norm: o.final_norm,
                })
                .collect(),
            initial_state_reading: self.reading.clone(),
            noise_seed: self.noise.map(|n| n.seed),
        }
    }

    fn law(&self, id: &str) -> Result<Box<dyn ChainedLaw + Send>, SimError> {
        Ok(match id {
            "smooth" => Box::new(SmoothLaw::new(self.smooth.clone())?),
            "sigma" => Box::new(SigmaProcess::new(self.sigma.clone())),
            "pomet" => Box::new(Pomet::default()),
            "rho_exp" => Box::new(RhoExp::new(self.rho_exp.clone())),
            "periodic" => Box::new(Periodic::new(self.periodic.clone())),
            "dynamic_u1" => Box::new(DynamicU1::new(self.dynamic_u1.clone())),
            "tian_li" => Box::new(TianLi::new(self.tian_li.clone())),
            "static_lqr" => Box::new(StaticLqr::new(self.static_lqr.clone())),
            other => return Err(SimError::invalid("controllers", "a known controller", other)),
        })
    }

    fn color(&self, id: &str) -> Rgba {
        if id == "static_lqr" {
            return STATIC_LQR_COLOR;
        }
        CONTROLLERS.iter().position(|c| *c == id).map_or([0.5, 0.5, 0.5, 1.0], |i| COLORS[i])
    }

    /// True when the static LQR runs: the scene shows Brockett's obstruction.
    pub fn shows_brockett(&self) -> bool {
        self.controllers.iter().any(|c| c == "static_lqr")
    }
}

impl Tunable for Comparison {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        self.sim.visit(v);
        self.start.visit(v);
        v.choice(
            ParamMeta::new(
                "initial_state_reading",
                "",
                0.0,
                0.0,
                "the text's numbers in each law's coordinates, or one physical state",
            ),
            &READINGS,
            &mut self.reading,
        );
        let on = |id: &str| self.controllers.iter().any(|c| c == id);
        let (s, g, r, p, d, t) =
            (on("smooth"), on("sigma"), on("rho_exp"), on("periodic"), on("dynamic_u1"), on("tian_li"));
        let lqr = on("static_lqr");
        let mut group = |name: &str, show: bool, f: &mut dyn FnMut(&mut dyn ParamVisitor)| {
            if show {
                v.begin_group(name);
                f(v);
                v.end_group();
            }
        };
        group("smooth", s, &mut |v| self.smooth.visit(v));
        group("sigma", g, &mut |v| self.sigma.visit(v));
        group("rho_exp", r, &mut |v| self.rho_exp.visit(v));
        group("periodic", p, &mut |v| self.periodic.visit(v));
        group("dynamic_u1", d, &mut |v| self.dynamic_u1.visit(v));
        group("tian_li", t, &mut |v| self.tian_li.visit(v));
        group("static_lqr", lqr, &mut |v| self.static_lqr.visit(v));
        if let Some(n) = &mut self.noise {
            v.begin_group("noise");
            n.visit(v);
            v.end_group();
        }
    }
}

/// −d ln‖x‖/dt by least squares over the second half of the run (samples with ‖x‖ > 1e-12).
fn decay_rate(t: &[f64], norm: &[f64]) -> f64 {
    let half = t.last().copied().unwrap_or(0.0) / 2.0;
    let pts: Vec<(f64, f64)> = t
        .iter()
        .zip(norm)
        .filter(|(t, n)| **t >= half && **n > 1e-12 && n.is_finite())
        .map(|(t, n)| (*t, n.ln()))
        .collect();
    if pts.len() < 2 {
        return f64::NAN;
    }
    let k = pts.len() as f64;
    let (mt, my) = (pts.iter().map(|p| p.0).sum::<f64>() / k, pts.iter().map(|p| p.1).sum::<f64>() / k);
    let (sxy, sxx) = pts.iter().fold((0.0, 0.0), |(a, b), p| (a + (p.0 - mt) * (p.1 - my), b + (p.0 - mt).powi(2)));
    -sxy / sxx
}

impl Scenario for Comparison {
    fn kind(&self) -> &'static str {
        Self::KIND
    }

    fn title(&self) -> String {
        let title =
            self.title.clone().unwrap_or_else(|| "Chapter 4 compared with other stabilisers (section 4.5)".into());
        let title = crate::sim::scenario::chained::title_following_start(&title, &self.start.initial_state);
        if self.reading == "literal" {
            format!("{title}, the text's literal reading")
        } else {
            title
        }
    }

    fn params(&mut self) -> &mut dyn Tunable {
        self
    }

    fn validate(&self) -> Result<(), SimError> {
        let steps = check_sim(&self.sim)?;
        if self.controllers.is_empty() {
            return Err(SimError::invalid("controllers", "at least one controller", "an empty list"));
        }
        for (i, c) in self.controllers.iter().enumerate() {
            if !CONTROLLERS.contains(&c.as_str()) && !EXTRA_CONTROLLERS.contains(&c.as_str()) {
                let known: Vec<String> =
                    CONTROLLERS.iter().chain(&EXTRA_CONTROLLERS).map(|c| format!("\"{c}\"")).collect();
                return Err(SimError::invalid(
                    &format!("controllers.{i}"),
                    &format!("one of {}", known.join(", ")),
                    format!("\"{c}\""),
                ));
            }
        }
        if !READINGS.contains(&self.reading.as_str()) {
            return Err(SimError::invalid(
                "initial_state_reading",
                "\"literal\" or \"mapped\"",
                format!("\"{}\"", self.reading),
            ));
        }
        let mut start = self.start.clone();
        start.resolve()?;
        self.smooth.validate()?;
        // Per controller: its states in its own coordinates, u1, u2 and the norm, and the law's
        // own record of the state and inputs.
        let n = start.initial_state.len();
        let columns = 1 + self.controllers.len() * ((n + 3) + (n + 2));
        crate::sim::budget::check_recording("sim.dt", steps as f64 + 1.0, columns, self.sim.dt)
    }

    fn simulate_validated(&mut self) -> Result<(), SimError> {
        self.start.resolve()?;
        let x0 = self.start.initial_state.clone();
        let mapped = self.reading == "mapped";
        let (dt, duration) = (self.sim.dt, self.sim.duration);
        let mut jobs = Vec::new();
        for id in &self.controllers {
            let mut law = self.law(id)?;
            if let Some(p) = self.noise {
                law = Box::new(Measured::new(law, p));
            }
            let native = if mapped { law.coords().from_reordered(&x0) } else { x0.clone() };
            jobs.push((id.clone(), law, native));
        }
        // The laws are independent: simulate them on all cores (`sim::parallel::map`; one after
        // another on wasm32), the longest first, each worker taking the next job when it is free
        // (ρ-exp, with its λ solve, costs the most). Relative costs measured on the comparison
        // scene (bench breakdown, 30 s at 1 ms).
        let mut results: Vec<Option<LawResult>> = (0..jobs.len()).map(|_| None).collect();
        let cost = |id: &str| -> f64 {
            match id {
                "rho_exp" => 2.0,
                "smooth" => 1.2,
                "periodic" | "tian_li" => 0.9,
                "pomet" => 0.7,
                "sigma" | "dynamic_u1" => 0.5,
                "static_lqr" => 0.3,
                _ => 1.0,
            }
        };
        let mut queue: Vec<_> = jobs.iter_mut().zip(results.iter_mut()).collect();
        queue.sort_by(|a, b| cost(&b.0 .0).total_cmp(&cost(&a.0 .0)));
        crate::sim::parallel::map(queue, |((id, law, native), slot)| {
            let r = simulate_law(law.as_mut(), native, dt, duration)
                .map(|r| finish(id, law.as_ref(), native, r))
                .map_err(|e| match e {
                    SimError::InvalidParameter { name, expected, got } => {
                        SimError::InvalidParameter { name, expected: format!("{expected} ({id})"), got }
                    }
                    SimError::Diverged { t, what } => SimError::Diverged { t, what: format!("{id}: {what}") },
                    other => other,
                });
            *slot = Some(r);
        });
        let mut outcomes = Vec::new();
        let mut columns = Vec::new();
        let mut t_common = Vec::new();
        for ((id, _, _), res) in jobs.into_iter().zip(results) {
            let (mut outcome, cols) = res.unwrap_or_else(|| Err(SimError::NoSolution(format!("{id} did not run"))))?;
            if t_common.is_empty() {
                t_common = std::mem::take(&mut outcome.run.t);
            }
            columns.extend(cols);
            outcomes.push(outcome);
        }
        let run = Run::from_signals(t_common, columns).into_finite()?;
        self.run = run;
        self.outcomes = outcomes;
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
        let actors: Vec<Actor<'_>> =
            self.outcomes.iter().map(|o| Actor { name: &o.id, color: self.color(&o.id), x: &o.run.x }).collect();
        draw_actors(view, &actors, self.run.index_at(t), out);
        if self.shows_brockett() && view == crate::sim::scenario::chained::View::Chain {
            let span = out.bounds().map_or(1.0, |(lo, hi)| (hi - lo).max_element());
            crate::sim::scenario::brockett::draw_obstruction(0.35 * span.max(0.1), out);
        }
    }

    fn explanation(&self) -> Option<crate::sim::scenario::Explanation> {
        Some(crate::sim::scenario::explain::comparison::explain(self))
    }

    fn plots(&self) -> Vec<PlotSpec> {
        let ids: Vec<&str> = self.outcomes.iter().map(|o| o.id.as_str()).collect();
        let colors: Vec<Rgba> = ids.iter().map(|id| self.color(id)).collect();
        let plot = |title: &str, y: &str, s: &str| PlotSpec::per_prefix(title, y, &ids, s, &colors);
        vec![
            plot("‖x‖ (chained coordinates)", "‖x‖", "norm"),
            plot("u1", "u1", "u1"),
            plot("u2", "u2", "u2"),
            plot("x1", "x1", "x1"),
        ]
    }

    fn quantities(&self) -> Vec<Quantity> {
        let mut q = vec![
            Quantity::new("initial state (as given)", fmt_vec(&self.start.initial_state)),
            Quantity::new("initial state reading", &self.reading),
        ];
        for o in &self.outcomes {
            q.push(Quantity::new(format!("{}: start in its coordinates", o.id), fmt_vec(&o.native_start)));
            if let Some(x0) = o.run.x.first() {
                let pose = crate::sim::scenario::explain::comparison::physical_start(x0);
                if !pose.is_empty() {
                    q.push(Quantity::new(format!("{}: as a unicycle", o.id), pose));
                }
            }
        }
        q
    }

    fn tables(&self) -> Vec<Table> {
        let f = |s: Option<f64>| s.map_or("—".to_string(), |t| format!("{t:.2}"));
        let rows = self
            .outcomes
            .iter()
            .map(|o| {
                let m = &o.metrics;
                let peak = m.peak_u1.max(m.peak_u2).max(1e-300);
                vec![
                    o.id.replace('_', " "),
                    f(m.settling_time_2pct),
                    f(m.settling_time_5pct),
                    format!("{:.3}", m.peak_u1),
                    format!("{:.3}", m.peak_u2),
                    format!("{:.3}", m.max_jump),
                    if m.max_jump > 0.1 * peak { "no".into() } else { "yes".into() },
                    format!("{:.3}", o.decay_rate),
                    m.sign_changes.to_string(),
                    if m.pure_feedback { "yes".into() } else { "no".into() },
                ]
            })
            .collect();
        vec![Table {
            title: "Table 4.1, measured".into(),
            columns: [
                "controller",
                "settle 2 % (s)",
                "settle 5 % (s)",
                "peak |u1|",
                "peak |u2|",
                "largest jump",
                "continuous",
                "decay (1/s)",
                "sign changes",
                "pure feedback",
            ]
            .iter()
            .map(|s| s.to_string())
            .collect(),
            rows,
            note: format!(
                "x(0) = {} read {} ({}); settling on ‖x‖ in chained coordinates; sign changes of u1 and u2 after the 5 % settling time; decay rate = −d ln‖x‖/dt over the second half",
                fmt_vec(&self.start.initial_state),
                self.reading,
                if self.reading == "literal" {
                    "the same numbers in each law's own coordinates, as the text does"
                } else {
                    "one physical state mapped into each law's coordinates"
                }
            ),
        }]
    }

    fn final_state(&self) -> Vec<f64> {
        self.outcomes.iter().filter_map(|o| o.run.x.last()).flatten().copied().collect()
    }

    fn results(&self) -> crate::sim::scenario::Results {
        crate::sim::scenario::Results::Comparison(self.typed_results())
    }

    fn handles(&self) -> Vec<Handle> {
        self.start.handle().into_iter().collect()
    }

    fn drag_handle(&mut self, id: usize, to: DVec3) -> bool {
        id == 0 && self.start.drag(to)
    }

    /// One click between the two readings of the initial state.
    fn actions(&self) -> Vec<crate::sim::scenario::Action> {
        let label = if self.reading == "literal" {
            "one physical start for every law (mapped)"
        } else {
            "the text's literal reading (x(0) in each law's coordinates)"
        };
        vec![crate::sim::scenario::Action { id: 0, label: label.into() }]
    }

    fn act(&mut self, id: usize) -> bool {
        if id != 0 {
            return false;
        }
        self.reading = if self.reading == "literal" { "mapped" } else { "literal" }.into();
        true
    }
}
