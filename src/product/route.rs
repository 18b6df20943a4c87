//! Routes over the free cells of a reach-mode decomposition: A* between
//! visits over the passages, a visiting order by nearest neighbour and
//! 2-opt, and for up to 12 visits the exact shortest open path (Held-Karp)
//! by the lengths of the legs, and an open path that chooses the visits'
//! places with their order.

use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};

use crate::abstraction::{Cell, CellComplex};
use crate::geometry::{euclidean, max_axis_distance};

/// A visit: a free cell inside the region (`visit`), in the closure of the
/// free cell `cell` of the decomposition; `point` (its centre) orders visits.
#[derive(Clone, Debug)]
pub(super) struct Station {
    pub cell: usize,
    pub visit: Cell,
    pub point: Vec<f64>,
}

#[derive(PartialEq)]
struct Entry {
    estimate: f64,
    label: usize,
}

impl Eq for Entry {}

impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .estimate
            .total_cmp(&self.estimate)
            .then_with(|| other.label.cmp(&self.label))
    }
}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// The point of `cell`'s closure nearest `p` on every axis.
pub(super) fn clamped(p: &[f64], cell: &Cell) -> Vec<f64> {
    (0..p.len())
        .map(|j| p[j].clamp(cell.lo[j], cell.hi[j]))
        .collect()
}

/// The largest-axis distance from `p` to `cell`'s closure.
fn gap(p: &[f64], cell: &Cell) -> f64 {
    (0..p.len())
        .map(|j| (cell.lo[j] - p[j]).max(p[j] - cell.hi[j]))
        .fold(0.0, f64::max)
}

/// How long a straight way is for routing: the largest-axis distance (a
/// first-order chain's time, with one input bound per axis), ties between
/// ways of one such length broken towards the straighter.
fn way(a: &[f64], b: &[f64]) -> f64 {
    max_axis_distance(a, b) + WAY_TIE_BREAK * euclidean(a, b)
}

/// The weight of the Euclidean length in [`way`].
const WAY_TIE_BREAK: f64 = 0.25;

/// A way into a cell: where it entered, at what length, and from which
/// label through which passage piece.
struct Label {
    cell: usize,
    point: Vec<f64>,
    cost: f64,
    /// The passage crossed into the cell, by (cell left, passage ordinal).
    key: Option<(usize, usize)>,
    /// The label of the cell left.
    parent: Option<usize>,
}

/// Where a leg crosses each passage, from the point where it entered the
/// cell before.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Crossing {
    /// At the passage's point nearest it.
    Nearest,
    /// As far towards the visit as the nearest point's largest-axis
    /// distance allows: the way is no longer for it, and a diagonal through
    /// a run of passages is not measured as a staircase, one axis at a time
    /// (dense 069: 22.5 through cells above a wall, against 16.3 through the
    /// gap beside it).
    TowardVisit,
}

/// The cells and portal pieces from cell `from` (at point `from_point`) to
/// `to.cell`, ending with the visit cell; `None` if `to` is not reachable.
///
/// A* over passages: each passage is crossed at a point chosen by
/// `crossing` from the point where the way entered the cell before (a
/// straight segment inside that convex cell), so a leg is measured along the
/// way it can take, not through cells' centres, which in long cells sent
/// legs the long way round. The heuristic, the distance to the visit, never
/// overestimates.
pub(super) fn leg(
    complex: &CellComplex,
    from: usize,
    from_point: &[f64],
    to: &Station,
    crossing: Crossing,
) -> Option<Vec<Cell>> {
    let remaining = |p: &[f64]| way(p, &clamped(p, &to.visit));
    let mut labels = vec![Label {
        cell: from,
        point: from_point.to_vec(),
        cost: 0.0,
        key: None,
        parent: None,
    }];
    // Per cell left, per passage ordinal, the label of the shortest way
    // through it so far (`usize::MAX`: none): one look-up per cell left,
    // not one per passage.
    let mut best: HashMap<usize, Vec<usize>> = HashMap::new();
    let mut open = BinaryHeap::from([Entry {
        estimate: remaining(from_point),
        label: 0,
    }]);
    let mut arrived = None;
    while let Some(Entry { label, .. }) = open.pop() {
        let Label { cell, cost, .. } = labels[label];
        if labels[label]
            .key
            .is_some_and(|(left, k)| best[&left][k] != label)
        {
            continue; // superseded by a shorter way through its passage
        }
        if cell == to.cell {
            // Queued at its whole length to the visit, the least left.
            arrived = Some(label);
            break;
        }
        let portals = complex.portals(cell);
        let through = best
            .entry(cell)
            .or_insert_with(|| vec![usize::MAX; portals.len()]);
        for (k, portal) in portals.iter().enumerate() {
            let point = crossed(&labels[label].point, &portal.piece, &to.visit, crossing);
            let next = cost + way(&labels[label].point, &point);
            if through[k] != usize::MAX && labels[through[k]].cost <= next {
                continue;
            }
            let estimate = next + remaining(&point);
            through[k] = labels.len();
            open.push(Entry {
                estimate,
                label: labels.len(),
            });
            labels.push(Label {
                cell: portal.to,
                point,
                cost: next,
                key: Some((cell, k)),
                parent: Some(label),
            });
        }
    }
    let mut at = arrived?;
    let mut steps = vec![to.visit.clone(), complex.cells[to.cell].cell.clone()];
    while let (Some(previous), Some((left, k))) = (labels[at].parent, labels[at].key) {
        steps.push(complex.portals(left)[k].piece.clone());
        steps.push(complex.cells[labels[previous].cell].cell.clone());
        at = previous;
    }
    steps.reverse();
    Some(steps)
}

