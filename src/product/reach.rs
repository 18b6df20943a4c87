//! Reach-or-recur formulas on the reach-mode decomposition.

use std::collections::{HashMap, VecDeque};

use super::route::{
    clamped, leg, leg_length, nearest_neighbour, placed_exactly, shortest_open_path,
    touching_open_path, two_opt, Crossing, Station, EXACT_PATH_POINTS,
};
use super::stopping::{best_orders, Stops};
use super::{DecideOptions, DecisionStats, ReachTask, Realizability, Refutation, Witness};
use crate::abstraction::{
    decompose, uncovered_point, AbstractionError, Cell, CellComplex, DecomposeOptions, Mode,
};
use crate::geometry::BoxRegion;

/// A box world as the reach decision sees it.
pub(super) struct BoxWorld<'a> {
    pub workspace: &'a BoxRegion,
    pub regions: &'a [(String, BoxRegion)],
    pub obstacles: &'a [(String, BoxRegion)],
    pub start: &'a [f64],
    /// How the witness's tour is measured while it is ordered.
    pub tour: TourMeasure,
    /// The chain's order, for ranking other orders of the visits by what
    /// stopping costs it.
    pub chain_order: usize,
}

/// How the legs of the witness's open path through its recurring visits
/// are measured while it is ordered, and how its visits are placed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum TourMeasure {
    /// Each leg to the point it ends at, where the next leg starts, and the
    /// visits placed in turn or all at once by a linear program: the path
    /// as it is run, the time of a first-order chain at full speed.
    AsRun,
    /// Each leg to its visit's nearest point, and the visits placed in
    /// turn. Optimistic towards large goals, but kept for chains of order
    /// two or more: measured as run, the tours of scale-order's s3 worlds
    /// took shortcuts that turned back on themselves, and orders 8 to 12
    /// saw every goal 5 to 13 s later (r11-s3: 29.6 against 42.8 s;
    /// orders 2 and 3 of the fresh instances: no change, 1.004 and 0.997).
    ToNearest,
}

/// Decides a reach-or-recur task; `proof_may_be_stamped` says whether a
/// realizable answer will stand (start at rest, 0 inside U), so that the
/// moment of its proof may be recorded in `stats`.
pub(super) fn decide(
    world: &BoxWorld,
    task: &ReachTask,
    options: &DecideOptions,
    proof_may_be_stamped: bool,
    stats: &mut DecisionStats,
) -> Result<Realizability, AbstractionError> {
    let BoxWorld {
        workspace,
        regions,
        obstacles,
        start,
        tour,
        chain_order,
    } = *world;
    // Positions by name: linear scans per goal are quadratic with 10^4 goals.
    let positions: std::collections::HashMap<&str, usize> = regions
        .iter()
        .enumerate()
        .map(|(k, (n, _))| (n.as_str(), k))
        .collect();
    let wanted = |names: &[String]| -> Result<Vec<(String, BoxRegion)>, Refutation> {
        names
            .iter()
            .map(|n| match positions.get(n.as_str()).map(|&k| &regions[k]) {
                Some((name, b)) => Ok((name.clone(), b.clone())),
                None => Err(Refutation::ObstacleRequired {
                    obstacle: n.clone(),
                }),
            })
            .collect()
    };
    let (recur, reach) = match (wanted(&task.recur), wanted(&task.reach)) {
        (Ok(a), Ok(b)) => (a, b),
        (Err(r), _) | (_, Err(r)) => return Ok(Realizability::Unrealizable(r)),
    };
    let obstacle_boxes: Vec<BoxRegion> = obstacles.iter().map(|(_, b)| b.clone()).collect();
    let complex = decompose(
        workspace,
        &[],
        &obstacle_boxes,
        Mode::Reach,
        &DecomposeOptions {
            max_cells: options.max_cells,
            deadline: options.deadline,
        },
    )?;
    stats.cells = complex.len();
    let start_cells: Vec<usize> = complex
        .locate(start)
        .into_iter()
        .filter(|&c| complex.cells[c].free)
        .collect();
    let Some(&start_cell) = start_cells.first() else {
        // The start is free, so some free cell has it in its closure.
        return Ok(Realizability::Unknown(super::UnknownReason::Internal(
            "internal: no free cell holds the start".into(),
        )));
    };
    let component = component_of(&complex, &start_cells);
    if let Some(limit) = complex.limit_reached() {
        return Err(limit.into());
    }

    // Goals are checked in declaration order, so the reason names the first failure.
    let mut goals: Vec<(String, BoxRegion, bool)> = recur
        .iter()
        .map(|(n, b)| (n.clone(), b.clone(), true))
        .collect();
    goals.extend(reach.iter().map(|(n, b)| (n.clone(), b.clone(), false)));
    goals.sort_by_key(|(n, _, _)| positions.get(n.as_str()).copied());
    let mut recur_goals = Vec::new();
    let mut reach_goals = Vec::new();
    for (name, goal, recurs) in goals {
        let station = match visit(&complex, &component, &goal, workspace, &obstacle_boxes) {
            Ok(s) => s,
            Err(kind) => {
                return Ok(Realizability::Unrealizable(refute(
                    kind, name, &goal, workspace, obstacles, &complex, &component,
                )))
            }
        };
        if recurs {
            recur_goals.push((goal, station));
        } else {
            reach_goals.push((goal, station));
        }
    }
    // Every goal has a free point reachable from the start: the answer is
    // proven. What follows builds the witness lasso.
    if proof_may_be_stamped && stats.proven_at.is_none() {
        stats.proven_at = Some(std::time::Instant::now());
    }
    let recur_stations = share_visits(&complex, &component, &recur_goals, Sharing::Greedy);
    let reach_stations = share_visits(&complex, &component, &reach_goals, Sharing::Greedy);
    let shared =
        recur_stations.len() < recur_goals.len() || reach_stations.len() < reach_goals.len();
    // Every visit lies in the start's component, so every leg exists, unless
    // a limit cut the passages short. Where goals share visits, the
    // alternative is the lasso that gives each its own; otherwise another
    // order of the same visits.
    let offer = if shared {
        Offer::CrossingToward
    } else {
        Offer::CrossingTowardAndReordered
    };
    let ground = Ground {
        complex: &complex,
        obstacles: &obstacle_boxes,
        start,
        start_cell,
        tour,
        chain_order,
    };
    let mut witness = lasso(
        &ground,
        reach_stations,
        recur_stations,
        offer,
        options.deadline,
    );
    if let (Some(w), true) = (witness.as_mut(), shared) {
        w.alternative = lasso(
            &ground,
            share_visits(&complex, &component, &reach_goals, Sharing::None),
            share_visits(&complex, &component, &recur_goals, Sharing::None),
            Offer::Nothing,
            options.deadline,
        )
        .map(Box::new);
    }
    match (witness, complex.limit_reached()) {
        (_, Some(limit)) => Err(limit.into()),
        (Some(w), None) => Ok(Realizability::Realizable(w)),
        (None, None) => Ok(Realizability::Unknown(super::UnknownReason::Internal(
            "internal: a visit could not be joined to the start's cell".into(),
        ))),
    }
}

