//! Sections 6.2.2 and 6.3: the real-time mission loop of an AUV in an unknown water column.
//!
//! The AUV starts with the optimal plan (section 6.2.4) among the obstacles it knows a priori or
//! senses at the start (a sensing sphere of radius `R_s` about its centre, section 6.1.2). It
//! follows the plan's reference controls (6.2.4)–(6.2.5) at a fixed step `dt`; every sampling
//! period `T_s` it looks for newly sensed obstacles and, as Remark 6.3.1 says, replans from its
//! current state only when one of them makes the rest of the current plan collide (the certified
//! check of [`Plan::collision`]). Every plan, every sensing event and the travelled path are
//! recorded, with the metrics of [`MissionMetrics`].
//!
//! # Sensing reading
//!
//! "Sensed" means that the Euclidean distance from the AUV's centre to the obstacle is at most
//! `R_s`: for a hill the distance to its surface ([`Hill::distance`], exact outside the hill down
//! to the seabed), for a sphere the distance to its surface. The text does not say which distance
//! it uses; [`SensingReading::Peak`] (the distance to the hill's peak) is the alternative, see the
//! scenario tests for which reproduces the published detection times.
//!
//! # Followers
//!
//! The vehicle that follows the reference is a [`Follower`]: [`KinematicFollower`] integrates the
//! kinematics (6.1.1)–(6.1.2) under the reference controls with RK4 (it follows the plan to
//! rounding); a dynamics tracker (section 6.4, NPS AUV II) can implement the same trait. Replans
//! start from the follower's state, not from the plan.
//!
//! # Assumption violations
//!
//! An invalid first plan (x_f ≤ x_0, |ψ| ≥ π/2, a boundary point inside an obstacle, an empty
//! depth strip) is an error of [`run_mission`]. A replan that fails (the vehicle's state violates
//! Assumption 2 or 3, or the strip is empty) is recorded as a [`MissionEvent`] and the vehicle keeps
//! its current plan; nothing turns into NaN.

use serde::{Deserialize, Serialize};

use crate::sim::math::ode::Rk4;
use crate::sim::model::auv_kinematics::{kinematics, AuvControls, AuvPose};
use crate::sim::params::{check_ranges, choose, ParamMeta, ParamVisitor, Tunable};
use crate::sim::plan::auv_poly::{plan, AuvPlanParams, Boundary, Plan, PlanKind};
use crate::sim::world::{Hill, ObstacleId, World};
use crate::sim::SimError;

/// How the distance that decides "sensed" is measured (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SensingReading {
    /// Distance to the obstacle's surface.
    #[default]
    Surface,
    /// Distance to a hill's peak (spheres: to the surface).
    Peak,
}

impl SensingReading {
    /// The scene-file name.
    pub fn as_str(self) -> &'static str {
        match self {
            SensingReading::Surface => "surface",
            SensingReading::Peak => "peak",
        }
    }
}

/// Tuning of the mission loop (Tables 6.1, 6.2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AuvMissionParams {
    /// Operation time T, s: the goal is reached at `t0 + T`.
    pub duration: f64,
    /// Sampling period T_s, s: how often newly sensed obstacles are checked (must divide into whole steps of `dt`).
    pub sample_period: f64,
    /// Sensing range R_s, m: radius of the sensing sphere about the AUV's centre.
    pub sensing_range: f64,
    /// Integration step dt, s (fixed; RK4).
    pub dt: f64,
    /// How "sensed" is measured.
    pub sensing: SensingReading,
    /// The planner (δ, angles per contour, samples, margin, pitch sign, roll gain k of (6.2.6)).
    pub plan: AuvPlanParams,
}

impl Default for AuvMissionParams {
    /// Table 6.1: T = 40 s, T_s = 1 s, R_s = 20 m; dt = 10 ms.
    fn default() -> Self {
        AuvMissionParams {
            duration: 40.0,
            sample_period: 1.0,
            sensing_range: 20.0,
            dt: 0.01,
            sensing: SensingReading::Surface,
            plan: AuvPlanParams::default(),
        }
    }
}

impl Tunable for AuvMissionParams {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        v.real(ParamMeta::positive("duration", "s", 0.0, 1e5, "operation time T"), &mut self.duration);
        v.real(ParamMeta::positive("sample_period", "s", 0.0, 1e4, "sampling period T_s"), &mut self.sample_period);
        v.real(ParamMeta::new("sensing_range", "m", 0.0, 1e4, "sensing range R_s"), &mut self.sensing_range);
        v.real(ParamMeta::positive("dt", "s", 0.0, 10.0, "integration step"), &mut self.dt);
        choose(
            v,
            ParamMeta::new("sensing", "", 0.0, 0.0, "distance that decides sensed"),
            &[("surface", SensingReading::Surface), ("peak", SensingReading::Peak)],
            &mut self.sensing,
        );
        v.begin_group("plan");
        self.plan.visit(v);
        v.end_group();
    }
}

