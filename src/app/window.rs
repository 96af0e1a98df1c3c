//! The window: winit 0.30 `ApplicationHandler`, a wgpu surface, egui-winit input and egui-wgpu
//! painting.

use std::sync::Arc;
use std::time::{Duration, Instant};

use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::window::{Window, WindowId};

use super::AppError;
use crate::render::{Gpu, Renderer, Target, COLOR_FORMAT};
use crate::scene::{self, LoadedScene, SceneError, SceneSource};
use crate::sim::scenario::Scenario;
use crate::ui::{app_ui, AppState, LessonSession, LoadRequest};

/// Initial window size (logical pixels).
const WINDOW_SIZE: (f64, f64) = (1280.0, 720.0);

/// Opens the window on `scene` (or the default shipped scene) with `--set` style `overrides`, and
/// runs until it is closed.
pub fn run_app(scene: Option<SceneSource>, overrides: Vec<String>) -> Result<(), AppError> {
    let source = scene.unwrap_or(SceneSource::Shipped(scene::shipped::default_scene()));
    run_with(source, overrides, None)
}

/// Opens the window on the first step of `lesson`, and runs until it is closed.
pub fn run_lesson(lesson: crate::lesson::Lesson) -> Result<(), AppError> {
    let mut session = LessonSession::new(lesson);
    let Some(first) = session.load_request(0) else {
        return Err(AppError::Scene(SceneError::Io {
            path: session.lesson.file.clone(),
            source: std::io::Error::new(std::io::ErrorKind::InvalidInput, "the lesson's first scene is not shipped"),
        }));
    };
    session.loading = false;
    run_with(first.source, first.set, Some(session))
}

/// Loads `source` with `overrides`, opens the window and runs until it is closed.
fn run_with(source: SceneSource, overrides: Vec<String>, lesson: Option<LessonSession>) -> Result<(), AppError> {
    let start = Instant::now();
    let (scenes, index) = scene::picker_sources(&source);
    // Load and simulate before the window opens, so the first frame shows the run.
    let mut s = source.load(&overrides)?;
    if s.scenario.run().is_empty() {
        s.scenario.simulate().map_err(|e| AppError::Simulate { path: source.label(), source: e })?;
    }
    let loaded = Some(s);
    let mut state = AppState::new(scenes, index, loaded.as_ref().map(|l| l.scenario.as_ref()));
    state.current = Some(LoadRequest { source: source.clone(), set: overrides.clone() });
    state.lesson = lesson;
    // The first-frame time needs the GPU waited on: only when the timing log is on.
    let timing = log::log_enabled!(target: "nhsim::timing", log::Level::Info);
    log::info!(target: "nhsim::timing", "scene loaded and simulated in {:.3} s", start.elapsed().as_secs_f64());

    let event_loop =
        EventLoop::new().map_err(|e| AppError::window("cannot open the event loop (is a display available?)", e))?;
    event_loop.set_control_flow(ControlFlow::Wait);
    let mut app = App { start, timing, first_frame: false, loaded, state, gfx: None, error: None };
    event_loop.run_app(&mut app).map_err(|e| AppError::window("the event loop failed", e))?;
    match app.error {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

/// The app between events.
struct App {
    start: Instant,
    timing: bool,
    first_frame: bool,
    loaded: Option<LoadedScene>,
    state: AppState,
    gfx: Option<Gfx>,
    /// A fatal error that ended the event loop.
    error: Option<AppError>,
}

/// Everything that needs the window.
struct Gfx {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    gpu: Gpu,
    egui_state: egui_winit::State,
    egui_renderer: egui_wgpu::Renderer,
    renderer: Renderer,
    /// The 3D view at the central panel's size.
    view: Target,
    /// A non-sRGB copy of the view, which egui samples.
    view_copy: wgpu::Texture,
    /// The UI scale last written to the settings file.
    saved_zoom: f32,
}

impl Gfx {
    fn new(event_loop: &ActiveEventLoop, title: &str) -> Result<Gfx, AppError> {
        let attrs = Window::default_attributes()
            .with_title(title)
            .with_inner_size(winit::dpi::LogicalSize::new(WINDOW_SIZE.0, WINDOW_SIZE.1));
        let window =
            Arc::new(event_loop.create_window(attrs).map_err(|e| AppError::window("cannot create the window", e))?);
        let desc =
            wgpu::InstanceDescriptor::new_with_display_handle_from_env(Box::new(event_loop.owned_display_handle()));
        let instance = wgpu::Instance::new(desc);
        let surface = instance
            .create_surface(Arc::clone(&window))
            .map_err(|e| AppError::window("cannot create a wgpu surface", e))?;
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface: Some(&surface),
            apply_limit_buckets: false,
        }))
        .map_err(|e| {
            AppError::window(
                "no graphics adapter can draw to this window; without a GPU install Mesa's software Vulkan \
             (mesa-vulkan-drivers) or try WGPU_BACKEND=gl",
                e,
            )
        })?;
        let limits = wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits());
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("nhsim window device"),
            required_features: wgpu::Features::empty(),
            required_limits: limits,
            experimental_features: wgpu::ExperimentalFeatures::disabled(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        }))
        .map_err(|e| AppError::window("cannot create a device on the adapter", e))?;

        let caps = surface.get_capabilities(&adapter);
        // egui prefers a gamma-space (non-sRGB) framebuffer.
        let format = caps
            .formats
            .iter()
            .copied()
            .find(|f| matches!(f, wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Rgba8Unorm))
            .or_else(|| caps.formats.first().copied())
            .ok_or_else(|| AppError::window("the surface supports no texture format", "none offered"))?;
        let size = window.inner_size();
        let mut config =
            surface.get_default_config(&adapter, size.width.max(1), size.height.max(1)).ok_or_else(|| {
                AppError::window("the surface is not supported by the adapter", "no default configuration")
            })?;
        config.format = format;
        config.present_mode = wgpu::PresentMode::AutoVsync;
        config.desired_maximum_frame_latency = 2;
        config.view_formats = vec![];
        surface.configure(&device, &config);

        let ctx = crate::ui::new_context();
        // The UI scale the user chose last time (Ctrl + / Ctrl −, egui's zoom).
        ctx.set_zoom_factor(super::settings::load().ui_scale);
        let egui_state = egui_winit::State::new(
            ctx,
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            window.theme(),
            Some(device.limits().max_texture_dimension_2d as usize),
        );
        let options = egui_wgpu::RendererOptions { dithering: false, ..Default::default() };
        let egui_renderer = egui_wgpu::Renderer::new(&device, format, options);
        let renderer = Renderer::new(&device, COLOR_FORMAT);
        let (view, view_copy) = view_targets(&device, 1, 1);
        let gpu = Gpu::from_parts(instance, adapter, device, queue);
        let saved_zoom = egui_state.egui_ctx().zoom_factor();
        Ok(Gfx { window, surface, config, gpu, egui_state, egui_renderer, renderer, view, view_copy, saved_zoom })
    }

    fn resize_surface(&mut self, w: u32, h: u32) {
        if w == 0 || h == 0 {
            return;
        }
        self.config.width = w;
        self.config.height = h;
        self.surface.configure(&self.gpu.device, &self.config);
    }

    /// Makes the view `px` in size and points the egui texture `id` (or a new one) at it.
    fn resize_view(&mut self, px: [u32; 2], id: Option<egui::TextureId>) -> egui::TextureId {
        let (view, copy) = view_targets(&self.gpu.device, px[0], px[1]);
        let tv = copy.create_view(&wgpu::TextureViewDescriptor::default());
        let id = match id {
            Some(id) => {
                self.egui_renderer.update_egui_texture_from_wgpu_texture(
                    &self.gpu.device,
                    &tv,
                    wgpu::FilterMode::Linear,
                    id,
                );
                id
            }
            None => self.egui_renderer.register_native_texture(&self.gpu.device, &tv, wgpu::FilterMode::Linear),
        };
        self.view = view;
        self.view_copy = copy;
        id
    }
}