/// Whether the segment from `p` to `q` certainly avoids every closed box: for
/// each box, the segment's parameter intervals on the axes, computed against
/// the box grown by a relative 1e-9 (far beyond rounding), do not meet in
/// [0, 1]. Conservative: a near miss counts as a hit.
pub(super) fn segment_is_free(p: &[f64], q: &[f64], boxes: &[BoxRegion]) -> bool {
    boxes.iter().all(|b| {
        let (mut enter, mut leave) = (0.0f64, 1.0f64);
        for j in 0..p.len() {
            let grow = 1e-9
                * (1.0
                    + b.lo[j]
                        .abs()
                        .max(b.hi[j].abs())
                        .max(p[j].abs())
                        .max(q[j].abs()));
            let (lo, hi) = (b.lo[j] - grow, b.hi[j] + grow);
            let step = q[j] - p[j];
            if step == 0.0 {
                if p[j] < lo || p[j] > hi {
                    return true;
                }
                continue;
            }
            let (t0, t1) = ((lo - p[j]) / step, (hi - p[j]) / step);
            enter = enter.max(t0.min(t1));
            leave = leave.min(t0.max(t1));
            if enter > leave {
                return true;
            }
        }
        false
    })
}

/// The common part of two relatively open cells, if they meet.
fn common_part(a: &Cell, b: &Cell) -> Option<Cell> {
    let mut lo = Vec::with_capacity(a.dims());
    let mut hi = Vec::with_capacity(a.dims());
    for j in 0..a.dims() {
        let (l, h) = match (a.is_open(j), b.is_open(j)) {
            (false, false) => (a.lo[j] == b.lo[j]).then_some((a.lo[j], a.lo[j]))?,
            (false, true) => {
                (b.lo[j] < a.lo[j] && a.lo[j] < b.hi[j]).then_some((a.lo[j], a.lo[j]))?
            }
            (true, false) => {
                (a.lo[j] < b.lo[j] && b.lo[j] < a.hi[j]).then_some((b.lo[j], b.lo[j]))?
            }
            (true, true) => {
                let (l, h) = (a.lo[j].max(b.lo[j]), a.hi[j].min(b.hi[j]));
                (l < h).then_some((l, h))?
            }
        };
        lo.push(l);
        hi.push(h);
    }
    Some(Cell { lo, hi })
}

/// The part of the free open cell inside the goal (they must meet).
fn inside_part(cell: &Cell, goal: &BoxRegion) -> Cell {
    Cell {
        lo: (0..goal.dims())
            .map(|j| cell.lo[j].max(goal.lo[j]))
            .collect(),
        hi: (0..goal.dims())
            .map(|j| cell.hi[j].min(goal.hi[j]))
            .collect(),
    }
}

/// Which alternatives a lasso carries.
#[derive(Clone, Copy, PartialEq)]
enum Offer {
    /// None: it is itself one.
    Nothing,
    /// Itself with its legs crossing towards their visits, when that
    /// differs, and for a chain of order 2 or 3 in the orders ranked best
    /// by what stopping costs it (its caller makes the other alternative).
    CrossingToward,
    /// That, and the order shortest by straight largest-axis distances,
    /// when it differs (see [`lasso`]).
    CrossingTowardAndReordered,
}

/// Whether goals that overlap may share a visit.
#[derive(Clone, Copy)]
enum Sharing {
    /// Greedily, as [`share_visits`] says.
    Greedy,
    /// Every goal has a visit of its own.
    None,
}

/// Fewer visits: goals that overlap inside one free cell share a visit there.
/// Greedily, the first goal left is grouped, in the component cell where the
/// most of the goals left still have a common part with it; a goal reached
/// only at a cell's boundary keeps its own visit. Per visit, the places it
/// may be made: that cell first, then every other component cell with a
/// common part inside the same goals (at most [`MAX_PLACES`]), for the tour
/// to choose from. Every place lies inside each goal it stands for.
fn share_visits(
    complex: &CellComplex,
    component: &[bool],
    goals: &[(BoxRegion, Station)],
    sharing: Sharing,
) -> Vec<Vec<Station>> {
    let mut left: Vec<usize> = (0..goals.len()).collect();
    let mut out = Vec::new();
    while let Some(&first) = left.first() {
        let (goal, station) = &goals[first];
        let probe = Cell {
            lo: goal.lo.clone(),
            hi: goal.hi.clone(),
        };
        let mut best: Option<(usize, Cell, Vec<usize>)> = None;
        for c in complex.cells_meeting_closed(&probe) {
            let cell = &complex.cells[c].cell;
            if !component[c] || !cell.meets(goal) {
                continue;
            }
            let mut common = inside_part(cell, goal);
            let mut members = vec![first];
            let others = match sharing {
                Sharing::Greedy => &left[1..],
                Sharing::None => &[],
            };
            for &other in others {
                let g = &goals[other].0;
                if !cell.meets(g) {
                    continue;
                }
                if let Some(part) = common_part(&common, &inside_part(cell, g)) {
                    common = part;
                    members.push(other);
                }
            }
            if best.as_ref().is_none_or(|b| members.len() > b.2.len()) {
                best = Some((c, common, members));
            }
        }
        match best {
            Some((cell, visit, members)) => {
                left.retain(|g| !members.contains(g));
                let point = visit.center();
                let mut places = vec![Station { cell, visit, point }];
                let others = complex
                    .cells_meeting_closed(&probe)
                    .into_iter()
                    .filter(|&c| c != cell && component[c])
                    .filter_map(|c| {
                        let visit = common_inside(&complex.cells[c].cell, &members, goals)?;
                        let point = visit.center();
                        Some(Station {
                            cell: c,
                            visit,
                            point,
                        })
                    });
                places.extend(others.take(MAX_PLACES - 1));
                out.push(places);
            }
            None => {
                left.remove(0);
                out.push(vec![station.clone()]);
            }
        }
    }
    out
}

/// Most places kept per visit.
const MAX_PLACES: usize = 64;

/// The part of the free open cell inside every goal of `members`, when
/// it meets them all.
fn common_inside(cell: &Cell, members: &[usize], goals: &[(BoxRegion, Station)]) -> Option<Cell> {
    let mut common: Option<Cell> = None;
    for &g in members {
        let goal = &goals[g].0;
        if !cell.meets(goal) {
            return None;
        }
        let part = inside_part(cell, goal);
        common = Some(match common {
            None => part,
            Some(c) => common_part(&c, &part)?,
        });
    }
    common
}

