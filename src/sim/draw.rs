//! What the core wants shown: a GPU-free draw list that the renderer consumes.
//!
//! Coordinates are display-world coordinates: right-handed, metres (or the scene's unit),
//! **z up**, ground plane z = 0. Scenarios whose own frame differs (the AUV world of chapter 6
//! has z pointing down) convert when they fill the list, through [`DrawList::frame`].

use glam::{DQuat, DVec3};

/// An RGBA colour, components in [0, 1].
pub type Rgba = [f32; 4];

/// Named colours used across scenarios, so that vehicles keep their colour between views.
pub mod palette {
    use super::Rgba;
    /// Blue, the first vehicle.
    pub const BLUE: Rgba = [0.20, 0.45, 0.85, 1.0];
    /// Orange, the second vehicle.
    pub const ORANGE: Rgba = [0.95, 0.55, 0.15, 1.0];
    /// Green, the third vehicle.
    pub const GREEN: Rgba = [0.20, 0.70, 0.35, 1.0];
    /// Red: goals, collisions, found targets.
    pub const RED: Rgba = [0.85, 0.20, 0.20, 1.0];
    /// Purple, the fourth vehicle.
    pub const PURPLE: Rgba = [0.60, 0.35, 0.80, 1.0];
    /// Grey: ghosts and abandoned plans.
    pub const GREY: Rgba = [0.55, 0.55, 0.58, 1.0];
    /// Near-white, labels on dark backgrounds.
    pub const WHITE: Rgba = [0.95, 0.95, 0.95, 1.0];
    /// Near-black, labels on light backgrounds.
    pub const BLACK: Rgba = [0.08, 0.08, 0.10, 1.0];
    /// The colour of vehicle `i` in a team (cycles).
    pub fn vehicle(i: usize) -> Rgba {
        [BLUE, ORANGE, GREEN, PURPLE, RED][i % 5]
    }
}

/// Which way the scenario's vertical axis points; the renderer turns `ZDown` for display.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum WorldFrame {
    /// z up (ground vehicles, UAV map).
    #[default]
    ZUp,
    /// z down: depth below the sea surface (chapter 6; x north, y east, z down, right-handed).
    /// Shown turned by π about x — (x, y, z) ↦ (x, −y, −z) — a rotation, so nothing is mirrored:
    /// a right-handed NED world stays right-handed on screen, z up.
    ZDown,
}

impl WorldFrame {
    /// Display coordinates (right-handed, z up) of a point given in this frame.
    pub fn display(self, p: DVec3) -> DVec3 {
        match self {
            WorldFrame::ZUp => p,
            WorldFrame::ZDown => DVec3::new(p.x, -p.y, -p.z),
        }
    }

    /// The point of this frame shown at display coordinates `p` (the inverse of
    /// [`WorldFrame::display`]; the turn by π is its own inverse).
    pub fn from_display(self, p: DVec3) -> DVec3 {
        self.display(p)
    }

    /// Display orientation of a body rotation given in this frame: D q D⁻¹ with D the turn by π
    /// about x, which negates the y and z components of the quaternion. A body frame of the
    /// z-down world (x forward, y starboard, z down) is shown as a display body frame (x
    /// forward, y port, z up), the convention glyph meshes are built in.
    pub fn display_rot(self, q: DQuat) -> DQuat {
        match self {
            WorldFrame::ZUp => q,
            WorldFrame::ZDown => DQuat::from_xyzw(q.x, -q.y, -q.z, q.w),
        }
    }
}

/// The medium the scene is in: it sets the renderer's background, fog and light.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Environment {
    /// Air: the light sky and ground of the ground-vehicle and UAV scenes.
    #[default]
    Air,
    /// Under water (chapter 6): blue water that darkens with depth, fog by distance.
    Underwater {
        /// Seabed depth d (the scene's unit): the fog and tint scale with it.
        depth: f64,
    },
}

