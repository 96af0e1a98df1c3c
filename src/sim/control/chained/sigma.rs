//! The σ-process discontinuous control of section 3.2 (Astolfi), and single-input pole placement.
//!
//! On the chained form (1.3.1) the σ-process transformation (section 3.2)
//!
//! ```text
//! ξ1 = x1,   ξ2 = x2,   ξi = xi / x1^{i−2}   (i = 3..n, valid for x1 ≠ 0)
//! ```
//!
//! with `u1 = −k ξ1` gives, since `ξi' = x(i−1) u1 / x1^{i−2} − (i−2) ξi u1 / x1`,
//!
//! ```text
//! ξ1' = −k ξ1,   ξ2' = u2,   ξi' = −k ξ(i−1) + (i−2) k ξi   (i = 3..n)
//! ```
//!
//! which is the matrix printed in section 3.2 (row 3 is `[0, −k, k, 0, …]`, the last diagonal
//! entry `(n−2)k`, input on ξ2). The ξ2..ξn subsystem is a controllable single-input linear
//! system; `u2 = −K ξ` places its n − 1 poles ([`place_poles`], Ackermann's formula). The
//! text writes `u2 = p2 ξ2 + … + pn ξn`, i.e. `p = −K`.
//!
//! The transformation is singular on D = {x1 = 0}. As the text says, an open-loop control is
//! applied for an a-priori fixed time `t_s` first. The text does not say which; we use
//! `u1 = u1_open` (constant), `u2 = 0`, which moves x1 to `x1(t_s) = x1(0) + u1_open · t_s`
//! (known before the run: [`SigmaProcess::start`] refuses a run with `|x1(t_s)| < 1e-9`). From
//! `t_s` on, `x1 = x1(t_s) e^{−k(t − t_s)}` never reaches zero, so the feedback stays defined.
//! Should the state still reach D numerically (or `xi / x1^{i−2}` overflow), the law applies
//! `u2 = 0` there rather than a non-finite input.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use super::{ChainedLaw, Coords};
use crate::sim::params::{check_ranges, ParamMeta, ParamVisitor, Tunable};
use crate::sim::SimError;

/// `|x1(t_s)|` below this is on the singular set D of the σ-process.
pub const X1_SWITCH_MIN: f64 = 1e-9;

/// A controllability matrix whose smallest singular value is below this fraction of its largest
/// counts as singular (the pair is uncontrollable, or too close to it for Ackermann's formula).
pub const CONTROLLABILITY_TOL: f64 = 1e-12;

/// Tuning of the σ-process (section 3.2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SigmaParams {
    /// Switching time t_s in s: the open-loop phase lasts `[0, t_s)` (the text's simulation: 0.5 s).
    pub t_s: f64,
    /// Constant u1 of the open-loop phase (x1 units per s; the text does not say which control it
    /// uses); it moves x1 off the singular set, `x1(t_s) = x1(0) + u1_open t_s`.
    pub u1_open: f64,
    /// Gain k of `u1 = −k x1` after `t_s` (1/s): x1 decays as `e^{−k(t−t_s)}`.
    pub k: f64,
    /// The n − 1 closed-loop poles (1/s, real, negative) of the ξ2..ξn subsystem; empty means
    /// the default `−1, −1.5, −2, …` ([`default_poles`]).
    pub poles: Vec<f64>,
}

impl Default for SigmaParams {
    fn default() -> Self {
        SigmaParams { t_s: 0.5, u1_open: 1.0, k: 1.0, poles: Vec::new() }
    }
}

impl Tunable for SigmaParams {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        v.real(ParamMeta::new("t_s", "s", 0.0, 100.0, "switching time: open-loop control on [0, t_s)"), &mut self.t_s);
        v.real(
            ParamMeta::new("u1_open", "1/s", -100.0, 100.0, "constant u1 of the open-loop phase (moves x1 off 0)"),
            &mut self.u1_open,
        );
        v.real(ParamMeta::positive("k", "1/s", 0.0, 100.0, "gain of u1 = −k x1 after t_s"), &mut self.k);
        visit_poles(v, &mut self.poles, "closed-loop pole of the ξ2..ξn subsystem");
    }
}

/// Visits each entry of a pole list as `poles.i` (real, negative).
pub(crate) fn visit_poles(v: &mut dyn ParamVisitor, poles: &mut [f64], help: &str) {
    for (i, p) in poles.iter_mut().enumerate() {
        let name = format!("poles.{i}");
        v.real(ParamMeta::new(&name, "1/s", -100.0, -1e-3, help), p);
    }
}

