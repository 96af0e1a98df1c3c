//! The outputs both chapter-7 scenarios record: the per-UAV run columns, the per-UAV plots, the
//! least pairwise distance of a sample and JSON numbers that may be undefined.

use super::map::uav_color;
use crate::sim::draw::Rgba;
use crate::sim::scenario::PlotSpec;
use crate::sim::uav::{min_pair_dist2, Vec2};

/// Least pairwise distance of `pts` (∞ for fewer than two), as the formation core measures it.
pub(super) fn min_pair(pts: &[Vec2]) -> f64 {
    min_pair_dist2(pts).sqrt()
}

/// `uav1`, …, `uav<q>`.
fn uav_prefixes(q: usize) -> Vec<String> {
    (1..=q).map(|i| format!("uav{i}")).collect()
}

/// One plot of signal `signal` of every UAV, each in its map colour.
pub(super) fn per_uav_plot(title: &str, y_label: &str, q: usize, signal: &str) -> PlotSpec {
    let prefixes = uav_prefixes(q);
    let refs: Vec<&str> = prefixes.iter().map(String::as_str).collect();
    let colors: Vec<Rgba> = (0..q).map(uav_color).collect();
    PlotSpec::per_prefix(title, y_label, &refs, signal, &colors)
}
