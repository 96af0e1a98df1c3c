//! The quantities panel: a two-column grid of the chapter's named quantities.

use crate::sim::scenario::Quantity;

/// Draws `q` as a striped grid of name and value. Long names and values wrap inside their
/// column (nothing is cut off, and nothing needs a tooltip to be read).
pub fn quantities_ui(q: &[Quantity], ui: &mut egui::Ui) {
    if q.is_empty() {
        ui.weak("no quantities");
        return;
    }
    let col = ((ui.available_width() - 12.0) / 2.0).max(60.0);
    egui::Grid::new(ui.scope_id().with("quantities")).num_columns(2).striped(true).max_col_width(col).show(ui, |ui| {
        for item in q {
            let (name, value) = (super::body_text(ui, &item.name), super::body_text(ui, &item.value));
            ui.add(egui::Label::new(&name).wrap());
            ui.add(egui::Label::new(egui::RichText::new(&value).monospace()).wrap());
            ui.end_row();
        }
    });
}
