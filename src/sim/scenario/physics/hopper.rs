//! The hopping robot in flight on physics (`hopper_physics`): a closed loop in shape space
//! (hip out, leg out, hip back, leg in), repeated, turns a robot that nothing outside touches.
//! The body's angle comes out of rapier ([`crate::sim::physics::hopper`]); beside it the ghost
//! integrates (1.2.3) along the shape path the robot took, and the angular momentum about the
//! centre of mass is recorded to show it conserved.

use glam::{DQuat, DVec3};
use serde::{Deserialize, Serialize};

use crate::sim::budget;
use crate::sim::draw::{palette, DrawList, Glyph, GlyphKind, Label, Polyline};
use crate::sim::params::{ParamMeta, ParamVisitor, Tunable};
use crate::sim::physics::hopper::{wrap, Ghost, HopperBody, PhysicalHopper, SUBSTEPS};
use crate::sim::run::{Run, Signal};
use crate::sim::scenario::{check_sim, PlotSpec, Progress, Quantity, Results, Scenario, SimSettings};
use crate::sim::SimError;

/// The shape loop (`[stroke]`): four sides of equal duration, hip_swing / hip_rate each.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Stroke {
    /// How far the hip swings out and back, rad.
    pub hip_swing: f64,
    /// How far the lower leg extends and retracts, m.
    pub leg_stroke: f64,
    /// Hip rate v₁ on the swinging sides, rad/s (the leg's rate v₂ makes its side last as long).
    pub hip_rate: f64,
}

impl Default for Stroke {
    fn default() -> Self {
        Stroke { hip_swing: 0.6, leg_stroke: 0.3, hip_rate: 1.0 }
    }
}

impl Tunable for Stroke {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        v.real(ParamMeta::new("hip_swing", "rad", -1.5, 1.5, "hip swing of the loop"), &mut self.hip_swing);
        v.real(ParamMeta::new("leg_stroke", "m", 0.0, 5.0, "leg extension of the loop"), &mut self.leg_stroke);
        v.real(ParamMeta::positive("hip_rate", "rad/s", 0.0, 50.0, "hip rate v₁"), &mut self.hip_rate);
    }
}

impl Stroke {
    /// Duration of one side, s.
    pub fn side(&self) -> f64 {
        self.hip_swing.abs() / self.hip_rate
    }

    /// The inputs (v₁, v₂) of (1.2.3) at time `t`: hip out, leg out, hip back, leg in.
    pub fn input(&self, t: f64) -> [f64; 2] {
        let side = self.side();
        if !(side.is_finite() && side > 0.0) {
            return [0.0; 2];
        }
        let v1 = self.hip_rate * self.hip_swing.signum();
        let v2 = self.leg_stroke / side;
        match ((t / side).floor() as i64).rem_euclid(4) {
            0 => [v1, 0.0],
            1 => [0.0, v2],
            2 => [-v1, 0.0],
            _ => [0.0, -v2],
        }
    }
}

/// What `run --json` reports.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HopperPhysicsResults {
    /// φ(T) − φ(0) of the physical robot, unwrapped, rad: the turn the shape loops gave it.
    pub net_rotation: f64,
    /// The same by (1.2.3) along the shape path taken (the ghost), rad.
    pub net_rotation_kinematic: f64,
    /// Largest |φ − φ_ghost| along the run, rad.
    pub max_model_error: f64,
    /// Largest |L(t) − L(0)| of the angular momentum about the centre of mass, kg·m²/s.
    pub angular_momentum_drift: f64,
    /// The drift over the largest |I ψ̇|, the momentum body and leg exchange.
    pub angular_momentum_drift_relative: f64,
}

/// The scenario.
#[derive(Debug)]
pub struct HopperPhysics {
    /// Step (the physics step) and horizon.
    pub sim: SimSettings,
    /// Start (θ, l_l, φ).
    pub start: [f64; 3],
    /// The shape loop.
    pub stroke: Stroke,
    /// Masses, lengths, motors.
    pub hopper: HopperBody,
    title: Option<String>,
    samples: Vec<Sample>,
    run: Run,
    /// The flight still being simulated while a run streams in.
    stream: Option<Flight>,
}

