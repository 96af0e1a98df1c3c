//! An orbit camera in f64: it looks at `target` from `distance` away, at azimuth `yaw` and
//! elevation `pitch`, z up; and fitting it to a whole run ([`run_bounds`], [`Camera::fit_view`],
//! [`Camera::fitted_to_run`], [`Camera::top_down`]), as the window, `record` and the figures do.

use glam::{DMat4, DVec3, DVec4, Mat4};

use crate::sim::draw::DrawList;
use crate::sim::scenario::Scenario;

/// Number of times at which the run is drawn to find its bounds (camera fit).
pub const FIT_SAMPLES: usize = 24;

/// Closest the camera may come to its target (world units).
const MIN_DISTANCE: f64 = 1e-3;
/// Farthest the camera may go from its target (world units).
const MAX_DISTANCE: f64 = 1e8;
/// Largest |pitch| (rad), just short of straight down or up.
const MAX_PITCH: f64 = 1.5620696805; // 89.5°
/// Near plane as a fraction of the distance.
const NEAR_FRACTION: f64 = 0.01;

/// An orbit camera, z up. The eye is at `target + distance * (cos p cos y, cos p sin y, sin p)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// The point looked at (world).
    pub target: DVec3,
    /// Distance from the eye to the target (world units).
    pub distance: f64,
    /// Azimuth of the eye around the target, from +x towards +y (rad).
    pub yaw: f64,
    /// Elevation of the eye above the target's horizontal plane (rad), within ±89.5°.
    pub pitch: f64,
    /// Vertical field of view (rad).
    pub fov_y: f64,
}

impl Default for Camera {
    /// A three-quarter view from behind and to the right of +x, 12 units away.
    fn default() -> Self {
        Camera { target: DVec3::ZERO, distance: 12.0, yaw: -2.2, pitch: 0.6, fov_y: std::f64::consts::FRAC_PI_4 }
    }
}

impl Camera {
    /// True when every field is finite and the distance and field of view are usable.
    pub fn is_valid(&self) -> bool {
        self.target.is_finite()
            && self.distance.is_finite()
            && self.distance > 0.0
            && self.yaw.is_finite()
            && self.pitch.is_finite()
            && self.fov_y.is_finite()
            && self.fov_y > 1e-4
            && self.fov_y < 3.1
    }

    /// The eye position (world).
    pub fn eye(&self) -> DVec3 {
        self.target + self.distance * self.back()
    }

    /// Unit vector from the target towards the eye.
    fn back(&self) -> DVec3 {
        let (sp, cp) = self.pitch.sin_cos();
        let (sy, cy) = self.yaw.sin_cos();
        DVec3::new(cp * cy, cp * sy, sp)
    }

    /// Rotates the eye around the target by `d_yaw` and `d_pitch` (rad); pitch stays within ±89.5°.
    pub fn orbit(&mut self, d_yaw: f64, d_pitch: f64) {
        if d_yaw.is_finite() {
            self.yaw = (self.yaw + d_yaw).rem_euclid(std::f64::consts::TAU);
        }
        if d_pitch.is_finite() {
            self.pitch = (self.pitch + d_pitch).clamp(-MAX_PITCH, MAX_PITCH);
        }
    }

    /// Moves the target so that the scene follows a mouse drag of (`dx_px`, `dy_px`) pixels
    /// (x right, y down) in a viewport `viewport_h` pixels tall.
    pub fn pan(&mut self, dx_px: f64, dy_px: f64, viewport_h: f64) {
        if !(dx_px.is_finite() && dy_px.is_finite() && viewport_h.is_finite() && viewport_h > 0.0) {
            return;
        }
        let per_px = self.world_per_pixel(viewport_h);
        let (right, up) = self.right_up();
        self.target += (-dx_px * right + dy_px * up) * per_px;
    }

    /// Divides the distance by `factor`: `factor` > 1 moves closer, < 1 moves away.
    pub fn zoom(&mut self, factor: f64) {
        if factor.is_finite() && factor > 0.0 {
            self.distance = (self.distance / factor).clamp(MIN_DISTANCE, MAX_DISTANCE);
        }
    }

    /// Looks at the centre of the box `lo`..`hi` from far enough to see all of it.
    pub fn fit(&mut self, lo: DVec3, hi: DVec3) {
        if !(lo.is_finite() && hi.is_finite()) {
            return;
        }
        self.target = (lo + hi) * 0.5;
        let radius = ((hi - lo).length() * 0.5).max(MIN_DISTANCE);
        let half = (self.fov_y * 0.5).clamp(0.05, 1.5);
        self.distance = (radius / half.sin() * 1.05).clamp(MIN_DISTANCE, MAX_DISTANCE);
    }

