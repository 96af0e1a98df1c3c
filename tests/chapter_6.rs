//! Chapter 6 through the scenes, as a user runs them: the published plan of Table 6.1, the
//! missions checked independently with parry, torque-level tracking on the NPS AUV II, the JSON
//! and CSV outputs, the drawing, the hill handles, and bad input.

use glam::DVec3;
use nhsim::scene::{load_file, load_str};
use nhsim::sim::draw::{DrawList, Environment, GlyphKind, Surface, WorldFrame};
use nhsim::sim::scenario::auv::{AuvResults, TrackingResults};
use nhsim::sim::world::{parry_path_check, Hill, World};
use std::path::PathBuf;

fn scene(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes").join(name)
}

fn load(name: &str) -> nhsim::scene::LoadedScene {
    load_file(&scene(name), &[]).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The chapter-6 results of a loaded scene.
fn auv(s: &nhsim::scene::LoadedScene) -> AuvResults {
    s.scenario.results().auv().expect("chapter-6 results").clone()
}

/// The tracking figures of a tracking scene.
fn tracking(s: &nhsim::scene::LoadedScene) -> TrackingResults {
    auv(s).tracking.expect("tracking figures")
}

fn signal<'a>(s: &'a nhsim::scene::LoadedScene, name: &str) -> &'a [f64] {
    &s.scenario.run().signal(name).unwrap_or_else(|| panic!("no signal {name}")).values
}

/// The hills of a scene's `[[obstacles]]`, read back from the file (independently of the scenario).
fn hills_of(name: &str) -> World {
    let text = std::fs::read_to_string(scene(name)).unwrap();
    let doc: toml::Table = toml::from_str(&text).unwrap();
    let depth = doc["world"]["depth"].as_float().unwrap();
    let mut hills = Vec::new();
    for o in doc.get("obstacles").and_then(|o| o.as_array()).into_iter().flatten() {
        let g = |k: &str| o[k].as_float().unwrap();
        hills.push(Hill::new(g("xp"), g("yp"), g("zp"), g("m"), g("n")));
    }
    World { depth, hills, spheres: vec![] }
}

fn sig4(x: f64) -> String {
    format!("{x:.3e}")
}

#[test]
fn table_6_1_initial_plan_is_reproduced_and_the_hill_forces_one_replan() {
    let s = load("ch6_auv_single_obstacle.toml");
    let r = auv(&s);
    let plans = &r.plans;
    // Table 6.1's outcome: b4* = 3.217e-6, c4* = -1.0616e-4 (4 significant digits).
    assert_eq!(sig4(plans[0].b4), "3.217e-6");
    assert_eq!(sig4(plans[0].c4), "-1.062e-4");
    assert_eq!(plans[0].kind, "optimal");
    // The hill is unknown at the start, is sensed, and forces exactly one replan (Fig. 6.5).
    assert_eq!(plans.len(), 2, "{plans:?}");
    assert_ne!(plans[1].kind, "optimal");
    assert!(plans[1].reason.contains("hill 1"), "{}", plans[1].reason);
    let t1 = plans[1].t;
    assert!((5.0..=15.0).contains(&t1), "replanned at {t1} s");
    assert_eq!(r.collisions, 0);
    assert!(r.final_error < 1e-6);
}

