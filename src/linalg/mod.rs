//! Sparse linear algebra for the pressure Poisson equation: CSR storage, Krylov solvers,
//! Jacobi and smoothed-aggregation AMG preconditioners. No SPH in here.
//!
//! The shape follows faer: solvers see the matrix through [`LinearOperator`] and the
//! preconditioner through [`Preconditioner`], and take caller-owned scratch
//! ([`KrylovWorkspace`]) so that a time-step loop allocates nothing once warmed up.
//!
//! ```
//! use isph::linalg::{bicgstab, testmat, AmgOptions, AmgPreconditioner, KrylovWorkspace, SolverOptions};
//! let a = testmat::poisson_2d(40, 40);
//! let b = vec![1.0; a.nrows()];
//! let mut x = vec![0.0; a.nrows()]; // warm start: previous pressure
//! let amg = AmgPreconditioner::new(&a, &AmgOptions::default()).unwrap();
//! let mut ws = KrylovWorkspace::new();
//! let stats = bicgstab(&a, &amg, &b, &mut x, &SolverOptions::default(), &mut ws);
//! assert!(stats.converged && stats.rel_residual <= 1e-5);
//! ```
//!
//! **Singular (enclosed) systems.** When the constant vector is in the null space, either pin
//! one unknown (identity row, b = 0) before building the matrix, or pass
//! [`SolverOptions::project_constant`]: every preconditioned search direction and the final
//! iterate are shifted so that their mean over the given index set is zero. In both cases the
//! caller must make b compatible (e.g. subtract its mean over the Laplacian rows).

pub mod amg;
pub mod csr;
pub mod jacobi;
pub mod krylov;
pub mod testmat;
mod traits;
pub mod vecops;

pub use amg::{AmgInfo, AmgOptions, AmgPreconditioner, Restriction, RowScaling, Smoother};
pub use csr::CsrMatrix;
pub use jacobi::JacobiPreconditioner;
pub use krylov::{bicgstab, cg, gmres, KrylovWorkspace, SolveStats, SolveStatus, SolverOptions};
pub use traits::{IdentityPreconditioner, LinearOperator, Preconditioner};

/// Errors from building matrices and preconditioners. Solvers never return errors: they
/// report non-convergence in [`SolveStats`].
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum LinalgError {
    #[error("column index {col} out of range for a matrix with {ncols} columns (row {row})")]
    ColumnOutOfRange {
        row: usize,
        col: usize,
        ncols: usize,
    },
    #[error("dimension mismatch: {what} ({got} vs expected {expected})")]
    DimensionMismatch {
        what: &'static str,
        got: usize,
        expected: usize,
    },
    #[error("matrix is not square ({nrows} x {ncols})")]
    NotSquare { nrows: usize, ncols: usize },
    #[error("matrix dimension {0} exceeds the u32 column-index range")]
    TooLarge(usize),
    #[error("non-finite value in row {row}")]
    NonFinite { row: usize },
}
