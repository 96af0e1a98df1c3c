//! Section 7.2: parametric feasible trajectories for the unicycle UAV (7.1.1) and their
//! replanning around moving circular obstacles.
//!
//! - [`path`]: one leg, the family (7.2.1)–(7.2.2) in a4 in closed form and its controls
//!   (7.2.3), in world or chord axes ([`path::PlanFrame`]);
//! - [`avoid`]: (7.2.7) for moving discs as forbidden a4 intervals, the pick, Theorem 12;
//! - [`feasibility`]: the turn-rate and speed limits a plan is checked against, and the pick of
//!   a feasible a4 (issue 18);
//! - [`leg`]: a leg flown by RK4 with receding replanning every T_s.

pub mod avoid;
pub mod feasibility;
pub mod leg;
pub mod path;

#[cfg(test)]
mod tests;
