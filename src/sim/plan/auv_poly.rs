//! Section 6.2: real-time optimal collision-free polynomial trajectories for an AUV among seabed
//! hills.
//!
//! # The family (6.2.2)–(6.2.3)
//!
//! `x(t)` is the cubic fixed by `x, ẋ` at both ends; `y(x) = f2(x) + b4 f1(x)` and
//! `z(t) = f4(t) + c4 f3(t)`, where `f2`, `f4` are the cubic (Hermite) interpolants of the boundary
//! data `Y2 = (y0, tan ψ0, yf, tan ψf)` and `Y3 = (z0, ż0, zf, żf)`, and
//! `f1 = x⁴ − [1 x x² x³] B2⁻¹ A2 = (x − x0)²(x − xf)²`, `f3 = t⁴ − [1 t t² t³] B3⁻¹ A3 = (t − t0)²(t − tf)²`
//! (a monic quartic whose value and slope vanish at both ends). So no matrix is inverted; B1..B3
//! are nonsingular exactly when `x0 ≠ xf`, `t0 ≠ tf`. All coefficients are in absolute `t` and
//! `x`, as the text writes them (b4 multiplies `x⁴`, c4 multiplies `t⁴`).
//!
//! # Pitch sign
//!
//! (6.1.1) says `ż = −v sin θ`, but the planner's `Y3 = (z0, v0 sin θ0, zf, vf sin θf)`, (6.2.8)
//! `θ = arctan(ż/√(ẋ² + ẏ²))` and the controls (6.2.5) all use `ż = +v sin θ`. Only the latter
//! reproduces Table 6.1 (b4* = 3.21702e−6, c4* = −1.06164e−4), so [`PitchSign::NoseDown`]
//! (`ż = +v sin θ`, θ > 0 dives) is the default; [`PitchSign::NoseUp`] is (6.1.1) as printed. The
//! same sign is used by the kinematics ([`crate::sim::model::auv_kinematics::kinematics`]), the
//! boundary data, [`Plan::pose`] and [`Plan::controls`], so the reference controls drive the
//! kinematics along the plan under either sign. (6.1.2) is used as printed under both.
//!
//! # The performance index (6.2.12)–(6.2.14)
//!
//! The p-integrals run over `x` as (6.2.12) says. For `y` they are polynomial integrals in `x`;
//! for `z`, a polynomial in `t`, they are taken as `∫ g(t) ẋ(t) dt` over `[t0, tf]` (the change of
//! variables `dx = ẋ dt`, valid because `x(t)` is increasing, which is checked). Both are exact
//! (power rule, [`Poly::integral`]); `x_l = x(t)` on the initial straight line.
//!
//! # Collision criterion (6.2.9)
//!
//! Substituting the family into (6.1.3), `s > 0` reads
//! `f3 c4 < f1²/n² b4² + 2 f1 (f2 − yp)/n² b4 + (f2 − yp)²/n² + (x − xp)²/m² + zp − f4`.
//! The text prints `− (x − xp)²/m²`, which contradicts `s > 0` outside (it would let a path pass
//! through the hill's flanks); we use `+` (a path never enters a hill), and the printed sign is
//! available as [`AuvPlanParams::printed_sign`] for comparison only (its hills are then checked
//! at the samples only, as printed, not certified).
//!
//! # Certification (every returned plan)
//!
//! Candidates are first rejected cheaply at [`AuvPlanParams::samples`] uniform times (a sampled
//! violation is a real one). A candidate that passes is accepted only after a proof over the whole
//! of `[t0, tf]`: for each hill `s(t) > margin` wherever `x(t)` lies over the seabed ellipse's
//! x-range (section 6.2.2; outside it `s > d − z ≥ 0`), for each sphere `|p − c| > r + margin`.
//! The proof splits `[t0, tf]` into segments; on a segment of half-width `r` around `tc`,
//! `s(t) ≥ s(tc) − |ṡ(tc)| r − M2 r²/2` (Taylor with the Lagrange remainder), with `M2 ≥ |s̈|`
//! built from closed-form bounds of `|ẋ|, |ẍ|, |f1'|, |f1''|, |f2'|, |f2''|, |ḟ3|, |f̈3|, |ḟ4|, |f̈4|`
//! over the family (f1 = (u² − h²)²: `|f1'| ≤ 8h³/(3√3)`, `|f1''| ≤ 8h²`; the cubics at their
//! ends and vertices) and `|X| ≤ |X(tc)| + r max|Ẋ|` on the segment. Segments that fail are halved
//! (at most 36 times); a centre inside the margin refutes the candidate, and so does a segment
//! that cannot be decided. The depth `0 ≤ z ≤ d` is checked exactly: `z` is a quartic, its
//! extremes lie at the ends (the boundary depths) or at the roots of ż (a cubic, bracketed between
//! the roots of z̈ and solved by Newton's method kept inside the bracket). The proofs are exact up
//! to floating-point rounding of the values (the bounds carry a 1e-9 relative safety factor). Moving obstacles are taken at each time.
//!
//! # Speed
//!
//! Contours below a lower bound of `J − J*` over the points that satisfy every sampled row are
//! skipped: in `B = √p1 (b4 − b4*)`, `C = √p3 (c4 − c4*)` the contours are circles `B² + C² = iδ`
//! and each row is `C < a2 (B − B0)² + C0`; the bound is a grid bound of the lower envelope of the
//! rows, refined where it is weakest until no contour level is left between it and the true
//! minimum's estimate (`envelope_lower_bound`). On the contours that are searched, only the angles
//! whose `B` falls where the envelope's bound is below the contour's level are tried
//! (`Envelope::candidate_angles`). Skipping changes no result: the skipped contours and angles
//! hold no point that passes the rows (with the same 1e-6 relative allowance for rounding in the
//! bound). A candidate that fails the certification leaves the deepest point of its violation as
//! a hint: the next candidates are first evaluated at the last four such points, and refuted at
//! once when inside the margin there (`certify_world_hinted`, `refutation`), which the full
//! certification would not clear either. The planner certifies from 4 initial segments
//! (collision reports use 16). A test checks that this search returns the plans of the plain one
//! (every angle of every contour, no hints) bit for bit on 300 random layouts.
//!
//! # Depth strip (6.2.10) and contour expansion (6.2.15)–(6.2.16)
//!
//! `0 ≤ f4 + c4 f3 ≤ d` with `f3 > 0` inside the interval gives `c4 ∈ [max(−f4/f3), min((d − f4)/f3)]`
//! over the samples; a boundary point outside `[0, d]`, or on the surface/seabed heading out, makes
//! it empty (an error). The search tries the optimum of (6.2.13), then the contours
//! `iδ = p1 (b4 − b4*)² + p3 (c4 − c4*)²`, `i = 1, 2, …`, at `α = 2πj/angle_steps`, and returns
//! the first point that is collision-free and inside the strip: [`PlanKind::Optimal`] when it is
//! the optimum, [`PlanKind::Suboptimal`] when it is the first collision-free point found,
//! [`PlanKind::DepthAdjusted`] when an earlier collision-free point lay outside the strip (Step 3
//! of section 6.2.4). After [`AuvPlanParams::doubling_rings`] contours the step doubles, so that
//! far detours are reached in few contours.
//!
//! # Theorem 10
//!
//! Its proof overlooks that near a boundary point the path's first-order motion is fixed by the
//! boundary data: a boundary point just outside a hill (s ≈ 0 there) whose velocity points into it
//! admits no collision-free `(b4, c4)` at all. With some room (`s > margin` by a few metres at both
//! ends, the property test uses 2 m) a plan is always found.

use std::fmt;

use serde::{Deserialize, Serialize};

use crate::sim::math::interval::merge_intervals;
use crate::sim::math::poly::{cubic_roots_in, cubic_with_slope, max_abs_quadratic, Poly};
use crate::sim::model::auv_kinematics::{AuvControls, AuvPose, PitchSign, PITCH_GUARD};
use crate::sim::params::{check_ranges, choose, ParamMeta, ParamVisitor, Tunable};
use crate::sim::world::{Hill, ObstacleId, Sphere, World};
use crate::sim::SimError;

/// A boundary condition of section 6.1.2: the pose and speed at time `t`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Boundary {
    /// Time, s.
    pub t: f64,
    /// Pose (the roll is used only at the start, by (6.2.6)).
    pub pose: AuvPose,
    /// Speed v, m/s (> 0).
    pub speed: f64,
}

impl Default for Boundary {
    fn default() -> Self {
        Boundary { t: 0.0, pose: AuvPose::default(), speed: 1.0 }
    }
}

impl Boundary {
    /// The start of Table 6.1: t = 0, (10, 10, 10), (π/6, π/6, π/4), 5 m/s.
    pub fn table_6_1_start() -> Self {
        use std::f64::consts::PI;
        Boundary {
            t: 0.0,
            pose: AuvPose { x: 10.0, y: 10.0, z: 10.0, phi: PI / 6.0, theta: PI / 6.0, psi: PI / 4.0 },
            speed: 5.0,
        }
    }

    /// The goal of Table 6.1: t = 40, (90, 90, 90), (0, −π/6, π/3), 4 m/s.
    pub fn table_6_1_goal() -> Self {
        use std::f64::consts::PI;
        Boundary {
            t: 40.0,
            pose: AuvPose { x: 90.0, y: 90.0, z: 90.0, phi: 0.0, theta: -PI / 6.0, psi: PI / 3.0 },
            speed: 4.0,
        }
    }
}

/// The cubic with value/derivative `(p0, d0)` at `a` and `(p1, d1)` at `b`, in the absolute variable:
/// `[1 v v² v³] B⁻¹ (p0, d0, p1, d1)` of (6.2.3), built from the Hermite basis.
fn hermite(a: f64, b: f64, p0: f64, d0: f64, p1: f64, d1: f64) -> Poly {
    let l = b - a;
    let u = Poly::from_slice(&[
        p0,
        l * d0,
        -3.0 * p0 - 2.0 * l * d0 + 3.0 * p1 - l * d1,
        2.0 * p0 + l * d0 - 2.0 * p1 + l * d1,
    ]);
    u.compose_affine(1.0 / l, -a / l)
}

/// `(v − a)²(v − b)²`: `v⁴ − [1 v v² v³] B⁻¹ A` of (6.2.3) (`f1` over x, `f3` over t).
fn double_roots(a: f64, b: f64) -> Poly {
    let p = &Poly::linear(-a, 1.0) * &Poly::linear(-b, 1.0);
    &p * &p
}

/// The coefficients of the performance index (6.2.14): `J = p1 b4² + p2 b4 + p3 c4² + p4 c4 + p5`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PiCoefficients {
    /// `∫ f1² dx`.
    pub p1: f64,
    /// `2 ∫ f1 (f2 − yk − Ky (x − xk)) dx`.
    pub p2: f64,
    /// `∫ f3² dx`.
    pub p3: f64,
    /// `2 ∫ f3 (f4 − zk − Kz (x − xk)) dx`.
    pub p4: f64,
    /// `∫ (f2 − Ky (x − xk) − yk)² dx + ∫ (f4 − Kz (x − xk) − zk)² dx`.
    pub p5: f64,
}

impl PiCoefficients {
    /// The optimum `(b4*, c4*) = (−p2/(2p1), −p4/(2p3))` of (6.2.13).
    pub fn optimum(&self) -> (f64, f64) {
        (-self.p2 / (2.0 * self.p1), -self.p4 / (2.0 * self.p3))
    }

    /// `J(b4, c4)` of (6.2.14), m³.
    pub fn value(&self, b4: f64, c4: f64) -> f64 {
        self.p1 * b4 * b4 + self.p2 * b4 + self.p3 * c4 * c4 + self.p4 * c4 + self.p5
    }

    /// The optimal value `J* = p5 − p2²/(4p1) − p4²/(4p3)` (Theorem 9).
    pub fn min_value(&self) -> f64 {
        self.p5 - self.p2 * self.p2 / (4.0 * self.p1) - self.p4 * self.p4 / (4.0 * self.p3)
    }

    /// The point of contour `iδ` at angle `α`, (6.2.16).
    pub fn contour_point(&self, i_delta: f64, alpha: f64) -> (f64, f64) {
        let (b, c) = self.optimum();
        (b + (i_delta / self.p1).sqrt() * alpha.cos(), c + (i_delta / self.p3).sqrt() * alpha.sin())
    }
}

/// The two-parameter family (6.2.2)–(6.2.3) between two boundary conditions.
#[derive(Debug, Clone, PartialEq)]
pub struct Family {
    /// The start.
    pub start: Boundary,
    /// The goal.
    pub goal: Boundary,
    /// The pitch sign of the boundary data.
    pub pitch: PitchSign,
    /// `x(t) = [1 t t² t³] B1⁻¹ Y1`.
    pub x_of_t: Poly,
    /// `f1(x) = (x − x0)²(x − xf)²`.
    pub f1: Poly,
    /// `f2(x) = [1 x x² x³] B2⁻¹ Y2`.
    pub f2: Poly,
    /// `f3(t) = (t − t0)²(t − tf)²`.
    pub f3: Poly,
    /// `f4(t) = [1 t t² t³] B3⁻¹ Y3`.
    pub f4: Poly,
}

