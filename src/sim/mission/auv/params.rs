//! The mission loop's tuning ([`AuvMissionParams`], Tables 6.1–6.2) and how "sensed" is measured
//! ([`SensingReading`]).

use serde::{Deserialize, Serialize};

use crate::sim::params::{check_ranges, choose, ParamMeta, ParamVisitor, Tunable};
use crate::sim::plan::auv_poly::AuvPlanParams;
use crate::sim::SimError;

/// How the distance that decides "sensed" is measured (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SensingReading {
    /// Distance to the obstacle's surface.
    #[default]
    Surface,
    /// Distance to a hill's peak (spheres: to the surface).
    Peak,
}

impl SensingReading {
    /// The scene-file name.
    pub fn as_str(self) -> &'static str {
        match self {
            SensingReading::Surface => "surface",
            SensingReading::Peak => "peak",
        }
    }
}

/// Tuning of the mission loop (Tables 6.1, 6.2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AuvMissionParams {
    /// Operation time T, s: the goal is reached at `t0 + T`.
    pub duration: f64,
    /// Sampling period T_s, s: how often newly sensed obstacles are checked (must divide into whole steps of `dt`).
    pub sample_period: f64,
    /// Sensing range R_s, m: radius of the sensing sphere about the AUV's centre.
    pub sensing_range: f64,
    /// Integration step dt, s (fixed; RK4).
    pub dt: f64,
    /// How "sensed" is measured.
    pub sensing: SensingReading,
    /// The planner (δ, angles per contour, samples, margin, pitch sign, roll gain k of (6.2.6)).
    pub plan: AuvPlanParams,
}

impl Default for AuvMissionParams {
    /// Table 6.1: T = 40 s, T_s = 1 s, R_s = 20 m; dt = 10 ms.
    fn default() -> Self {
        AuvMissionParams {
            duration: 40.0,
            sample_period: 1.0,
            sensing_range: 20.0,
            dt: 0.01,
            sensing: SensingReading::Surface,
            plan: AuvPlanParams::default(),
        }
    }
}

impl Tunable for AuvMissionParams {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        v.real(ParamMeta::positive("duration", "s", 0.0, 1e5, "operation time T"), &mut self.duration);
        v.real(ParamMeta::positive("sample_period", "s", 0.0, 1e4, "sampling period T_s"), &mut self.sample_period);
        v.real(ParamMeta::new("sensing_range", "m", 0.0, 1e4, "sensing range R_s"), &mut self.sensing_range);
        v.real(ParamMeta::positive("dt", "s", 0.0, 10.0, "integration step"), &mut self.dt);
        choose(
            v,
            ParamMeta::new("sensing", "", 0.0, 0.0, "distance that decides sensed"),
            &[("surface", SensingReading::Surface), ("peak", SensingReading::Peak)],
            &mut self.sensing,
        );
        v.begin_group("plan");
        self.plan.visit(v);
        v.end_group();
    }
}

impl AuvMissionParams {
    /// Checks every field's range, that the mission holds at most
    /// [`crate::sim::budget::MAX_STEPS`] steps, that `T_s ≤ T`, and that `T_s` is a whole number
    /// of steps `dt`.
    pub fn validate(&self) -> Result<(), SimError> {
        let mut copy = *self;
        if let Some((name, expected, got)) = check_ranges(&mut copy).into_iter().next() {
            return Err(SimError::invalid(&name, &expected, got));
        }
        crate::sim::budget::check_horizon("dt", "duration", self.dt, self.duration)?;
        if self.sample_period > self.duration {
            return Err(SimError::invalid(
                "sample_period",
                &format!("a period ≤ duration = {} s", self.duration),
                self.sample_period,
            ));
        }
        let n = (self.sample_period / self.dt).round();
        if n < 1.0 || (n * self.dt - self.sample_period).abs() > 1e-9 * self.sample_period {
            return Err(SimError::invalid(
                "dt",
                &format!("a step that divides sample_period = {} s into whole steps", self.sample_period),
                self.dt,
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn invalid_parameters_name_the_field() {
        let name = |p: AuvMissionParams| match p.validate() {
            Err(SimError::InvalidParameter { name, .. }) => name,
            other => format!("{other:?}"),
        };
        let d = AuvMissionParams::default();
        assert_eq!(name(AuvMissionParams { dt: 0.3, ..d }), "dt");
        assert_eq!(name(AuvMissionParams { dt: 0.0, ..d }), "dt");
        assert_eq!(name(AuvMissionParams { sample_period: 50.0, ..d }), "sample_period");
        assert_eq!(name(AuvMissionParams { sensing_range: -1.0, ..d }), "sensing_range");
        assert_eq!(name(AuvMissionParams { plan: AuvPlanParams { delta: 0.0, ..d.plan }, ..d }), "plan.delta");
        assert!(d.validate().is_ok());
    }
}
