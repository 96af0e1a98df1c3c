//! The saturated switching stabiliser of chapter 5 for the reordered chained form (4.1.1),
//! any order n ≥ 2: `x1' = u1`, `x_i' = x_{i+1} u1` (i = 2..n−1), `x_n' = u2`, `z = (x2, …, xn)`,
//! under the input bounds (5.1.1) `|u1| ≤ δ1`, `|u2| ≤ δ2`.
//!
//! # The law as implemented
//!
//! With `c = kδ1` (the λ_i of Theorem 5 applied to (5.2.10)) and `x1(t0) ≥ 0`:
//!
//! * `u1 = −sign(x1(t0)) c = −c` on `[t0, t1]` (5.2.4); the z-chain is then `z_j' = −c z_{j+1}`,
//!   i.e. `y_j' = c y_{j+1}` with `y_j = (−1)^{n−1−j} z_j` (5.2.9), and the binomial transform
//!   (5.2.7) `w_{n−1−i} = Σ_{j≤i} C(i, j) y_{n−1−j}` gives `w' = A_y w + 1·u2` (5.2.10), where
//!   `A_y` has `c` everywhere above the diagonal. `u2 = −Σ ε_i sat(c w_i / ε_i)` (5.2.6) is the
//!   nested saturation (5.2.2) of Theorem 5; `sat(x) = sign(x) min{|x|, 1}`, `sign(0) = +1`.
//! * The conditions (5.2.5) are missing from the text. We use, from the surrounding prose and
//!   the proofs of Theorems 6–7:
//!   1. *branch 1*: `w ∈ Ω1` at some `t ≤ t_d` **and** `x1(t0) ≥ d` (the text notes that the
//!      first condition cannot be met when `0 ≤ x1(t0) < d`; with `x1(t0) ≥ d`, `t ≤ t_d` is the
//!      same as `x1(t) ≥ d`). t1 is the first such time. Then `u1 = −sign(x1(t1)) c = −c` and
//!      the w-law simply continue (Corollary 1: it stays linear) until `t2 = t1 + |x1(t1)|/c`,
//!      which is `x1(t0)/c` whatever t1 is.
//!   2. otherwise the *current* controls are kept (the text says "continue to apply the control
//!      (4.2.1) and (4.2.8)", chapter 4's laws, but in context — Theorem 6's proof: "the current
//!      controls are kept" — it means the saturated `u1 = −c` and w-law) until `x1 ≤ −d` **and**
//!      `w′ ∈ Ω2` (t1 = the first time both hold; it exists by Theorem 7). *Branch 2*:
//!      `u1 = −sign(x1(t1)) c = +c` (5.2.11), so `z_j' = c z_{j+1}` (5.2.12) and (5.2.8)
//!      `w′_{n−1−i} = Σ_{j≤i} C(i, j) z_{n−1−j}` obeys (5.2.13); `u2 = −Σ ε_i sat(c w′_i/ε_i)`.
//!   3. `u = 0` after `t2 = t1 + |x1(t1)|/c`, where `x1(t2) = 0`.
//! * Ω1, Ω2 are the boxes `|w_i| ≤ ε_i / c` (resp. `w′`) on which the saturations are linear.
//! * `t_d = (x1(t0) − d)/c` when `x1(t0) > d`, else 0: the time x1 enters the buffer `[−d, d]`.
//!
//! For `x1(t0) < 0` the text flips coordinates, `x′_i = (−1)^i x_i`. That is again a chained
//! system with inputs `u′1 = −u1` and `u′2 = (−1)^n u2` (`x′_i' = (−1)^i x_{i+1} u1 =
//! x′_{i+1} u′1`, `x′_n' = (−1)^n u2`). The law runs in the flipped coordinates (`x′1 > 0`) and
//! the run reports `x = (−1)^i x′_i`, `u1 = −u′1`, `u2 = (−1)^n u′2` in the original ones, so the
//! run from `x0` is exactly the mirror of the run from the flipped `x0` (tested bit for bit).
//! [`SaturatedRun::w`] is in the law's coordinates.
//!
//! # Integration and events
//!
//! Fixed-step RK4 on the grid `t_k = k·dt`. The switching instant t1 is located *inside* the
//! step where its condition first holds at the step's end: the step is re-integrated from
//! `t_k` with one shorter RK4 sub-step of length `τ − t_k` and the event function
//! (`max_i(c|w_i|/ε_i − 1)`, resp. `max(x1 + d, max_i(c|w′_i|/ε_i − 1))`, ≤ 0 inside) is bisected
//! in τ to ~1e-13 s; the integration restarts at t1 with the new branch, the step is split at
//! t2 exactly, and both instants are extra samples (inputs recorded at an instant are those
//! applied after it, as in [`super::simulate_law`]). The eligibility window of branch 1 ends
//! exactly at t_d (evaluated by a sub-step, no extra sample).
//!
//! # The published values (n = 3, k = δ1 = δ2 = 1, d = 4, ε = (0.499, 0.5))
//!
//! Case 1, `x0 = (12, 5, 3)`: `t_d = 8`, t2 = 12 as printed, but t1 = 6.0962 here (text:
//! 6.2146); halving dt from 1e-3 to 5e-4 moves t1 by 5e-7 (RK4 loses order across the
//! saturation kinks of u2, which are not located as events). Case 2, `x0 = (6, 5, 3)`: `t_d = 2`,
//! t1 = 10.0000 (x1 reaches −d at t = 10 with w′ already in Ω2), t2 = 14.0000 (text: 10.0012,
//! 14.0024 = t1 + |x1(t1)|, consistent with an event detected one variable solver step,
//! ≈ 1.2e-3 s, after the crossing). Where 6.2146 comes from we cannot say for sure; see the
//! test `published_case_1_t1_candidates`, which rules out the readings we could think of.
//!
//! # Suggesting d (section 5.2.2)
//!
//! In Ω the closed loop is `w' = A_c w` with `A_c = −c L`, L the lower-triangular all-ones
//! matrix. Writing `L = I + N`, `N^p` has entries `C(r−1, p−1)` on the r-th subdiagonal, so
//!
//! ```text
//! (e^{A_c t})_{ij} = e^{−ct} Σ_{p=1}^{r} C(r−1, p−1) (−ct)^p / p!,   r = i − j ≥ 1  (e^{−ct} on the diagonal)
//! ```
//!
//! (`e^{−x} L_r^{(−1)}(x)`, a Laguerre polynomial), the inverse transform of the printed Laplace
//! entries `−c s^{r−1}/(s + c)^{r+1}`, which are right. The printed time-domain entries
//! `Σ (−1)^{i−1} (ct)^{i−1}/(i−1)! e^{−ct}` lack the binomial factors; they agree for r ≤ 2
//! (n ≤ 4) only. [`state_transition`] uses the derived form (checked against a Padé matrix
//! exponential); [`suggest_d`] gives `d = c T_m` and the largest entry of `e^{A_c T_m}`.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use crate::sim::math::ode::Rk4;
use crate::sim::model::chained::rhs_reordered;
use crate::sim::params::{check_ranges, ParamMeta, ParamVisitor, Tunable};
use crate::sim::SimError;

/// Tuning of the saturated stabiliser (chapter 5); the defaults are the text's (section 5.3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SaturatedParams {
    /// Gain `0 < k ≤ 1` of `u1 = ∓kδ1` (5.2.4); `c = kδ1` is also every eigenvalue of the linear
    /// region (larger k: faster, but u1 nearer its bound).
    pub k: f64,
    /// Half-width d of the buffer zone `|x1| ≤ d` (units of x1): the w-system gets at least
    /// `d/(kδ1)` s of linear convergence before x1 reaches 0 (larger d: smaller final state).
    pub d: f64,
    /// Saturation levels `ε_1..ε_{n−1}` of `u2` (5.2.6); must satisfy (5.2.3) with `u_max = δ2`.
    pub epsilon: Vec<f64>,
    /// Bound δ1 of `|u1|` (5.1.1), units of x1 per s.
    pub delta1: f64,
    /// Bound δ2 of `|u2|` (5.1.1).
    pub delta2: f64,
    /// Manoeuvring time `T_m` in s used by [`suggest_d`] (`d = kδ1 T_m`); not used by the run.
    pub t_m: f64,
}

