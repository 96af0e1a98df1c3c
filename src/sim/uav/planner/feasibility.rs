//! Plans the UAV can fly (chapter 8, challenge 1: "a UAV cannot fly backward or even too slow";
//! issue 18): the turn-rate and speed limits a plan of section 7.2 is checked against
//! ([`TurnLimits`]), the answer ([`UavFeasibility`], the pattern and the JSON names of the AUV's
//! [`crate::sim::plan::auv_poly::Feasibility`]), and the pick of a feasible a4 ([`feasible_a4`]).
//!
//! Section 7.2 picks the admissible a4 nearest to 0 (7.2.7); nothing in it knows that the UAV
//! turns at most ω_max and flies at least v_min. The controls of a plan are (7.2.3):
//! v = √(ẋ² + ẏ²), ω = (ÿẋ − ẏẍ)/(ẋ² + ẏ²). With limits on, the planner checks the plan it picks
//! and, when it needs more, walks outwards from that a4 over the admissible a4 (outside every
//! forbidden interval) to the nearest one within the limits; where none is within
//! [`TurnLimits::search_span`], it keeps the collision-free pick and marks it infeasible with
//! the margin by which it fails.
//!
//! **Stretching the leg's time** (the "and, where the scene allows, the mission time T").
//! Where no a4 fits the limits at the leg's time T, the planner tries longer times
//! `T (1 + j (s − 1)/k)`, j = 1..k (`s` = [`TurnLimits::max_stretch`], `k` =
//! [`TurnLimits::stretch_steps`]), each with its own (7.2.7) and a4 search, and flies the first
//! that fits ([`UavFeasibility::stretch`] says by how much). It helps where the limit binds inside
//! the leg: y = f(x) does not depend on T, so ω = f″ẋ³/v² of (7.2.3) at the ends (where v is the
//! boundary speed) does not either, while inside the leg a slower ẋ turns the UAV slower. Only a leg's
//! first plan stretches; its replans keep the (stretched) arrival time, so a leg's time grows at
//! most by the factor s.
//!
//! **The check.** (v, ω) are sampled at `samples` equal times of the leg and the least margin
//! is refined by golden-section search on the two intervals beside the worst sample, so that a
//! peak between samples is found (a test flies every plan reported feasible within its limits).

use super::path::PolyPlan;
use crate::sim::params::{ParamMeta, ParamVisitor, Tunable};

/// The UAV's limits a plan must respect.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TurnLimits {
    /// Largest |ω|, rad/s.
    pub omega_max: f64,
    /// Least speed v (no hovering, no backward flight), mi/s (0: none).
    pub v_min: f64,
    /// Sample times of the check along a leg.
    pub samples: usize,
    /// Candidates tried on each side of the collision-free pick.
    pub candidates: usize,
    /// How far from the pick the search goes, as the largest lateral offset of the path at
    /// mid-leg in chord lengths (a4 · (L/2)⁴ / L).
    pub search_span: f64,
    /// Largest factor by which a leg's time may grow to fit the limits (1: the time the mission
    /// gives it, as in the text; module docs).
    pub max_stretch: f64,
    /// Longer times tried, equally spaced up to [`TurnLimits::max_stretch`].
    pub stretch_steps: usize,
}

impl Default for TurnLimits {
    fn default() -> Self {
        TurnLimits {
            omega_max: 0.05,
            v_min: 0.02,
            samples: 200,
            candidates: 100,
            search_span: 1.0,
            max_stretch: 2.0,
            stretch_steps: 10,
        }
    }
}

impl Tunable for TurnLimits {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        v.real(
            ParamMeta::positive("omega_max", "rad/s", 0.0, 1e3, "largest turn rate |ω| of a plan"),
            &mut self.omega_max,
        );
        v.real(ParamMeta::new("v_min", "mi/s", 0.0, 100.0, "least speed of a plan (0: none)"), &mut self.v_min);
        v.integer(ParamMeta::new("samples", "", 2.0, 1e5, "sample times of the check"), &mut self.samples);
        v.integer(
            ParamMeta::new("candidates", "", 0.0, 1e4, "a4 tried on each side of the pick"),
            &mut self.candidates,
        );
        v.real(
            ParamMeta::positive("search_span", "", 0.0, 100.0, "farthest lateral offset tried, in chord lengths"),
            &mut self.search_span,
        );
        v.real(
            ParamMeta::new("max_stretch", "", 1.0, 100.0, "largest factor on a leg's time to fit the limits (1: none)"),
            &mut self.max_stretch,
        );
        v.integer(
            ParamMeta::new("stretch_steps", "", 1.0, 1e3, "longer leg times tried up to max_stretch"),
            &mut self.stretch_steps,
        );
    }
}

