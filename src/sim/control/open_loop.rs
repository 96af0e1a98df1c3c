//! Open-loop steering of the chained form (1.3.1), section 3.1 "Open Loop Controls".
//!
//! The chained system of order `n` (states `x1..xn`, here stored 0-based as `x[0]..x[n-1]`) is
//!
//! ```text
//! ẋ1 = u1,   ẋ2 = u2,   ẋi = x(i-1) u1   (i = 3..n)          (1.3.1)
//! ```
//!
//! Three planners of section 3.1 steer it from `x0` to `xf`; each result is an [`OpenLoopPlan`]
//! made of *stages* (time intervals on which the inputs follow one smooth law) whose states are
//! known in closed form, so [`OpenLoopPlan::state`] is exact (no quadrature) and
//! [`simulate_plan`] can be checked against it.
//!
//! # Sinusoids ([`Method::Sinusoids`])
//!
//! Steps 1–2 of the text: one stage with constant inputs `u1 = Δx1/T`, `u2 = Δx2/T` over one
//! period `T = 2π/ω`. Then for `l = 3..n` one stage of one period with
//! `u1 = α sin ωτ`, `u2 = β cos((l-2)ωτ)` (τ: time since the start of the stage, α =
//! [`OpenLoopParams::amplitude`]). The text's closed-form amplitudes are garbled (it writes
//! `u2 = β cos ωt` and then integrates `β sin ωt`, and its final formula lacks the period), so we
//! derive them again. With `y(τ) = x1(τ) − x1(0) = (α/ω)(1 − cos ωτ)`, the chained states are
//! (Cauchy's repeated-integral formula, by induction on `i`)
//!
//! ```text
//! xi(τ) = Σ_{j=0}^{i-2} x(i-j)(0) y^j / j!  +  1/(i-2)! ∫_0^τ u2(σ) (y(τ) − y(σ))^{i-2} dσ.
//! ```
//!
//! After one period `y = 0`, so `xi(T) = xi(0) + (−1)^{i-2}/(i-2)! ∫_0^T u2 y^{i-2} dσ`. With
//! `u2 = β cos(kωσ)` and `m = i − 2`, the integral is `β (α/ω)^m / ω · ∫_0^{2π} cos(ks)(1 − cos s)^m ds`,
//! which vanishes for `m < k` (so `x1..x(l-1)` return to their values) and for `m = k = l − 2`
//! equals `β (α/ω)^k / ω · 2π (−1)^k 2^{-k}`. Hence stage `l` moves `xl` by
//!
//! ```text
//! Δxl = (2π/ω) · (α/(2ω))^{l-2} · β / (l-2)!        (the text's formula times the period 2π/ω)
//! ```
//!
//! and we solve `β = Δxl (l-2)! / ((2π/ω)(α/(2ω))^{l-2})` exactly in closed form; the states above
//! `xl` also change and are corrected by the following stages. Within a stage the states are
//! evaluated from the formula above with `∫ cos(kσ)(1 − cos σ)^r dσ` expanded as a finite cosine
//! series (exact). The total time is `(n − 1) · 2π/ω`. The sinusoidal method is not singular when
//! `x1f = x10` (step 1 then has `u1 = 0`).
//!
//! # Piecewise constant ([`Method::PiecewiseConstant`])
//!
//! `T =` [`OpenLoopParams::horizon`] is split into `n − 1` intervals of length `δ = T/(n − 1)`;
//! `u1 = (x1f − x10)/T` and `u2 = u2,k` on interval `k`. With constant `u1 = a` the formula above
//! gives, for `i = 2..n`,
//!
//! ```text
//! xi(T) = Σ_j x(i-j)(0) (Δx1)^j / j!  +  a^{i-2} δ^{i-1} Σ_k u2,k [(n-k)^{i-1} − (n-1-k)^{i-1}] / (i-1)!
//! ```
//!
//! an (n−1)×(n−1) linear system solved by LU (rows scaled by `a^{i-2} δ^{i-1}`, so the matrix has
//! rational entries independent of `T`). Singular when `x1f = x10` (`a = 0`).
//!
//! # Polynomial ([`Method::Polynomial`])
//!
//! `u1 = sign(x1f − x10)`, `T = |x1f − x10|`, `u2 = c0 + c1 t + … + c(n-2) t^{n-2}`. Writing
//! `u2 = Σ dj (t/T)^j`, `M(T)c + m = (x2f..xnf)` becomes, row `i`,
//! `Σ_j dj j!/(i+j-1)! = (xif − mi)/(sign^{i-2} T^{i-1})` with `mi = Σ_j x(i-j)(0)(Δx1)^j/j!`
//! (exact polynomial integration, `∫_0^T τ^j (T−τ)^{i-2} dτ = T^{i+j-1} j!(i-2)!/(i+j-1)!`).
//! Singular when `x1f = x10` (`T = 0`).
//!
//! # Parallel parking: `x1f = x10`
//!
//! [`plan`] follows the text literally and returns [`SimError::Singular`] for the piecewise and
//! polynomial methods when `x1f = x10`. [`plan_via`] concatenates legs through given via points;
//! [`plan_auto`] inserts the via point of [`via_point`] — drive out to
//! `x1 = x10 ± D` (`D =` [`OpenLoopParams::via_distance`], in the direction of `x1f − x10`) with
//! every other coordinate half way (`(x0i + xfi)/2`), then come back — whenever `|x1f − x10| < D`
//! and the direct leg is singular or has a larger peak `max |xi|` than the two-leg plan.
//! Every plan reports [`OpenLoopPlan::max_abs`], the largest `|xi|` along the way.

use std::fmt;
use std::str::FromStr;

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::sim::math::ode::Rk4;
use crate::sim::math::poly::Poly;
use crate::sim::params::{check_ranges, ParamMeta, ParamVisitor, Tunable};
use crate::sim::SimError;

/// `|x1f − x10| ≤ X1_SINGULAR_TOL · (1 + |x10| + |x1f|)` counts as `x1f = x10` (singular `u1`).
pub const X1_SINGULAR_TOL: f64 = 1e-9;

/// Exact-evaluation samples per stage behind [`OpenLoopPlan::max_abs`].
const PEAK_SAMPLES: usize = 128;

/// Most samples [`simulate_plan_checked`] will produce before refusing the step size.
pub const MAX_SIM_SAMPLES: usize = 10_000_000;

