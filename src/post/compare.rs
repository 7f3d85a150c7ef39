//! `isph compare`: side-by-side figures of merit of two output folders (ours, with a `Press`
//! array, or real DualSPHysics ones): surge front, kinetic and potential energy, mass lost
//! through PartOut, run time and steps, pressure noise, and the front error against an
//! experiment. Writes `report.md` and PNG plots so that a run can be judged without ParaView.
//!
//! Definitions (chosen so that both kinds of folder are measured the same way):
//! * front: `post::front::front_series` with z < 0.03 m (fixtures/dsph54_dambreak2d), over every
//!   run of consecutive PARTs present;
//! * energies of the fluid: Σ ½ m |v|² and Σ −m g·x (zero at the origin), per PART;
//! * mass lost: excluded fluid particles in `PartOut_*.obi4` up to each PART time, × MassFluid;
//! * pressure noise: RMS over fluid particles of p_i minus the Shepard mean of the fluid
//!   neighbours' pressure within 2h (Pa); pressure from the `Press` array, else the EOS;
//! * run time and steps: `Total Runtime` / `Steps of simulation` of `Run.out`, else the
//!   `TTotal` / `Steps` columns of `Run.csv`.

pub mod metrics;
pub mod report;

pub use metrics::{summarize, RunSummary};
pub use report::{write_report, CompareOptions};