/// How well a plan fits the UAV's limits (the AUV's `Feasibility` for the UAV).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct UavFeasibility {
    /// The smallest `(limit − |needed|)/limit` (ω) or `(v − v_min)/v_min` (v) over the leg: > 0
    /// feasible, < 0 over a limit by that fraction of it.
    pub margin: f64,
    /// Where it is smallest, s.
    pub t: f64,
    /// Which input (`"omega"` or `"v"`).
    pub input: &'static str,
    /// What the plan needs there (rad/s or mi/s).
    pub needed: f64,
    /// The limit there.
    pub limit: f64,
    /// The leg's time over the one the mission gave it (1: as given; > 1: stretched to fit the
    /// limits, module docs).
    pub stretch: f64,
}

impl UavFeasibility {
    /// True when the plan is within every limit.
    pub fn feasible(&self) -> bool {
        self.margin > 0.0
    }
}

impl std::fmt::Display for UavFeasibility {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let unit = if self.input == "omega" { "rad/s" } else { "mi/s" };
        write!(
            f,
            "margin {:+.1} % ({} needs {:.4} {unit} of {:.4} {unit} at t = {:.1} s)",
            100.0 * self.margin,
            if self.input == "omega" { "|ω|" } else { "v" },
            self.needed,
            self.limit,
            self.t
        )?;
        if self.stretch > 1.0 {
            write!(f, ", leg time ×{:.2}", self.stretch)?;
        }
        Ok(())
    }
}

/// The margin at time `t` and which input sets it.
fn margin_at(plan: &PolyPlan, lim: &TurnLimits, t: f64) -> UavFeasibility {
    let (v, w) = plan.controls(t);
    let mw = (lim.omega_max - w.abs()) / lim.omega_max;
    let omega = UavFeasibility { margin: mw, t, input: "omega", needed: w.abs(), limit: lim.omega_max, stretch: 1.0 };
    if lim.v_min > 0.0 {
        let mv = (v - lim.v_min) / lim.v_min;
        if mv < mw {
            return UavFeasibility { margin: mv, t, input: "v", needed: v, limit: lim.v_min, stretch: 1.0 };
        }
    }
    omega
}

/// The plan's [`UavFeasibility`] against `lim` (module docs: samples, then the worst refined).
pub fn check(plan: &PolyPlan, lim: &TurnLimits) -> UavFeasibility {
    check_with(plan, lim, true)
}

/// [`check`]; with `full` false it stops at the first sample beyond a limit (the margin there, an
/// upper bound of the plan's: the search's quick rejection).
fn check_with(plan: &PolyPlan, lim: &TurnLimits, full: bool) -> UavFeasibility {
    let n = lim.samples.max(2);
    let (t0, big_t) = (plan.t0, plan.tf - plan.t0);
    let at = |j: usize| t0 + big_t * j as f64 / n as f64;
    let mut worst = margin_at(plan, lim, t0);
    let mut jw = 0;
    for j in 1..=n {
        if !full && worst.margin <= 0.0 {
            return worst;
        }
        let m = margin_at(plan, lim, at(j));
        if m.margin < worst.margin {
            (worst, jw) = (m, j);
        }
    }
    // Golden-section search for the least margin on each interval beside the worst sample.
    for (a, b) in [(jw.saturating_sub(1), jw), (jw, (jw + 1).min(n))] {
        if a == b {
            continue;
        }
        let (mut lo, mut hi) = (at(a), at(b));
        let g = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..40 {
            let (c, d) = (hi - g * (hi - lo), lo + g * (hi - lo));
            if margin_at(plan, lim, c).margin < margin_at(plan, lim, d).margin {
                hi = d;
            } else {
                lo = c;
            }
        }
        let m = margin_at(plan, lim, 0.5 * (lo + hi));
        if m.margin < worst.margin {
            worst = m;
        }
    }
    worst
}