fn check_finite(name: &str, b: &Boundary) -> Result<(), SimError> {
    let p = &b.pose;
    for (field, v) in [
        ("t", b.t),
        ("speed", b.speed),
        ("x", p.x),
        ("y", p.y),
        ("z", p.z),
        ("phi", p.phi),
        ("theta", p.theta),
        ("psi", p.psi),
    ] {
        if !v.is_finite() {
            return Err(SimError::invalid(&format!("{name}.{field}"), "a finite number", v));
        }
    }
    if b.speed <= 0.0 {
        return Err(SimError::invalid(&format!("{name}.speed"), "a speed > 0", b.speed));
    }
    let half = std::f64::consts::FRAC_PI_2;
    if p.psi.abs() >= half {
        return Err(SimError::invalid(&format!("{name}.psi"), "a yaw in (−π/2, π/2) (Assumption 3)", p.psi));
    }
    if p.theta.abs() >= half - PITCH_GUARD {
        return Err(SimError::invalid(&format!("{name}.theta"), "a pitch in (−π/2, π/2) (Assumption 3)", p.theta));
    }
    Ok(())
}

impl Family {
    /// The family between `start` and `goal`, (6.2.3). Errors for `tf ≤ t0`, `xf ≤ x0`,
    /// `|ψ| ≥ π/2`, `|θ| ≥ π/2` (Assumption 3), speeds ≤ 0, and when `ẋ(t)` is not positive on
    /// `[t0, tf]` (then `y(x)` is no path and `|ψ|` would reach π/2).
    pub fn new(start: &Boundary, goal: &Boundary, pitch: PitchSign) -> Result<Family, SimError> {
        check_finite("start", start)?;
        check_finite("goal", goal)?;
        let (t0, tf) = (start.t, goal.t);
        if tf <= t0 {
            return Err(SimError::invalid("goal.t", &format!("a time > start.t = {t0}"), tf));
        }
        let (a, b) = (start.pose, goal.pose);
        if b.x <= a.x {
            return Err(SimError::invalid("goal.x", &format!("x_f > x_0 = {} (Assumption 3)", a.x), b.x));
        }
        let s = pitch.sigma();
        let xd0 = start.speed * a.theta.cos() * a.psi.cos();
        let xdf = goal.speed * b.theta.cos() * b.psi.cos();
        let x_of_t = hermite(t0, tf, a.x, xd0, b.x, xdf);
        // ẋ is a quadratic: its minimum on [t0, tf] is at an end or at its vertex.
        let dx = x_of_t.derivative();
        let c = dx.coeffs();
        let mut min_dx = xd0.min(xdf);
        if c.len() == 3 && c[2] > 0.0 {
            let tv = -c[1] / (2.0 * c[2]);
            if tv > t0 && tv < tf {
                min_dx = min_dx.min(dx.eval(tv));
            }
        }
        if min_dx.is_nan() || min_dx <= 0.0 {
            return Err(SimError::NoSolution(format!(
                "x(t) of (6.2.2) is not increasing on [{t0}, {tf}] (min ẋ = {min_dx:.4} m/s): \
                 the boundary speeds do not fit x_f − x_0 = {} m in {} s",
                b.x - a.x,
                tf - t0
            )));
        }
        let f2 = hermite(a.x, b.x, a.y, a.psi.tan(), b.y, b.psi.tan());
        let f4 = hermite(t0, tf, a.z, s * start.speed * a.theta.sin(), b.z, s * goal.speed * b.theta.sin());
        Ok(Family {
            start: *start,
            goal: *goal,
            pitch,
            x_of_t,
            f1: double_roots(a.x, b.x),
            f2,
            f3: double_roots(t0, tf),
            f4,
        })
    }

    /// `y(x) = f2(x) + b4 f1(x)`, (6.2.2).
    pub fn y_of_x(&self, b4: f64) -> Poly {
        &self.f2 + &self.f1.scale(b4)
    }

    /// `z(t) = f4(t) + c4 f3(t)`, (6.2.2).
    pub fn z_of_t(&self, c4: f64) -> Poly {
        &self.f4 + &self.f3.scale(c4)
    }

    /// The p-coefficients of Theorem 9, exact, integrated over `x` as (6.2.12) says.
    pub fn pi_coefficients(&self) -> PiCoefficients {
        let (a, b) = (self.start.pose, self.goal.pose);
        let (x0, xf, t0, tf) = (a.x, b.x, self.start.t, self.goal.t);
        let ky = (b.y - a.y) / (xf - x0);
        let kz = (b.z - a.z) / (xf - x0);
        // The initial straight line, y_l(x) and z_l(t) = Kz (x(t) − xk) + zk.
        let yl = Poly::linear(a.y - ky * x0, ky);
        let zl = &self.x_of_t.scale(kz) + &Poly::constant(a.z - kz * x0);
        let xd = self.x_of_t.derivative();
        let over_x = |p: &Poly| p.integral(x0, xf);
        let over_x_via_t = |p: &Poly| (p * &xd).integral(t0, tf);
        let ry = &self.f2 - &yl;
        let rz = &self.f4 - &zl;
        PiCoefficients {
            p1: over_x(&(&self.f1 * &self.f1)),
            p2: 2.0 * over_x(&(&self.f1 * &ry)),
            p3: over_x_via_t(&(&self.f3 * &self.f3)),
            p4: 2.0 * over_x_via_t(&(&self.f3 * &rz)),
            p5: over_x(&(&ry * &ry)) + over_x_via_t(&(&rz * &rz)),
        }
    }
}

/// The depth strip `c4 ∈ [lo, hi]` of (6.2.10).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DepthStrip {
    /// Smallest c4 that keeps `z ≥ 0`.
    pub lo: f64,
    /// Largest c4 that keeps `z ≤ d`.
    pub hi: f64,
}

impl DepthStrip {
    /// True when `lo ≤ c4 ≤ hi`.
    pub fn contains(&self, c4: f64) -> bool {
        c4 >= self.lo && c4 <= self.hi
    }
}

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
}

impl PlanKind {
    /// `"optimal" | "suboptimal" | "depth_adjusted"`.
    pub fn as_str(self) -> &'static str {
        match self {
            PlanKind::Optimal => "optimal",
            PlanKind::Suboptimal => "suboptimal",
            PlanKind::DepthAdjusted => "depth_adjusted",
        }
    }
}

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

