//! Chained-system scenarios of chapters 4–5, and how any chained state is shown.
//!
//! - `smooth_stabiliser` (this file): the chapter-4 controller from one initial state, with the
//!   memory function, the model difference of Fig. 4.1e and the cost of Theorem 4.
//! - `stabiliser_comparison` ([`super::comparison`]): every controller of section 4.5 from one state.
//! - `saturated_stabiliser` ([`super::saturated`]): the chapter-5 controller.
//!
//! **Views** (`[vehicle] kind`): `"chain"` draws the state itself as a point moving in the space of
//! (x1, x2, x3) of (4.1.1) (for n > 3 the first three coordinates); `"unicycle"` (n = 3) and `"car"`
//! (n = 4) draw the physical vehicle whose chained form the state is, through the transforms of
//! section 1.3 (4.1.1 order → 1.3.1 order → unicycle or car). A physical view may give its start
//! as the vehicle's pose (`[vehicle] start`) instead of `initial_state`; the pose is then what the
//! panel edits and what dragging the vehicle moves.

use crate::scene::SceneConfig;
use crate::sim::control::chained::metrics::settling_time;
use crate::sim::control::chained::smooth::{analyse, AnalysisStream, SmoothAnalysis, SmoothLaw, SmoothParams};
use crate::sim::control::chained::{simulate_law_observed, LawRun, States};
use crate::sim::draw::{palette, yaw, DrawList, Glyph, GlyphKind, Label, Polyline, Rgba, Surface};
use crate::sim::model::car::{car_from_chained, chained_from_car};
use crate::sim::model::chained::{chained_from_reordered, reordered_from_chained};
use crate::sim::model::unicycle::{chained_from_unicycle, unicycle_from_chained};
use crate::sim::params::{ParamMeta, ParamVisitor, Tunable};
use crate::sim::run::Run;
use crate::sim::scenario::{check_sim, fmt_vec, Handle, PlotSpec, Quantity, Scenario, SimSettings};
use crate::sim::SimError;
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// How a chained state is shown (`[vehicle]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct VehicleView {
    /// `"chain"`, `"unicycle"` (n = 3) or `"car"` (n = 4).
    pub kind: String,
    /// Wheelbase l of the car view (m).
    pub wheelbase: f64,
    /// The vehicle's start pose instead of `initial_state`: unicycle (x, y, θ), car (x, y, θ, φ).
    pub start: Option<Vec<f64>>,
}

impl Default for VehicleView {
    fn default() -> Self {
        VehicleView { kind: "chain".into(), wheelbase: 1.0, start: None }
    }
}

/// The view kinds, as scene files spell them.
pub const VIEW_KINDS: [&str; 3] = ["chain", "unicycle", "car"];

/// A parsed view.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum View {
    /// The abstract chain.
    Chain,
    /// A unicycle (n = 3).
    Unicycle,
    /// A car with wheelbase l (n = 4).
    Car(f64),
}

impl VehicleView {
    /// Parses and checks the view against the order `n` of the system.
    pub fn view(&self, n: usize) -> Result<View, SimError> {
        let v = match self.kind.as_str() {
            "chain" => View::Chain,
            "unicycle" => View::Unicycle,
            "car" => View::Car(self.wheelbase),
            other => {
                return Err(SimError::invalid(
                    "vehicle.kind",
                    "one of \"chain\", \"unicycle\", \"car\"",
                    format!("\"{other}\""),
                ))
            }
        };
        let need = match v {
            View::Chain => None,
            View::Unicycle => Some(3),
            View::Car(l) => {
                if !(l > 0.0 && l.is_finite()) {
                    return Err(SimError::invalid("vehicle.wheelbase", "a positive number (m)", l));
                }
                Some(4)
            }
        };
        if let Some(k) = need {
            if n != k {
                return Err(SimError::invalid(
                    "vehicle.kind",
                    &format!("a view whose chained form has the system's order (the {} view needs n = {k})", self.kind),
                    format!("n = {n}"),
                ));
            }
        }
        Ok(v)
    }
}

