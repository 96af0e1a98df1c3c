//! Every scene in scenes/ loads, simulates and gives finite results; numerical checks of the
//! foundation scenes; bad scene files give clear errors.

use nhsim::scene::{list_scenes, load_file, load_str, SceneError};
use nhsim::sim::draw::DrawList;
use std::path::PathBuf;

fn scenes_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes")
}

#[test]
fn every_scene_loads_runs_and_is_finite() {
    let scenes = list_scenes(&scenes_dir());
    assert!(scenes.len() >= 2, "expected the shipped scenes, found {scenes:?}");
    for path in scenes {
        let loaded = load_file(&path, &[]).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let sc = &loaded.scenario;
        assert!(sc.run().len() > 1, "{}: empty run", path.display());
        assert_eq!(sc.run().first_non_finite(), None, "{}", path.display());
        assert!(sc.final_state().iter().all(|v| v.is_finite()), "{}", path.display());
        assert!(
            (sc.run().duration() - sc.duration()).abs() < 1e-6,
            "{}: run covers {} of {}",
            path.display(),
            sc.run().duration(),
            sc.duration()
        );
        let mut list = DrawList::default();
        for k in 0..=10 {
            sc.draw(sc.duration() * k as f64 / 10.0, &mut list);
            assert!(list.is_finite(), "{} at step {k}", path.display());
            assert!(!list.glyphs.is_empty(), "{}: nothing to draw", path.display());
        }
        for p in sc.plots() {
            for s in &p.signals {
                assert!(
                    sc.run().signal(s).is_some(),
                    "{}: plot `{}` names missing signal `{s}`",
                    path.display(),
                    p.title
                );
            }
        }
        assert!(!sc.quantities().is_empty());
    }
}

#[test]
fn lie_bracket_net_displacement_matches_epsilon_squared_bracket() {
    let path = scenes_dir().join("ch2_lie_bracket.toml");
    let mut errs = Vec::new();
    for eps in [0.2, 0.1] {
        let loaded = load_file(&path, &[format!("lie_bracket.epsilon={eps}")]).unwrap();
        let all = loaded.scenario.results();
        let r = all.lie_bracket().expect("lie-bracket results");
        let net = &r.net_displacement["unicycle"];
        let pred = &r.bracket_prediction["unicycle"];
        // Unicycle at θ = 0: [g1, g2] = (sin θ, −cos θ, 0) = (0, −1, 0) (Definition 2).
        assert!((pred[1] + eps * eps).abs() < 1e-12, "{pred:?}");
        let e: f64 = (0..3).map(|i| (net[i] - pred[i]).powi(2)).sum::<f64>().sqrt();
        errs.push(e);
        // Car at φ = 0: [g1, g2] = (0, 0, −1/(l cos²φ), 0): a pure rotation by −ε²/l.
        let cpred = &r.bracket_prediction["car"];
        assert!((cpred[2] + eps * eps / 1.0).abs() < 1e-12, "{cpred:?}");
        // Hopper (1.2.3) with I = m = 1, l_u = l_l = 0.5: [g1, g2] = −∂g1/∂l_l = (0, 0, 2mIs/(I + ms²)²)
        // with s = l_u + l_l = 1, so the leg angle turns by ε²/2 per cycle.
        let hpred = &r.bracket_prediction["hopper"];
        assert!((hpred[2] - 0.5 * eps * eps).abs() < 1e-12, "{hpred:?}");
        let ctl = &r.controllability;
        assert_eq!(ctl["hopper"].closure_rank, 3);
        assert_eq!(ctl["unicycle"].closure_rank, 3);
        assert_eq!(ctl["car"].closure_rank, 4);
        assert!(!ctl["unicycle"].test_1_1_3_holds);
        assert!(ctl["car"].nonholonomic);
    }
    // The error is O(ε³): halving ε divides it by about 8.
    let ratio = errs[0] / errs[1];
    assert!(ratio > 6.0 && ratio < 10.0, "errors {errs:?}, ratio {ratio}");
}

#[test]
fn parking_reaches_the_goal_with_every_method() {
    let loaded = load_file(&scenes_dir().join("ch3_parallel_parking.toml"), &[]).unwrap();
    let all = loaded.scenario.results();
    let r = all.parking().expect("parking results");
    assert_eq!(r.final_error.len(), 3);
    for (method, e) in &r.final_error {
        assert!(*e < 1e-6, "{method}: final error {e}");
    }
    for (method, d) in &r.plan_duration {
        assert!(*d <= 10.0, "{method} plan longer than the scene: {d}");
    }
}

