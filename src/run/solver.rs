//! One interface over the solvers (ISPH and WCSPH on the CPU; the GPU backend next), so the
//! run loop and the output set do not depend on the scheme.

use crate::isph::{CpuIsph, StepError, StepReport};
use crate::sph::state::Particles;

use crate::wcsph::CpuWcsph;

pub trait Solver {
    fn step(&mut self, dt: f64) -> Result<StepReport, StepError>;
    fn next_dt(&self) -> f64;
    fn particles(&self) -> &Particles;
    fn particles_mut(&mut self) -> &mut Particles;
    fn time(&self) -> f64;
    /// Position divergence (`Div`); empty where the model has none.
    fn div_pos(&self) -> &[f64];
    /// The particles' real density, where the model evolves one (WCSPH); `None` for ISPH,
    /// whose density is ρ0.
    fn density(&self) -> Option<&[f64]>;
    /// Sets the clock (restarts).
    fn set_time(&mut self, time: f64, nstep: u64);
}

impl Solver for CpuIsph {
    fn step(&mut self, dt: f64) -> Result<StepReport, StepError> {
        CpuIsph::step(self, dt)
    }
    fn next_dt(&self) -> f64 {
        CpuIsph::next_dt(self)
    }
    fn particles(&self) -> &Particles {
        &self.p
    }
    fn particles_mut(&mut self) -> &mut Particles {
        &mut self.p
    }
    fn time(&self) -> f64 {
        self.time
    }
    fn div_pos(&self) -> &[f64] {
        CpuIsph::div_pos(self)
    }
    fn density(&self) -> Option<&[f64]> {
        None
    }
    fn set_time(&mut self, time: f64, nstep: u64) {
        self.time = time;
        self.nstep = nstep;
    }
}

impl Solver for CpuWcsph {
    fn step(&mut self, dt: f64) -> Result<StepReport, StepError> {
        CpuWcsph::step(self, dt)
    }
    fn next_dt(&self) -> f64 {
        CpuWcsph::next_dt(self)
    }
    fn particles(&self) -> &Particles {
        &self.p
    }
    fn particles_mut(&mut self) -> &mut Particles {
        &mut self.p
    }
    fn time(&self) -> f64 {
        self.time
    }
    fn div_pos(&self) -> &[f64] {
        CpuWcsph::div_pos(self)
    }
    fn density(&self) -> Option<&[f64]> {
        Some(CpuWcsph::density(self))
    }
    fn set_time(&mut self, time: f64, nstep: u64) {
        self.time = time;
        self.nstep = nstep;
    }
}
