//! The judge of the planner's constraint-aware search ([`ActuatorCheck`], issue 18): the inputs the
//! feedforward ([`feedforward`]) needs along a plan against the NPS AUV II's limits.
//!
//! A plan is *feasible* when, at [`FeasibilityParams::samples`] uniform times over `[t0, tf]`
//! (both ends included; 200 by default, every 0.2 s of a 40 s plan), the thrust, the rudder and the stern planes (δb = −δs) that keep the
//! vehicle exactly on it stay within `authority × limit`. The rest of each limit is left to the
//! feedback that brings the vehicle onto the plan and holds it there (a vehicle that starts off
//! the plan, noise, a current). The feedforward is a smooth function of time along a plan (its
//! polynomials and their derivatives), so a sample every 0.2 s with 25 % of headroom holds between
//! the samples: the property test tracks ≥ 500 random feasible plans on the NPS dynamics within
//! the limits.

use std::cell::Cell;

use serde::{Deserialize, Serialize};

use super::actuators::feedforward;
use super::params::TrackingParams;
use super::reference::AuvReference;
use crate::sim::model::nps_auv::{Actuators, NpsAuv};
use crate::sim::params::{ParamMeta, ParamVisitor, Tunable};
use crate::sim::plan::auv_poly::{Feasibility, Plan, PlanCheck};

/// Tuning of the constraint-aware planning (`[tracking.feasibility]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FeasibilityParams {
    /// Check every plan against the actuators (on by default wherever the NPS AUV II tracks):
    /// false is the text's planner, which may pick a plan the planes cannot fly.
    pub enabled: bool,
    /// Fraction of each limit the feedforward may use (0.75: a quarter is left to the feedback).
    pub authority: f64,
    /// Sample times along a plan at which the feedforward is checked.
    pub samples: usize,
    /// Contour levels searched past the first collision-free plan inside the depth strip (each
    /// 1.25 times as far beyond it as the last) before giving up (that plan is then flown, and an
    /// event says by how much it exceeds the limits).
    pub max_levels: usize,
    /// Longest operation time T the first plan may take when no plan of the scene's T is feasible,
    /// s (0: T is fixed). Tried in steps of [`FeasibilityParams::duration_step`].
    pub max_duration: f64,
    /// Step between the operation times tried, s.
    pub duration_step: f64,
}

impl Default for FeasibilityParams {
    fn default() -> Self {
        FeasibilityParams {
            enabled: true,
            authority: 0.75,
            samples: 200,
            max_levels: 40,
            max_duration: 0.0,
            duration_step: 5.0,
        }
    }
}

impl Tunable for FeasibilityParams {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        v.flag(ParamMeta::new("enabled", "", 0.0, 0.0, "plan only what the actuators can fly"), &mut self.enabled);
        v.real(
            ParamMeta::positive("authority", "", 0.0, 1.0, "fraction of each limit the feedforward may use"),
            &mut self.authority,
        );
        v.integer(ParamMeta::new("samples", "", 2.0, 1e5, "sample times checked along a plan"), &mut self.samples);
        v.integer(
            ParamMeta::new("max_levels", "", 0.0, 200.0, "contour levels searched for a feasible plan"),
            &mut self.max_levels,
        );
        v.real(
            ParamMeta::new("max_duration", "s", 0.0, 1e5, "longest operation time T tried (0: T fixed)"),
            &mut self.max_duration,
        );
        v.real(
            ParamMeta::positive("duration_step", "s", 0.0, 1e4, "step between the times T tried"),
            &mut self.duration_step,
        );
    }
}

/// The feedforward of a plan against the NPS AUV II's limits ([`PlanCheck`], module docs).
#[derive(Debug, Clone)]
pub struct ActuatorCheck {
    auv: NpsAuv,
    gains: TrackingParams,
    settings: FeasibilityParams,
    /// The sample index of the last violation: a rejected candidate's neighbour usually fails
    /// there too, so it is tried first.
    last_violation: Cell<usize>,
}

impl ActuatorCheck {
    /// The judge for `auv` under `gains` (the feedforward at zero error uses none of the gains but
    /// the speed floor of (6.4.7)).
    pub fn new(auv: NpsAuv, gains: TrackingParams, settings: FeasibilityParams) -> ActuatorCheck {
        ActuatorCheck { auv, gains, settings, last_violation: Cell::new(0) }
    }

    /// The settings.
    pub fn settings(&self) -> &FeasibilityParams {
        &self.settings
    }

    /// The margin of the inputs `a` at time `t` (module docs), the smallest over T, δr, δs.
    fn margin_of(&self, a: &Actuators, t: f64) -> Feasibility {
        let p = self.auv.params();
        let k = self.settings.authority;
        let fin = |needed: f64, input| Feasibility {
            margin: (k * p.fin_max - needed.abs()) / p.fin_max,
            t,
            input,
            needed,
            limit: p.fin_max,
        };
        let thrust = {
            let limit = if a.thrust >= 0.0 { p.thrust_max } else { -p.thrust_min };
            // A propeller that cannot reverse (thrust_min = 0) has no room astern at all.
            let margin = if limit > 0.0 { (k * limit - a.thrust.abs()) / limit } else { -1.0 };
            Feasibility { margin, t, input: "T", needed: a.thrust, limit }
        };
        let mut worst = thrust;
        for f in [fin(a.rudder, "delta_r"), fin(a.stern, "delta_s")] {
            if f.margin < worst.margin {
                worst = f;
            }
        }
        worst
    }

    /// The margin at sample `i` of `n` over `[t0, tf]`; a reference or feedforward that fails
    /// (a singular plan) is infinitely infeasible there.
    fn at_sample(&self, plan: &Plan, i: usize, n: usize) -> Feasibility {
        let (t0, tf) = (plan.t0(), plan.tf());
        let t = if i + 1 == n { tf } else { t0 + (tf - t0) * i as f64 / (n - 1) as f64 };
        let a = plan.sample(t).and_then(|r| feedforward(&self.auv, &self.gains, &r));
        match a {
            Ok(a) if [a.thrust, a.rudder, a.stern].iter().all(|x| x.is_finite()) => self.margin_of(&a, t),
            _ => Feasibility { margin: f64::NEG_INFINITY, t, input: "T", needed: f64::NAN, limit: 0.0 },
        }
    }
}

impl PlanCheck for ActuatorCheck {
    fn check(&self, plan: &Plan, full: bool) -> Feasibility {
        let n = self.settings.samples.max(2);
        let hint = self.last_violation.get().min(n - 1);
        if !full {
            let f = self.at_sample(plan, hint, n);
            if !f.feasible() {
                return f;
            }
        }
        let mut worst = Feasibility { margin: f64::INFINITY, t: plan.t0(), input: "T", needed: 0.0, limit: 0.0 };
        for i in 0..n {
            let f = self.at_sample(plan, i, n);
            if f.margin < worst.margin {
                worst = f;
            }
            if !f.feasible() {
                self.last_violation.set(i);
                if !full {
                    return f;
                }
            }
        }
        worst
    }

    fn max_levels(&self) -> usize {
        self.settings.max_levels
    }
}
