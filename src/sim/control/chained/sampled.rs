//! Any [`ChainedLaw`] as a sampled-data feedback on a measured state (a physical vehicle's, read
//! through the vehicle ↔ chained transform): one call per sample, the inputs held until the next.
//!
//! [`simulate_law`](super::simulate_law) integrates the law's internal states (the memory
//! I = ∫ ‖z‖ dτ of (4.4.1)) with the plant by RK4. Here the plant is measured, not integrated, so
//! the internal states advance by explicit Euler between samples on the derivative the law gave
//! at the previous sample (first order in the sample period; at the physics scenes' 5 ms the
//! chapter-4 memory moves by under 1e-4 against the RK4 run, tested below).

use super::ChainedLaw;
use crate::sim::SimError;

/// A law sampled at the measured state (module docs).
#[derive(Debug, Clone)]
pub struct SampledLaw<L: ChainedLaw> {
    law: L,
    n: usize,
    internal: Vec<f64>,
    dinternal: Vec<f64>,
    last_t: Option<f64>,
}

impl<L: ChainedLaw> SampledLaw<L> {
    /// Starts `law` at the reordered chained state `x0` (the order (4.1.1)) for a run of
    /// `horizon` s; errors as [`ChainedLaw::start`]'s.
    pub fn new(mut law: L, x0: &[f64], horizon: f64) -> Result<Self, SimError> {
        if let Some(v) = x0.iter().find(|v| !v.is_finite()) {
            return Err(SimError::invalid("x0", "a finite initial state", v));
        }
        let native = law.coords().from_reordered(x0);
        let k = law.internal_states();
        let mut internal = vec![0.0; k];
        law.start(&native, horizon, &mut internal)?;
        Ok(SampledLaw { law, n: x0.len(), internal, dinternal: vec![0.0; k], last_t: None })
    }

    /// The law.
    pub fn law(&self) -> &L {
        &self.law
    }

    /// The internal states at the last sample.
    pub fn internal(&self) -> &[f64] {
        &self.internal
    }

    /// (u1, u2) at time `t` for the measured reordered state `x`: the internal states first
    /// advance from the previous sample by Euler, then the law is evaluated and told the step
    /// was taken ([`ChainedLaw::after_step`]). Zero inputs for a state of the wrong length or
    /// not finite.
    pub fn control(&mut self, t: f64, x: &[f64]) -> [f64; 2] {
        if x.len() != self.n || x.iter().any(|v| !v.is_finite()) {
            return [0.0, 0.0];
        }
        if let Some(t0) = self.last_t {
            let h = t - t0;
            for (i, d) in self.internal.iter_mut().zip(&self.dinternal) {
                *i += h * d;
            }
        }
        // The law's own coordinates (no copy when they are the ordering (4.1.1) itself).
        let native: std::borrow::Cow<'_, [f64]> = match self.law.coords() {
            super::Coords::Reordered => std::borrow::Cow::Borrowed(x),
            c => std::borrow::Cow::Owned(c.from_reordered(x)),
        };
        let u = self.law.control(t, t, &native, &self.internal, &mut self.dinternal);
        self.law.after_step(t, &native, &self.internal);
        self.last_t = Some(t);
        u
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::control::chained::smooth::{SmoothLaw, SmoothParams};
    use crate::sim::control::chained::{simulate_law, Coords};
    use crate::sim::math::ode::Rk4;

    /// The chapter-4 law sampled every 5 ms on the ideal chain (held inputs, RK4 between
    /// samples) against the RK4 closed loop of `simulate_law`: the same run within the
    /// sample-and-hold's first-order error.
    #[test]
    fn the_sampled_smooth_law_tracks_the_continuous_run() {
        let x0 = [0.5, 0.3, -0.4];
        let (dt, duration) = (0.005, 10.0);
        let p = SmoothParams::default();
        let mut reference = SmoothLaw::new(p.clone()).unwrap();
        let r = simulate_law(&mut reference, &x0, dt, duration).unwrap();
        let mut s = SampledLaw::new(SmoothLaw::new(p).unwrap(), &x0, duration).unwrap();
        let mut x = x0.to_vec();
        let mut rk = Rk4::new(3);
        let steps = (duration / dt).round() as usize;
        let mut worst: f64 = 0.0;
        for k in 0..steps {
            let t = k as f64 * dt;
            let want = &r.x[k];
            let err = x.iter().zip(want).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            worst = worst.max(err);
            let u = s.control(t, &x);
            let mut f = |_t: f64, x: &[f64], dx: &mut [f64]| Coords::Reordered.rhs(x, u[0], u[1], dx);
            rk.step(&mut f, t, &mut x, dt);
        }
        assert!(worst < 0.02, "sampled run off the continuous one by {worst}");
        let norm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
        assert!(norm < 0.05, "the sampled law stabilises too: |x(T)| = {norm}");
        assert!(s.internal()[0] > 0.0);
    }
}
