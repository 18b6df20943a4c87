//! Synthesis benchmark: per instance set, the median time to decide, plan
//! and control (no simulation); the time to simulate 60 s of trial; the
//! first-cycle time, its ratio to a lower bound, and the share of instances
//! whose first cycle ends within 30 s. `cargo bench --bench synth`.
//!
//! Lower bound: to touch a goal the output must travel, on some axis j, at
//! least the distance D_j from the start to the goal; from rest with
//! |u_j| <= u_max that takes at least (r! D_j / u_max)^(1/r). The bound is
//! the largest of these over goals (it ignores obstacles and ordering).
//!
//! `SYNTH_SETS=mc-small,dense` runs only those sets; `SYNTH_DETAIL=FILE`
//! writes one row per instance (set, file, order, dims, goals, first cycle,
//! bound, motion) as tab-separated values, for finding the slow ones.

mod common;
use common::median;

use std::hint::black_box;

use std::time::Instant;

use chainsynth::control::Model;
use chainsynth::product::Realizability;
use chainsynth::sim::SimOptions;
use chainsynth::spec::{self, Problem};
use chainsynth::synth::{synthesize, SynthOptions};

fn lower_bound(p: &Problem) -> f64 {
    let r = p.order as i32;
    let factorial: f64 = (1..=p.order).map(|k| k as f64).product();
    let u = p.input.as_box().map_or(1.0, |b| {
        b.hi.iter()
            .chain(&b.lo)
            .map(|v| v.abs())
            .fold(f64::MAX, f64::min)
    });
    let atoms = p.formula.atoms();
    p.regions
        .iter()
        .filter(|g| atoms.contains(&g.name))
        .filter_map(|g| g.shape.as_box())
        .map(|b| {
            (0..p.dims)
                .map(|j| {
                    let s = p.start()[j];
                    let distance = (b.lo[j] - s).max(s - b.hi[j]).max(0.0);
                    (factorial * distance / u).powf(1.0 / r as f64)
                })
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max)
}

/// Per order: doubling iterations, Riccati residual and closed-loop spectral radius.
fn lqr_table() {
    use chainsynth::control::{discretize, lqr};
    println!(
        "\n{:>3} {:>6} {:>12} {:>12} {:>6} {:>12} {:>12}",
        "r", "euler", "residual", "radius", "zoh", "residual", "radius"
    );
    for r in 1..=12 {
        let mut row = format!("{r:>3}");
        for model in [Model::Euler, Model::Zoh] {
            let (a, b) = discretize(r, 0.05, model);
            match lqr(&a, &b, 1.0, 1.0) {
                Ok(g) => row.push_str(&format!(
                    " {:>6} {:>12.1e} {:>12.6}",
                    g.iterations, g.residual, g.spectral_radius
                )),
                Err(e) => row.push_str(&format!(" failed: {e}")),
            }
        }
        println!("{row}");
    }
}

fn main() {
    let only: Option<Vec<String>> = std::env::var("SYNTH_SETS")
        .ok()
        .map(|s| s.split(',').map(str::to_string).collect());
    let mut detail = std::env::var_os("SYNTH_DETAIL").map(|path| {
        let mut file = std::fs::File::create(path).expect("SYNTH_DETAIL is writable");
        use std::io::Write;
        writeln!(file, "set\tfile\torder\tdims\tgoals\tfirst\tbound\tmotion").unwrap();
        file
    });
    if only.is_none() {
        lqr_table();
    }
    let root = common::data_root().join("instances");
    println!(
        "{:<16} {:>4} {:>12} {:>12} {:>12} {:>12} {:>10} {:>8}",
        "set", "runs", "synth-ms", "sim60s-ms", "first-cycle", "lower-bound", "ratio", "<=30s"
    );
    for set in [
        "mc-small",
        "dense",
        "scale-dims",
        "scale-order",
        "scale-goals",
        "scale-obstacles",
    ]
    .into_iter()
    .filter(|set| only.as_ref().is_none_or(|o| o.iter().any(|s| s == set)))
    {
        let labels = std::fs::read_to_string(root.join(set).join("labels.csv")).unwrap();
        let (mut synth_ms, mut sim_ms, mut first, mut bounds, mut ratios) =
            (vec![], vec![], vec![], vec![], vec![]);
        let mut within = 0;
        for line in labels.lines().skip(1).filter(|l| l.contains(",true,")) {
            let file = line.split(',').next().unwrap();
            let p = spec::from_json(
                file,
                &std::fs::read_to_string(root.join(set).join(file)).unwrap(),
            )
            .unwrap();
            let quick = SynthOptions {
                skip_simulation: true,
                ..SynthOptions::default()
            };
            let mut times: Vec<f64> = (0..7)
                .map(|_| {
                    let t = Instant::now();
                    black_box(synthesize(black_box(&p), &quick));
                    t.elapsed().as_secs_f64() * 1e3
                })
                .collect();
            times.sort_by(f64::total_cmp);
            synth_ms.push(times[3]);
            let sixty = SynthOptions {
                sim: SimOptions {
                    model: Model::Euler,
                    duration: Some(60.0),
                    ..SimOptions::default()
                },
                ..SynthOptions::default()
            };
            let run = synthesize(&p, &sixty);
            assert!(matches!(run.verdict, Realizability::Realizable(_)));
            sim_ms.push(run.timings.simulate_ms);
            let full = synthesize(&p, &SynthOptions::default());
            let check = full.check.expect("simulated");
            assert!(check.passed(), "{set}/{file}");
            if let Some(&t) = check.all_visited_at.first() {
                let lb = lower_bound(&p);
                first.push(t);
                bounds.push(lb);
                if lb > 0.0 {
                    ratios.push(t / lb);
                }
                if t <= 30.0 {
                    within += 1;
                }
                if let Some(file_out) = detail.as_mut() {
                    use std::io::Write;
                    let goals = p.formula_regions().count();
                    writeln!(
                        file_out,
                        "{set}\t{file}\t{}\t{}\t{goals}\t{t:.2}\t{lb:.2}\t{:?}",
                        p.order, p.dims, full.motion
                    )
                    .unwrap();
                }
            }
        }
        let runs = synth_ms.len();
        println!(
            "{set:<16} {runs:>4} {:>12.3} {:>12.3} {:>11.2}s {:>11.2}s {:>10.2} {:>7.0}%",
            median(synth_ms),
            median(sim_ms),
            median(first),
            median(bounds),
            median(ratios),
            100.0 * within as f64 / runs.max(1) as f64
        );
    }
}