impl AuvMissionParams {
    /// Checks every field's range, that `T_s ≤ T`, and that `T_s` is a whole number of steps `dt`.
    pub fn validate(&self) -> Result<(), SimError> {
        let mut copy = *self;
        if let Some((name, expected, got)) = check_ranges(&mut copy).into_iter().next() {
            return Err(SimError::invalid(&name, &expected, got));
        }
        if self.sample_period > self.duration {
            return Err(SimError::invalid(
                "sample_period",
                &format!("a period ≤ duration = {} s", self.duration),
                self.sample_period,
            ));
        }
        let n = (self.sample_period / self.dt).round();
        if n < 1.0 || (n * self.dt - self.sample_period).abs() > 1e-9 * self.sample_period {
            return Err(SimError::invalid(
                "dt",
                &format!("a step that divides sample_period = {} s into whole steps", self.sample_period),
                self.dt,
            ));
        }
        Ok(())
    }
}

/// The state a follower reports: its pose and speed.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FollowerState {
    /// Pose `(x, y, z, φ, θ, ψ)`.
    pub pose: AuvPose,
    /// Longitudinal speed v, m/s.
    pub speed: f64,
}

/// A vehicle that follows a reference plan: the kinematics under the reference controls by
/// default ([`KinematicFollower`]), a dynamics tracker later.
pub trait Follower {
    /// Places the vehicle at the mission's `start` (or where it really starts, for a vehicle with
    /// its own initial state); returns its state there.
    fn reset(&mut self, start: &Boundary) -> Result<FollowerState, SimError>;
    /// Advances from `t` to `t + dt` following `reference`; the state at `t + dt`.
    fn step(&mut self, reference: &Plan, t: f64, dt: f64) -> Result<FollowerState, SimError>;
}

/// Integrates (6.1.1)–(6.1.2) under the plan's reference controls (6.2.4)–(6.2.5) with RK4.
#[derive(Debug, Clone)]
pub struct KinematicFollower {
    q: [f64; 6],
    controls: AuvControls,
    rk: Rk4,
}

impl Default for KinematicFollower {
    fn default() -> Self {
        KinematicFollower { q: [0.0; 6], controls: AuvControls::default(), rk: Rk4::new(6) }
    }
}

impl Follower for KinematicFollower {
    fn reset(&mut self, start: &Boundary) -> Result<FollowerState, SimError> {
        self.q = start.pose.to_array();
        self.controls = AuvControls { v: start.speed, ..AuvControls::default() };
        Ok(FollowerState { pose: start.pose, speed: start.speed })
    }

    fn step(&mut self, reference: &Plan, t: f64, dt: f64) -> Result<FollowerState, SimError> {
        let pitch = reference.family.pitch;
        let mut err = None;
        let mut f = |tt: f64, x: &[f64], dx: &mut [f64]| {
            let r = reference.controls(tt).and_then(|c| kinematics(&[x[0], x[1], x[2], x[3], x[4], x[5]], &c, pitch));
            match r {
                Ok(qd) => dx.copy_from_slice(&qd),
                Err(e) => {
                    dx.iter_mut().for_each(|d| *d = 0.0);
                    err.get_or_insert(e);
                }
            }
        };
        self.rk.step(&mut f, t, &mut self.q, dt);
        if let Some(e) = err {
            return Err(e);
        }
        if self.q.iter().any(|v| !v.is_finite()) {
            return Err(SimError::Diverged { t: t + dt, what: "AUV pose".into() });
        }
        self.controls = reference.controls(t + dt)?;
        Ok(FollowerState { pose: AuvPose::from_array(self.q), speed: self.controls.v })
    }
}

/// One plan of the mission.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanRecord {
    /// When it was made, s.
    pub t: f64,
    /// Its b4.
    pub b4: f64,
    /// Its c4.
    pub c4: f64,
    /// Which step of section 6.2.4 chose it.
    pub kind: PlanKind,
    /// Why it was made (the triggering obstacle) and how it was chosen.
    pub reason: String,
    /// The obstacle whose sensing forced it (`None` for the first plan).
    pub trigger: Option<ObstacleId>,
    /// The plan itself.
    pub plan: Plan,
}

