//! Headless recording of frames to PNG.
//!
//! [`record`] renders a loaded scene at `t = k / fps` for `k = 0, 1, ...` into one reused
//! [`Target`] and writes `frame_00000.png`, `frame_00001.png`, ... plus `scene.toml` (the resolved
//! scene) into the output directory. With `ui`, every frame shows the same layout as the window
//! ([`crate::ui::app_ui`]), painted offscreen by the lightweight gamma-space painter
//! [`crate::ui::paint::Painter`] (the window keeps `egui_wgpu`).
//!
//! The pipeline keeps every core busy: the GPU renders frame `k + 1` while frame `k` is read back,
//! and PNG encoding (fast compression) runs on worker threads fed through a bounded channel. Each
//! PNG is written to a temporary name in the same directory and then renamed, so a reader never
//! sees a half-written frame.

use std::fs;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, Receiver, SyncSender};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use thiserror::Error;

use crate::render::{Camera, Gpu, RenderError, Renderer, Target, COLOR_FORMAT};
use crate::scene::LoadedScene;
use crate::sim::draw::DrawList;
use crate::sim::scenario::Scenario;
use crate::sim::SimError;

/// Largest frame side accepted (pixels).
pub const MAX_SIDE: u32 = 8192;

/// How and where to record.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordOptions {
    /// Directory the frames and `scene.toml` are written to (created if missing).
    pub out_dir: PathBuf,
    /// Frames per second of simulated time: frame `k` shows `t = k / fps`.
    pub fps: f64,
    /// Simulated seconds to record (default: the scenario's horizon).
    pub duration: Option<f64>,
    /// Number of frames (overrides `duration`).
    pub frames: Option<usize>,
    /// Frame width in pixels.
    pub width: u32,
    /// Frame height in pixels.
    pub height: u32,
    /// Draw the app's panels around the 3D view, as the window shows them.
    pub ui: bool,
    /// Show a progress bar on stderr.
    pub progress: bool,
}

impl Default for RecordOptions {
    fn default() -> Self {
        RecordOptions {
            out_dir: PathBuf::from("frames"),
            fps: 30.0,
            duration: None,
            frames: None,
            width: 1280,
            height: 720,
            ui: false,
            progress: false,
        }
    }
}

/// What a recording produced.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RecordSummary {
    /// Frames written.
    pub frames: usize,
    /// Wall-clock seconds from the first frame rendered to the last file renamed.
    pub seconds: f64,
    /// `frames / seconds`.
    pub fps: f64,
}

