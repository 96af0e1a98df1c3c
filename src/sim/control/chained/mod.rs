//! Feedback stabilisers of chained systems (chapters 3–5) and the driver that simulates them.
//!
//! Every law here is a [`ChainedLaw`]: it computes (u1, u2) from the time, the plant state in
//! its *native* coordinates ([`Coords`]) and its own internal states (memory integrals, a
//! dynamic u1, ...). [`simulate_law`] integrates the plant in those coordinates with fixed-step
//! RK4, splitting steps at the law's breakpoints (switching instants), and records the state
//! mapped to the ordering (4.1.1) of chapters 4–5, so that laws written for different orderings
//! are compared on one physical system.
//!
//! The saturated controller of chapter 5 has its own driver ([`saturated`]) because its switching
//! instants t1, t2 depend on the state and are located exactly.

pub mod aperiodic;
pub mod measured;
pub mod metrics;
pub mod periodic;
pub mod pomet;
pub mod sampled;
pub mod saturated;
pub mod sigma;
pub mod smooth;
pub mod static_lqr;

use crate::sim::model::{chained, power};
use crate::sim::SimError;

/// sin t and cos t of the last time asked for. RK4 evaluates a law twice at each half step and
/// once more at the step's end (where the next step starts), so the time-periodic laws reuse
/// about half of their trigonometry. The other half advances by the same increment δ (RK4's
/// half step) each time: sin/cos(t + δ) then come from the angle-addition formulas with sin δ,
/// cos δ kept, two multiply-adds each instead of a `sin_cos` (~30 ns); re-anchored with an exact
/// `sin_cos` every [`TrigCache::REANCHOR`] uses, so the rotation drifts by at most ~64 ulp
/// (≤ 1e-13 over a 30 s run at dt = 1 ms, tested), far below the RK4 error of any step the
/// scenes accept.
#[derive(Debug, Clone, Default)]
pub struct TrigCache(std::cell::Cell<TrigState>);

/// What [`TrigCache`] keeps: the last (t, sin t, cos t) and the last increment with its sine,
/// cosine and number of uses since an exact evaluation.
#[derive(Debug, Clone, Copy)]
pub struct TrigState {
    t: f64,
    s: f64,
    c: f64,
    d: f64,
    sd: f64,
    cd: f64,
    uses: u32,
}

impl Default for TrigState {
    fn default() -> Self {
        TrigState { t: f64::NAN, s: 0.0, c: 1.0, d: f64::NAN, sd: 0.0, cd: 1.0, uses: 0 }
    }
}

impl TrigCache {
    /// Rotations between two exact evaluations.
    pub const REANCHOR: u32 = 64;

    /// (sin t, cos t).
    #[inline]
    pub fn sin_cos(&self, t: f64) -> (f64, f64) {
        let mut st = self.0.get();
        if st.t == t {
            return (st.s, st.c);
        }
        let d = t - st.t;
        // d is exact (Sterbenz). The half steps of RK4 on the grid t_k = k dt differ from the kept
        // δ by rounding (a few ulp of t): sin/cos(δ + e) to first order in e = d − δ, whose e²/2
        // error is ~1e-25 at |e| ≤ 1e-6 |δ|.
        let e = d - st.d;
        if st.uses < Self::REANCHOR && e.abs() <= 1e-6 * d.abs() {
            let (sd, cd) = (st.sd + st.cd * e, st.cd - st.sd * e);
            // sin(t0 + d) = s cos d + c sin d, cos(t0 + d) = c cos d − s sin d.
            let (s, c) = (st.s * cd + st.c * sd, st.c * cd - st.s * sd);
            st = TrigState { t, s, c, uses: st.uses + 1, ..st };
        } else {
            let (s, c) = t.sin_cos();
            let (sd, cd) = if d.is_finite() { d.sin_cos() } else { (0.0, 1.0) };
            st = TrigState { t, s, c, d, sd, cd, uses: 0 };
        }
        self.0.set(st);
        (st.s, st.c)
    }
}

