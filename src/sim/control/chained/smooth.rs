//! Chapter 4: the smooth, time-varying, aperiodic pure-feedback stabiliser of the chained
//! system (4.1.1), any order n ≥ 3.
//!
//! - u1 = −α x1 + g(z, t) e^{−βt} (4.2.1), α > β > 0, with a memory function g of section 4.4:
//!   `"integral"` is (4.4.1), g = t I / (1 + t I) with I = ∫₀ᵗ ‖z‖ dτ carried as a state of the
//!   simulation; `"min"` and `"max"` use the running minimum / maximum of ‖z‖ (the text lists
//!   min and max of l(‖z‖) as memory functions without giving one; see [`Memory`]).
//! - The global state scaling (4.2.2) ξ_i = z_i e^{(n−1−i)βt}, with its ‖z(t0)‖ = 0 branch (ξ ≡ 0,
//!   g ≡ 0, u2 ≡ 0, u1 = −α x1), and the transformed pair F(z, t) of (4.2.5).
//! - u2 = −R2⁻¹ Bᵀ P ξ in three variants ([`U2Variant`]): `"are"` is u2′ of (4.2.15) with P from
//!   the ARE of F0; `"dre"` and `"dre_printed"` are u2 of (4.2.8) with P̂(t) from the DRE (4.2.9)
//!   for F̂(t) = F0 + φ(t) A.
//!
//! **The two F̂ (reading of (4.2.10)).** The text approximates g − c ≈ (g̲ − c) e^{−(α−β)(t−t0)}
//! and substitutes it into (4.2.11). Doing so:
//! ∫_{t0}^{t} e^{−(α−β)(t−τ)} (g̲ − c) e^{−(α−β)(τ−t0)} dτ = (g̲ − c)(t − t0) e^{−(α−β)(t−t0)}, so
//! F_t ≈ [(g̲ − c) − γ − α (g̲ − c)(t − t0)] e^{−(α−β)(t−t0)} A.
//! Deriving (4.2.11) from (4.2.6)–(4.2.7) gives γ = α [x1(t0) e^{βt0} − c/(α−β)] (the text prints
//! cβ/(α−β), a typo: with it the constant term would not match (4.2.10) unless β = 1). Hence
//! - derived (`"dre"`): φ(t) = [g̲ + βc/(α−β) − α x1(t0) e^{βt0} − α (g̲ − c)(t − t0)] e^{−(α−β)(t−t0)},
//! - printed (`"dre_printed"`, (4.2.10) as printed): φ(t) = [g̲ + βc/(α−β) + α (g̲ − c)(t − t0)] e^{−(α−β)(t−t0)}.
//!
//! They agree in the constant term when x1(t0) = 0 and differ in the sign of the (t − t0) term.
//! Only the derived one makes ‖F_t − F̂_t‖ smaller than ‖F_t‖ (Fig. 4.1e) — tested below.
//! Here t0 = 0, c = 1 and g̲ = g(t0) = 0 for all three memory functions.
//!
//! **Reading the law.** [`SmoothLaw::control_plain`] is the law exactly as written above, with
//! nothing carried between calls; start there. The runs use [`ChainedLaw::control`], the same
//! inputs with e^{βt} carried across RK4's stage times ([`ExpCache`]) and P̂'s last row kept for
//! the repeated stage time, one copy per order so the loops unroll; a test holds the two runs
//! within rounding of each other.

use crate::sim::math::riccati::{solve_are, AreSolution, DreProblem, DreTable};
use crate::sim::params::{choose, ParamMeta, ParamVisitor, Tunable};
use crate::sim::SimError;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use super::{ChainedLaw, Coords, ExpCache};

