//! Unit tests of the planner: Table 6.1, the reference controls along a plan, Fig. 6.4's regions,
//! the certification between the samples, the pruned search against the plain one, and
//! Theorem 10 (a property test).

use super::constraints::{Constraints, LastRejection};
use super::fast_family::FastFamily;
use super::search::{search, SearchMode};
use super::*;
use crate::sim::math::ode::Rk4;
use crate::sim::model::auv_kinematics::{kinematics, AuvPose, PitchSign};
use crate::sim::world::{Hill, Sphere, World};
use crate::sim::SimError;

fn table_6_1_world() -> World {
    World { depth: 100.0, hills: vec![Hill::new(50.0, 50.0, 36.0, 4.0, 2.0)], spheres: vec![] }
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

#[test]
fn table_6_1_initial_plan_reproduces_the_text() {
    let fam = Family::new(&Boundary::table_6_1_start(), &Boundary::table_6_1_goal(), PitchSign::NoseDown).unwrap();
    let (b4, c4) = fam.pi_coefficients().optimum();
    eprintln!("b4* = {b4:.6e}, c4* = {c4:.6e}");
    assert!(rel(b4, 3.21702e-6) < 5e-5, "{b4:e}");
    assert!(rel(c4, -1.06164e-4) < 5e-5, "{c4:e}");
    // The initial plan knows no obstacle: it is the optimum.
    let empty = World { hills: vec![], ..table_6_1_world() };
    let p = plan(&Boundary::table_6_1_start(), &Boundary::table_6_1_goal(), &empty, &AuvPlanParams::default()).unwrap();
    assert_eq!(p.kind, PlanKind::Optimal);
    assert_eq!((p.b4, p.c4), (b4, c4));
    assert!(p.cost >= 0.0 && (p.cost - p.pi.min_value()).abs() < 1e-9 * p.pi.p5.abs().max(1.0));
}

/// Integrates (6.1.1)–(6.1.2) under the reference controls from the plan's start pose.
fn drive(p: &Plan, dt: f64) -> f64 {
    let steps = ((p.tf() - p.t0()) / dt).round() as usize;
    let mut q = p.pose(p.t0()).unwrap().to_array();
    let mut rk = Rk4::new(6);
    let pitch = p.family.pitch;
    let mut f = |t: f64, x: &[f64], dx: &mut [f64]| {
        let c = p.controls(t).unwrap();
        let qd = kinematics(&[x[0], x[1], x[2], x[3], x[4], x[5]], &c, pitch).unwrap();
        dx.copy_from_slice(&qd);
    };
    let mut worst: f64 = 0.0;
    for k in 0..steps {
        let t = p.t0() + k as f64 * dt;
        rk.step(&mut f, t, &mut q, dt);
        let want = p.pose(t + dt).unwrap().to_array();
        for i in 0..6 {
            worst = worst.max((q[i] - want[i]).abs());
        }
    }
    worst
}

#[test]
fn reference_controls_drive_the_kinematics_along_the_plan() {
    for pitch in PitchSign::ALL {
        let params = AuvPlanParams { pitch, ..AuvPlanParams::default() };
        let w = table_6_1_world();
        let p = plan(&Boundary::table_6_1_start(), &Boundary::table_6_1_goal(), &w, &params).unwrap();
        let e = drive(&p, 1e-3);
        eprintln!("{pitch}: max pose error along the plan at dt = 1e-3: {e:.3e}");
        assert!(e < 1e-9, "{pitch}: {e:e}");
        // The plan meets its boundary conditions.
        let end = p.pose(p.tf()).unwrap();
        let g = Boundary::table_6_1_goal().pose;
        for (a, b) in [(end.x, g.x), (end.y, g.y), (end.z, g.z), (end.theta, g.theta), (end.psi, g.psi)] {
            assert!((a - b).abs() < 1e-9, "{a} vs {b}");
        }
        assert!((p.controls(p.t0()).unwrap().v - 5.0).abs() < 1e-12);
        assert!((p.controls(p.tf()).unwrap().v - 4.0).abs() < 1e-12);
    }
}

/// Dense check, independent of the planner's samples: the smallest `s` over every hill while the
/// path is in the water column, and the depth range.
fn dense_check(p: &Plan, w: &World, n: usize) -> (f64, f64, f64) {
    let (mut smin, mut zmin, mut zmax) = (f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for j in 0..=n {
        let t = p.t0() + (p.tf() - p.t0()) * j as f64 / n as f64;
        let q = p.position(t);
        zmin = zmin.min(q[2]);
        zmax = zmax.max(q[2]);
        for h in &w.hills {
            smin = smin.min(h.at(t).s(q));
        }
    }
    (smin, zmin, zmax)
}

#[test]
fn table_6_1_replan_avoids_the_hill() {
    let w = table_6_1_world();
    let params = AuvPlanParams::default();
    let p0 =
        plan(&Boundary::table_6_1_start(), &Boundary::table_6_1_goal(), &World { hills: vec![], ..w.clone() }, &params)
            .unwrap();
    // The initial plan passes through the hill (Fig. 6.5).
    let hit = p0.first_collision(&w, &params);
    assert!(hit.is_some());
    // When does the sensing sphere R_s = 20 first reach the hill, on a 1 s grid?
    let sensed = (0..40).find(|&k| w.clearance(p0.position(k as f64), k as f64) <= 20.0);
    eprintln!("initial plan hits {hit:?}; the hill is within R_s = 20 m from t = {sensed:?} s");
    let start = p0.boundary_at(11.0).unwrap();
    for printed_sign in [false, true] {
        let pr = AuvPlanParams { printed_sign, ..params };
        let p = plan(&start, &Boundary::table_6_1_goal(), &w, &pr).unwrap();
        let (smin, zmin, zmax) = dense_check(&p, &w, 20_000);
        eprintln!(
            "replan at 11 s, printed_sign = {printed_sign}: b4 = {:.5e}, c4 = {:.5e} ({}; {}), J = {:.4e}, \
             min s = {smin:.4}, z in [{zmin:.3}, {zmax:.3}] (text: b4 = 9.4517e-6, c4 = -7.5544e-4)",
            p.b4,
            p.c4,
            p.kind.as_str(),
            p.reason,
            p.cost
        );
        if !printed_sign {
            assert_ne!(p.kind, PlanKind::Optimal);
            assert!(smin > 0.0, "{smin}");
            assert!(zmin >= 0.0 && zmax <= w.depth);
        }
    }
}

/// Fig. 6.4's parabola boundary says what the planner's sampled (6.2.9) says: at the 11 s
/// replan of Table 6.1, points just above B(b4) are rejected by the hill and points just below
/// pass; the optimum lies in the forbidden region (so the plan is not optimal) and the chosen
/// point lies outside it.
#[test]
fn hill_boundary_separates_rejected_from_free_points() {
    let w = table_6_1_world();
    let params = AuvPlanParams::default();
    let empty = World { hills: vec![], ..w.clone() };
    let p0 = plan(&Boundary::table_6_1_start(), &Boundary::table_6_1_goal(), &empty, &params).unwrap();
    let start = p0.boundary_at(11.0).unwrap();
    let p = plan(&start, &Boundary::table_6_1_goal(), &w, &params).unwrap();
    let fam = &p.family;
    let fast = FastFamily::new(fam);
    let cons = Constraints::new(&fast, &w, &params);
    let (bo, co) = p.pi.optimum();
    let span = 4.0 * (p.b4 - bo).abs().max(1e-7);
    let b4s: Vec<f64> = (0..=40).map(|i| bo - span + 2.0 * span * i as f64 / 40.0).collect();
    let bound = hill_forbidden_boundary(fam, &w.hills[0], w.depth, &params, &b4s);
    let mut checked = 0;
    for (&b4, &c) in b4s.iter().zip(&bound) {
        if !c.is_finite() {
            continue;
        }
        let eps = 1e-9 * c.abs().max(1e-6);
        assert!(cons.first_hit(b4, c + eps, &mut LastRejection::default()).is_some(), "b4 = {b4:e}: above");
        assert!(cons.first_hit(b4, c - eps, &mut LastRejection::default()).is_none(), "b4 = {b4:e}: below");
        checked += 1;
    }
    assert!(checked > 20, "{checked}");
    let at = |b4: f64| hill_forbidden_boundary(fam, &w.hills[0], w.depth, &params, &[b4])[0];
    assert!(co >= at(bo), "the optimum is free, yet the plan is {}", p.kind.as_str());
    assert!(p.c4 < at(p.b4), "the chosen point is forbidden");
}

/// A sphere's region in the (b4, c4) plane says what the planner's sampled sphere rows say:
/// inside each interval rejected, just outside free (a sphere on the straight path of
/// Table 6.1, whose optimum it therefore blocks).
#[test]
fn sphere_intervals_separate_rejected_from_free_points() {
    let sphere = Sphere { center: [50.0, 50.0, 50.0], radius: 5.0, velocity: [0.0; 3] };
    let w = World { depth: 100.0, hills: vec![], spheres: vec![sphere] };
    let params = AuvPlanParams::default();
    let fam = Family::new(&Boundary::table_6_1_start(), &Boundary::table_6_1_goal(), PitchSign::NoseDown).unwrap();
    let cons = Constraints::new(&FastFamily::new(&fam), &w, &params);
    let (bo, co) = fam.pi_coefficients().optimum();
    let b4s: Vec<f64> = (0..=40).map(|i| bo * (0.5 + i as f64 / 40.0)).collect();
    let ivs = sphere_forbidden_intervals(&fam, &sphere, w.depth, &params, &b4s);
    let mut checked = 0;
    for (&b4, iv) in b4s.iter().zip(&ivs) {
        for &(lo, hi) in iv {
            let eps = 1e-9 * lo.abs().max(hi.abs()).max(1e-6);
            let mid = 0.5 * (lo + hi);
            assert!(cons.first_hit(b4, mid, &mut LastRejection::default()).is_some(), "b4 = {b4:e}: inside");
            assert!(cons.first_hit(b4, hi + eps, &mut LastRejection::default()).is_none(), "b4 = {b4:e}: above");
            assert!(cons.first_hit(b4, lo - eps, &mut LastRejection::default()).is_none(), "b4 = {b4:e}: below");
            checked += 1;
        }
    }
    assert!(checked > 20, "{checked}");
    let at = sphere_forbidden_intervals(&fam, &sphere, w.depth, &params, &[bo]);
    assert!(at[0].iter().any(|&(lo, hi)| lo <= co && co <= hi), "the optimum passes through the sphere");
}

#[test]
fn assumption_violations_are_errors() {
    let w = table_6_1_world();
    let pr = AuvPlanParams::default();
    let (s, g) = (Boundary::table_6_1_start(), Boundary::table_6_1_goal());
    let field = |r: Result<Plan, SimError>| match r {
        Err(SimError::InvalidParameter { name, .. }) => name,
        Err(e) => format!("{e}"),
        Ok(_) => "ok".into(),
    };
    let mut g2 = g;
    g2.pose.x = 10.0;
    assert_eq!(field(plan(&s, &g2, &w, &pr)), "goal.x");
    let mut s2 = s;
    s2.pose.psi = std::f64::consts::FRAC_PI_2;
    assert_eq!(field(plan(&s2, &g, &w, &pr)), "start.psi");
    s2.pose.psi = -2.0;
    assert_eq!(field(plan(&s2, &g, &w, &pr)), "start.psi");
    let mut s3 = s;
    s3.pose.theta = std::f64::consts::FRAC_PI_2;
    assert_eq!(field(plan(&s3, &g, &w, &pr)), "start.theta");
    let mut g3 = g;
    g3.pose = AuvPose { x: 50.0, y: 50.0, z: 40.0, ..g.pose };
    assert_eq!(field(plan(&s, &g3, &w, &pr)), "goal.pose");
    let mut g4 = g;
    g4.t = 0.0;
    assert_eq!(field(plan(&s, &g4, &w, &pr)), "goal.t");
    // A start on the surface heading up: empty depth strip.
    let mut s4 = s;
    s4.pose.z = 0.0;
    s4.pose.theta = -std::f64::consts::FRAC_PI_6; // heading up (ż < 0 under nose-down)
    match plan(&s4, &g, &w, &pr) {
        Err(SimError::NoSolution(m)) => assert!(m.contains("depth strip"), "{m}"),
        other => panic!("{other:?}"),
    }
    // Under the nose-down sign θ0 = π/6 dives: from the surface that is fine.
    assert!(plan(&diving_start(AuvPose { z: 0.0, ..s.pose }), &g, &w, &pr).is_ok());
    // Too slow to cover x: x(t) not increasing.
    let mut g5 = g;
    g5.pose.x = 11.0;
    assert!(matches!(plan(&s, &g5, &w, &pr), Err(SimError::NoSolution(_))));
    let bad = AuvPlanParams { delta: 0.0, ..pr };
    assert_eq!(field(plan(&s, &g, &w, &bad)), "delta");
    let bw = World { hills: vec![Hill::new(50.0, 50.0, 36.0, 0.0, 2.0)], ..w.clone() };
    assert_eq!(field(plan(&s, &g, &bw, &pr)), "hills.0.m");
}

/// Table 6.1's start at `pose`, diving at θ = π/6.
fn diving_start(pose: AuvPose) -> Boundary {
    Boundary { pose: AuvPose { theta: std::f64::consts::FRAC_PI_6, ..pose }, ..Boundary::table_6_1_start() }
}

/// The pruned search (contours and angles skipped by the envelope bound, refutation hints)
/// returns the plans of the plain search that tries every angle of every contour in order,
/// bit for bit, on random layouts of hills and spheres, from Table 6.1's start and from states
/// along its plan (replans).
#[test]
fn pruned_search_finds_the_plans_of_the_plain_search() {
    let (s0, g) = (Boundary::table_6_1_start(), Boundary::table_6_1_goal());
    let pr = AuvPlanParams::default();
    let empty = World { depth: 100.0, hills: vec![], spheres: vec![] };
    let straight = plan(&s0, &g, &empty, &pr).unwrap();
    let mut rng = crate::sim::math::rng::Rng::new(0x005E_ED0F_C0A5);
    let (mut compared, mut searched, mut failed) = (0, 0, 0);
    while compared < 300 {
        let start =
            if rng.uniform(0.0, 1.0) < 0.5 { s0 } else { straight.boundary_at(rng.uniform(0.0, 25.0)).unwrap() };
        let hills: Vec<Hill> = (0..1 + (rng.uniform(0.0, 4.0) as usize).min(3))
            .map(|_| {
                // Near the straight path, so that most layouts block the optimum.
                let x = rng.uniform(20.0, 85.0);
                let y = x + rng.uniform(-20.0, 20.0);
                Hill::new(x, y, rng.uniform(20.0, 90.0), rng.uniform(1.0, 5.0), rng.uniform(1.0, 4.0))
            })
            .collect();
        let spheres: Vec<Sphere> = (0..(rng.uniform(0.0, 2.0) as usize))
            .map(|_| Sphere {
                center: [rng.uniform(30.0, 80.0), rng.uniform(30.0, 80.0), rng.uniform(20.0, 80.0)],
                radius: rng.uniform(2.0, 8.0),
                velocity: [0.0; 3],
            })
            .collect();
        let w = World { depth: 100.0, hills, spheres };
        let (a, b) = (
            search(&start, &g, &w, &pr, SearchMode::Pruned, None),
            search(&start, &g, &w, &pr, SearchMode::Plain, None),
        );
        match (&a, &b) {
            (Ok(a), Ok(b)) => {
                assert_eq!(
                    (a.b4.to_bits(), a.c4.to_bits(), a.kind),
                    (b.b4.to_bits(), b.c4.to_bits(), b.kind),
                    "{w:?}\n{}\n{}",
                    a.reason,
                    b.reason
                );
                searched += usize::from(a.kind != PlanKind::Optimal);
            }
            (Err(_), Err(_)) => failed += 1,
            _ => {
                panic!("{w:?}: pruned {:?} vs plain {:?}", a.as_ref().map(|p| &p.reason), b.as_ref().map(|p| &p.reason))
            }
        }
        compared += 1;
    }
    eprintln!("{compared} layouts: {searched} searched contours, {failed} failed both ways");
    assert!(searched >= 100, "only {searched} layouts needed the contour search");
}

#[test]
fn a_hill_between_the_samples_is_caught_by_the_certification() {
    // A narrow hill (1.2 m wide at the seabed along x) that the optimum crosses between two of
    // 8 samples: the samples see nothing, the certification must.
    let (s, g) = (Boundary::table_6_1_start(), Boundary::table_6_1_goal());
    let pr = AuvPlanParams { samples: 8, ..AuvPlanParams::default() };
    let p0 = plan(&s, &g, &World { hills: vec![], ..table_6_1_world() }, &pr).unwrap();
    let t_mid = 0.5 * (20.0 + 25.0); // between the samples at 20 s and 25 s
    let q = p0.position(t_mid);
    let w = World { depth: 100.0, hills: vec![Hill::new(q[0], q[1], q[2] - 5.0, 0.1, 2.0)], spheres: vec![] };
    let c = Constraints::new(&FastFamily::new(&p0.family), &w, &pr);
    assert!(c.first_hit(p0.b4, p0.c4, &mut LastRejection::default()).is_none(), "the samples see the hill");
    let hit = p0.collision(&w, pr.margin, 0.0).expect("the certification sees it");
    assert!(hit.certain && (hit.t - t_mid).abs() < 1.0, "{hit:?}");
    let p = plan(&s, &g, &w, &pr).unwrap();
    assert_ne!(p.kind, PlanKind::Optimal);
    let (smin, zmin, zmax) = dense_check(&p, &w, 200_000);
    assert!(smin > pr.margin, "{smin}");
    assert!(zmin >= 0.0 && zmax <= w.depth);
    let (lo, hi) = p.depth_range(0.0);
    assert!((lo - zmin).abs() < 1e-6 && (hi - zmax).abs() < 1e-6, "{lo} {hi} vs {zmin} {zmax}");
}

mod property {
    use super::*;
    use proptest::prelude::*;

    fn hill() -> impl Strategy<Value = Hill> {
        (15.0..85.0f64, 0.0..100.0f64, 20.0..95.0f64, 1.0..5.0f64, 1.0..4.0f64)
            .prop_map(|(xp, yp, zp, m, n)| Hill::new(xp, yp, zp, m, n))
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

        /// Theorem 10: with the boundary points outside every hill (Assumption 2) a
        /// collision-free plan inside the water is found.
        #[test]
        fn a_collision_free_plan_is_found(hills in proptest::collection::vec(hill(), 1..5)) {
            let (s, g) = (Boundary::table_6_1_start(), Boundary::table_6_1_goal());
            let w = World { depth: 100.0, hills, spheres: vec![] };
            let pr = AuvPlanParams::default();
            // Assumption 2 with room: s > margin + 10 m at both ends (see the module docs: a
            // boundary point close to a hill with its velocity into it has no solution, and
            // one a few metres away needs detours so far out (J = J* + 1e15) that a sampled
            // collision check cannot certify them).
            let ok = [s, g].iter().all(|b| w.hills.iter().all(|h| h.s(b.pose.position()) > pr.margin + 10.0));
            prop_assume!(ok);
            let p = plan(&s, &g, &w, &pr).map_err(|e| TestCaseError::fail(format!("{e}")))?;
            let (smin, zmin, zmax) = dense_check(&p, &w, 4000);
            prop_assert!(smin > 0.0, "min s = {} ({})", smin, p.reason);
            prop_assert!(zmin >= 0.0 && zmax <= w.depth, "z in [{}, {}]", zmin, zmax);
        }
    }
}
