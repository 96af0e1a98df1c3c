//! The search part of section 7.4: cover, assign, order, fly (section 7.2 planner), sense.
//!
//! Readings (the text gives no numbers for these):
//! - the sensing radius R_s and cruise speed are parameters (defaults 10 miles, 0.05 mi/s);
//! - a cover centre inside a polygon of Table 7.3 (or closer to it than the clearance the planner
//!   needs) is moved to the nearest point at that clearance ([`WaypointRule::Move`], default) or
//!   dropped ([`WaypointRule::Drop`]);
//! - the heading at a waypoint bisects the incoming and outgoing chords, clamped to within
//!   `max_relative_heading` of the incoming chord; a leg whose start heading is further than that
//!   from its chord begins with turn legs to via points `turn_step` ahead (each turns by at most
//!   2·max_relative_heading), so ẋ of (7.2.2) never changes sign;
//! - a leg's time is `⌈L / (v_c dt)⌉ dt` for a chord of L miles; a UAV that has visited all its
//!   waypoints holds its last pose with v = ω = 0 to the end of the horizon;
//! - the polygons enter (7.2.7) as discs along their edges ([`super::coverage::polygon_discs`]).

use super::coverage::{
    hex_cover, order_waypoints, polygon_discs, table_7_2_starts, table_7_3_polygons, voronoi_assign, Rect,
};
use super::coverage_grid::CoverageGrid;
use super::planner::avoid::{AvoidParams, MovingDisc};
use super::planner::feasibility::UavFeasibility;
use super::planner::leg::fly_leg;
use super::planner::path::UavState;
use super::polygon::{point_in_polygon, push_out, signed_distance};
use super::{check_map_point, dist, wrap_angle, Vec2};
use crate::sim::params::{check_ranges, choose, ParamMeta, ParamVisitor, Tunable};
use crate::sim::run::Signal;
use crate::sim::SimError;

/// What happens to a cover centre inside (or too close to) a polygon.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WaypointRule {
    /// Move it to the nearest point at the planner's clearance outside the polygon.
    #[default]
    Move,
    /// Drop it.
    Drop,
}

/// Parameters of the search mission (section 7.4).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SearchParams {
    /// The region of Table 7.1.
    pub region: Rect,
    /// UAV starts `(x, y, θ)` (Table 7.2).
    pub starts: Vec<[f64; 3]>,
    /// Static polygons (Table 7.3), vertices in order.
    pub polygons: Vec<Vec<Vec2>>,
    /// Targets placed in the scene, miles.
    pub targets: Vec<Vec2>,
    /// Sensing radius R_s (= cover circle radius), miles.
    pub sensing_radius: f64,
    /// Cruise speed v_c at every waypoint, mi/s.
    pub cruise_speed: f64,
    /// Integration step, s. Not a scene key: scenes set it through `[sim] dt`.
    #[serde(skip)]
    pub dt: f64,
    /// Simulated time, s. Not a scene key: scenes set it through `[sim] duration`.
    #[serde(skip)]
    pub horizon: f64,
    /// Lattice offsets tried per axis by the hexagonal cover.
    pub cover_offsets: usize,
    /// Relative distance tolerance for "nearest" ties in the waypoint order.
    pub tie_tolerance: f64,
    /// Largest heading relative to a leg's chord, rad.
    pub max_relative_heading: f64,
    /// Distance to a turn via point, miles.
    pub turn_step: f64,
    /// Radius of the discs that stand for polygon edges in (7.2.7), miles.
    pub edge_disc_radius: f64,
    /// Cell of the grid on which coverage is measured, miles.
    pub coverage_cell: f64,
    /// Cover centres inside polygons: moved or dropped.
    pub waypoint_rule: WaypointRule,
    /// The planner of section 7.2.
    pub avoid: AvoidParams,
}

