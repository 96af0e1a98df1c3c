//! Pomet's time-varying control (4.5.1) and the ρ-exponential homogeneous stabiliser (4.5.2).
//!
//! Both are written for n = 3 on the system printed above (4.5.1): `x1' = u1, x2' = u2,
//! x3' = x2 u1` (the chained form (1.3.1), [`Coords::Chained`]).
//!
//! **Pomet (4.5.1)**: `u1 = −x1 + x3 cos t`, `u2 = −x2 + x3² sin t`, with the Lyapunov function
//! printed after (4.5.1) ([`pomet_v`]):
//!
//! ```text
//! V(t, x) = (x1 − x3 (cos t + sin t)/2)² + (x2 − x3² (sin t − cos t)/2)² + x3².
//! ```
//!
//! **ρ-exponential (4.5.2)**: `u1 = −x1 + λ x3 cos t`, `u2 = −x2 + λ³ x3² sin t`, with λ > 0 from
//! (4.5.3) `V(t, Δ_λ x) = C`, `Δ_λ x = (λ x1, λ x2, λ² x3)`. λ = 1/ρ(x) for the homogeneous
//! "norm" ρ of the dilation, and the closed loop is homogeneous of degree 0: `u(Δ_μ x) = μ u(x)`.
//!
//! *Solving (4.5.3).* `g(λ) = V(t, Δ_λ x)` is a polynomial in λ with powers 2..8,
//! `g(0) = 0 < C`, and `g(λ) ≥ λ⁴ x3²` (its last square), so `g(λ_hi) ≥ C` at
//! `λ_hi = (C/x3²)^{1/4}`. For x3 = 0, `g = λ²(x1² + x2²)` and λ is explicit. `g` need not be
//! monotone (the cross terms `−λ³ x1 x3 (cos t + sin t)` and `−λ⁵ x2 x3² (sin t − cos t)` can be
//! negative), so (4.5.3) can have several roots. We take the **smallest** root: `Δ_λ x` is the
//! first point of the dilation orbit of x, coming out of the origin, on the level set V = C.
//! That choice keeps the homogeneity (`λ(Δ_μ x) = λ(x)/μ`), and it is the root reached
//! continuously from λ = 0. The solve is allocation-free. Usually Newton converges in two
//! or three steps from the previous RK4 stage's λ (about four from λ_hi = (C/x3²)^{1/4}, the
//! start when there is none or when the warm start fails) to a root r that a cheap certificate
//! proves to be the smallest one
//! ([`solve_lambda_sc`]: a bracket of relative width 8e-14 around r, and g < C below it by
//! interval bounds of g and g′ on pieces). When that fails, the general solve: a lower bound λ_lo, the
//! root of `S(λ) = Σ |a_k| λ^k = C` over the five coefficients `a_k` of g (below it `g ≤ S < C`;
//! Newton from λ_hi, monotone since S is convex), a walk upward in pieces (starting at ratio
//! [`SCAN_RATIO`]) to the first λ with `g ≥ C` (at most `λ_hi`), each piece certified by the same
//! interval bounds (root-free, or g increasing on it so that its crossing is the first), then
//! Illinois false position in that bracket to a relative width of [`LAMBDA_RTOL`]. (An earlier
//! uncertified ratio scan could step over two close roots near tangencies, e.g. at C = 10 around
//! t ≈ 2.7 s.) At x = 0 the control is 0.
//!
//! *The level C.* The text says C can only be found by numerical tests; [`RhoExpParams`]
//! documents the value chosen and the test behind it.

use serde::{Deserialize, Serialize};

use super::sigma::{check_finite_state, validate_prefixed};
use super::{ChainedLaw, Coords};
use crate::sim::params::{ParamMeta, ParamVisitor, Tunable};
use crate::sim::SimError;

/// Ratio of the geometric scan for the first root of (4.5.3).
pub const SCAN_RATIO: f64 = 1.05;

/// Relative width to which the root of (4.5.3) is bisected.
pub const LAMBDA_RTOL: f64 = 1e-13;

