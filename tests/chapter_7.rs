//! Chapter 7 through the scenes, as a user runs them: the search mission and formation flight,
//! their JSON and CSV outputs, the map drawing, the drag handles, bad input and a map snapshot.

use nhsim::scene::{load_file, load_str, LoadedScene};
use nhsim::sim::draw::{DrawList, GlyphKind};
use nhsim::sim::scenario::uav::results::{UavFormationResults, UavSearchResults};
use nhsim::sim::scenario::Results;
use nhsim::sim::uav::coverage::table_7_3_polygons;
use nhsim::sim::uav::polygon::{point_in_polygon, segments_intersect};
use std::path::PathBuf;
use std::sync::OnceLock;

const SCENES: [&str; 5] = [
    "ch7_uav_search.toml",
    "ch7_uav_formation_two_column.toml",
    "ch7_uav_formation_triangle.toml",
    "ch7_uav_patrol.toml",
    "ch7_uav_moving_obstacle.toml",
];

fn scene(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes").join(name)
}

fn load(name: &str, set: &[&str]) -> LoadedScene {
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    load_file(&scene(name), &set).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The search scene (the slow one), simulated once per test binary: its outputs are kept as
/// plain data, since a scenario is not `Sync`.
struct SearchOut {
    results: UavSearchResults,
    run: nhsim::sim::run::Run,
}

fn search_out() -> &'static SearchOut {
    static S: OnceLock<SearchOut> = OnceLock::new();
    S.get_or_init(|| {
        let t0 = std::time::Instant::now();
        let s = load("ch7_uav_search.toml", &[]);
        eprintln!("search scene loaded and simulated in {:?}", t0.elapsed());
        SearchOut { results: search(&s), run: s.scenario.run().clone() }
    })
}

/// The search results of a loaded scene.
fn search(s: &LoadedScene) -> UavSearchResults {
    s.scenario.results().uav_search().expect("search results").clone()
}

/// The formation results of a loaded scene.
fn formation(s: &LoadedScene) -> UavFormationResults {
    s.scenario.results().uav_formation().expect("formation results").clone()
}

/// (UAV count, envelope radius, least separation) of a search or formation scene.
fn team_figures(r: &Results) -> (usize, f64, f64) {
    match r {
        Results::UavSearch(s) => (s.uav_count, s.uav_radius, s.min_separation),
        Results::UavFormation(f) => (f.uav_count, f.uav_radius, f.min_separation),
        other => panic!("not a chapter-7 result: {other:?}"),
    }
}

fn csv(s: &LoadedScene) -> String {
    let mut out = Vec::new();
    s.scenario.run().write_csv(&mut out).unwrap();
    String::from_utf8(out).unwrap()
}

fn signal<'a>(s: &'a LoadedScene, name: &str) -> &'a [f64] {
    run_signal(s.scenario.run(), name)
}

fn run_signal<'a>(run: &'a nhsim::sim::run::Run, name: &str) -> &'a [f64] {
    &run.signal(name).unwrap_or_else(|| panic!("no signal {name}")).values
}

#[test]
fn every_chapter_7_scene_loads_runs_and_draws() {
    for name in SCENES {
        let s = &load(name, &[]);
        let sc = &s.scenario;
        assert!(sc.kind().starts_with("uav_"), "{name}: {}", sc.kind());
        let (q, radius, separation) = team_figures(&sc.results());
        assert!(q >= 6, "{name}: {q} UAVs");
        assert!(radius > 0.0);
        assert!(separation > 0.0);
        assert!(sc.run().first_non_finite().is_none(), "{name}");
        assert_eq!(sc.final_state().len(), 3 * q);
        let mut list = DrawList::default();
        for frac in [0.0, 0.5, 1.0] {
            sc.draw(frac * sc.duration(), &mut list);
            assert!(list.is_finite(), "{name} at {frac}");
            let aircraft = list.glyphs.iter().filter(|g| matches!(g.kind, GlyphKind::Aircraft { .. })).count();
            assert_eq!(aircraft, q, "{name}: one aircraft glyph per UAV");
            let (lo, hi) = list.bounds().unwrap();
            // The map of Table 7.1 is framed.
            assert!(lo.x <= 0.0 && lo.y <= 0.0 && hi.x >= 100.0 && hi.y >= 75.0, "{name}: {lo} {hi}");
        }
        assert!(!sc.plots().is_empty() && !sc.quantities().is_empty());
        for p in sc.plots() {
            for sig in &p.signals {
                assert!(sc.run().signal(sig).is_some(), "{name}: plot {} names missing {sig}", p.title);
            }
        }
        assert!(!sc.handles().is_empty(), "{name}: no drag handles");
    }
}

