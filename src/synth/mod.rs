//! The facade that chains the stages: decide, plan, control, simulate,
//! verify. The CLI and the trial runner both call it, so the orchestration
//! exists once.

use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};

use crate::abstraction::Cell;
use crate::control::{discretize, lqr, Gain, Model};
use crate::plan::{plan, PlanOptions, Polyline};
use crate::product::{
    decide, reason, DecideOptions, DecisionStats, Realizability, Witness, WitnessKind,
};
use crate::record::Stamp;
use crate::sim::{
    continued, motion, simulate, with_periodic_cycle, CorridorMoving, Dropping, FreeSpace,
    MotionKind, Moving, SearchBudget, SimOptions, Trajectory,
};
use crate::spec::Problem;
use crate::verify::{verify_trajectory, Stepping, TrajectoryCheck};

mod timed;
pub use timed::reach_box;

/// Options for [`synthesize`].
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default)]
pub struct SynthOptions {
    /// Limits of the decision.
    pub decide: DecideOptions,
    /// Waypoint placement.
    pub plan: PlanOptions,
    /// Simulation.
    pub sim: SimOptions,
    /// Whether to simulate and verify (off: decide, plan and control only).
    pub skip_simulation: bool,
    /// LQR weights: state (Q = q I) and input (R = rho); both 1 when zero.
    pub lqr_weights: (f64, f64),
    /// The fastest kind of motion to try; a run that does not verify falls
    /// back to the next kind (corridor, blend, stop).
    pub motion: MotionKind,
    /// Distance blends keep from every obstacle (`--clearance`; waypoints
    /// and shortcuts keep `plan.margin` and `plan.clearance`).
    pub clearance: f64,
    /// Time the corridor search may spend improving the witness's motion
    /// (a first-order chain's, and the alternative lasso's, get a quarter;
    /// from order 2 to 6, the search while the chain is held gets half).
    #[serde(skip)]
    pub search_budget: SearchBudget,
    /// The search made while the chain runs its motion through the corridor.
    #[serde(skip)]
    pub moving_search: MovingSearch,
}

impl Default for SynthOptions {
    fn default() -> Self {
        SynthOptions {
            decide: DecideOptions::default(),
            plan: PlanOptions::default(),
            sim: SimOptions::default(),
            skip_simulation: false,
            lqr_weights: (0.0, 0.0),
            motion: MotionKind::Corridor,
            clearance: 0.0,
            search_budget: CORRIDOR_BUDGET,
            moving_search: MOVING_SEARCH,
        }
    }
}

/// Wall-clock time of each stage, in milliseconds.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Timings {
    /// Realizability decision, up to the proven answer.
    pub decide_ms: f64,
    /// Building the witness lasso after the answer was proven.
    pub witness_ms: f64,
    /// Waypoints and certificates.
    pub plan_ms: f64,
    /// Riccati solve.
    pub control_ms: f64,
    /// Closed-loop simulation.
    pub simulate_ms: f64,
    /// Independent verification.
    pub verify_ms: f64,
}

impl Timings {
    /// The benchmark's decision time: from having the instance to the proven
    /// answer, in seconds. Execution begins then (holding the chain at rest
    /// while the plan is made), so nothing else counts.
    pub fn decision_seconds(&self) -> f64 {
        self.decide_ms / 1e3
    }
}

/// Why a proven answer gave no verified run.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SynthFailure {
    /// A time or memory limit was reached after the answer was proven.
    #[error("{limit} was reached {stage}, so no run was made (the answer stands)")]
    Limit {
        /// The limit, in words.
        limit: String,
        /// Where it was reached.
        stage: &'static str,
    },
    /// The chain is longer than synthesis handles.
    #[error("synthesis handles chains of order up to {max}: beyond, the discrete Riccati equation cannot be solved accurately in double precision (the answer stands)")]
    OrderTooHigh {
        /// The highest order synthesized.
        max: usize,
    },
    /// The waypoints could not be placed or certified.
    #[error("{0}")]
    Plan(String),
    /// The feedback gain could not be computed.
    #[error("{0}")]
    Control(String),
    /// Holding the chain while planning would take too many samples.
    #[error("holding the chain while planning would take {samples} samples at a period of {period} s, beyond the limit of {limit}")]
    HoldTooLong {
        /// Samples the hold would take.
        samples: f64,
        /// The sample period (seconds).
        period: f64,
        /// Most samples a run may hold.
        limit: usize,
    },
    /// The motion could not be made or simulated.
    #[error("{0}")]
    Simulation(String),
    /// A sample or segment breaks a hard constraint.
    #[error("verification failed at sample {sample}: {what}")]
    Violation {
        /// The sample.
        sample: usize,
        /// What is wrong.
        what: String,
    },
    /// The formula does not hold on the run's word.
    #[error("verification failed: the formula does not hold on the simulated run")]
    FormulaFails,
    /// The run holds no complete cycle.
    #[error("the run is not verified: it holds no complete cycle, so the formula was not evaluated (simulate longer)")]
    NoCompleteCycle,
    /// The last cycle does not end where it began.
    #[error("the run is not verified: its last cycle does not end where it began")]
    NotPeriodic,
    /// Timed conjuncts the run does not meet.
    #[error("the run misses {}", .0.join(", "))]
    DeadlinesMissed(Vec<String>),
    /// No run met every deadline of a timed task (its answer is unknown).
    #[error("{0}")]
    NoTimedRun(String),
}

