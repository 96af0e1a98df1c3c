//! Section 7.2.2: the avoidance condition (7.2.7) for moving circular obstacles (Fig. 7.3) as
//! forbidden intervals of a4, the admissible a4 nearest the preferred one, and the mission-time
//! extension of Theorem 12 when the goal is occupied.

use super::feasibility::{feasible_a4, TurnLimits, UavFeasibility};
use super::path::{cubic, PlanFrame, PolyPlan, UavState};
use crate::sim::math::interval::merge_intervals;
use crate::sim::params::{choose, ParamMeta, ParamVisitor, Tunable};
use crate::sim::uav::Vec2;
use crate::sim::SimError;

/// A moving circular obstacle of Fig. 7.3: centre at the reference time, constant velocity.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MovingDisc {
    /// Centre x at t = 0 (or at the planning instant, see [`MovingDisc::at`]), miles.
    pub x: f64,
    /// Centre y, miles.
    pub y: f64,
    /// Velocity v_{o,x}, miles/s.
    pub vx: f64,
    /// Velocity v_{o,y}, miles/s.
    pub vy: f64,
    /// Radius R, miles.
    pub radius: f64,
}

impl Default for MovingDisc {
    fn default() -> Self {
        MovingDisc { x: 0.0, y: 0.0, vx: 0.0, vy: 0.0, radius: 1.0 }
    }
}

impl MovingDisc {
    /// Centre at time `t` (constant velocity from t = 0).
    pub fn at(&self, t: f64) -> Vec2 {
        [self.x + self.vx * t, self.y + self.vy * t]
    }
}

/// Tuning of the obstacle-avoiding planner of section 7.2.2.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AvoidParams {
    /// UAV envelope radius r of Fig. 7.3, miles.
    pub uav_radius: f64,
    /// Extra clearance added to r + R in (7.2.5), miles (covers the gaps between samples).
    pub margin: f64,
    /// Sample times τ on [0, T − kT_s] at which (7.2.7) is imposed.
    pub samples: usize,
    /// Replanning period T_s of section 7.2.2, s.
    pub replan_period: f64,
    /// Most extensions of the mission time by T_s when the goal is occupied (Theorem 12).
    pub max_extensions: usize,
    /// Axes of y = f(x).
    pub frame: PlanFrame,
    /// The UAV's turn-rate and speed limits the plan must respect (issue 18): the pick of (7.2.7)
    /// is checked and, when it needs more, the nearest admissible a4 within them is flown
    /// ([`super::feasibility`]); absent: the text's planner.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub limits: Option<TurnLimits>,
}

impl Default for AvoidParams {
    fn default() -> Self {
        AvoidParams {
            uav_radius: 0.25,
            margin: 0.1,
            samples: 80,
            replan_period: 10.0,
            max_extensions: 50,
            frame: PlanFrame::Chord,
            limits: None,
        }
    }
}

impl Tunable for AvoidParams {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        v.real(
            ParamMeta::positive("uav_radius", "mi", 0.0, 100.0, "UAV envelope radius r (Fig. 7.3)"),
            &mut self.uav_radius,
        );
        v.real(ParamMeta::new("margin", "mi", 0.0, 100.0, "extra clearance on r + R in (7.2.5)"), &mut self.margin);
        v.integer(ParamMeta::new("samples", "", 2.0, 1e5, "sample times of (7.2.7)"), &mut self.samples);
        v.real(ParamMeta::positive("replan_period", "s", 0.0, 1e5, "replanning period T_s"), &mut self.replan_period);
        v.integer(
            ParamMeta::new("max_extensions", "", 0.0, 1e5, "most T_s extensions (Theorem 12)"),
            &mut self.max_extensions,
        );
        choose(
            v,
            ParamMeta::new("frame", "", 0.0, 0.0, "axes of y = f(x) (7.2.1)"),
            &[("chord", PlanFrame::Chord), ("world", PlanFrame::World)],
            &mut self.frame,
        );
        if let Some(l) = &mut self.limits {
            v.begin_group("limits");
            l.visit(v);
            v.end_group();
        }
    }
}

/// What (7.2.7) left of the a4 line, and the pick.
#[derive(Debug, Clone, PartialEq)]
pub struct A4Choice {
    /// The chosen a4: the admissible value nearest to the preferred one.
    pub a4: f64,
    /// The forbidden open intervals of a4, one per run of consecutive violated samples of a
    /// disc, unsorted and possibly overlapping ([`A4Choice::merged`] merges them).
    pub forbidden: Vec<(f64, f64)>,
}

impl A4Choice {
    /// The forbidden intervals merged (touching ones too), increasing.
    pub fn merged(&self) -> Vec<(f64, f64)> {
        merge_intervals(self.forbidden.clone())
    }
}

