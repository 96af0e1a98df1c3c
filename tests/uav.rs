//! Chapter 7 behaviour: the search mission and formation flight.

use nhsim::sim::uav::coverage::{point_in_polygon, segments_intersect};
use nhsim::sim::uav::mission::{plan_search, run_search, SearchParams};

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