impl Default for SearchParams {
    fn default() -> Self {
        SearchParams {
            region: Rect::default(),
            starts: table_7_2_starts(),
            polygons: table_7_3_polygons(),
            targets: vec![[50.0, 40.0], [85.0, 15.0], [15.0, 62.0], [26.0, 20.0]],
            sensing_radius: 10.0,
            cruise_speed: 0.05,
            dt: 1.0,
            horizon: 3000.0,
            cover_offsets: 8,
            tie_tolerance: 0.05,
            max_relative_heading: std::f64::consts::FRAC_PI_3,
            turn_step: 3.0,
            edge_disc_radius: 0.5,
            coverage_cell: 0.25,
            waypoint_rule: WaypointRule::Move,
            avoid: AvoidParams::default(),
        }
    }
}

impl Tunable for SearchParams {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        v.real(
            ParamMeta::positive("sensing_radius", "mi", 0.0, 1000.0, "sensing radius R_s = cover circle radius"),
            &mut self.sensing_radius,
        );
        v.real(
            ParamMeta::positive("cruise_speed", "mi/s", 0.0, 10.0, "speed v_c at the waypoints"),
            &mut self.cruise_speed,
        );
        v.integer(
            ParamMeta::new("cover_offsets", "", 1.0, 64.0, "lattice offsets tried per axis"),
            &mut self.cover_offsets,
        );
        v.real(
            ParamMeta::new("tie_tolerance", "", 0.0, 1.0, "relative tolerance of 'nearest' ties"),
            &mut self.tie_tolerance,
        );
        v.real(
            ParamMeta::positive("max_relative_heading", "rad", 0.0, 1.4, "largest heading relative to a leg's chord"),
            &mut self.max_relative_heading,
        );
        v.real(ParamMeta::positive("turn_step", "mi", 0.0, 100.0, "distance to a turn via point"), &mut self.turn_step);
        v.real(
            ParamMeta::positive("edge_disc_radius", "mi", 0.0, 10.0, "discs standing for polygon edges in (7.2.7)"),
            &mut self.edge_disc_radius,
        );
        v.real(
            ParamMeta::positive("coverage_cell", "mi", 0.0, 10.0, "coverage measurement grid"),
            &mut self.coverage_cell,
        );
        choose(
            v,
            ParamMeta::new("waypoint_rule", "", 0.0, 0.0, "cover centres inside polygons"),
            &[("move", WaypointRule::Move), ("drop", WaypointRule::Drop)],
            &mut self.waypoint_rule,
        );
        v.begin_group("avoid");
        self.avoid.visit(v);
        v.end_group();
    }
}

fn first_violation(p: &mut dyn Tunable) -> Result<(), SimError> {
    match check_ranges(p).into_iter().next() {
        Some((name, expected, got)) => Err(SimError::invalid(&name, &expected, got)),
        None => Ok(()),
    }
}

