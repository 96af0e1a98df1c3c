//! Labels: text drawn by the renderer itself in the label font ([`super::super::font`]), whose
//! atlas is uploaded with the first frame. Each character is a screen-facing quad of one atlas
//! cell, placed at whole pixels from the projected, pixel-snapped anchor, with a halo for
//! legibility on any background; a label is centred above its anchor, up to 16 lines of up to
//! 200 characters.

use bytemuck::{Pod, Zeroable};

use super::super::font::{BakedGlyph, LabelFont};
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
    /// An empty atlas texture for `font`; [`TextLayer::upload_atlas`] fills it.
    pub fn new(device: &wgpu::Device, font: &LabelFont) -> Atlas {
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("nhsim font atlas"),
            size: wgpu::Extent3d { width: font.size[0], height: font.size[1], depth_or_array_layers: 1 },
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

/// WGSL put before `shaders/text.wgsl`: the cell size of `font`'s atlas.
pub(super) fn shader_prefix(font: &LabelFont) -> String {
    format!("const CELL: vec2<f32> = vec2<f32>({}.0, {}.0);", font.cell[0], font.cell[1])
}

/// The text pipeline, the atlas and this frame's characters.
pub(super) struct TextLayer {
    text: wgpu::RenderPipeline,
    font: &'static LabelFont,
    atlas: Atlas,
    atlas_uploaded: bool,
    text_instances: GrowBuffer,
    scratch_text: Vec<TextInstance>,
}

impl TextLayer {
    /// Builds the pipeline (its shader made with [`shader_prefix`] of `font`); the atlas is
    /// uploaded with the first frame.
    pub fn new(f: &PipelineFactory<'_>, font: &'static LabelFont, atlas: Atlas) -> TextLayer {
        let m = &f.shaders.text;
        TextLayer {
            text: f.build(PipelineSpec::new("nhsim text", m, "vs_text", "fs_text", &PLAIN_BUFFERS).blended()),
            font,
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
            &self.font.rgba,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(self.font.size[0] * 4),
                rows_per_image: Some(self.font.size[1]),
            },
            wgpu::Extent3d { width: self.font.size[0], height: self.font.size[1], depth_or_array_layers: 1 },
        );
        self.atlas_uploaded = true;
    }

    /// Forgets the last frame's characters.
    pub fn clear(&mut self) {
        self.scratch_text.clear();
    }

    /// Lays out label characters centred above their anchors; a label that would overlap one
    /// laid out before it on screen is moved up or down ([`spread`]), so that labels of nearby
    /// points stay readable.
    pub fn expand(&mut self, list: &DrawList, view: &FrameView) {
        let (origin, frame) = (view.origin, view.frame);
        let boxes: Vec<Option<[f32; 4]>> = list
            .labels
            .iter()
            .map(|label| {
                if !label.p_in_world.is_finite() || label.text.is_empty() {
                    return None;
                }
                let p = view.camera.project(frame.display(label.p_in_world), view.width, view.height)?;
                let [x0, y0, x1, y1] = extent(self.font, &label.text);
                Some([p[0] as f32 + x0, p[1] as f32 + y0, p[0] as f32 + x1, p[1] as f32 + y1])
            })
            .collect();
        // The same text at the same place twice (a scene drawing one label per plan, say) is one
        // label: drawn once, taking room once.
        let mut seen: Vec<(&str, [f32; 4])> = Vec::new();
        let keep: Vec<bool> = list
            .labels
            .iter()
            .zip(&boxes)
            .map(|(label, b)| match b {
                Some(b) if seen.iter().any(|(t, s)| *t == label.text && s == b) => false,
                Some(b) => {
                    seen.push((&label.text, *b));
                    true
                }
                None => true,
            })
            .collect();
        let kept: Vec<Option<[f32; 4]>> = boxes.iter().zip(&keep).map(|(b, k)| if *k { *b } else { None }).collect();
        let shifts = spread(&kept);
        for ((label, dy), keep) in list.labels.iter().zip(shifts).zip(keep) {
            if !keep || !label.p_in_world.is_finite() || label.text.is_empty() {
                continue;
            }
            let anchor = v4(frame.display(label.p_in_world) - origin, 0.0);
            let color = lin(label.color);
            let luminance = 0.2126 * color[0] + 0.7152 * color[1] + 0.0722 * color[2];
            let halo = if luminance > 0.35 { [0.02, 0.02, 0.03, 0.85] } else { [1.0, 1.0, 1.0, 0.85] };
            let out = &mut self.scratch_text;
            layout(self.font, &label.text, |[x, y], g| {
                let offset = [x, y + dy, g.texel[0] as f32, g.texel[1] as f32];
                out.push(TextInstance { anchor, offset, color, halo });
            });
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

/// Most lines of a label, and most characters of a line, that are drawn.
const MAX_LINES: usize = 16;
/// See [`MAX_LINES`].
const MAX_LINE_CHARS: usize = 200;

/// The pen positions of one line's characters (pixels from the line's start), rounded to whole
/// pixels, with kerning; `each(x, glyph)` for each character. Returns the line's width.
fn pen_positions(font: &LabelFont, line: &str, mut each: impl FnMut(f32, &BakedGlyph)) -> f32 {
    let mut pen = 0.0f32;
    let mut previous: Option<&BakedGlyph> = None;
    for ch in line.chars().take(MAX_LINE_CHARS) {
        let g = font.glyph(ch);
        if let Some(p) = previous {
            pen += font.kern(p, g);
        }
        each(pen.round(), g);
        pen += g.advance;
        previous = Some(g);
    }
    pen
}

/// The box (x0, y0, x1, y1) in pixels relative to the anchor (y down) that [`layout`] fills.
fn extent(font: &LabelFont, text: &str) -> [f32; 4] {
    let lines = text.lines().take(MAX_LINES);
    let widest = lines.clone().map(|l| pen_positions(font, l, |_, _| {})).fold(0.0f32, f32::max);
    let x0 = -(widest.ceil() / 2.0).floor();
    let y0 = -8.0 - lines.count() as f32 * font.line_height;
    [x0, y0, x0 + widest, -8.0]
}

/// Tries per label before it is left where it overlaps.
const SPREAD_TRIES: usize = 8;

/// Vertical shifts (pixels, y down) that keep screen boxes `boxes` (x0, y0, x1, y1) from
/// overlapping: in order, each box is kept where it is when it is clear of those placed before
/// it, else moved up, down, twice up, ... by its own height (plus 2 px), at most
/// [`SPREAD_TRIES`] times; `None` (off screen) stays and takes no room.
pub(super) fn spread(boxes: &[Option<[f32; 4]>]) -> Vec<f32> {
    let overlaps = |a: &[f32; 4], b: &[f32; 4]| a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3];
    let mut placed: Vec<[f32; 4]> = Vec::new();
    boxes
        .iter()
        .map(|b| {
            let Some(b) = b else { return 0.0 };
            let step = (b[3] - b[1]) + 2.0;
            let shifted = |dy: f32| [b[0], b[1] + dy, b[2], b[3] + dy];
            let dy = (0..=SPREAD_TRIES)
                .map(|k| {
                    let n = k.div_ceil(2) as f32;
                    if k % 2 == 1 {
                        -n * step
                    } else {
                        n * step
                    }
                })
                .find(|&dy| !placed.iter().any(|p| overlaps(p, &shifted(dy))))
                .unwrap_or(0.0);
            placed.push(shifted(dy));
            dy
        })
        .collect()
}

/// Lays out `text` centred 8 px above its anchor: `emit(offset, glyph)` for each character with
/// ink, `offset` the top-left corner of its atlas cell relative to the anchor pixel (whole
/// pixels, y down). Lines start at the same x, the widest one centred.
fn layout(font: &LabelFont, text: &str, mut emit: impl FnMut([f32; 2], &BakedGlyph)) {
    let lines = text.lines().take(MAX_LINES);
    let widest = lines.clone().map(|l| pen_positions(font, l, |_, _| {})).fold(0.0f32, f32::max);
    let x0 = -(widest.ceil() / 2.0).floor();
    let y0 = -8.0 - lines.clone().count() as f32 * font.line_height;
    for (row, line) in lines.enumerate() {
        let baseline = y0 + row as f32 * font.line_height + font.ascent;
        pen_positions(font, line, |x, g| {
            if g.ink {
                emit([x0 + x - font.pen[0] as f32, baseline - font.pen[1] as f32], g);
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::super::super::font::label_font;
    use super::*;

    /// The offsets of the characters of `text`, with their characters.
    fn laid_out(text: &str) -> Vec<([f32; 2], char)> {
        let mut out = Vec::new();
        layout(label_font(), text, |o, g| out.push((o, g.ch)));
        out
    }

    #[test]
    fn labels_are_centred_above_the_anchor_in_whole_pixels() {
        let f = label_font();
        let chars = laid_out("ε = 0.5, θ ≤ π/2");
        assert_eq!(chars.iter().map(|c| c.1).collect::<String>(), "ε=0.5,θ≤π/2");
        assert!(chars.iter().all(|(o, _)| o.iter().all(|v| v.fract() == 0.0)));
        // Ink from the first cell's pen to the last character's advance, about centred on x = 0.
        let left = chars[0].0[0] + f.pen[0] as f32;
        let last = chars[chars.len() - 1];
        let right = last.0[0] + f.pen[0] as f32 + f.glyph(last.1).advance;
        assert!((left + right).abs() <= 2.0, "{left} .. {right}");
        // Above the anchor: every cell ends at least 8 px - the descent above it.
        assert!(chars.iter().all(|(o, _)| o[1] + (f.cell[1] as f32) < 0.0));
    }

    #[test]
    fn overlapping_labels_are_spread_apart() {
        let a = Some([0.0, 0.0, 50.0, 10.0]);
        // The same box twice: the second moves up by its height and 2 px; a third goes down.
        assert_eq!(spread(&[a, a, a]), vec![0.0, -12.0, 12.0]);
        // Clear boxes and off-screen labels stay.
        assert_eq!(spread(&[a, Some([60.0, 0.0, 90.0, 10.0]), None, a]), vec![0.0, 0.0, 0.0, -12.0]);
    }

    #[test]
    fn lines_stack_and_proportional_widths_differ() {
        let f = label_font();
        let two = laid_out("ab\ncd");
        assert_eq!(two.len(), 4);
        assert_eq!(two[2].0[1] - two[0].0[1], f.line_height);
        assert_eq!(two[0].0[0], two[2].0[0]);
        let width = |s: &str| pen_positions(f, s, |_, _| {});
        assert!(width("iiii") < width("mmmm"));
        // Unknown characters draw as '?', spaces draw nothing but advance.
        assert_eq!(laid_out("\u{e000}")[0].1, '?');
        assert_eq!(laid_out("a b").len(), 2);
        assert!(width("a b") > width("ab"));
        // At most 16 lines of 200 characters.
        assert_eq!(laid_out(&"x\n".repeat(40)).len(), MAX_LINES);
        assert_eq!(laid_out(&"x".repeat(500)).len(), MAX_LINE_CHARS);
    }
}
