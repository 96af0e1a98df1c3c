//! Figures of a sweep (to be written).

use std::path::{Path, PathBuf};

use super::row::{ColumnType, Schema};
use super::SweepError;

/// Checks that `metric` is a numeric or boolean column of `schema`.
pub fn check_metric(schema: &Schema, metric: &str) -> Result<(), SweepError> {
    match schema.index_of(metric).map(|i| schema.columns[i].ty) {
        Some(ColumnType::Number | ColumnType::Bool) => Ok(()),
        _ => Err(SweepError::arg("--plot", metric, "not a numeric or boolean column of the rows")),
    }
}

/// Plots `metric` of the sweep in `dir`.
pub fn plot_sweep(dir: &Path, metric: &str) -> Result<PathBuf, SweepError> {
    let _ = dir;
    Err(SweepError::arg("--plot", metric, "figures are not written yet"))
}
