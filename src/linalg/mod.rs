//! Sparse linear algebra for the pressure Poisson equation: CSR storage, Krylov solvers,
//! Jacobi and smoothed-aggregation AMG preconditioners. No SPH in here.