impl PartialEq for TrigCache {
    /// A cache carries no state of the law: all caches are equal.
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// e^{rate·t} at the times RK4 asks for, carried by multiplication: RK4 evaluates a law at
/// t, t + h/2 (twice) and t + h, so successive distinct times mostly differ by the same
/// increment δ, and e^{rate(t + δ)} = e^{rate·t} e^{rate·δ} costs a multiplication instead of an
/// `exp` (~20 ns). An increment that differs from the kept δ by rounding (|ε| ≤ 1e-6 |δ|, a few
/// ulp of t on the grid t_k = k dt) is corrected to first order, e^{rate(δ + ε)} =
/// e^{rate·δ}(1 + rate·ε), whose error (rate·ε)²/2 is ~1e-25; any other increment, and every
/// [`ExpCache::REANCHOR`]-th use, takes the exact `exp`, so the product drifts by at most ~64 ulp
/// (tested against `exp`). The plain path is `(rate * t).exp()`.
#[derive(Debug, Clone)]
pub struct ExpCache {
    rate: f64,
    /// (t, e^{rate t}) of the last call.
    last: std::cell::Cell<(f64, f64)>,
    /// (δ, e^{rate δ}, uses since the last exact evaluation).
    step: std::cell::Cell<(f64, f64, u32)>,
}

impl ExpCache {
    /// Carried multiplications between two exact evaluations.
    pub const REANCHOR: u32 = 64;

    /// A cache for e^{rate·t}, empty.
    pub fn new(rate: f64) -> Self {
        ExpCache { rate, last: std::cell::Cell::new((f64::NAN, 0.0)), step: std::cell::Cell::new((f64::NAN, 0.0, 0)) }
    }

    /// e^{rate·t}.
    #[inline]
    pub fn exp(&self, t: f64) -> f64 {
        let (ct, ce) = self.last.get();
        if ct == t {
            return ce;
        }
        let (sd, sf, uses) = self.step.get();
        // d is exact (Sterbenz) on RK4's grid.
        let d = t - ct;
        let eps = d - sd;
        let e = if uses < Self::REANCHOR && eps.abs() <= 1e-6 * d.abs() && ct.is_finite() {
            self.step.set((sd, sf, uses + 1));
            ce * (sf * (1.0 + self.rate * eps))
        } else {
            if d.is_finite() && d > 0.0 {
                self.step.set((d, (self.rate * d).exp(), 0));
            }
            (self.rate * t).exp()
        };
        self.last.set((t, e));
        e
    }
}

impl PartialEq for ExpCache {
    /// Caches of the same rate are equal whatever they hold (a cache is no state of the law).
    fn eq(&self, other: &Self) -> bool {
        self.rate == other.rate
    }
}

/// The coordinates a law is written in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Coords {
    /// The reordered chained form (4.1.1): x1' = u1, x_i' = x_{i+1} u1, x_n' = u2.
    Reordered,
    /// The chained form (1.3.1): x1' = u1, x2' = u2, x_i' = x_{i−1} u1.
    Chained,
    /// The power form (1.3.2).
    Power,
}

impl Coords {
    /// Native state from a state in the ordering (4.1.1).
    pub fn from_reordered(self, x: &[f64]) -> Vec<f64> {
        match self {
            Coords::Reordered => x.to_vec(),
            Coords::Chained => chained::chained_from_reordered(x),
            Coords::Power => power::power_from_chained(&chained::chained_from_reordered(x)),
        }
    }

    /// The state in the ordering (4.1.1) from a native state.
    pub fn to_reordered(self, x: &[f64]) -> Vec<f64> {
        match self {
            Coords::Reordered => x.to_vec(),
            Coords::Chained => chained::reordered_from_chained(x),
            Coords::Power => chained::reordered_from_chained(&power::chained_from_power(x)),
        }
    }

    /// The plant's right-hand side in these coordinates.
    #[inline]
    pub fn rhs(self, x: &[f64], u1: f64, u2: f64, dx: &mut [f64]) {
        match self {
            Coords::Reordered => chained::rhs_reordered(x, u1, u2, dx),
            Coords::Chained => chained::rhs(x, u1, u2, dx),
            Coords::Power => power::rhs(x, u1, u2, dx),
        }
    }
}

