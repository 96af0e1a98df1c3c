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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::model::auv_kinematics::PitchSign;
    use crate::sim::plan::auv_poly::Boundary;

    /// The fixed arrays stand for the family's [`Poly`]s: along Table 6.1's family and a replan's,
    /// [`FastFamily::at`] gives their values and slopes to rounding, every derivative bound holds
    /// at 2001 times, and the exact depth range of a few members contains their sampled depths and
    /// is reached by them.
    #[test]
    fn the_fixed_arrays_are_the_familys_polynomials() {
        let (s0, goal) = (Boundary::table_6_1_start(), Boundary::table_6_1_goal());
        let first = Family::new(&s0, &goal, PitchSign::NoseDown).unwrap();
        let mut replan_start = Boundary { t: 11.0, ..s0 };
        replan_start.pose = crate::sim::model::auv_kinematics::AuvPose { x: 30.0, y: 25.0, z: 40.0, ..s0.pose };
        for fam in [first, Family::new(&replan_start, &goal, PitchSign::NoseDown).unwrap()] {
            let f = FastFamily::new(&fam);
            let d = |p: &Poly| p.derivative();
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * (1.0 + b.abs());
            let (t0, tf) = (fam.start.t, fam.goal.t);
            for k in 0..=2000 {
                let t = t0 + (tf - t0) * k as f64 / 2000.0;
                let xs = cubic_with_slope(&f.x, t);
                let (x, at) = (fam.x_of_t.eval(t), f.at(t, xs));
                assert!(close(xs.0, x) && close(at.xd, d(&fam.x_of_t).eval(t)), "x at t = {t}");
                // Rounding in the expanded polynomial scales with Σ |c_k| |v|^k (cancellation near
                // the double roots of f1, f3).
                let check = |got: f64, p: &Poly, v: f64, what: &str| {
                    let scale: f64 = p.coeffs().iter().enumerate().map(|(k, c)| c.abs() * v.abs().powi(k as i32)).sum();
                    let want = p.eval(v);
                    assert!((got - want).abs() <= 1e-13 * (1.0 + scale), "{what} at t = {t}: {got} vs {want}");
                };
                check(at.f1, &fam.f1, x, "f1");
                check(at.f1d, &d(&fam.f1), x, "f1'");
                check(at.f2, &fam.f2, x, "f2");
                check(at.f2d, &d(&fam.f2), x, "f2'");
                check(at.f3, &fam.f3, t, "f3");
                check(at.f3d, &d(&fam.f3), t, "f3'");
                check(at.f4, &fam.f4, t, "f4");
                check(at.f4d, &d(&fam.f4), t, "f4'");
                let dd = |p: &Poly| p.derivative().derivative();
                for (value, bound, what) in [
                    (at.xd, f.xd_max, "ẋ"),
                    (dd(&fam.x_of_t).eval(t), f.xdd_max, "ẍ"),
                    (at.f1d, f.f1d_max, "f1'"),
                    (dd(&fam.f1).eval(x), f.f1dd_max, "f1''"),
                    (at.f2d, f.f2d_max, "f2'"),
                    (dd(&fam.f2).eval(x), f.f2dd_max, "f2''"),
                    (at.f3d, f.f3d_max, "f3'"),
                    (dd(&fam.f3).eval(t), f.f3dd_max, "f3''"),
                    (at.f4d, f.f4d_max, "f4'"),
                    (dd(&fam.f4).eval(t), f.f4dd_max, "f4''"),
                ] {
                    assert!(value.abs() <= bound, "|{what}| = {} > {bound} at t = {t}", value.abs());
                }
            }
            let c_opt = fam.pi_coefficients().optimum().1;
            for c4 in [c_opt, 0.0, -3.0 * c_opt.abs() - 1e-4, 4e-4] {
                let z = fam.z_of_t(c4);
                let (lo, hi) = f.depth_range(c4, t0, fam.start.pose.z, fam.goal.pose.z);
                let (mut zmin, mut zmax) = (f64::INFINITY, f64::NEG_INFINITY);
                for k in 0..=20_000 {
                    let v = z.eval(t0 + (tf - t0) * k as f64 / 20_000.0);
                    (zmin, zmax) = (zmin.min(v), zmax.max(v));
                }
                assert!(lo <= zmin + 1e-9 && hi >= zmax - 1e-9, "c4 = {c4}: [{lo}, {hi}] vs [{zmin}, {zmax}]");
                assert!(
                    (lo - zmin).abs() < 1e-6 && (hi - zmax).abs() < 1e-6,
                    "c4 = {c4}: [{lo}, {hi}] vs [{zmin}, {zmax}]"
                );
            }
        }
    }
}