/// What can go wrong while recording. Every variant that touches a file names it.
#[derive(Debug, Error)]
pub enum RecordError {
    /// The options cannot be used.
    #[error("invalid record options: {0}")]
    InvalidOptions(String),
    /// The output directory could not be created.
    #[error("cannot create the output directory {}: {source}", path.display())]
    CreateDir {
        /// The directory.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The output directory exists but files cannot be written into it.
    #[error("cannot write into the output directory {}: {source}", path.display())]
    NotWritable {
        /// The directory.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// Writing a file failed (disk full, permissions, ...).
    #[error("cannot write {}: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// PNG encoding failed.
    #[error("cannot encode {}: {message}", path.display())]
    Encode {
        /// The file.
        path: PathBuf,
        /// The encoder's message.
        message: String,
    },
    /// The GPU side failed (no adapter, readback).
    #[error(transparent)]
    Render(#[from] RenderError),
    /// The scenario could not be simulated.
    #[error("simulation failed: {0}")]
    Simulate(#[from] SimError),
    /// A PNG worker thread stopped unexpectedly.
    #[error("a PNG writer thread stopped unexpectedly")]
    Worker,
}

/// Records `scene` as PNG frames into `opts.out_dir` on a headless GPU.
pub fn record(scene: &mut LoadedScene, opts: &RecordOptions) -> Result<RecordSummary, RecordError> {
    check_options(opts)?;
    prepare_out_dir(&opts.out_dir)?;
    let gpu = Gpu::headless()?;
    let path = scene.path.clone();
    record_scenario(&gpu, scene.scenario.as_mut(), Some(&scene.resolved), Some(path), opts)
}

/// Records `scenario` on an existing GPU (benchmarks and tests reuse one). `resolved_toml`, when
/// given, is written as `scene.toml`; `scene_path` is what the scene picker shows with `ui`.
pub fn record_scenario(
    gpu: &Gpu,
    scenario: &mut dyn Scenario,
    resolved_toml: Option<&str>,
    scene_path: Option<PathBuf>,
    opts: &RecordOptions,
) -> Result<RecordSummary, RecordError> {
    check_options(opts)?;
    prepare_out_dir(&opts.out_dir)?;
    if scenario.run().is_empty() {
        scenario.simulate()?;
    }
    if let Some(toml) = resolved_toml {
        write_atomic(&opts.out_dir.join("scene.toml"), toml.as_bytes())?;
    }
    let frames = frame_count(opts, scenario.duration());

    let start = Instant::now();
    let bar = opts.progress.then(|| progress_bar(frames));
    let writer = PngWriter::start(&opts.out_dir, opts.width, opts.height, worker_count());
    let mut readback = Readback::new(&gpu.device, opts.width, opts.height);
    let mut frame_source: Box<dyn FrameSource + '_> = if opts.ui {
        ui_frame_source(gpu, scenario, scene_path, opts)?
    } else {
        Box::new(SceneFrames::new(gpu, scenario, opts))
    };

    let mut result: Result<(), RecordError> = Ok(());
    for k in 0..frames {
        if writer.failed() {
            break;
        }
        let t = k as f64 / opts.fps;
        let mut encoder =
            gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("nhsim record frame") });
        let extra = frame_source.encode_frame(gpu, &mut encoder, t);
        readback.copy(&mut encoder, frame_source.output(), k);
        let index = gpu.queue.submit(extra.into_iter().chain(Some(encoder.finish())));
        readback.submitted(k, index);
        // While the GPU works on frame k, hand frame k - 1 to the PNG writers.
        if k > 0 {
            if let Err(e) = readback.finish(&gpu.device, k - 1, &writer) {
                result = Err(e);
                break;
            }
            if let Some(b) = &bar {
                b.inc(1);
            }
        }
    }
    if result.is_ok() && frames > 0 && !writer.failed() {
        result = readback.finish(&gpu.device, frames - 1, &writer);
        if let Some(b) = &bar {
            b.inc(1);
        }
    }
    drop(frame_source);
    let written = writer.join();
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    result?;
    let written = written?;
    let seconds = start.elapsed().as_secs_f64();
    Ok(RecordSummary { frames: written, seconds, fps: if seconds > 0.0 { written as f64 / seconds } else { 0.0 } })
}

/// The number of frames `opts` asks for, given the scenario's horizon: frames at
/// `0, 1/fps, ...` up to and including the duration.
pub fn frame_count(opts: &RecordOptions, horizon: f64) -> usize {
    if let Some(n) = opts.frames {
        return n;
    }
    let d = opts.duration.unwrap_or(horizon);
    let d = if d.is_finite() { d.max(0.0) } else { 0.0 };
    (d * opts.fps + 1e-9).floor() as usize + 1
}

fn check_options(opts: &RecordOptions) -> Result<(), RecordError> {
    if !(opts.fps.is_finite() && opts.fps > 0.0) {
        return Err(RecordError::InvalidOptions(format!("fps must be a positive number, got {}", opts.fps)));
    }
    if let Some(d) = opts.duration {
        if !(d.is_finite() && d >= 0.0) {
            return Err(RecordError::InvalidOptions(format!("duration must be a number ≥ 0 s, got {d}")));
        }
    }
    for (name, v) in [("width", opts.width), ("height", opts.height)] {
        if v == 0 || v > MAX_SIDE {
            return Err(RecordError::InvalidOptions(format!("{name} must be in 1..={MAX_SIDE} pixels, got {v}")));
        }
    }
    Ok(())
}

/// Creates `dir` and checks that a file can be written into it (before anything is rendered).
fn prepare_out_dir(dir: &Path) -> Result<(), RecordError> {
    fs::create_dir_all(dir).map_err(|source| RecordError::CreateDir { path: dir.to_path_buf(), source })?;
    let probe = dir.join(format!(".nhsim-write-test-{}", std::process::id()));
    fs::write(&probe, b"ok").map_err(|source| RecordError::NotWritable { path: dir.to_path_buf(), source })?;
    fs::remove_file(&probe).map_err(|source| RecordError::NotWritable { path: dir.to_path_buf(), source })?;
    Ok(())
}

/// The temporary name a file is written under before it is renamed to `path`.
fn tmp_path(path: &Path) -> PathBuf {
    let mut name = path.file_name().map(|n| n.to_os_string()).unwrap_or_default();
    name.push(".tmp");
    path.with_file_name(name)
}

/// Writes `bytes` to a temporary file beside `path`, then renames it to `path`.
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), RecordError> {
    let tmp = tmp_path(path);
    let res = fs::write(&tmp, bytes).and_then(|()| fs::rename(&tmp, path));
    res.map_err(|source| {
        let _ = fs::remove_file(&tmp);
        RecordError::Write { path: path.to_path_buf(), source }
    })
}

