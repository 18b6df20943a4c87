//! Motions that keep moving through the corridor of certified cells: a
//! convex program (Clarabel) over the discrete input sequence.
//!
//! Every sample is assigned to a stage, a closed box inside one free convex
//! cell of the corridor, in the corridor's order. Consecutive samples of one
//! stage span a segment inside its cell (the cell is convex); consecutive
//! samples of consecutive stages span a segment inside the union of the two
//! cells, because one cell lies in the closure of the other. A face between
//! two cells on opposite sides of it may be crossed without a sample on it:
//! the samples before and after are kept within the face's extent on its
//! open axes, so the crossing point lies in the face.
//!
//! With the assignment fixed, the chain is linear, cells are boxes and U is
//! a box, so each axis is a separate linear program: inputs in U, states by
//! the stepping model from Xinit, positions in their stage's bounds, and the
//! cycle closed by equality of the states at its two ends. The time given to
//! each stage starts from the rest-to-rest motion and is shrunk by bisection;
//! whatever comes out is checked by `verify` like every run, and the caller
//! falls back to stopping at waypoints when it does not pass.

#![allow(non_snake_case)]

use super::axis::{AxisProgram, AxisSolver};
use nalgebra::{DMatrix, DVector};
use std::sync::atomic::{AtomicBool, Ordering};

use super::{Reference, SearchBudget};
use crate::abstraction::Cell;
use crate::control::{discretize, Model, Profile};
use crate::geometry::{max_axis_distance, BoxRegion};
use crate::plan::Corridor;

/// Where the samples of one stage lie.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Stage {
    /// Every sample of the stage.
    inner: BoxRegion,
    /// Its first sample (inside `inner`).
    entry: BoxRegion,
    /// Its last sample (inside `inner`).
    exit: BoxRegion,
}

/// The stages of a corridor, in order.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Stages {
    /// The stages, the start's first.
    pub list: Vec<Stage>,
    /// The cycle's first stage.
    pub cycle_start: usize,
    /// The stage whose arrival completes the first visit of every region of
    /// the formula: the stages from it on do not delay the first cycle.
    /// `list.len()` when that is not known.
    pub all_visited: usize,
}

/// The largest share of an open axis's width kept free on each side.
const MAX_MARGIN_SHARE: f64 = 0.25;

/// The cell's closure with open axes shrunk by `margin` (at most a quarter
/// of their width): strictly inside the cell by far more than the solver's
/// tolerance, point axes exact.
fn shrunk(cell: &Cell, margin: f64) -> BoxRegion {
    let mut lo = cell.lo.clone();
    let mut hi = cell.hi.clone();
    for j in 0..cell.dims() {
        if cell.is_open(j) {
            let m = margin.min(MAX_MARGIN_SHARE * (cell.hi[j] - cell.lo[j]));
            lo[j] += m;
            hi[j] -= m;
        }
    }
    BoxRegion::new(lo, hi)
}

/// The one axis on which `face` is a point between `a` and `c`, open in
/// both, with `a` and `c` on opposite sides; `None` otherwise.
fn crossing_axis(a: &Cell, face: &Cell, c: &Cell) -> Option<usize> {
    let d = face.dims();
    let points: Vec<usize> = (0..d).filter(|&j| !face.is_open(j)).collect();
    let [j] = points[..] else {
        return None;
    };
    if !(a.is_open(j) && c.is_open(j) && face.lies_in_closure_of(a) && face.lies_in_closure_of(c)) {
        return None;
    }
    let v = face.lo[j];
    let opposite = (a.hi[j] == v && c.lo[j] == v) || (a.lo[j] == v && c.hi[j] == v);
    opposite.then_some(j)
}

/// The stages of a corridor and the index of the cycle's first stage.
///
/// `same_word(a, b)` says whether crossing cell `b` right after cell `a`
/// reads nothing the formula could tell from staying in `a`: then a face
/// `b` may be crossed without a sample on it.
pub(super) fn stages(
    corridor: &Corridor,
    margin: f64,
    clearance: f64,
    same_word: &dyn Fn(&Cell, &Cell) -> bool,
    free: Option<&FreeSpace>,
    dropping: Dropping,
    reshaping: Reshaping,
) -> Stages {
    let cells = &corridor.cells;
    let last = cells.len() - 1;
    // The clearance asked for, else what the margin keeps.
    if let Some(free) = free {
        let grown = [clearance, margin / 2.0]
            .into_iter()
            .filter(|&keep| keep >= margin / 2.0)
            .find_map(|keep| grown_stages(corridor, margin, keep, free, dropping, reshaping));
        if let Some(grown) = grown {
            return grown;
        }
    }
    // Cells know no obstacles: the clearance is kept from every open face.
    let margin = margin.max(clearance);
    let mut out: Vec<Stage> = Vec::with_capacity(cells.len());
    let mut cycle_start = corridor.cycle_start;
    let mut skipped = 0;
    let mut b = 0;
    while b <= last {
        let here = &cells[b];
        let box_of = |cell: &Cell| shrunk(cell, margin);
        // The start's point stage, the cycle's ends and visits keep their samples.
        let skippable = b >= 2
            && b < last
            && b != corridor.cycle_start
            && b + 1 != corridor.cycle_start
            && b - 1 != corridor.cycle_start
            && !here.visit;
        let crossing = skippable
            .then(|| crossing_axis(&cells[b - 1].cell, &here.cell, &cells[b + 1].cell))
            .flatten()
            .filter(|_| {
                same_word(&cells[b - 1].cell, &here.cell)
                    || same_word(&cells[b + 1].cell, &here.cell)
            });
        if let Some(axis) = crossing {
            // Keep the samples on each side within the face's open extents.
            let face = box_of(&here.cell);
            let restrict = |bx: &mut BoxRegion| {
                for j in (0..face.dims()).filter(|&j| j != axis) {
                    bx.lo[j] = bx.lo[j].max(face.lo[j]);
                    bx.hi[j] = bx.hi[j].min(face.hi[j]);
                }
            };
            let before = out.last_mut().expect("b >= 2");
            restrict(&mut before.exit);
            let next = &cells[b + 1];
            let inner = box_of(&next.cell);
            let mut entry = inner.clone();
            restrict(&mut entry);
            out.push(Stage {
                exit: inner.clone(),
                inner,
                entry,
            });
            skipped += 1;
            b += 2;
            continue;
        }
        if b == corridor.cycle_start {
            cycle_start = b - skipped;
        }
        let inner = box_of(&here.cell);
        out.push(Stage {
            entry: inner.clone(),
            exit: inner.clone(),
            inner,
        });
        b += 1;
    }
    Stages {
        all_visited: out.len(),
        list: out,
        cycle_start,
    }
}

/// Whether a grown stage whose neighbours' boxes meet is dropped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dropping {
    /// Dropped: fewer stages let a chain of order two or more swing through
    /// at speed, and keep its programs small.
    WhereNeighboursMeet,
    /// Kept: a first-order chain's time is its path's length, and the
    /// meeting of the neighbours can lie off the way (mc-small 072: 27.3 s
    /// with stages dropped, 22.5 s with every one kept).
    KeepEvery,
    /// Dropped where their neighbours meet, and the corners left between
    /// stages bridged by free boxes (see [`bridges`]): a chain may cut a
    /// corner that a thin stage would make it turn square (dense 1179,
    /// order 2: down a wall's gap after a strip along the top, 11.4 s
    /// against 9.6 s bridged).
    BridgingCorners,
}

impl Dropping {
    /// The stages a chain of `order` is searched through first.
    pub fn for_order(order: usize) -> Dropping {
        match order {
            1 => Dropping::KeepEvery,
            _ => Dropping::WhereNeighboursMeet,
        }
    }
}

/// Whether grown stages keep the shapes they grew to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Reshaping {
    /// As grown from the cells: what the tests measure reshaping against
    /// (runs always reshape).
    #[cfg_attr(not(test), allow(dead_code))]
    AsGrown,
    /// Regrown around the corners' polyline where that shortens it (see
    /// [`reshape_along_corners`]).
    AlongCorners,
}

/// Free space made of boxes, for growing stages of reach-or-recur witnesses
/// (whose formulas see only the visits, so a run may leave the witness's
/// cells anywhere else).
pub struct FreeSpace {
    /// The workspace.
    pub workspace: BoxRegion,
    /// The closed obstacles.
    pub obstacles: Vec<BoxRegion>,
    /// The formula's regions: a grown visit stays inside every one that held it.
    pub regions: Vec<BoxRegion>,
}

impl FreeSpace {
    /// Whether the closed box keeps `margin` from every obstacle and lies in `limit`.
    fn admits(&self, b: &BoxRegion, limit: &BoxRegion, margin: f64) -> bool {
        let grown = |o: &BoxRegion| {
            BoxRegion::new(
                o.lo.iter().map(|v| v - margin).collect(),
                o.hi.iter().map(|v| v + margin).collect(),
            )
        };
        limit.holds(b)
            && self
                .obstacles
                .iter()
                .all(|o| b.intersection(&grown(o)).is_none())
    }

    /// The largest part of `b` found by cutting away, obstacle by obstacle,
    /// the side of each obstacle grown by `keep` that leaves the most.
    fn carve(&self, mut b: BoxRegion, keep: f64) -> Option<BoxRegion> {
        let d = b.dims();
        for o in &self.obstacles {
            let (lo, hi): (Vec<f64>, Vec<f64>) = (
                o.lo.iter().map(|v| v - keep).collect(),
                o.hi.iter().map(|v| v + keep).collect(),
            );
            if !(0..d).all(|i| b.lo[i] <= hi[i] && lo[i] <= b.hi[i]) {
                continue;
            }
            let size = |c: &BoxRegion| {
                (0..d)
                    .map(|i| (c.hi[i] - c.lo[i]).max(f64::MIN_POSITIVE))
                    .product::<f64>()
            };
            let mut best: Option<BoxRegion> = None;
            for j in 0..d {
                let mut below = b.clone();
                below.hi[j] = shy(lo[j]);
                let mut above = b.clone();
                above.lo[j] = -shy(-hi[j]);
                for part in [below, above] {
                    let fits = part.lo[j] <= part.hi[j];
                    if fits && best.as_ref().is_none_or(|c| size(&part) > size(c)) {
                        best = Some(part);
                    }
                }
            }
            b = best?;
        }
        Some(b)
    }

    /// The box `seed` grown face by face as far as it stays within `limit`
    /// and `margin` away from every obstacle (the seed must be so already).
    fn grow(&self, seed: BoxRegion, limit: &BoxRegion, margin: f64) -> BoxRegion {
        let axes: Vec<usize> = (0..seed.dims()).collect();
        self.grow_along(seed, limit, margin, &axes)
    }

    /// [`FreeSpace::grow`], the axes grown in the order `axes`.
    fn grow_along(
        &self,
        seed: BoxRegion,
        limit: &BoxRegion,
        margin: f64,
        axes: &[usize],
    ) -> BoxRegion {
        let mut b = seed;
        let d = b.dims();
        for &j in axes {
            // Obstacles that the box would meet if grown along axis j alone.
            let across: Vec<&BoxRegion> = self
                .obstacles
                .iter()
                .filter(|o| {
                    (0..d).all(|i| {
                        i == j || (o.lo[i] - margin <= b.hi[i] && b.lo[i] <= o.hi[i] + margin)
                    })
                })
                .collect();
            let up = across
                .iter()
                .filter(|o| o.lo[j] - margin >= b.hi[j])
                .map(|o| o.lo[j] - margin)
                .fold(limit.hi[j], f64::min);
            let down = across
                .iter()
                .filter(|o| o.hi[j] + margin <= b.lo[j])
                .map(|o| o.hi[j] + margin)
                .fold(limit.lo[j], f64::max);
            // Strictly short of the obstacle's grown face: it is closed.
            b.hi[j] = b.hi[j].max(shy(up));
            b.lo[j] = b.lo[j].min(-shy(-down));
        }
        b
    }
}

/// `x` moved down by a rounding step: strictly short of a closed set's face.
fn shy(x: f64) -> f64 {
    x - 1e-12 * (1.0 + x.abs())
}

