//! The label font: DejaVu Sans Bold (`assets/fonts/DejaVuSans-Bold.ttf`, embedded; licence beside it),
//! rasterised once per process by ab_glyph at [`PX_HEIGHT`] into an atlas of equal cells.
//!
//! The atlas holds printable ASCII, Latin-1, Greek, the sub- and superscript digits and signs,
//! arrows and the common mathematical symbols ([`BAKED`]); other characters are drawn as `?`.
//! Each texel is RGBA8: R is the glyph's coverage, G the coverage dilated by one pixel (the halo
//! that keeps text readable on any background). Every cell has the same size and the pen (the
//! glyph origin on the baseline) at the same place in it, so a character is one quad of the cell
//! size placed by its pen position.

use std::ops::RangeInclusive;
use std::sync::OnceLock;

use ab_glyph::{Font, FontRef, GlyphId, OutlinedGlyph, PxScale, ScaleFont};

/// The embedded font file.
pub(crate) const FONT_FILE: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans-Bold.ttf");

/// The font's pixel height (ascent − descent) in the atlas.
pub const PX_HEIGHT: f32 = 15.0;

/// Border around each cell's glyph area, wide enough for the one-pixel halo.
pub const PAD: i32 = 1;

/// Cells per atlas row.
const COLUMNS: u32 = 32;

/// The characters baked into the atlas (those the font has).
pub const BAKED: &[RangeInclusive<char>] = &[
    ' '..='~',
    '\u{a1}'..='\u{ff}',
    // Greek capitals (U+03A2 is unassigned) and small letters, and the variant forms.
    'Α'..='Ρ',
    'Σ'..='Ω',
    'α'..='ω',
    'ϑ'..='ϑ',
    'ϕ'..='ϖ',
    'ϱ'..='ϱ',
    'ϵ'..='ϵ',
    // Superscripts and subscripts (digits, signs, brackets, letters).
    'ⁱ'..='ⁱ',
    '⁰'..='⁰',
    '⁴'..='ⁿ',
    '₀'..='₎',
    'ₐ'..='ₜ',
    'ᵢ'..='ᵢ',
    'ⱼ'..='ⱼ',
    // Punctuation.
    '–'..='—',
    '‖'..='‖',
    '‘'..='”',
    '•'..='•',
    '…'..='…',
    '′'..='″',
    // Letter-like symbols, arrows, operators.
    'ℓ'..='ℓ',
    'ℕ'..='ℕ',
    'ℝ'..='ℝ',
    'ℤ'..='ℤ',
    '←'..='↔',
    '⇒'..='⇒',
    '⇔'..='⇔',
    '∀'..='∇',
    '∈'..='∉',
    '∏'..='∏',
    '∑'..='∓',
    '∘'..='∘',
    '√'..='√',
    '∝'..='∞',
    '∠'..='∠',
    '∥'..='∥',
    '∧'..='∫',
    '∼'..='∼',
    '≈'..='≈',
    '≠'..='≡',
    '≤'..='≥',
    '⊂'..='⊃',
    '⊆'..='⊇',
    '⊥'..='⊥',
    '⋅'..='⋅',
];

/// One baked character.
#[derive(Debug, Clone, Copy)]
pub struct BakedGlyph {
    /// The character.
    pub ch: char,
    /// The font's glyph.
    id: GlyphId,
    /// Atlas texel of the cell's top-left corner.
    pub texel: [u32; 2],
    /// Horizontal advance (pixels).
    pub advance: f32,
    /// False for glyphs without ink (spaces): nothing to draw.
    pub ink: bool,
}

/// The baked label font: atlas texels, cell geometry, glyph metrics.
pub struct LabelFont {
    font: FontRef<'static>,
    /// Width and height of every cell (texels).
    pub cell: [u32; 2],
    /// The pen (glyph origin on the baseline) in a cell, from its top-left corner (texels).
    pub pen: [i32; 2],
    /// Atlas width and height (texels).
    pub size: [u32; 2],
    /// Distance from the top of a line to its baseline (whole pixels).
    pub ascent: f32,
    /// Distance between the baselines of two lines (whole pixels).
    pub line_height: f32,
    /// The atlas as RGBA8 (R coverage, G halo), rows of `size[0]` texels.
    pub rgba: Vec<u8>,
    /// Baked characters, sorted by character.
    glyphs: Vec<BakedGlyph>,
    /// Index of `?` in `glyphs`.
    fallback: usize,
}

