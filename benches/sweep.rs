//! Sweep speed and memory (issue 19, section 5), printed as figures:
//!
//! - the chapter-4 basin map, 64 × 64 initial states × 20 s (`ch4_smooth`), on all cores into
//!   CSV and Parquet (target ≤ 10 s on the 2-core machine), and the time to its first 64 rows;
//! - 10,000 Monte-Carlo runs of `ch5_saturated_case1` (target ≤ 30 s), and 1,000 of them on one
//!   thread against two (target ≥ 1.8×);
//! - the peak memory of a 1,000,000-run sweep of a small scene, measured by `/usr/bin/time -v`
//!   on the `nhsim` binary (target ≤ 200 MB), with `NHSIM_BENCH_MILLION=1` (it takes minutes).
//!
//! `NHSIM_BENCH_REPEATS` (default 3) sets how many times each figure is measured (the median is
//! printed).
//!
//! `cargo bench --no-default-features --features parquet --bench sweep`

use std::path::PathBuf;
use std::time::Instant;

use nhsim::output::interrupt::StopRequest;
use nhsim::scene::SceneSource;
use nhsim::sweep::directory::{run_into_dir, DirOptions};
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

/// Seconds to run `p` into a fresh directory on `threads` threads.
fn to_dir(p: &Prepared, threads: usize, name: &str) -> f64 {
    let dir = out_dir(name);
    let opts = DirOptions { out: dir.clone(), resume: false, threads, success: None, progress: false };
    let t = Instant::now();
    let outcome = run_into_dir(p, &opts, &StopRequest::new()).expect("the sweep runs");
    let s = t.elapsed().as_secs_f64();
    assert_eq!(outcome.summary.runs, p.range.len());
    let _ = std::fs::remove_dir_all(&dir);
    s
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

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let threads = nhsim::sweep::pool::available_threads();
    let repeats: usize = std::env::var("NHSIM_BENCH_REPEATS").ok().and_then(|v| v.parse().ok()).unwrap_or(3).max(1);
    println!("sweep benches on {threads} thread(s); medians of {repeats}");

    let basin = prepared("ch4_smooth", &[], &["initial_state.1=-2:2:64", "initial_state.2=-2:2:64"], None);
    let first = median((0..repeats).map(|_| first_rows(&basin, threads, 64)).collect());
    println!("ch4_smooth basin map, first 64 of 64 x 64 cells: {:.3} s (target 0.5 s)", first);
    let whole = median((0..repeats).map(|k| to_dir(&basin, threads, &format!("basin{k}"))).collect());
    println!(
        "ch4_smooth basin map, 64 x 64 initial states x 20 s, CSV + Parquet: {whole:.2} s (target 10 s; {:.2} ms a run)",
        whole * 1e3 * threads as f64 / 4096.0
    );

    let vary = ["initial_state.0=normal(12,1)", "initial_state.1=normal(5,0.5)", "initial_state.2=normal(3,0.5)"];
    let mc = prepared("ch5_saturated_case1", &[], &vary, Some(10_000));
    let s = median((0..repeats).map(|k| to_dir(&mc, threads, &format!("mc{k}"))).collect());
    println!("ch5_saturated_case1, 10,000 Monte-Carlo runs of 20 s: {s:.2} s (target 30 s)");
    let small = prepared("ch5_saturated_case1", &[], &vary, Some(1_000));
    let one = median((0..repeats).map(|k| to_dir(&small, 1, &format!("one{k}"))).collect());
    let two = median((0..repeats).map(|k| to_dir(&small, 2, &format!("two{k}"))).collect());
    println!(
        "ch5_saturated_case1, 1,000 runs: 1 thread {one:.2} s, 2 threads {two:.2} s: {:.2}x (target 1.8x)",
        one / two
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
