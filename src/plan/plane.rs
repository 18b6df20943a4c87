//! Waypoints for a lasso of polygon cells in the plane, and exact
//! certificates for the segments between them.
//!
//! Each cell gets the mean of its vertices, rounded to floating point, as its
//! waypoint when the rounded point still lies in the cell (read exactly),
//! then pulled straight within the cell; a face whose point rounds out of it
//! (a slanted edge, say) is crossed between points of its neighbours. Every
//! segment is then read as exact rationals: it must stay in Y, miss every
//! closed obstacle, and see the regions in the order of the cells it stands
//! for (up to repetition), so the run's word is the lasso's. Shortcuts are
//! taken where the longer segment passes the same check; blends past a
//! corner, for reach-or-recur tasks, where its triangle misses the obstacles.

use super::{Corridor, PlanError, Polyline, SegmentCertificate, Waypoint};
pub use crate::abstraction::plane::PlaneWorld;
use crate::abstraction::plane::{cell_contains, mean_point as mean, to_f64, Point, Q};
use crate::certificate::{ExactCell, PlaneLasso};
use crate::geometry::{BoxRegion, Polytope};

fn exact(x: f64) -> Option<Q> {
    Q::from_f64(x)
}

fn point_of(y: &[f64]) -> Option<Point> {
    Some([exact(*y.first()?)?, exact(*y.get(1)?)?])
}

fn read(cell: &ExactCell) -> Option<Vec<Point>> {
    let vertices: Vec<Point> = cell
        .vertices
        .iter()
        .map(|[x, y]| Some([x.parse().ok()?, y.parse().ok()?]))
        .collect::<Option<_>>()?;
    (!vertices.is_empty()).then_some(vertices)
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
fn word_along(p: &Point, q: &Point, regions: &[(String, Polytope)]) -> Option<Vec<Vec<usize>>> {
    let spans: Vec<Option<(Q, Q)>> = regions
        .iter()
        .map(|(_, r)| inside_interval(p, q, r))
        .collect();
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
fn label_of(cell: &[Point], regions: &[(String, Polytope)]) -> Vec<usize> {
    let mean = mean(cell);
    (0..regions.len())
        .filter(|&r| inside_interval(&mean, &mean, &regions[r].1).is_some())
        .collect()
}

/// How far from a face's mean, as shares of the way to its neighbours'
/// means, the points that cross it are tried.
const NEAR_SHARES: [f64; 4] = [1e-2, 1e-4, 1e-6, 1e-8];

/// Rounds of pulling the cells' points straight.
const PULL_ROUNDS: usize = 12;

fn midpoint(a: &[f64; 2], b: &[f64; 2]) -> [f64; 2] {
    [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])]
}

/// The point of the closed convex polygon (counter-clockwise, in floating
/// point) nearest to `p`.
fn closest_in_polygon(corners: &[[f64; 2]], p: [f64; 2]) -> [f64; 2] {
    let n = corners.len();
    let left_of = |a: &[f64; 2], b: &[f64; 2]| {
        (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]) >= 0.0
    };
    if (0..n).all(|i| left_of(&corners[i], &corners[(i + 1) % n])) {
        return p;
    }
    (0..n)
        .map(|i| {
            let (a, b) = (corners[i], corners[(i + 1) % n]);
            let d = [b[0] - a[0], b[1] - a[1]];
            let length = d[0] * d[0] + d[1] * d[1];
            let t = if length > 0.0 {
                (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / length).clamp(0.0, 1.0)
            } else {
                0.0
            };
            [a[0] + t * d[0], a[1] + t * d[1]]
        })
        .min_by(|x, y| {
            let distance = |q: &[f64; 2]| (q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2);
            distance(x).total_cmp(&distance(y))
        })
        .expect("a polygon has edges")
}