impl SearchParams {
    /// Checks ranges, lists and the step relations.
    pub fn validate(&self) -> Result<(), SimError> {
        first_violation(&mut self.clone())?;
        // dt and horizon are not visited (scenes set them through `[sim]`): checked here.
        if !(self.dt.is_finite() && self.dt > 0.0 && self.dt <= 100.0) {
            return Err(SimError::invalid("dt", "a step in (0, 100] s", self.dt));
        }
        if !(self.horizon.is_finite() && self.horizon >= self.dt && self.horizon <= 1e6) {
            return Err(SimError::invalid("horizon", "a horizon in [dt, 1e6] s", self.horizon));
        }
        self.region.validate("region")?;
        if self.starts.is_empty() {
            return Err(SimError::invalid("starts", "at least one UAV start", "none"));
        }
        let r = &self.region;
        check_map_point("region", [r.x0, r.y0])?;
        check_map_point("region", [r.x1, r.y1])?;
        for (i, p) in self.polygons.iter().enumerate() {
            if p.len() < 3 || p.iter().flatten().any(|v| !v.is_finite()) {
                return Err(SimError::invalid(
                    &format!("polygons.{i}"),
                    "at least 3 finite vertices",
                    format!("{p:?}"),
                ));
            }
            for (k, v) in p.iter().enumerate() {
                check_map_point(&format!("polygons.{i}.{k}"), *v)?;
            }
        }
        for (i, s) in self.starts.iter().enumerate() {
            if s.iter().any(|v| !v.is_finite()) {
                return Err(SimError::invalid(&format!("starts.{i}"), "finite (x, y, θ)", format!("{s:?}")));
            }
            check_map_point(&format!("starts.{i}"), [s[0], s[1]])?;
            if let Some(k) = self.polygons.iter().position(|p| point_in_polygon([s[0], s[1]], p)) {
                return Err(SimError::invalid(
                    &format!("starts.{i}"),
                    &format!("a start outside every polygon (it lies inside polygons.{k})"),
                    format!("{s:?}"),
                ));
            }
        }
        for (i, t) in self.targets.iter().enumerate() {
            check_map_point(&format!("targets.{i}"), *t)?;
        }
        let ratio = self.avoid.replan_period / self.dt;
        if (ratio - ratio.round()).abs() > 1e-9 || ratio.round() < 1.0 {
            return Err(SimError::invalid("avoid.replan_period", "a whole multiple of dt", self.avoid.replan_period));
        }
        let cells = self.region.area() / (self.coverage_cell * self.coverage_cell);
        if cells > 5e7 {
            return Err(SimError::invalid(
                "coverage_cell",
                "a cell giving at most 5e7 cells over the region",
                self.coverage_cell,
            ));
        }
        // Every UAV flies its tour in steps of dt.
        let steps = crate::sim::budget::check_horizon("dt", "horizon", self.dt, self.horizon)?;
        crate::sim::budget::check_recording("dt", steps as f64 + 1.0, 8 * self.starts.len() + 4, self.dt)?;
        Ok(())
    }
}

/// One circle of the cover.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct CoverCircle {
    /// The waypoint (moved out of polygons when needed), miles.
    pub centre: Vec2,
    /// The lattice centre of the hexagonal cover.
    pub lattice_centre: Vec2,
    /// Index of the UAV it is assigned to (Voronoi).
    pub owner: usize,
    /// Moved out of a polygon.
    pub moved: bool,
    /// Dropped (inside a polygon with [`WaypointRule::Drop`], or could not be moved).
    pub dropped: bool,
    /// When its UAV reached it, s.
    pub visited_at: Option<f64>,
}

/// The planned search: circles and each UAV's waypoint order.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SearchPlan {
    /// Cover circles (radius = sensing radius).
    pub circles: Vec<CoverCircle>,
    /// For each UAV, indices into `circles` in visiting order (dropped ones left out).
    pub order: Vec<Vec<usize>>,
}

/// Clearance a waypoint needs from a polygon so that the planner's discs leave it free.
fn waypoint_clearance(p: &SearchParams) -> f64 {
    p.avoid.uav_radius + p.edge_disc_radius + p.avoid.margin + 0.1 * p.edge_disc_radius
}

/// Cover (hexagonal), Voronoi assignment and waypoint order (section 7.4).
pub fn plan_search(p: &SearchParams) -> Result<SearchPlan, SimError> {
    p.validate()?;
    let lattice = hex_cover(&p.region, p.sensing_radius, p.cover_offsets)?;
    let clearance = waypoint_clearance(p);
    let starts: Vec<Vec2> = p.starts.iter().map(|s| [s[0], s[1]]).collect();
    let mut circles: Vec<CoverCircle> = lattice
        .iter()
        .map(|&c| {
            let near = p.polygons.iter().any(|poly| signed_distance(c, poly) < clearance);
            let (centre, moved, dropped) = match (near, p.waypoint_rule) {
                (false, _) => (c, false, false),
                (true, WaypointRule::Drop) => (c, false, true),
                (true, WaypointRule::Move) => match push_out(c, &p.polygons, clearance) {
                    Some(q) => (q, true, false),
                    None => (c, false, true),
                },
            };
            CoverCircle { centre, lattice_centre: c, owner: 0, moved, dropped, visited_at: None }
        })
        .collect();
    let owners = voronoi_assign(&circles.iter().map(|c| c.centre).collect::<Vec<_>>(), &starts);
    for (c, o) in circles.iter_mut().zip(owners) {
        c.owner = o;
    }
    let centres: Vec<Vec2> = circles.iter().map(|c| c.centre).collect();
    let order = (0..starts.len())
        .map(|u| {
            let ids: Vec<usize> =
                (0..circles.len()).filter(|&k| circles[k].owner == u && !circles[k].dropped).collect();
            order_waypoints(&centres, &ids, starts[u], p.starts[u][2], p.tie_tolerance)
        })
        .collect();
    Ok(SearchPlan { circles, order })
}

