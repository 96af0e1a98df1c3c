//! Headless recording of frames to PNG, GIF or MP4 (`nhsim record`).
//!
//! [`record`] renders a loaded scene at `t = k / fps` for `k = 0, 1, ...` into one reused
//! texture and writes `frame_00000.png`, `frame_00001.png`, ... plus `scene.toml` (the resolved
//! scene) into the output directory. With `ui`, every frame shows the same layout as the window
//! ([`crate::ui::app_ui`]), painted on the one offscreen [`crate::output::canvas::Canvas`]
//! (the window keeps `egui_wgpu`).
//!
//! With [`RecordOptions::video`] the same frames go, in order, into one GIF or MP4 instead
//! (`video`; nothing else is written).
//!
//! The pipeline keeps every core busy: the GPU renders frame `k + 1` while frame `k` is read back
//! (a two-slot [`Readback`] ring), and PNG encoding (fast compression) runs on worker threads fed
//! through a bounded channel. Every file is written whole or not at all
//! ([`crate::output::atomic`]).

mod frames;
mod png_writer;
mod video;

pub use video::{ffmpeg_available, Video, NO_FFMPEG};

use std::fs;
use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::output::atomic::write_file;
use crate::output::temporaries;
use crate::output::OutputError;
use crate::render::{Gpu, Readback};
use crate::scene::{LoadedScene, SceneSource};
use crate::sim::scenario::Scenario;
use frames::{FrameSource, SceneFrames, UiFrames};
use png_writer::PngWriter;
use video::VideoWriter;

/// Largest frame side accepted (pixels).
pub const MAX_SIDE: u32 = 8192;

/// Most frames one recording may have: 100,000 frames is 55 minutes at 30 fps (at 1280 × 720,
/// up to about 69 GB of PNG).
pub const MAX_FRAMES: u64 = 100_000;

/// Bytes of PNG per pixel at most, about: rendered frames compress to 0.05–0.6 B/px with the
/// fast encoder (measured on the chapter 3, 6 and 7 scenes at 1280 × 720, with and without `--ui`).
pub const PNG_BYTES_PER_PIXEL: f64 = 0.75;

/// Staging buffers in the readback ring: one is read while the GPU fills the other.
const RING: usize = 2;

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
    /// Look straight down on the run instead of the oblique fitted view.
    pub top_view: bool,
    /// With `ui`: the lesson panel at this session's step (the scenario being the step's scene).
    pub lesson: Option<crate::ui::LessonSession>,
    /// Write the frames into one GIF or MP4 instead of PNG files in `out_dir`.
    pub video: Option<Video>,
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
            top_view: false,
            lesson: None,
            video: None,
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
/// Records `scene` as PNG frames into `opts.out_dir` on a headless GPU.
pub fn record(scene: &mut LoadedScene, opts: &RecordOptions) -> Result<RecordSummary, OutputError> {
    plan(opts, scene.scenario.duration())?;
    if opts.video.is_none() {
        prepare_out_dir(&opts.out_dir)?;
    }
    let gpu = Gpu::headless()?;
    let source = scene.source.clone();
    record_scenario(&gpu, scene.scenario.as_mut(), Some(&scene.resolved), Some(source), opts)
}

