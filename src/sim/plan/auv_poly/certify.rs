//! Certification of a candidate `(b4, c4)` over the whole of `[t0, tf]` (module docs of
//! `auv_poly`): Taylor bounds with closed-form derivative bounds on segments that are bisected
//! where they fail, for each hill's `s > margin` of (6.1.3) and each sphere's clearance.

use super::fast_family::{FamilyAt, FastFamily, BOUND_SAFETY};
use super::refutation::{certify_world_hinted, Refutations};
use crate::sim::math::poly::cubic_with_slope;
use crate::sim::world::{Hill, ObstacleId, Sphere, World};

/// Deepest bisection of the certification before a segment counts as not certified.
const MAX_BISECTIONS: u32 = 36;

/// Initial segments of the certification over `[t0, tf]` when it reports where a plan collides
/// ([`Plan::collision`]): the first centre found inside an obstacle is reported, and finer
/// segments find one nearer where the path enters it.
const REPORT_SEGMENTS: usize = 16;

/// Initial segments of the planner's certification of its candidates: fewer evaluations for a
/// path that is clear (the segments are halved where needed either way).
pub(super) const SEARCH_SEGMENTS: usize = 4;

/// Bounds of the candidate `(b4, c4)`'s derivatives over the whole family (see [`FastFamily`]):
/// `|dy/dx|`, `|d²y/dx²|`, `|ż|`, `|z̈|`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Candidate {
    pub(super) b4: f64,
    pub(super) c4: f64,
    yd: f64,
    ydd: f64,
    zd: f64,
    zdd: f64,
}

impl Candidate {
    #[inline]
    pub(super) fn new(f: &FastFamily, b4: f64, c4: f64) -> Candidate {
        Candidate {
            b4,
            c4,
            yd: f.f2d_max + b4.abs() * f.f1d_max,
            ydd: f.f2dd_max + b4.abs() * f.f1dd_max,
            zd: f.f4d_max + c4.abs() * f.f3d_max,
            zdd: f.f4dd_max + c4.abs() * f.f3dd_max,
        }
    }
}

/// The outcome of a certification over a time interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Verdict {
    /// Proved clear everywhere.
    Clear,
    /// Violated at this time (a point was evaluated inside the margin).
    Hit(f64),
    /// Neither proved nor refuted after [`MAX_BISECTIONS`] bisections near this time (counts as a hit).
    Undecided(f64),
}

/// Proves or refutes `g(t) > 0` on `[from, to]`. `eval(t, r)` returns `None` when the segment of
/// half-width `r` around `t` provably needs no check (it lies outside the obstacle's reach), or
/// `Some((g, ġ, M2))` with `M2 ≥ |g̈|` on the segment. A segment is clear when
/// `g − |ġ| r − M2 r²/2 > 0` (Taylor's theorem with the Lagrange remainder: the smallest value of
/// `g(tc) + ġ(tc) u + g̈(ξ) u²/2` over `|u| ≤ r`); a centre with `g ≤ 0` is a hit; otherwise the
/// segment is halved. Segments are searched left first, so a hit is (close to) the earliest.
pub(super) fn certify(
    from: f64,
    to: f64,
    segments: usize,
    mut eval: impl FnMut(f64, f64) -> Option<(f64, f64, f64)>,
) -> Verdict {
    if to <= from {
        return Verdict::Clear;
    }
    let w = (to - from) / segments as f64;
    // Depth first, left first. The right halves still to do are kept as (end, depth): each one
    // starts where the segment finished before it ends, so its start need not be stored.
    let mut stack = [(0.0f64, 0u32); MAX_BISECTIONS as usize + 1];
    for k in 0..segments {
        let (mut a, mut b, mut depth) =
            (from + w * k as f64, if k + 1 == segments { to } else { from + w * (k + 1) as f64 }, 0u32);
        let mut n = 0;
        loop {
            let (tc, r) = (0.5 * (a + b), 0.5 * (b - a));
            let finished = match eval(tc, r) {
                None => true,
                Some((g, _, _)) if g.is_nan() || g <= 0.0 => return Verdict::Hit(tc),
                Some((g, gd, m2)) if g - gd.abs() * r - 0.5 * m2 * r * r > 0.0 => true,
                Some(_) => {
                    if depth >= MAX_BISECTIONS || tc <= a || tc >= b {
                        return Verdict::Undecided(tc);
                    }
                    stack[n] = (b, depth + 1);
                    n += 1;
                    (b, depth) = (tc, depth + 1);
                    false
                }
            };
            if finished {
                if n == 0 {
                    break;
                }
                n -= 1;
                a = b;
                (b, depth) = stack[n];
            }
        }
    }
    Verdict::Clear
}

