//! Panel tests in a headless egui context, and headless recording to PNG.
#![cfg(feature = "app")]

use std::path::{Path, PathBuf};

use glam::DVec3;
use nhsim::output::record::{record, record_scenario, RecordOptions};
use nhsim::output::OutputError;
use nhsim::render::Gpu;
use nhsim::scene::LoadedScene;
use nhsim::sim::draw::{palette, yaw, DrawList, Glyph, GlyphKind, Polyline, Surface};
use nhsim::sim::draw::{Diagram, DiagramLine, DiagramPoint, DiagramRegion, Marker};
use nhsim::sim::params::{ParamMeta, ParamVisitor, Tunable};
use nhsim::sim::run::Run;
use nhsim::sim::scenario::{PlotSpec, Quantity, Scenario};
use nhsim::sim::SimError;
use nhsim::ui::{app_ui, params_ui, AppState};

// --- a small test scenario: a unicycle driving a circle --------------------------------------

/// Parameters of the circle drive.
#[derive(Debug, Clone, PartialEq)]
struct CircleParams {
    radius: f64,
    speed: f64,
    laps: usize,
    direction: String,
    trail: bool,
    wobble: f64,
}

impl Default for CircleParams {
    fn default() -> Self {
        CircleParams { radius: 3.0, speed: 2.0, laps: 1, direction: "ccw".into(), trail: true, wobble: 0.0 }
    }
}

impl Tunable for CircleParams {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        v.real(ParamMeta::positive("radius", "m", 0.1, 100.0, "circle radius (fails above 50 m)"), &mut self.radius);
        v.real(ParamMeta::positive("speed", "m/s", 0.0, 5.0, "forward speed"), &mut self.speed);
        v.integer(ParamMeta::new("laps", "", 1.0, 10.0, "laps driven"), &mut self.laps);
        v.choice(ParamMeta::new("direction", "", 0.0, 0.0, "turning direction"), &["ccw", "cw"], &mut self.direction);
        v.flag(ParamMeta::new("trail", "", 0.0, 1.0, "draw the trail"), &mut self.trail);
        v.begin_group("noise");
        v.real(ParamMeta::new("wobble", "m", 0.0, 1.0, "radial wobble"), &mut self.wobble);
        v.end_group();
    }
}

/// A unicycle driving `laps` circles.
#[derive(Default)]
struct Circle {
    p: CircleParams,
    run: Run,
}

impl Circle {
    fn pose(&self, t: f64) -> (f64, f64, f64) {
        let x = self.run.value_at("x", t).unwrap_or(0.0);
        let y = self.run.value_at("y", t).unwrap_or(0.0);
        let th = self.run.value_at("theta", t).unwrap_or(0.0);
        (x, y, th)
    }
}

