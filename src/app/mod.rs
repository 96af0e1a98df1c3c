//! The app, native window and web page alike: one eframe [`shell::NhsimApp`].
//!
//! One code path: eframe runs the app natively (winit + egui-wgpu inside, `run_app`) and in
//! a browser canvas (its web runner, WebGPU where the browser has it and WebGL2 otherwise,
//! `web::WebHandle` on wasm32). Each frame the layout ([`crate::ui::app_ui_in`]) runs first
//! (so the central panel's size is known), then the one [`crate::render::Renderer`] draws the
//! scene into a [`crate::render::Target`] of that size, which egui shows as a native texture.
//! A bar above the layout holds what only the app has: copy link, save and load scene, save
//! frame, record a GIF (`share`).
//!
//! `RUST_LOG=nhsim::timing=info` (or `NHSIM_TIMING=1`) logs the time from start to the first
//! frame on stderr (natively; on the web in the console).

mod files;
#[cfg(not(target_arch = "wasm32"))]
pub mod settings;
mod share;
pub mod shell;
mod view;
#[cfg(target_arch = "wasm32")]
pub mod web;
#[cfg(not(target_arch = "wasm32"))]
mod window;

#[cfg(not(target_arch = "wasm32"))]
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
    #[cfg_attr(target_arch = "wasm32", allow(dead_code))]
    fn window(what: &'static str, e: impl std::fmt::Display) -> Self {
        AppError::Window { what, message: e.to_string() }
    }
}

/// True when a window can be opened: `DISPLAY` or `WAYLAND_DISPLAY` is set and not empty.
pub fn has_display() -> bool {
    ["DISPLAY", "WAYLAND_DISPLAY"].iter().any(|v| std::env::var_os(v).is_some_and(|s| !s.is_empty()))
}
