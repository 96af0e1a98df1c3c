//! The car on physics (`car_physics`): section 3.1's open-loop parking or chapter 5's saturated
//! parking, driven on rapier rigid bodies, one lane per friction coefficient, side by side, each
//! with its kinematic ghost.

use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

use super::car_lane::{simulate_lane, CarController, LaneRun, LaneSetup, LaneSim, SETTLE_TIME};
use super::draw::{self as pd, Frame};
use crate::sim::control::chained::saturated::SaturatedParams;
use crate::sim::control::open_loop::plan_auto;
use crate::sim::control::open_loop::{Method, OpenLoopParams};
use crate::sim::draw::{palette, DrawList, Glyph, GlyphKind, Label, Polyline};
use crate::sim::model::car::chained_from_car;
use crate::sim::params::{ParamMeta, ParamVisitor, Tunable};
use crate::sim::physics::car::CarBody;
use crate::sim::physics::ground::{Ground, GRAVITY};
use crate::sim::physics::measures::{planar_distance, pose_error};
use crate::sim::physics::world::SUBSTEPS;
use crate::sim::run::{Run, Signal};
use crate::sim::scenario::parking::{footprint, CarTask};
use crate::sim::scenario::{check_sim, Handle, PlotSpec, Progress, Quantity, Results, Scenario, SimSettings};
use crate::sim::SimError;

/// One lane: a copy of the car on ground of friction `mu` (`[[lanes]]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Lane {
    /// Name in signals, JSON and the view (`dry`).
    pub label: String,
    /// The ground's Coulomb friction μ in this lane (the patches keep their own).
    pub mu: f64,
}

/// What `run --json` reports, per lane by its label.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CarPhysicsResults {
    /// `"open_loop"` (with `method`) or `"saturated"`.
    pub controller: String,
    /// The open-loop method (`sinusoids`), absent for the saturated law.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub method: Option<String>,
    /// The time scaling of the open-loop plan.
    pub speed_scale: f64,
    /// The goal pose (x, y, θ, φ).
    pub goal: [f64; 4],
    /// μ per lane.
    pub mu: BTreeMap<String, f64>,
    /// ‖q(T) − q_goal‖ of the physical car.
    pub final_error: BTreeMap<String, f64>,
    /// ‖q(T) − q_goal‖ of its kinematic ghost (the same inputs on (1.2.2)).
    pub final_error_kinematic: BTreeMap<String, f64>,
    /// Largest distance in the plane between the car and its ghost, m.
    pub max_model_error: BTreeMap<String, f64>,
    /// The ghost's path length, m (the model error's yardstick).
    pub path_length: BTreeMap<String, f64>,
    /// Largest sustained |lateral velocity| per axle (0.1 s running mean), m/s.
    pub max_lateral_slip: BTreeMap<String, AxleSlip>,
    /// Times a wheel left the ground.
    pub contacts_lost: BTreeMap<String, usize>,
    /// The physical car's q(T).
    pub final_states: BTreeMap<String, [f64; 4]>,
}

/// A value per axle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AxleSlip {
    /// Rear axle.
    pub rear: f64,
    /// Front axle.
    pub front: f64,
}

/// The scenario.
#[derive(Debug)]
pub struct CarPhysics {
    /// Step (the physics step) and horizon.
    pub sim: SimSettings,
    /// Wheelbase, start and goal (for the saturated law the goal is the origin).
    pub car: CarTask,
    /// The physical car.
    pub body: CarBody,
    /// The ground: base μ (lanes override it), slope, patches.
    pub ground: Ground,
    /// The lanes, side by side.
    pub lanes: Vec<Lane>,
    /// The controller.
    pub controller: CarController,
    title: Option<String>,
    runs: Vec<LaneRun>,
    run: Run,
    /// The lanes still being simulated, one per lane, while a run streams in
    /// ([`Scenario::begin_streaming`]); empty otherwise.
    streams: super::Streams<LaneSim>,
}

const STATES: [&str; 4] = ["x", "y", "theta", "phi"];

/// The run's columns per lane ([`CarPhysics::build_run`]).
const RUN_COLUMNS: usize = 19;

