//! Chapter 7 in the app: the search mission of section 7.4 (`uav_search`) and cooperative
//! formation flight of section 7.3 (`uav_formation`), drawn on the map (z up, miles).
//!
//! **Outputs.** Both record `t`, then `uav<i>.x, uav<i>.y, uav<i>.theta, uav<i>.v, uav<i>.omega`
//! for i = 1..q (CSV columns in that order), then scenario signals:
//! - `uav_search`: `search.min_separation` (least distance between two UAVs, miles),
//!   `search.waypoints_visited`, `search.targets_found` (counts up to the sample).
//!   `results()`: `coverage_fraction`, `waypoints_visited`, `waypoints_total`, `targets_found`,
//!   `targets` (position, time, finder), `uav_radius`, `min_separation`,
//!   `min_obstacle_clearance` (least signed distance of a UAV centre to a polygon of Table 7.3
//!   minus r; > 0 means no envelope touched a polygon; null without polygons), `cover_circles`.
//! - `uav_formation`: `formation.error` (max over all UAVs of ‖ζ_i‖ of (7.3.3), miles),
//!   `formation.min_separation` (least distance between two UAVs at the sample, over every
//!   group), and `formation.min_obstacle_clearance` when the scene has obstacles.
//!   `results()`: `formation_error` = `{initial, final, max}` (max over groups of each group's
//!   statistics), `uav_radius`, `min_separation` (least over every integration step within a
//!   group and over the recorded samples across groups), `min_obstacle_clearance` (null without
//!   obstacles), `groups` (each group's metrics).
//!
//! **Readings.** The `[sim]` table gives the step, the horizon and `record_every` for the whole
//! scene; the core's own `dt`/`horizon`/`record_every` are not scene keys. Several formation
//! groups (Fig. 7.11: two groups patrolling) are independent formations (`[groups.<name>]`, UAVs
//! numbered through the groups in name order) sharing the time grid; they do not sense each
//! other, and their mutual separation is measured at the recorded samples only.
//!
//! **Handles.** Search: targets and polygons (dragged by their vertex mean). Formation: the
//! waypoints of (7.3.8), the circle centres of section 7.3.3 (the patrolled targets), static
//! obstacles, the start of each moving obstacle and the scene's targets. A drag re-simulates the
//! whole horizon. Measured in a debug build on the shared 2-core machine (release not measured):
//! the search of Tables 7.1–7.3 (3000 s at dt = 1 s) loads and simulates in 1.5 s, a six-UAV
//! formation re-simulates 200 s at dt = 0.05 s in 0.1 s (the 900 s scenes ≈ 0.45 s).

use std::collections::BTreeMap;

use crate::scene::SceneConfig;
use crate::sim::draw::{palette, yaw, DrawList, Glyph, GlyphKind, Polyline, Rgba, Surface};
use crate::sim::params::{ParamMeta, ParamVisitor, Tunable};
use crate::sim::run::Run;
use crate::sim::scenario::{xy_path, Handle, PlotSpec, Quantity, Scenario};
use crate::sim::uav::coverage::Rect;
use crate::sim::uav::formation::{run_formation, FormationParams, FormationRun, TrajectoryKind};
use crate::sim::uav::mission::{run_search, SearchParams, SearchRun};
use crate::sim::uav::polygon::{bounding_circle, convex_hull, point_in_polygon, signed_distance, triangulate};
use crate::sim::uav::{dist, dist2, min_pair_dist2, Vec2};
use crate::sim::SimError;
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

fn with_alpha(c: Rgba, a: f32) -> Rgba {
    [c[0], c[1], c[2], a]
}

/// Above this many UAVs trails are 1-px hairlines (cheap on a software rasteriser).
const HAIRLINE_TEAM: usize = 12;
/// Segments of a drawn circle.
const CIRCLE_SEGMENTS: usize = 64;

// Heights of the map layers (miles): everything is drawn flat, slightly stacked.
const Z_REGION: f64 = 0.0;
const Z_FILL: f64 = 0.05;
const Z_OUTLINE: f64 = 0.1;
const Z_CIRCLE: f64 = 0.12;
const Z_TRAIL: f64 = 0.15;
const Z_EDGE: f64 = 0.2;
const Z_GLYPH: f64 = 0.4;

/// The `[sim]` table of the chapter-7 scenes.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct UavSimSettings {
    /// Fixed step (s): the planner's step (search) or the RK4 step and sensing sampling period
    /// (formation).
    pub dt: f64,
    /// Horizon (s).
    pub duration: f64,
    /// Formation: record every this many steps (the search records every step).
    pub record_every: usize,
}

impl Default for UavSimSettings {
    fn default() -> Self {
        UavSimSettings { dt: 0.05, duration: 60.0, record_every: 1 }
    }
}

impl Tunable for UavSimSettings {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        v.begin_group("sim");
        v.real(
            ParamMeta::positive("dt", "s", 0.0, 10.0, "fixed step (formation: sensing sampling period)"),
            &mut self.dt,
        );
        v.real(ParamMeta::positive("duration", "s", 0.0, 1e6, "horizon of the run"), &mut self.duration);
        v.integer(
            ParamMeta::new("record_every", "", 1.0, 1e6, "formation: steps per recorded sample"),
            &mut self.record_every,
        );
        v.end_group();
    }
}

impl UavSimSettings {
    fn check(&self) -> Result<(), SimError> {
        if self.duration < self.dt {
            return Err(SimError::invalid("sim.duration", "at least one step (duration >= dt)", self.duration));
        }
        if self.duration / self.dt > 1e7 {
            return Err(SimError::invalid("sim.dt", "at most 10^7 steps over the horizon (larger dt)", self.dt));
        }
        Ok(())
    }
}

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

