//! Closed-loop simulation: the reference of a certified polyline tracked by
//! LQR, stepped by the benchmark's forward Euler or the exact zero-order hold,
//! inputs saturated to U; hands a `Trajectory` to `verify` and `report`.

#![allow(non_snake_case)]

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::control::{discretize, input_bound, Gain, Model, Profile};
mod axis;
mod corridor;

pub use corridor::{
    first_search_leaves_late_spare, search_budget, Dropping, FreeSpace, STRUCTURED_MAX_ORDER,
};

use crate::abstraction::Cell;
use crate::geometry::{BoxRegion, Shape};
use crate::plan::{Polyline, Waypoint};
use corridor::Reshaping;

/// Options for [`simulate`].
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default)]
pub struct SimOptions {
    /// Stepping model.
    pub model: Model,
    /// Complete cycles to run (when `duration` is not given).
    pub cycles: usize,
    /// Simulated seconds to run instead of a number of cycles.
    pub duration: Option<f64>,
    /// Share of the input bound the reference may use (the rest is left to feedback).
    pub input_share: f64,
    /// Bound of a uniform disturbance added to every state entry each step.
    pub disturbance: f64,
    /// Seed of the disturbance.
    pub seed: u64,
}

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions {
            model: Model::Euler,
            cycles: 2,
            duration: None,
            input_share: 0.95,
            disturbance: 0.0,
            seed: 1,
        }
    }
}

/// A simulated run, sampled every `dt` seconds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Trajectory {
    /// Sample period.
    pub dt: f64,
    /// States in the benchmark's layout (`x[i * d + j]`), one per sample.
    pub states: Vec<Vec<f64>>,
    /// Inputs applied from each sample to the next (the last is zero).
    pub inputs: Vec<Vec<f64>>,
    /// Sample index at which each repeated cycle of the motion begins.
    pub cycle_starts: Vec<usize>,
}

impl Trajectory {
    /// Seconds from the first sample to the last.
    pub fn duration(&self) -> f64 {
        self.states.len().saturating_sub(1) as f64 * self.dt
    }
}

/// Most samples one run may hold; memory is checked too, before allocating.
pub const MAX_SAMPLES: usize = 100_000_000;

/// Why a run was not simulated.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SimError {
    /// A size derived from the input is beyond the limits.
    #[error("the run would need {needed} samples ({what}), beyond the limit of {limit} (or the memory budget)")]
    TooManySamples {
        /// What needs them.
        what: &'static str,
        /// How many (saturating).
        needed: f64,
        /// The limit.
        limit: usize,
    },
}

fn too_many(what: &'static str, needed: f64) -> SimError {
    SimError::TooManySamples {
        what,
        needed,
        limit: MAX_SAMPLES,
    }
}

/// Bytes one sample of a chain of dimension d and order r holds.
pub fn sample_bytes(d: usize, order: usize) -> usize {
    (d * order + d) * std::mem::size_of::<f64>() + 2 * std::mem::size_of::<Vec<f64>>()
}

/// The reference for one polyline: per step, the position offset, its
/// derivatives and the feed-forward input, all as d-by-r data.
#[derive(Clone)]
struct Reference {
    /// Per step: reference state in the benchmark layout.
    states: Vec<Vec<f64>>,
    /// Per step: feed-forward input.
    inputs: Vec<Vec<f64>>,
}

/// One straight move from rest to rest: from `from` along the unit vector
/// `e` by `length`, its scalar chain states `s[k]` (k = 0..=T, at rest at both
/// ends) and inputs `v[k]` (k < T), starting at step `start`.
struct Piece {
    from: Vec<f64>,
    to: Vec<f64>,
    e: Vec<f64>,
    length: f64,
    s: Vec<DVector<f64>>,
    v: Vec<f64>,
    start: usize,
    /// The box the waypoint at the piece's end must be passed through, if it is a visit.
    visit_box: Option<BoxRegion>,
}

impl Piece {
    fn steps(&self) -> usize {
        self.v.len()
    }

