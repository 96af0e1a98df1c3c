//! One differential-drive robot driven over the horizon by the chapter-4 smooth stabiliser:
//! measure (x, y, θ) → unicycle ↔ chained transform (z1 = x, z2 = tan θ, z3 = y) → the law in
//! the order (4.1.1) → (v, ω) of (1.2.1) → wheel spin rates → rapier.
//!
//! The ghost is the ideal closed loop: the same law, sampled at the same instants, on the
//! kinematic model (1.2.1) (RK4 over each held step). A feedback law's inputs answer the state
//! they were computed from, so a ghost fed the *robot's* inputs would integrate the robot's
//! corrections open loop and drift from both (measured on the shipped scene: 0.47 m where the
//! robot parks within 2 mm); the closed-loop ghost is what chapter 4 predicts the robot does.

use crate::sim::control::chained::sampled::SampledLaw;
use crate::sim::control::chained::smooth::{SmoothLaw, SmoothParams};
use crate::sim::model::chained::reordered_from_chained;
use crate::sim::model::unicycle::{chained_from_unicycle, unicycle_inputs_from_chained};
use crate::sim::physics::diff_drive::{DiffDriveBody, DiffDriveMeasurement, PhysicalDiffDrive};
use crate::sim::physics::driver::diff_drive_spin;
use crate::sim::physics::ghost::UnicycleGhost;
use crate::sim::physics::ground::Ground;
use crate::sim::physics::measures::{axle_force, lateral_velocity, planar_distance, AxleForce};
use crate::sim::scenario::physics::car_lane::SETTLE_TIME;
use crate::sim::SimError;

/// Everything one lane needs.
#[derive(Debug, Clone)]
pub struct UnicycleLaneSetup {
    /// The robot.
    pub body: DiffDriveBody,
    /// The ground (this lane's μ already in it).
    pub ground: Ground,
    /// Start pose (x, y, θ); the law parks at the origin.
    pub start: [f64; 3],
    /// The chapter-4 law's parameters.
    pub controller: SmoothParams,
    /// Physics step, s.
    pub dt: f64,
    /// Steps over the horizon.
    pub steps: usize,
}

/// One lane's samples, k = 0..=steps (sample k at t = k dt; inputs applied after it).
#[derive(Debug, Clone, Default)]
pub struct UnicycleLaneRun {
    /// Physical (x, y, θ).
    pub q: Vec<[f64; 3]>,
    /// Ghost (x, y, θ).
    pub ghost: Vec<[f64; 3]>,
    /// Inputs (v, ω) of (1.2.1) applied from the sample on.
    pub v: Vec<[f64; 2]>,
    /// Lateral velocity of the axle midpoint, m/s: the residual of (1.2.1)'s constraint.
    pub slip: Vec<f64>,
    /// The ground's force on the two wheels together.
    pub axle: Vec<AxleForce>,
    /// Per wheel (left, right): ground point (x, y) and the speed of the wheel's material
    /// sliding there, m/s.
    pub wheels: Vec<[[f64; 3]; 2]>,
    /// The chassis's orientation per sample (ground frame).
    pub rotation: Vec<glam::DQuat>,
    /// ‖x‖ of the chained state the law sees.
    pub norm: Vec<f64>,
    /// Wheels in contact per sample (bit i for wheel i).
    pub contact: Vec<u8>,
    /// Times a wheel left the ground.
    pub contacts_lost: usize,
}

impl UnicycleLaneRun {
    /// Numbers a lane keeps per sample, for the recording budget.
    pub const VALUES_PER_SAMPLE: usize = 3 + 3 + 2 + 1 + 4 + 2 * 3 + 4 + 1 + 1;

