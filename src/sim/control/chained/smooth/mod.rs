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

use crate::sim::math::reuse::{key_of, reuse_or_make};
use crate::sim::math::riccati::{solve_are, AreSolution, DreProblem, DreTable};
use crate::sim::SimError;
use nalgebra::DMatrix;

use super::{ChainedLaw, Coords, ExpCache};

mod analysis;
mod params;

pub use analysis::{analyse, AnalysisStream, SmoothAnalysis};
pub use params::{Memory, SmoothParams, U2Variant, MEMORIES, U2_VARIANTS};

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
        params.validate()?;
        let (variant, memory) = (params.u2, params.memory);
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
            let make = || {
                let frozen = &f0 + &a * phi_fn(t_h);
                let terminal = solve_are(&frozen, &g, &self.q)?;
                // φ on the DRE's grid of sixth steps with two short tables of exponentials instead of one each.
                let phi_grid = move |step: f64, count: usize| {
                    let decay = exp_grid(-(alpha - beta), step, count);
                    (0..count).map(|i| phi_with_decay(variant, alpha, beta, x1_0, i as f64 * step, decay[i])).collect()
                };
                let prob = DreProblem { f0: &f0, a: &a, g: &g, q: &self.q, phi: &phi_fn, phi_grid: Some(&phi_grid) };
                DreTable::solve(&prob, &terminal.p, t_h, self.dre_step)
            };
            // The table depends on these alone (not on x2(t0), …): a sweep over them reuses it
            // (`math::reuse`, on only inside `with_reuse`; the plain path builds it every time).
            let mut key = vec![variant as u8 as f64, m as f64, alpha, beta, p.r2, x1_0, t_h, self.dre_step];
            key.extend((0..m).map(|i| self.q[(i, i)]));
            Some(reuse_or_make("smooth DRE table (4.2.9)", key_of(&key), make)?)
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

#[cfg(test)]
mod tests;
