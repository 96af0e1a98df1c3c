//! Parallel parking with the open-loop methods of section 3.1, one car per method, side by side.
//!
//! Each car is steered in its chained form (1.3.1) of order 4 (z1 = x, z2 = tanφ/(l cos³θ),
//! z3 = tanθ, z4 = y, section 1.3): the plan is made for the chained system and mapped back
//! through the state and input transformations, so every car is a real car-like robot (1.2.2)
//! moving with its own inputs (v1, v2). A car parked sideways has x_f = x_0, which the text's
//! piecewise-constant and polynomial methods cannot do in one leg; `plan_auto` inserts a via
//! point (see [`crate::sim::control::open_loop`]).

use crate::sim::control::open_loop::{plan_auto, simulate_plan_samples, Method, OpenLoopParams, OpenLoopPlan};
use crate::sim::draw::{palette, yaw, DrawList, Glyph, GlyphKind, Label, Polyline, Surface};
use crate::sim::model::car::{car_and_inputs_from_chained, chained_from_car};
use crate::sim::params::{ParamMeta, ParamVisitor, Tunable};
use crate::sim::run::{Run, Signal};
use crate::sim::scenario::{check_sim, fmt_vec, xy_path, PlotSpec, Quantity, Scenario, SimSettings};
use crate::sim::SimError;
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// The car and its task (`[car]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CarTask {
    /// Wheelbase l (m); also the "car length" the scene parks by.
    pub wheelbase: f64,
    /// Start (x m, y m, θ rad, φ rad), rear-axle midpoint.
    pub start: [f64; 4],
    /// Goal (x m, y m, θ rad, φ rad).
    pub goal: [f64; 4],
    /// The steering-angle limit |φ| ≤ max_steer (rad) a real car has, drawn on the φ plot
    /// (the open-loop plans do not respect it; 0.61 rad = 35°, a typical car).
    pub max_steer: f64,
}

impl Default for CarTask {
    fn default() -> Self {
        CarTask { wheelbase: 2.5, start: [0.0; 4], goal: [0.0, 2.5, 0.0, 0.0], max_steer: 0.61 }
    }
}

/// One car's result.
#[derive(Debug, Clone)]
pub struct CarOutcome {
    /// The method that steered it.
    pub method: Method,
    /// The plan in chained coordinates.
    pub plan: OpenLoopPlan,
    /// ‖q(T) − q_goal‖ at the end of the horizon (x, y in m; θ, φ in rad).
    pub final_error: f64,
    /// Largest |φ| along the way (rad).
    pub max_steer: f64,
}

/// What `run --json` reports for the parking scene, per method by its scene spelling.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ParkingResults {
    /// The goal pose (x m, y m, θ rad, φ rad).
    pub goal: [f64; 4],
    /// ‖q(T) − q_goal‖ at the end of the horizon.
    pub final_error: std::collections::BTreeMap<String, f64>,
    /// q(T).
    pub final_states: std::collections::BTreeMap<String, [f64; 4]>,
    /// The plan's duration (s).
    pub plan_duration: std::collections::BTreeMap<String, f64>,
}

/// The parking scenario.
#[derive(Debug, Clone)]
pub struct Parking {
    /// Step and horizon.
    pub sim: SimSettings,
    /// The car and its task.
    pub car: CarTask,
    /// Steering parameters.
    pub open_loop: OpenLoopParams,
    /// One car per method.
    pub methods: Vec<Method>,
    title: Option<String>,
    run: Run,
    outcomes: Vec<CarOutcome>,
    /// Each method's chained coordinates and inputs sampled for the plots, made once per run.
    chained: std::sync::Arc<[crate::sim::scenario::parking_views::ChainedCurves]>,
}

const STATES: [&str; 4] = ["x", "y", "theta", "phi"];
const INPUTS: [&str; 2] = ["v1", "v2"];

impl Parking {
    /// The family name scene files give in `scenario`.
    pub const KIND: &'static str = "parallel_parking";

    /// A scenario from its settings (not yet simulated).
    pub fn new(
        sim: SimSettings,
        car: CarTask,
        open_loop: OpenLoopParams,
        methods: Vec<Method>,
        title: Option<String>,
    ) -> Self {
        Parking {
            sim,
            car,
            open_loop,
            methods,
            title,
            run: Run::default(),
            outcomes: Vec::new(),
            chained: std::sync::Arc::default(),
        }
    }

