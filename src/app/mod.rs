//! The winit window and its event loop.
//!
//! One window: egui panels ([`crate::ui::app_ui`]) around the 3D view. Each frame the layout runs
//! first (so the central panel's size is known), then the [`crate::render::Renderer`] draws the
//! scene into a [`crate::render::Target`] of that size, and egui paints the panels and the view
//! image onto the window surface.
//!
//! Set `NHSIM_TIMING=1` to print the time from start to the first presented frame on stderr.

mod window;

pub use window::run_app;

/// True when a window can be opened: `DISPLAY` or `WAYLAND_DISPLAY` is set and not empty.
pub fn has_display() -> bool {
    ["DISPLAY", "WAYLAND_DISPLAY"].iter().any(|v| std::env::var_os(v).is_some_and(|s| !s.is_empty()))
}