/// Everything a synthesis run produced.
#[derive(Clone, Debug)]
pub struct Run {
    /// The answer.
    pub verdict: Realizability,
    /// Its one-sentence reason.
    pub reason: String,
    /// Sizes seen while deciding.
    pub stats: DecisionStats,
    /// The certified polyline (realizable answers).
    pub polyline: Option<Polyline>,
    /// The LQR gain (realizable answers).
    pub gain: Option<Gain>,
    /// The simulated trajectory.
    pub trajectory: Option<Trajectory>,
    /// The independent check of the trajectory.
    pub check: Option<TrajectoryCheck>,
    /// Why a realizable answer produced no verified run, if it did not.
    pub failure: Option<SynthFailure>,
    /// Stage timings.
    pub timings: Timings,
    /// Sample period used.
    pub dt: f64,
    /// When the problem was received (system clock).
    pub start_time: Stamp,
    /// When the answer was proven and execution began.
    pub decision_time: Stamp,
    /// Samples at the start of the trajectory in which the chain is held at
    /// rest (input 0) while the plan and the gain are computed; the plan
    /// starts from Xinit at the period boundary after they are ready.
    pub hold_steps: usize,
    /// How the verified (or last tried) run moves.
    pub motion: Option<MotionKind>,
}

impl Run {
    /// An answer, before any run is made: the decision was proven
    /// `timings.decide_ms` after `start_time`.
    fn answer(
        problem: &Problem,
        verdict: Realizability,
        stats: DecisionStats,
        start_time: Stamp,
        timings: Timings,
    ) -> Run {
        Run {
            reason: reason(&verdict, problem),
            verdict,
            stats,
            polyline: None,
            gain: None,
            trajectory: None,
            check: None,
            failure: None,
            decision_time: start_time.after(timings.decide_ms / 1e3),
            timings,
            dt: problem.period.unwrap_or(DEFAULT_PERIOD),
            start_time,
            hold_steps: 0,
            motion: None,
        }
    }

    /// Whether the run was made and verified: no violation, and the formula
    /// evaluated and holding on complete, periodic cycles.
    pub fn verified(&self) -> bool {
        self.failure.is_none() && self.check.as_ref().is_some_and(TrajectoryCheck::verified)
    }

    /// The witness of a realizable answer.
    pub fn witness(&self) -> Option<&Witness> {
        match &self.verdict {
            Realizability::Realizable(w) => Some(w),
            _ => None,
        }
    }
}

/// Highest order synthesized. Runs verify up to r = 20; from about r = 24 the
/// Riccati residual check refuses the gain; far beyond, the solve only wastes time.
pub const MAX_SYNTHESIS_ORDER: usize = 32;

/// The sample period when the problem gives none (continuous time).
pub const DEFAULT_PERIOD: f64 = 0.01;

fn ms(since: Instant) -> f64 {
    since.elapsed().as_secs_f64() * 1e3
}

/// Decides, and for a realizable answer plans, controls, simulates and verifies.
///
/// # Example
/// ```
/// let p = chainsynth::spec::parse("s", "system { dims 1 order 2 input box [-1, 1] period 0.05 }
///     workspace box [-10, 10]  region goal = box [3, 4]  init [0]  spec G F goal").unwrap();
/// let run = chainsynth::synth::synthesize(&p, &Default::default());
/// assert!(run.check.unwrap().passed());
/// ```
pub fn synthesize(problem: &Problem, options: &SynthOptions) -> Run {
    if problem.timed.is_empty() {
        synthesize_judged(problem, options, problem, Start::AtDecision)
    } else {
        timed::synthesize_timed(problem, options)
    }
}

/// An answer of [`check`], with the run that proves it when the task is timed.
#[derive(Clone, Debug)]
pub struct Checked {
    /// The answer.
    pub verdict: Realizability,
    /// Its one-sentence reason.
    pub reason: String,
    /// Sizes seen while deciding.
    pub stats: DecisionStats,
    /// For a task with timed conjuncts, the run made to decide it.
    pub run: Option<Run>,
}

/// Decides realizability; for a task with timed conjuncts that takes a run
/// (the proof of a realizable answer is a run that meets every deadline),
/// which is returned with the answer.
///
/// # Example
/// ```
/// let p = chainsynth::spec::parse("s", "system { dims 1 order 2 input box [-1, 1] period 0.05 }
///     workspace box [-10, 10]  region goal = box [3, 4]  init [0]  spec F[0, 1] goal").unwrap();
/// let checked = chainsynth::synth::check(&p, &Default::default());
/// assert_eq!(checked.verdict.verdict(), chainsynth::certificate::Verdict::Unrealizable);
/// ```
pub fn check(problem: &Problem, options: &DecideOptions) -> Checked {
    if problem.timed.is_empty() {
        let (verdict, stats) = decide(problem, options);
        return Checked {
            reason: reason(&verdict, problem),
            verdict,
            stats,
            run: None,
        };
    }
    let options = SynthOptions {
        decide: options.clone(),
        ..SynthOptions::default()
    };
    let run = synthesize(problem, &options);
    Checked {
        verdict: run.verdict.clone(),
        reason: run.reason.clone(),
        stats: run.stats.clone(),
        run: Some(run),
    }
}

