//! The `nhsim` command line: `view`, `record`, `run`, `figures`, `list`.
//!
//! Exit codes: 0 ok, 2 bad input (scene, flag, value), 1 any other failure. Every error is one
//! line on stderr.

use anyhow::Context;
use clap::{Parser, Subcommand};
use nhsim::output::claims::Claims;
use nhsim::output::interrupt::{self, Interruption};
use nhsim::output::OutputError;
use nhsim::scene::{self, LoadedScene, SceneError, SceneSource};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Interactive simulator and teaching tool for the control of nonholonomic systems.
#[derive(Debug, Parser)]
#[command(name = "nhsim", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Open the app on a scene.
    View {
        /// Scene file, or a scene name from scenes/ (e.g. ch2_lie_bracket).
        scene: String,
        /// Override a scene value: PATH=VALUE (TOML syntax), e.g. --set lie_bracket.epsilon=0.3.
        #[arg(long = "set", value_name = "PATH=VALUE")]
        set: Vec<String>,
    },
    /// Render a scene headless to PNG frames (DIR/frame_00000.png, ...).
    Record {
        /// Scene file or name.
        scene: String,
        /// Output directory (created when missing).
        #[arg(long)]
        out: PathBuf,
        /// Frames per second of scene time.
        #[arg(long, default_value_t = 30.0, allow_negative_numbers = true)]
        fps: f64,
        /// Seconds of scene time to record (default: the scene's horizon).
        #[arg(long, conflicts_with = "frames", allow_negative_numbers = true)]
        duration: Option<f64>,
        /// Number of frames to record.
        #[arg(long, allow_negative_numbers = true)]
        frames: Option<usize>,
        /// Frame size WIDTHxHEIGHT.
        #[arg(long, default_value = "1280x720", value_parser = parse_size)]
        size: (u32, u32),
        /// Include the egui panels in the frames.
        #[arg(long)]
        ui: bool,
        /// Override a scene value: PATH=VALUE.
        #[arg(long = "set", value_name = "PATH=VALUE")]
        set: Vec<String>,
    },
    /// Simulate a scene without rendering; print a summary, write CSV and JSON.
    Run {
        /// Scene file or name.
        scene: String,
        /// Horizon in seconds (same as --set sim.duration=S).
        #[arg(long, allow_negative_numbers = true)]
        duration: Option<f64>,
        /// Write the time series as CSV ("-" for stdout).
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Write the results as JSON ("-" for stdout).
        #[arg(long)]
        json: Option<PathBuf>,
        /// Override a scene value: PATH=VALUE.
        #[arg(long = "set", value_name = "PATH=VALUE")]
        set: Vec<String>,
        /// Check the travelled path against the obstacles with parry3d-f64, independently of the
        /// planner, and report it under "verify" (chapter-6 missions, chapter-7 formations).
        #[arg(long)]
        verify: bool,
    },
    /// Render the dissertation's figures headless to PNG (DIR/fig4_1.png, ...).
    Figures {
        /// Output directory (created when missing).
        #[arg(long)]
        out: PathBuf,
        /// Directory of the scene files the figures use (default: scenes/).
        #[arg(long)]
        scenes: Option<PathBuf>,
        /// Figure size WIDTHxHEIGHT.
        #[arg(long, default_value = "1600x1000", value_parser = parse_size)]
        size: (u32, u32),
    },
    /// List the scenes shipped in scenes/.
    List,
}

/// A failure with its exit code.
enum Failure {
    /// Bad input: exit 2.
    Input(String),
    /// Anything else: exit 1.
    Other(String),
}

impl From<SceneError> for Failure {
    fn from(e: SceneError) -> Self {
        Failure::Input(e.to_string())
    }
}

impl From<anyhow::Error> for Failure {
    fn from(e: anyhow::Error) -> Self {
        Failure::Other(format!("{e:#}"))
    }
}

/// Bad input (exit 2) or another failure (exit 1), as the output error says.
fn output_failure(e: OutputError) -> Failure {
    if e.is_bad_input() {
        Failure::Input(e.to_string())
    } else {
        Failure::Other(e.to_string())
    }
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(|| format!("expected WIDTHxHEIGHT, e.g. 1280x720, got `{s}`"))?;
    let parse = |v: &str| v.trim().parse::<u32>().ok().filter(|n| (16..=8192).contains(n));
    match (parse(w), parse(h)) {
        (Some(w), Some(h)) => Ok((w, h)),
        _ => Err(format!("expected WIDTHxHEIGHT with each side in 16..=8192, got `{s}`")),
    }
}

