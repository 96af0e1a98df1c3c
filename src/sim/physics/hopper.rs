//! The hopping robot (1.2.3) in flight on rapier: a body and a leg, two rigid bodies joined at
//! the hip by one impulse joint with two free coordinates — a revolute one (the hip angle, about
//! the y axis normal to the plane of motion) and a prismatic one (the leg's length, along the
//! leg) — each driven by a velocity motor. No gravity, no contact: nothing outside acts on the
//! robot, so its angular momentum is conserved, and the body turns only because the leg does.
//! Nothing here integrates (1.2.3): the body's angle comes out of the multibody dynamics.
//!
//! Geometry (the plane x–z, angles about +y, as [`crate::sim::draw::GlyphKind::Hopper`] draws
//! it): the leg points from the hip to the foot along R_y(φ) x̂, φ the leg's angle to the
//! horizontal; the body's angle is ψ (its x axis R_y(ψ) x̂); the hip angle of (1.2.3) is the leg
//! relative to the body, θ = φ − ψ; the leg's length from the hip to the foot is l_u + l_l.
//!
//! * Body: mass `body_mass` M, moment of inertia `body_inertia` I about y, its centre of mass at
//!   the hip.
//! * Leg: mass `foot_mass` m concentrated at the foot (a small ball of radius
//!   [`FOOT_RADIUS`], so that the leg's own inertia is 0.4 m ρ² — 0.2 % of μ (l_u + l_l)² at the
//!   default sizes, the part of the physics (1.2.3) leaves out).
//! * The joint: its frame on the leg at the hip's starting point, x̂ from the foot towards the
//!   hip (the prismatic coordinate is the hip's displacement along the leg), and its angular
//!   coordinate the body's rotation relative to the leg, −(θ − θ₀); the frames are set where
//!   the robot starts, so both coordinates start at zero.
//!
//! **(1.2.3) and a finite body mass.** (1.2.3) holds the hip still: its m is the foot's mass for
//! a body much heavier than the leg. With both masses finite, body and foot turn about their
//! common centre of mass and the angular momentum about it is
//! L = I ψ̇ + (μ (l_u + l_l)² + I_leg) φ̇ with μ = M m / (M + m), the reduced mass; L = 0 gives
//! (1.2.3) with m replaced by μ (and I_leg, the foot ball's, neglected). [`effective_foot_mass`]
//! is the m the ghost uses; [`Ghost`] integrates (1.2.3) along the shape path (θ, l_l) the
//! physical robot actually took, and the tests hold the physics to it.

use glam::{DQuat, DVec3};
use rapier3d_f64::prelude::*;
use serde::{Deserialize, Serialize};

use crate::sim::model::hopping::Hopper;
use crate::sim::params::{check_ranges, ParamMeta, ParamVisitor, Tunable};
use crate::sim::SimError;

/// Radius of the foot ball, m (its inertia is the leg's own).
pub const FOOT_RADIUS: f64 = 0.05;

/// Solver substeps per step of the hopper's world ([`HopperSolver`]).
pub const SUBSTEPS: usize = 4;

/// Gauss–Seidel iterations per substep of the hopper's world ([`HopperSolver`]).
pub const PGS_ITERATIONS: usize = 25;

/// The hopper's masses, lengths and motors (`[hopper]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HopperBody {
    /// Body mass M, kg.
    pub body_mass: f64,
    /// Body moment of inertia I about the axis normal to the plane of motion, kg·m².
    pub body_inertia: f64,
    /// Foot mass m (the leg's mass, concentrated at the foot), kg.
    pub foot_mass: f64,
    /// Upper-leg length l_u, m.
    pub upper_leg: f64,
    /// Largest hip-motor torque, N·m.
    pub hip_torque: f64,
    /// Largest leg-motor force, N.
    pub leg_force: f64,
}

impl Default for HopperBody {
    fn default() -> Self {
        HopperBody {
            body_mass: 10.0,
            body_inertia: 1.0,
            foot_mass: 1.0,
            upper_leg: 0.5,
            hip_torque: 1.0e4,
            leg_force: 1.0e5,
        }
    }
}