impl View {
    /// The chained state (4.1.1 order) of a physical pose.
    pub fn reordered_from_pose(self, q: &[f64]) -> Result<Vec<f64>, SimError> {
        let bad = |e: SimError| match e {
            SimError::Singular { what, at } => {
                SimError::invalid("vehicle.start", &format!("a pose off the singular set ({what})"), at)
            }
            o => o,
        };
        match self {
            View::Chain => Ok(q.to_vec()),
            View::Unicycle => {
                let q: [f64; 3] =
                    q.try_into().map_err(|_| SimError::invalid("vehicle.start", "3 entries (x, y, θ)", q.len()))?;
                Ok(reordered_from_chained(&chained_from_unicycle(q).map_err(bad)?))
            }
            View::Car(l) => {
                let q: [f64; 4] =
                    q.try_into().map_err(|_| SimError::invalid("vehicle.start", "4 entries (x, y, θ, φ)", q.len()))?;
                Ok(reordered_from_chained(&chained_from_car(q, l).map_err(bad)?))
            }
        }
    }

    /// The physical pose of a chained state (4.1.1 order); the state itself for the chain view.
    pub fn pose(self, x: &[f64]) -> Vec<f64> {
        match self {
            View::Chain => x.to_vec(),
            View::Unicycle => {
                let z = chained_from_reordered(x);
                unicycle_from_chained([z[0], z[1], z[2]]).to_vec()
            }
            View::Car(l) => {
                let z = chained_from_reordered(x);
                car_from_chained([z[0], z[1], z[2], z[3]], l).to_vec()
            }
        }
    }

    /// Names of the pose's entries.
    pub fn pose_names(self, n: usize) -> Vec<String> {
        match self {
            View::Chain => (1..=n).map(|i| format!("x{i}")).collect(),
            View::Unicycle => ["x", "y", "theta"].iter().map(|s| s.to_string()).collect(),
            View::Car(_) => ["x", "y", "theta", "phi"].iter().map(|s| s.to_string()).collect(),
        }
    }

    /// A display point of a chained state: (x1, x2, x3) for the chain, (x, y, 0) otherwise.
    fn point(self, x: &[f64]) -> DVec3 {
        match self {
            View::Chain => DVec3::new(x[0], x.get(1).copied().unwrap_or(0.0), x.get(2).copied().unwrap_or(0.0)),
            _ => {
                let q = self.pose(x);
                DVec3::new(q[0], q[1], 0.0)
            }
        }
    }
}

/// One trajectory to draw: a name, a colour, the states (4.1.1 order) per sample.
pub struct Actor<'a> {
    /// Legend name drawn beside it.
    pub name: &'a str,
    /// Colour.
    pub color: Rgba,
    /// States per sample.
    pub x: &'a States,
}

/// Most points of a drawn path.
const PATH_POINTS: usize = 1500;