impl Scenario for Circle {
    fn kind(&self) -> &'static str {
        "test_circle"
    }
    fn title(&self) -> String {
        "Test: unicycle on a circle".into()
    }
    fn params(&mut self) -> &mut dyn Tunable {
        &mut self.p
    }
    fn validate(&self) -> Result<(), SimError> {
        if self.p.radius > 50.0 {
            return Err(SimError::invalid("radius", "at most 50 m", self.p.radius));
        }
        Ok(())
    }
    fn simulate_validated(&mut self) -> Result<(), SimError> {
        let mut run = Run::with_signals([("x", "state"), ("y", "state"), ("theta", "state"), ("v", "input")]);
        let d = self.duration();
        let n = 400;
        let sign = if self.p.direction == "cw" { -1.0 } else { 1.0 };
        let w = sign * self.p.speed / self.p.radius;
        for i in 0..=n {
            let t = d * i as f64 / n as f64;
            let r = self.p.radius + self.p.wobble * (5.0 * w * t).sin();
            let a = w * t;
            run.push(t, &[r * a.sin(), sign * r * (1.0 - a.cos()), a, self.p.speed]);
        }
        self.run = run;
        Ok(())
    }
    fn run(&self) -> &Run {
        &self.run
    }
    fn duration(&self) -> f64 {
        if self.p.speed <= 0.0 {
            return 1.0;
        }
        self.p.laps as f64 * std::f64::consts::TAU * self.p.radius / self.p.speed
    }
    fn draw(&self, t: f64, out: &mut DrawList) {
        out.surfaces.push(Surface::Ground { center: [0.0, 0.0], half_extent: 20.0, spacing: 1.0 });
        let (x, y, th) = self.pose(t);
        let p = DVec3::new(x, y, 0.0);
        out.glyphs.push(Glyph {
            kind: GlyphKind::Unicycle { radius: 0.3 },
            p_in_world: p,
            world_from_body: yaw(th),
            color: palette::BLUE,
        });
        if self.p.trail {
            let i = self.run.index_at(t);
            let xs = self.run.signal("x").map(|s| &s.values[..=i]).unwrap_or(&[]);
            let ys = self.run.signal("y").map(|s| &s.values[..=i]).unwrap_or(&[]);
            out.lines.push(Polyline {
                points: xs.iter().zip(ys).map(|(x, y)| DVec3::new(*x, *y, 0.01)).collect(),
                color: palette::ORANGE,
                width: 2.0,
                dashed: false,
            });
        }
        out.focus = Some(p);
    }
    fn plots(&self) -> Vec<PlotSpec> {
        vec![
            PlotSpec::time("State", "m, rad", &["x", "y", "theta"]),
            PlotSpec { xy: vec![("x".into(), "y".into())], ..PlotSpec::time("Path", "y [m]", &[]) },
            // A scenario-computed diagram (as Fig. 6.4's plane is drawn): a shaded curve and marks.
            PlotSpec::diagrams(
                "Plane",
                "c",
                std::sync::Arc::from(vec![Diagram {
                    from: 0.0,
                    caption: "a test diagram".into(),
                    x_label: "b".into(),
                    y_label: "c".into(),
                    x_range: (-1.0, 1.0),
                    y_range: (-1.0, 1.0),
                    regions: vec![DiagramRegion {
                        name: "region".into(),
                        points: vec![[-0.5, -0.5], [0.5, -0.5], [0.5, 0.0], [-0.5, 0.0]],
                        color: [0.2, 0.4, 0.9, 1.0],
                    }],
                    lines: vec![DiagramLine {
                        name: "boundary".into(),
                        points: (0..=20).map(|i| [-1.0 + 0.1 * i as f64, (-1.0 + 0.1 * i as f64).powi(2)]).collect(),
                        color: [0.9, 0.5, 0.1, 1.0],
                        dashed: true,
                        fill_to: Some(1.0),
                    }],
                    points: vec![DiagramPoint {
                        name: "x".into(),
                        at: [0.0, 0.5],
                        marker: Marker::Cross,
                        color: [0.8, 0.2, 0.2, 1.0],
                    }],
                }]),
            ),
        ]
    }
    fn quantities(&self) -> Vec<Quantity> {
        vec![Quantity::new("radius [m]", self.p.radius), Quantity::new("laps", self.p.laps)]
    }
    fn final_state(&self) -> Vec<f64> {
        let (x, y, th) = self.pose(self.duration());
        vec![x, y, th]
    }
    fn results(&self) -> nhsim::sim::scenario::Results {
        nhsim::sim::scenario::Results::Custom(serde_json::Map::new())
    }
}

fn circle() -> Circle {
    let mut c = Circle::default();
    c.simulate().unwrap();
    c
}

// --- headless egui helpers -------------------------------------------------------------------

const SCREEN: egui::Vec2 = egui::vec2(800.0, 600.0);

fn input(time: f64, events: Vec<egui::Event>) -> egui::RawInput {
    egui::RawInput {
        screen_rect: Some(egui::Rect::from_min_size(egui::Pos2::ZERO, SCREEN)),
        time: Some(time),
        events,
        focused: true,
        ..Default::default()
    }
}

/// Runs `params_ui` on `p` in a central panel for one pass; (changed, output).
fn params_pass(
    ctx: &egui::Context,
    p: &mut CircleParams,
    time: f64,
    events: Vec<egui::Event>,
) -> (bool, egui::FullOutput) {
    let mut changed = false;
    let mut out = ctx.run_ui(input(time, events), |ui| {
        egui::CentralPanel::default().show(ui, |ui| {
            changed = params_ui(p, ui);
        });
    });
    out.textures_delta.clear();
    (changed, out)
}