/// A feedback (or time-varying, or partly open-loop) law for a chained system of order n.
pub trait ChainedLaw {
    /// Short identifier used in scene files, JSON and signal names (`"smooth"`, `"pomet"`, ...).
    fn id(&self) -> &'static str;
    /// Human label for legends and tables, with its equation number.
    fn label(&self) -> String;
    /// The coordinates the law reads the state in.
    fn coords(&self) -> Coords;
    /// True when u depends only on the current state, time and the law's own memory of the
    /// state's past — not on tuning tied to the initial condition or an a-priori switching time.
    fn pure_feedback(&self) -> bool;
    /// How many internal states the law integrates alongside the plant.
    fn internal_states(&self) -> usize {
        0
    }
    /// Names of the internal states (one per [`ChainedLaw::internal_states`]), for the run.
    fn internal_names(&self) -> Vec<String> {
        Vec::new()
    }
    /// Prepares the law for a run from native initial state `x0` over `[0, horizon]` (tables,
    /// gains) and writes the internal states' initial values into `internal0`.
    fn start(&mut self, x0: &[f64], horizon: f64, internal0: &mut [f64]) -> Result<(), SimError>;
    /// The inputs (u1, u2) at time `t`, and the internal states' derivatives into `dinternal`.
    ///
    /// `t_seg` is the start of the step segment being integrated (equal to `t` when a sample is
    /// recorded). A law that switches at a breakpoint picks its branch from `t_seg`, so that
    /// every RK4 stage of a segment uses one branch: the segment that ends at a breakpoint uses
    /// the branch before it, the sample recorded at the breakpoint the branch after it.
    fn control(&self, t: f64, t_seg: f64, x: &[f64], internal: &[f64], dinternal: &mut [f64]) -> [f64; 2];
    /// Called after every accepted step (for memories that are not integrals, e.g. running min).
    fn after_step(&mut self, _t: f64, _x: &[f64], _internal: &[f64]) {}
    /// Instants where the law switches discontinuously; the driver ends a step exactly there.
    fn breakpoints(&self) -> Vec<f64> {
        Vec::new()
    }
}

/// Vectors of one dimension, one per sample, stored flat (one allocation for a whole run).
/// `states[k]` is sample k as a slice.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct States {
    dim: usize,
    data: Vec<f64>,
    count: usize,
}

impl States {
    /// Empty, for vectors of dimension `dim`, with room for `samples`.
    pub fn with_capacity(dim: usize, samples: usize) -> Self {
        States { dim, data: Vec::with_capacity(dim * samples), count: 0 }
    }

    /// From one `Vec` per sample (all of the same length).
    pub fn from_rows(rows: &[Vec<f64>]) -> Self {
        let dim = rows.first().map_or(0, Vec::len);
        let mut s = States::with_capacity(dim, rows.len());
        for r in rows {
            s.push(r);
        }
        s
    }

    /// Appends one sample (`x.len()` must be the dimension).
    pub fn push(&mut self, x: &[f64]) {
        debug_assert_eq!(x.len(), self.dim);
        self.data.extend_from_slice(x);
        self.count += 1;
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.count
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// The dimension of each sample.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// The samples in order.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = &[f64]> + DoubleEndedIterator + '_ {
        (0..self.count).map(move |k| &self.data[k * self.dim..(k + 1) * self.dim])
    }

    /// All samples, one after the other (`dim` values each).
    pub fn as_flat(&self) -> &[f64] {
        &self.data
    }

    /// The first sample.
    pub fn first(&self) -> Option<&[f64]> {
        (self.count > 0).then(|| &self[0])
    }

    /// The last sample.
    pub fn last(&self) -> Option<&[f64]> {
        (self.count > 0).then(|| &self[self.count - 1])
    }
}

impl std::ops::Index<usize> for States {
    type Output = [f64];
    fn index(&self, k: usize) -> &[f64] {
        assert!(k < self.count, "sample {k} of {}", self.count);
        &self.data[k * self.dim..(k + 1) * self.dim]
    }
}

/// A simulated law: samples on the common grid `t = k dt`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LawRun {
    /// Sample times.
    pub t: Vec<f64>,
    /// State in the ordering (4.1.1), length n per sample.
    pub x: States,
    /// Inputs per sample.
    pub u1: Vec<f64>,
    /// Inputs per sample.
    pub u2: Vec<f64>,
    /// Internal states per sample (dimension 0 when the law has none).
    pub internal: States,
}

impl LawRun {
    /// ‖x(t_k)‖ per sample.
    pub fn norms(&self) -> Vec<f64> {
        self.x.iter().map(|x| x.iter().map(|v| v * v).sum::<f64>().sqrt()).collect()
    }
}