/// Upper bound c of the memory function (section 4.2.1); (4.4.1) has c = 1.
pub const C_UPPER: f64 = 1.0;
/// Lower bound g̲ = g(t0) of the memory functions used here.
pub const G_LOWER: f64 = 0.0;
/// Largest order n supported (the scaling e^{(n−2)βt} grows fast; the matrices stay small).
pub const MAX_ORDER: usize = 9;
/// Node spacing of the DRE table (s): 1/64 s, so that the nodes k/64 are exact in floating point
/// and tables integrated back from different horizons (multiples of it) share their nodes. With
/// the sixth-order steps the table meets the equation to ~2e-10 (its residual), as the earlier
/// extrapolated-RK4 table did at 0.01 s, for 36 % fewer nodes; the cubic Hermite interpolation
/// between nodes moves the reference run's states by ~2e-8 (tested).
pub const DRE_TABLE_STEP: f64 = 1.0 / 64.0;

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
    fn g(self, z0_norm: f64, t: f64, integral: f64, nz: f64, running: f64) -> f64 {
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
    fn next_running(self, z0_norm: f64, running: f64, nz: f64) -> f64 {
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

/// The chapter-4 law, ready to simulate with [`super::simulate_law`] (state: x in (4.1.1) order;
/// one internal state, I = ∫ ‖z‖ dτ).
#[derive(Debug, Clone)]
pub struct SmoothLaw {
    /// The parameters it was built from.
    pub params: SmoothParams,
    variant: U2Variant,
    memory: Memory,
    m: usize,
    q: DMatrix<f64>,
    f0: DMatrix<f64>,
    are: Option<AreSolution>,
    dre: Option<std::sync::Arc<DreTable>>,
    /// Last row of P (ARE) divided by R2.
    k_are: Vec<f64>,
    z0_norm: f64,
    x1_0: f64,
    running: f64,
    /// The last (t, e^{βt}, R2⁻¹ × last row of P̂(t)): RK4 asks twice at each half step and once
    /// more at each step's end, so half the evaluations reuse it.
    /// (Separate cells: the row is read entry by entry, never copied as a whole.)
    cache: StageCache,
    /// 1 / R2.
    inv_r2: f64,
    /// e^{βt} carried across RK4's stage times ([`ExpCache`]).
    exp_beta: ExpCache,
    /// The DRE table's node spacing ([`DRE_TABLE_STEP`]; finer in tests).
    dre_step: f64,
}

/// The last (t, e^{−βt}, R2⁻¹ × last row of P̂(t)) the law was asked at: RK4 asks twice at each
/// half step and once more at each step's end, so half the evaluations reuse it.
#[derive(Debug, Clone)]
struct StageCache {
    t: std::cell::Cell<f64>,
    e_inv: std::cell::Cell<f64>,
    row: [std::cell::Cell<f64>; MAX_ORDER],
}

impl Default for StageCache {
    fn default() -> Self {
        StageCache { t: std::cell::Cell::new(f64::NAN), e_inv: std::cell::Cell::new(0.0), row: Default::default() }
    }
}

/// The time function φ of F̂(t) = F0 + φ(t) A, for variant `v` (0 for the ARE).
pub fn phi(v: U2Variant, alpha: f64, beta: f64, x1_0: f64, t: f64) -> f64 {
    phi_with_decay(v, alpha, beta, x1_0, t, (-(alpha - beta) * t).exp())
}

/// e^{rate · i · step} for i = 0..count, from 64 + count/64 exponentials: e^{rate (64 b + r) step} =
/// e^{rate 64 b step} e^{rate r step}, within a few ulp of the exponential of each product.
pub fn exp_grid(rate: f64, step: f64, count: usize) -> Vec<f64> {
    const LO: usize = 64;
    let lo: Vec<f64> = (0..LO.min(count)).map(|r| (rate * (r as f64 * step)).exp()).collect();
    let mut out = Vec::with_capacity(count);
    let mut b = 0;
    while out.len() < count {
        let hi = (rate * ((b * LO) as f64 * step)).exp();
        let take = LO.min(count - out.len());
        out.extend(lo[..take].iter().map(|l| hi * l));
        b += 1;
    }
    out
}

/// The coefficient of A in F_t(z, t) (4.2.7), g − α x1 e^{βt} + cβ/(α − β), with e^{βt} = `eb`.
fn f_t_coefficient(alpha: f64, beta: f64, x1: f64, g: f64, eb: f64) -> f64 {
    g - alpha * x1 * eb + C_UPPER * beta / (alpha - beta)
}

/// [`phi`] with e^{−(α−β)t} given.
fn phi_with_decay(v: U2Variant, alpha: f64, beta: f64, x1_0: f64, t: f64, decay: f64) -> f64 {
    let (c, gl) = (C_UPPER, G_LOWER);
    match v {
        U2Variant::Are => 0.0,
        // Derived from (4.2.11) with the corrected γ (module doc).
        U2Variant::Dre => (gl + beta * c / (alpha - beta) - alpha * x1_0 - alpha * (gl - c) * t) * decay,
        // (4.2.10) as printed.
        U2Variant::DrePrinted => (gl + beta * c / (alpha - beta) + alpha * (gl - c) * t) * decay,
    }
}

impl SmoothLaw {
    /// Validates the parameters (α > β > 0, Q2 length, choices) for order `n`.
    pub fn new(params: SmoothParams) -> Result<Self, SimError> {
        let (variant, memory) = (params.u2, params.memory);
        if !(params.alpha > params.beta && params.beta > 0.0) {
            return Err(SimError::invalid(
                "controller.beta",
                &format!("0 < beta < alpha = {} ((4.2.1) needs α > β > 0)", params.alpha),
                params.beta,
            ));
        }
        if !(params.r2 > 0.0 && params.r2.is_finite()) {
            return Err(SimError::invalid("controller.r2", "a positive number", params.r2));
        }
        let exp_beta = ExpCache::new(params.beta);
        Ok(SmoothLaw {
            params,
            variant,
            memory,
            m: 0,
            q: DMatrix::zeros(0, 0),
            f0: DMatrix::zeros(0, 0),
            are: None,
            dre: None,
            k_are: Vec::new(),
            z0_norm: 0.0,
            x1_0: 0.0,
            running: 0.0,
            cache: StageCache::default(),
            exp_beta,
            inv_r2: 1.0,
            dre_step: DRE_TABLE_STEP,
        })
    }

    /// The u2 variant.
    pub fn variant(&self) -> U2Variant {
        self.variant
    }

    /// The ARE solution of {F0, B} (after `start`).
    pub fn are(&self) -> Option<&AreSolution> {
        self.are.as_ref()
    }

    /// The DRE table (after `start`, DRE variants only).
    pub fn dre(&self) -> Option<&DreTable> {
        self.dre.as_deref()
    }

    /// True when z(t0) = 0 (the (4.2.2) branch where ξ ≡ 0).
    pub fn z0_is_zero(&self) -> bool {
        self.z0_norm == 0.0
    }

    /// The memory function g at time t from I = ∫‖z‖, the current ‖z‖ and the running
    /// min / max `running` of ‖z‖ at past step ends.
    pub fn g(&self, t: f64, integral: f64, nz: f64) -> f64 {
        self.g_with(t, integral, nz, self.running)
    }

    /// [`SmoothLaw::g`] with the running min / max given.
    fn g_with(&self, t: f64, integral: f64, nz: f64, running: f64) -> f64 {
        self.memory.g(self.z0_norm, t, integral, nz, running)
    }

    /// The running min / max after a step that ends with ‖z‖ = `nz`.
    fn next_running(&self, running: f64, nz: f64) -> f64 {
        self.memory.next_running(self.z0_norm, running, nz)
    }

    /// φ(t) of this law's F̂ (0 for the ARE variant).
    pub fn phi(&self, t: f64) -> f64 {
        phi(self.variant, self.params.alpha, self.params.beta, self.x1_0, t)
    }

    /// The coefficient of A in F_t(z, t) (4.2.7): g − α x1 e^{βt} + cβ/(α − β).
    pub fn f_t(&self, t: f64, x1: f64, g: f64) -> f64 {
        self.f_t_with(x1, g, (self.params.beta * t).exp())
    }

    /// [`SmoothLaw::f_t`] with e^{βt} given.
    fn f_t_with(&self, x1: f64, g: f64, eb: f64) -> f64 {
        f_t_coefficient(self.params.alpha, self.params.beta, x1, g, eb)
    }

    /// P̂(t) (the DRE table, or the constant ARE solution).
    pub fn p_hat(&self, t: f64) -> DMatrix<f64> {
        match (&self.dre, &self.are) {
            (Some(d), _) => d.p_at(t),
            (None, Some(a)) => a.p.clone(),
            _ => DMatrix::zeros(self.m, self.m),
        }
    }

    /// P̂(t) row-major into `out` (length (n − 1)²), without allocating.
    pub fn p_hat_into(&self, t: f64, out: &mut [f64]) {
        match (&self.dre, &self.are) {
            (Some(d), _) => d.p_into(t, out),
            (None, Some(a)) => {
                for (k, o) in out.iter_mut().enumerate() {
                    *o = a.p[(k / self.m, k % self.m)];
                }
            }
            _ => out.fill(0.0),
        }
    }

    /// The scaled state ξ of (4.2.2) at time t from z.
    pub fn xi(&self, t: f64, z: &[f64], out: &mut [f64]) {
        let e = (self.params.beta * t).exp();
        let m = z.len();
        let mut s = 1.0;
        for i in (0..m).rev() {
            out[i] = if self.z0_norm == 0.0 { 0.0 } else { z[i] * s };
            s *= e;
        }
    }

    /// The law as (4.2.1), (4.2.2) and (4.2.8) write it, with nothing carried between calls:
    /// u1 = −α x1 + g(z, t) e^{−βt} and u2 = −R2⁻¹ Bᵀ P̂(t) ξ with ξ_i = z_i e^{(n−1−i)βt}
    /// (P̂ = P of the ARE for u2′ (4.2.15)). Read this first: [`ChainedLaw::control`] computes the
    /// same inputs with e^{βt} carried across RK4's stages ([`ExpCache`]) and P̂'s last row kept
    /// for the repeated stage time, and a test holds the two runs together.
    pub fn control_plain(&self, t: f64, x: &[f64], internal: &[f64]) -> [f64; 2] {
        let alpha = self.params.alpha;
        if self.z0_norm == 0.0 {
            return [-alpha * x[0], 0.0];
        }
        let z = &x[1..];
        let nz = z.iter().map(|v| v * v).sum::<f64>().sqrt();
        let g = self.g(t, internal[0], nz);
        let e = (self.params.beta * t).exp();
        let u1 = -alpha * x[0] + g / e;
        let p = self.p_hat(t);
        let m = z.len();
        let u2 = -(0..m).map(|j| p[(m - 1, j)] * z[j] * e.powi((m - 1 - j) as i32)).sum::<f64>() / self.params.r2;
        [u1, u2]
    }

    /// [`ChainedLaw::control`] for m = n − 1 = `M` (after `start`, which checks 3 ≤ n ≤ 9).
    #[inline(always)]
    fn control_m<const M: usize>(&self, t: f64, x: &[f64], internal: &[f64], dinternal: &mut [f64]) -> [f64; 2] {
        let z: &[f64; M] = x[1..=M].try_into().expect("state of order M + 1");
        let nz = z.iter().map(|v| v * v).sum::<f64>().sqrt();
        dinternal[0] = nz;
        let alpha = self.params.alpha;
        if self.z0_norm == 0.0 {
            return [-alpha * x[0], 0.0];
        }
        let g = self.g(t, internal[0], nz);
        let c = &self.cache;
        let ct = c.t.get();
        if ct != t {
            match &self.dre {
                Some(d) => {
                    let row = d.row_at_fixed::<M>(t, M - 1);
                    for (r, cell) in row.iter().zip(&c.row) {
                        cell.set(r * self.inv_r2);
                    }
                }
                None => {
                    for (r, cell) in self.k_are.iter().zip(&c.row) {
                        cell.set(*r);
                    }
                }
            }
            c.t.set(t);
            c.e_inv.set(1.0 / self.exp_beta.exp(t));
        }
        let e = self.exp_beta.exp(t);
        let u1 = -alpha * x[0] + g * c.e_inv.get();
        // u2 = −R2⁻¹ Bᵀ P ξ with ξ_i = z_i e^{(n−1−i)βt} (4.2.2), built from the last entry up.
        let mut s = 1.0;
        let mut u2 = 0.0;
        for i in (0..M).rev() {
            u2 -= c.row[i].get() * z[i] * s;
            s *= e;
        }
        [u1, u2]
    }

    /// Q2 (after `start`).
    pub fn q2(&self) -> &DMatrix<f64> {
        &self.q
    }
}

impl ChainedLaw for SmoothLaw {
    fn id(&self) -> &'static str {
        "smooth"
    }
    fn label(&self) -> String {
        format!("proposed (4.2.1) + {}", self.variant.label())
    }
    fn coords(&self) -> Coords {
        Coords::Reordered
    }
    fn pure_feedback(&self) -> bool {
        true
    }
    fn internal_states(&self) -> usize {
        1
    }
    fn internal_names(&self) -> Vec<String> {
        vec!["I".into()]
    }

    fn start(&mut self, x0: &[f64], horizon: f64, internal0: &mut [f64]) -> Result<(), SimError> {
        let n = x0.len();
        if !(3..=MAX_ORDER).contains(&n) {
            return Err(SimError::invalid(
                "initial_state",
                &format!("between 3 and {MAX_ORDER} entries (the order n)"),
                n,
            ));
        }
        let m = n - 1;
        let p = &self.params;
        let q2 = match p.q2.len() {
            1 => vec![p.q2[0]; m],
            l if l == m => p.q2.clone(),
            l => {
                return Err(SimError::invalid(
                    "controller.q2",
                    &format!("one entry (q·I) or n − 1 = {m} diagonal entries"),
                    format!("{l} entries"),
                ))
            }
        };
        if let Some((i, q)) = q2.iter().enumerate().find(|(_, q)| !(**q > 0.0 && q.is_finite())) {
            return Err(SimError::invalid(&format!("controller.q2.{i}"), "a positive number (Q2 > 0)", q));
        }
        self.m = m;
        self.q = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(q2));
        // F0 = diag{β(n−2), …, β, 0} − cβ/(α−β) A (proof of Theorem 2).
        let mut f0 = DMatrix::zeros(m, m);
        let mut a = DMatrix::zeros(m, m);
        for i in 0..m {
            f0[(i, i)] = p.beta * (m - 1 - i) as f64;
            if i + 1 < m {
                a[(i, i + 1)] = 1.0;
                f0[(i, i + 1)] = -C_UPPER * p.beta / (p.alpha - p.beta);
            }
        }
        let mut g = DMatrix::zeros(m, m);
        g[(m - 1, m - 1)] = 1.0 / p.r2;
        let are = solve_are(&f0, &g, &self.q)?;
        self.k_are = (0..m).map(|j| are.p[(m - 1, j)] / p.r2).collect();
        self.x1_0 = x0[0];
        self.z0_norm = x0[1..].iter().map(|v| v * v).sum::<f64>().sqrt();
        self.running = match self.memory {
            Memory::Min => 2.0 * self.z0_norm,
            _ => self.z0_norm,
        };
        self.dre = if self.variant == U2Variant::Are {
            None
        } else {
            let (variant, alpha, beta, x1_0) = (self.variant, p.alpha, p.beta, self.x1_0);
            let phi_fn = move |t: f64| phi(variant, alpha, beta, x1_0, t);
            // Integrate back from T_h = 15 s past the run (later while |φ| > 1e-4), starting at the
            // ARE solution of the frozen pair {F0 + φ(T_h) A, B}. Backward, the DRE forgets its
            // terminal value at twice the closed-loop rate, so over the run the table agrees with
            // one integrated from where φ has vanished to ~1e-12 (tested), at half the cost.
            let mut t_h = horizon + 15.0;
            while t_h < 5000.0 && phi_fn(t_h).abs() > 1e-4 {
                t_h += 5.0;
            }
            // On the table's node grid.
            let t_h = (t_h / self.dre_step).ceil() * self.dre_step;
            let frozen = &f0 + &a * phi_fn(t_h);
            let terminal = solve_are(&frozen, &g, &self.q)?;
            // φ on the DRE's grid of sixth steps with two short tables of exponentials instead of one each.
            let phi_grid = move |step: f64, count: usize| {
                let decay = exp_grid(-(alpha - beta), step, count);
                (0..count).map(|i| phi_with_decay(variant, alpha, beta, x1_0, i as f64 * step, decay[i])).collect()
            };
            let prob = DreProblem { f0: &f0, a: &a, g: &g, q: &self.q, phi: &phi_fn, phi_grid: Some(&phi_grid) };
            Some(std::sync::Arc::new(DreTable::solve(&prob, &terminal.p, t_h, self.dre_step)?))
        };
        self.f0 = f0;
        self.are = Some(are);
        self.cache = StageCache::default();
        self.inv_r2 = 1.0 / p.r2;
        self.exp_beta = ExpCache::new(p.beta);
        internal0[0] = 0.0;
        Ok(())
    }

    #[inline]
    fn control(&self, t: f64, _t_seg: f64, x: &[f64], internal: &[f64], dinternal: &mut [f64]) -> [f64; 2] {
        // One copy of the law per order: with m = n − 1 a constant, the loops over z unroll (the
        // arithmetic, and so the run, is the same for every m).
        match self.m {
            2 => self.control_m::<2>(t, x, internal, dinternal),
            3 => self.control_m::<3>(t, x, internal, dinternal),
            4 => self.control_m::<4>(t, x, internal, dinternal),
            5 => self.control_m::<5>(t, x, internal, dinternal),
            6 => self.control_m::<6>(t, x, internal, dinternal),
            7 => self.control_m::<7>(t, x, internal, dinternal),
            _ => self.control_m::<8>(t, x, internal, dinternal),
        }
    }

    fn after_step(&mut self, _t: f64, x: &[f64], _internal: &[f64]) {
        // Only the min / max memories keep a running value (the integral one is a state).
        if self.memory != Memory::Integral {
            let nz = x[1..].iter().map(|v| v * v).sum::<f64>().sqrt();
            self.running = self.next_running(self.running, nz);
        }
    }
}

