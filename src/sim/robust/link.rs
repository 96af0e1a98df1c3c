//! Lossy, late links (chapter 8, "communication imperfectness"; [`LinkModel`]): in each
//! sampling period every directed link `j → i` of a sensing or communication graph is lost with
//! probability `p`, independently (a Bernoulli draw keyed by the period and the link, so that the
//! run does not depend on the order of the draws), and what arrives was measured `delay` periods
//! earlier.

use serde::{Deserialize, Serialize};

use crate::sim::math::rng::Rng;
use crate::sim::params::{ParamMeta, ParamVisitor, Tunable};

/// Drop probability and delay of every link.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LinkModel {
    /// Probability that a link is lost in one sampling period, 0..1.
    pub drop_probability: f64,
    /// Periods by which what arrives is late (0: the current measurement).
    pub delay: usize,
    /// Seed of the draws.
    pub seed: u64,
}

impl Default for LinkModel {
    fn default() -> Self {
        LinkModel { drop_probability: 0.2, delay: 0, seed: 1 }
    }
}

impl LinkModel {
    /// True when link `from → to` delivers in sampling period `period`.
    pub fn delivers(&self, period: u64, from: usize, to: usize) -> bool {
        if self.drop_probability <= 0.0 {
            return true;
        }
        let key = period.wrapping_mul(0x1_0000_0001) ^ ((from as u64) << 20) ^ to as u64;
        Rng::keyed(self.seed ^ 0x11AC_0FFE, key).uniform(0.0, 1.0) >= self.drop_probability
    }
}

impl Tunable for LinkModel {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        v.real(
            ParamMeta::new("drop_probability", "", 0.0, 1.0, "probability a link is lost per period"),
            &mut self.drop_probability,
        );
        v.integer(ParamMeta::new("delay", "periods", 0.0, 1000.0, "periods what arrives is late"), &mut self.delay);
        let mut seed = self.seed as usize;
        v.integer(ParamMeta::new("seed", "", 0.0, 1e15, "seed of the drops"), &mut seed);
        self.seed = seed as u64;
    }
}

#[cfg(test)]
mod tests {
    use super::LinkModel;

    #[test]
    fn links_drop_at_their_rate_and_repeat() {
        let m = LinkModel { drop_probability: 0.3, delay: 0, seed: 9 };
        let n = 20_000u64;
        let lost = (0..n).filter(|&k| !m.delivers(k, 1, 2)).count() as f64 / n as f64;
        assert!((lost - 0.3).abs() < 0.02, "{lost}");
        assert_eq!(m.delivers(17, 3, 4), m.delivers(17, 3, 4));
        let other = LinkModel { seed: 10, ..m };
        assert!((0..100).any(|k| m.delivers(k, 1, 2) != other.delivers(k, 1, 2)));
        assert!((0..100).all(|k| LinkModel { drop_probability: 0.0, ..m }.delivers(k, 0, 1)));
    }
}
