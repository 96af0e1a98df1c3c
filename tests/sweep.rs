//! `nhsim sweep` and `nhsim sweep-merge` (issue 19, section 6): the same runs for the same seed,
//! merged shards are the whole sweep byte for byte, the ch4_smooth basin map agrees cell by
//! cell with single `nhsim run`s, a failed run is a row with its reason, Ctrl-C leaves valid
//! files that `--resume` completes, and bad input exits 2 naming the argument.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn nhsim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_nhsim"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the nhsim binary runs")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("nhsim-sweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn sweep(args: &[&str], out: &Path) -> Output {
    let mut all = vec!["sweep"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--out", out.to_str().unwrap()]);
    let o = nhsim(&all);
    assert!(o.status.success(), "nhsim {all:?}: {}", stderr(&o));
    o
}

/// A fast chapter-4 scene: 5 s at dt = 10 ms.
const FAST: [&str; 5] = ["ch4_smooth", "--set", "sim.dt=0.01", "--duration", "5"];

fn with(extra: &[&'static str]) -> Vec<&'static str> {
    FAST.iter().copied().chain(extra.iter().copied()).collect()
}

/// The CSV as header and rows of fields.
fn rows(dir: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(dir.join("runs.csv")).unwrap();
    let header = r.headers().unwrap().iter().map(str::to_string).collect();
    let rows = r.records().map(|rec| rec.unwrap().iter().map(str::to_string).collect()).collect();
    (header, rows)
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

const FILES: [&str; 4] = ["runs.csv", "runs.parquet", "summary.json", "sweep.json"];

fn assert_same_files(a: &Path, b: &Path) {
    for f in FILES {
        let (x, y) = (std::fs::read(a.join(f)), std::fs::read(b.join(f)));
        if cfg!(not(feature = "parquet")) && f == "runs.parquet" {
            continue;
        }
        assert!(
            x.is_ok() && x.as_ref().ok() == y.as_ref().ok(),
            "{f} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
}

#[test]
fn the_same_seed_gives_the_same_runs_on_any_thread_count() {
    let d = tmp("seed");
    let args = with(&[
        "--vary",
        "initial_state.1=-1:1:3",
        "--vary",
        "initial_state.2=normal(0.5,0.2)",
        "--runs",
        "4",
        "--seed",
        "11",
    ]);
    let one: Vec<&str> = args.iter().copied().chain(["--threads", "1"]).collect();
    sweep(&one, &d.join("one"));
    sweep(&args, &d.join("all"));
    assert_same_files(&d.join("one"), &d.join("all"));
    let (header, r) = rows(&d.join("one"));
    assert_eq!(&header[..4], ["run", "initial_state.1", "initial_state.2", "error"]);
    assert_eq!(r.len(), 12);
    // Row-major grid, samples innermost, sample j the same draw in every cell.
    let varied: Vec<(&str, &str)> = r.iter().map(|row| (row[1].as_str(), row[2].as_str())).collect();
    assert_eq!(&varied[..5].iter().map(|v| v.0).collect::<Vec<_>>(), &["-1", "-1", "-1", "-1", "0"]);
    for j in 0..4 {
        assert_eq!(varied[j].1, varied[4 + j].1);
        assert_eq!(varied[j].1, varied[8 + j].1);
    }
    // The draws themselves are fixed: the same on every machine (seeded xorshift64*, a
    // logarithm written with IEEE arithmetic alone). A change here changes every sweep.
    assert_eq!(
        varied[..4].iter().map(|v| v.1).collect::<Vec<_>>(),
        ["0.2718629184838629", "0.23309949316410322", "0.6857335973268801", "0.4772575705930465"]
    );
    sweep(&args.iter().map(|a| if *a == "11" { "12" } else { a }).collect::<Vec<_>>(), &d.join("other"));
    assert_ne!(rows(&d.join("other")).1[0][2], r[0][2], "another seed draws other values");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn merged_shards_are_the_whole_sweep_byte_for_byte() {
    let d = tmp("merge");
    let args = with(&[
        "--vary",
        "initial_state.1=-1:1:4",
        "--vary",
        "controller.alpha=[1.0, 2.0]",
        "--success",
        "settling_time_2pct < 4.5",
    ]);
    sweep(&args, &d.join("whole"));
    for k in 0..3 {
        let shard = format!("{k}/3");
        let a: Vec<&str> = args.iter().copied().chain(["--shard", shard.as_str()]).collect();
        sweep(&a, &d.join(format!("s{k}")));
    }
    let dir = |n: &str| d.join(n).to_str().unwrap().to_string();
    let (s0, s1, s2, merged) = (dir("s0"), dir("s1"), dir("s2"), dir("merged"));
    let o = nhsim(&["sweep-merge", &s2, &s0, &s1, "--out", &merged]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_same_files(&d.join("whole"), &d.join("merged"));
    assert_eq!(rows(&d.join("s1")).1.len(), 3, "shard 1/3 of 8 runs is runs 2..5");
    assert_eq!(rows(&d.join("s1")).1[0][0], "2");
    let s = summary(&d.join("merged"));
    assert_eq!((s["runs"].as_u64(), s["complete"].as_bool(), s["shard"].is_null()), (Some(8), Some(true), true));
    // A missing shard, a shard given twice, or a shard of another sweep is refused.
    let missing = nhsim(&["sweep-merge", &s0, &s2, "--out", &dir("m2")]);
    assert_eq!(missing.status.code(), Some(2));
    assert!(stderr(&missing).contains("shard 1/3 is missing"), "{}", stderr(&missing));
    let twice = nhsim(&["sweep-merge", &s0, &s1, &s1, &s2, "--out", &dir("m3")]);
    assert_eq!(twice.status.code(), Some(2), "{}", stderr(&twice));
    let other: Vec<&str> = FAST.iter().copied().chain(["--vary", "initial_state.1=-1:1:5", "--shard", "1/3"]).collect();
    sweep(&other, &d.join("x1"));
    let mixed = nhsim(&["sweep-merge", &s0, &dir("x1"), &s2, "--out", &dir("m4")]);
    assert_eq!(mixed.status.code(), Some(2));
    assert!(stderr(&mixed).contains("another sweep"), "{}", stderr(&mixed));
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn the_ch4_smooth_basin_agrees_cell_by_cell_with_single_runs() {
    let d = tmp("basin");
    let out = d.join("basin");
    sweep(
        &["ch4_smooth", "--duration", "10", "--vary", "initial_state.1=-1:1:4", "--vary", "initial_state.2=0.5:1.5:3"],
        &out,
    );
    let (header, r) = rows(&out);
    assert_eq!(r.len(), 12);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name}"));
    for row in &r {
        let (x2, x3) = (&row[1], &row[2]);
        let o = nhsim(&[
            "run",
            "ch4_smooth",
            "--duration",
            "10",
            "--set",
            &format!("initial_state.1={x2}"),
            "--set",
            &format!("initial_state.2={x3}"),
            "--json",
            "-",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        // serde_json's parser may be an ulp off (no `float_roundtrip`): compare the texts.
        let raw = raw_scalars(&String::from_utf8(o.stdout).unwrap());
        for column in [
            "settling_time_2pct",
            "settling_time_5pct",
            "cost.J",
            "peak_u2",
            "final_state.2",
            "norm_at.1.norm",
            "steps",
            "model_difference_l2",
        ] {
            let expected = if raw[column] == "null" { "" } else { raw[column].as_str() };
            assert_eq!(row[col(column)], expected, "cell ({x2}, {x3}), {column}");
        }
        assert_eq!(row[col("error")], "");
    }
    std::fs::remove_dir_all(&d).unwrap();
}

/// Every scalar of a JSON text by its dotted path (`cost.J`, `norm_at.1.norm`), as written.
fn raw_scalars(text: &str) -> std::collections::HashMap<String, String> {
    fn value(c: &[char], i: &mut usize, path: String, out: &mut std::collections::HashMap<String, String>) {
        let skip = |i: &mut usize| {
            while *i < c.len() && (c[*i].is_whitespace() || c[*i] == ',' || c[*i] == ':') {
                *i += 1;
            }
        };
        skip(i);
        let join = |k: &str| if path.is_empty() { k.to_string() } else { format!("{path}.{k}") };
        match c[*i] {
            '{' => {
                *i += 1;
                loop {
                    skip(i);
                    if c[*i] == '}' {
                        *i += 1;
                        return;
                    }
                    let start = *i + 1;
                    *i = start + c[start..].iter().position(|&x| x == '"').unwrap();
                    let key: String = c[start..*i].iter().collect();
                    *i += 1;
                    value(c, i, join(&key), out);
                }
            }
            '[' => {
                *i += 1;
                let mut k = 0;
                loop {
                    skip(i);
                    if c[*i] == ']' {
                        *i += 1;
                        return;
                    }
                    value(c, i, join(&k.to_string()), out);
                    k += 1;
                }
            }
            _ => {
                let start = *i;
                let quoted = c[*i] == '"';
                *i += 1;
                while *i < c.len() && if quoted { c[*i - 1] == '\\' || c[*i] != '"' } else { !",}]\n".contains(c[*i]) }
                {
                    *i += 1;
                }
                if quoted {
                    *i += 1;
                }
                out.insert(path, c[start..*i].iter().collect::<String>().trim().to_string());
            }
        }
    }
    let chars: Vec<char> = text.chars().collect();
    let mut out = std::collections::HashMap::new();
    value(&chars, &mut 0, String::new(), &mut out);
    out
}

#[test]
fn a_failed_run_is_a_row_with_its_reason() {
    let d = tmp("failed");
    let out = d.join("f");
    sweep(&with(&["--vary", "controller.beta=[0.5, 2.0, 0.25]", "--success", "cost.J < 1000"]), &out);
    let (header, r) = rows(&out);
    let err = header.iter().position(|h| h == "error").unwrap();
    let settle = header.iter().position(|h| h == "settling_time_2pct").unwrap();
    assert_eq!(r.len(), 3);
    assert_eq!((r[0][err].as_str(), r[2][err].as_str()), ("", ""));
    assert!(r[1][err].contains("--set controller.beta=2.0") && r[1][err].contains("beta"), "{}", r[1][err]);
    assert_eq!(r[1][settle], "", "a failed run has no results");
    let cost = header.iter().position(|h| h == "cost.J").unwrap();
    assert!(!r[0][cost].is_empty() && r[1][cost].is_empty());
    let s = summary(&out);
    assert_eq!((s["succeeded"].as_u64(), s["failed"].as_u64()), (Some(2), Some(1)));
    assert_eq!(s["failures"][0]["reason"].as_str(), Some(r[1][err].as_str()));
    assert_eq!(s["failures"][0]["runs"], serde_json::json!([1]));
    assert_eq!(s["success"]["count"].as_u64(), Some(2), "a failed run is no success");
    let stats = s["columns"].as_array().unwrap().iter().find(|c| c["column"] == "cost.J").unwrap();
    assert_eq!(stats["count"].as_u64(), Some(2));
    std::fs::remove_dir_all(&d).unwrap();
}

#[cfg(unix)]
#[test]
fn ctrl_c_leaves_valid_files_and_resume_finishes_the_sweep() {
    let d = tmp("resume");
    let args = with(&[
        "--vary",
        "initial_state.1=-1:1:30",
        "--vary",
        "initial_state.2=uniform(0.2,1)",
        "--runs",
        "60",
        "--seed",
        "55",
    ]);
    // 1,800 runs: enough that the sweep is still going when the interrupt arrives (600 could
    // all finish between the first flushed rows and the signal on a quick, idle machine).
    let part = d.join("part");
    let mut all: Vec<&str> = vec!["sweep"];
    all.extend(args.iter().copied());
    all.extend(["--threads", "1", "--out", part.to_str().unwrap()]);
    let child =
        Command::new(env!("CARGO_BIN_EXE_nhsim")).args(&all).current_dir(env!("CARGO_MANIFEST_DIR")).spawn().unwrap();
    // Interrupt once rows are streaming (the CSV's temporary has grown), not after a fixed
    // time: a fast build finishes the 600 runs in well under a second.
    let started = std::time::Instant::now();
    let streaming = || {
        std::fs::read_dir(&part).into_iter().flatten().flatten().any(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            name.starts_with('.') && name.contains("runs.csv") && e.metadata().is_ok_and(|m| m.len() > 0)
        })
    };
    while !streaming() && started.elapsed() < std::time::Duration::from_millis(1500) {
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "the first SIGINT finishes and exits 130");
    let s = summary(&part);
    let done = s["runs"].as_u64().unwrap() as usize;
    assert_eq!(s["complete"].as_bool(), Some(false));
    assert!(done < 1800, "{done}");
    assert_eq!(rows(&part).1.len(), done, "the CSV holds the rows the summary counts");
    let leftovers: Vec<_> = std::fs::read_dir(&part)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .filter(|n| n.to_string_lossy().starts_with('.'))
        .collect();
    assert!(leftovers.is_empty(), "no temporaries: {leftovers:?}");
    #[cfg(feature = "parquet")]
    assert_eq!(parquet_rows(&part.join("runs.parquet")), done);
    // Without --resume the directory is not overwritten.
    let again = nhsim(&[&all[..all.len() - 4], &["--out", part.to_str().unwrap()]].concat());
    assert_eq!(again.status.code(), Some(2));
    assert!(stderr(&again).contains("--resume"), "{}", stderr(&again));
    let resumed: Vec<&str> = args.iter().copied().chain(["--resume"]).collect();
    sweep(&resumed, &part);
    sweep(&args, &d.join("whole"));
    assert_same_files(&part, &d.join("whole"));
    // Resuming another sweep is refused.
    let other: Vec<&str> = args.iter().map(|a| if *a == "55" { "56" } else { a }).chain(["--resume"]).collect();
    let mut o_args = vec!["sweep"];
    o_args.extend(other);
    o_args.extend(["--out", part.to_str().unwrap()]);
    let o = nhsim(&o_args);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("seed"), "{}", stderr(&o));
    std::fs::remove_dir_all(&d).unwrap();
}

#[cfg(feature = "parquet")]
fn parquet_rows(path: &Path) -> usize {
    let file = std::fs::File::open(path).unwrap();
    let reader = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(file).unwrap().build().unwrap();
    reader.map(|b| b.unwrap().num_rows()).sum()
}

#[cfg(feature = "parquet")]
#[test]
fn the_parquet_holds_the_csv_rows_typed() {
    use arrow_array::{Array, Float64Array, StringArray, UInt64Array};
    let d = tmp("parquet");
    let out = d.join("p");
    sweep(&with(&["--vary", "controller.beta=[0.5, 2.0]"]), &out);
    let (header, r) = rows(&out);
    let file = std::fs::File::open(out.join("runs.parquet")).unwrap();
    let batches: Vec<_> = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(file)
        .unwrap()
        .build()
        .unwrap()
        .map(|b| b.unwrap())
        .collect();
    assert_eq!(batches.len(), 1);
    let b = &batches[0];
    assert_eq!(b.num_rows(), 2);
    let names: Vec<String> = b.schema().fields().iter().map(|f| f.name().clone()).collect();
    assert_eq!(names, header);
    let run = b.column(0).as_any().downcast_ref::<UInt64Array>().unwrap();
    assert_eq!((run.value(0), run.value(1)), (0, 1));
    let err = b.column(2).as_any().downcast_ref::<StringArray>().unwrap();
    assert!(err.is_null(0) && err.value(1) == r[1][2]);
    let c = header.iter().position(|h| h == "cost.J").unwrap();
    let j = b.column(c).as_any().downcast_ref::<Float64Array>().unwrap();
    assert_eq!(j.value(0).to_string(), r[0][c].parse::<f64>().unwrap().to_string());
    assert!(j.is_null(1), "a failed run's results are null");
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn emit_slurm_writes_the_array_and_the_merge_job_and_runs_nothing() {
    let d = tmp("slurm");
    let out = d.join("s");
    let o = sweep(&with(&["--vary", "initial_state.1=-1:1:8", "--emit-slurm", "4", "--sbatch=--time=00:10:00"]), &out);
    let shards = std::fs::read_to_string(out.join("slurm/shards.sbatch")).unwrap();
    assert!(shards.contains("#SBATCH --array=0-3\n") && shards.contains("#SBATCH --time=00:10:00\n"), "{shards}");
    assert!(
        shards.contains("'initial_state.1=-1:1:8'") && shards.contains("--shard \"${SLURM_ARRAY_TASK_ID}/4\""),
        "{shards}"
    );
    let merge = std::fs::read_to_string(out.join("slurm/merge.sbatch")).unwrap();
    assert!(merge.contains("sweep-merge") && merge.contains("shards/3'"), "{merge}");
    assert!(out.join("slurm/submit.sh").exists() && out.join("slurm/logs").is_dir());
    assert!(!out.join("runs.csv").exists(), "nothing is run");
    assert!(stderr(&o).contains("submit with"), "{}", stderr(&o));
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn bad_input_exits_2_naming_the_argument() {
    let d = tmp("bad");
    let out = d.join("o");
    let out = out.to_str().unwrap();
    for (args, says) in [
        (vec!["--vary", "controller.nope=0:1:3"], "--vary controller.nope=0:1:3: `controller.nope` cannot be set"),
        (vec!["--vary", "initial_state.7=0:1:3"], "--vary initial_state.7=0:1:3:"),
        (vec!["--vary", "initial_state.1=1:0:3"], "--vary initial_state.1=1:0:3: START = 1 > STOP = 0"),
        (vec!["--vary", "initial_state.1=0:1:0"], "--vary initial_state.1=0:1:0: COUNT = 0"),
        (vec!["--vary", "initial_state.1=cauchy(0,1)"], "--vary initial_state.1=cauchy(0,1): unknown distribution"),
        (vec!["--vary", "initial_state.1=0:1:3", "--shard", "3/3"], "--shard 3/3: K = 3 >= N = 3"),
        (
            vec!["--vary", "initial_state.1=0:1:3", "--success", "settle < 3"],
            "--success settle < 3: no column `settle`",
        ),
        (vec!["--vary", "initial_state.1=0:1:1001", "--vary", "initial_state.2=0:1:1000"], "at most 1000000"),
        (vec!["--vary", "initial_state.1=0:1:3", "--runs", "4"], "--runs 4:"),
        (vec!["--vary", "initial_state.1=0:1:3", "--threads", "0"], "--threads 0:"),
        (vec!["--vary", "initial_state.1=0:1:3", "--plot", "nope"], "--plot nope:"),
    ] {
        let mut all = vec!["sweep", "ch4_smooth"];
        all.extend(args.iter().copied());
        all.extend(["--out", out]);
        let o = nhsim(&all);
        assert_eq!(o.status.code(), Some(2), "{all:?}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.starts_with("nhsim: ") && e.contains(says) && e.lines().count() == 1, "{all:?}: {e}");
    }
    assert!(!d.join("o").join("runs.csv").exists());
    let o = nhsim(&["sweep-merge", d.to_str().unwrap(), "--out", out]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("holds no sweep"));
    std::fs::remove_dir_all(&d).unwrap();
}

#[cfg(feature = "app")]
#[test]
fn plot_writes_a_heatmap_over_two_axes_and_a_histogram_over_samples() {
    let d = tmp("plot");
    let grid = d.join("grid");
    let o = sweep(
        &with(&["--vary", "initial_state.1=-1:1:3", "--vary", "initial_state.2=0.5:1.5:3", "--plot", "cost.J"]),
        &grid,
    );
    assert!(stderr(&o).contains("plot_cost.J.png"), "{}", stderr(&o));
    let img = image::open(grid.join("plot_cost.J.png")).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (1280, 960));
    // Nine cells of nine colours on the viridis scale (purple to yellow), not one flat colour.
    let mut colours = std::collections::HashSet::new();
    for p in img.pixels() {
        let [r, g, b] = p.0;
        if g > 0 && b > 30 && !(r == g && g == b) && !(r > 240 && g > 240 && b > 240) {
            colours.insert((r / 8, g / 8, b / 8));
        }
    }
    assert!(colours.len() >= 6, "{} colours", colours.len());
    let mc = d.join("mc");
    sweep(&with(&["--vary", "initial_state.2=uniform(0.5,1.5)", "--runs", "30", "--plot", "peak_u2"]), &mc);
    assert_eq!(image::open(mc.join("plot_peak_u2.png")).unwrap().width(), 1280);
    std::fs::remove_dir_all(&d).unwrap();
}
