//! Fixed-step integration of ordinary differential equations.
//!
//! Fixed steps keep runs bit-reproducible: the same scene gives the same output twice.

/// Scratch buffers for [`Rk4::step`], reused between steps so that stepping never allocates.
#[derive(Debug, Clone, Default)]
pub struct Rk4 {
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    tmp: Vec<f64>,
}

impl Rk4 {
    /// Scratch space for states of dimension `n`.
    pub fn new(n: usize) -> Self {
        Rk4 { k1: vec![0.0; n], k2: vec![0.0; n], k3: vec![0.0; n], k4: vec![0.0; n], tmp: vec![0.0; n] }
    }

    /// One classical fourth-order Runge–Kutta step of `x' = f(t, x)` from `t` to `t + dt`, in place.
    ///
    /// `f(t, x, dxdt)` writes the derivative into `dxdt`.
    pub fn step<F>(&mut self, f: &mut F, t: f64, x: &mut [f64], dt: f64)
    where
        F: FnMut(f64, &[f64], &mut [f64]),
    {
        let n = x.len();
        if self.k1.len() != n {
            *self = Rk4::new(n);
        }
        f(t, x, &mut self.k1);
        for i in 0..n {
            self.tmp[i] = x[i] + 0.5 * dt * self.k1[i];
        }
        f(t + 0.5 * dt, &self.tmp, &mut self.k2);
        for i in 0..n {
            self.tmp[i] = x[i] + 0.5 * dt * self.k2[i];
        }
        f(t + 0.5 * dt, &self.tmp, &mut self.k3);
        for i in 0..n {
            self.tmp[i] = x[i] + dt * self.k3[i];
        }
        f(t + dt, &self.tmp, &mut self.k4);
        for i in 0..n {
            x[i] += dt / 6.0 * (self.k1[i] + 2.0 * self.k2[i] + 2.0 * self.k3[i] + self.k4[i]);
        }
    }
}

/// Integrates `x' = f(t, x)` from `t0` over `steps` fixed steps of `dt`, returning the final state.
pub fn integrate<F>(mut f: F, t0: f64, x0: &[f64], dt: f64, steps: usize) -> Vec<f64>
where
    F: FnMut(f64, &[f64], &mut [f64]),
{
    let mut x = x0.to_vec();
    let mut rk = Rk4::new(x.len());
    for k in 0..steps {
        rk.step(&mut f, t0 + k as f64 * dt, &mut x, dt);
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rk4_integrates_exponential_to_fourth_order() {
        // x' = x, x(0) = 1  =>  x(1) = e.
        let x = integrate(|_, x, d| d[0] = x[0], 0.0, &[1.0], 0.01, 100);
        assert!((x[0] - std::f64::consts::E).abs() < 1e-9, "{}", x[0]);
        // Halving the step divides the error by about 16.
        let e1 = (integrate(|_, x, d| d[0] = x[0], 0.0, &[1.0], 0.1, 10)[0] - std::f64::consts::E).abs();
        let e2 = (integrate(|_, x, d| d[0] = x[0], 0.0, &[1.0], 0.05, 20)[0] - std::f64::consts::E).abs();
        let ratio = e1 / e2;
        assert!(ratio > 14.0 && ratio < 18.0, "ratio {ratio}");
    }

    #[test]
    fn rk4_is_exact_for_cubic_in_time() {
        // x' = 3 t^2 is integrated exactly by Simpson's rule, hence by RK4.
        let x = integrate(|t, _, d| d[0] = 3.0 * t * t, 0.0, &[0.0], 0.25, 8);
        assert!((x[0] - 8.0).abs() < 1e-12);
    }
}