/// One UAV's samples on the run's time vector.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct UavTrack {
    /// x, miles.
    pub x: Vec<f64>,
    /// y, miles.
    pub y: Vec<f64>,
    /// Heading θ, rad.
    pub theta: Vec<f64>,
    /// Speed v, mi/s.
    pub v: Vec<f64>,
    /// Turn rate ω, rad/s.
    pub omega: Vec<f64>,
}

/// Signals `uav<i>.x|y|theta|v|omega` of a set of tracks, UAVs numbered from `first + 1`.
pub fn track_signals(tracks: &[UavTrack], first: usize) -> Vec<Signal> {
    let mut signals = Vec::with_capacity(5 * tracks.len());
    for (i, u) in tracks.iter().enumerate() {
        for (n, v) in [("x", &u.x), ("y", &u.y), ("theta", &u.theta), ("v", &u.v), ("omega", &u.omega)] {
            let group = if n == "v" || n == "omega" { "input" } else { "state" };
            signals.push(Signal::new(format!("uav{}.{n}", first + i + 1), group, v.clone()));
        }
    }
    signals
}

impl UavTrack {
    fn push(&mut self, q: [f64; 5]) {
        self.x.push(q[0]);
        self.y.push(q[1]);
        self.theta.push(q[2]);
        self.v.push(q[3]);
        self.omega.push(q[4]);
    }
}

/// A target and when it was found.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct TargetFound {
    /// Position, miles.
    pub p: Vec2,
    /// First sample time at which a UAV had it within R_s, s.
    pub found_at: Option<f64>,
    /// Which UAV.
    pub found_by: Option<usize>,
}

/// Scalar results of a search run.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SearchMetrics {
    /// Fraction of the coverage grid's cell centres that some sensing disc swept.
    pub coverage_fraction: f64,
    /// Waypoints reached.
    pub waypoints_visited: usize,
    /// Waypoints planned (not dropped).
    pub waypoints_total: usize,
    /// Targets found.
    pub targets_found: usize,
}

/// A recorded search mission.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SearchRun {
    /// Sample times, s (k·dt).
    pub t: Vec<f64>,
    /// One track per UAV.
    pub uavs: Vec<UavTrack>,
    /// The plan, with visit times filled in.
    pub plan: SearchPlan,
    /// Targets.
    pub targets: Vec<TargetFound>,
    /// Sensing radius, miles (for drawing the circles).
    pub sensing_radius: f64,
    /// Polygons (Table 7.3).
    pub polygons: Vec<Vec<Vec2>>,
    /// Results.
    pub metrics: SearchMetrics,
    /// Every plan of section 7.2 checked against the UAVs' limits (planning under
    /// `avoid.limits` only; issue 18), in the order of the UAVs and then of time.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub plan_checks: Vec<PlanCheck>,
}

/// One plan checked against the UAV's limits, where and when it was made.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PlanCheck {
    /// The UAV (0-based).
    pub uav: usize,
    /// When the plan was made, s.
    pub t: f64,
    /// Where, miles.
    pub at: Vec2,
    /// Its margin to the limits.
    pub feasibility: UavFeasibility,
}

/// Angles within this of ±π are a half turn ([`wrap_half_turn`]), rad.
const HALF_TURN_TIE: f64 = 1e-9;

