//! Figures resolved to data: every distinct (scene, overrides) loaded and simulated once, every
//! series' signal looked up (a missing one is an error naming the figure, the panel and the
//! signal) and thinned to what a figure can show, before any GPU work.

use std::collections::HashMap;
use std::path::Path;

use super::spec::{FigureSpec, MAP_SIGNAL, PLANE_SIGNAL};
use crate::output::OutputError;
use crate::scene::{LoadedScene, SceneSource};
use crate::sim::draw::DrawList;

/// Most points drawn per line (a figure is at most a few thousand pixels wide).
const MAX_POINTS: usize = 4000;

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
pub fn resolve(specs: &[FigureSpec], scenes_dir: Option<&Path>) -> Result<Vec<FigureData>, OutputError> {
    let mut loaded: HashMap<(String, Vec<String>), LoadedScene> = HashMap::new();
    let mut out = Vec::with_capacity(specs.len());
    for spec in specs {
        if spec.panels.is_empty() {
            return Err(OutputError::InvalidSpec { figure: spec.file.clone(), message: "no panels".into() });
        }
        let mut panels = Vec::with_capacity(spec.panels.len());
        for (k, p) in spec.panels.iter().enumerate() {
            let caption = format!("{} {}", panel_letter(k), p.caption).trim_end().to_string();
            if p.series.is_empty() {
                return Err(OutputError::InvalidSpec {
                    figure: spec.file.clone(),
                    message: format!("panel {caption} has no series"),
                });
            }
            let mut lines = Vec::with_capacity(p.series.len());
            let mut t_end: f64 = 0.0;
            let (mut map, mut diagram) = (None, None);
            if p.series.iter().any(|s| s.is_map() || s.is_plane()) && p.series.len() != 1 {
                return Err(OutputError::InvalidSpec {
                    figure: spec.file.clone(),
                    message: format!("panel {caption}: a map or plane series must be the panel's only series"),
                });
            }
            let sweeps = p.series.iter().filter(|s| s.sweep.is_some()).count();
            if sweeps > 0 {
                if sweeps != p.series.len() {
                    return Err(OutputError::InvalidSpec {
                        figure: spec.file.clone(),
                        message: format!("panel {caption}: a sweep panel holds only sweep series"),
                    });
                }
                let d = sweep_diagram(&spec.file, &caption, &p.y_label, &p.series, &mut loaded, scenes_dir)?;
                panels.push(PanelData { caption, y_label: p.y_label.clone(), lines, t_end, map, diagram: Some(d) });
                continue;
            }
            for s in &p.series {
                let key = (s.scene.clone(), s.overrides.clone());
                if !loaded.contains_key(&key) {
                    let source = match scenes_dir {
                        Some(dir) => Ok(SceneSource::File(dir.join(&s.scene))),
                        None => SceneSource::shipped(&s.scene),
                    };
                    let scene = source.and_then(|src| src.load(&s.overrides)).map_err(|source| OutputError::Scene {
                        figure: spec.file.clone(),
                        scene: s.scene.clone(),
                        source: Box::new(source),
                    })?;
                    loaded.insert(key.clone(), scene);
                }
                if s.is_map() {
                    let Some(at) = s.map_time() else {
                        return Err(OutputError::InvalidSpec {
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
                        return Err(OutputError::InvalidSpec {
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
                        return Err(OutputError::InvalidSpec {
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
                    return Err(OutputError::MissingSignal {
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

/// Loads (scene, overrides) once into `loaded`.
fn load_once<'a>(
    figure: &str,
    scene: &str,
    overrides: &[String],
    loaded: &'a mut HashMap<(String, Vec<String>), LoadedScene>,
    scenes_dir: Option<&Path>,
) -> Result<&'a LoadedScene, OutputError> {
    let key = (scene.to_string(), overrides.to_vec());
    if !loaded.contains_key(&key) {
        let source = match scenes_dir {
            Some(dir) => Ok(SceneSource::File(dir.join(scene))),
            None => SceneSource::shipped(scene),
        };
        let l = source.and_then(|src| src.load(overrides)).map_err(|source| OutputError::Scene {
            figure: figure.to_string(),
            scene: scene.to_string(),
            source: Box::new(source),
        })?;
        loaded.insert(key.clone(), l);
    }
    Ok(&loaded[&key])
}

/// A sweep panel as a diagram: each series' line through (value, result) with a mark at each
/// run; the view spans every value and every result, from y = 0.
fn sweep_diagram(
    figure: &str,
    caption: &str,
    y_label: &str,
    series: &[super::spec::Series],
    loaded: &mut HashMap<(String, Vec<String>), LoadedScene>,
    scenes_dir: Option<&Path>,
) -> Result<crate::sim::draw::Diagram, OutputError> {
    use crate::sim::draw::{palette, Diagram, DiagramLine, DiagramPoint, Marker};
    let mut d = Diagram { y_label: y_label.to_string(), ..Diagram::default() };
    let (mut x_lo, mut x_hi, mut y_hi) = (f64::INFINITY, f64::NEG_INFINITY, 0.0_f64);
    for (i, s) in series.iter().enumerate() {
        let Some(sw) = &s.sweep else { continue };
        let bad = |message: String| OutputError::InvalidSpec { figure: figure.to_string(), message };
        if sw.values.is_empty() || !sw.template.contains('$') {
            return Err(bad(format!(
                "panel {caption}: sweep `{}` needs values and a `$` in its override",
                sw.template
            )));
        }
        d.x_label = sw.x_label.clone();
        let color = palette::vehicle(i);
        let mut points = Vec::with_capacity(sw.values.len());
        for &v in &sw.values {
            let mut overrides = s.overrides.clone();
            overrides.push(sw.template.replace('$', &format!("{v}")));
            let l = load_once(figure, &s.scene, &overrides, loaded, scenes_dir)?;
            let results = serde_json::Value::Object(l.scenario.results().to_json_map());
            let y = sw.key.split('.').try_fold(&results, |r, k| r.get(k)).and_then(|r| r.as_f64());
            let Some(y) = y.filter(|y| y.is_finite()) else {
                return Err(bad(format!(
                    "panel {caption}: {} with --set {} has no number at `{}` in its results",
                    s.scene,
                    overrides.join(" --set "),
                    sw.key
                )));
            };
            (x_lo, x_hi, y_hi) = (x_lo.min(v), x_hi.max(v), y_hi.max(y));
            points.push([v, y]);
            d.points.push(DiagramPoint { name: s.legend.clone(), at: [v, y], marker: Marker::Circle, color });
        }
        d.lines.push(DiagramLine { name: s.legend.clone(), points, color, dashed: i % 2 == 1, fill_to: None });
    }
    let pad = 0.05 * (x_hi - x_lo).max(1e-9);
    d.x_range = (x_lo - pad, x_hi + pad);
    d.y_range = (0.0, 1.1 * y_hi.max(1e-9));
    Ok(d)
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

#[cfg(test)]
mod tests {
    use super::*;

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
}
