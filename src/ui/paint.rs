//! A lightweight egui painter for offscreen frames: the offscreen canvas of `record --ui` and
//! `nhsim figures` paints with it.
//!
//! [`Painter`] draws tessellated egui output ([`egui::ClippedPrimitive`]s) with one minimal
//! pipeline: vertex positions in points are mapped to NDC, and every fragment is
//! `texture(uv) * vertex colour`, blended premultiplied (`One`, `OneMinusSrcAlpha`). Everything
//! stays in gamma space: egui's textures are kept as `Rgba8Unorm` (their sRGB-encoded,
//! premultiplied bytes as they are) and the target must be a non-sRGB view, so the shader has no
//! `pow` or sRGB conversion at all. That is what makes it cheap on software rasterisers such as
//! lavapipe, where `egui_wgpu`'s per-pixel colour-space conversions dominate a frame.
//!
//! The interactive window keeps `egui_wgpu`; this painter is for offscreen frames only.

use std::collections::HashMap;

use egui::epaint::{ImageDelta, Primitive, TextureId, Vertex};
use egui::{ClippedPrimitive, TextureFilter, TextureOptions, TextureWrapMode, TexturesDelta};

/// Format of the textures holding egui's images (gamma-space, premultiplied bytes as given).
pub const TEXTURE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// Initial size of the vertex and index buffers (bytes); they double when a frame needs more.
const INITIAL_BUFFER_BYTES: u64 = 1 << 20;

const SHADER: &str = r"
struct Locals {
    // Size of the target in points.
    screen_size: vec2<f32>,
    pad: vec2<f32>,
};
@group(0) @binding(0) var<uniform> locals: Locals;
@group(1) @binding(0) var tex: texture_2d<f32>;
@group(1) @binding(1) var samp: sampler;

struct VertexOut {
    @builtin(position) position: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) color: vec4<f32>,
};

@vertex
fn vs_main(@location(0) pos: vec2<f32>, @location(1) uv: vec2<f32>, @location(2) color: vec4<f32>) -> VertexOut {
    var out: VertexOut;
    out.position = vec4<f32>(
        2.0 * pos.x / locals.screen_size.x - 1.0,
        1.0 - 2.0 * pos.y / locals.screen_size.y,
        0.0,
        1.0,
    );
    out.uv = uv;
    out.color = color;
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    return in.color * textureSample(tex, samp, in.uv);
}
";

/// The size of the target a [`Painter`] paints into.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Screen {
    /// Width and height in pixels.
    pub size_px: [u32; 2],
    /// Pixels per egui point.
    pub pixels_per_point: f32,
}

/// One egui texture on the GPU.
struct Texture {
    texture: wgpu::Texture,
    bind_group: wgpu::BindGroup,
    options: TextureOptions,
}

/// A GPU buffer reused across frames that grows (doubling) when a frame needs more.
struct GrowBuffer {
    buffer: wgpu::Buffer,
    usage: wgpu::BufferUsages,
    label: &'static str,
}

impl GrowBuffer {
    fn new(device: &wgpu::Device, label: &'static str, usage: wgpu::BufferUsages) -> Self {
        let usage = usage | wgpu::BufferUsages::COPY_DST;
        let buffer = Self::make(device, label, usage, INITIAL_BUFFER_BYTES);
        GrowBuffer { buffer, usage, label }
    }

    fn make(device: &wgpu::Device, label: &str, usage: wgpu::BufferUsages, size: u64) -> wgpu::Buffer {
        device.create_buffer(&wgpu::BufferDescriptor { label: Some(label), size, usage, mapped_at_creation: false })
    }

    /// Uploads `bytes` at offset 0, growing the buffer first when it is too small.
    fn write(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, bytes: &[u8]) {
        let need = (bytes.len() as u64).next_multiple_of(wgpu::COPY_BUFFER_ALIGNMENT);
        if need > self.buffer.size() {
            let size = need.next_power_of_two().max(INITIAL_BUFFER_BYTES);
            self.buffer = Self::make(device, self.label, self.usage, size);
        }
        if bytes.len() as u64 == need {
            queue.write_buffer(&self.buffer, 0, bytes);
        } else {
            // write_buffer wants a multiple of 4 bytes: pad the tail.
            let mut padded = bytes.to_vec();
            padded.resize(need as usize, 0);
            queue.write_buffer(&self.buffer, 0, &padded);
        }
    }
}

