//! An image snapshot of the whole app layout as `record --ui` paints it: `ui::app_ui` on the
//! one offscreen canvas, around the 3D view, written as a PNG frame.
//!
//! The stored reference is 1024 × 576, above the 320 × 240 the guide keeps images at: the layout
//! has a 310-point controls panel and a 380-point plots panel, so at 320 × 240 only the controls
//! show, and at 800 × 450 the 3D view is a strip. 1024 × 576 is the smallest 16:9 size at which
//! both panels and the view are legible.
#![cfg(feature = "app")]

use std::path::PathBuf;

use nhsim::output::record::{record, RecordOptions};
use nhsim::render::snapshot;

#[test]
fn snapshot_record_ui_layout_of_the_parallel_parking_scene() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes").join("ch3_parallel_parking.toml");
    let mut scene = nhsim::scene::load_file(&path, &[]).unwrap_or_else(|e| panic!("{e}"));
    let out = std::env::temp_dir().join(format!("nhsim-record-ui-snapshot-{}", std::process::id()));
    let (width, height) = (1024, 576);
    let opts = RecordOptions {
        out_dir: out.clone(),
        fps: 30.0,
        frames: Some(1),
        width,
        height,
        ui: true,
        ..Default::default()
    };
    let summary = record(&mut scene, &opts).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(summary.frames, 1);
    let frame = image::open(out.join("frame_00000.png")).unwrap_or_else(|e| panic!("{e}")).to_rgba8();
    assert_eq!(frame.dimensions(), (width, height));
    let result = snapshot::check("record_ui_ch3_parallel_parking", frame.as_raw(), width, height);
    std::fs::remove_dir_all(&out).unwrap();
    result.unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn snapshot_record_ui_of_the_lie_bracket_geometry_from_above() {
    // Issue 21: the fields, brackets and one cycle's prediction drawn at the vehicles, the top
    // view, and the "What you see" panel under the view.
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes").join("ch2_lie_bracket.toml");
    let mut scene = nhsim::scene::load_file(&path, &[]).unwrap_or_else(|e| panic!("{e}"));
    let out = std::env::temp_dir().join(format!("nhsim-record-ui-lie-{}", std::process::id()));
    let (width, height) = (1024, 576);
    let opts = RecordOptions {
        out_dir: out.clone(),
        fps: 1.3,
        frames: Some(2),
        width,
        height,
        ui: true,
        top_view: true,
        ..Default::default()
    };
    record(&mut scene, &opts).unwrap_or_else(|e| panic!("{e}"));
    let frame = image::open(out.join("frame_00001.png")).unwrap_or_else(|e| panic!("{e}")).to_rgba8();
    let result = snapshot::check("record_ui_ch2_lie_bracket_top", frame.as_raw(), width, height);
    std::fs::remove_dir_all(&out).unwrap();
    result.unwrap_or_else(|e| panic!("{e}"));
}
