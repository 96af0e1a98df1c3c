//! The planner's tuning ([`AuvPlanParams`]): contour step and angles of (6.2.15)–(6.2.16), samples
//! and margin of (6.2.9)–(6.2.10), roll gain of (6.2.6), pitch sign.

use serde::{Deserialize, Serialize};

use crate::sim::model::auv_kinematics::PitchSign;
use crate::sim::params::{check_ranges, choose, ParamMeta, ParamVisitor, Tunable};
use crate::sim::SimError;

/// Tuning of the planner of section 6.2.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AuvPlanParams {
    /// Contour step δ of (6.2.15), m³ (the unit of J): smaller finds a point closer to the
    /// optimum but needs more rings.
    pub delta: f64,
    /// Angles per contour, (6.2.16): `α = 2πj/angle_steps` (the text: 360).
    pub angle_steps: usize,
    /// Most contours tried before giving up with [`SimError::NoSolution`].
    pub max_rings: usize,
    /// After this many contours the step doubles (and again after as many more, …), so that far
    /// detours are reached in few contours; 0 keeps the text's uniform step `iδ` throughout.
    pub doubling_rings: usize,
    /// Roll gain k of (6.2.6), 1/s: `φ = φ0 e^{−k(t − t0)}`.
    pub roll_gain: f64,
    /// Uniform sample times on `(t0, tf)` at which (6.2.9) and (6.2.10) are checked.
    pub samples: usize,
    /// Safety margin on `s` (m of depth) and sphere radii (m): `s > margin`; covers the gaps
    /// between samples and the vehicle's radius.
    pub margin: f64,
    /// Pitch sign of the planner's boundary data and kinematics.
    pub pitch: PitchSign,
    /// Use the printed sign `− (x − xp)²/m²` of (6.2.9) (physically wrong; for comparison only).
    pub printed_sign: bool,
}

impl Default for AuvPlanParams {
    fn default() -> Self {
        AuvPlanParams {
            delta: 100.0,
            angle_steps: 360,
            max_rings: 5_000,
            doubling_rings: 100,
            roll_gain: 1.0,
            samples: 100,
            margin: 0.1,
            pitch: PitchSign::NoseDown,
            printed_sign: false,
        }
    }
}

/// Most (b4, c4) candidates one replan may try, `max_rings × angle_steps` (the defaults try at
/// most 1.8·10^6): the bound on a search that finds no plan.
pub const MAX_CANDIDATES: f64 = 2e7;

impl AuvPlanParams {
    /// Checks every field against the ranges of [`Tunable::visit`], and that a replan tries at
    /// most `MAX_CANDIDATES` candidates; the first violation as an error.
    pub fn validate(&self) -> Result<(), SimError> {
        let mut copy = *self;
        if let Some((name, expected, got)) = check_ranges(&mut copy).into_iter().next() {
            return Err(SimError::invalid(&name, &expected, got));
        }
        let candidates = self.max_rings as f64 * self.angle_steps as f64;
        if candidates > MAX_CANDIDATES {
            return Err(SimError::invalid(
                "max_rings",
                &format!(
                    "at most 2·10^7 candidates a replan (max_rings × angle_steps, here {} × {})",
                    self.max_rings, self.angle_steps
                ),
                self.max_rings,
            ));
        }
        Ok(())
    }
}

impl Tunable for AuvPlanParams {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        v.real(ParamMeta::positive("delta", "m³", 0.0, 1e9, "contour step δ of (6.2.15)"), &mut self.delta);
        v.integer(ParamMeta::new("angle_steps", "", 4.0, 3600.0, "angles per contour (6.2.16)"), &mut self.angle_steps);
        v.integer(ParamMeta::new("max_rings", "", 1.0, 1e7, "most contours tried"), &mut self.max_rings);
        v.integer(
            ParamMeta::new("doubling_rings", "", 0.0, 1e7, "contours per doubling of δ (0: uniform iδ)"),
            &mut self.doubling_rings,
        );
        v.real(ParamMeta::positive("roll_gain", "1/s", 0.0, 100.0, "roll gain k of (6.2.6)"), &mut self.roll_gain);
        v.integer(
            ParamMeta::new("samples", "", 8.0, 1e4, "sample times checking (6.2.9), (6.2.10)"),
            &mut self.samples,
        );
        v.real(ParamMeta::new("margin", "m", 0.0, 100.0, "safety margin on s and sphere radii"), &mut self.margin);
        choose(
            v,
            ParamMeta::new("pitch", "", 0.0, 0.0, "sign of θ in ż = ±v sin θ"),
            &[("nose_down", PitchSign::NoseDown), ("nose_up", PitchSign::NoseUp)],
            &mut self.pitch,
        );
        v.flag(
            ParamMeta::new("printed_sign", "", 0.0, 0.0, "use the printed (wrong) sign of (6.2.9)"),
            &mut self.printed_sign,
        );
    }
}
