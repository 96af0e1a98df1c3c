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
        )
    }
}
