//! Sine and cosine along an integrator's stages: an RK4 stage moves an angle by a small turn d,
//! and sin(a + d), cos(a + d) follow from sin a, cos a by the angle-addition formulas with Taylor
//! polynomials of sin d, cos d, one library call per step instead of one per stage.

/// [sin a, cos a].
pub fn sin_cos2(a: f64) -> [f64; 2] {
    let (s, c) = a.sin_cos();
    [s, c]
}

/// [sin(a + d), cos(a + d)] from `sc` = [sin a, cos a]: for |d| ≤ 0.1 (an RK4 stage's turn) with
/// Taylor polynomials of sin d and cos d (the first omitted terms, d¹³/13! and d¹⁴/14!, are below
/// 1e-22), otherwise with a library call. The polynomials run on precomputed coefficients
/// (multiplications, no divisions).
#[inline]
pub fn rotate(sc: [f64; 2], a: f64, d: f64) -> [f64; 2] {
    if d.abs() > 0.1 {
        return sin_cos2(a + d);
    }
    turn(sc, small_sin_cos(d))
}

/// [`rotate`] for the turns of one short step, |d| ≤ [`SHORT_TURN`] = 2⁻⁸ (a 1 ms step at up to
/// 3.9 rad/s): shorter polynomials, sin d = d − d³/3! + d⁵/5!, cos d = 1 − d²/2 + d⁴/4! − d⁶/6!
/// (the first omitted terms, d⁷/7! ≤ 3e-21 and d⁸/8! ≤ 1e-24, are under 1 % of an ulp of sin d
/// and cos d there), [`rotate`] beyond. Within an ulp of 1 of [`rotate`] (tested); the chapter 4–5
/// vehicle loop turns its sines and cosines by it about ten times a step.
#[inline]
pub fn rotate_short(sc: [f64; 2], a: f64, d: f64) -> [f64; 2] {
    if d.abs() > SHORT_TURN {
        return rotate(sc, a, d);
    }
    let d2 = d * d;
    let sd = d + d * d2 * (-1.0 / 6.0 + d2 * (1.0 / 120.0));
    let cd = 1.0 + d2 * (-1.0 / 2.0 + d2 * (1.0 / 24.0 + d2 * (-1.0 / 720.0)));
    turn(sc, [sd, cd])
}

/// The largest turn [`rotate_short`] serves with its short polynomials, rad.
pub const SHORT_TURN: f64 = 1.0 / 256.0;

/// [sin d, cos d] by the Taylor polynomials of [`rotate`] (|d| ≤ 0.1).
#[inline(always)]
fn small_sin_cos(d: f64) -> [f64; 2] {
    const S: [f64; 5] = [-1.0 / 6.0, 1.0 / 120.0, -1.0 / 5040.0, 1.0 / 362_880.0, -1.0 / 39_916_800.0];
    const C: [f64; 6] = [-1.0 / 2.0, 1.0 / 24.0, -1.0 / 720.0, 1.0 / 40_320.0, -1.0 / 3_628_800.0, 1.0 / 479_001_600.0];
    let d2 = d * d;
    let sd = d + d * d2 * (S[0] + d2 * (S[1] + d2 * (S[2] + d2 * (S[3] + d2 * S[4]))));
    let cd = 1.0 + d2 * (C[0] + d2 * (C[1] + d2 * (C[2] + d2 * (C[3] + d2 * (C[4] + d2 * C[5])))));
    [sd, cd]
}

/// [sin(a + d), cos(a + d)] from [sin a, cos a] and [sin d, cos d].
#[inline(always)]
fn turn(sc: [f64; 2], [sd, cd]: [f64; 2]) -> [f64; 2] {
    [sc[0] * cd + sc[1] * sd, sc[1] * cd - sc[0] * sd]
}