/// Largest |x|, |y| of the start and the goal, m: the ground box is 2 km across.
const MAX_POSITION: f64 = 500.0;

/// `error` with its field's leading `from.` renamed `to.` (a core check names its own table).
fn rename_group(error: SimError, from: &str, to: &str) -> SimError {
    match error {
        SimError::InvalidParameter { name, expected, got } => {
            SimError::InvalidParameter { name: name.replacen(from, to, 1), expected, got }
        }
        other => other,
    }
}

impl CarPhysics {
    /// The family name scene files give in `scenario`.
    pub const KIND: &'static str = "car_physics";

    /// A scenario (not yet simulated). For the saturated law the goal is set to the origin.
    pub fn new(
        sim: SimSettings,
        mut car: CarTask,
        body: CarBody,
        ground: Ground,
        lanes: Vec<Lane>,
        controller: CarController,
        title: Option<String>,
    ) -> Self {
        if matches!(controller, CarController::Saturated(_)) {
            car.goal = [0.0; 4];
        }
        CarPhysics {
            sim,
            car,
            body,
            ground,
            lanes,
            controller,
            title,
            runs: Vec::new(),
            run: Run::default(),
            streams: super::Streams::default(),
        }
    }

    /// Each lane's samples (after [`Scenario::simulate`]).
    pub fn lane_runs(&self) -> &[LaneRun] {
        &self.runs
    }

    fn lane_ground(&self, lane: &Lane) -> Ground {
        Ground { mu: lane.mu, ..self.ground.clone() }
    }

    /// Lateral offset of lane `i` in the ground frame.
    fn lane_offset(&self, i: usize) -> DVec3 {
        let span = (self.car.goal[1] - self.car.start[1]).abs();
        DVec3::new(0.0, -(i as f64) * (span + 2.5 * self.car.wheelbase + 3.0), 0.0)
    }

    /// Samples in 0.1 s, the window of the sustained slip ([`LaneRun::max_slip`]).
    fn slip_window(&self) -> usize {
        ((0.1 / self.sim.dt).round() as usize).max(1)
    }

    fn speed_scale(&self) -> f64 {
        match &self.controller {
            CarController::OpenLoop { speed_scale, .. } => *speed_scale,
            CarController::Saturated(_) => 1.0,
        }
    }

    /// Everything [`Scenario::validate`] checks beyond the declared ranges (see there).
    fn check(&self) -> Result<(), SimError> {
        let steps = check_sim(&self.sim)?;
        let l = self.car.wheelbase;
        if !(l.is_finite() && l > 0.0) {
            return Err(SimError::invalid("car.wheelbase", "a wheelbase l > 0 (m)", l));
        }
        self.body.check("car_body", l)?;
        self.ground.check("ground")?;
        if self.lanes.is_empty() {
            return Err(SimError::invalid("lanes", "at least one lane", "none"));
        }
        for (i, lane) in self.lanes.iter().enumerate() {
            if !(lane.mu.is_finite() && (0.0..=2.0).contains(&lane.mu)) {
                return Err(SimError::invalid(&format!("lanes.{i}.mu"), "a number in [0, 2]", lane.mu));
            }
            if self.lanes[..i].iter().any(|o| o.label == lane.label) || lane.label.is_empty() {
                return Err(SimError::invalid(
                    &format!("lanes.{i}.label"),
                    "a label of its own",
                    format!("\"{}\"", lane.label),
                ));
            }
        }
        self.check_poses()?;
        match &self.controller {
            CarController::Saturated(p) => p.check(4).map_err(|e| rename_group(e, "controller", "saturated"))?,
            CarController::OpenLoop { method, params, speed_scale } => {
                // The plan is sampled at plan time s·dt per physics step: a tiny speed scale
                // would sample it finely beyond any budget.
                let (z0, zf) = self.chained_ends()?;
                let plan = plan_auto(*method, &z0, &zf, params)?;
                let samples = plan.duration() / (speed_scale * self.sim.dt);
                if !(samples.is_finite() && samples < crate::sim::budget::MAX_STEPS as f64) {
                    return Err(SimError::invalid(
                        "speed_scale",
                        &format!(
                            "a speed scale at which the {:.1} s plan takes at most 10^7 physics steps",
                            plan.duration()
                        ),
                        speed_scale,
                    ));
                }
            }
        }
        // Every lane steps its world (and its settling) in the solver's substeps: the budget
        // counts them all.
        let settle = (SETTLE_TIME / self.sim.dt).round() as u64;
        let substeps = (steps + settle) as f64 * SUBSTEPS as f64 * self.lanes.len() as f64;
        if substeps > crate::sim::budget::MAX_STEPS as f64 {
            return Err(SimError::invalid(
                "sim.duration",
                &format!(
                    "at most 10^7 physics substeps ({} lanes × {SUBSTEPS} substeps × {} steps); a shorter horizon \
                     or a larger step",
                    self.lanes.len(),
                    steps + settle
                ),
                self.sim.duration,
            ));
        }
        // The run's columns beside each lane's own samples ([`LaneRun`]).
        let columns = 1 + self.lanes.len() * (RUN_COLUMNS + LaneRun::VALUES_PER_SAMPLE);
        crate::sim::budget::check_recording("sim.dt", steps as f64 + 1.0, columns, self.sim.dt)
    }

