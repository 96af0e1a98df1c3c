//! The gains of (6.4.5) and (6.4.8), the weighting and saturation of the position error, and the
//! low-speed guard of (6.4.7) ([`TrackingParams`]).

use serde::{Deserialize, Serialize};

use crate::sim::params::{check_ranges, ParamMeta, ParamVisitor, Tunable};
use crate::sim::SimError;

/// Gains of (6.4.5) and (6.4.8), and the low-speed guard of (6.4.7).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrackingParams {
    /// k1 of (6.4.5): roll error gain, 1/s (the text: 1).
    pub k1: f64,
    /// k2 of (6.4.5): pitch error gain, 1/s (1).
    pub k2: f64,
    /// k3 of (6.4.5): yaw error gain, 1/s (1).
    pub k3: f64,
    /// γ of (6.4.5): `u1 = u1d cos ψe cos θe + γ² x_e`, 1/√s. Not given by the text; 0.5 lets the
    /// 6.4.3 vehicle, 26 m ahead of the plan's start, wait for it rather than back up at speed.
    pub gamma: f64,
    /// h1 of (6.4.8): surge speed error gain, 1/s (5).
    pub h1: f64,
    /// h2 of (6.4.8): pitch rate error gain, 1/s (5).
    pub h2: f64,
    /// h3 of (6.4.8): yaw rate error gain, 1/s (5).
    pub h3: f64,
    /// Length ℓ weighting the position error in `V = |x̄_e|²/(2ℓ²) + k̄ᵀ f(θ̄_e)`, m: `q` of (6.4.5)
    /// and τ′_v scale with `1/ℓ²`. The text's V adds m² to a pure number, i.e. ℓ = 1 m. Linearised,
    /// the lateral loop is `s² + k3 s + u1d²/(k3 ℓ²)`: with ℓ = 1 m, ω_n = 5 rad/s and ζ = 0.1 at
    /// 5 m/s, which ±20° fins follow only for centimetre errors (tested); ℓ = 7 m (default) gives
    /// ω_n = 0.5–0.7 rad/s, ζ = 1–0.7 over the plan's 3.5–5 m/s.
    pub position_scale: f64,
    /// Radius L at which the position error's pull saturates, m: V's position term is
    /// `H_L(|x̄_e|)/ℓ²` with `H_L(r) = r²/2` for `r ≤ L` and `L r − L²/2` beyond (Huber), so x̄_e
    /// enters (6.4.5) and τ′_v as `σ = x̄_e min(1, L/|x̄_e|)`. The proof of (6.4.5) is unchanged
    /// (σ ∥ x̄_e, so σ ⊥ u2 × x̄_e); the text's law is L = ∞ (any L ≥ 1e6 here). The default 10 m
    /// bounds the attitude the law asks for far from the plan (`|sin θe| ≲ L u1d/(k ℓ²) ≈ 1`), which
    /// otherwise pitches the 6.4.3 vehicle through θ = −π/2.
    pub position_saturation: f64,
    /// Speed below which (6.4.7) divides by this speed squared instead of v², m/s.
    pub speed_floor: f64,
}

impl Default for TrackingParams {
    fn default() -> Self {
        TrackingParams {
            k1: 1.0,
            k2: 1.0,
            k3: 1.0,
            gamma: 0.5,
            h1: 5.0,
            h2: 5.0,
            h3: 5.0,
            position_scale: 7.0,
            position_saturation: 10.0,
            speed_floor: 0.5,
        }
    }
}

impl Tunable for TrackingParams {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        v.real(ParamMeta::positive("k1", "1/s", 0.0, 100.0, "roll error gain k1 of (6.4.5)"), &mut self.k1);
        v.real(ParamMeta::positive("k2", "1/s", 0.0, 100.0, "pitch error gain k2 of (6.4.5)"), &mut self.k2);
        v.real(ParamMeta::positive("k3", "1/s", 0.0, 100.0, "yaw error gain k3 of (6.4.5)"), &mut self.k3);
        v.real(
            ParamMeta::positive("gamma", "1/√s", 0.0, 10.0, "γ of (6.4.5): u1 gains γ² x_e").labelled("γ"),
            &mut self.gamma,
        );
        v.real(ParamMeta::positive("h1", "1/s", 0.0, 1000.0, "speed error gain h1 of (6.4.8)"), &mut self.h1);
        v.real(ParamMeta::positive("h2", "1/s", 0.0, 1000.0, "pitch rate error gain h2 of (6.4.8)"), &mut self.h2);
        v.real(ParamMeta::positive("h3", "1/s", 0.0, 1000.0, "yaw rate error gain h3 of (6.4.8)"), &mut self.h3);
        v.real(
            ParamMeta::positive("position_scale", "m", 0.0, 1e4, "ℓ weighting |x_e|²/(2ℓ²) in V: q of (6.4.5) ∝ 1/ℓ²")
                .labelled("ℓ"),
            &mut self.position_scale,
        );
        v.real(
            ParamMeta::positive(
                "position_saturation",
                "m",
                0.0,
                1e6,
                "radius L where the position error's pull saturates",
            )
            .labelled("L"),
            &mut self.position_saturation,
        );
        v.real(
            ParamMeta::positive("speed_floor", "m/s", 0.0, 10.0, "floor on v in the 1/v² of (6.4.7)"),
            &mut self.speed_floor,
        );
    }
}

impl TrackingParams {
    /// The law exactly as printed: the default gains (the text's k and h, γ = 0.5) with ℓ = 1 m, L = ∞.
    pub fn printed() -> Self {
        TrackingParams { position_scale: 1.0, position_saturation: 1e6, ..Default::default() }
    }

    /// Checks every field against its range; the first violation as an error naming the field.
    pub fn validate(&self) -> Result<(), SimError> {
        let mut copy = *self;
        match check_ranges(&mut copy).into_iter().next() {
            Some((name, expected, got)) => Err(SimError::invalid(&name, &expected, got)),
            None => Ok(()),
        }
    }
}