/// Nearest-neighbour order of `points` starting nearest to `origin`.
pub(super) fn nearest_neighbour(origin: &[f64], points: &[Vec<f64>]) -> Vec<usize> {
    let mut left: Vec<usize> = (0..points.len()).collect();
    let mut order = Vec::with_capacity(points.len());
    let mut here = origin.to_vec();
    while !left.is_empty() {
        let (k, _) = left
            .iter()
            .enumerate()
            .min_by(|a, b| {
                max_axis_distance(&here, &points[*a.1])
                    .total_cmp(&max_axis_distance(&here, &points[*b.1]))
            })
            .expect("left is not empty");
        let next = left.remove(k);
        here = points[next].clone();
        order.push(next);
    }
    order
}

/// Improves a closed tour by 2-opt moves until none shortens it.
pub(super) fn two_opt(
    points: &[Vec<f64>],
    tour: &mut [usize],
    deadline: Option<std::time::Instant>,
) {
    let n = tour.len();
    if n < 4 {
        return;
    }
    // An improvement only: it stops at the deadline or after this many
    // comparisons, and the tour stays a tour.
    let mut budget: usize = 200_000_000;
    let mut improved = true;
    let mut rounds = 0;
    while improved && rounds < 100 {
        improved = false;
        rounds += 1;
        for i in 0..n - 1 {
            budget = budget.saturating_sub(n);
            if budget == 0 || deadline.is_some_and(|t| std::time::Instant::now() > t) {
                return;
            }
            for j in i + 2..n {
                let (a, b, c, e) = (i, i + 1, j, (j + 1) % n);
                if e == a {
                    continue;
                }
                let d = |x: usize, y: usize| max_axis_distance(&points[tour[x]], &points[tour[y]]);
                if d(a, c) + d(b, e) < d(a, b) + d(c, e) - 1e-12 {
                    tour[b..=c].reverse();
                    improved = true;
                }
            }
        }
    }
}

/// Where a way at `here` crosses `piece`, as `crossing` says, towards `visit`.
fn crossed(here: &[f64], piece: &Cell, visit: &Cell, crossing: Crossing) -> Vec<f64> {
    let nearest = clamped(here, piece);
    if crossing == Crossing::Nearest {
        return nearest;
    }
    let step = max_axis_distance(here, &nearest);
    let aim = clamped(here, visit);
    (0..here.len())
        .map(|j| {
            // Never empty: the nearest point lies in both.
            let lo = piece.lo[j].max(here[j] - step);
            let hi = piece.hi[j].min(here[j] + step);
            aim[j].clamp(lo.min(nearest[j]), hi.max(nearest[j]))
        })
        .collect()
}