    /// Start and goal on the ground box, finite, steering within its bound, off the chained
    /// form's singular set.
    fn check_poses(&self) -> Result<(), SimError> {
        for (name, q) in [("car.start", self.car.start), ("car.goal", self.car.goal)] {
            for (i, bound) in [(0, MAX_POSITION), (1, MAX_POSITION), (2, 100.0)] {
                if !(q[i].is_finite() && q[i].abs() <= bound) {
                    return Err(SimError::invalid(
                        &format!("{name}.{i}"),
                        &format!("a number in [-{bound}, {bound}]"),
                        q[i],
                    ));
                }
            }
            if !(q[3].is_finite() && q[3].abs() <= self.body.max_steer) {
                return Err(SimError::invalid(
                    &format!("{name}.3"),
                    &format!("a steering angle within ±car_body.max_steer = {}", self.body.max_steer),
                    q[3],
                ));
            }
        }
        self.chained_ends().map(|_| ())
    }

    /// Start and goal in chained coordinates (1.3), an error naming `car.start` or `car.goal` on
    /// the transform's singular set.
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

    /// The run's results (after `simulate`).
    pub fn typed_results(&self) -> CarPhysicsResults {
        let mut r = CarPhysicsResults {
            controller: match self.controller {
                CarController::OpenLoop { .. } => "open_loop".into(),
                CarController::Saturated(_) => "saturated".into(),
            },
            method: match &self.controller {
                CarController::OpenLoop { method, .. } => Some(method.as_str().into()),
                CarController::Saturated(_) => None,
            },
            speed_scale: self.speed_scale(),
            goal: self.car.goal,
            mu: BTreeMap::new(),
            final_error: BTreeMap::new(),
            final_error_kinematic: BTreeMap::new(),
            max_model_error: BTreeMap::new(),
            path_length: BTreeMap::new(),
            max_lateral_slip: BTreeMap::new(),
            contacts_lost: BTreeMap::new(),
            final_states: BTreeMap::new(),
        };
        for (lane, run) in self.lanes.iter().zip(&self.runs) {
            let (Some(q), Some(g)) = (run.q.last(), run.ghost.last()) else { continue };
            let name = lane.label.clone();
            let slip = run.max_slip(self.slip_window());
            r.mu.insert(name.clone(), lane.mu);
            r.final_error.insert(name.clone(), pose_error(q, &self.car.goal));
            r.final_error_kinematic.insert(name.clone(), pose_error(g, &self.car.goal));
            r.max_model_error.insert(name.clone(), run.max_model_error());
            r.path_length.insert(name.clone(), run.ghost_path_length());
            r.max_lateral_slip.insert(name.clone(), AxleSlip { rear: slip[0], front: slip[1] });
            r.contacts_lost.insert(name.clone(), run.contacts_lost);
            r.final_states.insert(name, *q);
        }
        r
    }

