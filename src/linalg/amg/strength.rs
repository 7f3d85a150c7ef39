//! Strength of connection.
//!
//! Row-relative coupling `r_ij = |a_ij / a_ii|`; `j` is a strong neighbour of `i` when
//! `max(r_ij, r_ji) ≥ θ`, evaluated on the pattern of row `i`. For a symmetric M-matrix
//! with comparable diagonals this is the classical SA measure `|a_ij| ≥ θ √(a_ii a_jj)`
//! (Vaněk, Mandel & Brezina 1996). The row-relative form is invariant under row scaling —
//! the PPE mixes Laplacian rows of size ~1/Δx² with O(1) identity and interpolation rows,
//! and the symmetric measure then depends on the absolute scale. Taking the max of both
//! directions keeps one-sided couplings: an interpolation row `x_b − Σ ψ_bj x_j = 0`
//! references fluid unknowns with weights the fluid rows do not mirror, and `b` must join
//! their aggregate so that the prolongator reproduces constants at `b` (requiring both
//! directions to be strong left the outer wall layer isolated, and counts grew to ~50).
//!
//! Rows without off-diagonal entries (identity/Dirichlet rows) and zero-diagonal rows do not
//! take part: they have no strong neighbours, stay out of the coarse space, and the
//! smoother solves them.

use crate::linalg::CsrMatrix;

/// The strength graph as a CSR matrix whose values are `max(r_ij, r_ji)` (diagonal excluded).
pub(crate) fn strength_graph(a: &CsrMatrix, diag: &[f64], theta: f64) -> CsrMatrix {
    let n = a.nrows();
    let active: Vec<bool> = (0..n)
        .map(|i| {
            let (c, v) = a.row(i);
            diag[i].is_normal() && c.iter().zip(v).any(|(&j, &x)| j as usize != i && x != 0.0)
        })
        .collect();
    // One parallel pass over the pattern of A: r_ji by binary search in row j. Couplings that
    // exist only as a_ji (j → i) are not visited from row i; the graph is therefore symmetric
    // in its weights but not necessarily in its pattern, which the aggregation tolerates
    // (as pyamg's does). This avoids a sequential transpose of A.
    CsrMatrix::from_row_fn(n, n, 32, |i, row| {
        if !active[i] {
            return;
        }
        let inv = 1.0 / diag[i].abs();
        let (cols, vals) = a.row(i);
        for (&j, &aij) in cols.iter().zip(vals) {
            let j = j as usize;
            if j == i || !active[j] {
                continue;
            }
            let rij = aij.abs() * inv;
            let r = if rij >= theta {
                rij
            } else {
                rij.max(a.get(j, i).abs() / diag[j].abs())
            };
            if r >= theta && r > 0.0 && r.is_finite() {
                row.push((j, r));
            }
        }
    })
    .expect("strength graph")
}