/// Draws actors in `view` at sample index `k` (trail so far, whole path faint, glyph), the goal
/// (the origin) and, for the chain view, the axes.
pub fn draw_actors(view: View, actors: &[Actor<'_>], k: usize, out: &mut DrawList) {
    out.clear();
    // Bounds of every path and the goal (the origin), so the view scales with the motion.
    let mut lo = DVec3::ZERO;
    let mut hi = DVec3::ZERO;
    for a in actors {
        let stride = (a.x.len() / PATH_POINTS).max(1);
        for x in a.x.iter().step_by(stride) {
            let p = view.point(x);
            if p.is_finite() {
                lo = lo.min(p);
                hi = hi.max(p);
            }
        }
    }
    let span = (hi - lo).max_element().max(0.05);
    let center = (lo + hi) * 0.5;
    let spacing = crate::sim::math::ticks::grid_spacing(span);
    out.surfaces.push(Surface::Ground {
        center: [center.x, center.y],
        half_extent: 0.5 * span + 2.0 * spacing,
        spacing,
    });
    let size = 0.03 * span;
    if view == View::Chain {
        for (axis, name) in [(DVec3::X, "x1"), (DVec3::Y, "x2"), (DVec3::Z, "x3")] {
            let a = lo.dot(axis).min(0.0) - spacing;
            let b = hi.dot(axis).max(0.0) + spacing;
            out.lines.push(Polyline {
                points: vec![axis * a, axis * b],
                color: palette::GREY,
                width: 1.5,
                dashed: false,
            });
            out.labels.push(Label { p_in_world: axis * (b + 0.3 * spacing), text: name.into(), color: palette::BLACK });
        }
        out.glyphs.push(Glyph {
            kind: GlyphKind::Marker { radius: 0.6 * size },
            p_in_world: DVec3::ZERO,
            world_from_body: glam::DQuat::IDENTITY,
            color: palette::RED,
        });
    }
    for (i, a) in actors.iter().enumerate() {
        if a.x.is_empty() {
            continue;
        }
        let k = k.min(a.x.len() - 1);
        let stride = (a.x.len() / PATH_POINTS).max(1);
        let lift = if view == View::Chain { 0.0 } else { 0.01 };
        let path = |end: usize| -> Vec<DVec3> {
            (0..end)
                .step_by(stride)
                .chain(((end - 1) % stride != 0).then_some(end - 1))
                .map(|j| view.point(&a.x[j]) + DVec3::Z * lift)
                .filter(|p| p.is_finite())
                .collect()
        };
        let c = a.color;
        out.lines.push(Polyline { points: path(a.x.len()), color: [c[0], c[1], c[2], 0.35], width: 1.5, dashed: true });
        out.lines.push(Polyline { points: path(k + 1), color: c, width: 2.5, dashed: false });
        let x = &a.x[k];
        let q = view.pose(x);
        let p = view.point(x);
        let glyph = match view {
            View::Chain => Glyph {
                kind: GlyphKind::Marker { radius: size },
                p_in_world: p,
                world_from_body: glam::DQuat::IDENTITY,
                color: c,
            },
            View::Unicycle => Glyph {
                kind: GlyphKind::Unicycle { radius: (0.05 * span).clamp(0.005, 0.5) },
                p_in_world: DVec3::new(q[0], q[1], 0.0),
                world_from_body: yaw(q[2]),
                color: c,
            },
            View::Car(l) => Glyph {
                kind: GlyphKind::Car { wheelbase: l, steer: q[3] },
                p_in_world: DVec3::new(q[0], q[1], 0.0),
                world_from_body: yaw(q[2]),
                color: c,
            },
        };
        if glyph.p_in_world.is_finite() {
            out.glyphs.push(glyph);
        }
        if actors.len() > 1 {
            // Beside the moving glyph, stacked by index so that labels of actors that start
            // together do not print over each other.
            let dz = (0.03 + 0.045 * i as f64) * span;
            out.labels.push(Label {
                p_in_world: p + DVec3::new(0.0, 0.0, dz),
                text: a.name.replace('_', " "),
                color: c,
            });
        }
    }
    if view != View::Chain {
        // The goal: the pose of the chained origin.
        let goal = view.pose(&vec![0.0; if matches!(view, View::Car(_)) { 4 } else { 3 }]);
        let l = match view {
            View::Car(l) => l,
            // A unicycle's goal: a small pose outline about its wheel's size.
            _ => 0.08 * span,
        };
        let pts = super::parking::footprint([goal[0], goal[1], goal[2], 0.0], l, DVec3::ZERO);
        out.lines.push(Polyline { points: pts, color: palette::RED, width: 2.5, dashed: false });
    }
    out.focus = Some(center);
}

/// The start of a chained scene: `initial_state` or the vehicle's pose, one of them.
#[derive(Debug, Clone, PartialEq)]
pub struct Start {
    /// The view.
    pub vehicle: VehicleView,
    /// The chained initial state (4.1.1 order); derived from `vehicle.start` when that is given.
    pub initial_state: Vec<f64>,
}

impl Start {
    /// From the scene's two optional fields.
    pub fn new(initial_state: Option<Vec<f64>>, vehicle: VehicleView) -> Result<Self, SimError> {
        match (&initial_state, &vehicle.start) {
            (Some(_), Some(_)) => {
                Err(SimError::invalid("vehicle.start", "either `initial_state` or `vehicle.start`, not both", "both"))
            }
            (None, None) => {
                Err(SimError::invalid("initial_state", "the chained initial state (or `vehicle.start`)", "nothing"))
            }
            (Some(x), None) => {
                let mut s = Start { vehicle, initial_state: x.clone() };
                // A physical view edits the pose: derive it once.
                let view = s.vehicle.view(x.len())?;
                if view != View::Chain {
                    s.vehicle.start = Some(view.pose(x));
                }
                Ok(s)
            }
            (None, Some(q)) => {
                let n = match vehicle.kind.as_str() {
                    "car" => 4,
                    "unicycle" => 3,
                    _ => {
                        return Err(SimError::invalid(
                            "vehicle.start",
                            "a unicycle or car view (the chain view starts from `initial_state`)",
                            format!("\"{}\"", vehicle.kind),
                        ))
                    }
                };
                let view = vehicle.view(n)?;
                let x = view.reordered_from_pose(q)?;
                Ok(Start { vehicle, initial_state: x })
            }
        }
    }

    /// The view (already checked).
    pub fn view(&self) -> Result<View, SimError> {
        self.vehicle.view(self.initial_state.len())
    }

    /// Recomputes the chained state from an edited pose; checks entries are finite.
    pub fn resolve(&mut self) -> Result<(), SimError> {
        let view = self.view()?;
        if let (Some(q), true) = (&self.vehicle.start, view != View::Chain) {
            self.initial_state = view.reordered_from_pose(q)?;
        }
        if let Some(i) = self.initial_state.iter().position(|v| !v.is_finite()) {
            return Err(SimError::invalid(&format!("initial_state.{i}"), "a finite number", self.initial_state[i]));
        }
        Ok(())
    }

    /// Panel fields: the pose in a physical view, the chained state in the chain view.
    pub fn visit(&mut self, v: &mut dyn ParamVisitor) {
        match &mut self.vehicle.start {
            Some(q) if self.vehicle.kind != "chain" => {
                let names = ["x", "y", "θ", "φ"];
                let units = ["m", "m", "rad", "rad"];
                let lim = [100.0, 100.0, 1.5, 1.5];
                for (i, val) in q.iter_mut().enumerate().take(4) {
                    let name = format!("vehicle.start.{i}");
                    let label = format!("start {}", names[i]);
                    v.real(
                        ParamMeta::new(&name, units[i], -lim[i], lim[i], "vehicle start pose").labelled(&label),
                        val,
                    );
                }
            }
            _ => {
                for (i, val) in self.initial_state.iter_mut().enumerate() {
                    let name = format!("initial_state.{i}");
                    let label = format!("x{}(0)", i + 1);
                    v.real(
                        ParamMeta::new(&name, "", -100.0, 100.0, "chained initial state (4.1.1)").labelled(&label),
                        val,
                    );
                }
            }
        }
    }

    /// The drag handle at the start (id 0).
    pub fn handle(&self) -> Option<Handle> {
        let view = self.view().ok()?;
        Some(Handle { id: 0, label: "drag: initial state".into(), position: view.point(&self.initial_state) })
    }

    /// Moves the start to `to` in the horizontal plane (x1, x2 or the vehicle's x, y).
    pub fn drag(&mut self, to: DVec3) -> bool {
        if !to.is_finite() {
            return false;
        }
        match &mut self.vehicle.start {
            Some(q) if self.vehicle.kind != "chain" => {
                q[0] = to.x;
                q[1] = to.y;
            }
            _ => {
                self.initial_state[0] = to.x;
                self.initial_state[1] = to.y;
            }
        }
        true
    }
}

/// The scene file of the chapter-4 scenario.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SmoothScene {
    /// Always `"smooth_stabiliser"`.
    pub scenario: String,
    /// Optional window title.
    #[serde(default)]
    pub title: Option<String>,
    /// Step and horizon.
    pub sim: SimSettings,
    /// x(t0) in the order (4.1.1); its length is the order n.
    #[serde(default)]
    pub initial_state: Option<Vec<f64>>,
    /// The controller.
    #[serde(default)]
    pub controller: SmoothParams,
    /// How the state is shown.
    #[serde(default)]
    pub vehicle: VehicleView,
}

