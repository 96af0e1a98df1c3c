//! The unicycle on physics (`unicycle_physics`): chapter 4's smooth stabiliser (4.2.1) + (4.2.8)
//! as a feedback on the measured pose of a differential-drive robot on rapier, one lane per
//! friction coefficient, each beside its kinematic ghost (1.2.1) driven with the same (v, ω).

use glam::DVec3;
use serde::Serialize;
use std::collections::BTreeMap;

use super::car::{drag_slope, slope_handle, Lane, SLOPE_HANDLE};
use super::draw::{self as pd, Frame};
use super::unicycle_lane::{simulate_unicycle_lane, UnicycleLaneRun, UnicycleLaneSetup, UnicycleLaneSim};
use crate::sim::budget;
use crate::sim::control::chained::smooth::SmoothParams;
use crate::sim::draw::{palette, DrawList, Glyph, GlyphKind, Label, Polyline};
use crate::sim::model::unicycle::chained_from_unicycle;
use crate::sim::params::{ParamMeta, ParamVisitor, Tunable};
use crate::sim::physics::diff_drive::DiffDriveBody;
use crate::sim::physics::ground::{Ground, GRAVITY};
use crate::sim::physics::measures::{planar_distance, pose_error};
use crate::sim::physics::world::SUBSTEPS;
use crate::sim::run::{Run, Signal};
use crate::sim::scenario::physics::car_lane::SETTLE_TIME;
use crate::sim::scenario::{check_sim, Handle, PlotSpec, Progress, Quantity, Results, Scenario, SimSettings};
use crate::sim::SimError;

/// What `run --json` reports, per lane by its label.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UnicyclePhysicsResults {
    /// Always `"smooth"` (chapter 4).
    pub controller: String,
    /// μ per lane.
    pub mu: BTreeMap<String, f64>,
    /// ‖q(T)‖ of the physical robot (the law parks at the origin).
    pub final_error: BTreeMap<String, f64>,
    /// ‖q(T)‖ of its kinematic ghost (the same (v, ω) on (1.2.1)).
    pub final_error_kinematic: BTreeMap<String, f64>,
    /// Largest distance in the plane between the robot and its ghost, m.
    pub max_model_error: BTreeMap<String, f64>,
    /// The ghost's path length, m.
    pub path_length: BTreeMap<String, f64>,
    /// Largest sustained |lateral velocity| of the axle (0.1 s running mean), m/s.
    pub max_lateral_slip: BTreeMap<String, f64>,
    /// Times a wheel left the ground.
    pub contacts_lost: BTreeMap<String, usize>,
    /// The physical robot's q(T).
    pub final_states: BTreeMap<String, [f64; 3]>,
}

/// The scenario.
#[derive(Debug)]
pub struct UnicyclePhysics {
    /// Step (the physics step) and horizon.
    pub sim: SimSettings,
    /// Start pose (x, y, θ); the goal is the origin.
    pub start: [f64; 3],
    /// The robot.
    pub robot: DiffDriveBody,
    /// The ground: base μ (lanes override it), slope, patches.
    pub ground: Ground,
    /// The lanes, side by side.
    pub lanes: Vec<Lane>,
    /// The chapter-4 law.
    pub controller: SmoothParams,
    title: Option<String>,
    runs: Vec<UnicycleLaneRun>,
    run: Run,
    /// The lanes still being simulated while a run streams in; empty otherwise.
    streams: super::Streams<UnicycleLaneSim>,
}

const STATES: [&str; 3] = ["x", "y", "theta"];

/// The run's columns per lane ([`UnicyclePhysics::build_run`]).
const RUN_COLUMNS: usize = 3 + 2 + 1 + 3 + 1 + 1;

/// Largest |x|, |y| of the start, m (the ground box is 2 km across).
const MAX_POSITION: f64 = 500.0;

impl UnicyclePhysics {
    /// The family name scene files give in `scenario`.
    pub const KIND: &'static str = "unicycle_physics";

