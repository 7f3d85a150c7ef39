//! DualSPHysics-faithful weakly compressible SPH (`isph run ... -wcsph`), for side-by-side
//! comparisons with the ISPH solver. One file per published model:
//!
//! * [`tait_eos`] — Tait equation of state (Monaghan 1994)
//! * [`monaghan_artificial_viscosity`] — artificial viscosity (Monaghan 1992)
//! * [`lo_shao_laminar_viscosity`] — laminar viscosity (Lo & Shao 2002)
//! * [`fourtakas_ddt`] — density diffusion (Molteni & Colagrossi 2009; Fourtakas et al. 2019)
//! * [`verlet`], [`symplectic`] — DualSPHysics's time integrators
//! * [`dualsphysics_dt`] — the variable time step (Monaghan & Kos 1999)
//! * [`interaction`] — the momentum/continuity sweep with DBC walls (Crespo et al. 2007)
//! * [`mdbc`] — the modified DBC wall densities (English et al. 2022)
//!
//! Formulation as in Domínguez et al. (2022), "DualSPHysics: from fluid dynamics to
//! multiphysics problems", Comp. Part. Mech. 9, 867–895.

pub mod cases;
pub mod dualsphysics_dt;
pub mod dualsphysics_shifting;
pub mod fourtakas_ddt;
pub mod interaction;
pub mod lo_shao_laminar_viscosity;
pub mod mdbc;
pub mod monaghan_artificial_viscosity;
pub mod setup;
pub mod step;
pub mod symplectic;
pub mod tait_eos;
pub mod verlet;

pub use crate::run::solver::Solver;
pub use setup::options_for;
pub use step::{CpuWcsph, TimeStepping, WcsphOptions, WcsphPhysics};

#[cfg(test)]
mod tests;
