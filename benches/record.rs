//! Recording speed: 120 frames at 1280×720 written as real PNG files, without and with `--ui`.
//!
//! Records `scenes/ch3_parallel_parking.toml` when it exists (otherwise a built-in unicycle
//! circle) into a temporary directory and prints the median frames per second:
//! `record 1280x720: N fps (no ui), M fps (ui)`.

use std::path::Path;
use std::sync::Mutex;
use std::time::Duration;

use criterion::{Criterion, SamplingMode};
use glam::DVec3;
use nhsim::output::record::{record_scenario, RecordOptions};
use nhsim::render::Gpu;
use nhsim::sim::draw::{palette, yaw, DrawList, Glyph, GlyphKind, Polyline, Surface};
use nhsim::sim::params::{ParamMeta, ParamVisitor, Tunable};
use nhsim::sim::run::Run;
use nhsim::sim::scenario::{PlotSpec, Quantity, Scenario};
use nhsim::sim::SimError;

/// Frames per timed recording: 4 s of the scene at 30 fps, so that the per-recording set-up
/// (painter, warm-up passes, shader compilation) weighs as little as in a real recording.
const FRAMES: usize = 120;
const SCENE: &str = "scenes/ch3_parallel_parking.toml";

/// Frames per second of every timed iteration, per configuration.
static FPS: Mutex<Vec<(bool, f64)>> = Mutex::new(Vec::new());

/// The scenario to record and its path (for the picker with `--ui`).
fn scenario() -> (Box<dyn Scenario>, Option<nhsim::scene::SceneSource>) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(SCENE);
    if path.exists() {
        match nhsim::scene::load_file(&path, &[]) {
            Ok(s) => return (s.scenario, Some(nhsim::scene::SceneSource::File(path))),
            Err(e) => eprintln!("cannot load {}: {e}; using the built-in circle", path.display()),
        }
    } else {
        eprintln!("{} not found; using the built-in circle", path.display());
    }
    (Box::new(Circle::default()), None)
}

fn bench(c: &mut Criterion) {
    let gpu = match Gpu::headless() {
        Ok(g) => g,
        Err(e) => {
            eprintln!("record bench skipped: {e}");
            return;
        }
    };
    let (mut sc, path) = scenario();
    if let Err(e) = sc.simulate() {
        eprintln!("record bench skipped: simulation failed: {e}");
        return;
    }
    let out = std::env::temp_dir().join(format!("nhsim-bench-record-{}", std::process::id()));
    let mut group = c.benchmark_group("record_1280x720_120_frames");
    group.sampling_mode(SamplingMode::Flat).sample_size(10).warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(10));
    for ui in [false, true] {
        let opts = RecordOptions {
            out_dir: out.clone(),
            fps: 30.0,
            frames: Some(FRAMES),
            width: 1280,
            height: 720,
            ui,
            ..Default::default()
        };
        group.bench_function(if ui { "ui" } else { "no_ui" }, |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                for _ in 0..iters {
                    let start = std::time::Instant::now();
                    match record_scenario(&gpu, sc.as_mut(), None, path.clone(), &opts) {
                        Ok(s) => {
                            if let Ok(mut v) = FPS.lock() {
                                v.push((ui, s.fps));
                            }
                        }
                        Err(e) => eprintln!("record failed: {e}"),
                    }
                    total += start.elapsed();
                }
                total
            })
        });
    }
    group.finish();
    let _ = std::fs::remove_dir_all(&out);
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

fn main() {
    let mut c = Criterion::default().configure_from_args();
    bench(&mut c);
    c.final_summary();
    let all = FPS.lock().map(|v| v.clone()).unwrap_or_default();
    let pick = |ui: bool| median(all.iter().filter(|(u, _)| *u == ui).map(|(_, f)| *f).collect());
    println!("record 1280x720: {:.1} fps (no ui), {:.1} fps (ui)", pick(false), pick(true));
}

// --- the fallback scenario: a unicycle driving a circle with a trail -------------------------

struct CircleParams {
    radius: f64,
    speed: f64,
}

impl Tunable for CircleParams {
    fn visit(&mut self, v: &mut dyn ParamVisitor) {
        v.real(ParamMeta::positive("radius", "m", 0.1, 50.0, "circle radius"), &mut self.radius);
        v.real(ParamMeta::positive("speed", "m/s", 0.0, 5.0, "forward speed"), &mut self.speed);
    }
}

struct Circle {
    p: CircleParams,
    run: Run,
}

impl Default for Circle {
    fn default() -> Self {
        Circle { p: CircleParams { radius: 3.0, speed: 2.0 }, run: Run::default() }
    }
}

impl Scenario for Circle {
    fn kind(&self) -> &'static str {
        "bench_circle"
    }
    fn title(&self) -> String {
        "Bench: unicycle on a circle".into()
    }
    fn params(&mut self) -> &mut dyn Tunable {
        &mut self.p
    }
    fn validate(&self) -> Result<(), SimError> {
        Ok(())
    }
    fn simulate_validated(&mut self) -> Result<(), SimError> {
        let mut run = Run::with_signals([("x", "state"), ("y", "state"), ("theta", "state")]);
        let w = self.p.speed / self.p.radius;
        let n = 2000;
        for i in 0..=n {
            let t = self.duration() * i as f64 / n as f64;
            let a = w * t;
            run.push(t, &[self.p.radius * a.sin(), self.p.radius * (1.0 - a.cos()), a]);
        }
        self.run = run;
        Ok(())
    }
    fn run(&self) -> &Run {
        &self.run
    }
    fn duration(&self) -> f64 {
        std::f64::consts::TAU * self.p.radius / self.p.speed.max(1e-3)
    }
    fn draw(&self, t: f64, out: &mut DrawList) {
        out.surfaces.push(Surface::Ground { center: [0.0, 3.0], half_extent: 10.0, spacing: 1.0 });
        let x = self.run.value_at("x", t).unwrap_or(0.0);
        let y = self.run.value_at("y", t).unwrap_or(0.0);
        let th = self.run.value_at("theta", t).unwrap_or(0.0);
        out.glyphs.push(Glyph {
            kind: GlyphKind::Car { wheelbase: 0.8, steer: 0.3 },
            p_in_world: DVec3::new(x, y, 0.0),
            world_from_body: yaw(th),
            color: palette::BLUE,
        });
        let i = self.run.index_at(t);
        let (xs, ys) = match (self.run.signal("x"), self.run.signal("y")) {
            (Some(a), Some(b)) => (&a.values[..=i], &b.values[..=i]),
            _ => (&[][..], &[][..]),
        };
        out.lines.push(Polyline {
            points: xs.iter().zip(ys).map(|(x, y)| DVec3::new(*x, *y, 0.01)).collect(),
            color: palette::ORANGE,
            width: 2.0,
            dashed: false,
        });
        out.focus = Some(DVec3::new(x, y, 0.0));
    }
    fn plots(&self) -> Vec<PlotSpec> {
        vec![PlotSpec::time("State", "m, rad", &["x", "y", "theta"])]
    }
    fn quantities(&self) -> Vec<Quantity> {
        vec![Quantity::new("radius [m]", self.p.radius)]
    }
    fn final_state(&self) -> Vec<f64> {
        Vec::new()
    }
    fn results(&self) -> nhsim::sim::scenario::Results {
        nhsim::sim::scenario::Results::Custom(serde_json::Map::new())
    }
}
