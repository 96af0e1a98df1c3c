//! The whole app layout, shared by the window and `record --ui` so both show the same thing.
//!
//! Left panel: scene picker, transport, view options, input bars (when the scenario has bounded
//! inputs), parameters, quantities. Right panel: plots, and the scenario's tables under them.
//! Central area: the 3D view, an image of the renderer's target texture, with mouse camera
//! control (left-drag orbit, right/middle-drag pan, wheel zoom) and the scenario's draggable
//! handles (a left-press on a handle's ring drags it in the horizontal plane through it).

use crate::render::{run_bounds, Camera, FIT_SAMPLES};
use crate::scene::SceneSource;
use crate::sim::draw::DrawList;
use crate::sim::scenario::{Progress, Scenario};

use super::explain::explanation_panel_ui;
use super::{input_bars_ui, params_ui, plots_ui, quantities_ui, scene_picker_ui, table_ui, transport_ui, Transport};

/// Width of the left (controls) panel, in points.
pub const LEFT_PANEL_WIDTH: f32 = 310.0;
/// Width of the right (plots) panel, in points.
pub const RIGHT_PANEL_WIDTH: f32 = 380.0;
/// Background of the 3D view area while no image is available.
const VIEW_BACKGROUND: egui::Color32 = egui::Color32::from_rgb(30, 32, 36);
/// Camera rotation per point of mouse drag (rad).
const ORBIT_RAD_PER_POINT: f64 = 0.008;
/// Logarithmic zoom per point of scroll (one wheel notch is about 50 points: ×1.13).
const ZOOM_PER_POINT: f64 = 0.0025;
/// A left-press within this distance (points) of a handle's ring drags the handle.
pub const HANDLE_PICK_RADIUS: f32 = 12.0;
/// Radius of a handle's ring (points); larger while hovered or dragged.
const HANDLE_RING_RADIUS: f32 = 7.0;
/// Largest share of the plots panel's height the tables take.
const TABLES_MAX_SHARE: f32 = 0.55;
/// Height of the "What you see" panel under the 3D view (points), before the user resizes it.
const EXPLAIN_HEIGHT: f32 = 190.0;
/// Largest share of the window's height the "What you see" panel may take.
const EXPLAIN_MAX_SHARE: f32 = 0.6;
/// Smallest width of the plots panel (points) when the scenario has tables.
const RIGHT_PANEL_WIDTH_WITH_TABLES: f32 = 440.0;

/// The handle being dragged: its id and the height of the horizontal plane it moves in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandleDrag {
    /// [`crate::sim::scenario::Handle::id`].
    pub id: usize,
    /// z of the drag plane (display coordinates): the handle's height when the drag began.
    pub plane_z: f64,
}

