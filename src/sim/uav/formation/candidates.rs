//! The repulsion candidates of one sampling period: for each UAV, the UAVs whose φ lies within
//! reach of its own (the elastic range l of (7.3.9) plus what two UAVs can close in a period),
//! sampled at the period's start and held through its RK4 stages. The law tests only these pairs.
//!
//! A team under [`SCAN_BELOW`] goes over its pairs once each, a larger one asks the grid;
//! [`RepulsionCandidates::sample_all_pairs`] is the plain path beside them (every ordered pair).
//! The pair loop gives its rows bit for bit (index order, so the law sums in the same order);
//! the grid gives the same rows in cell order (tested).

use super::sensing::Adjacency;
use crate::sim::uav::grid::{SpatialGrid, SCAN_BELOW};
use crate::sim::uav::{dist2, Vec2};

/// Each UAV's repulsion candidates for the current sampling period.
#[derive(Debug, Clone, Default)]
pub struct RepulsionCandidates {
    rows: Adjacency,
    grid: SpatialGrid,
    /// φ_i of (7.3.1) at the period's start, miles.
    phi: Vec<Vec2>,
}

impl RepulsionCandidates {
    /// Candidates for a team of `n` UAVs, not yet sampled.
    pub fn new(n: usize) -> Self {
        RepulsionCandidates { rows: Adjacency::default(), grid: SpatialGrid::new(1.0), phi: Vec::with_capacity(n) }
    }

    /// Samples the candidates of the points `phi` within `reach` of one another: pair by pair for
    /// a team under [`SCAN_BELOW`] (rows in index order), through the grid for a larger one.
    #[inline]
    pub fn sample(&mut self, phi: impl IntoIterator<Item = Vec2>, reach: f64) {
        self.phi.clear();
        self.phi.extend(phi);
        let n = self.phi.len();
        self.rows.clear();
        if n < SCAN_BELOW {
            // A small team: each pair once, rows in index order (as the grid's scan gives them).
            let r2 = reach * reach;
            let mut rows = [0u32; SCAN_BELOW];
            for i in 0..n {
                for j in i + 1..n {
                    if dist2(self.phi[j], self.phi[i]) <= r2 {
                        rows[i] |= 1 << j;
                        rows[j] |= 1 << i;
                    }
                }
            }
            for mut bits in rows.into_iter().take(n) {
                while bits != 0 {
                    self.rows.push(bits.trailing_zeros());
                    bits &= bits - 1;
                }
                self.rows.close_row();
            }
            return;
        }
        self.grid.rebuild(&self.phi, reach);
        for i in 0..n {
            let rows = &mut self.rows;
            self.grid.for_each_within(self.phi[i], reach, i, |j, _| rows.push(j as u32));
            self.rows.close_row();
        }
    }

    /// The plain path: for each UAV i, every j ≠ i (in index order) whose φ lies within `reach`.
    pub fn sample_all_pairs(&mut self, phi: impl IntoIterator<Item = Vec2>, reach: f64) {
        self.phi.clear();
        self.phi.extend(phi);
        self.rows.clear();
        let r2 = reach * reach;
        for (i, &p) in self.phi.iter().enumerate() {
            for (j, &q) in self.phi.iter().enumerate() {
                if j != i && dist2(q, p) <= r2 {
                    self.rows.push(j as u32);
                }
            }
            self.rows.close_row();
        }
    }

    /// The candidates of UAV `i`.
    #[inline]
    pub fn row(&self, i: usize) -> &[u32] {
        self.rows.row(i)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::uav::Rng;

    /// Random teams on both sides of [`SCAN_BELOW`]: the pair loop gives the plain path's rows bit
    /// for bit, the grid the same rows (sorted: it visits cells, not indices).
    #[test]
    fn sampled_candidates_are_the_pairs_within_reach() {
        let mut rng = Rng::new(41);
        let (mut small, mut large, mut found) = (0, 0, 0);
        for trial in 0..200 {
            let n = 1 + rng.below(70);
            let spread = rng.uniform(1.0, 40.0);
            let phi: Vec<Vec2> = (0..n).map(|_| [rng.uniform(0.0, spread), rng.uniform(0.0, spread)]).collect();
            let reach = rng.uniform(0.5, 6.0);
            let (mut fast, mut plain) = (RepulsionCandidates::new(n), RepulsionCandidates::new(n));
            fast.sample(phi.iter().copied(), reach);
            plain.sample_all_pairs(phi.iter().copied(), reach);
            for i in 0..n {
                let (got, want) = (fast.row(i), plain.row(i));
                if n < SCAN_BELOW {
                    assert_eq!(got, want, "trial {trial}, UAV {i}");
                } else {
                    let mut sorted = got.to_vec();
                    sorted.sort_unstable();
                    assert_eq!(sorted, want, "trial {trial}, UAV {i}");
                }
                found += want.len();
            }
            small += usize::from(n < SCAN_BELOW);
            large += usize::from(n >= SCAN_BELOW);
        }
        assert!(small > 20 && large > 20 && found > 1000, "{small} small, {large} large, {found} candidates");
    }
}