/// When the run's first row is taken.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Start {
    /// At the decision: the chain is held at rest while the motion is made.
    AtDecision,
    /// When the motion is ready: a timed task's answer is proven by its
    /// run, so execution, and its clock, begin after the whole synthesis.
    WhenReady,
}

/// [`synthesize`] of `problem`, whose run is verified against `judge` (the
/// same problem, or the timed task that `problem` schedules).
fn synthesize_judged(
    problem: &Problem,
    options: &SynthOptions,
    judge: &Problem,
    start: Start,
) -> Run {
    let dt = problem.period.unwrap_or(DEFAULT_PERIOD);
    let start_time = Stamp::now();
    let started = Instant::now();
    let (verdict, stats) = decide(problem, &options.decide);
    // The answer was proven at `stats.proven_seconds`; the witness built after
    // it is part of planning the motion, done while the chain is held.
    let whole_ms = ms(started);
    let decide_ms = (stats.proven_seconds * 1e3).min(whole_ms);
    let mut timings = Timings {
        decide_ms,
        witness_ms: whole_ms - decide_ms,
        ..Timings::default()
    };
    let mut run = Run::answer(problem, verdict, stats, start_time, timings.clone());
    let Realizability::Realizable(witness) = &run.verdict else {
        return run;
    };
    let kind = witness.kind;
    let obstacles: Vec<_> = problem
        .obstacles
        .iter()
        .filter_map(|o| o.shape.as_box().cloned())
        .collect();
    let started = Instant::now();
    let polyline = match (&witness.plane, &witness.polyline) {
        (Some(lasso), _) => plane_plan(problem, lasso),
        (_, Some(lasso)) => crate::plan::polyline_plan(lasso, problem),
        _ => plan(witness, problem.start(), &obstacles, &options.plan),
    };
    // The alternative lassos are only ever run through the corridor, and
    // only when they plan.
    let alternatives: Vec<(Witness, Polyline)> = witness
        .alternative
        .as_deref()
        .into_iter()
        .chain(witness.crossing_toward.as_deref())
        .chain(&witness.reordered)
        .filter(|_| options.motion == MotionKind::Corridor)
        .filter_map(|w| {
            let polyline = plan(w, problem.start(), &obstacles, &options.plan).ok()?;
            Some((w.clone(), polyline))
        })
        .collect();
    timings.plan_ms = ms(started);
    // The limits hold past the decision too: a proven answer stands, but no
    // run is claimed once a limit is reached.
    let limit_reached = |stage: &'static str| {
        crate::limits::exceeded(options.decide.deadline).map(|limit| SynthFailure::Limit {
            limit: limit.to_string(),
            stage,
        })
    };
    if let Some(why) = limit_reached("while planning") {
        run.failure = Some(why);
        run.timings = timings;
        return run;
    }
    if problem.order > MAX_SYNTHESIS_ORDER {
        run.failure = Some(SynthFailure::OrderTooHigh {
            max: MAX_SYNTHESIS_ORDER,
        });
        return run;
    }
    let started = Instant::now();
    let (a, b) = discretize(problem.order, dt, options.sim.model);
    let (q, rho) = match options.lqr_weights {
        (0.0, 0.0) => (1.0, 1.0),
        weights => weights,
    };
    let gain = lqr(&a, &b, q, rho);
    timings.control_ms = ms(started);
    run.timings = timings.clone();
    let (mut polyline, gain) = match (polyline, gain) {
        (Ok(p), Ok(g)) => (p, g),
        (Err(e), _) => {
            run.failure = Some(SynthFailure::Plan(e.to_string()));
            return run;
        }
        (_, Err(e)) => {
            run.failure = Some(SynthFailure::Control(e.to_string()));
            return run;
        }
    };
    // Execution began at the decision: the chain is held at rest (input 0
    // keeps a state at rest where it is) until a motion is ready, and the
    // motion starts at the next period boundary. Each motion tried is part
    // of that preparation, so the hold is counted when the motion is used.
    let prepared_before = (timings.witness_ms + timings.plan_ms + timings.control_ms) / 1e3;
    let preparing = Instant::now();
    let hold_steps = |run: &mut Run| -> bool {
        let seconds = prepared_before + preparing.elapsed().as_secs_f64();
        let hold = if problem.starts_at_rest() && start == Start::AtDecision {
            (seconds / dt).ceil()
        } else {
            0.0
        };
        let sample_bytes = crate::sim::sample_bytes(problem.dims, problem.order);
        if !(hold < crate::sim::MAX_SAMPLES as f64
            && crate::limits::fits(hold as usize, sample_bytes))
        {
            run.failure = Some(SynthFailure::HoldTooLong {
                samples: hold,
                period: dt,
                limit: crate::sim::MAX_SAMPLES,
            });
            return false;
        }
        run.hold_steps = hold as usize;
        true
    };
    if !hold_steps(&mut run) {
        return run;
    }
    if let Some(why) = limit_reached("before the simulation") {
        run.failure = Some(why);
        run.timings = timings;
        return run;
    }
    if !options.skip_simulation {
        let started = Instant::now();
        let grown: Vec<crate::geometry::BoxRegion> = obstacles
            .iter()
            .map(|o| {
                let c = options.clearance;
                crate::geometry::BoxRegion::new(
                    o.lo.iter().map(|v| v - c).collect(),
                    o.hi.iter().map(|v| v + c).collect(),
                )
            })
            .collect();
        // Blends keep the clearance asked for: boxes grown by it, polygons
        // with every facet moved out by it.
        let grown_polygons: Vec<crate::geometry::Polytope> = match kind {
            WitnessKind::Plane => problem
                .obstacles
                .iter()
                .map(|o| {
                    let mut p = o.shape.to_polytope();
                    for (row, k) in p.h.iter().zip(p.k.iter_mut()) {
                        *k += options.clearance * row.iter().map(|a| a * a).sum::<f64>().sqrt();
                    }
                    p
                })
                .collect(),
            _ => Vec::new(),
        };
        let corner_free = |a: &[f64], b: &[f64], c: &[f64]| match kind {
            WitnessKind::Plane => crate::plan::plane::triangle_misses([a, b, c], &grown_polygons),
            _ => grown
                .iter()
                .all(|o| crate::plan::triangle_misses_box(a, b, c, o)),
        };
        let blending = crate::sim::Blending {
            corner_free: &corner_free,
        };
        let same_word = same_word(problem, kind);
        let free = free_space(problem, kind);
        let budget = match problem.order {
            1 => options.search_budget.scaled(FIRST_ORDER_BUDGET_SHARE),
            _ => options.search_budget,
        };
        // The search made while the chain is held is cut short when another
        // is made while it moves. A first-order chain's first motion is at
        // full speed already; above the orders the structured method solves,
        // Clarabel's programs are too slow for the rounds, and the held
        // search cut short found later motions (scale-order r07 to r12: 9 of
        // 12 later, r11-s2 26.3 s against 51.8 s).
        let moving_search = MovingSearch {
            rounds: match problem.order {
                2..=crate::sim::STRUCTURED_MAX_ORDER => options.moving_search.rounds,
                _ => 0,
            },
            ..options.moving_search
        };
        let held_budget = match moving_search.rounds {
            0 => budget,
            _ => budget.scaled(HELD_BUDGET_SHARE),
        };
        let through_corridor = CorridorMoving {
            margin: CORRIDOR_MARGIN,
            clearance: options.clearance,
            budget: crate::sim::search_budget(held_budget, problem.order),
            same_word: &same_word,
            free: free.as_ref(),
            dropping: Dropping::for_order(problem.order),
        };
        // An alternative's share is of the whole budget: with a share of the
        // witness's own loose search, fewer alternatives were seen to be
        // faster (dense 069, order 2: 9.38 s against 8.77 s).
        let alternative_corridor = CorridorMoving {
            budget: held_budget.scaled(ALTERNATIVE_BUDGET_SHARE),
            ..through_corridor
        };
        let stepping = match options.sim.model {
            Model::Euler => Stepping::Euler,
            Model::Zoh => Stepping::Zoh,
        };
        // A motion simulated and checked from the end of a hold.
        let run_motion = |motion: crate::sim::Motion, hold_steps: usize| -> Attempt {
            let mut sim = options.sim.clone();
            if let Some(total) = sim.duration {
                let held = hold_steps as f64 * dt;
                sim.duration = Some((total - timings.decision_seconds() - held).max(0.0));
            }
            let mut trajectory = simulate(
                &motion,
                &problem.init,
                &problem.input,
                problem.order,
                dt,
                &gain,
                &sim,
            )?;
            hold_at_start(&mut trajectory, &problem.init, hold_steps);
            let verifying = Instant::now();
            let check = verify_trajectory(
                judge,
                &trajectory.states,
                &trajectory.inputs,
                dt,
                stepping,
                &trajectory.cycle_starts,
            );
            Ok(Some(Ran {
                trajectory,
                check,
                verify_ms: ms(verifying),
                motion,
            }))
        };
        // The motions of the candidates (the witness's polyline, then its
        // alternative's), searched in turn while the chain is held, each
        // simulated and checked from the end of that one hold.
        let attempt = |candidates: &[(&Polyline, &Moving)], run: &mut Run| -> Vec<Attempt> {
            let motions: Vec<_> = candidates
                .iter()
                .map(|&(polyline, moving)| {
                    motion(
                        polyline,
                        &problem.init,
                        &problem.input,
                        problem.order,
                        dt,
                        &options.sim,
                        moving,
                    )
                })
                .collect();
            let found = motions.iter().any(|m| matches!(m, Ok(Some(_))));
            if found && !hold_steps(run) {
                return candidates.iter().map(|_| Ok(None)).collect();
            }
            motions
                .into_iter()
                .map(|motion| match motion? {
                    Some(motion) => run_motion(motion, run.hold_steps),
                    None => Ok(None),
                })
                .collect()
        };
        // A motion that keeps moving and does not verify falls back to
        // blending, and that to stopping at every waypoint, which is always
        // certified.
        let all = [
            Moving::Corridor(&through_corridor),
            Moving::Blend(&blending),
            Moving::Stop,
        ];
        // The corridor is certified against boxes only: a polygon world
        // blends where its triangles are certified, or stops; a polyline
        // witness stops.
        let first = match kind {
            WitnessKind::Plane => all.len() - 2,
            WitnessKind::Polyline => all.len() - 1,
            _ => all
                .iter()
                .position(|m| m.kind() == options.motion)
                .unwrap_or(0),
        };
        let tries = &all[first..];
        // The rivals of the witness's own motion through the corridor: the
        // same lasso through every stage (a dropped stage can be the room a
        // chain of order two or more needs to turn a corner at speed), the
        // same lasso with its corners bridged, each at the orders it is
        // raced at and where its stages differ, and the alternative lassos.
        let witness_rivals = [
            (
                Dropping::KeepEvery,
                problem.order <= KEEPING_RIVAL_MAX_ORDER,
            ),
            (
                Dropping::BridgingCorners,
                problem.order == BRIDGING_RIVAL_ORDER,
            ),
        ];
        let rivals: Vec<Rival> = witness_rivals
            .into_iter()
            .filter(|&(dropping, raced)| {
                let rival = CorridorMoving {
                    dropping,
                    ..through_corridor
                };
                // A rival growing its stages as the witness does (keeping
                // every stage at order 1) is the witness: its stages are
                // not grown twice to find that out.
                raced
                    && options.motion == MotionKind::Corridor
                    && dropping != through_corridor.dropping
                    && crate::sim::stages_differ(&polyline, &through_corridor, &rival)
            })
            .map(|(dropping, _)| Rival {
                lasso: None,
                dropping,
            })
            .chain((0..alternatives.len()).map(|i| Rival {
                lasso: Some(i),
                dropping: through_corridor.dropping,
            }))
            .collect();
        let mut attempted = Ok(None);
        for moving in tries {
            // Through the corridor, the witness's motion and its rivals are
            // all tried; the one that sees every goal soonest is run.
            let others = if moving.kind() == MotionKind::Corridor {
                &rivals[..]
            } else {
                &[]
            };
            let polyline_of = |rival: &Rival| rival.lasso.map_or(&polyline, |i| &alternatives[i].1);
            let screening: Vec<CorridorMoving> = others
                .iter()
                .map(|rival| CorridorMoving {
                    dropping: rival.dropping,
                    ..alternative_corridor
                })
                .collect();
            let screening: Vec<Moving> = screening.iter().map(Moving::Corridor).collect();
            let candidates: Vec<(&Polyline, &Moving)> = std::iter::once((&polyline, moving))
                .chain(others.iter().map(polyline_of).zip(&screening))
                .collect();
            let mut attempts = attempt(&candidates, &mut run);
            let mut chosen = 0;
            for i in 1..attempts.len() {
                if runs_instead(&attempts[i], &attempts[chosen], options.clearance) {
                    chosen = i;
                }
            }
            // A rival that sees every goal sooner on a share of the budget
            // is searched again with all of it, and run if that is sooner
            // still, hold and all (dense 069, order 2: every goal seen after
            // 9.5 s on its witness, 8.8 s on the lasso crossing towards its
            // visits, searched again). Where a search is made while the
            // chain moves, that one continues the rival's motion instead,
            // and the hold is spared (fresh orders 2 and 3, two alternating
            // runs each: first cycles 0.9966 as long; dense 1197 7.65 ->
            // 7.56 s, held 0.25 s instead of 0.35 s).
            let again = chosen
                .checked_sub(1)
                .map(|i| &others[i])
                .filter(|_| moving_search.rounds == 0);
            if let Some(rival) = again {
                // The hold (and a hold too long to be had) are those of the
                // attempt run.
                let (held, failure) = (run.hold_steps, run.failure.clone());
                let searched = CorridorMoving {
                    dropping: rival.dropping,
                    ..through_corridor
                };
                let mut again = attempt(
                    &[(polyline_of(rival), &Moving::Corridor(&searched))],
                    &mut run,
                );
                if runs_instead(&again[0], &attempts[chosen], options.clearance) {
                    attempts[chosen] = again.swap_remove(0);
                } else {
                    (run.hold_steps, run.failure) = (held, failure);
                }
            }
            let lasso = chosen.checked_sub(1).and_then(|i| others[i].lasso);
            if let Some((witness, other_polyline)) = lasso.map(|i| &alternatives[i]) {
                run.verdict = Realizability::Realizable(witness.clone());
                run.reason = reason(&run.verdict, problem);
                polyline = other_polyline.clone();
            }
            attempted = attempts.swap_remove(chosen);
            // While the chain runs the first samples of the motion chosen,
            // the rest is searched again from the state it will be in, in
            // rounds (see `MovingSearch`).
            if let Moving::Corridor(_) = moving {
                let MovingSearch { window, rounds } = moving_search;
                let kept_per_round = (window.as_secs_f64() / dt).ceil() as usize;
                // The motion starts at the end of the hold; unheld, when it is
                // ready.
                let starts = match run.hold_steps {
                    0 => Instant::now(),
                    held => {
                        let after = (held as f64 * dt - prepared_before).max(0.0);
                        preparing + Duration::from_secs_f64(after)
                    }
                };
                for round in 1..=rounds {
                    let Ok(Some(ran)) = &attempted else { break };
                    let at = round * kept_per_round;
                    let kept_until = starts + Duration::from_secs_f64(at as f64 * dt);
                    let deadline = kept_until
                        .checked_sub(window.mul_f64(MOVING_SEARCH_SLACK))
                        .unwrap_or(kept_until);
                    let found = ran.check.verified().then(|| {
                        continued(
                            &ran.motion,
                            at,
                            &problem.input,
                            problem.order,
                            dt,
                            &options.sim,
                            deadline,
                        )
                    });
                    // No motion from here; from further on, perhaps.
                    let Some(motion) = found.flatten() else {
                        continue;
                    };
                    // Found once the chain has run past the samples kept, it
                    // comes too late.
                    if Instant::now() > kept_until {
                        continue;
                    }
                    let again = run_motion(motion, run.hold_steps);
                    let verified = matches!(&again, Ok(Some(r)) if r.check.verified());
                    if verified && runs_instead(&again, &attempted, options.clearance) {
                        attempted = again;
                    }
                }
            }
            // Every pass after the first runs the cycle searched again on
            // its own, when that is shorter and verifies.
            if let (Moving::Corridor(_), Ok(Some(ran))) = (moving, &attempted) {
                let periodic = ran.check.verified().then(|| {
                    with_periodic_cycle(
                        &ran.motion,
                        &problem.input,
                        problem.order,
                        dt,
                        &options.sim,
                        crate::sim::search_budget(
                            periodic_budget(budget, problem.order),
                            problem.order,
                        ),
                    )
                });
                if let Some(motion) = periodic.flatten() {
                    let again = run_motion(motion, run.hold_steps);
                    if matches!(&again, Ok(Some(ran)) if ran.check.verified()) {
                        attempted = again;
                    }
                }
            }
            if matches!(attempted, Ok(Some(_))) {
                run.motion = Some(moving.kind());
            }
            // A run whose window is too short to close a cycle is kept
            // once it has seen every goal safely: a slower kind would see
            // them later, and is no likelier to close a cycle.
            if attempted.is_err() || kept(&attempted).is_some() {
                break;
            }
        }
        if run.failure.is_some() {
            run.timings = timings;
            return run;
        }
        let Ran {
            trajectory,
            check,
            verify_ms,
            ..
        } = match attempted {
            Ok(Some(ran)) => ran,
            Ok(None) => unreachable!("stopping at waypoints always gives a motion"),
            Err(e) => {
                run.failure = Some(SynthFailure::Simulation(e.to_string()));
                run.polyline = Some(polyline);
                run.gain = Some(gain);
                run.timings = timings;
                return run;
            }
        };
        timings.verify_ms = verify_ms;
        timings.simulate_ms = ms(started) - verify_ms;
        run.failure = if !check.passed() {
            Some(match check.violations.first() {
                Some(v) => SynthFailure::Violation {
                    sample: v.sample,
                    what: v.what.clone(),
                },
                None => SynthFailure::FormulaFails,
            })
        } else if check.formula_holds.is_none() {
            Some(SynthFailure::NoCompleteCycle)
        } else if !check.periodic {
            Some(SynthFailure::NotPeriodic)
        } else {
            let missed: Vec<String> = check
                .deadlines
                .iter()
                .filter(|d| !d.holds)
                .map(|d| d.constraint.clone())
                .collect();
            (!missed.is_empty()).then_some(SynthFailure::DeadlinesMissed(missed))
        };
        run.trajectory = Some(trajectory);
        run.check = Some(check);
    }
    run.polyline = Some(polyline);
    run.gain = Some(gain);
    run.timings = timings;
    run
}