    /// Each car's result (after [`Scenario::simulate`]).
    pub fn outcomes(&self) -> &[CarOutcome] {
        &self.outcomes
    }

    /// Each method's chained coordinates and inputs for the plots (after `simulate`).
    pub fn chained_curves(&self) -> &[crate::sim::scenario::parking_views::ChainedCurves] {
        &self.chained
    }

    /// Lateral offset of car `i` in the view, so that the cars park side by side.
    fn lane(&self, i: usize) -> f64 {
        let span = (self.car.goal[1] - self.car.start[1]).abs();
        -(i as f64) * (span + 2.5 * self.car.wheelbase + 2.0)
    }

    /// The run's results (after `simulate`).
    pub fn typed_results(&self) -> ParkingResults {
        let name = |o: &CarOutcome| o.method.as_str().to_string();
        ParkingResults {
            goal: self.car.goal,
            final_error: self.outcomes.iter().map(|o| (name(o), o.final_error)).collect(),
            final_states: self.outcomes.iter().map(|o| (name(o), self.state_at(o.method, self.sim.duration))).collect(),
            plan_duration: self.outcomes.iter().map(|o| (name(o), o.plan.duration())).collect(),
        }
    }

    /// The start and the goal in chained coordinates (1.3): an error naming `car.start` or
    /// `car.goal` on the transform's singular set.
    fn chained_ends(&self) -> Result<([f64; 4], [f64; 4]), SimError> {
        let l = self.car.wheelbase;
        let field = |e: SimError, name: &str| match e {
            SimError::Singular { what, at } => {
                SimError::invalid(name, &format!("a configuration off the singular set ({what})"), at)
            }
            other => other,
        };
        let z0 = chained_from_car(self.car.start, l).map_err(|e| field(e, "car.start"))?;
        let zf = chained_from_car(self.car.goal, l).map_err(|e| field(e, "car.goal"))?;
        Ok((z0, zf))
    }

    fn state_at(&self, method: Method, t: f64) -> [f64; 4] {
        let mut q = [f64::NAN; 4];
        for (k, n) in STATES.iter().enumerate() {
            q[k] = self.run.value_at(&format!("{}.{n}", method.as_str()), t).unwrap_or(f64::NAN);
        }
        q
    }
}

impl Tunable for Parking {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        self.sim.visit(v);
        let c = &mut self.car;
        v.begin_group("car");
        v.real(
            ParamMeta::positive("wheelbase", "m", 0.0, 20.0, "wheelbase l (the car length parked by)"),
            &mut c.wheelbase,
        );
        v.real(ParamMeta::new("goal.0", "m", -50.0, 50.0, "goal x").labelled("goal x"), &mut c.goal[0]);
        v.real(ParamMeta::new("goal.1", "m", -50.0, 50.0, "goal y (sideways)").labelled("goal y"), &mut c.goal[1]);
        v.real(ParamMeta::new("goal.2", "rad", -1.4, 1.4, "goal heading θ").labelled("goal θ"), &mut c.goal[2]);
        v.real(
            ParamMeta::positive("max_steer", "rad", 0.0, 1.5, "steering-angle limit drawn on the φ plot"),
            &mut c.max_steer,
        );
        v.end_group();
        // The methods, one car each (at least one stays on).
        let mut on = Method::ALL.map(|m| self.methods.contains(&m));
        v.begin_group("methods");
        for (m, flag) in Method::ALL.iter().zip(on.iter_mut()) {
            let name = format!("methods.{}", m.as_str());
            v.flag(ParamMeta::new(&name, "", 0.0, 1.0, "steer one car with this method").labelled(m.as_str()), flag);
        }
        v.end_group();
        if on.iter().any(|b| *b) {
            self.methods = Method::ALL.iter().zip(on).filter(|(_, b)| *b).map(|(m, _)| *m).collect();
        }
        v.begin_group("open_loop");
        self.open_loop.visit(v);
        v.end_group();
    }
}

