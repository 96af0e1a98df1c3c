//! `sweep.json`: what a sweep directory holds, so that `--resume` can check it continues the
//! same sweep and `sweep-merge` that its shards belong together.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::engine::Prepared;
use super::plan::Shard;
use super::row::Column;
use super::SweepError;

/// File names in a sweep directory.
pub const MANIFEST_FILE: &str = "sweep.json";
/// The rows as CSV.
pub const CSV_FILE: &str = "runs.csv";
/// The rows as Parquet.
pub const PARQUET_FILE: &str = "runs.parquet";
/// The summary.
pub const SUMMARY_FILE: &str = "summary.json";

/// What a sweep directory holds.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// The nhsim version that wrote it.
    pub nhsim: String,
    /// The scene as given (a path, or `scenes/<name>.toml` for a shipped one).
    pub scene: String,
    /// FNV-1a (64-bit) of the scene's text, in hex: a changed scene file is another sweep.
    pub scene_hash: String,
    /// The scenario family.
    pub scenario: String,
    /// The fixed `--set` overrides (with `sim.duration=` for `--duration`).
    pub set: Vec<String>,
    /// The `--vary` arguments.
    pub vary: Vec<String>,
    /// `--runs` (Monte-Carlo samples per grid cell).
    pub runs: usize,
    /// `--seed`.
    pub seed: u64,
    /// `--success`.
    pub success: Option<String>,
    /// Runs of the whole sweep.
    pub total: usize,
    /// The shard this directory holds (`None`: the whole sweep, or a merge of all shards).
    pub shard: Option<Shard>,
    /// The row columns.
    pub columns: Vec<Column>,
}

/// FNV-1a, 64 bits, in hex.
pub fn fnv1a_hex(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

impl Manifest {
    /// The manifest of `p` with `success`.
    pub fn of(p: &Prepared, success: Option<&str>) -> Manifest {
        Manifest {
            nhsim: env!("CARGO_PKG_VERSION").to_string(),
            scene: p.scene.label.clone(),
            scene_hash: fnv1a_hex(p.scene.text.as_bytes()),
            scenario: p.scenario.clone(),
            set: p.spec.set.clone(),
            vary: p.spec.plan.axes.iter().map(|a| a.arg.clone()).collect(),
            runs: p.spec.plan.samples,
            seed: p.spec.plan.seed,
            success: success.map(str::to_string),
            total: p.spec.plan.total,
            shard: p.spec.shard,
            columns: p.schema.columns.clone(),
        }
    }

    /// Reads `dir/sweep.json`; `Ok(None)` when there is none.
    pub fn read(dir: &Path) -> Result<Option<Manifest>, SweepError> {
        let path = dir.join(MANIFEST_FILE);
        let text = match std::fs::read_to_string(&path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(SweepError::dir(&path, format!("cannot read: {e}"))),
        };
        serde_json::from_str(&text)
            .map(Some)
            .map_err(|e| SweepError::dir(&path, format!("not a sweep manifest written by nhsim: {e}")))
    }

    /// The bytes of `sweep.json`.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut v = serde_json::to_vec_pretty(self).unwrap_or_default();
        v.push(b'\n');
        v
    }

    /// The first field in which `other` describes another sweep (ignoring the shard), if any.
    pub fn difference(&self, other: &Manifest) -> Option<String> {
        let pairs: [(&str, String, String); 11] = [
            ("nhsim", self.nhsim.clone(), other.nhsim.clone()),
            ("scene", self.scene.clone(), other.scene.clone()),
            ("scene_hash (the scene file changed)", self.scene_hash.clone(), other.scene_hash.clone()),
            ("scenario", self.scenario.clone(), other.scenario.clone()),
            ("set", format!("{:?}", self.set), format!("{:?}", other.set)),
            ("vary", format!("{:?}", self.vary), format!("{:?}", other.vary)),
            ("runs", self.runs.to_string(), other.runs.to_string()),
            ("seed", self.seed.to_string(), other.seed.to_string()),
            ("success", format!("{:?}", self.success), format!("{:?}", other.success)),
            ("total", self.total.to_string(), other.total.to_string()),
            ("columns", format!("{:?}", self.columns), format!("{:?}", other.columns)),
        ];
        pairs.into_iter().find(|(_, a, b)| a != b).map(|(name, a, b)| format!("{name}: {a} here, {b} there"))
    }

    /// The runs this directory holds when complete.
    pub fn range(&self) -> std::ops::Range<usize> {
        self.shard.map_or(0..self.total, |s| s.range(self.total))
    }
}
