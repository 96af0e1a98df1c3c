//! Riccati equations of chapter 4: the algebraic equation of the nominal pair {F0, B} and the
//! differential equation (4.2.9) of the time-varying pair {F̂(t), B}.
//!
//! - **ARE** Fᵀ P + P F + Q − P G P = 0 with G = B R⁻¹ Bᵀ: the stabilising solution from the
//!   matrix-sign function of the Hamiltonian [[F, −G], [−Q, −Fᵀ]] (Newton iteration with
//!   determinant scaling), refined by Newton–Kleinman steps (each a Lyapunov equation solved by
//!   its Kronecker form), and checked: the residual is returned and the closed loop F − G P must
//!   be Hurwitz.
//! - **DRE** Ṗ + P F(t) + F(t)ᵀ P + Q − P G P = 0 is unstable forward in time, so it is integrated
//!   backward from a horizon where F(t) has (nearly) reached F0, starting at the ARE solution, and
//!   tabulated. Each step is Butcher's seven-stage sixth-order Runge–Kutta method (its tableau in `RK6_A`), so
//!   the local error is O(h⁷) for seven evaluations of the right-hand side (RK4 extrapolated
//!   against two half steps, used before, had O(h⁶) for eleven); [`DreTable::p_at`] interpolates with cubic Hermite polynomials using Ṗ from the
//!   equation itself at the nodes. [`DreTable::residual`] checks the table against the equation
//!   with an independent eighth-order finite difference of the tabulated P.
//!
//! Matrices are small (n − 1 ≤ 8 for the chained systems here); the ARE uses nalgebra, the DRE
//! table flat row-major arrays so that the simulation's lookups never allocate.

use crate::sim::SimError;
use nalgebra::DMatrix;

/// The stabilising solution of an algebraic Riccati equation.
#[derive(Debug, Clone, PartialEq)]
pub struct AreSolution {
    /// P = Pᵀ > 0.
    pub p: DMatrix<f64>,
    /// ‖Fᵀ P + P F + Q − P G P‖_F.
    pub residual: f64,
    /// Largest real part of the closed-loop eigenvalues of F − G P (negative).
    pub closed_loop_abscissa: f64,
}