#[test]
fn the_search_visits_every_circle_covers_99_percent_and_avoids_the_polygons() {
    let s = search_out();
    let r = &s.results;
    eprintln!(
        "search: coverage {}, waypoints {}/{}, targets {}, min separation {}, clearance {}",
        r.coverage_fraction,
        r.waypoints_visited,
        r.waypoints_total,
        r.targets_found,
        r.min_separation,
        r.min_obstacle_clearance
    );
    assert!(r.coverage_fraction >= 0.99, "{}", r.coverage_fraction);
    assert_eq!(r.waypoints_visited, r.waypoints_total);
    assert_eq!(r.waypoints_total, r.cover_circles, "no circle dropped");
    assert_eq!(r.targets_found, 4);
    assert!(r.min_obstacle_clearance > 0.0, "{}", r.min_obstacle_clearance);
    assert!(r.min_separation > 2.0 * r.uav_radius);
    // Independent of the scenario's own metric: no sample inside a polygon of Table 7.3 and no
    // step crossing an edge.
    let polys = table_7_3_polygons();
    for i in 1..=6 {
        let (x, y) = (run_signal(&s.run, &format!("uav{i}.x")), run_signal(&s.run, &format!("uav{i}.y")));
        for k in 0..x.len() {
            let p = [x[k], y[k]];
            for poly in &polys {
                assert!(!point_in_polygon(p, poly), "UAV {i} inside a polygon at {p:?}");
                if k > 0 {
                    let p0 = [x[k - 1], y[k - 1]];
                    for e in 0..poly.len() {
                        assert!(
                            !segments_intersect(p0, p, poly[e], poly[(e + 1) % poly.len()]),
                            "UAV {i} crosses at {p:?}"
                        );
                    }
                }
            }
        }
    }
    // The counts over time end at the totals.
    assert_eq!(run_signal(&s.run, "search.waypoints_visited").last().copied(), Some(r.waypoints_visited as f64));
    assert_eq!(run_signal(&s.run, "search.targets_found").last().copied(), Some(4.0));
    // The CSV header: t, then x, y, θ, v, ω per UAV.
    let mut out = Vec::new();
    s.run.write_csv(&mut out).unwrap();
    let text = String::from_utf8(out).unwrap();
    assert!(text.lines().next().unwrap().starts_with(&csv_prefix(6)), "{}", text.lines().next().unwrap());
}

#[test]
fn formation_error_falls_below_1e3_of_its_start_on_the_triangle_and_two_columns() {
    for name in ["ch7_uav_formation_triangle.toml", "ch7_uav_formation_two_column.toml"] {
        let s = load(name, &[]);
        let r = formation(&s);
        let e = r.formation_error;
        eprintln!("{name}: error {e:?}, min separation {}", r.min_separation);
        assert!(e.initial > 1.0, "{name}: {e:?}");
        assert!(e.final_ < 1e-3 * e.initial, "{name}: {e:?}");
        assert!(e.max >= e.initial);
        assert!(r.min_separation > 2.0 * r.uav_radius, "{name}: {}", r.min_separation);
        // The recorded signal agrees with the metric and falls.
        let err = signal(&s, "formation.error");
        assert!((err[0] - e.initial).abs() < 1e-12);
        assert!(err[err.len() - 1] < 1e-3 * err[0]);
        let sep = signal(&s, "formation.min_separation");
        assert!(sep.iter().all(|d| *d > 2.0 * r.uav_radius));
        assert!(!r.min_obstacle_clearance.is_finite(), "no obstacles in {name}");
    }
}

#[test]
fn patrol_groups_circle_their_targets_in_triangles() {
    let s = load("ch7_uav_patrol.toml", &[]);
    let r = formation(&s);
    eprintln!("patrol: {r:?}");
    assert_eq!(r.uav_count, 6);
    assert_eq!(r.groups.len(), 2);
    for (name, g) in &r.groups {
        assert_eq!(g.uav_count, 3, "{name}");
        let e = g.formation_error;
        assert!(e.final_ < 1e-3 * e.initial, "{name}: {e:?}");
    }
    assert!(r.min_separation > 2.0 * r.uav_radius);
    // Each group ends on its circle of radius 8 about its target (within the slot offsets).
    for (first, c) in [(1, [30.0, 50.0]), (4, [72.0, 22.0])] {
        let x = *signal(&s, &format!("uav{first}.x")).last().unwrap();
        let y = *signal(&s, &format!("uav{first}.y")).last().unwrap();
        let d = (x - c[0]).hypot(y - c[1]);
        assert!((d - 8.0).abs() < 0.2, "UAV {first} at {d} mi from its target");
    }
}

