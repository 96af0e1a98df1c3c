//! Open-loop steering of section 3.1 applied to the vehicles themselves, through the transforms of
//! section 1.3: the plan is made on the chained form, and the unicycle (1.2.1) and the car (1.2.2)
//! are integrated with their own models under the mapped inputs v(q, u(t)).

use nhsim::sim::control::open_loop::{plan_auto, Method, OpenLoopParams, OpenLoopPlan};
use nhsim::sim::math::ode::Rk4;
use nhsim::sim::model::car::{car_inputs_from_chained, chained_from_car, Car, Drive};
use nhsim::sim::model::unicycle::{chained_from_unicycle, unicycle_inputs_from_chained, Unicycle};
use nhsim::sim::model::ControlAffine;

/// Vehicle inputs from the vehicle state and the chained inputs.
type InputMap = dyn Fn(&[f64], [f64; 2]) -> [f64; 2];

/// Integrates `sys` from `q0` under v = map(q, plan.inputs(t)), splitting at the plan's switches so
/// that no RK4 step straddles a jump in the inputs.
fn drive(sys: &dyn ControlAffine, plan: &OpenLoopPlan, q0: &[f64], map: &InputMap) -> Vec<f64> {
    let mut cuts = vec![0.0];
    cuts.extend(plan.switch_times());
    cuts.push(plan.duration());
    let mut q = q0.to_vec();
    let mut rk = Rk4::new(q.len());
    for w in cuts.windows(2) {
        let (a, b) = (w[0], w[1]);
        let n = ((b - a) / 1e-3).ceil().max(1.0) as usize;
        let h = (b - a) / n as f64;
        // Inputs of this stage, evaluated strictly inside it.
        let mut f = |t: f64, q: &[f64], dq: &mut [f64]| {
            let tt = t.clamp(a + 1e-12 * (b - a), b - 1e-12 * (b - a));
            let v = map(q, plan.inputs(tt));
            sys.rhs(q, &v, dq);
        };
        for k in 0..n {
            rk.step(&mut f, a + k as f64 * h, &mut q, h);
        }
    }
    q
}

fn dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>().sqrt()
}

#[test]
fn unicycle_is_steered_through_its_chained_form_by_every_method() {
    let (q0, qf) = ([0.0, 0.0, 0.0], [2.0, 1.0, 0.3]);
    let (z0, zf) = (chained_from_unicycle(q0).unwrap(), chained_from_unicycle(qf).unwrap());
    let p = OpenLoopParams { omega: 2.0, amplitude: 1.0, horizon: 4.0, via_distance: 3.0 };
    for m in Method::ALL {
        let plan = plan_auto(m, &z0, &zf, &p).unwrap();
        let map = |q: &[f64], u: [f64; 2]| unicycle_inputs_from_chained([q[0], q[1], q[2]], u).unwrap();
        let q = drive(&Unicycle, &plan, &q0, &map);
        assert!(dist(&q, &qf) < 1e-6, "{}: ended at {q:?}, goal {qf:?}", m.as_str());
    }
}

#[test]
fn car_is_parked_through_its_chained_form_by_every_method() {
    let l = 2.5;
    let (q0, qf) = ([0.0, 0.0, 0.0, 0.0], [0.0, l, 0.0, 0.0]);
    let (z0, zf) = (chained_from_car(q0, l).unwrap(), chained_from_car(qf, l).unwrap());
    let p = OpenLoopParams { omega: 2.0943951023931953, amplitude: 2.0, horizon: 5.0, via_distance: 5.0 };
    let car = Car { wheelbase: l, drive: Drive::Rear };
    for m in Method::ALL {
        let plan = plan_auto(m, &z0, &zf, &p).unwrap();
        let map = move |q: &[f64], u: [f64; 2]| car_inputs_from_chained([q[0], q[1], q[2], q[3]], u, l).unwrap();
        let q = drive(&car, &plan, &q0, &map);
        assert!(dist(&q, &qf) < 1e-6, "{}: ended at {q:?}, goal {qf:?}", m.as_str());
    }
}

#[test]
fn chained_orders_3_to_6_are_steered_by_every_method() {
    let p = OpenLoopParams::default();
    for n in 3..=6 {
        let x0: Vec<f64> = (0..n).map(|i| 0.1 * i as f64).collect();
        let mut xf: Vec<f64> = (0..n).map(|i| 0.3 - 0.05 * i as f64).collect();
        xf[0] = 1.5;
        for m in Method::ALL {
            let plan = plan_auto(m, &x0, &xf, &p).unwrap();
            let end = plan.final_state();
            assert!(dist(&end, &xf) < 1e-8, "n = {n}, {}: {end:?}", m.as_str());
        }
    }
}
