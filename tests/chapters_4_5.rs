//! Chapters 4–5 through the scenes, as a user runs them: the published numbers, the JSON and CSV
//! outputs, the comparison table, the views, the drag handle, and bad input.

use nhsim::scene::{load_file, load_str};
use nhsim::sim::control::chained::simulate_law;
use nhsim::sim::control::chained::smooth::{SmoothLaw, SmoothParams};
use nhsim::sim::draw::{DrawList, GlyphKind};
use nhsim::sim::scenario::comparison::ComparisonResults;
use nhsim::sim::scenario::saturated::SaturatedResults;
use nhsim::sim::scenario::smooth::SmoothResults;
use proptest::prelude::*;
use std::path::PathBuf;

fn scene(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes").join(name)
}

fn load(name: &str, set: &[&str]) -> nhsim::scene::LoadedScene {
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    load_file(&scene(name), &set).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn smooth(s: &nhsim::scene::LoadedScene) -> SmoothResults {
    s.scenario.results().smooth().expect("chapter-4 results").clone()
}

fn comparison(s: &nhsim::scene::LoadedScene) -> ComparisonResults {
    s.scenario.results().comparison().expect("comparison results").clone()
}

fn saturated(s: &nhsim::scene::LoadedScene) -> SaturatedResults {
    s.scenario.results().saturated().expect("chapter-5 results").clone()
}

#[test]
fn ch4_are_reproduces_the_reference_norms() {
    // An independent implementation (issue 3): ‖x‖ = 0.198, 0.0946, 0.0030, 8.85e-5 at t = 5, 10, 15, 20.
    let s = load("ch4_smooth.toml", &["controller.u2=\"are\""]);
    let r = smooth(&s);
    let want = [0.198, 0.0946, 0.0030, 8.85e-5];
    assert_eq!(r.norm_at.len(), 4);
    for (entry, w) in r.norm_at.iter().zip(want) {
        let got = entry.norm.expect("a norm");
        assert!((got - w).abs() / w < 0.02, "t = {}: ‖x‖ = {got}, reference {w}", entry.t);
    }
    assert!(r.are_residual.expect("an ARE residual") <= 1e-9);
}

#[test]
fn ch4_dre_settles_faster_than_are_with_a_smaller_model_difference() {
    // Fig. 4.1e and the text's claim that u2 of (4.2.8) beats u2′ of (4.2.15).
    let dre = smooth(&load("ch4_smooth.toml", &[]));
    let are = smooth(&load("ch4_smooth.toml", &["controller.u2=\"are\""]));
    let printed = smooth(&load("ch4_smooth.toml", &["controller.u2=\"dre_printed\""]));
    let settle = |r: &SmoothResults| [r.settling_time_2pct.expect("settles"), r.settling_time_5pct.expect("settles")];
    for k in 0..2 {
        assert!(settle(&dre)[k] < settle(&are)[k], "dre {:?} vs are {:?}", settle(&dre), settle(&are));
        assert!(settle(&dre)[k] < settle(&printed)[k], "dre {:?} vs printed {:?}", settle(&dre), settle(&printed));
    }
    assert!(dre.model_difference_l2 < 0.5 * are.model_difference_l2);
    // The text: "around 9 s" for the proposed control; measured at 5 %.
    let s5 = settle(&dre)[1];
    assert!((8.0..10.5).contains(&s5), "5 % settling time {s5}");
    assert!(dre.dre_residual.expect("a DRE residual") <= 1e-9 && dre.are_residual.expect("an ARE residual") <= 1e-9);
    assert!(dre.peak_u1 > 0.0 && dre.peak_u2 > 0.0);
    // Theorem 4 along the run: J = V1′(0) + V2(0) (minus what is left at the horizon).
    assert!(dre.cost.optimality_gap < 1e-6, "{:?}", dre.cost);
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
    // Table 4.1 as the text measures it: its literal reading of x(0) = (0, 0, 1).
    let s = load("ch4_compare.toml", &["initial_state_reading=\"literal\""]);
    let r = comparison(&s);
    assert_eq!(r.initial_state_reading, "literal");
    let list = &r.controllers;
    let ids: Vec<&str> = list.iter().map(|c| c.metrics.id.as_str()).collect();
    assert_eq!(ids, ["smooth", "sigma", "pomet", "rho_exp", "periodic", "dynamic_u1", "tian_li"]);
    // The JSON keys `run --json` promises for every controller.
    let json = s.scenario.results().to_json_map();
    for c in json["controllers"].as_array().expect("a list") {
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
    let by = |id: &str| &list.iter().find(|c| c.metrics.id == id).unwrap().metrics;
    // Switching control jumps; the smooth ones do not (Table 4.1, continuity).
    assert!(by("sigma").max_jump > 1.0);
    for id in ["smooth", "pomet", "rho_exp", "periodic", "dynamic_u1", "tian_li"] {
        assert!(by(id).max_jump < 0.05, "{id}: {}", by(id).max_jump);
    }
    // Pure feedback: the proposed control, Pomet, ρ-exp and the periodic law; not σ, [58], [70].
    for (id, pure) in [("smooth", true), ("sigma", false), ("rho_exp", true), ("dynamic_u1", false), ("tian_li", false)]
    {
        assert_eq!(by(id).pure_feedback, pure, "{id}");
    }
    // Pomet's control is slow (asymptotic): it has not settled in 30 s; the proposed one has.
    assert!(by("pomet").settling_time_2pct.is_none());
    assert!(by("smooth").settling_time_2pct.expect("settles") < 12.0);
    // The periodic laws oscillate after the transient; the aperiodic ones hardly.
    assert!(by("pomet").sign_changes >= 5);
    assert!(by("dynamic_u1").sign_changes <= 2);
    // The table the app shows has one row per controller and says which reading.
    let tables = s.scenario.tables();
    assert_eq!(tables[0].rows.len(), 7);
    assert!(tables[0].note.contains("literal"));
}

#[test]
fn ch4_compare_mapped_reading_starts_every_law_at_one_physical_state() {
    let s = load("ch4_compare.toml", &["initial_state_reading=\"mapped\""]);
    let r = comparison(&s);
    let by = |id: &str| r.controllers.iter().find(|c| c.metrics.id == id).unwrap();
    // (4.1.1) (0, 0, 1) is chained (1.3.1) (0, 1, 0).
    assert_eq!(by("pomet").initial_state_native, [0.0, 1.0, 0.0]);
    assert_eq!(by("smooth").initial_state_native, [0.0, 0.0, 1.0]);
    let lit = comparison(&load("ch4_compare.toml", &["initial_state_reading=\"literal\""]));
    let lit_pomet = lit.controllers.iter().find(|c| c.metrics.id == "pomet").unwrap();
    assert_eq!(lit_pomet.initial_state_native, [0.0, 0.0, 1.0]);
}

#[test]
fn ch4_compare_defaults_to_one_physical_start_where_every_law_settles() {
    // Issue 21: the scene's default is the mapped reading, so that no law is handed another
    // ordering's hard direction. Recomputed here from the shipped scene.
    let mut s = load("ch4_compare.toml", &[]);
    let r = comparison(&s);
    assert_eq!(r.initial_state_reading, "mapped");
    let by = |id: &str| r.controllers.iter().find(|c| c.metrics.id == id).unwrap();
    for c in &r.controllers {
        assert!(c.final_norm < 1e-5, "{}: ‖x(T)‖ = {}", c.metrics.id, c.final_norm);
        assert!(c.metrics.settling_time_2pct.is_some(), "{} settles", c.metrics.id);
    }
    // From the heading offset, Pomet, ρ-exp and Teel–Murray–Walsh settle in 3.9 s (their
    // time-varying terms vanish on x3 = 0 of (1.3.1)); the chapter-4 law needs about 10.8 s.
    for id in ["pomet", "rho_exp", "periodic"] {
        let t = by(id).metrics.settling_time_2pct.unwrap();
        assert!((t - 3.913).abs() < 0.01, "{id}: {t}");
        assert_eq!(by(id).initial_state_native, [0.0, 1.0, 0.0]);
    }
    let t = by("smooth").metrics.settling_time_2pct.unwrap();
    assert!((t - 10.782).abs() < 0.01, "smooth: {t}");
    // The literal reading stays one click away, and the title says which reading is shown.
    assert!(!s.scenario.title().contains("literal"));
    let actions = s.scenario.actions();
    assert_eq!(actions.len(), 1);
    assert!(s.scenario.act(actions[0].id));
    s.scenario.simulate().unwrap();
    let lit = comparison(&s);
    assert_eq!(lit.initial_state_reading, "literal");
    assert!(s.scenario.title().contains("literal"));
    let pomet = lit.controllers.iter().find(|c| c.metrics.id == "pomet").unwrap();
    assert!(pomet.final_norm > 0.1, "Pomet from the lateral offset: {}", pomet.final_norm);
    // On screen: which direction each law was handed, as a unicycle.
    let q = s.scenario.quantities();
    let said = |name: &str| q.iter().find(|q| q.name == name).map(|q| q.value.clone()).unwrap_or_default();
    assert!(said("pomet: as a unicycle").contains("sideways, the hard direction"), "{q:?}");
    assert!(said("smooth: as a unicycle").contains("heading only"), "{q:?}");
}

#[test]
fn brockett_static_feedback_fails_where_the_time_varying_law_settles() {
    // Issue 21, section 3: from the sideways offset (0, 1, 0) of (4.1.1) (the unicycle at
    // y = 1), the static LQR of the linearisation gives u = 0 and stays; chapter 4 settles.
    let s = load("ch4_brockett.toml", &[]);
    let r = comparison(&s);
    let by = |id: &str| r.controllers.iter().find(|c| c.metrics.id == id).unwrap();
    let (stat, tv) = (by("static_lqr"), by("smooth"));
    assert!(stat.final_norm > 0.1, "static LQR: ‖x(T)‖ = {}", stat.final_norm);
    assert!(tv.final_norm < 1e-2, "chapter 4: ‖x(T)‖ = {}", tv.final_norm);
    assert_eq!(stat.initial_state_native, [0.0, 0.0, 1.0], "the lateral offset of (1.3.1)");
    assert!(stat.metrics.pure_feedback && stat.metrics.peak_u1 == 0.0);
    let json = s.scenario.results().to_json_map();
    for c in json["controllers"].as_array().unwrap() {
        assert!(c["final_norm"].is_f64(), "{c}");
    }
    // The view draws the plane of g1(0), g2(0) and the bracket direction it lacks.
    let mut list = DrawList::default();
    s.scenario.draw(0.0, &mut list);
    assert!(list.arrows.len() >= 3 && list.labels.iter().any(|l| l.text.contains("[g₁, g₂](0)")));
    let e = s.scenario.explanation().expect("an explanation");
    assert!(e.caption.contains("Brockett") && e.law.iter().any(|l| l.text.contains("gain 0")));
    // Moved off the bracket axis, the static law still leaves x2 of (4.1.1) frozen.
    let off = comparison(&load("ch4_brockett.toml", &["initial_state=[1.0,0.3,-0.5]"]));
    let stat = off.controllers.iter().find(|c| c.metrics.id == "static_lqr").unwrap();
    assert!(stat.final_norm > 0.1, "{}", stat.final_norm);
}

#[test]
fn chained_titles_follow_a_dragged_start() {
    let mut s = load("ch4_compare.toml", &[]);
    assert!(s.scenario.title().contains("x(0) = (0, 0, 1)"), "{}", s.scenario.title());
    assert!(s.scenario.drag_handle(0, glam::DVec3::new(0.5, -0.25, 1.0)));
    s.scenario.simulate().unwrap();
    assert!(s.scenario.title().contains("x(0) = (0.5, -0.25, 1)"), "{}", s.scenario.title());
}

#[test]
fn ch5_published_cases() {
    // Section 5.3: case 1 t_d = 8, t1 = 6.2146 (text; 6.0958 with exact event location), t2 = 12;
    // case 2 t_d = 2, t1 = 10.0012, t2 = 14.0024 (text; 10.000 and 14.000 here).
    for (file, td, t1, t2, branch) in
        [("ch5_saturated_case1.toml", 8.0, 6.0958, 12.0, 1), ("ch5_saturated_case2.toml", 2.0, 10.0, 14.0, 2)]
    {
        let s = load(file, &[]);
        let r = saturated(&s);
        assert_eq!(r.t_d, td, "{file}");
        let (got_t1, got_t2) = (r.t1.expect("t1 reached"), r.t2.expect("t2 reached"));
        assert!((got_t1 - t1).abs() < 1e-3, "{file}: t1 = {got_t1}");
        assert!((got_t2 - t2).abs() < 1e-3, "{file}: t2 = {got_t2}");
        assert_eq!(r.branch, Some(branch), "{file}");
        assert!(r.inputs_within_bounds);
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
        let norm = r.norm_at_t2.expect("x(t2)");
        assert!(norm < 0.05, "{file}: ‖x(t2)‖ = {norm}");
        // Section 5.2.2: T_m = 4 leaves about 7 %.
        assert!((r.suggested_d.fraction_left - 0.0733).abs() < 1e-3);
    }
}

#[test]
fn ch5_parking_parks_the_car_at_the_origin() {
    let s = load("ch5_parking.toml", &[]);
    let q = s.scenario.final_state();
    assert_eq!(q.len(), 4, "the car's pose (x, y, θ, φ)");
    assert!(q[0].abs() < 1e-6, "x = {}", q[0]);
    assert!(q[1].abs() < 0.01 && q[2].abs() < 0.01 && q[3].abs() < 0.01, "{q:?}");
    assert!(saturated(&s).t2.is_some());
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
    assert_eq!(smooth(&s).initial_state, [0.5, -0.25, 1.0]);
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
