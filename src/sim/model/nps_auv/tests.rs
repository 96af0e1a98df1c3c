//! Unit tests of the NPS AUV II model: section 6.4.2's constants, rest, steady surge, the drag
//! sign, energy, the planes' and rudder's signs, saturation, bad input, and the plain paths
//! against the fast ones.

use super::*;
use crate::sim::model::test_util::Rng;

fn auv() -> NpsAuv {
    NpsAuv::new(NpsAuvParams::default()).unwrap()
}

fn run(auv: &NpsAuv, s: &mut AuvState, a: &Actuators, dt: f64, steps: usize) {
    for _ in 0..steps {
        auv.step(s, a, dt);
    }
}

#[test]
fn derived_constants_follow_section_6_4_2() {
    let a = auv();
    // r_i = ρ/2 L^i with ρ = 1000, L = 5.3.
    assert!((a.r(2) - 500.0 * 5.3 * 5.3).abs() < 1e-9);
    assert!((a.r(5) - 500.0 * 5.3f64.powi(5)).abs() < 1e-6);
    let [mu, mp, mq, mr] = a.effective_inertia();
    assert!((mu - (5454.54 + 0.0076 * 500.0 * 5.3f64.powi(3))).abs() < 1e-9, "{mu}");
    assert!((mp - (2038.0 + 0.001 * 500.0 * 5.3f64.powi(5))).abs() < 1e-6, "{mp}");
    assert!((mq - (13587.0 + 0.017 * 500.0 * 5.3f64.powi(5))).abs() < 1e-6, "{mq}");
    assert!((mr - (13587.0 + 0.0034 * 500.0 * 5.3f64.powi(5))).abs() < 1e-6, "{mr}");
}

#[test]
fn at_rest_with_zero_inputs_stays_at_rest() {
    let a = auv();
    let s0 = NpsAuv::state([3.0, -2.0, 40.0, 0.3, -0.4, 1.0], 0.0);
    let ds = a.rhs(&s0, &Actuators::default());
    assert_eq!(ds, [0.0; STATE_DIM], "z_CB = 0: no restoring moment, no motion");
    let mut s = s0;
    run(&a, &mut s, &Actuators::default(), 0.01, 1000);
    assert_eq!(s, s0);
    // Fins do nothing at rest (their moments scale with u²).
    let fins = Actuators { thrust: 0.0, rudder: 0.3, stern: -0.3, bow: 0.3 };
    assert_eq!(a.rhs(&s0, &fins), [0.0; STATE_DIM]);
}

#[test]
fn constant_thrust_reaches_the_steady_surge_speed() {
    let a = auv();
    let thrust = 10e3;
    let mut s = NpsAuv::state([0.0, 0.0, 10.0, 0.0, 0.0, 0.3], 0.0);
    run(&a, &mut s, &Actuators { thrust, ..Default::default() }, 0.01, 6000);
    // r2 X_vv u|u| + T = 0  =>  u = sqrt(T / (r2 |X_vv|)).
    let u_ss = (thrust / (a.r(2) * 0.053)).sqrt();
    assert!((s[U] - u_ss).abs() < 1e-6 * u_ss, "{} vs {u_ss}", s[U]);
    // Straight along the heading, level, no rotation.
    assert!((s[Y] / s[X] - 0.3f64.tan()).abs() < 1e-9 && s[Z] == 10.0);
    assert_eq!([s[PHI], s[THETA], s[PSI], s[P], s[Q], s[R]], [0.0, 0.0, 0.3, 0.0, 0.0, 0.0]);
    // Astern thrust: the same speed backwards (drag u|u|).
    let mut s = NpsAuv::state([0.0; 6], 0.0);
    run(&a, &mut s, &Actuators { thrust: -thrust, ..Default::default() }, 0.01, 6000);
    assert!((s[U] + u_ss).abs() < 1e-6 * u_ss, "{}", s[U]);
}

#[test]
fn the_printed_drag_sign_blows_up_under_constant_thrust() {
    // Why x_vv = −0.053: with the printed +0.053, u̇ = (r2 X_vv u² + T)/m′ > 0 grows without bound
    // (finite escape time). Integrate that scalar law directly, since validation rejects x_vv > 0.
    let a = auv();
    let [mu, ..] = a.effective_inertia();
    let (k, thrust) = (a.r(2) * 0.053 / mu, 10e3 / mu);
    let mut u: f64 = 0.0;
    let mut t = 0.0;
    while u.is_finite() && u < 1e6 && t < 60.0 {
        u += 1e-3 * (k * u * u + thrust);
        t += 1e-3;
    }
    // Escape time π/(2 sqrt(k T/m′)) ≈ 0.78 s.
    let t_esc = std::f64::consts::FRAC_PI_2 / (k * thrust).sqrt();
    assert!(u >= 1e6 && (t - t_esc).abs() < 0.05, "u = {u} at t = {t}, escape {t_esc}");
    let bad = NpsAuvParams { x_vv: 0.053, ..Default::default() };
    assert!(matches!(NpsAuv::new(bad), Err(SimError::InvalidParameter { name, .. }) if name == "x_vv"));
}

