//! The stages of an open-loop plan as a viewer shows them (section 3.1's steps): which states
//! each steers, and whether it has anything to do.

use super::open_loop::{Law, Method, OpenLoopPlan};

/// One stage of a plan as a viewer shows it: when it runs and which states it steers.
#[derive(Debug, Clone, PartialEq)]
pub struct StageInfo {
    /// Start (s).
    pub start: f64,
    /// End (s).
    pub end: f64,
    /// The leg it belongs to (0 for a one-leg plan; 0 = out to the via point, 1 = back).
    pub leg: usize,
    /// 0-based indices of the states the stage is there to steer: sinusoids' first stage x1, x2
    /// (steps 1–2), its stage l the state x_l; a piecewise-constant interval or a polynomial
    /// stage all of them together.
    pub steers: Vec<usize>,
    /// True when the stage has nothing to do: the states it steers are already where the plan
    /// needs them, so its u2 is zero (a sinusoid stage then still drives u1 = α sin ωt forth
    /// and back, changing nothing).
    pub idle: bool,
}

impl OpenLoopPlan {
    /// Each stage's times, leg and the states it steers (section 3.1's steps).
    pub fn stage_info(&self) -> Vec<StageInfo> {
        let n = self.n;
        self.stages
            .iter()
            .map(|s| {
                let steers: Vec<usize> = match (&s.law, self.method()) {
                    (Law::Sine { k, .. }, _) => vec![k + 1],
                    (Law::Poly { .. }, Method::Sinusoids) => vec![0, 1],
                    _ => (0..n).collect(),
                };
                let moved = |i: usize| {
                    let (a, b) = (s.x_start[i], s.x_end[i]);
                    (a - b).abs() > 1e-12 * (1.0 + a.abs() + b.abs())
                };
                let idle = match (&s.law, self.method()) {
                    (Law::Sine { beta, .. }, _) => beta == &0.0,
                    (Law::Poly { .. }, Method::Sinusoids) => !steers.iter().any(|&i| moved(i)),
                    _ => false,
                };
                StageInfo { start: s.start, end: s.start + s.duration, leg: s.leg, steers, idle }
            })
            .collect()
    }
}

#[cfg(test)]
mod stage_info_tests {
    use super::super::open_loop::{plan_auto, Method, OpenLoopParams};

    #[test]
    fn parking_by_sinusoids_idles_until_its_last_stage() {
        // The car's chained form parked sideways: only x4 = y changes.
        let p = OpenLoopParams { omega: std::f64::consts::TAU / 3.0, amplitude: 2.0, ..Default::default() };
        let plan = plan_auto(Method::Sinusoids, &[0.0; 4], &[0.0, 0.0, 0.0, 2.5], &p).unwrap();
        let st = plan.stage_info();
        assert_eq!(st.iter().map(|s| s.steers.clone()).collect::<Vec<_>>(), vec![vec![0, 1], vec![2], vec![3]]);
        assert_eq!(st.iter().map(|s| s.idle).collect::<Vec<_>>(), [true, true, false]);
        assert!((st[2].end - 9.0).abs() < 1e-9);
        // A heading change gives the second stage work to do.
        let plan = plan_auto(Method::Sinusoids, &[0.0; 4], &[0.0, 0.0, 0.3, 2.5], &p).unwrap();
        assert!(!plan.stage_info()[1].idle);
        // Piecewise constant: two legs through the via point, three intervals each.
        let pc = plan_auto(Method::PiecewiseConstant, &[0.0; 4], &[0.0, 0.0, 0.0, 2.5], &p).unwrap();
        let legs: Vec<usize> = pc.stage_info().iter().map(|s| s.leg).collect();
        assert_eq!(legs, [0, 0, 0, 1, 1, 1]);
    }
}
