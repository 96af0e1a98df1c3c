//! The temporary files outputs are written under before they are renamed into place: unique
//! names, the registry of those in flight, and the sweep of stale ones.
//!
//! A temporary for `DIR/NAME` is `DIR/.NAME.nhsim-PID-RANDOM.tmp`: the writer's process id and
//! 64 random bits (with a per-process counter), created with `O_EXCL`, so two writers of one
//! output (two processes, or two threads of one) never share a temporary. Every temporary is
//! registered while it exists; [`remove_in_flight`] removes them all (the signal handler's
//! clean-up, [`crate::output::interrupt`]). A writer killed outright (SIGKILL, power loss) leaves
//! its temporary behind: [`sweep_stale`] removes those of nhsim's naming whose process is gone,
//! and [`create`] sweeps each directory once per process before its first temporary there.

use std::collections::HashSet;
use std::fs::{self, File, OpenOptions};
use std::hash::{BuildHasher, Hasher};
use std::io;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, MutexGuard};

/// What marks a temporary of nhsim's naming, between the output's name and the writer's pid.
const MARK: &str = ".nhsim-";
/// The suffix of every temporary.
const SUFFIX: &str = ".tmp";
/// Hex digits of the random part of a temporary's name.
const RANDOM_DIGITS: usize = 16;
/// Names tried before giving up on finding an unused one.
const ATTEMPTS: usize = 16;

/// A temporary in flight and the output it will become.
struct InFlight {
    temp: PathBuf,
    target: PathBuf,
}

/// Every temporary this process has created and not yet renamed or removed.
static IN_FLIGHT: Mutex<Vec<InFlight>> = Mutex::new(Vec::new());
/// Directories swept of stale temporaries by this process.
static SWEPT: Mutex<Option<HashSet<PathBuf>>> = Mutex::new(None);
/// Distinguishes the temporaries of one process.
static COUNTER: AtomicU64 = AtomicU64::new(0);

/// The registry, whatever a panicking holder left it in (it is a plain list).
fn in_flight() -> MutexGuard<'static, Vec<InFlight>> {
    IN_FLIGHT.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// The directory `path` is in (`.` for a bare file name).
pub fn parent_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// A fresh temporary name for `target`, beside it.
fn temp_name(target: &Path) -> PathBuf {
    let name = target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let mut hasher = std::collections::hash_map::RandomState::new().build_hasher();
    hasher.write_u64(COUNTER.fetch_add(1, Ordering::Relaxed));
    let random = hasher.finish();
    parent_dir(target).join(format!(".{name}{MARK}{}-{random:0RANDOM_DIGITS$x}{SUFFIX}", std::process::id()))
}

/// The process id in a temporary's file name of nhsim's naming; `None` for any other name.
pub fn writer_pid(file_name: &str) -> Option<u32> {
    let stem = file_name.strip_prefix('.')?.strip_suffix(SUFFIX)?;
    let (output, tail) = stem.rsplit_once(MARK)?;
    let (pid, random) = tail.split_once('-')?;
    let hex = random.len() == RANDOM_DIGITS && random.bytes().all(|b| b.is_ascii_hexdigit());
    let digits = !pid.is_empty() && pid.bytes().all(|b| b.is_ascii_digit());
    if !output.is_empty() && hex && digits {
        pid.parse().ok()
    } else {
        None
    }
}

/// True unless process `pid` is known to be gone (where that cannot be told, it is alive).
fn process_alive(pid: u32) -> bool {
    if pid == std::process::id() {
        return true;
    }
    let proc = Path::new("/proc");
    if cfg!(target_os = "linux") && proc.join("self").exists() {
        proc.join(pid.to_string()).exists()
    } else {
        true
    }
}

/// Removes the temporaries of nhsim's naming in `dir` whose writer process is gone; the paths
/// removed. Other files, and temporaries of live writers, are left alone.
pub fn sweep_stale(dir: &Path) -> Vec<PathBuf> {
    let Ok(entries) = fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut removed = Vec::new();
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(pid) = name.to_str().and_then(writer_pid) else { continue };
        let is_file = entry.file_type().is_ok_and(|t| t.is_file());
        if is_file && !process_alive(pid) {
            let path = entry.path();
            if fs::remove_file(&path).is_ok() {
                removed.push(path);
            }
        }
    }
    removed
}

