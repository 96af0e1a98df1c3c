//! The UAV's imperfections of issue 18 in the formation of section 7.3 (noisy range and bearing
//! sensing, a speed-loop gain off the law's model, lagged and rate-limited inputs) and the
//! section-7.2 planner under the turn-rate limit: off they are the text bit for bit, seeded, and
//! where a published guarantee fails under them the test measures it.

use nhsim::scene::{load_file, LoadedScene};
use nhsim::sim::scenario::uav::results::UavFormationResults;
use nhsim::sim::scenario::Results;
use std::path::PathBuf;

fn load(name: &str, set: &[&str]) -> LoadedScene {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes").join(name);
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    load_file(&path, &set).unwrap_or_else(|e| panic!("{name} {set:?}: {e}"))
}

fn formation(s: &LoadedScene) -> UavFormationResults {
    match s.scenario.results() {
        Results::UavFormation(r) => r,
        other => panic!("not a formation scene: {other:?}"),
    }
}

fn csv_of(s: &LoadedScene) -> Vec<u8> {
    let mut b = Vec::new();
    s.scenario.run().write_csv(&mut b).unwrap();
    b
}

const TRIANGLE: &str = "ch7_uav_formation_triangle.toml";

/// Sensing noise off (σ = 0, no bias) is the text's flight bit for bit, and so is a loop gain
/// of exactly the model's; the same seed gives the same noisy flight, another seed another; the
/// JSON names the seed, and the view says the noise is on.
#[test]
fn uav_sensing_noise_is_seeded_and_silent_noise_is_the_ideal_flight() {
    let ideal = load(TRIANGLE, &[]);
    let silent = load(TRIANGLE, &["groups.team.noise.range_sigma=0.0", "groups.team.noise.bearing_sigma=0.0"]);
    assert_eq!(csv_of(&ideal), csv_of(&silent));
    let exact = load(TRIANGLE, &["groups.team.parameter_error.speed_gain=0.0"]);
    assert_eq!(csv_of(&ideal), csv_of(&exact));
    let noisy = load(TRIANGLE, &["groups.team.noise.seed=1"]);
    let again = load(TRIANGLE, &["groups.team.noise.seed=1"]);
    let other = load(TRIANGLE, &["groups.team.noise.seed=2"]);
    assert_eq!(csv_of(&noisy), csv_of(&again));
    assert_ne!(csv_of(&noisy), csv_of(&other));
    assert_ne!(csv_of(&noisy), csv_of(&ideal));
    assert_eq!(formation(&ideal).noise_seed, None);
    assert_eq!(formation(&other).noise_seed, Some(2));
    let mut l = nhsim::sim::draw::DrawList::default();
    noisy.scenario.draw(10.0, &mut l);
    assert!(l.labels.iter().any(|x| x.text.contains("sensing noise")), "the view says the noise is on");
    ideal.scenario.draw(10.0, &mut l);
    assert!(!l.labels.iter().any(|x| x.text.contains("sensing noise")));
}

/// Under modest sensing noise (σ 0.02 mi in range, 1° in bearing) the formation error no
/// longer goes to zero (ideal 2.2e-4 mi) but stays in a neighbourhood of the slots (measured
/// 7.7e-3 mi; the test states 0.1 mi), and the UAVs stay apart (0.81 mi); ten times the noise,
/// ten times the floor (7.8e-2 mi).
#[test]
fn noisy_sensing_leaves_the_formation_in_a_neighbourhood_of_its_slots() {
    let ideal = formation(&load(TRIANGLE, &[]));
    let modest = formation(&load(TRIANGLE, &["groups.team.noise.seed=1"]));
    let strong =
        formation(&load(TRIANGLE, &["groups.team.noise.range_sigma=0.2", "groups.team.noise.bearing_sigma=0.175"]));
    eprintln!(
        "final error: ideal {:.2e}, σ 0.02 mi/1° {:.3e}, σ 0.2 mi/10° {:.3e} mi; separations {:.3} {:.3}",
        ideal.formation_error.final_,
        modest.formation_error.final_,
        strong.formation_error.final_,
        modest.min_separation,
        strong.min_separation
    );
    assert!(modest.formation_error.final_ > 10.0 * ideal.formation_error.final_, "{modest:?}");
    assert!(modest.formation_error.final_ < 0.1, "{modest:?}");
    assert!(strong.formation_error.final_ > 2.0 * modest.formation_error.final_, "{strong:?}");
    assert!(modest.min_separation > 2.0 * modest.uav_radius, "{modest:?}");
}

