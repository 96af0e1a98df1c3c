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
    /// A run needs more work than the budget of one run allows ([`crate::sim::budget`]).
    #[error("the run exceeds its work budget at t = {t} s: {what}")]
    Budget {
        /// Simulated time at which the budget ran out.
        t: f64,
        /// Which work, and the limit.
        what: String,
    },
    /// Dimensions that must agree do not.
    #[error("dimension mismatch: {0}")]
    Dimension(String),
}

impl SimError {
    /// True for an error of the run itself (divergence, no solution, a singular state reached,
    /// the work budget), as opposed to a parameter refused before the run.
    pub fn is_run_failure(&self) -> bool {
        !matches!(self, SimError::InvalidParameter { .. })
    }

    /// Shorthand for [`SimError::InvalidParameter`]; the value is shortened for a one-line message
    /// ([`shorten_value`]).
    pub fn invalid(name: &str, expected: &str, got: impl std::fmt::Display) -> Self {
        SimError::InvalidParameter {
            name: name.to_string(),
            expected: expected.to_string(),
            got: shorten_value(&got.to_string()),
        }
    }
}

impl SimError {
    /// The same error with a parameter's name placed under the scene table `prefix`
    /// (`dt` → `mission.dt`); other errors unchanged.
    pub fn within(self, prefix: &str) -> Self {
        match self {
            SimError::InvalidParameter { name, expected, got } => {
                SimError::InvalidParameter { name: format!("{prefix}.{name}"), expected, got }
            }
            other => other,
        }
    }
}

/// Longest value an error message echoes, in characters.
pub const MAX_ECHOED: usize = 80;

/// A value as an error message shows it: a number of more than 12 characters in scientific
/// notation (`1e300`, not 301 digits; `1e-12`, not `0.000000000001`), anything longer than
/// [`MAX_ECHOED`] characters cut with its length said (a million-entry array is not echoed
/// whole).
pub fn shorten_value(s: &str) -> String {
    if s.len() > 12 {
        if let Ok(v) = s.parse::<f64>() {
            return format!("{v:e}");
        }
    }
    let count = s.chars().count();
    if count <= MAX_ECHOED {
        return s.to_string();
    }
    let head: String = s.chars().take(MAX_ECHOED - 20).collect();
    format!("{head}… ({count} characters)")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_values_are_shortened() {
        assert_eq!(shorten_value(&format!("{}", 1e300)), "1e300");
        assert_eq!(shorten_value("0.1"), "0.1");
        assert_eq!(shorten_value(&format!("{}", 1e-12)), "1e-12");
        assert_eq!(shorten_value("0.0001"), "0.0001");
        assert_eq!(shorten_value("123456789012345678"), "1.2345678901234568e17");
        let array = format!("[{}]", vec!["0.0"; 1_000_000].join(", "));
        let short = shorten_value(&array);
        assert!(short.chars().count() < 100 && short.ends_with("(5000000 characters)"), "{short}");
        let e = SimError::invalid("initial_state", "at most 9 entries", &array).to_string();
        assert!(e.len() < 200, "{e}");
    }
}
