//! Timed conjuncts checked on a sampled trajectory, sample k at time k dt
//! (the first row is Xinit at time 0), the path between samples being the
//! straight segment. An instant is read at a sample; "throughout" is read
//! on whole segments, and only what is proven there counts, so a run this
//! passes meets its deadlines.

use serde::{Deserialize, Serialize};

use crate::geometry::Shape;
use crate::ltl::{Formula, Timed};
use crate::spec::Problem;

use super::trajectory::{segment_may_meet_box, shape_contains};

/// The outcome of one timed conjunct.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DeadlineCheck {
    /// The conjunct, as the spec language writes it.
    pub constraint: String,
    /// Whether it holds on the trajectory.
    pub holds: bool,
    /// The time (seconds) of the sample that meets it (`F`, `U`), if any.
    pub met_at: Option<f64>,
    /// Why it fails, when it does.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub why: Option<String>,
}

struct Regions<'a> {
    problem: &'a Problem,
}

impl Regions<'_> {
    fn shape(&self, name: &str) -> Option<&Shape> {
        self.problem
            .regions
            .iter()
            .chain(&self.problem.obstacles)
            .find(|r| r.name == name)
            .map(|r| &r.shape)
    }

    fn contains(&self, name: &str, y: &[f64]) -> bool {
        self.shape(name).is_some_and(|s| shape_contains(s, y))
    }

    /// Whether `f` holds at the point `y`.
    fn at(&self, f: &Formula, y: &[f64]) -> bool {
        use Formula::*;
        match f {
            True => true,
            False => false,
            Atom(a) => self.contains(a, y),
            Not(a) => !self.at(a, y),
            And(v) => v.iter().all(|g| self.at(g, y)),
            Or(v) => v.iter().any(|g| self.at(g, y)),
            Implies(a, b) => !self.at(a, y) || self.at(b, y),
            Equiv(a, b) => self.at(a, y) == self.at(b, y),
            Xor(a, b) => self.at(a, y) != self.at(b, y),
            _ => false,
        }
    }

    /// Whether `f` (if `positive`, else its negation) provably holds at
    /// every point of the segment from `p` to `q`. Regions are convex: a
    /// segment with both ends inside one lies inside; a segment misses a
    /// box exactly when the slab test says so, and a polytope when both
    /// ends lie strictly beyond one of its faces.
    fn throughout(&self, f: &Formula, positive: bool, p: &[f64], q: &[f64]) -> bool {
        use Formula::*;
        let both = |a: &Formula, pa: bool, b: &Formula, pb: bool| {
            self.throughout(a, pa, p, q) && self.throughout(b, pb, p, q)
        };
        let either = |a: &Formula, pa: bool, b: &Formula, pb: bool| {
            self.throughout(a, pa, p, q) || self.throughout(b, pb, p, q)
        };
        match (f, positive) {
            (True, true) | (False, false) => true,
            (True, false) | (False, true) => false,
            (Atom(a), true) => self.contains(a, p) && self.contains(a, q),
            (Atom(a), false) => self.shape(a).is_some_and(|s| misses(s, p, q)),
            (Not(a), _) => self.throughout(a, !positive, p, q),
            (And(v), true) | (Or(v), false) => v.iter().all(|g| self.throughout(g, positive, p, q)),
            (And(v), false) | (Or(v), true) => v.iter().any(|g| self.throughout(g, positive, p, q)),
            (Implies(a, b), true) => either(a, false, b, true),
            (Implies(a, b), false) => both(a, true, b, false),
            (Equiv(a, b), pos) | (Xor(a, b), pos) => {
                let same = matches!(f, Equiv(..)) == pos;
                if same {
                    both(a, true, b, true) || both(a, false, b, false)
                } else {
                    both(a, true, b, false) || both(a, false, b, true)
                }
            }
            _ => false,
        }
    }
}

/// Whether the segment from `p` to `q` misses the closed shape, proven with
/// a small inward tolerance (a near-touch does not count as a miss).
fn misses(s: &Shape, p: &[f64], q: &[f64]) -> bool {
    match s {
        Shape::Box(b) => !segment_may_meet_box(p, q, &b.lo, &b.hi),
        Shape::Polytope(poly) => poly.h.iter().zip(&poly.k).any(|(row, k)| {
            let dot = |y: &[f64]| row.iter().zip(y).map(|(a, b)| a * b).sum::<f64>();
            let tol = 1e-12 * (1.0 + k.abs());
            dot(p) > k + tol && dot(q) > k + tol
        }),
    }
}