/// Everything the app layout keeps between frames (the scenario itself is passed separately,
/// because the recorder borrows it).
pub struct AppState {
    /// Scene files offered by the picker.
    pub scenes: Vec<SceneSource>,
    /// Index of the current scene in `scenes`.
    pub scene_index: usize,
    /// Timeline state.
    pub transport: Transport,
    /// The 3D camera.
    pub camera: Camera,
    /// Keep the camera centred on the draw list's focus point.
    pub follow: bool,
    /// The last error (simulation or scene loading), shown in red in the left panel.
    pub error: Option<String>,
    /// The egui texture showing the 3D view, once registered.
    pub view_texture: Option<egui::TextureId>,
    /// Handle keyboard shortcuts and advance the time while playing (off when recording).
    pub interactive: bool,
    /// The last good draw list, at [`Transport::t`].
    pub draw: DrawList,
    /// Width / height of the 3D view, from the last layout.
    pub view_aspect: f64,
    /// Fit the camera to the run at the next layout (once the view's aspect is known).
    pub fit_pending: bool,
    /// The caller composites the 3D view and the panel backgrounds itself (it clears the frame
    /// to [`egui::Visuals::panel_fill`] and copies the view to [`AppUiOutput::view_origin_px`]);
    /// the layout then paints neither. Large egui fills are slow on software GPUs, so the
    /// recorder uses this; the result looks the same.
    pub composite_view: bool,
    /// The handle being dragged in the view, if any (a left-drag then moves it, not the camera).
    pub handle_drag: Option<HandleDrag>,
    /// The sweep panel (a map of a metric over two parameters, filled in the background).
    pub sweep: super::sweep_panel::SweepPanel,
    /// The lesson being worked through, if any.
    pub lesson: Option<super::lesson::LessonSession>,
    /// The scene and settings loaded now (what "reset parameters" loads again).
    pub current: Option<super::lesson::LoadRequest>,
    /// A jump to the next (1) or previous (−1) stage asked for by a key.
    pub stage_request: Option<i32>,
    /// A camera preset asked for by a key, applied once the scenario is at hand.
    pub camera_request: Option<CameraRequest>,
    /// Show the "What you see" panel under the 3D view (for scenarios that explain themselves).
    pub show_explanation: bool,
    /// False after a failed simulation: the view keeps the last good draw list.
    sim_ok: bool,
    /// How far a run streaming in after a parameter change has got (physics scenes); `None`
    /// once complete.
    pub streaming: Option<Progress>,
    /// Simulated seconds asked for per frame while streaming, adapted to [`STREAM_FRAME_S`].
    stream_chunk: f64,
}

/// The simulated time shown at once after a parameter change, s (issue 17: the first second
/// within one frame; the rest streams in).
pub const FIRST_STREAMED_S: f64 = 1.0;

/// Wall time a frame spends on a streaming run, s (the rest of a 16 ms frame draws it).
pub const STREAM_FRAME_S: f64 = 0.008;

/// A camera preset.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CameraRequest {
    /// The whole run, seen obliquely.
    Fit,
    /// The whole run from straight above.
    Top,
}

/// What one pass of [`app_ui`] asks of its caller.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AppUiOutput {
    /// Size of the 3D view in physical pixels: the caller renders the scene at this size.
    pub view_size_px: [u32; 2],
    /// Top-left corner of the 3D view in physical pixels.
    pub view_origin_px: [u32; 2],
    /// The scene the user picked, as an index into [`AppState::scenes`].
    pub picked_scene: Option<usize>,
    /// True when a parameter changed and the scenario was re-simulated during this pass.
    pub resimulated: bool,
    /// A scene to load with its settings (a lesson's step, or "reset parameters").
    pub load: Option<super::lesson::LoadRequest>,
}

impl AppState {
    /// State for `scenario`, with the camera fitted to its whole run.
    pub fn new(scenes: Vec<SceneSource>, scene_index: usize, scenario: Option<&dyn Scenario>) -> Self {
        let mut s = AppState {
            scenes,
            scene_index,
            transport: Transport::default(),
            camera: Camera::default(),
            follow: false,
            error: None,
            view_texture: None,
            interactive: true,
            draw: DrawList::default(),
            view_aspect: 16.0 / 9.0,
            fit_pending: true,
            composite_view: false,
            handle_drag: None,
            sweep: Default::default(),
            show_explanation: true,
            camera_request: None,
            stage_request: None,
            lesson: None,
            current: None,
            sim_ok: scenario.is_some_and(|sc| !sc.run().is_empty()),
            streaming: None,
            stream_chunk: 0.5,
        };
        if let Some(sc) = scenario {
            s.fit(sc);
            s.update_draw(sc);
        }
        s
    }

    /// Restarts the timeline and the camera for a newly loaded scenario.
    pub fn reset_for(&mut self, scenario: &dyn Scenario) {
        self.transport.t = 0.0;
        self.transport.playing = false;
        self.error = None;
        self.handle_drag = None;
        self.streaming = None;
        self.sim_ok = !scenario.run().is_empty();
        self.fit(scenario);
        self.fit_pending = true;
        self.update_draw(scenario);
    }

