//! The chapter-7 map, shared by the search and the formation scenarios: the UAV colours, the
//! heights of the drawn layers, what the map shows ([`MapView`]) and the pieces drawn on it
//! (region, polygons, discs, markers, aircraft, trails). Top-down, z up, miles.

use crate::sim::draw::{palette, yaw, DrawList, Glyph, GlyphKind, Polyline, Rgba, Surface};
use crate::sim::params::{ParamMeta, ParamVisitor, Tunable};
use crate::sim::run::Run;
use crate::sim::scenario::xy_path;
use crate::sim::uav::coverage::Rect;
use crate::sim::uav::polygon::triangulate;
use crate::sim::uav::Vec2;
use glam::DVec3;
use serde::Deserialize;

/// UAV colours (no red: red marks found targets).
const UAV_COLORS: [Rgba; 8] = [
    palette::BLUE,
    palette::ORANGE,
    palette::GREEN,
    palette::PURPLE,
    [0.10, 0.62, 0.68, 1.0],
    [0.55, 0.36, 0.20, 1.0],
    [0.88, 0.42, 0.68, 1.0],
    [0.50, 0.55, 0.15, 1.0],
];

/// The colour of UAV `i` (cycles).
pub fn uav_color(i: usize) -> Rgba {
    UAV_COLORS[i % UAV_COLORS.len()]
}

/// `c` with alpha `a`.
pub(super) fn with_alpha(c: Rgba, a: f32) -> Rgba {
    [c[0], c[1], c[2], a]
}

/// Above this many UAVs trails are 1-px hairlines (cheap on a software rasteriser).
const HAIRLINE_TEAM: usize = 12;
/// Segments of a drawn circle.
const CIRCLE_SEGMENTS: usize = 64;

// Heights of the map layers (miles): everything is drawn flat, slightly stacked.
pub(super) const Z_REGION: f64 = 0.0;
pub(super) const Z_FILL: f64 = 0.05;
pub(super) const Z_OUTLINE: f64 = 0.1;
pub(super) const Z_CIRCLE: f64 = 0.12;
pub(super) const Z_TRAIL: f64 = 0.15;
pub(super) const Z_EDGE: f64 = 0.2;
pub(super) const Z_GLYPH: f64 = 0.4;

/// What the map shows besides the vehicles.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct MapView {
    /// Wing span of the aircraft glyphs, miles.
    pub aircraft_span: f64,
    /// Search: each UAV's planned route through its waypoints, dashed (Fig. 7.7).
    pub show_route: bool,
    /// Search: cover circles (owner colour; bold once visited).
    pub show_circles: bool,
    /// Formation: the sensing graph of the displayed sample (edges j → i).
    pub show_sensing: bool,
    /// Formation: each UAV's slot φ_i^d (7.3.2) and the virtual leader.
    pub show_slots: bool,
    /// Trails of the UAVs up to the displayed time.
    pub show_trails: bool,
    /// Formation: earlier poses drawn at this many evenly spaced times before the displayed
    /// one, each group's outline (convex hull) joining them (Figs. 7.9–7.11).
    pub snapshots: usize,
}

impl Default for MapView {
    fn default() -> Self {
        MapView {
            aircraft_span: 2.0,
            show_route: false,
            show_circles: true,
            show_sensing: true,
            show_slots: true,
            show_trails: true,
            snapshots: 0,
        }
    }
}

impl Tunable for MapView {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        v.begin_group("view");
        v.real(
            ParamMeta::positive("aircraft_span", "mi", 0.0, 100.0, "wing span of the aircraft glyphs"),
            &mut self.aircraft_span,
        );
        v.flag(ParamMeta::new("show_route", "", 0.0, 0.0, "planned waypoint routes (Fig. 7.7)"), &mut self.show_route);
        v.flag(ParamMeta::new("show_circles", "", 0.0, 0.0, "cover circles"), &mut self.show_circles);
        v.flag(ParamMeta::new("show_sensing", "", 0.0, 0.0, "sensing graph edges"), &mut self.show_sensing);
        v.flag(ParamMeta::new("show_slots", "", 0.0, 0.0, "formation slots and virtual leader"), &mut self.show_slots);
        v.flag(ParamMeta::new("show_trails", "", 0.0, 0.0, "trails"), &mut self.show_trails);
        v.integer(
            ParamMeta::new("snapshots", "", 0.0, 50.0, "formation: earlier poses drawn along the trails"),
            &mut self.snapshots,
        );
        v.end_group();
    }
}

/// A closed circle of centre `c` and radius `r` at height `z`.
pub(super) fn circle_points(c: Vec2, r: f64, z: f64) -> Vec<DVec3> {
    (0..=CIRCLE_SEGMENTS)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / CIRCLE_SEGMENTS as f64;
            DVec3::new(c[0] + r * a.cos(), c[1] + r * a.sin(), z)
        })
        .collect()
}