impl AuvPlanParams {
    /// Checks every field against the ranges of [`Tunable::visit`]; the first violation as an error.
    pub fn validate(&self) -> Result<(), SimError> {
        let mut copy = *self;
        match check_ranges(&mut copy).into_iter().next() {
            Some((name, expected, got)) => Err(SimError::invalid(&name, &expected, got)),
            None => Ok(()),
        }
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
            ParamMeta::new("samples", "", 8.0, 1e6, "sample times checking (6.2.9), (6.2.10)"),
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

/// Safety factor on every derivative bound of the certification (covers floating-point rounding
/// in the bounds, which is many orders of magnitude smaller).
const BOUND_SAFETY: f64 = 1.0 + 1e-9;

/// Deepest bisection of the certification before a segment counts as not certified.
const MAX_BISECTIONS: u32 = 36;

/// Initial segments of the certification over `[t0, tf]` when it reports where a plan collides
/// ([`Plan::collision`]): the first centre found inside an obstacle is reported, and finer
/// segments find one nearer where the path enters it.
const REPORT_SEGMENTS: usize = 16;

/// Initial segments of the planner's certification of its candidates: fewer evaluations for a
/// path that is clear (the segments are halved where needed either way).
const SEARCH_SEGMENTS: usize = 4;

/// The first four coefficients of `p` (zero-padded).
fn coeffs4(p: &Poly) -> [f64; 4] {
    let mut c = [0.0; 4];
    for (k, v) in p.coeffs().iter().take(4).enumerate() {
        c[k] = *v;
    }
    c
}

/// Fixed-size copies of the family's polynomials and bounds of their derivatives, for the inner
/// loops of [`plan`] and the certification (no allocation).
#[derive(Debug, Clone, Copy)]
struct Fast {
    t0: f64,
    tf: f64,
    x0: f64,
    xf: f64,
    /// `x(t)`, absolute t.
    x: [f64; 4],
    /// `f2(x)`, absolute x.
    f2: [f64; 4],
    /// `f4(t)`, absolute t.
    f4: [f64; 4],
    /// Bounds over `[t0, tf]` (t) and `[x0, xf]` (x): `|ẋ|, |ẍ|`, `|f1|, |f1'|, |f1''|`,
    /// `|f2'|, |f2''|`, `|f3'|, |f3''|`, `|f4'|, |f4''|`.
    xd_max: f64,
    xdd_max: f64,
    f1d_max: f64,
    f1dd_max: f64,
    f2d_max: f64,
    f2dd_max: f64,
    f3d_max: f64,
    f3dd_max: f64,
    f4d_max: f64,
    f4dd_max: f64,
}

/// The family's functions at one time: `ẋ`, `f1, f1', f2, f2'` (d/dx) at `x(t)`, `f3, ḟ3, f4, ḟ4`
/// (the certification evaluates `x` itself first).
#[derive(Debug, Clone, Copy)]
struct At {
    xd: f64,
    f1: f64,
    f1d: f64,
    f2: f64,
    f2d: f64,
    f3: f64,
    f3d: f64,
    f4: f64,
    f4d: f64,
}

impl Fast {
    fn new(fam: &Family) -> Fast {
        let (t0, tf, x0, xf) = (fam.start.t, fam.goal.t, fam.start.pose.x, fam.goal.pose.x);
        let (x, f2, f4) = (coeffs4(&fam.x_of_t), coeffs4(&fam.f2), coeffs4(&fam.f4));
        let d1 = |c: [f64; 4]| [c[1], 2.0 * c[2], 3.0 * c[3]];
        let d2 = |c: [f64; 4]| [2.0 * c[2], 6.0 * c[3], 0.0];
        // f1 = (u² − h²)² with u = x − (x0 + xf)/2, h = (xf − x0)/2: |f1'| ≤ 8h³/(3√3), |f1''| ≤ 8h²
        // (the extremes of 4u(u² − h²) and 12u² − 4h² on [−h, h]); the same for f3 over t.
        let (hx, ht) = (0.5 * (xf - x0), 0.5 * (tf - t0));
        let k = 8.0 / (3.0 * 3f64.sqrt());
        let s = BOUND_SAFETY;
        Fast {
            t0,
            tf,
            x0,
            xf,
            x,
            f2,
            f4,
            xd_max: s * max_abs_quadratic(d1(x), t0, tf),
            xdd_max: s * max_abs_quadratic(d2(x), t0, tf),
            f1d_max: s * k * hx * hx * hx,
            f1dd_max: s * 8.0 * hx * hx,
            f2d_max: s * max_abs_quadratic(d1(f2), x0, xf),
            f2dd_max: s * max_abs_quadratic(d2(f2), x0, xf),
            f3d_max: s * k * ht * ht * ht,
            f3dd_max: s * 8.0 * ht * ht,
            f4d_max: s * max_abs_quadratic(d1(f4), t0, tf),
            f4dd_max: s * max_abs_quadratic(d2(f4), t0, tf),
        }
    }

    /// The family at `t`, given `(x, ẋ)` there (`cubic_with_slope` of `self.x`).
    fn at(&self, t: f64, (x, xd): (f64, f64)) -> At {
        let (f2, f2d) = cubic_with_slope(&self.f2, x);
        let (f4, f4d) = cubic_with_slope(&self.f4, t);
        let (ua, ub) = (x - self.x0, x - self.xf);
        let g = ua * ub;
        let (va, vb) = (t - self.t0, t - self.tf);
        let h = va * vb;
        At { xd, f1: g * g, f1d: 2.0 * g * (ua + ub), f2, f2d, f3: h * h, f3d: 2.0 * h * (va + vb), f4, f4d }
    }

    /// `z(t) = f4 + c4 f3` as a quartic in absolute t.
    fn z_coeffs(&self, c4: f64) -> [f64; 5] {
        // f3 = ((t − t0)(t − tf))² = (t² − σ t + π)², σ = t0 + tf, π = t0 tf.
        let (sg, pr) = (self.t0 + self.tf, self.t0 * self.tf);
        let f3 = [pr * pr, -2.0 * sg * pr, sg * sg + 2.0 * pr, -2.0 * sg, 1.0];
        [self.f4[0] + c4 * f3[0], self.f4[1] + c4 * f3[1], self.f4[2] + c4 * f3[2], self.f4[3] + c4 * f3[3], c4 * f3[4]]
    }

    /// The exact depth range of `z = f4 + c4 f3` over `[from, tf]`: the ends and the roots of ż
    /// (a cubic, bracketed and solved to the rounding level). `z_from`/`z_tf` are the end depths
    /// (the boundary data at the family's ends, exact).
    fn depth_range(&self, c4: f64, from: f64, z_from: f64, z_tf: f64) -> (f64, f64) {
        let z = self.z_coeffs(c4);
        let dz = [z[1], 2.0 * z[2], 3.0 * z[3], 4.0 * z[4]];
        let mut roots = [0.0; 3];
        let n = cubic_roots_in(dz, from, self.tf, &mut roots);
        let (mut lo, mut hi) = (z_from.min(z_tf), z_from.max(z_tf));
        for &t in &roots[..n] {
            if t > from && t < self.tf {
                let v = z[0] + t * (z[1] + t * (z[2] + t * (z[3] + t * z[4])));
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
        (lo, hi)
    }
}

/// Bounds of the candidate `(b4, c4)`'s derivatives over the whole family (see [`Fast`]):
/// `|dy/dx|`, `|d²y/dx²|`, `|ż|`, `|z̈|`.
#[derive(Debug, Clone, Copy)]
struct Candidate {
    b4: f64,
    c4: f64,
    yd: f64,
    ydd: f64,
    zd: f64,
    zdd: f64,
}

impl Candidate {
    fn new(f: &Fast, b4: f64, c4: f64) -> Candidate {
        Candidate {
            b4,
            c4,
            yd: f.f2d_max + b4.abs() * f.f1d_max,
            ydd: f.f2dd_max + b4.abs() * f.f1dd_max,
            zd: f.f4d_max + c4.abs() * f.f3d_max,
            zdd: f.f4dd_max + c4.abs() * f.f3dd_max,
        }
    }
}

/// The outcome of a certification over a time interval.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Verdict {
    /// Proved clear everywhere.
    Clear,
    /// Violated at this time (a point was evaluated inside the margin).
    Hit(f64),
    /// Neither proved nor refuted after [`MAX_BISECTIONS`] bisections near this time (counts as a hit).
    Undecided(f64),
}

/// Proves or refutes `g(t) > 0` on `[from, to]`. `eval(t, r)` returns `None` when the segment of
/// half-width `r` around `t` provably needs no check (it lies outside the obstacle's reach), or
/// `Some((g, ġ, M2))` with `M2 ≥ |g̈|` on the segment. A segment is clear when
/// `g − |ġ| r − M2 r²/2 > 0` (Taylor's theorem with the Lagrange remainder: the smallest value of
/// `g(tc) + ġ(tc) u + g̈(ξ) u²/2` over `|u| ≤ r`); a centre with `g ≤ 0` is a hit; otherwise the
/// segment is halved. Segments are searched left first, so a hit is (close to) the earliest.
fn certify(from: f64, to: f64, segments: usize, mut eval: impl FnMut(f64, f64) -> Option<(f64, f64, f64)>) -> Verdict {
    if to <= from {
        return Verdict::Clear;
    }
    let w = (to - from) / segments as f64;
    // Depth first, left first. The right halves still to do are kept as (end, depth): each one
    // starts where the segment finished before it ends, so its start need not be stored.
    let mut stack = [(0.0f64, 0u32); MAX_BISECTIONS as usize + 1];
    for k in 0..segments {
        let (mut a, mut b, mut depth) =
            (from + w * k as f64, if k + 1 == segments { to } else { from + w * (k + 1) as f64 }, 0u32);
        let mut n = 0;
        loop {
            let (tc, r) = (0.5 * (a + b), 0.5 * (b - a));
            let finished = match eval(tc, r) {
                None => true,
                Some((g, _, _)) if g.is_nan() || g <= 0.0 => return Verdict::Hit(tc),
                Some((g, gd, m2)) if g - gd.abs() * r - 0.5 * m2 * r * r > 0.0 => true,
                Some(_) => {
                    if depth >= MAX_BISECTIONS || tc <= a || tc >= b {
                        return Verdict::Undecided(tc);
                    }
                    stack[n] = (b, depth + 1);
                    n += 1;
                    (b, depth) = (tc, depth + 1);
                    false
                }
            };
            if finished {
                if n == 0 {
                    break;
                }
                n -= 1;
                a = b;
                (b, depth) = stack[n];
            }
        }
    }
    Verdict::Clear
}

/// Certifies `s > margin` of (6.1.3) for hill `h0` along the candidate over `[from, to]`, wherever
/// `x(t)` is over the hill's seabed ellipse x-range (section 6.2.2; outside it
/// `(x − xp)²/m² > d − zp`, so `s > d − z ≥ 0`: the path, which stays in the water, cannot be
/// inside the hill). Moving hills are taken at each time; the x-range uses the widest ellipse
/// over the interval.
#[allow(clippy::too_many_arguments)]
fn certify_hill(
    f: &Fast,
    c: &Candidate,
    h0: &Hill,
    depth: f64,
    margin: f64,
    from: f64,
    to: f64,
    segments: usize,
) -> Verdict {
    certify(from, to, segments, hill_eval(f, c, h0, depth, margin, from, to))
}

/// `Y = y − yp` and `s` of (6.1.3) for hill `h0` along the candidate at `t`, from the family there
/// and `X = x − xp` (the one formula of the certification and its refutations).
#[inline]
fn hill_s(p: &At, hx: f64, c: &Candidate, h0: &Hill, t: f64, inv_m2: f64, inv_n2: f64) -> (f64, f64) {
    let v = h0.velocity;
    let y = p.f2 + c.b4 * p.f1 - (h0.yp + v[1] * t);
    let z = p.f4 + c.c4 * p.f3 - (h0.zp + v[2] * t);
    (y, hx * hx * inv_m2 + y * y * inv_n2 - z)
}

/// The constants of [`hill_eval`] for hill `h0` over `[from, to]`: `1/m²`, `1/n²` and the half
/// width of the seabed ellipse's x-range (the widest over the interval).
fn hill_consts(h0: &Hill, depth: f64, from: f64, to: f64) -> (f64, f64, f64) {
    let zp_min = h0.at(from).zp.min(h0.at(to).zp);
    (1.0 / (h0.m * h0.m), 1.0 / (h0.n * h0.n), h0.m * (depth - zp_min).max(0.0).sqrt())
}

/// The certification value `s − margin` of [`hill_eval`] at the single time `t` (`None` outside the
/// x-range), without its derivative bounds: what a refutation needs.
fn hill_margin_at(f: &Fast, c: &Candidate, h0: &Hill, consts: (f64, f64, f64), margin: f64, t: f64) -> Option<f64> {
    let (inv_m2, inv_n2, ax) = consts;
    let xs = cubic_with_slope(&f.x, t);
    let hx = xs.0 - (h0.xp + h0.velocity[0] * t);
    if hx.abs() > ax {
        return None;
    }
    Some(hill_s(&f.at(t, xs), hx, c, h0, t, inv_m2, inv_n2).1 - margin)
}

/// The `eval` of [`certify`] for [`certify_hill`] over `[from, to]`.
fn hill_eval<'a>(
    f: &'a Fast,
    c: &'a Candidate,
    h0: &'a Hill,
    depth: f64,
    margin: f64,
    from: f64,
    to: f64,
) -> impl Fn(f64, f64) -> Option<(f64, f64, f64)> + 'a {
    let v = h0.velocity;
    let (inv_m2, inv_n2, ax) = hill_consts(h0, depth, from, to);
    // Bounds of |Ẋ|, |Ẍ|, |Ẏ|, |Ÿ|, |Z̈| for X = x − xp(t), Y = y(x(t)) − yp(t), Z = z − zp(t).
    let xd = f.xd_max + v[0].abs();
    let xdd = f.xdd_max;
    let yd = c.yd * f.xd_max + v[1].abs();
    let ydd = c.ydd * f.xd_max * f.xd_max + c.yd * f.xdd_max;
    let zdd = c.zdd;
    move |t, r| {
        // x alone first: most segments lie outside the hill's x-range.
        let xs = cubic_with_slope(&f.x, t);
        let hx = xs.0 - (h0.xp + v[0] * t);
        if hx.abs() - xd * r > ax {
            return None;
        }
        let p = f.at(t, xs);
        let (y, s) = hill_s(&p, hx, c, h0, t, inv_m2, inv_n2);
        let hxd = p.xd - v[0];
        let ydt = (p.f2d + c.b4 * p.f1d) * p.xd - v[1];
        let zdt = p.f4d + c.c4 * p.f3d - v[2];
        let sd = 2.0 * hx * hxd * inv_m2 + 2.0 * y * ydt * inv_n2 - zdt;
        // s̈ = 2(Ẋ² + X Ẍ)/m² + 2(Ẏ² + Y Ÿ)/n² − Z̈, with |X| ≤ |X(tc)| + r max|Ẋ| on the segment.
        let m2 = BOUND_SAFETY
            * (2.0 * (xd * xd + (hx.abs() + xd * r) * xdd) * inv_m2
                + 2.0 * (yd * yd + (y.abs() + yd * r) * ydd) * inv_n2
                + zdd);
        if hx.abs() > ax && s <= margin {
            // Outside the x-range: no collision here, but not provably clear either; halve.
            return Some((f64::MIN_POSITIVE, 0.0, f64::INFINITY));
        }
        Some((s - margin, sd, m2))
    }
}

/// Certifies `|p(t) − c(t)| > r + margin` for sphere `s0` along the candidate over `[from, to]`.
fn certify_sphere(f: &Fast, c: &Candidate, s0: &Sphere, margin: f64, from: f64, to: f64, segments: usize) -> Verdict {
    certify(from, to, segments, sphere_eval(f, c, s0, margin))
}

/// The `eval` of [`certify`] for [`certify_sphere`].
fn sphere_eval<'a>(
    f: &'a Fast,
    c: &'a Candidate,
    s0: &'a Sphere,
    margin: f64,
) -> impl Fn(f64, f64) -> Option<(f64, f64, f64)> + 'a {
    let (v, rr) = (s0.velocity, s0.radius + margin);
    let xd = f.xd_max + v[0].abs();
    let yd = c.yd * f.xd_max + v[1].abs();
    let zd = c.zd + v[2].abs();
    let (xdd, ydd, zdd) = (f.xdd_max, c.ydd * f.xd_max * f.xd_max + c.yd * f.xdd_max, c.zdd);
    move |t, r| {
        let cen = s0.at(t).center;
        let xs = cubic_with_slope(&f.x, t);
        let dx = xs.0 - cen[0];
        if dx.abs() - xd * r > rr {
            return None;
        }
        let p = f.at(t, xs);
        let dy = p.f2 + c.b4 * p.f1 - cen[1];
        let dz = p.f4 + c.c4 * p.f3 - cen[2];
        let (vx, vy, vz) = (p.xd - v[0], (p.f2d + c.b4 * p.f1d) * p.xd - v[1], p.f4d + c.c4 * p.f3d - v[2]);
        let g = dx * dx + dy * dy + dz * dz - rr * rr;
        let gd = 2.0 * (dx * vx + dy * vy + dz * vz);
        let m2 = BOUND_SAFETY
            * 2.0
            * (xd * xd
                + yd * yd
                + zd * zd
                + (dx.abs() + xd * r) * xdd
                + (dy.abs() + yd * r) * ydd
                + (dz.abs() + zd * r) * zdd);
        Some((g, gd, m2))
    }
}

/// Certifies every obstacle of `world` (the hills only when `hills`) along the candidate over
/// `[from, tf]`; the first obstacle not proved clear, with its verdict.
fn certify_world(
    f: &Fast,
    b4: f64,
    c4: f64,
    world: &World,
    margin: f64,
    from: f64,
    hills: bool,
) -> Option<(ObstacleId, Verdict)> {
    certify_world_hinted(f, b4, c4, world, margin, from, hills, REPORT_SEGMENTS, &mut Refutations::default(), false)
}

/// How many recent certification failure points [`certify_world_hinted`] keeps (two per failure).
const REFUTATION_HINTS: usize = 6;

/// The obstacles and times at which the last few candidates failed the certification, most recent
/// first, with their hills' [`hill_consts`].
#[derive(Debug, Clone, Copy, Default)]
struct Refutations {
    items: [Option<(ObstacleId, f64)>; REFUTATION_HINTS],
    consts: [(f64, f64, f64); REFUTATION_HINTS],
}

impl Refutations {
    fn push(&mut self, id: ObstacleId, t: f64, consts: (f64, f64, f64)) {
        self.items.rotate_right(1);
        self.consts.rotate_right(1);
        (self.items[0], self.consts[0]) = (Some((id, t)), consts);
    }
}

