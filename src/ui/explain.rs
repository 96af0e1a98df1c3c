//! The "What you see" panel: a scenario's [`Explanation`] typeset for a student — the caption,
//! the model with its fields, the law with its current values, each with its equation number.
//!
//! The markup of [`crate::sim::scenario::explain`] (`x_1`, `e^{−βt}`) is laid out as egui text
//! sections: sub- and superscripts in a smaller font, lowered or raised, so that no glyph the
//! font lacks is needed for them.

use crate::sim::scenario::explain::{runs, Equation, Explanation, Script};

/// A [`egui::text::LayoutJob`] of `markup` at `size` points in `color`: sub- and superscripts at
/// 70 % of the size, aligned to the bottom or top of the line.
pub fn typeset(ui: &egui::Ui, markup: &str, size: f32, color: egui::Color32) -> egui::text::LayoutJob {
    let mut job = egui::text::LayoutJob::default();
    for (script, text) in runs(markup) {
        let (font_size, valign) = match script {
            Script::Normal => (size, egui::Align::Center),
            Script::Sub => (size * 0.7, egui::Align::BOTTOM),
            Script::Super => (size * 0.7, egui::Align::TOP),
        };
        let font = egui::FontId::proportional(font_size);
        let text = super::displayable(ui.ctx(), &text, &font);
        job.append(&text, 0.0, egui::TextFormat { font_id: font, color, valign, ..Default::default() });
    }
    job
}

/// The body font size of `ui`.
fn body_size(ui: &egui::Ui) -> f32 {
    egui::TextStyle::Body.resolve(ui.style()).size
}

/// One equation: its label (weak), the typeset equation, and its number at the right.
fn equation_ui(ui: &mut egui::Ui, e: &Equation) {
    let size = body_size(ui);
    let color = ui.visuals().strong_text_color();
    ui.horizontal_wrapped(|ui| {
        ui.label(egui::RichText::new(format!("{}:", super::body_text(ui, &e.label))).weak());
        ui.add(egui::Label::new(typeset(ui, &e.text, size, color)).wrap());
        if !e.number.is_empty() {
            ui.label(egui::RichText::new(&e.number).weak().italics());
        }
    });
}

/// The caption as a wrapped paragraph.
fn caption_ui(e: &Explanation, ui: &mut egui::Ui) {
    let (size, text) = (body_size(ui), ui.visuals().text_color());
    ui.add(egui::Label::new(typeset(ui, &e.caption, size, text)).wrap());
}

/// The model, the law and the notes, each under its heading.
fn sections_ui(e: &Explanation, ui: &mut egui::Ui) {
    let (size, text) = (body_size(ui), ui.visuals().text_color());
    let sections: [(&str, &[Equation]); 2] = [("Model", &e.model), ("Control applied (current values)", &e.law)];
    for (title, eqs) in sections {
        if !eqs.is_empty() {
            ui.label(egui::RichText::new(title).strong());
            for eq in eqs {
                equation_ui(ui, eq);
            }
            ui.add_space(4.0);
        }
    }
    if !e.notes.is_empty() {
        ui.label(egui::RichText::new("Try").strong());
        for n in &e.notes {
            ui.horizontal_wrapped(|ui| {
                ui.label("•");
                ui.add(egui::Label::new(typeset(ui, n, size, text)).wrap());
            });
        }
    }
}

/// Draws `e` in one column: the caption as a paragraph, then the model, the law and the notes.
pub fn explanation_ui(e: &Explanation, ui: &mut egui::Ui) {
    caption_ui(e, ui);
    ui.add_space(4.0);
    sections_ui(e, ui);
}

/// The panel under the 3D view: the caption on the left and the equations on the right when
/// the panel is wide enough, one column otherwise; it scrolls when it is long.
pub fn explanation_panel_ui(e: &Explanation, ui: &mut egui::Ui) {
    egui::ScrollArea::vertical().id_salt("what you see").auto_shrink([false, false]).show(ui, |ui| {
        if ui.available_width() >= 560.0 {
            ui.columns(2, |cols| {
                caption_ui(e, &mut cols[0]);
                sections_ui(e, &mut cols[1]);
            });
        } else {
            explanation_ui(e, ui);
        }
    });
}
