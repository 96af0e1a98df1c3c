//! Chapter 5: the saturated stabiliser of a chained system from one initial state
//! (`saturated_stabiliser`), shown as the chain, a unicycle or a car (Remark 5.3.1: parking).
//!
//! The switching instants t1, t2 are located exactly by the controller's own driver
//! ([`crate::sim::control::chained::saturated`]); the run's samples are the grid k·dt plus t1
//! and t2. The buffer zone |x1| ≤ d is drawn; the input bars show |u1| ≤ δ1 and |u2| ≤ δ2.

use crate::sim::control::chained::saturated::{
    simulate_saturated, suggest_d, Phase, SaturatedFeedback, SaturatedParams, SaturatedRun,
};
use crate::sim::control::imperfect::{simulate_vehicle, Imperfections, Vehicle, VehicleRun};
use crate::sim::draw::{palette, DrawList, Label, Polyline};
use crate::sim::params::{ParamVisitor, Tunable};
use crate::sim::run::{Run, Signal};
use crate::sim::scenario::chained::{draw_actors, run_columns, Actor, Start, View};
use crate::sim::scenario::chained_imperfect as ci;
use crate::sim::scenario::{check_sim, fmt_vec, Handle, InputBar, PlotSpec, Quantity, Scenario, SimSettings};
use crate::sim::SimError;
use glam::DVec3;

/// What `run --json` reports for the chapter-5 scene.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SaturatedResults {
    /// When x1 enters the buffer zone (s).
    pub t_d: f64,
    /// The switching time t1 (s), if reached.
    pub t1: Option<f64>,
    /// The stopping time t2 (s), if reached.
    pub t2: Option<f64>,
    /// Which branch of (5.2.6) ran after t1.
    pub branch: Option<u8>,
    /// True when the law ran in the flipped coordinates (x1(0) < 0).
    pub flipped: bool,
    /// max |u1|.
    pub peak_u1: f64,
    /// max |u2|.
    pub peak_u2: f64,
    /// |u_i| ≤ δ_i throughout (to 1e-12 relative).
    pub inputs_within_bounds: bool,
    /// ‖x(t2)‖.
    pub norm_at_t2: Option<f64>,
    /// x(t2).
    pub x_at_t2: Option<Vec<f64>>,
    /// x(0) in the order (4.1.1).
    pub initial_state: Vec<f64>,
    /// x(T) in the order (4.1.1).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub final_chained_state: Option<Vec<f64>>,
    /// d suggested by section 5.2.2 for the horizon T_m.
    pub suggested_d: SuggestedD,
    /// The seed of the sensors' noise (`[noise]` or `[estimator]` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub noise_seed: Option<u64>,
    /// The EKF's position error |p̂ − p| over the run, m (`[estimator]` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub estimation_error: Option<crate::sim::robust::ErrorStats>,
    /// Fraction of the samples whose NEES lies within its 95 % χ² bounds (`[estimator]` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nees_within_bounds: Option<f64>,
}

/// The buffer-zone width section 5.2.2 suggests.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SuggestedD {
    /// The horizon T_m it was computed for (s).
    pub t_m: f64,
    /// The suggested d.
    pub d: f64,
    /// The fraction of the state left at T_m.
    pub fraction_left: f64,
}

/// The chapter-5 scenario.
#[derive(Debug, Clone)]
pub struct Saturated {
    /// Step and horizon.
    pub sim: SimSettings,
    /// Initial state and view.
    pub start: Start,
    /// Controller parameters.
    pub controller: SaturatedParams,
    title: Option<String>,
    run: Run,
    sat: SaturatedRun,
    states: crate::sim::control::chained::States,
    /// Issue 18's imperfections (`[noise]`, `[plant]`, `[actuator]`, `[estimator]`), all off
    /// by default; any one on runs the sampled loop of [`crate::sim::control::imperfect`].
    pub imperfect: Imperfections,
    vehicle_run: VehicleRun,
}

impl Saturated {
    /// The family name scene files give in `scenario`.
    pub const KIND: &'static str = "saturated_stabiliser";

    /// The scenario from its parameters, not yet simulated (nor validated: see
    /// [`Scenario::simulate`]).
    pub fn new(sim: SimSettings, start: Start, controller: SaturatedParams, title: Option<String>) -> Self {
        Saturated {
            sim,
            start,
            controller,
            title,
            run: Run::default(),
            sat: SaturatedRun::default(),
            states: Default::default(),
            imperfect: Imperfections::default(),
            vehicle_run: VehicleRun::default(),
        }
    }

    /// The controller's run (after `simulate`).
    pub fn saturated_run(&self) -> &SaturatedRun {
        &self.sat
    }