/// Which open-loop steering method of section 3.1 to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Sinusoidal inputs, one state after the other (section 3.1, steps 1..n).
    Sinusoids,
    /// Piecewise-constant `u2` on `n − 1` equal intervals, constant `u1` (section 3.1).
    PiecewiseConstant,
    /// Polynomial `u2` of degree `n − 2`, `u1 = sign(x1f − x10)` (section 3.1).
    Polynomial,
}

impl Method {
    /// All methods, in the order of the text.
    pub const ALL: [Method; 3] = [Method::Sinusoids, Method::PiecewiseConstant, Method::Polynomial];

    /// The name used in scene files and panels: `"sinusoids"`, `"piecewise_constant"`, `"polynomial"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Method::Sinusoids => "sinusoids",
            Method::PiecewiseConstant => "piecewise_constant",
            Method::Polynomial => "polynomial",
        }
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for Method {
    type Err = SimError;

    /// Parses the names of [`Method::as_str`].
    fn from_str(s: &str) -> Result<Self, SimError> {
        Method::ALL.into_iter().find(|m| m.as_str() == s).ok_or_else(|| {
            SimError::invalid(
                "method",
                "one of \"sinusoids\", \"piecewise_constant\", \"polynomial\"",
                format!("\"{s}\""),
            )
        })
    }
}

/// Tuning of the open-loop planners.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OpenLoopParams {
    /// Sinusoids: frequency ω in rad/s; every stage lasts one period `2π/ω` (larger ω: shorter,
    /// faster manoeuvre with larger `u2`).
    pub omega: f64,
    /// Sinusoids: amplitude α of `u1 = α sin ωt`, in units of `x1` per second (for a car, m/s);
    /// larger α means larger `x1` excursions `2α/ω` but smaller `u2` amplitudes.
    pub amplitude: f64,
    /// Piecewise constant: total manoeuvre time `T` in s, split into `n − 1` equal intervals
    /// (shorter `T`: larger inputs, same path).
    pub horizon: f64,
    /// Via point of [`plan_auto`]: how far `D` (units of `x1`, m for a car) to drive out along `x1`
    /// before coming back when `x1f ≈ x10` (larger `D`: longer path, smaller `x2..x(n-1)`).
    pub via_distance: f64,
}

impl Default for OpenLoopParams {
    fn default() -> Self {
        OpenLoopParams { omega: 1.0, amplitude: 1.0, horizon: 5.0, via_distance: 5.0 }
    }
}

impl OpenLoopParams {
    /// Checks every field against the ranges of [`Tunable::visit`]; the first violation as an error.
    pub fn validate(&self) -> Result<(), SimError> {
        let mut copy = *self;
        match check_ranges(&mut copy).into_iter().next() {
            Some((name, expected, got)) => Err(SimError::invalid(&name, &expected, got)),
            None => Ok(()),
        }
    }
}

impl Tunable for OpenLoopParams {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        v.real(
            ParamMeta::positive("omega", "rad/s", 0.0, 100.0, "sinusoid frequency; each stage lasts 2π/ω"),
            &mut self.omega,
        );
        v.real(
            ParamMeta::positive(
                "amplitude",
                "m/s",
                0.0,
                100.0,
                "sinusoid amplitude α of u1 = α sin ωt (x1 units per s)",
            ),
            &mut self.amplitude,
        );
        v.real(
            ParamMeta::positive(
                "horizon",
                "s",
                0.0,
                100.0,
                "piecewise-constant manoeuvre time T (n − 1 equal intervals)",
            ),
            &mut self.horizon,
        );
        v.real(
            ParamMeta::positive("via_distance", "m", 0.0, 100.0, "how far along x1 the automatic via point lies"),
            &mut self.via_distance,
        );
    }
}

/// The input law on one stage, in the stage's local time τ.
#[derive(Debug, Clone)]
pub(crate) enum Law {
    /// Constant `u1`, polynomial `u2(τ)`; `states[i](τ)` are the exact state polynomials.
    Poly { u1: f64, u2: Poly, states: Vec<Poly> },
    /// `u1 = α sin ωτ`, `u2 = β cos kωτ`; `series[r]` are the cosine coefficients of
    /// `cos(ks)(1 − cos s)^r`, `r = 0..n-2`.
    Sine { alpha: f64, omega: f64, beta: f64, k: usize, series: Vec<Vec<f64>> },
}

/// One time interval with one smooth input law.
#[derive(Debug, Clone)]
pub(crate) struct Stage {
    pub(crate) start: f64,
    pub(crate) duration: f64,
    pub(crate) leg: usize,
    pub(crate) x_start: Vec<f64>,
    pub(crate) x_end: Vec<f64>,
    pub(crate) law: Law,
}

impl Stage {
    /// A stage with constant `u1` and polynomial `u2` from `x_start` (chained form integrated exactly).
    fn poly(x_start: &[f64], u1: f64, u2: Poly, duration: f64) -> Stage {
        let n = x_start.len();
        let mut states = Vec::with_capacity(n);
        states.push(Poly::linear(x_start[0], u1));
        states.push(u2.antiderivative().add_constant(x_start[1]));
        for &xi in &x_start[2..] {
            let next = states[states.len() - 1].scale(u1).antiderivative().add_constant(xi);
            states.push(next);
        }
        let x_end = states.iter().map(|p| p.eval(duration)).collect();
        Stage { start: 0.0, duration, leg: 0, x_start: x_start.to_vec(), x_end, law: Law::Poly { u1, u2, states } }
    }

    /// A sinusoidal stage of one period `2π/ω` from `x_start`; end state in closed form.
    fn sine(x_start: &[f64], alpha: f64, omega: f64, beta: f64, k: usize) -> Stage {
        let n = x_start.len();
        let series: Vec<Vec<f64>> = (0..n - 1).map(|r| sine_series(k, r)).collect();
        let mut x_end = x_start.to_vec();
        // xi(T) = xi(0) + (−1)^m/m! · β (α/ω)^m / ω · 2π c0,  m = i − 2 (0-based q = m + 1).
        for (q, x) in x_end.iter_mut().enumerate().skip(1) {
            let m = q - 1;
            let j = beta * (alpha / omega).powi(m as i32) / omega * std::f64::consts::TAU * series[m][0];
            *x += sign_pow(m) / factorial(m) * j;
        }
        Stage {
            start: 0.0,
            duration: std::f64::consts::TAU / omega,
            leg: 0,
            x_start: x_start.to_vec(),
            x_end,
            law: Law::Sine { alpha, omega, beta, k, series },
        }
    }

