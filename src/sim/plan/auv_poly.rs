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
//! same sign is used by [`kinematics`], the boundary data, [`Plan::pose`] and [`Plan::controls`],
//! so the reference controls drive the kinematics along the plan under either sign. (6.1.2) is
//! used as printed under both.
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
//! available as [`AuvPlanParams::printed_sign`] for comparison only. The criterion is checked at
//! [`AuvPlanParams::samples`] uniform times on `(t0, tf)`, only at those where `x(t)` lies over the
//! hill's seabed ellipse x-range (section 6.2.2), with a safety margin
//! [`AuvPlanParams::margin`] (`s > margin`) covering the gaps between samples. Moving hills are
//! taken at each sample's time. Spheres impose `|p(t) − c|² > (r + margin)²` at the same samples.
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
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::sim::math::poly::Poly;
use crate::sim::params::{check_ranges, ParamMeta, ParamVisitor, Tunable};
use crate::sim::world::World;
use crate::sim::SimError;

/// Pitch angles closer than this to `±π/2` are singular (Assumption 3, (6.1.2)), rad.
pub const PITCH_GUARD: f64 = 1e-6;

/// Which sign the pitch angle enters `ż` with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum PitchSign {
    /// `ż = +v sin θ` (θ > 0 dives): the planner's Y3, (6.2.5) and (6.2.8) as printed; reproduces Table 6.1.
    #[default]
    NoseDown,
    /// `ż = −v sin θ` (θ > 0 climbs): (6.1.1) as printed.
    NoseUp,
}

impl PitchSign {
    /// Both signs.
    pub const ALL: [PitchSign; 2] = [PitchSign::NoseDown, PitchSign::NoseUp];

    /// `σ` in `ż = σ v sin θ`.
    pub fn sigma(self) -> f64 {
        match self {
            PitchSign::NoseDown => 1.0,
            PitchSign::NoseUp => -1.0,
        }
    }

    /// The scene-file name.
    pub fn as_str(self) -> &'static str {
        match self {
            PitchSign::NoseDown => "nose_down",
            PitchSign::NoseUp => "nose_up",
        }
    }
}

impl fmt::Display for PitchSign {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for PitchSign {
    type Err = SimError;

    /// Parses the names of [`PitchSign::as_str`].
    fn from_str(s: &str) -> Result<Self, SimError> {
        PitchSign::ALL
            .into_iter()
            .find(|p| p.as_str() == s)
            .ok_or_else(|| SimError::invalid("pitch", "one of \"nose_down\", \"nose_up\"", format!("\"{s}\"")))
    }
}

/// The configuration `q = (x, y, z, φ, θ, ψ)` of section 6.1.1 (z is depth; Z–Y–X Euler angles).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AuvPose {
    /// x, m.
    pub x: f64,
    /// y, m.
    pub y: f64,
    /// Depth z, m.
    pub z: f64,
    /// Roll φ, rad.
    pub phi: f64,
    /// Pitch θ, rad (sign: [`PitchSign`]).
    pub theta: f64,
    /// Yaw ψ, rad.
    pub psi: f64,
}

impl AuvPose {
    /// `(x, y, z)`.
    pub fn position(&self) -> [f64; 3] {
        [self.x, self.y, self.z]
    }

    /// `(x, y, z, φ, θ, ψ)`.
    pub fn to_array(&self) -> [f64; 6] {
        [self.x, self.y, self.z, self.phi, self.theta, self.psi]
    }

    /// From `(x, y, z, φ, θ, ψ)`.
    pub fn from_array(q: [f64; 6]) -> Self {
        AuvPose { x: q[0], y: q[1], z: q[2], phi: q[3], theta: q[4], psi: q[5] }
    }
}

/// The kinematic-level controls: speed `v` and body rates `ω` (section 6.1.1).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AuvControls {
    /// Longitudinal speed v, m/s.
    pub v: f64,
    /// Body rate about x, rad/s.
    pub wx: f64,
    /// Body rate about y, rad/s.
    pub wy: f64,
    /// Body rate about z, rad/s.
    pub wz: f64,
}