/// The highest order whose witness's corridor with every stage kept races
/// the one with stages dropped. Above it the race was never won (orders 4
/// to 12 of scale-order, two runs), and its search held the chain 0.2 to
/// 0.7 s longer; of the 59 realizable instances of orders 2 and 3 in
/// mc-small, dense and scale-order it won seven in both of two runs, every
/// goal seen 4 to 14% sooner.
const KEEPING_RIVAL_MAX_ORDER: usize = 3;

/// The order whose witness's corridor with its corners bridged races the
/// one without. On the 55 fresh order-2 instances of mc-small and dense
/// (`benches/held_out.py`'s, two runs swapped), every goal was seen sooner
/// by a geometric mean of 0.995 (dense 1179 0.84, 1110 0.92); on the 64
/// order-3 ones, 1.002 (two runs each): dense 1135 0.81, but mc-small 1054
/// and 1089 1.06.
const BRIDGING_RIVAL_ORDER: usize = 2;

/// A motion through the corridor raced against the witness's own.
struct Rival {
    /// The alternative lasso it runs, by index; `None` for the witness's.
    lasso: Option<usize>,
    /// Which of its stages are searched.
    dropping: Dropping,
}

/// A motion attempt: the trajectory, its check and the milliseconds the
/// check took; `None` when the kind of motion found none.
type Attempt = Result<Option<Ran>, crate::sim::SimError>;