    fn build_run(&self) -> Result<Run, SimError> {
        // Every lane has the same samples (all of them once complete; a streaming run's so far).
        let samples = self.runs.iter().map(|r| r.q.len()).min().unwrap_or(0).min(self.sim.steps() + 1);
        let t: Vec<f64> = (0..samples).map(|k| k as f64 * self.sim.dt).collect();
        let mut cols = Vec::new();
        let each = |f: &dyn Fn(&LaneRun) -> Vec<f64>, name: &str, group: &str, cols: &mut Vec<Signal>| {
            for (lane, run) in self.lanes.iter().zip(&self.runs) {
                cols.push(Signal::new(format!("{}.{name}", lane.label), group, f(run)));
            }
        };
        for (k, s) in STATES.iter().enumerate() {
            each(&|r| r.q.iter().map(|q| q[k]).collect(), s, "state", &mut cols);
        }
        each(&|r| r.v.iter().map(|v| v[0]).collect(), "v1", "input", &mut cols);
        each(&|r| r.v.iter().map(|v| v[1]).collect(), "v2", "input", &mut cols);
        each(&|r| r.slip.iter().map(|s| s[0]).collect(), "slip_rear", "slip", &mut cols);
        each(&|r| r.slip.iter().map(|s| s[1]).collect(), "slip_front", "slip", &mut cols);
        each(&|r| r.axles.iter().map(|a| a[0].lateral).collect(), "force_rear_lateral", "force", &mut cols);
        each(&|r| r.axles.iter().map(|a| a[1].lateral).collect(), "force_front_lateral", "force", &mut cols);
        each(&|r| r.axles.iter().map(|a| a[0].normal).collect(), "load_rear", "force", &mut cols);
        each(&|r| r.axles.iter().map(|a| a[1].normal).collect(), "load_front", "force", &mut cols);
        each(&|r| r.axles.iter().map(|a| a[0].cone_use).collect(), "cone_rear", "force", &mut cols);
        each(&|r| r.axles.iter().map(|a| a[1].cone_use).collect(), "cone_front", "force", &mut cols);
        for (k, s) in STATES.iter().enumerate() {
            each(&|r| r.ghost.iter().map(|q| q[k]).collect(), &format!("ghost_{s}"), "ghost", &mut cols);
        }
        each(
            &|r| r.q.iter().zip(&r.ghost).map(|(a, b)| planar_distance(a, b)).collect(),
            "model_error",
            "ghost",
            &mut cols,
        );
        Run::from_signals(t, cols).into_finite()
    }

    /// Every lane's setup.
    fn setups(&self) -> Vec<LaneSetup> {
        self.lanes
            .iter()
            .map(|lane| LaneSetup {
                body: self.body.clone(),
                wheelbase: self.car.wheelbase,
                ground: self.lane_ground(lane),
                start: self.car.start,
                goal: self.car.goal,
                controller: self.controller.clone(),
                dt: self.sim.dt,
                steps: self.sim.steps(),
            })
            .collect()
    }

    /// The sample index at time `t`.
    fn index(&self, t: f64) -> usize {
        self.run.index_at(t)
    }
}

impl super::LaneScenario for CarPhysics {
    type Lane = LaneSim;
    fn lane_setups(&self) -> Vec<LaneSetup> {
        self.setups()
    }
    fn lane_state(&mut self) -> super::LaneState<'_, LaneSim> {
        (&self.lanes, &mut self.streams, &mut self.runs)
    }
    fn horizon(&self) -> (f64, usize, f64) {
        (self.sim.dt, self.sim.steps(), self.sim.duration)
    }
    fn rebuild_run(&mut self) -> Result<usize, SimError> {
        self.run = self.build_run()?;
        Ok(self.run.len())
    }
}