/// One draw call: a mesh's index range, its base vertex, texture and scissor rectangle.
struct Draw {
    indices: std::ops::Range<u32>,
    base_vertex: i32,
    texture: TextureId,
    scissor: [u32; 4],
}

/// Paints egui's tessellated output into a non-sRGB colour target, all in gamma space.
pub struct Painter {
    pipeline: wgpu::RenderPipeline,
    texture_layout: wgpu::BindGroupLayout,
    locals: wgpu::Buffer,
    locals_group: wgpu::BindGroup,
    textures: HashMap<TextureId, Texture>,
    samplers: Vec<(TextureOptions, wgpu::Sampler)>,
    vertex_buffer: GrowBuffer,
    index_buffer: GrowBuffer,
    vertices: Vec<Vertex>,
    indices: Vec<u32>,
    draws: Vec<Draw>,
}

impl Painter {
    /// Builds the pipeline for colour targets of `format` (use a non-sRGB format such as
    /// `Rgba8Unorm`: egui's colours are blended as the sRGB-encoded bytes they are).
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Painter {
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("nhsim egui paint"),
            source: wgpu::ShaderSource::Wgsl(SHADER.into()),
        });
        let locals_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("nhsim egui paint locals"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let texture_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("nhsim egui paint texture"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
            ],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("nhsim egui paint"),
            bind_group_layouts: &[Some(&locals_layout), Some(&texture_layout)],
            immediate_size: 0,
        });
        let vertex_layout = wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<Vertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &[
                wgpu::VertexAttribute {
                    format: wgpu::VertexFormat::Float32x2,
                    offset: std::mem::offset_of!(Vertex, pos) as u64,
                    shader_location: 0,
                },
                wgpu::VertexAttribute {
                    format: wgpu::VertexFormat::Float32x2,
                    offset: std::mem::offset_of!(Vertex, uv) as u64,
                    shader_location: 1,
                },
                wgpu::VertexAttribute {
                    format: wgpu::VertexFormat::Unorm8x4,
                    offset: std::mem::offset_of!(Vertex, color) as u64,
                    shader_location: 2,
                },
            ],
        };
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("nhsim egui paint"),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(vertex_layout)],
            },
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::TriangleList,
                cull_mode: None,
                ..Default::default()
            },
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &shader,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format,
                    blend: Some(wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING),
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        let locals = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("nhsim egui paint locals"),
            size: 16,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let locals_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("nhsim egui paint locals"),
            layout: &locals_layout,
            entries: &[wgpu::BindGroupEntry { binding: 0, resource: locals.as_entire_binding() }],
        });
        Painter {
            pipeline,
            texture_layout,
            locals,
            locals_group,
            textures: HashMap::new(),
            samplers: Vec::new(),
            vertex_buffer: GrowBuffer::new(device, "nhsim egui paint vertices", wgpu::BufferUsages::VERTEX),
            index_buffer: GrowBuffer::new(device, "nhsim egui paint indices", wgpu::BufferUsages::INDEX),
            vertices: Vec::new(),
            indices: Vec::new(),
            draws: Vec::new(),
        }
    }

    /// Number of egui textures currently held on the GPU.
    pub fn texture_count(&self) -> usize {
        self.textures.len()
    }

    /// Applies the `set` half of `delta` (new textures, whole replacements and partial updates);
    /// call before [`Painter::paint`]. Malformed or out-of-range updates are skipped.
    pub fn set_textures(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, delta: &TexturesDelta) {
        for (&id, images) in &delta.set {
            for image in images {
                self.set_texture(device, queue, id, image);
            }
        }
    }

    /// Applies the `free` half of `delta`; call after [`Painter::paint`].
    pub fn free_textures(&mut self, delta: &TexturesDelta) {
        for id in &delta.free {
            self.textures.remove(id);
        }
    }

    fn set_texture(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, id: TextureId, delta: &ImageDelta) {
        let egui::ImageData::Color(image) = &delta.image;
        let [w, h] = image.size;
        if w == 0 || h == 0 || image.pixels.len() != w * h {
            return;
        }
        let (Ok(w), Ok(h)) = (u32::try_from(w), u32::try_from(h)) else {
            return;
        };
        let bytes: &[u8] = bytemuck::cast_slice(&image.pixels);
        let extent = wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 };
        let origin = match delta.pos {
            Some([x, y]) => {
                // A patch of an existing texture: it must fit inside.
                let Some(tex) = self.textures.get(&id) else { return };
                let (Ok(x), Ok(y)) = (u32::try_from(x), u32::try_from(y)) else { return };
                let size = tex.texture.size();
                if x.checked_add(w).is_none_or(|r| r > size.width) || y.checked_add(h).is_none_or(|b| b > size.height) {
                    return;
                }
                wgpu::Origin3d { x, y, z: 0 }
            }
            None => {
                let max = device.limits().max_texture_dimension_2d;
                if w > max || h > max {
                    return;
                }
                let reuse = self.textures.get(&id).is_some_and(|t| {
                    let s = t.texture.size();
                    s.width == w && s.height == h && t.options == delta.options
                });
                if !reuse {
                    let texture = device.create_texture(&wgpu::TextureDescriptor {
                        label: Some("nhsim egui texture"),
                        size: extent,
                        mip_level_count: 1,
                        sample_count: 1,
                        dimension: wgpu::TextureDimension::D2,
                        format: TEXTURE_FORMAT,
                        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                        view_formats: &[],
                    });
                    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
                    let sampler = self.sampler(device, delta.options);
                    let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                        label: Some("nhsim egui texture"),
                        layout: &self.texture_layout,
                        entries: &[
                            wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::TextureView(&view) },
                            wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::Sampler(&sampler) },
                        ],
                    });
                    self.textures.insert(id, Texture { texture, bind_group, options: delta.options });
                }
                wgpu::Origin3d::ZERO
            }
        };
        let Some(tex) = self.textures.get(&id) else { return };
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &tex.texture,
                mip_level: 0,
                origin,
                aspect: wgpu::TextureAspect::All,
            },
            bytes,
            wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(4 * w), rows_per_image: Some(h) },
            extent,
        );
    }

    /// The sampler for `options` (created once per distinct options).
    fn sampler(&mut self, device: &wgpu::Device, options: TextureOptions) -> wgpu::Sampler {
        if let Some((_, s)) = self.samplers.iter().find(|(o, _)| *o == options) {
            return s.clone();
        }
        let filter = |f: TextureFilter| match f {
            TextureFilter::Nearest => wgpu::FilterMode::Nearest,
            TextureFilter::Linear => wgpu::FilterMode::Linear,
        };
        let address = match options.wrap_mode {
            TextureWrapMode::ClampToEdge => wgpu::AddressMode::ClampToEdge,
            TextureWrapMode::Repeat => wgpu::AddressMode::Repeat,
            TextureWrapMode::MirroredRepeat => wgpu::AddressMode::MirrorRepeat,
        };
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("nhsim egui sampler"),
            address_mode_u: address,
            address_mode_v: address,
            mag_filter: filter(options.magnification),
            min_filter: filter(options.minification),
            ..Default::default()
        });
        self.samplers.push((options, sampler.clone()));
        sampler
    }

    /// Records the drawing of `prims` into `target` (loaded, not cleared), a view of a
    /// non-sRGB texture of `screen`'s size. Meshes whose texture is unknown, paint
    /// callbacks and primitives clipped away entirely are skipped.
    pub fn paint(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        screen: Screen,
        prims: &[ClippedPrimitive],
    ) {
        let Screen { size_px, pixels_per_point } = screen;
        let ppp = if pixels_per_point.is_finite() && pixels_per_point > 0.0 { pixels_per_point } else { 1.0 };
        let [width, height] = size_px;
        if width == 0 || height == 0 {
            return;
        }
        self.vertices.clear();
        self.indices.clear();
        self.draws.clear();
        for prim in prims {
            let Primitive::Mesh(mesh) = &prim.primitive else { continue };
            if mesh.indices.is_empty() || !self.textures.contains_key(&mesh.texture_id) {
                continue;
            }
            let Some(scissor) = scissor_px(prim.clip_rect, ppp, size_px) else { continue };
            let (Ok(base_vertex), Ok(first), Ok(count)) = (
                i32::try_from(self.vertices.len()),
                u32::try_from(self.indices.len()),
                u32::try_from(mesh.indices.len()),
            ) else {
                break;
            };
            let Some(end) = first.checked_add(count) else { break };
            self.vertices.extend_from_slice(&mesh.vertices);
            self.indices.extend_from_slice(&mesh.indices);
            self.draws.push(Draw { indices: first..end, base_vertex, texture: mesh.texture_id, scissor });
        }
        if self.draws.is_empty() {
            return;
        }
        let locals = [width as f32 / ppp, height as f32 / ppp, 0.0, 0.0];
        queue.write_buffer(&self.locals, 0, bytemuck::cast_slice(&locals));
        self.vertex_buffer.write(device, queue, bytemuck::cast_slice(&self.vertices));
        self.index_buffer.write(device, queue, bytemuck::cast_slice(&self.indices));

        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("nhsim egui paint"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target,
                resolve_target: None,
                depth_slice: None,
                ops: wgpu::Operations { load: wgpu::LoadOp::Load, store: wgpu::StoreOp::Store },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.locals_group, &[]);
        pass.set_vertex_buffer(0, self.vertex_buffer.buffer.slice(..));
        pass.set_index_buffer(self.index_buffer.buffer.slice(..), wgpu::IndexFormat::Uint32);
        let mut bound: Option<TextureId> = None;
        for d in &self.draws {
            let Some(tex) = self.textures.get(&d.texture) else { continue };
            if bound != Some(d.texture) {
                pass.set_bind_group(1, &tex.bind_group, &[]);
                bound = Some(d.texture);
            }
            let [x, y, w, h] = d.scissor;
            pass.set_scissor_rect(x, y, w, h);
            pass.draw_indexed(d.indices.clone(), d.base_vertex, 0..1);
        }
    }
}