#[test]
fn moving_discs_are_avoided_and_would_be_hit_without_the_elastic_layer() {
    let s = load("ch7_uav_moving_obstacle.toml", &[]);
    let r = formation(&s);
    eprintln!("moving: clearance {}, separation {}", r.min_obstacle_clearance, r.min_separation);
    assert!(r.min_obstacle_clearance > 0.0, "{}", r.min_obstacle_clearance);
    assert!(r.min_separation > 2.0 * r.uav_radius);
    let c = signal(&s, "formation.min_obstacle_clearance");
    assert!(c.iter().all(|v| *v > 0.0));
    // The discs do cross the team's path: with α = 0 (and ρ capped at ~0) a UAV runs into one.
    let bare = load("ch7_uav_moving_obstacle.toml", &["groups.team.alpha=0.0", "groups.team.rho_max=1e-9"]);
    let rb = formation(&bare);
    assert!(rb.min_obstacle_clearance < 0.0, "{}", rb.min_obstacle_clearance);
}

#[test]
fn csv_columns_are_t_then_x_y_theta_v_omega_per_uav() {
    let s = load("ch7_uav_formation_triangle.toml", &[]);
    let text = csv(&s);
    let header = text.lines().next().unwrap();
    assert!(header.starts_with(&csv_prefix(6)), "{header}");
    assert_eq!(text.lines().count(), s.scenario.run().len() + 1);
}

/// `t,uav1.x,uav1.y,uav1.theta,uav1.v,uav1.omega,uav2.x,...` for q UAVs.
fn csv_prefix(q: usize) -> String {
    let mut want = vec!["t".to_string()];
    for i in 1..=q {
        for c in ["x", "y", "theta", "v", "omega"] {
            want.push(format!("uav{i}.{c}"));
        }
    }
    want.join(",")
}

#[test]
fn seeded_switching_is_bit_reproducible_through_the_scene() {
    let a = csv(&load("ch7_uav_formation_triangle.toml", &["sim.duration=60.0"]));
    let b = csv(&load("ch7_uav_formation_triangle.toml", &["sim.duration=60.0"]));
    assert_eq!(a, b);
    let c = csv(&load("ch7_uav_formation_triangle.toml", &["sim.duration=60.0", "groups.team.seed=2"]));
    assert_ne!(a, c, "another seed switches differently");
}

#[test]
fn bad_input_names_the_field_and_the_line() {
    let text = std::fs::read_to_string(scene("ch7_uav_formation_triangle.toml")).unwrap();
    // An unknown key.
    let bad = text.replace("alpha = 0.5", "alhpa = 0.5");
    let e = load_str(&bad, "tri.toml", &[]).unwrap_err().to_string();
    assert!(e.contains("alhpa") && e.contains("tri.toml:"), "{e}");
    let line = text.lines().position(|l| l.starts_with("alpha = 0.5")).unwrap() + 1;
    assert!(e.contains(&format!("tri.toml:{line}:")), "{e}");
    // An out-of-range gain, in the file and through --set.
    let bad = text.replace("alpha = 0.5", "alpha = -2.0");
    let e = load_str(&bad, "tri.toml", &[]).unwrap_err().to_string();
    assert!(e.contains("groups.team.alpha") && e.contains(&format!("tri.toml:{line}:")), "{e}");
    let e = load_str(&text, "tri.toml", &["groups.team.offset_l=0.0".into()]).unwrap_err().to_string();
    assert!(e.contains("groups.team.offset_l") && e.contains("--set"), "{e}");
    // K_c must be row stochastic (7.3.6).
    let bad = text.replace("kc = [[0.0, 1.0], [1.0, 0.0]]", "kc = [[0.5, 0.6], [1.0, 0.0]]");
    let e = load_str(&bad, "tri.toml", &[]).unwrap_err().to_string();
    assert!(e.contains("groups.team.kc") && e.contains("row-stochastic"), "{e}");
    // The switching matrices are for six UAVs.
    let e = load_str(&text, "tri.toml", &["groups.team.starts=[[0.0, 0.0, 0.0]]".into()]).unwrap_err().to_string();
    assert!(e.contains("groups.team.starts") && e.contains("6 UAVs"), "{e}");
    // Fewer UAVs: only with range sensing, and no more than the starts.
    let e = load_str(&text, "tri.toml", &["uav_count=4".into()]).unwrap_err().to_string();
    assert!(e.contains("6 UAVs"), "{e}");
    let e = load_str(&text, "tri.toml", &["uav_count=9".into()]).unwrap_err().to_string();
    assert!(e.contains("uav_count"), "{e}");
    let four = load_str(&text, "tri.toml", &["uav_count=4".into(), "groups.team.sensing=\"range\"".into()]).unwrap();
    assert_eq!(formation(&four).uav_count, 4);
    // The core's dt is a [sim] key, not a group key.
    let bad = text.replace("[groups.team]\n", "[groups.team]\ndt = 0.1\n");
    let e = load_str(&bad, "tri.toml", &[]).unwrap_err().to_string();
    assert!(e.contains("dt"), "{e}");
    // Search: R_s out of range and too many UAVs.
    let text = std::fs::read_to_string(scene("ch7_uav_search.toml")).unwrap();
    let e = load_str(&text, "s.toml", &["search.sensing_radius=-1.0".into()]).unwrap_err().to_string();
    assert!(e.contains("search.sensing_radius"), "{e}");
    let e = load_str(&text, "s.toml", &["uav_count=7".into()]).unwrap_err().to_string();
    assert!(e.contains("uav_count"), "{e}");
    let e = load_str(&text, "s.toml", &["search.avoid.replan_period=2.5".into()]).unwrap_err().to_string();
    assert!(e.contains("search.avoid.replan_period") && e.contains("multiple of dt"), "{e}");
}

