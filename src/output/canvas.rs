//! The one offscreen egui canvas: `record --ui` paints the app layout on it, `figures` paints
//! the dissertation's figures, the tests read both back.
//!
//! A [`Canvas`] owns an egui context, the gamma-space [`Painter`] and a non-sRGB `Rgba8Unorm`
//! texture of a fixed size in pixels. One frame is: [`Canvas::pass`] (one egui pass at a
//! simulated time; passes that are not painted go to [`Canvas::skip`] so that their texture
//! changes still apply), [`Canvas::clear`], optionally a 3D view copied in
//! ([`crate::render::Target::copy_color_into`] onto [`Canvas::texture`]), then
//! [`Canvas::paint`]. [`Canvas::read_rgba`] reads the texture back through the one
//! [`Readback`]. The bytes are sRGB-encoded like a [`crate::render::Target`]'s, so a view copied
//! in and the widgets painted over it are consistent, and PNGs are written from them as they are.

use crate::render::{Gpu, Readback, RenderError};
use crate::ui::paint::{Painter, Screen};

/// Format of the canvas texture: sRGB-encoded bytes without sRGB conversion, as the
/// [`Painter`] paints (a [`crate::render::Target`] is sRGB and not a copy destination).
pub const CANVAS_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// Simulated seconds between egui passes (the `predicted_dt` every pass is given).
pub const PASS_DT: f64 = 1.0 / 60.0;

/// An egui context painted offscreen into a texture of a fixed size.
pub struct Canvas {
    ctx: egui::Context,
    painter: Painter,
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    /// Made on the first [`Canvas::read_rgba`] (the recorder reads through its own ring).
    readback: Option<Readback>,
    size_px: [u32; 2],
    pixels_per_point: f32,
}

impl Canvas {
    /// A canvas of `size_px` pixels (each side at least 1) showing `pixels_per_point` pixels per
    /// egui point.
    pub fn new(gpu: &Gpu, size_px: [u32; 2], pixels_per_point: f32) -> Canvas {
        let size_px = size_px.map(|s| s.max(1));
        let texture = gpu.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("nhsim canvas"),
            size: wgpu::Extent3d { width: size_px[0], height: size_px[1], depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: CANVAS_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::COPY_DST
                | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        let pixels_per_point =
            if pixels_per_point.is_finite() && pixels_per_point > 0.0 { pixels_per_point } else { 1.0 };
        Canvas {
            ctx: crate::ui::new_context(),
            painter: Painter::new(&gpu.device, CANVAS_FORMAT),
            texture,
            view,
            readback: None,
            size_px,
            pixels_per_point,
        }
    }

    /// The egui context (for styles and textures).
    pub fn ctx(&self) -> &egui::Context {
        &self.ctx
    }

    /// Starts over with a fresh egui context (no memory, animations or textures of the last one).
    pub fn restart(&mut self) {
        self.ctx = crate::ui::new_context();
    }

    /// The canvas size in pixels.
    pub fn size_px(&self) -> [u32; 2] {
        self.size_px
    }

    /// The texture painted into ([`CANVAS_FORMAT`]; RENDER_ATTACHMENT | COPY_DST | COPY_SRC).
    pub fn texture(&self) -> &wgpu::Texture {
        &self.texture
    }

    /// Runs one egui pass of `ui` at simulated time `time` (s) over the whole canvas.
    pub fn pass(&mut self, time: f64, ui: impl FnMut(&egui::Context)) -> egui::FullOutput {
        let ppp = self.pixels_per_point;
        let mut input = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(
                egui::Pos2::ZERO,
                egui::vec2(self.size_px[0] as f32 / ppp, self.size_px[1] as f32 / ppp),
            )),
            time: Some(time),
            predicted_dt: PASS_DT as f32,
            focused: true,
            ..Default::default()
        };
        input.viewports.entry(egui::ViewportId::ROOT).or_default().native_pixels_per_point = Some(ppp);
        self.ctx.run_pass(input, ui)
    }

    /// Applies the texture changes of a pass that is not painted (set, then free).
    pub fn skip(&mut self, gpu: &Gpu, mut full: egui::FullOutput) {
        self.painter.set_textures(&gpu.device, &gpu.queue, &full.textures_delta);
        self.painter.free_textures(&full.textures_delta);
        full.textures_delta.clear();
    }

    /// Records clearing the whole canvas to `color` (gamma-space bytes, as egui gives them).
    pub fn clear(&self, encoder: &mut wgpu::CommandEncoder, color: egui::Color32) {
        let channel = |c: u8| f64::from(c) / 255.0;
        let _clear = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("nhsim canvas clear"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &self.view,
                resolve_target: None,
                depth_slice: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color {
                        r: channel(color.r()),
                        g: channel(color.g()),
                        b: channel(color.b()),
                        a: channel(color.a()),
                    }),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
    }

    /// Records painting the pass `full` over what the canvas holds (its texture changes are
    /// applied first and its freed textures released after, as egui asks).
    pub fn paint(&mut self, gpu: &Gpu, encoder: &mut wgpu::CommandEncoder, mut full: egui::FullOutput) {
        self.painter.set_textures(&gpu.device, &gpu.queue, &full.textures_delta);
        let prims = self.ctx.tessellate(std::mem::take(&mut full.shapes), full.pixels_per_point);
        let screen = Screen { size_px: self.size_px, pixels_per_point: full.pixels_per_point };
        self.painter.paint(&gpu.device, &gpu.queue, encoder, &self.view, screen, &prims);
        self.painter.free_textures(&full.textures_delta);
        full.textures_delta.clear();
    }

    /// Copies the canvas to the CPU and waits: tightly packed RGBA8 rows, top row first.
    pub fn read_rgba(&mut self, gpu: &Gpu) -> Result<Vec<u8>, RenderError> {
        let [w, h] = self.size_px;
        let readback = self.readback.get_or_insert_with(|| Readback::new(&gpu.device, w, h, 1));
        readback.read(&gpu.device, &gpu.queue, &self.texture)
    }
}
