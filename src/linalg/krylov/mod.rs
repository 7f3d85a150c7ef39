//! Krylov solvers: BiCGSTAB (default for the non-symmetric PPE), CG (symmetric positive
//! definite only) and restarted GMRES(m).
//!
//! Common contract:
//! * stop when the relative residual `‖b − A x‖₂ ≤ tol · ‖b‖₂`; convergence is always
//!   confirmed with the true residual (a recursive residual that says "converged" but a true
//!   residual that does not triggers a restart from the true residual);
//! * `x` is the initial guess on entry (warm start) and the solution on exit;
//! * `‖b‖ = 0` sets `x = 0` without iterating (the exact solution);
//! * breakdowns (vanishing inner products) restart once from the true residual, and return
//!   [`SolveStatus::Breakdown`] if that does not help; `x` never receives a non-finite update,
//!   a non-finite warm start is replaced by zero;
//! * all scratch vectors live in a caller-owned [`KrylovWorkspace`], so repeated solves of
//!   the same size allocate nothing.

mod bicgstab;
mod cg;
mod gmres;

pub use bicgstab::bicgstab;
pub use cg::cg;
pub use gmres::gmres;

use super::vecops;
use super::LinearOperator;

/// Solver parameters. Defaults follow spec §7: `tol = 1e-5`, `max_iter = 1000`, GMRES
/// restart 50, no null-space projection.
#[derive(Debug, Clone, Copy)]
pub struct SolverOptions<'a> {
    /// Relative residual target `‖b − A x‖₂ / ‖b‖₂`.
    pub tol: f64,
    /// Iteration cap (BiCGSTAB: full iterations, 2 mat-vecs each; GMRES/CG: mat-vecs).
    pub max_iter: usize,
    /// GMRES restart length m.
    pub restart: usize,
    /// For singular systems with the constant vector in the null space: when `Some(set)`,
    /// every preconditioned direction and the final `x` get the mean over `set` subtracted
    /// from all entries (`set` empty: mean over all entries). `b` must be compatible.
    pub project_constant: Option<&'a [usize]>,
}

impl Default for SolverOptions<'_> {
    fn default() -> Self {
        SolverOptions {
            tol: 1e-5,
            max_iter: 1000,
            restart: 50,
            project_constant: None,
        }
    }
}

/// Why a solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SolveStatus {
    /// True relative residual ≤ tol.
    Converged,
    /// `‖b‖ = 0`: `x` was set to zero.
    ZeroRhs,
    /// `max_iter` reached.
    MaxIterations,
    /// An inner product vanished (BiCGSTAB ρ or ω, CG pᵀAp ≤ 0, …) and a restart did not help.
    Breakdown,
    /// The operator or preconditioner produced a non-finite value; `x` holds the last finite
    /// iterate.
    NonFinite,
}

/// Result of a solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveStats {
    /// Iterations performed (see [`SolverOptions::max_iter`] for the unit).
    pub iterations: usize,
    /// True relative residual `‖b − A x‖₂ / ‖b‖₂` of the returned `x` (0 for a zero RHS).
    pub rel_residual: f64,
    /// `status` is `Converged` or `ZeroRhs`.
    pub converged: bool,
    pub status: SolveStatus,
}

impl SolveStats {
    fn new(iterations: usize, rel_residual: f64, status: SolveStatus) -> Self {
        SolveStats {
            iterations,
            rel_residual,
            converged: matches!(status, SolveStatus::Converged | SolveStatus::ZeroRhs),
            status,
        }
    }
}

/// Caller-owned scratch for the solvers: vectors are grown on first use and reused
/// afterwards (keep one per system size in the time loop).
#[derive(Debug, Default, Clone)]
pub struct KrylovWorkspace {
    vecs: Vec<Vec<f64>>,
    small: Vec<f64>,
}

impl KrylovWorkspace {
    pub fn new() -> Self {
        Self::default()
    }

    /// Pre-sizes for `nvec` vectors of length `n` (BiCGSTAB uses 7, CG 4, GMRES(m) m + 3).
    pub fn with_capacity(n: usize, nvec: usize) -> Self {
        let mut ws = Self::default();
        ws.vectors(n, nvec);
        ws
    }

    /// `k` vectors of length `n` (contents unspecified) plus the small dense scratch.
    pub(crate) fn vectors(&mut self, n: usize, k: usize) -> &mut [Vec<f64>] {
        if self.vecs.len() < k {
            self.vecs.resize_with(k, Vec::new);
        }
        for v in &mut self.vecs[..k] {
            v.resize(n, 0.0);
        }
        &mut self.vecs[..k]
    }

    pub(crate) fn split(
        &mut self,
        n: usize,
        k: usize,
        small: usize,
    ) -> (&mut [Vec<f64>], &mut [f64]) {
        self.vectors(n, k);
        self.small.resize(small, 0.0);
        (&mut self.vecs[..k], &mut self.small[..small])
    }
}

/// Shared prologue: checks lengths, handles `b = 0` and a non-finite warm start, computes
/// `r = b − A x` and returns `(‖b‖, ‖r‖)`, or the final stats if no iteration is needed.
pub(crate) fn prologue<A: LinearOperator + ?Sized>(
    a: &A,
    b: &[f64],
    x: &mut [f64],
    r: &mut [f64],
    tol: f64,
) -> Result<(f64, f64), SolveStats> {
    let n = a.nrows();
    assert_eq!(b.len(), n, "solver: b length");
    assert_eq!(x.len(), n, "solver: x length");
    let nb = vecops::norm2(b);
    if nb == 0.0 || n == 0 {
        vecops::fill_zero(x);
        return Err(SolveStats::new(0, 0.0, SolveStatus::ZeroRhs));
    }
    if !nb.is_finite() {
        return Err(SolveStats::new(0, f64::INFINITY, SolveStatus::NonFinite));
    }
    if !vecops::all_finite(x) {
        vecops::fill_zero(x);
    }
    let rn = true_residual(a, b, x, r);
    if !rn.is_finite() {
        return Err(SolveStats::new(0, f64::INFINITY, SolveStatus::NonFinite));
    }
    if rn <= tol * nb {
        return Err(SolveStats::new(0, rn / nb, SolveStatus::Converged));
    }
    Ok((nb, rn))
}

/// `r = b − A x`, returns `‖r‖₂`.
pub(crate) fn true_residual<A: LinearOperator + ?Sized>(
    a: &A,
    b: &[f64],
    x: &[f64],
    r: &mut [f64],
) -> f64 {
    a.apply(x, r);
    // r = b - r
    vecops::xpby(b, -1.0, r);
    vecops::norm2(r)
}

/// Breakdown threshold for normalised inner products.
pub(crate) const BREAKDOWN_EPS: f64 = 1e-14;

#[cfg(test)]
mod tests;