/// Stages of a reach-or-recur witness grown into free boxes: each cell's
/// box grown as far as the free space allows (a visit within the regions
/// that held it), repeated boxes merged, and a stage dropped where its
/// neighbours' boxes meet (as `dropping` says). A sample in the meeting of
/// two consecutive boxes and the next in the second span a segment inside
/// the second. `None` when some consecutive boxes do not meet, or the start
/// is not in the first.
fn grown_stages(
    corridor: &Corridor,
    margin: f64,
    keep: f64,
    free: &FreeSpace,
    dropping: Dropping,
    reshaping: Reshaping,
) -> Option<Stages> {
    let cells = &corridor.cells;
    let start = &cells[0].point;
    let mut boxes: Vec<GrownBox> = Vec::new();
    let mut cycle_start = 0;
    for (i, c) in cells.iter().enumerate() {
        let mut limit = free.workspace.clone();
        let centre = c.cell.center();
        // The regions a visit arrives in, each kept `margin` inside where it
        // is wide enough, so that tracking and the cycle's closure do not
        // leave it.
        let mut regions: Vec<usize> = (0..free.regions.len())
            .filter(|&r| c.visit && free.regions[r].contains(&centre))
            .collect();
        for r in regions.iter().map(|&r| &free.regions[r]) {
            let mut inside = r.clone();
            for j in 0..r.dims() {
                if r.hi[j] - r.lo[j] > 4.0 * margin {
                    inside.lo[j] += margin;
                    inside.hi[j] -= margin;
                }
            }
            limit = limit.intersection(&inside)?;
        }
        let seed = shrunk(&c.cell, margin);
        let (b, kept_off) = if i == 0 {
            (seed, margin / 2.0)
        } else {
            // The clearance where the cell leaves room for it and the box
            // still meets the one before, else less. Until a box after the
            // start's holds the start, boxes must (the start's own cell may
            // come after a cell whose closure only touches it).
            let start_held = boxes.get(1).is_some_and(|b| b.inner.contains(start));
            let joins = |b: &BoxRegion| {
                (start_held || b.contains(start))
                    && boxes
                        .last()
                        .is_none_or(|p| p.inner.intersection(b).is_some())
            };
            let candidates: Vec<(BoxRegion, f64)> = distances_kept(keep, margin)
                .filter_map(|k| {
                    let carved = free.carve(seed.clone(), k)?;
                    free.admits(&carved, &limit, k)
                        .then(|| (free.grow(carved, &limit, k), k))
                })
                .collect();
            candidates
                .iter()
                .find(|(b, _)| joins(b))
                .or(candidates.last())
                .cloned()
                .unwrap_or((seed, margin / 2.0))
        };
        // Where no box could be kept inside them, the cell is arrived in
        // only the regions that hold it: counting the others ended the
        // first cycle early (fresh mc-small 1007 saw its last goal 2.5 s
        // late).
        regions.retain(|&r| free.regions[r].holds(&b));
        // A visit needs only the sample that arrives in its regions: the
        // rest of the stage may run on through free space (to brake or turn
        // at speed). A face to visit keeps its stage on the face.
        let open = (0..b.dims()).all(|j| b.lo[j] < b.hi[j]);
        let inner = if c.visit && open && i > 0 {
            free.grow(b.clone(), &free.workspace, kept_off)
        } else {
            b.clone()
        };
        let grown = GrownBox {
            inner,
            arrival: b,
            pinned: i == 0 || c.visit || i == corridor.cycle_start || i + 1 == cells.len(),
            regions,
        };
        if i == corridor.cycle_start {
            cycle_start = boxes.len();
        }
        if grown.pinned
            || boxes
                .last()
                .is_none_or(|last| last.pinned || last.inner != grown.inner)
        {
            boxes.push(grown);
        }
    }
    // Drop a free stage whose neighbours meet.
    let mut kept: Vec<GrownBox> = Vec::with_capacity(boxes.len());
    let mut kept_cycle_start = 0;
    for (i, stage) in boxes.into_iter().enumerate() {
        while kept.len() >= 2 {
            let (last, before) = (&kept[kept.len() - 1], &kept[kept.len() - 2]);
            if last.pinned
                || matches!(dropping, Dropping::KeepEvery)
                || before.inner.intersection(&stage.arrival).is_none()
            {
                break;
            }
            kept.pop();
        }
        if i == cycle_start {
            kept_cycle_start = kept.len();
        }
        kept.push(stage);
    }
    if !kept[1].inner.contains(start) {
        return None;
    }
    if dropping == Dropping::BridgingCorners {
        let mut bridged: Vec<GrownBox> = Vec::with_capacity(kept.len());
        let mut bridged_cycle_start = 0;
        for (i, stage) in kept.into_iter().enumerate() {
            // The start's stage is its point, and the next holds it.
            if i >= 2 {
                let before = bridged.last().expect("i >= 2");
                let bridging = bridges(
                    &before.inner,
                    &stage.inner,
                    &stage.arrival,
                    free,
                    keep,
                    margin,
                );
                for inner in bridging {
                    bridged.push(GrownBox {
                        arrival: inner.clone(),
                        inner,
                        pinned: false,
                        regions: vec![],
                    });
                }
            }
            if i == kept_cycle_start {
                bridged_cycle_start = bridged.len();
            }
            bridged.push(stage);
        }
        kept = bridged;
        kept_cycle_start = bridged_cycle_start;
    }
    let mut seen = vec![false; free.regions.len()];
    let all_visited = kept
        .iter()
        .position(|b| {
            b.regions.iter().for_each(|&r| seen[r] = true);
            !seen.is_empty() && seen.iter().all(|&s| s)
        })
        .unwrap_or(kept.len());
    if reshaping == Reshaping::AlongCorners {
        reshape_along_corners(
            &mut kept,
            kept_cycle_start,
            all_visited,
            start,
            free,
            keep,
            margin,
        );
    }
    let mut stages = Vec::with_capacity(kept.len());
    for (i, b) in kept.iter().enumerate() {
        // The cycle's first sample is also its last: where the cycle's
        // first stage is arrived at.
        let entry = if i == kept_cycle_start {
            b.arrival.clone()
        } else {
            b.inner.clone()
        };
        stages.push(Stage {
            inner: b.inner.clone(),
            entry,
            exit: kept_exit(&kept, i)?,
        });
    }
    Some(Stages {
        list: stages,
        cycle_start: kept_cycle_start,
        all_visited,
    })
}

/// The distances a grown box keeps from obstacles, tried in turn: `keep`,
/// then less, down to `margin / 2`.
fn distances_kept(keep: f64, margin: f64) -> impl Iterator<Item = f64> {
    [keep, keep / 2.0, keep / 4.0, keep / 8.0]
        .into_iter()
        .filter(move |&k| k > margin / 2.0)
        .chain([margin / 2.0])
}

/// Where the kept box `i`'s last sample lies: in the next one's arrival.
fn kept_exit(kept: &[GrownBox], i: usize) -> Option<BoxRegion> {
    match kept.get(i + 1) {
        Some(next) => kept[i].inner.intersection(&next.arrival),
        None => Some(kept[i].inner.clone()),
    }
}

/// The corners' polyline of a search through stages whose last samples lie
/// in `exits` (the start's point first): the shortest by the largest axis
/// distance, closed at `closed_at` when given, leg `k` counted `weight(k)`
/// times.
fn corner_polyline(
    exits: &[BoxRegion],
    closed_at: Option<usize>,
    weight: &dyn Fn(usize) -> f64,
) -> Option<Vec<Vec<f64>>> {
    crate::plan::shortest_path_in(
        exits,
        crate::plan::Norm::Max,
        closed_at,
        weight,
        SOLVER_ITERATIONS,
    )
}

/// Each free kept box regrown where that shortens the corners' polyline
/// through the stages (the legs after the first cycle's last visit, from
/// `all_visited` on, counted [`LATE_LEG_WEIGHT`]). A box grown from the
/// cells holds the polyline's leg through it, but its shape is the growth's
/// (dense 1140, order 1: the start's box a strip up the wall, whose exit to
/// the strip along the floor kept the chain from moving down and across at
/// once). So the leg's own bounding box is grown again, one axis first for
/// each axis, and the box that shortens the legs around it the most is
/// taken, the corners in the two exits it changes placed again. Each box
/// still holds its leg, so the polyline never lengthens. The start's and
/// the cycle's first corners stay where they are.
fn reshape_along_corners(
    kept: &mut [GrownBox],
    cycle_start: usize,
    all_visited: usize,
    start: &[f64],
    free: &FreeSpace,
    keep: f64,
    margin: f64,
) {
    let late = all_visited.max(1) - 1;
    let weight = |k: usize| if k < late { 1.0 } else { LATE_LEG_WEIGHT };
    let point = |c: &[f64]| BoxRegion::new(c.to_vec(), c.to_vec());
    let exits: Option<Vec<BoxRegion>> = std::iter::once(Some(point(start)))
        .chain((1..kept.len()).map(|i| kept_exit(kept, i)))
        .collect();
    let Some(mut corners) = exits.and_then(|e| corner_polyline(&e, Some(cycle_start), &weight))
    else {
        return;
    };
    let d = start.len();
    let length = |from: usize, corners: &[Vec<f64>]| -> f64 {
        corners
            .windows(2)
            .enumerate()
            .map(|(k, w)| weight(from + k) * max_axis_distance(&w[0], &w[1]))
            .sum()
    };
    // The last box is pinned, so every free one has a next.
    for i in 1..kept.len() - 1 {
        if kept[i].pinned {
            continue;
        }
        let leg = BoxRegion::new(
            (0..d)
                .map(|j| corners[i - 1][j].min(corners[i][j]))
                .collect(),
            (0..d)
                .map(|j| corners[i - 1][j].max(corners[i][j]))
                .collect(),
        );
        // The corners are the solver's, a hair off their boxes at most.
        let Some(seed) = leg.intersection(&kept[i].inner) else {
            continue;
        };
        let Some(kept_off) =
            distances_kept(keep, margin).find(|&k| free.admits(&seed, &free.workspace, k))
        else {
            continue;
        };
        // The legs from corner `from` to corner i + 1 change.
        let from = i.saturating_sub(2);
        let mut best: Option<(f64, BoxRegion, Vec<Vec<f64>>)> = None;
        for axis in 0..d {
            let axes: Vec<usize> = std::iter::once(axis)
                .chain((0..d).filter(|&j| j != axis))
                .collect();
            let grown = free.grow_along(seed.clone(), &free.workspace, kept_off, &axes);
            if grown == kept[i].inner {
                continue;
            }
            // A corner that stays must lie in its new exit.
            let exit_of = |k: usize, exit: Option<BoxRegion>| match k {
                0 => Some(point(start)).filter(|_| grown.contains(start)),
                k if k == cycle_start => Some(point(&corners[k])).filter(|p| grown.contains(&p.lo)),
                _ => exit,
            };
            let (Some(into), Some(out)) = (
                exit_of(i - 1, kept[i - 1].inner.intersection(&grown)),
                exit_of(i, grown.intersection(&kept[i + 1].arrival)),
            ) else {
                continue;
            };
            let mut local: Vec<BoxRegion> = corners[from..i - 1].iter().map(|c| point(c)).collect();
            local.extend([into, out, point(&corners[i + 1])]);
            let Some(placed) = corner_polyline(&local, None, &|k| weight(from + k)) else {
                continue;
            };
            let shorter = length(from, &placed);
            let to_beat = best
                .as_ref()
                .map_or_else(|| length(from, &corners[from..=i + 1]), |b| b.0);
            if shorter < to_beat - 1e-9 {
                best = Some((shorter, grown, placed));
            }
        }
        if let Some((_, grown, placed)) = best {
            kept[i].arrival = grown.clone();
            kept[i].inner = grown;
            corners[from..=i + 1].clone_from_slice(&placed);
        }
    }
}

/// Most bridges between two stages.
const MAX_BRIDGES: usize = 4;

/// Free boxes that bridge the corner from the box `before` into a stage
/// whose samples lie in `next` and whose first lies in `arrival`: each
/// holds the meeting of `before` and `arrival`, so the stages stay a
/// corridor in any order of them, and none is held by `before`, `next` or
/// another, so each lets a chain cut the corner further. Each is grown from
/// `before` cut short, on one axis, of an obstacle's face, the other axes
/// first; the ones cut furthest from the meeting (nearest `before`'s shape)
/// come first. They keep `keep` from every obstacle, else `margin / 2`.
fn bridges(
    before: &BoxRegion,
    next: &BoxRegion,
    arrival: &BoxRegion,
    free: &FreeSpace,
    keep: f64,
    margin: f64,
) -> Vec<BoxRegion> {
    let Some(meeting) = before.intersection(arrival) else {
        return vec![];
    };
    let d = meeting.dims();
    let mut found: Vec<(f64, BoxRegion)> = Vec::new();
    let keeps = std::iter::once(keep).chain((keep > margin / 2.0).then_some(margin / 2.0));
    for k in keeps {
        for p in 0..d {
            let axes: Vec<usize> = (0..d).filter(|&j| j != p).chain([p]).collect();
            for o in &free.obstacles {
                // The obstacle's face grown by `k`, below or above the meeting.
                for (face, below) in [(o.hi[p] + k, true), (o.lo[p] - k, false)] {
                    let mut seed = before.clone();
                    let reach = if below {
                        seed.lo[p] = -shy(-face);
                        meeting.lo[p] - face
                    } else {
                        seed.hi[p] = shy(face);
                        face - meeting.hi[p]
                    };
                    if reach <= 0.0
                        || !before.holds(&seed)
                        || !free.admits(&seed, &free.workspace, k)
                    {
                        continue;
                    }
                    let grown = free.grow_along(seed, &free.workspace, k, &axes);
                    if before.holds(&grown)
                        || next.holds(&grown)
                        || found.iter().any(|(_, b)| b.holds(&grown))
                    {
                        continue;
                    }
                    found.retain(|(_, b)| !grown.holds(b));
                    found.push((reach, grown));
                }
            }
        }
        if !found.is_empty() {
            break;
        }
    }
    found.sort_by(|a, b| b.0.total_cmp(&a.0));
    let n = found.len();
    if n > MAX_BRIDGES {
        // Spread over the corner, its two ends kept.
        found = (0..MAX_BRIDGES)
            .map(|i| found[i * (n - 1) / (MAX_BRIDGES - 1)].clone())
            .collect();
    }
    found.into_iter().map(|(_, b)| b).collect()
}

/// A stage's box grown into free space, while the formula is built.
#[derive(Debug)]
struct GrownBox {
    /// Where its samples lie.
    inner: BoxRegion,
    /// Where the sample that arrives from the stage before lies (a visit's
    /// regions), inside `inner`.
    arrival: BoxRegion,
    /// Kept even where its neighbours meet (the start, visits, the cycle's
    /// ends).
    pinned: bool,
    /// The regions of the formula its arrival visits.
    regions: Vec<usize>,
}

/// What the program needs besides the stages.
pub(super) struct Chain<'a> {
    /// Initial state (benchmark layout).
    pub init: &'a [f64],
    /// The input box, already scaled by the share the reference may use.
    pub input: &'a BoxRegion,
    /// Order of the chain.
    pub order: usize,
    /// Sample period.
    pub dt: f64,
    /// Stepping model.
    pub model: Model,
    /// When to stop improving and keep the best motion found so far (or
    /// later, for a long motion: see `budget_share`).
    pub deadline: std::time::Instant,
    /// The share of the motion's own time (at its first feasible scale; of
    /// the stages it shortens) the search may spend improving it, when that
    /// is later than `deadline`.
    pub budget_share: f64,
}

/// Highest order planned through the corridor. Up to it, blocks per stage
/// keep the programs small enough that runs of the scale-order set verify
/// and close for orders 1 to 12 in most runs (the cycle closes only to the
/// solver's tolerance, and at orders 11 and 12 LQR sometimes cannot take
/// the gap up: `verify` then finds the run not periodic and the caller
/// blends). Beyond it the closure is hopeless in double precision.
pub(super) const MAX_ORDER: usize = 12;

/// Most samples the program plans; beyond, the caller stops at waypoints.
const MAX_PLANNED_SAMPLES: usize = 20_000;

/// The most time, in seconds, the search spends however long the motion.
const MAX_BUDGET: f64 = 1.0;

/// Highest order whose stages after the first cycle's last visit are
/// shortened last and given time to spare. Above it the search runs out of
/// budget on the larger programs before it gains from the spare time
/// (scale-order r = 7 to 12: 9 of 12 instances slower with it). A
/// first-order chain needs no time to brake, but some spare: the polyline
/// its shares come from does not see where the cycle's first sample lies
/// (its stage's arrival, not its exit), and without any, mc-small 041's
/// alternative lasso found no motion at scale 1, and at 1.5 one that saw
/// its goals 27.7 s in (18.2 s with the spare; see
/// [`FIRST_ORDER_LATE_SLACK`]).
const SPARE_MAX_ORDER: usize = 6;

/// A first-order chain's late stages start at this many times their steps
/// at full speed, and take time to spare like the others only where that
/// finds no motion at the first scale (mc-small 041). The time to brake
/// that orders above one are given (half the largest side of a stage's
/// box) held the cycles of mc-small and dense back: the cycles after the
/// first were 2.7 times as long as now (geometric mean over the 30
/// first-order runs of mc-small and dense that close a second cycle; dense
/// 043: 104.0 s against 27.8 s, for a polyline 26.7 s long at full speed).
/// The first cycles are the same (none slower by more than 3%); at 1.0,
/// four were 6 to 51% slower (the polyline does not see where the cycle's
/// first sample lies).
const FIRST_ORDER_LATE_SLACK: f64 = 1.2;