/// The (b4, c4) plane of Fig. 6.4 follows the plan at the time cursor: before the replan the
/// optimum "*" alone (no hill known); after it, hill 1's forbidden region with the rejected
/// optimum "x" inside it and the chosen "+" just outside its boundary, and the contour ellipses.
#[test]
fn the_decision_plane_of_fig_6_4_shows_each_plan() {
    use nhsim::sim::draw::Marker;
    let s = load("ch6_auv_single_obstacle.toml");
    let plots = s.scenario.plots();
    let plane = plots.iter().find(|p| !p.diagrams.is_empty()).expect("a Fig. 6.4 plot");
    assert_eq!(plane.diagrams.len(), 2);
    let first = plane.diagram_at(0.0).unwrap();
    let marks: Vec<Marker> = first.points.iter().map(|p| p.marker).collect();
    assert_eq!(marks, [Marker::Star]);
    assert!(!first.lines.iter().any(|l| l.name.contains("hill")));
    let t1 = auv(&s).plans[1].t;
    let d = plane.diagram_at(t1 + 0.5).unwrap();
    assert_eq!(d.from, t1);
    assert!(d.caption.contains("plan 2 of 2"), "{}", d.caption);
    let at = |m: Marker| d.points.iter().find(|p| p.marker == m).unwrap_or_else(|| panic!("{m:?}")).at;
    let (x, plus) = (at(Marker::Cross), at(Marker::Plus));
    let boundary: Vec<[f64; 2]> =
        d.lines.iter().filter(|l| l.name.starts_with("hill 1")).flat_map(|l| l.points.clone()).collect();
    assert!(boundary.len() > 50, "{}", boundary.len());
    let c_at = |b: f64| {
        let w = boundary.windows(2).find(|w| w[0][0] <= b && b <= w[1][0]).expect("b4 under the boundary");
        let s = (b - w[0][0]) / (w[1][0] - w[0][0]);
        w[0][1] + s * (w[1][1] - w[0][1])
    };
    assert!(x[1] > c_at(x[0]), "the optimum is not in the forbidden region");
    let (c, span) = (c_at(plus[0]), d.y_range.1 - d.y_range.0);
    assert!(plus[1] < c + 1e-3 * span && plus[1] > c - 0.03 * span, "+ at {plus:?}, boundary {c}");
    assert!(d.lines.iter().filter(|l| l.name.contains("contours")).count() >= 3);
    for l in &d.lines {
        assert!(l.points.iter().flatten().all(|v| v.is_finite()), "{}", l.name);
    }
    assert!(d.x_label.starts_with("b4") && d.y_label.starts_with("c4"));
}

#[test]
fn published_missions_stay_outside_every_hill_and_in_the_water_checked_with_parry() {
    for name in ["ch6_auv_single_obstacle.toml", "ch6_auv_multi_obstacle.toml"] {
        let s = load(name);
        let (x, y, z) = (signal(&s, "x"), signal(&s, "y"), signal(&s, "z"));
        let t = &s.scenario.run().t;
        let pts: Vec<[f64; 3]> = (0..t.len()).map(|k| [x[k], y[k], z[k]]).collect();
        let world = hills_of(name);
        let c = parry_path_check(&world, t, &pts, 64, 512).unwrap();
        assert_eq!(c.not_clear, 0, "{name}: {c:?}");
        assert!(c.min_distance > 0.0, "{name}: {c:?}");
        assert!(c.depth_range.0 >= 0.0 && c.depth_range.1 <= world.depth, "{name}: {c:?}");
        // s of (6.1.3) per hill, recorded by the scenario, is positive outside the hill.
        for i in 1..=world.hills.len() {
            let s_i = signal(&s, &format!("hill{i}.s"));
            let xy_over = |k: usize| world.hills[i - 1].seabed_ellipse(world.depth).contains(x[k], y[k]);
            assert!((0..t.len()).filter(|&k| xy_over(k)).all(|k| s_i[k] > 0.0), "{name}: inside hill {i}");
        }
        let r = auv(&s);
        assert_eq!(r.collisions, 0, "{name}");
        assert!(r.min_clearance > 0.0 && r.min_depth >= 0.0 && r.max_depth <= 100.0);
    }
}

#[test]
fn multi_obstacle_mission_senses_as_the_text_says() {
    let s = load("ch6_auv_multi_obstacle.toml");
    let sensed = auv(&s).sensed;
    // Hill 1 is known a priori; hill 2 is sensed at the 12th second (section 6.3.2).
    assert!(sensed.iter().any(|e| e.obstacle == Some(0) && e.a_priori));
    let h2 = sensed.iter().find(|e| e.obstacle == Some(1)).expect("hill 2 sensed");
    assert_eq!(h2.t, 12.0);
    // Hill 4 is sensed and forces nothing ("no threat").
    let h4 = sensed.iter().find(|e| e.obstacle == Some(3)).expect("hill 4 sensed");
    assert!(h4.forced_replan.is_none());
}

#[test]
fn csv_has_the_issue_columns() {
    let s = load("ch6_auv_single_obstacle.toml");
    let mut buf = Vec::new();
    s.scenario.run().write_csv(&mut buf).unwrap();
    let text = String::from_utf8(buf).unwrap();
    let header = text.lines().next().unwrap();
    assert!(header.starts_with("t,x,y,z,phi,theta,psi,v,wx,wy,wz,"), "{header}");
    assert!(!text.contains("NaN") && !text.contains("inf"));
}

