//! The realizability decision: the product of the automaton with the cell
//! complex, its emptiness check, the accepting lasso or the refutation; hands
//! a `Witness` (a lasso of cells) to `plan`.
//!
//! Formulas that only ask to reach regions (`F p`) or visit them infinitely
//! often (`G F p`), besides avoiding obstacles, are decided on the reach-mode
//! decomposition (see `abstraction`): they hold iff the start is free and each
//! region has a free point connected to the start. All other formulas are
//! decided on the full product.

mod full;
mod reach;
mod refine;
mod route;
mod stopping;

use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::geometry::{BoxRegion, Shape};
use crate::ltl::{negation_normal_form, simplify, Formula};
use crate::spec::Problem;

/// Limits on the decision.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default)]
pub struct DecideOptions {
    /// Largest number of cells or product states.
    pub max_cells: usize,
    /// Wall-clock deadline.
    #[serde(skip)]
    pub deadline: Option<Instant>,
}

impl Default for DecideOptions {
    fn default() -> Self {
        DecideOptions {
            max_cells: 2_000_000,
            deadline: None,
        }
    }
}

pub use crate::certificate::{Refutation, Verdict, Witness, WitnessKind};

impl Realizability {
    /// The answer's word.
    pub fn verdict(&self) -> Verdict {
        match self {
            Realizability::Realizable(_) => Verdict::Realizable,
            Realizability::Unrealizable(_) => Verdict::Unrealizable,
            Realizability::Unknown(_) => Verdict::Unknown,
        }
    }
}

/// The answer: decided with evidence, or unknown with the reason.
#[derive(Clone, Debug, PartialEq)]
pub enum Realizability {
    /// Some admissible run satisfies the specification.
    Realizable(Witness),
    /// No run does.
    Unrealizable(Refutation),
    /// Not decided; the reason says why.
    Unknown(UnknownReason),
}

/// Why an answer is unknown: a limit, a world outside the exact fragment, or
/// an internal failure (a bug), each with its sentence.
#[derive(Clone, Debug, PartialEq)]
pub enum UnknownReason {
    /// A limit was reached: time, memory, cells or automaton states.
    Limit(String),
    /// The world is outside what is decided exactly (a region that is not a
    /// box, a start not at rest, 0 not inside U).
    Unsupported(String),
    /// An internal inconsistency: a bug, reported rather than hidden.
    Internal(String),
}

impl UnknownReason {
    /// `limit`, `unsupported` or `internal`.
    pub fn kind(&self) -> &'static str {
        match self {
            UnknownReason::Limit(_) => "limit",
            UnknownReason::Unsupported(_) => "unsupported",
            UnknownReason::Internal(_) => "internal",
        }
    }
}

impl std::fmt::Display for UnknownReason {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        match self {
            UnknownReason::Limit(why)
            | UnknownReason::Unsupported(why)
            | UnknownReason::Internal(why) => f.write_str(why),
        }
    }
}

/// The decision procedure that answered.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Geometry of the start alone (start outside Y or in an obstacle), or no
    /// procedure applied.
    #[default]
    Start,
    /// Reach-or-recur formulas: connectivity on the decomposition of open cells.
    Reach,
    /// Any formula: the product of the automaton with the full cell complex.
    Full,
    /// Any formula in a world of polygons in the plane: the product with the
    /// exact slab decomposition.
    Plane,
    /// Any formula in a world of polytopes with a box workspace, in any
    /// dimension: the products with the inner and outer graphs of an
    /// adaptive refinement.
    Refine,
}

/// Sizes seen while deciding.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct DecisionStats {
    /// Which decision procedure answered.
    pub method: Method,
    /// Seconds from the call to the moment the answer was proven. For a
    /// realizable reach-or-recur answer that is when every goal is known to
    /// be reachable from the start; building the witness lasso (the tour)
    /// comes after it and is part of planning the motion.
    pub proven_seconds: f64,
    /// When the answer was proven, if before the procedure ended.
    #[serde(skip)]
    pub proven_at: Option<std::time::Instant>,
    /// States of the automaton (0 when none was needed).
    pub automaton_states: usize,
    /// Cells of the decomposition.
    pub cells: usize,
    /// Reachable product states (full method).
    pub product_states: usize,
}

