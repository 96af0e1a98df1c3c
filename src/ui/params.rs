//! The parameter panel: one widget per field of a [`Tunable`] parameter struct.

use crate::sim::params::{ParamMeta, ParamVisitor, Tunable};

/// Ratio `max / min` from which a real slider uses a logarithmic scale.
const LOG_RATIO: f64 = 100.0;

/// Indentation per group level, in points.
const INDENT: f32 = 14.0;

/// Width of the widget column, in points.
const SLIDER_WIDTH: f32 = 130.0;

/// Draws one labelled widget per field of `p` (sliders for reals, drag values for integers, combo
/// boxes for choices, check boxes for flags, collapsible headers for groups); true when any value
/// changed.
pub fn params_ui(p: &mut dyn Tunable, ui: &mut egui::Ui) -> bool {
    let mut changed = false;
    let id = ui.scope_id().with("params_grid");
    egui::Grid::new(id).num_columns(2).spacing([8.0, 4.0]).show(ui, |ui| {
        // Narrower sliders in a narrow panel, so that the value beside them is never cut off.
        ui.spacing_mut().slider_width = (ui.available_width() * 0.4).clamp(70.0, SLIDER_WIDTH);
        let mut v = PanelVisitor { ui, changed: false, path: Vec::new(), closed_depth: None, base: id };
        p.visit(&mut v);
        changed = v.changed;
    });
    changed
}

/// The slider range and scale for a real parameter: `(lo, hi, logarithmic)`, or `None` when the
/// range is not finite (then a drag value is used).
pub fn slider_range(meta: &ParamMeta<'_>) -> Option<(f64, f64, bool)> {
    if !(meta.min.is_finite() && meta.max.is_finite()) || meta.max <= meta.min {
        return None;
    }
    // (0, max] with a wide range: a log slider from max·1e-6, so small valid values stay reachable.
    if meta.min_exclusive && meta.min == 0.0 && meta.max >= 10.0 {
        return Some((meta.max * 1e-6, meta.max, true));
    }
    let log = meta.min > 0.0 && meta.max / meta.min >= LOG_RATIO;
    let lo = if meta.min_exclusive && !log {
        // The minimum itself is not allowed: start the slider just above it.
        meta.min + (meta.max - meta.min) * 1e-6
    } else {
        meta.min
    };
    Some((lo, meta.max, log))
}

/// A [`ParamVisitor`] that lays the fields out in a two-column grid.
struct PanelVisitor<'u> {
    ui: &'u mut egui::Ui,
    changed: bool,
    /// Names of the groups entered so far.
    path: Vec<String>,
    /// Depth (length of `path`) of the outermost collapsed group, while inside one.
    closed_depth: Option<usize>,
    base: egui::Id,
}

impl PanelVisitor<'_> {
    /// True while the fields visited are inside a collapsed group.
    fn hidden(&self) -> bool {
        self.closed_depth.is_some()
    }

    /// The first grid column: the field name, indented by group depth, with its help on hover.
    fn label(&mut self, meta: &ParamMeta<'_>) {
        let indent = INDENT * self.path.len() as f32;
        let r = self
            .ui
            .horizontal(|ui| {
                ui.add_space(indent);
                ui.label(meta.display_name())
            })
            .inner;
        if !meta.help.is_empty() {
            r.on_hover_text(meta.help);
        }
    }

    /// A stable id for the widget of field `name`.
    fn field_id(&self, name: &str) -> egui::Id {
        self.base.with((&self.path, name))
    }

    /// Records a widget's response: hover help, change flag, end of grid row.
    fn finish(&mut self, r: egui::Response, help: &str) {
        if r.changed() {
            self.changed = true;
        }
        if !help.is_empty() {
            r.on_hover_text(help.to_string());
        }
        self.ui.end_row();
    }
}

fn suffix(unit: &str) -> String {
    if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    }
}

