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

/// The folder holding `instances/` and `ltl/`: the full data set named by
/// `$CHAINSYNTH_SHARED`, else the subset vendored in `tests/data` (figures
/// from the subset are said to be so on standard error).
pub fn data_root() -> std::path::PathBuf {
    let manifest = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let shared = std::env::var_os("CHAINSYNTH_SHARED").map(std::path::PathBuf::from);
    if let Some(shared) = shared.filter(|s| s.join("instances").is_dir()) {
        shared
    } else {
        eprintln!("no shared data: benchmarking the vendored subset in tests/data");
        manifest.join("tests/data")
    }
}
