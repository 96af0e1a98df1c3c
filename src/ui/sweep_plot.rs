//! Drawing a sweep's figure ([`crate::sweep::map`]): a heatmap of a metric over two varied
//! values with its colour bar, or a histogram. The app's sweep panel and `nhsim sweep --plot`
//! (painted on the figures' canvas) use the same functions.

use egui_plot::{Bar, BarChart, Plot, PlotPoint};

use crate::sweep::map::{Axis, Heatmap, Histogram};

/// Viridis at nine stops (perceptually uniform, legible in grey print).
const VIRIDIS: [[u8; 3]; 9] = [
    [68, 1, 84],
    [71, 44, 122],
    [59, 81, 139],
    [44, 113, 142],
    [33, 144, 141],
    [39, 173, 129],
    [92, 200, 99],
    [170, 220, 50],
    [253, 231, 37],
];

/// Cells without a value (every run of the cell failed, or not made yet).
pub const NO_VALUE: egui::Color32 = egui::Color32::from_rgb(200, 200, 200);

/// The colour of `t` ∈ [0, 1] on viridis.
pub fn viridis(t: f64) -> egui::Color32 {
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 };
    let x = t * (VIRIDIS.len() - 1) as f64;
    let k = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let f = x - k as f64;
    let mix = |a: u8, b: u8| (a as f64 + (b as f64 - a as f64) * f).round() as u8;
    let (a, b) = (VIRIDIS[k], VIRIDIS[k + 1]);
    egui::Color32::from_rgb(mix(a[0], b[0]), mix(a[1], b[1]), mix(a[2], b[2]))
}

/// The value range of a heatmap's cells (a unit range around a constant; [0, 1] when empty).
pub fn value_range(values: &[Option<f64>]) -> (f64, f64) {
    let (lo, hi) = values.iter().flatten().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    if !lo.is_finite() {
        (0.0, 1.0)
    } else if hi > lo {
        (lo, hi)
    } else {
        (lo - 0.5, hi + 0.5)
    }
}

/// The cell edges of an axis: midpoints between values, half a step beyond the ends.
fn edges(axis: &Axis) -> Vec<f64> {
    let c = &axis.coords;
    if c.len() == 1 {
        return vec![c[0] - 0.5, c[0] + 0.5];
    }
    let mut e = vec![c[0] - (c[1] - c[0]) / 2.0];
    e.extend(c.windows(2).map(|w| (w[0] + w[1]) / 2.0));
    e.push(c[c.len() - 1] + (c[c.len() - 1] - c[c.len() - 2]) / 2.0);
    e
}

/// What the pointer does over a heatmap.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CellPointer {
    /// The cell under the pointer `(i, j)`.
    pub hovered: Option<(usize, usize)>,
    /// The cell clicked this frame.
    pub clicked: Option<(usize, usize)>,
}

/// A heatmap plot of `map` filling `size` (points; the colour bar takes a strip on the right),
/// with `range` as the colour scale; `marked` outlines a cell. Returns the pointer's cell.
pub fn heatmap_ui(
    ui: &mut egui::Ui,
    id: &str,
    map: &Heatmap,
    range: (f64, f64),
    marked: Option<(usize, usize)>,
    size: egui::Vec2,
) -> CellPointer {
    let bar_w = 64.0_f32.min(size.x * 0.2);
    let (xe, ye) = (edges(&map.x), edges(&map.y));
    let (lo, hi) = range;
    let mut pointer = CellPointer::default();
    ui.horizontal(|ui| {
        let plot = Plot::new(id)
            .width(size.x - bar_w - 8.0)
            .height(size.y)
            .x_axis_label(map.x.path.clone())
            .y_axis_label(map.y.path.clone())
            .include_x(xe[0])
            .include_x(xe[xe.len() - 1])
            .include_y(ye[0])
            .include_y(ye[ye.len() - 1])
            .set_margin_fraction(egui::Vec2::ZERO)
            .show_grid(false)
            .allow_drag(false)
            .allow_zoom(false)
            .allow_scroll(false)
            .allow_boxed_zoom(false)
            .allow_double_click_reset(false)
            .show_x(false)
            .show_y(false);
        let response = plot.show(ui, |pui| {
            let mut mesh = egui::Mesh::default();
            for j in 0..map.y.len() {
                for i in 0..map.x.len() {
                    let color = match map.values[j * map.x.len() + i] {
                        Some(v) => viridis((v - lo) / (hi - lo)),
                        None => NO_VALUE,
                    };
                    let a = pui.screen_from_plot(PlotPoint::new(xe[i], ye[j + 1]));
                    let b = pui.screen_from_plot(PlotPoint::new(xe[i + 1], ye[j]));
                    mesh.add_colored_rect(egui::Rect::from_two_pos(a, b), color);
                }
            }
            let outline = marked.map(|(i, j)| {
                let a = pui.screen_from_plot(PlotPoint::new(xe[i], ye[j + 1]));
                let b = pui.screen_from_plot(PlotPoint::new(xe[i + 1], ye[j]));
                egui::Rect::from_two_pos(a, b)
            });
            let at = pui.pointer_coordinate();
            (mesh, outline, at)
        });
        let (mesh, outline, at) = response.inner;
        let painter = ui.painter().with_clip_rect(response.response.rect);
        painter.add(egui::Shape::mesh(mesh));
        if let Some(r) = outline {
            painter.rect_stroke(
                r,
                0.0,
                egui::Stroke::new(2.0, egui::Color32::from_rgb(214, 39, 40)),
                egui::StrokeKind::Inside,
            );
        }
        let cell = at.and_then(|p| {
            let i = (0..map.x.len()).find(|&i| p.x >= xe[i].min(xe[i + 1]) && p.x <= xe[i].max(xe[i + 1]))?;
            let j = (0..map.y.len()).find(|&j| p.y >= ye[j].min(ye[j + 1]) && p.y <= ye[j].max(ye[j + 1]))?;
            Some((i, j))
        });
        pointer.hovered = cell.filter(|_| response.response.hovered());
        pointer.clicked = cell.filter(|_| response.response.clicked());
        color_bar(ui, range, egui::vec2(bar_w, size.y));
    });
    pointer
}