    fn end(&self) -> usize {
        self.start + self.steps()
    }

    /// The scalar chain state at global step k (0 before, at rest after).
    fn state(&self, k: usize) -> Option<&DVector<f64>> {
        (k >= self.start).then(|| &self.s[(k - self.start).min(self.steps())])
    }

    /// The fraction of the move made by step k, were it started at `start`.
    fn fraction_from(&self, start: usize, k: usize) -> f64 {
        if k < start {
            0.0
        } else {
            self.s[(k - start).min(self.steps())][0] / self.length
        }
    }

    /// The fraction of the move made by step k.
    fn fraction(&self, k: usize) -> f64 {
        self.fraction_from(self.start, k)
    }

    /// The scalar input at step k, were the move started at `start`.
    fn input_from(&self, start: usize, k: usize) -> f64 {
        if k >= start && k - start < self.steps() {
            self.v[k - start]
        } else {
            0.0
        }
    }

    /// The scalar input at global step k.
    fn input(&self, k: usize) -> f64 {
        self.input_from(self.start, k)
    }
}

/// Whether `x` lies in U scaled by `share`.
fn within_share(u: &Shape, x: &[f64], share: f64) -> bool {
    match u {
        Shape::Box(b) => (0..x.len()).all(|j| share * b.lo[j] <= x[j] && x[j] <= share * b.hi[j]),
        Shape::Polytope(p) => {
            p.h.iter()
                .zip(&p.k)
                .all(|(row, k)| row.iter().zip(x).map(|(a, b)| a * b).sum::<f64>() <= share * k)
        }
    }
}

/// How a reference may blend past waypoints: `corner_free(a, b, c)` says
/// whether the triangle of three consecutive waypoints misses every obstacle.
pub struct Blending<'a> {
    /// The triangle test.
    pub corner_free: &'a CornerTest<'a>,
}

/// Whether the triangle of three points misses every obstacle.
pub type CornerTest<'a> = dyn Fn(&[f64], &[f64], &[f64]) -> bool + 'a;

