//! The WCSPH solver on the CPU (rayon), in DualSPHysics's stage order:
//!
//! ```text
//! Verlet:      forces(n) → Δt → update → exclusions → forces(n+1) (cached for the next Δt)
//! Symplectic:  forces(n) → predictor(Δt/2) → forces(n+½) → corrector(Δt) → exclusions
//!              → forces(n+1); next Δt = min of the rule at n and n+½ (DualSPHysics)
//! ```
//!
//! The forces of the current state are always cached, so [`CpuWcsph::next_dt`] is the
//! DualSPHysics rule evaluated at the state `step` will start from, as in DualSPHysics (which
//! computes Δt after the interaction of the step).

use rayon::prelude::*;
use std::time::Instant;

use crate::isph::step::{StageTimes, StepError, StepReport};
use crate::sph::grid::{dot, CellGrid, NeighbourList};
use crate::sph::kernel::Kernel;
use crate::sph::periodic::Periodic;
use crate::sph::state::Particles;

use super::dualsphysics_dt::{dt_clamped, DtInputs};
use super::dualsphysics_shifting::{self as shifting, Shifting};
use super::fourtakas_ddt::DensityDiffusion;
use super::interaction::{self, SweepConstants, SweepMaxima, WcsphViscosity};
use super::mdbc::{GhostInputs, Mdbc};
use super::symplectic::SymplecticState;
use super::tait_eos::TaitEos;
use super::verlet::VerletState;

/// `StepAlgorithm`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TimeStepping {
    /// `StepAlgorithm=1` with `VerletSteps`.
    Verlet { steps: u32 },
    /// `StepAlgorithm=2`.
    Symplectic,
}

/// Everything the WCSPH step needs from the case.
#[derive(Clone, Debug)]
pub struct WcsphOptions {
    pub stepping: TimeStepping,
    pub ddt: DensityDiffusion,
    pub viscosity: WcsphViscosity,
    pub visco_bound_factor: f64,
    pub cfl: f64,
    /// First Δt of Symplectic (DualSPHysics `DtIni`, default h/Cs0).
    pub dt_ini: f64,
    /// DualSPHysics `DtMin` (default CoefDtMin·h/Cs0).
    pub dt_min: f64,
    /// `DtFixed` (0 = variable).
    pub dt_fixed: f64,
    /// `RhopOutMin/Max`: fluid leaving this density range is excluded.
    pub rhop_out: Option<(f64, f64)>,
    /// DualSPHysics's shifting (`Shifting`, `ShiftCoef`, `ShiftTFS`); `None` when off.
    pub shifting: Option<Shifting>,
    /// Ours, not DualSPHysics's (`-wcsph_mdbc2visc:wallnormal`): an mDBC2 wall's viscosity
    /// velocity keeps the wall's own normal velocity (DualSPHysics 5.4 keeps only the tangential
    /// part, which misreads faces moving along their normal; docs/validation.md, Test 6).
    pub mdbc2_wall_normal: bool,
}

/// Physical constants of the case.
#[derive(Clone, Debug)]
pub struct WcsphPhysics {
    pub dim2: bool,
    pub dp: f64,
    pub rho0: f64,
    pub b: f64,
    pub gamma: f64,
    pub gravity: [f64; 3],
    pub mass_bound: f64,
    pub mass_fluid: f64,
    /// Simulation domain; fluid leaving it is excluded (except through a periodic face).
    pub domain_min: [f64; 3],
    pub domain_max: [f64; 3],
    /// Periodic faces of the domain (wrap instead of exclusion), as in ISPH.
    pub periodic: Periodic,
}

