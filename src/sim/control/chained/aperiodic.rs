//! The aperiodic time-varying controls of section 3.3 (and 4.5): the dynamic-u1 control of \[58\]
//! and the augmented-x0 control of Tian and Li \[70\], both on the reordered chained form (4.1.1)
//! ([`Coords::Reordered`]): `x1' = u1`, `z' = u1 A z + B u2`, `z = (x2..xn)` (4.1.3), any n ≥ 3.
//!
//! Both drive x1 with a u1 that decays like one exponential mode, use that mode to scale z as in
//! (4.2.2), and close the loop with a constant linear gain on the scaled state. The text gives u1
//! for both but **not u2**; the u2 below is ours (a brief's reading, documented per law).
//!
//! **\[58\] ([`DynamicU1`])**: `u1' = −(k1 + ζ) u1 − k1 ζ x1`, `u1(0) = c_u ‖x(0)‖` (u1 is an internal
//! state). The virtual output `y_d = (k1 x1 + u1)/(k1 − ζ)` satisfies `y_d' = −ζ y_d` (section 3.3:
//! `y_d' = (k1 u1 + u1')/(k1 − ζ) = −ζ (u1 + k1 x1)/(k1 − ζ)`), so `y_d = y_d(0) e^{−ζt}`. The
//! other mode, `f = (ζ x1 + u1)/(ζ − k1)`, decays like `e^{−k1 t}`, and `u1 = −ζ y_d − k1 f`.
//! Scaling `ξi = zi / y_d^{n−1−i}` (like (4.2.2) with `e^{−βt}` replaced by y_d) gives, as (4.2.3),
//! `ξi' = (u1/y_d) ξ(i+1) + ζ (n−1−i) ξi`, `ξ(n−1)' = u2`, and `u1/y_d → −ζ`. We take
//! `u2 = −K ξ` with K placing the poles of the limit pair `(diag(ζ(n−2), …, ζ, 0) − ζ A, B)`.
//! y_d is computed from the state (x1, u1) at every evaluation, as a dynamic feedback would.
//!
//! **\[70\] ([`TianLi`])**: the augmented `x0' = x1, x1' = u1` (x0 an internal state, `x0(0)` =
//! [`TianLiParams::x0_aug`]) with closed-loop eigenvalues −α, −β (α > β > 0) has
//! `x0 = a e^{−αt} + b e^{−βt}`, `b = (α x0(0) + x1(0))/(α − β)`, `a = −(β x0(0) + x1(0))/(α − β)`,
//! hence `u1 = x0'' = α² a e^{−αt} + β² b e^{−βt} = e^{−βt} f(t)` with exactly the printed
//! `f(t) = β² (α x0(0) + x1(0))/(α − β) − α² (β x0(0) + x1(0))/(α − β) e^{−(α−β)t}` (tested against
//! the feedback `u1 = −(α + β) x1 − αβ x0` along a run). We implement the printed open-loop
//! `u1 = e^{−βt} f(t)`. Scaling `ξi = zi e^{(n−1−i)βt}` gives `ξi' = f(t) ξ(i+1) + β (n−1−i) ξi`;
//! `u2 = −K ξ` with K placing the poles of `(diag(β(n−2), …, β, 0) + f(∞) A, B)`,
//! `f(∞) = β² (α x0(0) + x1(0))/(α − β)`; `f(∞) = 0` (u1 then decays like e^{−αt}, too fast to
//! scale with e^{βt}) is refused, and so is `x1(0) = x0(0) = 0` (u1 ≡ 0).

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use super::sigma::{check_finite_state, place_poles, resolve_poles, validate_prefixed, visit_poles};
use super::{ChainedLaw, Coords};
use crate::sim::params::{ParamMeta, ParamVisitor, Tunable};
use crate::sim::SimError;

/// Largest exponent (natural log) the scalings may reach over the horizon before f64 overflows.
pub const MAX_SCALE_LN: f64 = 690.0;

/// The limit pair `(diag(rate (n−2), …, rate, 0) + shift A, B)` of the scaled z-subsystem,
/// `A` the upper shift of (4.1.3), `B = e_{n−1}`.
pub fn scaled_pair(n: usize, rate: f64, shift: f64) -> (DMatrix<f64>, DVector<f64>) {
    let m = n.saturating_sub(1);
    let mut a = DMatrix::zeros(m, m);
    for i in 0..m {
        a[(i, i)] = rate * (m - 1 - i) as f64;
        if i + 1 < m {
            a[(i, i + 1)] = shift;
        }
    }
    let mut b = DVector::zeros(m);
    if m > 0 {
        b[m - 1] = 1.0;
    }
    (a, b)
}