/// Checks `p` against its ranges; the first violation as an error named `prefix.field`.
pub(crate) fn validate_prefixed(prefix: &str, p: &mut dyn Tunable) -> Result<(), SimError> {
    match check_ranges(p).into_iter().next() {
        Some((name, expected, got)) => Err(SimError::invalid(&format!("{prefix}.{name}"), &expected, got)),
        None => Ok(()),
    }
}

/// Refuses an initial state with a non-finite entry.
pub(crate) fn check_finite_state(x0: &[f64]) -> Result<(), SimError> {
    match x0.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(SimError::invalid(&format!("x0.{i}"), "a finite number", x0[i])),
        None => Ok(()),
    }
}

/// The default poles `−(1 + 0.5 i)`, i = 0..m−1: distinct, so Ackermann's formula is well conditioned.
pub fn default_poles(m: usize) -> Vec<f64> {
    (0..m).map(|i| -(1.0 + 0.5 * i as f64)).collect()
}

/// The poles to place: `given`, or [`default_poles`] when it is empty. `field` names the scene
/// field in errors (e.g. `sigma.poles`); a non-empty list must have `m` negative finite entries.
pub fn resolve_poles(field: &str, given: &[f64], m: usize) -> Result<Vec<f64>, SimError> {
    if given.is_empty() {
        return Ok(default_poles(m));
    }
    if given.len() != m {
        return Err(SimError::invalid(
            field,
            &format!("{m} poles (one per state of the scaled subsystem), or none for the default"),
            format!("{} poles", given.len()),
        ));
    }
    if let Some(p) = given.iter().find(|p| !(p.is_finite() && **p < 0.0)) {
        return Err(SimError::invalid(field, "negative real numbers", p));
    }
    Ok(given.to_vec())
}

/// Single-input pole placement by Ackermann's formula: the gain `K` (as a column) such that
/// `A − b Kᵀ` has the eigenvalues `poles` (control `u = −Kᵀ x`).
///
/// `K = e_mᵀ C⁻¹ p(A)` with `C = [b, Ab, …, A^{m−1} b]` and `p(s) = Π (s − p_i)`.
///
/// Errors: mismatched dimensions ([`SimError::Dimension`]), non-finite entries or poles
/// ([`SimError::InvalidParameter`]), an uncontrollable (or numerically uncontrollable) pair
/// ([`SimError::NoSolution`]).
pub fn place_poles(a: &DMatrix<f64>, b: &DVector<f64>, poles: &[f64]) -> Result<DVector<f64>, SimError> {
    let m = a.nrows();
    if m == 0 || a.ncols() != m || b.len() != m || poles.len() != m {
        return Err(SimError::Dimension(format!(
            "place_poles: A is {}×{}, b has {} entries, {} poles (need a square A of size m ≥ 1, m entries, m poles)",
            a.nrows(),
            a.ncols(),
            b.len(),
            poles.len()
        )));
    }
    if a.iter().chain(b.iter()).any(|v| !v.is_finite()) {
        return Err(SimError::invalid("place_poles", "finite entries in A and b", "a non-finite entry"));
    }
    if let Some(p) = poles.iter().find(|p| !p.is_finite()) {
        return Err(SimError::invalid("poles", "finite real numbers", p));
    }
    let mut c = DMatrix::<f64>::zeros(m, m);
    let mut col = b.clone();
    for j in 0..m {
        c.set_column(j, &col);
        col = a * &col;
    }
    let sv = c.clone().svd(false, false).singular_values;
    let smax = sv.max();
    let smin = sv.min();
    if smax <= 0.0 || smin <= CONTROLLABILITY_TOL * smax {
        return Err(SimError::NoSolution(format!(
            "place_poles: the pair (A, b) is not controllable (controllability matrix singular values {smin:.3e}..{smax:.3e})"
        )));
    }
    let eye = DMatrix::<f64>::identity(m, m);
    let mut p_of_a = eye.clone();
    for &p in poles {
        let factor: DMatrix<f64> = a - &eye * p;
        p_of_a = &p_of_a * factor;
    }
    let mut e_m = DVector::<f64>::zeros(m);
    e_m[m - 1] = 1.0;
    // w = C^{-T} e_m, so K^T = w^T p(A), K = p(A)^T w.
    let w: DVector<f64> = c
        .transpose()
        .lu()
        .solve(&e_m)
        .ok_or_else(|| SimError::NoSolution("place_poles: the controllability matrix is singular".to_string()))?;
    let k: DVector<f64> = p_of_a.transpose() * w;
    if k.iter().any(|v| !v.is_finite()) {
        return Err(SimError::NoSolution("place_poles: the gain is not finite".to_string()));
    }
    Ok(k)
}

