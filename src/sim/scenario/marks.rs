//! What a plot shows beside the run's signals: curves the scenario computes, shaded bands on
//! the time axis (a method's stages), horizontal levels (a limit) and marked points (a peak).

use crate::sim::draw::Rgba;

/// Annotations and computed curves of one [`super::PlotSpec`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PlotMarks {
    /// Shaded intervals of the horizontal axis, drawn under everything, each with its text.
    pub bands: Vec<PlotBand>,
    /// Horizontal lines (a bound), with their legend entries.
    pub levels: Vec<PlotLevel>,
    /// Curves that are not run signals (the chained coordinates of a car), drawn like signals.
    pub curves: Vec<PlotCurve>,
    /// Marked points with a short text beside them (a peak).
    pub points: Vec<PlotMark>,
}

impl PlotMarks {
    /// True when there is nothing to draw.
    pub fn is_empty(&self) -> bool {
        self.bands.is_empty() && self.levels.is_empty() && self.curves.is_empty() && self.points.is_empty()
    }
}

/// A shaded interval [from, to] of the horizontal axis.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotBand {
    /// Start (s).
    pub from: f64,
    /// End (s).
    pub to: f64,
    /// Vertical extent (y0, y1); `None`: the whole height of the data.
    pub y: Option<(f64, f64)>,
    /// Text written in the band.
    pub label: String,
    /// Colour (alpha is the shade's opacity).
    pub color: Rgba,
}

/// A horizontal line y = `y`.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotLevel {
    /// Height.
    pub y: f64,
    /// Legend entry.
    pub label: String,
    /// Colour.
    pub color: Rgba,
}

/// A computed curve.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotCurve {
    /// Legend entry.
    pub name: String,
    /// Points (x, y) in order.
    pub points: Vec<[f64; 2]>,
    /// Colour.
    pub color: Rgba,
    /// Dashed.
    pub dashed: bool,
}

/// A marked point with its text.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotMark {
    /// Where.
    pub at: [f64; 2],
    /// Text beside it.
    pub label: String,
    /// Colour.
    pub color: Rgba,
}
