//! Synthetic test matrices: the 5-point Poisson matrix and a "PPE-like" matrix built from
//! points on a jittered lattice with radial weights. Used by tests and benchmarks; the
//! geometry here is generic point-cloud material, not solver physics.

use super::CsrMatrix;
use nalgebra::{DMatrix, DVector};

/// The SPD 5-point Laplacian on an `nx × ny` grid with homogeneous Dirichlet data
/// eliminated (diagonal 4, off-diagonals −1).
pub fn poisson_2d(nx: usize, ny: usize) -> CsrMatrix {
    let n = nx * ny;
    CsrMatrix::from_row_fn(n, n, 5, |k, row| {
        let (i, j) = (k % nx, k / nx);
        row.push((k, 4.0));
        if i > 0 {
            row.push((k - 1, -1.0));
        }
        if i + 1 < nx {
            row.push((k + 1, -1.0));
        }
        if j > 0 {
            row.push((k - nx, -1.0));
        }
        if j + 1 < ny {
            row.push((k + nx, -1.0));
        }
    })
    .expect("poisson_2d: valid by construction")
}

/// Parameters of [`sph_like`].
#[derive(Debug, Clone, Copy)]
pub struct PointCloudOptions {
    /// 2 or 3.
    pub dim: usize,
    /// Lattice jitter amplitude in units of the spacing (uniform in ±jitter).
    pub jitter: f64,
    /// Smoothing length over spacing; the support radius is 2h.
    pub h_over_dp: f64,
    /// Top two layers become identity rows (b = 0). `false`: enclosed, singular system.
    pub free_surface: bool,
    /// Bottom/side two layers become interpolation rows `x_b − Σ ψ_bj x_j = 0` with linear
    /// moving-least-squares weights at the point mirrored into the interior (non-symmetric,
    /// Σψ = 1, some ψ < 0). `false`: they are ordinary Laplacian rows.
    pub interpolation_walls: bool,
    /// Magnitude of the Laplacian rows (identity/interpolation rows stay O(1)), mimicking the
    /// mixed row scaling of the real system.
    pub laplacian_scale: f64,
    pub seed: u64,
}

impl Default for PointCloudOptions {
    fn default() -> Self {
        PointCloudOptions {
            dim: 2,
            jitter: 0.15,
            h_over_dp: 1.3,
            free_surface: true,
            interpolation_walls: true,
            laplacian_scale: 1e4,
            seed: 1,
        }
    }
}

/// Row kind in [`PointCloudSystem`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RowKind {
    Laplacian,
    Dirichlet,
    Interpolation,
}

/// Matrix, a right-hand side (random on Laplacian rows, 0 elsewhere) and the row kinds.
#[derive(Debug, Clone)]
pub struct PointCloudSystem {
    pub a: CsrMatrix,
    pub b: Vec<f64>,
    pub kinds: Vec<RowKind>,
}

impl PointCloudSystem {
    /// Indices of the Laplacian rows (the set to pass to `project_constant`).
    pub fn laplacian_rows(&self) -> Vec<usize> {
        (0..self.kinds.len())
            .filter(|&i| self.kinds[i] == RowKind::Laplacian)
            .collect()
    }
}

/// splitmix64: a tiny deterministic generator (no `rand` dependency).
fn splitmix(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}

/// Wendland-like radial weight `(1 − q/2)³ (1 + 1.5 q)` for `q = r/h < 2` — the shape of the
/// Wendland C2 kernel's F = W′/r factor times r-independent constants, positive and compact.
fn weight(q: f64) -> f64 {
    if q >= 2.0 {
        0.0
    } else {
        let t = 1.0 - 0.5 * q;
        t * t * t * (1.0 + 1.5 * q)
    }
}