/// The admissible a4 nearest to `preferred` among the forbidden intervals `iv`: `preferred`
/// itself unless it lies strictly inside the hull of the intervals that overlap or touch one
/// another around it (the merged interval of [`merge_intervals`] that holds it), else that
/// hull's nearer edge. The same pick as merging everything first, without the sort: the hull is
/// grown from the intervals that hold `preferred` until no interval touches it from outside.
pub fn nearest_admissible(iv: &[(f64, f64)], preferred: f64) -> f64 {
    let (mut lo, mut hi) = (preferred, preferred);
    let mut any = false;
    loop {
        let mut grew = false;
        for &(a, b) in iv {
            if a <= hi && b >= lo && (!any || a < lo || b > hi) {
                lo = lo.min(a);
                hi = hi.max(b);
                any = true;
                grew = true;
            }
        }
        if !grew {
            break;
        }
    }
    if any && lo < preferred && preferred < hi {
        // Nearest edge of the interval that holds the preferred value (edges are admissible).
        if preferred - lo <= hi - preferred {
            lo
        } else {
            hi
        }
    } else {
        preferred
    }
}

/// Why (7.2.7) has no solution for any a4.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Blocked {
    /// An obstacle covers the start (τ = 0, w = 0): nothing can be done.
    Start,
    /// An obstacle covers the goal at the final time (τ = T, w = 0): extend T (Theorem 12).
    Goal,
}

/// Solves (7.2.7) for every disc and sample time τ_j: `g2 a4² + g1 a4 + g0 ≥ 0` with
/// g2 = w², g1 = 2 w c, g0 = c² + Δx² − (r + R)², where `c = p3(x) − y_o − v_{o,y} τ` and
/// `Δx = x − x_o − v_{o,x} τ` (the printed `y_k`, `x_k` in g1, g0 are the obstacle's centre
/// y_o^k, x_o^k). Each violated sample forbids the open interval between the roots, i.e.
/// `|c + a4 w| < √((r+R)² − Δx²)`; the pick is the admissible a4 nearest to `preferred`.
/// `discs` are given at the plan's start time t0 (their centres then, constant velocity).
pub fn solve_a4(plan: &PolyPlan, discs: &[MovingDisc], p: &AvoidParams, preferred: f64) -> Result<A4Choice, Blocked> {
    let big_t = plan.tf - plan.t0;
    let n = p.samples.max(2);
    let mut forbidden: Vec<(f64, f64)> = Vec::new();
    // x(t) runs monotonically from x0 to xf (a plan whose ẋ changes sign is refused), so a disc
    // whose x stays farther than ρ from [x0, xf] over the leg gives no constraint at any sample:
    // skipped before sampling (the same intervals, far fewer evaluations among many discs).
    let (x_lo, x_hi) = (plan.x0.min(plan.xf), plan.x0.max(plan.xf));
    // The plan at the sample times (τ, x(τ), the a4-free y and the a4 weight w there), the same
    // for every disc: evaluated once, when the first disc needs them.
    let mut samples: Vec<(f64, f64, f64, f64)> = Vec::new();
    for d in discs {
        let rho = p.uav_radius + d.radius + p.margin;
        let c0 = plan.to_plan([d.x, d.y]);
        let vo = plan.to_plan_vec([d.vx, d.vy]);
        let (xa, xb) = (c0[0], c0[0] + vo[0] * big_t);
        if xa.max(xb) <= x_lo - rho || xa.min(xb) >= x_hi + rho {
            continue;
        }
        if samples.is_empty() {
            samples.extend((0..=n).map(|j| {
                let tau = big_t * j as f64 / n as f64;
                let x = plan.x_at(plan.t0 + tau);
                (tau, x, cubic(&plan.c, x - plan.x0).0, plan.w(x).0)
            }));
        }
        // A static disc (a polygon's edge) constrains only the samples with |x − x_o| < ρ: with x
        // monotone in τ, a contiguous run found by bisection (one sample of slack each side, for
        // rounding; the test below still decides each sample).
        let range = if vo == [0.0, 0.0] {
            let xo = c0[0];
            let (lo, hi) = if plan.xf >= plan.x0 {
                (samples.partition_point(|s| s.1 <= xo - rho), samples.partition_point(|s| s.1 < xo + rho))
            } else {
                (samples.partition_point(|s| s.1 >= xo + rho), samples.partition_point(|s| s.1 > xo - rho))
            };
            let start = lo.saturating_sub(1);
            start..(hi + 1).min(samples.len()).max(start)
        } else {
            0..samples.len()
        };
        // One disc's intervals at consecutive samples mostly overlap: kept as a running union
        // (the pick is the same), so that far fewer are kept.
        let mut run: Option<(f64, f64)> = None;
        for (j, &(tau, x, y_free, w)) in samples.iter().enumerate().take(range.end).skip(range.start) {
            let xo = c0[0] + vo[0] * tau;
            let yo = c0[1] + vo[1] * tau;
            let dx = x - xo;
            let s2 = rho * rho - dx * dx;
            if s2 <= 0.0 {
                continue;
            }
            let s = s2.sqrt();
            let c = y_free - yo;
            // w is 0 only at the end points (to rounding): then a4 has no effect (Theorem 12).
            // The start is where the UAV already is: it is blocked only where the envelopes
            // overlap (r + R), not within the margin, which covers the gaps between samples (a
            // flown plan whose a4 sits on an interval's end passes within it between samples, and
            // a replan made there must not stop the flight).
            if w <= 1e-12 * (plan.xf - plan.x0).powi(4) {
                let blocked = if j == 0 { c.hypot(dx) < rho - p.margin } else { c.abs() < s };
                if blocked {
                    return Err(if j == 0 { Blocked::Start } else { Blocked::Goal });
                }
                continue;
            }
            let iv = ((-s - c) / w, (s - c) / w);
            run = match run {
                Some(r) if iv.0 <= r.1 && iv.1 >= r.0 => Some((r.0.min(iv.0), r.1.max(iv.1))),
                Some(r) => {
                    forbidden.push(r);
                    Some(iv)
                }
                None => Some(iv),
            };
        }
        forbidden.extend(run);
    }
    Ok(A4Choice { a4: nearest_admissible(&forbidden, preferred), forbidden })
}