#[test]
fn coasting_energy_decays_by_the_dissipated_power() {
    // T = 0, fins 0, z_CB = 0, one body rate zero (so the cubic cross terms of (6.4.6) vanish):
    // dE/dt = r2 X_vv u²|u| + r4 u (K_ωx p² + M_vωy q² + N_ωz r²) ≤ 0.
    let a = auv();
    let mut rng = Rng::new(0x5eed);
    for k in 0..200 {
        let mut s = NpsAuv::state([0.0, 0.0, 20.0, rng.uniform(-1.0, 1.0), rng.uniform(-1.2, 1.2), 0.0], 0.0);
        s[U] = rng.uniform(0.0, 6.0);
        s[P] = rng.uniform(-0.5, 0.5);
        s[Q] = rng.uniform(-0.5, 0.5);
        s[R] = rng.uniform(-0.5, 0.5);
        s[P + k % 3] = 0.0;
        let d = a.rhs(&s, &Actuators::default());
        let [mu, mp, mq, mr] = a.effective_inertia();
        let de = mu * s[U] * d[U] + mp * s[P] * d[P] + mq * s[Q] * d[Q] + mr * s[R] * d[R];
        let p = a.params();
        let want = a.r(2) * p.x_vv * s[U].powi(3)
            + a.r(4) * s[U] * (p.k_wx * s[P] * s[P] + p.m_vwy * s[Q] * s[Q] + p.n_wz * s[R] * s[R]);
        assert!((de - want).abs() < 1e-9 * want.abs().max(1.0), "{de} vs {want}");
        assert!(de <= 0.0);
    }
    // Along a run the energy falls monotonically.
    let mut s = NpsAuv::state([0.0, 0.0, 20.0, 0.0, 0.0, 0.0], 4.0);
    s[R] = 0.2;
    let mut e = a.kinetic_energy(&s);
    for _ in 0..100 {
        run(&a, &mut s, &Actuators::default(), 0.01, 10);
        let e1 = a.kinetic_energy(&s);
        assert!(e1 < e, "{e1} ≥ {e}");
        e = e1;
    }
}

#[test]
fn roll_pendulum_conserves_energy_with_restoring_buoyancy() {
    // z_CB < 0 (CB above CG), at rest, level pitch: only roll moves, ½ I′x p² + z_CB B cos θ cos φ is conserved.
    let a = NpsAuv::new(NpsAuvParams { z_cb: -0.061, ..Default::default() }).unwrap();
    let mut s = NpsAuv::state([0.0, 0.0, 20.0, 0.4, 0.0, 0.0], 0.0);
    let energy = |s: &AuvState| a.kinetic_energy(s) + a.restoring_potential(s);
    let e0 = energy(&s);
    let mut phi_min: f64 = 0.4;
    for _ in 0..20_000 {
        a.step(&mut s, &Actuators::default(), 1e-3);
        phi_min = phi_min.min(s[PHI]);
    }
    assert!((energy(&s) - e0).abs() < 1e-9 * e0.abs(), "{} vs {e0}", energy(&s));
    assert!((phi_min + 0.4).abs() < 1e-3, "swings to −φ0: {phi_min}");
    assert_eq!([s[THETA], s[Q], s[R]], [0.0, 0.0, 0.0]);
}

#[test]
fn planes_and_rudder_turn_the_vehicle_the_documented_way() {
    let a = auv();
    let s = NpsAuv::state([0.0, 0.0, 20.0, 0.0, 0.0, 0.0], 5.0);
    // δs > 0 with δb = −δs: pitch moment r3 u² (M_ds − 2 M_db) δs < 0, nose down.
    let d = a.rhs(&s, &Actuators { stern: 0.1, bow: -0.1, ..Default::default() });
    let [_, _, mq, mr] = a.effective_inertia();
    let want = a.r(3) * 25.0 * (-0.041 - 2.0 * 0.0035) * 0.1 / mq;
    assert!((d[Q] - want).abs() < 1e-12 && want < 0.0);
    let d = a.rhs(&s, &Actuators { rudder: 0.1, ..Default::default() });
    assert!((d[R] - a.r(3) * 25.0 * -0.013 * 0.1 / mr).abs() < 1e-12);
    // Nose up (θ > 0) at speed rises: ż = −u sin θ < 0 ((6.1.1) as printed).
    let d = a.rhs(&NpsAuv::state([0.0, 0.0, 20.0, 0.0, 0.3, 0.0], 5.0), &Actuators::default());
    assert!((d[Z] + 5.0 * 0.3f64.sin()).abs() < 1e-12);
}

