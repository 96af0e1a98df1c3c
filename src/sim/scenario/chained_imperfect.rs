//! What the chapter-4 and chapter-5 scenes show when issue 18's imperfections are on
//! (`[plant]`, `[actuator]`, `[estimator]`, and `[noise]` for chapter 5): the panel's groups,
//! the estimate's run columns (estimate, truth, error and ±3σ, NEES), its plots, the 3σ ellipse
//! of the position estimate in the view, the quantities and the explanation's note. The loop
//! itself is [`crate::sim::control::imperfect`].

use crate::sim::control::imperfect::{Imperfections, Vehicle, VehicleRun};
use crate::sim::draw::{DrawList, Label, Polyline, Rgba};
use crate::sim::params::{ParamVisitor, Tunable};
use crate::sim::robust::ekf::chi2_bounds;
use crate::sim::robust::ErrorStats;
use crate::sim::run::Signal;
use crate::sim::scenario::chained::View;
use crate::sim::scenario::{PlotSpec, Quantity};
use glam::DVec3;

/// Colour of the estimate and its 3σ ellipse.
const ESTIMATE: Rgba = [1.0, 0.45, 0.85, 0.9];

/// The loop's vehicle for a view of order `n` (the model's wheelbase).
pub fn vehicle_of(view: View, n: usize) -> Vehicle {
    match view {
        View::Chain => Vehicle::Chain(n),
        View::Unicycle => Vehicle::Unicycle,
        View::Car(l) => Vehicle::Car(l),
    }
}

/// The panel's groups of the parts that are on (`noise` too when `with_noise`).
pub fn visit(imp: &mut Imperfections, with_noise: bool, v: &mut dyn ParamVisitor) {
    if with_noise {
        if let Some(n) = &mut imp.noise {
            v.begin_group("noise");
            n.visit(v);
            v.end_group();
        }
    }
    if let Some(p) = &mut imp.plant {
        v.begin_group("plant");
        p.visit(v);
        v.end_group();
    }
    if let Some(a) = &mut imp.actuator {
        v.begin_group("actuator");
        a.visit(v);
        v.end_group();
    }
    if let Some(e) = &mut imp.estimator {
        v.begin_group("estimator");
        e.visit(v);
        v.end_group();
    }
}

/// Extra recorded values per sample (for the budget).
pub fn columns(imp: &Imperfections) -> usize {
    if imp.estimator.is_some() {
        4 * 6 + 1
    } else {
        0
    }
}

/// The pose names of the estimate's columns.
fn names(vehicle: Vehicle) -> &'static [&'static str] {
    match vehicle {
        Vehicle::Car(_) => &["x", "y", "theta", "phi"],
        _ => &["x", "y", "theta"],
    }
}

/// The estimate's columns: `<q>_hat`, `<q>_true`, `err_<q>`, `3sigma_<q>`, `-3sigma_<q>` per pose
/// entry, and `nees` (none without a filter).
pub fn estimate_columns(r: &VehicleRun, vehicle: Vehicle) -> Vec<Signal> {
    if r.estimate.is_empty() {
        return Vec::new();
    }
    let mut cols = Vec::new();
    for (i, q) in names(vehicle).iter().enumerate() {
        let hat: Vec<f64> = r.estimate.iter().map(|e| e.x[i]).collect();
        // (Strided over the flat poses: `States::iter` slices each sample with its bounds.)
        let truth: Vec<f64> = r.pose.as_flat().iter().skip(i).step_by(r.pose.dim()).copied().collect();
        let err = hat.iter().zip(&truth).map(|(a, b)| a - b).collect();
        let s3: Vec<f64> = r.estimate.iter().map(|e| 3.0 * e.sigma[i]).collect();
        cols.push(Signal::new(format!("{q}_hat"), "estimate", hat));
        cols.push(Signal::new(format!("{q}_true"), "estimate", truth));
        cols.push(Signal::new(format!("err_{q}"), "estimate", err));
        cols.push(Signal::new(format!("-3sigma_{q}"), "estimate", s3.iter().map(|s| -s).collect()));
        cols.push(Signal::new(format!("3sigma_{q}"), "estimate", s3));
    }
    cols.push(Signal::new("nees", "estimate", r.estimate.iter().map(|e| e.nees).collect()));
    cols
}

/// The estimate's plots (none without a filter).
pub fn plots(imp: &Imperfections, vehicle: Vehicle) -> Vec<PlotSpec> {
    if imp.estimator.is_none() {
        return Vec::new();
    }
    let dof = names(vehicle).len();
    let (lo, hi) = chi2_bounds(dof);
    let mut p = vec![
        PlotSpec::time("EKF estimate against truth: x, y", "m", &["x_hat", "x_true", "y_hat", "y_true"]),
        PlotSpec::time(
            "EKF position error with ±3σ",
            "m",
            &["err_x", "3sigma_x", "-3sigma_x", "err_y", "3sigma_y", "-3sigma_y"],
        ),
        PlotSpec::time("EKF heading error with ±3σ", "rad", &["err_theta", "3sigma_theta", "-3sigma_theta"]),
    ];
    if dof == 4 {
        p.push(PlotSpec::time("EKF steering-angle error with ±3σ", "rad", &["err_phi", "3sigma_phi", "-3sigma_phi"]));
    }
    p.push(PlotSpec::time(&format!("NEES ({dof} dof; 95 % of χ²: {lo:.2}..{hi:.2})"), "", &["nees"]));
    p
}

