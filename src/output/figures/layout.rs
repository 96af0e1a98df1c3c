//! A figure's look: the publication style (white, black text), the layout (title, then panels
//! two per row as egui_plot plots or map images) and its painting on the one offscreen
//! [`Canvas`].

use egui_plot::{Corner, Legend, Line, Plot, PlotPoints};

use super::data::{FigureData, PanelData};
use super::maps::MapImage;
use crate::output::canvas::{Canvas, PASS_DT};
use crate::output::OutputError;
use crate::render::Gpu;

/// egui passes per figure: all but the last settle fonts, plot bounds and layout; the last is
/// painted.
const PASSES: usize = 4;

/// Title band and caption heights (points) the figure layout uses, for sizing map images.
pub(super) const TITLE_BAND: f32 = 2.0 * 12.0 + 19.0 * 1.4 + 6.0;

/// Line colours, in order: distinct on white and in grey print (the matplotlib "tab10" set).
pub const PALETTE: [egui::Color32; 8] = [
    egui::Color32::from_rgb(31, 119, 180),
    egui::Color32::from_rgb(214, 39, 40),
    egui::Color32::from_rgb(44, 160, 44),
    egui::Color32::from_rgb(255, 127, 14),
    egui::Color32::from_rgb(148, 103, 189),
    egui::Color32::from_rgb(140, 86, 75),
    egui::Color32::from_rgb(227, 119, 194),
    egui::Color32::from_rgb(23, 190, 207),
];

/// Lays out, paints and reads back `fig` (with its map panels' `images`) on `canvas`: tightly
/// packed RGBA rows, top first.
pub(super) fn paint_figure(
    canvas: &mut Canvas,
    gpu: &Gpu,
    fig: &FigureData,
    images: &[Option<MapImage>],
) -> Result<Vec<u8>, OutputError> {
    begin(canvas);
    // Map images as egui textures (sRGB bytes, painted as they are, like every egui colour).
    let textures: Vec<Option<egui::TextureHandle>> = images
        .iter()
        .enumerate()
        .map(|(k, im)| {
            im.as_ref().map(|im| {
                let size = [im.size[0] as usize, im.size[1] as usize];
                let image = egui::ColorImage::from_rgba_unmultiplied(size, &im.rgba);
                canvas.ctx().load_texture(format!("map {k}"), image, egui::TextureOptions::LINEAR)
            })
        })
        .collect();
    finish(canvas, gpu, &mut |ui| figure_ui(fig, &textures, ui))
}

/// Starts a figure on `canvas`: a fresh context in the publication style.
pub(crate) fn begin(canvas: &mut Canvas) {
    canvas.restart();
    publication_style(canvas.ctx());
}

/// Lays out `figure` (settling passes, then the painted one) on white and reads it back:
/// tightly packed RGBA rows, top first.
pub(crate) fn finish(
    canvas: &mut Canvas,
    gpu: &Gpu,
    figure: &mut dyn FnMut(&mut egui::Ui),
) -> Result<Vec<u8>, OutputError> {
    let mut pass = |canvas: &mut Canvas, k: usize| canvas.pass(k as f64 * PASS_DT, |ctx| ctx.root_ui(|ui| figure(ui)));
    for k in 0..PASSES - 1 {
        let full = pass(canvas, k);
        canvas.skip(gpu, full);
    }
    let full = pass(canvas, PASSES - 1);
    let mut encoder =
        gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("nhsim figure") });
    canvas.clear(&mut encoder, egui::Color32::WHITE);
    canvas.paint(gpu, &mut encoder, full);
    gpu.queue.submit(Some(encoder.finish()));
    Ok(canvas.read_rgba(gpu)?)
}

/// Pixels per point for a figure of `size`: 1.5 at 1600 × 1000, in proportion otherwise, so a
/// figure looks the same at any size.
pub(crate) fn figure_pixels_per_point(size: [u32; 2]) -> f32 {
    let s = (size[0] as f32 / super::DEFAULT_WIDTH as f32).min(size[1] as f32 / super::DEFAULT_HEIGHT as f32);
    (1.5 * s).clamp(0.5, 6.0)
}

