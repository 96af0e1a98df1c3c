//! The winit window and its event loop.
//!
//! One window: egui panels ([`crate::ui::app_ui`]) around the 3D view. Each frame the layout runs
//! first (so the central panel's size is known), then the [`crate::render::Renderer`] draws the
//! scene into a [`crate::render::Target`] of that size, and egui paints the panels and the view
//! image onto the window surface.
//!
//! Set `NHSIM_TIMING=1` to print the time from start to the first presented frame on stderr.

#[cfg(nhsim_scene_api)] // TEMPORARY: until crate::scene::{load_file, list_scenes, ...} land.
mod window;

#[cfg(nhsim_scene_api)]
pub use window::run_app;

/// Opens the window (not available until scene loading lands).
#[cfg(not(nhsim_scene_api))]
pub fn run_app(_scene: Option<std::path::PathBuf>, _overrides: Vec<String>) -> anyhow::Result<()> {
    anyhow::bail!("the window needs crate::scene::load_file, which is not there yet")
}

/// True when a window can be opened: `DISPLAY` or `WAYLAND_DISPLAY` is set and not empty.
pub fn has_display() -> bool {
    ["DISPLAY", "WAYLAND_DISPLAY"].iter().any(|v| std::env::var_os(v).is_some_and(|s| !s.is_empty()))
}