/// The free cells connected to the start's cells.
fn component_of(complex: &CellComplex, start_cells: &[usize]) -> Vec<bool> {
    let mut seen = vec![false; complex.len()];
    let mut queue: VecDeque<usize> = start_cells.iter().copied().collect();
    for &c in start_cells {
        seen[c] = true;
    }
    while let Some(c) = queue.pop_front() {
        if complex.limit_reached().is_some() {
            break;
        }
        for p in complex.portals(c) {
            if !seen[p.to] {
                seen[p.to] = true;
                queue.push_back(p.to);
            }
        }
    }
    seen
}

enum Miss {
    OutsideWorkspace,
    NoFreePointReached,
}

/// A free point of the goal in the closure of a cell of the component.
fn visit(
    complex: &CellComplex,
    component: &[bool],
    goal: &BoxRegion,
    workspace: &BoxRegion,
    obstacles: &[BoxRegion],
) -> Result<Station, Miss> {
    let Some(goal) = goal.intersection(workspace) else {
        return Err(Miss::OutsideWorkspace);
    };
    let probe = Cell {
        lo: goal.lo.clone(),
        hi: goal.hi.clone(),
    };
    let near: Vec<usize> = complex
        .cells_meeting_closed(&probe)
        .into_iter()
        .filter(|&c| component[c])
        .collect();
    // A goal that meets a free open cell has free points inside it: visit the
    // part of the cell inside the goal, a free cell the plan may place its
    // waypoint anywhere in.
    for &c in &near {
        let cell = &complex.cells[c].cell;
        if cell.meets(&goal) {
            let visit = inside_part(cell, &goal);
            let point = visit.center();
            return Ok(Station {
                cell: c,
                visit,
                point,
            });
        }
    }
    // Otherwise only the boundary of a cell can touch it; find a free point there.
    for &c in &near {
        let Some(part) = complex.cells[c].cell.closure().intersection(&goal) else {
            continue;
        };
        let blockers: Vec<&BoxRegion> = obstacles.iter().collect();
        if let Some(point) = uncovered_point(&part, &blockers) {
            return Ok(Station {
                cell: c,
                visit: point_cell(&point),
                point,
            });
        }
    }
    Err(Miss::NoFreePointReached)
}

fn refute(
    miss: Miss,
    name: String,
    goal: &BoxRegion,
    workspace: &BoxRegion,
    obstacles: &[(String, BoxRegion)],
    complex: &CellComplex,
    component: &[bool],
) -> Refutation {
    if let Miss::OutsideWorkspace = miss {
        return Refutation::GoalOutsideWorkspace { goal: name };
    }
    let inside = goal.intersection(workspace).expect("checked");
    let blockers: Vec<&BoxRegion> = obstacles.iter().map(|(_, b)| b).collect();
    if uncovered_point(&inside, &blockers).is_none() {
        let meets = |b: &BoxRegion| {
            (0..b.dims()).all(|j| b.lo[j] <= inside.hi[j] && inside.lo[j] <= b.hi[j])
        };
        return Refutation::GoalCovered {
            goal: name,
            obstacles: obstacles
                .iter()
                .filter(|(_, b)| meets(b))
                .map(|(n, _)| n.clone())
                .collect(),
        };
    }
    let cells: Vec<usize> = (0..complex.len()).filter(|&c| component[c]).collect();
    let mut touching: Vec<usize> = cells
        .iter()
        .flat_map(|&c| complex.obstacles_touching(c))
        .collect();
    touching.sort_unstable();
    touching.dedup();
    let boundary = cells.iter().any(|&c| {
        let cell = &complex.cells[c].cell;
        (0..cell.dims()).any(|j| cell.lo[j] == workspace.lo[j] || cell.hi[j] == workspace.hi[j])
    });
    Refutation::GoalUnreachable {
        goal: name,
        obstacles: touching
            .into_iter()
            .map(|o| obstacles[o].0.clone())
            .collect(),
        boundary,
        component: cells
            .iter()
            .map(|&c| complex.cells[c].cell.clone())
            .collect(),
    }
}

fn point_cell(p: &[f64]) -> Cell {
    Cell {
        lo: p.to_vec(),
        hi: p.to_vec(),
    }
}

/// Rounds of moving tour points within their visit boxes.
const TOUR_REFINEMENTS: usize = 3;

/// The place of `places` to visit between `before` and `after` (or just
/// after `before`), with its point nearest the way between them, and the
/// largest-axis length of the way through it (the least). Places the same
/// by that length are told apart by the Euclidean one: where one axis's
/// distance is the largest for all of them, the others' still cost a chain
/// of higher order time (dense 069 fell 13.5 to a visit 5.2 farther across
/// than another at the same largest-axis distance).
fn best_place(places: &[Station], before: &[f64], after: Option<&[f64]>) -> (f64, Station) {
    let distance = crate::geometry::max_axis_distance;
    let straight = crate::geometry::euclidean;
    let aim: Vec<f64> = match after {
        Some(a) => before.iter().zip(a).map(|(b, a)| (b + a) / 2.0).collect(),
        None => before.to_vec(),
    };
    places
        .iter()
        .map(|place| {
            let point = clamped(&aim, &place.visit);
            let cost = distance(before, &point) + after.map_or(0.0, |a| distance(&point, a));
            let tie = straight(before, &point) + after.map_or(0.0, |a| straight(&point, a));
            (cost, tie, point, place)
        })
        .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)))
        .map(|(cost, _, point, place)| {
            let station = Station {
                point,
                ..place.clone()
            };
            (cost, station)
        })
        .expect("every visit has a place")
}

/// Legs routed crossing passages as `crossing` says, by where they start
/// (a cell and a point of it) and end (a visit's cell and visit box), as
/// bits.
struct Legs {
    crossing: Crossing,
    routed: HashMap<Vec<u64>, Option<Vec<Cell>>>,
}

impl Legs {
    fn new(crossing: Crossing) -> Legs {
        Legs {
            crossing,
            routed: HashMap::new(),
        }
    }
}

/// The leg from `from` (a cell and a point of it) to recurring visit `k`,
/// routed once.
fn route(
    complex: &CellComplex,
    legs: &mut Legs,
    recur: &[Station],
    from: (usize, &[f64]),
    k: usize,
) -> Option<Vec<Cell>> {
    let to = &recur[k];
    let key = [from.0 as u64, to.cell as u64]
        .into_iter()
        .chain(
            from.1
                .iter()
                .chain(&to.visit.lo)
                .chain(&to.visit.hi)
                .map(|x| x.to_bits()),
        )
        .collect();
    let crossing = legs.crossing;
    legs.routed
        .entry(key)
        .or_insert_with(|| leg(complex, from.0, from.1, to, crossing))
        .clone()
}

