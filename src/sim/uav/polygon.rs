//! Plane polygon geometry for the maps of chapter 7: the point-in-polygon test, nearest boundary
//! points and signed distances (the polygons of Table 7.3), pushing a waypoint out of them, segment
//! intersection, ear-clipping triangulation (to draw a polygon filled) and the convex hull (a
//! formation's outline).

use super::{dist, Vec2};

/// Even–odd point-in-polygon test.
pub fn point_in_polygon(p: Vec2, poly: &[Vec2]) -> bool {
    let mut inside = false;
    let n = poly.len();
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if p[0] < x {
                inside = !inside;
            }
        }
    }
    inside
}

/// Nearest point of segment `a`–`b` to `p`.
pub fn closest_on_segment(p: Vec2, a: Vec2, b: Vec2) -> Vec2 {
    let ab = [b[0] - a[0], b[1] - a[1]];
    let l2 = ab[0] * ab[0] + ab[1] * ab[1];
    let s = if l2 > 0.0 { (((p[0] - a[0]) * ab[0] + (p[1] - a[1]) * ab[1]) / l2).clamp(0.0, 1.0) } else { 0.0 };
    [a[0] + s * ab[0], a[1] + s * ab[1]]
}

/// Nearest point of the polygon's boundary to `p`.
pub fn closest_on_boundary(p: Vec2, poly: &[Vec2]) -> Vec2 {
    let n = poly.len();
    let mut best = (f64::INFINITY, p);
    for i in 0..n {
        let q = closest_on_segment(p, poly[i], poly[(i + 1) % n]);
        let d = dist(p, q);
        if d < best.0 {
            best = (d, q);
        }
    }
    best.1
}

/// A circle `(c, R)` around the polygon (c the vertex mean, R the farthest vertex from it):
/// [`signed_distance`]`(q) ≥ |q − c| − R` for every q, inside the polygon too (the ray from c
/// through q leaves the polygon within R of c, beyond q).
pub fn bounding_circle(poly: &[Vec2]) -> (Vec2, f64) {
    let k = poly.len().max(1) as f64;
    let c = poly.iter().fold([0.0, 0.0], |a, v| [a[0] + v[0] / k, a[1] + v[1] / k]);
    let r = poly.iter().map(|v| dist(*v, c)).fold(0.0, f64::max);
    (c, r)
}

/// Signed distance to the polygon: negative inside.
pub fn signed_distance(p: Vec2, poly: &[Vec2]) -> f64 {
    let d = dist(p, closest_on_boundary(p, poly));
    if point_in_polygon(p, poly) {
        -d
    } else {
        d
    }
}

/// Moves `p` to at least `clearance` outside every polygon (pushing along the direction from the
/// nearest boundary point; a few passes settle corners and neighbouring polygons). `None` if it
/// does not settle (then the waypoint is dropped).
pub fn push_out(p: Vec2, polys: &[Vec<Vec2>], clearance: f64) -> Option<Vec2> {
    let mut q = p;
    for _ in 0..16 {
        let mut moved = false;
        for poly in polys {
            let sd = signed_distance(q, poly);
            if sd < clearance {
                let b = closest_on_boundary(q, poly);
                let mut dir = [q[0] - b[0], q[1] - b[1]];
                let l = dir[0].hypot(dir[1]);
                if l < 1e-12 {
                    // On the boundary: push away from the polygon's vertex mean.
                    let m = poly.iter().fold([0.0, 0.0], |s, v| [s[0] + v[0], s[1] + v[1]]);
                    let m = [m[0] / poly.len() as f64, m[1] / poly.len() as f64];
                    dir = [b[0] - m[0], b[1] - m[1]];
                } else if sd < 0.0 {
                    dir = [-dir[0], -dir[1]];
                }
                let l = dir[0].hypot(dir[1]).max(1e-300);
                let c = clearance * (1.0 + 1e-9) + 1e-9;
                q = [b[0] + dir[0] / l * c, b[1] + dir[1] / l * c];
                moved = true;
            }
        }
        if !moved {
            return Some(q);
        }
    }
    None
}

/// True when the segments `p1p2` and `q1q2` intersect (touching counts).
pub fn segments_intersect(p1: Vec2, p2: Vec2, q1: Vec2, q2: Vec2) -> bool {
    let cross = |o: Vec2, a: Vec2, b: Vec2| (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
    let on = |a: Vec2, b: Vec2, p: Vec2| {
        p[0] >= a[0].min(b[0]) && p[0] <= a[0].max(b[0]) && p[1] >= a[1].min(b[1]) && p[1] <= a[1].max(b[1])
    };
    let d1 = cross(q1, q2, p1);
    let d2 = cross(q1, q2, p2);
    let d3 = cross(p1, p2, q1);
    let d4 = cross(p1, p2, q2);
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0)) && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0)) {
        return true;
    }
    (d1 == 0.0 && on(q1, q2, p1))
        || (d2 == 0.0 && on(q1, q2, p2))
        || (d3 == 0.0 && on(p1, p2, q1))
        || (d4 == 0.0 && on(p1, p2, q2))
}