/// Whether the closed triangle `a b c` misses every closed polytope: a
/// facet with the three corners clearly outside settles one in floating
/// point; otherwise the triangle is clipped by the polytope's rows in exact
/// arithmetic and must come out empty.
pub fn triangle_misses(corners: [&[f64]; 3], obstacles: &[Polytope]) -> bool {
    let exact: Option<Vec<Point>> = corners.iter().map(|y| point_of(y)).collect();
    let Some(triangle) = exact else {
        return false;
    };
    obstacles.iter().all(|o| {
        let clearly_outside = o.h.iter().zip(&o.k).any(|(row, k)| {
            let scale = row.iter().map(|a| a.abs()).sum::<f64>() * 1e3 + k.abs();
            corners
                .iter()
                .all(|y| row[0] * y[0] + row[1] * y[1] - k > 1e-12 * scale)
        });
        clearly_outside || clip_empty(&triangle, o) == Some(true)
    })
}

/// Whether nothing of the closed convex hull of `points` (in order) lies in
/// the closed polytope; `None` when a number cannot be read.
fn clip_empty(points: &[Point], poly: &Polytope) -> Option<bool> {
    let mut part: Vec<Point> = points.to_vec();
    for (row, &k) in poly.h.iter().zip(&poly.k) {
        let a = [exact(row[0])?, exact(row[1])?];
        let k = exact(k)?;
        let excess = |y: &Point| &a[0] * &y[0] + &a[1] * &y[1] - &k;
        let n = part.len();
        let mut next = Vec::with_capacity(n + 1);
        for i in 0..n {
            let (p, q) = (&part[i], &part[(i + 1) % n]);
            let (ep, eq) = (excess(p), excess(q));
            if !ep.is_positive() {
                next.push(p.clone());
            }
            if (ep.is_negative() && eq.is_positive()) || (ep.is_positive() && eq.is_negative()) {
                let t = &ep / &(&ep - &eq);
                next.push([&p[0] + &t * &(&q[0] - &p[0]), &p[1] + &t * &(&q[1] - &p[1])]);
            }
        }
        if next.is_empty() {
            return Some(true);
        }
        part = next;
    }
    Some(false)
}

/// A box around `y` inside the cell (so inside every region holding it),
/// for a visit a blend must pass through; an empty box when none fits (the
/// run then stops there).
fn visit_box(cell: &[Point], y: [f64; 2]) -> BoxRegion {
    for half in [0.5, 0.1, 1e-2, 1e-4, 1e-6] {
        let lo = [y[0] - half, y[1] - half];
        let hi = [y[0] + half, y[1] + half];
        let corners = [
            [lo[0], lo[1]],
            [hi[0], lo[1]],
            [hi[0], hi[1]],
            [lo[0], hi[1]],
        ];
        let inside = corners
            .iter()
            .all(|c| point_of(c).is_some_and(|p| cell_contains(cell, &p)));
        if inside {
            return BoxRegion::new(lo.to_vec(), hi.to_vec());
        }
    }
    BoxRegion::new(vec![1.0, 1.0], vec![0.0, 0.0])
}

