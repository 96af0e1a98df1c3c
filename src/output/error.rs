//! [`OutputError`]: the one error enum of the output boundary (`run`'s files, `record`,
//! `figures`). Every variant that touches a file names it; [`OutputError::is_bad_input`] tells
//! what the user gave wrong (exit 2) from failures to render or write (exit 1).

use std::path::PathBuf;

use thiserror::Error;

use crate::scene::SceneError;
use crate::sim::SimError;

/// What can go wrong writing an output.
#[derive(Debug, Error)]
pub enum OutputError {
    /// A program an output needs is not installed (`ffmpeg` for `--mp4`).
    #[error("{message}")]
    MissingTool {
        /// What is missing and how to get it.
        message: String,
    },
    /// The options cannot be used.
    #[error("invalid {what} options: {message}")]
    InvalidOptions {
        /// Whose options: "record", "figure".
        what: &'static str,
        /// What is wrong.
        message: String,
    },
    /// A figure spec is malformed (no panels, a panel without series).
    #[error("{figure}: {message}")]
    InvalidSpec {
        /// The figure's file.
        figure: String,
        /// What is wrong.
        message: String,
    },
    /// A figure series' scene could not be loaded or simulated.
    #[error("{figure}: scene {scene}: {source}")]
    Scene {
        /// The figure's file.
        figure: String,
        /// The scene file name as the spec gives it.
        scene: String,
        /// Why.
        source: Box<SceneError>,
    },
    /// A figure series names a signal its scene's run does not have.
    #[error("{figure}, panel {panel}: signal `{signal}` is not in the run of {scene} (it has: {available})")]
    MissingSignal {
        /// The figure's file.
        figure: String,
        /// The panel, as "(c) caption".
        panel: String,
        /// The missing signal.
        signal: String,
        /// The scene, with its overrides when it has some (`ch4_smooth.toml with --set ...`).
        scene: String,
        /// The signals the run has.
        available: String,
    },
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
    #[cfg(feature = "render")]
    #[error(transparent)]
    Render(#[from] crate::render::RenderError),
    /// The scenario could not be simulated.
    #[error("simulation failed: {0}")]
    Simulate(#[from] SimError),
    /// An output is a file the command already reads or writes (bad input).
    #[error("{output} is the same file as {other}: give each output a file of its own")]
    SameFile {
        /// The output, as the user named it (`--json o.csv`).
        output: String,
        /// The input or earlier output it clashes with (`the scene file x.toml`, `--csv o.csv`).
        other: String,
    },
    /// A recording asks for more frames than one may have (bad input).
    #[error(
        "{frames:.0} frames (up to about {} of PNG) are more than a recording may have ({limit}): \
         lower the frame rate, the duration or the frame count", human_bytes(*bytes)
    )]
    TooManyFrames {
        /// Frames asked for (f64: it may not fit an integer).
        frames: f64,
        /// Disk they would need, about (bytes).
        bytes: f64,
        /// The most frames a recording may have.
        limit: u64,
    },
    /// A PNG worker thread stopped without saying why (it panicked).
    #[error("a PNG writer thread stopped unexpectedly")]
    Worker,
}

impl OutputError {
    /// True for errors in what the user gave (options, specs, scenes, signal names, paths).
    pub fn is_bad_input(&self) -> bool {
        matches!(
            self,
            OutputError::InvalidOptions { .. }
                | OutputError::InvalidSpec { .. }
                | OutputError::Scene { .. }
                | OutputError::MissingSignal { .. }
                | OutputError::SameFile { .. }
                | OutputError::TooManyFrames { .. }
        )
    }
}

/// `bytes` in decimal units with three significant digits: `166 MB`, `5.52 PB`.
pub fn human_bytes(bytes: f64) -> String {
    const UNITS: [&str; 7] = ["B", "kB", "MB", "GB", "TB", "PB", "EB"];
    if !bytes.is_finite() {
        return "more than any disk holds".into();
    }
    let mut value = bytes.max(0.0);
    let mut unit = 0;
    while value >= 999.5 && unit + 1 < UNITS.len() {
        value /= 1000.0;
        unit += 1;
    }
    let decimals = if unit == 0 || value >= 99.95 {
        0
    } else if value >= 9.995 {
        1
    } else {
        2
    };
    format!("{value:.decimals$} {}", UNITS[unit])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn byte_counts_read_well() {
        assert_eq!(human_bytes(512.0), "512 B");
        assert_eq!(human_bytes(166_000_000.0), "166 MB");
        assert_eq!(human_bytes(5.52e15), "5.52 PB");
        assert_eq!(human_bytes(12_345.0), "12.3 kB");
        assert_eq!(human_bytes(f64::INFINITY), "more than any disk holds");
    }
}