/// The Lyapunov function printed after (4.5.1).
pub fn pomet_v(t: f64, x: &[f64]) -> f64 {
    let (c, s) = (t.cos(), t.sin());
    let a = x[0] - 0.5 * x[2] * (c + s);
    let b = x[1] - 0.5 * x[2] * x[2] * (s - c);
    a * a + b * b + x[2] * x[2]
}

fn check_order(name: &str, x0: &[f64]) -> Result<(), SimError> {
    if x0.len() != 3 {
        return Err(SimError::Dimension(format!(
            "{name} is written for the third-order chained system (4.5.1) only, got n = {}",
            x0.len()
        )));
    }
    Ok(())
}

/// Pomet's time-varying control (4.5.1), n = 3. No parameters.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Pomet {
    trig: super::TrigCache,
}

impl ChainedLaw for Pomet {
    fn id(&self) -> &'static str {
        "pomet"
    }
    fn label(&self) -> String {
        "Pomet time-varying (4.5.1)".to_string()
    }
    fn coords(&self) -> Coords {
        Coords::Chained
    }
    fn pure_feedback(&self) -> bool {
        true
    }
    fn start(&mut self, x0: &[f64], _horizon: f64, _internal0: &mut [f64]) -> Result<(), SimError> {
        check_order("Pomet's control (4.5.1)", x0)?;
        check_finite_state(x0)
    }
    fn control(&self, t: f64, _t_seg: f64, x: &[f64], _internal: &[f64], _dinternal: &mut [f64]) -> [f64; 2] {
        // (4.5.1)
        let (sn, cs) = self.trig.sin_cos(t);
        [-x[0] + x[2] * cs, -x[1] + x[2] * x[2] * sn]
    }
}

/// Tuning of the ρ-exponential stabiliser (4.5.2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RhoExpParams {
    /// Level C of (4.5.3) `V(t, Δ_λ x) = C` (dimensionless, > 0). Larger C: larger λ (the state
    /// is dilated out to a larger level set), so stronger time-varying terms `λ x3 cos t`,
    /// `λ³ x3² sin t` and larger inputs. The text gives no value; the default
    /// [`RhoExpParams::DEFAULT_C`] is from a scan.
    pub c: f64,
}

impl RhoExpParams {
    /// Default level C = 4. Chosen by simulating the third-order system from the chained state
    /// x(0) = (0, 0, 1) at dt = 1e-3 over 30 s (the test `level_scan_behind_the_default_and_the_text`):
    ///
    /// | C | 0.1 | 1 | 2 | 2.5 | 3 | 3.5 | **4** | 5 | 7 | 10 | 30 |
    /// |---|---|---|---|---|---|---|---|---|---|---|---|
    /// | 2 % settling (s) | — | 26.6 | 15.2 | 12.6 | 12.0 | 10.0 | **9.8** | 11.3 | 9.2 | 17.1 | — |
    /// | ‖x(30)‖ | 5e-1 | 1e-2 | 2e-4 | 3e-5 | 9e-6 | 6e-7 | **1e-7** | 4e-6 | 1e-6 | 7e-4 | 2e-2 |
    /// | peak u2 | 0.12 | 0.53 | 0.87 | 1.03 | 1.19 | 1.35 | **1.50** | 1.80 | 2.39 | 3.27 | 10.4 |
    ///
    /// The dependence is not monotone; C = 4 has the smallest final error and (nearly) the
    /// shortest settling time with a moderate input peak. C = 2 reproduces the text's "around
    /// 15 s" settling time (Fig. 4.2). From the physically equivalent start (chained (0, 1, 0),
    /// x3 ≡ 0) the time-varying terms vanish and C does not matter.
    pub const DEFAULT_C: f64 = 4.0;
}

impl Default for RhoExpParams {
    fn default() -> Self {
        RhoExpParams { c: RhoExpParams::DEFAULT_C }
    }
}

impl Tunable for RhoExpParams {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        v.real(
            ParamMeta::positive("c", "", 0.0, 1e6, "level C of V(t, Δ_λ x) = C (4.5.3); sets the homogeneous norm"),
            &mut self.c,
        );
    }
}

