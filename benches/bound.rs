//! A tighter lower bound on the first cycle, with room to brake: per goal and
//! axis, the fewest steps of the benchmark's own model (forward Euler at the
//! instance's period, |u| <= u_max) after which the axis is inside the
//! goal's extent, while it stays inside the workspace for as many steps
//! again (a run must stay inside forever, so this relaxes it: the bound is
//! valid). The largest over goals and axes bounds the first cycle; it
//! ignores obstacles and ordering, like the bound of `benches/synth.rs`,
//! but not that a run arriving at speed must still stop.
//!
//! Reads the rows `cargo bench --bench synth` writes with `SYNTH_DETAIL`:
//! `CHAINSYNTH_SHARED=../shared BOUND_DETAIL=FILE cargo bench --bench bound`
//! prints, per instance and per set, the first cycle against both bounds.

#![allow(non_snake_case)]

mod common;
use common::median;

use chainsynth::control::{discretize, Model};
use chainsynth::spec::{self, Problem};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

/// Whether a 1-D chain from `start` (at rest) can be inside `[a, b]` after
/// `k` steps and stay inside `[lo, hi]` for `k` steps more.
fn reaches(problem: &OneAxis, k: usize) -> bool {
    let r = problem.order;
    let n = 2 * k.max(1);
    let (A, B) = discretize(r, problem.dt, Model::Euler);
    // Variables: u_0..u_(n-1), then x_1..x_n (r entries each).
    let u = |i: usize| i;
    let x = |i: usize, e: usize| n + (i - 1) * r + e;
    let mut rows: Vec<(usize, usize, f64)> = Vec::new();
    let mut b = Vec::new();
    let mut row = 0;
    for i in 0..n {
        for e in 0..r {
            rows.push((row, x(i + 1, e), 1.0));
            rows.push((row, u(i), -B[e]));
            let mut rhs = 0.0;
            for l in 0..r {
                let a = A[(e, l)];
                if a == 0.0 {
                    continue;
                }
                if i == 0 {
                    rhs += a * if l == 0 { problem.start } else { 0.0 };
                } else {
                    rows.push((row, x(i, l), -a));
                }
            }
            b.push(rhs);
            row += 1;
        }
    }
    let zero = row;
    let mut bound = |var: usize, sign: f64, limit: f64| {
        rows.push((row, var, sign));
        b.push(limit);
        row += 1;
    };
    for i in 0..n {
        bound(u(i), 1.0, problem.input);
        bound(u(i), -1.0, problem.input);
        let (lo, hi) = if i + 1 == k {
            (problem.goal.0, problem.goal.1)
        } else {
            (problem.workspace.0, problem.workspace.1)
        };
        bound(x(i + 1, 0), 1.0, hi);
        bound(x(i + 1, 0), -1.0, -lo);
    }
    let vars = n + n * r;
    let a = CscMatrix::new_from_triplets(
        row,
        vars,
        rows.iter().map(|t| t.0).collect(),
        rows.iter().map(|t| t.1).collect(),
        rows.iter().map(|t| t.2).collect(),
    );
    let p = CscMatrix::zeros((vars, vars));
    let cones = [
        SupportedConeT::ZeroConeT(zero),
        SupportedConeT::NonnegativeConeT(row - zero),
    ];
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .build()
        .unwrap();
    let mut solver = DefaultSolver::new(&p, &vec![0.0; vars], &a, &b, &cones, settings).unwrap();
    solver.solve();
    matches!(
        solver.solution.status,
        SolverStatus::Solved | SolverStatus::AlmostSolved
    )
}

/// One axis of one goal.
struct OneAxis {
    order: usize,
    dt: f64,
    input: f64,
    start: f64,
    goal: (f64, f64),
    workspace: (f64, f64),
}

/// The fewest steps after which the axis can be in the goal's extent.
fn fewest_steps(problem: &OneAxis) -> usize {
    if problem.goal.0 <= problem.start && problem.start <= problem.goal.1 {
        return 0;
    }
    let mut high = 1;
    while !reaches(problem, high) {
        high *= 2;
        assert!(high < 1 << 20, "no motion reaches the goal");
    }
    let mut low = high / 2;
    while high - low > 1 {
        let middle = (low + high) / 2;
        if reaches(problem, middle) {
            high = middle;
        } else {
            low = middle;
        }
    }
    high
}

