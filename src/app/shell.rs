//! [`NhsimApp`]: the eframe app the window and the web page both run.
//!
//! It owns the loaded scene, the layout's [`AppState`], the 3D `View` and the bar's
//! `Share` state. Everything the bar and the web page's JavaScript hook do goes through its
//! methods: [`NhsimApp::link`] (the scene and every change as a [`Link`]), [`NhsimApp::load`],
//! [`NhsimApp::set`], [`NhsimApp::scene_toml`], [`NhsimApp::results_json`].

use web_time::Instant;

use super::files;
use super::share::{self, BarAction, Share};
use super::view::{Capture, Gpu, View};
use crate::scene::link::{merge_overrides, resolved_doc, resolved_text, Link, SceneState};
use crate::scene::{self, LoadedScene, SceneSource, TextScene};
use crate::sim::scenario::Scenario;
use crate::ui::{app_ui_in, AppState, LessonSession, LoadRequest};

/// What the app opens on.
#[derive(Debug, Clone, Default)]
pub struct StartOptions {
    /// The scene (default: the default shipped scene).
    pub scene: Option<SceneSource>,
    /// `--set` overrides to load it with.
    pub overrides: Vec<String>,
    /// The timeline's time to start at, s.
    pub t: Option<f64>,
    /// A message to show at start (a link that could not be opened).
    pub error: Option<String>,
    /// The lesson to walk through (`nhsim lesson view`), its first step being `scene`.
    pub lesson: Option<LessonSession>,
}

/// Called with the link of the state whenever it changes (the web page writes it into its
/// address).
pub type LinkListener = Box<dyn FnMut(&str)>;

/// The app.
pub struct NhsimApp {
    start: Instant,
    first_frame: bool,
    loaded: Option<LoadedScene>,
    state: AppState,
    /// The overrides the scene was loaded with.
    base_overrides: Vec<String>,
    /// The scene's values when it was loaded: the link holds what changed since.
    base_state: SceneState,
    view: Option<View>,
    share: Share,
    ctx: egui::Context,
    /// The link last reported to `on_link`.
    last_link: String,
    on_link: Option<LinkListener>,
    /// Time of the last re-simulation (a panel edit, a drag, a `set`), s.
    last_simulate_s: f64,
    /// Where the 3D view was laid out last, in points.
    view_rect: egui::Rect,
    /// The UI scale last written to the settings file (Ctrl + / Ctrl −; natively only).
    #[cfg_attr(target_arch = "wasm32", allow(dead_code))]
    saved_zoom: f32,
}

impl NhsimApp {
    /// Loads and simulates the scene of `opts` (on failure the default scene, with the error
    /// shown) and sets up the view on eframe's wgpu device.
    pub fn new(cc: &eframe::CreationContext<'_>, opts: StartOptions) -> NhsimApp {
        let start = Instant::now();
        let view = cc.wgpu_render_state.as_ref().map(|rs| View::new(&rs.device));
        let default = SceneSource::Shipped(scene::shipped::default_scene());
        let source = opts.scene.clone().unwrap_or_else(|| default.clone());
        let (scenes, index) = scene::picker_sources(&source);
        // The symbols egui's own fonts lack (arrows, ‖, ∈), as on the recorded frames.
        crate::ui::install_fonts(&cc.egui_ctx);
        let mut state = AppState::new(scenes, index, None);
        state.lesson = opts.lesson.clone();
        // The UI scale the user chose last time (egui's zoom factor).
        #[cfg(not(target_arch = "wasm32"))]
        cc.egui_ctx.set_zoom_factor(super::settings::load().ui_scale);
        let mut app = NhsimApp {
            start,
            first_frame: false,
            loaded: None,
            state,
            base_overrides: Vec::new(),
            base_state: SceneState::default(),
            view,
            share: Share::default(),
            ctx: cc.egui_ctx.clone(),
            last_link: String::new(),
            on_link: None,
            last_simulate_s: 0.0,
            view_rect: egui::Rect::NOTHING,
            saved_zoom: cc.egui_ctx.zoom_factor(),
        };
        let loaded = app.load(source, opts.overrides.clone());
        if let Err(e) = loaded {
            let _ = app.load(default, Vec::new());
            app.state.error = Some(e);
        }
        if let Some(e) = opts.error {
            app.state.error = Some(e);
        }
        if let (Some(t), Some(l)) = (opts.t, &app.loaded) {
            app.state.transport.t = t.clamp(0.0, l.scenario.duration());
            app.refresh_draw();
        }
        log::info!(target: "nhsim::timing", "scene loaded and simulated in {:.3} s", start.elapsed().as_secs_f64());
        app
    }