/// Checks every timed conjunct of `problem` on the positions `positions`,
/// sampled every `dt` seconds from time 0.
pub fn check_deadlines(problem: &Problem, positions: &[&[f64]], dt: f64) -> Vec<DeadlineCheck> {
    let regions = Regions { problem };
    let time = |k: usize| k as f64 * dt;
    let last_time = positions.len().saturating_sub(1) as f64 * dt;
    // Whether `f` holds throughout the segment from sample k to k + 1.
    let on_segment =
        |f: &Formula, k: usize| regions.throughout(f, true, positions[k], positions[k + 1]);
    // The same on the part of that segment inside [from, to].
    let on_part = |f: &Formula, k: usize, from: f64, to: f64| {
        let (p, q) = (positions[k], positions[k + 1]);
        let at = |t: f64| -> Vec<f64> {
            let s = ((t - time(k)) / dt).clamp(0.0, 1.0);
            p.iter().zip(q).map(|(a, b)| a + s * (b - a)).collect()
        };
        let (a, b) = (at(from.max(time(k))), at(to.min(time(k + 1))));
        regions.throughout(f, true, &a, &b)
    };
    problem
        .timed
        .iter()
        .map(|t| {
            let window = t.window();
            let (holds, met_at, why) = match t {
                Timed::Eventually { what, .. } => {
                    let hit = (0..positions.len())
                        .find(|&k| window.contains(time(k)) && regions.at(what, positions[k]));
                    match hit {
                        Some(k) => (true, Some(time(k)), None),
                        None => (
                            false,
                            None,
                            Some(format!(
                                "no sample in [{}, {}] s satisfies it",
                                window.from, window.to
                            )),
                        ),
                    }
                }
                Timed::Always { what, .. } => {
                    if last_time < window.to {
                        (
                            false,
                            None,
                            Some(format!(
                                "the trajectory ends at {last_time} s, before the window does"
                            )),
                        )
                    } else {
                        // Every sample in the window, and every segment that
                        // meets it, whole.
                        let bad_sample = (0..positions.len())
                            .find(|&k| window.contains(time(k)) && !regions.at(what, positions[k]));
                        let bad_segment = (0..positions.len() - 1).find(|&k| {
                            time(k + 1) >= window.from
                                && time(k) <= window.to
                                && !on_part(what, k, window.from, window.to)
                        });
                        match (bad_sample, bad_segment) {
                            (Some(k), _) => {
                                (false, None, Some(format!("it fails at {} s", time(k))))
                            }
                            (None, Some(k)) => (
                                false,
                                None,
                                Some(format!(
                                    "not proven to hold between {} s and {} s",
                                    time(k),
                                    time(k + 1)
                                )),
                            ),
                            (None, None) => (true, None, None),
                        }
                    }
                }
                Timed::Until { hold, reach, .. } => {
                    // The first sample in the window that reaches, if `hold`
                    // holds on every whole segment before it.
                    let mut outcome = (
                        false,
                        None,
                        Some(format!(
                            "no sample in [{}, {}] s satisfies the goal while the hold held",
                            window.from, window.to
                        )),
                    );
                    for k in 0..positions.len() {
                        if window.contains(time(k)) && regions.at(reach, positions[k]) {
                            outcome = (true, Some(time(k)), None);
                            break;
                        }
                        if k + 1 == positions.len() || time(k) > window.to || !on_segment(hold, k) {
                            break;
                        }
                    }
                    outcome
                }
            };
            DeadlineCheck {
                constraint: t.to_string(),
                holds,
                met_at,
                why,
            }
        })
        .collect()
}

/// The first sample time at which each region named by the task holds the
/// position, in the order of the problem's regions.
pub fn first_visits(problem: &Problem, positions: &[&[f64]], dt: f64) -> Vec<(String, f64)> {
    let named = problem.task_atoms();
    problem
        .regions
        .iter()
        .filter(|r| named.contains(&r.name))
        .filter_map(|r| {
            positions
                .iter()
                .position(|y| shape_contains(&r.shape, y))
                .map(|k| (r.name.clone(), k as f64 * dt))
        })
        .collect()
}