/// `out[i] = rotate(sc[i], a(i), d[i])` for every i, bit for bit. The polynomials run over all
/// entries in one loop of independent iterations (which the compiler vectorises), the library
/// only where |d| > 0.1.
pub fn rotate_each(sc: &[[f64; 2]], a: impl Fn(usize) -> f64, d: &[f64], out: &mut [[f64; 2]]) {
    let n = sc.len().min(d.len()).min(out.len());
    let (sc, d, out) = (&sc[..n], &d[..n], &mut out[..n]);
    for (o, &d) in out.iter_mut().zip(d) {
        *o = small_sin_cos(d);
    }
    for (i, o) in out.iter_mut().enumerate() {
        *o = if d[i].abs() > 0.1 { sin_cos2(a(i) + d[i]) } else { turn(sc[i], *o) };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The short step's rotation is the full one's to an ulp of 1 over |d| ≤ 2⁻⁸ (and exactly it
    /// beyond), and the library's to a few ulp.
    #[test]
    fn short_rotation_is_the_full_one() {
        let mut rng = crate::sim::math::rng::Rng::new(12);
        let (mut worst, mut differ): (f64, usize) = (0.0, 0);
        for k in 0..100_000 {
            let a = rng.uniform(-4.0, 4.0);
            let d = rng.uniform(-SHORT_TURN, SHORT_TURN) * if k % 4 == 0 { 1e-3 } else { 1.0 };
            let sc = sin_cos2(a);
            let (got, full) = (rotate_short(sc, a, d), rotate(sc, a, d));
            // (In ulps of 1: sines and cosines near 0 carry the absolute rounding of the turn.)
            for i in 0..2 {
                worst = worst.max((got[i] - full[i]).abs() / f64::EPSILON);
            }
            differ += usize::from(got != full);
            let want = sin_cos2(a + d);
            assert!((got[0] - want[0]).abs() < 1e-15 && (got[1] - want[1]).abs() < 1e-15);
        }
        assert!(worst <= 1.0, "{worst} ulp");
        eprintln!("{differ} of 100000 differ from rotate in the last bit");
        assert_eq!(rotate_short(sin_cos2(1.0), 1.0, 0.01), rotate(sin_cos2(1.0), 1.0, 0.01));
    }

    /// The stage rotation agrees with the library's sin and cos to a few ulp (headings within 4 rad:
    /// farther out the rounding of a + d itself, ~ulp(a), dominates), and falls back to
    /// the library beyond |d| = 0.1.
    #[test]
    fn stage_rotation_matches_sin_cos() {
        let mut rng = crate::sim::math::rng::Rng::new(11);
        let mut worst: f64 = 0.0;
        for _ in 0..100_000 {
            let a = rng.uniform(-4.0, 4.0);
            let d = rng.uniform(-0.1, 0.1);
            let got = rotate(sin_cos2(a), a, d);
            let want = sin_cos2(a + d);
            worst = worst.max((got[0] - want[0]).abs()).max((got[1] - want[1]).abs());
        }
        assert!(worst < 1e-15, "{worst:e}");
        assert_eq!(rotate(sin_cos2(1.0), 1.0, 0.5), sin_cos2(1.5));
    }

    /// `rotate_each` gives `rotate`'s bits entry by entry, on both sides of |d| = 0.1.
    #[test]
    fn rotate_each_is_rotate() {
        let mut rng = crate::sim::math::rng::Rng::new(5);
        let a: Vec<f64> = (0..37).map(|_| rng.uniform(-4.0, 4.0)).collect();
        let d: Vec<f64> =
            (0..37).map(|k| if k % 5 == 0 { rng.uniform(-0.3, 0.3) } else { rng.uniform(-0.1, 0.1) }).collect();
        let sc: Vec<[f64; 2]> = a.iter().map(|&a| sin_cos2(a)).collect();
        let mut out = vec![[0.0; 2]; 37];
        rotate_each(&sc, |i| a[i], &d, &mut out);
        assert!(d.iter().any(|d| d.abs() > 0.1));
        for i in 0..37 {
            assert_eq!(out[i], rotate(sc[i], a[i], d[i]), "entry {i}");
        }
    }
}