/// The hopper in flight between two chunks of a run ([`Flight::advance`]): any chunks give the
/// one-shot run bit for bit, since the world and the ghost step exactly as in one call.
struct Flight {
    robot: PhysicalHopper,
    ghost: Ghost,
    /// Steps taken.
    k: usize,
}

impl std::fmt::Debug for Flight {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Flight").field("k", &self.k).finish_non_exhaustive()
    }
}

impl Flight {
    /// The hopper at its start and the first sample.
    fn start(p: &HopperPhysics) -> Result<(Flight, Sample), SimError> {
        let robot = PhysicalHopper::new(&p.hopper, p.start, p.sim.dt)?;
        let m0 = robot.measure();
        let ghost = Ghost::new(&p.hopper, m0.q)?;
        let s = Sample {
            q: m0.q,
            psi: m0.body_angle,
            ghost_phi: m0.q[2],
            momentum: m0.angular_momentum,
            spin: m0.body_spin,
            v: p.stroke.input(0.0),
        };
        Ok((Flight { robot, ghost, k: 0 }, s))
    }

    /// Up to `steps` more steps, their samples pushed onto `samples` (which holds the last one);
    /// true once the horizon is flown.
    fn advance(&mut self, p: &HopperPhysics, samples: &mut Vec<Sample>, steps: usize) -> Result<bool, SimError> {
        let (dt, total) = (p.sim.dt, p.sim.steps());
        let end = (self.k + steps).min(total);
        while self.k < end {
            let k = self.k;
            let Some(&s) = samples.last() else { break };
            let v = p.stroke.input((k as f64 + 0.5) * dt);
            self.robot.step(v);
            let m = self.robot.measure();
            let g = self.ghost.follow(m.q);
            // φ and ψ unwrapped along the run.
            let phi = s.q[2] + wrap(m.q[2] - s.q[2]);
            let psi = s.psi + wrap(m.body_angle - s.psi);
            let s = Sample {
                q: [m.q[0], m.q[1], phi],
                psi,
                ghost_phi: g[2],
                momentum: m.angular_momentum,
                spin: m.body_spin,
                v,
            };
            if !s.q.iter().chain([&s.momentum]).all(|x| x.is_finite()) {
                return Err(SimError::NoSolution(format!("the hopper's state left the finite numbers at step {k}")));
            }
            samples.push(s);
            self.k += 1;
        }
        Ok(self.k >= total)
    }
}

/// One recorded step.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Sample {
    q: [f64; 3],
    psi: f64,
    ghost_phi: f64,
    momentum: f64,
    spin: f64,
    v: [f64; 2],
}

/// Columns of the run.
const RUN_COLUMNS: usize = 11;

impl HopperPhysics {
    /// The family name scene files give in `scenario`.
    pub const KIND: &'static str = "hopper_physics";

    /// A scenario (not yet simulated).
    pub fn new(sim: SimSettings, start: [f64; 3], stroke: Stroke, hopper: HopperBody, title: Option<String>) -> Self {
        HopperPhysics { sim, start, stroke, hopper, title, samples: Vec::new(), run: Run::default(), stream: None }
    }

    /// The run's results (after `simulate`).
    pub fn typed_results(&self) -> HopperPhysicsResults {
        let (first, last) = match (self.samples.first(), self.samples.last()) {
            (Some(a), Some(b)) => (*a, *b),
            _ => (Sample::default_at(self.start), Sample::default_at(self.start)),
        };
        let max = |f: &dyn Fn(&Sample) -> f64| self.samples.iter().map(f).fold(0.0, f64::max);
        let drift = max(&|s| (s.momentum - first.momentum).abs());
        let spin = max(&|s| s.spin.abs());
        HopperPhysicsResults {
            net_rotation: last.q[2] - first.q[2],
            net_rotation_kinematic: last.ghost_phi - first.ghost_phi,
            max_model_error: max(&|s| (s.q[2] - s.ghost_phi).abs()),
            angular_momentum_drift: drift,
            angular_momentum_drift_relative: if spin > 0.0 { drift / spin } else { 0.0 },
        }
    }

    /// The run rebuilt from the samples so far; the flight dropped once complete.
    fn after_chunk(&mut self) -> Result<Progress, SimError> {
        self.run = self.build_run()?;
        if self.samples.len() > self.sim.steps() {
            self.stream = None;
        }
        Ok(super::progress(self.samples.len(), self.sim.dt, self.sim.steps(), self.sim.duration))
    }