/// [`certify_world`], trying first the obstacles and times at which recent candidates failed
/// (`hints`, updated on every failure). A candidate whose certification value `g` is ≤ 0 at one of
/// them is refuted at once: the segment that holds that time can never be proved clear (its
/// Taylor bound is at most `g` there, and its x-range test cannot skip it because the point is
/// inside the range), so the full certification would not return clear either. Otherwise the
/// hinted obstacles are certified first, then the others. Only which failure is reported can
/// differ from [`certify_world`]'s; the contour search discards it. `try_hints` off skips the
/// refutation (the caller has tried it).
#[allow(clippy::too_many_arguments)]
fn certify_world_hinted(
    f: &Fast,
    b4: f64,
    c4: f64,
    world: &World,
    margin: f64,
    from: f64,
    hills: bool,
    segments: usize,
    hints: &mut Refutations,
    try_hints: bool,
) -> Option<(ObstacleId, Verdict)> {
    let c = Candidate::new(f, b4, c4);
    let known = |id: ObstacleId| match id {
        ObstacleId::Hill(k) => hills && k < world.hills.len(),
        ObstacleId::Sphere(k) => k < world.spheres.len(),
    };
    if let Some((id, t)) = try_hints.then(|| refutation(f, &c, world, margin, from, hills, hints)).flatten() {
        return Some((id, Verdict::Hit(t)));
    }
    let check = |id: ObstacleId| {
        let v = match id {
            ObstacleId::Hill(k) => certify_hill(f, &c, &world.hills[k], world.depth, margin, from, f.tf, segments),
            ObstacleId::Sphere(k) => certify_sphere(f, &c, &world.spheres[k], margin, from, f.tf, segments),
        };
        match v {
            Verdict::Clear => None,
            Verdict::Hit(t) | Verdict::Undecided(t) => Some((id, t, v)),
        }
    };
    // The hinted obstacles first (each once, most recent first), then the others in order.
    let hinted_before = |i: usize, id: ObstacleId| hints.items[..i].iter().flatten().any(|h| h.0 == id);
    let hinted = hints.items.iter().enumerate().filter_map(|(i, h)| h.map(|(id, _)| (i, id)));
    let hinted = hinted.filter(|&(i, id)| known(id) && !hinted_before(i, id)).map(|(_, id)| id);
    let hill_ids = (0..world.hills.len()).filter(|_| hills).map(ObstacleId::Hill);
    let rest = hill_ids.chain((0..world.spheres.len()).map(ObstacleId::Sphere));
    let found = hinted.chain(rest.filter(|&id| !hinted_before(REFUTATION_HINTS, id))).find_map(check);
    found.map(|(id, t, v)| {
        let consts = match id {
            ObstacleId::Hill(k) => hill_consts(&world.hills[k], world.depth, from, f.tf),
            ObstacleId::Sphere(_) => (0.0, 0.0, 0.0),
        };
        // Both where the search met the violation and where it is deepest: a neighbouring
        // candidate's (narrower or shifted) violation tends to hold one of them.
        let deepest = deepest_violation(f, &c, world, margin, from, id, t, consts);
        if deepest != t {
            hints.push(id, t, consts);
        }
        hints.push(id, deepest, consts);
        (id, v)
    })
}

/// The first of `hints` at which candidate `c` is inside its obstacle's margin (`g ≤ 0`): a proof
/// that [`certify_world_hinted`] would not clear it (see there).
fn refutation(
    f: &Fast,
    c: &Candidate,
    world: &World,
    margin: f64,
    from: f64,
    hills: bool,
    hints: &Refutations,
) -> Option<(ObstacleId, f64)> {
    hints.items.iter().zip(&hints.consts).find_map(|(item, &consts)| {
        let (id, t) = (*item)?;
        let known = match id {
            ObstacleId::Hill(k) => hills && k < world.hills.len(),
            ObstacleId::Sphere(k) => k < world.spheres.len(),
        };
        if !known || t < from || t > f.tf {
            return None;
        }
        let g = value_at(f, c, world, margin, id, t, consts);
        matches!(g, Some(g) if g.is_nan() || g <= 0.0).then_some((id, t))
    })
}

/// The certification value of obstacle `id` along candidate `c` at the single time `t` (`None`
/// outside the hill's x-range or the sphere's x-reach): `s − margin` ([`hill_margin_at`], with
/// the hill's [`hill_consts`]) or `|p − c|² − (r + margin)²`.
#[allow(clippy::too_many_arguments)]
fn value_at(
    f: &Fast,
    c: &Candidate,
    world: &World,
    margin: f64,
    id: ObstacleId,
    t: f64,
    consts: (f64, f64, f64),
) -> Option<f64> {
    match id {
        ObstacleId::Hill(k) => hill_margin_at(f, c, &world.hills[k], consts, margin, t),
        ObstacleId::Sphere(k) => sphere_eval(f, c, &world.spheres[k], margin)(t, 0.0).map(|g| g.0),
    }
}

/// Where near `t` the candidate is deepest inside obstacle `id` (the smallest certification value
/// `g`), walking from `t` in steps of `(tf − t0)/1024` while `g` falls (at most 16 steps): a
/// refutation hint there outlasts one at the edge of the violation, where the left-first
/// certification meets it.
#[allow(clippy::too_many_arguments)]
fn deepest_violation(
    f: &Fast,
    c: &Candidate,
    world: &World,
    margin: f64,
    from: f64,
    id: ObstacleId,
    t: f64,
    consts: (f64, f64, f64),
) -> f64 {
    let g = |t: f64| value_at(f, c, world, margin, id, t, consts).unwrap_or(f64::INFINITY);
    let h = (f.tf - f.t0) / 1024.0;
    let (mut best, mut g_best) = (t, g(t));
    if !g_best.is_finite() {
        return t;
    }
    for dir in [1.0, -1.0] {
        for _ in 0..16 {
            let next = (best + dir * h).clamp(from, f.tf);
            let g_next = g(next);
            if g_next.is_nan() || g_next >= g_best {
                break;
            }
            (best, g_best) = (next, g_next);
        }
    }
    best
}

/// Grid intervals of [`envelope_lower_bound`] (and of each refinement): few, because the
/// refinements, over the few rows that matter on an interval, are cheap.
const ENVELOPE_INTERVALS: usize = 8;

/// Most refinements of [`envelope_lower_bound`]'s weakest interval.
const ENVELOPE_REFINEMENTS: usize = 32;

/// A row of (6.2.9) in the plane `B = √p1 (b4 − b4*)`, `C = √p3 (c4 − c4*)`, where Theorem 9's
/// contours are the circles `B² + C² = J − J*`: `C < a2 (B − B0)² + C0`.
#[derive(Debug, Clone, Copy)]
struct Parabola {
    a2: f64,
    b0: f64,
    c0: f64,
}

impl Parabola {
    fn of_row(r: &HillRow, b_opt: f64, c_opt: f64, sp1: f64, sp3: f64) -> Parabola {
        // C_max(B) = λ ((Y0 + k B)²/n² + a − c* f3), λ = √p3/f3, Y0 = yr + b* f1, k = f1/√p1.
        let lam = sp3 / r.f3;
        let k = r.f1 / sp1;
        let y0 = r.yr + b_opt * r.f1;
        Parabola {
            a2: lam * k * k * r.inv_n2,
            b0: if k != 0.0 { -y0 / k } else { 0.0 },
            c0: lam * (r.a - c_opt * r.f3),
        }
    }

    fn eval(&self, b: f64) -> f64 {
        let u = b - self.b0;
        self.a2 * u * u + self.c0
    }
}

/// One interval `[b1, b2]` of [`envelope_lower_bound`]'s grid: `upper ≥ U` on it and `lb`, the
/// bound of `J − J*` it gives; `rows` is the range of the row pool its split used, `next` the
/// interval to its right (`usize::MAX` for the last).
#[derive(Debug, Clone, Copy)]
struct EnvelopeInterval {
    b1: f64,
    b2: f64,
    upper: f64,
    lb: f64,
    rows: (usize, usize),
    next: usize,
}

/// Splits `[b1, b2]` into [`ENVELOPE_INTERVALS`] intervals over `pool[rows.0..rows.1]`, left to
/// right (their `next` unset); with the smallest exact `B² + min(0, U(B))²` seen at the grid points
/// (an estimate of the minimum from above, exact when those rows hold every row that is lowest
/// somewhere on `[b1, b2]`).
fn envelope_split(
    pool: &[Parabola],
    rows: (usize, usize),
    b1: f64,
    b2: f64,
) -> ([EnvelopeInterval; ENVELOPE_INTERVALS], f64) {
    const N: usize = ENVELOPE_INTERVALS;
    let h = (b2 - b1) / N as f64;
    let grid: [f64; N + 1] = std::array::from_fn(|k| if k == N { b2 } else { b1 + h * k as f64 });
    // Row by row over the whole grid (no loop-carried dependence, so it vectorises): `upper[k]`
    // is the min over rows of the larger end value on interval k, `at[k]` the min at grid point k.
    let (mut upper, mut at, mut v) = ([f64::INFINITY; N], [f64::INFINITY; N + 1], [0.0; N + 1]);
    for p in &pool[rows.0..rows.1] {
        for (vk, &b) in v.iter_mut().zip(&grid) {
            *vk = p.eval(b);
        }
        for (k, u) in upper.iter_mut().enumerate() {
            *u = u.min(v[k].max(v[k + 1]));
        }
        for (a, &vk) in at.iter_mut().zip(&v) {
            *a = a.min(vk);
        }
    }
    let out = std::array::from_fn(|k| {
        let (lo, hi) = (grid[k], grid[k + 1]);
        let bmin = if lo <= 0.0 && hi >= 0.0 { 0.0 } else { lo.abs().min(hi.abs()) };
        let c = upper[k].min(0.0);
        EnvelopeInterval { b1: lo, b2: hi, upper: upper[k], lb: bmin * bmin + c * c, rows, next: usize::MAX }
    });
    (out, grid.iter().zip(&at).map(|(&b, &u)| b * b + u.min(0.0).powi(2)).fold(f64::INFINITY, f64::min))
}

/// The lower bound of [`envelope_lower_bound`], interval by interval: for every point `(B, C)`
/// that satisfies the rows, `B² + C² ≥ lb` of the interval that holds `B` (`|B| ≤ b_max`). The
/// intervals tile `[−b_max, b_max]`; from `ivs[0]` on, `next` walks them left to right.
#[derive(Debug, Clone, Default)]
struct Envelope {
    ivs: Vec<EnvelopeInterval>,
    b_max: f64,
}

impl Envelope {
    /// The bound over all `B`: the weakest interval's, and `b_max²` beyond `±b_max`.
    fn bound(&self) -> f64 {
        self.ivs.iter().map(|iv| iv.lb).fold(self.b_max * self.b_max, f64::min)
    }

    /// The angle indices `j` (of `n` angles `α = j·step`) at which the contour `B² + C² = level`,
    /// `(B, C) = √level (cos α, sin α)`, can meet a point that satisfies the rows, as ascending
    /// disjoint ranges `[j0, j1)`: the angles whose `B` lies in an interval with `lb` at most
    /// `level (1 + 1e-6)` (the same rounding allowance as the contours skipped whole), or beyond
    /// `±b_max`, widened by one angle each way.
    fn candidate_angles(&self, level: f64, step: f64, n: usize, out: &mut Vec<(usize, usize)>) {
        out.clear();
        let r = level.sqrt();
        let open = level * (1.0 + 1e-6);
        let mut arc = |b_lo: f64, b_hi: f64| {
            if b_lo > r || b_hi < -r || b_hi < b_lo {
                return;
            }
            // B = r cos α is decreasing on [0, π]: B ∈ [b_lo, b_hi] for α ∈ [a0, a1] and 2π − α.
            let (a0, a1) = ((b_hi / r).min(1.0).acos(), (b_lo / r).max(-1.0).acos());
            for (lo, hi) in [(a0, a1), (std::f64::consts::TAU - a1, std::f64::consts::TAU - a0)] {
                let j0 = ((lo / step).floor() - 1.0).max(0.0) as usize;
                let j1 = (((hi / step).ceil() + 2.0).max(0.0) as usize).min(n);
                if j0 < j1 {
                    out.push((j0, j1));
                }
            }
        };
        if r > self.b_max {
            arc(f64::NEG_INFINITY, -self.b_max);
            arc(self.b_max, f64::INFINITY);
        }
        // Left to right the intervals touch: runs of open ones make one arc each.
        let mut run: Option<(f64, f64)> = None;
        let mut i = if self.ivs.is_empty() { usize::MAX } else { 0 };
        while i != usize::MAX {
            let iv = &self.ivs[i];
            i = iv.next;
            if iv.lb > open {
                continue;
            }
            run = match run {
                Some((lo, hi)) if iv.b1 <= hi => Some((lo, hi.max(iv.b2))),
                Some((lo, hi)) => {
                    let pad = 1e-9 * (lo.abs() + hi.abs() + r);
                    arc(lo - pad, hi + pad);
                    Some((iv.b1, iv.b2))
                }
                None => Some((iv.b1, iv.b2)),
            };
        }
        if let Some((lo, hi)) = run {
            let pad = 1e-9 * (lo.abs() + hi.abs() + r);
            arc(lo - pad, hi + pad);
        }
        out.sort_unstable_by_key(|&(j0, _)| j0);
        let mut merged = 0;
        for k in 0..out.len() {
            if merged > 0 && out[k].0 <= out[merged - 1].1 {
                out[merged - 1].1 = out[merged - 1].1.max(out[k].1);
            } else {
                out[merged] = out[k];
                merged += 1;
            }
        }
        out.truncate(merged);
    }
}

