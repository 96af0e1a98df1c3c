//! Chapter 6: an AUV's real-time collision-free mission among paraboloid seabed hills
//! (`auv_mission`, sections 6.2–6.3).
//!
//! The mission loop is [`crate::sim::mission::auv`]: optimal plan (6.2.13) among the known
//! obstacles, sensing sphere R_s, a replan every T_s only when a newly sensed obstacle makes the
//! current plan collide (Remark 6.3.1). This module turns its parameters (boundaries, obstacles,
//! tuning; the scene file's schema is `scene::families::auv`) into that mission, records
//! the run (`t,x,y,z,phi,theta,psi,v,wx,wy,wz`, then `clearance` and each hill's `s` of (6.1.3)),
//! and draws the water column: z points down (depth), shown through [`WorldFrame::ZDown`].
//!
//! Hills are coloured by what the AUV knows at the frame's time: unknown (sand), sensed (amber),
//! sensed and forcing a replan (red). The current plan is dashed, abandoned plans are faded, the
//! travelled path is solid; the sensing sphere is translucent.

mod columns;
pub mod imperfect;
mod plots;
mod results;
mod values;
mod verify;

pub use results::{
    AuvResults, EventResult, FeasibleResult, FeasibleSummary, PlanResult, SensedResult, TrackingResults,
};

use glam::{DQuat, DVec3};
use serde::Deserialize;

use crate::sim::control::auv_tracking::{FeasibilityParams, TrackingParams, TrackingSample};
use crate::sim::draw::Diagram;
use crate::sim::draw::{palette, DrawList, Environment, Glyph, GlyphKind, Label, Polyline, Rgba, Surface, WorldFrame};
use crate::sim::mission::auv::{
    run_mission, run_mission_with, AuvMission, AuvMissionParams, MissionResult, TrackerFollower,
};
use crate::sim::model::auv_kinematics::{plan_pitch, AuvPose, PitchSign};
use crate::sim::model::nps_auv::{NpsAuv, NpsAuvParams};
use crate::sim::params::{ParamMeta, ParamVisitor, Tunable};
use crate::sim::plan::auv_plane::{decision_plane, KnownObstacles};
use crate::sim::plan::auv_poly::Boundary;
use crate::sim::run::Run;
use crate::sim::scenario::{Action, Handle, PlotSpec, Quantity, Scenario};
use crate::sim::world::{Hill, ObstacleId, Sphere, World};
use crate::sim::SimError;

/// One `[[obstacles]]` entry: `kind = "hill"` (xp, yp, zp, m, n, velocity) or `kind = "sphere"`
/// (center, radius, velocity).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ObstacleSpec {
    /// An elliptic-paraboloid hill of (6.1.3).
    Hill(Hill),
    /// A sphere.
    Sphere(Sphere),
}

/// The vehicle's own start in `[tracking.start]`: pose (x, y, z, phi, theta, psi; θ in the
/// plan's pitch sign) and surge speed.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleStart {
    /// Pose.
    pub pose: AuvPose,
    /// Surge speed u, m/s (0: at rest).
    #[serde(default)]
    pub speed: f64,
}

/// The `[tracking]` table: when present the mission is flown by the NPS AUV II dynamics (6.4.6)
/// under the kinematic law (6.4.5) and the backstepping law (6.4.8) (section 6.4), instead of
/// following the plan exactly with the kinematics.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackingTable {
    /// k1..k3, h1..h3, γ and the low-speed guard.
    #[serde(default)]
    pub gains: TrackingParams,
    /// The NPS AUV II parameters and actuator limits (section 6.4.3).
    #[serde(default)]
    pub vehicle: NpsAuvParams,
    /// Where the vehicle starts (default: on the plan's start, at its speed).
    #[serde(default)]
    pub start: Option<VehicleStart>,
    /// Constraint-aware planning: plan only what the feedforward can fly within the limits
    /// (issue 18; on by default).
    #[serde(default)]
    pub feasibility: FeasibilityParams,
}

