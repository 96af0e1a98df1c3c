//! Unions of closed intervals.

/// The union of the closed intervals `iv` as disjoint intervals in increasing order: sorted by
/// start, then each one that starts at or before the end of the last (touching included) extends
/// it. (Ties in the start may come in any order: the union is the same.)
pub fn merge_intervals(mut iv: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    iv.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
    let mut merged: Vec<(f64, f64)> = Vec::with_capacity(iv.len());
    for i in iv {
        match merged.last_mut() {
            Some(last) if i.0 <= last.1 => last.1 = last.1.max(i.1),
            _ => merged.push(i),
        }
    }
    merged
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overlapping_and_touching_intervals_merge() {
        let got = merge_intervals(vec![(5.0, 6.0), (0.0, 1.0), (1.0, 2.0), (0.5, 0.7), (3.0, 4.0), (3.5, 4.5)]);
        assert_eq!(got, [(0.0, 2.0), (3.0, 4.5), (5.0, 6.0)]);
        assert!(merge_intervals(Vec::new()).is_empty());
    }
}
