//! Routes over the free cells of a reach-mode decomposition: A* between
//! visits with a Euclidean heuristic, a visiting order by nearest
//! neighbour and 2-opt, and for up to 12 visits the exact shortest open
//! path (Held-Karp) by the lengths of the legs.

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
    cell: usize,
}

impl Eq for Entry {}

impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .estimate
            .total_cmp(&self.estimate)
            .then_with(|| other.cell.cmp(&self.cell))
    }
}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// The cells and portal pieces from `from` to `to.cell`, ending with the
/// visit cell; `None` if `to` is not reachable.
///
/// A* over cells: moving between neighbours costs the path length from centre
/// to the portal's centre to the next centre; the heuristic is the straight-line
/// distance to the visit point, which never overestimates.
pub(super) fn leg(complex: &CellComplex, from: usize, to: &Station) -> Option<Vec<Cell>> {
    let center = |c: usize| complex.cells[c].cell.center();
    let target_center = center(to.cell);
    let mut best: HashMap<usize, f64> = HashMap::from([(from, 0.0)]);
    let mut parent: HashMap<usize, (usize, Cell)> = HashMap::new();
    let mut open = BinaryHeap::from([Entry {
        estimate: euclidean(&center(from), &to.point),
        cell: from,
    }]);
    while let Some(Entry { cell, .. }) = open.pop() {
        if cell == to.cell {
            break;
        }
        let here = center(cell);
        let cost = best[&cell];
        for portal in complex.portals(cell) {
            let via = portal.piece.center();
            let next = cost + euclidean(&here, &via) + euclidean(&via, &center(portal.to));
            if best.get(&portal.to).is_none_or(|&b| next < b) {
                best.insert(portal.to, next);
                parent.insert(portal.to, (cell, portal.piece.clone()));
                let remaining = euclidean(&center(portal.to), &to.point)
                    .min(euclidean(&center(portal.to), &target_center));
                open.push(Entry {
                    estimate: next + remaining,
                    cell: portal.to,
                });
            }
        }
    }
    if !best.contains_key(&to.cell) {
        return None;
    }
    let mut steps = vec![to.visit.clone(), complex.cells[to.cell].cell.clone()];
    let mut at = to.cell;
    while at != from {
        let (previous, piece) = parent[&at].clone();
        steps.push(piece);
        steps.push(complex.cells[previous].cell.clone());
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

/// The length of a leg from `from`: the largest-axis length of a path with
/// one point in each of its passages, then one in its visit, each point
/// pulled in turn towards the middle of its neighbours (the last towards
/// the point before it) where that makes the path no longer. Through the passages' centres instead, a leg
/// through wide cells measured up to twice its length, and the open path
/// was ordered by that.
pub(super) fn leg_length(from: &[f64], steps: &[Cell]) -> f64 {
    let boxes: Vec<&Cell> = steps.iter().skip(1).step_by(2).collect();
    let mut points: Vec<Vec<f64>> = boxes.iter().map(|b| b.center()).collect();
    for _ in 0..LEG_SMOOTHING {
        for i in 0..points.len() {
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
            let moved: Vec<f64> = (0..aim.len())
                .map(|j| aim[j].clamp(b.lo[j], b.hi[j]))
                .collect();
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
            let length = leg_length(&from, &steps);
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
        }
    }
}