impl Tunable for HopperBody {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        v.real(ParamMeta::positive("body_mass", "kg", 0.0, 1e4, "body mass M").labelled("M"), &mut self.body_mass);
        v.real(
            ParamMeta::positive("body_inertia", "kg·m²", 0.0, 1e4, "body moment of inertia I").labelled("I"),
            &mut self.body_inertia,
        );
        v.real(
            ParamMeta::positive("foot_mass", "kg", 0.0, 1e4, "leg mass m, at the foot").labelled("m"),
            &mut self.foot_mass,
        );
        v.real(
            ParamMeta::positive("upper_leg", "m", 0.0, 10.0, "upper-leg length l_u").labelled("l_u"),
            &mut self.upper_leg,
        );
        v.real(ParamMeta::positive("hip_torque", "N·m", 0.0, 1e7, "largest hip torque"), &mut self.hip_torque);
        v.real(ParamMeta::positive("leg_force", "N", 0.0, 1e8, "largest leg force"), &mut self.leg_force);
    }
}

/// The m of (1.2.3) for a body of finite mass: the reduced mass M m / (M + m) (module docs).
pub fn effective_foot_mass(b: &HopperBody) -> f64 {
    b.body_mass * b.foot_mass / (b.body_mass + b.foot_mass)
}

/// The hopper's state as its two bodies give it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HopperMeasurement {
    /// (θ, l_l, φ) of (1.2.3): hip angle, lower-leg length, leg angle.
    pub q: [f64; 3],
    /// The body's angle ψ = φ − θ, rad, unwrapped along the run by the caller.
    pub body_angle: f64,
    /// The angular momentum about the centre of mass, y component, kg·m²/s.
    pub angular_momentum: f64,
    /// The body's own spin I ψ̇ (the momentum the body exchanges with the leg), kg·m²/s.
    pub body_spin: f64,
    /// The hip and the foot (world frame).
    pub hip: DVec3,
    /// The foot.
    pub foot: DVec3,
}

/// The hopper on rapier (module docs).
pub struct PhysicalHopper {
    world: PhysicsWorld,
    body: HopperBody,
    trunk: RigidBodyHandle,
    leg: RigidBodyHandle,
    joint: ImpulseJointHandle,
    theta0: f64,
    length0: f64,
}

impl std::fmt::Debug for PhysicalHopper {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PhysicalHopper").field("body", &self.body).finish_non_exhaustive()
    }
}

/// How the hopper's world is solved: rapier's substeps, Gauss–Seidel iterations per substep,
/// and whether each substep ends with rapier's unbiased ("stabilization") pass.
///
/// The unbiased pass re-solves the joint after the substep's positions are integrated, with the
/// Jacobians built before that: its impulses act through lever arms one substep stale, and
/// each injects angular momentum ∝ the substep's relative displacement (first order in the
/// step; measured on a shape loop at dt = 2 ms, 8 substeps: 9e-6 of the body's spin with the
/// pass, 8e-11 without it, 3e-5 with four such passes). A multibody joint (reduced
/// coordinates) does worse on rapier 0.36: 0.1 of the body's spin. The default, without the
/// pass, is what the scenes use.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HopperSolver {
    /// Substeps per step.
    pub substeps: usize,
    /// Gauss–Seidel iterations per substep.
    pub pgs_iterations: usize,
    /// Run rapier's unbiased pass after each substep (rapier's default; off here, see above).
    pub unbiased_pass: bool,
}

impl Default for HopperSolver {
    fn default() -> Self {
        HopperSolver { substeps: SUBSTEPS, pgs_iterations: PGS_ITERATIONS, unbiased_pass: false }
    }
}

/// Velocity-motor gain (acceleration-based, 1/s): the joints follow their rates like
/// constraints while below the motors' limits.
const MOTOR_GAIN: f64 = 1.0e6;

/// The angle about +y of a rotation's x axis in the x–z plane: R_y(a) x̂ = (cos a, 0, −sin a).
fn angle_about_y(r: DQuat) -> f64 {
    let x = r * DVec3::X;
    (-x.z).atan2(x.x)
}

