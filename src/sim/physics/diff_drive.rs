//! The unicycle (1.2.1) as a differential-drive robot on rapier: a chassis on two driven wheels
//! on one axle, and a ball caster ahead of it. The kinematics of such a robot are the unicycle's
//! at the axle midpoint: (x, y) that point, θ the chassis heading, v = r (ω_L + ω_R)/2 and
//! ω = r (ω_R − ω_L)/b for wheel separation b ([`super::driver::diff_drive_spin`] inverts it).
//!
//! * Chassis: the root of a multibody (reduced coordinates, as the car), mass `mass` with its
//!   centre of gravity `cg_ahead` of the axle at `cg_height` above the ground, inertia of a
//!   uniform box (caster offset + 2 r) × b × 2 cg_height; its frame at its centre of mass (see
//!   [`super::world::point_velocity`]).
//! * Wheels: round cylinders (radius `wheel_radius`, mass `wheel_mass`) on revolute joints about
//!   the chassis y axis, each driven by a velocity motor up to `drive_torque`; Coulomb friction
//!   with the μ under the wheel.
//! * Caster: a ball of radius `caster_radius` fixed to the chassis `caster_offset` ahead of the
//!   axle, frictionless (a ball caster turns freely in every direction), so it carries load and
//!   no tangential force: the two wheels alone hold the unicycle's constraint — or do not.
//!
//! As for the car, whether a wheel slips comes out of the contact solver alone.

use glam::{DQuat, DVec3};
use rapier3d_f64::prelude::*;
use serde::{Deserialize, Serialize};

use super::ground::Ground;
use super::world::{insert_joint, joint_mut, new_world, point_velocity, wheel_contact, WheelContact};
use crate::sim::params::{ParamMeta, ParamVisitor, Tunable};
use crate::sim::SimError;

/// The robot's dimensions and motors (`[robot]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DiffDriveBody {
    /// Distance b between the two wheel centres, m.
    pub wheel_separation: f64,
    /// Wheel radius r, m.
    pub wheel_radius: f64,
    /// Wheel width, m.
    pub wheel_width: f64,
    /// Chassis mass (caster included), kg.
    pub mass: f64,
    /// Mass of each wheel, kg.
    pub wheel_mass: f64,
    /// Height of the chassis's centre of gravity above the ground, m.
    pub cg_height: f64,
    /// Distance of the centre of gravity ahead of the axle, m (the caster carries the share
    /// cg_ahead / caster_offset of the weight).
    pub cg_ahead: f64,
    /// Distance of the caster ahead of the axle, m.
    pub caster_offset: f64,
    /// Caster ball radius, m.
    pub caster_radius: f64,
    /// Largest torque of each wheel motor, N·m.
    pub drive_torque: f64,
}

impl Default for DiffDriveBody {
    fn default() -> Self {
        DiffDriveBody {
            wheel_separation: 0.5,
            wheel_radius: 0.1,
            wheel_width: 0.05,
            mass: 20.0,
            wheel_mass: 1.0,
            cg_height: 0.15,
            cg_ahead: 0.1,
            caster_offset: 0.35,
            caster_radius: 0.04,
            drive_torque: 15.0,
        }
    }
}

impl Tunable for DiffDriveBody {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        v.real(
            ParamMeta::positive("wheel_separation", "m", 0.0, 5.0, "distance b between the wheels").labelled("b"),
            &mut self.wheel_separation,
        );
        v.real(ParamMeta::positive("wheel_radius", "m", 0.0, 2.0, "wheel radius r"), &mut self.wheel_radius);
        v.real(ParamMeta::positive("wheel_width", "m", 0.0, 1.0, "wheel width"), &mut self.wheel_width);
        v.real(ParamMeta::positive("mass", "kg", 0.0, 1e4, "chassis mass"), &mut self.mass);
        v.real(ParamMeta::positive("wheel_mass", "kg", 0.0, 1e3, "mass of each wheel"), &mut self.wheel_mass);
        v.real(
            ParamMeta::positive("cg_height", "m", 0.0, 5.0, "centre of gravity above the ground").labelled("CG height"),
            &mut self.cg_height,
        );
        v.real(
            ParamMeta::new("cg_ahead", "m", 0.0, 5.0, "centre of gravity ahead of the axle (load on the caster)"),
            &mut self.cg_ahead,
        );
        v.real(
            ParamMeta::positive("caster_offset", "m", 0.0, 5.0, "caster ahead of the axle"),
            &mut self.caster_offset,
        );
        v.real(ParamMeta::positive("caster_radius", "m", 0.0, 1.0, "caster ball radius"), &mut self.caster_radius);
        v.real(
            ParamMeta::positive("drive_torque", "N·m", 0.0, 1e5, "largest torque of a wheel motor"),
            &mut self.drive_torque,
        );
    }
}

