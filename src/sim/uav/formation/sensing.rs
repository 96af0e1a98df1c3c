//! The sensing graph s_ij of (7.3.5), sampled once per sampling period and held through its RK4
//! stages: a seeded draw among the switching matrices S1–S3 of section 7.4.1, or the UAVs within
//! `sensing_range` found through the grid; with it the weights 1/(Σ_k s_ik) of (7.3.7).

use super::params::{FormationParams, SensingMode};
use crate::sim::robust::link::LinkModel;
use crate::sim::uav::grid::SpatialGrid;
use crate::sim::uav::{Rng, Vec2};

/// The sensing matrices S1, S2, S3 of section 7.4.1: for row i, the UAV j (0-based) it senses
/// besides itself, if any.
pub const SWITCHING_PARENTS: [[Option<usize>; 6]; 3] = [
    // S1: a chain, i senses i − 1.
    [None, Some(0), Some(1), Some(2), Some(3), Some(4)],
    // S2: a star, every UAV senses UAV 1.
    [None, Some(0), Some(0), Some(0), Some(0), Some(0)],
    // S3: rows 3–6 sense UAVs 2, 1, 2, 4.
    [None, Some(0), Some(1), Some(0), Some(1), Some(3)],
];

/// One row of UAV indices per UAV (its sensed neighbours, or its repulsion candidates), flattened
/// into one buffer (compressed sparse rows): rebuilt every period without allocating.
#[derive(Debug, Clone, Default)]
pub struct Adjacency {
    start: Vec<u32>,
    idx: Vec<u32>,
}

impl Adjacency {
    /// No rows.
    pub fn clear(&mut self) {
        self.start.clear();
        self.start.push(0);
        self.idx.clear();
    }

    /// Appends `j` to the row being built.
    #[inline]
    pub fn push(&mut self, j: u32) {
        self.idx.push(j);
    }

    /// Sorts the row being built.
    pub fn sort_open_row(&mut self) {
        let s = self.start.last().map_or(0, |&s| s as usize);
        self.idx[s..].sort_unstable();
    }

    /// Ends the row being built.
    #[inline]
    pub fn close_row(&mut self) {
        self.start.push(self.idx.len() as u32);
    }

    /// Row `i`.
    #[inline]
    pub fn row(&self, i: usize) -> &[u32] {
        &self.idx[self.start[i] as usize..self.start[i + 1] as usize]
    }

    /// The number of closed rows.
    pub fn rows(&self) -> usize {
        self.start.len().saturating_sub(1)
    }
}

/// The sensing graph of the current sampling period.
#[derive(Debug, Clone)]
pub struct SensingGraph {
    mode: SensingMode,
    /// `sensing_range` (range mode), miles.
    range: f64,
    /// Least grid cell of the range queries, miles.
    cell: f64,
    rng: Rng,
    /// s_i0 = 1: UAV i senses the virtual leader.
    senses_leader: Vec<bool>,
    /// N_i: the UAVs that UAV i senses, increasing.
    neighbours: Adjacency,
    /// 1/(1 + |N_i| + s_i0) of (7.3.7) per UAV.
    inv_count: Vec<f64>,
    /// Which of S1–S3 holds (0..3; switching only).
    matrix: Option<u8>,
    grid: SpatialGrid,
    /// The UAV positions of the last range query.
    positions: Vec<Vec2>,
    /// Lossy links (issue 18), when on.
    links: Option<LinkModel>,
    /// Sampling periods drawn so far (the key of the links' draws).
    period: u64,
    /// s_i0 this period: senses the leader and the link delivered.
    leader_now: Vec<bool>,
    /// The links lost this period, (j, i): i did not hear j (j = the team's size: the leader).
    dropped: Vec<(u32, u32)>,
    /// Links lost over the run.
    dropped_total: u64,
    /// The rows before the links' draws (reused).
    raw: Adjacency,
}

/// s_i0 of the parameters, one flag per UAV.
fn senses_leader_copy(p: &FormationParams, n: usize) -> Vec<bool> {
    let mut on = vec![false; n];
    for &i in &p.leader_sensed_by {
        on[i] = true;
    }
    on
}

impl SensingGraph {
    /// The graph of validated parameters, not yet sampled.
    pub fn new(p: &FormationParams) -> Self {
        let n = p.starts.len();
        let senses_leader = senses_leader_copy(p, n);
        SensingGraph {
            mode: p.sensing,
            range: p.sensing_range,
            cell: p.sensing_range.max(p.elastic_range),
            rng: Rng::new(p.seed),
            senses_leader,
            neighbours: Adjacency::default(),
            inv_count: vec![1.0; n],
            matrix: None,
            grid: SpatialGrid::new(1.0),
            positions: Vec::with_capacity(n),
            links: p.links,
            period: 0,
            leader_now: senses_leader_copy(p, n),
            dropped: Vec::new(),
            dropped_total: 0,
            raw: Adjacency::default(),
        }
    }

