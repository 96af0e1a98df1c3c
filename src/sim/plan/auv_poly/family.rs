//! The two-parameter family (6.2.2)–(6.2.3) between two boundary conditions, in closed form, and
//! the coefficients p1..p5 of its performance index (6.2.12)–(6.2.14) (Theorem 9), exact.

use super::boundary::Boundary;
use crate::sim::math::poly::Poly;
use crate::sim::model::auv_kinematics::{PitchSign, PITCH_GUARD};
use crate::sim::SimError;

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
