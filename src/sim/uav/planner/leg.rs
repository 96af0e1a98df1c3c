//! Section 7.2.2 flown: one leg from start to goal, (7.1.1) integrated by RK4 under the
//! controls (7.2.3), replanned every T_s from the flown state with the obstacles' positions then.

use super::avoid::{plan_avoiding, AvoidParams, MovingDisc};
use super::feasibility::{TurnLimits, UavFeasibility};
use super::path::{PlanFrame, PolyPlan, UavState};
use crate::sim::SimError;

/// One RK4 step of the unicycle (7.1.1) under time-varying controls `u(t) = (v, ω)`.
pub fn unicycle_rk4(q: [f64; 3], t: f64, dt: f64, u: impl Fn(f64) -> (f64, f64)) -> [f64; 3] {
    // (7.1.1): ẋ = v cos θ, ẏ = v sin θ, θ̇ = ω.
    let f = |q: [f64; 3], t: f64| {
        let (v, w) = u(t);
        [v * q[2].cos(), v * q[2].sin(), w]
    };
    let k1 = f(q, t);
    let k2 = f([q[0] + 0.5 * dt * k1[0], q[1] + 0.5 * dt * k1[1], q[2] + 0.5 * dt * k1[2]], t + 0.5 * dt);
    let k3 = f([q[0] + 0.5 * dt * k2[0], q[1] + 0.5 * dt * k2[1], q[2] + 0.5 * dt * k2[2]], t + 0.5 * dt);
    let k4 = f([q[0] + dt * k3[0], q[1] + dt * k3[1], q[2] + dt * k3[2]], t + dt);
    let mut out = [0.0; 3];
    for i in 0..3 {
        out[i] = q[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    out
}

/// A flown leg: samples of (t, x, y, θ, v, ω) and how planning went.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LegRun {
    /// Sample times, s.
    pub t: Vec<f64>,
    /// `(x, y, θ, v, ω)` per sample.
    pub q: Vec<[f64; 5]>,
    /// a4 chosen at each replanning instant kT_s.
    pub a4: Vec<f64>,
    /// Final time actually used (≥ the requested one after Theorem-12 extensions).
    pub tf: f64,
    /// Each plan's feasibility under the limits, with where it was made (t, x, y) (planning under
    /// limits only; issue 18).
    pub feasibility: Vec<(f64, [f64; 2], UavFeasibility)>,
}

/// Flies `start → goal` on [t0, tf] with (7.1.1) integrated by RK4 at `dt`, replanning every T_s
/// from the flown state with the discs' positions at that instant (section 7.2.2). The last plan
/// (made when less than T_s remains) is flown to the end. `discs` move from their t = 0 centres.
pub fn fly_leg(
    start: &UavState,
    goal: &UavState,
    t0: f64,
    tf: f64,
    dt: f64,
    discs: &[MovingDisc],
    p: &AvoidParams,
) -> Result<LegRun, SimError> {
    if !(dt > 0.0 && dt.is_finite()) {
        return Err(SimError::invalid("dt", "a step > 0 s", dt));
    }
    if p.replan_period.is_nan() || p.replan_period < dt {
        return Err(SimError::invalid("replan_period", "a period ≥ dt", p.replan_period));
    }
    let at = |t: f64| -> Vec<MovingDisc> {
        discs.iter().map(|d| MovingDisc { x: d.x + d.vx * t, y: d.y + d.vy * t, ..*d }).collect()
    };
    let mut plan = plan_avoiding(start, goal, t0, tf, &at(t0), p)?;
    let mut run = LegRun { a4: vec![plan.a4], ..Default::default() };
    run.feasibility.extend(plan.feasibility.map(|f| (t0, start.position(), f)));
    let mut q = [start.x, start.y, start.theta];
    let mut t = t0;
    let mut next_replan = t0 + p.replan_period;
    let push = |run: &mut LegRun, t: f64, q: [f64; 3], plan: &PolyPlan| {
        let s = plan.sample(t);
        run.t.push(t);
        run.q.push([q[0], q[1], q[2], s.v, s.omega]);
    };
    push(&mut run, t, q, &plan);
    // Steps land on t0 + k·dt; the last one ends exactly at t_f (which a Theorem-12 extension by
    // T_s may have moved).
    let mut k = 0usize;
    while plan.tf - t > 1e-9 * (1.0 + t.abs()) {
        let t_next = (t0 + (k + 1) as f64 * dt).min(plan.tf);
        let h = t_next - t;
        q = unicycle_rk4(q, t, h, |s| plan.controls(s));
        t = t_next;
        k += 1;
        if t + 1e-9 >= next_replan && plan.tf - t >= p.replan_period - 1e-9 {
            let v = plan.sample(t).v;
            let here = UavState { x: q[0], y: q[1], theta: q[2], v };
            // The leg's frame stays the one of its first plan (x^k ≠ x^f while ẋ keeps its sign).
            plan = replan_in_frame(&plan, &here, goal, t, &at(t), p)?;
            run.a4.push(plan.a4);
            run.feasibility.extend(plan.feasibility.map(|f| (t, here.position(), f)));
            next_replan += p.replan_period;
        }
        push(&mut run, t, q, &plan);
    }
    run.tf = plan.tf;
    Ok(run)
}

/// Replans from `here` at `t` to `goal` in the axes of `prev` (fixed for the whole leg).
fn replan_in_frame(
    prev: &PolyPlan,
    here: &UavState,
    goal: &UavState,
    t: f64,
    discs: &[MovingDisc],
    p: &AvoidParams,
) -> Result<PolyPlan, SimError> {
    // Express the boundary data in the previous plan's axes, plan there in "world" mode, and
    // attach that frame to the result.
    let to = |s: &UavState| {
        let q = prev.to_plan(s.position());
        UavState { x: q[0], y: q[1], theta: s.theta - prev.angle, v: s.v }
    };
    let local: Vec<MovingDisc> = discs
        .iter()
        .map(|d| {
            let c = prev.to_plan([d.x, d.y]);
            let v = prev.to_plan_vec([d.vx, d.vy]);
            MovingDisc { x: c[0], y: c[1], vx: v[0], vy: v[1], radius: d.radius }
        })
        .collect();
    // A replan keeps the leg's arrival time (only its first plan may stretch it, so that the
    // leg's time grows at most by `max_stretch`: see `super::feasibility`).
    let limits = p.limits.map(|l| TurnLimits { max_stretch: 1.0, ..l });
    let pw = AvoidParams { frame: PlanFrame::World, limits, ..*p };
    let mut plan = plan_avoiding(&to(here), &to(goal), t, prev.tf, &local, &pw)?;
    plan.origin = prev.origin;
    plan.cos = prev.cos;
    plan.sin = prev.sin;
    plan.angle = prev.angle;
    Ok(plan)
}