/// A speed loop off the law's model: the plant flies (1 + g) v, so (7.3.4) gains g v e_θ and the
/// error settles to an offset instead of zero that grows with |g| (measured 0.012, 0.021 and
/// 0.032 mi for g = +10 %, +20 %, −20 %; ideal 2.2e-4).
#[test]
fn a_speed_loop_gain_off_the_model_leaves_an_offset() {
    let ideal = formation(&load(TRIANGLE, &[]));
    let fly = |g: &str| formation(&load(TRIANGLE, &[&format!("groups.team.parameter_error.speed_gain={g}")]));
    let (a, b, c) = (fly("0.1"), fly("0.2"), fly("-0.2"));
    eprintln!(
        "final error: ideal {:.2e}, +10 % {:.3e}, +20 % {:.3e}, −20 % {:.3e} mi",
        ideal.formation_error.final_, a.formation_error.final_, b.formation_error.final_, c.formation_error.final_
    );
    assert!(b.formation_error.final_ > a.formation_error.final_, "{a:?} {b:?}");
    assert!(b.formation_error.final_ > 10.0 * ideal.formation_error.final_);
    assert!(c.formation_error.final_ > 10.0 * ideal.formation_error.final_);
}

/// Lagged inputs (issue 18, neglected dynamics): no lag and no rate limit is the text's law
/// sampled at dt and held, close to the continuous one (6.6e-4 against 2.2e-4 mi), and a 0.3 s
/// lag of ω still converges (7.4e-4 mi); but the speed loop breaks the convergence (7.3.4)
/// proves: the law's v = cos θ γ1 + sin θ γ2 jumps each period as the sensing switches among
/// S1–S3, and a 0.5 s lag of v it does not know of leaves the formation 5.5 mi off its slots;
/// the default autopilot (2 s on v, 0.3 s and 1 rad/s² on ω) loses it (110 mi).
#[test]
fn a_lagged_speed_loop_breaks_the_formation_a_lagged_turn_loop_does_not() {
    let ideal = formation(&load(TRIANGLE, &[]));
    let fly = |set: &[&str]| formation(&load(TRIANGLE, set));
    let none = [
        "groups.team.actuators.speed.tau=0.0",
        "groups.team.actuators.turn.tau=0.0",
        "groups.team.actuators.turn.rate=0.0",
    ];
    let cases: [(&str, Vec<&str>); 4] = [
        ("held", none.to_vec()),
        (
            "ω lag 0.3 s",
            vec![
                "groups.team.actuators.speed.tau=0.0",
                "groups.team.actuators.turn.tau=0.3",
                "groups.team.actuators.turn.rate=0.0",
            ],
        ),
        (
            "v lag 0.5 s",
            vec![
                "groups.team.actuators.speed.tau=0.5",
                "groups.team.actuators.turn.tau=0.05",
                "groups.team.actuators.turn.rate=0.0",
            ],
        ),
        ("default", vec!["groups.team.actuators.speed.tau=2.0"]),
    ];
    let r: Vec<UavFormationResults> = cases.iter().map(|(_, set)| fly(set)).collect();
    for ((what, _), r) in cases.iter().zip(&r) {
        eprintln!(
            "{what}: final error {:.3e} mi, max {:.3} mi, min separation {:.3} mi",
            r.formation_error.final_, r.formation_error.max, r.min_separation
        );
    }
    eprintln!("ideal {:.2e}", ideal.formation_error.final_);
    assert!(r[0].formation_error.final_ < 1e-3, "{:?}", r[0]);
    assert!(r[1].formation_error.final_ < 1e-2, "{:?}", r[1]);
    assert!(r[2].formation_error.final_ > 1.0, "{:?}", r[2]);
    assert!(r[3].formation_error.final_ > 1.0, "{:?}", r[3]);
}

/// The chapter-8 scenes explain themselves (issue 18): the AUV's caption speaks of the vortex,
/// the EKF's 3σ region and the NEES, the formation's of the dashed lost links and the wind; the
/// published ideal scenes keep the generic chapter-6 and chapter-7 text.
#[test]
fn the_chapter_8_scenes_have_their_own_explanations() {
    let caption = |name: &str| load(name, &[]).scenario.explanation().expect("explains itself").caption;
    let auv = caption("ch8_auv_current_ekf.toml");
    for word in ["vortex", "Kalman", "3σ", "NEES", "What to look for"] {
        assert!(auv.contains(word), "{word}: {auv}");
    }
    let team = caption("ch8_uav_formation_lossy_wind.toml");
    for word in ["dashed", "wind", "0.3", "What to look for"] {
        assert!(team.contains(word), "{word}: {team}");
    }
    let ideal_auv = caption("ch6_auv_tracking.toml");
    assert!(ideal_auv.starts_with("An underwater vehicle crosses") && !ideal_auv.contains("Kalman"), "{ideal_auv}");
    let ideal_team = caption(TRIANGLE);
    assert!(ideal_team.starts_with("6 UAVs fly in formation") && !ideal_team.contains("dashed"), "{ideal_team}");
    // Switched on with --set, the ideal scene explains the imperfection too.
    let noisy = load(TRIANGLE, &["groups.team.noise.seed=1"]).scenario.explanation().unwrap().caption;
    assert!(noisy.contains("range and bearing"), "{noisy}");
}

