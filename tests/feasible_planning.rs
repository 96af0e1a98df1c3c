//! Constraint-aware AUV planning (issue 18, §3 and §5): every plan the planner reports feasible
//! is tracked on the NPS AUV II dynamics (6.4.6) within the ±20° planes and ±40 kN thrust, over
//! random hill layouts; where no plan is feasible the planner says so and by how much.
//!
//! The default test runs 30 layouts (debug build, a few seconds); the full check of the issue,
//! 500 layouts, is `cargo test --release --test feasible_planning -- --ignored` (5 s).

use nhsim::sim::control::auv_tracking::{
    scene_6_4_3, simulate_tracking, ActuatorCheck, AuvReference, FeasibilityParams, TrackingParams,
};
use nhsim::sim::math::rng::Rng;
use nhsim::sim::model::auv_kinematics::{plan_pitch, PitchSign};
use nhsim::sim::model::nps_auv::{NpsAuv, NpsAuvParams, P, R};
use nhsim::sim::plan::auv_poly::{plan, plan_within, AuvPlanParams, Boundary, Plan, PlanCheck, PlanKind};
use nhsim::sim::world::{Hill, World};

fn judge(fin_deg: f64) -> (NpsAuv, ActuatorCheck) {
    let auv = NpsAuv::new(NpsAuvParams { fin_max: fin_deg.to_radians(), ..Default::default() }).unwrap();
    (auv, ActuatorCheck::new(auv, TrackingParams::default(), FeasibilityParams::default()))
}

/// The vehicle exactly on `plan` at its start: pose, speed and body rates of the reference.
fn on_plan(plan: &Plan) -> nhsim::sim::model::nps_auv::AuvState {
    let b = plan.boundary_at(plan.t0()).unwrap();
    let p = b.pose;
    let mut s = NpsAuv::state([p.x, p.y, p.z, p.phi, plan_pitch(p.theta, PitchSign::NoseDown), p.psi], b.speed);
    s[P..=R].copy_from_slice(&plan.sample(plan.t0()).unwrap().body_rates);
    s
}

/// Tracks `plan` on the NPS dynamics from its start: (largest |x̄_d − x̄|, the final one, steps
/// with an input at its limit, largest |δs|, |δr| and |T| commanded).
fn fly(auv: &NpsAuv, plan: &Plan) -> (f64, f64, usize, [f64; 3]) {
    let run = simulate_tracking(
        auv,
        &TrackingParams::default(),
        plan,
        plan.t0(),
        on_plan(plan),
        0.005,
        plan.tf() - plan.t0(),
    )
    .unwrap();
    let mut worst = [0.0f64; 3];
    let mut err = 0.0f64;
    let mut saturated = 0;
    for s in &run.samples {
        err = err.max(s.position_error);
        saturated += usize::from(s.saturation.any());
        worst[0] = worst[0].max(s.command.stern.abs());
        worst[1] = worst[1].max(s.command.rudder.abs());
        worst[2] = worst[2].max(s.command.thrust.abs());
    }
    (err, run.samples.last().map_or(f64::NAN, |s| s.position_error), saturated, worst)
}

/// Random layouts of one to three hills near the straight line from Table 6.1's start (roll 0, as
/// section 6.4.3) to its goal, and the obstacle-free column first.
fn layouts(n: usize, seed: u64) -> Vec<World> {
    let mut rng = Rng::new(seed);
    let mut v = vec![World { depth: 100.0, hills: vec![], spheres: vec![] }];
    while v.len() < n {
        let hills = (0..1 + rng.below(3))
            .map(|_| {
                let x = rng.uniform(25.0, 80.0);
                let y = x + rng.uniform(-20.0, 20.0);
                Hill::new(x, y, rng.uniform(30.0, 90.0), rng.uniform(1.0, 5.0), rng.uniform(1.0, 4.0))
            })
            .collect();
        v.push(World { depth: 100.0, hills, spheres: vec![] });
    }
    v
}

fn every_feasible_plan_is_flown_within_the_limits(n: usize) {
    let (start, goal, _) = scene_6_4_3();
    let (auv, check) = judge(20.0);
    let params = AuvPlanParams::default();
    let fin = auv.params().fin_max;
    let (mut feasible, mut adjusted, mut infeasible, mut failed) = (0, 0, 0, 0);
    let mut worst_error: f64 = 0.0;
    for (k, w) in layouts(n, 0x18_FEA5).iter().enumerate() {
        let p = match plan_within(&start, &goal, w, &params, Some(&check as &dyn PlanCheck)) {
            Ok(p) => p,
            Err(_) => {
                failed += 1;
                continue;
            }
        };
        let f = p.feasibility.expect("a checked plan carries its feasibility");
        if !f.feasible() {
            infeasible += 1;
            continue;
        }
        feasible += 1;
        adjusted += usize::from(p.kind == PlanKind::LimitAdjusted);
        let (err, end, saturated, [ds, dr, thrust]) = fly(&auv, &p);
        assert_eq!(saturated, 0, "layout {k} {w:?}: a feasible plan saturates ({}), δs {ds}, δr {dr}", p.reason);
        assert!(ds < fin && dr < fin && thrust < 40e3, "layout {k}: δs {ds}, δr {dr}, T {thrust}");
        // Roll is unactuated ((6.4.6) has no roll input): the q r coupling rolls the vehicle and
        // the soft position loop (ℓ = 7 m) lets it drift up to 1.8 m (of 500 layouts) mid-plan,
        // under half the 5.3 m hull, never at a limit, and it ends on the plan.
        assert!(err < 2.5 && end < 0.1, "layout {k} {w:?}: {err} m off the plan, {end} m at the end");
        worst_error = worst_error.max(err);
    }
    eprintln!(
        "{n} layouts: {feasible} feasible ({adjusted} moved by the limits), {infeasible} infeasible, {failed} without \
         a plan; worst tracking error {worst_error:.2e} m"
    );
    // Of 500 layouts 222 have a feasible plan (232 none within 40 levels, 46 no plan at all).
    assert!(feasible >= n * 2 / 5, "only {feasible} of {n} feasible");
    assert!(adjusted >= n / 4, "only {adjusted} plans were moved by the limits: the check did nothing?");
}