/// Records `scenario` on an existing GPU (benchmarks and tests reuse one). `resolved_toml`, when
/// given, is written as `scene.toml`; `scene` is what the scene picker shows with `ui`.
pub fn record_scenario(
    gpu: &Gpu,
    scenario: &mut dyn Scenario,
    resolved_toml: Option<&str>,
    scene: Option<SceneSource>,
    opts: &RecordOptions,
) -> Result<RecordSummary, OutputError> {
    plan(opts, scenario.duration())?;
    if opts.video.is_none() {
        prepare_out_dir(&opts.out_dir)?;
    }
    if scenario.run().is_empty() {
        scenario.simulate()?;
    }
    if let (Some(toml), None) = (resolved_toml, &opts.video) {
        write_file(&opts.out_dir.join("scene.toml"), toml.as_bytes())?;
    }
    let frames = plan(opts, scenario.duration())?.frames;

    let start = Instant::now();
    let bar = opts.progress.then(|| progress_bar(frames));
    let writer = match &opts.video {
        None => Sink::Png(PngWriter::start(&opts.out_dir, opts.width, opts.height, worker_count())),
        Some(v) => Sink::Video(VideoWriter::start(v, opts.width, opts.height, opts.fps)?),
    };
    let mut readback = Readback::new(&gpu.device, opts.width, opts.height, RING);
    let mut frame_source: Box<dyn FrameSource + '_> = if opts.ui {
        Box::new(UiFrames::new(gpu, scenario, scene, opts)?)
    } else {
        Box::new(SceneFrames::new(gpu, scenario, opts))
    };

    let mut result: Result<(), OutputError> = Ok(());
    for k in 0..frames {
        if writer.failed() {
            break;
        }
        let t = k as f64 / opts.fps;
        let mut encoder =
            gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("nhsim record frame") });
        frame_source.encode_frame(gpu, &mut encoder, t);
        readback.copy(&mut encoder, frame_source.output(), k);
        let index = gpu.queue.submit(Some(encoder.finish()));
        readback.submitted(k, index);
        // While the GPU works on frame k, hand frame k - 1 to the PNG writers.
        if k > 0 {
            if let Err(e) = hand_over(&mut readback, &gpu.device, k - 1, &writer) {
                result = Err(e);
                break;
            }
            if let Some(b) = &bar {
                b.inc(1);
            }
        }
    }
    if result.is_ok() && frames > 0 && !writer.failed() {
        result = hand_over(&mut readback, &gpu.device, frames - 1, &writer);
        if let Some(b) = &bar {
            b.inc(1);
        }
    }
    drop(frame_source);
    let written = writer.join();
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    // A worker's error is the cause of any the loop saw (a send to stopped workers fails).
    let written = written?;
    result?;
    let seconds = start.elapsed().as_secs_f64();
    Ok(RecordSummary { frames: written, seconds, fps: if seconds > 0.0 { written as f64 / seconds } else { 0.0 } })
}

/// What a recording will write, known before anything is rendered.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FramePlan {
    /// Frames to write.
    pub frames: usize,
    /// Disk the PNGs need at most, about (bytes; [`PNG_BYTES_PER_PIXEL`]).
    pub bytes: u64,
}

/// The number of frames `opts` asks for, given the scenario's horizon (frames at
/// `0, 1/fps, ...` up to and including the duration), in f64: it may be far too many.
pub fn frame_count(opts: &RecordOptions, horizon: f64) -> f64 {
    if let Some(n) = opts.frames {
        return n as f64;
    }
    let d = opts.duration.unwrap_or(horizon);
    let d = if d.is_finite() { d.max(0.0) } else { 0.0 };
    (d * opts.fps + 1e-9).floor() + 1.0
}

/// The frames and disk a recording of `opts` over a horizon of `horizon` seconds needs; bad
/// input beyond [`MAX_FRAMES`].
pub fn plan(opts: &RecordOptions, horizon: f64) -> Result<FramePlan, OutputError> {
    check_options(opts)?;
    let frames = frame_count(opts, horizon);
    let bytes = frames * f64::from(opts.width) * f64::from(opts.height) * PNG_BYTES_PER_PIXEL;
    if frames > MAX_FRAMES as f64 {
        return Err(OutputError::TooManyFrames { frames, bytes, limit: MAX_FRAMES });
    }
    Ok(FramePlan { frames: frames as usize, bytes: bytes as u64 })
}

fn check_options(opts: &RecordOptions) -> Result<(), OutputError> {
    if !(opts.fps.is_finite() && opts.fps > 0.0) {
        return Err(invalid(format!("fps must be a positive number, got {}", opts.fps)));
    }
    if let Some(d) = opts.duration {
        if !(d.is_finite() && d >= 0.0) {
            return Err(invalid(format!("duration must be a number ≥ 0 s, got {d}")));
        }
    }
    for (name, v) in [("width", opts.width), ("height", opts.height)] {
        if v == 0 || v > MAX_SIDE {
            return Err(invalid(format!("{name} must be in 1..={MAX_SIDE} pixels, got {v}")));
        }
    }
    Ok(())
}

