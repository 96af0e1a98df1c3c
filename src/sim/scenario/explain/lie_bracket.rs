//! "What you see" for the Lie-bracket scene (section 2.2, Fig. 2.1).

use super::{num, Equation, Explanation};
use crate::sim::scenario::lie_bracket::LieBracket;

/// (a, b, c) with short numbers.
fn vec_text(v: &[f64]) -> String {
    format!("({})", v.iter().map(|x| num(*x)).collect::<Vec<_>>().join(", "))
}

/// The explanation of the Lie-bracket scene, with the run's numbers.
pub fn explain(s: &LieBracket) -> Explanation {
    let eps = s.params.epsilon;
    let l = s.params.wheelbase;
    let mut law = vec![Equation::new(
        "the four flows",
        format!("(v_1, v_2) = (1, 0), (0, 1), (−1, 0), (0, −1), each for ε = {} s", num(eps)),
        "Fig. 2.1",
    )];
    for o in s.outcomes() {
        law.push(Equation::new(
            &format!("{} after one cycle", o.name),
            format!(
                "q(4ε) − q(0) = {} ≈ ε^2[g_1, g_2](q(0)) = {}",
                vec_text(&o.net_displacement),
                vec_text(&o.bracket_prediction)
            ),
            "(2.2.1)",
        ));
    }
    Explanation {
        caption: format!(
            "Three vehicles run the same four flows: ε = {} s along g_1, then g_2, then −g_1, then −g_2. \
             Each flow alone is a motion the vehicle can make (drive, turn, swing the hip); the cycle as \
             a whole is not: it leaves the vehicle displaced by ε^2[g_1, g_2] + O(ε^3) (2.2.1), in a \
             direction no single input gives. The unicycle slides sideways, the car turns on the spot \
             (its sideways slide needs a second bracket [g_1, [g_1, g_2]]: degree of nonholonomy 3), the \
             hopper in flight re-orients its leg. The arrows at each vehicle are g_1 (blue), g_2 (green), \
             [g_1, g_2] (red) and [g_1, [g_1, g_2]] (purple) at the state shown, drawn as what they do to \
             the body: straight arrows move it, curved ones turn it; the thick arrow is the flow applied \
             now. Dashed red is the prediction ε^2[g_1, g_2] at the start of the current cycle, black (measured) \
             what that cycle actually did. The hopper's arrows live in its configuration space (θ, l_l, φ), drawn \
             in the small frame beside it.",
            num(eps)
        ),
        model: vec![
            Equation::new("unicycle", "x' = v_1 cos θ,  y' = v_1 sin θ,  θ' = v_2", "(1.2.1)"),
            Equation::new("its fields", "g_1 = (cos θ, sin θ, 0)^T,  g_2 = (0, 0, 1)^T", "(1.2.1)"),
            Equation::new(
                "Lie bracket",
                "[g_1, g_2] = (∂g_2/∂q) g_1 − (∂g_1/∂q) g_2 = (sin θ, −cos θ, 0)^T",
                "Definition 2",
            ),
            Equation::new(
                "car",
                format!("g_1 = (cos θ, sin θ, tan φ / {}, 0)^T,  g_2 = (0, 0, 0, 1)^T", num(l)),
                "(1.2.2)",
            ),
            Equation::new("its bracket", format!("[g_1, g_2] = (0, 0, −1 / ({} cos^2 φ), 0)^T", num(l)), "(1.2.2)"),
            Equation::new("hopper", "g_1 = (1, 0, I / (I + m(l_u + l_l)^2))^T,  g_2 = (0, 1, 0)^T", "(1.2.3)"),
        ],
        law,
        notes: vec![
            "Press top (key T) to look from above: the displacements are planar.".into(),
            "Halve ε: the net displacement drops to a quarter, as ε^2 says.".into(),
            "Step with ◀ ▶ (or the arrow keys) and watch which arrow is thick.".into(),
        ],
    }
}
