//! How any chained state of chapters 4–5 is shown, and the start every chained scenario shares.
//!
//! The chained scenarios are
//! - `smooth_stabiliser` ([`super::smooth`]): the chapter-4 controller from one initial state, with
//!   the memory function, the model difference of Fig. 4.1e and the cost of Theorem 4;
//! - `stabiliser_comparison` ([`super::comparison`]): every controller of section 4.5 from one state;
//! - `saturated_stabiliser` ([`super::saturated`]): the chapter-5 controller.
//!
//! **Views** (`[vehicle] kind`): `"chain"` draws the state itself as a point moving in the space of
//! (x1, x2, x3) of (4.1.1) (for n > 3 the first three coordinates); `"unicycle"` (n = 3) and `"car"`
//! (n = 4) draw the physical vehicle whose chained form the state is, through the transforms of
//! section 1.3 (4.1.1 order → 1.3.1 order → unicycle or car). A physical view may give its start
//! as the vehicle's pose (`[vehicle] start`) instead of `initial_state`; the pose is then what the
//! panel edits and what dragging the vehicle moves.

use crate::sim::control::chained::{LawRun, States};
use crate::sim::draw::{palette, yaw, DrawList, Glyph, GlyphKind, Label, Polyline, Rgba, Surface};
use crate::sim::model::car::{car_from_chained, chained_from_car};
use crate::sim::model::chained::{chained_from_reordered, reordered_from_chained};
use crate::sim::model::unicycle::{chained_from_unicycle, unicycle_from_chained};
use crate::sim::params::{ParamMeta, ParamVisitor};
use crate::sim::run::Signal;
use crate::sim::scenario::Handle;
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

/// The goal's colour (the origin marker, a vehicle's goal outline): near-black, unlike every
/// law's and vehicle's colour.
pub const GOAL_COLOR: crate::sim::draw::Rgba = palette::BLACK;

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
        // The goal, the origin, in a colour no law's marker has (red was the σ-process's too).
        out.glyphs.push(Glyph {
            kind: GlyphKind::Marker { radius: 0.6 * size },
            p_in_world: DVec3::ZERO,
            world_from_body: glam::DQuat::IDENTITY,
            color: GOAL_COLOR,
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
        out.lines.push(Polyline { points: pts, color: GOAL_COLOR, width: 2.5, dashed: false });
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
            self.initial_state = view.reordered_from_pose(q).map_err(|e| match e {
                SimError::Singular { what, at } => SimError::invalid(
                    "vehicle.start",
                    &format!("a pose off the singular set of the chained transform ({what})"),
                    at,
                ),
                other => other,
            })?;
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

/// max |v_k| (0 for an empty slice).
pub fn peak(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m: f64, x| m.max(x.abs()))
}

/// Records a chained run as `t, x1..xn, u1, u2` followed by `extra` columns.
pub fn run_columns(prefix: &str, r: &LawRun, extra: Vec<Signal>) -> Vec<Signal> {
    let n = r.x.dim();
    let mut cols = Vec::with_capacity(n + 2 + extra.len());
    for i in 0..n {
        cols.push(Signal::new(format!("{prefix}x{}", i + 1), "state", r.x.iter().map(|x| x[i]).collect()));
    }
    cols.push(Signal::new(format!("{prefix}u1"), "input", r.u1.clone()));
    cols.push(Signal::new(format!("{prefix}u2"), "input", r.u2.clone()));
    cols.extend(extra);
    cols
}

/// A number as a title shows it: an integer without decimals, otherwise at most three.
fn short_number(v: f64) -> String {
    if v == v.round() && v.abs() < 1e9 {
        format!("{}", v as i64)
    } else {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// `title` with its `x(0) = (…)` replaced by the current start `x` when the two differ (a
/// dragged start, an edited field), so that the window's title never names a state the run
/// did not start from. A title without `x(0) = (` is returned as it is.
pub fn title_following_start(title: &str, x: &[f64]) -> String {
    const KEY: &str = "x(0) = (";
    let Some(at) = title.find(KEY) else { return title.to_string() };
    let open = at + KEY.len();
    let Some(len) = title[open..].find(')') else { return title.to_string() };
    let inside = &title[open..open + len];
    let written: Vec<Option<f64>> = inside.split(',').map(|s| s.trim().parse::<f64>().ok()).collect();
    let same = written.len() == x.len() && written.iter().zip(x).all(|(w, v)| *w == Some(*v));
    if same {
        return title.to_string();
    }
    let now = x.iter().map(|v| short_number(*v)).collect::<Vec<_>>().join(", ");
    format!("{}{now}{}", &title[..open], &title[open + len..])
}

#[cfg(test)]
mod title_tests {
    use super::title_following_start;

    #[test]
    fn the_title_follows_a_dragged_start() {
        let t = "Smooth stabiliser, x(0) = (0, 0, 1) (Fig. 4.1)";
        assert_eq!(title_following_start(t, &[0.0, 0.0, 1.0]), t);
        assert_eq!(
            title_following_start(t, &[0.5, -0.25, 1.0]),
            "Smooth stabiliser, x(0) = (0.5, -0.25, 1) (Fig. 4.1)"
        );
        assert_eq!(
            title_following_start("Saturated, x(0) = (12.0, 5.0, 3.0)", &[12.0, 5.0, 3.0]),
            "Saturated, x(0) = (12.0, 5.0, 3.0)"
        );
        assert_eq!(title_following_start("no state here", &[1.0]), "no state here");
    }
}
