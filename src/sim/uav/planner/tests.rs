//! Tests of the section 7.2 planner: the closed form against the printed solve, the controls
//! steering the unicycle, singular legs, (7.2.7)'s intervals and pick, replanning and Theorem 12.

use super::avoid::*;
use super::leg::*;
use super::path::*;
use crate::sim::math::interval::merge_intervals;
use crate::sim::uav::wrap_angle;
use crate::sim::SimError;
use std::f64::consts::PI;

/// The pick without sorting is the pick from the merged intervals, touching ones included.
#[test]
fn nearest_admissible_is_the_pick_of_the_merged_intervals() {
    let pick_merged = |iv: &[(f64, f64)], preferred: f64| {
        for m in merge_intervals(iv.to_vec()) {
            if preferred > m.0 && preferred < m.1 {
                return if preferred - m.0 <= m.1 - preferred { m.0 } else { m.1 };
            }
        }
        preferred
    };
    let mut rng = crate::sim::math::rng::Rng::new(3);
    let mut moved = 0;
    for _ in 0..5000 {
        let n = rng.below(12);
        // Endpoints on a coarse grid, so that intervals often touch and share edges.
        let mut iv = Vec::new();
        for _ in 0..n {
            let a = (rng.uniform(-10.0, 10.0) * 2.0).round() / 2.0;
            iv.push((a, a + 0.5 * (1 + rng.below(6)) as f64));
        }
        let preferred = if rng.below(2) == 0 { (rng.uniform(-10.0, 10.0) * 2.0).round() / 2.0 } else { 0.0 };
        let want = pick_merged(&iv, preferred);
        assert_eq!(nearest_admissible(&iv, preferred), want, "{iv:?} from {preferred}");
        moved += usize::from(want != preferred);
    }
    assert!(moved > 500, "{moved}");
}

fn st(x: f64, y: f64, theta: f64, v: f64) -> UavState {
    UavState { x, y, theta, v }
}

/// Static discs are checked only on the samples near them (bisection): the pick and the merged
/// forbidden intervals are those of checking every sample (the same formula, in full here).
#[test]
fn static_discs_near_the_path_give_the_intervals_of_every_sample() {
    let p = AvoidParams::default();
    let mut rng = crate::sim::math::rng::Rng::new(21);
    let (mut constrained, mut planned) = (0, 0);
    for case in 0..300 {
        // Half the legs run towards −x (x decreasing along the plan).
        let (sign, back) = if case % 2 == 0 { (1.0, 0.0) } else { (-1.0, PI) };
        let s = st(rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0), back + rng.uniform(-0.6, 0.6), 0.05);
        let g =
            st(s.x + sign * rng.uniform(8.0, 20.0), s.y + rng.uniform(-6.0, 6.0), back + rng.uniform(-0.6, 0.6), 0.05);
        let Ok(plan) = PolyPlan::new(&s, &g, 0.0, 300.0, 0.0, PlanFrame::World) else { continue };
        let discs: Vec<MovingDisc> = (0..8)
            .map(|_| MovingDisc {
                x: rng.uniform(s.x.min(g.x) - 2.0, s.x.max(g.x) + 2.0),
                y: rng.uniform(s.y.min(g.y) - 2.0, s.y.max(g.y) + 2.0),
                vx: 0.0,
                vy: 0.0,
                radius: rng.uniform(0.2, 1.0),
            })
            .collect();
        planned += 1;
        let Ok(choice) = solve_a4(&plan, &discs, &p, 0.0) else { continue };
        let (n, big_t) = (p.samples.max(2), plan.tf - plan.t0);
        let mut every = Vec::new();
        for d in &discs {
            let rho = p.uav_radius + d.radius + p.margin;
            let c0 = plan.to_plan([d.x, d.y]);
            for j in 0..=n {
                let x = plan.x_at(plan.t0 + big_t * j as f64 / n as f64);
                let (dx, c, w) = (x - c0[0], cubic(&plan.c, x - plan.x0).0 - c0[1], plan.w(x).0);
                let s2 = rho * rho - dx * dx;
                if s2 > 0.0 && w > 1e-12 * (plan.xf - plan.x0).powi(4) {
                    every.push(((-s2.sqrt() - c) / w, (s2.sqrt() - c) / w));
                }
            }
        }
        assert_eq!(choice.merged(), merge_intervals(every.clone()), "case {case}");
        assert_eq!(choice.a4, nearest_admissible(&every, 0.0), "case {case}");
        constrained += usize::from(!every.is_empty());
    }
    assert!(constrained > 100, "{constrained} of {planned}");
}

