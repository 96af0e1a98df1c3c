//! The Teel–Murray–Walsh periodic time-varying control on the power form (section 3.3, and
//! again after (4.5.1)), any n ≥ 3, [`Coords::Power`].
//!
//! **What the text prints** (section 3.3):
//!
//! ```text
//! u1 = −ξ1 − (Σ_{j=1}^{n−2} ξ_{j+2}²)(sin t − cos t)
//! u2 = −ξ2 − (Σ_{j=1}^{n−2} c_j ξ_{j+2}) cos(j t)
//! ```
//!
//! The second line has `cos(j t)` outside the sum over j, which does not parse (j is the
//! summation index); the copy after (4.5.1) also writes `x_{j+2}` for `ξ_{j+2}`. **What we
//! implement**: `u2 = −ξ2 − Σ_{j=1}^{n−2} c_j ξ_{j+2} cos(j t)`, all in power-form coordinates
//! (1.3.2): `ξ1' = u1`, `ξk' = ξ1^{k−2}/(k−2)! · u2`. The text gives no values for c_j.
//!
//! *Sign of c_j.* Averaging the n = 3 loop: the forcing `−ξ3²(sin t − cos t)` through
//! `ξ1' = −ξ1 + …` makes `ξ1 ≈ ξ3² cos t`; `u2 ≈ c1 ξ3 (sin t − cos t)/2`; so the average of
//! `ξ3' = ξ1 u2` is `−c1 ξ3³/4`. Hence **c1 > 0 stabilises** (c1 < 0 drives ξ3 away), and the
//! decay is only algebraic, `ξ3 ≈ ξ3(0)/√(1 + c1 ξ3(0)² t/2)`: asymptotic, not exponential, as
//! Table 4.1 says. The simulation tests below confirm both (from ξ(0) = (0, 0, 1): ξ3(30) =
//! 0.2506 against the averaged prediction 0.25). Default: `c_j = 1` for every j. For n = 4 the
//! same averaging gives `ξ4' ≈ −c2 ξ4 S²/10` (S = ξ3² + ξ4²), so c2 > 0 too, and the decay of
//! ξ4 is slower still (tested: ‖ξ‖ from 0.71 to 0.46 in 30 s from (0, 0, 0.5, 0.5)).

use serde::{Deserialize, Serialize};

use super::sigma::{check_finite_state, validate_prefixed};
use super::{ChainedLaw, Coords};
use crate::sim::params::{ParamMeta, ParamVisitor, Tunable};
use crate::sim::SimError;

/// Tuning of the periodic control.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PeriodicParams {
    /// Gains c_1..c_{n−2} of `u2 = −ξ2 − Σ c_j ξ_{j+2} cos(j t)` (dimensionless; positive values
    /// stabilise, larger is faster up to the averaging limit); empty means all 1.
    pub c: Vec<f64>,
}

impl Tunable for PeriodicParams {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        for (j, c) in self.c.iter_mut().enumerate() {
            let name = format!("c.{j}");
            v.real(ParamMeta::new(&name, "", -100.0, 100.0, "gain c_j of ξ_{j+2} cos(j t) in u2"), c);
        }
    }
}

/// The periodic time-varying control of section 3.3 on the power form.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Periodic {
    /// Tuning.
    pub params: PeriodicParams,
    /// The gains in use (set by `start`).
    gains: Vec<f64>,
    trig: super::TrigCache,
}

impl Periodic {
    /// A periodic control with the given tuning.
    pub fn new(params: PeriodicParams) -> Self {
        Periodic { params, gains: Vec::new(), trig: Default::default() }
    }
}