/// The ξ2..ξn subsystem of section 3.2 with `u1 = −k ξ1`: `A\[0\][·] = 0`, and for the row of
/// ξi (i = 3..n, row r = i − 2): `A[r][r−1] = −k`, `A[r][r] = (i−2) k`; `b = e_1`.
pub fn sigma_subsystem(n: usize, k: f64) -> (DMatrix<f64>, DVector<f64>) {
    let m = n.saturating_sub(1);
    let mut a = DMatrix::zeros(m, m);
    for r in 1..m {
        a[(r, r - 1)] = -k;
        a[(r, r)] = r as f64 * k;
    }
    let mut b = DVector::zeros(m);
    if m > 0 {
        b[0] = 1.0;
    }
    (a, b)
}

/// The σ-process law of section 3.2 on the chained form (1.3.1), any n ≥ 3.
#[derive(Debug, Clone, Default)]
pub struct SigmaProcess {
    /// Tuning.
    pub params: SigmaParams,
    /// Gains K (u2 = −Σ K_j ξ_{j+2}), set by `start`.
    gains: Vec<f64>,
}

impl SigmaProcess {
    /// A σ-process law with the given tuning.
    pub fn new(params: SigmaParams) -> Self {
        SigmaProcess { params, gains: Vec::new() }
    }

    /// The gains K of `u2 = −K (ξ2..ξn)` (after `start`).
    pub fn gains(&self) -> &[f64] {
        &self.gains
    }
}

