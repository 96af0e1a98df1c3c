//! "What you see" for parallel parking by open-loop steering (section 3.1).

use super::{num, Equation, Explanation};
use crate::sim::control::open_loop::Method;
use crate::sim::scenario::parking::Parking;

/// The explanation of the parking scene, with the plans' numbers.
pub fn explain(p: &Parking) -> Explanation {
    let o = &p.open_loop;
    let l = p.car.wheelbase;
    let period = std::f64::consts::TAU / o.omega;
    let mut law = Vec::new();
    let mut peaks = Vec::new();
    for out in p.outcomes() {
        peaks.push(format!("{} {} rad", out.method.as_str().replace('_', " "), num(out.max_steer)));
        law.push(match out.method {
            Method::Sinusoids => Equation::new(
                "sinusoids, stage l",
                format!(
                    "u_1 = {} sin({} t),  u_2 = β_l cos((l−2) {} t), each stage {} s",
                    num(o.amplitude),
                    num(o.omega),
                    num(o.omega),
                    num(period)
                ),
                "section 3.1",
            ),
            Method::PiecewiseConstant => Equation::new(
                "piecewise constant",
                format!("u_1 = Δz_1 / T,  u_2 = u_{{2,k}} on 3 intervals of T/3,  T = {} s per leg", num(o.horizon)),
                "section 3.1",
            ),
            Method::Polynomial => Equation::new(
                "polynomial",
                "u_1 = sign(Δz_1),  u_2 = c_0 + c_1 t + c_2 t^2, T = |Δz_1| per leg",
                "section 3.1",
            ),
        });
    }
    Explanation {
        caption: format!(
            "Each car parks sideways by one car length ({} m) with one open-loop method of section 3.1. \
             The plans are made for the car's chained form of order 4 and mapped back to its real inputs, \
             speed v_1 and steering rate v_2. The sinusoidal method steers one chained coordinate per \
             stage: here only z_4 = y has to change, so its first two stages have nothing to do (the car \
             waits, then drives forth and back with u_2 = 0) and the third one parks it. The \
             piecewise-constant and polynomial methods cannot park in one leg (the goal has the start's \
             x, so u_1 = 0), so they drive out {} m to a via point and come back. The Stages plot says \
             what each stage steers; the chained tab shows the z's and u's the plans are made in. None \
             of them respects a real car's steering limit (dashed red, {} rad): the largest |φ| is {}.",
            num(l),
            num(o.via_distance),
            num(p.car.max_steer),
            peaks.join(", ")
        ),
        model: vec![
            Equation::new(
                "car",
                format!("x' = v_1 cos θ,  y' = v_1 sin θ,  θ' = v_1 tan φ / {},  φ' = v_2", num(l)),
                "(1.2.2)",
            ),
            Equation::new("chained form", "z_1' = u_1,  z_2' = u_2,  z_3' = z_2 u_1,  z_4' = z_3 u_1", "(1.3.1)"),
            Equation::new(
                "car → chained",
                format!("z = (x, tan φ / ({} cos^3 θ), tan θ, y),  v_1 = u_1 / cos θ", num(l)),
                "section 1.3",
            ),
        ],
        law,
        notes: vec![
            "Set goal θ to 0.3: the sinusoids' second stage now has work to do.".into(),
            "Raise omega: every stage is shorter and the steering rate peaks grow.".into(),
            "Switch the plots to the chained tab: each method is simple there.".into(),
        ],
    }
}
