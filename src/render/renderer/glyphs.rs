//! Glyphs: vehicles and markers assembled from instanced primitive meshes (box, wheel, sphere,
//! cone, torpedo, aircraft), with levels of detail for aircraft (a low-detail mesh under 40 px,
//! a dart under 10 px, one triangle under 4 px) and soft ground shadows.
//!
//! Every frame the glyphs expand on the CPU into per-instance records ([`MeshInstance`]) sorted
//! by primitive, opaque and translucent apart; each primitive is one instanced draw. Many opaque
//! darts (at least [`DART_BATCH_MIN`] by default) are instead transformed on the CPU into one
//! non-instanced batch ([`BatchVertex`]): the same pixels, far cheaper on a software rasteriser.

use bytemuck::{Pod, Zeroable};
use glam::{DQuat, DVec3};

use super::super::mesh::{self, Prim, PRIM_COUNT};
use super::buffers::{GpuMesh, GrowBuffer};
use super::color::{mix, LinCache};
use super::pipeline::{PipelineFactory, PipelineSpec, MESH_BUFFERS};
use super::{positive, v4, FrameView, MeshInstance};
use crate::sim::draw::{DrawList, GlyphKind, Rgba, Surface, WorldFrame};

/// Default of [`super::Renderer::dart_batch_min`].
pub const DART_BATCH_MIN: usize = 256;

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

/// Every primitive mesh, in [`Prim`] order.
const PRIMS: [Prim; PRIM_COUNT] = [
    Prim::Box,
    Prim::Wheel,
    Prim::Sphere,
    Prim::Cone,
    Prim::Torpedo,
    Prim::Aircraft,
    Prim::AircraftLow,
    Prim::AircraftDart,
    Prim::AircraftTriangle,
];

/// The glyph pipelines, the primitive meshes, the dart batch and this frame's instances.
pub(super) struct GlyphLayer {
    mesh: wgpu::RenderPipeline,
    mesh_blend: wgpu::RenderPipeline,
    /// Many small darts as one non-instanced draw ([`BatchVertex`]).
    batch: wgpu::RenderPipeline,
    prims: Vec<Option<GpuMesh>>,
    batch_vertices: GrowBuffer,
    /// Indices of `batch_quads` darts (two triangles of four vertices each).
    batch_indices: GrowBuffer,
    batch_quads: u32,
    scratch_batch: Vec<BatchVertex>,
    /// This frame's instances by primitive: opaque in the first half, translucent in the second.
    scratch_prims: Vec<Vec<MeshInstance>>,
    /// Where each primitive's instances sit in the mesh instance buffer.
    ranges: [(u32, u32); 2 * PRIM_COUNT],
    /// Darts and one-triangle darts in this frame's batch.
    batched: [u32; 2],
    /// Linear colours of the glyphs' recent sRGB ones.
    colors: LinCache,
}

