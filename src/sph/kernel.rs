//! SPH smoothing kernels (spec/isph.md §2.1).
//!
//! Every kernel is written as `W(r)` and `F′(r) = (1/r) dW/dr`, so that the kernel gradient is
//! `∇_i W_ij = F′_ij · r_ij`. Operators in `isph` only ever need these two numbers per pair, which
//! keeps them kernel-agnostic and identical on the CPU and GPU.
//!
//! 2-D cases live in the x–z plane (DualSPHysics's convention); the normalisation constant is the
//! only thing that depends on the dimension.

use std::f64::consts::PI;

/// The kernels DualSPHysics offers (`Kernel` parameter: 1 cubic, 2 Wendland).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum KernelKind {
    /// Cubic spline (Monaghan & Lattanzio 1985), support 2h.
    Cubic,
    /// Wendland C2 (Wendland 1995), support 2h. The default: no pairing instability.
    Wendland,
}

/// A kernel bound to a smoothing length and a dimension, with its constants precomputed.
#[derive(Clone, Copy, Debug)]
pub struct Kernel {
    pub kind: KernelKind,
    pub h: f64,
    pub dim: usize,
    /// Normalisation α_d (already divided by h^d).
    alpha: f64,
    /// Support radius κh.
    pub support: f64,
    pub support2: f64,
}

impl Kernel {
    pub fn new(kind: KernelKind, h: f64, dim: usize) -> Self {
        let alpha = match (kind, dim) {
            (KernelKind::Wendland, 2) => 7.0 / (4.0 * PI * h * h),
            (KernelKind::Wendland, _) => 21.0 / (16.0 * PI * h * h * h),
            (KernelKind::Cubic, 2) => 10.0 / (7.0 * PI * h * h),
            (KernelKind::Cubic, _) => 1.0 / (PI * h * h * h),
        };
        let support = 2.0 * h;
        Kernel {
            kind,
            h,
            dim,
            alpha,
            support,
            support2: support * support,
        }
    }

    /// Kernel value W(r).
    #[inline]
    pub fn w(&self, r: f64) -> f64 {
        let q = r / self.h;
        if q >= 2.0 {
            return 0.0;
        }
        match self.kind {
            KernelKind::Wendland => {
                let t = 1.0 - 0.5 * q;
                let t2 = t * t;
                self.alpha * (1.0 + 2.0 * q) * t2 * t2
            }
            KernelKind::Cubic => {
                if q < 1.0 {
                    self.alpha * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
                } else {
                    let t = 2.0 - q;
                    self.alpha * 0.25 * t * t * t
                }
            }
        }
    }

    /// Gradient factor F′(r) = (1/r) dW/dr (≤ 0), defined for r > 0.
    #[inline]
    pub fn fp(&self, r: f64) -> f64 {
        let q = r / self.h;
        if q >= 2.0 {
            return 0.0;
        }
        let h2 = self.h * self.h;
        match self.kind {
            KernelKind::Wendland => {
                let t = 1.0 - 0.5 * q;
                -5.0 * self.alpha / h2 * t * t * t
            }
            KernelKind::Cubic => {
                if q < 1.0 {
                    self.alpha / h2 * (-3.0 + 2.25 * q)
                } else {
                    let t = 2.0 - q;
                    -0.75 * self.alpha / h2 * t * t / q
                }
            }
        }
    }

    /// Full-support value of the position divergence, `d` (2 or 3).
    pub fn full_divergence(&self) -> f64 {
        self.dim as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Σ V W over a regular lattice must be 1 (partition of unity) for every kernel and dimension.
    fn lattice_sums(k: &Kernel, dp: f64) -> (f64, f64) {
        let n = (k.support / dp).ceil() as i64 + 1;
        let vol = dp.powi(k.dim as i32);
        let (mut sw, mut sd) = (0.0, 0.0);
        let ny = if k.dim == 3 { n } else { 0 };
        for i in -n..=n {
            for j in -ny..=ny {
                for l in -n..=n {
                    let r2 = ((i * i + j * j + l * l) as f64) * dp * dp;
                    let r = r2.sqrt();
                    sw += vol * k.w(r);
                    if r > 0.0 {
                        // D = -Σ V r·∇W = -Σ V F′ r²
                        sd -= vol * k.fp(r) * r2;
                    }
                }
            }
        }
        (sw, sd)
    }

    #[test]
    fn kernels_are_normalised_and_divergence_is_dimension() {
        for kind in [KernelKind::Wendland, KernelKind::Cubic] {
            for dim in [2usize, 3] {
                // A fine lattice makes the sums quadratures of the continuous integrals.
                let h = 0.013;
                let k = Kernel::new(kind, h, dim);
                let (sw, sd) = lattice_sums(&k, h / 8.0);
                assert!((sw - 1.0).abs() < 1e-3, "{kind:?} {dim}D ΣVW = {sw}");
                assert!((sd - dim as f64).abs() < 2e-3, "{kind:?} {dim}D D = {sd}");
            }
        }
    }

    #[test]
    fn gradient_factor_matches_finite_difference() {
        for kind in [KernelKind::Wendland, KernelKind::Cubic] {
            let k = Kernel::new(kind, 0.02, 2);
            for &r in &[0.003, 0.011, 0.019, 0.027, 0.0399] {
                let e = 1e-7;
                let dwdr = (k.w(r + e) - k.w(r - e)) / (2.0 * e);
                let fp = k.fp(r) * r;
                assert!((dwdr - fp).abs() < 1e-6 * k.w(0.0) / k.h, "{kind:?} r={r}");
            }
        }
    }
}