impl PhysicalHopper {
    /// A hopper at rest with its hip at the origin in state `q0` = (θ, l_l, φ), stepping `dt` s;
    /// an error names the field out of range (`hopper.<field>`, `q0`, `dt`).
    pub fn new(body: &HopperBody, q0: [f64; 3], dt: f64) -> Result<Self, SimError> {
        Self::with_solver(body, q0, dt, HopperSolver::default())
    }

    /// As [`Self::new`], solved as `o` says (the default is [`Self::new`]'s).
    pub fn with_solver(body: &HopperBody, q0: [f64; 3], dt: f64, o: HopperSolver) -> Result<Self, SimError> {
        body.validate("hopper")?;
        if !(dt.is_finite() && dt > 0.0) {
            return Err(SimError::invalid("dt", "a finite step > 0 s", dt));
        }
        if !q0.iter().all(|v| v.is_finite()) || q0[1] < 0.0 {
            return Err(SimError::invalid("q0", "finite (θ, l_l, φ) with a lower leg l_l ≥ 0 m", format!("{q0:?}")));
        }
        let mut world = PhysicsWorld::new();
        world.gravity = DVec3::ZERO;
        world.integration_parameters.dt = dt;
        world.integration_parameters.num_solver_iterations = o.substeps.max(1);
        world.integration_parameters.num_internal_pgs_iterations = o.pgs_iterations.max(1);
        world.integration_parameters.num_internal_stabilization_iterations = usize::from(o.unbiased_pass);
        let [theta0, l0, phi0] = q0;
        let length0 = body.upper_leg + l0;
        let psi0 = phi0 - theta0;
        let leg_rot = DQuat::from_rotation_y(phi0);
        let foot = leg_rot * DVec3::new(length0, 0.0, 0.0);
        let trunk = world.insert_body(
            RigidBodyBuilder::dynamic()
                .pose(Pose::from_parts(DVec3::ZERO, DQuat::from_rotation_y(psi0)))
                .additional_mass_properties(MassProperties::new(
                    DVec3::ZERO,
                    body.body_mass,
                    DVec3::splat(body.body_inertia),
                ))
                .can_sleep(false),
        );
        let foot_inertia = 0.4 * body.foot_mass * FOOT_RADIUS * FOOT_RADIUS;
        let leg = world.insert_body(
            RigidBodyBuilder::dynamic()
                .pose(Pose::from_parts(foot, leg_rot))
                .additional_mass_properties(MassProperties::new(
                    DVec3::ZERO,
                    body.foot_mass,
                    DVec3::splat(foot_inertia),
                ))
                .can_sleep(false),
        );
        // Frame 1 on the leg: at the hip, x̂ from the foot towards the hip (R_y(π) turns the
        // leg's x̂, hip → foot, around). Frame 2 on the body: R_y(π + θ0), so that both
        // coordinates start at zero (module docs).
        let turn = DQuat::from_rotation_y(std::f64::consts::PI);
        let joint = GenericJointBuilder::new(
            JointAxesMask::LIN_Y | JointAxesMask::LIN_Z | JointAxesMask::ANG_X | JointAxesMask::ANG_Z,
        )
        .local_frame1(Pose::from_parts(DVec3::new(-length0, 0.0, 0.0), turn))
        .local_frame2(Pose::from_parts(DVec3::ZERO, DQuat::from_rotation_y(std::f64::consts::PI + theta0)))
        .motor_velocity(JointAxis::LinX, 0.0, MOTOR_GAIN)
        .motor_max_force(JointAxis::LinX, body.leg_force)
        .motor_velocity(JointAxis::AngY, 0.0, MOTOR_GAIN)
        .motor_max_force(JointAxis::AngY, body.hip_torque)
        .contacts_enabled(false)
        .build();
        let joint = world.insert_impulse_joint(leg, trunk, joint);
        Ok(PhysicalHopper { world, body: body.clone(), trunk, leg, joint, theta0, length0 })
    }