impl Default for SaturatedParams {
    fn default() -> Self {
        SaturatedParams { k: 1.0, d: 4.0, epsilon: vec![0.499, 0.5], delta1: 1.0, delta2: 1.0, t_m: 4.0 }
    }
}

impl Tunable for SaturatedParams {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        v.real(ParamMeta::positive("k", "", 0.0, 1.0, "gain of u1 = ∓kδ1; kδ1 is the linear-region rate"), &mut self.k);
        v.real(ParamMeta::positive("d", "", 0.0, 1000.0, "buffer zone half-width |x1| ≤ d (units of x1)"), &mut self.d);
        for (i, e) in self.epsilon.iter_mut().enumerate() {
            let name = format!("epsilon.{i}");
            let label = format!("ε{}", i + 1);
            v.real(
                ParamMeta::positive(&name, "", 0.0, 1000.0, "saturation level of u2 (5.2.6); (5.2.3) must hold")
                    .labelled(&label),
                e,
            );
        }
        v.real(
            ParamMeta::positive("delta1", "", 0.0, 1000.0, "bound δ1 of |u1| (5.1.1), x1 units per s").labelled("δ1"),
            &mut self.delta1,
        );
        v.real(
            ParamMeta::positive("delta2", "", 0.0, 1000.0, "bound δ2 of |u2| (5.1.1)").labelled("δ2"),
            &mut self.delta2,
        );
        v.real(
            ParamMeta::positive("t_m", "s", 0.0, 1000.0, "manoeuvring time for suggesting d = kδ1 T_m").labelled("T_m"),
            &mut self.t_m,
        );
    }
}

impl SaturatedParams {
    /// Checks the ranges of [`Tunable::visit`] and (5.2.3) for order `n` (ε has `n − 1` entries,
    /// `ε1 > 0`, `ε_j > Σ_{i<j} ε_i`, `Σ ε ≤ δ2`); the first violation as an error.
    pub fn check(&self, n: usize) -> Result<(), SimError> {
        let mut copy = self.clone();
        if let Some((name, expected, got)) = check_ranges(&mut copy).into_iter().next() {
            return Err(SimError::invalid(&format!("controller.{name}"), &expected, got));
        }
        let eps = &self.epsilon;
        let got = || format!("{eps:?}");
        if n < 2 {
            return Err(SimError::invalid("controller.epsilon", "a chained system of order n ≥ 2", format!("n = {n}")));
        }
        if eps.len() != n - 1 {
            return Err(SimError::invalid(
                "controller.epsilon",
                &format!("n − 1 = {} levels for a chained system of order n = {n}", n - 1),
                format!("{} levels {:?}", eps.len(), eps),
            ));
        }
        let mut sum = 0.0;
        for (j, &e) in eps.iter().enumerate() {
            if j > 0 && e <= sum {
                return Err(SimError::invalid(
                    "controller.epsilon",
                    &format!("(5.2.3): ε{} > ε1 + … + ε{} = {sum}, but ε{} = {e}", j + 1, j, j + 1),
                    got(),
                ));
            }
            sum += e;
        }
        if sum > self.delta2 {
            return Err(SimError::invalid(
                "controller.epsilon",
                &format!("(5.2.3): ε1 + … + ε{} ≤ u_max = δ2 = {}, but the sum is {sum}", n - 1, self.delta2),
                got(),
            ));
        }
        Ok(())
    }

    /// The common rate `c = kδ1` (the λ_i of Theorem 5 for (5.2.10)).
    pub fn rate(&self) -> f64 {
        self.k * self.delta1
    }
}

/// `sign(x)`: +1 for `x ≥ 0`, −1 otherwise (chapter 5).
pub fn sign(x: f64) -> f64 {
    if x >= 0.0 {
        1.0
    } else {
        -1.0
    }
}

/// `sat_φ(x) = sign(x) min{|x|, φ}` (chapter 5).
pub fn sat_bound(x: f64, phi: f64) -> f64 {
    sign(x) * x.abs().min(phi)
}

/// `sat(x) = sat_1(x)`.
pub fn sat(x: f64) -> f64 {
    sat_bound(x, 1.0)
}

/// Which part of (5.2.4)/(5.2.6) is applied.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Phase {
    /// Before t1: `u1 = −c`, the w-law.
    Approach,
    /// t1 ≤ t_d, until t2: `u1 = −c`, the w-law (now linear).
    Branch1,
    /// t1 > t_d (x1 ≤ −d, w′ ∈ Ω2), until t2: `u1 = +c`, the w′-law.
    Branch2,
    /// After t2: `u = 0`.
    Done,
}

/// What happened at an event.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum EventKind {
    /// t1: the controller switches to `branch` (1 or 2).
    T1 {
        /// 1 (w ∈ Ω1 before t_d) or 2 (x1 ≤ −d and w′ ∈ Ω2).
        branch: u8,
    },
    /// t2: x1 = 0, the controls stop.
    T2,
}

/// A located switching instant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SaturatedEvent {
    /// Time in s.
    pub t: f64,
    /// Which switch.
    pub kind: EventKind,
}

/// A simulated run of the saturated stabiliser: the grid `k·dt` plus the event instants.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SaturatedRun {
    /// Sample times (the grid and t1, t2 where they fall between grid points), increasing.
    pub t: Vec<f64>,
    /// State in the ordering (4.1.1), original coordinates, one `Vec` of length n per sample.
    pub x: Vec<Vec<f64>>,
    /// u1 per sample (after any switch at that instant), original coordinates.
    pub u1: Vec<f64>,
    /// u2 per sample (after any switch at that instant), original coordinates.
    pub u2: Vec<f64>,
    /// The transformed state the current u2-law saturates, in the law's (possibly flipped)
    /// coordinates: w (5.2.7) before t1 and in branch 1, w′ (5.2.8) in branch 2.
    pub w: Vec<Vec<f64>>,
    /// The phase applied after each sample.
    pub phase: Vec<Phase>,
    /// When x1 enters the buffer zone (in the law's coordinates, `x1(t0) ≥ 0`).
    pub t_d: f64,
    /// The switching time t1, `None` when not reached within the horizon.
    pub t1: Option<f64>,
    /// The stopping time t2 = t1 + |x1(t1)|/(kδ1), `None` when not reached within the horizon.
    pub t2: Option<f64>,
    /// The branch taken at t1 (1 or 2).
    pub branch: Option<u8>,
    /// True when `x1(t0) < 0` and the law ran in the flipped coordinates `x′_i = (−1)^i x_i`.
    pub flipped: bool,
    /// The events in time order.
    pub events: Vec<SaturatedEvent>,
}

impl SaturatedRun {
    /// Index of the sample at time `t` (the last one at or before it).
    pub fn index_at(&self, t: f64) -> usize {
        self.t.partition_point(|&s| s <= t).saturating_sub(1)
    }

    /// The state at t2, when reached.
    pub fn x_at_t2(&self) -> Option<&[f64]> {
        let t2 = self.t2?;
        // A t2 within 1e-12 relative of a grid time is that grid sample.
        let i = self.t.iter().position(|&s| s >= t2 - 1e-11 * t2.max(1.0))?;
        Some(&self.x[i])
    }
}

