//! Lie brackets and controllability (chapter 2), integrability of constraints (section 1.1).
//!
//! Everything symbolic is exact ([`Expr`] derivatives); ranks are taken numerically at a point.
//!
//! # Two integrability tests
//!
//! * [`check_1_1_3`] is the test printed as (1.1.3): is each constraint row a_i^T(q) itself the
//!   gradient of a function (∂A_ij/∂q_k = ∂A_ik/∂q_j)? That is an *exactness* test. Its failure
//!   does **not** prove nonholonomy: the holonomic constraint ẋ = 0 written as (1 + y²) ẋ = 0
//!   fails it, because an integrating factor is missing (see the test
//!   `exactness_failure_is_not_nonholonomy`).
//! * [`frobenius_nonholonomic`] is the correct test (Frobenius' theorem): the constraints are
//!   integrable exactly when the distribution Δ = span{g_j} of allowed motions is involutive,
//!   i.e. brackets add no new directions. When the involutive closure fills ℝⁿ the system is
//!   controllable (Chow, Theorem 1), see [`closure_rank`].

use crate::sim::math::expr::{eval_vec, jacobian, Expr, ExprVec};
use crate::sim::math::linalg;
use crate::sim::math::ode::Rk4;
use crate::sim::SimError;

/// Relative tolerance of the numerical ranks taken in this module.
pub const RANK_TOL: f64 = 1e-9;

/// Lie bracket, Definition 2: [f, g] = (∂g/∂q) f − (∂f/∂q) g, exact and simplified.
///
/// q has as many components as the longer of `f`, `g`; a missing component counts as 0.
/// Variables with an index beyond that are treated as constant parameters.
pub fn bracket(f: &[Expr], g: &[Expr]) -> ExprVec {
    let n = f.len().max(g.len());
    let comp = |v: &[Expr], j: usize| v.get(j).cloned().unwrap_or_else(Expr::zero);
    (0..n)
        .map(|i| {
            let fi = comp(f, i);
            let gi = comp(g, i);
            let mut acc = Expr::zero();
            for j in 0..n {
                let fj = comp(f, j);
                let gj = comp(g, j);
                if !fj.is_zero() && gi.depends_on(j) {
                    acc = acc.add(gi.diff(j).mul(fj));
                }
                if !gj.is_zero() && fi.depends_on(j) {
                    acc = acc.sub(fi.diff(j).mul(gj));
                }
            }
            acc
        })
        .collect()
}

/// The involutive closure of a distribution at a point (Definition 6, Theorem 1).
#[derive(Debug, Clone, PartialEq)]
pub struct ClosureReport {
    /// Rank at q of the generators and all brackets up to the requested length.
    pub rank: usize,
    /// Dimension n of the configuration space (the length of q).
    pub dim: usize,
    /// Smallest bracket length at which the rank reached `dim` (None when it did not).
    pub degree_of_nonholonomy: Option<usize>,
    /// The fields that raised the rank, in order, labelled (`"g1"`, `"[g1,g2]"`, …), valued at q.
    pub fields: Vec<(String, Vec<f64>)>,
}

impl ClosureReport {
    /// True when the closure spans ℝⁿ at q (Chow's condition, Theorem 1, at this point).
    pub fn spans(&self) -> bool {
        self.rank == self.dim
    }
}

/// Values of `v` at q, padded/truncated to `dim`; `None` when a value is not finite.
fn values_at(v: &[Expr], q: &[f64]) -> Option<Vec<f64>> {
    let mut vals = eval_vec(v, q);
    vals.resize(q.len(), 0.0);
    vals.iter().all(|x| x.is_finite()).then_some(vals)
}

/// True when every component is the constant 0.
fn is_zero_field(v: &[Expr]) -> bool {
    v.iter().all(Expr::is_zero)
}

/// True when `v` equals `w` or `−w` structurally.
fn same_up_to_sign(v: &[Expr], w: &[Expr]) -> bool {
    v == w || (v.len() == w.len() && v.iter().zip(w).all(|(a, b)| *a == b.clone().neg()))
}

