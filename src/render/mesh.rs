//! CPU-side triangle meshes: the primitive glyph meshes and the surface meshes.
//!
//! Every triangle is wound counter-clockwise seen from the side its normal points to
//! ([`MeshData::tri`] orders the corners itself), so back faces can be culled.

use bytemuck::{Pod, Zeroable};
use glam::{DVec2, DVec3};

use crate::sim::draw::{Surface, WorldFrame};

/// One mesh vertex as the GPU sees it (40 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct Vertex {
    /// Position (mesh-local).
    pub pos: [f32; 3],
    /// Unit normal (mesh-local).
    pub normal: [f32; 3],
    /// Grid coordinates (surfaces) in grid cells.
    pub uv: [f32; 2],
    /// x: brightness multiplier of the instance colour; y: grid strength (0 = no grid).
    pub aux: [f32; 2],
}

/// The primitive meshes that glyphs are assembled from (index into the renderer's mesh table).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Prim {
    /// Unit cube, centred, side 1.
    Box = 0,
    /// Wheel: cylinder of radius 1 along y, width 1, with lighter hubs.
    Wheel = 1,
    /// Sphere of radius 1.
    Sphere = 2,
    /// Cone along +x: base radius 1 at x = 0, apex at x = 1.
    Cone = 3,
    /// Torpedo-shaped AUV hull with four tail fins, length 1 along x, centred.
    Torpedo = 4,
    /// Fixed-wing aircraft, span 1 along y, nose towards +x.
    Aircraft = 5,
    /// Low-detail aircraft (about 20 triangles) for aircraft a few pixels wide; same size.
    AircraftLow = 6,
    /// A flat dart (4 triangles, both faces) for aircraft under about 10 pixels: the heading
    /// still shows, and 10,000 of them cost what 500 detailed ones do. Same size.
    AircraftDart = 7,
    /// The dart without its tail notch, one triangle (both faces), for aircraft under 4 pixels:
    /// the notch, a fifth of the span deep, would be under a pixel. Same size.
    AircraftTriangle = 8,
}

/// The corners of [`Prim::AircraftDart`] (body frame, span 1): nose, port wing tip, tail notch,
/// starboard wing tip; its triangles are (nose, port, notch) and (nose, notch, stbd).
pub const DART: [DVec3; 4] =
    [DVec3::new(0.36, 0.0, 0.0), DVec3::new(-0.4, 0.5, 0.0), DVec3::new(-0.2, 0.0, 0.0), DVec3::new(-0.4, -0.5, 0.0)];

/// The corners of [`Prim::AircraftTriangle`]: the dart's nose and wing tips.
pub const DART_TRIANGLE: [DVec3; 3] = [DART[0], DART[1], DART[3]];

/// Number of [`Prim`] meshes.
pub const PRIM_COUNT: usize = 9;

/// Indexed triangles under construction.
#[derive(Debug, Clone, Default)]
pub struct MeshData {
    /// Vertices.
    pub vertices: Vec<Vertex>,
    /// Triangle indices.
    pub indices: Vec<u32>,
}

/// f64 → f32 for a vector at the GPU boundary.
fn f3(v: DVec3) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

impl MeshData {
    /// Adds a vertex and returns its index.
    pub fn vertex(&mut self, pos: DVec3, normal: DVec3, uv: DVec2, tint: f64, grid: f64) -> u32 {
        let i = self.vertices.len() as u32;
        self.vertices.push(Vertex {
            pos: f3(pos),
            normal: f3(normal.normalize_or(DVec3::Z)),
            uv: [uv.x as f32, uv.y as f32],
            aux: [tint as f32, grid as f32],
        });
        i
    }

    /// Adds triangle (a, b, c), wound so that it faces the average of its vertex normals.
    pub fn tri(&mut self, a: u32, b: u32, c: u32) {
        let p = |i: u32| {
            let v = self.vertices[i as usize];
            (DVec3::from(v.pos.map(f64::from)), DVec3::from(v.normal.map(f64::from)))
        };
        let ((pa, na), (pb, nb), (pc, nc)) = (p(a), p(b), p(c));
        let face = (pb - pa).cross(pc - pa);
        if face.dot(na + nb + nc) >= 0.0 {
            self.indices.extend_from_slice(&[a, b, c]);
        } else {
            self.indices.extend_from_slice(&[a, c, b]);
        }
    }

