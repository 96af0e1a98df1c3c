//! The layout's scenario extras: tables, input bars and draggable handles, on a small test
//! scenario, in a headless egui context (and one `record --ui` frame).
#![cfg(feature = "app")]

use std::path::PathBuf;

use glam::DVec3;
use nhsim::output::record::{record_scenario, RecordOptions};
use nhsim::render::Gpu;
use nhsim::sim::draw::{palette, yaw, DrawList, Glyph, GlyphKind, Polyline, Surface};
use nhsim::sim::params::{ParamMeta, ParamVisitor, Tunable};
use nhsim::sim::run::Run;
use nhsim::sim::scenario::{Handle, InputBar, PlotSpec, Quantity, Scenario, Table};
use nhsim::sim::SimError;
use nhsim::ui::{app_ui, project_handles, AppState, AppUiOutput};

/// Where the vehicle starts; it drives in a straight line to the origin.
#[derive(Debug, Clone, PartialEq)]
struct StartParams {
    x: f64,
    y: f64,
}

impl Tunable for StartParams {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        v.real(ParamMeta::new("x", "m", -20.0, 20.0, "start x (fails beyond 15 m)"), &mut self.x);
        v.real(ParamMeta::new("y", "m", -20.0, 20.0, "start y"), &mut self.y);
    }
}

/// A unicycle driving from its start to the origin with saturated inputs, with a Table 4.1
/// look-alike.
struct Homing {
    p: StartParams,
    run: Run,
    simulations: usize,
}

const LIMIT: f64 = 1.0;

impl Homing {
    fn new() -> Self {
        let mut h = Homing { p: StartParams { x: -4.0, y: 2.0 }, run: Run::default(), simulations: 0 };
        h.simulate().unwrap();
        h
    }
}

impl Scenario for Homing {
    fn kind(&self) -> &'static str {
        "test_homing"
    }
    fn title(&self) -> String {
        "Test: homing with bounded inputs".into()
    }
    fn params(&mut self) -> &mut dyn Tunable {
        &mut self.p
    }
    fn validate(&self) -> Result<(), SimError> {
        if self.p.x.abs() > 15.0 {
            return Err(SimError::invalid("x", "within ±15 m", self.p.x));
        }
        Ok(())
    }
    fn simulate_validated(&mut self) -> Result<(), SimError> {
        self.simulations += 1;
        let mut run = Run::with_signals([("x", "state"), ("y", "state"), ("u1", "input"), ("u2", "input")]);
        let n = 200;
        for i in 0..=n {
            let t = self.duration() * i as f64 / n as f64;
            let s = (-t).exp();
            let u1 = (2.0 * (-t).exp()).min(LIMIT);
            let u2 = (3.0 * t.sin()).clamp(-LIMIT, LIMIT);
            run.push(t, &[self.p.x * s, self.p.y * s, u1, u2]);
        }
        self.run = run;
        Ok(())
    }
    fn run(&self) -> &Run {
        &self.run
    }
    fn duration(&self) -> f64 {
        5.0
    }
    fn draw(&self, t: f64, out: &mut DrawList) {
        out.surfaces.push(Surface::Ground { center: [0.0, 0.0], half_extent: 8.0, spacing: 1.0 });
        let p = DVec3::new(self.run.value_at("x", t).unwrap_or(0.0), self.run.value_at("y", t).unwrap_or(0.0), 0.0);
        out.glyphs.push(Glyph {
            kind: GlyphKind::Unicycle { radius: 0.3 },
            p_in_world: p,
            world_from_body: yaw(0.0),
            color: palette::BLUE,
        });
        out.lines.push(Polyline {
            points: vec![DVec3::new(self.p.x, self.p.y, 0.01), DVec3::new(0.0, 0.0, 0.01)],
            color: palette::ORANGE,
            width: 2.0,
            dashed: true,
        });
    }
    fn plots(&self) -> Vec<PlotSpec> {
        vec![PlotSpec::time("States", "m", &["x", "y"]), PlotSpec::time("Inputs", "", &["u1", "u2"])]
    }
    fn quantities(&self) -> Vec<Quantity> {
        vec![Quantity::new("start", format!("({}, {})", self.p.x, self.p.y))]
    }
    fn final_state(&self) -> Vec<f64> {
        vec![]
    }
    fn results(&self) -> nhsim::sim::scenario::Results {
        nhsim::sim::scenario::Results::Custom(serde_json::Map::new())
    }
    fn tables(&self) -> Vec<Table> {
        let columns = [
            "controller",
            "settling 2 % (s)",
            "settling 5 % (s)",
            "peak |u1|",
            "peak |u2|",
            "largest jump",
            "sign changes",
            "pure feedback",
        ];
        let names = ["smooth (ARE)", "smooth (DRE)", "σ-process", "Pomet", "ρ-exp", "periodic", "open loop"];
        vec![Table {
            title: "Table 4.1 (measured)".into(),
            columns: columns.iter().map(|s| s.to_string()).collect(),
            rows: names
                .iter()
                .enumerate()
                .map(|(i, n)| {
                    let k = i as f64;
                    vec![
                        n.to_string(),
                        format!("{:.2}", 3.0 + k),
                        format!("{:.2}", 2.0 + k),
                        format!("{:.3}", 0.5 + 0.1 * k),
                        format!("{:.3}", 1.5 - 0.1 * k),
                        format!("{:.3}", 0.01 * k),
                        format!("{}", i * 2),
                        if i % 2 == 0 { "yes" } else { "no" }.to_string(),
                    ]
                })
                .collect(),
            note: "settling: time after which ‖x‖ stays below 2 % / 5 % of ‖x(0)‖".into(),
        }]
    }
    fn input_bars(&self, t: f64) -> Vec<InputBar> {
        ["u1", "u2"].iter().map(|n| InputBar::new(n, self.run.value_at(n, t).unwrap_or(0.0), LIMIT)).collect()
    }
    fn handles(&self) -> Vec<Handle> {
        vec![Handle { id: 7, label: "start (drag to move)".into(), position: DVec3::new(self.p.x, self.p.y, 0.0) }]
    }
    fn drag_handle(&mut self, id: usize, to: DVec3) -> bool {
        if id != 7 || (to.x == self.p.x && to.y == self.p.y) {
            return false;
        }
        self.p.x = to.x;
        self.p.y = to.y;
        true
    }
}

