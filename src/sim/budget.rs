//! The one work budget every scenario family is held to, so that no accepted input can take
//! unbounded time or memory: at most [`MAX_STEPS`] integration steps per run (the substeps of an
//! adaptive integrator counted as steps), and at most [`MAX_RECORDED_VALUES`] recorded numbers.
//!
//! A fixed-step horizon is checked before anything is simulated ([`check_horizon`],
//! [`check_recording`]); work whose size only the run itself shows (the formation's substeps,
//! whose count the law's turn rates set) is counted as it is done ([`StepBudget`]).

use crate::sim::SimError;

/// Most integration steps of one run, substeps included (10^7).
pub const MAX_STEPS: u64 = 10_000_000;

/// Most numbers one run records (2·10^7, 160 MB of `f64`): samples × columns, summed over the
/// vehicles, methods or controllers a scene runs side by side.
pub const MAX_RECORDED_VALUES: u64 = 20_000_000;

/// Checks a fixed-step horizon of `duration` seconds in steps of `dt`: at least one step and at
/// most [`MAX_STEPS`]. Returns the number of steps. `dt_field` and `duration_field` are the scene
/// paths the error names: a step below a microsecond is blamed for a horizon that is too long,
/// otherwise the horizon is.
pub fn check_horizon(dt_field: &str, duration_field: &str, dt: f64, duration: f64) -> Result<u64, SimError> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(SimError::invalid(dt_field, "a positive step", dt));
    }
    if !(duration.is_finite() && duration >= dt) {
        return Err(SimError::invalid(
            duration_field,
            &format!("at least one step ({duration_field} >= {dt_field})"),
            duration,
        ));
    }
    let steps = (duration / dt).round();
    if steps > MAX_STEPS as f64 {
        let expected = format!(
            "at most 10^7 steps over the horizon (here {}: {duration_field} = {} s, {dt_field} = {} s)",
            crate::sim::error::shorten_value(&format!("{steps:e}")),
            crate::sim::error::shorten_value(&duration.to_string()),
            crate::sim::error::shorten_value(&dt.to_string()),
        );
        return Err(if dt < 1e-6 {
            SimError::invalid(dt_field, &format!("{expected}; a larger step"), dt)
        } else {
            SimError::invalid(duration_field, &format!("{expected}; a shorter horizon or a larger step"), duration)
        });
    }
    Ok((steps as u64).max(1))
}

/// Checks that `samples` recorded rows of `columns` numbers fit [`MAX_RECORDED_VALUES`]; `field`
/// is the scene path the error names (the step or the horizon that sets the row count).
pub fn check_recording(field: &str, samples: f64, columns: usize, got: f64) -> Result<(), SimError> {
    let values = samples * columns as f64;
    if values > MAX_RECORDED_VALUES as f64 {
        let rows = (MAX_RECORDED_VALUES / columns.max(1) as u64).max(1);
        return Err(SimError::invalid(
            field,
            &format!(
                "a run of at most 2·10^7 recorded values ({columns} columns: at most {rows} samples, got {})",
                crate::sim::error::shorten_value(&format!("{samples:e}"))
            ),
            got,
        ));
    }
    Ok(())
}

/// Steps counted as they are taken, against [`MAX_STEPS`] (or a smaller limit for tests).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StepBudget {
    used: u64,
    limit: u64,
}

impl Default for StepBudget {
    fn default() -> Self {
        StepBudget::new()
    }
}

impl StepBudget {
    /// A budget of [`MAX_STEPS`].
    pub const fn new() -> Self {
        StepBudget { used: 0, limit: MAX_STEPS }
    }

    /// A budget of `limit` steps.
    pub const fn with_limit(limit: u64) -> Self {
        StepBudget { used: 0, limit }
    }

    /// Steps taken so far.
    pub fn used(&self) -> u64 {
        self.used
    }

    /// Counts `n` more steps, taken at simulated time `t`; an error once the budget is spent.
    /// `what` says which steps they are, for the message.
    pub fn spend(&mut self, n: u64, t: f64, what: &str) -> Result<(), SimError> {
        self.used = self.used.saturating_add(n);
        if self.used > self.limit {
            return Err(SimError::Budget {
                t,
                what: format!("{what}: more than {} steps (the budget of one run)", self.limit),
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field(e: SimError) -> String {
        match e {
            SimError::InvalidParameter { name, .. } => name,
            other => panic!("not a parameter error: {other}"),
        }
    }

    #[test]
    fn a_horizon_of_more_than_ten_million_steps_is_refused() {
        assert_eq!(check_horizon("sim.dt", "sim.duration", 1e-3, 10.0), Ok(10_000));
        assert_eq!(check_horizon("sim.dt", "sim.duration", 1e-6, 10.0), Ok(10_000_000));
        // A tiny step is blamed on the step, a long horizon on the horizon.
        assert_eq!(field(check_horizon("mission.dt", "mission.duration", 1e-12, 40.0).unwrap_err()), "mission.dt");
        assert_eq!(field(check_horizon("sim.dt", "sim.duration", 0.1, 1e12).unwrap_err()), "sim.duration");
        assert_eq!(field(check_horizon("sim.dt", "sim.duration", 0.1, 0.01).unwrap_err()), "sim.duration");
        assert_eq!(field(check_horizon("sim.dt", "sim.duration", f64::NAN, 1.0).unwrap_err()), "sim.dt");
        let e = check_horizon("sim.dt", "sim.duration", 0.1, 1e300).unwrap_err().to_string();
        assert!(e.len() < 250 && e.contains("1e300"), "{e}");
    }

    #[test]
    fn recordings_of_more_than_twenty_million_values_are_refused() {
        assert!(check_recording("sim.dt", 1e6, 20, 1e-5).is_ok());
        let e = check_recording("sim.dt", 1e6 + 1.0, 20, 1e-5).unwrap_err();
        assert_eq!(field(e), "sim.dt");
    }

    #[test]
    fn the_step_budget_stops_at_its_limit() {
        let mut b = StepBudget::with_limit(10);
        assert!(b.spend(6, 0.5, "substeps").is_ok());
        assert!(b.spend(4, 0.6, "substeps").is_ok());
        assert_eq!(b.used(), 10);
        match b.spend(1, 0.7, "substeps") {
            Err(SimError::Budget { t, what }) => assert!(t == 0.7 && what.contains("more than 10 steps"), "{what}"),
            other => panic!("{other:?}"),
        }
    }
}