/// [`wrap_angle`], with a half turn to rounding taken as +π (the value `wrap_angle` gives an exact
/// one). A waypoint whose next one lies straight back (the ends of a lattice row) or a goal
/// straight behind is a tie between turning left and right, and which side of the cut at ±π the
/// rounded angle lands on (π − ε or −π + ε) follows the last bits of `atan2`, which glibc's libm
/// (native) and Rust's libm (wasm32) do not share: the web page's UAV turned the other way, flew
/// the mirror image of the turn and ended 2π apart in θ. Exact ties are already +π natively, so
/// native runs are unchanged.
fn wrap_half_turn(a: f64) -> f64 {
    let w = wrap_angle(a);
    if std::f64::consts::PI - w.abs() <= HALF_TURN_TIE {
        std::f64::consts::PI
    } else {
        w
    }
}

/// Legs `here → goal`, with turn legs first when the start heading is too far from the chord.
fn legs_to(here: &UavState, goal: Vec2, goal_heading: f64, p: &SearchParams) -> Vec<UavState> {
    let amax = p.max_relative_heading;
    let mut out = Vec::new();
    let mut cur = *here;
    for _ in 0..8 {
        let chord = (goal[1] - cur.y).atan2(goal[0] - cur.x);
        let a0 = wrap_half_turn(cur.theta - chord);
        if a0.abs() <= amax || dist(cur.position(), goal) < 1e-9 {
            break;
        }
        // Turn toward the goal: a via at bearing θ0 ∓ α_max, arriving with heading θ0 ∓ 2α_max.
        let s = a0.signum();
        let b = cur.theta - s * amax;
        let via = UavState {
            x: cur.x + p.turn_step * b.cos(),
            y: cur.y + p.turn_step * b.sin(),
            theta: wrap_angle(cur.theta - 2.0 * s * amax),
            v: p.cruise_speed,
        };
        out.push(via);
        cur = via;
    }
    let chord = (goal[1] - cur.y).atan2(goal[0] - cur.x);
    let rel = wrap_angle(goal_heading - chord).clamp(-amax, amax);
    out.push(UavState { x: goal[0], y: goal[1], theta: wrap_angle(chord + rel), v: p.cruise_speed });
    out
}

/// Heading at waypoint `w` between `prev` and `next`: the bisector of the chords, within
/// `amax` of the incoming one; at a reversal (`next` straight back) it turns left (+`amax`).
fn waypoint_heading(prev: Vec2, w: Vec2, next: Option<Vec2>, amax: f64) -> f64 {
    let cin = (w[1] - prev[1]).atan2(w[0] - prev[0]);
    match next {
        None => cin,
        Some(n) => {
            let cout = (n[1] - w[1]).atan2(n[0] - w[0]);
            let half = 0.5 * wrap_half_turn(cout - cin);
            wrap_angle(cin + half.clamp(-amax, amax))
        }
    }
}

/// Runs the search mission of section 7.4 over the horizon.
pub fn run_search(p: &SearchParams) -> Result<SearchRun, SimError> {
    run_search_on(p, crate::sim::parallel::threads())
}