/// What chapter 4 derives from a run of [`SmoothLaw`]: the memory function, the model
/// difference of Fig. 4.1e and the inverse-optimal cost of Theorem 4, per sample.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SmoothAnalysis {
    /// g(z, t) per sample.
    pub g: Vec<f64>,
    /// ‖F_t(z, t) − F̂_t(t)‖ per sample (‖A‖₂ = 1, so the modulus of the difference of the
    /// coefficients of A in (4.2.7) and (4.2.10)); ‖F_t‖ for the ARE variant.
    pub model_difference: Vec<f64>,
    /// The constant k of Theorem 4, from its lower bound over the run (times 1 + 1e-9).
    pub k: f64,
    /// Cost-to-go J1(t) = ∫_t^T {[x1 y] Q1 [x1 y]ᵀ + u1²} dτ per sample (trapezoid, y = e^{−βτ}).
    pub j1: Vec<f64>,
    /// Cost-to-go J2(t) = ∫_t^T [ξᵀ Q̂2 ξ + R2 u2²] dτ per sample, Q̂2 = Q2 − N (4.2.14).
    pub j2: Vec<f64>,
    /// V1′(x1, y) = α x1² − 2 g x1 y + k y² at the first and last samples.
    pub v1: (f64, f64),
    /// V2(ξ) = ξᵀ P̂ ξ at the first and last samples.
    pub v2: (f64, f64),
}

