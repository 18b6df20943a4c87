//! Decision benchmark over the shared instance sets: median in-process time
//! per set, cells, and growth along each scale-* set. Prints tables; with
//! `--svg DIR` also writes growth plots. `cargo bench --bench decide`.

mod common;
use common::{median, median_ms};

use std::hint::black_box;
use std::path::{Path, PathBuf};

use chainsynth::product::{decide, DecideOptions};
use chainsynth::spec::{self, Problem};

fn load(dir: &Path) -> Vec<(String, Problem)> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|f| {
            let src = std::fs::read_to_string(&f).unwrap();
            let name = f.file_stem().unwrap().to_string_lossy().into_owned();
            let problem = spec::from_json(&name, &src).unwrap();
            (name, problem)
        })
        .collect()
}

/// Writes a log-scale line plot of y against x as SVG.
fn svg(path: &Path, title: &str, x_label: &str, points: &[(f64, f64)]) {
    let (w, h, m) = (480.0, 300.0, 50.0);
    let xmax = points.iter().map(|p| p.0).fold(1.0, f64::max);
    let ys: Vec<f64> = points.iter().map(|p| p.1.max(1e-4).log10()).collect();
    let (ymin, ymax) = (
        ys.iter().copied().fold(f64::MAX, f64::min).floor(),
        ys.iter().copied().fold(f64::MIN, f64::max).ceil().max(-3.0),
    );
    let ymax = if ymax <= ymin { ymin + 1.0 } else { ymax };
    let px = |x: f64| m + x / xmax * (w - 2.0 * m);
    let py = |y: f64| h - m - (y - ymin) / (ymax - ymin) * (h - 2.0 * m);
    let mut s = format!("<svg xmlns='http://www.w3.org/2000/svg' width='{w}' height='{h}' font-family='sans-serif' font-size='11'>\n<rect width='100%' height='100%' fill='white'/>\n<text x='{}' y='18' text-anchor='middle' font-size='13'>{title}</text>\n", w / 2.0);
    s.push_str(&format!("<line x1='{m}' y1='{}' x2='{}' y2='{}' stroke='black'/><line x1='{m}' y1='{m}' x2='{m}' y2='{}' stroke='black'/>\n", h - m, w - m, h - m, h - m));
    for e in (ymin as i32)..=(ymax as i32) {
        let y = py(e as f64);
        s.push_str(&format!("<text x='{}' y='{}' text-anchor='end'>1e{e} ms</text><line x1='{m}' y1='{y}' x2='{}' y2='{y}' stroke='#ddd'/>\n", m - 4.0, y + 4.0, w - m));
    }
    s.push_str(&format!(
        "<text x='{}' y='{}' text-anchor='middle'>{x_label}</text>\n",
        w / 2.0,
        h - 12.0
    ));
    let path_d: Vec<String> = points
        .iter()
        .zip(&ys)
        .map(|(p, y)| format!("{:.1},{:.1}", px(p.0), py(*y)))
        .collect();
    s.push_str(&format!(
        "<polyline fill='none' stroke='#1f77b4' stroke-width='2' points='{}'/>\n",
        path_d.join(" ")
    ));
    for (p, y) in points.iter().zip(&ys) {
        s.push_str(&format!("<circle cx='{:.1}' cy='{:.1}' r='3' fill='#1f77b4'/><text x='{:.1}' y='{}' text-anchor='middle'>{}</text>\n", px(p.0), py(*y), px(p.0), h - m + 14.0, p.0));
    }
    s.push_str("</svg>\n");
    std::fs::write(path, s).unwrap();
}

