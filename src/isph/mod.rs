//! The incompressible projection step (spec/isph.md §4), one file per published model.

pub mod adami_boundary;
pub mod correction;
pub mod enclosed;
pub mod free_surface;
pub mod lind_shifting;
pub mod options;
pub mod setup;
pub mod step;

pub use options::IsphOptions;
pub use step::{BlockForce, CpuIsph, Physics, StageTimes, StepError, StepReport};

#[cfg(test)]
mod enclosed_tests;
#[cfg(test)]
pub(crate) mod tests;
