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
