//! The hostile-input suite of issue 16 (inputs): every command either succeeds or exits 2 (bad
//! input) or 1 with one line on stderr, never panics, never hangs (each case has a deadline) and
//! never takes more than 1 GiB (each case runs under an address-space limit of 1 GiB).
//!
//! The output side (special files, symlinks, concurrent writers, disk full, signals) is
//! `tests/hostile_outputs.rs`.

use std::io::Read;
use std::os::unix::process::CommandExt;
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// What a bounded run of nhsim gave.
struct Outcome {
    code: Option<i32>,
    stderr: String,
    elapsed: Duration,
}

/// Runs nhsim with `args` under a 1 GiB address-space limit, killing it after `deadline`.
fn nhsim_bounded(args: &[&str], deadline: Duration) -> Outcome {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_nhsim"));
    cmd.args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    // SAFETY: setrlimit is async-signal-safe; the closure allocates nothing.
    unsafe {
        cmd.pre_exec(|| {
            let limit = libc::rlimit { rlim_cur: 1 << 30, rlim_max: 1 << 30 };
            if libc::setrlimit(libc::RLIMIT_AS, &limit) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    let start = Instant::now();
    let mut child = cmd.spawn().expect("nhsim starts");
    let code = loop {
        if let Some(status) = child.try_wait().expect("waitable") {
            break status.code();
        }
        if start.elapsed() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            panic!("nhsim {args:?} still ran after {deadline:?}: a hang");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let mut stderr = String::new();
    child.stderr.take().expect("piped").read_to_string(&mut stderr).expect("utf-8 stderr");
    Outcome { code, stderr, elapsed: start.elapsed() }
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("nhsim-hostile-in-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// Exit 2, one line naming `needle`, no panic.
fn assert_bad_input(o: &Outcome, needle: &str) {
    assert_eq!(o.code, Some(2), "{}", o.stderr);
    assert!(!o.stderr.contains("panicked"), "{}", o.stderr);
    assert_eq!(o.stderr.trim().lines().count(), 1, "one line: {}", o.stderr);
    assert!(o.stderr.starts_with("nhsim: "), "{}", o.stderr);
    assert!(o.stderr.contains(needle), "expected `{needle}` in: {}", o.stderr);
}

const SECONDS_30: Duration = Duration::from_secs(30);

#[test]
fn a_device_as_scene_file_is_refused_at_once() {
    let o = nhsim_bounded(&["run", "/dev/zero"], SECONDS_30);
    assert_bad_input(&o, "not a regular file");
    assert!(o.elapsed < Duration::from_secs(5), "{:?}", o.elapsed);
}

#[test]
fn a_fifo_without_a_writer_does_not_block() {
    let d = tmp("fifo");
    let fifo = d.join("scene.toml");
    let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
    // SAFETY: a valid NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0, "mkfifo");
    let o = nhsim_bounded(&["run", fifo.to_str().unwrap()], SECONDS_30);
    assert_bad_input(&o, "not a regular file");
    let o = nhsim_bounded(&["run", d.to_str().unwrap()], SECONDS_30);
    assert_bad_input(&o, "a directory");
}

#[test]
fn an_oversized_scene_file_is_refused_unread() {
    let d = tmp("big");
    let big = d.join("big.toml");
    std::fs::write(&big, vec![b'#'; 5 << 20]).unwrap();
    let o = nhsim_bounded(&["run", big.to_str().unwrap()], SECONDS_30);
    assert_bad_input(&o, "larger than 4 MiB");
}

/// A 2 MB scene whose `initial_state` has a million entries is refused by its length, in well
/// under a second of work per megabyte and within the memory limit (it took 22 s and 4.2 GB).
#[test]
fn a_million_entry_array_is_refused_by_its_length() {
    let d = tmp("array");
    let path = d.join("huge.toml");
    let text = format!(
        "scenario = \"smooth_stabiliser\"\ninitial_state = [{}]\n[sim]\ndt = 0.001\nduration = 1.0\n",
        vec!["0"; 1_000_000].join(",")
    );
    std::fs::write(&path, text).unwrap();
    let o = nhsim_bounded(&["run", path.to_str().unwrap()], SECONDS_30);
    assert_bad_input(&o, "field `initial_state`: expected at most 10000 entries, got 1000000");
    assert!(o.stderr.contains("huge.toml:2:1"), "{}", o.stderr);
    assert!(o.stderr.len() < 300, "{}", o.stderr);
}

/// A huge value is echoed short: 1e300, not 301 digits.
#[test]
fn errors_echo_values_short() {
    let o = nhsim_bounded(&["run", "ch2_lie_bracket", "--set", "lie_bracket.epsilon=1e300"], SECONDS_30);
    assert_bad_input(&o, "got 1e300");
    assert!(o.stderr.len() < 300, "{}", o.stderr);
}

/// One step budget for every family (issue 16 §3): a chapter-6 step of 1e-12 s was accepted and
/// allocated without limit (6–8 GB); it is refused up front, by its field, as the other families'.
#[test]
fn every_family_refuses_a_horizon_of_more_than_ten_million_steps() {
    for (scene, set, field) in [
        ("ch6_auv_single_obstacle", "mission.dt=1e-12", "field `mission.dt`"),
        ("ch6_auv_tracking", "mission.dt=1e-12", "field `mission.dt`"),
        ("ch4_smooth", "sim.dt=1e-9", "field `sim.dt`"),
        ("ch7_uav_search", "sim.dt=1e-9", "field `sim.dt`"),
        ("ch7_uav_formation_triangle", "sim.dt=1e-9", "field `sim.dt`"),
    ] {
        let o = nhsim_bounded(&["run", scene, "--set", set], SECONDS_30);
        assert_bad_input(&o, field);
        assert!(o.stderr.contains("at most 10^7 steps"), "{scene}: {}", o.stderr);
        assert!(o.stderr.contains(&format!("--set {set}")), "names the --set argument: {}", o.stderr);
        assert!(o.elapsed < Duration::from_secs(10), "{scene}: {:?}", o.elapsed);
    }
    // A horizon that is too long is blamed on the horizon, not on the step (it blamed sim.dt).
    let o = nhsim_bounded(&["run", "ch7_uav_patrol", "--set", "sim.duration=1e12"], SECONDS_30);
    assert_bad_input(&o, "field `sim.duration`");
    let o = nhsim_bounded(&["run", "ch4_smooth", "--set", "sim.duration=1e5"], SECONDS_30);
    assert_bad_input(&o, "field `sim.duration`");
}

/// What a run records is bounded too (2·10^7 values): 10^7 steps of the three Lie-bracket vehicles
/// would have recorded 1.7·10^8 numbers (1.4 GB).
#[test]
fn runs_that_would_record_more_than_twenty_million_values_are_refused() {
    let o = nhsim_bounded(&["run", "ch2_lie_bracket", "--set", "sim.dt=1e-6"], SECONDS_30);
    assert_bad_input(&o, "at most 2·10^7 recorded values");
    let o = nhsim_bounded(&["run", "ch4_compare", "--set", "sim.dt=1e-5"], SECONDS_30);
    assert_bad_input(&o, "at most 2·10^7 recorded values");
    // Repeated cycles of a flow time below one step hung (2·10^9 cycles of 8 s / 4 ns).
    let o = nhsim_bounded(&["run", "ch2_lie_bracket", "--set", "lie_bracket.epsilon=1e-9"], SECONDS_30);
    assert_bad_input(&o, "field `lie_bracket.epsilon`: expected a flow time of at least one step");
}

/// Chapter 7 hung (> 120 s) on a hair-thin substep bound and on points at 1e300 miles: the
/// substep bound has a floor and every map point a range (the substeps themselves are counted
/// against the step budget in the core, `formation_flight_stops_at_its_substep_budget`).
#[test]
fn chapter_7_points_off_the_map_and_thin_substeps_are_refused() {
    for (scene, set, field) in [
        ("ch7_uav_formation_triangle", "groups.team.max_turn=1e-9", "field `groups.team.max_turn`"),
        ("ch7_uav_formation_triangle", "groups.team.starts.0=[1e300,1e300,0.0]", "field `groups.team.starts.0`"),
        ("ch7_uav_patrol", "groups.a.circle_centre=[1e300,1e300]", "field `groups.a.circle_centre`"),
        ("ch7_uav_formation_two_column", "groups.team.waypoints.1=[1e300,3.0]", "field `groups.team.waypoints.1`"),
        ("ch7_uav_search", "search.targets.0=[1e300,0.0]", "field `search.targets.0`"),
    ] {
        let o = nhsim_bounded(&["run", scene, "--set", set], SECONDS_30);
        assert_bad_input(&o, field);
        assert!(o.elapsed < Duration::from_secs(10), "{scene} {set}: {:?}", o.elapsed);
    }
    // A start far out but on the map flies (the law brings it in).
    let o = nhsim_bounded(
        &["run", "ch7_uav_formation_triangle", "--set", "groups.team.starts.0=[1e5,1e5,0.0]"],
        SECONDS_30,
    );
    assert_eq!(o.code, Some(0), "{}", o.stderr);
}

/// Physically impossible starts were accepted with nonsense results (issue 16 §7).
#[test]
fn impossible_starts_are_refused_by_their_field() {
    for (scene, set, field) in [
        // Below the seabed (the seabed is at 100 m; the run reached 159.8 m).
        ("ch6_auv_tracking", "tracking.start.pose.z=150", "field `tracking.start.pose.z`"),
        ("ch6_auv_single_obstacle", "start.pose.z=-5", "field `start.pose.z`"),
        // Inside the hill (its peak is at (50, 50, 25)).
        ("ch6_auv_single_obstacle", "goal.pose={x=50.0,y=50.0,z=40.0,phi=0.0,theta=0.0,psi=0.0}", "field `goal.pose`"),
        // A moving obstacle on a UAV's start (the clearance was −1.45).
        (
            "ch7_uav_moving_obstacle",
            "groups.team.moving_obstacles.0={x=4.0,y=26.0,vx=0.0,vy=-0.06,radius=1.2}",
            "field `groups.team.moving_obstacles.0`",
        ),
        // Range sensing that does not reach the repulsion's range.
        ("ch7_uav_patrol", "groups.a.sensing_range=0.5", "field `groups.a.sensing_range`"),
    ] {
        let o = nhsim_bounded(&["run", scene, "--set", set], SECONDS_30);
        assert_bad_input(&o, field);
    }
}

/// Chapter-6 errors name the field by its scene path, with the file's line and column (they said
/// `hills.0.m` for `obstacles.0.m`, `dt` for `mission.dt`, with no position).
#[test]
fn chapter_6_errors_name_the_scene_path_and_its_line() {
    let d = tmp("ch6");
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/ch6_auv_single_obstacle.toml"))
        .expect("the shipped scene");
    let bad = text.replacen("m = ", "m = -", 1);
    assert_ne!(bad, text, "the scene has a hill's m");
    let path = d.join("bad_hill.toml");
    std::fs::write(&path, &bad).unwrap();
    let line = bad.lines().position(|l| l.trim_start().starts_with("m = -")).expect("the edited line") + 1;
    let o = nhsim_bounded(&["run", path.to_str().unwrap()], SECONDS_30);
    assert_bad_input(&o, "field `obstacles.0.m`");
    assert!(o.stderr.contains(&format!("bad_hill.toml:{line}:")), "file:line:col: {}", o.stderr);
    let o = nhsim_bounded(&["run", "ch6_auv_single_obstacle", "--set", "mission.dt=0.3"], SECONDS_30);
    assert_bad_input(&o, "--set mission.dt=0.3: field `mission.dt`");
    let o = nhsim_bounded(&["run", "ch6_auv_tracking", "--set", "tracking.vehicle.mass=-1"], SECONDS_30);
    assert_bad_input(&o, "field `tracking.vehicle.mass`");
}

/// A run that fails (no solution, divergence) says so against the scene, not under a field
/// called `scenario`.
#[test]
fn a_failed_run_is_reported_as_a_run_failure() {
    let o = nhsim_bounded(&["run", "ch4_smooth", "--set", "controller.r2=1e-300"], SECONDS_30);
    assert_bad_input(&o, "the run failed: no solution");
    assert!(!o.stderr.contains("field `scenario`"), "{}", o.stderr);
}

/// clap's errors are one line (they ran to 3–7), and a negative number is a value, not a flag.
#[test]
fn command_line_errors_are_one_line() {
    let o = nhsim_bounded(&["run", "ch2_lie_bracket", "--bogus"], SECONDS_30);
    assert_bad_input(&o, "unexpected argument '--bogus'");
    assert!(o.stderr.contains("usage: nhsim run"), "{}", o.stderr);
    let o = nhsim_bounded(&["run"], SECONDS_30);
    assert_bad_input(&o, "<SCENE>");
    let o = nhsim_bounded(&["record", "ch2_lie_bracket", "--out", "/nonexistent/x", "--fps", "-1"], SECONDS_30);
    assert_bad_input(&o, "--fps: expected a positive number, got -1");
    let o = nhsim_bounded(&["run", "ch2_lie_bracket", "--duration", "-3"], SECONDS_30);
    assert_bad_input(&o, "--duration: expected a positive number, got -3");
}

/// A chapter-6 replan that finds no plan tries every candidate against every sampled row: its
/// work is bounded up front (10^7 contours of 3600 angles of 10^6 samples were accepted).
#[test]
fn the_auv_planner_search_is_bounded() {
    let o = nhsim_bounded(
        &[
            "run",
            "ch6_auv_multi_obstacle",
            "--set",
            "mission.plan.max_rings=10000000",
            "--set",
            "mission.plan.angle_steps=3600",
        ],
        SECONDS_30,
    );
    assert_bad_input(&o, "field `mission.plan.max_rings`");
    let o = nhsim_bounded(&["run", "ch6_auv_multi_obstacle", "--set", "mission.plan.samples=1000000"], SECONDS_30);
    assert_bad_input(&o, "field `mission.plan.samples`");
    let o = nhsim_bounded(
        &[
            "run",
            "ch6_auv_multi_obstacle",
            "--set",
            "mission.plan.max_rings=50000",
            "--set",
            "mission.plan.samples=10000",
        ],
        SECONDS_30,
    );
    assert_bad_input(&o, "at most 10^11 row checks");
}

/// A chapter-4 start with z(t0) = 0 (x2 = x3 = 0) has no cost of Theorem 4: the run panicked on
/// the J1, J2 columns' length; it runs, without them.
#[test]
fn a_chapter_4_start_with_z_zero_runs() {
    for set in ["initial_state.2=0", "initial_state=[1.0,0.0,0.0]"] {
        let o = nhsim_bounded(&["run", "ch4_smooth", "--set", set], SECONDS_30);
        assert_eq!(o.code, Some(0), "{set}: {}", o.stderr);
        assert!(!o.stderr.contains("panicked"), "{}", o.stderr);
    }
}