/// What the formula asks, when it is a reach-or-recur formula.
pub(crate) struct ReachTask {
    /// Regions to visit infinitely often, in declaration order.
    pub recur: Vec<String>,
    /// Regions to visit once, in declaration order.
    pub reach: Vec<String>,
}

/// Recognises `G F p`, `F p`, `true` and `G ψ` where ψ holds wherever no
/// obstacle does (obstacle avoidance), conjoined.
pub(crate) fn reach_task(problem: &Problem) -> Option<ReachTask> {
    // The benchmark's formulas are recognised as written, without the cost of
    // normalising them; other spellings are recognised after normalisation.
    classify(&problem.formula, problem)
        .or_else(|| classify(&simplify(&negation_normal_form(&problem.formula)), problem))
}

fn classify(f: &Formula, problem: &Problem) -> Option<ReachTask> {
    let conjuncts: &[Formula] = match f {
        Formula::And(parts) => parts,
        other => std::slice::from_ref(other),
    };
    let obstacle = |name: &str| problem.obstacles.iter().any(|o| o.name == name);
    let mut task = ReachTask {
        recur: Vec::new(),
        reach: Vec::new(),
    };
    for c in conjuncts {
        match c {
            Formula::True => {}
            Formula::Globally(inner) => match inner.as_ref() {
                Formula::Finally(atom) => match atom.as_ref() {
                    Formula::Atom(name) => task.recur.push(name.clone()),
                    _ => return None,
                },
                psi if psi.is_propositional() && psi.atoms().iter().all(|a| obstacle(a)) => {
                    if !holds_off_obstacles(psi) {
                        return None;
                    }
                }
                _ => return None,
            },
            Formula::Finally(atom) => match atom.as_ref() {
                Formula::Atom(name) => task.reach.push(name.clone()),
                _ => return None,
            },
            _ => return None,
        }
    }
    let positions: std::collections::HashMap<&str, usize> =
        problem.names().enumerate().map(|(k, n)| (n, k)).collect();
    let order = |names: &mut Vec<String>| {
        names.sort_by_key(|n| positions.get(n.as_str()).copied());
        names.dedup();
    };
    order(&mut task.recur);
    order(&mut task.reach);
    task.reach.retain(|r| !task.recur.contains(r));
    Some(task)
}

/// Whether a propositional formula over obstacle atoms holds when all are false.
fn holds_off_obstacles(f: &Formula) -> bool {
    crate::ltl::Lasso::new(vec![], vec![Default::default()]).satisfies(f)
}

/// Whether every region of the formula is seen from the start: a straight
/// segment from the start to the centre of the region's part in Y certainly
/// misses every (box) obstacle. Then, for a reach-or-recur formula, every goal
/// is reachable (Y is convex) and the answer is proven before any
/// decomposition.
fn goals_in_sight(
    problem: &Problem,
    workspace: &BoxRegion,
    atoms: &std::collections::BTreeSet<String>,
) -> bool {
    let Some(obstacles) = problem
        .obstacles
        .iter()
        .map(|o| o.shape.as_box().cloned())
        .collect::<Option<Vec<BoxRegion>>>()
    else {
        return false;
    };
    let start = problem.start();
    problem
        .regions
        .iter()
        .filter(|r| atoms.contains(&r.name))
        .all(|r| {
            r.shape
                .as_box()
                .and_then(|goal| goal.intersection(workspace))
                .is_some_and(|part| reach::segment_is_free(start, &part.center(), &obstacles))
        })
}