#[test]
fn tracking_on_the_nps_auv_ii_comes_onto_the_plan_within_the_actuator_limits() {
    let s = load("ch6_auv_tracking.toml");
    let mut buf = Vec::new();
    s.scenario.run().write_csv(&mut buf).unwrap();
    let text = String::from_utf8(buf).unwrap();
    let header = text.lines().next().unwrap();
    for col in ["x_d", "y_d", "z_d", "T", "delta_r", "delta_s", "delta_b"] {
        assert!(header.split(',').any(|c| c == col), "{col} missing: {header}");
    }
    let tr = tracking(&s);
    assert!(tr.inputs_within_limits);
    let e = signal(&s, "error");
    // From 37 m off the plan at rest: within 1 m at 33 s. The text's plan needs about 30° of stern
    // plane in its final pull-up; the constraint-aware planner picks one whose feedforward needs at
    // most 15° (75 % of ±20°), and the vehicle ends on it: within 0.3 m over the last 5 s.
    let run = s.scenario.run();
    let at = |t: f64| e[run.index_at(t)];
    assert!(e[0] > 30.0, "{}", e[0]);
    assert!(at(33.0) < 1.0, "{}", at(33.0));
    let tail = (run.index_at(35.0)..e.len()).map(|k| e[k]).fold(0.0, f64::max);
    assert!(tail <= 0.3, "{tail} m off the plan over the last 5 s");
    let plans = auv(&s).plans;
    assert_eq!(plans[0].kind, "limit_adjusted", "{}", plans[0].reason);
    assert!(plans[0].feasible.is_some_and(|f| f.feasible && f.needed.abs() <= 15f64.to_radians() + 1e-9));
    let fin = 20f64.to_radians();
    for name in ["delta_r", "delta_s", "delta_b"] {
        assert!(signal(&s, name).iter().all(|d| d.abs() <= fin + 1e-12), "{name}");
    }
    let (ds, db) = (signal(&s, "delta_s"), signal(&s, "delta_b"));
    assert!(ds.iter().zip(db).all(|(a, b)| (a + b).abs() < 1e-12), "δs = −δb");
    // The text's plan (the check off): the planes saturate in the pull-up and the vehicle ends
    // 2.27 m behind (the bounded error the text reports); with ±35° planes it ends on it.
    let off = ["tracking.feasibility.enabled=false".to_string()];
    let text = load_file(&scene("ch6_auv_tracking.toml"), &off).unwrap();
    assert_eq!(auv(&text).plans[0].kind, "optimal");
    let e = tracking(&text).final_position_error.expect("a final error");
    assert!((e - 2.27).abs() < 0.01, "{e}");
    let wide = [off[0].clone(), "tracking.vehicle.fin_max=0.61".to_string()];
    let wide = load_file(&scene("ch6_auv_tracking.toml"), &wide).unwrap();
    let e = tracking(&wide).final_position_error.expect("a final error");
    assert!(e < 0.5, "{e}");
}

/// The tracking scene's step (5 ms, a 200 Hz controller) is converged: the same run at 1 ms
/// follows the same path within 5 cm (where the rudder and planes saturate in the approach, a
/// sample earlier or later), to millimetres over the last 5 s, with the same final error.
#[test]
fn the_tracking_scene_is_converged_in_its_step() {
    let s = load("ch6_auv_tracking.toml");
    let fine = load_file(&scene("ch6_auv_tracking.toml"), &["mission.dt=0.001".to_string()]).unwrap();
    let (run, fine_run) = (s.scenario.run(), fine.scenario.run());
    assert!((run.t[1] - 0.005).abs() < 1e-12 && (fine_run.t[1] - 0.001).abs() < 1e-12);
    assert_eq!(fine_run.t.len(), 5 * (run.t.len() - 1) + 1);
    let (mut worst, mut tail): (f64, f64) = (0.0, 0.0);
    for name in ["x", "y", "z"] {
        let (a, b) = (signal(&s, name), signal(&fine, name));
        for (k, v) in a.iter().enumerate() {
            assert!((run.t[k] - fine_run.t[5 * k]).abs() < 1e-9);
            worst = worst.max((v - b[5 * k]).abs());
            if run.t[k] >= 35.0 {
                tail = tail.max((v - b[5 * k]).abs());
            }
        }
    }
    assert!(worst < 0.05 && worst > 0.0, "path moves by {worst} m between dt = 5 ms and 1 ms");
    assert!(tail < 2e-3, "path moves by {tail} m over the last 5 s between dt = 5 ms and 1 ms");
    let e = |s: &nhsim::scene::LoadedScene| tracking(s).final_position_error.expect("a final error");
    assert!((e(&s) - e(&fine)).abs() < 1e-3, "{} vs {}", e(&s), e(&fine));
}