/// A PPE-like system on roughly `n_target` points of a jittered `dim`-D lattice (spacing 1):
/// Laplacian rows `A_ii = s Σ_j w_ij, A_ij = −s w_ij` over all neighbours within 2h, identity
/// rows on the top two layers (free surface), interpolation rows on the bottom/side two layers.
pub fn sph_like(n_target: usize, opts: &PointCloudOptions) -> PointCloudSystem {
    let dim = opts.dim.clamp(2, 3);
    let side = (n_target as f64).powf(1.0 / dim as f64).round().max(5.0) as usize;
    let dims = [side, side, if dim == 3 { side } else { 1 }];
    let n = dims[0] * dims[1] * dims[2];
    let mut st = opts.seed.wrapping_mul(0x2545_F491_4F6C_DD1D) ^ 0x1234_5678;
    let mut pos = vec![[0.0f64; 3]; n];
    for (k, p) in pos.iter_mut().enumerate() {
        let idx = [
            k % dims[0],
            (k / dims[0]) % dims[1],
            k / (dims[0] * dims[1]),
        ];
        for d in 0..dim {
            p[d] = idx[d] as f64 + opts.jitter * (2.0 * splitmix(&mut st) - 1.0);
        }
    }
    let vert = dim - 1; // "up" axis: y in 2-D, z in 3-D
    let lattice = |k: usize| {
        [
            k % dims[0],
            (k / dims[0]) % dims[1],
            k / (dims[0] * dims[1]),
        ]
    };
    let kind_of = |k: usize| {
        let idx = lattice(k);
        let up = idx[vert];
        if opts.free_surface && up + 2 >= dims[vert] {
            return RowKind::Dirichlet;
        }
        if opts.interpolation_walls {
            let wall = up < 2 || (0..vert).any(|d| idx[d] < 2 || idx[d] + 2 >= dims[d]);
            if wall {
                return RowKind::Interpolation;
            }
        }
        RowKind::Laplacian
    };
    let kinds: Vec<RowKind> = (0..n).map(kind_of).collect();
    let h = opts.h_over_dp;
    let reach = (2.0 * h + 2.0 * opts.jitter).ceil() as isize;
    // neighbours of a point (lattice search), calling f(j, distance vector x_j - x)
    let neighbours = |x: [f64; 3], f: &mut dyn FnMut(usize, [f64; 3])| {
        let c = [
            x[0].round() as isize,
            x[1].round() as isize,
            x[2].round() as isize,
        ];
        let zr = if dim == 3 { reach } else { 0 };
        for dz in -zr..=zr {
            for dy in -reach..=reach {
                for dx in -reach..=reach {
                    let l = [c[0] + dx, c[1] + dy, c[2] + dz];
                    if (0..3).any(|d| l[d] < 0 || l[d] >= dims[d] as isize) {
                        continue;
                    }
                    let j = l[0] as usize + dims[0] * (l[1] as usize + dims[1] * l[2] as usize);
                    let d = [pos[j][0] - x[0], pos[j][1] - x[1], pos[j][2] - x[2]];
                    f(j, d);
                }
            }
        }
    };
    let s = opts.laplacian_scale;
    let a = CsrMatrix::from_row_fn(n, n, 128, |i, row| match kinds[i] {
        RowKind::Dirichlet => row.push((i, 1.0)),
        RowKind::Laplacian => {
            let mut diag = 0.0;
            neighbours(pos[i], &mut |j, d| {
                if j == i {
                    return;
                }
                let q = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() / h;
                let w = s * weight(q);
                if w > 0.0 {
                    row.push((j, -w));
                    diag += w;
                }
            });
            row.push((i, diag));
        }
        RowKind::Interpolation => {
            // mirror the point into the interior across the wall(s) at 1.5 / side − 2.5
            let idx = lattice(i);
            let mut m = pos[i];
            for d in 0..dim {
                if idx[d] < 2 {
                    m[d] = 3.0 - m[d];
                } else if d != vert && idx[d] + 2 >= dims[d] {
                    let wall = dims[d] as f64 - 2.5;
                    m[d] = 2.0 * wall - m[d];
                }
            }
            let psi = mls_weights(m, dim, h, &kinds, &neighbours);
            row.push((i, 1.0));
            for (j, p) in psi {
                row.push((j, -p));
            }
        }
    })
    .expect("sph_like: valid by construction");
    let b = (0..n)
        .map(|i| {
            if kinds[i] == RowKind::Laplacian {
                s * (2.0 * splitmix(&mut st) - 1.0)
            } else {
                0.0
            }
        })
        .collect();
    PointCloudSystem { a, b, kinds }
}