#[test]
fn closed_form_equals_printed_b1_solve() {
    // (7.2.6): [a0..a3] = B1⁻¹ (Y1 − A1 a4), in world axes with small coordinates.
    let (s, g) = (st(1.0, 2.0, 0.3, 1.0), st(4.0, 3.0, -0.2, 1.5));
    let a4 = 0.37;
    let plan = PolyPlan::new(&s, &g, 0.0, 5.0, a4, PlanFrame::World).unwrap();
    let (x0, xf) = (s.x, g.x);
    let b1 = nalgebra::Matrix4::new(
        1.0,
        x0,
        x0 * x0,
        x0.powi(3),
        0.0,
        1.0,
        2.0 * x0,
        3.0 * x0 * x0,
        1.0,
        xf,
        xf * xf,
        xf.powi(3),
        0.0,
        1.0,
        2.0 * xf,
        3.0 * xf * xf,
    );
    let y1 = nalgebra::Vector4::new(s.y, s.theta.tan(), g.y, g.theta.tan());
    let a1 = nalgebra::Vector4::new(x0.powi(4), 4.0 * x0.powi(3), xf.powi(4), 4.0 * xf.powi(3));
    let a = b1.lu().solve(&(y1 - a1 * a4)).unwrap();
    let w = plan.world_coefficients();
    for i in 0..4 {
        assert!((w[i] - a[i]).abs() < 1e-10, "a{i}: {} vs {}", w[i], a[i]);
    }
    assert!((w[4] - a4).abs() < 1e-15);
    // And the path itself through the boundary data.
    let p0 = plan.sample(0.0);
    let pf = plan.sample(5.0);
    assert!((p0.p[0] - 1.0).abs() < 1e-12 && (p0.p[1] - 2.0).abs() < 1e-12);
    assert!((pf.p[0] - 4.0).abs() < 1e-12 && (pf.p[1] - 3.0).abs() < 1e-12);
    assert!((p0.theta - 0.3).abs() < 1e-12 && (pf.theta + 0.2).abs() < 1e-12);
    assert!((p0.v - 1.0).abs() < 1e-12 && (pf.v - 1.5).abs() < 1e-12);
}

#[test]
fn controls_7_2_3_steer_the_unicycle_along_the_plan() {
    // Backward branch: heading near π, x decreasing (θ + π of Theorem 11).
    for (s, g) in [
        (st(0.0, 0.0, 0.2, 0.05), st(20.0, 5.0, -0.4, 0.06)),
        (st(10.0, 0.0, PI - 0.3, 0.05), st(-5.0, 4.0, PI + 0.2, 0.05)),
    ] {
        for frame in [PlanFrame::World, PlanFrame::Chord] {
            let plan = PolyPlan::new(&s, &g, 3.0, 403.0, 1e-5, frame).unwrap();
            let mut q = [s.x, s.y, s.theta];
            let dt = 0.5;
            let mut t = 3.0;
            while t < 403.0 - 1e-9 {
                q = unicycle_rk4(q, t, dt, |u| {
                    let p = plan.sample(u);
                    (p.v, p.omega)
                });
                t += dt;
                let want = plan.sample(t);
                assert!((q[0] - want.p[0]).abs() < 1e-6 && (q[1] - want.p[1]).abs() < 1e-6, "{frame:?} t={t}");
                assert!(wrap_angle(q[2] - want.theta).abs() < 1e-8);
            }
            assert!((q[0] - g.x).abs() < 1e-6 && (q[1] - g.y).abs() < 1e-6);
            assert!(wrap_angle(q[2] - g.theta).abs() < 1e-8);
        }
    }
}

#[test]
fn singular_inputs_are_errors() {
    let s = st(5.0, 0.0, 0.0, 1.0);
    let g = st(5.0, 10.0, 0.0, 1.0);
    assert!(matches!(PolyPlan::new(&s, &g, 0.0, 10.0, 0.0, PlanFrame::World), Err(SimError::Singular { .. })));
    // The chord frame handles x_f = x_0, but headings must not be perpendicular to the chord.
    assert!(matches!(PolyPlan::new(&s, &g, 0.0, 10.0, 0.0, PlanFrame::Chord), Err(SimError::Singular { .. })));
    let g2 = st(5.0, 10.0, PI / 2.0, 1.0);
    let s2 = st(5.0, 0.0, PI / 2.0 - 0.2, 1.0);
    assert!(PolyPlan::new(&s2, &g2, 0.0, 10.0, 0.0, PlanFrame::Chord).is_ok());
    assert!(matches!(PolyPlan::new(&s, &s, 0.0, 10.0, 0.0, PlanFrame::Chord), Err(SimError::Singular { .. })));
    assert!(matches!(
        PolyPlan::new(&s2, &g2, 3.0, 3.0, 0.0, PlanFrame::Chord),
        Err(SimError::InvalidParameter { name, .. }) if name == "tf"
    ));
    let slow = st(5.0, 0.0, 1.3, 0.0);
    assert!(matches!(
        PolyPlan::new(&slow, &g2, 0.0, 10.0, 0.0, PlanFrame::Chord),
        Err(SimError::InvalidParameter { name, .. }) if name == "start.v"
    ));
    // Heading pointing away from the goal: ẋ changes sign.
    let away = st(0.0, 0.0, PI, 1.0);
    let goal = st(10.0, 0.0, 0.0, 1.0);
    assert!(matches!(PolyPlan::new(&away, &goal, 0.0, 10.0, 0.0, PlanFrame::World), Err(SimError::Singular { .. })));
    let nan = st(f64::NAN, 0.0, 0.0, 1.0);
    assert!(PolyPlan::new(&nan, &goal, 0.0, 10.0, 0.0, PlanFrame::World).is_err());
}

