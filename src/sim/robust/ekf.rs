//! A small extended Kalman filter on fixed-size matrices ([`Ekf`]), its normalised estimation
//! error squared ([`Ekf::nees`]) and the two-sided χ² bounds that judge it ([`chi2_bounds`]).
//!
//! Predict: `x ← f(x)`, `P ← F P Fᵀ + Q` with `F = ∂f/∂x` at the prior estimate (Simon, *Optimal
//! State Estimation*, 2006, §13.2, the discrete-time EKF). Update with `z = h(x) + v`,
//! `v ~ N(0, R)`: `K = P Hᵀ (H P Hᵀ + R)⁻¹`, `x ← x + K (z − h(x))`, and the covariance in
//! Joseph's form `P ← (I − K H) P (I − K H)ᵀ + K R Kᵀ`, which stays symmetric and positive
//! definite in floating point (Simon, eq. 5.19). A filter is *consistent* when the NEES
//! `ε = (x − x̂)ᵀ P⁻¹ (x − x̂)` of the truth x is χ²-distributed with n degrees of freedom (Bar-Shalom,
//! Li & Kirubarajan, *Estimation with Applications to Tracking and Navigation*, 2001, §5.4.2).

use nalgebra::{SMatrix, SVector};

/// An extended Kalman filter with `N` states.
#[derive(Debug, Clone, PartialEq)]
pub struct Ekf<const N: usize> {
    /// The estimate x̂.
    pub x: SVector<f64, N>,
    /// Its covariance P.
    pub p: SMatrix<f64, N, N>,
}

impl<const N: usize> Ekf<N> {
    /// A filter at `x0` with covariance `p0`.
    pub fn new(x0: SVector<f64, N>, p0: SMatrix<f64, N, N>) -> Self {
        Ekf { x: x0, p: p0 }
    }

    /// The prediction step to `x_next = f(x̂)` with the Jacobian `f_x` at x̂ and process noise `q`.
    pub fn predict(&mut self, x_next: SVector<f64, N>, f_x: &SMatrix<f64, N, N>, q: &SMatrix<f64, N, N>) {
        self.x = x_next;
        self.p = f_x * self.p * f_x.transpose() + q;
    }

    /// [`Ekf::predict`] for a Jacobian `F = I + Σ g e_i e_jᵀ` given by its entries off the
    /// identity `(i, j, g)` (at most one per (i, j)): `P ← F P Fᵀ + Q` as row operations on P
    /// (`A = F P`: row i gains g · row j) then the same on the columns of A (`A Fᵀ`), O(N · entries)
    /// instead of the 2N³ of the two products. A vehicle's Jacobian over one short step is such a
    /// matrix (a few rates times dt). Agrees with [`Ekf::predict`] to rounding (tested).
    pub fn predict_near_identity(
        &mut self,
        x_next: SVector<f64, N>,
        f_off: &[(usize, usize, f64)],
        q: &SMatrix<f64, N, N>,
    ) {
        self.propagate_near_identity(x_next, f_off);
        self.p += q;
    }

    /// [`Ekf::predict_near_identity`] without the process noise: `P ← F P Fᵀ` (the caller adds
    /// a sparse Q to [`Ekf::p`] itself).
    pub fn propagate_near_identity(&mut self, x_next: SVector<f64, N>, f_off: &[(usize, usize, f64)]) {
        self.x = x_next;
        let p = self.p;
        let mut a = p;
        for &(i, j, g) in f_off {
            for c in 0..N {
                a[(i, c)] += g * p[(j, c)];
            }
        }
        let mut b = a;
        for &(i, j, g) in f_off {
            for r in 0..N {
                b[(r, i)] += g * a[(r, j)];
            }
        }
        self.p = b;
    }