    /// Looks straight down on the whole run (small planar displacements are easiest to see
    /// from above).
    pub fn top_view(&mut self, scenario: &dyn Scenario) {
        if let Some((lo, hi)) = run_bounds(scenario, FIT_SAMPLES) {
            self.camera = Camera::top_down(lo, hi, self.view_aspect);
        }
    }

    /// Fits the camera to the bounds of the whole run, for the view's current aspect.
    pub fn fit(&mut self, scenario: &dyn Scenario) {
        if let Some((lo, hi)) = run_bounds(scenario, FIT_SAMPLES) {
            self.camera.fit_view(lo, hi, self.view_aspect);
        }
    }

    /// Re-simulates after a parameter change; on failure keeps the last good draw list and
    /// records the error for the panel. Never panics.
    /// A scenario that streams (the physics scenes) shows its first [`FIRST_STREAMED_S`] at once
    /// and the rest over the next frames ([`AppState::continue_streaming`]).
    pub fn resimulate(&mut self, scenario: &mut dyn Scenario) {
        match scenario.begin_streaming(FIRST_STREAMED_S) {
            Ok(p) => {
                self.error = None;
                self.sim_ok = true;
                self.streaming = (!p.is_complete()).then_some(p);
                self.transport.clamp(scenario.duration());
            }
            Err(e) => {
                self.error = Some(format!("simulation failed: {e}"));
                self.sim_ok = false;
                self.streaming = None;
            }
        }
    }

    /// The rest of a run streaming in, at once (before a recording that needs all of it).
    pub fn finish_streaming(&mut self, scenario: &mut dyn Scenario) {
        while self.streaming.is_some() {
            let r = scenario.stream(f64::INFINITY);
            self.after_stream(r);
        }
    }

    /// One frame's share of a run streaming in: about [`STREAM_FRAME_S`] of wall time (the
    /// simulated seconds asked for adapt to what the last frame took). True while more is to come.
    pub fn continue_streaming(&mut self, scenario: &mut dyn Scenario) -> bool {
        if self.streaming.is_none() {
            return false;
        }
        let t0 = web_time::Instant::now();
        let r = scenario.stream(self.stream_chunk);
        let took = t0.elapsed().as_secs_f64().max(1e-6);
        self.stream_chunk = (self.stream_chunk * (STREAM_FRAME_S / took).clamp(0.5, 2.0)).clamp(0.02, 30.0);
        self.after_stream(r);
        self.streaming.is_some()
    }

    /// How far a stream has got, or its error for the panel.
    fn after_stream(&mut self, r: Result<Progress, crate::sim::SimError>) {
        match r {
            Ok(p) => self.streaming = (!p.is_complete()).then_some(p),
            Err(e) => {
                self.error = Some(format!("simulation failed: {e}"));
                self.sim_ok = false;
                self.streaming = None;
            }
        }
    }

    /// Refreshes [`AppState::draw`] at the current time (unless the last simulation failed) and
    /// moves the camera to the focus point when following.
    pub fn update_draw(&mut self, scenario: &dyn Scenario) {
        if self.sim_ok {
            self.draw.clear();
            scenario.draw(self.transport.t, &mut self.draw);
            self.draw.retain_finite();
        }
        if self.follow {
            if let Some(p) = self.draw.focus {
                self.camera.follow(self.draw.frame.display(p));
            }
        }
    }
}

/// Lays out the whole app for one egui pass (call it inside `Context::run_pass`): panels,
/// parameter edits (re-simulating at once), keyboard shortcuts and camera control in the view.
pub fn app_ui(ctx: &egui::Context, app: &mut AppState, scenario: Option<&mut dyn Scenario>) -> AppUiOutput {
    ctx.root_ui(|root| app_ui_in(root, app, scenario))
}