impl SmoothAnalysis {
    /// J = J1 + J2 over the whole run.
    pub fn cost(&self) -> f64 {
        self.j1.first().copied().unwrap_or(0.0) + self.j2.first().copied().unwrap_or(0.0)
    }

    /// Theorem 4 along the run: J(0) should equal V1′(0) + V2(0) − V1′(T) − V2(T); the relative
    /// gap measures how exact the run and the quadrature are.
    pub fn optimality_gap(&self) -> f64 {
        let want = self.v1.0 + self.v2.0 - self.v1.1 - self.v2.1;
        (self.cost() - want).abs() / want.abs().max(1e-300)
    }
}

/// Computes g, the model difference and the inverse-optimal cost of Theorem 4 for a run of `law`.
pub fn analyse(law: &SmoothLaw, run: &super::LawRun) -> SmoothAnalysis {
    let dt = run.t.get(1).copied().unwrap_or(0.0);
    let mut s = AnalysisStream::new(law, dt, run.t.len());
    s.push(&run.t, run.x.as_flat(), run.internal.as_flat(), &run.u1, &run.u2);
    s.finish()
}

/// [`analyse`] sample by sample: push a run's samples in order, in as many pieces as convenient
/// (another thread can analyse the samples a simulation has recorded while it goes on), then
/// [`AnalysisStream::finish`]. Holds what it needs of the law (the DRE table shared).
#[derive(Debug, Clone)]
pub struct AnalysisStream {
    alpha: f64,
    beta: f64,
    r2: f64,
    variant: U2Variant,
    memory: Memory,
    z0_norm: f64,
    x1_0: f64,
    m: usize,
    dre: Option<std::sync::Arc<DreTable>>,
    /// P (ARE) and Q2, row-major.
    p_are: Vec<f64>,
    qflat: Vec<f64>,
    /// e^{βt_k} and e^{−(α−β)t_k} on the grid t_k = k dt (from [`exp_grid`]); a sample off the
    /// grid (or past it) takes its own exponentials.
    dt: f64,
    ebs_grid: Vec<f64>,
    decays_grid: Vec<f64>,
    running: f64,
    t: Vec<f64>,
    x1: Vec<f64>,
    u1: Vec<f64>,
    ebs: Vec<f64>,
    g: Vec<f64>,
    diff: Vec<f64>,
    i2: Vec<f64>,
    v2: (f64, f64),
    // Every sample but the last pushed (its ġ known) has been settled into the lower bound of k
    // and the prefix trapezoid sums of Theorem 4's integrands. The J1 integrand is affine in k,
    // `a + k b`, so its two parts are summed apart until k is known.
    /// 4α²β × (the largest of the two expressions in ġ, g of Theorem 4 so far).
    k_num: f64,
    /// Trapezoid sums of a, b and the J2 integrand from t_0 to each settled sample.
    prefix_a: Vec<f64>,
    prefix_b: Vec<f64>,
    prefix_2: Vec<f64>,
    /// (a, b) at the last settled sample.
    last_ab: (f64, f64),
}

