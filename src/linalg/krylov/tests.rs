//! Solver tests on the 5-point Poisson matrix and the PPE-like point-cloud matrix.

use crate::linalg::testmat::{poisson_2d, sph_like, PointCloudOptions};
use crate::linalg::*;

fn rhs(n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| ((i * 7919) % 1000) as f64 / 500.0 - 1.0)
        .collect()
}

#[test]
fn all_solvers_reach_tol_on_poisson() {
    let a = poisson_2d(60, 50);
    let b = rhs(a.nrows());
    let jac = JacobiPreconditioner::new(&a);
    let opts = SolverOptions {
        tol: 1e-8,
        ..Default::default()
    };
    let mut ws = KrylovWorkspace::new();
    type Solver = fn(
        &CsrMatrix,
        &JacobiPreconditioner,
        &[f64],
        &mut [f64],
        &SolverOptions,
        &mut KrylovWorkspace,
    ) -> SolveStats;
    let solvers: [(&str, Solver); 3] = [("cg", cg), ("bicgstab", bicgstab), ("gmres", gmres)];
    for (name, solve) in solvers {
        let mut x = vec![0.0; a.nrows()];
        let st = solve(&a, &jac, &b, &mut x, &opts, &mut ws);
        assert!(st.converged, "{name}: {st:?}");
        assert!(st.iterations > 0);
        let true_rel = a.relative_residual(&b, &x);
        assert!(true_rel <= 1e-8, "{name}: true residual {true_rel}");
        assert!((true_rel - st.rel_residual).abs() <= 1e-12, "{name}");
    }
}

#[test]
fn nonsymmetric_ppe_like_with_bicgstab_and_gmres() {
    let sys = sph_like(4_000, &PointCloudOptions::default());
    let jac = JacobiPreconditioner::new(&sys.a);
    let mut ws = KrylovWorkspace::new();
    let opts = SolverOptions::default();
    for solve in [bicgstab::<CsrMatrix, JacobiPreconditioner>, gmres] {
        let mut x = vec![0.0; sys.a.nrows()];
        let st = solve(&sys.a, &jac, &sys.b, &mut x, &opts, &mut ws);
        assert!(st.converged, "{st:?}");
        assert!(sys.a.relative_residual(&sys.b, &x) <= opts.tol);
    }
}

#[test]
fn warm_start_from_solution_takes_zero_iterations() {
    let a = poisson_2d(30, 30);
    let xs = rhs(a.nrows());
    let mut b = vec![0.0; a.nrows()];
    a.spmv(&xs, &mut b);
    let mut ws = KrylovWorkspace::new();
    for solve in [bicgstab::<CsrMatrix, IdentityPreconditioner>, cg, gmres] {
        let mut x = xs.clone();
        let st = solve(
            &a,
            &IdentityPreconditioner,
            &b,
            &mut x,
            &SolverOptions::default(),
            &mut ws,
        );
        assert_eq!(st.iterations, 0);
        assert!(st.converged);
        assert_eq!(x, xs);
    }
}

#[test]
fn zero_rhs_gives_zero_without_iterating() {
    let a = poisson_2d(10, 10);
    let b = vec![0.0; 100];
    let mut ws = KrylovWorkspace::new();
    for solve in [bicgstab::<CsrMatrix, IdentityPreconditioner>, cg, gmres] {
        let mut x = vec![3.0; 100];
        let st = solve(
            &a,
            &IdentityPreconditioner,
            &b,
            &mut x,
            &SolverOptions::default(),
            &mut ws,
        );
        assert_eq!(st.status, SolveStatus::ZeroRhs);
        assert!(st.converged && st.iterations == 0);
        assert!(x.iter().all(|&v| v == 0.0));
    }
}

#[test]
fn empty_system() {
    let a = CsrMatrix::zeros(0, 0);
    let mut x: Vec<f64> = vec![];
    let st = bicgstab(
        &a,
        &IdentityPreconditioner,
        &[],
        &mut x,
        &SolverOptions::default(),
        &mut KrylovWorkspace::new(),
    );
    assert!(st.converged);
}

#[test]
fn breakdown_is_reported_not_nan() {
    // A = [[0, 1], [1, 0]], b = e1: r0 = b, A r0 = e2 ⟂ r̂0 → (r̂0, v) = 0 on the first step.
    let a = CsrMatrix::from_rows(2, vec![vec![(1, 1.0)], vec![(0, 1.0)]]).unwrap();
    let b = vec![1.0, 0.0];
    let mut x = vec![0.0, 0.0];
    let st = bicgstab(
        &a,
        &IdentityPreconditioner,
        &b,
        &mut x,
        &SolverOptions::default(),
        &mut KrylovWorkspace::new(),
    );
    assert!(!st.converged, "{st:?}");
    assert_eq!(st.status, SolveStatus::Breakdown);
    assert!(x.iter().all(|v| v.is_finite()) && st.rel_residual.is_finite());
    // A singular matrix whose range misses b: no NaN either.
    let a = CsrMatrix::from_rows(2, vec![vec![(0, 1.0)], vec![]]).unwrap();
    let b = vec![1.0, 1.0];
    for solve in [bicgstab::<CsrMatrix, IdentityPreconditioner>, gmres, cg] {
        let mut x = vec![0.0, 0.0];
        let st = solve(
            &a,
            &IdentityPreconditioner,
            &b,
            &mut x,
            &SolverOptions::default(),
            &mut KrylovWorkspace::new(),
        );
        assert!(!st.converged, "{st:?}");
        assert!(
            x.iter().all(|v| v.is_finite()) && st.rel_residual.is_finite(),
            "{st:?}"
        );
    }
    // A NaN warm start is replaced by zero.
    let a = poisson_2d(5, 5);
    let mut x = vec![f64::NAN; 25];
    let st = bicgstab(
        &a,
        &IdentityPreconditioner,
        &rhs(25),
        &mut x,
        &SolverOptions::default(),
        &mut KrylovWorkspace::new(),
    );
    assert!(st.converged);
}

#[test]
fn singular_enclosed_system_with_mean_projection() {
    let opts_cloud = PointCloudOptions {
        free_surface: false,
        ..Default::default()
    };
    let sys = sph_like(3_000, &opts_cloud);
    let n = sys.a.nrows();
    let set = sys.laplacian_rows();
    // compatible RHS: b = A x*
    let mut xs = rhs(n);
    vecops::remove_mean(&mut xs, &set);
    let mut b = vec![0.0; n];
    sys.a.spmv(&xs, &mut b);
    let jac = JacobiPreconditioner::new(&sys.a);
    let opts = SolverOptions {
        tol: 1e-8,
        project_constant: Some(&set),
        ..Default::default()
    };
    let mut x = vec![0.0; n];
    let st = bicgstab(&sys.a, &jac, &b, &mut x, &opts, &mut KrylovWorkspace::new());
    assert!(st.converged, "{st:?}");
    let mean: f64 = set.iter().map(|&i| x[i]).sum::<f64>() / set.len() as f64;
    assert!(mean.abs() < 1e-12);
}
