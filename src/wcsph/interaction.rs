//! The WCSPH force sweep: momentum (symmetric pressure term + viscosity) and continuity (with
//! density diffusion) for every particle, as DualSPHysics computes them (Domínguez et al. 2022,
//! Comp. Part. Mech. 9, eqs. (1)–(8); the symmetric pressure term is Monaghan 1992's):
//!
//! ```text
//! dv_i/dt = −Σ_j m_j (p_i + p_j)/(ρ_i ρ_j) ∇_i W_ij + viscosity + g
//! dρ_i/dt = ρ_i Σ_j (m_j/ρ_j) v_ij·∇_i W_ij + D_i
//! ```
//!
//! Boundary particles (DBC, Crespo et al. 2007; with mDBC the density is overwritten before the
//! sweep, [`super::mdbc`]) only evolve their density, from their fluid
//! neighbours; fluid particles see every neighbour. Gravity is added by the integrators.

use rayon::prelude::*;

use crate::sph::grid::{dot, sub, NeighbourList};
use crate::sph::kernel::Kernel;
use crate::sph::periodic::Periodic;

use super::fourtakas_ddt::{self, DensityDiffusion};
use super::lo_shao_laminar_viscosity as laminar;
use super::mdbc::WallVelocities;
use super::monaghan_artificial_viscosity as artificial;
use super::tait_eos::TaitEos;

/// The viscosity model (`ViscoTreatment`, `Visco`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum WcsphViscosity {
    /// Monaghan's α.
    Artificial { alpha: f64 },
    /// Kinematic ν (Lo & Shao 2002).
    Laminar { nu: f64 },
}

/// Constants of the sweep.
#[derive(Clone, Debug)]
pub struct SweepConstants {
    pub eos: TaitEos,
    pub cs0: f64,
    pub mass_bound: f64,
    pub mass_fluid: f64,
    pub viscosity: WcsphViscosity,
    pub visco_bound_factor: f64,
    pub ddt: DensityDiffusion,
    pub gravity: [f64; 3],
}

/// What the sweep returns besides the per-particle arrays.
#[derive(Clone, Copy, Debug, Default)]
pub struct SweepMaxima {
    /// max over pairs of v_ij·r_ij/(r² + η²) (DualSPHysics `ViscDtMax`).
    pub visc_dt: f64,
    /// max |dv/dt| over fluid particles, gravity excluded (DualSPHysics `AceMax`).
    pub ace_max: f64,
}

/// Fills `ace` (fluid acceleration without gravity; zero for boundaries) and `ar` (dρ/dt).
#[allow(clippy::too_many_arguments)]
pub fn sweep(
    k: &Kernel,
    c: &SweepConstants,
    nb: usize,
    pos: &[[f64; 3]],
    vel: &[[f64; 3]],
    rho: &[f64],
    press: &[f64],
    nl: &NeighbourList,
    per: &Periodic,
    walls: Option<&WallVelocities>,
    ace: &mut Vec<[f64; 3]>,
    ar: &mut Vec<f64>,
) -> SweepMaxima {
    let n = pos.len();
    ace.clear();
    ace.resize(n, [0.0; 3]);
    ar.clear();
    ar.resize(n, 0.0);
    let h = k.h;
    let eta2 = 0.01 * h * h;
    let ddt_coef = 2.0 * c.ddt.delta() * h * c.cs0;
    let hydro = c.ddt.hydrostatic();
    let (max_visc, max_ace2) = ace
        .par_iter_mut()
        .zip(ar.par_iter_mut())
        .enumerate()
        .with_min_len(256)
        .map(|(i, (acei, ari))| {
            let pi = pos[i];
            let vi = vel[i];
            let rhoi = rho[i];
            let mut viscdt = 0.0f64;
            let mut a = [0.0f64; 3];
            let mut drho = 0.0f64;
            let mut diff = 0.0f64;
            let mut sees_bound = false;
            let fluid_i = i >= nb;
            for &j in nl.of(i) {
                let j = j as usize;
                let j_bound = j < nb;
                if !fluid_i && j_bound {
                    continue; // DBC: boundaries interact with fluid only
                }
                let rij = per.rij(&pi, &pos[j]);
                let r2 = dot(&rij, &rij);
                if r2 >= k.support2 || r2 < 1e-18 {
                    continue;
                }
                let fp = k.fp(r2.sqrt());
                let vij = sub(&vi, &vel[j]);
                let vr = dot(&vij, &rij);
                let rhoj = rho[j];
                let mut mj = if j_bound { c.mass_bound } else { c.mass_fluid };
                // mDBC2 walls: an off particle weighs nothing; the viscosity sees the
                // wall's tangential velocity, the continuity the wall's own.
                let (vij_visc, vr_visc) = match walls {
                    Some(w) if j_bound && fluid_i => {
                        if !w.on[j] {
                            mj = 0.0;
                        }
                        let vv = sub(&vi, &w.visc_vel[j]);
                        (vv, dot(&vv, &rij))
                    }
                    _ => (vij, vr),
                };
                // Continuity: ρ_i (m_j/ρ_j) v_ij·∇W, ∇W = F′ r_ij.
                drho += mj / rhoj * vr * fp;
                let vr_rr = vr_visc / (r2 + eta2);
                viscdt = viscdt.max(vr_rr);
                if !fluid_i {
                    continue;
                }
                // Symmetric pressure term.
                let mut coef = -mj * (press[i] + press[j]) / (rhoi * rhoj);
                let mut lam = 0.0;
                match c.viscosity {
                    WcsphViscosity::Artificial { alpha } => {
                        let al = if j_bound {
                            alpha * c.visco_bound_factor
                        } else {
                            alpha
                        };
                        coef -= artificial::pair_coefficient(
                            al, c.cs0, h, eta2, vr_visc, r2, rhoi, rhoj, mj,
                        );
                    }
                    WcsphViscosity::Laminar { nu } => {
                        let nuj = if j_bound {
                            nu * c.visco_bound_factor
                        } else {
                            nu
                        };
                        lam = laminar::pair_coefficient(nuj, eta2, fp * r2, r2, rhoi, rhoj, mj);
                    }
                }
                for d in 0..3 {
                    a[d] += coef * fp * rij[d] + lam * vij_visc[d];
                }
                sees_bound |= j_bound;
                if c.ddt.uses_pair(j_bound) {
                    diff += fourtakas_ddt::pair_term(
                        &c.eos,
                        hydro,
                        rhoi,
                        rhoj,
                        mj,
                        fp,
                        r2,
                        eta2,
                        if hydro { dot(&c.gravity, &rij) } else { 0.0 },
                    );
                }
            }
            let mut ri = rhoi * drho;
            if fluid_i && !(sees_bound && c.ddt.drops_near_boundary()) {
                ri += ddt_coef * diff;
            }
            *ari = ri;
            *acei = a;
            let a2 = if fluid_i { dot(&a, &a) } else { 0.0 };
            (viscdt, a2)
        })
        .reduce(|| (0.0, 0.0), |x, y| (x.0.max(y.0), x.1.max(y.1)));
    SweepMaxima {
        visc_dt: max_visc,
        ace_max: max_ace2.sqrt(),
    }
}
