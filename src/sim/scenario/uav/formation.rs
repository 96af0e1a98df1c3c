//! Cooperative formation flight of section 7.3 (`uav_formation`, Figs. 7.9–7.11): one or more
//! independent groups ([`crate::sim::uav::formation`]) on one map, flown on threads of their own
//! when there are several; the virtual leader, the slots, the sensing graph and earlier
//! formations' outlines are drawn; waypoints, circle centres, obstacles and targets are handles.

use super::results::{AvoidanceFailure, FormationErrorResults, GroupResults, UavFormationResults};
use std::collections::BTreeMap;

use super::map::{
    circle_points, disc_mesh, draw_region, draw_tracks, marker, uav_color, MapView, Z_EDGE, Z_FILL, Z_GLYPH, Z_OUTLINE,
};
use super::outputs::{min_pair, per_uav_plot};
use super::settings::{in_scene, UavSimSettings};
use crate::sim::draw::{palette, yaw, DrawList, Glyph, GlyphKind, Polyline};
use crate::sim::params::{ParamMeta, ParamVisitor, Tunable};
use crate::sim::run::{Run, Signal};
use crate::sim::scenario::{Handle, PlotSpec, Quantity, Scenario};
use crate::sim::uav::coverage::Rect;
use crate::sim::uav::formation::params::{FormationParams, TrajectoryKind};
use crate::sim::uav::formation::run::{run_groups, FormationRun};
use crate::sim::uav::mission::track_signals;
use crate::sim::uav::polygon::convex_hull;
use crate::sim::uav::{check_map_point, dist2, Vec2};
use crate::sim::SimError;
use glam::DVec3;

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

/// Most formation groups a scene may fly (each on a thread of its own).
pub const MAX_GROUPS: usize = 64;

impl UavFormation {
    /// The family name scene files give in `scenario`.
    pub const KIND: &'static str = "uav_formation";

    /// The scenario from its parameters, not yet simulated (nor validated: see
    /// [`Scenario::simulate`]): the groups fly in name order.
    pub fn new(
        sim: UavSimSettings,
        region: Rect,
        targets: Vec<Vec2>,
        uav_count: usize,
        groups: BTreeMap<String, FormationParams>,
        view: MapView,
        title: Option<String>,
    ) -> Self {
        UavFormation {
            sim,
            region,
            targets,
            uav_count,
            groups: groups.into_iter().collect(),
            view,
            title,
            run: Run::default(),
            results: Vec::new(),
            min_separation_across: f64::INFINITY,
        }
    }

    /// The core's runs, one per group (after `simulate`).
    pub fn formation_runs(&self) -> &[FormationRun] {
        &self.results
    }

