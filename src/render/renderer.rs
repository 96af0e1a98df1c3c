//! The renderer: pipelines, reusable GPU buffers, and the expansion of a
//! [`DrawList`] into instances.

use bytemuck::{Pod, Zeroable};
use glam::{DQuat, DVec3};
use wgpu::util::DeviceExt;

use super::camera::Camera;
use super::font;
use super::mesh::{self, MeshData, Prim, Vertex, PRIM_COUNT};
use super::target::{Target, DEPTH_FORMAT};
use crate::sim::draw::{DrawList, Environment, GlyphKind, Rgba, Surface, WorldFrame};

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
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct MeshInstance {
    rot: [f32; 4],
    pos: [f32; 4],
    scale: [f32; 4],
    color: [f32; 4],
}

/// One polyline segment: endpoints with arc lengths, linear colour, width and dash flag.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct LineInstance {
    p0: [f32; 4],
    p1: [f32; 4],
    color: [f32; 4],
    params: [f32; 4],
}

/// One vertex of the batched darts: position relative to the render origin (w: tint), normal,
/// linear colour.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct BatchVertex {
    pos: [f32; 4],
    normal: [f32; 4],
    color: [f32; 4],
}

/// Bytes per [`BatchVertex`].
const BATCH_STRIDE: u64 = std::mem::size_of::<BatchVertex>() as u64;

/// Polylines holding at least this many points in all are expanded on two threads.
const LINE_THREAD_POINTS: usize = 50_000;

/// Default of [`Renderer::dart_batch_min`].
pub const DART_BATCH_MIN: usize = 256;

/// One vertex of a hairline (native 1-px line list): position relative to the render origin,
/// linear colour.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct HairVertex {
    pos: [f32; 4],
    color: [f32; 4],
}

/// One label character: anchor, cell offset and atlas texel, colours.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct TextInstance {
    anchor: [f32; 4],
    offset: [f32; 4],
    color: [f32; 4],
    halo: [f32; 4],
}

/// Look of a frame. Colours are sRGB like the draw list's.
#[derive(Debug, Clone, PartialEq)]
pub struct Style {
    /// Background colour at the top of the viewport.
    pub background_top: Rgba,
    /// Background colour at the bottom of the viewport.
    pub background_bottom: Rgba,
    /// Direction towards the directional light (world, display z up); normalised when used.
    pub light_dir_in_world: DVec3,
    /// Ambient fraction of the lighting, 0..1 (1 = flat colours).
    pub ambient: f64,
    /// Fog colour (what far things fade into).
    pub fog_color: Rgba,
    /// Fog density per world unit (exponential; 0 = no fog). For underwater scenes.
    pub fog_density: f64,
    /// Colour of the ground grid lines.
    pub grid_color: Rgba,
    /// Strength of the grid lines, 0..1.
    pub grid_strength: f64,
    /// Colour of wheels, tyres and lower legs.
    pub wheel_color: Rgba,
    /// Draw the world x (red), y (green) and z (blue) axes on the ground.
    pub show_axes: bool,
    /// Scale of line widths and label text (HiDPI: pixels per point); text uses its rounding.
    pub pixel_scale: f64,
    /// Dash period of dashed lines, in pixels at the camera target's distance.
    pub dash_px: f64,
}

impl Default for Style {
    fn default() -> Self {
        Style {
            background_top: [0.72, 0.79, 0.88, 1.0],
            background_bottom: [0.94, 0.95, 0.96, 1.0],
            light_dir_in_world: DVec3::new(-0.3, -0.5, 0.81),
            ambient: 0.5,
            fog_color: [0.94, 0.95, 0.96, 1.0],
            fog_density: 0.0,
            grid_color: [0.42, 0.45, 0.5, 1.0],
            grid_strength: 0.55,
            wheel_color: [0.13, 0.13, 0.14, 1.0],
            show_axes: true,
            pixel_scale: 1.0,
            dash_px: 14.0,
        }
    }
}

/// A GPU buffer that is reused across frames and grows to the next power of two when needed.
struct GrowBuffer {
    buffer: wgpu::Buffer,
    capacity: u64,
    usage: wgpu::BufferUsages,
    label: &'static str,
}

impl GrowBuffer {
    fn new(device: &wgpu::Device, label: &'static str, usage: wgpu::BufferUsages) -> GrowBuffer {
        let capacity = 16 * 1024;
        GrowBuffer { buffer: Self::make(device, label, usage, capacity), capacity, usage, label }
    }

    fn make(device: &wgpu::Device, label: &str, usage: wgpu::BufferUsages, size: u64) -> wgpu::Buffer {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size,
            usage: usage | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    }

    /// Uploads `bytes` at offset 0, growing first when they do not fit.
    fn write(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, bytes: &[u8]) {
        let need = bytes.len() as u64;
        if need > self.capacity {
            self.capacity = need.next_power_of_two();
            self.buffer = Self::make(device, self.label, self.usage, self.capacity);
        }
        if need > 0 {
            queue.write_buffer(&self.buffer, 0, bytes);
        }
    }
}

/// Vertex and index buffers of one mesh.
struct GpuMesh {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
}

impl GpuMesh {
    /// Uploads a mesh; `None` when it has no triangles.
    fn new(device: &wgpu::Device, label: &str, m: &MeshData) -> Option<GpuMesh> {
        if m.indices.is_empty() || m.vertices.is_empty() {
            return None;
        }
        Some(GpuMesh {
            vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: bytemuck::cast_slice(&m.vertices),
                usage: wgpu::BufferUsages::VERTEX,
            }),
            indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: bytemuck::cast_slice(&m.indices),
                usage: wgpu::BufferUsages::INDEX,
            }),
            index_count: m.indices.len() as u32,
        })
    }
}

/// A surface's GPU mesh, kept until the surface changes.
struct CachedSurface {
    source: Surface,
    frame: WorldFrame,
    mesh: Option<(GpuMesh, DVec3, [f32; 4])>,
}