    /// Points the camera at the box `lo`..`hi` from far enough that all of it shows in a view of
    /// width / height `aspect` (narrow views need more distance than [`Camera::fit`] gives).
    pub fn fit_view(&mut self, lo: DVec3, hi: DVec3, aspect: f64) {
        self.fit(lo, hi);
        if aspect.is_finite() && aspect > 0.0 && aspect < 1.0 {
            let half_y = (self.fov_y * 0.5).clamp(0.05, 1.5);
            let half_x = (aspect * half_y.tan()).atan();
            if half_x > 1e-6 {
                self.distance *= half_y.sin() / half_x.sin();
            }
        }
    }

    /// The default camera fitted to the whole run of `scenario` for a view of width / height
    /// `aspect` (what a recording uses, fixed over the recording).
    pub fn fitted_to_run(scenario: &dyn Scenario, aspect: f64) -> Camera {
        let mut camera = Camera::default();
        if let Some((lo, hi)) = run_bounds(scenario, FIT_SAMPLES) {
            camera.fit_view(lo, hi, aspect);
        }
        camera
    }

    /// A camera looking straight down (x right, y up on screen) at the box `lo`..`hi`, fitted
    /// with [`Camera::fit_view`] and then brought in until the box's wider side fills the view
    /// (a bounding sphere leaves a flat map small).
    pub fn top_down(lo: DVec3, hi: DVec3, aspect: f64) -> Camera {
        let mut camera = Camera { yaw: -std::f64::consts::FRAC_PI_2, pitch: MAX_PITCH, ..Camera::default() };
        camera.fit_view(lo, hi, aspect);
        let half_h = 0.5 * (hi.y - lo.y);
        let half_w = 0.5 * (hi.x - lo.x);
        let tan = (0.5 * camera.fov_y).tan();
        let need = half_h.max(half_w / aspect.max(1e-3)) / tan * 1.1 + (hi.z - lo.z).max(0.0);
        if need.is_finite() && need > 0.0 {
            camera.distance = camera.distance.min(need);
        }
        camera
    }

    /// Moves the target to `p` (keeps distance and angles); ignores non-finite points.
    pub fn follow(&mut self, p: DVec3) {
        if p.is_finite() {
            self.target = p;
        }
    }

    /// World units per pixel at the target's distance, for a viewport `viewport_h` pixels tall.
    pub fn world_per_pixel(&self, viewport_h: f64) -> f64 {
        2.0 * self.distance * (self.fov_y * 0.5).tan() / viewport_h.max(1.0)
    }

    /// Camera right and up unit vectors (world).
    fn right_up(&self) -> (DVec3, DVec3) {
        let forward = -self.back();
        let right = forward.cross(DVec3::Z).normalize_or(DVec3::X);
        let up = right.cross(forward);
        (right, up)
    }

    /// View matrix for coordinates relative to `origin` (right-handed, looking down -z).
    fn view_relative(&self, origin: DVec3) -> DMat4 {
        let eye = self.eye() - origin;
        let f = -self.back();
        let (s, u) = self.right_up();
        DMat4::from_cols(
            DVec4::new(s.x, u.x, -f.x, 0.0),
            DVec4::new(s.y, u.y, -f.y, 0.0),
            DVec4::new(s.z, u.z, -f.z, 0.0),
            DVec4::new(-s.dot(eye), -u.dot(eye), f.dot(eye), 1.0),
        )
    }

    /// Reversed-Z perspective with an infinite far plane: depth 1 at the near plane, 0 at infinity.
    fn projection(&self, aspect: f64) -> DMat4 {
        let aspect = if aspect.is_finite() && aspect > 0.0 { aspect } else { 1.0 };
        let f = 1.0 / (self.fov_y * 0.5).tan();
        let near = (self.distance * NEAR_FRACTION).max(1e-6);
        DMat4::from_cols(
            DVec4::new(f / aspect, 0.0, 0.0, 0.0),
            DVec4::new(0.0, f, 0.0, 0.0),
            DVec4::new(0.0, 0.0, 0.0, -1.0),
            DVec4::new(0.0, 0.0, near, 0.0),
        )
    }

    /// Projection × view for coordinates relative to `origin` (what the renderer uploads).
    pub(crate) fn view_proj_relative(&self, aspect: f64, origin: DVec3) -> DMat4 {
        self.projection(aspect) * self.view_relative(origin)
    }

    /// Projection × view in world coordinates (wgpu clip space, reversed-Z, infinite far plane).
    pub fn view_proj(&self, aspect: f64) -> Mat4 {
        self.view_proj_relative(aspect, DVec3::ZERO).as_mat4()
    }