/// The chapter-6 scenario.
#[derive(Debug, Clone)]
pub struct Auv {
    /// Mission tuning (T, T_s, R_s, dt, planner).
    pub mission: AuvMissionParams,
    /// Start boundary.
    pub start: Boundary,
    /// Goal boundary (time: start + T).
    pub goal: Boundary,
    /// Seabed depth d, m.
    pub depth: f64,
    /// The obstacles.
    pub obstacles: Vec<ObstacleSpec>,
    /// Obstacles known at the start (indices).
    pub a_priori: Vec<usize>,
    /// Torque-level tracking (section 6.4), when on.
    pub tracking: Option<TrackingTable>,
    /// The robustness lab's tables (issue 18): noise, parameter error, actuators, current.
    pub imperfections: imperfect::AuvImperfections,
    title: Option<String>,
    run: Run,
    result: Option<MissionResult>,
    /// The tracker's samples (one per step, at its start) when tracking.
    samples: Vec<TrackingSample>,
    /// The (b4, c4) plane of Fig. 6.4, one per plan of the run.
    planes: std::sync::Arc<[Diagram]>,
}

/// Colours of the scene.
const SAND: Rgba = [0.72, 0.64, 0.48, 1.0];
const HILL: Rgba = [0.66, 0.58, 0.44, 1.0];
const SENSED: Rgba = [0.93, 0.68, 0.22, 1.0];
const FORCED: Rgba = [0.86, 0.3, 0.22, 1.0];
const AUV_COLOR: Rgba = [0.98, 0.8, 0.15, 1.0];
const SURFACE: Rgba = [0.55, 0.8, 0.95, 0.22];
const SENSOR: Rgba = [0.6, 0.9, 1.0, 0.16];

/// Drawn length of the AUV, m: about twice the NPS AUV II's 5.3 m, so that it shows in a view of
/// the whole 100 m column (the path and the clearances are the real ones).
const AUV_DRAWN_LENGTH: f64 = 10.0;

/// Tessellation of a drawn hill (rings, sectors).
const HILL_MESH: (usize, usize) = (14, 48);

impl Auv {
    /// The family name scene files give in `scenario`.
    pub const KIND: &'static str = "auv_mission";

