//! The chapter-4 controller's parameters: the u2 variant, the memory function of section 4.4, and
//! the gains of (4.2.1) and the Riccati weights.

use super::C_UPPER;
use crate::sim::params::{choose, ParamMeta, ParamVisitor, Tunable};
use serde::{Deserialize, Serialize};

/// The u2 variants by their scene spellings.
pub const U2_VARIANTS: [(&str, U2Variant); 3] =
    [("are", U2Variant::Are), ("dre", U2Variant::Dre), ("dre_printed", U2Variant::DrePrinted)];
/// The memory functions by their scene spellings.
pub const MEMORIES: [(&str, Memory); 3] = [("integral", Memory::Integral), ("min", Memory::Min), ("max", Memory::Max)];

/// Which u2 (scene spelling `"are"`, `"dre"` or `"dre_printed"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum U2Variant {
    /// u2′ (4.2.15): P from the ARE of F0.
    Are,
    /// u2 (4.2.8) with F̂ derived from (4.2.11) (see the module doc).
    Dre,
    /// u2 (4.2.8) with F̂ exactly as (4.2.10) prints it.
    DrePrinted,
}

impl U2Variant {
    /// Legend text with the equation number.
    pub fn label(self) -> &'static str {
        match self {
            U2Variant::Are => "u2′ (4.2.15), ARE",
            U2Variant::Dre => "u2 (4.2.8), DRE, F̂ derived",
            U2Variant::DrePrinted => "u2 (4.2.8), DRE, F̂ as printed (4.2.10)",
        }
    }
}

/// Which memory function g (section 4.4; scene spelling `"integral"`, `"min"` or `"max"`). All
/// have g(t0) = 0, g → c = 1 when z(t0) ≠ 0, and g ≡ 0 when z(t0) = 0.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Memory {
    /// (4.4.1): g = t I / (1 + t I), I = ∫ ‖z‖ dτ.
    Integral,
    /// g = c tanh(t · min_{η ≤ t} (‖z(η)‖ + ‖z(t0)‖)): the minimum is at least ‖z(t0)‖, so
    /// c − g ≤ 2c e^{−2t‖z(t0)‖} is L². (Forms that need z to shrink before g can grow, e.g.
    /// c (1 − min ‖z‖/‖z(t0)‖), are circular and diverge for n ≥ 4: not used.)
    Min,
    /// g = c tanh(t · max_{η ≤ t} ‖z(η)‖): c − g ≤ 2c e^{−2t‖z(t0)‖} is L².
    Max,
}

impl Memory {
    /// g at time t from I = ∫‖z‖, the current ‖z‖ and the running min / max `running` of ‖z‖ at
    /// past step ends; 0 when ‖z(t0)‖ = `z0_norm` = 0.
    pub(super) fn g(self, z0_norm: f64, t: f64, integral: f64, nz: f64, running: f64) -> f64 {
        if z0_norm == 0.0 {
            return 0.0;
        }
        match self {
            Memory::Integral => {
                let ti = t * integral;
                C_UPPER * ti / (1.0 + ti)
            }
            Memory::Min => C_UPPER * (t * running.min(nz + z0_norm)).tanh(),
            Memory::Max => C_UPPER * (t * running.max(nz)).tanh(),
        }
    }

    /// The running min / max after a step that ends with ‖z‖ = `nz`.
    pub(super) fn next_running(self, z0_norm: f64, running: f64, nz: f64) -> f64 {
        match self {
            Memory::Min => running.min(nz + z0_norm),
            Memory::Max => running.max(nz),
            Memory::Integral => running,
        }
    }
}

/// The chapter-4 controller's parameters (`[controller]` of a chapter-4 scene).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SmoothParams {
    /// α of (4.2.1) (1/s), α > β.
    pub alpha: f64,
    /// β of (4.2.1) and of the scaling (4.2.2) (1/s), 0 < β < α.
    pub beta: f64,
    /// Diagonal of Q2 (n − 1 entries), or one entry for q·I.
    pub q2: Vec<f64>,
    /// R2 > 0.
    pub r2: f64,
    /// Which u2: u2′ of (4.2.15) or u2 of (4.2.8).
    pub u2: U2Variant,
    /// The memory function g: (4.4.1), or the running min or max.
    pub memory: Memory,
}

impl SmoothParams {
    /// Checks what the declared ranges cannot: α > β > 0 for (4.2.1), and R2 > 0 for the
    /// Riccati equations.
    pub fn validate(&self) -> Result<(), crate::sim::SimError> {
        use crate::sim::SimError;
        if !(self.alpha > self.beta && self.beta > 0.0) {
            return Err(SimError::invalid(
                "controller.beta",
                &format!("0 < beta < alpha = {} ((4.2.1) needs α > β > 0)", self.alpha),
                self.beta,
            ));
        }
        if !(self.r2 > 0.0 && self.r2.is_finite()) {
            return Err(SimError::invalid("controller.r2", "a positive number", self.r2));
        }
        Ok(())
    }
}

impl Default for SmoothParams {
    /// The text's simulation (section 4.5): α = 1, β = 0.5, Q2 = I, R2 = 1, g of (4.4.1).
    fn default() -> Self {
        SmoothParams { alpha: 1.0, beta: 0.5, q2: vec![1.0], r2: 1.0, u2: U2Variant::Dre, memory: Memory::Integral }
    }
}

impl Tunable for SmoothParams {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        v.real(
            ParamMeta::positive("alpha", "1/s", 0.0, 20.0, "α of u1 = −α x1 + g e^{−βt} (4.2.1); α > β").labelled("α"),
            &mut self.alpha,
        );
        v.real(
            ParamMeta::positive("beta", "1/s", 0.0, 10.0, "β: decay of g e^{−βt} and rate of the scaling (4.2.2)")
                .labelled("β"),
            &mut self.beta,
        );
        let single = self.q2.len() == 1;
        for (i, q) in self.q2.iter_mut().enumerate() {
            let name = format!("q2.{i}");
            let label = if single { "Q2 (× I)".to_string() } else { format!("Q2[{i},{i}]") };
            v.real(
                ParamMeta::positive(&name, "", 0.0, 1e4, "state weight of the Riccati equations").labelled(&label),
                q,
            );
        }
        v.real(ParamMeta::positive("r2", "", 0.0, 1e4, "input weight R2 of u2").labelled("R2"), &mut self.r2);
        choose(
            v,
            ParamMeta::new("u2", "", 0.0, 0.0, "u2′ of (4.2.15) (ARE) or u2 of (4.2.8) (DRE)"),
            &U2_VARIANTS,
            &mut self.u2,
        );
        choose(
            v,
            ParamMeta::new("memory", "", 0.0, 0.0, "memory function g of section 4.4"),
            &MEMORIES,
            &mut self.memory,
        );
    }
}