/// The CPU WCSPH solver: particle state (DBC: the case's walls only; mDBC: with the generated
/// dummy layers), density, and cached forces.
pub struct CpuWcsph {
    pub kernel: Kernel,
    pub opts: WcsphOptions,
    pub phys: WcsphPhysics,
    pub eos: TaitEos,
    /// Positions, velocities, Idp; `p.press` is the EOS pressure of `rho`.
    pub p: Particles,
    /// Density of every particle (same indexing as `p`).
    pub rho: Vec<f64>,
    pub time: f64,
    pub nstep: u64,
    /// Steps whose Δt was raised to DtMin (DualSPHysics "DtModif").
    pub dt_modif: u64,
    /// Fluid excluded so far for density out of RhopOutMin/Max, and for position.
    pub n_out_rhop: u64,
    pub n_out_pos: u64,
    /// Moving blocks, moved kinematically as in DualSPHysics (`None` when nothing moves).
    pub motion: Option<crate::motion::MovingBoundary>,
    /// `Boundary=2`: the wall densities from the ghost nodes (`None`: DBC).
    pub mdbc: Option<Mdbc>,
    /// Acceleration of each boundary particle at the last motion step (mDBC2's pressure clone).
    wall_acc: Vec<[f64; 3]>,
    consts: SweepConstants,
    verlet: VerletState,
    sym: SymplecticState,
    sym_dt: f64,
    nl: NeighbourList,
    /// The cells the neighbour list was built from (mDBC searches its ghost nodes in them).
    grid: Option<CellGrid>,
    /// Positions at the last neighbour-list build (the list holds pairs within support + skin,
    /// so it stays complete until some particle has moved skin/2).
    nl_pos: Vec<[f64; 3]>,
    nl_valid: bool,
    ace: Vec<[f64; 3]>,
    ar: Vec<f64>,
    maxima: SweepMaxima,
    vel_max: f64,
    zero_div: Vec<f64>,
    /// ∇C and D of the last force sweep, when shifting is on.
    shift_conc: Vec<Option<([f64; 3], f64)>>,
}

/// An excluded particle: Idp, position, velocity (for PartOut).
pub type Excluded = (u32, [f64; 3], [f64; 3]);

/// Keeps `v[i]` where `keep[i]`.
pub(crate) fn retain_by<T>(v: &mut Vec<T>, keep: &[bool]) {
    let mut it = keep.iter();
    v.retain(|_| *it.next().unwrap_or(&true));
}

impl CpuWcsph {
    /// `rho` must have one entry per particle of `p`.
    pub fn new(
        kernel: Kernel,
        opts: WcsphOptions,
        phys: WcsphPhysics,
        p: Particles,
        rho: Vec<f64>,
    ) -> CpuWcsph {
        let eos = TaitEos::new(phys.b, phys.gamma, phys.rho0);
        let consts = SweepConstants {
            eos,
            cs0: eos.cs0(),
            mass_bound: phys.mass_bound,
            mass_fluid: phys.mass_fluid,
            viscosity: opts.viscosity,
            visco_bound_factor: opts.visco_bound_factor,
            ddt: opts.ddt,
            gravity: phys.gravity,
        };
        let mut rho = rho;
        rho.resize(p.len(), phys.rho0);
        let steps = match opts.stepping {
            TimeStepping::Verlet { steps } => steps,
            TimeStepping::Symplectic => 1,
        };
        let mut s = CpuWcsph {
            motion: None,
            mdbc: None,
            wall_acc: vec![[0.0; 3]; p.n_bound],
            grid: None,
            verlet: VerletState::new(&p.vel, &rho, steps),
            sym: SymplecticState::default(),
            sym_dt: opts.dt_ini,
            kernel,
            opts,
            phys,
            eos,
            p,
            rho,
            time: 0.0,
            nstep: 0,
            dt_modif: 0,
            n_out_rhop: 0,
            n_out_pos: 0,
            consts,
            nl: NeighbourList::default(),
            nl_pos: Vec::new(),
            nl_valid: false,
            ace: Vec::new(),
            ar: Vec::new(),
            maxima: SweepMaxima::default(),
            vel_max: 0.0,
            zero_div: Vec::new(),
            shift_conc: Vec::new(),
        };
        s.interact(true);
        s
    }

    /// Switches the walls to mDBC and recomputes the forces of the current state with the
    /// corrected wall densities.
    pub fn set_mdbc(&mut self, m: Mdbc) {
        self.mdbc = Some(m);
        self.interact(true);
    }

    /// Reference speed of sound Cs0.
    pub fn cs0(&self) -> f64 {
        self.consts.cs0
    }

    /// Density of each particle (write it as `Rhop`).
    pub fn density(&self) -> &[f64] {
        &self.rho
    }

    /// Pressure of each particle (the EOS of [`density`](Self::density)).
    pub fn pressure(&self) -> &[f64] {
        &self.p.press
    }

    /// WCSPH has no position divergence; zeros, for writers that expect the array.
    pub fn div_pos(&self) -> &[f64] {
        &self.zero_div
    }

    /// Acceleration (gravity excluded) and dρ/dt of the current state.
    pub fn forces(&self) -> (&[[f64; 3]], &[f64]) {
        (&self.ace, &self.ar)
    }