impl SceneConfig for SmoothScene {
    const KIND: &'static str = "smooth_stabiliser";
    fn into_scenario(self) -> Result<Box<dyn Scenario>, SimError> {
        let start = Start::new(self.initial_state, self.vehicle)?;
        start.view()?;
        SmoothLaw::new(self.controller.clone())?;
        Ok(Box::new(Smooth {
            sim: self.sim,
            start,
            controller: self.controller,
            title: self.title,
            run: Run::default(),
            law_run: LawRun::default(),
            analysis: SmoothAnalysis::default(),
            law: None,
        }))
    }
}

/// The chapter-4 scenario.
#[derive(Debug, Clone)]
pub struct Smooth {
    /// Step and horizon.
    pub sim: SimSettings,
    /// Initial state and view.
    pub start: Start,
    /// Controller parameters.
    pub controller: SmoothParams,
    title: Option<String>,
    run: Run,
    law_run: LawRun,
    analysis: SmoothAnalysis,
    law: Option<SmoothLaw>,
}

impl Smooth {
    /// The run in the controller's terms (after `simulate`).
    pub fn law_run(&self) -> &LawRun {
        &self.law_run
    }

    /// Memory, model difference and cost (after `simulate`).
    pub fn analysis(&self) -> &SmoothAnalysis {
        &self.analysis
    }

