//! Links and saved scenes reproduce the state: for every shipped scene, nudging every visited
//! parameter, dragging every handle and (where offered) adding an obstacle gives overrides
//! (`scene::link::SceneState`) that, loaded again from the scene file, give the same state and
//! the same run; the link's text, `nhsim run --link` and `nhsim run --save-scene` agree.

use nhsim::scene::link::{resolved_doc, Link, SceneState};
use nhsim::scene::{SceneSource, TextScene, SHIPPED};
use nhsim::sim::params::{ParamMeta, ParamVisitor};
use std::process::Command;

/// Moves every real parameter a little inside its range.
struct Nudge;

impl ParamVisitor for Nudge {
    fn real(&mut self, meta: ParamMeta<'_>, value: &mut f64) {
        // Steps must divide sampling periods: those stay.
        if matches!(meta.name, "dt" | "sample_period" | "replan_period") {
            return;
        }
        // A step of about 1e-4 relative, into the range: every field changes, few relations break.
        let step = 1e-4 * value.abs().max(1e-2);
        let up = *value + step;
        *value = if meta.accepts(up) { up } else { *value - step };
    }
    fn integer(&mut self, _meta: ParamMeta<'_>, _value: &mut usize) {}
    fn choice(&mut self, _meta: ParamMeta<'_>, _options: &[&str], _value: &mut String) {}
    fn flag(&mut self, _meta: ParamMeta<'_>, _value: &mut bool) {}
}

fn results(l: &nhsim::scene::LoadedScene) -> String {
    let mut v = l.summary_json();
    // The scene's name is not part of the run.
    v.as_object_mut().unwrap().remove("scene");
    v.to_string()
}

/// Nudges every parameter and handle of the scene `source`, and checks that the overrides said
/// for that change give, loaded again from `source`, the same state and the same run.
fn nudged_state_reloads(name: &str, source: &SceneSource, failures: &mut Vec<String>) {
    let mut l = source.load(&[]).unwrap();
    let before = SceneState::of(l.scenario.as_mut());
    l.scenario.params().visit(&mut Nudge);
    for h in l.scenario.handles() {
        let to = h.position + glam::DVec3::new(0.37, -0.21, 0.0);
        l.scenario.drag_handle(h.id, to);
    }
    // "add hill" where the scenario offers it (action 0 of the AUV scenes).
    if l.scenario.actions().first().is_some_and(|a| a.label == "add hill") {
        l.scenario.act(0);
    }
    if let Err(e) = l.scenario.simulate() {
        failures.push(format!("{name}: the nudged scene does not simulate: {e}"));
        return;
    }
    let now = SceneState::of(l.scenario.as_mut());
    let file = resolved_doc(&source.text().unwrap(), name, &[]).unwrap();
    let overrides = now.overrides_for(&before, &file);
    assert!(!overrides.is_empty(), "{name}: nothing changed");
    // Through the link's text, as the page and `nhsim view --link` read it.
    let link = Link::parse(&Link::to_scene(source, overrides.clone(), None).unwrap().to_uri()).unwrap();
    assert_eq!(link.overrides, overrides);
    match link.load() {
        Ok(mut again) => {
            let state = SceneState::of(again.scenario.as_mut());
            if state != now {
                let back = state.overrides_since(&now);
                failures.push(format!("{name}: reloaded state differs: {back:?}"));
            } else if results(&again) != results(&l) {
                failures.push(format!("{name}: the same state gives another run"));
            }
        }
        Err(e) => failures.push(format!("{name}: {e} (overrides {overrides:?})")),
    }
}

#[test]
fn every_change_of_every_shipped_scene_reloads_from_its_overrides() {
    let mut failures = Vec::new();
    for shipped in SHIPPED {
        nudged_state_reloads(shipped.name, &SceneSource::Shipped(shipped), &mut failures);
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn a_change_to_an_array_the_file_leaves_to_its_default_reloads() {
    // The ch8 scenes name `fix_bias` and `center`; without them the scenario fills in defaults,
    // and a nudged element must be said as the whole array (`--set` cannot index a missing one).
    let mut failures = Vec::new();
    for shipped in SHIPPED.iter().filter(|s| ["ch8_auv_current_ekf", "ch8_uav_formation_lossy_wind"].contains(&s.name))
    {
        let text = SceneSource::Shipped(shipped).text().unwrap();
        let kept: Vec<&str> =
            text.lines().filter(|l| !l.starts_with("fix_bias =") && !l.starts_with("center =")).collect();
        assert!(kept.len() < text.lines().count(), "{}: no array line to drop", shipped.name);
        let source = TextScene::source(&format!("{}-defaults", shipped.name), kept.join("\n"));
        nudged_state_reloads(shipped.name, &source, &mut failures);
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn an_unchanged_scene_has_no_overrides() {
    for shipped in SHIPPED.iter().filter(|s| s.name.starts_with("ch2") || s.name.starts_with("ch6_auv_single")) {
        let mut l = SceneSource::Shipped(shipped).load(&[]).unwrap();
        let a = SceneState::of(l.scenario.as_mut());
        l.scenario.simulate().unwrap();
        assert!(SceneState::of(l.scenario.as_mut()).overrides_since(&a).is_empty(), "{}", shipped.name);
    }
}

fn nhsim(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_nhsim")).args(args).output().unwrap()
}

#[test]
fn run_link_save_scene_and_set_agree() {
    let dir = std::env::temp_dir().join(format!("nhsim-links-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let saved = dir.join("saved.toml");
    let set = ["--set", "obstacles.0.xp=45", "--set", "mission.sensing_range=18"];
    let by_set = nhsim(&[&["run", "ch6_auv_single_obstacle", "--json", "-"][..], &set[..]].concat());
    assert!(by_set.status.success(), "{}", String::from_utf8_lossy(&by_set.stderr));
    let link = "nhsim:#scene=ch6_auv_single_obstacle&set=obstacles.0.xp=45&set=mission.sensing_range=18";
    let by_link = nhsim(&["run", link, "--json", "-"]);
    assert!(by_link.status.success(), "{}", String::from_utf8_lossy(&by_link.stderr));
    assert_eq!(by_link.stdout, by_set.stdout);
    let by_flag = nhsim(&["run", "--link", &link.replace("nhsim:", "http://localhost:8000/"), "--json", "-"]);
    assert_eq!(by_flag.stdout, by_set.stdout, "{}", String::from_utf8_lossy(&by_flag.stderr));
    // The saved scene runs the same (its name aside).
    let save =
        nhsim(&[&["run", "ch6_auv_single_obstacle", "--save-scene", saved.to_str().unwrap()][..], &set[..]].concat());
    assert!(save.status.success() && save.stdout.is_empty(), "{}", String::from_utf8_lossy(&save.stderr));
    let text = std::fs::read_to_string(&saved).unwrap();
    assert!(text.contains("xp = 45"), "{text}");
    let from_file = nhsim(&["run", saved.to_str().unwrap(), "--json", "-"]);
    let strip = |o: &[u8]| {
        String::from_utf8_lossy(o).lines().filter(|l| !l.contains("\"scene\"")).collect::<Vec<_>>().join("\n")
    };
    assert_eq!(strip(&from_file.stdout), strip(&by_set.stdout));
    // A bad link is bad input: one line, exit 2.
    let bad = nhsim(&["run", "nhsim:#scene=ch6_auv_single_obstacle&sett=1"]);
    assert_eq!(bad.status.code(), Some(2));
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(err.contains("unknown key `sett`") && err.lines().count() == 1, "{err}");
    let bad = nhsim(&["run", "--link", "#scene=nope"]);
    assert_eq!(bad.status.code(), Some(2), "{}", String::from_utf8_lossy(&bad.stderr));
    std::fs::remove_dir_all(&dir).unwrap();
}