/// The law in its own coordinates (x1(t0) ≥ 0), with Pascal's triangle for (5.2.7)/(5.2.8).
struct Law<'a> {
    c: f64,
    d: f64,
    eps: &'a [f64],
    /// `pascal[i][j] = C(i, j)`, i = 0..n−2.
    pascal: std::borrow::Cow<'a, [Vec<f64>]>,
}

/// The rows `C(i, ·)` of Pascal's triangle, i = 0..n−2 (whole numbers, exact in f64).
fn pascal_rows(n: usize) -> Vec<Vec<f64>> {
    let mut pascal: Vec<Vec<f64>> = Vec::with_capacity(n - 1);
    for i in 0..n - 1 {
        let mut row = vec![1.0; i + 1];
        for j in 1..i {
            row[j] = pascal[i - 1][j - 1] + pascal[i - 1][j];
        }
        pascal.push(row);
    }
    pascal
}

impl<'a> Law<'a> {
    fn new(p: &'a SaturatedParams, n: usize) -> Self {
        Law { c: p.rate(), d: p.d, eps: &p.epsilon, pascal: std::borrow::Cow::Owned(pascal_rows(n)) }
    }

    /// The law with its Pascal rows made once ([`pascal_rows`]) and lent: a feedback sampled
    /// every step builds none.
    fn with_rows(p: &'a SaturatedParams, pascal: &'a [Vec<f64>]) -> Self {
        Law { c: p.rate(), d: p.d, eps: &p.epsilon, pascal: std::borrow::Cow::Borrowed(pascal) }
    }

    /// Entry `a` (0-based) of w (5.2.7, `alternating`) or w′ (5.2.8) from the full state x.
    fn w_entry(&self, x: &[f64], a: usize, alternating: bool) -> f64 {
        let z = &x[1..];
        let m = z.len();
        let i = m - 1 - a;
        let mut s = 0.0;
        for (j, cij) in self.pascal[i].iter().enumerate() {
            let idx = m - 1 - j; // y_{n−1−j}, 0-based
                                 // y_j = (−1)^{n−1−j} z_j: with 0-based idx, the exponent is m − 1 − idx = j.
            let y = if alternating && j % 2 == 1 { -z[idx] } else { z[idx] };
            s += cij * y;
        }
        s
    }

    fn w(&self, x: &[f64], alternating: bool) -> Vec<f64> {
        (0..x.len() - 1).map(|a| self.w_entry(x, a, alternating)).collect()
    }

    /// u2 = −Σ ε_i sat(c w_i / ε_i) (5.2.6).
    fn u2(&self, x: &[f64], alternating: bool) -> f64 {
        -(0..x.len() - 1)
            .map(|a| self.eps[a] * sat(self.c * self.w_entry(x, a, alternating) / self.eps[a]))
            .sum::<f64>()
    }

    /// (u1, u2) in the law's coordinates.
    fn controls(&self, phase: Phase, x: &[f64]) -> [f64; 2] {
        match phase {
            Phase::Approach | Phase::Branch1 => [-self.c, self.u2(x, true)],
            Phase::Branch2 => [self.c, self.u2(x, false)],
            Phase::Done => [0.0, 0.0],
        }
    }

