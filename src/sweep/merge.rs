//! `nhsim sweep-merge DIR... --out OUT`: the shards of one sweep into the whole sweep's files.
//!
//! Every directory must hold a complete shard (`sweep.json` with `shard`, all its rows) of the
//! same sweep (the manifests agree but for the shard), and together the shards `0..N` exactly
//! once. The rows are copied in shard order (shards are contiguous blocks of runs, so that is
//! run order) through the same sinks a whole sweep writes with, and the summary is computed
//! from the merged rows: the merged files are the whole sweep's, byte for byte.

use std::path::{Path, PathBuf};

use super::directory::{commit, copy_rows, manifest_schema, open_sinks};
use super::manifest::Manifest;
use super::summary::Summary;
use super::SweepError;
use crate::output::OutputError;

/// Merges the shard directories `dirs` into `out`; the merged summary.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Summary, SweepError> {
    if dirs.is_empty() {
        return Err(SweepError::arg("sweep-merge", "", "expected one shard directory or more"));
    }
    let mut shards: Vec<(Manifest, &PathBuf)> = Vec::new();
    for d in dirs {
        let m = Manifest::read(d)?.ok_or_else(|| SweepError::dir(d, "holds no sweep (no sweep.json)"))?;
        if m.shard.is_none() {
            return Err(SweepError::dir(d, "holds a whole sweep, not a shard (--shard K/N)"));
        }
        if let Some((first, fd)) = shards.first() {
            if let Some(diff) = first.difference(&m) {
                return Err(SweepError::dir(d, format!("is a shard of another sweep than {} ({diff})", fd.display())));
            }
        }
        shards.push((m, d));
    }
    shards.sort_by_key(|(m, _)| m.shard.map(|s| s.k));
    let n = shards[0].0.shard.map_or(1, |s| s.n);
    for (i, (m, d)) in shards.iter().enumerate() {
        let s = m.shard.unwrap_or(super::plan::Shard { k: 0, n: 1 });
        if s.n != n {
            return Err(SweepError::dir(d, format!("is shard {s}, the others are of {n}")));
        }
        if s.k < i {
            return Err(SweepError::dir(d, format!("is shard {s}, given twice")));
        }
        if s.k > i {
            return Err(SweepError::arg("sweep-merge", "", format!("shard {i}/{n} is missing")));
        }
    }
    if shards.len() != n {
        return Err(SweepError::arg("sweep-merge", "", format!("shard {}/{n} is missing", shards.len())));
    }
    let mut whole = shards[0].0.clone();
    whole.shard = None;
    let schema = manifest_schema(&whole);
    std::fs::create_dir_all(out).map_err(|source| OutputError::CreateDir { path: out.to_path_buf(), source })?;
    if shards.iter().any(|(_, d)| same_dir(d, out)) {
        return Err(SweepError::dir(out, "is one of the shard directories: choose another --out"));
    }
    if Manifest::read(out)?.is_some() {
        return Err(SweepError::dir(out, "holds a sweep already (sweep.json): remove it or choose another --out"));
    }
    let mut sinks = open_sinks(out, &schema)?;
    for (m, d) in &shards {
        let range = m.range();
        let copied = copy_rows(d, &schema, range.start, &mut sinks)?;
        if copied != range.len() {
            return Err(SweepError::dir(
                d,
                format!("holds {copied} of its {} runs: finish it first (nhsim sweep ... --resume)", range.len()),
            ));
        }
    }
    commit(out, sinks, &whole)
}

fn same_dir(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => a == b,
    }
}
