//! The command line: outputs of `run`, exit codes and messages on bad input.

use std::path::PathBuf;
use std::process::{Command, Output};

fn nhsim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_nhsim"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .expect("the nhsim binary runs")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("nhsim-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn run_writes_csv_and_json() {
    let d = tmp("run");
    let (csv, json) = (d.join("out.csv"), d.join("out.json"));
    let o = nhsim(&[
        "run",
        "scenes/ch2_lie_bracket.toml",
        "--csv",
        csv.to_str().unwrap(),
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&csv).unwrap();
    let header = text.lines().next().unwrap();
    assert_eq!(
        header,
        "t,unicycle.x,unicycle.y,unicycle.theta,car.x,car.y,car.theta,car.phi,hopper.theta,hopper.l_l,hopper.phi,unicycle.v1,unicycle.v2,car.v1,car.v2,hopper.v1,hopper.v2"
    );
    let j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(j["scenario"], "lie_bracket");
    assert_eq!(j["duration"], 8.0);
    assert!(j["steps"].as_u64().unwrap() >= 8000);
    assert_eq!(j["final_state"].as_array().unwrap().len(), 10);
    assert_eq!(j["epsilon"], 0.5);
    assert_eq!(j["net_displacement"]["unicycle"].as_array().unwrap().len(), 3);
    assert_eq!(j["bracket_prediction"]["car"].as_array().unwrap().len(), 4);
    // No temporary files are left behind.
    let left: Vec<_> = std::fs::read_dir(&d).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(left.len(), 2, "{left:?}");
}

#[test]
fn run_by_scene_name_with_set_and_duration() {
    let o = nhsim(&[
        "run",
        "ch3_parallel_parking",
        "--duration",
        "10",
        "--json",
        "-",
        "--set",
        "car.goal=[0.0, 2.0, 0.0, 0.0]",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["scenario"], "parallel_parking");
    assert_eq!(j["goal"][1], 2.0);
    for (m, e) in j["final_error"].as_object().unwrap() {
        assert!(e.as_f64().unwrap() < 1e-6, "{m}: {e}");
    }
}

#[test]
fn bad_input_exits_2_with_file_and_line() {
    let d = tmp("bad");
    let bad = d.join("typo.toml");
    std::fs::write(
        &bad,
        "scenario = \"lie_bracket\"\n[sim]\ndt = 0.001\nduration = 2.0\n[lie_bracket]\nepslion = 0.3\n",
    )
    .unwrap();
    let o = nhsim(&["run", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("typo.toml:6:1: field `lie_bracket.epslion`"), "{e}");
    assert_eq!(e.trim().lines().count(), 1, "one line: {e}");
    assert!(!e.contains("panicked"));

    for args in [
        vec!["run", "scenes/does_not_exist.toml"],
        vec!["run", "ch2_lie_bracket", "--set", "lie_bracket.epsilon=-2"],
        vec!["run", "ch2_lie_bracket", "--set", "nonsense"],
        vec!["run", "ch2_lie_bracket", "--duration", "-1"],
        vec!["run", "ch2_lie_bracket", "--bogus-flag"],
        vec!["record", "ch2_lie_bracket", "--out", "/tmp/x", "--size", "12x"],
        vec!["record", "ch2_lie_bracket", "--out", "/tmp/x", "--fps", "0"],
    ] {
        let o = nhsim(&args);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(!e.contains("panicked"), "{args:?}: {e}");
        assert!(!e.trim().is_empty(), "{args:?}");
    }
}

#[test]
fn unwritable_output_is_a_clean_error() {
    let d = tmp("unwritable");
    let file = d.join("plain_file");
    std::fs::write(&file, "x").unwrap();
    let target = file.join("out.csv");
    let o = nhsim(&["run", "ch2_lie_bracket", "--csv", target.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("cannot write"), "{}", stderr(&o));
}

#[test]
fn list_names_the_shipped_scenes() {
    let o = nhsim(&["list"]);
    assert!(o.status.success());
    let s = String::from_utf8_lossy(&o.stdout);
    assert_eq!(s.lines().count(), nhsim::scene::SHIPPED.len(), "{s}");
    assert!(s.lines().any(|l| l.starts_with("ch2_lie_bracket ") && l.contains("Lie-bracket motion")), "{s}");
}

/// The scenes ship in the binary: a shipped name runs from a folder without `scenes/`, and a
/// name that is neither a file nor a shipped scene says which names there are.
#[test]
fn shipped_scenes_run_from_any_folder() {
    let d = tmp("elsewhere");
    let o = Command::new(env!("CARGO_BIN_EXE_nhsim"))
        .args(["run", "ch4_smooth", "--duration", "1", "--json", "-"])
        .current_dir(&d)
        .output()
        .expect("runs");
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["scene"], "ch4_smooth");
    let o = Command::new(env!("CARGO_BIN_EXE_nhsim")).args(["run", "ch4_smoooth"]).current_dir(&d).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("no shipped scene of that name") && stderr(&o).contains("ch4_smooth"),
        "{}",
        stderr(&o)
    );
}

#[cfg(feature = "app")]
#[test]
fn no_display_says_so_and_suggests_record() {
    let o = nhsim(&[]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("nhsim record"), "{}", stderr(&o));
}

/// `run --verify` (issue 17 §4): parry3d-f64 checks each chapter-6 mission's path against its
/// hills and spheres, independently of the planner; every sample is clear, the nearest one
/// agrees with the scenario's own clearance to the mesh's tessellation error, and the JSON
/// without `--verify` has no `verify` key. A family without a check exits 2 saying so.
#[test]
fn run_verify_checks_the_missions_with_parry() {
    for scene in ["ch6_auv_single_obstacle", "ch6_auv_multi_obstacle"] {
        let o = nhsim(&["run", scene, "--verify", "--json", "-"]);
        assert_eq!(o.status.code(), Some(0), "{scene}: {}", stderr(&o));
        let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let v = &j["verify"];
        assert_eq!(v["not_clear"], 0, "{scene}: {v}");
        assert_eq!(v["samples"].as_u64(), j["steps"].as_u64().map(|s| s + 1), "{scene}: {v}");
        let (d, own, tess) = (
            v["min_distance"].as_f64().unwrap(),
            j["min_clearance"].as_f64().unwrap(),
            v["tessellation_error"].as_f64().unwrap(),
        );
        assert!(d > 0.0 && (d - own).abs() <= tess + 0.01, "{scene}: parry {d} against {own} (tessellation {tess})");
        let plain = nhsim(&["run", scene, "--json", "-"]);
        let p: serde_json::Value = serde_json::from_slice(&plain.stdout).unwrap();
        assert!(p.get("verify").is_none(), "{scene}");
    }
    let o = nhsim(&["run", "ch4_smooth", "--verify"]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(err.contains("--verify") && err.contains("ch4_smooth") && err.trim().lines().count() == 1, "{err}");
}

/// `run --verify` on the chapter-7 formations: parry's clearance of every recorded UAV position
/// equals the least of the scenario's recorded clearance column (same samples, independent
/// code) and is no less than the per-step minimum the results report; nothing is inside an
/// obstacle.
#[test]
fn run_verify_checks_the_formations_with_parry() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes/ch7_uav_moving_obstacle.toml");
    let l = nhsim::scene::load_file(&path, &[]).unwrap();
    let v = l.scenario.verify().expect("formations have a check").unwrap();
    let column = l.scenario.run().signal("formation.min_obstacle_clearance").expect("clearance column");
    let least = column.values.iter().copied().fold(f64::INFINITY, f64::min);
    assert_eq!(v.not_clear, 0, "{v:?}");
    assert!((v.min_distance - least).abs() < 1e-9, "parry {} against the column's {least}", v.min_distance);
    let o = nhsim(&["run", "ch7_uav_moving_obstacle", "--verify", "--json", "-"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let per_step = j["min_obstacle_clearance"].as_f64().unwrap();
    assert!(j["verify"]["min_distance"].as_f64().unwrap() >= per_step - 1e-12, "{j}");
}

/// `run --verify` on the chapter-7 search: parry's distance of every recorded UAV position to
/// the polygons of Table 7.3, less r, equals the scenario's own least clearance (same samples,
/// independent code), every sample of every UAV is checked and none is inside an envelope.
#[test]
fn run_verify_checks_the_search_with_parry() {
    let o = nhsim(&["run", "ch7_uav_search", "--verify", "--json", "-"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let v = &j["verify"];
    assert_eq!(v["not_clear"], 0, "{v}");
    let uavs = j["uav_count"].as_u64().unwrap();
    assert_eq!(v["samples"].as_u64(), j["steps"].as_u64().map(|s| uavs * (s + 1)), "{v}");
    let (d, own) = (v["min_distance"].as_f64().unwrap(), j["min_obstacle_clearance"].as_f64().unwrap());
    assert!(d > 0.0 && (d - own).abs() < 1e-9, "parry {d} against the scenario's {own}");
}
