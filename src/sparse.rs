//! Sparse matrices for Clarabel, built from triplets, and the one way the
//! crate calls it.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

/// A compressed-sparse-column matrix from `(row, column, value)` triplets
/// (sorted here; a repeated position is kept twice, which Clarabel sums).
pub(crate) fn csc(
    rows: usize,
    cols: usize,
    triplets: &mut [(usize, usize, f64)],
) -> CscMatrix<f64> {
    triplets.sort_by_key(|&(r, c, _)| (c, r));
    let mut colptr = vec![0; cols + 1];
    for &(_, c, _) in triplets.iter() {
        colptr[c + 1] += 1;
    }
    for c in 0..cols {
        colptr[c + 1] += colptr[c];
    }
    let rowval = triplets.iter().map(|t| t.0).collect();
    let nzval = triplets.iter().map(|t| t.2).collect();
    CscMatrix::new(rows, cols, colptr, rowval, nzval)
}

/// Minimises `x' P x / 2 + q' x` subject to `A x + s = b`, `s` in `cones`;
/// the solution only when Clarabel reports `Solved` and it is finite (an
/// almost-solved answer is not trusted).
pub(crate) fn solve(
    p: &CscMatrix<f64>,
    q: &[f64],
    a: &CscMatrix<f64>,
    b: &[f64],
    cones: &[SupportedConeT<f64>],
    max_iter: u32,
) -> Option<Vec<f64>> {
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(max_iter)
        .build()
        .ok()?;
    let mut solver = DefaultSolver::new(p, q, a, b, cones, settings).ok()?;
    solver.solve();
    let x = &solver.solution.x;
    (solver.solution.status == SolverStatus::Solved && x.iter().all(|v| v.is_finite()))
        .then(|| x.clone())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Minimises `|x|^2 / 2 + q' x` over the simplex `sum x = 1, x >= 0`.
    fn on_the_simplex(q: &[f64]) -> Vec<f64> {
        let n = q.len();
        let mut triplets: Vec<(usize, usize, f64)> = (0..n).map(|k| (0, k, 1.0)).collect();
        triplets.extend((0..n).map(|k| (1 + k, k, -1.0)));
        let a = csc(1 + n, n, &mut triplets);
        let mut b = vec![1.0];
        b.extend(std::iter::repeat_n(0.0, n));
        let mut p_triplets: Vec<(usize, usize, f64)> = (0..n).map(|k| (k, k, 1.0)).collect();
        let p = csc(n, n, &mut p_triplets);
        let cones = [
            SupportedConeT::ZeroConeT(1),
            SupportedConeT::NonnegativeConeT(n),
        ];
        solve(&p, q, &a, &b, &cones, 100).expect("the simplex is not empty")
    }

    /// The answer keeps its constraints to 1e-8 and lies within 1e-7 of the
    /// projection of -q on the simplex (computed here by sorting, the oracle).
    #[test]
    fn the_answer_is_the_projection_on_the_simplex() {
        let q: Vec<f64> = (0..40)
            .map(|k| ((k * 37 % 23) as f64 - 11.0) / 7.0)
            .collect();
        // Projection of v = -q on the simplex: x = max(v - tau, 0).
        let mut v: Vec<f64> = q.iter().map(|x| -x).collect();
        v.sort_by(|a, b| b.total_cmp(a));
        let mut sum = 0.0;
        let mut tau = 0.0;
        for (k, vk) in v.iter().enumerate() {
            sum += vk;
            let t = (sum - 1.0) / (k + 1) as f64;
            if vk - t > 0.0 {
                tau = t;
            }
        }
        let exact: Vec<f64> = q.iter().map(|x| (-x - tau).max(0.0)).collect();
        let x = on_the_simplex(&q);
        assert!((x.iter().sum::<f64>() - 1.0).abs() < 1e-8);
        assert!(x.iter().all(|&v| v > -1e-8));
        let off = x
            .iter()
            .zip(&exact)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(off < 1e-7, "{off}");
    }
}