impl Tunable for CarPhysics {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        self.sim.visit(v);
        v.begin_group("car");
        v.real(ParamMeta::positive("wheelbase", "m", 0.0, 20.0, "wheelbase l"), &mut self.car.wheelbase);
        if matches!(self.controller, CarController::OpenLoop { .. }) {
            v.real(
                ParamMeta::new("goal.1", "m", -50.0, 50.0, "goal y (sideways)").labelled("goal y"),
                &mut self.car.goal[1],
            );
        } else {
            v.real(ParamMeta::new("start.0", "m", -50.0, 50.0, "start x").labelled("start x"), &mut self.car.start[0]);
            v.real(ParamMeta::new("start.1", "m", -50.0, 50.0, "start y").labelled("start y"), &mut self.car.start[1]);
        }
        v.end_group();
        match &mut self.controller {
            CarController::OpenLoop { params, speed_scale, .. } => {
                v.real(
                    ParamMeta::positive("speed_scale", "", 0.0, 10.0, "time scaling of the plan: v(t) = s v(s t)")
                        .labelled("speed scale"),
                    speed_scale,
                );
                v.begin_group("open_loop");
                params.visit(v);
                v.end_group();
            }
            CarController::Saturated(p) => {
                v.begin_group("saturated");
                p.visit(v);
                v.end_group();
            }
        }
        super::visit_lane_mus(&mut self.lanes, "Coulomb friction μ of this lane's ground (0.05 ice … 1.2)", v);
        v.begin_group("car_body");
        self.body.visit(v);
        v.end_group();
        v.begin_group("ground");
        self.ground.visit(v);
        v.end_group();
    }
}

impl Scenario for CarPhysics {
    fn explanation(&self) -> Option<crate::sim::scenario::Explanation> {
        Some(crate::sim::scenario::explain::physics::car(self))
    }