/// The reference through `points`: one rest-to-rest move per segment, each
/// started as early as it safely can. Without blending, a move starts when
/// the one before ends (the chain stops at every waypoint). With blending,
/// move i + 1 may start while move i is under way, when
/// * the triangle of the overlap's first point, the waypoint, and the
///   overlap's last point misses every obstacle,
/// * at most two moves overlap, and they end in the order they began,
/// * at every step of the overlap the later move has done no larger a share
///   of its part of the overlap than the earlier one of its part, so the
///   position is a convex combination of the triangle's corners, and so is
///   every straight segment between consecutive samples,
/// * the summed input stays in U scaled by `share`, and
/// * when the middle waypoint is a visit, some step is inside its visit box.
///
/// The moves superpose exactly: the chain is linear and each move is a
/// trajectory of the stepping model from rest, so the sum is one too.
#[allow(clippy::too_many_arguments)]
fn segments_reference(
    points: &[&Waypoint],
    u: &Shape,
    order: usize,
    dt: f64,
    share: f64,
    model: Model,
    blending: Option<(&Blending, f64)>,
) -> Result<Reference, SimError> {
    let d = points[0].point.len();
    // Each move may use a fraction of the input, so that two at once fit in U.
    let piece_share = share * blending.map_or(1.0, |(_, fraction)| fraction);
    let blending = blending.map(|(b, _)| b);
    let (A, B) = discretize(order, dt, model);
    let mut pieces: Vec<Piece> = Vec::new();
    let mut total = 0usize;
    for pair in points.windows(2) {
        let (a, b) = (&pair[0].point, &pair[1].point);
        let delta: Vec<f64> = a.iter().zip(b).map(|(x, y)| y - x).collect();
        let length = delta.iter().map(|v| v * v).sum::<f64>().sqrt();
        if length == 0.0 {
            continue;
        }
        let e: Vec<f64> = delta.iter().map(|v| v / length).collect();
        let left = MAX_SAMPLES - total;
        let profile = Profile::within(length, input_bound(u, &e, piece_share), order, dt, left)
            .filter(|p| crate::limits::fits(p.steps(), sample_bytes(d, order)))
            .ok_or_else(|| too_many("a segment at this input bound and period", f64::INFINITY))?;
        total += profile.steps();
        let mut s = vec![DVector::<f64>::zeros(order)];
        let v: Vec<f64> = (0..profile.steps()).map(|k| profile.input(k)).collect();
        for &vk in &v {
            let next = &A * s.last().expect("not empty") + &B * vk;
            s.push(next);
        }
        let start = pieces.last().map_or(0, Piece::end);
        pieces.push(Piece {
            from: a.clone(),
            to: b.clone(),
            e,
            length,
            s,
            v,
            start,
            visit_box: pair[1].visit_box.clone(),
        });
    }
    if let Some(blending) = blending {
        for i in 1..pieces.len() {
            pieces[i].start = earliest_start(&pieces, i, u, share, blending);
        }
    }
    let steps = pieces.iter().map(Piece::end).max().unwrap_or(0);
    let mut states = Vec::with_capacity(steps);
    let mut inputs = Vec::with_capacity(steps);
    // Positions are taken from the exact waypoint where the moves under way
    // began, so a run at rest sits exactly on its waypoint (a corner or a
    // face may be a set of measure zero that must be hit).
    let mut first_active = 0;
    for k in 0..steps {
        while first_active < pieces.len() && pieces[first_active].end() <= k {
            first_active += 1;
        }
        let active = pieces[first_active..].iter().take_while(|p| p.start <= k);
        let mut x = vec![0.0; d * order];
        match pieces.get(first_active).filter(|p| p.start <= k) {
            Some(p) => x[..d].copy_from_slice(&p.from),
            None => x[..d].copy_from_slice(
                first_active
                    .checked_sub(1)
                    .map_or(&points[0].point, |i| &pieces[i].to),
            ),
        }
        let mut input = vec![0.0; d];
        for p in active {
            let s = p.state(k).expect("started");
            let v = p.input(k);
            for j in 0..d {
                for i in 0..order {
                    x[i * d + j] += p.e[j] * s[i];
                }
                input[j] += p.e[j] * v;
            }
        }
        states.push(x);
        inputs.push(input);
    }
    Ok(Reference { states, inputs })
}

