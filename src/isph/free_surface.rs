//! Geometric free-surface scan (Marrone, Colagrossi, Le Touzé & Graziani 2010, J. Comput.
//! Phys. 229, 3652–3663), added to the position-divergence test of spec/isph.md §5.
//!
//! Why: `D_i ≤ FS` misses surface particles whose support is not a half-plane. On the thin,
//! curved sheets of a run-up or a plunging jet a particle with nothing above it reads
//! D = 1.6–1.7 in 2-D (the threshold is 1.5); it then gets a PPE row of its own instead of
//! p = 0, and the one-sided pressure gradient of a particle at the edge of the fluid feeds
//! back on it: a converging flow gives p > 0 and pushes it into the fluid, a diverging one
//! gives p < 0 and flings it out. That is how the rolled tank ran away at its corner impact
//! (traced step by step, docs/validation.md); the SPHERIC Test 2 continuation, which ran away
//! at a similar run-up on its end wall, passes with the scan too.
//!
//! The scan: a particle whose correction matrix M (identity on a full support) has its
//! smallest eigenvalue at or below [`SCAN_LAMBDA`] may be at the surface; it is a surface
//! particle if the "umbrella" in the direction of its outward normal holds no neighbour (fluid
//! or wet wall: the particles the position divergence counts).
//! The umbrella is the 90° cone with its apex at the particle, out to √2·h, capped by the
//! sphere of radius h around T = x_i + h·n (Marrone et al. 2010, §2.2). The scan only adds
//! surface particles to those of the divergence test, so on a flat surface (where both
//! agree) the validated behaviour is kept.
//!
//! Spray does not shield: a neighbour whose own position divergence is at or below
//! [`spray_bound`] does not count in the umbrella. Marrone et al.'s test assumes a roughly
//! even particle spacing; in a breaking crest one droplet 1.6 dp above a particle landing on
//! the water made it interior, and the PPE then gave it the impact pressure (SPHERIC Test 2
//! at dp = 0.02, t = 4.19 s; docs/decisions.md). The bound is half the surface threshold,
//! while a flat surface's top layer reads D ≈ 1.2 (2-D) and 1.9 (3-D) at h = 1.7 dp, so
//! the particles under a continuous surface layer stay interior. This needs every
//! neighbour's D, so the scan is a second pass after the sweep.

use super::correction::{self, Sym3};

/// Marrone et al.'s upper bound on λ_min(M) for a particle to be scanned (a full support
/// has λ = 1).
pub const SCAN_LAMBDA: f64 = 0.75;

/// Neighbours with a position divergence at or below this bound are spray and do not count
/// in the umbrella: half the free-surface threshold, well below a flat surface's top layer.
pub fn spray_bound(fs_threshold: f64) -> f64 {
    0.5 * fs_threshold
}

/// Smallest eigenvalue of M (the x–z block in 2-D).
pub fn lambda_min(m: &Sym3, dim2: bool) -> f64 {
    correction::eig_bounds(m, dim2).0
}

/// Unit outward normal `−L·S / |L·S|` with `S = Σ_j V_j ∇W_ij` (the renormalised gradient
/// of the kernel sum, which points into the fluid); `None` when S vanishes (a full,
/// symmetric support has no direction to scan).
pub fn outward_normal(l: &Sym3, sg: &[f64; 3], dim2: bool) -> Option<[f64; 3]> {
    let mut v = correction::apply(l, sg);
    if dim2 {
        v[1] = 0.0;
    }
    let len = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let norm_s = (sg[0] * sg[0] + sg[1] * sg[1] + sg[2] * sg[2]).sqrt();
    if len <= 1e-12 * (1.0 + norm_s) || !len.is_finite() {
        return None;
    }
    Some([-v[0] / len, -v[1] / len, -v[2] / len])
}

/// Whether the neighbour at `r_ji = x_j − x_i` lies in the umbrella of normal `n`.
#[inline]
pub fn in_umbrella(r_ji: &[f64; 3], n: &[f64; 3], h: f64) -> bool {
    // d = x_j − T, T = x_i + h n.
    let d = [r_ji[0] - h * n[0], r_ji[1] - h * n[1], r_ji[2] - h * n[2]];
    let r2 = r_ji[0] * r_ji[0] + r_ji[1] * r_ji[1] + r_ji[2] * r_ji[2];
    if r2 >= 2.0 * h * h {
        d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < h * h
    } else {
        let a = d[0] * n[0] + d[1] * n[1] + d[2] * n[2];
        let t = [d[0] - a * n[0], d[1] - a * n[1], d[2] - a * n[2]];
        a.abs() + (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]).sqrt() < h
    }
}

/// Whether none of the neighbours (given as `r_ji`) lies in the umbrella of normal `n`.
pub fn umbrella_is_empty(n: &[f64; 3], h: f64, mut r_ji: impl Iterator<Item = [f64; 3]>) -> bool {
    !r_ji.any(|r| in_umbrella(&r, n, h))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn umbrella_is_the_cone_then_the_cap() {
        let h = 1.0;
        let n = [0.0, 0.0, 1.0];
        // On the axis: inside from just above the apex to T + h n.
        assert!(in_umbrella(&[0.0, 0.0, 0.05], &n, h));
        assert!(in_umbrella(&[0.0, 0.0, 1.95], &n, h));
        assert!(!in_umbrella(&[0.0, 0.0, 2.05], &n, h));
        // Below the particle: never.
        assert!(!in_umbrella(&[0.0, 0.0, -0.5], &n, h));
        // The cone's half-angle is 45°: 40° in, 50° out (at radius 1 < √2 h).
        let (s40, c40) = 40f64.to_radians().sin_cos();
        let (s50, c50) = 50f64.to_radians().sin_cos();
        assert!(in_umbrella(&[s40, 0.0, c40], &n, h));
        assert!(!in_umbrella(&[s50, 0.0, c50], &n, h));
        // Beyond √2 h the cap: the sphere of radius h about T = (0, 0, 1).
        assert!(in_umbrella(&[0.9, 0.0, 1.3], &n, h));
        assert!(!in_umbrella(&[1.2, 0.0, 0.9], &n, h));
        // The same test in any direction (3-D, off-axis normal).
        let m = [0.6, 0.0, 0.8];
        assert!(in_umbrella(&[0.6, 0.0, 0.8], &m, h));
        assert!(!in_umbrella(&[-0.6, 0.0, -0.8], &m, h));
        assert!(!in_umbrella(&[0.0, 1.0, 0.0], &m, h));
    }

    #[test]
    fn normal_points_out_of_a_half_plane() {
        // Neighbours below: Σ V ∇W_ij points down (∇W_ij ∝ −r_ji), the normal up.
        let sg = [0.0, 0.0, -0.4];
        let l = correction::IDENTITY;
        let n = outward_normal(&l, &sg, true).unwrap();
        assert!((n[2] - 1.0).abs() < 1e-12 && n[0].abs() < 1e-12);
        assert!(outward_normal(&l, &[0.0; 3], true).is_none());
    }
}