/// The file name of frame `k`.
pub fn frame_file_name(k: usize) -> String {
    format!("frame_{k:05}.png")
}

fn progress_bar(frames: usize) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(frames as u64);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("recording {bar:40.cyan/blue} {pos}/{len} frames {per_sec} eta {eta}")
    {
        bar.set_style(style);
    }
    bar
}

/// PNG writer threads: all but one core (at least one, at most four).
fn worker_count() -> usize {
    std::thread::available_parallelism().map(|n| n.get()).unwrap_or(2).saturating_sub(1).clamp(1, 4)
}

// ---------------------------------------------------------------------------------------------
// Frame sources: what is drawn into the output target each frame.

/// Encodes one frame's GPU work; the result is in [`FrameSource::output`].
trait FrameSource {
    /// Records the commands that draw the frame at time `t` into `encoder`; returns command
    /// buffers that must be submitted before it.
    fn encode_frame(&mut self, gpu: &Gpu, encoder: &mut wgpu::CommandEncoder, t: f64) -> Vec<wgpu::CommandBuffer>;
    /// The texture holding the finished frame (sRGB-encoded RGBA8 bytes, the recording's size).
    fn output(&self) -> &wgpu::Texture;
}

#[cfg(feature = "app")]
fn ui_frame_source<'s>(
    gpu: &Gpu,
    scenario: &'s mut dyn Scenario,
    scene_path: Option<PathBuf>,
    opts: &RecordOptions,
) -> Result<Box<dyn FrameSource + 's>, RecordError> {
    Ok(Box::new(ui_frames::UiFrames::new(gpu, scenario, scene_path, opts)?))
}

#[cfg(not(feature = "app"))]
fn ui_frame_source<'s>(
    _gpu: &Gpu,
    _scenario: &'s mut dyn Scenario,
    _scene_path: Option<PathBuf>,
    _opts: &RecordOptions,
) -> Result<Box<dyn FrameSource + 's>, RecordError> {
    Err(RecordError::InvalidOptions("--ui needs nhsim built with the `app` feature".into()))
}

/// The 3D view alone, at the full frame size.
struct SceneFrames<'s> {
    scenario: &'s dyn Scenario,
    renderer: Renderer,
    target: Target,
    camera: Camera,
    list: DrawList,
}

impl<'s> SceneFrames<'s> {
    fn new(gpu: &Gpu, scenario: &'s dyn Scenario, opts: &RecordOptions) -> Self {
        SceneFrames {
            scenario,
            renderer: Renderer::new(&gpu.device, COLOR_FORMAT),
            target: Target::new(&gpu.device, opts.width, opts.height),
            camera: Camera::fitted_to_run(scenario, f64::from(opts.width) / f64::from(opts.height)),
            list: DrawList::default(),
        }
    }
}

impl FrameSource for SceneFrames<'_> {
    fn encode_frame(&mut self, gpu: &Gpu, encoder: &mut wgpu::CommandEncoder, t: f64) -> Vec<wgpu::CommandBuffer> {
        self.list.clear();
        self.scenario.draw(t, &mut self.list);
        self.list.retain_finite();
        self.renderer.encode(&gpu.device, &gpu.queue, encoder, &self.target, &self.list, &self.camera);
        Vec::new()
    }
    fn output(&self) -> &wgpu::Texture {
        &self.target.color
    }
}

/// The `--ui` frames: the app layout painted offscreen around the 3D view (needs egui).
#[cfg(feature = "app")]
mod ui_frames {
    use super::*;

