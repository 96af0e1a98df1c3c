//! Issue 17 §6: after a slider change a physics scene streams in: its first simulated second at
//! once, the rest in chunks, the run growing as it comes; streamed to its end it is the one-shot
//! run bit for bit (CSV and JSON), whatever the chunks. A scene that does not stream simulates its
//! whole horizon in `begin_streaming`.

use nhsim::scene::{load_file, LoadedScene};
use std::path::PathBuf;

fn load(name: &str) -> LoadedScene {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes").join(format!("{name}.toml"));
    load_file(&path, &[]).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn csv(s: &LoadedScene) -> Vec<u8> {
    let mut b = Vec::new();
    s.scenario.run().write_csv(&mut b).unwrap();
    b
}

fn json(s: &LoadedScene) -> String {
    serde_json::to_string(&s.scenario.results()).unwrap()
}

#[test]
fn a_physics_scene_streams_in_and_ends_on_the_one_shot_run() {
    for name in ["ch1_car_physics_parking", "ch1_car_physics_saturated", "ch1_unicycle_physics", "ch1_hopper_physics"] {
        let whole = load(name);
        let (want_csv, want_json) = (csv(&whole), json(&whole));
        let mut s = load(name);
        let first = s.scenario.begin_streaming(1.0).unwrap();
        assert!(first.simulated >= 1.0 && !first.is_complete(), "{name}: {first:?}");
        let t = &s.scenario.run().t;
        assert!(*t.last().unwrap() >= 1.0 && *t.last().unwrap() < 1.1, "{name}: the first second, {:?}", t.last());
        // The view draws what is there, and the plots have it.
        let mut d = nhsim::sim::draw::DrawList::default();
        s.scenario.draw(0.5, &mut d);
        assert!(!d.lines.is_empty() && !d.glyphs.is_empty(), "{name}: drawn while streaming");
        let (mut chunks, mut last) = (0, first.simulated);
        loop {
            let p = s.scenario.stream(s.scenario.duration() / 23.0).unwrap();
            chunks += 1;
            assert!(p.simulated > last || p.is_complete(), "{name}: progress {p:?} after {last}");
            let (run, dt) = (s.scenario.run(), whole.scenario.run().t[1]);
            if !p.is_complete() {
                assert!(((run.len() - 1) as f64 * dt - p.simulated).abs() < 1e-9, "{name}: {p:?}");
            } else {
                assert_eq!(run.len(), whole.scenario.run().len());
            }
            last = p.simulated;
            if p.is_complete() {
                break;
            }
            assert!(chunks < 1000, "{name}: does not end");
        }
        assert!(chunks >= 10, "{name}: {chunks} chunks");
        assert!(csv(&s) == want_csv, "{name}: the streamed run is the one-shot run");
        assert_eq!(json(&s), want_json, "{name}");
        // Streaming more after the end changes nothing.
        assert!(s.scenario.stream(1.0).unwrap().is_complete());
        assert!(csv(&s) == want_csv);
    }
}

#[test]
fn a_scene_that_does_not_stream_is_complete_at_once() {
    let whole = load("ch4_smooth");
    let mut s = load("ch4_smooth");
    let p = s.scenario.begin_streaming(1.0).unwrap();
    assert!(p.is_complete() && p.fraction() == 1.0, "{p:?}");
    assert!(csv(&s) == csv(&whole));
}

#[test]
fn bad_input_fails_the_stream_as_it_fails_a_simulation() {
    let mut s = load("ch1_car_physics_parking");
    // μ < 0 through the panel's path: the same error as `simulate`.
    struct Neg;
    impl nhsim::sim::params::ParamVisitor for Neg {
        fn real(&mut self, meta: nhsim::sim::params::ParamMeta<'_>, value: &mut f64) {
            if meta.name == "mu" {
                *value = -1.0;
            }
        }
        fn integer(&mut self, _: nhsim::sim::params::ParamMeta<'_>, _: &mut usize) {}
        fn choice(&mut self, _: nhsim::sim::params::ParamMeta<'_>, _: &[&str], _: &mut String) {}
        fn flag(&mut self, _: nhsim::sim::params::ParamMeta<'_>, _: &mut bool) {}
    }
    s.scenario.params().visit(&mut Neg);
    let streamed = s.scenario.begin_streaming(1.0).unwrap_err().to_string();
    let whole = s.scenario.simulate().unwrap_err().to_string();
    assert_eq!(streamed, whole);
    assert!(streamed.contains("mu"), "{streamed}");
}

/// The app's path: a parameter change re-simulates through `begin_streaming`; each frame adds a
/// share until the run is whole, the timeline's progress rising to 1; the result is the
/// one-shot run.
#[cfg(feature = "app")]
#[test]
fn the_app_streams_a_physics_run_over_frames() {
    use nhsim::ui::AppState;
    let whole = load("ch1_car_physics_parking");
    let mut s = load("ch1_car_physics_parking");
    let mut app = AppState::new(Vec::new(), 0, Some(&*s.scenario));
    app.resimulate(&mut *s.scenario);
    let first = app.streaming.expect("streams");
    assert!(first.simulated >= nhsim::ui::FIRST_STREAMED_S && first.fraction() < 0.1, "{first:?}");
    let mut frames = 0;
    let mut last = first.fraction();
    while app.continue_streaming(&mut *s.scenario) {
        frames += 1;
        let f = app.streaming.unwrap().fraction();
        assert!(f > last, "progress {f} after {last}");
        last = f;
        assert!(frames < 10_000);
    }
    assert!(app.streaming.is_none() && app.error.is_none());
    assert!(frames >= 2, "{frames} frames");
    assert!(csv(&s) == csv(&whole));
}

/// A recording that needs the whole run finishes a stream at once.
#[cfg(feature = "app")]
#[test]
fn finishing_a_stream_gives_the_whole_run_at_once() {
    use nhsim::ui::AppState;
    let whole = load("ch1_unicycle_physics");
    let mut s = load("ch1_unicycle_physics");
    let mut app = AppState::new(Vec::new(), 0, Some(&*s.scenario));
    app.resimulate(&mut *s.scenario);
    assert!(app.streaming.is_some());
    app.finish_streaming(&mut *s.scenario);
    assert!(app.streaming.is_none() && app.error.is_none());
    assert!(csv(&s) == csv(&whole));
}