/// Renames a core error's field into the scene's dotted path: `dt`/`horizon`/`record_every`
/// live in `[sim]`, everything else under `group`.
fn in_scene(e: SimError, group: &str) -> SimError {
    match e {
        SimError::InvalidParameter { name, expected, got } => {
            let name = match name.as_str() {
                "dt" => "sim.dt".to_string(),
                "horizon" => "sim.duration".to_string(),
                "record_every" => "sim.record_every".to_string(),
                _ => format!("{group}.{name}"),
            };
            SimError::InvalidParameter { name, expected, got }
        }
        SimError::Singular { what, at } => SimError::Singular { what, at: format!("{group}.{at}") },
        other => other,
    }
}

// ---------------------------------------------------------------------------------------------
// Geometry for the draw list.

fn circle_points(c: Vec2, r: f64, z: f64) -> Vec<DVec3> {
    (0..=CIRCLE_SEGMENTS)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / CIRCLE_SEGMENTS as f64;
            DVec3::new(c[0] + r * a.cos(), c[1] + r * a.sin(), z)
        })
        .collect()
}

fn disc_mesh(c: Vec2, r: f64, z: f64, color: Rgba) -> Surface {
    let mut positions = vec![[c[0], c[1], z]];
    for k in 0..CIRCLE_SEGMENTS {
        let a = std::f64::consts::TAU * k as f64 / CIRCLE_SEGMENTS as f64;
        positions.push([c[0] + r * a.cos(), c[1] + r * a.sin(), z]);
    }
    let n = CIRCLE_SEGMENTS as u32;
    let indices = (0..n).map(|k| [0, 1 + k, 1 + (k + 1) % n]).collect();
    Surface::Mesh { positions, indices, color }
}

fn rect_mesh(r: &Rect, z: f64, color: Rgba) -> Surface {
    Surface::rect([r.x0, r.x1], [r.y0, r.y1], z, color)
}

fn rect_outline(r: &Rect, z: f64) -> Vec<DVec3> {
    [[r.x0, r.y0], [r.x1, r.y0], [r.x1, r.y1], [r.x0, r.y1], [r.x0, r.y0]]
        .iter()
        .map(|p| DVec3::new(p[0], p[1], z))
        .collect()
}

fn draw_polygon(poly: &[Vec2], out: &mut DrawList) {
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

fn draw_region(r: &Rect, out: &mut DrawList) {
    let w = (r.x1 - r.x0).max(r.y1 - r.y0);
    out.surfaces.push(Surface::Ground {
        center: [0.5 * (r.x0 + r.x1), 0.5 * (r.y0 + r.y1)],
        half_extent: 0.5 * w + 0.1 * w,
        spacing: crate::sim::math::ticks::grid_spacing(w),
    });
    out.surfaces.push(rect_mesh(r, Z_REGION + 0.01, [0.86, 0.91, 0.80, 0.55]));
    out.lines.push(Polyline { points: rect_outline(r, Z_OUTLINE), color: palette::BLACK, width: 1.5, dashed: false });
}

fn draw_uav(out: &mut DrawList, p: DVec3, theta: f64, span: f64, color: Rgba) {
    out.glyphs.push(Glyph {
        kind: GlyphKind::Aircraft { span },
        p_in_world: DVec3::new(p.x, p.y, Z_GLYPH),
        world_from_body: yaw(theta),
        color,
    });
}

fn marker(out: &mut DrawList, p: Vec2, z: f64, radius: f64, color: Rgba) {
    out.glyphs.push(Glyph {
        kind: GlyphKind::Marker { radius },
        p_in_world: DVec3::new(p[0], p[1], z),
        world_from_body: glam::DQuat::IDENTITY,
        color,
    });
}

fn draw_tracks(run: &Run, q: usize, k: usize, view: &MapView, out: &mut DrawList) {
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

/// Least pairwise distance of `pts` (∞ for fewer than two), as the formation core measures it.
fn min_pair(pts: &[Vec2]) -> f64 {
    min_pair_dist2(pts).sqrt()
}

/// Columns `uav<i>.x|y|theta|v|omega` of a set of tracks, UAVs numbered from `first`.
fn track_columns(tracks: &[crate::sim::uav::mission::UavTrack], first: usize) -> Vec<(String, String, Vec<f64>)> {
    let mut cols = Vec::with_capacity(5 * tracks.len());
    for (i, u) in tracks.iter().enumerate() {
        for (n, v) in [("x", &u.x), ("y", &u.y), ("theta", &u.theta), ("v", &u.v), ("omega", &u.omega)] {
            let group = if n == "v" || n == "omega" { "input" } else { "state" };
            cols.push((format!("uav{}.{n}", first + i + 1), group.to_string(), v.clone()));
        }
    }
    cols
}

fn uav_prefixes(q: usize) -> Vec<String> {
    (1..=q).map(|i| format!("uav{i}")).collect()
}

fn per_uav_plot(title: &str, y_label: &str, q: usize, signal: &str) -> PlotSpec {
    let prefixes = uav_prefixes(q);
    let refs: Vec<&str> = prefixes.iter().map(String::as_str).collect();
    let colors: Vec<Rgba> = (0..q).map(uav_color).collect();
    PlotSpec::per_prefix(title, y_label, &refs, signal, &colors)
}

fn json_num(v: f64) -> serde_json::Value {
    if v.is_finite() {
        serde_json::json!(v)
    } else {
        serde_json::Value::Null
    }
}

fn mean(poly: &[Vec2]) -> Vec2 {
    let n = poly.len().max(1) as f64;
    let s = poly.iter().fold([0.0, 0.0], |a, p| [a[0] + p[0], a[1] + p[1]]);
    [s[0] / n, s[1] / n]
}

// ---------------------------------------------------------------------------------------------
// The search mission.

/// The scene file of the search mission (section 7.4, Figs. 7.7–7.8).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UavSearchScene {
    /// Always `"uav_search"`.
    pub scenario: String,
    /// Optional window title.
    #[serde(default)]
    pub title: Option<String>,
    /// Step and horizon.
    pub sim: UavSimSettings,
    /// Fly only the first `uav_count` starts (all when absent).
    #[serde(default)]
    pub uav_count: Option<usize>,
    /// The mission (region, starts, polygons, targets, R_s, planner).
    #[serde(default)]
    pub search: SearchParams,
    /// What the map shows.
    #[serde(default)]
    pub view: MapView,
}

impl SceneConfig for UavSearchScene {
    const KIND: &'static str = "uav_search";
    fn into_scenario(self) -> Result<Box<dyn Scenario>, SimError> {
        let uav_count = self.uav_count.unwrap_or(self.search.starts.len());
        let s = UavSearch {
            sim: self.sim,
            uav_count,
            search: self.search,
            view: self.view,
            title: self.title,
            run: Run::default(),
            result: None,
            min_separation: f64::INFINITY,
            min_clearance: f64::INFINITY,
        };
        s.params_for_run()?;
        Ok(Box::new(s))
    }
}

/// The search mission scenario.
#[derive(Debug, Clone)]
pub struct UavSearch {
    /// Step and horizon (the planner's dt and horizon).
    pub sim: UavSimSettings,
    /// How many of the starts fly (1..=starts).
    pub uav_count: usize,
    /// Mission parameters.
    pub search: SearchParams,
    /// Map view.
    pub view: MapView,
    title: Option<String>,
    run: Run,
    result: Option<SearchRun>,
    min_separation: f64,
    min_clearance: f64,
}

impl UavSearch {
    /// The core's run (after `simulate`).
    pub fn search_run(&self) -> Option<&SearchRun> {
        self.result.as_ref()
    }

    fn params_for_run(&self) -> Result<SearchParams, SimError> {
        self.sim.check()?;
        let n = self.search.starts.len();
        if self.uav_count == 0 || self.uav_count > n {
            return Err(SimError::invalid("uav_count", &format!("1 to the number of starts ({n})"), self.uav_count));
        }
        let mut p = self.search.clone();
        p.starts.truncate(self.uav_count);
        p.dt = self.sim.dt;
        p.horizon = self.sim.duration;
        p.validate().map_err(|e| in_scene(e, "search"))?;
        Ok(p)
    }

    fn q(&self) -> usize {
        self.result.as_ref().map_or(0, |r| r.uavs.len())
    }
}

impl Tunable for UavSearch {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        self.sim.visit(v);
        v.integer(
            ParamMeta::new("uav_count", "", 1.0, 64.0, "UAVs flying (the first of the starts)"),
            &mut self.uav_count,
        );
        v.begin_group("search");
        self.search.visit(v);
        v.end_group();
        self.view.visit(v);
    }
}

