//! What `run --json` reports for the chapter-7 scenes.

use crate::sim::uav::formation::run::BreachKind;
use crate::sim::uav::mission::TargetFound;
use serde::Serialize;
use std::collections::BTreeMap;

/// The search scene's results (section 7.4).
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct UavSearchResults {
    /// How many UAVs searched.
    pub uav_count: usize,
    /// Fraction of the region's area covered.
    pub coverage_fraction: f64,
    /// Waypoints (cover-circle centres) visited.
    pub waypoints_visited: usize,
    /// Waypoints planned.
    pub waypoints_total: usize,
    /// Targets found.
    pub targets_found: usize,
    /// Every target, when and by whom it was found.
    pub targets: Vec<TargetFound>,
    /// The envelope radius r (miles).
    pub uav_radius: f64,
    /// Least distance between two UAVs (miles; `null` when not finite).
    pub min_separation: f64,
    /// Least clearance to an obstacle (miles; `null` without obstacles).
    pub min_obstacle_clearance: f64,
    /// Sensing radius R_s (miles).
    pub sensing_radius: f64,
    /// How many cover circles the plan has.
    pub cover_circles: usize,
    /// Every plan of section 7.2 within the UAVs' turn-rate and speed limits, and the smallest
    /// margin (planning under `avoid.limits` only; issue 18).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub feasible: Option<PlanFeasibility>,
}

/// Whether every plan was within the limits, and the smallest margin (the AUV's names).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PlanFeasibility {
    /// Every plan within the limits.
    pub feasible: bool,
    /// The smallest margin over the plans.
    pub margin: f64,
    /// Plans checked.
    pub plans: usize,
    /// Plans beyond the limits.
    pub infeasible: usize,
    /// Legs flown in a longer time than the mission gave them, to fit the limits
    /// (`avoid.limits.max_stretch`).
    pub stretched: usize,
}

/// max_i ‖ζ_i‖ at the start, at the end and at its largest (miles).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FormationErrorResults {
    /// At t = 0.
    pub initial: f64,
    /// At the end.
    #[serde(rename = "final")]
    pub final_: f64,
    /// Largest over the run.
    pub max: f64,
}

/// The formation scenes' results (section 7.3).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UavFormationResults {
    /// How many UAVs flew, over all groups.
    pub uav_count: usize,
    /// The formation error over all groups.
    pub formation_error: FormationErrorResults,
    /// The envelope radius r (miles).
    pub uav_radius: f64,
    /// Least distance between two UAVs of any groups (miles).
    pub min_separation: f64,
    /// Least clearance to an obstacle (miles; `null` without obstacles).
    pub min_obstacle_clearance: f64,
    /// The same figures per group, by name.
    pub groups: BTreeMap<String, GroupResults>,
    /// Sensing links lost over the run, all groups (issue 18; lossy links only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub links_dropped: Option<u64>,
    /// (UAV, period) pairs whose (v, ω) the limits clamped, all groups (limits on only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub limit_violations: Option<u64>,
    /// The sensing noise's seed of the first group with noise (issue 18; noise on only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub noise_seed: Option<u64>,
    /// Where the collision avoidance first failed, over all groups (issue 18, chapter 8's
    /// challenges 1–3; absent when it never did).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub avoidance_failure: Option<AvoidanceFailure>,
}

/// The first step of a run that ended with two UAV envelopes overlapping or one reaching into an
/// obstacle, and how many did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AvoidanceFailure {
    /// The group it happened in.
    pub group: String,
    /// When, s.
    pub t: f64,
    /// `separation` (two UAVs) or `clearance` (a UAV and an obstacle).
    pub kind: BreachKind,
    /// The UAVs, 0-based in the group (the UAV twice for an obstacle).
    pub uavs: [usize; 2],
    /// The obstacle, 0-based (static ones first, then the moving ones).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub obstacle: Option<usize>,
    /// Where, miles.
    pub at: [f64; 2],
    /// How deep, miles: 2r − separation, or −clearance.
    pub depth: f64,
    /// Steps that ended in a breach, all groups.
    pub steps: u64,
}

/// One formation group's figures.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GroupResults {
    /// How many UAVs the group has.
    pub uav_count: usize,
    /// Its formation error.
    pub formation_error: FormationErrorResults,
    /// Least distance between two of its UAVs (miles).
    pub min_separation: f64,
    /// Its least clearance to an obstacle (miles; `null` without obstacles).
    pub min_obstacle_clearance: f64,
    /// Its sensing links lost over the run (lossy links only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub links_dropped: Option<u64>,
    /// Its (UAV, period) pairs whose law the limits clamped (limits on only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub limit_violations: Option<u64>,
    /// Its sensing noise's seed (noise on only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub noise_seed: Option<u64>,
}