/// A motion run: simulated, checked, and how long the check took (ms).
struct Ran {
    trajectory: Trajectory,
    check: TrajectoryCheck,
    verify_ms: f64,
    motion: crate::sim::Motion,
}

/// The check of an attempt that is kept: verified, or, in a window too short
/// to close a cycle, safe with every goal seen.
fn kept(attempt: &Attempt) -> Option<&TrajectoryCheck> {
    match attempt {
        Ok(Some(Ran { check, .. })) if check.verified() || check.every_goal_seen_safely() => {
            Some(check)
        }
        _ => None,
    }
}

/// Whether the alternative lasso's attempt `theirs` is run instead of the
/// witness's own `mine`: it is kept, sees every goal before `mine` does (or
/// `mine` is not kept), and keeps the clearance asked for. Without it a
/// witness whose corridor has no room for the clearance falls back to
/// blending, which keeps it, as it did before alternatives.
fn runs_instead(theirs: &Attempt, mine: &Attempt, clearance: f64) -> bool {
    // A kept run has seen every goal (verified, or safe with every goal seen).
    let seen = |attempt| kept(attempt).and_then(|c| c.all_visited_at.first().copied());
    let roomy = kept(theirs).is_some_and(|c| {
        c.clearance
            .is_none_or(|kept| kept >= clearance - CORRIDOR_MARGIN)
    });
    roomy && seen(theirs).is_some_and(|t| seen(mine).is_none_or(|u| t < u))
}

