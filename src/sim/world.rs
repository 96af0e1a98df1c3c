//! The underwater world of chapter 6: a water column between the sea surface (depth 0) and the
//! seabed (depth `d`), elliptic-paraboloid hills growing from the seabed, and spheres.
//!
//! z points down (depth). A hill with peak `(xp, yp, zp)` has the surface
//! `z − zp = (x − xp)²/m² + (y − yp)²/n²` (section 6.1.2) and occupies the points below it and
//! above the seabed: `s(x, y, z) ≤ 0` and `z ≤ d`, with `s` of (6.1.3) (`s > 0` outside). `s` has
//! the unit of depth: it is the vertical gap from the point down to the hill's surface.
//!
//! Obstacles may move with a constant velocity: [`Hill::at`] and [`Sphere::at`] give them at time
//! `t` (`position(t) = position(0) + velocity · t`).
//!
//! [`World::clearance`] is a signed Euclidean distance estimate (negative inside): exact for
//! spheres; for a hill outside it is the exact distance to the unclipped paraboloid (a lower bound
//! of the distance to the clipped hill, exact whenever the nearest surface point lies above the
//! seabed); inside it is the first-order estimate `s/|∇s|` capped by the distance to the seabed
//! face. Everything here is plain f64 geometry. [`Hill::mesh`] tessellates a hill (for the
//! renderer and for parry) with a bound of its tessellation error, and [`parry_path_check`] checks
//! a travelled path independently with parry3d-f64 shapes of the same obstacles.

use serde::{Deserialize, Serialize};

use crate::sim::params::{ParamMeta, ParamVisitor, Tunable};
use crate::sim::SimError;

/// Most steps of the nearest-point search in [`Hill::distance`] (safeguarded Newton: a step that
/// would leave the bracket halves it instead).
const DISTANCE_BISECTIONS: usize = 100;

/// An elliptic-paraboloid hill growing from the seabed (section 6.1.2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Hill {
    /// Peak x position `xp` at t = 0, m.
    pub xp: f64,
    /// Peak y position `yp` at t = 0, m.
    pub yp: f64,
    /// Peak depth `zp` at t = 0, m (0 = surface; must lie in `[0, d)`).
    pub zp: f64,
    /// Width parameter `m` along x, √m: the seabed ellipse has semi-axis `m √(d − zp)` (larger: wider).
    pub m: f64,
    /// Width parameter `n` along y, √m: the seabed ellipse has semi-axis `n √(d − zp)` (larger: wider).
    pub n: f64,
    /// Velocity of the whole hill, m/s (zero for the text's static hills).
    pub velocity: [f64; 3],
}

impl Default for Hill {
    /// The hill of Table 6.1's scenario: `(50, 50, 36)`, `m = 4`, `n = 2`.
    fn default() -> Self {
        Hill { xp: 50.0, yp: 50.0, zp: 36.0, m: 4.0, n: 2.0, velocity: [0.0; 3] }
    }
}

/// The ellipse where a hill meets the seabed: `(x − cx)²/a² + (y − cy)²/b² = 1` (section 6.2.2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeabedEllipse {
    /// Centre `(xp, yp)`, m.
    pub center: [f64; 2],
    /// Semi-axes `(m √(d − zp), n √(d − zp))`, m.
    pub semi_axes: [f64; 2],
}

impl SeabedEllipse {
    /// The point at angle `α`: `(xp + m√(d − zp) cos α, yp + n√(d − zp) sin α)` (section 6.2.2).
    pub fn point(&self, alpha: f64) -> [f64; 2] {
        [self.center[0] + self.semi_axes[0] * alpha.cos(), self.center[1] + self.semi_axes[1] * alpha.sin()]
    }

    /// The x interval `[xp − m√(d − zp), xp + m√(d − zp)]` over which the hill can be hit.
    pub fn x_range(&self) -> (f64, f64) {
        (self.center[0] - self.semi_axes[0], self.center[0] + self.semi_axes[0])
    }

    /// True when `(x, y)` lies inside or on the ellipse.
    pub fn contains(&self, x: f64, y: f64) -> bool {
        let u = (x - self.center[0]) / self.semi_axes[0];
        let v = (y - self.center[1]) / self.semi_axes[1];
        u * u + v * v <= 1.0
    }
}