/// Rank at `q` of the involutive closure of span{`fields`} (Theorem 1, Chow), by brackets of
/// increasing length up to `max_depth` (1 = the generators alone).
///
/// Brackets are right-nested, [g_i, [g_j, [… , g_k]]], which span the generated Lie algebra
/// (Jacobi identity). Brackets that vanish identically or repeat an earlier one up to sign are
/// dropped; the search stops once the rank equals the dimension. A field whose value at q is
/// not finite (q off the field's domain) does not count. The degree of nonholonomy is the
/// bracket length at which the rank first reached n — for the chained form (1.3.1) of order n
/// it is n − 1 (section 2.3).
pub fn closure_rank(fields: &[ExprVec], q: &[f64], max_depth: usize) -> ClosureReport {
    let dim = q.len();
    let mut report = ClosureReport { rank: 0, dim, degree_of_nonholonomy: None, fields: Vec::new() };
    let mut basis: Vec<Vec<f64>> = Vec::new();
    let mut seen: Vec<ExprVec> = Vec::new();
    let mut last_raise = 0;

    let mut consider = |label: String, field: &ExprVec, depth: usize, report: &mut ClosureReport| {
        if report.rank >= dim {
            return;
        }
        if let Some(vals) = values_at(field, q) {
            basis.push(vals.clone());
            let r = linalg::rank(&basis, RANK_TOL);
            if r > report.rank {
                report.rank = r;
                report.fields.push((label, vals));
                last_raise = depth;
            } else {
                basis.pop();
            }
        }
    };

    let generators: Vec<(String, ExprVec)> =
        fields.iter().enumerate().map(|(i, g)| (format!("g{}", i + 1), g.clone())).collect();
    for (label, g) in &generators {
        consider(label.clone(), g, 1, &mut report);
        seen.push(g.clone());
    }
    let mut level = generators.clone();
    for depth in 2..=max_depth {
        if report.rank >= dim || level.is_empty() {
            break;
        }
        let mut next = Vec::new();
        for (i, (gl, g)) in generators.iter().enumerate() {
            for (j, (bl, b)) in level.iter().enumerate() {
                // At length 2, [g_i, g_j] for i < j only (skew symmetry, [g, g] = 0).
                if depth == 2 && j <= i {
                    continue;
                }
                let br = bracket(g, b);
                if is_zero_field(&br) || seen.iter().any(|s| same_up_to_sign(s, &br)) {
                    continue;
                }
                let label = format!("[{gl},{bl}]");
                consider(label.clone(), &br, depth, &mut report);
                seen.push(br.clone());
                next.push((label, br));
            }
        }
        level = next;
    }
    if report.rank == dim && dim > 0 {
        report.degree_of_nonholonomy = Some(last_raise);
    }
    report
}

/// True when span{`fields`} is not involutive at q (Frobenius): some bracket [g_i, g_j] leaves
/// the span, so the constraints cannot be integrated to geometric ones — the system is
/// nonholonomic.
///
/// Compares the rank at q of {g_i, [g_i, g_j]} with the rank of {g_i} (the number of fields
/// where they are independent). Unlike [`check_1_1_3`], which only tests whether each constraint
/// row is an exact gradient, this test is independent of how the constraints are written.
pub fn frobenius_nonholonomic(fields: &[ExprVec], q: &[f64]) -> bool {
    let vals: Vec<Vec<f64>> = fields.iter().filter_map(|g| values_at(g, q)).collect();
    let base = linalg::rank(&vals, RANK_TOL);
    closure_rank(fields, q, 2).rank > base
}

/// The chained vector fields of (1.3.1) for order n: g1 = [1, 0, x2, …, x_{n−1}]ᵀ, g2 = e2.
pub(crate) fn chained_fields(n: usize) -> (ExprVec, ExprVec) {
    let g1 = (0..n)
        .map(|i| match i {
            0 => Expr::one(),
            1 => Expr::zero(),
            _ => Expr::Var(i - 1),
        })
        .collect();
    let g2 = (0..n).map(|i| if i == 1 { Expr::one() } else { Expr::zero() }).collect();
    (g1, g2)
}

