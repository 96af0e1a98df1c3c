//! The plots panel: one egui_plot line plot per [`PlotSpec`], with the time cursor.

use egui_plot::{Legend, Line, MarkerShape, Plot, PlotPoints, Points, VLine};

use crate::sim::draw::{Diagram, Marker};
use crate::sim::run::Run;
use crate::sim::scenario::PlotSpec;

/// Most points drawn per line; longer signals are thinned evenly (the plot is a few hundred
/// pixels wide, so nothing visible is lost).
const MAX_POINTS: usize = 1500;

/// Smallest and largest height of one plot, in points: plots shrink to fit the panel down to the
/// smallest (a `record --ui` frame cannot scroll; the seven plots of a chapter-6 scene fit a
/// 1600×1000 frame at about 90 points each); below it the app's panel scrolls.
const PLOT_HEIGHT: (f32, f32) = (80.0, 260.0);

/// Draws every plot of `plots` from `run`, with a vertical line (time plots) or a marker (x–y
/// plots) at `t_cursor`. Signals missing from the run are listed under the plot, not drawn.
pub fn plots_ui(run: &Run, plots: &[PlotSpec], t_cursor: f64, ui: &mut egui::Ui) {
    if plots.is_empty() {
        ui.weak("no plots");
        return;
    }
    if run.is_empty() {
        ui.weak("no run yet");
        return;
    }
    let shown = super::plot_marks::pick_group(plots, ui);
    let plots: Vec<&PlotSpec> = shown;
    // A title row is a wrapped row of labels: as tall as an interactive row.
    let body = ui.text_style_height(&egui::TextStyle::Body).max(ui.spacing().interact_size.y);
    let per_title = body + ui.spacing().item_spacing.y * 2.0 + 1.0;
    // Title lines (a legend that wraps takes more than one), so that the plots still fit.
    let n: f32 = plots.iter().map(|p| header_lines(ui, p, t_cursor) as f32).sum();
    // A diagram is a plane, not a trace: it gets two shares of the height (less its caption
    // line), so that the panel still fits without scrolling (a `record --ui` frame cannot scroll).
    let shares = |s: &&PlotSpec| if s.diagrams.is_empty() { 1.0 } else { 2.0 };
    let total: f32 = plots.iter().map(shares).sum();
    let unit = ((ui.available_height() - n * per_title) / total).clamp(PLOT_HEIGHT.0, PLOT_HEIGHT.1);
    for (i, spec) in plots.iter().enumerate() {
        let is_diagram = spec.diagram_at(t_cursor).is_some();
        if is_diagram {
            ui.label(egui::RichText::new(super::body_text(ui, &spec.title)).strong());
        } else {
            // The legend sits on the title's line, so that it never covers a curve.
            title_with_legend(ui, spec);
        }
        let mut missing: Vec<&str> = Vec::new();
        let height = if spec.diagrams.is_empty() { unit } else { 2.0 * unit - per_title };
        let mut plot = Plot::new(("plot", i, &spec.title))
            .height(height)
            .y_axis_label(super::body_text(ui, &spec.y_label))
            .allow_scroll(false);
        if is_diagram {
            plot = plot.legend(
                Legend::default().text_style(egui::TextStyle::Small).background_alpha(0.6).follow_insertion_order(true),
            );
        }
        if let Some(d) = spec.diagram_at(t_cursor) {
            diagram_ui(d, plot, ui);
        } else if spec.xy.is_empty() {
            let t_end = run.t.last().copied().unwrap_or(0.0);
            // Labelled steps of 1, 2 or 5 × 10^k, as the figures have (egui's default spacer left
            // only the 0 label on a 900 s axis).
            let plot = plot.x_grid_spacer(egui_plot::uniform_grid_spacer(nice_steps));
            plot.x_axis_label("t [s]").include_x(0.0).include_x(t_end).show(ui, |pui| {
                let text = |s: &str| s.to_string();
                super::plot_marks::marks_items(&spec.marks, pui, &text);
                for (k, name) in spec.signals.iter().enumerate() {
                    match run.signal(name) {
                        Some(s) => pui.line(colored(Line::new(name.clone(), thinned(&run.t, &s.values)), spec, k)),
                        None => missing.push(name),
                    }
                }
                pui.vline(VLine::new("", t_cursor).color(egui::Color32::from_gray(150)).width(1.0));
            });
        } else {
            plot.data_aspect(1.0).show(ui, |pui| {
                for (k, (xn, yn)) in spec.xy.iter().enumerate() {
                    match (run.signal(xn), run.signal(yn)) {
                        (Some(x), Some(y)) => {
                            let name = format!("{yn}({xn})");
                            pui.line(colored(Line::new(name.clone(), thinned(&x.values, &y.values)), spec, k));
                            if let (Some(px), Some(py)) = (run.value_at(xn, t_cursor), run.value_at(yn, t_cursor)) {
                                pui.points(Points::new(name, vec![[px, py]]).radius(4.0));
                            }
                        }
                        (x, y) => {
                            if x.is_none() {
                                missing.push(xn);
                            }
                            if y.is_none() {
                                missing.push(yn);
                            }
                        }
                    }
                }
            });
        }
        if !missing.is_empty() {
            ui.colored_label(ui.visuals().warn_fg_color, format!("not in the run: {}", missing.join(", ")));
        }
    }
}