/// Solves Fᵀ P + P F + Q − P G P = 0 for the stabilising P, with G = B R⁻¹ Bᵀ given.
///
/// Errors when the Hamiltonian has eigenvalues on the imaginary axis (no stabilising solution:
/// {F, B} not stabilisable or {Q^½, F} not detectable) or when the refined residual exceeds
/// 1e-9 relative to ‖Q‖.
pub fn solve_are(f: &DMatrix<f64>, g: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<AreSolution, SimError> {
    let m = f.nrows();
    if f.ncols() != m || g.shape() != (m, m) || q.shape() != (m, m) || m == 0 {
        return Err(SimError::NoSolution("Riccati equation: matrix dimensions disagree".into()));
    }
    // Hamiltonian and its matrix sign.
    let mut z = DMatrix::<f64>::zeros(2 * m, 2 * m);
    z.view_mut((0, 0), (m, m)).copy_from(f);
    z.view_mut((0, m), (m, m)).copy_from(&(-g));
    z.view_mut((m, 0), (m, m)).copy_from(&(-q));
    z.view_mut((m, m), (m, m)).copy_from(&(-f.transpose()));
    let mut converged = false;
    for _ in 0..100 {
        let lu = z.clone().lu();
        let det = lu.determinant();
        let Some(inv) = lu.try_inverse() else {
            return Err(SimError::NoSolution(
                "Riccati equation: the Hamiltonian has eigenvalues on the imaginary axis (no stabilising solution)"
                    .into(),
            ));
        };
        let c = det.abs().powf(1.0 / (2 * m) as f64);
        let c = if c.is_finite() && c > 0.0 { c } else { 1.0 };
        let next = (&z / c + inv * c) * 0.5;
        let change = (&next - &z).norm() / next.norm().max(1e-300);
        z = next;
        if change < 1e-13 {
            converged = true;
            break;
        }
    }
    if !converged || !z.iter().all(|v| v.is_finite()) {
        return Err(SimError::NoSolution("Riccati equation: the matrix-sign iteration did not converge".into()));
    }
    // (W + I)[I; P] = 0  =>  [W12; W22 + I] P = −[W11 + I; W21].
    let mut lhs = DMatrix::<f64>::zeros(2 * m, m);
    let mut rhs = DMatrix::<f64>::zeros(2 * m, m);
    lhs.view_mut((0, 0), (m, m)).copy_from(&z.view((0, m), (m, m)));
    lhs.view_mut((m, 0), (m, m)).copy_from(&(z.view((m, m), (m, m)) + DMatrix::identity(m, m)));
    rhs.view_mut((0, 0), (m, m)).copy_from(&(-(z.view((0, 0), (m, m)) + DMatrix::identity(m, m))));
    rhs.view_mut((m, 0), (m, m)).copy_from(&(-z.view((m, 0), (m, m))));
    let normal = lhs.transpose() * &lhs;
    let Some(p0) = normal.lu().solve(&(lhs.transpose() * rhs)) else {
        return Err(SimError::NoSolution("Riccati equation: the stable subspace is not a graph (no solution)".into()));
    };
    let mut p = (&p0 + p0.transpose()) * 0.5;
    // Newton–Kleinman refinement.
    for _ in 0..6 {
        let ac = f - g * &p;
        let r = -(q + &p * g * &p);
        let Some(next) = solve_lyapunov(&ac, &r) else { break };
        let next = (&next + next.transpose()) * 0.5;
        let change = (&next - &p).norm();
        p = next;
        if change < 1e-15 * p.norm().max(1.0) {
            break;
        }
    }
    let residual = are_residual(f, g, q, &p);
    let closed_loop_abscissa =
        (f - g * &p).complex_eigenvalues().iter().map(|e| e.re).fold(f64::NEG_INFINITY, f64::max);
    let residual_ok = residual <= 1e-9 * q.norm().max(1.0);
    if !residual_ok || closed_loop_abscissa.is_nan() || closed_loop_abscissa >= 0.0 {
        return Err(SimError::NoSolution(format!(
            "Riccati equation: no stabilising solution (residual {residual:.2e}, closed-loop abscissa {closed_loop_abscissa:.2e})"
        )));
    }
    Ok(AreSolution { p, residual, closed_loop_abscissa })
}

/// ‖Fᵀ P + P F + Q − P G P‖_F.
pub fn are_residual(f: &DMatrix<f64>, g: &DMatrix<f64>, q: &DMatrix<f64>, p: &DMatrix<f64>) -> f64 {
    (f.transpose() * p + p * f + q - p * g * p).norm()
}

/// Solves Aᵀ X + X A = C by the Kronecker form (small m only).
fn solve_lyapunov(a: &DMatrix<f64>, c: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let m = a.nrows();
    let mut k = DMatrix::<f64>::zeros(m * m, m * m);
    // vec(Aᵀ X + X A) with column-major vec: (I ⊗ Aᵀ + Aᵀ ⊗ I) vec X.
    for i in 0..m {
        for j in 0..m {
            let row = i + j * m; // entry (i, j)
            for l in 0..m {
                // (Aᵀ X)_{ij} = Σ_l A_{li} X_{lj}
                k[(row, l + j * m)] += a[(l, i)];
                // (X A)_{ij} = Σ_l X_{il} A_{lj}
                k[(row, i + l * m)] += a[(l, j)];
            }
        }
    }
    let rhs = DMatrix::from_column_slice(m * m, 1, c.as_slice());
    let x = k.lu().solve(&rhs)?;
    Some(DMatrix::from_column_slice(m, m, x.as_slice()))
}

/// A tabulated solution of the differential Riccati equation
/// Ṗ + P (F0 + φ(t) A) + (F0 + φ(t) A)ᵀ P + Q − P G P = 0 on `[0, horizon]`.
#[derive(Debug, Clone, PartialEq)]
pub struct DreTable {
    m: usize,
    h: f64,
    /// P at the nodes t_j = j h, row-major m×m each.
    p: Vec<f64>,
    /// Ṗ at the nodes, from the equation.
    dp: Vec<f64>,
    /// ARE residual of the terminal value for the pair frozen at the horizon, F0 + φ(T) A.
    pub terminal_residual: f64,
    /// [`DreTable::residual`], computed once when the table is made.
    residual: f64,
    /// Number of intervals.
    nodes: usize,
    /// 1 / h.
    inv_h: f64,
    /// The horizon the table was integrated back from.
    pub horizon: f64,
}

/// The data of a DRE whose system matrix is F0 + φ(t) A.
pub struct DreProblem<'a> {
    /// Nominal matrix F0.
    pub f0: &'a DMatrix<f64>,
    /// Direction of the time-varying part.
    pub a: &'a DMatrix<f64>,
    /// G = B R⁻¹ Bᵀ.
    pub g: &'a DMatrix<f64>,
    /// Q.
    pub q: &'a DMatrix<f64>,
    /// The scalar time function φ(t).
    pub phi: &'a dyn Fn(f64) -> f64,
    /// Optionally, φ on a uniform grid: `phi_grid(step, count)` = [φ(i·step) for i in 0..count]
    /// (for a φ that the caller tabulates faster than point by point); `None` calls `phi`.
    pub phi_grid: Option<&'a dyn Fn(f64, usize) -> Vec<f64>>,
}

