//! What the parking scene (section 3.1) plots: each method's stages on the time axis with what
//! each steers (and "nothing to do" where a stage idles), the pose x, y, θ, φ with the
//! steering-angle limit and the steering-rate peaks, and the chained coordinates z1..z4 with the
//! chained inputs u1, u2 that the plans are made in (computed exactly from each plan).

use crate::sim::control::open_loop::OpenLoopPlan;
use crate::sim::draw::{palette, Rgba};
use crate::sim::scenario::marks::{PlotBand, PlotCurve, PlotLevel, PlotMark, PlotMarks};
use crate::sim::scenario::parking::Parking;
use crate::sim::scenario::{PlotSpec, Scenario};

/// The car's chained coordinates (section 1.3), as the stage labels name them.
pub const CHAINED_NAMES: [&str; 4] = ["z₁ = x", "z₂ (steering)", "z₃ = tan θ", "z₄ = y"];
/// The same, short, for the stage bands.
pub const SHORT_NAMES: [&str; 4] = ["z₁", "z₂", "z₃", "z₄ = y"];

/// Samples per computed curve.
const CURVE_POINTS: usize = 600;

/// The tab of the pose plots.
pub const POSE_GROUP: &str = "pose x, y, θ, φ";
/// The tab of the chained-form plots.
pub const CHAINED_GROUP: &str = "chained z, u";

/// What stage `i` of `plan` steers, for its band: "z₄ = y", "out: all together", "z₃: idle"
/// (nothing to do); empty for the later intervals of a leg that steers all states together
/// (the first one says it).
pub fn stage_label(plan: &OpenLoopPlan, i: usize) -> String {
    let info = plan.stage_info();
    let Some(s) = info.get(i) else { return String::new() };
    let together = s.steers.len() == plan.n();
    if together && i > 0 && info[i - 1].leg == s.leg {
        return String::new();
    }
    let legs = info.iter().map(|s| s.leg).max().unwrap_or(0) + 1;
    let leg = match (legs, s.leg) {
        (1, _) => "",
        (_, 0) => "out: ",
        _ => "back: ",
    };
    let what = if together {
        "all together".to_string()
    } else {
        s.steers.iter().map(|&k| SHORT_NAMES.get(k).copied().unwrap_or("?")).collect::<Vec<_>>().join(", ")
    };
    if s.idle {
        format!("{leg}{what}: idle")
    } else {
        format!("{leg}{what}")
    }
}

/// One timeline row per method: its stages as bands labelled with what they steer.
fn stages_plot(p: &Parking) -> PlotSpec {
    let mut marks = PlotMarks::default();
    let n = p.outcomes().len();
    for (row, o) in p.outcomes().iter().enumerate() {
        let y = (n - 1 - row) as f64;
        let c = palette::vehicle(row);
        for (i, s) in o.plan.stage_info().iter().enumerate() {
            let alpha = if s.idle { 0.25 } else { 0.75 };
            let shade = if i % 2 == 0 { 1.0 } else { 0.8 };
            marks.bands.push(PlotBand {
                from: s.start,
                to: s.end,
                y: Some((y - 0.42, y + 0.42)),
                label: stage_label(&o.plan, i),
                color: [c[0] * shade, c[1] * shade, c[2] * shade, alpha],
            });
        }
    }
    PlotSpec::time("Stages: what each steers (idle: nothing to do)", "method", &[]).with_marks(marks)
}

/// Curves (t, value), one per coordinate.
type Curves = Vec<Vec<[f64; 2]>>;

/// One method's chained coordinates z1..zn and inputs u1, u2, sampled exactly from its plan.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ChainedCurves {
    /// z_i(t), one curve per coordinate.
    pub z: Curves,
    /// u1(t), u2(t).
    pub u: Curves,
}

impl ChainedCurves {
    /// Samples `plan` over `[0, horizon]` (made once per run: the plots are asked for every frame).
    pub fn of(plan: &OpenLoopPlan, horizon: f64) -> Self {
        let (z, u) = chained_curves(plan, horizon);
        ChainedCurves { z, u }
    }
}

/// Samples of the plan's exact state and inputs over the horizon (at rest after the plan).
fn chained_curves(plan: &OpenLoopPlan, horizon: f64) -> (Curves, Curves) {
    let mut z: Curves = (0..plan.n()).map(|_| Vec::with_capacity(CURVE_POINTS + 1)).collect();
    let mut u: Curves = (0..2).map(|_| Vec::with_capacity(CURVE_POINTS + 1)).collect();
    for k in 0..=CURVE_POINTS {
        let t = horizon * k as f64 / CURVE_POINTS as f64;
        for (c, v) in z.iter_mut().zip(plan.state(t)) {
            c.push([t, v]);
        }
        let inputs = if t < plan.duration() { plan.inputs(t) } else { [0.0, 0.0] };
        for (c, v) in u.iter_mut().zip(inputs) {
            c.push([t, v]);
        }
    }
    (z, u)
}

