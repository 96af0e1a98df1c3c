//! [`SweepError`]: the one error enum of the sweep boundary. [`SweepError::is_bad_input`] tells
//! what the user gave wrong (exit 2) from failures to write (exit 1).

use std::path::PathBuf;

use thiserror::Error;

use crate::output::OutputError;
use crate::scene::SceneError;

/// What can go wrong preparing, running, resuming or merging a sweep.
#[derive(Debug, Error)]
pub enum SweepError {
    /// A flag's argument is malformed or cannot be used (`--vary`, `--shard`, `--success`, ...).
    #[error("{flag} {arg}: {message}")]
    Arg {
        /// The flag (`--vary`).
        flag: &'static str,
        /// The argument as given.
        arg: String,
        /// What is wrong and what was expected.
        message: String,
    },
    /// The scene itself (without the varied values) does not load.
    #[error("{0}")]
    Scene(#[from] SceneError),
    /// Writing an output failed, or an output cannot be used.
    #[error("{0}")]
    Output(#[from] OutputError),
    /// A sweep directory given to `--resume` or `sweep-merge` cannot be used: missing, from
    /// another sweep, incomplete, or not written by nhsim.
    #[error("{}: {message}", path.display())]
    Directory {
        /// The directory or file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The scene's own run (without the varied values) panicked: a bug in nhsim.
    #[error("{scene}: {message}")]
    Panic {
        /// The scene.
        scene: String,
        /// What the panic said.
        message: String,
    },
    /// Encoding Parquet failed.
    #[error("cannot write {}: {message}", path.display())]
    Parquet {
        /// The file.
        path: PathBuf,
        /// The encoder's message.
        message: String,
    },
}

impl SweepError {
    /// True when the user gave something wrong (exit 2); false for failures to write (exit 1).
    pub fn is_bad_input(&self) -> bool {
        match self {
            SweepError::Arg { .. } | SweepError::Scene(_) | SweepError::Directory { .. } => true,
            SweepError::Output(e) => e.is_bad_input(),
            SweepError::Parquet { .. } | SweepError::Panic { .. } => false,
        }
    }

    /// A `flag ARG: message` error.
    pub fn arg(flag: &'static str, arg: &str, message: impl Into<String>) -> SweepError {
        SweepError::Arg { flag, arg: arg.to_string(), message: message.into() }
    }

    /// A `DIR: message` error.
    pub fn dir(path: &std::path::Path, message: impl Into<String>) -> SweepError {
        SweepError::Directory { path: path.to_path_buf(), message: message.into() }
    }
}
