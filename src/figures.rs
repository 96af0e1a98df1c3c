//! Publication figures, rendered headless by nhsim itself (`nhsim figures`).
//!
//! A figure is a grid of panels (a), (b), ... under a title; each panel is an egui_plot line
//! plot of named signals against time, with labelled axes and a legend inside it. Figures are
//! data ([`FigureSpec`]; the dissertation's are [`default_figures`]): every series names a scene
//! file, the `--set` overrides it is run with and a signal of its [`crate::sim::run::Run`].
//!
//! Rendering follows `record --ui`: the figure is laid out by egui with a light, white style,
//! tessellated and painted by [`crate::ui::paint::Painter`] into an offscreen `Rgba8Unorm`
//! texture on a headless [`Gpu`], read back and written as PNG under a temporary name, then
//! renamed into place. (A [`crate::render::Target`] is sRGB and not a copy destination, so the
//! figure keeps its own gamma-space texture, as the recorder's `--ui` frames do.)
//!
//! Every distinct (scene, overrides) is loaded and simulated once, and every signal is checked
//! before the GPU is touched: a missing signal is an error naming the figure, the panel and the
//! signal.
//!
//! **Map panels** (chapter 7, [`chapter_7_figures`]): a panel whose one series is
//! [`Series::map`] shows the scene's draw list at a time of its run instead of a time plot. The
//! list is rendered headless by the same [`Renderer`] into a [`Target`] (top-down camera fitted
//! and tightened to the run's box with [`Camera::top_down`]),
//! read back and shown as an image in the panel, so a map figure has the same title and caption
//! as the others.

use std::collections::HashMap;
use std::fs;
use std::path::{Path, PathBuf};

use egui_plot::{Corner, Legend, Line, Plot, PlotPoints};
use thiserror::Error;

use crate::render::{Camera, Gpu, RenderError, Renderer, Target, COLOR_FORMAT};
use crate::scene::{self, LoadedScene, SceneError};
use crate::sim::draw::DrawList;

/// The signal of a map series: `@map` draws the run at its end, `@map:F` at the fraction F of
/// the horizon (see [`Series::map`]).
pub const MAP_SIGNAL: &str = "@map";

/// The signal of a decision-plane series: `@plane:K` draws the scenario's diagram K (for the
/// chapter-6 missions, the (b4, c4) plane of plan K, Fig. 6.4; see [`Series::plane`]).
pub const PLANE_SIGNAL: &str = "@plane";

/// Default figure width in pixels.
pub const DEFAULT_WIDTH: u32 = 1600;
/// Default figure height in pixels.
pub const DEFAULT_HEIGHT: u32 = 1000;
/// Largest figure side accepted (pixels).
pub const MAX_SIDE: u32 = 8192;
/// Smallest figure side accepted (pixels).
pub const MIN_SIDE: u32 = 200;
/// Most points drawn per line (a figure is at most a few thousand pixels wide).
const MAX_POINTS: usize = 4000;
/// egui passes run before the painted one (fonts, plot bounds and layout settle).
const PASSES: usize = 4;
/// Texture format of the figure: gamma-space bytes, as [`crate::ui::paint::Painter`] paints.
const FIGURE_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// Line colours, in order: distinct on white and in grey print (the matplotlib "tab10" set).
pub const PALETTE: [egui::Color32; 8] = [
    egui::Color32::from_rgb(31, 119, 180),
    egui::Color32::from_rgb(214, 39, 40),
    egui::Color32::from_rgb(44, 160, 44),
    egui::Color32::from_rgb(255, 127, 14),
    egui::Color32::from_rgb(148, 103, 189),
    egui::Color32::from_rgb(140, 86, 75),
    egui::Color32::from_rgb(227, 119, 194),
    egui::Color32::from_rgb(23, 190, 207),
];

/// One line of a panel: a signal of a scene run with some overrides.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Scene file name, looked up in the scenes directory (`ch4_smooth.toml`).
    pub scene: String,
    /// `--set` overrides, e.g. `controller.u2="are"`.
    pub overrides: Vec<String>,
    /// Signal name in the run (`x1`, `sigma.u1`).
    pub signal: String,
    /// Legend entry.
    pub legend: String,
}

impl Series {
    /// A map panel's series: the scene's draw list at the fraction `at` (0..=1) of its horizon
    /// (1: the end, with the full trails), seen from above.
    pub fn map(scene: &str, overrides: &[&str], at: f64, legend: &str) -> Self {
        let signal = if at >= 1.0 { MAP_SIGNAL.to_string() } else { format!("{MAP_SIGNAL}:{at}") };
        Series::new(scene, overrides, &signal, legend)
    }

    /// For a map series, the fraction of the horizon it is drawn at; `None` for a time series
    /// (and for a malformed `@map:` suffix, which [`resolve`] reports).
    pub fn map_time(&self) -> Option<f64> {
        let rest = self.signal.strip_prefix(MAP_SIGNAL)?;
        if rest.is_empty() {
            return Some(1.0);
        }
        rest.strip_prefix(':')?.parse::<f64>().ok().filter(|f| (0.0..=1.0).contains(f))
    }

    fn is_map(&self) -> bool {
        self.signal.starts_with(MAP_SIGNAL)
    }

    /// A decision-plane series: the scene's diagram `k` (plan k + 1 of a chapter-6 mission).
    pub fn plane(scene: &str, overrides: &[&str], k: usize) -> Self {
        Series::new(scene, overrides, &format!("{PLANE_SIGNAL}:{k}"), "")
    }

    /// For a decision-plane series, the diagram's index; `None` otherwise (and for a malformed
    /// suffix, which [`resolve`] reports).
    pub fn plane_index(&self) -> Option<usize> {
        self.signal.strip_prefix(PLANE_SIGNAL)?.strip_prefix(':')?.parse().ok()
    }

    fn is_plane(&self) -> bool {
        self.signal.starts_with(PLANE_SIGNAL)
    }

    /// A series from string slices.
    pub fn new(scene: &str, overrides: &[&str], signal: &str, legend: &str) -> Self {
        Series {
            scene: scene.to_string(),
            overrides: overrides.iter().map(|s| s.to_string()).collect(),
            signal: signal.to_string(),
            legend: legend.to_string(),
        }
    }
}

/// One panel of a figure: a time plot of its series.
#[derive(Debug, Clone, PartialEq)]
pub struct PanelSpec {
    /// Caption under the panel, after its letter: "(a) caption".
    pub caption: String,
    /// Label of the vertical axis (with unit).
    pub y_label: String,
    /// The lines, in legend order.
    pub series: Vec<Series>,
}