/// The problem's matrices as flat row-major arrays, so that the right-hand side is cheap.
struct FlatDre<'p, 'a> {
    m: usize,
    f0: Vec<f64>,
    a: Vec<f64>,
    g: Vec<f64>,
    q: Vec<f64>,
    phi: &'p dyn Fn(f64) -> f64,
    /// `Some(γ)` when G = γ e_m e_mᵀ.
    rank_one_last: Option<f64>,
    _src: std::marker::PhantomData<&'a ()>,
}

impl<'p, 'a> FlatDre<'p, 'a> {
    fn new(p: &'p DreProblem<'a>) -> Self {
        let m = p.f0.nrows();
        let flat = |x: &DMatrix<f64>| (0..m * m).map(|k| x[(k / m, k % m)]).collect::<Vec<f64>>();
        let g = flat(p.g);
        let last = m * m - 1;
        let rank_one_last = g.iter().enumerate().all(|(k, v)| k == last || *v == 0.0).then_some(g[last]);
        FlatDre {
            m,
            f0: flat(p.f0),
            a: flat(p.a),
            g,
            q: flat(p.q),
            phi: p.phi,
            rank_one_last,
            _src: std::marker::PhantomData,
        }
    }

    /// Ṗ = −(P F + Fᵀ P + Q − P G P) where F = F0 + φ A, row-major, into `out` (P symmetric: the upper
    /// triangle is computed and mirrored). `f` and `gp` are scratch of length m².
    fn rhs(&self, phi: f64, p: &[f64], out: &mut [f64], f: &mut [f64], gp: &mut [f64]) {
        let m = self.m;
        for k in 0..m * m {
            f[k] = self.f0[k] + phi * self.a[k];
        }
        // GP = G P.
        for i in 0..m {
            for j in 0..m {
                let mut s = 0.0;
                for l in 0..m {
                    s += self.g[i * m + l] * p[l * m + j];
                }
                gp[i * m + j] = s;
            }
        }
        for i in 0..m {
            for j in i..m {
                let mut v = self.q[i * m + j];
                for l in 0..m {
                    // (P F)_{ij} + (Fᵀ P)_{ij} − (P G P)_{ij}
                    v += p[i * m + l] * f[l * m + j] + f[l * m + i] * p[l * m + j] - p[i * m + l] * gp[l * m + j];
                }
                out[i * m + j] = -v;
                out[j * m + i] = -v;
            }
        }
    }
}