    /// A scenario (not yet simulated).
    pub fn new(
        sim: SimSettings,
        start: [f64; 3],
        robot: DiffDriveBody,
        ground: Ground,
        lanes: Vec<Lane>,
        controller: SmoothParams,
        title: Option<String>,
    ) -> Self {
        UnicyclePhysics {
            sim,
            start,
            robot,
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
    pub fn lane_runs(&self) -> &[UnicycleLaneRun] {
        &self.runs
    }

    fn lane_ground(&self, lane: &Lane) -> Ground {
        Ground { mu: lane.mu, ..self.ground.clone() }
    }

    /// Lateral offset of lane `i` in the ground frame.
    fn lane_offset(&self, i: usize) -> DVec3 {
        let span = 2.0 * self.start[1].abs().max(0.3) + 2.0 * self.robot.caster_offset;
        DVec3::new(0.0, -(i as f64) * (span + 0.8), 0.0)
    }

    fn slip_window(&self) -> usize {
        ((0.1 / self.sim.dt).round() as usize).max(1)
    }

    /// The run's results (after `simulate`).
    pub fn typed_results(&self) -> UnicyclePhysicsResults {
        let mut r = UnicyclePhysicsResults {
            controller: "smooth".into(),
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
            r.mu.insert(name.clone(), lane.mu);
            r.final_error.insert(name.clone(), pose_error(q, &[0.0; 3]));
            r.final_error_kinematic.insert(name.clone(), pose_error(g, &[0.0; 3]));
            r.max_model_error.insert(name.clone(), run.max_model_error());
            r.path_length.insert(name.clone(), run.ghost_path_length());
            r.max_lateral_slip.insert(name.clone(), run.max_slip(self.slip_window()));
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
        let each = |f: &dyn Fn(&UnicycleLaneRun) -> Vec<f64>, name: &str, group: &str, cols: &mut Vec<Signal>| {
            for (lane, run) in self.lanes.iter().zip(&self.runs) {
                cols.push(Signal::new(format!("{}.{name}", lane.label), group, f(run)));
            }
        };
        for (k, s) in STATES.iter().enumerate() {
            each(&|r| r.q.iter().map(|q| q[k]).collect(), s, "state", &mut cols);
        }
        each(&|r| r.v.iter().map(|v| v[0]).collect(), "v", "input", &mut cols);
        each(&|r| r.v.iter().map(|v| v[1]).collect(), "omega", "input", &mut cols);
        each(&|r| r.slip.clone(), "slip", "slip", &mut cols);
        for (k, s) in STATES.iter().enumerate() {
            each(&|r| r.ghost.iter().map(|q| q[k]).collect(), &format!("ghost_{s}"), "ghost", &mut cols);
        }
        each(
            &|r| r.q.iter().zip(&r.ghost).map(|(a, b)| planar_distance(a, b)).collect(),
            "model_error",
            "ghost",
            &mut cols,
        );
        each(&|r| r.norm.clone(), "norm", "norm", &mut cols);
        Run::from_signals(t, cols).into_finite()
    }
}

impl UnicyclePhysics {
    /// Every lane's setup.
    fn setups(&self) -> Vec<UnicycleLaneSetup> {
        self.lanes
            .iter()
            .map(|lane| UnicycleLaneSetup {
                body: self.robot.clone(),
                ground: self.lane_ground(lane),
                start: self.start,
                controller: self.controller.clone(),
                dt: self.sim.dt,
                steps: self.sim.steps(),
            })
            .collect()
    }
}

impl super::LaneScenario for UnicyclePhysics {
    type Lane = UnicycleLaneSim;
    fn lane_setups(&self) -> Vec<UnicycleLaneSetup> {
        self.setups()
    }
    fn lane_state(&mut self) -> super::LaneState<'_, UnicycleLaneSim> {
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

impl Tunable for UnicyclePhysics {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        self.sim.visit(v);
        let names = [("start.0", "m", "start x"), ("start.1", "m", "start y"), ("start.2", "rad", "start θ")];
        for (i, (name, unit, label)) in names.into_iter().enumerate() {
            let lim = if i == 2 { 1.5 } else { 50.0 };
            v.real(ParamMeta::new(name, unit, -lim, lim, label).labelled(label), &mut self.start[i]);
        }
        v.begin_group("controller");
        self.controller.visit(v);
        v.end_group();
        super::visit_lane_mus(&mut self.lanes, "Coulomb friction μ of this lane's ground", v);
        v.begin_group("robot");
        self.robot.visit(v);
        v.end_group();
        v.begin_group("ground");
        self.ground.visit(v);
        v.end_group();
    }
}

impl Scenario for UnicyclePhysics {
    fn explanation(&self) -> Option<crate::sim::scenario::Explanation> {
        Some(crate::sim::scenario::explain::physics::unicycle(self))
    }

    fn kind(&self) -> &'static str {
        Self::KIND
    }

    fn title(&self) -> String {
        self.title.clone().unwrap_or_else(|| "The unicycle on rigid-body physics".into())
    }

    fn params(&mut self) -> &mut dyn Tunable {
        self
    }

    fn validate(&self) -> Result<(), SimError> {
        let steps = check_sim(&self.sim)?;
        self.robot.check("robot")?;
        self.ground.check("ground")?;
        self.controller.validate()?;
        let q2 = &self.controller.q2;
        if !(q2.len() == 1 || q2.len() == 2) {
            return Err(SimError::invalid(
                "controller.q2",
                "one entry (q·I) or n − 1 = 2 diagonal entries",
                format!("{} entries", q2.len()),
            ));
        }
        if self.lanes.is_empty() {
            return Err(SimError::invalid("lanes", "at least one lane", "none"));
        }
        for (i, lane) in self.lanes.iter().enumerate() {
            if self.lanes[..i].iter().any(|o| o.label == lane.label) || lane.label.is_empty() {
                return Err(SimError::invalid(
                    &format!("lanes.{i}.label"),
                    "a label of its own",
                    format!("\"{}\"", lane.label),
                ));
            }
        }
        for (i, bound) in [(0, MAX_POSITION), (1, MAX_POSITION), (2, 1.5)] {
            if !(self.start[i].is_finite() && self.start[i].abs() <= bound) {
                return Err(SimError::invalid(
                    &format!("start.{i}"),
                    &format!("a number in [-{bound}, {bound}]"),
                    self.start[i],
                ));
            }
        }
        chained_from_unicycle(self.start).map_err(|e| SimError::invalid("start", "a pose off θ = ±π/2", e))?;
        let settle = (SETTLE_TIME / self.sim.dt).round() as u64;
        let substeps = (steps + settle) as f64 * SUBSTEPS as f64 * self.lanes.len() as f64;
        if substeps > budget::MAX_STEPS as f64 {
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
        let columns = 1 + self.lanes.len() * (RUN_COLUMNS + UnicycleLaneRun::VALUES_PER_SAMPLE);
        budget::check_recording("sim.dt", steps as f64 + 1.0, columns, self.sim.dt)
    }

    fn simulate_validated(&mut self) -> Result<(), SimError> {
        self.streams.clear();
        let runs = super::simulate_lanes(&self.lanes, &self.setups(), simulate_unicycle_lane)?;
        self.runs = runs;
        self.run = self.build_run()?;
        Ok(())
    }

    /// Each lane's world set up and its first `first` seconds simulated, shown at once;
    /// [`Scenario::stream`] goes on.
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
        let k = self.run.index_at(t);
        let n = self.lanes.len().max(1);
        let b = &self.robot;
        let mut lo = DVec3::new(self.start[0].min(0.0), self.start[1].min(0.0), 0.0);
        let mut hi = DVec3::new(self.start[0].max(0.0), self.start[1].max(0.0), 0.0);
        for run in &self.runs {
            for q in run.q.iter().chain(&run.ghost).step_by(20) {
                lo = lo.min(DVec3::new(q[0], q[1], 0.0));
                hi = hi.max(DVec3::new(q[0], q[1], 0.0));
            }
        }
        let margin = 0.6 + b.caster_offset;
        let last = self.lane_offset(n - 1);
        let x = [lo.x - margin, hi.x + margin];
        let y = [lo.y + last.y - margin, hi.y + margin];
        let base = Frame::new(&self.ground, DVec3::ZERO);
        pd::ground(out, &Ground { patches: Vec::new(), ..self.ground.clone() }, &base, x, y, 0.5);
        let up = base.rotation * DVec3::Z;
        let force_scale = 0.4 / ((b.mass + 2.0 * b.wheel_mass) * GRAVITY); // the robot's weight: 0.4 m
        let glyph =
            GlyphKind::DiffDrive { separation: b.wheel_separation, radius: b.wheel_radius, caster: b.caster_offset };
        for (i, lane) in self.lanes.iter().enumerate() {
            let frame = Frame::new(&self.ground, self.lane_offset(i));
            let color = palette::vehicle(i);
            pd::patches(out, &self.lane_ground(lane), &frame);
            // The goal: the origin, heading along x.
            pd::arrow(
                out,
                frame.at(0.0, 0.0, 0.01),
                frame.rotation * DVec3::new(0.4, 0.0, 0.0),
                up,
                palette::RED,
                2.5,
                0.12,
            );
            pd::circle(out, frame.at(0.0, 0.0, 0.01), up, 0.08, palette::RED, 2.0);
            out.labels.push(Label {
                p_in_world: frame.at(self.start[0], self.start[1] + 0.5, 0.3),
                text: format!("{} (μ = {})", lane.label, lane.mu),
                color: palette::BLACK,
            });
            let Some(run) = self.runs.get(i) else { continue };
            if run.q.is_empty() {
                continue;
            }
            let k = k.min(run.q.len() - 1);
            let stride = (run.q.len() / 1500).max(1);
            let path = |qs: &[[f64; 3]], end: usize, z: f64| -> Vec<DVec3> {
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
            for w in 0..2 {
                let pts: Vec<[f64; 3]> = run.wheels.iter().map(|p| p[w]).collect();
                pd::track(out, &frame, &pts, k + 1, stride);
            }
            out.lines.push(Polyline { points: path(&run.q, k + 1, 0.03), color, width: 2.5, dashed: false });
            let g = run.ghost[k];
            out.glyphs.push(Glyph {
                kind: glyph,
                p_in_world: frame.at(g[0], g[1], 0.0),
                world_from_body: frame.rotation * glam::DQuat::from_rotation_z(g[2]),
                color: [0.55, 0.55, 0.6, 0.35],
            });
            let q = run.q[k];
            out.glyphs.push(Glyph {
                kind: glyph,
                p_in_world: frame.at(q[0], q[1], 0.0),
                world_from_body: frame.rotation * run.rotation[k],
                color,
            });
            // The axle's lateral velocity (magenta, 1 m per 0.1 m/s) and the ground's horizontal
            // force on the wheels inside their friction circle μN.
            let (st, ct) = q[2].sin_cos();
            let left = DVec3::new(-st, ct, 0.0);
            let fwd = DVec3::new(ct, st, 0.0);
            let p = frame.at(q[0], q[1], 0.05);
            pd::arrow(out, p, frame.rotation * (10.0 * run.slip[k] * left), up, [0.85, 0.1, 0.75, 1.0], 3.0, 0.15);
            let f = run.axle[k];
            let mu = self.lane_ground(lane).mu_at(q[0], q[1]);
            let cone = if f.cone_use >= 0.98 { palette::RED } else { [0.1, 0.55, 0.25, 0.9] };
            pd::circle(out, p, up, mu * f.normal * force_scale, cone, 1.5);
            let fv = (f.longitudinal * fwd + f.lateral * left) * force_scale;
            pd::arrow(out, p, frame.rotation * fv, up, [0.1, 0.55, 0.25, 1.0], 2.5, 0.12);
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
            plot("‖x‖ of the chained state (4.1.1)", "‖x‖", "norm"),
            plot("Model error: robot to its kinematic ghost", "distance (m)", "model_error"),
            plot("Lateral slip of the axle (residual of (1.2.1))", "m/s", "slip"),
            plot("Speed v", "v (m/s)", "v"),
            plot("Turn rate ω", "ω (rad/s)", "omega"),
        ]
    }

    fn quantities(&self) -> Vec<Quantity> {
        let r = self.typed_results();
        let mut q = Vec::new();
        for lane in &self.lanes {
            let n = &lane.label;
            let get = |m: &BTreeMap<String, f64>| m.get(n).copied().unwrap_or(f64::NAN);
            q.push(Quantity::new(
                format!("{n}: final error (physical / kinematic)"),
                format!("{:.4} / {:.4}", get(&r.final_error), get(&r.final_error_kinematic)),
            ));
            q.push(Quantity::new(
                format!("{n}: max model error"),
                format!("{:.4} m of {:.2} m path", get(&r.max_model_error), get(&r.path_length)),
            ));
            q.push(Quantity::new(format!("{n}: max lateral slip"), format!("{:.4} m/s", get(&r.max_lateral_slip))));
        }
        q
    }

    fn final_state(&self) -> Vec<f64> {
        self.runs.iter().filter_map(|r| r.q.last()).flat_map(|q| q.iter().copied()).collect()
    }

    fn results(&self) -> Results {
        Results::UnicyclePhysics(self.typed_results())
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
            id: START_HANDLE,
            label: "start (x, y)".into(),
            position: base.at(self.start[0], self.start[1], 0.0),
        });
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
        if !p.is_finite() {
            return false;
        }
        if id == SLOPE_HANDLE {
            let centre = self.slope_centre();
            return drag_slope(&mut self.ground, centre, p);
        }
        if id == START_HANDLE {
            self.start[0] = p.x.clamp(-50.0, 50.0);
            self.start[1] = p.y.clamp(-50.0, 50.0);
            return true;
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

/// The id of the start handle.
pub const START_HANDLE: usize = 1001;

impl UnicyclePhysics {
    fn slope_centre(&self) -> DVec3 {
        DVec3::new(self.start[0].min(0.0) - 1.5, 0.5 * self.start[1], 0.0)
    }
}
