//! Checks a sampled trajectory against a problem: every sample and every
//! straight segment between samples against Y and the obstacles, input
//! bounds, the stepping model row by row, the formula on the trajectory's
//! word, and the cycle times. Written apart from `plan`, `control` and `sim`.

use serde::{Deserialize, Serialize};

use crate::geometry::{euclidean, Shape};
use crate::ltl::{Lasso, Letter};
use crate::spec::Problem;

use super::timed::{check_deadlines, first_visits, DeadlineCheck};

/// How consecutive rows must follow from each other.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Stepping {
    /// `x_i += dt x_(i+1)` for i < r - 1, then `x_(r-1) += dt u`, per axis.
    Euler,
    /// The exact zero-order hold.
    Zoh,
}

/// One way a trajectory breaks the specification.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Violation {
    /// Sample index.
    pub sample: usize,
    /// What is wrong.
    pub what: String,
}

/// The result of checking a trajectory.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrajectoryCheck {
    /// Every violation found (empty: the run meets the hard constraints).
    pub violations: Vec<Violation>,
    /// Whether the formula holds on the lasso made of the samples before the
    /// last complete cycle and that cycle repeated; `None` when no cycle is given.
    pub formula_holds: Option<bool>,
    /// Whether the last cycle ends in the state it began with (so that the
    /// lasso is what the controller does forever).
    pub periodic: bool,
    /// Times (seconds) at which every formula region had been visited once
    /// more, from the start: the first is the first-cycle time.
    pub all_visited_at: Vec<f64>,
    /// Shortest and longest time between consecutive such moments (the first
    /// counted from time 0).
    pub cycle_time: Option<(f64, f64)>,
    /// A lower bound on the distance from the polyline of samples to every
    /// obstacle (`None` without obstacles): exact per segment for boxes; for
    /// other polytopes the distance to the farthest facet's halfspace, less
    /// half the segment's length (each point lies within that of an end).
    #[serde(default)]
    pub clearance: Option<f64>,
    /// Each timed conjunct of the task, checked on the trajectory.
    #[serde(default)]
    pub deadlines: Vec<DeadlineCheck>,
    /// The first time (seconds) each region the task names holds a sample.
    #[serde(default)]
    pub first_visits: Vec<(String, f64)>,
}

impl TrajectoryCheck {
    /// Whether nothing failed: no violation, and the formula does not fail
    /// (it may not have been evaluated).
    pub fn passed(&self) -> bool {
        self.violations.is_empty() && self.formula_holds != Some(false)
    }

    /// Whether the run is verified: nothing failed, the formula was
    /// evaluated and holds, every timed conjunct holds, and the last cycle
    /// ends where it began.
    pub fn verified(&self) -> bool {
        self.passed()
            && self.formula_holds == Some(true)
            && self.periodic
            && self.deadlines.iter().all(|d| d.holds)
    }

    /// Whether the run, too short for its formula to be evaluated, broke
    /// nothing it could be checked against and saw every goal: all that its
    /// window can show.
    pub fn every_goal_seen_safely(&self) -> bool {
        self.violations.is_empty()
            && self.formula_holds.is_none()
            && !self.all_visited_at.is_empty()
            && self.deadlines.iter().all(|d| d.holds)
    }
}

pub(super) fn shape_contains(s: &Shape, y: &[f64]) -> bool {
    match s {
        Shape::Box(b) => y
            .iter()
            .enumerate()
            .all(|(j, v)| b.lo[j] <= *v && *v <= b.hi[j]),
        Shape::Polytope(p) => {
            p.h.iter()
                .zip(&p.k)
                .all(|(row, k)| row.iter().zip(y).map(|(a, b)| a * b).sum::<f64>() <= *k)
        }
    }
}

/// Whether the closed polytope may hold `y`: every row holds up to a small
/// outward tolerance for the rounding of `H y`. Conservative: near-touches count.
fn polytope_may_contain(p: &crate::geometry::Polytope, y: &[f64]) -> bool {
    p.h.iter().zip(&p.k).all(|(row, k)| {
        let value: f64 = row.iter().zip(y).map(|(a, b)| a * b).sum();
        let scale: f64 = row.iter().zip(y).map(|(a, b)| (a * b).abs()).sum::<f64>() + k.abs();
        value <= k + 1e-12 * (1.0 + scale)
    })
}

