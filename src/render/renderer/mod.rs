//! The renderer: one [`Renderer`] holds the frame's shared state (uniform, bind group, quad
//! indices, the mesh instance buffer, the sky) and one layer per kind of primitive, each with a
//! prepare step (expand the [`DrawList`] on the CPU, upload) and a draw step:
//!
//! - [`surfaces`]: ground, height fields, triangle meshes, translucent ones;
//! - [`glyphs`]: instanced primitive meshes, the dart and one-triangle levels of detail, the batch;
//! - [`lines`]: screen-space polylines, hairlines, the merging of sub-pixel runs;
//! - [`text`]: labels from the font atlas.
//!
//! [`Renderer::encode`] runs the prepare steps, then draws in one pass: sky, opaque surfaces,
//! glyphs, translucent surfaces, lines, labels.

mod buffers;
mod color;
mod glyphs;
mod lines;
mod pipeline;
mod style;
mod surfaces;
mod text;

use bytemuck::{Pod, Zeroable};
use glam::DVec3;
use wgpu::util::DeviceExt;

pub use glyphs::DART_BATCH_MIN;
pub use style::Style;

use super::camera::Camera;
use super::font::label_font;
use super::target::Target;
use crate::sim::draw::{DrawList, Environment, WorldFrame};
use buffers::GrowBuffer;
use color::lin;
use glyphs::GlyphLayer;
use lines::LineLayer;
use pipeline::{PipelineFactory, PipelineSpec};
use surfaces::SurfaceLayer;
use text::{Atlas, TextLayer};

/// The per-frame uniform block (matches `Frame` in `shaders/common.wgsl`).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct FrameUniform {
    view_proj: [[f32; 4]; 4],
    eye: [f32; 4],
    light: [f32; 4],
    fog: [f32; 4],
    viewport: [f32; 4],
    params: [f32; 4],
    sky_top: [f32; 4],
    sky_bottom: [f32; 4],
    grid: [f32; 4],
}

/// One instance of a primitive mesh: rotation, translation, scale, linear colour (64 bytes).
/// Glyph parts and surfaces share one buffer of them.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct MeshInstance {
    rot: [f32; 4],
    pos: [f32; 4],
    scale: [f32; 4],
    color: [f32; 4],
}

/// What the layers need to know about the frame being drawn.
struct FrameView {
    /// False when the caller's camera was unusable: only the background is drawn.
    valid: bool,
    /// The camera (the default one when the caller's was invalid).
    camera: Camera,
    /// The render origin (the camera target): instance positions are relative to it.
    origin: DVec3,
    /// Viewport width (pixels).
    width: f64,
    /// Viewport height (pixels).
    height: f64,
    /// The draw list's world frame.
    frame: WorldFrame,
}

impl FrameView {
    /// The view of `camera` into `target` for `list`.
    fn new(camera: &Camera, target: &Target, list: &DrawList) -> FrameView {
        let valid = camera.is_valid();
        let camera = if valid { *camera } else { Camera::default() };
        FrameView {
            valid,
            camera,
            origin: camera.target,
            width: f64::from(target.width),
            height: f64::from(target.height),
            frame: list.frame,
        }
    }
}

/// A point with w for the GPU.
#[inline]
fn v4(v: DVec3, w: f64) -> [f32; 4] {
    [v.x as f32, v.y as f32, v.z as f32, w as f32]
}

/// True for a usable size parameter.
#[inline]
fn positive(x: f64) -> bool {
    x.is_finite() && x > 0.0
}

/// Height of the horizon in NDC: the camera looks down by `pitch` and has no roll.
fn horizon(camera: &Camera) -> f64 {
    (camera.pitch.tan() / (camera.fov_y * 0.5).tan()).clamp(-2.0, 2.0)
}

