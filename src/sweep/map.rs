//! What a sweep's figure shows, computed from its rows (no drawing here): a [`Heatmap`] of a
//! metric over the first two grid axes (the mean over the other axes and the Monte-Carlo
//! samples of each cell; a boolean metric or `success` as the fraction of runs for which it
//! holds), or a [`Histogram`] of the metric over all runs when the sweep has fewer than two
//! grid axes. The app's sweep panel and `nhsim sweep --plot` draw these.

use std::path::Path;

use super::directory::manifest_schema;
use super::manifest::{Manifest, CSV_FILE};
use super::row::{Cell, ColumnType, Schema};
use super::success::Success;
use super::summary::for_each_row;
use super::vary::{Values, Vary};
use super::SweepError;

/// The metric name that means "the `--success` expression holds".
pub const SUCCESS_METRIC: &str = "success";

/// A metric over two grid axes.
#[derive(Debug, Clone, PartialEq)]
pub struct Heatmap {
    /// The metric.
    pub metric: String,
    /// The horizontal axis: its path and its values' coordinates.
    pub x: Axis,
    /// The vertical axis.
    pub y: Axis,
    /// Row-major from the bottom row: `values[j * x.len() + i]` is cell (x_i, y_j); `None`
    /// where no run of the cell has a value (all failed).
    pub values: Vec<Option<f64>>,
}

/// One axis of a heatmap.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// The varied path.
    pub path: String,
    /// The coordinate of each value (the value for a numeric grid or list, else its index).
    pub coords: Vec<f64>,
    /// The values as the rows show them.
    pub labels: Vec<String>,
}

impl Axis {
    /// Number of values.
    pub fn len(&self) -> usize {
        self.coords.len()
    }

    /// True for an axis without values (never for a parsed sweep).
    pub fn is_empty(&self) -> bool {
        self.coords.is_empty()
    }

    /// The axis of `vary`.
    pub fn of(vary: &Vary) -> Axis {
        let labels: Vec<String> =
            (0..vary.len()).filter_map(|i| vary.value(i)).map(|v| v.cell.field().to_string()).collect();
        let numeric: Option<Vec<f64>> = (0..vary.len()).map(|i| vary.value(i).and_then(|v| v.cell.number())).collect();
        let coords = match (&vary.values, numeric) {
            (Values::Grid { .. } | Values::List(_), Some(c)) => c,
            _ => (0..labels.len()).map(|i| i as f64).collect(),
        };
        Axis { path: vary.path.clone(), coords, labels }
    }

    /// The index of the value nearest `coord`.
    pub fn nearest(&self, coord: f64) -> Option<usize> {
        (0..self.len()).min_by(|&a, &b| (self.coords[a] - coord).abs().total_cmp(&(self.coords[b] - coord).abs()))
    }
}

/// A metric's distribution over the runs.
#[derive(Debug, Clone, PartialEq)]
pub struct Histogram {
    /// The metric.
    pub metric: String,
    /// Bin edges (one more than `counts`).
    pub edges: Vec<f64>,
    /// Runs per bin.
    pub counts: Vec<usize>,
    /// Runs without a value (failed, or an empty cell).
    pub missing: usize,
}

/// A sweep figure.
#[derive(Debug, Clone, PartialEq)]
pub enum SweepFigure {
    /// Two grid axes or more.
    Heatmap(Heatmap),
    /// Fewer.
    Histogram(Histogram),
}

/// How a row gives the metric's value.
pub enum Metric {
    /// A numeric column.
    Number(usize),
    /// A boolean column: 1 or 0.
    Bool(usize),
    /// The success expression: 1 or 0.
    Success(Box<Success>),
}

impl Metric {
    /// The metric `name` of `schema` (`success` with a success expression).
    pub fn parse(name: &str, schema: &Schema, success: Option<&str>) -> Result<Metric, SweepError> {
        if name == SUCCESS_METRIC {
            return match success {
                Some(s) => Ok(Metric::Success(Box::new(Success::parse(s, schema)?))),
                None => Err(SweepError::arg("--plot", name, "the sweep has no --success expression")),
            };
        }
        match schema.index_of(name).map(|c| (c, schema.columns[c].ty)) {
            Some((c, ColumnType::Number)) => Ok(Metric::Number(c)),
            Some((c, ColumnType::Bool)) => Ok(Metric::Bool(c)),
            _ => Err(SweepError::arg(
                "--plot",
                name,
                "not a numeric or boolean column of the rows (nor `success`, with --success)",
            )),
        }
    }

    /// The value of the metric in `row`.
    pub fn value(&self, row: &[Cell]) -> Option<f64> {
        match self {
            Metric::Number(c) => row.get(*c).and_then(Cell::number),
            Metric::Bool(c) => match row.get(*c) {
                Some(Cell::Bool(b)) => Some(*b as u8 as f64),
                _ => None,
            },
            Metric::Success(s) => Some(s.holds(row) as u8 as f64),
        }
    }
}

/// Accumulates a heatmap's cells from rows.
#[derive(Debug, Clone)]
pub struct CellMeans {
    sums: Vec<(f64, usize)>,
}