    /// Sets the motors to the rates (θ̇, l̇_l) = (v₁, v₂) of (1.2.3) and advances one step.
    pub fn step(&mut self, v: [f64; 2]) {
        if let Some(j) = self.world.impulse_joints.get_mut(self.joint, false).map(|j| &mut j.data) {
            // The prismatic coordinate moves the hip away from the foot: l̇_l = v₂; the angular
            // one is −(θ − θ₀): −v₁.
            j.set_motor_velocity(JointAxis::LinX, v[1], MOTOR_GAIN);
            j.set_motor_velocity(JointAxis::AngY, -v[0], MOTOR_GAIN);
        }
        self.world.step();
    }

    /// The measured state.
    pub fn measure(&self) -> HopperMeasurement {
        let b = &self.world.bodies[self.trunk];
        let l = &self.world.bodies[self.leg];
        let hip = b.translation();
        let foot = l.translation();
        let r = foot - hip;
        let phi = (-r.z).atan2(r.x);
        let psi = angle_about_y(*b.rotation());
        let (m_b, m_l) = (self.body.body_mass, self.body.foot_mass);
        let c = (hip * m_b + foot * m_l) / (m_b + m_l);
        let cv = (b.linvel() * m_b + l.linvel() * m_l) / (m_b + m_l);
        let foot_inertia = 0.4 * m_l * FOOT_RADIUS * FOOT_RADIUS;
        let spin = self.body.body_inertia * b.angvel().y;
        let momentum = spin
            + foot_inertia * l.angvel().y
            + m_b * (hip - c).cross(b.linvel() - cv).y
            + m_l * (foot - c).cross(l.linvel() - cv).y;
        let theta = wrap(phi - psi);
        HopperMeasurement {
            q: [theta, r.length() - self.body.upper_leg, phi],
            body_angle: psi,
            angular_momentum: momentum,
            body_spin: spin,
            hip,
            foot,
        }
    }

    /// The joint's starting hip angle and leg length (θ₀, l_u + l_l0).
    pub fn start(&self) -> (f64, f64) {
        (self.theta0, self.length0)
    }
}

/// The ideal hopper of (1.2.3) beside the physical one: it integrates φ̇ = I/(I + m(l_u + l_l)²) θ̇
/// along the shape path (θ, l_l) the physical robot took, with m the reduced mass
/// ([`effective_foot_mass`]), one midpoint step per measurement.
#[derive(Debug, Clone)]
pub struct Ghost {
    model: Hopper,
    q: [f64; 3],
}

impl Ghost {
    /// A ghost of `body` starting at the measured state `q0` = (θ, l_l, φ).
    pub fn new(body: &HopperBody, q0: [f64; 3]) -> Result<Self, SimError> {
        let model = Hopper::new(body.body_inertia, effective_foot_mass(body), body.upper_leg)?;
        Ok(Ghost { model, q: q0 })
    }

    /// Follows the shape to the measured (θ, l_l) of `q` and returns the ghost's state; its φ is
    /// (1.2.3)'s prediction, continuous (not wrapped).
    pub fn follow(&mut self, q: [f64; 3]) -> [f64; 3] {
        use crate::sim::model::ControlAffine;
        let d_theta = wrap(q[0] - wrap(self.q[0]));
        let d_l = q[1] - self.q[1];
        let mid = [self.q[0], self.q[1] + 0.5 * d_l, self.q[2]];
        let mut dq = [0.0; 3];
        self.model.rhs(&mid, &[d_theta, d_l], &mut dq);
        self.q = [self.q[0] + d_theta, q[1], self.q[2] + dq[2]];
        self.q
    }
}

/// An angle in (−π, π].
pub fn wrap(a: f64) -> f64 {
    let w = a.rem_euclid(std::f64::consts::TAU);
    if w > std::f64::consts::PI {
        w - std::f64::consts::TAU
    } else {
        w
    }
}

impl HopperBody {
    /// Checks every field against its range, then what the ranges cannot; `prefix` names the
    /// table in errors (`hopper`).
    pub fn validate(&self, prefix: &str) -> Result<(), SimError> {
        if let Some((name, expected, got)) = check_ranges(&mut self.clone()).into_iter().next() {
            return Err(SimError::invalid(&format!("{prefix}.{name}"), &expected, got));
        }
        self.check(prefix)
    }