/// The polyline through a plane lasso (see `plan::plane`).
fn plane_plan(
    problem: &Problem,
    lasso: &crate::certificate::PlaneLasso,
) -> Result<crate::plan::Polyline, crate::plan::PlanError> {
    crate::plan::plane::plane_polyline(
        lasso,
        problem.start(),
        &crate::plan::plane::PlaneWorld::of(problem),
        crate::product::reach_task(problem).is_some(),
    )
}

/// Distance a motion through the corridor keeps from the cells' open faces
/// (at most a quarter of a cell's width): far above the solver's tolerance.
pub const CORRIDOR_MARGIN: f64 = 1e-3;

/// Time the corridor search may spend improving a motion it has found: it
/// is spent holding the chain at rest, so beyond this it costs more than
/// it saves. With the structured solver, 0.6 of the budget that suited
/// Clarabel (150 ms and 0.02) holds the chains of orders 2 and 3 in
/// mc-small and dense 0.30 s on average instead of 0.43 s, and they see
/// every goal sooner by a geometric mean of 0.992 (54 runs; ten times the
/// budget shortens their motions by 1.6% and holds them 0.9 s).
pub const CORRIDOR_BUDGET: SearchBudget = SearchBudget {
    floor: std::time::Duration::from_millis(90),
    share: 0.012,
};

