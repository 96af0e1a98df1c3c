//! Chapter 6 speed: one replan (optimum, contour search, depth strip) among the four hills of
//! Table 6.3 (target ≤ 20 µs median) and the whole multi-obstacle mission of section 6.3.2.
//!
//! Prints `FIGURE auv_replan_us <median µs>`, `FIGURE auv_mission_kinematic_ms <median ms>` and
//! `FIGURE auv_mission_nps_1ms_ms <median ms>` (the same mission on the NPS AUV II at dt = 1 ms).

mod common;
use common::median_s;

use nhsim::sim::control::auv_tracking::TrackingParams;
use nhsim::sim::mission::auv::{run_mission, run_mission_with, AuvMission, AuvMissionParams, TrackerFollower};
use nhsim::sim::model::nps_auv::{NpsAuv, NpsAuvParams};
use nhsim::sim::plan::auv_poly::{depth_strip, plan, AuvPlanParams, Boundary, Family};
use nhsim::sim::world::{Hill, World};
use std::hint::black_box;

fn main() {
    // The setup of benches/sim.rs (issue 4's 514 µs): the Table 6.1 plan's state at 11 s, four hills.
    let pr = AuvPlanParams::default();
    let (start0, goal) = (Boundary::table_6_1_start(), Boundary::table_6_1_goal());
    let empty = World { depth: 100.0, hills: vec![], spheres: vec![] };
    let start = plan(&start0, &goal, &empty, &pr).expect("plans").boundary_at(11.0).expect("state at 11 s");
    let world = World {
        depth: 100.0,
        hills: vec![
            Hill::new(50.0, 50.0, 36.0, 4.0, 2.0),
            Hill::new(20.0, 80.0, 64.0, 3.0, 2.0),
            Hill::new(75.0, 30.0, 75.0, 4.0, 2.0),
            Hill::new(30.0, 70.0, 51.0, 4.0, 2.0),
        ],
        spheres: vec![],
    };
    let p = plan(&start, &goal, &world, &pr).expect("replans");
    println!("replan: {} b4 = {:.5e} c4 = {:.5e}: {}", p.kind.as_str(), p.b4, p.c4, p.reason);
    // 201 runs of 20 (about 0.1 s): a short run on a shared machine reads high.
    let s = median_s(201, 20, || {
        black_box(plan(black_box(&start), &goal, &world, &pr).ok());
    });
    println!("FIGURE auv_replan_us {:.3} (target <= 20 us)", s * 1e6);
    for samples in [50, 200, 400] {
        let prs = AuvPlanParams { samples, ..pr };
        let q = plan(&start, &goal, &world, &prs).expect("replans");
        let t = median_s(31, 20, || {
            black_box(plan(black_box(&start), &goal, &world, &prs).ok());
        });
        println!("  samples = {samples}: {:.3} µs (b4 = {:.5e}, c4 = {:.5e})", t * 1e6, q.b4, q.c4);
    }
    // Where the time goes.
    let us = |f: &mut dyn FnMut()| median_s(31, 50, f) * 1e6;
    let fam = Family::new(&start, &goal, pr.pitch).expect("family");
    println!(
        "  breakdown: Family::new {:.3} µs",
        us(&mut || {
            black_box(Family::new(&start, &goal, pr.pitch).ok());
        })
    );
    println!(
        "  breakdown: pi_coefficients {:.3} µs",
        us(&mut || {
            black_box(fam.pi_coefficients());
        })
    );
    println!(
        "  breakdown: depth_strip {:.3} µs",
        us(&mut || {
            black_box(depth_strip(&fam, 100.0, pr.samples).ok());
        })
    );
    println!(
        "  breakdown: plan without obstacles {:.3} µs",
        us(&mut || {
            black_box(plan(&start, &goal, &empty, &pr).ok());
        })
    );
    let m = AuvMission::multiple_obstacles();
    let mp = AuvMission::multiple_obstacles_params();
    let r = run_mission(&m, &mp).expect("mission runs");
    println!("mission: {} plans, {} steps", r.plans.len(), r.path.t.len());
    let s = median_s(11, 1, || {
        black_box(run_mission(&m, &mp).ok());
    });
    println!("FIGURE auv_mission_kinematic_ms {:.3}", s * 1e3);
    // Issue 4: the whole 40 s multi-obstacle mission flown by the NPS AUV II dynamics (6.4.6)
    // under the tracking laws (6.4.5), (6.4.8) at dt = 1 ms (target ≤ 50 ms).
    let mp_nps = AuvMissionParams { dt: 0.001, ..mp };
    let follower = || {
        let auv = NpsAuv::new(NpsAuvParams::default()).expect("vehicle");
        TrackerFollower::new(auv, TrackingParams::default(), mp_nps.plan.pitch, None)
    };
    let r = run_mission_with(&m, &mp_nps, &mut follower()).expect("NPS mission runs");
    println!(
        "NPS mission: {} plans, {} steps, final error {:.3} m, {} collisions",
        r.plans.len(),
        r.path.t.len(),
        r.metrics.final_error,
        r.metrics.collisions
    );
    let s = median_s(11, 1, || {
        black_box(run_mission_with(&m, &mp_nps, &mut follower()).ok());
    });
    println!("FIGURE auv_mission_nps_1ms_ms {:.3} (target <= 50 ms)", s * 1e3);
}