fn min_clearance(run: &LegRun, discs: &[MovingDisc]) -> f64 {
    let mut m = f64::INFINITY;
    for (t, q) in run.t.iter().zip(&run.q) {
        for d in discs {
            let c = d.at(*t);
            m = m.min(crate::sim::uav::norm([q[0] - c[0], q[1] - c[1]]) - d.radius);
        }
    }
    m
}

#[test]
fn moving_disc_is_avoided_by_replanning() {
    // A disc crossing the straight line at its midpoint when the UAV gets there.
    let s = st(0.0, 0.0, 0.0, 0.05);
    let g = st(20.0, 0.0, 0.0, 0.05);
    let disc = [MovingDisc { x: 10.0, y: -10.0, vx: 0.0, vy: 0.05, radius: 2.0 }];
    let p = AvoidParams::default();
    let run = fly_leg(&s, &g, 0.0, 400.0, 1.0, &disc, &p).unwrap();
    let clear = min_clearance(&run, &disc);
    assert!(clear > p.uav_radius, "clearance {clear}");
    let last = run.q.last().unwrap();
    assert!((last[0] - 20.0).abs() < 1e-3 && last[1].abs() < 1e-3, "{last:?}");
    assert!(run.a4.iter().any(|a| *a != 0.0));
    // Without the condition (a4 = 0) the same leg collides: the test can fail.
    let plan = PolyPlan::new(&s, &g, 0.0, 400.0, 0.0, PlanFrame::Chord).unwrap();
    let straight = LegRun {
        t: (0..=400).map(|k| k as f64).collect(),
        q: (0..=400)
            .map(|k| {
                let p = plan.sample(k as f64);
                [p.p[0], p.p[1], p.theta, p.v, p.omega]
            })
            .collect(),
        ..Default::default()
    };
    assert!(min_clearance(&straight, &disc) < 0.0);
}

#[test]
fn occupied_goal_extends_the_mission_time() {
    let s = st(0.0, 0.0, 0.0, 0.05);
    let g = st(20.0, 0.0, 0.0, 0.05);
    // Sits on the goal until t ≈ 420 s, then moves away.
    let disc = [MovingDisc { x: 20.0, y: 0.0 - 0.01 * 380.0, vx: 0.0, vy: 0.01, radius: 1.0 }];
    let p = AvoidParams::default();
    let plan = plan_avoiding(&s, &g, 0.0, 400.0, &disc, &p).unwrap();
    assert!(plan.tf > 400.0, "tf {}", plan.tf);
    let c = disc[0].at(plan.tf);
    assert!((20.0 - c[0]).hypot(0.0 - c[1]) >= p.uav_radius + 1.0 + p.margin);
    // A static disc on the goal: no extension helps.
    let parked = [MovingDisc { x: 20.0, y: 0.0, vx: 0.0, vy: 0.0, radius: 1.0 }];
    assert!(matches!(plan_avoiding(&s, &g, 0.0, 400.0, &parked, &p), Err(SimError::NoSolution(_))));
}

/// The start is blocked only where the UAV's envelope overlaps a disc (r + R): a start within the
/// margin (which covers the gaps between samples; a flown plan on an interval's end passes there)
/// still plans, one inside r + R does not.
#[test]
fn a_start_within_the_margin_still_plans() {
    let p = AvoidParams::default();
    let g = st(20.0, 0.0, 0.0, 0.05);
    let disc = |gap: f64| [MovingDisc { x: 0.0, y: 1.0 + p.uav_radius + gap, vx: 0.0, vy: 0.0, radius: 1.0 }];
    let s = st(0.0, 0.0, 0.0, 0.05);
    assert!(plan_avoiding(&s, &g, 0.0, 400.0, &disc(0.5 * p.margin), &p).is_ok());
    let covered = plan_avoiding(&s, &g, 0.0, 400.0, &disc(-0.01), &p);
    assert!(matches!(covered, Err(SimError::NoSolution(ref m)) if m.contains("covers the start")), "{covered:?}");
}

/// `controls`, which the flown legs call at every RK4 stage, gives `sample`'s (v, ω) bit for bit
/// (it leaves out only the heading and the world position), inside the leg and clamped beyond it.
#[test]
fn controls_are_the_samples_controls() {
    for frame in [PlanFrame::World, PlanFrame::Chord] {
        let plan =
            PolyPlan::new(&st(0.0, 0.0, 0.2, 0.05), &st(20.0, 5.0, -0.4, 0.06), 3.0, 403.0, 2e-4, frame).unwrap();
        for k in 0..=450 {
            let t = k as f64;
            let (v, omega) = plan.controls(t);
            let s = plan.sample(t);
            assert_eq!((v.to_bits(), omega.to_bits()), (s.v.to_bits(), s.omega.to_bits()), "{frame:?} t = {t}");
        }
    }
}
