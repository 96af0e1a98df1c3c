//! Render-pipeline construction shared by the layers: the shader modules (each prefixed with
//! `shaders/common.wgsl`), one pipeline layout, and [`PipelineSpec`], the few options that differ
//! between the pipelines.

use super::super::mesh::Vertex;
use super::super::target::DEPTH_FORMAT;
use super::MeshInstance;

/// A vertex buffer layout of instance records of four vec4s at `first` and up.
const fn instance_attributes(first: u32) -> [wgpu::VertexAttribute; 4] {
    [
        wgpu::VertexAttribute { format: wgpu::VertexFormat::Float32x4, offset: 0, shader_location: first },
        wgpu::VertexAttribute { format: wgpu::VertexFormat::Float32x4, offset: 16, shader_location: first + 1 },
        wgpu::VertexAttribute { format: wgpu::VertexFormat::Float32x4, offset: 32, shader_location: first + 2 },
        wgpu::VertexAttribute { format: wgpu::VertexFormat::Float32x4, offset: 48, shader_location: first + 3 },
    ]
}

/// A mesh vertex ([`Vertex`]): position, normal, grid coordinates, brightness and grid strength.
const MESH_VERTEX_ATTRS: [wgpu::VertexAttribute; 4] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x2, 3 => Float32x2];
/// A [`MeshInstance`] after the mesh vertex's four attributes.
const MESH_INSTANCE_ATTRS: [wgpu::VertexAttribute; 4] = instance_attributes(4);
/// A 64-byte instance record of four vec4s (line segments, label characters).
const PLAIN_INSTANCE_ATTRS: [wgpu::VertexAttribute; 4] = instance_attributes(0);

/// The buffers of an instanced mesh draw: mesh vertices, then one [`MeshInstance`] per instance.
pub(super) const MESH_BUFFERS: [Option<wgpu::VertexBufferLayout<'static>>; 2] = [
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

/// The buffer of a quad draw with one 64-byte instance record per quad.
pub(super) const PLAIN_BUFFERS: [Option<wgpu::VertexBufferLayout<'static>>; 1] = [Some(wgpu::VertexBufferLayout {
    array_stride: 64,
    step_mode: wgpu::VertexStepMode::Instance,
    attributes: &PLAIN_INSTANCE_ATTRS,
})];

/// The compiled shader modules, one per shader file.
pub(super) struct Shaders {
    /// `shaders/sky.wgsl`: the background gradient.
    pub sky: wgpu::ShaderModule,
    /// `shaders/mesh.wgsl`: glyph meshes, surfaces, the ground, the dart batch.
    pub mesh: wgpu::ShaderModule,
    /// `shaders/line.wgsl`: polylines and hairlines.
    pub line: wgpu::ShaderModule,
    /// `shaders/text.wgsl`: label characters.
    pub text: wgpu::ShaderModule,
}

/// Options of one pipeline; [`PipelineSpec::new`] gives the common defaults.
pub(super) struct PipelineSpec<'a> {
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

impl<'a> PipelineSpec<'a> {
    /// A triangle-list pipeline with entry points `vs`/`fs` of `module`: no culling, no depth
    /// test or write, no blending.
    pub fn new(
        label: &'a str,
        module: &'a wgpu::ShaderModule,
        vs: &'a str,
        fs: &'a str,
        buffers: &'a [Option<wgpu::VertexBufferLayout<'a>>],
    ) -> Self {
        PipelineSpec {
            label,
            module,
            vs,
            fs,
            buffers,
            cull: None,
            depth_write: false,
            depth_compare: wgpu::CompareFunction::Always,
            blend: false,
            topology: wgpu::PrimitiveTopology::TriangleList,
        }
    }

    /// Culls back faces.
    pub fn cull_back(self) -> Self {
        PipelineSpec { cull: Some(wgpu::Face::Back), ..self }
    }

    /// Tests depth with `compare`, and writes it when `write`.
    pub fn depth(self, write: bool, compare: wgpu::CompareFunction) -> Self {
        PipelineSpec { depth_write: write, depth_compare: compare, ..self }
    }

    /// Blends with the target (alpha blending).
    pub fn blended(self) -> Self {
        PipelineSpec { blend: true, ..self }
    }

    /// Draws lists of lines instead of triangles.
    pub fn lines(self) -> Self {
        PipelineSpec { topology: wgpu::PrimitiveTopology::LineList, ..self }
    }
}

/// What every pipeline of a renderer shares: device, layout, target format, shader modules.
pub(super) struct PipelineFactory<'a> {
    device: &'a wgpu::Device,
    layout: wgpu::PipelineLayout,
    format: wgpu::TextureFormat,
    /// The shader modules.
    pub shaders: Shaders,
}

impl<'a> PipelineFactory<'a> {
    /// Compiles the shaders for colour targets of `format` (a non-sRGB format gets sRGB encoding
    /// in the shaders) over the frame's bind group layout `frame_layout`. `text_prefix` is WGSL
    /// put before `shaders/text.wgsl` (the label atlas's constants).
    pub fn new(
        device: &'a wgpu::Device,
        format: wgpu::TextureFormat,
        frame_layout: &wgpu::BindGroupLayout,
        text_prefix: &str,
    ) -> Self {
        let encode_srgb = !format.is_srgb();
        let common =
            format!("const ENCODE_SRGB: bool = {encode_srgb};\n{}", include_str!("../../../shaders/common.wgsl"));
        // WebGL2's GLSL ES 3.0 has no `noperspective`: there the screen-linear varyings (the
        // line's pixel coordinates, the label's texels) are interpolated perspective-correctly,
        // the same on quads facing the screen. Native backends (GL included) keep them linear.
        let webgl = cfg!(target_arch = "wasm32") && device.adapter_info().backend == wgpu::Backend::Gl;
        let module = |label: &str, src: &str| {
            let src =
                if webgl { src.replace("@interpolate(linear)", "@interpolate(perspective)") } else { src.to_string() };
            device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(label),
                source: wgpu::ShaderSource::Wgsl(format!("{common}\n{src}").into()),
            })
        };
        let shaders = Shaders {
            sky: module("nhsim sky", include_str!("../../../shaders/sky.wgsl")),
            mesh: module("nhsim mesh", include_str!("../../../shaders/mesh.wgsl")),
            line: module("nhsim line", include_str!("../../../shaders/line.wgsl")),
            text: module("nhsim text", &format!("{text_prefix}\n{}", include_str!("../../../shaders/text.wgsl"))),
        };
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("nhsim"),
            bind_group_layouts: &[Some(frame_layout)],
            immediate_size: 0,
        });
        PipelineFactory { device, layout, format, shaders }
    }

    /// The device the pipelines are made on.
    pub fn device(&self) -> &'a wgpu::Device {
        self.device
    }

    /// Builds one pipeline.
    pub fn build(&self, spec: PipelineSpec<'_>) -> wgpu::RenderPipeline {
        self.device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(spec.label),
            layout: Some(&self.layout),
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
                    format: self.format,
                    blend: spec.blend.then_some(wgpu::BlendState::ALPHA_BLENDING),
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        })
    }
}
