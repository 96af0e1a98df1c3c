//! The scene picker: a combo box over the scenes on offer (the shipped ones, or the files of the
//! opened scene's folder).

use crate::scene::SceneSource;

/// Draws a combo box over `scenes`; true when the user picked another one (then `current` holds
/// its index).
pub fn scene_picker_ui(scenes: &[SceneSource], current: &mut usize, ui: &mut egui::Ui) -> bool {
    if scenes.is_empty() {
        ui.weak("no scene files found");
        return false;
    }
    let before = *current;
    let shown = scenes.get(*current).map(SceneSource::name).unwrap_or_else(|| "(none)".to_string());
    egui::ComboBox::from_id_salt("scene_picker").selected_text(shown).width(ui.available_width().min(260.0)).show_ui(
        ui,
        |ui| {
            for (i, s) in scenes.iter().enumerate() {
                ui.selectable_value(current, i, s.name()).on_hover_text(s.label());
            }
        },
    );
    *current != before
}
