//! SPH interpolation at arbitrary points, as MeasureTool does it: Wendland kernel with the
//! run's `h`, particle volumes `m/ρ`, Shepard normalisation ("kernel correction") when the
//! kernel sum reaches `kclimit`, otherwise the dummy value (or the raw sum), and the free
//! surface of vertical point lines from the kernel sum.
//!
//! Sums are accumulated in double and the result rounded to float, which reproduces the real
//! tool's float output of the fixtures.

use std::collections::HashMap;

/// Wendland C2 kernel (support 2h), 2-D or 3-D normalisation as DualSPHysics.
#[derive(Debug, Clone, Copy)]
pub struct Kernel {
    h: f64,
    alpha: f64,
}

impl Kernel {
    /// Kernel of smoothing length `h`; `dim2` selects `7/(4πh²)` instead of `21/(16πh³)`.
    pub fn new(h: f64, dim2: bool) -> Self {
        let pi = std::f64::consts::PI;
        let alpha = if dim2 {
            7.0 / (4.0 * pi * h * h)
        } else {
            21.0 / (16.0 * pi * h * h * h)
        };
        Self { h, alpha }
    }

    /// Support radius 2h.
    pub fn radius(&self) -> f64 {
        2.0 * self.h
    }

    /// W(r) from r²; zero outside the support.
    pub fn w(&self, r2: f64) -> f64 {
        let q = r2.sqrt() / self.h;
        if q >= 2.0 {
            return 0.0;
        }
        let wq = 1.0 - 0.5 * q;
        let wq2 = wq * wq;
        self.alpha * wq2 * wq2 * (2.0 * q + 1.0)
    }
}

/// Particles bucketed in cells of size 2h, so each point only visits nearby particles.
pub struct CellGrid<'a> {
    pos: &'a [[f64; 3]],
    cell: f64,
    dim2: bool,
    cells: HashMap<[i64; 3], Vec<usize>>,
}

impl<'a> CellGrid<'a> {
    /// Buckets `pos`; in 2-D the y coordinate is ignored.
    pub fn new(pos: &'a [[f64; 3]], radius: f64, dim2: bool) -> Self {
        let cell = if radius > 0.0 && radius.is_finite() {
            radius
        } else {
            1.0
        };
        let mut cells: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
        for (i, p) in pos.iter().enumerate() {
            cells.entry(key(p, cell, dim2)).or_default().push(i);
        }
        Self {
            pos,
            cell,
            dim2,
            cells,
        }
    }

    /// Calls `f(j, r²)` for every particle within `radius` of `p`, in particle order within
    /// each cell.
    pub fn for_near(&self, p: &[f64; 3], radius: f64, mut f: impl FnMut(usize, f64)) {
        let k = key(p, self.cell, self.dim2);
        let r2max = radius * radius;
        let ys: &[i64] = if self.dim2 { &[0] } else { &[-1, 0, 1] };
        for dx in -1..=1 {
            for &dy in ys {
                for dz in -1..=1 {
                    let Some(list) = self.cells.get(&[k[0] + dx, k[1] + dy, k[2] + dz]) else {
                        continue;
                    };
                    for &j in list {
                        let q = &self.pos[j];
                        let ddy = if self.dim2 { 0.0 } else { p[1] - q[1] };
                        let r2 = (p[0] - q[0]).powi(2) + ddy * ddy + (p[2] - q[2]).powi(2);
                        if r2 < r2max {
                            f(j, r2);
                        }
                    }
                }
            }
        }
    }
}

fn key(p: &[f64; 3], cell: f64, dim2: bool) -> [i64; 3] {
    let c = |x: f64| (x / cell).floor().clamp(-1e15, 1e15) as i64;
    [c(p[0]), if dim2 { 0 } else { c(p[1]) }, c(p[2])]
}

/// Kernel-correction settings (`-kclimit`, `-kcusedummy`, `-kcdummy`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KcRule {
    /// Minimum kernel sum for Shepard normalisation.
    pub limit: f64,
    /// Below the limit, write `dummy` instead of the raw sum.
    pub use_dummy: bool,
    /// Value written below the limit.
    pub dummy: f64,
}

impl Default for KcRule {
    fn default() -> Self {
        Self {
            limit: 0.5,
            use_dummy: true,
            dummy: 0.0,
        }
    }
}

