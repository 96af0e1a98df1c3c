//! The car-like robot (1.2.2) as rigid bodies on rapier: a chassis, two steering knuckles and
//! four wheels joined by revolute joints, the wheels cylinders in Coulomb contact with the ground.
//! The joints are multibody joints (reduced coordinates, the chassis the free-floating root):
//! they hold exactly and their motors act on the joint coordinates, where impulse joints let the
//! driven wheels lag their targets by a tenth of their speed (measured).
//!
//! * Chassis: its origin is the rear-axle midpoint at wheel-centre height, x forward, y left;
//!   mass `mass` with its centre of gravity half-way between the axles at `cg_height` above the
//!   ground (inertia of a uniform box 1.4 l × track × 2 cg_height). Its collider (a thin box
//!   above the wheels, massless) only meets the ground if the car rolls over.
//! * Rear wheels: revolute joints about the chassis y axis, each driven by a velocity motor up
//!   to `drive_torque` (an electronic differential, see [`super::driver`]).
//! * Front wheels: a knuckle on a revolute joint about the chassis z axis (position motor up to
//!   `steer_torque`), the wheel free to spin on the knuckle about its y axis. The two knuckles
//!   follow the Ackermann angles of one virtual steering angle φ, so that the kinematic model
//!   of the physical car is exactly (1.2.2) with φ the angle of the bicycle reading (a virtual
//!   wheel at the front-axle midpoint).
//! * Wheels: mass `wheel_mass` with a cylinder's inertia (radius `wheel_radius`, width
//!   `wheel_width`), touching the ground as a ball of radius `wheel_radius`: one contact point
//!   under the wheel centre, found in closed form, where the rounded cylinder they were took
//!   GJK/EPA and two to four points per wheel (the step's cost fell by half, with one substep,
//!   [`super::world::SUBSTEPS`]; the dry-ground checks hold: slip under 1 cm/s, the ghost within
//!   1 % of the path). A ball has no edge for the contact to jump between, nor any torque
//!   about the vertical, which (1.2.2)'s wheels do not need. Their friction coefficient is set
//!   before every step to the ground's μ under the wheel ([`Ground::mu_at`], combined by
//!   product with the ground's 1), so a wheel on an ice patch has μ = 0.05.
//!
//! Nothing here knows the no-slip constraints: whether a wheel slips comes out of rapier's
//! contact solver (Coulomb friction with one constraint per contact point).

use glam::{DQuat, DVec3};
use rapier3d_f64::prelude::*;
use serde::{Deserialize, Serialize};

use super::ground::Ground;
use super::world::{insert_joint, joint_mut, new_world, point_velocity, wheel_contact, WheelContact};
use crate::sim::params::{ParamMeta, ParamVisitor, Tunable};
use crate::sim::SimError;

/// The physical car's dimensions and actuators (`[car_body]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CarBody {
    /// Distance between the wheel centres along the axles, m.
    pub track: f64,
    /// Wheel radius r, m.
    pub wheel_radius: f64,
    /// Wheel width (cylinder height), m.
    pub wheel_width: f64,
    /// Chassis mass, kg.
    pub mass: f64,
    /// Mass of each wheel, kg (the knuckles weigh half of it).
    pub wheel_mass: f64,
    /// Height of the chassis's centre of gravity above the ground, m (higher: more load transfer).
    pub cg_height: f64,
    /// Largest steering angle φ, rad.
    pub max_steer: f64,
    /// Largest torque of each rear-wheel motor, N·m.
    pub drive_torque: f64,
    /// Largest torque of each steering motor, N·m.
    pub steer_torque: f64,
}

impl Default for CarBody {
    fn default() -> Self {
        CarBody {
            track: 1.5,
            wheel_radius: 0.32,
            wheel_width: 0.2,
            mass: 1200.0,
            wheel_mass: 20.0,
            cg_height: 0.55,
            max_steer: 0.9,
            drive_torque: 3000.0,
            steer_torque: 2000.0,
        }
    }
}