/// [`app_ui`] in the root `Ui` it is handed (eframe's `App::ui` hands over the root).
pub fn app_ui_in(root: &mut egui::Ui, app: &mut AppState, scenario: Option<&mut dyn Scenario>) -> AppUiOutput {
    let ctx = &root.ctx().clone();
    let mut out = AppUiOutput::default();
    let mut scenario = scenario;
    let duration = scenario.as_ref().map(|s| s.duration()).unwrap_or(0.0);

    if app.interactive {
        // Shortcuts work unless a text field is being edited (a focused button or the view
        // itself does not block them).
        let keyboard_free = !ctx.egui_wants_keyboard_input();
        if keyboard_free {
            ctx.input_mut(|i| {
                if i.consume_key(egui::Modifiers::NONE, egui::Key::Space) {
                    app.transport.playing = !app.transport.playing;
                }
                if i.consume_key(egui::Modifiers::NONE, egui::Key::ArrowRight) {
                    app.transport.step(1, duration);
                }
                if i.consume_key(egui::Modifiers::NONE, egui::Key::ArrowLeft) {
                    app.transport.step(-1, duration);
                }
                if i.consume_key(egui::Modifiers::NONE, egui::Key::PageDown) {
                    app.stage_request = Some(1);
                }
                if i.consume_key(egui::Modifiers::NONE, egui::Key::PageUp) {
                    app.stage_request = Some(-1);
                }
                if i.consume_key(egui::Modifiers::NONE, egui::Key::T) {
                    app.camera_request = Some(CameraRequest::Top);
                }
                if i.consume_key(egui::Modifiers::NONE, egui::Key::F) {
                    app.camera_request = Some(CameraRequest::Fit);
                }
            });
        }
        let dt = f64::from(ctx.input(|i| i.unstable_dt)).min(0.25);
        app.transport.advance(dt, duration);
        if app.transport.playing {
            ctx.request_repaint();
        }
    }
    if let Some(sc) = scenario.as_deref_mut() {
        if app.continue_streaming(sc) {
            ctx.request_repaint();
        }
    }

    if let (Some(dir), Some(sc)) = (app.stage_request.take(), scenario.as_deref()) {
        let stages = sc.stage_times();
        let t = app.transport.t;
        let to = if dir > 0 {
            stages.iter().find(|s| **s > t + 1e-6).copied()
        } else {
            stages.iter().rev().find(|s| **s < t - 1e-6).copied()
        };
        if let Some(to) = to {
            app.transport.jump(to, duration);
        }
    }

    {
        let panel_frame = egui::Frame::side_top_panel(ctx.global_style().as_ref());
        let panel_frame = if app.composite_view { panel_frame.fill(egui::Color32::TRANSPARENT) } else { panel_frame };
        let left = egui::Panel::left("controls").resizable(true).default_size(LEFT_PANEL_WIDTH).frame(panel_frame);
        left.size_range(240.0..=380.0).show(root, |ui| {
            egui::ScrollArea::vertical().auto_shrink([false, false]).show(ui, |ui| {
                left_panel(ui, app, scenario.as_mut().map(|s| &mut **s as &mut dyn Scenario), duration, &mut out);
            });
        });
        let hide = app.lesson.as_ref().is_some_and(|l| l.hides_numbers());
        let tables = if hide { Vec::new() } else { scenario.as_deref().map(|s| s.tables()).unwrap_or_default() };
        // A table of about eight columns needs a wider plots panel.
        let min_right = if tables.is_empty() { 260.0 } else { RIGHT_PANEL_WIDTH_WITH_TABLES };
        let right = egui::Panel::right("plots").resizable(true).default_size(RIGHT_PANEL_WIDTH).frame(panel_frame);
        right.size_range(min_right..=640.0).show(root, |ui| {
            if !tables.is_empty() {
                // Tables sit under the plots at their natural height (at most a share of the
                // panel); the plots share the rest.
                let max = (ui.available_height() * TABLES_MAX_SHARE).max(80.0);
                let bottom = egui::Panel::bottom("tables").resizable(false).show_separator_line(false);
                bottom.max_size(max).frame(egui::Frame::NONE).show(ui, |ui| {
                    ui.add_space(4.0);
                    egui::CollapsingHeader::new("Tables").default_open(true).show(ui, |ui| {
                        table_ui(&tables, ui);
                    });
                });
            }
            ui.heading("Plots");
            egui::ScrollArea::vertical().auto_shrink([false, false]).show(ui, |ui| match scenario.as_deref() {
                Some(sc) => plots_ui(sc.run(), &sc.plots(), app.transport.t, ui),
                None => {
                    ui.weak("no scene");
                }
            });
        });
        let explanation = if app.show_explanation { scenario.as_deref().and_then(|s| s.explanation()) } else { None };
        if let Some(e) = explanation {
            let max = (ctx.content_rect().height() * EXPLAIN_MAX_SHARE).max(80.0);
            let height = (ctx.content_rect().height() * 0.3).clamp(100.0, EXPLAIN_HEIGHT);
            let bottom = egui::Panel::bottom("what you see").resizable(true).default_size(height);
            bottom.size_range(60.0..=max).frame(panel_frame).show(root, |ui| {
                ui.add_space(2.0);
                ui.label(egui::RichText::new("What you see").heading());
                explanation_panel_ui(&e, ui);
            });
        }
        egui::CentralPanel::no_frame().show(root, |ui| {
            view_ui(ui, app, scenario.as_mut().map(|s| &mut **s as &mut dyn Scenario), &mut out);
        });
    }
    out
}

