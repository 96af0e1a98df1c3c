//! Table 4.1 made measurable: settling times, peaks, jumps and oscillations of a [`LawRun`].
//!
//! Table 4.1 of the text compares the laws by words (continuity, convergence, oscillation,
//! stability region). Here each word becomes a number computed from a simulated run:
//!
//! - *convergence*: [`settling_time`] at 2 % and 5 % of ‖x(0)‖ (None when the run never settles);
//! - *continuity*: `max_jump`, the largest change of an input between two samples (a smooth law
//!   gives O(dt), a switching law O(1));
//! - *oscillation*: `sign_changes` of u1 and u2 after the transient;
//! - *pure feedback*: the law's own [`super::ChainedLaw::pure_feedback`].

use serde::Serialize;

use super::LawRun;

/// Inputs with `|u| ≤ SIGN_FLOOR · peak` are treated as zero when counting sign changes.
pub const SIGN_FLOOR: f64 = 1e-9;

/// The measurable columns of Table 4.1 for one law.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ControllerMetrics {
    /// The law's id.
    pub id: String,
    /// The law's label.
    pub label: String,
    /// Earliest time after which ‖x‖ ≤ 2 % of ‖x(0)‖ for the rest of the run (s).
    pub settling_time_2pct: Option<f64>,
    /// Earliest time after which ‖x‖ ≤ 5 % of ‖x(0)‖ for the rest of the run (s).
    pub settling_time_5pct: Option<f64>,
    /// max |u1|.
    pub peak_u1: f64,
    /// max |u2|.
    pub peak_u2: f64,
    /// Largest |u(t_{k+1}) − u(t_k)| over both inputs.
    pub max_jump: f64,
    /// Sign changes of u1 plus those of u2 after the transient (from the 5 % settling time, or
    /// from half the horizon when the run never settles).
    pub sign_changes: usize,
    /// Whether the law is a pure feedback.
    pub pure_feedback: bool,
}

/// The earliest sample time after which `norm ≤ fraction · norm\[0\]` for the rest of the run.
///
/// `None` when the last sample is outside (or there are no samples); `Some(0)` when `norm\[0\] = 0`.
pub fn settling_time(t: &[f64], norm: &[f64], fraction: f64) -> Option<f64> {
    let len = t.len().min(norm.len());
    if len == 0 {
        return None;
    }
    if norm[0] == 0.0 {
        return Some(0.0);
    }
    let bound = fraction * norm[0];
    let outside = |v: f64| v.is_nan() || v > bound;
    if outside(norm[len - 1]) {
        return None;
    }
    match norm[..len].iter().rposition(|v| outside(*v)) {
        Some(k) => Some(t[k + 1]),
        None => Some(t[0]),
    }
}

/// Largest `|a[k+1] − a[k]|` over consecutive samples (0 for fewer than two).
pub fn max_jump(a: &[f64]) -> f64 {
    a.windows(2).map(|w| (w[1] - w[0]).abs()).fold(0.0, f64::max)
}

/// Number of sign changes of `u` over the samples with `t ≥ from`, ignoring samples with
/// `|u| ≤ SIGN_FLOOR · max|u|` (max over the whole signal).
pub fn sign_changes(t: &[f64], u: &[f64], from: f64) -> usize {
    let peak = u.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let floor = SIGN_FLOOR * peak;
    let mut last = 0.0_f64;
    let mut count = 0;
    for (&tk, &uk) in t.iter().zip(u) {
        if tk < from || uk.is_nan() || uk.abs() <= floor {
            continue;
        }
        if last != 0.0 && (uk > 0.0) != (last > 0.0) {
            count += 1;
        }
        last = uk;
    }
    count
}

/// The metrics of one run of a law.
pub fn measure(run: &LawRun, id: &str, label: &str, pure_feedback: bool) -> ControllerMetrics {
    measure_with_norms(run, &run.norms(), id, label, pure_feedback)
}

