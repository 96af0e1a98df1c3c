//! What a mission records ([`MissionResult`]): every plan, every sensing event, failed replans,
//! the travelled path, and the metrics against the whole world.

use crate::sim::model::auv_kinematics::{AuvControls, AuvPose};
use crate::sim::plan::auv_poly::{Boundary, Plan, PlanKind};
use crate::sim::world::{ObstacleId, World};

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

impl MissionPath {
    pub(super) fn push(&mut self, t: f64, pose: AuvPose, c: AuvControls, plan: usize) {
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
    /// The operation time T flown, s: the scene's, or a longer one the constraint-aware planner
    /// chose ([`crate::sim::control::auv_tracking::FeasibilityParams::max_duration`]).
    pub duration: f64,
}

/// [`MissionMetrics`] of `path` against the whole `world` and the `goal`.
pub(super) fn metrics(world: &World, path: &MissionPath, goal: &Boundary) -> MissionMetrics {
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