/// Roles and bounds of every node in the accessibility tree update.
fn nodes(out: &egui::FullOutput) -> Vec<(egui::accesskit::Role, Option<egui::accesskit::Rect>)> {
    out.platform_output
        .accesskit_update
        .as_ref()
        .map(|u| u.nodes.iter().map(|(_, n)| (n.role(), n.bounds())).collect())
        .unwrap_or_default()
}

fn count(nodes: &[(egui::accesskit::Role, Option<egui::accesskit::Rect>)], role: egui::accesskit::Role) -> usize {
    nodes.iter().filter(|(r, _)| *r == role).count()
}

#[test]
fn params_ui_makes_one_widget_per_field() {
    let ctx = egui::Context::default();
    ctx.enable_accesskit();
    // A value with more decimals than the slider shows must not be rounded by showing it.
    let mut p = CircleParams { speed: std::f64::consts::FRAC_PI_2, ..CircleParams::default() };
    let mut last = None;
    for i in 0..3 {
        let (changed, out) = params_pass(&ctx, &mut p, i as f64 * 0.1, vec![]);
        assert!(!changed, "nothing was touched, yet a change was reported");
        last = Some(out);
    }
    let n = nodes(last.as_ref().unwrap());
    use egui::accesskit::Role;
    assert_eq!(count(&n, Role::Slider), 3, "radius, speed and noise.wobble: {n:?}");
    assert_eq!(count(&n, Role::CheckBox), 1, "trail");
    assert_eq!(count(&n, Role::ComboBox), 1, "direction");
    assert!(count(&n, Role::SpinButton) >= 1, "laps is a drag value");
    assert_eq!(p, CircleParams { speed: std::f64::consts::FRAC_PI_2, ..CircleParams::default() });
}

#[test]
fn dragging_a_slider_changes_the_value_and_is_reported() {
    let ctx = egui::Context::default();
    ctx.enable_accesskit();
    let mut p = CircleParams::default();
    let (_, out) = params_pass(&ctx, &mut p, 0.0, vec![]);
    let n = nodes(&out);
    // The second slider is `speed` (linear, 0..5 m/s).
    let mut sliders: Vec<_> =
        n.iter().filter_map(|(r, b)| (*r == egui::accesskit::Role::Slider).then_some(*b)).collect();
    sliders.sort_by(|a, b| a.map(|r| r.y0).partial_cmp(&b.map(|r| r.y0)).unwrap());
    let b = sliders[1].expect("slider bounds");
    let y = ((b.y0 + b.y1) / 2.0) as f32;
    let (x0, x1) = (b.x0 as f32 + 2.0, b.x1 as f32 - 2.0);
    let button = |pressed: bool, x: f32| egui::Event::PointerButton {
        pos: egui::pos2(x, y),
        button: egui::PointerButton::Primary,
        pressed,
        modifiers: egui::Modifiers::NONE,
    };
    let mut reported = false;
    let steps: Vec<Vec<egui::Event>> = vec![
        vec![egui::Event::PointerMoved(egui::pos2(x0, y))],
        vec![button(true, x0)],
        vec![egui::Event::PointerMoved(egui::pos2(x1, y))],
        vec![button(false, x1)],
        vec![],
    ];
    for (i, events) in steps.into_iter().enumerate() {
        let (changed, _) = params_pass(&ctx, &mut p, 0.1 * (i + 1) as f64, events);
        reported |= changed;
    }
    assert!(reported, "the drag was not reported as a change");
    assert!(p.speed > 4.5, "dragging to the right end should give about 5 m/s, got {}", p.speed);
    assert!(p.speed <= 5.0);

    // A value changed by the program is shown, and is not reported as a user change.
    p.speed = 1.25;
    let (changed, _) = params_pass(&ctx, &mut p, 1.0, vec![]);
    assert!(!changed);
    assert_eq!(p.speed, 1.25);
}