#[test]
fn dragging_a_waypoint_or_target_moves_the_run() {
    let mut s = load("ch7_uav_formation_triangle.toml", &["sim.duration=200.0"]);
    let sc = &mut s.scenario;
    let handles = sc.handles();
    let h = handles.iter().find(|h| h.label.contains("waypoint 2")).expect("a waypoint handle");
    let before = sc.final_state();
    let to = h.position + glam::DVec3::new(0.0, 6.0, 0.0);
    assert!(sc.drag_handle(h.id, to));
    let t0 = std::time::Instant::now();
    sc.simulate().unwrap();
    eprintln!("re-simulated after a drag in {:?}", t0.elapsed());
    let moved = sc.handles().into_iter().find(|g| g.id == h.id).unwrap();
    assert!((moved.position - to).length() < 1e-9);
    assert_ne!(before, sc.final_state());
    // A patrolled target: the group follows it.
    let mut p = load("ch7_uav_patrol.toml", &["sim.duration=100.0"]);
    let sc = &mut p.scenario;
    let h = sc.handles().into_iter().find(|h| h.label.contains("patrolled target")).unwrap();
    assert!(sc.drag_handle(h.id, h.position + glam::DVec3::new(-10.0, 0.0, 0.0)));
    let before = sc.final_state();
    sc.simulate().unwrap();
    assert!(sc.final_state()[0] < before[0] - 5.0);
}