/// Whether the segment from `p` to `q` may meet the closed polytope: the
/// parameter interval of each row, with a small outward tolerance, meets
/// [0, 1] and the others. Conservative: near-touches count.
fn segment_may_meet_polytope(p: &[f64], q: &[f64], poly: &crate::geometry::Polytope) -> bool {
    let (mut enter, mut leave) = (0.0f64, 1.0f64);
    for (row, &k) in poly.h.iter().zip(&poly.k) {
        let at = |y: &[f64]| row.iter().zip(y).map(|(a, b)| a * b).sum::<f64>();
        let size = |y: &[f64]| row.iter().zip(y).map(|(a, b)| (a * b).abs()).sum::<f64>();
        let scale = size(p) + size(q) + k.abs();
        let room = k + 1e-12 * (1.0 + scale) - at(p);
        let slope = at(q) - at(p);
        // room - t slope >= 0 on the part of [0, 1] inside the row.
        if slope.abs() <= 1e-15 * (1.0 + scale) {
            if room < 0.0 {
                return false;
            }
            continue;
        }
        if slope > 0.0 {
            leave = leave.min(room / slope);
        } else {
            enter = enter.max(room / slope);
        }
        if enter > leave {
            return false;
        }
    }
    true
}

/// Whether the segment from `p` to `q` may meet the closed box: the
/// intersection of the per-axis parameter intervals with [0, 1], computed with
/// a small outward tolerance, is not empty. Conservative: near-touches count.
pub(super) fn segment_may_meet_box(p: &[f64], q: &[f64], lo: &[f64], hi: &[f64]) -> bool {
    let (mut enter, mut leave) = (0.0f64, 1.0f64);
    for j in 0..p.len() {
        let tol = 1e-12 * (1.0 + lo[j].abs().max(hi[j].abs()));
        let (a, b) = (lo[j] - tol, hi[j] + tol);
        let step = q[j] - p[j];
        if step == 0.0 {
            if p[j] < a || p[j] > b {
                return false;
            }
            continue;
        }
        let (mut t0, mut t1) = ((a - p[j]) / step, (b - p[j]) / step);
        if t0 > t1 {
            std::mem::swap(&mut t0, &mut t1);
        }
        enter = enter.max(t0);
        leave = leave.min(t1);
        if enter > leave {
            return false;
        }
    }
    true
}