/// ad^k_{g1} g2 of the chained system (1.3.1), section 2.3 (k = 0 gives g2).
///
/// Derived here: [g1, g2] = −(∂g1/∂x2) = −e3, and since g1 is linear with ∂g1/∂x_j = e_{j+1},
/// [g1, c·e_j] = −c·e_{j+1}. Hence ad^k_{g1} g2 = (−1)^k e_{k+2} (1-based entry k + 2) for
/// k = 1, …, n − 2, and 0 for k > n − 2. The text's "(−1)_k, k-th entry" is this vector with
/// the sign (−1)^k sitting at entry k + 2, not at entry k.
pub fn ad_chained(n: usize, k: usize) -> ExprVec {
    let (g1, g2) = chained_fields(n);
    let mut v = g2;
    for _ in 0..k {
        v = bracket(&g1, &v);
    }
    v
}

/// The four-leg flow of Fig. 2.1 and its second-order prediction (2.2.1).
#[derive(Debug, Clone, PartialEq)]
pub struct BracketMotion {
    /// Sample times, from 0 to 4ε.
    pub t: Vec<f64>,
    /// State at each sample time.
    pub path: Vec<Vec<f64>>,
    /// q(4ε) − q(0).
    pub net_displacement: Vec<f64>,
    /// ε² \[g1, g2\](q0), the prediction of (2.2.1).
    pub prediction: Vec<f64>,
}

/// Flows g1, g2, −g1, −g2 for time ε each from q0 (section 2.2, Fig. 2.1), with fixed-step RK4.
///
/// Each leg takes ⌈ε/dt⌉ equal steps (so steps are ≤ dt). The net displacement agrees with
/// ε²\[g1, g2\](q0) up to O(ε³), (2.2.1).
///
/// Errors: [`SimError::InvalidParameter`] for ε or dt not finite and positive;
/// [`SimError::Dimension`] when the fields and q0 disagree in length or use a variable beyond
/// q0; [`SimError::Diverged`] when the state becomes non-finite.
pub fn bracket_motion(g1: &[Expr], g2: &[Expr], q0: &[f64], eps: f64, dt: f64) -> Result<BracketMotion, SimError> {
    if !(eps.is_finite() && eps > 0.0) {
        return Err(SimError::invalid("eps", "a finite ε > 0", eps));
    }
    if !(dt.is_finite() && dt > 0.0) {
        return Err(SimError::invalid("dt", "a finite step dt > 0", dt));
    }
    let n = q0.len();
    if g1.len() != n || g2.len() != n {
        return Err(SimError::Dimension(format!(
            "bracket_motion: q0 has {n} components but g1 has {} and g2 has {}",
            g1.len(),
            g2.len()
        )));
    }
    if let Some(v) = g1.iter().chain(g2).filter_map(Expr::max_var).max().filter(|&v| v >= n) {
        return Err(SimError::Dimension(format!("bracket_motion: a field uses q{v} but the state has {n} components")));
    }
    if q0.iter().any(|v| !v.is_finite()) {
        return Err(SimError::invalid("q0", "a finite state", format!("{q0:?}")));
    }
    let steps_f = (eps / dt).ceil();
    if steps_f > 1e8 {
        return Err(SimError::invalid("dt", "at most 1e8 steps per leg (ε/dt)", dt));
    }
    let steps = (steps_f as usize).max(1);
    let h = eps / steps as f64;

    let mut q = q0.to_vec();
    let mut rk = Rk4::new(n);
    let mut t = vec![0.0];
    let mut path = vec![q.clone()];
    let legs: [(&[Expr], f64); 4] = [(g1, 1.0), (g2, 1.0), (g1, -1.0), (g2, -1.0)];
    for (leg, (g, sign)) in legs.iter().enumerate() {
        let mut f = |_t: f64, x: &[f64], dx: &mut [f64]| {
            for (d, e) in dx.iter_mut().zip(g.iter()) {
                *d = sign * e.eval(x);
            }
        };
        for k in 0..steps {
            let t0 = leg as f64 * eps + k as f64 * h;
            rk.step(&mut f, t0, &mut q, h);
            if q.iter().any(|v| !v.is_finite()) {
                return Err(SimError::Diverged { t: t0 + h, what: format!("bracket motion, leg {}", leg + 1) });
            }
            t.push(leg as f64 * eps + (k + 1) as f64 * h);
            path.push(q.clone());
        }
    }
    let net_displacement: Vec<f64> = q.iter().zip(q0).map(|(a, b)| a - b).collect();
    let prediction: Vec<f64> = eval_vec(&bracket(g1, g2), q0).iter().map(|v| eps * eps * v).collect();
    Ok(BracketMotion { t, path, net_displacement, prediction })
}