/// The earliest start of piece i (pieces before it placed) that meets the
/// blending conditions of [`segments_reference`]; the end of piece i - 1 when
/// none does.
fn earliest_start(pieces: &[Piece], i: usize, u: &Shape, share: f64, blending: &Blending) -> usize {
    let (prev, next) = (&pieces[i - 1], &pieces[i]);
    let no_overlap = prev.end();
    let corner = &prev.to;
    // At most two moves at once, started and ended in order.
    let mut lower = (prev.start + 1).max(no_overlap.saturating_sub(next.steps()));
    if i >= 2 {
        lower = lower.max(pieces[i - 2].end());
    }
    if lower >= no_overlap {
        return no_overlap;
    }
    let visit = prev.visit_box.as_ref().map(|b| {
        // Strictly inside by far more than rounding: the run tracks the
        // reference to rounding, and visits count on the closed box.
        let shrink = |v: f64| 1e-9 * (1.0 + v.abs());
        BoxRegion::new(
            b.lo.iter().map(|&v| v + shrink(v)).collect(),
            b.hi.iter().map(|&v| v - shrink(v)).collect(),
        )
    });
    if visit.as_ref().is_some_and(|b| b.is_empty()) {
        return no_overlap;
    }
    let d = corner.len();
    let feasible = |start: usize| {
        let later = |k: usize| next.fraction_from(start, k);
        // Within the overlap, measured from where it begins: the earlier move
        // goes from fraction f0 to 1, the later from 0 to f_end. While the
        // later has made no larger a share of its part than the earlier of
        // its part, the position is a convex combination of the overlap's
        // first point, the corner and its last point.
        let (f0, f_end) = (prev.fraction(start), later(no_overlap));
        if !(f0 < 1.0 && f_end > 0.0) {
            return false;
        }
        for k in start..no_overlap {
            let (f_prev, f_next) = (prev.fraction(k), later(k));
            let (done_prev, done_next) = ((f_prev - f0) / (1.0 - f0), f_next / f_end);
            if !(-1e-12 <= done_next && done_next <= done_prev + 1e-12 && done_prev <= 1.0 + 1e-12)
            {
                return false;
            }
            let (vp, vn) = (prev.input(k), next.input_from(start, k));
            let sum: Vec<f64> = (0..d).map(|j| prev.e[j] * vp + next.e[j] * vn).collect();
            if !within_share(u, &sum, share) {
                return false;
            }
        }
        let first: Vec<f64> = (0..d)
            .map(|j| prev.from[j] + prev.e[j] * prev.length * f0)
            .collect();
        let last: Vec<f64> = (0..d)
            .map(|j| corner[j] + next.e[j] * next.length * f_end)
            .collect();
        if !(blending.corner_free)(&first, corner, &last) {
            return false;
        }
        // The visit: some step from the start of the move into the corner
        // to the end of the overlap passes through the visit box. Steps before move i - 2 ended, or after move i + 1 may start, are
        // left out: the position formula here does not count those moves.
        let visit_from = if i >= 2 {
            prev.start.max(pieces[i - 2].end())
        } else {
            prev.start
        };
        visit.as_ref().is_none_or(|b| {
            (visit_from..=no_overlap).any(|k| {
                let y: Vec<f64> = (0..d)
                    .map(|j| {
                        prev.from[j]
                            + prev.e[j] * prev.length * prev.fraction(k)
                            + next.e[j] * next.length * later(k)
                    })
                    .collect();
                b.contains(&y)
            })
        })
    };
    // Candidate starts from the earliest, in at most 64 strides.
    let stride = ((no_overlap - lower) / 64).max(1);
    (lower..no_overlap)
        .step_by(stride)
        .find(|&start| feasible(start))
        .unwrap_or(no_overlap)
}

/// One period of every axis of the chain: `x+ = A x + B u` per axis, on a
/// state in the benchmark layout (`x[i * d + j]`).
fn step(x: &[f64], u: &[f64], A: &DMatrix<f64>, B: &DVector<f64>) -> Vec<f64> {
    let (d, r) = (u.len(), B.len());
    let mut next = vec![0.0; d * r];
    for j in 0..d {
        let axis = DVector::from_iterator(r, (0..r).map(|i| x[i * d + j]));
        let stepped = A * axis + B * u[j];
        for i in 0..r {
            next[i * d + j] = stepped[i];
        }
    }
    next
}

/// Saturates an input to U (exactly, for a box).
fn saturate(u: &mut [f64], set: &Shape) {
    match set {
        Shape::Box(b) => {
            for (j, v) in u.iter_mut().enumerate() {
                *v = v.clamp(b.lo[j], b.hi[j]);
            }
        }
        Shape::Polytope(p) => {
            // Scale towards 0 (inside U) until every row holds.
            let worst =
                p.h.iter()
                    .zip(&p.k)
                    .map(|(row, k)| row.iter().zip(u.iter()).map(|(a, b)| a * b).sum::<f64>() / k)
                    .fold(0.0, f64::max);
            if worst > 1.0 {
                let scale = (1.0 / worst) * (1.0 - 1e-12);
                for v in u.iter_mut() {
                    *v *= scale;
                }
            }
        }
    }
}

/// How a run moves between its waypoints.
pub enum Moving<'a> {
    /// Rest to rest along each segment of the polyline.
    Stop,
    /// Rest-to-rest moves overlapping past waypoints where certified.
    Blend(&'a Blending<'a>),
    /// Through the corridor of cells without stopping (see [`corridor`]).
    Corridor(&'a CorridorMoving<'a>),
}

