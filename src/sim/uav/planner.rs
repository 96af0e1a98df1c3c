//! Section 7.2: parametric feasible trajectories for the unicycle UAV (7.1.1) and their
//! replanning around moving circular obstacles.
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

use super::{finite, wrap_angle, Vec2};
use crate::sim::math::interval::merge_intervals;
use crate::sim::model::SINGULAR_COS;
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

/// A moving circular obstacle of Fig. 7.3: centre at the reference time, constant velocity.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MovingDisc {
    /// Centre x at t = 0 (or at the planning instant, see [`MovingDisc::at`]), miles.
    pub x: f64,
    /// Centre y, miles.
    pub y: f64,
    /// Velocity v_{o,x}, miles/s.
    pub vx: f64,
    /// Velocity v_{o,y}, miles/s.
    pub vy: f64,
    /// Radius R, miles.
    pub radius: f64,
}

impl Default for MovingDisc {
    fn default() -> Self {
        MovingDisc { x: 0.0, y: 0.0, vx: 0.0, vy: 0.0, radius: 1.0 }
    }
}

impl MovingDisc {
    /// Centre at time `t` (constant velocity from t = 0).
    pub fn at(&self, t: f64) -> Vec2 {
        [self.x + self.vx * t, self.y + self.vy * t]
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
    origin: Vec2,
    /// Rotation of the plan frame: world = origin + R(angle) · plan.
    cos: f64,
    sin: f64,
    /// Frame rotation angle, rad.
    angle: f64,
    /// Start and final time.
    pub t0: f64,
    /// Final time t_f (may exceed the requested one after a Theorem-12 extension).
    pub tf: f64,
    /// b0..b3 of (7.2.2) in τ = t − t0.
    b: [f64; 4],
    /// Hermite cubic p3 in u = x − x0: c0 + c1 u + c2 u² + c3 u³.
    c: [f64; 4],
    /// x0 and xf in the plan frame.
    x0: f64,
    xf: f64,
    /// The family parameter a4 of (7.2.1).
    pub a4: f64,
}

/// Hermite cubic in u ∈ [0, l] with values y0, y1 and slopes m0, m1: coefficients of 1, u, u², u³.
fn hermite(l: f64, y0: f64, m0: f64, y1: f64, m1: f64) -> [f64; 4] {
    let d = (y1 - y0) / l;
    [y0, m0, (3.0 * d - 2.0 * m0 - m1) / l, (m0 + m1 - 2.0 * d) / (l * l)]
}

fn cubic(c: &[f64; 4], u: f64) -> (f64, f64, f64) {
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
        let plan = PolyPlan { origin, cos, sin, angle, t0, tf, b, c, x0, xf, a4 };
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
    fn w(&self, x: f64) -> (f64, f64, f64) {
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
    fn x_at(&self, t: f64) -> f64 {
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

    fn to_plan(self, p: Vec2) -> Vec2 {
        let d = [p[0] - self.origin[0], p[1] - self.origin[1]];
        [self.cos * d[0] + self.sin * d[1], -self.sin * d[0] + self.cos * d[1]]
    }

    fn to_plan_vec(self, v: Vec2) -> Vec2 {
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

/// Tuning of the obstacle-avoiding planner of section 7.2.2.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AvoidParams {
    /// UAV envelope radius r of Fig. 7.3, miles.
    pub uav_radius: f64,
    /// Extra clearance added to r + R in (7.2.5), miles (covers the gaps between samples).
    pub margin: f64,
    /// Sample times τ on [0, T − kT_s] at which (7.2.7) is imposed.
    pub samples: usize,
    /// Replanning period T_s of section 7.2.2, s.
    pub replan_period: f64,
    /// Most extensions of the mission time by T_s when the goal is occupied (Theorem 12).
    pub max_extensions: usize,
    /// Axes of y = f(x).
    pub frame: PlanFrame,
}

impl Default for AvoidParams {
    fn default() -> Self {
        AvoidParams {
            uav_radius: 0.25,
            margin: 0.1,
            samples: 80,
            replan_period: 10.0,
            max_extensions: 50,
            frame: PlanFrame::Chord,
        }
    }
}

/// What (7.2.7) left of the a4 line, and the pick.
#[derive(Debug, Clone, PartialEq)]
pub struct A4Choice {
    /// The chosen a4: the admissible value nearest to the preferred one.
    pub a4: f64,
    /// The forbidden open intervals of a4, one per run of consecutive violated samples of a
    /// disc, unsorted and possibly overlapping ([`A4Choice::merged`] merges them).
    pub forbidden: Vec<(f64, f64)>,
}

impl A4Choice {
    /// The forbidden intervals merged (touching ones too), increasing.
    pub fn merged(&self) -> Vec<(f64, f64)> {
        merge_intervals(self.forbidden.clone())
    }
}

/// The admissible a4 nearest to `preferred` among the forbidden intervals `iv`: `preferred`
/// itself unless it lies strictly inside the hull of the intervals that overlap or touch one
/// another around it (the merged interval of [`merge_intervals`] that holds it), else that
/// hull's nearer edge. The same pick as merging everything first, without the sort: the hull is
/// grown from the intervals that hold `preferred` until no interval touches it from outside.
pub fn nearest_admissible(iv: &[(f64, f64)], preferred: f64) -> f64 {
    let (mut lo, mut hi) = (preferred, preferred);
    let mut any = false;
    loop {
        let mut grew = false;
        for &(a, b) in iv {
            if a <= hi && b >= lo && (!any || a < lo || b > hi) {
                lo = lo.min(a);
                hi = hi.max(b);
                any = true;
                grew = true;
            }
        }
        if !grew {
            break;
        }
    }
    if any && lo < preferred && preferred < hi {
        // Nearest edge of the interval that holds the preferred value (edges are admissible).
        if preferred - lo <= hi - preferred {
            lo
        } else {
            hi
        }
    } else {
        preferred
    }
}

/// Why (7.2.7) has no solution for any a4.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Blocked {
    /// An obstacle covers the start (τ = 0, w = 0): nothing can be done.
    Start,
    /// An obstacle covers the goal at the final time (τ = T, w = 0): extend T (Theorem 12).
    Goal,
}

/// Solves (7.2.7) for every disc and sample time τ_j: `g2 a4² + g1 a4 + g0 ≥ 0` with
/// g2 = w², g1 = 2 w c, g0 = c² + Δx² − (r + R)², where `c = p3(x) − y_o − v_{o,y} τ` and
/// `Δx = x − x_o − v_{o,x} τ` (the printed `y_k`, `x_k` in g1, g0 are the obstacle's centre
/// y_o^k, x_o^k). Each violated sample forbids the open interval between the roots, i.e.
/// `|c + a4 w| < √((r+R)² − Δx²)`; the pick is the admissible a4 nearest to `preferred`.
/// `discs` are given at the plan's start time t0 (their centres then, constant velocity).
pub fn solve_a4(plan: &PolyPlan, discs: &[MovingDisc], p: &AvoidParams, preferred: f64) -> Result<A4Choice, Blocked> {
    let big_t = plan.tf - plan.t0;
    let n = p.samples.max(2);
    let mut forbidden: Vec<(f64, f64)> = Vec::new();
    // x(t) runs monotonically from x0 to xf (a plan whose ẋ changes sign is refused), so a disc
    // whose x stays farther than ρ from [x0, xf] over the leg gives no constraint at any sample:
    // skipped before sampling (the same intervals, far fewer evaluations among many discs).
    let (x_lo, x_hi) = (plan.x0.min(plan.xf), plan.x0.max(plan.xf));
    // The plan at the sample times (τ, x(τ), the a4-free y and the a4 weight w there), the same
    // for every disc: evaluated once, when the first disc needs them.
    let mut samples: Vec<(f64, f64, f64, f64)> = Vec::new();
    for d in discs {
        let rho = p.uav_radius + d.radius + p.margin;
        let c0 = plan.to_plan([d.x, d.y]);
        let vo = plan.to_plan_vec([d.vx, d.vy]);
        let (xa, xb) = (c0[0], c0[0] + vo[0] * big_t);
        if xa.max(xb) <= x_lo - rho || xa.min(xb) >= x_hi + rho {
            continue;
        }
        if samples.is_empty() {
            samples.extend((0..=n).map(|j| {
                let tau = big_t * j as f64 / n as f64;
                let x = plan.x_at(plan.t0 + tau);
                (tau, x, cubic(&plan.c, x - plan.x0).0, plan.w(x).0)
            }));
        }
        // A static disc (a polygon's edge) constrains only the samples with |x − x_o| < ρ: with x
        // monotone in τ, a contiguous run found by bisection (one sample of slack each side, for
        // rounding; the test below still decides each sample).
        let range = if vo == [0.0, 0.0] {
            let xo = c0[0];
            let (lo, hi) = if plan.xf >= plan.x0 {
                (samples.partition_point(|s| s.1 <= xo - rho), samples.partition_point(|s| s.1 < xo + rho))
            } else {
                (samples.partition_point(|s| s.1 >= xo + rho), samples.partition_point(|s| s.1 > xo - rho))
            };
            let start = lo.saturating_sub(1);
            start..(hi + 1).min(samples.len()).max(start)
        } else {
            0..samples.len()
        };
        // One disc's intervals at consecutive samples mostly overlap: kept as a running union
        // (the pick is the same), so that far fewer are kept.
        let mut run: Option<(f64, f64)> = None;
        for (j, &(tau, x, y_free, w)) in samples.iter().enumerate().take(range.end).skip(range.start) {
            let xo = c0[0] + vo[0] * tau;
            let yo = c0[1] + vo[1] * tau;
            let dx = x - xo;
            let s2 = rho * rho - dx * dx;
            if s2 <= 0.0 {
                continue;
            }
            let s = s2.sqrt();
            let c = y_free - yo;
            // w is 0 only at the end points (to rounding): then a4 has no effect (Theorem 12).
            if w <= 1e-12 * (plan.xf - plan.x0).powi(4) {
                if c.abs() < s {
                    return Err(if j == 0 { Blocked::Start } else { Blocked::Goal });
                }
                continue;
            }
            let iv = ((-s - c) / w, (s - c) / w);
            run = match run {
                Some(r) if iv.0 <= r.1 && iv.1 >= r.0 => Some((r.0.min(iv.0), r.1.max(iv.1))),
                Some(r) => {
                    forbidden.push(r);
                    Some(iv)
                }
                None => Some(iv),
            };
        }
        forbidden.extend(run);
    }
    Ok(A4Choice { a4: nearest_admissible(&forbidden, preferred), forbidden })
}

/// Plans one leg avoiding `discs` (centres at `t0`): the admissible a4 nearest to 0 from (7.2.7);
/// when the goal is occupied at `tf`, `tf` grows by T_s until it is free (Theorem 12).
pub fn plan_avoiding(
    start: &UavState,
    goal: &UavState,
    t0: f64,
    tf: f64,
    discs: &[MovingDisc],
    p: &AvoidParams,
) -> Result<PolyPlan, SimError> {
    let mut tf_k = tf;
    for _ in 0..=p.max_extensions {
        let plan = PolyPlan::new(start, goal, t0, tf_k, 0.0, p.frame)?;
        match solve_a4(&plan, discs, p, 0.0) {
            Ok(choice) => return Ok(plan.with_a4(choice.a4)),
            Err(Blocked::Start) => {
                return Err(SimError::NoSolution(format!(
                    "(7.2.7): an obstacle covers the start ({}, {}) at t = {t0}",
                    start.x, start.y
                )))
            }
            Err(Blocked::Goal) => tf_k += p.replan_period,
        }
    }
    Err(SimError::NoSolution(format!(
        "(7.2.7): the goal ({}, {}) stays occupied through t = {tf_k} ({} extensions by T_s, Theorem 12)",
        goal.x, goal.y, p.max_extensions
    )))
}

/// One RK4 step of the unicycle (7.1.1) under time-varying controls `u(t) = (v, ω)`.
pub fn unicycle_rk4(q: [f64; 3], t: f64, dt: f64, u: impl Fn(f64) -> (f64, f64)) -> [f64; 3] {
    // (7.1.1): ẋ = v cos θ, ẏ = v sin θ, θ̇ = ω.
    let f = |q: [f64; 3], t: f64| {
        let (v, w) = u(t);
        [v * q[2].cos(), v * q[2].sin(), w]
    };
    let k1 = f(q, t);
    let k2 = f([q[0] + 0.5 * dt * k1[0], q[1] + 0.5 * dt * k1[1], q[2] + 0.5 * dt * k1[2]], t + 0.5 * dt);
    let k3 = f([q[0] + 0.5 * dt * k2[0], q[1] + 0.5 * dt * k2[1], q[2] + 0.5 * dt * k2[2]], t + 0.5 * dt);
    let k4 = f([q[0] + dt * k3[0], q[1] + dt * k3[1], q[2] + dt * k3[2]], t + dt);
    let mut out = [0.0; 3];
    for i in 0..3 {
        out[i] = q[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    out
}

/// A flown leg: samples of (t, x, y, θ, v, ω) and how planning went.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LegRun {
    /// Sample times, s.
    pub t: Vec<f64>,
    /// `(x, y, θ, v, ω)` per sample.
    pub q: Vec<[f64; 5]>,
    /// a4 chosen at each replanning instant kT_s.
    pub a4: Vec<f64>,
    /// Final time actually used (≥ the requested one after Theorem-12 extensions).
    pub tf: f64,
}

/// Flies `start → goal` on [t0, tf] with (7.1.1) integrated by RK4 at `dt`, replanning every T_s
/// from the flown state with the discs' positions at that instant (section 7.2.2). The last plan
/// (made when less than T_s remains) is flown to the end. `discs` move from their t = 0 centres.
pub fn fly_leg(
    start: &UavState,
    goal: &UavState,
    t0: f64,
    tf: f64,
    dt: f64,
    discs: &[MovingDisc],
    p: &AvoidParams,
) -> Result<LegRun, SimError> {
    if !(dt > 0.0 && dt.is_finite()) {
        return Err(SimError::invalid("dt", "a step > 0 s", dt));
    }
    if p.replan_period.is_nan() || p.replan_period < dt {
        return Err(SimError::invalid("replan_period", "a period ≥ dt", p.replan_period));
    }
    let at = |t: f64| -> Vec<MovingDisc> {
        discs.iter().map(|d| MovingDisc { x: d.x + d.vx * t, y: d.y + d.vy * t, ..*d }).collect()
    };
    let mut plan = plan_avoiding(start, goal, t0, tf, &at(t0), p)?;
    let mut run = LegRun { a4: vec![plan.a4], ..Default::default() };
    let mut q = [start.x, start.y, start.theta];
    let mut t = t0;
    let mut next_replan = t0 + p.replan_period;
    let push = |run: &mut LegRun, t: f64, q: [f64; 3], plan: &PolyPlan| {
        let s = plan.sample(t);
        run.t.push(t);
        run.q.push([q[0], q[1], q[2], s.v, s.omega]);
    };
    push(&mut run, t, q, &plan);
    // Steps land on t0 + k·dt; the last one ends exactly at t_f (which a Theorem-12 extension by
    // T_s may have moved).
    let mut k = 0usize;
    while plan.tf - t > 1e-9 * (1.0 + t.abs()) {
        let t_next = (t0 + (k + 1) as f64 * dt).min(plan.tf);
        let h = t_next - t;
        q = unicycle_rk4(q, t, h, |s| plan.controls(s));
        t = t_next;
        k += 1;
        if t + 1e-9 >= next_replan && plan.tf - t >= p.replan_period - 1e-9 {
            let v = plan.sample(t).v;
            let here = UavState { x: q[0], y: q[1], theta: q[2], v };
            // The leg's frame stays the one of its first plan (x^k ≠ x^f while ẋ keeps its sign).
            plan = replan_in_frame(&plan, &here, goal, t, &at(t), p)?;
            run.a4.push(plan.a4);
            next_replan += p.replan_period;
        }
        push(&mut run, t, q, &plan);
    }
    run.tf = plan.tf;
    Ok(run)
}

/// Replans from `here` at `t` to `goal` in the axes of `prev` (fixed for the whole leg).
fn replan_in_frame(
    prev: &PolyPlan,
    here: &UavState,
    goal: &UavState,
    t: f64,
    discs: &[MovingDisc],
    p: &AvoidParams,
) -> Result<PolyPlan, SimError> {
    // Express the boundary data in the previous plan's axes, plan there in "world" mode, and
    // attach that frame to the result.
    let to = |s: &UavState| {
        let q = prev.to_plan(s.position());
        UavState { x: q[0], y: q[1], theta: s.theta - prev.angle, v: s.v }
    };
    let local: Vec<MovingDisc> = discs
        .iter()
        .map(|d| {
            let c = prev.to_plan([d.x, d.y]);
            let v = prev.to_plan_vec([d.vx, d.vy]);
            MovingDisc { x: c[0], y: c[1], vx: v[0], vy: v[1], radius: d.radius }
        })
        .collect();
    let pw = AvoidParams { frame: PlanFrame::World, ..*p };
    let mut plan = plan_avoiding(&to(here), &to(goal), t, prev.tf, &local, &pw)?;
    plan.origin = prev.origin;
    plan.cos = prev.cos;
    plan.sin = prev.sin;
    plan.angle = prev.angle;
    Ok(plan)
}

/// A point of the plan's path in its own frame, with the time derivatives of (x, y).
#[derive(Debug, Clone, Copy)]
struct PathPoint {
    x: f64,
    y: f64,
    xd: f64,
    yd: f64,
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// The pick without sorting is the pick from the merged intervals, touching ones included.
    #[test]
    fn nearest_admissible_is_the_pick_of_the_merged_intervals() {
        let pick_merged = |iv: &[(f64, f64)], preferred: f64| {
            for m in merge_intervals(iv.to_vec()) {
                if preferred > m.0 && preferred < m.1 {
                    return if preferred - m.0 <= m.1 - preferred { m.0 } else { m.1 };
                }
            }
            preferred
        };
        let mut rng = crate::sim::math::rng::Rng::new(3);
        let mut moved = 0;
        for _ in 0..5000 {
            let n = rng.below(12);
            // Endpoints on a coarse grid, so that intervals often touch and share edges.
            let mut iv = Vec::new();
            for _ in 0..n {
                let a = (rng.uniform(-10.0, 10.0) * 2.0).round() / 2.0;
                iv.push((a, a + 0.5 * (1 + rng.below(6)) as f64));
            }
            let preferred = if rng.below(2) == 0 { (rng.uniform(-10.0, 10.0) * 2.0).round() / 2.0 } else { 0.0 };
            let want = pick_merged(&iv, preferred);
            assert_eq!(nearest_admissible(&iv, preferred), want, "{iv:?} from {preferred}");
            moved += usize::from(want != preferred);
        }
        assert!(moved > 500, "{moved}");
    }

    fn st(x: f64, y: f64, theta: f64, v: f64) -> UavState {
        UavState { x, y, theta, v }
    }

    /// Static discs are checked only on the samples near them (bisection): the pick and the merged
    /// forbidden intervals are those of checking every sample (the same formula, in full here).
    #[test]
    fn static_discs_near_the_path_give_the_intervals_of_every_sample() {
        let p = AvoidParams::default();
        let mut rng = crate::sim::math::rng::Rng::new(21);
        let (mut constrained, mut planned) = (0, 0);
        for case in 0..300 {
            // Half the legs run towards −x (x decreasing along the plan).
            let (sign, back) = if case % 2 == 0 { (1.0, 0.0) } else { (-1.0, PI) };
            let s = st(rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0), back + rng.uniform(-0.6, 0.6), 0.05);
            let g = st(
                s.x + sign * rng.uniform(8.0, 20.0),
                s.y + rng.uniform(-6.0, 6.0),
                back + rng.uniform(-0.6, 0.6),
                0.05,
            );
            let Ok(plan) = PolyPlan::new(&s, &g, 0.0, 300.0, 0.0, PlanFrame::World) else { continue };
            let discs: Vec<MovingDisc> = (0..8)
                .map(|_| MovingDisc {
                    x: rng.uniform(s.x.min(g.x) - 2.0, s.x.max(g.x) + 2.0),
                    y: rng.uniform(s.y.min(g.y) - 2.0, s.y.max(g.y) + 2.0),
                    vx: 0.0,
                    vy: 0.0,
                    radius: rng.uniform(0.2, 1.0),
                })
                .collect();
            planned += 1;
            let Ok(choice) = solve_a4(&plan, &discs, &p, 0.0) else { continue };
            let (n, big_t) = (p.samples.max(2), plan.tf - plan.t0);
            let mut every = Vec::new();
            for d in &discs {
                let rho = p.uav_radius + d.radius + p.margin;
                let c0 = plan.to_plan([d.x, d.y]);
                for j in 0..=n {
                    let x = plan.x_at(plan.t0 + big_t * j as f64 / n as f64);
                    let (dx, c, w) = (x - c0[0], cubic(&plan.c, x - plan.x0).0 - c0[1], plan.w(x).0);
                    let s2 = rho * rho - dx * dx;
                    if s2 > 0.0 && w > 1e-12 * (plan.xf - plan.x0).powi(4) {
                        every.push(((-s2.sqrt() - c) / w, (s2.sqrt() - c) / w));
                    }
                }
            }
            assert_eq!(choice.merged(), merge_intervals(every.clone()), "case {case}");
            assert_eq!(choice.a4, nearest_admissible(&every, 0.0), "case {case}");
            constrained += usize::from(!every.is_empty());
        }
        assert!(constrained > 100, "{constrained} of {planned}");
    }

    #[test]
    fn closed_form_equals_printed_b1_solve() {
        // (7.2.6): [a0..a3] = B1⁻¹ (Y1 − A1 a4), in world axes with small coordinates.
        let (s, g) = (st(1.0, 2.0, 0.3, 1.0), st(4.0, 3.0, -0.2, 1.5));
        let a4 = 0.37;
        let plan = PolyPlan::new(&s, &g, 0.0, 5.0, a4, PlanFrame::World).unwrap();
        let (x0, xf) = (s.x, g.x);
        let b1 = nalgebra::Matrix4::new(
            1.0,
            x0,
            x0 * x0,
            x0.powi(3),
            0.0,
            1.0,
            2.0 * x0,
            3.0 * x0 * x0,
            1.0,
            xf,
            xf * xf,
            xf.powi(3),
            0.0,
            1.0,
            2.0 * xf,
            3.0 * xf * xf,
        );
        let y1 = nalgebra::Vector4::new(s.y, s.theta.tan(), g.y, g.theta.tan());
        let a1 = nalgebra::Vector4::new(x0.powi(4), 4.0 * x0.powi(3), xf.powi(4), 4.0 * xf.powi(3));
        let a = b1.lu().solve(&(y1 - a1 * a4)).unwrap();
        let w = plan.world_coefficients();
        for i in 0..4 {
            assert!((w[i] - a[i]).abs() < 1e-10, "a{i}: {} vs {}", w[i], a[i]);
        }
        assert!((w[4] - a4).abs() < 1e-15);
        // And the path itself through the boundary data.
        let p0 = plan.sample(0.0);
        let pf = plan.sample(5.0);
        assert!((p0.p[0] - 1.0).abs() < 1e-12 && (p0.p[1] - 2.0).abs() < 1e-12);
        assert!((pf.p[0] - 4.0).abs() < 1e-12 && (pf.p[1] - 3.0).abs() < 1e-12);
        assert!((p0.theta - 0.3).abs() < 1e-12 && (pf.theta + 0.2).abs() < 1e-12);
        assert!((p0.v - 1.0).abs() < 1e-12 && (pf.v - 1.5).abs() < 1e-12);
    }

    #[test]
    fn controls_7_2_3_steer_the_unicycle_along_the_plan() {
        // Backward branch: heading near π, x decreasing (θ + π of Theorem 11).
        for (s, g) in [
            (st(0.0, 0.0, 0.2, 0.05), st(20.0, 5.0, -0.4, 0.06)),
            (st(10.0, 0.0, PI - 0.3, 0.05), st(-5.0, 4.0, PI + 0.2, 0.05)),
        ] {
            for frame in [PlanFrame::World, PlanFrame::Chord] {
                let plan = PolyPlan::new(&s, &g, 3.0, 403.0, 1e-5, frame).unwrap();
                let mut q = [s.x, s.y, s.theta];
                let dt = 0.5;
                let mut t = 3.0;
                while t < 403.0 - 1e-9 {
                    q = unicycle_rk4(q, t, dt, |u| {
                        let p = plan.sample(u);
                        (p.v, p.omega)
                    });
                    t += dt;
                    let want = plan.sample(t);
                    assert!((q[0] - want.p[0]).abs() < 1e-6 && (q[1] - want.p[1]).abs() < 1e-6, "{frame:?} t={t}");
                    assert!(wrap_angle(q[2] - want.theta).abs() < 1e-8);
                }
                assert!((q[0] - g.x).abs() < 1e-6 && (q[1] - g.y).abs() < 1e-6);
                assert!(wrap_angle(q[2] - g.theta).abs() < 1e-8);
            }
        }
    }

    #[test]
    fn singular_inputs_are_errors() {
        let s = st(5.0, 0.0, 0.0, 1.0);
        let g = st(5.0, 10.0, 0.0, 1.0);
        assert!(matches!(PolyPlan::new(&s, &g, 0.0, 10.0, 0.0, PlanFrame::World), Err(SimError::Singular { .. })));
        // The chord frame handles x_f = x_0, but headings must not be perpendicular to the chord.
        assert!(matches!(PolyPlan::new(&s, &g, 0.0, 10.0, 0.0, PlanFrame::Chord), Err(SimError::Singular { .. })));
        let g2 = st(5.0, 10.0, PI / 2.0, 1.0);
        let s2 = st(5.0, 0.0, PI / 2.0 - 0.2, 1.0);
        assert!(PolyPlan::new(&s2, &g2, 0.0, 10.0, 0.0, PlanFrame::Chord).is_ok());
        assert!(matches!(PolyPlan::new(&s, &s, 0.0, 10.0, 0.0, PlanFrame::Chord), Err(SimError::Singular { .. })));
        assert!(matches!(
            PolyPlan::new(&s2, &g2, 3.0, 3.0, 0.0, PlanFrame::Chord),
            Err(SimError::InvalidParameter { name, .. }) if name == "tf"
        ));
        let slow = st(5.0, 0.0, 1.3, 0.0);
        assert!(matches!(
            PolyPlan::new(&slow, &g2, 0.0, 10.0, 0.0, PlanFrame::Chord),
            Err(SimError::InvalidParameter { name, .. }) if name == "start.v"
        ));
        // Heading pointing away from the goal: ẋ changes sign.
        let away = st(0.0, 0.0, PI, 1.0);
        let goal = st(10.0, 0.0, 0.0, 1.0);
        assert!(matches!(
            PolyPlan::new(&away, &goal, 0.0, 10.0, 0.0, PlanFrame::World),
            Err(SimError::Singular { .. })
        ));
        let nan = st(f64::NAN, 0.0, 0.0, 1.0);
        assert!(PolyPlan::new(&nan, &goal, 0.0, 10.0, 0.0, PlanFrame::World).is_err());
    }

    fn min_clearance(run: &LegRun, discs: &[MovingDisc]) -> f64 {
        let mut m = f64::INFINITY;
        for (t, q) in run.t.iter().zip(&run.q) {
            for d in discs {
                let c = d.at(*t);
                m = m.min(crate::sim::uav::norm([q[0] - c[0], q[1] - c[1]]) - d.radius);
            }
        }
        m
    }

    #[test]
    fn moving_disc_is_avoided_by_replanning() {
        // A disc crossing the straight line at its midpoint when the UAV gets there.
        let s = st(0.0, 0.0, 0.0, 0.05);
        let g = st(20.0, 0.0, 0.0, 0.05);
        let disc = [MovingDisc { x: 10.0, y: -10.0, vx: 0.0, vy: 0.05, radius: 2.0 }];
        let p = AvoidParams::default();
        let run = fly_leg(&s, &g, 0.0, 400.0, 1.0, &disc, &p).unwrap();
        let clear = min_clearance(&run, &disc);
        assert!(clear > p.uav_radius, "clearance {clear}");
        let last = run.q.last().unwrap();
        assert!((last[0] - 20.0).abs() < 1e-3 && last[1].abs() < 1e-3, "{last:?}");
        assert!(run.a4.iter().any(|a| *a != 0.0));
        // Without the condition (a4 = 0) the same leg collides: the test can fail.
        let plan = PolyPlan::new(&s, &g, 0.0, 400.0, 0.0, PlanFrame::Chord).unwrap();
        let straight = LegRun {
            t: (0..=400).map(|k| k as f64).collect(),
            q: (0..=400)
                .map(|k| {
                    let p = plan.sample(k as f64);
                    [p.p[0], p.p[1], p.theta, p.v, p.omega]
                })
                .collect(),
            ..Default::default()
        };
        assert!(min_clearance(&straight, &disc) < 0.0);
    }

    #[test]
    fn occupied_goal_extends_the_mission_time() {
        let s = st(0.0, 0.0, 0.0, 0.05);
        let g = st(20.0, 0.0, 0.0, 0.05);
        // Sits on the goal until t ≈ 420 s, then moves away.
        let disc = [MovingDisc { x: 20.0, y: 0.0 - 0.01 * 380.0, vx: 0.0, vy: 0.01, radius: 1.0 }];
        let p = AvoidParams::default();
        let plan = plan_avoiding(&s, &g, 0.0, 400.0, &disc, &p).unwrap();
        assert!(plan.tf > 400.0, "tf {}", plan.tf);
        let c = disc[0].at(plan.tf);
        assert!((20.0 - c[0]).hypot(0.0 - c[1]) >= p.uav_radius + 1.0 + p.margin);
        // A static disc on the goal: no extension helps.
        let parked = [MovingDisc { x: 20.0, y: 0.0, vx: 0.0, vy: 0.0, radius: 1.0 }];
        assert!(matches!(plan_avoiding(&s, &g, 0.0, 400.0, &parked, &p), Err(SimError::NoSolution(_))));
    }
}
