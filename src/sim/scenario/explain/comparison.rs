//! "What you see" for the comparison of section 4.5 and for Brockett's obstruction (section 2.4).

use super::{num, Equation, Explanation};
use crate::sim::control::chained::static_lqr::StaticLqr;
use crate::sim::control::chained::ChainedLaw;
use crate::sim::scenario::comparison::Comparison;

/// The orderings of chapters 1–2 and 4, and which direction is hard for whom.
const ORDERINGS: &str = "The same numbers name different states in the two orderings. Chapters 1–3 \
write the unicycle's chained form (1.3.1) as (x, tan θ, y); chapter 4 reorders it (4.1.1) as \
(x, y, tan θ). The hard direction is the sideways offset y, the direction of [g_1, g_2]: it is x_3 \
in (1.3.1) and x_2 in (4.1.1).";

/// The model equations shown for every chained comparison.
fn model() -> Vec<Equation> {
    vec![
        Equation::new("chained form, chapter 4", "x_1' = u_1,  x_2' = x_3 u_1,  x_3' = u_2", "(4.1.1)"),
        Equation::new("its fields", "g_1 = (1, x_3, 0)^T,  g_2 = (0, 0, 1)^T", "(4.1.1)"),
        Equation::new("chained form, chapters 1–3", "x_1' = u_1,  x_2' = u_2,  x_3' = x_2 u_1", "(1.3.1)"),
        Equation::new("unicycle in (1.3.1)", "x_1 = x,  x_2 = tan θ,  x_3 = y", "section 1.3"),
    ]
}

/// Each running law with its current values.
fn laws(c: &Comparison) -> Vec<Equation> {
    let mut out = Vec::new();
    for id in &c.controllers {
        let e = match id.as_str() {
            "smooth" => Equation::new(
                "chapter 4 (smooth)",
                format!(
                    "u_1 = −{} x_1 + g(z, t) e^{{−{} t}},  u_2 = −R_2^{{−1}} B^T P(t) ξ",
                    num(c.smooth.alpha),
                    num(c.smooth.beta)
                ),
                "(4.2.1), (4.2.8)",
            ),
            "sigma" => Equation::new(
                "σ-process",
                format!(
                    "t < {} s: u_1 = {}, u_2 = 0;  then u_1 = −{} x_1, u_2 = −K ξ, ξ_3 = x_3 / x_1",
                    num(c.sigma.t_s),
                    num(c.sigma.u1_open),
                    num(c.sigma.k)
                ),
                "section 3.2",
            ),
            "pomet" => Equation::new("Pomet", "u_1 = −x_1 + x_3 cos t,  u_2 = −x_2 + x_3^2 sin t", "(4.5.1)"),
            "rho_exp" => Equation::new(
                "ρ-exponential",
                format!("u_1 = −x_1 + λ x_3 cos t,  u_2 = −x_2 + λ^3 x_3^2 sin t,  V(t, Δ_λ x) = {}", num(c.rho_exp.c)),
                "(4.5.2), (4.5.3)",
            ),
            "periodic" => Equation::new(
                "Teel–Murray–Walsh (power form ξ)",
                "u_1 = −ξ_1 − ξ_3^2 (sin t − cos t),  u_2 = −ξ_2 − c_1 ξ_3 cos t",
                "section 3.3",
            ),
            "dynamic_u1" => Equation::new(
                "dynamic u_1 [58]",
                format!(
                    "u_1' = −({} + {}) u_1 − {}·{} x_1,  u_2 = −K ξ",
                    num(c.dynamic_u1.k1),
                    num(c.dynamic_u1.zeta),
                    num(c.dynamic_u1.k1),
                    num(c.dynamic_u1.zeta)
                ),
                "section 3.3",
            ),
            "tian_li" => Equation::new(
                "Tian–Li [70]",
                format!("u_1 = e^{{−{} t}} f(t),  u_2 = −K ξ", num(c.tian_li.beta)),
                "section 3.3",
            ),
            "static_lqr" => {
                let mut law = StaticLqr::new(c.static_lqr.clone());
                let [k1, k2] = match law.start(&[0.0, 0.0, 1.0], 1.0, &mut []) {
                    Ok(()) => law.gains(),
                    Err(_) => [f64::NAN; 2],
                };
                Equation::new(
                    "static LQR of the linearisation (1.3.1)",
                    format!("u_1 = −{} x_1,  u_2 = −{} x_2,  gain 0 on x_3", num(k1), num(k2)),
                    "section 2.4",
                )
            }
            _ => continue,
        };
        out.push(e);
    }
    out
}