    /// Pixel position (x right, y down, origin top-left) of world point `p` in a `w` × `h`
    /// viewport; `None` behind the eye or for non-finite input.
    pub fn project(&self, p: DVec3, w: f64, h: f64) -> Option<[f64; 2]> {
        if !(p.is_finite() && w > 0.0 && h > 0.0) {
            return None;
        }
        let clip = self.view_proj_relative(w / h, self.target) * (p - self.target).extend(1.0);
        if clip.w.is_nan() || clip.w <= 1e-12 {
            return None;
        }
        let x = (clip.x / clip.w + 1.0) * 0.5 * w;
        let y = (1.0 - clip.y / clip.w) * 0.5 * h;
        (x.is_finite() && y.is_finite()).then_some([x, y])
    }

    /// The ray through pixel `px` (x right, y down, origin top-left) of a `w` × `h` viewport:
    /// `(origin, unit direction)` in world coordinates, the inverse of [`Camera::project`]. The
    /// origin is the eye. `None` for non-finite input or an empty viewport.
    pub fn ray(&self, px: [f64; 2], w: f64, h: f64) -> Option<(DVec3, DVec3)> {
        if !(px[0].is_finite() && px[1].is_finite() && w > 0.0 && h > 0.0 && self.is_valid()) {
            return None;
        }
        let ndc_x = 2.0 * px[0] / w - 1.0;
        let ndc_y = 1.0 - 2.0 * px[1] / h;
        let tan_y = (self.fov_y * 0.5).tan();
        let (right, up) = self.right_up();
        let forward = -self.back();
        let dir = forward + ndc_x * tan_y * (w / h) * right + ndc_y * tan_y * up;
        let dir = dir.try_normalize()?;
        Some((self.eye(), dir))
    }

    /// Where the ray through pixel `px` of a `w` × `h` viewport meets the horizontal plane
    /// `z = plane_z` (world); `None` when the ray is parallel to the plane or meets it behind
    /// the eye (dragging on such a plane has nowhere to go).
    pub fn pick_on_plane_z(&self, px: [f64; 2], w: f64, h: f64, plane_z: f64) -> Option<DVec3> {
        let (origin, dir) = self.ray(px, w, h)?;
        if !plane_z.is_finite() || dir.z.abs() < 1e-9 {
            return None;
        }
        let s = (plane_z - origin.z) / dir.z;
        (s > 0.0 && s.is_finite()).then(|| {
            let p = origin + s * dir;
            DVec3::new(p.x, p.y, plane_z)
        })
    }
}