    /// Simulated egui time step between passes (s).
    const UI_DT: f64 = 1.0 / 60.0;
    /// Format of the `--ui` frame: the same bytes as [`COLOR_FORMAT`] without sRGB conversion.
    const UI_FRAME_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
    /// egui passes run before the first frame so that windows and panels have faded in.
    const UI_WARMUP_PASSES: usize = 20;

    /// The full app layout around the 3D view, painted offscreen.
    pub(super) struct UiFrames<'s> {
        scenario: &'s mut dyn Scenario,
        app: crate::ui::AppState,
        ctx: egui::Context,
        /// Paints the tessellated egui output (cheap on software rasterisers).
        painter: crate::ui::paint::Painter,
        renderer: Renderer,
        /// The 3D view, at the central panel's size.
        view: Target,
        /// The whole frame: the panel background, the view copied in, egui on top.
        out: wgpu::Texture,
        out_view: wgpu::TextureView,
        size: [u32; 2],
        time: f64,
    }

    impl<'s> UiFrames<'s> {
        pub(super) fn new(
            gpu: &Gpu,
            scenario: &'s mut dyn Scenario,
            scene_path: Option<PathBuf>,
            opts: &RecordOptions,
        ) -> Result<Self, RecordError> {
            let scenes: Vec<PathBuf> = scene_path.into_iter().collect();
            let mut app = crate::ui::AppState::new(scenes, 0, Some(&*scenario));
            // The layout fits the camera to the run once it knows the view's aspect (first pass).
            app.interactive = false;
            // Large egui fills are slow on software rasterisers: the frame is cleared to the panel
            // colour and the view copied in, and egui paints only the widgets.
            app.composite_view = true;
            let ctx = egui::Context::default();
            // egui paints in gamma space into a non-sRGB frame, which holds sRGB-encoded bytes like
            // the view it is copied from.
            let painter = crate::ui::paint::Painter::new(&gpu.device, UI_FRAME_FORMAT);
            let renderer = Renderer::new(&gpu.device, COLOR_FORMAT);
            let out = gpu.device.create_texture(&wgpu::TextureDescriptor {
                label: Some("nhsim record ui frame"),
                size: wgpu::Extent3d { width: opts.width, height: opts.height, depth_or_array_layers: 1 },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: UI_FRAME_FORMAT,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::COPY_DST
                    | wgpu::TextureUsages::COPY_SRC,
                view_formats: &[],
            });
            let out_view = out.create_view(&wgpu::TextureViewDescriptor::default());
            let view = Target::new(&gpu.device, 1, 1);
            let mut s = UiFrames {
                scenario,
                app,
                ctx,
                painter,
                renderer,
                view,
                out,
                out_view,
                size: [opts.width, opts.height],
                time: 0.0,
            };
            // Warm up: let panels fade in and learn the central view's size.
            let mut view_px = [1, 1];
            for _ in 0..UI_WARMUP_PASSES {
                let (o, full) = s.pass();
                s.apply_textures(gpu, full.textures_delta);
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
            self.time += UI_DT;
            let input = egui::RawInput {
                screen_rect: Some(egui::Rect::from_min_size(
                    egui::Pos2::ZERO,
                    egui::vec2(self.size[0] as f32, self.size[1] as f32),
                )),
                time: Some(self.time),
                predicted_dt: UI_DT as f32,
                focused: true,
                ..Default::default()
            };
            let mut out = crate::ui::AppUiOutput::default();
            let app = &mut self.app;
            let scenario = &mut *self.scenario;
            let full = self.ctx.run_pass(input, |ctx| {
                out = crate::ui::app_ui(ctx, app, Some(&mut *scenario));
            });
            (out, full)
        }

        /// Applies a whole texture delta (set, then free): for passes that are not painted.
        fn apply_textures(&mut self, gpu: &Gpu, mut delta: egui::TexturesDelta) {
            self.painter.set_textures(&gpu.device, &gpu.queue, &delta);
            self.painter.free_textures(&delta);
            delta.set.clear();
            delta.free.clear();
        }
    }

    /// Copies the sRGB-encoded bytes of `from` into the same-sized non-sRGB `to`.
    pub(crate) fn copy_color(encoder: &mut wgpu::CommandEncoder, from: &Target, to: &wgpu::Texture) {
        encoder.copy_texture_to_texture(
            from.color.as_image_copy(),
            to.as_image_copy(),
            wgpu::Extent3d {
                width: from.width.min(to.width()),
                height: from.height.min(to.height()),
                depth_or_array_layers: 1,
            },
        );
    }

    impl FrameSource for UiFrames<'_> {
        fn encode_frame(&mut self, gpu: &Gpu, encoder: &mut wgpu::CommandEncoder, t: f64) -> Vec<wgpu::CommandBuffer> {
            self.app.transport.t = t;
            let (o, mut full) = self.pass();
            self.painter.set_textures(&gpu.device, &gpu.queue, &full.textures_delta);
            if o.view_size_px != [self.view.width, self.view.height] {
                self.resize_view(gpu, o.view_size_px);
            }
            self.app.update_draw(&*self.scenario);
            self.renderer.encode(&gpu.device, &gpu.queue, encoder, &self.view, &self.app.draw, &self.app.camera);
            let fill = self.ctx.global_style().visuals.panel_fill;
            {
                // Clear to the panel colour (gamma-space bytes: the frame is not sRGB).
                let _clear = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("nhsim record ui background"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view: &self.out_view,
                        resolve_target: None,
                        depth_slice: None,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Clear(wgpu::Color {
                                r: f64::from(fill.r()) / 255.0,
                                g: f64::from(fill.g()) / 255.0,
                                b: f64::from(fill.b()) / 255.0,
                                a: 1.0,
                            }),
                            store: wgpu::StoreOp::Store,
                        },
                    })],
                    depth_stencil_attachment: None,
                    timestamp_writes: None,
                    occlusion_query_set: None,
                    multiview_mask: None,
                });
            }
            let [x, y] = o.view_origin_px;
            let w = self.view.width.min(self.size[0].saturating_sub(x));
            let h = self.view.height.min(self.size[1].saturating_sub(y));
            if w > 0 && h > 0 {
                encoder.copy_texture_to_texture(
                    self.view.color.as_image_copy(),
                    wgpu::TexelCopyTextureInfo {
                        texture: &self.out,
                        mip_level: 0,
                        origin: wgpu::Origin3d { x, y, z: 0 },
                        aspect: wgpu::TextureAspect::All,
                    },
                    wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
                );
            }

            let prims = self.ctx.tessellate(full.shapes, full.pixels_per_point);
            self.painter.paint(
                &gpu.device,
                &gpu.queue,
                encoder,
                &self.out_view,
                crate::ui::paint::Screen { size_px: self.size, pixels_per_point: full.pixels_per_point },
                &prims,
            );
            // Textures are freed after painting, as egui asks.
            self.painter.free_textures(&full.textures_delta);
            full.textures_delta.set.clear();
            full.textures_delta.free.clear();
            Vec::new()
        }
        fn output(&self) -> &wgpu::Texture {
            &self.out
        }
    }
}
#[cfg(feature = "app")]
pub(crate) use ui_frames::copy_color;