/// Decides realizability of a problem.
///
/// # Arguments
/// * `problem`: a checked problem.
/// * `options`: limits; reaching one gives `Unknown`.
///
/// # Returns
/// The answer and the sizes seen.
///
/// # Complexity
/// Reach-or-recur formulas: the reach-mode decomposition and one search over
/// it. Others: the full decomposition times the automaton.
pub fn decide(problem: &Problem, options: &DecideOptions) -> (Realizability, DecisionStats) {
    if !problem.timed.is_empty() {
        // Never answer for part of a task: the timed conjuncts need a run.
        return (
            Realizability::Unknown(UnknownReason::Unsupported(
                "the task has timed conjuncts, which `product::decide` does not read: decide it with `synth::check`".into(),
            )),
            DecisionStats::default(),
        );
    }
    let called = std::time::Instant::now();
    let (verdict, mut stats) = decide_untimed(problem, options);
    let proven = match verdict {
        Realizability::Realizable(_) => stats.proven_at,
        _ => None,
    }
    .unwrap_or_else(std::time::Instant::now);
    stats.proven_seconds = proven.duration_since(called).as_secs_f64();
    (verdict, stats)
}

/// [`decide`] without the final timing.
fn decide_untimed(problem: &Problem, options: &DecideOptions) -> (Realizability, DecisionStats) {
    let mut stats = DecisionStats::default();
    let start = problem.start();
    // Proofs from the start position alone hold for any dynamics.
    if let Some(refutation) = start_refutation(problem) {
        return (Realizability::Unrealizable(refutation), stats);
    }
    let atoms = problem.formula.atoms();
    if problem.dims == 2 && !is_box_world(problem, &atoms) {
        stats.method = Method::Plane;
        let verdict = decide_polygons(problem, options, &mut stats);
        return (runnable(problem, verdict), stats);
    }
    if !is_box_world(problem, &atoms) {
        stats.method = Method::Refine;
        let verdict = refine::decide(problem, options, &mut stats);
        return (runnable(problem, verdict), stats);
    }
    let Some(workspace) = problem.workspace.as_box() else {
        return (
            Realizability::Unknown(UnknownReason::Unsupported(
                "the workspace is not a box; only box worlds (and polygon worlds in the plane) are decided exactly".into(),
            )),
            stats,
        );
    };
    let named = |regions: &'_ [crate::spec::Region]| -> Option<Vec<(String, BoxRegion)>> {
        regions
            .iter()
            .map(|r| r.shape.as_box().map(|b| (r.name.clone(), b.clone())))
            .collect()
    };
    let Some(obstacles) = named(&problem.obstacles) else {
        return (
            Realizability::Unknown(UnknownReason::Unsupported(
                "an obstacle is not a box; only box worlds (and polygon worlds in the plane) are decided exactly".into(),
            )),
            stats,
        );
    };
    let full_dimensional = (0..workspace.dims()).all(|j| workspace.lo[j] < workspace.hi[j]);
    let task = reach_task(problem).filter(|_| full_dimensional);
    // Only a start at rest with 0 inside U lets a realizable answer stand,
    // so only then may the proof be stamped before the procedure ends.
    let may_stamp = problem.starts_at_rest() && zero_in_interior(&problem.input);
    if task.is_some() && may_stamp && goals_in_sight(problem, workspace, &atoms) {
        stats.proven_at = Some(std::time::Instant::now());
    }
    let regions: Option<Vec<(String, BoxRegion)>> = problem
        .regions
        .iter()
        .filter(|r| atoms.contains(&r.name))
        .map(|r| r.shape.as_box().map(|b| (r.name.clone(), b.clone())))
        .collect();
    let Some(regions) = regions else {
        return (
            Realizability::Unknown(UnknownReason::Unsupported(
                "a region of the formula is not a box; only box worlds (and polygon worlds in the plane) are decided exactly".into(),
            )),
            stats,
        );
    };
    let result = match task {
        Some(task) => {
            stats.method = Method::Reach;
            let world = reach::BoxWorld {
                workspace,
                regions: &regions,
                obstacles: &obstacles,
                start,
                tour: match problem.order {
                    1 => reach::TourMeasure::AsRun,
                    _ => reach::TourMeasure::ToNearest,
                },
                chain_order: problem.order,
            };
            reach::decide(&world, &task, options, may_stamp, &mut stats)
        }
        _ => {
            stats.method = Method::Full;
            full::decide(
                problem, workspace, &regions, &obstacles, options, &mut stats,
            )
        }
    };
    let verdict = match result {
        Ok(v) => v,
        Err(e) => Realizability::Unknown(UnknownReason::Limit(e.to_string())),
    };
    (runnable(problem, verdict), stats)
}

