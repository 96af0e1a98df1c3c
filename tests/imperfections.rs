//! The robustness lab (issue 18, §5): the imperfections are off in the published scenes and switch
//! on with `--set`; the same seed gives the same run and another seed another; the AUV's
//! navigation EKF is consistent; the published controllers under modest imperfections stay in a
//! stated neighbourhood; and the cases where a guarantee fails are measured.

use nhsim::scene::{load_file, LoadedScene};
use nhsim::sim::robust::ekf::chi2_bounds;
use nhsim::sim::scenario::auv::AuvResults;
use nhsim::sim::scenario::Results;
use std::path::PathBuf;

fn scene(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes").join(name)
}

fn load(name: &str, set: &[&str]) -> LoadedScene {
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    load_file(&scene(name), &set).unwrap_or_else(|e| panic!("{name} {set:?}: {e}"))
}

fn auv(s: &LoadedScene) -> AuvResults {
    match s.scenario.results() {
        Results::Auv(r) => r,
        other => panic!("not an AUV scene: {other:?}"),
    }
}

fn signal<'a>(s: &'a LoadedScene, name: &str) -> &'a [f64] {
    &s.scenario.run().signal(name).unwrap_or_else(|| panic!("no signal {name}")).values
}

/// The AUV's filter under the conditions it assumes (a uniform current, its own model of the
/// vehicle): over 20 seeds the NEES averaged over the seeds at each step (Bar-Shalom, Li &
/// Kirubarajan 2001, §5.4.2: 20 × NEES ~ χ² with 20 × 6 degrees of freedom) lies within its
/// two-sided 95 % bounds on at least 95 % of the steps after the first second.
#[test]
fn the_auv_navigation_filter_is_consistent_over_20_seeds() {
    let seeds = 20;
    let mut sum: Vec<f64> = Vec::new();
    for seed in 1..=seeds {
        let s = load(
            "ch8_auv_current_ekf.toml",
            &["current.kind=\"uniform\"", &format!("noise.seed={seed}"), "noise.current_walk=0.0001"],
        );
        let nees = signal(&s, "nees");
        if sum.is_empty() {
            sum = vec![0.0; nees.len()];
        }
        for (a, b) in sum.iter_mut().zip(nees) {
            *a += b;
        }
    }
    let (lo, hi) = chi2_bounds(6 * seeds);
    let (lo, hi) = (lo / seeds as f64, hi / seeds as f64);
    let steps: Vec<f64> = sum.iter().skip(200).map(|s| s / seeds as f64).collect();
    let inside = steps.iter().filter(|&&e| e >= lo && e <= hi).count();
    let mean = steps.iter().sum::<f64>() / steps.len() as f64;
    eprintln!("mean NEES {mean:.2} (6 expected); {inside} of {} steps within [{lo:.2}, {hi:.2}]", steps.len());
    assert!(inside as f64 >= 0.95 * steps.len() as f64, "{inside} of {}", steps.len());
}

#[test]
fn the_chi2_bounds_of_the_average_are_the_tables() {
    // χ² with 120 degrees of freedom: 2.5 % 91.57, 97.5 % 152.21.
    let (l, h) = chi2_bounds(120);
    assert!((l - 91.57).abs() < 0.3 && (h - 152.21).abs() < 0.3, "{l} {h}");
}

/// Same seed, same run, bit for bit; another seed, another run.
#[test]
fn the_noise_is_seeded() {
    let csv = |s: &LoadedScene| {
        let mut b = Vec::new();
        s.scenario.run().write_csv(&mut b).unwrap();
        b
    };
    let a = load("ch8_auv_current_ekf.toml", &[]);
    let b = load("ch8_auv_current_ekf.toml", &[]);
    let c = load("ch8_auv_current_ekf.toml", &["noise.seed=2"]);
    assert_eq!(csv(&a), csv(&b));
    assert_ne!(csv(&a), csv(&c));
    assert_eq!(auv(&a).noise_seed, Some(1));
    assert_eq!(auv(&c).noise_seed, Some(2));
}