/// The union of the draw-list bounds at `samples` times spread over the scenario's horizon.
pub fn run_bounds(scenario: &dyn Scenario, samples: usize) -> Option<(DVec3, DVec3)> {
    let d = scenario.duration();
    let d = if d.is_finite() { d.max(0.0) } else { 0.0 };
    let n = samples.max(2);
    let mut list = DrawList::default();
    let mut acc: Option<(DVec3, DVec3)> = None;
    for i in 0..n {
        list.clear();
        scenario.draw(d * i as f64 / (n - 1) as f64, &mut list);
        if let Some((lo, hi)) = list.bounds() {
            acc = Some(match acc {
                Some((a, b)) => (a.min(lo), b.max(hi)),
                None => (lo, hi),
            });
        }
    }
    acc
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn target_projects_to_the_centre() {
        let c = Camera { target: DVec3::new(3.0, -2.0, 1.0), ..Camera::default() };
        let p = c.project(c.target, 640.0, 480.0).unwrap();
        assert!((p[0] - 320.0).abs() < 1e-9 && (p[1] - 240.0).abs() < 1e-9, "{p:?}");
    }

    #[test]
    fn up_is_up_and_behind_is_none() {
        let c = Camera::default();
        let above = c.project(DVec3::new(0.0, 0.0, 1.0), 640.0, 480.0).unwrap();
        assert!(above[1] < 240.0);
        assert!(c.project(c.eye() + (c.eye() - c.target), 640.0, 480.0).is_none());
    }

    #[test]
    fn depth_is_reversed() {
        let c = Camera::default();
        let vp = c.view_proj_relative(1.0, DVec3::ZERO);
        let near = vp * (c.eye() + (c.target - c.eye()) * 0.011).extend(1.0);
        let far = vp * (c.target * 2.0 - c.eye()).extend(1.0);
        assert!(near.z / near.w > far.z / far.w);
        assert!(near.z / near.w <= 1.0 && far.z / far.w > 0.0);
    }

    #[test]
    fn pan_moves_the_scene_with_the_mouse() {
        let mut c = Camera::default();
        let p = DVec3::new(1.0, 1.0, 0.0);
        let before = c.project(p, 640.0, 480.0).unwrap();
        c.pan(10.0, 5.0, 480.0);
        let after = c.project(p, 640.0, 480.0).unwrap();
        assert!(after[0] > before[0] && after[1] > before[1], "{before:?} {after:?}");
    }

    #[test]
    fn ray_is_the_inverse_of_project() {
        let cams = [
            Camera::default(),
            Camera { target: DVec3::new(5.0, -3.0, 0.5), distance: 4.0, yaw: 0.7, pitch: 1.2, fov_y: 0.9 },
            Camera { target: DVec3::new(-100.0, 40.0, 2.0), distance: 60.0, yaw: 3.9, pitch: -0.3, fov_y: 0.5 },
        ];
        for c in cams {
            for (w, h) in [(640.0, 480.0), (300.0, 700.0)] {
                for px in [[0.0, 0.0], [w * 0.5, h * 0.5], [w * 0.9, h * 0.2], [17.0, h - 3.0]] {
                    let (o, d) = c.ray(px, w, h).unwrap();
                    assert!((d.length() - 1.0).abs() < 1e-12);
                    assert!((o - c.eye()).length() < 1e-9);
                    for s in [0.5, 3.0, 50.0] {
                        let back = c.project(o + s * d, w, h).unwrap();
                        assert!((back[0] - px[0]).abs() < 1e-6 && (back[1] - px[1]).abs() < 1e-6, "{px:?} {back:?}");
                    }
                }
            }
        }
        assert!(Camera::default().ray([f64::NAN, 0.0], 640.0, 480.0).is_none());
        assert!(Camera::default().ray([1.0, 1.0], 0.0, 480.0).is_none());
    }

    #[test]
    fn picking_on_a_plane_returns_the_projected_point() {
        let c = Camera { target: DVec3::new(1.0, 2.0, 0.0), ..Camera::default() };
        for p in [DVec3::new(1.0, 2.0, 0.0), DVec3::new(3.5, -1.0, 0.0), DVec3::new(0.0, 4.0, 0.75)] {
            let px = c.project(p, 800.0, 600.0).unwrap();
            let q = c.pick_on_plane_z(px, 800.0, 600.0, p.z).unwrap();
            assert!((q - p).length() < 1e-6, "{p} {q}");
        }
        // Looking down at the plane from above: a plane above the eye is behind it.
        assert!(c.pick_on_plane_z([400.0, 300.0], 800.0, 600.0, c.eye().z + 1.0).is_none());
        // A horizontal ray (the eye level, pitch 0) never meets a plane below.
        let level = Camera { pitch: 0.0, ..Camera::default() };
        assert!(level.pick_on_plane_z([400.0, 300.0], 800.0, 600.0, -1.0).is_none());
    }

    #[test]
    fn narrow_views_back_off_and_top_down_looks_down() {
        let (lo, hi) = (DVec3::new(-4.0, -1.0, 0.0), DVec3::new(4.0, 1.0, 0.5));
        let mut wide = Camera::default();
        wide.fit_view(lo, hi, 16.0 / 9.0);
        let mut narrow = Camera::default();
        narrow.fit_view(lo, hi, 0.5);
        assert_eq!(wide.target, narrow.target);
        assert!(narrow.distance > wide.distance * 1.5, "{} vs {}", narrow.distance, wide.distance);
        let map = Camera::top_down(lo, hi, 1.0);
        assert!(map.back().z > 0.999 && map.distance <= wide.distance, "{map:?}");
        for corner in [lo, hi] {
            let p = map.project(DVec3::new(corner.x, corner.y, 0.0), 400.0, 400.0).unwrap();
            assert!((0.0..=400.0).contains(&p[0]) && (0.0..=400.0).contains(&p[1]), "{p:?}");
        }
    }

    #[test]
    fn zoom_fit_follow_orbit() {
        let mut c = Camera::default();
        c.zoom(2.0);
        assert!((c.distance - 6.0).abs() < 1e-12);
        c.zoom(f64::NAN);
        assert!((c.distance - 6.0).abs() < 1e-12);
        c.fit(DVec3::splat(-1.0), DVec3::splat(1.0));
        assert!(c.target.length() < 1e-12 && c.distance > 3.0_f64.sqrt());
        c.follow(DVec3::new(f64::NAN, 0.0, 0.0));
        assert!(c.target.is_finite());
        c.orbit(0.0, 10.0);
        assert!(c.pitch <= MAX_PITCH);
    }
}