    /// The run's results (after `simulate`).
    pub fn typed_results(&self) -> SaturatedResults {
        let r = &self.sat;
        let (d, fraction_left) = suggest_d(self.controller.k, self.controller.delta1, self.n(), self.controller.t_m);
        let n = self.n();
        SaturatedResults {
            t_d: r.t_d,
            t1: r.t1,
            t2: r.t2,
            branch: r.branch,
            flipped: r.flipped,
            peak_u1: Self::peak(&r.u1),
            peak_u2: Self::peak(&r.u2),
            inputs_within_bounds: r.u1.iter().all(|u| u.abs() <= self.controller.delta1 * (1.0 + 1e-12))
                && r.u2.iter().all(|u| u.abs() <= self.controller.delta2 * (1.0 + 1e-12)),
            norm_at_t2: self.x_t2_norm(),
            x_at_t2: r.x_at_t2().map(<[f64]>::to_vec),
            initial_state: self.start.initial_state.clone(),
            final_chained_state: r.x.last().cloned(),
            suggested_d: SuggestedD { t_m: self.controller.t_m, d, fraction_left },
            noise_seed: self.imperfect.seed(),
            estimation_error: ci::estimation_error(&self.vehicle_run),
            nees_within_bounds: self.vehicle(n).and_then(|v| ci::nees_within_bounds(&self.vehicle_run, v)),
        }
    }

    fn n(&self) -> usize {
        self.start.initial_state.len()
    }

    /// One line per imperfection that is on (the panel's explanation tells them).
    pub fn imperfections_described(&self) -> Vec<String> {
        self.vehicle(self.n()).map_or(Vec::new(), |v| ci::describe(&self.imperfect, v))
    }

    /// The loop's vehicle (None when the view does not parse).
    fn vehicle(&self, n: usize) -> Option<Vehicle> {
        self.start.view().ok().map(|v| ci::vehicle_of(v, n))
    }

    /// True when an imperfection is on: the sampled loop runs.
    fn imperfect_on(&self) -> bool {
        self.imperfect.noise.is_some() || self.imperfect.needs_vehicle_loop()
    }

    /// The chapter-5 law sampled on the imperfect vehicle ([`crate::sim::control::imperfect`]): the
    /// phase logic is checked at the samples ([`SaturatedFeedback`]), t2 is the first sample of
    /// the `Done` phase.
    fn simulate_imperfect(&mut self) -> Result<(), SimError> {
        let x0 = self.start.initial_state.clone();
        let vehicle = ci::vehicle_of(self.start.view()?, x0.len());
        let mut fb = SaturatedFeedback::new(&self.controller, &x0)?;
        let mut phase = Vec::new();
        let vr = simulate_vehicle(&mut fb, vehicle, &x0, self.sim.dt, self.sim.duration, &self.imperfect, |f, _| {
            phase.push(f.phase())
        })?;
        let m = self.n() - 1;
        // w at every sample, as rows (the controller's record) and as the run's columns.
        let mut w: Vec<Vec<f64>> = Vec::with_capacity(vr.t.len());
        let mut w_columns: Vec<Vec<f64>> = (0..m).map(|_| Vec::with_capacity(vr.t.len())).collect();
        let mut row = vec![0.0; m];
        for (x, p) in vr.x.iter().zip(&phase) {
            fb.transformed_into(x, *p, &mut row);
            for (c, v) in w_columns.iter_mut().zip(&row) {
                c.push(*v);
            }
            w.push(row.clone());
        }
        let t1 = fb.t1();
        let k1 = t1.map(|t1| vr.t.partition_point(|&s| s < t1));
        let branch = k1.and_then(|k| match phase.get(k) {
            Some(Phase::Branch1) => Some(1),
            Some(Phase::Branch2) => Some(2),
            _ => None,
        });
        let t2 = k1.and_then(|k| phase[k..].iter().position(|p| *p == Phase::Done).map(|j| vr.t[k + j]));
        let law_run = crate::sim::control::chained::LawRun {
            t: vr.t.clone(),
            x: vr.x.clone(),
            u1: vr.u1.clone(),
            u2: vr.u2.clone(),
            internal: crate::sim::control::chained::States::with_capacity(0, 0),
        };
        let mut extra: Vec<Signal> = w_columns
            .into_iter()
            .enumerate()
            .map(|(i, c)| Signal::new(format!("w{}", i + 1), "transformed", c))
            .collect();
        extra.push(Signal::new("norm", "norm", law_run.norms()));
        extra.extend(ci::estimate_columns(&vr, vehicle));
        self.run = Run::from_signals(vr.t.clone(), run_columns("", &law_run, extra)).into_finite()?;
        self.sat = SaturatedRun {
            t: vr.t.clone(),
            x: vr.x.iter().map(<[f64]>::to_vec).collect(),
            u1: vr.u1.clone(),
            u2: vr.u2.clone(),
            w,
            phase,
            t_d: fb.t_d(),
            t1,
            t2,
            branch,
            flipped: fb.flipped(),
            events: Vec::new(),
        };
        self.states = law_run.x;
        self.vehicle_run = vr;
        Ok(())
    }