/// Draws a scenario-computed diagram (e.g. Fig. 6.4's plane): its caption, then its curves
/// (shaded where asked) and its marked points in its own view.
fn diagram_ui(d: &Diagram, plot: Plot<'_>, ui: &mut egui::Ui) {
    ui.weak(super::body_text(ui, &d.caption));
    let plot = plot
        .x_axis_label(super::body_text(ui, &d.x_label))
        .y_axis_label(super::body_text(ui, &d.y_label))
        .include_x(d.x_range.0)
        .include_x(d.x_range.1)
        .include_y(d.y_range.0)
        .include_y(d.y_range.1);
    plot.show(ui, |pui| diagram_items(d, pui, |s| s.to_string()));
}

/// Adds `d`'s curves (shaded where asked) and marked points to a plot, legends through `text`
/// (the figures swap characters their font lacks). Shared by the app and `nhsim figures`.
pub(crate) fn diagram_items(d: &Diagram, pui: &mut egui_plot::PlotUi<'_>, text: impl Fn(&str) -> String) {
    for r in &d.regions {
        let fill = color32(r.color).gamma_multiply(0.3);
        pui.polygon(
            egui_plot::Polygon::new(text(&r.name), PlotPoints::new(r.points.clone()))
                .fill_color(fill)
                .stroke(egui::Stroke::new(0.0, fill)),
        );
    }
    for l in &d.lines {
        let mut line = Line::new(text(&l.name), PlotPoints::new(l.points.clone())).color(color32(l.color));
        if l.dashed {
            line = line.style(egui_plot::LineStyle::dashed_dense());
        }
        if let Some(y) = l.fill_to {
            line = line.fill(y as f32).fill_alpha(0.25);
        }
        pui.line(line);
    }
    for p in &d.points {
        let shape = match p.marker {
            Marker::Star => MarkerShape::Asterisk,
            Marker::Cross => MarkerShape::Cross,
            Marker::Plus => MarkerShape::Plus,
            Marker::Circle => MarkerShape::Circle,
        };
        pui.points(
            Points::new(text(&p.name), vec![p.at]).shape(shape).radius(7.0).filled(false).color(color32(p.color)),
        );
    }
}

/// Pairs `xs[i], ys[i]`, keeping at most `MAX_POINTS` evenly spaced ones (always the last),
/// and skipping non-finite values.
pub fn thinned(xs: &[f64], ys: &[f64]) -> PlotPoints<'static> {
    let n = xs.len().min(ys.len());
    let stride = n.div_ceil(MAX_POINTS).max(1);
    let mut pts: Vec<[f64; 2]> =
        (0..n).step_by(stride).map(|i| [xs[i], ys[i]]).filter(|p| p[0].is_finite() && p[1].is_finite()).collect();
    if n > 0 && (n - 1) % stride != 0 && xs[n - 1].is_finite() && ys[n - 1].is_finite() {
        pts.push([xs[n - 1], ys[n - 1]]);
    }
    PlotPoints::new(pts)
}