/// A figure: a title over a grid of panels, written to `file`.
#[derive(Debug, Clone, PartialEq)]
pub struct FigureSpec {
    /// File name in the output directory (`fig4_1.png`).
    pub file: String,
    /// Title above the panels.
    pub title: String,
    /// Panels, lettered (a), (b), ... in order; two per row, an odd last one spans the row.
    pub panels: Vec<PanelSpec>,
}

/// Where and how large to render.
#[derive(Debug, Clone, PartialEq)]
pub struct FigureOptions {
    /// Directory the PNGs are written to (created if missing).
    pub out_dir: PathBuf,
    /// Directory the series' scene files are looked up in.
    pub scenes_dir: PathBuf,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
}

impl Default for FigureOptions {
    fn default() -> Self {
        FigureOptions {
            out_dir: PathBuf::from("figures"),
            scenes_dir: scene::default_scene_dir(),
            width: DEFAULT_WIDTH,
            height: DEFAULT_HEIGHT,
        }
    }
}

/// What can go wrong making figures. [`FigureError::is_bad_input`] tells bad specs, scenes and
/// options (exit 2) from failures to render or write (exit 1).
#[derive(Debug, Error)]
pub enum FigureError {
    /// The options cannot be used.
    #[error("invalid figure options: {0}")]
    InvalidOptions(String),
    /// A spec is malformed (no panels, a panel without series).
    #[error("{figure}: {message}")]
    InvalidSpec {
        /// The figure's file.
        figure: String,
        /// What is wrong.
        message: String,
    },
    /// A series' scene could not be loaded or simulated.
    #[error("{figure}: scene {scene}: {source}")]
    Scene {
        /// The figure's file.
        figure: String,
        /// The scene file name as the spec gives it.
        scene: String,
        /// Why.
        source: Box<SceneError>,
    },
    /// A series names a signal its scene's run does not have.
    #[error("{figure}, panel {panel}: signal `{signal}` is not in the run of {scene} (it has: {available})")]
    MissingSignal {
        /// The figure's file.
        figure: String,
        /// The panel, as "(c) caption".
        panel: String,
        /// The missing signal.
        signal: String,
        /// The scene, with its overrides when it has some (`ch4_smooth.toml with --set ...`).
        scene: String,
        /// The signals the run has.
        available: String,
    },
    /// The output directory could not be created or written into.
    #[error("cannot create the output directory {}: {source}", path.display())]
    CreateDir {
        /// The directory.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// Writing a PNG failed.
    #[error("cannot write {}: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// PNG encoding failed.
    #[error("cannot encode {}: {message}", path.display())]
    Encode {
        /// The file.
        path: PathBuf,
        /// The encoder's message.
        message: String,
    },
    /// The GPU side failed (no adapter, readback).
    #[error(transparent)]
    Render(#[from] RenderError),
}

impl FigureError {
    /// True for errors in what the user gave (options, specs, scenes, signal names).
    pub fn is_bad_input(&self) -> bool {
        matches!(
            self,
            FigureError::InvalidOptions(_)
                | FigureError::InvalidSpec { .. }
                | FigureError::Scene { .. }
                | FigureError::MissingSignal { .. }
        )
    }
}

/// The dissertation's figures: chapters 4 and 5 (time plots), then chapter 7 (maps).
pub fn default_figures() -> Vec<FigureSpec> {
    let mut v = chapters_4_5_figures();
    v.extend(chapter_6_figures());
    v.extend(chapter_7_figures());
    v
}

/// Figs. 6.5–6.9 (the missions of section 6.3) and 6.11 (tracking on the NPS AUV II, section
/// 6.4.3): the travelled path over the hills seen from above, and time plots.
pub fn chapter_6_figures() -> Vec<FigureSpec> {
    let single = "ch6_auv_single_obstacle.toml";
    let multi = "ch6_auv_multi_obstacle.toml";
    let tracking = "ch6_auv_tracking.toml";
    let panel = |caption: &str, y_label: &str, series: Vec<Series>| PanelSpec {
        caption: caption.to_string(),
        y_label: y_label.to_string(),
        series,
    };
    let lines = |scene: &str, names: &[(&str, &str)]| -> Vec<Series> {
        names.iter().map(|(sig, legend)| Series::new(scene, &[], sig, legend)).collect()
    };
    let one = |file: &str, title: &str, caption: &str, y: &str, names: &[(&str, &str)]| FigureSpec {
        file: file.to_string(),
        title: title.to_string(),
        panels: vec![panel(caption, y, lines(single, names))],
    };
    vec![
        FigureSpec {
            file: "fig6_4.png".into(),
            title: "Fig. 6.4 Solution of (b4, c4) (Table 6.1)".into(),
            panels: vec![
                panel("the first plan: the optimum, no hill known yet", "", vec![Series::plane(single, &[], 0)]),
                panel(
                    "the replan once the hill is sensed: the optimum collides, the first free contour point",
                    "",
                    vec![Series::plane(single, &[], 1)],
                ),
            ],
        },
        FigureSpec {
            file: "fig6_5.png".into(),
            title: "Fig. 6.5 The optimal collision-free trajectory (Table 6.1)".into(),
            panels: vec![
                panel(
                    "the water column: first plan (faded) through the hill, travelled path (solid)",
                    "",
                    vec![Series::map(single, &[], 1.0, "")],
                ),
                panel("depth", "z [m]", lines(single, &[("z", "z")])),
                panel("s (6.1.3) of the hill: positive outside", "s [m]", lines(single, &[("hill1.s", "hill 1")])),
            ],
        },
        one("fig6_6.png", "Fig. 6.6 The linear velocity", "linear velocity v (6.2.4)", "v [m/s]", &[("v", "v")]),
        one(
            "fig6_7.png",
            "Fig. 6.7 Angular velocities",
            "angular velocities (6.2.5)",
            "ω [rad/s]",
            &[("wx", "ωx"), ("wy", "ωy"), ("wz", "ωz")],
        ),
        one(
            "fig6_8.png",
            "Fig. 6.8 Orientation angles",
            "roll φ, pitch θ, yaw ψ",
            "rad",
            &[("phi", "φ"), ("theta", "θ"), ("psi", "ψ")],
        ),
        FigureSpec {
            file: "fig6_9.png".into(),
            title: "Fig. 6.9 The trajectory avoids obstacles (Tables 6.2, 6.3)".into(),
            panels: vec![
                panel(
                    "the water column: four hills, hill 1 known at the start",
                    "",
                    vec![Series::map(multi, &[], 1.0, "")],
                ),
                panel(
                    "s (6.1.3) per hill: positive outside",
                    "s [m]",
                    lines(
                        multi,
                        &[("hill1.s", "hill 1"), ("hill2.s", "hill 2"), ("hill3.s", "hill 3"), ("hill4.s", "hill 4")],
                    ),
                ),
            ],
        },
        FigureSpec {
            file: "fig6_11.png".into(),
            title: "Fig. 6.11 Trajectory tracking on the NPS AUV II (section 6.4.3)".into(),
            panels: vec![
                panel("tracking error |x_d − x|", "m", lines(tracking, &[("error", "error")])),
                panel(
                    "position and plan",
                    "m",
                    lines(
                        tracking,
                        &[("x", "x"), ("x_d", "x_d"), ("y", "y"), ("y_d", "y_d"), ("z", "z"), ("z_d", "z_d")],
                    ),
                ),
                panel("orientation", "rad", lines(tracking, &[("phi", "φ"), ("theta", "θ"), ("psi", "ψ")])),
                panel("surge speed u", "m/s", lines(tracking, &[("v", "u")])),
                panel("thrust T", "N", lines(tracking, &[("T", "T")])),
                panel(
                    "rudder δr, planes δs = −δb (±20°)",
                    "rad",
                    lines(tracking, &[("delta_r", "δr"), ("delta_s", "δs"), ("delta_b", "δb")]),
                ),
            ],
        },
    ]
}

/// Figs. 7.7–7.11: map pictures of the chapter-7 scenes, one map panel each.
pub fn chapter_7_figures() -> Vec<FigureSpec> {
    let map = |file: &str, title: &str, scene: &str, set: &[&str], at: f64, caption: &str| FigureSpec {
        file: file.to_string(),
        title: title.to_string(),
        panels: vec![PanelSpec {
            caption: caption.to_string(),
            y_label: String::new(),
            series: vec![Series::map(scene, set, at, "")],
        }],
    };
    let search = "ch7_uav_search.toml";
    vec![
        map(
            "fig7_7.png",
            "Fig. 7.7 Waypoints for each UAV",
            search,
            &["view.show_route=true"],
            0.0,
            "cover circles (R_s = 10 mi) by owner (Voronoi), counter-clockwise routes from the starts of Table 7.2",
        ),
        map(
            "fig7_8.png",
            "Fig. 7.8 UAVs in searching",
            search,
            &[],
            1.0,
            "paths flown with the planner of section 7.2 around the obstacles of Table 7.3; found targets in red",
        ),
        map(
            "fig7_9.png",
            "Fig. 7.9 UAVs traveling through waypoints with a two-column formation",
            "ch7_uav_formation_two_column.toml",
            &["view.snapshots=5"],
            1.0,
            "control (7.3.7) with switching sensing S1–S3, trajectory (7.3.8) dashed",
        ),
        map(
            "fig7_10.png",
            "Fig. 7.10 UAVs traveling through waypoints with a triangular formation",
            "ch7_uav_formation_triangle.toml",
            &["view.snapshots=5"],
            1.0,
            "control (7.3.7) with switching sensing S1–S3, trajectory (7.3.8) dashed",
        ),
        map(
            "fig7_11.png",
            "Fig. 7.11 UAVs patrolling in triangular formations",
            "ch7_uav_patrol.toml",
            &["view.snapshots=3"],
            1.0,
            "two groups of three on circles about their targets (section 7.3.3)",
        ),
    ]
}

/// Figs. 4.1, 4.2, 5.2 and 5.3: time plots.
pub fn chapters_4_5_figures() -> Vec<FigureSpec> {
    let smooth = "ch4_smooth.toml";
    let are = "controller.u2=\"are\"";
    let dre = "controller.u2=\"dre\"";
    let states = |scene: &str, set: &[&str], prefix: &str| -> Vec<Series> {
        (1..=3)
            .map(|i| {
                let name = format!("{prefix}x{i}");
                let legend = if prefix.is_empty() { format!("x{i}") } else { name.clone() };
                Series::new(scene, set, &name, &legend)
            })
            .collect()
    };
    let inputs = |scene: &str, set: &[&str], prefix: &str| -> Vec<Series> {
        (1..=2)
            .map(|i| {
                let name = format!("{prefix}u{i}");
                let legend = if prefix.is_empty() { format!("u{i}") } else { name.clone() };
                Series::new(scene, set, &name, &legend)
            })
            .collect()
    };
    let panel = |caption: &str, y_label: &str, series: Vec<Series>| PanelSpec {
        caption: caption.to_string(),
        y_label: y_label.to_string(),
        series,
    };
    let compare = "ch4_compare.toml";
    let saturated = |file: &str, title: &str, scene: &str| FigureSpec {
        file: file.to_string(),
        title: title.to_string(),
        panels: vec![
            panel("states", "x", states(scene, &[], "")),
            panel("saturated inputs", "u", inputs(scene, &[], "")),
        ],
    };
    vec![
        FigureSpec {
            file: "fig4_1.png".into(),
            title: "Fig. 4.1 Smooth pure-feedback stabiliser, x(0) = (0, 0, 1)".into(),
            panels: vec![
                panel("states, u2 from the algebraic Riccati equation", "x", states(smooth, &[are], "")),
                panel("states, u2 from the differential Riccati equation", "x", states(smooth, &[dre], "")),
                panel("inputs, algebraic Riccati equation", "u", inputs(smooth, &[are], "")),
                panel("inputs, differential Riccati equation", "u", inputs(smooth, &[dre], "")),
                panel(
                    "model difference",
                    "‖F‖",
                    vec![
                        Series::new(smooth, &[are], "model_difference", "u2′ (4.2.15): ‖F_t‖"),
                        Series::new(smooth, &[dre], "model_difference", "u2 (4.2.8): ‖F_t − F̂_t‖"),
                    ],
                ),
            ],
        },
        FigureSpec {
            file: "fig4_2.png".into(),
            title: "Fig. 4.2 Other controls from the same initial state".into(),
            panels: vec![
                panel("σ-process: states", "x", states(compare, &[], "sigma.")),
                panel("σ-process: inputs", "u", inputs(compare, &[], "sigma.")),
                panel(
                    "Pomet and ρ-exponential: states",
                    "x",
                    states(compare, &[], "pomet.").into_iter().chain(states(compare, &[], "rho_exp.")).collect(),
                ),
                panel(
                    "Pomet and ρ-exponential: inputs",
                    "u",
                    inputs(compare, &[], "pomet.").into_iter().chain(inputs(compare, &[], "rho_exp.")).collect(),
                ),
            ],
        },
        saturated("fig5_2.png", "Fig. 5.2 Saturated control, t1 ≤ t_d", "ch5_saturated_case1.toml"),
        saturated("fig5_3.png", "Fig. 5.3 Saturated control, t1 > t_d", "ch5_saturated_case2.toml"),
    ]
}

/// One line of a resolved panel.
#[derive(Debug, Clone, PartialEq)]
pub struct LineData {
    /// Legend entry.
    pub legend: String,
    /// `(t, value)` points, thinned to at most a few thousand, non-finite ones dropped.
    pub points: Vec<[f64; 2]>,
}

/// A panel with its data.
#[derive(Debug, Clone, PartialEq)]
pub struct PanelData {
    /// "(a) caption".
    pub caption: String,
    /// Vertical axis label.
    pub y_label: String,
    /// The lines, in legend order.
    pub lines: Vec<LineData>,
    /// Last time of the longest run in the panel (s): the time axis spans `[0, t_end]`.
    pub t_end: f64,
    /// For a map panel: the draw list and the box the camera frames (`lines` is empty).
    pub map: Option<MapData>,
    /// For a decision-plane panel: the diagram (`lines` is empty).
    pub diagram: Option<crate::sim::draw::Diagram>,
}

/// What a map panel shows.
#[derive(Debug, Clone, PartialEq)]
pub struct MapData {
    /// The scene drawn at the series' time.
    pub list: DrawList,
    /// Lower corner of the box framed (display coordinates).
    pub lo: glam::DVec3,
    /// Upper corner.
    pub hi: glam::DVec3,
}

/// A figure with its data, ready to render.
#[derive(Debug, Clone, PartialEq)]
pub struct FigureData {
    /// File name in the output directory.
    pub file: String,
    /// Title.
    pub title: String,
    /// Panels.
    pub panels: Vec<PanelData>,
}

/// The letter of panel `k`: `(a)`, `(b)`, ..., `(z)`, then `(27)`, ...
fn panel_letter(k: usize) -> String {
    match u8::try_from(k).ok().filter(|k| *k < 26) {
        Some(k) => format!("({})", char::from(b'a' + k)),
        None => format!("({})", k + 1),
    }
}

/// Loads every distinct (scene, overrides) of `specs` once and looks up every series' signal;
/// errors name the figure, the panel and the signal. Touches no GPU.
pub fn resolve(specs: &[FigureSpec], scenes_dir: &Path) -> Result<Vec<FigureData>, FigureError> {
    let mut loaded: HashMap<(String, Vec<String>), LoadedScene> = HashMap::new();
    let mut out = Vec::with_capacity(specs.len());
    for spec in specs {
        if spec.panels.is_empty() {
            return Err(FigureError::InvalidSpec { figure: spec.file.clone(), message: "no panels".into() });
        }
        let mut panels = Vec::with_capacity(spec.panels.len());
        for (k, p) in spec.panels.iter().enumerate() {
            let caption = format!("{} {}", panel_letter(k), p.caption).trim_end().to_string();
            if p.series.is_empty() {
                return Err(FigureError::InvalidSpec {
                    figure: spec.file.clone(),
                    message: format!("panel {caption} has no series"),
                });
            }
            let mut lines = Vec::with_capacity(p.series.len());
            let mut t_end: f64 = 0.0;
            let (mut map, mut diagram) = (None, None);
            if p.series.iter().any(|s| s.is_map() || s.is_plane()) && p.series.len() != 1 {
                return Err(FigureError::InvalidSpec {
                    figure: spec.file.clone(),
                    message: format!("panel {caption}: a map or plane series must be the panel's only series"),
                });
            }
            for s in &p.series {
                let key = (s.scene.clone(), s.overrides.clone());
                if !loaded.contains_key(&key) {
                    let path = scenes_dir.join(&s.scene);
                    let scene = scene::load_file(&path, &s.overrides).map_err(|source| FigureError::Scene {
                        figure: spec.file.clone(),
                        scene: s.scene.clone(),
                        source: Box::new(source),
                    })?;
                    loaded.insert(key.clone(), scene);
                }
                if s.is_map() {
                    let Some(at) = s.map_time() else {
                        return Err(FigureError::InvalidSpec {
                            figure: spec.file.clone(),
                            message: format!(
                                "panel {caption}: map series `{}`: expected {MAP_SIGNAL} or {MAP_SIGNAL}:F with F in [0, 1]",
                                s.signal
                            ),
                        });
                    };
                    let sc = &loaded[&key].scenario;
                    let mut list = DrawList::default();
                    sc.draw(at * sc.duration(), &mut list);
                    list.retain_finite();
                    let whole = crate::render::run_bounds(sc.as_ref(), crate::render::FIT_SAMPLES);
                    let Some((lo, hi)) = whole.or_else(|| list.bounds()) else {
                        return Err(FigureError::InvalidSpec {
                            figure: spec.file.clone(),
                            message: format!("panel {caption}: {} draws nothing to frame", s.scene),
                        });
                    };
                    map = Some(MapData { list, lo, hi });
                    continue;
                }
                if s.is_plane() {
                    let sc = &loaded[&key].scenario;
                    let found =
                        s.plane_index().and_then(|k| sc.plots().into_iter().find_map(|p| p.diagrams.get(k).cloned()));
                    let Some(d) = found else {
                        return Err(FigureError::InvalidSpec {
                            figure: spec.file.clone(),
                            message: format!(
                                "panel {caption}: plane series `{}`: expected {PLANE_SIGNAL}:K with K the index of one of {}'s diagrams",
                                s.signal, s.scene
                            ),
                        });
                    };
                    diagram = Some(d);
                    continue;
                }
                let run = loaded[&key].scenario.run();
                let Some(signal) = run.signal(&s.signal) else {
                    let available: Vec<&str> = run.signals.iter().map(|s| s.name.as_str()).collect();
                    return Err(FigureError::MissingSignal {
                        figure: spec.file.clone(),
                        panel: caption,
                        signal: s.signal.clone(),
                        scene: if s.overrides.is_empty() {
                            s.scene.clone()
                        } else {
                            format!("{} with --set {}", s.scene, s.overrides.join(" --set "))
                        },
                        available: if available.is_empty() { "no signals".into() } else { available.join(", ") },
                    });
                };
                t_end = t_end.max(run.t.last().copied().unwrap_or(0.0));
                lines.push(LineData { legend: s.legend.clone(), points: thin(&run.t, &signal.values) });
            }
            panels.push(PanelData { caption, y_label: p.y_label.clone(), lines, t_end, map, diagram });
        }
        out.push(FigureData { file: spec.file.clone(), title: spec.title.clone(), panels });
    }
    Ok(out)
}

/// `(t, y)` pairs, keeping at most [`MAX_POINTS`] buckets, each represented by its first point
/// and (when they differ) its extreme values, so that narrow spikes and jumps survive thinning.
fn thin(t: &[f64], y: &[f64]) -> Vec<[f64; 2]> {
    let n = t.len().min(y.len());
    let finite = |i: usize| t[i].is_finite() && y[i].is_finite();
    if n <= MAX_POINTS {
        return (0..n).filter(|&i| finite(i)).map(|i| [t[i], y[i]]).collect();
    }
    let bucket = n.div_ceil(MAX_POINTS / 3);
    let mut out = Vec::with_capacity(MAX_POINTS + 1);
    for start in (0..n).step_by(bucket) {
        let end = (start + bucket).min(n);
        let idx: Vec<usize> = (start..end).filter(|&i| finite(i)).collect();
        let (Some(&first), Some(&lo), Some(&hi)) = (
            idx.first(),
            idx.iter().min_by(|a, b| y[**a].total_cmp(&y[**b])),
            idx.iter().max_by(|a, b| y[**a].total_cmp(&y[**b])),
        ) else {
            continue;
        };
        let mut keep = [first, lo, hi];
        keep.sort_unstable();
        let mut last = None;
        for i in keep {
            if last != Some(i) {
                out.push([t[i], y[i]]);
                last = Some(i);
            }
        }
    }
    if finite(n - 1) && out.last().is_none_or(|p| p[0] != t[n - 1]) {
        out.push([t[n - 1], y[n - 1]]);
    }
    out
}

/// Renders `specs` into `opts.out_dir`; the paths written, in order. Scenes are loaded and
/// every signal checked before anything is rendered.
pub fn render_figures(specs: &[FigureSpec], opts: &FigureOptions) -> Result<Vec<PathBuf>, FigureError> {
    check_options(opts)?;
    let figures = resolve(specs, &opts.scenes_dir)?;
    fs::create_dir_all(&opts.out_dir)
        .map_err(|source| FigureError::CreateDir { path: opts.out_dir.clone(), source })?;
    let gpu = Gpu::headless()?;
    let mut canvas = Canvas::new(&gpu, opts.width, opts.height);
    let mut maps = MapPainter::default();
    let mut written = Vec::with_capacity(figures.len());
    for fig in &figures {
        let images = maps.render(&gpu, fig, [opts.width, opts.height])?;
        let rgba = canvas.render(&gpu, fig, &images)?;
        let path = opts.out_dir.join(&fig.file);
        write_png(&path, &rgba, opts.width, opts.height)?;
        written.push(path);
    }
    Ok(written)
}

fn check_options(opts: &FigureOptions) -> Result<(), FigureError> {
    for (name, v) in [("width", opts.width), ("height", opts.height)] {
        if !(MIN_SIDE..=MAX_SIDE).contains(&v) {
            return Err(FigureError::InvalidOptions(format!(
                "{name} must be in {MIN_SIDE}..={MAX_SIDE} pixels, got {v}"
            )));
        }
    }
    if !opts.scenes_dir.is_dir() {
        return Err(FigureError::InvalidOptions(format!("scenes directory {} not found", opts.scenes_dir.display())));
    }
    Ok(())
}

/// The offscreen texture a figure is painted into, with its painter and readback buffer.
struct Canvas {
    painter: crate::ui::paint::Painter,
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    readback: wgpu::Buffer,
    size: [u32; 2],
    padded_row: u32,
}

impl Canvas {
    fn new(gpu: &Gpu, width: u32, height: u32) -> Canvas {
        let texture = gpu.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("nhsim figure"),
            size: wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: FIGURE_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let padded_row = (width * 4).div_ceil(align) * align;
        let readback = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("nhsim figure readback"),
            size: u64::from(padded_row) * u64::from(height),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        Canvas {
            painter: crate::ui::paint::Painter::new(&gpu.device, FIGURE_FORMAT),
            texture,
            view,
            readback,
            size: [width, height],
            padded_row,
        }
    }

    /// Lays out, paints and reads back `fig` (with its map panels' `images`): tightly packed
    /// RGBA rows, top first.
    fn render(&mut self, gpu: &Gpu, fig: &FigureData, images: &[Option<MapImage>]) -> Result<Vec<u8>, FigureError> {
        let ctx = egui::Context::default();
        publication_style(&ctx);
        // Map images as egui textures (sRGB bytes, painted as they are, like every egui colour).
        let textures: Vec<Option<egui::TextureHandle>> = images
            .iter()
            .enumerate()
            .map(|(k, im)| {
                im.as_ref().map(|im| {
                    let size = [im.size[0] as usize, im.size[1] as usize];
                    let image = egui::ColorImage::from_rgba_unmultiplied(size, &im.rgba);
                    ctx.load_texture(format!("map {k}"), image, egui::TextureOptions::LINEAR)
                })
            })
            .collect();
        let ppp = figure_pixels_per_point(self.size);
        let mut full = None;
        for pass in 0..PASSES {
            let mut input = egui::RawInput {
                screen_rect: Some(egui::Rect::from_min_size(
                    egui::Pos2::ZERO,
                    egui::vec2(self.size[0] as f32 / ppp, self.size[1] as f32 / ppp),
                )),
                time: Some(pass as f64 / 60.0),
                predicted_dt: 1.0 / 60.0,
                focused: true,
                ..Default::default()
            };
            input.viewports.entry(egui::ViewportId::ROOT).or_default().native_pixels_per_point = Some(ppp);
            let out = ctx.run_ui(input, |ui| figure_ui(fig, &textures, ui));
            self.painter.set_textures(&gpu.device, &gpu.queue, &out.textures_delta);
            if pass + 1 < PASSES {
                self.painter.free_textures(&out.textures_delta);
                let mut out = out;
                out.textures_delta.clear();
            } else {
                full = Some(out);
            }
        }
        let Some(mut full) = full else {
            return Err(FigureError::Render(RenderError::Readback("no egui pass ran".into())));
        };
        let prims = ctx.tessellate(std::mem::take(&mut full.shapes), full.pixels_per_point);
        let mut encoder =
            gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("nhsim figure") });
        {
            let _clear = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("nhsim figure background"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &self.view,
                    resolve_target: None,
                    depth_slice: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::WHITE),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
        }
        let screen = crate::ui::paint::Screen { size_px: self.size, pixels_per_point: full.pixels_per_point };
        self.painter.paint(&gpu.device, &gpu.queue, &mut encoder, &self.view, screen, &prims);
        self.painter.free_textures(&full.textures_delta);
        full.textures_delta.clear();
        encoder.copy_texture_to_buffer(
            self.texture.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &self.readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row),
                    rows_per_image: Some(self.size[1]),
                },
            },
            wgpu::Extent3d { width: self.size[0], height: self.size[1], depth_or_array_layers: 1 },
        );
        gpu.queue.submit(Some(encoder.finish()));
        self.read_back(gpu)
    }

    fn read_back(&self, gpu: &Gpu) -> Result<Vec<u8>, FigureError> {
        let err = |m: String| FigureError::Render(RenderError::Readback(m));
        let (tx, rx) = std::sync::mpsc::channel();
        self.readback.map_async(wgpu::MapMode::Read, .., move |r| {
            let _ = tx.send(r);
        });
        gpu.device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| err(e.to_string()))?;
        rx.recv().map_err(|e| err(e.to_string()))?.map_err(|e| err(e.to_string()))?;
        let unpadded = (self.size[0] * 4) as usize;
        let mut rgba = Vec::with_capacity(unpadded * self.size[1] as usize);
        {
            let view = self.readback.get_mapped_range(..).map_err(|e| err(e.to_string()))?;
            for row in view.chunks_exact(self.padded_row as usize) {
                rgba.extend_from_slice(&row[..unpadded]);
            }
        }
        self.readback.unmap();
        Ok(rgba)
    }
}

