//! Chapter 7: UAV motion planning (section 7.2), coverage search (section 7.4) and cooperative
//! formation control (section 7.3), simulation core only.
//!
//! Units: the maps of Tables 7.1–7.3 are in miles, so lengths here are miles, times seconds,
//! speeds miles per second and angles radians. Everything is f64, fixed-step and seeded.
//!
//! - [`planner`]: the unicycle (7.1.1), the path family (7.2.1)–(7.2.2) with parameter a4, the
//!   controls (7.2.3), the avoidance condition (7.2.7) for moving discs, receding replanning every
//!   T_s and the mission-time extension of Theorem 12.
//! - [`coverage`]: the hexagonal cover of the rectangle of Table 7.1, Voronoi assignment to the
//!   UAVs of Table 7.2, the counter-clockwise waypoint order, the polygons of Table 7.3.
//! - [`polygon`]: plane polygon geometry (inside test, signed distance, push-out, segment
//!   intersection, ear-clipping triangulation, convex hull).
//! - [`mission`]: the search mission driver (parameters, run, metrics), measuring coverage on a
//!   [`coverage_grid`].
//! - [`formation`]: feedback linearisation (7.3.1), Frenet-frame formations (7.3.2), the
//!   cooperative control (7.3.5)–(7.3.7) with the switching matrices of section 7.4.1, trajectories
//!   of section 7.3.3 and collision avoidance (7.3.9); the formation driver.
//! - [`grid`]: a uniform spatial hash for neighbour-limited sensing (no O(N²) scans).

pub mod coverage;
pub mod coverage_grid;
pub mod formation;
pub mod grid;
pub mod mission;
pub mod planner;
pub mod polygon;

/// A point or vector in the plane, miles.
pub type Vec2 = [f64; 2];

/// Largest |x| or |y| of a point of a chapter-7 map, miles (the shipped maps span about 100): a
/// start, a waypoint, an obstacle or a target farther out is bad input, not a flight of years.
pub const MAP_LIMIT: f64 = 1e5;

/// Checks that `p` is a finite point of the map (|x|, |y| ≤ [`MAP_LIMIT`]); `field` names it.
pub fn check_map_point(field: &str, p: Vec2) -> Result<(), crate::sim::SimError> {
    if p.iter().all(|v| v.is_finite() && v.abs() <= MAP_LIMIT) {
        Ok(())
    } else {
        Err(crate::sim::SimError::invalid(field, "a point with |x|, |y| ≤ 1e5 mi", format!("{p:?}")))
    }
}

/// The seeded generator every chapter shares ([`crate::sim::math::rng`]).
pub use crate::sim::math::rng::Rng;

/// Angle wrapped into (−π, π].
pub fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::PI;
    let mut w = a.rem_euclid(2.0 * PI);
    if w > PI {
        w -= 2.0 * PI;
    }
    w
}

/// a − b.
pub(crate) fn sub(a: Vec2, b: Vec2) -> Vec2 {
    [a[0] - b[0], a[1] - b[1]]
}

/// ‖a‖ as √(a₀² + a₁²): map coordinates are miles (bounded by the validated map), far from the
/// overflow `hypot` guards against, and the plain form is several times faster in the hot loops.
#[inline]
pub(crate) fn norm(a: Vec2) -> f64 {
    (a[0] * a[0] + a[1] * a[1]).sqrt()
}

/// ‖a − b‖.
pub(crate) fn dist(a: Vec2, b: Vec2) -> f64 {
    norm(sub(a, b))
}

/// ‖a − b‖².
#[inline]
pub(crate) fn dist2(a: Vec2, b: Vec2) -> f64 {
    let (dx, dy) = (a[0] - b[0], a[1] - b[1]);
    dx * dx + dy * dy
}

/// The least squared distance between two of `pts`, each pair once (∞ for fewer than two). Its
/// root is the least distance exactly (√ is monotone and correctly rounded).
pub(crate) fn min_pair_dist2(pts: &[Vec2]) -> f64 {
    let mut m = f64::INFINITY;
    for (i, &p) in pts.iter().enumerate() {
        for &q in &pts[i + 1..] {
            m = m.min(dist2(p, q));
        }
    }
    m
}

/// Checks that `v` is finite, naming the field otherwise.
pub(crate) fn finite(name: &str, v: f64) -> Result<f64, crate::sim::SimError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(crate::sim::SimError::invalid(name, "a finite number", v))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rng_is_seeded_and_uniform() {
        let mut a = Rng::new(7);
        let mut b = Rng::new(7);
        let mut c = Rng::new(8);
        let xs: Vec<u64> = (0..8).map(|_| a.next_u64()).collect();
        let ys: Vec<u64> = (0..8).map(|_| b.next_u64()).collect();
        let zs: Vec<u64> = (0..8).map(|_| c.next_u64()).collect();
        assert_eq!(xs, ys);
        assert_ne!(xs, zs);
        let mut counts = [0usize; 3];
        for _ in 0..30_000 {
            counts[a.below(3)] += 1;
        }
        for n in counts {
            assert!((9_000..11_000).contains(&n), "{counts:?}");
        }
        let m: f64 = (0..10_000).map(|_| a.uniform(2.0, 4.0)).sum::<f64>() / 10_000.0;
        assert!((m - 3.0).abs() < 0.03, "{m}");
    }

    #[test]
    fn wrap_angle_range() {
        use std::f64::consts::PI;
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(-PI / 2.0 - 2.0 * PI) + PI / 2.0).abs() < 1e-12);
        assert!(wrap_angle(-PI) > 0.0);
    }
}
