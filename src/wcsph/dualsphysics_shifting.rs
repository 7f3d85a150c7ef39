//! DualSPHysics's particle shifting (Lind et al. 2012 form, DualSPHysics `Shifting` 1–3,
//! `ShiftCoef`, `ShiftTFS`; Domínguez et al. 2022, Comp. Part. Mech. 9, §2.7):
//!
//! ```text
//! δr_i = A h |u_i| Δt ∇C_i,   ∇C_i = Σ_j (m_j/ρ_j) ∇_i W_ij,   A = ShiftCoef (< 0)
//! ```
//!
//! With a free-surface threshold `ShiftTFS` > 0 the shift is scaled by (D_i − TFS)/(d − TFS)
//! and switched off below it, D_i = −Σ_j (m_j/ρ_j) r_ij·∇_i W_ij being the position divergence.
//! Mode 1 (`NoBound`) switches a particle's shift off as soon as any boundary particle is in its
//! support, mode 2 (`NoFixed`) only for fixed boundaries, mode 3 (`Full`) never. Each component
//! is capped from above at 0.1 dp — DualSPHysics's own rule, which leaves negative components
//! uncapped; we keep it, since the point of this mode is to reproduce DualSPHysics.

use rayon::prelude::*;

use crate::sph::grid::{dot, NeighbourList};
use crate::sph::kernel::Kernel;
use crate::sph::periodic::Periodic;

/// `Shifting` of the case's parameters.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShiftMode {
    None,
    NoBound,
    NoFixed,
    Full,
}

impl ShiftMode {
    pub fn from_param(v: u32) -> ShiftMode {
        match v {
            1 => ShiftMode::NoBound,
            2 => ShiftMode::NoFixed,
            3 => ShiftMode::Full,
            _ => ShiftMode::None,
        }
    }
}

/// Shifting settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shifting {
    pub mode: ShiftMode,
    /// `ShiftCoef` (A, negative; DualSPHysics default −2).
    pub coef: f64,
    /// `ShiftTFS` (0 = no free-surface treatment).
    pub tfs: f64,
}

/// ∇C and D of every fluid particle (index `i − nb`), `None` where the mode cancels the shift
/// (a boundary neighbour in `NoBound`/`NoFixed` mode). Evaluated at the positions of the force
/// sweep, as DualSPHysics accumulates them in the same interaction.
#[allow(clippy::too_many_arguments)]
pub fn concentration(
    k: &Kernel,
    mode: ShiftMode,
    nb: usize,
    is_fixed: &(dyn Fn(usize) -> bool + Sync),
    pos: &[[f64; 3]],
    rho: &[f64],
    mass: (f64, f64),
    nl: &NeighbourList,
    per: &Periodic,
) -> Vec<Option<([f64; 3], f64)>> {
    (nb..pos.len())
        .into_par_iter()
        .map(|i| {
            let mut g = [0.0; 3];
            let mut d = 0.0;
            for &j in nl.of(i) {
                let j = j as usize;
                let rij = per.rij(&pos[i], &pos[j]);
                let r2 = dot(&rij, &rij);
                if r2 >= k.support2 || r2 < 1e-18 {
                    continue;
                }
                if j < nb {
                    let cancels = match mode {
                        ShiftMode::NoBound => true,
                        ShiftMode::NoFixed => is_fixed(j),
                        _ => false,
                    };
                    if cancels {
                        return None;
                    }
                }
                let fp = k.fp(r2.sqrt());
                let vj = if j < nb { mass.0 } else { mass.1 } / rho[j];
                for a in 0..3 {
                    g[a] += vj * fp * rij[a];
                }
                d -= vj * fp * r2;
            }
            Some((g, d))
        })
        .collect()
}

