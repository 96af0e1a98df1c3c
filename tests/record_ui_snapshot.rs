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

/// The lesson panel on `lesson`'s step `step` with `prediction` (revealed when not empty).
fn lesson_frame(lesson: &str, step: usize, prediction: &str) -> (Vec<u8>, u32, u32) {
    let l = nhsim::lesson::shipped::load(lesson).unwrap();
    let mut session = nhsim::ui::LessonSession::new(l);
    session.go_to(step);
    session.loading = false;
    if !prediction.is_empty() {
        session.prediction = prediction.to_string();
        session.revealed = true;
    }
    let req = session.load_request(step).unwrap();
    let mut scene = req.source.load(&req.set).unwrap();
    let out = std::env::temp_dir().join(format!("nhsim-record-ui-lesson-{}-{step}", std::process::id()));
    let (width, height) = (1024, 576);
    let opts = RecordOptions {
        out_dir: out.clone(),
        frames: Some(1),
        width,
        height,
        ui: true,
        lesson: Some(session),
        ..Default::default()
    };
    record(&mut scene, &opts).unwrap_or_else(|e| panic!("{e}"));
    let frame = image::open(out.join("frame_00000.png")).unwrap_or_else(|e| panic!("{e}")).to_rgba8();
    std::fs::remove_dir_all(&out).unwrap();
    (frame.into_raw(), width, height)
}

#[test]
fn snapshot_lesson_panel_before_and_after_the_prediction() {
    // Before: the question and the choices, the Quantities and Table hidden. After: the answer
    // read from the run, the verdict and the explanation.
    let (before, w, h) = lesson_frame("ch4_brockett", 0, "");
    snapshot::check("record_ui_lesson_ch4_before", &before, w, h).unwrap_or_else(|e| panic!("{e}"));
    let (after, w, h) = lesson_frame("ch4_brockett", 0, "static_lqr");
    snapshot::check("record_ui_lesson_ch4_after", &after, w, h).unwrap_or_else(|e| panic!("{e}"));
}
