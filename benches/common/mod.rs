//! Timing helpers shared by the benches (each includes this file with `mod common;`).
#![allow(dead_code)]

use std::time::Instant;

/// The median of `v` (the upper one of an even count); NaN when empty.
pub fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Median wall time of `f` over `n` runs, in seconds (each run repeats `f` `inner` times).
pub fn median_s(n: usize, inner: usize, mut f: impl FnMut()) -> f64 {
    let inner = inner.max(1);
    median(
        (0..n)
            .map(|_| {
                let t = Instant::now();
                for _ in 0..inner {
                    f();
                }
                t.elapsed().as_secs_f64() / inner as f64
            })
            .collect(),
    )
}

/// Median wall time of `f` over `n` runs, in milliseconds.
pub fn median_ms(n: usize, f: impl FnMut()) -> f64 {
    median_s(n, 1, f) * 1e3
}
