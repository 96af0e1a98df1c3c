//! A plot's [`PlotMarks`] in egui_plot: bands (shaded, labelled), levels, computed curves and
//! marked points; and the tabs that choose which group of plots is shown.

use egui_plot::{HLine, Line, PlotPoint, PlotPoints, Points, Polygon, Span, Text};

use crate::sim::scenario::marks::PlotMarks;
use crate::sim::scenario::PlotSpec;

/// A scene colour for egui, with its alpha.
fn color(c: crate::sim::draw::Rgba) -> egui::Color32 {
    let b = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    egui::Color32::from_rgba_unmultiplied(b(c[0]), b(c[1]), b(c[2]), b(c[3]))
}

/// Adds `m` to a time plot: bands first (under the signals), then levels, curves and points.
/// Bands without a vertical extent are [`Span`]s labelled at the top; the others are shaded
/// rectangles with their text in the middle.
pub fn marks_items(m: &PlotMarks, pui: &mut egui_plot::PlotUi<'_>, text: &dyn Fn(&str) -> String) {
    for b in &m.bands {
        let fill = color(b.color);
        match b.y {
            None => {
                let span = Span::new(text(&b.label), b.from..=b.to).fill(fill).border_width(0.0);
                pui.span(span.label_align(egui::Align2::CENTER_TOP));
            }
            Some((y0, y1)) => {
                let corners = vec![[b.from, y0], [b.to, y0], [b.to, y1], [b.from, y1]];
                let poly = Polygon::new("", PlotPoints::new(corners)).fill_color(fill).stroke(egui::Stroke::NONE);
                pui.polygon(poly.allow_hover(false));
                let mid = PlotPoint::new(0.5 * (b.from + b.to), 0.5 * (y0 + y1));
                let label = egui::RichText::new(text(&b.label)).small().color(egui::Color32::from_gray(235));
                pui.text(Text::new("", mid, label).allow_hover(false));
            }
        }
    }
    for l in &m.levels {
        let line = HLine::new(text(&l.label), l.y).color(color(l.color)).style(egui_plot::LineStyle::dashed_loose());
        pui.hline(line.width(1.5));
    }
    for c in &m.curves {
        let mut line = Line::new(text(&c.name), PlotPoints::new(c.points.clone())).color(color(c.color));
        if c.dashed {
            line = line.style(egui_plot::LineStyle::dashed_dense());
        }
        pui.line(line);
    }
    for p in &m.points {
        pui.points(Points::new("", vec![p.at]).radius(4.0).color(color(p.color)));
        let label = egui::RichText::new(text(&p.label)).small().color(color(p.color));
        pui.text(Text::new("", PlotPoint::new(p.at[0], p.at[1]), label).anchor(egui::Align2::LEFT_BOTTOM));
    }
}

/// The groups of `plots` in order of appearance (an empty group name counts as one group).
pub fn groups(plots: &[PlotSpec]) -> Vec<&str> {
    let mut out: Vec<&str> = Vec::new();
    for p in plots {
        if !out.contains(&p.group.as_str()) {
            out.push(&p.group);
        }
    }
    out
}

/// With several groups, tabs to pick one (remembered per panel); the plots of the picked group.
pub fn pick_group<'a>(plots: &'a [PlotSpec], ui: &mut egui::Ui) -> Vec<&'a PlotSpec> {
    let names = groups(plots);
    if names.len() <= 1 {
        return plots.iter().collect();
    }
    let id = ui.scope_id().with("nhsim plot group");
    let mut picked: usize = ui.data(|d| d.get_temp(id)).unwrap_or(0).min(names.len() - 1);
    ui.horizontal_wrapped(|ui| {
        for (i, name) in names.iter().enumerate() {
            if ui.selectable_label(picked == i, *name).clicked() {
                picked = i;
            }
        }
    });
    ui.data_mut(|d| d.insert_temp(id, picked));
    plots.iter().filter(|p| p.group == names[picked]).collect()
}