impl Moving<'_> {
    /// What kind of motion this asks for.
    pub fn kind(&self) -> MotionKind {
        match self {
            Moving::Stop => MotionKind::Stop,
            Moving::Blend(_) => MotionKind::Blend,
            Moving::Corridor(_) => MotionKind::Corridor,
        }
    }
}

/// How a run moved, as reported.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MotionKind {
    /// Rest to rest at every waypoint.
    Stop,
    /// Rest-to-rest moves overlapping past waypoints.
    Blend,
    /// Through the corridor without stopping.
    Corridor,
}

impl MotionKind {
    /// A phrase for the summary.
    pub fn describe(self) -> &'static str {
        match self {
            MotionKind::Stop => "at rest at every waypoint",
            MotionKind::Blend => "blending past waypoints where certified",
            MotionKind::Corridor => "through the corridor of free boxes without stopping",
        }
    }
}

/// What a motion through the corridor needs.
pub struct CorridorMoving<'a> {
    /// Distance kept from the cells' open faces.
    pub margin: f64,
    /// Distance kept from obstacles where the corridor allows.
    pub clearance: f64,
    /// Time the search may take to improve a motion it has found (the chain
    /// is held at rest meanwhile).
    pub budget: SearchBudget,
    /// Whether crossing the second cell right after the first reads nothing
    /// the formula could tell from staying in the first.
    pub same_word: &'a dyn Fn(&Cell, &Cell) -> bool,
    /// The free space as boxes, for reach-or-recur witnesses: their runs may
    /// leave the witness's cells between visits.
    pub free: Option<&'a FreeSpace>,
    /// Whether free stages whose neighbours meet are dropped.
    pub dropping: Dropping,
}

/// Time a corridor search may spend improving a motion it has found: the
/// larger of `floor` and `share` of the motion's own time (at its first
/// feasible scale, over the stages the search shortens), at most a second.
#[derive(Clone, Copy, Debug)]
pub struct SearchBudget {
    /// The least time, whatever the motion.
    pub floor: std::time::Duration,
    /// The share of the motion's own time (over the stages it shortens).
    pub share: f64,
}

impl SearchBudget {
    /// This budget times `factor`.
    pub fn scaled(self, factor: f64) -> SearchBudget {
        SearchBudget {
            floor: self.floor.mul_f64(factor),
            share: self.share * factor,
        }
    }
}

/// The reference a run tracks: the prefix once, then the cycle forever.
pub struct Motion {
    prefix: Reference,
    cycle: Reference,
    /// Where the run rests when the cycle is empty.
    rest: Vec<f64>,
    /// The corridor a motion was found through, with its cycle as found
    /// (else `None`).
    searched: Option<Searched>,
}

/// The stages a motion was found through and its steps per stage after the
/// start's: where the searches made while the chain runs it start from.
struct Searched {
    stages: corridor::Stages,
    steps: Vec<usize>,
    /// Samples after the first kept in the start's stage.
    held: usize,
    /// The motion's sample the search started from (the start's stage).
    first: usize,
}

impl Motion {
    /// A motion that rests at `point` (for tests of its callers).
    #[cfg(test)]
    pub(crate) fn resting(point: Vec<f64>) -> Motion {
        let empty = || Reference {
            states: vec![],
            inputs: vec![],
        };
        Motion {
            prefix: empty(),
            cycle: empty(),
            rest: point,
            searched: None,
        }
    }
}

/// The input a motion through the corridor may use. Without disturbances
/// the tracking error stays at rounding, so the program may use all of U;
/// with them, the share leaves feedback room.
fn corridor_input(input: &BoxRegion, options: &SimOptions) -> BoxRegion {
    let share = if options.disturbance == 0.0 {
        // A hair inside U: closing the cycle exactly moves inputs by the
        // program's tolerance.
        1.0 - 1e-6
    } else {
        options.input_share
    };
    BoxRegion::new(
        input.lo.iter().map(|v| v * share).collect(),
        input.hi.iter().map(|v| v * share).collect(),
    )
}