/// The length of a leg from `from`: the largest-axis length of a path with
/// one point in each of its passages, then one in its visit, each point
/// pulled in turn towards the middle of its neighbours (the last towards
/// the point before it) where that makes the path no longer. Through the passages' centres instead, a leg
/// through wide cells measured up to twice its length, and the open path
/// was ordered by that. With `end`, the point in the visit is that one:
/// the next leg starts there, so a path of legs is measured as it is run
/// (to the visit's nearest point instead, the open path through the eight
/// large goals of `tests/data/worlds/mc-small-seed-1049.json` was measured
/// 8.1 and ran 16.1 s).
pub(super) fn leg_length(from: &[f64], steps: &[Cell], end: Option<&[f64]>) -> f64 {
    let boxes: Vec<&Cell> = steps.iter().skip(1).step_by(2).collect();
    let mut points: Vec<Vec<f64>> = boxes.iter().map(|b| b.center()).collect();
    let free = match (end, points.last_mut()) {
        (Some(end), Some(last)) => {
            *last = end.to_vec();
            points.len() - 1
        }
        _ => points.len(),
    };
    for _ in 0..LEG_SMOOTHING {
        for i in 0..free {
            let before = if i == 0 { from } else { &points[i - 1] };
            let aim: Vec<f64> = match points.get(i + 1) {
                Some(after) => before
                    .iter()
                    .zip(after)
                    .map(|(b, a)| (b + a) / 2.0)
                    .collect(),
                None => before.to_vec(),
            };
            let b = boxes[i];
            let moved = clamped(&aim, b);
            // Kept only where the path gets no longer, so it never does.
            let cost = |p: &[f64]| {
                max_axis_distance(before, p)
                    + points.get(i + 1).map_or(0.0, |a| max_axis_distance(p, a))
            };
            if cost(&moved) <= cost(&points[i]) {
                points[i] = moved;
            }
        }
    }
    let mut here = from;
    let mut length = 0.0;
    for p in &points {
        length += max_axis_distance(here, p);
        here = p;
    }
    length
}

/// Rounds of pulling a leg's points straight in [`leg_length`].
const LEG_SMOOTHING: usize = 8;

/// The points of the visits of `order`, each in its visit box, that make
/// the straight open path from `origin` through them in that order
/// shortest by largest-axis distance: a linear program (Clarabel), with per
/// leg `t_k` at least every axis's displacement, minimising the sum of the
/// `t_k`. Exact where the straight legs miss the obstacles; elsewhere the
/// caller measures the legs round them. `None` when the solver does not
/// report a solution. `order` holds every visit of `recur` once; the points
/// are returned by visit.
pub(super) fn placed_exactly(
    origin: &[f64],
    order: &[usize],
    recur: &[Station],
) -> Option<Vec<Vec<f64>>> {
    use clarabel::solver::SupportedConeT;
    debug_assert_eq!(order.len(), recur.len());
    let (m, d) = (order.len(), origin.len());
    let point = |k: usize, j: usize| k * d + j;
    let time = |k: usize| m * d + k;
    let variables = m * d + m;
    let mut triplets = Vec::with_capacity(m * d * 6 + 2 * m * d);
    let mut b = Vec::with_capacity(4 * m * d);
    // |p_k - p_{k-1}| <= t_k on every axis, p_{-1} the origin.
    for k in 0..m {
        for (j, &from) in origin.iter().enumerate() {
            for sign in [1.0, -1.0] {
                let row = b.len();
                triplets.push((row, point(k, j), sign));
                triplets.push((row, time(k), -1.0));
                match k {
                    0 => b.push(sign * from),
                    _ => {
                        triplets.push((row, point(k - 1, j), -sign));
                        b.push(0.0);
                    }
                }
            }
        }
    }
    // Each point in its visit box.
    for (k, &v) in order.iter().enumerate() {
        let visit = &recur[v].visit;
        for j in 0..d {
            triplets.push((b.len(), point(k, j), 1.0));
            b.push(visit.hi[j]);
            triplets.push((b.len(), point(k, j), -1.0));
            b.push(-visit.lo[j]);
        }
    }
    let a = crate::sparse::csc(b.len(), variables, &mut triplets);
    let p = crate::sparse::csc(variables, variables, &mut []);
    let mut q = vec![0.0; variables];
    q[m * d..].fill(1.0);
    let cones = [SupportedConeT::NonnegativeConeT(b.len())];
    let x = crate::sparse::solve(&p, &q, &a, &b, &cones, PLACEMENT_ITERATIONS)?;
    // Clarabel keeps its constraints to a tolerance: the points are put
    // back in their boxes exactly.
    let mut points = vec![Vec::new(); recur.len()];
    for (k, &v) in order.iter().enumerate() {
        let p: Vec<f64> = (0..d).map(|j| x[point(k, j)]).collect();
        points[v] = clamped(&p, &recur[v].visit);
    }
    Some(points)
}

/// Clarabel's iterations for [`placed_exactly`]; past them it gives no
/// points, and the places found by moving each visit in turn stand.
const PLACEMENT_ITERATIONS: u32 = 100;