/// The shift of every fluid particle for a step of `dt` (DualSPHysics `RunShifting`).
#[allow(clippy::too_many_arguments)]
pub fn shifts(
    s: &Shifting,
    h: f64,
    dp: f64,
    dim2: bool,
    dt: f64,
    vel: &[[f64; 3]],
    nb: usize,
    conc: &[Option<([f64; 3], f64)>],
) -> Vec<[f64; 3]> {
    let coef = dt * s.coef * h;
    let dim = if dim2 { 2.0 } else { 3.0 };
    let maxdist = 0.1 * dp;
    conc.par_iter()
        .enumerate()
        .map(|(off, c)| {
            let Some((g, d)) = c else {
                return [0.0; 3];
            };
            let u = vel[nb + off];
            let mut umagn = coef * dot(&u, &u).sqrt();
            if s.tfs != 0.0 {
                if *d < s.tfs {
                    umagn = 0.0;
                } else {
                    umagn *= (d - s.tfs) / (dim - s.tfs);
                }
            }
            let mut out = [0.0; 3];
            for a in 0..3 {
                out[a] = (g[a] * umagn).min(maxdist);
            }
            if dim2 {
                out[1] = 0.0;
            }
            out
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sph::grid::CellGrid;
    use crate::sph::kernel::KernelKind;

    /// A 2-D lattice with one particle displaced: the shift pushes it back towards its lattice
    /// node (down the concentration gradient), an undisturbed interior particle does not move,
    /// and the cap holds.
    #[test]
    fn shift_moves_a_displaced_particle_back_and_leaves_the_lattice_alone() {
        let dp = 0.01;
        let k = Kernel::new(KernelKind::Wendland, 1.2 * dp * 2f64.sqrt(), 2);
        let n = 21;
        let mut pos = Vec::new();
        for iz in 0..n {
            for ix in 0..n {
                pos.push([ix as f64 * dp, 0.0, iz as f64 * dp]);
            }
        }
        let centre = 10 * n + 10;
        let probe = 10 * n + 14; // an undisturbed interior particle
        pos[centre][0] += 0.2 * dp;
        let rad = k.support;
        let nl = CellGrid::build(&pos, rad, true).neighbours(&pos, rad);
        let rho = vec![1000.0; pos.len()];
        let m = 1000.0 * dp * dp;
        let conc = concentration(
            &k,
            ShiftMode::Full,
            0,
            &|_| true,
            &pos,
            &rho,
            (m, m),
            &nl,
            &Periodic::none(),
        );
        let vel = vec![[1.0, 0.0, 0.0]; pos.len()];
        let s = Shifting {
            mode: ShiftMode::Full,
            coef: -2.0,
            tfs: 0.0,
        };
        let dt = 1e-3;
        let d = shifts(&s, k.h, dp, true, dt, &vel, 0, &conc);
        // Back towards the node: negative x, and at most the 0.1 dp cap in size.
        assert!(d[centre][0] < 0.0, "{:?}", d[centre]);
        assert!(d[centre][0].abs() <= 0.1 * dp + 1e-15);
        // A particle four nodes away (beyond the 3.4 dp support) sits in a perfect lattice.
        assert!(
            d[probe][0].abs() < 1e-3 * d[centre][0].abs(),
            "{:?}",
            d[probe]
        );
        // Boundary cancellation: with the first row as "boundary", NoBound zeroes a particle
        // that has it in reach and keeps one that has not.
        let nb = n;
        let conc = concentration(
            &k,
            ShiftMode::NoBound,
            nb,
            &|_| true,
            &pos,
            &rho,
            (m, m),
            &nl,
            &Periodic::none(),
        );
        assert!(conc[n].is_none(), "second row touches the first");
        assert!(conc[centre - nb].is_some());
        // Free-surface threshold: TFS above the bulk value switches every shift off.
        let s = Shifting { tfs: 2.5, ..s };
        let conc = concentration(
            &k,
            ShiftMode::Full,
            0,
            &|_| true,
            &pos,
            &rho,
            (m, m),
            &nl,
            &Periodic::none(),
        );
        let d = shifts(&s, k.h, dp, true, dt, &vel, 0, &conc);
        assert!(d.iter().all(|v| *v == [0.0; 3]));
    }
}