fn main() {
    let root = common::data_root().join("instances");
    let svg_dir = std::env::args()
        .skip_while(|a| a != "--svg")
        .nth(1)
        .map(PathBuf::from);
    let options = DecideOptions::default();
    println!(
        "{:<16} {:>5} {:>12} {:>12} {:>10}",
        "set", "files", "median-ms", "max-ms", "max-cells"
    );
    for set in [
        "mc-small",
        "dense",
        "scale-dims",
        "scale-order",
        "scale-goals",
        "scale-obstacles",
        "worlds",
    ] {
        let problems = load(&root.join(set));
        let mut times = Vec::new();
        let mut cells = 0;
        for (_, p) in &problems {
            times.push(median_ms(0.05, || {
                black_box(decide(black_box(p), &options));
            }));
            cells = cells.max(decide(p, &options).1.cells);
        }
        let max = times.iter().copied().fold(0.0, f64::max);
        println!(
            "{set:<16} {:>5} {:>12.4} {:>12.4} {cells:>10}",
            problems.len(),
            median(times),
            max
        );
    }
    // Every shared file with 200 obstacles starts inside one; generated 2-D
    // worlds with 200 obstacles and a free start measure the real work.
    let conf = chainsynth::trials::TrialConf {
        output_dim_bounds: [2, 2],
        number_integrators_bounds: [2, 2],
        number_goals_bounds: [3, 3],
        number_obstacles_bounds: [200, 200],
        ..chainsynth::trials::TrialConf::mc_small()
    };
    let mut times = Vec::new();
    let mut cells = 0;
    for seed in 0..2000 {
        let p = chainsynth::trials::generate(&conf, seed, 0);
        if p.obstacles.iter().any(|o| o.shape.contains(p.start())) {
            continue;
        }
        times.push(median_ms(0.05, || {
            black_box(decide(black_box(&p), &options));
        }));
        cells = cells.max(decide(&p, &options).1.cells);
        if times.len() == 10 {
            break;
        }
    }
    let max = times.iter().copied().fold(0.0, f64::max);
    println!(
        "{:<16} {:>5} {:>12.4} {:>12.4} {cells:>10}  (generated, 200 obstacles, free start)",
        "o200-free",
        times.len(),
        median(times),
        max
    );
    benchmark_decision_time(&root, &options, svg_dir.as_deref());
    // Growth along each scale-* set: median over seeds per parameter value.
    for (set, prefix, label) in [
        ("scale-dims", 'd', "output dimension"),
        ("scale-goals", 'g', "goals"),
        ("scale-obstacles", 'o', "obstacles"),
        ("scale-order", 'r', "integrators"),
    ] {
        let problems = load(&root.join(set));
        let mut by_value: std::collections::BTreeMap<u32, (Vec<f64>, usize, Vec<String>)> =
            Default::default();
        for (name, p) in &problems {
            let value: u32 = name[1..name.find('-').unwrap()].parse().unwrap();
            assert!(name.starts_with(prefix));
            let (verdict, stats) = decide(p, &options);
            let entry = by_value.entry(value).or_default();
            entry.0.push(median_ms(0.05, || {
                black_box(decide(black_box(p), &options));
            }));
            entry.1 = entry.1.max(stats.cells);
            entry.2.push(match verdict {
                chainsynth::product::Realizability::Realizable(_) => "R".into(),
                chainsynth::product::Realizability::Unrealizable(_) => "U".into(),
                chainsynth::product::Realizability::Unknown(_) => "?".into(),
            });
        }
        println!(
            "\n{set}: {label:>16} {:>12} {:>12} {:>10}  answers",
            "median-ms", "max-ms", "max-cells"
        );
        let mut points = Vec::new();
        for (value, (times, cells, answers)) in by_value {
            let max = times.iter().copied().fold(0.0, f64::max);
            let med = median(times);
            points.push((value as f64, med));
            println!(
                "{:>29} {med:>12.4} {max:>12.4} {cells:>10}  {}",
                value,
                answers.join("")
            );
        }
        if let Some(dir) = &svg_dir {
            std::fs::create_dir_all(dir).unwrap();
            svg(
                &dir.join(format!("{set}.svg")),
                &format!("chainsynth check: {set}"),
                label,
                &points,
            );
        }
    }
}

/// The benchmark's decision time (from having the instance to the proven
/// answer, `DecisionStats::proven_seconds`), per instance the median of 51
/// calls: median and p99 over the shared mc-small set and over 1000
/// generated mc-small instances, and its growth with the instance's size.
fn benchmark_decision_time(root: &Path, options: &DecideOptions, svg_dir: Option<&Path>) {
    let proven_us = |p: &chainsynth::spec::Problem| {
        let runs: Vec<f64> = (0..51)
            .map(|_| black_box(decide(black_box(p), options)).1.proven_seconds * 1e6)
            .collect();
        median(runs)
    };
    let generated: Vec<(String, Problem)> = (0..1000)
        .map(|k| {
            let conf = chainsynth::trials::TrialConf::mc_small();
            (
                format!("gen-{k}"),
                chainsynth::trials::generate(&conf, 1, k),
            )
        })
        .collect();
    println!(
        "\nbenchmark decision time (instance to proven answer), microseconds\n{:<20} {:>6} {:>10} {:>10} {:>10}",
        "set", "files", "median-us", "p99-us", "max-us"
    );
    let mut points = Vec::new();
    for (name, problems) in [
        ("mc-small", load(&root.join("mc-small"))),
        ("mc-small generated", generated),
        ("dense", load(&root.join("dense"))),
    ] {
        let mut times: Vec<f64> = Vec::new();
        for (_, p) in &problems {
            let t = proven_us(p);
            if name == "mc-small generated" {
                points.push(((p.regions.len() + p.obstacles.len()) as f64, t));
            }
            times.push(t);
        }
        times.sort_by(f64::total_cmp);
        let p99 = times[(times.len() * 99 / 100).min(times.len() - 1)];
        println!(
            "{name:<20} {:>6} {:>10.2} {p99:>10.2} {:>10.2}",
            times.len(),
            times[times.len() / 2],
            times[times.len() - 1]
        );
    }
    if let Some(dir) = svg_dir {
        std::fs::create_dir_all(dir).unwrap();
        // Median per size, so the plot shows growth, not scatter.
        let mut by_size: std::collections::BTreeMap<u64, Vec<f64>> = Default::default();
        for (size, t) in points {
            by_size.entry(size as u64).or_default().push(t);
        }
        let medians: Vec<(f64, f64)> = by_size
            .into_iter()
            .map(|(size, ts)| (size as f64, median(ts) / 1e3))
            .collect();
        svg(
            &dir.join("decision-time-mc-small.svg"),
            "benchmark decision time, generated mc-small (ms)",
            "goals + obstacles",
            &medians,
        );
    }
}