    /// The update with a measurement `z` of size `M`, its prediction `h(x̂)`, the Jacobian `h_x` and
    /// the noise covariance `r`; the innovation `z − h(x̂)` is `innovation` (the caller wraps
    /// angles). False (and nothing changed) when `H P Hᵀ + R` is singular.
    pub fn update<const M: usize>(
        &mut self,
        innovation: SVector<f64, M>,
        h_x: &SMatrix<f64, M, N>,
        r: &SMatrix<f64, M, M>,
    ) -> bool {
        let s = h_x * self.p * h_x.transpose() + r;
        let Some(s_inv) = s.try_inverse() else { return false };
        let k = self.p * h_x.transpose() * s_inv;
        self.x += k * innovation;
        let i_kh = SMatrix::<f64, N, N>::identity() - k * h_x;
        self.p = i_kh * self.p * i_kh.transpose() + k * r * k.transpose();
        true
    }

    /// [`Ekf::update`] for a measurement of state `i` alone (`H = e_iᵀ`), in O(N²): with
    /// `s = P_ii + r`, `k = P e_i / s`, Joseph's form is `P − k (P e_i)ᵀ − (P e_i) kᵀ + s k kᵀ`.
    /// Agrees with [`Ekf::update`] to rounding (tested). False when `s` is not positive.
    pub fn update_state(&mut self, i: usize, innovation: f64, r: f64) -> bool {
        let s = self.p[(i, i)] + r;
        if !(s > 0.0 && s.is_finite()) {
            return false;
        }
        let pc: [f64; N] = self.p.column(i).into_owned().into();
        let k: [f64; N] = std::array::from_fn(|j| pc[j] / s);
        for (j, kj) in k.iter().enumerate() {
            self.x[j] += kj * innovation;
        }
        // P_ab += s k_a k_b − k_a pc_b − pc_a k_b, entry by entry (no temporaries): the update is
        // symmetric in a and b, so the lower triangle is computed and mirrored.
        for b in 0..N {
            for a in b..N {
                let d = s * k[a] * k[b] - k[a] * pc[b] - pc[a] * k[b];
                self.p[(a, b)] += d;
                if a != b {
                    self.p[(b, a)] += d;
                }
            }
        }
        true
    }

    /// The NEES of `truth` against the estimate, `(x − x̂)ᵀ P⁻¹ (x − x̂)` (∞ when P is not
    /// positive definite). With `P = L Lᵀ` (Cholesky) it is `‖y‖²` for `L y = x − x̂`; row j of L
    /// and y_j come out together, so only the forward substitution is done (the back substitution
    /// of a full solve is not needed). [`Ekf::nees_plain`] is the solve; they agree to rounding
    /// (tested). A filter's NEES is recorded every step, so this runs at the simulation's rate.
    pub fn nees(&self, truth: &SVector<f64, N>) -> f64 {
        let e: [f64; N] = (truth - self.x).into();
        // Column-major: pm[k][j] = P_jk.
        let pm: [[f64; N]; N] = self.p.into();
        let mut l = [[0.0f64; N]; N];
        // 1 / L_kk: one division per row.
        let mut inv = [0.0f64; N];
        let mut y = [0.0f64; N];
        let mut sum = 0.0;
        for j in 0..N {
            for k in 0..j {
                let mut v = pm[k][j];
                for m in 0..k {
                    v -= l[j][m] * l[k][m];
                }
                l[j][k] = v * inv[k];
            }
            let mut d = pm[j][j];
            let mut r = e[j];
            for m in 0..j {
                d -= l[j][m] * l[j][m];
                r -= l[j][m] * y[m];
            }
            if !(d > 0.0 && d.is_finite()) {
                return f64::INFINITY;
            }
            inv[j] = 1.0 / d.sqrt();
            y[j] = r * inv[j];
            sum += y[j] * y[j];
        }
        sum
    }

    /// [`Ekf::nees`] by nalgebra's Cholesky solve: the plain path.
    pub fn nees_plain(&self, truth: &SVector<f64, N>) -> f64 {
        let e = truth - self.x;
        match self.p.cholesky() {
            Some(c) => e.dot(&c.solve(&e)),
            None => f64::INFINITY,
        }
    }

