//! One physical car driven over the horizon: controller → driver → rapier → measurement, with
//! the kinematic ghost beside it (one lane of the car scenes).

use crate::sim::control::chained::saturated::{SaturatedFeedback, SaturatedParams};
use crate::sim::control::open_loop::{plan_auto, simulate_plan_samples, Method, OpenLoopParams};
use crate::sim::model::car::{car_and_inputs_from_chained, car_inputs_from_chained, chained_from_car};
use crate::sim::model::chained::reordered_from_chained;
use crate::sim::physics::car::{CarBody, CarMeasurement, PhysicalCar};
use crate::sim::physics::driver::CarDriver;
use crate::sim::physics::ghost::CarGhost;
use crate::sim::physics::ground::Ground;
use crate::sim::physics::measures::{axle_force, lateral_velocity, planar_distance, AxleForce};
use crate::sim::SimError;

/// Seconds the car stands on its wheels before t = 0 (inputs zero), so that the run starts
/// from rest on its contacts, not from the drop onto them.
pub const SETTLE_TIME: f64 = 0.25;

/// What drives the car.
#[derive(Debug, Clone)]
pub enum CarController {
    /// Section 3.1: an open-loop plan of `method` from start to goal through the chained form,
    /// played `speed_scale` times faster (time-scaled: v(t) = s v_plan(s t)).
    OpenLoop {
        /// The method.
        method: Method,
        /// Its parameters.
        params: OpenLoopParams,
        /// The speed scale s > 0.
        speed_scale: f64,
    },
    /// Chapter 5, Remark 5.3.1: the saturated stabiliser (n = 4) as a feedback on the measured
    /// pose through the car ↔ chained transform, parking at the origin.
    Saturated(SaturatedParams),
}

/// Everything one lane needs.
#[derive(Debug, Clone)]
pub struct LaneSetup {
    /// The car.
    pub body: CarBody,
    /// Wheelbase l, m.
    pub wheelbase: f64,
    /// The ground (this lane's μ already in it).
    pub ground: Ground,
    /// Start pose (x, y, θ, φ).
    pub start: [f64; 4],
    /// Goal pose (the open-loop plan's end; the origin for the saturated law).
    pub goal: [f64; 4],
    /// The controller.
    pub controller: CarController,
    /// Physics step, s.
    pub dt: f64,
    /// Steps over the horizon.
    pub steps: usize,
}

/// One lane's samples, k = 0..=steps (sample k at t = k dt; inputs applied after it).
#[derive(Debug, Clone, Default)]
pub struct LaneRun {
    /// Physical (x, y, θ, φ).
    pub q: Vec<[f64; 4]>,
    /// Ghost (x, y, θ, φ).
    pub ghost: Vec<[f64; 4]>,
    /// Inputs (v₁, v₂) applied from the sample on.
    pub v: Vec<[f64; 2]>,
    /// Lateral velocity of the rear and front axle midpoints, m/s.
    pub slip: Vec<[f64; 2]>,
    /// Rear and front axle forces.
    pub axles: Vec<[AxleForce; 2]>,
    /// Per wheel (rear left, rear right, front left, front right): ground point (x, y) and the
    /// speed of the wheel's material sliding there, m/s.
    pub wheels: Vec<[[f64; 3]; 4]>,
    /// The chassis's orientation per sample (ground frame), for the glyph.
    pub rotation: Vec<glam::DQuat>,
    /// Wheels in contact per sample (bit i for wheel i).
    pub contact: Vec<u8>,
    /// Times a wheel left the ground (a contact followed by none).
    pub contacts_lost: usize,
}

fn record(run: &mut LaneRun, m: &CarMeasurement, ghost: [f64; 4], v: [f64; 2], ground: &Ground) {
    let q = m.q;
    run.q.push(q);
    run.ghost.push(ghost);
    run.v.push(v);
    run.slip.push([lateral_velocity(m.v_rear, q[2]), lateral_velocity(m.v_front, q[2] + q[3])]);
    let mu_rear = ground.mu_at(m.wheels[0].point.x, m.wheels[0].point.y);
    let mu_front = ground.mu_at(m.wheels[2].point.x, m.wheels[2].point.y);
    run.axles.push([axle_force(&m.wheels[..2], q[2], mu_rear), axle_force(&m.wheels[2..], q[2], mu_front)]);
    run.wheels.push(m.wheels.map(|w| [w.point.x, w.point.y, w.slip.length()]));
    run.rotation.push(m.chassis_rotation);
    let bits = m.wheels.iter().enumerate().fold(0u8, |b, (i, w)| if w.in_contact { b | (1 << i) } else { b });
    if let Some(&prev) = run.contact.last() {
        run.contacts_lost += (prev & !bits).count_ones() as usize;
    }
    run.contact.push(bits);
}

