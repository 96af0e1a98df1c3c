//! The envelope bound of the contour search: a lower bound of `J − J*` over the points that pass
//! every sampled hill row of (6.2.9), so that contours (and angles) that hold no such point are
//! skipped ([`envelope_lower_bound`], [`Envelope::candidate_angles`]). Pruning only: the plain
//! search returns the same plans, bit for bit (tested in `auv_poly`'s tests).

use super::constraints::HillRow;

/// Grid intervals of [`envelope_lower_bound`] (and of each refinement): few, because the
/// refinements, over the few rows that matter on an interval, are cheap.
const ENVELOPE_INTERVALS: usize = 8;

/// Most refinements of [`envelope_lower_bound`]'s weakest interval.
const ENVELOPE_REFINEMENTS: usize = 32;

/// A row of (6.2.9) in the plane `B = √p1 (b4 − b4*)`, `C = √p3 (c4 − c4*)`, where Theorem 9's
/// contours are the circles `B² + C² = J − J*`: `C < a2 (B − B0)² + C0`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Parabola {
    pub(super) a2: f64,
    pub(super) b0: f64,
    pub(super) c0: f64,
}

impl Parabola {
    pub(super) fn of_row(r: &HillRow, b_opt: f64, c_opt: f64, sp1: f64, sp3: f64) -> Parabola {
        // C_max(B) = λ ((Y0 + k B)²/n² + a − c* f3), λ = √p3/f3, Y0 = yr + b* f1, k = f1/√p1.
        let lam = sp3 / r.f3;
        let k = r.f1 / sp1;
        let y0 = r.yr + b_opt * r.f1;
        Parabola {
            a2: lam * k * k * r.inv_n2,
            b0: if k != 0.0 { -y0 / k } else { 0.0 },
            c0: lam * (r.a - c_opt * r.f3),
        }
    }

    #[inline]
    pub(super) fn eval(&self, b: f64) -> f64 {
        let u = b - self.b0;
        self.a2 * u * u + self.c0
    }
}

/// One interval `[b1, b2]` of [`envelope_lower_bound`]'s grid: `upper ≥ U` on it and `lb`, the
/// bound of `J − J*` it gives; `rows` is the range of the row pool its split used, `next` the
/// interval to its right (`usize::MAX` for the last).
#[derive(Debug, Clone, Copy)]
pub(super) struct EnvelopeInterval {
    b1: f64,
    b2: f64,
    upper: f64,
    lb: f64,
    rows: (usize, usize),
    next: usize,
}

/// Splits `[b1, b2]` into [`ENVELOPE_INTERVALS`] intervals over `pool[rows.0..rows.1]`, left to
/// right (their `next` unset); with the smallest exact `B² + min(0, U(B))²` seen at the grid points
/// (an estimate of the minimum from above, exact when those rows hold every row that is lowest
/// somewhere on `[b1, b2]`).
fn envelope_split(
    pool: &[Parabola],
    rows: (usize, usize),
    b1: f64,
    b2: f64,
) -> ([EnvelopeInterval; ENVELOPE_INTERVALS], f64) {
    const N: usize = ENVELOPE_INTERVALS;
    let h = (b2 - b1) / N as f64;
    let grid: [f64; N + 1] = std::array::from_fn(|k| if k == N { b2 } else { b1 + h * k as f64 });
    // Row by row over the whole grid (no loop-carried dependence, so it vectorises): `upper[k]`
    // is the min over rows of the larger end value on interval k, `at[k]` the min at grid point k.
    let (mut upper, mut at, mut v) = ([f64::INFINITY; N], [f64::INFINITY; N + 1], [0.0; N + 1]);
    for p in &pool[rows.0..rows.1] {
        for (vk, &b) in v.iter_mut().zip(&grid) {
            *vk = p.eval(b);
        }
        for (k, u) in upper.iter_mut().enumerate() {
            *u = u.min(v[k].max(v[k + 1]));
        }
        for (a, &vk) in at.iter_mut().zip(&v) {
            *a = a.min(vk);
        }
    }
    let out = std::array::from_fn(|k| {
        let (lo, hi) = (grid[k], grid[k + 1]);
        let bmin = if lo <= 0.0 && hi >= 0.0 { 0.0 } else { lo.abs().min(hi.abs()) };
        let c = upper[k].min(0.0);
        EnvelopeInterval { b1: lo, b2: hi, upper: upper[k], lb: bmin * bmin + c * c, rows, next: usize::MAX }
    });
    (out, grid.iter().zip(&at).map(|(&b, &u)| b * b + u.min(0.0).powi(2)).fold(f64::INFINITY, f64::min))
}