/// Simulates `law` on the chained plant of order `x0_native.len()` from native initial state
/// `x0_native` over `[0, duration]` with step `dt` (RK4), plant and internal states together.
/// A step that contains one of the law's breakpoints is split there. The inputs recorded at
/// sample k are those the law gives at t_k (after a breakpoint at t_k, the new branch).
///
/// Errors: a non-finite state or input ([`SimError::Diverged`]) at the first time it appears.
pub fn simulate_law<L: ChainedLaw + ?Sized>(
    law: &mut L,
    x0_native: &[f64],
    dt: f64,
    duration: f64,
) -> Result<LawRun, SimError> {
    simulate_law_observed(law, x0_native, dt, duration, |_, _| {})
}

/// [`simulate_law`], calling `observe(law, run so far)` after each sample is recorded (the first
/// right after the law's `start`): e.g. to hand the samples to another thread in pieces.
pub fn simulate_law_observed<L: ChainedLaw + ?Sized, F: FnMut(&L, &LawRun)>(
    law: &mut L,
    x0_native: &[f64],
    dt: f64,
    duration: f64,
    observe: F,
) -> Result<LawRun, SimError> {
    // The plant and the law's internal states on the stack, of a size known to the compiler:
    // RK4's loops over them unroll (the arithmetic is the same for every size).
    match x0_native.len() + law.internal_states() {
        3 => drive::<L, F, [f64; 3]>(law, x0_native, dt, duration, observe),
        4 => drive::<L, F, [f64; 4]>(law, x0_native, dt, duration, observe),
        5 => drive::<L, F, [f64; 5]>(law, x0_native, dt, duration, observe),
        6 => drive::<L, F, [f64; 6]>(law, x0_native, dt, duration, observe),
        7 => drive::<L, F, [f64; 7]>(law, x0_native, dt, duration, observe),
        8 => drive::<L, F, [f64; 8]>(law, x0_native, dt, duration, observe),
        9 => drive::<L, F, [f64; 9]>(law, x0_native, dt, duration, observe),
        10 => drive::<L, F, [f64; 10]>(law, x0_native, dt, duration, observe),
        _ => drive::<L, F, Vec<f64>>(law, x0_native, dt, duration, observe),
    }
}

/// The integrator's state vectors: fixed-size arrays (their loops unroll) or, for sizes outside
/// the dispatched range, a `Vec`.
trait StateBuf: AsRef<[f64]> + AsMut<[f64]> {
    /// Zeros, `len` of them (an array's own length).
    fn zeros(len: usize) -> Self;
}

impl<const S: usize> StateBuf for [f64; S] {
    fn zeros(len: usize) -> Self {
        debug_assert_eq!(len, S);
        [0.0; S]
    }
}

impl StateBuf for Vec<f64> {
    fn zeros(len: usize) -> Self {
        vec![0.0; len]
    }
}

