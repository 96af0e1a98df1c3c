//! Section 7.4: covering the region of Table 7.1 with sensing circles, assigning the centres to
//! the UAVs of Table 7.2 (Voronoi), ordering each UAV's waypoints, the static polygons of
//! Table 7.3 and the discs that stand for their edges in (7.2.7). The polygon geometry itself is
//! in [`super::polygon`].

use super::planner::avoid::MovingDisc;
use super::{dist, Vec2};
use crate::sim::SimError;
use std::f64::consts::PI;

/// An axis-aligned rectangle, miles.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Rect {
    /// Left x.
    pub x0: f64,
    /// Bottom y.
    pub y0: f64,
    /// Right x.
    pub x1: f64,
    /// Top y.
    pub y1: f64,
}

impl Default for Rect {
    /// Table 7.1: (0, 0) to (100, 75) miles.
    fn default() -> Self {
        Rect { x0: 0.0, y0: 0.0, x1: 100.0, y1: 75.0 }
    }
}

impl Rect {
    /// Width × height, square miles.
    pub fn area(&self) -> f64 {
        (self.x1 - self.x0) * (self.y1 - self.y0)
    }

    /// Checks a non-degenerate finite rectangle.
    pub fn validate(&self, name: &str) -> Result<(), SimError> {
        let ok = [self.x0, self.y0, self.x1, self.y1].iter().all(|v| v.is_finite());
        if !ok || self.x1 <= self.x0 || self.y1 <= self.y0 {
            return Err(SimError::invalid(
                name,
                "a rectangle with finite corners and x1 > x0, y1 > y0",
                format!("({}, {})–({}, {})", self.x0, self.y0, self.x1, self.y1),
            ));
        }
        Ok(())
    }
}

/// The UAV start poses of Table 7.2: `(x, y, θ)` in miles and radians.
pub fn table_7_2_starts() -> Vec<[f64; 3]> {
    vec![
        [-3.0, 31.0, -PI / 12.0],
        [28.0, 78.0, -7.0 * PI / 12.0],
        [64.0, 78.0, -7.0 * PI / 12.0],
        [103.0, 46.0, 11.0 * PI / 12.0],
        [72.0, -3.0, 5.0 * PI / 12.0],
        [36.0, -3.0, 5.0 * PI / 12.0],
    ]
}

/// The static obstacles of Table 7.3, vertices in the printed order.
pub fn table_7_3_polygons() -> Vec<Vec<Vec2>> {
    vec![
        vec![[29.0, 18.0], [19.0, 13.0], [21.0, 9.0], [29.0, 9.0], [30.0, 15.0]],
        vec![[65.0, 64.0], [64.0, 52.0], [75.0, 58.0], [74.0, 64.0], [70.0, 66.0]],
    ]
}

/// Corners of the hexagon of circumradius `r` around `c`; `pointy` puts a vertex up.
fn hexagon(c: Vec2, r: f64, pointy: bool) -> [Vec2; 6] {
    let phase = if pointy { PI / 2.0 } else { 0.0 };
    let mut out = [[0.0; 2]; 6];
    for (k, o) in out.iter_mut().enumerate() {
        let a = phase + PI / 3.0 * k as f64;
        *o = [c[0] + r * a.cos(), c[1] + r * a.sin()];
    }
    out
}