/// A chain from `init` for a search through the corridor as `how` asks,
/// its budget starting now.
fn corridor_chain<'a>(
    init: &'a [f64],
    input: &'a BoxRegion,
    order: usize,
    dt: f64,
    options: &SimOptions,
    budget: SearchBudget,
) -> corridor::Chain<'a> {
    corridor::Chain {
        init,
        input,
        order,
        dt,
        model: options.model,
        deadline: std::time::Instant::now() + budget.floor,
        budget_share: budget.share,
    }
}

/// `motion` (found through the corridor) with its cycle searched again on
/// its own, from the state where its first pass began (see
/// [`corridor::periodic_cycle`]): the first pass is kept, so the first
/// cycle is the same, and every later pass runs the new cycle. `None` when
/// the motion was not found through the corridor or no shorter cycle is.
///
/// A controller makes the search while the chain runs the first pass, so
/// it may take the first search's `budget` (the pass lasts longer).
pub fn with_periodic_cycle(
    motion: &Motion,
    u: &Shape,
    order: usize,
    dt: f64,
    options: &SimOptions,
    budget: SearchBudget,
) -> Option<Motion> {
    let (Shape::Box(input), Some(first_state), Some(searched)) =
        (u, motion.cycle.states.first(), &motion.searched)
    else {
        return None;
    };
    let scaled = corridor_input(input, options);
    let chain = corridor_chain(first_state, &scaled, order, dt, options, budget);
    let cycle = corridor::periodic_cycle(&searched.stages, &chain, &searched.steps)?;
    if cycle.states.len() >= motion.cycle.states.len() {
        return None;
    }
    let mut prefix = motion.prefix.clone();
    prefix.states.extend_from_slice(&motion.cycle.states);
    prefix.inputs.extend_from_slice(&motion.cycle.inputs);
    Some(Motion {
        prefix,
        cycle,
        rest: motion.rest.clone(),
        searched: None,
    })
}

/// `motion` (found through the corridor) continued from its sample `at`:
/// the samples before it are kept, and the rest is searched again from
/// the state there until `deadline` (see
/// [`corridor::continuation`]). `None` when the motion was not found
/// through the corridor, `at` lies past its first cycle, or nothing is
/// found.
///
/// A controller makes this search while the chain runs the samples kept,
/// so it holds the chain for nothing as long as it ends before they do.
pub fn continued(
    motion: &Motion,
    at: usize,
    u: &Shape,
    order: usize,
    dt: f64,
    options: &SimOptions,
    deadline: std::time::Instant,
) -> Option<Motion> {
    let (Shape::Box(input), Some(searched)) = (u, &motion.searched) else {
        return None;
    };
    let (prefix, cycle) = (&motion.prefix, &motion.cycle);
    let states: Vec<&Vec<f64>> = prefix.states.iter().chain(&cycle.states).collect();
    let inputs: Vec<&Vec<f64>> = prefix.inputs.iter().chain(&cycle.inputs).collect();
    let state = states.get(at)?;
    let scaled = corridor_input(input, options);
    let budget = SearchBudget {
        floor: std::time::Duration::ZERO,
        share: 0.0,
    };
    let chain = corridor::Chain {
        deadline,
        ..corridor_chain(state, &scaled, order, dt, options, budget)
    };
    // The stages and steps count from the sample the search started from.
    let (stages, found) = corridor::continuation(
        &searched.stages,
        &searched.steps,
        searched.held,
        at.checked_sub(searched.first)?,
        &chain,
    )?;
    let mut prefix = Reference {
        states: states[..at].iter().map(|&x| x.clone()).collect(),
        inputs: inputs[..at].iter().map(|&u| u.clone()).collect(),
    };
    prefix.states.extend(found.prefix.states);
    prefix.inputs.extend(found.prefix.inputs);
    Some(Motion {
        prefix,
        cycle: found.cycle,
        rest: motion.rest.clone(),
        searched: Some(Searched {
            stages,
            steps: found.steps,
            held: found.held,
            first: at,
        }),
    })
}