/// [`simulate_law_observed`] on state vectors of type `B`.
fn drive<L: ChainedLaw + ?Sized, F: FnMut(&L, &LawRun), B: StateBuf>(
    law: &mut L,
    x0_native: &[f64],
    dt: f64,
    duration: f64,
    mut observe: F,
) -> Result<LawRun, SimError> {
    let n = x0_native.len();
    let m = law.internal_states();
    let mut internal0 = vec![0.0; m];
    law.start(x0_native, duration, &mut internal0)?;
    let coords = law.coords();
    let steps = ((duration / dt).round() as usize).max(1);
    let mut breaks = law.breakpoints();
    breaks.retain(|b| b.is_finite() && *b > 0.0 && *b < duration);
    breaks.sort_by(f64::total_cmp);

    let mut s = B::zeros(n + m);
    s.as_mut()[..n].copy_from_slice(x0_native);
    s.as_mut()[n..].copy_from_slice(&internal0);
    let mut rk = Fsal { k2: B::zeros(n + m), k3: B::zeros(n + m), k4: B::zeros(n + m), tmp: B::zeros(n + m) };
    let mut out = LawRun {
        t: Vec::with_capacity(steps + 1),
        x: States::with_capacity(n, steps + 1),
        u1: Vec::with_capacity(steps + 1),
        u2: Vec::with_capacity(steps + 1),
        internal: States::with_capacity(m, steps + 1),
    };
    let mut reordered = vec![0.0; n];
    let mut chained_buf = vec![0.0; n];
    // The derivative at the current sample doubles as the next step's first RK4 stage (the law
    // is evaluated there once, for the recorded inputs and for the step).
    let mut k1 = B::zeros(n + m);
    let mut record = |law: &L, t: f64, s: &[f64], k1: &mut [f64], out: &mut LawRun| -> Result<(), SimError> {
        let u = eval(law, coords, n, t, t, s, k1);
        if let Some(i) = s.iter().position(|v| !v.is_finite()) {
            return Err(SimError::Diverged { t, what: format!("{} state {}", law.id(), i + 1) });
        }
        if !u[0].is_finite() || !u[1].is_finite() {
            return Err(SimError::Diverged { t, what: format!("{} input", law.id()) });
        }
        out.t.push(t);
        match coords {
            Coords::Reordered => out.x.push(&s[..n]),
            // (4.1.1) x_1 = (1.3.1) x_1, x_i = (1.3.1) x_{n+2−i}: a permutation, no allocation.
            Coords::Chained => {
                reordered[0] = s[0];
                for i in 1..n {
                    reordered[i] = s[n - i];
                }
                out.x.push(&reordered);
            }
            Coords::Power => {
                power::chained_from_power_into(&s[..n], &mut chained_buf);
                reordered[0] = chained_buf[0];
                for i in 1..n {
                    reordered[i] = chained_buf[n - i];
                }
                out.x.push(&reordered);
            }
        }
        out.u1.push(u[0]);
        out.u2.push(u[1]);
        out.internal.push(&s[n..]);
        Ok(())
    };
    record(&*law, 0.0, s.as_ref(), k1.as_mut(), &mut out)?;
    observe(&*law, &out);
    let mut next_break = 0;
    for k in 0..steps {
        let t0 = k as f64 * dt;
        let t1 = (k + 1) as f64 * dt;
        let mut t = t0;
        while next_break < breaks.len() && breaks[next_break] <= t0 + 1e-12 * dt.max(1.0) {
            next_break += 1;
        }
        while next_break < breaks.len() && breaks[next_break] < t1 - 1e-12 {
            let b = breaks[next_break];
            rk.step(&*law, coords, n, t, &mut s, b - t, &k1);
            t = b;
            next_break += 1;
            // The segment after a breakpoint starts on the new branch: fresh first stage.
            eval(&*law, coords, n, t, t, s.as_ref(), k1.as_mut());
        }
        rk.step(&*law, coords, n, t, &mut s, t1 - t, &k1);
        let (x, q) = s.as_ref().split_at(n);
        law.after_step(t1, x, q);
        record(&*law, t1, s.as_ref(), k1.as_mut(), &mut out)?;
        observe(&*law, &out);
    }
    Ok(out)
}

/// The plant-and-law derivative at (t, s) into `ds`, the law's branch picked at `t_seg`.
#[inline(always)]
fn eval<L: ChainedLaw + ?Sized>(
    law: &L,
    coords: Coords,
    n: usize,
    t: f64,
    t_seg: f64,
    s: &[f64],
    ds: &mut [f64],
) -> [f64; 2] {
    let (x, q) = s.split_at(n);
    let (dx, dq) = ds.split_at_mut(n);
    let u = law.control(t, t_seg, x, q, dq);
    coords.rhs(x, u[0], u[1], dx);
    u
}

/// Classical RK4 whose first stage is handed in (first same as last: the derivative at a
/// recorded sample is computed once).
struct Fsal<B> {
    k2: B,
    k3: B,
    k4: B,
    tmp: B,
}

