//! Sweep speed and memory (issue 19, section 5), printed as figures:
//!
//! - the chapter-4 basin map, 64 × 64 initial states × 20 s (`ch4_smooth`), on all cores into
//!   CSV and Parquet (target ≤ 10 s on the 2-core machine), and the time to its first 64 rows;
//! - the app's live map of the same basin (`sweep::live`): the time from a change (a restart) to
//!   its first cell and to its first 64 cells, the 8 × 8 coarse cells that cover the whole map
//!   (target 0.5 s);
//! - 10,000 Monte-Carlo runs of `ch5_saturated_case1` (target ≤ 30 s), and 1,000 of them on one
//!   thread against two (target ≥ 1.8×);
//! - the peak memory of a 1,000,000-run sweep of a small scene, measured by `/usr/bin/time -v`
//!   on the `nhsim` binary (target ≤ 200 MB), with `NHSIM_BENCH_MILLION=1` (it takes minutes).
//!
//! Each figure is the wall time and the process's CPU time (user + sys) of the median run, with
//! the load average when it ended: the machine is shared, and on a busy one CPU ÷ threads is the
//! estimate for a quiet one (when the runs scale). `NHSIM_BENCH_REPEATS` (default 3) sets how
//! many times each figure is measured.
//!
//! `cargo bench --no-default-features --features parquet --bench sweep`

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use nhsim::output::interrupt::StopRequest;
use nhsim::scene::SceneSource;
use nhsim::sweep::directory::{run_into_dir, DirOptions};
use nhsim::sweep::engine::SceneText;
use nhsim::sweep::live::{apply, snapshot, LiveSpec, LiveSweep};
use nhsim::sweep::sink::{MemorySink, RowSink};
use nhsim::sweep::{prepare, Plan, Prepared, SweepSpec, Vary};

fn prepared(scene: &str, set: &[&str], vary: &[&str], runs: Option<usize>) -> Prepared {
    let axes = vary.iter().map(|v| Vary::parse(v).expect("a valid --vary")).collect();
    let spec = SweepSpec {
        scene: SceneSource::shipped(scene).expect("a shipped scene"),
        set: set.iter().map(|s| s.to_string()).collect(),
        plan: Plan::new(axes, runs, 1).expect("a valid plan"),
        shard: None,
    };
    prepare(spec).expect("the sweep prepares")
}

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("nhsim-bench-sweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// This process's CPU time so far, user + system (s).
fn cpu_s() -> f64 {
    // SAFETY: getrusage writes the struct it is handed.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    if unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) } != 0 {
        return f64::NAN;
    }
    let s = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    s(u.ru_utime) + s(u.ru_stime)
}

/// The 1-minute load average.
fn load() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|l| l.split(' ').next().map(str::to_string))
        .unwrap_or_default()
}

/// One measurement: wall and CPU seconds, and the load when it ended.
#[derive(Clone)]
struct Timed {
    wall: f64,
    cpu: f64,
    load: String,
}

impl Timed {
    fn of(f: impl FnOnce()) -> Timed {
        let (t, c) = (Instant::now(), cpu_s());
        f();
        Timed { wall: t.elapsed().as_secs_f64(), cpu: cpu_s() - c, load: load() }
    }
}

impl std::fmt::Display for Timed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:.2} s wall, {:.2} s CPU, load {}", self.wall, self.cpu, self.load)
    }
}

/// The measurement of median wall time.
fn median(mut v: Vec<Timed>) -> Timed {
    v.sort_by(|a, b| a.wall.total_cmp(&b.wall));
    v[v.len() / 2].clone()
}

fn repeat(repeats: usize, mut f: impl FnMut(usize)) -> Timed {
    median((0..repeats).map(|k| Timed::of(|| f(k))).collect())
}

/// Runs `p` into a fresh directory on `threads` threads.
fn to_dir(p: &Prepared, threads: usize, name: &str) {
    let dir = out_dir(name);
    let opts = DirOptions { out: dir.clone(), resume: false, threads, success: None, progress: false };
    let outcome = run_into_dir(p, &opts, &StopRequest::new()).expect("the sweep runs");
    assert_eq!(outcome.summary.runs, p.range.len());
    let _ = std::fs::remove_dir_all(&dir);
}

/// Seconds until the first `n` rows of `p` reach a sink, on `threads` threads.
fn first_rows(p: &Prepared, threads: usize, n: usize) -> f64 {
    let mut mem = MemorySink::default();
    let t = Instant::now();
    let stop = std::sync::atomic::AtomicBool::new(false);
    let mut sinks: Vec<Box<dyn RowSink + '_>> = vec![Box::new(&mut mem)];
    let mut at = f64::NAN;
    p.execute(0, threads, &mut sinks, &|| stop.load(std::sync::atomic::Ordering::SeqCst), &mut |r| {
        if r + 1 == n {
            at = t.elapsed().as_secs_f64();
            stop.store(true, std::sync::atomic::Ordering::SeqCst);
        }
    })
    .expect("the sweep runs");
    at
}

