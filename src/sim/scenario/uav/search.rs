//! The search mission of section 7.4 (`uav_search`, Figs. 7.7–7.8): cover, assign, order and
//! fly ([`crate::sim::uav::mission`]), drawn on the map with the cover circles, the planned
//! routes and the targets; targets and polygons are drag handles.

use super::map::{
    circle_points, disc_mesh, draw_polygon, draw_region, draw_tracks, marker, uav_color, with_alpha, MapView, Z_CIRCLE,
    Z_EDGE, Z_FILL, Z_GLYPH, Z_OUTLINE,
};
use super::outputs::{min_pair, per_uav_plot};
use super::results::{PlanFeasibility, UavSearchResults};
use super::settings::{in_scene, UavSimSettings};
use crate::sim::draw::{palette, DrawList, Polyline};
use crate::sim::params::{ParamMeta, ParamVisitor, Tunable};
use crate::sim::run::{Run, Signal};
use crate::sim::scenario::{Handle, PlotSpec, Quantity, Scenario};
use crate::sim::uav::mission::track_signals;
use crate::sim::uav::mission::{run_search, SearchParams, SearchRun};
use crate::sim::uav::polygon::{point_in_polygon, PolygonClearance};
use crate::sim::uav::Vec2;
use crate::sim::SimError;
use glam::DVec3;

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
    /// The family name scene files give in `scenario`.
    pub const KIND: &'static str = "uav_search";

    /// The scenario from its parameters, not yet simulated (nor validated: see
    /// [`Scenario::simulate`]): `uav_count` of the starts fly (all when `None`).
    pub fn new(
        sim: UavSimSettings,
        uav_count: Option<usize>,
        search: SearchParams,
        view: MapView,
        title: Option<String>,
    ) -> Self {
        let uav_count = uav_count.unwrap_or(search.starts.len());
        UavSearch {
            sim,
            uav_count,
            search,
            view,
            title,
            run: Run::default(),
            result: None,
            min_separation: f64::INFINITY,
            min_clearance: f64::INFINITY,
        }
    }

    /// The core's run (after `simulate`).
    pub fn search_run(&self) -> Option<&SearchRun> {
        self.result.as_ref()
    }

    /// The search as the core flies it: the `[sim]` step and horizon, `uav_count` applied.
    fn params_for_run(&self) -> SearchParams {
        let mut p = self.search.clone();
        p.starts.truncate(self.uav_count);
        p.dt = self.sim.dt;
        p.horizon = self.sim.duration;
        p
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

impl UavSearch {
    /// The run's results (after `simulate`; empty before).
    pub fn typed_results(&self) -> UavSearchResults {
        let Some(r) = &self.result else { return UavSearchResults::default() };
        UavSearchResults {
            uav_count: r.uavs.len(),
            coverage_fraction: r.metrics.coverage_fraction,
            waypoints_visited: r.metrics.waypoints_visited,
            waypoints_total: r.metrics.waypoints_total,
            targets_found: r.metrics.targets_found,
            targets: r.targets.clone(),
            uav_radius: self.search.avoid.uav_radius,
            min_separation: self.min_separation,
            min_obstacle_clearance: self.min_clearance,
            sensing_radius: r.sensing_radius,
            cover_circles: r.plan.circles.len(),
            feasible: (!r.plan_checks.is_empty()).then(|| {
                let margin = r.plan_checks.iter().map(|c| c.feasibility.margin).fold(f64::INFINITY, f64::min);
                let infeasible = r.plan_checks.iter().filter(|c| !c.feasibility.feasible()).count();
                let stretched = r.plan_checks.iter().filter(|c| c.feasibility.stretch > 1.0).count();
                PlanFeasibility { feasible: infeasible == 0, margin, plans: r.plan_checks.len(), infeasible, stretched }
            }),
        }
    }
}

impl Scenario for UavSearch {
    fn kind(&self) -> &'static str {
        Self::KIND
    }

    fn title(&self) -> String {
        self.title.clone().unwrap_or_else(|| "UAV coverage search (section 7.4)".into())
    }

    fn params(&mut self) -> &mut dyn Tunable {
        self
    }

    fn validate(&self) -> Result<(), SimError> {
        self.sim.check()?;
        let n = self.search.starts.len();
        if self.uav_count == 0 || self.uav_count > n {
            return Err(SimError::invalid("uav_count", &format!("1 to the number of starts ({n})"), self.uav_count));
        }
        self.params_for_run().validate().map_err(|e| in_scene(e, "search"))
    }

    fn simulate_validated(&mut self) -> Result<(), SimError> {
        let p = self.params_for_run();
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
        // A polygon that cannot lower the least clearance so far is skipped (the same least).
        let mut clearance = PolygonClearance::new(&r.polygons, p.avoid.uav_radius);
        for k in 0..n {
            pts.clear();
            pts.extend(r.uavs.iter().map(|u| [u.x[k], u.y[k]]));
            sep.push(min_pair(&pts));
            let t = r.t[k];
            visited.push(visit_times.partition_point(|v| *v <= t) as f64);
            found.push(found_times.partition_point(|v| *v <= t) as f64);
            for q in &pts {
                clearance.observe(*q);
            }
        }
        let mut cols = track_signals(&r.uavs, 0);
        let min_separation = sep.iter().copied().fold(f64::INFINITY, f64::min);
        if r.uavs.len() > 1 {
            // Undefined (∞) for a single UAV: the column is left out.
            cols.push(Signal::new("search.min_separation", "separation", sep));
        }
        cols.push(Signal::new("search.waypoints_visited", "count", visited));
        cols.push(Signal::new("search.targets_found", "count", found));
        let run = Run::from_signals(r.t.clone(), cols).into_finite()?;
        self.min_separation = min_separation;
        self.min_clearance = clearance.least();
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

    fn verify(&self) -> Option<Result<crate::sim::scenario::Verification, SimError>> {
        let r = self.result.as_ref()?;
        Some(Ok(super::verify::search_check(&r.uavs, &r.polygons, self.search.avoid.uav_radius)))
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
        // Issue 18: where a plan needs more than the UAV's limits allow, a red mark and by how much;
        // where a leg was slowed down to fit them, by what factor. The marks at every such plan
        // so far; one label per UAV, at its latest such plan (so that six UAVs' labels do not
        // bury the map).
        let mut latest: Vec<Option<&crate::sim::uav::mission::PlanCheck>> = vec![None; r.uavs.len()];
        for c in r.plan_checks.iter().filter(|c| c.t <= now) {
            let f = &c.feasibility;
            if !f.feasible() {
                marker(out, c.at, Z_GLYPH, 0.6, palette::RED);
            } else if f.stretch == 1.0 {
                continue;
            }
            if let Some(l) = latest.get_mut(c.uav) {
                *l = Some(c);
            }
        }
        for c in latest.into_iter().flatten() {
            let f = &c.feasibility;
            let (text, color) = if f.feasible() {
                (format!("UAV {}: leg time ×{:.2} to fit the limits", c.uav + 1, f.stretch), palette::ORANGE)
            } else {
                let (what, unit) = if f.input == "omega" { ("|ω|", "rad/s") } else { ("v", "mi/s") };
                let text = format!(
                    "UAV {}: no plan within the limits ({what} {:.4} of {:.4} {unit})",
                    c.uav + 1,
                    f.needed,
                    f.limit
                );
                (text, palette::RED)
            };
            out.labels.push(crate::sim::draw::Label { p_in_world: DVec3::new(c.at[0], c.at[1], Z_GLYPH), text, color });
        }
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

    fn results(&self) -> crate::sim::scenario::Results {
        crate::sim::scenario::Results::UavSearch(self.typed_results())
    }

    fn explanation(&self) -> Option<crate::sim::scenario::Explanation> {
        Some(crate::sim::scenario::explain::fleet::search(self))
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

    fn scene_values(&self) -> Vec<(String, String)> {
        use crate::sim::params::toml_rows;
        let polygons: Vec<String> = self.search.polygons.iter().map(|p| toml_rows(p)).collect();
        vec![
            ("search.targets".into(), toml_rows(&self.search.targets)),
            ("search.polygons".into(), format!("[{}]", polygons.join(", "))),
        ]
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

/// The vertex mean of a polygon (its drag handle).
fn mean(poly: &[Vec2]) -> Vec2 {
    let n = poly.len().max(1) as f64;
    let s = poly.iter().fold([0.0, 0.0], |a, p| [a[0] + p[0], a[1] + p[1]]);
    [s[0] / n, s[1] / n]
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
