//! Post-processing compatible with DualSPHysics's PartVTK and PartVTKOut v5.4: same options,
//! same output bytes, same messages and exit codes (ground truth: fixtures/partvtk).
//!
//! Layers: [`source`] reads Part files (through `io::jbd`) into the [`data`] model; [`vars`],
//! [`filters`] and [`derived`] decide what is written; [`vtk_legacy`], [`vtp`] and [`text_out`]
//! encode it; [`partvtk`] and [`partvtkout`] are the tools.

pub mod cfmt;
pub mod data;
pub mod derived;
pub mod error;
pub mod filters;
pub mod forces;
pub mod output;
pub mod partvtk;
pub mod partvtkout;
pub mod source;
pub mod text_out;
pub mod vars;
pub mod vtk_legacy;
pub mod vtp;

pub use error::{PostError, PostResult};
