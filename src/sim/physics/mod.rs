//! The vehicles of chapter 1 on rigid-body physics (rapier3d-f64): where the nonholonomic
//! models of section 1.2 stop being true.
//!
//! Every model of chapter 1 rests on an idealisation (section 1.2.4): wheels roll without
//! slipping (unicycle, car), angular momentum is conserved in flight (hopping robot). Here the
//! same vehicles are rigid bodies with joints, motors and Coulomb contact; the controllers of
//! the dissertation drive them through [`driver`], and a kinematic [`ghost`] integrates the
//! ideal model with the same inputs beside them. [`measures`] reads the residuals of the
//! constraints (lateral slip per axle), the model error and the hopper's angular momentum.
//!
//! Rapier is built without its `parallel` feature: a world stepped from the same inputs gives
//! the same numbers bit for bit on one build.

pub mod car;
pub mod diff_drive;
pub mod driver;
pub mod ghost;
pub mod ground;
pub mod hopper;
pub mod measures;
pub mod world;
