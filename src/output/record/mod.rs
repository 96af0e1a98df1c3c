//! Headless recording of frames to PNG (`nhsim record`).
//!
//! [`record`] renders a loaded scene at `t = k / fps` for `k = 0, 1, ...` into one reused
//! texture and writes `frame_00000.png`, `frame_00001.png`, ... plus `scene.toml` (the resolved
//! scene) into the output directory. With `ui`, every frame shows the same layout as the window
//! ([`crate::ui::app_ui`]), painted on the one offscreen [`crate::output::canvas::Canvas`]
//! (the window keeps `egui_wgpu`).
//!
//! The pipeline keeps every core busy: the GPU renders frame `k + 1` while frame `k` is read back
//! (a two-slot [`Readback`] ring), and PNG encoding (fast compression) runs on worker threads fed
//! through a bounded channel. Every file is written whole or not at all
//! ([`crate::output::atomic`]).

mod frames;
mod png_writer;

use std::fs;
use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::output::atomic::write_atomic;
use crate::output::OutputError;
use crate::render::{Gpu, Readback};
use crate::scene::LoadedScene;
use crate::sim::scenario::Scenario;
use frames::{FrameSource, SceneFrames, UiFrames};
use png_writer::PngWriter;

/// Largest frame side accepted (pixels).
pub const MAX_SIDE: u32 = 8192;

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
/// Records `scene` as PNG frames into `opts.out_dir` on a headless GPU.
pub fn record(scene: &mut LoadedScene, opts: &RecordOptions) -> Result<RecordSummary, OutputError> {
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
) -> Result<RecordSummary, OutputError> {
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
    let mut readback = Readback::new(&gpu.device, opts.width, opts.height, RING);
    let mut frame_source: Box<dyn FrameSource + '_> = if opts.ui {
        Box::new(UiFrames::new(gpu, scenario, scene_path, opts)?)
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
    let probe = dir.join(format!(".nhsim-write-test-{}", std::process::id()));
    fs::write(&probe, b"ok").map_err(|source| OutputError::NotWritable { path: dir.to_path_buf(), source })?;
    fs::remove_file(&probe).map_err(|source| OutputError::NotWritable { path: dir.to_path_buf(), source })?;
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

/// Waits for frame `k`'s pixels and queues them for the PNG writers (in a reused buffer).
fn hand_over(readback: &mut Readback, device: &wgpu::Device, k: usize, writer: &PngWriter) -> Result<(), OutputError> {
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