/// Logs to stderr through `env_logger`: nhsim's own warnings by default; `RUST_LOG` as usual
/// (`RUST_LOG=wgpu=warn,naga=warn` shows the graphics stack's, `RUST_LOG=nhsim=info` nhsim's
/// information); `NHSIM_TIMING=1` adds the start-up timing lines (`nhsim::timing`).
fn init_logging() {
    let mut filter = std::env::var("RUST_LOG").unwrap_or_else(|_| "nhsim=warn".to_string());
    if std::env::var_os("NHSIM_TIMING").is_some_and(|v| v != "0") {
        filter.push_str(",nhsim::timing=info");
    }
    env_logger::Builder::new().parse_filters(&filter).format_timestamp(None).init();
}

/// Writes one line to stderr. A closed or full stderr is ignored (`eprintln!` would panic).
macro_rules! say {
    ($($arg:tt)*) => {{
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

/// A clap error as the one line nhsim's errors are: the message (its lines joined), then the
/// usage hint.
fn clap_error_line(e: &clap::Error) -> String {
    let text = e.render().to_string();
    let mut lines = text.lines().map(str::trim);
    let message: Vec<&str> = lines.by_ref().take_while(|l| !l.is_empty()).collect();
    let message = message.join(" ");
    let message = message.strip_prefix("error: ").unwrap_or(&message).to_string();
    match text.lines().map(str::trim).find_map(|l| l.strip_prefix("Usage: ")) {
        Some(usage) => format!("{message} (usage: {usage}; see --help)"),
        None => message,
    }
}

fn main() -> ExitCode {
    init_logging();
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) if e.use_stderr() => {
            say!("nhsim: {}", clap_error_line(&e));
            return ExitCode::from(2);
        }
        Err(e) => {
            // --help and --version: clap's own text on stdout.
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
    };
    match dispatch(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Input(m)) => {
            say!("nhsim: {m}");
            ExitCode::from(2)
        }
        Err(Failure::Other(m)) => {
            say!("nhsim: {m}");
            ExitCode::from(1)
        }
    }
}

fn load(source: &SceneSource, set: &[String]) -> Result<LoadedScene, Failure> {
    Ok(source.load(set)?)
}

/// Claims the scene file (when it is one) as an input no output may replace.
fn claim_scene(claims: &mut Claims, source: &SceneSource) {
    if let SceneSource::File(p) = source {
        claims.input("the scene file", p);
    }
}

fn positive(name: &str, v: f64) -> Result<f64, Failure> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(Failure::Input(format!("--{name}: expected a positive number, got {v}")))
    }
}

fn dispatch(cli: Cli) -> Result<(), Failure> {
    match cli.command {
        None => open_app(None, Vec::new()),
        Some(Command::View { scene, set }) => {
            let source = SceneSource::resolve(&scene)?;
            // Validate before opening a window, so that bad input is exit 2 with a message.
            source.load(&set)?;
            open_app(Some(source), set)
        }
        Some(Command::List) => {
            let mut text = String::new();
            for s in scene::SHIPPED {
                text += &format!("{:<30} {}\n", s.name, scene::shipped::title_of(s));
            }
            write_output(Path::new("-"), text.as_bytes())
        }
        Some(Command::Run { scene, duration, csv, json, mut set, verify }) => {
            if let Some(d) = duration {
                set.push(format!("sim.duration={}", positive("duration", d)?));
            }
            let source = SceneSource::resolve(&scene)?;
            let mut claims = Claims::new();
            claim_scene(&mut claims, &source);
            for (flag, path) in [("--csv", &csv), ("--json", &json)] {
                if let Some(p) = path {
                    claims.output(flag, p).map_err(output_failure)?;
                }
            }
            stop_cleanly_on_signals()?;
            let loaded = load(&source, &set)?;
            let verification = if verify {
                match loaded.scenario.verify() {
                    None => {
                        return Err(Failure::Input(format!(
                            "--verify: scene {} ({}) has no independent check; the chapter-6 missions and chapter-7 formations have one",
                            loaded.name,
                            loaded.scenario.kind()
                        )))
                    }
                    Some(r) => Some(r.map_err(|e| Failure::Other(format!("--verify: {e}")))?),
                }
            } else {
                None
            };
            run_outputs(&loaded, csv.as_deref(), json.as_deref(), verification.as_ref())
        }
        Some(Command::Figures { out, scenes, size }) => {
            stop_cleanly_on_signals()?;
            figures(out, scenes, size)
        }
        Some(Command::Record { scene, out, fps, duration, frames, size, ui, set }) => {
            positive("fps", fps)?;
            if let Some(d) = duration {
                positive("duration", d)?;
            }
            if frames == Some(0) {
                return Err(Failure::Input("--frames: expected at least 1".into()));
            }
            let source = SceneSource::resolve(&scene)?;
            let mut claims = Claims::new();
            claim_scene(&mut claims, &source);
            claims.output("--out", &out.join("scene.toml")).map_err(output_failure)?;
            stop_cleanly_on_signals()?;
            let mut loaded = load(&source, &set)?;
            record(&mut loaded, out, fps, duration, frames, size, ui)
        }
    }
}