fn left_panel(
    ui: &mut egui::Ui,
    app: &mut AppState,
    scenario: Option<&mut dyn Scenario>,
    duration: f64,
    out: &mut AppUiOutput,
) {
    ui.heading("nhsim");
    let mut index = app.scene_index;
    if scene_picker_ui(&app.scenes, &mut index, ui) {
        out.picked_scene = Some(index);
    }
    if let Some(err) = &app.error {
        ui.colored_label(ui.visuals().error_fg_color, err);
    }
    if app.lesson.is_none() {
        if let Some(l) = super::lesson::lesson_picker_ui(ui) {
            let session = super::lesson::LessonSession::new(l);
            out.load = session.load_request(0);
            app.lesson = Some(session);
        }
    }
    let Some(scenario) = scenario else {
        ui.weak("no scene loaded");
        return;
    };
    if let Some(session) = app.lesson.as_mut() {
        let name = app.current.as_ref().map(|c| c.source.name()).unwrap_or_default();
        session.read_answer(scenario, &name);
        let mut leave = false;
        egui::CollapsingHeader::new(egui::RichText::new("Lesson").strong()).default_open(true).show(ui, |ui| {
            let act = super::lesson::lesson_ui(session, ui);
            if act.load.is_some() {
                out.load = act.load;
            }
            leave = act.leave;
        });
        if leave {
            app.lesson = None;
        }
        ui.separator();
    }
    ui.add(egui::Label::new(egui::RichText::new(scenario.title()).strong()).wrap());
    ui.separator();

    transport_ui(&mut app.transport, duration, ui);
    if let Some(p) = app.streaming {
        // The timeline fills as the run streams in.
        ui.add(
            egui::ProgressBar::new(p.fraction() as f32)
                .text(egui::RichText::new(format!("simulating: {:.1} of {:.1} s", p.simulated, p.duration)).small()),
        )
        .on_hover_text("the run streams in after a change; plots and view show what is there");
    }
    ui.horizontal(|ui| {
        ui.checkbox(&mut app.follow, "follow").on_hover_text("keep the camera on the vehicle");
        if scenario.explanation().is_some() {
            ui.checkbox(&mut app.show_explanation, "explain")
                .on_hover_text("the \"What you see\" panel: caption, model, control law");
        }
        if ui.button("fit").on_hover_text("show the whole run (key F)").clicked() {
            app.follow = false;
            app.fit(scenario);
        }
        if ui.button("top").on_hover_text("look straight down (key T)").clicked() {
            app.follow = false;
            app.top_view(scenario);
        }
        if let Some(cur) = &app.current {
            let reset = ui.button("↺ parameters").on_hover_text("reset every parameter to the scene's values");
            if reset.clicked() {
                out.load = Some(cur.clone());
            }
        }
    });
    let stages = scenario.stage_times();
    if !stages.is_empty() {
        ui.horizontal(|ui| {
            let t = app.transport.t;
            let prev = stages.iter().rev().find(|s| **s < t - 1e-6).copied();
            let next = stages.iter().find(|s| **s > t + 1e-6).copied();
            let back = ui.add_enabled(prev.is_some(), egui::Button::new(egui::RichText::new("◀ stage").monospace()));
            if back.on_hover_text("back to the previous leg or stage (Page Up)").clicked() {
                app.transport.jump(prev.unwrap_or(0.0), duration);
            }
            let fwd = ui.add_enabled(next.is_some(), egui::Button::new(egui::RichText::new("stage ▶").monospace()));
            if fwd.on_hover_text("on to the next leg or stage (Page Down)").clicked() {
                app.transport.jump(next.unwrap_or(duration), duration);
            }
        });
    }
    ui.separator();

    let bars = scenario.input_bars(app.transport.t);
    if !bars.is_empty() {
        egui::CollapsingHeader::new("Inputs").default_open(true).show(ui, |ui| {
            input_bars_ui(&bars, ui);
        });
    }

    let actions = scenario.actions();
    if !actions.is_empty() {
        egui::CollapsingHeader::new("Edit").default_open(true).show(ui, |ui| {
            ui.horizontal_wrapped(|ui| {
                for a in &actions {
                    if ui.button(&a.label).clicked() && scenario.act(a.id) {
                        app.resimulate(scenario);
                        out.resimulated = true;
                    }
                }
            });
        });
    }
    egui::CollapsingHeader::new("Parameters").default_open(true).show(ui, |ui| {
        if params_ui(scenario.params(), ui) {
            app.resimulate(scenario);
            out.resimulated = true;
        }
    });
    egui::CollapsingHeader::new("Quantities").default_open(true).show(ui, |ui| {
        if app.lesson.as_ref().is_some_and(|l| l.hides_numbers()) {
            ui.weak("hidden until you enter your prediction");
        } else {
            quantities_ui(&scenario.quantities(), ui);
        }
    });
    if let Some(source) = app.scenes.get(app.scene_index).cloned() {
        egui::CollapsingHeader::new("Sweep").default_open(false).show(ui, |ui| {
            // The map fills on background threads, which a web page does not have.
            if cfg!(target_arch = "wasm32") {
                ui.weak("the sweep map needs threads: run the desktop app or `nhsim sweep`");
                return;
            }
            if super::sweep_panel::sweep_panel_ui(ui, &mut app.sweep, &source, scenario) {
                app.resimulate(scenario);
                out.resimulated = true;
            }
        });
    }
}

