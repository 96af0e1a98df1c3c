//! The headings' sines and cosines through a sampling period. The law needs [sin θ_i, cos θ_i]
//! at every RK4 stage of every substep; rather than a library `sin_cos` each time, each stage's
//! values are the state's rotated through the stage's turn h θ̇_i, and the state's are carried
//! from substep to substep the same way ([`crate::sim::math::trig`]), re-anchored on the library
//! every [`HEADING_ANCHOR`] periods so that rounding cannot build up.
//!
//! [`HeadingUpdate::Library`] is the plain path beside it: the library's sin and cos of every
//! stage's heading and of every new state. The two agree to a few ulp (tested), and a whole
//! flight to 1e-12 mi; the scenes use [`HeadingUpdate::Rotated`].

use crate::sim::math::trig::{rotate, rotate_each, sin_cos2};

/// [sin θ, cos θ] are carried from substep to substep by rotation (a few ulp a step) and
/// recomputed by the library every this many sampling periods, so that rounding cannot build up.
pub const HEADING_ANCHOR: u64 = 16;

/// How [`HeadingSines`] moves the sines from one heading to the next.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum HeadingUpdate {
    /// The plain reference: the library's sin and cos at every stage and every new state.
    Library,
    /// Rotation through each turn ([`crate::sim::math::trig::rotate`]), re-anchored on the
    /// library every [`HEADING_ANCHOR`] periods: one library call per UAV every 16 periods.
    #[default]
    Rotated,
}

/// [sin θ_i, cos θ_i] of a team at its state and at the current RK4 stage.
#[derive(Debug, Clone)]
pub struct HeadingSines {
    update: HeadingUpdate,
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
    /// The sines of the headings of poses `q` (`(x, y, θ)` per UAV), from the library, moved
    /// on by `update`.
    pub fn new(q: &[[f64; 3]], update: HeadingUpdate) -> Self {
        let n = q.len();
        HeadingSines {
            update,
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

    /// The stage's values at headings θ_i + turn_i (θ_i those of poses `q`): the state's rotated
    /// through the stage's turns, or the library's.
    #[inline]
    pub fn rotate_to_stage(&mut self, q: &[[f64; 3]]) {
        match self.update {
            // sin, cos of θ_i + hθ̇ by the angle-addition formulas from the step's start.
            HeadingUpdate::Rotated => rotate_each(&self.state, |i| q[i][2], &self.turns, &mut self.stage),
            HeadingUpdate::Library => {
                for ((out, q), d) in self.stage.iter_mut().zip(q).zip(&self.turns) {
                    *out = sin_cos2(q[2] + d);
                }
            }
        }
    }

    /// UAV `i`'s heading moved from `th0` to `th1` at the end of a substep: its state values
    /// rotated through θ1 − θ0 (the library past 0.1 rad), or the library's.
    #[inline]
    pub fn advance(&mut self, i: usize, th0: f64, th1: f64) {
        self.state[i] = match self.update {
            HeadingUpdate::Rotated => rotate(self.state[i], th0, th1 - th0),
            HeadingUpdate::Library => sin_cos2(th1),
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::math::rng::Rng;

    /// Through 40 periods of three substeps of random turns (within and past 0.1 rad), the rotated
    /// sines stay within 4e-15 (measured: 1e-15) of the library's at every stage and state, are
    /// the library's bits right after each anchor, and the plain path is the library's bits
    /// throughout.
    #[test]
    fn rotated_sines_follow_the_library_within_a_few_ulp() {
        let mut rng = Rng::new(17);
        let n = 9;
        let mut q: Vec<[f64; 3]> = (0..n).map(|_| [0.0, 0.0, rng.uniform(-3.0, 3.0)]).collect();
        let mut rotated = HeadingSines::new(&q, HeadingUpdate::Rotated);
        let mut library = HeadingSines::new(&q, HeadingUpdate::Library);
        let exact = |q: &[[f64; 3]]| q.iter().map(|q| sin_cos2(q[2])).collect::<Vec<_>>();
        let gap = |a: &[[f64; 2]], b: &[[f64; 2]]| {
            a.iter().zip(b).map(|(a, b)| (a[0] - b[0]).abs().max((a[1] - b[1]).abs())).fold(0.0, f64::max)
        };
        let (mut worst, mut past_anchor) = (0.0f64, 0.0f64);
        for period in 0..40u64 {
            rotated.begin_period(&q);
            library.begin_period(&q);
            assert_eq!(library.at_state(), &exact(&q)[..], "period {period}");
            if period % HEADING_ANCHOR == 0 {
                assert_eq!(rotated.at_state(), &exact(&q)[..], "anchored at period {period}");
            }
            for _ in 0..3 {
                let turns: Vec<f64> =
                    (0..n).map(|i| if i == 0 { rng.uniform(-0.3, 0.3) } else { rng.uniform(-0.1, 0.1) }).collect();
                for h in [&mut rotated, &mut library] {
                    h.stage_turns().copy_from_slice(&turns);
                    h.rotate_to_stage(&q);
                }
                let want: Vec<[f64; 2]> = q.iter().zip(&turns).map(|(q, d)| sin_cos2(q[2] + d)).collect();
                assert_eq!(library.at_stage(), &want[..]);
                worst = worst.max(gap(rotated.at_stage(), &want));
                for (i, d) in turns.iter().enumerate() {
                    let th0 = q[i][2];
                    q[i][2] += 0.7 * d;
                    rotated.advance(i, th0, q[i][2]);
                    library.advance(i, th0, q[i][2]);
                }
                assert_eq!(library.at_state(), &exact(&q)[..]);
                past_anchor = past_anchor.max(gap(rotated.at_state(), &exact(&q)));
            }
        }
        assert!(worst < 4e-15 && past_anchor < 4e-15, "stage {worst:e}, state {past_anchor:e}");
        assert!(past_anchor > 0.0, "the rotation is not the library: the comparison can fail");
    }
}