impl DiffDriveBody {
    /// Checks what the ranges cannot: wheels narrower than their separation, the centre of
    /// gravity between the axle and the caster (else the robot tips onto its chassis).
    /// `prefix` names the table in errors (`robot`).
    pub fn check(&self, prefix: &str) -> Result<(), SimError> {
        if self.wheel_width >= self.wheel_separation {
            return Err(SimError::invalid(
                &format!("{prefix}.wheel_width"),
                &format!("a wheel narrower than the separation {} m", self.wheel_separation),
                self.wheel_width,
            ));
        }
        if self.cg_ahead >= self.caster_offset {
            return Err(SimError::invalid(
                &format!("{prefix}.cg_ahead"),
                &format!("a centre of gravity between the axle and the caster (below {} m)", self.caster_offset),
                self.cg_ahead,
            ));
        }
        if self.caster_offset <= self.wheel_radius + self.caster_radius {
            return Err(SimError::invalid(
                &format!("{prefix}.caster_offset"),
                &format!(
                    "a caster clear of the wheels: beyond r + caster radius = {} m",
                    self.wheel_radius + self.caster_radius
                ),
                self.caster_offset,
            ));
        }
        Ok(())
    }
}

/// The robot's state as its rigid bodies give it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DiffDriveMeasurement {
    /// (x, y, θ) of (1.2.1) in the ground frame: the axle midpoint and the chassis heading.
    pub q: [f64; 3],
    /// Velocity of the axle midpoint, m/s (ground frame).
    pub v_axle: DVec3,
    /// The chassis's orientation (ground frame).
    pub chassis_rotation: DQuat,
    /// Left and right wheel contacts.
    pub wheels: [WheelContact; 2],
    /// The caster's normal load, N.
    pub caster_load: f64,
}

/// Velocity-motor gain (acceleration-based, 1/s), as the car's.
const SPIN_GAIN: f64 = 1.0e6;

/// The differential-drive robot on rapier (module docs).
pub struct PhysicalDiffDrive {
    world: PhysicsWorld,
    body: DiffDriveBody,
    ground: Ground,
    chassis: RigidBodyHandle,
    wheels: [RigidBodyHandle; 2],
    wheel_colliders: [ColliderHandle; 2],
    caster_collider: ColliderHandle,
    joints: [MultibodyJointHandle; 2],
    ground_collider: ColliderHandle,
    com_from_axle: DVec3,
}

impl std::fmt::Debug for PhysicalDiffDrive {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PhysicalDiffDrive").field("body", &self.body).finish_non_exhaustive()
    }
}

impl PhysicalDiffDrive {
    /// A robot at rest on `ground` at pose `q0` = (x, y, θ), stepping `dt` s.
    pub fn new(body: &DiffDriveBody, ground: &Ground, q0: [f64; 3], dt: f64) -> Self {
        let mut world = new_world(ground, dt);
        let ground_collider = super::world::insert_ground(&mut world);
        let r = body.wheel_radius;
        let half = body.wheel_separation / 2.0;
        let yaw = DQuat::from_rotation_z(q0[2]);
        let axle_mid = DVec3::new(q0[0], q0[1], r);
        let com_from_axle = DVec3::new(body.cg_ahead, 0.0, body.cg_height - r);
        let at = |p: DVec3| axle_mid + yaw * p;
        let (bx, by, bz) = (body.caster_offset + 2.0 * r, body.wheel_separation, 2.0 * body.cg_height);
        let m = body.mass;
        let inertia = DVec3::new(m * (by * by + bz * bz), m * (bx * bx + bz * bz), m * (bx * bx + by * by)) / 12.0;
        let chassis = world.insert_body(
            RigidBodyBuilder::dynamic()
                .pose(Pose::from_parts(at(com_from_axle), yaw))
                .additional_mass_properties(MassProperties::new(DVec3::ZERO, m, inertia))
                .can_sleep(false),
        );
        // The caster: its ball touches the ground under the chassis, frictionless.
        let caster_collider = world.insert_collider(
            ColliderBuilder::ball(body.caster_radius)
                .translation(DVec3::new(body.caster_offset, 0.0, body.caster_radius - r) - com_from_axle)
                .density(0.0)
                .friction(0.0)
                .friction_combine_rule(CoefficientCombineRule::Multiply)
                .restitution(0.0),
            Some(chassis),
        );
        let rounding = (0.45 * body.wheel_width).min(0.5 * r);
        let unit = MassProperties::from_cylinder(1.0, body.wheel_width / 2.0, r);
        let wheel_mass = MassProperties::new(
            DVec3::ZERO,
            body.wheel_mass,
            unit.principal_inertia() * (body.wheel_mass / unit.mass()),
        );
        let mut wheels = [chassis; 2];
        let mut colliders = [caster_collider; 2];
        let mut joints = [MultibodyJointHandle::invalid(); 2];
        for (i, side) in [1.0, -1.0].into_iter().enumerate() {
            let anchor = DVec3::new(0.0, side * half, 0.0);
            let w = world.insert_body(
                RigidBodyBuilder::dynamic()
                    .pose(Pose::from_parts(at(anchor), yaw))
                    .additional_mass_properties(wheel_mass)
                    .can_sleep(false),
            );
            colliders[i] = world.insert_collider(
                ColliderBuilder::round_cylinder(body.wheel_width / 2.0 - rounding, r - rounding, rounding)
                    .density(0.0)
                    .friction(ground.mu)
                    .friction_combine_rule(CoefficientCombineRule::Multiply)
                    .restitution(0.0),
                Some(w),
            );
            joints[i] = insert_joint(
                &mut world,
                chassis,
                w,
                RevoluteJointBuilder::new(DVec3::Y)
                    .local_anchor1(anchor - com_from_axle)
                    .local_anchor2(DVec3::ZERO)
                    .motor_velocity(0.0, SPIN_GAIN)
                    .motor_max_force(body.drive_torque)
                    .contacts_enabled(false),
            );
            wheels[i] = w;
        }
        PhysicalDiffDrive {
            world,
            body: body.clone(),
            ground: ground.clone(),
            chassis,
            wheels,
            wheel_colliders: colliders,
            caster_collider,
            joints,
            ground_collider,
            com_from_axle,
        }
    }