    /// `max_i(c|w_i|/ε_i − 1)`: ≤ 0 exactly when w (or w′) lies in Ω1 (Ω2).
    fn omega_margin(&self, x: &[f64], alternating: bool) -> f64 {
        (0..x.len() - 1)
            .map(|a| self.c * self.w_entry(x, a, alternating).abs() / self.eps[a] - 1.0)
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Event function of branch 1 (w ∈ Ω1).
    fn g1(&self, x: &[f64]) -> f64 {
        self.omega_margin(x, true)
    }

    /// Event function of branch 2 (x1 ≤ −d and w′ ∈ Ω2).
    fn g2(&self, x: &[f64]) -> f64 {
        (x[0] + self.d).max(self.omega_margin(x, false))
    }
}

/// One RK4 step of length h ≥ 0 of the closed loop in `phase` from `x`, into `out`.
fn advance(rk: &mut Rk4, law: &Law<'_>, phase: Phase, x: &[f64], h: f64, out: &mut [f64]) {
    out.copy_from_slice(x);
    if h > 0.0 && phase != Phase::Done {
        let mut f = |_t: f64, s: &[f64], ds: &mut [f64]| {
            let u = law.controls(phase, s);
            rhs_reordered(s, u[0], u[1], ds);
        };
        rk.step(&mut f, 0.0, out, h);
    }
}

/// The first τ in `(t, t_end]` with `g(x(τ)) ≤ 0`, where `x(τ)` is one RK4 sub-step of length
/// `τ − t` from `x` (bisection; `g(x(t)) > 0` and `g(x(t_end)) ≤ 0` are assumed). Returns τ
/// (where `g ≤ 0` holds) and the state there.
fn locate<'a>(
    rk: &mut Rk4,
    law: &Law<'a>,
    phase: Phase,
    x: &[f64],
    t: f64,
    t_end: f64,
    g: impl Fn(&Law<'a>, &[f64]) -> f64,
) -> (f64, Vec<f64>) {
    let mut lo = t;
    let mut hi = t_end;
    let mut tmp = vec![0.0; x.len()];
    let tol = 1e-13 * t_end.abs().max(1.0);
    for _ in 0..200 {
        if hi - lo <= tol {
            break;
        }
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        advance(rk, law, phase, x, mid - t, &mut tmp);
        if g(law, &tmp) <= 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    advance(rk, law, phase, x, hi - t, &mut tmp);
    (hi, tmp)
}

/// `x′_i = (−1)^i x_i` (i 1-based): the flip of chapter 5, its own inverse.
fn flip(x: &[f64]) -> Vec<f64> {
    x.iter().enumerate().map(|(j, v)| if j % 2 == 0 { -v } else { *v }).collect()
}

/// Simulates the saturated stabiliser on the reordered chained system of order `x0.len()`
/// from `x0` over `[0, duration]` with RK4 step `dt`, locating t1 and t2 exactly (module docs).
///
/// Errors: bad parameters ([`SaturatedParams::check`]), n < 2, non-finite `x0`, `dt ≤ 0` or
/// `duration < 0`; a non-finite state ([`SimError::Diverged`]).
pub fn simulate_saturated(p: &SaturatedParams, x0: &[f64], dt: f64, duration: f64) -> Result<SaturatedRun, SimError> {
    let n = x0.len();
    p.check(n)?;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(SimError::invalid("dt", "a step > 0 s", dt));
    }
    if !(duration.is_finite() && duration >= 0.0) {
        return Err(SimError::invalid("duration", "a horizon ≥ 0 s", duration));
    }
    if let Some(v) = x0.iter().find(|v| !v.is_finite()) {
        return Err(SimError::invalid("x0", "finite initial state", v));
    }
    let law = Law::new(p, n);
    let c = law.c;
    let flipped = x0[0] < 0.0;
    let mut x = if flipped { flip(x0) } else { x0.to_vec() };
    let x10 = x[0];
    let t_d = if x10 > p.d { (x10 - p.d) / c } else { 0.0 };
    let branch1_possible = x10 >= p.d;
    let n_sign = if n % 2 == 0 { 1.0 } else { -1.0 };

    let steps = (duration / dt).round() as usize;
    let mut run = SaturatedRun { t_d, flipped, ..Default::default() };
    let record = |run: &mut SaturatedRun, t: f64, x: &[f64], phase: Phase| -> Result<(), SimError> {
        let u = law.controls(phase, x);
        let w = law.w(x, run.branch != Some(2));
        if x.iter().chain(&w).chain(&u).any(|v| !v.is_finite()) {
            return Err(SimError::Diverged { t, what: "saturated: state".to_string() });
        }
        run.t.push(t);
        if flipped {
            run.x.push(flip(x));
            run.u1.push(-u[0]);
            run.u2.push(n_sign * u[1]);
        } else {
            run.x.push(x.to_vec());
            run.u1.push(u[0]);
            run.u2.push(u[1]);
        }
        run.w.push(w);
        run.phase.push(phase);
        Ok(())
    };

    let mut rk = Rk4::new(n);
    let mut phase = Phase::Approach;
    let mut t2 = f64::INFINITY;
    let switch = |run: &mut SaturatedRun, phase: &mut Phase, t2: &mut f64, te: f64, xe: &[f64], branch: u8| {
        *phase = if branch == 1 { Phase::Branch1 } else { Phase::Branch2 };
        *t2 = te + xe[0].abs() / c;
        run.t1 = Some(te);
        run.branch = Some(branch);
        run.events.push(SaturatedEvent { t: te, kind: EventKind::T1 { branch } });
    };
    if branch1_possible && law.g1(&x) <= 0.0 {
        switch(&mut run, &mut phase, &mut t2, 0.0, &x, 1);
    } else if law.g2(&x) <= 0.0 {
        switch(&mut run, &mut phase, &mut t2, 0.0, &x, 2);
    }
    record(&mut run, 0.0, &x, phase)?;

    let mut full = vec![0.0; n];
    for k in 0..steps {
        let t_b = (k + 1) as f64 * dt;
        let tol = 1e-12 * t_b.max(1.0);
        let mut t = k as f64 * dt;
        while t < t_b {
            match phase {
                Phase::Approach => {
                    advance(&mut rk, &law, phase, &x, t_b - t, &mut full);
                    let mut event = None;
                    if branch1_possible && t < t_d {
                        let t_end = t_b.min(t_d);
                        let g_end = if t_end < t_b {
                            let mut xe = vec![0.0; n];
                            advance(&mut rk, &law, phase, &x, t_end - t, &mut xe);
                            law.g1(&xe)
                        } else {
                            law.g1(&full)
                        };
                        if g_end <= 0.0 {
                            event = Some((locate(&mut rk, &law, phase, &x, t, t_end, Law::g1), 1));
                        }
                    }
                    if event.is_none() && law.g2(&full) <= 0.0 {
                        event = Some((locate(&mut rk, &law, phase, &x, t, t_b, Law::g2), 2));
                    }
                    match event {
                        Some(((te, xe), branch)) => {
                            switch(&mut run, &mut phase, &mut t2, te, &xe, branch);
                            if t_b - te > tol {
                                x.copy_from_slice(&xe);
                                t = te;
                                record(&mut run, t, &x, phase)?;
                            } else {
                                x.copy_from_slice(&full);
                                t = t_b;
                            }
                        }
                        None => {
                            x.copy_from_slice(&full);
                            t = t_b;
                        }
                    }
                }
                Phase::Branch1 | Phase::Branch2 => {
                    if t2 < t_b - tol {
                        advance(&mut rk, &law, phase, &x, t2 - t, &mut full);
                        x.copy_from_slice(&full);
                        t = t2;
                        phase = Phase::Done;
                        run.t2 = Some(t2);
                        run.events.push(SaturatedEvent { t: t2, kind: EventKind::T2 });
                        record(&mut run, t, &x, phase)?;
                    } else {
                        advance(&mut rk, &law, phase, &x, t_b - t, &mut full);
                        x.copy_from_slice(&full);
                        t = t_b;
                        if t2 <= t_b + tol {
                            phase = Phase::Done;
                            run.t2 = Some(t2);
                            run.events.push(SaturatedEvent { t: t2, kind: EventKind::T2 });
                        }
                    }
                }
                Phase::Done => t = t_b,
            }
        }
        if phase == Phase::Done && run.phase.last() == Some(&Phase::Done) {
            // The state is frozen after t2: repeat the last sample (cheap in debug builds).
            let i = run.t.len() - 1;
            run.t.push(t_b);
            run.x.push(run.x[i].clone());
            run.u1.push(0.0);
            run.u2.push(0.0);
            run.w.push(run.w[i].clone());
            run.phase.push(Phase::Done);
        } else {
            record(&mut run, t_b, &x, phase)?;
        }
    }
    Ok(run)
}

/// The saturated law as a sampled-data feedback on a measured state (a physical vehicle's), one
/// call per sample: the phase logic of [`simulate_saturated`] is checked at the samples only
/// (no event location inside a step), and the controls stop (`Done`) at t2 = t1 + |x1(t1)|/c or
/// as soon as x1 crosses 0 in the law's coordinates, whichever comes first: on the ideal chain
/// the two coincide; on a plant that slips x1 need not be 0 at t2.
#[derive(Debug, Clone)]
pub struct SaturatedFeedback {
    params: SaturatedParams,
    n: usize,
    flipped: bool,
    t_d: f64,
    branch1_possible: bool,
    phase: Phase,
    t1: Option<f64>,
    t2: f64,
    x1_at_t1: f64,
    /// [`pascal_rows`] of order n.
    pascal: Vec<Vec<f64>>,
}

impl SaturatedFeedback {
    /// The law for the reordered chained state `x0` (order n = `x0.len()`); errors as
    /// [`simulate_saturated`]'s.
    pub fn new(p: &SaturatedParams, x0: &[f64]) -> Result<Self, SimError> {
        let n = x0.len();
        p.check(n)?;
        if let Some(v) = x0.iter().find(|v| !v.is_finite()) {
            return Err(SimError::invalid("x0", "finite initial state", v));
        }
        let flipped = x0[0] < 0.0;
        let x10 = x0[0].abs();
        let c = p.rate();
        let t_d = if x10 > p.d { (x10 - p.d) / c } else { 0.0 };
        Ok(SaturatedFeedback {
            params: p.clone(),
            n,
            flipped,
            t_d,
            branch1_possible: x10 >= p.d,
            phase: Phase::Approach,
            t1: None,
            t2: f64::INFINITY,
            x1_at_t1: 0.0,
            pascal: pascal_rows(n),
        })
    }

    /// The phase applied after the last call.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// t1, once switched.
    pub fn t1(&self) -> Option<f64> {
        self.t1
    }

    /// When x1 enters the buffer zone, in the law's coordinates.
    pub fn t_d(&self) -> f64 {
        self.t_d
    }

    /// True when the law runs in the flipped coordinates (x1(0) < 0).
    pub fn flipped(&self) -> bool {
        self.flipped
    }