    /// Max |v|, max |f| and the viscous max of the current state.
    pub fn maxima(&self) -> (f64, f64, f64) {
        (self.vel_max, self.maxima.ace_max, self.maxima.visc_dt)
    }

    fn dt_inputs(&self) -> DtInputs {
        DtInputs {
            h: self.kernel.h,
            cfl: self.opts.cfl,
            cs0: self.consts.cs0,
            ace_max: self.maxima.ace_max,
            vel_max: self.vel_max,
            visc_dt: self.maxima.visc_dt,
        }
    }

    /// DualSPHysics's Δt rule at the current state (Verlet), or the Δt carried over from the
    /// last step (Symplectic, `DtIni` at the start).
    pub fn next_dt(&self) -> f64 {
        match self.opts.stepping {
            TimeStepping::Verlet { .. } => {
                dt_clamped(&self.dt_inputs(), self.opts.dt_min, self.opts.dt_fixed).0
            }
            TimeStepping::Symplectic => {
                if self.opts.dt_fixed > 0.0 {
                    self.opts.dt_fixed
                } else {
                    self.sym_dt.max(self.opts.dt_min)
                }
            }
        }
    }

    /// Neighbour list, mDBC wall densities (when `with_mdbc`: DualSPHysics skips them in the
    /// Symplectic corrector), EOS and force sweep at the current positions; returns the
    /// seconds spent on (neighbours and mDBC, sweep).
    fn interact(&mut self, with_mdbc: bool) -> (f64, f64) {
        let t0 = Instant::now();
        self.update_neighbours();
        if let (true, Some(m), Some(grid)) = (with_mdbc, &mut self.mdbc, &self.grid) {
            let inputs = GhostInputs {
                kernel: &self.kernel,
                dim2: self.phys.dim2,
                dp: self.phys.dp,
                pos: &self.p.pos,
                vel: &self.p.vel,
                normal: &self.p.wall_normal,
                grid,
                periodic: &self.phys.periodic,
                mass_fluid: self.phys.mass_fluid,
                rho0: self.phys.rho0,
                cs0: self.consts.cs0,
                gravity: self.phys.gravity,
                wall_acc: &self.wall_acc,
            };
            m.correct(&inputs, &mut self.rho);
        }
        let eos = self.eos;
        self.p
            .press
            .par_iter_mut()
            .zip(self.rho.par_iter())
            .for_each(|(p, &r)| *p = eos.pressure(r));
        let t1 = Instant::now();
        let (mut ace, mut ar) = (std::mem::take(&mut self.ace), std::mem::take(&mut self.ar));
        self.maxima = interaction::sweep(&self.sweep_inputs(), &mut ace, &mut ar);
        (self.ace, self.ar) = (ace, ar);
        let nb = self.p.n_bound;
        if let Some(sh) = &self.opts.shifting {
            let motion = &self.motion;
            let is_fixed = |j: usize| motion.as_ref().is_none_or(|m| m.reference_of(j).is_none());
            self.shift_conc = shifting::concentration(
                &self.kernel,
                sh.mode,
                nb,
                &is_fixed,
                &self.p.pos,
                &self.rho,
                (self.consts.mass_bound, self.consts.mass_fluid),
                &self.nl,
                &self.phys.periodic,
            );
        }
        self.vel_max = self.p.vel[nb..]
            .par_iter()
            .map(|v| dot(v, v))
            .reduce(|| 0.0, f64::max)
            .sqrt();
        ((t1 - t0).as_secs_f64(), t1.elapsed().as_secs_f64())
    }

    /// Skin of the neighbour list: the pair set within the support is exactly DualSPHysics's
    /// (which rebuilds its cells every step); the skin only saves rebuilds.
    fn skin(&self) -> f64 {
        0.2 * self.phys.dp
    }

    fn update_neighbours(&mut self) {
        let half = 0.5 * self.skin();
        let stale = !self.nl_valid
            || self.nl_pos.len() != self.p.len()
            || self
                .p
                .pos
                .par_iter()
                .zip(self.nl_pos.par_iter())
                .any(|(a, b)| {
                    let d = crate::sph::grid::sub(a, b);
                    dot(&d, &d) > half * half
                });
        if stale {
            let rad = self.kernel.support + self.skin();
            let grid =
                CellGrid::build_periodic(&self.p.pos, rad, self.phys.dim2, &self.phys.periodic);
            self.nl = grid.neighbours(&self.p.pos, rad);
            self.grid = Some(grid);
            self.nl_pos.clone_from(&self.p.pos);
            self.nl_valid = true;
        }
    }