#[test]
fn app_ui_lays_out_and_keeps_the_last_good_draw_on_error() {
    let ctx = egui::Context::default();
    let mut sc = circle();
    let mut app =
        AppState::new(vec![nhsim::scene::SceneSource::File(PathBuf::from("scenes/circle.toml"))], 0, Some(&sc));
    app.interactive = false;
    let mut out = Default::default();
    for i in 0..5 {
        let raw = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(1280.0, 720.0))),
            time: Some(i as f64 / 60.0),
            ..Default::default()
        };
        let full = ctx.run_pass(raw, |ctx| out = app_ui(ctx, &mut app, Some(&mut sc)));
        let mut full = full;
        full.textures_delta.clear();
    }
    let out: nhsim::ui::AppUiOutput = out;
    // The central view lies between the two side panels and spans the height.
    assert!(out.view_size_px[0] > 300 && out.view_size_px[0] < 1280 - 300, "{:?}", out.view_size_px);
    assert_eq!(out.view_size_px[1], 720);

    app.transport.t = 2.0;
    app.update_draw(&sc);
    let good = app.draw.clone();
    assert_eq!(good.glyphs.len(), 1);
    sc.p.radius = 80.0; // simulate() refuses radii above 50 m
    app.resimulate(&mut sc);
    let err = app.error.clone().expect("the error is shown");
    assert!(err.contains("radius"), "{err}");
    app.transport.t = 3.0;
    app.update_draw(&sc);
    assert_eq!(app.draw, good, "the last good draw list is kept");
    sc.p.radius = 4.0;
    app.resimulate(&mut sc);
    assert!(app.error.is_none());
}

#[test]
fn dragging_the_view_orbits_and_the_wheel_zooms() {
    let ctx = egui::Context::default();
    let mut sc = circle();
    let mut app = AppState::new(vec![], 0, Some(&sc));
    app.interactive = false;
    let before = app.camera;
    let c = egui::pos2(640.0, 360.0); // inside the central view
    let press = |pressed: bool, pos: egui::Pos2| egui::Event::PointerButton {
        pos,
        button: egui::PointerButton::Primary,
        pressed,
        modifiers: egui::Modifiers::NONE,
    };
    let steps = vec![
        vec![],
        vec![egui::Event::PointerMoved(c)],
        vec![press(true, c)],
        vec![egui::Event::PointerMoved(c + egui::vec2(40.0, 0.0))],
        vec![egui::Event::PointerMoved(c + egui::vec2(80.0, 20.0))],
        vec![press(false, c + egui::vec2(80.0, 20.0))],
        vec![egui::Event::MouseWheel {
            unit: egui::MouseWheelUnit::Point,
            delta: egui::vec2(0.0, 100.0),
            phase: egui::TouchPhase::Move,
            source: egui::MouseWheelSource::Wheel,
            modifiers: egui::Modifiers::NONE,
        }],
        vec![],
        vec![],
        vec![],
    ];
    for (i, events) in steps.into_iter().enumerate() {
        let raw = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(1280.0, 720.0))),
            time: Some(i as f64 / 60.0),
            events,
            focused: true,
            ..Default::default()
        };
        let mut full = ctx.run_pass(raw, |ctx| {
            app_ui(ctx, &mut app, Some(&mut sc));
        });
        full.textures_delta.clear();
    }
    assert!((app.camera.yaw - before.yaw).abs() > 0.1, "drag did not orbit: {:?} -> {:?}", before, app.camera);
    assert!(app.camera.pitch > before.pitch, "dragging down raises the eye");
    assert!(app.camera.distance < before.distance, "wheel up did not zoom in");
}

