//! Labels: text drawn by the renderer itself. The font atlas is baked into a texture at start-up;
//! each character is a screen-facing quad at the projected, pixel-snapped anchor, with a halo
//! for legibility on any background.

use bytemuck::{Pod, Zeroable};

use super::super::font;
use super::buffers::GrowBuffer;
use super::color::lin;
use super::pipeline::{PipelineFactory, PipelineSpec, PLAIN_BUFFERS};
use super::{v4, FrameView};
use crate::sim::draw::DrawList;

/// One label character: anchor, cell offset and atlas texel, colours.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct TextInstance {
    anchor: [f32; 4],
    offset: [f32; 4],
    color: [f32; 4],
    halo: [f32; 4],
}

/// The font atlas texture, made before the pipelines because the frame's bind group holds it.
pub(super) struct Atlas {
    texture: wgpu::Texture,
    /// The view the frame's bind group binds.
    pub view: wgpu::TextureView,
}

impl Atlas {
    /// An empty atlas texture; [`TextLayer::upload_atlas`] fills it.
    pub fn new(device: &wgpu::Device) -> Atlas {
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("nhsim font atlas"),
            size: wgpu::Extent3d { width: font::ATLAS_W, height: font::ATLAS_H, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba8Unorm,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        Atlas { texture, view }
    }
}

/// The text pipeline, the atlas and this frame's characters.
pub(super) struct TextLayer {
    text: wgpu::RenderPipeline,
    atlas: Atlas,
    atlas_uploaded: bool,
    text_instances: GrowBuffer,
    scratch_text: Vec<TextInstance>,
}

impl TextLayer {
    /// Builds the pipeline; the atlas is uploaded with the first frame.
    pub fn new(f: &PipelineFactory<'_>, atlas: Atlas) -> TextLayer {
        let m = &f.shaders.text;
        TextLayer {
            text: f.build(PipelineSpec::new("nhsim text", m, "vs_text", "fs_text", &PLAIN_BUFFERS).blended()),
            atlas,
            atlas_uploaded: false,
            text_instances: GrowBuffer::new(f.device(), "nhsim text instances", wgpu::BufferUsages::VERTEX),
            scratch_text: Vec::new(),
        }
    }

    /// Uploads the font atlas (once; `new` has no queue).
    pub fn upload_atlas(&mut self, queue: &wgpu::Queue) {
        if self.atlas_uploaded {
            return;
        }
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &self.atlas.texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            &font::atlas_rgba(),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(font::ATLAS_W * 4),
                rows_per_image: Some(font::ATLAS_H),
            },
            wgpu::Extent3d { width: font::ATLAS_W, height: font::ATLAS_H, depth_or_array_layers: 1 },
        );
        self.atlas_uploaded = true;
    }

    /// Forgets the last frame's characters.
    pub fn clear(&mut self) {
        self.scratch_text.clear();
    }

    /// Lays out label characters centred above their anchors.
    pub fn expand(&mut self, list: &DrawList, view: &FrameView) {
        const ADVANCE: f32 = font::GLYPH_W as f32;
        const LINE: f32 = font::GLYPH_H as f32 + 1.0;
        let (origin, frame) = (view.origin, view.frame);
        for label in &list.labels {
            if !label.p_in_world.is_finite() || label.text.is_empty() {
                continue;
            }
            let anchor = v4(frame.display(label.p_in_world) - origin, 0.0);
            let color = lin(label.color);
            let luminance = 0.2126 * color[0] + 0.7152 * color[1] + 0.0722 * color[2];
            let halo = if luminance > 0.35 { [0.02, 0.02, 0.03, 0.85] } else { [1.0, 1.0, 1.0, 0.85] };
            let lines: Vec<&str> = label.text.lines().take(16).collect();
            let widest = lines.iter().map(|s| s.chars().count().min(200)).max().unwrap_or(0);
            let x0 = -(widest as f32 * ADVANCE / 2.0).floor();
            let y0 = -8.0 - lines.len() as f32 * LINE;
            for (row, text) in lines.iter().enumerate() {
                for (col, ch) in text.chars().take(200).enumerate() {
                    if ch == ' ' {
                        continue;
                    }
                    let cell = font::cell(ch);
                    let tx = (cell % font::COLUMNS) * font::CELL_W;
                    let ty = (cell / font::COLUMNS) * font::CELL_H;
                    self.scratch_text.push(TextInstance {
                        anchor,
                        offset: [
                            x0 + col as f32 * ADVANCE - font::PAD as f32,
                            y0 + row as f32 * LINE - font::PAD as f32,
                            tx as f32,
                            ty as f32,
                        ],
                        color,
                        halo,
                    });
                }
            }
        }
    }

    /// Uploads this frame's characters.
    pub fn upload(&mut self, device: &wgpu::Device, queue: &wgpu::Queue) {
        self.text_instances.write(device, queue, bytemuck::cast_slice(&self.scratch_text));
    }

    /// Draws the characters over everything; `quad` holds the indices of one quad.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, quad: &wgpu::Buffer) {
        let n_text = self.scratch_text.len() as u32;
        if n_text > 0 {
            pass.set_pipeline(&self.text);
            pass.set_vertex_buffer(0, self.text_instances.buffer.slice(..u64::from(n_text) * 64));
            pass.set_index_buffer(quad.slice(..), wgpu::IndexFormat::Uint16);
            pass.draw_indexed(0..6, 0, 0..n_text);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shader_cell_matches_the_font() {
        assert_eq!((font::CELL_W, font::CELL_H), (9, 15), "update CELL in shaders/text.wgsl");
    }
}
