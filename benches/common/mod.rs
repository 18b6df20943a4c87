//! Timing helpers shared by the benchmarks.
#![allow(dead_code)]

use std::time::Instant;

/// Median wall time in milliseconds of `f`, over enough runs to take about
/// `budget` seconds (at least 3, at most 10 000).
pub fn median_ms(budget: f64, mut f: impl FnMut()) -> f64 {
    let start = Instant::now();
    f();
    let once = start.elapsed().as_secs_f64();
    let runs = ((budget / once.max(1e-7)) as usize).clamp(3, 10_000);
    let mut times: Vec<f64> = (0..runs)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

/// The median of a list (NaN when empty).
pub fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}