/// Pixels per point for a figure of `size`: 1.5 at 1600 × 1000, in proportion otherwise, so a
/// figure looks the same at any size.
fn figure_pixels_per_point(size: [u32; 2]) -> f32 {
    let s = (size[0] as f32 / DEFAULT_WIDTH as f32).min(size[1] as f32 / DEFAULT_HEIGHT as f32);
    (1.5 * s).clamp(0.5, 6.0)
}

/// White background, black text, readable sizes.
fn publication_style(ctx: &egui::Context) {
    ctx.set_theme(egui::Theme::Light);
    ctx.all_styles_mut(|style| {
        let v = &mut style.visuals;
        *v = egui::Visuals::light();
        v.panel_fill = egui::Color32::WHITE;
        v.window_fill = egui::Color32::WHITE;
        v.extreme_bg_color = egui::Color32::WHITE;
        v.override_text_color = Some(egui::Color32::from_gray(10));
        use egui::{FontFamily, FontId, TextStyle};
        style.text_styles = [
            (TextStyle::Heading, FontId::new(19.0, FontFamily::Proportional)),
            (TextStyle::Body, FontId::new(13.5, FontFamily::Proportional)),
            (TextStyle::Button, FontId::new(13.5, FontFamily::Proportional)),
            (TextStyle::Small, FontId::new(12.0, FontFamily::Proportional)),
            (TextStyle::Monospace, FontId::new(12.5, FontFamily::Monospace)),
        ]
        .into();
        style.animation_time = 0.0;
    });
}