    /// Calls `f` with the link whenever it changes (and once now).
    pub fn on_link(&mut self, f: LinkListener) {
        self.on_link = Some(f);
        self.last_link.clear();
        self.report_link();
    }

    /// Loads `source` with `overrides` (and simulates it), replacing the current scene. On
    /// failure the current scene stays and the error is returned (one line).
    pub fn load(&mut self, source: SceneSource, overrides: Vec<String>) -> Result<(), String> {
        let t0 = Instant::now();
        let mut s = source.load(&overrides).map_err(|e| e.to_string())?;
        if s.scenario.run().is_empty() {
            s.scenario.simulate().map_err(|e| format!("{}: simulation failed: {e}", source.label()))?;
        }
        self.last_simulate_s = t0.elapsed().as_secs_f64();
        self.base_state = SceneState::of(s.scenario.as_mut());
        self.base_overrides = overrides;
        match self.state.scenes.iter().position(|x| same_scene(x, &source)) {
            Some(i) => {
                self.state.scenes[i] = source.clone();
                self.state.scene_index = i;
            }
            None => {
                self.state.scenes.push(source.clone());
                self.state.scene_index = self.state.scenes.len() - 1;
            }
        }
        self.state.reset_for(s.scenario.as_ref());
        self.state.current = Some(LoadRequest { source: source.clone(), set: self.base_overrides.clone() });
        if let Some(l) = self.state.lesson.as_mut() {
            l.loading = false;
        }
        self.loaded = Some(s);
        // The window's title, or the page's (eframe's web runner has no title command).
        #[cfg(not(target_arch = "wasm32"))]
        self.ctx.send_viewport_cmd(egui::ViewportCommand::Title(self.title()));
        #[cfg(target_arch = "wasm32")]
        if let Some(doc) = web_sys::window().and_then(|w| w.document()) {
            doc.set_title(&self.title());
        }
        self.ctx.request_repaint();
        self.report_link();
        Ok(())
    }

    /// Opens a link: its scene, overrides and time.
    pub fn open_link(&mut self, link: &Link) -> Result<(), String> {
        let source = link.source().map_err(|e| e.to_string())?;
        self.load(source, link.overrides.clone())?;
        if let (Some(t), Some(l)) = (link.t, &self.loaded) {
            self.state.transport.t = t.clamp(0.0, l.scenario.duration());
            self.refresh_draw();
        }
        Ok(())
    }

    /// Opens the shipped scene `name`.
    pub fn open_scene(&mut self, name: &str) -> Result<(), String> {
        let source = SceneSource::shipped(name).map_err(|e| e.to_string())?;
        self.load(source, Vec::new())
    }

    /// Sets one scene value (`PATH=VALUE` as `--set` takes it) and re-simulates: the scene is
    /// loaded again with every override so far and this one, as `nhsim run --set` would.
    pub fn set(&mut self, path: &str, value: &str) -> Result<(), String> {
        let Some(source) = self.loaded.as_ref().map(|l| l.source.clone()) else {
            return Err("no scene loaded".into());
        };
        let t = self.state.transport.t;
        let overrides = merge_overrides(&self.overrides(), &[format!("{path}={value}")]);
        self.load(source, overrides)?;
        if let Some(l) = &self.loaded {
            self.state.transport.t = t.clamp(0.0, l.scenario.duration());
            self.refresh_draw();
        }
        Ok(())
    }

    /// The overrides that give the state shown: those it was loaded with, then what panels,
    /// handles and actions changed since.
    pub fn overrides(&mut self) -> Vec<String> {
        let Some(l) = self.loaded.as_mut() else { return Vec::new() };
        // The file as loaded, so that an array it lacks is set whole (`--set a.b.2` cannot index it).
        let file =
            l.source.text().ok().and_then(|text| resolved_doc(&text, &l.source.label(), &self.base_overrides).ok());
        let changed = SceneState::of(l.scenario.as_mut()).overrides_for(&self.base_state, &file.unwrap_or_default());
        merge_overrides(&self.base_overrides, &changed)
    }