/// [`measure`] with ‖x(t_k)‖ per sample given.
pub fn measure_with_norms(
    run: &LawRun,
    norms: &[f64],
    id: &str,
    label: &str,
    pure_feedback: bool,
) -> ControllerMetrics {
    let s2 = settling_time(&run.t, norms, 0.02);
    let s5 = settling_time(&run.t, norms, 0.05);
    let peak = |u: &[f64]| u.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let from = s5.unwrap_or_else(|| run.t.last().copied().unwrap_or(0.0) / 2.0);
    ControllerMetrics {
        id: id.to_string(),
        label: label.to_string(),
        settling_time_2pct: s2,
        settling_time_5pct: s5,
        peak_u1: peak(&run.u1),
        peak_u2: peak(&run.u2),
        max_jump: max_jump(&run.u1).max(max_jump(&run.u2)),
        sign_changes: sign_changes(&run.t, &run.u1, from) + sign_changes(&run.t, &run.u2, from),
        pure_feedback,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settling_time_is_the_last_exit_not_the_first_entry() {
        let t: Vec<f64> = (0..6).map(|k| k as f64).collect();
        // Enters the 5 % band at t = 2, leaves it at t = 3, is back from t = 4 on.
        let norm = [1.0, 0.5, 0.04, 0.06, 0.03, 0.01];
        assert_eq!(settling_time(&t, &norm, 0.05), Some(4.0));
        assert_eq!(settling_time(&t, &norm, 0.02), Some(5.0));
        assert_eq!(settling_time(&t, &norm, 0.6), Some(1.0));
        // Last sample outside: never settles.
        assert_eq!(settling_time(&t, &[1.0, 0.01, 0.01, 0.01, 0.01, 0.5], 0.05), None);
        // At the origin from the start.
        assert_eq!(settling_time(&t, &[0.0; 6], 0.05), Some(0.0));
        assert_eq!(settling_time(&[], &[], 0.05), None);
        // A NaN sample counts as outside.
        assert_eq!(settling_time(&t, &[1.0, 0.01, f64::NAN, 0.01, 0.01, 0.01], 0.05), Some(3.0));
    }

    #[test]
    fn max_jump_tells_smooth_from_switching() {
        let dt = 1e-3;
        let t: Vec<f64> = (0..2000).map(|k| k as f64 * dt).collect();
        let smooth: Vec<f64> = t.iter().map(|t| t.sin()).collect();
        let switching: Vec<f64> = t.iter().map(|t| if *t < 1.0 { 1.0 } else { -0.5 }).collect();
        assert!(max_jump(&smooth) <= dt * 1.0001);
        assert!((max_jump(&switching) - 1.5).abs() < 1e-12);
    }

    #[test]
    fn sign_changes_count_after_the_start_and_ignore_tiny_values() {
        let t: Vec<f64> = (0..8).map(|k| k as f64).collect();
        let u = [1.0, -1.0, 1.0, -1e-12, 1.0, -1.0, 0.0, 1.0];
        // From t = 0: +,-,+,(ignored),+,-,(ignored),+ → 4 changes.
        assert_eq!(sign_changes(&t, &u, 0.0), 4);
        // From t = 3: (ignored),+,-,(ignored),+ → 2.
        assert_eq!(sign_changes(&t, &u, 3.0), 2);
        assert_eq!(sign_changes(&t, &[0.0; 8], 0.0), 0);
    }

    #[test]
    fn measure_combines_the_definitions() {
        let t: Vec<f64> = (0..=10).map(|k| k as f64).collect();
        let x: Vec<Vec<f64>> = t.iter().map(|t| vec![0.5_f64.powf(*t), 0.0, 0.0]).collect();
        let u1: Vec<f64> = t.iter().map(|t| if *t < 5.0 { 2.0 } else { -1.0 }).collect();
        let u2: Vec<f64> = t.iter().map(|t| if (*t as usize) % 2 == 0 { 0.1 } else { -0.1 }).collect();
        let run = LawRun {
            t: t.clone(),
            x: crate::sim::control::chained::States::from_rows(&x),
            u1,
            u2,
            internal: crate::sim::control::chained::States::from_rows(&vec![Vec::new(); 11]),
        };
        let m = measure(&run, "test", "Test", true);
        // 0.5^t ≤ 0.05 from t = 5 (0.03125), ≤ 0.02 from t = 6.
        assert_eq!(m.settling_time_5pct, Some(5.0));
        assert_eq!(m.settling_time_2pct, Some(6.0));
        assert_eq!(m.peak_u1, 2.0);
        assert_eq!(m.peak_u2, 0.1);
        assert!((m.max_jump - 3.0).abs() < 1e-12);
        // After t = 5: u1 constant (0 changes), u2 alternates over t = 5..10 (5 changes).
        assert_eq!(m.sign_changes, 5);
        assert!(m.pure_feedback);
    }

    /// Every law of this module from the dissertation's x(0) = (0, 0, 1), given literally in
    /// each law's native coordinates and mapped from the (4.1.1) state: the Table 4.1 columns.
    #[test]
    fn table_4_1_from_both_readings_of_the_initial_state() {
        use crate::sim::control::chained::aperiodic::{DynamicU1, TianLi};
        use crate::sim::control::chained::periodic::Periodic;
        use crate::sim::control::chained::pomet::{Pomet, RhoExp};
        use crate::sim::control::chained::sigma::SigmaProcess;
        use crate::sim::control::chained::{simulate_law, ChainedLaw};
        let laws: Vec<Box<dyn Fn() -> Box<dyn ChainedLaw>>> = vec![
            Box::new(|| Box::new(SigmaProcess::default())),
            Box::new(|| Box::new(Pomet::default())),
            Box::new(|| Box::new(RhoExp::default())),
            Box::new(|| Box::new(Periodic::default())),
            Box::new(|| Box::new(DynamicU1::default())),
            Box::new(|| Box::new(TianLi::default())),
        ];
        let mut rows = Vec::new();
        for make in &laws {
            for literal in [true, false] {
                let mut law = make();
                let x0 = if literal { vec![0.0, 0.0, 1.0] } else { law.coords().from_reordered(&[0.0, 0.0, 1.0]) };
                let run = simulate_law(&mut *law, &x0, 1e-3, 30.0).unwrap();
                let m = measure(&run, law.id(), &law.label(), law.pure_feedback());
                eprintln!(
                    "{:<11} {:<8} x0 {:?}: ts2 {:?} ts5 {:?} peak u1 {:.3} u2 {:.3} jump {:.4} signs {} |x(30)| {:.2e}",
                    m.id,
                    if literal { "literal" } else { "physical" },
                    x0,
                    m.settling_time_2pct,
                    m.settling_time_5pct,
                    m.peak_u1,
                    m.peak_u2,
                    m.max_jump,
                    m.sign_changes,
                    run.norms().last().unwrap()
                );
                // JSON-serialisable as the Table 4.1 export.
                assert!(serde_json::to_string(&m).unwrap().contains(&m.id));
                rows.push((literal, m));
            }
        }
        let get = |id: &str, literal: bool| rows.iter().find(|(l, m)| *l == literal && m.id == id).unwrap().1.clone();
        // Continuity: only the σ-process jumps (at t_s).
        for id in ["pomet", "rho_exp", "periodic", "dynamic_u1", "tian_li"] {
            assert!(get(id, true).max_jump < 0.05, "{id}");
        }
        assert!(get("sigma", true).max_jump > 1.0);
        // Convergence from the literal start: Pomet and the periodic law do not settle in 30 s.
        assert_eq!(get("pomet", true).settling_time_5pct, None);
        assert_eq!(get("periodic", true).settling_time_5pct, None);
        for id in ["sigma", "rho_exp", "dynamic_u1", "tian_li"] {
            assert!(get(id, true).settling_time_2pct.is_some(), "{id}");
        }
        // Pure feedback column.
        assert!(get("pomet", true).pure_feedback && get("rho_exp", true).pure_feedback);
        assert!(!get("sigma", true).pure_feedback && !get("tian_li", true).pure_feedback);
    }
}
