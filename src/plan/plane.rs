//! Waypoints for a lasso of polygon cells in the plane, and exact
//! certificates for the segments between them.
//!
//! Each cell gets the mean of its vertices, rounded to floating point, as its
//! waypoint when the rounded point still lies in the cell (read exactly); a
//! face whose point rounds out of it (a slanted edge, say) is passed through
//! without one. Every segment is then read as exact rationals: it must stay
//! in Y, miss every closed obstacle, and see the regions in the order of the
//! cells it stands for (up to repetition), so the run's word is the lasso's.

use super::{Corridor, PlanError, Polyline, SegmentCertificate, Waypoint};
use crate::abstraction::plane::{cell_contains, to_f64, Point, Q};
use crate::certificate::{ExactCell, PlaneLasso};
use crate::geometry::Polytope;

/// The world a plane plan is checked against.
pub struct PlaneWorld<'a> {
    /// Y.
    pub workspace: &'a Polytope,
    /// The regions the formula names.
    pub regions: &'a [&'a Polytope],
    /// Obstacles.
    pub obstacles: &'a [&'a Polytope],
}

fn exact(x: f64) -> Option<Q> {
    Q::from_f64(x)
}

fn point_of(y: &[f64]) -> Option<Point> {
    Some([exact(*y.first()?)?, exact(*y.get(1)?)?])
}

fn read(cell: &ExactCell) -> Option<Vec<Point>> {
    cell.vertices
        .iter()
        .map(|[x, y]| Some([x.parse().ok()?, y.parse().ok()?]))
        .collect()
}

/// The closed parameter interval `[t0, t1]` of `p + t (q - p)`, `t` in
/// [0, 1], inside the closed polytope; `None` when empty or unreadable.
fn inside_interval(p: &Point, q: &Point, poly: &Polytope) -> Option<(Q, Q)> {
    let (mut lo, mut hi) = (Q::zero(), Q::one());
    for (row, &k) in poly.h.iter().zip(&poly.k) {
        let a = [exact(row[0])?, exact(row[1])?];
        let at = |y: &Point| &a[0] * &y[0] + &a[1] * &y[1];
        // a . (p + t d) <= k  <=>  t (a . d) <= k - a . p
        let slope = at(q) - at(p);
        let room = exact(k)? - at(p);
        if slope.is_zero() {
            if room.is_negative() {
                return None;
            }
        } else if slope.is_positive() {
            hi = hi.min(room / slope);
        } else {
            lo = lo.max(room / slope);
        }
    }
    (lo <= hi).then_some((lo, hi))
}

/// The labels (indices of regions) the segment from `p` to `q` passes
/// through, in order, without repeats.
fn word_along(p: &Point, q: &Point, regions: &[&Polytope]) -> Option<Vec<Vec<usize>>> {
    let spans: Vec<Option<(Q, Q)>> = regions.iter().map(|r| inside_interval(p, q, r)).collect();
    let mut cuts: Vec<Q> = vec![Q::zero(), Q::one()];
    cuts.extend(
        spans
            .iter()
            .flatten()
            .flat_map(|(a, b)| [a.clone(), b.clone()]),
    );
    cuts.sort();
    cuts.dedup();
    let two = Q::integer(2);
    let mut samples: Vec<Q> = Vec::with_capacity(2 * cuts.len());
    for (i, t) in cuts.iter().enumerate() {
        if i > 0 {
            samples.push((&cuts[i - 1] + t) / &two);
        }
        samples.push(t.clone());
    }
    let mut word: Vec<Vec<usize>> = Vec::new();
    for t in samples {
        let label: Vec<usize> = (0..regions.len())
            .filter(|&r| spans[r].as_ref().is_some_and(|(a, b)| *a <= t && t <= *b))
            .collect();
        if word.last() != Some(&label) {
            word.push(label);
        }
    }
    Some(word)
}

/// The regions holding the relative interior of a cell (all of it, as the
/// decomposition guarantees), read at its vertices' mean.
fn label_of(cell: &[Point], regions: &[&Polytope]) -> Vec<usize> {
    let mean = mean(cell);
    (0..regions.len())
        .filter(|&r| inside_interval(&mean, &mean, regions[r]).is_some())
        .collect()
}

fn mean(cell: &[Point]) -> Point {
    let n = Q::integer(cell.len() as i64);
    let sum = |k: usize| {
        cell.iter()
            .map(|v| v[k].clone())
            .fold(Q::zero(), |s, v| s + v)
    };
    [sum(0) / &n, sum(1) / &n]
}

/// How far from a face's mean, as shares of the way to its neighbours'
/// means, the points that cross it are tried.
const NEAR_SHARES: [f64; 4] = [1e-2, 1e-4, 1e-6, 1e-8];

/// Most waypoints one shortcut may skip.
const MAX_SHORTCUT: usize = 16;