/// Title band and caption heights (points) the figure layout uses, for sizing map images.
const TITLE_BAND: f32 = 2.0 * 12.0 + 19.0 * 1.4 + 6.0;

/// A rendered map panel: sRGB RGBA rows, top first.
struct MapImage {
    rgba: Vec<u8>,
    size: [u32; 2],
}

/// Renders map panels headless: one [`Renderer`], a [`Target`] per size.
#[derive(Default)]
struct MapPainter {
    renderer: Option<Renderer>,
    targets: HashMap<[u32; 2], Target>,
}

impl MapPainter {
    /// The images of `fig`'s map panels (None for time-plot panels), each about its cell's size
    /// in pixels for a figure of `size`.
    fn render(&mut self, gpu: &Gpu, fig: &FigureData, size: [u32; 2]) -> Result<Vec<Option<MapImage>>, FigureError> {
        let ppp = figure_pixels_per_point(size);
        let n = fig.panels.len();
        let cols = if n == 1 { 1 } else { 2 };
        let rows = n.div_ceil(cols) as f32;
        let mut out = Vec::with_capacity(n);
        for (k, panel) in fig.panels.iter().enumerate() {
            let Some(map) = &panel.map else {
                out.push(None);
                continue;
            };
            let spans = k + 1 == n && n % cols != 0;
            let w_pt = (size[0] as f32 / ppp - 36.0 - if cols == 2 && !spans { 22.0 } else { 0.0 })
                / if spans { 1.0 } else { cols as f32 };
            let h_pt = ((size[1] as f32 / ppp - TITLE_BAND) - 10.0 * (rows - 1.0)) / rows - (13.5 * 1.4 + 8.0);
            let px = [((w_pt * ppp).max(64.0)) as u32, ((h_pt * ppp).max(64.0)) as u32];
            let renderer = self.renderer.get_or_insert_with(|| {
                let mut r = Renderer::new(&gpu.device, COLOR_FORMAT);
                r.style.background_top = [1.0, 1.0, 1.0, 1.0];
                r.style.background_bottom = [1.0, 1.0, 1.0, 1.0];
                r.style.show_axes = false;
                r
            });
            renderer.style.pixel_scale = f64::from(ppp);
            let target = self.targets.entry(px).or_insert_with(|| Target::new(&gpu.device, px[0], px[1]));
            // Maps (z up) are seen from straight above; the water column of chapter 6 (z down)
            // obliquely, from the south-west and above the surface, so that depth shows.
            let camera = if map.list.frame == crate::sim::draw::WorldFrame::ZDown {
                let mut c = Camera { yaw: -2.2, pitch: 0.42, ..Camera::default() };
                c.fit_view(map.lo, map.hi, target.aspect());
                c.distance *= 0.8;
                c
            } else {
                Camera::top_down(map.lo, map.hi, target.aspect())
            };
            renderer.render(&gpu.device, &gpu.queue, target, &map.list, &camera);
            let rgba = target.read_rgba(&gpu.device, &gpu.queue)?;
            out.push(Some(MapImage { rgba, size: px }));
        }
        Ok(out)
    }
}