/// Decides a world with a box workspace on the adaptive refinement, as
/// [`decide`] does for worlds of polytopes outside the plane, whatever its
/// shapes: a second, inexact-but-sound procedure to compare the exact ones
/// with (tests and benchmarks).
pub fn decide_by_refinement(
    problem: &Problem,
    options: &DecideOptions,
) -> (Realizability, DecisionStats) {
    let mut stats = DecisionStats {
        method: Method::Refine,
        ..DecisionStats::default()
    };
    if let Some(refutation) = start_refutation(problem) {
        return (Realizability::Unrealizable(refutation), stats);
    }
    let verdict = refine::decide(problem, options, &mut stats);
    (runnable(problem, verdict), stats)
}

/// A realizable answer rests on tracking any polyline from rest: without a
/// start at rest and 0 inside U it is unknown.
fn runnable(problem: &Problem, verdict: Realizability) -> Realizability {
    if let Realizability::Realizable(_) = &verdict {
        if !problem.starts_at_rest() {
            return Realizability::Unknown(UnknownReason::Unsupported("a run exists for the path, but the system does not start at rest, so following it is not guaranteed".into()));
        }
        if !zero_in_interior(&problem.input) {
            return Realizability::Unknown(UnknownReason::Unsupported("a path exists, but 0 is not in the interior of the input set U, so the chain cannot be held still and steered along it".into()));
        }
    }
    verdict
}

/// Whether Y, every obstacle and every region the formula names are boxes.
fn is_box_world(problem: &Problem, atoms: &std::collections::BTreeSet<String>) -> bool {
    problem.workspace.as_box().is_some()
        && problem.obstacles.iter().all(|o| o.shape.as_box().is_some())
        && problem
            .regions
            .iter()
            .filter(|r| atoms.contains(&r.name))
            .all(|r| r.shape.as_box().is_some())
}

/// A world of polygons in the plane, decided on its exact slab decomposition.
fn decide_polygons(
    problem: &Problem,
    options: &DecideOptions,
    stats: &mut DecisionStats,
) -> Realizability {
    use crate::abstraction::plane::PlaneError;
    match full::decide_plane(problem, options, stats) {
        Ok(v) => v,
        Err(PlaneError::Limit(e)) => Realizability::Unknown(UnknownReason::Limit(e.to_string())),
        Err(PlaneError::Unsupported(why)) => {
            Realizability::Unknown(UnknownReason::Unsupported(why))
        }
    }
}

/// Proofs that need only the start position: outside Y, or inside an obstacle.
fn start_refutation(problem: &Problem) -> Option<Refutation> {
    let start = problem.start();
    if !holds_start(&problem.workspace, start) {
        return Some(Refutation::StartOutsideWorkspace);
    }
    problem.obstacles.iter().find_map(|o| {
        holds_start(&o.shape, start).then(|| Refutation::StartInObstacle {
            obstacle: o.name.clone(),
        })
    })
}

/// Whether the closed shape holds `y`, exactly.
fn holds_start(shape: &Shape, y: &[f64]) -> bool {
    match shape {
        Shape::Box(b) => b.contains(y),
        Shape::Polytope(p) => crate::abstraction::refine::polytope_holds(p, y),
    }
}

