//! The scene file of the comparison (`scenario = "stabiliser_comparison"`, section 4.5).

use super::SceneConfig;
use crate::sim::control::chained::aperiodic::{DynamicU1Params, TianLiParams};
use crate::sim::control::chained::measured::StateNoise;
use crate::sim::control::chained::periodic::PeriodicParams;
use crate::sim::control::chained::pomet::RhoExpParams;
use crate::sim::control::chained::sigma::SigmaParams;
use crate::sim::control::chained::smooth::SmoothParams;
use crate::sim::control::chained::static_lqr::StaticLqrParams;
use crate::sim::scenario::chained::{Start, VehicleView};
use crate::sim::scenario::comparison::{Comparison, ComparisonLaws, CONTROLLERS};
use crate::sim::scenario::{Scenario, SimSettings};
use crate::sim::SimError;
use serde::Deserialize;

fn all_controllers() -> Vec<String> {
    CONTROLLERS.iter().map(|s| s.to_string()).collect()
}

fn literal() -> String {
    "literal".into()
}

/// The scene file of the comparison.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ComparisonScene {
    /// Always `"stabiliser_comparison"`.
    pub scenario: String,
    /// Optional window title.
    #[serde(default)]
    pub title: Option<String>,
    /// Step and horizon.
    pub sim: SimSettings,
    /// The common initial state (numbers as the text gives them).
    #[serde(default)]
    pub initial_state: Option<Vec<f64>>,
    /// `"literal"` or `"mapped"` (module doc).
    #[serde(default = "literal")]
    pub initial_state_reading: String,
    /// Which controllers, by id.
    #[serde(default = "all_controllers")]
    pub controllers: Vec<String>,
    /// The chapter-4 controller.
    #[serde(default)]
    pub smooth: SmoothParams,
    /// σ-process (section 3.2).
    #[serde(default)]
    pub sigma: SigmaParams,
    /// ρ-exponential stabiliser (4.5.2).
    #[serde(default)]
    pub rho_exp: RhoExpParams,
    /// Periodic time-varying control (section 3.3).
    #[serde(default)]
    pub periodic: PeriodicParams,
    /// Dynamic u1 of \[58\].
    #[serde(default)]
    pub dynamic_u1: DynamicU1Params,
    /// Tian–Li \[70\].
    #[serde(default)]
    pub tian_li: TianLiParams,
    /// The static LQR of the linearisation (`ch4_brockett`).
    #[serde(default)]
    pub static_lqr: StaticLqrParams,
    /// How the states are shown.
    #[serde(default)]
    pub vehicle: VehicleView,
    /// A noisy state sensor every law reads through (issue 18; absent: the exact state).
    #[serde(default)]
    pub noise: Option<StateNoise>,
}

impl SceneConfig for ComparisonScene {
    const KIND: &'static str = Comparison::KIND;
    fn into_scenario(self) -> Result<Box<dyn Scenario>, SimError> {
        let start = Start::new(self.initial_state, self.vehicle)?;
        let laws = ComparisonLaws {
            smooth: self.smooth,
            sigma: self.sigma,
            rho_exp: self.rho_exp,
            periodic: self.periodic,
            dynamic_u1: self.dynamic_u1,
            tian_li: self.tian_li,
            static_lqr: self.static_lqr,
        };
        let c = Comparison::new(self.sim, start, self.initial_state_reading, self.controllers, laws, self.title);
        Ok(Box::new(c.with_noise(self.noise)))
    }
}