/// Lattice neighbour search: calls the visitor with `(j, x_j − x)` for points near `x`.
type NeighbourFn<'a> = dyn Fn([f64; 3], &mut dyn FnMut(usize, [f64; 3])) + 'a;

/// Linear MLS weights at `x` from the non-wall points within 2h (Shepard if the moment
/// matrix is singular, empty if there are no such points).
fn mls_weights(
    x: [f64; 3],
    dim: usize,
    h: f64,
    kinds: &[RowKind],
    neighbours: &NeighbourFn,
) -> Vec<(usize, f64)> {
    let mut pts: Vec<(usize, f64, [f64; 3])> = Vec::new();
    neighbours(x, &mut |j, d| {
        if kinds[j] == RowKind::Interpolation {
            return;
        }
        let q = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() / h;
        let w = weight(q);
        if w > 0.0 {
            pts.push((j, w, d));
        }
    });
    if pts.is_empty() {
        return Vec::new();
    }
    let m = dim + 1;
    let basis = |d: &[f64; 3]| {
        let mut v = DVector::zeros(m);
        v[0] = 1.0;
        for k in 0..dim {
            v[k + 1] = d[k] / h;
        }
        v
    };
    let mut mom = DMatrix::zeros(m, m);
    for (_, w, d) in &pts {
        let p = basis(d);
        mom += *w * &p * p.transpose();
    }
    let mut e0 = DVector::zeros(m);
    e0[0] = 1.0;
    match mom.lu().solve(&e0) {
        Some(beta) if beta.iter().all(|v| v.is_finite()) && pts.len() > m => pts
            .iter()
            .map(|(j, w, d)| (*j, w * basis(d).dot(&beta)))
            .collect(),
        _ => {
            let sw: f64 = pts.iter().map(|p| p.1).sum();
            pts.iter().map(|(j, w, _)| (*j, w / sw)).collect()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sph_like_structure() {
        let sys = sph_like(2_000, &PointCloudOptions::default());
        let a = &sys.a;
        let n = a.nrows();
        let nnz_per_row = a.nnz() as f64 / n as f64;
        assert!(nnz_per_row > 12.0 && nnz_per_row < 30.0, "{nnz_per_row}");
        let ones = vec![1.0; n];
        let mut y = vec![0.0; n];
        a.spmv(&ones, &mut y);
        let mut has_negative_psi = false;
        for (i, yi) in y.iter().enumerate() {
            match sys.kinds[i] {
                RowKind::Laplacian => assert!(yi.abs() < 1e-9 * a.get(i, i)),
                RowKind::Interpolation => {
                    assert!(yi.abs() < 1e-12 || a.row(i).0.len() == 1);
                    has_negative_psi |= a.row(i).1.iter().any(|&v| v > 0.0 && v < 1.0);
                }
                RowKind::Dirichlet => assert_eq!(a.row(i).0.len(), 1),
            }
        }
        assert!(
            has_negative_psi,
            "expected some negative interpolation weights"
        );
        assert_ne!(*a, a.transpose());
        let s3 = sph_like(
            3_000,
            &PointCloudOptions {
                dim: 3,
                ..Default::default()
            },
        );
        let r3 = s3.a.nnz() as f64 / s3.a.nrows() as f64;
        assert!(r3 > 40.0, "{r3}");
    }
}
