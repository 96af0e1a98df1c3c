//! Image snapshots of every shipped scene, rendered headless through the same Renderer and Target
//! the window uses (one pixel path). References live in tests/snapshots/; `UPDATE_SNAPSHOTS=1`
//! accepts new ones. The UAV search and moving-obstacle maps are in `tests/chapter_7.rs`.

use nhsim::render::{snapshot, Camera, Gpu, Renderer, Target, COLOR_FORMAT};
use nhsim::scene::load_file;
use nhsim::sim::draw::{DrawList, GlyphKind};
use std::path::PathBuf;

/// How a scene's camera is placed.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Framing {
    /// Fitted to the whole run, as `record` does.
    WholeRun,
    /// Fitted to the aircraft at the drawn time, with a margin, seen steeply from above: a
    /// formation's shape.
    Team,
}

/// Scene `name` drawn at `t_frac` of its horizon, the camera fitted to the whole run.
fn render_scene(name: &str, t_frac: f64) -> Vec<u8> {
    render_framed(name, t_frac, Framing::WholeRun)
}

/// Scene `name` drawn at `t_frac` of its horizon at 320x240, its camera placed by `framing`.
fn render_framed(name: &str, t_frac: f64, framing: Framing) -> Vec<u8> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes").join(format!("{name}.toml"));
    let loaded = load_file(&path, &[]).unwrap_or_else(|e| panic!("{e}"));
    let gpu = Gpu::headless_for_tests();
    let (w, h) = (320, 240);
    let target = Target::new(&gpu.device, w, h);
    let mut renderer = Renderer::new(&gpu.device, COLOR_FORMAT);
    let sc = &loaded.scenario;
    // Frame the whole run, as `record` does.
    let mut list = DrawList::default();
    let (mut lo, mut hi) = (glam::DVec3::splat(f64::INFINITY), glam::DVec3::splat(f64::NEG_INFINITY));
    for k in 0..=8 {
        sc.draw(sc.duration() * k as f64 / 8.0, &mut list);
        if let Some((a, b)) = list.bounds() {
            lo = lo.min(a);
            hi = hi.max(b);
        }
    }
    sc.draw(sc.duration() * t_frac, &mut list);
    if framing == Framing::Team {
        (lo, hi) = (glam::DVec3::splat(f64::INFINITY), glam::DVec3::splat(f64::NEG_INFINITY));
        for g in list.glyphs.iter().filter(|g| matches!(g.kind, GlyphKind::Aircraft { .. })) {
            let p = list.frame.display(g.p_in_world);
            lo = lo.min(p);
            hi = hi.max(p);
        }
        let margin = glam::DVec3::splat(((hi - lo).max_element() * 0.3).max(0.5));
        (lo, hi) = (lo - margin, hi + margin);
    }
    let mut camera = Camera::default();
    if framing == Framing::Team {
        camera.pitch = 1.2;
    }
    camera.fit(lo, hi);
    renderer.render(&gpu.device, &gpu.queue, &target, &list, &camera);
    let rgba = target.read_rgba(&gpu.device, &gpu.queue).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(rgba.len(), (w * h * 4) as usize);
    rgba
}

