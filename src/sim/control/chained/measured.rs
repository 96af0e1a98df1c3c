//! A chained law that reads its state through a noisy sensor (issue 18, chapter 8's "sensor
//! noise"): [`Measured`] wraps any [`ChainedLaw`] and hands it `x + b + σ n(t)` instead of `x`,
//! where `n` is a standard normal sample per state coordinate held over each sensor period
//! (sample `⌊t / period⌋` of a keyed stream, [`crate::sim::robust::noise`]), so that every RK4
//! stage of a step reads the same measurement, the run is the same for the same seed, and the
//! law's internal states integrate what it measured. The noise is in the law's own coordinates
//! ([`ChainedLaw::coords`]).

use serde::{Deserialize, Serialize};

use super::{ChainedLaw, Coords};
use crate::sim::params::{ParamMeta, ParamVisitor, Tunable};
use crate::sim::robust::noise::Noise;
use crate::sim::SimError;

/// `[noise]` of a chained scene: the state sensor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StateNoise {
    /// Seed of the draws.
    pub seed: u64,
    /// σ of each state coordinate's measurement.
    pub sigma: f64,
    /// Bias of each coordinate's measurement.
    pub bias: f64,
    /// Time a measurement is held, s (a sensor's sample period).
    pub period: f64,
}

impl Default for StateNoise {
    fn default() -> Self {
        StateNoise { seed: 1, sigma: 0.01, bias: 0.0, period: 0.01 }
    }
}

impl Tunable for StateNoise {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        let mut seed = self.seed as usize;
        v.integer(ParamMeta::new("seed", "", 0.0, 1e15, "seed of the sensor noise"), &mut seed);
        self.seed = seed as u64;
        v.real(ParamMeta::new("sigma", "", 0.0, 100.0, "σ of each measured state"), &mut self.sigma);
        v.real(ParamMeta::new("bias", "", -100.0, 100.0, "bias of each measured state"), &mut self.bias);
        v.real(ParamMeta::positive("period", "s", 0.0, 1e4, "time a measurement is held"), &mut self.period);
    }
}

/// A law reading its state through [`StateNoise`] (module docs); `L` the law (any one, boxed, by
/// default).
pub struct Measured<L: ?Sized = dyn ChainedLaw + Send> {
    params: StateNoise,
    noise: Noise,
    inner: Box<L>,
}

impl<L: ChainedLaw + ?Sized> Measured<L> {
    /// `inner` behind the sensor `params`.
    pub fn new(inner: Box<L>, params: StateNoise) -> Self {
        Measured { inner, params, noise: Noise::new(params.seed) }
    }

    /// The law behind the sensor.
    pub fn inner(&self) -> &L {
        &self.inner
    }

    /// True when the sensor adds nothing (σ = 0, no bias): the law reads the state itself.
    fn silent(&self) -> bool {
        self.params.sigma == 0.0 && self.params.bias == 0.0
    }

    /// The law, without the sensor.
    pub fn into_inner(self) -> Box<L> {
        self.inner
    }

    /// The measurement of `x` at time `t` into `y`.
    fn measure(&self, t: f64, x: &[f64], y: &mut [f64]) {
        let p = &self.params;
        if p.sigma == 0.0 && p.bias == 0.0 {
            // A silent sensor: the state itself (x + 0 would turn −0 into +0).
            y.copy_from_slice(x);
            return;
        }
        let k = (t / p.period).floor().max(0.0) as u64;
        for (i, (y, x)) in y.iter_mut().zip(x).enumerate() {
            *y = x + self.noise.sample(i as u64, k, p.sigma, p.bias);
        }
    }
}

impl<L: ChainedLaw + ?Sized> ChainedLaw for Measured<L> {
    fn id(&self) -> &'static str {
        self.inner.id()
    }
    fn label(&self) -> String {
        self.inner.label()
    }
    fn coords(&self) -> Coords {
        self.inner.coords()
    }
    fn pure_feedback(&self) -> bool {
        self.inner.pure_feedback()
    }
    fn internal_states(&self) -> usize {
        self.inner.internal_states()
    }
    fn internal_names(&self) -> Vec<String> {
        self.inner.internal_names()
    }
    fn start(&mut self, x0: &[f64], horizon: f64, internal0: &mut [f64]) -> Result<(), SimError> {
        // The law tunes itself (gains, tables) on what it measures at t = 0.
        if self.silent() {
            return self.inner.start(x0, horizon, internal0);
        }
        let mut y = vec![0.0; x0.len()];
        self.measure(0.0, x0, &mut y);
        self.inner.start(&y, horizon, internal0)
    }
    fn control(&self, t: f64, t_seg: f64, x: &[f64], internal: &[f64], dinternal: &mut [f64]) -> [f64; 2] {
        if self.silent() {
            return self.inner.control(t, t_seg, x, internal, dinternal);
        }
        let mut buf = [0.0; 16];
        let mut long = Vec::new();
        let y: &mut [f64] = if x.len() <= buf.len() {
            &mut buf[..x.len()]
        } else {
            long.resize(x.len(), 0.0);
            &mut long
        };
        self.measure(t, x, y);
        self.inner.control(t, t_seg, y, internal, dinternal)
    }
    fn after_step(&mut self, t: f64, x: &[f64], internal: &[f64]) {
        if self.silent() {
            return self.inner.after_step(t, x, internal);
        }
        let mut y = vec![0.0; x.len()];
        self.measure(t, x, &mut y);
        self.inner.after_step(t, &y, internal)
    }
    fn breakpoints(&self) -> Vec<f64> {
        self.inner.breakpoints()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::control::chained::sigma::{SigmaParams, SigmaProcess};
    use crate::sim::control::chained::simulate_law;

    /// Without noise the wrapped law is the law, bit for bit; with it the run changes, repeats
    /// for its seed, and the measurement is held over a sensor period.
    #[test]
    fn a_silent_sensor_is_the_law_and_a_noisy_one_is_seeded() {
        let x0 = [0.3, -0.2, 0.4];
        let plain = simulate_law(&mut SigmaProcess::new(SigmaParams::default()), &x0, 1e-3, 5.0).unwrap();
        let silent = StateNoise { sigma: 0.0, ..Default::default() };
        let mut law = Measured::new(Box::new(SigmaProcess::new(SigmaParams::default())), silent);
        assert_eq!(simulate_law(&mut law, &x0, 1e-3, 5.0).unwrap(), plain);
        let noisy = |seed| {
            let p = StateNoise { seed, ..Default::default() };
            let mut law = Measured::new(Box::new(SigmaProcess::new(SigmaParams::default())), p);
            simulate_law(&mut law, &x0, 1e-3, 5.0).unwrap()
        };
        let (a, b, c) = (noisy(1), noisy(1), noisy(2));
        assert_eq!(a, b);
        assert_ne!(a, plain);
        assert_ne!(a, c);
        let m = Measured::new(Box::new(SigmaProcess::new(SigmaParams::default())), StateNoise::default());
        let (mut y1, mut y2, mut y3) = ([0.0; 3], [0.0; 3], [0.0; 3]);
        m.measure(0.0101, &x0, &mut y1);
        m.measure(0.0199, &x0, &mut y2);
        m.measure(0.0201, &x0, &mut y3);
        assert_eq!(y1, y2);
        assert_ne!(y1, y3);
    }
}