impl DreTable {
    /// Integrates the DRE backward from `horizon` (where P = `terminal`) to 0 with steps of
    /// about `h` of Butcher's sixth-order Runge–Kutta method (module docs), tabulating P and Ṗ at
    /// every node.
    pub fn solve(problem: &DreProblem<'_>, terminal: &DMatrix<f64>, horizon: f64, h: f64) -> Result<Self, SimError> {
        let m = problem.f0.nrows();
        if horizon.is_nan() || h.is_nan() || horizon <= 0.0 || h <= 0.0 {
            return Err(SimError::invalid("riccati horizon", "positive horizon and step", format!("{horizon}, {h}")));
        }
        let nodes = (horizon / h).ceil() as usize;
        let h = horizon / nodes as f64;
        let mm = m * m;
        let mut p = vec![0.0; (nodes + 1) * mm];
        let mut dp = vec![0.0; (nodes + 1) * mm];
        let flat = FlatDre::new(problem);
        // Every stage time of a step lies on the grid t = i h/6 (the nodes c of [`RK6_C6`]): tabulate
        // φ there once (φ typically costs an exponential).
        let phis: Vec<f64> = match problem.phi_grid {
            Some(grid) => grid(h / 6.0, 6 * nodes + 1),
            None => (0..=6 * nodes).map(|i| (flat.phi)(i as f64 * h / 6.0)).collect(),
        };
        debug_assert_eq!(phis.len(), 6 * nodes + 1);
        let terminal: Vec<f64> = (0..mm).map(|k| terminal[(k / m, k % m)]).collect();
        macro_rules! fixed {
            ($($k:literal)*) => {
                match (m, flat.rank_one_last) {
                    $(($k, Some(gamma)) => integrate_rank_one::<$k>(&flat, gamma, &phis, &terminal, h, nodes, &mut p, &mut dp),)*
                    _ => integrate_general(&flat, &phis, &terminal, h, nodes, &mut p, &mut dp),
                }
            };
        }
        fixed!(1 2 3 4 5 6 7 8)?;
        // The terminal value is the ARE solution of the pair frozen at the horizon.
        let frozen = problem.f0 + problem.a * (problem.phi)(horizon);
        let terminal = DMatrix::from_row_slice(m, m, &terminal);
        let terminal_residual = are_residual(&frozen, problem.g, problem.q, &terminal);
        let mut table = DreTable { m, h, p, dp, terminal_residual, horizon, residual: 0.0, nodes, inv_h: 1.0 / h };
        table.residual = table.fd_residual();
        Ok(table)
    }

    /// Dimension m of P.
    pub fn dim(&self) -> usize {
        self.m
    }

    /// Node spacing.
    pub fn step(&self) -> f64 {
        self.h
    }

    /// Entry (i, j) of P(t), cubic Hermite interpolation (t clamped to the table).
    pub fn entry_at(&self, t: f64, i: usize, j: usize) -> f64 {
        let (k, s) = self.locate(t);
        let mm = self.m * self.m;
        let e = i * self.m + j;
        hermite(self.p[k * mm + e], self.dp[k * mm + e], self.p[(k + 1) * mm + e], self.dp[(k + 1) * mm + e], s, self.h)
    }

    /// Row `i` of P(t) into `out` (length m).
    #[inline]
    pub fn row_at(&self, t: f64, i: usize, out: &mut [f64]) {
        let m = self.m;
        let (b, a) = self.basis(t);
        self.combine(b, a + i * m, m, out);
    }

    /// Row `i` of P(t) for m = `M` ([`DreTable::row_at`] with the loop unrolled).
    #[inline(always)]
    pub fn row_at_fixed<const M: usize>(&self, t: f64, i: usize) -> [f64; M] {
        debug_assert_eq!(M, self.m);
        let (b, a) = self.basis(t);
        let mut out = [0.0; M];
        self.combine(b, a + i * M, M, &mut out);
        out
    }

    /// The Hermite basis at t and the offset of its interval's first node in the table.
    #[inline(always)]
    fn basis(&self, t: f64) -> ([f64; 4], usize) {
        let (k, s) = self.locate(t);
        let s2 = s * s;
        let s3 = s2 * s;
        let b = [2.0 * s3 - 3.0 * s2 + 1.0, (s3 - 2.0 * s2 + s) * self.h, -2.0 * s3 + 3.0 * s2, (s3 - s2) * self.h];
        (b, k * self.m * self.m)
    }

    /// `len` entries from offset `a` of the table, interpolated with basis `b`, into `out`.
    #[inline(always)]
    fn combine(&self, b: [f64; 4], a: usize, len: usize, out: &mut [f64]) {
        let mm = self.m * self.m;
        let (p0, p1) = (&self.p[a..a + len], &self.p[a + mm..a + mm + len]);
        let (d0, d1) = (&self.dp[a..a + len], &self.dp[a + mm..a + mm + len]);
        for (j, o) in out[..len].iter_mut().enumerate() {
            *o = b[0] * p0[j] + b[1] * d0[j] + b[2] * p1[j] + b[3] * d1[j];
        }
    }