    /// Advances the state by one step of length `dt` (use [`next_dt`](Self::next_dt)).
    pub fn step(&mut self, dt: f64) -> Result<StepReport, StepError> {
        let mut rep = StepReport {
            dt,
            ..Default::default()
        };
        if !(dt.is_finite() && dt > 0.0) {
            return Err(StepError::NonFinite {
                stage: "time step",
                idp: u32::MAX,
            });
        }
        if dt <= self.opts.dt_min && self.opts.dt_fixed <= 0.0 {
            self.dt_modif += 1;
        }
        let nb = self.p.n_bound;
        let g = self.phys.gravity;
        let rho0 = self.phys.rho0;
        let mut times = StageTimes::default();
        let add = |t: &mut StageTimes, (n, w): (f64, f64)| {
            t.neighbours += n;
            t.sweeps += w;
        };
        let t0 = Instant::now();
        match self.opts.stepping {
            TimeStepping::Verlet { .. } => {
                // DualSPHysics's RunShifting: from the sweep the step integrates, with the
                // velocity that sweep saw.
                let shift = self.shift_for(dt);
                self.verlet.advance(
                    nb,
                    dt,
                    g,
                    rho0,
                    &mut self.p.pos,
                    &mut self.p.vel,
                    &mut self.rho,
                    &self.ace,
                    &self.ar,
                );
                self.apply_shift(&shift);
                self.wrap_fluid();
                self.move_boundaries(self.time, self.time + dt);
            }
            TimeStepping::Symplectic => {
                let dt_p = dt_clamped(&self.dt_inputs(), self.opts.dt_min, 0.0).0;
                self.sym.predictor(
                    nb,
                    dt,
                    g,
                    rho0,
                    &mut self.p.pos,
                    &mut self.p.vel,
                    &mut self.rho,
                    &self.ace,
                    &self.ar,
                );
                self.wrap_fluid();
                self.move_boundaries(self.time, self.time + 0.5 * dt);
                let ti = self.interact(false);
                add(&mut times, ti);
                let shift = self.shift_for(dt);
                let dt_c = dt_clamped(&self.dt_inputs(), self.opts.dt_min, 0.0).0;
                self.sym.corrector(
                    nb,
                    dt,
                    g,
                    rho0,
                    &mut self.p.pos,
                    &mut self.p.vel,
                    &mut self.rho,
                    &self.ace,
                    &self.ar,
                );
                self.apply_shift(&shift);
                self.wrap_fluid();
                self.move_boundaries(self.time + 0.5 * dt, self.time + dt);
                self.sym_dt = dt_p.min(dt_c);
            }
        }
        let t1 = Instant::now();
        let t_mid_interaction = times.neighbours + times.sweeps;
        rep.excluded = self.exclude()?;
        let t2 = Instant::now();
        let ti = self.interact(true);
        add(&mut times, ti);
        rep.max_speed = self.vel_max;
        rep.max_accel = self.maxima.ace_max;
        rep.block_forces = self.block_forces();
        // The integrator and exclusion take the "correct"/"shift" slots of the ISPH stages.
        times.correct = (t1 - t0).as_secs_f64() - t_mid_interaction;
        times.shift = (t2 - t1).as_secs_f64();
        rep.timings = times;
        self.time += dt;
        self.nstep += 1;
        Ok(rep)
    }

    /// The fluid shifts for a step of `dt` from the last sweep (empty when shifting is off).
    fn shift_for(&self, dt: f64) -> Vec<[f64; 3]> {
        match &self.opts.shifting {
            Some(sh) if self.shift_conc.len() == self.p.n_fluid() => shifting::shifts(
                sh,
                self.kernel.h,
                self.phys.dp,
                self.phys.dim2,
                dt,
                &self.p.vel,
                self.p.n_bound,
                &self.shift_conc,
            ),
            _ => Vec::new(),
        }
    }

    /// Adds the shifts to the fluid positions (DualSPHysics adds them to the displacement of
    /// the position update).
    fn apply_shift(&mut self, shift: &[[f64; 3]]) {
        let nb = self.p.n_bound;
        for (r, d) in self.p.pos[nb..].iter_mut().zip(shift) {
            for a in 0..3 {
                r[a] += d[a];
            }
        }
    }

