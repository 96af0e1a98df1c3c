//! The `sweep` and `sweep-merge` commands' arguments and what they do; `main.rs` only installs
//! the signal handler, prints the report and picks the exit code.

use std::path::PathBuf;

use super::directory::{run_into_dir, DirOptions};
use super::engine::{prepare, SweepSpec};
use super::plan::{Plan, Shard};
use super::slurm::SlurmJob;
use super::vary::Vary;
use super::SweepError;
use crate::output::claims::Claims;
use crate::output::interrupt::StopRequest;
use crate::scene::SceneSource;

/// `nhsim sweep`.
#[derive(Debug, Clone, clap::Args)]
pub struct SweepArgs {
    /// Scene file, or a scene name from scenes/ (e.g. ch4_smooth).
    pub scene: String,
    /// A varied scene value: PATH=START:STOP:COUNT, PATH=[v1,v2,...], PATH=normal(mu,sigma) or
    /// PATH=uniform(a,b) (repeat for a Cartesian grid).
    #[arg(long = "vary", value_name = "PATH=VALUES", required = true)]
    pub vary: Vec<String>,
    /// Monte-Carlo samples of the random --vary values per grid cell.
    #[arg(long, value_name = "N")]
    pub runs: Option<usize>,
    /// Seed of the random samples.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Output directory: runs.csv, runs.parquet, summary.json, sweep.json.
    #[arg(long)]
    pub out: PathBuf,
    /// Override a scene value for every run: PATH=VALUE.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
    /// Horizon of every run in seconds (same as --set sim.duration=S).
    #[arg(long)]
    pub duration: Option<f64>,
    /// Make only the K-th of N contiguous parts of the runs (0 <= K < N).
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// When a run counts as a success, e.g. "settling_time_2pct < 15" (the summary's rate).
    #[arg(long, value_name = "EXPR")]
    pub success: Option<String>,
    /// Continue the sweep --out holds (after Ctrl-C or a time limit).
    #[arg(long)]
    pub resume: bool,
    /// Write a Slurm job array of N shards and a dependent merge job into --out/slurm/ and stop.
    #[arg(long, value_name = "N")]
    pub emit_slurm: Option<usize>,
    /// An extra #SBATCH option for --emit-slurm (e.g. --sbatch=--partition=debug).
    #[arg(long = "sbatch", value_name = "OPTION", allow_hyphen_values = true)]
    pub sbatch: Vec<String>,
    /// A figure of a result column (or `success`) after the sweep: a heatmap over the first two
    /// grid axes, else a histogram over the runs (--out/plot_COLUMN.png; the caller draws it).
    #[arg(long = "plot", value_name = "COLUMN")]
    pub plot: Vec<String>,
}

/// `nhsim sweep-merge`.
#[derive(Debug, Clone, clap::Args)]
pub struct MergeArgs {
    /// The shard directories (each from `nhsim sweep --shard K/N`).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Where the merged sweep goes.
    #[arg(long)]
    pub out: PathBuf,
}

/// What a command did, for the one line on stderr.
#[derive(Debug, Clone)]
pub struct Report {
    /// The line.
    pub message: String,
    /// The signal that stopped it early (exit 128 + it).
    pub stopped: Option<i32>,
}

/// The `SweepSpec` the arguments describe.
pub fn spec_of(args: &SweepArgs) -> Result<SweepSpec, SweepError> {
    let mut set = args.set.clone();
    if let Some(d) = args.duration {
        if !(d.is_finite() && d > 0.0) {
            return Err(SweepError::arg("--duration", &d.to_string(), "expected a positive number of seconds"));
        }
        set.push(format!("sim.duration={d}"));
    }
    let axes = args.vary.iter().map(|a| Vary::parse(a)).collect::<Result<Vec<_>, _>>()?;
    let plan = Plan::new(axes, args.runs, args.seed)?;
    let shard = args.shard.as_deref().map(Shard::parse).transpose()?;
    let scene = SceneSource::resolve(&args.scene)?;
    Ok(SweepSpec { scene, set, plan, shard })
}

fn threads_of(args: &SweepArgs) -> Result<usize, SweepError> {
    match args.threads {
        Some(0) => Err(SweepError::arg("--threads", "0", "expected at least 1")),
        Some(t) if t > 1024 => Err(SweepError::arg("--threads", &t.to_string(), "expected at most 1024")),
        Some(t) => Ok(t),
        None => Ok(super::pool::available_threads()),
    }
}