/// White background, black text, readable sizes.
fn publication_style(ctx: &egui::Context) {
    ctx.set_theme(egui::Theme::Light);
    ctx.all_styles_mut(|style| {
        let v = &mut style.visuals;
        *v = egui::Visuals::light();
        v.panel_fill = egui::Color32::WHITE;
        v.window_fill = egui::Color32::WHITE;
        v.extreme_bg_color = egui::Color32::WHITE;
        v.override_text_color = Some(egui::Color32::from_gray(10));
        use egui::{FontFamily, FontId, TextStyle};
        style.text_styles = [
            (TextStyle::Heading, FontId::new(19.0, FontFamily::Proportional)),
            (TextStyle::Body, FontId::new(13.5, FontFamily::Proportional)),
            (TextStyle::Button, FontId::new(13.5, FontFamily::Proportional)),
            (TextStyle::Small, FontId::new(12.0, FontFamily::Proportional)),
            (TextStyle::Monospace, FontId::new(12.5, FontFamily::Monospace)),
        ]
        .into();
        style.animation_time = 0.0;
    });
}

/// The figure's layout: the title, then the panels two per row (an odd last one spans the row).
/// Map panels show their texture, fitted to the cell with its aspect kept.
fn figure_ui(fig: &FigureData, textures: &[Option<egui::TextureHandle>], ui: &mut egui::Ui) {
    let frame = egui::Frame::NONE.fill(egui::Color32::WHITE).inner_margin(egui::Margin::symmetric(18, 12));
    egui::CentralPanel::default().frame(frame).show(ui, |ui| {
        let ctx = ui.ctx().clone();
        let heading = egui::TextStyle::Heading.resolve(ui.style());
        let body = egui::TextStyle::Body.resolve(ui.style());
        ui.vertical_centered(|ui| {
            ui.label(egui::RichText::new(crate::ui::displayable(&ctx, &fig.title, &heading)).heading().strong());
        });
        ui.add_space(6.0);
        let n = fig.panels.len();
        let cols = if n == 1 { 1 } else { 2 };
        let rows = n.div_ceil(cols);
        let gap = egui::vec2(22.0, 10.0);
        let area = ui.available_rect_before_wrap();
        let cell_w = (area.width() - gap.x * (cols - 1) as f32) / cols as f32;
        let cell_h = (area.height() - gap.y * (rows - 1) as f32) / rows as f32;
        let caption_h = ui.text_style_height(&egui::TextStyle::Body) + 8.0;
        for (k, panel) in fig.panels.iter().enumerate() {
            let (row, col) = (k / cols, k % cols);
            let spans = k + 1 == n && n % cols != 0;
            let w = if spans { area.width() } else { cell_w };
            let min = area.min + egui::vec2(col as f32 * (cell_w + gap.x), row as f32 * (cell_h + gap.y));
            let cell = egui::Rect::from_min_size(min, egui::vec2(w, cell_h));
            if let Some(Some(tex)) = textures.get(k) {
                ui.scope_builder(egui::UiBuilder::new().max_rect(cell), |ui| {
                    let avail = egui::vec2(w, (cell_h - caption_h).max(40.0));
                    let img = tex.size_vec2();
                    let scale = (avail.x / img.x.max(1.0)).min(avail.y / img.y.max(1.0));
                    let shown = img * scale;
                    let (rect, _) = ui.allocate_exact_size(avail, egui::Sense::hover());
                    let rect = egui::Rect::from_center_size(rect.center(), shown);
                    let uv = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0));
                    ui.painter().image(tex.id(), rect, uv, egui::Color32::WHITE);
                    ui.painter().rect_stroke(
                        rect,
                        0.0,
                        egui::Stroke::new(1.0, egui::Color32::from_gray(150)),
                        egui::StrokeKind::Outside,
                    );
                    ui.vertical_centered(|ui| {
                        ui.label(crate::ui::displayable(&ctx, &panel.caption, &body));
                    });
                });
                continue;
            }
            ui.scope_builder(egui::UiBuilder::new().max_rect(cell), |ui| {
                let plot = Plot::new(("figure panel", &fig.file, k))
                    .width(w)
                    .height((cell_h - caption_h).max(40.0))
                    .legend(
                        Legend::default()
                            .position(legend_corner(panel))
                            .text_style(egui::TextStyle::Body)
                            .background_alpha(0.85)
                            .follow_insertion_order(true),
                    )
                    .allow_drag(false)
                    .allow_zoom(false)
                    .allow_scroll(false)
                    .allow_boxed_zoom(false)
                    .allow_double_click_reset(false)
                    .show_x(false)
                    .show_y(false)
                    .show_background(false)
                    .grid_color(egui::Color32::from_gray(150))
                    .x_grid_spacer(egui_plot::uniform_grid_spacer(crate::ui::plots::nice_steps))
                    .y_grid_spacer(egui_plot::uniform_grid_spacer(crate::ui::plots::nice_steps))
                    .x_axis_formatter(|mark, _| tick_label(mark.value, mark.step_size))
                    .y_axis_formatter(|mark, _| tick_label(mark.value, mark.step_size));
                match &panel.diagram {
                    Some(d) => {
                        let plot = plot
                            .x_axis_label(crate::ui::displayable(&ctx, &d.x_label, &body))
                            .y_axis_label(crate::ui::displayable(&ctx, &d.y_label, &body))
                            .include_x(d.x_range.0)
                            .include_x(d.x_range.1)
                            .include_y(d.y_range.0)
                            .include_y(d.y_range.1);
                        plot.show(ui, |pui| {
                            crate::ui::plots::diagram_items(d, pui, |s| crate::ui::displayable(&ctx, s, &body))
                        });
                    }
                    None => {
                        let plot = plot
                            .x_axis_label("t (s)")
                            .y_axis_label(crate::ui::displayable(&ctx, &panel.y_label, &body))
                            .include_x(0.0)
                            .include_x(panel.t_end);
                        plot.show(ui, |pui| {
                            for (i, line) in panel.lines.iter().enumerate() {
                                let legend = crate::ui::displayable(&ctx, &line.legend, &body);
                                let points = PlotPoints::new(line.points.clone());
                                pui.line(Line::new(legend, points).color(PALETTE[i % PALETTE.len()]).width(2.0));
                            }
                        });
                    }
                }
                ui.vertical_centered(|ui| {
                    ui.label(crate::ui::displayable(&ctx, &panel.caption, &body));
                });
            });
        }
    });
}

