//! First-order kernel-gradient correction (Bonet & Lok 1999; spec/isph.md §2.4).
//!
//! `M_i = −Σ_j V_j F′_ij (r_ij ⊗ r_ij)` is the identity for full, regular support; its inverse
//! `L_i` makes the SPH gradient exact for linear fields. Near the free surface M becomes
//! ill-conditioned, so L falls back to the identity there (those rows are Dirichlet anyway).

/// Symmetric 3×3 matrix stored as (xx, xy, xz, yy, yz, zz).
pub type Sym3 = [f64; 6];

pub const IDENTITY: Sym3 = [1.0, 0.0, 0.0, 1.0, 0.0, 1.0];

/// Adds `w · r ⊗ r` to `m`.
#[inline]
pub fn add_outer(m: &mut Sym3, w: f64, r: &[f64; 3]) {
    m[0] += w * r[0] * r[0];
    m[1] += w * r[0] * r[1];
    m[2] += w * r[0] * r[2];
    m[3] += w * r[1] * r[1];
    m[4] += w * r[1] * r[2];
    m[5] += w * r[2] * r[2];
}

/// `L = M⁻¹`, or the identity when M is singular or its eigenvalues leave [0.2, 5]
/// (the spec's guard; returns whether the correction was applied). In 2-D the y row is unused.
pub fn invert(m: &Sym3, dim2: bool) -> (Sym3, bool) {
    let mut m = *m;
    if dim2 {
        m[1] = 0.0;
        m[3] = 1.0;
        m[4] = 0.0;
    }
    let (lo, hi) = eig_bounds(&m, dim2);
    if !(lo >= 0.2 && hi <= 5.0) {
        return (IDENTITY, false);
    }
    let [a, b, c, d, e, f] = m;
    // Cofactors of the symmetric matrix [[a b c][b d e][c e f]].
    let c00 = d * f - e * e;
    let c01 = c * e - b * f;
    let c02 = b * e - c * d;
    let c11 = a * f - c * c;
    let c12 = b * c - a * e;
    let c22 = a * d - b * b;
    let det = a * c00 + b * c01 + c * c02;
    if det.abs() < 1e-3 {
        return (IDENTITY, false);
    }
    let inv = 1.0 / det;
    (
        [
            c00 * inv,
            c01 * inv,
            c02 * inv,
            c11 * inv,
            c12 * inv,
            c22 * inv,
        ],
        true,
    )
}

/// Smallest and largest eigenvalue of a symmetric matrix (closed form in 2-D, trigonometric
/// solution of the characteristic cubic in 3-D).
pub fn eig_bounds(m: &Sym3, dim2: bool) -> (f64, f64) {
    let [a, b, c, d, e, f] = *m;
    if dim2 {
        // [[a c][c f]] in the x–z plane.
        let tr = a + f;
        let disc = ((a - f) * (a - f) * 0.25 + c * c).sqrt();
        return (0.5 * tr - disc, 0.5 * tr + disc);
    }
    let p1 = b * b + c * c + e * e;
    if p1 < 1e-30 {
        let lo = a.min(d).min(f);
        let hi = a.max(d).max(f);
        return (lo, hi);
    }
    let q = (a + d + f) / 3.0;
    let p2 = (a - q).powi(2) + (d - q).powi(2) + (f - q).powi(2) + 2.0 * p1;
    let p = (p2 / 6.0).sqrt();
    let inv_p = 1.0 / p;
    let (ba, bd, bf) = ((a - q) * inv_p, (d - q) * inv_p, (f - q) * inv_p);
    let (bb, bc, be) = (b * inv_p, c * inv_p, e * inv_p);
    let det_b = ba * (bd * bf - be * be) - bb * (bb * bf - be * bc) + bc * (bb * be - bd * bc);
    let r = (det_b / 2.0).clamp(-1.0, 1.0);
    let phi = r.acos() / 3.0;
    let e1 = q + 2.0 * p * phi.cos();
    let e3 = q + 2.0 * p * (phi + 2.0 * std::f64::consts::PI / 3.0).cos();
    (e3, e1)
}

/// `L · v`.
#[inline]
pub fn apply(l: &Sym3, v: &[f64; 3]) -> [f64; 3] {
    [
        l[0] * v[0] + l[1] * v[1] + l[2] * v[2],
        l[1] * v[0] + l[3] * v[1] + l[4] * v[2],
        l[2] * v[0] + l[4] * v[1] + l[5] * v[2],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_is_exact_for_well_conditioned_matrices() {
        let m = [1.2, 0.1, -0.05, 0.9, 0.02, 1.1];
        let (l, ok) = invert(&m, false);
        assert!(ok);
        for v in [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]] {
            let mv = apply(&m, &v);
            let back = apply(&l, &mv);
            for a in 0..3 {
                assert!((back[a] - v[a]).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn ill_conditioned_falls_back_to_identity() {
        let (l, ok) = invert(&[0.1, 0.0, 0.0, 1.0, 0.0, 1.0], false);
        assert!(!ok);
        assert_eq!(l, IDENTITY);
        let (_, ok2) = invert(&[1.0, 0.0, 0.3, 0.0, 0.0, 0.95], true);
        assert!(ok2);
    }
}