#[test]
fn the_cli_runs_a_formation_scene_to_json_and_csv() {
    let d = std::env::temp_dir().join(format!("nhsim-ch7-cli-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let (json, csvp) = (d.join("o.json"), d.join("o.csv"));
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_nhsim"))
        .args(["run", "scenes/ch7_uav_patrol.toml", "--json", json.to_str().unwrap(), "--csv", csvp.to_str().unwrap()])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(j["scenario"], "uav_formation");
    for key in ["initial", "final", "max"] {
        assert!(j["formation_error"][key].is_number(), "{key}: {j}");
    }
    assert!(j["min_separation"].is_number());
    let header = std::fs::read_to_string(&csvp).unwrap().lines().next().unwrap().to_string();
    assert!(header.starts_with("t,uav1.x,uav1.y,uav1.theta,uav1.v,uav1.omega,uav2.x"), "{header}");
    std::fs::remove_dir_all(&d).unwrap();
}

#[cfg(feature = "app")]
mod images {
    use super::*;
    use nhsim::render::{snapshot, Gpu, Renderer, Target, COLOR_FORMAT};

    fn render_map(s: &LoadedScene, t_frac: f64) -> Vec<u8> {
        let gpu = Gpu::headless().unwrap_or_else(|e| panic!("{e}"));
        let (w, h) = (320, 240);
        let target = Target::new(&gpu.device, w, h);
        let mut renderer = Renderer::new(&gpu.device, COLOR_FORMAT);
        let sc = &s.scenario;
        let (lo, hi) = nhsim::render::run_bounds(sc.as_ref(), nhsim::render::FIT_SAMPLES).unwrap();
        let camera = nhsim::render::Camera::top_down(lo, hi, target.aspect());
        let mut list = DrawList::default();
        sc.draw(sc.duration() * t_frac, &mut list);
        renderer.render(&gpu.device, &gpu.queue, &target, &list, &camera);
        target.read_rgba(&gpu.device, &gpu.queue).unwrap_or_else(|e| panic!("{e}"))
    }

    #[test]
    fn snapshot_search_map() {
        let rgba = render_map(&load("ch7_uav_search.toml", &[]), 0.4);
        snapshot::check("scene_ch7_uav_search", &rgba, 320, 240).unwrap_or_else(|e| panic!("{e}"));
    }

    #[test]
    fn snapshot_moving_obstacle_map() {
        let rgba = render_map(&load("ch7_uav_moving_obstacle.toml", &[]), 0.45);
        snapshot::check("scene_ch7_uav_moving_obstacle", &rgba, 320, 240).unwrap_or_else(|e| panic!("{e}"));
    }
}

#[cfg(feature = "app")]
#[test]
fn the_chapter_7_map_figures_are_written() {
    use nhsim::output::figures::{chapter_7_figures, render_figures, FigureOptions};
    let out = std::env::var_os("NHSIM_CH7_FIGURES")
        .map(PathBuf::from)
        .unwrap_or_else(|| std::env::temp_dir().join(format!("nhsim-ch7-figures-{}", std::process::id())));
    let (w, h) = if std::env::var_os("NHSIM_CH7_FIGURES").is_some() { (1600, 1000) } else { (640, 400) };
    let opts = FigureOptions { out_dir: out.clone(), scenes_dir: Some(scene("")), width: w, height: h };
    let written = render_figures(&chapter_7_figures(), &opts).unwrap_or_else(|e| panic!("{e}"));
    let names: Vec<String> = written.iter().map(|p| p.file_name().unwrap().to_string_lossy().into_owned()).collect();
    assert_eq!(names, ["fig7_7.png", "fig7_8.png", "fig7_9.png", "fig7_10.png", "fig7_11.png"]);
    for p in &written {
        let img = image::open(p).unwrap().to_rgb8();
        assert_eq!(img.dimensions(), (w, h));
        // A map, not an empty panel: many coloured (UAV) pixels and the dark region outline.
        let coloured = img.pixels().filter(|q| q.0.iter().max().unwrap() - q.0.iter().min().unwrap() > 60).count();
        let dark = img.pixels().filter(|q| q.0.iter().all(|c| *c < 60)).count();
        assert!(coloured > 500 && dark > 200, "{}: {coloured} coloured, {dark} dark pixels", p.display());
    }
    if std::env::var_os("NHSIM_CH7_FIGURES").is_none() {
        std::fs::remove_dir_all(&out).unwrap();
    }
}

/// The largest difference of the UAV positions (x, y) between two runs of one scene, miles.
fn position_gap(a: &LoadedScene, b: &LoadedScene) -> f64 {
    let (ra, rb) = (a.scenario.run(), b.scenario.run());
    assert_eq!(ra.t, rb.t);
    let mut worst: f64 = 0.0;
    for s in &ra.signals {
        if s.name.ends_with(".x") || s.name.ends_with(".y") {
            let other = &rb.signal(&s.name).unwrap().values;
            for (x, y) in s.values.iter().zip(other) {
                worst = worst.max((x - y).abs());
            }
        }
    }
    worst
}

/// The formation runs are converged: a UAV far from its slot turns at tens of rad/s (ω = …/L
/// with L = 0.1 mi), and the sampling period is integrated in substeps of at most `max_turn`.
/// Twenty times finer substeps move no UAV by more than 1e-3 mi; one RK4 step per period (no
/// substeps, what the runs did before) is off by a mile in the first seconds.
#[test]
fn formation_runs_are_converged_in_their_substeps() {
    for name in ["ch7_uav_moving_obstacle.toml", "ch7_uav_formation_triangle.toml"] {
        let s = load(name, &[]);
        let fine = load(name, &["groups.team.max_turn=0.005"]);
        let gap = position_gap(&s, &fine);
        assert!(gap < 1e-3, "{name}: {gap} mi");
        let coarse = load(name, &["groups.team.max_turn=1000"]);
        let gap = position_gap(&coarse, &fine);
        assert!(gap > 0.1, "{name}: one step per period is {gap} mi off");
    }
}