impl Hill {
    /// A static hill with peak `(xp, yp, zp)` and widths `m`, `n`.
    pub fn new(xp: f64, yp: f64, zp: f64, m: f64, n: f64) -> Self {
        Hill { xp, yp, zp, m, n, velocity: [0.0; 3] }
    }

    /// The hill moved to time `t` (its peak at `peak + velocity · t`).
    pub fn at(&self, t: f64) -> Hill {
        Hill {
            xp: self.xp + self.velocity[0] * t,
            yp: self.yp + self.velocity[1] * t,
            zp: self.zp + self.velocity[2] * t,
            ..*self
        }
    }

    /// `s(x, y, z) = (x − xp)²/m² + (y − yp)²/n² − (z − zp)` of (6.1.3): positive outside, in m.
    pub fn s(&self, p: [f64; 3]) -> f64 {
        let u = (p[0] - self.xp) / self.m;
        let v = (p[1] - self.yp) / self.n;
        u * u + v * v - (p[2] - self.zp)
    }

    /// Depth of the hill's top surface above `(x, y)`: `min(zp + (x−xp)²/m² + (y−yp)²/n², d)`.
    pub fn surface_depth(&self, x: f64, y: f64, depth: f64) -> f64 {
        let u = (x - self.xp) / self.m;
        let v = (y - self.yp) / self.n;
        (self.zp + u * u + v * v).min(depth)
    }

    /// The seabed ellipse of section 6.2.2, where the hill meets `z = d`.
    pub fn seabed_ellipse(&self, depth: f64) -> SeabedEllipse {
        let r = (depth - self.zp).max(0.0).sqrt();
        SeabedEllipse { center: [self.xp, self.yp], semi_axes: [self.m * r, self.n * r] }
    }

    /// True when `p` lies inside or on the hill clipped at the seabed: `s ≤ 0` and `z ≤ d`.
    pub fn contains(&self, p: [f64; 3], depth: f64) -> bool {
        self.s(p) <= 0.0 && p[2] <= depth
    }

    /// Either a lower bound of [`Hill::distance`] at `p` or a value ≥ `cap`: every point of the
    /// paraboloid within `cap` of `p` lies no deeper than `z + cap`, so inside the box x ∈ xp ± a,
    /// y ∈ yp ± b, z ∈ [zp, z + cap] with (a, b) = (m, n)·√(z + cap − zp); the distance to that box
    /// is returned (0 inside it, and for an infinite `cap`).
    pub fn distance_lower_bound(&self, p: [f64; 3], cap: f64) -> f64 {
        if !cap.is_finite() {
            return 0.0;
        }
        let zmax = p[2] + cap;
        let r = (zmax - self.zp).max(0.0).sqrt();
        let (a, b) = (self.m * r, self.n * r);
        let gap = |v: f64, lo: f64, hi: f64| (lo - v).max(v - hi).max(0.0);
        let (gx, gy, gz) =
            (gap(p[0], self.xp - a, self.xp + a), gap(p[1], self.yp - b, self.yp + b), gap(p[2], self.zp, zmax));
        (gx * gx + gy * gy + gz * gz).sqrt()
    }