/// True when the hexagon and the rectangle overlap with positive area (separating axes).
fn hex_overlaps_rect(h: &[Vec2; 6], rect: &Rect, pointy: bool) -> bool {
    let eps = 1e-9;
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in h {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    if hi[0] <= rect.x0 + eps || lo[0] >= rect.x1 - eps || hi[1] <= rect.y0 + eps || lo[1] >= rect.y1 - eps {
        return false;
    }
    // The hexagon's three edge normals.
    let phase = if pointy { 0.0 } else { PI / 6.0 };
    let corners = [[rect.x0, rect.y0], [rect.x1, rect.y0], [rect.x1, rect.y1], [rect.x0, rect.y1]];
    for k in 0..3 {
        let a = phase + PI / 3.0 * k as f64;
        let n = [a.cos(), a.sin()];
        let proj = |p: &Vec2| p[0] * n[0] + p[1] * n[1];
        let (hl, hh) = h.iter().map(proj).fold((f64::INFINITY, f64::NEG_INFINITY), |(l, u), v| (l.min(v), u.max(v)));
        let (rl, rh) =
            corners.iter().map(proj).fold((f64::INFINITY, f64::NEG_INFINITY), |(l, u), v| (l.min(v), u.max(v)));
        if hh <= rl + eps || rh <= hl + eps {
            return false;
        }
    }
    true
}

/// The centres of a hexagonal cover of `rect` by circles of radius `r`.
///
/// Each circle circumscribes one hexagon of a hexagonal tiling; a circle is kept when its
/// hexagon overlaps the rectangle, so the circles cover it. Both orientations (a vertex up or an
/// edge up) and `offsets × offsets` lattice offsets are tried; the fewest circles win (ties: the
/// first found). Centres are in rows, bottom to top, left to right.
pub fn hex_cover(rect: &Rect, r: f64, offsets: usize) -> Result<Vec<Vec2>, SimError> {
    rect.validate("region")?;
    if !(r > 0.0 && r.is_finite()) {
        return Err(SimError::invalid("sensing_radius", "a radius > 0 miles", r));
    }
    let span = (rect.x1 - rect.x0).max(rect.y1 - rect.y0);
    if span / r > 2000.0 {
        return Err(SimError::invalid(
            "sensing_radius",
            &format!("a radius > {} miles (at most 2000 circles across the region)", span / 2000.0),
            r,
        ));
    }
    let offsets = offsets.clamp(1, 64);
    let s3 = 3f64.sqrt();
    let mut best: Option<Vec<Vec2>> = None;
    let mut buf = Vec::new();
    for pointy in [true, false] {
        // Lattice basis: pointy-top rows spaced 1.5 r, centres √3 r apart along a row.
        let (a, b) =
            if pointy { ([s3 * r, 0.0], [s3 * r / 2.0, 1.5 * r]) } else { ([1.5 * r, s3 * r / 2.0], [0.0, s3 * r]) };
        for oi in 0..offsets {
            for oj in 0..offsets {
                let fa = oi as f64 / offsets as f64;
                let fb = oj as f64 / offsets as f64;
                let origin = [rect.x0 + fa * a[0] + fb * b[0], rect.y0 + fa * a[1] + fb * b[1]];
                buf.clear();
                // Enough lattice indices to span the rectangle plus one hexagon around it.
                let n = ((span + 4.0 * r) / (1.5 * r)).ceil() as i64 + 2;
                for j in -n..=n {
                    for i in -2 * n..=2 * n {
                        let c = [
                            origin[0] + i as f64 * a[0] + j as f64 * b[0],
                            origin[1] + i as f64 * a[1] + j as f64 * b[1],
                        ];
                        if c[0] < rect.x0 - 2.0 * r
                            || c[0] > rect.x1 + 2.0 * r
                            || c[1] < rect.y0 - 2.0 * r
                            || c[1] > rect.y1 + 2.0 * r
                        {
                            continue;
                        }
                        if hex_overlaps_rect(&hexagon(c, r, pointy), rect, pointy) {
                            buf.push(c);
                        }
                    }
                }
                if best.as_ref().is_none_or(|b| buf.len() < b.len()) {
                    best = Some(buf.clone());
                }
            }
        }
    }
    let mut out = best.unwrap_or_default();
    out.sort_by(|p, q| p[1].total_cmp(&q[1]).then(p[0].total_cmp(&q[0])));
    Ok(out)
}

/// Index of the UAV nearest to each centre (the Voronoi cells of the start positions; ties go to
/// the lower index).
pub fn voronoi_assign(centres: &[Vec2], uavs: &[Vec2]) -> Vec<usize> {
    centres
        .iter()
        .map(|c| {
            let mut best = (f64::INFINITY, 0);
            for (k, u) in uavs.iter().enumerate() {
                let d = dist(*c, *u);
                if d < best.0 {
                    best = (d, k);
                }
            }
            best.1
        })
        .collect()
}

/// Orders the waypoints `ids` (indices into `centres`) for a UAV at `start` with heading `theta`.
///
/// The text: "every UAV selects the nearest waypoint in its set as its first waypoint to move,
/// then travel to the nearest unvisited waypoint that is most clockwise relative to its previous
/// one. This method renders a counterclockwise path." Our exact rule:
/// 1. first: the nearest waypoint to the start;
/// 2. then, from the current waypoint, the candidates are the unvisited waypoints within
///    `(1 + tie) · d_min` of it, d_min the distance to the nearest unvisited one (on a hexagonal
///    lattice up to six are equally near);
/// 3. among them the one whose bearing is most clockwise relative to the previous direction of
///    travel (the smallest signed turn in (−π, π]; the first direction is start → first).
///
/// Turning as far right as possible keeps the visited set on the right, the unvisited interior
/// on the left: a counter-clockwise inward spiral, as the text says.
pub fn order_waypoints(centres: &[Vec2], ids: &[usize], start: Vec2, theta: f64, tie: f64) -> Vec<usize> {
    let mut left: Vec<usize> = ids.to_vec();
    let mut out = Vec::with_capacity(ids.len());
    if left.is_empty() {
        return out;
    }
    let first = (0..left.len())
        .min_by(|&a, &b| dist(centres[left[a]], start).total_cmp(&dist(centres[left[b]], start)))
        .unwrap_or(0);
    let mut cur = left.swap_remove(first);
    let d0 = [centres[cur][0] - start[0], centres[cur][1] - start[1]];
    let mut heading = if d0[0].hypot(d0[1]) > 1e-12 { d0[1].atan2(d0[0]) } else { theta };
    out.push(cur);
    while !left.is_empty() {
        let here = centres[cur];
        let dmin = left.iter().map(|&k| dist(centres[k], here)).fold(f64::INFINITY, f64::min);
        let mut best: Option<(f64, usize)> = None;
        for (pos, &k) in left.iter().enumerate() {
            let d = dist(centres[k], here);
            if d > dmin * (1.0 + tie) + 1e-12 {
                continue;
            }
            let bearing = (centres[k][1] - here[1]).atan2(centres[k][0] - here[0]);
            let turn = super::wrap_angle(bearing - heading);
            if best.is_none_or(|(t, _)| turn < t) {
                best = Some((turn, pos));
            }
        }
        let Some((_, pos)) = best else { break };
        let next = left.swap_remove(pos);
        let d = [centres[next][0] - here[0], centres[next][1] - here[1]];
        heading = d[1].atan2(d[0]);
        cur = next;
        out.push(cur);
    }
    out
}

/// Discs of radius `radius` centred on the polygon's edges every `radius` along them: the union
/// covers every edge with a band ≥ 0.86·radius wide on each side, so a path that keeps its
/// samples outside the inflated discs (7.2.7) cannot cross an edge between samples closer than
/// that band. This is how the polygons of Table 7.3 enter the disc condition (7.2.7).
pub fn polygon_discs(poly: &[Vec2], radius: f64) -> Vec<MovingDisc> {
    let mut out = Vec::new();
    let n = poly.len();
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        let l = dist(a, b);
        let k = (l / radius).ceil().max(1.0) as usize;
        for j in 0..k {
            let s = j as f64 / k as f64;
            out.push(MovingDisc { x: a[0] + s * (b[0] - a[0]), y: a[1] + s * (b[1] - a[1]), vx: 0.0, vy: 0.0, radius });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::uav::polygon::signed_distance;

    #[test]
    fn hex_cover_covers_the_table_7_1_region() {
        let rect = Rect::default();
        for r in [10.0, 7.5, 15.0] {
            let c = hex_cover(&rect, r, 8).unwrap();
            // Every point of a fine grid lies within r of some centre.
            let mut worst: f64 = 0.0;
            for i in 0..=200 {
                for j in 0..=150 {
                    let p = [100.0 * i as f64 / 200.0, 75.0 * j as f64 / 150.0];
                    let d = c.iter().map(|q| dist(p, *q)).fold(f64::INFINITY, f64::min);
                    worst = worst.max(d);
                }
            }
            assert!(worst <= r + 1e-9, "r = {r}: uncovered point at {worst}");
            // Lower bound: hexagons of area (3√3/2) r² tile at best.
            let lower = (rect.area() / (1.5 * 3f64.sqrt() * r * r)).ceil() as usize;
            assert!(c.len() >= lower && c.len() <= 2 * lower + 10, "r = {r}: {} circles, bound {lower}", c.len());
        }
        assert!(hex_cover(&rect, 0.0, 4).is_err());
        assert!(hex_cover(&Rect { x1: -1.0, ..rect }, 10.0, 4).is_err());
    }

    #[test]
    fn ordering_is_a_counter_clockwise_spiral_on_a_lattice() {
        // A 3 × 3 square block entered at the bottom-left corner heading east.
        let mut centres = Vec::new();
        for j in 0..3 {
            for i in 0..3 {
                centres.push([i as f64, j as f64]);
            }
        }
        let ids: Vec<usize> = (0..9).collect();
        let o = order_waypoints(&centres, &ids, [-1.0, 0.0], 0.0, 1e-6);
        let pts: Vec<Vec2> = o.iter().map(|&k| centres[k]).collect();
        // Boundary first, counter-clockwise (east, north, west, south), then the centre.
        assert_eq!(
            pts,
            vec![
                [0.0, 0.0],
                [1.0, 0.0],
                [2.0, 0.0],
                [2.0, 1.0],
                [2.0, 2.0],
                [1.0, 2.0],
                [0.0, 2.0],
                [0.0, 1.0],
                [1.0, 1.0]
            ]
        );
        let mut signed_area = 0.0;
        for w in pts.windows(2) {
            signed_area += w[0][0] * w[1][1] - w[1][0] * w[0][1];
        }
        assert!(signed_area > 0.0);
    }

    #[test]
    fn polygon_discs_lie_on_the_edges() {
        let polys = table_7_3_polygons();
        let discs = polygon_discs(&polys[0], 0.5);
        assert!(discs.len() > 10);
        for d in &discs {
            assert!(signed_distance([d.x, d.y], &polys[0]).abs() < 1e-9);
        }
    }

    #[test]
    fn voronoi_picks_the_nearest_uav() {
        let starts: Vec<Vec2> = table_7_2_starts().iter().map(|s| [s[0], s[1]]).collect();
        let a = voronoi_assign(&[[0.0, 30.0], [100.0, 45.0], [50.0, 0.0]], &starts);
        assert_eq!(a, vec![0, 3, 5]);
    }
}
