use super::*;
use crate::sim::control::chained::saturated::SaturatedParams;
use crate::sim::control::chained::smooth::{SmoothLaw, SmoothParams};
use crate::sim::robust::ekf::chi2_bounds;

/// The chapter-5 car of `ch5_parking` (x, y, θ, φ) = (9, 1, 0, 0), l = 1.
fn car_x0() -> Vec<f64> {
    Vehicle::Car(1.0).chained(&[9.0, 1.0, 0.0, 0.0]).unwrap()
}

fn saturated_params() -> SaturatedParams {
    SaturatedParams { k: 1.0, d: 4.0, epsilon: vec![0.1428, 0.2857, 0.5714], delta1: 1.0, delta2: 1.0, t_m: 4.0 }
}

fn park(imp: &Imperfections, dt: f64, duration: f64) -> VehicleRun {
    let x0 = car_x0();
    let mut fb = SaturatedFeedback::new(&saturated_params(), &x0).unwrap();
    simulate_vehicle(&mut fb, Vehicle::Car(1.0), &x0, dt, duration, imp, |_, _| {}).unwrap()
}

fn smooth_unicycle(imp: &Imperfections, dt: f64, duration: f64) -> VehicleRun {
    let x0 = Vehicle::Unicycle.chained(&[0.0, 1.0, 0.0]).unwrap();
    let mut law = SampledLaw::new(SmoothLaw::new(SmoothParams::default()).unwrap(), &x0, duration).unwrap();
    simulate_vehicle(&mut law, Vehicle::Unicycle, &x0, dt, duration, imp, |_, _| {}).unwrap()
}

fn norm(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum::<f64>().sqrt()
}

fn position_error(r: &VehicleRun) -> f64 {
    let q = r.pose.last().unwrap();
    q[0].hypot(q[1])
}

/// The same seed gives the same run bit for bit, another seed another run.
#[test]
fn the_runs_are_seeded() {
    let imp =
        |seed| Imperfections { estimator: Some(VehicleEstimator { seed, ..Default::default() }), ..Default::default() };
    let (a, b, c) = (park(&imp(3), 0.005, 8.0), park(&imp(3), 0.005, 8.0), park(&imp(4), 0.005, 8.0));
    assert_eq!(a, b);
    assert_ne!(a.pose, c.pose);
    assert_ne!(a.estimate, c.estimate);
}

/// With every part off the loop is the sampled law on the model: the car parks (‖x(T)‖ small)
/// and the published bounds |u_i| ≤ δ_i hold.
#[test]
fn the_ideal_loop_parks_the_car() {
    let r = park(&Imperfections::default(), 0.001, 25.0);
    let x = r.x.last().unwrap();
    assert!(norm(x) < 1e-2, "‖x(T)‖ = {}", norm(x));
    assert!(r.u1.iter().all(|u| u.abs() <= 1.0 + 1e-12) && r.u2.iter().all(|u| u.abs() <= 1.0 + 1e-12));
}

/// Modest noise: chapter 5's law parking the unicycle and the car on their EKF's estimate (fixes
/// σ = 5 cm at 10 Hz) ends within 5 cm (unicycle; measured 0.6 cm) and 15 cm (car, |θ| ≤ 0.1;
/// measured 1.1 cm) of the origin. Chapter 4's law does not: its scaling (4.2.2) amplifies the
/// error by e^{(n−1−i)βt}, and σ = 0.001 on the unicycle's chained state already leaves
/// ‖x(20 s)‖ > 1 (measured 2.1; ideal 9e-5).
#[test]
fn modest_noise_leaves_a_small_neighbourhood() {
    let est =
        |seed| Imperfections { estimator: Some(VehicleEstimator { seed, ..Default::default() }), ..Default::default() };
    let r = saturated_unicycle(&est(1), 0.002, 20.0);
    assert!(position_error(&r) <= 0.05, "unicycle: {}", position_error(&r));
    let noise = StateNoise { seed: 5, sigma: 0.001, bias: 0.0, period: 0.01 };
    let r = smooth_unicycle(&Imperfections { noise: Some(noise), ..Default::default() }, 0.002, 20.0);
    assert!(norm(r.x.last().unwrap()) > 1.0, "chapter 4 under noise: {}", norm(r.x.last().unwrap()));
    for seed in 1..=3 {
        let imp =
            Imperfections { estimator: Some(VehicleEstimator { seed, ..Default::default() }), ..Default::default() };
        let r = park(&imp, 0.002, 25.0);
        let q = r.pose.last().unwrap();
        assert!(position_error(&r) <= 0.15 && q[2].abs() <= 0.1, "car, seed {seed}: {q:?}");
    }
}

