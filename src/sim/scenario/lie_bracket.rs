//! The Lie-bracket motion of section 2.2 / Fig. 2.1, shown on the unicycle and the car.
//!
//! Each vehicle flows along g1, g2, −g1, −g2 for ε seconds each (one cycle); the net displacement
//! after a cycle is ε²[g1, g2] + O(ε³) by (2.2.1). With `repeat`, cycles follow each other over the
//! whole horizon so that the sideways creep (unicycle) and the rotation (car) accumulate visibly.

use crate::sim::draw::{palette, yaw, DrawList, Glyph, GlyphKind, Label, Polyline, Surface};
use crate::sim::math::expr::ExprVec;
use crate::sim::math::lie::{bracket_motion, check_1_1_3, closure_rank, frobenius_nonholonomic};
use crate::sim::model::car::{Car, Drive};
use crate::sim::model::hopping::Hopper;
use crate::sim::model::unicycle::Unicycle;
use crate::sim::model::ControlAffine;
use crate::sim::params::{ParamMeta, ParamVisitor, Tunable};
use crate::sim::run::Run;
use crate::sim::scenario::{check_sim, fmt_vec, xy_path, PlotSpec, Quantity, Scenario, SimSettings};
use crate::sim::SimError;
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Parameters of the Lie-bracket scene (`[lie_bracket]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LieBracketParams {
    /// Flow time ε of each of the four legs (s). The net displacement grows like ε².
    pub epsilon: f64,
    /// Wheelbase l of the car (m). The car's bracket [g1, g2] turns it by −ε²/(l cos²φ).
    pub wheelbase: f64,
    /// Unicycle start (x m, y m, θ rad).
    pub unicycle_start: [f64; 3],
    /// Car start (x m, y m, θ rad, φ rad).
    pub car_start: [f64; 4],
    /// Hopping robot start in flight (1.2.3): hip angle θ rad, lower-leg length l_l m, leg angle φ rad.
    pub hopper_start: [f64; 3],
    /// Where the hopping robot is drawn (x m, y m, height m); it is in flight, its centre fixed.
    pub hopper_position: [f64; 3],
    /// Repeat the cycle over the whole horizon (true) or run one cycle and rest (false).
    pub repeat: bool,
}

impl Default for LieBracketParams {
    fn default() -> Self {
        LieBracketParams {
            epsilon: 0.5,
            wheelbase: 1.0,
            unicycle_start: [0.0, 0.0, 0.0],
            car_start: [0.0, 3.0, 0.0, 0.0],
            hopper_start: [0.0, 0.5, 1.2],
            hopper_position: [3.5, 1.5, 1.2],
            repeat: true,
        }
    }
}

/// What one vehicle did in the scene.
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleOutcome {
    /// `"unicycle"` or `"car"`.
    pub name: &'static str,
    /// q(4ε) − q(0) over the first cycle.
    pub net_displacement: Vec<f64>,
    /// ε²[g1, g2](q(0)), the prediction of (2.2.1).
    pub bracket_prediction: Vec<f64>,
    /// Rank of the involutive closure at the start (Theorem 1).
    pub closure_rank: usize,
    /// Degree of nonholonomy at the start.
    pub degree_of_nonholonomy: Option<usize>,
    /// Whether the exactness test (1.1.3) holds at the start.
    pub test_1_1_3_holds: bool,
    /// Nonholonomic by Frobenius (closure rank larger than the number of fields).
    pub nonholonomic: bool,
}

/// What `run --json` reports for the Lie-bracket scene, per vehicle by name.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LieBracketResults {
    /// ε of the cycle (s).
    pub epsilon: f64,
    /// q(4ε) − q(0) over the first cycle.
    pub net_displacement: std::collections::BTreeMap<String, Vec<f64>>,
    /// ε²[g1, g2](q(0)), the prediction of (2.2.1).
    pub bracket_prediction: std::collections::BTreeMap<String, Vec<f64>>,
    /// Theorem 1, the degree of nonholonomy and the test (1.1.3) at the start.
    pub controllability: std::collections::BTreeMap<String, Controllability>,
}

/// One vehicle's controllability figures at its start.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Controllability {
    /// Rank of the involutive closure (Theorem 1).
    pub closure_rank: usize,
    /// Degree of nonholonomy.
    pub degree_of_nonholonomy: Option<usize>,
    /// Whether the exactness test (1.1.3) holds.
    pub test_1_1_3_holds: bool,
    /// Nonholonomic by Frobenius.
    pub nonholonomic: bool,
}

/// The Lie-bracket scenario: a unicycle, a car and a hopping robot performing the four-flow
/// cycle of Fig. 2.1.
#[derive(Debug, Clone)]
pub struct LieBracket {
    /// Step and horizon.
    pub sim: SimSettings,
    /// Parameters.
    pub params: LieBracketParams,
    title: Option<String>,
    run: Run,
    outcomes: Vec<VehicleOutcome>,
}

/// One vehicle's repeated cycles: sample times and states, and the first cycle's net displacement
/// and bracket prediction.
struct CyclePath {
    t: Vec<f64>,
    q: Vec<Vec<f64>>,
    net: Vec<f64>,
    pred: Vec<f64>,
}

/// A vehicle of the scene: its name, model, start and state names.
struct VehicleSpec<'a> {
    name: &'static str,
    sys: &'a dyn ControlAffine,
    q0: &'a [f64],
    states: &'a [&'a str],
}

/// Inputs (v1, v2) of leg `k` of the cycle: g1, g2, −g1, −g2.
fn leg_inputs(k: usize) -> [f64; 2] {
    match k % 4 {
        0 => [1.0, 0.0],
        1 => [0.0, 1.0],
        2 => [-1.0, 0.0],
        _ => [0.0, -1.0],
    }
}

impl LieBracket {
    /// The run's results (after `simulate`).
    pub fn typed_results(&self) -> LieBracketResults {
        let per = |f: &dyn Fn(&VehicleOutcome) -> Vec<f64>| {
            self.outcomes.iter().map(|o| (o.name.to_string(), f(o))).collect()
        };
        LieBracketResults {
            epsilon: self.params.epsilon,
            net_displacement: per(&|o| o.net_displacement.clone()),
            bracket_prediction: per(&|o| o.bracket_prediction.clone()),
            controllability: self
                .outcomes
                .iter()
                .map(|o| {
                    let c = Controllability {
                        closure_rank: o.closure_rank,
                        degree_of_nonholonomy: o.degree_of_nonholonomy,
                        test_1_1_3_holds: o.test_1_1_3_holds,
                        nonholonomic: o.nonholonomic,
                    };
                    (o.name.to_string(), c)
                })
                .collect(),
        }
    }

    /// The family name scene files give in `scenario`.
    pub const KIND: &'static str = "lie_bracket";

    /// A scenario from its settings (not yet simulated).
    pub fn new(sim: SimSettings, params: LieBracketParams, title: Option<String>) -> Self {
        LieBracket { sim, params, title, run: Run::default(), outcomes: Vec::new() }
    }

    /// What each vehicle did (after [`Scenario::simulate`]).
    pub fn outcomes(&self) -> &[VehicleOutcome] {
        &self.outcomes
    }

    fn car(&self) -> Car {
        Car { wheelbase: self.params.wheelbase, drive: Drive::Rear }
    }

    /// Runs the cycles for one vehicle: times and states on the cycle's own grid, held to the end.
    fn vehicle_path(&self, fields: &[ExprVec], q0: &[f64], cycles: usize) -> Result<CyclePath, SimError> {
        let eps = self.params.epsilon;
        let mut t_all: Vec<f64> = Vec::new();
        let mut q_all: Vec<Vec<f64>> = Vec::new();
        let mut q = q0.to_vec();
        let mut first: Option<(Vec<f64>, Vec<f64>)> = None;
        for c in 0..cycles {
            let m = bracket_motion(&fields[0], &fields[1], &q, eps, self.sim.dt)?;
            let t_off = c as f64 * 4.0 * eps;
            let skip = usize::from(c > 0);
            for (t, p) in m.t.iter().zip(&m.path).skip(skip) {
                t_all.push(t_off + t);
                q_all.push(p.clone());
            }
            if first.is_none() {
                first = Some((m.net_displacement.clone(), m.prediction.clone()));
            }
            if let Some(last) = m.path.last() {
                q = last.clone();
            }
        }
        let (net, pred) = first.unwrap_or_default();
        Ok(CyclePath { t: t_all, q: q_all, net, pred })
    }

    fn start_outcome(
        name: &'static str,
        sys: &dyn ControlAffine,
        q0: &[f64],
        net: Vec<f64>,
        pred: Vec<f64>,
    ) -> VehicleOutcome {
        let fields = sys.fields();
        let closure = closure_rank(&fields, q0, q0.len());
        let integrable = check_1_1_3(&sys.constraints(), q0);
        VehicleOutcome {
            name,
            net_displacement: net,
            bracket_prediction: pred,
            closure_rank: closure.rank,
            degree_of_nonholonomy: closure.degree_of_nonholonomy,
            test_1_1_3_holds: integrable.holds,
            nonholonomic: frobenius_nonholonomic(&fields, q0),
        }
    }

    fn state_at(&self, prefix: &str, names: &[&str], t: f64) -> Vec<f64> {
        names.iter().map(|n| self.run.value_at(&format!("{prefix}.{n}"), t).unwrap_or(f64::NAN)).collect()
    }

    fn trail(&self, prefix: &str, t: f64) -> Vec<DVec3> {
        let end = self.run.index_at(t) + 1;
        xy_path(&self.run, &format!("{prefix}.x"), &format!("{prefix}.y"), end, 0.02, DVec3::ZERO)
    }
}

const UNICYCLE_STATES: [&str; 3] = ["x", "y", "theta"];
const CAR_STATES: [&str; 4] = ["x", "y", "theta", "phi"];
const HOPPER_STATES: [&str; 3] = ["theta", "l_l", "phi"];

impl Tunable for LieBracket {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        self.sim.visit(v);
        let p = &mut self.params;
        v.begin_group("lie_bracket");
        v.real(ParamMeta::positive("epsilon", "s", 0.0, 1.5, "flow time of each leg g1, g2, -g1, -g2"), &mut p.epsilon);
        v.real(ParamMeta::positive("wheelbase", "m", 0.0, 10.0, "car wheelbase l"), &mut p.wheelbase);
        v.real(
            ParamMeta::new("unicycle_start.2", "rad", -1.5, 1.5, "unicycle start heading θ")
                .labelled("unicycle start θ"),
            &mut p.unicycle_start[2],
        );
        v.real(
            ParamMeta::new("car_start.2", "rad", -1.5, 1.5, "car start heading θ").labelled("car start θ"),
            &mut p.car_start[2],
        );
        v.real(
            ParamMeta::new("car_start.3", "rad", -1.2, 1.2, "car start steering angle φ").labelled("car start φ"),
            &mut p.car_start[3],
        );
        v.real(
            ParamMeta::new("hopper_start.1", "m", 0.0, 2.0, "hopper lower-leg length l_l").labelled("hopper start l_l"),
            &mut p.hopper_start[1],
        );
        v.flag(ParamMeta::new("repeat", "", 0.0, 1.0, "repeat the cycle over the horizon"), &mut p.repeat);
        v.end_group();
    }
}

impl Scenario for LieBracket {
    fn kind(&self) -> &'static str {
        Self::KIND
    }

    fn title(&self) -> String {
        self.title.clone().unwrap_or_else(|| "Lie-bracket motion (section 2.2, Fig. 2.1)".into())
    }

    fn params(&mut self) -> &mut dyn Tunable {
        self
    }

    fn validate(&self) -> Result<(), SimError> {
        let steps = check_sim(&self.sim)?;
        let p = &self.params;
        let all_finite = p.unicycle_start.iter().chain(&p.car_start).chain(&p.hopper_start).all(|v| v.is_finite());
        if !all_finite {
            return Err(SimError::invalid("lie_bracket.unicycle_start", "finite numbers", "a non-finite value"));
        }
        if 4.0 * p.epsilon > self.sim.duration + 1e-12 {
            return Err(SimError::invalid(
                "lie_bracket.epsilon",
                &format!("at most sim.duration / 4 = {} s (one cycle must fit the horizon)", self.sim.duration / 4.0),
                p.epsilon,
            ));
        }
        if p.epsilon < self.sim.dt {
            return Err(SimError::invalid(
                "lie_bracket.epsilon",
                &format!("a flow time of at least one step, sim.dt = {} s", self.sim.dt),
                p.epsilon,
            ));
        }
        // Every leg in whole steps: the cycles fill the horizon (with `repeat`) in about as many
        // samples as its steps, never more than twice.
        let cycles = if p.repeat { ((self.sim.duration + 1e-9) / (4.0 * p.epsilon)).floor() } else { 1.0 };
        let samples = (cycles * 4.0 * (p.epsilon / self.sim.dt).ceil()).max(steps as f64) + 1.0;
        // Three vehicles' states and inputs on one time grid.
        let columns = 1 + UNICYCLE_STATES.len() + CAR_STATES.len() + HOPPER_STATES.len() + 6;
        crate::sim::budget::check_recording("sim.dt", samples, columns, self.sim.dt)
    }

    fn simulate_validated(&mut self) -> Result<(), SimError> {
        let p = self.params.clone();
        let cycle = 4.0 * p.epsilon;
        let cycles = if p.repeat { ((self.sim.duration + 1e-9) / cycle).floor() as usize } else { 1 };
        let hopper = Hopper::default();
        let car = self.car();
        let vehicles = [
            VehicleSpec { name: "unicycle", sys: &Unicycle, q0: &p.unicycle_start, states: &UNICYCLE_STATES },
            VehicleSpec { name: "car", sys: &car, q0: &p.car_start, states: &CAR_STATES },
            VehicleSpec { name: "hopper", sys: &hopper, q0: &p.hopper_start, states: &HOPPER_STATES },
        ];
        let mut paths = Vec::new();
        let mut outcomes = Vec::new();
        let mut names: Vec<String> = Vec::new();
        let mut groups: Vec<&str> = Vec::new();
        for v in &vehicles {
            let c = self.vehicle_path(&v.sys.fields(), v.q0, cycles)?;
            outcomes.push(Self::start_outcome(v.name, v.sys, v.q0, c.net, c.pred));
            paths.push((c.t, c.q));
            names.extend(v.states.iter().map(|n| format!("{}.{n}", v.name)));
            groups.extend(std::iter::repeat_n("state", v.states.len()));
        }
        for v in &vehicles {
            for u in ["v1", "v2"] {
                names.push(format!("{}.{u}", v.name));
                groups.push("input");
            }
        }
        let mut run = Run::with_signals(names.iter().map(|s| s.as_str()).zip(groups));
        let dt = self.sim.dt;
        let mut row = Vec::with_capacity(names.len());
        // Every vehicle runs on the same grid (same ε and dt): the first one's times serve all.
        let times = paths[0].0.clone();
        let n_moving = times.len();
        for (k, &t) in times.iter().enumerate() {
            row.clear();
            for (_, q) in &paths {
                row.extend_from_slice(&q[k.min(q.len() - 1)]);
            }
            // Inputs of the leg the interval (t, t + h] belongs to (h ≥ dt/2); zero at rest.
            let leg = if k + 1 < n_moving {
                ((t + 0.5 * dt.min(p.epsilon)) / p.epsilon).floor() as usize
            } else {
                4 * cycles
            };
            let u = if leg < 4 * cycles { leg_inputs(leg) } else { [0.0, 0.0] };
            for _ in &paths {
                row.extend_from_slice(&u);
            }
            run.push(t, &row);
        }
        // Rest until the end of the horizon.
        let mut rest: Vec<f64> = paths.iter().flat_map(|(_, q)| q[q.len() - 1].clone()).collect();
        rest.extend(std::iter::repeat_n(0.0, 2 * paths.len()));
        let mut t = times[n_moving - 1];
        while t + dt <= self.sim.duration + 1e-9 {
            t += dt;
            run.push(t, &rest);
        }
        let run = run.into_finite()?;
        self.outcomes = outcomes;
        self.run = run;
        Ok(())
    }

    fn run(&self) -> &Run {
        &self.run
    }

    fn duration(&self) -> f64 {
        self.sim.duration
    }

    fn draw(&self, t: f64, out: &mut DrawList) {
        out.clear();
        let p = &self.params;
        let (cu, cc) = ([p.unicycle_start[0], p.unicycle_start[1]], [p.car_start[0], p.car_start[1]]);
        let center = [(cu[0] + cc[0]) / 2.0, (cu[1] + cc[1]) / 2.0];
        out.surfaces.push(Surface::Ground { center, half_extent: 7.0, spacing: 0.5 });
        if self.run.is_empty() {
            return;
        }
        let qu = self.state_at("unicycle", &UNICYCLE_STATES, t);
        let qc = self.state_at("car", &CAR_STATES, t);
        out.lines.push(Polyline { points: self.trail("unicycle", t), color: palette::BLUE, width: 2.0, dashed: false });
        out.lines.push(Polyline { points: self.trail("car", t), color: palette::ORANGE, width: 2.0, dashed: false });
        out.glyphs.push(Glyph {
            kind: GlyphKind::Unicycle { radius: 0.25 },
            p_in_world: DVec3::new(qu[0], qu[1], 0.0),
            world_from_body: yaw(qu[2]),
            color: palette::BLUE,
        });
        out.glyphs.push(Glyph {
            kind: GlyphKind::Car { wheelbase: p.wheelbase, steer: qc[3] },
            p_in_world: DVec3::new(qc[0], qc[1], 0.0),
            world_from_body: yaw(qc[2]),
            color: palette::ORANGE,
        });
        let qh = self.state_at("hopper", &HOPPER_STATES, t);
        let hp = DVec3::from_array(p.hopper_position);
        let hopper = Hopper::default();
        out.glyphs.push(Glyph {
            kind: GlyphKind::Hopper { hip_angle: qh[0], leg_angle: qh[2], upper: hopper.upper_leg, lower: qh[1] },
            p_in_world: hp,
            world_from_body: glam::DQuat::IDENTITY,
            color: palette::GREEN,
        });
        // The fields, their brackets and one cycle's prediction against what was measured.
        crate::sim::scenario::lie_arrows::draw_geometry(self, t, out);
        for (name, anchor) in [("unicycle", cu), ("car", cc), ("hopper", [hp.x, hp.y])] {
            out.labels.push(Label {
                p_in_world: DVec3::new(anchor[0], anchor[1], 0.0) - DVec3::new(0.0, 0.6, 0.0),
                text: name.to_string(),
                color: palette::BLACK,
            });
        }
        out.focus = Some(DVec3::new(center[0], center[1], 0.0));
    }

    fn plots(&self) -> Vec<PlotSpec> {
        vec![
            PlotSpec::time("Unicycle state", "x, y (m), θ (rad)", &["unicycle.x", "unicycle.y", "unicycle.theta"]),
            PlotSpec::time("Car state", "x, y (m), θ, φ (rad)", &["car.x", "car.y", "car.theta", "car.phi"]),
            PlotSpec::time("Hopper state", "θ, φ (rad), l_l (m)", &["hopper.theta", "hopper.l_l", "hopper.phi"]),
            PlotSpec::time("Inputs", "v1, v2", &["unicycle.v1", "unicycle.v2"]),
            PlotSpec {
                title: "Paths".into(),
                y_label: "y (m)".into(),
                signals: Vec::new(),
                xy: vec![("unicycle.x".into(), "unicycle.y".into()), ("car.x".into(), "car.y".into())],
                colors: vec![palette::BLUE, palette::ORANGE],
                diagrams: Default::default(),
                marks: Default::default(),
                group: String::new(),
            },
        ]
    }

    fn quantities(&self) -> Vec<Quantity> {
        let eps = self.params.epsilon;
        let mut q = vec![Quantity::new("ε", format!("{eps} s"))];
        for o in &self.outcomes {
            let err: f64 = o
                .net_displacement
                .iter()
                .zip(&o.bracket_prediction)
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
                .sqrt();
            q.push(Quantity::new(format!("{}: (1.1.3) holds", o.name), o.test_1_1_3_holds));
            q.push(Quantity::new(format!("{}: nonholonomic (Frobenius)", o.name), o.nonholonomic));
            q.push(Quantity::new(
                format!("{}: closure rank / dim", o.name),
                format!("{} / {}", o.closure_rank, o.net_displacement.len()),
            ));
            if let Some(d) = o.degree_of_nonholonomy {
                q.push(Quantity::new(format!("{}: degree of nonholonomy", o.name), d));
            }
            q.push(Quantity::new(format!("{}: net displacement", o.name), fmt_vec(&o.net_displacement)));
            q.push(Quantity::new(format!("{}: ε²[g1,g2] (2.2.1)", o.name), fmt_vec(&o.bracket_prediction)));
            q.push(Quantity::new(format!("{}: |net − ε²[g1,g2]| / ε³", o.name), format!("{:.4}", err / eps.powi(3))));
        }
        q
    }

    fn final_state(&self) -> Vec<f64> {
        let t = self.sim.duration;
        let mut v = self.state_at("unicycle", &UNICYCLE_STATES, t);
        v.extend(self.state_at("car", &CAR_STATES, t));
        v.extend(self.state_at("hopper", &HOPPER_STATES, t));
        v
    }

    fn results(&self) -> crate::sim::scenario::Results {
        crate::sim::scenario::Results::LieBracket(self.typed_results())
    }

    fn explanation(&self) -> Option<crate::sim::scenario::Explanation> {
        Some(crate::sim::scenario::explain::lie_bracket::explain(self))
    }

    /// The start of every flow leg (every ε), and the end of the last.
    fn stage_times(&self) -> Vec<f64> {
        let eps = self.params.epsilon;
        let end = self.run.t.last().copied().unwrap_or(0.0);
        let legs = if eps > 0.0 { ((end + 1e-9) / eps).floor() as usize } else { 0 };
        (0..=legs.min(100_000)).map(|k| k as f64 * eps).filter(|t| *t <= end + 1e-9).collect()
    }
}