/// The shape of a vehicle glyph, with the joint values it needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GlyphKind {
    /// Car-like robot (1.2.2): origin at the middle of the rear axle, x forward. Body with four
    /// wheels; the front wheels are steered by `steer` (rad).
    Car {
        /// Wheelbase l (m).
        wheelbase: f64,
        /// Steering angle φ (rad).
        steer: f64,
    },
    /// Unicycle (1.2.1): a wheel standing on the ground, rolling along its body x axis.
    Unicycle {
        /// Wheel radius (m).
        radius: f64,
    },
    /// Differential-drive robot (1.2.1): origin at the axle midpoint on the ground, x forward;
    /// two wheels `separation` apart, a ball caster `caster` ahead of the axle.
    DiffDrive {
        /// Distance between the wheel centres (m).
        separation: f64,
        /// Wheel radius (m).
        radius: f64,
        /// Distance of the caster ahead of the axle (m).
        caster: f64,
    },
    /// Hopping robot in flight (1.2.3): body, hip at the body origin, a leg of upper length
    /// `upper` and lower length `lower` at angle `leg_angle` from the horizontal.
    Hopper {
        /// Body angle relative to the leg, θ (rad).
        hip_angle: f64,
        /// Leg angle to the horizontal, φ (rad).
        leg_angle: f64,
        /// Upper leg length l_u (m).
        upper: f64,
        /// Lower leg length l_l (m).
        lower: f64,
    },
    /// A torpedo-shaped AUV with fins, x forward.
    Auv {
        /// Hull length (m).
        length: f64,
    },
    /// A fixed-wing aircraft seen from above, x forward.
    Aircraft {
        /// Wing span (m or miles, the scene's unit).
        span: f64,
    },
    /// A small sphere marking a point (goals, waypoints, targets).
    Marker {
        /// Radius.
        radius: f64,
    },
}

/// One vehicle or marker to draw. The renderer instances glyphs of the same kind.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Glyph {
    /// Shape and joint values.
    pub kind: GlyphKind,
    /// Body origin in the world.
    pub p_in_world: DVec3,
    /// Body orientation: rotates body axes (x forward, y left, z up) into world axes.
    pub world_from_body: DQuat,
    /// Body colour.
    pub color: Rgba,
}

/// A polyline (trail, planned path, axis, vector arrow shaft).
#[derive(Debug, Clone, PartialEq)]
pub struct Polyline {
    /// Vertices in the world.
    pub points: Vec<DVec3>,
    /// Colour.
    pub color: Rgba,
    /// Width in screen pixels.
    pub width: f32,
    /// Dashed (used for planned, not yet travelled, paths).
    pub dashed: bool,
}

/// An arrow along `points` (a vector field's value, a displacement, a turn): the renderer draws
/// the shaft like a polyline, a head at the last point that faces the camera, and draws both
/// over the scene (arrows explain it; they are never hidden behind a vehicle).
#[derive(Debug, Clone, PartialEq)]
pub struct Arrow {
    /// The shaft from its tail to its tip (two points for a straight arrow).
    pub points: Vec<DVec3>,
    /// Colour.
    pub color: Rgba,
    /// Width in screen pixels.
    pub width: f32,
    /// Dashed shaft (a prediction, not a measurement).
    pub dashed: bool,
}

/// A text label anchored at a world point.
#[derive(Debug, Clone, PartialEq)]
pub struct Label {
    /// Anchor in the world.
    pub p_in_world: DVec3,
    /// Text.
    pub text: String,
    /// Colour.
    pub color: Rgba,
}

/// A surface: the ground, or (later) terrain and water.
#[derive(Debug, Clone, PartialEq)]
pub enum Surface {
    /// The ground plane z = 0 over a square of half-size `half_extent`, with grid lines every
    /// `spacing`.
    Ground {
        /// Centre of the square (x, y).
        center: [f64; 2],
        /// Half the side of the square.
        half_extent: f64,
        /// Grid spacing.
        spacing: f64,
    },
    /// A height field over a regular grid: `heights[j * nx + i]` is the surface z at
    /// `(x0 + i * dx, y0 + j * dy)`. Used for the seabed of chapter 6.
    HeightField {
        /// Origin (x0, y0).
        origin: [f64; 2],
        /// Grid steps (dx, dy).
        step: [f64; 2],
        /// Samples along x.
        nx: usize,
        /// Samples along y.
        ny: usize,
        /// Heights, row-major in y.
        heights: Vec<f64>,
        /// Colour.
        color: Rgba,
    },
    /// A triangle mesh (hills, the sea surface) in the list's frame, smooth-shaded: normals are
    /// the area-weighted averages of the triangles at each vertex. Alpha below 1 draws it
    /// translucent, after everything opaque, without writing depth.
    Mesh {
        /// Vertices.
        positions: Vec<[f64; 3]>,
        /// Triangles (indices into `positions`).
        indices: Vec<[u32; 3]>,
        /// Colour (alpha < 1: translucent).
        color: Rgba,
    },
}

impl Arrow {
    /// The tail.
    pub fn from(&self) -> DVec3 {
        self.points.first().copied().unwrap_or(DVec3::NAN)
    }

    /// The tip.
    pub fn to(&self) -> DVec3 {
        self.points.last().copied().unwrap_or(DVec3::NAN)
    }
}