    /// Adds a flat convex polygon (corners in order) facing `normal`.
    pub fn flat_polygon(&mut self, corners: &[DVec3], normal: DVec3, tint: f64) {
        let first = self.vertices.len() as u32;
        for &c in corners {
            self.vertex(c, normal, DVec2::ZERO, tint, 0.0);
        }
        for k in 1..corners.len().saturating_sub(1) as u32 {
            self.tri(first, first + k, first + k + 1);
        }
    }

    /// Adds a prism: the convex polygon `base` extruded by `extrude`, flat-shaded.
    pub fn prism(&mut self, base: &[DVec3], extrude: DVec3, tint: f64) {
        let n = base.len();
        if n < 3 {
            return;
        }
        let centroid = base.iter().copied().sum::<DVec3>() / n as f64 + extrude * 0.5;
        let dir = extrude.normalize_or(DVec3::Z);
        let top: Vec<DVec3> = base.iter().map(|&p| p + extrude).collect();
        self.flat_polygon(base, -dir, tint);
        self.flat_polygon(&top, dir, tint);
        for i in 0..n {
            let (a, b) = (base[i], base[(i + 1) % n]);
            let mut normal = (b - a).cross(dir).normalize_or(DVec3::X);
            if normal.dot((a + b) * 0.5 + extrude * 0.5 - centroid) < 0.0 {
                normal = -normal;
            }
            self.flat_polygon(&[a, b, b + extrude, a + extrude], normal, tint);
        }
    }

    /// Adds an axis-aligned box with half sizes `half` around `center`.
    pub fn cuboid(&mut self, center: DVec3, half: DVec3, tint: f64) {
        let base = [
            center + DVec3::new(-half.x, -half.y, -half.z),
            center + DVec3::new(half.x, -half.y, -half.z),
            center + DVec3::new(half.x, half.y, -half.z),
            center + DVec3::new(-half.x, half.y, -half.z),
        ];
        self.prism(&base, DVec3::new(0.0, 0.0, 2.0 * half.z), tint);
    }

    /// Adds a smooth surface of revolution about the x axis through profile points (x, r),
    /// with `segments` around; with `caps`, a profile end with r > 0 is closed by a flat cap.
    pub fn revolution(&mut self, profile: &[(f64, f64)], segments: u32, tint: f64, caps: bool) {
        let m = profile.len();
        if m < 2 {
            return;
        }
        let ring = |phi: f64| DVec3::new(0.0, phi.cos(), phi.sin());
        let mut rows = Vec::with_capacity(m);
        for (k, &(x, r)) in profile.iter().enumerate() {
            // Profile normal from the neighbouring points: perpendicular to the tangent (dx, dr).
            let (x0, r0) = profile[k.saturating_sub(1)];
            let (x1, r1) = profile[(k + 1).min(m - 1)];
            let (dx, dr) = (x1 - x0, r1 - r0);
            let start = self.vertices.len() as u32;
            for s in 0..=segments {
                let phi = std::f64::consts::TAU * f64::from(s) / f64::from(segments);
                let radial = ring(phi);
                let normal = DVec3::new(-dr, 0.0, 0.0) + radial * dx;
                let normal = if normal.length_squared() < 1e-18 {
                    DVec3::new(if k == 0 { 1.0 } else { -1.0 }, 0.0, 0.0)
                } else {
                    normal
                };
                let normal = if dx < 0.0 { -normal } else { normal };
                self.vertex(DVec3::new(x, 0.0, 0.0) + radial * r, normal, DVec2::ZERO, tint, 0.0);
            }
            rows.push(start);
        }
        // The outward normal must point away from the axis: orient by the radial direction.
        for k in 0..m - 1 {
            for s in 0..segments {
                let a = rows[k] + s;
                let b = rows[k] + s + 1;
                let c = rows[k + 1] + s;
                let d = rows[k + 1] + s + 1;
                if profile[k].1 > 0.0 || profile[k + 1].1 > 0.0 {
                    self.tri(a, b, d);
                    self.tri(a, d, c);
                }
            }
        }
        for (k, sign) in [(0usize, -1.0), (m - 1, 1.0)] {
            let (x, r) = profile[k];
            if caps && r > 0.0 {
                let axis_dir = if profile[m - 1].0 >= profile[0].0 { sign } else { -sign };
                let corners: Vec<DVec3> = (0..segments)
                    .map(|s| {
                        let phi = std::f64::consts::TAU * f64::from(s) / f64::from(segments);
                        DVec3::new(x, 0.0, 0.0) + ring(phi) * r
                    })
                    .collect();
                self.flat_polygon(&corners, DVec3::new(axis_dir, 0.0, 0.0), tint);
            }
        }
    }

