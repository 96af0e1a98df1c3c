//! A planned trajectory ([`Plan`]): the member `(b4, c4)` of the family, its position and pose
//! ((6.2.2), (6.2.6)–(6.2.8)), its reference controls (6.2.4)–(6.2.5), its exact depth range, and
//! Remark 6.3.1's certified collision test ([`Plan::collision`]).

use std::fmt;

use serde::{Deserialize, Serialize};

use super::boundary::Boundary;
use super::certify::{certify_world, Verdict};
use super::depth::DepthStrip;
use super::family::{Family, PiCoefficients};
use super::fast_family::FastFamily;
use super::feasibility::Feasibility;
use super::params::AuvPlanParams;
use crate::sim::math::poly::Poly;
use crate::sim::model::auv_kinematics::{AuvControls, AuvPose};
use crate::sim::world::{ObstacleId, World};
use crate::sim::SimError;

/// Which step of section 6.2.4 produced a plan.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlanKind {
    /// The optimum (6.2.13) itself ("*" in Fig. 6.4).
    Optimal,
    /// The first collision-free contour point ("+").
    Suboptimal,
    /// The first contour point that is collision-free and inside the depth strip, after a
    /// collision-free one outside it ("o").
    DepthAdjusted,
    /// The first collision-free point inside the depth strip that the vehicle's actuators can
    /// also fly ([`super::PlanCheck`]), after one they cannot (issue 18).
    LimitAdjusted,
}

impl PlanKind {
    /// `"optimal" | "suboptimal" | "depth_adjusted" | "limit_adjusted"`.
    pub fn as_str(self) -> &'static str {
        match self {
            PlanKind::Optimal => "optimal",
            PlanKind::Suboptimal => "suboptimal",
            PlanKind::DepthAdjusted => "depth_adjusted",
            PlanKind::LimitAdjusted => "limit_adjusted",
        }
    }
}

/// A planned trajectory: the family, the chosen `(b4, c4)`, and how it was found.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The family (6.2.2)–(6.2.3).
    pub family: Family,
    /// The chosen b4.
    pub b4: f64,
    /// The chosen c4.
    pub c4: f64,
    /// Which step chose it.
    pub kind: PlanKind,
    /// Why, in words.
    pub reason: String,
    /// Its performance index J (6.2.14), m³.
    pub cost: f64,
    /// The PI coefficients.
    pub pi: PiCoefficients,
    /// The depth strip (6.2.10).
    pub strip: DepthStrip,
    /// Roll gain k of (6.2.6), 1/s.
    pub roll_gain: f64,
    /// What the vehicle's actuators make of it, when the planner was given a
    /// [`super::PlanCheck`] ([`super::plan_within`]); `None` otherwise.
    pub feasibility: Option<Feasibility>,
    y: [Poly; 3],
    z: [Poly; 3],
    x: [Poly; 3],
}

fn with_derivatives(p: Poly) -> [Poly; 3] {
    let d = p.derivative();
    let dd = d.derivative();
    [p, d, dd]
}

impl Plan {
    /// The member `(b4, c4)` of `family` (no checks), labelled `kind`/`reason`.
    pub fn from_family(
        family: Family,
        b4: f64,
        c4: f64,
        kind: PlanKind,
        reason: String,
        strip: DepthStrip,
        roll_gain: f64,
    ) -> Plan {
        let pi = family.pi_coefficients();
        Plan::from_family_with_pi(family, pi, b4, c4, kind, reason, strip, roll_gain)
    }

