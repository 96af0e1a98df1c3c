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
        self.respond_with(y, u, dt, self.lag_factor(dt))
    }

    /// The fraction `1 − e^{−dt/τ}` of the gap the lag closes over a held step `dt` (1 without a
    /// lag).
    pub fn lag_factor(&self, dt: f64) -> f64 {
        if self.tau > 0.0 {
            -(-dt / self.tau).exp_m1()
        } else {
            1.0
        }
    }

    /// [`ActuatorDynamics::respond`] with the lag's factor for `dt` given ([`ActuatorDynamics::lag_factor`]):
    /// the same value bit for bit.
    fn respond_with(&self, y: f64, u: f64, dt: f64, factor: f64) -> f64 {
        if self.is_ideal() {
            return u;
        }
        let mut d = if self.tau > 0.0 { (u - y) * factor } else { u - y };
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
    /// The lag's factor for the last step length, `(dt, 1 − e^{−dt/τ})`: a run of equal steps
    /// evaluates the exponential once.
    factor: Option<(f64, f64)>,
}

impl LaggedInput {
    /// An input at rest at `applied`.
    pub fn new(dynamics: ActuatorDynamics, applied: f64) -> Self {
        LaggedInput { dynamics, applied, factor: None }
    }

    /// Holds command `u` over `dt`; the value applied over the step (its end value: the plant sees
    /// the input it reaches, a zero-order hold of the servo's output).
    pub fn step(&mut self, u: f64, dt: f64) -> f64 {
        let factor = match self.factor {
            Some((h, f)) if h == dt => f,
            _ => {
                let f = self.dynamics.lag_factor(dt);
                self.factor = Some((dt, f));
                f
            }
        };
        self.applied = self.dynamics.respond_with(self.applied, u, dt, factor);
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
        // The carried factor gives `respond`'s values bit for bit, steps of changing length too.
        let both = ActuatorDynamics { tau: 0.3, rate: 4.0 };
        let (mut carried, mut plain) = (LaggedInput::new(both, 0.1), 0.1);
        for k in 0..200 {
            let (u, dt) = ((k as f64 * 0.37).sin() * 2.0, if k % 50 < 25 { 0.005 } else { 0.0031 });
            plain = both.respond(plain, u, dt);
            assert_eq!(carried.step(u, dt).to_bits(), plain.to_bits(), "step {k}");
        }
    }
}
