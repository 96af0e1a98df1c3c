//! Surfaces: the ground (a quad with a procedural grid), height fields and triangle meshes,
//! built once into GPU meshes and cached until the surface changes; translucent ones (the sea
//! surface) are drawn last, blended, without depth writes.
//!
//! Seen from above, the ground is drawn first without depth (everything else sits above it, and
//! on a software rasteriser fill rate is what costs); seen from below it is depth-tested.

use glam::DVec3;

use super::super::mesh;
use super::buffers::GpuMesh;
use super::color::lin;
use super::pipeline::{PipelineFactory, PipelineSpec, MESH_BUFFERS};
use super::{v4, FrameView, MeshInstance};
use crate::sim::draw::{DrawList, Surface, WorldFrame};

/// A surface's GPU mesh, kept until the surface changes.
struct CachedSurface {
    source: Surface,
    frame: WorldFrame,
    /// The mesh, its anchor (world) and its colour (sRGB); `None` when it has no triangles.
    mesh: Option<(GpuMesh, DVec3, [f32; 4])>,
}

/// One surface drawn this frame.
#[derive(Debug, Clone, Copy)]
struct SurfaceDraw {
    /// Index into the cache.
    cached: usize,
    /// Its instance record in the mesh instance buffer.
    instance: u32,
    /// A ground seen from above: drawn first, without depth.
    flat: bool,
    /// A ground plane (grid shader).
    ground: bool,
    /// Blended, drawn after the opaque glyphs.
    translucent: bool,
}

/// The surface pipelines, the cached meshes and this frame's draws.
pub(super) struct SurfaceLayer {
    surface: wgpu::RenderPipeline,
    /// Translucent surfaces (sea surface): blended, depth-tested, no depth write, drawn last.
    surface_blend: wgpu::RenderPipeline,
    /// The ground plane seen from above: drawn first, without depth test or write.
    ground: wgpu::RenderPipeline,
    /// The ground plane seen from below, with depth.
    ground_depth: wgpu::RenderPipeline,
    cache: Vec<CachedSurface>,
    draws: Vec<SurfaceDraw>,
}

impl SurfaceLayer {
    /// Builds the pipelines; the cache starts empty.
    pub fn new(f: &PipelineFactory<'_>) -> SurfaceLayer {
        use wgpu::CompareFunction as C;
        let m = &f.shaders.mesh;
        let spec = |label, vs, fs| PipelineSpec::new(label, m, vs, fs, &MESH_BUFFERS);
        SurfaceLayer {
            surface: f.build(spec("nhsim surface", "vs_mesh", "fs_mesh").depth(true, C::Greater)),
            surface_blend: f
                .build(spec("nhsim translucent surface", "vs_mesh", "fs_mesh").depth(false, C::Greater).blended()),
            // Everything else sits above the ground, so seen from above it needs no depth at all.
            ground: f.build(spec("nhsim ground", "vs_ground", "fs_ground")),
            ground_depth: f.build(spec("nhsim ground (depth)", "vs_ground", "fs_ground").depth(true, C::Greater)),
            cache: Vec::new(),
            draws: Vec::new(),
        }
    }

    /// Rebuilds the GPU meshes of surfaces that changed since the last frame.
    pub fn update(&mut self, device: &wgpu::Device, list: &DrawList, frame: WorldFrame) {
        self.cache.truncate(list.surfaces.len());
        for (i, s) in list.surfaces.iter().enumerate() {
            let fresh = match self.cache.get(i) {
                Some(c) => c.frame == frame && c.source == *s,
                None => false,
            };
            if fresh {
                continue;
            }
            let mesh = mesh::surface(s, frame)
                .and_then(|sm| GpuMesh::new(device, "nhsim surface", &sm.mesh).map(|g| (g, sm.anchor, sm.color)));
            let cached = CachedSurface { source: s.clone(), frame, mesh };
            if i < self.cache.len() {
                self.cache[i] = cached;
            } else {
                self.cache.push(cached);
            }
        }
    }

    /// Appends one instance record per drawn surface to `instances` and notes how to draw each.
    /// Nothing is drawn for an invalid camera.
    pub fn prepare(&mut self, view: &FrameView, instances: &mut Vec<MeshInstance>) {
        self.draws.clear();
        if !view.valid {
            return;
        }
        // Seen from above, the ground is drawn first without depth; from below it needs depth.
        let eye_above_ground = view.camera.eye().z > 0.0;
        for (i, s) in self.cache.iter().enumerate() {
            if let Some((_, anchor, color)) = &s.mesh {
                let rel = *anchor - view.origin;
                let ground = matches!(s.source, Surface::Ground { .. });
                self.draws.push(SurfaceDraw {
                    cached: i,
                    instance: instances.len() as u32,
                    flat: eye_above_ground && ground,
                    ground,
                    translucent: color[3] < 1.0,
                });
                instances.push(MeshInstance {
                    rot: [0.0, 0.0, 0.0, 1.0],
                    pos: v4(rel, 0.0),
                    scale: [1.0, 1.0, 1.0, 0.0],
                    color: lin(*color),
                });
            }
        }
    }

    /// Draws the opaque surfaces: grounds seen from above first (no depth), then the others
    /// (with depth). `instances` is the mesh instance buffer.
    pub fn draw_opaque(&self, pass: &mut wgpu::RenderPass<'_>, instances: &wgpu::Buffer) {
        for flat_pass in [true, false] {
            for d in &self.draws {
                if d.flat != flat_pass || d.translucent {
                    continue;
                }
                pass.set_pipeline(match (d.flat, d.ground) {
                    (true, _) => &self.ground,
                    (false, true) => &self.ground_depth,
                    (false, false) => &self.surface,
                });
                self.draw_one(pass, instances, d);
            }
        }
    }

    /// Draws the translucent surfaces (the sea surface) over everything opaque, depth-tested.
    pub fn draw_translucent(&self, pass: &mut wgpu::RenderPass<'_>, instances: &wgpu::Buffer) {
        for d in self.draws.iter().filter(|d| d.translucent) {
            pass.set_pipeline(&self.surface_blend);
            self.draw_one(pass, instances, d);
        }
    }

    /// Draws one surface with the pipeline already set.
    fn draw_one(&self, pass: &mut wgpu::RenderPass<'_>, instances: &wgpu::Buffer, d: &SurfaceDraw) {
        if let Some((m, _, _)) = &self.cache[d.cached].mesh {
            let stride = std::mem::size_of::<MeshInstance>() as u64;
            let off = u64::from(d.instance) * stride;
            m.draw(pass, instances.slice(off..off + stride), 1);
        }
    }
}