/// Most points [`shortest_open_path`] orders exactly.
pub(super) const EXACT_PATH_POINTS: usize = 12;

/// The order of `n` stops that makes the path from an origin through all
/// of them shortest, with `first(k)` the cost from the origin to stop `k`
/// and `between(a, b)` from stop `a` to stop `b`; found exactly by dynamic
/// programming over subsets (Held and Karp); `None` beyond
/// [`EXACT_PATH_POINTS`] stops.
pub(super) fn shortest_open_path(
    n: usize,
    first: impl Fn(usize) -> f64,
    between: impl Fn(usize, usize) -> f64,
) -> Option<Vec<usize>> {
    if n == 0 || n > EXACT_PATH_POINTS {
        return None;
    }
    let full = (1usize << n) - 1;
    // cost[set][last]: the shortest path from the origin through `set`, ending at `last`.
    let mut cost = vec![vec![f64::INFINITY; n]; 1 << n];
    let mut from = vec![vec![usize::MAX; n]; 1 << n];
    for k in 0..n {
        cost[1 << k][k] = first(k);
    }
    for set in 1..=full {
        for last in 0..n {
            let here = cost[set][last];
            if set >> last & 1 == 0 || !here.is_finite() {
                continue;
            }
            for next in 0..n {
                if set >> next & 1 == 1 {
                    continue;
                }
                let (wider, through) = (set | 1 << next, here + between(last, next));
                if through < cost[wider][next] {
                    cost[wider][next] = through;
                    from[wider][next] = last;
                }
            }
        }
    }
    let mut last = (0..n).min_by(|&a, &b| cost[full][a].total_cmp(&cost[full][b]))?;
    let (mut set, mut order) = (full, vec![last]);
    while set.count_ones() > 1 {
        let previous = from[set][last];
        set &= !(1 << last);
        last = previous;
        order.push(last);
    }
    order.reverse();
    Some(order)
}

/// Most work (states times moves) [`touching_open_path`] may do.
const TOUCHING_WORK: usize = 5_000_000;

/// Most places per visit [`touching_open_path`] considers.
const TOUCHING_PLACES: usize = 16;

/// How much longer than straight the way from a place (`None`: the
/// origin), at a point, to another place is.
pub(super) type Detour<'a> = dyn FnMut(Option<&Station>, &[f64], &Station) -> f64 + 'a;

/// Most pairs of places whose detours [`touching_open_path`] asks for.
const DETOUR_PAIRS: usize = 1024;

