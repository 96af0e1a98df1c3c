//! Errors of the simulation core.

use thiserror::Error;

/// What can go wrong inside the simulation core. Every variant says what was expected.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SimError {
    /// A configuration lies on the singular set of a transformation.
    #[error("singular configuration: {what} (at {at})")]
    Singular {
        /// Which transformation or quantity is singular, and why.
        what: String,
        /// The offending value, formatted.
        at: String,
    },
    /// A parameter is out of its valid range.
    #[error("invalid parameter `{name}`: {expected}, got {got}")]
    InvalidParameter {
        /// Parameter name as the scene file spells it.
        name: String,
        /// What was expected, in words.
        expected: String,
        /// The value that was given, formatted.
        got: String,
    },
    /// A linear system that a planner must solve has no (unique) solution.
    #[error("no solution: {0}")]
    NoSolution(String),
    /// The state became non-finite during integration.
    #[error("the simulation diverged (non-finite state) at t = {t}: {what}")]
    Diverged {
        /// Time at which a non-finite value appeared.
        t: f64,
        /// Which state or signal.
        what: String,
    },
    /// Dimensions that must agree do not.
    #[error("dimension mismatch: {0}")]
    Dimension(String),
}

impl SimError {
    /// Shorthand for [`SimError::InvalidParameter`].
    pub fn invalid(name: &str, expected: &str, got: impl std::fmt::Display) -> Self {
        SimError::InvalidParameter { name: name.to_string(), expected: expected.to_string(), got: got.to_string() }
    }
}