impl Tunable for CarBody {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        v.real(ParamMeta::positive("track", "m", 0.0, 10.0, "distance between the wheels of an axle"), &mut self.track);
        v.real(ParamMeta::positive("wheel_radius", "m", 0.0, 3.0, "wheel radius r"), &mut self.wheel_radius);
        v.real(ParamMeta::positive("wheel_width", "m", 0.0, 2.0, "wheel width"), &mut self.wheel_width);
        v.real(ParamMeta::positive("mass", "kg", 0.0, 1e5, "chassis mass"), &mut self.mass);
        v.real(ParamMeta::positive("wheel_mass", "kg", 0.0, 1e4, "mass of each wheel"), &mut self.wheel_mass);
        v.real(
            ParamMeta::positive("cg_height", "m", 0.0, 10.0, "centre of gravity above the ground (load transfer)")
                .labelled("CG height"),
            &mut self.cg_height,
        );
        v.real(ParamMeta::positive("max_steer", "rad", 0.0, 1.4, "largest steering angle φ"), &mut self.max_steer);
        v.real(
            ParamMeta::positive("drive_torque", "N·m", 0.0, 1e6, "largest torque of a rear motor"),
            &mut self.drive_torque,
        );
        v.real(
            ParamMeta::positive("steer_torque", "N·m", 0.0, 1e6, "largest torque of a steering motor"),
            &mut self.steer_torque,
        );
    }
}

impl CarBody {
    /// Checks the fields and that the car is buildable with wheelbase `l`: the CG above the
    /// wheel centres' half height is not required, but the wheels must not overlap.
    pub fn check(&self, prefix: &str, wheelbase: f64) -> Result<(), SimError> {
        let mut copy = self.clone();
        if let Some((name, expected, got)) = crate::sim::params::check_ranges(&mut copy).into_iter().next() {
            return Err(SimError::invalid(&format!("{prefix}.{name}"), &expected, got));
        }
        if self.wheel_width >= self.track {
            return Err(SimError::invalid(
                &format!("{prefix}.wheel_width"),
                "a wheel narrower than the track",
                self.wheel_width,
            ));
        }
        if 2.0 * self.wheel_radius >= wheelbase {
            return Err(SimError::invalid(
                &format!("{prefix}.wheel_radius"),
                &format!("wheels that do not overlap: 2 r below the wheelbase {wheelbase} m"),
                self.wheel_radius,
            ));
        }
        Ok(())
    }
}

/// What the driver asks of the motors for one step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CarTargets {
    /// Target spin rate of the left and right rear wheels about their axles, rad/s (> 0 forward).
    pub rear_spin: [f64; 2],
    /// Target angles of the left and right front knuckles, rad (> 0 to the left).
    pub steer: [f64; 2],
    /// Their rates over the step, rad/s: the steering motors track the ramp without lag.
    pub steer_rate: [f64; 2],
}

/// The physical car's state as its rigid bodies give it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CarMeasurement {
    /// (x, y, θ, φ) of (1.2.2), in the ground frame: rear-axle midpoint, heading of the chassis,
    /// the virtual steering angle recovered from the two knuckles' Ackermann angles.
    pub q: [f64; 4],
    /// Velocity of the rear-axle midpoint in the ground frame, m/s.
    pub v_rear: DVec3,
    /// Velocity of the front-axle midpoint in the ground frame, m/s.
    pub v_front: DVec3,
    /// The rear-axle midpoint at wheel-centre height (ground frame), for drawing.
    pub chassis_position: DVec3,
    /// The chassis's orientation (ground frame).
    pub chassis_rotation: DQuat,
    /// Per wheel (rear left, rear right, front left, front right): contact with the ground.
    pub wheels: [WheelContact; 4],
}

/// The car on rapier (module docs).
pub struct PhysicalCar {
    world: PhysicsWorld,
    body: CarBody,
    wheelbase: f64,
    ground: Ground,
    chassis: RigidBodyHandle,
    wheels: [RigidBodyHandle; 4],
    wheel_colliders: [ColliderHandle; 4],
    knuckles: [RigidBodyHandle; 2],
    rear_joints: [MultibodyJointHandle; 2],
    steer_joints: [MultibodyJointHandle; 2],
    ground_collider: ColliderHandle,
    com_from_rear: DVec3,
}

impl std::fmt::Debug for PhysicalCar {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PhysicalCar")
            .field("body", &self.body)
            .field("wheelbase", &self.wheelbase)
            .finish_non_exhaustive()
    }
}

/// Velocity-motor gain (rapier's acceleration-based model, 1/s): high, so a motor below its
/// torque limit holds its speed like a constraint.
const SPIN_GAIN: f64 = 1.0e6;
/// Position-motor stiffness and damping of the steering (acceleration-based, 1/s², 1/s).
const STEER_STIFFNESS: f64 = 1.0e5;
const STEER_DAMPING: f64 = 6.0e2;

