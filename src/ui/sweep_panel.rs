//! The sweep panel (issue 19, section 2): pick two parameters and a metric, and a map of the
//! metric over them fills on background threads ([`crate::sweep::live`]) while the app stays
//! usable; it restarts when any parameter changes (a dragged gain, a moved start); hovering a
//! cell shows its values, clicking it loads that run into the main view. For the chained
//! stabilisers the default map is the basin of attraction: the settling time over two
//! initial-state coordinates.

use std::sync::Arc;

use crate::scene::SceneSource;
use crate::sim::scenario::Scenario;
use crate::sweep::engine::SceneText;
use crate::sweep::live::{self, LiveSpec, LiveSweep, RealParam, Snapshot};
use crate::sweep::map::{Axis, Heatmap};
use crate::sweep::row::{flatten, Cell};

use super::sweep_plot;

/// Cells per side the panel offers.
const SIZES: [usize; 3] = [16, 32, 64];

/// What a map was started from: the parameters, the two axes, the metric, the ranges, the size.
type MapKey = (Snapshot, usize, usize, String, (f64, f64), (f64, f64), usize);

/// The panel's state between frames.
#[derive(Default)]
pub struct SweepPanel {
    /// Fill the map (off: no threads run).
    pub enabled: bool,
    scene: Option<Arc<SceneText>>,
    scene_label: String,
    params: Vec<RealParam>,
    metrics: Vec<String>,
    /// The horizontal and vertical parameters (real indices) and the metric.
    x: usize,
    y: usize,
    metric: String,
    /// The horizontal range.
    pub x_range: (f64, f64),
    /// The vertical range.
    pub y_range: (f64, f64),
    /// Cells per side.
    pub size: usize,
    /// What the running map was started from.
    started: Option<MapKey>,
    live: Option<LiveSweep>,
    marked: Option<(usize, usize)>,
}

impl SweepPanel {
    /// The map's progress: cells made and cells in all (`None` before it starts).
    pub fn progress(&self) -> Option<(usize, usize)> {
        self.live.as_ref().map(|l| (l.done, l.values.len()))
    }

    /// Cell `(i, j)`'s metric, once made.
    pub fn cell(&self, i: usize, j: usize) -> Option<Result<f64, String>> {
        self.live.as_ref().and_then(|l| l.values.get(j * l.nx + i).cloned().flatten())
    }

    /// The parameters (scene paths) and the metric mapped.
    pub fn mapped(&self) -> (String, String, String) {
        let path = |k: usize| self.params.get(k).map_or(String::new(), |p| p.path.clone());
        (path(self.x), path(self.y), self.metric.clone())
    }
}

fn default_range(p: &RealParam) -> (f64, f64) {
    let half = p.value.abs().max(1.0) * 2.0;
    ((p.value - half).max(p.min), (p.value + half).min(p.max))
}

fn values(range: (f64, f64), n: usize) -> Vec<f64> {
    (0..n).map(|i| (range.0 * (n - 1 - i) as f64 + range.1 * i as f64) / (n - 1) as f64).collect()
}

impl SweepPanel {
    /// Re-reads the scene's parameters and metrics when the scene changed.
    fn refresh(&mut self, source: &SceneSource, scenario: &mut dyn Scenario) {
        let label = source.label();
        if self.scene_label == label && self.scene.is_some() {
            return;
        }
        *self = SweepPanel { enabled: self.enabled, size: self.size, ..SweepPanel::default() };
        self.scene_label = label;
        self.scene = SceneText::read(source).ok().map(Arc::new);
        let (_, params) = live::snapshot(scenario.params());
        let summary = crate::scene::scenario_summary(scenario, &source.name());
        self.metrics = flatten(&summary)
            .into_iter()
            .filter(|(_, c)| matches!(c, Cell::Number(_) | Cell::Bool(_) | Cell::Empty))
            .map(|(k, _)| k)
            .collect();
        let pick = |prefix: &[&str], skip: Option<usize>| {
            params
                .iter()
                .find(|p| prefix.iter().any(|x| p.path.starts_with(x)) && Some(p.index) != skip && p.value != 0.0)
        };
        let first = pick(&["initial_state", "vehicle.start", "start"], None)
            .or_else(|| params.iter().find(|p| !p.path.starts_with("sim.")))
            .map_or(0, |p| p.index);
        let second = pick(&["initial_state", "vehicle.start", "start"], Some(first))
            .or_else(|| params.iter().find(|p| !p.path.starts_with("sim.") && p.index != first))
            .map_or(0, |p| p.index);
        // x1(0) = 0 of the chapter-4 scenes is singular: sweep the next two coordinates.
        let (first, second) = match params.iter().find(|p| p.path == "initial_state.1") {
            Some(p1) if params.iter().any(|p| p.path == "initial_state.2") => {
                (p1.index, params.iter().find(|p| p.path == "initial_state.2").map_or(second, |p| p.index))
            }
            _ => (first, second),
        };
        self.x = first;
        self.y = second;
        self.metric = ["settling_time_2pct", "min_clearance", "formation_error.final", "final_error"]
            .iter()
            .find(|m| self.metrics.iter().any(|k| k == *m))
            .map(|m| m.to_string())
            .or_else(|| self.metrics.first().cloned())
            .unwrap_or_default();
        self.size = if self.size == 0 { SIZES[1] } else { self.size };
        self.x_range = params.get(self.x).map_or((-1.0, 1.0), default_range);
        self.y_range = params.get(self.y).map_or((-1.0, 1.0), default_range);
        self.params = params;
    }
}