/// The view target and its non-sRGB copy for egui.
fn view_targets(device: &wgpu::Device, w: u32, h: u32) -> (Target, wgpu::Texture) {
    let view = Target::new(device, w, h);
    let copy = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("nhsim view for egui"),
        size: wgpu::Extent3d { width: view.width, height: view.height, depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba8Unorm,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    (view, copy)
}

impl App {
    fn title(&self) -> String {
        match &self.loaded {
            Some(l) => format!("nhsim — {}", l.scenario.title()),
            None => "nhsim".to_string(),
        }
    }

    /// Loads scene `i` of the picker (leaving a lesson); on failure shows the error and keeps
    /// the current scene.
    fn pick_scene(&mut self, i: usize) {
        let Some(source) = self.state.scenes.get(i).cloned() else { return };
        self.state.lesson = None;
        self.load(LoadRequest { source, set: Vec::new() });
    }

    /// Loads `req` (a lesson's step, the picker's scene, or the current one again to reset its
    /// parameters); on failure shows the error and keeps the current scene.
    fn load(&mut self, req: LoadRequest) {
        let source = req.source.clone();
        let result = source.load(&req.set).map_err(|e| e.to_string()).and_then(|mut s| {
            if s.scenario.run().is_empty() {
                s.scenario.simulate().map_err(|e| format!("simulation failed: {e}"))?;
            }
            Ok(s)
        });
        match result {
            Ok(s) => {
                if let Some(i) = self.state.scenes.iter().position(|c| c.name() == source.name()) {
                    self.state.scene_index = i;
                }
                self.state.reset_for(s.scenario.as_ref());
                self.state.current = Some(req);
                if let Some(l) = self.state.lesson.as_mut() {
                    l.loading = false;
                }
                self.loaded = Some(s);
                let title = self.title();
                if let Some(g) = &self.gfx {
                    g.window.set_title(&title);
                }
            }
            Err(e) => self.state.error = Some(format!("{}: {e}", source.label())),
        }
    }

    /// Runs the layout, renders the scene and paints one frame.
    fn frame(&mut self, event_loop: &ActiveEventLoop) {
        let Some(g) = self.gfx.as_mut() else { return };
        let input = g.egui_state.take_egui_input(&g.window);
        let ctx = g.egui_state.egui_ctx().clone();
        let mut out = crate::ui::AppUiOutput::default();
        let state = &mut self.state;
        let loaded = &mut self.loaded;
        let full = ctx.run_pass(input, |ctx| {
            let scenario = loaded.as_mut().map(|l| &mut *l.scenario as &mut dyn Scenario);
            out = app_ui(ctx, state, scenario);
        });
        g.egui_state.handle_platform_output_with_event_loop(&g.window, event_loop, full.platform_output);
        let zoom = ctx.zoom_factor();
        if (zoom - g.saved_zoom).abs() > 1e-4 {
            g.saved_zoom = zoom;
            super::settings::save(&super::settings::Settings { ui_scale: zoom });
        }

        if out.view_size_px != [g.view.width, g.view.height] {
            let id = g.resize_view(out.view_size_px, self.state.view_texture);
            self.state.view_texture = Some(id);
        }

        let frame = match g.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(f) | wgpu::CurrentSurfaceTexture::Suboptimal(f) => f,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                let s = g.window.inner_size();
                g.resize_surface(s.width, s.height);
                g.window.request_redraw();
                return;
            }
            _ => {
                g.window.request_redraw();
                return;
            }
        };
        let surface_view = frame.texture.create_view(&wgpu::TextureViewDescriptor::default());

        for (id, images) in &full.textures_delta.set {
            for image in images {
                g.egui_renderer.update_texture(&g.gpu.device, &g.gpu.queue, *id, image);
            }
        }
        let mut encoder =
            g.gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("nhsim window frame") });
        if let Some(l) = &self.loaded {
            self.state.update_draw(l.scenario.as_ref());
            g.renderer.encode(&g.gpu.device, &g.gpu.queue, &mut encoder, &g.view, &self.state.draw, &self.state.camera);
            g.view.copy_color_into(&mut encoder, &g.view_copy, [0, 0]);
        }
        let prims = ctx.tessellate(full.shapes, full.pixels_per_point);
        let sd = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [g.config.width, g.config.height],
            pixels_per_point: full.pixels_per_point,
        };
        let extra = g.egui_renderer.update_buffers(&g.gpu.device, &g.gpu.queue, &mut encoder, &prims, &sd);
        {
            let pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("nhsim egui"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &surface_view,
                    resolve_target: None,
                    depth_slice: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color { r: 0.1, g: 0.1, b: 0.1, a: 1.0 }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            let mut pass = pass.forget_lifetime();
            g.egui_renderer.render(&mut pass, &prims, &sd);
        }
        g.gpu.queue.submit(extra.into_iter().chain(Some(encoder.finish())));
        g.window.pre_present_notify();
        g.gpu.queue.present(frame);
        for id in &full.textures_delta.free {
            g.egui_renderer.free_texture(id);
        }
        let mut delta = full.textures_delta;
        delta.set.clear();
        delta.free.clear();

        if !self.first_frame {
            self.first_frame = true;
            if self.timing {
                let _ = g.gpu.device.poll(wgpu::PollType::wait_indefinitely());
                log::info!(target: "nhsim::timing", "first frame after {:.3} s", self.start.elapsed().as_secs_f64());
            }
            // Panels fade in over the first frames: keep drawing a moment.
            g.window.request_redraw();
        }

        // Repaint when egui asks (animations, playing).
        let delay = full.viewport_output.get(&egui::ViewportId::ROOT).map(|v| v.repaint_delay).unwrap_or(Duration::MAX);
        if delay.is_zero() {
            g.window.request_redraw();
        } else if delay < Duration::from_secs(3600) {
            event_loop.set_control_flow(ControlFlow::WaitUntil(Instant::now() + delay));
        } else {
            event_loop.set_control_flow(ControlFlow::Wait);
        }

        if let Some(i) = out.picked_scene {
            self.pick_scene(i);
        } else if let Some(req) = out.load {
            self.load(req);
        }
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gfx.is_some() {
            return;
        }
        match Gfx::new(event_loop, &self.title()) {
            Ok(g) => {
                log::info!(target: "nhsim::timing", "window and surface ready after {:.3} s", self.start.elapsed().as_secs_f64());
                g.window.request_redraw();
                self.gfx = Some(g);
            }
            Err(e) => {
                self.error = Some(e);
                event_loop.exit();
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(g) = self.gfx.as_mut() else { return };
        let response = g.egui_state.on_window_event(&g.window, &event);
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => {
                g.resize_surface(size.width, size.height);
                g.window.request_redraw();
            }
            WindowEvent::RedrawRequested => self.frame(event_loop),
            _ => {
                if response.repaint {
                    g.window.request_redraw();
                }
            }
        }
    }

    fn new_events(&mut self, _event_loop: &ActiveEventLoop, cause: winit::event::StartCause) {
        if let winit::event::StartCause::ResumeTimeReached { .. } = cause {
            if let Some(g) = &self.gfx {
                g.window.request_redraw();
            }
        }
    }
}
