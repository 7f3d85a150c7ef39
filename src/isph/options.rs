//! ISPH settings that DualSPHysics's parameters do not carry (spec/isph.md §11: our own keys,
//! never DualSPHysics's WCSPH keys reinterpreted), with the spec's defaults.

/// Preconditioner of the PPE Krylov solve.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Precond {
    Jacobi,
    Amg,
    /// AMG for systems of at least [`IsphOptions::amg_threshold`] unknowns (2-D and 3-D), Jacobi
    /// otherwise (chosen by measurement, docs/decisions.md).
    Auto,
}

/// Krylov method for the PPE.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum KrylovKind {
    BiCgStab,
    Gmres,
}

/// Wall velocity seen by the fluid (DualSPHysics `SlipMode`; spec §4.2).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SlipMode {
    /// Boundary particles carry the wall velocity (DBC behaviour, `SlipMode=1`).
    WallVelocity,
    /// Mirrored: u_b = 2 v_w − ū (`SlipMode=2`).
    NoSlip,
    /// Extrapolated fluid velocity: u_b = ū (`SlipMode=3`).
    FreeSlip,
}

/// Discrete Laplacian of the PPE (spec §2.5–2.6).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Laplacian {
    /// Cummins & Rudman (1999) / Morris (1997).
    Standard,
    /// Schwaiger (2008): corrected for truncated supports, so a linear (hydrostatic) field is
    /// an exact discrete solution next to the free surface and walls.
    Schwaiger,
}

/// How far particles are shifted (spec §6.3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ShiftForm {
    None,
    /// D_s = C_s h², independent of Δt (the ISPH reference's form).
    ConstantCs(f64),
    /// D_s = A h |u_i| Δt (Lind et al. 2012, DualSPHysics's form with A = −ShiftCoef).
    Lind(f64),
}

#[derive(Clone, Debug)]
pub struct IsphOptions {
    /// Free-surface threshold on the position divergence (2-D 1.5, 3-D 2.4).
    pub fs_threshold: f64,
    /// Width of the band below the threshold where shifting loses its normal component.
    pub shift_band: f64,
    pub shift: ShiftForm,
    /// Anti-clumping coefficient R and exponent n of Lind et al. (2012).
    pub tensile_r: f64,
    pub tensile_n: i32,
    /// Largest shift per step, in dp.
    pub shift_cap: f64,
    /// η² = eta2_coef · h² in the Laplacian's denominator.
    pub eta2_coef: f64,
    pub slip: SlipMode,
    pub laplacian: Laplacian,
    pub krylov: KrylovKind,
    pub precond: Precond,
    pub amg_threshold: usize,
    /// Most consecutive steps one AMG hierarchy serves (its finest level refreshed with each
    /// step's matrix); 0 rebuilds it every step. It is rebuilt earlier when the particle count
    /// changes or the iteration count drifts up (docs/decisions.md).
    pub amg_reuse: u32,
    /// Steps between re-sorts of the fluid particles by cell ([`Particles::permute_fluid`]);
    /// 0 never re-sorts. A re-sort renumbers the PPE rows, so it also rebuilds the AMG
    /// hierarchy: the default matches [`IsphOptions::amg_reuse`].
    ///
    /// [`Particles::permute_fluid`]: crate::sph::state::Particles::permute_fluid
    pub reorder_every: u32,
    pub tol: f64,
    pub max_iter: usize,
    /// CFL coefficient on the flow speed (ISPH has no sound speed).
    pub cfl: f64,
    pub dt_max: f64,
    /// Fixed time step when > 0.
    pub dt_fixed: f64,
    /// Walls sticking out above the water do not count in the free-surface indicator
    /// (docs/decisions.md). Off: every wall particle with fluid in reach counts.
    pub wet_walls: bool,
    /// Non-penetration clamp along the wall normals and no shifting towards walls (spec §4.8,
    /// §6.4).
    pub wall_clamp: bool,
    /// Clamp wall pressures at zero after the solve (no wall suction at the free surface).
    pub wall_p_nonneg: bool,
    /// Stop when a fluid speed exceeds this multiple of the reference speed √(g·H).
    pub max_speed_factor: f64,
    /// Relaxation α of the density-invariance source term added to the PPE right-hand side,
    /// α (1 − σ_i/σ_0)/Δt² with σ the kernel sum Σ_j V_j W_ij (Shao & Lo 2003; Asai et al.
    /// 2012 relax it with α ≪ 1). The divergence-free projection alone lets position errors
    /// (volume drift) accumulate step after step; this term pulls them back. 0 = off.
    pub density_source: f64,
    /// Marrone et al.'s geometric scan for surface particles the divergence test misses
    /// ([`super::free_surface`]).
    pub surface_scan: bool,
    /// The air-filled pressure gradient at truncated peaks ([`super::step::CpuIsph::correct`]).
    pub peak_gradient: bool,
    /// The PPE source ∇·u* takes each wall particle's own velocity v_w instead of the mirrored
    /// one the viscous term sees (2 v_w − ū with no-slip). Off by default (spec/isph.md §4.6
    /// reuses the mirror). Why it exists: the mirror doubles the wall's relative velocity in the
    /// divergence, and along a sheared wall that reads as a source; on SPHERIC Test 6 the
    /// viscous drag then falls a third short after t = 1.5 s, and with v_w it follows the
    /// reference (docs/validation.md). Adami et al. (2012) use v_w in the continuity equation.
    pub ppe_wall_velocity: bool,
}

impl IsphOptions {
    pub fn defaults(dim: usize) -> Self {
        IsphOptions {
            fs_threshold: if dim == 2 { 1.5 } else { 2.4 },
            shift_band: 0.2,
            shift: ShiftForm::Lind(2.0),
            tensile_r: 0.2,
            tensile_n: 4,
            shift_cap: 0.2,
            eta2_coef: 0.01,
            slip: SlipMode::WallVelocity,
            laplacian: Laplacian::Schwaiger,
            krylov: KrylovKind::BiCgStab,
            precond: Precond::Auto,
            amg_threshold: 4_096,
            amg_reuse: 20,
            reorder_every: 20,
            tol: 1e-5,
            max_iter: 1000,
            cfl: 0.2,
            dt_max: 0.01,
            dt_fixed: 0.0,
            max_speed_factor: 50.0,
            density_source: 0.0,
            surface_scan: true,
            peak_gradient: true,
            ppe_wall_velocity: false,
            wall_p_nonneg: false,
            wet_walls: true,
            wall_clamp: true,
        }
    }
}