    /// The standard deviation of state `i`, √P_ii.
    pub fn sigma(&self, i: usize) -> f64 {
        self.p[(i, i)].max(0.0).sqrt()
    }
}

/// The two-sided 95 % bounds of a χ² variable with `dof` degrees of freedom (its 2.5 % and 97.5 %
/// quantiles): tabulated for 1–12 degrees of freedom (Abramowitz & Stegun, Table 26.8), beyond by
/// the Wilson–Hilferty cube-root approximation (within 1 % there).
pub fn chi2_bounds(dof: usize) -> (f64, f64) {
    const TABLE: [(f64, f64); 12] = [
        (0.000982, 5.024),
        (0.0506, 7.378),
        (0.2158, 9.348),
        (0.4844, 11.143),
        (0.8312, 12.833),
        (1.2373, 14.449),
        (1.6899, 16.013),
        (2.1797, 17.535),
        (2.7004, 19.023),
        (3.2470, 20.483),
        (3.8157, 21.920),
        (4.4038, 23.337),
    ];
    if dof == 0 {
        return (0.0, 0.0);
    }
    if let Some(&b) = TABLE.get(dof - 1) {
        return b;
    }
    let k = dof as f64;
    let z = 1.959_963_984_540_054; // Φ⁻¹(0.975)
    let q = |z: f64| {
        let a = 2.0 / (9.0 * k);
        k * (1.0 - a + z * a.sqrt()).powi(3)
    };
    (q(-z).max(0.0), q(z))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::math::rng::Rng;
    use nalgebra::{Matrix1, Matrix2, Vector1, Vector2};

    /// The O(N²) update of one state is Joseph's form of the general update.
    #[test]
    fn the_one_state_update_is_the_general_one() {
        use nalgebra::{Matrix1x3, Matrix3, Vector3};
        let p = Matrix3::new(2.0, 0.3, -0.1, 0.3, 1.0, 0.2, -0.1, 0.2, 0.5);
        let mut a = Ekf::new(Vector3::new(1.0, 2.0, 3.0), p);
        let mut b = a.clone();
        assert!(a.update_state(1, 0.4, 0.25));
        assert!(b.update(Vector1::new(0.4), &Matrix1x3::new(0.0, 1.0, 0.0), &Matrix1::new(0.25)));
        assert!((a.x - b.x).norm() < 1e-14 && (a.p - b.p).norm() < 1e-14, "{a:?} vs {b:?}");
        let truth = Vector3::new(1.1, 2.2, 2.9);
        let direct = (truth - a.x).transpose() * a.p.try_inverse().unwrap() * (truth - a.x);
        assert!((a.nees(&truth) - direct[(0, 0)]).abs() < 1e-12);
    }

    /// A random symmetric positive definite matrix of size N.
    fn spd<const N: usize>(rng: &mut Rng) -> SMatrix<f64, N, N> {
        let a = SMatrix::<f64, N, N>::from_fn(|_, _| rng.uniform(-1.0, 1.0));
        a * a.transpose() + SMatrix::<f64, N, N>::identity() * 0.1
    }

    /// The forward-substitution NEES is the Cholesky solve's to 1e-12 relative, 6 and 4 states,
    /// and ∞ for a matrix that is not positive definite, as the plain path says.
    #[test]
    fn the_fused_nees_is_the_solve() {
        let mut rng = Rng::new(5);
        for _ in 0..200 {
            let ekf = Ekf::new(SVector::<f64, 6>::from_fn(|_, _| rng.uniform(-2.0, 2.0)), spd::<6>(&mut rng));
            let truth = SVector::<f64, 6>::from_fn(|_, _| rng.uniform(-2.0, 2.0));
            let (a, b) = (ekf.nees(&truth), ekf.nees_plain(&truth));
            assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "{a} vs {b}");
            let ekf = Ekf::new(SVector::<f64, 4>::zeros(), spd::<4>(&mut rng));
            let truth = SVector::<f64, 4>::from_fn(|_, _| rng.uniform(-2.0, 2.0));
            let (a, b) = (ekf.nees(&truth), ekf.nees_plain(&truth));
            assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "{a} vs {b}");
        }
        let indefinite = Ekf::new(Vector2::zeros(), Matrix2::new(1.0, 2.0, 2.0, 1.0));
        assert_eq!(indefinite.nees(&Vector2::new(1.0, 0.0)), f64::INFINITY);
        assert_eq!(indefinite.nees_plain(&Vector2::new(1.0, 0.0)), f64::INFINITY);
    }

    /// The row-and-column predict of a near-identity Jacobian is the two products' to 1e-13.
    #[test]
    fn the_near_identity_predict_is_the_products() {
        let mut rng = Rng::new(9);
        for _ in 0..100 {
            let p = spd::<6>(&mut rng);
            let q = spd::<6>(&mut rng) * 1e-3;
            let off = [(0, 3, 0.01), (1, 3, -0.02), (2, 3, 0.005), (0, 4, 0.001), (1, 5, 0.001), (3, 3, -0.03)];
            let mut f = SMatrix::<f64, 6, 6>::identity();
            for &(i, j, g) in &off {
                f[(i, j)] += g;
            }
            let x = SVector::<f64, 6>::from_fn(|_, _| rng.uniform(-1.0, 1.0));
            let (mut a, mut b) = (Ekf::new(x, p), Ekf::new(x, p));
            a.predict_near_identity(x, &off, &q);
            b.predict(x, &f, &q);
            assert!((a.p - b.p).norm() <= 1e-13 * b.p.norm(), "{} vs {}", a.p, b.p);
        }
    }

    #[test]
    fn chi2_bounds_match_the_tables() {
        // Beyond the table the approximation continues it: 13 and 20 degrees of freedom.
        for (dof, lo, hi) in [(13, 5.0088, 24.736), (20, 9.5908, 34.170)] {
            let (l, h) = chi2_bounds(dof);
            assert!((h - hi).abs() < 0.01 * hi, "{dof}: {h} vs {hi}");
            assert!((l - lo).abs() < 0.01 * lo, "{dof}: {l} vs {lo}");
        }
        assert_eq!(chi2_bounds(2), (0.0506, 7.378));
    }

    /// A constant-velocity target with noisy position fixes: the filter is consistent (the mean
    /// NEES over many runs is the state dimension, 95 % of the steps within the bounds).
    #[test]
    fn a_linear_filter_is_consistent() {
        let dt: f64 = 0.1;
        let f = Matrix2::new(1.0, dt, 0.0, 1.0);
        let qa = 0.2; // white acceleration
        let q = Matrix2::new(dt.powi(3) / 3.0, dt * dt / 2.0, dt * dt / 2.0, dt) * qa;
        let h = nalgebra::Matrix1x2::new(1.0, 0.0);
        let r = Matrix1::new(0.25);
        let qc = q.cholesky().unwrap().l();
        let (lo, hi) = chi2_bounds(2);
        let (mut inside, mut total, mut sum) = (0, 0, 0.0);
        for seed in 0..20 {
            let mut rng = Rng::new(seed);
            let mut truth = Vector2::new(0.0, 1.0);
            let mut ekf = Ekf::new(Vector2::new(0.0, 1.0), Matrix2::identity() * 1e-6);
            for _ in 0..200 {
                truth = f * truth + qc * Vector2::new(rng.gaussian(), rng.gaussian());
                ekf.predict(f * ekf.x, &f, &q);
                let z = truth[0] + 0.5 * rng.gaussian();
                assert!(ekf.update(Vector1::new(z - ekf.x[0]), &h, &r));
                let e = ekf.nees(&truth);
                sum += e;
                total += 1;
                inside += usize::from(e >= lo && e <= hi);
            }
        }
        let mean = sum / total as f64;
        assert!((mean - 2.0).abs() < 0.2, "mean NEES {mean}");
        assert!(inside as f64 >= 0.93 * total as f64, "{inside} of {total}");
    }
}
