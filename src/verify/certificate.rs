//! Checks a `check` certificate against the problem, with plain arithmetic.

use super::grid::{self, World};
use crate::abstraction::Cell;
use crate::certificate::{Certificate, CERTIFICATE_VERSION};
use crate::certificate::{Refutation, Verdict, WitnessKind};
use crate::geometry::{BoxRegion, Shape};
use crate::ltl::{Formula, Lasso, Letter, Timed};
use crate::spec::Problem;

/// The outcome of checking a certificate.
#[derive(Clone, Debug, PartialEq)]
pub enum CertificateCheck {
    /// Every claim was checked and holds.
    Valid,
    /// A claim is false; the message says which.
    Invalid(String),
    /// The claim could not be checked here (too large, or outside box worlds).
    Unchecked(String),
}

fn boxes_of<'a>(
    regions: impl Iterator<Item = &'a crate::spec::Region>,
) -> Option<Vec<(&'a str, &'a BoxRegion)>> {
    regions
        .map(|r| r.shape.as_box().map(|b| (r.name.as_str(), b)))
        .collect()
}

/// Y, the regions the formula names and the obstacles, when all are boxes
/// (no other region can change the formula's truth).
type BoxWorld<'a> = (
    &'a BoxRegion,
    Vec<(&'a str, &'a BoxRegion)>,
    Vec<(&'a str, &'a BoxRegion)>,
);

fn box_world(problem: &Problem) -> Option<BoxWorld<'_>> {
    Some((
        problem.workspace.as_box()?,
        boxes_of(problem.formula_regions())?,
        boxes_of(problem.obstacles.iter())?,
    ))
}

/// Whether the relatively open cell meets the closed box (re-derived here).
fn cell_meets(c: &Cell, b: &BoxRegion) -> bool {
    (0..c.lo.len()).all(|j| {
        if c.lo[j] < c.hi[j] {
            b.lo[j] < c.hi[j] && c.lo[j] < b.hi[j]
        } else {
            b.lo[j] <= c.lo[j] && c.lo[j] <= b.hi[j]
        }
    })
}

fn cell_inside(c: &Cell, b: &BoxRegion) -> bool {
    (0..c.lo.len()).all(|j| b.lo[j] <= c.lo[j] && c.hi[j] <= b.hi[j])
}

/// Whether `a` meets the closure of `b`.
fn meets_closure(a: &Cell, b: &Cell) -> bool {
    cell_meets(a, &BoxRegion::new(b.lo.clone(), b.hi.clone()))
}

fn adjacent(a: &Cell, b: &Cell) -> bool {
    meets_closure(a, b) || meets_closure(b, a)
}

/// Whether the formula only asks to reach and recur to regions, recognised
/// here without the producer's simplifier: its conjuncts (nested `&`
/// flattened, `true` dropped, `G G` and `F F` collapsed) are `F p`, `G F p`,
/// or `G ψ` with ψ propositional over obstacles and true where none holds.
/// A formula the producer recognised after rewriting it, but that is not in
/// this form, is reported as not checked, never as checked.
fn reach_or_recur(f: &Formula, obstacles: &[&str]) -> bool {
    fn conjuncts<'a>(f: &'a Formula, out: &mut Vec<&'a Formula>) {
        match f {
            Formula::And(parts) => parts.iter().for_each(|p| conjuncts(p, out)),
            Formula::True => {}
            other => out.push(other),
        }
    }
    fn collapse(f: &Formula) -> &Formula {
        match f {
            Formula::Globally(a) if matches!(**a, Formula::Globally(_)) => collapse(a),
            Formula::Finally(a) if matches!(**a, Formula::Finally(_)) => collapse(a),
            other => other,
        }
    }
    let folded = fold_constants(f);
    let mut parts = Vec::new();
    conjuncts(&folded, &mut parts);
    parts.iter().all(|p| match collapse(p) {
        Formula::Finally(a) => matches!(collapse(a), Formula::Atom(_)),
        Formula::Globally(a) => match collapse(a) {
            Formula::Finally(b) => matches!(collapse(b), Formula::Atom(_)),
            psi => {
                psi.is_propositional()
                    && psi.atoms().iter().all(|x| obstacles.contains(&x.as_str()))
                    && Lasso::new(vec![], vec![Letter::new()]).satisfies(psi)
            }
        },
        _ => false,
    })
}