/// When an obstacle was sensed and what it caused.
#[derive(Debug, Clone, PartialEq)]
pub struct SensedRecord {
    /// The obstacle.
    pub obstacle: ObstacleId,
    /// When it was first sensed (or known, for a priori obstacles), s.
    pub t: f64,
    /// True when it was known before the start.
    pub a_priori: bool,
    /// When it forced a replan, s (`None`: the current plan was clear of it).
    pub forced_replan: Option<f64>,
}

/// Something the mission could not do (a failed replan), recorded instead of stopping.
#[derive(Debug, Clone, PartialEq)]
pub struct MissionEvent {
    /// When, s.
    pub t: f64,
    /// What happened, in words.
    pub what: String,
}

/// The travelled path, one sample per step (the start included).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MissionPath {
    /// Times, s.
    pub t: Vec<f64>,
    /// Poses.
    pub pose: Vec<AuvPose>,
    /// The reference controls (6.2.4)–(6.2.5) of the plan followed at each sample.
    pub controls: Vec<AuvControls>,
    /// Index into [`MissionResult::plans`] of the plan followed at each sample.
    pub plan_index: Vec<usize>,
}

/// What the mission achieved, against the whole world (sensed or not).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MissionMetrics {
    /// Smallest signed distance estimate from the path samples to any obstacle ([`World::clearance`]), m.
    pub min_clearance: f64,
    /// Path samples inside an obstacle (0 for a safe mission).
    pub collisions: usize,
    /// Smallest depth along the path, m.
    pub min_depth: f64,
    /// Largest depth along the path, m.
    pub max_depth: f64,
    /// Distance from the final position to the goal position, m.
    pub final_error: f64,
}

/// Everything a mission records.
#[derive(Debug, Clone, PartialEq)]
pub struct MissionResult {
    /// Every plan, in order.
    pub plans: Vec<PlanRecord>,
    /// Every sensed obstacle, in the order sensed.
    pub sensed: Vec<SensedRecord>,
    /// Failed replans and other events.
    pub events: Vec<MissionEvent>,
    /// The travelled path.
    pub path: MissionPath,
    /// The metrics.
    pub metrics: MissionMetrics,
}

/// A mission: boundary conditions, the (unknown) world and what is known before the start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AuvMission {
    /// Start (t0, pose, speed).
    pub start: Boundary,
    /// Goal pose and speed (its time is `start.t + duration`).
    pub goal: Boundary,
    /// The world, all obstacles (the AUV knows only what it has sensed).
    pub world: World,
    /// Obstacles known before the start.
    pub a_priori: Vec<ObstacleId>,
}

impl Default for AuvMission {
    fn default() -> Self {
        AuvMission::single_obstacle()
    }
}

impl AuvMission {
    /// Section 6.3.1, Table 6.1: one hill (50, 50, 36), m = 4, n = 2 in a 100 m deep column.
    pub fn single_obstacle() -> AuvMission {
        AuvMission {
            start: Boundary::table_6_1_start(),
            goal: Boundary::table_6_1_goal(),
            world: World { depth: 100.0, hills: vec![Hill::new(50.0, 50.0, 36.0, 4.0, 2.0)], spheres: vec![] },
            a_priori: vec![],
        }
    }

    /// The parameters of Table 6.1 (T = 40 s, T_s = 1 s, R_s = 20 m).
    pub fn single_obstacle_params() -> AuvMissionParams {
        AuvMissionParams::default()
    }

    /// Section 6.3.2, Tables 6.2–6.3: four hills; the start at (10, 10, 80); obstacle 1 known at the start.
    pub fn multiple_obstacles() -> AuvMission {
        let mut start = Boundary::table_6_1_start();
        start.pose.z = 80.0;
        AuvMission {
            start,
            goal: Boundary::table_6_1_goal(),
            world: World {
                depth: 100.0,
                hills: vec![
                    Hill::new(20.0, 30.0, 64.0, 3.0, 2.0),
                    Hill::new(64.0, 30.0, 75.0, 4.0, 2.0),
                    Hill::new(44.0, 74.0, 51.0, 4.0, 2.0),
                    Hill::new(90.0, 60.0, 36.0, 2.0, 1.5),
                ],
                spheres: vec![],
            },
            a_priori: vec![ObstacleId::Hill(0)],
        }
    }

    /// The parameters of Table 6.2 (T = 40 s, T_s = 1 s, R_s = 10 m).
    pub fn multiple_obstacles_params() -> AuvMissionParams {
        AuvMissionParams { sensing_range: 10.0, ..AuvMissionParams::default() }
    }