    fn build_run(&self) -> Result<Run, SimError> {
        let t: Vec<f64> = (0..self.samples.len()).map(|k| k as f64 * self.sim.dt).collect();
        let col = |name: &str, group: &str, f: &dyn Fn(&Sample) -> f64| {
            Signal::new(name.to_string(), group, self.samples.iter().map(f).collect())
        };
        let cols = vec![
            col("theta", "state", &|s| s.q[0]),
            col("l_l", "state", &|s| s.q[1]),
            col("phi", "state", &|s| s.q[2]),
            col("psi", "state", &|s| s.psi),
            col("v1", "input", &|s| s.v[0]),
            col("v2", "input", &|s| s.v[1]),
            col("ghost_phi", "ghost", &|s| s.ghost_phi),
            col("model_error", "ghost", &|s| s.q[2] - s.ghost_phi),
            col("angular_momentum", "momentum", &|s| s.momentum),
            col("body_spin", "momentum", &|s| s.spin),
            col("leg_length", "state", &|s| self.hopper.upper_leg + s.q[1]),
        ];
        debug_assert_eq!(cols.len(), RUN_COLUMNS);
        Run::from_signals(t, cols).into_finite()
    }
}

impl Sample {
    fn default_at(q: [f64; 3]) -> Self {
        Sample { q, psi: q[2] - q[0], ghost_phi: q[2], momentum: 0.0, spin: 0.0, v: [0.0; 2] }
    }
}

impl Tunable for HopperPhysics {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        self.sim.visit(v);
        let names = [
            ("start.0", "rad", "start θ", 3.0),
            ("start.1", "m", "start l_l", 5.0),
            ("start.2", "rad", "start φ", 3.2),
        ];
        for (i, (name, unit, label, lim)) in names.into_iter().enumerate() {
            let lo = if i == 1 { 0.0 } else { -lim };
            v.real(ParamMeta::new(name, unit, lo, lim, label).labelled(label), &mut self.start[i]);
        }
        v.begin_group("stroke");
        self.stroke.visit(v);
        v.end_group();
        v.begin_group("hopper");
        self.hopper.visit(v);
        v.end_group();
    }
}

impl Scenario for HopperPhysics {
    fn explanation(&self) -> Option<crate::sim::scenario::Explanation> {
        Some(crate::sim::scenario::explain::physics::hopper(self))
    }

