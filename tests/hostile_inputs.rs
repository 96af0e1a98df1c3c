//! The hostile-input suite of issue 16 (inputs): every command either succeeds or exits 2 (bad
//! input) or 1 with one line on stderr, never panics, never hangs (each case has a deadline) and
//! never takes more than 1 GiB (each case runs under an address-space limit of 1 GiB).
//!
//! The output side (special files, symlinks, concurrent writers, disk full, signals) is
//! `tests/hostile_outputs.rs`.

use std::io::Read;
use std::os::unix::process::CommandExt;
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// What a bounded run of nhsim gave.
struct Outcome {
    code: Option<i32>,
    stderr: String,
    elapsed: Duration,
}

/// Runs nhsim with `args` under a 1 GiB address-space limit, killing it after `deadline`.
fn nhsim_bounded(args: &[&str], deadline: Duration) -> Outcome {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_nhsim"));
    cmd.args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    // SAFETY: setrlimit is async-signal-safe; the closure allocates nothing.
    unsafe {
        cmd.pre_exec(|| {
            let limit = libc::rlimit { rlim_cur: 1 << 30, rlim_max: 1 << 30 };
            if libc::setrlimit(libc::RLIMIT_AS, &limit) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    let start = Instant::now();
    let mut child = cmd.spawn().expect("nhsim starts");
    let code = loop {
        if let Some(status) = child.try_wait().expect("waitable") {
            break status.code();
        }
        if start.elapsed() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            panic!("nhsim {args:?} still ran after {deadline:?}: a hang");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let mut stderr = String::new();
    child.stderr.take().expect("piped").read_to_string(&mut stderr).expect("utf-8 stderr");
    Outcome { code, stderr, elapsed: start.elapsed() }
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("nhsim-hostile-in-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// Exit 2, one line naming `needle`, no panic.
fn assert_bad_input(o: &Outcome, needle: &str) {
    assert_eq!(o.code, Some(2), "{}", o.stderr);
    assert!(!o.stderr.contains("panicked"), "{}", o.stderr);
    assert_eq!(o.stderr.trim().lines().count(), 1, "one line: {}", o.stderr);
    assert!(o.stderr.starts_with("nhsim: "), "{}", o.stderr);
    assert!(o.stderr.contains(needle), "expected `{needle}` in: {}", o.stderr);
}

const SECONDS_30: Duration = Duration::from_secs(30);

#[test]
fn a_device_as_scene_file_is_refused_at_once() {
    let o = nhsim_bounded(&["run", "/dev/zero"], SECONDS_30);
    assert_bad_input(&o, "not a regular file");
    assert!(o.elapsed < Duration::from_secs(5), "{:?}", o.elapsed);
}

#[test]
fn a_fifo_without_a_writer_does_not_block() {
    let d = tmp("fifo");
    let fifo = d.join("scene.toml");
    let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
    // SAFETY: a valid NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0, "mkfifo");
    let o = nhsim_bounded(&["run", fifo.to_str().unwrap()], SECONDS_30);
    assert_bad_input(&o, "not a regular file");
    let o = nhsim_bounded(&["run", d.to_str().unwrap()], SECONDS_30);
    assert_bad_input(&o, "a directory");
}

#[test]
fn an_oversized_scene_file_is_refused_unread() {
    let d = tmp("big");
    let big = d.join("big.toml");
    std::fs::write(&big, vec![b'#'; 5 << 20]).unwrap();
    let o = nhsim_bounded(&["run", big.to_str().unwrap()], SECONDS_30);
    assert_bad_input(&o, "larger than 4 MiB");
}

/// A 2 MB scene whose `initial_state` has a million entries is refused by its length, in well
/// under a second of work per megabyte and within the memory limit (it took 22 s and 4.2 GB).
#[test]
fn a_million_entry_array_is_refused_by_its_length() {
    let d = tmp("array");
    let path = d.join("huge.toml");
    let text = format!(
        "scenario = \"smooth_stabiliser\"\ninitial_state = [{}]\n[sim]\ndt = 0.001\nduration = 1.0\n",
        vec!["0"; 1_000_000].join(",")
    );
    std::fs::write(&path, text).unwrap();
    let o = nhsim_bounded(&["run", path.to_str().unwrap()], SECONDS_30);
    assert_bad_input(&o, "field `initial_state`: expected at most 10000 entries, got 1000000");
    assert!(o.stderr.contains("huge.toml:2:1"), "{}", o.stderr);
    assert!(o.stderr.len() < 300, "{}", o.stderr);
}

/// A huge value is echoed short: 1e300, not 301 digits.
#[test]
fn errors_echo_values_short() {
    let o = nhsim_bounded(&["run", "ch2_lie_bracket", "--set", "lie_bracket.epsilon=1e300"], SECONDS_30);
    assert_bad_input(&o, "got 1e300");
    assert!(o.stderr.len() < 300, "{}", o.stderr);
}