/// [`run_search`] on at most `threads` threads.
fn run_search_on(p: &SearchParams, threads: usize) -> Result<SearchRun, SimError> {
    let mut plan = plan_search(p)?;
    let n_steps = (p.horizon / p.dt).round() as usize;
    let t: Vec<f64> = (0..=n_steps).map(|k| k as f64 * p.dt).collect();
    let mut discs: Vec<MovingDisc> = Vec::new();
    for poly in &p.polygons {
        discs.extend(polygon_discs(poly, p.edge_disc_radius));
    }
    // The UAVs do not interact in the search: each flies its tour on its own, the tours split
    // over the machine's threads (UAV u on thread u mod k), each thread marking its own grid.
    // The grids are or-ed, visits copied back, and each target keeps its earliest sighting (the
    // lowest UAV on a tie): the same results as one UAV after another.
    let n = p.starts.len();
    let threads = threads.clamp(1, n.max(1));
    type Tours = (CoverageGrid, Vec<(usize, Result<UavTour, SimError>)>);
    let fly = |tid: usize| -> Tours {
        let mut grid = CoverageGrid::new(p.region, p.coverage_cell);
        let tours =
            (tid..n).step_by(threads).map(|u| (u, fly_tour(u, p, &plan, &discs, &t, n_steps, &mut grid))).collect();
        (grid, tours)
    };
    // (`sim::parallel::map`: one thread after another on wasm32.)
    let mut parts = crate::sim::parallel::map((0..threads).collect(), fly).into_iter();
    let (mut grid, mut tours) =
        parts.next().unwrap_or_else(|| (CoverageGrid::new(p.region, p.coverage_cell), Vec::new()));
    for (g, more) in parts {
        grid.or(&g);
        tours.extend(more);
    }
    tours.sort_by_key(|(u, _)| *u);
    let mut targets: Vec<TargetFound> =
        p.targets.iter().map(|&q| TargetFound { p: q, found_at: None, found_by: None }).collect();
    let mut uavs = Vec::with_capacity(n);
    let mut plan_checks = Vec::new();
    for (u, tour) in tours {
        let tour = tour?;
        plan_checks.extend(tour.checks.iter().map(|&(t, at, feasibility)| PlanCheck { uav: u, t, at, feasibility }));
        for &(ci, at) in &tour.visited {
            plan.circles[ci].visited_at = Some(at);
        }
        for (tg, seen) in targets.iter_mut().zip(&tour.sighted) {
            if let Some(at) = *seen {
                if tg.found_at.is_none_or(|f| at < f) {
                    tg.found_at = Some(at);
                    tg.found_by = Some(u);
                }
            }
        }
        uavs.push(tour.track);
    }
    let rs = p.sensing_radius;
    let metrics = SearchMetrics {
        coverage_fraction: grid.fraction(),
        waypoints_visited: plan.circles.iter().filter(|c| c.visited_at.is_some()).count(),
        waypoints_total: plan.circles.iter().filter(|c| !c.dropped).count(),
        targets_found: targets.iter().filter(|t| t.found_at.is_some()).count(),
    };
    Ok(SearchRun { t, uavs, plan, targets, sensing_radius: rs, polygons: p.polygons.clone(), metrics, plan_checks })
}

/// One UAV's search tour: its track, the circles it reached (index, time) and its first sighting
/// of each target.
struct UavTour {
    track: UavTrack,
    visited: Vec<(usize, f64)>,
    sighted: Vec<Option<f64>>,
    /// Its plans' feasibility under the limits (t, where, margin).
    checks: Vec<(f64, Vec2, UavFeasibility)>,
}