    fn kind(&self) -> &'static str {
        Self::KIND
    }

    fn title(&self) -> String {
        self.title.clone().unwrap_or_else(|| "The car on rigid-body physics".into())
    }

    fn params(&mut self) -> &mut dyn Tunable {
        self
    }

    fn validate(&self) -> Result<(), SimError> {
        self.check()
    }

    fn simulate_validated(&mut self) -> Result<(), SimError> {
        self.streams.clear();
        let runs = super::simulate_lanes(&self.lanes, &self.setups(), simulate_lane)?;
        self.runs = runs;
        self.run = self.build_run()?;
        Ok(())
    }

    /// Each lane's world set up and its first `first` seconds simulated (on the machine's
    /// threads), shown at once; [`Scenario::stream`] goes on.
    fn begin_streaming(&mut self, first: f64) -> Result<Progress, SimError> {
        super::begin_lane_stream(self, first)
    }

    fn stream(&mut self, seconds: f64) -> Result<Progress, SimError> {
        super::stream_lanes(self, seconds)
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
        let k = self.index(t);
        let n = self.lanes.len().max(1);
        // The region every lane's path covers (ground frame, lane 0), with a margin.
        let mut lo = DVec3::new(self.car.start[0].min(self.car.goal[0]), self.car.start[1].min(self.car.goal[1]), 0.0);
        let mut hi = DVec3::new(self.car.start[0].max(self.car.goal[0]), self.car.start[1].max(self.car.goal[1]), 0.0);
        for run in &self.runs {
            for q in run.q.iter().chain(&run.ghost).step_by(20) {
                lo = lo.min(DVec3::new(q[0], q[1], 0.0));
                hi = hi.max(DVec3::new(q[0], q[1], 0.0));
            }
        }
        let last = self.lane_offset(n - 1);
        let margin = 1.5 * l;
        let x = [lo.x - margin, hi.x + 2.0 * l];
        let y = [lo.y + last.y - margin, hi.y + margin];
        let base = Frame::new(&self.ground, DVec3::ZERO);
        pd::ground(out, &Ground { patches: Vec::new(), ..self.ground.clone() }, &base, x, y, 1.0);
        let up = base.rotation * DVec3::Z;
        let force_scale = 1.5 / (self.body.mass * GRAVITY / 2.0); // an axle's static load: 1.5 m
        for (i, lane) in self.lanes.iter().enumerate() {
            let frame = Frame::new(&self.ground, self.lane_offset(i));
            let color = palette::vehicle(i);
            pd::patches(out, &self.lane_ground(lane), &frame);
            for (q, c, w) in [(self.car.start, palette::GREY, 1.5), (self.car.goal, palette::RED, 2.5)] {
                let pts = footprint(q, l, DVec3::ZERO).into_iter().map(|p| frame.display(p)).collect();
                out.lines.push(Polyline { points: pts, color: c, width: w, dashed: false });
            }
            out.labels.push(Label {
                p_in_world: frame.at(self.car.start[0] - 1.2 * l, self.car.start[1] - 0.6 * l, 0.3),
                text: format!("{} (μ = {})", lane.label, lane.mu),
                color: palette::BLACK,
            });
            let Some(run) = self.runs.get(i) else { continue };
            if run.q.is_empty() {
                continue;
            }
            let k = k.min(run.q.len() - 1);
            let stride = (run.q.len() / 1500).max(1);
            let path = |qs: &[[f64; 4]], end: usize, z: f64| -> Vec<DVec3> {
                (0..end)
                    .step_by(stride)
                    .chain(std::iter::once(end - 1))
                    .map(|j| frame.at(qs[j][0], qs[j][1], z))
                    .collect()
            };
            out.lines.push(Polyline {
                points: path(&run.ghost, run.ghost.len(), 0.02),
                color: [0.4, 0.4, 0.45, 0.6],
                width: 1.5,
                dashed: true,
            });
            for w in 0..4 {
                let pts: Vec<[f64; 3]> = run.wheels.iter().map(|p| p[w]).collect();
                pd::track(out, &frame, &pts, k + 1, stride);
            }
            out.lines.push(Polyline { points: path(&run.q, k + 1, 0.03), color, width: 2.5, dashed: false });
            let g = run.ghost[k];
            out.glyphs.push(Glyph {
                kind: GlyphKind::Car { wheelbase: l, steer: g[3] },
                p_in_world: frame.at(g[0], g[1], 0.0),
                world_from_body: frame.rotation * glam::DQuat::from_rotation_z(g[2]),
                color: [0.55, 0.55, 0.6, 0.35],
            });
            let q = run.q[k];
            out.glyphs.push(Glyph {
                kind: GlyphKind::Car { wheelbase: l, steer: q[3] },
                p_in_world: frame.at(q[0], q[1], 0.0),
                world_from_body: frame.rotation * run.rotation[k],
                color,
            });
            // Per axle: the lateral velocity (magenta, 1 m per 0.1 m/s) and the ground's
            // horizontal force inside its friction circle μN (1.5 m per half the car's weight).
            let (st, ct) = q[2].sin_cos();
            let left = DVec3::new(-st, ct, 0.0);
            let fwd = DVec3::new(ct, st, 0.0);
            for (a, along) in [0.0, l].into_iter().enumerate() {
                let centre = DVec3::new(q[0], q[1], 0.0) + along * fwd;
                let lift = DVec3::new(0.0, 0.0, 0.05);
                let p = frame.display(centre + lift);
                let slip = run.slip[k][a];
                pd::arrow(out, p, frame.rotation * (10.0 * slip * left), up, [0.85, 0.1, 0.75, 1.0], 3.0, 0.4);
                let f = run.axles[k][a];
                let fv = (f.longitudinal * fwd + f.lateral * left) * force_scale;
                let mu = self.lane_ground(lane).mu_at(centre.x, centre.y);
                let cone = if f.cone_use >= 0.98 { palette::RED } else { [0.1, 0.55, 0.25, 0.9] };
                pd::circle(out, p, up, mu * f.normal * force_scale, cone, 1.5);
                pd::arrow(out, p, frame.rotation * fv, up, [0.1, 0.55, 0.25, 1.0], 2.5, 0.4);
            }
        }
        let c = 0.5 * (DVec3::new(x[0], y[0], 0.0) + DVec3::new(x[1], y[1], 0.0));
        out.focus = Some(base.display(c));
        out.retain_finite();
    }

    fn plots(&self) -> Vec<PlotSpec> {
        let names: Vec<&str> = self.lanes.iter().map(|l| l.label.as_str()).collect();
        let colors: Vec<_> = (0..self.lanes.len()).map(palette::vehicle).collect();
        let plot = |title: &str, y: &str, s: &str| PlotSpec::per_prefix(title, y, &names, s, &colors);
        vec![
            plot("Model error: car to its kinematic ghost", "distance (m)", "model_error"),
            plot("Lateral slip, rear axle (residual of (1.2.2))", "m/s", "slip_rear"),
            plot("Lateral slip, front axle", "m/s", "slip_front"),
            plot("Friction used, front axle |F|/(μN)", "", "cone_front"),
            plot("y (sideways)", "y (m)", "y"),
            plot("Speed v1", "v1 (m/s)", "v1"),
        ]
    }

    fn quantities(&self) -> Vec<Quantity> {
        let r = self.typed_results();
        let mut q = vec![Quantity::new("speed scale", r.speed_scale)];
        for lane in &self.lanes {
            let n = &lane.label;
            let get = |m: &BTreeMap<String, f64>| m.get(n).copied().unwrap_or(f64::NAN);
            q.push(Quantity::new(
                format!("{n}: final error (physical / kinematic)"),
                format!("{:.3} / {:.3}", get(&r.final_error), get(&r.final_error_kinematic)),
            ));
            q.push(Quantity::new(
                format!("{n}: max model error"),
                format!("{:.3} m of {:.1} m path", get(&r.max_model_error), get(&r.path_length)),
            ));
            if let Some(s) = r.max_lateral_slip.get(n) {
                q.push(Quantity::new(
                    format!("{n}: max lateral slip rear / front"),
                    format!("{:.4} / {:.4} m/s", s.rear, s.front),
                ));
            }
            q.push(Quantity::new(format!("{n}: contacts lost"), r.contacts_lost.get(n).copied().unwrap_or(0)));
        }
        q
    }

    fn final_state(&self) -> Vec<f64> {
        self.runs.iter().filter_map(|r| r.q.last()).flat_map(|q| q.iter().copied()).collect()
    }

    fn results(&self) -> Results {
        Results::CarPhysics(self.typed_results())
    }

    fn handles(&self) -> Vec<Handle> {
        let base = Frame::new(&self.ground, DVec3::ZERO);
        let mut h: Vec<Handle> = self
            .ground
            .patches
            .iter()
            .enumerate()
            .map(|(i, p)| Handle {
                id: i,
                label: format!("friction patch {i} (μ = {})", p.mu),
                position: base.at(p.center[0], p.center[1], 0.0),
            })
            .collect();
        h.push(Handle {
            id: SLOPE_HANDLE,
            label: "slope: drag away to tilt, around to turn".into(),
            position: base.display(slope_handle(&self.ground, self.slope_centre())),
        });
        h
    }

    fn drag_handle(&mut self, id: usize, to: DVec3) -> bool {
        let base = Frame::new(&self.ground, DVec3::ZERO);
        let p = base.rotation.inverse() * to;
        if id == SLOPE_HANDLE {
            let centre = self.slope_centre();
            return drag_slope(&mut self.ground, centre, p);
        }
        match self.ground.patches.get_mut(id) {
            Some(patch) => {
                patch.center = [p.x, p.y];
                true
            }
            None => false,
        }
    }
}