/// Result of the exactness test (1.1.3) at a point.
#[derive(Debug, Clone, PartialEq)]
pub struct IntegrabilityReport {
    /// True when ∂A_ij/∂q_k = ∂A_ik/∂q_j holds at q for every row i and all j, k.
    pub holds: bool,
    /// Largest |∂A_ij/∂q_k − ∂A_ik/∂q_j| at q.
    pub max_asymmetry: f64,
    /// (i, j, k) of the largest asymmetry (zero-based), when one is nonzero.
    pub worst: Option<(usize, usize, usize)>,
}

/// Test (1.1.3) at q: ∂A_ij/∂q_k = ∂A_ik/∂q_j for each row i of Aᵀ (`a_t[i]` = a_iᵀ(q)).
///
/// This says whether each row is the gradient of a function h_i, (1.1.2). The text reads a
/// failure as "nonholonomic"; strictly it only shows the row is not exact as written (an
/// integrating factor may exist). Use [`frobenius_nonholonomic`] for the real test. The
/// test holds when the largest asymmetry is ≤ 1e-9 · max(1, largest partial derivative).
pub fn check_1_1_3(a_t: &[Vec<Expr>], q: &[f64]) -> IntegrabilityReport {
    let mut max_asym = 0.0_f64;
    let mut scale = 1.0_f64;
    let mut worst = None;
    let mut finite = true;
    for (i, row) in a_t.iter().enumerate() {
        let n = row.len();
        let jac = jacobian(row, n);
        for j in 0..n {
            for k in (j + 1)..n {
                let djk = jac[j][k].eval(q);
                let dkj = jac[k][j].eval(q);
                if !(djk.is_finite() && dkj.is_finite()) {
                    finite = false;
                    continue;
                }
                scale = scale.max(djk.abs()).max(dkj.abs());
                let asym = (djk - dkj).abs();
                if asym > max_asym {
                    max_asym = asym;
                    worst = Some((i, j, k));
                }
            }
        }
    }
    IntegrabilityReport { holds: finite && max_asym <= 1e-9 * scale, max_asymmetry: max_asym, worst }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::math::expr::var;

    fn unicycle() -> (ExprVec, ExprVec) {
        let th = var(2);
        (vec![th.clone().cos(), th.sin(), Expr::zero()], vec![Expr::zero(), Expr::zero(), Expr::one()])
    }

    /// Rear-drive car (1.2.2) with l = 0.8.
    fn car() -> (ExprVec, ExprVec) {
        let (th, ph) = (var(2), var(3));
        (
            vec![th.clone().cos(), th.sin(), ph.tan() / 0.8, Expr::zero()],
            vec![Expr::zero(), Expr::zero(), Expr::zero(), Expr::one()],
        )
    }

    fn num_bracket(f: &[Expr], g: &[Expr], q: &[f64]) -> Vec<f64> {
        // (∂g/∂q) f − (∂f/∂q) g by central differences.
        let n = q.len();
        let h = 1e-6;
        let fq = eval_vec(f, q);
        let gq = eval_vec(g, q);
        let mut out = vec![0.0; n];
        for j in 0..n {
            let mut qp = q.to_vec();
            let mut qm = q.to_vec();
            qp[j] += h;
            qm[j] -= h;
            let dg: Vec<f64> =
                eval_vec(g, &qp).iter().zip(eval_vec(g, &qm)).map(|(a, b)| (a - b) / (2.0 * h)).collect();
            let df: Vec<f64> =
                eval_vec(f, &qp).iter().zip(eval_vec(f, &qm)).map(|(a, b)| (a - b) / (2.0 * h)).collect();
            for ((o, a), b) in out.iter_mut().zip(&dg).zip(&df) {
                *o += a * fq[j] - b * gq[j];
            }
        }
        out
    }

    #[test]
    fn unicycle_bracket_is_sideways() {
        let (g1, g2) = unicycle();
        let b = bracket(&g1, &g2);
        let q = [0.3, -1.0, 0.7];
        let v = eval_vec(&b, &q);
        // [g1, g2] = (sin θ, −cos θ, 0).
        assert!((v[0] - 0.7f64.sin()).abs() < 1e-15 && (v[1] + 0.7f64.cos()).abs() < 1e-15 && v[2] == 0.0);
    }

    #[test]
    fn brackets_match_finite_differences_and_identities() {
        let (g1, g2) = car();
        let q = [0.1, 0.2, 0.4, -0.3];
        let b12 = bracket(&g1, &g2);
        let num = num_bracket(&g1, &g2, &q);
        for (a, b) in eval_vec(&b12, &q).iter().zip(&num) {
            assert!((a - b).abs() < 1e-7, "{a} vs {b}");
        }
        // Skew symmetry and the Jacobi identity, evaluated.
        let b21 = bracket(&g2, &g1);
        for (a, b) in eval_vec(&b12, &q).iter().zip(eval_vec(&b21, &q)) {
            assert!((a + b).abs() < 1e-14);
        }
        let h = b12.clone();
        let j1 = bracket(&g1, &bracket(&g2, &h));
        let j2 = bracket(&h, &bracket(&g1, &g2));
        let j3 = bracket(&g2, &bracket(&h, &g1));
        for ((a, b), c) in j1.iter().zip(&j2).zip(&j3) {
            let s = a.eval(&q) + b.eval(&q) + c.eval(&q);
            assert!(s.abs() < 1e-12, "Jacobi identity: {s}");
        }
    }

    #[test]
    fn ad_chained_is_signed_unit_vector() {
        for n in 3..=8 {
            for k in 1..=(n - 2) {
                let v = ad_chained(n, k);
                assert_eq!(v.len(), n);
                for (i, e) in v.iter().enumerate() {
                    // Zero-based index k + 1 is the 1-based entry k + 2.
                    let expected = if i == k + 1 {
                        if k % 2 == 0 {
                            1.0
                        } else {
                            -1.0
                        }
                    } else {
                        0.0
                    };
                    assert_eq!(e.as_const(), Some(expected), "n={n} k={k} entry {i}: {e}");
                }
            }
            assert!(ad_chained(n, n - 1).iter().all(Expr::is_zero));
        }
    }

    #[test]
    fn chained_degree_of_nonholonomy_is_n_minus_1() {
        for n in 3..=8 {
            let g1: ExprVec = (0..n)
                .map(|i| {
                    if i == 0 {
                        Expr::one()
                    } else if i == 1 {
                        Expr::zero()
                    } else {
                        var(i - 1)
                    }
                })
                .collect();
            let g2: ExprVec = (0..n).map(|i| if i == 1 { Expr::one() } else { Expr::zero() }).collect();
            let q: Vec<f64> = (0..n).map(|i| 0.1 * i as f64 - 0.2).collect();
            let r = closure_rank(&[g1.clone(), g2.clone()], &q, n + 2);
            assert_eq!(r.rank, n);
            assert_eq!(r.degree_of_nonholonomy, Some(n - 1), "n = {n}");
            assert_eq!(r.fields.len(), n);
            assert_eq!(r.fields[2].0, "[g1,g2]");
            if n >= 4 {
                assert_eq!(r.fields[3].0, "[g1,[g1,g2]]");
            }
            // Too shallow a search does not reach the dimension.
            let short = closure_rank(&[g1, g2], &q, n - 2);
            assert_eq!(short.rank, n - 1);
            assert_eq!(short.degree_of_nonholonomy, None);
        }
    }

    #[test]
    fn car_and_unicycle_closures_span() {
        let (g1, g2) = unicycle();
        let r = closure_rank(&[g1, g2], &[0.0, 0.0, 0.4], 5);
        assert_eq!((r.rank, r.degree_of_nonholonomy), (3, Some(2)));
        let (g1, g2) = car();
        let r = closure_rank(&[g1, g2], &[0.0, 0.0, 0.4, 0.2], 5);
        assert_eq!((r.rank, r.degree_of_nonholonomy), (4, Some(3)));
    }

    #[test]
    fn involutive_distribution_has_no_new_directions() {
        // span{e1, e2} in R^3 is involutive: holonomic (z = const).
        let e1 = vec![Expr::one(), Expr::zero(), Expr::zero()];
        let e2 = vec![Expr::zero(), Expr::one(), Expr::zero()];
        let r = closure_rank(&[e1.clone(), e2.clone()], &[0.1, 0.2, 0.3], 4);
        assert_eq!(r.rank, 2);
        assert_eq!(r.degree_of_nonholonomy, None);
        assert!(!frobenius_nonholonomic(&[e1, e2], &[0.1, 0.2, 0.3]));
    }

    fn error_norm(m: &BracketMotion) -> f64 {
        m.net_displacement.iter().zip(&m.prediction).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt()
    }

    #[test]
    fn bracket_motion_error_is_third_order() {
        for (g1, g2, q0) in
            [(unicycle().0, unicycle().1, vec![0.2, -0.1, 0.6]), (car().0, car().1, vec![0.0, 0.3, 0.5, 0.25])]
        {
            let eps = 0.04;
            let a = bracket_motion(&g1, &g2, &q0, eps, eps / 200.0).unwrap();
            let b = bracket_motion(&g1, &g2, &q0, eps / 2.0, eps / 400.0).unwrap();
            let ratio = error_norm(&a) / error_norm(&b);
            assert!((ratio - 8.0).abs() < 0.8, "ratio {ratio}");
            // The prediction is the dominant part of the motion.
            let pn: f64 = a.prediction.iter().map(|v| v * v).sum::<f64>().sqrt();
            assert!(error_norm(&a) < 0.1 * pn);
            assert_eq!(a.t.len(), 4 * 200 + 1);
            assert_eq!(a.path.len(), a.t.len());
            assert!((a.t.last().copied().unwrap() - 4.0 * eps).abs() < 1e-15);
        }
    }

    #[test]
    fn bracket_motion_rejects_bad_eps_and_dimensions() {
        let (g1, g2) = unicycle();
        let q0 = [0.0, 0.0, 0.0];
        for eps in [0.0, -0.1, f64::NAN, f64::INFINITY] {
            assert!(matches!(bracket_motion(&g1, &g2, &q0, eps, 0.01), Err(SimError::InvalidParameter { .. })));
        }
        assert!(matches!(bracket_motion(&g1, &g2, &q0, 0.1, 0.0), Err(SimError::InvalidParameter { .. })));
        assert!(matches!(bracket_motion(&g1, &g2, &[0.0, 0.0], 0.1, 0.01), Err(SimError::Dimension(_))));
        // A step larger than ε still gives one step per leg.
        let m = bracket_motion(&g1, &g2, &q0, 0.1, 1.0).unwrap();
        assert_eq!(m.t.len(), 5);
    }

    #[test]
    fn gradient_rows_pass_1_1_3() {
        // a^T = ∇(x y + sin z) = (y, x, cos z) is exact.
        let row = vec![var(1), var(0), var(2).cos()];
        let r = check_1_1_3(&[row], &[0.3, 0.4, 0.5]);
        assert!(r.holds && r.max_asymmetry < 1e-15 && r.worst.is_none());
    }

    #[test]
    fn exactness_failure_is_not_nonholonomy() {
        // (1 + y²) ẋ = 0 is the holonomic constraint x = const written with a factor.
        let row = vec![Expr::one().add(var(1).powi(2)), Expr::zero(), Expr::zero()];
        let q = [0.1, 0.7, -0.2];
        let r = check_1_1_3(&[row], &q);
        assert!(!r.holds);
        assert_eq!(r.worst, Some((0, 0, 1)));
        assert!((r.max_asymmetry - 1.4).abs() < 1e-12);
        // Its allowed motions span{e2, e3} are involutive: not nonholonomic.
        let e2 = vec![Expr::zero(), Expr::one(), Expr::zero()];
        let e3 = vec![Expr::zero(), Expr::zero(), Expr::one()];
        assert!(!frobenius_nonholonomic(&[e2, e3], &q));
    }

    #[test]
    fn unicycle_constraint_fails_1_1_3_and_is_nonholonomic() {
        let th = var(2);
        let row = vec![th.clone().sin().neg(), th.cos(), Expr::zero()];
        let q = [0.0, 0.0, 0.9];
        assert!(!check_1_1_3(&[row], &q).holds);
        let (g1, g2) = unicycle();
        assert!(frobenius_nonholonomic(&[g1, g2], &q));
    }
}
