//! The shortest polyline through a chain of boxes, as a second-order-cone
//! program solved by Clarabel:
//!
//! ```text
//! minimise  sum_k c_k t_k
//! subject to  ||w_{k+1} - w_k|| <= t_k,   lo_k <= w_k <= hi_k
//! ```
//!
//! with weights `c_k` that are 1 unless the caller counts some legs less.

use crate::sparse::{csc, solve};
use clarabel::algebra::CscMatrix;
use clarabel::solver::SupportedConeT;

use crate::geometry::BoxRegion;

/// How a polyline's length is measured.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Norm {
    /// Euclidean length.
    Euclidean,
    /// The largest coordinate difference: the time at unit speed per axis.
    Max,
}

/// Waypoints, one per box, for the shortest polyline; `None` unless Clarabel
/// reports `Solved` (an almost-solved answer is not trusted).
pub(crate) fn shortest_path(boxes: &[BoxRegion], max_iter: u32) -> Option<Vec<Vec<f64>>> {
    shortest_path_in(boxes, Norm::Euclidean, None, &|_| 1.0, max_iter)
}

/// [`shortest_path`] with the length measured in `norm`, the last waypoint
/// equal to waypoint `closed_at` when given (a closed cycle), and leg `k`
/// (from waypoint `k` to `k + 1`) counted `weight(k)` times.
pub(crate) fn shortest_path_in(
    boxes: &[BoxRegion],
    norm: Norm,
    closed_at: Option<usize>,
    weight: &dyn Fn(usize) -> f64,
    max_iter: u32,
) -> Option<Vec<Vec<f64>>> {
    let n = boxes.len();
    if n < 2 {
        return Some(boxes.iter().map(BoxRegion::center).collect());
    }
    let d = boxes[0].dims();
    let point_vars = n * d;
    let vars = point_vars + (n - 1);
    let w = |k: usize, j: usize| k * d + j;
    let t = |k: usize| point_vars + k;
    // Rows as (row, column, value); cones in order: zero, nonnegative, SOCs.
    let mut triplets: Vec<(usize, usize, f64)> = Vec::new();
    let mut b: Vec<f64> = Vec::new();
    let mut row = 0;
    let mut zero_rows = 0;
    for (k, bx) in boxes.iter().enumerate() {
        for j in 0..d {
            if bx.lo[j] == bx.hi[j] {
                triplets.push((row, w(k, j), 1.0));
                b.push(bx.lo[j]);
                row += 1;
                zero_rows += 1;
            }
        }
    }
    if let Some(first) = closed_at.filter(|&k| k + 1 < n) {
        for j in 0..d {
            triplets.push((row, w(n - 1, j), 1.0));
            triplets.push((row, w(first, j), -1.0));
            b.push(0.0);
            row += 1;
            zero_rows += 1;
        }
    }
    let mut nonnegative_rows = 0;
    for (k, bx) in boxes.iter().enumerate() {
        for j in 0..d {
            if bx.lo[j] < bx.hi[j] {
                triplets.push((row, w(k, j), 1.0));
                b.push(bx.hi[j]);
                triplets.push((row + 1, w(k, j), -1.0));
                b.push(-bx.lo[j]);
                row += 2;
                nonnegative_rows += 2;
            }
        }
    }
    let mut cones = Vec::new();
    if zero_rows > 0 {
        cones.push(SupportedConeT::ZeroConeT(zero_rows));
    }
    if nonnegative_rows > 0 {
        cones.push(SupportedConeT::NonnegativeConeT(nonnegative_rows));
    }
    match norm {
        Norm::Euclidean => {
            for k in 0..n - 1 {
                triplets.push((row, t(k), -1.0));
                b.push(0.0);
                for j in 0..d {
                    triplets.push((row + 1 + j, w(k + 1, j), -1.0));
                    triplets.push((row + 1 + j, w(k, j), 1.0));
                    b.push(0.0);
                }
                row += d + 1;
                cones.push(SupportedConeT::SecondOrderConeT(d + 1));
            }
        }
        Norm::Max => {
            // +-(w_(k+1) - w_k)_j - t_k <= 0.
            let first = row;
            for k in 0..n - 1 {
                for j in 0..d {
                    for sign in [1.0, -1.0] {
                        triplets.push((row, w(k + 1, j), sign));
                        triplets.push((row, w(k, j), -sign));
                        triplets.push((row, t(k), -1.0));
                        b.push(0.0);
                        row += 1;
                    }
                }
            }
            cones.push(SupportedConeT::NonnegativeConeT(row - first));
        }
    }
    let a = csc(row, vars, &mut triplets);
    let p = CscMatrix::<f64>::zeros((vars, vars));
    let mut q = vec![0.0; vars];
    for k in 0..n - 1 {
        q[t(k)] = weight(k);
    }
    let x = solve(&p, &q, &a, &b, &cones, max_iter)?;
    Some(
        (0..n)
            .map(|k| (0..d).map(|j| x[w(k, j)]).collect())
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shortest_path_through_two_boxes_matches_geometry() {
        // From (0, 0) through the box [2, 3] x [1, 4] to (5, 0): the best
        // point in the box is (2.5, 1), length 2 * sqrt(2.5^2 + 1).
        let boxes = vec![
            BoxRegion::new(vec![0.0, 0.0], vec![0.0, 0.0]),
            BoxRegion::new(vec![2.0, 1.0], vec![3.0, 4.0]),
            BoxRegion::new(vec![5.0, 0.0], vec![5.0, 0.0]),
        ];
        let w = shortest_path(&boxes, 100).unwrap();
        assert_eq!(
            shortest_path(&boxes, 1),
            None,
            "one iteration does not solve"
        );
        assert!(
            (w[1][0] - 2.5).abs() < 1e-5 && (w[1][1] - 1.0).abs() < 1e-5,
            "{w:?}"
        );
    }
}