impl Scenario for UavSearch {
    fn kind(&self) -> &'static str {
        UavSearchScene::KIND
    }

    fn title(&self) -> String {
        self.title.clone().unwrap_or_else(|| "UAV coverage search (section 7.4)".into())
    }

    fn params(&mut self) -> &mut dyn Tunable {
        self
    }

    fn simulate(&mut self) -> Result<(), SimError> {
        let p = self.params_for_run()?;
        let r = run_search(&p).map_err(|e| in_scene(e, "search"))?;
        let n = r.t.len();
        let mut sep = Vec::with_capacity(n);
        let mut visited = Vec::with_capacity(n);
        let mut found = Vec::with_capacity(n);
        let mut visit_times: Vec<f64> = r.plan.circles.iter().filter_map(|c| c.visited_at).collect();
        visit_times.sort_by(f64::total_cmp);
        let mut found_times: Vec<f64> = r.targets.iter().filter_map(|t| t.found_at).collect();
        found_times.sort_by(f64::total_cmp);
        let mut pts = Vec::with_capacity(r.uavs.len());
        let mut min_clear = f64::INFINITY;
        // A polygon whose bounding circle shows it cannot lower the minimum is skipped (the
        // signed distance is at least |q − c| − R): the minimum is the same.
        let bounds: Vec<(Vec2, f64)> = r.polygons.iter().map(|poly| bounding_circle(poly)).collect();
        for k in 0..n {
            pts.clear();
            pts.extend(r.uavs.iter().map(|u| [u.x[k], u.y[k]]));
            sep.push(min_pair(&pts));
            let t = r.t[k];
            visited.push(visit_times.partition_point(|v| *v <= t) as f64);
            found.push(found_times.partition_point(|v| *v <= t) as f64);
            for q in &pts {
                for (poly, (c, big_r)) in r.polygons.iter().zip(&bounds) {
                    if dist(*q, *c) - big_r - p.avoid.uav_radius >= min_clear {
                        continue;
                    }
                    min_clear = min_clear.min(signed_distance(*q, poly) - p.avoid.uav_radius);
                }
            }
        }
        let mut cols = track_columns(&r.uavs, 0);
        let min_separation = sep.iter().copied().fold(f64::INFINITY, f64::min);
        if r.uavs.len() > 1 {
            // Undefined (∞) for a single UAV: the column is left out.
            cols.push(("search.min_separation".into(), "separation".into(), sep));
        }
        cols.push(("search.waypoints_visited".into(), "count".into(), visited));
        cols.push(("search.targets_found".into(), "count".into(), found));
        let run = Run::from_columns(r.t.clone(), cols).into_finite()?;
        self.min_separation = min_separation;
        self.min_clearance = min_clear;
        self.run = run;
        self.result = Some(r);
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
        let region = self.search.region;
        draw_region(&region, out);
        for poly in &self.search.polygons {
            draw_polygon(poly, out);
        }
        let Some(r) = &self.result else {
            for tg in &self.search.targets {
                marker(out, *tg, Z_GLYPH, 0.9, palette::BLACK);
            }
            return;
        };
        let k = self.run.index_at(t);
        let now = self.run.t.get(k).copied().unwrap_or(0.0);
        let rs = r.sensing_radius;
        if self.view.show_circles {
            for c in r.plan.circles.iter().filter(|c| !c.dropped) {
                let color = uav_color(c.owner);
                let visited = c.visited_at.is_some_and(|v| v <= now);
                if visited {
                    // The swept area in the owner's colour (the text: "render the region with a distinct color").
                    out.surfaces.push(disc_mesh(c.centre, rs, Z_FILL - 0.02, with_alpha(color, 0.16)));
                }
                out.lines.push(Polyline {
                    points: circle_points(c.centre, rs, Z_CIRCLE),
                    color: if visited { color } else { with_alpha(color, 0.45) },
                    width: if visited { 2.0 } else { 1.0 },
                    dashed: false,
                });
            }
        }
        if self.view.show_route {
            for (u, order) in r.plan.order.iter().enumerate() {
                let color = uav_color(u);
                let mut pts = vec![DVec3::new(r.uavs[u].x[0], r.uavs[u].y[0], Z_EDGE)];
                for &ci in order {
                    let c = r.plan.circles[ci].centre;
                    pts.push(DVec3::new(c[0], c[1], Z_EDGE));
                    marker(out, c, Z_EDGE, 0.7, color);
                }
                out.lines.push(Polyline { points: pts, color, width: 2.0, dashed: true });
            }
        }
        for tg in &r.targets {
            let found = tg.found_at.is_some_and(|f| f <= now);
            marker(out, tg.p, Z_GLYPH, 1.0, if found { palette::RED } else { palette::BLACK });
        }
        draw_tracks(&self.run, r.uavs.len(), k, &self.view, out);
    }

    fn plots(&self) -> Vec<PlotSpec> {
        let q = self.q();
        vec![
            per_uav_plot("Speeds v_i (7.2.3)", "v (mi/s)", q, "v"),
            per_uav_plot("Turn rates ω_i (7.2.3)", "ω (rad/s)", q, "omega"),
            PlotSpec::time("Least separation between UAVs", "miles", &["search.min_separation"]),
            PlotSpec::time(
                "Waypoints visited and targets found",
                "count",
                &["search.waypoints_visited", "search.targets_found"],
            ),
        ]
    }

    fn quantities(&self) -> Vec<Quantity> {
        let Some(r) = &self.result else { return Vec::new() };
        let m = r.metrics;
        vec![
            Quantity::new("UAVs", r.uavs.len()),
            Quantity::new("cover circles (R_s)", format!("{} ({} mi)", r.plan.circles.len(), r.sensing_radius)),
            Quantity::new("waypoints visited", format!("{}/{}", m.waypoints_visited, m.waypoints_total)),
            Quantity::new("coverage", format!("{:.2} %", 100.0 * m.coverage_fraction)),
            Quantity::new("targets found", format!("{}/{}", m.targets_found, r.targets.len())),
            Quantity::new("least separation", format!("{:.3} mi", self.min_separation)),
            Quantity::new("least polygon clearance − r", format!("{:.3} mi", self.min_clearance)),
        ]
    }

    fn final_state(&self) -> Vec<f64> {
        let Some(r) = &self.result else { return Vec::new() };
        r.uavs.iter().filter_map(|u| Some([*u.x.last()?, *u.y.last()?, *u.theta.last()?])).flatten().collect()
    }

    fn results(&self) -> serde_json::Map<String, serde_json::Value> {
        use serde_json::json;
        let mut m = serde_json::Map::new();
        let Some(r) = &self.result else { return m };
        m.insert("uav_count".into(), json!(r.uavs.len()));
        m.insert("coverage_fraction".into(), json!(r.metrics.coverage_fraction));
        m.insert("waypoints_visited".into(), json!(r.metrics.waypoints_visited));
        m.insert("waypoints_total".into(), json!(r.metrics.waypoints_total));
        m.insert("targets_found".into(), json!(r.metrics.targets_found));
        m.insert("targets".into(), json!(r.targets));
        m.insert("uav_radius".into(), json!(self.search.avoid.uav_radius));
        m.insert("min_separation".into(), json_num(self.min_separation));
        m.insert("min_obstacle_clearance".into(), json_num(self.min_clearance));
        m.insert("sensing_radius".into(), json!(r.sensing_radius));
        m.insert("cover_circles".into(), json!(r.plan.circles.len()));
        m
    }

    fn handles(&self) -> Vec<Handle> {
        let mut h: Vec<Handle> = self
            .search
            .targets
            .iter()
            .enumerate()
            .map(|(i, p)| Handle {
                id: i,
                label: format!("drag: target {}", i + 1),
                position: DVec3::new(p[0], p[1], Z_GLYPH),
            })
            .collect();
        let base = self.search.targets.len();
        for (k, poly) in self.search.polygons.iter().enumerate() {
            let c = mean(poly);
            h.push(Handle {
                id: base + k,
                label: format!("drag: polygon {}", k + 1),
                position: DVec3::new(c[0], c[1], Z_OUTLINE),
            });
        }
        h
    }

    fn drag_handle(&mut self, id: usize, to: DVec3) -> bool {
        if !to.is_finite() {
            return false;
        }
        let nt = self.search.targets.len();
        if id < nt {
            self.search.targets[id] = [to.x, to.y];
            return true;
        }
        let Some(poly) = self.search.polygons.get_mut(id - nt) else { return false };
        let c = mean(poly);
        for p in poly.iter_mut() {
            p[0] += to.x - c[0];
            p[1] += to.y - c[1];
        }
        true
    }
}