/// The `run --json` object: scenario, duration, steps, final_state, then the scenario's results.
pub fn summary_json(loaded: &LoadedScene) -> serde_json::Value {
    let sc = &loaded.scenario;
    let mut m = serde_json::Map::new();
    m.insert("scenario".into(), serde_json::json!(sc.kind()));
    m.insert("scene".into(), serde_json::json!(loaded.name));
    m.insert("duration".into(), serde_json::json!(sc.duration()));
    m.insert("steps".into(), serde_json::json!(sc.run().len().saturating_sub(1)));
    m.insert("final_state".into(), serde_json::json!(sc.final_state()));
    for (k, v) in sc.results().to_json_map() {
        m.insert(k, v);
    }
    serde_json::Value::Object(m)
}

/// SIGINT, SIGTERM and SIGHUP remove the unfinished outputs and exit 128 + the signal, with one
/// line on stderr.
fn stop_cleanly_on_signals() -> Result<(), Failure> {
    interrupt::exit_on_signals(|i: &Interruption| {
        let removed: Vec<String> = i.removed.iter().map(|p| p.display().to_string()).collect();
        if removed.is_empty() {
            say!("nhsim: stopped by {}", i.name);
        } else {
            say!("nhsim: stopped by {}; removed the unfinished {}", i.name, removed.join(", "));
        }
    })
    .map_err(|e| Failure::Other(format!("cannot install the signal handlers: {e}")))
}

fn run_outputs(
    loaded: &LoadedScene,
    csv: Option<&Path>,
    json: Option<&Path>,
    verification: Option<&nhsim::sim::scenario::Verification>,
) -> Result<(), Failure> {
    let sc = &loaded.scenario;
    if let Some(path) = csv {
        write_csv(sc.run(), path)?;
    }
    let mut summary = summary_json(loaded);
    if let (Some(v), serde_json::Value::Object(m)) = (verification, &mut summary) {
        m.insert("verify".into(), serde_json::json!(v));
    }
    if let Some(path) = json {
        let mut text = serde_json::to_vec_pretty(&summary).context("formatting JSON")?;
        text.push(b'\n');
        write_output(path, &text)?;
    }
    if csv.is_none() && json.is_none() {
        let mut text = format!("{} — {}\n", loaded.name, sc.title());
        text += &format!("  steps {}  duration {} s\n", sc.run().len().saturating_sub(1), sc.duration());
        for q in sc.quantities() {
            text += &format!("  {}: {}\n", q.name, q.value);
        }
        if let Some(v) = verification {
            text += &format!(
                "  verify ({}): {} of {} samples not clear, min distance {:.3} m\n",
                v.checker, v.not_clear, v.samples, v.min_distance
            );
        }
        write_output(Path::new("-"), text.as_bytes())?;
    }
    Ok(())
}