#[test]
fn saturation_clamps_and_flags_each_input() {
    let a = auv();
    let lim = 20f64.to_radians();
    let (out, sat) = a.saturate(&Actuators { thrust: 1e6, rudder: -1.0, stern: 0.1, bow: -0.1 });
    assert_eq!(out, Actuators { thrust: 40e3, rudder: -lim, stern: 0.1, bow: -0.1 });
    assert_eq!(sat, Saturation { thrust: true, rudder: true, stern: false, bow: false });
    let (out, sat) = a.saturate(&Actuators { thrust: -1e6, rudder: 0.0, stern: 2.0, bow: -2.0 });
    assert_eq!((out.thrust, out.stern, out.bow), (-40e3, lim, -lim));
    assert!(sat.thrust && sat.stern && sat.bow && !sat.rudder && sat.any());
    assert!(!a.saturate(&Actuators::default()).1.any());
}

#[test]
fn bad_parameters_and_states_are_rejected_by_name() {
    let name = |p: NpsAuvParams| match NpsAuv::new(p) {
        Err(SimError::InvalidParameter { name, .. }) => name,
        other => panic!("expected an error, got {other:?}"),
    };
    let d = NpsAuvParams::default();
    assert_eq!(name(NpsAuvParams { mass: 0.0, ..d }), "mass");
    assert_eq!(name(NpsAuvParams { iy: -1.0, ..d }), "iy");
    assert_eq!(name(NpsAuvParams { length: f64::NAN, ..d }), "length");
    assert_eq!(name(NpsAuvParams { n_wz: 0.1, ..d }), "n_wz");
    assert_eq!(name(NpsAuvParams { thrust_min: 1.0, ..d }), "thrust_min");
    assert_eq!(name(NpsAuvParams { fin_max: 2.0, ..d }), "fin_max");
    assert_eq!(name(NpsAuvParams { n_dr: 0.0, ..d }), "n_dr");
    assert_eq!(name(NpsAuvParams { m_ds: 0.007, ..d }), "m_ds");
    let mut s = NpsAuv::state([0.0; 6], 1.0);
    assert!(NpsAuv::check_state(&s).is_ok());
    s[V] = 0.1;
    assert!(matches!(NpsAuv::check_state(&s), Err(SimError::InvalidParameter { name, .. }) if name == "state.v"));
    s[V] = 0.0;
    s[THETA] = std::f64::consts::FRAC_PI_2;
    assert!(matches!(NpsAuv::check_state(&s), Err(SimError::Singular { .. })));
    s[THETA] = 0.0;
    s[Q] = f64::INFINITY;
    assert!(matches!(NpsAuv::check_state(&s), Err(SimError::InvalidParameter { name, .. }) if name == "state.q"));
    // At θ = π/2 itself the right-hand side stays finite.
    let d = auv().rhs(
        &NpsAuv::state([0.0, 0.0, 0.0, 0.1, std::f64::consts::FRAC_PI_2, 0.0], 1.0),
        &Actuators { rudder: 0.1, ..Default::default() },
    );
    assert!(d.iter().all(|x| x.is_finite()));
}

/// The coefficients divided through at construction give (6.4.6) as printed, to rounding.
#[test]
fn the_divided_through_right_hand_side_is_the_printed_one() {
    let a = NpsAuv::new(NpsAuvParams { z_cb: -0.061, ..Default::default() }).unwrap();
    let mut rng = Rng::new(0x6446);
    let mut worst: f64 = 0.0;
    for _ in 0..2000 {
        let pose = [
            rng.uniform(-50.0, 50.0),
            rng.uniform(-50.0, 50.0),
            rng.uniform(0.0, 100.0),
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.4, 1.4),
            rng.uniform(-3.0, 3.0),
        ];
        let mut s = NpsAuv::state(pose, rng.uniform(-2.0, 6.0));
        for i in [P, Q, R] {
            s[i] = rng.uniform(-0.5, 0.5);
        }
        let fin = |rng: &mut Rng| rng.uniform(-0.35, 0.35);
        let act = Actuators {
            thrust: rng.uniform(-4e4, 4e4),
            rudder: fin(&mut rng),
            stern: fin(&mut rng),
            bow: fin(&mut rng),
        };
        let (fast, plain) = (a.rhs(&s, &act), a.rhs_as_printed(&s, &act));
        for i in 0..STATE_DIM {
            worst = worst.max((fast[i] - plain[i]).abs() / (1.0 + plain[i].abs()));
        }
    }
    eprintln!("rhs vs rhs_as_printed: worst relative difference {worst:e}");
    assert!(worst < 1e-14, "{worst:e}");
}

