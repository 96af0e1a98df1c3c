//! What `run --json` reports for the chapter-6 scenes.

use serde::Serialize;

use super::{Auv, ObstacleSpec};
use crate::sim::robust::ekf::chi2_bounds;
use crate::sim::robust::ErrorStats;
use crate::sim::world::ObstacleId;

/// The chapter-6 scene's results.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct AuvResults {
    /// Every plan made, in time order.
    pub plans: Vec<PlanResult>,
    /// Least clearance below the vehicle to any hill along the path (m; infinite, written `null`,
    /// without hills).
    pub min_clearance: f64,
    /// Steps spent inside an obstacle.
    pub collisions: usize,
    /// Least depth reached (m).
    pub min_depth: f64,
    /// Greatest depth reached (m).
    pub max_depth: f64,
    /// Distance from the goal at the end (m).
    pub final_error: f64,
    /// Every obstacle sensed, in time order.
    pub sensed: Vec<SensedResult>,
    /// What the mission could not do (failed replans).
    pub events: Vec<EventResult>,
    /// The NPS AUV II's tracking figures (tracking scenes only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tracking: Option<TrackingResults>,
    /// Every plan within the actuator limits, and the smallest margin (constraint-aware planning
    /// only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub feasible: Option<FeasibleSummary>,
    /// The seed of the sensor noise (`[noise]` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub noise_seed: Option<u64>,
    /// The navigation filter's position error |p̂ − p| over the run, m (`[noise]` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub estimation_error: Option<ErrorStats>,
    /// Fraction of the steps whose NEES lies within the 95 % χ² bounds (6 dof) (`[noise]` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nees_within_bounds: Option<f64>,
}

/// Whether every plan of the run was feasible, and the smallest margin.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FeasibleSummary {
    /// Every plan within the limits.
    pub feasible: bool,
    /// The smallest margin over the plans.
    pub margin: f64,
}

/// One plan of the mission.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanResult {
    /// When it was made (s).
    pub t: f64,
    /// Its b4 of (6.2.2).
    pub b4: f64,
    /// Its c4 of (6.2.3).
    pub c4: f64,
    /// `"optimal"`, `"suboptimal"`, `"depth_adjusted"` or `"limit_adjusted"`.
    pub kind: &'static str,
    /// Why it was made and how it was chosen.
    pub reason: String,
    /// What the actuators make of it (constraint-aware planning only, issue 18).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub feasible: Option<FeasibleResult>,
}

/// Whether the vehicle can fly a plan: the feedforward against the limits (issue 18).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FeasibleResult {
    /// Within `authority × limit` everywhere along the plan.
    pub feasible: bool,
    /// The smallest `(authority · limit − |needed|)/limit` (< 0: infeasible by that fraction).
    pub margin: f64,
    /// Where, s.
    pub t: f64,
    /// Which input.
    pub input: &'static str,
    /// What it needs there (N or rad).
    pub needed: f64,
    /// Its limit (N or rad).
    pub limit: f64,
}

/// One obstacle sensed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SensedResult {
    /// Its index in the scene's `obstacles`.
    pub obstacle: Option<usize>,
    /// When it was first sensed or known (s).
    pub t: f64,
    /// Known before the start.
    pub a_priori: bool,
    /// When it forced a replan (s), if it did.
    pub forced_replan: Option<f64>,
}

/// Something the mission could not do.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EventResult {
    /// When (s).
    pub t: f64,
    /// What, in words.
    pub what: String,
}

/// How the NPS AUV II tracked the plans (section 6.4.3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TrackingResults {
    /// Distance from the plan at the end (m).
    pub final_position_error: Option<f64>,
    /// Largest distance from the plan (m).
    pub max_position_error: f64,
    /// Every commanded input within its limits.
    pub inputs_within_limits: bool,
    /// Fraction of the steps with an input at its limit.
    pub fraction_of_steps_at_a_limit: f64,
}

impl Auv {
    /// The run's results (after `simulate`; empty lists before).
    pub fn typed_results(&self) -> AuvResults {
        let Some(r) = &self.result else { return AuvResults::default() };
        let m = &r.metrics;
        let tracking = match (&self.tracking, self.run.signal("error")) {
            (Some(tr), Some(e)) => {
                let fin = tr.vehicle.fin_max;
                let within = self.samples.iter().all(|s| {
                    let a = &s.inputs;
                    a.rudder.abs() <= fin
                        && a.stern.abs() <= fin
                        && a.bow.abs() <= fin
                        && a.thrust <= tr.vehicle.thrust_max
                        && a.thrust >= tr.vehicle.thrust_min
                });
                let sat = self.samples.iter().filter(|s| s.saturation.any()).count();
                Some(TrackingResults {
                    final_position_error: e.values.last().copied(),
                    max_position_error: e.values.iter().cloned().fold(0.0, f64::max),
                    inputs_within_limits: within,
                    fraction_of_steps_at_a_limit: sat as f64 / self.samples.len().max(1) as f64,
                })
            }
            _ => None,
        };
        AuvResults {
            plans: r
                .plans
                .iter()
                .map(|p| PlanResult {
                    t: p.t,
                    b4: p.b4,
                    c4: p.c4,
                    kind: p.kind.as_str(),
                    reason: p.reason.clone(),
                    feasible: p.plan.feasibility.map(|f| FeasibleResult {
                        feasible: f.feasible(),
                        margin: f.margin,
                        t: f.t,
                        input: f.input,
                        needed: f.needed,
                        limit: f.limit,
                    }),
                })
                .collect(),
            min_clearance: m.min_clearance,
            collisions: m.collisions,
            min_depth: m.min_depth,
            max_depth: m.max_depth,
            final_error: m.final_error,
            sensed: r
                .sensed
                .iter()
                .map(|s| SensedResult {
                    obstacle: self.file_index(s.obstacle),
                    t: s.t,
                    a_priori: s.a_priori,
                    forced_replan: s.forced_replan,
                })
                .collect(),
            events: r.events.iter().map(|e| EventResult { t: e.t, what: e.what.clone() }).collect(),
            tracking,
            noise_seed: self.imperfections.noise.map(|n| n.seed),
            estimation_error: self
                .imperfections
                .noise
                .map(|_| ErrorStats::of(self.samples.iter().filter_map(|s| s.nav).map(|n| n.position_error))),
            nees_within_bounds: self.imperfections.noise.map(|_| {
                let (lo, hi) = chi2_bounds(6);
                let nav = self.samples.iter().filter_map(|s| s.nav);
                let inside = nav.clone().filter(|n| n.nees >= lo && n.nees <= hi).count();
                inside as f64 / nav.count().max(1) as f64
            }),
            feasible: r.plans.iter().filter_map(|p| p.plan.feasibility).fold(
                None,
                |acc: Option<FeasibleSummary>, f| {
                    let margin = acc.map_or(f.margin, |a| a.margin.min(f.margin));
                    Some(FeasibleSummary { feasible: margin > 0.0, margin })
                },
            ),
        }
    }

    pub(super) fn file_index(&self, id: ObstacleId) -> Option<usize> {
        let (mut h, mut s) = (0, 0);
        for (k, o) in self.obstacles.iter().enumerate() {
            match o {
                ObstacleSpec::Hill(_) => {
                    if id == ObstacleId::Hill(h) {
                        return Some(k);
                    }
                    h += 1;
                }
                ObstacleSpec::Sphere(_) => {
                    if id == ObstacleId::Sphere(s) {
                        return Some(k);
                    }
                    s += 1;
                }
            }
        }
        None
    }
}
