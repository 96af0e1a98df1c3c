//! Chapter 6 speed: one replan (optimum, contour search, depth strip) among the four hills of
//! Table 6.3 (target ≤ 20 µs median) and the whole multi-obstacle mission of section 6.3.2.
//!
//! Prints `FIGURE auv_replan_us <median µs>` and `FIGURE auv_mission_kinematic_ms <median ms>`.

use nhsim::sim::plan::auv_poly::{plan, AuvPlanParams, Boundary};
use nhsim::sim::world::{Hill, World};
use std::hint::black_box;
use std::time::Instant;

/// Median wall time of `f` over `n` runs, in seconds (each run repeats `f` `inner` times).
fn median_s(n: usize, inner: usize, mut f: impl FnMut()) -> f64 {
    let mut v: Vec<f64> = (0..n)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..inner {
                f();
            }
            t.elapsed().as_secs_f64() / inner as f64
        })
        .collect();
    v.sort_by(|a, b| a.total_cmp(b));
    v[n / 2]
}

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
    let s = median_s(51, 20, || {
        black_box(plan(black_box(&start), &goal, &world, &pr).ok());
    });
    println!("FIGURE auv_replan_us {:.3}", s * 1e6);
}