/// RK4 with the stages' sines and cosines rotated (the scenes' path) against library calls at
/// every stage ([`LibraryTrig`]): one step from the same state agrees to 1e-15 of the state's
/// scale, and a 20 s manoeuvre (turning, pitching, rolling) ends within 1e-12 m and rad.
#[test]
fn rotated_stage_trigonometry_follows_the_library_path() {
    use crate::sim::model::auv_kinematics::LibraryTrig;
    let a = NpsAuv::new(NpsAuvParams { z_cb: -0.061, ..Default::default() }).unwrap();
    let act = Actuators { thrust: 2e4, rudder: 0.2, stern: -0.15, bow: 0.15 };
    let mut fast = NpsAuv::state([0.0, 0.0, 30.0, 0.1, 0.2, 0.3], 3.0);
    fast[P] = 0.05;
    let mut plain = fast;
    let (mut worst_step, mut differ) = (0.0f64, 0);
    for _ in 0..20_000 {
        let (mut f1, mut p1) = (fast, fast);
        let att = NpsAuv::attitude(&fast);
        a.rk4_step::<RotatedTrig>(&mut f1, &att, &act, 1e-3);
        a.rk4_step::<LibraryTrig>(&mut p1, &att, &act, 1e-3);
        differ += usize::from(f1 != p1);
        for i in 0..STATE_DIM {
            worst_step = worst_step.max((f1[i] - p1[i]).abs() / (1.0 + p1[i].abs()));
        }
        a.step(&mut fast, &act, 1e-3);
        let att = NpsAuv::attitude(&plain);
        a.rk4_step::<LibraryTrig>(&mut plain, &att, &act, 1e-3);
    }
    let drift = (0..STATE_DIM).map(|i| (fast[i] - plain[i]).abs()).fold(0.0, f64::max);
    eprintln!("rotated vs library stages: worst step {worst_step:e} ({differ} steps differ), after 20 s {drift:e}");
    assert!(differ > 0, "the paths should differ in rounding somewhere");
    assert!(worst_step < 1e-15, "{worst_step:e}");
    assert!(drift < 1e-12, "{drift:e}");
    assert!((fast[PSI] - 0.3).abs() > 0.5 && fast[PHI].abs() > 0.01, "the manoeuvre turns and rolls");
}

#[test]
fn default_params_deserialize_from_an_empty_table() {
    let p: NpsAuvParams = toml::from_str("").unwrap();
    assert_eq!(p, NpsAuvParams::default());
    assert!(toml::from_str::<NpsAuvParams>("masss = 1.0").is_err());
}

/// In a uniform current c the vehicle moves through the water as in still water and is carried
/// by c: after T the positions differ by c T exactly (to rounding), its speed, attitude and rates
/// are untouched; a zero current is the still-water step bit for bit (issue 18).
#[test]
fn a_uniform_current_carries_the_vehicle_by_c_t() {
    let a = auv();
    let thrust = Actuators { thrust: 2e4, rudder: 0.05, stern: -0.05, bow: 0.05 };
    let s0 = NpsAuv::state([0.0, 0.0, 10.0, 0.0, 0.1, 0.3], 2.0);
    let (dt, steps) = (0.01, 1000);
    let c = [0.3, -0.2, 0.05];
    let (mut still, mut carried, mut zero) = (s0, s0, s0);
    for _ in 0..steps {
        let att = NpsAuv::attitude(&still);
        a.step_with_attitude(&mut still, &att, &thrust, dt);
        let att = NpsAuv::attitude(&carried);
        a.step_in_current(&mut carried, &att, &thrust, dt, |_| c);
        let att = NpsAuv::attitude(&zero);
        a.step_in_current(&mut zero, &att, &thrust, dt, |_| [0.0; 3]);
    }
    assert_eq!(zero, still);
    let t = dt * steps as f64;
    for i in 0..3 {
        assert!((carried[i] - still[i] - c[i] * t).abs() < 1e-9, "{i}: {} vs {}", carried[i] - still[i], c[i] * t);
    }
    for i in 3..STATE_DIM {
        assert!((carried[i] - still[i]).abs() < 1e-12, "state {i}");
    }
}