    /// The scenario from its parameters, not yet simulated: the `a_priori` indices must name
    /// obstacles, and the tracking gains and vehicle, the mission and its tuning must be valid
    /// (errors name the field).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        mission: AuvMissionParams,
        start: Boundary,
        goal: Boundary,
        depth: f64,
        obstacles: Vec<ObstacleSpec>,
        a_priori: Vec<usize>,
        tracking: Option<TrackingTable>,
        title: Option<String>,
    ) -> Self {
        Auv {
            mission,
            start,
            goal,
            depth,
            obstacles,
            a_priori,
            tracking,
            imperfections: Default::default(),
            title,
            run: Run::default(),
            result: None,
            samples: Vec::new(),
            planes: Default::default(),
        }
    }

    /// The scenario with the robustness lab's tables (issue 18).
    pub fn with_imperfections(mut self, imperfections: imperfect::AuvImperfections) -> Self {
        self.imperfections = imperfections;
        self
    }

    /// A point `p` (m, z down) at time `t` outside the water column or inside obstacle `k` (file
    /// index), as an error naming `field`.
    fn check_in_free_water(&self, field: &str, p: [f64; 3], t: f64) -> Result<(), SimError> {
        if !(p[2] >= 0.0 && p[2] <= self.depth) {
            return Err(SimError::invalid(
                &format!("{field}.z"),
                &format!("a depth in the water column, 0 ≤ z ≤ world.depth = {} m", self.depth),
                p[2],
            ));
        }
        for (k, o) in self.obstacles.iter().enumerate() {
            let inside = match o {
                ObstacleSpec::Hill(h) => h.at(t).contains(p, self.depth),
                ObstacleSpec::Sphere(b) => b.at(t).contains(p),
            };
            if inside {
                return Err(SimError::invalid(
                    field,
                    &format!("a point outside obstacle {k} (obstacles.{k}) at t = {t} s"),
                    format!("({}, {}, {})", p[0], p[1], p[2]),
                ));
            }
        }
        Ok(())
    }

    /// The Fig. 6.4 planes of the last run, one per plan.
    pub fn planes(&self) -> &[Diagram] {
        &self.planes
    }

    /// The mission the scene describes (obstacle order: hills first, then spheres, each in file
    /// order; `a_priori` indices are mapped accordingly).
    pub fn mission(&self) -> Result<AuvMission, SimError> {
        let mut world = World { depth: self.depth, hills: vec![], spheres: vec![] };
        let mut ids = Vec::with_capacity(self.obstacles.len());
        for o in &self.obstacles {
            match o {
                ObstacleSpec::Hill(h) => {
                    ids.push(ObstacleId::Hill(world.hills.len()));
                    world.hills.push(*h);
                }
                ObstacleSpec::Sphere(s) => {
                    ids.push(ObstacleId::Sphere(world.spheres.len()));
                    world.spheres.push(*s);
                }
            }
        }
        let mut goal = self.goal;
        goal.t = self.start.t + self.mission.duration;
        let a_priori = self.a_priori.iter().filter_map(|&i| ids.get(i).copied()).collect();
        Ok(AuvMission { start: self.start, goal, world, a_priori })
    }

    /// The mission's result (after `simulate`).
    pub fn result(&self) -> Option<&MissionResult> {
        self.result.as_ref()
    }

    /// What the AUV knows of obstacle `k` (file index) at time `t`: 0 unknown, 1 sensed,
    /// 2 sensed and forced a replan.
    fn knowledge(&self, k: usize, t: f64) -> u8 {
        let Some(r) = &self.result else { return 0 };
        let mut state = 0;
        for s in &r.sensed {
            if self.file_index(s.obstacle) == Some(k) && (s.a_priori || s.t <= t) {
                state = state.max(1);
                if s.forced_replan.is_some_and(|tr| tr <= t) {
                    state = 2;
                }
            }
        }
        state
    }

    /// The view's centre (x, y), where the current's arrow is drawn from.
    fn anchor(&self) -> [f64; 2] {
        let (xr, yr) = self.extent();
        [0.5 * (xr[0] + xr[1]), 0.5 * (yr[0] + yr[1])]
    }

    /// The x–y extent of the scene: boundary points and obstacles, with a margin.
    fn extent(&self) -> ([f64; 2], [f64; 2]) {
        let mut lo = [self.start.pose.x.min(self.goal.pose.x), self.start.pose.y.min(self.goal.pose.y)];
        let mut hi = [self.start.pose.x.max(self.goal.pose.x), self.start.pose.y.max(self.goal.pose.y)];
        for o in &self.obstacles {
            let (c, r) = match o {
                ObstacleSpec::Hill(h) => {
                    let e = h.seabed_ellipse(self.depth);
                    (e.center, e.semi_axes)
                }
                ObstacleSpec::Sphere(s) => ([s.center[0], s.center[1]], [s.radius, s.radius]),
            };
            for i in 0..2 {
                lo[i] = lo[i].min(c[i] - r[i]);
                hi[i] = hi[i].max(c[i] + r[i]);
            }
        }
        let pad = 0.08 * (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1.0);
        ([lo[0] - pad, hi[0] + pad], [lo[1] - pad, hi[1] + pad])
    }
}

/// The longest operation time a tracking run may take: `duration`, or the constraint-aware
/// planner's `max_duration` when it is on and longer.
fn horizon_of(tr: &TrackingTable, duration: f64) -> f64 {
    if tr.feasibility.enabled {
        duration.max(tr.feasibility.max_duration)
    } else {
        duration
    }
}

/// The orientation of the AUV glyph: body x along the direction of travel. With the planner's
/// pitch sign σ (ż = σ v sin θ, [`PitchSign`]), the body is turned by ψ about z, by −σθ about y
/// and by φ about x (z down), so that body x = (cos θ cos ψ, cos θ sin ψ, σ sin θ), the velocity
/// direction of (6.1.1) as the planner integrates it.
pub fn auv_orientation(pose: &AuvPose, pitch: PitchSign) -> DQuat {
    DQuat::from_rotation_z(pose.psi)
        * DQuat::from_rotation_y(-pitch.sigma() * pose.theta)
        * DQuat::from_rotation_x(pose.phi)
}