impl ChainedLaw for Periodic {
    fn id(&self) -> &'static str {
        "periodic"
    }
    fn label(&self) -> String {
        "Teel–Murray–Walsh periodic, power form (section 3.3)".to_string()
    }
    fn coords(&self) -> Coords {
        Coords::Power
    }
    fn pure_feedback(&self) -> bool {
        true
    }
    fn start(&mut self, x0: &[f64], _horizon: f64, _internal0: &mut [f64]) -> Result<(), SimError> {
        let n = x0.len();
        if n < 3 {
            return Err(SimError::Dimension(format!("periodic control: needs n ≥ 3, got n = {n}")));
        }
        check_finite_state(x0)?;
        validate_prefixed("periodic", &mut self.params.clone())?;
        let c = &self.params.c;
        if !c.is_empty() && c.len() != n - 2 {
            return Err(SimError::invalid(
                "periodic.c",
                &format!("{} gains c_1..c_{} (or none for all 1)", n - 2, n - 2),
                format!("{} gains", c.len()),
            ));
        }
        self.gains = if c.is_empty() { vec![1.0; n - 2] } else { c.clone() };
        Ok(())
    }
    fn control(&self, t: f64, _t_seg: f64, xi: &[f64], _internal: &[f64], _dinternal: &mut [f64]) -> [f64; 2] {
        let (s, c) = self.trig.sin_cos(t);
        // Σ_j ξ_{j+2}² and Σ_j c_j ξ_{j+2} cos(j t), with cos(j t) by the Chebyshev recurrence.
        let mut sq = 0.0;
        let mut lin = 0.0;
        let (mut cos_prev, mut cos_j) = (1.0, c);
        for (j, cj) in self.gains.iter().enumerate() {
            let v = xi[j + 2];
            sq += v * v;
            lin += cj * v * cos_j;
            let next = 2.0 * c * cos_j - cos_prev;
            cos_prev = cos_j;
            cos_j = next;
        }
        // Section 3.3.
        [-xi[0] - sq * (s - c), -xi[1] - lin]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::control::chained::metrics::measure;
    use crate::sim::control::chained::simulate_law;

    #[test]
    fn control_uses_cos_jt_inside_the_sum() {
        let mut law = Periodic::new(PeriodicParams { c: vec![2.0, 3.0] });
        law.start(&[0.0; 4], 1.0, &mut []).unwrap();
        let t = 0.7_f64;
        let xi = [0.1, 0.2, 0.3, 0.4];
        let u = law.control(t, t, &xi, &[], &mut []);
        let u1 = -0.1 - (0.09 + 0.16) * (t.sin() - t.cos());
        let u2 = -0.2 - (2.0 * 0.3 * t.cos() + 3.0 * 0.4 * (2.0 * t).cos());
        assert!((u[0] - u1).abs() < 1e-15 && (u[1] - u2).abs() < 1e-15, "{u:?}");
    }

    #[test]
    fn refuses_bad_sizes() {
        assert!(matches!(Periodic::default().start(&[0.0; 2], 1.0, &mut []), Err(SimError::Dimension(_))));
        let mut law = Periodic::new(PeriodicParams { c: vec![1.0] });
        match law.start(&[0.0; 4], 1.0, &mut []) {
            Err(SimError::InvalidParameter { name, .. }) => assert_eq!(name, "periodic.c"),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn literal_start_decays_slowly_with_positive_c_and_grows_with_negative_c() {
        // Power-form ξ(0) = (0, 0, 1).
        let x0 = [0.0, 0.0, 1.0];
        let mut law = Periodic::default();
        let run = simulate_law(&mut law, &x0, 1e-3, 30.0).unwrap();
        let m = measure(&run, law.id(), &law.label(), law.pure_feedback());
        let norms = run.norms();
        let xi3 = |k: usize| Coords::Power.from_reordered(&run.x[k])[2].abs();
        eprintln!("periodic literal: {m:?}, |x(30)| = {:.3e}, |ξ3(30)| = {:.3e}", norms[30000], xi3(30000));
        // Asymptotic, algebraic: ξ3 ≈ 1/√(1 + t/2) ≈ 0.25 at t = 30; no 5 % settling in 30 s.
        assert_eq!(m.settling_time_5pct, None);
        assert!(xi3(30000) < 0.5 && xi3(30000) > 0.1, "{}", xi3(30000));
        assert!(xi3(30000) < xi3(10000) && xi3(10000) < xi3(0));
        // It oscillates and is smooth.
        assert!(m.sign_changes >= 8 && m.max_jump < 0.01, "{m:?}");
        // The opposite sign of c1 does not converge.
        let mut bad = Periodic::new(PeriodicParams { c: vec![-1.0] });
        let r = simulate_law(&mut bad, &x0, 1e-3, 30.0);
        if let Ok(r) = r {
            let x = Coords::Power.from_reordered(&r.x[r.x.len() - 1]);
            assert!(x[2].abs() > 1.0, "c1 = −1 should not converge: ξ3(30) = {}", x[2]);
        }
    }

    #[test]
    fn physical_start_converges_exponentially() {
        // (4.1.1) (0, 0, 1) = chained (0, 1, 0) = power (0, 1, 0): ξ3 stays 0, u = (−ξ1, −ξ2).
        let x0 = Coords::Power.from_reordered(&[0.0, 0.0, 1.0]);
        let mut law = Periodic::default();
        let run = simulate_law(&mut law, &x0, 1e-3, 30.0).unwrap();
        let m = measure(&run, law.id(), &law.label(), law.pure_feedback());
        eprintln!("periodic physical (power ξ0 = {x0:?}): {m:?}");
        assert!((m.settling_time_2pct.unwrap() - 0.02_f64.ln().abs()).abs() < 0.01);
    }

    #[test]
    fn fourth_order_decays_with_default_gains() {
        let x0 = [0.0, 0.0, 0.5, 0.5];
        let mut law = Periodic::default();
        let run = simulate_law(&mut law, &x0, 1e-3, 30.0).unwrap();
        let n = run.norms();
        eprintln!("periodic n = 4: |x| at 0, 10, 20, 30 s: {} {} {} {}", n[0], n[10000], n[20000], n[30000]);
        // Decays, slowly: the averaged ξ4 rate is −c2 ξ4 S²/10 with S = ξ3² + ξ4² (module doc).
        assert!(n[30000] < 0.7 * n[0] && n[20000] < n[10000] && n[10000] < n[0]);
        let x = Coords::Power.from_reordered(&run.x[30000]);
        assert!(x[2].abs() < 0.5 && x[3].abs() < 0.5, "{x:?}");
    }
}