// ---------------------------------------------------------------------------------------------
// Readback: a ring of staging buffers so the GPU renders the next frame while one is mapped.

/// Number of staging buffers in the ring.
const RING: usize = 2;

struct Readback {
    width: u32,
    height: u32,
    padded_row: u32,
    buffers: Vec<wgpu::Buffer>,
    /// Per ring slot: the frame it holds, its submission, and its map result.
    pending: Vec<Option<Pending>>,
}

struct Pending {
    frame: usize,
    submission: Option<wgpu::SubmissionIndex>,
    mapped: Option<Receiver<Result<(), wgpu::BufferAsyncError>>>,
}

impl Readback {
    fn new(device: &wgpu::Device, width: u32, height: u32) -> Self {
        let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let padded_row = (width * 4).div_ceil(align) * align;
        let size = u64::from(padded_row) * u64::from(height);
        let buffers = (0..RING)
            .map(|i| {
                device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some(&format!("nhsim record readback {i}")),
                    size,
                    usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                    mapped_at_creation: false,
                })
            })
            .collect();
        Readback { width, height, padded_row, buffers, pending: (0..RING).map(|_| None).collect() }
    }

    /// Records the copy of `texture` into the slot of frame `k`.
    fn copy(&mut self, encoder: &mut wgpu::CommandEncoder, texture: &wgpu::Texture, k: usize) {
        let slot = k % RING;
        encoder.copy_texture_to_buffer(
            texture.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &self.buffers[slot],
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row),
                    rows_per_image: Some(self.height),
                },
            },
            wgpu::Extent3d {
                width: self.width.min(texture.width()),
                height: self.height.min(texture.height()),
                depth_or_array_layers: 1,
            },
        );
        self.pending[slot] = Some(Pending { frame: k, submission: None, mapped: None });
    }

    /// Notes the submission of frame `k` and asks for its buffer to be mapped.
    fn submitted(&mut self, k: usize, index: wgpu::SubmissionIndex) {
        let slot = k % RING;
        if let Some(p) = self.pending[slot].as_mut() {
            let (tx, rx) = mpsc::channel();
            self.buffers[slot].map_async(wgpu::MapMode::Read, .., move |r| {
                let _ = tx.send(r);
            });
            p.submission = Some(index);
            p.mapped = Some(rx);
        }
    }

    /// Waits for frame `k`, copies its pixels out (tightly packed RGBA) and sends them to `writer`.
    fn finish(&mut self, device: &wgpu::Device, k: usize, writer: &PngWriter) -> Result<(), RecordError> {
        let slot = k % RING;
        let Some(p) = self.pending[slot].take() else {
            return Ok(());
        };
        debug_assert_eq!(p.frame, k);
        let readback_err = |m: String| RecordError::Render(RenderError::Readback(m));
        device
            .poll(wgpu::PollType::Wait { submission_index: p.submission, timeout: None })
            .map_err(|e| readback_err(e.to_string()))?;
        if let Some(rx) = p.mapped {
            rx.recv().map_err(|e| readback_err(e.to_string()))?.map_err(|e| readback_err(e.to_string()))?;
        }
        let mut rgba = writer.buffer();
        rgba.clear();
        let unpadded = (self.width * 4) as usize;
        {
            let buffer = &self.buffers[slot];
            let view = buffer.get_mapped_range(..).map_err(|e| readback_err(e.to_string()))?;
            for row in view.chunks_exact(self.padded_row as usize) {
                rgba.extend_from_slice(&row[..unpadded]);
            }
        }
        self.buffers[slot].unmap();
        writer.send(k, rgba)
    }
}