    /// Sets the wheel motors to spin rates (left, right), rad/s (> 0 forward), looks up the
    /// friction under each wheel and advances the world by one step.
    pub fn step(&mut self, spin: [f64; 2]) {
        for (i, &c) in self.wheel_colliders.iter().enumerate() {
            let p = self.world.bodies[self.wheels[i]].translation();
            let mu = self.ground.mu_at(p.x, p.y);
            if let Some(col) = self.world.colliders.get_mut(c) {
                if col.friction() != mu {
                    col.set_friction(mu);
                }
            }
        }
        for (i, &j) in self.joints.iter().enumerate() {
            if let Some(joint) = joint_mut(&mut self.world, j) {
                joint.set_motor_velocity(JointAxis::AngX, spin[i], SPIN_GAIN);
            }
        }
        self.world.step();
    }

    /// The measured state.
    pub fn measure(&self) -> DiffDriveMeasurement {
        let ch = &self.world.bodies[self.chassis];
        let rot = *ch.rotation();
        let axle = ch.translation() - rot * self.com_from_axle;
        let fwd = rot * DVec3::X;
        let r = self.body.wheel_radius;
        let contact =
            |i: usize| wheel_contact(&self.world, self.ground_collider, self.wheel_colliders[i], self.wheels[i], r);
        let caster = wheel_contact(
            &self.world,
            self.ground_collider,
            self.caster_collider,
            self.chassis,
            self.body.caster_radius,
        );
        DiffDriveMeasurement {
            q: [axle.x, axle.y, fwd.y.atan2(fwd.x)],
            v_axle: point_velocity(ch, axle),
            chassis_rotation: rot,
            wheels: [contact(0), contact(1)],
            caster_load: caster.normal_force,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::physics::driver::diff_drive_spin;

    #[test]
    fn on_dry_ground_the_robot_turns_on_the_unicycle_circle() {
        // v = 0.5 m/s, ω = 0.5 rad/s: a circle of radius 1 m about (0, 1).
        let body = DiffDriveBody::default();
        let ground = Ground::default();
        let dt = 0.005;
        let mut robot = PhysicalDiffDrive::new(&body, &ground, [0.0, 0.0, 0.0], dt);
        for _ in 0..50 {
            robot.step([0.0, 0.0]);
        }
        let spin = diff_drive_spin(0.5, 0.5, body.wheel_separation, body.wheel_radius);
        let mut worst: f64 = 0.0;
        for k in 0..600 {
            robot.step(spin);
            let m = robot.measure();
            if k > 100 {
                let d = (m.q[0].hypot(m.q[1] - 1.0) - 1.0).abs();
                worst = worst.max(d);
            }
        }
        let m = robot.measure();
        assert!(worst < 0.02, "off the circle by {worst} m");
        assert!(m.caster_load > 0.0 && m.wheels.iter().all(|w| w.in_contact), "{m:?}");
    }

    #[test]
    fn the_body_is_checked() {
        let b = DiffDriveBody { cg_ahead: 0.5, ..DiffDriveBody::default() };
        assert!(b.check("robot").unwrap_err().to_string().contains("robot.cg_ahead"));
        let b = DiffDriveBody { wheel_width: 0.6, ..DiffDriveBody::default() };
        assert!(b.check("robot").unwrap_err().to_string().contains("robot.wheel_width"));
        assert!(DiffDriveBody::default().check("robot").is_ok());
    }
}