// ---------------------------------------------------------------------------------------------
// Formation flight.

/// The scene file of formation flight (section 7.3, Figs. 7.9–7.11).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UavFormationScene {
    /// Always `"uav_formation"`.
    pub scenario: String,
    /// Optional window title.
    #[serde(default)]
    pub title: Option<String>,
    /// Step, horizon, recording stride.
    pub sim: UavSimSettings,
    /// The map drawn under the flight (Table 7.1 by default).
    #[serde(default)]
    pub region: Rect,
    /// Targets drawn on the map (markers), miles.
    #[serde(default)]
    pub targets: Vec<Vec2>,
    /// Fly only the first `uav_count` starts of every group (all when absent or 0; the
    /// switching matrices S1–S3 need 6).
    #[serde(default)]
    pub uav_count: usize,
    /// Independent formations by name (`[groups.team]`); UAVs are numbered through them in
    /// name order.
    pub groups: BTreeMap<String, FormationParams>,
    /// What the map shows.
    #[serde(default)]
    pub view: MapView,
}

impl SceneConfig for UavFormationScene {
    const KIND: &'static str = "uav_formation";
    fn into_scenario(self) -> Result<Box<dyn Scenario>, SimError> {
        self.region.validate("region")?;
        for (i, t) in self.targets.iter().enumerate() {
            if t.iter().any(|v| !v.is_finite()) {
                return Err(SimError::invalid(&format!("targets.{i}"), "a finite point", format!("{t:?}")));
            }
        }
        let s = UavFormation {
            sim: self.sim,
            region: self.region,
            targets: self.targets,
            uav_count: self.uav_count,
            groups: self.groups.into_iter().collect(),
            view: self.view,
            title: self.title,
            run: Run::default(),
            results: Vec::new(),
            min_separation_across: f64::INFINITY,
        };
        s.group_params()?;
        Ok(Box::new(s))
    }
}

