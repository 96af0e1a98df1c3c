//! Chapter 6 behaviour: the mission loop of section 6.3 in both published scenarios (Tables
//! 6.1–6.3, Figs. 6.5–6.9), an independent parry check of the travelled paths, and Theorem 10 over
//! random hill layouts.

use nhsim::sim::mission::auv::{run_mission, AuvMission, AuvMissionParams, MissionResult, SensingReading};
use nhsim::sim::plan::auv_poly::{plan, AuvPlanParams, Boundary, PlanKind};
use nhsim::sim::world::{parry_path_check, Hill, ObstacleId, World};
use nhsim::sim::SimError;

fn describe(name: &str, r: &MissionResult) {
    eprintln!("== {name}");
    for s in &r.sensed {
        eprintln!(
            "  sensed {} at {:.1} s (a priori {}), forced replan {:?}",
            s.obstacle, s.t, s.a_priori, s.forced_replan
        );
    }
    for p in &r.plans {
        eprintln!("  plan t = {:.1}: b4 = {:.5e} c4 = {:.5e} {}: {}", p.t, p.b4, p.c4, p.kind.as_str(), p.reason);
    }
    for e in &r.events {
        eprintln!("  event {:.1}: {}", e.t, e.what);
    }
    eprintln!("  metrics {:?}", r.metrics);
}

/// The independent parry check of a travelled path (fine meshes: tessellation error a few mm).
fn parry_clear(m: &AuvMission, r: &MissionResult) {
    let pts = r.path.positions();
    let c = parry_path_check(&m.world, &r.path.t, &pts, 64, 512).unwrap();
    eprintln!("  parry: {c:?}");
    assert!(c.tessellation_error < 0.02, "{c:?}");
    assert_eq!(c.not_clear, 0, "{c:?}");
    assert!(c.min_distance > c.tessellation_error, "{c:?}");
    assert!(c.depth_range.0 >= 0.0 && c.depth_range.1 <= m.world.depth, "{c:?}");
}

/// Figs. 6.6–6.8: the speed is continuous (also at a switch), the angles are continuous and stay
/// inside (−π/2, π/2) (Assumption 3), and the speed stays between the boundary speeds' neighbourhood.
fn controls_are_sane(r: &MissionResult, dt: f64) -> (f64, f64) {
    let (mut vmin, mut vmax) = (f64::INFINITY, f64::NEG_INFINITY);
    for w in r.path.controls.windows(2).zip(r.path.pose.windows(2)) {
        let (c, p) = w;
        vmin = vmin.min(c[0].v);
        vmax = vmax.max(c[0].v);
        assert!((c[1].v - c[0].v).abs() < 20.0 * dt, "speed jumps: {} -> {}", c[0].v, c[1].v);
        for (a, b) in [(p[0].theta, p[1].theta), (p[0].psi, p[1].psi), (p[0].phi, p[1].phi)] {
            assert!((a - b).abs() < 20.0 * dt, "angle jumps: {a} -> {b}");
            assert!(a.abs() < std::f64::consts::FRAC_PI_2);
        }
    }
    (vmin, vmax)
}

#[test]
fn single_obstacle_mission_replans_once_and_clears_the_hill() {
    let m = AuvMission::single_obstacle();
    let params = AuvMission::single_obstacle_params();
    let r = run_mission(&m, &params).unwrap();
    describe("single obstacle (Table 6.1)", &r);
    // The initial plan knows no obstacle: Table 6.1's optimum, and it passes through the hill (Fig. 6.5).
    let p0 = &r.plans[0];
    assert_eq!(p0.kind, PlanKind::Optimal);
    assert!(((p0.b4 - 3.21702e-6) / 3.21702e-6).abs() < 5e-5, "{}", p0.b4);
    assert!(((p0.c4 + 1.06164e-4) / 1.06164e-4).abs() < 5e-5, "{}", p0.c4);
    assert!(p0.plan.collision(&m.world, params.plan.margin, 0.0).is_some());
    // Exactly one replan, forced by the hill when it was sensed (the text: at 11 s; this reading: 9 s).
    assert_eq!(r.plans.len(), 2, "{:?}", r.plans.iter().map(|p| p.t).collect::<Vec<_>>());
    let p1 = &r.plans[1];
    assert_eq!(p1.trigger, Some(ObstacleId::Hill(0)));
    assert_ne!(p1.kind, PlanKind::Optimal);
    assert_eq!(r.sensed.len(), 1);
    assert_eq!(r.sensed[0].forced_replan, Some(r.sensed[0].t));
    assert!(r.sensed[0].t > 5.0 && r.sensed[0].t < 14.0);
    eprintln!(
        "  replan at {:.0} s: b4 = {:.4e}, c4 = {:.4e} (text at 11 s: b4 = 9.4517e-6, c4 = -7.5544e-4)",
        p1.t, p1.b4, p1.c4
    );
    // The replanned coefficients have the text's signs: b4 > b4*, c4 < c4* (around and over the hill).
    assert!(p1.b4 > p0.b4 && p1.c4 < p0.c4);
    // The mission reaches the goal without collision, inside the water.
    let mt = r.metrics;
    assert_eq!(mt.collisions, 0);
    assert!(mt.min_clearance > 0.0);
    assert!(mt.min_depth >= 0.0 && mt.max_depth <= m.world.depth);
    assert!(mt.final_error < 1e-6, "{}", mt.final_error);
    let (vmin, vmax) = controls_are_sane(&r, params.dt);
    eprintln!("  speed in [{vmin:.3}, {vmax:.3}] m/s (Fig. 6.6: from 5 to 4 m/s)");
    assert!(vmin > 2.0 && vmax < 8.0);
    parry_clear(&m, &r);
}