/// Creates `dir` and checks that a file can be written into it (before anything is rendered).
fn prepare_out_dir(dir: &Path) -> Result<(), OutputError> {
    fs::create_dir_all(dir).map_err(|source| OutputError::CreateDir { path: dir.to_path_buf(), source })?;
    // A temporary of the writer's own naming (this also sweeps the stale ones of killed writers).
    let (probe, file) = temporaries::create(&dir.join("write-test"))
        .map_err(|source| OutputError::NotWritable { path: dir.to_path_buf(), source })?;
    drop(file);
    temporaries::discard(&probe);
    Ok(())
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

/// An [`OutputError::InvalidOptions`] of the recorder.
fn invalid(message: String) -> OutputError {
    OutputError::InvalidOptions { what: "record", message }
}

/// Where the frames go: PNG files, or one video.
enum Sink {
    Png(PngWriter),
    Video(VideoWriter),
}

impl Sink {
    fn failed(&self) -> bool {
        match self {
            Sink::Png(w) => w.failed(),
            Sink::Video(w) => w.failed(),
        }
    }

    fn buffer(&self) -> Vec<u8> {
        match self {
            Sink::Png(w) => w.buffer(),
            Sink::Video(w) => w.buffer(),
        }
    }

    fn send(&self, k: usize, rgba: Vec<u8>) -> Result<(), OutputError> {
        match self {
            Sink::Png(w) => w.send(k, rgba),
            // Frames arrive in order.
            Sink::Video(w) => w.send(rgba),
        }
    }

    fn join(self) -> Result<usize, OutputError> {
        match self {
            Sink::Png(w) => w.join(),
            Sink::Video(w) => w.join(),
        }
    }
}

/// Waits for frame `k`'s pixels and queues them for the writers (in a reused buffer).
fn hand_over(readback: &mut Readback, device: &wgpu::Device, k: usize, writer: &Sink) -> Result<(), OutputError> {
    let mut rgba = writer.buffer();
    rgba.clear();
    readback.finish_into(device, k, &mut rgba)?;
    writer.send(k, rgba)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_count_covers_the_horizon() {
        let o = RecordOptions { fps: 30.0, ..Default::default() };
        assert_eq!(frame_count(&o, 10.0), 301.0);
        assert_eq!(frame_count(&RecordOptions { frames: Some(3), ..o.clone() }, 10.0), 3.0);
        assert_eq!(frame_count(&RecordOptions { duration: Some(0.1), ..o.clone() }, 10.0), 4.0);
        assert_eq!(frame_count(&o, f64::NAN), 1.0);
        assert_eq!(frame_count(&RecordOptions { fps: 1e9, duration: Some(8.0), ..o.clone() }, 1.0), 8e9 + 1.0);
    }

    #[test]
    fn the_plan_has_a_frame_limit_and_a_disk_estimate() {
        let o = RecordOptions { fps: 30.0, width: 1000, height: 100, ..Default::default() };
        let p = plan(&o, 10.0).unwrap();
        assert_eq!(p, FramePlan { frames: 301, bytes: 301 * 75_000 });
        for too_many in [
            RecordOptions { fps: 1e9, duration: Some(8.0), ..o.clone() },
            RecordOptions { frames: Some(MAX_FRAMES as usize + 1), ..o.clone() },
            RecordOptions { fps: f64::MAX, ..o.clone() },
        ] {
            let e = plan(&too_many, 10.0).unwrap_err();
            assert!(e.is_bad_input() && e.to_string().contains(&MAX_FRAMES.to_string()), "{e}");
        }
        assert!(plan(&RecordOptions { frames: Some(MAX_FRAMES as usize), ..o }, 10.0).is_ok());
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