    fn kind(&self) -> &'static str {
        Self::KIND
    }

    fn title(&self) -> String {
        self.title.clone().unwrap_or_else(|| "The hopping robot in flight on rigid-body physics".into())
    }

    fn params(&mut self) -> &mut dyn Tunable {
        self
    }

    fn validate(&self) -> Result<(), SimError> {
        let steps = check_sim(&self.sim)?;
        self.hopper.validate("hopper")?;
        if !(self.stroke.side() > 0.0 && self.stroke.side().is_finite()) {
            return Err(SimError::invalid("stroke.hip_swing", "a swing ≠ 0 rad", self.stroke.hip_swing));
        }
        let substeps = steps as f64 * SUBSTEPS as f64;
        if substeps > budget::MAX_STEPS as f64 {
            return Err(SimError::invalid(
                "sim.duration",
                &format!("at most 10^7 physics substeps ({SUBSTEPS} substeps × {steps} steps); a shorter horizon or a larger step"),
                self.sim.duration,
            ));
        }
        // The constructor's own checks (start, step) with their field names.
        PhysicalHopper::new(&self.hopper, self.start, self.sim.dt).map(|_| ())?;
        budget::check_recording("sim.dt", steps as f64 + 1.0, RUN_COLUMNS, self.sim.dt)
    }

    fn simulate_validated(&mut self) -> Result<(), SimError> {
        self.stream = None;
        let (mut flight, first) = Flight::start(self)?;
        let mut samples = Vec::with_capacity(self.sim.steps() + 1);
        samples.push(first);
        flight.advance(self, &mut samples, self.sim.steps())?;
        self.samples = samples;
        self.run = self.build_run()?;
        Ok(())
    }

    /// The hopper's first `first` seconds flown and shown at once; [`Scenario::stream`] goes on.
    fn begin_streaming(&mut self, first: f64) -> Result<Progress, SimError> {
        self.check_params()?;
        self.stream = None;
        let (mut flight, s0) = Flight::start(self)?;
        let mut samples = vec![s0];
        let steps = super::samples_in(first, self.sim.dt, self.sim.steps());
        let result = flight.advance(self, &mut samples, steps);
        self.samples = samples;
        if let Err(e) = result {
            self.samples.clear();
            self.run = Run::default();
            return Err(e);
        }
        self.stream = Some(flight);
        self.after_chunk()
    }

    fn stream(&mut self, seconds: f64) -> Result<Progress, SimError> {
        if let Some(mut flight) = self.stream.take() {
            let steps = super::samples_in(seconds, self.sim.dt, self.sim.steps());
            let mut samples = std::mem::take(&mut self.samples);
            let result = flight.advance(self, &mut samples, steps);
            self.samples = samples;
            result?;
            self.stream = Some(flight);
            return self.after_chunk();
        }
        Ok(super::progress(self.samples.len(), self.sim.dt, self.sim.steps(), self.sim.duration))
    }

    fn run(&self) -> &Run {
        &self.run
    }

    fn duration(&self) -> f64 {
        self.sim.duration
    }

    fn draw(&self, t: f64, out: &mut DrawList) {
        out.clear();
        let k = self.run.index_at(t);
        let Some(s) = self.samples.get(k.min(self.samples.len().saturating_sub(1))) else { return };
        let hip = DVec3::new(0.0, 0.0, 1.5 * (self.hopper.upper_leg + self.stroke.leg_stroke + self.start[1]));
        // The glyph turns the body by φ − π/2 + hip_angle; the physics' body angle is ψ = φ − θ.
        let glyph = |q: [f64; 3], phi: f64| GlyphKind::Hopper {
            hip_angle: -q[0],
            leg_angle: phi,
            upper: self.hopper.upper_leg,
            lower: q[1],
        };
        out.glyphs.push(Glyph {
            kind: glyph(s.q, s.ghost_phi),
            p_in_world: hip,
            world_from_body: DQuat::IDENTITY,
            color: [0.55, 0.55, 0.6, 0.35],
        });
        out.glyphs.push(Glyph {
            kind: glyph(s.q, s.q[2]),
            p_in_world: hip,
            world_from_body: DQuat::IDENTITY,
            color: palette::vehicle(0),
        });
        // The foot's path around the hip (the body's frame turns under it), the horizontal φ is
        // read from, and the leg's direction at the start: the angle between the start line and
        // the leg after a loop is the net rotation.
        let foot = |q: &[f64; 3]| hip + DVec3::new(q[2].cos(), 0.0, -q[2].sin()) * (self.hopper.upper_leg + q[1]);
        let reach = 1.2 * (self.hopper.upper_leg + self.start[1] + self.stroke.leg_stroke);
        out.lines.push(Polyline {
            points: vec![hip - DVec3::X * reach, hip + DVec3::X * reach],
            color: [0.4, 0.4, 0.45, 0.8],
            width: 1.5,
            dashed: true,
        });
        out.lines.push(Polyline {
            points: vec![hip, foot(&self.start)],
            color: palette::RED,
            width: 1.5,
            dashed: true,
        });
        let end = k.min(self.samples.len() - 1) + 1;
        let stride = (self.samples.len() / 1500).max(1);
        out.lines.push(Polyline {
            points: (0..end)
                .step_by(stride)
                .chain(std::iter::once(end - 1))
                .map(|j| foot(&self.samples[j].q))
                .collect(),
            color: palette::vehicle(0),
            width: 2.0,
            dashed: false,
        });
        out.labels.push(Label {
            p_in_world: hip + DVec3::new(0.0, 0.0, 0.6),
            text: format!("Δφ {:.3} rad, (1.2.3) {:.3}", s.q[2] - self.start[2], s.ghost_phi - self.start[2]),
            color: palette::BLACK,
        });
        out.focus = Some(hip);
        out.retain_finite();
    }

    fn plots(&self) -> Vec<PlotSpec> {
        vec![
            PlotSpec::time("Leg angle φ: physics and (1.2.3)", "rad", &["phi", "ghost_phi"]),
            PlotSpec::time("Model error φ − φ_ghost", "rad", &["model_error"]),
            PlotSpec::time(
                "Angular momentum about the centre of mass, and the body's spin I ψ̇",
                "kg·m²/s",
                &["angular_momentum", "body_spin"],
            ),
            PlotSpec::time("Shape: hip angle θ and lower leg l_l", "rad, m", &["theta", "l_l"]),
            PlotSpec::time("Inputs v₁ = θ̇, v₂ = l̇_l", "rad/s, m/s", &["v1", "v2"]),
        ]
    }

    fn quantities(&self) -> Vec<Quantity> {
        let r = self.typed_results();
        vec![
            Quantity::new(
                "net rotation (physics / (1.2.3))",
                format!("{:.5} / {:.5} rad", r.net_rotation, r.net_rotation_kinematic),
            ),
            Quantity::new("max model error", format!("{:.2e} rad", r.max_model_error)),
            Quantity::new(
                "angular momentum drift",
                format!(
                    "{:.2e} kg·m²/s ({:.1e} of the body's spin)",
                    r.angular_momentum_drift, r.angular_momentum_drift_relative
                ),
            ),
        ]
    }

    fn final_state(&self) -> Vec<f64> {
        self.samples.last().map(|s| s.q.to_vec()).unwrap_or_default()
    }

    fn results(&self) -> Results {
        Results::HopperPhysics(self.typed_results())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The stroke's sides: out, extend, back, retract, each `side` long, then again.
    #[test]
    fn the_stroke_runs_its_four_sides_in_turn() {
        let s = Stroke::default();
        let side = s.side();
        assert_eq!(s.input(0.5 * side), [1.0, 0.0]);
        assert_eq!(s.input(1.5 * side), [0.0, 0.5]);
        assert_eq!(s.input(2.5 * side), [-1.0, 0.0]);
        assert_eq!(s.input(3.5 * side), [0.0, -0.5]);
        assert_eq!(s.input(4.5 * side), [1.0, 0.0]);
        let flat = Stroke { hip_swing: 0.0, ..s };
        assert_eq!(flat.input(1.0), [0.0, 0.0]);
    }

    /// Two loops turn the robot twice as far as one, as (1.2.3) does, and the momentum holds
    /// to 1e-6 of the body's spin over both (issue 17; measured 3e-10 at dt = 2 ms).
    #[test]
    fn loops_add_up_their_turns() {
        let sim = |loops: f64| SimSettings { dt: 0.002, duration: loops * 4.0 * Stroke::default().side() };
        let mut one = HopperPhysics::new(sim(1.0), [0.0, 0.1, 1.3], Stroke::default(), HopperBody::default(), None);
        let mut two = HopperPhysics::new(sim(2.0), [0.0, 0.1, 1.3], Stroke::default(), HopperBody::default(), None);
        one.simulate().unwrap();
        two.simulate().unwrap();
        let (a, b) = (one.typed_results(), two.typed_results());
        assert!(a.net_rotation.abs() > 0.05, "{a:?}");
        assert!((b.net_rotation - 2.0 * a.net_rotation).abs() < 0.01 * a.net_rotation.abs(), "{a:?} {b:?}");
        assert!((a.net_rotation - a.net_rotation_kinematic).abs() < 0.01 * a.net_rotation.abs(), "{a:?}");
        assert!(b.angular_momentum_drift_relative < 1e-6, "{b:?}");
    }

    /// A zero swing, a negative lower leg at the start and a zero body mass are errors naming
    /// the field.
    #[test]
    fn bad_scenes_name_the_field() {
        let sim = SimSettings { dt: 0.002, duration: 1.0 };
        let cases = [
            (
                HopperPhysics::new(
                    sim,
                    [0.0, 0.1, 1.3],
                    Stroke { hip_swing: 0.0, ..Stroke::default() },
                    HopperBody::default(),
                    None,
                ),
                "stroke.hip_swing",
            ),
            (HopperPhysics::new(sim, [0.0, -0.1, 1.3], Stroke::default(), HopperBody::default(), None), "start.1"),
            (
                HopperPhysics::new(
                    sim,
                    [0.0, 0.1, 1.3],
                    Stroke::default(),
                    HopperBody { body_mass: 0.0, ..HopperBody::default() },
                    None,
                ),
                "hopper.body_mass",
            ),
        ];
        for (mut s, field) in cases {
            let e = s.simulate().unwrap_err().to_string();
            assert!(e.contains(field), "{e} should name {field}");
        }
    }
}