/// Colours of lines whose scenario names none (distinct on the dark panel and on white).
const FALLBACK: [crate::sim::draw::Rgba; 6] = [
    [0.90, 0.33, 0.30, 1.0],
    [0.30, 0.55, 0.95, 1.0],
    [0.65, 0.80, 0.25, 1.0],
    [0.80, 0.40, 0.85, 1.0],
    [0.95, 0.65, 0.20, 1.0],
    [0.25, 0.80, 0.80, 1.0],
];

/// The colour of line `k` of `spec`: the scenario's, or the fallback palette's.
fn line_color(spec: &PlotSpec, k: usize) -> egui::Color32 {
    color32(spec.colors.get(k).copied().unwrap_or(FALLBACK[k % FALLBACK.len()]))
}

/// Gives line `k` of `spec` its colour.
fn colored<'a>(line: Line<'a>, spec: &PlotSpec, k: usize) -> Line<'a> {
    line.color(line_color(spec, k))
}

/// Legend names for `names`: the part that differs (a common `prefix.` or `.suffix` dropped,
/// `_` as spaces).
pub(crate) fn legend_names(names: &[String]) -> Vec<String> {
    let split = |n: &str| n.split_once('.').map(|(a, b)| (a.to_string(), b.to_string()));
    let parts: Vec<Option<(String, String)>> = names.iter().map(|n| split(n)).collect();
    let same = |f: &dyn Fn(&(String, String)) -> &String| {
        names.len() > 1
            && parts.iter().all(|p| p.is_some())
            && parts.iter().flatten().all(|p| f(p) == f(parts[0].as_ref().unwrap_or(&(String::new(), String::new()))))
    };
    let out: Vec<String> = if same(&|p| &p.0) {
        parts.iter().flatten().map(|p| p.1.clone()).collect()
    } else if same(&|p| &p.1) {
        parts.iter().flatten().map(|p| p.0.clone()).collect()
    } else {
        names.to_vec()
    };
    out.into_iter().map(|n| n.replace('_', " ")).collect()
}

/// How many lines the title and legend of `spec` take in `ui`'s width.
fn header_lines(ui: &egui::Ui, spec: &PlotSpec, t_cursor: f64) -> usize {
    if spec.diagram_at(t_cursor).is_some() {
        return 1;
    }
    let width = ui.available_width().max(1.0);
    let body = egui::TextStyle::Body.resolve(ui.style());
    let small = egui::TextStyle::Small.resolve(ui.style());
    let measure = |text: &str, font: &egui::FontId| {
        ui.ctx().fonts_mut(|f| f.layout_no_wrap(text.to_string(), font.clone(), egui::Color32::WHITE).size().x)
    };
    let mut lines = 1;
    let mut x = measure(&spec.title, &body) + 8.0;
    for (name, _) in legend_entries(spec) {
        let w = measure(&format!("━ {name}"), &small) + 8.0;
        if x + w > width {
            lines += 1;
            x = 0.0;
        }
        x += w;
    }
    lines
}

/// The legend entries of a time or x–y plot: its signals (or pairs), computed curves and levels.
fn legend_entries(spec: &PlotSpec) -> Vec<(String, egui::Color32)> {
    let mut entries: Vec<(String, egui::Color32)> = Vec::new();
    let names: Vec<String> = if spec.xy.is_empty() {
        spec.signals.clone()
    } else {
        spec.xy.iter().map(|(x, y)| format!("{y}({x})")).collect()
    };
    for (k, n) in legend_names(&names).into_iter().enumerate() {
        entries.push((n, line_color(spec, k)));
    }
    let curve_names: Vec<String> = spec.marks.curves.iter().map(|c| c.name.clone()).collect();
    for (c, n) in spec.marks.curves.iter().zip(legend_names(&curve_names)) {
        entries.push((n, color32(c.color)));
    }
    for l in &spec.marks.levels {
        if !entries.iter().any(|(n, _)| *n == l.label) {
            entries.push((l.label.clone(), color32(l.color)));
        }
    }
    entries
}

