//! Unit tests of the tracker: the plan as a reference, the law's time derivatives, convergence of
//! the kinematic law, section 6.4.3's scene under the actuator limits, the printed weighting, a
//! replanned mission, determinism and bad input.

use super::*;
use crate::sim::model::auv_kinematics::{kinematics, plan_pitch, AuvControls, PitchSign};
use crate::sim::model::nps_auv::{AuvState, NpsAuv, NpsAuvParams, P, PHI, PSI, Q, R, THETA, U, V, X, Y, Z};
use crate::sim::model::test_util::Rng;
use crate::sim::plan::auv_poly::{plan, AuvPlanParams, Boundary, Plan};
use crate::sim::world::{Hill, World};
use crate::sim::SimError;
use std::f64::consts::PI;

/// (6.1.1)–(6.1.2) in the vehicle's convention (ż = −v sin θ).
fn vehicle_kinematics(q: &[f64; 6], v: f64, w: [f64; 3]) -> [f64; 6] {
    kinematics(q, &AuvControls { v, wx: w[0], wy: w[1], wz: w[2] }, PitchSign::NoseUp).unwrap()
}

fn empty_world() -> World {
    World { depth: 100.0, hills: vec![], spheres: vec![] }
}

fn scene_plan() -> (Plan, AuvState) {
    let (start, goal, s0) = scene_6_4_3();
    (plan(&start, &goal, &empty_world(), &AuvPlanParams::default()).unwrap(), s0)
}

fn auv_with_fins(deg: f64) -> NpsAuv {
    NpsAuv::new(NpsAuvParams { fin_max: deg.to_radians(), ..Default::default() }).unwrap()
}

/// The vehicle exactly on the reference at `t`, moved by `offset` (world frame).
fn on_reference(r: &dyn AuvReference, t: f64, offset: [f64; 3]) -> AuvState {
    let r = r.sample(t).unwrap();
    let p = r.position;
    let mut s = NpsAuv::state(
        [p[0] + offset[0], p[1] + offset[1], p[2] + offset[2], r.angles[0], r.angles[1], r.angles[2]],
        r.speed,
    );
    s[P..=R].copy_from_slice(&r.body_rates);
    s
}

fn sample_at(run: &TrackingRun, t: f64) -> &TrackingSample {
    run.samples.iter().min_by(|a, b| (a.t - t).abs().total_cmp(&(b.t - t).abs())).unwrap()
}

#[test]
fn plan_reference_is_the_plan_with_the_vehicle_pitch_sign() {
    let (pl, _) = scene_plan();
    let mut nose_up_params = AuvPlanParams { pitch: PitchSign::NoseUp, ..Default::default() };
    nose_up_params.samples = 400;
    let (mut start, mut goal, _) = scene_6_4_3();
    start.pose.theta = -start.pose.theta; // the same dive in the other sign
    goal.pose.theta = -goal.pose.theta;
    let up = plan(&start, &goal, &empty_world(), &nose_up_params).unwrap();
    for t in [0.0, 3.3, 17.0, 29.9, 40.0] {
        let r = pl.sample(t).unwrap();
        let (d, _) = pl.derivatives(t);
        let (p, pose) = (pl.position(t), pl.pose(t).unwrap());
        for i in 0..3 {
            assert!((r.position[i] - p[i]).abs() < 1e-9 && (r.velocity[i] - d[i]).abs() < 1e-9);
        }
        assert!((r.angles[0] - pose.phi).abs() < 1e-12);
        assert!((r.angles[1] + pose.theta).abs() < 1e-12, "NoseDown: θ negated");
        assert!((r.angles[2] - pose.psi).abs() < 1e-12);
        assert!((plan_pitch(r.angles[1], PitchSign::NoseDown) - pose.theta).abs() < 1e-12);
        // Under NoseUp the plan's sign is the vehicle's: pose and controls agree as they are.
        let ru = up.sample(t).unwrap();
        let (pu, cu) = (up.pose(t).unwrap(), up.controls(t).unwrap());
        assert!((ru.angles[1] - pu.theta).abs() < 1e-12);
        for (a, b) in
            [(ru.speed, cu.v), (ru.body_rates[0], cu.wx), (ru.body_rates[1], cu.wy), (ru.body_rates[2], cu.wz)]
        {
            assert!((a - b).abs() < 1e-9, "{a} vs {b}");
        }
        // Both plans are the same path.
        assert!((0..3).all(|i| (ru.position[i] - r.position[i]).abs() < 1e-6));
    }
}

