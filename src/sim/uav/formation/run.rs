//! A recorded formation flight: [`run_formation`] flies one team over the horizon and records
//! every `record_every` periods (poses, controls, slots, the leader, the sensing graph, the
//! formation error, separations and clearances); [`run_groups`] flies independent teams, each on
//! a thread of its own while the machine has cores for them.

use super::flight::Formation;
use super::headings::HeadingUpdate;
use super::params::FormationParams;
use super::separation::{least_obstacle_clearance, LeastSeparation};
use crate::sim::uav::mission::UavTrack;
use crate::sim::uav::Vec2;
use crate::sim::SimError;

/// {initial, final, max} of max_i ‖ζ_i‖ over a run, miles.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ErrorStats {
    /// At t = 0.
    pub initial: f64,
    /// At the end.
    pub final_: f64,
    /// Largest over the recorded samples.
    pub max: f64,
}

/// Scalar results of a formation run.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct FormationMetrics {
    /// max_i ‖ζ_i‖.
    pub formation_error: ErrorStats,
    /// Envelope radius r, miles.
    pub uav_radius: f64,
    /// Least distance between two UAV positions (x, y) over every step, miles.
    pub min_separation: f64,
    /// Least ‖(x, y) − o_k(t)‖ − R_k − r over every step, static and moving obstacles, miles
    /// (∞ without obstacles).
    pub min_obstacle_clearance: f64,
}

/// What an avoidance failure is (chapter 8, challenges 1–3): two envelopes overlapping, or an
/// envelope reaching into an obstacle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BreachKind {
    /// Two UAVs closer than r_i + r_j = 2r.
    Separation,
    /// A UAV closer to an obstacle's centre than R_k + r.
    Clearance,
}

/// Where the collision avoidance of (7.3.9) first failed in a flight.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Breach {
    /// Time of the first step that ended in a breach, s.
    pub t: f64,
    /// Which kind.
    pub kind: BreachKind,
    /// The UAVs (0-based in the team): the pair, or the UAV twice for an obstacle.
    pub uavs: [usize; 2],
    /// The obstacle (0-based, static ones first, then the moving ones) for a clearance breach.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub obstacle: Option<usize>,
    /// Where: the pair's midpoint, or the UAV, miles.
    pub at: Vec2,
    /// How deep: 2r − separation, or −clearance, miles (> 0).
    pub depth: f64,
}

/// The obstacles `(x, y, R)` at time `t`: the static ones, then the moving ones where they are.
fn obstacles_at(p: &FormationParams, t: f64) -> impl Iterator<Item = [f64; 3]> + '_ {
    let moving = p.moving_obstacles.iter().map(move |d| {
        let c = d.at(t);
        [c[0], c[1], d.radius]
    });
    p.obstacles.iter().copied().chain(moving)
}

/// The first breach of the state `pts` at time `t`, given its least separation and clearance:
/// the closest pair, or the UAV and obstacle, found pair by pair (once per flight).
fn find_breach(pts: &[Vec2], t: f64, (sep, clear): (f64, f64), p: &FormationParams) -> Option<Breach> {
    let r = p.uav_radius;
    if sep < 2.0 * r {
        let mut best = (f64::INFINITY, 0, 0);
        for (i, a) in pts.iter().enumerate() {
            for (j, b) in pts.iter().enumerate().skip(i + 1) {
                let d = crate::sim::uav::dist2(*a, *b).sqrt();
                if d < best.0 {
                    best = (d, i, j);
                }
            }
        }
        let (a, b) = (pts[best.1], pts[best.2]);
        let at = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
        return Some(Breach {
            t,
            kind: BreachKind::Separation,
            uavs: [best.1, best.2],
            obstacle: None,
            at,
            depth: 2.0 * r - sep,
        });
    }
    if clear < 0.0 {
        let mut best = (f64::INFINITY, 0, 0);
        for (k, o) in obstacles_at(p, t).enumerate() {
            for (i, a) in pts.iter().enumerate() {
                let c = crate::sim::uav::dist2(*a, [o[0], o[1]]).sqrt() - o[2] - r;
                if c < best.0 {
                    best = (c, i, k);
                }
            }
        }
        return Some(Breach {
            t,
            kind: BreachKind::Clearance,
            uavs: [best.1, best.1],
            obstacle: Some(best.2),
            at: pts[best.1],
            depth: -clear,
        });
    }
    None
}