    /// Adds a disc or ring in the plane y = `y` facing `±y`, radii `r0`..`r1`.
    fn annulus_y(&mut self, y: f64, r0: f64, r1: f64, segments: u32, tint: f64) {
        let normal = DVec3::new(0.0, y.signum(), 0.0);
        let at = |r: f64, s: u32| {
            let phi = std::f64::consts::TAU * f64::from(s) / f64::from(segments);
            DVec3::new(r * phi.cos(), y, r * phi.sin())
        };
        if r0 <= 0.0 {
            let c: Vec<DVec3> = (0..segments).map(|s| at(r1, s)).collect();
            self.flat_polygon(&c, normal, tint);
            return;
        }
        for s in 0..segments {
            let q = [at(r0, s), at(r1, s), at(r1, s + 1), at(r0, s + 1)];
            self.flat_polygon(&q, normal, tint);
        }
    }
}

/// Builds the mesh of a primitive.
pub fn primitive(p: Prim) -> MeshData {
    let mut m = MeshData::default();
    match p {
        Prim::Box => m.cuboid(DVec3::ZERO, DVec3::splat(0.5), 1.0),
        Prim::Wheel => {
            let seg = 20;
            // Tyre: a cylinder along y, smooth side.
            let mut side = MeshData::default();
            side.revolution(&[(-0.5, 1.0), (0.5, 1.0)], seg, 1.0, false);
            // Rotate the x-axis revolution onto the y axis: (x, y, z) -> (y, x, z) mirrors, so
            // use (x, y, z) -> (-y, x, z) (a proper rotation about z).
            let rot = |v: [f32; 3]| [-v[1], v[0], v[2]];
            let base = m.vertices.len() as u32;
            for v in &side.vertices {
                m.vertices.push(Vertex { pos: rot(v.pos), normal: rot(v.normal), ..*v });
            }
            m.indices.extend(side.indices.iter().map(|i| i + base));
            // Side walls: dark tyre ring, lighter hub.
            for y in [-0.5, 0.5] {
                m.annulus_y(y, 0.55, 1.0, seg, 1.0);
                m.annulus_y(y, 0.0, 0.55, seg, 2.6);
            }
        }
        Prim::Sphere => {
            let n = 16;
            let profile: Vec<(f64, f64)> = (0..=n / 2)
                .map(|k| {
                    let t = std::f64::consts::PI * f64::from(k) / f64::from(n / 2);
                    (-t.cos(), t.sin())
                })
                .collect();
            m.revolution(&profile, n, 1.0, true);
            for v in &mut m.vertices {
                let p = DVec3::from(v.pos.map(f64::from)).normalize_or(DVec3::Z);
                v.normal = f3(p);
            }
        }
        Prim::Cone => m.revolution(&[(0.0, 1.0), (1.0, 0.0)], 16, 1.0, true),
        Prim::Torpedo => {
            let mut profile = Vec::new();
            // Tail cone, parallel body, elliptic nose; radius 0.075 (length / diameter ≈ 6.7).
            let r = 0.075;
            profile.push((-0.5, 0.0));
            profile.push((-0.5, 0.012));
            profile.push((-0.42, 0.04));
            profile.push((-0.3, r));
            for k in 0..=6 {
                let t = f64::from(k) / 6.0 * std::f64::consts::FRAC_PI_2;
                profile.push((0.32 + 0.18 * t.sin(), r * t.cos()));
            }
            m.revolution(&profile, 16, 1.0, true);
            // Cruciform tail fins (darker).
            let (x0, x1) = (-0.47, -0.36);
            let (t, span) = (0.006, 0.11);
            m.cuboid(DVec3::new((x0 + x1) / 2.0, 0.0, 0.0), DVec3::new((x1 - x0) / 2.0, t, span), 0.55);
            m.cuboid(DVec3::new((x0 + x1) / 2.0, 0.0, 0.0), DVec3::new((x1 - x0) / 2.0, span, t), 0.55);
            // A small sail on top shows which way is up.
            m.cuboid(DVec3::new(0.12, 0.0, r + 0.015), DVec3::new(0.05, 0.006, 0.02), 0.55);
        }
        Prim::AircraftLow => {
            // Fuselage: a diamond cross-section from nose to tail (8 triangles).
            let (nose, tail) = (DVec3::new(0.33, 0.0, 0.0), DVec3::new(-0.42, 0.0, 0.0));
            let ring = [
                DVec3::new(0.1, 0.0, 0.045),
                DVec3::new(0.1, 0.045, 0.0),
                DVec3::new(0.1, 0.0, -0.045),
                DVec3::new(0.1, -0.045, 0.0),
            ];
            for k in 0..4 {
                let (a, b) = (ring[k], ring[(k + 1) % 4]);
                for end in [nose, tail] {
                    let n = (a - end).cross(b - end);
                    let out_dir = (a + b) * 0.5 - DVec3::new(0.1, 0.0, 0.0);
                    let n = if n.dot(out_dir) < 0.0 { -n } else { n };
                    m.flat_polygon(&[end, a, b], n, 1.0);
                }
            }
            // Wing, tail plane and fin as two-faced plates.
            let plate = |m: &mut MeshData, c: &[DVec3], n: DVec3, tint: f64| {
                m.flat_polygon(c, n, tint);
                m.flat_polygon(c, -n, tint);
            };
            let wing = [
                DVec3::new(0.12, 0.0, 0.0),
                DVec3::new(0.03, 0.5, 0.0),
                DVec3::new(-0.05, 0.5, 0.0),
                DVec3::new(-0.08, 0.0, 0.0),
                DVec3::new(-0.05, -0.5, 0.0),
                DVec3::new(0.03, -0.5, 0.0),
            ];
            plate(&mut m, &wing, DVec3::Z, 1.0);
            let tail_plane = [DVec3::new(-0.3, 0.0, 0.0), DVec3::new(-0.42, 0.17, 0.0), DVec3::new(-0.42, -0.17, 0.0)];
            plate(&mut m, &tail_plane, DVec3::Z, 0.8);
            let fin = [DVec3::new(-0.3, 0.0, 0.02), DVec3::new(-0.42, 0.0, 0.02), DVec3::new(-0.43, 0.0, 0.14)];
            plate(&mut m, &fin, DVec3::Y, 0.8);
        }
        Prim::AircraftDart => {
            // Nose, port wing tip, tail notch, starboard wing tip; lit from either side.
            let [nose, port, notch, stbd] = DART;
            for n in [DVec3::Z, -DVec3::Z] {
                m.flat_polygon(&[nose, port, notch], n, 1.0);
                m.flat_polygon(&[nose, notch, stbd], n, 1.0);
            }
        }
        Prim::AircraftTriangle => {
            for n in [DVec3::Z, -DVec3::Z] {
                m.flat_polygon(&DART_TRIANGLE, n, 1.0);
            }
        }
        Prim::Aircraft => {
            // Fuselage along x.
            m.revolution(
                &[(-0.42, 0.0), (-0.42, 0.015), (-0.2, 0.035), (0.15, 0.045), (0.27, 0.03), (0.33, 0.0)],
                8,
                1.0,
                true,
            );
            // Main wing: tapered, slightly swept, span 1.
            let wing = [
                DVec3::new(0.12, 0.0, -0.008),
                DVec3::new(0.03, 0.5, -0.008),
                DVec3::new(-0.05, 0.5, -0.008),
                DVec3::new(-0.08, 0.0, -0.008),
                DVec3::new(-0.05, -0.5, -0.008),
                DVec3::new(0.03, -0.5, -0.008),
            ];
            m.prism(&wing, DVec3::new(0.0, 0.0, 0.016), 1.0);
            // Tail plane.
            let tail = [
                DVec3::new(-0.3, 0.0, 0.0),
                DVec3::new(-0.37, 0.17, 0.0),
                DVec3::new(-0.42, 0.17, 0.0),
                DVec3::new(-0.42, -0.17, 0.0),
                DVec3::new(-0.37, -0.17, 0.0),
            ];
            m.prism(&tail, DVec3::new(0.0, 0.0, 0.01), 0.8);
            // Fin.
            let fin = [
                DVec3::new(-0.3, -0.005, 0.02),
                DVec3::new(-0.42, -0.005, 0.02),
                DVec3::new(-0.43, -0.005, 0.14),
                DVec3::new(-0.38, -0.005, 0.14),
            ];
            m.prism(&fin, DVec3::new(0.0, 0.01, 0.0), 0.8);
        }
    }
    m
}