/// The a4 to fly: the collision-free pick `pick` (nearest admissible to 0 outside `forbidden`) if
/// it is within `lim`, else the nearest admissible a4 within them among
/// [`TurnLimits::candidates`] on each side up to [`TurnLimits::search_span`] (and the
/// forbidden intervals' ends just outside them); else `pick`. With its feasibility (the best
/// margin seen, when none is feasible, is the pick's).
pub fn feasible_a4(plan: &PolyPlan, forbidden: &[(f64, f64)], pick: f64, lim: &TurnLimits) -> (f64, UavFeasibility) {
    let first = check(&plan.with_a4(pick), lim);
    if first.feasible() {
        return (pick, first);
    }
    // a4 · (L/2)⁴ is the lateral offset at mid-leg: a span of s chords is a4 = 16 s / L³.
    let l = (plan.xf - plan.x0).abs();
    let span = 16.0 * lim.search_span / (l * l * l);
    let k = lim.candidates.max(1);
    let mut tried: Vec<f64> = (1..=k)
        .flat_map(|j| {
            let d = span * j as f64 / k as f64;
            [pick - d, pick + d]
        })
        .collect();
    let eps = 1e-9 * span;
    tried.extend(forbidden.iter().flat_map(|&(a, b)| [a - eps, b + eps]).filter(|a| (a - pick).abs() <= span));
    tried.sort_by(|a, b| (a - pick).abs().total_cmp(&(b - pick).abs()));
    let admissible = |a: f64| !forbidden.iter().any(|&(lo, hi)| a > lo && a < hi);
    for a in tried {
        if !admissible(a) {
            continue;
        }
        let candidate = plan.with_a4(a);
        if !check_with(&candidate, lim, false).feasible() {
            continue;
        }
        let f = check(&candidate, lim);
        if f.feasible() {
            return (a, f);
        }
    }
    (pick, first)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::math::rng::Rng;
    use crate::sim::uav::planner::avoid::{plan_avoiding, solve_a4, AvoidParams, MovingDisc};
    use crate::sim::uav::planner::leg::{fly_leg, unicycle_rk4};
    use crate::sim::uav::planner::path::{PlanFrame, UavState};

    /// A leg that swerves round a disc too fast for its turn-rate limit at its own time: no a4
    /// fits (the planner at a fixed time says so, by how much), a longer time does, and the leg
    /// flown by `fly_leg` (replanned every T_s to the same arrival) keeps every sample within the
    /// limit and ends on its goal at the stretched time.
    #[test]
    fn a_leg_too_quick_to_turn_within_the_limit_is_flown_slower() {
        // Slow at both ends, quick in the middle (20 mi in 200 s): the swerve's turn peaks there.
        let s = UavState { x: 0.0, y: 0.0, theta: 0.0, v: 0.02 };
        let g = UavState { x: 20.0, y: 0.0, theta: 0.0, v: 0.02 };
        let disc = [MovingDisc { x: 10.0, y: 0.5, vx: 0.0, vy: 0.0, radius: 2.0 }];
        let text = plan_avoiding(&s, &g, 0.0, 200.0, &disc, &AvoidParams::default()).expect("plans");
        let need = check(&text, &TurnLimits { omega_max: 1.0, v_min: 0.0, ..Default::default() });
        assert!(need.t > 20.0 && need.t < 180.0, "the turn peaks inside the leg: {need}");
        let lim = TurnLimits { omega_max: 0.8 * need.needed, v_min: 0.0, ..Default::default() };
        let at = |l: TurnLimits| AvoidParams { limits: Some(l), ..Default::default() };
        let fixed = plan_avoiding(&s, &g, 0.0, 200.0, &disc, &at(TurnLimits { max_stretch: 1.0, ..lim }))
            .expect("plans")
            .feasibility
            .expect("checked");
        assert!(!fixed.feasible() && fixed.margin < 0.0, "{fixed}");
        let plan = plan_avoiding(&s, &g, 0.0, 200.0, &disc, &at(lim)).expect("plans");
        let f = plan.feasibility.expect("checked");
        assert!(f.feasible() && f.stretch > 1.0 && f.stretch <= lim.max_stretch, "{f}");
        assert!((plan.tf - 200.0 * f.stretch).abs() < 1e-9, "{}", plan.tf);
        assert!(f.to_string().contains("leg time ×"), "{f}");
        let run = fly_leg(&s, &g, 0.0, 200.0, 0.5, &disc, &at(lim)).expect("flies");
        assert!((run.tf - plan.tf).abs() < 1e-9, "replans keep the arrival: {} {}", run.tf, plan.tf);
        let worst = run.q.iter().map(|q| q[4].abs()).fold(0.0, f64::max);
        assert!(worst <= lim.omega_max, "|ω| {worst} > {}", lim.omega_max);
        assert!(run.feasibility.iter().all(|c| c.2.feasible()), "{:?}", run.feasibility);
        let end = run.q.last().expect("samples");
        assert!((end[0] - g.x).hypot(end[1] - g.y) < 1e-3, "{end:?}");
    }

    /// Over 600 random legs among moving discs, under turn-rate limits from half to one and a half
    /// times what the pick of (7.2.7) needs and random speed limits: every plan
    /// the planner reports feasible is collision-free ((7.2.7): its a4 outside every forbidden
    /// interval) and is flown by RK4 of (7.1.1) under its controls (7.2.3) to its goal with
    /// |ω| ≤ ω_max and v ≥ v_min at every stage of every step; the pick of (7.2.7) itself would
    /// have broken the limits on some of them (the check can fail), and a plan reported
    /// infeasible says by how much (its margin < 0 is what its controls need). A leg whose time
    /// was stretched had no a4 within the limits at its own time, lasts `stretch` times it, and is
    /// flown within them like the others.
    #[test]
    fn every_plan_reported_feasible_is_flown_within_the_limits() {
        let mut rng = Rng::new(18);
        let (mut feasible, mut moved, mut infeasible, mut by_v, mut picks_bad) = (0, 0, 0, 0, 0);
        let mut stretched = 0;
        for case in 0..600 {
            let s = UavState {
                x: rng.uniform(0.0, 5.0),
                y: rng.uniform(-5.0, 5.0),
                theta: rng.uniform(-0.8, 0.8),
                v: 0.05,
            };
            let chord = rng.uniform(8.0, 20.0);
            let g = UavState {
                x: s.x + chord,
                y: s.y + rng.uniform(-6.0, 6.0),
                theta: rng.uniform(-0.8, 0.8),
                v: rng.uniform(0.03, 0.07),
            };
            let tf = chord / 0.05 * rng.uniform(0.8, 1.3);
            let discs: Vec<MovingDisc> = (0..rng.below(4))
                .map(|_| MovingDisc {
                    x: s.x + rng.uniform(2.0, chord - 2.0),
                    y: s.y + rng.uniform(-4.0, 4.0),
                    vx: rng.uniform(-0.02, 0.02),
                    vy: rng.uniform(-0.02, 0.02),
                    radius: rng.uniform(0.3, 1.5),
                })
                .collect();
            let Ok(ideal) = plan_avoiding(&s, &g, 0.0, tf, &discs, &AvoidParams::default()) else { continue };
            // Limits about what the pick of (7.2.7) needs: half of them below it.
            let probe = TurnLimits { omega_max: 1.0, v_min: 0.0, ..Default::default() };
            let need = check(&ideal, &probe).needed;
            if need > 0.2 {
                continue; // a pick that turns faster than any UAV (a disc forcing a huge a4)
            }
            let lim = TurnLimits {
                omega_max: need * rng.uniform(0.5, 1.5),
                v_min: rng.uniform(0.0, 0.02),
                ..Default::default()
            };
            let p = AvoidParams { limits: Some(lim), frame: PlanFrame::Chord, ..Default::default() };
            let plan = plan_avoiding(&s, &g, 0.0, tf, &discs, &p).expect("plans as without limits");
            let f = plan.feasibility.expect("planned under limits");
            let fixed_time = AvoidParams { limits: Some(TurnLimits { max_stretch: 1.0, ..lim }), ..p };
            let fixed = plan_avoiding(&s, &g, 0.0, tf, &discs, &fixed_time).expect("plans");
            let fits_at_tf = fixed.feasibility.expect("checked").feasible();
            assert_eq!(fits_at_tf, f.feasible() && f.stretch == 1.0, "case {case}: stretched only when needed");
            // (fixed.tf: tf after any Theorem-12 extension.)
            let stretched_tf = fixed.tf * f.stretch;
            assert!((plan.tf - stretched_tf).abs() < 1e-9 * tf, "case {case}: tf {} for ×{}", plan.tf, f.stretch);
            assert!(f.stretch <= lim.max_stretch, "case {case}");
            if !f.feasible() {
                infeasible += 1;
                by_v += usize::from(f.input == "v");
                let (v, w) = plan.controls(f.t);
                let needed = if f.input == "omega" { w.abs() } else { v };
                assert!((needed - f.needed).abs() < 1e-12, "case {case}: {f}");
                assert_eq!(plan.a4, ideal.a4, "case {case}: an infeasible plan is the collision-free pick");
                continue;
            }
            feasible += 1;
            stretched += usize::from(f.stretch > 1.0);
            moved += usize::from(plan.a4 != ideal.a4 && f.stretch == 1.0);
            picks_bad += usize::from(!check(&ideal, &lim).feasible());
            if plan.a4 != ideal.a4 || f.stretch > 1.0 {
                assert!(!check(&ideal, &lim).feasible(), "case {case}: moved off a feasible pick");
            }
            let forbidden = solve_a4(&plan.with_a4(0.0), &discs, &p, 0.0).expect("solves").forbidden;
            assert!(
                !forbidden.iter().any(|&(lo, hi)| plan.a4 > lo && plan.a4 < hi),
                "case {case}: a4 = {} is forbidden",
                plan.a4
            );
            let dt: f64 = 0.5f64.min(0.02 / lim.omega_max);
            let mut q = [s.x, s.y, s.theta];
            let mut t = 0.0;
            while t < plan.tf - 1e-9 {
                let h = dt.min(plan.tf - t);
                for tt in [t, t + 0.5 * h, t + h] {
                    let (v, w) = plan.controls(tt);
                    assert!(
                        w.abs() <= lim.omega_max,
                        "case {case}: |ω| = {} > {} at {tt} ({f})",
                        w.abs(),
                        lim.omega_max
                    );
                    assert!(v >= lim.v_min, "case {case}: v = {v} < {} at {tt} ({f})", lim.v_min);
                }
                q = unicycle_rk4(q, t, h, |u| plan.controls(u));
                t += h;
            }
            let miss = ((q[0] - g.x).powi(2) + (q[1] - g.y).powi(2)).sqrt();
            assert!(miss < 1e-3, "case {case}: ends {miss} mi from the goal; a4 {} (pick {}), {f}, {lim:?}, {s:?} {g:?} tf {tf}, end {q:?}, plan end {:?}", plan.a4, ideal.a4, plan.sample(plan.tf));
        }
        eprintln!("{feasible} feasible ({moved} moved off the pick of (7.2.7), {stretched} stretched, {picks_bad} picks bad), {infeasible} infeasible ({by_v} by v)");
        // Measured: 437 feasible, 16 of them moved off the pick, 153 stretched in time, 159
        // infeasible (at a leg's own time 284 and 312: a pick that needs more than ω_max is mostly
        // beyond every a4, ω = f″ ẋ/(1 + f′²) at the ends being set by the boundary data and a4
        // alone; a longer time slows the UAV inside the leg, not at its ends).
        assert!(feasible >= 400 && moved >= 10 && infeasible >= 100, "{feasible}, {moved}, {infeasible}");
        assert!(stretched >= 100, "{stretched}");
        assert_eq!(moved + stretched, picks_bad, "every feasible plan off the pick replaced an infeasible pick");
    }
}
