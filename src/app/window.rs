//! The native window: eframe's winit + egui-wgpu integration running [`NhsimApp`].

use super::shell::{NhsimApp, StartOptions};
use super::AppError;
use crate::scene::{SceneError, SceneSource};
use crate::ui::LessonSession;

/// Initial window size (logical pixels).
const WINDOW_SIZE: [f32; 2] = [1280.0, 720.0];

/// Opens the window on `scene` (or the default shipped scene) with `--set` style `overrides`, and
/// runs until it is closed.
pub fn run_app(scene: Option<SceneSource>, overrides: Vec<String>) -> Result<(), AppError> {
    run_with(StartOptions { scene, overrides, ..StartOptions::default() })
}

/// Opens the window on the first step of `lesson`, and runs until it is closed.
pub fn run_lesson(lesson: crate::lesson::Lesson) -> Result<(), AppError> {
    let mut session = LessonSession::new(lesson);
    let Some(first) = session.load_request(0) else {
        return Err(AppError::Scene(SceneError::Io {
            path: session.lesson.file.clone(),
            source: std::io::Error::new(std::io::ErrorKind::InvalidInput, "the lesson's first scene is not shipped"),
        }));
    };
    session.loading = false;
    run_with(StartOptions {
        scene: Some(first.source),
        overrides: first.set,
        lesson: Some(session),
        ..StartOptions::default()
    })
}

/// Opens the window on what `opts` names and runs until it is closed.
fn run_with(opts: StartOptions) -> Result<(), AppError> {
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