#[test]
fn same_scene_gives_bit_identical_csv() {
    for name in ["ch2_lie_bracket.toml", "ch3_parallel_parking.toml"] {
        let csv = || {
            let l = load_file(&scenes_dir().join(name), &[]).unwrap();
            let mut buf = Vec::new();
            l.scenario.run().write_csv(&mut buf).unwrap();
            buf
        };
        assert_eq!(csv(), csv(), "{name}");
    }
}

fn field_error(text: &str, set: &[&str]) -> String {
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    match load_str(text, "bad.toml", &set) {
        Err(e @ (SceneError::Field { .. } | SceneError::Syntax { .. } | SceneError::Override { .. })) => e.to_string(),
        Err(e) => panic!("unexpected error kind: {e}"),
        Ok(_) => panic!("expected an error for:\n{text}"),
    }
}

const GOOD: &str = "scenario = \"lie_bracket\"\n[sim]\ndt = 0.001\nduration = 2.0\n[lie_bracket]\nepsilon = 0.25\n";

#[test]
fn bad_scenes_name_file_line_field_and_expectation() {
    assert!(load_str(GOOD, "good.toml", &[]).is_ok());
    // A typo in a key: unknown keys are rejected at their line.
    let e = field_error(&GOOD.replace("epsilon", "epslion"), &[]);
    assert!(e.starts_with("bad.toml:6:1: field `lie_bracket.epslion`"), "{e}");
    assert!(e.contains("epsilon"), "should list the expected keys: {e}");
    // Out of range.
    let e = field_error(&GOOD.replace("0.25", "-1.0"), &[]);
    assert!(e.starts_with("bad.toml:6:1: field `lie_bracket.epsilon`: expected a number in (0, 1.5] s"), "{e}");
    // Wrong type.
    let e = field_error(&GOOD.replace("0.25", "\"big\""), &[]);
    assert!(e.starts_with("bad.toml:6:") && e.contains("lie_bracket.epsilon"), "{e}");
    // Syntax error.
    let e = field_error(&GOOD.replace("dt = 0.001", "dt = = 0.001"), &[]);
    assert!(e.starts_with("bad.toml:3:"), "{e}");
    // Unknown scenario.
    let e = field_error(&GOOD.replace("\"lie_bracket\"", "\"lie_brakcet\""), &[]);
    assert!(e.starts_with("bad.toml:1:1: field `scenario`: unknown scenario"), "{e}");
    // dt = 0.
    let e = field_error(&GOOD.replace("dt = 0.001", "dt = 0.0"), &[]);
    assert!(e.starts_with("bad.toml:3:1: field `sim.dt`"), "{e}");
    // A wrong-length vector.
    let e = field_error(&format!("{GOOD}unicycle_start = [1.0, 2.0]\n"), &[]);
    assert!(e.contains("lie_bracket.unicycle_start") && e.contains("length"), "{e}");
    // Missing [sim].
    let e = field_error("scenario = \"lie_bracket\"\n", &[]);
    assert!(e.contains("sim"), "{e}");
    // Errors in overridden values name the --set argument.
    let e = field_error(GOOD, &["lie_bracket.epsilon=7"]);
    assert!(e.starts_with("--set lie_bracket.epsilon=7: field `lie_bracket.epsilon`"), "{e}");
    let e = field_error(GOOD, &["lie_bracket.nope=1"]);
    assert!(e.starts_with("--set lie_bracket.nope=1:"), "{e}");
    // One cycle must fit the horizon.
    let e = field_error(&GOOD.replace("0.25", "1.0"), &[]);
    assert!(e.contains("lie_bracket.epsilon") && e.contains("sim.duration / 4"), "{e}");
}

#[test]
fn parking_singular_goal_is_a_field_error() {
    let text = std::fs::read_to_string(scenes_dir().join("ch3_parallel_parking.toml")).unwrap();
    let e = field_error(&text, &["car.goal=[0.0, 2.5, 1.5707963267948966, 0.0]"]);
    assert!(e.contains("car.goal"), "{e}");
    let e = field_error(&text, &["methods=[\"sinusoids\", \"splines\"]"]);
    assert!(e.contains("methods.1") && e.contains("splines"), "{e}");
}

#[test]
fn overrides_reach_the_resolved_scene() {
    let l = load_str(GOOD, "good.toml", &["lie_bracket.epsilon=0.3".into()]).unwrap();
    assert!(l.resolved.contains("epsilon = 0.3"), "{}", l.resolved);
    // The resolved scene loads again to the same run.
    let again = load_str(&l.resolved, "resolved.toml", &[]).unwrap();
    assert_eq!(again.scenario.run(), l.scenario.run());
}