/// The stages `how` searches a motion through `polyline`'s corridor in.
fn corridor_stages(polyline: &Polyline, how: &CorridorMoving) -> corridor::Stages {
    corridor::stages(
        &polyline.corridor,
        how.margin,
        how.clearance,
        how.same_word,
        how.free,
        how.dropping,
        Reshaping::AlongCorners,
    )
}

/// Whether searches as `a` and `b` ask meet different stages of
/// `polyline`'s corridor.
pub fn stages_differ(polyline: &Polyline, a: &CorridorMoving, b: &CorridorMoving) -> bool {
    polyline.corridor.cells.len() >= 2
        && corridor_stages(polyline, a) != corridor_stages(polyline, b)
}

/// The reference of a polyline, moving as asked.
///
/// # Returns
/// `Ok(None)` when a motion through the corridor was asked for and none was
/// found (the caller then stops at waypoints).
///
/// # Errors
/// [`SimError::TooManySamples`] when a rest-to-rest move would need more
/// samples than the limits allow.
pub fn motion(
    polyline: &Polyline,
    init: &[f64],
    u: &Shape,
    order: usize,
    dt: f64,
    options: &SimOptions,
    moving: &Moving,
) -> Result<Option<Motion>, SimError> {
    let prefix_points: Vec<&Waypoint> = polyline.prefix.iter().collect();
    let rest = prefix_points
        .last()
        .expect("the prefix holds the start")
        .point
        .clone();
    if let Moving::Corridor(how) = moving {
        let (Shape::Box(input), true) = (u, polyline.corridor.cells.len() >= 2) else {
            return Ok(None);
        };
        let scaled = corridor_input(input, options);
        let stages = corridor_stages(polyline, how);
        let chain = corridor_chain(init, &scaled, order, dt, options, how.budget);
        return Ok(
            corridor::corridor_reference(&stages, &chain).map(|found| Motion {
                prefix: found.prefix,
                cycle: found.cycle,
                rest,
                searched: Some(Searched {
                    stages,
                    steps: found.steps,
                    held: found.held,
                    first: 0,
                }),
            }),
        );
    }
    let mut cycle_points: Vec<&Waypoint> = vec![prefix_points.last().expect("not empty")];
    cycle_points.extend(polyline.cycle.iter());
    let blending = match moving {
        Moving::Blend(b) if polyline.blend => Some(*b),
        _ => None,
    };
    let references =
        |blending: Option<(&Blending, f64)>| -> Result<(Reference, Reference), SimError> {
            let reference = |points: &[&Waypoint]| {
                segments_reference(
                    points,
                    u,
                    order,
                    dt,
                    options.input_share,
                    options.model,
                    blending,
                )
            };
            Ok((reference(&prefix_points)?, reference(&cycle_points)?))
        };
    // Moves at the full input overlap only where their inputs do not add
    // up; at half the input each they may overlap anywhere, but each is
    // slower. The fastest of stopping and the two blends is taken.
    let mut best = references(None)?;
    if let Some(b) = blending {
        for fraction in [1.0, 0.5] {
            let blended = references(Some((b, fraction)))?;
            let steps = |r: &(Reference, Reference)| r.0.states.len() + r.1.states.len();
            if steps(&blended) < steps(&best) {
                best = blended;
            }
        }
    }
    let (prefix, cycle) = best;
    Ok(Some(Motion {
        prefix,
        cycle,
        rest,
        searched: None,
    }))
}