/// An open path from `origin` through one place of every visit, each place
/// entered at its point nearest the point before (a visit needs only to
/// touch its goal): a dynamic program over (visits made, last place), each
/// state keeping its shortest way, by largest-axis lengths. Which places and
/// which order go together is chosen at once, so a visit may be made where
/// it suits the path rather than where it suits a tour. A way from one
/// place (`None`: the origin) to another costs its straight length plus
/// `detour(from, point, to)`, asked at most once per pair of places, from
/// the point of `from` nearest the origin, and only for the ways the best
/// path may take (with up to [`DETOUR_PAIRS`] pairs; beyond, none): how much
/// longer than straight the way round obstacles is. Returns the
/// order and, per visit, the place and point chosen; `None` beyond
/// [`EXACT_PATH_POINTS`] visits.
///
/// Only the first places of a visit are considered, as many as keep the
/// work within [`TOUCHING_WORK`] (at most [`TOUCHING_PLACES`]).
pub(super) fn touching_open_path(
    origin: &[f64],
    places: &[Vec<Station>],
    detour: &mut Detour,
) -> Option<(Vec<usize>, Vec<Station>)> {
    let n = places.len();
    if n == 0 || n > EXACT_PATH_POINTS {
        return None;
    }
    let per_visit = ((TOUCHING_WORK as f64 / (1usize << n) as f64).sqrt() / n as f64) as usize;
    let per_visit = per_visit.clamp(1, TOUCHING_PLACES);
    // Nodes: (visit, place), flattened.
    let nodes: Vec<(usize, &Station)> = places
        .iter()
        .enumerate()
        .flat_map(|(k, p)| p.iter().take(per_visit).map(move |s| (k, s)))
        .collect();
    let m = nodes.len();
    let asks = m * (m + 1) <= DETOUR_PAIRS;
    let mut detour = |from: Option<&Station>, to: &Station| -> f64 {
        let point = from.map_or(origin.to_vec(), |f| clamped(origin, &f.visit));
        detour(from, &point, to).max(0.0)
    };
    // Detours are asked for as the program's best path needs them: it runs
    // with those known (the others taken as none, a lower bound), and asks
    // for the unknown ones on its best path; once every way on that path is
    // known, no path is shorter with all of them known. Once the rounds
    // have done TOUCHING_WORK in all, the rest are asked for at once.
    let mut from_origin: Vec<Option<f64>> = vec![if asks { None } else { Some(0.0) }; m];
    let mut between: Vec<Vec<Option<f64>>> = nodes
        .iter()
        .map(|&(k, _)| {
            nodes
                .iter()
                .map(|&(l, _)| (k == l || !asks).then_some(0.0))
                .collect()
        })
        .collect();
    let full = (1usize << n) - 1;
    let state = |set: usize, node: usize| set * m + node;
    let round_work = (full + 1) * m * m;
    let mut work = 0;
    let (point, path) = loop {
        work += round_work;
        if work > TOUCHING_WORK {
            for (i, &(_, a)) in nodes.iter().enumerate() {
                from_origin[i].get_or_insert_with(|| detour(None, a));
                for (j, &(_, b)) in nodes.iter().enumerate() {
                    between[i][j].get_or_insert_with(|| detour(Some(a), b));
                }
            }
        }
        let mut cost = vec![f64::INFINITY; (full + 1) * m];
        let mut point: Vec<Vec<f64>> = vec![Vec::new(); (full + 1) * m];
        let mut parent = vec![usize::MAX; (full + 1) * m];
        for (i, (k, station)) in nodes.iter().enumerate() {
            cost[state(1 << k, i)] = gap(origin, &station.visit) + from_origin[i].unwrap_or(0.0);
            point[state(1 << k, i)] = clamped(origin, &station.visit);
        }
        for set in 1..=full {
            for (i, &(k, _)) in nodes.iter().enumerate() {
                let here = state(set, i);
                if set >> k & 1 == 0 || !cost[here].is_finite() {
                    continue;
                }
                for (j, &(l, next)) in nodes.iter().enumerate() {
                    if set >> l & 1 == 1 {
                        continue;
                    }
                    let through =
                        cost[here] + gap(&point[here], &next.visit) + between[i][j].unwrap_or(0.0);
                    let there = state(set | 1 << l, j);
                    if through < cost[there] {
                        cost[there] = through;
                        point[there] = clamped(&point[here], &next.visit);
                        parent[there] = here;
                    }
                }
            }
        }
        // The best path's states, from the origin's on, and its ways whose
        // detours are not known yet.
        let last = (0..m).min_by(|&a, &b| cost[state(full, a)].total_cmp(&cost[state(full, b)]))?;
        let mut path: Vec<usize> = std::iter::successors(Some(state(full, last)), |&at| {
            (parent[at] != usize::MAX).then_some(parent[at])
        })
        .collect();
        path.reverse();
        let mut unknown = false;
        for (w, &at) in path.iter().enumerate() {
            let before = w.checked_sub(1).map(|v| path[v] % m);
            let known = match before {
                None => &mut from_origin[at % m],
                Some(b) => &mut between[b][at % m],
            };
            if known.is_none() {
                *known = Some(detour(before.map(|b| nodes[b].1), nodes[at % m].1));
                unknown = true;
            }
        }
        if !unknown {
            break (point, path);
        }
    };
    let mut chosen: Vec<Option<Station>> = vec![None; n];
    let mut order = Vec::with_capacity(n);
    for at in path {
        let (k, station) = nodes[at % m];
        order.push(k);
        chosen[k] = Some(Station {
            point: point[at].clone(),
            ..station.clone()
        });
    }
    let chosen = chosen.into_iter().collect::<Option<Vec<Station>>>()?;
    Some((order, chosen))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Every order, tried: the oracle for the dynamic program.
    fn brute_force(origin: &[f64], points: &[Vec<f64>]) -> f64 {
        fn walk(here: &[f64], left: &mut Vec<Vec<f64>>) -> f64 {
            if left.is_empty() {
                return 0.0;
            }
            let mut best = f64::INFINITY;
            for k in 0..left.len() {
                let p = left.remove(k);
                best = best.min(max_axis_distance(here, &p) + walk(&p, left));
                left.insert(k, p);
            }
            best
        }
        walk(origin, &mut points.to_vec())
    }

    proptest! {
        #[test]
        fn the_exact_open_path_is_the_shortest_of_all_orders(
            origin in prop::collection::vec(-10.0..10.0f64, 2),
            points in prop::collection::vec(prop::collection::vec(-10.0..10.0f64, 2), 1..7),
        ) {
            let order = shortest_open_path(
                points.len(),
                |k| max_axis_distance(&origin, &points[k]),
                |a, b| max_axis_distance(&points[a], &points[b]),
            )
            .expect("few points");
            let mut sorted = order.clone();
            sorted.sort_unstable();
            prop_assert_eq!(sorted, (0..points.len()).collect::<Vec<_>>());
            let length = max_axis_distance(&origin, &points[order[0]])
                + order.windows(2).map(|w| max_axis_distance(&points[w[0]], &points[w[1]])).sum::<f64>();
            prop_assert!((length - brute_force(&origin, &points)).abs() < 1e-9);
        }

        /// A leg's length lies between the distance to its visit's box and
        /// the length through its passages' centres (which it replaces).
        #[test]
        fn a_leg_is_no_longer_than_through_centres_nor_shorter_than_straight(
            from in prop::collection::vec(-10.0..10.0f64, 2),
            corners in prop::collection::vec(
                (prop::collection::vec(-10.0..10.0f64, 2), prop::collection::vec(0.0..5.0f64, 2)),
                1..6,
            ),
        ) {
            let boxes: Vec<Cell> = corners
                .iter()
                .map(|(lo, size)| Cell {
                    lo: lo.clone(),
                    hi: lo.iter().zip(size).map(|(l, s)| l + s).collect(),
                })
                .collect();
            // Cells between the passages are not measured: any box will do.
            let mut steps = vec![boxes[0].clone()];
            for b in &boxes {
                steps.push(b.clone());
                steps.push(b.clone());
            }
            let length = leg_length(&from, &steps, None);
            let mut here = from.clone();
            let mut through_centres = 0.0;
            for b in &boxes {
                through_centres += max_axis_distance(&here, &b.center());
                here = b.center();
            }
            let visit = boxes.last().expect("one box at least");
            let straight = (0..2)
                .map(|j| (visit.lo[j] - from[j]).max(from[j] - visit.hi[j]).max(0.0))
                .fold(0.0, f64::max);
            prop_assert!(length <= through_centres + 1e-9, "{length} > {through_centres}");
            prop_assert!(length >= straight - 1e-9, "{length} < {straight}");
            // Ending at a point of the visit: no shorter than straight to
            // it, no longer than through the centres and then to it.
            let end: Vec<f64> = visit
                .lo
                .iter()
                .zip(&visit.hi)
                .map(|(l, h)| (3.0 * l + h) / 4.0)
                .collect();
            let to_end = leg_length(&from, &steps, Some(&end));
            let mut here = from.clone();
            let mut through_centres_to_end = 0.0;
            for b in &boxes[..boxes.len() - 1] {
                through_centres_to_end += max_axis_distance(&here, &b.center());
                here = b.center();
            }
            through_centres_to_end += max_axis_distance(&here, &end);
            prop_assert!(
                to_end <= through_centres_to_end + 1e-9,
                "{to_end} > {through_centres_to_end}"
            );
            prop_assert!(to_end >= max_axis_distance(&from, &end) - 1e-9);
        }

        /// The placed points lie in their boxes and make a path no longer
        /// than through any points of a lattice on the boxes (every choice of
        /// one point per box, tried); with one box, exactly the distance to it.
        #[test]
        fn the_placed_points_make_the_shortest_path_in_their_order(
            origin in prop::collection::vec(-10.0..10.0f64, 2),
            corners in prop::collection::vec(
                (
                    prop::collection::vec(-10.0..10.0f64, 2),
                    prop::collection::vec(prop_oneof![Just(0.0), 0.0..5.0f64], 2),
                ),
                1..4,
            ),
        ) {
            let recur: Vec<Station> = corners
                .iter()
                .map(|(lo, size)| {
                    let visit = Cell {
                        lo: lo.clone(),
                        hi: lo.iter().zip(size).map(|(l, s)| l + s).collect(),
                    };
                    Station { cell: 0, point: visit.center(), visit }
                })
                .collect();
            let order: Vec<usize> = (0..recur.len()).rev().collect();
            let points = placed_exactly(&origin, &order, &recur).expect("a feasible program");
            let length_of = |points: &[Vec<f64>]| {
                let mut here = origin.as_slice();
                let mut length = 0.0;
                for &k in &order {
                    length += max_axis_distance(here, &points[k]);
                    here = &points[k];
                }
                length
            };
            for (p, s) in points.iter().zip(&recur) {
                prop_assert!((0..2).all(|j| s.visit.lo[j] <= p[j] && p[j] <= s.visit.hi[j]));
            }
            let placed = length_of(&points);
            // Every choice of lattice points, one per box.
            const SIDE: usize = 5;
            let lattice = |s: &Station| -> Vec<Vec<f64>> {
                let at = |j: usize, i: usize| {
                    let share = i as f64 / (SIDE - 1) as f64;
                    s.visit.lo[j] + (s.visit.hi[j] - s.visit.lo[j]) * share
                };
                (0..SIDE * SIDE).map(|i| vec![at(0, i % SIDE), at(1, i / SIDE)]).collect()
            };
            let lattices: Vec<Vec<Vec<f64>>> = recur.iter().map(lattice).collect();
            let mut choice = vec![0usize; recur.len()];
            loop {
                let chosen: Vec<Vec<f64>> =
                    choice.iter().zip(&lattices).map(|(&i, l)| l[i].clone()).collect();
                let through = length_of(&chosen);
                // To Clarabel's tolerance.
                prop_assert!(placed <= through + 1e-6 * (1.0 + through), "{placed} > {through}");
                let Some(k) = (0..choice.len()).find(|&k| choice[k] + 1 < SIDE * SIDE) else {
                    break;
                };
                choice[k] += 1;
                choice[..k].fill(0);
            }
            if recur.len() == 1 {
                let visit = &recur[0].visit;
                let gap = (0..2)
                    .map(|j| (visit.lo[j] - origin[j]).max(origin[j] - visit.hi[j]).max(0.0))
                    .fold(0.0, f64::max);
                prop_assert!((placed - gap).abs() < 1e-6 * (1.0 + gap), "{placed} against {gap}");
            }
        }

        /// Crossing towards the visit lands in the passage, no farther (by
        /// the largest-axis distance) than its nearest point, and on every
        /// axis no farther from the visit.
        #[test]
        fn crossing_towards_the_visit_is_no_longer_and_no_farther_from_it(
            here in prop::collection::vec(-10.0..10.0f64, 3),
            piece in prop::collection::vec((-10.0..10.0f64, 0.0..4.0f64), 3),
            visit in prop::collection::vec((-10.0..10.0f64, 0.0..4.0f64), 3),
            flat in 0..4usize,
        ) {
            let cell = |sides: &[(f64, f64)]| Cell {
                lo: sides.iter().map(|s| s.0).collect(),
                hi: sides.iter().map(|s| s.0 + s.1).collect(),
            };
            let mut piece = cell(&piece);
            if flat < 3 {
                piece.hi[flat] = piece.lo[flat]; // a passage is often a face
            }
            let visit = cell(&visit);
            let nearest = crossed(&here, &piece, &visit, Crossing::Nearest);
            let toward = crossed(&here, &piece, &visit, Crossing::TowardVisit);
            let aim = clamped(&here, &visit);
            for j in 0..3 {
                prop_assert!(piece.lo[j] <= toward[j] && toward[j] <= piece.hi[j]);
                prop_assert!((toward[j] - aim[j]).abs() <= (nearest[j] - aim[j]).abs() + 1e-12);
            }
            let step = max_axis_distance(&here, &nearest);
            prop_assert!(max_axis_distance(&here, &toward) <= step + 1e-12);
        }

        /// Where no straight way meets an obstacle, detours are asked only
        /// for the ways of the best path: one per visit (all pairs of
        /// places were asked before).
        #[test]
        fn detours_are_asked_only_for_the_ways_of_the_best_path(
            (origin, places) in point_visits(),
        ) {
            let mut asked = 0;
            let (_, chosen) =
                touching_open_path(&origin, &places, &mut |_, _, _| {
                    asked += 1;
                    0.0
                })
                .expect("few visits");
            prop_assert_eq!(asked, places.len());
            prop_assert_eq!(chosen.len(), places.len());
        }

        /// With every place a point, where a place is entered does not
        /// depend on the way there, and the program is exact: no order of
        /// the visits and choice of their places is shorter, detours
        /// included.
        #[test]
        fn touching_points_is_the_shortest_of_all_orders_and_places(
            (origin, places) in point_visits(),
        ) {
            let (order, chosen) =
                touching_open_path(&origin, &places, &mut |from, _, to| detour(from, to))
                    .expect("few visits");
            prop_assert_eq!(sorted(&order), (0..places.len()).collect::<Vec<_>>());
            let length = open_length(&origin, &order, &chosen);
            let best = every_order_and_place(&origin, None, &places);
            prop_assert!((length - best).abs() < 1e-9, "{length} against {best}");
        }

        /// Any boxes: one place of every visit, each entered at a point of
        /// its box, in some order of the visits.
        #[test]
        fn touching_boxes_chooses_a_point_of_a_place_of_every_visit(
            origin in prop::collection::vec(-10i32..=10, 2),
            visits in prop::collection::vec(
                prop::collection::vec(
                    (prop::collection::vec(-10i32..=10, 2), prop::collection::vec(0i32..=4, 2)),
                    1..4,
                ),
                1..6,
            ),
        ) {
            let origin: Vec<f64> = origin.into_iter().map(f64::from).collect();
            let places: Vec<Vec<Station>> = visits
                .iter()
                .map(|boxes| {
                    boxes
                        .iter()
                        .map(|(lo, size)| {
                            let hi: Vec<i32> = lo.iter().zip(size).map(|(l, s)| l + s).collect();
                            point_station(lo, &hi)
                        })
                        .collect()
                })
                .collect();
            let (order, chosen) = touching_open_path(&origin, &places, &mut |_, _, _| 0.0).expect("few visits");
            prop_assert_eq!(sorted(&order), (0..places.len()).collect::<Vec<_>>());
            for (k, station) in chosen.iter().enumerate() {
                let place = places[k]
                    .iter()
                    .find(|p| p.cell == station.cell)
                    .expect("a place of its own visit");
                prop_assert_eq!(&place.visit, &station.visit);
                let b = &station.visit;
                prop_assert!((0..2).all(|j| b.lo[j] <= station.point[j] && station.point[j] <= b.hi[j]));
            }
        }
    }

    /// An origin and up to four visits of up to three places each, every
    /// place an integer point.
    fn point_visits() -> impl Strategy<Value = (Vec<f64>, Vec<Vec<Station>>)> {
        let point = || prop::collection::vec(-10i32..=10, 2);
        (
            point(),
            prop::collection::vec(prop::collection::vec(point(), 1..4), 1..5),
        )
            .prop_map(|(origin, visits)| {
                let places = visits
                    .iter()
                    .map(|points| points.iter().map(|p| point_station(p, p)).collect())
                    .collect();
                (origin.into_iter().map(f64::from).collect(), places)
            })
    }

    /// A station whose place is the box from `lo` to `hi`; its cell number
    /// names the place.
    fn point_station(lo: &[i32], hi: &[i32]) -> Station {
        thread_local!(static NEXT: std::cell::Cell<usize> = const { std::cell::Cell::new(0) });
        let visit = Cell {
            lo: lo.iter().map(|&x| f64::from(x)).collect(),
            hi: hi.iter().map(|&x| f64::from(x)).collect(),
        };
        Station {
            cell: NEXT.with(|n| n.replace(n.get() + 1)),
            point: visit.center(),
            visit,
        }
    }

    fn sorted(order: &[usize]) -> Vec<usize> {
        let mut sorted = order.to_vec();
        sorted.sort_unstable();
        sorted
    }

    /// A detour of 0 to 4 by the pair of places (`None`: the origin).
    fn detour(from: Option<&Station>, to: &Station) -> f64 {
        let a = from.map_or(1000, |s| s.cell);
        ((a * 7 + to.cell * 3) % 5) as f64
    }

    /// The length of the path from `origin` through the chosen points of
    /// the visits in `order`: largest-axis, detours included.
    fn open_length(origin: &[f64], order: &[usize], chosen: &[Station]) -> f64 {
        let (mut here, mut from) = (origin, None);
        let mut length = 0.0;
        for &k in order {
            length += max_axis_distance(here, &chosen[k].point) + detour(from, &chosen[k]);
            (here, from) = (&chosen[k].point, Some(&chosen[k]));
        }
        length
    }

    /// The oracle: every order of the visits and every choice of their
    /// (point) places, tried, from `here` (at place `from`).
    fn every_order_and_place(here: &[f64], from: Option<&Station>, places: &[Vec<Station>]) -> f64 {
        if places.is_empty() {
            return 0.0;
        }
        let mut best = f64::INFINITY;
        for k in 0..places.len() {
            let mut left = places.to_vec();
            for place in left.remove(k) {
                let way = max_axis_distance(here, &place.point) + detour(from, &place);
                best = best.min(way + every_order_and_place(&place.point, Some(&place), &left));
            }
        }
        best
    }
}
