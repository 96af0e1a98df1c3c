//! Colour conversions at the GPU boundary: the draw list's sRGB colours become linear ones,
//! with a small cache for palettes repeated over many items.

use crate::sim::draw::Rgba;

/// sRGB component → linear.
fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// An sRGB colour → linear (alpha unchanged); non-finite components become 0.
#[inline]
pub(super) fn lin(c: Rgba) -> [f32; 4] {
    let f = |x: f32| {
        if x.is_finite() {
            x.clamp(0.0, 1.0)
        } else {
            0.0
        }
    };
    [srgb_to_linear(f(c[0])), srgb_to_linear(f(c[1])), srgb_to_linear(f(c[2])), f(c[3])]
}

/// [`lin`] of recently seen colours (a direct-mapped table keyed by the bits): a palette repeated
/// over 10,000 trails or aircraft costs its size in `powf` calls, not three per item.
#[derive(Debug, Clone)]
pub(super) struct LinCache([([u32; 4], [f32; 4]); 16]);

impl Default for LinCache {
    fn default() -> Self {
        // The key of an all-NaN colour, whose `lin` is all zeros: every entry is already right.
        LinCache([([f32::NAN.to_bits(); 4], [0.0; 4]); 16])
    }
}

impl LinCache {
    /// [`lin`] of `c`, from the table when `c` was seen last in its slot.
    #[inline]
    pub(super) fn lin(&mut self, c: Rgba) -> [f32; 4] {
        let key = c.map(f32::to_bits);
        let h = key.iter().fold(0u32, |h, &k| (h ^ k).wrapping_mul(0x9E37_79B1));
        let e = &mut self.0[(h >> 28) as usize];
        if e.0 != key {
            *e = (key, lin(c));
        }
        e.1
    }
}

/// Mixes two sRGB colours.
#[inline]
pub(super) fn mix(a: Rgba, b: Rgba, t: f32) -> Rgba {
    [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t, a[2] + (b[2] - a[2]) * t, a[3]]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The colour cache returns `lin` of every colour, across collisions, repeats and NaNs.
    #[test]
    fn cached_linear_colours_are_lin() {
        let mut cache = LinCache::default();
        let mut rng = crate::sim::math::rng::Rng::new(3);
        let mut colors: Vec<Rgba> = (0..200).map(|_| [0; 4].map(|_| rng.uniform(-0.2, 1.2) as f32)).collect();
        colors.extend([[f32::NAN; 4], [0.0; 4], [f32::NAN, 0.5, 0.2, 1.0], [1.0, f32::INFINITY, 0.0, 0.5]]);
        for round in 0..3 {
            for (k, &c) in colors.iter().enumerate() {
                let (got, want) = (cache.lin(c), lin(c));
                assert_eq!(got.map(f32::to_bits), want.map(f32::to_bits), "colour {k} round {round}");
            }
        }
    }
}