#[test]
fn plan_reference_is_feasible_and_its_rates_are_derivatives() {
    let (pl, _) = scene_plan();
    let h = 1e-4;
    for t in [0.5, 7.0, 21.3, 36.0, 39.5, 43.0] {
        let (r, rp, rm) = (pl.sample(t).unwrap(), pl.sample(t + h).unwrap(), pl.sample(t - h).unwrap());
        let fd = |a: f64, b: f64| (a - b) / (2.0 * h);
        let (st, ct) = r.angles[1].sin_cos();
        let (sp, cp) = r.angles[2].sin_cos();
        let s1 = [ct * cp, ct * sp, -st];
        let q = [r.position[0], r.position[1], r.position[2], r.angles[0], r.angles[1], r.angles[2]];
        let dq = vehicle_kinematics(&q, r.speed, r.body_rates);
        for i in 0..3 {
            assert!((r.velocity[i] - s1[i] * r.speed).abs() < 1e-9, "(6.1.1) at t = {t}");
            assert!((r.angle_rates[i] - dq[3 + i]).abs() < 1e-9, "(6.1.2) at t = {t}");
            assert!((fd(rp.position[i], rm.position[i]) - r.velocity[i]).abs() < 1e-6);
            assert!((fd(rp.angles[i], rm.angles[i]) - r.angle_rates[i]).abs() < 1e-6, "t = {t}, {i}");
            assert!((fd(rp.angle_rates[i], rm.angle_rates[i]) - r.angle_accels[i]).abs() < 1e-6, "t = {t}, {i}");
        }
        assert!((fd(rp.speed, rm.speed) - r.speed_rate).abs() < 1e-6);
    }
    // Past tf: straight on at the end speed.
    let (r40, r45) = (pl.sample(40.0).unwrap(), pl.sample(45.0).unwrap());
    assert!((r45.speed - 4.0).abs() < 1e-9 && r45.speed_rate == 0.0);
    assert!((0..3).all(|i| (r45.position[i] - r40.position[i] - 5.0 * r40.velocity[i]).abs() < 1e-9));
}

#[test]
fn law_rates_are_time_derivatives_along_the_motion() {
    let (pl, _) = scene_plan();
    let params = TrackingParams { position_saturation: 3.0, ..Default::default() };
    let mut rng = Rng::new(42);
    for _ in 0..50 {
        let t = rng.uniform(0.1, 39.9); // away from t0, tf where the reference's acceleration jumps
        let r = pl.sample(t).unwrap();
        let q: [f64; 6] = std::array::from_fn(|i| {
            if i < 3 {
                r.position[i] + rng.uniform(-5.0, 5.0)
            } else {
                r.angles[i - 3] + rng.uniform(-0.4, 0.4)
            }
        });
        let (v, w) = (rng.uniform(0.5, 6.0), [rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2)]);
        let kc = kinematic_control(&params, &q, v, w, &r).unwrap();
        let dq = vehicle_kinematics(&q, v, w);
        let h = 1e-5;
        let at = |sign: f64| {
            let qh: [f64; 6] = std::array::from_fn(|i| q[i] + sign * h * dq[i]);
            kinematic_control(&params, &qh, v, w, &pl.sample(t + sign * h).unwrap()).unwrap()
        };
        let (kp, km) = (at(1.0), at(-1.0));
        let fd = |a: f64, b: f64| (a - b) / (2.0 * h);
        assert!((fd(kp.speed, km.speed) - kc.speed_rate).abs() < 1e-5 * kc.speed_rate.abs().max(1.0), "v̇_d at t = {t}");
        for i in 0..3 {
            let want = fd(kp.rates[i], km.rates[i]);
            assert!(
                (want - kc.rates_rate[i]).abs() < 1e-5 * want.abs().max(1.0),
                "ω̇_d[{i}]: {want} vs {}",
                kc.rates_rate[i]
            );
        }
    }
}