/// The search mission's planner (section 7.2) under a turn-rate limit, switched on with `--set`:
/// the JSON reports `feasible` with its margin (absent without limits); a tight limit leaves
/// plans beyond it, each marked and labelled on the map with the margin, a loose one none; in
/// between, legs are stretched in time to fit it.
#[test]
fn the_search_planner_reports_and_shows_plans_beyond_the_turn_limit() {
    let search = |s: &LoadedScene| match s.scenario.results() {
        Results::UavSearch(r) => r,
        other => panic!("not the search: {other:?}"),
    };
    let name = "ch7_uav_search.toml";
    let ideal = load(name, &[]);
    assert_eq!(search(&ideal).feasible, None);
    let tight = load(name, &["search.avoid.limits.omega_max=0.002", "search.avoid.limits.v_min=0.0"]);
    let loose = load(name, &["search.avoid.limits.omega_max=10.0", "search.avoid.limits.v_min=0.0"]);
    let (t, l) = (search(&tight).feasible.expect("checked"), search(&loose).feasible.expect("checked"));
    eprintln!("tight {t:?}, loose {l:?}");
    assert!(!t.feasible && t.margin < 0.0 && t.infeasible > 0, "{t:?}");
    assert!(l.feasible && l.margin > 0.0 && l.infeasible == 0, "{l:?}");
    let mut d = nhsim::sim::draw::DrawList::default();
    tight.scenario.draw(2000.0, &mut d);
    assert!(d.labels.iter().any(|x| x.text.contains("no plan within the limits")), "the event is shown");
    loose.scenario.draw(2000.0, &mut d);
    assert!(!d.labels.iter().any(|x| x.text.contains("no plan within the limits")));
    assert_eq!(l.stretched, 0, "{l:?}");
    // Between the two, legs whose swerves turn too fast at their own time are flown slower
    // (`avoid.limits.max_stretch`), each labelled where it was planned; with the time fixed they
    // are not, and more plans are beyond the limit.
    let mid = ["search.avoid.limits.omega_max=0.01", "search.avoid.limits.v_min=0.0"];
    let slowed = load(name, &mid);
    let fixed = load(name, &[mid[0], mid[1], "search.avoid.limits.max_stretch=1"]);
    let (s, f) = (search(&slowed).feasible.expect("checked"), search(&fixed).feasible.expect("checked"));
    eprintln!("slowed {s:?}, fixed time {f:?}");
    assert!(s.stretched > 0 && f.stretched == 0, "{s:?} {f:?}");
    assert!(s.infeasible < f.infeasible, "{s:?} {f:?}");
    let mut d = nhsim::sim::draw::DrawList::default();
    slowed.scenario.draw(2000.0, &mut d);
    assert!(d.labels.iter().any(|x| x.text.contains("leg time ×")), "the stretch is shown");
    // One label per UAV at most (its latest event), so that they do not bury the map.
    let events = d.labels.iter().filter(|x| x.text.contains("the limits")).count();
    assert!(events >= 1 && events <= search(&slowed).uav_count, "{events} labels");
}