impl FrameUniform {
    /// The uniform of one frame in `style`.
    fn new(st: &Style, view: &FrameView) -> FrameUniform {
        let (camera, origin, w, h) = (&view.camera, view.origin, view.width, view.height);
        let light = st.light_dir_in_world.normalize_or(DVec3::Z);
        let eye = camera.eye() - origin;
        let period = (st.dash_px * camera.world_per_pixel(h) * st.pixel_scale).max(1e-12);
        let grid = lin(st.grid_color);
        FrameUniform {
            view_proj: camera.view_proj_relative(w / h, origin).as_mat4().to_cols_array_2d(),
            eye: v4(eye, 0.0),
            light: v4(light, st.ambient.clamp(0.0, 1.0)),
            fog: {
                let c = lin(st.fog_color);
                let d = if st.fog_density.is_finite() { st.fog_density.max(0.0) } else { 0.0 };
                [c[0], c[1], c[2], d as f32]
            },
            viewport: [w as f32, h as f32, (1.0 / w) as f32, (1.0 / h) as f32],
            params: [
                period as f32,
                horizon(camera) as f32,
                0.002,
                if positive(st.pixel_scale) { st.pixel_scale as f32 } else { 1.0 },
            ],
            sky_top: lin(st.background_top),
            sky_bottom: lin(st.background_bottom),
            grid: [grid[0], grid[1], grid[2], st.grid_strength.clamp(0.0, 1.0) as f32],
        }
    }
}

/// Draws [`DrawList`]s into [`Target`]s. Holds pipelines, the font atlas and GPU buffers that are
/// reused from frame to frame. Call [`Renderer::encode`] at most once per queue submission.
pub struct Renderer {
    /// The look (background, light, fog, grid); change it between frames.
    pub style: Style,
    /// At least this many opaque aircraft darts in a frame are transformed on the CPU and drawn
    /// as one batch instead of as instances (same pixels; far cheaper on software rasterisers).
    pub dart_batch_min: usize,
    bind_group: wgpu::BindGroup,
    uniform: wgpu::Buffer,
    sky: wgpu::RenderPipeline,
    /// Indices of one quad of four vertices (sky, line segments, characters).
    quad: wgpu::Buffer,
    /// Glyph and surface instances of this frame.
    mesh_instances: GrowBuffer,
    scratch_mesh: Vec<MeshInstance>,
    surfaces: SurfaceLayer,
    glyphs: GlyphLayer,
    lines: LineLayer,
    text: TextLayer,
}

