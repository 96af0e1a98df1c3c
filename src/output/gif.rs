//! Animated GIF encoding: RGBA frames in, a looping GIF out (`nhsim record --gif`, and the
//! app's "record GIF", which keeps the bytes in memory for a download).
//!
//! Each frame gets its own 256-colour palette (NeuQuant, the `gif` crate the `image` crate's
//! `gif` feature uses). GIF delays are whole centiseconds: frame `k` lasts
//! `round(100 (k + 1) / fps) − round(100 k / fps)` cs, so the animation keeps the frame rate on
//! average (30 fps is 3, 3, 4, 3, 3, 4, … cs).

use std::io::Write;

/// NeuQuant sampling: 1 is the best palette and slowest, 30 the fastest; 10 is gif's default.
pub const GIF_SPEED: i32 = 10;

/// Largest side a GIF can have (its header holds 16-bit sizes).
pub const GIF_MAX_SIDE: u32 = u16::MAX as u32;

/// A GIF being written to `W`.
pub struct GifWriter<W: Write> {
    encoder: ::gif::Encoder<W>,
    width: u16,
    height: u16,
    fps: f64,
    frames: u64,
}

impl<W: Write> GifWriter<W> {
    /// Starts a looping GIF of `width` × `height` at `fps` frames per second.
    pub fn new(w: W, width: u32, height: u32, fps: f64) -> Result<Self, String> {
        let side = |v: u32| u16::try_from(v).ok().filter(|v| *v > 0);
        let (Some(gw), Some(gh)) = (side(width), side(height)) else {
            return Err(format!("a GIF's sides must be in 1..={GIF_MAX_SIDE} pixels, got {width}x{height}"));
        };
        if !(fps.is_finite() && fps > 0.0) {
            return Err(format!("the frame rate must be a positive number, got {fps}"));
        }
        let mut encoder = ::gif::Encoder::new(w, gw, gh, &[]).map_err(|e| e.to_string())?;
        encoder.set_repeat(::gif::Repeat::Infinite).map_err(|e| e.to_string())?;
        Ok(GifWriter { encoder, width: gw, height: gh, fps, frames: 0 })
    }

    /// Frames written so far.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// Appends one frame: tightly packed RGBA8 rows, top row first (changed in place: the
    /// encoder quantises it).
    pub fn push(&mut self, rgba: &mut [u8]) -> Result<(), String> {
        let need = usize::from(self.width) * usize::from(self.height) * 4;
        if rgba.len() != need {
            return Err(format!("a frame of {} bytes, expected {need}", rgba.len()));
        }
        let mut frame = ::gif::Frame::from_rgba_speed(self.width, self.height, rgba, GIF_SPEED);
        frame.delay = delay_cs(self.frames, self.fps);
        frame.dispose = ::gif::DisposalMethod::Keep;
        self.encoder.write_frame(&frame).map_err(|e| e.to_string())?;
        self.frames += 1;
        Ok(())
    }

    /// Writes the trailer and hands back the writer.
    pub fn finish(self) -> Result<W, String> {
        self.encoder.into_inner().map_err(|e| e.to_string())
    }
}

/// How long frame `k` shows at `fps`, in centiseconds (at least 1).
pub fn delay_cs(k: u64, fps: f64) -> u16 {
    let at = |k: u64| (k as f64 * 100.0 / fps).round();
    (at(k + 1) - at(k)).clamp(1.0, f64::from(u16::MAX)) as u16
}

#[cfg(test)]
mod tests {
    use super::*;
    use image::AnimationDecoder;

    #[test]
    fn delays_keep_the_frame_rate_on_average() {
        let total: u32 = (0..300).map(|k| u32::from(delay_cs(k, 30.0))).sum();
        assert_eq!(total, 1000);
        assert_eq!((0..3).map(|k| delay_cs(k, 30.0)).collect::<Vec<_>>(), [3, 4, 3]);
        assert_eq!(delay_cs(0, 1000.0), 1);
    }

    #[test]
    fn a_gif_decodes_to_its_frames() {
        let (w, h) = (8u32, 6u32);
        let mut g = GifWriter::new(Vec::new(), w, h, 10.0).unwrap();
        for k in 0..3u8 {
            let mut rgba: Vec<u8> = (0..w * h).flat_map(|i| [k * 80, (i * 5) as u8, 200, 255]).collect();
            g.push(&mut rgba).unwrap();
        }
        assert!(g.push(&mut [0u8; 7]).unwrap_err().contains("expected 192"));
        let bytes = g.finish().unwrap();
        let frames = image::codecs::gif::GifDecoder::new(std::io::Cursor::new(bytes))
            .unwrap()
            .into_frames()
            .collect_frames()
            .unwrap();
        assert_eq!(frames.len(), 3);
        let first = frames[0].buffer();
        assert_eq!(first.dimensions(), (w, h));
        // The palette keeps a flat colour to within a few levels.
        let p = first.get_pixel(0, 0).0;
        assert!(p[0] < 8 && p[2].abs_diff(200) < 8 && p[3] == 255, "{p:?}");
        assert!(frames[2].buffer().get_pixel(0, 0).0[0].abs_diff(160) < 8);
        assert_eq!(frames[0].delay().numer_denom_ms(), (100, 1));
    }

    #[test]
    fn bad_sizes_and_rates_are_refused() {
        assert!(GifWriter::new(Vec::new(), 0, 5, 10.0).is_err());
        assert!(GifWriter::new(Vec::new(), 70_000, 5, 10.0).is_err());
        assert!(GifWriter::new(Vec::new(), 5, 5, 0.0).is_err());
    }
}
