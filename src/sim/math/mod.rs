//! Numerical building blocks: integrators, symbolic expressions, Lie brackets, linear algebra.

pub mod ode;