/// Interpolation of `nchan` per-particle channels (`chan[c][j]`) at `points`.
/// Returns the kernel sums and, per channel, the values at every point.
pub fn interpolate(
    grid: &CellGrid<'_>,
    kernel: &Kernel,
    vol: &[f64],
    chan: &[Vec<f64>],
    points: &[[f64; 3]],
    rule: KcRule,
) -> (Vec<f64>, Vec<Vec<f64>>) {
    let mut kcs = Vec::with_capacity(points.len());
    let mut out = vec![Vec::with_capacity(points.len()); chan.len()];
    let mut sums = vec![0.0f64; chan.len()];
    for p in points {
        sums.iter_mut().for_each(|s| *s = 0.0);
        let mut kc = 0.0;
        grid.for_near(p, kernel.radius(), |j, r2| {
            let wv = kernel.w(r2) * vol[j];
            kc += wv;
            for (s, c) in sums.iter_mut().zip(chan) {
                *s += c[j] * wv;
            }
        });
        for (o, s) in out.iter_mut().zip(&sums) {
            o.push(if kc >= rule.limit {
                s / kc
            } else if rule.use_dummy {
                rule.dummy
            } else {
                *s
            });
        }
        kcs.push(kc);
    }
    (kcs, out)
}

/// Free-surface height along one vertical line of points (`z` ascending) with kernel sums
/// `kc`: the highest crossing of `threshold`, linearly interpolated between the last point at
/// or above it and the first one below it going up. A line whose top point is still "in the
/// fluid" gives the top z; a line with no fluid gives its lowest z.
pub fn elevation(z: &[f64], kc: &[f64], threshold: f64) -> f64 {
    let n = z.len().min(kc.len());
    if n == 0 {
        return 0.0;
    }
    match (0..n).rev().find(|&k| kc[k] >= threshold) {
        None => z[0],
        Some(k) if k + 1 == n => z[k],
        Some(k) => {
            let (k0, k1) = (kc[k], kc[k + 1]);
            let t = if k0 > k1 {
                (k0 - threshold) / (k0 - k1)
            } else {
                0.0
            };
            z[k] + (z[k + 1] - z[k]) * t
        }
    }
}