/// The formula with its constant parts evaluated (`true <-> G true` is
/// `true`), by the plain laws of each operator; verify's own, small rewrite.
fn fold_constants(f: &Formula) -> Formula {
    use Formula as F;
    let constant = |x: &F| match x {
        F::True => Some(true),
        F::False => Some(false),
        _ => None,
    };
    let not = |x: F| match x {
        F::True => F::False,
        F::False => F::True,
        other => F::Not(Box::new(other)),
    };
    let b = Box::new;
    match f {
        F::True | F::False | F::Atom(_) => f.clone(),
        F::Not(a) => not(fold_constants(a)),
        F::And(parts) | F::Or(parts) => {
            let and = matches!(f, F::And(_));
            let mut kept = Vec::new();
            for p in parts.iter().map(fold_constants) {
                match constant(&p) {
                    Some(v) if v == and => {}
                    Some(_) => return if and { F::False } else { F::True },
                    None => kept.push(p),
                }
            }
            match kept.len() {
                0 => {
                    if and {
                        F::True
                    } else {
                        F::False
                    }
                }
                1 => kept.pop().expect("one part"),
                _ => {
                    if and {
                        F::And(kept)
                    } else {
                        F::Or(kept)
                    }
                }
            }
        }
        F::Implies(x, y) => fold_constants(&F::Or(vec![F::Not(x.clone()), (**y).clone()])),
        F::Equiv(x, y) | F::Xor(x, y) => {
            let (x, y) = (fold_constants(x), fold_constants(y));
            let equiv = matches!(f, F::Equiv(..));
            match (constant(&x), constant(&y)) {
                (Some(p), Some(q)) => {
                    if (p == q) == equiv {
                        F::True
                    } else {
                        F::False
                    }
                }
                (Some(p), None) => {
                    if p == equiv {
                        y
                    } else {
                        not(y)
                    }
                }
                (None, Some(q)) => {
                    if q == equiv {
                        x
                    } else {
                        not(x)
                    }
                }
                (None, None) => {
                    if equiv {
                        F::Equiv(b(x), b(y))
                    } else {
                        F::Xor(b(x), b(y))
                    }
                }
            }
        }
        F::Globally(a) | F::Finally(a) => {
            let a = fold_constants(a);
            match constant(&a) {
                Some(_) => a,
                None if matches!(f, F::Globally(_)) => F::Globally(b(a)),
                None => F::Finally(b(a)),
            }
        }
        F::Until(x, y) | F::Release(x, y) | F::WeakUntil(x, y) | F::StrongRelease(x, y) => {
            let (x, y) = (fold_constants(x), fold_constants(y));
            match (f, constant(&x), constant(&y)) {
                // a U b and a M b need b; a R b and a W b hold while b does.
                (F::Until(..), _, Some(v)) | (F::Release(..), _, Some(v)) => {
                    if v {
                        F::True
                    } else {
                        F::False
                    }
                }
                (F::Until(..), Some(false), None) => y,
                (F::Until(..), Some(true), None) => F::Finally(b(y)),
                (F::Release(..), Some(true), None) => y,
                (F::Release(..), Some(false), None) => F::Globally(b(y)),
                (F::WeakUntil(..), Some(true), _) | (F::WeakUntil(..), _, Some(true)) => F::True,
                (F::WeakUntil(..), Some(false), _) => y,
                (F::WeakUntil(..), None, Some(false)) => F::Globally(b(x)),
                (F::StrongRelease(..), Some(false), _) | (F::StrongRelease(..), _, Some(false)) => {
                    F::False
                }
                (F::StrongRelease(..), Some(true), _) => y,
                (F::StrongRelease(..), None, Some(true)) => F::Finally(b(x)),
                (F::Until(..), None, None) => F::Until(b(x), b(y)),
                (F::Release(..), None, None) => F::Release(b(x), b(y)),
                (F::WeakUntil(..), None, None) => F::WeakUntil(b(x), b(y)),
                _ => F::StrongRelease(b(x), b(y)),
            }
        }
    }
}