impl AnalysisStream {
    /// For a run of `law` (after its `start`) expected to hold `len` samples on the grid
    /// t_k = k `dt` (other times are accepted, at the cost of two exponentials a sample).
    pub fn new(law: &SmoothLaw, dt: f64, len: usize) -> Self {
        let m = law.m;
        let mm = m * m;
        let (alpha, beta) = (law.params.alpha, law.params.beta);
        let is_are = law.variant == U2Variant::Are;
        let grid = dt > 0.0 && dt.is_finite();
        let ebs_grid = if grid { exp_grid(beta, dt, len) } else { Vec::new() };
        let decays_grid = if grid && !is_are { exp_grid(-(alpha - beta), dt, len) } else { Vec::new() };
        AnalysisStream {
            alpha,
            beta,
            r2: law.params.r2,
            variant: law.variant,
            memory: law.memory,
            z0_norm: law.z0_norm,
            x1_0: law.x1_0,
            m,
            dre: law.dre.clone(),
            p_are: law.are.as_ref().map_or(vec![0.0; mm], |a| (0..mm).map(|k| a.p[(k / m, k % m)]).collect()),
            qflat: (0..mm).map(|k| law.q[(k / m, k % m)]).collect(),
            dt,
            ebs_grid,
            decays_grid,
            // The running min/max of the memory at each sample, replayed from the samples.
            running: match law.memory {
                Memory::Min => 2.0 * law.z0_norm,
                _ => law.z0_norm,
            },
            t: Vec::with_capacity(len),
            x1: Vec::with_capacity(len),
            u1: Vec::with_capacity(len),
            ebs: Vec::with_capacity(len),
            g: Vec::with_capacity(len),
            diff: Vec::with_capacity(len),
            i2: Vec::with_capacity(len),
            v2: (0.0, 0.0),
            k_num: f64::NEG_INFINITY,
            prefix_a: Vec::with_capacity(len),
            prefix_b: Vec::with_capacity(len),
            prefix_2: Vec::with_capacity(len),
            last_ab: (0.0, 0.0),
        }
    }

    /// The number of samples it was set up for.
    pub fn capacity(&self) -> usize {
        self.t.capacity()
    }