/// An imperfection table that changes nothing (a zero current) is the ideal world, bit for bit.
#[test]
fn a_world_with_nothing_in_it_is_the_ideal_one() {
    let ideal = load("ch6_auv_tracking.toml", &[]);
    let still = load("ch6_auv_tracking.toml", &["current.velocity=[0.0, 0.0, 0.0]"]);
    for name in ["x", "y", "z", "delta_s", "T", "error"] {
        assert_eq!(signal(&ideal, name), signal(&still, name), "{name}");
    }
}

/// The published scene in the vortex with noisy fixes: the estimate stays within a few σ of the
/// fixes and the vehicle within a neighbourhood of its plan, never leaving the limits, but it does
/// not converge to the plan as section 6.4.2 proves for the ideal world.
#[test]
fn in_a_current_with_noisy_fixes_the_tracker_stays_near_its_plan() {
    let s = load("ch8_auv_current_ekf.toml", &[]);
    let r = auv(&s);
    let est = r.estimation_error.expect("an estimation error");
    eprintln!("estimation error {est:?}; tracking {:?}", r.tracking);
    assert!(est.rms < 1.5 && est.max < 3.0, "{est:?}");
    let tr = r.tracking.expect("tracking");
    assert!(tr.inputs_within_limits);
    let e = signal(&s, "error");
    let run = s.scenario.run();
    let tail = (run.index_at(30.0)..e.len()).map(|k| e[k]).fold(0.0, f64::max);
    // The neighbourhood: within 3 m (under the 5.3 m hull) over the last 10 s; the ideal run ends
    // 0.04 m off.
    assert!(tail < 3.0, "{tail}");
    assert!(tr.final_position_error.unwrap() > 0.2, "the guarantee of zero error does not survive");
    // The 3σ ellipsoid of the estimate is drawn.
    let mut l = nhsim::sim::draw::DrawList::default();
    s.scenario.draw(20.0, &mut l);
    assert!(l.is_finite());
    assert!(l.lines.len() > 75 + 3, "the current's arrows and the ellipsoid: {} lines", l.lines.len());
}

/// Every imperfection of the AUV switches on in the published scene with `--set`; a table without
/// `[tracking]` is bad input naming it.
#[test]
fn the_auv_imperfections_switch_on_with_set() {
    let s = load(
        "ch6_auv_tracking.toml",
        &["parameter_error.control=-0.2", "actuators.fins.rate=0.3", "current.kind=\"shear\"", "noise.fix_sigma=0.5"],
    );
    let r = auv(&s);
    assert!(r.estimation_error.is_some() && r.tracking.is_some());
    let set = ["current.velocity=[0.2, 0.0, 0.0]".to_string()];
    let err = match load_file(&scene("ch6_auv_single_obstacle.toml"), &set) {
        Ok(_) => panic!("a current without [tracking] must be refused"),
        Err(e) => e.to_string(),
    };
    assert!(err.contains("current") && err.contains("[tracking]"), "{err}");
}

/// The largest tracking error over the last `seconds` of the run, m.
fn tail_error(s: &LoadedScene, seconds: f64) -> f64 {
    let run = s.scenario.run();
    let e = signal(s, "error");
    let t_end = run.t.last().copied().unwrap_or(0.0);
    e[run.index_at(t_end - seconds)..].iter().copied().fold(0.0, f64::max)
}

