//! Image snapshot tests: compare a rendered RGBA image with `tests/snapshots/<name>.png`.
//!
//! Software rasterisers differ slightly between Mesa versions, so a pixel counts as different
//! only when one of its channels differs by more than [`PIXEL_THRESHOLD`], and the check fails
//! only when more than [`MAX_DIFF_FRACTION`] of the pixels differ. On failure `<name>.new.png`
//! (what was rendered) and `<name>.diff.png` (differing pixels in red over a faded reference) are
//! written beside the reference. With `UPDATE_SNAPSHOTS=1` the reference is (over)written and the
//! check passes. A missing reference fails.

use std::path::{Path, PathBuf};

/// A pixel differs when some channel differs by more than this many counts (of 255).
pub const PIXEL_THRESHOLD: u8 = 24;
/// The check fails when more than this fraction of the pixels differ.
pub const MAX_DIFF_FRACTION: f64 = 0.005;

/// The folder of the stored references: `<crate>/tests/snapshots`.
pub fn snapshot_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests").join("snapshots")
}

/// True when `UPDATE_SNAPSHOTS` asks to accept new references.
fn updating() -> bool {
    std::env::var("UPDATE_SNAPSHOTS").is_ok_and(|v| !v.is_empty() && v != "0")
}

/// Writes tightly packed RGBA8 as a PNG.
fn save(path: &Path, rgba: &[u8], width: u32, height: u32) -> Result<(), String> {
    image::save_buffer(path, rgba, width, height, image::ExtendedColorType::Rgba8)
        .map_err(|e| format!("could not write {}: {e}", path.display()))
}

/// Counts the pixels of `a` and `b` (same size, RGBA8) that differ by more than
/// [`PIXEL_THRESHOLD`] in some channel; also returns the largest channel difference.
pub fn count_differences(a: &[u8], b: &[u8]) -> (usize, u8) {
    let mut count = 0;
    let mut worst = 0u8;
    for (pa, pb) in a.chunks_exact(4).zip(b.chunks_exact(4)) {
        let d = pa.iter().zip(pb).map(|(x, y)| x.abs_diff(*y)).max().unwrap_or(0);
        worst = worst.max(d);
        if d > PIXEL_THRESHOLD {
            count += 1;
        }
    }
    (count, worst)
}

/// Differing pixels in red over a faded grey copy of the reference.
fn diff_image(reference: &[u8], actual: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(reference.len());
    for (pr, pa) in reference.chunks_exact(4).zip(actual.chunks_exact(4)) {
        let d = pr.iter().zip(pa).map(|(x, y)| x.abs_diff(*y)).max().unwrap_or(0);
        if d > PIXEL_THRESHOLD {
            out.extend_from_slice(&[255, 0, 0, 255]);
        } else {
            let g = (u32::from(pr[0]) + u32::from(pr[1]) + u32::from(pr[2])) / 3;
            let g = (128 + g / 2) as u8;
            out.extend_from_slice(&[g, g, g, 255]);
        }
    }
    out
}

/// Compares `rgba` (`width` × `height`, tightly packed RGBA8) with the reference `name`.png;
/// see the module docs for the rules. The error says what differed and where the images are.
pub fn check(name: &str, rgba: &[u8], width: u32, height: u32) -> Result<(), String> {
    let expected_len = width as usize * height as usize * 4;
    if rgba.len() != expected_len {
        return Err(format!("snapshot {name}: got {} bytes, expected {width}x{height}x4 = {expected_len}", rgba.len()));
    }
    let dir = snapshot_dir();
    let reference = dir.join(format!("{name}.png"));
    let new = dir.join(format!("{name}.new.png"));
    let diff = dir.join(format!("{name}.diff.png"));
    std::fs::create_dir_all(&dir).map_err(|e| format!("could not create {}: {e}", dir.display()))?;
    if updating() {
        save(&reference, rgba, width, height)?;
        let _ = std::fs::remove_file(&new);
        let _ = std::fs::remove_file(&diff);
        return Ok(());
    }
    if !reference.exists() {
        save(&new, rgba, width, height)?;
        return Err(format!(
            "snapshot reference {} is missing (this render is in {}); create it by running the \
             test with UPDATE_SNAPSHOTS=1 and commit the PNG",
            reference.display(),
            new.display()
        ));
    }
    let stored =
        image::open(&reference).map_err(|e| format!("could not read {}: {e}", reference.display()))?.to_rgba8();
    if stored.dimensions() != (width, height) {
        save(&new, rgba, width, height)?;
        return Err(format!(
            "snapshot {name}: reference is {}x{}, render is {width}x{height} (render in {}); \
             rerun with UPDATE_SNAPSHOTS=1 to accept",
            stored.width(),
            stored.height(),
            new.display()
        ));
    }
    let (count, worst) = count_differences(stored.as_raw(), rgba);
    let total = width as usize * height as usize;
    let allowed = (total as f64 * MAX_DIFF_FRACTION).floor() as usize;
    if count > allowed {
        save(&new, rgba, width, height)?;
        save(&diff, &diff_image(stored.as_raw(), rgba), width, height)?;
        return Err(format!(
            "snapshot {name}: {count} of {total} pixels differ by more than {PIXEL_THRESHOLD} \
             (allowed {allowed}, largest channel difference {worst}); see {} and {}; rerun with \
             UPDATE_SNAPSHOTS=1 to accept",
            new.display(),
            diff.display()
        ));
    }
    let _ = std::fs::remove_file(&new);
    let _ = std::fs::remove_file(&diff);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn threshold_and_count() {
        let a = vec![100u8; 4 * 10];
        let mut b = a.clone();
        b[0] = 100 + PIXEL_THRESHOLD; // at the threshold: same
        b[4] = 101 + PIXEL_THRESHOLD; // above: different
        b[9] = 0; // far off: different
        assert_eq!(count_differences(&a, &b), (2, 100));
    }

    #[test]
    fn wrong_size_is_an_error() {
        assert!(check("render_unit_wrong_size", &[0; 12], 2, 2).is_err());
    }
}
