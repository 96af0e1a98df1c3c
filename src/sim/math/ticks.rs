//! Round steps for axes and ground grids: 1, 2 or 5 × 10^k.

/// The smallest of 1, 2, 5 × 10^k at least `raw`, within a relative 1e-9 (so that 2.0000000000000004
/// is taken as 2); 1 for non-positive or non-finite input.
pub fn nice_step(raw: f64) -> f64 {
    if !(raw.is_finite() && raw > 0.0) {
        return 1.0;
    }
    let mag = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0].iter().map(|m| m * mag).find(|s| *s >= raw * (1.0 - 1e-9)).unwrap_or(10.0 * mag)
}

/// A ground-grid spacing giving at most about ten lines over `span` (a 1-2-5 step).
pub fn grid_spacing(span: f64) -> f64 {
    nice_step((span / 10.0).max(1e-6))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_steps_are_1_2_5() {
        assert_eq!(nice_step(1.7), 2.0);
        assert_eq!(nice_step(0.3), 0.5);
        assert_eq!(nice_step(10.0 / 6.0), 2.0);
        assert_eq!(nice_step(40.0), 50.0);
        assert_eq!(nice_step(0.0), 1.0);
        assert_eq!(nice_step(f64::NAN), 1.0);
        assert_eq!(nice_step(2.0), 2.0);
    }

    #[test]
    fn grid_spacing_gives_at_most_ten_lines() {
        for span in [0.05, 0.7, 3.0, 12.5, 99.0, 1234.0] {
            let s = grid_spacing(span);
            assert!(span / s <= 10.0 + 1e-9 && span / s > 2.0, "{span}: {s}");
        }
    }
}