/// How much a leg after the first cycle's last visit counts, against one
/// before it, in the polyline the time shares of a first-order chain come
/// from. (At higher orders the shares are rest-to-rest moves along it, and
/// counting late legs a tenth made 5 of 54 runs of mc-small and dense
/// slower by more than 3%, 3 faster.)
const LATE_LEG_WEIGHT: f64 = 0.01;

/// Bisection steps on the time scale.
const BISECTION_STEPS: usize = 7;

/// Bisection steps the stages after the first cycle's last visit take even
/// past the budget, up to [`LATE_BISECTION_MAX_ORDER`]: they are shortened
/// only once the others are, and the budget often ended before, leaving the
/// cycles after the first as slow as their time to spare (dense 059, order
/// 2: 3.9 s in one run, 19.7 s in the next). Over the 96 realizable runs of
/// mc-small and dense, two runs each, three steps shortened those cycles by
/// geometric means of 0.92 (order 1), 0.82 (order 2) and 0.91 (order 3),
/// for first cycles 0.1%, 0.2% and 0.5% longer (the hold).
const LATE_BISECTION_STEPS: usize = 3;

/// The highest order measured to gain from [`LATE_BISECTION_STEPS`].
const LATE_BISECTION_MAX_ORDER: usize = 3;

/// The highest order whose first search (the one made while the chain is
/// held) takes [`LATE_BISECTION_STEPS`]; see [`first_search_leaves_late_spare`].
const FIRST_SEARCH_LATE_BISECTION_MAX_ORDER: usize = 2;

/// Whether the first search of a chain of `order` (the one made while it
/// is held) leaves the stages after the first cycle's last visit their
/// time to spare, where the cycle visits a region before that (see
/// [`late_stages_left_spare`]); the searches seeded from it (made while it
/// moves, and the cycle's own) still take [`LATE_BISECTION_STEPS`]. Left
/// so, the late stages of an order-3 chain leave the searches made while
/// it moves room to shorten the first cycle: over the 52 fresh order-3
/// runs of mc-small and dense with two goals or more
/// (`benches/held_out.py`'s instances), every goal was seen sooner by
/// geometric means of 0.988 to 0.993 in four runs (against 1.000 for all
/// 65 order-3 runs in `held_out.py`'s two: within its noise), the later
/// cycles as long (0.986 to 1.019) with the cycle's own search given more
/// time (`synth` does). Order 2 gained 0.4%, and keeps the steps.
pub fn first_search_leaves_late_spare(order: usize) -> bool {
    (FIRST_SEARCH_LATE_BISECTION_MAX_ORDER + 1..=LATE_BISECTION_MAX_ORDER).contains(&order)
}

/// Whether the first search through `corridor` of a chain of `order`
/// leaves the late stages their time to spare (see
/// [`first_search_leaves_late_spare`]). Not where the first cycle's last
/// visit begins the cycle (one recurring goal): the late stages are then
/// the whole cycle, whose first state every later pass returns to, and a
/// chain that arrives there sooner and faster runs longer cycles (the 13
/// fresh order-3 runs with one goal: first visits 1.5 to 2.6% sooner, later
/// cycles 20 to 38% longer; dense 1067: 1.48 s against 9.87 s).
fn late_stages_left_spare(corridor: &Stages, order: usize) -> bool {
    first_search_leaves_late_spare(order) && corridor.all_visited > corridor.cycle_start
}

/// Highest order whose programs the structured interior-point method solves
/// (see [`AxisSolver::Structured`]), so that the search does more in its
/// budget: on the 119 realizable runs of mc-small, dense and scale-order, 19
/// saw every goal sooner by more than 3% and none later, against Clarabel
/// solving loosely (geometric mean 0.985). Up to it, its verdict was
/// Clarabel's (at full accuracy) on all 8 317 programs of 66 runs; above
/// it, on scale-order r07 to r12, they differed on up to 42 programs a run
/// and r12-s3 fell back to blending (its derivatives span too many decades
/// unscaled), so Clarabel solves those at full accuracy.
pub const STRUCTURED_MAX_ORDER: usize = 6;

/// The share of its budget the search of a witness's lasso spends when its
/// programs are solved by the structured method: they solve several times
/// faster, so it makes as many solves, and the chain is held for less.
const FAST_BUDGET_SHARE: f64 = 0.5;

/// The budget the search of a witness's lasso through the corridor spends
/// of `budget`, for a chain of `order`.
pub fn search_budget(budget: SearchBudget, order: usize) -> SearchBudget {
    match order {
        ..=STRUCTURED_MAX_ORDER => budget.scaled(FAST_BUDGET_SHARE),
        _ => budget,
    }
}

/// Solver iterations per program.
const SOLVER_ITERATIONS: u32 = 60;

/// A motion found through the stages.
pub(super) struct Found {
    pub prefix: Reference,
    pub cycle: Reference,
    /// Steps per stage after the start's.
    pub steps: Vec<usize>,
    /// Samples after the first kept in the start's stage.
    pub held: usize,
}

/// The fastest motion found through the stages, or `None` when none was
/// found within the limits.
pub(super) fn corridor_reference(corridor: &Stages, chain: &Chain) -> Option<Found> {
    search(corridor, chain, None)
}

/// [`corridor_reference`], its time shared out as `seed` (steps per stage
/// after the start's) when given, else from the shortest polyline through
/// the stages' exits. A seeded search (the cycle's own) also trades time
/// between neighbouring stages (see [`EXCHANGE_SHARES`]).
fn search(corridor: &Stages, chain: &Chain, seed: Option<Vec<f64>>) -> Option<Found> {
    let (stages, cycle_start) = (&corridor.list[..], corridor.cycle_start);
    let began = std::time::Instant::now();
    if stages.len() < 2 || chain.order > MAX_ORDER {
        return None;
    }
    let d = chain.input.dims();
    let bound = (0..d)
        .map(|j| chain.input.hi[j].min(-chain.input.lo[j]))
        .fold(f64::INFINITY, f64::min);
    if bound.is_nan() || bound <= 0.0 {
        return None;
    }
    // The legs (one per stage after the start's) from `late` on come after
    // the first cycle's last visit and do not delay it.
    let late = if chain.order <= SPARE_MAX_ORDER {
        corridor.all_visited.max(1) - 1
    } else {
        stages.len() - 1
    };
    // Time shares from a polyline through the stages' exits, the shortest
    // one: at full speed along it (r = 1), or at rest at every corner. At
    // r = 1 its length is the time, and the legs after the first cycle's
    // last visit count less: the first cycle comes first.
    let mut exits: Vec<BoxRegion> = stages.iter().map(|s| s.exit.clone()).collect();
    exits[0] = BoxRegion::new(chain.init[..d].to_vec(), chain.init[..d].to_vec());
    let last = stages.len() - 1;
    exits[last] = stages[last].inner.clone();
    let corners = corner_polyline(
        &exits,
        Some(cycle_start),
        &|k| match (k < late, chain.order) {
            (false, 1) => LATE_LEG_WEIGHT,
            _ => 1.0,
        },
    )?;
    let single = |length: f64| rest_to_rest_steps(length, bound, chain);
    let seeded = seed.is_some();
    let (per_leg, whole) = match seed {
        Some(seed) => (seed.clone(), seed),
        None => shared_out(stages, cycle_start, &corners, bound, chain),
    };
    // The search's time is spent holding the chain at rest, so a long
    // motion is worth more of it: up to a share of the time of the stages
    // it shortens (without the spare). Where it leaves the late stages
    // their time to spare, those are the early ones alone.
    // (On the 65 fresh order-3 runs of mc-small and dense, two runs
    // swapped: holds 0.117 -> 0.093 s on average, first cycles 0.997 as
    // long by their geometric mean.)
    let late_spare = !seeded && late_stages_left_spare(corridor, chain.order);
    let shortened = if late_spare {
        &whole[..late.min(whole.len())]
    } else {
        &whole[..]
    };
    let planned = shortened.iter().sum::<f64>() * chain.dt;
    // The late stages start with time to spare (to brake and turn after
    // arriving at speed), and are shortened only once the others are.
    let spared = |weights: &[f64], slack: Option<f64>| -> Vec<f64> {
        let mut weights = weights.to_vec();
        for (w, stage) in weights.iter_mut().zip(&stages[1..]).skip(late) {
            let b = &stage.inner;
            let size = (0..d).map(|j| b.hi[j] - b.lo[j]).fold(0.0, f64::max);
            *w = match slack {
                Some(slack) => (slack * *w).max(1.0),
                None => w.max(single(0.5 * size)),
            };
        }
        weights
    };
    let per_leg_spared = spared(&per_leg, None);
    // Coarse blocks solve fast but hold inputs long; finer ones are tried
    // where coarse ones find no motion at all.
    let blockings: Vec<Blocking> = std::iter::successors(
        Some(choose_blocking(
            stages,
            &corners,
            &per_leg,
            &per_leg_spared,
            bound,
            chain,
        )),
        Blocking::halved,
    )
    .collect();
    // Each assignment that solves, kept so that the one found is not
    // solved again.
    let solutions = std::cell::RefCell::new(std::collections::HashMap::new());
    let feasible = |counts: &[usize], level: usize| {
        let solved = solve_all(stages, cycle_start, counts, &blockings[level], chain)?;
        let usage = solved.usage.clone();
        solutions
            .borrow_mut()
            .insert((counts.to_vec(), level), solved);
        Some(usage)
    };
    let worth =
        std::time::Duration::from_secs_f64((chain.budget_share * planned).clamp(0.0, MAX_BUDGET));
    let deadline = chain.deadline.max(began + worth);
    let mut found: Option<(Vec<usize>, usize)> = None;
    // Each search is given its weights, tried in turn at each scale.
    let searches = match chain.order {
        _ if seeded => vec![vec![whole.clone()]],
        // At r = 1 a leg at full speed takes its length and no more:
        // `whole`, rounded where each axis's run passes a corner, gives some
        // legs fewer steps than that (dense 098: no motion at scale 1, the
        // first at 1.5), so only `per_leg` is searched. The chain needs no
        // time to brake: its late stages first take a share more than their
        // time at full speed, so that the cycle is not held back.
        // Rounded leg by leg, the legs' times add up to a step more each;
        // rounded along the polyline (tried first), the samples cross the
        // exits a little past its corners, where they often can (fresh
        // first-order runs: 0.998, mc-small 1007 10.00 -> 9.77 s).
        1 => vec![vec![
            spared(
                &full_speed_steps(stages, &corners, bound, chain.dt),
                Some(FIRST_ORDER_LATE_SLACK),
            ),
            spared(&per_leg, Some(FIRST_ORDER_LATE_SLACK)),
            per_leg_spared,
        ]],
        _ => vec![vec![spared(&whole, None)], vec![per_leg_spared]],
    };
    let late_bisection = match chain.order {
        _ if late_spare => 0,
        ..=LATE_BISECTION_MAX_ORDER => LATE_BISECTION_STEPS,
        _ => 0,
    };
    for weights in searches {
        if found.is_some() && std::time::Instant::now() > deadline {
            break;
        }
        let Some(counts) = fastest_counts(
            &weights,
            late,
            late_bisection,
            // A first-order chain's legs are at full speed already.
            seeded && chain.order > 1,
            deadline,
            blockings.len(),
            &feasible,
        ) else {
            continue;
        };
        // The first cycle first, then the whole.
        let steps = |c: &(Vec<usize>, usize)| {
            let early: usize = c.0[..late.min(c.0.len())].iter().sum();
            (early, c.0.iter().sum::<usize>())
        };
        if found.as_ref().is_none_or(|f| steps(&counts) < steps(f)) {
            found = Some(counts);
        }
        // Only the motion found so far may be the one kept.
        solutions
            .borrow_mut()
            .retain(|key, _| Some(key) == found.as_ref());
    }
    let (steps, level) = found?;
    let key = (steps, level);
    let solved = solutions.borrow_mut().remove(&key)?;
    let (prefix, cycle) = solved.references(chain);
    Some(Found {
        prefix,
        cycle,
        steps: key.0,
        held: held_samples(stages, chain),
    })
}

/// Steps of the fastest rest-to-rest move of `length` within `bound`.
fn rest_to_rest_steps(length: f64, bound: f64, chain: &Chain) -> f64 {
    Profile::within(length, bound, chain.order, chain.dt, MAX_PLANNED_SAMPLES)
        .map_or(f64::INFINITY, |p| p.steps() as f64)
}

/// Two ways to share out time per leg of the corners' polyline through
/// the stages' exits: rest to rest on every leg (always feasible in the
/// stage boxes, before shrinking), and per axis one rest-to-rest move along
/// each run of corners in which that axis does not turn back, timed where
/// it passes each corner, a leg taking as long as its slowest axis (no
/// stops but where some axis turns back). Steps per leg, in that order.
fn shared_out(
    stages: &[Stage],
    cycle_start: usize,
    corners: &[Vec<f64>],
    bound: f64,
    chain: &Chain,
) -> (Vec<f64>, Vec<f64>) {
    let d = chain.input.dims();
    let legs = corners.len() - 1;
    let mut per_leg: Vec<f64> = corners
        .windows(2)
        .map(|w| match max_axis_distance(&w[0], &w[1]) {
            0.0 => 1.0,
            l => rest_to_rest_steps(l, bound, chain),
        })
        .collect();
    let mut whole = vec![1.0f64; legs];
    for part in [0..cycle_start, cycle_start..legs] {
        for j in 0..d {
            let steps: Vec<f64> = monotone_runs(corners, part.clone(), j)
                .into_iter()
                .flat_map(|run| along_one_move(&run, bound, chain))
                .collect();
            for (w, s) in whole[part.clone()].iter_mut().zip(steps) {
                *w = w.max(s);
            }
        }
    }
    for weights in [&mut whole, &mut per_leg] {
        made_before_faces(stages, weights);
    }
    (per_leg, whole)
}

/// Every sample of a face's stage lies on the face, so the way to a face
/// is made in the stage before it: its time goes there.
fn made_before_faces(stages: &[Stage], weights: &mut [f64]) {
    for s in 2..stages.len() {
        let inner = &stages[s].inner;
        if (0..inner.dims()).any(|j| inner.lo[j] == inner.hi[j]) {
            weights[s - 2] += weights[s - 1] - 1.0;
            weights[s - 1] = 1.0;
        }
    }
}

/// Steps per leg of a first-order chain at full speed along the corners'
/// polyline, each leg's end rounded up where the polyline has come so far
/// (a step after the last end at least): rounded leg by leg, the legs'
/// times would add up to a step more each.
fn full_speed_steps(stages: &[Stage], corners: &[Vec<f64>], bound: f64, dt: f64) -> Vec<f64> {
    let mut so_far = 0.0;
    let mut reached = 0.0;
    let mut steps: Vec<f64> = corners
        .windows(2)
        .map(|w| {
            so_far += max_axis_distance(&w[0], &w[1]) / (bound * dt);
            // A hair of rounding does not cost a step.
            let end = (so_far - 1e-9).ceil().max(reached + 1.0);
            let leg = end - reached;
            reached = end;
            leg
        })
        .collect();
    made_before_faces(stages, &mut steps);
    steps
}

