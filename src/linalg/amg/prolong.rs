//! Tentative and smoothed prolongators.
//!
//! Tentative `T`: piecewise constant on each aggregate, columns normalised
//! (`T_ij = 1/√|agg_j|`), zero rows for isolated nodes — the constant near-null space of the
//! Laplacian is reproduced exactly.
//! Smoothed `P = (I − ω D⁻¹A) T` with `ω = 4 / (3 ρ(D⁻¹A))` (Vaněk, Mandel & Brezina 1996):
//! one damped-Jacobi step on the basis functions lowers the energy of the coarse space and
//! gives the O(1) iteration counts that plain aggregation lacks.

use super::aggregate::NONE;
use crate::linalg::csr::row_dot;
use crate::linalg::{vecops, CsrMatrix};

/// Tentative prolongator for an aggregation with `nagg` aggregates.
pub(crate) fn tentative(agg: &[u32], nagg: usize) -> CsrMatrix {
    let mut size = vec![0usize; nagg];
    for &a in agg {
        if a != NONE {
            size[a as usize] += 1;
        }
    }
    let scale: Vec<f64> = size
        .iter()
        .map(|&s| 1.0 / (s.max(1) as f64).sqrt())
        .collect();
    CsrMatrix::from_row_fn(agg.len(), nagg, 1, |i, row| {
        if agg[i] != NONE {
            row.push((agg[i] as usize, scale[agg[i] as usize]));
        }
    })
    .expect("tentative prolongator")
}

/// `P = T − ω D⁻¹ A T` computed row by row (T has one entry per row, so `(A T)_i` is a
/// scatter of row `i` of A into aggregate slots). `inv_diag[i] = 0` leaves row i unsmoothed.
pub(crate) fn smoothed(
    a: &CsrMatrix,
    inv_diag: &[f64],
    t: &CsrMatrix,
    agg: &[u32],
    omega: f64,
) -> CsrMatrix {
    let tval = |j: usize| -> Option<(usize, f64)> {
        let (c, v) = t.row(j);
        c.first().map(|&c| (c as usize, v[0]))
    };
    let hint = a
        .row_ptr()
        .windows(2)
        .map(|w| w[1] - w[0])
        .max()
        .unwrap_or(0)
        + 1;
    CsrMatrix::from_row_fn(a.nrows(), t.ncols(), hint, |i, row| {
        if agg[i] != NONE {
            if let Some(e) = tval(i) {
                row.push(e);
            }
        }
        let s = -omega * inv_diag[i];
        if s == 0.0 {
            return;
        }
        let (cols, vals) = a.row(i);
        for (&j, &aij) in cols.iter().zip(vals) {
            if let Some((c, tv)) = tval(j as usize) {
                row.push((c, s * aij * tv));
            }
        }
    })
    .expect("smoothed prolongator")
}

/// Estimate of ρ(D⁻¹A) by `iters` power iterations from a fixed pseudo-random start
/// (deterministic). Returns the last norm ratio ‖D⁻¹A x‖/‖x‖, which approaches ρ from below
/// for near-normal matrices; a floor of 1e-12 keeps `ω` finite.
pub(crate) fn spectral_radius(a: &CsrMatrix, inv_diag: &[f64], iters: usize) -> f64 {
    let n = a.nrows();
    if n == 0 {
        return 1.0;
    }
    let mut x: Vec<f64> = (0..n)
        .map(|i| {
            let h = (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 11;
            (h as f64 / (1u64 << 53) as f64) - 0.3
        })
        .collect();
    let mut y = vec![0.0; n];
    let mut rho = 1.0;
    let mut nx = vecops::norm2(&x);
    for _ in 0..iters.max(1) {
        if nx == 0.0 || !nx.is_finite() {
            break;
        }
        a.par_rows_into(&mut y, |i, c, v| inv_diag[i] * row_dot(c, v, &x));
        let ny = vecops::norm2(&y);
        rho = ny / nx;
        std::mem::swap(&mut x, &mut y);
        vecops::scale(1.0 / ny, &mut x);
        nx = 1.0;
    }
    if rho.is_finite() {
        rho.max(1e-12)
    } else {
        1.0
    }
}