#[test]
fn snapshot_lie_bracket() {
    let rgba = render_scene("ch2_lie_bracket", 0.6);
    snapshot::check("scene_ch2_lie_bracket", &rgba, 320, 240).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn snapshot_parallel_parking() {
    let rgba = render_scene("ch3_parallel_parking", 0.5);
    snapshot::check("scene_ch3_parallel_parking", &rgba, 320, 240).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn snapshot_saturated_parking() {
    let rgba = render_scene("ch5_parking", 0.45);
    snapshot::check("scene_ch5_parking", &rgba, 320, 240).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn snapshot_comparison_chain_view() {
    let rgba = render_scene("ch4_compare", 0.1);
    snapshot::check("scene_ch4_compare", &rgba, 320, 240).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn snapshot_brockett_obstruction() {
    // The plane span{g1(0), g2(0)}, the arrows g1(0), g2(0) and the missing ±[g1, g2](0).
    let rgba = render_scene("ch4_brockett", 0.2);
    snapshot::check("scene_ch4_brockett", &rgba, 320, 240).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn snapshot_auv_multi_obstacle() {
    let rgba = render_scene("ch6_auv_multi_obstacle", 0.6);
    // Under water: the water background dominates (blue over red).
    let blue = rgba.chunks_exact(4).filter(|p| p[2] > p[0]).count();
    assert!(blue * 2 > rgba.len() / 4, "{blue} bluish pixels");
    snapshot::check("scene_ch6_auv_multi_obstacle", &rgba, 320, 240).unwrap_or_else(|e| panic!("{e}"));
}

/// Fraction of bluish pixels (blue over red): the water background of chapter 6.
fn bluish(rgba: &[u8]) -> f64 {
    rgba.chunks_exact(4).filter(|p| p[2] > p[0]).count() as f64 / (rgba.len() / 4) as f64
}

#[test]
fn snapshot_smooth_chained_form() {
    // Early, while the chained state falls from its large x3 and loops towards the origin.
    let rgba = render_scene("ch4_smooth", 0.25);
    snapshot::check("scene_ch4_smooth", &rgba, 320, 240).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn snapshot_saturated_case_1() {
    // Halfway: the path through the buffer zone past t1 and t2, the state near the origin.
    let rgba = render_scene("ch5_saturated_case1", 0.5);
    snapshot::check("scene_ch5_saturated_case1", &rgba, 320, 240).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn snapshot_saturated_case_2() {
    let rgba = render_scene("ch5_saturated_case2", 0.5);
    snapshot::check("scene_ch5_saturated_case2", &rgba, 320, 240).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn snapshot_auv_single_obstacle() {
    // Halfway: the AUV over the hill it plans around.
    let rgba = render_scene("ch6_auv_single_obstacle", 0.5);
    assert!(bluish(&rgba) > 0.5, "{} bluish", bluish(&rgba));
    snapshot::check("scene_ch6_auv_single_obstacle", &rgba, 320, 240).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn snapshot_auv_tracking() {
    // Halfway: the tracked path (NPS AUV II) beside the plan.
    let rgba = render_scene("ch6_auv_tracking", 0.5);
    assert!(bluish(&rgba) > 0.5, "{} bluish", bluish(&rgba));
    snapshot::check("scene_ch6_auv_tracking", &rgba, 320, 240).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn snapshot_formation_triangle() {
    // Halfway along the path, close to the team: the triangle holds.
    let rgba = render_framed("ch7_uav_formation_triangle", 0.5, Framing::Team);
    snapshot::check("scene_ch7_uav_formation_triangle", &rgba, 320, 240).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn snapshot_formation_two_column() {
    let rgba = render_framed("ch7_uav_formation_two_column", 0.5, Framing::Team);
    snapshot::check("scene_ch7_uav_formation_two_column", &rgba, 320, 240).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn snapshot_patrol() {
    // Halfway: both groups on their patrol circles.
    let rgba = render_scene("ch7_uav_patrol", 0.5);
    snapshot::check("scene_ch7_uav_patrol", &rgba, 320, 240).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn snapshot_auv_current_ekf() {
    // Halfway: the current's arrows, the vortex's centre, the 3σ ellipsoid of the estimate.
    let rgba = render_scene("ch8_auv_current_ekf", 0.5);
    assert!(bluish(&rgba) > 0.5, "{} bluish", bluish(&rgba));
    snapshot::check("scene_ch8_auv_current_ekf", &rgba, 320, 240).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn snapshot_formation_lossy_wind() {
    // Halfway: the wind's arrows over the map, the sensing graph with this period's lost links
    // dashed red.
    let rgba = render_scene("ch8_uav_formation_lossy_wind", 0.5);
    snapshot::check("scene_ch8_uav_formation_lossy_wind", &rgba, 320, 240).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn snapshot_formation_limits() {
    // The end: the red ring where UAV 1's envelope first reached into the second disc, its label,
    // and the UAVs circling the last waypoint (they cannot stop).
    let rgba = render_scene("ch8_uav_formation_limits", 1.0);
    snapshot::check("scene_ch8_uav_formation_limits", &rgba, 320, 240).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn snapshot_converging_obstacles() {
    // t = 300 s: four discs converging on the scattered team.
    let rgba = render_scene("ch8_uav_converging_obstacles", 0.5);
    snapshot::check("scene_ch8_uav_converging_obstacles", &rgba, 320, 240).unwrap_or_else(|e| panic!("{e}"));
}

/// Chapter 1 on physics: three lanes (dry, wet, ice) with their ghosts, patches of tyre tracks
/// coloured by slip, slip and force arrows.
#[test]
fn snapshot_car_physics_parking() {
    let rgba = render_scene("ch1_car_physics_parking", 0.85);
    snapshot::check("scene_ch1_car_physics_parking", &rgba, 320, 240).unwrap_or_else(|e| panic!("{e}"));
}

/// Chapter 1 on physics: the differential drive under chapter 4's law in three lanes, with
/// wheels, caster, tracks and the axle's slip and force arrows.
#[test]
fn snapshot_unicycle_physics() {
    let rgba = render_scene("ch1_unicycle_physics", 0.2);
    snapshot::check("scene_ch1_unicycle_physics", &rgba, 320, 240).unwrap_or_else(|e| panic!("{e}"));
}

/// Chapter 1 on physics: the hopper in flight mid-loop, its (1.2.3) ghost behind it.
#[test]
fn snapshot_hopper_physics() {
    let rgba = render_scene("ch1_hopper_physics", 0.6);
    snapshot::check("scene_ch1_hopper_physics", &rgba, 320, 240).unwrap_or_else(|e| panic!("{e}"));
}
