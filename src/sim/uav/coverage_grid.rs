//! The coverage measure of the search (section 7.4): a grid of cells over the region, a cell
//! covered once some sensing disc held its centre. [`CoverageGrid::mark`] fills a disc row by
//! row from its half chords (truncations instead of `floor`/`ceil` calls, rows in blocks); the
//! plain path [`CoverageGrid::mark_by_centres`] tests every cell centre.

use super::coverage::Rect;
use super::{dist2, Vec2};

/// Cells swept by sensing discs, on a grid of cell centres over the region.
pub struct CoverageGrid {
    rect: Rect,
    nx: usize,
    ny: usize,
    hit: Vec<bool>,
}

impl CoverageGrid {
    /// An unmarked grid over `rect` with cells at most `cell` miles wide.
    pub fn new(rect: Rect, cell: f64) -> Self {
        let nx = ((rect.x1 - rect.x0) / cell).ceil().max(1.0) as usize;
        let ny = ((rect.y1 - rect.y0) / cell).ceil().max(1.0) as usize;
        CoverageGrid { rect, nx, ny, hit: vec![false; nx * ny] }
    }

    /// The centre of cell (i, j).
    pub fn centre(&self, i: usize, j: usize) -> Vec2 {
        let cx = (self.rect.x1 - self.rect.x0) / self.nx as f64;
        let cy = (self.rect.y1 - self.rect.y0) / self.ny as f64;
        [self.rect.x0 + (i as f64 + 0.5) * cx, self.rect.y0 + (j as f64 + 0.5) * cy]
    }

    /// Marks every cell whose centre lies within `r` of `p`, row by row from the half chords.
    pub fn mark(&mut self, p: Vec2, r: f64) {
        let cx = (self.rect.x1 - self.rect.x0) / self.nx as f64;
        let cy = (self.rect.y1 - self.rect.y0) / self.ny as f64;
        let inv_cx = 1.0 / cx;
        let j0 = (((p[1] - r - self.rect.y0) / cy).floor().max(0.0)) as usize;
        let j1 = (((p[1] + r - self.rect.y0) / cy).ceil().max(0.0) as usize).min(self.ny);
        let r2 = r * r;
        // Cells whose centre x lies in [p.x − h, p.x + h] (h the half chord of row j):
        // i0 = max(⌈a⌉, 0), i1 = ⌊b⌋ (none when b < 0), with ⌈·⌉ and ⌊·⌋ of non-negative values
        // by truncation (`ceil`/`floor` are library calls on baseline x86-64). Rows go in blocks:
        // the half chords of a block first (vectorised square roots), then the fills.
        const BLOCK: usize = 16;
        let mut j = j0;
        while j < j1 {
            let len = BLOCK.min(j1 - j);
            let mut h2 = [0.0f64; BLOCK];
            for (k, v) in h2.iter_mut().enumerate().take(len) {
                let dy = self.rect.y0 + ((j + k) as f64 + 0.5) * cy - p[1];
                *v = r2 - dy * dy;
            }
            let h: [f64; BLOCK] = std::array::from_fn(|k| h2[k].max(0.0).sqrt());
            for k in 0..len {
                if h2[k] < 0.0 {
                    continue;
                }
                let a = (p[0] - h[k] - self.rect.x0) * inv_cx - 0.5;
                let b = (p[0] + h[k] - self.rect.x0) * inv_cx - 0.5;
                if b.is_nan() || b < 0.0 {
                    continue;
                }
                let i0 = if a > 0.0 {
                    let t = a as usize;
                    t + usize::from((t as f64) < a)
                } else {
                    0
                };
                let i1 = (b as usize).min(self.nx - 1);
                let row = (j + k) * self.nx;
                if i0 <= i1 {
                    self.hit[row + i0..=row + i1].fill(true);
                }
            }
            j += len;
        }
    }

    /// Marks every cell that `other` (a grid of the same region and cell) marks.
    pub fn or(&mut self, other: &CoverageGrid) {
        for (a, b) in self.hit.iter_mut().zip(&other.hit) {
            *a |= *b;
        }
    }

    /// The plain path beside [`CoverageGrid::mark`]: every cell of the grid, marked when its
    /// centre c has ‖c − p‖² ≤ r².
    pub fn mark_by_centres(&mut self, p: Vec2, r: f64) {
        for j in 0..self.ny {
            for i in 0..self.nx {
                if dist2(self.centre(i, j), p) <= r * r {
                    self.hit[j * self.nx + i] = true;
                }
            }
        }
    }

    /// The fraction of cells marked.
    pub fn fraction(&self) -> f64 {
        self.hit.iter().filter(|h| **h).count() as f64 / self.hit.len() as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::uav::{dist, Rng};

    /// A disc marks the cells whose centres it holds (off its rim), about its area.
    #[test]
    fn coverage_grid_marks_a_disc() {
        let mut g = CoverageGrid::new(Rect { x0: 0.0, y0: 0.0, x1: 10.0, y1: 10.0 }, 0.05);
        g.mark([5.0, 5.0], 2.0);
        let want = std::f64::consts::PI * 4.0 / 100.0;
        assert!((g.fraction() - want).abs() < 2e-3, "{} vs {want}", g.fraction());
        for j in 0..g.ny {
            for i in 0..g.nx {
                let c = g.centre(i, j);
                let d = dist(c, [5.0, 5.0]);
                if (d - 2.0).abs() > 1e-9 {
                    assert_eq!(g.hit[j * g.nx + i], d <= 2.0, "{c:?}");
                }
            }
        }
    }

    /// Random discs on random grids (inside, across the edges, off the region): the row fill
    /// marks the plain path's cells, except perhaps cells whose centre lies within 1e-9 mi of the
    /// rim (there the two roundings of "inside" may differ).
    #[test]
    fn row_fill_marks_the_cells_of_the_plain_path() {
        let mut rng = Rng::new(13);
        let (mut marked, mut on_rim) = (0usize, 0usize);
        for trial in 0..200 {
            let rect = Rect { x0: rng.uniform(-5.0, 5.0), y0: rng.uniform(-5.0, 5.0), x1: 0.0, y1: 0.0 };
            let rect = Rect { x1: rect.x0 + rng.uniform(1.0, 30.0), y1: rect.y0 + rng.uniform(1.0, 30.0), ..rect };
            let cell = rng.uniform(0.1, 2.0);
            let (mut fast, mut plain) = (CoverageGrid::new(rect, cell), CoverageGrid::new(rect, cell));
            for _ in 0..3 {
                let p = [rng.uniform(rect.x0 - 5.0, rect.x1 + 5.0), rng.uniform(rect.y0 - 5.0, rect.y1 + 5.0)];
                let r = rng.uniform(0.05, 8.0);
                fast.mark(p, r);
                plain.mark_by_centres(p, r);
                for j in 0..fast.ny {
                    for i in 0..fast.nx {
                        let k = j * fast.nx + i;
                        if fast.hit[k] != plain.hit[k] {
                            let d = dist(fast.centre(i, j), p);
                            assert!((d - r).abs() < 1e-9, "trial {trial}: cell ({i}, {j}) at {d} from a disc of {r}");
                            on_rim += 1;
                        }
                    }
                }
            }
            marked += plain.hit.iter().filter(|h| **h).count();
        }
        assert!(marked > 10_000 && on_rim < 10, "{marked} marked, {on_rim} on the rim");
    }
}