#[test]
fn the_view_is_the_underwater_world() {
    let s = load("ch6_auv_single_obstacle.toml");
    let mut l = DrawList::default();
    s.scenario.draw(12.0, &mut l);
    assert_eq!(l.frame, WorldFrame::ZDown);
    assert!(matches!(l.environment, Environment::Underwater { depth } if depth == 100.0));
    assert!(l.is_finite());
    // Seabed, the hill, the translucent sea surface.
    let meshes: Vec<&Surface> = l.surfaces.iter().filter(|s| matches!(s, Surface::Mesh { .. })).collect();
    assert_eq!(meshes.len(), 3);
    assert!(meshes.iter().any(|m| matches!(m, Surface::Mesh { color, .. } if color[3] < 1.0)));
    // The AUV points along its path: body x is the direction of travel.
    let auv = l.glyphs.iter().find(|g| matches!(g.kind, GlyphKind::Auv { .. })).expect("AUV drawn");
    let run = s.scenario.run();
    let k = run.index_at(12.0);
    let p = |n: &str, k: usize| run.signal(n).unwrap().values[k];
    let dir = DVec3::new(p("x", k + 1) - p("x", k - 1), p("y", k + 1) - p("y", k - 1), p("z", k + 1) - p("z", k - 1));
    let body_x = auv.world_from_body * DVec3::X;
    assert!(body_x.dot(dir.normalize()) > 0.999, "{body_x} vs {dir}");
    // The sensing sphere is translucent and the hill has been sensed (coloured) by 12 s.
    assert!(l
        .glyphs
        .iter()
        .any(|g| matches!(g.kind, GlyphKind::Marker { radius } if radius == 20.0) && g.color[3] < 1.0));
    let mut before = DrawList::default();
    s.scenario.draw(0.0, &mut before);
    let hill_color = |l: &DrawList| match &l.surfaces[1] {
        Surface::Mesh { color, .. } => *color,
        _ => panic!(),
    };
    assert_ne!(hill_color(&before), hill_color(&l));
}

#[test]
fn dragging_a_hill_moves_it_and_replans() {
    let mut s = load("ch6_auv_single_obstacle.toml");
    let h = s.scenario.handles();
    assert_eq!(h.len(), 1);
    // Handles are in display coordinates (z up): the peak at depth 36 shows at z = −36.
    assert!((h[0].position - DVec3::new(50.0, -50.0, -36.0)).length() < 1e-12);
    // Move the hill far off the path: the first plan no longer collides.
    assert!(s.scenario.drag_handle(0, DVec3::new(50.0, -5.0, -36.0)));
    s.scenario.simulate().unwrap();
    let plans = auv(&s).plans;
    assert_eq!(plans.len(), 1, "{plans:?}");
}

#[test]
fn hills_can_be_added_and_removed() {
    let mut s = load("ch6_auv_multi_obstacle.toml");
    let labels: Vec<String> = s.scenario.actions().into_iter().map(|a| a.label).collect();
    assert_eq!(labels, ["add hill", "add sphere", "remove 1", "remove 2", "remove 3", "remove 4"]);
    // Remove hill 1 (known a priori): four obstacles become three, nothing is known at the start.
    assert!(s.scenario.act(2));
    s.scenario.simulate().unwrap();
    assert_eq!(s.scenario.handles().len(), 3);
    let sensed = auv(&s).sensed;
    assert!(sensed.iter().all(|e| !e.a_priori), "{sensed:?}");
    // Add one: it appears midway between start and goal, and the mission still avoids it.
    assert!(s.scenario.act(0));
    s.scenario.simulate().unwrap();
    let h = s.scenario.handles();
    assert_eq!(h.len(), 4);
    assert!((h[3].position - DVec3::new(50.0, -50.0, -50.0)).length() < 1e-9, "{:?}", h[3].position);
    assert_eq!(auv(&s).collisions, 0);
    assert!(!s.scenario.act(99));
}

