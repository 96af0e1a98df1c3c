//! Simulation speed: `nhsim run` of the parking scene (target ≤ 5 ms for 10 s at dt = 1 ms) and
//! re-simulation after a parameter change for every scene (target ≤ 16 ms, one frame, from the
//! foundation issue; for `ch4_compare` the chapter-4 issue sets its own: ≤ 30 ms, "fast enough that
//! dragging a slider re-simulates within a frame"); chapter 4: `ch4_smooth` 20 s at dt = 1 ms
//! (≤ 5 ms) and `ch4_compare` (≤ 30 ms).
//!
//! Prints the medians the foundation issue names, then runs the criterion groups.

mod common;
use common::median_ms;

use criterion::{criterion_group, Criterion};
use nhsim::scene::{list_scenes, load_file};
use nhsim::sim::control::open_loop::{plan_auto, simulate_plan_flat, Method, OpenLoopParams};
use nhsim::sim::model::car::car_and_inputs_from_chained;
use nhsim::sim::params::{ParamMeta, ParamVisitor};
use std::hint::black_box;
use std::path::PathBuf;

fn scenes_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes")
}

/// Moves the first non-zero real parameter other than the step, the horizon and the sampling
/// period (which must stay a whole number of steps) by 0.1 % of its value, as a dragged slider
/// would (a zero, e.g. x1(0) = 0 of the chapter-4 scenes, would not move).
struct Nudge {
    sign: f64,
    done: bool,
}