fn check_order(name: &str, n: usize) -> Result<(), SimError> {
    if n < 3 {
        return Err(SimError::Dimension(format!("{name}: needs a chained state of order n ≥ 3, got n = {n}")));
    }
    Ok(())
}

/// `u2 = −Σ K_i ξ_i` with `ξ_i = z_i s^{n−1−i}` (i = 1..n−1, `z = x[1..]`), no allocation.
#[inline]
fn scaled_feedback(gains: &[f64], x: &[f64], s: f64) -> f64 {
    let m = gains.len();
    let mut scale = 1.0;
    let mut u2 = 0.0;
    for i in (0..m).rev() {
        u2 -= gains[i] * x[i + 1] * scale;
        scale *= s;
    }
    u2
}

/// Tuning of the dynamic-u1 control of \[58\].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DynamicU1Params {
    /// Fast rate k1 of the u1 dynamics (1/s, k1 > ζ): the mode `(ζ x1 + u1)` decays like e^{−k1 t}.
    pub k1: f64,
    /// Slow rate ζ (1/s, 0 < ζ < k1): y_d, x1 and u1 decay like e^{−ζt}; the scaling rate.
    pub zeta: f64,
    /// u1(0) = c_u ‖x(0)‖ (1/s): how hard x1 is pushed off zero at the start.
    pub c_u: f64,
    /// The n − 1 closed-loop poles (1/s) of the scaled limit system; empty: −1, −1.5, −2, …
    pub poles: Vec<f64>,
}

impl Default for DynamicU1Params {
    fn default() -> Self {
        DynamicU1Params { k1: 2.0, zeta: 0.5, c_u: 1.0, poles: Vec::new() }
    }
}

impl Tunable for DynamicU1Params {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        v.real(ParamMeta::positive("k1", "1/s", 0.0, 100.0, "fast rate of the u1 dynamics (k1 > ζ)"), &mut self.k1);
        v.real(ParamMeta::positive("zeta", "1/s", 0.0, 100.0, "slow rate ζ: y_d = y_d(0) e^{−ζt}"), &mut self.zeta);
        v.real(ParamMeta::new("c_u", "1/s", -100.0, 100.0, "u1(0) = c_u ‖x(0)‖"), &mut self.c_u);
        visit_poles(v, &mut self.poles, "closed-loop pole of the scaled z-subsystem");
    }
}

/// The dynamic-u1 control of \[58\] (section 3.3) with our scaled linear u2.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DynamicU1 {
    /// Tuning.
    pub params: DynamicU1Params,
    gains: Vec<f64>,
}

impl DynamicU1 {
    /// A \[58\] law with the given tuning.
    pub fn new(params: DynamicU1Params) -> Self {
        DynamicU1 { params, gains: Vec::new() }
    }

    /// The gains K of `u2 = −K ξ` (after `start`).
    pub fn gains(&self) -> &[f64] {
        &self.gains
    }
}

