//! The family on fixed arrays ([`FastFamily`]): the cubics `x(t)`, `f2(x)`, `f4(t)` as four
//! coefficients, `f1`, `f3` as products of their roots, and closed-form bounds of their
//! derivatives over the family, for the inner loops of the search, the sampled rows and the
//! certification (no allocation). The plain reference is [`Family`]'s [`Poly`]s.

use super::family::Family;
use crate::sim::math::poly::{cubic_roots_in, cubic_with_slope, max_abs_quadratic, Poly};

/// Safety factor on every derivative bound of the certification (covers floating-point rounding
/// in the bounds, which is many orders of magnitude smaller).
pub(super) const BOUND_SAFETY: f64 = 1.0 + 1e-9;

/// The first four coefficients of `p` (zero-padded).
fn coeffs4(p: &Poly) -> [f64; 4] {
    let mut c = [0.0; 4];
    for (k, v) in p.coeffs().iter().take(4).enumerate() {
        c[k] = *v;
    }
    c
}

/// Fixed-size copies of the family's polynomials and bounds of their derivatives, for the inner
/// loops of [`plan`] and the certification (no allocation).
#[derive(Debug, Clone, Copy)]
pub(super) struct FastFamily {
    pub(super) t0: f64,
    pub(super) tf: f64,
    pub(super) x0: f64,
    pub(super) xf: f64,
    /// `x(t)`, absolute t.
    pub(super) x: [f64; 4],
    /// `f2(x)`, absolute x.
    pub(super) f2: [f64; 4],
    /// `f4(t)`, absolute t.
    pub(super) f4: [f64; 4],
    /// Bounds over `[t0, tf]` (t) and `[x0, xf]` (x): `|ẋ|, |ẍ|`, `|f1|, |f1'|, |f1''|`,
    /// `|f2'|, |f2''|`, `|f3'|, |f3''|`, `|f4'|, |f4''|`.
    pub(super) xd_max: f64,
    pub(super) xdd_max: f64,
    pub(super) f1d_max: f64,
    pub(super) f1dd_max: f64,
    pub(super) f2d_max: f64,
    pub(super) f2dd_max: f64,
    pub(super) f3d_max: f64,
    pub(super) f3dd_max: f64,
    pub(super) f4d_max: f64,
    pub(super) f4dd_max: f64,
}

/// The family's functions at one time: `ẋ`, `f1, f1', f2, f2'` (d/dx) at `x(t)`, `f3, ḟ3, f4, ḟ4`
/// (the certification evaluates `x` itself first).
#[derive(Debug, Clone, Copy)]
pub(super) struct FamilyAt {
    pub(super) xd: f64,
    pub(super) f1: f64,
    pub(super) f1d: f64,
    pub(super) f2: f64,
    pub(super) f2d: f64,
    pub(super) f3: f64,
    pub(super) f3d: f64,
    pub(super) f4: f64,
    pub(super) f4d: f64,
}

impl FastFamily {
    pub(super) fn new(fam: &Family) -> FastFamily {
        let (t0, tf, x0, xf) = (fam.start.t, fam.goal.t, fam.start.pose.x, fam.goal.pose.x);
        let (x, f2, f4) = (coeffs4(&fam.x_of_t), coeffs4(&fam.f2), coeffs4(&fam.f4));
        let d1 = |c: [f64; 4]| [c[1], 2.0 * c[2], 3.0 * c[3]];
        let d2 = |c: [f64; 4]| [2.0 * c[2], 6.0 * c[3], 0.0];
        // f1 = (u² − h²)² with u = x − (x0 + xf)/2, h = (xf − x0)/2: |f1'| ≤ 8h³/(3√3), |f1''| ≤ 8h²
        // (the extremes of 4u(u² − h²) and 12u² − 4h² on [−h, h]); the same for f3 over t.
        let (hx, ht) = (0.5 * (xf - x0), 0.5 * (tf - t0));
        let k = 8.0 / (3.0 * 3f64.sqrt());
        let s = BOUND_SAFETY;
        FastFamily {
            t0,
            tf,
            x0,
            xf,
            x,
            f2,
            f4,
            xd_max: s * max_abs_quadratic(d1(x), t0, tf),
            xdd_max: s * max_abs_quadratic(d2(x), t0, tf),
            f1d_max: s * k * hx * hx * hx,
            f1dd_max: s * 8.0 * hx * hx,
            f2d_max: s * max_abs_quadratic(d1(f2), x0, xf),
            f2dd_max: s * max_abs_quadratic(d2(f2), x0, xf),
            f3d_max: s * k * ht * ht * ht,
            f3dd_max: s * 8.0 * ht * ht,
            f4d_max: s * max_abs_quadratic(d1(f4), t0, tf),
            f4dd_max: s * max_abs_quadratic(d2(f4), t0, tf),
        }
    }

    /// The family at `t`, given `(x, ẋ)` there (`cubic_with_slope` of `self.x`).
    #[inline]
    pub(super) fn at(&self, t: f64, (x, xd): (f64, f64)) -> FamilyAt {
        let (f2, f2d) = cubic_with_slope(&self.f2, x);
        let (f4, f4d) = cubic_with_slope(&self.f4, t);
        let (ua, ub) = (x - self.x0, x - self.xf);
        let g = ua * ub;
        let (va, vb) = (t - self.t0, t - self.tf);
        let h = va * vb;
        FamilyAt { xd, f1: g * g, f1d: 2.0 * g * (ua + ub), f2, f2d, f3: h * h, f3d: 2.0 * h * (va + vb), f4, f4d }
    }

    /// `z(t) = f4 + c4 f3` as a quartic in absolute t.
    fn z_coeffs(&self, c4: f64) -> [f64; 5] {
        // f3 = ((t − t0)(t − tf))² = (t² − σ t + π)², σ = t0 + tf, π = t0 tf.
        let (sg, pr) = (self.t0 + self.tf, self.t0 * self.tf);
        let f3 = [pr * pr, -2.0 * sg * pr, sg * sg + 2.0 * pr, -2.0 * sg, 1.0];
        [self.f4[0] + c4 * f3[0], self.f4[1] + c4 * f3[1], self.f4[2] + c4 * f3[2], self.f4[3] + c4 * f3[3], c4 * f3[4]]
    }

    /// The exact depth range of `z = f4 + c4 f3` over `[from, tf]`: the ends and the roots of ż
    /// (a cubic, bracketed and solved to the rounding level). `z_from`/`z_tf` are the end depths
    /// (the boundary data at the family's ends, exact).
    pub(super) fn depth_range(&self, c4: f64, from: f64, z_from: f64, z_tf: f64) -> (f64, f64) {
        let z = self.z_coeffs(c4);
        let dz = [z[1], 2.0 * z[2], 3.0 * z[3], 4.0 * z[4]];
        let mut roots = [0.0; 3];
        let n = cubic_roots_in(dz, from, self.tf, &mut roots);
        let (mut lo, mut hi) = (z_from.min(z_tf), z_from.max(z_tf));
        for &t in &roots[..n] {
            if t > from && t < self.tf {
                let v = z[0] + t * (z[1] + t * (z[2] + t * (z[3] + t * z[4])));
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
        (lo, hi)
    }
}