/// A filled disc of centre `c` and radius `r` at height `z`.
pub(super) fn disc_mesh(c: Vec2, r: f64, z: f64, color: Rgba) -> Surface {
    let mut positions = vec![[c[0], c[1], z]];
    for k in 0..CIRCLE_SEGMENTS {
        let a = std::f64::consts::TAU * k as f64 / CIRCLE_SEGMENTS as f64;
        positions.push([c[0] + r * a.cos(), c[1] + r * a.sin(), z]);
    }
    let n = CIRCLE_SEGMENTS as u32;
    let indices = (0..n).map(|k| [0, 1 + k, 1 + (k + 1) % n]).collect();
    Surface::Mesh { positions, indices, color }
}

/// A filled rectangle at height `z`.
fn rect_mesh(r: &Rect, z: f64, color: Rgba) -> Surface {
    Surface::rect([r.x0, r.x1], [r.y0, r.y1], z, color)
}

/// The closed outline of a rectangle at height `z`.
fn rect_outline(r: &Rect, z: f64) -> Vec<DVec3> {
    [[r.x0, r.y0], [r.x1, r.y0], [r.x1, r.y1], [r.x0, r.y1], [r.x0, r.y0]]
        .iter()
        .map(|p| DVec3::new(p[0], p[1], z))
        .collect()
}

/// A polygon of Table 7.3, filled and outlined.
pub(super) fn draw_polygon(poly: &[Vec2], out: &mut DrawList) {
    out.surfaces.push(Surface::Mesh {
        positions: poly.iter().map(|p| [p[0], p[1], Z_FILL]).collect(),
        indices: triangulate(poly),
        color: [0.42, 0.40, 0.40, 1.0],
    });
    let mut pts: Vec<DVec3> = poly.iter().map(|p| DVec3::new(p[0], p[1], Z_OUTLINE)).collect();
    if let Some(&first) = pts.first() {
        pts.push(first);
    }
    out.lines.push(Polyline { points: pts, color: palette::BLACK, width: 2.0, dashed: false });
}

/// The ground grid under the region and the region itself, filled and outlined.
pub(super) fn draw_region(r: &Rect, out: &mut DrawList) {
    let w = (r.x1 - r.x0).max(r.y1 - r.y0);
    out.surfaces.push(Surface::Ground {
        center: [0.5 * (r.x0 + r.x1), 0.5 * (r.y0 + r.y1)],
        half_extent: 0.5 * w + 0.1 * w,
        spacing: crate::sim::math::ticks::grid_spacing(w),
    });
    out.surfaces.push(rect_mesh(r, Z_REGION + 0.01, [0.86, 0.91, 0.80, 0.55]));
    out.lines.push(Polyline { points: rect_outline(r, Z_OUTLINE), color: palette::BLACK, width: 1.5, dashed: false });
}

/// An aircraft glyph at `p` heading `theta`.
fn draw_uav(out: &mut DrawList, p: DVec3, theta: f64, span: f64, color: Rgba) {
    out.glyphs.push(Glyph {
        kind: GlyphKind::Aircraft { span },
        p_in_world: DVec3::new(p.x, p.y, Z_GLYPH),
        world_from_body: yaw(theta),
        color,
    });
}

/// A round marker at `p`.
pub(super) fn marker(out: &mut DrawList, p: Vec2, z: f64, radius: f64, color: Rgba) {
    out.glyphs.push(Glyph {
        kind: GlyphKind::Marker { radius },
        p_in_world: DVec3::new(p[0], p[1], z),
        world_from_body: glam::DQuat::IDENTITY,
        color,
    });
}

/// Each UAV's trail up to sample `k` (when shown) and its aircraft at sample `k`.
pub(super) fn draw_tracks(run: &Run, q: usize, k: usize, view: &MapView, out: &mut DrawList) {
    let width = if q > HAIRLINE_TEAM { 1.0 } else { 2.0 };
    for i in 0..q {
        let (xs, ys) = (format!("uav{}.x", i + 1), format!("uav{}.y", i + 1));
        let color = uav_color(i);
        if view.show_trails {
            let points = xy_path(run, &xs, &ys, k + 1, Z_TRAIL, DVec3::ZERO);
            if points.len() >= 2 {
                out.lines.push(Polyline { points, color, width, dashed: false });
            }
        }
        let at = |n: &str| run.signal(&format!("uav{}.{n}", i + 1)).and_then(|s| s.values.get(k)).copied();
        if let (Some(x), Some(y), Some(th)) = (at("x"), at("y"), at("theta")) {
            draw_uav(out, DVec3::new(x, y, 0.0), th, view.aircraft_span, color);
        }
    }
}
