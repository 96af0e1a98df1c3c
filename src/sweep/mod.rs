//! Parameter sweeps: a scene run over a grid of values and Monte-Carlo samples, from the
//! command line (`nhsim sweep`, `nhsim sweep-merge`), from Python and on a Slurm cluster.
//!
//! A layer beside `output`, above `scene` (the core never imports it):
//!
//! - [`vary`]: the `--vary` grammar; [`plan`]: the runs (grid × samples) and shards;
//!   [`sample`]: the seeded samples, the same bits on every machine.
//! - [`engine`]: a run is the scene loaded with the varied values as `--set` overrides; its row
//!   ([`row`]) is the varied values and the `run --json` results flattened; [`pool`] makes the
//!   runs on all cores and hands the rows over in run order.
//! - [`sink`] (CSV, memory), [`parquet`] (feature `parquet`): rows streamed to disk;
//!   [`directory`]: a sweep directory, `--resume`, a clean stop on Ctrl-C; [`summary`] and
//!   [`success`]: `summary.json`; [`manifest`]: `sweep.json`; [`merge`]: `sweep-merge`;
//!   [`slurm`]: `--emit-slurm`; [`map`]: what a figure shows (drawn by `ui::sweep_plot`,
//!   written by `output::sweep_figure`); [`live`]: the app's map; [`cli`]: the commands.
//!
//! See `docs/sweep.md` for the user's view.

pub mod cli;
pub mod directory;
pub mod engine;
mod error;
pub mod live;
pub mod manifest;
pub mod map;
pub mod merge;
#[cfg(feature = "parquet")]
pub mod parquet;
pub mod plan;
pub mod pool;
pub mod row;
pub mod sample;
pub mod sink;
pub mod slurm;
pub mod success;
pub mod summary;
pub mod vary;

pub use engine::{prepare, Prepared, SweepSpec};
pub use error::SweepError;
pub use manifest::{Manifest, CSV_FILE, MANIFEST_FILE, PARQUET_FILE, SUMMARY_FILE};
pub use plan::{Plan, Shard, MAX_RUNS};
pub use success::Success;
pub use vary::Vary;