/// The formation scenario: one or more independent formations on one map.
#[derive(Debug, Clone)]
pub struct UavFormation {
    /// Step, horizon, recording stride (shared by every group).
    pub sim: UavSimSettings,
    /// Map region drawn.
    pub region: Rect,
    /// Target markers.
    pub targets: Vec<Vec2>,
    /// UAVs flying per group: the first of its starts (0: all).
    pub uav_count: usize,
    /// The formations, by name.
    pub groups: Vec<(String, FormationParams)>,
    /// Map view.
    pub view: MapView,
    title: Option<String>,
    run: Run,
    results: Vec<FormationRun>,
    min_separation_across: f64,
}

/// What a formation handle moves.
#[derive(Debug, Clone, Copy, PartialEq)]
enum FormationHandle {
    Waypoint(usize, usize),
    CircleCentre(usize),
    Obstacle(usize, usize),
    MovingObstacle(usize, usize),
    Target(usize),
}

impl UavFormation {
    /// The core's runs, one per group (after `simulate`).
    pub fn formation_runs(&self) -> &[FormationRun] {
        &self.results
    }

    fn group_params(&self) -> Result<Vec<FormationParams>, SimError> {
        self.sim.check()?;
        if self.groups.is_empty() {
            return Err(SimError::invalid("groups", "at least one formation group ([groups.<name>])", "none"));
        }
        self.groups
            .iter()
            .map(|(name, g)| {
                let mut p = g.clone();
                if self.uav_count > 0 {
                    if self.uav_count > p.starts.len() {
                        return Err(SimError::invalid(
                            "uav_count",
                            &format!("at most the {} starts of group {name} (0: all)", p.starts.len()),
                            self.uav_count,
                        ));
                    }
                    p.starts.truncate(self.uav_count);
                    if p.offsets.len() > self.uav_count {
                        p.offsets.truncate(self.uav_count);
                    }
                }
                p.dt = self.sim.dt;
                p.horizon = self.sim.duration;
                p.record_every = self.sim.record_every;
                p.validate().map_err(|e| in_scene(e, &format!("groups.{name}")))?;
                Ok(p)
            })
            .collect()
    }

    fn q(&self) -> usize {
        self.results.iter().map(|r| r.uavs.len()).sum()
    }

    fn has_obstacles(&self) -> bool {
        self.groups.iter().any(|(_, g)| !g.obstacles.is_empty() || !g.moving_obstacles.is_empty())
    }

    fn handle_list(&self) -> Vec<(FormationHandle, String, DVec3)> {
        let mut h = Vec::new();
        let multi = self.groups.len() > 1;
        for (gi, (name, g)) in self.groups.iter().enumerate() {
            let of = if multi { format!(" of {name}") } else { String::new() };
            match g.trajectory {
                TrajectoryKind::Waypoints => {
                    for (w, p) in g.waypoints.iter().enumerate() {
                        h.push((
                            FormationHandle::Waypoint(gi, w),
                            format!("drag: waypoint {}{of}", w + 1),
                            DVec3::new(p[0], p[1], Z_EDGE),
                        ));
                    }
                }
                TrajectoryKind::Circle => {
                    let c = g.circle_centre;
                    h.push((
                        FormationHandle::CircleCentre(gi),
                        format!("drag: patrolled target{of}"),
                        DVec3::new(c[0], c[1], Z_GLYPH),
                    ));
                }
            }
            for (k, o) in g.obstacles.iter().enumerate() {
                h.push((
                    FormationHandle::Obstacle(gi, k),
                    format!("drag: obstacle {}{of}", k + 1),
                    DVec3::new(o[0], o[1], Z_OUTLINE),
                ));
            }
            for (k, o) in g.moving_obstacles.iter().enumerate() {
                h.push((
                    FormationHandle::MovingObstacle(gi, k),
                    format!("drag: start of moving obstacle {}{of}", k + 1),
                    DVec3::new(o.x, o.y, Z_OUTLINE),
                ));
            }
        }
        for (i, t) in self.targets.iter().enumerate() {
            h.push((FormationHandle::Target(i), format!("drag: target {}", i + 1), DVec3::new(t[0], t[1], Z_GLYPH)));
        }
        h
    }
}

