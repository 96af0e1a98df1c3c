//! A uniform spatial grid (bucketed hash) for neighbour-limited sensing: each query visits only the
//! cells within the radius, never all N points.

use super::Vec2;

/// Points bucketed into square cells of side `cell` (counting sort: no per-cell allocation).
#[derive(Debug, Clone, Default)]
pub struct SpatialGrid {
    cell: f64,
    origin: Vec2,
    nx: usize,
    ny: usize,
    /// Start of each cell's run in `items` (length nx·ny + 1).
    starts: Vec<u32>,
    /// Point indices sorted by cell.
    items: Vec<u32>,
    /// Cell of each point.
    cell_of: Vec<u32>,
    points: Vec<Vec2>,
    /// Fewer than [`SCAN_BELOW`] points: queries scan them all (no buckets).
    scan: bool,
}

/// Below this many points a query scans them all, in index order: cheaper than bucketing them
/// (a six-UAV team rebuilt twice a step), and the same points are found. Callers with teams this
/// small may skip the grid and go over the pairs themselves.
pub const SCAN_BELOW: usize = 32;

/// Most cells per axis; larger extents grow the cell instead (keeps memory bounded).
const MAX_CELLS_PER_AXIS: usize = 4096;

impl SpatialGrid {
    /// An empty grid whose cells are at least `cell` wide (> 0).
    pub fn new(cell: f64) -> Self {
        SpatialGrid { cell: if cell > 0.0 && cell.is_finite() { cell } else { 1.0 }, ..Default::default() }
    }

    /// Cell side actually used by the last [`SpatialGrid::rebuild`].
    pub fn cell(&self) -> f64 {
        self.cell
    }

