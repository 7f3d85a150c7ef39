//! Operator and preconditioner traits (faer style: solvers only see these).

/// A square linear map `y = A x`. `Sync` so implementations can parallelise internally
/// and be shared across rayon tasks.
pub trait LinearOperator: Sync {
    /// Number of rows (= columns; solvers only handle square operators).
    fn nrows(&self) -> usize;
    /// `y = A x`; `x.len() == y.len() == nrows()`. Must overwrite every entry of `y`.
    fn apply(&self, x: &[f64], y: &mut [f64]);
}

/// An approximate inverse `z = M⁻¹ r`. Must be a fixed linear map for BiCGSTAB/CG/GMRES
/// to be valid (a V-cycle with fixed smoothing sweeps and a direct coarse solve is).
pub trait Preconditioner: Sync {
    /// `z = M⁻¹ r`; must overwrite every entry of `z`.
    fn apply(&self, r: &[f64], z: &mut [f64]);
}

/// `M = I`: the unpreconditioned method.
#[derive(Debug, Clone, Copy, Default)]
pub struct IdentityPreconditioner;

impl Preconditioner for IdentityPreconditioner {
    fn apply(&self, r: &[f64], z: &mut [f64]) {
        super::vecops::copy(r, z);
    }
}

impl<P: Preconditioner + ?Sized> Preconditioner for &P {
    fn apply(&self, r: &[f64], z: &mut [f64]) {
        (**self).apply(r, z)
    }
}

impl<A: LinearOperator + ?Sized> LinearOperator for &A {
    fn nrows(&self) -> usize {
        (**self).nrows()
    }
    fn apply(&self, x: &[f64], y: &mut [f64]) {
        (**self).apply(x, y)
    }
}