    /// [`Plan::from_family`] with the family's performance index already computed.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn from_family_with_pi(
        family: Family,
        pi: PiCoefficients,
        b4: f64,
        c4: f64,
        kind: PlanKind,
        reason: String,
        strip: DepthStrip,
        roll_gain: f64,
    ) -> Plan {
        Plan {
            y: with_derivatives(family.y_of_x(b4)),
            z: with_derivatives(family.z_of_t(c4)),
            x: with_derivatives(family.x_of_t.clone()),
            family,
            b4,
            c4,
            kind,
            reason,
            cost: pi.value(b4, c4),
            pi,
            strip,
            roll_gain,
            feasibility: None,
        }
    }

    /// Start time t0, s.
    pub fn t0(&self) -> f64 {
        self.family.start.t
    }

    /// End time tf, s.
    pub fn tf(&self) -> f64 {
        self.family.goal.t
    }

    /// The position `(x(t), y(x(t)), z(t))`, (6.2.2).
    pub fn position(&self, t: f64) -> [f64; 3] {
        let x = self.x[0].eval(t);
        [x, self.y[0].eval(x), self.z[0].eval(t)]
    }

    /// `(ṗ, p̈)` at `t` (chain rule through `y(x(t))`).
    pub fn derivatives(&self, t: f64) -> ([f64; 3], [f64; 3]) {
        let x = self.x[0].eval(t);
        let (xd, xdd) = (self.x[1].eval(t), self.x[2].eval(t));
        let (y1, y2) = (self.y[1].eval(x), self.y[2].eval(x));
        ([xd, y1 * xd, self.z[1].eval(t)], [xdd, y2 * xd * xd + y1 * xdd, self.z[2].eval(t)])
    }

    /// Roll `φ = φ0 e^{−k(t − t0)}` of (6.2.6).
    pub fn roll(&self, t: f64) -> f64 {
        self.family.start.pose.phi * (-self.roll_gain * (t - self.t0())).exp()
    }

    /// The pose on the plan: ψ of (6.2.7), θ of (6.2.8) (with the pitch sign), φ of (6.2.6).
    pub fn pose(&self, t: f64) -> Result<AuvPose, SimError> {
        let p = self.position(t);
        let (d, _) = self.derivatives(t);
        let h = d[0].hypot(d[1]);
        if h.is_nan() || h <= 0.0 {
            return Err(SimError::Singular {
                what: "vertical motion: θ = ±π/2 (Assumption 3)".into(),
                at: format!("t = {t}"),
            });
        }
        let theta = (self.family.pitch.sigma() * d[2]).atan2(h);
        Ok(AuvPose { x: p[0], y: p[1], z: p[2], phi: self.roll(t), theta, psi: d[1].atan2(d[0]) })
    }

    /// The reference controls (6.2.4)–(6.2.5): `v = |ṗ|` and `ω` from (6.1.2) inverted along the
    /// plan, `ωx = φ̇ − ψ̇ sin θ`, `ωy = θ̇ cos φ + ψ̇ cos θ sin φ`, `ωz = −θ̇ sin φ + ψ̇ cos θ cos φ`
    /// (the printed (6.2.5) garbles these; they agree with it for [`PitchSign::NoseDown`]).
    ///
    /// [`PitchSign::NoseDown`]: crate::sim::model::auv_kinematics::PitchSign::NoseDown
    pub fn controls(&self, t: f64) -> Result<AuvControls, SimError> {
        let (d, dd) = self.derivatives(t);
        let h2 = d[0] * d[0] + d[1] * d[1];
        let v2 = h2 + d[2] * d[2];
        let h = h2.sqrt();
        if h.is_nan() || h <= 0.0 {
            return Err(SimError::Singular {
                what: "vertical motion: θ = ±π/2 (Assumption 3)".into(),
                at: format!("t = {t}"),
            });
        }
        let v = v2.sqrt();
        let sigma = self.family.pitch.sigma();
        let psi_dot = (dd[1] * d[0] - d[1] * dd[0]) / h2;
        let theta_dot = sigma * (dd[2] * h2 - d[2] * (d[0] * dd[0] + d[1] * dd[1])) / (h * v2);
        let (st, ct) = (sigma * d[2] / v, h / v);
        let phi = self.roll(t);
        let phi_dot = -self.roll_gain * phi;
        let (sf, cf) = phi.sin_cos();
        Ok(AuvControls {
            v,
            wx: phi_dot - psi_dot * st,
            wy: theta_dot * cf + psi_dot * ct * sf,
            wz: -theta_dot * sf + psi_dot * ct * cf,
        })
    }

    /// The state on the plan at `t` as a new start (section 6.2.2, replanning from `q^k`).
    pub fn boundary_at(&self, t: f64) -> Result<Boundary, SimError> {
        let (d, _) = self.derivatives(t);
        Ok(Boundary { t, pose: self.pose(t)?, speed: (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() })
    }

    /// Remark 6.3.1's test of whether an obstacle of `world` makes the plan collide from time
    /// `from` on: the certified check of [`plan`](super::plan) (module docs) over `[max(from, t0), tf]`; `None`
    /// when the plan is proved clear by `margin`.
    pub fn collision(&self, world: &World, margin: f64, from: f64) -> Option<Collision> {
        let fast = FastFamily::new(&self.family);
        let from = from.max(self.t0());
        match certify_world(&fast, self.b4, self.c4, world, margin, from, true)? {
            (obstacle, Verdict::Hit(t)) => Some(Collision { obstacle, t, certain: true }),
            (obstacle, Verdict::Undecided(t)) => Some(Collision { obstacle, t, certain: false }),
            (obstacle, Verdict::Clear) => Some(Collision { obstacle, t: from, certain: false }),
        }
    }

    /// [`Plan::collision`] over the whole plan with `params.margin`, as `(description, t)`.
    pub fn first_collision(&self, world: &World, params: &AuvPlanParams) -> Option<(String, f64)> {
        self.collision(world, params.margin, self.t0()).map(|c| (c.to_string(), c.t))
    }

    /// The exact depth range `(min z, max z)` of the plan over `[max(from, t0), tf]`: the ends and
    /// the roots of ż (a cubic), m.
    pub fn depth_range(&self, from: f64) -> (f64, f64) {
        let fast = FastFamily::new(&self.family);
        let from = from.clamp(self.t0(), self.tf());
        let z_from = if from == self.t0() { self.family.start.pose.z } else { self.position(from)[2] };
        fast.depth_range(self.c4, from, z_from, self.family.goal.pose.z)
    }
}

/// Where a plan meets an obstacle ([`Plan::collision`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Collision {
    /// The obstacle.
    pub obstacle: ObstacleId,
    /// A time of the collision, s (the earliest found by the left-first search).
    pub t: f64,
    /// True when a point inside the margin was found; false when the check could only not prove
    /// the plan clear (it then counts as a collision).
    pub certain: bool,
}

impl fmt::Display for Collision {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} {} t = {:.2} s", self.obstacle, if self.certain { "at" } else { "near (not certified)" }, self.t)
    }
}