    /// Each group's parameters as the core flies them: the `[sim]` step, horizon and recording,
    /// `uav_count` applied, and an equal share of the run's substep budget.
    fn group_params(&self) -> Result<Vec<FormationParams>, SimError> {
        let share = crate::sim::budget::MAX_STEPS / self.groups.len().max(1) as u64;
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
                p.step_budget = share;
                Ok(p)
            })
            .collect()
    }

    fn q(&self) -> usize {
        self.results.iter().map(|r| r.uavs.len()).sum()
    }

    /// How many UAVs fly: those of the last run, or before any run those the groups (and
    /// `uav_count`) give.
    pub(crate) fn team_size(&self) -> usize {
        match self.q() {
            0 => self.group_params().map_or(0, |g| g.iter().map(|p| p.starts.len()).sum()),
            q => q,
        }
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

impl UavFormation {
    /// The run's results (after `simulate`).
    pub fn typed_results(&self) -> UavFormationResults {
        let (initial, final_, max) = self.error_stats();
        let groups = self
            .groups
            .iter()
            .zip(&self.results)
            .map(|((name, p), r)| {
                let g = r.metrics;
                let e = g.formation_error;
                let group = GroupResults {
                    uav_count: r.uavs.len(),
                    formation_error: FormationErrorResults { initial: e.initial, final_: e.final_, max: e.max },
                    min_separation: g.min_separation,
                    min_obstacle_clearance: g.min_obstacle_clearance,
                    links_dropped: r.links_dropped,
                    limit_violations: r.limit_violations,
                    noise_seed: p.noise.map(|n| n.seed),
                };
                (name.clone(), group)
            })
            .collect();
        UavFormationResults {
            uav_count: self.q(),
            formation_error: FormationErrorResults { initial, final_, max },
            uav_radius: self.uav_radius(),
            min_separation: self.min_separation(),
            min_obstacle_clearance: self.min_clearance(),
            groups,
            links_dropped: self.results.iter().filter_map(|r| r.links_dropped).reduce(|a, b| a + b),
            limit_violations: self.results.iter().filter_map(|r| r.limit_violations).reduce(|a, b| a + b),
            noise_seed: self.groups.iter().find_map(|(_, p)| p.noise.map(|n| n.seed)),
            avoidance_failure: self.avoidance_failure(),
        }
    }

    /// The earliest breach over the groups, with the steps that breached in all of them.
    fn avoidance_failure(&self) -> Option<AvoidanceFailure> {
        let steps = self.results.iter().map(|r| r.breach_steps).sum();
        let (name, b) = self
            .groups
            .iter()
            .zip(&self.results)
            .filter_map(|((name, _), r)| Some((name, r.first_breach?)))
            .min_by(|a, b| a.1.t.total_cmp(&b.1.t))?;
        Some(AvoidanceFailure {
            group: name.clone(),
            t: b.t,
            kind: b.kind,
            uavs: b.uavs,
            obstacle: b.obstacle,
            at: b.at,
            depth: b.depth,
            steps,
        })
    }
}

impl Scenario for UavFormation {
    fn kind(&self) -> &'static str {
        Self::KIND
    }

    fn title(&self) -> String {
        self.title.clone().unwrap_or_else(|| "UAV formation flight (section 7.3)".into())
    }

    fn params(&mut self) -> &mut dyn Tunable {
        self
    }

    fn validate(&self) -> Result<(), SimError> {
        let steps = self.sim.check()?;
        self.region.validate("region")?;
        for (i, t) in self.targets.iter().enumerate() {
            check_map_point(&format!("targets.{i}"), *t)?;
        }
        if self.groups.is_empty() {
            return Err(SimError::invalid("groups", "at least one formation group ([groups.<name>])", "none"));
        }
        if self.groups.len() > MAX_GROUPS {
            return Err(SimError::invalid(
                "groups",
                &format!("at most {MAX_GROUPS} formation groups (each flies on a thread of its own)"),
                self.groups.len(),
            ));
        }
        let params = self.group_params()?;
        let mut columns = 1;
        for ((name, _), p) in self.groups.iter().zip(&params) {
            p.validate().map_err(|e| in_scene(e, &format!("groups.{name}")))?;
            // Per UAV its pose, controls and slot; per group the leader, error, separation,
            // clearance and sensing matrix.
            columns += 7 * p.starts.len() + 6;
        }
        let samples = steps as f64 / self.sim.record_every as f64 + 1.0;
        crate::sim::budget::check_recording("sim.record_every", samples, columns, self.sim.record_every as f64)
    }

    fn simulate_validated(&mut self) -> Result<(), SimError> {
        let params = self.group_params()?;
        // Groups fly independently, on threads of their own (the same results as one by one).
        let results: Vec<FormationRun> = run_groups(&params)
            .into_iter()
            .zip(&self.groups)
            .map(|(r, (name, _))| r.map_err(|e| in_scene(e, &format!("groups.{name}"))))
            .collect::<Result<_, _>>()?;
        let t = results[0].t.clone();
        if results.iter().any(|r| r.t.len() != t.len()) {
            return Err(SimError::Dimension("formation groups recorded different time grids".into()));
        }
        let n = t.len();
        let mut cols = Vec::new();
        let mut first = 0;
        for r in &results {
            cols.extend(track_signals(&r.uavs, first));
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
        cols.push(Signal::new("formation.error", "error", error));
        if first > 1 {
            // Undefined (∞) for a single UAV: the column is left out.
            cols.push(Signal::new("formation.min_separation", "separation", sep));
        }
        if self.has_obstacles() {
            let clear: Vec<f64> =
                (0..n).map(|k| results.iter().map(|r| r.clearance[k]).fold(f64::INFINITY, f64::min)).collect();
            if clear.iter().all(|c| c.is_finite()) {
                cols.push(Signal::new("formation.min_obstacle_clearance", "clearance", clear));
            }
        }
        let run = Run::from_signals(t, cols).into_finite()?;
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
                // Lossy links (issue 18): the links lost this period dashed, in red; from the
                // leader's marker when the leader's link is lost.
                if let Some(lost) = r.dropped.get(kk) {
                    for &(j, i) in lost {
                        let ui = &r.uavs[i as usize];
                        let from = match r.uavs.get(j as usize) {
                            Some(uj) => [uj.x[kk], uj.y[kk]],
                            None => r.leader.get(kk).map_or([ui.x[kk], ui.y[kk]], |l| [l[0], l[1]]),
                        };
                        out.lines.push(Polyline {
                            points: vec![DVec3::new(from[0], from[1], Z_EDGE), DVec3::new(ui.x[kk], ui.y[kk], Z_EDGE)],
                            color: [0.85, 0.2, 0.15, 0.8],
                            width: 1.0,
                            dashed: true,
                        });
                    }
                }
            }
            first += r.uavs.len();
        }
        for (_, g) in &self.groups {
            if let Some(w) = &g.wind {
                draw_wind(&self.region, w, out);
            }
        }
        draw_imperfections(&self.region, &self.groups, out);
        if let Some(f) = self.avoidance_failure() {
            draw_breach(&f, now, self.view.aircraft_span, out);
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
        if let Some(f) = self.avoidance_failure() {
            q.push(Quantity::new("avoidance fails", breach_words(&f)));
        }
        if let Some(r) = self.results.first() {
            if let Some(Some(m)) = r.matrix.get(self.run.len().saturating_sub(1)) {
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

    fn verify(&self) -> Option<Result<crate::sim::scenario::Verification, SimError>> {
        Some(Ok(super::verify::formation_check(&self.groups, &self.results)))
    }

    fn results(&self) -> crate::sim::scenario::Results {
        crate::sim::scenario::Results::UavFormation(self.typed_results())
    }

    fn explanation(&self) -> Option<crate::sim::scenario::Explanation> {
        Some(crate::sim::scenario::explain::fleet::formation(self))
    }

    fn handles(&self) -> Vec<Handle> {
        self.handle_list()
            .into_iter()
            .enumerate()
            .map(|(id, (_, label, position))| Handle { id, label, position })
            .collect()
    }

    fn scene_values(&self) -> Vec<(String, String)> {
        use crate::sim::params::{toml_float, toml_floats, toml_rows};
        let mut v = vec![("targets".to_string(), toml_rows(&self.targets))];
        for (name, g) in &self.groups {
            let at = |field: &str| format!("groups.{name}.{field}");
            v.push((at("circle_centre"), toml_floats(&g.circle_centre)));
            v.push((at("waypoints"), toml_rows(&g.waypoints)));
            v.push((at("obstacles"), toml_rows(&g.obstacles)));
            // The panel edits K_c of (7.3.6) by its rows' first entries (`kc.0.0`, `kc.1.0`); the
            // second entries follow.
            v.push((at("kc"), toml_rows(&g.kc)));
            // The panel shows s_i0 as one switch per UAV; the scene lists the UAVs.
            let sensed: Vec<String> = g.leader_sensed_by.iter().map(|i| i.to_string()).collect();
            v.push((at("leader_sensed_by"), format!("[{}]", sensed.join(", "))));
            for (k, o) in g.moving_obstacles.iter().enumerate() {
                v.push((at(&format!("moving_obstacles.{k}.x")), toml_float(o.x)));
                v.push((at(&format!("moving_obstacles.{k}.y")), toml_float(o.y)));
            }
        }
        v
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

/// The UAV imperfections that are on (issue 18: sensing noise, loop gains, lags), one label each
/// in the region's top-left corner, so that a view never shows them without saying so.
/// "at t = 312.5 s: UAVs 3 and 5 overlap by 0.041 mi (12 steps)", UAVs numbered from 1.
fn breach_words(f: &AvoidanceFailure) -> String {
    let what = match f.obstacle {
        None => format!("UAVs {} and {} overlap", f.uavs[0] + 1, f.uavs[1] + 1),
        Some(k) => format!("UAV {} reaches into obstacle {}", f.uavs[0] + 1, k + 1),
    };
    format!("at t = {:.1} s: {what} by {:.3} mi ({} steps)", f.t, f.depth, f.steps)
}

/// The first avoidance failure, where it happened: a red ring and a label, from its time on (a
/// faint ring before, so a student knows where to look).
fn draw_breach(f: &AvoidanceFailure, now: f64, span: f64, out: &mut DrawList) {
    let seen = now >= f.t;
    let color = if seen { [0.9, 0.1, 0.1, 1.0] } else { [0.9, 0.1, 0.1, 0.35] };
    out.lines.push(Polyline { points: circle_points(f.at, 1.2 * span, Z_GLYPH), color, width: 3.0, dashed: !seen });
    if seen {
        out.labels.push(crate::sim::draw::Label {
            p_in_world: DVec3::new(f.at[0], f.at[1] + 1.6 * span, Z_GLYPH),
            text: match f.obstacle {
                None => format!("avoidance fails: UAVs {} and {} at t = {:.1} s", f.uavs[0] + 1, f.uavs[1] + 1, f.t),
                Some(k) => {
                    format!("avoidance fails: UAV {} into obstacle {} at t = {:.1} s", f.uavs[0] + 1, k + 1, f.t)
                }
            },
            color: [0.75, 0.05, 0.05, 1.0],
        });
    }
}

fn draw_imperfections(region: &Rect, groups: &[(String, FormationParams)], out: &mut DrawList) {
    let Some((name, g)) = groups.iter().find(|(_, g)| !g.imperfections().is_ideal()) else { return };
    let dy = 0.04 * (region.y1 - region.y0);
    for (k, line) in g.imperfections().lines().into_iter().enumerate() {
        let text = if groups.len() > 1 { format!("{name}: {line}") } else { line };
        out.labels.push(crate::sim::draw::Label {
            p_in_world: DVec3::new(
                region.x0 + 0.02 * (region.x1 - region.x0),
                region.y1 - dy * (k as f64 + 1.0),
                Z_GLYPH,
            ),
            text,
            color: [0.95, 0.55, 0.2, 1.0],
        });
    }
}

/// The wind (issue 18) as arrows on a 6 × 4 grid over the region, the strongest 6 % of its width
/// long, each with a two-stroke head.
fn draw_wind(region: &Rect, w: &crate::sim::robust::field::FlowField, out: &mut DrawList) {
    let (nx, ny) = (6, 4);
    let at = |i: usize, j: usize| {
        [
            region.x0 + (region.x1 - region.x0) * (i as f64 + 0.5) / nx as f64,
            region.y0 + (region.y1 - region.y0) * (j as f64 + 0.5) / ny as f64,
        ]
    };
    let speed = |p: [f64; 2]| {
        let v = w.velocity([p[0], p[1], 0.0]);
        [v[0], v[1]]
    };
    let mut largest = 0.0f64;
    for i in 0..nx {
        for j in 0..ny {
            let v = speed(at(i, j));
            largest = largest.max(v[0].hypot(v[1]));
        }
    }
    if !(largest > 0.0 && largest.is_finite()) {
        return;
    }
    let scale = 0.06 * (region.x1 - region.x0).abs() / largest;
    let color = [0.30, 0.65, 0.95, 0.9];
    for i in 0..nx {
        for j in 0..ny {
            let p = at(i, j);
            let v = speed(p);
            let d = DVec3::new(v[0] * scale, v[1] * scale, 0.0);
            let a = DVec3::new(p[0], p[1], Z_EDGE);
            let b = a + d;
            let side = DVec3::new(-d.y, d.x, 0.0) * 0.25;
            out.lines.push(Polyline { points: vec![a, b], color, width: 1.5, dashed: false });
            out.lines.push(Polyline {
                points: vec![b - 0.3 * d + side, b, b - 0.3 * d - side],
                color,
                width: 1.5,
                dashed: false,
            });
        }
    }
}