/// A search made while the chain runs its motion through the corridor: in
/// each round the motion is kept for `window` more, and the rest is
/// searched again from the state the chain will be in there (see
/// [`continued`]), to end before the chain gets there.
#[derive(Clone, Copy, Debug)]
pub struct MovingSearch {
    /// The time each round keeps of the motion, and has to search.
    pub window: Duration,
    /// How many rounds; none turns the search off.
    pub rounds: usize,
}

/// The search made while the chain moves. On the 120 fresh instances of
/// orders 2 and 3 of mc-small and dense (`benches/held_out.py`, two runs),
/// with the held search's budget halved, first cycles against the held
/// search alone: geometric means 0.971 (order 2) and 0.945 (order 3), holds
/// 0.26 s on average against 0.38 s. Four rounds gained under 1% more
/// (one run: 0.962 against 0.968) and made the 300-trial campaign last 55
/// to 59 s instead of 37 s; rounds of 0.2 s or 1 s gained no more.
pub const MOVING_SEARCH: MovingSearch = MovingSearch {
    window: Duration::from_millis(300),
    rounds: 2,
};

/// The share of a round's window left for its search's last solve, which
/// may end past the deadline.
const MOVING_SEARCH_SLACK: f64 = 0.2;

/// The share of the budget the search made while the chain is held gets
/// when another is made while it moves (orders 2 to 6). With the whole
/// budget, first cycles within 0.6% of those at half (two comparisons over
/// the 120 runs above) for holds 0.13 s longer. Once the structured method
/// and the search ran about twice as fast, half held the chains longer than
/// it gained: over the 208 fresh instances (two runs each), 0.2, 0.3 and
/// 0.5 of it held them 0.09, 0.10 and 0.14 s on average for first cycles of
/// orders 2 and 3 within 0.4% of each other, and 0.125 made them 1 to 2%
/// later.
const HELD_BUDGET_SHARE: f64 = 0.25;

/// How many times the search budget the cycle's own search gets where the
/// first search leaves the late stages their time to spare (see
/// [`periodic_budget`]).
const PERIODIC_BUDGET_FACTOR: f64 = 4.0;

/// The budget of the cycle's own search, from the search budget `budget`
/// of a chain of `order`. A controller makes that search while the chain
/// runs the first pass, which lasts seconds, so it holds nothing. Where the
/// first search leaves the late stages their time to spare (order 3, see
/// [`crate::sim::first_search_leaves_late_spare`]), the cycle's own search
/// may start from longer stages, and gets [`PERIODIC_BUDGET_FACTOR`] times
/// the budget: on the 65 fresh order-3 runs of mc-small and dense, the
/// later cycles came out 4.4% shorter than with the budget alone, and 6.8%
/// where the first search left every run's late stages spare (eight times
/// gained no more).
fn periodic_budget(budget: SearchBudget, order: usize) -> SearchBudget {
    if crate::sim::first_search_leaves_late_spare(order) {
        budget.scaled(PERIODIC_BUDGET_FACTOR)
    } else {
        budget
    }
}

