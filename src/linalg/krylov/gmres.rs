//! Restarted, right-preconditioned GMRES(m) (Saad & Schultz 1986) with modified
//! Gram–Schmidt and Givens rotations. Robust for non-symmetric systems at the cost of m + 3
//! stored vectors (m = 50: ~130 MB at 320k unknowns).

use super::{prologue, true_residual, KrylovWorkspace, SolveStats, SolveStatus, SolverOptions};
use crate::linalg::{vecops, LinearOperator, Preconditioner};

/// Solves `A x = b` by GMRES(`opts.restart`); `x` holds the warm start. One iteration = one
/// operator and one preconditioner application.
pub fn gmres<A, P>(
    a: &A,
    m: &P,
    b: &[f64],
    x: &mut [f64],
    opts: &SolverOptions,
    ws: &mut KrylovWorkspace,
) -> SolveStats
where
    A: LinearOperator + ?Sized,
    P: Preconditioner + ?Sized,
{
    let n = a.nrows();
    let mm = opts.restart.max(1);
    // small scratch: H ((m+1) x m, column-major), cs, sn, g, y
    let (vecs, small) = ws.split(n, mm + 3, (mm + 1) * mm + 4 * (mm + 1));
    let (basis, rest) = vecs.split_at_mut(mm + 1);
    let [r, z] = rest else { unreachable!() };
    let (h, rest) = small.split_at_mut((mm + 1) * mm);
    let (cs, rest) = rest.split_at_mut(mm + 1);
    let (sn, rest) = rest.split_at_mut(mm + 1);
    let (g, y) = rest.split_at_mut(mm + 1);
    let hidx = |i: usize, j: usize| j * (mm + 1) + i;

    let (nb, mut rnorm) = match prologue(a, b, x, r, opts.tol) {
        Ok(v) => v,
        Err(stats) => return stats,
    };
    let target = opts.tol * nb;
    let project = |z: &mut [f64]| {
        if let Some(set) = opts.project_constant {
            vecops::remove_mean(z, set);
        }
    };
    let mut it = 0;
    let mut futile = 0;
    let status = loop {
        vecops::scaled_copy(1.0 / rnorm, r, &mut basis[0]);
        g.fill(0.0);
        g[0] = rnorm;
        let mut k = 0; // columns of H built in this cycle
        let mut nonfinite = false;
        while k < mm && it < opts.max_iter {
            m.apply(&basis[k], z);
            project(z);
            let (done, next) = basis.split_at_mut(k + 1);
            let w = &mut next[0];
            a.apply(z, w);
            for (i, vi) in done.iter().enumerate() {
                let hij = vecops::dot(w, vi);
                h[hidx(i, k)] = hij;
                vecops::axpy(-hij, vi, w);
            }
            let hk1 = vecops::norm2(w);
            if !hk1.is_finite() {
                nonfinite = true;
                break;
            }
            h[hidx(k + 1, k)] = hk1;
            if hk1 > 0.0 {
                vecops::scale(1.0 / hk1, w);
            }
            // apply previous rotations to column k, then a new one to zero H[k+1,k]
            for i in 0..k {
                let (a0, a1) = (h[hidx(i, k)], h[hidx(i + 1, k)]);
                h[hidx(i, k)] = cs[i] * a0 + sn[i] * a1;
                h[hidx(i + 1, k)] = -sn[i] * a0 + cs[i] * a1;
            }
            let (a0, a1) = (h[hidx(k, k)], h[hidx(k + 1, k)]);
            let d = a0.hypot(a1);
            let (c, s) = if d > 0.0 {
                (a0 / d, a1 / d)
            } else {
                (1.0, 0.0)
            };
            cs[k] = c;
            sn[k] = s;
            h[hidx(k, k)] = d;
            h[hidx(k + 1, k)] = 0.0;
            g[k + 1] = -s * g[k];
            g[k] *= c;
            k += 1;
            it += 1;
            if g[k].abs() <= target || hk1 == 0.0 {
                break;
            }
        }
        // y = H⁻¹ g (upper triangular k x k); zero pivots drop their direction.
        for i in (0..k).rev() {
            let mut s = g[i];
            for j in i + 1..k {
                s -= h[hidx(i, j)] * y[j];
            }
            let d = h[hidx(i, i)];
            y[i] = if d.abs() > 0.0 { s / d } else { 0.0 };
        }
        if k > 0 && y[..k].iter().all(|v| v.is_finite()) {
            // x += M⁻¹ (V y)
            vecops::scaled_copy(y[0], &basis[0], r);
            for (j, vj) in basis.iter().enumerate().take(k).skip(1) {
                vecops::axpy(y[j], vj, r);
            }
            m.apply(r, z);
            project(z);
            if vecops::all_finite(z) {
                vecops::axpy(1.0, z, x);
            } else {
                nonfinite = true;
            }
        }
        let prev = rnorm;
        rnorm = true_residual(a, b, x, r);
        if nonfinite || !rnorm.is_finite() {
            break SolveStatus::NonFinite;
        }
        if rnorm <= target {
            break SolveStatus::Converged;
        }
        if it >= opts.max_iter {
            break SolveStatus::MaxIterations;
        }
        if rnorm >= prev * (1.0 - 1e-12) {
            futile += 1;
            if futile > 2 {
                break SolveStatus::Breakdown;
            }
        } else {
            futile = 0;
        }
    };
    if opts.project_constant.is_some() {
        project(x);
    }
    let rn = true_residual(a, b, x, r);
    let status = if status == SolveStatus::Converged && rn > target {
        SolveStatus::Breakdown
    } else {
        status
    };
    SolveStats::new(it, rn / nb, status)
}