/// The cycle searched again on its own, as every cycle after the first
/// runs it: from its first state (`chain.init`, the state where the first
/// pass of `corridor`'s cycle began) through the cycle's stages back to
/// that state, every stage counted alike, from the `steps` per stage the
/// first search found. The first search spends its time on the first
/// cycle, whose late stages begin with time to spare and are shortened
/// last; here none is late. `None` when the cycle begins at the start (it
/// is searched so already) or no motion is found.
pub(super) fn periodic_cycle(
    corridor: &Stages,
    chain: &Chain,
    steps: &[usize],
) -> Option<Reference> {
    let cycle_start = corridor.cycle_start;
    if cycle_start == 0
        || cycle_start >= corridor.list.len()
        || steps.len() + 1 != corridor.list.len()
    {
        return None;
    }
    // The first state is the first sample of the cycle's first stage (a
    // single step begins every stage). The first pass's steps seed the
    // search: they solved.
    let later = steps[cycle_start - 1] - 1;
    let (list, seed) = from_within(&corridor.list, steps, cycle_start, later);
    let own = Stages {
        all_visited: list.len(),
        list,
        cycle_start: 0,
    };
    search(&own, chain, Some(seed)).map(|found| found.cycle)
}

/// A motion found through `corridor` in `steps` (steps per stage after the
/// start's, `held` samples kept in the start's), continued from its sample
/// `at`, counted from its start (`chain.init` is its state there):
/// searched again from that state through the rest of its stages, seeded
/// by the rest of its steps. When the sample lies in the
/// cycle's first pass, that pass is finished and the cycle follows, so the
/// first cycle may still be shortened. `None` when the sample lies in the
/// start's stage or after the first visit of every region, or no motion
/// is found; otherwise the stages searched and what was found.
pub(super) fn continuation(
    corridor: &Stages,
    steps: &[usize],
    held: usize,
    at: usize,
    chain: &Chain,
) -> Option<(Stages, Found)> {
    let (list, cycle_start) = (&corridor.list, corridor.cycle_start);
    if list.len() < 2 || steps.len() + 1 != list.len() {
        return None;
    }
    // The stage of sample `at` and how many of its samples follow it.
    let mut end = held;
    if at <= end {
        return None;
    }
    let (stage, later) = steps.iter().enumerate().find_map(|(s, &n)| {
        end += n.max(1);
        (at <= end).then(|| (s + 1, end - at))
    })?;
    let visited = corridor.all_visited.min(list.len());
    // (A cycle through the start's own stage is not begun again.)
    if visited <= stage || (stage >= cycle_start && cycle_start == 0) {
        return None;
    }
    // That stage is the start's, and the stages after it follow.
    let (mut own, mut seed) = from_within(list, steps, stage, later);
    // Where a stage after `stage` now lies.
    let offset = own.len();
    let shift = |k: usize| k + offset - list.len();
    let own_cycle_start = if stage < cycle_start {
        shift(cycle_start)
    } else {
        // The first pass ends, and the cycle begins again.
        let again = own.len();
        own.extend(list[cycle_start..].iter().cloned());
        seed.extend(steps[cycle_start - 1..].iter().map(|&n| n as f64));
        again
    };
    let all_visited = if visited == list.len() {
        own.len()
    } else {
        shift(visited)
    };
    let own = Stages {
        list: own,
        cycle_start: own_cycle_start,
        all_visited,
    };
    let found = search(&own, chain, Some(seed))?;
    Some((own, found))
}

/// The stages of a search from a sample of `stage` with `later` of its
/// samples after it, and their seed from `steps` (per stage after the
/// start's): that stage is the start's, its later samples, if any, the first
/// leg's, and the stages after it follow with their steps.
fn from_within(
    list: &[Stage],
    steps: &[usize],
    stage: usize,
    later: usize,
) -> (Vec<Stage>, Vec<f64>) {
    let here = &list[stage];
    let mut own = vec![here.clone()];
    let mut seed = vec![];
    if later > 0 {
        // Its first sample has been made: its entry bounds no other.
        own.push(Stage {
            entry: here.inner.clone(),
            ..here.clone()
        });
        seed.push(later as f64);
    }
    own.extend(list[stage + 1..].iter().cloned());
    seed.extend(steps[stage..].iter().map(|&n| n as f64));
    (own, seed)
}

/// The legs `part` of the corners' polyline split into runs in which axis
/// `j` never turns back: per run, the legs' lengths along the axis.
fn monotone_runs(corners: &[Vec<f64>], part: std::ops::Range<usize>, j: usize) -> Vec<Vec<f64>> {
    let mut runs: Vec<Vec<f64>> = Vec::new();
    let mut direction = 0.0;
    for k in part {
        let step = corners[k + 1][j] - corners[k][j];
        let turns = step * direction < 0.0;
        if turns || runs.is_empty() {
            runs.push(Vec::new());
        }
        if step != 0.0 {
            direction = step.signum();
        }
        runs.last_mut().expect("pushed").push(step.abs());
    }
    runs
}

/// Per leg, the steps one rest-to-rest move along all the legs in a row
/// spends on it (at least one); per-axis lengths, each axis with `bound`.
fn along_one_move(legs: &[f64], bound: f64, chain: &Chain) -> Vec<f64> {
    let total: f64 = legs.iter().sum();
    let Some(profile) = (total > 0.0)
        .then(|| Profile::within(total, bound, chain.order, chain.dt, MAX_PLANNED_SAMPLES))
        .flatten()
    else {
        return vec![1.0; legs.len()];
    };
    let (A, B) = discretize(chain.order, chain.dt, chain.model);
    let mut x = DVector::<f64>::zeros(chain.order);
    let mut reached = Vec::with_capacity(legs.len());
    let mut travelled = 0.0;
    let mut ends = legs.iter().scan(0.0, |sum, l| {
        *sum += l;
        Some(*sum)
    });
    let mut next_end = ends.next();
    for k in 0..=profile.steps() {
        while next_end.is_some_and(|e| travelled >= e * (1.0 - 1e-12)) {
            reached.push(k as f64);
            next_end = ends.next();
        }
        x = &A * x + &B * profile.input(k);
        travelled = x[0];
    }
    while reached.len() < legs.len() {
        reached.push(profile.steps() as f64);
    }
    let mut previous = 0.0;
    reached
        .into_iter()
        .map(|t| {
            let steps = (t - previous).max(1.0);
            previous = t;
            steps
        })
        .collect()
}

/// Whether counts solve at a level of blocking: per stage after the start's,
/// the largest share of U its inputs use when they do (see [`Solved`]).
type Feasible<'a> = dyn Fn(&[usize], usize) -> Option<Vec<f64>> + 'a;

/// The fewest block counts found from weights (steps per stage), and the
/// level of blocking (of `levels`, coarsest first) they solve with, the
/// stages before `late` first: the first of `candidates` to solve, coarse
/// blocks and small scales first, scaled down by bisection from where it
/// solves (the late stages kept), then each stage trimmed alone as far as
/// the others allow, the early ones before the late; with `exchange`, the
/// early ones are then cut further by giving an early neighbour half of the
/// cut.
/// The late stages' bisection takes `late_bisection` steps whatever the
/// deadline.
fn fastest_counts(
    candidates: &[Vec<f64>],
    late: usize,
    late_bisection: usize,
    exchange: bool,
    deadline: std::time::Instant,
    levels: usize,
    feasible: &Feasible,
) -> Option<(Vec<usize>, usize)> {
    let scaled = |weights: &[f64], scale: f64| -> Option<Vec<usize>> {
        // The closing stage's last block end is the cycle's first again.
        // Sizes are checked in floating point before any count is made.
        let steps: Vec<f64> = weights
            .iter()
            .map(|w| (scale * w).ceil().max(1.0))
            .collect();
        let total: f64 = steps.iter().sum();
        (total <= MAX_PLANNED_SAMPLES as f64).then(|| steps.iter().map(|&n| n as usize).collect())
    };
    // A blocking that needs much more time than rest to rest is too coarse:
    // the finest one is the last resort.
    let (weights, mut counts, high, level, usage) = (0..levels).find_map(|level| {
        let scales: &[f64] = if level + 1 == levels {
            &[1.0, 1.5, 2.5]
        } else {
            &[1.0, 1.5]
        };
        scales.iter().find_map(|&scale| {
            candidates.iter().find_map(|weights| {
                let counts = scaled(weights, scale)?;
                let usage = feasible(&counts, level)?;
                Some((weights, counts, scale, level, usage))
            })
        })
    })?;
    let late = late.min(weights.len());
    // Bisection and trimming meet the same counts again: each is solved once.
    let known = std::cell::RefCell::new(std::collections::HashMap::new());
    known.borrow_mut().insert(counts.clone(), Some(usage));
    let feasible = |counts: &[usize]| {
        if let Some(answer) = known.borrow().get(counts) {
            return answer.clone();
        }
        let answer = feasible(counts, level);
        known.borrow_mut().insert(counts.to_vec(), answer.clone());
        answer
    };
    // The stages of `part` scaled down together by bisection from `high`,
    // the others as they are.
    let past_deadline = || std::time::Instant::now() > deadline;
    let bisect = |counts: &mut Vec<usize>, part: std::ops::Range<usize>, at_least: usize| {
        let (mut low, mut high) = (0.0, high);
        for step in 0..BISECTION_STEPS {
            if step >= at_least && past_deadline() {
                return;
            }
            let middle = 0.5 * (low + high);
            let mut trial = counts.clone();
            for s in part.clone() {
                trial[s] = (middle * weights[s]).ceil().max(1.0) as usize;
            }
            if feasible(&trial).is_some() {
                *counts = trial;
                high = middle;
            } else {
                low = middle;
            }
        }
    };
    // Each stage of `part` alone, coarse to fine: halved as long as it
    // solves, then cut by a fifth, then by a twentieth. In each round the
    // stages that use the least of U go first: they have time to spare, and
    // the budget may end the round (halving a stage solved 94% of the time
    // where it used under half of U, 18% where it used all of it, over the
    // 55 runs of orders 2 and 3 in mc-small and dense).
    let trim = |counts: &mut Vec<usize>, part: std::ops::Range<usize>| {
        for share in TRIM_SHARES {
            // The counts kept have solved: their usage is known.
            let usage = feasible(counts).expect("the counts kept solve");
            let mut order: Vec<usize> = part.clone().collect();
            order.sort_by(|&a, &b| usage[a].total_cmp(&usage[b]));
            for s in order {
                loop {
                    if past_deadline() {
                        return;
                    }
                    let mut trial = counts.clone();
                    trial[s] = ((counts[s] as f64 * share).round() as usize).max(1);
                    if trial[s] == counts[s] || feasible(&trial).is_none() {
                        break;
                    }
                    *counts = trial;
                }
            }
        }
    };
    // The first cycle first; the late stages after, as time allows.
    bisect(&mut counts, 0..late, 0);
    trim(&mut counts, 0..late);
    if exchange {
        // A stage that cannot be cut alone may be cut while the early stage
        // before or after it gets half the time back; then each alone again.
        for share in EXCHANGE_SHARES {
            let mut improved = true;
            while improved && !past_deadline() {
                improved = false;
                for a in 0..late {
                    let neighbours = [a.checked_sub(1), Some(a + 1).filter(|&b| b < late)];
                    for b in neighbours.into_iter().flatten() {
                        let cut = counts[a] - ((counts[a] as f64 * share).round() as usize).max(1);
                        if cut < 2 || past_deadline() {
                            continue;
                        }
                        let mut trial = counts.clone();
                        trial[a] -= cut;
                        trial[b] += cut.div_ceil(2);
                        if feasible(&trial).is_some() {
                            counts = trial;
                            improved = true;
                        }
                    }
                }
            }
        }
        trim(&mut counts, 0..late);
    }
    bisect(&mut counts, late..weights.len(), late_bisection);
    trim(&mut counts, late..weights.len());
    Some((counts, level))
}

/// The most a stage's blocks are lengthened for the time it has to spare.
const MAX_STRETCH: f64 = 8.0;

/// Shares of a stage's time kept when trimming stages one by one.
const TRIM_SHARES: [f64; 3] = [0.5, 0.8, 0.95];

/// Shares of a stage's time kept when a neighbour takes half the cut.
/// The cycle's own search (see [`periodic_cycle`]) makes these moves: it
/// converges well within its budget, and over 217 runs (mc-small and dense,
/// and 122 fresh ones of orders 2 and 3) they made the cycles of orders 2 and
/// 3 shorter by 4.4% and 6.4% (geometric means). The first search does not:
/// there they gained 0.5% within its budget (2.3% with ten times the budget,
/// which the hold would pay for).
const EXCHANGE_SHARES: [f64; 2] = [0.8, 0.9];

/// The program's samples, at most this many (block ends) when blocks are used.
const PROGRAM_SAMPLES: f64 = 120.0;

/// Blocks for the program, per stage as long as keeps the program near
/// [`PROGRAM_SAMPLES`] samples, shortened while the margin they need would
/// not fit in that stage's box; single samples in a stage with an axis of
/// zero width (a face must be hit exactly). A narrow stage so costs samples
/// only where it is, not along the whole corridor. `weights` are the steps
/// per stage after the start's the program is sized by, `spare` the steps
/// it is given (more where it has time to spare).
fn choose_blocking(
    stages: &[Stage],
    corners: &[Vec<f64>],
    weights: &[f64],
    spare: &[f64],
    bound: f64,
    chain: &Chain,
) -> Blocking {
    let r = chain.order;
    let total: f64 = weights.iter().sum();
    let single = Blocking {
        lengths: vec![1; stages.len()],
        margins: vec![0.0, 0.0],
        state_bounds: vec![f64::INFINITY; r],
    };
    if !total.is_finite() {
        return single;
    }
    // Bounds on the derivatives: twice the peaks of a rest-to-rest move
    // along the longest leg, which the program's motions rarely exceed.
    let longest = corners
        .windows(2)
        .map(|w| max_axis_distance(&w[0], &w[1]))
        .fold(0.0, f64::max);
    let mut peaks = vec![0.0; r];
    if let Some(profile) = Profile::within(longest, bound, r, chain.dt, MAX_PLANNED_SAMPLES) {
        let (A, B) = discretize(r, chain.dt, chain.model);
        let mut x = DVector::<f64>::zeros(r);
        for k in 0..profile.steps() {
            x = &A * x + &B * profile.input(k);
            for (peak, v) in peaks.iter_mut().zip(x.iter()) {
                *peak = f64::max(*peak, 2.0 * v.abs());
            }
        }
    }
    let longest_block = ((total / PROGRAM_SAMPLES).ceil() as usize).max(1);
    // A stage given time to spare spends it in longer blocks, up to
    // MAX_STRETCH times, so that the program does not grow with it.
    let stretched: Vec<usize> = std::iter::once(1.0)
        .chain(spare.iter().zip(weights).map(|(s, w)| s / w))
        .map(|stretch| {
            let stretch = if stretch.is_finite() {
                stretch.clamp(1.0, MAX_STRETCH)
            } else {
                1.0
            };
            (longest_block as f64 * stretch).round() as usize
        })
        .collect();
    let blocks: Vec<Block> = (0..=stretched.iter().copied().max().unwrap_or(1))
        .map(|steps| Block::of(steps.max(1), &peaks, bound, chain.dt))
        .collect();
    let lengths: Vec<usize> = stages
        .iter()
        .zip(stretched)
        .map(|(stage, longest)| {
            let narrowest = [&stage.inner, &stage.entry]
                .into_iter()
                .flat_map(|b| (0..b.dims()).map(|j| b.hi[j] - b.lo[j]))
                .fold(f64::INFINITY, f64::min);
            let mut steps = longest;
            while steps > 1 && 2.0 * blocks[steps].margin >= narrowest / 4.0 {
                steps /= 2;
            }
            if narrowest > 0.0 {
                steps
            } else {
                1
            }
        })
        .collect();
    let longest_used = lengths.iter().copied().max().unwrap_or(1);
    if longest_used == 1 {
        return single;
    }
    Blocking {
        lengths,
        margins: blocks[..=longest_used].iter().map(|b| b.margin).collect(),
        state_bounds: blocks[longest_used].state_bounds.clone(),
    }
}

