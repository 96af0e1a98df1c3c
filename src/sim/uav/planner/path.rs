//! Section 7.2.1: one leg of the parametric feasible trajectories for the unicycle UAV (7.1.1),
//! the path family (7.2.1) in a4, the time law (7.2.2) and the controls (7.2.3).
//!
//! # The family in closed form
//!
//! (7.2.1) with a0..a3 from (7.2.6) is the Hermite cubic `p3(x)` through `(x0, y0, tanθ0)` and
//! `(xf, yf, tanθf)` plus `a4 · w(x)`, where `w(x) = x⁴ − h(x) B⁻¹ A` is the monic quartic with a
//! double root at x0 and at xf, i.e. `w(x) = (x − x0)² (x − xf)²` (the bracket of (7.2.8)). We
//! evaluate that form, which is the same family with the same a4 but does not lose digits to
//! `x⁴ ≈ 10⁸` on a 100-mile map; a test checks it against the printed `B1⁻¹ (Y1 − A1 a4)`.
//! (7.2.2) is solved in `τ = t − t0` (the same cubic, better conditioned than powers of t).
//!
//! # Reading: the planning frame
//!
//! The text writes y = f(x) in world axes, which is singular whenever x_f = x_0 or a heading is
//! vertical. [`PlanFrame::World`] does exactly that (and reports those cases as
//! [`SimError::Singular`]); [`PlanFrame::Chord`] (the default) applies the same formulas in axes
//! whose x runs along the chord from start to goal, so a leg is singular only if start and goal
//! coincide or a boundary heading is perpendicular to the chord. Headings are converted between
//! the frames; (7.2.3) is frame-independent (v is a norm, ω a rate).
//!
//! # The heading branch
//!
//! The proof of Theorem 11 takes θ = arctan(ẏ/ẋ) or that plus π. We use `atan2(ẏ, ẋ)`, which is
//! the branch selected by the sign of ẋ; a plan is refused if ẋ of (7.2.2) changes sign inside
//! the leg (the path would reverse, and ω of (7.2.3) is singular where ẋ = ẏ = 0).

use crate::sim::model::SINGULAR_COS;
use crate::sim::uav::{finite, wrap_angle, Vec2};
use crate::sim::SimError;

/// A boundary condition q = (x, y, θ, v) of section 7.2.1, in world axes.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct UavState {
    /// x, miles.
    pub x: f64,
    /// y, miles.
    pub y: f64,
    /// Heading θ, rad.
    pub theta: f64,
    /// Speed v, miles/s (> 0 at a boundary of a plan).
    pub v: f64,
}

impl Default for UavState {
    fn default() -> Self {
        UavState { x: 0.0, y: 0.0, theta: 0.0, v: 0.05 }
    }
}

impl UavState {
    /// `(x, y)`.
    pub fn position(&self) -> Vec2 {
        [self.x, self.y]
    }
}

/// Axes in which y = f(x) of (7.2.1) is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlanFrame {
    /// World axes, exactly as printed (singular when x_f = x_0).
    World,
    /// x along the chord from start to goal (singular only when they coincide).
    #[default]
    Chord,
}

impl PlanFrame {
    /// The scene-file name.
    pub fn as_str(self) -> &'static str {
        match self {
            PlanFrame::World => "world",
            PlanFrame::Chord => "chord",
        }
    }
}

/// One sample of a plan: pose, controls (7.2.3) and the path derivatives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanSample {
    /// Position, world axes, miles.
    pub p: Vec2,
    /// Heading θ, world axes, rad.
    pub theta: f64,
    /// v of (7.2.3), miles/s.
    pub v: f64,
    /// ω of (7.2.3), rad/s.
    pub omega: f64,
}

