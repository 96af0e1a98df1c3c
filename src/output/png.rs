//! PNG files of rendered pixels: RGBA rows in, an RGB PNG (fast compression) out, written whole
//! or not at all. The recorder's workers and the figures write through [`write_png`].

use std::fs;
use std::io::BufWriter;
use std::path::Path;

use crate::output::atomic::tmp_path;
use crate::output::OutputError;

/// Encodes `rgba` as an RGB PNG (fast compression) under a temporary name, then renames it.
pub fn write_png(path: &Path, rgba: &[u8], rgb: &mut Vec<u8>, width: u32, height: u32) -> Result<(), OutputError> {
    use image::ImageEncoder;
    rgb.clear();
    rgb.reserve(rgba.len() / 4 * 3);
    for px in rgba.chunks_exact(4) {
        rgb.extend_from_slice(&px[..3]);
    }
    let tmp = tmp_path(path);
    let result = (|| {
        let file = fs::File::create(&tmp).map_err(|source| OutputError::Write { path: path.to_path_buf(), source })?;
        let mut w = BufWriter::with_capacity(1 << 20, file);
        let enc = image::codecs::png::PngEncoder::new_with_quality(
            &mut w,
            image::codecs::png::CompressionType::Fast,
            image::codecs::png::FilterType::Sub,
        );
        enc.write_image(rgb, width, height, image::ExtendedColorType::Rgb8).map_err(|e| match e {
            image::ImageError::IoError(source) => OutputError::Write { path: path.to_path_buf(), source },
            other => OutputError::Encode { path: path.to_path_buf(), message: other.to_string() },
        })?;
        let file =
            w.into_inner().map_err(|e| OutputError::Write { path: path.to_path_buf(), source: e.into_error() })?;
        file.sync_data().ok();
        drop(file);
        fs::rename(&tmp, path).map_err(|source| OutputError::Write { path: path.to_path_buf(), source })
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}