impl Scenario for Parking {
    fn kind(&self) -> &'static str {
        Self::KIND
    }

    fn title(&self) -> String {
        self.title.clone().unwrap_or_else(|| "Parallel parking with open-loop steering (section 3.1)".into())
    }

    fn params(&mut self) -> &mut dyn Tunable {
        self
    }

    fn validate(&self) -> Result<(), SimError> {
        let steps = check_sim(&self.sim)?;
        self.chained_ends()?;
        // Every method's states and inputs on one time grid.
        let columns = 1 + (STATES.len() + INPUTS.len()) * self.methods.len();
        crate::sim::budget::check_recording("sim.dt", steps as f64 + 1.0, columns, self.sim.dt)
    }

    fn simulate_validated(&mut self) -> Result<(), SimError> {
        let l = self.car.wheelbase;
        let (z0, zf) = self.chained_ends()?;
        let steps = self.sim.steps();
        let dt = self.sim.dt;

        let n_m = self.methods.len();
        let mut states: Vec<Vec<f64>> = Vec::with_capacity(4 * n_m);
        let mut inputs: Vec<Vec<f64>> = Vec::with_capacity(2 * n_m);
        let mut outcomes = Vec::new();
        for &method in &self.methods {
            let plan = plan_auto(method, &z0, &zf, &self.open_loop)?;
            let (chained, chained_inputs) = simulate_plan_samples(&plan, &z0, dt)?;
            let samples = chained.len() / 4;
            let mut cols: [Vec<f64>; 6] = std::array::from_fn(|_| Vec::with_capacity(steps + 1));
            let mut max_steer: f64 = 0.0;
            for k in 0..=steps {
                let t = k as f64 * dt;
                // After the plan ends the car rests at its last state.
                let j = k.min(samples - 1);
                let z = [chained[4 * j], chained[4 * j + 1], chained[4 * j + 2], chained[4 * j + 3]];
                let u = if j == k && t < plan.duration() {
                    [chained_inputs[2 * j], chained_inputs[2 * j + 1]]
                } else {
                    [0.0, 0.0]
                };
                let (q, v) = car_and_inputs_from_chained(z, u, l).map_err(|e| {
                    SimError::NoSolution(format!(
                        "the {} plan passes the car's singular set at t = {t:.3} s: {e}",
                        method.as_str()
                    ))
                })?;
                for (c, val) in cols.iter_mut().zip(q.iter().chain(&v)) {
                    c.push(*val);
                }
                max_steer = max_steer.max(q[3].abs());
            }
            let q_end: Vec<f64> = cols[..4].iter().map(|c| c[steps]).collect();
            let final_error = q_end.iter().zip(&self.car.goal).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt();
            outcomes.push(CarOutcome { method, plan, final_error, max_steer });
            let [c0, c1, c2, c3, c4, c5] = cols;
            states.extend([c0, c1, c2, c3]);
            inputs.extend([c4, c5]);
        }
        // Columns: every method's states, then every method's inputs (CSV order).
        let mut columns = Vec::with_capacity(6 * n_m);
        let mut states = states.into_iter();
        let mut inputs = inputs.into_iter();
        for m in &self.methods {
            for s in STATES {
                columns.push(Signal::new(format!("{}.{s}", m.as_str()), "state", states.next().unwrap_or_default()));
            }
        }
        for m in &self.methods {
            for s in INPUTS {
                columns.push(Signal::new(format!("{}.{s}", m.as_str()), "input", inputs.next().unwrap_or_default()));
            }
        }
        let t: Vec<f64> = (0..=steps).map(|k| k as f64 * dt).collect();
        let run = Run::from_signals(t, columns).into_finite()?;
        self.run = run;
        self.chained = outcomes
            .iter()
            .map(|o| crate::sim::scenario::parking_views::ChainedCurves::of(&o.plan, self.sim.duration))
            .collect();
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
        out.clear();
        let l = self.car.wheelbase;
        let n = self.methods.len().max(1);
        let lo_y = self.lane(n - 1) - l;
        let hi_y = self.car.goal[1].max(self.car.start[1]) + l;
        let cx = (self.car.start[0] + self.car.goal[0]) / 2.0;
        let half = ((hi_y - lo_y) / 2.0 + 2.0 * l).max(4.0 * l);
        out.surfaces.push(Surface::Ground { center: [cx, (lo_y + hi_y) / 2.0], half_extent: half, spacing: 1.0 });
        for (i, &m) in self.methods.iter().enumerate() {
            let off = DVec3::new(0.0, self.lane(i), 0.0);
            let color = palette::vehicle(i);
            // Start and goal as parking-bay outlines on the ground (the footprint of the car body).
            for (q, c, w) in [(self.car.start, palette::GREY, 1.5), (self.car.goal, palette::RED, 2.5)] {
                out.lines.push(Polyline { points: footprint(q, l, off), color: c, width: w, dashed: false });
            }
            if i == 0 {
                // A legend for the outlines, beside the first car's.
                let beside = DVec3::new(0.0, -0.55 * l, 0.0);
                for (q, text, c) in [(self.car.start, "start", palette::GREY), (self.car.goal, "goal", palette::RED)] {
                    let at = DVec3::new(q[0] + 0.5 * l, q[1], 0.0) + off + beside;
                    out.labels.push(Label { p_in_world: at, text: text.into(), color: c });
                }
            }
            if self.run.is_empty() {
                continue;
            }
            let (xn, yn) = (format!("{}.x", m.as_str()), format!("{}.y", m.as_str()));
            let end = self.run.index_at(t) + 1;
            let trail = xy_path(&self.run, &xn, &yn, end, 0.02, off);
            let plan = xy_path(&self.run, &xn, &yn, self.run.len(), 0.01, off);
            out.lines.push(Polyline {
                points: plan,
                color: [color[0], color[1], color[2], 0.45],
                width: 1.5,
                dashed: true,
            });
            out.lines.push(Polyline { points: trail, color, width: 2.5, dashed: false });
            let q = self.state_at(m, t);
            out.glyphs.push(Glyph {
                kind: GlyphKind::Car { wheelbase: l, steer: q[3] },
                p_in_world: DVec3::new(q[0], q[1], 0.0) + off,
                world_from_body: yaw(q[2]),
                color,
            });
            out.labels.push(Label {
                p_in_world: DVec3::new(self.car.start[0] - 1.5 * l, self.car.start[1], 0.0) + off,
                text: m.as_str().replace('_', " "),
                color: palette::BLACK,
            });
        }
        out.focus = Some(DVec3::new(cx, (lo_y + hi_y) / 2.0, 0.0));
    }

    fn plots(&self) -> Vec<PlotSpec> {
        crate::sim::scenario::parking_views::plots(self)
    }

    fn explanation(&self) -> Option<crate::sim::scenario::Explanation> {
        Some(crate::sim::scenario::explain::parking::explain(self))
    }

    /// Where any method's stage begins or ends.
    fn stage_times(&self) -> Vec<f64> {
        let mut t: Vec<f64> =
            self.outcomes.iter().flat_map(|o| o.plan.stage_info()).flat_map(|s| [s.start, s.end]).collect();
        t.sort_by(f64::total_cmp);
        t.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
        t
    }

    fn quantities(&self) -> Vec<Quantity> {
        let mut q = vec![Quantity::new("goal", fmt_vec(&self.car.goal))];
        for o in &self.outcomes {
            q.push(Quantity::new(
                format!("{}: plan duration", o.method.as_str()),
                format!("{:.3} s", o.plan.duration()),
            ));
            q.push(Quantity::new(format!("{}: final error", o.method.as_str()), format!("{:.2e}", o.final_error)));
            let over = if o.max_steer > self.car.max_steer { " (over the limit)" } else { "" };
            q.push(Quantity::new(format!("{}: max |φ|", o.method.as_str()), format!("{:.3} rad{over}", o.max_steer)));
        }
        q
    }

    fn final_state(&self) -> Vec<f64> {
        self.methods.iter().flat_map(|&m| self.state_at(m, self.sim.duration)).collect()
    }

    fn results(&self) -> crate::sim::scenario::Results {
        crate::sim::scenario::Results::Parking(self.typed_results())
    }
}

/// The closed outline of a car's footprint at pose `q` (a parking bay), shifted by `off`.
pub(crate) fn footprint(q: [f64; 4], l: f64, off: DVec3) -> Vec<DVec3> {
    let (c, s) = (q[2].cos(), q[2].sin());
    [(-0.4, -0.36), (1.42, -0.36), (1.42, 0.36), (-0.4, 0.36), (-0.4, -0.36)]
        .iter()
        .map(|&(bx, by)| {
            let (bx, by) = (bx * l, by * l);
            DVec3::new(q[0] + c * bx - s * by, q[1] + s * bx + c * by, 0.015) + off
        })
        .collect()
}
