//! Image snapshots of the shipped scenes, rendered headless through the same Renderer and Target
//! the window uses (one pixel path). References live in tests/snapshots/; `UPDATE_SNAPSHOTS=1`
//! accepts new ones.

use nhsim::render::{snapshot, Camera, Gpu, Renderer, Target, COLOR_FORMAT};
use nhsim::scene::load_file;
use nhsim::sim::draw::DrawList;
use std::path::PathBuf;

fn render_scene(name: &str, t_frac: f64) -> Vec<u8> {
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
    let mut camera = Camera::default();
    camera.fit(lo, hi);
    sc.draw(sc.duration() * t_frac, &mut list);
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
fn snapshot_auv_multi_obstacle() {
    let rgba = render_scene("ch6_auv_multi_obstacle", 0.6);
    // Under water: the water background dominates (blue over red).
    let blue = rgba.chunks_exact(4).filter(|p| p[2] > p[0]).count();
    assert!(blue * 2 > rgba.len() / 4, "{blue} bluish pixels");
    snapshot::check("scene_ch6_auv_multi_obstacle", &rgba, 320, 240).unwrap_or_else(|e| panic!("{e}"));
}
