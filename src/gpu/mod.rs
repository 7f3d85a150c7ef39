//! GPU backend (wgpu: Vulkan, Metal, DX12): the CPU step's algorithm and stages on the device.
//!
//! * [`device`]: adapter/device creation and the adapter report for Run.out.
//! * [`solver::GpuIsph`]: the particle state resident on the GPU and one method per stage of
//!   [`crate::isph::CpuIsph`] (advect, neighbours, boundary and fluid sweeps, predictor, PPE
//!   assembly, solve, corrector, shifting), each a WGSL shader in `shaders/`.
//!
//! Precision (spec/isph.md §10): positions are f32 offsets inside an integer cell of the
//! neighbour grid, so r_ij carries f32's relative precision of a cell edge whatever the domain
//! size; every per-pair term and local sum is f32; the PPE is solved by f32 BiCGSTAB inside an
//! outer defect correction whose residual is f64 (in shaders with `SHADER_F64`, else on the
//! CPU), so the returned pressure meets the same `tol` as the CPU's f64 solve.

pub mod device;
mod kernels;
pub mod solver;

#[cfg(test)]
mod tests;

pub use device::{describe_adapter, AdapterReport, GpuDevice, GpuError};
pub use solver::{CorrectStats, GpuIsph, ResidualMode};

use crate::isph::{IsphOptions, Physics};
use crate::sph::kernel::Kernel;
use crate::sph::state::Particles;

/// Opens the preferred adapter and uploads `p`: the CLI's entry point for `-gpu`. Fails with
/// [`GpuError::NoAdapter`] (never panics) on machines without a usable adapter.
pub fn try_new_gpu(
    kernel: Kernel,
    opts: IsphOptions,
    phys: Physics,
    p: &Particles,
) -> Result<GpuIsph, GpuError> {
    let dev = GpuDevice::new()?;
    GpuIsph::new(dev, kernel, opts, phys, p)
}

/// Whether tests must fail rather than skip without an adapter (CI sets `ISPH_REQUIRE_GPU=1`).
pub fn gpu_required() -> bool {
    std::env::var("ISPH_REQUIRE_GPU").is_ok_and(|v| v == "1")
}