/// The lower bound of [`envelope_lower_bound`], interval by interval: for every point `(B, C)`
/// that satisfies the rows, `B² + C² ≥ lb` of the interval that holds `B` (`|B| ≤ b_max`). The
/// intervals tile `[−b_max, b_max]`; from `ivs[0]` on, `next` walks them left to right.
#[derive(Debug, Clone, Default)]
pub(super) struct Envelope {
    pub(super) ivs: Vec<EnvelopeInterval>,
    b_max: f64,
}

impl Envelope {
    /// The bound over all `B`: the weakest interval's, and `b_max²` beyond `±b_max`.
    pub(super) fn bound(&self) -> f64 {
        self.ivs.iter().map(|iv| iv.lb).fold(self.b_max * self.b_max, f64::min)
    }

    /// The angle indices `j` (of `n` angles `α = j·step`) at which the contour `B² + C² = level`,
    /// `(B, C) = √level (cos α, sin α)`, can meet a point that satisfies the rows, as ascending
    /// disjoint ranges `[j0, j1)`: the angles whose `B` lies in an interval with `lb` at most
    /// `level (1 + 1e-6)` (the same rounding allowance as the contours skipped whole), or beyond
    /// `±b_max`, widened by one angle each way.
    pub(super) fn candidate_angles(&self, level: f64, step: f64, n: usize, out: &mut Vec<(usize, usize)>) {
        out.clear();
        let r = level.sqrt();
        let open = level * (1.0 + 1e-6);
        let mut arc = |b_lo: f64, b_hi: f64| {
            if b_lo > r || b_hi < -r || b_hi < b_lo {
                return;
            }
            // B = r cos α is decreasing on [0, π]: B ∈ [b_lo, b_hi] for α ∈ [a0, a1] and 2π − α.
            let (a0, a1) = ((b_hi / r).min(1.0).acos(), (b_lo / r).max(-1.0).acos());
            for (lo, hi) in [(a0, a1), (std::f64::consts::TAU - a1, std::f64::consts::TAU - a0)] {
                let j0 = ((lo / step).floor() - 1.0).max(0.0) as usize;
                let j1 = (((hi / step).ceil() + 2.0).max(0.0) as usize).min(n);
                if j0 < j1 {
                    out.push((j0, j1));
                }
            }
        };
        if r > self.b_max {
            arc(f64::NEG_INFINITY, -self.b_max);
            arc(self.b_max, f64::INFINITY);
        }
        // Left to right the intervals touch: runs of open ones make one arc each.
        let mut run: Option<(f64, f64)> = None;
        let mut i = if self.ivs.is_empty() { usize::MAX } else { 0 };
        while i != usize::MAX {
            let iv = &self.ivs[i];
            i = iv.next;
            if iv.lb > open {
                continue;
            }
            run = match run {
                Some((lo, hi)) if iv.b1 <= hi => Some((lo, hi.max(iv.b2))),
                Some((lo, hi)) => {
                    let pad = 1e-9 * (lo.abs() + hi.abs() + r);
                    arc(lo - pad, hi + pad);
                    Some((iv.b1, iv.b2))
                }
                None => Some((iv.b1, iv.b2)),
            };
        }
        if let Some((lo, hi)) = run {
            let pad = 1e-9 * (lo.abs() + hi.abs() + r);
            arc(lo - pad, hi + pad);
        }
        out.sort_unstable_by_key(|&(j0, _)| j0);
        let mut merged = 0;
        for k in 0..out.len() {
            if merged > 0 && out[k].0 <= out[merged - 1].1 {
                out[merged - 1].1 = out[merged - 1].1.max(out[k].1);
            } else {
                out[merged] = out[k];
                merged += 1;
            }
        }
        out.truncate(merged);
    }
}

