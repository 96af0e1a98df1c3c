//! The one file writer of every output (`run`'s CSV and JSON, `record`'s frames and
//! `scene.toml`, the figures' PNGs): a reader sees the old file or the whole new one, never a
//! part, and what the destination is decides how it is written.
//!
//! - A **regular file** (or a path that does not exist yet) is written under a unique temporary
//!   name beside it ([`crate::output::temporaries`]), synced, and renamed over it.
//! - A **symlink** is followed (through every link) and the write happens beside its final
//!   target as above: the link stays a link, its target gets the new content.
//! - Anything else that exists (a character or block device, a FIFO, a socket) is opened and
//!   written directly, never renamed over: `--csv /dev/null` discards, a FIFO feeds its reader.
//!
//! An unfinished file is removed: on an error, when an [`OutputFile`] is dropped uncommitted,
//! and on SIGINT/SIGTERM ([`crate::output::interrupt`]). Every error names the path it was given
//! and the cause (`frames/frame_00042.png: No space left on device`).

use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::output::temporaries;
use crate::output::OutputError;

/// Buffer size of an output file's writer (bytes).
const BUFFER_BYTES: usize = 1 << 20;
/// Most symlinks followed from an output path to its target (as the kernel's `ELOOP` limit).
const MAX_LINKS: usize = 40;

/// How an output path is written.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Destination {
    /// A temporary beside `target`, renamed over it.
    Replace {
        /// The regular file (or the new file's path) after following symlinks.
        target: PathBuf,
    },
    /// An existing non-regular file (device, FIFO, socket), opened and written in place.
    Direct {
        /// The special file (opened through any symlinks).
        target: PathBuf,
    },
}

impl Destination {
    /// Where `path` leads and how it is written; errors for a directory or a symlink loop.
    /// Existing files are looked up through the kernel (so `/dev/stdout`'s `/proc` links work);
    /// a dangling symlink leads to the file it names, which is then created.
    pub fn of(path: &Path) -> io::Result<Destination> {
        match fs::metadata(path) {
            Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(Destination::Replace { target: follow_links(path)? }),
            Err(e) => Err(e),
            Ok(m) if m.is_dir() => Err(io::Error::new(io::ErrorKind::IsADirectory, "is a directory")),
            Ok(m) if m.is_file() => {
                let linked = fs::symlink_metadata(path)?.file_type().is_symlink();
                let target = if linked { fs::canonicalize(path)? } else { path.to_path_buf() };
                Ok(Destination::Replace { target })
            }
            Ok(_) => Ok(Destination::Direct { target: path.to_path_buf() }),
        }
    }

    /// The file written in the end (after following symlinks).
    pub fn target(&self) -> &Path {
        match self {
            Destination::Replace { target } | Destination::Direct { target } => target,
        }
    }
}

/// `path` with every symlink in its last component followed (relative links resolve against
/// the link's directory); `path` itself when it is no symlink or does not exist.
pub fn follow_links(path: &Path) -> io::Result<PathBuf> {
    let mut p = path.to_path_buf();
    for _ in 0..MAX_LINKS {
        match fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let link = fs::read_link(&p)?;
                p = if link.is_absolute() { link } else { temporaries::parent_dir(&p).join(link) };
            }
            _ => return Ok(p),
        }
    }
    Err(io::Error::other(format!("more than {MAX_LINKS} symbolic links to follow")))
}

/// An output being written: [`Write`] into it, then [`OutputFile::commit`]. Dropped without a
/// commit, it leaves the destination as it was (the temporary is removed).
pub struct OutputFile {
    /// The path as the caller gave it (what errors name).
    path: PathBuf,
    /// The file the bytes end up in.
    target: PathBuf,
    writer: Option<BufWriter<File>>,
    /// The temporary being written, for [`Destination::Replace`].
    temp: Option<PathBuf>,
}