/// How the program's samples are spread: per stage the longest block in it,
/// and per block length how far the samples inside stray from its chord.
/// Every stage's first and last blocks are single samples, so the boxes
/// where the corridor passes from one stage to the next need no margin.
#[derive(Clone, Debug, PartialEq)]
struct Blocking {
    /// Per stage, the longest block inside it.
    lengths: Vec<usize>,
    /// Per block length (index), its margin.
    margins: Vec<f64>,
    /// Per state index, the bound kept at block ends (infinite: none).
    state_bounds: Vec<f64>,
}

impl Blocking {
    /// Every stage's blocks half as long; `None` when all are single.
    fn halved(&self) -> Option<Blocking> {
        if self.lengths.iter().all(|&n| n == 1) {
            return None;
        }
        let lengths: Vec<usize> = self.lengths.iter().map(|&n| (n / 2).max(1)).collect();
        let single = lengths.iter().all(|&n| n == 1);
        Some(Blocking {
            lengths,
            margins: self.margins.clone(),
            state_bounds: if single {
                vec![f64::INFINITY; self.state_bounds.len()]
            } else {
                self.state_bounds.clone()
            },
        })
    }
}

/// Inputs held for `steps` samples at a time: the program then has one
/// sample per block, and the samples inside a block stay within `margin` of
/// the segment between the block's ends, so the stage boxes are shrunk by it.
///
/// Why: within a block |p''| <= `curvature` (with |x_i| <= `state_bounds[i]`
/// at the block's ends, i >= 2, and |u| <= the input bound), and a sequence
/// with second differences at most dt^2 A (forward Euler: dt^2 x_2) or a
/// function with |p''| <= A (the zero-order hold) strays at most
/// A (M dt)^2 / 8 from its chord.
#[derive(Clone, Debug, PartialEq)]
struct Block {
    steps: usize,
    margin: f64,
    /// Per state index, the bound kept at block ends (infinite: none).
    state_bounds: Vec<f64>,
}

impl Block {
    /// No blocking: every sample is in the program.
    fn single(order: usize) -> Block {
        Block {
            steps: 1,
            margin: 0.0,
            state_bounds: vec![f64::INFINITY; order],
        }
    }

    /// Blocks of `steps` samples, with `peaks[i]` the bounds kept on the
    /// derivatives i >= 2 at block ends.
    fn of(steps: usize, peaks: &[f64], bound: f64, dt: f64) -> Block {
        let r = peaks.len();
        if steps == 1 || r == 1 {
            return Block {
                steps,
                ..Block::single(r)
            };
        }
        let span = steps as f64 * dt;
        let factorial = |n: usize| (1..=n).map(|k| k as f64).product::<f64>();
        let curvature = (2..r)
            .map(|i| peaks[i] * span.powi(i as i32 - 2) / factorial(i - 2))
            .sum::<f64>()
            + bound * span.powi(r as i32 - 2) / factorial(r - 2);
        let mut state_bounds = vec![f64::INFINITY; r];
        state_bounds[2..].copy_from_slice(&peaks[2..]);
        Block {
            steps,
            // A little more than the bound, for rounding.
            margin: curvature * span * span / 8.0 * (1.0 + 1e-9) + 1e-12,
            state_bounds,
        }
    }
}

/// The blocks of an assignment: per stage, its steps cut into a single
/// step, blocks of at most the stage's length (the last one shorter) and a
/// single step, as (stage, steps).
fn blocks(counts: &[usize], lengths: &[usize]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    for (s, &n) in counts.iter().enumerate() {
        let stage = s + 1;
        let n = n.max(1);
        let longest = lengths[stage];
        if longest == 1 || n <= 2 {
            out.extend(std::iter::repeat_n((stage, 1), n));
            continue;
        }
        out.push((stage, 1));
        let mut left = n - 2;
        while left > 0 {
            let len = left.min(longest);
            out.push((stage, len));
            left -= len;
        }
        out.push((stage, 1));
    }
    out
}

/// Per block end (program sample 1..=N), the position bounds on each axis,
/// shrunk by the margins of the blocks it ends and begins; `None` when some
/// are empty.
fn sample_bounds(
    stages: &[Stage],
    blocks: &[(usize, usize)],
    margins: &[f64],
) -> Option<Vec<BoxRegion>> {
    let mut out = Vec::with_capacity(blocks.len());
    for (k, &(s, steps)) in blocks.iter().enumerate() {
        let stage = &stages[s];
        let first = k == 0 || blocks[k - 1].0 != s;
        let last = blocks.get(k + 1).is_none_or(|next| next.0 != s);
        let mut b = stage.inner.clone();
        for extra in [first.then_some(&stage.entry), last.then_some(&stage.exit)]
            .into_iter()
            .flatten()
        {
            for j in 0..b.dims() {
                b.lo[j] = b.lo[j].max(extra.lo[j]);
                b.hi[j] = b.hi[j].min(extra.hi[j]);
            }
        }
        let next = blocks.get(k + 1).map_or(0.0, |&(_, n)| margins[n]);
        let margin = margins[steps].max(next);
        for j in 0..b.dims() {
            if margin > 0.0 {
                b.lo[j] += margin;
                b.hi[j] -= margin;
            }
            if b.lo[j].is_nan() || b.hi[j].is_nan() || b.lo[j] > b.hi[j] {
                return None;
            }
        }
        out.push(b);
    }
    Some(out)
}

/// Samples after the first that stay in the start's stage. Under forward
/// Euler a chain at rest moves its position only from the r-th sample on: a
/// start outside the first stage's box (on its cell's boundary) keeps the
/// samples until then in the start's own stage.
fn held_samples(stages: &[Stage], chain: &Chain) -> usize {
    let (start, derivatives) = chain.init.split_at(chain.input.dims());
    let at_rest = derivatives.iter().all(|&v| v == 0.0);
    if chain.model == Model::Euler && at_rest && !stages[1].inner.contains(start) {
        chain.order - 1
    } else {
        0
    }
}

/// Solves every axis for one assignment (`counts`: steps per stage after
/// the start's); the blocks' inputs, when all solve.
fn solve_all(
    stages: &[Stage],
    cycle_start: usize,
    counts: &[usize],
    blocking: &Blocking,
    chain: &Chain,
) -> Option<Solved> {
    let held = held_samples(stages, chain);
    let mut blocks = blocks(counts, &blocking.lengths);
    blocks.splice(0..0, std::iter::repeat_n((0, 1), held));
    let bounds = sample_bounds(stages, &blocks, &blocking.margins)?;
    // The cycle's first block end: 0 when the cycle starts at the start.
    let cycle_first = blocks.iter().take_while(|b| b.0 < cycle_start).count();
    let cycle_first = if cycle_start == 0 { 0 } else { cycle_first + 1 };
    let d = chain.input.dims();
    let r = chain.order;
    let (A, B) = discretize(r, chain.dt, chain.model);
    // Per block length m: A^m and the sum of A^(m-1-l) B.
    let mut maps = vec![(DMatrix::identity(r, r), DVector::zeros(r))];
    for m in 1..blocking.margins.len() {
        let (a, b) = &maps[m - 1];
        maps.push((&A * a, &A * b + &B));
    }
    let maps: Vec<(&DMatrix<f64>, &DVector<f64>)> = blocks
        .iter()
        .map(|&(_, m)| (&maps[m].0, &maps[m].1))
        .collect();
    // Once one axis finds no motion the assignment has none: the others
    // stop (an infeasible assignment is often infeasible on one axis).
    let abandon = AtomicBool::new(false);
    let solve_axis = |j: usize| {
        let x0: Vec<f64> = (0..r).map(|i| chain.init[i * d + j]).collect();
        let inputs = AxisProgram {
            maps: maps.clone(),
            x0: &x0,
            lo: bounds.iter().map(|b| b.lo[j]).collect(),
            hi: bounds.iter().map(|b| b.hi[j]).collect(),
            u_lo: chain.input.lo[j],
            u_hi: chain.input.hi[j],
            state_bounds: &blocking.state_bounds,
            cycle_first,
            solver: if r <= STRUCTURED_MAX_ORDER {
                AxisSolver::Structured
            } else {
                AxisSolver::Clarabel
            },
            abandon: Some(&abandon),
        }
        .solve();
        if inputs.is_none() {
            abandon.store(true, Ordering::Relaxed);
        }
        inputs
    };
    // The axes are independent programs: solved side by side, unless a pool
    // of jobs (a campaign) already keeps the cores busy; then they are
    // solved in turn, and the first axis that finds no motion ends the
    // assignment's solve.
    let per_axis: Vec<Vec<f64>> = if rayon::current_thread_index().is_some() {
        (0..d).map(solve_axis).collect::<Option<_>>()?
    } else {
        std::thread::scope(|scope| {
            let solve_axis = &solve_axis;
            let others: Vec<_> = (1..d).map(|j| scope.spawn(move || solve_axis(j))).collect();
            let first = solve_axis(0);
            std::iter::once(first)
                .chain(others.into_iter().map(|h| h.join().ok().flatten()))
                .collect::<Option<_>>()
        })?
    };
    // Per stage after the start's, the largest share of the input bound its
    // blocks use on any axis.
    let mut usage = vec![0.0f64; counts.len()];
    for (j, u) in per_axis.iter().enumerate() {
        let (lo, hi) = (chain.input.lo[j], chain.input.hi[j]);
        for (&v, &(stage, _)) in u.iter().zip(&blocks) {
            let v = v.clamp(lo, hi);
            let bound = if v < 0.0 { -lo } else { hi };
            if stage > 0 && bound > 0.0 {
                usage[stage - 1] = usage[stage - 1].max(v.abs() / bound);
            }
        }
    }
    let split: usize = blocks[..cycle_first].iter().map(|b| b.1).sum();
    Some(Solved {
        blocks,
        per_axis,
        split,
        usage,
    })
}

/// A motion the programs found through the stages, block by block: a
/// search tries many, so the samples are made only for the one it keeps
/// (making them for every try took a third of the search's time).
struct Solved {
    /// Per block, its stage and length in steps.
    blocks: Vec<(usize, usize)>,
    /// Per axis, the input of each block.
    per_axis: Vec<Vec<f64>>,
    /// The samples before the cycle's first.
    split: usize,
    /// Per stage after the start's, the largest share of U its inputs use:
    /// a stage far inside it has time to spare.
    usage: Vec<f64>,
}

impl Solved {
    /// The prefix's and the cycle's references, sample by sample.
    fn references(&self, chain: &Chain) -> (Reference, Reference) {
        let d = chain.input.dims();
        let steps: usize = self.blocks.iter().map(|b| b.1).sum();
        let mut inputs = vec![vec![0.0; d]; steps];
        for (j, u) in self.per_axis.iter().enumerate() {
            let (lo, hi) = (chain.input.lo[j], chain.input.hi[j]);
            let mut at = 0;
            for (&v, &(_, m)) in u.iter().zip(&self.blocks) {
                for step in &mut inputs[at..at + m] {
                    step[j] = v.clamp(lo, hi);
                }
                at += m;
            }
        }
        let (A, B) = discretize(chain.order, chain.dt, chain.model);
        // The program closes the cycle only to its tolerance: the least-norm
        // change of the cycle's inputs that closes it exactly (to rounding).
        let split = self.split;
        let mut states = close_cycle(&mut inputs, split, chain, &A, &B);
        states.pop();
        let prefix = Reference {
            states: states[..split].to_vec(),
            inputs: inputs[..split].to_vec(),
        };
        let cycle = Reference {
            states: states[split..].to_vec(),
            inputs: inputs[split..].to_vec(),
        };
        (prefix, cycle)
    }
}

/// The states from `init` under `inputs`: the state before each input, then
/// the state after the last.
fn run_from(
    init: &[f64],
    inputs: &[Vec<f64>],
    A: &DMatrix<f64>,
    B: &DVector<f64>,
) -> Vec<Vec<f64>> {
    let mut states = Vec::with_capacity(inputs.len() + 1);
    let mut x = init.to_vec();
    for u in inputs {
        let next = super::step(&x, u, A, B);
        states.push(std::mem::replace(&mut x, next));
    }
    states.push(x);
    states
}