impl Surface {
    /// The rectangle x ∈ [x0, x1], y ∈ [y0, y1] at height (or depth) `z` as a two-triangle
    /// [`Surface::Mesh`] (the sea surface, a seabed, a map region).
    pub fn rect(x: [f64; 2], y: [f64; 2], z: f64, color: Rgba) -> Surface {
        Surface::Mesh {
            positions: vec![[x[0], y[0], z], [x[1], y[0], z], [x[1], y[1], z], [x[0], y[1], z]],
            indices: vec![[0, 1, 2], [0, 2, 3]],
            color,
        }
    }
}

/// Everything one frame shows, in display-world coordinates.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DrawList {
    /// Vertical convention of every coordinate in this list.
    pub frame: WorldFrame,
    /// Surfaces (ground, terrain).
    pub surfaces: Vec<Surface>,
    /// Vehicles and markers.
    pub glyphs: Vec<Glyph>,
    /// Trails, paths, axes.
    pub lines: Vec<Polyline>,
    /// Text labels.
    pub labels: Vec<Label>,
    /// Arrows (vector fields, displacements).
    pub arrows: Vec<Arrow>,
    /// A point the camera should look at when it follows (e.g. the selected vehicle), in the
    /// list's frame.
    pub focus: Option<DVec3>,
    /// Air or water: background, fog and light.
    pub environment: Environment,
}

impl DrawList {
    /// Empties the list, keeping its allocations.
    pub fn clear(&mut self) {
        self.surfaces.clear();
        self.glyphs.clear();
        self.lines.clear();
        self.labels.clear();
        self.arrows.clear();
        self.focus = None;
        self.environment = Environment::Air;
    }

    /// Axis-aligned bounds, in display coordinates ([`WorldFrame::display`]), of every point in
    /// the list (glyph origins, line vertices, mesh-surface vertices), if any.
    pub fn bounds(&self) -> Option<(DVec3, DVec3)> {
        let frame = self.frame;
        let mesh_points = self.surfaces.iter().flat_map(|s| match s {
            Surface::Mesh { positions, .. } => positions.as_slice(),
            _ => &[],
        });
        let mut it = self
            .glyphs
            .iter()
            .map(|g| g.p_in_world)
            .chain(self.lines.iter().flat_map(|l| l.points.iter().copied()))
            .chain(self.arrows.iter().flat_map(|a| a.points.iter().copied()))
            .chain(mesh_points.map(|p| DVec3::from_array(*p)))
            .filter(|p| p.is_finite())
            .map(|p| frame.display(p));
        let first = it.next()?;
        Some(it.fold((first, first), |(lo, hi), p| (lo.min(p), hi.max(p))))
    }

    /// True when every coordinate in the list is finite (no NaN may reach the renderer).
    pub fn is_finite(&self) -> bool {
        self.glyphs.iter().all(|g| g.p_in_world.is_finite() && g.world_from_body.is_finite())
            && self.lines.iter().all(|l| l.points.iter().all(|p| p.is_finite()))
            && self.labels.iter().all(|l| l.p_in_world.is_finite())
            && self.arrows.iter().all(|a| a.points.iter().all(|p| p.is_finite()))
    }

    /// Drops every non-finite item, so that a diverged run still draws what is valid.
    pub fn retain_finite(&mut self) {
        self.glyphs.retain(|g| g.p_in_world.is_finite() && g.world_from_body.is_finite());
        for l in &mut self.lines {
            l.points.retain(|p| p.is_finite());
        }
        self.lines.retain(|l| l.points.len() >= 2);
        self.labels.retain(|l| l.p_in_world.is_finite());
        self.arrows.retain(|a| a.points.len() >= 2 && a.points.iter().all(|p| p.is_finite()));
    }

    /// An arrow from `from` to `to` with `label` beside its tip (none when empty).
    pub fn arrow(&mut self, from: DVec3, to: DVec3, color: Rgba, width: f32, dashed: bool, label: &str) {
        self.curved_arrow(vec![from, to], color, width, dashed, label);
    }

    /// An arrow along `points` (at least two) with `label` beside its tip (none when empty).
    pub fn curved_arrow(&mut self, points: Vec<DVec3>, color: Rgba, width: f32, dashed: bool, label: &str) {
        let Some(&tip) = points.last() else { return };
        if points.len() < 2 {
            return;
        }
        self.arrows.push(Arrow { points, color, width, dashed });
        if !label.is_empty() {
            self.labels.push(Label { p_in_world: tip, text: label.to_string(), color });
        }
    }
}

