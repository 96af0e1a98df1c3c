//! Numerical building blocks: integrators, symbolic expressions, dual numbers, Lie brackets, linear
//! algebra.

pub mod dual;
pub mod expr;
pub mod interval;
pub mod lie;
pub mod linalg;
pub mod ode;
pub mod poly;
pub mod reuse;
pub mod riccati;
pub mod rng;
pub mod ticks;
pub mod trig;
pub mod ziggurat;