    /// `(u1, u2)` at local time τ (the formula, also slightly outside the stage).
    fn inputs(&self, tau: f64) -> [f64; 2] {
        match &self.law {
            Law::Poly { u1, u2, .. } => [*u1, u2.eval(tau)],
            Law::Sine { alpha, omega, beta, k, .. } => {
                [alpha * (omega * tau).sin(), beta * (*k as f64 * omega * tau).cos()]
            }
        }
    }

    /// The exact state at local time `τ ∈ [0, duration]`.
    fn state(&self, tau: f64) -> Vec<f64> {
        if tau >= self.duration {
            return self.x_end.clone();
        }
        if tau <= 0.0 {
            return self.x_start.clone();
        }
        match &self.law {
            Law::Poly { states, .. } => states.iter().map(|p| p.eval(tau)).collect(),
            Law::Sine { alpha, omega, beta, series, .. } => {
                let x0 = &self.x_start;
                let n = x0.len();
                let s = omega * tau;
                let y = alpha / omega * (1.0 - s.cos());
                // J_r = ∫_0^τ u2 y^r dσ = β (α/ω)^r / ω · ∫_0^s cos(kσ)(1 − cos σ)^r dσ.
                let jr: Vec<f64> = series
                    .iter()
                    .enumerate()
                    .map(|(r, c)| beta * (alpha / omega).powi(r as i32) / omega * cosine_series_integral(c, s))
                    .collect();
                let mut x = vec![0.0; n];
                x[0] = x0[0] + y;
                for (q, xq) in x.iter_mut().enumerate().skip(1) {
                    let p = q - 1;
                    let free: f64 = (0..=p).map(|j| x0[q - j] * y.powi(j as i32) / factorial(j)).sum();
                    let forced: f64 =
                        (0..=p).map(|r| binomial(p, r) * y.powi((p - r) as i32) * sign_pow(r) * jr[r]).sum::<f64>()
                            / factorial(p);
                    *xq = free + forced;
                }
                x
            }
        }
    }
}

/// An open-loop input schedule `(u1(t), u2(t))` for the chained form, with its exact trajectory.
#[derive(Debug, Clone)]
pub struct OpenLoopPlan {
    method: Method,
    pub(crate) n: usize,
    x0: Vec<f64>,
    pub(crate) stages: Vec<Stage>,
    legs: usize,
    duration: f64,
    max_abs: Vec<f64>,
}

impl OpenLoopPlan {
    /// Total time of the manoeuvre in s (sum of all stage times).
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// `(u1, u2)` at time `t`; `[0, 0]` outside `[0, duration]`.
    pub fn inputs(&self, t: f64) -> [f64; 2] {
        if !(0.0..=self.duration).contains(&t) {
            return [0.0, 0.0];
        }
        let s = &self.stages[self.stage_at(t)];
        s.inputs(t - s.start)
    }

    /// Order `n` of the chained system.
    pub fn n(&self) -> usize {
        self.n
    }

    /// The method that made the plan.
    pub fn method(&self) -> Method {
        self.method
    }

    /// Number of legs (1 for [`plan`], one per consecutive pair of points for [`plan_via`]).
    pub fn legs(&self) -> usize {
        self.legs
    }

    /// The start state the plan was computed for.
    pub fn x0(&self) -> &[f64] {
        &self.x0
    }

    /// The exact state at time `t` from [`OpenLoopPlan::x0`] (closed form; clamped to `[0, duration]`).
    pub fn state(&self, t: f64) -> Vec<f64> {
        if t.is_nan() || t <= 0.0 {
            return self.x0.clone();
        }
        let s = &self.stages[self.stage_at(t.min(self.duration))];
        s.state(t - s.start)
    }

    /// The exact state at the end of the plan.
    pub fn final_state(&self) -> Vec<f64> {
        self.stages.last().map_or_else(|| self.x0.clone(), |s| s.x_end.clone())
    }

    /// Times in `(0, duration)` where a new stage (possibly a jump in the inputs) begins.
    pub fn switch_times(&self) -> Vec<f64> {
        self.stages.iter().skip(1).map(|s| s.start).collect()
    }

    /// Number of stages (intervals with one smooth input law).
    pub fn stage_count(&self) -> usize {
        self.stages.len()
    }

    /// For each state `xi`, the largest `|xi(t)|` along the plan (exact states sampled at 129
    /// points per stage).
    pub fn max_abs(&self) -> &[f64] {
        &self.max_abs
    }

    /// The largest entry of [`OpenLoopPlan::max_abs`].
    pub fn peak(&self) -> f64 {
        self.max_abs.iter().fold(0.0, |a, &b| a.max(b))
    }

    /// Index of the stage containing `t ∈ [0, duration]` (the later one at a switch).
    fn stage_at(&self, t: f64) -> usize {
        self.stages.partition_point(|s| s.start <= t).saturating_sub(1)
    }

    /// Puts the legs' stages one after the other in time and measures the peaks.
    fn assemble(method: Method, x0: &[f64], legs: Vec<Vec<Stage>>) -> OpenLoopPlan {
        let n = x0.len();
        let leg_count = legs.len();
        let mut stages = Vec::new();
        let mut t = 0.0;
        for (leg, leg_stages) in legs.into_iter().enumerate() {
            for mut s in leg_stages {
                s.start = t;
                s.leg = leg;
                t += s.duration;
                stages.push(s);
            }
        }
        let mut max_abs: Vec<f64> = x0.iter().map(|v| v.abs()).collect();
        for s in &stages {
            for j in 0..=PEAK_SAMPLES {
                let x = s.state(s.duration * j as f64 / PEAK_SAMPLES as f64);
                for (m, v) in max_abs.iter_mut().zip(&x) {
                    *m = m.max(v.abs());
                }
            }
        }
        OpenLoopPlan { method, n, x0: x0.to_vec(), stages, legs: leg_count, duration: t, max_abs }
    }
}

/// Plans one leg from `x0` to `xf` exactly as section 3.1 describes the method.
///
/// Errors: [`SimError::InvalidParameter`] / [`SimError::Dimension`] for bad input, and
/// [`SimError::Singular`] for the piecewise-constant and polynomial methods when `x1f = x10`
/// (use [`plan_auto`] or [`plan_via`] for such goals, e.g. parallel parking).
pub fn plan(method: Method, x0: &[f64], xf: &[f64], p: &OpenLoopParams) -> Result<OpenLoopPlan, SimError> {
    p.validate()?;
    check_pair(x0, xf)?;
    let stages = leg_stages(method, x0, xf, p)?;
    Ok(OpenLoopPlan::assemble(method, x0, vec![stages]))
}