    /// Signed Euclidean distance estimate from `p` to the hill clipped at depth `depth` (negative
    /// inside); see the module docs for what is exact.
    pub fn distance(&self, p: [f64; 3], depth: f64) -> f64 {
        let s = self.s(p);
        let dx = p[0] - self.xp;
        let dy = p[1] - self.yp;
        let (m2, n2) = (self.m * self.m, self.n * self.n);
        if s <= 0.0 {
            let g = [2.0 * dx / m2, 2.0 * dy / n2, -1.0];
            let grad = (g[0] * g[0] + g[1] * g[1] + 1.0).sqrt();
            let est = s / grad;
            return if p[2] <= depth { est.max(p[2] - depth) } else { (p[2] - depth).max(est.abs()) };
        }
        // Outside: the nearest point q satisfies q − p = λ ∇s(q), i.e.
        // q_x − xp = dx/(1 − 2λ/m²), q_y − yp = dy/(1 − 2λ/n²), q_z = z − λ, with λ ∈ [−s, 0]
        // the unique root of g(λ) = (q_x−xp)²/m² + (q_y−yp)²/n² − (q_z − zp) (increasing in λ).
        // Safeguarded Newton on the bracket [−s, 0]: g' = 4q_x²/(m⁴a) + 4q_y²/(n⁴b) + 1 > 0 with
        // a = 1 − 2λ/m², b = 1 − 2λ/n²; a step leaving the bracket bisects instead. Converges in
        // a handful of steps where plain bisection took ~50.
        let (mut lo, mut hi) = (-s, 0.0);
        let mut lam = 0.5 * (lo + hi);
        for _ in 0..DISTANCE_BISECTIONS {
            let (a, b) = (1.0 - 2.0 * lam / m2, 1.0 - 2.0 * lam / n2);
            let (qx, qy) = (dx / a, dy / b);
            let gv = qx * qx / m2 + qy * qy / n2 - (p[2] - lam - self.zp);
            if gv > 0.0 {
                hi = lam;
            } else {
                lo = lam;
            }
            let dg = 4.0 * qx * qx / (m2 * m2 * a) + 4.0 * qy * qy / (n2 * n2 * b) + 1.0;
            let mut next = lam - gv / dg;
            if !(next > lo && next < hi) {
                next = 0.5 * (lo + hi);
            }
            let done = (next - lam).abs() <= 4.0 * f64::EPSILON * (1.0 + s) || hi - lo <= f64::EPSILON * (1.0 + s);
            lam = next;
            if done {
                break;
            }
        }
        let ex = dx / (1.0 - 2.0 * lam / m2) - dx;
        let ey = dy / (1.0 - 2.0 * lam / n2) - dy;
        (ex * ex + ey * ey + lam * lam).sqrt()
    }

    /// Checks the hill against a water column of depth `depth`: finite values, `m, n > 0`, the
    /// peak in the water (`0 ≤ zp < d`, a peak at or below the seabed is no hill, one above the
    /// surface is outside the water). `name` prefixes the field names in errors.
    pub fn validate(&self, depth: f64, name: impl std::fmt::Display) -> Result<(), SimError> {
        for (field, v) in [("xp", self.xp), ("yp", self.yp), ("zp", self.zp)] {
            if !v.is_finite() {
                return Err(SimError::invalid(&format!("{name}.{field}"), "a finite number", v));
            }
        }
        for (field, v) in [("m", self.m), ("n", self.n)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(SimError::invalid(&format!("{name}.{field}"), "a number > 0", v));
            }
        }
        if !(self.zp >= 0.0 && self.zp < depth) {
            return Err(SimError::invalid(
                &format!("{name}.zp"),
                &format!("a peak depth in [0, {depth}) (inside the water)"),
                self.zp,
            ));
        }
        if self.velocity.iter().any(|v| !v.is_finite()) {
            return Err(SimError::invalid(
                &format!("{name}.velocity"),
                "finite numbers",
                format!("{:?}", self.velocity),
            ));
        }
        Ok(())
    }
}

impl Tunable for Hill {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        v.real(ParamMeta::new("xp", "m", -1000.0, 1000.0, "peak x position"), &mut self.xp);
        v.real(ParamMeta::new("yp", "m", -1000.0, 1000.0, "peak y position"), &mut self.yp);
        v.real(ParamMeta::new("zp", "m", 0.0, 1000.0, "peak depth (0 = surface)"), &mut self.zp);
        v.real(ParamMeta::positive("m", "√m", 0.0, 100.0, "width along x: seabed semi-axis m√(d − zp)"), &mut self.m);
        v.real(ParamMeta::positive("n", "√m", 0.0, 100.0, "width along y: seabed semi-axis n√(d − zp)"), &mut self.n);
        for (i, (name, label)) in [("velocity.0", "vx"), ("velocity.1", "vy"), ("velocity.2", "vz")].iter().enumerate()
        {
            v.real(ParamMeta::new(name, "m/s", -10.0, 10.0, "hill velocity").labelled(label), &mut self.velocity[i]);
        }
    }
}

/// A spherical obstacle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Sphere {
    /// Centre at t = 0, m (z is depth).
    pub center: [f64; 3],
    /// Radius, m (> 0).
    pub radius: f64,
    /// Velocity of the centre, m/s.
    pub velocity: [f64; 3],
}

impl Default for Sphere {
    fn default() -> Self {
        Sphere { center: [50.0, 50.0, 50.0], radius: 5.0, velocity: [0.0; 3] }
    }
}

impl Sphere {
    /// The sphere moved to time `t`.
    pub fn at(&self, t: f64) -> Sphere {
        let c = self.center;
        let v = self.velocity;
        Sphere { center: [c[0] + v[0] * t, c[1] + v[1] * t, c[2] + v[2] * t], ..*self }
    }