#[test]
fn multiple_obstacle_mission_avoids_every_hill() {
    let m = AuvMission::multiple_obstacles();
    let params = AuvMission::multiple_obstacles_params();
    let r = run_mission(&m, &params).unwrap();
    describe("multiple obstacles (Tables 6.2, 6.3)", &r);
    // Obstacle 1 is known at the start; the first plan avoids it (not the optimum).
    assert_eq!(r.sensed[0].obstacle, ObstacleId::Hill(0));
    assert!(r.sensed[0].a_priori);
    assert_ne!(r.plans[0].kind, PlanKind::Optimal);
    eprintln!(
        "  first plan: b4 = {:.4e}, c4 = {:.4e} (text: b4 = -5.8844e-6, c4 = -1.5321e-4)",
        r.plans[0].b4, r.plans[0].c4
    );
    // Obstacle 2 is sensed at the 12th second, as in the text.
    let s2 = r.sensed.iter().find(|s| s.obstacle == ObstacleId::Hill(1)).expect("obstacle 2 sensed");
    assert_eq!(s2.t, 12.0);
    // Obstacle 4 is sensed and forces nothing (the text: "no threat").
    let s4 = r.sensed.iter().find(|s| s.obstacle == ObstacleId::Hill(3)).expect("obstacle 4 sensed");
    assert_eq!(s4.forced_replan, None);
    // Every replan was forced by a newly sensed obstacle at its sensing time (Remark 6.3.1).
    for p in &r.plans[1..] {
        let id = p.trigger.expect("a trigger");
        let s = r.sensed.iter().find(|s| s.obstacle == id).unwrap();
        assert_eq!(s.forced_replan, Some(p.t));
        assert_eq!(s.t, p.t);
    }
    assert!(r.events.is_empty());
    let mt = r.metrics;
    assert_eq!(mt.collisions, 0);
    assert!(mt.min_clearance > 0.0);
    assert!(mt.min_depth >= 0.0 && mt.max_depth <= m.world.depth);
    assert!(mt.final_error < 1e-6, "{}", mt.final_error);
    controls_are_sane(&r, params.dt);
    parry_clear(&m, &r);
}

#[test]
fn the_peak_reading_of_sensing_is_available() {
    let m = AuvMission::single_obstacle();
    let params = AuvMissionParams { sensing: SensingReading::Peak, ..AuvMission::single_obstacle_params() };
    let r = run_mission(&m, &params).unwrap();
    describe("single obstacle, peak distance", &r);
    assert_eq!(r.plans.len(), 2);
    assert_eq!(r.metrics.collisions, 0);
}