/// A lower bound of `J − J*` over the points that satisfy every sampled row at once: they lie in
/// `C ≤ U(B) = min_r (a2 (B − B0)² + C0)_r`, so `J − J* ≥ min_B B² + min(0, U(B))²`. On a grid of
/// `B` over `[−B_max, B_max]` each interval `[B1, B2]` has `U ≤ min_r max(P_r(B1), P_r(B2))` (each
/// parabola is convex), which bounds the minimum over the interval from below; beyond `B_max`,
/// `J − J* ≥ B_max²`. Rows with `C0 ≥ 0` never push `U` below 0 and are left out.
///
/// The interval with the weakest bound is then split again ([`ENVELOPE_REFINEMENTS`] times at
/// most, until the bound is within 0.1 % of the smallest value seen at a grid point, which the
/// true minimum cannot exceed, or until `enough(bound, seen)` says a tighter bound is of no use),
/// over the rows that can be lowest somewhere on it: a row whose minimum on the interval is above
/// the interval's `upper` is never the lowest there, and dropping rows only raises `upper`, so
/// every bound stays valid. The rows kept for an interval are all its parts need; they are
/// appended to `rows`, the pool every interval takes its range of.
pub(super) fn envelope_lower_bound(rows: Vec<Parabola>, b_max: f64, enough: impl Fn(f64, f64) -> bool) -> Envelope {
    if rows.is_empty() || b_max.is_nan() || b_max <= 0.0 || !b_max.is_finite() {
        return Envelope { ivs: Vec::new(), b_max: 0.0 };
    }
    let mut ivs: Vec<EnvelopeInterval> = Vec::with_capacity(ENVELOPE_INTERVALS * (ENVELOPE_REFINEMENTS + 1));
    let n_rows = rows.len();
    let mut pool = rows;
    // `parts` replace interval `at` (the first keeps its place, so `ivs[0]` stays leftmost), linked
    // in order, the last to `at`'s old `next`.
    let link = |ivs: &mut Vec<EnvelopeInterval>, at: usize, mut parts: [EnvelopeInterval; ENVELOPE_INTERVALS]| {
        let after = ivs.get(at).map_or(usize::MAX, |iv| iv.next);
        let first_new = ivs.len() + usize::from(at == ivs.len());
        for (k, part) in parts.iter_mut().enumerate() {
            part.next = if k + 1 == ENVELOPE_INTERVALS { after } else { first_new + k };
        }
        if at == ivs.len() {
            ivs.extend_from_slice(&parts);
        } else {
            ivs[at] = parts[0];
            ivs.extend_from_slice(&parts[1..]);
        }
    };
    let (parts, mut seen) = envelope_split(&pool, (0, n_rows), -b_max, b_max);
    link(&mut ivs, 0, parts);
    let weakest = |ivs: &[EnvelopeInterval]| {
        ivs.iter().enumerate().min_by(|a, b| a.1.lb.total_cmp(&b.1.lb)).map(|(i, iv)| (i, *iv))
    };
    for _ in 0..ENVELOPE_REFINEMENTS {
        let Some((i, iv)) = weakest(&ivs) else { break };
        if iv.lb >= b_max * b_max
            || iv.lb >= seen * (1.0 - 1e-3)
            || enough(iv.lb, seen)
            || iv.b2 <= iv.b1
            || iv.b2.is_nan()
        {
            break;
        }
        let start = pool.len();
        for k in iv.rows.0..iv.rows.1 {
            let p = pool[k];
            if p.eval(p.b0.clamp(iv.b1, iv.b2)) <= iv.upper {
                pool.push(p);
            }
        }
        let (parts, seen_here) = envelope_split(&pool, (start, pool.len()), iv.b1, iv.b2);
        link(&mut ivs, i, parts);
        seen = seen.min(seen_here);
    }
    Envelope { ivs, b_max }
}