    /// The link of the state shown (its time included), if a scene is loaded.
    pub fn link(&mut self) -> Option<Link> {
        let overrides = self.overrides();
        let l = self.loaded.as_ref()?;
        let t = self.state.transport.t;
        Link::to_scene(&l.source, overrides, (t > 0.0).then_some(t)).ok()
    }

    /// The scene shown as a TOML file (every override applied), and its file name.
    pub fn scene_toml(&mut self) -> Result<(String, String), String> {
        let overrides = self.overrides();
        let l = self.loaded.as_ref().ok_or("no scene loaded")?;
        let text = l.source.text().map_err(|e| e.to_string())?;
        let toml = resolved_text(&text, &l.source.label(), &overrides).map_err(|e| e.to_string())?;
        Ok((toml, format!("{}.toml", l.name)))
    }

    /// The run's results as `nhsim run --json` prints them.
    pub fn results_json(&self) -> String {
        self.loaded.as_ref().map(|l| l.summary_json_text()).unwrap_or_else(|| "null".into())
    }

    /// The shipped scene's name or the file's stem of the scene shown.
    pub fn scene_name(&self) -> String {
        self.loaded.as_ref().map(|l| l.name.clone()).unwrap_or_default()
    }

    /// The error shown in the panel, if any.
    pub fn error(&self) -> Option<String> {
        self.state.error.clone()
    }

    /// Seconds the last load or re-simulation took.
    pub fn last_simulate_s(&self) -> f64 {
        self.last_simulate_s
    }

    /// Re-simulates the scene shown as it is and returns the seconds it took.
    pub fn resimulate(&mut self) -> Result<f64, String> {
        let l = self.loaded.as_mut().ok_or("no scene loaded")?;
        let t0 = Instant::now();
        l.scenario.simulate().map_err(|e| e.to_string())?;
        self.last_simulate_s = t0.elapsed().as_secs_f64();
        Ok(self.last_simulate_s)
    }

    /// True once a frame has been drawn.
    pub fn drew_a_frame(&self) -> bool {
        self.first_frame
    }

    /// The layout's state (the hook reads the view's place and the picker's).
    pub fn state(&self) -> &AppState {
        &self.state
    }

    /// Where a part of the layout was last, in points: `"view"`, or what the layout recorded
    /// (`"picker"`, `"picker:SCENE"`).
    pub fn ui_rect(&self, name: &str) -> Option<egui::Rect> {
        match name {
            "view" => self.view_rect.is_positive().then_some(self.view_rect),
            _ => crate::ui::recorded_rect(&self.ctx, name),
        }
    }

    /// Where the scenario's draggable handles are on screen, in points (`None` for one out of
    /// view), in the order of [`Scenario::handles`].
    pub fn handle_positions(&self) -> Vec<Option<egui::Pos2>> {
        let Some(l) = &self.loaded else { return Vec::new() };
        crate::ui::project_handles(&self.state.camera, &l.scenario.handles(), self.view_rect)
    }

    /// Asks for a new frame (after a change made from outside a frame).
    pub fn repaint(&self) {
        self.ctx.request_repaint();
    }

    /// Writes the UI scale to the settings file when it changed.
    #[cfg(not(target_arch = "wasm32"))]
    fn remember_zoom(&mut self, zoom: f32) {
        if (zoom - self.saved_zoom).abs() > 1e-4 {
            self.saved_zoom = zoom;
            super::settings::save(&super::settings::Settings { ui_scale: zoom });
        }
    }

    fn title(&self) -> String {
        match &self.loaded {
            Some(l) => format!("nhsim — {}", l.scenario.title()),
            None => "nhsim".to_string(),
        }
    }

    fn refresh_draw(&mut self) {
        if let Some(l) = &self.loaded {
            self.state.update_draw(l.scenario.as_ref());
        }
    }