/// Plans through `points[0] → points[1] → … → points[last]`, one literal leg per pair.
///
/// Each leg starts from the exact end state of the previous one. Errors name the failing leg.
pub fn plan_via(method: Method, points: &[Vec<f64>], p: &OpenLoopParams) -> Result<OpenLoopPlan, SimError> {
    p.validate()?;
    if points.len() < 2 {
        return Err(SimError::invalid("points", "at least two points (start and goal)", points.len()));
    }
    for w in points.windows(2) {
        check_pair(&w[0], &w[1])?;
    }
    let mut legs = Vec::with_capacity(points.len() - 1);
    let mut cur = points[0].clone();
    for (k, goal) in points.iter().enumerate().skip(1) {
        let stages = leg_stages(method, &cur, goal, p).map_err(|e| on_leg(e, k - 1))?;
        if let Some(last) = stages.last() {
            cur = last.x_end.clone();
        }
        legs.push(stages);
    }
    Ok(OpenLoopPlan::assemble(method, &points[0], legs))
}

/// Plans from `x0` to `xf`, inserting the via point of [`via_point`] when `x1f ≈ x10`.
///
/// Sinusoids are never singular and use one leg. The other methods use one leg when
/// `|x1f − x10| ≥ via_distance`; otherwise they plan `x0 → via → xf` and keep the direct leg only
/// when it exists and its [`OpenLoopPlan::peak`] is not larger.
pub fn plan_auto(method: Method, x0: &[f64], xf: &[f64], p: &OpenLoopParams) -> Result<OpenLoopPlan, SimError> {
    p.validate()?;
    check_pair(x0, xf)?;
    if method == Method::Sinusoids || (xf[0] - x0[0]).abs() >= p.via_distance {
        return plan(method, x0, xf, p);
    }
    let via = via_point(x0, xf, p.via_distance);
    let two_legs = plan_via(method, &[x0.to_vec(), via, xf.to_vec()], p)?;
    match plan(method, x0, xf, p) {
        Ok(direct) if direct.peak() <= two_legs.peak() => Ok(direct),
        _ => Ok(two_legs),
    }
}

/// The automatic via point: `x1 = x10 ± D` (sign of `x1f − x10`, `+` when equal), the other
/// coordinates half way between `x0` and `xf` (for parking: half the sideways shift).
pub fn via_point(x0: &[f64], xf: &[f64], via_distance: f64) -> Vec<f64> {
    let dir = match (x0.first(), xf.first()) {
        (Some(a), Some(b)) if b < a => -1.0,
        _ => 1.0,
    };
    x0.iter()
        .zip(xf)
        .enumerate()
        .map(|(i, (a, b))| if i == 0 { a + dir * via_distance } else { 0.5 * (a + b) })
        .collect()
}

/// RK4 states of (1.3.1) under `plan`'s inputs from `x0` at `t = 0, dt, 2dt, …` up to the first
/// multiple of `dt` at or after the end (inputs are zero after it, so the last entry is the final state).
///
/// Steps are split at the plan's switching times so that no step straddles a jump. Bad input
/// (wrong dimension, non-finite values, `dt ≤ 0`, too many samples) gives just `[x0]`; use
/// [`simulate_plan_checked`] to see why.
pub fn simulate_plan(plan: &OpenLoopPlan, x0: &[f64], dt: f64) -> Vec<Vec<f64>> {
    simulate_plan_checked(plan, x0, dt).unwrap_or_else(|_| vec![x0.to_vec()])
}

/// [`simulate_plan`] with errors: [`SimError::Dimension`], [`SimError::InvalidParameter`] or
/// [`SimError::Diverged`].
pub fn simulate_plan_checked(plan: &OpenLoopPlan, x0: &[f64], dt: f64) -> Result<Vec<Vec<f64>>, SimError> {
    let n = plan.n;
    let flat = simulate_plan_flat(plan, x0, dt)?;
    Ok(flat.chunks_exact(n.max(1)).map(<[f64]>::to_vec).collect())
}

/// [`simulate_plan_checked`] into one flat row-major buffer: sample `k` is
/// `out[k * n .. (k + 1) * n]`. No allocation per step (the fast path for scenarios).
pub fn simulate_plan_flat(plan: &OpenLoopPlan, x0: &[f64], dt: f64) -> Result<Vec<f64>, SimError> {
    simulate_plan_samples(plan, x0, dt).map(|(x, _)| x)
}

/// [`simulate_plan_flat`] plus the inputs `(u1, u2)` in force from each sample time on (zero after
/// the end), flat: sample `k`'s inputs are `u[2k..2k + 2]`, as [`OpenLoopPlan::inputs`] gives them.
pub fn simulate_plan_samples(plan: &OpenLoopPlan, x0: &[f64], dt: f64) -> Result<(Vec<f64>, Vec<f64>), SimError> {
    if x0.len() != plan.n {
        return Err(SimError::Dimension(format!(
            "the start state has {} entries, the plan is for n = {}",
            x0.len(),
            plan.n
        )));
    }
    check_finite("x0", x0)?;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(SimError::invalid("dt", "a finite step > 0 s", dt));
    }
    let steps_f = (plan.duration / dt - 1e-9).ceil().max(0.0);
    if steps_f >= MAX_SIM_SAMPLES as f64 {
        return Err(SimError::invalid("dt", "a step giving at most 10^7 samples", dt));
    }
    let steps = steps_f as usize;
    let n = plan.n;
    let mut out = Vec::with_capacity((steps + 1) * n);
    let mut inputs = Vec::with_capacity(2 * (steps + 1));
    let mut x = x0.to_vec();
    let mut rk = Rk4::new(n);
    out.extend_from_slice(&x);
    // The stage in force: stages are consecutive in time, so a cursor replaces a search.
    let mut si = 0usize;
    let mut memo: (usize, f64, [f64; 2]) = (usize::MAX, f64::NAN, [0.0, 0.0]);
    let eps = 1e-9 * dt;
    for k in 0..steps {
        let (a, b) = (k as f64 * dt, (k + 1) as f64 * dt);
        // The inputs in force from `a` on: the first RK4 evaluation of this step, memoised.
        let u_a = if a < plan.duration {
            while si + 1 < plan.stages.len() && plan.stages[si + 1].start <= a + eps {
                si += 1;
            }
            let stage = &plan.stages[si];
            let u = stage.inputs(a - stage.start);
            memo = (si, a, u);
            u
        } else {
            [0.0, 0.0]
        };
        inputs.extend_from_slice(&u_a);
        // Split [a, b] at the stage boundaries inside it, so that no step straddles a jump.
        let mut p = a;
        while p < b - eps && p < plan.duration {
            while si + 1 < plan.stages.len() && plan.stages[si + 1].start <= p + eps {
                si += 1;
            }
            let stage = &plan.stages[si];
            let stage_end = if si + 1 < plan.stages.len() { plan.stages[si + 1].start } else { plan.duration };
            let q = if stage_end > p + eps && stage_end < b - eps { stage_end } else { b.min(plan.duration.max(p)) };
            if q <= p {
                break;
            }
            // RK4 asks for the inputs at t, t + h/2 (twice) and t + h, and the next step starts where
            // this one ended: remember the last evaluation (same stage, same time).
            let mut f = |t: f64, x: &[f64], dx: &mut [f64]| {
                let u = if memo.0 == si && memo.1 == t {
                    memo.2
                } else {
                    let u = stage.inputs(t - stage.start);
                    memo = (si, t, u);
                    u
                };
                chained_rhs(x, u[0], u[1], dx);
            };
            rk.step(&mut f, p, &mut x, q - p);
            p = q;
        }
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(SimError::Diverged { t: b, what: format!("x{}", i + 1) });
        }
        out.extend_from_slice(&x);
    }
    inputs.extend_from_slice(&plan.inputs(steps as f64 * dt));
    Ok((out, inputs))
}