/// The label font, baked on first use.
pub fn label_font() -> &'static LabelFont {
    static FONT: OnceLock<LabelFont> = OnceLock::new();
    FONT.get_or_init(LabelFont::bake)
}

impl LabelFont {
    /// Rasterises every character of [`BAKED`] that the font has.
    fn bake() -> LabelFont {
        // The font is compiled in and tested: parsing it cannot fail at run time.
        let font = FontRef::try_from_slice(FONT_FILE).expect("the embedded DejaVu Sans Bold parses");
        let scale = PxScale::from(PX_HEIGHT);
        let scaled = font.as_scaled(scale);
        let ascent = scaled.ascent().round();
        let descent = scaled.descent().round();
        // The characters the font has, with their outlines at the origin (pen at 0, 0; y down).
        let mut chars: Vec<(char, GlyphId, Option<OutlinedGlyph>)> = BAKED
            .iter()
            .flat_map(|r| r.clone())
            .filter_map(|ch| {
                let id = font.glyph_id(ch);
                (id.0 != 0 || ch == ' ').then(|| (ch, id, font.outline_glyph(id.with_scale(scale))))
            })
            .collect();
        chars.sort_by_key(|c| c.0);
        chars.dedup_by_key(|c| c.0);
        // The box around every glyph's pixels, kept within a line's height and an em or so
        // beyond the widest advance (a few tall operators are clipped rather than enlarging
        // every cell).
        let widest = chars.iter().map(|c| scaled.h_advance(c.1)).fold(0.0f32, f32::max).ceil() as i32;
        let (mut x0, mut y0, mut x1, mut y1) = (0i32, -(ascent as i32), widest, -(descent as i32));
        for (_, _, outline) in &chars {
            if let Some(o) = outline {
                let b = o.px_bounds();
                x0 = x0.min(b.min.x as i32);
                y0 = y0.min(b.min.y as i32);
                x1 = x1.max(b.max.x as i32);
                y1 = y1.max(b.max.y as i32);
            }
        }
        let (x0, x1) = (x0.max(-2), x1.min(widest + 2));
        let (y0, y1) = (y0.max(-(ascent as i32) - 2), y1.min(-(descent as i32) + 2));
        let cell = [(x1 - x0 + 2 * PAD) as u32, (y1 - y0 + 2 * PAD) as u32];
        let pen = [PAD - x0, PAD - y0];
        let rows = (chars.len() as u32).div_ceil(COLUMNS);
        let size = [COLUMNS * cell[0], rows * cell[1]];
        let mut coverage = vec![0u8; (size[0] * size[1]) as usize];
        let mut glyphs = Vec::with_capacity(chars.len());
        for (k, (ch, id, outline)) in chars.iter().enumerate() {
            let k = k as u32;
            let texel = [(k % COLUMNS) * cell[0], (k / COLUMNS) * cell[1]];
            if let Some(o) = outline {
                let b = o.px_bounds();
                let (left, top) = (pen[0] + b.min.x as i32, pen[1] + b.min.y as i32);
                o.draw(|x, y, c| {
                    let (cx, cy) = (left + x as i32, top + y as i32);
                    if (0..cell[0] as i32).contains(&cx) && (0..cell[1] as i32).contains(&cy) {
                        let i = ((texel[1] + cy as u32) * size[0] + texel[0] + cx as u32) as usize;
                        coverage[i] = coverage[i].max((c.clamp(0.0, 1.0) * 255.0).round() as u8);
                    }
                });
            }
            glyphs.push(BakedGlyph { ch: *ch, id: *id, texel, advance: scaled.h_advance(*id), ink: outline.is_some() });
        }
        let rgba = with_halo(&coverage, size, cell);
        let fallback = glyphs.binary_search_by_key(&'?', |g| g.ch).unwrap_or(0);
        let line_height = (ascent - descent + scaled.line_gap()).ceil() + 1.0;
        drop(chars);
        LabelFont { font, cell, pen, size, ascent, line_height, rgba, glyphs, fallback }
    }

    /// The baked glyph of `ch`; `?` for characters that are not baked.
    pub fn glyph(&self, ch: char) -> &BakedGlyph {
        let k = self.glyphs.binary_search_by_key(&ch, |g| g.ch).unwrap_or(self.fallback);
        &self.glyphs[k]
    }

    /// The kerning between two consecutive glyphs (pixels, added to the advance).
    pub fn kern(&self, first: &BakedGlyph, second: &BakedGlyph) -> f32 {
        self.font.as_scaled(PxScale::from(PX_HEIGHT)).kern(first.id, second.id)
    }
}