/// A polyline through a plane lasso, every segment certified exactly.
///
/// # Errors
/// [`PlanError::Uncertified`] when a segment fails its check (a waypoint
/// that cannot be placed in floating point where the word needs it).
///
/// With `blend` (a reach-or-recur task, which only asks that the visits be
/// made and the obstacles avoided), the run may blend past waypoints where
/// the corner's triangle is certified free; every waypoint in a region
/// carries a box inside it that the blend must pass through.
pub fn plane_polyline(
    lasso: &PlaneLasso,
    start: &[f64],
    world: &PlaneWorld,
    blend: bool,
) -> Result<Polyline, PlanError> {
    let cells: Vec<Vec<Point>> = lasso
        .prefix
        .iter()
        .chain(&lasso.cycle)
        .chain(lasso.cycle.first())
        .map(read)
        .collect::<Option<_>>()
        .ok_or(PlanError::Uncertified(0))?;
    let labels: Vec<Vec<usize>> = cells.iter().map(|c| label_of(c, &world.regions)).collect();
    let split = lasso.prefix.len();
    let last = cells.len() - 1;
    // Whether the segment between waypoints of cells i <= j is certified.
    let certified = |a: &[f64; 2], b: &[f64; 2], i: usize, j: usize| {
        let (Some(p), Some(q)) = (point_of(a), point_of(b)) else {
            return false;
        };
        let in_y = inside_interval(&p, &q, &world.workspace)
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
        in_y && free && word_along(&p, &q, &world.regions) == Some(expected)
    };
    let placed = |k: usize, y: [f64; 2]| point_of(&y).is_some_and(|p| cell_contains(&cells[k], &p));
    // Each cell's point: its rounded mean, then pulled a few rounds towards
    // the middle of its neighbours' points while it stays in the cell (read
    // exactly). Points in consecutive cells, one in the closure of the
    // other, are joined by a segment inside the two, so the pulled path
    // stays certifiable; it is shorter and straighter to shortcut.
    let approx: Vec<Vec<[f64; 2]>> = cells
        .iter()
        .map(|c| c.iter().map(to_f64).collect())
        .collect();
    let means: Vec<[f64; 2]> = cells.iter().map(|c| to_f64(&mean(c))).collect();
    let mut points = means.clone();
    points[0] = [start[0], start[1]];
    for _ in 0..PULL_ROUNDS {
        for k in 1..last {
            // Points stay; an edge's point moves along it, which rounding
            // allows on vertical and horizontal edges only.
            if approx[k].len() < 2 {
                continue;
            }
            let target = midpoint(&points[k - 1], &points[k + 1]);
            let nearest = closest_in_polygon(&approx[k], target);
            // A thousandth of the way back to the mean keeps it inside.
            let candidate = [
                nearest[0] + 1e-3 * (means[k][0] - nearest[0]),
                nearest[1] + 1e-3 * (means[k][1] - nearest[1]),
            ];
            if placed(k, candidate) {
                points[k] = candidate;
            }
        }
        points[last] = points[split];
    }
    // Waypoints: the start for the first cell, then each cell's point where
    // it lies in the cell. A face whose mean rounds out of it is crossed
    // between two points of its neighbours close to that mean.
    let mut kept: Vec<(usize, [f64; 2])> = vec![(0, points[0])];
    for k in 1..cells.len() {
        if placed(k, points[k]) {
            kept.push((k, points[k]));
            continue;
        }
        if k == split || k == last {
            // The cycle closes on this cell's waypoint.
            return Err(PlanError::Uncertified(kept.len() - 1));
        }
        let c = points[k];
        let near = |n: usize, share: f64| {
            let other = points[n];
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
    let shortcut = |part: &[(usize, [f64; 2])], first: usize| {
        super::shortcut(part, first, |a, c| {
            let letters: Vec<&Vec<usize>> = part[a..=c].iter().map(|(k, _)| &labels[*k]).collect();
            super::skips_only_ends(&letters)
                && certified(&part[a].1, &part[c].1, part[a].0, part[c].0)
        })
    };
    let prefix = shortcut(&kept[..=at_split], 0)?;
    let cycle = shortcut(&kept[at_split..], prefix.len() - 1)?;
    let at_split = prefix.len() - 1;
    let kept: Vec<(usize, [f64; 2])> = prefix
        .into_iter()
        .chain(cycle.into_iter().skip(1))
        .collect();
    let certificates = vec![SegmentCertificate::ExactInPlane; kept.len() - 1];
    // A waypoint where a region is entered keeps a box a blend must pass
    // through; within a region the run may blend freely.
    let waypoints: Vec<Waypoint> = kept
        .iter()
        .enumerate()
        .map(|(n, &(k, p))| {
            let before = n.checked_sub(1).map(|m| &labels[kept[m].0]);
            let enters = labels[k]
                .iter()
                .any(|r| before.is_none_or(|b| !b.contains(r)));
            Waypoint {
                point: p.to_vec(),
                visit: true,
                visit_box: (blend && enters).then(|| visit_box(&cells[k], p)),
            }
        })
        .collect();
    let cycle = waypoints[at_split + 1..].to_vec();
    let prefix = waypoints[..=at_split].to_vec();
    Ok(Polyline {
        prefix,
        cycle,
        certificates,
        optimized: false,
        blend,
        corridor: Corridor::default(),
    })
}
