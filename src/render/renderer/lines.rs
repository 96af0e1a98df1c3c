//! Polylines: screen-space-width segment quads, one instance per segment, expanded in the vertex
//! shader (width in pixels, round caps, anti-aliased, dashes from the arc length); solid lines of
//! width ≤ 1 px as native 1-px hairlines, which a software rasteriser sets up far more cheaply.
//! Runs of points within a few pixels on screen are merged first, so long trails cost what they
//! cover, not what they hold; 50,000 points and more are expanded on two threads.

use bytemuck::{Pod, Zeroable};
use glam::DVec3;

use super::buffers::GrowBuffer;
use super::color::{lin, LinCache};
use super::pipeline::{PipelineFactory, PipelineSpec, PLAIN_BUFFERS};
use super::style::Style;
use super::{v4, FrameView};
use crate::sim::draw::{DrawList, Polyline, Rgba, Surface};

/// Polylines holding at least this many points in all are expanded on two threads.
const LINE_THREAD_POINTS: usize = 50_000;

/// One polyline segment: endpoints with arc lengths, linear colour, width and dash flag.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct LineInstance {
    p0: [f32; 4],
    p1: [f32; 4],
    color: [f32; 4],
    params: [f32; 4],
}

/// One vertex of a hairline (native 1-px line list): position relative to the render origin,
/// linear colour.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct HairVertex {
    pos: [f32; 4],
    color: [f32; 4],
}

/// The line pipelines, their buffers and this frame's segments.
pub(super) struct LineLayer {
    line: wgpu::RenderPipeline,
    /// Arrows: the same segments drawn over everything (no depth test).
    overlay: wgpu::RenderPipeline,
    /// Index in `scratch_lines` where this frame's arrow segments start.
    arrows_from: usize,
    /// Polylines of width ≤ 1 px that are not dashed, as native 1-px lines: a software
    /// rasteriser sets up a line far more cheaply than the two triangles of a quad (10,000 UAV
    /// trails: ~100 ms a frame as quads).
    hairline: wgpu::RenderPipeline,
    line_instances: GrowBuffer,
    hair_vertices: GrowBuffer,
    scratch_lines: Vec<LineInstance>,
    scratch_hair: Vec<HairVertex>,
}

impl LineLayer {
    /// Builds the pipelines.
    pub fn new(f: &PipelineFactory<'_>) -> LineLayer {
        use wgpu::CompareFunction as C;
        let device = f.device();
        let m = &f.shaders.line;
        let hair_attrs = wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4];
        let hair_buffers = [Some(wgpu::VertexBufferLayout {
            array_stride: 32,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &hair_attrs,
        })];
        LineLayer {
            line: f.build(
                PipelineSpec::new("nhsim line", m, "vs_line", "fs_line", &PLAIN_BUFFERS)
                    .depth(false, C::GreaterEqual)
                    .blended(),
            ),
            overlay: f.build(
                PipelineSpec::new("nhsim arrow", m, "vs_line", "fs_line", &PLAIN_BUFFERS)
                    .depth(false, C::Always)
                    .blended(),
            ),
            arrows_from: 0,
            hairline: f.build(
                PipelineSpec::new("nhsim hairline", m, "vs_hair", "fs_hair", &hair_buffers)
                    .depth(false, C::GreaterEqual)
                    .lines(),
            ),
            line_instances: GrowBuffer::new(device, "nhsim line instances", wgpu::BufferUsages::VERTEX),
            hair_vertices: GrowBuffer::new(device, "nhsim hairline vertices", wgpu::BufferUsages::VERTEX),
            scratch_lines: Vec::new(),
            scratch_hair: Vec::new(),
        }
    }

    /// Number of polyline segments the last frame drew (after merging sub-pixel runs).
    pub fn segments(&self) -> usize {
        self.scratch_lines.len() + self.scratch_hair.len() / 2
    }

    /// Forgets the last frame's segments.
    pub fn clear(&mut self) {
        self.scratch_lines.clear();
        self.scratch_hair.clear();
        self.arrows_from = 0;
    }

    /// Expands polylines (and the ground axes) into segment instances and hairline vertices.
    pub fn expand(&mut self, list: &DrawList, view: &FrameView, st: &Style) {
        let (camera, origin, frame, w, h) = (&view.camera, view.origin, view.frame, view.width, view.height);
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
            push_ground_axes(&ctx, list, out);
        }
        let hair = &mut self.scratch_hair;
        let expand = |lines: &[Polyline], out: &mut Vec<LineInstance>, hair: &mut Vec<HairVertex>| {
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
            // (`sim::parallel::join`: one after the other on wasm32.)
            crate::sim::parallel::join(|| expand(a, out, hair), || expand(b, &mut out_b, &mut hair_b));
            out.append(&mut out_b);
            hair.append(&mut hair_b);
        } else {
            expand(&list.lines, out, hair);
        }
        let eye = camera.eye();
        let wpp = camera.world_per_pixel(h) * st.pixel_scale;
        self.arrows_from = out.len();
        for a in &list.arrows {
            push_arrow(&ctx, out, a, frame, eye, wpp);
        }
    }

    /// Uploads this frame's segments.
    pub fn upload(&mut self, device: &wgpu::Device, queue: &wgpu::Queue) {
        self.line_instances.write(device, queue, bytemuck::cast_slice(&self.scratch_lines));
        self.hair_vertices.write(device, queue, bytemuck::cast_slice(&self.scratch_hair));
    }

    /// Draws the hairlines, then the wide lines; `quad` holds the indices of one quad.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, quad: &wgpu::Buffer) {
        let n_hair = self.scratch_hair.len() as u32;
        if n_hair > 0 {
            pass.set_pipeline(&self.hairline);
            pass.set_vertex_buffer(0, self.hair_vertices.buffer.slice(..u64::from(n_hair) * 32));
            pass.draw(0..n_hair, 0..1);
        }
        let n_lines = self.scratch_lines.len() as u32;
        let split = (self.arrows_from as u32).min(n_lines);
        if n_lines > 0 {
            pass.set_vertex_buffer(0, self.line_instances.buffer.slice(..u64::from(n_lines) * 64));
            pass.set_index_buffer(quad.slice(..), wgpu::IndexFormat::Uint16);
            if split > 0 {
                pass.set_pipeline(&self.line);
                pass.draw_indexed(0..6, 0, 0..split);
            }
            if n_lines > split {
                pass.set_pipeline(&self.overlay);
                pass.draw_indexed(0..6, 0, split..n_lines);
            }
        }
    }
}