/// `estimation_error`: |p̂ − p| over the run, m (with a filter).
pub fn estimation_error(r: &VehicleRun) -> Option<ErrorStats> {
    (!r.estimate.is_empty()).then(|| {
        ErrorStats::of(r.estimate.iter().zip(r.pose.iter()).map(|(e, p)| (e.x[0] - p[0]).hypot(e.x[1] - p[1])))
    })
}

/// `nees_within_bounds`: the fraction of samples whose NEES lies within its 95 % χ² bounds.
pub fn nees_within_bounds(r: &VehicleRun, vehicle: Vehicle) -> Option<f64> {
    if r.estimate.is_empty() {
        return None;
    }
    let (lo, hi) = chi2_bounds(names(vehicle).len());
    let inside = r.estimate.iter().filter(|e| e.nees >= lo && e.nees <= hi).count();
    Some(inside as f64 / r.estimate.len() as f64)
}

/// One line per part that is on, for the quantities and the explanation.
pub fn describe(imp: &Imperfections, vehicle: Vehicle) -> Vec<String> {
    let mut out = Vec::new();
    if let Some(n) = &imp.noise {
        if !imp.estimator.is_some_and(|e| e.use_estimate) {
            out.push(format!(
                "sensor noise: the law reads x + {} + {}·N(0,1) per coordinate, held {} s (seed {})",
                n.bias, n.sigma, n.period, n.seed
            ));
        }
    }
    if let Some(p) = &imp.plant {
        match vehicle {
            Vehicle::Car(l) if p.wheelbase > 0.0 && p.wheelbase != l => out.push(format!(
                "parameter error: the car's wheelbase is {} m, the controller's model {l} m (ρ = {:.3})",
                p.wheelbase,
                l / p.wheelbase
            )),
            Vehicle::Unicycle if p.speed_gain != 1.0 => out.push(format!(
                "parameter error: the unicycle's wheels are {:.3}× the model's (v and ω scale by it)",
                p.speed_gain
            )),
            _ => out.push("plant: as the model".into()),
        }
    }
    if let Some(a) = &imp.actuator {
        for (name, d) in [("u1", a.u1), ("u2", a.u2)] {
            if !d.is_ideal() {
                out.push(format!("actuator {name}: lag τ = {} s, rate limit {} /s (0: none)", d.tau, d.rate));
            }
        }
    }
    if let Some(e) = &imp.estimator {
        out.push(format!(
            "EKF: position fixes σ = {} m every {} s, heading σ = {} rad{}; the law reads {} (seed {})",
            e.sigma_pos,
            e.fix_period,
            e.sigma_heading,
            if matches!(vehicle, Vehicle::Car(_)) {
                format!(", steering σ = {} rad", e.sigma_steer)
            } else {
                String::new()
            },
            if e.use_estimate { "the estimate" } else { "the truth" },
            e.seed
        ));
    }
    out
}

/// The quantities of the parts that are on and of the filter.
pub fn quantities(imp: &Imperfections, r: &VehicleRun, vehicle: Vehicle) -> Vec<Quantity> {
    let mut q: Vec<Quantity> = describe(imp, vehicle).into_iter().map(|s| Quantity::new("imperfection", s)).collect();
    if let Some(e) = estimation_error(r) {
        q.push(Quantity::new("estimation error |p̂ − p| (rms, max)", format!("{:.4} m, {:.4} m", e.rms, e.max)));
    }
    if let Some(f) = nees_within_bounds(r, vehicle) {
        q.push(Quantity::new("NEES within its 95 % χ² bounds", format!("{:.1} % of the samples", 100.0 * f)));
    }
    if let Some(p) = r.pose.last() {
        q.push(Quantity::new("final distance to the origin", format!("{:.4} m", p[0].hypot(p[1]))));
    }
    q
}

/// The estimate at sample `k` and its 3σ position ellipse (the eigen-decomposition of P's
/// position block), drawn just above the ground.
pub fn draw(r: &VehicleRun, k: usize, out: &mut DrawList) {
    let Some(e) = r.estimate.get(k.min(r.estimate.len().saturating_sub(1))) else { return };
    let [a, b, c] = e.p_xy;
    // Principal axes of [[a, b], [b, c]].
    let mean = 0.5 * (a + c);
    let d = (0.25 * (a - c) * (a - c) + b * b).sqrt();
    let (l1, l2) = ((mean + d).max(0.0), (mean - d).max(0.0));
    let ang = 0.5 * (2.0 * b).atan2(a - c);
    let (s, co) = ang.sin_cos();
    let (r1, r2) = (3.0 * l1.sqrt(), 3.0 * l2.sqrt());
    let centre = DVec3::new(e.x[0], e.x[1], 0.03);
    let points = (0..=48)
        .map(|i| {
            let t = i as f64 / 48.0 * std::f64::consts::TAU;
            let (u, v) = (r1 * t.cos(), r2 * t.sin());
            centre + DVec3::new(co * u - s * v, s * u + co * v, 0.0)
        })
        .collect();
    out.lines.push(Polyline { points, color: ESTIMATE, width: 2.0, dashed: false });
    // The estimated heading, an arrow-like tick from the estimate.
    let (sh, ch) = e.x[2].sin_cos();
    let len = (r1 * 2.0).max(0.3);
    out.lines.push(Polyline {
        points: vec![centre, centre + DVec3::new(ch * len, sh * len, 0.0)],
        color: ESTIMATE,
        width: 2.0,
        dashed: true,
    });
    out.labels.push(Label {
        p_in_world: centre + DVec3::new(0.0, r1.max(0.2) + 0.1, 0.05),
        text: format!("EKF 3σ: {:.3} × {:.3} m", r1, r2),
        color: ESTIMATE,
    });
}