    /// Signed distance from `p` to the sphere (negative inside), m.
    pub fn distance(&self, p: [f64; 3]) -> f64 {
        let d = [p[0] - self.center[0], p[1] - self.center[1], p[2] - self.center[2]];
        (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() - self.radius
    }

    /// True when `p` lies inside or on the sphere.
    pub fn contains(&self, p: [f64; 3]) -> bool {
        self.distance(p) <= 0.0
    }

    /// Checks finiteness and `radius > 0`; `name` prefixes the field names in errors.
    pub fn validate(&self, name: impl std::fmt::Display) -> Result<(), SimError> {
        if self.center.iter().chain(self.velocity.iter()).any(|v| !v.is_finite()) {
            return Err(SimError::invalid(&format!("{name}.center"), "finite numbers", format!("{:?}", self.center)));
        }
        if !(self.radius.is_finite() && self.radius > 0.0) {
            return Err(SimError::invalid(&format!("{name}.radius"), "a number > 0", self.radius));
        }
        Ok(())
    }
}

/// Which obstacle of a [`World`]: its list and index.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObstacleId {
    /// `World::hills[i]`.
    Hill(usize),
    /// `World::spheres[i]`.
    Sphere(usize),
}

/// Counted from 1 ("hill 1" is `Hill(0)`), as the text and the app number obstacles.
impl std::fmt::Display for ObstacleId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ObstacleId::Hill(i) => write!(f, "hill {}", i + 1),
            ObstacleId::Sphere(i) => write!(f, "sphere {}", i + 1),
        }
    }
}

/// The water column with its obstacles (z down: 0 = surface, `depth` = seabed).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct World {
    /// Seabed depth `d`, m (> 0).
    pub depth: f64,
    /// Hills growing from the seabed.
    pub hills: Vec<Hill>,
    /// Spherical obstacles.
    pub spheres: Vec<Sphere>,
}

impl Default for World {
    /// The 100 m deep world of Table 6.1 with its one hill.
    fn default() -> Self {
        World { depth: 100.0, hills: vec![Hill::default()], spheres: Vec::new() }
    }
}

impl World {
    /// Checks the depth and every obstacle (`hills.i.field`, `spheres.i.field` in errors).
    pub fn validate(&self) -> Result<(), SimError> {
        if !(self.depth.is_finite() && self.depth > 0.0) {
            return Err(SimError::invalid("depth", "a number > 0", self.depth));
        }
        // The names are formatted only for an error (the planner validates on every replan).
        for (i, h) in self.hills.iter().enumerate() {
            h.validate(self.depth, format_args!("hills.{i}"))?;
        }
        for (i, s) in self.spheres.iter().enumerate() {
            s.validate(format_args!("spheres.{i}"))?;
        }
        Ok(())
    }

    /// True when `p` lies between the surface and the seabed (`0 ≤ z ≤ d`).
    pub fn in_water(&self, p: [f64; 3]) -> bool {
        p[2] >= 0.0 && p[2] <= self.depth
    }

    /// True when `p` lies inside (or on) any obstacle at time `t`.
    pub fn inside(&self, p: [f64; 3], t: f64) -> bool {
        self.hills.iter().any(|h| h.at(t).contains(p, self.depth)) || self.spheres.iter().any(|s| s.at(t).contains(p))
    }

    /// Smallest signed distance estimate from `p` to any obstacle at time `t` (negative inside;
    /// `+∞` without obstacles). Hills: see the module docs; the surface and seabed are not obstacles.
    pub fn clearance(&self, p: [f64; 3], t: f64) -> f64 {
        self.clearance_below(p, t, f64::INFINITY)
    }

    /// [`World::clearance`] when it is below `cap`, otherwise some value ≥ `cap` (hills whose
    /// bounding box is at least `cap` away are not measured exactly): the cheap form of a running
    /// minimum.
    pub fn clearance_below(&self, p: [f64; 3], t: f64, cap: f64) -> f64 {
        let mut best = cap;
        for h in &self.hills {
            let h = h.at(t);
            if h.distance_lower_bound(p, best) < best {
                best = best.min(h.distance(p, self.depth));
            }
        }
        for s in &self.spheres {
            best = best.min(s.at(t).distance(p));
        }
        best
    }
}

