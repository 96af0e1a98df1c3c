//! Dense linear algebra on `Vec<Vec<f64>>` rows: numerical rank and guarded linear solves.

use nalgebra::DMatrix;

use crate::sim::SimError;

/// Smallest reciprocal condition number (1-norm) that [`solve`] accepts.
pub const MIN_RCOND: f64 = 1e-12;

/// Builds a matrix from rows; short rows are padded with zeros to the longest row.
fn matrix_from_rows(rows: &[Vec<f64>]) -> DMatrix<f64> {
    let ncols = rows.iter().map(Vec::len).max().unwrap_or(0);
    DMatrix::from_fn(rows.len(), ncols, |i, j| rows[i].get(j).copied().unwrap_or(0.0))
}

/// Numerical rank: the number of singular values above `tol · σ_max` (relative tolerance).
///
/// Rows shorter than the longest are padded with zeros. An empty or all-zero matrix has rank 0;
/// a matrix with a non-finite entry also reports 0 (its rank is undefined).
pub fn rank(rows: &[Vec<f64>], tol: f64) -> usize {
    let m = matrix_from_rows(rows);
    if m.is_empty() || m.iter().any(|v| !v.is_finite()) {
        return 0;
    }
    let sv = m.singular_values();
    let smax = sv.iter().copied().fold(0.0_f64, f64::max);
    if smax == 0.0 {
        return 0;
    }
    let tol = tol.abs().max(f64::EPSILON);
    sv.iter().filter(|&&s| s > tol * smax).count()
}

/// Matrix 1-norm (largest absolute column sum).
fn norm1(m: &DMatrix<f64>) -> f64 {
    m.column_iter().map(|c| c.iter().map(|v| v.abs()).sum::<f64>()).fold(0.0, f64::max)
}

/// Reciprocal condition number 1/(‖A‖₁‖A⁻¹‖₁) of a square matrix; 0 when singular or not square.
pub fn rcond(a: &[Vec<f64>]) -> f64 {
    let m = matrix_from_rows(a);
    if m.nrows() != m.ncols() || m.is_empty() || m.iter().any(|v| !v.is_finite()) {
        return 0.0;
    }
    let n1 = norm1(&m);
    match m.lu().try_inverse() {
        Some(inv) if n1 > 0.0 => {
            let ni = norm1(&inv);
            if ni.is_finite() && ni > 0.0 {
                1.0 / (n1 * ni)
            } else {
                0.0
            }
        }
        _ => 0.0,
    }
}

/// Solves `A x = b` by LU with partial pivoting.
///
/// Errors: [`SimError::Dimension`] when `A` is not square or `b` does not match;
/// [`SimError::NoSolution`] when `A` is singular or ill-conditioned (reciprocal condition
/// number below [`MIN_RCOND`]) or an entry is not finite.
pub fn solve(a: &[Vec<f64>], b: &[f64]) -> Result<Vec<f64>, SimError> {
    let n = a.len();
    if let Some((i, row)) = a.iter().enumerate().find(|(_, r)| r.len() != n) {
        return Err(SimError::Dimension(format!(
            "solve needs a square matrix: {n} rows but row {i} has {} entries",
            row.len()
        )));
    }
    if b.len() != n {
        return Err(SimError::Dimension(format!(
            "solve: matrix is {n}×{n} but the right side has {} entries",
            b.len()
        )));
    }
    if n == 0 {
        return Ok(Vec::new());
    }
    if a.iter().flatten().chain(b).any(|v| !v.is_finite()) {
        return Err(SimError::NoSolution("solve: the linear system has a non-finite entry".into()));
    }
    let rc = rcond(a);
    if rc < MIN_RCOND {
        return Err(SimError::NoSolution(format!(
            "the {n}×{n} matrix is singular or ill-conditioned (reciprocal condition {rc:.3e} < {MIN_RCOND:e})"
        )));
    }
    let m = matrix_from_rows(a);
    let rhs = nalgebra::DVector::from_column_slice(b);
    match m.lu().solve(&rhs) {
        Some(x) if x.iter().all(|v| v.is_finite()) => Ok(x.iter().copied().collect()),
        _ => Err(SimError::NoSolution(format!("the {n}×{n} matrix is singular (LU failed)"))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rank_counts_independent_rows() {
        assert_eq!(rank(&[vec![1.0, 0.0, 0.0], vec![0.0, 1.0, 0.0]], 1e-9), 2);
        assert_eq!(rank(&[vec![1.0, 2.0, 3.0], vec![2.0, 4.0, 6.0]], 1e-9), 1);
        assert_eq!(rank(&[vec![0.0, 0.0]], 1e-9), 0);
        assert_eq!(rank(&[], 1e-9), 0);
        // Relative tolerance: scaling does not change the rank.
        assert_eq!(rank(&[vec![1e-20, 0.0], vec![0.0, 2e-20]], 1e-9), 2);
        // A tiny perturbation below the tolerance does not count.
        assert_eq!(rank(&[vec![1.0, 1.0], vec![1.0, 1.0 + 1e-14]], 1e-9), 1);
        assert_eq!(rank(&[vec![f64::NAN, 1.0]], 1e-9), 0);
    }

    #[test]
    fn solve_recovers_known_solution() {
        let a = vec![vec![4.0, 1.0, 0.0], vec![1.0, 3.0, 1.0], vec![0.0, 1.0, 2.0]];
        let x_true = [1.0, -2.0, 0.5];
        let b: Vec<f64> = a.iter().map(|r| r.iter().zip(&x_true).map(|(p, q)| p * q).sum()).collect();
        let x = solve(&a, &b).unwrap();
        for (u, v) in x.iter().zip(&x_true) {
            assert!((u - v).abs() < 1e-12);
        }
    }

    #[test]
    fn singular_and_ill_conditioned_systems_are_errors() {
        let sing = vec![vec![1.0, 2.0], vec![2.0, 4.0]];
        assert!(matches!(solve(&sing, &[1.0, 2.0]), Err(SimError::NoSolution(_))));
        let ill = vec![vec![1.0, 1.0], vec![1.0, 1.0 + 1e-15]];
        match solve(&ill, &[1.0, 2.0]) {
            Err(SimError::NoSolution(msg)) => assert!(msg.contains("ill-conditioned"), "{msg}"),
            other => panic!("expected NoSolution, got {other:?}"),
        }
        assert!(matches!(solve(&[vec![1.0, 2.0]], &[1.0]), Err(SimError::Dimension(_))));
        assert!(matches!(solve(&[vec![1.0]], &[1.0, 2.0]), Err(SimError::Dimension(_))));
        assert!(rcond(&sing) == 0.0 || rcond(&sing) < 1e-15);
        assert!((rcond(&[vec![2.0, 0.0], vec![0.0, 2.0]]) - 1.0).abs() < 1e-12);
    }
}