/// Certifies `s > margin` of (6.1.3) for hill `h0` along the candidate over `[from, to]`, wherever
/// `x(t)` is over the hill's seabed ellipse x-range (section 6.2.2; outside it
/// `(x − xp)²/m² > d − zp`, so `s > d − z ≥ 0`: the path, which stays in the water, cannot be
/// inside the hill). Moving hills are taken at each time; the x-range uses the widest ellipse
/// over the interval.
#[allow(clippy::too_many_arguments)]
pub(super) fn certify_hill(
    f: &FastFamily,
    c: &Candidate,
    h0: &Hill,
    depth: f64,
    margin: f64,
    from: f64,
    to: f64,
    segments: usize,
) -> Verdict {
    certify(from, to, segments, hill_eval(f, c, h0, depth, margin, from, to))
}

/// `Y = y − yp` and `s` of (6.1.3) for hill `h0` along the candidate at `t`, from the family there
/// and `X = x − xp` (the one formula of the certification and its refutations).
#[inline]
fn hill_s(p: &FamilyAt, hx: f64, c: &Candidate, h0: &Hill, t: f64, inv_m2: f64, inv_n2: f64) -> (f64, f64) {
    let v = h0.velocity;
    let y = p.f2 + c.b4 * p.f1 - (h0.yp + v[1] * t);
    let z = p.f4 + c.c4 * p.f3 - (h0.zp + v[2] * t);
    (y, hx * hx * inv_m2 + y * y * inv_n2 - z)
}

/// The constants of [`hill_eval`] for hill `h0` over `[from, to]`: `1/m²`, `1/n²` and the half
/// width of the seabed ellipse's x-range (the widest over the interval).
pub(super) fn hill_consts(h0: &Hill, depth: f64, from: f64, to: f64) -> (f64, f64, f64) {
    let zp_min = h0.at(from).zp.min(h0.at(to).zp);
    (1.0 / (h0.m * h0.m), 1.0 / (h0.n * h0.n), h0.m * (depth - zp_min).max(0.0).sqrt())
}

/// The certification value `s − margin` of [`hill_eval`] at the single time `t` (`None` outside the
/// x-range), without its derivative bounds: what a refutation needs.
#[inline]
fn hill_margin_at(
    f: &FastFamily,
    c: &Candidate,
    h0: &Hill,
    consts: (f64, f64, f64),
    margin: f64,
    t: f64,
) -> Option<f64> {
    let (inv_m2, inv_n2, ax) = consts;
    let xs = cubic_with_slope(&f.x, t);
    let hx = xs.0 - (h0.xp + h0.velocity[0] * t);
    if hx.abs() > ax {
        return None;
    }
    Some(hill_s(&f.at(t, xs), hx, c, h0, t, inv_m2, inv_n2).1 - margin)
}

/// The `eval` of [`certify`] for [`certify_hill`] over `[from, to]`.
fn hill_eval<'a>(
    f: &'a FastFamily,
    c: &'a Candidate,
    h0: &'a Hill,
    depth: f64,
    margin: f64,
    from: f64,
    to: f64,
) -> impl Fn(f64, f64) -> Option<(f64, f64, f64)> + 'a {
    let v = h0.velocity;
    let (inv_m2, inv_n2, ax) = hill_consts(h0, depth, from, to);
    // Bounds of |Ẋ|, |Ẍ|, |Ẏ|, |Ÿ|, |Z̈| for X = x − xp(t), Y = y(x(t)) − yp(t), Z = z − zp(t).
    let xd = f.xd_max + v[0].abs();
    let xdd = f.xdd_max;
    let yd = c.yd * f.xd_max + v[1].abs();
    let ydd = c.ydd * f.xd_max * f.xd_max + c.yd * f.xdd_max;
    let zdd = c.zdd;
    move |t, r| {
        // x alone first: most segments lie outside the hill's x-range.
        let xs = cubic_with_slope(&f.x, t);
        let hx = xs.0 - (h0.xp + v[0] * t);
        if hx.abs() - xd * r > ax {
            return None;
        }
        let p = f.at(t, xs);
        let (y, s) = hill_s(&p, hx, c, h0, t, inv_m2, inv_n2);
        let hxd = p.xd - v[0];
        let ydt = (p.f2d + c.b4 * p.f1d) * p.xd - v[1];
        let zdt = p.f4d + c.c4 * p.f3d - v[2];
        let sd = 2.0 * hx * hxd * inv_m2 + 2.0 * y * ydt * inv_n2 - zdt;
        // s̈ = 2(Ẋ² + X Ẍ)/m² + 2(Ẏ² + Y Ÿ)/n² − Z̈, with |X| ≤ |X(tc)| + r max|Ẋ| on the segment.
        let m2 = BOUND_SAFETY
            * (2.0 * (xd * xd + (hx.abs() + xd * r) * xdd) * inv_m2
                + 2.0 * (yd * yd + (y.abs() + yd * r) * ydd) * inv_n2
                + zdd);
        if hx.abs() > ax && s <= margin {
            // Outside the x-range: no collision here, but not provably clear either; halve.
            return Some((f64::MIN_POSITIVE, 0.0, f64::INFINITY));
        }
        Some((s - margin, sd, m2))
    }
}