    /// Re-buckets `points` (non-finite points are kept out of every cell). Reuses storage.
    pub fn rebuild(&mut self, points: &[Vec2], min_cell: f64) {
        self.points.clear();
        self.points.extend_from_slice(points);
        self.scan = points.len() < SCAN_BELOW;
        if self.scan {
            return;
        }
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in points.iter().filter(|p| p[0].is_finite() && p[1].is_finite()) {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        if !lo[0].is_finite() {
            lo = [0.0; 2];
            hi = [0.0; 2];
        }
        let mut cell = if min_cell > 0.0 && min_cell.is_finite() { min_cell } else { 1.0 };
        let ext = (hi[0] - lo[0]).max(hi[1] - lo[1]);
        if ext / cell > MAX_CELLS_PER_AXIS as f64 - 1.0 {
            cell = ext / (MAX_CELLS_PER_AXIS as f64 - 1.0);
        }
        self.cell = cell;
        self.origin = lo;
        self.nx = ((hi[0] - lo[0]) / cell) as usize + 1;
        self.ny = ((hi[1] - lo[1]) / cell) as usize + 1;
        let ncell = self.nx * self.ny;
        self.starts.clear();
        self.starts.resize(ncell + 2, 0);
        self.cell_of.clear();
        let none = u32::MAX;
        for p in points {
            let c = if p[0].is_finite() && p[1].is_finite() {
                let (i, j) = self.cell_ij(*p);
                (j * self.nx + i) as u32
            } else {
                none
            };
            self.cell_of.push(c);
            if c != none {
                self.starts[c as usize + 2] += 1;
            }
        }
        for c in 2..self.starts.len() {
            self.starts[c] += self.starts[c - 1];
        }
        self.items.clear();
        self.items.resize(self.starts[ncell + 1] as usize, 0);
        for (k, &c) in self.cell_of.iter().enumerate() {
            if c != none {
                let slot = &mut self.starts[c as usize + 1];
                self.items[*slot as usize] = k as u32;
                *slot += 1;
            }
        }
        self.starts.pop();
    }

    fn cell_ij(&self, p: Vec2) -> (usize, usize) {
        let i = (((p[0] - self.origin[0]) / self.cell) as usize).min(self.nx.saturating_sub(1));
        let j = (((p[1] - self.origin[1]) / self.cell) as usize).min(self.ny.saturating_sub(1));
        (i, j)
    }

    /// Calls `f(j, d²)` for every stored point j ≠ `skip` within `radius` of `p` (inclusive), with
    /// d² its squared distance (callers that need d take the root; most need only j).
    pub fn for_each_within(&self, p: Vec2, radius: f64, skip: usize, mut f: impl FnMut(usize, f64)) {
        if radius.is_nan() || radius < 0.0 || !p[0].is_finite() || !p[1].is_finite() {
            return;
        }
        let r2 = radius * radius;
        if self.scan {
            // (A non-finite point fails d2 <= r2.)
            for (k, q) in self.points.iter().enumerate() {
                let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
                let d2 = dx * dx + dy * dy;
                if k != skip && d2 <= r2 {
                    f(k, d2);
                }
            }
            return;
        }
        if self.nx == 0 {
            return;
        }
        let cl = |v: f64, n: usize| -> Option<usize> {
            if v < 0.0 {
                Some(0)
            } else if v >= n as f64 {
                None
            } else {
                Some(v as usize)
            }
        };
        let lo_i = ((p[0] - radius - self.origin[0]) / self.cell).floor();
        let hi_i = ((p[0] + radius - self.origin[0]) / self.cell).floor();
        let lo_j = ((p[1] - radius - self.origin[1]) / self.cell).floor();
        let hi_j = ((p[1] + radius - self.origin[1]) / self.cell).floor();
        if hi_i < 0.0 || hi_j < 0.0 {
            return;
        }
        let (Some(i0), Some(j0)) = (cl(lo_i, self.nx), cl(lo_j, self.ny)) else { return };
        let i1 = (hi_i as usize).min(self.nx - 1);
        let j1 = (hi_j as usize).min(self.ny - 1);
        for j in j0..=j1 {
            let row = j * self.nx;
            let (a, b) = (self.starts[row + i0] as usize, self.starts[row + i1 + 1] as usize);
            for &k in &self.items[a..b] {
                let k = k as usize;
                if k == skip {
                    continue;
                }
                let q = self.points[k];
                let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
                let d2 = dx * dx + dy * dy;
                if d2 <= r2 {
                    f(k, d2);
                }
            }
        }
    }

    /// Indices of the stored points within `radius` of `p`, excluding `skip`, increasing.
    pub fn within(&self, p: Vec2, radius: f64, skip: usize) -> Vec<usize> {
        let mut out = Vec::new();
        self.for_each_within(p, radius, skip, |k, _| out.push(k));
        out.sort_unstable();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::uav::Rng;

    #[test]
    fn grid_query_equals_brute_force() {
        let mut rng = Rng::new(3);
        for trial in 0..20 {
            let n = 1 + rng.below(400);
            let spread = rng.uniform(0.5, 200.0);
            let pts: Vec<Vec2> = (0..n).map(|_| [rng.uniform(-spread, spread), rng.uniform(0.0, spread)]).collect();
            let mut g = SpatialGrid::new(1.0);
            let cell = rng.uniform(0.1, 30.0);
            g.rebuild(&pts, cell);
            for _ in 0..30 {
                let p = [rng.uniform(-1.2 * spread, 1.2 * spread), rng.uniform(-0.2 * spread, 1.2 * spread)];
                let r = rng.uniform(0.0, spread);
                let skip = rng.below(n + 1);
                let got = g.within(p, r, skip);
                let want: Vec<usize> = (0..n)
                    .filter(|&k| k != skip && (pts[k][0] - p[0]).powi(2) + (pts[k][1] - p[1]).powi(2) <= r * r)
                    .collect();
                assert_eq!(got, want, "trial {trial}");
            }
        }
    }

    #[test]
    fn huge_extent_and_non_finite_points_are_safe() {
        let pts = vec![[0.0, 0.0], [1e9, 1e9], [f64::NAN, 0.0], [1.0, 0.0]];
        let mut g = SpatialGrid::new(1.0);
        g.rebuild(&pts, 1e-6);
        assert_eq!(g.within([0.0, 0.0], 2.0, usize::MAX), vec![0, 3]);
        assert_eq!(g.within([1e9, 1e9], 1.0, 1), Vec::<usize>::new());
    }
}
