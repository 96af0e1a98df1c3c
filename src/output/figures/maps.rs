//! Map panels: the scene's draw list rendered headless by the [`Renderer`] into a [`Target`]
//! (top-down for maps, oblique for the z-down water column of chapter 6) and read back, to be
//! shown as an image in the figure's layout.

use std::collections::HashMap;

use super::data::FigureData;
use super::layout::{figure_pixels_per_point, TITLE_BAND};
use crate::output::OutputError;
use crate::render::{Camera, Gpu, Renderer, Target, COLOR_FORMAT};

/// A rendered map panel: sRGB RGBA rows, top first.
pub(super) struct MapImage {
    /// The pixels.
    pub(super) rgba: Vec<u8>,
    /// Width and height in pixels.
    pub(super) size: [u32; 2],
}

/// Renders map panels headless: one [`Renderer`], a [`Target`] per size.
#[derive(Default)]
pub(super) struct MapPainter {
    renderer: Option<Renderer>,
    targets: HashMap<[u32; 2], Target>,
}

impl MapPainter {
    /// The images of `fig`'s map panels (None for time-plot panels), each about its cell's size
    /// in pixels for a figure of `size`.
    pub(super) fn render(
        &mut self,
        gpu: &Gpu,
        fig: &FigureData,
        size: [u32; 2],
    ) -> Result<Vec<Option<MapImage>>, OutputError> {
        let ppp = figure_pixels_per_point(size);
        let n = fig.panels.len();
        let cols = if n == 1 { 1 } else { 2 };
        let rows = n.div_ceil(cols) as f32;
        let mut out = Vec::with_capacity(n);
        for (k, panel) in fig.panels.iter().enumerate() {
            let Some(map) = &panel.map else {
                out.push(None);
                continue;
            };
            let spans = k + 1 == n && n % cols != 0;
            let w_pt = (size[0] as f32 / ppp - 36.0 - if cols == 2 && !spans { 22.0 } else { 0.0 })
                / if spans { 1.0 } else { cols as f32 };
            let h_pt = ((size[1] as f32 / ppp - TITLE_BAND) - 10.0 * (rows - 1.0)) / rows - (13.5 * 1.4 + 8.0);
            let px = [((w_pt * ppp).max(64.0)) as u32, ((h_pt * ppp).max(64.0)) as u32];
            let renderer = self.renderer.get_or_insert_with(|| {
                let mut r = Renderer::new(&gpu.device, COLOR_FORMAT);
                r.style.background_top = [1.0, 1.0, 1.0, 1.0];
                r.style.background_bottom = [1.0, 1.0, 1.0, 1.0];
                r.style.show_axes = false;
                r
            });
            renderer.style.pixel_scale = f64::from(ppp);
            let target = self.targets.entry(px).or_insert_with(|| Target::new(&gpu.device, px[0], px[1]));
            // Maps (z up) are seen from straight above; the water column of chapter 6 (z down)
            // obliquely, from the south-west and above the surface, so that depth shows.
            let camera = if map.list.frame == crate::sim::draw::WorldFrame::ZDown {
                let mut c = Camera { yaw: -2.2, pitch: 0.42, ..Camera::default() };
                c.fit_view(map.lo, map.hi, target.aspect());
                c.distance *= 0.8;
                c
            } else {
                Camera::top_down(map.lo, map.hi, target.aspect())
            };
            renderer.render(&gpu.device, &gpu.queue, target, &map.list, &camera);
            let rgba = target.read_rgba(&gpu.device, &gpu.queue)?;
            out.push(Some(MapImage { rgba, size: px }));
        }
        Ok(out)
    }
}
