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

/// Which way the scenario's vertical axis points; the renderer flips `ZDown` for display.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum WorldFrame {
    /// z up (ground vehicles, UAV map).
    #[default]
    ZUp,
    /// z down: depth below the sea surface (chapter 6).
    ZDown,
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
    /// A point the camera should look at when it follows (e.g. the selected vehicle).
    pub focus: Option<DVec3>,
}

impl DrawList {
    /// Empties the list, keeping its allocations.
    pub fn clear(&mut self) {
        self.surfaces.clear();
        self.glyphs.clear();
        self.lines.clear();
        self.labels.clear();
        self.focus = None;
    }

    /// Axis-aligned bounds of every point in the list (glyph origins, line vertices), if any.
    pub fn bounds(&self) -> Option<(DVec3, DVec3)> {
        let mut it = self
            .glyphs
            .iter()
            .map(|g| g.p_in_world)
            .chain(self.lines.iter().flat_map(|l| l.points.iter().copied()))
            .filter(|p| p.is_finite());
        let first = it.next()?;
        Some(it.fold((first, first), |(lo, hi), p| (lo.min(p), hi.max(p))))
    }

    /// True when every coordinate in the list is finite (no NaN may reach the renderer).
    pub fn is_finite(&self) -> bool {
        self.glyphs.iter().all(|g| g.p_in_world.is_finite() && g.world_from_body.is_finite())
            && self.lines.iter().all(|l| l.points.iter().all(|p| p.is_finite()))
            && self.labels.iter().all(|l| l.p_in_world.is_finite())
    }

    /// Drops every non-finite item, so that a diverged run still draws what is valid.
    pub fn retain_finite(&mut self) {
        self.glyphs.retain(|g| g.p_in_world.is_finite() && g.world_from_body.is_finite());
        for l in &mut self.lines {
            l.points.retain(|p| p.is_finite());
        }
        self.lines.retain(|l| l.points.len() >= 2);
        self.labels.retain(|l| l.p_in_world.is_finite());
    }
}

/// Rotation about the world z axis by `yaw` (rad): a planar heading θ.
pub fn yaw(yaw: f64) -> DQuat {
    DQuat::from_rotation_z(yaw)
}