/// A polyline through a plane lasso, every segment certified exactly.
///
/// # Errors
/// [`PlanError::Uncertified`] when a segment fails its check (a waypoint
/// that cannot be placed in floating point where the word needs it).
pub fn plane_polyline(
    lasso: &PlaneLasso,
    start: &[f64],
    world: &PlaneWorld,
) -> Result<Polyline, PlanError> {
    let cells: Vec<Vec<Point>> = lasso
        .prefix
        .iter()
        .chain(&lasso.cycle)
        .chain(lasso.cycle.first())
        .map(read)
        .collect::<Option<_>>()
        .ok_or(PlanError::Uncertified(0))?;
    let labels: Vec<Vec<usize>> = cells.iter().map(|c| label_of(c, world.regions)).collect();
    let split = lasso.prefix.len();
    let last = cells.len() - 1;
    // Whether the segment between waypoints of cells i <= j is certified.
    let certified = |a: &[f64; 2], b: &[f64; 2], i: usize, j: usize| {
        let (Some(p), Some(q)) = (point_of(a), point_of(b)) else {
            return false;
        };
        let in_y = inside_interval(&p, &q, world.workspace)
            .is_some_and(|(lo, hi)| lo.is_zero() && hi == Q::one());
        let free = world
            .obstacles
            .iter()
            .all(|o| inside_interval(&p, &q, o).is_none());
        let mut expected: Vec<Vec<usize>> = Vec::new();
        for label in &labels[i..=j] {
            if expected.last() != Some(label) {
                expected.push(label.clone());
            }
        }
        in_y && free && word_along(&p, &q, world.regions) == Some(expected)
    };
    let placed = |k: usize, y: [f64; 2]| point_of(&y).is_some_and(|p| cell_contains(&cells[k], &p));
    // Waypoints: the start for the first cell, then each cell's rounded
    // mean where it stays in the cell. A face whose mean rounds out of it
    // is crossed between two points of its neighbours close to that mean.
    let mut kept: Vec<(usize, [f64; 2])> = vec![(0, [start[0], start[1]])];
    for k in 1..cells.len() {
        let centre = mean(&cells[k]);
        let rounded = to_f64(&centre);
        if placed(k, rounded) {
            kept.push((k, rounded));
            continue;
        }
        if k == split || k == last {
            // The cycle closes on this cell's waypoint.
            return Err(PlanError::Uncertified(kept.len() - 1));
        }
        let near = |n: usize, share: f64| {
            let other = to_f64(&mean(&cells[n]));
            let c = to_f64(&centre);
            [
                c[0] + share * (other[0] - c[0]),
                c[1] + share * (other[1] - c[1]),
            ]
        };
        let crossing = NEAR_SHARES.iter().find_map(|&share| {
            let (a, b) = (near(k - 1, share), near(k + 1, share));
            (placed(k - 1, a) && placed(k + 1, b) && certified(&a, &b, k - 1, k + 1))
                .then_some((a, b))
        });
        match crossing {
            Some((a, b)) => kept.extend([(k - 1, a), (k + 1, b)]),
            None => return Err(PlanError::Uncertified(kept.len() - 1)),
        }
    }
    // Straight on past waypoints wherever the longer segment is certified
    // too, within the prefix and within the cycle (the cycle closes on its
    // first waypoint).
    let at_split = kept
        .iter()
        .position(|(k, _)| *k == split)
        .expect("kept above");
    let shortcut = |part: &[(usize, [f64; 2])]| {
        let mut out = vec![part[0]];
        let mut a = 0;
        while a + 1 < part.len() {
            let reach = part.len().min(a + 1 + MAX_SHORTCUT);
            // A skipped waypoint must read like one end: a visit passed
            // between two samples would be missed by the run.
            let skippable = |b: usize, c: usize| {
                let ends = [&labels[part[a].0], &labels[part[c].0]];
                ends.contains(&&labels[part[b].0])
            };
            let b = (a + 2..reach)
                .rev()
                .find(|&c| {
                    (a + 1..c).all(|b| skippable(b, c))
                        && certified(&part[a].1, &part[c].1, part[a].0, part[c].0)
                })
                .unwrap_or(a + 1);
            out.push(part[b]);
            a = b;
        }
        out
    };
    let prefix = shortcut(&kept[..=at_split]);
    let cycle = shortcut(&kept[at_split..]);
    let at_split = prefix.len() - 1;
    let kept: Vec<(usize, [f64; 2])> = prefix
        .into_iter()
        .chain(cycle.into_iter().skip(1))
        .collect();
    let mut certificates = Vec::with_capacity(kept.len());
    for (n, pair) in kept.windows(2).enumerate() {
        let ((i, a), (j, b)) = (pair[0], pair[1]);
        if !certified(&a, &b, i, j) {
            return Err(PlanError::Uncertified(n));
        }
        certificates.push(SegmentCertificate::ExactInPlane);
    }
    let waypoint = |(_, p): &(usize, [f64; 2])| Waypoint {
        point: p.to_vec(),
        visit: true,
        visit_box: None,
    };
    let prefix: Vec<Waypoint> = kept[..=at_split].iter().map(waypoint).collect();
    let cycle: Vec<Waypoint> = kept[at_split + 1..].iter().map(waypoint).collect();
    Ok(Polyline {
        prefix,
        cycle,
        certificates,
        optimized: false,
        blend: false,
        corridor: Corridor::default(),
    })
}