const SCREEN: egui::Vec2 = egui::vec2(1280.0, 720.0);

/// Runs one pass of the app layout; the layout's output and the accessibility labels and values.
fn pass(
    ctx: &egui::Context,
    app: &mut AppState,
    sc: &mut Homing,
    i: usize,
    events: Vec<egui::Event>,
) -> (AppUiOutput, Vec<String>) {
    let raw = egui::RawInput {
        screen_rect: Some(egui::Rect::from_min_size(egui::Pos2::ZERO, SCREEN)),
        time: Some(i as f64 / 60.0),
        events,
        focused: true,
        ..Default::default()
    };
    let mut out = AppUiOutput::default();
    let mut full = ctx.run_pass(raw, |ctx| out = app_ui(ctx, app, Some(&mut *sc)));
    full.textures_delta.clear();
    let texts = full
        .platform_output
        .accesskit_update
        .map(|u| {
            u.nodes
                .iter()
                .flat_map(|(_, n)| [n.label().map(str::to_string), n.value().map(str::to_string)])
                .flatten()
                .collect()
        })
        .unwrap_or_default();
    (out, texts)
}

#[test]
fn tables_and_input_bars_are_shown() {
    let ctx = egui::Context::default();
    ctx.enable_accesskit();
    let mut sc = Homing::new();
    let mut app =
        AppState::new(vec![nhsim::scene::SceneSource::File(PathBuf::from("scenes/homing.toml"))], 0, Some(&sc));
    app.interactive = false;
    app.transport.t = 1.0; // u2 = 3 sin 1 is clipped to the bound
    let mut texts = Vec::new();
    for i in 0..4 {
        texts = pass(&ctx, &mut app, &mut sc, i, vec![]).1;
    }
    let has = |s: &str| texts.iter().any(|t| t.contains(s));
    assert!(has("Table 4.1 (measured)"), "table title missing: {texts:?}");
    assert!(has("σ-process") && has("open loop"), "table rows missing");
    assert!(has("pure\nfeedback") || has("pure feedback"), "header missing");
    assert!(has("settling: time after which"), "note missing");
    assert!(has("at bound"), "u2 is at its bound at t = 1 s: {texts:?}");
    assert!(has("Inputs"), "input bars section missing");
    // At 3 s, u1 = 2 e^{-3} ≈ 0.10 and u2 = 3 sin 3 ≈ 0.42: neither is at its bound.
    app.transport.t = 3.0;
    let texts = pass(&ctx, &mut app, &mut sc, 5, vec![]).1;
    assert!(!texts.iter().any(|t| t.contains("at bound")), "no input is at its bound at 3 s");
}

