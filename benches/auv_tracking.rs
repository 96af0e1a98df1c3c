//! Section 6.4: a 40 s NPS AUV II tracking run of the 6.4.3 scene at dt = 1 ms (40 000 RK4 steps
//! with the controller, every sample recorded), target ≤ 50 ms on one core in release.
//!
//! Prints `FIGURE auv_tracking_40s_ms <median ms>`, a breakdown, then runs the criterion group.

mod common;
use common::median_ms;

use criterion::{criterion_group, Criterion};
use nhsim::sim::control::auv_tracking::{scene_6_4_3, simulate_tracking, AuvReference, Tracker, TrackingParams};
use nhsim::sim::model::nps_auv::{Actuators, NpsAuv, NpsAuvParams};
use nhsim::sim::plan::auv_poly::{plan, AuvPlanParams, Plan};
use nhsim::sim::world::World;
use std::hint::black_box;

fn scene() -> (NpsAuv, Plan, [f64; 12]) {
    let (start, goal, s0) = scene_6_4_3();
    let world = World { depth: 100.0, hills: vec![], spheres: vec![] };
    let pl = plan(&start, &goal, &world, &AuvPlanParams::default()).expect("plans");
    (NpsAuv::new(NpsAuvParams::default()).expect("vehicle"), pl, s0)
}

fn print_figures() {
    let (auv, pl, s0) = scene();
    let params = TrackingParams::default();
    let run = || simulate_tracking(&auv, &params, &pl, 0.0, s0, 1e-3, 40.0).expect("tracks");
    let ms = median_ms(31, || {
        black_box(run());
    });
    println!("FIGURE auv_tracking_40s_ms {ms:.3}");
    println!("  (6.4.3 scene, 40 s at dt = 1 ms, 40001 samples recorded; target <= 50 ms)");
    let sum = run().summary();
    println!(
        "  final |e| = {:.3} m, final |θe|, |ψe| = {:.4}, {:.4} rad",
        sum.final_position_error, sum.final_angle_error[1], sum.final_angle_error[2]
    );
    // Breakdown: the plant alone (4 right-hand sides per step), the reference alone, the controller.
    let a = Actuators { thrust: 1e4, rudder: 0.05, stern: -0.05, bow: 0.05 };
    let ms = median_ms(31, || {
        let mut s = NpsAuv::state([0.0, 0.0, 10.0, 0.0, 0.0, 0.0], 3.0);
        for _ in 0..40_000 {
            auv.step(&mut s, &a, 1e-3);
        }
        black_box(s);
    });
    println!("  breakdown: 40000 RK4 steps of (6.4.6) alone: {ms:.3} ms");
    let ms = median_ms(31, || {
        for k in 0..40_000 {
            black_box(pl.sample(k as f64 * 1e-3).expect("regular"));
        }
    });
    println!("  breakdown: 40000 reference samples of the plan: {ms:.3} ms");
    let tracker = Tracker::new(auv, params, 0.0, s0).expect("tracker");
    let ms = median_ms(31, || {
        for _ in 0..40_000 {
            black_box(tracker.sample(&pl).expect("controls"));
        }
    });
    println!("  breakdown: 40000 controller samples ((6.4.5), (6.4.8), (6.4.7), reference): {ms:.3} ms");
}

/// User + system CPU time of this process so far, s.
fn cpu_s() -> f64 {
    // SAFETY: getrusage fills the struct it is handed; RUSAGE_SELF is always valid.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) };
    let tv = |t: libc::timeval| t.tv_sec as f64 + 1e-6 * t.tv_usec as f64;
    tv(u.ru_utime) + tv(u.ru_stime)
}

/// Median wall and CPU milliseconds of `f` over `n` runs.
fn median_wall_cpu_ms(n: usize, mut f: impl FnMut()) -> (f64, f64) {
    let (mut wall, mut cpu) = (Vec::new(), Vec::new());
    for _ in 0..n {
        let (t, c) = (std::time::Instant::now(), cpu_s());
        f();
        wall.push(t.elapsed().as_secs_f64() * 1e3);
        cpu.push((cpu_s() - c) * 1e3);
    }
    (common::median(wall), common::median(cpu))
}

/// Issue 18 §6: what noise, the EKF and the actuator lags (and the current) add to the re-simulation
/// of the tracking scene: `ch6_auv_tracking` as published, then with the imperfection tables of
/// `ch8_auv_current_ekf` switched on with `--set`, and the chapter-8 scene itself.
fn print_imperfection_figures() {
    use nhsim::scene::load_file;
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let noise = ["noise.seed=1", "noise.current_walk=0.05"];
    let lags = ["actuators.thrust.tau=0.5", "actuators.fins.tau=0.1", "actuators.fins.rate=0.5"];
    let current =
        ["current.kind=\"vortex\"", "current.center=[60.0, 45.0]", "current.swirl=0.4", "current.radius=25.0"];
    let mut all: Vec<&str> = noise.to_vec();
    all.extend(lags);
    let mut with_current = all.clone();
    with_current.extend(current);
    // (Noise without the fin lag tips the 89.8° approach dive over the pitch singularity.)
    let cases: [(&str, &str, &[&str]); 4] = [
        ("ideal", "ch6_auv_tracking.toml", &[]),
        ("noise+EKF+lags", "ch6_auv_tracking.toml", &all),
        ("noise+EKF+lags+vortex", "ch6_auv_tracking.toml", &with_current),
        ("ch8_auv_current_ekf", "ch8_auv_current_ekf.toml", &[]),
    ];
    let mut base = f64::NAN;
    for (what, file, set) in cases {
        let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
        let mut s = load_file(&dir.join(file), &set).expect("scene loads");
        let (wall, cpu) = median_wall_cpu_ms(15, || s.scenario.simulate().expect("simulates"));
        if base.is_nan() {
            base = cpu;
        }
        println!(
            "FIGURE auv_resimulate {what}: {wall:.2} ms wall, {cpu:.2} ms CPU median; ×{:.3} of ideal (CPU; issue 18 §6: ≤ 1.30)",
            cpu / base
        );
    }
}

fn bench(c: &mut Criterion) {
    let (auv, pl, s0) = scene();
    let params = TrackingParams::default();
    c.bench_function("auv_tracking/6.4.3_40s", |b| {
        b.iter(|| black_box(simulate_tracking(&auv, &params, &pl, 0.0, s0, 1e-3, 40.0).expect("tracks")))
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench
}

fn main() {
    print_imperfection_figures();
    if std::env::args().any(|a| a == "--imperfections-only") {
        return;
    }
    print_figures();
    benches();
    Criterion::default().configure_from_args().final_summary();
}