    /// Samples the graph at poses `q` (`(x, y, θ)` per UAV).
    pub fn sample(&mut self, q: &[[f64; 3]]) {
        let n = q.len();
        self.neighbours.clear();
        match self.mode {
            SensingMode::Switching => {
                let m = self.rng.below(3);
                self.matrix = Some(m as u8);
                for i in 0..n {
                    if let Some(j) = SWITCHING_PARENTS[m][i] {
                        self.neighbours.push(j as u32);
                    }
                    self.neighbours.close_row();
                }
            }
            SensingMode::Range => {
                self.matrix = None;
                self.positions.clear();
                self.positions.extend(q.iter().map(|q| [q[0], q[1]]));
                self.grid.rebuild(&self.positions, self.cell);
                for i in 0..n {
                    let nbr = &mut self.neighbours;
                    self.grid.for_each_within(self.positions[i], self.range, i, |j, _| nbr.push(j as u32));
                    self.neighbours.sort_open_row();
                    self.neighbours.close_row();
                }
            }
        }
        if let Some(m) = self.links {
            self.drop_links(&m, n);
        }
        let leader = if self.links.is_some() { &self.leader_now } else { &self.senses_leader };
        for i in 0..n {
            let count = 1.0 + self.neighbours.row(i).len() as f64 + if leader[i] { 1.0 } else { 0.0 };
            self.inv_count[i] = 1.0 / count;
        }
        self.period += 1;
    }

    /// Draws this period's lost links (`m`, `n` UAVs): the rows keep the delivered ones, the
    /// leader's link s_i0 too; the lost ones are listed in [`SensingGraph::dropped`].
    fn drop_links(&mut self, m: &LinkModel, n: usize) {
        std::mem::swap(&mut self.raw, &mut self.neighbours);
        self.neighbours.clear();
        self.dropped.clear();
        for i in 0..n {
            for &j in self.raw.row(i) {
                if m.delivers(self.period, j as usize, i) {
                    self.neighbours.push(j);
                } else {
                    self.dropped.push((j, i as u32));
                }
            }
            self.neighbours.close_row();
            self.leader_now[i] = self.senses_leader[i] && m.delivers(self.period, n, i);
            if self.senses_leader[i] && !self.leader_now[i] {
                self.dropped.push((n as u32, i as u32));
            }
        }
        self.dropped_total += self.dropped.len() as u64;
    }

    /// The links lost this period, (j, i): UAV i did not hear j; j equal to the team's size is
    /// the virtual leader. Empty with perfect links.
    pub fn dropped(&self) -> &[(u32, u32)] {
        &self.dropped
    }

    /// Links lost over the run, `None` with perfect links.
    pub fn dropped_total(&self) -> Option<u64> {
        self.links.map(|_| self.dropped_total)
    }

    /// N_i: the UAVs that UAV i senses (0-based, increasing; the leader is not listed).
    #[inline]
    pub fn neighbours(&self, i: usize) -> &[u32] {
        self.neighbours.row(i)
    }

    /// 1/(Σ_k s_ik) = 1/(1 + |N_i| + s_i0), the weight of (7.3.7).
    #[inline]
    pub fn inv_count(&self, i: usize) -> f64 {
        self.inv_count[i]
    }

    /// Which of S1–S3 holds (0..3), `None` in range mode.
    pub fn matrix(&self) -> Option<u8> {
        self.matrix
    }

    /// The edges (j, i): UAV i senses UAV j.
    pub fn edges(&self) -> Vec<(u32, u32)> {
        let mut out = Vec::new();
        for i in 0..self.neighbours.rows() {
            for &j in self.neighbours.row(i) {
                out.push((j, i as u32));
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::uav::dist2;
    use crate::sim::uav::grid::SCAN_BELOW;

    /// Range sensing through the grid finds, for teams on both sides of [`SCAN_BELOW`], exactly
    /// the UAVs within `sensing_range` (the plain all-pairs rows), with the (7.3.7) weights; the
    /// switching mode rows are those of the drawn matrix.
    #[test]
    fn sensed_neighbours_are_the_uavs_in_range() {
        let mut rng = Rng::new(37);
        let (mut found, mut large) = (0, 0);
        for trial in 0..60 {
            let n = 1 + rng.below(70);
            let spread = rng.uniform(2.0, 60.0);
            let starts: Vec<[f64; 3]> =
                (0..n).map(|_| [rng.uniform(0.0, spread), rng.uniform(0.0, spread), 0.0]).collect();
            let p = FormationParams {
                starts: starts.clone(),
                sensing: SensingMode::Range,
                sensing_range: rng.uniform(0.5, 8.0),
                leader_sensed_by: vec![0],
                ..Default::default()
            };
            let mut g = SensingGraph::new(&p);
            g.sample(&starts);
            assert_eq!(g.matrix(), None);
            let r2 = p.sensing_range * p.sensing_range;
            for i in 0..n {
                let want: Vec<u32> = (0..n)
                    .filter(|&j| j != i && dist2([starts[j][0], starts[j][1]], [starts[i][0], starts[i][1]]) <= r2)
                    .map(|j| j as u32)
                    .collect();
                assert_eq!(g.neighbours(i), &want[..], "trial {trial}, UAV {i} of {n}");
                let count = 1.0 + want.len() as f64 + if i == 0 { 1.0 } else { 0.0 };
                assert_eq!(g.inv_count(i), 1.0 / count);
                found += want.len();
            }
            large += usize::from(n >= SCAN_BELOW);
        }
        assert!(found > 500 && large > 10, "{found} sensed pairs, {large} teams through the grid");
        let p = FormationParams::default();
        let mut g = SensingGraph::new(&p);
        g.sample(&p.starts);
        let m = g.matrix().expect("switching draws a matrix") as usize;
        for (i, parent) in SWITCHING_PARENTS[m].iter().enumerate() {
            assert_eq!(g.neighbours(i), parent.map(|j| j as u32).as_slice());
        }
    }
}