    /// Tells the listener when the link changed.
    fn report_link(&mut self) {
        if self.on_link.is_none() {
            return;
        }
        let Some(link) = self.link() else { return };
        // The time is left out: the address follows the scene, not the playback.
        let text = Link { t: None, ..link }.fragment();
        if text != self.last_link {
            if let Some(f) = self.on_link.as_mut() {
                f(&text);
            }
            self.last_link = text;
        }
    }

    /// Loads a scene file the user opened (dropped or picked).
    fn open_file(&mut self, f: files::Opened) {
        let source = TextScene::source(&f.name, f.text);
        if let Err(e) = self.load(source, Vec::new()) {
            self.state.error = Some(e);
        }
    }

    fn act(&mut self, action: BarAction) {
        match action {
            BarAction::CopyLink => match self.link() {
                Some(link) => {
                    let text = link_text(&link);
                    self.ctx.copy_text(text.clone());
                    self.share.link_shown = text;
                    self.share.status = "link copied".into();
                }
                None => self.share.status = "no scene to link".into(),
            },
            BarAction::SaveScene => {
                let saved = self.scene_toml().and_then(|(toml, name)| {
                    files::save(&self.share.save_dir, &name, "application/toml", toml.as_bytes())
                });
                self.share.status = saved.unwrap_or_else(|e| format!("cannot save the scene: {e}"));
            }
            #[cfg(target_arch = "wasm32")]
            BarAction::PickFile => files::pick_scene_file(&self.ctx),
            #[cfg(not(target_arch = "wasm32"))]
            BarAction::OpenPath(p) => match scene::read_scene_text(std::path::Path::new(&p)) {
                Ok(_) => {
                    if let Err(e) = self.load(SceneSource::File(p.into()), Vec::new()) {
                        self.state.error = Some(e);
                    }
                }
                Err(e) => self.share.status = e.to_string(),
            },
            BarAction::OpenLink(text) => {
                let opened = Link::parse(&text).map_err(|e| e.to_string()).and_then(|l| self.open_link(&l));
                if let Err(e) = opened {
                    self.share.status = e;
                }
            }
            BarAction::SaveFrame => {
                if let Some(v) = &self.view {
                    self.share.snapshot = Some(share::Snapshot { size: v.size(), capture: None });
                }
            }
            BarAction::RecordGif(seconds) => {
                // A GIF records the whole run: one still streaming in is finished first.
                if let Some(l) = self.loaded.as_mut() {
                    self.state.finish_streaming(l.scenario.as_mut());
                }
                if let (Some(v), Some(l)) = (&self.view, &self.loaded) {
                    let t0 = self.state.transport.t;
                    self.share.start_gif(v.size(), seconds, t0, l.scenario.duration(), &l.name);
                }
            }
        }
    }

    /// Draws the scene into the view (and a capture's target when one is due) and submits.
    fn render(&mut self, rs: &egui_wgpu::RenderState, view_size_px: [u32; 2]) {
        let Some(view) = self.view.as_mut() else { return };
        let id = view.texture_for(rs, view_size_px);
        self.state.view_texture = Some(id);
        let gpu = Gpu { device: &rs.device, queue: &rs.queue };

        // A GIF frame at its time: the view shows it too.
        let gif_frame = self.share.gif_frame_due();
        if let (Some(t), Some(l)) = (gif_frame, &self.loaded) {
            self.state.transport.playing = false;
            self.state.transport.t = t.min(l.scenario.duration());
        }
        if let Some(l) = &self.loaded {
            self.state.update_draw(l.scenario.as_ref());
        }
        let mut encoder =
            rs.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("nhsim view frame") });
        view.encode(&gpu, &mut encoder, &self.state.draw, &self.state.camera);
        let (mut gif_copied, mut snapshot_copied) = (false, false);
        if gif_frame.is_some() {
            if let Some(c) = self.share.gif_capture(&rs.device) {
                view.encode_into(&gpu, &mut encoder, &c.target, &self.state.draw, &self.state.camera);
                c.copy(&mut encoder);
                gif_copied = true;
            }
        }
        if let Some(s) = self.share.snapshot.as_mut() {
            if s.capture.is_none() {
                let c = s.capture.insert(Capture::new(&rs.device, s.size));
                view.encode_into(&gpu, &mut encoder, &c.target, &self.state.draw, &self.state.camera);
                c.copy(&mut encoder);
                snapshot_copied = true;
            }
        }
        let index = rs.queue.submit(Some(encoder.finish()));
        self.share.submitted(index, gif_copied, snapshot_copied);
    }

    /// Takes the captures' pixels that have arrived (GIF frames, the saved frame).
    fn collect_captures(&mut self, device: &wgpu::Device) {
        let name = self.scene_name();
        if let Some(done) = self.share.collect_gif(device) {
            self.share.status = match done {
                Ok(bytes) => files::save(&self.share.save_dir, &format!("{name}.gif"), "image/gif", &bytes)
                    .unwrap_or_else(|e| format!("cannot save the GIF: {e}")),
                Err(e) => format!("the GIF failed: {e}"),
            };
        }
        if let Some(done) = self.share.collect_snapshot(device) {
            let t = self.state.transport.t;
            self.share.status = match done {
                Ok((rgba, [w, h])) => crate::output::png::encode_png(&rgba, w, h)
                    .and_then(|png| {
                        files::save(&self.share.save_dir, &format!("{name}_t{t:.2}.png"), "image/png", &png)
                    })
                    .unwrap_or_else(|e| format!("cannot save the frame: {e}")),
                Err(e) => format!("cannot save the frame: {e}"),
            };
        }
    }
}