/// The kinematic model (6.1.1)–(6.1.2) under (6.4.5), RK4 with the law at every stage.
fn run_kinematic(
    params: &TrackingParams,
    r: &dyn AuvReference,
    q0: [f64; 6],
    dt: f64,
    t_end: f64,
) -> Vec<(f64, [f64; 6], KinematicCommand)> {
    let f = |t: f64, q: &[f64; 6]| {
        let kc = kinematic_control(params, q, 0.0, [0.0; 3], &r.sample(t).unwrap()).unwrap();
        (vehicle_kinematics(q, kc.speed, kc.rates), kc)
    };
    let (mut q, mut t) = (q0, 0.0);
    let mut out = Vec::new();
    while t < t_end - 1e-9 {
        let (k1, kc) = f(t, &q);
        out.push((t, q, kc));
        let add = |a: &[f64; 6], k: &[f64; 6], h: f64| -> [f64; 6] { std::array::from_fn(|i| a[i] + h * k[i]) };
        let (k2, _) = f(t + dt / 2.0, &add(&q, &k1, dt / 2.0));
        let (k3, _) = f(t + dt / 2.0, &add(&q, &k2, dt / 2.0));
        let (k4, _) = f(t + dt, &add(&q, &k3, dt));
        q = std::array::from_fn(|i| q[i] + dt / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]));
        t += dt;
    }
    out.push((t, q, f(t, &q).1));
    out
}