/// The plot's title, then its legend entries in their colours, wrapping as needed.
fn title_with_legend(ui: &mut egui::Ui, spec: &PlotSpec) {
    let entries = legend_entries(spec);
    ui.horizontal_wrapped(|ui| {
        ui.spacing_mut().item_spacing.x = 8.0;
        ui.label(egui::RichText::new(super::body_text(ui, &spec.title)).strong());
        for (name, color) in entries {
            let text = super::body_text(ui, &format!("━ {name}"));
            ui.label(egui::RichText::new(text).small().color(color));
        }
    });
}

/// A scene colour (sRGB components in [0, 1], as the renderer takes them) for egui.
fn color32(c: crate::sim::draw::Rgba) -> egui::Color32 {
    egui::Color32::from_rgb(
        (c[0].clamp(0.0, 1.0) * 255.0).round() as u8,
        (c[1].clamp(0.0, 1.0) * 255.0).round() as u8,
        (c[2].clamp(0.0, 1.0) * 255.0).round() as u8,
    )
}

/// Grid steps for an axis showing `input.bounds`: a labelled step of 1, 2 or 5 × 10^k giving
/// about six labels, a fine step a fifth of it, and a coarse one five times it.
pub(crate) fn nice_steps(input: egui_plot::GridInput) -> [f64; 3] {
    let span = (input.bounds.1 - input.bounds.0).abs();
    // Round after taking the larger, so that the labelled step is always 1, 2 or 5 × 10^k (egui's
    // minimum spacing alone gave steps like 0.316).
    let step = crate::sim::math::ticks::nice_step((span / 6.0).max(input.base_step_size * 5.0));
    [step / 5.0, step, step * 5.0]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The plots of a chapter-6 scene (six traces and the decision plane) fit, without scrolling,
    /// the plots panel of a 1600×1000 `record --ui` frame (about 940 points of height).
    #[test]
    fn chapter_6_plots_fit_a_recorded_frame() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/ch6_auv_multi_obstacle.toml");
        let scene = crate::scene::load_file(&path, &[]).expect("scene loads");
        let (run, plots) = (scene.scenario.run(), scene.scenario.plots());
        assert!(plots.len() >= 6 && plots.iter().any(|p| !p.diagrams.is_empty()), "{} plots", plots.len());
        let ctx = egui::Context::default();
        let (mut available, mut used) = (0.0, f32::INFINITY);
        for i in 0..3 {
            let raw = egui::RawInput {
                screen_rect: Some(egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(360.0, 940.0))),
                time: Some(i as f64 / 60.0),
                ..Default::default()
            };
            let mut full = ctx.run_pass(raw, |ctx| {
                ctx.root_ui(|root| {
                    egui::CentralPanel::no_frame().show(root, |ui| {
                        available = ui.available_height();
                        let top = ui.cursor().top();
                        plots_ui(run, &plots, 10.0, ui);
                        used = ui.cursor().top() - top;
                    });
                });
            });
            full.textures_delta.clear();
        }
        assert!(used <= available, "the plots take {used} of {available} points");
    }

    #[test]
    fn thinning_keeps_the_ends_and_drops_nan() {
        let xs: Vec<f64> = (0..10_000).map(|i| i as f64).collect();
        let mut ys = xs.clone();
        ys[1] = f64::NAN;
        let p = thinned(&xs, &ys);
        let pts = p.points();
        assert!(pts.len() <= MAX_POINTS + 1);
        assert_eq!(pts.first().map(|p| p.x), Some(0.0));
        assert_eq!(pts.last().map(|p| p.x), Some(9999.0));
    }
}
