//! Tasks with timed conjuncts. A refutation comes from the reach box: from
//! rest, with |u_j| <= umax_j, axis j moves at most umax_j t^r / r! by time t
//! (under the exact hold, and under forward Euler, whose n-step reach is
//! C(n, r) dt^r umax_j <= (n dt)^r umax_j / r!), so a conjunct that needs a
//! region by time t and whose untimed task is unrealizable in the world
//! cut to that box cannot hold. A realizable answer is a run that meets
//! every deadline and verifies: the untimed task is conjoined with the
//! goals in order of deadline (earliest first) and synthesized as usual.

use std::time::Instant;

use crate::certificate::{Certificate, Refutation, Verdict, CERTIFICATE_VERSION};
use crate::geometry::{BoxRegion, Shape};
use crate::ltl::{Formula, Timed};
use crate::product::{decide, DecisionStats, Realizability, UnknownReason};
use crate::record::Stamp;
use crate::spec::Problem;

use super::{synthesize_judged, Run, Start, SynthOptions, Timings};

/// A box holding every position reachable from the start by time `t`, cut
/// to the workspace; `None` unless the start is at rest and U and Y are
/// boxes. Rounded outward.
pub fn reach_box(problem: &Problem, t: f64) -> Option<BoxRegion> {
    let (Shape::Box(u), Shape::Box(y)) = (&problem.input, &problem.workspace) else {
        return None;
    };
    if !(problem.starts_at_rest() && t.is_finite() && t >= 0.0) {
        return None;
    }
    let r = problem.order as i32;
    let factorial: f64 = (1..=problem.order).map(|k| k as f64).product();
    let start = problem.start();
    let mut lo = Vec::with_capacity(problem.dims);
    let mut hi = Vec::with_capacity(problem.dims);
    for (j, s) in start.iter().enumerate() {
        let umax = u.lo[j].abs().max(u.hi[j].abs());
        let reach = umax * t.powi(r) / factorial;
        let reach = if reach.is_finite() {
            reach * (1.0 + 1e-9) + 1e-12 * (1.0 + s.abs())
        } else {
            f64::INFINITY
        };
        lo.push((s - reach).max(y.lo[j]));
        hi.push((s + reach).min(y.hi[j]));
    }
    Some(BoxRegion::new(lo, hi))
}

/// When a conjunct needs its region at the latest, and the untimed task it
/// needs by then.
fn needs(t: &Timed) -> (f64, Formula) {
    match t {
        Timed::Eventually { window, what } => (window.to, Formula::finally(what.clone())),
        // p must hold at the window's first instant.
        Timed::Always { window, what } => (window.from, Formula::finally(what.clone())),
        Timed::Until {
            window,
            hold,
            reach,
        } => (window.to, Formula::until(hold.clone(), reach.clone())),
    }
}

/// The refutation of one conjunct by the reach box, if there is one.
fn refute(problem: &Problem, t: &Timed, options: &SynthOptions) -> Option<Refutation> {
    let (by, task) = needs(t);
    let reach = reach_box(problem, by)?;
    if reach.is_empty() {
        return None;
    }
    let cut = Problem {
        workspace: Shape::Box(reach.clone()),
        formula: task,
        timed: vec![],
        ..problem.clone()
    };
    let (answer, _) = decide(&cut, &options.decide);
    let Realizability::Unrealizable(refutation) = answer else {
        return None;
    };
    Some(Refutation::DeadlineUnreachable {
        constraint: t.to_string(),
        by,
        reach,
        certificate: Box::new(Certificate {
            version: CERTIFICATE_VERSION,
            verdict: Verdict::Unrealizable,
            formula: cut.task(),
            witness: None,
            refutation: Some(refutation),
        }),
    })
}