/// Draws [`DrawList`]s into [`Target`]s. Holds pipelines, the font atlas and GPU buffers that are
/// reused from frame to frame. Call [`Renderer::encode`] at most once per queue submission.
pub struct Renderer {
    /// The look (background, light, fog, grid); change it between frames.
    pub style: Style,
    /// At least this many opaque aircraft darts in a frame are transformed on the CPU and drawn
    /// as one batch instead of as instances (same pixels; far cheaper on software rasterisers).
    pub dart_batch_min: usize,
    atlas: wgpu::Texture,
    atlas_uploaded: bool,
    bind_group: wgpu::BindGroup,
    uniform: wgpu::Buffer,
    sky: wgpu::RenderPipeline,
    mesh: wgpu::RenderPipeline,
    mesh_blend: wgpu::RenderPipeline,
    surface: wgpu::RenderPipeline,
    /// Translucent surfaces (sea surface): blended, depth-tested, no depth write, drawn last.
    surface_blend: wgpu::RenderPipeline,
    /// The ground plane seen from above: drawn first, without depth test or write.
    ground: wgpu::RenderPipeline,
    /// The ground plane seen from below, with depth.
    ground_depth: wgpu::RenderPipeline,
    line: wgpu::RenderPipeline,
    /// Polylines of width ≤ 1 px that are not dashed, as native 1-px lines: a software
    /// rasteriser sets up a line far more cheaply than the two triangles of a quad (10,000 UAV
    /// trails: ~100 ms a frame as quads).
    hairline: wgpu::RenderPipeline,
    /// Many small darts as one non-instanced draw ([`BatchVertex`]).
    batch: wgpu::RenderPipeline,
    batch_vertices: GrowBuffer,
    /// Indices of `batch_quads` darts (two triangles of four vertices each).
    batch_indices: GrowBuffer,
    batch_quads: u32,
    scratch_batch: Vec<BatchVertex>,
    text: wgpu::RenderPipeline,
    prims: Vec<Option<GpuMesh>>,
    /// Indices of one quad of four vertices (sky, line segments, characters).
    quad: wgpu::Buffer,
    mesh_instances: GrowBuffer,
    line_instances: GrowBuffer,
    hair_vertices: GrowBuffer,
    text_instances: GrowBuffer,
    surfaces: Vec<CachedSurface>,
    scratch_prims: Vec<Vec<MeshInstance>>,
    scratch_mesh: Vec<MeshInstance>,
    scratch_lines: Vec<LineInstance>,
    scratch_hair: Vec<HairVertex>,
    scratch_text: Vec<TextInstance>,
    /// Linear colours of the glyphs' recent sRGB ones.
    colors: LinCache,
}

/// sRGB component → linear.
fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// An sRGB colour → linear (alpha unchanged); non-finite components become 0.
fn lin(c: Rgba) -> [f32; 4] {
    let f = |x: f32| {
        if x.is_finite() {
            x.clamp(0.0, 1.0)
        } else {
            0.0
        }
    };
    [srgb_to_linear(f(c[0])), srgb_to_linear(f(c[1])), srgb_to_linear(f(c[2])), f(c[3])]
}

/// [`lin`] of recently seen colours (a direct-mapped table keyed by the bits): a palette repeated
/// over 10,000 trails or aircraft costs its size in `powf` calls, not three per item.
#[derive(Debug, Clone)]
struct LinCache([([u32; 4], [f32; 4]); 16]);

impl Default for LinCache {
    fn default() -> Self {
        // The key of an all-NaN colour, whose `lin` is all zeros: every entry is already right.
        LinCache([([f32::NAN.to_bits(); 4], [0.0; 4]); 16])
    }
}

impl LinCache {
    fn lin(&mut self, c: Rgba) -> [f32; 4] {
        let key = c.map(f32::to_bits);
        let h = key.iter().fold(0u32, |h, &k| (h ^ k).wrapping_mul(0x9E37_79B1));
        let e = &mut self.0[(h >> 28) as usize];
        if e.0 != key {
            *e = (key, lin(c));
        }
        e.1
    }
}

/// Mixes two sRGB colours.
fn mix(a: Rgba, b: Rgba, t: f32) -> Rgba {
    [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t, a[2] + (b[2] - a[2]) * t, a[3]]
}

/// A point with w for the GPU.
fn v4(v: DVec3, w: f64) -> [f32; 4] {
    [v.x as f32, v.y as f32, v.z as f32, w as f32]
}

/// The style of an underwater scene of seabed depth `depth`: blue water, darker below, fog
/// over a few depths, light from the surface.
fn underwater_style(base: &Style, depth: f64) -> Style {
    let d = if depth.is_finite() && depth > 0.0 { depth } else { 100.0 };
    Style {
        background_top: [0.16, 0.42, 0.58, 1.0],
        background_bottom: [0.02, 0.11, 0.2, 1.0],
        light_dir_in_world: DVec3::new(-0.2, 0.3, 0.93),
        ambient: 0.45,
        fog_color: [0.05, 0.23, 0.35, 1.0],
        // e^{-1} of the colour left after about five seabed depths.
        fog_density: 1.0 / (5.0 * d),
        show_axes: false,
        ..base.clone()
    }
}

/// Adds parts of one glyph: positions relative to the render origin.
struct GlyphParts<'a> {
    out: &'a mut [Vec<MeshInstance>],
    colors: &'a mut LinCache,
    p: DVec3,
    q: DQuat,
    /// Display z of the ground relative to the render origin, when soft shadows are drawn.
    ground_z: Option<f64>,
}

impl GlyphParts<'_> {
    /// A primitive at `offset` (body frame), rotated by `q_part` (body frame), scaled, coloured.
    fn part(&mut self, prim: Prim, offset: DVec3, q_part: DQuat, scale: DVec3, color: Rgba) {
        let q = (self.q * q_part).normalize();
        let pos = self.p + self.q * offset;
        if !(pos.is_finite() && q.is_finite() && scale.is_finite()) {
            return;
        }
        let color = self.colors.lin(color);
        // Translucent instances go to the second half of the table (drawn blended, later).
        let slot = prim as usize + if color[3] < 1.0 { PRIM_COUNT } else { 0 };
        self.out[slot].push(MeshInstance {
            rot: [q.x as f32, q.y as f32, q.z as f32, q.w as f32],
            pos: v4(pos, 0.0),
            scale: v4(scale.max(DVec3::splat(1e-9)), 0.0),
            color,
        });
    }

    /// A soft dark ellipse on the ground under body point `offset` (half axes `a` along the
    /// heading, `b` across): shows where a vehicle is and how high it flies.
    fn shadow(&mut self, offset: DVec3, a: f64, b: f64) {
        let Some(z) = self.ground_z else { return };
        let forward = self.q * DVec3::X;
        let heading = forward.y.atan2(forward.x);
        let mut pos = self.p + self.q * offset;
        pos.z = z + 0.002 * a.max(b);
        let q = DQuat::from_rotation_z(heading);
        if !(pos.is_finite() && heading.is_finite()) {
            return;
        }
        self.out[Prim::Sphere as usize + PRIM_COUNT].push(MeshInstance {
            rot: [q.x as f32, q.y as f32, q.z as f32, q.w as f32],
            pos: v4(pos, 0.0),
            scale: [a as f32, b as f32, 1e-4, 0.0],
            color: [0.0, 0.0, 0.0, 0.2],
        });
    }
}

/// True for a usable size parameter.
fn positive(x: f64) -> bool {
    x.is_finite() && x > 0.0
}

/// What polyline expansion needs from the frame.
struct LineContext {
    /// Render origin (world); instance coordinates are relative to it.
    origin: DVec3,
    /// View-projection for coordinates relative to `origin`.
    view_proj: glam::DMat4,
    /// Half the viewport (pixels).
    half_viewport: glam::DVec2,
    /// Dash period (world units).
    period: f64,
    /// Points closer than this to the last kept one (pixels on screen) are merged.
    min_px: f64,
}

