//! What the scenes teach (issue 21): the parking scene's stages and chained plots, and every
//! scene's "What you see" text.

use nhsim::sim::scenario::PlotSpec;
use std::path::PathBuf;

fn load(name: &str, set: &[&str]) -> nhsim::scene::LoadedScene {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes").join(format!("{name}.toml"));
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    nhsim::scene::load_file(&path, &set).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn the_chained_tab_plots_the_plans_exactly() {
    let scene = load("ch3_parallel_parking", &[]);
    let plots = scene.scenario.plots();
    let chained: Vec<&PlotSpec> =
        plots.iter().filter(|p| p.group == nhsim::sim::scenario::parking_views::CHAINED_GROUP).collect();
    assert_eq!(chained.len(), 7, "stages, z1..z4, u1, u2");
    // z4 = y of every method ends at the goal's 2.5 m; the stage rows are one per method.
    for c in &chained[4].marks.curves {
        let last = c.points.last().unwrap();
        assert!((last[1] - 2.5).abs() < 1e-9, "{}: {last:?}", c.name);
    }
    assert_eq!(chained[0].marks.bands.len(), 3 + 6 + 2);
    let phi = plots.iter().find(|p| p.title.starts_with("Steering φ")).unwrap();
    assert_eq!(phi.marks.levels.len(), 2);
}

/// Every shipped scene, by name.
fn shipped() -> Vec<String> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| {
            let p = e.unwrap().path();
            (p.extension()? == "toml").then(|| p.file_stem().unwrap().to_string_lossy().into_owned())
        })
        .collect();
    names.sort();
    names
}

#[test]
fn every_scene_explains_itself_with_numbered_equations() {
    for name in shipped() {
        let s = load(&name, &[]);
        let e = s.scenario.explanation().unwrap_or_else(|| panic!("{name}: no explanation"));
        assert!(e.caption.len() > 200, "{name}: a caption of a paragraph");
        assert!(!e.model.is_empty() && !e.law.is_empty(), "{name}: model and law");
        for eq in e.model.iter().chain(&e.law) {
            assert!(!eq.number.is_empty(), "{name}: {} has no equation number", eq.label);
            assert!(!eq.text.contains('?') && !eq.text.contains("NaN"), "{name}: {}", eq.text);
        }
    }
}

#[cfg(feature = "app")]
#[test]
fn the_explanations_use_only_glyphs_the_ui_fonts_have() {
    let ctx = nhsim::ui::new_context();
    let mut full = ctx.run_pass(egui::RawInput::default(), |_| {});
    full.textures_delta.clear();
    let font = egui::FontId::proportional(14.0);
    for name in shipped() {
        let e = load(&name, &[]).scenario.explanation().unwrap();
        let texts = std::iter::once(&e.caption)
            .chain(e.notes.iter())
            .chain(e.model.iter().chain(&e.law).flat_map(|q| [&q.label, &q.text]));
        for t in texts {
            for (_, run) in nhsim::sim::scenario::explain::runs(t) {
                let missing: String = ctx.fonts_mut(|f| run.chars().filter(|c| !f.has_glyph(&font, *c)).collect());
                assert!(missing.is_empty(), "{name}: no glyph for {missing:?} in {t:?}");
            }
        }
    }
}

#[cfg(feature = "app")]
#[test]
fn the_ui_scale_is_remembered_in_a_settings_file() {
    use nhsim::app::settings::{load_from, save_to, Settings, FILE_NAME};
    let dir = std::env::temp_dir().join(format!("nhsim-settings-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(load_from(&dir), Settings::default(), "no file: the defaults");
    save_to(&dir, &Settings { ui_scale: 1.5 }).unwrap();
    assert_eq!(load_from(&dir).ui_scale, 1.5);
    // Out of range is clamped; a broken file gives the defaults, never an error.
    save_to(&dir, &Settings { ui_scale: 40.0 }).unwrap();
    assert_eq!(load_from(&dir).ui_scale, 3.0);
    std::fs::write(dir.join(FILE_NAME), "ui_scale = \"big\"").unwrap();
    assert_eq!(load_from(&dir), Settings::default());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[cfg(feature = "app")]
#[test]
fn ctrl_plus_enlarges_the_ui() {
    let ctx = nhsim::ui::new_context();
    let key = |k: egui::Key| egui::Event::Key {
        key: k,
        physical_key: None,
        pressed: true,
        repeat: false,
        modifiers: egui::Modifiers::COMMAND,
    };
    for (i, events) in [vec![], vec![key(egui::Key::Plus)], vec![]].into_iter().enumerate() {
        let raw = egui::RawInput { time: Some(i as f64 / 60.0), events, ..Default::default() };
        let mut full = ctx.run_pass(raw, |_| {});
        full.textures_delta.clear();
    }
    assert!(ctx.zoom_factor() > 1.05, "zoom {}", ctx.zoom_factor());
}