impl Tunable for Auv {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        v.begin_group("mission");
        self.mission.visit(v);
        v.end_group();
        for (name, b) in [("start", &mut self.start), ("goal", &mut self.goal)] {
            v.begin_group(name);
            if name == "start" {
                v.real(ParamMeta::new("t", "s", -1e5, 1e5, "start time t0"), &mut b.t);
            }
            v.real(ParamMeta::positive("speed", "m/s", 0.0, 100.0, "speed v"), &mut b.speed);
            v.begin_group("pose");
            let p = &mut b.pose;
            v.real(ParamMeta::new("x", "m", -1e4, 1e4, "x (north)"), &mut p.x);
            v.real(ParamMeta::new("y", "m", -1e4, 1e4, "y (east)"), &mut p.y);
            v.real(ParamMeta::new("z", "m", 0.0, 1e4, "depth z"), &mut p.z);
            v.real(ParamMeta::new("phi", "rad", -3.2, 3.2, "roll φ"), &mut p.phi);
            v.real(ParamMeta::new("theta", "rad", -1.57, 1.57, "pitch θ (|θ| < π/2, Assumption 3)"), &mut p.theta);
            v.real(ParamMeta::new("psi", "rad", -1.57, 1.57, "yaw ψ (|ψ| < π/2, Assumption 2)"), &mut p.psi);
            v.end_group();
            v.end_group();
        }
        v.begin_group("world");
        v.real(ParamMeta::positive("depth", "m", 0.0, 1e4, "seabed depth d"), &mut self.depth);
        v.end_group();
        if let Some(tr) = &mut self.tracking {
            v.begin_group("tracking");
            v.begin_group("gains");
            tr.gains.visit(v);
            v.end_group();
            v.begin_group("vehicle");
            tr.vehicle.visit(v);
            v.end_group();
            v.begin_group("feasibility");
            tr.feasibility.visit(v);
            v.end_group();
            v.end_group();
        }
        self.imperfections.visit(v);
        for (i, o) in self.obstacles.iter_mut().enumerate() {
            v.begin_group(&format!("obstacles.{i}"));
            match o {
                ObstacleSpec::Hill(h) => h.visit(v),
                ObstacleSpec::Sphere(s) => {
                    for (k, n) in ["x", "y", "z"].iter().enumerate() {
                        let name = ["center.0", "center.1", "center.2"][k];
                        v.real(ParamMeta::new(name, "m", -1e4, 1e4, "centre").labelled(n), &mut s.center[k]);
                    }
                    v.real(ParamMeta::positive("radius", "m", 0.0, 1e4, "radius"), &mut s.radius);
                }
            }
            v.end_group();
        }
    }
}