/// Checks the certificate of an answer about `problem`.
pub fn verify_certificate(problem: &Problem, cert: &Certificate) -> CertificateCheck {
    use CertificateCheck::*;
    if cert.formula != problem.task() {
        return Invalid(format!(
            "the certificate is for `{}`, not `{}`",
            cert.formula,
            problem.task()
        ));
    }
    if cert.version != CERTIFICATE_VERSION {
        return Invalid(format!(
            "the certificate's version is {}; this verifier knows version {CERTIFICATE_VERSION}",
            cert.version
        ));
    }
    let start = problem.start();
    match (cert.verdict, &cert.witness, &cert.refutation) {
        (Verdict::Realizable, _, _) if !problem.timed.is_empty() => Invalid(
            "a task with timed conjuncts is proven realizable by a run that meets its deadlines, not by a lasso of cells: verify the run report".into(),
        ),
        (Verdict::Realizable, Some(_), None) if !problem.starts_at_rest() => {
            Invalid("a realizable answer needs a start at rest".into())
        }
        (Verdict::Realizable, Some(_), None) if !zero_inside(&problem.input) => {
            Invalid("a realizable answer needs 0 inside the input set".into())
        }
        (Verdict::Realizable, Some(w), None) if w.kind == WitnessKind::Plane => match &w.plane {
            Some(lasso) => match super::plane::verify_lasso(problem, lasso) {
                Ok(()) => Valid,
                Err(why) => Invalid(why),
            },
            None => Invalid("a plane witness has no plane lasso".into()),
        },
        (Verdict::Realizable, Some(w), None) if w.kind == WitnessKind::Polyline => match &w.polyline {
            Some(lasso) => match super::cover::verify_polyline(problem, lasso) {
                Ok(()) => Valid,
                Err(why) => Invalid(why),
            },
            None => Invalid("a polyline witness has no polyline".into()),
        },
        (Verdict::Realizable, Some(w), None) => {
            let Some((y, regions, obstacles)) = box_world(problem) else {
                return Unchecked("the world has non-box regions outside the plane".into());
            };
            if w.cycle.is_empty() || w.prefix.is_empty() {
                return Invalid("the lasso has an empty prefix or cycle".into());
            }
            let d = problem.dims;
            let all: Vec<&Cell> = w.prefix.iter().chain(&w.cycle).collect();
            for (k, c) in all.iter().enumerate() {
                if c.lo.len() != d
                    || c.hi.len() != d
                    || (0..d).any(|j| c.lo[j].partial_cmp(&c.hi[j]).is_none_or(|o| o.is_gt()))
                {
                    return Invalid(format!("cell {k} is malformed"));
                }
                if !cell_inside(c, y) {
                    return Invalid(format!("cell {k} leaves the workspace"));
                }
                if let Some((name, _)) = obstacles.iter().find(|(_, o)| cell_meets(c, o)) {
                    return Invalid(format!("cell {k} meets obstacle {name}"));
                }
            }
            let first = &w.prefix[0];
            let start_cell = Cell {
                lo: start.to_vec(),
                hi: start.to_vec(),
            };
            if !meets_closure(&start_cell, first) {
                return Invalid("the lasso does not begin at the start".into());
            }
            let steps: Vec<(&Cell, &Cell)> = all
                .windows(2)
                .map(|p| (p[0], p[1]))
                .chain(std::iter::once((
                    *all.last().expect("non-empty"),
                    &w.cycle[0],
                )))
                .collect();
            if let Some(k) = steps.iter().position(|(a, b)| !adjacent(a, b)) {
                return Invalid(format!("cells {k} and {} are not adjacent", k + 1));
            }
            // Only the regions the formula names can change its truth.
            let atoms = problem.formula.atoms();
            let regions: Vec<(&str, &BoxRegion)> = regions
                .into_iter()
                .filter(|(n, _)| atoms.contains(*n))
                .collect();
            let label = |c: &Cell| -> Letter {
                regions
                    .iter()
                    .filter(|(_, b)| cell_inside(c, b))
                    .map(|(n, _)| n.to_string())
                    .collect()
            };
            let (prefix, cycle): (Vec<Letter>, Vec<Letter>) = match w.kind {
                WitnessKind::Cells => {
                    if let Some((k, (name, _))) = all.iter().enumerate().find_map(|(k, c)| {
                        regions
                            .iter()
                            .find(|(_, b)| cell_meets(c, b) && !cell_inside(c, b))
                            .map(|r| (k, r))
                    }) {
                        return Invalid(format!(
                            "cell {k} is partly inside {name}, so it has no single label"
                        ));
                    }
                    (
                        w.prefix.iter().map(label).collect(),
                        w.cycle.iter().map(label).collect(),
                    )
                }
                WitnessKind::Plane | WitnessKind::Polyline => {
                    unreachable!("plane and polyline witnesses are checked above")
                }
                WitnessKind::Visits => {
                    let names: Vec<&str> = obstacles.iter().map(|(n, _)| *n).collect();
                    if !reach_or_recur(&problem.formula, &names) {
                        // Not in the form a visits witness stands for (the
                        // producer saw it after rewriting): re-decide instead.
                        return redecide(problem, true);
                    }
                    // While in a cell the path is in every region that contains
                    // the cell, and perhaps others: these letters are lower
                    // bounds, and a reach-or-recur formula is monotone and
                    // insensitive to inserted letters, so if it holds on them it
                    // holds on the path's word.
                    (
                        w.prefix.iter().map(label).collect(),
                        w.cycle.iter().map(label).collect(),
                    )
                }
            };
            if Lasso::new(prefix, cycle).satisfies(&problem.formula) {
                Valid
            } else {
                Invalid("the lasso's word does not satisfy the formula".into())
            }
        }
        (Verdict::Unrealizable, None, Some(r)) => verify_refutation(problem, r),
        (Verdict::Unknown, None, None) => Unchecked("an unknown answer claims nothing".into()),
        _ => Invalid("the certificate's verdict and evidence do not match".into()),
    }
}