/// The length of the leg from `from` to recurring visit `k`, routed round
/// the obstacles and measured as `measure` says; infinite when there is
/// none.
fn routed_leg(
    complex: &CellComplex,
    legs: &mut Legs,
    measure: TourMeasure,
    recur: &[Station],
    from: (usize, &[f64]),
    k: usize,
) -> f64 {
    let end = match measure {
        TourMeasure::AsRun => Some(recur[k].point.as_slice()),
        TourMeasure::ToNearest => None,
    };
    route(complex, legs, recur, from, k)
        .map_or(f64::INFINITY, |steps| leg_length(from.1, &steps, end))
}

/// The length of the open path from `origin` through the recurring visits
/// in the order of `tour`, its legs routed and measured as `measure` says.
fn routed_path(
    complex: &CellComplex,
    legs: &mut Legs,
    measure: TourMeasure,
    origin: (usize, &[f64]),
    recur: &[Station],
    tour: &[usize],
) -> f64 {
    let mut from = origin;
    let mut length = 0.0;
    for &k in tour {
        length += routed_leg(complex, legs, measure, recur, from, k);
        from = (recur[k].cell, &recur[k].point);
    }
    length
}

/// The shorter by its legs of `tour` and the exact shortest open path
/// through the recurring visits from `origin` (a cell and its point), with
/// its length, its legs measured as `measure` says.
fn exact_open_path(
    complex: &CellComplex,
    legs: &mut Legs,
    measure: TourMeasure,
    origin: (usize, &[f64]),
    recur: &[Station],
    tour: &[usize],
) -> (Vec<usize>, f64) {
    let n = recur.len();
    let mut length = |from: usize, from_point: &[f64], k: usize| {
        routed_leg(complex, legs, measure, recur, (from, from_point), k)
    };
    let first: Vec<f64> = (0..n).map(|k| length(origin.0, origin.1, k)).collect();
    let between: Vec<Vec<f64>> = recur
        .iter()
        .map(|a| (0..n).map(|k| length(a.cell, &a.point, k)).collect())
        .collect();
    let open = |order: &[usize]| -> f64 {
        first[order[0]] + order.windows(2).map(|w| between[w[0]][w[1]]).sum::<f64>()
    };
    let path = shortest_open_path(n, |k| first[k], |a, b| between[a][b])
        .filter(|exact| open(exact) < open(tour) - 1e-9)
        .unwrap_or_else(|| tour.to_vec());
    let length = open(&path);
    (path, length)
}

/// The open path from `origin` through the recurring visits, improved from
/// `tour` and its places `recur`: ordered exactly by the lengths of its
/// legs (around obstacles, not straight) where that is shorter, then the
/// places chosen again for the new order, as long as the path gets
/// shorter, its legs measured as `measure` says (as run, the linear
/// program may place the visits too). Returns its length, order and places.
fn routed_open_path(
    complex: &CellComplex,
    legs: &mut Legs,
    measure: TourMeasure,
    origin: (usize, &[f64]),
    places: &[Vec<Station>],
    mut tour: Vec<usize>,
    mut recur: Vec<Station>,
) -> (f64, Vec<usize>, Vec<Station>) {
    let mut best: Option<(f64, Vec<usize>, Vec<Station>)> = None;
    for _ in 0..TOUR_REFINEMENTS {
        let (order, length) = exact_open_path(complex, legs, measure, origin, &recur, &tour);
        if best.as_ref().is_some_and(|b| length >= b.0 - 1e-9) {
            break;
        }
        best = Some((length, order.clone(), recur.clone()));
        tour = order;
        // The places for the new order: each moved in turn to suit its
        // neighbours, or all at once by the linear program; the shorter by
        // the legs themselves.
        let mut along = recur.clone();
        place_along(&tour, origin.1, places, &mut along);
        let exactly = match measure {
            TourMeasure::AsRun => placed_exactly(origin.1, &tour, &recur),
            TourMeasure::ToNearest => None,
        };
        recur = match exactly {
            Some(points) => {
                let mut exact = recur;
                for (station, point) in exact.iter_mut().zip(points) {
                    station.point = point;
                }
                let by_lp = routed_path(complex, legs, measure, origin, &exact, &tour);
                let by_turns = routed_path(complex, legs, measure, origin, &along, &tour);
                if by_lp < by_turns - 1e-9 {
                    exact
                } else {
                    along
                }
            }
            None => along,
        };
    }
    best.expect("one round at least")
}

/// Each recurring visit of `tour` moved in turn to the place that suits its
/// neighbours: around the cycle (`origin` none), or along the open path
/// from `origin`.
fn place_visits(
    tour: &[usize],
    origin: Option<&[f64]>,
    places: &[Vec<Station>],
    recur: &mut [Station],
) {
    let n = tour.len();
    let point = |recur: &[Station], k: usize| recur[tour[k]].point.clone();
    for k in 0..n {
        let (before, after) = match origin {
            None => (
                point(recur, (k + n - 1) % n),
                Some(point(recur, (k + 1) % n)),
            ),
            Some(o) if k == 0 => (o.to_vec(), (n > 1).then(|| point(recur, 1))),
            Some(_) => (
                point(recur, k - 1),
                (k + 1 < n).then(|| point(recur, k + 1)),
            ),
        };
        recur[tour[k]] = best_place(&places[tour[k]], &before, after.as_deref()).1;
    }
}

/// Each recurring visit moved to the place that suits its neighbours along
/// the open path of `tour` from `origin`, a few rounds.
fn place_along(tour: &[usize], origin: &[f64], places: &[Vec<Station>], recur: &mut [Station]) {
    for _ in 0..TOUR_REFINEMENTS {
        place_visits(tour, Some(origin), places, recur);
    }
}

/// The visits' points, which order them.
fn points(recur: &[Station]) -> Vec<Vec<f64>> {
    recur.iter().map(|s| s.point.clone()).collect()
}

/// Where lassos are built: the decomposition, the obstacles, the start
/// and its cell, and how tours are measured there.
#[derive(Clone, Copy)]
struct Ground<'a> {
    complex: &'a CellComplex,
    obstacles: &'a [BoxRegion],
    start: &'a [f64],
    start_cell: usize,
    tour: TourMeasure,
    chain_order: usize,
}