/// Parameter error: the plant's mass, inertias, drag, damping or control effectiveness 10 % off
/// the controller's model (each alone, and all together either way). The law (6.4.5)/(6.4.8)
/// cancels the model's dynamics, so the error does not vanish, but the vehicle still ends on its
/// plan by the measure (within 0.3 m over the last 5 s; the ideal run 0.04 m), inside the
/// limits.
#[test]
fn ten_percent_parameter_errors_keep_the_auv_on_its_plan() {
    let ideal = tail_error(&load("ch6_auv_tracking.toml", &[]), 5.0);
    let mut cases: Vec<Vec<String>> = Vec::new();
    for p in ["mass", "inertia", "drag", "damping", "control"] {
        for e in [0.1, -0.1] {
            cases.push(vec![format!("parameter_error.{p}={e}")]);
        }
    }
    for e in [0.1, -0.1] {
        cases.push(
            ["mass", "inertia", "drag", "damping", "control"].map(|p| format!("parameter_error.{p}={e}")).to_vec(),
        );
    }
    let mut worst: f64 = 0.0;
    for set in &cases {
        let set: Vec<&str> = set.iter().map(String::as_str).collect();
        let s = load("ch6_auv_tracking.toml", &set);
        let tail = tail_error(&s, 5.0);
        assert!(auv(&s).tracking.expect("tracking").inputs_within_limits, "{set:?}");
        assert!(tail < 0.3, "{set:?}: {tail} m over the last 5 s");
        worst = worst.max(tail);
    }
    eprintln!("ideal {ideal:.3} m; worst with 10 % parameter error {worst:.3} m over the last 5 s");
    // The error is felt: the plant is not the model.
    assert!(worst > 2.0 * ideal, "{worst} vs {ideal}");
}

/// Actuator dynamics the law neglects, modest: a 0.5 s propeller lag and fins through a 0.1 s
/// servo slewing at 0.5 rad/s (29°/s): the vehicle still ends on its plan (0.3 m over the last
/// 5 s).
#[test]
fn modest_actuator_lags_keep_the_auv_on_its_plan() {
    let s = load(
        "ch6_auv_tracking.toml",
        &["actuators.thrust.tau=0.5", "actuators.fins.tau=0.1", "actuators.fins.rate=0.5"],
    );
    let tail = tail_error(&s, 5.0);
    eprintln!("with lags: {tail:.3} m over the last 5 s");
    assert!(tail < 0.3, "{tail}");
    assert!(auv(&s).tracking.expect("tracking").inputs_within_limits);
}

/// Where a limit breaks the guarantee: fins slewing at most 0.1 rad/s (5.7°/s, a slow servo)
/// take 7 s to swing across their ±20°, slower than the pitch and heading loops the law closes
/// (gains h = 5). The planes lag the commands, the vehicle overshoots its pull-up and the
/// tracking error, which section 6.4.2 proves goes to zero, ends over 10 m.
#[test]
fn a_slow_fin_servo_breaks_the_convergence() {
    let s = load("ch6_auv_tracking.toml", &["actuators.fins.rate=0.1"]);
    let tr = auv(&s).tracking.expect("tracking");
    let last = tr.final_position_error.expect("a final error");
    eprintln!(
        "fins at 0.1 rad/s: final error {last:.2} m, {:.0} % of steps at a limit",
        100.0 * tr.fraction_of_steps_at_a_limit
    );
    assert!(last > 10.0, "{last}");
    assert!(tr.fraction_of_steps_at_a_limit > 0.9);
}

/// The published scene's approach grazes Assumption 3: starting at rest at the surface 37 m from
/// its plan, the ideal vehicle dives at up to 89.8° (|θ| < π/2 holds, by 4 mrad). Attitude noise
/// alone (σ 0.005 rad, no lags) tips it over π/2, where (6.1.2) is singular, and the run stops
/// with that error; a 0.1 s fin servo filters the noise enough to fly through.
#[test]
fn attitude_noise_tips_the_published_approach_over_the_pitch_singularity() {
    let ideal = load("ch6_auv_tracking.toml", &[]);
    let max_pitch = signal(&ideal, "theta").iter().fold(0.0f64, |m, t| m.max(t.abs()));
    assert!(max_pitch > 1.55 && max_pitch < std::f64::consts::FRAC_PI_2, "{max_pitch}");
    let set = ["noise.seed=1".to_string(), "noise.rate_sigma=0".to_string(), "noise.use_estimate=false".to_string()];
    let err = match load_file(&scene("ch6_auv_tracking.toml"), &set) {
        Ok(_) => panic!("attitude noise alone should tip the approach over π/2"),
        Err(e) => e.to_string(),
    };
    assert!(err.contains("singular configuration"), "{err}");
    let lagged = load("ch6_auv_tracking.toml", &["noise.seed=1", "actuators.fins.tau=0.1"]);
    assert!(auv(&lagged).tracking.expect("tracking").final_position_error.unwrap() < 1.0);
}

