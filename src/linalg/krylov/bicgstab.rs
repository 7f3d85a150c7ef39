//! Right-preconditioned BiCGSTAB (van der Vorst 1992, "Bi-CGSTAB: a fast and smoothly
//! converging variant of Bi-CG for the solution of nonsymmetric linear systems",
//! SIAM J. Sci. Stat. Comput. 13(2)).
//!
//! Right preconditioning (`A M⁻¹ y = b`, `x = M⁻¹ y`) is used so that the recursive residual
//! is the residual of the original system: the stopping test `‖b − A x‖ ≤ tol ‖b‖` is the
//! one the spec asks for, independent of the preconditioner's scaling.

use super::{prologue, true_residual, KrylovWorkspace, SolveStats, SolveStatus, SolverOptions};
use super::{vecops, BREAKDOWN_EPS};
use crate::linalg::{LinearOperator, Preconditioner};

/// Consecutive restarts without residual reduction before giving up with `Breakdown`.
const MAX_FUTILE_RESTARTS: usize = 2;

/// Solves `A x = b` by right-preconditioned BiCGSTAB; `x` holds the warm start on entry.
/// One iteration = 2 operator and 2 preconditioner applications.
pub fn bicgstab<A, P>(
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
    let v7 = ws.vectors(n, 7);
    let [r, rhat, p, v, phat, shat, t] = v7 else {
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
    let finish = |x: &mut [f64], r: &mut [f64], it: usize, status: SolveStatus| {
        if opts.project_constant.is_some() {
            project(x);
        }
        let rn = true_residual(a, b, x, r);
        let status = match status {
            SolveStatus::Converged if rn > target => SolveStatus::MaxIterations,
            s => s,
        };
        SolveStats::new(it, rn / nb, status)
    };

    let mut it = 0usize;
    let mut futile = 0usize;
    let mut best_restart_norm = rnorm;
    // Each pass of this loop is one BiCGSTAB cycle started from the current true residual `r`.
    loop {
        vecops::copy(r, rhat);
        let rhat_norm = rnorm;
        let (mut rho_old, mut alpha, mut omega) = (1.0f64, 1.0f64, 1.0f64);
        let mut first = true;
        let _breakdown = loop {
            if it >= opts.max_iter {
                return finish(x, r, it, SolveStatus::MaxIterations);
            }
            let rho = vecops::dot(rhat, r);
            if !rho.is_finite() {
                return finish(x, r, it, SolveStatus::NonFinite);
            }
            if rho.abs() <= BREAKDOWN_EPS * rhat_norm * rnorm {
                break true; // ρ breakdown: r ⟂ r̂
            }
            if first {
                vecops::copy(r, p);
                first = false;
            } else {
                let beta = (rho / rho_old) * (alpha / omega);
                vecops::bicg_direction(r, beta, omega, v, p);
            }
            m.apply(p, phat);
            project(phat);
            a.apply(phat, v);
            let rv = vecops::dot(rhat, v);
            alpha = rho / rv;
            if !alpha.is_finite() || rv.abs() <= BREAKDOWN_EPS * rhat_norm * vecops::norm2(v) {
                if !alpha.is_finite() && !rv.is_finite() {
                    return finish(x, r, it, SolveStatus::NonFinite);
                }
                break true;
            }
            it += 1;
            // s = r − α v (stored in r)
            let snorm = vecops::axpy_norm(-alpha, v, r);
            if !snorm.is_finite() {
                // undo to keep r meaningful, then stop
                return finish(x, r, it, SolveStatus::NonFinite);
            }
            if snorm <= target {
                vecops::axpy(alpha, phat, x);
                break false;
            }
            m.apply(r, shat);
            project(shat);
            a.apply(shat, t);
            let (ts, tt) = vecops::dot2(t, r, t);
            let om = ts / tt;
            if !om.is_finite() || ts.abs() <= BREAKDOWN_EPS * tt.sqrt() * snorm {
                // ω breakdown: keep the half step, restart from the true residual
                if !tt.is_finite() {
                    return finish(x, r, it, SolveStatus::NonFinite);
                }
                vecops::axpy(alpha, phat, x);
                break true;
            }
            omega = om;
            vecops::axpbypz(alpha, phat, omega, shat, x);
            rnorm = vecops::axpy_norm(-omega, t, r);
            if !rnorm.is_finite() {
                return finish(x, r, it, SolveStatus::NonFinite);
            }
            if rnorm <= target {
                break false;
            }
            rho_old = rho;
        };
        // Recompute the true residual: either to confirm convergence or to restart.
        rnorm = true_residual(a, b, x, r);
        if !rnorm.is_finite() {
            return SolveStats::new(it, f64::INFINITY, SolveStatus::NonFinite);
        }
        if rnorm <= target {
            return finish(x, r, it, SolveStatus::Converged);
        }
        if rnorm < 0.5 * best_restart_norm {
            best_restart_norm = rnorm;
            futile = 0;
        } else {
            futile += 1;
            if futile > MAX_FUTILE_RESTARTS {
                // Breakdowns keep recurring, or the recursive residual keeps converging while
                // the true one does not (accuracy floor): give up rather than loop.
                return finish(x, r, it, SolveStatus::Breakdown);
            }
        }
    }
}
