//! The `nhsim` command line: `view`, `record`, `run`, `figures`, `list`, `sweep`, `sweep-merge`,
//! `lessons`, `lesson`. A scene argument is a file, a shipped scene's name or a link
//! (`nhsim:#scene=…&set=…`, as the web page copies it).
//!
//! Exit codes: 0 ok, 2 bad input (scene, flag, value), 1 any other failure. Every error is one
//! line on stderr.

use anyhow::Context;
use clap::{Parser, Subcommand};
use nhsim::output::claims::Claims;
use nhsim::output::interrupt::{self, Interruption};
use nhsim::output::OutputError;
use nhsim::scene::link::Link;
use nhsim::scene::{self, LoadedScene, SceneError, SceneSource};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The app's mouse and keyboard controls, for `--help`.
const CONTROLS: &str = "\
App controls (nhsim, nhsim view, nhsim lesson view):
  mouse     left-drag: orbit · drag a white ring: move it (a start, a hill, a waypoint)
            right- or middle-drag: pan · wheel: zoom
  keys      Space: play / pause · ← →: step 1/30 s · Page Up / Page Down: previous / next
            flow leg or stage · T: top view · F: fit the whole run
            Ctrl + / Ctrl −: bigger / smaller UI (remembered) · Ctrl 0: normal size
  buttons   fit, top, ↺ parameters (the scene's values again), explain (the \"What you see\"
            panel), lessons… (predict, then check)";

/// Interactive simulator and teaching tool for the control of nonholonomic systems.
#[derive(Debug, Parser)]
#[command(name = "nhsim", version, about, long_about = None, after_help = CONTROLS)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Open the app on a scene.
    View {
        /// Scene file, a scene name from scenes/ (e.g. ch2_lie_bracket), or a link
        /// ('nhsim:#scene=ch4_smooth&set=controller.alpha=2', as the web page's "copy link" gives).
        #[arg(required_unless_present = "link")]
        scene: Option<String>,
        /// A link to open (the same as giving it as the scene).
        #[arg(long, conflicts_with = "scene")]
        link: Option<String>,
        /// Override a scene value: PATH=VALUE (TOML syntax), e.g. --set lie_bracket.epsilon=0.3.
        #[arg(long = "set", value_name = "PATH=VALUE")]
        set: Vec<String>,
    },
    /// Render a scene headless to PNG frames (DIR/frame_00000.png, ...), a GIF or an MP4.
    Record {
        /// Scene file, name or link ('nhsim:#scene=…').
        scene: String,
        /// Output directory of the PNG frames (created when missing).
        #[arg(long, required_unless_present_any = ["gif", "mp4"], conflicts_with_all = ["gif", "mp4"])]
        out: Option<PathBuf>,
        /// Write the frames as one looping animated GIF instead.
        #[arg(long, value_name = "FILE", conflicts_with = "mp4")]
        gif: Option<PathBuf>,
        /// Write the frames as one H.264 MP4 instead (needs ffmpeg on PATH).
        #[arg(long, value_name = "FILE")]
        mp4: Option<PathBuf>,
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
        /// Look straight down on the run (the app's "top" button, key T).
        #[arg(long)]
        top: bool,
        /// Override a scene value: PATH=VALUE.
        #[arg(long = "set", value_name = "PATH=VALUE")]
        set: Vec<String>,
    },
    /// Simulate a scene without rendering; print a summary, write CSV and JSON.
    Run {
        /// Scene file, name or link ('nhsim:#scene=…').
        #[arg(required_unless_present = "link")]
        scene: Option<String>,
        /// A link to run (the same as giving it as the scene): the run the web page shows.
        #[arg(long, conflicts_with = "scene")]
        link: Option<String>,
        /// Write the scene with every override applied as TOML (a file `nhsim run` reads back).
        #[arg(long, value_name = "PATH")]
        save_scene: Option<PathBuf>,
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
        /// planner, and report it under "verify" (chapter-6 missions, chapter-7 formations and search).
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
    /// Run a scene over a grid of values and Monte-Carlo samples (see docs/sweep.md).
    Sweep(nhsim::sweep::cli::SweepArgs),
    /// Merge the shard directories of one sweep into the whole sweep's files.
    SweepMerge(nhsim::sweep::cli::MergeArgs),
    /// List the lessons shipped in lessons/.
    Lessons,
    /// A lesson: `check` runs every step headless and prints each answer; `view` opens the app on it.
    Lesson {
        #[command(subcommand)]
        action: LessonAction,
    },
}

