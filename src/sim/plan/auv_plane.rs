//! The (b4, c4) decision plane of Fig. 6.4 for one plan of section 6.2.4: the performance index's
//! contour ellipses (6.2.16) around the optimum (6.2.13), each known hill's forbidden region
//! (above its parabola boundary, (6.2.9)), each known sphere's (the c4 intervals its sampled
//! criterion rejects, shaded column by column), the depth strip (6.2.10), and the points the text marks:
//! "*" the optimum when it is chosen; otherwise "x" the rejected optimum and "+" the first
//! collision-free contour point, or "o" the point moved into the depth strip.
//!
//! b4 is of order 10⁻⁶ and c4 of order 10⁻⁴ in the text's scenarios, so each axis is drawn in a
//! power of ten chosen from the view, named in the axis label ("b4 [1e-6]": the ticks read in
//! units of 10⁻⁶).

use crate::sim::draw::{palette, Rgba};
use crate::sim::draw::{Diagram, DiagramLine, DiagramPoint, DiagramRegion, Marker};
use crate::sim::plan::auv_poly::{hill_forbidden_boundary, sphere_forbidden_intervals, AuvPlanParams, Plan, PlanKind};
use crate::sim::world::{Hill, Sphere};

/// Columns across the view at which the hills' boundaries are evaluated.
const COLUMNS: usize = 241;

/// Points per contour ellipse.
const ELLIPSE_POINTS: usize = 121;

/// Contour levels drawn, as multiples of the view's reference level L (the level through the
/// chosen point when it is not the optimum): radii ½, 1, 1½ and 2 of the ellipse through L.
const LEVELS: [f64; 4] = [0.25, 1.0, 2.25, 4.0];

/// Half-width of the view in units of the reference ellipse's semi-axes.
const VIEW: f64 = 2.2;

/// How much an optimal plan's view may widen to show the nearest obstacle.
const WIDEN: f64 = 10.0;

/// Colours of the obstacles' regions: hills in order, then spheres.
const REGION_COLORS: [Rgba; 4] = [palette::ORANGE, palette::RED, palette::PURPLE, palette::GREEN];

/// The obstacles a plan knew, by name: what [`decision_plane`] draws.
#[derive(Debug, Clone, Default)]
pub struct KnownObstacles {
    /// ("hill k", hill).
    pub hills: Vec<(String, Hill)>,
    /// ("sphere k", sphere).
    pub spheres: Vec<(String, Sphere)>,
}

/// The plane of Fig. 6.4 for `plan`, made at time `from`, among the `known` obstacles in water
/// `depth` deep, on the planner's samples (`params`). `caption` says which plan it is.
pub fn decision_plane(
    from: f64,
    caption: String,
    plan: &Plan,
    known: &KnownObstacles,
    depth: f64,
    params: &AuvPlanParams,
) -> Diagram {
    let hills = &known.hills;
    let pi = &plan.pi;
    let (bo, co) = pi.optimum();
    let j_min = pi.min_value();
    // The reference level: through the chosen point, or (an optimal plan) a small fraction of J*.
    let through = pi.value(plan.b4, plan.c4) - j_min;
    let at_optimum = through <= 1e-9 * j_min.abs().max(1.0);
    let mut level = if at_optimum { 0.02 * j_min.abs().max(1e-12) } else { through };
    if at_optimum {
        // An optimal plan: widen the view (up to 10×) until it shows the nearest known obstacle's
        // region, which is what kept the plan from being different.
        if let Some(l) = nearest_obstacle_level(plan, known, depth, params, WIDEN * WIDEN * level) {
            level = level.max(1.3 * l).min(WIDEN * WIDEN * level);
        }
    }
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
        let color = REGION_COLORS[k % REGION_COLORS.len()];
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
    // Spheres: per pair of neighbouring columns, a trapezoid per interval when both columns have
    // as many intervals (the common case), otherwise each column's own rectangles.
    let mut regions = Vec::new();
    for (k, (name, sphere)) in known.spheres.iter().enumerate() {
        let ivs = sphere_forbidden_intervals(&plan.family, sphere, depth, params, &b4s);
        let color = REGION_COLORS[(hills.len() + k) % REGION_COLORS.len()];
        let clip = |(lo, hi): (f64, f64)| {
            let (lo, hi) = (lo.max(c_lo), hi.min(c_hi));
            (lo < hi).then_some((lo, hi))
        };
        let mut push = |points: Vec<[f64; 2]>| {
            regions.push(DiagramRegion { name: format!("{name}: collides inside"), points, color });
        };
        for j in 0..COLUMNS - 1 {
            let (b0, b1) = (b4s[j], b4s[j + 1]);
            if ivs[j].len() == ivs[j + 1].len() {
                for (&a, &b) in ivs[j].iter().zip(&ivs[j + 1]) {
                    if let (Some(a), Some(b)) = (clip(a), clip(b)) {
                        push(vec![pt(b0, a.0), pt(b1, b.0), pt(b1, b.1), pt(b0, a.1)]);
                    }
                }
            } else {
                for a in ivs[j].iter().filter_map(|&a| clip(a)) {
                    push(vec![pt(b0, a.0), pt(b1, a.0), pt(b1, a.1), pt(b0, a.1)]);
                }
            }
        }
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
            let (name, marker) = match kind {
                PlanKind::DepthAdjusted => ("o moved into the depth strip", Marker::Circle),
                PlanKind::LimitAdjusted => ("o first point within the actuator limits", Marker::Circle),
                _ => ("+ first collision-free contour point", Marker::Plus),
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
        regions,
        lines,
        points,
    }
}

/// The smallest J − J* of a forbidden point of `known`'s regions within the view of level `wide`
/// (evaluated on the view's columns), if any.
fn nearest_obstacle_level(
    plan: &Plan,
    known: &KnownObstacles,
    depth: f64,
    params: &AuvPlanParams,
    wide: f64,
) -> Option<f64> {
    let pi = &plan.pi;
    let (bo, co) = pi.optimum();
    let rb = (wide / pi.p1).sqrt();
    let b4s: Vec<f64> =
        (0..COLUMNS).map(|i| bo - VIEW * rb + 2.0 * VIEW * rb * i as f64 / (COLUMNS - 1) as f64).collect();
    let at = |b: f64, c: f64| pi.p1 * (b - bo).powi(2) + pi.p3 * (c - co).powi(2);
    let mut best = f64::INFINITY;
    for (_, hill) in &known.hills {
        for (&b, &c) in b4s.iter().zip(&hill_forbidden_boundary(&plan.family, hill, depth, params, &b4s)) {
            if c.is_finite() {
                best = best.min(at(b, c.max(co)));
            }
        }
    }
    for (_, sphere) in &known.spheres {
        for (&b, ivs) in b4s.iter().zip(&sphere_forbidden_intervals(&plan.family, sphere, depth, params, &b4s)) {
            for &(lo, hi) in ivs {
                best = best.min(at(b, co.clamp(lo, hi)));
            }
        }
    }
    (best.is_finite() && best <= wide).then_some(best)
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