    /// The law as simulated (its Riccati solutions).
    pub fn law(&self) -> Option<&SmoothLaw> {
        self.law.as_ref()
    }

    /// ‖x‖ per sample: the run's `norm` signal (computed once, when simulated).
    fn norms(&self) -> &[f64] {
        self.run.signal("norm").map_or(&[], |s| s.values.as_slice())
    }

    /// Settling time at `fraction` of ‖x(0)‖.
    pub fn settling(&self, fraction: f64) -> Option<f64> {
        settling_time(&self.run.t, self.norms(), fraction)
    }

    fn peak(v: &[f64]) -> f64 {
        peak(v)
    }

    fn n(&self) -> usize {
        self.start.initial_state.len()
    }
}

/// max |v_k| (0 for an empty slice).
pub fn peak(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m: f64, x| m.max(x.abs()))
}

impl Tunable for Smooth {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        self.sim.visit(v);
        self.start.visit(v);
        v.begin_group("controller");
        self.controller.visit(v);
        v.end_group();
    }
}

/// What the simulation hands the analysis thread of [`Smooth::simulate`].
enum Piece {
    /// The analysis, set up from the started law.
    Start(Box<AnalysisStream>),
    /// The next recorded samples.
    Samples(Samples),
}

/// A copy of samples `range` of a [`LawRun`].
struct Samples {
    t: Vec<f64>,
    x: Vec<f64>,
    internal: Vec<f64>,
    u1: Vec<f64>,
    u2: Vec<f64>,
}

impl Samples {
    fn of(r: &LawRun, range: std::ops::Range<usize>) -> Self {
        let (n, q) = (r.x.dim(), r.internal.dim());
        Samples {
            t: r.t[range.clone()].to_vec(),
            x: r.x.as_flat()[range.start * n..range.end * n].to_vec(),
            internal: r.internal.as_flat()[range.start * q..range.end * q].to_vec(),
            u1: r.u1[range.clone()].to_vec(),
            u2: r.u2[range].to_vec(),
        }
    }
}

