//! The rapier world every vehicle of this module lives in: fixed step, one thread, Coulomb
//! friction, the ground as a large box whose top face is the plane z = 0, and the reading of a
//! wheel's contact (forces, slip) from the solver.

use glam::DVec3;
use rapier3d_f64::prelude::*;

use super::ground::Ground;

/// Solver substeps per step (1; rapier's default is 4): the contact and joint constraints are
/// solved once per `dt`, followed by [`UNBIASED_ITERATIONS`] unbiased iterations. Measured on
/// the car (debug build, deps at opt-level 2, CPU time per step): 2 substeps of one unbiased
/// iteration with round-cylinder wheels 103 µs, this with ball wheels 47 µs; the multibody's
/// mass matrix is then about half of what is left.
pub const SUBSTEPS: usize = 1;

/// Unbiased ("stabilization") iterations per substep (2; rapier's default is 1). Friction is
/// solved only in this pass (rapier's `friction_in_bias_pass` is off): with one substep, one
/// iteration let the car's front axle slide 2.5 cm/s sustained on dry ground (measured), two
/// hold it under the 1 cm/s of the check.
pub const UNBIASED_ITERATIONS: usize = 2;

/// Half the side of the ground box, m (the scenes span tens of metres).
const GROUND_HALF: f64 = 2000.0;

/// A world with gravity from `ground` (its slope) and step `dt`: rapier's Coulomb friction model
/// (one friction constraint per contact point), [`SUBSTEPS`] substep of [`UNBIASED_ITERATIONS`]
/// unbiased iterations, no CCD. Built without
/// rapier's `parallel` feature, a world stepped from the same inputs gives the same numbers
/// bit for bit.
pub fn new_world(ground: &Ground, dt: f64) -> PhysicsWorld {
    let mut world = PhysicsWorld::new();
    world.gravity = ground.gravity();
    world.integration_parameters.dt = dt;
    world.integration_parameters.num_solver_iterations = SUBSTEPS;
    world.integration_parameters.num_internal_stabilization_iterations = UNBIASED_ITERATIONS;
    world.integration_parameters.friction_model = FrictionModel::Coulomb;
    world.integration_parameters.max_ccd_substeps = 0;
    world
}

/// Inserts the ground (a fixed box with its top face at z = 0, friction 1 combined by product
/// with each wheel's μ) and returns its collider.
pub fn insert_ground(world: &mut PhysicsWorld) -> ColliderHandle {
    let (_, c) = world.insert(
        RigidBodyBuilder::fixed(),
        ColliderBuilder::cuboid(GROUND_HALF, GROUND_HALF, 1.0)
            .translation(DVec3::new(0.0, 0.0, -1.0))
            .friction(1.0)
            .friction_combine_rule(CoefficientCombineRule::Multiply)
            .restitution(0.0),
    );
    c
}

/// Joins `child` to `parent` by a multibody joint (reduced coordinates: the joint holds exactly,
/// and motors act on the joint coordinate, so a chain chassis–wheel–ground converges in the
/// solver's few iterations where impulse joints would lag). The first parent is the root of a
/// free-floating multibody.
pub fn insert_joint(
    world: &mut PhysicsWorld,
    parent: RigidBodyHandle,
    child: RigidBodyHandle,
    joint: impl Into<GenericJoint>,
) -> MultibodyJointHandle {
    // A joint between two bodies of one new tree cannot form a cycle: insert never fails here.
    world.insert_multibody_joint(parent, child, joint).unwrap_or_else(MultibodyJointHandle::invalid)
}

/// The joint behind `handle`, to set its motors.
pub fn joint_mut(world: &mut PhysicsWorld, handle: MultibodyJointHandle) -> Option<&mut GenericJoint> {
    let (mb, link) = world.multibody_joints.get_mut(handle)?;
    mb.link_mut(link).map(|l| &mut l.joint.data)
}

/// The velocity of the body's material at world point `p`: linvel + ω × (p − origin).
///
/// Every body of this module has its frame's origin at its centre of mass: a multibody link
/// whose centre of mass is off its origin moves its origin with its centre of mass's velocity
/// (measured on rapier 0.36: the car's chassis, origin on the rear axle, crabbed sideways at
/// ω × offset while `linvel` said it did not), so the vehicles are built with the two at one
/// point, where this and rapier's `velocity_at_point` agree.
pub fn point_velocity(body: &RigidBody, p: DVec3) -> DVec3 {
    body.linvel() + body.angvel().cross(p - body.translation())
}

/// One wheel's contact with the ground after a step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WheelContact {
    /// True when the solver pushed the wheel off the ground during the step.
    pub in_contact: bool,
    /// The wheel's lowest point on the ground: the wheel centre's foot on z = 0 (ground frame).
    pub point: DVec3,
    /// Force of the ground on the wheel, N (ground frame): the normal force over the step plus
    /// the friction force of the last substep.
    pub force: DVec3,
    /// Normal force, N (≥ 0).
    pub normal_force: f64,
    /// Velocity of the wheel's material at `point` along the ground, m/s: zero when it rolls.
    pub slip: DVec3,
}

/// Reads wheel `wheel_collider` (body `wheel`, radius `radius`) against `ground_collider`.
pub fn wheel_contact(
    world: &PhysicsWorld,
    ground_collider: ColliderHandle,
    wheel_collider: ColliderHandle,
    wheel: RigidBodyHandle,
    radius: f64,
) -> WheelContact {
    let body = &world.bodies[wheel];
    let centre = body.translation();
    let point = centre - DVec3::new(0.0, 0.0, radius);
    let mut v = point_velocity(body, point);
    v.z = 0.0;
    let mut out = WheelContact { point: DVec3::new(centre.x, centre.y, 0.0), slip: v, ..Default::default() };
    let Some(pair) = world.narrow_phase.contact_pair(ground_collider, wheel_collider) else { return out };
    // The solver's impulses are applied to the pair's first collider; the wheel takes the
    // opposite when it is the second.
    let sign = if pair.collider1 == wheel_collider { -1.0 } else { 1.0 };
    let dt = world.integration_parameters.dt;
    let sub_dt = dt / SUBSTEPS as f64;
    let mut normal = 0.0;
    let mut force = DVec3::ZERO;
    for m in pair.solver_manifolds() {
        for p in &m.points {
            normal += p.data.impulse / dt;
            force += (m.data.normal * p.data.impulse / dt + p.data.warmstart_tangent_world / sub_dt) * sign;
        }
    }
    out.in_contact = normal > 0.0;
    out.normal_force = normal;
    out.force = force;
    out
}