// ---------------------------------------------------------------------------------------------
// PNG writers: worker threads fed through a bounded channel.

struct Job {
    frame: usize,
    rgba: Vec<u8>,
}

struct PngWriter {
    jobs: Option<SyncSender<Job>>,
    /// Pixel buffers handed back by the workers, reused for later frames.
    spare: Receiver<Vec<u8>>,
    workers: Vec<std::thread::JoinHandle<Result<usize, RecordError>>>,
    failed: Arc<std::sync::atomic::AtomicBool>,
}

impl PngWriter {
    fn start(dir: &Path, width: u32, height: u32, workers: usize) -> Self {
        let (jobs_tx, jobs_rx) = mpsc::sync_channel::<Job>(workers + 1);
        let (spare_tx, spare_rx) = mpsc::channel::<Vec<u8>>();
        let jobs_rx = Arc::new(Mutex::new(jobs_rx));
        let failed = Arc::new(std::sync::atomic::AtomicBool::new(false));
        let handles = (0..workers)
            .map(|_| {
                let jobs = Arc::clone(&jobs_rx);
                let spare = spare_tx.clone();
                let failed = Arc::clone(&failed);
                let dir = dir.to_path_buf();
                std::thread::spawn(move || {
                    let mut written = 0usize;
                    let mut rgb = Vec::new();
                    loop {
                        let job = match jobs.lock() {
                            Ok(rx) => rx.recv(),
                            Err(_) => return Err(RecordError::Worker),
                        };
                        let Ok(job) = job else { return Ok(written) };
                        let path = dir.join(frame_file_name(job.frame));
                        if let Err(e) = write_png(&path, &job.rgba, &mut rgb, width, height) {
                            failed.store(true, std::sync::atomic::Ordering::SeqCst);
                            return Err(e);
                        }
                        written += 1;
                        let _ = spare.send(job.rgba);
                    }
                })
            })
            .collect();
        PngWriter { jobs: Some(jobs_tx), spare: spare_rx, workers: handles, failed }
    }