impl Renderer {
    /// Builds pipelines for colour targets of `format` (use [`super::COLOR_FORMAT`] for a
    /// [`Target`]; a non-sRGB format gets sRGB encoding in the shaders), meshes and the font atlas.
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Renderer {
        let bgl = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("nhsim frame"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: false },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
            ],
        });
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("nhsim frame uniform"),
            size: std::mem::size_of::<FrameUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let font = label_font();
        let atlas = Atlas::new(device, font);
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("nhsim frame"),
            layout: &bgl,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: uniform.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(&atlas.view) },
            ],
        });
        let factory = PipelineFactory::new(device, format, &bgl, &text::shader_prefix(font));
        // The background gradient is drawn first, without depth (cheapest on software rasterisers).
        let sky = factory.build(PipelineSpec::new("nhsim sky", &factory.shaders.sky, "vs_sky", "fs_sky", &[]));
        // Four vertices per quad, indexed, so that each corner is shaded once.
        let quad = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("nhsim quad indices"),
            contents: bytemuck::cast_slice(&[0u16, 1, 3, 0, 3, 2, 0, 0]),
            usage: wgpu::BufferUsages::INDEX,
        });
        Renderer {
            style: Style::default(),
            dart_batch_min: DART_BATCH_MIN,
            bind_group,
            uniform,
            sky,
            quad,
            mesh_instances: GrowBuffer::new(device, "nhsim mesh instances", wgpu::BufferUsages::VERTEX),
            scratch_mesh: Vec::new(),
            surfaces: SurfaceLayer::new(&factory),
            glyphs: GlyphLayer::new(&factory),
            lines: LineLayer::new(&factory),
            text: TextLayer::new(&factory, font, atlas),
        }
    }

    /// Number of polyline segments the last frame drew (after merging sub-pixel runs).
    pub fn line_segments(&self) -> usize {
        self.lines.segments()
    }

    /// Clears `target`, draws `list` seen by `camera`, and submits.
    pub fn render(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        target: &Target,
        list: &DrawList,
        camera: &Camera,
    ) {
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("nhsim frame") });
        self.encode(device, queue, &mut encoder, target, list, camera);
        queue.submit(Some(encoder.finish()));
    }

    /// Like [`Renderer::render`] into the caller's encoder (buffers are written through `queue`
    /// and take effect at the next submission, so encode at most once per submission).
    pub fn encode(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        target: &Target,
        list: &DrawList,
        camera: &Camera,
    ) {
        // The list's environment overrides the look for this frame only.
        let saved = match list.environment {
            Environment::Air => None,
            Environment::Underwater { depth } => {
                let water = style::underwater_style(&self.style, depth);
                Some(std::mem::replace(&mut self.style, water))
            }
        };
        self.encode_styled(device, queue, encoder, target, list, camera);
        if let Some(style) = saved {
            self.style = style;
        }
    }

    /// [`Renderer::encode`] in the current style: every layer's prepare step, then one pass.
    fn encode_styled(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        target: &Target,
        list: &DrawList,
        camera: &Camera,
    ) {
        let view = FrameView::new(camera, target, list);
        self.text.upload_atlas(queue);
        self.surfaces.update(device, list, view.frame);
        self.glyphs.clear();
        self.lines.clear();
        self.text.clear();
        if view.valid {
            self.glyphs.expand(list, &view, self.style.wheel_color);
            self.lines.expand(list, &view, &self.style);
            self.text.expand(list, &view);
        }
        // Glyph instances by primitive, then one instance per surface.
        self.scratch_mesh.clear();
        self.glyphs.prepare(device, queue, self.dart_batch_min, &mut self.scratch_mesh);
        self.surfaces.prepare(&view, &mut self.scratch_mesh);

        queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&FrameUniform::new(&self.style, &view)));
        self.mesh_instances.write(device, queue, bytemuck::cast_slice(&self.scratch_mesh));
        self.lines.upload(device, queue);
        self.text.upload(device, queue);

        let mut pass = self.begin_pass(encoder, target);
        pass.set_bind_group(0, &self.bind_group, &[]);
        self.draw_sky(&mut pass, &view.camera);
        let instances = &self.mesh_instances.buffer;
        self.surfaces.draw_opaque(&mut pass, instances);
        self.glyphs.draw(&mut pass, instances);
        self.surfaces.draw_translucent(&mut pass, instances);
        self.lines.draw(&mut pass, &self.quad);
        self.text.draw(&mut pass, &self.quad);
    }

    /// Starts the frame's one pass: colour cleared to the bottom background colour, depth to 0
    /// (reversed-Z: infinitely far).
    fn begin_pass<'e>(&self, encoder: &'e mut wgpu::CommandEncoder, target: &Target) -> wgpu::RenderPass<'e> {
        let bottom = lin(self.style.background_bottom);
        encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("nhsim frame"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &target.color_view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color {
                        r: f64::from(bottom[0]),
                        g: f64::from(bottom[1]),
                        b: f64::from(bottom[2]),
                        a: 1.0,
                    }),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &target.depth_view,
                depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(0.0), store: wgpu::StoreOp::Store }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        })
    }

    /// The background gradient: one full-screen quad, left out when the background is flat (the
    /// clear colour alone) or the ground covers the view.
    fn draw_sky(&self, pass: &mut wgpu::RenderPass<'_>, camera: &Camera) {
        if self.style.background_top != self.style.background_bottom && horizon(camera) < 1.0 {
            pass.set_pipeline(&self.sky);
            pass.set_index_buffer(self.quad.slice(..), wgpu::IndexFormat::Uint16);
            pass.draw_indexed(0..6, 0, 0..1);
        }
    }
}

#[cfg(test)]
mod tests {
    use glam::DQuat;

    use super::*;

    #[test]
    fn z_down_display_is_a_proper_rotation() {
        let q = DQuat::from_euler(glam::EulerRot::ZYX, 0.7, 0.3, -0.2);
        let d = WorldFrame::ZDown;
        let f = d.display_rot(q);
        let v = DVec3::new(0.3, -1.2, 0.8);
        // D R D⁻¹ (D v) == R' (D v), and D keeps handedness (det +1).
        assert!((d.display(q * v) - f * d.display(v)).length() < 1e-12);
        let (x, y, z) = (d.display(DVec3::X), d.display(DVec3::Y), d.display(DVec3::Z));
        assert!((x.cross(y) - z).length() < 1e-12);
    }
}