/// Checks states `x[k]` (benchmark layout) and inputs `u[k]` applied from
/// sample k to k + 1, sampled every `dt` seconds.
///
/// # Arguments
/// * `cycle_starts`: sample indices at which the controller's cycles begin
///   (used for the formula's lasso); may be empty.
pub fn verify_trajectory(
    problem: &Problem,
    states: &[Vec<f64>],
    inputs: &[Vec<f64>],
    dt: f64,
    stepping: Stepping,
    cycle_starts: &[usize],
) -> TrajectoryCheck {
    let d = problem.dims;
    let r = problem.order;
    let mut violations = Vec::new();
    let mut flag = |sample: usize, what: String| violations.push(Violation { sample, what });
    if states.len() != inputs.len()
        || states.iter().any(|x| x.len() != d * r)
        || inputs.iter().any(|u| u.len() != d)
    {
        flag(
            0,
            format!("rows must hold {d} inputs and {} state entries", d * r),
        );
        return TrajectoryCheck {
            violations,
            formula_holds: None,
            periodic: false,
            all_visited_at: vec![],
            cycle_time: None,
            clearance: None,
            deadlines: vec![],
            first_visits: vec![],
        };
    }
    if let Some(first) = states.first() {
        if first
            .iter()
            .zip(&problem.init)
            .any(|(a, b)| (a - b).abs() > 1e-9)
        {
            flag(
                0,
                "the trajectory does not begin at the initial state".into(),
            );
        }
    }
    let position = |x: &Vec<f64>| x[..d].to_vec();
    for (k, x) in states.iter().enumerate() {
        let y = position(x);
        if !shape_contains(&problem.workspace, &y) {
            flag(k, "the position leaves the workspace".into());
        }
        for o in &problem.obstacles {
            let inside = match &o.shape {
                Shape::Box(_) => shape_contains(&o.shape, &y),
                Shape::Polytope(p) => polytope_may_contain(p, &y),
            };
            if inside {
                flag(k, format!("the position is inside {}", o.name));
            }
        }
        // The last sample's input is never applied (the data ends there).
        if k + 1 < states.len() && !shape_contains(&problem.input, &inputs[k]) {
            flag(k, "the input leaves U".into());
        }
        if k + 1 < states.len() {
            let z = position(&states[k + 1]);
            for o in &problem.obstacles {
                let hit = match &o.shape {
                    Shape::Box(b) => segment_may_meet_box(&y, &z, &b.lo, &b.hi),
                    Shape::Polytope(p) => segment_may_meet_polytope(&y, &z, p),
                };
                if hit {
                    flag(
                        k,
                        format!("the segment to the next sample meets {}", o.name),
                    );
                }
            }
            // The next row must follow under the stepping model.
            let predicted = step(x, &inputs[k], d, r, dt, stepping);
            let off = predicted
                .iter()
                .zip(&states[k + 1])
                .map(|(a, b)| (a - b).abs() / (1.0 + a.abs()))
                .fold(0.0, f64::max);
            if off > 1e-9 {
                flag(k, format!("the next state does not follow from this one under {stepping:?} stepping (off by {off:.1e})"));
            }
        }
    }
    let positions: Vec<&[f64]> = states.iter().map(|x| &x[..d]).collect();
    let atoms = problem.formula.atoms();
    let labels: Vec<Letter> = states
        .iter()
        .map(|x| {
            let y = position(x);
            problem
                .regions
                .iter()
                .filter(|g| atoms.contains(&g.name) && shape_contains(&g.shape, &y))
                .map(|g| g.name.clone())
                .collect()
        })
        .collect();
    // The lasso: everything before the last complete cycle, then that cycle.
    let complete: Vec<usize> = cycle_starts
        .iter()
        .copied()
        .filter(|&c| c < states.len())
        .collect();
    let last_two = match complete.as_slice() {
        [.., begin, end] if begin < end => Some((*begin, *end)),
        _ => None,
    };
    let (formula_holds, periodic) = if let Some((begin, end)) = last_two {
        let periodic = states[begin]
            .iter()
            .zip(&states[end])
            .all(|(a, b)| (a - b).abs() <= 1e-6 * (1.0 + a.abs()));
        let lasso = Lasso::new(labels[..begin].to_vec(), labels[begin..end].to_vec());
        (Some(lasso.satisfies(&problem.formula)), periodic)
    } else {
        (None, false)
    };
    // Cycle times: each time every formula region has been seen again.
    let goals: Vec<&String> = problem
        .regions
        .iter()
        .map(|g| &g.name)
        .filter(|n| atoms.contains(*n))
        .collect();
    let mut all_visited_at = Vec::new();
    let mut seen = vec![false; goals.len()];
    if !goals.is_empty() {
        // A goal counts when entered: dwelling in it is one visit.
        for (k, l) in labels.iter().enumerate() {
            for (g, name) in goals.iter().enumerate() {
                let entered = l.contains(*name) && (k == 0 || !labels[k - 1].contains(*name));
                seen[g] |= entered;
            }
            if seen.iter().all(|&s| s) {
                all_visited_at.push(k as f64 * dt);
                seen.iter_mut().for_each(|s| *s = false);
            }
        }
    }
    let mut previous = 0.0;
    let gaps: Vec<f64> = all_visited_at
        .iter()
        .map(|&t| {
            let g = t - previous;
            previous = t;
            g
        })
        .collect();
    let cycle_time = (!gaps.is_empty()).then(|| {
        (
            gaps.iter().copied().fold(f64::MAX, f64::min),
            gaps.iter().copied().fold(0.0, f64::max),
        )
    });
    TrajectoryCheck {
        violations,
        formula_holds,
        periodic,
        all_visited_at,
        cycle_time,
        clearance: clearance(problem, states),
        deadlines: check_deadlines(problem, &positions, dt),
        first_visits: first_visits(problem, &positions, dt),
    }
}

/// Euclidean distance from a point to a closed box.
fn box_distance(y: &[f64], lo: &[f64], hi: &[f64]) -> f64 {
    y.iter()
        .enumerate()
        .map(|(j, &v)| {
            let gap = (lo[j] - v).max(v - hi[j]).max(0.0);
            gap * gap
        })
        .sum::<f64>()
        .sqrt()
}