/// The chained form (1.3.1): `ẋ1 = u1`, `ẋ2 = u2`, `ẋi = x(i-1) u1`.
fn chained_rhs(x: &[f64], u1: f64, u2: f64, dx: &mut [f64]) {
    dx[0] = u1;
    dx[1] = u2;
    for (d, prev) in dx[2..].iter_mut().zip(&x[1..]) {
        *d = prev * u1;
    }
}

/// The stages of one literal leg from `x0` to `xf` (times relative to the leg's start).
fn leg_stages(method: Method, x0: &[f64], xf: &[f64], p: &OpenLoopParams) -> Result<Vec<Stage>, SimError> {
    let n = x0.len();
    let dx1 = xf[0] - x0[0];
    let stages = match method {
        Method::Sinusoids => {
            let (alpha, omega) = (p.amplitude, p.omega);
            let period = std::f64::consts::TAU / omega;
            // Steps 1–2: constants.
            let first = Stage::poly(x0, dx1 / period, Poly::constant((xf[1] - x0[1]) / period), period);
            let mut cur = first.x_end.clone();
            let mut stages = vec![first];
            // Steps 3..n: Δxl = (2π/ω)(α/(2ω))^{l-2} β/(l-2)!.
            for q in 2..n {
                let k = q - 1; // l − 2
                let gain = period * (alpha / (2.0 * omega)).powi(k as i32) / factorial(k);
                let beta = (xf[q] - cur[q]) / gain;
                if !beta.is_finite() {
                    return Err(SimError::NoSolution(format!(
                        "sinusoid amplitude β for x{} is not finite (gain {gain:e}); increase the amplitude α or lower ω",
                        q + 1
                    )));
                }
                let s = Stage::sine(&cur, alpha, omega, beta, k);
                cur = s.x_end.clone();
                stages.push(s);
            }
            stages
        }
        Method::PiecewiseConstant => {
            check_x1_moves(method, x0[0], xf[0])?;
            let t = p.horizon;
            let a = dx1 / t;
            let m = n - 1;
            let delta = t / m as f64;
            // Row i (1-based state index 2..n), column k (interval 1..n-1).
            let mat = DMatrix::from_fn(m, m, |row, col| {
                let i = row + 2;
                let k = col + 1;
                let e = (i - 1) as i32;
                (((n - k) as f64).powi(e) - ((n - 1 - k) as f64).powi(e)) / factorial(i - 1)
            });
            let rhs = DVector::from_fn(m, |row, _| {
                let i = row + 2;
                (xf[i - 1] - free_response(x0, i, dx1)) / (a.powi(i as i32 - 2) * delta.powi(i as i32 - 1))
            });
            let u2 = solve(mat, rhs, "piecewise-constant u2 values")?;
            let mut cur = x0.to_vec();
            let mut stages = Vec::with_capacity(m);
            for v in u2 {
                let s = Stage::poly(&cur, a, Poly::constant(v), delta);
                cur = s.x_end.clone();
                stages.push(s);
            }
            stages
        }
        Method::Polynomial => {
            check_x1_moves(method, x0[0], xf[0])?;
            let sign = dx1.signum();
            let t = dx1.abs();
            let m = n - 1;
            let mat = DMatrix::from_fn(m, m, |row, j| {
                let i = row + 2;
                factorial(j) / factorial(i + j - 1)
            });
            let rhs = DVector::from_fn(m, |row, _| {
                let i = row + 2;
                (xf[i - 1] - free_response(x0, i, dx1)) / (sign.powi(i as i32 - 2) * t.powi(i as i32 - 1))
            });
            let d = solve(mat, rhs, "polynomial u2 coefficients")?;
            let c: Vec<f64> = d.iter().enumerate().map(|(j, dj)| dj / t.powi(j as i32)).collect();
            vec![Stage::poly(x0, sign, Poly::new(c), t)]
        }
    };
    if let Some(bad) = stages.iter().flat_map(|s| s.x_end.iter()).find(|v| !v.is_finite()) {
        return Err(SimError::NoSolution(format!("{method} plan is not finite ({bad})")));
    }
    Ok(stages)
}

/// `mi = Σ_{j=0}^{i-2} x(i-j)(0) Δx1^j / j!`: state `i` (1-based) at the end under `u2 = 0`.
fn free_response(x0: &[f64], i: usize, dx1: f64) -> f64 {
    (0..=i - 2).map(|j| x0[i - 1 - j] * dx1.powi(j as i32) / factorial(j)).sum()
}