/// The scene's plots: the pose tab, then the chained tab.
pub fn plots(p: &Parking) -> Vec<PlotSpec> {
    let methods: Vec<&str> = p.methods.iter().map(|m| m.as_str()).collect();
    let colors: Vec<Rgba> = (0..p.methods.len()).map(palette::vehicle).collect();
    let plot = |title: &str, y: &str, s: &str| PlotSpec::per_prefix(title, y, &methods, s, &colors);
    let limit = p.car.max_steer;
    let limit_marks = PlotMarks {
        levels: [1.0, -1.0]
            .iter()
            .map(|sgn| PlotLevel { y: sgn * limit, label: format!("|φ| limit {limit:.2} rad"), color: palette::RED })
            .collect(),
        ..Default::default()
    };
    let mut peaks = PlotMarks::default();
    for (i, m) in methods.iter().enumerate() {
        if let Some(s) = p.run().signal(&format!("{m}.v2")) {
            let k = (0..s.values.len()).max_by(|&a, &b| s.values[a].abs().total_cmp(&s.values[b].abs()));
            if let Some(k) = k {
                let (t, v) = (p.run().t[k], s.values[k]);
                peaks.points.push(PlotMark { at: [t, v], label: format!("peak {:.1}", v.abs()), color: colors[i] });
            }
        }
    }
    let mut out = vec![
        stages_plot(p).in_group(POSE_GROUP),
        plot("y (sideways)", "y (m)", "y").in_group(POSE_GROUP),
        plot("Heading θ", "θ (rad)", "theta").in_group(POSE_GROUP),
        plot("Steering φ", "φ (rad)", "phi").with_marks(limit_marks).in_group(POSE_GROUP),
        plot("Speed v1", "v1 (m/s)", "v1").in_group(POSE_GROUP),
        plot("Steering rate v2 (peaks marked)", "v2 (rad/s)", "v2").with_marks(peaks).in_group(POSE_GROUP),
    ];
    // The chained form the plans are made in: z1..z4, u1, u2 per method.
    let curves: Vec<(&Curves, &Curves)> = p.chained_curves().iter().map(|c| (&c.z, &c.u)).collect();
    out.push(stages_plot(p).in_group(CHAINED_GROUP));
    for (i, name) in CHAINED_NAMES.iter().enumerate() {
        let marks = PlotMarks {
            curves: curves
                .iter()
                .zip(&methods)
                .enumerate()
                .map(|(j, ((z, _), m))| PlotCurve {
                    name: format!("{m}.z{}", i + 1),
                    points: z.get(i).cloned().unwrap_or_default(),
                    color: colors[j],
                    dashed: false,
                })
                .collect(),
            ..Default::default()
        };
        out.push(PlotSpec::time(name, &format!("z{}", i + 1), &[]).with_marks(marks).in_group(CHAINED_GROUP));
    }
    for (i, name) in ["u₁ (z₁' = u₁)", "u₂ (z₂' = u₂)"].iter().enumerate() {
        let marks = PlotMarks {
            curves: curves
                .iter()
                .zip(&methods)
                .enumerate()
                .map(|(j, ((_, u), m))| PlotCurve {
                    name: format!("{m}.u{}", i + 1),
                    points: u[i].clone(),
                    color: colors[j],
                    dashed: false,
                })
                .collect(),
            ..Default::default()
        };
        out.push(PlotSpec::time(name, &format!("u{}", i + 1), &[]).with_marks(marks).in_group(CHAINED_GROUP));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::control::open_loop::{plan_auto, Method, OpenLoopParams};

    #[test]
    fn stage_labels_say_what_is_steered_and_when_nothing_is() {
        let p = OpenLoopParams { omega: std::f64::consts::TAU / 3.0, amplitude: 2.0, ..Default::default() };
        let plan = plan_auto(Method::Sinusoids, &[0.0; 4], &[0.0, 0.0, 0.0, 2.5], &p).unwrap();
        let labels: Vec<String> = (0..3).map(|i| stage_label(&plan, i)).collect();
        assert_eq!(labels, ["z₁, z₂: idle", "z₃: idle", "z₄ = y"]);
        let pc = plan_auto(Method::PiecewiseConstant, &[0.0; 4], &[0.0, 0.0, 0.0, 2.5], &p).unwrap();
        let labels: Vec<String> = (0..6).map(|i| stage_label(&pc, i)).collect();
        assert_eq!(labels, ["out: all together", "", "", "back: all together", "", ""]);
        let poly = plan_auto(Method::Polynomial, &[0.0; 4], &[0.0, 0.0, 0.0, 2.5], &p).unwrap();
        assert_eq!(stage_label(&poly, 0), "out: all together");
        assert_eq!(stage_label(&poly, 1), "back: all together");
    }
}