/// A lower bound of `J − J*` over the points that satisfy every sampled row at once: they lie in
/// `C ≤ U(B) = min_r (a2 (B − B0)² + C0)_r`, so `J − J* ≥ min_B B² + min(0, U(B))²`. On a grid of
/// `B` over `[−B_max, B_max]` each interval `[B1, B2]` has `U ≤ min_r max(P_r(B1), P_r(B2))` (each
/// parabola is convex), which bounds the minimum over the interval from below; beyond `B_max`,
/// `J − J* ≥ B_max²`. Rows with `C0 ≥ 0` never push `U` below 0 and are left out.
///
/// The interval with the weakest bound is then split again ([`ENVELOPE_REFINEMENTS`] times at
/// most, until the bound is within 0.1 % of the smallest value seen at a grid point, which the
/// true minimum cannot exceed, or until `enough(bound, seen)` says a tighter bound is of no use),
/// over the rows that can be lowest somewhere on it: a row whose minimum on the interval is above
/// the interval's `upper` is never the lowest there, and dropping rows only raises `upper`, so
/// every bound stays valid. The rows kept for an interval are all its parts need; they are
/// appended to `rows`, the pool every interval takes its range of.
fn envelope_lower_bound(rows: Vec<Parabola>, b_max: f64, enough: impl Fn(f64, f64) -> bool) -> Envelope {
    if rows.is_empty() || b_max.is_nan() || b_max <= 0.0 || !b_max.is_finite() {
        return Envelope { ivs: Vec::new(), b_max: 0.0 };
    }
    let mut ivs: Vec<EnvelopeInterval> = Vec::with_capacity(ENVELOPE_INTERVALS * (ENVELOPE_REFINEMENTS + 1));
    let n_rows = rows.len();
    let mut pool = rows;
    // `parts` replace interval `at` (the first keeps its place, so `ivs[0]` stays leftmost), linked
    // in order, the last to `at`'s old `next`.
    let link = |ivs: &mut Vec<EnvelopeInterval>, at: usize, mut parts: [EnvelopeInterval; ENVELOPE_INTERVALS]| {
        let after = ivs.get(at).map_or(usize::MAX, |iv| iv.next);
        let first_new = ivs.len() + usize::from(at == ivs.len());
        for (k, part) in parts.iter_mut().enumerate() {
            part.next = if k + 1 == ENVELOPE_INTERVALS { after } else { first_new + k };
        }
        if at == ivs.len() {
            ivs.extend_from_slice(&parts);
        } else {
            ivs[at] = parts[0];
            ivs.extend_from_slice(&parts[1..]);
        }
    };
    let (parts, mut seen) = envelope_split(&pool, (0, n_rows), -b_max, b_max);
    link(&mut ivs, 0, parts);
    let weakest = |ivs: &[EnvelopeInterval]| {
        ivs.iter().enumerate().min_by(|a, b| a.1.lb.total_cmp(&b.1.lb)).map(|(i, iv)| (i, *iv))
    };
    for _ in 0..ENVELOPE_REFINEMENTS {
        let Some((i, iv)) = weakest(&ivs) else { break };
        if iv.lb >= b_max * b_max
            || iv.lb >= seen * (1.0 - 1e-3)
            || enough(iv.lb, seen)
            || iv.b2 <= iv.b1
            || iv.b2.is_nan()
        {
            break;
        }
        let start = pool.len();
        for k in iv.rows.0..iv.rows.1 {
            let p = pool[k];
            if p.eval(p.b0.clamp(iv.b1, iv.b2)) <= iv.upper {
                pool.push(p);
            }
        }
        let (parts, seen_here) = envelope_split(&pool, (start, pool.len()), iv.b1, iv.b2);
        link(&mut ivs, i, parts);
        seen = seen.min(seen_here);
    }
    Envelope { ivs, b_max }
}

/// The smallest contour level `iδ` (with the step doubling every [`AuvPlanParams::doubling_rings`]
/// contours, as [`plan`] steps them) that is `≥ x`, up to rounding: a block `k` of `D` contours has
/// the step `δ 2^k` and starts at `δ D (2^k − 1)`.
fn next_contour_level(x: f64, p: &AuvPlanParams) -> f64 {
    let (delta, d) = (p.delta, p.doubling_rings as f64);
    if x.is_nan() || x <= 0.0 {
        return 0.0;
    }
    if p.doubling_rings == 0 {
        return (x / delta).ceil() * delta;
    }
    let k = (x / (delta * d) + 1.0).log2().floor().clamp(0.0, 1000.0);
    let (start, step) = (delta * d * (k.exp2() - 1.0), delta * k.exp2());
    start + ((x - start) / step).ceil().max(0.0) * step
}

/// One sample of (6.2.9) for one hill: `(yr + b4 f1)²/n² + a − c4 f3 > 0`.
#[derive(Debug, Clone, Copy)]
struct HillRow {
    obstacle: usize,
    t: f64,
    f1: f64,
    yr: f64,
    f3: f64,
    a: f64,
    inv_n2: f64,
}

/// One sample of the sphere criterion: `xr² + (yr + b4 f1)² + (zr + c4 f3)² > r²`.
#[derive(Debug, Clone, Copy)]
struct SphereRow {
    obstacle: usize,
    t: f64,
    xr2: f64,
    f1: f64,
    yr: f64,
    f3: f64,
    zr: f64,
    r2: f64,
}

/// The sampled constraints (6.2.9) and (6.2.10) of one family.
#[derive(Debug, Clone)]
struct Constraints {
    hills: Vec<HillRow>,
    /// The numbers of `hills` that [`Constraints::hill_ok`] uses, column by column (the scan over
    /// every row vectorises).
    columns: HillColumns,
    spheres: Vec<SphereRow>,
}

/// Rows `start..end` of [`HillColumns`]: `(f1, yr, f3, a, inv_n2)`.
type ColumnBlock<'a> = (&'a [f64], &'a [f64], &'a [f64], &'a [f64], &'a [f64]);

/// [`HillRow`]s' `f1, yr, f3, a, inv_n2` as columns, one after the other in one allocation.
#[derive(Debug, Clone, Default)]
struct HillColumns {
    n: usize,
    data: Vec<f64>,
}

impl HillColumns {
    fn new(rows: &[HillRow]) -> HillColumns {
        let mut data = Vec::with_capacity(5 * rows.len());
        data.extend(rows.iter().map(|r| r.f1));
        data.extend(rows.iter().map(|r| r.yr));
        data.extend(rows.iter().map(|r| r.f3));
        data.extend(rows.iter().map(|r| r.a));
        data.extend(rows.iter().map(|r| r.inv_n2));
        HillColumns { n: rows.len(), data }
    }

    /// The columns `(f1, yr, f3, a, inv_n2)` of rows `start..end`.
    fn block(&self, start: usize, end: usize) -> ColumnBlock<'_> {
        let col = |k: usize| &self.data[k * self.n + start..k * self.n + end];
        (col(0), col(1), col(2), col(3), col(4))
    }

    /// The first row that rejects `(b4, c4)` ([`Constraints::hill_ok`] false): each block of rows is tested without a branch per row, and only a block with a rejecting
    /// row is searched.
    fn first_rejecting(&self, b4: f64, c4: f64) -> Option<usize> {
        const BLOCK: usize = 16;
        let n = self.n;
        let mut start = 0;
        while start < n {
            let end = (start + BLOCK).min(n);
            let (f1, yr, f3, a, inv) = self.block(start, end);
            let ok = |k: usize| {
                let y = yr[k] + b4 * f1[k];
                y * y * inv[k] + a[k] - c4 * f3[k] > 0.0 // false for NaN, as in `hill_ok`
            };
            let mut any = false;
            for k in 0..f1.len() {
                any |= !ok(k);
            }
            if any {
                return (0..f1.len()).find(|&k| !ok(k)).map(|k| start + k);
            }
            start = end;
        }
        None
    }
}

/// Why a candidate fails: which obstacle ("hill i" / "sphere i") at which time.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Hit {
    sphere: bool,
    obstacle: usize,
    t: f64,
}

impl fmt::Display for Hit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // Named as everywhere else: counted from 1 (`ObstacleId`'s display).
        let id = if self.sphere { ObstacleId::Sphere(self.obstacle) } else { ObstacleId::Hill(self.obstacle) };
        write!(f, "{id} at t = {:.2} s", self.t)
    }
}

/// A table of [`contour_angles`].
type AngleTable = std::rc::Rc<[(f64, f64)]>;

/// `(sin α, cos α)` of the contour angles `α = 2πj/n`, `j = 0..n`: by rotation, re-synchronised
/// every 32 angles (error ~1e-15). The last table is kept per thread (replans reuse it).
fn contour_angles(n: usize) -> AngleTable {
    thread_local! {
        static LAST: std::cell::RefCell<Option<AngleTable>> = const { std::cell::RefCell::new(None) };
    }
    LAST.with(|last| {
        let mut last = last.borrow_mut();
        if let Some(table) = last.as_ref().filter(|t| t.len() == n) {
            return table.clone();
        }
        let step = std::f64::consts::TAU / n as f64;
        let (ss, cs) = step.sin_cos();
        let mut angles: Vec<(f64, f64)> = Vec::with_capacity(n);
        let (mut sa, mut ca) = (0.0f64, 1.0f64);
        for j in 0..n {
            if j % 32 == 0 {
                (sa, ca) = (j as f64 * step).sin_cos();
            }
            angles.push((sa, ca));
            (sa, ca) = (sa * cs + ca * ss, ca * cs - sa * ss);
        }
        let table: AngleTable = angles.into();
        *last = Some(table.clone());
        table
    })
}

/// Why a candidate is not collision-free.
#[derive(Debug, Clone, Copy)]
enum Failure {
    /// A sampled row of (6.2.9) or of a sphere rejects it.
    Sample(Hit),
    /// The certification found it inside an obstacle, or could not decide.
    Certification(ObstacleId, Verdict),
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Failure::Sample(hit) => write!(f, "{hit}"),
            Failure::Certification(id, Verdict::Hit(t)) => write!(f, "{id} at t = {t:.2} s"),
            Failure::Certification(id, Verdict::Undecided(t)) => write!(f, "{id} near t = {t:.2} s (not certified)"),
            Failure::Certification(id, Verdict::Clear) => write!(f, "{id}"),
        }
    }
}

impl Constraints {
    fn new(f: &Fast, world: &World, p: &AuvPlanParams) -> Constraints {
        let (t0, tf) = (f.t0, f.tf);
        let mut hills = Vec::with_capacity(p.samples * world.hills.len().min(4) / 2);
        let mut spheres = Vec::new();
        let eh: Vec<(f64, f64, f64)> = world
            .hills
            .iter()
            .map(|h| (h.m * h.m, 1.0 / (h.n * h.n), h.seabed_ellipse(world.depth).semi_axes[0]))
            .collect();
        // The family at the samples, a block at a time (the same arithmetic as `Fast::at`, without
        // branches, so that it vectorises), then the rows.
        const BLOCK: usize = 32;
        let (mut ts, mut xs, mut f1s, mut f2s, mut f3s, mut f4s) =
            ([0.0; BLOCK], [0.0; BLOCK], [0.0; BLOCK], [0.0; BLOCK], [0.0; BLOCK], [0.0; BLOCK]);
        let cubic = |c: &[f64; 4], v: f64| c[0] + v * (c[1] + v * (c[2] + v * c[3]));
        for first in (1..p.samples).step_by(BLOCK) {
            let len = BLOCK.min(p.samples - first);
            for i in 0..len {
                let t = t0 + (tf - t0) * (first + i) as f64 / p.samples as f64;
                let x = cubic(&f.x, t);
                let (g, h) = ((x - f.x0) * (x - f.xf), (t - t0) * (t - tf));
                (ts[i], xs[i], f1s[i], f2s[i], f3s[i], f4s[i]) = (t, x, g * g, cubic(&f.f2, x), h * h, cubic(&f.f4, t));
            }
            for i in 0..len {
                Self::sample_rows(
                    world,
                    p,
                    &eh,
                    (ts[i], xs[i], f1s[i], f2s[i], f3s[i], f4s[i]),
                    &mut hills,
                    &mut spheres,
                );
            }
        }
        Constraints { columns: HillColumns::new(&hills), hills, spheres }
    }