/// The filter is consistent on the model it assumes: over 20 seeds the NEES averaged over the
/// seeds at each sample (20 × NEES ~ χ² with 20 N degrees of freedom, Bar-Shalom et al. §5.4.2)
/// lies within its two-sided 95 % bounds on at least 95 % of the samples, for the car (N = 4) and
/// the unicycle (N = 3), each parked by the chapter-5 law on the estimate.
#[test]
fn the_vehicle_filters_are_consistent_over_20_seeds() {
    let seeds = 20u64;
    for (name, dof) in [("car", 4usize), ("unicycle", 3)] {
        let mut sum: Vec<f64> = Vec::new();
        for seed in 1..=seeds {
            // The plant is noise-free: the filter assumes (almost) no process noise.
            let e = VehicleEstimator { seed, q_pos: 1e-5, q_angle: 1e-5, ..Default::default() };
            let imp = Imperfections { estimator: Some(e), ..Default::default() };
            let r = if dof == 4 { park(&imp, 0.005, 20.0) } else { saturated_unicycle(&imp, 0.005, 20.0) };
            if sum.is_empty() {
                sum = vec![0.0; r.estimate.len()];
            }
            for (a, e) in sum.iter_mut().zip(&r.estimate) {
                *a += e.nees;
            }
        }
        let (lo, hi) = chi2_bounds(dof * seeds as usize);
        let (lo, hi) = (lo / seeds as f64, hi / seeds as f64);
        let mean: Vec<f64> = sum.iter().map(|s| s / seeds as f64).collect();
        let inside = mean.iter().filter(|&&e| e >= lo && e <= hi).count();
        let avg = mean.iter().sum::<f64>() / mean.len() as f64;
        assert!(
            inside as f64 >= 0.95 * mean.len() as f64,
            "{name}: {inside} of {} samples within [{lo:.2}, {hi:.2}], mean NEES {avg:.2} ({dof} expected)",
            mean.len()
        );
    }
}

/// Chapter 5's guarantee (Theorems 5–7: x(t2) = 0 in finite time under |u_i| ≤ δ_i) fails under
/// a 0.3 s lag on u1: the law stops at t2 while the lagged u1 still moves the car, which ends
/// more than 0.2 m past the origin (measured 0.30 m; ideal within 1 cm). A wheelbase 30 % longer
/// than the model's does not break it here (measured 0.2 mm): the perturbation of the chained form
/// (module docs) vanishes with x4 and the nested saturation absorbs it.
#[test]
fn a_lag_breaks_the_finite_time_guarantee_a_wheelbase_error_does_not() {
    let ideal = park(&Imperfections::default(), 0.002, 25.0);
    assert!(position_error(&ideal) < 0.01, "ideal: {}", position_error(&ideal));
    let wrong = Imperfections { plant: Some(PlantError { wheelbase: 1.3, speed_gain: 1.0 }), ..Default::default() };
    let r = park(&wrong, 0.002, 25.0);
    assert!(position_error(&r) < 0.01, "wheelbase error: {}", position_error(&r));
    let lag = ActuatorDynamics { tau: 0.3, rate: 0.0 };
    let lagged = Imperfections {
        actuator: Some(InputDynamics { u1: lag, u2: ActuatorDynamics::default() }),
        ..Default::default()
    };
    let r = park(&lagged, 0.002, 25.0);
    assert!(position_error(&r) > 0.2, "lag: {}", position_error(&r));
}