/// A planned leg: (7.2.2) for x(t) and (7.2.1) for y(x) in the plan frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PolyPlan {
    /// World position of the plan frame's origin.
    pub(super) origin: Vec2,
    /// Rotation of the plan frame: world = origin + R(angle) · plan.
    pub(super) cos: f64,
    pub(super) sin: f64,
    /// Frame rotation angle, rad.
    pub(super) angle: f64,
    /// Start and final time.
    pub t0: f64,
    /// Final time t_f (may exceed the requested one after a Theorem-12 extension).
    pub tf: f64,
    /// b0..b3 of (7.2.2) in τ = t − t0.
    pub(super) b: [f64; 4],
    /// Hermite cubic p3 in u = x − x0: c0 + c1 u + c2 u² + c3 u³.
    pub(super) c: [f64; 4],
    /// x0 and xf in the plan frame.
    pub(super) x0: f64,
    pub(super) xf: f64,
    /// The family parameter a4 of (7.2.1).
    pub a4: f64,
    /// What the UAV's limits make of the plan (planning under [`super::avoid::AvoidParams::limits`]
    /// only; issue 18).
    pub feasibility: Option<super::feasibility::UavFeasibility>,
}

/// Hermite cubic in u ∈ [0, l] with values y0, y1 and slopes m0, m1: coefficients of 1, u, u², u³.
fn hermite(l: f64, y0: f64, m0: f64, y1: f64, m1: f64) -> [f64; 4] {
    let d = (y1 - y0) / l;
    [y0, m0, (3.0 * d - 2.0 * m0 - m1) / l, (m0 + m1 - 2.0 * d) / (l * l)]
}

/// (p, p′, p″) of the cubic c0 + c1 u + c2 u² + c3 u³ at u.
#[inline]
pub(super) fn cubic(c: &[f64; 4], u: f64) -> (f64, f64, f64) {
    (c[0] + u * (c[1] + u * (c[2] + u * c[3])), c[1] + u * (2.0 * c[2] + 3.0 * u * c[3]), 2.0 * c[2] + 6.0 * u * c[3])
}

impl PolyPlan {
    /// Plans from `start` at `t0` to `goal` at `tf` with parameter `a4`, (7.2.1)–(7.2.2).
    ///
    /// Errors: `tf ≤ t0`, non-finite input, a boundary speed ≤ 0, `x_f = x_0` in the plan frame,
    /// a heading perpendicular to the plan's x axis (tan θ infinite), or an ẋ that changes sign
    /// inside the leg (Theorem 11 needs one heading branch).
    pub fn new(
        start: &UavState,
        goal: &UavState,
        t0: f64,
        tf: f64,
        a4: f64,
        frame: PlanFrame,
    ) -> Result<Self, SimError> {
        for (n, v) in [
            ("start.x", start.x),
            ("start.y", start.y),
            ("start.theta", start.theta),
            ("start.v", start.v),
            ("goal.x", goal.x),
            ("goal.y", goal.y),
            ("goal.theta", goal.theta),
            ("goal.v", goal.v),
            ("t0", t0),
            ("tf", tf),
            ("a4", a4),
        ] {
            finite(n, v)?;
        }
        if tf <= t0 {
            return Err(SimError::invalid("tf", &format!("a final time > t0 = {t0} (B2 of (7.2.2) is singular)"), tf));
        }
        if start.v <= 0.0 {
            return Err(SimError::invalid("start.v", "a speed > 0 (ω of (7.2.3) is singular at v = 0)", start.v));
        }
        if goal.v <= 0.0 {
            return Err(SimError::invalid("goal.v", "a speed > 0 (ω of (7.2.3) is singular at v = 0)", goal.v));
        }
        let (origin, angle) = match frame {
            PlanFrame::World => ([0.0, 0.0], 0.0),
            PlanFrame::Chord => {
                let d = [goal.x - start.x, goal.y - start.y];
                if d[0].hypot(d[1]) < 1e-9 * (1.0 + start.x.abs().max(start.y.abs())) {
                    return Err(SimError::Singular {
                        what: "start and goal coincide: the chord frame of the path (7.2.1) is undefined".into(),
                        at: format!("({}, {})", start.x, start.y),
                    });
                }
                (start.position(), d[1].atan2(d[0]))
            }
        };
        let (sin, cos) = angle.sin_cos();
        let to_plan = |p: Vec2| {
            let d = [p[0] - origin[0], p[1] - origin[1]];
            [cos * d[0] + sin * d[1], -sin * d[0] + cos * d[1]]
        };
        let p0 = to_plan(start.position());
        let pf = to_plan(goal.position());
        let (x0, xf) = (p0[0], pf[0]);
        if (xf - x0).abs() <= 1e-9 * (1.0 + x0.abs().max(xf.abs())) {
            return Err(SimError::Singular {
                what: "x_f = x_0: B1 of (7.2.1) is not invertible (use the chord frame)".into(),
                at: format!("x = {x0}"),
            });
        }
        let th0 = start.theta - angle;
        let thf = goal.theta - angle;
        for (name, th) in [("start.theta", th0), ("goal.theta", thf)] {
            if th.cos().abs() < SINGULAR_COS {
                return Err(SimError::Singular {
                    what: format!("{name} is perpendicular to the path's x axis: tan θ of Y1 in (7.2.1) is infinite"),
                    at: format!("θ = {th} rad in the plan frame"),
                });
            }
        }
        let l = xf - x0;
        let c = hermite(l, p0[1], th0.tan(), pf[1], thf.tan());
        // (7.2.2): x(τ) with x(0) = x0, ẋ(0) = v0 cos θ0, x(T) = xf, ẋ(T) = vf cos θf.
        let big_t = tf - t0;
        let b = hermite(big_t, x0, start.v * th0.cos(), xf, goal.v * thf.cos());
        let plan = PolyPlan { origin, cos, sin, angle, t0, tf, b, c, x0, xf, a4, feasibility: None };
        plan.check_branch()?;
        Ok(plan)
    }