/// A recorded formation flight.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FormationRun {
    /// Sample times, s.
    pub t: Vec<f64>,
    /// One track per UAV; v, ω are the law at the start of the step that ended at the sample
    /// (at t = 0: the law at the start).
    pub uavs: Vec<UavTrack>,
    /// φ_i^d per UAV per sample (the slots), miles.
    pub slots: Vec<Vec<Vec2>>,
    /// Virtual leader (x, y, heading) per sample.
    pub leader: Vec<[f64; 3]>,
    /// Sensing matrix index (0..3 = S1..S3) of the step that ended at the sample, `None` in
    /// range mode.
    pub matrix: Vec<Option<u8>>,
    /// Sensing edges (j, i) per sample: i senses j.
    pub edges: Vec<Vec<(u32, u32)>>,
    /// The links lost (j, i) per sample, j equal to the team's size for the leader (lossy links
    /// only; empty otherwise).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub dropped: Vec<Vec<(u32, u32)>>,
    /// Links lost over the run (lossy links only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub links_dropped: Option<u64>,
    /// (UAV, period) pairs whose law the limits clamped (limits on only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub limit_violations: Option<u64>,
    /// Where the collision avoidance first failed (two envelopes overlapping or one reaching into
    /// an obstacle, checked after every step), if it did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first_breach: Option<Breach>,
    /// How many steps ended in a breach.
    pub breach_steps: u64,
    /// max_i ‖ζ_i‖ per sample, miles.
    pub error: Vec<f64>,
    /// Least distance between two UAV positions per sample, miles (∞ for one UAV).
    pub separation: Vec<f64>,
    /// Least ‖(x, y) − o_k(t)‖ − R_k − r over UAVs and obstacles (static and moving) per
    /// sample, miles (∞ without obstacles).
    pub clearance: Vec<f64>,
    /// Results.
    pub metrics: FormationMetrics,
}

/// Flies the formation over the horizon at fixed dt and records every `record_every` steps.
pub fn run_formation(p: &FormationParams) -> Result<FormationRun, SimError> {
    record(Formation::new(p)?, p)
}

/// [`run_formation`] with the headings' sines moved on by `update` ([`HeadingUpdate::Library`]:
/// the plain reference path).
pub fn run_formation_with(p: &FormationParams, update: HeadingUpdate) -> Result<FormationRun, SimError> {
    record(Formation::with_heading_update(p, update)?, p)
}

/// Flies `f` (made from `p`) over the horizon and records it.
fn record(mut f: Formation, p: &FormationParams) -> Result<FormationRun, SimError> {
    let n = p.starts.len();
    let steps = (p.horizon / p.dt).round() as usize;
    let mut run = FormationRun {
        t: Vec::new(),
        uavs: vec![UavTrack::default(); n],
        slots: Vec::new(),
        leader: Vec::new(),
        matrix: Vec::new(),
        edges: Vec::new(),
        dropped: Vec::new(),
        links_dropped: None,
        limit_violations: None,
        first_breach: None,
        breach_steps: 0,
        error: Vec::new(),
        separation: Vec::new(),
        clearance: Vec::new(),
        metrics: FormationMetrics {
            formation_error: ErrorStats { initial: 0.0, final_: 0.0, max: 0.0 },
            uav_radius: p.uav_radius,
            min_separation: f64::INFINITY,
            min_obstacle_clearance: f64::INFINITY,
        },
    };
    let mut pts = Vec::with_capacity(n);
    // (steps that ended in a breach, the first breach)
    let mut breaches: (u64, Option<Breach>) = (0, None);
    let mut separation = LeastSeparation::new(4.0 * p.elastic_range.max(p.uav_radius));
    // (separation, clearance) at the current state; the minima over steps go into the metrics.
    let mut check = |f: &Formation, m: &mut FormationMetrics| -> (f64, f64) {
        pts.clear();
        pts.extend(f.poses().iter().map(|q| [q[0], q[1]]));
        let sep = separation.within_cap(&pts);
        m.min_separation = m.min_separation.min(sep);
        let t = f.time();
        let clear = least_obstacle_clearance(&pts, obstacles_at(p, t), p.uav_radius);
        m.min_obstacle_clearance = m.min_obstacle_clearance.min(clear);
        if sep < 2.0 * p.uav_radius || clear < 0.0 {
            breaches.0 += 1;
            if breaches.1.is_none() {
                breaches.1 = find_breach(&pts, t, (sep, clear), p);
            }
        }
        (sep, clear)
    };
    let record = |f: &Formation, run: &mut FormationRun, (sep, clear): (f64, f64)| {
        run.separation.push(sep);
        run.clearance.push(clear);
        run.t.push(f.time());
        for (i, (q, w)) in f.poses().iter().zip(f.controls()).enumerate() {
            let u = &mut run.uavs[i];
            u.x.push(q[0]);
            u.y.push(q[1]);
            u.theta.push(q[2]);
            u.v.push(w[0]);
            u.omega.push(w[1]);
        }
        let (slots, leader) = f.slots();
        run.slots.push(slots);
        run.leader.push(leader);
        run.matrix.push(f.sensing_matrix());
        run.edges.push(f.edges());
        if p.links.is_some() {
            run.dropped.push(f.dropped_edges().to_vec());
        }
        let e = f.formation_error();
        run.error.push(e);
        run.metrics.formation_error.max = run.metrics.formation_error.max.max(e);
    };
    let now = check(&f, &mut run.metrics);
    run.metrics.formation_error.initial = f.formation_error();
    record(&f, &mut run, now);
    for k in 1..=steps {
        f.step()?;
        let now = check(&f, &mut run.metrics);
        if k % p.record_every == 0 || k == steps {
            record(&f, &mut run, now);
        }
    }
    (run.breach_steps, run.first_breach) = breaches;
    run.metrics.formation_error.final_ = f.formation_error();
    run.links_dropped = f.links_dropped();
    run.limit_violations = f.limit_violations();
    Ok(run)
}