#[test]
fn dragging_a_handle_moves_it_and_resimulates_instead_of_orbiting() {
    let ctx = egui::Context::default();
    let mut sc = Homing::new();
    let mut app = AppState::new(vec![], 0, Some(&sc));
    app.interactive = false;
    pass(&ctx, &mut app, &mut sc, 0, vec![]);
    let (out, _) = pass(&ctx, &mut app, &mut sc, 1, vec![]);
    let view = egui::Rect::from_min_size(
        egui::pos2(out.view_origin_px[0] as f32, out.view_origin_px[1] as f32),
        egui::vec2(out.view_size_px[0] as f32, out.view_size_px[1] as f32),
    );
    let camera = app.camera;
    let at = project_handles(&app.camera, &sc.handles(), view)[0].expect("the handle is in view");
    // Press 5 points off the ring's centre (within the pick radius), drag 60 points right.
    let start = at + egui::vec2(5.0, 0.0);
    let end = start + egui::vec2(60.0, 0.0);
    let press = |pressed: bool, pos: egui::Pos2| egui::Event::PointerButton {
        pos,
        button: egui::PointerButton::Primary,
        pressed,
        modifiers: egui::Modifiers::NONE,
    };
    let sims = sc.simulations;
    let before = sc.p.clone();
    let steps = vec![
        vec![egui::Event::PointerMoved(start)],
        vec![press(true, start)],
        vec![egui::Event::PointerMoved(start + egui::vec2(20.0, 0.0))],
        vec![egui::Event::PointerMoved(end)],
        vec![press(false, end)],
        vec![],
    ];
    let mut resimulated = false;
    for (i, events) in steps.into_iter().enumerate() {
        let (o, _) = pass(&ctx, &mut app, &mut sc, 2 + i, events);
        resimulated |= o.resimulated;
    }
    assert_eq!(app.camera, camera, "dragging a handle must not move the camera");
    assert!(resimulated && sc.simulations > sims, "the drag did not re-simulate");
    assert_ne!(sc.p, before, "the handle did not move");
    assert!(app.handle_drag.is_none(), "the drag ended with the release");
    // The handle is now under the pointer where the drag ended (the ray met its plane there).
    let now = project_handles(&app.camera, &sc.handles(), view)[0].unwrap();
    assert!(now.distance(end) < 0.5, "handle at {now:?}, drag ended at {end:?}");
    // The run starts where the handle now is.
    let x0 = sc.run().signal("x").unwrap().values[0];
    assert!((x0 - sc.p.x).abs() < 1e-12);

    // A press away from the handle orbits as before.
    let far = at + egui::vec2(0.0, 120.0);
    let steps = vec![
        vec![egui::Event::PointerMoved(far)],
        vec![press(true, far)],
        vec![egui::Event::PointerMoved(far + egui::vec2(40.0, 0.0))],
        vec![egui::Event::PointerMoved(far + egui::vec2(80.0, 0.0))],
        vec![press(false, far + egui::vec2(80.0, 0.0))],
    ];
    let p = sc.p.clone();
    for (i, events) in steps.into_iter().enumerate() {
        pass(&ctx, &mut app, &mut sc, 20 + i, events);
    }
    assert_eq!(sc.p, p, "a drag off the handle must not move it");
    assert!((app.camera.yaw - camera.yaw).abs() > 0.1, "a drag off the handle orbits");
}

#[test]
fn a_drag_that_fails_to_simulate_shows_the_error_and_keeps_the_last_frame() {
    let ctx = egui::Context::default();
    let mut sc = Homing::new();
    let mut app = AppState::new(vec![], 0, Some(&sc));
    app.interactive = false;
    pass(&ctx, &mut app, &mut sc, 0, vec![]);
    app.transport.t = 1.0;
    app.update_draw(&sc);
    let good = app.draw.clone();
    // What a drag past 15 m does: the scenario takes the move, simulate() refuses it.
    assert!(sc.drag_handle(7, DVec3::new(16.0, 0.0, 0.0)));
    app.resimulate(&mut sc);
    assert!(app.error.as_deref().is_some_and(|e| e.contains('x')), "{:?}", app.error);
    app.update_draw(&sc);
    assert_eq!(app.draw, good);
}

#[test]
fn record_ui_frame_shows_the_extras() {
    let dir = std::env::temp_dir().join(format!("nhsim-test-{}-ui-extras", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let gpu = Gpu::headless().unwrap_or_else(|e| panic!("{e}"));
    let mut sc = Homing::new();
    let opts = RecordOptions {
        out_dir: dir.clone(),
        fps: 1.0,
        duration: Some(1.0),
        width: 1280,
        height: 720,
        ui: true,
        ..Default::default()
    };
    let s = record_scenario(&gpu, &mut sc, None, None, &opts).unwrap();
    assert_eq!(s.frames, 2);
    let img = image::open(dir.join("frame_00001.png")).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (1280, 720));
    // The bar at its bound is red somewhere in the left panel.
    let red = img.enumerate_pixels().filter(|(x, _, p)| *x < 320 && p[0] > 190 && p[1] < 80 && p[2] < 80).count();
    assert!(red > 50, "no red 'at bound' bar in the left panel ({red} red pixels)");
    if std::env::var_os("NHSIM_KEEP_FRAMES").is_none() {
        std::fs::remove_dir_all(&dir).unwrap();
    } else {
        eprintln!("frames kept in {}", dir.display());
    }
}
