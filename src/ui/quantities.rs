//! The quantities panel: a two-column grid of the chapter's named quantities.

use crate::sim::scenario::Quantity;

/// Draws `q` as a striped grid of name and value.
pub fn quantities_ui(q: &[Quantity], ui: &mut egui::Ui) {
    if q.is_empty() {
        ui.weak("no quantities");
        return;
    }
    egui::Grid::new(ui.scope_id().with("quantities")).num_columns(2).striped(true).show(ui, |ui| {
        for item in q {
            ui.label(&item.name);
            ui.monospace(&item.value);
            ui.end_row();
        }
    });
}