/// Flies independent teams (the patrol's two groups), the results in the order of `params`:
/// each on its own thread while the machine has cores for them (`sim::parallel::map`; one after
/// another on wasm32); the results are the same in every case.
pub fn run_groups(params: &[FormationParams]) -> Vec<Result<FormationRun, SimError>> {
    crate::sim::parallel::map(params.iter().collect(), run_formation)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::uav::formation::params::{SensingMode, TrajectoryKind};

    fn largest_gap(a: &FormationRun, b: &FormationRun) -> f64 {
        let mut m = 0.0f64;
        for (u, w) in a.uavs.iter().zip(&b.uavs) {
            for (x, y) in u.x.iter().chain(&u.y).zip(w.x.iter().chain(&w.y)) {
                m = m.max((x - y).abs());
            }
        }
        m
    }

    /// The headings' sines carried by rotation fly the formations the library's sin and cos at
    /// every stage fly, to within 1e-12 mi over 60 s (measured: 3e-14 mi), with switching and
    /// range sensing, the waypoints and the circle, limits on and an obstacle in the way.
    #[test]
    fn rotated_headings_fly_the_library_flight() {
        let cases = [
            FormationParams { horizon: 60.0, ..Default::default() },
            FormationParams {
                sensing: SensingMode::Range,
                trajectory: TrajectoryKind::Circle,
                circle_centre: [10.0, 30.0],
                obstacles: vec![[12.0, 38.0, 0.5]],
                limits: true,
                v_max: 2.0,
                omega_max: 5.0,
                horizon: 60.0,
                ..Default::default()
            },
        ];
        for p in cases {
            let fast = run_formation(&p).unwrap();
            let plain = run_formation_with(&p, HeadingUpdate::Library).unwrap();
            assert_eq!(fast.t, plain.t);
            let gap = largest_gap(&fast, &plain);
            assert!(gap < 1e-12, "{:?}: {gap:e} mi", p.sensing);
            assert!(gap > 0.0, "the two paths are different computations: the check can fail");
        }
    }

    /// The substeps are counted against the flight's step budget (issue 16 §3: a law that turned
    /// the UAVs too fast for `max_turn` took > 120 s): a flight that needs more stops with a
    /// budget error at the time it ran out, and one within its budget is not touched.
    #[test]
    fn formation_flight_stops_at_its_substep_budget() {
        let p = FormationParams { horizon: 10.0, ..Default::default() };
        let whole = run_formation(&p).unwrap();
        let tight = FormationParams { step_budget: 300, ..p.clone() };
        match run_formation(&tight) {
            Err(SimError::Budget { t, what }) => {
                assert!(t > 0.0 && t < 10.0, "ran out at {t}");
                assert!(what.contains("more than 300 steps"), "{what}");
            }
            other => panic!("expected a budget error, got {other:?}"),
        }
        let ample = run_formation(&FormationParams { step_budget: 1_000_000, ..p }).unwrap();
        assert_eq!(ample.t, whole.t);
        assert_eq!(largest_gap(&ample, &whole), 0.0);
    }
}