impl CellMeans {
    /// `cells` empty cells.
    pub fn new(cells: usize) -> CellMeans {
        CellMeans { sums: vec![(0.0, 0); cells] }
    }

    /// Adds `value` to cell `k`.
    pub fn add(&mut self, k: usize, value: f64) {
        if let Some(s) = self.sums.get_mut(k) {
            s.0 += value;
            s.1 += 1;
        }
    }

    /// The means (`None` for a cell without values).
    pub fn means(&self) -> Vec<Option<f64>> {
        self.sums.iter().map(|&(s, n)| (n > 0).then(|| s / n as f64)).collect()
    }
}

/// The grid axes of `axes` with more than one value, by index into `axes`.
pub fn map_axes(axes: &[Vary]) -> Vec<usize> {
    (0..axes.len()).filter(|&k| !axes[k].is_random() && axes[k].len() > 1).collect()
}

/// The index of each grid axis's value in run `r` (random axes get 0).
pub fn grid_indices(axes: &[Vary], samples: usize, r: usize) -> Vec<usize> {
    let mut cell = r / samples.max(1);
    let mut idx = vec![0; axes.len()];
    for k in (0..axes.len()).rev() {
        if !axes[k].is_random() {
            idx[k] = cell % axes[k].len();
            cell /= axes[k].len();
        }
    }
    idx
}

/// Bins for `n` values: √n, within 5..=60.
pub fn histogram(metric: &str, values: &[f64], missing: usize) -> Histogram {
    let (lo, hi) = values.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
    if values.is_empty() {
        return Histogram { metric: metric.into(), edges: vec![0.0, 1.0], counts: vec![0], missing };
    }
    let bins = ((values.len() as f64).sqrt().ceil() as usize).clamp(5, 60);
    let (lo, hi) = if hi > lo { (lo, hi) } else { (lo - 0.5, hi + 0.5) };
    let width = (hi - lo) / bins as f64;
    let mut counts = vec![0; bins];
    for &x in values {
        let b = (((x - lo) / width) as usize).min(bins - 1);
        counts[b] += 1;
    }
    let edges = (0..=bins).map(|k| lo + width * k as f64).collect();
    Histogram { metric: metric.into(), edges, counts, missing }
}

/// The figure of `metric` for the sweep in `dir` (its `sweep.json` and `runs.csv`).
pub fn figure_of_dir(dir: &Path, metric: &str) -> Result<SweepFigure, SweepError> {
    let manifest = Manifest::read(dir)?.ok_or_else(|| SweepError::dir(dir, "holds no sweep (no sweep.json)"))?;
    let schema = manifest_schema(&manifest);
    let m = Metric::parse(metric, &schema, manifest.success.as_deref())?;
    let axes = manifest.vary.iter().map(|a| Vary::parse(a)).collect::<Result<Vec<_>, _>>()?;
    let grid = map_axes(&axes);
    if grid.len() >= 2 {
        let (x, y) = (Axis::of(&axes[grid[0]]), Axis::of(&axes[grid[1]]));
        let mut cells = CellMeans::new(x.len() * y.len());
        for_each_row(&dir.join(CSV_FILE), &schema, &mut |row| {
            let r: usize = row[0].field().parse().unwrap_or(0);
            let idx = grid_indices(&axes, manifest.runs, r);
            if let Some(v) = m.value(row) {
                cells.add(idx[grid[1]] * x.len() + idx[grid[0]], v);
            }
            Ok(())
        })?;
        return Ok(SweepFigure::Heatmap(Heatmap { metric: metric.into(), x, y, values: cells.means() }));
    }
    let mut values = Vec::new();
    let mut missing = 0;
    for_each_row(&dir.join(CSV_FILE), &schema, &mut |row| {
        match m.value(row) {
            Some(v) => values.push(v),
            None => missing += 1,
        }
        Ok(())
    })?;
    Ok(SweepFigure::Histogram(histogram(metric, &values, missing)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_indices_follow_the_plan() {
        let axes: Vec<Vary> =
            ["a=0:1:2", "x=normal(0,1)", "b=[1,2,3]"].iter().map(|s| Vary::parse(s).unwrap()).collect();
        let plan = super::super::plan::Plan::new(axes.clone(), Some(4), 0).unwrap();
        for r in 0..plan.total {
            let idx = grid_indices(&axes, 4, r);
            let p = plan.point(r);
            assert_eq!(axes[0].value(idx[0]).unwrap(), p[0]);
            assert_eq!(axes[2].value(idx[2]).unwrap(), p[2]);
        }
        assert_eq!(map_axes(&axes), [0, 2]);
    }

    #[test]
    fn histograms_count_every_value_once() {
        let xs: Vec<f64> = (0..100).map(|i| i as f64).collect();
        let h = histogram("m", &xs, 3);
        assert_eq!(h.counts.len(), 10);
        assert_eq!(h.counts.iter().sum::<usize>(), 100);
        assert_eq!((h.edges[0], *h.edges.last().unwrap()), (0.0, 99.0));
        let one = histogram("m", &[2.0, 2.0], 0);
        assert_eq!(one.counts.iter().sum::<usize>(), 2);
    }
}