/// The share of the search budget a first-order chain's search gets: its
/// first motion, at full speed along the shortest polyline through the
/// stages, is its best but for rounding, and the hold costs more than the
/// search saves (a twentieth of the budget against a quarter, on the 41
/// first-order runs of mc-small and dense: none faster or slower by more
/// than 3%, geometric mean 0.995).
const FIRST_ORDER_BUDGET_SHARE: f64 = 0.05;

/// The share of the search budget the alternative lasso's search gets: it
/// only has to show when the alternative is much faster, and all of it
/// held the 300-trial campaign 33 s longer.
const ALTERNATIVE_BUDGET_SHARE: f64 = 0.25;

/// Whether crossing cell `b` right after cell `a` reads nothing the formula
/// could tell from staying in `a`: always for reach-or-recur witnesses (their
/// formulas are insensitive to inserted letters), and for the others when
/// the two cells lie in the same formula regions.
fn same_word(problem: &Problem, kind: WitnessKind) -> impl Fn(&Cell, &Cell) -> bool + '_ {
    let atoms = problem.formula.atoms();
    let regions: Vec<&crate::geometry::Shape> = problem
        .regions
        .iter()
        .filter(|g| atoms.contains(&g.name))
        .map(|g| &g.shape)
        .collect();
    move |a: &Cell, b: &Cell| {
        let (ya, yb) = (a.center(), b.center());
        kind == WitnessKind::Visits || regions.iter().all(|s| s.contains(&ya) == s.contains(&yb))
    }
}

/// The free space as boxes for a reach-or-recur witness whose workspace,
/// obstacles and regions are all boxes.
fn free_space(problem: &Problem, kind: WitnessKind) -> Option<FreeSpace> {
    if kind != WitnessKind::Visits {
        return None;
    }
    let boxes = |regions: &[crate::spec::Region]| -> Option<Vec<crate::geometry::BoxRegion>> {
        regions.iter().map(|r| r.shape.as_box().cloned()).collect()
    };
    let atoms = problem.formula.atoms();
    let named: Vec<crate::spec::Region> = problem
        .regions
        .iter()
        .filter(|g| atoms.contains(&g.name))
        .cloned()
        .collect();
    Some(FreeSpace {
        workspace: problem.workspace.as_box()?.clone(),
        obstacles: boxes(&problem.obstacles)?,
        regions: boxes(&named)?,
    })
}

/// Puts `steps` samples at rest at `init`, with input 0, before the trajectory.
fn hold_at_start(trajectory: &mut Trajectory, init: &[f64], steps: usize) {
    if steps == 0 {
        return;
    }
    let d = trajectory.inputs.first().map_or(0, Vec::len);
    let held = std::iter::repeat_n(init.to_vec(), steps);
    trajectory.states.splice(0..0, held);
    let zeros = std::iter::repeat_n(vec![0.0; d], steps);
    trajectory.inputs.splice(0..0, zeros);
    for c in &mut trajectory.cycle_starts {
        *c += steps;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A verified attempt that sees every goal at `seen` s, keeping
    /// `clearance` from the obstacles.
    fn verified(seen: f64, clearance: Option<f64>) -> Attempt {
        let trajectory = Trajectory {
            dt: 0.1,
            states: vec![],
            inputs: vec![],
            cycle_starts: vec![],
        };
        let check = TrajectoryCheck {
            violations: vec![],
            formula_holds: Some(true),
            periodic: true,
            all_visited_at: vec![seen],
            cycle_time: None,
            clearance,
            deadlines: vec![],
            first_visits: vec![],
        };
        Ok(Some(Ran {
            trajectory,
            check,
            verify_ms: 0.0,
            motion: crate::sim::Motion::resting(vec![0.0]),
        }))
    }

    /// The alternative runs when it sees every goal sooner, or when the
    /// witness's own corridor found nothing, but never with less clearance
    /// than was asked for: surveillance-2d with a clearance of 1 has no
    /// corridor run of its own, and its alternative's kept 0.02 to 0.19,
    /// where blending keeps 1.
    #[test]
    fn the_alternative_runs_only_sooner_and_as_clear_as_asked() {
        let runs = |theirs: Attempt, mine: Attempt, asked: f64| runs_instead(&theirs, &mine, asked);
        let clear = Some(0.5);
        assert!(runs(verified(5.0, clear), verified(6.0, clear), 0.0));
        assert!(!runs(verified(6.0, clear), verified(5.0, clear), 0.0));
        assert!(!runs(verified(5.0, clear), verified(5.0, clear), 0.0));
        assert!(runs(verified(5.0, clear), Ok(None), 0.0));
        assert!(!runs(Ok(None), verified(5.0, clear), 0.0));
        assert!(!runs(verified(5.0, Some(0.16)), Ok(None), 1.0));
        assert!(runs(verified(5.0, Some(1.0)), Ok(None), 1.0));
        assert!(runs(verified(5.0, None), verified(6.0, Some(2.0)), 1.0));
    }
}