fn view_ui(ui: &mut egui::Ui, app: &mut AppState, mut scenario: Option<&mut dyn Scenario>, out: &mut AppUiOutput) {
    let rect = ui.max_rect();
    let ppp = ui.ctx().pixels_per_point();
    out.view_size_px = [((rect.width() * ppp).round() as u32).max(1), ((rect.height() * ppp).round() as u32).max(1)];
    let resp = ui.allocate_rect(rect, egui::Sense::click_and_drag());
    if rect.height() > 0.0 && rect.width() > 0.0 {
        app.view_aspect = f64::from(rect.width() / rect.height());
    }
    if app.fit_pending {
        if let Some(sc) = scenario.as_deref() {
            app.fit(sc);
        }
        app.fit_pending = false;
    }
    // A preset asked for by a key (or the recorder), now that the view's aspect is known.
    if let (Some(req), Some(sc)) = (app.camera_request.take(), scenario.as_deref()) {
        app.follow = false;
        match req {
            CameraRequest::Fit => app.fit(sc),
            CameraRequest::Top => app.top_view(sc),
        }
    }
    out.view_origin_px = [(rect.min.x * ppp).round().max(0.0) as u32, (rect.min.y * ppp).round().max(0.0) as u32];
    match app.view_texture {
        _ if app.composite_view => {}
        Some(tex) => {
            let uv = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0));
            ui.painter().image(tex, rect, uv, egui::Color32::WHITE);
        }
        None => {
            ui.painter().rect_filled(rect, 0.0, VIEW_BACKGROUND);
        }
    }

    // Handles: a left-drag that starts on one moves it instead of orbiting.
    let handles = scenario.as_deref().map(|s| s.handles()).unwrap_or_default();
    let on_screen = project_handles(&app.camera, &handles, rect);
    if resp.drag_started_by(egui::PointerButton::Primary) {
        let origin = ui.input(|i| i.pointer.press_origin());
        app.handle_drag = origin
            .and_then(|p| nearest_handle(&on_screen, p, HANDLE_PICK_RADIUS))
            .map(|k| HandleDrag { id: handles[k].id, plane_z: handles[k].position.z });
    }
    if let Some(drag) = app.handle_drag {
        let moved = resp.drag_started() || resp.drag_delta() != egui::Vec2::ZERO;
        if resp.dragged_by(egui::PointerButton::Primary) && moved {
            if let (Some(p), Some(sc)) = (resp.interact_pointer_pos(), scenario.as_deref_mut()) {
                drag_handle_to(app, sc, drag, rect, p, out);
            }
        }
        if resp.drag_stopped() || !resp.dragged() {
            app.handle_drag = None;
        }
    }
    let dragging_handle = app.handle_drag.is_some();

    // Camera control.
    let d = resp.drag_delta();
    if d != egui::Vec2::ZERO && !dragging_handle {
        if resp.dragged_by(egui::PointerButton::Primary) {
            app.camera.orbit(-f64::from(d.x) * ORBIT_RAD_PER_POINT, f64::from(d.y) * ORBIT_RAD_PER_POINT);
        } else if resp.dragged_by(egui::PointerButton::Secondary) || resp.dragged_by(egui::PointerButton::Middle) {
            app.follow = false;
            app.camera.pan(f64::from(d.x), f64::from(d.y), f64::from(rect.height()));
        }
    }
    if resp.hovered() {
        let scroll = ui.input(|i| i.smooth_scroll_delta.y);
        if scroll != 0.0 {
            app.camera.zoom((f64::from(scroll) * ZOOM_PER_POINT).exp());
        }
    }

    // The handles' rings, the hovered (or dragged) one highlighted with its label as a tooltip.
    let painter = ui.painter_at(rect);
    let hovered = match app.handle_drag {
        Some(drag) => handles.iter().position(|h| h.id == drag.id),
        None if resp.hovered() => resp.hover_pos().and_then(|p| nearest_handle(&on_screen, p, HANDLE_PICK_RADIUS)),
        None => None,
    };
    for (k, pos) in on_screen.iter().enumerate() {
        if let Some(pos) = pos {
            paint_ring(&painter, *pos, hovered == Some(k));
        }
    }
    if let Some(k) = hovered {
        if let Some(pos) = on_screen[k] {
            let anchor = egui::PopupAnchor::Position(pos + egui::vec2(HANDLE_PICK_RADIUS, HANDLE_PICK_RADIUS));
            egui::Tooltip::always_open(ui.ctx().clone(), ui.layer_id(), resp.id.with("handle"), anchor)
                .show(|ui| ui.label(&handles[k].label));
        }
    }

    // Overlay: the time, and how to drive the camera.
    if scenario.is_some() {
        overlay_text(
            &painter,
            rect.left_top() + egui::vec2(10.0, 8.0),
            egui::Align2::LEFT_TOP,
            &format!("t = {:.2} s", app.transport.t),
            egui::FontId::monospace(15.0),
        );
    }
    let help = if handles.is_empty() {
        "drag: orbit · right-drag: pan · wheel: zoom · T: top view"
    } else {
        "drag: orbit · drag a ring: move it · right-drag: pan · wheel: zoom · T: top view"
    };
    overlay_text(
        &painter,
        rect.left_bottom() + egui::vec2(10.0, -8.0),
        egui::Align2::LEFT_BOTTOM,
        help,
        egui::FontId::proportional(12.0),
    );
}