impl ChainedLaw for DynamicU1 {
    fn id(&self) -> &'static str {
        "dynamic_u1"
    }
    fn label(&self) -> String {
        "dynamic u1 with y_d scaling [58] (section 3.3)".to_string()
    }
    fn coords(&self) -> Coords {
        Coords::Reordered
    }
    fn pure_feedback(&self) -> bool {
        false
    }
    fn internal_states(&self) -> usize {
        1
    }
    fn internal_names(&self) -> Vec<String> {
        vec!["u1".to_string()]
    }
    fn start(&mut self, x0: &[f64], horizon: f64, internal0: &mut [f64]) -> Result<(), SimError> {
        let n = x0.len();
        check_order("dynamic-u1 control [58]", n)?;
        check_finite_state(x0)?;
        let p = self.params.clone();
        validate_prefixed("dynamic_u1", &mut p.clone())?;
        if p.k1 <= p.zeta {
            return Err(SimError::invalid("dynamic_u1.k1", &format!("a number > zeta = {}", p.zeta), p.k1));
        }
        let poles = resolve_poles("dynamic_u1.poles", &p.poles, n - 1)?;
        let norm = x0.iter().map(|v| v * v).sum::<f64>().sqrt();
        let u10 = p.c_u * norm; // u1(t0) = c_u ‖x(t0)‖ (section 3.3)
        let yd0 = (p.k1 * x0[0] + u10) / (p.k1 - p.zeta);
        if !yd0.is_finite() || yd0.abs() <= 1e-12 * norm {
            return Err(SimError::Singular {
                what: "dynamic-u1 control [58]: y_d(0) = (k1 x1(0) + c_u ‖x(0)‖)/(k1 − ζ) is zero, so the \
                       scaling z_i / y_d^{n−1−i} is undefined; change dynamic_u1.c_u (or start off the origin)"
                    .to_string(),
                at: format!("y_d(0) = {yd0}"),
            });
        }
        let worst = (n - 2) as f64 * (p.zeta * horizon.max(0.0) - yd0.abs().ln());
        if worst > MAX_SCALE_LN {
            return Err(SimError::Singular {
                what: "dynamic-u1 control [58]: 1/y_d^{n−2} overflows f64 within the horizon; \
                       shorten it or reduce dynamic_u1.zeta"
                    .to_string(),
                at: format!("(n−2)(ζT − ln|y_d(0)|) = {worst}"),
            });
        }
        let (a, b) = scaled_pair(n, p.zeta, -p.zeta);
        self.gains = place_poles(&a, &b, &poles)?.iter().copied().collect();
        if let Some(u) = internal0.first_mut() {
            *u = u10;
        }
        Ok(())
    }
    fn control(&self, _t: f64, _t_seg: f64, x: &[f64], internal: &[f64], dinternal: &mut [f64]) -> [f64; 2] {
        let p = &self.params;
        let u1 = internal[0];
        // u1' = −(k1 + ζ) u1 − k1 ζ x1 (section 3.3)
        dinternal[0] = -(p.k1 + p.zeta) * u1 - p.k1 * p.zeta * x[0];
        // y_d = (k1 x1 + u1)/(k1 − ζ) (section 3.3); ξi = zi / y_d^{n−1−i}.
        let yd = (p.k1 * x[0] + u1) / (p.k1 - p.zeta);
        if yd == 0.0 || !yd.is_finite() {
            return [u1, 0.0];
        }
        let u2 = scaled_feedback(&self.gains, x, 1.0 / yd);
        [u1, if u2.is_finite() { u2 } else { 0.0 }]
    }
}

/// Tuning of the Tian–Li control \[70\].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TianLiParams {
    /// The larger eigenvalue magnitude α of the augmented (x0, x1) system (1/s, α > β).
    pub alpha: f64,
    /// The smaller eigenvalue magnitude β (1/s, 0 < β < α): u1 ~ e^{−βt}; the scaling rate.
    pub beta: f64,
    /// x0(0), the initial value of the augmented state x0' = x1 (units of x1 · s). With x1(0) = 0
    /// it alone moves x1 off zero.
    pub x0_aug: f64,
    /// The n − 1 closed-loop poles (1/s) of the scaled limit system; empty: −1, −1.5, −2, …
    pub poles: Vec<f64>,
}

impl Default for TianLiParams {
    fn default() -> Self {
        TianLiParams { alpha: 1.0, beta: 0.5, x0_aug: 1.0, poles: Vec::new() }
    }
}

impl Tunable for TianLiParams {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        v.real(
            ParamMeta::positive("alpha", "1/s", 0.0, 100.0, "larger augmented eigenvalue α (α > β)"),
            &mut self.alpha,
        );
        v.real(
            ParamMeta::positive("beta", "1/s", 0.0, 100.0, "smaller augmented eigenvalue β: u1 ~ e^{−βt}"),
            &mut self.beta,
        );
        v.real(
            ParamMeta::new("x0_aug", "m·s", -100.0, 100.0, "initial value of the augmented state x0"),
            &mut self.x0_aug,
        );
        visit_poles(v, &mut self.poles, "closed-loop pole of the scaled z-subsystem");
    }
}

/// The Tian–Li control \[70\] (section 3.3) with our scaled linear u2.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TianLi {
    /// Tuning.
    pub params: TianLiParams,
    gains: Vec<f64>,
    /// `β² b` and `α² a` of `u1 = β² b e^{−βt} + α² a e^{−αt}`.
    coef_beta: f64,
    coef_alpha: f64,
}

impl TianLi {
    /// A \[70\] law with the given tuning.
    pub fn new(params: TianLiParams) -> Self {
        TianLi { params, ..TianLi::default() }
    }

    /// The gains K of `u2 = −K ξ` (after `start`).
    pub fn gains(&self) -> &[f64] {
        &self.gains
    }