    /// Settles sample k (its neighbours k ± 1 pushed, or k the last): ġ by central differences
    /// (one-sided at the ends), the bound of k of Theorem 4 (above c²/α and the two expressions
    /// in ġ, g), and the trapezoid sums up to k.
    fn settle(&mut self, k: usize) {
        let (alpha, beta) = (self.alpha, self.beta);
        let len = self.t.len();
        let (a, b) = (k.saturating_sub(1), (k + 1).min(len - 1));
        let (g, t) = (&self.g, &self.t);
        let gd = if b > a { (g[b] - g[a]) / (t[b] - t[a]) } else { 0.0 };
        let gg = g[k];
        // The two expressions over 4α²β and 2α²β: their numerators, compared as 2 b3 ≥ b2.
        let n2 = gd * gd + gg * gg * beta * (4.0 * alpha + beta) - 2.0 * gg * gd * (beta + 2.0 * alpha);
        let n3 = gd * gd + gg * gg * beta * (2.0 * alpha + beta) - 2.0 * gg * gd * (beta + alpha);
        self.k_num = self.k_num.max(n2).max(2.0 * n3);
        // Q1(t) of Theorem 4: the J1 integrand is a + k b with y = e^{−βt}.
        let y = 1.0 / self.ebs[k];
        let (x1, u1) = (self.x1[k], self.u1[k]);
        let q12 = gd - (alpha + beta) * gg;
        let ia = alpha * alpha * x1 * x1 + 2.0 * q12 * x1 * y + gg * gg * y * y + u1 * u1;
        let ib = 2.0 * beta * y * y;
        if k == 0 {
            self.prefix_a.push(0.0);
            self.prefix_b.push(0.0);
            self.prefix_2.push(0.0);
        } else {
            let h = 0.5 * (t[k] - t[k - 1]);
            let (pa, pb, p2) = (self.prefix_a[k - 1], self.prefix_b[k - 1], self.prefix_2[k - 1]);
            self.prefix_a.push(pa + (self.last_ab.0 + ia) * h);
            self.prefix_b.push(pb + (self.last_ab.1 + ib) * h);
            self.prefix_2.push(p2 + (self.i2[k - 1] + self.i2[k]) * h);
        }
        self.last_ab = (ia, ib);
    }

    /// g per sample pushed so far.
    pub fn g(&self) -> &[f64] {
        &self.g
    }

    /// The model difference per sample pushed so far.
    pub fn model_difference(&self) -> &[f64] {
        &self.diff
    }

    /// The next samples: times, states (n each, (4.1.1) order), internal states (the law's one
    /// each, I = ∫‖z‖), inputs.
    pub fn push(&mut self, t: &[f64], x: &[f64], internal: &[f64], u1: &[f64], u2: &[f64]) {
        let count = t.len();
        if count == 0 {
            return;
        }
        let n = x.len() / count;
        let q = internal.len() / count;
        let (alpha, beta, r2, m) = (self.alpha, self.beta, self.r2, self.m);
        let mm = m * m;
        let zero_z = self.z0_norm == 0.0;
        let is_are = self.variant == U2Variant::Are;
        let mut pbuf = [0.0; MAX_ORDER * MAX_ORDER];
        if self.dre.is_none() {
            pbuf[..mm].copy_from_slice(&self.p_are);
        }
        let mut xi = [0.0; MAX_ORDER];
        for j in 0..count {
            let k = self.t.len();
            let (tk, x) = (t[j], &x[j * n..(j + 1) * n]);
            let on_grid = k < self.ebs_grid.len() && tk == k as f64 * self.dt;
            let eb = if on_grid { self.ebs_grid[k] } else { (beta * tk).exp() };
            let nz = x[1..].iter().map(|v| v * v).sum::<f64>().sqrt();
            let integral = internal.get(j * q).copied().unwrap_or(0.0);
            let gk = self.memory.g(self.z0_norm, tk, integral, nz, self.running);
            // (`after_step` ran before each sample was recorded in the simulation.)
            self.running = self.memory.next_running(self.z0_norm, self.running, nz);
            self.t.push(tk);
            self.x1.push(x[0]);
            self.u1.push(u1[j]);
            self.ebs.push(eb);
            self.g.push(gk);
            if zero_z {
                self.diff.push(0.0);
                continue;
            }
            // F_t of (4.2.7) minus F̂_t.
            let decay = match (is_are, on_grid && !self.decays_grid.is_empty()) {
                (true, _) => 0.0,
                (false, true) => self.decays_grid[k],
                (false, false) => (-(alpha - beta) * tk).exp(),
            };
            let d = f_t_coefficient(alpha, beta, x[0], gk, eb)
                - phi_with_decay(self.variant, alpha, beta, self.x1_0, tk, decay);
            self.diff.push(d.abs());
            // ξ of (4.2.2).
            let mut sc = 1.0;
            for i in (0..m).rev() {
                xi[i] = x[1 + i] * sc;
                sc *= eb;
            }
            if let Some(dre) = &self.dre {
                dre.p_into(tk, &mut pbuf[..mm]);
            }
            // ξᵀ Q̂2 ξ = ξᵀ Q2 ξ − 2 δ ξᵀ P̂ A ξ, (A ξ)_i = ξ_{i+1}.
            let (mut xqx, mut xpax, mut xpx) = (0.0, 0.0, 0.0);
            for i in 0..m {
                for jj in 0..m {
                    xqx += xi[i] * self.qflat[i * m + jj] * xi[jj];
                    xpx += xi[i] * pbuf[i * m + jj] * xi[jj];
                    if jj + 1 < m {
                        xpax += xi[i] * pbuf[i * m + jj] * xi[jj + 1];
                    }
                }
            }
            self.i2.push(xqx - 2.0 * d * xpax + r2 * u2[j] * u2[j]);
            if k == 0 {
                self.v2.0 = xpx;
            }
            self.v2.1 = xpx;
            if k >= 1 {
                self.settle(k - 1);
            }
        }
    }

