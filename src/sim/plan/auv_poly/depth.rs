//! The depth strip (6.2.10): the c4 for which the sampled path stays in the water `0 ≤ z ≤ d`.

use super::family::Family;
use super::fast_family::FastFamily;
use crate::sim::math::poly::cubic_with_slope;
use crate::sim::SimError;

/// The depth strip `c4 ∈ [lo, hi]` of (6.2.10).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DepthStrip {
    /// Smallest c4 that keeps `z ≥ 0`.
    pub lo: f64,
    /// Largest c4 that keeps `z ≤ d`.
    pub hi: f64,
}

impl DepthStrip {
    /// True when `lo ≤ c4 ≤ hi`.
    pub fn contains(&self, c4: f64) -> bool {
        c4 >= self.lo && c4 <= self.hi
    }
}

/// The depth strip (6.2.10) of a family in water of depth `depth`, from `samples` uniform times.
///
/// Errors (empty strip) when a boundary depth lies outside `[0, d]`, when a boundary point lies on
/// the surface or the seabed heading out of the water, or when the sampled bounds cross.
pub fn depth_strip(fam: &Family, depth: f64, samples: usize) -> Result<DepthStrip, SimError> {
    depth_strip_fast(fam, &FastFamily::new(fam), depth, samples)
}

pub(super) fn depth_strip_fast(
    fam: &Family,
    fast: &FastFamily,
    depth: f64,
    samples: usize,
) -> Result<DepthStrip, SimError> {
    let (t0, tf) = (fam.start.t, fam.goal.t);
    let dz = fam.f4.derivative();
    for (name, t, z, out_sign) in [("start", t0, fam.start.pose.z, 1.0), ("goal", tf, fam.goal.pose.z, -1.0)] {
        // out_sign · ż < 0 leaves through the surface, > 0 through the seabed, near this end.
        let zd = out_sign * dz.eval(t);
        if !(0.0..=depth).contains(&z) || (z == 0.0 && zd < 0.0) || (z == depth && zd > 0.0) {
            return Err(SimError::NoSolution(format!(
                "empty depth strip (6.2.10): the {name} point (z = {z}, ż = {:.4}) leaves the water [0, {depth}] \
                 whatever c4 is; move it into the sea or turn it away from the surface/seabed",
                dz.eval(t)
            )));
        }
    }
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for j in 1..samples {
        let t = t0 + (tf - t0) * j as f64 / samples as f64;
        let (va, vb) = (t - t0, t - tf);
        let f3 = (va * vb) * (va * vb);
        let f4 = cubic_with_slope(&fast.f4, t).0;
        lo = lo.max(-f4 / f3);
        hi = hi.min((depth - f4) / f3);
    }
    if lo > hi {
        return Err(SimError::NoSolution(format!(
            "empty depth strip (6.2.10): c4 ≥ {lo:.6e} and c4 ≤ {hi:.6e}; the path must leave the water [0, {depth}]"
        )));
    }
    Ok(DepthStrip { lo, hi })
}