/// Twice the signed area (> 0 counter-clockwise).
fn signed_area2(poly: &[Vec2]) -> f64 {
    let n = poly.len();
    (0..n).map(|i| poly[i][0] * poly[(i + 1) % n][1] - poly[(i + 1) % n][0] * poly[i][1]).sum()
}

/// Triangles of a simple polygon by ear clipping, counter-clockwise (normals +z). A polygon that
/// is not simple gives whatever ears it has (the outline is drawn anyway).
pub fn triangulate(poly: &[Vec2]) -> Vec<[u32; 3]> {
    let n = poly.len();
    if n < 3 {
        return Vec::new();
    }
    let mut idx: Vec<usize> = (0..n).collect();
    if signed_area2(poly) < 0.0 {
        idx.reverse();
    }
    let cross = |a: Vec2, b: Vec2, c: Vec2| (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    let mut out = Vec::with_capacity(n - 2);
    let mut guard = 0;
    while idx.len() > 3 && guard < 4 * n * n {
        guard += 1;
        let m = idx.len();
        let mut clipped = false;
        for k in 0..m {
            let (ia, ib, ic) = (idx[(k + m - 1) % m], idx[k], idx[(k + 1) % m]);
            let (a, b, c) = (poly[ia], poly[ib], poly[ic]);
            if cross(a, b, c) <= 0.0 {
                continue;
            }
            let inside = idx.iter().any(|&j| {
                j != ia
                    && j != ib
                    && j != ic
                    && cross(a, b, poly[j]) >= 0.0
                    && cross(b, c, poly[j]) >= 0.0
                    && cross(c, a, poly[j]) >= 0.0
            });
            if !inside {
                out.push([ia as u32, ib as u32, ic as u32]);
                idx.remove(k);
                clipped = true;
                break;
            }
        }
        if !clipped {
            break;
        }
    }
    if idx.len() == 3 {
        out.push([idx[0] as u32, idx[1] as u32, idx[2] as u32]);
    }
    out
}

/// Convex hull of `pts`, counter-clockwise (Andrew's monotone chain); fewer than 3 points are
/// returned as they are.
pub fn convex_hull(pts: &[Vec2]) -> Vec<Vec2> {
    let mut p: Vec<Vec2> = pts.iter().copied().filter(|q| q[0].is_finite() && q[1].is_finite()).collect();
    if p.len() < 3 {
        return p;
    }
    p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    let cross = |o: Vec2, a: Vec2, b: Vec2| (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
    let mut hull: Vec<Vec2> = Vec::with_capacity(2 * p.len());
    // The lower chain left to right, then the upper chain right to left.
    for pass in 0..2 {
        let start = hull.len();
        for k in 0..p.len() {
            let q = if pass == 0 { p[k] } else { p[p.len() - 1 - k] };
            while hull.len() >= start + 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 0.0 {
                hull.pop();
            }
            hull.push(q);
        }
        hull.pop();
    }
    hull
}

/// The least clearance `signed_distance(q, polygon) − r` of points q from polygons over
/// everything observed (∞ before the first, or without polygons). A polygon whose
/// [`bounding_circle`] shows that it cannot lower the least so far (|q − c| − R − r ≥ least) is
/// skipped; [`PolygonClearance::observe_every`] is the plain path that measures every polygon.
#[derive(Debug, Clone)]
pub struct PolygonClearance<'a> {
    polygons: &'a [Vec<Vec2>],
    /// Each polygon's bounding circle (c, R).
    bounds: Vec<(Vec2, f64)>,
    /// The radius r taken off every clearance, miles.
    radius: f64,
    least: f64,
}

impl<'a> PolygonClearance<'a> {
    /// Nothing observed yet; clearances from `polygons`, less `radius`.
    pub fn new(polygons: &'a [Vec<Vec2>], radius: f64) -> Self {
        let bounds = polygons.iter().map(|poly| bounding_circle(poly)).collect();
        PolygonClearance { polygons, bounds, radius, least: f64::INFINITY }
    }

    /// Observes point `q`, skipping the polygons its bounding circles rule out.
    pub fn observe(&mut self, q: Vec2) {
        for (poly, (c, big_r)) in self.polygons.iter().zip(&self.bounds) {
            if dist(q, *c) - big_r - self.radius >= self.least {
                continue;
            }
            self.least = self.least.min(signed_distance(q, poly) - self.radius);
        }
    }

    /// The plain path: observes point `q` against every polygon.
    pub fn observe_every(&mut self, q: Vec2) {
        for poly in self.polygons {
            self.least = self.least.min(signed_distance(q, poly) - self.radius);
        }
    }

    /// The least clearance observed, miles.
    pub fn least(&self) -> f64 {
        self.least
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::uav::coverage::table_7_3_polygons;

    #[test]
    fn the_bounding_circle_bounds_the_signed_distance() {
        let mut rng = crate::sim::math::rng::Rng::new(9);
        for poly in table_7_3_polygons() {
            let (c, r) = bounding_circle(&poly);
            let mut tight: f64 = f64::INFINITY;
            for _ in 0..20_000 {
                let q = [c[0] + rng.uniform(-3.0 * r, 3.0 * r), c[1] + rng.uniform(-3.0 * r, 3.0 * r)];
                let gap = signed_distance(q, &poly) - (dist(q, c) - r);
                assert!(gap >= -1e-12, "{q:?}: {gap}");
                tight = tight.min(gap);
            }
            assert!(tight < 0.05 * r, "the bound is attained near the farthest vertex: {tight}");
        }
    }

    /// Flights of random points over the Table 7.3 polygons: skipping by bounding circles gives
    /// the least clearance of measuring every polygon, to 1e-12 mi (the bound holds to rounding;
    /// measured: the same bits).
    #[test]
    fn skipped_polygons_do_not_change_the_least_clearance() {
        let polys = table_7_3_polygons();
        let mut rng = crate::sim::math::rng::Rng::new(23);
        let mut same_bits = 0;
        for trial in 0..100 {
            let r = rng.uniform(0.0, 1.0);
            let (mut fast, mut plain) = (PolygonClearance::new(&polys, r), PolygonClearance::new(&polys, r));
            let mut q = [rng.uniform(0.0, 100.0), rng.uniform(0.0, 75.0)];
            for _ in 0..200 {
                q = [q[0] + rng.uniform(-1.0, 1.0), q[1] + rng.uniform(-1.0, 1.0)];
                fast.observe(q);
                plain.observe_every(q);
            }
            let (a, b) = (fast.least(), plain.least());
            assert!((a - b).abs() <= 1e-12, "trial {trial}: {a} vs {b}");
            same_bits += usize::from(a.to_bits() == b.to_bits());
        }
        assert!(same_bits > 90, "{same_bits} of 100 with the same bits");
        assert_eq!(PolygonClearance::new(&[], 0.25).least(), f64::INFINITY);
    }

    #[test]
    fn polygon_helpers() {
        let polys = table_7_3_polygons();
        assert!(point_in_polygon([25.0, 12.0], &polys[0]));
        assert!(!point_in_polygon([35.0, 12.0], &polys[0]));
        assert!(point_in_polygon([70.0, 60.0], &polys[1]));
        let q = push_out([25.0, 12.0], &polys, 1.0).unwrap();
        assert!(signed_distance(q, &polys[0]) >= 1.0 - 1e-9, "{q:?}");
        assert!(segments_intersect([0.0, 0.0], [2.0, 2.0], [0.0, 2.0], [2.0, 0.0]));
        assert!(!segments_intersect([0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]));
    }

    #[test]
    fn ear_clipping_covers_the_polygon_area() {
        // A non-convex "L" given clockwise.
        let poly = vec![[0.0, 0.0], [0.0, 2.0], [1.0, 2.0], [1.0, 1.0], [2.0, 1.0], [2.0, 0.0]];
        let tris = triangulate(&poly);
        assert_eq!(tris.len(), 4);
        let area: f64 = tris
            .iter()
            .map(|t| {
                let (a, b, c) = (poly[t[0] as usize], poly[t[1] as usize], poly[t[2] as usize]);
                0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
            })
            .sum();
        // Every triangle counter-clockwise, total = the L's area 3.
        assert!((area - 3.0).abs() < 1e-12, "{area}");
        for t in &tris {
            let (a, b, c) = (poly[t[0] as usize], poly[t[1] as usize], poly[t[2] as usize]);
            assert!((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]) > 0.0);
        }
    }

    #[test]
    fn hull_of_a_triangle_formation_and_inner_points() {
        let h = convex_hull(&[[0.0, 0.0], [2.0, 0.0], [1.0, 0.2], [1.0, 2.0], [1.0, 1.0]]);
        assert_eq!(h, vec![[0.0, 0.0], [2.0, 0.0], [1.0, 2.0]]);
        assert_eq!(convex_hull(&[[1.0, 1.0], [0.0, 0.0]]).len(), 2);
    }
}
