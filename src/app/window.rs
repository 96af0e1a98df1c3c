//! The native window: eframe's winit + egui-wgpu integration running [`NhsimApp`].

use super::shell::{NhsimApp, StartOptions};
use super::AppError;
use crate::scene::SceneSource;

/// Initial window size (logical pixels).
const WINDOW_SIZE: [f32; 2] = [1280.0, 720.0];

/// Opens the window on `scene` (or the default shipped scene) with `--set` style `overrides`, and
/// runs until it is closed.
pub fn run_app(scene: Option<SceneSource>, overrides: Vec<String>) -> Result<(), AppError> {
    let opts = StartOptions { scene, overrides, ..StartOptions::default() };
    let native = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default().with_inner_size(WINDOW_SIZE).with_title("nhsim"),
        renderer: eframe::Renderer::Wgpu,
        wgpu_options: super::view::wgpu_options(),
        ..eframe::NativeOptions::default()
    };
    eframe::run_native("nhsim", native, Box::new(move |cc| Ok(Box::new(NhsimApp::new(cc, opts))))).map_err(|e| {
        AppError::window(
            "cannot open the window (without a GPU install Mesa's software Vulkan, mesa-vulkan-drivers, \
             or try WGPU_BACKEND=gl)",
            e,
        )
    })
}