impl Tunable for UavFormation {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        self.sim.visit(v);
        v.integer(
            ParamMeta::new("uav_count", "", 0.0, 1e4, "UAVs flying per group (first of its starts; 0 = all)"),
            &mut self.uav_count,
        );
        v.begin_group("groups");
        for (name, g) in &mut self.groups {
            v.begin_group(name.as_str());
            g.visit(v);
            v.end_group();
        }
        v.end_group();
        self.view.visit(v);
    }
}

impl Scenario for UavFormation {
    fn kind(&self) -> &'static str {
        UavFormationScene::KIND
    }

    fn title(&self) -> String {
        self.title.clone().unwrap_or_else(|| "UAV formation flight (section 7.3)".into())
    }

    fn params(&mut self) -> &mut dyn Tunable {
        self
    }

    fn simulate(&mut self) -> Result<(), SimError> {
        let params = self.group_params()?;
        let fly = |(p, (name, _)): (&FormationParams, &(String, FormationParams))| {
            run_formation(p).map_err(|e| in_scene(e, &format!("groups.{name}")))
        };
        // Groups fly independently: with more than one (the patrol's two), each on its own thread
        // while the machine has cores for them; the results are the same in every case.
        let threads = std::thread::available_parallelism().map_or(1, |k| k.get());
        let results: Vec<FormationRun> = if params.len() > 1 && threads > 1 {
            let outcomes: Vec<Result<FormationRun, SimError>> = std::thread::scope(|sc| {
                // The other groups on spawned threads, the first one here.
                let others: Vec<_> =
                    params.iter().zip(&self.groups).skip(1).map(|job| sc.spawn(move || fly(job))).collect();
                let first = fly((&params[0], &self.groups[0]));
                std::iter::once(first)
                    .chain(others.into_iter().map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e))))
                    .collect()
            });
            outcomes.into_iter().collect::<Result<_, _>>()?
        } else {
            params.iter().zip(&self.groups).map(fly).collect::<Result<_, _>>()?
        };
        let t = results[0].t.clone();
        if results.iter().any(|r| r.t.len() != t.len()) {
            return Err(SimError::Dimension("formation groups recorded different time grids".into()));
        }
        let n = t.len();
        let mut cols = Vec::new();
        let mut first = 0;
        for r in &results {
            cols.extend(track_columns(&r.uavs, first));
            first += r.uavs.len();
        }
        let error: Vec<f64> = (0..n).map(|k| results.iter().map(|r| r.error[k]).fold(0.0, f64::max)).collect();
        let mut sep = Vec::with_capacity(n);
        // The least squared distance between UAVs of different groups, and each UAV's group.
        let mut across2 = f64::INFINITY;
        let group_of: Vec<usize> =
            results.iter().enumerate().flat_map(|(g, r)| std::iter::repeat_n(g, r.uavs.len())).collect();
        let mut pts = Vec::with_capacity(first);
        for k in 0..n {
            pts.clear();
            for r in &results {
                pts.extend(r.uavs.iter().map(|u| [u.x[k], u.y[k]]));
            }
            sep.push(min_pair(&pts));
            if results.len() > 1 {
                // Pairs from different groups (the core measures pairs within a group every step).
                for (i, &p) in pts.iter().enumerate() {
                    for (j, &q) in pts.iter().enumerate().skip(i + 1) {
                        if group_of[i] != group_of[j] {
                            across2 = across2.min(dist2(p, q));
                        }
                    }
                }
            }
        }
        cols.push(("formation.error".into(), "error".into(), error));
        if first > 1 {
            // Undefined (∞) for a single UAV: the column is left out.
            cols.push(("formation.min_separation".into(), "separation".into(), sep));
        }
        if self.has_obstacles() {
            let clear: Vec<f64> =
                (0..n).map(|k| results.iter().map(|r| r.clearance[k]).fold(f64::INFINITY, f64::min)).collect();
            if clear.iter().all(|c| c.is_finite()) {
                cols.push(("formation.min_obstacle_clearance".into(), "clearance".into(), clear));
            }
        }
        let run = Run::from_columns(t, cols).into_finite()?;
        self.run = run;
        self.results = results;
        self.min_separation_across = across2.sqrt();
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
        draw_region(&self.region, out);
        let k = self.run.index_at(t);
        let now = self.run.t.get(k).copied().unwrap_or(0.0);
        let mut first = 0;
        for (gi, (_, g)) in self.groups.iter().enumerate() {
            let r = self.results.get(gi);
            // The virtual leader's path over the whole run, and the waypoints of (7.3.8).
            if let Some(r) = r {
                let stride = (r.leader.len() / 2000).max(1);
                let pts: Vec<DVec3> =
                    r.leader.iter().step_by(stride).map(|l| DVec3::new(l[0], l[1], Z_OUTLINE)).collect();
                if pts.len() >= 2 {
                    out.lines.push(Polyline { points: pts, color: palette::GREY, width: 1.5, dashed: true });
                }
            }
            match g.trajectory {
                TrajectoryKind::Waypoints => {
                    for w in &g.waypoints {
                        marker(out, *w, Z_EDGE, 0.5, palette::GREY);
                    }
                }
                TrajectoryKind::Circle => marker(out, g.circle_centre, Z_GLYPH, 0.8, palette::RED),
            }
            for o in &g.obstacles {
                out.surfaces.push(disc_mesh([o[0], o[1]], o[2], Z_FILL, [0.42, 0.40, 0.40, 1.0]));
                out.lines.push(Polyline {
                    points: circle_points([o[0], o[1]], o[2], Z_OUTLINE),
                    color: palette::BLACK,
                    width: 2.0,
                    dashed: false,
                });
            }
            for o in &g.moving_obstacles {
                let c = o.at(now);
                let (a, b) = (o.at(0.0), o.at(self.sim.duration));
                out.lines.push(Polyline {
                    points: vec![DVec3::new(a[0], a[1], Z_FILL), DVec3::new(b[0], b[1], Z_FILL)],
                    color: palette::GREY,
                    width: 1.0,
                    dashed: true,
                });
                out.surfaces.push(disc_mesh(c, o.radius, Z_FILL, [0.55, 0.25, 0.22, 0.85]));
                out.lines.push(Polyline {
                    points: circle_points(c, o.radius, Z_OUTLINE),
                    color: palette::BLACK,
                    width: 2.0,
                    dashed: false,
                });
            }
            let Some(r) = r else { continue };
            let kk = k.min(r.t.len().saturating_sub(1));
            if self.view.show_slots {
                if let Some(slots) = r.slots.get(kk) {
                    for (i, s) in slots.iter().enumerate() {
                        marker(out, *s, Z_EDGE, 0.12 * self.view.aircraft_span, uav_color(first + i));
                    }
                }
                if let Some(l) = r.leader.get(kk) {
                    marker(out, [l[0], l[1]], Z_EDGE, 0.2 * self.view.aircraft_span, palette::BLACK);
                    let h = self.view.aircraft_span;
                    out.lines.push(Polyline {
                        points: vec![
                            DVec3::new(l[0], l[1], Z_EDGE),
                            DVec3::new(l[0] + h * l[2].cos(), l[1] + h * l[2].sin(), Z_EDGE),
                        ],
                        color: palette::BLACK,
                        width: 2.0,
                        dashed: false,
                    });
                }
            }
            if self.view.show_sensing {
                if let Some(edges) = r.edges.get(kk) {
                    for &(j, i) in edges {
                        let (uj, ui) = (&r.uavs[j as usize], &r.uavs[i as usize]);
                        out.lines.push(Polyline {
                            points: vec![
                                DVec3::new(uj.x[kk], uj.y[kk], Z_EDGE),
                                DVec3::new(ui.x[kk], ui.y[kk], Z_EDGE),
                            ],
                            color: [0.25, 0.25, 0.30, 0.8],
                            width: 1.0,
                            dashed: false,
                        });
                    }
                }
            }
            first += r.uavs.len();
        }
        for tg in &self.targets {
            marker(out, *tg, Z_GLYPH, 0.8, palette::RED);
        }
        self.draw_snapshots(now, out);
        draw_tracks(&self.run, self.q(), k, &self.view, out);
    }

    fn plots(&self) -> Vec<PlotSpec> {
        let q = self.q();
        let mut v = vec![
            PlotSpec::time("Formation error max_i ‖ζ_i‖ (7.3.3)", "miles", &["formation.error"]),
            PlotSpec::time("Least separation between UAVs", "miles", &["formation.min_separation"]),
            per_uav_plot("Speeds v_i", "v (mi/s)", q, "v"),
            per_uav_plot("Turn rates ω_i", "ω (rad/s)", q, "omega"),
        ];
        if self.run.signal("formation.min_obstacle_clearance").is_some() {
            v.push(PlotSpec::time(
                "Least obstacle clearance ‖(x, y) − o_k‖ − R_k − r",
                "miles",
                &["formation.min_obstacle_clearance"],
            ));
        }
        v
    }

    fn quantities(&self) -> Vec<Quantity> {
        let mut q = vec![Quantity::new("UAVs", self.q())];
        let (e0, e1, emax) = self.error_stats();
        q.push(Quantity::new("formation error at t = 0", format!("{e0:.4} mi")));
        q.push(Quantity::new("formation error at the end", format!("{e1:.3e} mi")));
        q.push(Quantity::new("final / initial error", format!("{:.3e}", if e0 > 0.0 { e1 / e0 } else { 0.0 })));
        q.push(Quantity::new("largest formation error", format!("{emax:.4} mi")));
        q.push(Quantity::new(
            "least separation (2r)",
            format!("{:.4} mi ({})", self.min_separation(), 2.0 * self.uav_radius()),
        ));
        let c = self.min_clearance();
        if c.is_finite() {
            q.push(Quantity::new("least obstacle clearance − r", format!("{c:.4} mi")));
        }
        if let Some(r) = self.results.first() {
            if let Some(m) = r.matrix.get(self.run.len().saturating_sub(1)).filter(|m| **m != u8::MAX) {
                q.push(Quantity::new("sensing matrix at the end", format!("S{}", m + 1)));
            }
        }
        q
    }

    fn final_state(&self) -> Vec<f64> {
        self.results
            .iter()
            .flat_map(|r| r.uavs.iter())
            .filter_map(|u| Some([*u.x.last()?, *u.y.last()?, *u.theta.last()?]))
            .flatten()
            .collect()
    }

    fn results(&self) -> serde_json::Map<String, serde_json::Value> {
        use serde_json::json;
        let mut m = serde_json::Map::new();
        let (e0, e1, emax) = self.error_stats();
        m.insert("uav_count".into(), json!(self.q()));
        m.insert("formation_error".into(), json!({"initial": e0, "final": e1, "max": emax}));
        m.insert("uav_radius".into(), json!(self.uav_radius()));
        m.insert("min_separation".into(), json_num(self.min_separation()));
        m.insert("min_obstacle_clearance".into(), json_num(self.min_clearance()));
        let groups: serde_json::Map<String, serde_json::Value> = self
            .groups
            .iter()
            .zip(&self.results)
            .map(|((name, _), r)| {
                let g = r.metrics;
                (
                    name.clone(),
                    json!({
                        "uav_count": r.uavs.len(),
                        "formation_error": {"initial": g.formation_error.initial, "final": g.formation_error.final_, "max": g.formation_error.max},
                        "min_separation": json_num(g.min_separation),
                        "min_obstacle_clearance": json_num(g.min_obstacle_clearance),
                    }),
                )
            })
            .collect();
        m.insert("groups".into(), serde_json::Value::Object(groups));
        m
    }

    fn handles(&self) -> Vec<Handle> {
        self.handle_list()
            .into_iter()
            .enumerate()
            .map(|(id, (_, label, position))| Handle { id, label, position })
            .collect()
    }

    fn drag_handle(&mut self, id: usize, to: DVec3) -> bool {
        if !to.is_finite() {
            return false;
        }
        let Some((h, _, _)) = self.handle_list().into_iter().nth(id) else { return false };
        let p = [to.x, to.y];
        match h {
            FormationHandle::Waypoint(g, w) => {
                // Keep x strictly monotone (7.3.8): a waypoint stays between its neighbours.
                let wps = &mut self.groups[g].1.waypoints;
                let sgn = (wps[wps.len() - 1][0] - wps[0][0]).signum();
                let gap = 1e-3 * (wps[wps.len() - 1][0] - wps[0][0]).abs().max(1.0);
                let mut x = p[0];
                if w > 0 {
                    x = if sgn > 0.0 { x.max(wps[w - 1][0] + gap) } else { x.min(wps[w - 1][0] - gap) };
                }
                if w + 1 < wps.len() {
                    x = if sgn > 0.0 { x.min(wps[w + 1][0] - gap) } else { x.max(wps[w + 1][0] + gap) };
                }
                wps[w] = [x, p[1]];
            }
            FormationHandle::CircleCentre(g) => self.groups[g].1.circle_centre = p,
            FormationHandle::Obstacle(g, k) => {
                let o = &mut self.groups[g].1.obstacles[k];
                o[0] = p[0];
                o[1] = p[1];
            }
            FormationHandle::MovingObstacle(g, k) => {
                let o = &mut self.groups[g].1.moving_obstacles[k];
                o.x = p[0];
                o.y = p[1];
            }
            FormationHandle::Target(i) => self.targets[i] = p,
        }
        true
    }
}

