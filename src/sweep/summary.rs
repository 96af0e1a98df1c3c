//! The summary of a sweep's rows (`summary.json`): how many runs, how many failed and why, the
//! success rate against `--success`, and the distribution of every numeric and boolean column.
//!
//! It is computed from the rows file (`runs.csv`) after it is written, so a merged sweep's
//! summary is the whole sweep's by construction, and in bounded memory: the numeric columns are
//! read in passes of at most [`VALUE_BUDGET`] values (a 10⁶-run sweep keeps about 8 columns
//! per pass). Quantiles interpolate linearly between order statistics (NumPy's default, type 7
//! of Hyndman and Fan); the mean and standard deviation (n − 1) sum in run order.

use std::path::Path;

use serde::Serialize;

use super::row::{Cell, ColumnType, Schema, ERROR_COLUMN};
use super::success::Success;
use super::SweepError;

/// Most values held at once while summarising.
pub const VALUE_BUDGET: usize = 8_000_000;
/// Distinct failure reasons listed (the rest are counted).
pub const MAX_REASONS: usize = 20;
/// Runs listed per failure reason.
pub const RUNS_PER_REASON: usize = 10;
/// The quantiles reported.
pub const QUANTILES: [(&str, f64); 5] = [("p05", 0.05), ("p25", 0.25), ("p50", 0.5), ("p75", 0.75), ("p95", 0.95)];

/// What the summary says about the sweep itself (not computed from rows).
#[derive(Debug, Clone, Serialize)]
pub struct Header {
    /// The scene (a path, or a shipped scene's name).
    pub scene: String,
    /// The scenario family.
    pub scenario: String,
    /// Runs of the whole sweep.
    pub total: usize,
    /// The shard (`K/N`) when this is one.
    pub shard: Option<String>,
    /// The runs this output should hold when complete.
    pub expected: usize,
}

/// One failure reason.
#[derive(Debug, Clone, Serialize)]
pub struct Failure {
    /// The error, as the row has it.
    pub reason: String,
    /// Runs that failed with it.
    pub count: usize,
    /// The first of them.
    pub runs: Vec<u64>,
}

/// The success rate.
#[derive(Debug, Clone, Serialize)]
pub struct SuccessRate {
    /// The expression.
    pub expr: String,
    /// Runs for which it held.
    pub count: usize,
    /// count / runs (0 for no runs).
    pub rate: f64,
}

/// One column's distribution.
#[derive(Debug, Clone, Serialize)]
pub struct ColumnStats {
    /// The column.
    pub column: String,
    /// Runs with a value.
    pub count: usize,
    /// Mean (numbers) or fraction true (booleans).
    pub mean: Option<f64>,
    /// Sample standard deviation (numbers, count ≥ 2).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub std: Option<f64>,
    /// Smallest value.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min: Option<f64>,
    /// Quantiles, in [`QUANTILES`] order.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub quantiles: Option<std::collections::BTreeMap<&'static str, f64>>,
    /// Largest value.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max: Option<f64>,
}

/// `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// About the sweep.
    #[serde(flatten)]
    pub header: Header,
    /// Rows in this output.
    pub runs: usize,
    /// All expected rows are there (false after an interruption: `--resume` continues).
    pub complete: bool,
    /// Runs without an error.
    pub succeeded: usize,
    /// Runs with an error.
    pub failed: usize,
    /// The failures by reason (the first [`MAX_REASONS`] reasons, in order of first run).
    pub failures: Vec<Failure>,
    /// Failed runs whose reason is not listed.
    pub other_failures: usize,
    /// The success rate, with `--success`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub success: Option<SuccessRate>,
    /// Every numeric and boolean column but `run`.
    pub columns: Vec<ColumnStats>,
}

/// Linear-interpolation quantile `p` of sorted `xs` (non-empty).
pub fn quantile(xs: &[f64], p: f64) -> f64 {
    let h = (xs.len() - 1) as f64 * p;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(xs.len() - 1);
    xs[lo] + (h - lo as f64) * (xs[hi] - xs[lo])
}

fn number_stats(column: &str, mut xs: Vec<f64>) -> ColumnStats {
    let n = xs.len();
    if n == 0 {
        return ColumnStats {
            column: column.into(),
            count: 0,
            mean: None,
            std: None,
            min: None,
            quantiles: None,
            max: None,
        };
    }
    let mean = xs.iter().sum::<f64>() / n as f64;
    let std = (n >= 2).then(|| (xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1) as f64).sqrt());
    xs.sort_by(f64::total_cmp);
    let quantiles = QUANTILES.iter().map(|&(name, p)| (name, quantile(&xs, p))).collect();
    ColumnStats {
        column: column.into(),
        count: n,
        mean: Some(mean),
        std,
        min: xs.first().copied(),
        quantiles: Some(quantiles),
        max: xs.last().copied(),
    }
}