    /// `x` in the law's coordinates: `x` itself, or its flip (in `stack` up to order 16, else in
    /// `heap`), with no allocation for the orders the scenes use.
    fn in_law_coords<'b>(&self, x: &'b [f64], stack: &'b mut [f64; 16], heap: &'b mut Vec<f64>) -> &'b [f64] {
        if !self.flipped {
            return x;
        }
        if x.len() > stack.len() {
            *heap = flip(x);
            return heap;
        }
        for (j, (s, v)) in stack.iter_mut().zip(x).enumerate() {
            *s = if j % 2 == 0 { -v } else { *v };
        }
        &stack[..x.len()]
    }

    /// The transformed state the u2-law of `phase` saturates at `x` (original coordinates), in
    /// the law's: w (5.2.7) before t1 and in branch 1, w′ (5.2.8) in branch 2.
    /// Written into `out` (its first n − 1 entries; zeros for a state of another order), with no
    /// allocation: the imperfect loop's post-processing calls it at every sample.
    pub fn transformed_into(&self, x: &[f64], phase: Phase, out: &mut [f64]) {
        let m = self.n.saturating_sub(1);
        if x.len() != self.n {
            out[..m].fill(0.0);
            return;
        }
        let (mut stack, mut heap) = ([0.0f64; 16], Vec::new());
        let xl = self.in_law_coords(x, &mut stack, &mut heap);
        let law = Law::with_rows(&self.params, &self.pascal);
        for (a, o) in out[..m].iter_mut().enumerate() {
            *o = law.w_entry(xl, a, phase != Phase::Branch2);
        }
    }

    /// (u1, u2) at time `t` for the measured reordered state `x` (original coordinates),
    /// switching phase first when its condition holds at this sample.
    pub fn control(&mut self, t: f64, x: &[f64]) -> [f64; 2] {
        if x.len() != self.n || x.iter().any(|v| !v.is_finite()) {
            return [0.0, 0.0];
        }
        let (mut stack, mut heap) = ([0.0f64; 16], Vec::new());
        let xl = self.in_law_coords(x, &mut stack, &mut heap);
        let law = Law::with_rows(&self.params, &self.pascal);
        let c = law.c;
        if self.phase == Phase::Approach {
            let branch = if self.branch1_possible && t <= self.t_d && law.g1(xl) <= 0.0 {
                Some(Phase::Branch1)
            } else if law.g2(xl) <= 0.0 {
                Some(Phase::Branch2)
            } else {
                None
            };
            if let Some(b) = branch {
                self.phase = b;
                self.t1 = Some(t);
                self.t2 = t + xl[0].abs() / c;
                self.x1_at_t1 = xl[0];
            }
        }
        if matches!(self.phase, Phase::Branch1 | Phase::Branch2) {
            let crossed = (self.x1_at_t1 > 0.0 && xl[0] <= 0.0) || (self.x1_at_t1 < 0.0 && xl[0] >= 0.0);
            if t >= self.t2 || crossed {
                self.phase = Phase::Done;
            }
        }
        let u = law.controls(self.phase, xl);
        if self.flipped {
            let n_sign = if self.n % 2 == 0 { 1.0 } else { -1.0 };
            [-u[0], n_sign * u[1]]
        } else {
            u
        }
    }
}

/// The closed-loop matrix `A_c` (5.2.14) of the w-system in its linear region, `(n−1)×(n−1)`:
/// `−kδ1` on and below the diagonal.
pub fn closed_loop_matrix(k: f64, delta1: f64, n: usize) -> DMatrix<f64> {
    let m = n.saturating_sub(1);
    DMatrix::from_fn(m, m, |i, j| if j <= i { -k * delta1 } else { 0.0 })
}

/// The state transition matrix `e^{A_c t}` of (5.2.14) in closed form (derived again; the printed
/// general entries lack binomial factors, see the module docs), `(n−1)×(n−1)`.
pub fn state_transition(k: f64, delta1: f64, n: usize, t: f64) -> DMatrix<f64> {
    let m = n.saturating_sub(1);
    let x = k * delta1 * t;
    let e = (-x).exp();
    // entry[r] = e^{−x} Σ_{p=1}^{r} C(r−1, p−1) (−x)^p / p!, entry[0] = e^{−x}.
    let mut entry = vec![e; m.max(1)];
    for (r, v) in entry.iter_mut().enumerate().skip(1) {
        let mut s = 0.0;
        let mut binom = 1.0; // C(r−1, p−1)
        let mut pow = 1.0; // (−x)^p / p!
        for p in 1..=r {
            pow *= -x / p as f64;
            s += binom * pow;
            binom = binom * (r - p) as f64 / p as f64;
        }
        *v = e * s;
    }
    DMatrix::from_fn(m, m, |i, j| if j <= i { entry[i - j] } else { 0.0 })
}