/// The wheelbase-error chained form of the module docs: the derivative of the model's chained
/// state along the true car (1.2.2) with ρ = l_model/l_plant is x3' = ρ x4 u1,
/// x4' = u2 + 3(ρ − 1) u1 x4² x3/(1 + x3²) (central differences).
#[test]
fn the_wheelbase_error_chained_form() {
    let (lm, lp) = (1.0, 1.4);
    let rho = lm / lp;
    let model = Vehicle::Car(lm);
    let q = [0.4, -0.3, 0.35, -0.2];
    let u = [0.7, -0.4];
    let v = model.inputs_at(&model.chained(&q).unwrap(), u).unwrap();
    let mut dq = [0.0; 4];
    plant_rhs(model, lp, 1.0, &q, v, &mut dq);
    let h = 1e-6;
    let at = |s: f64| model.chained(&q.iter().zip(&dq).map(|(a, b)| a + s * b).collect::<Vec<_>>()).unwrap();
    let (p, m) = (at(h), at(-h));
    let dx: Vec<f64> = p.iter().zip(&m).map(|(a, b)| (a - b) / (2.0 * h)).collect();
    let x = model.chained(&q).unwrap();
    let want = [
        u[0],
        x[2] * u[0],
        rho * x[3] * u[0],
        u[1] + 3.0 * (rho - 1.0) * u[0] * x[3] * x[3] * x[2] / (1.0 + x[2] * x[2]),
    ];
    for i in 0..4 {
        assert!((dx[i] - want[i]).abs() < 1e-6, "x{}': {} vs {}", i + 1, dx[i], want[i]);
    }
}

/// The actuators: a rate limit keeps the applied inputs within it, the commands do not.
#[test]
fn the_rate_limit_holds_on_the_applied_inputs() {
    let slow = ActuatorDynamics { tau: 0.0, rate: 0.5 };
    let imp = Imperfections { actuator: Some(InputDynamics { u1: slow, u2: slow }), ..Default::default() };
    let dt = 0.002;
    let r = park(&imp, dt, 10.0);
    for w in r.u2.windows(2) {
        assert!((w[1] - w[0]).abs() <= 0.5 * dt * (1.0 + 1e-9));
    }
    // u1 is commanded at −δ1 from t = 0 and climbs there at the rate limit.
    assert_eq!(r.u_cmd[0][0], -1.0);
    assert!((r.u1[0] + 0.5 * dt).abs() < 1e-12, "{}", r.u1[0]);
}

fn saturated_unicycle(imp: &Imperfections, dt: f64, duration: f64) -> VehicleRun {
    let x0 = Vehicle::Unicycle.chained(&[6.0, 1.0, 0.0]).unwrap();
    let p = SaturatedParams { epsilon: vec![0.499, 0.5], ..saturated_params() };
    let mut fb = SaturatedFeedback::new(&p, &x0).unwrap();
    simulate_vehicle(&mut fb, Vehicle::Unicycle, &x0, dt, duration, imp, |_, _| {}).unwrap()
}

/// The speed path of the loop against the plain one: the RK4 step with its stages' sines and
/// cosines turned from the start's ([`rk4_carried`]) is the library's RK4 ([`rk4`]) to 1e-14 on
/// the car (wheelbase error included) and the unicycle (wheel-radius error included), over steps
/// as large as 50 ms and turns beyond the polynomials' 0.1 rad; the transforms with the trig given
/// and the inputs straight from the chained state are the model's round trip through the pose.
#[test]
fn the_carried_step_and_transforms_are_the_plain_ones() {
    let mut rng = crate::sim::math::rng::Rng::new(3);
    let mut worst: f64 = 0.0;
    for _ in 0..2000 {
        let h = rng.uniform(1e-4, 0.05);
        let v = [rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0)];
        let car = [rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0), rng.uniform(-1.2, 1.2), rng.uniform(-1.0, 1.0)];
        for (vehicle, q0, l, g) in
            [(Vehicle::Car(1.2), car.to_vec(), 1.1, 1.0), (Vehicle::Unicycle, car[..3].to_vec(), 1.0, 0.95)]
        {
            let (mut a, mut b) = (q0.clone(), q0.clone());
            rk4(vehicle, l, g, &mut a, v, h);
            rk4_carried(vehicle, l, g, &mut b, v, h, &PoseTrig::of(vehicle, &q0));
            for (x, y) in a.iter().zip(&b) {
                worst = worst.max((x - y).abs() / x.abs().max(1.0));
            }
            let mut x: Buf = [0.0; 16];
            vehicle.chained_at(&q0, &PoseTrig::of(vehicle, &q0), &mut x).unwrap();
            assert_eq!(&x[..q0.len()], &vehicle.chained(&q0).unwrap()[..], "bit for bit");
            let u = [rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)];
            let through_pose = match vehicle {
                Vehicle::Car(l) => {
                    let p = vehicle.pose(&x[..4]);
                    crate::sim::model::car::car_inputs_from_chained([p[0], p[1], p[2], p[3]], u, l).unwrap()
                }
                _ => {
                    let p = vehicle.pose(&x[..3]);
                    unicycle_inputs_from_chained([p[0], p[1], p[2]], u).unwrap()
                }
            };
            let direct = vehicle.inputs_at(&x[..q0.len()], u).unwrap();
            for (p, d) in through_pose.iter().zip(&direct) {
                assert!((p - d).abs() <= 1e-12 * p.abs().max(1.0), "{through_pose:?} vs {direct:?}");
            }
        }
    }
    assert!(worst < 1e-14, "worst relative gap {worst:e}");
    assert!(worst > 0.0, "two computations, so the check can fail");
}

