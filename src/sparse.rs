//! Sparse matrices for Clarabel, built from triplets.

use clarabel::algebra::CscMatrix;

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