/// Chapter 8, challenge 1: under the aircraft limits of `ch8_uav_formation_limits` (v ∈ [0.05, 0.2]
/// mi/s, |ω| ≤ 0.1 rad/s) the collision avoidance of (7.3.9) fails, and the run says where and when;
/// the text's unlimited law on the same flight keeps every envelope clear. The reported breach is
/// checked against the obstacle's own motion (o_k(t) = o_k(0) + v_k t), not against the code that
/// found it.
#[test]
fn aircraft_limits_make_the_avoidance_fail_and_the_run_says_where() {
    let name = "ch8_uav_formation_limits.toml";
    let limited = load(name, &[]);
    let r = formation(&limited);
    let f = r.avoidance_failure.clone().expect("the avoidance fails under the limits");
    eprintln!("{f:?}, least clearance {}", r.min_obstacle_clearance);
    assert!(r.limit_violations.unwrap_or(0) > 0);
    assert!(r.min_obstacle_clearance < 0.0, "{}", r.min_obstacle_clearance);
    assert_eq!(f.group, "team");
    assert!(f.steps > 0 && f.depth > 0.0 && f.t > 0.0 && f.t < 900.0, "{f:?}");
    // The breach is real: UAV i at `at` is closer to obstacle k at time t than R_k + r.
    let text = std::fs::read_to_string(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes").join(name)).unwrap();
    let doc: toml::Table = toml::from_str(&text).unwrap();
    let movers = doc["groups"]["team"]["moving_obstacles"].as_array().unwrap();
    let k = f.obstacle.expect("an obstacle breach");
    let o = movers[k].as_table().unwrap();
    let g = |key: &str| o[key].as_float().unwrap();
    let c = [g("x") + g("vx") * f.t, g("y") + g("vy") * f.t];
    let clearance = ((f.at[0] - c[0]).powi(2) + (f.at[1] - c[1]).powi(2)).sqrt() - g("radius") - r.uav_radius;
    assert!((clearance + f.depth).abs() < 1e-9, "clearance {clearance} against depth {}", f.depth);
    // Shown: a label from its time on, a quantity.
    let mut d = nhsim::sim::draw::DrawList::default();
    limited.scenario.draw(f.t - 10.0, &mut d);
    assert!(!d.labels.iter().any(|l| l.text.contains("avoidance fails")));
    limited.scenario.draw(900.0, &mut d);
    assert!(d
        .labels
        .iter()
        .any(|l| l.text.contains("avoidance fails") && l.text.contains(&format!("UAV {}", f.uavs[0] + 1))));
    assert!(limited.scenario.quantities().iter().any(|q| q.name == "avoidance fails"));
    let caption = limited.scenario.explanation().unwrap().caption;
    for word in ["challenge 1", "never backward", "0.1 rad/s", "red ring"] {
        assert!(caption.contains(word), "{word}: {caption}");
    }
    // The text's law, unlimited, on the same flight: clear all the way, nothing reported.
    let text_law = load(name, &["groups.team.limits=false"]);
    let u = formation(&text_law);
    assert!(u.avoidance_failure.is_none() && u.min_obstacle_clearance > 0.0, "{u:?}");
    assert!(u.min_separation > 2.0 * u.uav_radius);
    // The published scenes never breach, so their outputs carry no such field.
    for s in [TRIANGLE, "ch7_uav_moving_obstacle.toml", "ch8_uav_formation_lossy_wind.toml"] {
        assert!(formation(&load(s, &[])).avoidance_failure.is_none(), "{s}");
    }
}

/// Chapter 8, challenge 3: in `ch8_uav_converging_obstacles` at least three of the four discs are
/// within the elastic layer's reach of the team at the same recorded instant; the text's law keeps
/// every envelope clear of them all, and under the aircraft limits it no longer does.
#[test]
fn several_obstacles_converge_at_once_and_limits_break_the_avoidance() {
    let name = "ch8_uav_converging_obstacles.toml";
    let s = load(name, &[]);
    let text = std::fs::read_to_string(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes").join(name)).unwrap();
    let doc: toml::Table = toml::from_str(&text).unwrap();
    let movers: Vec<[f64; 5]> = doc["groups"]["team"]["moving_obstacles"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| {
            let g = |k: &str| o[k].as_float().unwrap();
            [g("x"), g("y"), g("vx"), g("vy"), g("radius")]
        })
        .collect();
    assert!(movers.len() >= 3);
    let run = s.scenario.run();
    let sig = |n: &str| run.signal(n).unwrap_or_else(|| panic!("{n}")).values.clone();
    let xs: Vec<(Vec<f64>, Vec<f64>)> =
        (1..=6).map(|i| (sig(&format!("uav{i}.x")), sig(&format!("uav{i}.y")))).collect();
    let reach = 2.0 + 0.1; // elastic range + L, beyond the disc's radius
    let most_at_once = (0..run.t.len())
        .map(|j| {
            let t = run.t[j];
            movers
                .iter()
                .filter(|o| {
                    let c = [o[0] + o[2] * t, o[1] + o[3] * t];
                    xs.iter().any(|(x, y)| ((x[j] - c[0]).powi(2) + (y[j] - c[1]).powi(2)).sqrt() < o[4] + reach)
                })
                .count()
        })
        .max()
        .unwrap();
    assert!(most_at_once >= 3, "at most {most_at_once} discs near the team at once");
    let r = formation(&s);
    assert!(r.avoidance_failure.is_none() && r.min_obstacle_clearance > 0.0, "{r:?}");
    assert!(r.min_separation > 2.0 * r.uav_radius, "{}", r.min_separation);
    let limited = formation(&load(name, &["groups.team.limits=true"]));
    let f = limited.avoidance_failure.expect("fails under the limits");
    assert!(f.t > 200.0 && f.t < 400.0, "{f:?}");
    let caption = s.scenario.explanation().unwrap().caption;
    assert!(caption.contains("4 obstacles move in at once"), "{caption}");
    // Limits off in this scene: the caption says to switch them on, not off.
    assert!(caption.contains("limits on") && !caption.contains("limits off"), "{caption}");
}