/// A surface mesh with coordinates relative to `anchor` (world), or `None` for invalid input.
pub struct SurfaceMesh {
    /// The triangles, relative to `anchor`.
    pub mesh: MeshData,
    /// World point that mesh coordinates are relative to.
    pub anchor: DVec3,
    /// Instance colour (sRGB) to draw it with.
    pub color: [f32; 4],
}

/// Colour of the ground plane (sRGB).
pub const GROUND_COLOR: [f32; 4] = [0.86, 0.87, 0.85, 1.0];

/// Builds the mesh of a surface given in `frame`, in display coordinates ([`WorldFrame::display`]).
pub fn surface(s: &Surface, frame: WorldFrame) -> Option<SurfaceMesh> {
    match s {
        Surface::Ground { center, half_extent, spacing } => {
            let (c, h, sp) = (DVec2::from(*center), *half_extent, *spacing);
            if !(c.is_finite() && h.is_finite() && h > 0.0 && sp.is_finite() && sp > 0.0) {
                return None;
            }
            // Grid coordinates relative to a multiple of 10 cells, so major lines (every 5) stay
            // put and the f32 numbers stay small.
            let period = 10.0 * sp;
            let grid_origin = (c / period).floor() * period;
            let anchor = DVec3::new(c.x, c.y, 0.0);
            // A 4 x 4 grid of quads: few triangles (software rasterisers like large ones), enough
            // for per-vertex fog to look right.
            let n = 4usize;
            let mut m = MeshData::default();
            for j in 0..=n {
                for i in 0..=n {
                    let sx = -1.0 + 2.0 * i as f64 / n as f64;
                    let sy = -1.0 + 2.0 * j as f64 / n as f64;
                    let local = DVec3::new(sx * h, sy * h, 0.0);
                    let world = DVec2::new(c.x + sx * h, c.y + sy * h);
                    let uv = (world - grid_origin) / sp;
                    m.vertex(local, DVec3::Z, uv, 1.0, 1.0);
                }
            }
            let idx = |i: usize, j: usize| (j * (n + 1) + i) as u32;
            for j in 0..n {
                for i in 0..n {
                    m.tri(idx(i, j), idx(i + 1, j), idx(i + 1, j + 1));
                    m.tri(idx(i, j), idx(i + 1, j + 1), idx(i, j + 1));
                }
            }
            Some(SurfaceMesh { mesh: m, anchor, color: GROUND_COLOR })
        }
        Surface::HeightField { origin, step, nx, ny, heights, color } => {
            let (nx, ny) = (*nx, *ny);
            let (o, st) = (DVec2::from(*origin), DVec2::from(*step));
            if nx < 2
                || ny < 2
                || nx.checked_mul(ny) != Some(heights.len())
                || !(o.is_finite() && st.is_finite() && st.x != 0.0 && st.y != 0.0)
            {
                return None;
            }
            let anchor = DVec3::new(
                o.x + st.x * (nx - 1) as f64 * 0.5,
                frame.display(DVec3::Y * (o.y + st.y * (ny - 1) as f64 * 0.5)).y,
                0.0,
            );
            // Display y runs the other way in a z-down world.
            let sy = frame.display(DVec3::Y * st.y).y;
            let h = |i: usize, j: usize| heights[j * nx + i];
            let z = |i: usize, j: usize| frame.display(DVec3::Z * h(i, j)).z;
            let mut m = MeshData::default();
            for j in 0..ny {
                for i in 0..nx {
                    let zc = if z(i, j).is_finite() { z(i, j) } else { 0.0 };
                    let zs = |i2: usize, j2: usize| {
                        let v = z(i2, j2);
                        if v.is_finite() {
                            v
                        } else {
                            zc
                        }
                    };
                    let (i0, i1) = (i.saturating_sub(1), (i + 1).min(nx - 1));
                    let (j0, j1) = (j.saturating_sub(1), (j + 1).min(ny - 1));
                    let dzdx = (zs(i1, j) - zs(i0, j)) / (st.x * (i1 - i0) as f64);
                    let dzdy = (zs(i, j1) - zs(i, j0)) / (sy * (j1 - j0) as f64);
                    let p =
                        DVec3::new(o.x + st.x * i as f64, frame.display(DVec3::Y * o.y).y + sy * j as f64, zc) - anchor;
                    m.vertex(p, DVec3::new(-dzdx, -dzdy, 1.0), DVec2::ZERO, 1.0, 0.0);
                }
            }
            let idx = |i: usize, j: usize| (j * nx + i) as u32;
            let ok = |i: usize, j: usize| h(i, j).is_finite();
            for j in 0..ny - 1 {
                for i in 0..nx - 1 {
                    if ok(i, j) && ok(i + 1, j) && ok(i + 1, j + 1) {
                        m.tri(idx(i, j), idx(i + 1, j), idx(i + 1, j + 1));
                    }
                    if ok(i, j) && ok(i + 1, j + 1) && ok(i, j + 1) {
                        m.tri(idx(i, j), idx(i + 1, j + 1), idx(i, j + 1));
                    }
                }
            }
            Some(SurfaceMesh { mesh: m, anchor, color: *color })
        }
        Surface::Mesh { positions, indices, color } => {
            let pts: Vec<DVec3> = positions.iter().map(|p| frame.display(DVec3::from_array(*p))).collect();
            let n = pts.len();
            if n < 3 || indices.is_empty() || pts.iter().any(|p| !p.is_finite()) {
                return None;
            }
            if indices.iter().any(|t| t.iter().any(|&i| i as usize >= n)) {
                return None;
            }
            let (lo, hi) = pts.iter().fold((pts[0], pts[0]), |(a, b), p| (a.min(*p), b.max(*p)));
            let anchor = (lo + hi) * 0.5;
            // Area-weighted vertex normals (the cross product's length is twice the area).
            let mut normals = vec![DVec3::ZERO; n];
            for t in indices {
                let [a, b, c] = t.map(|i| pts[i as usize]);
                let nrm = (b - a).cross(c - a);
                for &i in t {
                    normals[i as usize] += nrm;
                }
            }
            let mut m = MeshData::default();
            for (p, nrm) in pts.iter().zip(&normals) {
                m.vertex(*p - anchor, nrm.normalize_or(DVec3::Z), DVec2::ZERO, 1.0, 0.0);
            }
            for t in indices {
                m.tri(t[0], t[1], t[2]);
            }
            Some(SurfaceMesh { mesh: m, anchor, color: *color })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every triangle of a closed primitive faces away from its centre (outward winding).
    #[test]
    fn primitives_are_wound_outwards() {
        for p in [Prim::Box, Prim::Wheel, Prim::Sphere] {
            let m = primitive(p);
            assert!(!m.indices.is_empty());
            for t in m.indices.chunks_exact(3) {
                let v = |i: u32| DVec3::from(m.vertices[i as usize].pos.map(f64::from));
                let (a, b, c) = (v(t[0]), v(t[1]), v(t[2]));
                let n = (b - a).cross(c - a);
                let centre = (a + b + c) / 3.0;
                assert!(n.dot(centre) >= -1e-9, "{p:?} triangle faces inwards");
            }
        }
    }

    #[test]
    fn low_detail_aircraft_is_small() {
        let hi = primitive(Prim::Aircraft).indices.len() / 3;
        let lo = primitive(Prim::AircraftLow).indices.len() / 3;
        assert!(lo <= 32 && lo * 3 < hi, "low {lo}, high {hi} triangles");
    }

    #[test]
    fn height_field_skips_bad_input_and_non_finite_samples() {
        let bad = Surface::HeightField {
            origin: [0.0, 0.0],
            step: [1.0, 1.0],
            nx: 3,
            ny: 3,
            heights: vec![0.0; 8],
            color: [1.0; 4],
        };
        assert!(surface(&bad, WorldFrame::ZUp).is_none());
        let mut heights = vec![0.0; 9];
        heights[4] = f64::NAN;
        let s = Surface::HeightField { origin: [0.0, 0.0], step: [1.0, 1.0], nx: 3, ny: 3, heights, color: [1.0; 4] };
        let m = surface(&s, WorldFrame::ZDown).unwrap();
        assert!(m.mesh.vertices.iter().all(|v| v.pos.iter().all(|x| x.is_finite())));
        assert!(!m.mesh.indices.contains(&4), "no triangle may use the NaN sample");
        assert!(!m.mesh.indices.is_empty() && m.mesh.indices.len() < 8 * 3);
    }
}