    fn record(&mut self, m: &DiffDriveMeasurement, ghost: [f64; 3], v: [f64; 2], norm: f64, ground: &Ground) {
        let q = m.q;
        self.q.push(q);
        self.ghost.push(ghost);
        self.v.push(v);
        self.slip.push(lateral_velocity(m.v_axle, q[2]));
        let mu = ground.mu_at(q[0], q[1]);
        self.axle.push(axle_force(&m.wheels, q[2], mu));
        self.wheels.push(m.wheels.map(|w| [w.point.x, w.point.y, w.slip.length()]));
        self.rotation.push(m.chassis_rotation);
        self.norm.push(norm);
        let bits = m.wheels.iter().enumerate().fold(0u8, |b, (i, w)| if w.in_contact { b | (1 << i) } else { b });
        if let Some(&prev) = self.contact.last() {
            self.contacts_lost += (prev & !bits).count_ones() as usize;
        }
        self.contact.push(bits);
    }

    /// Largest sustained |lateral velocity| of the axle, m/s: the largest |mean| over `window`
    /// consecutive samples (as the car's, [`super::car_lane::LaneRun::max_slip`]).
    pub fn max_slip(&self, window: usize) -> f64 {
        let w = window.clamp(1, self.slip.len().max(1));
        if self.slip.is_empty() {
            return 0.0;
        }
        let mut sum: f64 = self.slip[..w].iter().sum();
        let mut out = (sum / w as f64).abs();
        for k in w..self.slip.len() {
            sum += self.slip[k] - self.slip[k - w];
            out = out.max((sum / w as f64).abs());
        }
        out
    }

    /// Largest distance in the plane between the robot and its ghost, m.
    pub fn max_model_error(&self) -> f64 {
        self.q.iter().zip(&self.ghost).map(|(a, b)| planar_distance(a, b)).fold(0.0, f64::max)
    }

    /// The ghost's path length, m.
    pub fn ghost_path_length(&self) -> f64 {
        self.ghost.windows(2).map(|w| planar_distance(&w[0], &w[1])).sum()
    }
}

/// The reordered chained state (4.1.1) of pose `q`: (x, y, tan θ).
fn reordered(q: [f64; 3], t: f64) -> Result<[f64; 3], SimError> {
    let z = chained_from_unicycle(q).map_err(|e| {
        SimError::NoSolution(format!("the robot reached the chained form's singular set at t = {t:.3} s: {e}"))
    })?;
    let x = reordered_from_chained(&z);
    Ok([x[0], x[1], x[2]])
}

/// Drives one lane over the horizon.
pub fn simulate_unicycle_lane(setup: &UnicycleLaneSetup) -> Result<UnicycleLaneRun, SimError> {
    let dt = setup.dt;
    let body = &setup.body;
    let mut robot = PhysicalDiffDrive::new(body, &setup.ground, setup.start, dt);
    for _ in 0..(SETTLE_TIME / dt).round() as usize {
        robot.step([0.0, 0.0]);
    }
    let mut m = robot.measure();
    let mut ghost = UnicycleGhost::new(m.q);
    let horizon = setup.steps as f64 * dt;
    let x0 = reordered(m.q, 0.0)?;
    let mut law = SampledLaw::new(SmoothLaw::new(setup.controller.clone())?, &x0, horizon)?;
    let mut ghost_law = law.clone();
    let mut run = UnicycleLaneRun::default();
    for k in 0..=setup.steps {
        let t = k as f64 * dt;
        let x = reordered(m.q, t)?;
        let norm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
        if k == setup.steps {
            run.record(&m, ghost.q, [0.0, 0.0], norm, &setup.ground);
            break;
        }
        // (1.3.1) and (4.1.1) share their inputs: only the state is reordered.
        let v = unicycle_inputs_from_chained(m.q, law.control(t, &x))?;
        let ghost_v = unicycle_inputs_from_chained(ghost.q, ghost_law.control(t, &reordered(ghost.q, t)?))?;
        run.record(&m, ghost.q, v, norm, &setup.ground);
        robot.step(diff_drive_spin(v[0], v[1], body.wheel_separation, body.wheel_radius));
        ghost.step(ghost_v, dt);
        m = robot.measure();
        if !m.q.iter().all(|x| x.is_finite()) {
            return Err(SimError::Diverged { t: t + dt, what: "physical robot: state".into() });
        }
    }
    Ok(run)
}
