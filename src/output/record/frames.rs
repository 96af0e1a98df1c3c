//! What the recorder draws each frame: the 3D view alone ([`SceneFrames`]) or, with `--ui`, the
//! app layout around it ([`UiFrames`], [`crate::ui::app_ui`] painted on the one
//! [`Canvas`]).

use super::RecordOptions;
use crate::output::canvas::{Canvas, PASS_DT};
use crate::output::OutputError;
use crate::render::{Camera, Gpu, Renderer, Target, COLOR_FORMAT};
use crate::scene::SceneSource;
use crate::sim::draw::DrawList;
use crate::sim::scenario::Scenario;

/// egui passes run before the first `--ui` frame so that windows and panels have faded in.
const UI_WARMUP_PASSES: usize = 20;

/// Encodes one frame's GPU work; the result is in [`FrameSource::output`].
pub(super) trait FrameSource {
    /// Records the commands that draw the frame at time `t` into `encoder`.
    fn encode_frame(&mut self, gpu: &Gpu, encoder: &mut wgpu::CommandEncoder, t: f64);
    /// The texture holding the finished frame (sRGB-encoded RGBA8 bytes, the recording's size).
    fn output(&self) -> &wgpu::Texture;
}

/// The 3D view alone, at the full frame size.
pub(super) struct SceneFrames<'s> {
    scenario: &'s dyn Scenario,
    renderer: Renderer,
    target: Target,
    camera: Camera,
    list: DrawList,
}

impl<'s> SceneFrames<'s> {
    /// Frames of `scenario` with the camera fitted to its whole run.
    pub(super) fn new(gpu: &Gpu, scenario: &'s dyn Scenario, opts: &RecordOptions) -> Self {
        SceneFrames {
            scenario,
            renderer: Renderer::new(&gpu.device, COLOR_FORMAT),
            target: Target::new(&gpu.device, opts.width, opts.height),
            camera: match (opts.top_view, crate::render::run_bounds(scenario, crate::render::FIT_SAMPLES)) {
                (true, Some((lo, hi))) => Camera::top_down(lo, hi, f64::from(opts.width) / f64::from(opts.height)),
                _ => Camera::fitted_to_run(scenario, f64::from(opts.width) / f64::from(opts.height)),
            },
            list: DrawList::default(),
        }
    }
}

impl FrameSource for SceneFrames<'_> {
    fn encode_frame(&mut self, gpu: &Gpu, encoder: &mut wgpu::CommandEncoder, t: f64) {
        self.list.clear();
        self.scenario.draw(t, &mut self.list);
        self.list.retain_finite();
        self.renderer.encode(&gpu.device, &gpu.queue, encoder, &self.target, &self.list, &self.camera);
    }
    fn output(&self) -> &wgpu::Texture {
        &self.target.color
    }
}

/// The `--ui` frames: the full app layout around the 3D view, painted on a [`Canvas`].
pub(super) struct UiFrames<'s> {
    scenario: &'s mut dyn Scenario,
    app: crate::ui::AppState,
    canvas: Canvas,
    renderer: Renderer,
    /// The 3D view, at the central panel's size.
    view: Target,
    /// Simulated egui time of the last pass (s).
    time: f64,
}

impl<'s> UiFrames<'s> {
    /// The layout of `scenario` (`scene` is what the picker shows), warmed up.
    pub(super) fn new(
        gpu: &Gpu,
        scenario: &'s mut dyn Scenario,
        scene: Option<SceneSource>,
        opts: &RecordOptions,
    ) -> Result<Self, OutputError> {
        let scenes: Vec<SceneSource> = scene.into_iter().collect();
        let mut app = crate::ui::AppState::new(scenes, 0, Some(&*scenario));
        // The layout fits the camera to the run once it knows the view's aspect (first pass).
        app.interactive = false;
        if opts.top_view {
            app.camera_request = Some(crate::ui::CameraRequest::Top);
        }
        if let Some(l) = &opts.lesson {
            let step = l.lesson.steps.get(l.step);
            app.current = step
                .and_then(|s| crate::scene::SceneSource::shipped(&s.scene).ok())
                .map(|source| crate::ui::LoadRequest { source, set: step.map(|s| s.set.clone()).unwrap_or_default() });
            app.lesson = Some(l.clone());
        }
        // Large egui fills are slow on software rasterisers: the frame is cleared to the panel
        // colour and the view copied in, and egui paints only the widgets.
        app.composite_view = true;
        let mut s = UiFrames {
            scenario,
            app,
            canvas: Canvas::new(gpu, [opts.width, opts.height], 1.0),
            renderer: Renderer::new(&gpu.device, COLOR_FORMAT),
            view: Target::new(&gpu.device, 1, 1),
            time: 0.0,
        };
        // Warm up: let panels fade in and learn the central view's size.
        let mut view_px = [1, 1];
        for _ in 0..UI_WARMUP_PASSES {
            let (o, full) = s.pass();
            s.canvas.skip(gpu, full);
            view_px = o.view_size_px;
        }
        s.resize_view(gpu, view_px);
        Ok(s)
    }

    /// Makes the view target `px` in size.
    fn resize_view(&mut self, gpu: &Gpu, px: [u32; 2]) {
        self.view = Target::new(&gpu.device, px[0], px[1]);
    }

    /// One egui pass of the app layout.
    fn pass(&mut self) -> (crate::ui::AppUiOutput, egui::FullOutput) {
        self.time += PASS_DT;
        let mut out = crate::ui::AppUiOutput::default();
        let app = &mut self.app;
        let scenario = &mut *self.scenario;
        let full = self.canvas.pass(self.time, |ctx| {
            out = crate::ui::app_ui(ctx, app, Some(&mut *scenario));
        });
        (out, full)
    }
}

impl FrameSource for UiFrames<'_> {
    fn encode_frame(&mut self, gpu: &Gpu, encoder: &mut wgpu::CommandEncoder, t: f64) {
        self.app.transport.t = t;
        let (o, full) = self.pass();
        if o.view_size_px != [self.view.width, self.view.height] {
            self.resize_view(gpu, o.view_size_px);
        }
        self.app.update_draw(&*self.scenario);
        self.renderer.encode(&gpu.device, &gpu.queue, encoder, &self.view, &self.app.draw, &self.app.camera);
        // The panel colour (gamma-space bytes: the canvas is not sRGB), the view copied in, and
        // the widgets on top.
        self.canvas.clear(encoder, self.canvas.ctx().global_style().visuals.panel_fill);
        self.view.copy_color_into(encoder, self.canvas.texture(), o.view_origin_px);
        self.canvas.paint(gpu, encoder, full);
    }
    fn output(&self) -> &wgpu::Texture {
        self.canvas.texture()
    }
}
