//! Chapter 7 speed: one step of formation control + dynamics for 6 UAVs (target ≤ 5 µs) and for
//! 10,000 UAVs with range sensing through the grid (≤ 10 ms), and coverage planning of the
//! Table 7.1 map (≤ 5 ms). Prints `FIGURE <name> <median>` lines.

mod common;
use common::median;

use nhsim::sim::uav::formation::flight::Formation;
use nhsim::sim::uav::formation::params::{FormationParams, SensingMode, Shape};
use nhsim::sim::uav::mission::{plan_search, SearchParams};
use nhsim::sim::uav::Rng;
use std::hint::black_box;
use std::time::Instant;

fn swarm(n: usize) -> FormationParams {
    // A triangle formation of n UAVs with 1.5 mi spacing and range sensing, started on its slots
    // with small seeded perturbations (steady formation flight along the waypoints).
    let mut p = FormationParams {
        starts: vec![[0.0, 0.0, 0.0]; n],
        shape: Shape::Triangle,
        spacing: 1.5,
        sensing: SensingMode::Range,
        sensing_range: 2.0,
        waypoints: vec![[0.0, 0.0], [200.0, 50.0], [400.0, 0.0]],
        ..Default::default()
    };
    let (slots, leader) = Formation::new(&p).expect("swarm").slots();
    let mut rng = Rng::new(5);
    let h = leader[2];
    p.starts = slots
        .iter()
        .map(|s| {
            [
                s[0] - p.offset_l * h.cos() + rng.uniform(-0.1, 0.1),
                s[1] - p.offset_l * h.sin() + rng.uniform(-0.1, 0.1),
                h,
            ]
        })
        .collect();
    p
}

fn main() {
    let mut f6 = Formation::new(&FormationParams::default()).expect("default formation");
    for _ in 0..1000 {
        f6.step().expect("steps");
    }
    let samples: Vec<f64> = (0..200)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..100 {
                f6.step().expect("steps");
            }
            t.elapsed().as_secs_f64() * 1e6 / 100.0
        })
        .collect();
    println!("FIGURE uav_step_6_us {:.3}", median(samples));

    let mut big = Formation::new(&swarm(10_000)).expect("swarm");
    big.step().expect("steps");
    let samples: Vec<f64> = (0..21)
        .map(|_| {
            let t = Instant::now();
            big.step().expect("steps");
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    println!("FIGURE uav_step_10000_ms {:.3}", median(samples));
    eprintln!("10,000-UAV formation error after the timed steps: {:.3e} mi", big.formation_error());

    let p = SearchParams::default();
    let samples: Vec<f64> = (0..31)
        .map(|_| {
            let t = Instant::now();
            black_box(plan_search(black_box(&p)).expect("plans"));
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    println!("FIGURE uav_coverage_plan_ms {:.3}", median(samples));
}