/// The explanation of a comparison scene.
pub fn explain(c: &Comparison) -> Explanation {
    if c.shows_brockett() {
        return brockett(c);
    }
    let x = &c.start.initial_state;
    let reading = if c.reading == "literal" {
        format!(
            "This is the text's literal reading: the numbers ({}) are handed to each law in its own \
             coordinates, so the laws written in (1.3.1) or the power form (σ, Pomet, ρ-exp, periodic) \
             start from the sideways offset, their hard direction, while the chapter-4, [58] and [70] \
             laws start from a heading error. Pomet and the periodic law have not settled after {} s.",
            fmt(x),
            num(c.sim.duration)
        )
    } else {
        format!(
            "Every law starts from one physical state, x(0) = ({}) of (4.1.1), mapped into its own \
             coordinates (the list under Quantities). Press the Edit button for the text's literal \
             reading, which hands the same numbers to every law and so starts some of them from their \
             hard direction.",
            fmt(x)
        )
    };
    Explanation {
        caption: format!(
            "Seven stabilisers drive the same third-order chained system, the unicycle's chained \
             form, to the origin. Each marker is one law's state; the table measures what Table 4.1 \
             only states: how fast each settles, how large and how smooth its inputs are. {ORDERINGS} \
             {reading}"
        ),
        model: model(),
        law: laws(c),
        notes: vec![
            "Drag the white ring to move the start; the table and the title follow.".into(),
            "Compare the u_1 plots: σ-process jumps at t_s, the others are continuous.".into(),
        ],
    }
}

/// The Brockett scene: the static law beside the time-varying one.
fn brockett(c: &Comparison) -> Explanation {
    let x = &c.start.initial_state;
    Explanation {
        caption: format!(
            "Why smooth static feedback fails (Brockett's condition, section 2.4). Near the origin a \
             static input u(x) can only produce velocities u_1 g_1(x) + u_2 g_2(x); at 0 they fill \
             the blue plane. The red direction [g_1, g_2](0), the unicycle's sideways slide, is not in it, \
             and no input at any nearby state gives it: the image of (x, u) ↦ Σ u_k g_k(x) contains no \
             neighbourhood of 0, which Brockett's necessary condition requires. So the LQR of the \
             linearisation has gain 0 on that direction and, from the sideways start x(0) = ({}) of \
             (4.1.1) (the unicycle at y = 1 m, facing along its goal), it never moves. The chapter-4 \
             law is time-varying: its u_1 = −α x_1 + g e^{{−βt}} keeps moving x_1, and the moving x_1 \
             lets u_2 reach the sideways direction through the bracket. {ORDERINGS}",
            fmt(x)
        ),
        model: model(),
        law: laws(c),
        notes: vec![
            "Drag the start off the x_2 axis: the static law then drives x_1 and x_3 to 0 and freezes x_2 wherever it is."
                .into(),
            "Raise static_lqr.q1 or q2: the gains grow, the frozen sideways offset stays.".into(),
        ],
    }
}

/// (a, b, c) with short numbers.
fn fmt(x: &[f64]) -> String {
    x.iter().map(|v| num(*v)).collect::<Vec<_>>().join(", ")
}

/// The unicycle pose a third-order chained state (4.1.1) stands for, and what kind of offset
/// it is: "x = 0, y = 1, θ = 0: sideways, the hard direction". Empty for other orders.
pub fn physical_start(x: &[f64]) -> String {
    if x.len() != 3 {
        return String::new();
    }
    let z = crate::sim::model::chained::chained_from_reordered(x);
    let q = crate::sim::model::unicycle::unicycle_from_chained([z[0], z[1], z[2]]);
    let zero = |v: f64| v.abs() < 1e-12;
    let kind = match (zero(q[0]), zero(q[1]), zero(q[2])) {
        (true, false, true) => ": sideways, the hard direction [g₁, g₂]",
        (true, true, false) => ": heading only",
        (false, true, true) => ": along the way (x only)",
        (true, true, true) => ": at the goal",
        _ => "",
    };
    format!("x = {}, y = {}, θ = {}{kind}", num(q[0]), num(q[1]), num(q[2]))
}
