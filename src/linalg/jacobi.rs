//! Jacobi (diagonal) preconditioner `M⁻¹ = diag(A)⁻¹`, the [REF] default for the PPE.

use super::vecops::hadamard;
use super::{CsrMatrix, Preconditioner};

/// `z = D⁻¹ r`. Rows whose diagonal is zero or non-finite get `1` (identity behaviour), so a
/// degenerate row never produces `inf`/`NaN`.
#[derive(Debug, Clone)]
pub struct JacobiPreconditioner {
    inv_diag: Vec<f64>,
}

impl JacobiPreconditioner {
    pub fn new(a: &CsrMatrix) -> Self {
        Self::from_diag(&a.diag())
    }

    /// From a given diagonal (guarded as in [`JacobiPreconditioner::new`]).
    pub fn from_diag(d: &[f64]) -> Self {
        JacobiPreconditioner {
            inv_diag: d.iter().map(|&v| safe_inv(v)).collect(),
        }
    }

    pub fn inv_diag(&self) -> &[f64] {
        &self.inv_diag
    }
}

/// `1/v`, or `1` when `v` is zero, subnormal or not finite.
pub(crate) fn safe_inv(v: f64) -> f64 {
    if v.is_normal() {
        let r = 1.0 / v;
        if r.is_finite() {
            return r;
        }
    }
    1.0
}

impl Preconditioner for JacobiPreconditioner {
    fn apply(&self, r: &[f64], z: &mut [f64]) {
        hadamard(&self.inv_diag, r, z);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_diagonal_is_identity() {
        let a = CsrMatrix::from_rows(2, vec![vec![(0, 4.0)], vec![(0, 1.0)]]).unwrap();
        let p = JacobiPreconditioner::new(&a);
        let mut z = vec![0.0; 2];
        p.apply(&[2.0, 3.0], &mut z);
        assert_eq!(z, vec![0.5, 3.0]);
    }
}