impl PhysicalCar {
    /// A car at rest on `ground` at pose `q0` = (x, y, θ, φ) with wheelbase `l`, stepping `dt` s.
    pub fn new(body: &CarBody, wheelbase: f64, ground: &Ground, q0: [f64; 4], dt: f64) -> Self {
        let mut world = new_world(ground, dt);
        let r = body.wheel_radius;
        let l = wheelbase;
        let half_track = body.track / 2.0;
        let ground_collider = super::world::insert_ground(&mut world);

        let yaw = DQuat::from_rotation_z(q0[2]);
        // The chassis's frame is at its centre of gravity, half-way between the axles: a
        // multibody root integrates its pose as if its velocity were its origin's, so an origin
        // off the centre of mass would crab sideways at ω × offset (measured: 0.2 m/s at a yaw
        // rate of 0.16 rad/s with the origin on the rear axle).
        let com_from_rear = DVec3::new(l / 2.0, 0.0, body.cg_height - r);
        let rear_mid = DVec3::new(q0[0], q0[1], r);
        let origin = rear_mid + yaw * com_from_rear;
        let at = |p: DVec3| rear_mid + yaw * p;
        // Chassis: a uniform box 1.4 l long, track wide and 2 cg_height tall, centred on its CG.
        let (bx, by, bz) = (1.4 * l, body.track, 2.0 * body.cg_height);
        let m = body.mass;
        let inertia = DVec3::new(m * (by * by + bz * bz), m * (bx * bx + bz * bz), m * (bx * bx + by * by)) / 12.0;
        let chassis = world.insert_body(
            RigidBodyBuilder::dynamic()
                .pose(Pose::from_parts(origin, yaw))
                .additional_mass_properties(MassProperties::new(DVec3::ZERO, m, inertia))
                .can_sleep(false),
        );
        let shell_height = 0.1;
        world.insert_collider(
            ColliderBuilder::cuboid(0.7 * l, half_track, shell_height)
                .translation(DVec3::new(0.0, 0.0, r + shell_height) - com_from_rear + DVec3::new(l / 2.0, 0.0, 0.0))
                .density(0.0)
                .friction(0.5),
            Some(chassis),
        );

        // The wheel's inertia is a cylinder's (width `wheel_width`); its contact shape is a ball
        // of radius r (module docs).
        let wheel_mass = MassProperties::from_cylinder(1.0, body.wheel_width / 2.0, r);
        let wheel_mass = MassProperties::new(
            DVec3::ZERO,
            body.wheel_mass,
            wheel_mass.principal_inertia() * (body.wheel_mass / wheel_mass.mass()),
        );
        let make_wheel = |world: &mut PhysicsWorld, p: DVec3, rot: DQuat| {
            let h = world.insert_body(
                RigidBodyBuilder::dynamic()
                    .pose(Pose::from_parts(p, rot))
                    .additional_mass_properties(wheel_mass)
                    .can_sleep(false),
            );
            let c = world.insert_collider(
                ColliderBuilder::ball(r)
                    .density(0.0)
                    .friction(ground.mu)
                    .friction_combine_rule(CoefficientCombineRule::Multiply)
                    .restitution(0.0),
                Some(h),
            );
            (h, c)
        };
        let rear_left = DVec3::new(0.0, half_track, 0.0);
        let rear_right = DVec3::new(0.0, -half_track, 0.0);
        let (rl, rl_c) = make_wheel(&mut world, at(rear_left), yaw);
        let (rr, rr_c) = make_wheel(&mut world, at(rear_right), yaw);
        let spin_joint = |anchor: DVec3| {
            RevoluteJointBuilder::new(DVec3::Y)
                .local_anchor1(anchor - com_from_rear)
                .local_anchor2(DVec3::ZERO)
                .motor_velocity(0.0, SPIN_GAIN)
                .motor_max_force(body.drive_torque)
                .contacts_enabled(false)
        };
        let rear_joints = [
            insert_joint(&mut world, chassis, rl, spin_joint(rear_left)),
            insert_joint(&mut world, chassis, rr, spin_joint(rear_right)),
        ];

        let steer0 = super::driver::ackermann(q0[3], l, body.track);
        let knuckle_mass =
            MassProperties::new(DVec3::ZERO, body.wheel_mass / 2.0, DVec3::splat(body.wheel_mass * r * r / 8.0));
        let mut knuckles = [chassis; 2];
        let mut steer_joints = Vec::with_capacity(2);
        let mut front = Vec::with_capacity(2);
        for (i, side) in [1.0, -1.0].into_iter().enumerate() {
            let anchor = DVec3::new(l, side * half_track, 0.0);
            let rot = yaw * DQuat::from_rotation_z(steer0[i]);
            let k = world.insert_body(
                RigidBodyBuilder::dynamic()
                    .pose(Pose::from_parts(at(anchor), rot))
                    .additional_mass_properties(knuckle_mass)
                    .can_sleep(false),
            );
            // A revolute joint about the chassis z axis: its angle is the knuckle's yaw
            // relative to the chassis, the steering angle of that wheel.
            steer_joints.push(insert_joint(
                &mut world,
                chassis,
                k,
                RevoluteJointBuilder::new(DVec3::Z)
                    .local_anchor1(anchor - com_from_rear)
                    .local_anchor2(DVec3::ZERO)
                    .motor_position(steer0[i], STEER_STIFFNESS, STEER_DAMPING)
                    .motor_max_force(body.steer_torque)
                    .contacts_enabled(false),
            ));
            let (w, wc) = make_wheel(&mut world, at(anchor), rot);
            insert_joint(
                &mut world,
                k,
                w,
                RevoluteJointBuilder::new(DVec3::Y)
                    .local_anchor1(DVec3::ZERO)
                    .local_anchor2(DVec3::ZERO)
                    .contacts_enabled(false),
            );
            knuckles[i] = k;
            front.push((w, wc));
        }
        PhysicalCar {
            world,
            body: body.clone(),
            wheelbase,
            ground: ground.clone(),
            chassis,
            wheels: [rl, rr, front[0].0, front[1].0],
            wheel_colliders: [rl_c, rr_c, front[0].1, front[1].1],
            knuckles,
            rear_joints,
            steer_joints: [steer_joints[0], steer_joints[1]],
            ground_collider,
            com_from_rear,
        }
    }