/// [`SimError::Singular`] when the text's `u1` vanishes (`x1f = x10`).
fn check_x1_moves(method: Method, x10: f64, x1f: f64) -> Result<(), SimError> {
    if (x1f - x10).abs() <= X1_SINGULAR_TOL * (1.0 + x10.abs() + x1f.abs()) {
        let what = match method {
            Method::Polynomial => "polynomial inputs need T = |x1f − x10| > 0 (u1 = sign(x1f − x10))",
            _ => "piecewise-constant inputs need u1 = (x1f − x10)/T ≠ 0",
        };
        return Err(SimError::Singular {
            what: format!(
                "{what}; x1f = x10 makes the system for u2 singular — use plan_auto or plan_via with a via point"
            ),
            at: format!("x10 = {x10}, x1f = {x1f}"),
        });
    }
    Ok(())
}

/// Solves `a z = b` by LU; [`SimError::NoSolution`] when singular or not finite.
fn solve(a: DMatrix<f64>, b: DVector<f64>, what: &str) -> Result<Vec<f64>, SimError> {
    let z = a
        .lu()
        .solve(&b)
        .ok_or_else(|| SimError::NoSolution(format!("the linear system for the {what} is singular")))?;
    if z.iter().any(|v| !v.is_finite()) {
        return Err(SimError::NoSolution(format!("the {what} are not finite")));
    }
    Ok(z.iter().copied().collect())
}

/// Validates a start/goal pair: `n ≥ 3`, equal lengths, finite entries.
fn check_pair(x0: &[f64], xf: &[f64]) -> Result<(), SimError> {
    if x0.len() < 3 {
        return Err(SimError::invalid("x0", "a chained state of dimension n >= 3", format!("dimension {}", x0.len())));
    }
    if xf.len() != x0.len() {
        return Err(SimError::Dimension(format!("start has {} entries but goal has {}", x0.len(), xf.len())));
    }
    check_finite("x0", x0)?;
    check_finite("xf", xf)
}

/// [`SimError::InvalidParameter`] naming the first non-finite entry.
fn check_finite(name: &str, x: &[f64]) -> Result<(), SimError> {
    match x.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(SimError::invalid(&format!("{name}[{i}]"), "a finite number", x[i])),
        None => Ok(()),
    }
}

/// Prefixes an error with the leg it came from.
fn on_leg(e: SimError, leg: usize) -> SimError {
    match e {
        SimError::Singular { what, at } => SimError::Singular { what: format!("leg {leg}: {what}"), at },
        SimError::NoSolution(s) => SimError::NoSolution(format!("leg {leg}: {s}")),
        other => other,
    }
}

/// Cosine coefficients `c[j]` (of `cos js`) of `cos(ks)(1 − cos s)^r`.
fn sine_series(k: usize, r: usize) -> Vec<f64> {
    let mut a = vec![1.0];
    for _ in 0..r {
        let cos_a = times_cos(&a, 1);
        a = (0..cos_a.len()).map(|j| a.get(j).copied().unwrap_or(0.0) - cos_a[j]).collect();
    }
    times_cos(&a, k)
}

/// The cosine series `a` multiplied by `cos(ks)`, `k ≥ 1`.
fn times_cos(a: &[f64], k: usize) -> Vec<f64> {
    let mut c = vec![0.0; a.len() + k];
    for (j, &aj) in a.iter().enumerate() {
        if j == 0 {
            c[k] += aj;
        } else {
            c[j.abs_diff(k)] += 0.5 * aj;
            c[j + k] += 0.5 * aj;
        }
    }
    c
}

/// `∫_0^s Σ c[j] cos(jσ) dσ = c[0] s + Σ_{j≥1} c[j] sin(js)/j`.
fn cosine_series_integral(c: &[f64], s: f64) -> f64 {
    c.iter().enumerate().map(|(j, &cj)| if j == 0 { cj * s } else { cj * (j as f64 * s).sin() / j as f64 }).sum()
}

/// `k!` as a float.
fn factorial(k: usize) -> f64 {
    (1..=k).map(|i| i as f64).product()
}

/// The binomial coefficient `C(p, r)` as a float.
fn binomial(p: usize, r: usize) -> f64 {
    factorial(p) / (factorial(r) * factorial(p - r))
}

