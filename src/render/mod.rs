//! The wgpu renderer: one [`Renderer`] draws a [`crate::sim::draw::DrawList`] into a [`Target`].
//!
//! # Pieces
//!
//! - [`Gpu`]: instance, adapter, device and queue. [`Gpu::headless`] takes any adapter, software
//!   ones included (Mesa lavapipe, or GL llvmpipe with `WGPU_BACKEND=gl`); the app builds its own
//!   for a window surface and wraps it with [`Gpu::from_parts`].
//! - [`Target`]: a colour texture ([`COLOR_FORMAT`], sRGB) and a depth texture that the caller
//!   owns. The window shows it, the recorder and the tests read it back with
//!   [`Target::read_rgba`]: one pixel path.
//! - [`Camera`]: an orbit camera (target, distance, yaw, pitch, vertical field of view) in f64.
//! - [`Renderer`]: pipelines and reusable GPU buffers; [`Renderer::render`] /
//!   [`Renderer::encode`] clear the target and draw one frame.
//! - [`snapshot`]: image tests against stored PNGs with a tolerance.
//!
//! # Design, and what it is built to carry later
//!
//! - **Glyphs are instanced.** Each primitive mesh (box, wheel cylinder, sphere, cone, torpedo,
//!   aircraft) has one vertex and index buffer made at start-up; every frame the glyphs expand on
//!   the CPU into per-instance records (rotation quaternion, translation, scale, colour; 64 bytes)
//!   in one shared instance buffer, drawn with one call per mesh. An aircraft is one instance, a car
//!   seven, so teams of 10,000 UAVs are 10,000 instances of one small mesh.
//! - **Polylines** are screen-space-width segment quads, one instance per segment, expanded in the
//!   vertex shader (width in pixels, round caps, anti-aliased in the fragment shader, dashes from
//!   the arc length). Trails of many thousand points are one draw call.
//! - **Surfaces** are indexed triangle meshes with normals, built once and cached until the
//!   surface changes: the ground is a quad with a procedural anti-aliased grid, a `HeightField`
//!   becomes a shaded terrain mesh (the seabed of chapter 6).
//! - **Lighting**: one directional light plus hemispheric ambient and a little specular, in linear
//!   colour; inputs are sRGB and converted; output is encoded by the sRGB target (or in the shader
//!   when the caller's format is not sRGB). Optional exponential distance fog
//!   ([`Style::fog_density`], for underwater scenes later).
//! - **Labels** are drawn by the renderer itself: DejaVu Sans Bold (from `assets/fonts/`)
//!   is rasterised by ab_glyph into an atlas once per process (ASCII, Latin-1, Greek, sub- and
//!   superscripts, arrows, mathematical symbols); each character is a screen-facing quad at the
//!   projected, pixel-snapped anchor, with a one-pixel halo for legibility on any background.
//! - **Precision**: positions stay f64 until the GPU boundary and are made relative to the camera
//!   target there, so large map coordinates do not jitter in f32. Depth is reversed-Z (1 near,
//!   0 at infinity) with an infinite far plane.
//! - **Buffers are reused** across frames and grow (to the next power of two) when needed.
//! - **No NaN reaches the GPU**: non-finite glyphs, labels and surfaces are skipped, polylines are
//!   broken at non-finite points.
//! - MSAA is not used (lines and text are anti-aliased in their shaders).
#![warn(missing_docs)]

mod camera;
mod font;
mod gpu;
mod mesh;
mod readback;
mod renderer;
pub mod snapshot;
mod target;

pub use camera::{run_bounds, Camera, FIT_SAMPLES};
/// The label font's file (DejaVu Sans Bold), for the UI's fallback font.
pub const LABEL_FONT_TTF: &[u8] = font::FONT_FILE;
pub use gpu::Gpu;
pub use readback::Readback;
pub use renderer::{Renderer, Style};
pub use target::{Target, COLOR_FORMAT, DEPTH_FORMAT};

/// Errors of the render layer.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No graphics adapter was found; the message says which package to install.
    #[error(
        "no graphics adapter found ({detail}). Without a GPU, install Mesa's software Vulkan \
         driver: `sudo apt-get install mesa-vulkan-drivers` (Debian/Ubuntu), or try OpenGL \
         llvmpipe through EGL with WGPU_BACKEND=gl (package libegl-mesa0)"
    )]
    NoAdapter {
        /// What was tried (backends, adapters seen).
        detail: String,
    },
    /// The adapter refused to create a device.
    #[error("could not create a device on adapter {adapter}: {message}")]
    Device {
        /// The adapter's summary.
        adapter: String,
        /// The wgpu error.
        message: String,
    },
    /// Reading the target back to the CPU failed.
    #[error("reading the render target back failed: {0}")]
    Readback(String),
}
