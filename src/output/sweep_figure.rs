//! `nhsim sweep --plot METRIC`: the sweep's figure as a PNG (`DIR/plot_METRIC.png`), a heatmap
//! over the first two grid axes or a histogram ([`crate::sweep::map`]), drawn by the app's own
//! [`crate::ui::sweep_plot`] functions on the figures' offscreen canvas.

use std::path::{Path, PathBuf};

use crate::sweep::map::figure_of_dir;
use crate::sweep::SweepError;

/// Figure size in pixels.
pub const SIZE: [u32; 2] = [1280, 960];

/// The file `metric`'s figure is written to in `dir`.
pub fn plot_path(dir: &Path, metric: &str) -> PathBuf {
    let safe: String =
        metric.chars().map(|c| if c.is_ascii_alphanumeric() || c == '_' || c == '.' { c } else { '_' }).collect();
    dir.join(format!("plot_{safe}.png"))
}

/// Plots `metric` of the sweep in `dir` into [`plot_path`]; the path.
pub fn plot_sweep(dir: &Path, metric: &str) -> Result<PathBuf, SweepError> {
    use crate::output::canvas::Canvas;
    use crate::output::figures::layout;
    use crate::render::Gpu;
    use crate::sweep::map::SweepFigure;
    use crate::ui::sweep_plot;

    let figure = figure_of_dir(dir, metric)?;
    let manifest = crate::sweep::Manifest::read(dir)?.ok_or_else(|| SweepError::dir(dir, "holds no sweep"))?;
    let title = match &figure {
        SweepFigure::Heatmap(h) => format!("{metric} over {} × {} ({})", h.x.path, h.y.path, manifest.scene),
        SweepFigure::Histogram(_) => format!("{metric} over {} runs ({})", manifest.range().len(), manifest.scene),
    };
    let caption = match &figure {
        SweepFigure::Heatmap(_) => {
            "each cell: the mean over its runs (for a boolean or `success`, the fraction of runs); grey: no value (the runs failed, or the metric is empty, e.g. never settled)"
                .to_string()
        }
        SweepFigure::Histogram(h) => format!("{} runs with a value, {} without", h.counts.iter().sum::<usize>(), h.missing),
    };
    let gpu = Gpu::headless().map_err(crate::output::OutputError::from)?;
    let mut canvas = Canvas::new(&gpu, SIZE, layout::figure_pixels_per_point(SIZE));
    layout::begin(&mut canvas);
    let rgba = layout::finish(&mut canvas, &gpu, &mut |ui| {
        let frame = egui::Frame::NONE.fill(egui::Color32::WHITE).inner_margin(egui::Margin::symmetric(18, 12));
        egui::CentralPanel::default().frame(frame).show(ui, |ui| {
            ui.vertical_centered(|ui| ui.heading(egui::RichText::new(&title).strong()));
            ui.add_space(6.0);
            let size = ui.available_size() - egui::vec2(0.0, 2.0 * ui.text_style_height(&egui::TextStyle::Body));
            match &figure {
                SweepFigure::Heatmap(h) => {
                    let range = sweep_plot::value_range(&h.values);
                    sweep_plot::heatmap_ui(ui, "sweep heatmap", h, range, None, size);
                }
                SweepFigure::Histogram(h) => sweep_plot::histogram_ui(ui, "sweep histogram", h, size),
            }
            ui.vertical_centered(|ui| ui.label(&caption));
        });
    })?;
    let path = plot_path(dir, metric);
    crate::output::png::write_png(&path, &rgba, &mut Vec::new(), SIZE[0], SIZE[1])?;
    Ok(path)
}
