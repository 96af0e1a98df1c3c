//! Missions: the loops that plan, sense and drive a vehicle over time, on top of the planners
//! ([`crate::sim::plan`]) and the controllers ([`crate::sim::control`]), which do not import them.

pub mod auv;
