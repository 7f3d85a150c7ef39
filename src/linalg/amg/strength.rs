//! Strength of connection.
//!
//! Row-relative coupling `r_ij = |a_ij / a_ii|`; `i` and `j` are strongly connected when
//! `max(r_ij, r_ji) ≥ θ`. For a symmetric M-matrix with comparable diagonals this is the
//! classical SA measure `|a_ij| ≥ θ √(a_ii a_jj)` (Vaněk, Mandel & Brezina 1996). The
//! row-relative form is invariant under row scaling — the PPE mixes Laplacian rows of size
//! ~1/Δx² with O(1) identity and interpolation rows — and the max over both directions
//! makes the graph symmetric and keeps one-sided couplings: an interpolation row
//! `x_b − Σ ψ_bj x_j = 0` often references fluid unknowns that do not reference `b`, and
//! `b` must still join their aggregate so that the prolongator reproduces constants at `b`.
//!
//! Rows without off-diagonal entries (identity/Dirichlet rows) and zero-diagonal rows do not
//! take part: they have no strong neighbours, stay out of the coarse space, and the
//! smoother solves them.

use crate::linalg::CsrMatrix;

/// The symmetric strength graph as a CSR matrix whose values are `max(r_ij, r_ji)`
/// (diagonal excluded).
pub(crate) fn strength_graph(a: &CsrMatrix, diag: &[f64], theta: f64) -> CsrMatrix {
    let n = a.nrows();
    let active: Vec<bool> = (0..n)
        .map(|i| {
            let (c, v) = a.row(i);
            diag[i].is_normal()
                && diag[i].is_finite()
                && c.iter().zip(v).any(|(&j, &x)| j as usize != i && x != 0.0)
        })
        .collect();
    // directed graph: j ∈ G_i if r_ij ≥ θ
    let g = CsrMatrix::from_row_fn(n, n, 32, |i, row| {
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
            let r = aij.abs() * inv;
            if r >= theta && r > 0.0 && r.is_finite() {
                row.push((j, r));
            }
        }
    })
    .expect("directed strength graph");
    let gt = g.transpose();
    // S = G ∪ Gᵀ with the larger weight (both rows are sorted: merge)
    CsrMatrix::from_row_fn(n, n, 64, |i, row| {
        let (c1, v1) = g.row(i);
        let (c2, v2) = gt.row(i);
        let (mut p, mut q) = (0, 0);
        while p < c1.len() || q < c2.len() {
            let take1 = q >= c2.len() || (p < c1.len() && c1[p] <= c2[q]);
            let take2 = p >= c1.len() || (q < c2.len() && c2[q] <= c1[p]);
            match (take1, take2) {
                (true, true) => {
                    row.push((c1[p] as usize, v1[p].max(v2[q])));
                    p += 1;
                    q += 1;
                }
                (true, false) => {
                    row.push((c1[p] as usize, v1[p]));
                    p += 1;
                }
                _ => {
                    row.push((c2[q] as usize, v2[q]));
                    q += 1;
                }
            }
        }
    })
    .expect("symmetric strength graph")
}