/// Reads `csv`'s rows in order, checking the header against `schema`, and passes each to `f`
/// (stopping at its first error).
pub fn for_each_row(
    csv: &Path,
    schema: &Schema,
    f: &mut dyn FnMut(&[Cell]) -> Result<(), SweepError>,
) -> Result<(), SweepError> {
    let bad = |m: String| SweepError::dir(csv, m);
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .from_path(csv)
        .map_err(|e| bad(format!("cannot read the rows: {e}")))?;
    let header = reader.headers().map_err(|e| bad(format!("cannot read the header: {e}")))?;
    if header.iter().ne(schema.header().iter().copied()) {
        return Err(bad("its header is not this sweep's columns".into()));
    }
    let types: Vec<ColumnType> = schema.columns.iter().map(|c| c.ty).collect();
    let mut record = csv::StringRecord::new();
    let mut row: Vec<Cell> = Vec::with_capacity(types.len());
    while reader.read_record(&mut record).map_err(|e| bad(format!("cannot read a row: {e}")))? {
        row.clear();
        if record.len() != types.len() {
            return Err(bad(format!("a row has {} fields, the header {}", record.len(), types.len())));
        }
        row.extend(record.iter().zip(&types).map(|(f, &t)| Cell::from_field(f, t)));
        f(&row)?;
    }
    Ok(())
}

/// The summary of the rows in `csv`.
pub fn summarize(
    csv: &Path,
    schema: &Schema,
    header: Header,
    success: Option<&Success>,
) -> Result<Summary, SweepError> {
    let error_col = schema.index_of(ERROR_COLUMN).unwrap_or(0);
    let bools: Vec<usize> = (0..schema.columns.len()).filter(|&i| schema.columns[i].ty == ColumnType::Bool).collect();
    let numbers: Vec<usize> =
        (1..schema.columns.len()).filter(|&i| schema.columns[i].ty == ColumnType::Number).collect();
    let mut runs = 0usize;
    let mut failures: Vec<Failure> = Vec::new();
    let mut other_failures = 0usize;
    let mut failed = 0usize;
    let mut successes = 0usize;
    let mut bool_counts = vec![(0usize, 0usize); bools.len()];
    for_each_row(csv, schema, &mut |row| {
        runs += 1;
        if let Cell::Text(reason) = &row[error_col] {
            failed += 1;
            let run = row[0].field().parse().unwrap_or(0);
            let listed = failures.len();
            match failures.iter_mut().find(|f| &f.reason == reason) {
                Some(f) => {
                    f.count += 1;
                    if f.runs.len() < RUNS_PER_REASON {
                        f.runs.push(run);
                    }
                }
                None if listed < MAX_REASONS => {
                    failures.push(Failure { reason: reason.clone(), count: 1, runs: vec![run] })
                }
                None => other_failures += 1,
            }
        }
        if success.is_some_and(|s| s.holds(row)) {
            successes += 1;
        }
        for (k, &c) in bools.iter().enumerate() {
            if let Cell::Bool(v) = row[c] {
                bool_counts[k].0 += 1;
                bool_counts[k].1 += v as usize;
            }
        }
        Ok(())
    })?;
    let mut stats: Vec<(usize, ColumnStats)> = Vec::new();
    for (k, &c) in bools.iter().enumerate() {
        let (n, t) = bool_counts[k];
        let s = ColumnStats {
            column: schema.columns[c].name.clone(),
            count: n,
            mean: (n > 0).then(|| t as f64 / n as f64),
            std: None,
            min: None,
            quantiles: None,
            max: None,
        };
        stats.push((c, s));
    }
    let per_pass = (VALUE_BUDGET / runs.max(1)).max(1);
    for group in numbers.chunks(per_pass) {
        let mut values: Vec<Vec<f64>> = vec![Vec::with_capacity(runs); group.len()];
        for_each_row(csv, schema, &mut |row| {
            for (k, &c) in group.iter().enumerate() {
                if let Some(x) = row[c].number() {
                    values[k].push(x);
                }
            }
            Ok(())
        })?;
        for (&c, xs) in group.iter().zip(values) {
            stats.push((c, number_stats(&schema.columns[c].name, xs)));
        }
    }
    stats.sort_by_key(|(c, _)| *c);
    let success = success.map(|s| SuccessRate {
        expr: s.text.clone(),
        count: successes,
        rate: if runs == 0 { 0.0 } else { successes as f64 / runs as f64 },
    });
    Ok(Summary {
        complete: runs == header.expected,
        header,
        runs,
        succeeded: runs - failed,
        failed,
        failures,
        other_failures,
        success,
        columns: stats.into_iter().map(|(_, s)| s).collect(),
    })
}

/// The summary as `summary.json`'s bytes (pretty JSON and a newline).
pub fn to_bytes(summary: &Summary) -> Vec<u8> {
    let mut v = serde_json::to_vec_pretty(summary).unwrap_or_default();
    v.push(b'\n');
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_interpolate_as_numpy() {
        let xs = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(quantile(&xs, 0.5), 2.5);
        assert_eq!(quantile(&xs, 0.25), 1.75);
        assert_eq!(quantile(&xs, 0.0), 1.0);
        assert_eq!(quantile(&xs, 1.0), 4.0);
        assert_eq!(quantile(&[7.0], 0.95), 7.0);
        let s = number_stats("x", vec![4.0, 1.0, 3.0, 2.0]);
        assert_eq!((s.mean, s.min, s.max), (Some(2.5), Some(1.0), Some(4.0)));
        assert!((s.std.unwrap() - 1.2909944487358056).abs() < 1e-15);
    }
}
