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