/// Sweeps `dir` unless this process already did.
fn sweep_once(dir: &Path) {
    let first = {
        let mut swept = SWEPT.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        swept.get_or_insert_with(HashSet::new).insert(dir.to_path_buf())
    };
    if first {
        sweep_stale(dir);
    }
}

/// Creates a new, empty temporary beside `target` and registers it; its path and the open file.
pub fn create(target: &Path) -> io::Result<(PathBuf, File)> {
    sweep_once(parent_dir(target));
    let mut last = None;
    for _ in 0..ATTEMPTS {
        let temp = temp_name(target);
        let mut registry = in_flight();
        match OpenOptions::new().write(true).create_new(true).open(&temp) {
            Ok(file) => {
                registry.push(InFlight { temp: temp.clone(), target: target.to_path_buf() });
                return Ok((temp, file));
            }
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => last = Some(e),
            Err(e) => return Err(e),
        }
    }
    Err(last.unwrap_or_else(|| io::Error::other("no unused temporary name")))
}

/// Renames the temporary `temp` to `target` (replacing it) and unregisters it.
pub fn rename_into_place(temp: &Path, target: &Path) -> io::Result<()> {
    let mut registry = in_flight();
    let result = fs::rename(temp, target);
    if result.is_ok() {
        registry.retain(|f| f.temp != temp);
    }
    result
}

/// Removes the temporary `temp` (an unfinished output) and unregisters it.
pub fn discard(temp: &Path) {
    let mut registry = in_flight();
    let _ = fs::remove_file(temp);
    registry.retain(|f| f.temp != temp);
}

/// The registry's lock, held: no writer creates or renames a temporary until it is dropped.
pub struct RegistryHold(#[allow(dead_code)] MutexGuard<'static, Vec<InFlight>>);

/// Removes every temporary in flight; the outputs they were for, and the registry's lock, held
/// so that no writer renames or creates one until the caller lets go (the signal handler exits
/// the process while holding it).
pub fn remove_in_flight() -> (Vec<PathBuf>, RegistryHold) {
    let mut registry = in_flight();
    let targets = registry
        .drain(..)
        .filter_map(|f| match fs::remove_file(&f.temp) {
            Ok(()) => Some(f.target),
            Err(e) if e.kind() == io::ErrorKind::NotFound => None,
            Err(_) => Some(f.target),
        })
        .collect();
    (targets, RegistryHold(registry))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temporary_names_are_unique_and_recognised() {
        let target = Path::new("out/o.csv");
        let a = temp_name(target);
        let b = temp_name(target);
        assert_ne!(a, b);
        assert_eq!(a.parent(), Some(Path::new("out")));
        let name = a.file_name().unwrap().to_str().unwrap();
        assert!(name.starts_with(".o.csv.nhsim-") && name.ends_with(".tmp"), "{name}");
        assert_eq!(writer_pid(name), Some(std::process::id()));
        assert_eq!(parent_dir(Path::new("o.csv")), Path::new("."));
    }

    #[test]
    fn only_nhsim_temporaries_are_recognised() {
        assert_eq!(writer_pid(".o.csv.nhsim-42-0123456789abcdef.tmp"), Some(42));
        for other in [
            ".o.csv.tmp",
            "o.csv.nhsim-42-0123456789abcdef.tmp",
            ".o.csv.nhsim-42-0123456789abcdef",
            ".o.csv.nhsim-x2-0123456789abcdef.tmp",
            ".o.csv.nhsim-42-0123.tmp",
            "..nhsim-42-0123456789abcdef.tmp",
            "frame_00001.png.tmp",
        ] {
            assert_eq!(writer_pid(other), None, "{other}");
        }
    }

    #[test]
    fn temporaries_are_registered_until_renamed_or_discarded() {
        let dir = std::env::temp_dir().join(format!("nhsim-temporaries-unit-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let registered = |temp: &Path| in_flight().iter().any(|f| f.temp == temp);
        let target = dir.join("frame.png");
        let (temp, file) = create(&target).unwrap();
        drop(file);
        assert!(temp.exists() && registered(&temp));
        rename_into_place(&temp, &target).unwrap();
        assert!(target.exists() && !temp.exists() && !registered(&temp));
        let (temp, _file) = create(&target).unwrap();
        discard(&temp);
        assert!(!temp.exists() && !registered(&temp));
        fs::remove_dir_all(&dir).unwrap();
    }
}