/// The chapter-4 scene's run columns `x1..xn, u1, u2, g, model_difference, norm` (then `J1`,
/// `J2`), appended piece by piece as the samples and their analysis arrive, each with the index
/// of its first non-finite value (what [`Run::into_finite`] would find, without a second pass).
struct SmoothColumns {
    t: Vec<f64>,
    /// (name, group, values, first non-finite index).
    cols: Vec<(String, &'static str, Vec<f64>, Option<usize>)>,
}

impl SmoothColumns {
    fn new(n: usize, len: usize) -> Self {
        let mut cols: Vec<(String, &'static str, Vec<f64>, Option<usize>)> =
            (1..=n).map(|i| (format!("x{i}"), "state", Vec::with_capacity(len), None)).collect();
        for (name, group) in [("u1", "input"), ("u2", "input"), ("g", "memory"), ("model_difference", "model")] {
            cols.push((name.to_string(), group, Vec::with_capacity(len), None));
        }
        cols.push(("norm".to_string(), "norm", Vec::with_capacity(len), None));
        SmoothColumns { t: Vec::with_capacity(len), cols }
    }

    /// Appends to column `c` (recording its first non-finite value).
    fn append(&mut self, c: usize, values: impl Iterator<Item = f64>) {
        let (_, _, col, bad) = &mut self.cols[c];
        for v in values {
            if bad.is_none() && !v.is_finite() {
                *bad = Some(col.len());
            }
            col.push(v);
        }
    }

    /// The samples `t, x (n each), u1, u2` and their `g`, model difference.
    fn extend(&mut self, t: &[f64], x: &[f64], u1: &[f64], u2: &[f64], g: &[f64], diff: &[f64]) {
        let n = self.cols.len() - 5;
        self.t.extend_from_slice(t);
        for i in 0..n {
            self.append(i, x.iter().skip(i).step_by(n).copied());
        }
        self.append(n, u1.iter().copied());
        self.append(n + 1, u2.iter().copied());
        self.append(n + 2, g.iter().copied());
        self.append(n + 3, diff.iter().copied());
        self.append(n + 4, x.chunks_exact(n).map(|x| x.iter().map(|v| v * v).sum::<f64>().sqrt()));
    }

    /// The run with the cost-to-go columns J1, J2 appended, or the first non-finite value's error.
    fn finish(mut self, j1: Vec<f64>, j2: Vec<f64>) -> Result<Run, SimError> {
        for (name, v) in [("J1", j1), ("J2", j2)] {
            let bad = v.iter().position(|x| !x.is_finite());
            self.cols.push((name.to_string(), "cost", v, bad));
        }
        if let Some((name, _, _, Some(i))) = self.cols.iter().find(|c| c.3.is_some()) {
            return Err(SimError::Diverged { t: self.t[*i], what: name.clone() });
        }
        let cols = self.cols.into_iter().map(|(name, group, v, _)| (name, group.to_string(), v)).collect();
        Ok(Run::from_columns(self.t, cols))
    }
}

/// Records a chained run as `t, x1..xn, u1, u2` followed by `extra` columns.
pub fn run_columns(
    prefix: &str,
    r: &LawRun,
    extra: Vec<(String, String, Vec<f64>)>,
) -> Vec<(String, String, Vec<f64>)> {
    let n = r.x.dim();
    let mut cols = Vec::with_capacity(n + 2 + extra.len());
    for i in 0..n {
        cols.push((format!("{prefix}x{}", i + 1), "state".to_string(), r.x.iter().map(|x| x[i]).collect()));
    }
    cols.push((format!("{prefix}u1"), "input".to_string(), r.u1.clone()));
    cols.push((format!("{prefix}u2"), "input".to_string(), r.u2.clone()));
    cols.extend(extra);
    cols
}

impl Scenario for Smooth {
    fn kind(&self) -> &'static str {
        SmoothScene::KIND
    }

    fn title(&self) -> String {
        self.title.clone().unwrap_or_else(|| "Smooth pure-feedback stabiliser (chapter 4)".into())
    }

    fn params(&mut self) -> &mut dyn Tunable {
        self
    }

    fn simulate(&mut self) -> Result<(), SimError> {
        check_sim(&self.sim)?;
        self.start.resolve()?;
        let mut law = SmoothLaw::new(self.controller.clone())?;
        let (dt, duration) = (self.sim.dt, self.sim.duration);
        // The analysis (g, model difference, Theorem 4's cost) runs on a second thread, on the
        // samples the simulation has recorded so far, handed over in pieces of `CHUNK`: only the
        // last piece and the cost-to-go sums wait for the simulation's end (on this 2-vCPU
        // machine 5.9 ms instead of 6.8 for the scene; the simulation thread itself slows by
        // ~10 % while the other vCPU works).
        const CHUNK: usize = 1024;
        let n = self.start.initial_state.len();
        let expected = ((duration / dt).round() as usize).max(1) + 1;
        let (r, done) = std::thread::scope(|s| {
            let (tx, rx) = std::sync::mpsc::channel::<Piece>();
            // The analysis thread also builds the run's columns as the pieces arrive.
            let worker = s.spawn(move || {
                let mut stream: Option<AnalysisStream> = None;
                let mut cols = SmoothColumns::new(n, expected);
                for piece in rx {
                    match piece {
                        Piece::Start(st) => stream = Some(*st),
                        Piece::Samples(p) => {
                            if let Some(st) = stream.as_mut() {
                                let from = st.g().len();
                                st.push(&p.t, &p.x, &p.internal, &p.u1, &p.u2);
                                let (g, diff) = (&st.g()[from..], &st.model_difference()[from..]);
                                cols.extend(&p.t, &p.x, &p.u1, &p.u2, g, diff);
                            }
                        }
                    }
                }
                stream.map(|st| {
                    let a = st.finish();
                    let run = cols.finish(a.j1.clone(), a.j2.clone());
                    (a, run)
                })
            });
            let mut sent = 0;
            let r = simulate_law_observed(&mut law, &self.start.initial_state, dt, duration, |law, run| {
                if run.t.len() == 1 {
                    let _ = tx.send(Piece::Start(Box::new(AnalysisStream::new(law, dt, expected))));
                }
                if run.t.len() - sent >= CHUNK {
                    let _ = tx.send(Piece::Samples(Samples::of(run, sent..run.t.len())));
                    sent = run.t.len();
                }
            });
            if let Ok(r) = &r {
                if sent < r.t.len() {
                    let _ = tx.send(Piece::Samples(Samples::of(r, sent..r.t.len())));
                }
            }
            drop(tx);
            (r, worker.join().ok().flatten())
        });
        let r = r?;
        let (a, run) = match done {
            Some(d) => d,
            // (The analysis thread could not run: the same on this one.)
            None => {
                let a = analyse(&law, &r);
                let mut cols = SmoothColumns::new(n, r.t.len());
                cols.extend(&r.t, r.x.as_flat(), &r.u1, &r.u2, &a.g, &a.model_difference);
                let run = cols.finish(a.j1.clone(), a.j2.clone());
                (a, run)
            }
        };
        self.run = run?;
        self.law_run = r;
        self.analysis = a;
        self.law = Some(law);
        Ok(())
    }

