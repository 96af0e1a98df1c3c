//! The least distance between two UAVs of a team, measured after every integration step: pair
//! by pair for a small team, through the grid (pairs within a cap only) for a large one, where
//! all pairs would cost O(N²) every step. [`LeastSeparation::all_pairs`] is the plain path.
//! With it the least clearance from obstacles, one root per obstacle
//! ([`least_obstacle_clearance`]; the plain path [`least_obstacle_clearance_each`] takes one per
//! UAV and obstacle).

use crate::sim::uav::grid::{SpatialGrid, SCAN_BELOW};
use crate::sim::uav::{dist2, min_pair_dist2, Vec2};

/// The least pairwise distance of a team's positions, up to a cap.
#[derive(Debug, Clone)]
pub struct LeastSeparation {
    grid: SpatialGrid,
    /// Pairs farther apart than this are not looked at, miles.
    cap: f64,
}

impl LeastSeparation {
    /// Measures pairs within `cap` miles (farther ones count as ∞).
    pub fn new(cap: f64) -> Self {
        LeastSeparation { grid: SpatialGrid::new(1.0), cap }
    }

    /// The least distance between two of `pts` if it is at most the cap, else ∞: all pairs
    /// below [`SCAN_BELOW`] points, through the grid above. The same bits as
    /// [`LeastSeparation::all_pairs`].
    pub fn within_cap(&mut self, pts: &[Vec2]) -> f64 {
        let cap = self.cap;
        if pts.len() < SCAN_BELOW {
            // A small team: each pair once (the grid would scan all points from each); the least
            // pair within the cap is the least pair, if it is within the cap.
            let m = min_pair_dist2(pts);
            return if m <= cap * cap { m.sqrt() } else { f64::INFINITY };
        }
        let mut m = f64::INFINITY;
        self.grid.rebuild(pts, cap);
        for (i, p) in pts.iter().enumerate() {
            self.grid.for_each_within(*p, cap, i, |_, d2| m = m.min(d2));
        }
        // √ is monotone and correctly rounded: the root of the least square is the least distance.
        m.sqrt()
    }

    /// The plain path: the least distance over every pair of `pts` within the cap (∞ if none).
    pub fn all_pairs(&self, pts: &[Vec2]) -> f64 {
        let cap2 = self.cap * self.cap;
        let mut m = f64::INFINITY;
        for (i, &p) in pts.iter().enumerate() {
            for &q in &pts[i + 1..] {
                let d2 = dist2(p, q);
                if d2 <= cap2 {
                    m = m.min(d2.sqrt());
                }
            }
        }
        m
    }
}

/// The least ‖(x, y) − o_k‖ − R_k − r over the UAV positions `pts` and the obstacles
/// `(x, y, R)` (∞ without obstacles), miles: the nearest UAV of each obstacle by squared
/// distance, then one root. √ and the subtractions are monotone (and correctly rounded), so this
/// is [`least_obstacle_clearance_each`] bit for bit.
pub fn least_obstacle_clearance(pts: &[Vec2], obstacles: impl IntoIterator<Item = [f64; 3]>, r: f64) -> f64 {
    let mut clear = f64::INFINITY;
    for o in obstacles {
        let d2 = pts.iter().fold(f64::INFINITY, |m, q| m.min((q[0] - o[0]).powi(2) + (q[1] - o[1]).powi(2)));
        clear = clear.min(d2.sqrt() - o[2] - r);
    }
    clear
}

/// The plain path: the least ‖(x, y) − o_k‖ − R_k − r over every UAV and obstacle.
pub fn least_obstacle_clearance_each(pts: &[Vec2], obstacles: impl IntoIterator<Item = [f64; 3]>, r: f64) -> f64 {
    let mut clear = f64::INFINITY;
    for o in obstacles {
        for q in pts {
            clear = clear.min(((q[0] - o[0]).powi(2) + (q[1] - o[1]).powi(2)).sqrt() - o[2] - r);
        }
    }
    clear
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::uav::Rng;

    /// Random teams on both sides of [`SCAN_BELOW`], spread so that the least pair is sometimes
    /// beyond the cap: the grid and the pair loop give the plain all-pairs bits.
    #[test]
    fn within_cap_is_the_least_of_all_pairs() {
        let mut rng = Rng::new(29);
        let (mut capped, mut grid_cases) = (0, 0);
        for trial in 0..300 {
            let n = 2 + rng.below(80);
            let spread = rng.uniform(1.0, 400.0);
            let pts: Vec<Vec2> = (0..n).map(|_| [rng.uniform(0.0, spread), rng.uniform(0.0, spread)]).collect();
            let mut s = LeastSeparation::new(rng.uniform(0.5, 8.0));
            let (fast, plain) = (s.within_cap(&pts), s.all_pairs(&pts));
            assert_eq!(fast.to_bits(), plain.to_bits(), "trial {trial}: {n} points, {fast} vs {plain}");
            capped += usize::from(plain.is_infinite());
            grid_cases += usize::from(n >= SCAN_BELOW && plain.is_finite());
        }
        assert!(capped > 10 && grid_cases > 10, "{capped} capped, {grid_cases} through the grid");
        assert_eq!(LeastSeparation::new(1.0).within_cap(&[[0.0, 0.0]]), f64::INFINITY);
    }

    /// Random teams among random obstacles, near and far: one root per obstacle gives the
    /// clearance of one root per UAV and obstacle, bit for bit.
    #[test]
    fn obstacle_clearance_is_the_least_of_each_uav() {
        let mut rng = Rng::new(31);
        let mut inside = 0;
        for trial in 0..300 {
            let pts: Vec<Vec2> =
                (0..1 + rng.below(40)).map(|_| [rng.uniform(0.0, 30.0), rng.uniform(0.0, 30.0)]).collect();
            let obstacles: Vec<[f64; 3]> = (0..rng.below(6))
                .map(|_| [rng.uniform(-5.0, 35.0), rng.uniform(-5.0, 35.0), rng.uniform(0.1, 3.0)])
                .collect();
            let r = rng.uniform(0.0, 0.5);
            let fast = least_obstacle_clearance(&pts, obstacles.iter().copied(), r);
            let plain = least_obstacle_clearance_each(&pts, obstacles.iter().copied(), r);
            assert_eq!(fast.to_bits(), plain.to_bits(), "trial {trial}: {fast} vs {plain}");
            inside += usize::from(plain < 0.0);
        }
        assert!(inside > 10, "{inside} runs with a UAV inside an obstacle");
    }
}