/// The lower bound of [`TrajectoryCheck::clearance`].
fn clearance(problem: &Problem, states: &[Vec<f64>]) -> Option<f64> {
    let d = problem.dims;
    if problem.obstacles.is_empty() || states.is_empty() {
        return None;
    }
    // A polytope is at least as far as its farthest facet's halfspace.
    let polytope_distance = |y: &[f64], p: &crate::geometry::Polytope| {
        p.h.iter()
            .zip(&p.k)
            .map(|(row, k)| {
                let norm = row.iter().map(|a| a * a).sum::<f64>().sqrt();
                (row.iter().zip(y).map(|(a, b)| a * b).sum::<f64>() - k) / norm
            })
            .fold(0.0, f64::max)
    };
    let distance = |y: &[f64]| {
        problem
            .obstacles
            .iter()
            .map(|o| match &o.shape {
                Shape::Box(b) => box_distance(y, &b.lo, &b.hi),
                Shape::Polytope(p) => polytope_distance(y, p),
            })
            .fold(f64::INFINITY, f64::min)
    };
    let ends: Vec<f64> = states.iter().map(|x| distance(&x[..d])).collect();
    let mut lowest = ends.iter().copied().fold(f64::INFINITY, f64::min);
    for k in 1..states.len() {
        let (p, q) = (&states[k - 1][..d], &states[k][..d]);
        let step = euclidean(p, q);
        // The cheap Lipschitz bound first; the segment's own distance only
        // where that bound is below the lowest so far.
        let lipschitz = ends[k - 1].min(ends[k]) - step / 2.0;
        if lipschitz >= lowest {
            continue;
        }
        for o in &problem.obstacles {
            lowest = lowest.min(match &o.shape {
                Shape::Box(b) => segment_box_distance(p, q, &b.lo, &b.hi),
                // Both bounds are 1-Lipschitz: every point of the segment is
                // within half its length of an end.
                Shape::Polytope(poly) => {
                    polytope_distance(p, poly).min(polytope_distance(q, poly)) - step / 2.0
                }
            });
        }
    }
    Some(lowest.max(0.0))
}

/// A lower bound, within rounding, of the distance from the segment `p q`
/// to a closed box: the distance along the segment is convex, so a golden
/// section search finds its minimum, and the search's last bracket costs at
/// most its width times the segment's length.
fn segment_box_distance(p: &[f64], q: &[f64], lo: &[f64], hi: &[f64]) -> f64 {
    let at = |t: f64| {
        let y: Vec<f64> = p.iter().zip(q).map(|(a, b)| a + t * (b - a)).collect();
        box_distance(&y, lo, hi)
    };
    let length = euclidean(p, q);
    let ratio = (5f64.sqrt() - 1.0) / 2.0;
    let (mut a, mut b) = (0.0f64, 1.0f64);
    let (mut c, mut e) = (b - ratio * (b - a), a + ratio * (b - a));
    let (mut fc, mut fe) = (at(c), at(e));
    for _ in 0..60 {
        if fc <= fe {
            b = e;
            (e, fe) = (c, fc);
            c = b - ratio * (b - a);
            fc = at(c);
        } else {
            a = c;
            (c, fc) = (e, fe);
            e = a + ratio * (b - a);
            fe = at(e);
        }
    }
    let best = at(0.0).min(at(1.0)).min(fc).min(fe);
    (best - (b - a) * length).max(0.0)
}

/// One step of the chain, written out as the benchmark's simulator does it.
fn step(x: &[f64], u: &[f64], d: usize, r: usize, dt: f64, stepping: Stepping) -> Vec<f64> {
    let mut next = x.to_vec();
    for j in 0..d {
        match stepping {
            Stepping::Euler => {
                for i in 0..r - 1 {
                    next[i * d + j] += dt * x[(i + 1) * d + j];
                }
                next[(r - 1) * d + j] += dt * u[j];
            }
            Stepping::Zoh => {
                for i in 0..r {
                    let mut v = 0.0;
                    let mut power = 1.0;
                    let mut fact = 1.0;
                    for m in 0..r - i {
                        if m > 0 {
                            power *= dt;
                            fact *= m as f64;
                        }
                        v += power / fact * x[(i + m) * d + j];
                    }
                    let n = r - i;
                    let input_fact: f64 = (1..=n).map(|q| q as f64).product();
                    v += dt.powi(n as i32) / input_fact * u[j];
                    next[i * d + j] = v;
                }
            }
        }
    }
    next
}
