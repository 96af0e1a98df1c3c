//! The boundary conditions of section 6.1.2: a pose and a speed at a time (Table 6.1's start and
//! goal as constructors).

use serde::{Deserialize, Serialize};

use crate::sim::model::auv_kinematics::AuvPose;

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
