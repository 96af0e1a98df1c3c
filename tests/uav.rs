//! Chapter 7 behaviour: the search mission and formation flight.

use nhsim::sim::uav::mission::{plan_search, run_search, SearchParams};
use nhsim::sim::uav::polygon::{point_in_polygon, segments_intersect};

#[test]
fn search_visits_every_circle_and_covers_the_region() {
    let p = SearchParams::default();
    let plan = plan_search(&p).unwrap();
    let run = run_search(&p).unwrap();
    let m = run.metrics;
    eprintln!(
        "circles {} (moved {}), visited {}/{}, coverage {:.4}, targets {}/{}",
        plan.circles.len(),
        plan.circles.iter().filter(|c| c.moved).count(),
        m.waypoints_visited,
        m.waypoints_total,
        m.coverage_fraction,
        m.targets_found,
        p.targets.len()
    );
    for (i, o) in run.plan.order.iter().enumerate() {
        let last = o.last().map(|&c| run.plan.circles[c].visited_at);
        eprintln!("uav {}: {} waypoints, last visited at {:?}", i + 1, o.len(), last);
    }
    assert_eq!(m.waypoints_visited, m.waypoints_total);
    assert_eq!(m.waypoints_total, plan.circles.len(), "no circle dropped with the default rule");
    assert!(m.coverage_fraction >= 0.99, "coverage {}", m.coverage_fraction);
    assert_eq!(m.targets_found, p.targets.len());
    // No UAV enters a polygon: independent point-in-polygon and segment-crossing tests.
    for u in &run.uavs {
        for k in 0..u.x.len() {
            let q = [u.x[k], u.y[k]];
            for poly in &p.polygons {
                assert!(!point_in_polygon(q, poly), "inside a polygon at {q:?}");
                if k > 0 {
                    let q0 = [u.x[k - 1], u.y[k - 1]];
                    for e in 0..poly.len() {
                        assert!(!segments_intersect(q0, q, poly[e], poly[(e + 1) % poly.len()]), "crosses at {q:?}");
                    }
                }
            }
            assert!(u.x[k].is_finite() && u.v[k].is_finite() && u.omega[k].is_finite());
        }
    }
}

use nhsim::sim::uav::formation::params::{FormationParams, SensingMode, Shape, TrajectoryKind};
use nhsim::sim::uav::formation::run::run_formation;

fn formation_case(shape: Shape) -> FormationParams {
    FormationParams { shape, ..Default::default() }
}

#[test]
fn formation_error_falls_below_1e3_of_its_start() {
    for shape in [Shape::Triangle, Shape::TwoColumn] {
        let p = formation_case(shape);
        let run = run_formation(&p).unwrap();
        let m = run.metrics;
        eprintln!("{shape:?}: {m:?}");
        assert!(m.formation_error.initial > 1.0);
        assert!(m.formation_error.final_ < 1e-3 * m.formation_error.initial, "{shape:?}: {:?}", m.formation_error);
        assert!(m.min_separation > 2.0 * m.uav_radius, "{shape:?}: separation {}", m.min_separation);
        // The switching did switch, among all three matrices.
        for s in 0..3u8 {
            assert!(run.matrix.contains(&Some(s)));
        }
        for u in &run.uavs {
            assert!(u.v.iter().chain(&u.omega).chain(&u.x).all(|v| v.is_finite()));
        }
    }
}

#[test]
fn circular_formation_with_obstacle_keeps_clear() {
    let p = FormationParams {
        trajectory: TrajectoryKind::Circle,
        starts: vec![
            [58.0, 40.0, 1.5],
            [61.0, 38.0, 1.5],
            [57.0, 36.0, 1.5],
            [62.0, 43.0, 1.4],
            [59.0, 44.0, 1.6],
            [56.0, 41.0, 1.5],
        ],
        circle_rate: 0.02,
        // On the circle that UAV 2's slot (d = (−2, −1)) sweeps, radius √85 ≈ 9.22 mi, reached near t = 56 s.
        obstacles: vec![[55.73, 47.22, 0.5]],
        horizon: 80.0,
        ..Default::default()
    };
    let run = run_formation(&p).unwrap();
    let m = run.metrics;
    eprintln!("circle: {m:?}");
    assert!(m.min_separation > 2.0 * m.uav_radius);
    assert!(m.min_obstacle_clearance > 0.0, "{}", m.min_obstacle_clearance);
    // Without the elastic layer (α = 0) the same flight hits the obstacle: the check can fail.
    let bare = run_formation(&FormationParams { alpha: 0.0, rho_max: 1e-9, ..p }).unwrap();
    assert!(bare.metrics.min_obstacle_clearance < 0.0, "{}", bare.metrics.min_obstacle_clearance);
}

#[test]
fn seeded_switching_is_bit_reproducible() {
    let p = FormationParams { horizon: 10.0, ..Default::default() };
    let a = run_formation(&p).unwrap();
    let b = run_formation(&p).unwrap();
    assert_eq!(a.matrix, b.matrix);
    let bits = |r: &nhsim::sim::uav::formation::run::FormationRun| -> Vec<u64> {
        r.uavs
            .iter()
            .flat_map(|u| u.x.iter().chain(&u.y).chain(&u.theta).chain(&u.v).chain(&u.omega))
            .map(|v| v.to_bits())
            .collect()
    };
    assert_eq!(bits(&a), bits(&b));
    let c = run_formation(&FormationParams { seed: 2, ..p.clone() }).unwrap();
    assert_ne!(a.matrix, c.matrix);
    assert_ne!(bits(&a), bits(&c));
    let s1 = run_search(&SearchParams { horizon: 600.0, ..Default::default() }).unwrap();
    let s2 = run_search(&SearchParams { horizon: 600.0, ..Default::default() }).unwrap();
    assert_eq!(s1, s2);
    let _ = SensingMode::Range;
}
