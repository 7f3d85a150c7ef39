//! Preconditioned conjugate gradients (Hestenes & Stiefel 1952). Valid only for symmetric
//! positive definite `A` and `M` — not for the default PPE (non-symmetric MLS rows); kept
//! for symmetric variants and as a test reference.

use super::{prologue, true_residual, KrylovWorkspace, SolveStats, SolveStatus, SolverOptions};
use crate::linalg::{vecops, LinearOperator, Preconditioner};

/// Solves SPD `A x = b` by PCG; `x` holds the warm start. `pᵀAp ≤ 0` or `rᵀz ≤ 0`
/// (not SPD) ends with [`SolveStatus::Breakdown`].
pub fn cg<A, P>(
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
    let [r, z, p, q] = ws.vectors(n, 4) else {
        unreachable!()
    };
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
    let mut restarts = 0;
    let status = 'outer: loop {
        m.apply(r, z);
        project(z);
        let mut rz = vecops::dot(r, z);
        vecops::copy(z, p);
        loop {
            if rnorm <= target {
                break;
            }
            if it >= opts.max_iter {
                break 'outer SolveStatus::MaxIterations;
            }
            if rz.is_nan() || rz <= 0.0 {
                break 'outer if rz.is_finite() {
                    SolveStatus::Breakdown
                } else {
                    SolveStatus::NonFinite
                };
            }
            a.apply(p, q);
            let pq = vecops::dot(p, q);
            if pq.is_nan() || pq <= 0.0 || !pq.is_finite() {
                break 'outer if pq.is_finite() {
                    SolveStatus::Breakdown
                } else {
                    SolveStatus::NonFinite
                };
            }
            let alpha = rz / pq;
            it += 1;
            vecops::axpy(alpha, p, x);
            rnorm = vecops::axpy_norm(-alpha, q, r);
            m.apply(r, z);
            project(z);
            let rz_new = vecops::dot(r, z);
            vecops::xpby(z, rz_new / rz, p);
            rz = rz_new;
        }
        // Confirm with the true residual; restart from it if the recursion drifted.
        rnorm = true_residual(a, b, x, r);
        if rnorm <= target {
            break SolveStatus::Converged;
        }
        restarts += 1;
        if restarts > 3 {
            break SolveStatus::Breakdown;
        }
    };
    if opts.project_constant.is_some() {
        project(x);
    }
    let rn = true_residual(a, b, x, r);
    SolveStats::new(
        it,
        rn / nb,
        if status == SolveStatus::Converged && rn > target {
            SolveStatus::Breakdown
        } else {
            status
        },
    )
}