    /// Brings fluid that left through a periodic face back in through the opposite one (the
    /// Symplectic corrector starts again from the positions before the predictor, which are
    /// inside, so wrapping after each move is enough).
    fn wrap_fluid(&mut self) {
        let per = self.phys.periodic;
        if per.any() {
            let nb = self.p.n_bound;
            self.p.pos[nb..].par_iter_mut().for_each(|r| per.wrap(r));
        }
    }

    /// Moving particles to their place at `t1`, with velocity Δr/Δt since `t0`.
    fn move_boundaries(&mut self, t0: f64, t1: f64) {
        if let Some(m) = &self.motion {
            m.advance(
                t0,
                t1,
                &mut self.p,
                crate::motion::boundary::WallKinematics {
                    vel: None,
                    acc: Some(&mut self.wall_acc),
                },
            );
        }
    }

    /// Excludes fluid whose density left RhopOutMin/Max or whose position left the domain
    /// (DualSPHysics's exclusion motives); non-finite states are an error.
    fn exclude(&mut self) -> Result<Vec<Excluded>, StepError> {
        let nb = self.p.n_bound;
        let n = self.p.len();
        let (lo, hi) = (self.phys.domain_min, self.phys.domain_max);
        let all: &[usize] = if self.phys.dim2 { &[0, 2] } else { &[0, 1, 2] };
        let per = self.phys.periodic.axis;
        let axes: Vec<usize> = all.iter().copied().filter(|&a| !per[a]).collect();
        let rhop = self.opts.rhop_out;
        // 0 keep, 1 density, 2 position, 3 non-finite.
        let flags: Vec<u8> = (0..n)
            .into_par_iter()
            .map(|i| {
                let (r, v, d) = (&self.p.pos[i], &self.p.vel[i], self.rho[i]);
                if !(d.is_finite() && r.iter().chain(v.iter()).all(|x| x.is_finite())) {
                    return 3;
                }
                if i < nb {
                    return 0;
                }
                if let Some((a, b)) = rhop {
                    if d < a || d > b {
                        return 1;
                    }
                }
                if axes.iter().any(|&a| r[a] < lo[a] || r[a] > hi[a]) {
                    return 2;
                }
                0
            })
            .collect();
        if let Some(i) = flags.iter().position(|&f| f == 3) {
            return Err(StepError::NonFinite {
                stage: if i < nb {
                    "boundary density"
                } else {
                    "fluid update"
                },
                idp: self.p.idp[i],
            });
        }
        if flags.iter().all(|&f| f == 0) {
            return Ok(Vec::new());
        }
        let mut gone = Vec::new();
        let keep: Vec<bool> = flags.iter().map(|&f| f == 0).collect();
        for (i, &f) in flags.iter().enumerate() {
            match f {
                1 => self.n_out_rhop += 1,
                2 => self.n_out_pos += 1,
                _ => continue,
            }
            gone.push((self.p.idp[i], self.p.pos[i], self.p.vel[i]));
        }
        let p = &mut self.p;
        retain_by(&mut p.pos, &keep);
        retain_by(&mut p.vel, &keep);
        retain_by(&mut p.press, &keep);
        retain_by(&mut p.idp, &keep);
        retain_by(&mut p.block, &keep);
        retain_by(&mut p.excluded, &keep);
        retain_by(&mut self.rho, &keep);
        self.verlet.retain(&keep);
        self.nl_valid = false;
        Ok(gone)
    }

    /// The fluid's force on each moving block at the current state (`BlockForces.csv`); empty
    /// without moving blocks.
    pub fn block_forces(&self) -> Vec<crate::isph::step::BlockForce> {
        let Some(m) = &self.motion else {
            return Vec::new();
        };
        interaction::block_forces(&self.sweep_inputs(), m)
    }

    /// What the force sweep and the block forces read from the current state.
    fn sweep_inputs(&self) -> interaction::SweepInputs<'_> {
        interaction::SweepInputs {
            k: &self.kernel,
            c: &self.consts,
            nb: self.p.n_bound,
            pos: &self.p.pos,
            vel: &self.p.vel,
            rho: &self.rho,
            press: &self.p.press,
            nl: &self.nl,
            per: &self.phys.periodic,
            walls: self.mdbc.as_ref().and_then(|m| m.wall_velocities()),
        }
    }

    /// Total mass of the fluid still in the run.
    pub fn fluid_mass(&self) -> f64 {
        self.p.n_fluid() as f64 * self.phys.mass_fluid
    }
}