/// Whether 0 lies inside U (a realizable answer needs it to hold the chain still).
fn zero_inside(u: &Shape) -> bool {
    match u {
        Shape::Box(b) => (0..b.dims()).all(|j| b.lo[j] < 0.0 && 0.0 < b.hi[j]),
        Shape::Polytope(p) => p.k.iter().all(|&k| k > 0.0),
    }
}

fn verify_refutation(problem: &Problem, r: &Refutation) -> CertificateCheck {
    use CertificateCheck::*;
    let start = problem.start();
    let obstacle = |name: &str| problem.obstacles.iter().find(|o| o.name == name);
    match r {
        Refutation::StartOutsideWorkspace => match &problem.workspace {
            Shape::Box(y) if !y.contains(start) => Valid,
            Shape::Box(_) => Invalid("the start lies in the workspace".into()),
            Shape::Polytope(_) => match super::plane::start_inside(problem, &problem.workspace)
                .map(|inside| !inside)
            {
                Some(true) => Valid,
                Some(false) => Invalid("the start lies in the workspace".into()),
                None => Unchecked("the workspace is not a box, nor a polygon in the plane".into()),
            },
        },
        Refutation::StartInObstacle { obstacle: name } => {
            let Some(o) = obstacle(name) else {
                return Invalid(format!("{name} is not an obstacle of the problem"));
            };
            // Exact for boxes and polygons in the plane; elsewhere only a
            // start clearly inside in floating point counts.
            let inside = match &o.shape {
                Shape::Box(b) => Some(b.contains(start)),
                Shape::Polytope(p) => super::plane::start_inside(problem, &o.shape).or_else(|| {
                    let slack = p
                        .h
                        .iter()
                        .zip(&p.k)
                        .map(|(row, k)| row.iter().zip(start).map(|(a, b)| a * b).sum::<f64>() - k)
                        .fold(f64::NEG_INFINITY, f64::max);
                    (slack < -1e-9).then_some(true)
                }),
            };
            match inside {
                Some(true) => Valid,
                Some(false) => Invalid(format!("the start is not in {name}")),
                None => Unchecked(format!(
                    "the start is too near the boundary of {name} to decide in floating point"
                )),
            }
        }
        Refutation::DeadlineUnreachable {
            constraint,
            by,
            reach,
            certificate,
        } => verify_deadline(problem, constraint, *by, reach, certificate),
        Refutation::Cover { leaves, tree } => super::cover::verify_cover(problem, *leaves, tree),
        // The other refutations are re-decided on the full grid.
        _ => redecide(problem, false),
    }
}

