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

/// Calls `f(j, a_ij)` for the off-diagonal entries of row `i` of `a` that are in row `i` of
/// the strength graph `s` (both rows sorted: merge walk).
#[inline]
fn for_each_strong(a: &CsrMatrix, s: &CsrMatrix, i: usize, mut f: impl FnMut(usize, f64)) {
    let (ca, va) = a.row(i);
    let (cs, _) = s.row(i);
    let mut q = 0;
    for (&j, &aij) in ca.iter().zip(va) {
        while q < cs.len() && cs[q] < j {
            q += 1;
        }
        if q < cs.len() && cs[q] == j {
            f(j as usize, aij);
        }
    }
}

/// Diagonal of the filtered matrix `A_F`: strong off-diagonals kept, weak ones lumped onto
/// the diagonal (`A_F 1 = A 1`, so constants stay in the near-null space).
pub(crate) fn filtered_diag(a: &CsrMatrix, s: &CsrMatrix) -> Vec<f64> {
    let mut d = vec![0.0; a.nrows()];
    a.par_rows_into(&mut d, |i, _, v| {
        let total: f64 = v.iter().sum();
        let mut strong = 0.0;
        for_each_strong(a, s, i, |_, aij| strong += aij);
        total - strong
    });
    d
}

/// `P = (I − ω D⁻¹ A) T` computed row by row (T has one entry per row, so `(A T)_i` is a
/// scatter of row `i` of A into aggregate slots). `inv_diag[i] = 0` leaves row i unsmoothed.
/// With `filter = Some(S)` the filtered matrix `A_F` (strong entries of A, weak ones lumped,
/// `inv_diag` = its inverse diagonal) is used instead of A, as in Vaněk, Mandel & Brezina
/// (1996): P then only reaches strongly coupled aggregates, which keeps P, A·P and the
/// coarse matrices sparse (3.5× fewer products per row in 3-D).
pub(crate) fn smoothed(
    a: &CsrMatrix,
    inv_diag: &[f64],
    t: &CsrMatrix,
    agg: &[u32],
    omega: f64,
    filter: Option<&CsrMatrix>,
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
        let own = if agg[i] != NONE { tval(i) } else { None };
        let s = -omega * inv_diag[i];
        if s == 0.0 {
            row.extend(own);
            return;
        }
        match filter {
            None => {
                row.extend(own);
                let (cols, vals) = a.row(i);
                for (&j, &aij) in cols.iter().zip(vals) {
                    if let Some((c, tv)) = tval(j as usize) {
                        row.push((c, s * aij * tv));
                    }
                }
            }
            Some(sg) => {
                if let Some((c, tv)) = own {
                    row.push((c, (1.0 - omega) * tv));
                }
                for_each_strong(a, sg, i, |j, aij| {
                    if let Some((c, tv)) = tval(j) {
                        row.push((c, s * aij * tv));
                    }
                });
            }
        }
    })
    .expect("smoothed prolongator")
}

