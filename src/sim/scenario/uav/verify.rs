//! `run --verify` for the chapter-7 formations: every recorded UAV position checked against
//! every obstacle (static discs and moving discs at the sample's time) with parry3d-f64, each
//! disc a ball centred in the plane z = 0 (in that plane its distance is the disc's), less the
//! UAV's envelope radius r, independently of the formation's own clearance code.

use crate::sim::scenario::Verification;
use crate::sim::uav::formation::params::FormationParams;
use crate::sim::uav::formation::run::FormationRun;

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