    /// The rows of one sample `(t, x, f1, f2, f3, f4)`.
    fn sample_rows(
        world: &World,
        p: &AuvPlanParams,
        eh: &[(f64, f64, f64)],
        (t, x, f1, f2, f3, f4): (f64, f64, f64, f64, f64, f64),
        hills: &mut Vec<HillRow>,
        spheres: &mut Vec<SphereRow>,
    ) {
        for (k, h0) in world.hills.iter().enumerate() {
            let (m2, inv_n2, mut ax) = eh[k];
            let (xp, yp, zp) = if h0.velocity == [0.0; 3] {
                (h0.xp, h0.yp, h0.zp)
            } else {
                let h = h0.at(t);
                ax = h.seabed_ellipse(world.depth).semi_axes[0];
                (h.xp, h.yp, h.zp)
            };
            let dx = x - xp;
            if dx.abs() > ax {
                continue; // only over the seabed ellipse (section 6.2.2)
            }
            let ux = dx * dx / m2;
            let ux = if p.printed_sign { -ux } else { ux };
            hills.push(HillRow { obstacle: k, t, f1, yr: f2 - yp, f3, a: ux + zp - f4 - p.margin, inv_n2 });
        }
        for (k, s0) in world.spheres.iter().enumerate() {
            let s = s0.at(t);
            let r = s.radius + p.margin;
            if (x - s.center[0]).abs() > r {
                continue;
            }
            spheres.push(SphereRow {
                obstacle: k,
                t,
                xr2: (x - s.center[0]).powi(2),
                f1,
                yr: f2 - s.center[1],
                f3,
                zr: f4 - s.center[2],
                r2: r * r,
            });
        }
    }

    fn hill_ok(r: &HillRow, b4: f64, c4: f64) -> bool {
        let y = r.yr + b4 * r.f1;
        y * y * r.inv_n2 + r.a - c4 * r.f3 > 0.0
    }

    fn sphere_ok(r: &SphereRow, b4: f64, c4: f64) -> bool {
        let y = r.yr + b4 * r.f1;
        let z = r.zr + c4 * r.f3;
        r.xr2 + y * y + z * z > r.r2
    }

    /// True when row `hint` or `last` rejects `(b4, c4)` (the ones that rejected the same angle on
    /// the previous contour and the previous candidate); records the rejecting row.
    fn hinted_hill_rejects(&self, b4: f64, c4: f64, hint: &mut usize, last: &mut usize) -> bool {
        let rows = &self.hills;
        for i in [*hint, *last] {
            if i < rows.len() && !Self::hill_ok(&rows[i], b4, c4) {
                *hint = i;
                *last = i;
                return true;
            }
        }
        false
    }

    /// True when some hill row rejects `(b4, c4)`; records the first such row in `hint`, `last`.
    fn scanned_hill_rejects(&self, b4: f64, c4: f64, hint: &mut usize, last: &mut usize) -> bool {
        match self.columns.first_rejecting(b4, c4) {
            Some(i) => {
                *hint = i;
                *last = i;
                true
            }
            None => false,
        }
    }

    /// The first violated sphere sample, trying the one that failed last time first (`cache`).
    fn first_sphere_hit(&self, b4: f64, c4: f64, cache: &mut (bool, usize)) -> Option<Hit> {
        let (sph, idx) = *cache;
        let i = Some(idx)
            .filter(|&i| sph && i < self.spheres.len() && !Self::sphere_ok(&self.spheres[i], b4, c4))
            .or_else(|| self.spheres.iter().position(|r| !Self::sphere_ok(r, b4, c4)))?;
        *cache = (true, i);
        let r = &self.spheres[i];
        Some(Hit { sphere: true, obstacle: r.obstacle, t: r.t })
    }

    /// The first violated sample, trying the one that failed last time first (`cache`).
    fn first_hit(&self, b4: f64, c4: f64, cache: &mut (bool, usize)) -> Option<Hit> {
        let (sph, idx) = *cache;
        if !sph && idx < self.hills.len() && !Self::hill_ok(&self.hills[idx], b4, c4) {
            let r = &self.hills[idx];
            return Some(Hit { sphere: false, obstacle: r.obstacle, t: r.t });
        }
        if sph && idx < self.spheres.len() && !Self::sphere_ok(&self.spheres[idx], b4, c4) {
            let r = &self.spheres[idx];
            return Some(Hit { sphere: true, obstacle: r.obstacle, t: r.t });
        }
        if let Some(i) = self.columns.first_rejecting(b4, c4) {
            *cache = (false, i);
            let r = &self.hills[i];
            return Some(Hit { sphere: false, obstacle: r.obstacle, t: r.t });
        }
        if let Some(i) = self.spheres.iter().position(|r| !Self::sphere_ok(r, b4, c4)) {
            *cache = (true, i);
            let r = &self.spheres[i];
            return Some(Hit { sphere: true, obstacle: r.obstacle, t: r.t });
        }
        None
    }
}

/// The depth strip (6.2.10) of a family in water of depth `depth`, from `samples` uniform times.
///
/// Errors (empty strip) when a boundary depth lies outside `[0, d]`, when a boundary point lies on
/// the surface or the seabed heading out of the water, or when the sampled bounds cross.
pub fn depth_strip(fam: &Family, depth: f64, samples: usize) -> Result<DepthStrip, SimError> {
    depth_strip_fast(fam, &Fast::new(fam), depth, samples)
}

/// The boundary of the region of the (b4, c4) plane where members of `fam` meet `hill` (Fig. 6.4),
/// at each of `b4s`, on the planner's samples of (6.2.9) (same rows, margin and sign reading as
/// [`plan`] uses): the member (b4, c4) is rejected by the hill exactly when c4 ≥ B(b4), because at
/// every sample inside (t0, tf) f3 = (t − t0)²(t − tf)² > 0, so (6.2.9) reads
/// c4 < ((y − yp)²/n² + (x − xp)²/m² + zp − f4 − margin)/f3 with y = f2 + b4 f1: B is the lower
/// envelope of one parabola in b4 per sample ("the parabola boundary" of the text). `+∞` where no
/// sample lies over the hill's seabed ellipse (the hill constrains nothing).
pub fn hill_forbidden_boundary(fam: &Family, hill: &Hill, depth: f64, params: &AuvPlanParams, b4s: &[f64]) -> Vec<f64> {
    let fast = Fast::new(fam);
    let world = World { depth, hills: vec![*hill], spheres: Vec::new() };
    let rows = Constraints::new(&fast, &world, params).hills;
    b4s.iter()
        .map(|&b4| {
            rows.iter()
                .filter(|r| r.f3 > 0.0)
                .map(|r| {
                    let y = r.yr + b4 * r.f1;
                    (y * y * r.inv_n2 + r.a) / r.f3
                })
                .fold(f64::INFINITY, f64::min)
        })
        .collect()
}

/// Where members of `fam` meet `sphere` in the (b4, c4) plane, at each of `b4s`: the c4 intervals
/// (closed, merged, increasing) that the planner's samples of the sphere criterion reject. At a
/// sample inside (t0, tf), (x − xc)² + (y − yc)² + (z − zc)² ≤ ρ² with y = f2 + b4 f1,
/// z = f4 + c4 f3, f3 > 0 and ρ = radius + margin is the interval
/// |zr + c4 f3| ≤ √(ρ² − (x − xc)² − (y − yc)²) of c4 (empty when the root's argument is < 0).
pub fn sphere_forbidden_intervals(
    fam: &Family,
    sphere: &Sphere,
    depth: f64,
    params: &AuvPlanParams,
    b4s: &[f64],
) -> Vec<Vec<(f64, f64)>> {
    let fast = Fast::new(fam);
    let world = World { depth, hills: Vec::new(), spheres: vec![*sphere] };
    let rows = Constraints::new(&fast, &world, params).spheres;
    b4s.iter()
        .map(|&b4| {
            let iv: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| r.f3 > 0.0)
                .filter_map(|r| {
                    let y = r.yr + b4 * r.f1;
                    let q = r.r2 - r.xr2 - y * y;
                    (q >= 0.0).then(|| {
                        let h = q.sqrt();
                        ((-r.zr - h) / r.f3, (-r.zr + h) / r.f3)
                    })
                })
                .collect();
            merge_intervals(iv)
        })
        .collect()
}