impl ChainedLaw for SigmaProcess {
    fn id(&self) -> &'static str {
        "sigma"
    }
    fn label(&self) -> String {
        format!("σ-process, switching at t_s = {} s (section 3.2)", self.params.t_s)
    }
    fn coords(&self) -> Coords {
        Coords::Chained
    }
    fn pure_feedback(&self) -> bool {
        false
    }
    fn start(&mut self, x0: &[f64], _horizon: f64, _internal0: &mut [f64]) -> Result<(), SimError> {
        let n = x0.len();
        if n < 3 {
            return Err(SimError::Dimension(format!("σ-process: needs a chained state of order n ≥ 3, got n = {n}")));
        }
        check_finite_state(x0)?;
        let mut p = self.params.clone();
        validate_prefixed("sigma", &mut p)?;
        let poles = resolve_poles("sigma.poles", &p.poles, n - 1)?;
        // x1 on [0, t_s] under the constant open-loop u1.
        let x1s = x0[0] + p.u1_open * p.t_s;
        if !x1s.is_finite() || x1s.abs() < X1_SWITCH_MIN {
            return Err(SimError::Singular {
                what: "σ-process: x1(t_s) = x1(0) + u1_open·t_s lies on the singular set x1 = 0; \
                       change sigma.u1_open or sigma.t_s"
                    .to_string(),
                at: format!("x1(t_s) = {x1s}"),
            });
        }
        let (a, b) = sigma_subsystem(n, p.k);
        let k = place_poles(&a, &b, &poles)?;
        self.gains = k.iter().copied().collect();
        Ok(())
    }
    fn control(&self, _t: f64, t_seg: f64, x: &[f64], _internal: &[f64], _dinternal: &mut [f64]) -> [f64; 2] {
        if t_seg < self.params.t_s {
            return [self.params.u1_open, 0.0];
        }
        let x1 = x[0];
        let u1 = -self.params.k * x1; // u1 = −k ξ1 (section 3.2)
        if x1 == 0.0 || !x1.is_finite() {
            return [u1, 0.0];
        }
        // u2 = −K ξ, ξ2 = x2, ξi = xi / x1^{i−2} (section 3.2).
        let inv = 1.0 / x1;
        let mut scale = 1.0;
        let mut u2 = 0.0;
        for (j, kj) in self.gains.iter().enumerate() {
            if j > 0 {
                scale *= inv;
            }
            u2 -= kj * x[j + 1] * scale;
        }
        if !u2.is_finite() {
            u2 = 0.0;
        }
        [u1, u2]
    }
    fn breakpoints(&self) -> Vec<f64> {
        vec![self.params.t_s]
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::sim::control::chained::metrics::{measure, settling_time};
    use crate::sim::control::chained::simulate_law;

    /// Characteristic polynomial coefficients of `m` (monic, highest power first), Faddeev–LeVerrier.
    pub(crate) fn char_poly(m: &DMatrix<f64>) -> Vec<f64> {
        let n = m.nrows();
        let mut c = vec![1.0];
        let mut mk = DMatrix::zeros(n, n);
        for k in 1..=n {
            mk = m * &mk + DMatrix::identity(n, n) * c[k - 1];
            let ck = -(m * &mk).trace() / k as f64;
            c.push(ck);
        }
        c
    }

    /// Monic polynomial with the given real roots, highest power first.
    pub(crate) fn poly_from_roots(roots: &[f64]) -> Vec<f64> {
        let mut c = vec![1.0];
        for &r in roots {
            let mut next = c.clone();
            next.push(0.0);
            for i in 0..c.len() {
                next[i + 1] -= r * c[i];
            }
            c = next;
        }
        c
    }

    /// Asserts that `A − b Kᵀ` has the eigenvalues `poles` (characteristic polynomial and eigenvalues).
    pub(crate) fn assert_places(a: &DMatrix<f64>, b: &DVector<f64>, k: &DVector<f64>, poles: &[f64]) {
        let cl = a - b * k.transpose();
        let got = char_poly(&cl);
        let want = poly_from_roots(poles);
        for (g, w) in got.iter().zip(&want) {
            assert!((g - w).abs() <= 1e-8 * (1.0 + w.abs()), "char poly {got:?} vs {want:?}");
        }
        let mut eig: Vec<f64> = cl.complex_eigenvalues().iter().map(|z| z.re).collect();
        eig.sort_by(f64::total_cmp);
        let mut p = poles.to_vec();
        p.sort_by(f64::total_cmp);
        for (e, p) in eig.iter().zip(&p) {
            assert!((e - p).abs() < 1e-6, "eigenvalues {eig:?} vs poles {p:?}");
        }
    }

    #[test]
    fn place_poles_assigns_requested_eigenvalues() {
        for n in 3..=6 {
            let (a, b) = sigma_subsystem(n, 1.3);
            let poles = default_poles(n - 1);
            let k = place_poles(&a, &b, &poles).unwrap();
            assert_places(&a, &b, &k, &poles);
        }
        // A generic pair: a double integrator with poles −2, −3 needs K = (6, 5).
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let b = DVector::from_vec(vec![0.0, 1.0]);
        let k = place_poles(&a, &b, &[-2.0, -3.0]).unwrap();
        assert!((k[0] - 6.0).abs() < 1e-12 && (k[1] - 5.0).abs() < 1e-12, "{k}");
    }

    #[test]
    fn place_poles_refuses_an_uncontrollable_pair_and_bad_sizes() {
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 2.0]);
        let b = DVector::from_vec(vec![1.0, 0.0]);
        assert!(matches!(place_poles(&a, &b, &[-1.0, -2.0]), Err(SimError::NoSolution(_))));
        assert!(matches!(place_poles(&a, &b, &[-1.0]), Err(SimError::Dimension(_))));
        let b = DVector::from_vec(vec![1.0, 1.0]);
        assert!(matches!(place_poles(&a, &b, &[-1.0, f64::NAN]), Err(SimError::InvalidParameter { .. })));
    }

    #[test]
    fn subsystem_matches_the_printed_matrix_and_the_derivation() {
        // ξi' = −k ξ(i−1) + (i−2) k ξi, checked against finite differences of the transformation
        // along the chained flow with u1 = −k x1.
        let (n, k) = (5, 0.7);
        let (a, b) = sigma_subsystem(n, k);
        let x = [0.8, -0.3, 0.5, 0.2, -0.4];
        let u2 = 0.37;
        let xi = |x: &[f64]| -> Vec<f64> { (1..n).map(|i| x[i] / x[0].powi(i as i32 - 1)).collect() };
        let mut dx = [0.0; 5];
        crate::sim::model::chained::rhs(&x, -k * x[0], u2, &mut dx);
        let h = 1e-6;
        let xp: Vec<f64> = x.iter().zip(&dx).map(|(x, d)| x + h * d).collect();
        let xm: Vec<f64> = x.iter().zip(&dx).map(|(x, d)| x - h * d).collect();
        let (ip, im, i0) = (xi(&xp), xi(&xm), DVector::from_vec(xi(&x)));
        let pred = &a * &i0 + &b * u2;
        for r in 0..n - 1 {
            let fd = (ip[r] - im[r]) / (2.0 * h);
            assert!((fd - pred[r]).abs() < 1e-6, "row {r}: {fd} vs {}", pred[r]);
        }
        assert_eq!(a[(1, 0)], -k);
        assert_eq!(a[(1, 1)], k);
        assert_eq!(a[(n - 2, n - 2)], (n - 2) as f64 * k);
    }

    #[test]
    fn refuses_a_switch_on_the_singular_set_and_bad_poles() {
        let mut law = SigmaProcess::new(SigmaParams { u1_open: 0.0, ..SigmaParams::default() });
        assert!(matches!(law.start(&[0.0, 0.0, 1.0], 30.0, &mut []), Err(SimError::Singular { .. })));
        let mut law = SigmaProcess::new(SigmaParams { poles: vec![-1.0], ..SigmaParams::default() });
        match law.start(&[0.0, 0.0, 1.0], 30.0, &mut []) {
            Err(SimError::InvalidParameter { name, .. }) => assert_eq!(name, "sigma.poles"),
            other => panic!("{other:?}"),
        }
        let mut law = SigmaProcess::new(SigmaParams { poles: vec![-1.0, 0.5], ..SigmaParams::default() });
        assert!(law.start(&[0.0, 0.0, 1.0], 30.0, &mut []).is_err());
        let mut law = SigmaProcess::new(SigmaParams { k: -1.0, ..SigmaParams::default() });
        match law.start(&[0.0, 0.0, 1.0], 30.0, &mut []) {
            Err(SimError::InvalidParameter { name, .. }) => assert_eq!(name, "sigma.k"),
            other => panic!("{other:?}"),
        }
        assert!(matches!(SigmaProcess::default().start(&[1.0, 0.0], 30.0, &mut []), Err(SimError::Dimension(_))));
    }

    #[test]
    fn literal_start_converges_exponentially_after_the_switch_and_jumps_at_t_s() {
        let mut law = SigmaProcess::default();
        let run = simulate_law(&mut law, &[0.0, 0.0, 1.0], 1e-3, 30.0).unwrap();
        let m = measure(&run, law.id(), &law.label(), law.pure_feedback());
        eprintln!("sigma literal: {m:?}");
        // The switch at t_s = 0.5 (sample 500): u1 jumps from u1_open = 1 to −k x1(t_s) = −0.5.
        let ks = 500;
        assert!((run.t[ks] - 0.5).abs() < 1e-12);
        assert!((run.u1[ks - 1] - 1.0).abs() < 1e-12 && (run.u1[ks] + 0.5).abs() < 1e-9);
        assert!(m.max_jump > 0.5, "{}", m.max_jump);
        // Exponential after t_s: ‖x‖ falls by orders of magnitude, log-linearly.
        let norms = run.norms();
        let at = |t: f64| norms[(t * 1000.0).round() as usize];
        assert!(at(30.0) < 1e-8 * at(0.5), "{} {}", at(30.0), at(0.5));
        let rate1 = (at(20.0) / at(10.0)).ln() / 10.0;
        let rate2 = (at(30.0) / at(20.0)).ln() / 10.0;
        assert!(rate1 < -0.5 && rate2 < -0.5, "{rate1} {rate2}");
        assert!(settling_time(&run.t, &norms, 0.02).unwrap() < 15.0);
    }

    #[test]
    fn physical_start_converges_too() {
        // (4.1.1) state (0, 0, 1) is the chained state (0, 1, 0).
        let x0 = Coords::Chained.from_reordered(&[0.0, 0.0, 1.0]);
        assert_eq!(x0, vec![0.0, 1.0, 0.0]);
        let mut law = SigmaProcess::default();
        let run = simulate_law(&mut law, &x0, 1e-3, 30.0).unwrap();
        let m = measure(&run, law.id(), &law.label(), law.pure_feedback());
        eprintln!("sigma physical: {m:?}");
        assert!(m.settling_time_2pct.unwrap() < 15.0);
        assert!(m.max_jump > 0.5);
    }

    #[test]
    fn higher_order_chain_converges() {
        let mut law = SigmaProcess::default();
        let run = simulate_law(&mut law, &[0.3, -0.2, 0.4, 1.0, -0.5], 1e-3, 30.0).unwrap();
        assert!(run.norms().last().unwrap() < &1e-6);
    }
}
