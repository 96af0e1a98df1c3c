//! "What you see" for the chapter-4 stabiliser (Fig. 4.1) and the chapter-5 saturated one.

use super::{num, Equation, Explanation};
use crate::sim::control::chained::smooth::U2Variant;
use crate::sim::scenario::saturated::Saturated;
use crate::sim::scenario::smooth::Smooth;

/// (a, b, c) with short numbers.
fn fmt(x: &[f64]) -> String {
    x.iter().map(|v| num(*v)).collect::<Vec<_>>().join(", ")
}

/// The reordered chained form every chained scene integrates.
fn chain_model(n: usize) -> Vec<Equation> {
    let chain = if n == 3 {
        "x_1' = u_1,  x_2' = x_3 u_1,  x_3' = u_2".to_string()
    } else {
        "x_1' = u_1,  x_i' = x_{i+1} u_1 (i = 2..n−1),  x_n' = u_2".to_string()
    };
    vec![
        Equation::new("reordered chained form", chain, "(4.1.1)"),
        Equation::new("its fields", "g_1 = (1, x_3, …, x_n, 0)^T,  g_2 = (0, …, 0, 1)^T", "(4.1.1)"),
        Equation::new("unicycle in (4.1.1)", "x_1 = x,  x_2 = y,  x_3 = tan θ", "(1.3.1), (4.1.1)"),
    ]
}

/// The explanation of the chapter-4 scene.
pub fn smooth(s: &Smooth) -> Explanation {
    let c = &s.controller;
    let x = &s.start.initial_state;
    let u2 = match c.u2 {
        U2Variant::Are => ("u_2' = −R_2^{−1} B^T P ξ, P from the algebraic Riccati equation of F_0", "(4.2.15)"),
        U2Variant::Dre => {
            ("u_2 = −R_2^{−1} B^T P(t) ξ, P(t) from the differential Riccati equation", "(4.2.8), (4.2.11)")
        }
        U2Variant::DrePrinted => ("u_2 = −R_2^{−1} B^T P(t) ξ, F̂ as (4.2.10) prints it", "(4.2.8), (4.2.10)"),
    };
    Explanation {
        caption: format!(
            "A smooth, time-varying feedback drives the chained system to the origin from x(0) = ({}). \
             Brockett's condition (section 2.4) rules out any smooth u(x); this law escapes it by \
             depending on time. u_1 decays like e^{{−βt}} but is kept away from zero by the memory \
             term g, which grows while the state is away from the origin; the scaling ξ_i = x_i \
             e^{{(n−i)βt}} of (4.2.2) turns the rest of the chain into a linear system whose gain comes \
             from a Riccati equation. Watch ‖x‖ settle (about 9 s at 5 %) and the model difference of \
             Fig. 4.1e: the smaller it is, the better u_2 of (4.2.8) knows the scaled system.",
            fmt(x)
        ),
        model: chain_model(x.len()),
        law: vec![
            Equation::new("u_1", format!("u_1 = −{} x_1 + g(z, t) e^{{−{} t}}", num(c.alpha), num(c.beta)), "(4.2.1)"),
            Equation::new("memory", "g = t I / (1 + t I),  I = ∫_0^t ‖z‖ dτ", "(4.4.1)"),
            Equation::new("scaling", format!("ξ_i = x_i e^{{(n−i) {} t}}", num(c.beta)), "(4.2.2)"),
            Equation::new("u_2", u2.0, u2.1),
        ],
        notes: vec![
            "Set controller.u2 to \"are\": settling is slower and the model difference larger.".into(),
            "Drag the start: the law settles from anywhere, x_1(0) = 0 included.".into(),
        ],
    }
    .with_imperfections(s.imperfections_described())
}

/// The explanation of a chapter-5 scene.
pub fn saturated(s: &Saturated) -> Explanation {
    let c = &s.controller;
    let x = &s.start.initial_state;
    let r = s.saturated_run();
    let t1 = r.t1.map_or("not reached".to_string(), |t| format!("{} s", num(t)));
    let t2 = r.t2.map_or("not reached".to_string(), |t| format!("{} s", num(t)));
    let eps = c.epsilon.iter().map(|e| num(*e)).collect::<Vec<_>>().join(", ");
    Explanation {
        caption: format!(
            "The same chained system, now with bounded inputs |u_1| ≤ {} and |u_2| ≤ {} (5.1.1), from \
             x(0) = ({}). u_1 is held at its bound, −k δ_1, so x_1 runs down linearly; meanwhile a \
             nested saturation of the transformed state w drives the rest of the chain, never asking \
             for more than δ_2. At t_1 (here {t1}) the law switches branch: if w has reached its box \
             Ω_1 before x_1 enters the buffer |x_1| ≤ d = {}, x_1 simply continues to zero (branch 1); \
             otherwise x_1 is driven through the buffer to −d and back (branch 2). At t_2 ({t2}) x_1 = 0 \
             and the inputs stop. The input bars show u_1 and u_2 against their bounds.",
            num(c.delta1),
            num(c.delta2),
            fmt(x),
            num(c.d)
        ),
        model: chain_model(x.len()),
        law: vec![
            Equation::new("u_1", format!("u_1 = −sign(x_1(t_0)) {} · {}", num(c.k), num(c.delta1)), "(5.2.4)"),
            Equation::new("u_2", format!("u_2 = −Σ ε_i sat(k δ_1 w_i / ε_i),  ε = ({eps})"), "(5.2.6)"),
            Equation::new("w", "w_{n−1−i} = Σ_{j≤i} C(i, j) y_{n−1−j}", "(5.2.7)"),
            Equation::new("buffer", format!("|x_1| ≤ d = {},  t_d = {} s", num(c.d), num(r.t_d)), "section 5.2"),
        ],
        notes: vec![
            "Compare case 1 (t_1 ≤ t_d, branch 1) and case 2 (t_1 > t_d, branch 2).".into(),
            "Lower controller.d: the buffer shrinks and t_d comes later.".into(),
        ],
    }
    .with_imperfections(s.imperfections_described())
}

impl Explanation {
    /// The explanation with issue 18's imperfections (one line each) told in its caption and
    /// notes; unchanged when there are none.
    fn with_imperfections(mut self, lines: Vec<String>) -> Self {
        if lines.is_empty() {
            return self;
        }
        self.caption.push_str(
            " Imperfect world (issue 18): the theorems assume an exact state, an exact model and inputs \
             applied at once; here they are not, so compare the run with the ideal one (remove the \
             tables) and read the final error in the quantities.",
        );
        self.notes.extend(lines.into_iter().map(|l| format!("On: {l}.")));
        self
    }
}