    fn run(&self) -> &Run {
        &self.run
    }

    fn duration(&self) -> f64 {
        self.sim.duration
    }

    fn draw(&self, t: f64, out: &mut DrawList) {
        let Ok(view) = self.start.view() else {
            out.clear();
            return;
        };
        let k = self.run.index_at(t);
        draw_actors(view, &[Actor { name: "smooth", color: palette::BLUE, x: &self.law_run.x }], k, out);
    }

    fn plots(&self) -> Vec<PlotSpec> {
        let n = self.n();
        let xs: Vec<String> = (1..=n).map(|i| format!("x{i}")).collect();
        let xs: Vec<&str> = xs.iter().map(String::as_str).collect();
        vec![
            PlotSpec::time("States (4.1.1)", "x", &xs),
            PlotSpec::time("Inputs u1 (4.2.1), u2", "u", &["u1", "u2"]),
            PlotSpec::time("‖x‖", "‖x‖", &["norm"]),
            PlotSpec::time("Model difference (Fig. 4.1e)", "‖F_t − F̂_t‖", &["model_difference"]),
            PlotSpec::time("Memory function g (4.4.1)", "g", &["g"]),
            PlotSpec::time("Cost to go (Theorem 4)", "J", &["J1", "J2"]),
        ]
    }

    fn quantities(&self) -> Vec<Quantity> {
        let fmt_t = |s: Option<f64>| s.map_or("not within the horizon".to_string(), |t| format!("{t:.3} s"));
        let mut q = vec![
            Quantity::new("initial state x(0)", fmt_vec(&self.start.initial_state)),
            Quantity::new("settling time (2 %)", fmt_t(self.settling(0.02))),
            Quantity::new("settling time (5 %)", fmt_t(self.settling(0.05))),
            Quantity::new("peak |u1|", format!("{:.4}", Self::peak(&self.law_run.u1))),
            Quantity::new("peak |u2|", format!("{:.4}", Self::peak(&self.law_run.u2))),
        ];
        if let Some(x) = self.law_run.x.last() {
            q.push(Quantity::new("final ‖x‖", format!("{:.3e}", x.iter().map(|v| v * v).sum::<f64>().sqrt())));
        }
        if let Some(l) = &self.law {
            if let Some(a) = l.are() {
                q.push(Quantity::new("ARE residual", format!("{:.2e}", a.residual)));
            }
            if let Some(d) = l.dre() {
                q.push(Quantity::new("DRE residual", format!("{:.2e}", d.residual())));
            }
        }
        let a = &self.analysis;
        q.push(Quantity::new("cost J = J1 + J2 (Theorem 4)", format!("{:.5}", a.cost())));
        q.push(Quantity::new("k (lower bound of Theorem 4)", format!("{:.4}", a.k)));
        q.push(Quantity::new("J vs V1′(0) + V2(0) (relative gap)", format!("{:.1e}", a.optimality_gap())));
        q
    }