impl LineContext {
    /// Screen position (pixels from the centre) of a display point, if in front of the eye:
    /// `view_proj · (p − origin, 1)` (glam's arithmetic, in its order) with only the rows it needs.
    #[inline]
    fn screen(&self, p: DVec3) -> Option<glam::DVec2> {
        let (m, r) = (&self.view_proj, p - self.origin);
        let row = |k: usize| m.x_axis[k] * r.x + m.y_axis[k] * r.y + m.z_axis[k] * r.z + m.w_axis[k];
        let w = row(3);
        (w > 1e-9).then(|| glam::DVec2::new(row(0), row(1)) / w * self.half_viewport)
    }

    /// The segments of one polyline (points in display coordinates), broken at non-finite
    /// points. Runs of points that stay within `min_px` on screen are merged (long trails cost
    /// what they cover, not what they hold). `emit(a, b, run, advance)`: a segment from a to b,
    /// `run` its arc length along the original points (with `lengths`; otherwise the number of
    /// points since a that moved), `advance` false for the last segment before a break or the end.
    fn merged(
        &self,
        points: impl Iterator<Item = DVec3>,
        lengths: bool,
        mut emit: impl FnMut(DVec3, DVec3, f64, bool),
    ) {
        let min2 = self.min_px * self.min_px;
        // The last kept point, its screen position, and the arc length since it.
        let mut kept: Option<(DVec3, Option<glam::DVec2>)> = None;
        let mut pending: Option<DVec3> = None;
        let mut prev = DVec3::ZERO;
        let mut run = 0.0;
        for p in points {
            if !p.is_finite() {
                if let (Some((a, _)), Some(b)) = (kept, pending) {
                    emit(a, b, run, false);
                }
                kept = None;
                pending = None;
                continue;
            }
            let Some((a, sa)) = kept else {
                kept = Some((p, self.screen(p)));
                prev = p;
                run = 0.0;
                continue;
            };
            let d = p - prev;
            let step = if lengths { d.length() } else { f64::from(u8::from(d != DVec3::ZERO)) };
            if !(d.is_finite() && step.is_finite()) {
                continue;
            }
            run += step;
            prev = p;
            let sp = self.screen(p);
            let near = match (sa, sp) {
                (Some(sa), Some(sp)) => sa.distance_squared(sp) < min2,
                _ => false,
            };
            if near {
                pending = Some(p);
                continue;
            }
            if run > 0.0 {
                emit(a, p, run, true);
            }
            kept = Some((p, sp));
            pending = None;
            run = 0.0;
        }
        if let (Some((a, _)), Some(b)) = (kept, pending) {
            if run > 0.0 {
                emit(a, b, run, false);
            }
        }
    }

    /// Appends the segments of one polyline as [`LineContext::merged`] finds them; arc lengths
    /// follow the original points and are kept modulo the dash period so that dashes stay
    /// precise in f32.
    fn push(
        &self,
        out: &mut Vec<LineInstance>,
        points: impl Iterator<Item = DVec3>,
        color: Rgba,
        width: f32,
        dashed: bool,
    ) {
        let width = if width.is_finite() && width > 0.0 { width.min(64.0) } else { 1.0 };
        let color = lin(color);
        let params = [width, if dashed { 1.0 } else { 0.0 }, 0.0, 0.0];
        let mut phase = 0.0;
        self.merged(points, true, |a, b, len, advance| {
            out.push(LineInstance {
                p0: v4(a - self.origin, phase),
                p1: v4(b - self.origin, phase + len),
                color,
                params,
            });
            if advance {
                phase = (phase + len) % self.period;
            }
        });
    }

    /// [`LineContext::push`] for a solid 1-px line, straight into hairline vertex pairs, without
    /// the arc lengths that only dashes need (10,000 UAV trails are 240,000 points a frame).
    /// `color` is linear.
    fn push_hair(&self, out: &mut Vec<HairVertex>, points: impl Iterator<Item = DVec3>, color: [f32; 4]) {
        self.merged(points, false, |a, b, _, _| {
            out.push(HairVertex { pos: v4(a - self.origin, 1.0), color });
            out.push(HairVertex { pos: v4(b - self.origin, 1.0), color });
        });
    }
}

/// A vertex buffer layout of instance records of four vec4s at `first` and up.
const fn instance_attributes(first: u32) -> [wgpu::VertexAttribute; 4] {
    [
        wgpu::VertexAttribute { format: wgpu::VertexFormat::Float32x4, offset: 0, shader_location: first },
        wgpu::VertexAttribute { format: wgpu::VertexFormat::Float32x4, offset: 16, shader_location: first + 1 },
        wgpu::VertexAttribute { format: wgpu::VertexFormat::Float32x4, offset: 32, shader_location: first + 2 },
        wgpu::VertexAttribute { format: wgpu::VertexFormat::Float32x4, offset: 48, shader_location: first + 3 },
    ]
}

const MESH_VERTEX_ATTRS: [wgpu::VertexAttribute; 4] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x2, 3 => Float32x2];
const MESH_INSTANCE_ATTRS: [wgpu::VertexAttribute; 4] = instance_attributes(4);
const PLAIN_INSTANCE_ATTRS: [wgpu::VertexAttribute; 4] = instance_attributes(0);

/// Options of one pipeline.
struct PipelineSpec<'a> {
    label: &'a str,
    module: &'a wgpu::ShaderModule,
    vs: &'a str,
    fs: &'a str,
    buffers: &'a [Option<wgpu::VertexBufferLayout<'a>>],
    cull: Option<wgpu::Face>,
    depth_write: bool,
    depth_compare: wgpu::CompareFunction,
    blend: bool,
    topology: wgpu::PrimitiveTopology,
}

fn pipeline(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    format: wgpu::TextureFormat,
    spec: PipelineSpec<'_>,
) -> wgpu::RenderPipeline {
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(spec.label),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module: spec.module,
            entry_point: Some(spec.vs),
            compilation_options: Default::default(),
            buffers: spec.buffers,
        },
        primitive: wgpu::PrimitiveState {
            topology: spec.topology,
            strip_index_format: None,
            front_face: wgpu::FrontFace::Ccw,
            cull_mode: spec.cull,
            unclipped_depth: false,
            polygon_mode: wgpu::PolygonMode::Fill,
            conservative: false,
        },
        depth_stencil: Some(wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(spec.depth_write),
            depth_compare: Some(spec.depth_compare),
            stencil: wgpu::StencilState::default(),
            bias: wgpu::DepthBiasState::default(),
        }),
        multisample: wgpu::MultisampleState::default(),
        fragment: Some(wgpu::FragmentState {
            module: spec.module,
            entry_point: Some(spec.fs),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format,
                blend: spec.blend.then_some(wgpu::BlendState::ALPHA_BLENDING),
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    })
}