/// Estimate of ρ(D⁻¹A): `iters` Lanczos steps on `D⁻¹A` treated as symmetric (it is close to
/// symmetric for the PPE: unit diagonal, and neighbouring Laplacian rows have similar
/// diagonals), largest |Ritz value| of the tridiagonal matrix. Lanczos on the symmetrically
/// scaled `|D|^{-1/2} A |D|^{-1/2}` was tried and fails badly: with rows of size 1 next to
/// rows of size 1e4 that matrix is far from symmetric. Deterministic start vector. Plain power iteration was
/// measured to be off by ±30 % after 10 steps on the PPE-like matrix (clustered top of the
/// spectrum), which made ω = 4/(3ρ) unsafe; full Arnoldi was accurate but its
/// orthogonalisation cost as much as the rest of the level's setup. Falls back to the
/// Gershgorin bound `max_i Σ_j |a_ij/a_ii|` if anything is non-finite.
pub(crate) fn spectral_radius(a: &CsrMatrix, inv_diag: &[f64], iters: usize) -> f64 {
    let n = a.nrows();
    if n == 0 {
        return 1.0;
    }
    let gershgorin = || {
        (0..n)
            .map(|i| {
                let (_, v) = a.row(i);
                inv_diag[i].abs() * v.iter().map(|x| x.abs()).sum::<f64>()
            })
            .fold(0.0f64, f64::max)
            .max(1e-12)
    };
    let k = iters.clamp(1, n);
    let mut q: Vec<f64> = (0..n)
        .map(|i| {
            let h = (i as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 11;
            (h as f64 / (1u64 << 53) as f64) - 0.3
        })
        .collect();
    let nq = vecops::norm2(&q);
    if nq == 0.0 || !nq.is_finite() {
        return gershgorin();
    }
    vecops::scale(1.0 / nq, &mut q);
    let mut q_old = vec![0.0; n];
    let mut w = vec![0.0; n];
    let (mut alpha, mut beta) = (Vec::with_capacity(k), Vec::with_capacity(k));
    let mut b_prev = 0.0;
    for _ in 0..k {
        a.par_rows_into(&mut w, |i, c, v| inv_diag[i] * row_dot(c, v, &q));
        let al = vecops::dot(&w, &q);
        // w = w − α q − β q_old
        vecops::axpbypz(-al, &q, -b_prev, &q_old, &mut w);
        let b = vecops::norm2(&w);
        if !al.is_finite() || !b.is_finite() {
            return gershgorin();
        }
        alpha.push(al);
        if b <= 1e-10 * al.abs().max(1e-300) {
            break;
        }
        beta.push(b);
        std::mem::swap(&mut q_old, &mut q);
        vecops::scaled_copy(1.0 / b, &w, &mut q);
        b_prev = b;
    }
    let m = alpha.len();
    let mut t = nalgebra::DMatrix::<f64>::zeros(m, m);
    for i in 0..m {
        t[(i, i)] = alpha[i];
        if i + 1 < m {
            t[(i, i + 1)] = beta[i];
            t[(i + 1, i)] = beta[i];
        }
    }
    let rho = t
        .symmetric_eigenvalues()
        .iter()
        .map(|v| v.abs())
        .fold(0.0f64, f64::max);
    if rho.is_finite() && rho > 0.0 {
        rho
    } else {
        gershgorin()
    }
}

/// Petrov–Galerkin restriction `R = ((I − ω D⁻¹Aᵀ) T)ᵀ = Tᵀ (I − ω A D⁻¹)`, built row by
/// row from the aggregates without forming `Aᵀ`: row k of R is
/// `Σ_{i ∈ agg k} t_i (e_i − ω a_i,: D⁻¹)`.
/// With `filter = Some(S)`, `A_F` replaces A as in [`smoothed`].
pub(crate) fn restriction_pg(
    a: &CsrMatrix,
    inv_diag: &[f64],
    agg: &[u32],
    nagg: usize,
    omega: f64,
    filter: Option<&CsrMatrix>,
) -> CsrMatrix {
    // members of each aggregate (counting sort)
    let mut ptr = vec![0usize; nagg + 1];
    for &g in agg {
        if g != NONE {
            ptr[g as usize + 1] += 1;
        }
    }
    for k in 0..nagg {
        ptr[k + 1] += ptr[k];
    }
    let mut next = ptr.clone();
    let mut members = vec![0u32; ptr[nagg]];
    for (i, &g) in agg.iter().enumerate() {
        if g != NONE {
            members[next[g as usize]] = i as u32;
            next[g as usize] += 1;
        }
    }
    CsrMatrix::from_row_fn(nagg, a.nrows(), 256, |k, row| {
        let mem = &members[ptr[k]..ptr[k + 1]];
        let t = 1.0 / (mem.len().max(1) as f64).sqrt();
        for &i in mem {
            let i = i as usize;
            match filter {
                None => {
                    row.push((i, t));
                    let (c, v) = a.row(i);
                    for (&j, &aij) in c.iter().zip(v) {
                        let w = -omega * t * aij * inv_diag[j as usize];
                        if w != 0.0 {
                            row.push((j as usize, w));
                        }
                    }
                }
                Some(sg) => {
                    // (A_F D_F⁻¹)_{i,:}: diagonal d_F,i / d_F,i = 1 (or 0 if unsmoothed)
                    let self_w = if inv_diag[i] != 0.0 { 1.0 - omega } else { 1.0 };
                    row.push((i, t * self_w));
                    for_each_strong(a, sg, i, |j, aij| {
                        let w = -omega * t * aij * inv_diag[j];
                        if w != 0.0 {
                            row.push((j, w));
                        }
                    });
                }
            }
        }
    })
    .expect("Petrov-Galerkin restriction")
}