impl<B: StateBuf> Fsal<B> {
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn step<L: ChainedLaw + ?Sized>(&mut self, law: &L, coords: Coords, n: usize, t: f64, s: &mut B, h: f64, k1: &B) {
        if h <= 0.0 {
            return;
        }
        let (s, k1) = (s.as_mut(), k1.as_ref());
        let (k2, k3, k4, tmp) = (self.k2.as_mut(), self.k3.as_mut(), self.k4.as_mut(), self.tmp.as_mut());
        let len = s.len();
        for i in 0..len {
            tmp[i] = s[i] + 0.5 * h * k1[i];
        }
        eval(law, coords, n, t + 0.5 * h, t, tmp, k2);
        for i in 0..len {
            tmp[i] = s[i] + 0.5 * h * k2[i];
        }
        eval(law, coords, n, t + 0.5 * h, t, tmp, k3);
        for i in 0..len {
            tmp[i] = s[i] + h * k3[i];
        }
        eval(law, coords, n, t + h, t, tmp, k4);
        for i in 0..len {
            s[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{drive, LawRun, TrigCache};

    /// The fixed-size integrator and the `Vec` one (orders outside the dispatched range) give the
    /// same run, bit for bit, with and without internal states.
    #[test]
    fn fixed_size_and_vec_states_integrate_alike() {
        fn none<L: ?Sized>(_: &L, _: &LawRun) {}
        let x0 = [0.3, -0.2, 1.0];
        let mut a = super::pomet::Pomet::default();
        let fixed = drive::<_, _, [f64; 3]>(&mut a, &x0, 1e-3, 3.0, none).unwrap();
        let mut b = super::pomet::Pomet::default();
        let dynamic = drive::<_, _, Vec<f64>>(&mut b, &x0, 1e-3, 3.0, none).unwrap();
        assert_eq!(fixed, dynamic);
        let params = super::smooth::SmoothParams::default;
        let mut a = super::smooth::SmoothLaw::new(params()).unwrap();
        let fixed = drive::<_, _, [f64; 4]>(&mut a, &x0, 1e-3, 3.0, none).unwrap();
        let mut b = super::smooth::SmoothLaw::new(params()).unwrap();
        let dynamic = drive::<_, _, Vec<f64>>(&mut b, &x0, 1e-3, 3.0, none).unwrap();
        assert_eq!(fixed, dynamic);
        assert_eq!(fixed.t.len(), 3001);
        // The σ-process switches at t_s: a split step.
        let mut a = super::sigma::SigmaProcess::default();
        let fixed = drive::<_, _, [f64; 3]>(&mut a, &x0, 1e-3, 3.0, none).unwrap();
        let mut b = super::sigma::SigmaProcess::default();
        let dynamic = drive::<_, _, Vec<f64>>(&mut b, &x0, 1e-3, 3.0, none).unwrap();
        assert_eq!(fixed, dynamic);
        // Through the public entry point, an order past the arrays (n = 12) runs on `Vec`s.
        let x0: Vec<f64> = (0..12).map(|i| 0.1 * i as f64).collect();
        let r = super::simulate_law(&mut super::sigma::SigmaProcess::default(), &x0, 1e-3, 0.5).unwrap();
        assert_eq!(r.x.dim(), 12);
    }

    /// The carried exponential stays within 64 ulp of `exp` over the times RK4 asks for in 30 s
    /// at dt = 1 ms, including irregular (breakpoint) times; repeated times return the same value.
    #[test]
    fn exp_cache_matches_exp() {
        let beta = 0.5;
        let cache = super::ExpCache::new(beta);
        let dt = 1e-3;
        let mut worst: f64 = 0.0;
        let mut carried = 0;
        let mut check = |t: f64| {
            let (got, want) = (cache.exp(t), (beta * t).exp());
            assert_eq!(cache.exp(t), got, "a repeated time gives the kept value");
            worst = worst.max((got - want).abs() / want);
            carried += usize::from(got != want);
        };
        for k in 0..30_000 {
            let (t0, t1) = (k as f64 * dt, (k + 1) as f64 * dt);
            let mut t = t0;
            if k % 997 == 0 {
                let b = t0 + 0.37 * dt;
                check(t + 0.5 * (b - t));
                check(b);
                t = b;
            }
            let h = t1 - t;
            check(t);
            check(t + 0.5 * h);
            check(t + h);
        }
        assert!(worst <= 64.0 * f64::EPSILON, "worst relative error {worst:e}");
        assert!(carried > 0, "the carried product was never used");
    }

    /// The rotation recurrence stays within 1e-13 of the exact sine and cosine over the times
    /// RK4 asks for in 30 s at dt = 1 ms, including irregular (breakpoint) times.
    #[test]
    fn trig_cache_matches_sin_cos() {
        let cache = TrigCache::default();
        let dt = 1e-3;
        let mut worst: f64 = 0.0;
        let mut check = |t: f64| {
            let (s, c) = cache.sin_cos(t);
            let (se, ce) = t.sin_cos();
            worst = worst.max((s - se).abs()).max((c - ce).abs());
        };
        for k in 0..30_000 {
            let (t0, t1) = (k as f64 * dt, (k + 1) as f64 * dt);
            let mut t = t0;
            if k % 997 == 0 {
                // A breakpoint inside the step: an irregular increment.
                let b = t0 + 0.37 * dt;
                check(t + 0.5 * (b - t));
                check(b);
                t = b;
            }
            let h = t1 - t;
            check(t);
            check(t + 0.5 * h);
            check(t + 0.5 * h);
            check(t + h);
        }
        assert!(worst <= 1e-13, "worst {worst:e}");
        assert!(worst > 0.0, "the recurrence was never used");
    }
}