impl ParamVisitor for Nudge {
    fn real(&mut self, meta: ParamMeta<'_>, value: &mut f64) {
        if !self.done && *value != 0.0 && !["dt", "duration", "sample_period"].contains(&meta.name) {
            let next = *value * (1.0 + self.sign * 1e-3);
            if meta.accepts(next) {
                *value = next;
                self.done = true;
            }
        }
    }
    fn integer(&mut self, _: ParamMeta<'_>, _: &mut usize) {}
    fn choice(&mut self, _: ParamMeta<'_>, _: &[&str], _: &mut String) {}
    fn flag(&mut self, _: ParamMeta<'_>, _: &mut bool) {}
}

fn print_figures() {
    let mut parking = load_file(&scenes_dir().join("ch3_parallel_parking.toml"), &[]).expect("parking scene loads");
    let ms = median_ms(31, || parking.scenario.simulate().expect("simulates"));
    println!("FIGURE parking run (10 s, dt = 1 ms): {ms:.3} ms median (target <= 5 ms)");
    // Where the parking time goes: planning + chained RK4 per method, and the car transforms.
    let p = OpenLoopParams { omega: 2.0943951023931953, amplitude: 2.0, horizon: 5.0, via_distance: 5.0 };
    let (z0, zf) = ([0.0; 4], [0.0, 0.0, 0.0, 2.5]);
    for m in Method::ALL {
        let ms = median_ms(21, || {
            let plan = plan_auto(m, &z0, &zf, &p).expect("plans");
            black_box(simulate_plan_flat(&plan, &z0, 1e-3).expect("simulates"));
        });
        println!("  breakdown: plan + RK4 {}: {ms:.3} ms", m.as_str());
    }
    let ms = median_ms(21, || {
        for k in 0..30_000 {
            let z = [0.0, 0.1, 0.2 + 1e-6 * k as f64, 0.3];
            black_box(car_and_inputs_from_chained(z, [0.5, 0.5], 2.5).expect("regular"));
        }
    });
    println!("  breakdown: 30000 car transforms: {ms:.3} ms");
    // Chapter 4 (issue 3): 20 s of ch4_smooth at dt = 1 ms, RK4, DRE table included (≤ 5 ms), and
    // every comparison controller over 30 s (≤ 30 ms).
    for (file, target, what) in [
        ("ch4_smooth.toml", 5.0, "ch4_smooth run (20 s, dt = 1 ms, DRE table included)"),
        ("ch4_compare.toml", 30.0, "ch4_compare run (7 controllers, 30 s, dt = 1 ms)"),
    ] {
        let mut s = load_file(&scenes_dir().join(file), &[]).expect("chapter 4 scene loads");
        let ms = median_ms(31, || s.scenario.simulate().expect("simulates"));
        println!("FIGURE {what}: {ms:.3} ms median (target <= {target} ms)");
    }
    {
        use nhsim::sim::control::chained::smooth::{analyse, SmoothLaw, SmoothParams};
        use nhsim::sim::control::chained::{simulate_law, ChainedLaw};
        let x0 = [0.0, 0.0, 1.0];
        let ms = median_ms(31, || {
            let mut l = SmoothLaw::new(SmoothParams::default()).expect("law");
            l.start(&x0, 20.0, &mut [0.0]).expect("starts");
            black_box(l);
        });
        println!("  breakdown: ch4 Riccati (ARE + DRE table): {ms:.3} ms");
        let f0 = nalgebra::DMatrix::from_row_slice(2, 2, &[0.5, -1.0, 0.0, 0.0]);
        let g = nalgebra::DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 0.0, 1.0]);
        let q = nalgebra::DMatrix::identity(2, 2);
        let ms = median_ms(31, || {
            black_box(nhsim::sim::math::riccati::solve_are(&f0, &g, &q).expect("solves"));
        });
        println!("  breakdown: ch4 one ARE solve: {ms:.4} ms");
        for id in ["smooth", "sigma", "pomet", "rho_exp", "periodic", "dynamic_u1", "tian_li"] {
            let mut s =
                load_file(&scenes_dir().join("ch4_compare.toml"), &[format!("controllers=[\"{id}\"]")]).expect("loads");
            let ms = median_ms(11, || s.scenario.simulate().expect("simulates"));
            println!("  breakdown: ch4_compare {id} alone: {ms:.3} ms");
        }
        let mut law = SmoothLaw::new(SmoothParams::default()).expect("law");
        let ms = median_ms(31, || {
            black_box(simulate_law(&mut law, &x0, 1e-3, 20.0).expect("simulates"));
        });
        println!("  breakdown: ch4 simulate_law (Riccati + 20000 RK4 steps): {ms:.3} ms");
        println!(
            "FIGURE ch4_smooth simulation alone (20 s, dt = 1 ms, RK4 + DRE table, without the Theorem-4 analysis and the run's columns): {ms:.3} ms median (target <= 5 ms)"
        );
        let run = simulate_law(&mut law, &x0, 1e-3, 20.0).expect("simulates");
        let ms = median_ms(31, || {
            black_box(analyse(&law, &run));
        });
        println!("  breakdown: ch4 analyse (g, model difference, cost): {ms:.3} ms");
    }
    // Issue 18, §6: noise, lags and the EKF cost at most 30 % of a scene's re-simulation.
    {
        let path = scenes_dir().join("ch6_auv_tracking.toml");
        let with: Vec<String> =
            ["noise.seed=1", "actuators.fins.tau=0.1", "actuators.fins.rate=0.5", "actuators.thrust.tau=0.5"]
                .iter()
                .map(|s| s.to_string())
                .collect();
        let mut ideal = load_file(&path, &[]).expect("loads");
        let mut noisy = load_file(&path, &with).expect("loads");
        let a = median_ms(21, || ideal.scenario.simulate().expect("simulates"));
        let b = median_ms(21, || noisy.scenario.simulate().expect("simulates"));
        println!(
            "FIGURE re-simulate ch6_auv_tracking ideal: {a:.3} ms; with noise, EKF and actuator lags: {b:.3} ms median (+{:.0} %, target <= +30 %)",
            100.0 * (b / a - 1.0)
        );
    }
    // Issue 18, §6, chapters 4–5: the published scene against the same scene with its state read
    // through noise or an EKF, lagged inputs and a wrong model (the sampled loop of
    // `sim::control::imperfect`).
    for (scene, with) in [
        (
            "ch5_parking.toml",
            &["estimator.seed=1", "actuator.u1.tau=0.1", "actuator.u2.rate=2", "plant.wheelbase=1.1"][..],
        ),
        ("ch5_saturated_case1.toml", &["noise.sigma=0.01", "actuator.u1.tau=0.1"][..]),
        ("ch4_smooth.toml", &["vehicle.kind=\"unicycle\"", "estimator.seed=1", "actuator.u1.tau=0.1"][..]),
    ] {
        let path = scenes_dir().join(scene);
        let with: Vec<String> = with.iter().map(|s| s.to_string()).collect();
        let ideal_set: Vec<String> = with.iter().filter(|s| s.starts_with("vehicle.")).cloned().collect();
        let mut ideal = load_file(&path, &ideal_set).expect("loads");
        let mut imperfect = load_file(&path, &with).expect("loads");
        let a = median_ms(21, || ideal.scenario.simulate().expect("simulates"));
        let b = median_ms(21, || imperfect.scenario.simulate().expect("simulates"));
        println!(
            "FIGURE re-simulate {scene} ideal: {a:.3} ms; with noise/EKF, lags, parameter error: {b:.3} ms median (+{:.0} %, target <= +30 %)",
            100.0 * (b / a - 1.0)
        );
        // The part of that which is the change of model, not the imperfections: the same scene on
        // the sampled vehicle loop with an exact plant (`[plant]` at the model's values).
        // (ch5_saturated_case1 stays on the chain: no plant to differ.)
        if scene.starts_with("ch5_saturated") {
            continue;
        }
        let exact = if scene.starts_with("ch4") { "plant.speed_gain=1" } else { "plant.wheelbase=0" };
        let mut loop_set = ideal_set.clone();
        loop_set.push(exact.to_string());
        let mut exact_loop = load_file(&path, &loop_set).expect("loads");
        let c = median_ms(21, || exact_loop.scenario.simulate().expect("simulates"));
        println!(
            "  breakdown: {scene} on the vehicle loop with an exact plant: {c:.3} ms; the imperfections add +{:.0} % to it",
            100.0 * (b / c - 1.0)
        );
    }
    // The chapter-6 replan figure is printed by benches/auv_plan.rs.
    for path in list_scenes(&scenes_dir()) {
        let mut s = load_file(&path, &[]).expect("scene loads");
        // A parameter change as the panel makes it: nudge the first scenario parameter, re-simulate.
        let mut k = 0u32;
        let ms = median_ms(21, || {
            k += 1;
            s.scenario.params().visit(&mut Nudge { sign: if k % 2 == 0 { 1.0 } else { -1.0 }, done: false });
            s.scenario.simulate().expect("simulates");
        });
        let name = path.file_stem().unwrap_or_default().to_string_lossy().to_string();
        let target = if name == "ch4_compare" { 30 } else { 16 };
        println!("FIGURE re-simulate {name}: {ms:.3} ms median (target <= {target} ms)");
    }
}

fn bench(c: &mut Criterion) {
    for path in list_scenes(&scenes_dir()) {
        let name = path.file_stem().unwrap_or_default().to_string_lossy().into_owned();
        let mut s = load_file(&path, &[]).expect("scene loads");
        c.bench_function(&format!("simulate/{name}"), |b| b.iter(|| black_box(s.scenario.simulate())));
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench
}

fn main() {
    print_figures();
    benches();
    Criterion::default().configure_from_args().final_summary();
}
