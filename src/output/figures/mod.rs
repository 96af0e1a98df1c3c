//! Publication figures, rendered headless by nhsim itself (`nhsim figures`).
//!
//! A figure is a grid of panels (a), (b), ... under a title; each panel is an egui_plot line
//! plot of named signals against time, with labelled axes and a legend inside it. Figures are
//! data ([`FigureSpec`]; the dissertation's are [`default_figures`]): every series names a scene
//! file, the `--set` overrides it is run with and a signal of its [`crate::sim::run::Run`].
//!
//! Rendering follows `record --ui`: the figure is laid out by egui with a light, white style
//! ([`spec`] holds the figures as data, `layout` their look) and painted on the one offscreen
//! [`Canvas`] on a headless [`Gpu`], read back and written as a PNG, whole or not at all.
//!
//! Every distinct (scene, overrides) is loaded and simulated once, and every signal is checked
//! before the GPU is touched: a missing signal is an error naming the figure, the panel and the
//! signal.
//!
//! **Sweep panels** ([`chapter_1_figures`], `fig_slip.png`): a panel of [`Series::sweep`] series
//! runs its scene once per value of a `--set` override and draws one number of each run's
//! results against the value, as a diagram with a mark per run.
//!
//! **Map panels** (chapter 7, [`chapter_7_figures`]): a panel whose one series is
//! [`Series::map`] shows the scene's draw list at a time of its run instead of a time plot. The
//! list is rendered headless by the same [`crate::render::Renderer`] into a
//! [`crate::render::Target`] (top-down, [`crate::render::Camera::top_down`]), read back and shown
//! as an image in the panel, so a map figure has the same title and caption as the others.

mod data;
pub(crate) mod layout;
mod maps;
pub mod spec;

use std::path::PathBuf;

pub use data::{resolve, FigureData, LineData, MapData, PanelData};
pub use layout::PALETTE;
pub use spec::{
    chapter_1_figures, chapter_6_figures, chapter_7_figures, chapters_4_5_figures, default_figures, FigureSpec,
    PanelSpec, Series, Sweep, MAP_SIGNAL, PLANE_SIGNAL,
};

use crate::output::canvas::Canvas;
use crate::output::png::write_png;
use crate::output::OutputError;
use crate::render::Gpu;

/// Default figure width in pixels.
pub const DEFAULT_WIDTH: u32 = 1600;
/// Default figure height in pixels.
pub const DEFAULT_HEIGHT: u32 = 1000;
/// Largest figure side accepted (pixels).
pub const MAX_SIDE: u32 = 8192;
/// Smallest figure side accepted (pixels).
pub const MIN_SIDE: u32 = 200;

/// Where and how large to render.
#[derive(Debug, Clone, PartialEq)]
pub struct FigureOptions {
    /// Directory the PNGs are written to (created if missing).
    pub out_dir: PathBuf,
    /// Directory the series' scene files are looked up in; `None` for the shipped scenes.
    pub scenes_dir: Option<PathBuf>,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
}

impl Default for FigureOptions {
    fn default() -> Self {
        FigureOptions {
            out_dir: PathBuf::from("figures"),
            scenes_dir: None,
            width: DEFAULT_WIDTH,
            height: DEFAULT_HEIGHT,
        }
    }
}

/// Renders `specs` into `opts.out_dir`; the paths written, in order. Scenes are loaded and
/// every signal checked before anything is rendered.
pub fn render_figures(specs: &[FigureSpec], opts: &FigureOptions) -> Result<Vec<PathBuf>, OutputError> {
    check_options(opts)?;
    let figures = resolve(specs, opts.scenes_dir.as_deref())?;
    std::fs::create_dir_all(&opts.out_dir)
        .map_err(|source| OutputError::CreateDir { path: opts.out_dir.clone(), source })?;
    let gpu = Gpu::headless()?;
    let size = [opts.width, opts.height];
    let mut canvas = Canvas::new(&gpu, size, layout::figure_pixels_per_point(size));
    let mut maps = maps::MapPainter::default();
    let mut written = Vec::with_capacity(figures.len());
    for fig in &figures {
        let images = maps.render(&gpu, fig, [opts.width, opts.height])?;
        let rgba = layout::paint_figure(&mut canvas, &gpu, fig, &images)?;
        let path = opts.out_dir.join(&fig.file);
        write_png(&path, &rgba, &mut Vec::new(), opts.width, opts.height)?;
        written.push(path);
    }
    Ok(written)
}

fn check_options(opts: &FigureOptions) -> Result<(), OutputError> {
    for (name, v) in [("width", opts.width), ("height", opts.height)] {
        if !(MIN_SIDE..=MAX_SIDE).contains(&v) {
            return Err(invalid(format!("{name} must be in {MIN_SIDE}..={MAX_SIDE} pixels, got {v}")));
        }
    }
    if let Some(dir) = opts.scenes_dir.as_ref().filter(|d| !d.is_dir()) {
        return Err(invalid(format!("scenes directory {} not found", dir.display())));
    }
    Ok(())
}

/// An [`OutputError::InvalidOptions`] of the figures.
fn invalid(message: String) -> OutputError {
    OutputError::InvalidOptions { what: "figure", message }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_options_are_refused() {
        let o = FigureOptions { width: 10, ..Default::default() };
        assert!(matches!(check_options(&o), Err(OutputError::InvalidOptions { .. })));
        let o = FigureOptions { scenes_dir: Some(PathBuf::from("/nonexistent/scenes")), ..Default::default() };
        let e = check_options(&o).unwrap_err();
        assert!(e.is_bad_input() && e.to_string().contains("/nonexistent/scenes"), "{e}");
    }
}