/// The lasso: start, the reach visits, then a short tour of the recurring
/// visits, each made at the place of it that suits its neighbours.
fn lasso(
    ground: &Ground,
    reach_places: Vec<Vec<Station>>,
    recur_places: Vec<Vec<Station>>,
    offer: Offer,
    deadline: Option<std::time::Instant>,
) -> Option<Witness> {
    let Ground {
        complex,
        obstacles,
        start,
        start_cell,
        tour: measure,
        chain_order,
    } = *ground;
    // Reach visits by nearest neighbour, each at its place nearest the last.
    let mut reach: Vec<Station> = Vec::with_capacity(reach_places.len());
    let mut left: Vec<&Vec<Station>> = reach_places.iter().collect();
    let mut last_reach = start.to_vec();
    while !left.is_empty() {
        let (k, (_, station)) = left
            .iter()
            .map(|places| best_place(places, &last_reach, None))
            .enumerate()
            .min_by(|a, b| a.1 .0.total_cmp(&b.1 .0))
            .expect("left is not empty");
        left.remove(k);
        last_reach.clone_from(&station.point);
        reach.push(station);
    }
    let mut recur: Vec<Station> = recur_places.iter().map(|p| p[0].clone()).collect();
    let mut tour = nearest_neighbour(&last_reach, &points(&recur));
    two_opt(&points(&recur), &mut tour, deadline);
    // A visit may be made anywhere in any of its places: move each to the
    // place and point nearest the middle of its neighbours in the tour, then
    // improve the tour again.
    for _ in 0..TOUR_REFINEMENTS {
        if tour.len() < 2 {
            break;
        }
        place_visits(&tour, None, &recur_places, &mut recur);
        two_opt(&points(&recur), &mut tour, deadline);
    }
    // Every goal is first seen once the tour has run all but its closing
    // leg: start it (in either direction) where the way from the prefix's
    // end plus the tour without that leg is shortest.
    let n = tour.len();
    if n > 1 {
        let distance = crate::geometry::max_axis_distance;
        let recur_points = points(&recur);
        let p = |k: usize| recur_points[tour[k % n]].as_slice();
        let total: f64 = (0..n).map(|k| distance(p(k), p(k + 1))).sum();
        let mut best = (f64::INFINITY, 0, false);
        for i in 0..n {
            let forward = distance(&last_reach, p(i)) + total - distance(p(i + n - 1), p(i));
            let backward = distance(&last_reach, p(i)) + total - distance(p(i), p(i + 1));
            for (cost, reversed) in [(forward, false), (backward, true)] {
                if cost < best.0 {
                    best = (cost, i, reversed);
                }
            }
        }
        tour.rotate_left(best.1);
        if best.2 {
            tour[1..].reverse();
        }
    }
    // Every goal is first seen along the open path from the prefix's end:
    // the places again, for it.
    place_along(&tour, &last_reach, &recur_places, &mut recur);
    // Legs to recurring visits, each routed once for the places they have.
    let from_cell = reach.last().map_or(start_cell, |s| s.cell);
    let mut legs = Legs::new(Crossing::Nearest);
    // Every goal is first seen along the open path: order it exactly by
    // the lengths of the legs themselves (see `routed_open_path`), from the
    // tour and from the open path that chooses its places and order at
    // once, touching each visit where it is nearest; the shorter is kept.
    // Measured as run, the path is also ordered by legs measured to each
    // visit's nearest point, and kept if that runs shorter: the two settle
    // in different orders (fresh mc-small 1107, first order: 11.50 s
    // ordered as run alone, 10.91 s with both).
    if (2..=EXACT_PATH_POINTS).contains(&tour.len()) {
        let origin = (from_cell, last_reach.as_slice());
        // Straight ways that meet an obstacle are measured round it.
        let mut detour = |from: Option<&Station>, point: &[f64], to: &Station| {
            let end = clamped(point, &to.visit);
            if segment_is_free(point, &end, obstacles) {
                return 0.0;
            }
            let cell = from.map_or(from_cell, |f| f.cell);
            leg(complex, cell, point, to, Crossing::Nearest).map_or(f64::INFINITY, |steps| {
                leg_length(point, &steps, None) - crate::geometry::max_axis_distance(point, &end)
            })
        };
        let touching = touching_open_path(&last_reach, &recur_places, &mut detour);
        let measures: &[TourMeasure] = match measure {
            TourMeasure::AsRun => &[TourMeasure::AsRun, TourMeasure::ToNearest],
            TourMeasure::ToNearest => &[TourMeasure::ToNearest],
        };
        let mut best: Option<(f64, Vec<usize>, Vec<Station>)> = None;
        for &ordered_by in measures {
            let starts = std::iter::once((tour.clone(), recur.clone())).chain(touching.clone());
            for (order, placed) in starts {
                let (length, order, placed) = routed_open_path(
                    complex,
                    &mut legs,
                    ordered_by,
                    origin,
                    &recur_places,
                    order,
                    placed,
                );
                // Compared as run: measured again only if ordered otherwise.
                let length = if ordered_by == measure {
                    length
                } else {
                    routed_path(complex, &mut legs, measure, origin, &placed, &order)
                };
                if best.as_ref().is_none_or(|b| length < b.0 - 1e-9) {
                    best = Some((length, order, placed));
                }
            }
        }
        (_, tour, recur) = best.expect("one start at least");
    }
    let mut witness = join(ground, &reach, &recur, &tour, legs)?;
    let mut offered = vec![tour.clone()];
    // The same order through the same places, its legs crossing towards
    // their visits.
    if offer != Offer::Nothing {
        witness.crossing_toward = join(
            ground,
            &reach,
            &recur,
            &tour,
            Legs::new(Crossing::TowardVisit),
        )
        .filter(|t| t.prefix != witness.prefix || t.cycle != witness.cycle)
        .map(Box::new);
    }
    // The order and the places above improve each other from the tour's
    // places, and can settle in a worse order than one found from each
    // visit's place nearest the prefix's end: that order, shortest by the
    // straight largest-axis distances (the time of a first-order chain
    // without obstacles) with its places chosen for it as long as that
    // shortens it, is the alternative, when it differs.
    if offer == Offer::CrossingTowardAndReordered && (2..=EXACT_PATH_POINTS).contains(&tour.len()) {
        let distance = crate::geometry::max_axis_distance;
        let mut placed: Vec<Station> = recur_places
            .iter()
            .map(|places| best_place(places, &last_reach, None).1)
            .collect();
        let mut best: Option<(f64, Vec<usize>, Vec<Station>)> = None;
        for _ in 0..TOUR_REFINEMENTS {
            let first = |k: usize| distance(&last_reach, &placed[k].point);
            let between = |a: usize, b: usize| distance(&placed[a].point, &placed[b].point);
            let Some(order) = shortest_open_path(placed.len(), first, between) else {
                break;
            };
            place_along(&order, &last_reach, &recur_places, &mut placed);
            let length = distance(&last_reach, &placed[order[0]].point)
                + order
                    .windows(2)
                    .map(|w| distance(&placed[w[0]].point, &placed[w[1]].point))
                    .sum::<f64>();
            if best.as_ref().is_some_and(|b| length >= b.0 - 1e-9) {
                break;
            }
            best = Some((length, order, placed.clone()));
        }
        if let Some((_, order, placed)) = best.filter(|b| b.1 != tour) {
            let legs = Legs::new(Crossing::Nearest);
            witness.alternative = join(ground, &reach, &placed, &order, legs).map(Box::new);
            offered.push(order);
        }
    }
    if offer != Offer::Nothing && STOPPING_ORDERS.contains(&chain_order) {
        let (origin, visits) = (&last_reach, points(&recur));
        let mut candidates = Vec::new();
        for stops in [Stops::AtReversals, Stops::AtVisits] {
            for order in best_orders(chain_order, stops, origin, &visits, STOPPING_RANKED) {
                if offered.contains(&order) {
                    continue;
                }
                let mut placed = recur.clone();
                place_along(&order, origin, &recur_places, &mut placed);
                candidates.extend(join(
                    ground,
                    &reach,
                    &placed,
                    &order,
                    Legs::new(Crossing::Nearest),
                ));
                offered.push(order);
            }
        }
        witness.reordered = candidates;
    }
    Some(witness)
}

