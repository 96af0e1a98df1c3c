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

    /// Moves `more`'s samples (the next ones) onto the end of this run.
    pub fn append(&mut self, more: &mut UnicycleLaneRun) {
        self.q.append(&mut more.q);
        self.ghost.append(&mut more.ghost);
        self.v.append(&mut more.v);
        self.slip.append(&mut more.slip);
        self.axle.append(&mut more.axle);
        self.wheels.append(&mut more.wheels);
        self.rotation.append(&mut more.rotation);
        self.norm.append(&mut more.norm);
        if let (Some(&prev), Some(&next)) = (self.contact.last(), more.contact.first()) {
            self.contacts_lost += (prev & !next).count_ones() as usize;
        }
        self.contact.append(&mut more.contact);
        self.contacts_lost += std::mem::take(&mut more.contacts_lost);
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

/// Drives one lane over the horizon: [`UnicycleLaneSim`] run to its end in one call.
pub fn simulate_unicycle_lane(setup: &UnicycleLaneSetup) -> Result<UnicycleLaneRun, SimError> {
    let mut sim = UnicycleLaneSim::new(setup)?;
    sim.advance(setup.steps + 1)?;
    Ok(sim.take_new())
}

/// One lane driven a chunk of samples at a time (a run that streams in); chunks of any size give
/// the one-shot run bit for bit (tested), since the world, the ghost and the two laws step
/// exactly as in one call.
pub struct UnicycleLaneSim {
    setup: UnicycleLaneSetup,
    robot: PhysicalDiffDrive,
    ghost: UnicycleGhost,
    law: SampledLaw<SmoothLaw>,
    ghost_law: SampledLaw<SmoothLaw>,
    run: UnicycleLaneRun,
    m: DiffDriveMeasurement,
    k: usize,
}

impl std::fmt::Debug for UnicycleLaneSim {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("UnicycleLaneSim").field("k", &self.k).field("steps", &self.setup.steps).finish_non_exhaustive()
    }
}

impl UnicycleLaneSim {
    /// The robot settled on its wheels, the ghost at its measured start, both laws started.
    pub fn new(setup: &UnicycleLaneSetup) -> Result<Self, SimError> {
        let dt = setup.dt;
        let mut robot = PhysicalDiffDrive::new(&setup.body, &setup.ground, setup.start, dt);
        for _ in 0..(SETTLE_TIME / dt).round() as usize {
            robot.step([0.0, 0.0]);
        }
        let m = robot.measure();
        let ghost = UnicycleGhost::new(m.q);
        let horizon = setup.steps as f64 * dt;
        let x0 = reordered(m.q, 0.0)?;
        let law = SampledLaw::new(SmoothLaw::new(setup.controller.clone())?, &x0, horizon)?;
        let ghost_law = law.clone();
        Ok(UnicycleLaneSim {
            setup: setup.clone(),
            robot,
            ghost,
            law,
            ghost_law,
            run: UnicycleLaneRun::default(),
            m,
            k: 0,
        })
    }

    /// Records up to `samples` more samples (stepping the world after each but the last);
    /// returns true once the horizon's `steps + 1` samples are recorded.
    pub fn advance(&mut self, samples: usize) -> Result<bool, SimError> {
        let (dt, steps) = (self.setup.dt, self.setup.steps);
        let body = &self.setup.body;
        let mut left = samples;
        while self.k <= steps && left > 0 {
            let k = self.k;
            let t = k as f64 * dt;
            let x = reordered(self.m.q, t)?;
            let norm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
            self.k += 1;
            left -= 1;
            if k == steps {
                self.run.record(&self.m, self.ghost.q, [0.0, 0.0], norm, &self.setup.ground);
                break;
            }
            // (1.3.1) and (4.1.1) share their inputs: only the state is reordered.
            let v = unicycle_inputs_from_chained(self.m.q, self.law.control(t, &x))?;
            let ghost_x = reordered(self.ghost.q, t)?;
            let ghost_v = unicycle_inputs_from_chained(self.ghost.q, self.ghost_law.control(t, &ghost_x))?;
            self.run.record(&self.m, self.ghost.q, v, norm, &self.setup.ground);
            self.robot.step(diff_drive_spin(v[0], v[1], body.wheel_separation, body.wheel_radius));
            self.ghost.step(ghost_v, dt);
            self.m = self.robot.measure();
            if !self.m.q.iter().all(|x| x.is_finite()) {
                return Err(SimError::Diverged { t: t + dt, what: "physical robot: state".into() });
            }
        }
        Ok(self.k > steps)
    }

    /// The samples recorded since the last call, moved out (a loss of contact across the seam
    /// is counted by [`UnicycleLaneRun::append`]).
    pub fn take_new(&mut self) -> UnicycleLaneRun {
        std::mem::take(&mut self.run)
    }
}

impl super::LaneStream for UnicycleLaneSim {
    type Setup = UnicycleLaneSetup;
    type Run = UnicycleLaneRun;
    fn start(setup: &UnicycleLaneSetup) -> Result<Self, SimError> {
        UnicycleLaneSim::new(setup)
    }
    fn advance(&mut self, samples: usize) -> Result<bool, SimError> {
        UnicycleLaneSim::advance(self, samples)
    }
    fn take_new(&mut self) -> UnicycleLaneRun {
        UnicycleLaneSim::take_new(self)
    }
    fn append(run: &mut UnicycleLaneRun, mut more: UnicycleLaneRun) {
        run.append(&mut more);
    }
}