    /// Checks what the ranges cannot: an upper leg longer than the foot ball; `prefix` names
    /// the table.
    pub fn check(&self, prefix: &str) -> Result<(), SimError> {
        if !(self.upper_leg.is_finite() && self.upper_leg > FOOT_RADIUS) {
            return Err(SimError::invalid(
                &format!("{prefix}.upper_leg"),
                &format!("an upper leg longer than the foot ball's radius {FOOT_RADIUS} m"),
                self.upper_leg,
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT: f64 = 0.002;

    /// What a run gives: the largest |φ − φ_ghost|, |L − L₀| and |I ψ̇| along it, the end state
    /// and the ghost's.
    type Run = (f64, f64, f64, HopperMeasurement, [f64; 3]);

    /// Runs `inputs` (each (v₁, v₂) held for its duration, s) from `q0` at step `dt`.
    fn run_at(body: &HopperBody, q0: [f64; 3], inputs: &[([f64; 2], f64)], dt: f64, o: HopperSolver) -> Run {
        let mut h = PhysicalHopper::with_solver(body, q0, dt, o).unwrap();
        let m0 = h.measure();
        let mut ghost = Ghost::new(body, m0.q).unwrap();
        let (mut angle_err, mut drift, mut spin) = (0.0_f64, 0.0_f64, 0.0_f64);
        let mut g = m0.q;
        for &(v, duration) in inputs {
            for _ in 0..(duration / dt).round() as usize {
                h.step(v);
                let m = h.measure();
                g = ghost.follow(m.q);
                angle_err = angle_err.max(wrap(m.q[2] - g[2]).abs());
                drift = drift.max((m.angular_momentum - m0.angular_momentum).abs());
                spin = spin.max(m.body_spin.abs());
            }
        }
        (angle_err, drift, spin, h.measure(), g)
    }

    fn run(body: &HopperBody, q0: [f64; 3], inputs: &[([f64; 2], f64)]) -> Run {
        run_at(body, q0, inputs, DT, HopperSolver::default())
    }

    /// A hip stroke with the leg held: the hip follows its rate, the leg swings by the ratio
    /// (1.2.3) gives it (1 %), and the angular momentum stays at zero to 1e-6 of the body's spin.
    #[test]
    fn a_hip_stroke_turns_the_body_as_1_2_3_says_and_keeps_the_momentum() {
        let body = HopperBody::default();
        let q0 = [0.3, 0.2, -1.2];
        let (err, drift, spin, m, _) = run(&body, q0, &[([1.0, 0.0], 0.5)]);
        let d_theta = m.q[0] - q0[0];
        let d_phi = m.q[2] - q0[2];
        let s = body.upper_leg + q0[1];
        let ratio = body.body_inertia / (body.body_inertia + effective_foot_mass(&body) * s * s);
        // The hip motor takes a few steps to reach its rate: 0.005 rad short of 0.5.
        assert!((d_theta - 0.5).abs() < 0.01, "hip turned {d_theta} rad, not 0.5");
        assert!((d_phi - ratio * d_theta).abs() < 0.01 * ratio * d_theta, "leg {d_phi} vs (1.2.3) {}", ratio * d_theta);
        assert!(err < 0.01 * d_phi.abs(), "ghost off by {err} rad");
        assert!(spin > 0.2 && drift < 1e-6 * spin, "L drifted {drift} against a body spin {spin}");
    }

    /// A closed loop in shape space (swing out short, extend, swing back long, retract) leaves
    /// the shape where it began and turns the robot: the net rotation is the nonholonomy, and
    /// the physics gives (1.2.3)'s within 1 % while the momentum holds to 1e-6 of the body's
    /// spin (measured 1.7e-10). With rapier's unbiased pass back on, the same loop drifts past
    /// 1e-6, and by half as much at half the step: the pass is the drift ([`HopperSolver`]).
    #[test]
    fn a_closed_shape_loop_turns_the_robot_by_1_2_3s_net_rotation() {
        let body = HopperBody::default();
        let q0 = [0.0, 0.1, -1.5];
        let stroke = [([1.0, 0.0], 0.6), ([0.0, 0.5], 0.6), ([-1.0, 0.0], 0.6), ([0.0, -0.5], 0.6)];
        let (err, drift, spin, m, g) = run(&body, q0, &stroke);
        assert!((m.q[0] - q0[0]).abs() < 0.01 && (m.q[1] - q0[1]).abs() < 0.01, "shape not closed: {:?}", m.q);
        let net = wrap(m.q[2] - q0[2]);
        let net_ghost = g[2] - q0[2];
        assert!(net_ghost.abs() > 0.02, "(1.2.3) predicts a net turn: {net_ghost}");
        assert!((net - net_ghost).abs() < 0.01 * net_ghost.abs(), "net turn {net} vs (1.2.3) {net_ghost}");
        assert!(err < 0.01 * 0.6, "ghost off by {err} rad along the loop");
        assert!(spin > 0.2 && drift < 1e-6 * spin, "L drifted {drift} against a body spin {spin}");
        let with_pass = HopperSolver { unbiased_pass: true, ..HopperSolver::default() };
        let (_, pass_drift, ..) = run_at(&body, q0, &stroke, DT, with_pass);
        let (_, fine_drift, ..) = run_at(&body, q0, &stroke, DT / 2.0, with_pass);
        assert!(pass_drift > 1e-6 * spin, "with the unbiased pass L drifted only {pass_drift}");
        assert!(fine_drift < 0.6 * pass_drift, "{fine_drift} at dt/2 against {pass_drift}: not first order");
    }

    /// A hip motor of 0.01 N·m cannot swing the leg at 1 rad/s: the torque limit is the
    /// motor's, and what it does move still keeps the momentum.
    #[test]
    fn a_weak_hip_motor_lags_its_rate() {
        let body = HopperBody { hip_torque: 0.01, ..HopperBody::default() };
        let q0 = [0.3, 0.2, -1.2];
        let (_, drift, spin, m, _) = run(&body, q0, &[([1.0, 0.0], 0.5)]);
        let d_theta = m.q[0] - q0[0];
        // |θ̈| ≤ τ (1/I + 1/(μ s²)) = 0.032 rad/s², so θ moves ≤ 0.004 rad in 0.5 s.
        assert!(d_theta > 0.0 && d_theta < 0.005, "hip turned {d_theta} rad under a 0.01 N·m motor");
        assert!(drift < 1e-6 * spin.max(1e-3), "L drifted {drift}");
    }

    /// Two runs from the same inputs give the same numbers bit for bit.
    #[test]
    fn the_hopper_is_deterministic() {
        let body = HopperBody::default();
        let a = run(&body, [0.3, 0.2, -1.2], &[([1.0, 0.3], 0.2)]);
        let b = run(&body, [0.3, 0.2, -1.2], &[([1.0, 0.3], 0.2)]);
        assert_eq!(format!("{:?}", a.3), format!("{:?}", b.3));
    }

    /// Zero, negative or NaN masses and lengths, a bad step or start are errors naming the
    /// field, never a panic.
    #[test]
    fn bad_parameters_are_errors_naming_the_field() {
        let ok = HopperBody::default();
        let cases: [(HopperBody, &str); 5] = [
            (HopperBody { body_mass: 0.0, ..ok.clone() }, "hopper.body_mass"),
            (HopperBody { foot_mass: -1.0, ..ok.clone() }, "hopper.foot_mass"),
            (HopperBody { body_inertia: f64::NAN, ..ok.clone() }, "hopper.body_inertia"),
            (HopperBody { upper_leg: 0.01, ..ok.clone() }, "hopper.upper_leg"),
            (HopperBody { hip_torque: 0.0, ..ok.clone() }, "hopper.hip_torque"),
        ];
        for (body, field) in cases {
            let e = PhysicalHopper::new(&body, [0.0, 0.1, 0.0], DT).unwrap_err().to_string();
            assert!(e.contains(field), "{e} should name {field}");
        }
        let e = PhysicalHopper::new(&ok, [0.0, -0.1, 0.0], DT).unwrap_err().to_string();
        assert!(e.contains("q0"), "{e}");
        let e = PhysicalHopper::new(&ok, [0.0, 0.1, 0.0], 0.0).unwrap_err().to_string();
        assert!(e.contains("dt"), "{e}");
    }
}
