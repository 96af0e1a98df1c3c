//! Plans the vehicle can fly (chapter 8, challenge 1; issue 18): what the planner asks of a judge
//! that knows the vehicle's actuators ([`PlanCheck`]), and the answer ([`Feasibility`]).
//!
//! Section 6.2 picks the collision-free `(b4, c4)` of least J; nothing in it knows that the
//! vehicle's planes stop at ±20°. With a [`PlanCheck`] the search of [`plan_within`] goes on past a
//! collision-free candidate inside the depth strip until one is also *feasible*: the inputs the
//! tracker's feedforward needs along it stay within a fraction (the authority) of every limit.
//! The judge lives beside the vehicle (`control::auv_tracking::ActuatorCheck`): the planner only
//! asks, so it imports no controller.
//!
//! [`plan_within`]: super::plan_within

use serde::Serialize;

use super::depth::DepthStrip;
use super::family::{Family, PiCoefficients};
use super::params::AuvPlanParams;
use super::trajectory::{Plan, PlanKind};

/// How well a plan fits the vehicle's actuators.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Feasibility {
    /// The smallest `(authority · limit − |needed|) / limit` over the plan and the inputs: > 0
    /// feasible, < 0 over the allowed part of a limit by that fraction of it. For a rejected
    /// candidate it may be the value at the first violation found (an upper bound of the true
    /// minimum); the planner evaluates the plan it returns in full.
    pub margin: f64,
    /// Where the margin is smallest (or the first violation), s.
    pub t: f64,
    /// Which input (`"T"`, `"delta_r"`, `"delta_s"`).
    pub input: &'static str,
    /// What that input needs there (N or rad).
    pub needed: f64,
    /// Its limit there (N or rad), before the authority.
    pub limit: f64,
}

impl Feasibility {
    /// True when the plan is within the allowed part of every limit.
    pub fn feasible(&self) -> bool {
        self.margin > 0.0
    }
}

impl std::fmt::Display for Feasibility {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (scale, unit) = if self.input == "T" { (1e-3, "kN") } else { (180.0 / std::f64::consts::PI, "°") };
        write!(
            f,
            "margin {:+.1} % ({} needs {:.1}{unit} of {:.1}{unit} at t = {:.2} s)",
            100.0 * self.margin,
            self.input,
            self.needed * scale,
            self.limit * scale,
            self.t
        )
    }
}

/// A judge of whether the vehicle can fly a plan.
pub trait PlanCheck {
    /// The plan's [`Feasibility`]. With `full` false the check may stop at the first violation
    /// (the search's rejections) but must return the full margin of a plan it accepts; with
    /// `full` true it evaluates the whole plan.
    fn check(&self, plan: &Plan, full: bool) -> Feasibility;
    /// Contour levels the feasibility stage tries past the first collision-free candidate inside
    /// the depth strip (each 1.25 times as far beyond it as the one before) before it gives up and
    /// returns that candidate marked infeasible.
    fn max_levels(&self) -> usize;
}

/// `plan` with its feasibility `f` recorded, and said in its reason.
pub(super) fn with_feasibility(mut plan: Plan, f: Feasibility) -> Plan {
    plan.reason =
        format!("{}; {} the actuator limits ({f})", plan.reason, if f.feasible() { "within" } else { "beyond" });
    plan.feasibility = Some(f);
    plan
}

/// Growth of the feasibility stage's levels: level k lies `δ (G^k − 1)/(G − 1)` beyond the first.
const LEVEL_GROWTH: f64 = 1.25;
/// Halvings of the bracket between the last infeasible level and the first feasible one.
const BISECTIONS: usize = 5;
/// Angles per level of the feasibility stage (every 5°).
const STAGE_ANGLES: usize = 72;