    /// The analysis of the samples pushed.
    pub fn finish(mut self) -> SmoothAnalysis {
        let len = self.t.len();
        if len < 2 || self.z0_norm == 0.0 {
            return SmoothAnalysis { g: self.g, model_difference: self.diff, ..Default::default() };
        }
        self.settle(len - 1);
        let (alpha, beta) = (self.alpha, self.beta);
        let kk = (C_UPPER * C_UPPER / alpha).max(self.k_num / (4.0 * alpha * alpha * beta)) * (1.0 + 1e-9);
        // Cost-to-go J(t_k) = ∫_{t_k}^T: the whole trapezoid sum minus the sum up to t_k.
        let (ta, tb, t2) = (self.prefix_a[len - 1], self.prefix_b[len - 1], self.prefix_2[len - 1]);
        let j1 = (0..len).map(|k| (ta - self.prefix_a[k]) + kk * (tb - self.prefix_b[k])).collect();
        let j2 = self.prefix_2.iter().map(|p| t2 - p).collect();
        let (x1, g, ebs) = (&self.x1, &self.g, &self.ebs);
        let v1 = |k: usize| {
            let y = 1.0 / ebs[k];
            alpha * x1[k] * x1[k] - 2.0 * g[k] * x1[k] * y + kk * y * y
        };
        SmoothAnalysis { j1, j2, v1: (v1(0), v1(len - 1)), v2: self.v2, k: kk, g: self.g, model_difference: self.diff }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::control::chained::simulate_law;

    fn law(u2: &str) -> SmoothLaw {
        let u2 = U2_VARIANTS.iter().find(|o| o.0 == u2).expect("a u2 spelling").1;
        SmoothLaw::new(SmoothParams { u2, ..SmoothParams::default() }).unwrap()
    }

    fn norm_at(run: &crate::sim::control::chained::LawRun, t: f64) -> f64 {
        let k = run.t.iter().position(|&s| s >= t - 1e-9).unwrap();
        run.x[k].iter().map(|v| v * v).sum::<f64>().sqrt()
    }

    #[test]
    fn are_variant_reproduces_the_reference_norms() {
        // Independent implementation (issue 3): ‖x‖ = 0.198, 0.0946, 0.0030, 8.85e-5 at 5, 10, 15, 20 s.
        let mut l = law("are");
        let run = simulate_law(&mut l, &[0.0, 0.0, 1.0], 1e-3, 20.0).unwrap();
        let want = [(5.0, 0.198), (10.0, 0.0946), (15.0, 0.0030), (20.0, 8.85e-5)];
        for (t, w) in want {
            let got = norm_at(&run, t);
            assert!((got - w).abs() / w < 0.02, "t = {t}: ‖x‖ = {got}, reference {w}");
        }
        let are = l.are().unwrap();
        assert!(are.residual <= 1e-9);
    }

    #[test]
    fn dre_tables_satisfy_the_riccati_equation() {
        for v in ["dre", "dre_printed"] {
            let mut l = law(v);
            let mut i0 = [0.0];
            l.start(&[0.0, 0.0, 1.0], 20.0, &mut i0).unwrap();
            let d = l.dre().unwrap();
            assert!(d.residual() <= 1e-9, "{v}: {}", d.residual());
            assert!(d.terminal_residual <= 1e-9);
        }
    }

    /// The run with the law's DRE table (1/64 s nodes, cubic Hermite between them) against one
    /// with a table 16× finer: the states agree to 5e-8 over the reference run, for both DRE
    /// variants (measured 2.0e-8; it is the interpolation, ~h⁴: 3.3e-9 with 0.01 s nodes).
    #[test]
    fn dre_table_spacing_does_not_change_the_run() {
        for v in ["dre", "dre_printed"] {
            let x0 = [0.3, -0.2, 1.0];
            let mut coarse = law(v);
            let a = crate::sim::control::chained::simulate_law(&mut coarse, &x0, 1e-3, 20.0).unwrap();
            let mut fine = law(v);
            fine.dre_step = DRE_TABLE_STEP / 16.0;
            let b = crate::sim::control::chained::simulate_law(&mut fine, &x0, 1e-3, 20.0).unwrap();
            let worst = a.x.as_flat().iter().zip(b.x.as_flat()).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max);
            eprintln!("{v}: largest state difference {worst:.2e}");
            assert!(worst < 5e-8, "{v}: {worst:e}");
            assert!(fine.dre().unwrap().residual() < coarse.dre().unwrap().residual());
        }
    }

    #[test]
    fn dre_table_does_not_depend_on_where_it_starts() {
        // T_h = run + 15 s with the frozen-pair ARE terminal against a table from 200 s.
        let mut short = law("dre");
        short.start(&[0.3, 0.0, 1.0], 20.0, &mut [0.0]).unwrap();
        let mut long = law("dre");
        long.start(&[0.3, 0.0, 1.0], 185.0, &mut [0.0]).unwrap();
        for k in 0..=200 {
            let t = 0.1 * k as f64;
            let d = (short.p_hat(t) - long.p_hat(t)).norm();
            assert!(d < 1e-10, "t = {t}: {d}");
        }
    }