impl ParamVisitor for PanelVisitor<'_> {
    fn real(&mut self, meta: ParamMeta<'_>, value: &mut f64) {
        if self.hidden() {
            return;
        }
        self.label(&meta);
        let r = match slider_range(&meta) {
            Some((lo, hi, log)) => {
                let s = egui::Slider::new(value, lo..=hi)
                    .logarithmic(log)
                    .suffix(suffix(meta.unit))
                    .max_decimals(4)
                    .clamping(egui::SliderClamping::Edits);
                self.ui.push_id(self.field_id(meta.name), |ui| ui.add(s)).inner
            }
            None => {
                let lo = if meta.min.is_finite() { meta.min } else { f64::NEG_INFINITY };
                let hi = if meta.max.is_finite() { meta.max } else { f64::INFINITY };
                let speed = (value.abs() * 0.01).max(1e-3);
                let d = egui::DragValue::new(value).range(lo..=hi).speed(speed).suffix(suffix(meta.unit));
                self.ui.push_id(self.field_id(meta.name), |ui| ui.add(d)).inner
            }
        };
        self.finish(r, meta.help);
    }

    fn integer(&mut self, meta: ParamMeta<'_>, value: &mut usize) {
        if self.hidden() {
            return;
        }
        self.label(&meta);
        let lo = if meta.min.is_finite() && meta.min > 0.0 { meta.min as usize } else { 0 };
        let hi = if meta.max.is_finite() && meta.max >= lo as f64 { meta.max as usize } else { usize::MAX };
        let d = egui::DragValue::new(value).range(lo..=hi).speed(0.1).suffix(suffix(meta.unit));
        let r = self.ui.push_id(self.field_id(meta.name), |ui| ui.add(d)).inner;
        self.finish(r, meta.help);
    }

    fn choice(&mut self, meta: ParamMeta<'_>, options: &[&str], value: &mut String) {
        if self.hidden() {
            return;
        }
        self.label(&meta);
        let mut changed = false;
        let r = egui::ComboBox::from_id_salt(self.field_id(meta.name))
            .selected_text(value.clone())
            .width(SLIDER_WIDTH)
            .show_ui(self.ui, |ui| {
                for o in options {
                    if ui.selectable_label(value == o, *o).clicked() && value != o {
                        *value = o.to_string();
                        changed = true;
                    }
                }
            })
            .response;
        if changed {
            self.changed = true;
        }
        self.finish(r, meta.help);
    }

    fn flag(&mut self, meta: ParamMeta<'_>, value: &mut bool) {
        if self.hidden() {
            return;
        }
        self.label(&meta);
        let r = self.ui.push_id(self.field_id(meta.name), |ui| ui.checkbox(value, "")).inner;
        self.finish(r, meta.help);
    }

    fn begin_group(&mut self, name: &str) {
        if !self.hidden() {
            use egui::collapsing_header::{paint_default_icon, CollapsingState};
            let id = self.base.with(("group", &self.path, name));
            let mut state = CollapsingState::load_with_default_open(self.ui.ctx(), id, true);
            let indent = INDENT * self.path.len() as f32;
            self.ui.horizontal(|ui| {
                ui.add_space(indent);
                state.show_toggle_button(ui, paint_default_icon);
                let text = egui::RichText::new(name).strong();
                if ui.add(egui::Label::new(text).sense(egui::Sense::click())).clicked() {
                    state.toggle(ui);
                }
            });
            let open = state.is_open();
            state.store(self.ui.ctx());
            self.ui.end_row();
            if !open {
                self.closed_depth = Some(self.path.len());
            }
        }
        self.path.push(name.to_string());
    }

    fn end_group(&mut self) {
        self.path.pop();
        if self.closed_depth == Some(self.path.len()) {
            self.closed_depth = None;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slider_range_picks_log_scale_and_skips_exclusive_minimum() {
        let m = ParamMeta::positive("eps", "s", 0.0, 2.0, "");
        let (lo, hi, log) = slider_range(&m).unwrap();
        assert!(lo > 0.0 && hi == 2.0 && !log);
        let m = ParamMeta::new("k", "", 0.01, 10.0, "");
        assert_eq!(slider_range(&m), Some((0.01, 10.0, true)));
        let m = ParamMeta::new("x", "", 0.0, f64::INFINITY, "");
        assert_eq!(slider_range(&m), None);
    }

    #[test]
    fn slider_range_never_excludes_a_valid_small_value() {
        // Regression: (0, 1e4] once gave a linear slider from 10, which clamped horizon = 5 s to 10 s
        // as soon as the panel was drawn, silently changing the scene.
        let m = ParamMeta::positive("horizon", "s", 0.0, 1.0e4, "");
        let (lo, hi, log) = slider_range(&m).unwrap();
        assert!(log && lo <= 1e-2 && hi == 1.0e4, "{lo} {hi} {log}");
        for (min, max) in [(0.0, 0.1), (0.0, 1.5), (0.0, 3600.0), (0.0, 100.0)] {
            let m = ParamMeta::positive("v", "", min, max, "");
            let (lo, _, _) = slider_range(&m).unwrap();
            assert!(lo <= max * 1e-3, "({min}, {max}] starts at {lo}");
        }
    }
}