/// `nhsim sweep`: runs the sweep into `--out` (or writes the Slurm scripts).
pub fn sweep(args: &SweepArgs, stop: &StopRequest, progress: bool) -> Result<Report, SweepError> {
    let spec = spec_of(args)?;
    let threads = threads_of(args)?;
    let mut claims = Claims::new();
    if let SceneSource::File(p) = &spec.scene {
        claims.input("the scene file", p);
    }
    for f in [super::CSV_FILE, super::PARQUET_FILE, super::SUMMARY_FILE, super::MANIFEST_FILE] {
        claims.output("--out", &args.out.join(f))?;
    }
    let prepared = prepare(spec)?;
    if let Some(n) = args.emit_slurm {
        return emit_slurm(args, n, prepared.spec.plan.total);
    }
    if let Some(s) = &args.success {
        super::Success::parse(s, &prepared.schema)?;
    }
    for metric in &args.plot {
        super::map::Metric::parse(metric, &prepared.schema, args.success.as_deref())?;
    }
    let opts =
        DirOptions { out: args.out.clone(), resume: args.resume, threads, success: args.success.clone(), progress };
    let outcome = run_into_dir(&prepared, &opts, stop)?;
    let s = &outcome.summary;
    let rate = s.success.as_ref().map(|r| format!(", success {:.1} %", 100.0 * r.rate)).unwrap_or_default();
    let mut message = format!(
        "{} of {} runs in {} ({} failed{rate}); {} made in {:.1} s on {threads} thread(s)",
        s.runs,
        s.header.expected,
        args.out.display(),
        s.failed,
        outcome.made,
        outcome.seconds
    );
    if outcome.stopped.is_some() {
        message += "; stopped early: --resume continues";
    }
    Ok(Report { message, stopped: outcome.stopped })
}

fn emit_slurm(args: &SweepArgs, shards: usize, total: usize) -> Result<Report, SweepError> {
    let abs = |p: &std::path::Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    let scene = match SceneSource::resolve(&args.scene)? {
        SceneSource::File(p) => abs(&p).display().to_string(),
        SceneSource::Shipped(s) => s.name.to_string(),
        // (`resolve` gives a file or a shipped scene; a scene held in memory has no path a job
        // on another node could read.)
        SceneSource::Text(t) => {
            return Err(SweepError::Arg {
                flag: "--emit-slurm",
                arg: t.name.clone(),
                message: "expected a scene file or a shipped scene's name".into(),
            })
        }
    };
    let mut sweep_args = vec![scene];
    for s in &args.set {
        sweep_args.extend(["--set".to_string(), s.clone()]);
    }
    if let Some(d) = args.duration {
        sweep_args.extend(["--duration".to_string(), d.to_string()]);
    }
    for v in &args.vary {
        sweep_args.extend(["--vary".to_string(), v.clone()]);
    }
    if let Some(r) = args.runs {
        sweep_args.extend(["--runs".to_string(), r.to_string()]);
    }
    sweep_args.extend(["--seed".to_string(), args.seed.to_string()]);
    if let Some(s) = &args.success {
        sweep_args.extend(["--success".to_string(), s.clone()]);
    }
    let nhsim = std::env::current_exe().map_err(|e| {
        SweepError::arg("--emit-slurm", &shards.to_string(), format!("cannot find the nhsim binary: {e}"))
    })?;
    let job = SlurmJob {
        nhsim,
        args: sweep_args,
        shards,
        dir: abs(&args.out),
        threads: args.threads,
        sbatch: args.sbatch.clone(),
    };
    let written = job.write()?;
    Ok(Report {
        message: format!(
            "wrote {} ({} runs in {shards} shards); submit with: bash {}",
            written.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", "),
            total,
            written[2].display()
        ),
        stopped: None,
    })
}

/// `nhsim sweep-merge`.
pub fn merge(args: &MergeArgs) -> Result<Report, SweepError> {
    let s = super::merge::merge(&args.dirs, &args.out)?;
    Ok(Report {
        message: format!(
            "merged {} shards: {} runs ({} failed) into {}",
            args.dirs.len(),
            s.runs,
            s.failed,
            args.out.display()
        ),
        stopped: None,
    })
}