    /// f(t) of section 3.3 (after `start`): `u1 = e^{−βt} f(t)`.
    pub fn f(&self, t: f64) -> f64 {
        self.coef_beta + self.coef_alpha * (-(self.params.alpha - self.params.beta) * t).exp()
    }
}

impl ChainedLaw for TianLi {
    fn id(&self) -> &'static str {
        "tian_li"
    }
    fn label(&self) -> String {
        "Tian–Li augmented x0 [70] (section 3.3)".to_string()
    }
    fn coords(&self) -> Coords {
        Coords::Reordered
    }
    fn pure_feedback(&self) -> bool {
        false
    }
    fn internal_states(&self) -> usize {
        1
    }
    fn internal_names(&self) -> Vec<String> {
        vec!["x0".to_string()]
    }
    fn start(&mut self, x0: &[f64], horizon: f64, internal0: &mut [f64]) -> Result<(), SimError> {
        let n = x0.len();
        check_order("Tian–Li control [70]", n)?;
        check_finite_state(x0)?;
        let p = self.params.clone();
        validate_prefixed("tian_li", &mut p.clone())?;
        if p.alpha <= p.beta {
            return Err(SimError::invalid("tian_li.alpha", &format!("a number > beta = {}", p.beta), p.alpha));
        }
        let poles = resolve_poles("tian_li.poles", &p.poles, n - 1)?;
        let (al, be, x00, x10) = (p.alpha, p.beta, p.x0_aug, x0[0]);
        if x00 == 0.0 && x10 == 0.0 {
            return Err(SimError::Singular {
                what: "Tian–Li control [70]: x1(0) = 0 and x0(0) = 0 give u1 ≡ 0, which never leaves the \
                       singular set; set tian_li.x0_aug ≠ 0"
                    .to_string(),
                at: "x1(0) = 0, x0(0) = 0".to_string(),
            });
        }
        // f(t) of section 3.3: f = β² (α x0 + x1)/(α − β) − α² (β x0 + x1)/(α − β) e^{−(α−β)t}.
        let f_inf = be * be * (al * x00 + x10) / (al - be);
        self.coef_beta = f_inf;
        self.coef_alpha = -al * al * (be * x00 + x10) / (al - be);
        if !f_inf.is_finite() || f_inf.abs() <= 1e-12 * (1.0 + x00.abs() + x10.abs()) * be * be {
            return Err(SimError::Singular {
                what: "Tian–Li control [70]: α x0(0) + x1(0) = 0, so f(∞) = 0 and u1 decays like e^{−αt}; the \
                       limit pair of the e^{βt} scaling is uncontrollable; change tian_li.x0_aug"
                    .to_string(),
                at: format!("α x0(0) + x1(0) = {}", al * x00 + x10),
            });
        }
        let worst = (n - 2) as f64 * be * horizon.max(0.0);
        if worst > MAX_SCALE_LN {
            return Err(SimError::Singular {
                what: "Tian–Li control [70]: the scaling e^{(n−2)βt} overflows f64 within the horizon; \
                       shorten it or reduce tian_li.beta"
                    .to_string(),
                at: format!("(n−2)βT = {worst}"),
            });
        }
        let (a, b) = scaled_pair(n, be, f_inf);
        self.gains = place_poles(&a, &b, &poles)?.iter().copied().collect();
        if let Some(x0a) = internal0.first_mut() {
            *x0a = x00;
        }
        Ok(())
    }
    fn control(&self, t: f64, _t_seg: f64, x: &[f64], _internal: &[f64], dinternal: &mut [f64]) -> [f64; 2] {
        dinternal[0] = x[0]; // x0' = x1 (section 3.3)
        let eb = (self.params.beta * t).exp();
        let u1 = self.f(t) / eb; // u1 = e^{−βt} f(t)
                                 // ξi = zi e^{(n−1−i)βt}
        let u2 = scaled_feedback(&self.gains, x, eb);
        [u1, if u2.is_finite() { u2 } else { 0.0 }]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::control::chained::metrics::measure;
    use crate::sim::control::chained::sigma::tests::assert_places;
    use crate::sim::control::chained::simulate_law;
    use crate::sim::control::chained::LawRun;

    fn log_rate(run: &LawRun, t0: f64, t1: f64) -> f64 {
        let n = run.norms();
        let k = |t: f64| (t * 1000.0).round() as usize;
        (n[k(t1)] / n[k(t0)]).ln() / (t1 - t0)
    }

    #[test]
    fn gains_place_the_poles_of_the_limit_pairs() {
        for n in 3..=6 {
            let poles = crate::sim::control::chained::sigma::default_poles(n - 1);
            let (a, b) = scaled_pair(n, 0.5, -0.5);
            let mut law = DynamicU1::default();
            let mut x0 = vec![0.0; n];
            x0[n - 1] = 1.0;
            law.start(&x0, 30.0, &mut [0.0]).unwrap();
            let k = DVector::from_vec(law.gains().to_vec());
            assert_places(&a, &b, &k, &poles);
            let mut law = TianLi::default();
            law.start(&x0, 30.0, &mut [0.0]).unwrap();
            let (a, b) = scaled_pair(n, 0.5, 0.5);
            let k = DVector::from_vec(law.gains().to_vec());
            assert_places(&a, &b, &k, &poles);
        }
    }

    #[test]
    fn scaled_dynamics_match_the_derivation() {
        // ξi' = s ξ(i+1) + rate (n−1−i) ξi for ξi = zi σ^{n−1−i}, σ' = rate σ, z' = u1 A z + B u2,
        // with s = u1 σ: check the limit matrix by finite differences at one instant.
        let (n, rate) = (4, 0.3);
        let (a, b) = scaled_pair(n, rate, 0.8);
        let z = [0.4, -0.2, 0.7];
        let (sigma, u2) = (1.7, 0.25);
        let u1 = 0.8 / sigma; // so that u1 σ = 0.8, the shift of the pair
        let xi = |z: &[f64], s: f64| -> Vec<f64> { (0..3).map(|i| z[i] * s.powi(2 - i as i32)).collect() };
        let dz = [u1 * z[1], u1 * z[2], u2];
        let h = 1e-6;
        let zp: Vec<f64> = (0..3).map(|i| z[i] + h * dz[i]).collect();
        let zm: Vec<f64> = (0..3).map(|i| z[i] - h * dz[i]).collect();
        let sp = sigma * (rate * h).exp();
        let sm = sigma * (-rate * h).exp();
        let pred = &a * DVector::from_vec(xi(&z, sigma)) + &b * u2;
        for i in 0..3 {
            let fd = (xi(&zp, sp)[i] - xi(&zm, sm)[i]) / (2.0 * h);
            assert!((fd - pred[i]).abs() < 1e-6, "{i}: {fd} vs {}", pred[i]);
        }
    }

    #[test]
    fn virtual_output_decays_like_exp_minus_zeta_t() {
        let mut law = DynamicU1::default();
        let run = simulate_law(&mut law, &[0.0, 0.0, 1.0], 1e-3, 10.0).unwrap();
        let p = &law.params;
        let yd = |k: usize| (p.k1 * run.x[k][0] + run.internal[k][0]) / (p.k1 - p.zeta);
        assert!((yd(0) - 2.0 / 3.0).abs() < 1e-15);
        for k in [1000, 5000, 10000] {
            let want = yd(0) * (-p.zeta * run.t[k]).exp();
            assert!((yd(k) / want - 1.0).abs() < 1e-10, "t {}: {} vs {want}", run.t[k], yd(k));
        }
    }

    #[test]
    fn f_is_the_closed_form_of_the_augmented_feedback() {
        // u1 = e^{−βt} f(t) equals the feedback −(α + β) x1 − αβ x0 along the run.
        let mut law = TianLi::default();
        let run = simulate_law(&mut law, &[0.3, 0.0, 1.0], 1e-3, 10.0).unwrap();
        let (al, be) = (law.params.alpha, law.params.beta);
        for k in (0..run.t.len()).step_by(997) {
            let fb = -(al + be) * run.x[k][0] - al * be * run.internal[k][0];
            assert!((run.u1[k] - fb).abs() < 1e-9, "t {}: {} vs {fb}", run.t[k], run.u1[k]);
        }
    }

    #[test]
    fn refuses_degenerate_starts_and_bad_parameters() {
        let x0 = [0.0, 0.0, 1.0];
        let mut law = TianLi::new(TianLiParams { x0_aug: 0.0, ..TianLiParams::default() });
        assert!(matches!(law.start(&x0, 30.0, &mut [0.0]), Err(SimError::Singular { .. })));
        // α x0(0) + x1(0) = 0: f(∞) = 0.
        let mut law = TianLi::new(TianLiParams { x0_aug: -1.0, ..TianLiParams::default() });
        assert!(matches!(law.start(&[1.0, 0.0, 1.0], 30.0, &mut [0.0]), Err(SimError::Singular { .. })));
        let mut law = TianLi::new(TianLiParams { alpha: 0.4, ..TianLiParams::default() });
        match law.start(&x0, 30.0, &mut [0.0]) {
            Err(SimError::InvalidParameter { name, .. }) => assert_eq!(name, "tian_li.alpha"),
            other => panic!("{other:?}"),
        }
        let mut law = DynamicU1::new(DynamicU1Params { zeta: 3.0, ..DynamicU1Params::default() });
        match law.start(&x0, 30.0, &mut [0.0]) {
            Err(SimError::InvalidParameter { name, .. }) => assert_eq!(name, "dynamic_u1.k1"),
            other => panic!("{other:?}"),
        }
        // y_d(0) = 0: c_u = 0 with x1(0) = 0, and the origin itself.
        let mut law = DynamicU1::new(DynamicU1Params { c_u: 0.0, ..DynamicU1Params::default() });
        assert!(matches!(law.start(&x0, 30.0, &mut [0.0]), Err(SimError::Singular { .. })));
        assert!(matches!(DynamicU1::default().start(&[0.0; 3], 30.0, &mut [0.0]), Err(SimError::Singular { .. })));
        let mut law = DynamicU1::new(DynamicU1Params { poles: vec![-1.0, -2.0, -3.0], ..DynamicU1Params::default() });
        match law.start(&x0, 30.0, &mut [0.0]) {
            Err(SimError::InvalidParameter { name, .. }) => assert_eq!(name, "dynamic_u1.poles"),
            other => panic!("{other:?}"),
        }
        assert!(matches!(TianLi::default().start(&[0.0; 2], 30.0, &mut [0.0]), Err(SimError::Dimension(_))));
        // A horizon over which the scaling overflows.
        assert!(matches!(TianLi::default().start(&x0, 2000.0, &mut [0.0]), Err(SimError::Singular { .. })));
    }

    #[test]
    fn dynamic_u1_is_smooth_and_exponential_from_the_literal_start() {
        let mut law = DynamicU1::default();
        let run = simulate_law(&mut law, &[0.0, 0.0, 1.0], 1e-3, 30.0).unwrap();
        let m = measure(&run, law.id(), &law.label(), law.pure_feedback());
        eprintln!("dynamic_u1 literal: {m:?}, |x(30)| = {:.3e}", run.norms()[30000]);
        assert!(m.max_jump < 0.02, "{}", m.max_jump);
        assert!(m.settling_time_2pct.unwrap() < 15.0);
        // Exponential: the log-norm falls at a steady rate of at least ζ = 0.5.
        let (r1, r2) = (log_rate(&run, 10.0, 20.0), log_rate(&run, 20.0, 30.0));
        assert!(r1 < -0.45 && r2 < -0.45, "{r1} {r2}");
        assert!(m.sign_changes <= 2, "aperiodic: {}", m.sign_changes);
    }

    #[test]
    fn tian_li_is_smooth_and_exponential_from_the_literal_start() {
        let mut law = TianLi::default();
        let run = simulate_law(&mut law, &[0.0, 0.0, 1.0], 1e-3, 30.0).unwrap();
        let m = measure(&run, law.id(), &law.label(), law.pure_feedback());
        eprintln!("tian_li literal: {m:?}, |x(30)| = {:.3e}", run.norms()[30000]);
        assert!(m.max_jump < 0.02, "{}", m.max_jump);
        assert!(m.settling_time_2pct.unwrap() < 15.0);
        let (r1, r2) = (log_rate(&run, 10.0, 20.0), log_rate(&run, 20.0, 30.0));
        assert!(r1 < -0.45 && r2 < -0.45, "{r1} {r2}");
        assert!(m.sign_changes <= 2, "aperiodic: {}", m.sign_changes);
    }

    #[test]
    fn higher_order_chains_converge() {
        let x0 = [0.2, -0.3, 0.5, 1.0];
        let mut law = DynamicU1::default();
        let run = simulate_law(&mut law, &x0, 1e-3, 30.0).unwrap();
        assert!(run.norms()[30000] < 1e-4, "{}", run.norms()[30000]);
        let mut law = TianLi::default();
        let run = simulate_law(&mut law, &x0, 1e-3, 30.0).unwrap();
        assert!(run.norms()[30000] < 1e-4, "{}", run.norms()[30000]);
    }
}