impl CarPhysics {
    fn slope_centre(&self) -> DVec3 {
        DVec3::new(self.car.start[0] - 3.0 * self.car.wheelbase, self.car.start[1], 0.0)
    }
}

/// The id of the slope handle (after the patches').
pub const SLOPE_HANDLE: usize = 1000;

/// Where the slope handle sits (ground frame): 3 m plus 20 m per radian of slope from `centre`,
/// towards the downhill direction.
pub fn slope_handle(g: &Ground, centre: DVec3) -> DVec3 {
    centre + (3.0 + 20.0 * g.slope) * g.downhill()
}

/// Moves the slope handle to `p` (ground frame): the direction from `centre` is the downhill
/// azimuth, the distance beyond 3 m sets the slope (20 m per radian, at most 0.6 rad).
pub fn drag_slope(g: &mut Ground, centre: DVec3, p: DVec3) -> bool {
    let d = DVec3::new(p.x - centre.x, p.y - centre.y, 0.0);
    if !(d.length() > 1e-6 && d.is_finite()) {
        return false;
    }
    g.slope_direction = d.y.atan2(d.x);
    g.slope = ((d.length() - 3.0) / 20.0).clamp(0.0, 0.6);
    true
}

impl CarController {
    /// The open-loop controller of `method` at speed scale `s`.
    pub fn open_loop(method: Method, params: OpenLoopParams, speed_scale: f64) -> Self {
        CarController::OpenLoop { method, params, speed_scale }
    }

    /// The saturated law.
    pub fn saturated(p: SaturatedParams) -> Self {
        CarController::Saturated(p)
    }
}
