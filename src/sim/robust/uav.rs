//! The UAV's imperfections in the formation of section 7.3 (issue 18): noisy range and bearing
//! sensing ([`UavSensingNoise`]), a speed- and turn-loop gain that differs from the law's model
//! ([`UavParameterError`]) and lagged, rate-limited inputs ([`UavActuators`], through
//! [`super::actuator`]).
//!
//! **Sensing.** What UAV i senses of UAV k (and of obstacle k) is the relative vector
//! `D_ik = φ_i − φ_k` (7.3.9) as a range and a bearing; each gets `bias + σ N(0, 1)`, drawn once
//! per sampling period per directed pair and signal from its own [`super::noise::Noise`] stream
//! and held through the period's RK4 stages: `‖D‖' = max(‖D‖ + e_r, 0)`, the bearing turned by
//! `e_β`. The consensus term (7.3.7) reads a neighbour's η_j = ζ_j through the same sensor: UAV i
//! knows its own ζ_i and senses where UAV j is, so η_j is off by the error of the sensed
//! `φ_j − φ_i`.

use serde::{Deserialize, Serialize};

use super::actuator::ActuatorDynamics;
use super::noise::Noise;
use crate::sim::params::{ParamMeta, ParamVisitor, Tunable};

/// `noise`: Gaussian errors on the range and bearing of what each UAV senses.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct UavSensingNoise {
    /// Seed of every draw.
    pub seed: u64,
    /// σ of a sensed range, miles.
    pub range_sigma: f64,
    /// Bias of a sensed range, miles.
    pub range_bias: f64,
    /// σ of a sensed bearing, rad.
    pub bearing_sigma: f64,
    /// Bias of a sensed bearing, rad.
    pub bearing_bias: f64,
}

impl Default for UavSensingNoise {
    /// 0.02 mi and 1° (0.0175 rad), unbiased.
    fn default() -> Self {
        UavSensingNoise { seed: 1, range_sigma: 0.02, range_bias: 0.0, bearing_sigma: 0.0175, bearing_bias: 0.0 }
    }
}

impl Tunable for UavSensingNoise {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        let mut seed = self.seed as usize;
        v.integer(ParamMeta::new("seed", "", 0.0, 1e15, "seed of the sensing noise"), &mut seed);
        self.seed = seed as u64;
        v.real(ParamMeta::new("range_sigma", "mi", 0.0, 100.0, "σ of a sensed range"), &mut self.range_sigma);
        v.real(ParamMeta::new("range_bias", "mi", -100.0, 100.0, "bias of a sensed range"), &mut self.range_bias);
        v.real(ParamMeta::new("bearing_sigma", "rad", 0.0, 3.2, "σ of a sensed bearing"), &mut self.bearing_sigma);
        v.real(ParamMeta::new("bearing_bias", "rad", -3.2, 3.2, "bias of a sensed bearing"), &mut self.bearing_bias);
    }
}

/// One period's error of one sensed relative vector: range error, miles, and the bearing's
/// rotation as (sin, cos).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensedError {
    /// Added to the range, miles.
    pub range: f64,
    /// sin of the bearing error.
    pub sin: f64,
    /// cos of the bearing error.
    pub cos: f64,
}

impl SensedError {
    /// The relative vector `d` as sensed: its range moved by `range` (not below 0), its bearing
    /// turned.
    #[inline]
    pub fn apply(&self, d: [f64; 2]) -> [f64; 2] {
        let r = (d[0] * d[0] + d[1] * d[1]).sqrt();
        let k = if r > 0.0 { (r + self.range).max(0.0) / r } else { 1.0 };
        [k * (self.cos * d[0] - self.sin * d[1]), k * (self.sin * d[0] + self.cos * d[1])]
    }
}

impl UavSensingNoise {
    /// The error of what `observer` senses of `target` in sampling period `period` (`target` ≥ the
    /// team's size: an obstacle), the same whatever the order of the draws.
    pub fn error(&self, period: u64, observer: usize, target: usize) -> SensedError {
        let noise = Noise::new(self.seed ^ 0x5E_45E5);
        let stream = ((observer as u64) << 21 | (target as u64 & 0x1F_FFFF)) << 1;
        let range = noise.sample(stream, period, self.range_sigma, self.range_bias);
        let bearing = noise.sample(stream | 1, period, self.bearing_sigma, self.bearing_bias);
        let (sin, cos) = bearing.sin_cos();
        SensedError { range, sin, cos }
    }
}

/// `parameter_error`: the UAV's speed and turn loops differ from the law's model, the plant flying
/// `(1 + speed_gain) v` and `(1 + turn_gain) ω` for the law's (v, ω).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct UavParameterError {
    /// plant/model − 1 of the speed loop's gain (0.1: 10 % faster than commanded).
    pub speed_gain: f64,
    /// plant/model − 1 of the turn-rate loop's gain.
    pub turn_gain: f64,
}

