//! The geometry of the Lie-bracket scene (section 2.2) drawn at the vehicles: the input fields
//! g1, g2 and their brackets up to the degree of nonholonomy at the current state, the active
//! flow leg highlighted, and for the current cycle the prediction ε²[g1, g2] of (2.2.1) beside
//! the measured net displacement.
//!
//! Every vector comes from the core's symbolic fields ([`ControlAffine::fields`]) and brackets
//! ([`bracket`]), evaluated at the state the run shows. A tangent vector v of a ground vehicle is
//! drawn as what it does to the body: its (x, y) part as a straight arrow from the reference
//! point, its θ part as a curved arrow around it (arc length |v_θ| × the scale, counter-clockwise
//! for v_θ > 0), and the car's φ part as a curved arrow around the front axle. The hopper's
//! state (θ, l_l, φ) has no position: its vectors are drawn in a small configuration-space
//! frame beside it, axes θ, l_l, φ.

use crate::sim::draw::{palette, DrawList, Label, Polyline, Rgba};
use crate::sim::math::expr::{eval_vec, ExprVec};
use crate::sim::math::lie::bracket;
use crate::sim::model::car::{Car, Drive};
use crate::sim::model::hopping::Hopper;
use crate::sim::model::unicycle::Unicycle;
use crate::sim::model::ControlAffine;
use crate::sim::scenario::lie_bracket::LieBracket;
use crate::sim::scenario::Scenario;
use glam::DVec3;

/// Colour of g1 (and −g1).
pub const G1_COLOR: Rgba = [0.15, 0.35, 0.95, 1.0];
/// Colour of g2 (and −g2).
pub const G2_COLOR: Rgba = [0.10, 0.60, 0.25, 1.0];
/// Colour of [g1, g2].
pub const BRACKET_COLOR: Rgba = [0.85, 0.15, 0.15, 1.0];
/// Colour of [g1, [g1, g2]].
pub const BRACKET2_COLOR: Rgba = [0.60, 0.25, 0.75, 1.0];
/// Colour of the measured net displacement.
pub const MEASURED_COLOR: Rgba = [0.10, 0.10, 0.12, 1.0];

/// The label of the prediction ε²[g1, g2] of (2.2.1), drawn dashed at the cycle's start.
pub const PREDICTION_LABEL: &str = "ε²[g₁, g₂]";
/// The label of the net displacement the current cycle measured.
pub const MEASURED_LABEL: &str = "measured";

/// How a vehicle's tangent vectors are placed in the view.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Placement {
    /// A ground vehicle: (x, y) from its reference point, θ around it, and for the car φ around
    /// the front axle `wheelbase` ahead.
    Ground {
        /// The car's wheelbase (None for the unicycle).
        wheelbase: Option<f64>,
    },
    /// A configuration-space frame at `origin`, axes θ → x, l_l → y, φ → z of the display.
    Frame {
        /// Where the frame's origin is drawn.
        origin: DVec3,
    },
}

/// One vector to draw: a name, its components at the state, a colour and a line style.
#[derive(Debug, Clone, PartialEq)]
pub struct TangentArrow {
    /// Label ("g₁", "−g₂", "[g₁, g₂]").
    pub name: String,
    /// Components in the vehicle's state coordinates.
    pub v: Vec<f64>,
    /// Colour.
    pub color: Rgba,
    /// Pixel width.
    pub width: f32,
    /// Dashed (a prediction).
    pub dashed: bool,
}

/// The fields g1, g2 and the brackets [g1, g2], [g1, [g1, g2]] (the latter only when the first
/// two and [g1, g2] do not yet span the state space, i.e. up to the degree of nonholonomy),
/// named, at state `q`.
pub fn fields_and_brackets(fields: &[ExprVec], q: &[f64]) -> Vec<(&'static str, Vec<f64>, Rgba)> {
    let (g1, g2) = (&fields[0], &fields[1]);
    let b1 = bracket(g1, g2);
    let mut out = vec![
        ("g₁", eval_vec(g1, q), G1_COLOR),
        ("g₂", eval_vec(g2, q), G2_COLOR),
        ("[g₁, g₂]", eval_vec(&b1, q), BRACKET_COLOR),
    ];
    if q.len() > 3 {
        out.push(("[g₁, [g₁, g₂]]", eval_vec(&bracket(g1, &b1), q), BRACKET2_COLOR));
    }
    out
}