/// The scissor rectangle `[x, y, w, h]` in pixels of `clip` (points), clamped to a target
/// `size_px` in size; `None` when nothing of it is inside.
pub fn scissor_px(clip: egui::Rect, pixels_per_point: f32, size_px: [u32; 2]) -> Option<[u32; 4]> {
    let [sw, sh] = size_px.map(|s| s as f32);
    // Rounded to whole pixels as egui_wgpu does.
    // `max`/`min` rather than `clamp`: they drop NaN instead of propagating it or panicking.
    let x0 = (clip.min.x * pixels_per_point).round().max(0.0).min(sw);
    let y0 = (clip.min.y * pixels_per_point).round().max(0.0).min(sh);
    let x1 = (clip.max.x * pixels_per_point).round().max(x0).min(sw);
    let y1 = (clip.max.y * pixels_per_point).round().max(y0).min(sh);
    let (x0, y0, x1, y1) = (x0 as u32, y0 as u32, x1 as u32, y1 as u32);
    (x1 > x0 && y1 > y0).then(|| [x0, y0, x1 - x0, y1 - y0])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scissor_is_clamped_to_the_target() {
        let r = egui::Rect::from_min_max(egui::pos2(-10.0, 5.0), egui::pos2(2000.0, 30.4));
        assert_eq!(scissor_px(r, 1.0, [1280, 720]), Some([0, 5, 1280, 25]));
        assert_eq!(scissor_px(r, 2.0, [1280, 720]), Some([0, 10, 1280, 51]));
        let outside = egui::Rect::from_min_max(egui::pos2(1300.0, 0.0), egui::pos2(1400.0, 10.0));
        assert_eq!(scissor_px(outside, 1.0, [1280, 720]), None);
        assert_eq!(scissor_px(egui::Rect::NOTHING, 1.0, [1280, 720]), None);
        assert_eq!(scissor_px(egui::Rect::EVERYTHING, 1.0, [1280, 720]), Some([0, 0, 1280, 720]));
        let nan = egui::Rect::from_min_max(egui::pos2(f32::NAN, 0.0), egui::pos2(10.0, 10.0));
        assert_eq!(scissor_px(nan, 1.0, [1280, 720]), Some([0, 0, 10, 10]));
    }

    /// Paints a half-transparent red rectangle (clipped) over grey and reads the pixels back.
    #[test]
    fn paints_premultiplied_colours_in_gamma_space_inside_the_clip() {
        let gpu = crate::render::Gpu::headless_for_tests();
        let (device, queue) = (&gpu.device, &gpu.queue);
        let size = [64u32, 32];
        let format = wgpu::TextureFormat::Rgba8Unorm;
        let target = device.create_texture(&wgpu::TextureDescriptor {
            label: None,
            size: wgpu::Extent3d { width: size[0], height: size[1], depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let view = target.create_view(&wgpu::TextureViewDescriptor::default());
        let mut painter = Painter::new(device, format);
        // The font atlas as egui sends it: a full image, then a partial update.
        let mut delta = TexturesDelta::default();
        let white = egui::ColorImage::new([4, 4], vec![egui::Color32::WHITE; 16]);
        let patch = egui::ColorImage::new([2, 1], vec![egui::Color32::WHITE; 2]);
        delta.set.insert(TextureId::default(), [ImageDelta::full(white, TextureOptions::LINEAR)].into_iter().collect());
        painter.set_textures(device, queue, &delta);
        delta.set.clear();
        let partial = ImageDelta::partial([1, 1], patch, TextureOptions::LINEAR);
        delta.set.insert(TextureId::default(), [partial].into_iter().collect());
        painter.set_textures(device, queue, &delta);
        delta.set.clear();
        assert_eq!(painter.texture_count(), 1);

        let mut mesh = egui::Mesh::default();
        let rect = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(64.0, 32.0));
        mesh.add_colored_rect(rect, egui::Color32::from_rgba_unmultiplied(255, 0, 0, 128));
        let clip = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(32.0, 100.0));
        let prims = [ClippedPrimitive { clip_rect: clip, primitive: Primitive::Mesh(mesh) }];
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
        {
            let _clear = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: None,
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &view,
                    resolve_target: None,
                    depth_slice: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color { r: 0.5, g: 0.5, b: 0.5, a: 1.0 }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
        }
        let screen = Screen { size_px: size, pixels_per_point: 1.0 };
        painter.paint(device, queue, &mut encoder, &view, screen, &prims);
        let row = 256u32;
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: None,
            size: u64::from(row * size[1]),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        encoder.copy_texture_to_buffer(
            target.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(row), rows_per_image: None },
            },
            target.size(),
        );
        queue.submit(Some(encoder.finish()));
        buffer.map_async(wgpu::MapMode::Read, .., |r| r.unwrap());
        device.poll(wgpu::PollType::wait_indefinitely()).unwrap();
        let bytes = buffer.get_mapped_range(..).unwrap();
        let px = |x: usize, y: usize| -> [u8; 4] {
            let i = y * row as usize + 4 * x;
            [bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]
        };
        // Inside the clip: 128 + 128 * (1 - 128/255) ≈ 192 red, 64 green/blue (gamma-space blend).
        let inside = px(10, 10);
        assert!((i32::from(inside[0]) - 192).abs() <= 2 && (i32::from(inside[1]) - 64).abs() <= 2, "{inside:?}");
        // Outside the clip: the clear colour, untouched.
        assert_eq!(px(40, 10)[..3], [128, 128, 128], "{:?}", px(40, 10));
    }
}