#[test]
fn assumption_violations_are_errors_or_events() {
    let params = AuvMission::single_obstacle_params();
    let field = |m: &AuvMission, p: &AuvMissionParams| match run_mission(m, p) {
        Err(SimError::InvalidParameter { name, .. }) => name,
        Err(e) => format!("{e}"),
        Ok(_) => "ok".into(),
    };
    let mut m = AuvMission::single_obstacle();
    m.goal.pose.x = 5.0;
    assert_eq!(field(&m, &params), "goal.x");
    let mut m = AuvMission::single_obstacle();
    m.start.pose.psi = std::f64::consts::FRAC_PI_2;
    assert_eq!(field(&m, &params), "start.psi");
    // The goal inside the hill (the hill known a priori).
    let mut m = AuvMission::single_obstacle();
    m.goal.pose.x = 50.0;
    m.goal.pose.y = 50.0;
    m.goal.pose.z = 60.0;
    m.a_priori = vec![ObstacleId::Hill(0)];
    assert_eq!(field(&m, &params), "goal.pose");
    // A start on the surface heading up: the depth strip is empty.
    let mut m = AuvMission::single_obstacle();
    m.start.pose.z = 0.0;
    m.start.pose.theta = -0.5;
    assert!(field(&m, &params).contains("depth strip"));
    // A hill that is unknown at the start and then swallows the goal: the replan fails, recorded.
    let mut m = AuvMission::single_obstacle();
    m.world.hills[0] = Hill::new(88.0, 88.0, 60.0, 4.0, 4.0);
    let r = run_mission(&m, &params).unwrap();
    describe("goal inside an unknown hill", &r);
    assert!(!r.events.is_empty() && r.events[0].what.contains("Assumption 2"), "{:?}", r.events);
    assert!(r.path.pose.iter().all(|p| p.to_array().iter().all(|v| v.is_finite())));
    assert!(r.metrics.min_clearance.is_finite() && r.metrics.final_error.is_finite());
}

/// Theorem 10 over 1,000 random layouts of 1–4 hills between Table 6.1's boundary points.
///
/// Layouts: peaks uniform in x ∈ [15, 85], y ∈ [0, 100], z ∈ [20, 95], widths m ∈ [1, 5],
/// n ∈ [1, 4] (so seabed footprints up to 45 × 36 m); a layout is kept when both boundary points
/// satisfy Assumption 2 with room: `s > margin + ROOM` (module docs of `auv_poly`: a boundary point
/// just outside a hill with its velocity into it admits no plan at all). Every plan must be found,
/// certified, and checked independently with parry: no sample of it inside any hill's mesh (an
/// inscribed mesh, 24 × 96), nor outside `[0, d]`.
#[test]
fn theorem_10_holds_on_random_layouts_and_parry_agrees() {
    const ROOM: f64 = 2.0;
    let (s, g) = (Boundary::table_6_1_start(), Boundary::table_6_1_goal());
    let pr = AuvPlanParams::default();
    let mut rng = nhsim::sim::math::rng::Rng::new(0x9E37_79B9_7F4A_7C15);
    let (mut layouts, mut tried, mut kinds) = (0, 0, [0usize; 3]);
    let mut closest = f64::INFINITY;
    while layouts < 1000 {
        tried += 1;
        let n = 1 + (rng.uniform(0.0, 4.0) as usize).min(3);
        let hills: Vec<Hill> = (0..n)
            .map(|_| {
                Hill::new(
                    rng.uniform(15.0, 85.0),
                    rng.uniform(0.0, 100.0),
                    rng.uniform(20.0, 95.0),
                    rng.uniform(1.0, 5.0),
                    rng.uniform(1.0, 4.0),
                )
            })
            .collect();
        let w = World { depth: 100.0, hills, spheres: vec![] };
        if ![s, g].iter().all(|b| w.hills.iter().all(|h| h.s(b.pose.position()) > pr.margin + ROOM)) {
            continue;
        }
        layouts += 1;
        let p = plan(&s, &g, &w, &pr).unwrap_or_else(|e| panic!("layout {layouts} {:?}: {e}", w.hills));
        kinds[match p.kind {
            PlanKind::Optimal => 0,
            PlanKind::Suboptimal => 1,
            PlanKind::DepthAdjusted => 2,
            PlanKind::LimitAdjusted => unreachable!("plan() has no actuator check"),
        }] += 1;
        let times: Vec<f64> = (0..=200).map(|k| p.t0() + (p.tf() - p.t0()) * k as f64 / 200.0).collect();
        let pts: Vec<[f64; 3]> = times.iter().map(|&t| p.position(t)).collect();
        let c = parry_path_check(&w, &times, &pts, 24, 96).unwrap();
        assert!(c.min_distance > 0.0, "layout {layouts} {:?}: {c:?} ({})", w.hills, p.reason);
        assert!(c.depth_range.0 >= 0.0 && c.depth_range.1 <= w.depth, "{c:?}");
        closest = closest.min(c.min_distance);
    }
    eprintln!(
        "{layouts} layouts ({tried} drawn): optimal {}, suboptimal {}, depth-adjusted {}; closest approach to a mesh {closest:.4} m",
        kinds[0], kinds[1], kinds[2]
    );
}