/// The open-loop inputs (v₁, v₂) per physics step, time-scaled by s.
fn open_loop_inputs(
    setup: &LaneSetup,
    method: Method,
    params: &OpenLoopParams,
    s: f64,
) -> Result<Vec<[f64; 2]>, SimError> {
    let l = setup.wheelbase;
    let z0 = chained_from_car(setup.start, l)?;
    let zf = chained_from_car(setup.goal, l)?;
    let plan = plan_auto(method, &z0, &zf, params)?;
    // Sample k of the plan at plan time s k dt is the input at physical time k dt.
    let (zs, us) = simulate_plan_samples(&plan, &z0, s * setup.dt)?;
    let n = zs.len() / 4;
    let mut out = Vec::with_capacity(setup.steps);
    for k in 0..setup.steps {
        if k + 1 >= n {
            out.push([0.0, 0.0]);
            continue;
        }
        let z = [zs[4 * k], zs[4 * k + 1], zs[4 * k + 2], zs[4 * k + 3]];
        let (_, v) = car_and_inputs_from_chained(z, [us[2 * k], us[2 * k + 1]], l).map_err(|e| {
            SimError::NoSolution(format!("the {} plan passes the car's singular set: {e}", method.as_str()))
        })?;
        out.push([s * v[0], s * v[1]]);
    }
    Ok(out)
}

/// Drives one lane over the horizon: [`LaneSim`] run to its end in one call.
pub fn simulate_lane(setup: &LaneSetup) -> Result<LaneRun, SimError> {
    let mut sim = LaneSim::new(setup)?;
    sim.advance(usize::MAX)?;
    Ok(sim.finish())
}

/// One lane driven a chunk of steps at a time (a run that streams in: the first simulated
/// second at once, the rest later); chunks of any size give the one-shot run bit for bit
/// (tested), since the world, the ghost and the controller step exactly as in one call.
pub struct LaneSim {
    setup: LaneSetup,
    car: PhysicalCar,
    driver: CarDriver,
    ghost: CarGhost,
    table: Vec<[f64; 2]>,
    feedback: Option<SaturatedFeedback>,
    run: LaneRun,
    m: CarMeasurement,
    k: usize,
}

impl std::fmt::Debug for LaneSim {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LaneSim").field("k", &self.k).field("steps", &self.setup.steps).finish_non_exhaustive()
    }
}

impl LaneSim {
    /// The car settled on its wheels ([`SETTLE_TIME`]), the ghost at its measured start, the
    /// controller ready; no sample recorded yet.
    pub fn new(setup: &LaneSetup) -> Result<Self, SimError> {
        let l = setup.wheelbase;
        let dt = setup.dt;
        let body = &setup.body;
        let mut car = PhysicalCar::new(body, l, &setup.ground, setup.start, dt);
        let mut driver = CarDriver {
            phi: setup.start[3].clamp(-body.max_steer, body.max_steer),
            max_steer: body.max_steer,
            wheelbase: l,
            track: body.track,
            radius: body.wheel_radius,
        };
        let settle = (SETTLE_TIME / dt).round() as usize;
        for _ in 0..settle {
            let targets = driver.targets(0.0, 0.0, dt);
            car.step(&targets);
        }
        let m = car.measure();
        let ghost = CarGhost::new(m.q, l);
        let (table, feedback) = match &setup.controller {
            CarController::OpenLoop { method, params, speed_scale } => {
                (open_loop_inputs(setup, *method, params, *speed_scale)?, None)
            }
            CarController::Saturated(p) => {
                let x0 = reordered_from_chained(&chained_from_car(m.q, l)?);
                (Vec::new(), Some(SaturatedFeedback::new(p, &x0)?))
            }
        };
        Ok(LaneSim { setup: setup.clone(), car, driver, ghost, table, feedback, run: LaneRun::default(), m, k: 0 })
    }

    /// Records up to `samples` more samples (stepping the world after each but the last);
    /// returns true once the horizon's `steps + 1` samples are recorded.
    pub fn advance(&mut self, samples: usize) -> Result<bool, SimError> {
        let (l, dt, steps) = (self.setup.wheelbase, self.setup.dt, self.setup.steps);
        let mut left = samples;
        while self.k <= steps && left > 0 {
            let k = self.k;
            let t = k as f64 * dt;
            let v = if k == steps {
                [0.0, 0.0]
            } else if let Some(fb) = self.feedback.as_mut() {
                let x = reordered_from_chained(&chained_from_car(self.m.q, l).map_err(|e| {
                    SimError::NoSolution(format!(
                        "the physical car reached the chained form's singular set at t = {t:.3} s: {e}"
                    ))
                })?);
                let u = fb.control(t, &x);
                car_inputs_from_chained(self.m.q, u, l)?
            } else {
                self.table[k]
            };
            record(&mut self.run, &self.m, self.ghost.q, v, &self.setup.ground);
            self.k += 1;
            left -= 1;
            if k == steps {
                break;
            }
            let targets = self.driver.targets(v[0], v[1], dt);
            self.car.step(&targets);
            self.ghost.step(v, dt);
            self.m = self.car.measure();
            if !self.m.q.iter().all(|x| x.is_finite()) {
                return Err(SimError::Diverged { t: t + dt, what: "physical car: state".into() });
            }
        }
        Ok(self.k > steps)
    }

    /// Samples recorded so far.
    pub fn samples(&self) -> usize {
        self.k
    }