    /// The whole P(t), row-major, into `out` (length m²).
    pub fn p_into(&self, t: f64, out: &mut [f64]) {
        // As `row_at` for every row, with the node and the Hermite basis found once.
        let (b, a) = self.basis(t);
        self.combine(b, a, self.m * self.m, out);
    }

    /// The whole P(t) as a matrix.
    pub fn p_at(&self, t: f64) -> DMatrix<f64> {
        DMatrix::from_fn(self.m, self.m, |i, j| self.entry_at(t, i, j))
    }

    #[inline]
    fn locate(&self, t: f64) -> (usize, f64) {
        let nodes = self.nodes;
        let u = (t * self.inv_h).clamp(0.0, nodes as f64);
        let k = (u as usize).min(nodes - 1);
        (k, u - k as f64)
    }

    /// Largest |Ṗ_fd − Ṗ_equation| over the interior nodes, where Ṗ_fd is the eighth-order
    /// central difference of the tabulated P: how well the table satisfies (4.2.9).
    pub fn residual(&self) -> f64 {
        self.residual
    }

    fn fd_residual(&self) -> f64 {
        let mm = self.m * self.m;
        let nodes = self.p.len() / mm - 1;
        let mut worst: f64 = 0.0;
        // Eighth-order central difference: its truncation error (h⁸ P⁽⁹⁾/630) stays well below
        // the integration error it is meant to expose.
        const C8: [f64; 4] = [4.0 / 5.0, -1.0 / 5.0, 4.0 / 105.0, -1.0 / 280.0];
        for j in 4..nodes.saturating_sub(3) {
            for e in 0..mm {
                let at = |k: usize| self.p[k * mm + e];
                let fd = C8.iter().enumerate().map(|(i, c)| c * (at(j + i + 1) - at(j - i - 1))).sum::<f64>() / self.h;
                worst = worst.max((fd - self.dp[j * mm + e]).abs());
            }
        }
        worst
    }
}

/// Butcher's seven-stage Runge–Kutta method of order six (J. C. Butcher, "On Runge–Kutta
/// processes of high order", J. Austral. Math. Soc. 4 (1964) 179–194): the stage coefficients
/// a_sr (row s, r < s).
const RK6_A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 3.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [0.0, 2.0 / 3.0, 0.0, 0.0, 0.0, 0.0],
    [1.0 / 12.0, 1.0 / 3.0, -1.0 / 12.0, 0.0, 0.0, 0.0],
    [-1.0 / 16.0, 9.0 / 8.0, -3.0 / 16.0, -3.0 / 8.0, 0.0, 0.0],
    [0.0, 9.0 / 8.0, -3.0 / 8.0, -3.0 / 4.0, 1.0 / 2.0, 0.0],
    [9.0 / 44.0, -9.0 / 11.0, 63.0 / 44.0, 18.0 / 11.0, 0.0, -16.0 / 11.0],
];

/// The weights b_s of [`RK6_A`].
const RK6_B: [f64; 7] = [11.0 / 120.0, 0.0, 27.0 / 40.0, 27.0 / 40.0, -4.0 / 15.0, -4.0 / 15.0, 11.0 / 120.0];

/// The nodes c_s = Σ_r a_sr of [`RK6_A`] in sixths of the step: 0, 1/3, 2/3, 1/3, 1/2, 1/2, 1.
const RK6_C6: [usize; 7] = [0, 2, 4, 2, 3, 3, 6];

