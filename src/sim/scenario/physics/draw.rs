//! Drawing the physics scenes: the (tilted) ground and its friction patches, arrows, tyre tracks
//! coloured by slip, the friction circle.
//!
//! Points are given in the ground frame (z = 0 the ground, [`Ground`] module docs) and shifted
//! by a lane offset there; [`Frame::display`] tilts them into the display frame.

use glam::{DQuat, DVec3};

use crate::sim::draw::{palette, DrawList, Label, Polyline, Rgba, Surface};
use crate::sim::physics::ground::Ground;

/// The ground frame's placement in the display.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Ground → display rotation (the slope).
    pub rotation: DQuat,
    /// Offset of this lane in the ground frame.
    pub offset: DVec3,
}

impl Frame {
    /// The frame of `ground`'s slope with a lane offset.
    pub fn new(ground: &Ground, offset: DVec3) -> Self {
        Frame { rotation: ground.display_from_ground(), offset }
    }

    /// Display coordinates of ground point `p`.
    pub fn display(&self, p: DVec3) -> DVec3 {
        self.rotation * (p + self.offset)
    }

    /// Display coordinates of ground point (x, y) lifted by `z`.
    pub fn at(&self, x: f64, y: f64, z: f64) -> DVec3 {
        self.display(DVec3::new(x, y, z))
    }
}

/// The colour of friction coefficient μ: ice pale blue, wet slate blue, dry asphalt brown.
pub fn mu_color(mu: f64, alpha: f32) -> Rgba {
    if mu < 0.2 {
        [0.62, 0.85, 0.97, alpha]
    } else if mu < 0.7 {
        [0.35, 0.45, 0.62, alpha]
    } else {
        [0.55, 0.45, 0.35, alpha]
    }
}

/// The ground over the rectangle `x`, `y` of the ground frame: a flat grid when level, a tilted
/// plane with grid lines on a slope; then its patches (translucent, coloured by μ) in `frame`.
pub fn ground(out: &mut DrawList, g: &Ground, frame: &Frame, x: [f64; 2], y: [f64; 2], spacing: f64) {
    if g.slope == 0.0 {
        let c = frame.at(0.5 * (x[0] + x[1]), 0.5 * (y[0] + y[1]), 0.0);
        let half = 0.5 * (x[1] - x[0]).max(y[1] - y[0]);
        out.surfaces.push(Surface::Ground { center: [c.x, c.y], half_extent: half, spacing });
    } else {
        let corners = [
            frame.at(x[0], y[0], 0.0),
            frame.at(x[1], y[0], 0.0),
            frame.at(x[1], y[1], 0.0),
            frame.at(x[0], y[1], 0.0),
        ];
        out.surfaces.push(Surface::Mesh {
            positions: corners.iter().map(|p| p.to_array()).collect(),
            indices: vec![[0, 1, 2], [0, 2, 3]],
            color: [0.80, 0.80, 0.76, 1.0],
        });
        let grid = [0.55, 0.55, 0.55, 0.8];
        let mut gx = (x[0] / spacing).ceil() * spacing;
        while gx <= x[1] {
            out.lines.push(line(vec![frame.at(gx, y[0], 0.003), frame.at(gx, y[1], 0.003)], grid, 1.0));
            gx += spacing;
        }
        let mut gy = (y[0] / spacing).ceil() * spacing;
        while gy <= y[1] {
            out.lines.push(line(vec![frame.at(x[0], gy, 0.003), frame.at(x[1], gy, 0.003)], grid, 1.0));
            gy += spacing;
        }
    }
    patches(out, g, frame);
}

/// The friction patches of `g`, translucent rectangles a little above the ground, labelled μ.
pub fn patches(out: &mut DrawList, g: &Ground, frame: &Frame) {
    for p in &g.patches {
        let (cx, cy, hx, hy) = (p.center[0], p.center[1], p.half_size[0], p.half_size[1]);
        let z = 0.006;
        let corners = [
            frame.at(cx - hx, cy - hy, z),
            frame.at(cx + hx, cy - hy, z),
            frame.at(cx + hx, cy + hy, z),
            frame.at(cx - hx, cy + hy, z),
        ];
        out.surfaces.push(Surface::Mesh {
            positions: corners.iter().map(|p| p.to_array()).collect(),
            indices: vec![[0, 1, 2], [0, 2, 3]],
            color: mu_color(p.mu, 0.55),
        });
        let mut outline = corners.to_vec();
        outline.push(corners[0]);
        out.lines.push(line(outline, mu_color(p.mu, 1.0), 1.5));
        out.labels.push(Label {
            p_in_world: frame.at(cx, cy, 0.05),
            text: format!("μ = {}", p.mu),
            color: palette::BLACK,
        });
    }
}