/// The loose bound of `benches/synth.rs` for one axis, in seconds.
fn loose(problem: &OneAxis) -> f64 {
    let factorial: f64 = (1..=problem.order).map(|k| k as f64).product();
    let distance = (problem.goal.0 - problem.start)
        .max(problem.start - problem.goal.1)
        .max(0.0);
    (factorial * distance / problem.input).powf(1.0 / problem.order as f64)
}

/// Both bounds of the first cycle, in seconds: the loose one and the one
/// with room to brake.
fn bounds(p: &Problem) -> (f64, f64) {
    let atoms = p.formula.atoms();
    let workspace = p.workspace.as_box().expect("a box workspace");
    let input = p.input.as_box().map_or(1.0, |b| {
        b.hi.iter()
            .chain(&b.lo)
            .map(|v| v.abs())
            .fold(f64::MAX, f64::min)
    });
    let dt = p.period.expect("a benchmark instance has a period");
    let axes: Vec<OneAxis> = p
        .regions
        .iter()
        .filter(|g| atoms.contains(&g.name))
        .filter_map(|g| g.shape.as_box())
        .flat_map(|g| {
            (0..p.dims).map(move |j| OneAxis {
                order: p.order,
                dt,
                input,
                start: p.start()[j],
                goal: (g.lo[j], g.hi[j]),
                workspace: (workspace.lo[j], workspace.hi[j]),
            })
        })
        .collect();
    let loose_bound = axes.iter().map(loose).fold(0.0, f64::max);
    // Largest loose bound first: the tighter bound is never below it, so
    // axes whose loose bound is below the best found need no program.
    let mut order: Vec<&OneAxis> = axes.iter().collect();
    order.sort_by(|a, b| loose(b).total_cmp(&loose(a)));
    let mut braking: f64 = 0.0;
    for axis in order {
        if loose(axis) <= braking {
            break;
        }
        braking = braking.max(fewest_steps(axis) as f64 * dt);
    }
    (loose_bound, braking)
}

fn main() {
    let Some(detail) = std::env::var_os("BOUND_DETAIL") else {
        eprintln!("BOUND_DETAIL=FILE (rows from SYNTH_DETAIL) is needed");
        return;
    };
    let shared = std::env::var("CHAINSYNTH_SHARED").unwrap_or_else(|_| "../shared".into());
    let root = std::path::Path::new(&shared).join("instances");
    let rows = std::fs::read_to_string(detail).unwrap();
    let mut per_set: Vec<(String, Vec<f64>, Vec<f64>)> = Vec::new();
    println!(
        "{:<12} {:<12} {:>2} {:>8} {:>8} {:>8} {:>7} {:>7}",
        "set", "file", "r", "first", "loose", "braking", "/loose", "/brake"
    );
    for line in rows.lines().skip(1) {
        let fields: Vec<&str> = line.split('\t').collect();
        let (set, file, first) = (fields[0], fields[1], fields[5].parse::<f64>().unwrap());
        if file.is_empty() || !first.is_finite() {
            continue;
        }
        let text = std::fs::read_to_string(root.join(set).join(file)).unwrap();
        let p = spec::from_json(file, &text).unwrap();
        let (loose, braking) = bounds(&p);
        if loose <= 0.0 {
            continue;
        }
        println!(
            "{set:<12} {file:<12} {:>2} {first:>8.2} {loose:>8.2} {braking:>8.2} {:>7.2} {:>7.2}",
            p.order,
            first / loose,
            first / braking
        );
        if per_set.last().is_none_or(|s| s.0 != set) {
            per_set.push((set.to_string(), vec![], vec![]));
        }
        let entry = per_set.last_mut().unwrap();
        entry.1.push(first / loose);
        entry.2.push(first / braking);
    }
    println!(
        "\n{:<12} {:>5} {:>14} {:>16}",
        "set", "runs", "median /loose", "median /braking"
    );
    for (set, to_loose, to_braking) in per_set {
        let runs = to_loose.len();
        println!(
            "{set:<12} {runs:>5} {:>14.2} {:>16.2}",
            median(to_loose),
            median(to_braking)
        );
    }
}