/// Draws `a` at pose `q` (the state's first entries: x, y, θ and for the car φ, for a ground vehicle), `scale`
/// metres per unit of the field.
pub fn draw_tangent(place: Placement, q: &[f64], a: &TangentArrow, scale: f64, label: bool, out: &mut DrawList) {
    let name = if label { a.name.as_str() } else { "" };
    match place {
        Placement::Ground { wheelbase } => {
            let base = DVec3::new(q[0], q[1], 0.06);
            let planar = DVec3::new(a.v[0], a.v[1], 0.0) * scale;
            let turn = a.v.get(2).copied().unwrap_or(0.0) * scale;
            let steer = a.v.get(3).copied().unwrap_or(0.0) * scale;
            let mut labelled = false;
            if planar.length() > 1e-6 {
                out.arrow(base, base + planar, a.color, a.width, a.dashed, name);
                labelled = true;
            }
            if turn.abs() > 1e-6 {
                let text = if labelled { "" } else { name };
                arc_arrow(base, 0.45 * scale, q[2], turn, a, text, out);
                labelled = true;
            }
            if let (Some(l), true) = (wheelbase, steer.abs() > 1e-6) {
                let front = base + DVec3::new(q[2].cos(), q[2].sin(), 0.0) * l;
                let text = if labelled { "" } else { name };
                arc_arrow(front, 0.3 * scale, q[2] + q.get(3).copied().unwrap_or(0.0), steer, a, text, out);
            }
        }
        Placement::Frame { origin } => {
            let v = DVec3::new(a.v[0], a.v[1], a.v[2]) * scale;
            if v.length() > 1e-6 {
                out.arrow(origin, origin + v, a.color, a.width, a.dashed, name);
            }
        }
    }
}

/// A curved arrow of arc length `length` (signed: counter-clockwise when positive) on a circle
/// of `radius` about `centre`, starting at the angle `from` + π/2 (beside the body's left).
fn arc_arrow(centre: DVec3, radius: f64, from: f64, length: f64, a: &TangentArrow, label: &str, out: &mut DrawList) {
    let sweep = (length / radius).clamp(-1.8 * std::f64::consts::PI, 1.8 * std::f64::consts::PI);
    let start = from + std::f64::consts::FRAC_PI_2;
    let n = 24;
    let at = |k: usize| {
        let ang = start + sweep * k as f64 / n as f64;
        centre + DVec3::new(ang.cos(), ang.sin(), 0.0) * radius
    };
    out.curved_arrow((0..=n).map(at).collect(), a.color, a.width, a.dashed, label);
}

/// Leg of the cycle at time `t` (0: g1, 1: g2, 2: −g1, 3: −g2) and the cycle's index, or None
/// at rest (after the last cycle).
pub fn active_leg(eps: f64, cycles: usize, t: f64) -> Option<(usize, usize)> {
    if eps.is_nan() || eps <= 0.0 || t < 0.0 {
        return None;
    }
    let k = (t / eps).floor() as usize;
    (k < 4 * cycles).then_some((k % 4, k / 4))
}

/// Number of cycles the scene runs.
fn cycles(s: &LieBracket) -> usize {
    let cycle = 4.0 * s.params.epsilon;
    if s.params.repeat {
        ((s.sim.duration + 1e-9) / cycle).floor().max(1.0) as usize
    } else {
        1
    }
}

/// The state of `prefix` at `t` from the run.
fn state(s: &LieBracket, prefix: &str, names: &[&str], t: f64) -> Vec<f64> {
    names.iter().map(|n| s.run().value_at(&format!("{prefix}.{n}"), t).unwrap_or(f64::NAN)).collect()
}