/// RGBA8 texels from coverage: R the coverage, G its maximum over the 3 × 3 neighbourhood within
/// the same cell (the halo), B 0, A 255.
fn with_halo(coverage: &[u8], size: [u32; 2], cell: [u32; 2]) -> Vec<u8> {
    let (w, h) = (size[0] as i32, size[1] as i32);
    let mut out = vec![0u8; coverage.len() * 4];
    for y in 0..h {
        for x in 0..w {
            // The cell's bounds: the halo never reaches into a neighbour cell.
            let (cx0, cy0) = (x - x % cell[0] as i32, y - y % cell[1] as i32);
            let (cx1, cy1) = (cx0 + cell[0] as i32 - 1, cy0 + cell[1] as i32 - 1);
            let mut halo = 0u8;
            for ny in (y - 1).max(cy0)..=(y + 1).min(cy1) {
                for nx in (x - 1).max(cx0)..=(x + 1).min(cx1) {
                    halo = halo.max(coverage[(ny * w + nx) as usize]);
                }
            }
            let i = (y * w + x) as usize;
            out[4 * i] = coverage[i];
            out[4 * i + 1] = halo;
            out[4 * i + 3] = 255;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The texel (R, G) at (x, y) of the cell of `ch`.
    fn texel(f: &LabelFont, ch: char, x: u32, y: u32) -> (u8, u8) {
        let g = f.glyph(ch);
        let i = (((g.texel[1] + y) * f.size[0] + g.texel[0] + x) * 4) as usize;
        (f.rgba[i], f.rgba[i + 1])
    }

    #[test]
    fn the_characters_of_the_dissertation_are_baked() {
        let f = label_font();
        for ch in "ε = 0.5, θ ≤ π/2, x₁, ‖x‖ φ ψ σ ω Δ Σ ∞ ± × · ° ² ³ ⁻¹ ₀₉ → ≥ ≈ ≠ √ ∂ ∇ ∫ ∑ ∈ ρ λ μ".chars()
        {
            assert_eq!(f.glyph(ch).ch, ch, "{ch:?} is not baked");
        }
        for ch in ' '..='~' {
            assert_eq!(f.glyph(ch).ch, ch, "{ch:?} is not baked");
        }
        assert_eq!(f.glyph('\u{e000}').ch, '?');
        assert_eq!(f.glyph('\u{1F600}').ch, '?');
        assert_eq!(f.glyph('θ').ch, 'θ');
    }

    #[test]
    fn the_atlas_has_ink_halo_and_room_for_it() {
        let f = label_font();
        assert_eq!(f.rgba.len(), (f.size[0] * f.size[1] * 4) as usize);
        let (w, h) = (f.cell[0], f.cell[1]);
        assert!((8..=24).contains(&w) && (12..=24).contains(&h), "cell {w}x{h}");
        let ink =
            |ch| (0..w).flat_map(|x| (0..h).map(move |y| (x, y))).filter(|&(x, y)| texel(f, ch, x, y).0 > 0).count();
        assert_eq!(ink(' '), 0);
        assert!(!f.glyph(' ').ink && f.glyph('A').ink);
        for ch in ['A', 'g', 'θ', '₁', '‖', '≤'] {
            assert!(ink(ch) > 8, "{ch:?} has no ink");
        }
        // The halo covers the ink and more; no ASCII glyph's ink touches its cell's border.
        for ch in ' '..='~' {
            let mut halo_only = 0;
            for y in 0..h {
                for x in 0..w {
                    let (r, g) = texel(f, ch, x, y);
                    assert!(g >= r, "{ch:?} at {x},{y}");
                    halo_only += usize::from(g > 0 && r == 0);
                    if x == 0 || y == 0 || x == w - 1 || y == h - 1 {
                        assert_eq!(r, 0, "{ch:?} touches the border at {x},{y}");
                    }
                }
            }
            assert!(ch == ' ' || halo_only > 0, "{ch:?} has no halo");
        }
    }

    #[test]
    fn glyph_metrics_are_proportional_and_kerned() {
        let f = label_font();
        assert!(f.glyph('i').advance < f.glyph('m').advance);
        assert!(f.glyph('m').advance <= f.cell[0] as f32);
        // DejaVu Sans kerns "AV" tighter.
        assert!(f.kern(f.glyph('A'), f.glyph('V')) < 0.0);
        assert!(f.ascent > 8.0 && f.line_height >= PX_HEIGHT);
    }
}