    /// Refuses a plan whose ẋ(τ) (a quadratic) vanishes on [0, T].
    fn check_branch(&self) -> Result<(), SimError> {
        let big_t = self.tf - self.t0;
        let dx = |tau: f64| cubic(&self.b, tau).1;
        let s0 = dx(0.0);
        let sf = dx(big_t);
        let sign = (self.xf - self.x0).signum();
        let mut bad = if s0 * sign <= 0.0 {
            Some(0.0)
        } else if sf * sign <= 0.0 {
            Some(big_t)
        } else {
            None
        };
        // Interior extremum of the quadratic ẋ = b1 + 2 b2 τ + 3 b3 τ².
        if bad.is_none() && self.b[3] != 0.0 {
            let tau = -self.b[2] / (3.0 * self.b[3]);
            if tau > 0.0 && tau < big_t && dx(tau) * sign <= 0.0 {
                bad = Some(tau);
            }
        }
        match bad {
            Some(tau) => Err(SimError::Singular {
                what: "ẋ of (7.2.2) changes sign: the path would reverse (Theorem 11 needs one heading branch); \
                       a boundary heading points away from the goal or the leg time is too long"
                    .into(),
                at: format!("t = {}", self.t0 + tau),
            }),
            None => Ok(()),
        }
    }

    /// w(x) = (x − x0)²(x − xf)² = x⁴ − h(x) B⁻¹ A, the factor of a4 in (7.2.8), with w′ and w″.
    #[inline]
    pub(super) fn w(&self, x: f64) -> (f64, f64, f64) {
        let p = x - self.x0;
        let q = x - self.xf;
        (p * p * q * q, 2.0 * p * q * (p + q), 2.0 * (p * p + 4.0 * p * q + q * q))
    }

    /// The path y = f(x) of (7.2.1) in the plan frame, with f′ and f″.
    fn f(&self, x: f64) -> (f64, f64, f64) {
        let (y, y1, y2) = cubic(&self.c, x - self.x0);
        let (w, w1, w2) = self.w(x);
        (y + self.a4 * w, y1 + self.a4 * w1, y2 + self.a4 * w2)
    }

    /// Plan-frame x(τ) of (7.2.2) at time `t`.
    #[inline]
    pub(super) fn x_at(&self, t: f64) -> f64 {
        cubic(&self.b, t - self.t0).0
    }

