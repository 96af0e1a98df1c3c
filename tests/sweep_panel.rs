//! The app's sweep panel (issue 19, section 2): the chapter-4 basin map fills on background
//! threads while passes go on, agrees with single runs, and restarts when a gain changes.
#![cfg(feature = "app")]

use nhsim::scene::SceneSource;
use nhsim::sweep::live;
use nhsim::ui::sweep_panel::{sweep_panel_ui, SweepPanel};

fn pass(
    ctx: &egui::Context,
    t: f64,
    panel: &mut SweepPanel,
    source: &SceneSource,
    sc: &mut dyn nhsim::sim::scenario::Scenario,
) -> bool {
    let raw = egui::RawInput {
        screen_rect: Some(egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(400.0, 700.0))),
        time: Some(t),
        ..Default::default()
    };
    let mut changed = false;
    let mut out = ctx.run_ui(raw, |ui| {
        egui::CentralPanel::default().show(ui, |ui| changed = sweep_panel_ui(ui, panel, source, sc));
    });
    out.textures_delta.clear();
    changed
}

/// Passes until the map is full (at most `seconds`); the passes made.
fn fill(
    ctx: &egui::Context,
    panel: &mut SweepPanel,
    source: &SceneSource,
    sc: &mut dyn nhsim::sim::scenario::Scenario,
    seconds: f64,
) -> usize {
    let t0 = std::time::Instant::now();
    let mut passes = 0;
    while t0.elapsed().as_secs_f64() < seconds {
        pass(ctx, passes as f64 / 60.0, panel, source, sc);
        passes += 1;
        if panel.progress().is_some_and(|(d, n)| d == n) {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    passes
}

#[test]
fn the_basin_map_fills_in_the_background_and_restarts_on_a_gain_change() {
    let source = SceneSource::shipped("ch4_smooth").unwrap();
    let set: Vec<String> = vec!["sim.dt=0.01".into(), "sim.duration=5".into()];
    let mut loaded = source.load(&set).unwrap();
    let sc = loaded.scenario.as_mut();
    let ctx = egui::Context::default();
    let mut panel = SweepPanel::default();
    panel.enabled = true;
    panel.size = 8;
    let passes = fill(&ctx, &mut panel, &source, sc, 120.0);
    assert_eq!(panel.progress(), Some((64, 64)), "the map fills");
    assert!(passes > 2, "the passes went on while it filled ({passes})");
    let (x, y, metric) = panel.mapped();
    assert_eq!((x.as_str(), y.as_str(), metric.as_str()), ("initial_state.1", "initial_state.2", "settling_time_2pct"));
    // A cell is the run with its two values (the ranges default to x ± 2 max(|x|, 1)).
    let (xs, ys) = (panel.x_range, panel.y_range);
    let v = |r: (f64, f64), i: usize| (r.0 * (7 - i) as f64 + r.1 * i as f64) / 7.0;
    let (i, j) = (3, 6);
    let mut cell_set = set.clone();
    cell_set.push(format!("initial_state.1={:?}", v(xs, i)));
    cell_set.push(format!("initial_state.2={:?}", v(ys, j)));
    let single = source.load(&cell_set).unwrap().summary_json();
    match (panel.cell(i, j), single["settling_time_2pct"].as_f64()) {
        (Some(Ok(a)), Some(b)) => assert_eq!(a, b),
        (Some(Err(_)), None) => {}
        other => panic!("cell ({i}, {j}): {other:?}"),
    }
    // Dragging a gain restarts the map from empty.
    let (_, reals) = live::snapshot(sc.params());
    let alpha = reals.iter().find(|p| p.path == "controller.alpha").unwrap().index;
    assert!(live::apply(sc.params(), None, &[(alpha, 1.5)]));
    sc.simulate().unwrap();
    pass(&ctx, 100.0, &mut panel, &source, sc);
    let (done, all) = panel.progress().unwrap();
    assert!(done < all, "the map restarted ({done} of {all})");
    fill(&ctx, &mut panel, &source, sc, 120.0);
    assert_eq!(panel.progress(), Some((64, 64)));
    let mut faster = cell_set.clone();
    faster.push("controller.alpha=1.5".into());
    let single = source.load(&faster).unwrap().summary_json();
    if let (Some(Ok(a)), Some(b)) = (panel.cell(i, j), single["settling_time_2pct"].as_f64()) {
        assert_eq!(a, b, "the restarted map uses the new gain");
    }
    // Switched off, no threads run.
    panel.enabled = false;
    pass(&ctx, 200.0, &mut panel, &source, sc);
    assert_eq!(panel.progress(), None);
}
