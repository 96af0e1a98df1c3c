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

use crate::sim::SimError;
use car::Lane;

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
