//! From a loaded case to a ready solver: kernel, completed wall layers, physics constants.

use crate::case::Case;
use crate::sph::kernel::Kernel;
use crate::sph::state::Particles;
use crate::sph::wall_layers;

use super::options::{IsphOptions, SlipMode};
use super::step::{CpuIsph, Physics};

/// ISPH options implied by the case's DualSPHysics parameters (spec/isph.md §11).
pub fn options_for(case: &Case) -> IsphOptions {
    let mut o = IsphOptions::defaults(case.dim());
    o.cfl = case.cfl;
    o.slip = match case.params.slip_mode {
        2 => SlipMode::NoSlip,
        3 => SlipMode::FreeSlip,
        _ => SlipMode::WallVelocity,
    };
    if case.params.dt_fixed > 0.0 {
        o.dt_fixed = case.params.dt_fixed;
    }
    if let Some(fs) = case.params.isph_free_surface {
        o.fs_threshold = fs;
    }
    if let Some(cs) = case.params.isph_shift_cs {
        o.shift = super::options::ShiftForm::ConstantCs(cs);
    }
    if let Some(a) = case.params.isph_density_source {
        o.density_source = a;
    }
    o
}

impl CpuIsph {
    /// Builds the CPU solver for `case`; returns it with the number of generated dummies.
    pub fn from_case(case: &Case, opts: IsphOptions) -> (CpuIsph, usize) {
        let kernel = Kernel::new(case.params.kernel, case.h, case.dim());
        let layers = wall_layers::generate_periodic(
            &case.pos,
            case.n_bound(),
            case.dp,
            kernel.support,
            case.data2d,
            &case.periodic(),
        );
        let p = Particles::from_case(case, &layers);
        let phys = physics(case);
        let nd = layers.dummies.len();
        let motion = crate::motion::MovingBoundary::new(case, &p);
        let mut s = CpuIsph::new(kernel, opts, phys, p);
        s.motion = motion;
        (s, nd)
    }
}

pub fn physics(case: &Case) -> Physics {
    Physics {
        dim2: case.data2d,
        dp: case.dp,
        rho0: case.rhop0,
        gravity: case.gravity,
        nu: case.nu(),
        nu_bound_factor: case.params.visco_bound_factor,
        vol_bound: case.massbound / case.rhop0,
        vol_fluid: case.massfluid / case.rhop0,
        domain_min: case.map_pos_min,
        domain_max: case.map_pos_max,
        periodic: case.periodic(),
    }
}

/// Refuses cases the solver cannot run, with the reason: a periodic domain narrower than the
/// neighbour search radius (nearest-image pairs would be missed).
pub fn check_supported(case: &Case) -> Result<(), String> {
    // The search radius of CpuIsph: the support 2h plus the 0.1 dp skin.
    case.periodic()
        .check_radius(2.0 * case.h + 0.1 * case.dp)
        .map_err(|e| format!("{}: {e}", case.name))?;
    Ok(())
}
