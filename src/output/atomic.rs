//! Writing output files whole or not at all: a temporary file beside the destination, renamed
//! into place.

use std::fs;
use std::path::{Path, PathBuf};

use crate::output::OutputError;

/// The temporary name a file is written under before it is renamed to `path`.
pub fn tmp_path(path: &Path) -> PathBuf {
    let mut name = path.file_name().map(|n| n.to_os_string()).unwrap_or_default();
    name.push(".tmp");
    path.with_file_name(name)
}

/// Writes `bytes` to a temporary file beside `path`, then renames it to `path`.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    let tmp = tmp_path(path);
    let res = fs::write(&tmp, bytes).and_then(|()| fs::rename(&tmp, path));
    res.map_err(|source| {
        let _ = fs::remove_file(&tmp);
        OutputError::Write { path: path.to_path_buf(), source }
    })
}