#[derive(Debug, Subcommand)]
enum LessonAction {
    /// Run every step of a lesson (all lessons without a name) and print each answer; exit 1 when
    /// a step's run does not show what the lesson expects.
    Check {
        /// The lesson's name (see `nhsim lessons`).
        name: Option<String>,
    },
    /// Open the app on the lesson's first step.
    View {
        /// The lesson's name.
        name: String,
    },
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

/// A lesson error: bad input (exit 2) or a failure (exit 1).
fn lesson_failure(e: nhsim::lesson::LessonError) -> Failure {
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

/// The scene a command names, a file, a shipped name or a link (`nhsim:#scene=…`) as its
/// argument or `--link`, and its overrides: the link's, then `--set`'s.
fn named_scene(
    scene: Option<String>,
    link: Option<String>,
    set: Vec<String>,
) -> Result<(SceneSource, Vec<String>), Failure> {
    let link = match (scene, link) {
        (_, Some(l)) => l,
        (Some(s), None) if !Path::new(&s).exists() && Link::looks_like_link(&s) => s,
        (Some(s), None) => return Ok((SceneSource::resolve(&s)?, set)),
        (None, None) => return Err(Failure::Input("expected a scene: a file, a shipped name or a link".into())),
    };
    let link = Link::parse(&link)?;
    let mut overrides = link.overrides.clone();
    overrides.extend(set);
    Ok((link.source()?, overrides))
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
        Some(Command::View { scene, link, set }) => {
            let (source, set) = named_scene(scene, link, set)?;
            // Validate before opening a window, so that bad input is exit 2 with a message.
            source.load(&set)?;
            open_app(Some(source), set)
        }
        Some(Command::List) => {
            let mut text = String::new();
            for s in scene::SHIPPED {
                text += &format!("{:<30} {}\n", s.name, scene::shipped::description_of(s));
            }
            write_output(Path::new("-"), text.as_bytes())
        }
        Some(Command::Lessons) => {
            let mut text = String::new();
            for s in nhsim::lesson::shipped::SHIPPED {
                let l = nhsim::lesson::shipped::load(s.name).map_err(lesson_failure)?;
                text += &format!("{:<20} chapter {}: {} ({} steps)\n", s.name, l.chapter, l.title, l.steps.len());
            }
            write_output(Path::new("-"), text.as_bytes())
        }
        Some(Command::Lesson { action: LessonAction::Check { name } }) => {
            let names: Vec<String> = match name {
                Some(n) => vec![n],
                None => nhsim::lesson::shipped::SHIPPED.iter().map(|s| s.name.to_string()).collect(),
            };
            let mut all = true;
            for n in names {
                let lesson = nhsim::lesson::shipped::load(&n).map_err(lesson_failure)?;
                let (text, ok) = nhsim::lesson::report(&n, &lesson).map_err(lesson_failure)?;
                write_output(Path::new("-"), text.as_bytes())?;
                all &= ok;
            }
            if all {
                Ok(())
            } else {
                Err(Failure::Other("a lesson's run does not show what the lesson expects".into()))
            }
        }
        Some(Command::Lesson { action: LessonAction::View { name } }) => {
            let lesson = nhsim::lesson::shipped::load(&name).map_err(lesson_failure)?;
            open_lesson(lesson)
        }
        Some(Command::Run { scene, link, save_scene, duration, csv, json, set, verify }) => {
            let (source, mut set) = named_scene(scene, link, set)?;
            if let Some(d) = duration {
                set.push(format!("sim.duration={}", positive("duration", d)?));
            }
            let mut claims = Claims::new();
            claim_scene(&mut claims, &source);
            for (flag, path) in [("--csv", &csv), ("--json", &json), ("--save-scene", &save_scene)] {
                if let Some(p) = path {
                    claims.output(flag, p).map_err(output_failure)?;
                }
            }
            stop_cleanly_on_signals()?;
            let start = web_time::Instant::now();
            let loaded = load(&source, &set)?;
            log::info!(target: "nhsim::timing", "{}: loaded and simulated in {:.6} s", loaded.name, start.elapsed().as_secs_f64());
            if let Some(p) = &save_scene {
                write_output(p, loaded.resolved.as_bytes())?;
            }
            if save_scene.is_some() && csv.is_none() && json.is_none() {
                return Ok(());
            }
            let verification = if verify {
                match loaded.scenario.verify() {
                    None => {
                        return Err(Failure::Input(format!(
                            "--verify: scene {} ({}) has no independent check; the chapter-6 missions and chapter-7 scenes have one",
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
        Some(Command::Sweep(args)) => sweep(&args),
        Some(Command::SweepMerge(args)) => {
            stop_cleanly_on_signals()?;
            let report = nhsim::sweep::cli::merge(&args).map_err(sweep_failure)?;
            say!("nhsim: {}", report.message);
            Ok(())
        }
        Some(Command::Record { scene, out, gif, mp4, fps, duration, frames, size, ui, top, set }) => {
            positive("fps", fps)?;
            if let Some(d) = duration {
                positive("duration", d)?;
            }
            if frames == Some(0) {
                return Err(Failure::Input("--frames: expected at least 1".into()));
            }
            let (source, set) = named_scene(Some(scene), None, set)?;
            let mut claims = Claims::new();
            claim_scene(&mut claims, &source);
            let target = match (out, gif, mp4) {
                (Some(dir), _, _) => {
                    claims.output("--out", &dir.join("scene.toml")).map_err(output_failure)?;
                    RecordTo::Frames(dir)
                }
                (None, Some(p), _) => {
                    claims.output("--gif", &p).map_err(output_failure)?;
                    RecordTo::Gif(p)
                }
                (None, None, Some(p)) => {
                    claims.output("--mp4", &p).map_err(output_failure)?;
                    RecordTo::Mp4(p)
                }
                (None, None, None) => {
                    return Err(Failure::Input("expected --out DIR, --gif FILE or --mp4 FILE".into()))
                }
            };
            stop_cleanly_on_signals()?;
            let mut loaded = load(&source, &set)?;
            record(&mut loaded, target, fps, duration, frames, size, (ui, top))
        }
    }
}

/// Bad input (exit 2) or another failure (exit 1), as the sweep error says.
fn sweep_failure(e: nhsim::sweep::SweepError) -> Failure {
    if e.is_bad_input() {
        Failure::Input(e.to_string())
    } else {
        Failure::Other(e.to_string())
    }
}

/// `nhsim sweep`: the first signal lets the runs in progress finish and commits what is done
/// (exit 128 + the signal); a second one stops at once.
fn sweep(args: &nhsim::sweep::cli::SweepArgs) -> Result<(), Failure> {
    use std::io::IsTerminal;
    let stop = interrupt::finish_on_signals(
        |name| say!("nhsim: {name}: finishing the runs in progress and writing what is done (again to stop at once)"),
        |i: &Interruption| say!("nhsim: stopped by {}; the sweep's files are as they were", i.name),
    )
    .map_err(|e| Failure::Other(format!("cannot install the signal handlers: {e}")))?;
    let report = nhsim::sweep::cli::sweep(args, &stop, std::io::stderr().is_terminal()).map_err(sweep_failure)?;
    say!("nhsim: {}", report.message);
    if let Some(signal) = report.stopped {
        std::process::exit(128 + signal);
    }
    if args.emit_slurm.is_none() {
        for metric in &args.plot {
            say!("nhsim: wrote {}", plot_sweep(&args.out, metric)?.display());
        }
    }
    Ok(())
}

#[cfg(feature = "app")]
fn plot_sweep(dir: &Path, metric: &str) -> Result<PathBuf, Failure> {
    nhsim::output::sweep_figure::plot_sweep(dir, metric).map_err(sweep_failure)
}

#[cfg(not(feature = "app"))]
fn plot_sweep(_dir: &Path, _metric: &str) -> Result<PathBuf, Failure> {
    Err(Failure::Other("this nhsim was built without the `app` feature; `sweep --plot` needs it".into()))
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
    let mut summary = loaded.summary_json();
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

#[cfg(feature = "app")]
fn open_lesson(lesson: nhsim::lesson::Lesson) -> Result<(), Failure> {
    if !nhsim::app::has_display() {
        return Err(Failure::Other(
            "no display found (DISPLAY and WAYLAND_DISPLAY are unset); check the lesson headless instead: \
             nhsim lesson check NAME"
                .into(),
        ));
    }
    nhsim::app::run_lesson(lesson).map_err(|e| Failure::Other(e.to_string()))
}

#[cfg(not(feature = "app"))]
fn open_lesson(_lesson: nhsim::lesson::Lesson) -> Result<(), Failure> {
    Err(Failure::Other("this nhsim was built without the `app` feature; use `nhsim lesson check`".into()))
}

#[cfg(not(feature = "app"))]
fn open_app(_scene: Option<SceneSource>, _set: Vec<String>) -> Result<(), Failure> {
    Err(Failure::Other("this nhsim was built without the `app` feature; use `nhsim run`".into()))
}

/// Where `record` writes.
#[cfg_attr(not(feature = "app"), allow(dead_code))]
enum RecordTo {
    /// PNG frames in this directory.
    Frames(PathBuf),
    /// One GIF.
    Gif(PathBuf),
    /// One MP4 (through ffmpeg).
    Mp4(PathBuf),
}

#[cfg(feature = "app")]
fn record(
    loaded: &mut LoadedScene,
    to: RecordTo,
    fps: f64,
    duration: Option<f64>,
    frames: Option<usize>,
    size: (u32, u32),
    (ui, top_view): (bool, bool),
) -> Result<(), Failure> {
    use nhsim::output::record::Video;
    use std::io::IsTerminal;
    let (out_dir, video) = match to {
        RecordTo::Frames(dir) => (dir, None),
        RecordTo::Gif(p) => (PathBuf::from("."), Some(Video::Gif(p))),
        RecordTo::Mp4(p) => {
            if !nhsim::output::record::ffmpeg_available() {
                return Err(Failure::Other(nhsim::output::record::NO_FFMPEG.into()));
            }
            (PathBuf::from("."), Some(Video::Mp4(p)))
        }
    };
    let opts = nhsim::output::record::RecordOptions {
        out_dir,
        fps,
        duration,
        frames,
        width: size.0,
        height: size.1,
        ui,
        progress: std::io::stderr().is_terminal(),
        top_view,
        lesson: None,
        video,
    };
    let plan = nhsim::output::record::plan(&opts, loaded.scenario.duration()).map_err(output_failure)?;
    let written_to = match &opts.video {
        Some(v) => v.path().display().to_string(),
        None => opts.out_dir.display().to_string(),
    };
    match &opts.video {
        None => say!(
            "nhsim: recording {} frames of {}x{} into {} (up to about {} of PNG)",
            plan.frames,
            opts.width,
            opts.height,
            written_to,
            nhsim::output::human_bytes(plan.bytes as f64)
        ),
        Some(_) => {
            say!("nhsim: recording {} frames of {}x{} into {}", plan.frames, opts.width, opts.height, written_to)
        }
    }
    let s = nhsim::output::record::record(loaded, &opts).map_err(output_failure)?;
    say!("nhsim: wrote {} frames to {} ({:.1} frames/s)", s.frames, written_to, s.fps);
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
    _to: RecordTo,
    _fps: f64,
    _duration: Option<f64>,
    _frames: Option<usize>,
    _size: (u32, u32),
    _ui: (bool, bool),
) -> Result<(), Failure> {
    Err(Failure::Other("this nhsim was built without the `app` feature; `record` needs it".into()))
}