/// Moves the dragged handle to where the pointer's ray meets its plane, and re-simulates when
/// the scenario took the move (the same path as a panel edit: errors are shown, the view keeps
/// the last good frame).
fn drag_handle_to(
    app: &mut AppState,
    scenario: &mut dyn Scenario,
    drag: HandleDrag,
    rect: egui::Rect,
    pointer: egui::Pos2,
    out: &mut AppUiOutput,
) {
    let local = pointer - rect.min;
    let (w, h) = (f64::from(rect.width()), f64::from(rect.height()));
    let Some(to) = app.camera.pick_on_plane_z([f64::from(local.x), f64::from(local.y)], w, h, drag.plane_z) else {
        return;
    };
    if scenario.drag_handle(drag.id, to) {
        app.resimulate(scenario);
        out.resimulated = true;
    }
}

/// Screen positions (points) of `handles` in the view `rect`; `None` for one behind the eye or
/// outside the view.
pub fn project_handles(
    camera: &Camera,
    handles: &[crate::sim::scenario::Handle],
    rect: egui::Rect,
) -> Vec<Option<egui::Pos2>> {
    let (w, h) = (f64::from(rect.width()), f64::from(rect.height()));
    handles
        .iter()
        .map(|hd| {
            let p = camera.project(hd.position, w, h)?;
            let pos = rect.min + egui::vec2(p[0] as f32, p[1] as f32);
            rect.expand(HANDLE_PICK_RADIUS).contains(pos).then_some(pos)
        })
        .collect()
}

