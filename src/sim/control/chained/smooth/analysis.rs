//! What chapter 4 derives from a run of the smooth law: the memory function g, the model
//! difference ‖F_t − F̂_t‖ of Fig. 4.1e and the inverse-optimal cost J = J1 + J2 of Theorem 4,
//! from a finished run ([`analyse`]) or from samples pushed while the run goes on
//! ([`AnalysisStream`]).

use super::{exp_grid, f_t_coefficient, phi_with_decay, Memory, SmoothLaw, U2Variant, C_UPPER, MAX_ORDER};
use crate::sim::math::riccati::DreTable;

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
pub fn analyse(law: &SmoothLaw, run: &crate::sim::control::chained::LawRun) -> SmoothAnalysis {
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