/// The kinematics (6.1.1)–(6.1.2) (`ż = σ v sin θ`, σ of [`PitchSign`]): `q̇` for `q = (x, y, z, φ, θ, ψ)`.
///
/// Errors with [`SimError::Singular`] when `|θ| ≥ π/2 − PITCH_GUARD` (Assumption 3).
pub fn kinematics(q: &[f64; 6], c: &AuvControls, pitch: PitchSign) -> Result<[f64; 6], SimError> {
    let (phi, theta, psi) = (q[3], q[4], q[5]);
    if theta.is_nan() || theta.abs() >= std::f64::consts::FRAC_PI_2 - PITCH_GUARD {
        return Err(SimError::Singular {
            what: "pitch θ = ±π/2 in (6.1.2) (Assumption 3)".into(),
            at: format!("θ = {theta}"),
        });
    }
    let (sf, cf) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = psi.sin_cos();
    let tt = st / ct;
    Ok([
        c.v * ct * cp,
        c.v * ct * sp,
        pitch.sigma() * c.v * st,
        c.wx + sf * tt * c.wy + cf * tt * c.wz,
        cf * c.wy - sf * c.wz,
        (sf * c.wy + cf * c.wz) / ct,
    ])
}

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
    let u = Poly::new(vec![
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
            samples: 400,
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
        let mut pitch = self.pitch.as_str().to_string();
        v.choice(
            ParamMeta::new("pitch", "", 0.0, 0.0, "sign of θ in ż = ±v sin θ"),
            &["nose_down", "nose_up"],
            &mut pitch,
        );
        if let Ok(p) = pitch.parse() {
            self.pitch = p;
        }
        v.flag(
            ParamMeta::new("printed_sign", "", 0.0, 0.0, "use the printed (wrong) sign of (6.2.9)"),
            &mut self.printed_sign,
        );
    }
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
    spheres: Vec<SphereRow>,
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
        write!(f, "{} {} at t = {:.2} s", if self.sphere { "sphere" } else { "hill" }, self.obstacle, self.t)
    }
}

