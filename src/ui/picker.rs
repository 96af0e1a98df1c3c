//! The scene picker: a combo box over the scene files found.

use std::path::{Path, PathBuf};

/// The name shown for a scene file: its file stem.
pub fn scene_label(p: &Path) -> String {
    p.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| p.display().to_string())
}

/// Draws a combo box over `scenes`; true when the user picked another one (then `current` holds
/// its index).
pub fn scene_picker_ui(scenes: &[PathBuf], current: &mut usize, ui: &mut egui::Ui) -> bool {
    if scenes.is_empty() {
        ui.weak("no scene files found");
        return false;
    }
    let before = *current;
    let shown = scenes.get(*current).map(|p| scene_label(p)).unwrap_or_else(|| "(none)".to_string());
    egui::ComboBox::from_id_salt("scene_picker").selected_text(shown).width(ui.available_width().min(260.0)).show_ui(
        ui,
        |ui| {
            for (i, p) in scenes.iter().enumerate() {
                ui.selectable_value(current, i, scene_label(p)).on_hover_text(p.display().to_string());
            }
        },
    );
    *current != before
}