/// A tick label with as many decimals as its grid step needs (`0.5` → one decimal), more when
/// the value needs them (`2.5` on a coarse step of 2.5); `−0` is `0`.
fn tick_label(value: f64, step: f64) -> String {
    let base = if step.is_finite() && step > 0.0 { (-(step.log10() + 1e-9).floor()).clamp(0.0, 9.0) } else { 0.0 };
    let tol = if step.is_finite() && step > 0.0 { step * 1e-3 } else { 1e-9 };
    let mut decimals = base as usize;
    while decimals < 9 && format!("{value:.decimals$}").parse::<f64>().is_ok_and(|v| (v - value).abs() > tol) {
        decimals += 1;
    }
    let text = format!("{value:.decimals$}");
    if text.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') {
        text.trim_start_matches('-').to_string()
    } else {
        text
    }
}

/// The corner of a panel whose legend box (about `legend_frac` of the width, a line's height
/// per entry) covers the fewest data points; top right on ties.
fn legend_corner(panel: &PanelData) -> Corner {
    let pts = panel.lines.iter().flat_map(|l| l.points.iter());
    let (mut y_lo, mut y_hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for p in pts.clone() {
        y_lo = y_lo.min(p[1]);
        y_hi = y_hi.max(p[1]);
    }
    let x_span = panel.t_end.max(1e-12);
    let y_span = (y_hi - y_lo).max(1e-12);
    let longest = panel.lines.iter().map(|l| l.legend.chars().count()).max().unwrap_or(1) as f64;
    let w = (0.08 + 0.012 * longest).min(0.6);
    let h = (0.12 * panel.lines.len() as f64).min(0.8);
    let corners = [Corner::RightTop, Corner::LeftTop, Corner::RightBottom, Corner::LeftBottom];
    let count = |c: Corner| {
        let (right, top) = match c {
            Corner::RightTop => (true, true),
            Corner::LeftTop => (false, true),
            Corner::RightBottom => (true, false),
            Corner::LeftBottom => (false, false),
        };
        pts.clone()
            .filter(|p| {
                let fx = p[0] / x_span;
                let fy = (p[1] - y_lo) / y_span;
                (if right { fx >= 1.0 - w } else { fx <= w }) && (if top { fy >= 1.0 - h } else { fy <= h })
            })
            .count()
    };
    let mut best = (Corner::RightTop, usize::MAX);
    for c in corners {
        let n = count(c);
        if n < best.1 {
            best = (c, n);
        }
    }
    best.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_have_the_step_s_decimals() {
        assert_eq!(tick_label(1.5, 0.5), "1.5");
        assert_eq!(tick_label(2.0, 0.5), "2.0");
        assert_eq!(tick_label(20.0, 10.0), "20");
        assert_eq!(tick_label(0.25, 0.05), "0.25");
        assert_eq!(tick_label(-0.0, 1.0), "0");
        assert_eq!(tick_label(-1e-17, 0.2), "0.0");
        assert_eq!(tick_label(2.5, 2.5), "2.5");
        assert_eq!(tick_label(2.0, 1.0), "2");
    }
}