/// Rotation about the world z axis by `yaw` (rad): a planar heading θ.
pub fn yaw(yaw: f64) -> DQuat {
    DQuat::from_rotation_z(yaw)
}

/// A plot of curves and marked points that a scenario computes itself, such as the (b4, c4)
/// plane of Fig. 6.4 for one plan.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Diagram {
    /// Shown from this time on (until the next diagram's), s.
    pub from: f64,
    /// One line under the plot's title saying what this diagram is.
    pub caption: String,
    /// Label of the horizontal axis.
    pub x_label: String,
    /// Label of the vertical axis (in place of the plot's).
    pub y_label: String,
    /// The view: x range and y range.
    pub x_range: (f64, f64),
    /// The view's y range.
    pub y_range: (f64, f64),
    /// Shaded convex regions, drawn first.
    pub regions: Vec<DiagramRegion>,
    /// Curves, drawn in order.
    pub lines: Vec<DiagramLine>,
    /// Marked points, drawn over the curves.
    pub points: Vec<DiagramPoint>,
}

/// One curve of a [`Diagram`].
#[derive(Debug, Clone, PartialEq)]
pub struct DiagramLine {
    /// Legend entry (lines sharing a name share the entry).
    pub name: String,
    /// The polyline.
    pub points: Vec<[f64; 2]>,
    /// Colour, sRGB components in [0, 1].
    pub color: Rgba,
    /// Dashed instead of solid.
    pub dashed: bool,
    /// Shade between the curve and the horizontal line y = this value.
    pub fill_to: Option<f64>,
}

/// One shaded convex polygon of a [`Diagram`] (a region is drawn as many of them).
#[derive(Debug, Clone, PartialEq)]
pub struct DiagramRegion {
    /// Legend entry (regions sharing a name share the entry).
    pub name: String,
    /// The polygon's corners, convex, in order.
    pub points: Vec<[f64; 2]>,
    /// Colour, sRGB components in [0, 1].
    pub color: Rgba,
}

/// The shape of a [`DiagramPoint`], as Fig. 6.4 marks its points.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    /// "*".
    Star,
    /// "x".
    Cross,
    /// "+".
    Plus,
    /// "o".
    Circle,
}

/// One marked point of a [`Diagram`].
#[derive(Debug, Clone, PartialEq)]
pub struct DiagramPoint {
    /// Legend entry.
    pub name: String,
    /// Where.
    pub at: [f64; 2],
    /// The mark.
    pub marker: Marker,
    /// Colour, sRGB components in [0, 1].
    pub color: Rgba,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn z_down_display_is_a_rotation_consistent_with_points() {
        let f = WorldFrame::ZDown;
        let (a, b) = (DVec3::new(1.0, 2.0, 3.0), DVec3::new(-0.5, 0.7, 0.2));
        // A rotation keeps handedness: the cross product maps to the cross product.
        assert!((f.display(a.cross(b)) - f.display(a).cross(f.display(b))).length() < 1e-12);
        assert_eq!(f.from_display(f.display(a)), a);
        // Depth 40 (z down) is 40 below the display's z = 0; north stays +x.
        assert_eq!(f.display(DVec3::new(0.0, 0.0, 40.0)).z, -40.0);
        assert_eq!(f.display(DVec3::X), DVec3::X);
        // Orientations follow the points: D R v = R' D v.
        let q = DQuat::from_euler(glam::EulerRot::ZYX, 0.7, 0.3, -0.2);
        let v = DVec3::new(0.3, -1.2, 0.8);
        assert!((f.display(q * v) - f.display_rot(q) * f.display(v)).length() < 1e-12);
        // A level AUV heading north (body z down) shows its display body z up.
        assert!((f.display_rot(DQuat::IDENTITY) * f.display(DVec3::Z) - DVec3::NEG_Z).length() < 1e-12);
        assert_eq!(WorldFrame::ZUp.display(a), a);
    }

    #[test]
    fn bounds_are_in_display_coordinates() {
        let mut l = DrawList { frame: WorldFrame::ZDown, ..Default::default() };
        l.surfaces.push(Surface::Mesh {
            positions: vec![[0.0, 10.0, 5.0], [2.0, 0.0, 80.0], [1.0, 1.0, 40.0]],
            indices: vec![[0, 1, 2]],
            color: [1.0; 4],
        });
        let (lo, hi) = l.bounds().unwrap();
        assert_eq!((lo, hi), (DVec3::new(0.0, -10.0, -80.0), DVec3::new(2.0, 0.0, -5.0)));
    }
}