    /// All obstacle ids of the world.
    pub fn obstacles(&self) -> Vec<ObstacleId> {
        (0..self.world.hills.len())
            .map(ObstacleId::Hill)
            .chain((0..self.world.spheres.len()).map(ObstacleId::Sphere))
            .collect()
    }

    /// The world restricted to `ids`.
    pub fn known_world(&self, ids: &[ObstacleId]) -> World {
        let mut w = World { depth: self.world.depth, hills: vec![], spheres: vec![] };
        for id in ids {
            match *id {
                ObstacleId::Hill(i) => w.hills.extend(self.world.hills.get(i).copied()),
                ObstacleId::Sphere(i) => w.spheres.extend(self.world.spheres.get(i).copied()),
            }
        }
        w
    }

    /// Distance from `p` to obstacle `id` at time `t` under `reading` (module docs), m.
    pub fn sensing_distance(&self, id: ObstacleId, p: [f64; 3], t: f64, reading: SensingReading) -> f64 {
        match id {
            ObstacleId::Hill(i) => {
                let h = self.world.hills[i].at(t);
                match reading {
                    SensingReading::Surface => h.distance(p, self.world.depth),
                    SensingReading::Peak => {
                        let d = [p[0] - h.xp, p[1] - h.yp, p[2] - h.zp];
                        (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
                    }
                }
            }
            ObstacleId::Sphere(i) => self.world.spheres[i].at(t).distance(p),
        }
    }

    /// Checks the world and that every a priori id exists.
    pub fn validate(&self) -> Result<(), SimError> {
        self.world.validate()?;
        for (k, id) in self.a_priori.iter().enumerate() {
            let ok = match *id {
                ObstacleId::Hill(i) => i < self.world.hills.len(),
                ObstacleId::Sphere(i) => i < self.world.spheres.len(),
            };
            if !ok {
                return Err(SimError::invalid(&format!("a_priori.{k}"), "an obstacle of the world", id));
            }
        }
        Ok(())
    }
}

/// Runs `mission` with the kinematic follower.
pub fn run_mission(mission: &AuvMission, params: &AuvMissionParams) -> Result<MissionResult, SimError> {
    run_mission_with(mission, params, &mut KinematicFollower::default())
}

/// Runs `mission` with `follower` (module docs).
pub fn run_mission_with(
    mission: &AuvMission,
    params: &AuvMissionParams,
    follower: &mut dyn Follower,
) -> Result<MissionResult, SimError> {
    params.validate()?;
    mission.validate()?;
    let t0 = mission.start.t;
    let tf = t0 + params.duration;
    let goal = Boundary { t: tf, ..mission.goal };
    let steps_per_sample = (params.sample_period / params.dt).round() as usize;
    let total_steps = (params.duration / params.dt).round() as usize;
    let dt = params.duration / total_steps as f64;
    let all = mission.obstacles();
    let p0 = mission.start.pose.position();
    let mut sensed: Vec<SensedRecord> = Vec::new();
    for &id in &all {
        let a_priori = mission.a_priori.contains(&id);
        if a_priori || mission.sensing_distance(id, p0, t0, params.sensing) <= params.sensing_range {
            sensed.push(SensedRecord { obstacle: id, t: t0, a_priori, forced_replan: None });
        }
    }
    let known: Vec<ObstacleId> = sensed.iter().map(|s| s.obstacle).collect();
    let first = plan(&mission.start, &goal, &mission.known_world(&known), &params.plan)?;
    let mut plans = vec![PlanRecord {
        t: t0,
        b4: first.b4,
        c4: first.c4,
        kind: first.kind,
        reason: format!("first plan among {} known obstacle(s): {}", known.len(), first.reason),
        trigger: None,
        plan: first,
    }];
    let mut events = Vec::new();
    let mut state = follower.reset(&mission.start)?;
    let mut path = MissionPath::default();
    let mut current = 0usize;
    for k in 0..=total_steps {
        let t = t0 + k as f64 * dt;
        if k > 0 && k < total_steps && k % steps_per_sample == 0 {
            // Section 6.2.2 / Remark 6.3.1: new obstacles, and a replan only if one forces it.
            let p = state.pose.position();
            let new: Vec<ObstacleId> = all
                .iter()
                .copied()
                .filter(|id| !sensed.iter().any(|s| s.obstacle == *id))
                .filter(|&id| mission.sensing_distance(id, p, t, params.sensing) <= params.sensing_range)
                .collect();
            let mut trigger = None;
            for &id in &new {
                sensed.push(SensedRecord { obstacle: id, t, a_priori: false, forced_replan: None });
                if trigger.is_none() {
                    let w = mission.known_world(&[id]);
                    if let Some(c) = plans[current].plan.collision(&w, params.plan.margin, t) {
                        trigger = Some((id, c));
                    }
                }
            }
            if let Some((id, c)) = trigger {
                let known: Vec<ObstacleId> = sensed.iter().map(|s| s.obstacle).collect();
                let here = Boundary { t, pose: state.pose, speed: state.speed };
                match plan(&here, &goal, &mission.known_world(&known), &params.plan) {
                    Ok(p) => {
                        let why = format!(
                            "{id} sensed at t = {t:.2} s: the current plan collides with it ({}); {}",
                            Collision(c),
                            p.reason
                        );
                        if let Some(s) = sensed.iter_mut().find(|s| s.obstacle == id) {
                            s.forced_replan = Some(t);
                        }
                        plans.push(PlanRecord {
                            t,
                            b4: p.b4,
                            c4: p.c4,
                            kind: p.kind,
                            reason: why,
                            trigger: Some(id),
                            plan: p,
                        });
                        current = plans.len() - 1;
                    }
                    Err(e) => events.push(MissionEvent {
                        t,
                        what: format!("{id} forces a replan but it failed ({e}); keeping the current plan"),
                    }),
                }
            }
        }
        let reference = plans[current].plan.controls(t)?;
        path.push(t, state.pose, reference, current);
        if k < total_steps {
            state = follower.step(&plans[current].plan, t, dt)?;
        }
    }
    let metrics = metrics(&mission.world, &path, &goal);
    Ok(MissionResult { plans, sensed, events, path, metrics })
}

/// Formats a [`crate::sim::plan::auv_poly::Collision`] for a reason string.
struct Collision(crate::sim::plan::auv_poly::Collision);

impl std::fmt::Display for Collision {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let c = self.0;
        if c.certain {
            write!(f, "at t = {:.2} s", c.t)
        } else {
            write!(f, "not proved clear near t = {:.2} s", c.t)
        }
    }
}