/// Changes the inputs from `split` on, per axis, by the least-norm amount
/// that brings the state after the last input back to the state at `split`:
/// with `c_k = A^(N-1-k) B`, `du_k = c_k' G^-1 (-e)` where `G = sum c_k c_k'`
/// and `e` is the gap. The changes are of the program's tolerance; inputs
/// stay clamped to U, which the program left room for. Returns the states
/// under the inputs kept (see [`run_from`]).
fn close_cycle(
    inputs: &mut [Vec<f64>],
    split: usize,
    chain: &Chain,
    A: &DMatrix<f64>,
    B: &DVector<f64>,
) -> Vec<Vec<f64>> {
    let n = inputs.len();
    if split >= n {
        return run_from(chain.init, inputs, A, B);
    }
    let d = chain.input.dims();
    let r = chain.order;
    // c_k = A^(n-1-k) B for k = split..n and their Gramian, the same every round.
    let mut columns = Vec::with_capacity(n - split);
    let mut c = B.clone();
    for _ in split..n {
        columns.push(c.clone());
        c = A * c;
    }
    columns.reverse();
    let gram = columns
        .iter()
        .fold(DMatrix::<f64>::zeros(r, r), |g, c| g + c * c.transpose());
    let Some(inverse) = gram.try_inverse() else {
        return run_from(chain.init, inputs, A, B);
    };
    let gap = |states: &[Vec<f64>]| {
        states[n]
            .iter()
            .zip(&states[split])
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
    };
    let mut states = run_from(chain.init, inputs, A, B);
    for _ in 0..2 {
        let before = inputs.to_vec();
        for j in 0..d {
            let gap = DVector::from_iterator(
                r,
                (0..r).map(|i| states[n][i * d + j] - states[split][i * d + j]),
            );
            let w = &inverse * (-gap);
            for (k, c) in columns.iter().enumerate() {
                let u = &mut inputs[split + k][j];
                *u = (*u + c.dot(&w)).clamp(chain.input.lo[j], chain.input.hi[j]);
            }
        }
        let next = run_from(chain.init, inputs, A, B);
        // An ill-conditioned Gramian (high orders) may make it worse.
        let (after, before_gap) = (gap(&next), gap(&states));
        if after.is_nan() || after >= before_gap {
            inputs.clone_from_slice(&before);
            return states;
        }
        states = next;
    }
    states
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::CorridorCell;
    use proptest::prelude::*;

    fn boxed(lo: &[f64], hi: &[f64]) -> BoxRegion {
        BoxRegion::new(lo.to_vec(), hi.to_vec())
    }

    /// Integer obstacles, each a lower corner and a size, in [-10, 10]^2.
    fn free_space(obstacles: &[(Vec<i32>, Vec<i32>)]) -> FreeSpace {
        let obstacles = obstacles
            .iter()
            .map(|(lo, size)| {
                let lo: Vec<f64> = lo.iter().map(|&v| v as f64).collect();
                let hi: Vec<f64> = lo.iter().zip(size).map(|(l, s)| l + *s as f64).collect();
                BoxRegion::new(lo, hi)
            })
            .collect();
        FreeSpace {
            workspace: boxed(&[-10.0, -10.0], &[10.0, 10.0]),
            obstacles,
            regions: vec![],
        }
    }

    /// The corridor cell of the open box from `lo` to `hi`.
    fn cell(lo: &[f64], hi: &[f64], visit: bool) -> CorridorCell {
        CorridorCell {
            cell: Cell::open_interior(&boxed(lo, hi)),
            point: lo.iter().zip(hi).map(|(a, b)| 0.5 * (a + b)).collect(),
            visit,
        }
    }

    /// The corridor cell of the point `p` (the start's).
    fn point_cell(p: &[f64], visit: bool) -> CorridorCell {
        CorridorCell {
            cell: Cell {
                lo: p.to_vec(),
                hi: p.to_vec(),
            },
            point: p.to_vec(),
            visit,
        }
    }

    /// The stage of box `b`, leaving into `next`.
    fn stage(b: &BoxRegion, next: Option<&BoxRegion>) -> Stage {
        Stage {
            inner: b.clone(),
            entry: b.clone(),
            exit: next.map_or(b.clone(), |n| b.intersection(n).unwrap()),
        }
    }

    /// Stages whose visits are not known.
    fn unvisited(list: Vec<Stage>, cycle_start: usize) -> Stages {
        Stages {
            all_visited: list.len(),
            list,
            cycle_start,
        }
    }

    /// A double integrator in the plane under forward Euler, with no hurry.
    fn double_integrator<'a>(init: &'a [f64], input: &'a BoxRegion, dt: f64) -> Chain<'a> {
        Chain {
            init,
            input,
            order: 2,
            dt,
            model: Model::Euler,
            deadline: std::time::Instant::now() + std::time::Duration::from_secs(60),
            budget_share: 0.02,
        }
    }

    /// Fewer than `count` obstacles of the world [-10, 10]^2 (as `free_space`
    /// takes them), each at most `size` wide along an axis.
    fn obstacles_in_world(
        size: i32,
        count: usize,
    ) -> impl Strategy<Value = Vec<(Vec<i32>, Vec<i32>)>> {
        proptest::collection::vec(
            (
                proptest::collection::vec(-9i32..=8, 2),
                proptest::collection::vec(1i32..=size, 2),
            ),
            0..count,
        )
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]

        /// Each stage's steps are all planned, in blocks no longer than the
        /// stage allows, and a stage of three steps or more begins and ends
        /// with a single step (where the corridor passes to the next stage).
        #[test]
        fn blocks_cover_every_step_and_are_single_at_stage_ends(
            counts in prop::collection::vec(0usize..40, 1..8),
            lengths in prop::collection::vec(1usize..9, 9),
        ) {
            let out = blocks(&counts, &lengths);
            for (s, &n) in counts.iter().enumerate() {
                let stage = s + 1;
                let mine: Vec<usize> = out.iter().filter(|b| b.0 == stage).map(|b| b.1).collect();
                prop_assert_eq!(mine.iter().sum::<usize>(), n.max(1));
                prop_assert!(mine.iter().all(|&m| m >= 1 && m <= lengths[stage]));
                prop_assert_eq!(mine[0], 1);
                prop_assert_eq!(*mine.last().unwrap(), 1);
            }
            let stages: Vec<usize> = out.iter().map(|b| b.0).collect();
            prop_assert!(stages.windows(2).all(|w| w[0] <= w[1]));
        }

        /// The block margin's claim, checked sample by sample: from any state
        /// within the bounds at a block's start, under any constant input in
        /// U, the samples inside the block stay within the margin of the
        /// segment between the block's two ends, for both stepping models.
        #[test]
        fn samples_inside_a_block_stay_near_its_chord(
            order in 1usize..=5,
            steps in 1usize..=40,
            dt in 0.005f64..0.1,
            input in -1.0f64..=1.0,
            start in proptest::collection::vec(-1.0f64..=1.0, 5),
            peaks in proptest::collection::vec(0.01f64..5.0, 5),
            zoh in any::<bool>(),
        ) {
            let model = if zoh { Model::Zoh } else { Model::Euler };
            let mut bounds = peaks[..order].to_vec();
            bounds[0] = 0.0;
            if order > 1 {
                bounds[1] = 0.0;
            }
            let block = Block::of(steps, &bounds, 1.0, dt);
            let (A, B) = discretize(order, dt, model);
            // Position and velocity are free; higher derivatives at their bounds' share.
            let mut x = DVector::from_iterator(
                order,
                (0..order).map(|i| if i < 2 { 10.0 * start[i] } else { start[i] * bounds[i] }),
            );
            let mut positions = vec![x[0]];
            for _ in 0..steps {
                x = &A * x + &B * input;
                positions.push(x[0]);
            }
            let (first, last) = (positions[0], positions[steps]);
            for (m, p) in positions.iter().enumerate() {
                let chord = first + (last - first) * m as f64 / steps as f64;
                prop_assert!(
                    (p - chord).abs() <= block.margin + 1e-9 * (1.0 + p.abs()),
                    "order {order}, sample {m} of {steps}: off the chord by {}, margin {}",
                    (p - chord).abs(),
                    block.margin
                );
            }
        }

        /// A grown box contains its seed, keeps the distance from every
        /// obstacle and stays in its limit, and no face can be pushed further.
        #[test]
        fn grown_boxes_are_free_and_maximal(
            obstacles in obstacles_in_world(4, 6),
            seed in proptest::collection::vec(-9i32..=9, 2),
        ) {
            let free = free_space(&obstacles);
            let keep = 0.25;
            let point: Vec<f64> = seed.iter().map(|&v| v as f64 + 0.5).collect();
            let seed = BoxRegion::new(point.clone(), point);
            prop_assume!(free.admits(&seed, &free.workspace, keep));
            let grown = free.grow(seed.clone(), &free.workspace, keep);
            prop_assert!(grown.contains(&seed.lo));
            prop_assert!(free.admits(&grown, &free.workspace, keep));
            for j in 0..2 {
                for up in [true, false] {
                    let mut pushed = grown.clone();
                    if up {
                        pushed.hi[j] += 1e-6;
                    } else {
                        pushed.lo[j] -= 1e-6;
                    }
                    prop_assert!(
                        !free.admits(&pushed, &free.workspace, keep),
                        "axis {j} ({}) could grow further: {grown:?}",
                        if up { "up" } else { "down" }
                    );
                }
            }
        }

        /// Between two free boxes grown from points (the second from a point
        /// of the first, its axes in the other order), every bridge keeps the
        /// distance from every obstacle, holds the two boxes' meeting, and is
        /// held by neither box nor another bridge.
        #[test]
        fn bridges_are_free_hold_the_meeting_and_each_adds_room(
            obstacles in obstacles_in_world(6, 8),
            seed in proptest::collection::vec(-9i32..=9, 2),
            along in 0.0f64..1.0,
            across in 0.0f64..1.0,
        ) {
            let free = free_space(&obstacles);
            let (keep, margin) = (0.25, 0.1);
            let point: Vec<f64> = seed.iter().map(|&v| v as f64 + 0.5).collect();
            let at = |p: &[f64]| BoxRegion::new(p.to_vec(), p.to_vec());
            prop_assume!(free.admits(&at(&point), &free.workspace, keep));
            let before = free.grow(at(&point), &free.workspace, keep);
            let inside: Vec<f64> = [along, across]
                .iter()
                .enumerate()
                .map(|(j, t)| before.lo[j] + t * (before.hi[j] - before.lo[j]))
                .collect();
            let next = free.grow_along(at(&inside), &free.workspace, keep, &[1, 0]);
            let meeting = before.intersection(&next).expect("both hold the point");
            let found = bridges(&before, &next, &next, &free, keep, margin);
            prop_assert!(found.len() <= MAX_BRIDGES);
            for (i, b) in found.iter().enumerate() {
                prop_assert!(free.admits(b, &free.workspace, margin / 2.0), "{b:?}");
                prop_assert!(b.holds(&meeting), "{b:?} misses {meeting:?}");
                prop_assert!(!before.holds(b) && !next.holds(b), "{b:?}");
                for (k, c) in found.iter().enumerate() {
                    prop_assert!(k == i || !c.holds(b), "{c:?} holds {b:?}");
                }
            }
        }

        /// Along a chain of free boxes, each grown from a point of the one
        /// before with its axes in turn, every box regrown is free, holds
        /// the start where the first did, meets its neighbours, and the
        /// corners' polyline through them is no longer; pinned boxes stay.
        #[test]
        fn regrown_boxes_are_free_meet_and_never_lengthen_the_polyline(
            obstacles in obstacles_in_world(6, 8),
            seed in proptest::collection::vec(-9i32..=9, 2),
            walk in proptest::collection::vec((0.0f64..1.0, 0.0f64..1.0, proptest::bool::ANY), 2..7),
        ) {
            let free = free_space(&obstacles);
            let (keep, margin) = (5e-4, 1e-3);
            let start: Vec<f64> = seed.iter().map(|&v| v as f64 + 0.5).collect();
            let at = |p: &[f64]| BoxRegion::new(p.to_vec(), p.to_vec());
            prop_assume!(free.admits(&at(&start), &free.workspace, keep));
            let grown_box = |inner: BoxRegion, pinned: bool| GrownBox {
                arrival: inner.clone(),
                inner,
                pinned,
                regions: vec![],
            };
            let mut kept = vec![grown_box(at(&start), true)];
            let mut inner = free.grow(at(&start), &free.workspace, keep);
            for (k, &(along, across, pinned)) in walk.iter().enumerate() {
                let point: Vec<f64> = [along, across]
                    .iter()
                    .enumerate()
                    .map(|(j, t)| inner.lo[j] + t * (inner.hi[j] - inner.lo[j]))
                    .collect();
                let axes = if k % 2 == 0 { [1, 0] } else { [0, 1] };
                let next = free.grow_along(at(&point), &free.workspace, keep, &axes);
                kept.push(grown_box(inner, pinned && k > 0));
                inner = next;
            }
            kept.push(grown_box(inner, true));
            let cycle_start = kept.len() - 2;
            kept[cycle_start].pinned = true;
            let polyline = |kept: &[GrownBox]| {
                let exits: Option<Vec<BoxRegion>> = std::iter::once(Some(at(&start)))
                    .chain((1..kept.len()).map(|i| kept_exit(kept, i)))
                    .collect();
                let corners = corner_polyline(&exits?, Some(cycle_start), &|_| 1.0)?;
                Some(corners.windows(2).map(|w| max_axis_distance(&w[0], &w[1])).sum::<f64>())
            };
            let before: Vec<BoxRegion> = kept.iter().map(|b| b.inner.clone()).collect();
            let length = polyline(&kept);
            prop_assume!(length.is_some());
            let length = length.expect("assumed");
            // Every leg counted alike, as `polyline` measures them.
            let all_visited = kept.len() + 1;
            reshape_along_corners(&mut kept, cycle_start, all_visited, &start, &free, keep, margin);
            prop_assert!(kept[1].inner.contains(&start));
            for (i, b) in kept.iter().enumerate() {
                prop_assert!(b.pinned || free.admits(&b.inner, &free.workspace, margin / 2.0), "{b:?}");
                prop_assert!(!b.pinned || b.inner == before[i], "pinned box {i} changed");
                prop_assert_eq!(&b.arrival, &b.inner);
                prop_assert!(kept_exit(&kept, i).is_some(), "box {i} misses the next");
            }
            let reshaped = polyline(&kept).expect("the exits still meet");
            prop_assert!(reshaped <= length + 1e-6, "{reshaped} > {length}");
        }

        /// Carving keeps a part of the box that is clear of every obstacle
        /// grown by the distance, or says there is none.
        #[test]
        fn carved_boxes_keep_their_distance(
            obstacles in proptest::collection::vec(
                (proptest::collection::vec(-5i32..=4, 2), proptest::collection::vec(1i32..=3, 2)),
                0..5,
            ),
        ) {
            let free = free_space(&obstacles);
            let start = boxed(&[-6.0, -6.0], &[6.0, 6.0]);
            if let Some(carved) = free.carve(start.clone(), 0.5) {
                prop_assert!(free.admits(&carved, &start, 0.5), "{carved:?}");
            }
        }
    }

    #[test]
    fn a_narrow_stage_shortens_only_its_own_blocks_and_every_sample_stays_in_the_corridor() {
        // A double integrator from rest at (0, 0) to the box [4, 5] x [-1, 1]
        // and back, through a slot 0.02 wide at y in [0.49, 0.51] between
        // x = 1 and x = 3: the slot's stage must hold short blocks, the
        // open boxes on either side long ones.
        let left = boxed(&[-1.0, -1.0], &[1.0, 1.0]);
        let slot = boxed(&[1.0, 0.49], &[3.0, 0.51]);
        let right = boxed(&[3.0, -1.0], &[6.0, 1.0]);
        let goal = boxed(&[4.0, -1.0], &[5.0, 1.0]);
        let start = boxed(&[0.0, 0.0], &[0.0, 0.0]);
        let stages = vec![
            stage(&start, Some(&left)),
            stage(&left, Some(&slot)),
            stage(&slot, Some(&right)),
            stage(&right, Some(&goal)),
            stage(&goal, Some(&right)),
            stage(&right, Some(&slot)),
            stage(&slot, Some(&left)),
            stage(&left, Some(&slot)),
            stage(&slot, Some(&right)),
            stage(&right, Some(&goal)),
            stage(&goal, None),
        ];
        let (input, init) = (boxed(&[-0.95, -0.95], &[0.95, 0.95]), [0.0; 4]);
        let chain = double_integrator(&init, &input, 0.02);
        let corners: Vec<Vec<f64>> = vec![vec![0.0, 0.0], vec![4.0, 0.5]];
        let blocking = choose_blocking(&stages, &corners, &[400.0; 10], &[400.0; 10], 0.95, &chain);
        assert!(
            blocking.lengths[2] < blocking.lengths[1],
            "{:?}",
            blocking.lengths
        );
        assert!(blocking.lengths[1] > 1 && blocking.lengths[3] > 1);
        let Found { prefix, cycle, .. } =
            corridor_reference(&unvisited(stages, 4), &chain).expect("a motion");
        let corridor = [&left, &slot, &right];
        for x in prefix.states.iter().chain(&cycle.states) {
            assert!(
                corridor.iter().any(|b| b.contains(&x[..2])),
                "{x:?} left the corridor"
            );
        }
        assert!(cycle.states.iter().any(|x| goal.contains(&x[..2])));
    }

    /// From the start's cell through a taller cell to a goal's cell: the
    /// grown boxes of the two ends meet under the obstacles above them, so
    /// dropping leaves out the stages between; kept, every cell has one.
    #[test]
    fn a_first_order_chain_keeps_the_stage_its_neighbours_meet_around() {
        let free = free_space(&[(vec![0, 1], vec![1, 2]), (vec![2, 1], vec![1, 2])]);
        let corridor = Corridor {
            cells: vec![
                point_cell(&[0.5, 0.5], false),
                cell(&[0.0, 0.0], &[1.0, 1.0], false),
                cell(&[1.0, 0.0], &[2.0, 2.0], false),
                cell(&[2.0, 0.0], &[3.0, 1.0], true),
            ],
            cycle_start: 3,
        };
        let with = |dropping| free_stages(&corridor, &free, dropping, Reshaping::AsGrown);
        let (dropped, kept) = (
            with(Dropping::WhereNeighboursMeet),
            with(Dropping::KeepEvery),
        );
        assert_eq!(kept.list.len(), corridor.cells.len(), "{kept:?}");
        assert!(dropped.list.len() < kept.list.len(), "{dropped:?}");
        // Every stage still leaves into the next.
        for s in kept.list.windows(2) {
            assert!(s[0].exit.intersection(&s[1].inner).is_some(), "{kept:?}");
        }
    }

    /// The stages, grown in `free`, of a corridor from rest at the origin to
    /// the goal [4, 5] x [-1, 1] of an empty workspace, again and again (the
    /// cycle is the goal's cell).
    fn stages_to_the_goal(free: &FreeSpace) -> Stages {
        let corridor = Corridor {
            cells: vec![
                point_cell(&[0.0, 0.0], true),
                cell(&[-10.0, -1.0], &[4.0, 1.0], false),
                cell(&[4.0, -1.0], &[5.0, 1.0], true),
                cell(&[4.0, -1.0], &[5.0, 1.0], true),
            ],
            cycle_start: 2,
        };
        free_stages(
            &corridor,
            free,
            Dropping::WhereNeighboursMeet,
            Reshaping::AsGrown,
        )
    }

    #[test]
    fn a_visit_is_made_at_speed_and_the_run_brakes_beyond_the_goal() {
        let goal = boxed(&[4.0, -1.0], &[5.0, 1.0]);
        let mut free = free_space(&[]);
        free.regions.push(goal.clone());
        let grown = stages_to_the_goal(&free);
        let visit = grown.cycle_start;
        assert_eq!(grown.all_visited, visit, "{grown:?}");
        // Arrival in the goal, the rest of the stage free to run on.
        assert!(goal.holds(&grown.list[visit - 1].exit), "{grown:?}");
        assert!(goal.holds(&grown.list[visit].entry), "{grown:?}");
        assert!(
            grown.list[visit].inner.hi[0] > goal.hi[0] + 1.0,
            "{grown:?}"
        );
        let (input, init) = (boxed(&[-0.95, -0.95], &[0.95, 0.95]), [0.0; 4]);
        let chain = double_integrator(&init, &input, 0.02);
        let found = corridor_reference(&grown, &chain).expect("a motion");
        // Stopping at the goal's near face takes 2 sqrt(4 / 0.95) = 4.10 s;
        // with room to brake beyond it the run gets there sooner.
        let seconds = first_sample_in(&found, &goal) as f64 * chain.dt;
        assert!(seconds < 3.8, "first visit at {seconds} s");
        assert!(found.cycle.states.iter().any(|x| goal.contains(&x[..2])));
    }

    #[test]
    fn a_region_the_arrival_cannot_be_kept_in_is_not_counted_visited() {
        // The strip [4.4, 4.6] x [-5, 5] holds the goal's centre, but the
        // goal's box cannot be kept inside the strip, so an arrival may miss
        // it and the first cycle is not known to end there.
        let goal = boxed(&[4.0, -1.0], &[5.0, 1.0]);
        let strip = boxed(&[4.4, -5.0], &[4.6, 5.0]);
        let mut free = free_space(&[]);
        free.regions = vec![goal, strip];
        let grown = stages_to_the_goal(&free);
        assert_eq!(grown.all_visited, grown.list.len(), "{grown:?}");
        // With the goal alone, its visit ends the first cycle.
        free.regions.truncate(1);
        let alone = stages_to_the_goal(&free);
        assert_eq!(alone.all_visited, alone.cycle_start, "{alone:?}");
    }

    /// The stages grown into `free` through `corridor`, margin 1e-3 and no
    /// clearance asked for, every crossing reading nothing new.
    fn free_stages(
        corridor: &Corridor,
        free: &FreeSpace,
        dropping: Dropping,
        reshaping: Reshaping,
    ) -> Stages {
        stages(
            corridor,
            1e-3,
            0.0,
            &|_, _| true,
            Some(free),
            dropping,
            reshaping,
        )
    }

    /// The first sample of `found` in `goal` (a 2-D box).
    fn first_sample_in(found: &Found, goal: &BoxRegion) -> usize {
        found
            .prefix
            .states
            .iter()
            .chain(&found.cycle.states)
            .position(|x| goal.contains(&x[..2]))
            .expect("the goal is visited")
    }

    /// When the motion `chain` finds through `stages` first samples `goal`
    /// (a 2-D box), in seconds.
    fn arrival_at(stages: &Stages, chain: &Chain, goal: &BoxRegion) -> f64 {
        let found = corridor_reference(stages, chain).expect("a motion");
        first_sample_in(&found, goal) as f64 * chain.dt
    }

    /// A top strip [-10, 10] x [9, 10] turning down a right column
    /// [9, 10] x [-10, 10] to the goal [9, 10] x [-10, -9], again and
    /// again; the obstacles [-10, 9] x [-10, 5] and [-10, 6] x [5, 9] leave
    /// the pocket [6, 9] x [5, 9] by the corner. The stages as `dropping`
    /// says, and the free space.
    fn corner_world(dropping: Dropping) -> (Stages, FreeSpace) {
        let mut free = free_space(&[(vec![-10, -10], vec![19, 15]), (vec![-10, 5], vec![16, 4])]);
        free.regions.push(boxed(&[9.0, -10.0], &[10.0, -9.0]));
        let corridor = Corridor {
            cells: vec![
                point_cell(&[-8.0, 9.5], true),
                cell(&[-10.0, 9.0], &[10.0, 10.0], false),
                cell(&[9.0, -9.0], &[10.0, 9.0], false),
                cell(&[9.0, -10.0], &[10.0, -9.0], true),
                cell(&[9.0, -10.0], &[10.0, -9.0], true),
            ],
            cycle_start: 3,
        };
        let grown = free_stages(&corridor, &free, dropping, Reshaping::AsGrown);
        (grown, free)
    }

    #[test]
    fn bridges_hold_the_corner_and_reach_past_both_stages() {
        let (plain, free) = corner_world(Dropping::WhereNeighboursMeet);
        let (bridged, _) = corner_world(Dropping::BridgingCorners);
        let [_, strip, column, ..] = &plain.list[..] else {
            panic!("{plain:?}");
        };
        let found = bridges(
            &strip.inner,
            &column.inner,
            &column.inner,
            &free,
            5e-4,
            1e-3,
        );
        let meeting = strip.inner.intersection(&column.inner).expect("they meet");
        assert!(!found.is_empty());
        for b in &found {
            assert!(b.holds(&meeting), "{b:?}");
            assert!(free.admits(b, &free.workspace, 1e-3 / 2.0), "{b:?}");
            assert!(!strip.inner.holds(b) && !column.inner.holds(b), "{b:?}");
        }
        // The pocket is the bridge.
        let pocket = boxed(&[6.01, 5.01], &[9.99, 9.99]);
        assert!(found.iter().any(|b| b.holds(&pocket)), "{found:?}");
        // It is a stage between the strip and the column; nothing else changes.
        let mut expected = plain.list.clone();
        let inner = found[0].clone();
        expected[1].exit = strip.inner.intersection(&inner).expect("they meet");
        expected.insert(
            2,
            Stage {
                entry: inner.clone(),
                exit: inner.intersection(&column.inner).expect("they meet"),
                inner,
            },
        );
        assert_eq!(bridged.list, expected);
        assert_eq!(
            (bridged.cycle_start, bridged.all_visited),
            (plain.cycle_start + 1, plain.all_visited + 1)
        );
        // Through the pocket the chain turns the corner sooner.
        let (input, init) = (boxed(&[-0.95, -0.95], &[0.95, 0.95]), [-8.0, 9.5, 0.0, 0.0]);
        let chain = double_integrator(&init, &input, 0.05);
        let arrival = |grown: &Stages| arrival_at(grown, &chain, &free.regions[0]);
        let (square, cut) = (arrival(&plain), arrival(&bridged));
        assert!(cut < square - 0.5, "bridged {cut} s, square {square} s");
    }

    /// A start beside a block, above a pocket under it, and a floor to a
    /// goal at its far end: the start's box grows up the wall (x first, and
    /// the block stops x), so the chain would first go down the wall.
    fn wall_world(reshaping: Reshaping) -> (Stages, FreeSpace) {
        // The block above the pocket, and the one beside the pocket whose
        // top is the floor's ceiling.
        let mut free = free_space(&[(vec![6, -5], vec![3, 13]), (vec![2, -9], vec![4, 17])]);
        free.regions.push(boxed(&[-10.0, -10.0], &[-9.0, -9.0]));
        let corridor = Corridor {
            cells: vec![
                point_cell(&[9.5, -7.0], true),
                cell(&[9.0, -5.0], &[10.0, 8.0], false),
                cell(&[-10.0, -10.0], &[10.0, -9.0], false),
                cell(&[-10.0, -10.0], &[-9.0, -9.0], true),
                cell(&[-10.0, -10.0], &[-9.0, -9.0], true),
            ],
            cycle_start: 3,
        };
        let grown = free_stages(&corridor, &free, Dropping::KeepEvery, reshaping);
        (grown, free)
    }

    #[test]
    fn a_box_regrown_around_its_leg_lets_a_first_order_chain_cross_at_once() {
        let (grown, free) = wall_world(Reshaping::AsGrown);
        let (reshaped, _) = wall_world(Reshaping::AlongCorners);
        let wall = &grown.list[1].inner;
        assert!(
            wall.lo[0] >= 9.0 && wall.lo[1] < -9.5 && wall.hi[1] > 7.0,
            "{wall:?}"
        );
        // The start's box is the pocket and the wall's foot: it still holds
        // the start, is free, and meets the floor across the pocket.
        let pocket = &reshaped.list[1].inner;
        assert!(pocket.contains(&[9.5, -7.0]), "{pocket:?}");
        assert!(pocket.lo[0] < 6.01 && pocket.hi[1] < -4.99, "{pocket:?}");
        assert!(free.admits(pocket, &free.workspace, 1e-3 / 2.0));
        let floor = &reshaped.list[2].inner;
        assert!(
            reshaped.list[1].exit.lo[0] < 6.01,
            "{:?}",
            reshaped.list[1].exit
        );
        assert_eq!(reshaped.list[1].exit, pocket.intersection(floor).unwrap());
        // Nothing else changes.
        assert_eq!(reshaped.list.len(), grown.list.len());
        for k in [0, 2, 3] {
            assert_eq!(reshaped.list[k].inner, grown.list[k].inner, "stage {k}");
        }
        // Down the wall and along the floor, against across from the start.
        let (input, init) = (boxed(&[-1.0, -1.0], &[1.0, 1.0]), [9.5, -7.0]);
        let chain = Chain {
            order: 1,
            ..double_integrator(&init, &input, 0.05)
        };
        let arrival = |stages: &Stages| arrival_at(stages, &chain, &free.regions[0]);
        let (square, across) = (arrival(&grown), arrival(&reshaped));
        // 9.5 - -9 = 18.5 s along x at full speed (and a step to round it);
        // down the wall first, 1.6 s more here.
        assert!(across < 18.6, "reshaped {across} s");
        assert!(square > across + 1.0, "as grown {square} s");
    }

    /// At full speed, each leg's end is rounded up where the polyline has
    /// come so far, a step after the last end at least: the legs add up to
    /// the whole polyline's steps rounded up once, and a leg of no length
    /// still takes a step.
    #[test]
    fn full_speed_steps_round_the_polyline_once_not_every_leg() {
        let open = boxed(&[-10.0, -10.0], &[10.0, 10.0]);
        let stages = vec![stage(&open, Some(&open)); 5];
        // Legs of 2.5, 2.5, 0, 2.5 steps at bound 0.5 and dt 0.1 (0.05 per step).
        let corners: Vec<Vec<f64>> = [0.0, 0.125, 0.25, 0.25, 0.375]
            .iter()
            .map(|&x| vec![x, -0.5 * x])
            .collect();
        let steps = full_speed_steps(&stages, &corners, 0.5, 0.1);
        assert_eq!(steps, vec![3.0, 2.0, 1.0, 2.0]);
        // Leg by leg, the same legs take 3 + 3 + 1 + 3.
        let chain = double_integrator(&[0.0; 2], &open, 0.1);
        let first = Chain { order: 1, ..chain };
        let leg_by_leg: f64 = corners
            .windows(2)
            .map(|w| match max_axis_distance(&w[0], &w[1]) {
                0.0 => 1.0,
                l => rest_to_rest_steps(l, 0.5, &first),
            })
            .sum();
        assert_eq!(leg_by_leg, 10.0);
    }

    /// A first-order chain's first motion, with no time to improve it,
    /// rounds its time once along the corridor, not once per leg: three
    /// legs of 1 at speed 1 and dt 0.3 (3.33 steps each) reach the goal
    /// after 10 steps (11 with each leg rounded alone).
    #[test]
    fn a_first_order_motion_rounds_its_time_once_along_the_corridor() {
        let b = |lo: f64, hi: f64| boxed(&[lo, -1.0], &[hi, 1.0]);
        let start = boxed(&[0.0, 0.0], &[0.0, 0.0]);
        let boxes = [
            start,
            b(-1.0, 1.5),
            b(1.0, 2.5),
            b(2.0, 3.5),
            b(3.0, 3.5),
            b(3.0, 3.5),
        ];
        let list: Vec<Stage> = (0..boxes.len())
            .map(|i| stage(&boxes[i], boxes.get(i + 1)))
            .collect();
        let input = boxed(&[-1.0, -1.0], &[1.0, 1.0]);
        let chain = Chain {
            order: 1,
            deadline: std::time::Instant::now(),
            budget_share: 0.0,
            ..double_integrator(&[0.0, 0.0], &input, 0.3)
        };
        let Found { prefix, cycle, .. } =
            corridor_reference(&unvisited(list, 4), &chain).expect("a motion");
        let arrival = prefix
            .states
            .iter()
            .chain(&cycle.states)
            .position(|x| x[0] >= 3.0 - 1e-9)
            .expect("the goal is reached");
        assert_eq!(arrival, 10);
    }

    /// After the bisection, the stage whose inputs use the least of U is
    /// trimmed first, whatever its place (it is the likeliest to solve).
    #[test]
    fn the_stage_using_the_least_of_the_input_is_trimmed_first() {
        for least in 0..3 {
            let solved = std::cell::RefCell::new(Vec::<Vec<usize>>::new());
            let usage: Vec<f64> = (0..3).map(|s| if s == least { 0.2 } else { 1.0 }).collect();
            let feasible = |c: &[usize], _: usize| {
                solved.borrow_mut().push(c.to_vec());
                (c[0] >= 10 && c[1] >= 30 && c[2] >= 5).then(|| usage.clone())
            };
            let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
            fastest_counts(&[vec![100.0; 3]], 3, 0, false, deadline, 1, &feasible).unwrap();
            // The bisection scales the equal weights together: its counts
            // are all equal, and a trim changes one stage of them.
            let calls = solved.borrow();
            let first_trim = calls
                .iter()
                .position(|c| c.iter().any(|&n| n != c[0]))
                .expect("stages are trimmed");
            let bisected = calls[..first_trim]
                .iter()
                .rfind(|c| c[0] >= 30)
                .expect("the bisection found counts");
            let changed: Vec<usize> = (0..3)
                .filter(|&s| calls[first_trim][s] != bisected[s])
                .collect();
            assert_eq!(changed, vec![least], "{:?}", calls[first_trim]);
        }
    }

    /// Past the deadline, the late stages still take the bisection steps
    /// they are owed, the early ones none; and where the first candidate's
    /// weights find no motion at a scale, the next one's are tried at the
    /// same scale before a larger one.
    #[test]
    fn late_stages_are_bisected_past_the_deadline_and_candidates_tried_in_turn() {
        let solved = std::cell::RefCell::new(Vec::<Vec<usize>>::new());
        // Stage 0 early, stages 1 and 2 late; the late ones need 20 steps
        // together at least.
        let feasible = |c: &[usize], _: usize| {
            solved.borrow_mut().push(c.to_vec());
            (c[0] >= 10 && c[1] + c[2] >= 20).then(|| vec![0.5; 3])
        };
        let past = std::time::Instant::now();
        for owed in [0, 3] {
            solved.borrow_mut().clear();
            let (counts, _) =
                fastest_counts(&[vec![100.0; 3]], 1, owed, false, past, 1, &feasible).unwrap();
            assert_eq!(counts[0], 100, "the early stage is left: {counts:?}");
            // Three steps halve the scale until the counts fail: 50 + 50,
            // 25 + 25, 13 + 13 solve.
            let late = if owed == 0 { 200 } else { 26 };
            assert_eq!(counts[1] + counts[2], late, "{counts:?}");
            assert_eq!(solved.borrow().len(), 1 + owed, "{:?}", solved.borrow());
        }
        // Slack late weights that fail at scale 1, then spare ones that solve.
        solved.borrow_mut().clear();
        let candidates = [vec![100.0, 5.0, 5.0], vec![100.0, 100.0, 100.0]];
        let (counts, _) = fastest_counts(&candidates, 1, 0, false, past, 1, &feasible).unwrap();
        assert_eq!(counts, vec![100, 100, 100]);
        assert_eq!(
            *solved.borrow(),
            vec![vec![100, 5, 5], vec![100, 100, 100]],
            "the spare weights at scale 1 come before the slack ones at 1.5"
        );
    }

    /// Where no stage can be cut alone, one is cut while its early
    /// neighbour takes half of it back: here stage 1 is worth three of
    /// stage 0, so the first cycle shortens.
    #[test]
    fn a_stage_is_cut_while_its_neighbour_takes_half_of_it() {
        let feasible =
            |c: &[usize], _: usize| (c[0] >= 40 && c[0] + 3 * c[1] >= 400).then(|| vec![0.5; 3]);
        let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
        let early = |exchange: bool| {
            let (counts, _) =
                fastest_counts(&[vec![100.0; 3]], 2, 0, exchange, deadline, 1, &feasible).unwrap();
            assert!(feasible(&counts, 0).is_some(), "{counts:?}");
            counts[0] + counts[1]
        };
        let (alone, exchanged) = (early(false), early(true));
        assert_eq!(alone, 200, "no stage can be cut alone");
        // The least first cycle is 40 + 120; the cuts keep a fifth or a
        // tenth of a stage, so they end within one such cut of it.
        assert!((160..=175).contains(&exchanged), "{exchanged}");
    }

    /// The early stages are shortened first and the late ones after, each
    /// as far as it solves, and no counts are solved twice (an empty part's
    /// bisection once solved the same counts at every step, 7 programs of
    /// a 150 ms budget lost).
    #[test]
    fn the_search_shortens_early_then_late_stages_and_solves_nothing_twice() {
        let solved = std::cell::RefCell::new(Vec::<Vec<usize>>::new());
        let feasible = |c: &[usize], _: usize| {
            solved.borrow_mut().push(c.to_vec());
            (c[0] >= 10 && c[1] >= 30 && c[2] >= 5).then(|| vec![0.5; 3])
        };
        let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
        for late in [0, 2, 3] {
            solved.borrow_mut().clear();
            let (counts, level) =
                fastest_counts(&[vec![100.0; 3]], late, 0, false, deadline, 1, &feasible).unwrap();
            assert_eq!(level, 0);
            assert!(
                (10..=11).contains(&counts[0])
                    && (30..=32).contains(&counts[1])
                    && (5..=6).contains(&counts[2]),
                "late {late}: {counts:?}"
            );
            let mut calls = solved.borrow().clone();
            let all = calls.len();
            calls.sort();
            calls.dedup();
            assert_eq!(calls.len(), all, "late {late}: counts solved twice");
        }
    }

    #[test]
    fn the_program_closes_the_cycle_and_keeps_every_sample_in_its_stage() {
        // A double integrator from rest at (0, 0) through the box
        // [4, 5] x [-1, 1] and back round the free square.
        let square = boxed(&[-1.0, -1.0], &[6.0, 1.0]);
        let goal = boxed(&[4.0, -1.0], &[5.0, 1.0]);
        let start = boxed(&[0.0, 0.0], &[0.0, 0.0]);
        let stages = vec![
            stage(&start, Some(&square)),
            stage(&square, Some(&goal)),
            stage(&goal, Some(&square)),
            stage(&square, Some(&goal)),
            stage(&goal, None),
        ];
        let (input, init) = (boxed(&[-0.95, -0.95], &[0.95, 0.95]), [0.0; 4]);
        let chain = double_integrator(&init, &input, 0.05);
        let found = corridor_reference(&unvisited(stages, 2), &chain).expect("a motion");
        let (prefix, cycle) = (&found.prefix, &found.cycle);
        let states: Vec<&Vec<f64>> = prefix.states.iter().chain(&cycle.states).collect();
        assert!(states.iter().all(|x| square.contains(&x[..2])));
        assert!(prefix
            .inputs
            .iter()
            .chain(&cycle.inputs)
            .all(|u| input.contains(u)));
        // The last cycle input brings the state back to the cycle's first.
        let (A, B) = discretize(2, 0.05, Model::Euler);
        let last = cycle.states.last().unwrap();
        let u = cycle.inputs.last().unwrap();
        for j in 0..2 {
            let x = DVector::from_vec(vec![last[j], last[2 + j]]);
            let next = &A * x + &B * u[j];
            let first = &cycle.states[0];
            assert!((next[0] - first[j]).abs() < 1e-6 && (next[1] - first[2 + j]).abs() < 1e-6);
        }
        // Faster than stopping: a rest-to-rest move to x = 4 alone takes
        // 2 sqrt(4 / 0.95) s.
        let reached = first_sample_in(&found, &goal);
        assert!(
            (reached as f64) * 0.05 < 2.0 * (4.0f64 / 0.95).sqrt(),
            "{reached}"
        );
    }

    /// From the origin along a strip to a goal at its far end and back
    /// through the strip: the square (the strip), the goal, the stages.
    fn shuttle() -> (BoxRegion, BoxRegion, Stages) {
        let square = boxed(&[-1.0, -1.0], &[6.0, 1.0]);
        let goal = boxed(&[4.0, -1.0], &[5.0, 1.0]);
        let start = boxed(&[0.0, 0.0], &[0.0, 0.0]);
        let corridor = Stages {
            list: vec![
                stage(&start, Some(&square)),
                stage(&square, Some(&goal)),
                stage(&goal, Some(&square)),
                stage(&square, Some(&goal)),
                stage(&goal, None),
            ],
            cycle_start: 2,
            all_visited: 3,
        };
        (square, goal, corridor)
    }

    /// The cycle searched again on its own begins at the first pass's first
    /// state and closes back on it, keeps its samples and inputs in the
    /// stages' boxes and U, passes through the goal, and is no longer than
    /// the first pass, whose stages after the visit began with time to
    /// spare.
    #[test]
    fn the_cycle_searched_on_its_own_closes_on_the_first_pass_state() {
        let (square, goal, corridor) = shuttle();
        let (input, init) = (boxed(&[-0.95, -0.95], &[0.95, 0.95]), [0.0; 4]);
        let chain = double_integrator(&init, &input, 0.05);
        let first = corridor_reference(&corridor, &chain).expect("a motion");
        let first_pass = first.cycle;
        let from = first_pass.states[0].clone();
        let again = Chain {
            init: &from,
            ..double_integrator(&init, &input, 0.05)
        };
        let cycle = periodic_cycle(&corridor, &again, &first.steps).expect("a cycle");
        assert_eq!(cycle.states[0], from);
        assert!(cycle.states.iter().all(|x| square.contains(&x[..2])));
        assert!(cycle.inputs.iter().all(|u| input.contains(u)));
        assert!(cycle.states.iter().any(|x| goal.contains(&x[..2])));
        let (A, B) = discretize(2, 0.05, Model::Euler);
        let after = run_from(&from, &cycle.inputs, &A, &B);
        let gap = after
            .last()
            .unwrap()
            .iter()
            .zip(&from)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(gap < 1e-6, "{gap}");
        assert!(
            cycle.states.len() <= first_pass.states.len(),
            "{} against {}",
            cycle.states.len(),
            first_pass.states.len()
        );
    }

    /// A motion continued from one of its samples starts from the state
    /// there: every row of the rest follows from the one before under the
    /// stepping model, samples stay in the stages' boxes and inputs in U,
    /// the cycle closes and passes through the goal, and the goal is first
    /// seen no later than on the motion continued. From a sample of the
    /// prefix, and from the cycle's first sample: its first pass is
    /// finished before the cycle begins again.
    #[test]
    fn a_motion_continued_from_its_sample_starts_there_and_closes_its_cycle() {
        let (square, goal, corridor) = shuttle();
        let (input, init) = (boxed(&[-0.95, -0.95], &[0.95, 0.95]), [0.0; 4]);
        let chain = double_integrator(&init, &input, 0.05);
        let first = corridor_reference(&corridor, &chain).expect("a motion");
        let split = first.prefix.states.len();
        let states: Vec<Vec<f64>> = first
            .prefix
            .states
            .iter()
            .chain(&first.cycle.states)
            .cloned()
            .collect();
        let seen = |states: &[&Vec<f64>]| states.iter().position(|x| goal.contains(&x[..2]));
        let (A, B) = discretize(2, 0.05, Model::Euler);
        for at in [split / 2, split] {
            let from = states[at].clone();
            let again = Chain {
                init: &from,
                ..double_integrator(&init, &input, 0.05)
            };
            let (own, found) = continuation(&corridor, &first.steps, first.held, at, &again)
                .expect("a continuation");
            assert_eq!(own.list.len(), found.steps.len() + 1);
            let planned: Vec<&Vec<f64>> = found
                .prefix
                .states
                .iter()
                .chain(&found.cycle.states)
                .collect();
            let inputs: Vec<Vec<f64>> = found
                .prefix
                .inputs
                .iter()
                .chain(&found.cycle.inputs)
                .cloned()
                .collect();
            assert_eq!(planned[0], &from);
            let after = run_from(&from, &inputs, &A, &B);
            let gap = |a: &[f64], b: &[f64]| {
                a.iter()
                    .zip(b)
                    .map(|(x, y)| (x - y).abs())
                    .fold(0.0, f64::max)
            };
            for (x, y) in after.iter().zip(&planned) {
                assert!(gap(x, y) < 1e-9);
            }
            let closing = gap(after.last().unwrap(), &found.cycle.states[0]);
            assert!(closing < 1e-6, "{closing}");
            assert!(planned.iter().all(|x| square.contains(&x[..2])));
            assert!(inputs.iter().all(|u| input.contains(u)));
            assert!(found.cycle.states.iter().any(|x| goal.contains(&x[..2])));
            let before: Vec<&Vec<f64>> = states[at..].iter().collect();
            assert!(seen(&planned).unwrap() <= seen(&before).unwrap());
        }
        // Nothing is continued from the start, nor from the stage whose
        // arrival completes the visits on.
        let from = states[0].clone();
        let again = Chain {
            init: &from,
            ..double_integrator(&init, &input, 0.05)
        };
        assert!(continuation(&corridor, &first.steps, first.held, 0, &again).is_none());
        let visited = split + first.steps[1];
        assert!(continuation(&corridor, &first.steps, first.held, visited, &again).is_none());
        let past: usize = first.steps.iter().sum::<usize>() + 1;
        assert!(continuation(&corridor, &first.steps, first.held, past, &again).is_none());
    }
}
