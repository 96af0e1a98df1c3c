//! The vehicles of chapter 1 on rigid-body physics ([`crate::sim::physics`]), driven by the
//! dissertation's controllers beside their kinematic ghosts: `car_physics` (section 3.1's
//! open-loop parking or chapter 5's saturated parking, one lane per μ), `unicycle_physics`
//! (chapter 4's smooth stabiliser on a differential drive) and `hopper_physics` (the hopping
//! robot in flight, (1.2.3)).

pub mod car;
pub mod car_lane;
pub mod draw;
pub mod hopper;
pub mod unicycle;
pub mod unicycle_lane;

use crate::sim::params::{ParamMeta, ParamVisitor};
use crate::sim::SimError;
use car::Lane;

/// Visits each lane's μ as `lanes.I.mu`, labelled `μ LABEL` (the car and the unicycle scenes).
pub(crate) fn visit_lane_mus(lanes: &mut [Lane], help: &'static str, v: &mut dyn ParamVisitor) {
    for (i, lane) in lanes.iter_mut().enumerate() {
        v.begin_group(&format!("lanes.{i}"));
        let label = format!("μ {}", lane.label);
        v.real(ParamMeta::new("mu", "", 0.0, 2.0, help).labelled(&label), &mut lane.mu);
        v.end_group();
    }
}

/// Simulates one independent world per lane with `simulate`, on the machine's threads through
/// [`crate::sim::parallel::map`] (one thread on wasm32; the same numbers as one by one). A lane's
/// error, or its panic, is returned with the lane's label.
pub(crate) fn simulate_lanes<S: Sync, R: Send>(
    lanes: &[Lane],
    setups: &[S],
    simulate: impl Fn(&S) -> Result<R, SimError> + Sync,
) -> Result<Vec<R>, SimError> {
    let results = crate::sim::parallel::map(setups.iter().collect(), |setup| {
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| simulate(setup)))
            .unwrap_or_else(|_| Err(SimError::NoSolution("a lane's simulation panicked".into())))
    });
    lanes
        .iter()
        .zip(results)
        .map(|(lane, r)| {
            r.map_err(|e| match e {
                SimError::NoSolution(m) => SimError::NoSolution(format!("lane {}: {m}", lane.label)),
                other => other,
            })
        })
        .collect()
}