    fn final_state(&self) -> Vec<f64> {
        let Some(x) = self.law_run.x.last() else { return Vec::new() };
        match self.start.view() {
            Ok(v) => v.pose(x),
            Err(_) => x.to_vec(),
        }
    }

    fn results(&self) -> serde_json::Map<String, serde_json::Value> {
        use serde_json::json;
        let mut m = serde_json::Map::new();
        let r = &self.law_run;
        m.insert("settling_time_2pct".into(), json!(self.settling(0.02)));
        m.insert("settling_time_5pct".into(), json!(self.settling(0.05)));
        m.insert("peak_u1".into(), json!(Self::peak(&r.u1)));
        m.insert("peak_u2".into(), json!(Self::peak(&r.u2)));
        m.insert("u2".into(), json!(self.controller.u2));
        m.insert("initial_state".into(), json!(self.start.initial_state));
        if let Some(x) = r.x.last() {
            m.insert("final_chained_state".into(), json!(x));
        }
        if let Some(l) = &self.law {
            m.insert("are_residual".into(), json!(l.are().map(|a| a.residual)));
            m.insert("dre_residual".into(), json!(l.dre().map(|d| d.residual())));
        }
        let norms = self.norms();
        let at: Vec<_> = [5.0, 10.0, 15.0, 20.0]
            .iter()
            .filter(|&&t| t <= self.sim.duration + 1e-9)
            .map(|&t| json!({"t": t, "norm": norms.get(self.run.index_at(t)).copied()}))
            .collect();
        m.insert("norm_at".into(), json!(at));
        let a = &self.analysis;
        m.insert(
            "cost".into(),
            json!({"J": a.cost(), "J1": a.j1.first(), "J2": a.j2.first(), "k": a.k,
                   "V1_0": a.v1.0, "V2_0": a.v2.0, "optimality_gap": a.optimality_gap()}),
        );
        let l2 = r.t.windows(2).enumerate().map(|(k, w)| a.model_difference[k].powi(2) * (w[1] - w[0])).sum::<f64>();
        m.insert("model_difference_l2".into(), json!(l2.sqrt()));
        m
    }

    fn handles(&self) -> Vec<Handle> {
        self.start.handle().into_iter().collect()
    }

    fn drag_handle(&mut self, id: usize, to: DVec3) -> bool {
        id == 0 && self.start.drag(to)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::control::chained::smooth::analyse;

    /// The analysis the scenario builds on its second thread, piece by piece while the run is
    /// simulated, is the one `analyse` computes from the finished run, bit for bit, for each u2
    /// variant and memory function; the run's columns carry it.
    #[test]
    fn pipelined_analysis_matches_analyse() {
        for (u2, memory) in [("dre", "integral"), ("are", "min"), ("dre_printed", "max")] {
            let controller = SmoothParams { u2: u2.into(), memory: memory.into(), ..SmoothParams::default() };
            let mut sm = Smooth {
                sim: SimSettings { dt: 1e-3, duration: 7.3 },
                start: Start::new(Some(vec![0.3, -0.2, 1.0, 0.5]), VehicleView::default()).expect("start"),
                controller,
                title: None,
                run: Run::default(),
                law_run: LawRun::default(),
                analysis: SmoothAnalysis::default(),
                law: None,
            };
            sm.simulate().expect("simulates");
            let want = analyse(sm.law().expect("law"), sm.law_run());
            assert_eq!(sm.analysis(), &want, "{u2}/{memory}");
            assert!(want.j1[0] > 0.0 && want.k > 0.0);
            let run = sm.run();
            for (name, v) in [("g", &want.g), ("model_difference", &want.model_difference), ("J1", &want.j1)] {
                assert_eq!(&run.signal(name).expect(name).values, v, "{u2}/{memory}: {name}");
            }
            let names: Vec<&str> = run.signals.iter().map(|s| s.name.as_str()).collect();
            assert_eq!(names, ["x1", "x2", "x3", "x4", "u1", "u2", "g", "model_difference", "norm", "J1", "J2"]);
        }
    }
}