/// Longest arrow head (pixels along the shaft).
const ARROW_HEAD_PX: f64 = 14.0;

/// An arrow's shaft and its head: two strokes from the tip back along the last piece of the
/// shaft, spread across it in the plane that faces the eye, at most [`ARROW_HEAD_PX`] long and at
/// most 40 % of that piece. An arrow shorter than a pixel is a dot.
fn push_arrow(
    ctx: &LineContext,
    out: &mut Vec<LineInstance>,
    a: &crate::sim::draw::Arrow,
    frame: crate::sim::draw::WorldFrame,
    eye: DVec3,
    wpp: f64,
) {
    let pts: Vec<DVec3> = a.points.iter().map(|&p| frame.display(p)).collect();
    if pts.len() < 2 || pts.iter().any(|p| !p.is_finite()) {
        return;
    }
    let (p, q) = (pts[pts.len() - 2], pts[pts.len() - 1]);
    let d = q - p;
    let len = d.length();
    let total: f64 = pts.windows(2).map(|w| (w[1] - w[0]).length()).sum();
    if !(len.is_finite() && total.is_finite()) {
        return;
    }
    if total < wpp || len <= 0.0 {
        ctx.push(out, [q, q + DVec3::splat(wpp * 0.01)].into_iter(), a.color, a.width + 2.0, false);
        return;
    }
    let dir = d / len;
    let to_eye = (eye - q).normalize_or_zero();
    let mut side = dir.cross(to_eye);
    if side.length_squared() < 1e-12 {
        side = dir.any_orthonormal_vector();
    }
    let side = side.normalize();
    let head = (ARROW_HEAD_PX * wpp).min(0.4 * total);
    let back = q - dir * head;
    let mut shaft = pts[..pts.len() - 1].to_vec();
    shaft.push(back + dir * (0.3 * head));
    ctx.push(out, shaft.into_iter(), a.color, a.width, a.dashed);
    let (l, r) = (back + side * (0.45 * head), back - side * (0.45 * head));
    ctx.push(out, [l, q, r].into_iter(), a.color, a.width, false);
}

/// The world x (red), y (green) and z (blue) axes on the list's first ground plane, where they
/// cross it.
fn push_ground_axes(ctx: &LineContext, list: &DrawList, out: &mut Vec<LineInstance>) {
    let Some(Surface::Ground { center, half_extent, spacing }) =
        list.surfaces.iter().find(|s| matches!(s, Surface::Ground { .. }))
    else {
        return;
    };
    let (cx, cy, e) = (center[0], center[1], *half_extent);
    if !([cx, cy, e, *spacing].iter().all(|v| v.is_finite()) && e > 0.0) {
        return;
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::Camera;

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