impl UavFormation {
    /// `view.snapshots` earlier formations, at s/(n + 1) of the time shown (s = 1..n).
    fn draw_snapshots(&self, now: f64, out: &mut DrawList) {
        let n = self.view.snapshots;
        for s in 1..=n {
            let ks = self.run.index_at(now * s as f64 / (n + 1) as f64);
            let mut first = 0;
            for r in &self.results {
                let pts: Vec<Vec2> = r.uavs.iter().filter_map(|u| Some([*u.x.get(ks)?, *u.y.get(ks)?])).collect();
                let mut hull: Vec<DVec3> = convex_hull(&pts).iter().map(|p| DVec3::new(p[0], p[1], Z_EDGE)).collect();
                if hull.len() >= 2 {
                    hull.push(hull[0]);
                    out.lines.push(Polyline { points: hull, color: [0.2, 0.2, 0.25, 0.9], width: 1.5, dashed: false });
                }
                for (i, u) in r.uavs.iter().enumerate() {
                    if let (Some(x), Some(y), Some(th)) = (u.x.get(ks), u.y.get(ks), u.theta.get(ks)) {
                        let c = uav_color(first + i);
                        out.glyphs.push(Glyph {
                            kind: GlyphKind::Aircraft { span: self.view.aircraft_span },
                            p_in_world: DVec3::new(*x, *y, Z_GLYPH - 0.05),
                            world_from_body: yaw(*th),
                            color: [0.55 + 0.45 * c[0], 0.55 + 0.45 * c[1], 0.55 + 0.45 * c[2], 1.0],
                        });
                    }
                }
                first += r.uavs.len();
            }
        }
    }