/// Backward [`RK6_A`] steps for any G (the general right-hand side), P and Ṗ into `p`, `dp`.
#[allow(clippy::too_many_arguments)]
fn integrate_general(
    flat: &FlatDre<'_, '_>,
    phis: &[f64],
    terminal: &[f64],
    h: f64,
    nodes: usize,
    p: &mut [f64],
    dp: &mut [f64],
) -> Result<(), SimError> {
    let mm = flat.m * flat.m;
    let mut cur = terminal.to_vec();
    let (mut fs, mut gs) = (vec![0.0; mm], vec![0.0; mm]);
    let mut k = vec![vec![0.0; mm]; 7];
    let mut y = vec![0.0; mm];
    p[nodes * mm..].copy_from_slice(&cur);
    let hb = -h;
    for j in (0..nodes).rev() {
        // Stage times on the sixth grid: node j + 1 is index 6 (j + 1); backward by c h is −6c.
        let i0 = 6 * (j + 1);
        for s in 0..7 {
            y.copy_from_slice(&cur);
            for (r, a) in RK6_A[s].iter().enumerate().take(s) {
                if *a != 0.0 {
                    for e in 0..mm {
                        y[e] += hb * a * k[r][e];
                    }
                }
            }
            let (ks, _) = k.split_at_mut(s + 1);
            flat.rhs(phis[i0 - RK6_C6[s]], &y, &mut ks[s], &mut fs, &mut gs);
        }
        dp[(j + 1) * mm..(j + 2) * mm].copy_from_slice(&k[0]);
        for (s, b) in RK6_B.iter().enumerate() {
            if *b != 0.0 {
                for e in 0..mm {
                    cur[e] += hb * b * k[s][e];
                }
            }
        }
        if !cur.iter().all(|v| v.is_finite()) {
            return Err(SimError::Diverged { t: j as f64 * h, what: "differential Riccati equation".into() });
        }
        p[j * mm..(j + 1) * mm].copy_from_slice(&cur);
    }
    flat.rhs(phis[0], &cur, &mut dp[..mm], &mut fs, &mut gs);
    Ok(())
}

/// Ṗ = −(P F + Fᵀ P + Q − γ p_m p_mᵀ), F = F0 + φ A, for G = γ e_m e_mᵀ and a fixed M: the
/// same operations, in the same order, as [`FlatDre::rhs`] on that branch.
#[inline(always)]
fn rhs_rank_one<const M: usize>(
    f0: &[[f64; M]; M],
    a: &[[f64; M]; M],
    q: &[[f64; M]; M],
    gamma: f64,
    phi: f64,
    p: &[[f64; M]; M],
) -> [[f64; M]; M] {
    let mut f = [[0.0; M]; M];
    for l in 0..M {
        for j in 0..M {
            f[l][j] = f0[l][j] + phi * a[l][j];
        }
    }
    let last = M - 1;
    let mut out = [[0.0; M]; M];
    for i in 0..M {
        for j in i..M {
            let mut v = q[i][j] - gamma * p[i][last] * p[last][j];
            for l in 0..M {
                v += p[i][l] * f[l][j] + f[l][i] * p[l][j];
            }
            out[i][j] = -v;
            out[j][i] = -v;
        }
    }
    out
}

/// Backward [`RK6_A`] steps for G = γ e_m e_mᵀ and m = M, on fixed-size arrays (the same
/// arithmetic as [`integrate_general`], stage for stage; the first stage at a node is Ṗ there).
#[allow(clippy::too_many_arguments)]
fn integrate_rank_one<const M: usize>(
    flat: &FlatDre<'_, '_>,
    gamma: f64,
    phis: &[f64],
    terminal: &[f64],
    h: f64,
    nodes: usize,
    p: &mut [f64],
    dp: &mut [f64],
) -> Result<(), SimError> {
    let mm = M * M;
    let to_fixed = |v: &[f64]| {
        let mut o = [[0.0; M]; M];
        for i in 0..M {
            o[i].copy_from_slice(&v[i * M..(i + 1) * M]);
        }
        o
    };
    let store = |v: &[[f64; M]; M], out: &mut [f64]| {
        for i in 0..M {
            out[i * M..(i + 1) * M].copy_from_slice(&v[i]);
        }
    };
    let (f0, a, q) = (to_fixed(&flat.f0), to_fixed(&flat.a), to_fixed(&flat.q));
    let rhs = |i: usize, p: &[[f64; M]; M]| rhs_rank_one::<M>(&f0, &a, &q, gamma, phis[i], p);
    let mut cur = to_fixed(terminal);
    store(&cur, &mut p[nodes * mm..]);
    let hb = -h;
    let (a, b, c) = (&RK6_A, &RK6_B, &RK6_C6);
    let mut k1 = rhs(6 * nodes, &cur);
    for j in (0..nodes).rev() {
        let i0 = 6 * (j + 1);
        store(&k1, &mut dp[(j + 1) * mm..(j + 2) * mm]);
        // The stages written out (the zero coefficients a31, a61, a75 and b2 skipped), each sum
        // in the order `integrate_general` forms it.
        let k2 = rhs(i0 - c[1], &lin(&cur, hb, [(a[1][0], &k1)]));
        let k3 = rhs(i0 - c[2], &lin(&cur, hb, [(a[2][1], &k2)]));
        let k4 = rhs(i0 - c[3], &lin(&cur, hb, [(a[3][0], &k1), (a[3][1], &k2), (a[3][2], &k3)]));
        let y5 = lin(&cur, hb, [(a[4][0], &k1), (a[4][1], &k2), (a[4][2], &k3), (a[4][3], &k4)]);
        let k5 = rhs(i0 - c[4], &y5);
        let y6 = lin(&cur, hb, [(a[5][1], &k2), (a[5][2], &k3), (a[5][3], &k4), (a[5][4], &k5)]);
        let k6 = rhs(i0 - c[5], &y6);
        let y7 = lin(&cur, hb, [(a[6][0], &k1), (a[6][1], &k2), (a[6][2], &k3), (a[6][3], &k4), (a[6][5], &k6)]);
        let k7 = rhs(i0 - c[6], &y7);
        cur = lin(&cur, hb, [(b[0], &k1), (b[2], &k3), (b[3], &k4), (b[4], &k5), (b[5], &k6), (b[6], &k7)]);
        if !cur.iter().flatten().all(|v| v.is_finite()) {
            return Err(SimError::Diverged { t: j as f64 * h, what: "differential Riccati equation".into() });
        }
        store(&cur, &mut p[j * mm..(j + 1) * mm]);
        k1 = rhs(6 * j, &cur);
    }
    store(&k1, &mut dp[..mm]);
    Ok(())
}