/// The link as the bar shows it: `nhsim:#…` natively, the page's address on the web.
fn link_text(link: &Link) -> String {
    #[cfg(target_arch = "wasm32")]
    {
        let base = web_sys::window()
            .and_then(|w| w.location().href().ok())
            .map(|h| h.split('#').next().unwrap_or_default().to_string())
            .unwrap_or_default();
        format!("{base}#{}", link.fragment())
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        link.to_uri()
    }
}

/// True when `a` and `b` are the same entry of the picker (a scene in memory by its name).
fn same_scene(a: &SceneSource, b: &SceneSource) -> bool {
    match (a, b) {
        (SceneSource::Text(x), SceneSource::Text(y)) => x.name == y.name,
        _ => a == b,
    }
}

impl eframe::App for NhsimApp {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        for f in files::opened(&ctx) {
            match f {
                Ok(f) => self.open_file(f),
                Err(e) => self.state.error = Some(e),
            }
        }
        let action = share::bar_ui(ui, &mut self.share);
        let scenario = self.loaded.as_mut().map(|l| &mut *l.scenario as &mut dyn Scenario);
        let out = app_ui_in(ui, &mut self.state, scenario);
        let ppp = ctx.pixels_per_point();
        let px = |v: u32| v as f32 / ppp;
        self.view_rect = egui::Rect::from_min_size(
            egui::pos2(px(out.view_origin_px[0]), px(out.view_origin_px[1])),
            egui::vec2(px(out.view_size_px[0]), px(out.view_size_px[1])),
        );
        if out.resimulated {
            self.report_link();
        }
        if let Some(rs) = frame.wgpu_render_state() {
            self.collect_captures(&rs.device);
            self.render(rs, out.view_size_px);
        }
        if self.share.busy() {
            ctx.request_repaint();
        }
        if !self.first_frame {
            self.first_frame = true;
            log::info!(target: "nhsim::timing", "first frame after {:.3} s", self.start.elapsed().as_secs_f64());
            // Panels fade in over the first frames: keep drawing a moment.
            ctx.request_repaint();
        }
        #[cfg(not(target_arch = "wasm32"))]
        self.remember_zoom(ctx.zoom_factor());
        let request = match out.picked_scene {
            // A scene picked from the list leaves the lesson.
            Some(i) => self.state.scenes.get(i).cloned().map(|source| {
                self.state.lesson = None;
                LoadRequest { source, set: Vec::new() }
            }),
            // A lesson's step, or the current scene again to reset its parameters.
            None => out.load,
        };
        if let Some(req) = request {
            let label = req.source.label();
            if let Err(e) = self.load(req.source, req.set) {
                self.state.error = Some(format!("{label}: {e}"));
            }
        }
        if let Some(a) = action {
            self.act(a);
        }
    }

    #[cfg(target_arch = "wasm32")]
    fn as_any_mut(&mut self) -> Option<&mut dyn std::any::Any> {
        Some(&mut *self)
    }
}
