//! The quantities panel: a two-column grid of the chapter's named quantities.

use crate::sim::scenario::Quantity;

/// Draws `q` as a striped grid of name and value.
pub fn quantities_ui(q: &[Quantity], ui: &mut egui::Ui) {
    if q.is_empty() {
        ui.weak("no quantities");
        return;
    }
    // Long names and values are truncated (the full text shows on hover), so the panel keeps its
    // width.
    let col = ((ui.available_width() - 12.0) / 2.0).max(60.0);
    egui::Grid::new(ui.scope_id().with("quantities")).num_columns(2).striped(true).max_col_width(col).show(ui, |ui| {
        for item in q {
            let (name, value) = (super::body_text(ui, &item.name), super::body_text(ui, &item.value));
            ui.add(egui::Label::new(&name).truncate()).on_hover_text(&name);
            ui.add(egui::Label::new(egui::RichText::new(&value).monospace()).truncate()).on_hover_text(&value);
            ui.end_row();
        }
    });
}
