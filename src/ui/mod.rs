//! egui panels over the scenario parameter structs, and the whole app layout.
//!
//! Panels are plain functions over the same `pub` parameter structs that scene files fill in.
//! [`app_ui`] lays out the full app; the window ([`crate::app`]) and `record --ui` both call
//! it, so a recorded frame shows what the window shows.

mod bars;
pub mod explain;
mod layout;
pub mod lesson;
pub mod paint;
mod params;
mod picker;
mod plot_marks;
pub(crate) mod plots;
mod quantities;
pub mod sweep_panel;
pub mod sweep_plot;
mod table;
mod transport;

pub use bars::input_bars_ui;
pub use layout::{
    app_ui, app_ui_in, project_handles, AppState, AppUiOutput, CameraRequest, HandleDrag, FIRST_STREAMED_S,
    HANDLE_PICK_RADIUS, LEFT_PANEL_WIDTH, RIGHT_PANEL_WIDTH, STREAM_FRAME_S,
};
pub use lesson::{LessonSession, LoadRequest};
pub use params::{params_ui, slider_range};
pub use picker::{record_rect, recorded_rect, scene_picker_ui};
pub use plots::{plots_ui, thinned};
pub use quantities::quantities_ui;
pub use table::table_ui;
pub use transport::{transport_ui, Transport, STEP_S};

/// A fresh egui context with [`install_fonts`] applied: what the window and the offscreen canvas
/// both start from.
pub fn new_context() -> egui::Context {
    let ctx = egui::Context::default();
    install_fonts(&ctx);
    ctx
}

/// Adds DejaVu Sans Bold (the 3D labels' font, already embedded) as the last fallback of both
/// families, so that the mathematical symbols egui's fonts lack (↦, ‖, ∈, ⊂, √) are drawn rather
/// than boxes. It is used only for glyphs no earlier font has.
pub fn install_fonts(ctx: &egui::Context) {
    use egui::epaint::text::{FontInsert, FontPriority, InsertFontFamily};
    let families = [egui::FontFamily::Proportional, egui::FontFamily::Monospace]
        .into_iter()
        .map(|family| InsertFontFamily { family, priority: FontPriority::Lowest })
        .collect();
    let data = egui::FontData::from_static(crate::render::LABEL_FONT_TTF);
    ctx.add_font(FontInsert::new("dejavu-sans-bold-fallback", data, families));
}

/// Replaces characters the built-in fonts lack with look-alikes (‖ → ||), so that no label,
/// legend or table cell shows a missing-glyph box.
pub fn displayable(ctx: &egui::Context, text: &str, font: &egui::FontId) -> String {
    ctx.fonts_mut(|f| {
        if f.has_glyphs(font, text) {
            return text.to_string();
        }
        text.chars()
            .map(|c| match c {
                c if f.has_glyph(font, c) => c.to_string(),
                '‖' => "||".to_string(),
                '′' => "'".to_string(),
                '−' => "-".to_string(),
                '≤' => "<=".to_string(),
                '≥' => ">=".to_string(),
                '\u{302}' => "^".to_string(),
                c => c.to_string(),
            })
            .collect()
    })
}

/// [`displayable`] in the body font of `ui`.
pub fn body_text(ui: &egui::Ui, text: &str) -> String {
    let font = egui::TextStyle::Body.resolve(ui.style());
    displayable(ui.ctx(), text, &font)
}
