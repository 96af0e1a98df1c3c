//! The headings' sines and cosines through a sampling period. The law needs [sin θ_i, cos θ_i]
//! at every RK4 stage of every substep; rather than a library `sin_cos` each time, each stage's
//! values are the state's rotated through the stage's turn h θ̇_i, and the state's are carried
//! from substep to substep the same way ([`crate::sim::math::trig`]), re-anchored on the library
//! every [`HEADING_ANCHOR`] periods so that rounding cannot build up.

use crate::sim::math::trig::{rotate, rotate_each, sin_cos2};

/// [sin θ, cos θ] are carried from substep to substep by rotation (a few ulp a step) and
/// recomputed by the library every this many sampling periods, so that rounding cannot build up.
pub const HEADING_ANCHOR: u64 = 16;

/// [sin θ_i, cos θ_i] of a team at its state and at the current RK4 stage.
#[derive(Debug, Clone)]
pub struct HeadingSines {
    /// At the current state.
    state: Vec<[f64; 2]>,
    /// At the current RK4 stage.
    stage: Vec<[f64; 2]>,
    /// Each UAV's heading change from the substep's start to the current stage.
    turns: Vec<f64>,
    /// Sampling periods begun.
    periods: u64,
}

impl HeadingSines {
    /// The sines of the headings of poses `q` (`(x, y, θ)` per UAV), from the library.
    pub fn new(q: &[[f64; 3]]) -> Self {
        let n = q.len();
        HeadingSines {
            state: q.iter().map(|q| sin_cos2(q[2])).collect(),
            stage: vec![[0.0; 2]; n],
            turns: vec![0.0; n],
            periods: 0,
        }
    }

    /// At the start of a sampling period from poses `q`: every [`HEADING_ANCHOR`] periods the
    /// state's values are recomputed by the library.
    pub fn begin_period(&mut self, q: &[[f64; 3]]) {
        if self.periods % HEADING_ANCHOR == 0 {
            self.state.clear();
            self.state.extend(q.iter().map(|q| sin_cos2(q[2])));
        }
        self.periods += 1;
    }

    /// [sin θ_i, cos θ_i] at the current state.
    #[inline]
    pub fn at_state(&self) -> &[[f64; 2]] {
        &self.state
    }

    /// [sin θ_i, cos θ_i] at the current stage (after [`HeadingSines::rotate_to_stage`]).
    #[inline]
    pub fn at_stage(&self) -> &[[f64; 2]] {
        &self.stage
    }

    /// The stage's turns h θ̇_i, for the caller to fill before [`HeadingSines::rotate_to_stage`].
    #[inline]
    pub fn stage_turns(&mut self) -> &mut [f64] {
        &mut self.turns
    }

    /// The stage's values: the state's (of poses `q`) rotated through the stage's turns.
    #[inline]
    pub fn rotate_to_stage(&mut self, q: &[[f64; 3]]) {
        // sin, cos of θ_i + hθ̇ by the angle-addition formulas from the step's start.
        rotate_each(&self.state, |i| q[i][2], &self.turns, &mut self.stage);
    }

    /// UAV `i`'s heading moved from `th0` to `th1` at the end of a substep: its state values
    /// rotated through θ1 − θ0 (the library past 0.1 rad).
    #[inline]
    pub fn advance(&mut self, i: usize, th0: f64, th1: f64) {
        self.state[i] = rotate(self.state[i], th0, th1 - th0);
    }
}