/// The chain orders whose witnesses offer the orders ranked best by what
/// stopping costs (see [`super::stopping`]): those they were measured at.
const STOPPING_ORDERS: std::ops::RangeInclusive<usize> = 2..=3;

/// How many of the best orders by each estimate of [`super::stopping`] a
/// witness offers.
const STOPPING_RANKED: usize = 2;

/// The lasso from `start` through the reach visits, then around the
/// recurring visits in the order of `tour`, its legs routed (`legs` holds
/// those routed already, and says how they cross passages).
fn join(
    ground: &Ground,
    reach: &[Station],
    recur: &[Station],
    tour: &[usize],
    mut legs: Legs,
) -> Option<Witness> {
    let Ground {
        complex,
        start,
        start_cell,
        ..
    } = *ground;
    let crossing = legs.crossing;
    let mut leg_to = |from: (usize, &[f64]), k: usize| route(complex, &mut legs, recur, from, k);
    let mut prefix = vec![point_cell(start)];
    let mut visits = Vec::new();
    let mut here = (start_cell, start);
    for s in reach {
        prefix.extend(leg(complex, here.0, here.1, s, crossing)?);
        visits.push(prefix.len() - 1);
        here = (s.cell, &s.point);
    }
    if let Some(&k) = tour.first() {
        prefix.extend(leg_to(here, k)?);
        visits.push(prefix.len() - 1);
        here = (recur[k].cell, &recur[k].point);
    }
    let mut cycle = Vec::new();
    if tour.len() <= 1 {
        // Stay at the last visit (or the start) forever.
        cycle.push(prefix.last().expect("the prefix holds the start").clone());
        visits.push(prefix.len());
    } else {
        for k in 0..tour.len() {
            let to = tour[(k + 1) % tour.len()];
            cycle.extend(leg_to(here, to)?);
            visits.push(prefix.len() + cycle.len() - 1);
            here = (recur[to].cell, &recur[to].point);
        }
    }
    Some(Witness::of_visits(prefix, cycle, visits))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn point_in(p: &[f64], b: &BoxRegion) -> bool {
        (0..p.len()).all(|j| b.lo[j] <= p[j] && p[j] <= b.hi[j])
    }

    proptest! {
        /// A segment called free never meets the box, even at its ends: checked
        /// on 2001 points of the segment, on a lattice where touching is common.
        #[test]
        fn a_free_segment_meets_no_box(
            p in proptest::collection::vec(-4i32..=4, 2),
            q in proptest::collection::vec(-4i32..=4, 2),
            lo in proptest::collection::vec(-4i32..=4, 2),
            size in proptest::collection::vec(0i32..=3, 2),
        ) {
            let p: Vec<f64> = p.iter().map(|&v| f64::from(v) * 0.5).collect();
            let q: Vec<f64> = q.iter().map(|&v| f64::from(v) * 0.5).collect();
            let b = BoxRegion::new(
                lo.iter().map(|&v| f64::from(v) * 0.5).collect(),
                lo.iter().zip(&size).map(|(&v, &s)| f64::from(v + s) * 0.5).collect(),
            );
            if segment_is_free(&p, &q, std::slice::from_ref(&b)) {
                for k in 0..=2000 {
                    let t = f64::from(k) / 2000.0;
                    let x: Vec<f64> = p.iter().zip(&q).map(|(a, c)| a + t * (c - a)).collect();
                    prop_assert!(!point_in(&x, &b), "{x:?} in {b:?}");
                }
            }
        }
    }

    /// The regions of `regions` that hold the visit cell `k` of `w`.
    fn visited<'a>(w: &Witness, k: usize, regions: &'a [(String, BoxRegion)]) -> Vec<&'a str> {
        let cells: Vec<&Cell> = w.prefix.iter().chain(&w.cycle).collect();
        let c = cells[w.visits[k]];
        regions
            .iter()
            .filter(|(_, r)| (0..r.lo.len()).all(|j| r.lo[j] <= c.lo[j] && c.hi[j] <= r.hi[j]))
            .map(|(n, _)| n.as_str())
            .collect()
    }

    /// mc-small 063: the tour's places make its order visit `a` first; the
    /// open path that chooses places and order at once (touching each goal
    /// where it is nearest) visits `b` first, shorter (2.6 against 3.9 in
    /// the largest-axis norm), and the witness takes it. A triple
    /// integrator sees both goals by 4.8 s that way, by 6.2 s the other.
    #[test]
    fn the_witness_takes_the_order_shorter_from_places_near_the_start() {
        let b3 = |lo: [f64; 3], hi: [f64; 3]| BoxRegion::new(lo.to_vec(), hi.to_vec());
        let workspace = b3([-10.0; 3], [10.0; 3]);
        let regions = vec![
            (
                "a".to_string(),
                b3([-5.70462, 1.22072, -5.17644], [5.98818, 3.25559, 4.39295]),
            ),
            (
                "b".to_string(),
                b3([8.16478, 1.94931, -7.64742], [8.55425, 7.83071, 2.74918]),
            ),
        ];
        let obstacles = vec![
            (
                "o0".to_string(),
                b3([-0.0448147, 4.16668, -2.19065], [2.06075, 6.15918, 2.29128]),
            ),
            (
                "o1".to_string(),
                b3([-5.42095, 3.3635, -5.90163], [2.57138, 4.63666, -4.21808]),
            ),
            (
                "o2".to_string(),
                b3([3.42501, 8.62493, 2.69742], [4.98848, 9.80579, 2.92281]),
            ),
        ];
        let world = BoxWorld {
            workspace: &workspace,
            regions: &regions,
            obstacles: &obstacles,
            start: &[7.70893, 4.29788, 1.13726],
            tour: TourMeasure::AsRun,
            chain_order: 1,
        };
        let task = ReachTask {
            recur: vec!["a".into(), "b".into()],
            reach: vec![],
        };
        let mut stats = DecisionStats::default();
        let answer = decide(&world, &task, &DecideOptions::default(), false, &mut stats);
        let Ok(Realizability::Realizable(w)) = answer else {
            panic!("realizable: {answer:?}");
        };
        assert_eq!(visited(&w, 0, &regions), ["b"]);
        // An alternative is offered only in another order.
        if let Some(alternative) = w.alternative.as_deref() {
            assert_eq!(visited(alternative, 0, &regions), ["a"]);
        }
    }

    /// dense 050: below a long thin strip, the way to a goal above it round
    /// the strip's near end is about 9 long, round its far end 14. Measured
    /// through the cells' centres, the leg took the far end (a first-order
    /// run needed 14.2 s); measured along the way through its passages, it
    /// takes the near one.
    #[test]
    fn a_leg_goes_round_the_near_end_of_a_long_strip() {
        let workspace = BoxRegion::new(vec![-10.0, -10.0], vec![10.0, 10.0]);
        let b2 = |lo: [f64; 2], hi: [f64; 2]| BoxRegion::new(lo.to_vec(), hi.to_vec());
        let obstacles: Vec<(String, BoxRegion)> = [
            ([-9.69753, -9.50359], [0.95955, -9.23814]),
            ([0.409201, -8.16719], [8.43738, 2.9554]),
            ([0.424877, -8.86188], [0.806245, -7.39196]),
            ([-2.31948, -2.42837], [9.27451, 7.31385]),
            ([0.149338, 1.2272], [3.22163, 3.29719]),
            ([-6.19994, -2.4472], [-1.96424, 5.37911]),
            ([-4.4688, -8.46118], [7.22946, -2.13436]),
            ([0.228583, -8.81187], [1.69227, 0.154804]),
            ([0.916669, -8.31546], [1.99474, 0.432115]),
            ([-8.67413, 1.75075], [4.63994, 2.26492]),
            ([-4.55381, -5.2793], [4.87296, 2.88886]),
            ([-7.44652, 2.29233], [0.202715, 5.77511]),
        ]
        .into_iter()
        .enumerate()
        .map(|(k, (lo, hi))| (format!("o{k}"), b2(lo, hi)))
        .collect();
        let regions = vec![(
            "g".to_string(),
            b2([-5.69064, -6.17337], [-5.30262, -1.38401]),
        )];
        let start = [0.152089, -9.68715];
        let world = BoxWorld {
            workspace: &workspace,
            regions: &regions,
            obstacles: &obstacles,
            start: &start,
            tour: TourMeasure::AsRun,
            chain_order: 1,
        };
        let task = ReachTask {
            recur: vec!["g".into()],
            reach: vec![],
        };
        let mut stats = DecisionStats::default();
        let answer = decide(&world, &task, &DecideOptions::default(), false, &mut stats);
        let Ok(Realizability::Realizable(w)) = answer else {
            panic!("realizable: {answer:?}");
        };
        let length = leg_length(&start, &w.prefix[1..], None);
        assert!(length < 10.0, "the leg is {length} long");
    }

    /// mc-small 041: goal 2 has a thin part beside goals 6 and 7, on the way
    /// from the goals near the start, and larger parts round an obstacle.
    /// Straight, the far parts look near (through the obstacle), and the
    /// run saw every goal at 31 s (first order); measured round the
    /// obstacle, the open path touches goal 2 beside goal 6 (22 s).
    #[test]
    fn a_visit_is_placed_by_the_way_round_obstacles_not_through_them() {
        let b2 = |lo: [f64; 2], hi: [f64; 2]| BoxRegion::new(lo.to_vec(), hi.to_vec());
        let named = |list: &[(&str, [f64; 2], [f64; 2])]| -> Vec<(String, BoxRegion)> {
            list.iter()
                .map(|(n, lo, hi)| (n.to_string(), b2(*lo, *hi)))
                .collect()
        };
        let regions = named(&[
            ("goal_0", [-0.242987, -1.36207], [1.225, 6.93578]),
            ("goal_1", [1.87169, 1.47118], [8.13045, 2.06724]),
            ("goal_2", [-2.24637, -4.54633], [5.77998, -2.86104]),
            ("goal_3", [-8.66668, 4.67941], [-2.1449, 7.94432]),
            ("goal_4", [-7.44473, -8.9018], [-3.53276, 9.90609]),
            ("goal_5", [-6.42965, -7.42441], [-1.83311, 4.84016]),
            ("goal_6", [3.07375, -1.0933], [6.97527, 0.218287]),
            ("goal_7", [0.664836, -5.72182], [8.39478, -0.38022]),
        ]);
        let obstacles = named(&[
            ("obstacle_0", [-9.57815, -3.44444], [2.91611, 2.29354]),
            ("obstacle_1", [1.04655, -5.63923], [8.02673, -3.17347]),
            ("obstacle_2", [-4.21963, -2.88631], [-0.18556, 3.96549]),
            ("obstacle_3", [1.90981, -9.77519], [7.66954, -8.2069]),
        ]);
        let workspace = b2([-10.0, -10.0], [10.0, 10.0]);
        let world = BoxWorld {
            workspace: &workspace,
            regions: &regions,
            obstacles: &obstacles,
            start: &[-9.55345, 5.37148],
            tour: TourMeasure::AsRun,
            chain_order: 1,
        };
        let task = ReachTask {
            recur: regions.iter().map(|(n, _)| n.clone()).collect(),
            reach: vec![],
        };
        let mut stats = DecisionStats::default();
        let answer = decide(&world, &task, &DecideOptions::default(), false, &mut stats);
        let Ok(Realizability::Realizable(w)) = answer else {
            panic!("realizable: {answer:?}");
        };
        // Goals overlap, so the alternative is the lasso with a visit per
        // goal: it touches goal 2 beside goal 6, right of obstacle 0.
        let lasso = w.alternative.as_deref().expect("goals share visits");
        let cells: Vec<&Cell> = lasso.prefix.iter().chain(&lasso.cycle).collect();
        let goal_2 = (0..lasso.visits.len())
            .find(|&k| visited(lasso, k, &regions).contains(&"goal_2"))
            .map(|k| cells[lasso.visits[k]])
            .expect("goal 2 is visited");
        assert!(goal_2.lo[0] >= 2.9, "goal 2 visited at {goal_2:?}");
    }

    /// Goals that overlap share a visit in the witness; its alternative
    /// visits each goal on its own, inside it; goals apart give none.
    #[test]
    fn shared_visits_come_with_a_lasso_of_own_visits() {
        let workspace = BoxRegion::new(vec![-10.0, -10.0], vec![10.0, 10.0]);
        let goal = |lo: [f64; 2], hi: [f64; 2]| BoxRegion::new(lo.to_vec(), hi.to_vec());
        let regions = vec![
            ("a".to_string(), goal([-6.0, -1.0], [6.0, 1.0])),
            ("b".to_string(), goal([2.0, -5.0], [2.5, 5.0])),
            ("c".to_string(), goal([-9.0, 7.0], [-8.0, 8.0])),
        ];
        let start = [7.0, 8.0];
        let world = BoxWorld {
            workspace: &workspace,
            regions: &regions,
            obstacles: &[],
            start: &start,
            tour: TourMeasure::AsRun,
            chain_order: 1,
        };
        let witness = |recur: &[&str]| {
            let task = ReachTask {
                recur: recur.iter().map(|n| n.to_string()).collect(),
                reach: vec![],
            };
            let mut stats = DecisionStats::default();
            match decide(&world, &task, &DecideOptions::default(), false, &mut stats) {
                Ok(Realizability::Realizable(w)) => w,
                other => panic!("realizable: {other:?}"),
            }
        };
        // Each goal has a visit cell inside it.
        let inside = |w: &Witness, names: &[&str]| {
            names
                .iter()
                .all(|name| (0..w.visits.len()).any(|k| visited(w, k, &regions).contains(name)))
        };
        let shared = witness(&["a", "b", "c"]);
        let own = shared
            .alternative
            .as_deref()
            .expect("a and b share a visit");
        assert!(own.alternative.is_none());
        assert!(own.visits.len() > shared.visits.len());
        assert!(inside(&shared, &["a", "b", "c"]) && inside(own, &["a", "b", "c"]));
        assert!(witness(&["a", "c"]).alternative.is_none());
    }

    /// Goals on a line either side of the start: shortest by distance, the
    /// witness turns back once; a chain of order two or three is offered
    /// other orders of the same visits, each a lasso through every goal in
    /// an order of its own, and a first-order chain none.
    #[test]
    fn chains_of_order_two_and_three_are_offered_other_orders() {
        let workspace = BoxRegion::new(vec![-10.0, -10.0], vec![10.0, 10.0]);
        let goal = |x: f64| BoxRegion::new(vec![x - 0.25, -0.25], vec![x + 0.25, 0.25]);
        let regions: Vec<(String, BoxRegion)> = [("a", 1.0), ("b", -2.0), ("c", 6.0)]
            .iter()
            .map(|&(n, x)| (n.to_string(), goal(x)))
            .collect();
        let task = ReachTask {
            recur: vec!["a".into(), "b".into(), "c".into()],
            reach: vec![],
        };
        let witness = |chain_order: usize| {
            let world = BoxWorld {
                workspace: &workspace,
                regions: &regions,
                obstacles: &[],
                start: &[0.0, 0.0],
                tour: TourMeasure::ToNearest,
                chain_order,
            };
            let mut stats = DecisionStats::default();
            match decide(&world, &task, &DecideOptions::default(), false, &mut stats) {
                Ok(Realizability::Realizable(w)) => w,
                other => panic!("realizable: {other:?}"),
            }
        };
        let goals_in_order = |w: &Witness| -> Vec<&str> {
            (0..w.visits.len())
                .flat_map(|k| visited(w, k, &regions))
                .fold(Vec::new(), |mut seen, name| {
                    if !seen.contains(&name) {
                        seen.push(name);
                    }
                    seen
                })
        };
        assert!(witness(1).reordered.is_empty());
        for chain_order in [2, 3] {
            let w = witness(chain_order);
            assert!(!w.reordered.is_empty(), "order {chain_order}");
            let mut orders = vec![goals_in_order(&w)];
            for other in &w.reordered {
                let order = goals_in_order(other);
                assert_eq!(order.len(), 3, "every goal visited: {order:?}");
                assert!(!orders.contains(&order), "{order:?} offered twice");
                orders.push(order);
            }
        }
    }

    /// A goal that spans many cells is visited in the one its neighbours
    /// reach soonest: here the start is 1 from the goal's near side, and
    /// obstacles cut the goal into cells across its 12 units of width.
    #[test]
    fn a_wide_goal_is_visited_on_the_side_nearest_the_start() {
        let workspace = BoxRegion::new(vec![-10.0, -10.0], vec![10.0, 10.0]);
        let regions = vec![(
            "goal".to_string(),
            BoxRegion::new(vec![-6.0, -1.0], vec![6.0, 3.0]),
        )];
        let obstacles: Vec<(String, BoxRegion)> = [-8.0, -4.0, 0.0, 4.0]
            .iter()
            .enumerate()
            .map(|(k, &x)| {
                let b = BoxRegion::new(vec![x, -9.0], vec![x + 1.0, -8.0]);
                (format!("o{k}"), b)
            })
            .collect();
        let start = [7.0, 1.0];
        let world = BoxWorld {
            workspace: &workspace,
            regions: &regions,
            obstacles: &obstacles,
            start: &start,
            tour: TourMeasure::AsRun,
            chain_order: 1,
        };
        for task in [
            ReachTask {
                recur: vec!["goal".into()],
                reach: vec![],
            },
            ReachTask {
                recur: vec![],
                reach: vec!["goal".into()],
            },
        ] {
            let mut stats = DecisionStats::default();
            let answer = decide(&world, &task, &DecideOptions::default(), false, &mut stats);
            let Ok(Realizability::Realizable(w)) = answer else {
                panic!("realizable: {answer:?}");
            };
            let cells: Vec<&Cell> = w.prefix.iter().chain(&w.cycle).collect();
            let visit = cells[w.visits[0]];
            let far = (0..2)
                .map(|j| {
                    (visit.lo[j] - start[j])
                        .max(start[j] - visit.hi[j])
                        .max(0.0)
                })
                .fold(0.0, f64::max);
            assert!(far <= 1.0, "visited at {visit:?}, {far} from the start");
        }
    }

    /// Two places at the same largest-axis distance: the one nearer by the
    /// Euclidean distance is chosen, wherever it is listed.
    #[test]
    fn of_places_equally_far_on_the_largest_axis_the_straighter_is_chosen() {
        let place = |lo: [f64; 2], hi: [f64; 2]| Station {
            cell: 0,
            visit: Cell {
                lo: lo.to_vec(),
                hi: hi.to_vec(),
            },
            point: lo.to_vec(),
        };
        let across = place([10.0, 8.0], [11.0, 9.0]);
        let straight = place([10.0, 0.0], [11.0, 1.0]);
        for places in [
            [across.clone(), straight.clone()],
            [straight.clone(), across.clone()],
        ] {
            let (length, chosen) = best_place(&places, &[0.0, 0.0], None);
            assert_eq!(length, 10.0);
            assert_eq!(chosen.point, vec![10.0, 0.0]);
        }
    }

    #[test]
    fn segments_past_boxes_are_free_and_through_them_not() {
        let b = BoxRegion::new(vec![1.0, -1.0], vec![2.0, 1.0]);
        let boxes = std::slice::from_ref(&b);
        assert!(segment_is_free(&[0.0, 0.0], &[0.0, 5.0], boxes));
        assert!(segment_is_free(&[0.0, 1.5], &[3.0, 1.5], boxes));
        assert!(!segment_is_free(&[0.0, 0.0], &[3.0, 0.0], boxes));
        // Touching a corner counts as meeting.
        assert!(!segment_is_free(&[0.0, 2.0], &[2.0, 0.0], boxes));
    }
}