    /// The samples recorded so far (since the last [`LaneSim::take_new`]).
    pub fn run(&self) -> &LaneRun {
        &self.run
    }

    /// The lane's run (complete once [`LaneSim::advance`] returned true).
    pub fn finish(self) -> LaneRun {
        self.run
    }

    /// The samples recorded since the last call (all of them the first time), moved out: a
    /// streaming run appends them to what it shows ([`LaneRun::append`]).
    pub fn take_new(&mut self) -> LaneRun {
        // A loss of contact across the seam is counted by [`LaneRun::append`].
        std::mem::take(&mut self.run)
    }
}

impl LaneRun {
    /// Moves `more`'s samples (the next ones) onto the end of this run.
    pub fn append(&mut self, more: &mut LaneRun) {
        self.q.append(&mut more.q);
        self.ghost.append(&mut more.ghost);
        self.v.append(&mut more.v);
        self.slip.append(&mut more.slip);
        self.axles.append(&mut more.axles);
        self.wheels.append(&mut more.wheels);
        self.rotation.append(&mut more.rotation);
        // A wheel that left the ground across the seam counts as in one run.
        if let (Some(&prev), Some(&next)) = (self.contact.last(), more.contact.first()) {
            self.contacts_lost += (prev & !next).count_ones() as usize;
        }
        self.contact.append(&mut more.contact);
        self.contacts_lost += std::mem::take(&mut more.contacts_lost);
    }

    /// Numbers a lane keeps per sample (q, ghost, v, slip, two axle forces, four wheels, the
    /// rotation, the contact bits), for the recording budget.
    pub const VALUES_PER_SAMPLE: usize = 4 + 4 + 2 + 2 + 2 * 4 + 4 * 3 + 4 + 1;

    /// Largest sustained lateral velocity of the rear and front axles, m/s: the largest |mean|
    /// over `window` consecutive samples (the scenes use 0.1 s). Single steps carry the contact
    /// solver's impulse noise where a wheel's contact is made again (one-step spikes of 1–2 cm/s
    /// on dry ground, measured); the CSV keeps every step's value.
    pub fn max_slip(&self, window: usize) -> [f64; 2] {
        let w = window.clamp(1, self.slip.len().max(1));
        let mut out = [0.0_f64; 2];
        for (a, o) in out.iter_mut().enumerate() {
            let mut sum: f64 = self.slip[..w.min(self.slip.len())].iter().map(|s| s[a]).sum();
            *o = (sum / w as f64).abs();
            for k in w..self.slip.len() {
                sum += self.slip[k][a] - self.slip[k - w][a];
                *o = o.max((sum / w as f64).abs());
            }
        }
        out
    }

    /// Largest distance in the plane between the car and its ghost, m.
    pub fn max_model_error(&self) -> f64 {
        self.q.iter().zip(&self.ghost).map(|(a, b)| planar_distance(a, b)).fold(0.0, f64::max)
    }

    /// The ghost's path length, m.
    pub fn ghost_path_length(&self) -> f64 {
        self.ghost.windows(2).map(|w| planar_distance(&w[0], &w[1])).sum()
    }
}

impl super::LaneStream for LaneSim {
    type Setup = LaneSetup;
    type Run = LaneRun;
    fn start(setup: &LaneSetup) -> Result<Self, SimError> {
        LaneSim::new(setup)
    }
    fn advance(&mut self, samples: usize) -> Result<bool, SimError> {
        LaneSim::advance(self, samples)
    }
    fn take_new(&mut self) -> LaneRun {
        LaneSim::take_new(self)
    }
    fn append(run: &mut LaneRun, mut more: LaneRun) {
        run.append(&mut more);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn setup() -> LaneSetup {
        LaneSetup {
            body: CarBody::default(),
            wheelbase: 2.5,
            ground: Ground { mu: 0.9, ..Ground::default() },
            start: [0.0, 0.0, 0.0, 0.0],
            goal: [0.0, 2.5, 0.0, 0.0],
            controller: CarController::OpenLoop {
                method: Method::Sinusoids,
                params: OpenLoopParams::default(),
                speed_scale: 1.0,
            },
            dt: 0.005,
            steps: 2000,
        }
    }

    /// The lane streamed in chunks (the first second, then 37 samples at a time) is the one-shot
    /// run bit for bit, and says when it is done.
    #[test]
    fn a_lane_streamed_in_chunks_is_the_one_shot_run() {
        let s = setup();
        let whole = simulate_lane(&s).unwrap();
        let mut sim = LaneSim::new(&s).unwrap();
        assert!(!sim.advance(200).unwrap());
        assert_eq!(sim.samples(), 200);
        assert_eq!(sim.run().q.len(), 200);
        let mut done = false;
        while !done {
            done = sim.advance(37).unwrap();
        }
        assert!(sim.advance(10).unwrap(), "a finished lane stays finished");
        let streamed = sim.finish();
        assert_eq!(streamed.q.len(), s.steps + 1);
        assert_eq!(format!("{streamed:?}"), format!("{whole:?}"));
        assert!(whole.ghost_path_length() > 0.1, "the car moved {} m", whole.ghost_path_length());
    }
}
