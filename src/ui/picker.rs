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
    let combo = egui::ComboBox::from_id_salt("scene_picker")
        .selected_text(shown)
        .width(ui.available_width().min(260.0))
        .show_ui(ui, |ui| {
            for (i, s) in scenes.iter().enumerate() {
                let item = ui.selectable_value(current, i, s.name()).on_hover_text(s.label());
                record_rect(ui.ctx(), &format!("picker:{}", s.name()), item.rect);
            }
        });
    record_rect(ui.ctx(), "picker", combo.response.rect);
    *current != before
}

/// Notes where a widget was laid out under `name` (the web page's test hook clicks there).
pub fn record_rect(ctx: &egui::Context, name: &str, rect: egui::Rect) {
    ctx.data_mut(|d| d.insert_temp(egui::Id::unique(("nhsim_rect", name)), rect));
}

/// Where the widget `name` was laid out last (`"picker"`, `"picker:SCENE"`), in points.
pub fn recorded_rect(ctx: &egui::Context, name: &str) -> Option<egui::Rect> {
    ctx.data(|d| d.get_temp::<egui::Rect>(egui::Id::unique(("nhsim_rect", name))))
}