impl Renderer {
    /// Builds pipelines for colour targets of `format` (use [`super::COLOR_FORMAT`] for a
    /// [`Target`]; a non-sRGB format gets sRGB encoding in the shaders), meshes and the font atlas.
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Renderer {
        let encode_srgb = !format.is_srgb();
        let common = format!("const ENCODE_SRGB: bool = {encode_srgb};\n{}", include_str!("../../shaders/common.wgsl"));
        let module = |label: &str, src: &str| {
            device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(label),
                source: wgpu::ShaderSource::Wgsl(format!("{common}\n{src}").into()),
            })
        };
        let sky_m = module("nhsim sky", include_str!("../../shaders/sky.wgsl"));
        let mesh_m = module("nhsim mesh", include_str!("../../shaders/mesh.wgsl"));
        let line_m = module("nhsim line", include_str!("../../shaders/line.wgsl"));
        let text_m = module("nhsim text", include_str!("../../shaders/text.wgsl"));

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
        let atlas = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("nhsim font atlas"),
            size: wgpu::Extent3d { width: font::ATLAS_W, height: font::ATLAS_H, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba8Unorm,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        let atlas_view = atlas.create_view(&wgpu::TextureViewDescriptor::default());
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("nhsim frame"),
            layout: &bgl,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: uniform.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(&atlas_view) },
            ],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("nhsim"),
            bind_group_layouts: &[Some(&bgl)],
            immediate_size: 0,
        });

        let mesh_buffers = [
            Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<Vertex>() as u64,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &MESH_VERTEX_ATTRS,
            }),
            Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<MeshInstance>() as u64,
                step_mode: wgpu::VertexStepMode::Instance,
                attributes: &MESH_INSTANCE_ATTRS,
            }),
        ];
        let plain_buffers = [Some(wgpu::VertexBufferLayout {
            array_stride: 64,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &PLAIN_INSTANCE_ATTRS,
        })];
        use wgpu::CompareFunction as C;
        let spec = |label, module, vs, fs, buffers, cull, depth_write, depth_compare, blend| PipelineSpec {
            label,
            module,
            vs,
            fs,
            buffers,
            cull,
            depth_write,
            depth_compare,
            blend,
            topology: wgpu::PrimitiveTopology::TriangleList,
        };
        let back = Some(wgpu::Face::Back);
        let mb: &[Option<wgpu::VertexBufferLayout<'_>>] = &mesh_buffers;
        let pb: &[Option<wgpu::VertexBufferLayout<'_>>] = &plain_buffers;
        let mk = |s: PipelineSpec<'_>| pipeline(device, &layout, format, s);
        // The background gradient is drawn first, without depth (cheapest on software rasterisers).
        let sky = mk(spec("nhsim sky", &sky_m, "vs_sky", "fs_sky", &[], None, false, C::Always, false));
        let mesh = mk(spec("nhsim mesh", &mesh_m, "vs_mesh", "fs_mesh", mb, back, true, C::Greater, false));
        let mesh_blend =
            mk(spec("nhsim translucent mesh", &mesh_m, "vs_mesh", "fs_mesh", mb, back, false, C::Greater, true));
        let surface = mk(spec("nhsim surface", &mesh_m, "vs_mesh", "fs_mesh", mb, None, true, C::Greater, false));
        let surface_blend =
            mk(spec("nhsim translucent surface", &mesh_m, "vs_mesh", "fs_mesh", mb, None, false, C::Greater, true));
        // Everything else sits above the ground, so seen from above it needs no depth at all.
        let ground = mk(spec("nhsim ground", &mesh_m, "vs_ground", "fs_ground", mb, None, false, C::Always, false));
        let ground_depth =
            mk(spec("nhsim ground (depth)", &mesh_m, "vs_ground", "fs_ground", mb, None, true, C::Greater, false));
        let line = mk(spec("nhsim line", &line_m, "vs_line", "fs_line", pb, None, false, C::GreaterEqual, true));
        let hair_attrs = wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4];
        let hair_buffers = [Some(wgpu::VertexBufferLayout {
            array_stride: 32,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &hair_attrs,
        })];
        let hairline = mk(PipelineSpec {
            topology: wgpu::PrimitiveTopology::LineList,
            ..spec("nhsim hairline", &line_m, "vs_hair", "fs_hair", &hair_buffers, None, false, C::GreaterEqual, false)
        });
        let batch_attrs = wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4, 2 => Float32x4];
        let batch_buffers = [Some(wgpu::VertexBufferLayout {
            array_stride: BATCH_STRIDE,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &batch_attrs,
        })];
        let batch =
            mk(spec("nhsim dart batch", &mesh_m, "vs_batch", "fs_mesh", &batch_buffers, None, true, C::Greater, false));
        let text = mk(spec("nhsim text", &text_m, "vs_text", "fs_text", pb, None, false, C::Always, true));
        let prims = [
            Prim::Box,
            Prim::Wheel,
            Prim::Sphere,
            Prim::Cone,
            Prim::Torpedo,
            Prim::Aircraft,
            Prim::AircraftLow,
            Prim::AircraftDart,
            Prim::AircraftTriangle,
        ]
        .into_iter()
        .map(|p| GpuMesh::new(device, "nhsim primitive", &mesh::primitive(p)))
        .collect();
        let instance_usage = wgpu::BufferUsages::VERTEX;
        // Four vertices per quad, indexed, so that each corner is shaded once.
        let quad = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("nhsim quad indices"),
            contents: bytemuck::cast_slice(&[0u16, 1, 3, 0, 3, 2, 0, 0]),
            usage: wgpu::BufferUsages::INDEX,
        });
        Renderer {
            style: Style::default(),
            dart_batch_min: DART_BATCH_MIN,
            atlas,
            atlas_uploaded: false,
            bind_group,
            uniform,
            sky,
            mesh,
            mesh_blend,
            surface,
            surface_blend,
            ground,
            ground_depth,
            line,
            hairline,
            batch,
            batch_vertices: GrowBuffer::new(device, "nhsim dart batch vertices", instance_usage),
            batch_indices: GrowBuffer::new(device, "nhsim dart batch indices", wgpu::BufferUsages::INDEX),
            batch_quads: 0,
            scratch_batch: Vec::new(),
            text,
            prims,
            quad,
            mesh_instances: GrowBuffer::new(device, "nhsim mesh instances", instance_usage),
            line_instances: GrowBuffer::new(device, "nhsim line instances", instance_usage),
            hair_vertices: GrowBuffer::new(device, "nhsim hairline vertices", instance_usage),
            text_instances: GrowBuffer::new(device, "nhsim text instances", instance_usage),
            surfaces: Vec::new(),
            scratch_prims: (0..2 * PRIM_COUNT).map(|_| Vec::new()).collect(),
            scratch_mesh: Vec::new(),
            scratch_lines: Vec::new(),
            scratch_hair: Vec::new(),
            scratch_text: Vec::new(),
            colors: LinCache::default(),
        }
    }

    /// Number of polyline segments the last frame drew (after merging sub-pixel runs).
    pub fn line_segments(&self) -> usize {
        self.scratch_lines.len() + self.scratch_hair.len() / 2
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
                let water = underwater_style(&self.style, depth);
                Some(std::mem::replace(&mut self.style, water))
            }
        };
        self.encode_styled(device, queue, encoder, target, list, camera);
        if let Some(style) = saved {
            self.style = style;
        }
    }

    fn encode_styled(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        target: &Target,
        list: &DrawList,
        camera: &Camera,
    ) {
        let valid = camera.is_valid();
        let camera = if valid { *camera } else { Camera::default() };
        let origin = camera.target;
        let (w, h) = (f64::from(target.width), f64::from(target.height));
        let frame = list.frame;

        self.upload_atlas(queue);
        self.update_surfaces(device, list, frame);
        for v in &mut self.scratch_prims {
            v.clear();
        }
        self.scratch_mesh.clear();
        self.scratch_lines.clear();
        self.scratch_hair.clear();
        self.scratch_text.clear();
        if valid {
            self.expand_glyphs(list, origin, frame, camera.eye() - origin, h / (2.0 * (camera.fov_y * 0.5).tan()));
            self.expand_lines(list, &camera, origin, frame, w, h);
            self.expand_labels(list, origin, frame);
        }
        // Many opaque darts: transformed here and drawn as one batch, the four-corner darts
        // (indexed quads) first, then the one-triangle ones.
        self.scratch_batch.clear();
        let mut batched = [0u32; 2];
        for (k, (prim, corners)) in
            [(Prim::AircraftDart, &mesh::DART[..]), (Prim::AircraftTriangle, &mesh::DART_TRIANGLE[..])]
                .into_iter()
                .enumerate()
        {
            let darts = &mut self.scratch_prims[prim as usize];
            if darts.len() < self.dart_batch_min {
                continue;
            }
            batched[k] = darts.len() as u32;
            for d in darts.drain(..) {
                let q = glam::Quat::from_array(d.rot);
                let (pos, scale) = (glam::Vec3::from_slice(&d.pos[..3]), glam::Vec3::from_slice(&d.scale[..3]));
                let n = q * glam::Vec3::Z;
                for c in corners {
                    let w = q * (c.as_vec3() * scale) + pos;
                    self.scratch_batch.push(BatchVertex {
                        pos: [w.x, w.y, w.z, 1.0],
                        normal: [n.x, n.y, n.z, 0.0],
                        color: d.color,
                    });
                }
            }
        }
        let [n_darts, n_triangles] = batched;
        if n_darts > self.batch_quads {
            self.batch_quads = n_darts.next_power_of_two().max(1024);
            let idx: Vec<u32> = (0..self.batch_quads).flat_map(|k| [0u32, 1, 2, 0, 2, 3].map(|i| 4 * k + i)).collect();
            self.batch_indices.write(device, queue, bytemuck::cast_slice(&idx));
        }
        self.batch_vertices.write(device, queue, bytemuck::cast_slice(&self.scratch_batch));
        // Concatenate glyph instances by primitive, then one instance per surface.
        let mut prim_ranges = [(0u32, 0u32); 2 * PRIM_COUNT];
        for (k, v) in self.scratch_prims.iter().enumerate() {
            let start = self.scratch_mesh.len() as u32;
            self.scratch_mesh.extend_from_slice(v);
            prim_ranges[k] = (start, self.scratch_mesh.len() as u32);
        }
        let mut surface_draws = Vec::new();
        // Seen from above, the ground is drawn first without depth; from below it needs depth.
        let eye_above_ground = camera.eye().z > 0.0;
        if valid {
            for (i, s) in self.surfaces.iter().enumerate() {
                if let Some((_, anchor, color)) = &s.mesh {
                    let rel = *anchor - origin;
                    let ground = matches!(s.source, Surface::Ground { .. });
                    let flat = eye_above_ground && ground;
                    let translucent = color[3] < 1.0;
                    surface_draws.push((i, self.scratch_mesh.len() as u32, flat, ground, translucent));
                    self.scratch_mesh.push(MeshInstance {
                        rot: [0.0, 0.0, 0.0, 1.0],
                        pos: v4(rel, 0.0),
                        scale: [1.0, 1.0, 1.0, 0.0],
                        color: lin(*color),
                    });
                }
            }
        }

        let st = &self.style;
        let light = st.light_dir_in_world.normalize_or(DVec3::Z);
        let eye = camera.eye() - origin;
        let period = (st.dash_px * camera.world_per_pixel(h) * st.pixel_scale).max(1e-12);
        let grid = lin(st.grid_color);
        // Height of the horizon in NDC: the camera looks down by `pitch` and has no roll.
        let horizon = (camera.pitch.tan() / (camera.fov_y * 0.5).tan()).clamp(-2.0, 2.0);
        let uniform = FrameUniform {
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
                horizon as f32,
                0.002,
                if positive(st.pixel_scale) { st.pixel_scale as f32 } else { 1.0 },
            ],
            sky_top: lin(st.background_top),
            sky_bottom: lin(st.background_bottom),
            grid: [grid[0], grid[1], grid[2], st.grid_strength.clamp(0.0, 1.0) as f32],
        };
        queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&uniform));
        self.mesh_instances.write(device, queue, bytemuck::cast_slice(&self.scratch_mesh));
        self.line_instances.write(device, queue, bytemuck::cast_slice(&self.scratch_lines));
        self.hair_vertices.write(device, queue, bytemuck::cast_slice(&self.scratch_hair));
        self.text_instances.write(device, queue, bytemuck::cast_slice(&self.scratch_text));

        let bottom = lin(st.background_bottom);
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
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
        });
        pass.set_bind_group(0, &self.bind_group, &[]);
        // A flat background is the clear colour alone; a gradient costs one full-screen triangle.
        if self.style.background_top != self.style.background_bottom && horizon < 1.0 {
            pass.set_pipeline(&self.sky);
            pass.set_index_buffer(self.quad.slice(..), wgpu::IndexFormat::Uint16);
            pass.draw_indexed(0..6, 0, 0..1);
        }

        let stride = std::mem::size_of::<MeshInstance>() as u64;
        let inst = &self.mesh_instances.buffer;
        // Grounds seen from above first (no depth), then the other surfaces (with depth).
        for flat_pass in [true, false] {
            for &(i, at, flat, ground, translucent) in &surface_draws {
                if flat != flat_pass || translucent {
                    continue;
                }
                if let Some((m, _, _)) = &self.surfaces[i].mesh {
                    pass.set_pipeline(match (flat, ground) {
                        (true, _) => &self.ground,
                        (false, true) => &self.ground_depth,
                        (false, false) => &self.surface,
                    });
                    let off = u64::from(at) * stride;
                    pass.set_vertex_buffer(0, m.vertices.slice(..));
                    pass.set_vertex_buffer(1, inst.slice(off..off + stride));
                    pass.set_index_buffer(m.indices.slice(..), wgpu::IndexFormat::Uint32);
                    pass.draw_indexed(0..m.index_count, 0, 0..1);
                }
            }
        }
        // The dart batch is opaque: before the translucent glyphs.
        if n_darts > 0 {
            pass.set_pipeline(&self.batch);
            pass.set_vertex_buffer(0, self.batch_vertices.buffer.slice(..u64::from(n_darts) * 4 * BATCH_STRIDE));
            pass.set_index_buffer(self.batch_indices.buffer.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..6 * n_darts, 0, 0..1);
        }
        if n_triangles > 0 {
            let first = u64::from(n_darts) * 4 * BATCH_STRIDE;
            pass.set_pipeline(&self.batch);
            let end = first + u64::from(n_triangles) * 3 * BATCH_STRIDE;
            pass.set_vertex_buffer(0, self.batch_vertices.buffer.slice(first..end));
            pass.draw(0..3 * n_triangles, 0..1);
        }
        // Opaque glyphs, then translucent ones (shadows, ghosts) without depth writes.
        for (pipe, ranges) in [(&self.mesh, &prim_ranges[..PRIM_COUNT]), (&self.mesh_blend, &prim_ranges[PRIM_COUNT..])]
        {
            pass.set_pipeline(pipe);
            for (k, &(start, end)) in ranges.iter().enumerate() {
                if end == start {
                    continue;
                }
                if let Some(m) = &self.prims[k] {
                    let (a, b) = (u64::from(start) * stride, u64::from(end) * stride);
                    pass.set_vertex_buffer(0, m.vertices.slice(..));
                    pass.set_vertex_buffer(1, inst.slice(a..b));
                    pass.set_index_buffer(m.indices.slice(..), wgpu::IndexFormat::Uint32);
                    pass.draw_indexed(0..m.index_count, 0, 0..end - start);
                }
            }
        }
        // Translucent surfaces (the sea surface) over everything opaque, depth-tested.
        for &(i, at, _, _, translucent) in &surface_draws {
            if !translucent {
                continue;
            }
            if let Some((m, _, _)) = &self.surfaces[i].mesh {
                pass.set_pipeline(&self.surface_blend);
                let off = u64::from(at) * stride;
                pass.set_vertex_buffer(0, m.vertices.slice(..));
                pass.set_vertex_buffer(1, inst.slice(off..off + stride));
                pass.set_index_buffer(m.indices.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(0..m.index_count, 0, 0..1);
            }
        }
        let n_hair = self.scratch_hair.len() as u32;
        if n_hair > 0 {
            pass.set_pipeline(&self.hairline);
            pass.set_vertex_buffer(0, self.hair_vertices.buffer.slice(..u64::from(n_hair) * 32));
            pass.draw(0..n_hair, 0..1);
        }
        let n_lines = self.scratch_lines.len() as u32;
        if n_lines > 0 {
            pass.set_pipeline(&self.line);
            pass.set_vertex_buffer(0, self.line_instances.buffer.slice(..u64::from(n_lines) * 64));
            pass.set_index_buffer(self.quad.slice(..), wgpu::IndexFormat::Uint16);
            pass.draw_indexed(0..6, 0, 0..n_lines);
        }
        let n_text = self.scratch_text.len() as u32;
        if n_text > 0 {
            pass.set_pipeline(&self.text);
            pass.set_vertex_buffer(0, self.text_instances.buffer.slice(..u64::from(n_text) * 64));
            pass.set_index_buffer(self.quad.slice(..), wgpu::IndexFormat::Uint16);
            pass.draw_indexed(0..6, 0, 0..n_text);
        }
    }

    /// Rebuilds the GPU meshes of surfaces that changed since the last frame.
    fn update_surfaces(&mut self, device: &wgpu::Device, list: &DrawList, frame: WorldFrame) {
        self.surfaces.truncate(list.surfaces.len());
        for (i, s) in list.surfaces.iter().enumerate() {
            let fresh = match self.surfaces.get(i) {
                Some(c) => c.frame == frame && c.source == *s,
                None => false,
            };
            if fresh {
                continue;
            }
            let mesh = mesh::surface(s, frame)
                .and_then(|sm| GpuMesh::new(device, "nhsim surface", &sm.mesh).map(|g| (g, sm.anchor, sm.color)));
            let cached = CachedSurface { source: s.clone(), frame, mesh };
            if i < self.surfaces.len() {
                self.surfaces[i] = cached;
            } else {
                self.surfaces.push(cached);
            }
        }
    }

    /// Expands every finite glyph into primitive instances.
    /// `eye` is relative to `origin`; `px_per_unit` is pixels per world unit at distance 1.
    fn expand_glyphs(&mut self, list: &DrawList, origin: DVec3, frame: WorldFrame, eye: DVec3, px_per_unit: f64) {
        let wheel = self.style.wheel_color;
        // Shadows only over a ground plane seen in a z-up world.
        let has_ground = list.surfaces.iter().any(|s| matches!(s, Surface::Ground { .. }));
        let ground_z = (frame == WorldFrame::ZUp && has_ground).then_some(-origin.z);
        for g in &list.glyphs {
            if !(g.p_in_world.is_finite() && g.world_from_body.is_finite()) {
                continue;
            }
            let q = frame.display_rot(g.world_from_body);
            if q.length().is_nan() || q.length() <= 1e-9 {
                continue;
            }
            let mut parts = GlyphParts {
                out: &mut self.scratch_prims,
                colors: &mut self.colors,
                p: frame.display(g.p_in_world) - origin,
                q: q.normalize(),
                ground_z,
            };
            let c = g.color;
            let id = DQuat::IDENTITY;
            let light = mix(c, [1.0, 1.0, 1.0, 1.0], 0.45);
            match g.kind {
                GlyphKind::Car { wheelbase, steer } => {
                    if !positive(wheelbase) {
                        continue;
                    }
                    let l = wheelbase;
                    let steer = if steer.is_finite() { steer } else { 0.0 };
                    let r = 0.17 * l;
                    let track = 0.31 * l;
                    let tyre = DVec3::new(r, 0.12 * l, r);
                    parts.shadow(DVec3::new(0.51 * l, 0.0, 0.0), 0.95 * l, 0.45 * l);
                    // Body: from 0.28 l behind the rear axle to 0.3 l ahead of the front one.
                    parts.part(
                        Prim::Box,
                        DVec3::new(0.51 * l, 0.0, 0.22 * l),
                        id,
                        DVec3::new(1.58 * l, 0.5 * l, 0.24 * l),
                        c,
                    );
                    // Cabin, set back, in a lighter shade.
                    parts.part(
                        Prim::Box,
                        DVec3::new(0.36 * l, 0.0, 0.42 * l),
                        id,
                        DVec3::new(0.72 * l, 0.44 * l, 0.17 * l),
                        light,
                    );
                    // Heading: a white arrow on the bonnet.
                    parts.part(
                        Prim::Cone,
                        DVec3::new(0.84 * l, 0.0, 0.345 * l),
                        id,
                        DVec3::new(0.42 * l, 0.17 * l, 0.008 * l),
                        [0.97, 0.97, 0.97, 1.0],
                    );
                    for side in [-1.0, 1.0] {
                        parts.part(Prim::Wheel, DVec3::new(0.0, side * track, r), id, tyre, wheel);
                        parts.part(
                            Prim::Wheel,
                            DVec3::new(l, side * track, r),
                            DQuat::from_rotation_z(steer),
                            tyre,
                            wheel,
                        );
                    }
                }
                GlyphKind::Unicycle { radius } => {
                    if !positive(radius) {
                        continue;
                    }
                    let r = radius;
                    parts.shadow(DVec3::ZERO, 0.7 * r, 0.35 * r);
                    parts.part(Prim::Wheel, DVec3::new(0.0, 0.0, r), id, DVec3::new(r, 0.28 * r, r), wheel);
                    for side in [-1.0, 1.0] {
                        parts.part(
                            Prim::Box,
                            DVec3::new(0.0, side * 0.2 * r, 1.5 * r),
                            id,
                            DVec3::new(0.1 * r, 0.06 * r, 1.0 * r),
                            c,
                        );
                    }
                    parts.part(
                        Prim::Box,
                        DVec3::new(0.0, 0.0, 2.02 * r),
                        id,
                        DVec3::new(0.14 * r, 0.46 * r, 0.08 * r),
                        c,
                    );
                    parts.part(
                        Prim::Box,
                        DVec3::new(0.0, 0.0, 2.2 * r),
                        id,
                        DVec3::new(0.08 * r, 0.08 * r, 0.3 * r),
                        c,
                    );
                    parts.part(
                        Prim::Box,
                        DVec3::new(0.05 * r, 0.0, 2.37 * r),
                        id,
                        DVec3::new(0.75 * r, 0.3 * r, 0.1 * r),
                        light,
                    );
                    // Heading: a flat arrow on the ground ahead of the wheel.
                    parts.part(
                        Prim::Cone,
                        DVec3::new(1.15 * r, 0.0, 0.01 * r),
                        id,
                        DVec3::new(0.8 * r, 0.4 * r, 0.01 * r),
                        c,
                    );
                }
                GlyphKind::Hopper { hip_angle, leg_angle, upper, lower } => {
                    let s = upper + lower;
                    if !(positive(s) && upper.is_finite() && lower.is_finite() && upper >= 0.0 && lower >= 0.0) {
                        continue;
                    }
                    let phi = if leg_angle.is_finite() { leg_angle } else { std::f64::consts::FRAC_PI_2 };
                    let theta = if hip_angle.is_finite() { hip_angle } else { 0.0 };
                    // The leg points down at φ from the horizontal, in the body x–z plane.
                    let q_leg = DQuat::from_rotation_y(phi);
                    parts.shadow(DVec3::ZERO, 0.4 * s, 0.25 * s);
                    let d = q_leg * DVec3::X;
                    if upper > 0.0 {
                        parts.part(Prim::Box, d * (0.5 * upper), q_leg, DVec3::new(upper, 0.1 * s, 0.1 * s), c);
                    }
                    if lower > 0.0 {
                        parts.part(
                            Prim::Box,
                            d * (upper + 0.5 * lower),
                            q_leg,
                            DVec3::new(lower, 0.05 * s, 0.05 * s),
                            wheel,
                        );
                    }
                    parts.part(Prim::Sphere, d * s, id, DVec3::splat(0.05 * s), wheel);
                    // Body: perpendicular to the leg for θ = 0, turned by θ about the body y axis.
                    let q_body = DQuat::from_rotation_y(phi - std::f64::consts::FRAC_PI_2 + theta);
                    parts.part(Prim::Box, DVec3::ZERO, q_body, DVec3::new(0.55 * s, 0.3 * s, 0.22 * s), light);
                    parts.part(
                        Prim::Cone,
                        q_body * DVec3::new(0.27 * s, 0.0, 0.0),
                        q_body,
                        DVec3::new(0.18 * s, 0.09 * s, 0.09 * s),
                        c,
                    );
                    parts.part(Prim::Sphere, DVec3::ZERO, id, DVec3::splat(0.07 * s), wheel);
                }
                GlyphKind::Auv { length } => {
                    if positive(length) {
                        parts.part(Prim::Torpedo, DVec3::ZERO, id, DVec3::splat(length), c);
                    }
                }
                GlyphKind::Aircraft { span } => {
                    if positive(span) {
                        // Level of detail: a triangle under 4 px wide, a dart under 10, the
                        // low-detail mesh under 40.
                        let px = span * px_per_unit / (parts.p - eye).length().max(1e-9);
                        let prim = if px < 4.0 {
                            Prim::AircraftTriangle
                        } else if px < 10.0 {
                            Prim::AircraftDart
                        } else if px < 40.0 {
                            Prim::AircraftLow
                        } else {
                            Prim::Aircraft
                        };
                        parts.part(prim, DVec3::ZERO, id, DVec3::splat(span), c);
                    }
                }
                GlyphKind::Marker { radius } => {
                    if positive(radius) {
                        parts.part(Prim::Sphere, DVec3::ZERO, id, DVec3::splat(radius), c);
                    }
                }
            }
        }
    }

    /// Expands polylines (and the ground axes) into segment instances.
    fn expand_lines(&mut self, list: &DrawList, camera: &Camera, origin: DVec3, frame: WorldFrame, w: f64, h: f64) {
        let st = &self.style;
        let ctx = LineContext {
            origin,
            view_proj: camera.view_proj_relative(w / h, origin),
            half_viewport: glam::DVec2::new(w, h) * 0.5,
            period: (st.dash_px * camera.world_per_pixel(h) * st.pixel_scale).max(1e-12),
            // Chords of 4 px keep curves smooth (sagitta 2/R px for a radius of R px) and halve the
            // triangles of dense trails on software rasterisers.
            min_px: 4.0,
        };
        let out = &mut self.scratch_lines;
        if st.show_axes {
            if let Some(Surface::Ground { center, half_extent, spacing }) =
                list.surfaces.iter().find(|s| matches!(s, Surface::Ground { .. }))
            {
                let (cx, cy, e) = (center[0], center[1], *half_extent);
                if [cx, cy, e, *spacing].iter().all(|v| v.is_finite()) && e > 0.0 {
                    if cy.abs() <= e {
                        let a = [DVec3::new(cx - e, 0.0, 0.0), DVec3::new(cx + e, 0.0, 0.0)];
                        ctx.push(out, a.into_iter(), [0.8, 0.3, 0.3, 0.85], 1.5, false);
                    }
                    if cx.abs() <= e {
                        let a = [DVec3::new(0.0, cy - e, 0.0), DVec3::new(0.0, cy + e, 0.0)];
                        ctx.push(out, a.into_iter(), [0.3, 0.62, 0.3, 0.85], 1.5, false);
                    }
                    if cx.abs() <= e && cy.abs() <= e && *spacing > 0.0 {
                        let a = [DVec3::ZERO, DVec3::new(0.0, 0.0, *spacing)];
                        ctx.push(out, a.into_iter(), [0.3, 0.4, 0.85, 0.85], 2.0, false);
                    }
                }
            }
        }
        let hair = &mut self.scratch_hair;
        let expand = |lines: &[crate::sim::draw::Polyline], out: &mut Vec<LineInstance>, hair: &mut Vec<HairVertex>| {
            let mut colors = LinCache::default();
            for l in lines {
                let points = l.points.iter().map(|&p| frame.display(p));
                if l.width <= 1.0 && !l.dashed {
                    ctx.push_hair(hair, points, colors.lin(l.color));
                } else {
                    ctx.push(out, points, l.color, l.width, l.dashed);
                }
            }
        };
        // Many points (10,000 UAV trails): the second half on a second thread — the rasteriser's
        // threads only start after the submission, so the cores are free now. Same order, same
        // segments as one thread.
        let points: usize = list.lines.iter().map(|l| l.points.len()).sum();
        if points >= LINE_THREAD_POINTS && list.lines.len() >= 2 {
            let (a, b) = list.lines.split_at(list.lines.len() / 2);
            let (mut out_b, mut hair_b) = (Vec::new(), Vec::new());
            std::thread::scope(|sc| {
                sc.spawn(|| expand(b, &mut out_b, &mut hair_b));
                expand(a, out, hair);
            });
            out.append(&mut out_b);
            hair.append(&mut hair_b);
        } else {
            expand(&list.lines, out, hair);
        }
    }

    /// Lays out label characters centred above their anchors.
    fn expand_labels(&mut self, list: &DrawList, origin: DVec3, frame: WorldFrame) {
        const ADVANCE: f32 = font::GLYPH_W as f32;
        const LINE: f32 = font::GLYPH_H as f32 + 1.0;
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

    /// Uploads the font atlas (once; `new` has no queue).
    fn upload_atlas(&mut self, queue: &wgpu::Queue) {
        if self.atlas_uploaded {
            return;
        }
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &self.atlas,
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
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The colour cache returns `lin` of every colour, across collisions, repeats and NaNs.
    #[test]
    fn cached_linear_colours_are_lin() {
        let mut cache = LinCache::default();
        let mut rng = crate::sim::math::rng::Rng::new(3);
        let mut colors: Vec<Rgba> = (0..200).map(|_| [0; 4].map(|_| rng.uniform(-0.2, 1.2) as f32)).collect();
        colors.extend([[f32::NAN; 4], [0.0; 4], [f32::NAN, 0.5, 0.2, 1.0], [1.0, f32::INFINITY, 0.0, 0.5]]);
        for round in 0..3 {
            for (k, &c) in colors.iter().enumerate() {
                let (got, want) = (cache.lin(c), lin(c));
                assert_eq!(got.map(f32::to_bits), want.map(f32::to_bits), "colour {k} round {round}");
            }
        }
    }

    #[test]
    fn shader_cell_matches_the_font() {
        assert_eq!((font::CELL_W, font::CELL_H), (9, 15), "update CELL in shaders/text.wgsl");
    }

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

    #[test]
    fn polylines_break_at_non_finite_points() {
        let cam = Camera::default();
        let ctx = LineContext {
            origin: DVec3::ZERO,
            view_proj: cam.view_proj_relative(1.0, DVec3::ZERO),
            half_viewport: glam::DVec2::splat(200.0),
            period: 0.3,
            min_px: 4.0,
        };
        let mut out = Vec::new();
        let pts = [DVec3::ZERO, DVec3::X, DVec3::new(f64::NAN, 0.0, 0.0), DVec3::Y, DVec3::new(1.0, 1.0, 0.0)];
        ctx.push(&mut out, pts.into_iter(), [1.0; 4], 2.0, true);
        assert_eq!(out.len(), 2);
        assert!(out.iter().all(|s| s.p0.iter().chain(&s.p1).all(|v| v.is_finite())));
        // A dense run of points on screen merges into few segments with the full arc length.
        out.clear();
        let dense = (0..=1000).map(|i| DVec3::new(f64::from(i) * 1e-3, 0.0, 0.0));
        ctx.push(&mut out, dense, [1.0; 4], 2.0, false);
        assert!(!out.is_empty() && out.len() < 100, "{}", out.len());
        let total: f32 = out.iter().map(|s| s.p1[3] - s.p0[3]).sum();
        assert!((total - 1.0).abs() < 1e-4, "{total}");
        assert!((out[out.len() - 1].p1[0] - 1.0).abs() < 1e-6);
        assert!(out.iter().all(|s| s.p0.iter().chain(&s.p1).all(|v| v.is_finite())));
    }

    /// Hairlines keep the segments that full lines keep (breaks, repeated points, merged runs).
    #[test]
    fn hairlines_have_the_segments_of_lines() {
        let cam = Camera::default();
        let ctx = LineContext {
            origin: DVec3::new(0.5, -0.2, 0.0),
            view_proj: cam.view_proj_relative(1.5, DVec3::new(0.5, -0.2, 0.0)),
            half_viewport: glam::DVec2::new(300.0, 200.0),
            period: 0.3,
            min_px: 4.0,
        };
        let mut rng = crate::sim::math::rng::Rng::new(9);
        let mut segments = 0;
        for _ in 0..200 {
            let mut p = DVec3::new(rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0), rng.uniform(0.0, 1.0));
            let pts: Vec<DVec3> = (0..40)
                .map(|_| {
                    match rng.below(10) {
                        0 => return DVec3::new(f64::NAN, 0.0, 0.0),
                        1 => {}
                        2 => p += DVec3::new(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), 0.0),
                        _ => p += DVec3::new(rng.uniform(-0.02, 0.02), rng.uniform(-0.02, 0.02), 0.0),
                    }
                    p
                })
                .collect();
            let (mut lines, mut hair) = (Vec::new(), Vec::new());
            ctx.push(&mut lines, pts.iter().copied(), [0.2, 0.4, 0.6, 1.0], 1.0, false);
            ctx.push_hair(&mut hair, pts.iter().copied(), lin([0.2, 0.4, 0.6, 1.0]));
            assert_eq!(hair.len(), 2 * lines.len());
            for (l, h) in lines.iter().zip(hair.chunks_exact(2)) {
                assert_eq!(l.p0[..3], h[0].pos[..3]);
                assert_eq!(l.p1[..3], h[1].pos[..3]);
                assert_eq!(l.color, h[0].color);
            }
            segments += lines.len();
        }
        assert!(segments > 1000, "{segments}");
    }
}