    fn peak(v: &[f64]) -> f64 {
        super::chained::peak(v)
    }

    fn x_t2_norm(&self) -> Option<f64> {
        self.sat.x_at_t2().map(|x| x.iter().map(|v| v * v).sum::<f64>().sqrt())
    }
}

impl Tunable for Saturated {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        self.sim.visit(v);
        self.start.visit(v);
        v.begin_group("controller");
        self.controller.visit(v);
        v.end_group();
        ci::visit(&mut self.imperfect, true, v);
    }
}

impl Scenario for Saturated {
    fn kind(&self) -> &'static str {
        Self::KIND
    }

    fn title(&self) -> String {
        let title = self.title.clone().unwrap_or_else(|| "Saturated stabiliser (chapter 5)".into());
        crate::sim::scenario::chained::title_following_start(&title, &self.start.initial_state)
    }

    fn params(&mut self) -> &mut dyn Tunable {
        self
    }

    fn validate(&self) -> Result<(), SimError> {
        let steps = check_sim(&self.sim)?;
        let mut start = self.start.clone();
        start.resolve()?;
        let n = start.initial_state.len();
        self.controller.check(n)?;
        // The run's columns (t, x1..xn, u1, u2, w1..w(n−1), norm) and the controller's own
        // record of x, w, u1 and u2 beside them.
        let columns = (1 + n + 2 + n.saturating_sub(1) + 1) + (2 * n + 1) + ci::columns(&self.imperfect);
        if self.imperfect_on() {
            let view = self.start.view()?;
            self.imperfect.check(ci::vehicle_of(view, n), self.sim.dt)?;
        }
        crate::sim::budget::check_recording("sim.dt", steps as f64 + 1.0, columns, self.sim.dt)
    }

    fn simulate_validated(&mut self) -> Result<(), SimError> {
        self.start.resolve()?;
        if self.imperfect_on() {
            return self.simulate_imperfect();
        }
        self.vehicle_run = VehicleRun::default();
        let r = simulate_saturated(&self.controller, &self.start.initial_state, self.sim.dt, self.sim.duration)?;
        let law_run = crate::sim::control::chained::LawRun {
            t: r.t.clone(),
            x: crate::sim::control::chained::States::from_rows(&r.x),
            u1: r.u1.clone(),
            u2: r.u2.clone(),
            internal: crate::sim::control::chained::States::with_capacity(0, 0),
        };
        let m = self.n() - 1;
        let mut extra: Vec<Signal> = (0..m)
            .map(|i| Signal::new(format!("w{}", i + 1), "transformed", r.w.iter().map(|w| w[i]).collect()))
            .collect();
        extra.push(Signal::new("norm", "norm", law_run.norms()));
        let run = Run::from_signals(r.t.clone(), run_columns("", &law_run, extra)).into_finite()?;
        self.run = run;
        self.sat = r;
        self.states = law_run.x;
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
        let k = self.sat.index_at(t);
        draw_actors(view, &[Actor { name: "saturated", color: palette::BLUE, x: &self.states }], k, out);
        // The buffer zone |x1| ≤ d: x1 is the chain's first axis and the vehicle's x.
        let d = self.controller.d;
        let (lo, hi) = out.bounds().unwrap_or((DVec3::splat(-1.0), DVec3::splat(1.0)));
        let (y0, y1) = (lo.y.min(-1.0) - 1.0, hi.y.max(1.0) + 1.0);
        for x in [-d, d] {
            out.lines.push(Polyline {
                points: vec![DVec3::new(x, y0, 0.02), DVec3::new(x, y1, 0.02)],
                color: [0.85, 0.55, 0.10, 1.0],
                width: 2.0,
                dashed: true,
            });
        }
        out.labels.push(Label {
            p_in_world: DVec3::new(d, y1, 0.05),
            text: format!("buffer zone |x1| <= d = {d}"),
            color: palette::BLACK,
        });
        ci::draw(&self.vehicle_run, k, out);
        if view == View::Chain {
            // Mark t1 and t2 on the path.
            for (tt, name) in [(self.sat.t1, "t1"), (self.sat.t2, "t2")] {
                if let Some(tt) = tt {
                    let x = &self.sat.x[self.sat.index_at(tt)];
                    out.labels.push(Label {
                        p_in_world: DVec3::new(x[0], x[1], x[2]),
                        text: format!("{name} = {tt:.3} s"),
                        color: palette::BLACK,
                    });
                }
            }
        }
    }

    fn plots(&self) -> Vec<PlotSpec> {
        let n = self.n();
        let xs: Vec<String> = (1..=n).map(|i| format!("x{i}")).collect();
        let xs: Vec<&str> = xs.iter().map(String::as_str).collect();
        let ws: Vec<String> = (1..n).map(|i| format!("w{i}")).collect();
        let ws: Vec<&str> = ws.iter().map(String::as_str).collect();
        let mut p = vec![
            PlotSpec::time("States (4.1.1)", "x", &xs),
            PlotSpec::time("Inputs (5.2.4), (5.2.6), |u_i| <= δ_i", "u", &["u1", "u2"]),
            PlotSpec::time("w (5.2.7) / w′ (5.2.8)", "w", &ws),
        ];
        if let Some(v) = self.vehicle(n) {
            p.extend(ci::plots(&self.imperfect, v));
        }
        p
    }

    fn quantities(&self) -> Vec<Quantity> {
        let f = |s: Option<f64>| s.map_or("not reached".to_string(), |t| format!("{t:.4} s"));
        let (d_sug, frac) = suggest_d(self.controller.k, self.controller.delta1, self.n(), self.controller.t_m);
        let mut q = vec![
            Quantity::new("initial state x(0)", fmt_vec(&self.start.initial_state)),
            Quantity::new("t_d (x1 enters the buffer zone)", format!("{:.4} s", self.sat.t_d)),
            Quantity::new("t1 (u2 linear)", f(self.sat.t1)),
            Quantity::new("t2 (x1 = 0, controls stop)", f(self.sat.t2)),
            Quantity::new("branch", self.sat.branch.map_or("—".to_string(), |b| b.to_string())),
            Quantity::new("coordinates flipped (x1(0) < 0)", self.sat.flipped),
            Quantity::new("peak |u1| (δ1)", format!("{:.4} ({})", Self::peak(&self.sat.u1), self.controller.delta1)),
            Quantity::new("peak |u2| (δ2)", format!("{:.4} ({})", Self::peak(&self.sat.u2), self.controller.delta2)),
            Quantity::new(
                format!("suggested d for T_m = {} s (section 5.2.2)", self.controller.t_m),
                format!("{d_sug:.3} (leaves {:.1} % of the state)", 100.0 * frac),
            ),
        ];
        if let Some(nrm) = self.x_t2_norm() {
            q.push(Quantity::new("‖x(t2)‖", format!("{nrm:.3e}")));
        }
        if let (true, Some(v)) = (self.imperfect_on(), self.vehicle(self.n())) {
            q.extend(ci::quantities(&self.imperfect, &self.vehicle_run, v));
        }
        q
    }

    fn input_bars(&self, t: f64) -> Vec<InputBar> {
        if self.sat.t.is_empty() {
            return Vec::new();
        }
        let k = self.sat.index_at(t);
        vec![
            InputBar::new("u1", self.sat.u1[k], self.controller.delta1),
            InputBar::new("u2", self.sat.u2[k], self.controller.delta2),
        ]
    }

    fn final_state(&self) -> Vec<f64> {
        let Some(x) = self.sat.x.last() else { return Vec::new() };
        match self.start.view() {
            Ok(v) => v.pose(x),
            Err(_) => x.clone(),
        }
    }

    fn results(&self) -> crate::sim::scenario::Results {
        crate::sim::scenario::Results::Saturated(self.typed_results())
    }

    fn explanation(&self) -> Option<crate::sim::scenario::Explanation> {
        Some(crate::sim::scenario::explain::chained::saturated(self))
    }

    /// t_d, t1 and t2 (the buffer entered, the switch, the stop), where reached.
    fn stage_times(&self) -> Vec<f64> {
        let r = &self.sat;
        let mut t: Vec<f64> = [Some(0.0), Some(r.t_d), r.t1, r.t2].into_iter().flatten().collect();
        t.sort_by(f64::total_cmp);
        t.dedup();
        t
    }

    fn handles(&self) -> Vec<Handle> {
        self.start.handle().into_iter().collect()
    }

    fn drag_handle(&mut self, id: usize, to: DVec3) -> bool {
        id == 0 && self.start.drag(to)
    }
}