/// The sweep panel for `scenario` (of `source`). Returns true when a clicked cell changed the
/// scenario's parameters (the caller re-simulates).
pub fn sweep_panel_ui(
    ui: &mut egui::Ui,
    panel: &mut SweepPanel,
    source: &SceneSource,
    scenario: &mut dyn Scenario,
) -> bool {
    panel.refresh(source, scenario);
    if panel.params.len() < 2 || panel.metrics.is_empty() {
        ui.weak("this scene has no two real parameters and a numeric result to map");
        return false;
    }
    ui.checkbox(&mut panel.enabled, "map").on_hover_text("fill the map on background threads");
    let param_combo = |ui: &mut egui::Ui, id: &str, sel: &mut usize, range: &mut (f64, f64), params: &[RealParam]| {
        let before = *sel;
        egui::ComboBox::from_id_salt(id)
            .width(ui.available_width() - 8.0)
            .selected_text(params.get(*sel).map_or("", |p| p.label.as_str()))
            .show_ui(ui, |ui| {
                for p in params {
                    ui.selectable_value(sel, p.index, &p.label);
                }
            });
        if *sel != before {
            *range = params.get(*sel).map_or(*range, default_range);
        }
        ui.horizontal(|ui| {
            ui.add(egui::DragValue::new(&mut range.0).speed(0.01).prefix("from "));
            ui.add(egui::DragValue::new(&mut range.1).speed(0.01).prefix("to "));
        });
    };
    ui.label("horizontal");
    param_combo(ui, "sweep x", &mut panel.x, &mut panel.x_range, &panel.params);
    ui.label("vertical");
    param_combo(ui, "sweep y", &mut panel.y, &mut panel.y_range, &panel.params);
    ui.horizontal(|ui| {
        egui::ComboBox::from_id_salt("sweep metric").selected_text(&panel.metric).show_ui(ui, |ui| {
            for m in &panel.metrics {
                ui.selectable_value(&mut panel.metric, m.clone(), m);
            }
        });
        egui::ComboBox::from_id_salt("sweep size").selected_text(format!("{0}×{0}", panel.size)).show_ui(ui, |ui| {
            for s in SIZES {
                ui.selectable_value(&mut panel.size, s, format!("{s}×{s}"));
            }
        });
    });
    for r in [&mut panel.x_range, &mut panel.y_range] {
        if !(r.0.is_finite() && r.1.is_finite()) || r.1 <= r.0 {
            *r = (r.0.min(r.1), r.0.min(r.1) + 1.0);
        }
    }
    if !panel.enabled {
        panel.live = None;
        panel.started = None;
        return false;
    }
    let (snap, _) = live::snapshot(scenario.params());
    let key = (snap, panel.x, panel.y, panel.metric.clone(), panel.x_range, panel.y_range, panel.size);
    let Some(scene) = panel.scene.clone() else {
        ui.weak("the scene file cannot be read");
        return false;
    };
    if panel.started.as_ref() != Some(&key) {
        let live = panel.live.get_or_insert_with(|| LiveSweep::new(crate::sweep::pool::available_threads()));
        live.start(LiveSpec {
            scene,
            snapshot: Arc::new(key.0.clone()),
            x: (panel.x, values(panel.x_range, panel.size)),
            y: (panel.y, values(panel.y_range, panel.size)),
            metric: panel.metric.clone(),
        });
        panel.started = Some(key);
        panel.marked = None;
    }
    let Some(live) = panel.live.as_mut() else { return false };
    live.poll();
    if live.running() {
        ui.ctx().request_repaint();
    }
    let axis = |p: usize, range: (f64, f64)| {
        let coords = values(range, panel.size);
        Axis {
            path: panel.params.get(p).map_or(String::new(), |p| p.path.clone()),
            labels: coords.iter().map(|v| format!("{v}")).collect(),
            coords,
        }
    };
    let map = Heatmap {
        metric: panel.metric.clone(),
        x: axis(panel.x, panel.x_range),
        y: axis(panel.y, panel.y_range),
        values: live.display(),
    };
    let range = sweep_plot::value_range(&map.values);
    let w = ui.available_width();
    let pointer = sweep_plot::heatmap_ui(ui, "sweep panel map", &map, range, panel.marked, egui::vec2(w, w * 0.8));
    let status = match (live.full_s, live.first_s) {
        (Some(t), _) => format!("{} cells in {t:.1} s", live.values.len()),
        (None, Some(t)) => format!("{} of {} cells (first after {:.2} s)", live.done, live.values.len(), t),
        (None, None) => "starting…".into(),
    };
    ui.weak(status);
    if let Some((i, j)) = pointer.hovered {
        let k = j * map.x.len() + i;
        let text = match live.values.get(k) {
            Some(Some(Ok(v))) => format!("{} = {}", panel.metric, sweep_plot::short(*v)),
            Some(Some(Err(e))) => format!("no value: {e}"),
            _ => "not made yet".into(),
        };
        ui.label(format!("{} = {}, {} = {}: {text}", map.x.path, map.x.labels[i], map.y.path, map.y.labels[j]));
    }
    if let Some((i, j)) = pointer.clicked {
        panel.marked = Some((i, j));
        let set = [(panel.x, map.x.coords[i]), (panel.y, map.y.coords[j])];
        if live::apply(scenario.params(), None, &set) {
            // The map itself stays: the clicked values are inside it (restarting would only
            // remake the same cells), so the key follows the new parameters.
            let (snap, _) = live::snapshot(scenario.params());
            if let Some(k) = panel.started.as_mut() {
                k.0 = snap;
            }
            return true;
        }
    }
    false
}