/// Streams the run's CSV to `path` (whole or not at all, as [`write_output`]) or to stdout for
/// "-", without holding the text in memory.
fn write_csv(run: &nhsim::sim::run::Run, path: &Path) -> Result<(), Failure> {
    let io_error = |e: csv::Error| match e.into_kind() {
        csv::ErrorKind::Io(e) => e,
        other => std::io::Error::other(format!("{other:?}")),
    };
    if path == Path::new("-") {
        let out = std::io::BufWriter::with_capacity(1 << 20, std::io::stdout().lock());
        return match run.write_csv(out).map_err(io_error) {
            Ok(()) => Ok(()),
            Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
            Err(e) => Err(Failure::Other(format!("writing to stdout: {e}"))),
        };
    }
    let mut file = nhsim::output::atomic::OutputFile::create(path).map_err(output_failure)?;
    run.write_csv(&mut file).map_err(|e| output_failure(file.error(io_error(e))))?;
    file.commit().map_err(output_failure)
}

/// Writes `bytes` to `path` whole or not at all (see `nhsim::output::atomic`), or to stdout
/// for "-".
fn write_output(path: &Path, bytes: &[u8]) -> Result<(), Failure> {
    if path == Path::new("-") {
        let mut out = std::io::stdout().lock();
        return match out.write_all(bytes).and_then(|()| out.flush()) {
            Ok(()) => Ok(()),
            // The reader has gone (`nhsim list | head -1`): nothing more to say to it.
            Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
            Err(e) => Err(Failure::Other(format!("writing to stdout: {e}"))),
        };
    }
    nhsim::output::atomic::write_file(path, bytes).map_err(output_failure)
}

#[cfg(feature = "app")]
fn open_app(scene: Option<SceneSource>, set: Vec<String>) -> Result<(), Failure> {
    if !nhsim::app::has_display() {
        return Err(Failure::Other(
            "no display found (DISPLAY and WAYLAND_DISPLAY are unset); record frames headless instead: \
             nhsim record ch3_parallel_parking --out frames"
                .into(),
        ));
    }
    nhsim::app::run_app(scene, set).map_err(|e| Failure::Other(e.to_string()))?;
    Ok(())
}

#[cfg(not(feature = "app"))]
fn open_app(_scene: Option<SceneSource>, _set: Vec<String>) -> Result<(), Failure> {
    Err(Failure::Other("this nhsim was built without the `app` feature; use `nhsim run`".into()))
}

#[cfg(feature = "app")]
fn record(
    loaded: &mut LoadedScene,
    out: PathBuf,
    fps: f64,
    duration: Option<f64>,
    frames: Option<usize>,
    size: (u32, u32),
    ui: bool,
) -> Result<(), Failure> {
    use std::io::IsTerminal;
    let opts = nhsim::output::record::RecordOptions {
        out_dir: out,
        fps,
        duration,
        frames,
        width: size.0,
        height: size.1,
        ui,
        progress: std::io::stderr().is_terminal(),
    };
    let plan = nhsim::output::record::plan(&opts, loaded.scenario.duration()).map_err(output_failure)?;
    say!(
        "nhsim: recording {} frames of {}x{} into {} (up to about {} of PNG)",
        plan.frames,
        opts.width,
        opts.height,
        opts.out_dir.display(),
        nhsim::output::human_bytes(plan.bytes as f64)
    );
    let s = nhsim::output::record::record(loaded, &opts).map_err(output_failure)?;
    say!("nhsim: wrote {} frames to {} ({:.1} frames/s)", s.frames, opts.out_dir.display(), s.fps);
    Ok(())
}

#[cfg(feature = "app")]
fn figures(out: PathBuf, scenes: Option<PathBuf>, size: (u32, u32)) -> Result<(), Failure> {
    let opts =
        nhsim::output::figures::FigureOptions { out_dir: out, scenes_dir: scenes, width: size.0, height: size.1 };
    let written = nhsim::output::figures::render_figures(&nhsim::output::figures::default_figures(), &opts)
        .map_err(output_failure)?;
    say!("nhsim: wrote {} figures to {}", written.len(), opts.out_dir.display());
    Ok(())
}

#[cfg(not(feature = "app"))]
fn figures(_out: PathBuf, _scenes: Option<PathBuf>, _size: (u32, u32)) -> Result<(), Failure> {
    Err(Failure::Other("this nhsim was built without the `app` feature; `figures` needs it".into()))
}

#[cfg(not(feature = "app"))]
fn record(
    _loaded: &mut LoadedScene,
    _out: PathBuf,
    _fps: f64,
    _duration: Option<f64>,
    _frames: Option<usize>,
    _size: (u32, u32),
    _ui: bool,
) -> Result<(), Failure> {
    Err(Failure::Other("this nhsim was built without the `app` feature; `record` needs it".into()))
}