impl Tunable for World {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        v.real(ParamMeta::positive("depth", "m", 0.0, 10_000.0, "seabed depth d"), &mut self.depth);
        for (i, h) in self.hills.iter_mut().enumerate() {
            v.begin_group(&format!("hills.{i}"));
            h.visit(v);
            v.end_group();
        }
    }
}

/// A triangle mesh of a hill clipped at the seabed, for the renderer and for parry (world
/// frame, z down): the top surface on a polar grid of the seabed ellipse plus the flat seabed cap.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct HillMesh {
    /// Vertex positions, m. The top surface's vertices lie on the paraboloid; the cap repeats the rim.
    pub vertices: Vec<[f64; 3]>,
    /// Unit outward normals per vertex (the analytic `∇s/|∇s|` on the top, `+z` on the cap).
    pub normals: Vec<[f64; 3]>,
    /// Triangles, counter-clockwise seen from outside.
    pub indices: Vec<[u32; 3]>,
    /// A bound of how far a point of the true clipped hill can lie from the mesh's solid, m:
    /// `max (e·H e)/6` over the top's edges (the linear interpolation error of the quadratic
    /// surface, `H = diag(2/m², 2/n²)`) plus the rim's chord sagitta and depth gap.
    pub tessellation_error: f64,
}

impl Hill {
    /// The mesh of the hill at t = 0 clipped at `depth`, `rings ≥ 1` rings and `sectors ≥ 3`
    /// sectors on the seabed ellipse (vertices inscribed: the mesh's solid lies inside the hill).
    pub fn mesh(&self, depth: f64, rings: usize, sectors: usize) -> HillMesh {
        let (rings, sectors) = (rings.max(1), sectors.max(3));
        let e = self.seabed_ellipse(depth);
        let [a, b] = e.semi_axes;
        let h = (depth - self.zp).max(0.0);
        let mut m = HillMesh::default();
        let normal = |x: f64, y: f64| {
            let g = [2.0 * (x - self.xp) / (self.m * self.m), 2.0 * (y - self.yp) / (self.n * self.n), -1.0];
            let l = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
            [g[0] / l, g[1] / l, g[2] / l]
        };
        m.vertices.push([self.xp, self.yp, self.zp]);
        m.normals.push([0.0, 0.0, -1.0]);
        for i in 1..=rings {
            let rho = i as f64 / rings as f64;
            for j in 0..sectors {
                let phi = std::f64::consts::TAU * j as f64 / sectors as f64;
                let (x, y) = (self.xp + a * rho * phi.cos(), self.yp + b * rho * phi.sin());
                let z = if i == rings { depth } else { self.zp + h * rho * rho };
                m.vertices.push([x, y, z]);
                m.normals.push(normal(x, y));
            }
        }
        let v = |i: usize, j: usize| -> u32 {
            if i == 0 {
                0
            } else {
                (1 + (i - 1) * sectors + j % sectors) as u32
            }
        };
        let mut tris = Vec::new();
        for j in 0..sectors {
            tris.push([v(0, 0), v(1, j), v(1, j + 1)]);
        }
        for i in 1..rings {
            for j in 0..sectors {
                tris.push([v(i, j), v(i + 1, j), v(i + 1, j + 1)]);
                tris.push([v(i, j), v(i + 1, j + 1), v(i, j + 1)]);
            }
        }
        // The cap: the rim repeated with the seabed normal, and its centre.
        let cap0 = m.vertices.len() as u32;
        for j in 0..sectors {
            let p = m.vertices[v(rings, j) as usize];
            m.vertices.push(p);
            m.normals.push([0.0, 0.0, 1.0]);
        }
        let centre = m.vertices.len() as u32;
        m.vertices.push([self.xp, self.yp, depth]);
        m.normals.push([0.0, 0.0, 1.0]);
        for j in 0..sectors as u32 {
            tris.push([centre, cap0 + (j + 1) % sectors as u32, cap0 + j]);
        }
        // Orient every triangle outward (its normal along the vertices' outward normals).
        for t in &mut tris {
            let [p0, p1, p2] = [m.vertices[t[0] as usize], m.vertices[t[1] as usize], m.vertices[t[2] as usize]];
            let (u, w) = ([p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]], [p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]]);
            let c = [u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]];
            let nsum = (0..3).fold([0.0; 3], |acc, k| {
                let n = m.normals[t[k] as usize];
                [acc[0] + n[0], acc[1] + n[1], acc[2] + n[2]]
            });
            if c[0] * nsum[0] + c[1] * nsum[1] + c[2] * nsum[2] < 0.0 {
                t.swap(1, 2);
            }
        }
        m.indices = tris;
        // Tessellation error (see the field's doc).
        let (hx, hy) = (2.0 / (self.m * self.m), 2.0 / (self.n * self.n));
        let mut err_top: f64 = 0.0;
        for t in &m.indices[..sectors * (2 * rings - 1)] {
            for (i, k) in [(0, 1), (1, 2), (2, 0)] {
                let (p, q) = (m.vertices[t[i] as usize], m.vertices[t[k] as usize]);
                let (dx, dy) = (p[0] - q[0], p[1] - q[1]);
                err_top = err_top.max((hx * dx * dx + hy * dy * dy) / 6.0);
            }
        }
        let dphi = std::f64::consts::TAU / sectors as f64;
        let chord = 2.0 * a.max(b) * (0.5 * dphi).sin();
        let kappa = if a > 0.0 && b > 0.0 { (a / (b * b)).max(b / (a * a)) } else { 0.0 };
        let rim = chord * chord * kappa / 8.0 + h * (0.5 * dphi).sin().powi(2);
        m.tessellation_error = err_top + rim;
        m
    }
}

