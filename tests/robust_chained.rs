//! Issue 18 for chapters 4–5 on the unicycle and the car: the `[plant]`, `[actuator]`,
//! `[estimator]` tables (and `[noise]` of the chapter-5 scenes) are off in the published scenes,
//! switch on with `--set` and say so on screen; the new `ch8_*` scenes are seeded; the guarantee
//! of chapter 5 fails, measured, under a wheelbase error.

use nhsim::scene::{load_file, LoadedScene};
use nhsim::sim::scenario::saturated::SaturatedResults;
use nhsim::sim::scenario::smooth::SmoothResults;
use nhsim::sim::scenario::Results;
use std::path::PathBuf;

fn load(name: &str, set: &[&str]) -> LoadedScene {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes").join(name);
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    load_file(&path, &set).unwrap_or_else(|e| panic!("{name} {set:?}: {e}"))
}

fn saturated(s: &LoadedScene) -> SaturatedResults {
    match s.scenario.results() {
        Results::Saturated(r) => r,
        other => panic!("not a chapter-5 scene: {other:?}"),
    }
}

fn smooth(s: &LoadedScene) -> SmoothResults {
    match s.scenario.results() {
        Results::Smooth(r) => r,
        other => panic!("not a chapter-4 scene: {other:?}"),
    }
}

fn csv_of(s: &LoadedScene) -> Vec<u8> {
    let mut b = Vec::new();
    s.scenario.run().write_csv(&mut b).unwrap();
    b
}

/// Distance of the vehicle's final pose from the origin, m.
fn final_distance(s: &LoadedScene) -> f64 {
    let q = s.scenario.final_state();
    q[0].hypot(q[1])
}

/// Off in the published scenes; `--set` creates a table, and the panel, the quantities, the
/// explanation and the JSON then say so.
#[test]
fn the_tables_are_off_by_default_and_shown_when_set() {
    let ideal = load("ch5_parking.toml", &[]);
    let r = saturated(&ideal);
    assert!(r.noise_seed.is_none() && r.estimation_error.is_none() && r.nees_within_bounds.is_none());
    assert!(ideal.scenario.run().signal("nees").is_none());
    let on = load("ch5_parking.toml", &["estimator.seed=7", "actuator.u1.tau=0.05", "plant.wheelbase=1.05"]);
    let r = saturated(&on);
    assert_eq!(r.noise_seed, Some(7));
    let e = r.estimation_error.expect("estimation_error");
    assert!(e.rms > 0.0 && e.max >= e.rms && e.rms < 0.1, "{e:?}");
    assert!(on.scenario.run().signal("nees").is_some() && on.scenario.run().signal("3sigma_x").is_some());
    let q: Vec<String> = on.scenario.quantities().iter().map(|q| format!("{} {}", q.name, q.value)).collect();
    let all = q.join("\n");
    assert!(all.contains("EKF") && all.contains("wheelbase is 1.05 m") && all.contains("lag τ = 0.05"), "{all}");
    let ex = on.scenario.explanation().expect("explanation");
    assert!(ex.caption.contains("Imperfect world") && ex.notes.iter().any(|n| n.contains("EKF")), "{ex:?}");
    let json = serde_json::to_value(&r).unwrap();
    assert!(json["estimation_error"]["rms"].is_number() && json["estimation_error"]["max"].is_number());
    // The chapter-4 scene too.
    let s = load("ch4_smooth.toml", &["vehicle.kind=\"unicycle\"", "estimator.seed=3"]);
    assert_eq!(smooth(&s).noise_seed, Some(3));
    assert!(smooth(&s).estimation_error.is_some());
}

/// Same seed, same run bit for bit; another seed, another run (the EKF scenes and the noisy
/// chapter-5 chain).
#[test]
fn the_new_scenes_are_seeded() {
    for (name, seed) in [
        ("ch8_parking_ekf_lag.toml", "estimator.seed=2"),
        ("ch8_smooth_unicycle_ekf.toml", "estimator.seed=2"),
        ("ch8_saturated_noise.toml", "noise.seed=2"),
    ] {
        let (a, b, c) = (load(name, &[]), load(name, &[]), load(name, &[seed]));
        assert_eq!(csv_of(&a), csv_of(&b), "{name}");
        assert_ne!(csv_of(&a), csv_of(&c), "{name}");
    }
}

/// Chapter 5's finite-time guarantee (x(t2) = 0, Theorems 5–7) fails with a 0.3 s lag on the
/// car's drive (`ch8_parking_param_error`, whose wheelbase is also 30 % off): the car stops more
/// than 0.2 m off the origin; without the lag, the wrong wheelbase alone, it ends within 1 cm.
#[test]
fn a_lag_breaks_the_parking_guarantee() {
    let wrong = load("ch8_parking_param_error.toml", &[]);
    let right = load("ch8_parking_param_error.toml", &["actuator.u1.tau=0"]);
    let (dw, dr) = (final_distance(&wrong), final_distance(&right));
    eprintln!("final distance: with the lag {dw:.4} m, without {dr:.4} m");
    assert!(dr < 0.01, "{dr}");
    assert!(dw > 0.2, "{dw}");
    assert!(saturated(&wrong).inputs_within_bounds, "the bounds |u_i| <= δ_i still hold");
}

/// Modest imperfections: the chapter-5 car parks on its EKF's estimate with lagged inputs
/// (`ch8_parking_ekf_lag`) within 0.15 m of the origin, its NEES within bounds on most samples;
/// the chapter-5 chain behind σ = 0.01 noise (`ch8_saturated_noise`) ends with ‖x(T)‖ ≤ 0.1.
#[test]
fn modest_imperfections_leave_a_stated_neighbourhood() {
    let s = load("ch8_parking_ekf_lag.toml", &[]);
    let d = final_distance(&s);
    let r = saturated(&s);
    eprintln!("ekf+lag: final distance {d:.4} m, {:?}, NEES inside {:?}", r.estimation_error, r.nees_within_bounds);
    assert!(d <= 0.15, "{d}");
    assert!(r.nees_within_bounds.unwrap() > 0.8);
    let s = load("ch8_saturated_noise.toml", &[]);
    let x = saturated(&s).final_chained_state.unwrap();
    let norm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
    eprintln!("noisy chain: ‖x(T)‖ = {norm:.4}");
    assert!(norm <= 0.1, "{norm}");
}