/// A polyline.
pub fn line(points: Vec<DVec3>, color: Rgba, width: f32) -> Polyline {
    Polyline { points, color, width, dashed: false }
}

/// An arrow from `from` along `v` (display frame), with a head a quarter of its length (at most
/// `head`) in the plane spanned by `v` and `up`. Nothing for a zero or non-finite vector.
pub fn arrow(out: &mut DrawList, from: DVec3, v: DVec3, up: DVec3, color: Rgba, width: f32, head: f64) {
    let len = v.length();
    if !(len > 1e-9 && len.is_finite() && from.is_finite()) {
        return;
    }
    let tip = from + v;
    let d = v / len;
    let mut side = d.cross(up);
    if side.length() < 1e-9 {
        side = d.any_orthonormal_vector();
    }
    let side = side.normalize();
    let h = (0.25 * len).min(head);
    out.lines.push(line(vec![from, tip], color, width));
    out.lines.push(line(vec![tip - h * d + 0.5 * h * side, tip, tip - h * d - 0.5 * h * side], color, width));
}

/// A circle of `radius` about `centre` in the plane normal to `normal` (display frame).
pub fn circle(out: &mut DrawList, centre: DVec3, normal: DVec3, radius: f64, color: Rgba, width: f32) {
    if !(radius > 1e-9 && radius.is_finite()) {
        return;
    }
    let a = normal.any_orthonormal_vector();
    let b = normal.normalize().cross(a);
    let pts = (0..=48)
        .map(|i| {
            let t = i as f64 / 48.0 * std::f64::consts::TAU;
            centre + radius * (a * t.cos() + b * t.sin())
        })
        .collect();
    out.lines.push(line(pts, color, width));
}

/// Slip speed classes for the tyre tracks, m/s, and their colours: rolling (dark grey, below
/// 2 cm/s), creeping (yellow, below 0.1), sliding (orange, below 0.3), skidding (red).
pub const SLIP_CLASSES: [(f64, Rgba); 4] = [
    (0.02, [0.25, 0.25, 0.25, 0.9]),
    (0.1, [0.95, 0.75, 0.15, 1.0]),
    (0.3, [0.95, 0.45, 0.10, 1.0]),
    (f64::INFINITY, [0.85, 0.10, 0.10, 1.0]),
];

/// The class of a slip speed (index into [`SLIP_CLASSES`]).
pub fn slip_class(slip: f64) -> usize {
    SLIP_CLASSES.iter().position(|(limit, _)| slip < *limit).unwrap_or(SLIP_CLASSES.len() - 1)
}

/// A tyre track through `points` = (x, y, slip) of the ground frame up to sample `end`, every
/// `stride`-th point, split where the slip class changes so that each piece has its colour.
pub fn track(out: &mut DrawList, frame: &Frame, points: &[[f64; 3]], end: usize, stride: usize) {
    let end = end.min(points.len());
    if end < 2 {
        return;
    }
    let idx: Vec<usize> =
        (0..end).step_by(stride.max(1)).chain(((end - 1) % stride.max(1) != 0).then_some(end - 1)).collect();
    let mut piece: Vec<DVec3> = Vec::new();
    let mut class = slip_class(points[idx[0]][2]);
    for &k in &idx {
        let [x, y, s] = points[k];
        let p = frame.at(x, y, 0.012);
        let c = slip_class(s);
        if c != class && !piece.is_empty() {
            piece.push(p);
            out.lines.push(line(std::mem::take(&mut piece), SLIP_CLASSES[class].1, 2.0));
            class = c;
        }
        piece.push(p);
    }
    if piece.len() >= 2 {
        out.lines.push(line(piece, SLIP_CLASSES[class].1, 2.0));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tracks_split_where_the_slip_class_changes() {
        let pts: Vec<[f64; 3]> =
            (0..10).map(|i| [i as f64, 0.0, if (3..6).contains(&i) { 0.5 } else { 0.0 }]).collect();
        let mut out = DrawList::default();
        let f = Frame::new(&Ground::default(), DVec3::ZERO);
        track(&mut out, &f, &pts, 10, 1);
        let colors: Vec<Rgba> = out.lines.iter().map(|l| l.color).collect();
        assert_eq!(colors, vec![SLIP_CLASSES[0].1, SLIP_CLASSES[3].1, SLIP_CLASSES[0].1]);
        // The pieces join: every point is drawn, shared at the joins.
        let n: usize = out.lines.iter().map(|l| l.points.len()).sum();
        assert_eq!(n, 10 + 2);
        assert_eq!(slip_class(0.015), 0);
        assert_eq!(slip_class(0.3), 3);
    }
}
