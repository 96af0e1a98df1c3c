//! Outputs given hostile destinations and conditions (issue 16): special files and symlinks as
//! outputs, an output that is an input, concurrent writers, signals and killed writers, absurd
//! frame counts, a full disk. Each test names the defect it guards against.
//!
//! Device nodes and the tmpfs need root (CI runs as root): those tests fail, saying so, when
//! they cannot make them. Device nodes are made in temporary directories; the real `/dev/null`
//! and `/dev/full` are never written.
#![cfg(unix)]

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

const SCENE: &str = "ch2_lie_bracket";

fn nhsim_command(args: &[&str], cwd: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_nhsim"));
    c.args(args)
        .current_dir(cwd)
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .stdin(Stdio::null());
    c
}

/// Runs nhsim in `cwd`; fails the test when it takes longer than `limit`.
fn nhsim_within(args: &[&str], cwd: &Path, limit: Duration) -> Output {
    let child = nhsim_command(args, cwd).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("nhsim runs");
    wait_within(child, limit, &format!("nhsim {}", args.join(" ")))
}

fn nhsim(args: &[&str], cwd: &Path) -> Output {
    nhsim_within(args, cwd, Duration::from_secs(300))
}

fn wait_within(mut child: Child, limit: Duration, what: &str) -> Output {
    let start = Instant::now();
    while child.try_wait().expect("wait").is_none() {
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{what} did not finish within {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().expect("output")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Every line is an `nhsim: ` message; the last one.
fn last_message(o: &Output) -> String {
    let e = stderr(o);
    let lines: Vec<&str> = e.lines().filter(|l| !l.trim().is_empty()).collect();
    assert!(!lines.is_empty(), "no message on stderr");
    for l in &lines {
        assert!(l.starts_with("nhsim: "), "not an nhsim message: {l:?} in {e:?}");
    }
    lines[lines.len() - 1].to_string()
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("nhsim-hostile-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

fn manifest() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The names in `dir` that look like temporaries.
fn temporaries(dir: &Path) -> Vec<String> {
    fs::read_dir(dir)
        .map(|rd| rd.flatten().map(|e| e.file_name().to_string_lossy().into_owned()).collect::<Vec<_>>())
        .unwrap_or_default()
        .into_iter()
        .filter(|n| n.ends_with(".tmp"))
        .collect()
}

fn is_root() -> bool {
    Command::new("id").arg("-u").output().is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
}

fn require_root(what: &str) {
    assert!(is_root(), "{what} needs root (CI runs as root): run the test as root");
}

/// A character device node `major:minor` at `path` (1:3 is null, 1:7 is full).
fn mknod_char(path: &Path, major: u32, minor: u32) {
    require_root("making a device node");
    let ok = Command::new("mknod")
        .arg(path)
        .args(["c", &major.to_string(), &minor.to_string()])
        .status()
        .is_ok_and(|s| s.success());
    assert!(ok, "mknod {} c {major} {minor} failed", path.display());
}

fn is_char_device(path: &Path) -> bool {
    use std::os::unix::fs::FileTypeExt;
    fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_char_device())
}

/// The CSV of the scene with `set`, written to a regular file.
fn reference_csv(dir: &Path, set: &[&str]) -> Vec<u8> {
    let path = dir.join(format!("reference-{}.csv", set.join("_").replace(['=', '.'], "-")));
    let mut args = vec!["run", SCENE, "--csv", path.to_str().unwrap()];
    for s in set {
        args.extend(["--set", s]);
    }
    let o = nhsim(&args, &manifest());
    assert!(o.status.success(), "{}", stderr(&o));
    fs::read(&path).unwrap()
}

#[test]
fn a_device_given_as_output_is_written_not_replaced() {
    let d = tmp("device");
    let null = d.join("null");
    mknod_char(&null, 1, 3);
    let o = nhsim(&["run", SCENE, "--csv", null.to_str().unwrap(), "--json", null.to_str().unwrap()], &d);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(is_char_device(&null), "the device node was replaced");
    assert!(temporaries(&d).is_empty(), "{:?}", temporaries(&d));
    fs::remove_dir_all(&d).unwrap();
}

#[test]
fn a_fifo_given_as_output_feeds_its_reader() {
    let d = tmp("fifo");
    let expected = reference_csv(&d, &[]);
    let fifo = d.join("pipe");
    assert!(Command::new("mkfifo").arg(&fifo).status().is_ok_and(|s| s.success()), "mkfifo failed");
    let received = d.join("received.csv");
    let reader = Command::new("cat").arg(&fifo).stdout(fs::File::create(&received).unwrap()).spawn().unwrap();
    let o = nhsim_within(&["run", SCENE, "--csv", fifo.to_str().unwrap()], &d, Duration::from_secs(120));
    assert!(o.status.success(), "{}", stderr(&o));
    wait_within(reader, Duration::from_secs(20), "the FIFO's reader");
    assert!(fs::read(&received).unwrap() == expected, "the reader did not get the CSV");
    use std::os::unix::fs::FileTypeExt;
    assert!(fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo(), "the FIFO was replaced");
    fs::remove_dir_all(&d).unwrap();
}

#[test]
fn a_symlink_given_as_output_stays_a_link_to_the_new_content() {
    let d = tmp("symlink");
    let expected = reference_csv(&d, &[]);
    let elsewhere = d.join("elsewhere");
    fs::create_dir_all(&elsewhere).unwrap();
    let target = elsewhere.join("target.csv");
    fs::write(&target, "old").unwrap();
    let absolute = d.join("absolute.csv");
    std::os::unix::fs::symlink(&target, &absolute).unwrap();
    let relative = d.join("relative.csv");
    std::os::unix::fs::symlink("elsewhere/target.csv", &relative).unwrap();
    for link in [&absolute, &relative] {
        fs::write(&target, "old").unwrap();
        let o = nhsim(&["run", SCENE, "--csv", link.to_str().unwrap()], &d);
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(fs::symlink_metadata(link).unwrap().file_type().is_symlink(), "{} is no longer a link", link.display());
        assert!(fs::read(&target).unwrap() == expected, "the link's target did not get the CSV");
    }
    assert_eq!(fs::read_link(&relative).unwrap(), Path::new("elsewhere/target.csv"));
    assert!(temporaries(&d).is_empty() && temporaries(&elsewhere).is_empty());
    fs::remove_dir_all(&d).unwrap();
}

#[test]
fn an_output_that_is_an_input_or_another_output_is_bad_input() {
    let d = tmp("same-file");
    let scene_text = fs::read(manifest().join("scenes").join(format!("{SCENE}.toml"))).unwrap();
    fs::write(d.join("s.toml"), &scene_text).unwrap();
    fs::write(d.join("scene.toml"), &scene_text).unwrap();
    fs::write(d.join("kept.csv"), "kept").unwrap();
    std::os::unix::fs::symlink("kept.csv", d.join("link.csv")).unwrap();
    let up_and_back = format!("../{}/kept.csv", d.file_name().unwrap().to_string_lossy());
    let cases: [&[&str]; 7] = [
        &["run", "s.toml", "--csv", "s.toml"],
        &["run", "s.toml", "--json", "./s.toml"],
        &["run", "s.toml", "--csv", "o.csv", "--json", "o.csv"],
        &["run", "s.toml", "--csv", "o.csv", "--json", "./o.csv"],
        &["run", "s.toml", "--csv", "link.csv", "--json", "kept.csv"],
        &["run", "s.toml", "--csv", "kept.csv", "--json", &up_and_back],
        &["record", "scene.toml", "--out", ".", "--frames", "2", "--size", "64x64"],
    ];
    for args in cases {
        let o = nhsim(args, &d);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        let e = stderr(&o);
        assert_eq!(e.trim().lines().count(), 1, "{args:?}: one line: {e}");
        assert!(e.starts_with("nhsim: ") && e.contains("same file"), "{args:?}: {e}");
    }
    assert_eq!(fs::read(d.join("s.toml")).unwrap(), scene_text);
    assert_eq!(fs::read(d.join("scene.toml")).unwrap(), scene_text);
    assert_eq!(fs::read_to_string(d.join("kept.csv")).unwrap(), "kept");
    assert!(!d.join("o.csv").exists() && !d.join("frame_00000.png").exists());
    fs::remove_dir_all(&d).unwrap();
}

#[test]
fn two_concurrent_runs_leave_one_complete_output() {
    let d = tmp("concurrent");
    // Long runs: a 9 MB CSV each, so that the two writes overlap now and then.
    let sets = [["sim.duration=40", "lie_bracket.epsilon=0.3"], ["sim.duration=40", "lie_bracket.epsilon=0.4"]];
    let expected: Vec<Vec<u8>> = sets.iter().map(|s| reference_csv(&d, s)).collect();
    assert_ne!(expected[0], expected[1]);
    let shared = d.join("m.csv");
    let run = |set: &[&str; 2]| {
        let args = ["run", SCENE, "--csv", shared.to_str().unwrap(), "--set", set[0], "--set", set[1]];
        nhsim_command(&args, &d).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap()
    };
    // Another writer's temporary under a fixed name (`.m.csv.tmp`, here a directory standing for
    // one in use) must not be touched: each writer's temporary is its own.
    let fixed = d.join(".m.csv.tmp");
    fs::create_dir_all(&fixed).unwrap();
    let o = wait_within(run(&sets[0]), Duration::from_secs(120), "a run beside another temporary");
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(fs::read(&shared).unwrap() == expected[0] && fixed.is_dir());
    fs::remove_dir(&fixed).unwrap();
    for round in 0..30 {
        let children: Vec<Child> = sets.iter().map(run).collect();
        for c in children {
            let o = wait_within(c, Duration::from_secs(120), "a concurrent run");
            assert!(o.status.success(), "round {round}: {}", stderr(&o));
        }
        let got = fs::read(&shared).unwrap();
        assert!(expected.contains(&got), "round {round}: the file is neither run's output ({} bytes)", got.len());
        assert!(temporaries(&d).is_empty(), "round {round}: {:?}", temporaries(&d));
    }
    fs::remove_dir_all(&d).unwrap();
}

#[cfg(feature = "app")]
/// True when `path` is a whole PNG (it ends with the IEND chunk).
fn is_whole_png(path: &Path) -> bool {
    const IEND: [u8; 12] = [0, 0, 0, 0, b'I', b'E', b'N', b'D', 0xAE, 0x42, 0x60, 0x82];
    fs::read(path).is_ok_and(|b| b.starts_with(b"\x89PNG") && b.ends_with(&IEND))
}

#[cfg(feature = "app")]
/// Starts a long recording into `out` and waits until it has written `frames` frames.
fn start_recording(out: &Path, frames: usize) -> Child {
    let mut child = nhsim_command(
        &["record", "ch3_parallel_parking", "--out", out.to_str().unwrap(), "--frames", "3000", "--size", "960x540"],
        &manifest(),
    )
    .stdout(Stdio::null())
    .stderr(Stdio::piped())
    .spawn()
    .unwrap();
    let start = Instant::now();
    let done =
        |out: &Path| fs::read_dir(out).map(|rd| rd.flatten().filter(|e| is_whole_png(&e.path())).count()).unwrap_or(0);
    while done(out) < frames {
        assert!(child.try_wait().unwrap().is_none(), "the recording ended early");
        assert!(start.elapsed() < Duration::from_secs(240), "the recording wrote no frames in 240 s");
        std::thread::sleep(Duration::from_millis(20));
    }
    child
}

#[cfg(feature = "app")]
fn send_signal(child: &Child, signal: &str) {
    let ok = Command::new("kill").args([signal, &child.id().to_string()]).status().is_ok_and(|s| s.success());
    assert!(ok, "kill {signal} failed");
}

#[cfg(feature = "app")]
#[test]
fn a_signal_mid_record_removes_the_frame_in_flight() {
    for (signal, code) in [("-TERM", 143), ("-INT", 130)] {
        let d = tmp(&format!("signal{signal}"));
        let out = d.join("frames");
        let child = start_recording(&out, 4);
        send_signal(&child, signal);
        let o = wait_within(child, Duration::from_secs(60), "the signalled recording");
        assert_eq!(o.status.code(), Some(code), "{signal}: {:?} {}", o.status, stderr(&o));
        let last = last_message(&o);
        assert!(last.contains("stopped by SIG"), "{signal}: {last}");
        assert!(temporaries(&out).is_empty(), "{signal}: debris {:?}", temporaries(&out));
        for e in fs::read_dir(&out).unwrap().flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            assert!(name == "scene.toml" || is_whole_png(&e.path()), "{signal}: {name} is not a whole PNG");
        }
        fs::remove_dir_all(&d).unwrap();
    }
}

#[cfg(feature = "app")]
#[test]
fn stale_temporaries_of_a_killed_recording_are_removed_by_the_next() {
    let d = tmp("killed");
    let out = d.join("frames");
    let mut left = Vec::new();
    for _attempt in 0..10 {
        let child = start_recording(&out, 3);
        // Wait for a frame in flight, then kill the recorder outright.
        let start = Instant::now();
        while temporaries(&out).is_empty() && start.elapsed() < Duration::from_secs(30) {
            std::thread::sleep(Duration::from_millis(2));
        }
        send_signal(&child, "-KILL");
        wait_within(child, Duration::from_secs(30), "the killed recording");
        left = temporaries(&out);
        if !left.is_empty() {
            break;
        }
    }
    assert!(!left.is_empty(), "no recording was killed with a frame in flight in 10 attempts");
    // One frame: the next recording rewrites none of the killed one's frames in flight.
    let o = nhsim(&["record", SCENE, "--out", out.to_str().unwrap(), "--frames", "1", "--size", "64x64"], &d);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(temporaries(&out).is_empty(), "stale temporaries were left: {:?}", temporaries(&out));
    fs::remove_dir_all(&d).unwrap();
}

#[test]
fn stale_temporaries_of_dead_writers_only_are_removed() {
    let d = tmp("stale");
    let mut dead = Command::new("true").spawn().unwrap();
    dead.wait().unwrap();
    let mut alive = Command::new("sleep").arg("60").spawn().unwrap();
    let name = |pid: u32| format!(".o.csv.nhsim-{pid}-0123456789abcdef.tmp");
    let (stale, live, foreign) = (d.join(name(dead.id())), d.join(name(alive.id())), d.join(".o.csv.tmp"));
    for p in [&stale, &live, &foreign] {
        fs::write(p, "partial").unwrap();
    }
    let o = nhsim(&["run", SCENE, "--csv", "o.csv"], &d);
    let _ = alive.kill();
    let _ = alive.wait();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stale.exists(), "the dead writer's temporary is still there");
    assert!(live.exists(), "a live writer's temporary was removed");
    assert!(foreign.exists(), "a file of another naming was removed");
    fs::remove_dir_all(&d).unwrap();
}

#[cfg(feature = "app")]
#[test]
fn frame_counts_beyond_the_limit_are_refused_up_front() {
    let d = tmp("frames");
    let out = d.join("frames");
    let o = out.to_str().unwrap();
    for (args, count) in [
        (vec!["record", SCENE, "--out", o, "--fps", "1e9", "--duration", "8"], "8000000001 frames"),
        (vec!["record", SCENE, "--out", o, "--frames", "1000000"], "1000000 frames"),
    ] {
        let r = nhsim_within(&args, &d, Duration::from_secs(60));
        assert_eq!(r.status.code(), Some(2), "{args:?}: {}", stderr(&r));
        let e = stderr(&r);
        assert_eq!(e.trim().lines().count(), 1, "one line: {e}");
        assert!(e.starts_with("nhsim: ") && e.contains(count) && e.contains("100000") && e.contains("B of PNG"), "{e}");
        assert!(!out.exists(), "{args:?} created the output directory");
    }
    let r = nhsim(&["record", SCENE, "--out", o, "--frames", "3", "--size", "160x120"], &d);
    assert!(r.status.success(), "{}", stderr(&r));
    let first = stderr(&r).lines().next().unwrap_or_default().to_string();
    assert!(first.starts_with("nhsim: recording 3 frames of 160x120") && first.contains("kB of PNG"), "{first}");
    fs::remove_dir_all(&d).unwrap();
}

/// A tmpfs of `size` mounted on `dir` until dropped.
struct Tmpfs(PathBuf);

impl Tmpfs {
    fn mount(dir: &Path, size: &str) -> Tmpfs {
        require_root("mounting a tmpfs");
        let ok = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "nhsim-test"])
            .arg(dir)
            .status()
            .is_ok_and(|s| s.success());
        assert!(ok, "mount -t tmpfs on {} failed", dir.display());
        Tmpfs(dir.to_path_buf())
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

#[cfg(feature = "app")]
#[test]
fn a_full_disk_during_record_names_the_frame_and_the_cause() {
    let d = tmp("full-record");
    let disk = d.join("disk");
    fs::create_dir_all(&disk).unwrap();
    let _mounted = Tmpfs::mount(&disk, "300k");
    let out = disk.join("frames");
    let o = nhsim(
        &["record", "ch3_parallel_parking", "--out", out.to_str().unwrap(), "--frames", "60", "--size", "320x240"],
        &d,
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let last = last_message(&o);
    assert!(last.contains("frame_") && last.contains(".png: No space left on device"), "{last}");
    assert!(!last.contains("stopped unexpectedly"), "{last}");
    assert!(temporaries(&out).is_empty(), "{:?}", temporaries(&out));
}

#[test]
fn a_full_disk_during_run_names_the_file_and_the_cause() {
    let d = tmp("full-run");
    let disk = d.join("disk");
    fs::create_dir_all(&disk).unwrap();
    let mounted = Tmpfs::mount(&disk, "300k");
    let csv = disk.join("o.csv");
    let o = nhsim(&["run", SCENE, "--csv", csv.to_str().unwrap()], &d);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let last = last_message(&o);
    assert!(last.contains("o.csv: No space left on device"), "{last}");
    assert!(temporaries(&disk).is_empty() && !csv.exists(), "{:?}", temporaries(&disk));
    drop(mounted);

    // A device that is always full, as /dev/full: written directly, the error named.
    let full = d.join("full");
    mknod_char(&full, 1, 7);
    let o = nhsim(&["run", SCENE, "--csv", full.to_str().unwrap()], &d);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(last_message(&o).contains("full: No space left on device"), "{}", stderr(&o));
    assert!(is_char_device(&full), "the device node was replaced");
    // Stdout on a full device: the JSON, and the summary printed without outputs.
    for args in [vec!["run", SCENE, "--json", "-"], vec!["run", SCENE]] {
        let o =
            nhsim_command(&args, &d).stdout(fs::File::create(&full).unwrap()).stderr(Stdio::piped()).output().unwrap();
        assert_eq!(o.status.code(), Some(1), "{args:?}: {}", stderr(&o));
        let e = stderr(&o);
        assert_eq!(e.trim().lines().count(), 1, "{args:?}: one line: {e}");
        assert!(e.contains("stdout: No space left on device") && !e.contains("panicked"), "{args:?}: {e}");
    }
    fs::remove_dir_all(&d).unwrap();
}

/// A stdout whose reader has gone, or a full one, panicked in stdio (exit 101): a closed pipe is
/// a quiet exit 0 (as `--csv -` already was), a full device one line and exit 1 (issue 16 §4).
#[test]
fn a_closed_or_full_stdout_is_no_panic() {
    let cwd = manifest();
    for args in [&["list"][..], &["run", SCENE], &["run", SCENE, "--csv", "-"], &["run", SCENE, "--json", "-"]] {
        // A pipe whose read end is closed before nhsim writes.
        let mut fds = [0; 2];
        // SAFETY: `fds` has room for the two descriptors.
        assert_eq!(unsafe { libc::pipe(fds.as_mut_ptr()) }, 0);
        // SAFETY: fds[0] is ours and closed once; fds[1] is owned by the File from here on.
        let write_end = unsafe {
            libc::close(fds[0]);
            <fs::File as std::os::fd::FromRawFd>::from_raw_fd(fds[1])
        };
        let child = nhsim_command(args, &cwd).stdout(write_end).stderr(Stdio::piped()).spawn().expect("runs");
        let o = wait_within(child, Duration::from_secs(120), "nhsim into a closed pipe");
        assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).trim().is_empty(), "{args:?} says nothing: {}", stderr(&o));

        let full = fs::OpenOptions::new().write(true).open("/dev/full").expect("/dev/full");
        let child = nhsim_command(args, &cwd).stdout(full).stderr(Stdio::piped()).spawn().expect("runs");
        let o = wait_within(child, Duration::from_secs(120), "nhsim into /dev/full");
        assert_eq!(o.status.code(), Some(1), "{args:?}: {}", stderr(&o));
        let e = stderr(&o);
        assert_eq!(e.trim().lines().count(), 1, "{args:?}: {e}");
        assert!(e.contains("No space left on device") && !e.contains("panicked"), "{args:?}: {e}");
    }
}
