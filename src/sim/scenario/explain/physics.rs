//! "What you see" for the chapter-1 vehicles on rigid-body physics (rapier): the car, the
//! differential-drive unicycle and the hopping robot, each beside its kinematic ghost.

use super::{num, Equation, Explanation};
use crate::sim::scenario::physics::car::{CarPhysics, Lane};
use crate::sim::scenario::physics::car_lane::CarController;
use crate::sim::scenario::physics::hopper::HopperPhysics;
use crate::sim::scenario::physics::unicycle::UnicyclePhysics;

/// The lanes as "dry (μ = 0.9), ice (μ = 0.05)".
fn lanes_text(lanes: &[Lane]) -> String {
    let items: Vec<String> = lanes.iter().map(|l| format!("{} (μ = {})", l.label, num(l.mu))).collect();
    items.join(", ")
}

/// The explanation of the car on physics.
pub fn car(c: &CarPhysics) -> Explanation {
    let law = match &c.controller {
        CarController::OpenLoop { speed_scale, .. } => Equation::new(
            "the inputs",
            format!(
                "section 3.1's open-loop plan on the chained form, played {}× as fast: v(t) = s v_plan(s t)",
                num(*speed_scale)
            ),
            "section 3.1",
        ),
        _ => Equation::new("the inputs", "chapter 5's saturated law on the measured pose, through (1.3.1)", "(5.2.4)"),
    };
    Explanation {
        caption: format!(
            "The same car drives the same manoeuvre in {} lanes: {}. Here it is a rigid body with four \
             wheels in Coulomb contact with the ground, so its tyres can slide sideways, which the \
             rolling-without-slipping constraint of (1.2.2) forbids. Beside each physical car drives \
             its ghost: the kinematic model fed the same inputs. Where friction is high the two agree; \
             on ice, or driven fast, the car slips (the tracks turn red) and ends away from its goal \
             while the ghost parks.",
            c.lanes.len(),
            lanes_text(&c.lanes)
        ),
        model: vec![
            Equation::new("the ghost", "x' = v_1 cos θ,  y' = v_1 sin θ,  θ' = v_1 tan φ / l,  φ' = v_2", "(1.2.2)"),
            Equation::new("its constraint", "ẋ sin θ − ẏ cos θ = 0 (no sideways slip)", "(1.1.1)"),
        ],
        law: vec![law],
        notes: vec!["Drag μ, the speed scale or the slope in the panel; drag a friction patch.".into()],
    }
}

/// The explanation of the differential-drive robot on physics.
pub fn unicycle(u: &UnicyclePhysics) -> Explanation {
    Explanation {
        caption: format!(
            "A differential-drive robot (two driven wheels and a ball caster) is stabilised to the \
             origin by chapter 4's smooth time-varying law, computed on its measured pose through the \
             unicycle-to-chained transform, in {} lanes: {}. The ghost is the same law closing the \
             loop on the ideal unicycle (1.2.1). With grip the robot follows its ghost; on a slippery \
             floor the wheels spin and slide and the robot lags behind.",
            u.lanes.len(),
            lanes_text(&u.lanes)
        ),
        model: vec![Equation::new("the ghost", "x' = v_1 cos θ,  y' = v_1 sin θ,  θ' = v_2", "(1.2.1)")],
        law: vec![Equation::new(
            "the law",
            "u_1 of (4.2.1) and u_2 from the Riccati equation on the chained form (1.3.1)",
            "(4.2.1), (4.2.15)",
        )],
        notes: vec!["Change a lane's μ in the panel and watch the two paths part.".into()],
    }
}

/// The explanation of the hopping robot in flight.
pub fn hopper(h: &HopperPhysics) -> Explanation {
    Explanation {
        caption: format!(
            "A hopping robot in flight: a body and a leg joined at the hip, the leg sliding in and out, \
             no gravity and no ground. With nothing to push against its angular momentum stays zero, \
             yet loops of its shape (hip out, leg out, hip back, leg in) turn the whole robot: a \
             nonholonomic constraint from conservation of momentum, not from wheels. The physics \
             engine computes the body's angle; the ghost integrates (1.2.3) along the same shape path. \
             It starts at θ = {}, l_l = {}.",
            num(h.start[0]),
            num(h.start[1])
        ),
        model: vec![Equation::new(
            "the hopper",
            "θ' = v_1,  l_l' = v_2,  φ' = I v_1 / (I + m (l_u + l_l)²)",
            "(1.2.3)",
        )],
        law: vec![Equation::new(
            "the shape loop",
            "piecewise-constant hip and leg rates around a rectangle in (θ, l_l): a Lie-bracket motion",
            "(2.2.1)",
        )],
        notes: vec!["The angular-momentum plot shows how well the physics keeps it at zero.".into()],
    }
}
