//! The input bars: each input's value against its bound at the displayed time (chapter 5's
//! saturated controls).

use crate::sim::scenario::InputBar;

/// Height of one bar, in points.
const BAR_HEIGHT: f32 = 14.0;
/// Width of the name column, in points.
const NAME_WIDTH: f32 = 34.0;
/// Colour of a bar within its bound.
const BAR_FILL: egui::Color32 = egui::Color32::from_rgb(70, 130, 200);
/// Colour of a bar at its bound.
const BAR_AT_BOUND: egui::Color32 = egui::Color32::from_rgb(215, 50, 45);

/// One horizontal bar per input spanning `[−limit, limit]`: the value is a filled bar from 0,
/// the bound is marked at both ends, and a bar at its bound is red and labelled "at bound".
/// A value beyond the bound is drawn clipped to it (the number shows the true value); a bar
/// whose limit is not a positive number shows the number only.
pub fn input_bars_ui(bars: &[InputBar], ui: &mut egui::Ui) {
    // One value column for all bars, as wide as the widest text any of them may show.
    let font = egui::TextStyle::Small.resolve(ui.style());
    let font = egui::FontId::monospace(font.size);
    let value_width = bars
        .iter()
        .flat_map(|b| [at_bound_text(b.value), value_text(b.value, b.limit)])
        .map(|t| ui.painter().layout_no_wrap(t, font.clone(), egui::Color32::WHITE).size().x)
        .fold(0.0, f32::max);
    for bar in bars {
        ui.horizontal(|ui| {
            ui.add_sized([NAME_WIDTH, BAR_HEIGHT], egui::Label::new(egui::RichText::new(&bar.name).monospace()));
            let width = (ui.available_width() - value_width - ui.spacing().item_spacing.x - 2.0).max(40.0);
            let (rect, resp) = ui.allocate_exact_size(egui::vec2(width, BAR_HEIGHT), egui::Sense::hover());
            paint_bar(ui, rect, bar);
            resp.on_hover_text(format!("{} = {:.4}, bound ±{:.4}", bar.name, bar.value, bar.limit));
            let text = if bar.at_limit {
                egui::RichText::new(at_bound_text(bar.value)).color(BAR_AT_BOUND).strong()
            } else {
                egui::RichText::new(value_text(bar.value, bar.limit))
            };
            ui.label(text.font(font.clone()));
        });
    }
}

/// The value column of a bar at its bound.
fn at_bound_text(value: f64) -> String {
    format!("{value:+.3} at bound")
}

/// The value column of a bar within its bound.
fn value_text(value: f64, limit: f64) -> String {
    format!("{value:+.3} / {limit:.3}")
}

/// Where `value` lies in `rect` for a bar spanning `[−limit, limit]` (clamped to the rect);
/// `None` for a limit that is not a positive finite number or a non-finite value.
pub(crate) fn bar_x(rect: egui::Rect, value: f64, limit: f64) -> Option<f32> {
    if !(limit.is_finite() && limit > 0.0 && value.is_finite()) {
        return None;
    }
    let f = (value / limit).clamp(-1.0, 1.0) as f32;
    Some(rect.center().x + f * rect.width() * 0.5)
}

fn paint_bar(ui: &egui::Ui, rect: egui::Rect, bar: &InputBar) {
    let painter = ui.painter_at(rect.expand(1.0));
    let visuals = ui.visuals();
    painter.rect_filled(rect, 2.0, visuals.extreme_bg_color);
    let (Some(x0), Some(x)) = (bar_x(rect, 0.0, bar.limit), bar_x(rect, bar.value, bar.limit)) else {
        return;
    };
    let color = if bar.at_limit { BAR_AT_BOUND } else { BAR_FILL };
    let fill = egui::Rect::from_x_y_ranges(x0.min(x)..=x0.max(x), rect.y_range()).shrink2(egui::vec2(0.0, 2.0));
    painter.rect_filled(fill, 0.0, color);
    let stroke = egui::Stroke::new(1.0, visuals.weak_text_color());
    painter.vline(x0, rect.y_range(), stroke);
    // The bound at both ends: a bracket, red when the value sits on that side's bound.
    for (x_end, sign) in [(rect.left() + 1.0, -1.0), (rect.right() - 1.0, 1.0)] {
        let hit = bar.at_limit && bar.value * sign > 0.0;
        let s = egui::Stroke::new(if hit { 3.0 } else { 2.0 }, if hit { BAR_AT_BOUND } else { visuals.text_color() });
        painter.vline(x_end, rect.y_range(), s);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bar_maps_the_bound_to_the_ends() {
        let r = egui::Rect::from_min_size(egui::pos2(10.0, 0.0), egui::vec2(200.0, 10.0));
        assert_eq!(bar_x(r, 0.0, 2.0), Some(110.0));
        assert_eq!(bar_x(r, 2.0, 2.0), Some(210.0));
        assert_eq!(bar_x(r, -1.0, 2.0), Some(60.0));
        assert_eq!(bar_x(r, -9.0, 2.0), Some(10.0), "clamped to the bound");
        assert_eq!(bar_x(r, 1.0, 0.0), None);
        assert_eq!(bar_x(r, f64::NAN, 1.0), None);
    }
}
