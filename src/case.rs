//! The in-memory case: what a run needs from `Case.xml` + `Case.bi4`, with DualSPHysics's
//! parameter names already interpreted (spec/isph.md §11 gives the ISPH meaning of each key).
//!
//! Built by [`Case::load`] from the files GenCase (ours or the real one) writes; the solver never
//! sees XML or JBinaryData.

use crate::sph::kernel::KernelKind;

/// Particle type of an mk block, in DualSPHysics's block order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum BlockKind {
    Fixed,
    Moving,
    Floating,
    Fluid,
}

impl BlockKind {
    /// The `Type` code PartVTK derives from Idp ranges (0 fixed, 1 moving, 2 floating, 3 fluid).
    pub fn code(self) -> u8 {
        self as u8
    }
}

/// One mk block: a contiguous Idp range of one particle type.
#[derive(Clone, Debug, PartialEq)]
pub struct MkBlock {
    pub kind: BlockKind,
    /// `mkbound` or `mkfluid` (type-relative label).
    pub mktype: u32,
    /// Global mk.
    pub mk: u32,
    pub begin: u32,
    pub count: u32,
    /// Index of the motion object driving a moving block.
    pub refmotion: Option<u32>,
}

/// How DualSPHysics's `ViscoTreatment` is turned into a kinematic viscosity for ISPH.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Viscosity {
    /// `ViscoTreatment=1`: `Visco` is Monaghan's α; converted to ν = α h c0 / (2(d+2)).
    Artificial { alpha: f64 },
    /// `ViscoTreatment=2/3`: `Visco` is ν (the SPS part of 2 is not modelled).
    Laminar { nu: f64 },
}

/// Execution parameters of the case (`<parameters>` keys with their DualSPHysics defaults).
#[derive(Clone, Debug)]
pub struct RunParameters {
    pub kernel: KernelKind,
    pub viscosity: Viscosity,
    pub visco_bound_factor: f64,
    pub time_max: f64,
    pub time_out: f64,
    pub dt_ini: f64,
    pub dt_min: f64,
    pub dt_fixed: f64,
    pub dt_all_particles: bool,
    /// DualSPHysics `Boundary`: 1 DBC, 2 mDBC.
    pub boundary: u32,
    /// DualSPHysics `SlipMode` (mDBC): 1 "none", 2 no-slip, 3 free-slip.
    pub slip_mode: u32,
    pub save_pos_double: bool,
    pub rhop_out: Option<(f32, f32)>,
    pub min_fluid_stop: f64,
}

impl Default for RunParameters {
    fn default() -> Self {
        RunParameters {
            kernel: KernelKind::Wendland,
            viscosity: Viscosity::Laminar { nu: 1e-6 },
            visco_bound_factor: 1.0,
            time_max: 1.0,
            time_out: 0.01,
            dt_ini: 0.0,
            dt_min: 0.0,
            dt_fixed: 0.0,
            dt_all_particles: false,
            boundary: 1,
            slip_mode: 1,
            save_pos_double: false,
            rhop_out: Some((700.0, 1300.0)),
            min_fluid_stop: 0.0,
        }
    }
}

/// Everything a run needs, in SI units.
#[derive(Clone, Debug)]
pub struct Case {
    pub name: String,
    pub data2d: bool,
    pub data2d_posy: f64,
    pub gravity: [f64; 3],
    pub rhop0: f64,
    pub dp: f64,
    pub h: f64,
    pub b: f64,
    pub gamma: f64,
    pub cfl: f64,
    pub massbound: f64,
    pub massfluid: f64,
    pub blocks: Vec<MkBlock>,
    pub params: RunParameters,
    /// Initial particles in Idp order (boundary blocks first).
    pub idp: Vec<u32>,
    pub pos: Vec<[f64; 3]>,
    pub vel: Vec<[f32; 3]>,
    pub rhop: Vec<f32>,
    pub case_pos_min: [f64; 3],
    pub case_pos_max: [f64; 3],
    /// Simulation domain (particles leaving it are excluded, as in DualSPHysics).
    pub map_pos_min: [f64; 3],
    pub map_pos_max: [f64; 3],
}

impl Case {
    pub fn dim(&self) -> usize {
        if self.data2d {
            2
        } else {
            3
        }
    }

    /// Number of boundary particles (fixed + moving + floating) of the case.
    pub fn n_bound(&self) -> usize {
        self.blocks
            .iter()
            .filter(|b| b.kind != BlockKind::Fluid)
            .map(|b| b.count as usize)
            .sum()
    }

    pub fn count_of(&self, kind: BlockKind) -> u64 {
        self.blocks
            .iter()
            .filter(|b| b.kind == kind)
            .map(|b| b.count as u64)
            .sum()
    }

    /// Speed of sound of the WCSPH case, used only to convert artificial viscosity.
    pub fn cs0(&self) -> f64 {
        (self.gamma * self.b / self.rhop0).sqrt()
    }

    /// Kinematic viscosity for the ISPH viscous term (spec/isph.md §11, Monaghan 2005).
    pub fn nu(&self) -> f64 {
        match self.params.viscosity {
            Viscosity::Laminar { nu } => nu,
            Viscosity::Artificial { alpha } => {
                alpha * self.h * self.cs0() / (2.0 * (self.dim() as f64 + 2.0))
            }
        }
    }
}
