//! Chapter 1 on rigid-body physics (issue 17, §5): where the no-slip model holds and where it
//! breaks, measured on the shipped scenes.

use nhsim::scene::{load_file, LoadedScene};
use nhsim::sim::scenario::physics::car::CarPhysicsResults;
use nhsim::sim::scenario::physics::hopper::HopperPhysicsResults;
use nhsim::sim::scenario::physics::unicycle::UnicyclePhysicsResults;
use std::path::PathBuf;
use std::process::Command;

fn scene(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes").join(format!("{name}.toml"))
}

fn load(name: &str, set: &[&str]) -> LoadedScene {
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    load_file(&scene(name), &set).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn car_results(l: &LoadedScene) -> CarPhysicsResults {
    l.scenario.results().car_physics().cloned().expect("car_physics results")
}

/// Dry ground (μ = 0.9) at the shipped speed: the car stays within 1 % of the path length of
/// its kinematic ghost, and its sustained lateral slip stays under 1 cm/s on both axles.
#[test]
fn on_dry_ground_the_car_follows_its_ghost() {
    let l = load("ch1_car_physics_parking", &["lanes=[{label=\"dry\",mu=0.9}]"]);
    let r = car_results(&l);
    let (err, path) = (r.max_model_error["dry"], r.path_length["dry"]);
    assert!(path > 20.0, "the manoeuvre drives {path} m");
    assert!(err < 0.01 * path, "model error {err} m over a {path} m path");
    let s = r.max_lateral_slip["dry"];
    assert!(s.rear < 0.01 && s.front < 0.01, "{s:?}");
    assert!(r.final_error["dry"] < 0.05, "{}", r.final_error["dry"]);
}

/// On ice (μ = 0.05), or on dry ground at four times the speed, the same inputs make the wheels
/// slide: slip beyond 0.1 m/s and the car ends more than 0.3 m from the bay, while the ghost
/// (the no-slip model with the same inputs) parks.
#[test]
fn on_ice_or_at_four_times_the_speed_the_model_breaks() {
    let l = load("ch1_car_physics_parking", &["lanes=[{label=\"ice\",mu=0.05}]"]);
    let r = car_results(&l);
    let s = r.max_lateral_slip["ice"];
    assert!(s.rear.max(s.front) > 0.1, "{s:?}");
    assert!(r.final_error["ice"] > 0.3, "{}", r.final_error["ice"]);
    assert!(r.final_error_kinematic["ice"] < 0.05, "{}", r.final_error_kinematic["ice"]);

    let l = load("ch1_car_physics_parking", &["lanes=[{label=\"dry\",mu=0.9}]", "speed_scale=4"]);
    let r = car_results(&l);
    let s = r.max_lateral_slip["dry"];
    assert!(s.rear.max(s.front) > 0.1, "{s:?}");
    assert!(r.final_error["dry"] > 0.3, "{}", r.final_error["dry"]);
}

fn unicycle_results(l: &LoadedScene) -> UnicyclePhysicsResults {
    l.scenario.results().unicycle_physics().cloned().expect("unicycle_physics results")
}

/// The differential drive under chapter 4's smooth stabiliser from Fig. 4.1's state, on dry
/// ground: it parks with its ghost (the same law on (1.2.1)) within 1 % of the path, its axle
/// slides sideways under 1 cm/s, and it ends within 1 cm of the origin.
#[test]
fn on_dry_ground_the_differential_drive_parks_with_its_ghost() {
    let l = load("ch1_unicycle_physics", &["lanes=[{label=\"dry\",mu=0.9}]"]);
    let r = unicycle_results(&l);
    let (err, path) = (r.max_model_error["dry"], r.path_length["dry"]);
    assert!(path > 0.25, "the manoeuvre drives {path} m");
    assert!(err < 0.01 * path, "model error {err} m over a {path} m path");
    assert!(r.max_lateral_slip["dry"] < 0.01, "{}", r.max_lateral_slip["dry"]);
    assert!(r.final_error["dry"] < 0.01 && r.final_error_kinematic["dry"] < 0.01, "{r:?}");
}

/// Half a metre sideways on ice: the wheels slide (beyond 0.1 m/s) and the robot ends more than
/// 0.3 m from the origin, where its kinematic ghost parks.
#[test]
fn on_ice_the_differential_drive_leaves_its_model() {
    let l = load("ch1_unicycle_physics", &["lanes=[{label=\"ice\",mu=0.05}]", "start=[0,0.5,0]"]);
    let r = unicycle_results(&l);
    assert!(r.max_lateral_slip["ice"] > 0.1, "{}", r.max_lateral_slip["ice"]);
    assert!(r.final_error["ice"] > 0.3, "{}", r.final_error["ice"]);
    assert!(r.final_error_kinematic["ice"] < 0.01, "{}", r.final_error_kinematic["ice"]);
}

/// Rapier without its `parallel` feature: the same scene gives the same CSV bit for bit.
#[test]
fn physics_runs_are_bit_identical() {
    let csv = |l: &LoadedScene| {
        let mut b = Vec::new();
        l.scenario.run().write_csv(&mut b).unwrap();
        b
    };
    let set = ["lanes=[{label=\"wet\",mu=0.5}]", "sim.duration=8"];
    let (a, b) = (load("ch1_car_physics_parking", &set), load("ch1_car_physics_parking", &set));
    assert!(csv(&a) == csv(&b), "two runs of one scene differ");
}

/// Bad physical input exits 2 with one line naming the field (and the `--set` argument blamed).
#[test]
fn bad_physics_input_names_the_field() {
    let parking = "scenes/ch1_car_physics_parking.toml";
    let saturated = "scenes/ch1_car_physics_saturated.toml";
    let unicycle = "scenes/ch1_unicycle_physics.toml";
    let hopper = "scenes/ch1_hopper_physics.toml";
    for (scene, sets, field) in [
        (parking, &["lanes.0.mu=-0.1"][..], "lanes.0.mu"),
        (parking, &["ground.mu=-1"], "ground.mu"),
        (parking, &["car_body.mass=0"], "car_body.mass"),
        (parking, &["car_body.wheel_radius=0"], "car_body.wheel_radius"),
        (parking, &["ground.slope=1.5708"], "ground.slope"),
        (parking, &["car_body.wheel_radius=2"], "car_body.wheel_radius"),
        (parking, &["speed_scale=1e-9"], "speed_scale"),
        (parking, &["car.start=[1e4,0,0,0]"], "car.start.0"),
        (parking, &["car.goal=[0,2.5,0,1.2]"], "car.goal.3"),
        (parking, &["car.goal=[0,2.5,1.5707963267948966,0]"], "car.goal"),
        (parking, &["sim.dt=0.0005", "sim.duration=3600"], "sim.duration"),
        (saturated, &["saturated.epsilon=[0.5,0.1,0.2]"], "saturated.epsilon"),
        (saturated, &["saturated.k=-1"], "saturated.k"),
        (unicycle, &["robot.cg_ahead=0.5"], "robot.cg_ahead"),
        (unicycle, &["robot.mass=0"], "robot.mass"),
        (unicycle, &["lanes.1.mu=-1"], "lanes.1.mu"),
        (unicycle, &["controller.beta=2"], "controller.beta"),
        (unicycle, &["controller.q2=[1,1,1]"], "controller.q2"),
        (unicycle, &["start=[0,0,1.5707963267948966]"], "start.2"),
        (hopper, &["hopper.body_mass=0"], "hopper.body_mass"),
        (hopper, &["hopper.foot_mass=-1"], "hopper.foot_mass"),
        (hopper, &["hopper.upper_leg=0.01"], "hopper.upper_leg"),
        (hopper, &["start=[0,-0.1,1.3]"], "start.1"),
        (hopper, &["stroke.hip_swing=0"], "stroke.hip_swing"),
        (hopper, &["stroke.hip_rate=0"], "stroke.hip_rate"),
    ] {
        let mut args = vec!["run", scene];
        for s in sets {
            args.extend(["--set", s]);
        }
        let o = Command::new(env!("CARGO_BIN_EXE_nhsim"))
            .args(&args)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .expect("nhsim runs");
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{sets:?}: {err}");
        assert!(err.contains(field) && sets.iter().any(|s| err.contains(s)), "{sets:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
    }
}

/// The hopper in flight (1.2.3): the shipped shape loops turn the robot as (1.2.3) predicts
/// along the shape path taken, within 1 %, and its angular momentum about the centre of mass
/// drifts under 1e-6 of the body's spin over all four loops (issue 17), at the shipped 2 ms step
/// and at twice it (rapier's unbiased pass, the drift's cause, is off: see
/// `sim::physics::hopper::HopperSolver`).
#[test]
fn the_hopper_turns_as_1_2_3_says_and_keeps_its_momentum() {
    let l = load("ch1_hopper_physics", &[]);
    let r: HopperPhysicsResults = l.scenario.results().hopper_physics().cloned().expect("hopper_physics results");
    assert!(r.net_rotation_kinematic.abs() > 0.3, "{r:?}");
    assert!((r.net_rotation - r.net_rotation_kinematic).abs() < 0.01 * r.net_rotation_kinematic.abs(), "{r:?}");
    assert!(r.max_model_error < 0.01 * r.net_rotation_kinematic.abs(), "{r:?}");
    assert!(r.angular_momentum_drift_relative < 1e-6, "{r:?}");
    let coarse = load("ch1_hopper_physics", &["sim.dt=0.004"]);
    let c = coarse.scenario.results().hopper_physics().cloned().expect("hopper_physics results");
    assert!(c.angular_momentum_drift_relative < 1e-6, "{c:?}");
    assert!((c.net_rotation - c.net_rotation_kinematic).abs() < 0.01 * c.net_rotation_kinematic.abs(), "{c:?}");
}