impl Scenario for Auv {
    fn kind(&self) -> &'static str {
        Self::KIND
    }

    fn title(&self) -> String {
        self.title.clone().unwrap_or_else(|| "AUV mission among seabed hills (chapter 6)".into())
    }

    fn params(&mut self) -> &mut dyn Tunable {
        self
    }

    fn validate(&self) -> Result<(), SimError> {
        self.mission.validate().map_err(|e| e.within("mission"))?;
        self.imperfections.validate(self.tracking.is_some())?;
        for (k, &i) in self.a_priori.iter().enumerate() {
            if i >= self.obstacles.len() {
                return Err(SimError::invalid(
                    &format!("a_priori.{k}"),
                    &format!("an index into obstacles (0..{})", self.obstacles.len()),
                    i,
                ));
            }
        }
        // A replan that finds no plan tries every candidate against every sampled row of every
        // obstacle: at most 10^11 row checks (the shipped scenes: 7.2·10^8 at most).
        let plan = &self.mission.plan;
        let rows = plan.max_rings as f64 * plan.angle_steps as f64 * plan.samples as f64;
        if rows * self.obstacles.len().max(1) as f64 > 1e11 {
            return Err(SimError::invalid(
                "mission.plan.max_rings",
                &format!(
                    "a replan of at most 10^11 row checks (max_rings × angle_steps × samples × obstacles = {:e})",
                    rows * self.obstacles.len().max(1) as f64
                ),
                plan.max_rings,
            ));
        }
        // Obstacles by their place in the file (the mission's world lists hills, then spheres).
        for (k, o) in self.obstacles.iter().enumerate() {
            match o {
                ObstacleSpec::Hill(h) => h.validate(self.depth, format_args!("obstacles.{k}"))?,
                ObstacleSpec::Sphere(b) => b.validate(format_args!("obstacles.{k}"))?,
            }
        }
        let tf = self.start.t + self.mission.duration;
        self.check_in_free_water("start.pose", self.start.pose.position(), self.start.t)?;
        self.check_in_free_water("goal.pose", self.goal.pose.position(), tf)?;
        // The constraint-aware planner may stretch T up to `tracking.feasibility.max_duration`.
        let horizon = self.tracking.as_ref().map_or(self.mission.duration, |tr| horizon_of(tr, self.mission.duration));
        if horizon > self.mission.duration {
            crate::sim::budget::check_horizon(
                "mission.dt",
                "tracking.feasibility.max_duration",
                self.mission.dt,
                horizon,
            )?;
        }
        let steps = (horizon / self.mission.dt).round() + 1.0;
        // The path (time, pose, controls, plan index), its columns (clearance, one s per hill),
        // and with tracking the reference, inputs and error columns and one tracker sample
        // (state, inputs, flags) a step.
        let mut columns = 12 + 11 + self.obstacles.len();
        if let Some(tr) = &self.tracking {
            tr.gains.validate().map_err(|e| e.within("tracking.gains"))?;
            tr.vehicle.validate().map_err(|e| e.within("tracking.vehicle"))?;
            if let Some(v) = &tr.start {
                self.check_in_free_water("tracking.start.pose", v.pose.position(), self.start.t)?;
            }
            columns += 10 + 20;
            if self.imperfections.noise.is_some() {
                columns += 19 + 14;
            }
        }
        crate::sim::budget::check_recording("mission.dt", steps, columns, self.mission.dt)
    }

    fn simulate_validated(&mut self) -> Result<(), SimError> {
        let mission = self.mission()?;
        let (r, samples) = match &self.tracking {
            None => (run_mission(&mission, &self.mission)?, Vec::new()),
            Some(tr) => {
                let auv = NpsAuv::new(tr.vehicle)?;
                let pitch = self.mission.plan.pitch;
                let initial = tr.start.map(|v| {
                    let q = v.pose;
                    NpsAuv::state([q.x, q.y, q.z, q.phi, plan_pitch(q.theta, pitch), q.psi], v.speed)
                });
                let f = TrackerFollower::new(auv, tr.gains, pitch, initial).with_feasibility(tr.feasibility);
                let world = self.imperfections.world(&auv, mission.start.t, &f.initial_state(&mission.start))?;
                let mut f = f.in_world(world);
                // One sample a step: room for all of them (growing by doubling copied ~2× the
                // ~10 MB of samples of a 40 s run at 1 ms). At most 2^20 ahead, and only if the
                // memory is there: a tiny dt is left to fail as it would have.
                let steps =
                    (horizon_of(tr, self.mission.duration) / self.mission.dt).round().min((1u64 << 20) as f64) as usize;
                let _ = f.samples.try_reserve(steps + 1);
                let r = run_mission_with(&mission, &self.mission, &mut f)?;
                (r, std::mem::take(&mut f.samples))
            }
        };
        let mut cols = columns::mission_columns(&mission, &r, &samples);
        cols.extend(imperfect::estimate_columns(&samples, r.path.t.len()));
        let run = Run::from_signals(r.path.t.clone(), cols).into_finite()?;
        self.planes = r
            .plans
            .iter()
            .enumerate()
            .map(|(i, rec)| {
                // The obstacles the plan knew: those sensed (or known a priori) by its time.
                let mut known = KnownObstacles::default();
                for o in r.sensed.iter().filter(|s| s.t <= rec.t).map(|s| s.obstacle) {
                    match o {
                        ObstacleId::Hill(k) => {
                            known.hills.extend(mission.world.hills.get(k).map(|h| (format!("hill {}", k + 1), *h)))
                        }
                        ObstacleId::Sphere(k) => known
                            .spheres
                            .extend(mission.world.spheres.get(k).map(|b| (format!("sphere {}", k + 1), *b))),
                    }
                }
                let caption =
                    format!("plan {} of {}, made at t = {:.2} s: {}", i + 1, r.plans.len(), rec.t, rec.kind.as_str());
                decision_plane(rec.t, caption, &rec.plan, &known, mission.world.depth, &self.mission.plan)
            })
            .collect();
        self.run = run;
        self.result = Some(r);
        self.samples = samples;
        Ok(())
    }

    fn run(&self) -> &Run {
        &self.run
    }

    /// The operation time flown: the scene's T, or the longer one the constraint-aware planner
    /// chose.
    fn duration(&self) -> f64 {
        self.result.as_ref().map_or(self.mission.duration, |r| r.duration)
    }

    fn draw(&self, t: f64, out: &mut DrawList) {
        out.frame = WorldFrame::ZDown;
        out.environment = Environment::Underwater { depth: self.depth };
        let (xr, yr) = self.extent();
        out.surfaces.push(Surface::rect(xr, yr, self.depth, SAND));
        for (k, o) in self.obstacles.iter().enumerate() {
            let color = match self.knowledge(k, t) {
                0 => HILL,
                1 => SENSED,
                _ => FORCED,
            };
            match o {
                ObstacleSpec::Hill(h) => {
                    let hill = h.at(t);
                    let m = hill.mesh(self.depth, HILL_MESH.0, HILL_MESH.1);
                    out.surfaces.push(Surface::Mesh { positions: m.vertices, indices: m.indices, color });
                    out.labels.push(Label {
                        p_in_world: DVec3::new(hill.xp, hill.yp, hill.zp - 3.0),
                        text: format!("hill {}", k + 1),
                        color: palette::WHITE,
                    });
                }
                ObstacleSpec::Sphere(s) => {
                    let s = s.at(t);
                    out.glyphs.push(Glyph {
                        kind: GlyphKind::Marker { radius: s.radius },
                        p_in_world: DVec3::from_array(s.center),
                        world_from_body: DQuat::IDENTITY,
                        color,
                    });
                }
            }
        }
        out.surfaces.push(Surface::rect(xr, yr, 0.0, SURFACE));
        for (b, name) in [(&self.start, "start"), (&self.goal, "goal")] {
            let p = DVec3::new(b.pose.x, b.pose.y, b.pose.z);
            out.glyphs.push(Glyph {
                kind: GlyphKind::Marker { radius: 1.2 },
                p_in_world: p,
                world_from_body: DQuat::IDENTITY,
                color: if name == "goal" { palette::RED } else { palette::GREEN },
            });
            out.labels.push(Label { p_in_world: p - DVec3::Z * 3.0, text: name.into(), color: palette::WHITE });
        }
        let Some(r) = &self.result else { return };
        let path = &r.path;
        if path.t.is_empty() {
            return;
        }
        let k = self.run.index_at(t).min(path.t.len() - 1);
        let pos = |i: usize| DVec3::from_array(path.pose[i].position());
        // The travelled path.
        let stride = (path.t.len() / 2000).max(1);
        let mut travelled: Vec<DVec3> = (0..=k).step_by(stride).map(pos).collect();
        travelled.push(pos(k));
        out.lines.push(Polyline { points: travelled, color: AUV_COLOR, width: 2.5, dashed: false });
        // Plans: the current one dashed from now on; its past and every abandoned plan faded.
        let current = path.plan_index[k];
        let span = |plan: &crate::sim::plan::auv_poly::Plan, t0: f64, t1: f64| -> Vec<DVec3> {
            let n = 120;
            (0..=n).map(|j| DVec3::from_array(plan.position(t0 + (t1 - t0) * j as f64 / n as f64))).collect()
        };
        let faded = [0.75, 0.78, 0.82, 0.55];
        for (i, rec) in r.plans.iter().enumerate().take(current + 1) {
            let (t0, tf) = (rec.plan.t0(), rec.plan.tf());
            if i == current {
                let now = path.t[k].clamp(t0, tf);
                if now > t0 {
                    out.lines.push(Polyline {
                        points: span(&rec.plan, t0, now),
                        color: faded,
                        width: 1.5,
                        dashed: false,
                    });
                }
                out.lines.push(Polyline {
                    points: span(&rec.plan, now, tf),
                    color: palette::RED,
                    width: 2.0,
                    dashed: true,
                });
            } else {
                out.lines.push(Polyline { points: span(&rec.plan, t0, tf), color: faded, width: 1.5, dashed: false });
            }
        }
        let sample = (!self.samples.is_empty()).then(|| &self.samples[k.min(self.samples.len() - 1)]);
        imperfect::draw(&self.imperfections, xr, yr, self.depth, sample, out);
        let pose = &path.pose[k];
        let p = pos(k);
        out.glyphs.push(Glyph {
            kind: GlyphKind::Auv { length: AUV_DRAWN_LENGTH },
            p_in_world: p,
            world_from_body: auv_orientation(pose, self.mission.plan.pitch),
            color: AUV_COLOR,
        });
        if self.mission.sensing_range > 0.0 {
            out.glyphs.push(Glyph {
                kind: GlyphKind::Marker { radius: self.mission.sensing_range },
                p_in_world: p,
                world_from_body: DQuat::IDENTITY,
                color: SENSOR,
            });
        }
        out.focus = Some(p);
    }

    fn plots(&self) -> Vec<PlotSpec> {
        self.plot_specs()
    }

    fn quantities(&self) -> Vec<Quantity> {
        let Some(r) = &self.result else { return Vec::new() };
        let m = &r.metrics;
        let mut q = vec![
            Quantity::new("plans", r.plans.len()),
            Quantity::new("min clearance", format!("{:.3} m", m.min_clearance)),
            Quantity::new("collisions", m.collisions),
            Quantity::new("depth range", format!("{:.2} .. {:.2} m", m.min_depth, m.max_depth)),
            Quantity::new("final error", format!("{:.2e} m", m.final_error)),
        ];
        for (i, p) in r.plans.iter().enumerate() {
            q.push(Quantity::new(
                format!("plan {} at {:.2} s ({})", i + 1, p.t, p.kind.as_str()),
                format!("b4 = {:.6e}, c4 = {:.6e}", p.b4, p.c4),
            ));
        }
        for s in &r.sensed {
            let name = self.file_index(s.obstacle).map_or("?".to_string(), |k| format!("obstacle {}", k + 1));
            let when = if s.a_priori { "known a priori".to_string() } else { format!("sensed at {:.2} s", s.t) };
            let forced = s.forced_replan.map_or(String::new(), |t| format!(", forced a replan at {t:.2} s"));
            q.push(Quantity::new(name, format!("{when}{forced}")));
        }
        for e in &r.events {
            q.push(Quantity::new(format!("event at {:.2} s", e.t), &e.what));
        }
        q
    }

    fn input_bars(&self, t: f64) -> Vec<crate::sim::scenario::InputBar> {
        use crate::sim::scenario::InputBar;
        let Some(tr) = &self.tracking else { return Vec::new() };
        if self.samples.is_empty() {
            return Vec::new();
        }
        let k = self.run.index_at(t).min(self.samples.len() - 1);
        let a = &self.samples[k].inputs;
        let fin = tr.vehicle.fin_max;
        let thrust = if a.thrust >= 0.0 { tr.vehicle.thrust_max } else { -tr.vehicle.thrust_min };
        vec![
            InputBar::new("T (N)", a.thrust, thrust),
            InputBar::new("δr (rad)", a.rudder, fin),
            InputBar::new("δs (rad)", a.stern, fin),
            InputBar::new("δb (rad)", a.bow, fin),
        ]
    }

    fn final_state(&self) -> Vec<f64> {
        self.result.as_ref().and_then(|r| r.path.pose.last()).map(|p| p.to_array().to_vec()).unwrap_or_default()
    }

    fn verify(&self) -> Option<Result<super::Verification, SimError>> {
        Some(verify::path_check(self))
    }

    fn results(&self) -> crate::sim::scenario::Results {
        crate::sim::scenario::Results::Auv(self.typed_results())
    }

    fn explanation(&self) -> Option<crate::sim::scenario::Explanation> {
        Some(crate::sim::scenario::explain::fleet::auv(self))
    }

    /// "add hill" (a default-sized hill midway between start and goal), and "remove k" for each
    /// obstacle.
    fn actions(&self) -> Vec<Action> {
        let mut v = vec![Action { id: 0, label: "add hill".into() }, Action { id: 1, label: "add sphere".into() }];
        for k in 0..self.obstacles.len() {
            v.push(Action { id: k + 2, label: format!("remove {}", k + 1) });
        }
        v
    }

    fn act(&mut self, id: usize) -> bool {
        // New obstacles appear midway between start and goal, where the straight path runs (the
        // panel's sliders and the view's handle then move them).
        let (a, b) = (self.start.pose, self.goal.pose);
        let (xm, ym) = (0.5 * (a.x + b.x), 0.5 * (a.y + b.y));
        match id {
            0 => {
                let zp = (0.5 * self.depth).clamp(0.0, self.depth);
                self.obstacles.push(ObstacleSpec::Hill(Hill::new(xm, ym, zp, 2.0, 2.0)));
                return true;
            }
            1 => {
                // Radius 5 m (the scene default), centred at the path's mid depth but kept 1 m
                // off the surface and the seabed.
                let r = 5.0f64.min(0.25 * self.depth);
                let zm = (0.5 * (a.z + b.z)).clamp(r + 1.0, (self.depth - r - 1.0).max(r + 1.0));
                self.obstacles.push(ObstacleSpec::Sphere(Sphere {
                    center: [xm, ym, zm],
                    radius: r,
                    velocity: [0.0; 3],
                }));
                return true;
            }
            _ => {}
        }
        let k = id - 2;
        if k >= self.obstacles.len() {
            return false;
        }
        self.obstacles.remove(k);
        // Indices after k move down; a removed a-priori obstacle is forgotten.
        self.a_priori = self.a_priori.iter().filter(|&&i| i != k).map(|&i| if i > k { i - 1 } else { i }).collect();
        true
    }

    fn handles(&self) -> Vec<Handle> {
        self.obstacles
            .iter()
            .enumerate()
            .map(|(k, o)| {
                let p = match o {
                    ObstacleSpec::Hill(h) => [h.xp, h.yp, h.zp],
                    ObstacleSpec::Sphere(s) => s.center,
                };
                Handle {
                    id: k,
                    label: format!("obstacle {}: drag to move it (x, y)", k + 1),
                    position: WorldFrame::ZDown.display(DVec3::from_array(p)),
                }
            })
            .chain(imperfect::current_handle(&self.imperfections, self.anchor()).map(|(label, p)| Handle {
                id: self.obstacles.len(),
                label,
                position: WorldFrame::ZDown.display(DVec3::from_array(p)),
            }))
            .collect()
    }

    fn scene_values(&self) -> Vec<(String, String)> {
        // The obstacles as a whole: "add" and "remove" change their number.
        vec![("obstacles".into(), values::obstacles_toml(&self.obstacles))]
    }

    fn drag_handle(&mut self, id: usize, to: DVec3) -> bool {
        let w = WorldFrame::ZDown.from_display(to);
        if !w.is_finite() {
            return false;
        }
        if id == self.obstacles.len() {
            let anchor = self.anchor();
            return imperfect::drag_current(&mut self.imperfections, anchor, w.to_array());
        }
        match self.obstacles.get_mut(id) {
            Some(ObstacleSpec::Hill(h)) => {
                h.xp = w.x;
                h.yp = w.y;
                true
            }
            Some(ObstacleSpec::Sphere(s)) => {
                s.center[0] = w.x;
                s.center[1] = w.y;
                true
            }
            None => false,
        }
    }
}