/// The search's second stage (issue 18): from the contour level `J − J* = l0` of the first
/// collision-free plan inside the strip, which the vehicle cannot fly, outwards on levels that
/// grow geometrically, [`STAGE_ANGLES`] angles each, to the first level holding an admissible
/// (collision-free, inside the strip) candidate the check accepts; then the bracket between the
/// last level without one and that level is halved [`BISECTIONS`] times. The plan returned is
/// the first feasible candidate (in angle order) on the lowest level found so: a feasible plan
/// within a few per cent of the least J among the feasible ones on these angles (the feasible
/// set's boundary need not be convex, so bisection cannot promise the least). Checking all 360
/// angles of every contour, as the collision search does, cost 150 ms here; this stage ~5 ms.
pub(super) struct FeasibleStage<'a> {
    /// The judge.
    pub check: &'a dyn PlanCheck,
    /// The family.
    pub family: &'a Family,
    /// Its performance index.
    pub pi: PiCoefficients,
    /// The depth strip.
    pub strip: DepthStrip,
    /// The planner's tuning (δ, roll gain).
    pub params: &'a AuvPlanParams,
}

impl FeasibleStage<'_> {
    /// The first candidate on level `level` (J − J*) that is admissible and feasible, with its
    /// (full) feasibility; the largest first-violation margin seen on the level otherwise.
    fn on_level(
        &self,
        level: f64,
        admissible: &mut dyn FnMut(f64, f64) -> bool,
        best: &mut Option<Feasibility>,
    ) -> Option<(f64, f64, Feasibility)> {
        for j in 0..STAGE_ANGLES {
            let alpha = std::f64::consts::TAU * j as f64 / STAGE_ANGLES as f64;
            let (b4, c4) = self.pi.contour_point(level, alpha);
            if !admissible(b4, c4) {
                continue;
            }
            let plan = self.member(b4, c4, PlanKind::LimitAdjusted, String::new());
            // A candidate that passes has been checked at every sample: its margin is the full one.
            let f = self.check.check(&plan, false);
            if f.feasible() {
                return Some((b4, c4, f));
            }
            if best.is_none_or(|b| f.margin > b.margin) {
                *best = Some(f);
            }
        }
        None
    }

    fn member(&self, b4: f64, c4: f64, kind: PlanKind, reason: String) -> Plan {
        let (fam, pi) = (self.family.clone(), self.pi);
        Plan::from_family_with_pi(fam, pi, b4, c4, kind, reason, self.strip, self.params.roll_gain)
    }

    /// Stage 2 from `first`, the infeasible plan at `l0` (module docs of [`FeasibleStage`]).
    pub(super) fn search(
        &self,
        first: Plan,
        l0: f64,
        why_not_optimal: &str,
        admissible: &mut dyn FnMut(f64, f64) -> bool,
    ) -> Plan {
        let delta = self.params.delta;
        let mut best = None;
        let (mut lo, mut found) = (l0, None);
        let mut step = delta;
        for _ in 0..self.check.max_levels() {
            let level = lo + step;
            if let Some(hit) = self.on_level(level, admissible, &mut best) {
                found = Some((level, hit));
                break;
            }
            lo = level;
            step *= LEVEL_GROWTH;
        }
        let Some((mut hi, mut hit)) = found else {
            let mut plan = first;
            let seen = best.map_or(String::new(), |b| format!(" (the best candidate seen: {b})"));
            plan.reason = format!(
                "{}; no collision-free point inside the depth strip is within the actuator limits up to \
                 J = J* + {lo:.4e} m³{seen}",
                plan.reason
            );
            return plan;
        };
        for _ in 0..BISECTIONS {
            let mid = 0.5 * (lo + hi);
            match self.on_level(mid, admissible, &mut best) {
                Some(h) => {
                    hi = mid;
                    hit = h;
                }
                None => lo = mid,
            }
        }
        let (b4, c4, f) = hit;
        let first_too =
            if l0 > 0.0 { "; the first collision-free point inside the depth strip is beyond them too" } else { "" };
        let reason = format!(
            "{why_not_optimal}{first_too}; a point within them on J = J* + {hi:.4e} m³ (levels growing \
             ×{LEVEL_GROWTH} from J* + {l0:.4e} m³, {STAGE_ANGLES} angles each, the bracket halved {BISECTIONS} times)"
        );
        with_feasibility(self.member(b4, c4, PlanKind::LimitAdjusted, reason), f)
    }
}