/// The figure's layout: the title, then the panels two per row (an odd last one spans the row).
/// Map panels show their texture, fitted to the cell with its aspect kept.
fn figure_ui(fig: &FigureData, textures: &[Option<egui::TextureHandle>], ui: &mut egui::Ui) {
    let frame = egui::Frame::NONE.fill(egui::Color32::WHITE).inner_margin(egui::Margin::symmetric(18, 12));
    egui::CentralPanel::default().frame(frame).show(ui, |ui| {
        let ctx = ui.ctx().clone();
        let heading = egui::TextStyle::Heading.resolve(ui.style());
        let body = egui::TextStyle::Body.resolve(ui.style());
        ui.vertical_centered(|ui| {
            ui.label(egui::RichText::new(crate::ui::displayable(&ctx, &fig.title, &heading)).heading().strong());
        });
        ui.add_space(6.0);
        let n = fig.panels.len();
        let cols = if n == 1 { 1 } else { 2 };
        let rows = n.div_ceil(cols);
        let gap = egui::vec2(22.0, 10.0);
        let area = ui.available_rect_before_wrap();
        let cell_w = (area.width() - gap.x * (cols - 1) as f32) / cols as f32;
        let cell_h = (area.height() - gap.y * (rows - 1) as f32) / rows as f32;
        let caption_h = ui.text_style_height(&egui::TextStyle::Body) + 8.0;
        for (k, panel) in fig.panels.iter().enumerate() {
            let (row, col) = (k / cols, k % cols);
            let spans = k + 1 == n && n % cols != 0;
            let w = if spans { area.width() } else { cell_w };
            let min = area.min + egui::vec2(col as f32 * (cell_w + gap.x), row as f32 * (cell_h + gap.y));
            let cell = egui::Rect::from_min_size(min, egui::vec2(w, cell_h));
            if let Some(Some(tex)) = textures.get(k) {
                ui.scope_builder(egui::UiBuilder::new().max_rect(cell), |ui| {
                    let avail = egui::vec2(w, (cell_h - caption_h).max(40.0));
                    let img = tex.size_vec2();
                    let scale = (avail.x / img.x.max(1.0)).min(avail.y / img.y.max(1.0));
                    let shown = img * scale;
                    let (rect, _) = ui.allocate_exact_size(avail, egui::Sense::hover());
                    let rect = egui::Rect::from_center_size(rect.center(), shown);
                    let uv = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0));
                    ui.painter().image(tex.id(), rect, uv, egui::Color32::WHITE);
                    ui.painter().rect_stroke(
                        rect,
                        0.0,
                        egui::Stroke::new(1.0, egui::Color32::from_gray(150)),
                        egui::StrokeKind::Outside,
                    );
                    ui.vertical_centered(|ui| {
                        ui.label(crate::ui::displayable(&ctx, &panel.caption, &body));
                    });
                });
                continue;
            }
            ui.scope_builder(egui::UiBuilder::new().max_rect(cell), |ui| {
                let plot = Plot::new(("figure panel", &fig.file, k))
                    .width(w)
                    .height((cell_h - caption_h).max(40.0))
                    .legend(
                        Legend::default()
                            .position(legend_corner(panel))
                            .text_style(egui::TextStyle::Body)
                            .background_alpha(0.85)
                            .follow_insertion_order(true),
                    )
                    .allow_drag(false)
                    .allow_zoom(false)
                    .allow_scroll(false)
                    .allow_boxed_zoom(false)
                    .allow_double_click_reset(false)
                    .show_x(false)
                    .show_y(false)
                    .show_background(false)
                    .grid_color(egui::Color32::from_gray(150))
                    .x_grid_spacer(egui_plot::uniform_grid_spacer(crate::ui::plots::nice_steps))
                    .y_grid_spacer(egui_plot::uniform_grid_spacer(crate::ui::plots::nice_steps))
                    .x_axis_formatter(|mark, _| tick_label(mark.value, mark.step_size))
                    .y_axis_formatter(|mark, _| tick_label(mark.value, mark.step_size));
                match &panel.diagram {
                    Some(d) => {
                        let plot = plot
                            .x_axis_label(crate::ui::displayable(&ctx, &d.x_label, &body))
                            .y_axis_label(crate::ui::displayable(&ctx, &d.y_label, &body))
                            .include_x(d.x_range.0)
                            .include_x(d.x_range.1)
                            .include_y(d.y_range.0)
                            .include_y(d.y_range.1);
                        plot.show(ui, |pui| {
                            crate::ui::plots::diagram_items(d, pui, |s| crate::ui::displayable(&ctx, s, &body))
                        });
                    }
                    None => {
                        let plot = plot
                            .x_axis_label("t (s)")
                            .y_axis_label(crate::ui::displayable(&ctx, &panel.y_label, &body))
                            .include_x(0.0)
                            .include_x(panel.t_end);
                        plot.show(ui, |pui| {
                            for (i, line) in panel.lines.iter().enumerate() {
                                let legend = crate::ui::displayable(&ctx, &line.legend, &body);
                                let points = PlotPoints::new(line.points.clone());
                                pui.line(Line::new(legend, points).color(PALETTE[i % PALETTE.len()]).width(2.0));
                            }
                        });
                    }
                }
                ui.vertical_centered(|ui| {
                    ui.label(crate::ui::displayable(&ctx, &panel.caption, &body));
                });
            });
        }
    });
}