/// Simulates a motion under LQR feedback from `init`.
///
/// # Arguments
/// * `motion`: the reference, from [`motion`].
/// * `init`: the initial state (benchmark layout).
/// * `u`: the input set; inputs are saturated to it.
/// * `order`, `dt`: the chain and the sample period.
/// * `gain`: the LQR gain of one axis (for the same model and period).
///
/// # Returns
/// The sampled trajectory: the prefix once, then cycles until `cycles`
/// complete or `duration` seconds have passed.
///
/// # Errors
/// [`SimError::TooManySamples`] when the duration or cycles asked for need
/// more samples than the limits allow.
pub fn simulate(
    motion: &Motion,
    init: &[f64],
    u: &Shape,
    order: usize,
    dt: f64,
    gain: &Gain,
    options: &SimOptions,
) -> Result<Trajectory, SimError> {
    let d = u.dims();
    let Motion {
        prefix,
        cycle,
        rest: rest_point,
        ..
    } = motion;
    let total_steps = match options.duration {
        Some(seconds) => (seconds / dt).round(),
        None => {
            prefix.states.len() as f64
                + options.cycles as f64 * cycle.states.len().max(1) as f64
                + 1.0
        }
    };
    let fits = total_steps.is_finite()
        && total_steps < MAX_SAMPLES as f64
        && crate::limits::fits(total_steps as usize + 1, sample_bytes(d, order));
    if !fits {
        return Err(too_many("the requested duration or cycles", total_steps));
    }
    let total_steps = total_steps as usize;
    let (A, B) = discretize(order, dt, options.model);
    let K = DMatrix::from_row_slice(1, order, &gain.k);
    let rest: Vec<f64> = {
        let mut x = vec![0.0; d * order];
        x[..d].copy_from_slice(rest_point);
        x
    };
    let reference = |k: usize| -> (&[f64], Vec<f64>) {
        if k < prefix.states.len() {
            (&prefix.states[k], prefix.inputs[k].clone())
        } else if cycle.states.is_empty() {
            (&rest, vec![0.0; d])
        } else {
            let c = (k - prefix.states.len()) % cycle.states.len();
            (&cycle.states[c], cycle.inputs[c].clone())
        }
    };
    let mut rng = options.seed.max(1);
    let mut noise = move || {
        // xorshift64*: deterministic, dependency-free disturbance.
        rng ^= rng >> 12;
        rng ^= rng << 25;
        rng ^= rng >> 27;
        (rng.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let mut x = init.to_vec();
    let mut states = Vec::with_capacity(total_steps + 1);
    let mut inputs = Vec::with_capacity(total_steps + 1);
    for k in 0..total_steps {
        let (x_ref, mut input) = reference(k);
        // Where the reference is at rest on an axis (at a waypoint, or held
        // still), a state within rounding of it is put exactly on it: a run
        // that must reach a corner or stay on a face then does so exactly. The
        // change is below 1e-12 relative, far inside the stepping tolerance
        // that `verify` allows.
        for j in 0..d {
            let at_rest = (1..order).all(|i| x_ref[i * d + j] == 0.0);
            let close = (0..order).all(|i| {
                (x[i * d + j] - x_ref[i * d + j]).abs() <= 1e-12 * (1.0 + x_ref[i * d + j].abs())
            });
            if at_rest && close {
                for i in 0..order {
                    x[i * d + j] = x_ref[i * d + j];
                }
            }
        }
        for j in 0..d {
            let error: Vec<f64> = (0..order)
                .map(|i| x[i * d + j] - x_ref[i * d + j])
                .collect();
            let feedback: f64 = (0..order).map(|i| K[(0, i)] * error[i]).sum();
            input[j] -= feedback;
        }
        saturate(&mut input, u);
        states.push(x.clone());
        let mut next = step(&x, &input, &A, &B);
        if options.disturbance > 0.0 {
            for v in next.iter_mut() {
                *v += options.disturbance * noise();
            }
        }
        inputs.push(input);
        x = next;
    }
    states.push(x);
    inputs.push(vec![0.0; d]);
    let cycle_starts = if cycle.states.is_empty() {
        // The cycle is to stay at rest where the prefix ends.
        vec![
            prefix.states.len(),
            total_steps.max(prefix.states.len() + 1),
        ]
    } else {
        (prefix.states.len()..=total_steps)
            .step_by(cycle.states.len())
            .collect()
    };
    Ok(Trajectory {
        dt,
        states,
        inputs,
        cycle_starts,
    })
}