/// A deadline refutation: the conjunct is the problem's and needs its
/// region by `by`; `reach` holds every position reachable from rest by
/// then (recomputed here: axis j moves at most umax_j t^r / r!); and the
/// untimed task it needs is refuted in the world cut to `reach`.
fn verify_deadline(
    problem: &Problem,
    constraint: &str,
    by: f64,
    reach: &BoxRegion,
    inner: &Certificate,
) -> CertificateCheck {
    use CertificateCheck::*;
    let Some(t) = problem.timed.iter().find(|t| t.to_string() == constraint) else {
        return Invalid(format!(
            "`{constraint}` is not a timed conjunct of the task"
        ));
    };
    let (needed_by, task) = match t {
        Timed::Eventually { window, what } => (window.to, Formula::Finally(Box::new(what.clone()))),
        Timed::Always { window, what } => (window.from, Formula::Finally(Box::new(what.clone()))),
        Timed::Until {
            window,
            hold,
            reach,
        } => (
            window.to,
            Formula::Until(Box::new(hold.clone()), Box::new(reach.clone())),
        ),
    };
    if by != needed_by {
        return Invalid(format!(
            "`{constraint}` needs its region by {needed_by} s, not {by} s"
        ));
    }
    if !problem.starts_at_rest() {
        return Invalid("a deadline refutation needs a start at rest".into());
    }
    let (Shape::Box(u), Shape::Box(y)) = (&problem.input, &problem.workspace) else {
        return Unchecked("the input set or the workspace is not a box".into());
    };
    let d = problem.dims;
    if reach.lo.len() != d || reach.hi.len() != d {
        return Invalid("the reach box has the wrong dimension".into());
    }
    let r = problem.order as i32;
    let factorial: f64 = (1..=problem.order).map(|k| k as f64).product();
    let start = problem.start();
    for (j, s) in start.iter().enumerate() {
        let umax = u.lo[j].abs().max(u.hi[j].abs());
        let moved = umax * by.powi(r) / factorial * (1.0 + 1e-12);
        let lo = (s - moved).max(y.lo[j]);
        let hi = (s + moved).min(y.hi[j]);
        if !(reach.lo[j] <= lo && hi <= reach.hi[j]) {
            return Invalid(format!(
                "the reach box misses positions reachable by {by} s on axis {}",
                j + 1
            ));
        }
    }
    let cut = Problem {
        workspace: Shape::Box(reach.clone()),
        formula: task,
        timed: vec![],
        ..problem.clone()
    };
    match verify_certificate(&cut, inner) {
        Valid if inner.verdict == Verdict::Unrealizable => Valid,
        Valid => Invalid("the inner certificate does not refute the task".into()),
        Invalid(why) => Invalid(format!("in the world cut to the reach box: {why}")),
        Unchecked(why) => Unchecked(format!("in the world cut to the reach box: {why}")),
    }
}

/// Re-decides the answer on the full grid with verify's own tableau: valid
/// when it agrees that the formula is (or is not) realizable.
fn redecide(problem: &Problem, claimed_realizable: bool) -> CertificateCheck {
    let Some((y, regions, obstacles)) = box_world(problem) else {
        return match super::plane::realizable(problem) {
            Some(found) => agreement(found, claimed_realizable),
            None => CertificateCheck::Unchecked(
                "the world has non-box regions outside the plane, or too many lines to re-check"
                    .into(),
            ),
        };
    };
    let world = World {
        workspace: y,
        regions,
        obstacles: obstacles.iter().map(|o| o.1).collect(),
        start: problem.start(),
    };
    match grid::realizable(&world, &problem.formula) {
        Some(found) => agreement(found, claimed_realizable),
        None => CertificateCheck::Unchecked(format!(
            "the grid is too large to re-check (over {} cells)",
            grid::LIMIT
        )),
    }
}

/// Valid when the re-decision agrees with the claim.
fn agreement(found: bool, claimed_realizable: bool) -> CertificateCheck {
    match (found, claimed_realizable) {
        (a, b) if a == b => CertificateCheck::Valid,
        (true, _) => CertificateCheck::Invalid("a run satisfying the formula exists".into()),
        (false, _) => CertificateCheck::Invalid("no run satisfies the formula".into()),
    }
}