impl GlyphLayer {
    /// Builds the pipelines and uploads the primitive meshes.
    pub fn new(f: &PipelineFactory<'_>) -> GlyphLayer {
        use wgpu::CompareFunction as C;
        let device = f.device();
        let m = &f.shaders.mesh;
        let batch_attrs = wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4, 2 => Float32x4];
        let batch_buffers = [Some(wgpu::VertexBufferLayout {
            array_stride: BATCH_STRIDE,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &batch_attrs,
        })];
        GlyphLayer {
            mesh: f.build(
                PipelineSpec::new("nhsim mesh", m, "vs_mesh", "fs_mesh", &MESH_BUFFERS)
                    .cull_back()
                    .depth(true, C::Greater),
            ),
            mesh_blend: f.build(
                PipelineSpec::new("nhsim translucent mesh", m, "vs_mesh", "fs_mesh", &MESH_BUFFERS)
                    .cull_back()
                    .depth(false, C::Greater)
                    .blended(),
            ),
            batch: f.build(
                PipelineSpec::new("nhsim dart batch", m, "vs_batch", "fs_mesh", &batch_buffers).depth(true, C::Greater),
            ),
            prims: PRIMS.into_iter().map(|p| GpuMesh::new(device, "nhsim primitive", &mesh::primitive(p))).collect(),
            batch_vertices: GrowBuffer::new(device, "nhsim dart batch vertices", wgpu::BufferUsages::VERTEX),
            batch_indices: GrowBuffer::new(device, "nhsim dart batch indices", wgpu::BufferUsages::INDEX),
            batch_quads: 0,
            scratch_batch: Vec::new(),
            scratch_prims: (0..2 * PRIM_COUNT).map(|_| Vec::new()).collect(),
            ranges: [(0, 0); 2 * PRIM_COUNT],
            batched: [0; 2],
            colors: LinCache::default(),
        }
    }

    /// Forgets the last frame's instances.
    pub fn clear(&mut self) {
        for v in &mut self.scratch_prims {
            v.clear();
        }
    }

    /// Expands every finite glyph into primitive instances; `wheel` is the colour of wheels,
    /// tyres and lower legs.
    pub fn expand(&mut self, list: &DrawList, view: &FrameView, wheel: Rgba) {
        let (origin, frame) = (view.origin, view.frame);
        let eye = view.camera.eye() - origin;
        // Pixels per world unit at distance 1.
        let px_per_unit = view.height / (2.0 * (view.camera.fov_y * 0.5).tan());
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
            match g.kind {
                GlyphKind::Car { wheelbase, steer } => parts.car(wheelbase, steer, c, wheel),
                GlyphKind::Unicycle { radius } => parts.unicycle(radius, c, wheel),
                GlyphKind::DiffDrive { separation, radius, caster } => {
                    parts.diff_drive(separation, radius, caster, c, wheel)
                }
                GlyphKind::Hopper { hip_angle, leg_angle, upper, lower } => {
                    parts.hopper(hip_angle, leg_angle, upper, lower, c, wheel)
                }
                GlyphKind::Auv { length } => {
                    if positive(length) {
                        parts.part(Prim::Torpedo, DVec3::ZERO, DQuat::IDENTITY, DVec3::splat(length), c);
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
                        parts.part(prim, DVec3::ZERO, DQuat::IDENTITY, DVec3::splat(span), c);
                    }
                }
                GlyphKind::Marker { radius } => {
                    if positive(radius) {
                        parts.part(Prim::Sphere, DVec3::ZERO, DQuat::IDENTITY, DVec3::splat(radius), c);
                    }
                }
            }
        }
    }

    /// Moves the opaque darts of primitives with at least `batch_min` instances into the batch
    /// (transformed here, the four-corner darts as indexed quads first, then the one-triangle
    /// ones), uploads it, and appends the remaining instances to `instances`, by primitive.
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        batch_min: usize,
        instances: &mut Vec<MeshInstance>,
    ) {
        self.scratch_batch.clear();
        self.batched = [0; 2];
        for (k, (prim, corners)) in
            [(Prim::AircraftDart, &mesh::DART[..]), (Prim::AircraftTriangle, &mesh::DART_TRIANGLE[..])]
                .into_iter()
                .enumerate()
        {
            let darts = &mut self.scratch_prims[prim as usize];
            if darts.len() < batch_min {
                continue;
            }
            self.batched[k] = darts.len() as u32;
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
        let n_darts = self.batched[0];
        if n_darts > self.batch_quads {
            self.batch_quads = n_darts.next_power_of_two().max(1024);
            let idx: Vec<u32> = (0..self.batch_quads).flat_map(|k| [0u32, 1, 2, 0, 2, 3].map(|i| 4 * k + i)).collect();
            self.batch_indices.write(device, queue, bytemuck::cast_slice(&idx));
        }
        self.batch_vertices.write(device, queue, bytemuck::cast_slice(&self.scratch_batch));
        for (k, v) in self.scratch_prims.iter().enumerate() {
            let start = instances.len() as u32;
            instances.extend_from_slice(v);
            self.ranges[k] = (start, instances.len() as u32);
        }
    }

    /// Draws the dart batch, then the opaque glyphs, then the translucent ones (shadows,
    /// ghosts) without depth writes. `instances` is the mesh instance buffer.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, instances: &wgpu::Buffer) {
        let [n_darts, n_triangles] = self.batched;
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
        let stride = std::mem::size_of::<MeshInstance>() as u64;
        for (pipe, ranges) in [(&self.mesh, &self.ranges[..PRIM_COUNT]), (&self.mesh_blend, &self.ranges[PRIM_COUNT..])]
        {
            pass.set_pipeline(pipe);
            for (k, &(start, end)) in ranges.iter().enumerate() {
                if end == start {
                    continue;
                }
                if let Some(m) = &self.prims[k] {
                    let (a, b) = (u64::from(start) * stride, u64::from(end) * stride);
                    m.draw(pass, instances.slice(a..b), end - start);
                }
            }
        }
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
    #[inline]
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

    /// A car of `wheelbase` l (body origin at the rear axle), front wheels steered by `steer`.
    fn car(&mut self, wheelbase: f64, steer: f64, c: Rgba, wheel: Rgba) {
        if !positive(wheelbase) {
            return;
        }
        let id = DQuat::IDENTITY;
        let light = mix(c, [1.0, 1.0, 1.0, 1.0], 0.45);
        let l = wheelbase;
        let steer = if steer.is_finite() { steer } else { 0.0 };
        let r = 0.17 * l;
        let track = 0.31 * l;
        let tyre = DVec3::new(r, 0.12 * l, r);
        self.shadow(DVec3::new(0.51 * l, 0.0, 0.0), 0.95 * l, 0.45 * l);
        // Body: from 0.28 l behind the rear axle to 0.3 l ahead of the front one.
        self.part(Prim::Box, DVec3::new(0.51 * l, 0.0, 0.22 * l), id, DVec3::new(1.58 * l, 0.5 * l, 0.24 * l), c);
        // Cabin, set back, in a lighter shade.
        self.part(Prim::Box, DVec3::new(0.36 * l, 0.0, 0.42 * l), id, DVec3::new(0.72 * l, 0.44 * l, 0.17 * l), light);
        // Heading: a white arrow on the bonnet.
        self.part(
            Prim::Cone,
            DVec3::new(0.84 * l, 0.0, 0.345 * l),
            id,
            DVec3::new(0.42 * l, 0.17 * l, 0.008 * l),
            [0.97, 0.97, 0.97, 1.0],
        );
        for side in [-1.0, 1.0] {
            self.part(Prim::Wheel, DVec3::new(0.0, side * track, r), id, tyre, wheel);
            self.part(Prim::Wheel, DVec3::new(l, side * track, r), DQuat::from_rotation_z(steer), tyre, wheel);
        }
    }

    /// A unicycle of wheel `radius` r with a frame, a seat and a heading arrow on the ground.
    fn unicycle(&mut self, radius: f64, c: Rgba, wheel: Rgba) {
        if !positive(radius) {
            return;
        }
        let id = DQuat::IDENTITY;
        let light = mix(c, [1.0, 1.0, 1.0, 1.0], 0.45);
        let r = radius;
        self.shadow(DVec3::ZERO, 0.7 * r, 0.35 * r);
        self.part(Prim::Wheel, DVec3::new(0.0, 0.0, r), id, DVec3::new(r, 0.28 * r, r), wheel);
        for side in [-1.0, 1.0] {
            self.part(
                Prim::Box,
                DVec3::new(0.0, side * 0.2 * r, 1.5 * r),
                id,
                DVec3::new(0.1 * r, 0.06 * r, 1.0 * r),
                c,
            );
        }
        self.part(Prim::Box, DVec3::new(0.0, 0.0, 2.02 * r), id, DVec3::new(0.14 * r, 0.46 * r, 0.08 * r), c);
        self.part(Prim::Box, DVec3::new(0.0, 0.0, 2.2 * r), id, DVec3::new(0.08 * r, 0.08 * r, 0.3 * r), c);
        self.part(Prim::Box, DVec3::new(0.05 * r, 0.0, 2.37 * r), id, DVec3::new(0.75 * r, 0.3 * r, 0.1 * r), light);
        // Heading: a flat arrow on the ground ahead of the wheel.
        self.part(Prim::Cone, DVec3::new(1.15 * r, 0.0, 0.01 * r), id, DVec3::new(0.8 * r, 0.4 * r, 0.01 * r), c);
    }

    /// A differential-drive robot: a chassis from behind the axle to the caster, two wheels
    /// `separation` b apart of `radius` r, a ball caster `caster` ahead, a heading arrow on top.
    fn diff_drive(&mut self, separation: f64, radius: f64, caster: f64, c: Rgba, wheel: Rgba) {
        if !(positive(separation) && positive(radius) && positive(caster)) {
            return;
        }
        let id = DQuat::IDENTITY;
        let light = mix(c, [1.0, 1.0, 1.0, 1.0], 0.45);
        let (b, r) = (separation, radius);
        let len = caster + 1.4 * r;
        let mid = 0.5 * caster;
        let width = 0.78 * b;
        self.shadow(DVec3::new(mid, 0.0, 0.0), 0.6 * len, 0.55 * b);
        self.part(Prim::Box, DVec3::new(mid, 0.0, 1.1 * r), id, DVec3::new(len, width, 0.5 * r), c);
        self.part(
            Prim::Box,
            DVec3::new(mid - 0.1 * len, 0.0, 1.5 * r),
            id,
            DVec3::new(0.5 * len, 0.6 * width, 0.3 * r),
            light,
        );
        self.part(
            Prim::Cone,
            DVec3::new(mid + 0.25 * len, 0.0, 1.37 * r),
            id,
            DVec3::new(0.3 * len, 0.25 * width, 0.01 * r),
            [0.97, 0.97, 0.97, 1.0],
        );
        for side in [-1.0, 1.0] {
            self.part(Prim::Wheel, DVec3::new(0.0, side * 0.5 * b, r), id, DVec3::new(r, 0.18 * b, r), wheel);
        }
        let ball = (0.4 * r).min(0.25 * b);
        self.part(Prim::Sphere, DVec3::new(caster, 0.0, ball), id, DVec3::splat(ball), wheel);
    }

    /// The hopping robot (1.2.3): a leg of `upper` + `lower` at `leg_angle` φ from the
    /// horizontal, a body turned by `hip_angle` θ.
    fn hopper(&mut self, hip_angle: f64, leg_angle: f64, upper: f64, lower: f64, c: Rgba, wheel: Rgba) {
        let s = upper + lower;
        if !(positive(s) && upper.is_finite() && lower.is_finite() && upper >= 0.0 && lower >= 0.0) {
            return;
        }
        let id = DQuat::IDENTITY;
        let light = mix(c, [1.0, 1.0, 1.0, 1.0], 0.45);
        let phi = if leg_angle.is_finite() { leg_angle } else { std::f64::consts::FRAC_PI_2 };
        let theta = if hip_angle.is_finite() { hip_angle } else { 0.0 };
        // The leg points down at φ from the horizontal, in the body x–z plane.
        let q_leg = DQuat::from_rotation_y(phi);
        self.shadow(DVec3::ZERO, 0.4 * s, 0.25 * s);
        let d = q_leg * DVec3::X;
        if upper > 0.0 {
            self.part(Prim::Box, d * (0.5 * upper), q_leg, DVec3::new(upper, 0.1 * s, 0.1 * s), c);
        }
        if lower > 0.0 {
            self.part(Prim::Box, d * (upper + 0.5 * lower), q_leg, DVec3::new(lower, 0.05 * s, 0.05 * s), wheel);
        }
        self.part(Prim::Sphere, d * s, id, DVec3::splat(0.05 * s), wheel);
        // Body: perpendicular to the leg for θ = 0, turned by θ about the body y axis.
        let q_body = DQuat::from_rotation_y(phi - std::f64::consts::FRAC_PI_2 + theta);
        self.part(Prim::Box, DVec3::ZERO, q_body, DVec3::new(0.55 * s, 0.3 * s, 0.22 * s), light);
        self.part(
            Prim::Cone,
            q_body * DVec3::new(0.27 * s, 0.0, 0.0),
            q_body,
            DVec3::new(0.18 * s, 0.09 * s, 0.09 * s),
            c,
        );
        self.part(Prim::Sphere, DVec3::ZERO, id, DVec3::splat(0.07 * s), wheel);
    }
}
