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

/// One fluid particle i and its neighbour j, as the momentum equation sees the pair.
pub struct PairState {
    /// r_i − r_j (nearest image), its square, and F′(|r_ij|) (∇_i W = F′ r_ij).
    pub rij: [f64; 3],
    pub r2: f64,
    pub fp: f64,
    /// v_i − v_j with the velocity the viscosity sees on j (mDBC2 walls: tangential), and
    /// its product with r_ij.
    pub vij_visc: [f64; 3],
    pub vr_visc: f64,
    pub rho: (f64, f64),
    pub press: (f64, f64),
    pub mj: f64,
    pub j_bound: bool,
}

/// The acceleration of i due to j: (pressure part, viscous part). The body force of
/// [`block_forces`] sums the same terms, so a moving wall feels what the fluid felt.
pub fn momentum_pair(k: &Kernel, c: &SweepConstants, p: &PairState) -> ([f64; 3], [f64; 3]) {
    let h = k.h;
    let eta2 = 0.01 * h * h;
    let (rhoi, rhoj) = p.rho;
    // Symmetric pressure term.
    let cp = -p.mj * (p.press.0 + p.press.1) / (rhoi * rhoj);
    let (mut cv, mut lam) = (0.0, 0.0);
    match c.viscosity {
        WcsphViscosity::Artificial { alpha } => {
            let al = if p.j_bound {
                alpha * c.visco_bound_factor
            } else {
                alpha
            };
            cv = -artificial::pair_coefficient(
                al, c.cs0, h, eta2, p.vr_visc, p.r2, rhoi, rhoj, p.mj,
            );
        }
        WcsphViscosity::Laminar { nu } => {
            let nuj = if p.j_bound {
                nu * c.visco_bound_factor
            } else {
                nu
            };
            lam = laminar::pair_coefficient(nuj, eta2, p.fp * p.r2, p.r2, rhoi, rhoj, p.mj);
        }
    }
    let mut ap = [0.0; 3];
    let mut av = [0.0; 3];
    for d in 0..3 {
        ap[d] = cp * p.fp * p.rij[d];
        av[d] = cv * p.fp * p.rij[d] + lam * p.vij_visc[d];
    }
    (ap, av)
}

/// The state a force sweep reads (boundary particles `0..nb`, then fluid).
pub struct SweepInputs<'a> {
    pub k: &'a Kernel,
    pub c: &'a SweepConstants,
    pub nb: usize,
    pub pos: &'a [[f64; 3]],
    pub vel: &'a [[f64; 3]],
    pub rho: &'a [f64],
    pub press: &'a [f64],
    pub nl: &'a NeighbourList,
    pub per: &'a Periodic,
    /// mDBC2's wall velocities (`None`: the walls' own velocity everywhere).
    pub walls: Option<&'a WallVelocities>,
}

/// Fills `ace` (fluid acceleration without gravity; zero for boundaries) and `ar` (dρ/dt).
pub fn sweep(inp: &SweepInputs<'_>, ace: &mut Vec<[f64; 3]>, ar: &mut Vec<f64>) -> SweepMaxima {
    let &SweepInputs {
        k,
        c,
        nb,
        pos,
        vel,
        rho,
        press,
        nl,
        per,
        walls,
    } = inp;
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
                // The continuity sees the wall's own velocity, the viscosity what mDBC2 set.
                let (mj, vij_visc, vr_visc) = if j_bound && fluid_i {
                    let (vw, mw) = wall_as_seen(c, walls, vel, j);
                    let vv = sub(&vi, &vw);
                    (mw, vv, dot(&vv, &rij))
                } else {
                    let m = if j_bound { c.mass_bound } else { c.mass_fluid };
                    (m, vij, vr)
                };
                // Continuity: ρ_i (m_j/ρ_j) v_ij·∇W, ∇W = F′ r_ij.
                drho += mj / rhoj * vr * fp;
                let vr_rr = vr_visc / (r2 + eta2);
                viscdt = viscdt.max(vr_rr);
                if !fluid_i {
                    continue;
                }
                let (ap, av) = momentum_pair(
                    k,
                    c,
                    &PairState {
                        rij,
                        r2,
                        fp,
                        vij_visc,
                        vr_visc,
                        rho: (rhoi, rhoj),
                        press: (press[i], press[j]),
                        mj,
                        j_bound,
                    },
                );
                for d in 0..3 {
                    a[d] += ap[d] + av[d];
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

/// Boundary particle `j` as a fluid neighbour sees it: the velocity its viscosity sees (mDBC2's
/// where set, else the wall's own) and its mass (0 for a particle mDBC2 switched off).
fn wall_as_seen(
    c: &SweepConstants,
    walls: Option<&WallVelocities>,
    vel: &[[f64; 3]],
    j: usize,
) -> ([f64; 3], f64) {
    match walls {
        Some(w) => (w.visc_vel[j], if w.on[j] { c.mass_bound } else { 0.0 }),
        None => (vel[j], c.mass_bound),
    }
}

/// The force of the fluid on each moving block (one entry per motion reference): minus the
/// sum, over the fluid particles i next to its particles j, of m_i times i's acceleration due to
/// j as the sweep computes it ([`momentum_pair`]), split into pressure and viscous parts. The
/// pressures are the EOS's, absolute, as DualSPHysics sums them.
pub fn block_forces(
    inp: &SweepInputs<'_>,
    motion: &crate::motion::MovingBoundary,
) -> Vec<crate::isph::step::BlockForce> {
    let &SweepInputs {
        k,
        c,
        nb,
        pos,
        vel,
        rho,
        press,
        nl,
        per,
        walls,
    } = inp;
    let nref = motion.motion().n_refs();
    let zero = || vec![([0.0f64; 3], [0.0f64; 3]); nref];
    let add = |mut a: Vec<([f64; 3], [f64; 3])>, b: Vec<([f64; 3], [f64; 3])>| {
        for (x, y) in a.iter_mut().zip(&b) {
            for d in 0..3 {
                x.0[d] += y.0[d];
                x.1[d] += y.1[d];
            }
        }
        a
    };
    let sums = (nb..pos.len())
        .into_par_iter()
        .fold(zero, |mut acc, i| {
            for &j in nl.of(i) {
                let j = j as usize;
                let Some(r) = (j < nb).then(|| motion.reference_of(j)).flatten() else {
                    continue;
                };
                let rij = per.rij(&pos[i], &pos[j]);
                let r2 = dot(&rij, &rij);
                if r2 >= k.support2 || r2 < 1e-18 {
                    continue;
                }
                let (vj, mj) = wall_as_seen(c, walls, vel, j);
                let vij_visc = sub(&vel[i], &vj);
                let (ap, av) = momentum_pair(
                    k,
                    c,
                    &PairState {
                        rij,
                        r2,
                        fp: k.fp(r2.sqrt()),
                        vij_visc,
                        vr_visc: dot(&vij_visc, &rij),
                        rho: (rho[i], rho[j]),
                        press: (press[i], press[j]),
                        mj,
                        j_bound: true,
                    },
                );
                let (fp, fv) = &mut acc[r as usize];
                for d in 0..3 {
                    fp[d] -= c.mass_fluid * ap[d];
                    fv[d] -= c.mass_fluid * av[d];
                }
            }
            acc
        })
        .reduce(zero, add);
    sums.into_iter()
        .enumerate()
        .map(|(r, (pressure, viscous))| crate::isph::step::BlockForce {
            reference: r as u32,
            pressure,
            viscous,
        })
        .collect()
}