#[test]
fn a_sphere_can_be_added_and_is_avoided() {
    // Table 6.1's scene with its hill removed ("remove 1") and a sphere added on the straight
    // path midway (the panel's "add sphere"): sensing it forces a replan round it.
    let mut s = load("ch6_auv_single_obstacle.toml");
    assert!(s.scenario.act(2));
    assert!(s.scenario.act(1));
    let labels: Vec<String> = s.scenario.actions().into_iter().map(|a| a.label).collect();
    assert_eq!(labels, ["add hill", "add sphere", "remove 1"]);
    s.scenario.simulate().unwrap();
    let h = s.scenario.handles();
    assert_eq!(h.len(), 1);
    // Midway between (10, 10, 10) and (90, 90, 90); z down is shown up (x, −y, −z).
    assert!((h[0].position - DVec3::new(50.0, -50.0, -50.0)).length() < 1e-9, "{:?}", h[0].position);
    let r = auv(&s);
    assert_eq!(r.collisions, 0);
    assert!(r.min_clearance > 0.0, "{}", r.min_clearance);
    let plans = &r.plans;
    assert_eq!(plans.len(), 2, "{plans:?}");
    assert!(plans[1].reason.starts_with("sphere 1 sensed"), "{}", plans[1].reason);
    // No hill is left: no (empty) plot of s per hill; the clearance plot stays.
    let titles: Vec<String> = s.scenario.plots().into_iter().map(|p| p.title).collect();
    assert!(!titles.iter().any(|t| t.contains("per hill")), "{titles:?}");
    assert!(titles.iter().any(|t| t.contains("Clearance")), "{titles:?}");
    // Its Fig. 6.4 plane shades the sphere's region; the replan (from where the sphere was sensed)
    // is optimal, so its "*" lies outside that region.
    assert_eq!(plans[1].kind, "optimal");
    let plots = s.scenario.plots();
    let d = plots.iter().find_map(|p| p.diagrams.get(1)).expect("the replan's plane");
    let star = d.points.iter().find(|p| p.marker == nhsim::sim::draw::Marker::Star).expect("*").at;
    let sphere: Vec<&Vec<[f64; 2]>> =
        d.regions.iter().filter(|r| r.name.starts_with("sphere 1")).map(|r| &r.points).collect();
    assert!(sphere.len() > 10, "{} pieces", sphere.len());
    // Inside a convex polygon: on the same side of every edge.
    let inside = |poly: &[[f64; 2]], p: [f64; 2]| {
        let side = |k: usize| {
            let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
            (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])
        };
        (0..poly.len()).all(|k| side(k) >= 0.0) || (0..poly.len()).all(|k| side(k) <= 0.0)
    };
    assert!(!sphere.iter().any(|poly| inside(poly, star)), "the optimum {star:?} is drawn inside the sphere");
    assert!(!s.scenario.act(3));
}

#[test]
fn bad_chapter_6_input_is_a_clear_error() {
    let base = std::fs::read_to_string(scene("ch6_auv_single_obstacle.toml")).unwrap();
    let cases = [
        // A typo in a hill's field.
        (base.replace("zp = 36.0", "zq = 36.0"), "zq"),
        // x_f = x_0: the family (6.2.2) is singular.
        (base.replace("x = 90.0", "x = 10.0"), "x"),
        // A hill whose peak is below the seabed.
        (base.replace("zp = 36.0", "zp = 120.0"), "zp"),
        // An a priori index that names no obstacle.
        (base.replace("title = ", "a_priori = [3]\ntitle = "), "a_priori.0"),
        // T_s not a whole number of steps.
        (base.replace("dt = 0.01 ", "dt = 0.3 "), "dt"),
    ];
    for (text, field) in cases {
        let e = match load_str(&text, "bad.toml", &[]) {
            Ok(_) => panic!("accepted a bad scene naming {field}"),
            Err(e) => e.to_string(),
        };
        assert!(e.contains("bad.toml") && e.contains(field), "{field}: {e}");
    }
}
