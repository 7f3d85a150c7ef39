use super::*;
use crate::linalg::testmat::{sph_like, PointCloudOptions};

#[test]
#[ignore]
fn diagnose_spectra() {
    let sys = sph_like(700, &PointCloudOptions::default());
    let a = &sys.a;
    let n = a.nrows();
    let amg = AmgPreconditioner::new(
        a,
        &AmgOptions {
            max_coarse: 50,
            ..Default::default()
        },
    )
    .unwrap();
    println!(
        "levels {:?} rho {:?}",
        amg.info().level_rows,
        amg.info().level_rho
    );
    // V-cycle error propagation e <- (I - M A) e by power iteration
    let mut v: Vec<f64> = (0..n).map(|i| ((i * 37) % 11) as f64 - 5.0).collect();
    let (mut av, mut z) = (vec![0.0; n], vec![0.0; n]);
    let mut fac = 0.0;
    for _ in 0..300 {
        a.spmv(&v, &mut av);
        amg.apply(&av, &mut z);
        for i in 0..n {
            v[i] -= z[i];
        }
        let nv = crate::linalg::vecops::norm2(&v);
        fac = nv;
        crate::linalg::vecops::scale(1.0 / nv, &mut v);
    }
    println!("V-cycle error factor {fac:.3}");
    let mut by_kind = std::collections::HashMap::new();
    for i in 0..n {
        *by_kind.entry(format!("{:?}", sys.kinds[i])).or_insert(0.0) += v[i] * v[i];
    }
    println!("top mode energy by row kind {by_kind:?}");
    let mut idx: Vec<usize> = (0..n).collect();
    idx.sort_by(|&i, &j| v[j].abs().partial_cmp(&v[i].abs()).unwrap());
    println!(
        "largest entries {:?}",
        idx[..10]
            .iter()
            .map(|&i| (i, sys.kinds[i], v[i]))
            .collect::<Vec<_>>()
    );
}