/// The ρ-exponential stabiliser (4.5.2), n = 3.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RhoExp {
    /// Tuning.
    pub params: RhoExpParams,
    trig: super::TrigCache,
    /// The last λ solved: Newton's starting point for the next solve ([`solve_lambda_from`]).
    warm: WarmStart,
}

impl RhoExp {
    /// A ρ-exponential stabiliser with the given tuning.
    pub fn new(params: RhoExpParams) -> Self {
        RhoExp { params, trig: Default::default(), warm: Default::default() }
    }
}

/// The last root of (4.5.3) found, as a starting point (a cache: it carries no state of the law).
#[derive(Debug, Clone, Default)]
struct WarmStart(std::cell::Cell<f64>);

impl PartialEq for WarmStart {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// g(λ) = V(t, Δ_λ x) of (4.5.3), from `p = cos t + sin t`, `q = sin t − cos t`.
#[inline]
fn v_dilated(lambda: f64, x: &[f64], p: f64, q: f64) -> f64 {
    let l2x3 = lambda * lambda * x[2];
    let a = lambda * x[0] - 0.5 * l2x3 * p;
    let b = lambda * x[1] - 0.5 * l2x3 * l2x3 * q;
    a * a + b * b + l2x3 * l2x3
}

/// The smallest λ > 0 with `V(t, Δ_λ x) = c` (4.5.3); `None` at x = 0 (no root) or on overflow.
pub fn solve_lambda(c: f64, t: f64, x: &[f64]) -> Option<f64> {
    let (sn, cs) = t.sin_cos();
    solve_lambda_sc(c, sn, cs, x)
}

/// [`solve_lambda`] with sin t and cos t given.
///
/// First Newton on g from λ_hi, whose limit r is returned only once it is *certified* to be the
/// smallest root to `FAST_EPS` (`fast_lambda`); otherwise (rare: near-tangent levels, Newton
/// wandering) the general solve of the module doc runs. Both paths are functions of (t, x) only.
pub fn solve_lambda_sc(c: f64, sn: f64, cs: f64, x: &[f64]) -> Option<f64> {
    solve_lambda_from(c, sn, cs, x, f64::NAN)
}

/// [`solve_lambda_sc`] with Newton started at `start` (a nearby root, e.g. the previous RK4
/// stage's) when it is finite and positive; otherwise, and when that start does not end on a
/// certified smallest root, from λ_hi. The start only changes how many steps Newton takes: the
/// root returned is certified the smallest one either way (to the relative width `FAST_EPS`), so
/// the result is a function of (t, x) to that width.
pub fn solve_lambda_from(c: f64, sn: f64, cs: f64, x: &[f64], start: f64) -> Option<f64> {
    if x[2] != 0.0 {
        if start.is_finite() && start > 0.0 {
            if let Some(l) = fast_lambda(c, sn, cs, x[0], x[1], x[2], start) {
                return Some(l);
            }
        }
        let hi = (c / (x[2] * x[2])).sqrt().sqrt();
        if let Some(l) = fast_lambda(c, sn, cs, x[0], x[1], x[2], hi) {
            return Some(l);
        }
    }
    solve_lambda_general(c, sn, cs, x)
}

/// Half-width (relative) of the bracket [`fast_lambda`] certifies around its root.
const FAST_EPS: f64 = 4e-14;

/// The fast path of [`solve_lambda_sc`] (x3 ≠ 0): Newton from `start` to a limit r, then a
/// certificate that r is the smallest root; `None` when Newton or the certificate fails.
///
/// Newton stops once a step is below 1e-7 of λ and the bracket (i) holds at the new iterate
/// (quadratic convergence leaves it ~1e-14 from the root: one step fewer than stepping until
/// the step itself is ~1e-12); a step below 1e-12 of λ with the bracket failing gives up.
///
/// The certificate: (i) `g(r(1−ε)) < C ≤ g(r(1+ε))`, ε = [`FAST_EPS`], so a root lies within
/// ε r of r; (ii) `g < C` on `(0, r(1−ε)]`, walked down in pieces [u, v] from `v = r(1−ε)`: a
/// piece passes if a lower bound of `g′(λ)/λ` on it (positive terms at u, negative at v) is
/// positive, since then g rises to g(v) < C, or if an upper bound of g on it (positive terms at
/// v, negative at u) is below C; either way g(u) < C for the next piece down.
#[inline]
fn fast_lambda(c: f64, sn: f64, cs: f64, x1: f64, x2: f64, x3: f64, start: f64) -> Option<f64> {
    let (p, q) = (cs + sn, sn - cs);
    let x3s = x3 * x3;
    let r2 = x1 * x1 + x2 * x2;
    let s3 = -x1 * x3 * p;
    let a4 = x3s * (0.25 * p * p + 1.0);
    let s5 = -x2 * x3s * q;
    let a8 = 0.25 * x3s * x3s * q * q;
    let x = [x1, x2, x3];
    let bracket =
        |l: f64| v_dilated(l * (1.0 - FAST_EPS), &x, p, q) < c && v_dilated(l * (1.0 + FAST_EPS), &x, p, q) >= c;
    let mut l = start;
    let mut converged = false;
    for _ in 0..12 {
        let l2 = l * l;
        let l3 = l2 * l;
        let l4 = l2 * l2;
        let gv = ((a8 * l3 + s5) * l + a4) * l4 + (s3 * l + r2) * l2;
        let dg = ((8.0 * a8 * l4 + 5.0 * s5 * l) * l3 + 4.0 * a4 * l3) + (3.0 * s3 * l + 2.0 * r2) * l;
        let step = (gv - c) / dg;
        let next = l - step;
        if !(next.is_finite() && next > 0.0) {
            return None;
        }
        l = next;
        if step.abs() <= 1e-7 * l && bracket(l) {
            converged = true;
            break;
        }
        if step.abs() <= 1e-12 * l {
            // Converged without the bracket: not a certifiable root.
            return None;
        }
    }
    if !converged {
        return None;
    }
    let lo = l * (1.0 - FAST_EPS);
    // (ii) Pieces [u, v] = [v (1 − w), v] from v = lo down: the relative width w starts at 1/4
    // (on the comparison scene fewer pieces in all than starting at 1/32 or 1/2), doubles after a
    // piece that passes and shrinks fourfold after one that fails; w ≥ 1/2 reaches down to 0.
    let coef = Coef { r2, s3, a4, s5, a8 };
    let (mut v, mut w) = (lo, 0.25);
    for _ in 0..48 {
        let u = if w >= 0.5 { 0.0 } else { v * (1.0 - w) };
        let (dmin, gmax) = coef.piece_bounds(u, v);
        let pass = dmin > 0.0 || gmax < c * (1.0 - 1e-12);
        if pass {
            if u == 0.0 {
                return Some(l);
            }
            v = u;
            w *= 2.0;
        } else {
            w *= 0.25;
            if w < 1e-6 {
                return None;
            }
        }
    }
    None
}

/// The coefficients of g(λ) = r2 λ² + s3 λ³ + a4 λ⁴ + s5 λ⁵ + a8 λ⁸ (r2, a4, a8 ≥ 0).
#[derive(Clone, Copy)]
struct Coef {
    r2: f64,
    s3: f64,
    a4: f64,
    s5: f64,
    a8: f64,
}

impl Coef {
    /// On [u, v] (0 ≤ u ≤ v): a lower bound of g′(λ)/λ = 2 r2 + 3 s3 λ + 4 a4 λ² + 5 s5 λ³ + 8 a8 λ⁶
    /// and an upper bound of g (each term's positive part at one end, negative part at the other).
    #[inline]
    fn piece_bounds(&self, u: f64, v: f64) -> (f64, f64) {
        let Coef { r2, s3, a4, s5, a8 } = *self;
        let (p3, n3) = (s3.max(0.0), s3.min(0.0));
        let (p5, n5) = (s5.max(0.0), s5.min(0.0));
        let (u2, v2) = (u * u, v * v);
        let (u3, v3) = (u2 * u, v2 * v);
        let dmin = 2.0 * r2 + 3.0 * (p3 * u + n3 * v) + 4.0 * a4 * u2 + 5.0 * (p5 * u3 + n5 * v3) + 8.0 * a8 * u3 * u3;
        let (u4, v4) = (u2 * u2, v2 * v2);
        let gmax = r2 * v2 + (p3 * v3 + n3 * u3) + a4 * v4 + (p5 * v4 * v + n5 * u4 * u) + a8 * v4 * v4;
        (dmin, gmax)
    }
}

/// The general solve of (4.5.3) (module doc): lower bound, certified scan, Illinois.
fn solve_lambda_general(c: f64, sn: f64, cs: f64, x: &[f64]) -> Option<f64> {
    let (x1, x2, x3) = (x[0], x[1], x[2]);
    let r2 = x1 * x1 + x2 * x2;
    if x3 == 0.0 {
        if r2 == 0.0 {
            return None;
        }
        let l = (c / r2).sqrt();
        return l.is_finite().then_some(l);
    }
    let (p, q) = (cs + sn, sn - cs);
    let x3s = x3 * x3;
    // Coefficients of g(λ) = Σ a_k λ^k, k = 2, 3, 4, 5, 8 (magnitudes).
    let coef: [(i32, f64); 5] = [
        (2, r2),
        (3, (x1 * x3 * p).abs()),
        (4, x3s * (0.25 * p * p + 1.0)),
        (5, (x2 * x3s * q).abs()),
        (8, 0.25 * x3s * x3s * q * q),
    ];
    let hi = (c / x3s).sqrt().sqrt();
    let (s3, s5) = (-x1 * x3 * p, -x2 * x3s * q);
    if s3 >= 0.0 && s5 >= 0.0 {
        // Every coefficient of g is ≥ 0 (Descartes: exactly one positive root) and g is increasing
        // and convex for λ > 0, so Newton from hi (g(hi) ≥ x3² hi⁴ = C) decreases monotonically
        // onto the root: the smallest root, in about six steps and no scan.
        let (a4, a8) = (coef[2].1, coef[4].1);
        let mut l = hi;
        for _ in 0..100 {
            let l2 = l * l;
            let l3 = l2 * l;
            let l4 = l2 * l2;
            let gv = r2 * l2 + s3 * l3 + a4 * l4 + s5 * l4 * l + a8 * l4 * l4;
            let dg = 2.0 * r2 * l + 3.0 * s3 * l2 + 4.0 * a4 * l3 + 5.0 * s5 * l4 + 8.0 * a8 * l4 * l3;
            let next = l - (gv - c) / dg;
            if !(next.is_finite() && next > 0.0) {
                break;
            }
            let done = l - next <= LAMBDA_RTOL * l;
            l = next;
            if done {
                break;
            }
        }
        return l.is_finite().then_some(l);
    }
    // Lower bound: the root u0 of S(u) = Σ |a_k| u^k = C (g ≤ S, so g < C below u0). S is convex
    // and increasing, so Newton from any u with S(u) ≥ C decreases monotonically onto u0. Each
    // u_k = (C/|a_k|)^{1/k} has S(u_k) ≥ C; start from the smallest of those that need only
    // square roots (k = 2, 4, 8).
    let [a2, a3, a4, a5, a8] = coef.map(|(_, a)| a);
    let s_and_ds = |u: f64| {
        let u2 = u * u;
        let u3 = u2 * u;
        let u4 = u2 * u2;
        let u7 = u4 * u3;
        let sv = a2 * u2 + a3 * u3 + a4 * u4 + a5 * u4 * u + a8 * u4 * u4;
        let dv = 2.0 * a2 * u + 3.0 * a3 * u2 + 4.0 * a4 * u3 + 5.0 * a5 * u4 + 8.0 * a8 * u7;
        (sv, dv)
    };
    let mut lo = hi;
    if a2 > 0.0 {
        lo = lo.min((c / a2).sqrt());
    }
    if a8 > 0.0 {
        lo = lo.min((c / a8).sqrt().sqrt().sqrt());
    }
    for _ in 0..60 {
        let (sv, dv) = s_and_ds(lo);
        let next = lo - (sv - c) / dv;
        if !(next.is_finite() && next > 0.0) {
            break;
        }
        let done = lo - next <= 1e-12 * lo;
        lo = next;
        if done {
            break;
        }
    }
    let lo = lo * (1.0 - 1e-9);
    if !(lo.is_finite() && hi.is_finite() && lo > 0.0) {
        return None;
    }
    let mut a = lo.min(hi);
    if v_dilated(a, x, p, q) >= c {
        return Some(a);
    }
    // Walk upward in pieces [b, v] to the first λ with g ≥ C (g(hi) ≥ C guarantees an end). A
    // piece below C is passed only when certified root-free (g increasing on it, or an upper
    // bound of g below C); a piece that reaches C is accepted only when g is increasing on it
    // (so the crossing in it is the first and only one); otherwise the piece shrinks.
    let coef =
        Coef { r2, s3: -x1 * x3 * p, a4: x3s * (0.25 * p * p + 1.0), s5: -x2 * x3s * q, a8: 0.25 * x3s * x3s * q * q };
    let mut b = a;
    let mut gb = v_dilated(b, x, p, q);
    let mut g_next;
    let mut w = SCAN_RATIO - 1.0;
    loop {
        let next = (b * (1.0 + w)).min(hi);
        g_next = v_dilated(next, x, p, q);
        let (dmin, gmax) = coef.piece_bounds(b, next);
        let rising = dmin > 0.0;
        if g_next >= c {
            if rising || w < 1e-9 {
                a = b;
                b = next;
                break;
            }
            w *= 0.25;
            continue;
        }
        if rising || gmax < c * (1.0 - 1e-12) || w < 1e-9 {
            if next >= hi {
                a = b;
                b = next;
                break;
            }
            b = next;
            gb = g_next;
            w = (w * 2.0).min(1.0);
        } else {
            w *= 0.25;
        }
    }
    // Illinois false position on [a, b] with g(a) < C ≤ g(b): the bracket is kept (so the root
    // found is the first one, as with bisection) but convergence is superlinear (≈ 8 evaluations
    // instead of ≈ 45 for bisection to the same tolerance).
    let (mut fa, mut fb) = (gb - c, g_next - c);
    let mut side = 0i8;
    for _ in 0..200 {
        if b - a <= LAMBDA_RTOL * b {
            break;
        }
        let mut m = (a * fb - b * fa) / (fb - fa);
        if !(m > a && m < b) {
            m = 0.5 * (a + b);
        }
        let fm = v_dilated(m, x, p, q) - c;
        if fm >= 0.0 {
            b = m;
            fb = fm;
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        } else {
            a = m;
            fa = fm;
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        }
        if fm.abs() <= 1e-15 * c {
            return m.is_finite().then_some(m);
        }
    }
    let l = 0.5 * (a + b);
    l.is_finite().then_some(l)
}

impl ChainedLaw for RhoExp {
    fn id(&self) -> &'static str {
        "rho_exp"
    }
    fn label(&self) -> String {
        format!("ρ-exponential stabiliser, C = {} (4.5.2)", self.params.c)
    }
    fn coords(&self) -> Coords {
        Coords::Chained
    }
    fn pure_feedback(&self) -> bool {
        true
    }
    fn start(&mut self, x0: &[f64], _horizon: f64, _internal0: &mut [f64]) -> Result<(), SimError> {
        check_order("the ρ-exponential stabiliser (4.5.2)", x0)?;
        check_finite_state(x0)?;
        self.warm.0.set(f64::NAN);
        validate_prefixed("rho_exp", &mut self.params.clone())
    }
    fn control(&self, t: f64, _t_seg: f64, x: &[f64], _internal: &[f64], _dinternal: &mut [f64]) -> [f64; 2] {
        let (sn, cs) = self.trig.sin_cos(t);
        match solve_lambda_from(self.params.c, sn, cs, x, self.warm.0.get()) {
            // (4.5.2)
            Some(l) => {
                self.warm.0.set(l);
                [-x[0] + l * x[2] * cs, -x[1] + l * l * l * x[2] * x[2] * sn]
            }
            // x = 0 (or a state so small that λ overflows): the time-varying terms vanish.
            None => [-x[0], -x[1]],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::control::chained::metrics::{measure, ControllerMetrics};
    use crate::sim::control::chained::simulate_law;

    fn run(law: &mut dyn ChainedLaw, x0: &[f64]) -> (ControllerMetrics, Vec<f64>) {
        let r = simulate_law(law, x0, 1e-3, 30.0).unwrap();
        (measure(&r, law.id(), &law.label(), law.pure_feedback()), r.norms())
    }

    #[test]
    fn lambda_solves_the_level_equation_and_is_the_smallest_root() {
        let c = 0.7;
        for (t, x) in
            [(0.3, [0.2, -0.5, 0.8]), (2.0, [1.0, 0.0, -0.1]), (4.0, [0.0, 0.0, 1e-6]), (1.0, [0.3, 0.4, 0.0])]
        {
            let l = solve_lambda(c, t, &x).unwrap();
            let p = t.cos() + t.sin();
            let q = t.sin() - t.cos();
            let g = v_dilated(l, &x, p, q);
            assert!((g - c).abs() < 1e-9 * c, "t {t} x {x:?}: g(λ) = {g}");
            assert!((pomet_v(t, &[l * x[0], l * x[1], l * l * x[2]]) - c).abs() < 1e-9);
            // No smaller root on a fine grid.
            for k in 1..2000 {
                let s = l * k as f64 / 2000.0;
                assert!(v_dilated(s, &x, p, q) < c * (1.0 + 1e-9), "root below λ at {s}");
            }
        }
        assert_eq!(solve_lambda(c, 0.0, &[0.0, 0.0, 0.0]), None);
    }

    #[test]
    fn lambda_is_homogeneous() {
        let x = [0.4, -0.3, 0.9];
        let mu = 3.7;
        let l = solve_lambda(1.0, 1.1, &x).unwrap();
        let lm = solve_lambda(1.0, 1.1, &[mu * x[0], mu * x[1], mu * mu * x[2]]).unwrap();
        assert!((lm * mu / l - 1.0).abs() < 1e-10, "{l} {lm}");
    }

    #[test]
    fn lambda_takes_the_first_of_several_roots() {
        // At t = π/2 (p = q = 1) and x = (0, 10, 1): g = (10λ − λ⁴/2)² + 5λ⁴/4 rises to a hump
        // near λ = 2 (g ≈ 164), dips near λ = 2.7 (g ≈ 68), then rises for good.
        let t = std::f64::consts::FRAC_PI_2;
        let x = [0.0, 10.0, 1.0];
        let (p, q) = (t.cos() + t.sin(), t.sin() - t.cos());
        let g = |l: f64| v_dilated(l, &x, p, q);
        // Find a level between a local max and the following local min.
        let grid: Vec<f64> = (1..20000).map(|k| k as f64 * 1e-3).collect();
        let vals: Vec<f64> = grid.iter().map(|l| g(*l)).collect();
        let imax = (1..vals.len() - 1).find(|&i| vals[i] > vals[i - 1] && vals[i] > vals[i + 1]).unwrap();
        let imin = (imax + 1..vals.len() - 1).find(|&i| vals[i] < vals[i - 1] && vals[i] < vals[i + 1]).unwrap();
        let c = 0.5 * (vals[imax] + vals[imin]);
        let l = solve_lambda(c, t, &x).unwrap();
        assert!(l < grid[imax], "λ = {l} should lie before the hump at {}", grid[imax]);
        assert!((g(l) - c).abs() < 1e-9 * c);
    }

    #[test]
    fn refuses_other_orders() {
        assert!(matches!(Pomet::default().start(&[0.0; 4], 30.0, &mut []), Err(SimError::Dimension(_))));
        assert!(matches!(RhoExp::default().start(&[0.0; 2], 30.0, &mut []), Err(SimError::Dimension(_))));
        let mut bad = RhoExp::new(RhoExpParams { c: 0.0 });
        match bad.start(&[0.0, 0.0, 1.0], 30.0, &mut []) {
            Err(SimError::InvalidParameter { name, .. }) => assert_eq!(name, "rho_exp.c"),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn control_is_zero_at_the_origin() {
        assert_eq!(RhoExp::default().control(1.0, 1.0, &[0.0; 3], &[], &mut []), [0.0, 0.0]);
        assert_eq!(Pomet::default().control(1.0, 1.0, &[0.0; 3], &[], &mut []), [0.0, 0.0]);
    }

    #[test]
    fn level_scan_behind_the_default_and_the_text() {
        // The scan of RhoExpParams: from the literal start, C = 4 ends closest to the origin among
        // C = 1, 2, 4, 10, and C = 2 settles (2 %) in about 15 s, the text's "around 15 sec".
        let end = |c: f64| {
            let (m, n) = run(&mut RhoExp::new(RhoExpParams { c }), &[0.0, 0.0, 1.0]);
            (m.settling_time_2pct, *n.last().unwrap())
        };
        let (s2, n2) = end(2.0);
        let (_, n4) = end(4.0);
        for c in [1.0, 10.0] {
            assert!(end(c).1 > n4, "C = {c} should end farther than C = 4 ({n4:e})");
        }
        assert!(n2 > n4);
        let s2 = s2.expect("C = 2 settles within 30 s");
        assert!((14.0..16.5).contains(&s2), "C = 2: 2 % settling {s2}");
    }

    #[test]
    fn pomet_is_slow_and_rho_exp_faster() {
        let x0 = [0.0, 0.0, 1.0];
        let (pm, pn) = run(&mut Pomet::default(), &x0);
        let (rm, rn) = run(&mut RhoExp::default(), &x0);
        eprintln!("pomet literal: {pm:?}, |x(30)| = {:.3e}", pn.last().unwrap());
        eprintln!("rho_exp literal: {rm:?}, |x(30)| = {:.3e}", rn.last().unwrap());
        // Both continuous: the largest step-to-step change is O(dt) (ρ-exp: |u2'| ≈ 10.6 at t ≈ 1.85 s).
        assert!(pm.max_jump < 0.002 && rm.max_jump < 0.02, "{} {}", pm.max_jump, rm.max_jump);
        // Pomet: asymptotic and slow, still at a quarter of ‖x(0)‖ after 30 s.
        assert_eq!(pm.settling_time_5pct, None);
        assert!(*pn.last().unwrap() > 0.1);
        // ρ-exponential: settles within 2 % in about 10 s and keeps converging.
        assert!(rm.settling_time_2pct.unwrap() < 12.0, "{:?}", rm.settling_time_2pct);
        assert!(*rn.last().unwrap() < 1e-5);
        // Both oscillate (periodic time-varying terms) before converging.
        assert!(pm.sign_changes > 0 && rm.sign_changes > 0);
    }

    #[test]
    fn rho_exp_jump_scales_with_the_step() {
        // A continuous law: halving dt halves the largest sample-to-sample change.
        let mut jumps = Vec::new();
        for dt in [2e-3, 1e-3] {
            let mut law = RhoExp::default();
            let r = simulate_law(&mut law, &[0.0, 0.0, 1.0], dt, 5.0).unwrap();
            jumps.push(measure(&r, law.id(), &law.label(), true).max_jump);
        }
        let ratio = jumps[0] / jumps[1];
        assert!((ratio - 2.0).abs() < 0.1, "{jumps:?}");
    }

    #[test]
    fn physical_start_has_no_time_varying_action() {
        // The (4.1.1) state (0, 0, 1) is the chained (0, 1, 0): x3 stays 0, both laws reduce to
        // u = (−x1, −x2) and converge like e^{−t}.
        let x0 = Coords::Chained.from_reordered(&[0.0, 0.0, 1.0]);
        let (pm, _) = run(&mut Pomet::default(), &x0);
        let (rm, rn) = run(&mut RhoExp::default(), &x0);
        eprintln!("pomet physical: {pm:?}");
        eprintln!("rho_exp physical: {rm:?}");
        assert_eq!(pm.settling_time_2pct, rm.settling_time_2pct);
        assert!((rm.settling_time_2pct.unwrap() - 0.02_f64.ln().abs()).abs() < 0.01);
        assert!(*rn.last().unwrap() < 1e-12);
    }
}