/// A tick label with as many decimals as its grid step needs (`0.5` → one decimal), more when
/// the value needs them (`2.5` on a coarse step of 2.5); `−0` is `0`.
fn tick_label(value: f64, step: f64) -> String {
    let base = if step.is_finite() && step > 0.0 { (-(step.log10() + 1e-9).floor()).clamp(0.0, 9.0) } else { 0.0 };
    let tol = if step.is_finite() && step > 0.0 { step * 1e-3 } else { 1e-9 };
    let mut decimals = base as usize;
    while decimals < 9 && format!("{value:.decimals$}").parse::<f64>().is_ok_and(|v| (v - value).abs() > tol) {
        decimals += 1;
    }
    let text = format!("{value:.decimals$}");
    if text.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') {
        text.trim_start_matches('-').to_string()
    } else {
        text
    }
}

/// The corner of a panel whose legend box (about `legend_frac` of the width, a line's height
/// per entry) covers the fewest data points; top right on ties.
fn legend_corner(panel: &PanelData) -> Corner {
    let pts = panel.lines.iter().flat_map(|l| l.points.iter());
    let (mut y_lo, mut y_hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for p in pts.clone() {
        y_lo = y_lo.min(p[1]);
        y_hi = y_hi.max(p[1]);
    }
    let x_span = panel.t_end.max(1e-12);
    let y_span = (y_hi - y_lo).max(1e-12);
    let longest = panel.lines.iter().map(|l| l.legend.chars().count()).max().unwrap_or(1) as f64;
    let w = (0.08 + 0.012 * longest).min(0.6);
    let h = (0.12 * panel.lines.len() as f64).min(0.8);
    let corners = [Corner::RightTop, Corner::LeftTop, Corner::RightBottom, Corner::LeftBottom];
    let count = |c: Corner| {
        let (right, top) = match c {
            Corner::RightTop => (true, true),
            Corner::LeftTop => (false, true),
            Corner::RightBottom => (true, false),
            Corner::LeftBottom => (false, false),
        };
        pts.clone()
            .filter(|p| {
                let fx = p[0] / x_span;
                let fy = (p[1] - y_lo) / y_span;
                (if right { fx >= 1.0 - w } else { fx <= w }) && (if top { fy >= 1.0 - h } else { fy <= h })
            })
            .count()
    };
    let mut best = (Corner::RightTop, usize::MAX);
    for c in corners {
        let n = count(c);
        if n < best.1 {
            best = (c, n);
        }
    }
    best.0
}

/// Encodes `rgba` as an RGB PNG under a temporary name in the same directory, then renames it.
/// Writes the figure as a PNG, whole or not at all (the recorder's atomic writer).
fn write_png(path: &Path, rgba: &[u8], width: u32, height: u32) -> Result<(), FigureError> {
    crate::record::write_png(path, rgba, &mut Vec::new(), width, height).map_err(|e| match e {
        crate::record::RecordError::Encode { path, message } => FigureError::Encode { path, message },
        crate::record::RecordError::Write { path, source } => FigureError::Write { path, source },
        other => FigureError::Write { path: path.to_path_buf(), source: std::io::Error::other(other.to_string()) },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_have_the_step_s_decimals() {
        assert_eq!(tick_label(1.5, 0.5), "1.5");
        assert_eq!(tick_label(2.0, 0.5), "2.0");
        assert_eq!(tick_label(20.0, 10.0), "20");
        assert_eq!(tick_label(0.25, 0.05), "0.25");
        assert_eq!(tick_label(-0.0, 1.0), "0");
        assert_eq!(tick_label(-1e-17, 0.2), "0.0");
        assert_eq!(tick_label(2.5, 2.5), "2.5");
        assert_eq!(tick_label(2.0, 1.0), "2");
    }

    #[test]
    fn letters() {
        assert_eq!(panel_letter(0), "(a)");
        assert_eq!(panel_letter(4), "(e)");
        assert_eq!(panel_letter(26), "(27)");
    }

    #[test]
    fn thinning_keeps_spikes_and_ends() {
        let n = 100_000;
        let t: Vec<f64> = (0..n).map(|i| i as f64 * 1e-3).collect();
        let mut y = vec![0.0; n];
        y[54_321] = 5.0; // a one-sample spike
        y[7] = f64::NAN;
        let p = thin(&t, &y);
        assert!(p.len() <= MAX_POINTS + 1, "{}", p.len());
        assert!(p.iter().any(|q| q[1] == 5.0), "the spike was thinned away");
        assert_eq!(p.first().map(|q| q[0]), Some(0.0));
        assert_eq!(p.last().map(|q| q[0]), Some(t[n - 1]));
        assert!(p.windows(2).all(|w| w[0][0] < w[1][0]), "times increase");
        assert!(p.iter().all(|q| q[1].is_finite()));
        let short = thin(&t[..10], &y[..10]);
        assert_eq!(short.len(), 9, "short signals are kept whole, NaN dropped");
    }

    #[test]
    fn the_default_figures_are_well_formed() {
        let figs = default_figures();
        let files: Vec<&str> = figs.iter().map(|f| f.file.as_str()).collect();
        assert_eq!(
            files,
            [
                "fig4_1.png",
                "fig4_2.png",
                "fig5_2.png",
                "fig5_3.png",
                "fig6_4.png",
                "fig6_5.png",
                "fig6_6.png",
                "fig6_7.png",
                "fig6_8.png",
                "fig6_9.png",
                "fig6_11.png",
                "fig7_7.png",
                "fig7_8.png",
                "fig7_9.png",
                "fig7_10.png",
                "fig7_11.png"
            ]
        );
        let by_file = |f: &str| figs.iter().find(|s| s.file == f).unwrap();
        assert_eq!(by_file("fig7_7.png").panels[0].series[0].map_time(), Some(0.0));
        assert_eq!(by_file("fig7_8.png").panels[0].series[0].map_time(), Some(1.0));
        assert_eq!(by_file("fig6_5.png").panels[0].series[0].map_time(), Some(1.0));
        assert_eq!(Series::new("a", &[], "@map:2", "").map_time(), None);
        assert_eq!(Series::new("a", &[], "x1", "").map_time(), None);
        assert_eq!(by_file("fig6_4.png").panels[1].series[0].plane_index(), Some(1));
        assert_eq!(Series::new("a", &[], "@plane:x", "").plane_index(), None);
        assert_eq!(figs[0].panels.len(), 5);
        assert_eq!(figs[0].panels[0].series[0].overrides, ["controller.u2=\"are\""]);
        assert_eq!(figs[1].panels[2].series.len(), 6);
        assert_eq!(figs[1].panels[3].series[3].signal, "rho_exp.u2");
        assert!(figs.iter().all(|f| f.panels.iter().all(|p| !p.series.is_empty())));
    }

    #[test]
    fn bad_options_are_refused() {
        let o = FigureOptions { width: 10, ..Default::default() };
        assert!(matches!(check_options(&o), Err(FigureError::InvalidOptions(_))));
        let o = FigureOptions { scenes_dir: PathBuf::from("/nonexistent/scenes"), ..Default::default() };
        let e = check_options(&o).unwrap_err();
        assert!(e.is_bad_input() && e.to_string().contains("/nonexistent/scenes"), "{e}");
    }
}