#[test]
fn space_plays_and_arrows_step() {
    let ctx = egui::Context::default();
    let mut sc = circle();
    let mut app = AppState::new(vec![], 0, Some(&sc));
    let key = |key: egui::Key| egui::Event::Key {
        key,
        physical_key: None,
        pressed: true,
        repeat: false,
        modifiers: egui::Modifiers::NONE,
    };
    let mut pass = |i: usize, events: Vec<egui::Event>, app: &mut AppState| {
        let raw = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(1280.0, 720.0))),
            time: Some(i as f64 * 0.05),
            events,
            focused: true,
            ..Default::default()
        };
        let mut full = ctx.run_pass(raw, |ctx| {
            app_ui(ctx, app, Some(&mut sc));
        });
        full.textures_delta.clear();
    };
    pass(0, vec![], &mut app);
    pass(1, vec![key(egui::Key::ArrowRight)], &mut app);
    assert!((app.transport.t - nhsim::ui::STEP_S).abs() < 1e-12, "{}", app.transport.t);
    pass(2, vec![key(egui::Key::Space)], &mut app);
    assert!(app.transport.playing);
    for i in 3..10 {
        pass(i, vec![], &mut app);
    }
    assert!(app.transport.t > nhsim::ui::STEP_S + 0.1, "playing advances the time: {}", app.transport.t);
    pass(10, vec![key(egui::Key::Space)], &mut app);
    assert!(!app.transport.playing);
}

// --- headless recording ----------------------------------------------------------------------

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("nhsim-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn gpu() -> Gpu {
    match Gpu::headless() {
        Ok(g) => g,
        Err(e) => panic!("{e}"),
    }
}

fn check_frames(dir: &Path, n: usize, w: u32, h: u32) {
    for k in 0..n {
        let p = dir.join(format!("frame_{k:05}.png"));
        let img = image::open(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        assert_eq!((img.width(), img.height()), (w, h), "{}", p.display());
    }
    assert!(!dir.join(format!("frame_{n:05}.png")).exists(), "more frames than asked for");
    let tmp: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(tmp.is_empty(), "temporary files left: {tmp:?}");
}

#[test]
fn record_writes_small_frames_and_the_scene() {
    let dir = temp_dir("record");
    let mut scene = LoadedScene {
        source: nhsim::scene::SceneSource::File(PathBuf::from("scenes/circle.toml")),
        path: PathBuf::from("scenes/circle.toml"),
        name: "circle".into(),
        scenario: Box::new(circle()),
        resolved: "[scene]\nname = \"circle\"\n".into(),
    };
    let opts = RecordOptions {
        out_dir: dir.clone(),
        fps: 10.0,
        frames: Some(3),
        width: 160,
        height: 120,
        ..Default::default()
    };
    let summary = record(&mut scene, &opts).unwrap();
    assert_eq!(summary.frames, 3);
    check_frames(&dir, 3, 160, 120);
    assert_eq!(std::fs::read_to_string(dir.join("scene.toml")).unwrap(), scene.resolved);
    // Frames differ as the vehicle moves.
    let a = std::fs::read(dir.join("frame_00000.png")).unwrap();
    let c = std::fs::read(dir.join("frame_00002.png")).unwrap();
    assert_ne!(a, c, "frame 0 and frame 2 are identical");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn record_with_ui_writes_frames() {
    let dir = temp_dir("record-ui");
    let gpu = gpu();
    let mut sc = circle();
    let opts = RecordOptions {
        out_dir: dir.clone(),
        fps: 10.0,
        frames: Some(3),
        width: 320,
        height: 240,
        ui: true,
        ..Default::default()
    };
    let summary = record_scenario(&gpu, &mut sc, None, None, &opts).unwrap();
    assert_eq!(summary.frames, 3);
    check_frames(&dir, 3, 320, 240);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn record_into_an_unwritable_dir_is_an_error() {
    let base = temp_dir("unwritable");
    std::fs::create_dir_all(&base).unwrap();
    let file = base.join("not_a_dir");
    std::fs::write(&file, b"x").unwrap();
    let mut scene = LoadedScene {
        source: nhsim::scene::SceneSource::File(PathBuf::from("scenes/circle.toml")),
        path: PathBuf::from("scenes/circle.toml"),
        name: "circle".into(),
        scenario: Box::new(circle()),
        resolved: String::new(),
    };
    let opts =
        RecordOptions { out_dir: file.join("frames"), frames: Some(3), width: 160, height: 120, ..Default::default() };
    let err = record(&mut scene, &opts).unwrap_err();
    assert!(matches!(err, OutputError::CreateDir { .. }), "{err:?}");
    assert!(err.to_string().contains("not_a_dir"), "{err}");
    std::fs::remove_dir_all(&base).unwrap();
}