/// Water height as a resistance wave probe reads it: the line's lowest z plus the length of
/// the line where the kernel sum is at or above `threshold` (linear between points), wherever
/// along the line it is. For water that fills the line from its foot up this equals
/// [`elevation`]; a sheet of spray crossing the line above a dry gap adds its thickness, not
/// its height. (SPHERIC Test 2 at dp = 0.02: a jet thrown over the box crosses gauge H1 at
/// 0.4–0.6 m, 0.1 s before the water reaches it, and the highest crossing reads 0.59 m.)
pub fn wetted_height(z: &[f64], kc: &[f64], threshold: f64) -> f64 {
    let n = z.len().min(kc.len());
    if n == 0 {
        return 0.0;
    }
    let mut wet = 0.0;
    for k in 0..n.saturating_sub(1) {
        let (a, b) = (kc[k] - threshold, kc[k + 1] - threshold);
        let dz = z[k + 1] - z[k];
        wet += if a >= 0.0 && b >= 0.0 {
            dz
        } else if a >= 0.0 {
            dz * a / (a - b)
        } else if b >= 0.0 {
            dz * b / (b - a)
        } else {
            0.0
        };
    }
    z[0] + wet
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A column from the foot up reads as the highest crossing; a sheet above a dry gap adds
    /// only its thickness; a dry line reads its foot.
    #[test]
    fn wetted_height_counts_only_wet_lengths() {
        let z = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
        let column = [1.0, 1.0, 0.2, 0.0, 0.0, 0.0];
        assert!((wetted_height(&z, &column, 0.6) - elevation(&z, &column, 0.6)).abs() < 1e-12);
        assert!((wetted_height(&z, &column, 0.6) - 1.5).abs() < 1e-12);
        // The same column and a sheet around z = 4 (wet from 3.5 to 4.5 at threshold 0.5).
        let sheet = [1.0, 1.0, 0.2, 0.0, 1.0, 0.0];
        assert!((elevation(&z, &sheet, 0.5) - 4.5).abs() < 1e-12);
        let w = wetted_height(&z, &sheet, 0.5);
        // The column up to its crossing at 1.625, plus the sheet from 3.5 to 4.5.
        assert!((w - (1.625 + 1.0)).abs() < 1e-12, "{w}");
        assert_eq!(wetted_height(&z, &[0.0; 6], 0.5), 0.0);
        assert_eq!(wetted_height(&z, &[1.0; 6], 0.5), 5.0);
    }

    #[test]
    fn kernel_integrates_to_one_in_2d() {
        let h = 0.02;
        let k = Kernel::new(h, true);
        let dx = h / 50.0;
        let mut s = 0.0;
        for i in -110..=110 {
            for j in -110..=110 {
                let r2 = (f64::from(i) * dx).powi(2) + (f64::from(j) * dx).powi(2);
                s += k.w(r2) * dx * dx;
            }
        }
        assert!((s - 1.0).abs() < 1e-3, "{s}");
    }

    #[test]
    fn shepard_reproduces_a_constant() {
        let pos: Vec<[f64; 3]> = (0..100)
            .map(|i| [f64::from(i % 10) * 0.01, 0.0, f64::from(i / 10) * 0.01])
            .collect();
        let vol = vec![1e-4; 100];
        let k = Kernel::new(0.0141, true);
        let g = CellGrid::new(&pos, k.radius(), true);
        let (kc, v) = interpolate(
            &g,
            &k,
            &vol,
            &[vec![7.0; 100]],
            &[[0.045, 0.0, 0.045], [5.0, 0.0, 5.0]],
            KcRule::default(),
        );
        assert!((kc[0] - 1.0).abs() < 0.05);
        assert!((v[0][0] - 7.0).abs() < 1e-12);
        assert_eq!(v[0][1], 0.0);
    }

    #[test]
    fn elevation_crossing() {
        let z = [0.0, 1.0, 2.0, 3.0];
        assert_eq!(elevation(&z, &[1.0, 1.0, 0.2, 0.0], 0.6), 1.5);
        assert_eq!(elevation(&z, &[0.0; 4], 0.4), 0.0);
        assert_eq!(elevation(&z, &[1.0; 4], 0.4), 3.0);
    }

    /// Still tank, analytical: a lattice of `n` layers of spacing `dp` (volume dp³ each, the
    /// way GenCase fills a box) is water of depth n·dp. In the continuum the kernel sum at the
    /// plane surface of a half-space is exactly 1/2, so the 0.5 crossing must land on the depth;
    /// the lattice sum differs from the integral by well under 1 % at h = √3·dp (DualSPHysics's
    /// coefh = 1 in 3-D), which the sum's slope there (≈ 0.6/h) turns into hundredths of dp
    /// (measured: −0.0014 dp at both spacings); 0.1 dp leaves room and still fails on a
    /// half-layer shift or on the 0.4 threshold of MeasureTool's default (measured +0.22 dp).
    #[test]
    fn elevation_of_a_still_tank_is_its_depth() {
        for (dp, layers) in [(0.04, 12usize), (0.01, 20)] {
            let h = 3f64.sqrt() * dp;
            let kernel = Kernel::new(h, false);
            let side = 14usize;
            let mut pos = Vec::new();
            for i in 0..side {
                for j in 0..side {
                    for k in 0..layers {
                        let c = |n: usize| (n as f64 + 0.5) * dp;
                        pos.push([c(i), c(j), c(k)]);
                    }
                }
            }
            let vol = vec![dp * dp * dp; pos.len()];
            let grid = CellGrid::new(&pos, kernel.radius(), false);
            let depth = layers as f64 * dp;
            let mid = side as f64 * dp / 2.0;
            let z: Vec<f64> = (0..=400)
                .map(|k| f64::from(k) * 2.0 * depth / 400.0)
                .collect();
            let pts: Vec<[f64; 3]> = z.iter().map(|&z| [mid, mid, z]).collect();
            let (kc, _) = interpolate(&grid, &kernel, &vol, &[], &pts, KcRule::default());
            let eta = elevation(&z, &kc, 0.5);
            assert!(
                (eta - depth).abs() < 0.1 * dp,
                "dp {dp}: eta {eta}, depth {depth}"
            );
            let eta4 = elevation(&z, &kc, 0.4);
            assert!(eta4 - depth > 0.1 * dp, "dp {dp}: 0.4 gives {eta4}");
        }
    }

    /// A film one particle thick on a floor (one wall layer at z = 0, fluid at z = dp): with the
    /// wall particles in the sum the 0.5 crossing lies dp/2 above the film, so the height above
    /// the floor surface (z = dp/2, where the film's volume starts) is dp (measured 0.986 dp);
    /// the fluid alone never reaches 0.5 in one layer (its peak is 0.43), which is why
    /// tools/validate_dambreak3d.sh keeps the walls in the elevation sum.
    #[test]
    fn a_film_one_particle_thick_counts_only_with_the_floor_in_the_sum() {
        let dp = 0.04;
        let kernel = Kernel::new(3f64.sqrt() * dp, false);
        let side = 14usize;
        let layer = |z: f64| -> Vec<[f64; 3]> {
            (0..side * side)
                .map(|n| [(n / side) as f64 * dp, (n % side) as f64 * dp, z])
                .collect()
        };
        let fluid = layer(dp);
        let both: Vec<[f64; 3]> = layer(0.0).into_iter().chain(fluid.clone()).collect();
        let mid = (side / 2) as f64 * dp;
        let z: Vec<f64> = (0..=200)
            .map(|k| dp / 2.0 + f64::from(k) * 0.02 * dp)
            .collect();
        let pts: Vec<[f64; 3]> = z.iter().map(|&z| [mid, mid, z]).collect();
        let eta = |pos: &[[f64; 3]]| {
            let grid = CellGrid::new(pos, kernel.radius(), false);
            let vol = vec![dp * dp * dp; pos.len()];
            let (kc, _) = interpolate(&grid, &kernel, &vol, &[], &pts, KcRule::default());
            elevation(&z, &kc, 0.5)
        };
        let h = eta(&both) - dp / 2.0;
        assert!((h - dp).abs() < 0.1 * dp, "film height {h}");
        assert_eq!(eta(&fluid), z[0]);
    }
}