    /// Pose and controls (7.2.3) at time `t` (clamped to [t0, tf]).
    pub fn sample(&self, t: f64) -> PlanSample {
        let (s, v, omega) = self.controls_at(t);
        let theta = wrap_angle(s.yd.atan2(s.xd) + self.angle);
        PlanSample { p: self.to_world([s.x, s.y]), theta, v, omega }
    }

    /// The controls `(v, ω)` of (7.2.3) at `t`, as [`PolyPlan::sample`] gives them (without the
    /// heading and the world position).
    #[inline]
    pub fn controls(&self, t: f64) -> (f64, f64) {
        let (_, v, omega) = self.controls_at(t);
        (v, omega)
    }

    #[inline]
    fn controls_at(&self, t: f64) -> (PathPoint, f64, f64) {
        let tau = (t - self.t0).clamp(0.0, self.tf - self.t0);
        let (x, xd, xdd) = cubic(&self.b, tau);
        let (y, f1, f2) = self.f(x);
        let yd = f1 * xd;
        let ydd = f2 * xd * xd + f1 * xdd;
        let s2 = xd * xd + yd * yd;
        // (7.2.3): v = √(ẋ² + ẏ²), ω = (ÿẋ − ẏẍ)/(ẋ² + ẏ²); s2 > 0 by check_branch.
        let v = s2.sqrt();
        let omega = (ydd * xd - yd * xdd) / s2;
        (PathPoint { x, y, xd, yd }, v, omega)
    }

    fn to_world(self, p: Vec2) -> Vec2 {
        [self.origin[0] + self.cos * p[0] - self.sin * p[1], self.origin[1] + self.sin * p[0] + self.cos * p[1]]
    }

    /// World point `p` in the plan frame.
    #[inline]
    pub(super) fn to_plan(self, p: Vec2) -> Vec2 {
        let d = [p[0] - self.origin[0], p[1] - self.origin[1]];
        [self.cos * d[0] + self.sin * d[1], -self.sin * d[0] + self.cos * d[1]]
    }

    /// World vector `v` in the plan frame.
    #[inline]
    pub(super) fn to_plan_vec(self, v: Vec2) -> Vec2 {
        [self.cos * v[0] + self.sin * v[1], -self.sin * v[0] + self.cos * v[1]]
    }

    /// The same boundary data with another a4.
    pub fn with_a4(&self, a4: f64) -> Self {
        PolyPlan { a4, ..*self }
    }

    /// World coefficients a0..a4 of (7.2.1) (meaningful for [`PlanFrame::World`] plans).
    pub fn world_coefficients(&self) -> [f64; 5] {
        // Expand p3(x − x0) + a4 (x − x0)²(x − xf)² in powers of x.
        let mut out = [0.0; 5];
        let (c, x0, xf, a4) = (self.c, self.x0, self.xf, self.a4);
        // (x − x0)^k for k = 0..3.
        let binom = [
            [1.0, 0.0, 0.0, 0.0],
            [-x0, 1.0, 0.0, 0.0],
            [x0 * x0, -2.0 * x0, 1.0, 0.0],
            [-x0 * x0 * x0, 3.0 * x0 * x0, -3.0 * x0, 1.0],
        ];
        for k in 0..4 {
            for j in 0..4 {
                out[j] += c[k] * binom[k][j];
            }
        }
        // (x − x0)²(x − xf)² = x⁴ − 2(x0 + xf)x³ + (x0² + 4x0xf + xf²)x² − 2x0xf(x0 + xf)x + x0²xf².
        let s = x0 + xf;
        let pr = x0 * xf;
        let w = [pr * pr, -2.0 * pr * s, x0 * x0 + 4.0 * pr + xf * xf, -2.0 * s, 1.0];
        for j in 0..5 {
            out[j] += a4 * w[j];
        }
        out
    }
}

/// A point of the plan's path in its own frame, with the time derivatives of (x, y).
#[derive(Debug, Clone, Copy)]
struct PathPoint {
    x: f64,
    y: f64,
    xd: f64,
    yd: f64,
}