#[test]
fn kinematic_law_drives_the_errors_of_6_4_4_to_zero() {
    let (pl, _) = scene_plan();
    let r0 = pl.sample(0.0).unwrap();
    let q0 =
        [r0.position[0] - 2.0, r0.position[1] + 3.0, r0.position[2] + 1.5, 0.3, r0.angles[1] - 0.3, r0.angles[2] + 0.4];
    // The text's law (ℓ = 1 m, L = ∞) and the default weighting both converge on the kinematic model.
    for params in [TrackingParams::printed(), TrackingParams::default()] {
        let out = run_kinematic(&params, &pl, q0, 5e-3, 40.0);
        let v0 = out[0].2.lyapunov;
        let at = |t: f64| out.iter().find(|o| o.0 >= t - 1e-9).unwrap().2;
        let last = out.last().unwrap().2;
        assert!(at(10.0).lyapunov < 0.05 * v0, "{params:?}: V(10) = {} vs V(0) = {v0}", at(10.0).lyapunov);
        assert!(last.lyapunov < 1e-6 * v0, "V(40) = {}", last.lyapunov);
        let e = last.body_error;
        assert!((e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt() < 1e-3, "{e:?}");
        assert!(last.angle_error.iter().all(|a| a.abs() < 1e-3), "{:?}", last.angle_error);
        // V̇ ≤ 0 up to the approximation (6.4.3): V never rises much above its lowest value so far.
        let (mut vmin, mut rise) = (v0, 0.0f64);
        for o in &out {
            rise = rise.max(o.2.lyapunov - vmin);
            vmin = vmin.min(o.2.lyapunov);
        }
        eprintln!(
            "ℓ = {}: V(0) = {v0:.4}, V(10) = {:.3e}, V(40) = {:.3e}, largest rise {rise:.3e}",
            params.position_scale,
            at(10.0).lyapunov,
            last.lyapunov
        );
        assert!(rise < 0.05 * v0, "V rose by {rise} (V(0) = {v0})");
    }
}

#[test]
fn scene_6_4_3_reaches_the_plan_within_the_actuator_limits() {
    // Section 6.4.3 with ±20° planes and rudder, ±40 kN: the vehicle starts 37.4 m from the plan,
    // at rest, and is on the plan (< 1 m) from about 30 s until the plan's final pull-up, which
    // needs up to 29.9° of stern plane (the next test) and leaves it ~2.3 m behind at 40 s.
    let (pl, s0) = scene_plan();
    let auv = auv_with_fins(20.0);
    let run = simulate_tracking(&auv, &TrackingParams::default(), &pl, 0.0, s0, 1e-3, 40.0).unwrap();
    let sum = run.summary();
    eprintln!("6.4.3, ±20°: {sum:?}");
    for t in [0.0, 5.0, 10.0, 20.0, 30.0, 33.0, 36.0, 38.0, 40.0] {
        let s = sample_at(&run, t);
        eprintln!(
            "  t = {t:4.1}: |e| = {:7.3} m, x = {:6.2}/{:6.2}, y = {:6.2}/{:6.2}, z = {:6.2}/{:6.2}, φ = {:6.3}, θ = {:6.3}/{:6.3}, ψ = {:6.3}/{:6.3}, u = {:5.2}, T = {:7.0}, δr = {:6.2}°, δs = {:6.2}°, δb = {:6.2}°",
            s.position_error, s.state[X], s.desired_position[0], s.state[Y], s.desired_position[1], s.state[Z],
            s.desired_position[2], s.state[PHI], s.state[THETA], s.desired_angles[1], s.state[PSI],
            s.desired_angles[2], s.state[U], s.inputs.thrust, s.inputs.rudder.to_degrees(),
            s.inputs.stern.to_degrees(), s.inputs.bow.to_degrees()
        );
    }
    assert_eq!(run.samples.len(), 40_001);
    assert!(sum.finite);
    let p = auv.params();
    for s in &run.samples {
        let i = &s.inputs;
        assert!(i.thrust >= p.thrust_min && i.thrust <= p.thrust_max);
        assert!([i.rudder, i.stern, i.bow].iter().all(|d| d.abs() <= p.fin_max));
        assert_eq!(i.bow, -i.stern, "δb = −δs");
        assert_eq!(s.saturation.thrust, s.command.thrust >= p.thrust_max || s.command.thrust <= p.thrust_min);
    }
    // The approach: 37.4 m → < 1 m before the pull-up (30–34 s), never singular.
    assert!((run.samples[0].position_error - 37.417).abs() < 1e-3);
    let on_plan = run.samples.iter().filter(|s| s.t >= 30.0 && s.t <= 34.0).all(|s| s.position_error < 1.2);
    assert!(on_plan && sample_at(&run, 33.0).position_error < 1.0);
    // The end: within 3 m and 12° of pitch (the lag the ±20° planes leave); yaw within 2°.
    assert!(sum.final_position_error < 3.0, "{}", sum.final_position_error);
    assert!(sum.final_angle_error[1] < 12f64.to_radians() && sum.final_angle_error[2] < 2f64.to_radians());
    // Roll is unactuated and bounded ((6.4.9)).
    assert!(sum.max_abs_roll < 0.2, "{}", sum.max_abs_roll);
    // The stern planes are at their limit through the pull-up.
    assert!(run.samples.iter().filter(|s| s.t > 35.0 && s.t < 39.0).all(|s| s.saturation.stern));
}

#[test]
fn the_planned_pull_up_needs_more_than_20_degrees_of_stern_plane() {
    let (pl, _) = scene_plan();
    let auv = auv_with_fins(20.0);
    let params = TrackingParams::default();
    let (mut peak, mut at, mut over) = (0.0f64, 0.0, (f64::NAN, f64::NAN));
    for k in 0..=4000 {
        let t = k as f64 * 0.01;
        let a = feedforward(&auv, &params, &pl.sample(t).unwrap()).unwrap();
        assert!(a.thrust > 0.0 && a.thrust < 20e3 && a.rudder.abs() < 6f64.to_radians());
        if a.stern.abs() > peak {
            (peak, at) = (a.stern.abs(), t);
        }
        if a.stern.abs() > 20f64.to_radians() {
            over = (if over.0.is_nan() { t } else { over.0 }, t);
        }
    }
    eprintln!(
        "feedforward |δs| peak {:.2}° at t = {at:.2} s; above 20° on [{:.2}, {:.2}] s",
        peak.to_degrees(),
        over.0,
        over.1
    );
    assert!((peak.to_degrees() - 29.9).abs() < 0.1 && (at - 36.0).abs() < 0.3);
    assert!((over.0 - 33.2).abs() < 0.1 && (over.1 - 38.5).abs() < 0.1);
}

#[test]
fn scene_6_4_3_with_planes_that_can_fly_the_plan_ends_on_it() {
    // With ±35° (more than the 29.9° the plan needs) the vehicle ends on the plan.
    let (pl, s0) = scene_plan();
    let run = simulate_tracking(&auv_with_fins(35.0), &TrackingParams::default(), &pl, 0.0, s0, 1e-3, 40.0).unwrap();
    let sum = run.summary();
    eprintln!("6.4.3, ±35°: {sum:?}");
    // 0.5 m is a tenth of the vehicle's length; 1° of pitch and yaw; roll (unactuated) within 0.1 rad.
    assert!(sum.finite && sum.final_position_error < 0.5, "{}", sum.final_position_error);
    assert!(sum.final_angle_error[1] < 1f64.to_radians() && sum.final_angle_error[2] < 1f64.to_radians());
    assert!(sum.final_angle_error[0] < 0.1 && sum.settle_time_1m < 32.0);
}

#[test]
fn dynamic_law_converges_from_near_the_plan() {
    // 2.2 m off the plan at its speed and attitude: the velocity errors of (6.4.8) vanish and the
    // position error falls below 10 cm in 10 s; after that the unactuated roll drifts (the plan's
    // yaw at pitch needs ωx = −ψ̇ sin θ, which (6.4.6) cannot produce) and the error stays
    // bounded, as (6.4.9) says, not zero.
    let (pl, _) = scene_plan();
    let s0 = on_reference(&pl, 0.0, [0.0, 2.0, -1.0]);
    let run = simulate_tracking(&auv_with_fins(20.0), &TrackingParams::default(), &pl, 0.0, s0, 1e-3, 30.0).unwrap();
    let last = run.last().unwrap();
    let k = &last.kinematic;
    let e10 = sample_at(&run, 10.0).position_error;
    let tail = run.samples.iter().filter(|s| s.t >= 10.0).map(|s| s.position_error).fold(0.0, f64::max);
    eprintln!("from 2.2 m: |e|(10 s) = {e10:.3} m, max |e| after 10 s = {tail:.3} m, |e|(30 s) = {:.3} m, θ̄_e(30 s) = {:?}, φ(30 s) = {:.3}", last.position_error, k.angle_error, last.state[PHI]);
    assert!(e10 < 0.1 && tail < 0.5 && k.angle_error[1].abs() < 0.01 && k.angle_error[2].abs() < 0.01);
    assert!((last.state[U] - k.speed).abs() < 1e-3 && (last.state[Q] - k.rates[1]).abs() < 1e-3);
    assert!(!run.samples.iter().any(|s| s.saturation.thrust));
}

#[test]
fn the_printed_weighting_oscillates_under_the_fin_limits() {
    // ℓ = 1 m (the text's V): from 1 cm off the plan it tracks; from 10 cm the ±20° fins
    // saturate and the errors swing in a growing oscillation (Fig. 6.11's "oscillations").
    let (pl, _) = scene_plan();
    let auv = auv_with_fins(20.0);
    let run_from = |dy: f64| {
        simulate_tracking(
            &auv,
            &TrackingParams::printed(),
            &pl,
            0.0,
            on_reference(&pl, 0.0, [0.0, dy, 0.0]),
            1e-3,
            20.0,
        )
        .unwrap()
    };
    let (near, far) = (run_from(0.01), run_from(0.1));
    let max_err = |r: &TrackingRun| r.samples.iter().map(|s| s.position_error).fold(0.0, f64::max);
    let (sn, sf) = (near.summary(), far.summary());
    eprintln!("printed ℓ = 1 m: from 1 cm max |e| = {:.4} m, δr sign changes {}; from 10 cm max |e| = {:.3} m, δr sign changes {}, δr saturated {:.0} %",
        max_err(&near), sn.rudder_sign_changes, max_err(&far), sf.rudder_sign_changes, 100.0 * sf.saturated_fraction[1]);
    assert!(max_err(&near) < 0.02 && sn.saturated_fraction[1] == 0.0);
    assert!(max_err(&far) > 1.0 && sf.rudder_sign_changes >= 3 && sf.saturated_fraction[1] > 0.3);
    // The default weighting from the same 10 cm does not oscillate.
    let calm = simulate_tracking(
        &auv,
        &TrackingParams::default(),
        &pl,
        0.0,
        on_reference(&pl, 0.0, [0.0, 0.1, 0.0]),
        1e-3,
        20.0,
    )
    .unwrap();
    // (It drifts a little with the unactuated roll, see the previous test.)
    assert!(max_err(&calm) < 0.25 && calm.summary().saturated_fraction == [0.0; 4]);
}

#[test]
fn the_printed_law_from_the_6_4_3_start_reports_the_pitch_singularity() {
    // ℓ = 1 m, L = ∞ asks for pitch rates of 130 rad/s at the start (z_e = 26 m); the vehicle
    // noses over through θ = −π/2, which is reported, not integrated into NaNs.
    let (pl, s0) = scene_plan();
    let r = simulate_tracking(&auv_with_fins(20.0), &TrackingParams::printed(), &pl, 0.0, s0, 1e-3, 40.0);
    assert!(matches!(r, Err(SimError::Singular { .. })), "{r:?}");
    let k =
        Tracker::new(auv_with_fins(20.0), TrackingParams::printed(), 0.0, s0).unwrap().sample(&pl).unwrap().kinematic;
    assert!(k.rates[1] < -100.0, "{:?}", k.rates);
}

#[test]
fn a_replanned_mission_switches_references_mid_run() {
    // Table 6.1: planned without the hill; at 11 s the hill is sensed and the plan replanned
    // from the first plan's state at 11 s (section 6.3.1). The tracker follows the new plan.
    let (start, goal) = (Boundary::table_6_1_start(), Boundary::table_6_1_goal());
    let pr = AuvPlanParams::default();
    let first = plan(&start, &goal, &empty_world(), &pr).unwrap();
    let hill = World { depth: 100.0, hills: vec![Hill::new(50.0, 50.0, 36.0, 4.0, 2.0)], spheres: vec![] };
    assert!(first.first_collision(&hill, &pr).is_some(), "the first plan runs through the hill");
    let second = plan(&first.boundary_at(11.0).unwrap(), &goal, &hill, &pr).unwrap();
    let mut mission = Schedule::new(first.clone());
    mission.switch_at(11.0, second.clone()).unwrap();
    assert!(mission.switch_at(5.0, first.clone()).is_err(), "switches must be in time order");
    let auv = auv_with_fins(20.0);
    let mut tracker = Tracker::new(auv, TrackingParams::default(), 0.0, on_reference(&first, 0.0, [0.0; 3])).unwrap();
    let mut samples = Vec::new();
    while tracker.time() < 40.0 - 1e-9 {
        samples.push(tracker.step(&mission, 1e-3).unwrap());
    }
    let at = |t: f64| samples.iter().find(|s| s.t >= t - 1e-9).unwrap();
    // Before 11 s it follows the first plan, after it the second; the two differ by metres at 25 s.
    assert!((0..3).all(|i| (at(5.0).desired_position[i] - first.position(5.0)[i]).abs() < 1e-9));
    assert!((0..3).all(|i| (at(25.0).desired_position[i] - second.position(25.0)[i]).abs() < 1e-9));
    let d = (0..3).map(|i| (first.position(25.0)[i] - second.position(25.0)[i]).powi(2)).sum::<f64>().sqrt();
    // The replanned detour is steep: holding it exactly needs up to 79° of stern plane.
    let ff = |t: f64| feedforward(&auv, &TrackingParams::default(), &second.sample(t).unwrap()).unwrap().stern.abs();
    let ff_peak = (0..=290).map(|k| ff(11.0 + k as f64 * 0.1)).fold(0.0f64, f64::max);
    let worst = samples.iter().map(|s| s.position_error).fold(0.0, f64::max);
    let before = samples.iter().filter(|s| s.t < 11.0).map(|s| s.position_error).fold(0.0, f64::max);
    eprintln!(
        "replan at 11 s: plans {d:.1} m apart at 25 s; second plan needs |δs| up to {:.1}°; max |e| before the switch {before:.3} m, overall {worst:.3} m, at 40 s {:.3} m",
        ff_peak.to_degrees(),
        samples.last().unwrap().position_error
    );
    // Bounded, not exact: the ±20° planes cannot hold the detour (and the plan's initial roll of
    // π/6, decaying by (6.2.6), cannot be followed without a roll actuator).
    assert!(d > 5.0 && ff_peak > 60f64.to_radians() && before < 0.6 && worst < 5.5, "{d}, {worst}");
    let lim = auv.params().fin_max;
    assert!(samples.iter().all(|s| s.inputs.stern.abs() <= lim && s.state.iter().all(|x| x.is_finite())));
    let s_min =
        samples.iter().map(|s| hill.hills[0].s([s.state[X], s.state[Y], s.state[Z]])).fold(f64::INFINITY, f64::min);
    let s_plan =
        (0..=2900).map(|k| hill.hills[0].s(second.position(11.0 + k as f64 * 0.01))).fold(f64::INFINITY, f64::min);
    eprintln!("hill clearance s: vehicle min {s_min:.3}, plan min {s_plan:.3}");
    // The plan clears the hill by the planner's margin (0.1 m), but the vehicle, metres behind on
    // the steep detour, grazes it: a margin that covers the tracking error is needed.
    assert!(s_plan > 0.0 && s_min > -1.5 && s_min < 0.0);
}

/// `Tracker::step` evaluates the sines and cosines of the state's angles once and hands them to
/// (6.4.5), (6.4.8), (6.4.7) and the RK4 step; the plain functions, each computing its own, give
/// the same numbers bit for bit, along the approach of section 6.4.3 (fins saturating included).
#[test]
fn one_attitude_per_step_gives_the_plain_law_bit_for_bit() {
    let (pl, s0) = scene_plan();
    let auv = auv_with_fins(20.0);
    let params = TrackingParams::default();
    let mut tracker = Tracker::new(auv, params, 0.0, s0).unwrap();
    let dt = 1e-2;
    let mut saturated = 0;
    for _ in 0..1000 {
        let (t, s) = (tracker.time(), *tracker.state());
        let sample = tracker.step(&pl, dt).unwrap();
        let q = [s[X], s[Y], s[Z], s[PHI], s[THETA], s[PSI]];
        let kc = kinematic_control(&params, &q, s[U], [s[P], s[Q], s[R]], &pl.sample(t).unwrap()).unwrap();
        let command = actuators_for_torques(&auv, params.speed_floor, &s, backstepping_torques(&auv, &params, &s, &kc));
        assert_eq!(sample.kinematic, kc, "t = {t}");
        assert_eq!(sample.command, command, "t = {t}");
        let mut next = s;
        auv.step(&mut next, &sample.inputs, dt);
        assert_eq!(*tracker.state(), next, "t = {t}");
        saturated += usize::from(sample.saturation.any());
    }
    assert!(saturated > 0);
}

#[test]
fn runs_are_deterministic() {
    let (pl, s0) = scene_plan();
    let auv = auv_with_fins(20.0);
    let a = simulate_tracking(&auv, &TrackingParams::default(), &pl, 0.0, s0, 1e-3, 3.0).unwrap();
    let b = simulate_tracking(&auv, &TrackingParams::default(), &pl, 0.0, s0, 1e-3, 3.0).unwrap();
    assert!(a == b && a.samples.len() == 3001);
    assert_eq!(a.last().unwrap().t, 3.0);
    // A duration that is not a whole number of steps ends exactly at t0 + duration.
    let c = simulate_tracking(&auv, &TrackingParams::default(), &pl, 0.0, s0, 1e-3, 0.0105).unwrap();
    assert_eq!(c.samples.len(), 12);
    assert!((c.last().unwrap().t - 0.0105).abs() < 1e-15);
}

#[test]
fn at_rest_the_surfaces_are_commanded_at_the_floor_speed() {
    let (pl, s0) = scene_plan();
    let auv = auv_with_fins(20.0);
    let params = TrackingParams::default();
    let tr = Tracker::new(auv, params, 0.0, s0).unwrap();
    let s = tr.sample(&pl).unwrap();
    assert!([s.command.thrust, s.command.rudder, s.command.stern].iter().all(|x| x.is_finite()));
    // The same command as at the floor speed's v² in (6.4.7): halving the floor quadruples δ.
    let half = Tracker::new(auv, TrackingParams { speed_floor: 0.25, ..params }, 0.0, s0).unwrap().sample(&pl).unwrap();
    assert!((half.command.rudder - 4.0 * s.command.rudder).abs() < 1e-9 * s.command.rudder.abs());
    assert!((half.command.stern - 4.0 * s.command.stern).abs() < 1e-9 * s.command.stern.abs());
    // Above the floor the floor does not matter.
    let moving = on_reference(&pl, 0.0, [0.0, 1.0, 0.0]);
    let a = Tracker::new(auv, params, 0.0, moving).unwrap().sample(&pl).unwrap();
    let b =
        Tracker::new(auv, TrackingParams { speed_floor: 0.25, ..params }, 0.0, moving).unwrap().sample(&pl).unwrap();
    assert_eq!(a.command, b.command);
}

#[test]
fn bad_input_is_rejected_with_a_named_error() {
    let (pl, s0) = scene_plan();
    let auv = auv_with_fins(20.0);
    let name = |p: TrackingParams| match p.validate() {
        Err(SimError::InvalidParameter { name, .. }) => name,
        other => panic!("{other:?}"),
    };
    let d = TrackingParams::default();
    assert_eq!(name(TrackingParams { k1: 0.0, ..d }), "k1");
    assert_eq!(name(TrackingParams { k3: -1.0, ..d }), "k3");
    assert_eq!(name(TrackingParams { gamma: f64::NAN, ..d }), "gamma");
    assert_eq!(name(TrackingParams { h2: 0.0, ..d }), "h2");
    assert_eq!(name(TrackingParams { position_scale: 0.0, ..d }), "position_scale");
    assert_eq!(name(TrackingParams { position_saturation: -1.0, ..d }), "position_saturation");
    assert_eq!(name(TrackingParams { speed_floor: 0.0, ..d }), "speed_floor");
    assert!(matches!(
        simulate_tracking(&auv, &TrackingParams { h1: 0.0, ..d }, &pl, 0.0, s0, 1e-3, 1.0),
        Err(SimError::InvalidParameter { name, .. }) if name == "h1"
    ));
    for dt in [0.0, -1e-3, f64::NAN] {
        assert!(
            matches!(simulate_tracking(&auv, &d, &pl, 0.0, s0, dt, 1.0), Err(SimError::InvalidParameter { name, .. }) if name == "dt")
        );
    }
    assert!(
        matches!(simulate_tracking(&auv, &d, &pl, 0.0, s0, 1e-3, -1.0), Err(SimError::InvalidParameter { name, .. }) if name == "duration")
    );
    let mut sway = s0;
    sway[V] = 0.2;
    assert!(
        matches!(Tracker::new(auv, d, 0.0, sway), Err(SimError::InvalidParameter { name, .. }) if name == "state.v")
    );
    assert!(Tracker::new(auv, d, f64::INFINITY, s0).is_err());
    let mut vertical = s0;
    vertical[THETA] = -PI / 2.0;
    assert!(matches!(Tracker::new(auv, d, 0.0, vertical), Err(SimError::Singular { .. })));
    // A vertical reference is singular (Assumption 3), not NaN.
    assert!(matches!(
        reference_from_path([0.0; 3], [0.0, 0.0, 3.0], [0.0; 3], [0.0; 3], [0.0; 3]),
        Err(SimError::Singular { .. })
    ));
    assert!(Schedule::<Plan> { segments: vec![] }.sample(0.0).is_err());
    let p: TrackingParams = toml::from_str("k1 = 2.0").unwrap();
    assert_eq!(p, TrackingParams { k1: 2.0, ..d });
    assert!(toml::from_str::<TrackingParams>("kappa = 2.0").is_err());
}

#[test]
fn a_run_exports_every_signal() {
    let (pl, s0) = scene_plan();
    let run = simulate_tracking(&auv_with_fins(20.0), &TrackingParams::default(), &pl, 0.0, s0, 1e-2, 1.0).unwrap();
    let r = run.to_run();
    assert_eq!(r.len(), 101);
    for n in
        ["auv.x", "auv.r", "auv.x_d", "auv.psi_d", "auv.v_d", "auv.T", "auv.delta_b", "auv.sat_delta_s", "auv.error"]
    {
        assert!(r.signal(n).is_some(), "{n}");
    }
    let last = run.last().unwrap();
    assert_eq!(r.signal("auv.delta_b").unwrap().values[100], last.inputs.bow);
    assert_eq!(r.signal("auv.z_d").unwrap().values[100], last.desired_position[2]);
}