fn formation(s: &LoadedScene) -> nhsim::sim::scenario::uav::results::UavFormationResults {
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

/// Lossy links in the formation (issue 18 §1): a table that loses nothing is the text's flight
/// bit for bit; a lost fraction p of the links (S1–S3 and the leader's) is counted, seeded, and
/// drawn dashed.
#[test]
fn formation_links_drop_at_their_rate_and_nothing_lost_is_the_ideal_flight() {
    let name = "ch7_uav_formation_triangle.toml";
    let ideal = load(name, &[]);
    let none_lost = load(name, &["groups.team.links.drop_probability=0.0"]);
    assert_eq!(csv_of(&ideal), csv_of(&none_lost));
    assert_eq!(formation(&ideal).links_dropped, None);
    assert_eq!(formation(&none_lost).links_dropped, Some(0));
    let lossy = load(name, &["groups.team.links.drop_probability=0.3"]);
    let again = load(name, &["groups.team.links.drop_probability=0.3"]);
    let other = load(name, &["groups.team.links.drop_probability=0.3", "groups.team.links.seed=2"]);
    assert_eq!(csv_of(&lossy), csv_of(&again));
    assert_ne!(csv_of(&lossy), csv_of(&other));
    // Six links a period (five of S1–S3 and UAV 1's of the leader) over horizon/dt periods.
    let run = lossy.scenario.run();
    let periods = (run.t.last().copied().unwrap() / 0.1).round();
    let lost = formation(&lossy).links_dropped.unwrap() as f64 / (6.0 * periods);
    assert!((lost - 0.3).abs() < 0.02, "{lost}");
    // With the sensing graph shown, the lost links of the drawn period are dashed.
    let shown = load(name, &["groups.team.links.drop_probability=0.3", "view.show_sensing=true"]);
    let mut l = nhsim::sim::draw::DrawList::default();
    let drawn = (0..20)
        .filter(|&k| {
            shown.scenario.draw(30.0 + 0.5 * k as f64, &mut l);
            l.lines.iter().any(|p| p.dashed && p.color[0] > 0.8)
        })
        .count();
    // A period loses none of its six links with probability 0.7⁶ = 12 %.
    assert!(drawn >= 10, "lost links drawn dashed at {drawn} of 20 times");
}

/// What lost and late links do to section 7.3's formation: little. Each UAV's error obeys
/// ζ̇_i = −ζ_i + u_i′ (7.3.4) with u_i an average that includes ζ_i itself, so its own loop is
/// stable whatever its neighbours' terms say; losing 50 % of the links or hearing them 2 s
/// (20 periods) late leaves the final error within 1e-3 mi (ideal 2.2e-4 mi) and the UAVs apart.
#[test]
fn lost_and_late_links_leave_the_formation_converged() {
    let name = "ch7_uav_formation_triangle.toml";
    let ideal = formation(&load(name, &[]));
    for set in [
        vec!["groups.team.links.drop_probability=0.5"],
        vec!["groups.team.links.drop_probability=0.0", "groups.team.links.delay=20"],
        vec!["groups.team.links.drop_probability=0.5", "groups.team.links.delay=20"],
    ] {
        let r = formation(&load(name, &set));
        eprintln!(
            "{set:?}: final error {:.2e} mi, min separation {:.3} mi",
            r.formation_error.final_, r.min_separation
        );
        assert!(r.formation_error.final_ < 1e-3, "{set:?}: {:?}", r.formation_error);
        assert!(r.min_separation > 2.0 * r.uav_radius, "{set:?}: {}", r.min_separation);
        assert_ne!(r.formation_error.final_, ideal.formation_error.final_, "{set:?} changed nothing");
    }
}

/// Wind the law does not know of (issue 18 §1, environment): (7.3.4) becomes ζ̇_i = −ζ_i + u_i′ + w
/// and the formation error no longer goes to zero. In the steady state, along (1, −1)/√2 (where
/// K_c = [[0, 1], [1, 0]] acts as −1) UAV 1, which hears only the leader, settles at
/// ζ = (I − K_c/2)⁻¹ w = 2|w|/3 and the others below it; along (1, 1)/√2 (K_c = +1) UAV 1 at 2|w|
/// and each UAV 2|w| beyond the one it hears, so the sensing chain amplifies the wind up to 12|w|
/// (S1's depth 5). Measured: 0.67|w| and 6.7|w| (the switching averages S1–S3); linear in |w|.
#[test]
fn wind_leaves_a_formation_error_the_sensing_chain_amplifies() {
    let name = "ch7_uav_formation_triangle.toml";
    let fly = |w: [f64; 2]| {
        let set = format!("groups.team.wind.velocity=[{}, {}, 0.0]", w[0], w[1]);
        formation(&load(name, &[&set])).formation_error.final_
    };
    let w = 0.005; // mi/s, 5 % of the cruise speed
    let h = w / std::f64::consts::SQRT_2;
    let across = fly([h, -h]);
    let along = fly([h, h]);
    eprintln!("wind {w} mi/s: error {:.2}|w| along (1,-1), {:.2}|w| along (1,1)", across / w, along / w);
    assert!((across - 2.0 * w / 3.0).abs() < 0.05 * (2.0 * w / 3.0), "{across}");
    assert!(along > 2.0 * w && along < 12.0 * w, "{along}");
    let stronger = fly([4.0 * h, 4.0 * h]);
    assert!((stronger / along - 4.0).abs() < 0.08, "not linear: {stronger} vs {along}");
}

fn final_norms(s: &LoadedScene) -> Vec<f64> {
    match s.scenario.results() {
        Results::Comparison(r) => r.controllers.iter().map(|c| c.final_norm).collect(),
        other => panic!("not the comparison: {other:?}"),
    }
}

/// Chapter 4's stabilisers reading their state through a noisy sensor (issue 18 §1, `[noise]`
/// of the comparison). A silent sensor is the text's run bit for bit; σ = 0.01 (held 10 ms) is
/// seeded and leaves ρ-exp (4.5.2) within 0.1 and the dynamic u1 of [58] within 2 (ideal
/// 1.9e-4 and 2e-7), Pomet's and the periodic law (slow, 0.27 at 30 s) within 1 % of their
/// ideal runs. The guarantee that fails: the smooth law of chapter 4 reads ξ_i = z_i e^{(n−1−i)βt}
/// (4.2.2), which multiplies a measurement error by e^{βt} (3·10⁶ at 30 s), so even σ = 0.001
/// drives it far from the origin (ideal 6e-7), and likewise the σ-process and Tian–Li.
#[test]
fn noisy_state_sensors_bound_some_stabilisers_and_break_the_scaled_ones() {
    let name = "ch4_compare.toml";
    // The literal reading (each law from x(0) in its own coordinates), where Pomet's and the
    // periodic law are slow: the default mapped start settles both to 1e-13, below any noise.
    let load = |name: &str, set: &[&str]| {
        let mut all = vec!["initial_state_reading=literal"];
        all.extend_from_slice(set);
        load(name, &all)
    };
    let ideal_scene = load(name, &[]);
    let ideal = final_norms(&ideal_scene);
    let silent = load(name, &["noise.sigma=0.0"]);
    assert_eq!(csv_of(&ideal_scene), csv_of(&silent));
    let noisy = load(name, &["noise.sigma=0.01"]);
    assert_eq!(csv_of(&noisy), csv_of(&load(name, &["noise.sigma=0.01"])));
    assert_ne!(csv_of(&noisy), csv_of(&load(name, &["noise.sigma=0.01", "noise.seed=2"])));
    let n = final_norms(&noisy);
    // Order of ch4_compare: smooth, sigma, pomet, rho_exp, periodic, dynamic_u1, tian_li.
    eprintln!("ideal {ideal:?}\nσ = 0.01 {n:?}");
    assert!(n[3] < 0.1 && n[3] > 10.0 * ideal[3], "rho_exp {}", n[3]);
    assert!(n[5] < 2.0, "dynamic_u1 {}", n[5]);
    for i in [2, 4] {
        assert!((n[i] / ideal[i] - 1.0).abs() < 0.01, "{i}: {} vs {}", n[i], ideal[i]);
    }
    let faint = final_norms(&load(name, &["noise.sigma=0.001"]));
    eprintln!("σ = 0.001 {faint:?}");
    assert!(faint[0] > 1.0 && ideal[0] < 1e-5, "smooth {}", faint[0]);
    assert!(faint[1] > 1.0 && faint[6] > 1.0, "sigma {}, tian_li {}", faint[1], faint[6]);
}

/// The shipped chapter-8 formation scene: the wind's offset (6.7|w| with perfect links, tested
/// above) grows to 9.5|w| when 30 % of the links are lost, since a UAV that hears nobody in a
/// period has u_i = K_c ζ_i and along (1, 1) its error integrates the wind.
#[test]
fn lost_links_let_the_wind_push_the_formation_further() {
    let name = "ch8_uav_formation_lossy_wind.toml";
    let lossy = formation(&load(name, &[]));
    let perfect = formation(&load(name, &["groups.team.links.drop_probability=0.0"]));
    let w = 0.005;
    eprintln!(
        "{:.2}|w| lossy, {:.2}|w| perfect links",
        lossy.formation_error.final_ / w,
        perfect.formation_error.final_ / w
    );
    assert!(lossy.links_dropped.unwrap() > 0);
    assert!((perfect.formation_error.final_ / w - 6.7).abs() < 0.3, "{:?}", perfect.formation_error);
    assert!(lossy.formation_error.final_ > 1.2 * perfect.formation_error.final_, "{:?}", lossy.formation_error);
    assert!(lossy.formation_error.final_ < 12.0 * w);
}

/// Chapter 8's first challenge ("a UAV cannot fly backward or even too slow") on the moving-
/// obstacle scene of section 7.3.4: with the text's unlimited (v, ω) the formation converges
/// (final error ~1e-13 mi) and clears both discs (0.10 mi). Held to 0.05–0.3 mi/s and
/// |ω| ≤ 0.1 rad/s, the repulsion (7.3.9) asks for turns the UAVs cannot make: one flies 0.88 mi
/// into a moving disc, and with no hovering they cannot hold their slots once the leader stops
/// (final error over 1 mi). With |ω| ≤ 1 rad/s the discs are cleared but the slots still not held.
#[test]
fn uav_speed_and_turn_limits_break_the_avoidance_and_the_convergence() {
    let name = "ch7_uav_moving_obstacle.toml";
    let ideal = formation(&load(name, &[]));
    assert!(ideal.min_obstacle_clearance > 0.05 && ideal.formation_error.final_ < 1e-6, "{ideal:?}");
    let limited = |omega: &str| {
        let w = format!("groups.team.omega_max={omega}");
        let set = ["groups.team.limits=true", "groups.team.v_min=0.05", "groups.team.v_max=0.3", &w];
        formation(&load(name, &set))
    };
    let tight = limited("0.1");
    eprintln!(
        "|ω| ≤ 0.1: clearance {:.3} mi, final error {:.3} mi, {:?} clamped (UAV, period) pairs",
        tight.min_obstacle_clearance, tight.formation_error.final_, tight.limit_violations
    );
    assert!(tight.min_obstacle_clearance < -0.5, "{tight:?}");
    // The JSON's limit_violations: absent without limits, counted with them.
    assert_eq!(ideal.limit_violations, None);
    let clamped = tight.limit_violations.expect("limits on");
    assert!(clamped > 0 && clamped <= 6 * 9000, "{clamped}: at most 6 UAVs × 9000 periods");
    assert!(tight.formation_error.final_ > 1.0, "{tight:?}");
    let loose = limited("1.0");
    assert!(loose.min_obstacle_clearance > 0.05, "{loose:?}");
    assert!(loose.formation_error.final_ > 0.3, "{loose:?}");
}

/// A bias the filter does not know of (a miscalibrated transponder, `noise.fix_bias`): the
/// estimate follows the biased fixes, 3.5 m rms off for a 3 m bias (0.8 m unbiased), and the
/// NEES leaves its χ² bounds on most steps (6 % within, 99.8 % unbiased), which is how a
/// consistency check finds it; the vehicle flies the plan shifted by the bias.
#[test]
fn an_unknown_fix_bias_shows_in_the_nees() {
    let name = "ch8_auv_current_ekf.toml";
    let fair = auv(&load(name, &[]));
    let biased = auv(&load(name, &["noise.fix_bias=[3.0, 0.0, 0.0]"]));
    let (e0, e1) = (fair.estimation_error.unwrap(), biased.estimation_error.unwrap());
    eprintln!(
        "rms {:.2} -> {:.2} m; NEES within bounds {:?} -> {:?}",
        e0.rms, e1.rms, fair.nees_within_bounds, biased.nees_within_bounds
    );
    assert!(e1.rms > 2.5 && e1.rms > 3.0 * e0.rms, "{e1:?}");
    assert!(fair.nees_within_bounds.unwrap() > 0.95);
    assert!(biased.nees_within_bounds.unwrap() < 0.5);
    let shift = biased.tracking.unwrap().final_position_error.unwrap();
    assert!(shift > 2.0 && shift < 6.0, "{shift}");
}

/// The chapter-4 scene itself behind a noisy sensor (`[noise]` of `ch4_smooth`): a silent one is
/// the text's run bit for bit; σ = 10⁻⁴ on each chained state (held 10 ms) already takes the
/// 2 % settling away (ideal 10.8 s) and multiplies the peak u2 by about 9 (the scaling (4.2.2)
/// amplifies the error by e^{(n−1−i)βt}, as in the comparison above).
#[test]
fn the_chapter_4_scene_loses_its_settling_under_faint_noise() {
    let smooth = |s: &LoadedScene| match s.scenario.results() {
        Results::Smooth(r) => r,
        other => panic!("not the smooth scene: {other:?}"),
    };
    let name = "ch4_smooth.toml";
    let ideal = load(name, &[]);
    let silent = load(name, &["noise.sigma=0.0"]);
    assert_eq!(csv_of(&ideal), csv_of(&silent));
    let (i, n) = (smooth(&ideal), smooth(&load(name, &["noise.sigma=0.0001"])));
    eprintln!(
        "settling {:?} -> {:?}; peak u2 {} -> {}",
        i.settling_time_2pct, n.settling_time_2pct, i.peak_u2, n.peak_u2
    );
    assert!(i.settling_time_2pct.is_some() && n.settling_time_2pct.is_none());
    assert!(n.peak_u2 > 5.0 * i.peak_u2, "{} vs {}", n.peak_u2, i.peak_u2);
    assert_eq!(n.noise_seed, Some(1));
}