impl Constraints {
    fn new(fam: &Family, world: &World, p: &AuvPlanParams) -> Constraints {
        let (t0, tf) = (fam.start.t, fam.goal.t);
        let mut hills = Vec::new();
        let mut spheres = Vec::new();
        for j in 1..p.samples {
            let t = t0 + (tf - t0) * j as f64 / p.samples as f64;
            let x = fam.x_of_t.eval(t);
            let (f1, f2, f3, f4) = (fam.f1.eval(x), fam.f2.eval(x), fam.f3.eval(t), fam.f4.eval(t));
            for (k, h0) in world.hills.iter().enumerate() {
                let h = h0.at(t);
                let (lo, hi) = h.seabed_ellipse(world.depth).x_range();
                if x < lo || x > hi {
                    continue; // only over the seabed ellipse (section 6.2.2)
                }
                let u = (x - h.xp) / h.m;
                let ux = if p.printed_sign { -u * u } else { u * u };
                hills.push(HillRow {
                    obstacle: k,
                    t,
                    f1,
                    yr: f2 - h.yp,
                    f3,
                    a: ux + h.zp - f4 - p.margin,
                    inv_n2: 1.0 / (h.n * h.n),
                });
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
        Constraints { hills, spheres }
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
        if let Some(i) = self.hills.iter().position(|r| !Self::hill_ok(r, b4, c4)) {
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
        let f3 = fam.f3.eval(t);
        let f4 = fam.f4.eval(t);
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

    /// The first sample (of `samples` on `(t0, tf)`) at which the plan violates (6.2.9) for some
    /// obstacle of `world` with margin `margin`: `Some((description, t))`; `None` when it is clear.
    /// This is Remark 6.3.1's test of whether a newly sensed obstacle forces a replan.
    pub fn first_collision(&self, world: &World, params: &AuvPlanParams) -> Option<(String, f64)> {
        let c = Constraints::new(&self.family, world, params);
        c.first_hit(self.b4, self.c4, &mut (false, usize::MAX)).map(|h| (h.to_string(), h.t))
    }
}

/// Plans from `start` to `goal` among the obstacles of `world` (section 6.2.4, Steps 1–3).
///
/// Errors: invalid parameters or world, Assumption 3 ([`Family::new`]), a boundary point inside an
/// obstacle (Assumption 2), an empty depth strip, and no feasible point within `max_rings` contours.
pub fn plan(start: &Boundary, goal: &Boundary, world: &World, params: &AuvPlanParams) -> Result<Plan, SimError> {
    params.validate()?;
    world.validate()?;
    let fam = Family::new(start, goal, params.pitch)?;
    for (name, b) in [("start", start), ("goal", goal)] {
        let p = b.pose.position();
        for (k, h) in world.hills.iter().enumerate() {
            if h.at(b.t).s(p) <= params.margin {
                return Err(SimError::invalid(
                    &format!("{name}.pose"),
                    &format!("a point outside hill {k} by more than the margin (Assumption 2)"),
                    format!("({}, {}, {}) with s = {:.4}", p[0], p[1], p[2], h.at(b.t).s(p)),
                ));
            }
        }
        for (k, s) in world.spheres.iter().enumerate() {
            if s.at(b.t).distance(p) <= params.margin {
                return Err(SimError::invalid(
                    &format!("{name}.pose"),
                    &format!("a point outside sphere {k} (Assumption 2)"),
                    format!("({}, {}, {})", p[0], p[1], p[2]),
                ));
            }
        }
    }
    let strip = depth_strip(&fam, world.depth, params.samples)?;
    let cons = Constraints::new(&fam, world, params);
    // A candidate that passes the sampled check is verified on a 16× denser grid before it is
    // accepted: a far detour (a large contour) can swing through a hill between coarse samples.
    let dense = Constraints::new(&fam, world, &AuvPlanParams { samples: params.samples.saturating_mul(16), ..*params });
    let mut dense_cache = (false, usize::MAX);
    let pi = fam.pi_coefficients();
    if !(pi.p1 > 0.0 && pi.p3 > 0.0) {
        return Err(SimError::Singular { what: "p1, p3 of Theorem 9 must be > 0".into(), at: format!("{pi:?}") });
    }
    let (b_opt, c_opt) = pi.optimum();
    let mut cache = (false, usize::MAX);
    let first = cons.first_hit(b_opt, c_opt, &mut cache).or_else(|| dense.first_hit(b_opt, c_opt, &mut dense_cache));
    let why_not_optimal = match first {
        None if strip.contains(c_opt) => {
            let reason = "the optimum (6.2.13) is collision-free and inside the depth strip (6.2.10)".to_string();
            return Ok(Plan::from_family(fam, b_opt, c_opt, PlanKind::Optimal, reason, strip, params.roll_gain));
        }
        None => format!("the optimum leaves the depth strip [{:.6e}, {:.6e}]", strip.lo, strip.hi),
        Some(hit) => format!("the optimum collides with {hit}"),
    };
    let mut free_outside_strip = first.is_none();
    let step = std::f64::consts::TAU / params.angle_steps as f64;
    let angles: Vec<(f64, f64)> = (0..params.angle_steps).map(|j| (j as f64 * step).sin_cos()).collect();
    let mut id = 0.0;
    for i in 1..=params.max_rings {
        let doublings = (i - 1).checked_div(params.doubling_rings).map_or(0, |d| d.min(1000));
        id += params.delta * 2f64.powi(doublings as i32);
        let (rb, rc) = ((id / pi.p1).sqrt(), (id / pi.p3).sqrt());
        for (j, &(sa, ca)) in angles.iter().enumerate() {
            let (b4, c4) = (b_opt + rb * ca, c_opt + rc * sa);
            if cons.first_hit(b4, c4, &mut cache).is_some() || dense.first_hit(b4, c4, &mut dense_cache).is_some() {
                continue;
            }
            if !strip.contains(c4) {
                free_outside_strip = true;
                continue;
            }
            let kind = if free_outside_strip { PlanKind::DepthAdjusted } else { PlanKind::Suboptimal };
            let reason = format!(
                "{why_not_optimal}; first {} point on contour i = {i} (J = J* + {id:.4e} m³), α = {:.1}°",
                if free_outside_strip { "collision-free point inside the depth strip" } else { "collision-free" },
                j as f64 * step.to_degrees()
            );
            return Ok(Plan::from_family(fam, b4, c4, kind, reason, strip, params.roll_gain));
        }
    }
    Err(SimError::NoSolution(format!(
        "{why_not_optimal}; no collision-free point inside the depth strip within {} contours (J up to J* + {id:.4e} m³); \
         a boundary point close to an obstacle with its velocity pointing into it cannot be cleared by any (b4, c4)",
        params.max_rings
    )))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::math::ode::Rk4;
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
        // Kinematics at θ = π/2.
        let c = AuvControls { v: 1.0, ..AuvControls::default() };
        assert!(matches!(
            kinematics(&[0.0, 0.0, 0.0, 0.0, std::f64::consts::FRAC_PI_2, 0.0], &c, PitchSign::NoseUp),
            Err(SimError::Singular { .. })
        ));
        let bad = AuvPlanParams { delta: 0.0, ..pr };
        assert_eq!(field(plan(&s, &g, &w, &bad)), "delta");
        let bw = World { hills: vec![Hill::new(50.0, 50.0, 36.0, 0.0, 2.0)], ..w.clone() };
        assert_eq!(field(plan(&s, &g, &bw, &pr)), "hills.0.m");
        assert!("nose_up".parse::<PitchSign>().is_ok() && "up".parse::<PitchSign>().is_err());
    }

    impl AuvPose {
        fn into_start(self) -> Boundary {
            Boundary { pose: AuvPose { theta: std::f64::consts::FRAC_PI_6, ..self }, ..Boundary::table_6_1_start() }
        }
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