/// Certifies `|p(t) − c(t)| > r + margin` for sphere `s0` along the candidate over `[from, to]`.
pub(super) fn certify_sphere(
    f: &FastFamily,
    c: &Candidate,
    s0: &Sphere,
    margin: f64,
    from: f64,
    to: f64,
    segments: usize,
) -> Verdict {
    certify(from, to, segments, sphere_eval(f, c, s0, margin))
}

/// The `eval` of [`certify`] for [`certify_sphere`].
fn sphere_eval<'a>(
    f: &'a FastFamily,
    c: &'a Candidate,
    s0: &'a Sphere,
    margin: f64,
) -> impl Fn(f64, f64) -> Option<(f64, f64, f64)> + 'a {
    let (v, rr) = (s0.velocity, s0.radius + margin);
    let xd = f.xd_max + v[0].abs();
    let yd = c.yd * f.xd_max + v[1].abs();
    let zd = c.zd + v[2].abs();
    let (xdd, ydd, zdd) = (f.xdd_max, c.ydd * f.xd_max * f.xd_max + c.yd * f.xdd_max, c.zdd);
    move |t, r| {
        let cen = s0.at(t).center;
        let xs = cubic_with_slope(&f.x, t);
        let dx = xs.0 - cen[0];
        if dx.abs() - xd * r > rr {
            return None;
        }
        let p = f.at(t, xs);
        let dy = p.f2 + c.b4 * p.f1 - cen[1];
        let dz = p.f4 + c.c4 * p.f3 - cen[2];
        let (vx, vy, vz) = (p.xd - v[0], (p.f2d + c.b4 * p.f1d) * p.xd - v[1], p.f4d + c.c4 * p.f3d - v[2]);
        let g = dx * dx + dy * dy + dz * dz - rr * rr;
        let gd = 2.0 * (dx * vx + dy * vy + dz * vz);
        let m2 = BOUND_SAFETY
            * 2.0
            * (xd * xd
                + yd * yd
                + zd * zd
                + (dx.abs() + xd * r) * xdd
                + (dy.abs() + yd * r) * ydd
                + (dz.abs() + zd * r) * zdd);
        Some((g, gd, m2))
    }
}

/// Certifies every obstacle of `world` (the hills only when `hills`) along the candidate over
/// `[from, tf]`; the first obstacle not proved clear, with its verdict.
pub(super) fn certify_world(
    f: &FastFamily,
    b4: f64,
    c4: f64,
    world: &World,
    margin: f64,
    from: f64,
    hills: bool,
) -> Option<(ObstacleId, Verdict)> {
    certify_world_hinted(f, b4, c4, world, margin, from, hills, REPORT_SEGMENTS, &mut Refutations::default(), false)
}

/// The certification value of obstacle `id` along candidate `c` at the single time `t` (`None`
/// outside the hill's x-range or the sphere's x-reach): `s − margin` ([`hill_margin_at`], with
/// the hill's [`hill_consts`]) or `|p − c|² − (r + margin)²`.
#[allow(clippy::too_many_arguments)]
#[inline]
pub(super) fn value_at(
    f: &FastFamily,
    c: &Candidate,
    world: &World,
    margin: f64,
    id: ObstacleId,
    t: f64,
    consts: (f64, f64, f64),
) -> Option<f64> {
    match id {
        ObstacleId::Hill(k) => hill_margin_at(f, c, &world.hills[k], consts, margin, t),
        ObstacleId::Sphere(k) => sphere_eval(f, c, &world.spheres[k], margin)(t, 0.0).map(|g| g.0),
    }
}
