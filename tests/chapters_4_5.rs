//! Chapters 4–5 through the scenes, as a user runs them: the published numbers, the JSON and CSV
//! outputs, the comparison table, the views, the drag handle, and bad input.

use nhsim::scene::{load_file, load_str};
use nhsim::sim::control::chained::simulate_law;
use nhsim::sim::control::chained::smooth::{SmoothLaw, SmoothParams};
use nhsim::sim::draw::{DrawList, GlyphKind};
use proptest::prelude::*;
use std::path::PathBuf;

fn scene(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes").join(name)
}

fn load(name: &str, set: &[&str]) -> nhsim::scene::LoadedScene {
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    load_file(&scene(name), &set).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn f(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn ch4_are_reproduces_the_reference_norms() {
    // An independent implementation (issue 3): ‖x‖ = 0.198, 0.0946, 0.0030, 8.85e-5 at t = 5, 10, 15, 20.
    let s = load("ch4_smooth.toml", &["controller.u2=\"are\""]);
    let r = s.scenario.results();
    let want = [0.198, 0.0946, 0.0030, 8.85e-5];
    let at = r["norm_at"].as_array().unwrap();
    assert_eq!(at.len(), 4);
    for (entry, w) in at.iter().zip(want) {
        let got = f(&entry["norm"]);
        assert!((got - w).abs() / w < 0.02, "t = {}: ‖x‖ = {got}, reference {w}", entry["t"]);
    }
    assert!(f(&r["are_residual"]) <= 1e-9);
}

#[test]
fn ch4_dre_settles_faster_than_are_with_a_smaller_model_difference() {
    // Fig. 4.1e and the text's claim that u2 of (4.2.8) beats u2′ of (4.2.15).
    let dre = load("ch4_smooth.toml", &[]).scenario.results();
    let are = load("ch4_smooth.toml", &["controller.u2=\"are\""]).scenario.results();
    let printed = load("ch4_smooth.toml", &["controller.u2=\"dre_printed\""]).scenario.results();
    for key in ["settling_time_2pct", "settling_time_5pct"] {
        assert!(f(&dre[key]) < f(&are[key]), "{key}: dre {} vs are {}", dre[key], are[key]);
        assert!(f(&dre[key]) < f(&printed[key]), "{key}: dre {} vs printed {}", dre[key], printed[key]);
    }
    assert!(f(&dre["model_difference_l2"]) < 0.5 * f(&are["model_difference_l2"]));
    // The text: "around 9 s" for the proposed control; measured at 5 %.
    let s5 = f(&dre["settling_time_5pct"]);
    assert!((8.0..10.5).contains(&s5), "5 % settling time {s5}");
    assert!(f(&dre["dre_residual"]) <= 1e-9 && f(&dre["are_residual"]) <= 1e-9);
    assert!(f(&dre["peak_u1"]) > 0.0 && f(&dre["peak_u2"]) > 0.0);
    // Theorem 4 along the run: J = V1′(0) + V2(0) (minus what is left at the horizon).
    assert!(f(&dre["cost"]["optimality_gap"]) < 1e-6, "{}", dre["cost"]);
}

#[test]
fn ch4_csv_has_the_issue_columns() {
    let s = load("ch4_smooth.toml", &[]);
    let mut out = Vec::new();
    s.scenario.run().write_csv(&mut out).unwrap();
    let text = String::from_utf8(out).unwrap();
    let header = text.lines().next().unwrap();
    assert!(header.starts_with("t,x1,x2,x3,u1,u2,g,model_difference"), "{header}");
    assert_eq!(text.lines().count(), 20_002, "header + 20001 samples");
}

#[test]
fn ch4_compare_measures_table_4_1() {
    let s = load("ch4_compare.toml", &[]);
    let r = s.scenario.results();
    assert_eq!(r["initial_state_reading"], "literal");
    let list = r["controllers"].as_array().unwrap();
    let ids: Vec<&str> = list.iter().map(|c| c["id"].as_str().unwrap()).collect();
    assert_eq!(ids, ["smooth", "sigma", "pomet", "rho_exp", "periodic", "dynamic_u1", "tian_li"]);
    for c in list {
        for key in [
            "settling_time_2pct",
            "settling_time_5pct",
            "peak_u1",
            "peak_u2",
            "max_jump",
            "sign_changes",
            "pure_feedback",
        ] {
            assert!(c.get(key).is_some(), "{}: no {key}", c["id"]);
        }
    }
    let by = |id: &str| list.iter().find(|c| c["id"] == id).unwrap();
    // Switching control jumps; the smooth ones do not (Table 4.1, continuity).
    assert!(f(&by("sigma")["max_jump"]) > 1.0);
    for id in ["smooth", "pomet", "rho_exp", "periodic", "dynamic_u1", "tian_li"] {
        assert!(f(&by(id)["max_jump"]) < 0.05, "{id}: {}", by(id)["max_jump"]);
    }
    // Pure feedback: the proposed control, Pomet, ρ-exp and the periodic law; not σ, [58], [70].
    for (id, pure) in [("smooth", true), ("sigma", false), ("rho_exp", true), ("dynamic_u1", false), ("tian_li", false)]
    {
        assert_eq!(by(id)["pure_feedback"], pure, "{id}");
    }
    // Pomet's control is slow (asymptotic): it has not settled in 30 s; the proposed one has.
    assert!(by("pomet")["settling_time_2pct"].is_null());
    assert!(f(&by("smooth")["settling_time_2pct"]) < 12.0);
    // The periodic laws oscillate after the transient; the aperiodic ones hardly.
    assert!(by("pomet")["sign_changes"].as_u64().unwrap() >= 5);
    assert!(by("dynamic_u1")["sign_changes"].as_u64().unwrap() <= 2);
    // The table the app shows has one row per controller and says which reading.
    let tables = s.scenario.tables();
    assert_eq!(tables[0].rows.len(), 7);
    assert!(tables[0].note.contains("literal"));
}

#[test]
fn ch4_compare_mapped_reading_starts_every_law_at_one_physical_state() {
    let s = load("ch4_compare.toml", &["initial_state_reading=\"mapped\""]);
    let r = s.scenario.results();
    let list = r["controllers"].as_array().unwrap();
    let by = |id: &str| list.iter().find(|c| c["id"] == id).unwrap();
    // (4.1.1) (0, 0, 1) is chained (1.3.1) (0, 1, 0).
    assert_eq!(by("pomet")["initial_state_native"], serde_json::json!([0.0, 1.0, 0.0]));
    assert_eq!(by("smooth")["initial_state_native"], serde_json::json!([0.0, 0.0, 1.0]));
    let lit = load("ch4_compare.toml", &[]).scenario.results();
    let lit_pomet = lit["controllers"].as_array().unwrap().iter().find(|c| c["id"] == "pomet").unwrap().clone();
    assert_eq!(lit_pomet["initial_state_native"], serde_json::json!([0.0, 0.0, 1.0]));
}

#[test]
fn ch5_published_cases() {
    // Section 5.3: case 1 t_d = 8, t1 = 6.2146 (text; 6.0958 with exact event location), t2 = 12;
    // case 2 t_d = 2, t1 = 10.0012, t2 = 14.0024 (text; 10.000 and 14.000 here).
    for (file, td, t1, t2, branch) in
        [("ch5_saturated_case1.toml", 8.0, 6.0958, 12.0, 1), ("ch5_saturated_case2.toml", 2.0, 10.0, 14.0, 2)]
    {
        let s = load(file, &[]);
        let r = s.scenario.results();
        assert_eq!(f(&r["t_d"]), td, "{file}");
        assert!((f(&r["t1"]) - t1).abs() < 1e-3, "{file}: t1 = {}", r["t1"]);
        assert!((f(&r["t2"]) - t2).abs() < 1e-3, "{file}: t2 = {}", r["t2"]);
        assert_eq!(r["branch"], branch, "{file}");
        assert_eq!(r["inputs_within_bounds"], true);
        // |u_i| ≤ δ_i at every sample, checked on the recorded signals.
        let run = s.scenario.run();
        for name in ["u1", "u2"] {
            assert!(run.signal(name).unwrap().values.iter().all(|u| u.abs() <= 1.0 + 1e-12), "{file} {name}");
        }
        // The input bars mark the bound while u1 = −kδ1, and nothing after t2.
        let bars = s.scenario.input_bars(1.0);
        assert!(bars[0].at_limit && bars[0].name == "u1");
        let after = s.scenario.input_bars(t2 + 1.0);
        assert!(!after[0].at_limit && after[0].value == 0.0);
        assert!(f(&r["norm_at_t2"]) < 0.05, "{file}: ‖x(t2)‖ = {}", r["norm_at_t2"]);
        // Section 5.2.2: T_m = 4 leaves about 7 %.
        assert!((f(&r["suggested_d"]["fraction_left"]) - 0.0733).abs() < 1e-3);
    }
}

#[test]
fn ch5_parking_parks_the_car_at_the_origin() {
    let s = load("ch5_parking.toml", &[]);
    let q = s.scenario.final_state();
    assert_eq!(q.len(), 4, "the car's pose (x, y, θ, φ)");
    assert!(q[0].abs() < 1e-6, "x = {}", q[0]);
    assert!(q[1].abs() < 0.01 && q[2].abs() < 0.01 && q[3].abs() < 0.01, "{q:?}");
    let r = s.scenario.results();
    assert!(r["t2"].is_number());
    let mut list = DrawList::default();
    s.scenario.draw(5.0, &mut list);
    assert!(list.glyphs.iter().any(|g| matches!(g.kind, GlyphKind::Car { .. })));
}

#[test]
fn chained_scenes_can_be_shown_as_a_vehicle_or_as_the_chain() {
    let uni = load("ch4_smooth.toml", &["vehicle.kind=\"unicycle\""]);
    let mut list = DrawList::default();
    uni.scenario.draw(3.0, &mut list);
    assert!(list.glyphs.iter().any(|g| matches!(g.kind, GlyphKind::Unicycle { .. })));
    assert!(list.is_finite());
    // The unicycle view reports the unicycle's pose, which maps back to the chained state.
    assert_eq!(uni.scenario.final_state().len(), 3);
    let chain = load("ch4_compare.toml", &[]);
    chain.scenario.draw(3.0, &mut list);
    assert!(list.glyphs.iter().any(|g| matches!(g.kind, GlyphKind::Marker { .. })));
    let uni = load("ch5_saturated_case1.toml", &["vehicle.kind=\"unicycle\""]);
    uni.scenario.draw(3.0, &mut list);
    assert!(list.glyphs.iter().any(|g| matches!(g.kind, GlyphKind::Unicycle { .. })));
    // A car view needs n = 4: a third-order chain cannot be shown as a car.
    let e = load_file(&scene("ch5_saturated_case1.toml"), &["vehicle.kind=\"car\"".to_string()]).err().unwrap();
    assert!(e.to_string().contains("vehicle.kind") && e.to_string().contains("n = 4"), "{e}");
}

#[test]
fn dragging_the_start_moves_the_initial_state() {
    let mut s = load("ch4_smooth.toml", &[]);
    let h = s.scenario.handles();
    assert_eq!(h.len(), 1);
    assert_eq!(h[0].position, glam::DVec3::new(0.0, 0.0, 1.0));
    assert!(s.scenario.drag_handle(0, glam::DVec3::new(0.5, -0.25, 1.0)));
    s.scenario.simulate().unwrap();
    let r = s.scenario.results();
    assert_eq!(r["initial_state"], serde_json::json!([0.5, -0.25, 1.0]));
}

#[test]
fn bad_chapter_4_5_input_is_a_clear_error() {
    let cases = [
        (
            "scenario = \"saturated_stabiliser\"\ninitial_state = [12.0, 5.0, 3.0]\n[sim]\ndt = 0.001\nduration = 5.0\n[controller]\nepsilon = [0.5, 0.4]\n",
            "controller.epsilon",
        ),
        (
            "scenario = \"smooth_stabiliser\"\ninitial_state = [0.0, 0.0, 1.0]\n[sim]\ndt = 0.001\nduration = 5.0\n[controller]\nalpha = 0.5\nbeta = 0.5\n",
            "controller.beta",
        ),
        (
            "scenario = \"smooth_stabiliser\"\ninitial_state = [0.0, 0.0, 1.0]\n[sim]\ndt = 0.001\nduration = 5.0\n[controller]\nu2 = \"lqr\"\n",
            "controller.u2",
        ),
        (
            "scenario = \"smooth_stabiliser\"\ninitial_state = [0.0, 0.0, 1.0]\n[sim]\ndt = 0.001\nduration = 5.0\n[vehicle]\nkind = \"car\"\n",
            "vehicle.kind",
        ),
        (
            "scenario = \"stabiliser_comparison\"\ninitial_state = [0.0, 0.0, 1.0]\ncontrollers = [\"smooth\", \"lqr\"]\n[sim]\ndt = 0.001\nduration = 5.0\n",
            "controllers.1",
        ),
        (
            "scenario = \"smooth_stabiliser\"\ninitial_state = [0.0, 0.0, 1.0]\n[sim]\ndt = 0.001\nduration = 5.0\n[controller]\nalfa = 1.0\n",
            "alfa",
        ),
    ];
    for (text, field) in cases {
        let e = match load_str(text, "bad.toml", &[]) {
            Ok(_) => panic!("accepted a bad scene naming {field}"),
            Err(e) => e.to_string(),
        };
        assert!(e.contains("bad.toml:") && e.contains(field), "{field}: {e}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]
    /// Chapter 4 (Theorem 3): from any state with |x_i| ≤ 5 (x1 = 0 a quarter of the time), the
    /// proposed control (4.2.1) + (4.2.8) brings ‖x‖ below 1e-3 within 40 s.
    #[test]
    fn chapter_4_controller_stabilises_every_start(
        x1 in prop_oneof![1 => Just(0.0), 3 => -5.0f64..5.0],
        x2 in -5.0f64..5.0,
        x3 in -5.0f64..5.0,
    ) {
        let mut law = SmoothLaw::new(SmoothParams::default()).unwrap();
        let r = simulate_law(&mut law, &[x1, x2, x3], 0.01, 40.0).unwrap();
        let first = r.norms().iter().position(|&v| v < 1e-3);
        prop_assert!(first.is_some(), "x0 = {:?}: ‖x(40)‖ = {}", [x1, x2, x3], r.norms().last().unwrap());
    }
}
