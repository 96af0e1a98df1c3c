//! The robustness lab (chapter 8's practical challenges; issue 18): what the dissertation's ideal
//! world leaves out, as small parts each family switches on from its own scene tables.
//!
//! - [`noise`]: seeded Gaussian sensor noise with a bias, one independent stream per signal,
//!   drawn by (stream, sample) so that a run does not depend on the order of its draws.
//! - [`actuator`]: a first-order lag and a rate limit on an input, beside its magnitude limit.
//! - [`field`]: ocean currents (uniform, shear with depth, a vortex) and wind, as velocity fields.
//! - [`link`]: lossy, late links: each drops with probability p per sampling period and arrives
//!   k periods late.
//! - [`auv_nav`]: the AUV's noisy fixes, depth, attitude and rate sensors and its navigation EKF.
//! - [`ekf`]: a small extended Kalman filter on fixed-size matrices, with its normalised
//!   estimation error squared (NEES) and the χ² bounds it is judged by.
//!
//! Every part is off unless its table is in the scene (or `--set` creates it), so that the
//! published scenes run in the ideal world, bit for bit. Chapters 4–5's stabilisers on an imperfect
//! unicycle or car, which need the laws, are in `sim::control::imperfect` (the controllers may
//! use these parts; these parts use no controller).

pub mod actuator;
pub mod auv_nav;
pub mod ekf;
pub mod field;
pub mod link;
pub mod noise;
pub mod uav;

/// The size of an error over a run, as `run --json` reports it (`estimation_error`).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct ErrorStats {
    /// Root mean square.
    pub rms: f64,
    /// Largest magnitude.
    pub max: f64,
}

impl ErrorStats {
    /// The statistics of `errors` (magnitudes); zeros when empty.
    pub fn of(errors: impl IntoIterator<Item = f64>) -> Self {
        let (mut n, mut s2, mut max) = (0usize, 0.0, 0.0f64);
        for e in errors {
            n += 1;
            s2 += e * e;
            max = max.max(e.abs());
        }
        ErrorStats { rms: if n == 0 { 0.0 } else { (s2 / n as f64).sqrt() }, max }
    }
}