#[test]
fn feasible_plans_are_flown_within_the_limits() {
    every_feasible_plan_is_flown_within_the_limits(30);
}

/// The check: ≥ 500 random hill layouts (release: `--release -- --ignored`).
#[test]
#[ignore]
fn feasible_plans_are_flown_within_the_limits_500_layouts() {
    every_feasible_plan_is_flown_within_the_limits(500);
}

/// The text's plan of section 6.4.3 needs about 30° of stern plane in its final pull-up: flown
/// as it is, the planes saturate; the constraint-aware plan needs at most 15° (75 % of 20°).
#[test]
fn the_texts_plan_is_beyond_the_planes_and_the_checked_one_is_not() {
    let (start, goal, _) = scene_6_4_3();
    let (auv, check) = judge(20.0);
    let empty = World { depth: 100.0, hills: vec![], spheres: vec![] };
    let params = AuvPlanParams::default();
    let text = plan(&start, &goal, &empty, &params).unwrap();
    assert_eq!(text.kind, PlanKind::Optimal);
    assert!(text.feasibility.is_none());
    let f = check.check(&text, true);
    assert!(f.margin < -0.5 && f.input == "delta_s", "{f}");
    assert!(f.needed.abs().to_degrees() > 29.0, "{f}");
    let (_, _, saturated, _) = fly(&auv, &text);
    assert!(saturated > 100, "the text's plan flown from on it saturates the planes ({saturated} steps)");
    let ok = plan_within(&start, &goal, &empty, &params, Some(&check)).unwrap();
    assert_eq!(ok.kind, PlanKind::LimitAdjusted);
    let f = ok.feasibility.unwrap();
    assert!(f.feasible() && f.needed.abs() <= 0.75 * auv.params().fin_max + 1e-12, "{f}");
    assert!(ok.cost > text.cost, "a feasible plan costs more J than the optimum");
    // Without a judge the search is the text's, bit for bit.
    let same = plan_within(&start, &goal, &empty, &params, None).unwrap();
    assert_eq!((same.b4.to_bits(), same.c4.to_bits(), same.kind), (text.b4.to_bits(), text.c4.to_bits(), text.kind));
}

/// With 5° planes no plan is feasible: the planner returns the collision-free one it would have
/// picked, marked infeasible with its margin, and says so in its reason.
#[test]
fn with_no_feasible_plan_the_planner_says_by_how_much() {
    let (start, goal, _) = scene_6_4_3();
    let (_, check) = judge(5.0);
    let empty = World { depth: 100.0, hills: vec![], spheres: vec![] };
    let params = AuvPlanParams::default();
    let p = plan_within(&start, &goal, &empty, &params, Some(&check)).unwrap();
    let text = plan(&start, &goal, &empty, &params).unwrap();
    assert_eq!((p.b4, p.c4, p.kind), (text.b4, text.c4, text.kind));
    let f = p.feasibility.unwrap();
    assert!(!f.feasible() && f.margin < -1.0, "{f}");
    assert!(
        p.reason.contains("no collision-free point inside the depth strip is within the actuator limits"),
        "{}",
        p.reason
    );
    assert!(p.reason.contains("best candidate seen"), "{}", p.reason);
}

/// The goal boundary of the tracking scene at time `t`.
fn goal_at(t: f64) -> Boundary {
    Boundary { t, ..scene_6_4_3().1 }
}

/// A shorter operation time needs more of the planes: a plan over 20 s is infeasible at ±15°
/// where one over 40 s is not, which the mission's search over T uses.
#[test]
fn a_longer_operation_time_can_make_a_plan_feasible() {
    let (start, _, _) = scene_6_4_3();
    let (_, check) = judge(15.0);
    let empty = World { depth: 100.0, hills: vec![], spheres: vec![] };
    let params = AuvPlanParams::default();
    let short = plan_within(&start, &goal_at(20.0), &empty, &params, Some(&check)).unwrap();
    let long = plan_within(&start, &goal_at(40.0), &empty, &params, Some(&check)).unwrap();
    let (fs, fl) = (short.feasibility.unwrap(), long.feasibility.unwrap());
    assert!(!fs.feasible() && fl.feasible(), "20 s: {fs}; 40 s: {fl}");
}