/// The result of [`parry_path_check`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathCheck {
    /// Smallest distance from a path sample to an obstacle's parry shape (a sample inside counts 0), m.
    pub min_distance: f64,
    /// Samples inside a parry shape, or closer to a hill mesh than its tessellation error (not
    /// provably outside the true hill).
    pub not_clear: usize,
    /// The largest hill tessellation error used, m.
    pub tessellation_error: f64,
    /// Smallest and largest depth of the samples, m.
    pub depth_range: (f64, f64),
}

/// An independent check of a travelled path with parry3d-f64: every hill as a [`TriMesh`]
/// ([`Hill::mesh`], oriented, for solid point queries) moved to each sample's time, every sphere
/// as a [`Ball`]. A sample is clear of a hill when it lies outside the mesh by more than the mesh's
/// tessellation error (the mesh is inscribed, so that proves it outside the true hill).
///
/// [`TriMesh`]: parry3d_f64::shape::TriMesh
/// [`Ball`]: parry3d_f64::shape::Ball
pub fn parry_path_check(
    world: &World,
    times: &[f64],
    points: &[[f64; 3]],
    rings: usize,
    sectors: usize,
) -> Result<PathCheck, SimError> {
    use parry3d_f64::math::{Pose, Vector};
    use parry3d_f64::query::PointQuery;
    use parry3d_f64::shape::{Ball, TriMesh, TriMeshFlags};
    if times.len() != points.len() {
        return Err(SimError::Dimension(format!("{} times for {} points", times.len(), points.len())));
    }
    let mut meshes = Vec::new();
    let mut tess: f64 = 0.0;
    for (k, h) in world.hills.iter().enumerate() {
        let m = h.mesh(world.depth, rings, sectors);
        tess = tess.max(m.tessellation_error);
        let verts = m.vertices.iter().map(|p| Vector::new(p[0], p[1], p[2])).collect();
        let flags = TriMeshFlags::ORIENTED | TriMeshFlags::MERGE_DUPLICATE_VERTICES;
        let mesh = TriMesh::with_flags(verts, m.indices.clone(), flags)
            .map_err(|e| SimError::invalid(&format!("hills.{k}"), "a hill that tessellates into a closed mesh", e))?;
        meshes.push((mesh, m.tessellation_error, h.velocity));
    }
    let mut out = PathCheck {
        min_distance: f64::INFINITY,
        not_clear: 0,
        tessellation_error: tess,
        depth_range: (f64::INFINITY, f64::NEG_INFINITY),
    };
    for (t, p) in times.iter().zip(points) {
        let pt = Vector::new(p[0], p[1], p[2]);
        out.depth_range = (out.depth_range.0.min(p[2]), out.depth_range.1.max(p[2]));
        let mut clear = true;
        for (mesh, err, v) in &meshes {
            let pose = Pose::from_translation(Vector::new(v[0] * t, v[1] * t, v[2] * t));
            let proj = mesh.project_point(&pose, pt, true);
            let d = if proj.is_inside { 0.0 } else { (proj.point - pt).length() };
            out.min_distance = out.min_distance.min(d);
            clear &= d > *err;
        }
        for s in &world.spheres {
            let c = s.at(*t).center;
            let pose = Pose::from_translation(Vector::new(c[0], c[1], c[2]));
            let d = Ball::new(s.radius).distance_to_point(&pose, pt, true);
            out.min_distance = out.min_distance.min(d);
            clear &= d > 0.0;
        }
        if !clear {
            out.not_clear += 1;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn s_is_positive_outside_and_the_hill_is_clipped_at_the_seabed() {
        let h = Hill::default();
        let d = 100.0;
        assert!(h.s([50.0, 50.0, 30.0]) > 0.0); // above the peak
        assert_eq!(h.s([50.0, 50.0, 36.0]), 0.0); // on the peak
        assert!(h.contains([50.0, 50.0, 40.0], d));
        assert!(!h.contains([50.0, 50.0, 101.0], d)); // below the seabed
                                                      // On the seabed ellipse the surface meets z = d.
        let e = h.seabed_ellipse(d);
        assert_eq!(e.semi_axes, [32.0, 16.0]);
        assert_eq!(e.x_range(), (18.0, 82.0));
        for k in 0..8 {
            let [x, y] = e.point(k as f64 * 0.7);
            assert!(h.s([x, y, d]).abs() < 1e-9);
            assert!(e.contains(x * (1.0 - 1e-12) + 50.0 * 1e-12, y * (1.0 - 1e-12) + 50.0 * 1e-12));
        }
        assert_eq!(h.surface_depth(100.0, 0.0, d), d);
        assert_eq!(h.surface_depth(50.0, 52.0, d), 37.0);
    }

    #[test]
    fn distance_is_exact_outside_and_negative_inside() {
        let h = Hill::default();
        let d = 100.0;
        // Straight above the peak the nearest point is the peak.
        assert!((h.distance([50.0, 50.0, 30.0], d) - 6.0).abs() < 1e-12);
        // Brute force over a fine grid of surface points agrees with the root search.
        let p = [57.0, 46.0, 30.0];
        let mut best = f64::INFINITY;
        for i in 0..=400 {
            for j in 0..=400 {
                let x = 40.0 + 30.0 * i as f64 / 400.0;
                let y = 40.0 + 20.0 * j as f64 / 400.0;
                let z = h.surface_depth(x, y, 1e9);
                let dd = ((x - p[0]).powi(2) + (y - p[1]).powi(2) + (z - p[2]).powi(2)).sqrt();
                best = best.min(dd);
            }
        }
        let got = h.distance(p, d);
        assert!(got <= best + 1e-9 && got > best - 0.05, "{got} vs {best}");
        assert!(h.distance([50.0, 50.0, 40.0], d) < 0.0);
        assert!(h.distance([50.0, 50.0, 99.0], d) >= -1.0 - 1e-12);
        assert!(h.distance(p, d).is_finite());
    }

    #[test]
    fn box_bound_is_below_the_distance_and_the_capped_clearance_agrees() {
        let w = World {
            depth: 100.0,
            hills: vec![Hill::new(50.0, 50.0, 36.0, 4.0, 2.0), Hill::new(20.0, 30.0, 64.0, 3.0, 2.0)],
            spheres: vec![],
        };
        let mut rng = crate::sim::math::rng::Rng::new(0x9e37_79b9_7f4a_7c15);
        let mut u = || rng.uniform(0.0, 1.0);
        for _ in 0..2000 {
            let p = [120.0 * u() - 10.0, 120.0 * u() - 10.0, 100.0 * u()];
            for h in &w.hills {
                let (cap, d) = (60.0 * u(), h.distance(p, 100.0));
                let lb = h.distance_lower_bound(p, cap);
                assert!(lb <= d.max(0.0) + 1e-9 || (lb >= cap && d >= cap), "{p:?}: {lb} {d} {cap}");
            }
            let exact = w.clearance(p, 0.0);
            let cap = 40.0 * u();
            let capped = w.clearance_below(p, 0.0, cap);
            if exact < cap {
                assert_eq!(capped, exact, "{p:?}");
            } else {
                assert!(capped >= cap.min(exact) - 1e-12, "{p:?}");
            }
        }
    }

    #[test]
    fn moving_obstacles_and_world_queries() {
        let mut w = World::default();
        w.hills[0].velocity = [1.0, 0.0, 0.0];
        w.spheres.push(Sphere { center: [0.0, 0.0, 50.0], radius: 2.0, velocity: [0.0, 1.0, 0.0] });
        assert!(w.validate().is_ok());
        assert!(w.inside([50.0, 50.0, 40.0], 0.0));
        assert!(!w.inside([50.0, 50.0, 40.0], 10.0)); // the peak moved to x = 60
        assert!(w.inside([60.0, 50.0, 40.0], 10.0));
        assert!(w.inside([0.0, 10.0, 50.0], 10.0));
        assert!((w.clearance([0.0, 10.0, 45.0], 10.0) - 3.0).abs() < 1e-12);
        assert!(w.in_water([0.0, 0.0, 0.0]) && !w.in_water([0.0, 0.0, 100.5]));
        assert_eq!(World { hills: vec![], ..World::default() }.clearance([0.0; 3], 0.0), f64::INFINITY);
    }

    #[test]
    fn invalid_worlds_name_the_field() {
        let bad = |f: &dyn Fn(&mut World)| {
            let mut w = World::default();
            f(&mut w);
            match w.validate() {
                Err(SimError::InvalidParameter { name, .. }) => name,
                other => panic!("{other:?}"),
            }
        };
        assert_eq!(bad(&|w| w.hills[0].m = 0.0), "hills.0.m");
        assert_eq!(bad(&|w| w.hills[0].n = -1.0), "hills.0.n");
        assert_eq!(bad(&|w| w.hills[0].zp = 100.0), "hills.0.zp");
        assert_eq!(bad(&|w| w.hills[0].zp = -1.0), "hills.0.zp");
        assert_eq!(bad(&|w| w.hills[0].xp = f64::NAN), "hills.0.xp");
        assert_eq!(bad(&|w| w.depth = 0.0), "depth");
        assert_eq!(bad(&|w| w.spheres.push(Sphere { radius: 0.0, ..Sphere::default() })), "spheres.0.radius");
        let w: World = serde_json::from_str(r#"{"depth": 50, "hills": [{"xp": 1, "zp": 20}]}"#).unwrap();
        assert_eq!(w.hills[0].m, 4.0);
        assert!(serde_json::from_str::<World>(r#"{"deep": 50}"#).is_err());
    }

    #[test]
    fn hill_mesh_is_closed_inscribed_and_parry_sees_inside_and_outside() {
        let h = Hill::default();
        let d = 100.0;
        let m = h.mesh(d, 32, 128);
        assert_eq!(m.vertices.len(), m.normals.len());
        for (p, n) in m.vertices.iter().zip(&m.normals) {
            assert!(h.s(*p).abs() < 1e-9 || (p[2] - d).abs() < 1e-12, "{p:?}");
            assert!(((n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt() - 1.0).abs() < 1e-12);
        }
        let coarse = h.mesh(d, 8, 32);
        assert!(coarse.tessellation_error > m.tessellation_error && m.tessellation_error > 0.0);
        // Samples just inside and just outside the true hill, checked by parry on the mesh.
        let w = World::default();
        let inside = [[50.0, 50.0, 40.0], [60.0, 52.0, 99.0]];
        let c = parry_path_check(&w, &[0.0, 0.0], &inside, 32, 128).unwrap();
        assert_eq!((c.not_clear, c.min_distance), (2, 0.0));
        let outside = [[50.0, 50.0, 30.0], [10.0, 10.0, 10.0]];
        let c = parry_path_check(&w, &[0.0, 0.0], &outside, 32, 128).unwrap();
        assert_eq!(c.not_clear, 0);
        assert!((c.min_distance - 6.0).abs() < 1e-9, "{c:?}");
        // A point outside the true hill but closer than the tessellation error is not clear.
        let near = [50.0, 50.0, 36.0 - 0.5 * m.tessellation_error];
        assert_eq!(parry_path_check(&w, &[0.0], &[near], 32, 128).unwrap().not_clear, 1);
        // Moving hills are moved to each sample's time.
        let mut wm = World::default();
        wm.hills[0].velocity = [1.0, 0.0, 0.0];
        assert_eq!(parry_path_check(&wm, &[10.0], &[[60.0, 50.0, 40.0]], 32, 128).unwrap().not_clear, 1);
        assert!(parry_path_check(&w, &[0.0], &[], 8, 8).is_err());
    }
}