/// "Suggest d" (section 5.2.2): `d = kδ1 T_m` and the largest `|entry|` of `e^{A_c T_m}` — the
/// fraction of the state (per entry) left after `T_m` s in the linear region.
pub fn suggest_d(k: f64, delta1: f64, n: usize, t_m: f64) -> (f64, f64) {
    let phi = state_transition(k, delta1, n, t_m);
    (k * delta1 * t_m, phi.iter().fold(0.0, |a: f64, v| a.max(v.abs())))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const CASE1: [f64; 3] = [12.0, 5.0, 3.0];
    const CASE2: [f64; 3] = [6.0, 5.0, 3.0];
    /// Our t1 for case 1 (dt = 1e-3 and 5e-4 agree to 5e-7; the text prints 6.2146).
    const T1_CASE1: f64 = 6.095840;

    fn inf_norm(v: &[f64]) -> f64 {
        v.iter().fold(0.0, |a: f64, x| a.max(x.abs()))
    }

    fn assert_bounds(p: &SaturatedParams, r: &SaturatedRun) {
        for k in 0..r.t.len() {
            assert!(r.u1[k].abs() <= p.delta1 * (1.0 + 1e-12), "u1 = {} at t = {}", r.u1[k], r.t[k]);
            assert!(r.u2[k].abs() <= p.delta2 * (1.0 + 1e-12), "u2 = {} at t = {}", r.u2[k], r.t[k]);
            assert!(r.x[k].iter().chain(&r.w[k]).all(|v| v.is_finite()));
        }
        assert!(r.t.windows(2).all(|w| w[1] > w[0]), "times must increase");
    }

    fn sample_at(r: &SaturatedRun, t: f64) -> usize {
        let k = (0..r.t.len()).min_by(|&a, &b| (r.t[a] - t).abs().total_cmp(&(r.t[b] - t).abs())).unwrap();
        assert!((r.t[k] - t).abs() <= 1e-11 * t.max(1.0), "no sample at {t}");
        k
    }

    /// After t1 the saturations stay linear (Corollary 1) and after t2 everything is frozen.
    fn assert_linear_after_t1(p: &SaturatedParams, r: &SaturatedRun) {
        let (t1, t2) = (r.t1.unwrap(), r.t2.unwrap());
        let c = p.rate();
        for k in sample_at(r, t1)..r.t.len() {
            for (w, e) in r.w[k].iter().zip(&p.epsilon) {
                assert!(c * w.abs() <= e * (1.0 + 1e-9), "saturated after t1 at t = {}", r.t[k]);
            }
            if r.t[k] >= t2 - 1e-9 {
                assert_eq!(r.phase[k], Phase::Done);
                assert_eq!((r.u1[k], r.u2[k]), (0.0, 0.0));
                assert_eq!(r.x[k], *r.x.last().unwrap());
            }
        }
    }

    #[test]
    fn published_case_1_takes_branch_1() {
        let p = SaturatedParams::default();
        let mut t1s = vec![];
        for dt in [1e-3, 5e-4] {
            let r = simulate_saturated(&p, &CASE1, dt, 20.0).unwrap();
            assert_bounds(&p, &r);
            assert_eq!(r.t_d, 8.0);
            assert_eq!(r.branch, Some(1));
            assert!(!r.flipped);
            let (t1, t2) = (r.t1.unwrap(), r.t2.unwrap());
            assert!((t1 - T1_CASE1).abs() < 1e-3, "t1 = {t1}");
            assert!((t2 - 12.0).abs() < 1e-9, "t2 = {t2}");
            // t2 = x1(t0)/(kδ1) whatever t1 is; x1(t2) = 0.
            assert!(r.x_at_t2().unwrap()[0].abs() < 1e-9);
            assert_linear_after_t1(&p, &r);
            // t1 is located inside a step, not on the grid.
            assert!((t1 / dt - (t1 / dt).round()).abs() > 1e-6);
            t1s.push(t1);
        }
        assert!((t1s[0] - t1s[1]).abs() < 1e-5, "t1 moves with dt: {t1s:?}");
        // Even a coarse step finds nearly the same t1 (the event is located, not sampled; the
        // residual 4e-4 is RK4's error across the saturation kinks at dt = 0.05).
        let coarse = simulate_saturated(&p, &CASE1, 0.05, 20.0).unwrap().t1.unwrap();
        assert!((coarse - t1s[1]).abs() < 1e-3, "{coarse}");
    }

    #[test]
    fn published_case_2_takes_branch_2() {
        let p = SaturatedParams::default();
        let mut t12 = vec![];
        for dt in [1e-3, 5e-4] {
            let r = simulate_saturated(&p, &CASE2, dt, 20.0).unwrap();
            assert_bounds(&p, &r);
            assert_eq!(r.t_d, 2.0);
            assert_eq!(r.branch, Some(2));
            let (t1, t2) = (r.t1.unwrap(), r.t2.unwrap());
            // x1 = 6 − t reaches −d = −4 at t = 10, when w′ is already in Ω2 (it enters at 7.97).
            assert!((t1 - 10.0).abs() < 1e-9, "t1 = {t1}");
            assert!((t2 - 14.0).abs() < 1e-9, "t2 = {t2}");
            let k1 = sample_at(&r, t1);
            assert!(r.x[k1][0] <= -p.d + 1e-12, "x1(t1) = {} at {} (t1 = {t1})", r.x[k1][0], r.t[k1]);
            assert_eq!(r.u1[k1], p.rate());
            assert!(r.u1[k1 - 1] < 0.0);
            assert!(r.x_at_t2().unwrap()[0].abs() < 1e-9);
            assert_linear_after_t1(&p, &r);
            t12.push((t1, t2));
        }
        assert!((t12[0].0 - t12[1].0).abs() < 1e-9 && (t12[0].1 - t12[1].1).abs() < 1e-9, "{t12:?}");
    }

    /// First grid time (step 1e-4, u1 = −1, the w-law) at which `cond` ≤ 0.
    fn first_time(p: &SaturatedParams, cond: &dyn Fn(&Law<'_>, &[f64]) -> f64, x0: &[f64]) -> Option<f64> {
        let law = Law::new(p, x0.len());
        let mut x = x0.to_vec();
        let mut rk = Rk4::new(x.len());
        let mut next = x.clone();
        for k in 0..120_000 {
            if cond(&law, &x) <= 0.0 {
                return Some(k as f64 * 1e-4);
            }
            advance(&mut rk, &law, Phase::Approach, &x, 1e-4, &mut next);
            x.copy_from_slice(&next);
        }
        None
    }

    /// Where could the text's t1 = 6.2146 (case 1) come from? None of these readings gives it
    /// (within 5e-3): the Ω1 test as written (6.0958), w′ instead of w (7.97), a box on z (7.19)
    /// or on z with swapped ε (7.19), swapped ε in the box (6.094) or in law and box (6.095),
    /// Euclidean balls ‖w‖ ≤ ‖ε‖ (5.985) or ‖w‖ ≤ ε1 (6.667), a 10 % smaller box (6.201), the
    /// chained-form ordering x0 = (12, 3, 5) (not in Ω1 within 12 s). The most likely remaining
    /// explanation is a variable-step solver whose condition is checked only at its (large,
    /// ≈ 0.1 s in the linear region) steps; case 2's 10.0012 = 10 + 1.2e-3 fits that too.
    #[test]
    fn published_case_1_t1_candidates() {
        let p = SaturatedParams::default();
        let swapped = SaturatedParams { epsilon: vec![0.5, 0.499], delta2: 1.0, ..p.clone() };
        let box_on = |v: [f64; 2], e: [f64; 2]| (v[0].abs() / e[0] - 1.0).max(v[1].abs() / e[1] - 1.0);
        let w = |l: &Law<'_>, x: &[f64]| [l.w_entry(x, 0, true), l.w_entry(x, 1, true)];
        let wp = |l: &Law<'_>, x: &[f64]| [l.w_entry(x, 0, false), l.w_entry(x, 1, false)];
        let e = [0.499, 0.5];
        let candidates: Vec<(&str, Option<f64>)> = vec![
            ("Ω1 on w", first_time(&p, &|l, x| l.g1(x), &CASE1)),
            ("Ω2 on w′", first_time(&p, &|l, x| box_on(wp(l, x), e), &CASE1)),
            ("box on z", first_time(&p, &|_, x| box_on([x[1], x[2]], e), &CASE1)),
            ("box on z, ε swapped", first_time(&p, &|_, x| box_on([x[2], x[1]], e), &CASE1)),
            ("Ω1, ε swapped in box", first_time(&p, &|l, x| box_on(w(l, x), [0.5, 0.499]), &CASE1)),
            ("ε swapped in law and box", first_time(&swapped, &|l, x| l.g1(x), &CASE1)),
            ("‖w‖ ≤ ‖ε‖", first_time(&p, &|l, x| w(l, x)[0].hypot(w(l, x)[1]) - 0.499f64.hypot(0.5), &CASE1)),
            ("‖w‖ ≤ ε1", first_time(&p, &|l, x| w(l, x)[0].hypot(w(l, x)[1]) - 0.499, &CASE1)),
            ("0.9 Ω1", first_time(&p, &|l, x| box_on(w(l, x), [0.9 * e[0], 0.9 * e[1]]), &CASE1)),
            ("x0 = (12, 3, 5)", first_time(&p, &|l, x| l.g1(x), &[12.0, 3.0, 5.0])),
        ];
        for (what, t) in &candidates {
            if let Some(t) = t {
                assert!((t - 6.2146).abs() > 5e-3, "{what} gives {t}");
            }
        }
        assert!((candidates[0].1.unwrap() - T1_CASE1).abs() < 2e-4);
    }

    #[test]
    fn transforms_turn_the_chain_into_5_2_10_and_5_2_13() {
        for n in 3..=7 {
            let p = SaturatedParams {
                epsilon: (0..n - 1).map(|i| (1u64 << i) as f64 / 1000.0).collect(),
                ..Default::default()
            };
            let law = Law::new(&p, n);
            let c = 0.7;
            let x: Vec<f64> = (0..n).map(|i| ((i * 7 + 3) % 11) as f64 - 5.0 + 0.1 * i as f64).collect();
            for (u1, alternating) in [(-c, true), (c, false)] {
                let u2 = 0.37;
                let mut dx = vec![0.0; n];
                rhs_reordered(&x, u1, u2, &mut dx);
                let w = law.w(&x, alternating);
                let dw = law.w(&dx, alternating); // w is linear in z
                for a in 0..n - 1 {
                    let expect = u2 + c * w[a + 1..].iter().sum::<f64>();
                    assert!(
                        (dw[a] - expect).abs() < 1e-12 * (1.0 + expect.abs()),
                        "n {n} a {a}: {} vs {expect}",
                        dw[a]
                    );
                }
            }
        }
    }

    #[test]
    fn flip_gives_the_mirrored_run_exactly() {
        for x0 in [vec![-7.0, 1.5, -2.0, 0.3], vec![-3.0, 2.0, 1.0], vec![-12.0, -5.0, 3.0]] {
            let n = x0.len();
            let p = if n == 4 {
                SaturatedParams { epsilon: vec![1.0 / 7.0, 2.0 / 7.0, 4.0 / 7.0], ..Default::default() }
            } else {
                SaturatedParams::default()
            };
            let r = simulate_saturated(&p, &x0, 0.01, 300.0).unwrap();
            let m = simulate_saturated(&p, &flip(&x0), 0.01, 300.0).unwrap();
            assert!(r.flipped && !m.flipped);
            assert_bounds(&p, &r);
            assert!(r.t2.is_some(), "{x0:?}");
            assert_eq!(
                (r.t.clone(), r.t1, r.t2, r.branch, r.t_d, r.w.clone()),
                (m.t.clone(), m.t1, m.t2, m.branch, m.t_d, m.w.clone())
            );
            let sn = if n % 2 == 0 { 1.0 } else { -1.0 };
            for k in 0..r.t.len() {
                assert_eq!(r.x[k], flip(&m.x[k]));
                assert_eq!(r.u1[k], -m.u1[k]);
                assert_eq!(r.u2[k], sn * m.u2[k]);
            }
            // The recorded inputs drive the original system: x1' = u1, x_n' = u2 (trapezoid).
            for k in 0..r.t.len() - 1 {
                let h = r.t[k + 1] - r.t[k];
                assert!((r.x[k + 1][0] - r.x[k][0] - h * r.u1[k]).abs() < 1e-9);
                if r.phase[k] != r.phase[k + 1] {
                    continue; // the input recorded at a switch is the one after it
                }
                let dxn = (r.x[k + 1][n - 1] - r.x[k][n - 1]) / h;
                assert!((dxn - 0.5 * (r.u2[k] + r.u2[k + 1])).abs() < 2e-3, "t {} {dxn} {}", r.t[k], r.u2[k]);
            }
            assert!(r.u1[0] > 0.0);
        }
    }

    #[test]
    fn x1_zero_is_not_flipped_and_overshoots() {
        let p = SaturatedParams::default();
        let r = simulate_saturated(&p, &[0.0, 1.0, -2.0], 0.01, 60.0).unwrap();
        assert!(!r.flipped);
        assert_eq!(r.u1[0], -1.0);
        assert_eq!(r.branch, Some(2));
        assert!(r.t1.unwrap() >= 4.0 - 1e-9);
        assert_eq!(r.t_d, 0.0);
        // x1(t0) = d exactly, w(t0) ∈ Ω1: branch 1 at t1 = 0 (t_d = 0).
        let r = simulate_saturated(&p, &[4.0, 0.0, 0.1], 0.01, 10.0).unwrap();
        assert_eq!((r.t1, r.branch, r.t_d), (Some(0.0), Some(1), 0.0));
        assert!((r.t2.unwrap() - 4.0).abs() < 1e-12);
        // 0 ≤ x1(t0) < d: the first condition cannot be met, even with w(t0) ∈ Ω1.
        let r = simulate_saturated(&p, &[3.9, 0.0, 0.1], 0.01, 20.0).unwrap();
        assert_eq!(r.branch, Some(2));
    }

    #[test]
    fn short_horizons_leave_t1_t2_open() {
        let p = SaturatedParams::default();
        let r = simulate_saturated(&p, &CASE2, 0.01, 5.0).unwrap();
        assert_eq!((r.t1, r.t2, r.branch), (None, None, None));
        assert_bounds(&p, &r);
        let r = simulate_saturated(&p, &CASE1, 0.01, 10.0).unwrap();
        assert!(r.t1.is_some() && r.t2.is_none());
        assert!((r.t.last().unwrap() - 10.0).abs() < 1e-12);
        let r = simulate_saturated(&p, &CASE1, 0.01, 0.0).unwrap();
        assert_eq!(r.t, vec![0.0]);
    }

    #[test]
    fn bad_parameters_are_errors() {
        let p = SaturatedParams::default();
        let msg = |r: Result<SaturatedRun, SimError>| match r {
            Err(e) => e.to_string(),
            Ok(_) => panic!("expected an error"),
        };
        let m = msg(simulate_saturated(&p, &[1.0, 2.0, 3.0, 4.0], 0.01, 1.0));
        assert!(m.contains("controller.epsilon") && m.contains("n = 4"), "{m}");
        let bad = SaturatedParams { epsilon: vec![0.5, 0.4], ..p.clone() };
        let m = msg(simulate_saturated(&bad, &CASE1, 0.01, 1.0));
        assert!(m.contains("(5.2.3)") && m.contains("ε2 > ε1") && m.contains("0.4"), "{m}");
        let bad = SaturatedParams { epsilon: vec![0.4, 0.7], ..p.clone() };
        let m = msg(simulate_saturated(&bad, &CASE1, 0.01, 1.0));
        assert!(m.contains("δ2 = 1") && m.contains("1.1"), "{m}");
        let bad = SaturatedParams { epsilon: vec![0.0, 0.7], ..p.clone() };
        assert!(msg(simulate_saturated(&bad, &CASE1, 0.01, 1.0)).contains("controller.epsilon.0"));
        let bad = SaturatedParams { k: 1.5, ..p.clone() };
        assert!(msg(simulate_saturated(&bad, &CASE1, 0.01, 1.0)).contains("controller.k"));
        let bad = SaturatedParams { d: f64::NAN, ..p.clone() };
        assert!(msg(simulate_saturated(&bad, &CASE1, 0.01, 1.0)).contains("controller.d"));
        assert!(simulate_saturated(&SaturatedParams { epsilon: vec![], ..p.clone() }, &[1.0], 0.01, 1.0).is_err());
        assert!(simulate_saturated(&p, &[], 0.01, 1.0).is_err());
        assert!(simulate_saturated(&p, &CASE1, 0.0, 1.0).is_err());
        assert!(simulate_saturated(&p, &CASE1, 0.01, f64::INFINITY).is_err());
        assert!(simulate_saturated(&p, &[1.0, f64::NAN, 0.0], 0.01, 1.0).is_err());
        assert!(p.check(3).is_ok());
    }

    #[test]
    fn params_are_tunable_and_serde() {
        struct Names(Vec<String>);
        impl ParamVisitor for Names {
            fn real(&mut self, meta: ParamMeta<'_>, _: &mut f64) {
                self.0.push(meta.name.to_string());
            }
            fn integer(&mut self, _: ParamMeta<'_>, _: &mut usize) {}
            fn choice(&mut self, _: ParamMeta<'_>, _: &[&str], _: &mut String) {}
            fn flag(&mut self, _: ParamMeta<'_>, _: &mut bool) {}
        }
        let mut p = SaturatedParams::default();
        let mut names = Names(vec![]);
        p.visit(&mut names);
        assert_eq!(names.0, ["k", "d", "epsilon.0", "epsilon.1", "delta1", "delta2", "t_m"]);
        assert!(check_ranges(&mut p).is_empty());
        let json = serde_json::to_string(&p).unwrap();
        assert_eq!(serde_json::from_str::<SaturatedParams>(&json).unwrap(), p);
        let q: SaturatedParams = serde_json::from_str(r#"{"d": 5.0}"#).unwrap();
        assert_eq!(q, SaturatedParams { d: 5.0, ..Default::default() });
        assert!(serde_json::from_str::<SaturatedParams>(r#"{"dd": 5.0}"#).is_err());
    }

    /// The printed general entry, `Σ_{p=1}^{r} (−x)^p/p! e^{−x}` (no binomials).
    fn printed_entry(r: usize, x: f64) -> f64 {
        (1..=r).map(|p| (-x).powi(p as i32) / (1..=p).product::<usize>() as f64).sum::<f64>() * (-x).exp()
    }

    #[test]
    fn state_transition_matches_the_matrix_exponential() {
        for n in 3..=8 {
            for (k, d1) in [(1.0, 1.0), (0.5, 2.0), (0.3, 0.7)] {
                for t in [0.0, 0.5, 2.0, 4.0, 7.3] {
                    let closed = state_transition(k, d1, n, t);
                    let expm = (closed_loop_matrix(k, d1, n) * t).exp();
                    let err = (&closed - &expm).abs().max();
                    assert!(err < 1e-12, "n {n} k {k} δ1 {d1} t {t}: {err}");
                }
            }
        }
        let t: f64 = 1.7;
        let phi = state_transition(1.0, 1.0, 3, t);
        let e = (-t).exp();
        assert_eq!(phi, DMatrix::from_row_slice(2, 2, &[e, 0.0, -t * e, e]));
        // The printed entries agree up to the second subdiagonal and differ from the third on.
        let phi = state_transition(1.0, 1.0, 5, t);
        assert!((phi[(2, 0)] - printed_entry(2, t)).abs() < 1e-15);
        assert!((phi[(3, 0)] - printed_entry(3, t)).abs() > 0.1);
    }

    #[test]
    fn suggest_d_reproduces_the_text() {
        let (d, frac) = suggest_d(1.0, 1.0, 3, 4.0);
        assert_eq!(d, 4.0);
        assert!((frac - 4.0 * (-4.0f64).exp()).abs() < 1e-15 && (frac - 0.07).abs() < 0.005, "{frac}");
        let (d, frac) = suggest_d(1.0, 1.0, 3, 5.0);
        assert_eq!(d, 5.0);
        assert!((frac - 0.03).abs() < 0.005, "{frac}");
        assert_eq!(suggest_d(0.5, 2.0, 3, 4.0), suggest_d(1.0, 1.0, 3, 4.0));
    }

    /// sup over T ≥ t_m of ‖e^{A_c T}‖∞ (on a grid of 0.01 over 100 s; the entries decay).
    fn worst_transition_norm(c: f64, n: usize, t_m: f64) -> f64 {
        (0..10_000)
            .map(|i| {
                state_transition(c, 1.0, n, t_m + 0.01 * i as f64).row_iter().map(|r| r.abs().sum()).fold(0.0, f64::max)
            })
            .fold(0.0, f64::max)
    }

    /// The bound on ‖x(t2)‖∞ checked by the property test. After t1 the w-system (w′ in branch 2)
    /// is linear with `w(t2) = e^{A_c (t2 − t1)} w(t1)`, `t2 − t1 = |x1(t1)|/c ≥ d/c = T_m`, and
    /// `w(t1)` lies in the box Ω (`|w_i| ≤ ε_i/c`). So `|w(t2)|∞ ≤ φ(T_m) max ε/c` with
    /// `φ(T_m) = sup_{T ≥ T_m} ‖e^{A_c T}‖∞` (n = 3: `(1 + T_m) e^{−T_m}` = 0.092 for T_m = 4),
    /// and z = M⁻¹ w with ‖M⁻¹‖∞ = 2^{n−2} (inverse binomial transform). x1(t2) = 0.
    fn final_state_bound(p: &SaturatedParams, n: usize) -> f64 {
        let c = p.rate();
        let eps_max = p.epsilon.iter().fold(0.0, |a: f64, e| a.max(*e));
        (1u64 << (n - 2)) as f64 * worst_transition_norm(c, n, p.d / c) * eps_max / c
    }

    /// The per-run check: `|w(t2)|∞ ≤ ‖e^{A_c (t2−t1)}‖∞ |w(t1)|∞`, and the absolute bound.
    fn check_final_state(p: &SaturatedParams, r: &SaturatedRun, bound: f64) -> Result<f64, TestCaseError> {
        let (t1, t2) = (r.t1.unwrap(), r.t2.unwrap());
        let n = r.x[0].len();
        let (k1, k2) = (sample_at(r, t1), sample_at(r, t2));
        let phi = state_transition(p.k, p.delta1, n, t2 - t1);
        let phi_norm = phi.row_iter().map(|row| row.abs().sum()).fold(0.0, f64::max);
        let (w1, w2) = (inf_norm(&r.w[k1]), inf_norm(&r.w[k2]));
        prop_assert!(w2 <= phi_norm * w1 * (1.0 + 1e-6) + 1e-12, "w(t2) {w2} > {phi_norm} × {w1}");
        let x2 = &r.x[k2];
        prop_assert!(x2[0].abs() < 1e-9, "x1(t2) = {}", x2[0]);
        let xn = inf_norm(x2);
        prop_assert!(xn <= bound, "‖x(t2)‖∞ = {xn} > {bound}");
        Ok(xn)
    }

    fn initial_state(n: usize, r: f64) -> impl Strategy<Value = Vec<f64>> {
        (prop::collection::vec(-r..=r, n), 0..4u8).prop_map(|(mut x, pick)| {
            if pick == 0 {
                x[0] = 0.0;
            }
            x
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]
        /// n = 3, |x_i| ≤ 5 (x1 = 0 a quarter of the time), the text's parameters, dt = 0.01.
        /// Measured over 1000 states: t2 ≤ 77.4 s (corner (0, −5, 5): 82.5 s), so the horizon
        /// is 100 s; ‖x(t2)‖∞ ≤ 0.064 (≤ 0.045 ‖x0‖), |w(t2)|∞ ≤ 0.041 against the bound
        /// 2 × 0.0458 = 0.092 of [`final_state_bound`].
        #[test]
        fn saturated_n3_bounded_and_converges(x0 in initial_state(3, 5.0)) {
            let p = SaturatedParams::default();
            let r = simulate_saturated(&p, &x0, 0.01, 100.0).unwrap();
            assert_bounds(&p, &r);
            prop_assert!(r.t2.is_some(), "t2 not reached from {x0:?}");
            prop_assert_eq!(r.flipped, x0[0] < 0.0);
            static BOUND: std::sync::OnceLock<f64> = std::sync::OnceLock::new();
            check_final_state(&p, &r, *BOUND.get_or_init(|| final_state_bound(&p, 3)))?;
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]
        /// n = 4 with ε = (1, 2, 4)/7 and |x_i| ≤ 2, dt = 0.02, horizon 800 s (measured: t2 median
        /// 58 s, max 392 s over 40 states; for |x_i| ≤ 5 the median is ≈ 520 s and > 10 % take
        /// over 1500 s, because w1 grows while w2, w3 saturate and then decays at only ε1/s).
        #[test]
        fn saturated_n4_bounded_and_converges(x0 in initial_state(4, 2.0)) {
            let p = SaturatedParams { epsilon: vec![1.0 / 7.0, 2.0 / 7.0, 4.0 / 7.0], ..Default::default() };
            let r = simulate_saturated(&p, &x0, 0.02, 800.0).unwrap();
            assert_bounds(&p, &r);
            prop_assert!(r.t2.is_some(), "t2 not reached from {x0:?}");
            static BOUND: std::sync::OnceLock<f64> = std::sync::OnceLock::new();
            check_final_state(&p, &r, *BOUND.get_or_init(|| final_state_bound(&p, 4)))?;
        }
    }

    /// The sampled feedback, closing the loop on the ideal chain with inputs held over each
    /// step, follows the located-event run: same branch, t1 within a step, the same end state
    /// to within the sampling error.
    #[test]
    fn sampled_feedback_follows_the_exact_run() {
        for x0 in [CASE1.to_vec(), CASE2.to_vec(), vec![-12.0, 5.0, -3.0]] {
            let p = SaturatedParams::default();
            let dt = 1e-3;
            let exact = simulate_saturated(&p, &x0, dt, 20.0).unwrap();
            let mut fb = SaturatedFeedback::new(&p, &x0).unwrap();
            let mut x = x0.clone();
            let mut rk = Rk4::new(3);
            for k in 0..20_000 {
                let u = fb.control(k as f64 * dt, &x);
                let mut f = |_t: f64, s: &[f64], ds: &mut [f64]| rhs_reordered(s, u[0], u[1], ds);
                rk.step(&mut f, 0.0, &mut x, dt);
            }
            let t1 = fb.t1().unwrap();
            assert!((t1 - exact.t1.unwrap()).abs() <= 5.0 * dt, "{x0:?}: {t1} vs {:?}", exact.t1);
            assert_eq!(fb.phase(), Phase::Done);
            let end = exact.x.last().unwrap();
            for (a, b) in x.iter().zip(end) {
                assert!((a - b).abs() < 0.02, "{x0:?}: {x:?} vs {end:?}");
            }
        }
    }
}
