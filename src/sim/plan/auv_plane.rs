//! The (b4, c4) decision plane of Fig. 6.4 for one plan of section 6.2.4: the performance index's
//! contour ellipses (6.2.16) around the optimum (6.2.13), each known hill's forbidden region
//! (above its parabola boundary, (6.2.9)), the depth strip (6.2.10), and the points the text marks:
//! "*" the optimum when it is chosen; otherwise "x" the rejected optimum and "+" the first
//! collision-free contour point, or "o" the point moved into the depth strip.
//!
//! b4 is of order 10⁻⁶ and c4 of order 10⁻⁴ in the text's scenarios, so each axis is drawn in a
//! power of ten chosen from the view, named in the axis label ("b4 [1e-6]": the ticks read in
//! units of 10⁻⁶).

use crate::sim::draw::{palette, Rgba};
use crate::sim::plan::auv_poly::{hill_forbidden_boundary, AuvPlanParams, Plan, PlanKind};
use crate::sim::scenario::{Diagram, DiagramLine, DiagramPoint, Marker};
use crate::sim::world::Hill;

/// Columns across the view at which the hills' boundaries are evaluated.
const COLUMNS: usize = 241;

/// Points per contour ellipse.
const ELLIPSE_POINTS: usize = 121;

/// Contour levels drawn, as multiples of the view's reference level L (the level through the
/// chosen point when it is not the optimum): radii ½, 1, 1½ and 2 of the ellipse through L.
const LEVELS: [f64; 4] = [0.25, 1.0, 2.25, 4.0];

/// Half-width of the view in units of the reference ellipse's semi-axes.
const VIEW: f64 = 2.2;

/// Colours of the hills' regions, in the order of `hills`.
const HILL_COLORS: [Rgba; 4] = [palette::ORANGE, palette::RED, palette::PURPLE, palette::GREEN];

/// The plane of Fig. 6.4 for `plan`, made at time `from`, among the known `hills` (name, hill) of
/// water `depth` deep, on the planner's samples (`params`). `caption` says which plan it is.
pub fn decision_plane(
    from: f64,
    caption: String,
    plan: &Plan,
    hills: &[(String, Hill)],
    depth: f64,
    params: &AuvPlanParams,
) -> Diagram {
    let pi = &plan.pi;
    let (bo, co) = pi.optimum();
    let j_min = pi.min_value();
    // The reference level: through the chosen point, or (an optimal plan) a small fraction of J*.
    let through = pi.value(plan.b4, plan.c4) - j_min;
    let level = if through > 1e-9 * j_min.abs().max(1.0) { through } else { 0.02 * j_min.abs().max(1e-12) };
    let (rb, rc) = ((level / pi.p1).sqrt(), (level / pi.p3).sqrt());
    let (b_lo, b_hi) = (bo - VIEW * rb, bo + VIEW * rb);
    let (c_lo, c_hi) = (co - VIEW * rc, co + VIEW * rc);
    let (sb, eb) = axis_scale(b_lo, b_hi);
    let (sc, ec) = axis_scale(c_lo, c_hi);
    let pt = |b: f64, c: f64| [b * sb, c * sc];
    let mut lines = Vec::new();
    // Forbidden regions: shaded from the boundary up to the top of the view, one run of columns
    // per stretch where the boundary is inside the view.
    let b4s: Vec<f64> = (0..COLUMNS).map(|i| b_lo + (b_hi - b_lo) * i as f64 / (COLUMNS - 1) as f64).collect();
    for (k, (name, hill)) in hills.iter().enumerate() {
        let bound = hill_forbidden_boundary(&plan.family, hill, depth, params, &b4s);
        let color = HILL_COLORS[k % HILL_COLORS.len()];
        let mut run: Vec<[f64; 2]> = Vec::new();
        let mut flush = |run: &mut Vec<[f64; 2]>| {
            if run.len() >= 2 {
                lines.push(DiagramLine {
                    name: format!("{name}: collides above (6.2.9)"),
                    points: std::mem::take(run),
                    color,
                    dashed: false,
                    fill_to: Some(c_hi * sc),
                });
            }
            run.clear();
        };
        for (&b, &c) in b4s.iter().zip(&bound) {
            if c.is_finite() && c < c_hi {
                run.push(pt(b, c.max(c_lo)));
            } else {
                flush(&mut run);
            }
        }
        flush(&mut run);
    }
    // The depth strip (6.2.10): its edges where they fall inside the view, the outside shaded.
    for (edge, other, label) in [(plan.strip.lo, c_lo, "z < 0 below"), (plan.strip.hi, c_hi, "z > d above")] {
        if edge > c_lo && edge < c_hi {
            lines.push(DiagramLine {
                name: format!("depth strip (6.2.10): {label}"),
                points: vec![pt(b_lo, edge), pt(b_hi, edge)],
                color: palette::BLUE,
                dashed: true,
                fill_to: Some(other * sc),
            });
        }
    }
    // PI contours (6.2.16).
    for f in LEVELS {
        let (ab, ac) = (rb * f.sqrt(), rc * f.sqrt());
        let points = (0..ELLIPSE_POINTS)
            .map(|i| {
                let a = std::f64::consts::TAU * i as f64 / (ELLIPSE_POINTS - 1) as f64;
                pt(bo + ab * a.cos(), co + ac * a.sin())
            })
            .collect();
        lines.push(DiagramLine {
            name: "PI contours J = const (6.2.16)".into(),
            points,
            color: palette::GREY,
            dashed: true,
            fill_to: None,
        });
    }
    let mut points = Vec::new();
    let chosen = pt(plan.b4, plan.c4);
    match plan.kind {
        PlanKind::Optimal => points.push(DiagramPoint {
            name: "* optimal and collision-free (6.2.13)".into(),
            at: chosen,
            marker: Marker::Star,
            color: palette::GREEN,
        }),
        kind => {
            points.push(DiagramPoint {
                name: "x optimum (6.2.13), rejected".into(),
                at: pt(bo, co),
                marker: Marker::Cross,
                color: palette::RED,
            });
            let (name, marker) = if kind == PlanKind::DepthAdjusted {
                ("o moved into the depth strip", Marker::Circle)
            } else {
                ("+ first collision-free contour point", Marker::Plus)
            };
            points.push(DiagramPoint { name: name.into(), at: chosen, marker, color: palette::BLUE });
        }
    }
    Diagram {
        from,
        caption,
        x_label: axis_label("b4", eb),
        y_label: axis_label("c4", ec),
        x_range: (b_lo * sb, b_hi * sb),
        y_range: (c_lo * sc, c_hi * sc),
        lines,
        points,
    }
}

/// (10^−e, e) with e the exponent of the larger end of [lo, hi], so the axis reads in units of 10^e.
fn axis_scale(lo: f64, hi: f64) -> (f64, i32) {
    let big = lo.abs().max(hi.abs());
    if !(big.is_finite() && big > 0.0) {
        return (1.0, 0);
    }
    let e = big.log10().floor() as i32;
    (10f64.powi(-e), e)
}

/// "b4 [1e-6]" for exponent −6 ("b4" for 0): the unit the axis reads in.
fn axis_label(name: &str, e: i32) -> String {
    if e == 0 {
        name.to_string()
    } else {
        format!("{name} [1e{e}]")
    }
}
