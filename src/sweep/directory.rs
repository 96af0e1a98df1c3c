//! A sweep written into a directory: `runs.csv`, `runs.parquet` (feature `parquet`),
//! `sweep.json` and `summary.json`, with `--resume` and a clean stop on a signal.
//!
//! The rows stream into temporaries beside their files (the atomic writer), which are renamed
//! into place when the sweep ends, also when a signal stops it: the runs in progress finish,
//! the rows made so far (always the first runs, in order) are committed and the summary says
//! `"complete": false`. `--resume` checks `sweep.json` describes the same sweep, copies the
//! rows already made into the new files and makes the rest, so a resumed sweep's files are
//! byte for byte the uninterrupted sweep's. The CSV is the record: the Parquet and the summary
//! are rebuilt from it. A process killed outright (SIGKILL) leaves the directory as it was
//! before it started; its temporaries are removed by the next writer there.

use std::path::{Path, PathBuf};
use std::time::Instant;

use super::engine::Prepared;
use super::manifest::{Manifest, CSV_FILE, MANIFEST_FILE, SUMMARY_FILE};
use super::row::Schema;
use super::sink::{CsvSink, RowSink};
use super::success::Success;
use super::summary::{self, Header, Summary};
use super::SweepError;
use crate::output::atomic::write_file;
use crate::output::interrupt::StopRequest;
use crate::output::OutputError;

/// How to run a sweep into a directory.
#[derive(Debug, Clone)]
pub struct DirOptions {
    /// The directory (created when missing).
    pub out: PathBuf,
    /// Continue the sweep the directory holds.
    pub resume: bool,
    /// Worker threads.
    pub threads: usize,
    /// `--success`.
    pub success: Option<String>,
    /// Draw a progress bar on stderr.
    pub progress: bool,
}

/// How it went.
#[derive(Debug, Clone)]
pub struct DirOutcome {
    /// The summary written.
    pub summary: Summary,
    /// Runs made by this process (not copied from an earlier one).
    pub made: usize,
    /// Seconds spent making them.
    pub seconds: f64,
    /// The signal that stopped the sweep early, if one did.
    pub stopped: Option<i32>,
}

/// The sinks of a sweep directory's row files.
pub fn open_sinks(dir: &Path, schema: &Schema) -> Result<Vec<Box<dyn RowSink>>, SweepError> {
    let csv: Box<dyn RowSink> = Box::new(CsvSink::create(&dir.join(CSV_FILE), schema)?);
    #[cfg(feature = "parquet")]
    let parquet: Option<Box<dyn RowSink>> =
        Some(Box::new(super::parquet::ParquetSink::create(&dir.join(super::manifest::PARQUET_FILE), schema)?));
    #[cfg(not(feature = "parquet"))]
    let parquet: Option<Box<dyn RowSink>> = None;
    Ok(std::iter::once(csv).chain(parquet).collect())
}

/// Finishes the sinks, then writes `sweep.json` and the summary computed from the rows.
pub fn commit(dir: &Path, sinks: Vec<Box<dyn RowSink>>, manifest: &Manifest) -> Result<Summary, SweepError> {
    for s in sinks {
        s.finish()?;
    }
    write_file(&dir.join(MANIFEST_FILE), &manifest.to_bytes())?;
    let schema = manifest_schema(manifest);
    let success = manifest.success.as_deref().map(|s| Success::parse(s, &schema)).transpose()?;
    let header = Header {
        scene: manifest.scene.clone(),
        scenario: manifest.scenario.clone(),
        total: manifest.total,
        shard: manifest.shard.map(|s| s.to_string()),
        expected: manifest.range().len(),
    };
    let summary = summary::summarize(&dir.join(CSV_FILE), &schema, header, success.as_ref())?;
    write_file(&dir.join(SUMMARY_FILE), &summary::to_bytes(&summary))?;
    Ok(summary)
}

/// The row schema a manifest records.
pub fn manifest_schema(m: &Manifest) -> Schema {
    let varied = m.vary.len();
    let names: Vec<&str> = m.columns.iter().skip(1).take(varied).map(|c| c.name.as_str()).collect();
    let result_keys = m
        .columns
        .iter()
        .skip(2 + varied)
        .map(|c| match c.name.strip_prefix("result.") {
            Some(k) if names.contains(&k) => k.to_string(),
            _ => c.name.clone(),
        })
        .collect();
    Schema { columns: m.columns.clone(), varied, result_keys }
}

/// Copies the rows of `dir`'s CSV (which must be the runs `range.start..` in order) into
/// `sinks`; the number copied.
pub fn copy_rows(
    dir: &Path,
    schema: &Schema,
    first_run: usize,
    sinks: &mut [Box<dyn RowSink>],
) -> Result<usize, SweepError> {
    let csv = dir.join(CSV_FILE);
    let mut n = 0usize;
    summary::for_each_row(&csv, schema, &mut |row| {
        let expected = (first_run + n).to_string();
        if row[0].field() != expected {
            return Err(SweepError::dir(
                &csv,
                format!("row {} is run {}, expected run {expected}", n + 1, row[0].field()),
            ));
        }
        for s in sinks.iter_mut() {
            s.write_row(row)?;
        }
        n += 1;
        Ok(())
    })?;
    Ok(n)
}

/// Runs `p` into `opts.out`.
pub fn run_into_dir(p: &Prepared, opts: &DirOptions, stop: &StopRequest) -> Result<DirOutcome, SweepError> {
    let dir = &opts.out;
    std::fs::create_dir_all(dir).map_err(|source| OutputError::CreateDir { path: dir.clone(), source })?;
    let manifest = Manifest::of(p, opts.success.as_deref());
    if let Some(s) = &opts.success {
        Success::parse(s, &p.schema)?;
    }
    let previous = Manifest::read(dir)?;
    let resuming = match (&previous, opts.resume) {
        (Some(_), false) => {
            return Err(SweepError::dir(
                dir,
                "holds a sweep already (sweep.json): --resume continues it; remove it or choose another --out",
            ))
        }
        (Some(old), true) => {
            if let Some(d) = manifest.difference(old).or_else(|| {
                (old.shard != manifest.shard)
                    .then(|| format!("shard: {:?} here, {:?} there", manifest.shard, old.shard))
            }) {
                return Err(SweepError::dir(dir, format!("holds another sweep than this one, cannot --resume ({d})")));
            }
            true
        }
        (None, _) => false,
    };
    let mut sinks = open_sinks(dir, &p.schema)?;
    let copied = if resuming { copy_rows(dir, &p.schema, p.range.start, &mut sinks)? } else { 0 };
    if copied > p.range.len() {
        return Err(SweepError::dir(dir, format!("holds {copied} rows, more than the {} runs", p.range.len())));
    }
    let from = p.range.start + copied;
    let bar = opts.progress.then(|| {
        let bar = indicatif::ProgressBar::new(p.range.len() as u64);
        bar.set_style(
            indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} runs  {per_sec}  ETA {eta}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        bar.set_position(copied as u64);
        bar
    });
    let start = Instant::now();
    let end = p.execute(from, opts.threads, &mut sinks, &|| stop.requested(), &mut |_| {
        if let Some(b) = &bar {
            b.inc(1);
        }
    })?;
    let seconds = start.elapsed().as_secs_f64();
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let summary = commit(dir, sinks, &manifest)?;
    Ok(DirOutcome { summary, made: end - from, seconds, stopped: stop.signal().filter(|_| end < p.range.end) })
}