/// The carried sines and cosines stay within 1e-14 of the library's along a random walk of
/// 20,000 small steps (and a few large ones, which the library serves), car and unicycle.
#[test]
fn carried_trig_stays_on_the_library() {
    let mut rng = crate::sim::math::rng::Rng::new(8);
    for vehicle in [Vehicle::Car(1.0), Vehicle::Unicycle] {
        let mut q = vec![0.0, 0.0, 0.3, -0.2];
        q.truncate(vehicle.order());
        let mut carried = None;
        let mut worst: f64 = 0.0;
        for k in 0..20_000 {
            let big = if k % 997 == 0 { 0.5 } else { 0.0 };
            q[2] += rng.uniform(-0.01, 0.01) + big;
            if q.len() == 4 {
                q[3] = (q[3] + rng.uniform(-0.01, 0.01)).clamp(-1.0, 1.0);
            }
            let c = CarriedTrig::at(&mut carried, vehicle, &q);
            let l = PoseTrig::of(vehicle, &q);
            for (a, b) in c.theta.iter().chain(&c.phi).zip(l.theta.iter().chain(&l.phi)) {
                worst = worst.max((a - b).abs());
            }
        }
        assert!(worst < 1e-14, "{vehicle:?}: {worst:e}");
    }
}

/// The filter's midpoint step is second order: against RK4 its gap over one step shrinks as h³
/// (halving h divides it by about 8), and at the shipped 1 ms it is under 1e-8 of the state on
/// the car and the unicycle at speeds and turns up to 3 (and on the chain), far below the process
/// noise the filter assumes on a step (q_pos √dt = 6e-5 m at the default 0.002 m/√s).
#[test]
fn the_filters_midpoint_step_is_second_order() {
    let mut rng = crate::sim::math::rng::Rng::new(5);
    let mut worst: f64 = 0.0;
    for _ in 0..2000 {
        let v = [rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0)];
        let car = [rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0), rng.uniform(-1.2, 1.2), rng.uniform(-1.0, 1.0)];
        let chain = [rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0)];
        for (vehicle, q0, l) in [
            (Vehicle::Car(1.2), car.to_vec(), 1.2),
            (Vehicle::Unicycle, car[..3].to_vec(), 1.0),
            (Vehicle::Chain(4), chain.to_vec(), 1.0),
        ] {
            let gap = |h: f64| {
                let (mut a, mut b) = (q0.clone(), q0.clone());
                rk4(vehicle, l, 1.0, &mut a, v, h);
                midpoint_carried(vehicle, l, &mut b, v, h, &PoseTrig::of(vehicle, &q0));
                a.iter().zip(&b).map(|(x, y)| (x - y).abs() / x.abs().max(1.0)).fold(0.0, f64::max)
            };
            let (g1, g2) = (gap(0.02), gap(0.01));
            if g1 > 1e-9 {
                let ratio = g1 / g2;
                assert!((6.0..10.0).contains(&ratio), "{vehicle:?} {q0:?} {v:?}: gaps {g1:e}, {g2:e}");
            }
            worst = worst.max(gap(1e-3));
        }
    }
    assert!(worst < 1e-8 && worst > 1e-13, "worst gap at 1 ms {worst:e}");
}