/// `x + Σ (h a_r) k_r`, entrywise, the terms added in order.
#[inline(always)]
fn lin<const M: usize, const N: usize>(x: &[[f64; M]; M], h: f64, terms: [(f64, &[[f64; M]; M]); N]) -> [[f64; M]; M] {
    let mut o = *x;
    for (a, k) in terms {
        let c = h * a;
        for i in 0..M {
            for j in 0..M {
                o[i][j] += c * k[i][j];
            }
        }
    }
    o
}

/// Cubic Hermite interpolation on [0, 1] scaled by step h.
#[inline]
fn hermite(p0: f64, d0: f64, p1: f64, d1: f64, s: f64, h: f64) -> f64 {
    let s2 = s * s;
    let s3 = s2 * s;
    (2.0 * s3 - 3.0 * s2 + 1.0) * p0 + (s3 - 2.0 * s2 + s) * h * d0 + (-2.0 * s3 + 3.0 * s2) * p1 + (s3 - s2) * h * d1
}

#[cfg(test)]
mod tests {
    use super::*;

    fn double_integrator() -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        let f = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let g = DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 0.0, 1.0]);
        let q = DMatrix::identity(2, 2);
        (f, g, q)
    }

    #[test]
    fn are_of_the_double_integrator_matches_the_closed_form() {
        // P = [[√3, 1], [1, √3]] for F = [[0,1],[0,0]], B = e2, Q = I, R = 1.
        let (f, g, q) = double_integrator();
        let s = solve_are(&f, &g, &q).unwrap();
        let r3 = 3f64.sqrt();
        let want = DMatrix::from_row_slice(2, 2, &[r3, 1.0, 1.0, r3]);
        assert!((&s.p - want).norm() < 1e-12, "{}", s.p);
        assert!(s.residual < 1e-12 && s.closed_loop_abscissa < 0.0);
    }

    #[test]
    fn are_of_an_unstable_chain_is_stabilising_with_tiny_residual() {
        // F0 of chapter 4 for n = 4, β = 0.5, c = 1, α = 1: diag(1, 0.5, 0) − 1·A.
        let m = 3;
        let mut f = DMatrix::<f64>::zeros(m, m);
        for i in 0..m {
            f[(i, i)] = 0.5 * (m - 1 - i) as f64;
            if i + 1 < m {
                f[(i, i + 1)] = -1.0;
            }
        }
        let mut g = DMatrix::zeros(m, m);
        g[(m - 1, m - 1)] = 1.0;
        let s = solve_are(&f, &g, &DMatrix::identity(m, m)).unwrap();
        assert!(s.residual < 1e-10, "{}", s.residual);
        assert!(s.closed_loop_abscissa < 0.0);
        assert!(s.p.symmetric_eigenvalues().iter().all(|&e| e > 0.0));
    }

    #[test]
    fn are_without_a_stabilising_solution_is_an_error() {
        // F = 1 with no input: unstabilisable.
        let f = DMatrix::from_element(1, 1, 1.0);
        let g = DMatrix::zeros(1, 1);
        assert!(solve_are(&f, &g, &DMatrix::identity(1, 1)).is_err());
    }

    #[test]
    fn dre_with_constant_system_stays_at_the_are_solution() {
        let (f, g, q) = double_integrator();
        let are = solve_are(&f, &g, &q).unwrap();
        let zero = |_t: f64| 0.0;
        let prob = DreProblem { f0: &f, a: &f, g: &g, q: &q, phi: &zero, phi_grid: None };
        let table = DreTable::solve(&prob, &are.p, 10.0, 0.01).unwrap();
        assert!((table.p_at(3.3) - &are.p).norm() < 1e-12);
        assert!(table.residual() < 1e-10);
    }

    /// The scalar DRE Ṗ = gP² − 2fP − q = g(P − P₊)(P − P₋) has the closed form
    /// (P − P₊)/(P − P₋) = C e^{g(P₊ − P₋)t}: the tables converge to it at order six, through
    /// the fixed-size path (G = γ e_m e_mᵀ) and the general one (G = I on a diagonal pair).
    #[test]
    fn dre_integration_is_sixth_order() {
        let (f, g, q, horizon, p_t) = (1.0f64, 1.0, 1.0, 1.0, 0.5);
        let d = (f * f + g * q).sqrt();
        let (pp, pm) = ((f + d) / g, (f - d) / g);
        let exact = |t: f64| {
            let w = (p_t - pp) / (p_t - pm) * (g * (pp - pm) * (t - horizon)).exp();
            (pp - w * pm) / (1.0 - w)
        };
        let zero = |_t: f64| 0.0;
        for m in [1usize, 2] {
            let fm = DMatrix::identity(m, m) * f;
            let gm = DMatrix::identity(m, m) * g;
            let qm = DMatrix::identity(m, m) * q;
            let prob = DreProblem { f0: &fm, a: &fm, g: &gm, q: &qm, phi: &zero, phi_grid: None };
            let terminal = DMatrix::identity(m, m) * p_t;
            let worst = |h: f64| {
                let table = DreTable::solve(&prob, &terminal, horizon, h).unwrap();
                (0..=10)
                    .map(|i| (table.entry_at(0.1 * i as f64, 0, 0) - exact(0.1 * i as f64)).abs())
                    .fold(0.0, f64::max)
            };
            let (coarse, fine) = (worst(0.1), worst(0.05));
            let order = (coarse / fine).log2();
            eprintln!("m = {m}: error {coarse:.2e} at h = 0.1, {fine:.2e} at h = 0.05: order {order:.2}");
            assert!((5.5..6.8).contains(&order), "m = {m}: order {order}");
            assert!(fine < 1e-9, "{fine:e}");
        }
    }

    #[test]
    fn dre_table_satisfies_the_equation_and_interpolates_accurately() {
        let (f, g, q) = double_integrator();
        let are = solve_are(&f, &g, &q).unwrap();
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let phi = |t: f64| (1.0 + 2.0 * t) * (-0.5 * t).exp();
        let prob = DreProblem { f0: &f, a: &a, g: &g, q: &q, phi: &phi, phi_grid: None };
        let table = DreTable::solve(&prob, &are.p, 80.0, 0.005).unwrap();
        assert!(table.residual() < 1e-9, "residual {}", table.residual());
        // A finer table agrees at off-node times (interpolation + integration error).
        let fine = DreTable::solve(&prob, &are.p, 80.0, 0.00125).unwrap();
        for &t in &[0.0, 0.1234, 1.005, 4.56789, 20.0] {
            let d = (table.p_at(t) - fine.p_at(t)).norm();
            assert!(d < 1e-9, "t = {t}: {d}");
        }
        // Time-varying: P(0) differs from the ARE solution.
        assert!((table.p_at(0.0) - &are.p).norm() > 1e-2);
    }
}