impl MissionPath {
    fn push(&mut self, t: f64, pose: AuvPose, c: AuvControls, plan: usize) {
        self.t.push(t);
        self.pose.push(pose);
        self.controls.push(c);
        self.plan_index.push(plan);
    }

    /// Positions `(x, y, z)`.
    pub fn positions(&self) -> Vec<[f64; 3]> {
        self.pose.iter().map(|p| p.position()).collect()
    }
}

fn metrics(world: &World, path: &MissionPath, goal: &Boundary) -> MissionMetrics {
    let mut m = MissionMetrics {
        min_clearance: f64::INFINITY,
        collisions: 0,
        min_depth: f64::INFINITY,
        max_depth: f64::NEG_INFINITY,
        final_error: f64::INFINITY,
    };
    for (t, pose) in path.t.iter().zip(&path.pose) {
        let p = pose.position();
        m.min_clearance = world.clearance_below(p, *t, m.min_clearance);
        if world.inside(p, *t) {
            m.collisions += 1;
        }
        m.min_depth = m.min_depth.min(p[2]);
        m.max_depth = m.max_depth.max(p[2]);
    }
    if let Some(last) = path.pose.last() {
        let (p, g) = (last.position(), goal.pose.position());
        m.final_error = ((p[0] - g[0]).powi(2) + (p[1] - g[1]).powi(2) + (p[2] - g[2]).powi(2)).sqrt();
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn invalid_parameters_name_the_field() {
        let name = |p: AuvMissionParams| match p.validate() {
            Err(SimError::InvalidParameter { name, .. }) => name,
            other => format!("{other:?}"),
        };
        let d = AuvMissionParams::default();
        assert_eq!(name(AuvMissionParams { dt: 0.3, ..d }), "dt");
        assert_eq!(name(AuvMissionParams { dt: 0.0, ..d }), "dt");
        assert_eq!(name(AuvMissionParams { sample_period: 50.0, ..d }), "sample_period");
        assert_eq!(name(AuvMissionParams { sensing_range: -1.0, ..d }), "sensing_range");
        assert_eq!(name(AuvMissionParams { plan: AuvPlanParams { delta: 0.0, ..d.plan }, ..d }), "plan.delta");
        assert!(d.validate().is_ok());
        let mut m = AuvMission::single_obstacle();
        m.a_priori.push(ObstacleId::Sphere(3));
        assert!(matches!(m.validate(), Err(SimError::InvalidParameter { name, .. }) if name == "a_priori.0"));
    }
}