impl Tunable for UavParameterError {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        v.real(
            ParamMeta::new("speed_gain", "", -0.9, 10.0, "plant/model − 1 of the speed loop's gain"),
            &mut self.speed_gain,
        );
        v.real(
            ParamMeta::new("turn_gain", "", -0.9, 10.0, "plant/model − 1 of the turn loop's gain"),
            &mut self.turn_gain,
        );
    }
}

/// `actuators`: lags and rate limits of the UAV's speed and turn-rate inputs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct UavActuators {
    /// The speed v, mi/s (rate in mi/s²).
    pub speed: ActuatorDynamics,
    /// The turn rate ω, rad/s (rate in rad/s²).
    pub turn: ActuatorDynamics,
}

impl Default for UavActuators {
    /// An autopilot's speed loop of 2 s and a turn-rate loop of 0.3 s slewing at most 1 rad/s².
    fn default() -> Self {
        UavActuators { speed: ActuatorDynamics { tau: 2.0, rate: 0.0 }, turn: ActuatorDynamics { tau: 0.3, rate: 1.0 } }
    }
}

/// Every UAV imperfection a formation group may have, borrowed, for the text that describes them.
#[derive(Debug, Clone, Copy, Default)]
pub struct UavImperfections<'a> {
    /// Sensing noise.
    pub noise: Option<&'a UavSensingNoise>,
    /// Loop gains.
    pub parameter_error: Option<&'a UavParameterError>,
    /// Input lags and rate limits.
    pub actuators: Option<&'a UavActuators>,
}

impl UavImperfections<'_> {
    /// True when none is on.
    pub fn is_ideal(&self) -> bool {
        self.noise.is_none() && self.parameter_error.is_none() && self.actuators.is_none()
    }

    /// One line per imperfection that is on, for the view's label and the explanation.
    pub fn lines(&self) -> Vec<String> {
        let mut out = Vec::new();
        if let Some(n) = self.noise {
            out.push(format!(
                "sensing noise: range σ {} mi (bias {}), bearing σ {:.2}° (bias {:.2}°), seed {}",
                n.range_sigma,
                n.range_bias,
                n.bearing_sigma.to_degrees(),
                n.bearing_bias.to_degrees(),
                n.seed
            ));
        }
        if let Some(e) = self.parameter_error {
            out.push(format!(
                "loop gains off the model: speed {:+.0} %, turn {:+.0} %",
                100.0 * e.speed_gain,
                100.0 * e.turn_gain
            ));
        }
        if let Some(a) = self.actuators {
            out.push(format!(
                "inputs lag: v τ {} s (rate {}), ω τ {} s (rate {})",
                a.speed.tau, a.speed.rate, a.turn.tau, a.turn.rate
            ));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sensed_errors_are_seeded_per_pair_and_period_and_zero_sigma_is_exact() {
        let n = UavSensingNoise::default();
        assert_eq!(n.error(3, 1, 2), n.error(3, 1, 2));
        assert_ne!(n.error(3, 1, 2), n.error(3, 2, 1));
        assert_ne!(n.error(3, 1, 2), n.error(4, 1, 2));
        assert_ne!(n.error(3, 1, 2), UavSensingNoise { seed: 2, ..n }.error(3, 1, 2));
        let silent = UavSensingNoise { range_sigma: 0.0, bearing_sigma: 0.0, ..n };
        let e = silent.error(5, 0, 1);
        assert_eq!((e.range, e.sin, e.cos), (0.0, 0.0, 1.0));
        assert_eq!(e.apply([0.3, -0.4]), [0.3, -0.4]);
        // A range bias lengthens the vector, a bearing bias turns it.
        let biased = UavSensingNoise { range_bias: 0.5, bearing_bias: std::f64::consts::FRAC_PI_2, ..silent };
        let d = biased.error(0, 0, 1).apply([1.0, 0.0]);
        assert!((d[0]).abs() < 1e-15 && (d[1] - 1.5).abs() < 1e-15, "{d:?}");
        // The σ's are what the draws show.
        let (mut s1, mut s2) = (0.0, 0.0);
        for k in 0..4000 {
            let e = n.error(k, 0, 1);
            s1 += e.range * e.range;
            s2 += e.sin.asin().powi(2);
        }
        let (sr, sb) = ((s1 / 4000.0f64).sqrt(), (s2 / 4000.0f64).sqrt());
        assert!((sr / n.range_sigma - 1.0).abs() < 0.05, "{sr}");
        assert!((sb / n.bearing_sigma - 1.0).abs() < 0.05, "{sb}");
    }
}