/// Untimed tasks whose runs may meet the deadlines, most promising first:
/// the goals visited in order of deadline, then in any order, then on a
/// patrol tour (`G F`, ordered by distance); conjuncts `G[a, b] p` first
/// strengthened to `G p`, then left to the check.
fn schedules(problem: &Problem) -> Vec<Formula> {
    let mut reach: Vec<(f64, f64, Formula)> = Vec::new();
    let mut untils = Vec::new();
    let mut always = Vec::new();
    for t in &problem.timed {
        match t {
            Timed::Eventually { window, what } => {
                reach.push((window.to, window.from, what.clone()))
            }
            Timed::Until {
                window,
                hold,
                reach: goal,
            } => {
                untils.push(Formula::until(hold.clone(), goal.clone()));
                reach.push((window.to, window.from, goal.clone()));
            }
            Timed::Always { what, .. } => always.push(Formula::globally(what.clone())),
        }
    }
    reach.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let in_order = reach
        .iter()
        .rev()
        .fold(None, |later: Option<Formula>, (_, _, goal)| {
            Some(Formula::finally(match later {
                None => goal.clone(),
                Some(rest) => Formula::and(vec![goal.clone(), rest]),
            }))
        });
    let any_order: Vec<Formula> = reach
        .iter()
        .map(|(_, _, goal)| Formula::finally(goal.clone()))
        .collect();
    let mut out = Vec::new();
    for strengthen in [true, false] {
        if !strengthen && always.is_empty() {
            continue;
        }
        let patrol: Vec<Formula> = any_order.iter().cloned().map(Formula::globally).collect();
        for goals in [
            in_order.iter().cloned().collect::<Vec<_>>(),
            any_order.clone(),
            patrol,
        ] {
            let mut parts = vec![problem.formula.clone()];
            parts.extend(goals);
            parts.extend(untils.iter().cloned());
            if strengthen {
                parts.extend(always.iter().cloned());
            }
            let f = Formula::and(parts);
            if !out.contains(&f) {
                out.push(f);
            }
        }
    }
    out
}

/// An answer without a run, proven `decide_ms` after `start_time`.
fn answer_only(
    problem: &Problem,
    verdict: Realizability,
    stats: DecisionStats,
    start_time: Stamp,
    decide_ms: f64,
) -> Run {
    let timings = Timings {
        decide_ms,
        ..Timings::default()
    };
    Run::answer(problem, verdict, stats, start_time, timings)
}

/// [`super::synthesize`] for a task with timed conjuncts.
pub(super) fn synthesize_timed(problem: &Problem, options: &SynthOptions) -> Run {
    let start_time = Stamp::now();
    let started = Instant::now();
    let elapsed_ms = || started.elapsed().as_secs_f64() * 1e3;
    let untimed = Problem {
        timed: vec![],
        ..problem.clone()
    };
    // The untimed part is implied by the task: its refutation refutes it.
    let (verdict, stats) = decide(&untimed, &options.decide);
    if !matches!(verdict, Realizability::Realizable(_)) {
        return answer_only(problem, verdict, stats, start_time, elapsed_ms());
    }
    for t in &problem.timed {
        if let Some(refutation) = refute(problem, t, options) {
            let verdict = Realizability::Unrealizable(refutation);
            return answer_only(problem, verdict, stats, start_time, elapsed_ms());
        }
    }
    let mut last: Option<Run> = None;
    for formula in schedules(problem) {
        if crate::limits::exceeded(options.decide.deadline).is_some() {
            break;
        }
        let scheduled = Problem {
            formula,
            timed: vec![],
            ..problem.clone()
        };
        let mut run = synthesize_judged(&scheduled, options, problem, Start::WhenReady);
        if run.verified() {
            // The run is the proof: the answer is proven now.
            run.timings.decide_ms = elapsed_ms();
            run.start_time = start_time;
            run.decision_time = start_time.after(run.timings.decide_ms / 1e3);
            run.reason = met_reason(&run);
            return run;
        }
        last = Some(run);
    }
    let why = match last.as_ref().and_then(|r| r.check.as_ref()) {
        Some(check) => {
            let missed: Vec<String> = check
                .deadlines
                .iter()
                .filter(|d| !d.holds)
                .map(|d| {
                    format!(
                        "{} ({})",
                        d.constraint,
                        d.why.as_deref().unwrap_or("not met")
                    )
                })
                .collect();
            if missed.is_empty() {
                "the runs found do not verify".to_string()
            } else {
                format!("the best run found misses {}", missed.join(", "))
            }
        }
        None => match last.as_ref().and_then(|r| r.failure.as_ref()) {
            Some(failure) => failure.to_string(),
            None => "no run was made".into(),
        },
    };
    let verdict = Realizability::Unknown(UnknownReason::Unsupported(format!(
        "no run found meets every deadline, and no proof that none can: {why}"
    )));
    let mut run = answer_only(problem, verdict, stats, start_time, elapsed_ms());
    if let Some(tried) = last {
        run.trajectory = tried.trajectory;
        run.check = tried.check;
        run.failure = Some(super::SynthFailure::NoTimedRun(run.reason.clone()));
    }
    run
}

/// The reason of a run that meets its deadlines.
fn met_reason(run: &Run) -> String {
    let met: Vec<String> = run
        .check
        .iter()
        .flat_map(|c| &c.deadlines)
        .map(|d| match d.met_at {
            Some(t) => format!("{} at {t:.2} s", d.constraint),
            None => format!("{} throughout", d.constraint),
        })
        .collect();
    format!("a verified run meets every deadline: {}", met.join(", "))
}