    /// The car's dimensions.
    pub fn body(&self) -> &CarBody {
        &self.body
    }

    /// Sets the motor targets and advances the world by one step; the friction under each wheel
    /// is looked up first.
    pub fn step(&mut self, targets: &CarTargets) {
        for (i, &c) in self.wheel_colliders.iter().enumerate() {
            let p = self.world.bodies[self.wheels[i]].translation();
            let mu = self.ground.mu_at(p.x, p.y);
            if let Some(col) = self.world.colliders.get_mut(c) {
                if col.friction() != mu {
                    col.set_friction(mu);
                }
            }
        }
        for (i, &j) in self.rear_joints.iter().enumerate() {
            if let Some(joint) = joint_mut(&mut self.world, j) {
                joint.set_motor_velocity(JointAxis::AngX, targets.rear_spin[i], SPIN_GAIN);
            }
        }
        for (i, &j) in self.steer_joints.iter().enumerate() {
            if let Some(joint) = joint_mut(&mut self.world, j) {
                joint.set_motor(
                    JointAxis::AngX,
                    targets.steer[i],
                    targets.steer_rate[i],
                    STEER_STIFFNESS,
                    STEER_DAMPING,
                );
            }
        }
        self.world.step();
    }

    /// The measured state (module docs of [`CarMeasurement`]).
    pub fn measure(&self) -> CarMeasurement {
        let bodies = &self.world.bodies;
        let ch = &bodies[self.chassis];
        let rot = *ch.rotation();
        let pos = ch.translation() - rot * self.com_from_rear;
        let fwd = rot * DVec3::X;
        let theta = fwd.y.atan2(fwd.x);
        let l = self.wheelbase;
        let front_mid = pos + rot * DVec3::new(l, 0.0, 0.0);
        let mut tans = [0.0; 2];
        for (i, &k) in self.knuckles.iter().enumerate() {
            let rel = rot.inverse() * *bodies[k].rotation();
            let f = rel * DVec3::X;
            tans[i] = f.y.atan2(f.x);
        }
        let phi = super::driver::virtual_steer(tans, l, self.body.track);
        let mut wheels = [WheelContact::default(); 4];
        for (i, w) in wheels.iter_mut().enumerate() {
            *w = wheel_contact(
                &self.world,
                self.ground_collider,
                self.wheel_colliders[i],
                self.wheels[i],
                self.body.wheel_radius,
            );
        }
        CarMeasurement {
            q: [pos.x, pos.y, theta, phi],
            v_rear: point_velocity(ch, pos),
            v_front: point_velocity(ch, front_mid),
            chassis_position: pos,
            chassis_rotation: rot,
            wheels,
        }
    }
}
