//! The tables panel: a scenario's [`Table`]s (e.g. the measured Table 4.1) as striped grids.

use crate::sim::scenario::Table;

/// Header lines are broken at spaces to about this many characters, so that eight columns with
/// long headers ("settling 2 % (s)") fit a side panel.
const HEADER_WRAP_CHARS: usize = 7;

/// Draws every table of `tables`: title, a striped grid (header row in bold, numbers in
/// monospace) and the note. A row shorter than the header is padded with empty
/// cells; extra cells are shown under an empty header. Wide tables scroll horizontally.
pub fn table_ui(tables: &[Table], ui: &mut egui::Ui) {
    if tables.is_empty() {
        ui.weak("no tables");
        return;
    }
    for (i, table) in tables.iter().enumerate() {
        if i > 0 {
            ui.add_space(6.0);
        }
        if !table.title.is_empty() {
            ui.label(egui::RichText::new(super::body_text(ui, &table.title)).strong());
        }
        let ncols = table.rows.iter().map(Vec::len).chain(Some(table.columns.len())).max().unwrap_or(0);
        if ncols == 0 {
            ui.weak("(empty table)");
        } else {
            egui::ScrollArea::horizontal().id_salt(("table", i)).auto_shrink([false, true]).show(ui, |ui| {
                egui::Grid::new(("table grid", i))
                    .striped(true)
                    .num_columns(ncols)
                    .spacing(egui::vec2(5.0, 2.0))
                    .min_col_width(0.0)
                    .show(ui, |ui| {
                        for c in 0..ncols {
                            let head = table.columns.get(c).map(String::as_str).unwrap_or("");
                            ui.label(egui::RichText::new(wrap_header(head, HEADER_WRAP_CHARS)).small().strong());
                        }
                        ui.end_row();
                        for row in &table.rows {
                            for c in 0..ncols {
                                cell(ui, row.get(c).map(String::as_str).unwrap_or(""));
                            }
                            ui.end_row();
                        }
                    });
            });
        }
        if !table.note.is_empty() {
            ui.add(egui::Label::new(egui::RichText::new(super::body_text(ui, &table.note)).small().weak()).wrap());
        }
    }
}

/// One cell: numbers in monospace digits (so that columns of numbers line up), text as it is.
fn cell(ui: &mut egui::Ui, text: &str) {
    let rich = egui::RichText::new(super::body_text(ui, text));
    ui.label(if looks_numeric(text) {
        rich.family(egui::FontFamily::Monospace).size(small_size(ui))
    } else {
        rich.small()
    });
}

/// The size of egui's small text style, for monospace cells of the same height.
fn small_size(ui: &egui::Ui) -> f32 {
    egui::TextStyle::Small.resolve(ui.style()).size
}

/// True for cells such as `3.21`, `-0.5`, `1e-3`, `12 %`, `∞`: they are shown in monospace.
fn looks_numeric(text: &str) -> bool {
    let t = text.trim().trim_end_matches('%').trim();
    !t.is_empty() && (t == "∞" || t == "—" || t.parse::<f64>().is_ok())
}

/// Breaks `text` at spaces into lines of about `width` characters (a word longer than `width`
/// stays whole).
pub(crate) fn wrap_header(text: &str, width: usize) -> String {
    let mut out = String::new();
    let mut line_len = 0usize;
    for word in text.split_whitespace() {
        let n = word.chars().count();
        if line_len > 0 && line_len + 1 + n > width {
            out.push('\n');
            line_len = 0;
        } else if line_len > 0 {
            out.push(' ');
            line_len += 1;
        }
        out.push_str(word);
        line_len += n;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn headers_wrap_at_spaces() {
        assert_eq!(wrap_header("settling 2 % (s)", 10), "settling 2\n% (s)");
        assert_eq!(wrap_header("pure feedback", 10), "pure\nfeedback");
        assert_eq!(wrap_header("u1", 10), "u1");
        assert_eq!(wrap_header("averylongheaderword x", 10), "averylongheaderword\nx");
        assert_eq!(wrap_header("", 10), "");
    }

    #[test]
    fn numbers_are_recognised() {
        assert!(looks_numeric("3.21"));
        assert!(looks_numeric(" -1e-3 "));
        assert!(looks_numeric("12 %"));
        assert!(looks_numeric("∞"));
        assert!(!looks_numeric("yes"));
        assert!(!looks_numeric("σ-process"));
        assert!(!looks_numeric(""));
    }
}
