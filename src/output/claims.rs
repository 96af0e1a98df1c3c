//! Refusing an output that would overwrite an input or another output of the same command:
//! `run scene.toml --csv scene.toml`, `--csv o.csv --json o.csv` (also through a symlink, a hard
//! link or `./o.csv`). [`Claims`] compares what the files are (device and inode when they exist,
//! the canonical path when not), not how they are spelled. Special files (devices, FIFOs) and
//! stdout (`-`) take several outputs in turn and are never refused.

use std::path::{Path, PathBuf};

use crate::output::atomic::follow_links;
use crate::output::temporaries::parent_dir;
use crate::output::OutputError;

/// What a path is, as far as overwriting goes.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Identity {
    /// An existing file: its device and inode.
    #[cfg(unix)]
    Inode(u64, u64),
    /// A file to be created (or, off Unix, any file): its canonical path.
    Path(PathBuf),
}

/// `None` for stdout and special files, which several outputs may share.
fn identity(path: &Path) -> Option<Identity> {
    if path == Path::new("-") {
        return None;
    }
    match std::fs::metadata(path) {
        Ok(m) if !m.is_file() && !m.is_dir() => None,
        #[cfg(unix)]
        Ok(m) => {
            use std::os::unix::fs::MetadataExt;
            Some(Identity::Inode(m.dev(), m.ino()))
        }
        _ => {
            let target = follow_links(path).unwrap_or_else(|_| path.to_path_buf());
            let canonical = match (std::fs::canonicalize(parent_dir(&target)), target.file_name()) {
                (Ok(dir), Some(name)) => dir.join(name),
                _ => std::path::absolute(&target).unwrap_or(target),
            };
            Some(Identity::Path(canonical))
        }
    }
}

/// The files one command reads and writes, each with how the user named it.
#[derive(Debug, Default)]
pub struct Claims {
    taken: Vec<(Identity, String)>,
}

impl Claims {
    /// No files yet.
    pub fn new() -> Claims {
        Claims::default()
    }

    /// Notes an input (`label`: how messages name it, e.g. "the scene file").
    pub fn input(&mut self, label: &str, path: &Path) {
        if let Some(id) = identity(path) {
            self.taken.push((id, format!("{label} {}", path.display())));
        }
    }

    /// Notes an output (`label`: e.g. "--csv"); bad input when it is a file already noted.
    pub fn output(&mut self, label: &str, path: &Path) -> Result<(), OutputError> {
        let Some(id) = identity(path) else {
            return Ok(());
        };
        let this = format!("{label} {}", path.display());
        if let Some((_, other)) = self.taken.iter().find(|(taken, _)| *taken == id) {
            return Err(OutputError::SameFile { output: this, other: other.clone() });
        }
        self.taken.push((id, this));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_same_file_under_two_spellings_is_refused() {
        let d = std::env::temp_dir().join(format!("nhsim-claims-unit-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        let scene = d.join("scene.toml");
        std::fs::write(&scene, "x").unwrap();
        let mut c = Claims::new();
        c.input("the scene file", &scene);
        let e = c.output("--csv", &d.join(".").join("scene.toml")).unwrap_err();
        assert!(e.is_bad_input() && e.to_string().contains("the scene file"), "{e}");
        c.output("--csv", &d.join("new.csv")).unwrap();
        assert!(c.output("--json", &d.join("..").join(d.file_name().unwrap()).join("new.csv")).is_err());
        c.output("--json", Path::new("-")).unwrap();
        c.output("--json", Path::new("-")).unwrap();
        std::fs::remove_dir_all(&d).unwrap();
    }
}