fn zero_in_interior(u: &Shape) -> bool {
    match u {
        Shape::Box(b) => (0..b.dims()).all(|j| b.lo[j] < 0.0 && 0.0 < b.hi[j]),
        Shape::Polytope(p) => p.k.iter().all(|&k| k > 0.0),
    }
}

/// Names the regions that an English list should show: `a`, `a and b`, `a, b and c`.
pub fn english_list(names: &[String]) -> String {
    match names.len() {
        0 => String::new(),
        1 => names[0].clone(),
        n => format!("{} and {}", names[..n - 1].join(", "), names[n - 1]),
    }
}

fn reach_text(b: &BoxRegion) -> String {
    let axes: Vec<String> =
        b.lo.iter()
            .zip(&b.hi)
            .map(|(lo, hi)| format!("[{lo:.4}, {hi:.4}]"))
            .collect();
    axes.join(" x ")
}

/// The one-sentence reason for an answer.
pub fn reason(verdict: &Realizability, problem: &Problem) -> String {
    match verdict {
        Realizability::Realizable(w) => {
            // The formula's regions the lasso passes through: for a visits
            // witness all of them (its goals), else those holding some cell.
            let points = w.cell_points();
            let parts = if w.kind == WitnessKind::Polyline { "points" } else { "cells" };
            let visited: Vec<String> = problem
                .formula_regions()
                .filter(|r| w.kind == WitnessKind::Visits || points.iter().any(|y| r.shape.contains(y)))
                .map(|r| r.name.clone())
                .collect();
            if visited.is_empty() {
                format!("a run of {} {parts} from the start satisfies the formula", w.cell_count())
            } else {
                format!(
                    "a lasso of {} {parts} through {} satisfies the formula, avoiding every obstacle",
                    w.cell_count(),
                    english_list(&visited)
                )
            }
        }
        Realizability::Unknown(why) => why.to_string(),
        Realizability::Unrealizable(r) => match r {
            Refutation::StartOutsideWorkspace => "the start lies outside the workspace".into(),
            Refutation::StartInObstacle { obstacle } => format!("the start lies inside {obstacle}"),
            Refutation::GoalOutsideWorkspace { goal } => format!("{goal} lies outside the workspace"),
            Refutation::GoalCovered { goal, obstacles } => {
                format!("{goal} is covered by {}", english_list(obstacles))
            }
            Refutation::GoalUnreachable { goal, obstacles, boundary, .. } => {
                let mut walls = obstacles.clone();
                if *boundary {
                    walls.push("the workspace boundary".into());
                }
                let verb = if walls.len() == 1 { "encloses" } else { "enclose" };
                format!(
                    "{goal} lies outside the free region reachable from the start, which {} {verb}",
                    english_list(&walls)
                )
            }
            Refutation::ObstacleRequired { obstacle } => {
                format!("the formula requires visiting {obstacle}, which is an obstacle")
            }
            Refutation::DeadlineUnreachable { constraint, by, reach, certificate } => {
                let inner = certificate
                    .refutation
                    .as_ref()
                    .map(|r| {
                        let cut = Problem {
                            workspace: crate::geometry::Shape::Box(reach.clone()),
                            ..problem.clone()
                        };
                        reason(&Realizability::Unrealizable(r.clone()), &cut)
                    })
                    .unwrap_or_default();
                format!(
                    "{constraint} cannot hold: until {by} s every run from rest stays in the box {} reachable with the input bound, and there {inner}",
                    reach_text(reach)
                )
            }
            Refutation::Cover { leaves, .. } => format!(
                "no run satisfies the formula: the workspace, bisected into {leaves} boxes each shown inside, outside or across every obstacle and region, admits none"
            ),
            Refutation::NoAcceptingCycle { states, cells } => format!(
                "no run satisfies the formula: the {states} product states reachable from the start ({cells} free cells) contain no accepting cycle"
            ),
        },
    }
}
