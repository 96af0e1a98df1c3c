//! Where the models of section 1.2 stop holding, measured on the rigid bodies.
//!
//! * Lateral slip per axle: the velocity of an axle's midpoint across its wheels' rolling
//!   direction, m/s, positive to the left. It is the residual of the constraints (1.2.1)/(1.2.2)
//!   up to sign: the rear row [sin θ, −cos θ, 0, 0] of (1.2.2) applied to the measured q̇ gives
//!   ẋ sin θ − ẏ cos θ = −(rear lateral velocity), and the front row
//!   [sin(θ+φ), −cos(θ+φ), −l cos φ, 0] gives −(front-axle lateral velocity relative to the
//!   steered direction θ + φ), since the front-axle midpoint moves at
//!   (ẋ, ẏ) + l θ̇ (−sin θ, cos θ). The unicycle's row [−sin θ, cos θ, 0] is the lateral
//!   velocity itself. The velocities are the chassis's rigid-body point velocities, not
//!   differences of poses.
//! * Model error: the distance in the plane between the physical vehicle and its ghost.
//! * Axle forces: the ground's force on an axle's two wheels together, in the chassis frame.
//!   Per wheel the lateral friction of two wheels on one rigid axle is statically indeterminate
//!   (any equal and opposite pair is a solution, and the solver's warm start keeps one), so the
//!   view draws and the run reports the axle's sum, which is determined.

use glam::DVec3;

use super::world::WheelContact;

/// Velocity `v` across heading `heading` (rad): −sin h vₓ + cos h v_y, m/s.
pub fn lateral_velocity(v: DVec3, heading: f64) -> f64 {
    let (s, c) = heading.sin_cos();
    -s * v.x + c * v.y
}

/// Distance in the plane between (x, y) of two poses, m.
pub fn planar_distance(a: &[f64], b: &[f64]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// ‖q − goal‖ over all components (x, y in m; angles in rad), as the parking scenes report it.
pub fn pose_error(q: &[f64], goal: &[f64]) -> f64 {
    q.iter().zip(goal).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt()
}

/// The ground's force on an axle's wheels, in the chassis frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AxleForce {
    /// Along the chassis x axis (traction, braking), N.
    pub longitudinal: f64,
    /// Along the chassis y axis (cornering), N.
    pub lateral: f64,
    /// Normal load, N.
    pub normal: f64,
    /// |friction| / (μ N): 1 on the edge of the friction cone (0 without load).
    pub cone_use: f64,
}

/// The force of `wheels` on one axle with heading `theta`, where the friction coefficient is `mu`.
pub fn axle_force(wheels: &[WheelContact], theta: f64, mu: f64) -> AxleForce {
    let f: DVec3 = wheels.iter().map(|w| w.force).sum();
    let normal: f64 = wheels.iter().map(|w| w.normal_force).sum();
    let (s, c) = theta.sin_cos();
    let longitudinal = c * f.x + s * f.y;
    let lateral = -s * f.x + c * f.y;
    let cone_use = if normal > 0.0 && mu > 0.0 { longitudinal.hypot(lateral) / (mu * normal) } else { 0.0 };
    AxleForce { longitudinal, lateral, normal, cone_use }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lateral_velocity_is_minus_the_rear_row_of_1_2_2() {
        let (th, vx, vy) = (0.7_f64, 1.3, -0.4);
        let row = th.sin() * vx - th.cos() * vy;
        assert!((lateral_velocity(DVec3::new(vx, vy, 0.0), th) + row).abs() < 1e-15);
        // Rolling along the heading: no slip.
        assert!(lateral_velocity(DVec3::new(th.cos(), th.sin(), 0.0), th).abs() < 1e-15);
    }

    #[test]
    fn front_axle_residual_matches_the_printed_row() {
        // q̇ of a car: the front-axle midpoint's lateral velocity relative to θ + φ is
        // −[sin(θ+φ), −cos(θ+φ), −l cos φ]·(ẋ, ẏ, θ̇).
        let (th, ph, l) = (0.4_f64, -0.3_f64, 2.0_f64);
        let (xd, yd, thd) = (0.8_f64, 0.5_f64, 0.9_f64);
        let v_front = DVec3::new(xd - l * thd * th.sin(), yd + l * thd * th.cos(), 0.0);
        let row = (th + ph).sin() * xd - (th + ph).cos() * yd - l * ph.cos() * thd;
        assert!((lateral_velocity(v_front, th + ph) + row).abs() < 1e-14);
    }

    #[test]
    fn axle_force_sums_the_wheels() {
        let w = |fy: f64| WheelContact {
            force: DVec3::new(100.0, fy, 3000.0),
            normal_force: 3000.0,
            in_contact: true,
            ..Default::default()
        };
        let a = axle_force(&[w(2000.0), w(-1800.0)], 0.0, 0.5);
        assert_eq!((a.longitudinal, a.lateral, a.normal), (200.0, 200.0, 6000.0));
        assert!((a.cone_use - 200.0_f64.hypot(200.0) / 3000.0).abs() < 1e-12);
    }
}
