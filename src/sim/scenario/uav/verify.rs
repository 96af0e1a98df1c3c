//! `run --verify` for chapter 7, independently of the scenarios' own clearance code:
//!
//! * the formations: every recorded UAV position checked against every obstacle (static discs
//!   and moving discs at the sample's time) with parry3d-f64, each disc a ball centred in the
//!   plane z = 0 (in that plane its distance is the disc's), less the UAV's envelope radius r;
//! * the search (section 7.4): every recorded UAV position against the polygons of Table 7.3,
//!   each a closed parry `Polyline` in the plane z = 0 (the distance to its boundary) and parry's
//!   winding-number `point_in_poly2d` (inside: the distance counts negative), less r.

use crate::sim::scenario::Verification;
use crate::sim::uav::formation::params::FormationParams;
use crate::sim::uav::formation::run::FormationRun;
use crate::sim::uav::mission::UavTrack;
use crate::sim::uav::Vec2;

/// The check of the groups' last runs.
pub(super) fn formation_check(groups: &[(String, FormationParams)], runs: &[FormationRun]) -> Verification {
    use parry3d_f64::math::{Pose, Vector};
    use parry3d_f64::query::PointQuery;
    use parry3d_f64::shape::Ball;
    let mut out = Verification {
        checker: "parry3d-f64: obstacles as balls in the plane z = 0, less the UAV radius".into(),
        samples: 0,
        min_distance: f64::INFINITY,
        not_clear: 0,
        tessellation_error: 0.0,
        depth_range: None,
    };
    for ((_, p), run) in groups.iter().zip(runs) {
        for (k, &t) in run.t.iter().enumerate() {
            let discs = p.obstacles.iter().copied().chain(p.moving_obstacles.iter().map(|d| {
                let c = d.at(t);
                [c[0], c[1], d.radius]
            }));
            let discs: Vec<[f64; 3]> = discs.collect();
            for u in &run.uavs {
                let (Some(&x), Some(&y)) = (u.x.get(k), u.y.get(k)) else { continue };
                out.samples += 1;
                let pt = Vector::new(x, y, 0.0);
                let mut clear = true;
                for d in &discs {
                    let pose = Pose::from_translation(Vector::new(d[0], d[1], 0.0));
                    let c = Ball::new(d[2]).distance_to_point(&pose, pt, true) - p.uav_radius;
                    out.min_distance = out.min_distance.min(c);
                    clear &= c > 0.0;
                }
                if !clear {
                    out.not_clear += 1;
                }
            }
        }
    }
    out
}

/// The check of the search's last run: each UAV's recorded track against `polygons`, less
/// `uav_radius` (module docs).
pub(super) fn search_check(uavs: &[UavTrack], polygons: &[Vec<Vec2>], uav_radius: f64) -> Verification {
    use parry3d_f64::math::{Pose, Vector, Vector2};
    use parry3d_f64::query::PointQuery;
    use parry3d_f64::shape::Polyline;
    use parry3d_f64::utils::point_in_poly2d;
    let mut out = Verification {
        checker: "parry3d-f64: polygons as closed polylines in the plane z = 0 (inside by winding number), less the UAV radius".into(),
        samples: 0,
        min_distance: f64::INFINITY,
        not_clear: 0,
        tessellation_error: 0.0,
        depth_range: None,
    };
    let shapes: Vec<(Polyline, Vec<Vector2>)> = polygons
        .iter()
        .filter(|p| p.len() >= 3)
        .map(|p| {
            let n = p.len() as u32;
            let vertices = p.iter().map(|v| Vector::new(v[0], v[1], 0.0)).collect();
            let edges = (0..n).map(|i| [i, (i + 1) % n]).collect();
            (Polyline::new(vertices, Some(edges)), p.iter().map(|v| Vector2::new(v[0], v[1])).collect())
        })
        .collect();
    for u in uavs {
        for (&x, &y) in u.x.iter().zip(&u.y) {
            out.samples += 1;
            let mut clear = true;
            for (line, outline) in &shapes {
                let d = line.distance_to_point(&Pose::IDENTITY, Vector::new(x, y, 0.0), true);
                let inside = point_in_poly2d(Vector2::new(x, y), outline);
                let c = if inside { -d } else { d } - uav_radius;
                out.min_distance = out.min_distance.min(c);
                clear &= c > 0.0;
            }
            if !clear {
                out.not_clear += 1;
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A track crossing a square: the samples inside (and within r of its edge) are not clear,
    /// the least clearance is minus the depth less r; beside it, the clearance is the distance
    /// to the nearest edge less r.
    #[test]
    fn a_track_through_a_polygon_is_not_clear() {
        let square = vec![vec![[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]]];
        let xs: Vec<f64> = (0..9).map(|k| -1.0 + 0.5 * k as f64).collect();
        let through = UavTrack { x: xs.clone(), y: vec![1.0; 9], ..UavTrack::default() };
        let v = search_check(&[through], &square, 0.25);
        assert_eq!(v.samples, 9);
        // x = −1 … 3 in steps of 0.5: inside or within r of an edge are 0, 0.5, …, 2.
        assert_eq!(v.not_clear, 5, "{v:?}");
        assert!((v.min_distance - (-1.0 - 0.25)).abs() < 1e-12, "{v:?}");
        let beside = UavTrack { x: xs, y: vec![3.0; 9], ..UavTrack::default() };
        let v = search_check(&[beside], &square, 0.25);
        assert_eq!(v.not_clear, 0, "{v:?}");
        assert!((v.min_distance - 0.75).abs() < 1e-12, "{v:?}");
    }
}
