//! PNG files of rendered pixels: RGBA rows in, an RGB PNG (fast compression) out, written whole
//! or not at all through [`OutputFile`]. The recorder's workers and the figures write through
//! [`write_png`].

use std::path::Path;

use crate::output::atomic::OutputFile;
use crate::output::OutputError;

/// Encodes `rgba` (`width` × `height`, tightly packed) as an RGB PNG into `path`; `rgb` is a
/// scratch buffer kept between calls.
pub fn write_png(path: &Path, rgba: &[u8], rgb: &mut Vec<u8>, width: u32, height: u32) -> Result<(), OutputError> {
    use image::ImageEncoder;
    rgb.clear();
    rgb.reserve(rgba.len() / 4 * 3);
    for px in rgba.chunks_exact(4) {
        rgb.extend_from_slice(&px[..3]);
    }
    let mut file = OutputFile::create(path)?;
    let encoder = image::codecs::png::PngEncoder::new_with_quality(
        &mut file,
        image::codecs::png::CompressionType::Fast,
        image::codecs::png::FilterType::Sub,
    );
    encoder.write_image(rgb, width, height, image::ExtendedColorType::Rgb8).map_err(|e| match e {
        image::ImageError::IoError(source) => OutputError::Write { path: path.to_path_buf(), source },
        other => OutputError::Encode { path: path.to_path_buf(), message: other.to_string() },
    })?;
    file.commit()
}

/// Encodes `rgba` (`width` × `height`, tightly packed) as an RGB PNG in memory (the app's "save
/// frame", which the web page offers as a download).
pub fn encode_png(rgba: &[u8], width: u32, height: u32) -> Result<Vec<u8>, String> {
    use image::ImageEncoder;
    let rgb: Vec<u8> = rgba.chunks_exact(4).flat_map(|px| [px[0], px[1], px[2]]).collect();
    let mut bytes = Vec::new();
    let encoder = image::codecs::png::PngEncoder::new_with_quality(
        &mut bytes,
        image::codecs::png::CompressionType::Fast,
        image::codecs::png::FilterType::Sub,
    );
    encoder.write_image(&rgb, width, height, image::ExtendedColorType::Rgb8).map_err(|e| e.to_string())?;
    Ok(bytes)
}