fn median_f(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The app's live basin map of `ch4_smooth`, 64 × 64 cells: after each change (a restart with
/// α moved), the seconds to its first cell and to its first `k` cells.
fn live_first_cells(threads: usize, k: usize, repeats: usize) -> (f64, f64) {
    let source = SceneSource::shipped("ch4_smooth").expect("a shipped scene");
    let mut loaded = source.load(&[]).expect("the scene loads");
    let (_, reals) = snapshot(loaded.scenario.params());
    let index = |path: &str| reals.iter().find(|p| p.path == path).expect(path).index;
    let (x, y, alpha) = (index("initial_state.1"), index("initial_state.2"), index("controller.alpha"));
    let scene = Arc::new(SceneText::read(&source).expect("the scene reads"));
    let axis = |n: usize| (0..n).map(|i| -2.0 + 4.0 * i as f64 / (n - 1) as f64).collect::<Vec<f64>>();
    let mut live = LiveSweep::new(threads);
    let (mut first, mut k_cells) = (Vec::new(), Vec::new());
    for r in 0..repeats.max(1) + 1 {
        // A change in the panel: α moves, the map restarts (the first restart warms the workers).
        apply(loaded.scenario.params(), None, &[(alpha, 1.0 + 0.05 * r as f64)]);
        let (snap, _) = snapshot(loaded.scenario.params());
        let spec = LiveSpec {
            scene: scene.clone(),
            snapshot: Arc::new(snap),
            x: (x, axis(64)),
            y: (y, axis(64)),
            metric: "settling_time_2pct".into(),
        };
        let t = Instant::now();
        live.start(spec);
        let mut first_at = None;
        while live.done < k {
            if !live.poll() {
                std::thread::sleep(std::time::Duration::from_micros(200));
            }
            if live.done > 0 && first_at.is_none() {
                first_at = Some(t.elapsed().as_secs_f64());
            }
            assert!(t.elapsed().as_secs_f64() < 120.0, "the live map makes no cells");
        }
        if r > 0 {
            first.push(first_at.unwrap_or(f64::NAN));
            k_cells.push(t.elapsed().as_secs_f64());
        }
    }
    (median_f(first), median_f(k_cells))
}

fn main() {
    let threads = nhsim::sweep::pool::available_threads();
    let repeats: usize = std::env::var("NHSIM_BENCH_REPEATS").ok().and_then(|v| v.parse().ok()).unwrap_or(3).max(1);
    println!("sweep benches on {threads} thread(s); medians of {repeats}");

    let basin = prepared("ch4_smooth", &[], &["initial_state.1=-2:2:64", "initial_state.2=-2:2:64"], None);
    let first = median_f((0..repeats).map(|_| first_rows(&basin, threads, 64)).collect());
    println!("ch4_smooth basin map, first 64 of 64 x 64 rows: {first:.3} s (target 0.5 s)");
    let (live_first, live_64) = live_first_cells(threads, 64, repeats);
    println!(
        "ch4_smooth live map 64 x 64, after a change: first cell {live_first:.3} s, first 64 cells (8 x 8 over the whole map) {live_64:.3} s (target 0.5 s)"
    );
    let whole = repeat(repeats, |k| to_dir(&basin, threads, &format!("basin{k}")));
    println!(
        "ch4_smooth basin map, 64 x 64 initial states x 20 s, CSV + Parquet: {whole} (target 10 s; {:.2} ms CPU a run)",
        whole.cpu * 1e3 / 4096.0
    );

    let vary = ["initial_state.0=normal(12,1)", "initial_state.1=normal(5,0.5)", "initial_state.2=normal(3,0.5)"];
    let mc = prepared("ch5_saturated_case1", &[], &vary, Some(10_000));
    let s = repeat(repeats, |k| to_dir(&mc, threads, &format!("mc{k}")));
    println!("ch5_saturated_case1, 10,000 Monte-Carlo runs of 20 s: {s} (target 30 s)");
    let small = prepared("ch5_saturated_case1", &[], &vary, Some(1_000));
    let one = repeat(repeats, |k| to_dir(&small, 1, &format!("one{k}")));
    let two = repeat(repeats, |k| to_dir(&small, 2, &format!("two{k}")));
    println!(
        "ch5_saturated_case1, 1,000 runs: 1 thread {one}; 2 threads {two}: {:.2}x (target 1.8x)",
        one.wall / two.wall
    );
    if !std::env::var("NHSIM_BENCH_MILLION").is_ok_and(|v| v == "1") {
        return;
    }
    let dir = out_dir("million");
    let nhsim = env!("CARGO_BIN_EXE_nhsim");
    let t = Instant::now();
    let o = std::process::Command::new("/usr/bin/time")
        .args(["-v", nhsim, "sweep", "ch4_smooth", "--set", "sim.dt=0.1", "--set", "sim.duration=1.0"])
        .args([
            "--set",
            "controller.u2=\"are\"",
            "--vary",
            "initial_state.1=-1:1:1000",
            "--vary",
            "initial_state.2=0.5:1.5:1000",
        ])
        .arg("--out")
        .arg(&dir)
        .output();
    match o {
        Ok(o) if o.status.success() => {
            let err = String::from_utf8_lossy(&o.stderr);
            let kb: f64 = err
                .lines()
                .find_map(|l| l.trim().strip_prefix("Maximum resident set size (kbytes):"))
                .and_then(|v| v.trim().parse().ok())
                .unwrap_or(f64::NAN);
            let csv = std::fs::metadata(dir.join("runs.csv")).map(|m| m.len()).unwrap_or(0) as f64;
            println!(
                "1,000,000-run sweep of ch4_smooth (1 s at dt = 0.1 s): peak {:.0} MB resident (target 200 MB) in {:.0} s; runs.csv {:.0} MB",
                kb / 1024.0,
                t.elapsed().as_secs_f64(),
                csv / 1e6
            );
        }
        Ok(o) => println!("1,000,000-run sweep failed: {}", String::from_utf8_lossy(&o.stderr)),
        Err(e) => println!("1,000,000-run sweep: cannot run /usr/bin/time ({e})"),
    }
    let _ = std::fs::remove_dir_all(&dir);
}