    #[test]
    fn derived_f_hat_is_closer_to_f_t_than_zero_and_than_the_printed_one() {
        // Fig. 4.1e: ‖F_t − F̂_t‖ with the derived F̂ is smaller than ‖F_t‖ (u2′); the printed
        // F̂ is not.
        let mut energy = std::collections::BTreeMap::new();
        for v in ["are", "dre", "dre_printed"] {
            let mut l = law(v);
            let run = simulate_law(&mut l, &[0.0, 0.0, 1.0], 1e-3, 20.0).unwrap();
            let mut e = 0.0;
            for k in 0..run.t.len() {
                let nz = run.x[k][1..].iter().map(|v| v * v).sum::<f64>().sqrt();
                let g = l.g(run.t[k], run.internal[k][0], nz);
                let d = l.f_t(run.t[k], run.x[k][0], g) - l.phi(run.t[k]);
                e += d * d * 1e-3;
            }
            energy.insert(v, e);
        }
        assert!(energy["dre"] < 0.5 * energy["are"], "{energy:?}");
        assert!(energy["dre_printed"] > energy["dre"], "{energy:?}");
    }

    #[test]
    fn inverse_optimal_cost_equals_the_value_functions() {
        // Theorem 4: J1 = V1′(t0) and J2 = V2(t0) along the closed loop (minus what is left at T).
        for (v, _) in U2_VARIANTS {
            let mut l = law(v);
            let run = simulate_law(&mut l, &[0.3, -0.2, 1.0], 1e-3, 30.0).unwrap();
            let a = analyse(&l, &run);
            assert!(a.k > 1.0);
            assert!(a.optimality_gap() < 1e-4, "{v}: J = {}, V = {:?} {:?}", a.cost(), a.v1, a.v2);
            assert!(a.j1.windows(2).all(|w| w[0] >= w[1] - 1e-12), "{v}: J1 decreasing");
        }
    }

    #[test]
    fn zero_z_branch_reduces_to_negative_feedback() {
        let mut l = law("dre");
        let run = simulate_law(&mut l, &[2.0, 0.0, 0.0], 1e-3, 5.0).unwrap();
        let last = run.x.last().unwrap();
        assert!((last[0] - 2.0 * (-5.0f64).exp()).abs() < 1e-9);
        assert!(last[1] == 0.0 && last[2] == 0.0);
        assert!(run.u2.iter().all(|&u| u == 0.0));
    }

    #[test]
    fn every_memory_and_variant_stabilises_orders_three_to_five() {
        for n in 3..=5 {
            for (mem, memory) in MEMORIES {
                for (v, u2) in U2_VARIANTS {
                    let mut l = SmoothLaw::new(SmoothParams { u2, memory, ..Default::default() }).unwrap();
                    let mut x0 = vec![0.0; n];
                    x0[n - 1] = 1.0;
                    x0[1] = -0.5;
                    let run = simulate_law(&mut l, &x0, 5e-3, 40.0).unwrap();
                    let end = norm_at(&run, 40.0);
                    assert!(end < 1e-6, "n = {n}, {mem}, {v}: ‖x(40)‖ = {end:e}");
                }
            }
        }
    }

    /// The law as written ([`SmoothLaw::control_plain`]) and the law with carried values
    /// ([`ChainedLaw::control`]) give the same run to 1e-12 of the largest input (rounding), for
    /// each u2 variant and memory, at orders 3 and 5.
    #[test]
    fn the_carried_law_runs_as_the_plain_law() {
        struct Plain(SmoothLaw);
        impl ChainedLaw for Plain {
            fn id(&self) -> &'static str {
                self.0.id()
            }
            fn label(&self) -> String {
                self.0.label()
            }
            fn coords(&self) -> Coords {
                self.0.coords()
            }
            fn pure_feedback(&self) -> bool {
                true
            }
            fn internal_states(&self) -> usize {
                self.0.internal_states()
            }
            fn start(&mut self, x0: &[f64], horizon: f64, internal0: &mut [f64]) -> Result<(), SimError> {
                self.0.start(x0, horizon, internal0)
            }
            fn control(&self, t: f64, _: f64, x: &[f64], internal: &[f64], dinternal: &mut [f64]) -> [f64; 2] {
                dinternal[0] = x[1..].iter().map(|v| v * v).sum::<f64>().sqrt();
                self.0.control_plain(t, x, internal)
            }
            fn after_step(&mut self, t: f64, x: &[f64], internal: &[f64]) {
                self.0.after_step(t, x, internal)
            }
        }
        for x0 in [vec![0.3, -0.2, 1.0], vec![0.5, 0.1, -0.4, 0.2, 1.0]] {
            for (_, u2) in U2_VARIANTS {
                for (_, memory) in MEMORIES {
                    let params = SmoothParams { u2, memory, ..SmoothParams::default() };
                    let fast = simulate_law(&mut SmoothLaw::new(params.clone()).unwrap(), &x0, 1e-3, 12.0).unwrap();
                    let plain = simulate_law(&mut Plain(SmoothLaw::new(params).unwrap()), &x0, 1e-3, 12.0).unwrap();
                    let worst = fast
                        .x
                        .iter()
                        .zip(plain.x.iter())
                        .flat_map(|(a, b)| a.iter().zip(b).map(|(p, q)| (p - q).abs()))
                        .chain(fast.u2.iter().zip(&plain.u2).map(|(p, q)| (p - q).abs()))
                        .fold(0.0, f64::max);
                    let peak = fast.u2.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                    assert!(
                        worst <= 1e-12 * (1.0 + peak),
                        "n = {}, {u2:?}, {memory:?}: {worst:e} (peak |u2| {peak})",
                        x0.len()
                    );
                }
            }
        }
    }

    #[test]
    fn bad_parameters_are_errors() {
        assert!(SmoothLaw::new(SmoothParams { beta: 1.0, ..Default::default() }).is_err());
        let mut l = SmoothLaw::new(SmoothParams { q2: vec![1.0, 2.0, 3.0], ..Default::default() }).unwrap();
        let e = l.start(&[0.0, 0.0, 1.0], 10.0, &mut [0.0]).unwrap_err().to_string();
        assert!(e.contains("controller.q2"), "{e}");
        let mut l = law("are");
        assert!(l.start(&[0.0, 1.0], 10.0, &mut [0.0]).is_err());
    }
}