/// The first of the longer leg times `t0 + (tf − t0)(1 + j (s − 1)/k)`, j = 1..k, at which an
/// admissible a4 fits `lim` ([`super::feasibility`]'s module docs: stretching the leg's time),
/// with its feasibility's `stretch`; None when none does (or the goal is occupied at each).
fn stretched(
    start: &UavState,
    goal: &UavState,
    t0: f64,
    tf: f64,
    discs: &[MovingDisc],
    p: &AvoidParams,
    lim: &TurnLimits,
) -> Option<PolyPlan> {
    if lim.max_stretch <= 1.0 {
        return None;
    }
    let k = lim.stretch_steps.max(1);
    (1..=k).find_map(|j| {
        let stretch = 1.0 + (lim.max_stretch - 1.0) * j as f64 / k as f64;
        let plan = PolyPlan::new(start, goal, t0, t0 + (tf - t0) * stretch, 0.0, p.frame).ok()?;
        let choice = solve_a4(&plan, discs, p, 0.0).ok()?;
        let (planned, f) = within_limits(&plan, &choice, lim);
        f.feasible().then_some(PolyPlan { feasibility: Some(UavFeasibility { stretch, ..f }), ..planned })
    })
}

/// `plan` with the a4 to fly under `lim` among `choice`'s admissible ones ([`feasible_a4`]), and
/// its feasibility (also on the plan).
fn within_limits(plan: &PolyPlan, choice: &A4Choice, lim: &TurnLimits) -> (PolyPlan, UavFeasibility) {
    let (a4, f) = feasible_a4(plan, &choice.forbidden, choice.a4, lim);
    (PolyPlan { feasibility: Some(f), ..plan.with_a4(a4) }, f)
}

/// Plans one leg avoiding `discs` (centres at `t0`): the admissible a4 nearest to 0 from (7.2.7);
/// when the goal is occupied at `tf`, `tf` grows by T_s until it is free (Theorem 12). Under
/// limits, where no a4 fits them, the leg's time is stretched (`stretched`; the pick of (7.2.7)
/// at `tf`, marked infeasible, where no stretch helps either).
pub fn plan_avoiding(
    start: &UavState,
    goal: &UavState,
    t0: f64,
    tf: f64,
    discs: &[MovingDisc],
    p: &AvoidParams,
) -> Result<PolyPlan, SimError> {
    let mut tf_k = tf;
    for _ in 0..=p.max_extensions {
        let plan = PolyPlan::new(start, goal, t0, tf_k, 0.0, p.frame)?;
        match solve_a4(&plan, discs, p, 0.0) {
            Ok(choice) => {
                let Some(lim) = &p.limits else { return Ok(plan.with_a4(choice.a4)) };
                let (picked, f) = within_limits(&plan, &choice, lim);
                if f.feasible() {
                    return Ok(picked);
                }
                return Ok(stretched(start, goal, t0, tf_k, discs, p, lim).unwrap_or(picked));
            }
            Err(Blocked::Start) => {
                return Err(SimError::NoSolution(format!(
                    "(7.2.7): an obstacle covers the start ({}, {}) at t = {t0}",
                    start.x, start.y
                )))
            }
            Err(Blocked::Goal) => tf_k += p.replan_period,
        }
    }
    Err(SimError::NoSolution(format!(
        "(7.2.7): the goal ({}, {}) stays occupied through t = {tf_k} ({} extensions by T_s, Theorem 12)",
        goal.x, goal.y, p.max_extensions
    )))
}
