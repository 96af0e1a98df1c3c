//! Actuator dynamics neglected by the text (chapter 8, "neglected dynamics"): a first-order lag
//! `τ ẏ = u − y` and a rate limit `|ẏ| ≤ r` on an input, beside its magnitude limit
//! ([`ActuatorDynamics`], the state of one input [`LaggedInput`]).
//!
//! The controllers here are sampled: the command `u` is held over each step `dt`. Over a held
//! step the lag is solved exactly, `y ← y + (u − y)(1 − e^{−dt/τ})`, and the change is then
//! clipped to `r dt` (a slew-rate limited servo). The magnitude limit is the caller's (it clips
//! `u` before).

use serde::{Deserialize, Serialize};

use crate::sim::params::{ParamMeta, ParamVisitor, Tunable};

/// A first-order lag and a rate limit on one kind of input.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ActuatorDynamics {
    /// Time constant τ of the lag, s (0: none).
    pub tau: f64,
    /// Largest rate |ẏ|, input units per second (0: none).
    pub rate: f64,
}

impl Default for ActuatorDynamics {
    fn default() -> Self {
        ActuatorDynamics { tau: 0.0, rate: 0.0 }
    }
}

impl ActuatorDynamics {
    /// True when it changes nothing (no lag, no rate limit).
    pub fn is_ideal(&self) -> bool {
        self.tau == 0.0 && self.rate == 0.0
    }

    /// The applied input after one held step `dt` of command `u` from the applied `y`.
    pub fn respond(&self, y: f64, u: f64, dt: f64) -> f64 {
        if self.is_ideal() {
            return u;
        }
        let mut d = if self.tau > 0.0 { (u - y) * -(-dt / self.tau).exp_m1() } else { u - y };
        if self.rate > 0.0 {
            let m = self.rate * dt;
            d = d.clamp(-m, m);
        }
        y + d
    }
}

impl Tunable for ActuatorDynamics {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        v.real(ParamMeta::new("tau", "s", 0.0, 100.0, "time constant of the first-order lag (0: none)"), &mut self.tau);
        v.real(ParamMeta::new("rate", "/s", 0.0, 1e7, "largest rate of change (0: none)"), &mut self.rate);
    }
}

/// One input through its [`ActuatorDynamics`]: the applied value carried from step to step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LaggedInput {
    /// The dynamics.
    pub dynamics: ActuatorDynamics,
    /// The value applied now.
    pub applied: f64,
}

impl LaggedInput {
    /// An input at rest at `applied`.
    pub fn new(dynamics: ActuatorDynamics, applied: f64) -> Self {
        LaggedInput { dynamics, applied }
    }

    /// Holds command `u` over `dt`; the value applied over the step (its end value: the plant sees
    /// the input it reaches, a zero-order hold of the servo's output).
    pub fn step(&mut self, u: f64, dt: f64) -> f64 {
        self.applied = self.dynamics.respond(self.applied, u, dt);
        self.applied
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lag_reaches_63_percent_in_one_time_constant_and_the_rate_is_limited() {
        let lag = ActuatorDynamics { tau: 0.5, rate: 0.0 };
        let mut y = LaggedInput::new(lag, 0.0);
        for _ in 0..500 {
            y.step(1.0, 0.001);
        }
        assert!((y.applied - (1.0 - (-1.0f64).exp())).abs() < 1e-9, "{}", y.applied);
        let slew = ActuatorDynamics { tau: 0.0, rate: 2.0 };
        let mut y = LaggedInput::new(slew, 0.0);
        assert!((y.step(1.0, 0.1) - 0.2).abs() < 1e-15);
        for _ in 0..10 {
            y.step(1.0, 0.1);
        }
        assert_eq!(y.applied, 1.0);
        // Ideal: the command itself.
        assert_eq!(ActuatorDynamics::default().respond(0.3, -2.0, 0.01), -2.0);
    }
}