/// A vehicle of the scene: name, model, state names, placement.
type Vehicle = (&'static str, Box<dyn ControlAffine>, &'static [&'static str], Placement);

/// The vehicles of the scene.
fn vehicles(s: &LieBracket) -> Vec<Vehicle> {
    let p = &s.params;
    let hp = DVec3::from_array(p.hopper_position);
    vec![
        ("unicycle", Box::new(Unicycle), &["x", "y", "theta"], Placement::Ground { wheelbase: None }),
        (
            "car",
            Box::new(Car { wheelbase: p.wheelbase, drive: Drive::Rear }),
            &["x", "y", "theta", "phi"],
            Placement::Ground { wheelbase: Some(p.wheelbase) },
        ),
        (
            "hopper",
            Box::new(Hopper::default()),
            &["theta", "l_l", "phi"],
            Placement::Frame { origin: DVec3::new(hp.x + 1.3, hp.y, 0.6) },
        ),
    ]
}

/// Draws the geometry of every vehicle at time `t` (see the module docs).
pub fn draw_geometry(s: &LieBracket, t: f64, out: &mut DrawList) {
    if s.run().is_empty() {
        return;
    }
    let eps = s.params.epsilon;
    let n_cycles = cycles(s);
    let leg = active_leg(eps, n_cycles, t);
    let scale = 1.0;
    for (name, model, names, place) in vehicles(s) {
        let q = state(s, name, names, t);
        if q.iter().any(|v| !v.is_finite()) {
            continue;
        }
        let fields = model.fields();
        if let Placement::Frame { origin } = place {
            draw_frame(origin, 0.6, out);
        }
        for (i, (label, v, color)) in fields_and_brackets(&fields, &q).into_iter().enumerate() {
            // The active leg's field is drawn with its sign, thick; the others thin.
            let (sign, active) = match leg {
                Some((k, _)) if k % 2 == i && i < 2 => (if k >= 2 { -1.0 } else { 1.0 }, true),
                _ => (1.0, false),
            };
            let text = if sign < 0.0 { format!("−{label}") } else { label.to_string() };
            let a = TangentArrow {
                name: text,
                v: v.iter().map(|x| x * sign).collect(),
                color,
                width: if active { 4.5 } else { 2.0 },
                dashed: false,
            };
            draw_tangent(place, &q, &a, scale, true, out);
        }
        // One cycle: the prediction of (2.2.1) at the cycle's start and what was measured.
        let c = leg.map_or(n_cycles - 1, |(_, c)| c);
        let (t0, t1) = (4.0 * eps * c as f64, 4.0 * eps * (c + 1) as f64);
        let q0 = state(s, name, names, t0);
        let q1 = state(s, name, names, t1);
        if q0.iter().chain(&q1).any(|v| !v.is_finite()) {
            continue;
        }
        let pred: Vec<f64> = eval_vec(&bracket(&fields[0], &fields[1]), &q0).iter().map(|v| eps * eps * v).collect();
        let net: Vec<f64> = q1.iter().zip(&q0).map(|(a, b)| a - b).collect();
        // Displacements are drawn at their true size (scale 1): they are what the vehicle did.
        let shown = |v: Vec<f64>, text: &str, color: Rgba, dashed: bool| TangentArrow {
            name: text.to_string(),
            v,
            color,
            width: 3.0,
            dashed,
        };
        draw_tangent(place, &q0, &shown(pred, PREDICTION_LABEL, BRACKET_COLOR, true), 1.0, true, out);
        draw_tangent(place, &q0, &shown(net, MEASURED_LABEL, MEASURED_COLOR, false), 1.0, true, out);
    }
}

/// The hopper's configuration-space frame: three grey axes θ, lₗ (l_l), φ of half-length `len`.
fn draw_frame(origin: DVec3, len: f64, out: &mut DrawList) {
    for (axis, name) in [(DVec3::X, "θ"), (DVec3::Y, "lₗ"), (DVec3::Z, "φ")] {
        out.lines.push(Polyline {
            points: vec![origin - axis * len, origin + axis * len],
            color: palette::GREY,
            width: 1.5,
            dashed: false,
        });
        out.labels.push(Label { p_in_world: origin + axis * (len * 1.15), text: name.into(), color: palette::BLACK });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_unicycle_bracket_points_sideways() {
        // At θ = 0.4: g1 = (cos θ, sin θ, 0), g2 = (0, 0, 1), [g1, g2] = (sin θ, −cos θ, 0).
        let q = [0.0, 0.0, 0.4];
        let f = fields_and_brackets(&Unicycle.fields(), &q);
        assert_eq!(f.len(), 3, "degree of nonholonomy 2: no second bracket");
        let b = &f[2].1;
        assert!((b[0] - 0.4f64.sin()).abs() < 1e-12 && (b[1] + 0.4f64.cos()).abs() < 1e-12 && b[2].abs() < 1e-12);
    }

    #[test]
    fn the_car_needs_a_second_bracket_to_slide() {
        let car = Car { wheelbase: 1.0, drive: Drive::Rear };
        let f = fields_and_brackets(&car.fields(), &[0.0, 0.0, 0.0, 0.0]);
        assert_eq!(f.len(), 4);
        // [g1, g2] turns the car in place; [g1, [g1, g2]] slides it sideways.
        let (b1, b2) = (&f[2].1, &f[3].1);
        assert!(b1[0].abs() < 1e-12 && b1[1].abs() < 1e-12 && b1[2].abs() > 0.5, "{b1:?}");
        assert!(b2[0].abs() < 1e-12 && b2[1].abs() > 0.5, "{b2:?}");
    }

    #[test]
    fn legs_follow_the_cycle() {
        assert_eq!(active_leg(0.5, 2, 0.1), Some((0, 0)));
        assert_eq!(active_leg(0.5, 2, 0.6), Some((1, 0)));
        assert_eq!(active_leg(0.5, 2, 2.1), Some((0, 1)));
        assert_eq!(active_leg(0.5, 2, 4.0), None);
    }
}
