//! Parallel (Jacobi-type) smoothers: every sweep is a row-parallel pass, so they scale with
//! rayon, unlike Gauss–Seidel.

use crate::linalg::csr::row_dot;
use crate::linalg::{vecops, CsrMatrix};

/// Smoother choice for [`super::AmgOptions`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Smoother {
    /// Damped Jacobi `x ← x + ω D⁻¹ (b − A x)`. `omega: None` uses the spectrally scaled
    /// `ω = 4 / (3 ρ(D⁻¹A))` per level (as pyamg's `jacobi` with `withrho`).
    Jacobi { omega: Option<f64> },
    /// Chebyshev polynomial in `D⁻¹A` of the given degree (one sweep = `degree` mat-vecs),
    /// targeting the eigenvalue interval `[ρ/ratio, 1.1 ρ]`.
    Chebyshev { degree: usize, ratio: f64 },
}

impl Default for Smoother {
    fn default() -> Self {
        Smoother::Jacobi { omega: None }
    }
}

/// Everything a level needs to smooth.
pub(crate) struct SmoothData<'a> {
    pub a: &'a CsrMatrix,
    /// `1/a_ii`, or 0 for a zero diagonal (the row is then left untouched).
    pub inv_diag: &'a [f64],
    pub rho: f64,
}

#[allow(clippy::too_many_arguments)] // scratch buffers are passed explicitly (no allocation)
/// `sweeps` smoothing steps on `A x = b`. `zero_guess`: `x` is taken as 0 on entry (its
/// contents are ignored), which saves the first mat-vec. `t`, `u`: scratch of length n.
pub(crate) fn smooth(
    sm: &Smoother,
    d: &SmoothData,
    b: &[f64],
    x: &mut [f64],
    sweeps: usize,
    mut zero_guess: bool,
    t: &mut [f64],
    u: &mut [f64],
) {
    if sweeps == 0 {
        if zero_guess {
            vecops::fill_zero(x);
        }
        return;
    }
    match *sm {
        Smoother::Jacobi { omega } => {
            let w = omega.unwrap_or(4.0 / (3.0 * d.rho));
            for _ in 0..sweeps {
                if zero_guess {
                    // x = ω D⁻¹ b
                    vecops::hadamard(d.inv_diag, b, x);
                    vecops::scale(w, x);
                    zero_guess = false;
                } else {
                    // t = ω D⁻¹ (b − A x); x += t
                    d.a.par_rows_into(t, |i, c, v| w * d.inv_diag[i] * (b[i] - row_dot(c, v, x)));
                    vecops::axpy(1.0, t, x);
                }
            }
        }
        Smoother::Chebyshev { degree, ratio } => {
            let hi = 1.1 * d.rho;
            let lo = d.rho / ratio.max(1.0 + 1e-6);
            let theta = 0.5 * (hi + lo);
            let delta = 0.5 * (hi - lo);
            let sigma = theta / delta;
            for _ in 0..sweeps {
                // Saad, Iterative Methods for Sparse Linear Systems, Alg. 12.1, on D⁻¹A.
                // t = residual (preconditioned), u = update direction
                if zero_guess {
                    vecops::hadamard(d.inv_diag, b, t);
                    vecops::fill_zero(x);
                    zero_guess = false;
                } else {
                    d.a.par_rows_into(t, |i, c, v| d.inv_diag[i] * (b[i] - row_dot(c, v, x)));
                }
                vecops::scaled_copy(1.0 / theta, t, u);
                let mut rho_old = 1.0 / sigma;
                for k in 0..degree.max(1) {
                    vecops::axpy(1.0, u, x);
                    if k + 1 == degree.max(1) {
                        break;
                    }
                    // t = D⁻¹ (b − A x)
                    d.a.par_rows_into(t, |i, c, v| d.inv_diag[i] * (b[i] - row_dot(c, v, x)));
                    let rho_new = 1.0 / (2.0 * sigma - rho_old);
                    // u = ρ_new ρ_old u + (2 ρ_new / δ) t
                    let (c1, c2) = (rho_new * rho_old, 2.0 * rho_new / delta);
                    vecops::scale(c1, u);
                    vecops::axpy(c2, t, u);
                    rho_old = rho_new;
                }
            }
        }
    }
}