fn depth_strip_fast(fam: &Family, fast: &Fast, depth: f64, samples: usize) -> Result<DepthStrip, SimError> {
    let (t0, tf) = (fam.start.t, fam.goal.t);
    let dz = fam.f4.derivative();
    for (name, t, z, out_sign) in [("start", t0, fam.start.pose.z, 1.0), ("goal", tf, fam.goal.pose.z, -1.0)] {
        // out_sign · ż < 0 leaves through the surface, > 0 through the seabed, near this end.
        let zd = out_sign * dz.eval(t);
        if !(0.0..=depth).contains(&z) || (z == 0.0 && zd < 0.0) || (z == depth && zd > 0.0) {
            return Err(SimError::NoSolution(format!(
                "empty depth strip (6.2.10): the {name} point (z = {z}, ż = {:.4}) leaves the water [0, {depth}] \
                 whatever c4 is; move it into the sea or turn it away from the surface/seabed",
                dz.eval(t)
            )));
        }
    }
    let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
    for j in 1..samples {
        let t = t0 + (tf - t0) * j as f64 / samples as f64;
        let (va, vb) = (t - t0, t - tf);
        let f3 = (va * vb) * (va * vb);
        let f4 = cubic_with_slope(&fast.f4, t).0;
        lo = lo.max(-f4 / f3);
        hi = hi.min((depth - f4) / f3);
    }
    if lo > hi {
        return Err(SimError::NoSolution(format!(
            "empty depth strip (6.2.10): c4 ≥ {lo:.6e} and c4 ≤ {hi:.6e}; the path must leave the water [0, {depth}]"
        )));
    }
    Ok(DepthStrip { lo, hi })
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
    fn from_family_with_pi(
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
    /// `from` on: the certified check of [`plan`] (module docs) over `[max(from, t0), tf]`; `None`
    /// when the plan is proved clear by `margin`.
    pub fn collision(&self, world: &World, margin: f64, from: f64) -> Option<Collision> {
        let fast = Fast::new(&self.family);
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
        let fast = Fast::new(&self.family);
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

/// Plans from `start` to `goal` among the obstacles of `world` (section 6.2.4, Steps 1–3).
///
/// Every returned plan is certified (module docs): `s > margin` for every hill wherever the path
/// is over its seabed ellipse x-range, clear of every sphere by the margin, and `0 ≤ z ≤ d`, all
/// over the whole of `[t0, tf]`.
///
/// Errors: invalid parameters or world, Assumption 3 ([`Family::new`]), a boundary point inside an
/// obstacle (Assumption 2), an empty depth strip, and no feasible point within `max_rings` contours.
pub fn plan(start: &Boundary, goal: &Boundary, world: &World, params: &AuvPlanParams) -> Result<Plan, SimError> {
    search(start, goal, world, params, true)
}

/// [`plan`]; `pruned` off tries every angle of every contour in order, with no bound and no
/// refutation hints (the reference the pruned search is tested against: the same plans, bit for bit).
fn search(
    start: &Boundary,
    goal: &Boundary,
    world: &World,
    params: &AuvPlanParams,
    pruned: bool,
) -> Result<Plan, SimError> {
    params.validate()?;
    world.validate()?;
    let fam = Family::new(start, goal, params.pitch)?;
    for (name, b) in [("start", start), ("goal", goal)] {
        let p = b.pose.position();
        for (k, h) in world.hills.iter().enumerate() {
            if h.at(b.t).s(p) <= params.margin {
                return Err(SimError::invalid(
                    &format!("{name}.pose"),
                    &format!("a point outside {} by more than the margin (Assumption 2)", ObstacleId::Hill(k)),
                    format!("({}, {}, {}) with s = {:.4}", p[0], p[1], p[2], h.at(b.t).s(p)),
                ));
            }
        }
        for (k, s) in world.spheres.iter().enumerate() {
            if s.at(b.t).distance(p) <= params.margin {
                return Err(SimError::invalid(
                    &format!("{name}.pose"),
                    &format!("a point outside {} by more than the margin (Assumption 2)", ObstacleId::Sphere(k)),
                    format!("({}, {}, {})", p[0], p[1], p[2]),
                ));
            }
        }
    }
    let fast = Fast::new(&fam);
    let strip = depth_strip_fast(&fam, &fast, world.depth, params.samples)?;
    let cons = Constraints::new(&fast, world, params);
    let pi = fam.pi_coefficients();
    if !(pi.p1 > 0.0 && pi.p3 > 0.0 && pi.p1.is_finite() && pi.p3.is_finite()) {
        return Err(SimError::Singular { what: "p1, p3 of Theorem 9 must be > 0".into(), at: format!("{pi:?}") });
    }
    let (t0, z0, zf, depth) = (fam.start.t, fam.start.pose.z, fam.goal.pose.z, world.depth);
    // A candidate is collision-free when no sampled row rejects it and the certification proves it.
    // The printed sign of (6.2.9) is compared as printed: its hills are not certified.
    let hills = !params.printed_sign;
    let mut cache = (false, usize::MAX);
    let mut refute = Refutations::default();
    // `hill_rows_pass`: the hill rows are known to pass (the contour search checked them).
    // (Why a candidate fails is only put into words for the optimum.)
    let mut free = |b4: f64, c4: f64, hill_rows_pass: bool, refute: &mut Refutations| -> Result<(), Failure> {
        let hit =
            if hill_rows_pass { cons.first_sphere_hit(b4, c4, &mut cache) } else { cons.first_hit(b4, c4, &mut cache) };
        if let Some(hit) = hit {
            return Err(Failure::Sample(hit));
        }
        if !pruned {
            *refute = Refutations::default();
        }
        // The contour search has tried the hints already (`hill_rows_pass`).
        let try_hints = !hill_rows_pass;
        match certify_world_hinted(&fast, b4, c4, world, params.margin, t0, hills, SEARCH_SEGMENTS, refute, try_hints) {
            None => Ok(()),
            Some((id, v)) => Err(Failure::Certification(id, v)),
        }
    };
    let in_water = |c4: f64| {
        strip.contains(c4) && {
            let (lo, hi) = fast.depth_range(c4, t0, z0, zf);
            lo >= 0.0 && hi <= depth
        }
    };
    let (b_opt, c_opt) = pi.optimum();
    let first = free(b_opt, c_opt, false, &mut refute);
    let why_not_optimal = match &first {
        Ok(()) if in_water(c_opt) => {
            let reason = "the optimum (6.2.13) is collision-free and inside the depth strip (6.2.10)".to_string();
            return Ok(Plan::from_family_with_pi(
                fam,
                pi,
                b_opt,
                c_opt,
                PlanKind::Optimal,
                reason,
                strip,
                params.roll_gain,
            ));
        }
        Ok(()) => format!("the optimum leaves the depth strip [{:.6e}, {:.6e}]", strip.lo, strip.hi),
        Err(hit) => format!("the optimum collides with {hit}"),
    };
    let mut free_outside_strip = first.is_ok();
    let (sp1, sp3) = (pi.p1.sqrt(), pi.p3.sqrt());
    // Contours below these levels hold no collision-free point (rows) / no point in the strip.
    let strip_bound = {
        let d = (strip.lo - c_opt).max(c_opt - strip.hi).max(0.0);
        pi.p3 * d * d
    };
    let mut envelope = Envelope::default();
    let mut skip_below = if !pruned {
        f64::NEG_INFINITY
    } else if first.is_ok() {
        strip_bound
    } else {
        let mut rows: Vec<Parabola> = cons
            .hills
            .iter()
            .map(|r| Parabola::of_row(r, b_opt, c_opt, sp1, sp3))
            .filter(|p| p.c0 < 0.0 && p.a2.is_finite() && p.b0.is_finite())
            .collect();
        // The minimum of B² + min(0, U(B))² is at most its value U(0)² at B = 0 (U(0) ≤ 0 when
        // the rows reject the optimum), so it lies within |B| ≤ |U(0)|.
        let u0 = rows.iter().map(|p| p.eval(0.0)).fold(f64::INFINITY, f64::min);
        let b_max = if u0 < 0.0 { 1.25 * -u0 } else { 0.0 };
        // A row that is ≥ 0 all over [−b_max, b_max] never takes min(0, U) below 0 there, which
        // is all the bound uses: left out.
        rows.retain(|p| p.eval(p.b0.clamp(-b_max, b_max)) < 0.0);
        // Refining pays only while a contour level lies between the bound and the value seen.
        let enough = |lb: f64, seen: f64| next_contour_level(lb, params) >= seen;
        envelope = envelope_lower_bound(rows, b_max, enough);
        envelope.bound()
    };
    skip_below *= 1.0 - 1e-6; // rounding in the bound
    let step = std::f64::consts::TAU / params.angle_steps as f64;
    let angles = contour_angles(params.angle_steps);
    let mut id = 0.0;
    let mut skipped = 0usize;
    let (mut hints, mut last) = (vec![usize::MAX; angles.len()], usize::MAX);
    let mut ranges = Vec::new();
    for i in 1..=params.max_rings {
        let doublings = (i - 1).checked_div(params.doubling_rings).map_or(0, |d| d.min(1000));
        id += params.delta * 2f64.powi(doublings as i32);
        if id < skip_below {
            skipped += 1;
            continue;
        }
        let (rb, rc) = ((id / pi.p1).sqrt(), (id / pi.p3).sqrt());
        // Only the angles where the contour can meet a point that passes the rows (all of them
        // when the optimum passes the rows and no envelope was needed).
        if envelope.ivs.is_empty() {
            ranges.clear();
            ranges.push((0, angles.len()));
        } else {
            envelope.candidate_angles(id, step, angles.len(), &mut ranges);
        }
        for j in ranges.iter().flat_map(|&(j0, j1)| j0..j1) {
            let (sa, ca) = angles[j];
            let (b4, c4) = (b_opt + rb * ca, c_opt + rc * sa);
            if free_outside_strip && !strip.contains(c4) {
                continue;
            }
            // Cheapest first: two rows, then the points where recent candidates failed the
            // certification (a sound rejection: see `certify_world_hinted`), then every row.
            if cons.hinted_hill_rejects(b4, c4, &mut hints[j], &mut last) {
                continue;
            }
            if pruned
                && refutation(&fast, &Candidate::new(&fast, b4, c4), world, params.margin, t0, hills, &refute).is_some()
            {
                continue;
            }
            if cons.scanned_hill_rejects(b4, c4, &mut hints[j], &mut last) {
                continue;
            }
            if free(b4, c4, true, &mut refute).is_err() {
                continue;
            }
            if !in_water(c4) {
                if !free_outside_strip {
                    free_outside_strip = true;
                    if pruned {
                        skip_below = skip_below.max(strip_bound * (1.0 - 1e-6));
                    }
                }
                continue;
            }
            let kind = if free_outside_strip { PlanKind::DepthAdjusted } else { PlanKind::Suboptimal };
            let reason = format!(
                "{why_not_optimal}; first {} point on contour i = {i} (J = J* + {id:.4e} m³), α = {:.1}° \
                 ({skipped} contours skipped by the bound)",
                if free_outside_strip { "collision-free point inside the depth strip" } else { "collision-free" },
                j as f64 * step.to_degrees()
            );
            return Ok(Plan::from_family_with_pi(fam, pi, b4, c4, kind, reason, strip, params.roll_gain));
        }
    }
    Err(SimError::NoSolution(format!(
        "{why_not_optimal}; no certified collision-free point inside the depth strip within {} contours \
         (J up to J* + {id:.4e} m³); a boundary point close to an obstacle with its velocity pointing into it \
         cannot be cleared by any (b4, c4)",
        params.max_rings
    )))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::math::ode::Rk4;
    use crate::sim::model::auv_kinematics::kinematics;
    use crate::sim::world::Hill;

    fn table_6_1_world() -> World {
        World { depth: 100.0, hills: vec![Hill::new(50.0, 50.0, 36.0, 4.0, 2.0)], spheres: vec![] }
    }

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    #[test]
    fn table_6_1_initial_plan_reproduces_the_text() {
        let fam = Family::new(&Boundary::table_6_1_start(), &Boundary::table_6_1_goal(), PitchSign::NoseDown).unwrap();
        let (b4, c4) = fam.pi_coefficients().optimum();
        eprintln!("b4* = {b4:.6e}, c4* = {c4:.6e}");
        assert!(rel(b4, 3.21702e-6) < 5e-5, "{b4:e}");
        assert!(rel(c4, -1.06164e-4) < 5e-5, "{c4:e}");
        // The initial plan knows no obstacle: it is the optimum.
        let empty = World { hills: vec![], ..table_6_1_world() };
        let p =
            plan(&Boundary::table_6_1_start(), &Boundary::table_6_1_goal(), &empty, &AuvPlanParams::default()).unwrap();
        assert_eq!(p.kind, PlanKind::Optimal);
        assert_eq!((p.b4, p.c4), (b4, c4));
        assert!(p.cost >= 0.0 && (p.cost - p.pi.min_value()).abs() < 1e-9 * p.pi.p5.abs().max(1.0));
    }

    /// Integrates (6.1.1)–(6.1.2) under the reference controls from the plan's start pose.
    fn drive(p: &Plan, dt: f64) -> f64 {
        let steps = ((p.tf() - p.t0()) / dt).round() as usize;
        let mut q = p.pose(p.t0()).unwrap().to_array();
        let mut rk = Rk4::new(6);
        let pitch = p.family.pitch;
        let mut f = |t: f64, x: &[f64], dx: &mut [f64]| {
            let c = p.controls(t).unwrap();
            let qd = kinematics(&[x[0], x[1], x[2], x[3], x[4], x[5]], &c, pitch).unwrap();
            dx.copy_from_slice(&qd);
        };
        let mut worst: f64 = 0.0;
        for k in 0..steps {
            let t = p.t0() + k as f64 * dt;
            rk.step(&mut f, t, &mut q, dt);
            let want = p.pose(t + dt).unwrap().to_array();
            for i in 0..6 {
                worst = worst.max((q[i] - want[i]).abs());
            }
        }
        worst
    }

    #[test]
    fn reference_controls_drive_the_kinematics_along_the_plan() {
        for pitch in PitchSign::ALL {
            let params = AuvPlanParams { pitch, ..AuvPlanParams::default() };
            let w = table_6_1_world();
            let p = plan(&Boundary::table_6_1_start(), &Boundary::table_6_1_goal(), &w, &params).unwrap();
            let e = drive(&p, 1e-3);
            eprintln!("{pitch}: max pose error along the plan at dt = 1e-3: {e:.3e}");
            assert!(e < 1e-9, "{pitch}: {e:e}");
            // The plan meets its boundary conditions.
            let end = p.pose(p.tf()).unwrap();
            let g = Boundary::table_6_1_goal().pose;
            for (a, b) in [(end.x, g.x), (end.y, g.y), (end.z, g.z), (end.theta, g.theta), (end.psi, g.psi)] {
                assert!((a - b).abs() < 1e-9, "{a} vs {b}");
            }
            assert!((p.controls(p.t0()).unwrap().v - 5.0).abs() < 1e-12);
            assert!((p.controls(p.tf()).unwrap().v - 4.0).abs() < 1e-12);
        }
    }

    /// Dense check, independent of the planner's samples: the smallest `s` over every hill while the
    /// path is in the water column, and the depth range.
    fn dense_check(p: &Plan, w: &World, n: usize) -> (f64, f64, f64) {
        let (mut smin, mut zmin, mut zmax) = (f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY);
        for j in 0..=n {
            let t = p.t0() + (p.tf() - p.t0()) * j as f64 / n as f64;
            let q = p.position(t);
            zmin = zmin.min(q[2]);
            zmax = zmax.max(q[2]);
            for h in &w.hills {
                smin = smin.min(h.at(t).s(q));
            }
        }
        (smin, zmin, zmax)
    }

    #[test]
    fn table_6_1_replan_avoids_the_hill() {
        let w = table_6_1_world();
        let params = AuvPlanParams::default();
        let p0 = plan(
            &Boundary::table_6_1_start(),
            &Boundary::table_6_1_goal(),
            &World { hills: vec![], ..w.clone() },
            &params,
        )
        .unwrap();
        // The initial plan passes through the hill (Fig. 6.5).
        let hit = p0.first_collision(&w, &params);
        assert!(hit.is_some());
        // When does the sensing sphere R_s = 20 first reach the hill, on a 1 s grid?
        let sensed = (0..40).find(|&k| w.clearance(p0.position(k as f64), k as f64) <= 20.0);
        eprintln!("initial plan hits {hit:?}; the hill is within R_s = 20 m from t = {sensed:?} s");
        let start = p0.boundary_at(11.0).unwrap();
        for printed_sign in [false, true] {
            let pr = AuvPlanParams { printed_sign, ..params };
            let p = plan(&start, &Boundary::table_6_1_goal(), &w, &pr).unwrap();
            let (smin, zmin, zmax) = dense_check(&p, &w, 20_000);
            eprintln!(
                "replan at 11 s, printed_sign = {printed_sign}: b4 = {:.5e}, c4 = {:.5e} ({}; {}), J = {:.4e}, \
                 min s = {smin:.4}, z in [{zmin:.3}, {zmax:.3}] (text: b4 = 9.4517e-6, c4 = -7.5544e-4)",
                p.b4,
                p.c4,
                p.kind.as_str(),
                p.reason,
                p.cost
            );
            if !printed_sign {
                assert_ne!(p.kind, PlanKind::Optimal);
                assert!(smin > 0.0, "{smin}");
                assert!(zmin >= 0.0 && zmax <= w.depth);
            }
        }
    }

    /// Fig. 6.4's parabola boundary says what the planner's sampled (6.2.9) says: at the 11 s
    /// replan of Table 6.1, points just above B(b4) are rejected by the hill and points just below
    /// pass; the optimum lies in the forbidden region (so the plan is not optimal) and the chosen
    /// point lies outside it.
    #[test]
    fn hill_boundary_separates_rejected_from_free_points() {
        let w = table_6_1_world();
        let params = AuvPlanParams::default();
        let empty = World { hills: vec![], ..w.clone() };
        let p0 = plan(&Boundary::table_6_1_start(), &Boundary::table_6_1_goal(), &empty, &params).unwrap();
        let start = p0.boundary_at(11.0).unwrap();
        let p = plan(&start, &Boundary::table_6_1_goal(), &w, &params).unwrap();
        let fam = &p.family;
        let fast = Fast::new(fam);
        let cons = Constraints::new(&fast, &w, &params);
        let (bo, co) = p.pi.optimum();
        let span = 4.0 * (p.b4 - bo).abs().max(1e-7);
        let b4s: Vec<f64> = (0..=40).map(|i| bo - span + 2.0 * span * i as f64 / 40.0).collect();
        let bound = hill_forbidden_boundary(fam, &w.hills[0], w.depth, &params, &b4s);
        let mut checked = 0;
        for (&b4, &c) in b4s.iter().zip(&bound) {
            if !c.is_finite() {
                continue;
            }
            let eps = 1e-9 * c.abs().max(1e-6);
            assert!(cons.first_hit(b4, c + eps, &mut (false, usize::MAX)).is_some(), "b4 = {b4:e}: above");
            assert!(cons.first_hit(b4, c - eps, &mut (false, usize::MAX)).is_none(), "b4 = {b4:e}: below");
            checked += 1;
        }
        assert!(checked > 20, "{checked}");
        let at = |b4: f64| hill_forbidden_boundary(fam, &w.hills[0], w.depth, &params, &[b4])[0];
        assert!(co >= at(bo), "the optimum is free, yet the plan is {}", p.kind.as_str());
        assert!(p.c4 < at(p.b4), "the chosen point is forbidden");
    }

    /// A sphere's region in the (b4, c4) plane says what the planner's sampled sphere rows say:
    /// inside each interval rejected, just outside free (a sphere on the straight path of
    /// Table 6.1, whose optimum it therefore blocks).
    #[test]
    fn sphere_intervals_separate_rejected_from_free_points() {
        let sphere = Sphere { center: [50.0, 50.0, 50.0], radius: 5.0, velocity: [0.0; 3] };
        let w = World { depth: 100.0, hills: vec![], spheres: vec![sphere] };
        let params = AuvPlanParams::default();
        let fam = Family::new(&Boundary::table_6_1_start(), &Boundary::table_6_1_goal(), PitchSign::NoseDown).unwrap();
        let cons = Constraints::new(&Fast::new(&fam), &w, &params);
        let (bo, co) = fam.pi_coefficients().optimum();
        let b4s: Vec<f64> = (0..=40).map(|i| bo * (0.5 + i as f64 / 40.0)).collect();
        let ivs = sphere_forbidden_intervals(&fam, &sphere, w.depth, &params, &b4s);
        let mut checked = 0;
        for (&b4, iv) in b4s.iter().zip(&ivs) {
            for &(lo, hi) in iv {
                let eps = 1e-9 * lo.abs().max(hi.abs()).max(1e-6);
                let mid = 0.5 * (lo + hi);
                assert!(cons.first_hit(b4, mid, &mut (false, usize::MAX)).is_some(), "b4 = {b4:e}: inside");
                assert!(cons.first_hit(b4, hi + eps, &mut (false, usize::MAX)).is_none(), "b4 = {b4:e}: above");
                assert!(cons.first_hit(b4, lo - eps, &mut (false, usize::MAX)).is_none(), "b4 = {b4:e}: below");
                checked += 1;
            }
        }
        assert!(checked > 20, "{checked}");
        let at = sphere_forbidden_intervals(&fam, &sphere, w.depth, &params, &[bo]);
        assert!(at[0].iter().any(|&(lo, hi)| lo <= co && co <= hi), "the optimum passes through the sphere");
    }

    #[test]
    fn assumption_violations_are_errors() {
        let w = table_6_1_world();
        let pr = AuvPlanParams::default();
        let (s, g) = (Boundary::table_6_1_start(), Boundary::table_6_1_goal());
        let field = |r: Result<Plan, SimError>| match r {
            Err(SimError::InvalidParameter { name, .. }) => name,
            Err(e) => format!("{e}"),
            Ok(_) => "ok".into(),
        };
        let mut g2 = g;
        g2.pose.x = 10.0;
        assert_eq!(field(plan(&s, &g2, &w, &pr)), "goal.x");
        let mut s2 = s;
        s2.pose.psi = std::f64::consts::FRAC_PI_2;
        assert_eq!(field(plan(&s2, &g, &w, &pr)), "start.psi");
        s2.pose.psi = -2.0;
        assert_eq!(field(plan(&s2, &g, &w, &pr)), "start.psi");
        let mut s3 = s;
        s3.pose.theta = std::f64::consts::FRAC_PI_2;
        assert_eq!(field(plan(&s3, &g, &w, &pr)), "start.theta");
        let mut g3 = g;
        g3.pose = AuvPose { x: 50.0, y: 50.0, z: 40.0, ..g.pose };
        assert_eq!(field(plan(&s, &g3, &w, &pr)), "goal.pose");
        let mut g4 = g;
        g4.t = 0.0;
        assert_eq!(field(plan(&s, &g4, &w, &pr)), "goal.t");
        // A start on the surface heading up: empty depth strip.
        let mut s4 = s;
        s4.pose.z = 0.0;
        s4.pose.theta = -std::f64::consts::FRAC_PI_6; // heading up (ż < 0 under nose-down)
        match plan(&s4, &g, &w, &pr) {
            Err(SimError::NoSolution(m)) => assert!(m.contains("depth strip"), "{m}"),
            other => panic!("{other:?}"),
        }
        // Under the nose-down sign θ0 = π/6 dives: from the surface that is fine.
        assert!(plan(&AuvPose { z: 0.0, ..s.pose }.into_start(), &g, &w, &pr).is_ok());
        // Too slow to cover x: x(t) not increasing.
        let mut g5 = g;
        g5.pose.x = 11.0;
        assert!(matches!(plan(&s, &g5, &w, &pr), Err(SimError::NoSolution(_))));
        let bad = AuvPlanParams { delta: 0.0, ..pr };
        assert_eq!(field(plan(&s, &g, &w, &bad)), "delta");
        let bw = World { hills: vec![Hill::new(50.0, 50.0, 36.0, 0.0, 2.0)], ..w.clone() };
        assert_eq!(field(plan(&s, &g, &bw, &pr)), "hills.0.m");
    }

    impl AuvPose {
        fn into_start(self) -> Boundary {
            Boundary { pose: AuvPose { theta: std::f64::consts::FRAC_PI_6, ..self }, ..Boundary::table_6_1_start() }
        }
    }

    /// The pruned search (contours and angles skipped by the envelope bound, refutation hints)
    /// returns the plans of the plain search that tries every angle of every contour in order,
    /// bit for bit, on random layouts of hills and spheres, from Table 6.1's start and from states
    /// along its plan (replans).
    #[test]
    fn pruned_search_finds_the_plans_of_the_plain_search() {
        let (s0, g) = (Boundary::table_6_1_start(), Boundary::table_6_1_goal());
        let pr = AuvPlanParams::default();
        let empty = World { depth: 100.0, hills: vec![], spheres: vec![] };
        let straight = plan(&s0, &g, &empty, &pr).unwrap();
        let mut rng = crate::sim::math::rng::Rng::new(0x005E_ED0F_C0A5);
        let (mut compared, mut searched, mut failed) = (0, 0, 0);
        while compared < 300 {
            let start =
                if rng.uniform(0.0, 1.0) < 0.5 { s0 } else { straight.boundary_at(rng.uniform(0.0, 25.0)).unwrap() };
            let hills: Vec<Hill> = (0..1 + (rng.uniform(0.0, 4.0) as usize).min(3))
                .map(|_| {
                    // Near the straight path, so that most layouts block the optimum.
                    let x = rng.uniform(20.0, 85.0);
                    let y = x + rng.uniform(-20.0, 20.0);
                    Hill::new(x, y, rng.uniform(20.0, 90.0), rng.uniform(1.0, 5.0), rng.uniform(1.0, 4.0))
                })
                .collect();
            let spheres: Vec<Sphere> = (0..(rng.uniform(0.0, 2.0) as usize))
                .map(|_| Sphere {
                    center: [rng.uniform(30.0, 80.0), rng.uniform(30.0, 80.0), rng.uniform(20.0, 80.0)],
                    radius: rng.uniform(2.0, 8.0),
                    velocity: [0.0; 3],
                })
                .collect();
            let w = World { depth: 100.0, hills, spheres };
            let (a, b) = (search(&start, &g, &w, &pr, true), search(&start, &g, &w, &pr, false));
            match (&a, &b) {
                (Ok(a), Ok(b)) => {
                    assert_eq!(
                        (a.b4.to_bits(), a.c4.to_bits(), a.kind),
                        (b.b4.to_bits(), b.c4.to_bits(), b.kind),
                        "{w:?}\n{}\n{}",
                        a.reason,
                        b.reason
                    );
                    searched += usize::from(a.kind != PlanKind::Optimal);
                }
                (Err(_), Err(_)) => failed += 1,
                _ => panic!(
                    "{w:?}: pruned {:?} vs plain {:?}",
                    a.as_ref().map(|p| &p.reason),
                    b.as_ref().map(|p| &p.reason)
                ),
            }
            compared += 1;
        }
        eprintln!("{compared} layouts: {searched} searched contours, {failed} failed both ways");
        assert!(searched >= 100, "only {searched} layouts needed the contour search");
    }

    #[test]
    fn a_hill_between_the_samples_is_caught_by_the_certification() {
        // A narrow hill (1.2 m wide at the seabed along x) that the optimum crosses between two of
        // 8 samples: the samples see nothing, the certification must.
        let (s, g) = (Boundary::table_6_1_start(), Boundary::table_6_1_goal());
        let pr = AuvPlanParams { samples: 8, ..AuvPlanParams::default() };
        let p0 = plan(&s, &g, &World { hills: vec![], ..table_6_1_world() }, &pr).unwrap();
        let t_mid = 0.5 * (20.0 + 25.0); // between the samples at 20 s and 25 s
        let q = p0.position(t_mid);
        let w = World { depth: 100.0, hills: vec![Hill::new(q[0], q[1], q[2] - 5.0, 0.1, 2.0)], spheres: vec![] };
        let c = Constraints::new(&Fast::new(&p0.family), &w, &pr);
        assert!(c.first_hit(p0.b4, p0.c4, &mut (false, usize::MAX)).is_none(), "the samples see the hill");
        let hit = p0.collision(&w, pr.margin, 0.0).expect("the certification sees it");
        assert!(hit.certain && (hit.t - t_mid).abs() < 1.0, "{hit:?}");
        let p = plan(&s, &g, &w, &pr).unwrap();
        assert_ne!(p.kind, PlanKind::Optimal);
        let (smin, zmin, zmax) = dense_check(&p, &w, 200_000);
        assert!(smin > pr.margin, "{smin}");
        assert!(zmin >= 0.0 && zmax <= w.depth);
        let (lo, hi) = p.depth_range(0.0);
        assert!((lo - zmin).abs() < 1e-6 && (hi - zmax).abs() < 1e-6, "{lo} {hi} vs {zmin} {zmax}");
    }

    mod property {
        use super::*;
        use proptest::prelude::*;

        fn hill() -> impl Strategy<Value = Hill> {
            (15.0..85.0f64, 0.0..100.0f64, 20.0..95.0f64, 1.0..5.0f64, 1.0..4.0f64)
                .prop_map(|(xp, yp, zp, m, n)| Hill::new(xp, yp, zp, m, n))
        }

        proptest! {
            #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

            /// Theorem 10: with the boundary points outside every hill (Assumption 2) a
            /// collision-free plan inside the water is found.
            #[test]
            fn a_collision_free_plan_is_found(hills in proptest::collection::vec(hill(), 1..5)) {
                let (s, g) = (Boundary::table_6_1_start(), Boundary::table_6_1_goal());
                let w = World { depth: 100.0, hills, spheres: vec![] };
                let pr = AuvPlanParams::default();
                // Assumption 2 with room: s > margin + 10 m at both ends (see the module docs: a
                // boundary point close to a hill with its velocity into it has no solution, and
                // one a few metres away needs detours so far out (J = J* + 1e15) that a sampled
                // collision check cannot certify them).
                let ok = [s, g].iter().all(|b| w.hills.iter().all(|h| h.s(b.pose.position()) > pr.margin + 10.0));
                prop_assume!(ok);
                let p = plan(&s, &g, &w, &pr).map_err(|e| TestCaseError::fail(format!("{e}")))?;
                let (smin, zmin, zmax) = dense_check(&p, &w, 4000);
                prop_assert!(smin > 0.0, "min s = {} ({})", smin, p.reason);
                prop_assert!(zmin >= 0.0 && zmax <= w.depth, "z in [{}, {}]", zmin, zmax);
            }
        }
    }
}