/// Flies UAV `u`'s waypoints in order with the planner of section 7.2 and marks what it senses
/// in `grid`.
fn fly_tour(
    u: usize,
    p: &SearchParams,
    plan: &SearchPlan,
    discs: &[MovingDisc],
    t: &[f64],
    n_steps: usize,
    grid: &mut CoverageGrid,
) -> Result<UavTour, SimError> {
    let rs = p.sensing_radius;
    let s = p.starts[u];
    let mut track = UavTrack::default();
    let mut visited = Vec::new();
    let mut checks = Vec::new();
    let mut here = UavState { x: s[0], y: s[1], theta: s[2], v: p.cruise_speed };
    track.push([here.x, here.y, here.theta, here.v, 0.0]);
    let mut k = 0usize; // samples after the first
    let mut prev_wp = here.position();
    let order = &plan.order[u];
    'tour: for (n, &ci) in order.iter().enumerate() {
        let w = plan.circles[ci].centre;
        let next = order.get(n + 1).map(|&c| plan.circles[c].centre);
        let heading = waypoint_heading(prev_wp, w, next, p.max_relative_heading);
        prev_wp = w;
        for leg in legs_to(&here, w, heading, p) {
            let l = dist(here.position(), leg.position());
            if l < 1e-9 {
                continue;
            }
            let steps = (l / (p.cruise_speed * p.dt)).ceil().max(1.0);
            let t0 = k as f64 * p.dt;
            let run = fly_leg(&here, &leg, t0, t0 + steps * p.dt, p.dt, discs, &p.avoid)?;
            checks.extend(run.feasibility.iter().copied().filter(|c| c.0 < t[n_steps.min(t.len() - 1)] + 0.5 * p.dt));
            for q in run.q.iter().skip(1) {
                if k >= n_steps {
                    break 'tour;
                }
                track.push(*q);
                k += 1;
            }
            let last = run.q.last().copied().unwrap_or([here.x, here.y, here.theta, here.v, 0.0]);
            here = UavState { x: last[0], y: last[1], theta: last[2], v: last[3] };
        }
        if dist(here.position(), w) < 1e-3 {
            visited.push((ci, k as f64 * p.dt));
        }
    }
    // Hold the last pose to the end of the horizon.
    while track.x.len() < t.len() {
        let i = track.x.len() - 1;
        track.push([track.x[i], track.y[i], track.theta[i], 0.0, 0.0]);
    }
    // Sensing: coverage marks every half cell of travel, targets at every sample.
    let mut sighted = vec![None; p.targets.len()];
    let mut last_mark: Option<Vec2> = None;
    for i in 0..track.x.len() {
        let q = [track.x[i], track.y[i]];
        if last_mark.is_none_or(|m| dist(m, q) >= 0.5 * p.coverage_cell) || i + 1 == track.x.len() {
            grid.mark(q, rs);
            last_mark = Some(q);
        }
        for (seen, tg) in sighted.iter_mut().zip(&p.targets) {
            if seen.is_none() && dist(*tg, q) <= rs {
                *seen = Some(t[i]);
            }
        }
    }
    Ok(UavTour { track, visited, sighted, checks })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The tours split over threads give the run of one thread, bit for bit (grids, visits,
    /// sightings and their ties).
    #[test]
    fn threads_give_the_run_of_one_thread() {
        let p = SearchParams {
            horizon: 600.0,
            targets: vec![[5.0, 31.0], [28.0, 70.0], [64.0, 70.0], [46.0, 78.0], [50.0, 40.0]],
            ..Default::default()
        };
        let one = run_search_on(&p, 1).unwrap();
        assert!(one.metrics.targets_found >= 2 && one.metrics.waypoints_visited > 0, "{:?}", one.metrics);
        for k in [2, 3, 6] {
            assert_eq!(run_search_on(&p, k).unwrap(), one, "{k} threads");
        }
    }

    /// A reversal (the next waypoint straight back) rounded to either side of ±π turns one way:
    /// the web page's libm and glibc's round such ties differently.
    #[test]
    fn a_reversal_turns_the_same_way_whichever_side_of_pi_it_rounds_to() {
        let amax = 1.0;
        let (prev, w) = ([-1.0, 0.0], [0.0, 0.0]);
        let below = waypoint_heading(prev, w, Some([-1.0, -1e-12]), amax); // cout − cin = −π + 1e-12
        let above = waypoint_heading(prev, w, Some([-1.0, 1e-12]), amax); // π − 1e-12
        let exact = waypoint_heading(prev, w, Some([-1.0, 0.0]), amax);
        assert_eq!((below, above, exact), (amax, amax, amax));
        // A real turn just past the tie still goes its own way.
        assert_eq!(waypoint_heading(prev, w, Some([-1.0, -1e-6]), amax), -amax);
        // A goal straight behind: the first turn leg goes the same way from either side.
        let p = SearchParams::default();
        let via =
            |theta: f64| legs_to(&UavState { x: 0.0, y: 0.0, theta, v: p.cruise_speed }, [-10.0, 0.0], 0.0, &p)[0];
        assert_eq!(via(1e-13).y.signum(), via(-1e-13).y.signum());
    }

    #[test]
    fn bad_parameters_name_the_field() {
        let p = SearchParams { sensing_radius: -1.0, ..Default::default() };
        assert!(matches!(plan_search(&p), Err(SimError::InvalidParameter { name, .. }) if name == "sensing_radius"));
        let p = SearchParams { avoid: AvoidParams { replan_period: 2.5, ..Default::default() }, ..Default::default() };
        assert!(matches!(p.validate(), Err(SimError::InvalidParameter { name, .. }) if name == "avoid.replan_period"));
        let p = SearchParams { starts: vec![], ..Default::default() };
        assert!(matches!(p.validate(), Err(SimError::InvalidParameter { name, .. }) if name == "starts"));
    }
}