    fn error_stats(&self) -> (f64, f64, f64) {
        let f = |g: fn(&FormationRun) -> f64| self.results.iter().map(g).fold(0.0, f64::max);
        (
            f(|r| r.metrics.formation_error.initial),
            f(|r| r.metrics.formation_error.final_),
            f(|r| r.metrics.formation_error.max),
        )
    }

    fn uav_radius(&self) -> f64 {
        self.groups.iter().map(|(_, g)| g.uav_radius).fold(0.0, f64::max)
    }

    fn min_separation(&self) -> f64 {
        self.results.iter().map(|r| r.metrics.min_separation).fold(self.min_separation_across, f64::min)
    }

    fn min_clearance(&self) -> f64 {
        self.results.iter().map(|r| r.metrics.min_obstacle_clearance).fold(f64::INFINITY, f64::min)
    }
}

/// True when no sample of `run`'s UAV tracks lies inside a polygon (an independent check for
/// tests and the search's results).
pub fn tracks_avoid_polygons(run: &Run, q: usize, polygons: &[Vec<Vec2>]) -> bool {
    (1..=q).all(|i| {
        let (Some(xs), Some(ys)) = (run.signal(&format!("uav{i}.x")), run.signal(&format!("uav{i}.y"))) else {
            return false;
        };
        xs.values.iter().zip(&ys.values).all(|(x, y)| polygons.iter().all(|p| !point_in_polygon([*x, *y], p)))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn core_errors_get_scene_paths() {
        let e = in_scene(SimError::invalid("alpha", "x", 1), "groups.team");
        assert!(matches!(e, SimError::InvalidParameter { ref name, .. } if name == "groups.team.alpha"));
        let e = in_scene(SimError::invalid("horizon", "x", 1), "search");
        assert!(matches!(e, SimError::InvalidParameter { ref name, .. } if name == "sim.duration"));
    }
}