/// `(−1)^m`.
fn sign_pow(m: usize) -> f64 {
    if m % 2 == 0 {
        1.0
    } else {
        -1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Seeded linear congruential generator (Knuth's MMIX constants): uniform in `[lo, hi)`.
    struct Lcg(u64);
    impl Lcg {
        fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
            self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
        }
    }

    fn err(a: &[f64], b: &[f64]) -> f64 {
        a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
    }

    /// Random start/goal with |x1f − x10| ≥ 0.5.
    fn random_pair(rng: &mut Lcg, n: usize) -> (Vec<f64>, Vec<f64>) {
        let x0: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let mut xf: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
        let d = rng.uniform(0.5, 1.5);
        xf[0] = x0[0] + if rng.uniform(0.0, 1.0) < 0.5 { -d } else { d };
        (x0, xf)
    }

    #[test]
    fn every_method_reaches_random_goals_for_n_3_to_6() {
        let p = OpenLoopParams::default();
        let mut rng = Lcg(20090101);
        for n in 3..=6 {
            for trial in 0..3 {
                let (x0, xf) = random_pair(&mut rng, n);
                for method in Method::ALL {
                    let pl = plan(method, &x0, &xf, &p).unwrap();
                    assert_eq!(pl.n(), n);
                    let e_exact = err(&pl.final_state(), &xf);
                    assert!(e_exact <= 1e-8, "{method} n={n} trial {trial}: exact error {e_exact:e}");
                    let e_state = err(&pl.state(pl.duration()), &xf);
                    assert!(e_state <= 1e-8, "{method} n={n}: state(T) error {e_state:e}");
                    let traj = simulate_plan(&pl, &x0, 1e-3);
                    let e_sim = err(traj.last().unwrap(), &xf);
                    assert!(e_sim <= 1e-6, "{method} n={n} trial {trial}: RK4 error {e_sim:e}");
                    assert!(pl.peak().is_finite() && pl.peak() >= xf.iter().fold(0.0, |a, v| v.abs().max(a)));
                }
            }
        }
    }

    #[test]
    fn exact_state_matches_rk4_inside_every_stage() {
        // The closed-form trajectory (not only its end point) agrees with the integration.
        let p = OpenLoopParams { omega: 1.3, amplitude: 0.8, horizon: 3.0, via_distance: 4.0 };
        let mut rng = Lcg(7);
        let (x0, xf) = random_pair(&mut rng, 5);
        for method in Method::ALL {
            let pl = plan(method, &x0, &xf, &p).unwrap();
            let dt = 1e-3;
            let traj = simulate_plan(&pl, &x0, dt);
            for (k, x) in traj.iter().enumerate().step_by(97) {
                let e = err(x, &pl.state(k as f64 * dt));
                assert!(e <= 1e-7, "{method} at t = {}: {e:e}", k as f64 * dt);
            }
        }
    }

    #[test]
    fn simulation_splits_steps_at_switches_that_are_not_multiples_of_dt() {
        let p = OpenLoopParams::default();
        let mut rng = Lcg(99);
        let (x0, xf) = random_pair(&mut rng, 4);
        let pl = plan(Method::PiecewiseConstant, &x0, &xf, &p).unwrap();
        // Switches at 5/3, 10/3 s; dt = 0.0123 straddles both. Piecewise states are cubics in
        // t for n = 4, which RK4 integrates exactly on each sub-step.
        let traj = simulate_plan(&pl, &x0, 0.0123);
        let e = err(traj.last().unwrap(), &xf);
        assert!(e <= 1e-12, "error {e:e}");
        assert_eq!(traj.len(), (pl.duration() / 0.0123).ceil() as usize + 1);
    }

    #[test]
    fn sinusoid_stage_moves_only_its_state_and_the_ones_above() {
        // Closed form Δxl = (2π/ω)(α/(2ω))^{l-2} β/(l-2)!; the text's formula lacks the factor 2π/ω.
        let (alpha, omega, beta) = (0.7, 1.7, 0.9);
        let x0 = [0.3, -0.2, 0.5, 0.1, -0.4, 0.2];
        for k in 1..=4 {
            let s = Stage::sine(&x0, alpha, omega, beta, k);
            let period = std::f64::consts::TAU / omega;
            let traj = {
                let pl = OpenLoopPlan::assemble(Method::Sinusoids, &x0, vec![vec![s.clone()]]);
                simulate_plan(&pl, &x0, period / 20000.0)
            };
            let end = traj.last().unwrap();
            assert!(err(end, &s.x_end) < 1e-9, "k = {k}: closed form vs RK4 {:e}", err(end, &s.x_end));
            let l = k + 2; // 1-based state that the stage steers
            for (i, (a, b)) in end.iter().zip(&x0).take(l - 1).enumerate() {
                assert!((a - b).abs() < 1e-9, "k = {k}: x{} moved", i + 1);
            }
            let ours = period * (alpha / (2.0 * omega)).powi(k as i32) * beta / factorial(k);
            assert!((end[l - 1] - x0[l - 1] - ours).abs() < 1e-9, "k = {k}");
            let text = alpha.powi(k as i32) * beta / (factorial(k) * (2.0 * omega).powi(k as i32));
            assert!(((end[l - 1] - x0[l - 1]) / text - period).abs() < 1e-6);
        }
    }

    #[test]
    fn parallel_parking_reaches_the_goal_with_every_method() {
        let length = 2.5;
        let x0 = vec![0.0; 4];
        let xf = vec![0.0, 0.0, 0.0, length];
        let p = OpenLoopParams::default();
        for method in Method::ALL {
            let pl = plan_auto(method, &x0, &xf, &p).unwrap();
            let e = err(&pl.final_state(), &xf);
            assert!(e <= 1e-8, "{method}: exact error {e:e}");
            let traj = simulate_plan(&pl, &x0, 1e-3);
            let e_sim = err(traj.last().unwrap(), &xf);
            assert!(e_sim <= 1e-6, "{method}: RK4 error {e_sim:e}");
            // Moderate motion: the heading tangent z3 and the steering state z2 stay bounded.
            let m = pl.max_abs();
            assert!(m[3] <= length + 1e-9 || method == Method::Sinusoids, "{method}: {m:?}");
            assert!(m[1] < 2.0 && m[2] < 2.0, "{method}: max |x| {m:?}");
            let legs = if method == Method::Sinusoids { 1 } else { 2 };
            assert_eq!(pl.legs(), legs, "{method}");
        }
    }

    #[test]
    fn literal_methods_are_singular_when_x1_does_not_move() {
        let x0 = vec![0.0; 4];
        let xf = vec![0.0, 0.0, 0.0, 2.5];
        let p = OpenLoopParams::default();
        for method in [Method::PiecewiseConstant, Method::Polynomial] {
            match plan(method, &x0, &xf, &p) {
                Err(SimError::Singular { what, .. }) => {
                    assert!(what.contains("x1f = x10"), "{what}")
                }
                other => panic!("{method}: expected Singular, got {other:?}"),
            }
            // The same goal as the second leg of a via plan names the leg.
            let pts = [x0.clone(), vec![1.0, 0.0, 0.0, 0.0], vec![1.0, 0.0, 0.0, 2.5]];
            match plan_via(method, &pts, &p) {
                Err(SimError::Singular { what, .. }) => {
                    assert!(what.starts_with("leg 1"), "{what}")
                }
                other => panic!("{method}: expected Singular, got {other:?}"),
            }
        }
        // Sinusoids need no motion of x1: the literal method handles parking in one leg.
        let pl = plan(Method::Sinusoids, &x0, &xf, &p).unwrap();
        assert!(err(&pl.final_state(), &xf) <= 1e-10);
    }

    #[test]
    fn polynomial_inputs_are_continuous_on_each_leg() {
        let p = OpenLoopParams::default();
        let pl = plan_auto(Method::Polynomial, &[0.0; 4], &[0.0, 0.0, 0.0, 2.5], &p).unwrap();
        assert_eq!(pl.legs(), 2);
        let switch = pl.switch_times();
        assert_eq!(switch.len(), 1);
        let h = 1e-6;
        let mut t = 0.0;
        let mut worst: f64 = 0.0;
        while t + h <= pl.duration() {
            let crosses = switch.iter().any(|&s| t < s && t + h >= s);
            if !crosses {
                let (a, b) = (pl.inputs(t), pl.inputs(t + h));
                worst = worst.max((a[0] - b[0]).abs()).max((a[1] - b[1]).abs());
            }
            t += 1e-3;
        }
        assert!(worst < 1e-4, "largest jump {worst:e} within a leg");
        // u1 = ±1 on the two legs: out, then back.
        assert_eq!(pl.inputs(0.1)[0], 1.0);
        assert_eq!(pl.inputs(pl.duration() - 0.1)[0], -1.0);
        // A direct polynomial leg is one stage: no switch at all.
        let one = plan(Method::Polynomial, &[0.0; 5], &[1.0, 0.2, 0.1, -0.3, 0.4], &p).unwrap();
        assert!(one.switch_times().is_empty());
    }

    #[test]
    fn piecewise_plan_has_n_minus_one_equal_intervals_and_constant_u1() {
        let p = OpenLoopParams { horizon: 6.0, ..OpenLoopParams::default() };
        let pl = plan(Method::PiecewiseConstant, &[0.0; 5], &[2.0, 0.1, 0.2, 0.3, 0.4], &p).unwrap();
        assert_eq!(pl.stage_count(), 4);
        assert!((pl.duration() - 6.0).abs() < 1e-12);
        for (k, s) in pl.switch_times().iter().enumerate() {
            assert!((s - 1.5 * (k + 1) as f64).abs() < 1e-12);
        }
        for t in [0.1, 2.0, 4.0, 5.9] {
            assert!((pl.inputs(t)[0] - 2.0 / 6.0).abs() < 1e-15);
        }
    }

    #[test]
    fn plan_auto_keeps_one_leg_when_x1_moves_enough() {
        let p = OpenLoopParams::default();
        let pl = plan_auto(Method::Polynomial, &[0.0; 4], &[6.0, 0.0, 0.1, 0.5], &p).unwrap();
        assert_eq!(pl.legs(), 1);
        // Tiny but nonzero x1 motion: the direct leg exists but is huge; the via plan wins.
        let direct = plan(Method::Polynomial, &[0.0; 4], &[1e-3, 0.0, 0.0, 2.5], &p).unwrap();
        let auto = plan_auto(Method::Polynomial, &[0.0; 4], &[1e-3, 0.0, 0.0, 2.5], &p).unwrap();
        assert_eq!(auto.legs(), 2);
        assert!(auto.peak() < direct.peak());
        assert!(err(&auto.final_state(), &[1e-3, 0.0, 0.0, 2.5]) <= 1e-8);
    }

    #[test]
    fn via_point_goes_out_in_the_direction_of_travel_with_half_the_change() {
        assert_eq!(via_point(&[1.0, 0.0, 0.0, 0.0], &[1.0, 0.0, 0.2, 2.0], 3.0), vec![4.0, 0.0, 0.1, 1.0]);
        assert_eq!(via_point(&[1.0, 0.0, 0.0], &[0.5, 1.0, 0.0], 3.0), vec![-2.0, 0.5, 0.0]);
    }

    #[test]
    fn inputs_are_zero_outside_the_plan() {
        let p = OpenLoopParams::default();
        let pl = plan(Method::Sinusoids, &[0.0; 3], &[1.0, 0.5, 0.5], &p).unwrap();
        assert_eq!(pl.inputs(-0.1), [0.0, 0.0]);
        assert_eq!(pl.inputs(pl.duration() + 1e-9), [0.0, 0.0]);
        assert_eq!(pl.inputs(f64::NAN), [0.0, 0.0]);
        assert!((pl.duration() - 2.0 * std::f64::consts::TAU).abs() < 1e-12);
        assert_eq!(pl.state(-1.0), vec![0.0; 3]);
        assert!(err(&pl.state(1e9), &[1.0, 0.5, 0.5]) < 1e-12);
    }

    #[test]
    fn bad_input_gives_clear_errors_not_panics() {
        let p = OpenLoopParams::default();
        let bad = |r: Result<OpenLoopPlan, SimError>| r.map(|_| ()).unwrap_err();
        for method in Method::ALL {
            assert!(
                matches!(bad(plan(method, &[0.0; 2], &[1.0; 2], &p)), SimError::InvalidParameter { name, .. } if name == "x0")
            );
            assert!(matches!(bad(plan(method, &[0.0; 3], &[1.0; 4], &p)), SimError::Dimension(_)));
            assert!(
                matches!(bad(plan(method, &[0.0, f64::NAN, 0.0], &[1.0; 3], &p)), SimError::InvalidParameter { name, .. } if name == "x0[1]")
            );
            assert!(
                matches!(bad(plan(method, &[0.0; 3], &[1.0, f64::INFINITY, 0.0], &p)), SimError::InvalidParameter { name, .. } if name == "xf[1]")
            );
            for (q, field) in [
                (OpenLoopParams { omega: 0.0, ..p }, "omega"),
                (OpenLoopParams { omega: f64::NAN, ..p }, "omega"),
                (OpenLoopParams { horizon: -1.0, ..p }, "horizon"),
                (OpenLoopParams { amplitude: 0.0, ..p }, "amplitude"),
                (OpenLoopParams { via_distance: 0.0, ..p }, "via_distance"),
            ] {
                match bad(plan_auto(method, &[0.0; 3], &[1.0; 3], &q)) {
                    SimError::InvalidParameter { name, .. } => assert_eq!(name, field),
                    other => panic!("{other:?}"),
                }
            }
            assert!(matches!(bad(plan_via(method, &[vec![0.0; 3]], &p)), SimError::InvalidParameter { .. }));
        }
        let pl = plan(Method::Polynomial, &[0.0; 3], &[1.0; 3], &p).unwrap();
        assert_eq!(simulate_plan(&pl, &[0.0; 3], 0.0), vec![vec![0.0; 3]]);
        assert_eq!(simulate_plan(&pl, &[0.0; 3], f64::NAN), vec![vec![0.0; 3]]);
        assert!(matches!(simulate_plan_checked(&pl, &[0.0; 4], 0.1), Err(SimError::Dimension(_))));
        assert!(simulate_plan_checked(&pl, &[0.0; 3], 1e-12).is_err());
    }

    #[test]
    fn method_names_round_trip() {
        for m in Method::ALL {
            assert_eq!(m.as_str().parse::<Method>().unwrap(), m);
            assert_eq!(m.to_string(), m.as_str());
        }
        assert!(matches!("spline".parse::<Method>(), Err(SimError::InvalidParameter { .. })));
    }

    #[test]
    fn params_ranges_accept_defaults_and_reject_nonpositive_values() {
        let mut d = OpenLoopParams::default();
        assert!(check_ranges(&mut d).is_empty());
        let mut bad = OpenLoopParams { omega: -1.0, horizon: 0.0, ..d };
        let v = check_ranges(&mut bad);
        assert_eq!(v.iter().map(|x| x.0.as_str()).collect::<Vec<_>>(), ["omega", "horizon"]);
    }
}