/// A vertical colour bar for `range` with its ends and middle labelled.
fn color_bar(ui: &mut egui::Ui, range: (f64, f64), size: egui::Vec2) {
    let (rect, _) = ui.allocate_exact_size(size, egui::Sense::hover());
    let painter = ui.painter_at(rect);
    let font = egui::TextStyle::Small.resolve(ui.style());
    let text_color = ui.visuals().text_color();
    let top = rect.top() + font.size;
    let bottom = rect.bottom() - font.size * 3.0;
    let bar = egui::Rect::from_min_max(egui::pos2(rect.left() + 4.0, top), egui::pos2(rect.left() + 18.0, bottom));
    let steps = 48;
    let mut mesh = egui::Mesh::default();
    for k in 0..steps {
        let t0 = k as f32 / steps as f32;
        let t1 = (k + 1) as f32 / steps as f32;
        let r = egui::Rect::from_min_max(
            egui::pos2(bar.left(), bar.bottom() - t1 * bar.height()),
            egui::pos2(bar.right(), bar.bottom() - t0 * bar.height()),
        );
        mesh.add_colored_rect(r, viridis(((t0 + t1) / 2.0) as f64));
    }
    painter.add(egui::Shape::mesh(mesh));
    for (t, v) in [(0.0, range.0), (0.5, (range.0 + range.1) / 2.0), (1.0, range.1)] {
        let y = bar.bottom() - t * bar.height();
        painter.text(egui::pos2(bar.right() + 3.0, y), egui::Align2::LEFT_CENTER, short(v), font.clone(), text_color);
    }
}

/// A value in at most 4 significant digits (exponent form outside [10⁻³, 10⁴)).
pub fn short(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    if v.abs() >= 1e4 || v.abs() < 1e-3 {
        return format!("{v:.2e}");
    }
    let int_digits = (v.abs().log10().floor() as i32 + 1).max(0) as usize;
    let decimals = 4usize.saturating_sub(int_digits);
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// A histogram plot of `h` filling `size`.
pub fn histogram_ui(ui: &mut egui::Ui, id: &str, h: &Histogram, size: egui::Vec2) {
    let bars: Vec<Bar> = h
        .counts
        .iter()
        .enumerate()
        .map(|(k, &c)| {
            Bar::new((h.edges[k] + h.edges[k + 1]) / 2.0, c as f64)
                .width(h.edges[k + 1] - h.edges[k])
                .fill(viridis(0.35))
                .stroke(egui::Stroke::new(0.5, egui::Color32::WHITE))
        })
        .collect();
    let label =
        if h.missing > 0 { format!("{} ({} runs without a value)", h.metric, h.missing) } else { h.metric.clone() };
    Plot::new(id)
        .width(size.x)
        .height(size.y)
        .x_axis_label(label)
        .y_axis_label("runs")
        .include_y(0.0)
        .allow_drag(false)
        .allow_zoom(false)
        .allow_scroll(false)
        .show(ui, |pui| pui.bar_chart(BarChart::new(h.metric.clone(), bars)));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn viridis_runs_from_purple_to_yellow() {
        assert_eq!(viridis(0.0), egui::Color32::from_rgb(68, 1, 84));
        assert_eq!(viridis(1.0), egui::Color32::from_rgb(253, 231, 37));
        assert_eq!(viridis(f64::NAN), viridis(0.0));
        assert_eq!(value_range(&[None, Some(2.0), Some(5.0)]), (2.0, 5.0));
        assert_eq!(value_range(&[Some(1.0)]), (0.5, 1.5));
        assert_eq!(short(12.3456), "12.35");
        assert_eq!(short(0.5), "0.5");
        assert_eq!(short(123456.0), "1.23e5");
    }
}