/// Index of the handle nearest to `p` within `radius` points, if any.
fn nearest_handle(on_screen: &[Option<egui::Pos2>], p: egui::Pos2, radius: f32) -> Option<usize> {
    on_screen
        .iter()
        .enumerate()
        .filter_map(|(k, q)| q.map(|q| (k, q.distance(p))))
        .filter(|(_, d)| *d <= radius)
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(k, _)| k)
}

/// A handle's ring: white on a dark outline (legible on sky and ground), amber when hot.
fn paint_ring(painter: &egui::Painter, pos: egui::Pos2, hot: bool) {
    let (r, color) = if hot {
        (HANDLE_RING_RADIUS + 2.0, egui::Color32::from_rgb(255, 196, 40))
    } else {
        (HANDLE_RING_RADIUS, egui::Color32::from_gray(245))
    };
    if hot {
        painter.circle_filled(pos, r, egui::Color32::from_rgba_unmultiplied(255, 196, 40, 60));
    }
    painter.circle_stroke(pos, r, egui::Stroke::new(4.0, egui::Color32::from_black_alpha(150)));
    painter.circle_stroke(pos, r, egui::Stroke::new(2.0, color));
}

/// Light text on a translucent dark box, legible over sky and ground alike.
fn overlay_text(painter: &egui::Painter, pos: egui::Pos2, align: egui::Align2, text: &str, font: egui::FontId) {
    let galley = painter.layout_no_wrap(text.to_string(), font, egui::Color32::from_gray(235));
    let rect = align.anchor_size(pos, galley.size());
    painter.rect_filled(rect.expand(4.0), 4.0, egui::Color32::from_black_alpha(140));
    painter.galley(rect.min, galley, egui::Color32::from_gray(235));
}