    /// True once a worker has failed (the recording stops and reports its error).
    fn failed(&self) -> bool {
        self.failed.load(std::sync::atomic::Ordering::SeqCst)
    }

    /// A pixel buffer to fill: a returned one when available.
    fn buffer(&self) -> Vec<u8> {
        self.spare.try_recv().unwrap_or_default()
    }

    /// Queues frame `frame` (blocks while the workers are busy).
    fn send(&self, frame: usize, rgba: Vec<u8>) -> Result<(), RecordError> {
        match &self.jobs {
            Some(tx) => tx.send(Job { frame, rgba }).map_err(|_| RecordError::Worker),
            None => Err(RecordError::Worker),
        }
    }

    /// Waits for every queued frame; the number written, or the first error.
    fn join(mut self) -> Result<usize, RecordError> {
        self.jobs = None;
        let mut total = 0;
        let mut first_err = None;
        for h in self.workers.drain(..) {
            match h.join() {
                Ok(Ok(n)) => total += n,
                Ok(Err(e)) => {
                    first_err.get_or_insert(e);
                }
                Err(_) => {
                    first_err.get_or_insert(RecordError::Worker);
                }
            }
        }
        match first_err {
            Some(e) => Err(e),
            None => Ok(total),
        }
    }
}

/// Encodes `rgba` as an RGB PNG (fast compression) under a temporary name, then renames it.
pub(crate) fn write_png(
    path: &Path,
    rgba: &[u8],
    rgb: &mut Vec<u8>,
    width: u32,
    height: u32,
) -> Result<(), RecordError> {
    use image::ImageEncoder;
    rgb.clear();
    rgb.reserve(rgba.len() / 4 * 3);
    for px in rgba.chunks_exact(4) {
        rgb.extend_from_slice(&px[..3]);
    }
    let tmp = tmp_path(path);
    let result = (|| {
        let file = fs::File::create(&tmp).map_err(|source| RecordError::Write { path: path.to_path_buf(), source })?;
        let mut w = BufWriter::with_capacity(1 << 20, file);
        let enc = image::codecs::png::PngEncoder::new_with_quality(
            &mut w,
            image::codecs::png::CompressionType::Fast,
            image::codecs::png::FilterType::Sub,
        );
        enc.write_image(rgb, width, height, image::ExtendedColorType::Rgb8).map_err(|e| match e {
            image::ImageError::IoError(source) => RecordError::Write { path: path.to_path_buf(), source },
            other => RecordError::Encode { path: path.to_path_buf(), message: other.to_string() },
        })?;
        let file =
            w.into_inner().map_err(|e| RecordError::Write { path: path.to_path_buf(), source: e.into_error() })?;
        file.sync_data().ok();
        drop(file);
        fs::rename(&tmp, path).map_err(|source| RecordError::Write { path: path.to_path_buf(), source })
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_count_covers_the_horizon() {
        let o = RecordOptions { fps: 30.0, ..Default::default() };
        assert_eq!(frame_count(&o, 10.0), 301);
        assert_eq!(frame_count(&RecordOptions { frames: Some(3), ..o.clone() }, 10.0), 3);
        assert_eq!(frame_count(&RecordOptions { duration: Some(0.1), ..o.clone() }, 10.0), 4);
        assert_eq!(frame_count(&o, f64::NAN), 1);
    }

    #[test]
    fn options_are_checked() {
        assert!(check_options(&RecordOptions { fps: 0.0, ..Default::default() }).is_err());
        assert!(check_options(&RecordOptions { width: 0, ..Default::default() }).is_err());
        assert!(check_options(&RecordOptions::default()).is_ok());
    }

    #[test]
    fn unwritable_dir_is_an_error_naming_it() {
        let base = std::env::temp_dir().join(format!("nhsim-record-unit-{}", std::process::id()));
        fs::create_dir_all(&base).unwrap();
        let file = base.join("plain_file");
        fs::write(&file, b"x").unwrap();
        let err = prepare_out_dir(&file.join("frames")).unwrap_err();
        assert!(err.to_string().contains("plain_file"), "{err}");
        fs::remove_dir_all(&base).unwrap();
    }
}
