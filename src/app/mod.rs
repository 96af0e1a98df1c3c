//! The winit window and its event loop.
//!
//! One window: egui panels ([`crate::ui::app_ui`]) around the 3D view. Each frame the layout runs
//! first (so the central panel's size is known), then the [`crate::render::Renderer`] draws the
//! scene into a [`crate::render::Target`] of that size, and egui paints the panels and the view
//! image onto the window surface.
//!
//! `RUST_LOG=nhsim::timing=info` (or `NHSIM_TIMING=1`) logs the time from start to the first
//! presented frame on stderr.

pub mod settings;
mod window;

pub use window::{run_app, run_lesson};

use crate::scene::SceneError;
use crate::sim::SimError;
use thiserror::Error;

/// Why the app could not start or stopped. The `Display` text is one line, fit for stderr.
#[derive(Debug, Error)]
pub enum AppError {
    /// The scene could not be loaded.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// The scene loaded but could not be simulated.
    #[error("{path}: {source}")]
    Simulate {
        /// The scene file.
        path: String,
        /// The core's error.
        source: SimError,
    },
    /// The window, its surface or its GPU device could not be set up, or the event loop failed.
    #[error("{what}: {message}")]
    Window {
        /// What failed, in words.
        what: &'static str,
        /// The library's message.
        message: String,
    },
}

impl AppError {
    /// A window-system or GPU failure: `what` failed because of `e`.
    fn window(what: &'static str, e: impl std::fmt::Display) -> Self {
        AppError::Window { what, message: e.to_string() }
    }
}

/// True when a window can be opened: `DISPLAY` or `WAYLAND_DISPLAY` is set and not empty.
pub fn has_display() -> bool {
    ["DISPLAY", "WAYLAND_DISPLAY"].iter().any(|v| std::env::var_os(v).is_some_and(|s| !s.is_empty()))
}