impl OutputFile {
    /// Opens `path` for writing as its [`Destination`] says.
    pub fn create(path: &Path) -> Result<OutputFile, OutputError> {
        let fail = |source| OutputError::Write { path: path.to_path_buf(), source };
        let (target, file, temp) = match Destination::of(path).map_err(fail)? {
            Destination::Replace { target } => {
                let (temp, file) = temporaries::create(&target).map_err(fail)?;
                (target, file, Some(temp))
            }
            Destination::Direct { target } => {
                let file = OpenOptions::new().write(true).open(&target).map_err(fail)?;
                (target, file, None)
            }
        };
        Ok(OutputFile {
            path: path.to_path_buf(),
            target,
            writer: Some(BufWriter::with_capacity(BUFFER_BYTES, file)),
            temp,
        })
    }

    /// The path as given to [`OutputFile::create`].
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The error for `source` while writing this file.
    pub fn error(&self, source: io::Error) -> OutputError {
        OutputError::Write { path: self.path.clone(), source }
    }

    /// Flushes, syncs and renames the temporary into place (for a special file: flushes).
    pub fn commit(mut self) -> Result<(), OutputError> {
        let Some(writer) = self.writer.take() else {
            return Ok(());
        };
        let file = writer.into_inner().map_err(|e| self.error(e.into_error()))?;
        if let Some(temp) = &self.temp {
            file.sync_data().map_err(|e| self.error(e))?;
            drop(file);
            temporaries::rename_into_place(temp, &self.target).map_err(|e| self.error(e))?;
            self.temp = None;
        }
        Ok(())
    }
}

impl Write for OutputFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        match &mut self.writer {
            Some(w) => w.write(buf),
            None => Err(io::Error::other("the output file was already committed")),
        }
    }

    fn flush(&mut self) -> io::Result<()> {
        match &mut self.writer {
            Some(w) => w.flush(),
            None => Ok(()),
        }
    }
}

impl Drop for OutputFile {
    fn drop(&mut self) {
        // Close before removing: the bytes buffered are thrown away with the temporary.
        if let Some(temp) = self.temp.take() {
            if let Some(w) = self.writer.take() {
                let (file, _unwritten) = w.into_parts();
                drop(file);
            }
            temporaries::discard(&temp);
        }
    }
}

/// Writes `bytes` to `path`, whole or not at all (see the module docs).
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    let mut file = OutputFile::create(path)?;
    file.write_all(bytes).map_err(|e| file.error(e))?;
    file.commit()
}

#[cfg(all(test, unix))]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("nhsim-atomic-unit-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn a_symlink_is_followed_and_stays_a_link() {
        let d = dir("link");
        std::os::unix::fs::symlink("real.csv", d.join("link.csv")).unwrap();
        write_file(&d.join("link.csv"), b"new").unwrap();
        assert!(fs::symlink_metadata(d.join("link.csv")).unwrap().file_type().is_symlink());
        assert_eq!(fs::read(d.join("real.csv")).unwrap(), b"new");
        assert_eq!(fs::read_dir(&d).unwrap().count(), 2, "no temporary is left");
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn an_uncommitted_file_leaves_the_old_content() {
        let d = dir("drop");
        let path = d.join("o.csv");
        fs::write(&path, b"old").unwrap();
        let mut f = OutputFile::create(&path).unwrap();
        f.write_all(b"half of the new").unwrap();
        drop(f);
        assert_eq!(fs::read(&path).unwrap(), b"old");
        assert_eq!(fs::read_dir(&d).unwrap().count(), 1, "no temporary is left");
        let e = write_file(&d, b"x").unwrap_err();
        assert!(e.to_string().contains("directory"), "{e}");
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_symlink_loop_is_an_error() {
        let d = dir("loop");
        std::os::unix::fs::symlink("b", d.join("a")).unwrap();
        std::os::unix::fs::symlink("a", d.join("b")).unwrap();
        assert!(write_file(&d.join("a"), b"x").is_err());
        fs::remove_dir_all(&d).unwrap();
    }
}
