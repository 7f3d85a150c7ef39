//! [`GpuIsph`]: the projection step of [`crate::isph::CpuIsph`] on the GPU, stage for stage.
//!
//! The particle state stays resident between PARTs; [`GpuIsph::download`] copies it back at
//! output times. Every stage is gather-style (one invocation per particle or row), so the
//! sweeps need no float atomics; the only atomics are the cell counts of the counting sort and
//! the step statistics. The neighbour lists are stored once per step as the column structure
//! of the PPE matrix (row = neighbours within the search radius, then the diagonal); entries
//! outside the kernel support are explicit zeros, so the stored matrix equals the CPU's.
//!
//! Modules: `buffers` (layouts and sizing), `stages` (the per-stage dispatches), `ppe`
//! (the solve), `readback` (download and the parity read-backs).

mod buffers;
mod ppe;
mod readback;
mod stages;

use std::time::Instant;

use crate::isph::options::{IsphOptions, Precond, ShiftForm};
use crate::isph::step::StageTimes;
use crate::isph::{Physics, StepReport};
use crate::sph::kernel::Kernel;
use crate::sph::state::Particles;

use super::amg::{AmgCache, GpuAmgStats};
use super::device::{GpuDevice, GpuError};
use super::kernels::{read, write, Module, NPART};

// The stages of the hard cases, in files of their own: boundary motion and body forces,
// the enclosed-flow pinning, C_s shifting's Taylor correction.
mod enclosed;
mod motion;
mod taylor;

use buffers::{alloc, estimated_nnz, make_params, vec4s, Buffers, GPos, Params};
use stages::Stages;

/// Where the PPE's refinement residual is computed in f64.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ResidualMode {
    /// f64 in shaders (`SHADER_F64`).
    Device,
    /// On the CPU: the matrix is read back once per solve.
    Host,
}

/// The GPU ISPH solver; mirrors [`crate::isph::CpuIsph`]'s fields and stage methods.
pub struct GpuIsph {
    pub dev: GpuDevice,
    pub kernel: Kernel,
    pub opts: IsphOptions,
    pub phys: Physics,
    pub time: f64,
    pub nstep: u64,
    pub ref_speed: f64,
    pub wave_speed: f64,
    pub residual_mode: ResidualMode,
    /// Host copy of the particle metadata (idp, blocks, counts); positions, velocities and
    /// pressures in it are only current after [`GpuIsph::download`].
    host: Particles,
    wall_vel: Vec<[f64; 3]>,
    /// f64 pressures of the host residual mode (the warm start of the next solve).
    x_host: Vec<f64>,
    st: Stages,
    b: Buffers,
    prm: Params,
    /// Grid origin (the domain minimum) and cell edge, in f64.
    origin: [f64; 3],
    cell: f64,
    umax: f64,
    last_accel: f64,
    nnz: usize,
    /// `host` holds the device's current positions, velocities and pressures (copied back
    /// lazily: only output needs them).
    host_current: bool,
    /// `host` was handed out for modification: upload it before the next step.
    host_dirty: bool,
    /// `Div` of the last fluid sweep, indexed as that sweep saw the particles.
    div_host: Vec<f64>,
    /// Time and host-side pressures of the step-start snapshot.
    snap_time: f64,
    snap_x_host: Vec<f64>,
    /// The AMG hierarchy on the device and its reuse bookkeeping (`None`: Jacobi, or none
    /// built yet).
    amg: Option<AmgCache>,
    /// `amg.wgsl`, compiled at the first set-up and kept for the later ones.
    amg_module: Option<std::sync::Arc<Module>>,
    /// Set-up counts and costs, for Run.out and the benchmarks.
    pub amg_stats: GpuAmgStats,
    /// The iterate an AMG attempt started from (device or host copy), for a retry.
    x_keep: Option<wgpu::Buffer>,
    x_keep_host: Vec<f64>,
    /// Moving blocks ([`GpuIsph::set_motion`]); `None`: nothing moves.
    motion: Option<motion::GpuMotion>,
    /// The pinned pressure of enclosed flows.
    enc: enclosed::EnclosedState,
}

impl GpuIsph {
    /// Uploads `p` and compiles the stages. `wall_vel` as in `CpuIsph` (the initial boundary
    /// velocities).
    pub fn new(
        dev: GpuDevice,
        kernel: Kernel,
        opts: IsphOptions,
        phys: Physics,
        p: &Particles,
    ) -> Result<GpuIsph, GpuError> {
        // Same algorithm on both backends, or none: refuse what the GPU stages lack.
        check_periodic(&phys)?;
        let nb = p.n_bound;
        let (wave_speed, ref_speed) = crate::isph::step::reference_speeds(p, &phys);
        let norm = |a: &[f64; 3]| (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        let umax = p.max_fluid_speed();
        let g = norm(&phys.gravity);
        let cell = kernel.support + 0.1 * phys.dp;
        let origin = phys.domain_min;
        let residual_mode = if dev.shader_f64 {
            ResidualMode::Device
        } else {
            ResidualMode::Host
        };
        let prm = make_params(&kernel, &opts, &phys, cell, p.len(), nb);
        // Every buffer is sized (and checked against the binding limit) here, before the first
        // step: the PPE's columns and values for the neighbours a particle has on the case's
        // lattice (the support sphere's volume over dp^d) plus a quarter — what the neighbour
        // stage would otherwise grow them to.
        let nnz_est = estimated_nnz(&phys, cell, p.len());
        let b = alloc(&dev, &prm, p.len(), nb, nnz_est)?;
        // The shaders bind the PPE's arrays in as many chunks as the estimate needs.
        let st = Stages::new(&dev, b.cols.chunks());
        let mut s = GpuIsph {
            wall_vel: p.vel[..nb].to_vec(),
            host: p.clone(),
            x_host: p.press.clone(),
            st,
            b,
            prm,
            origin,
            cell,
            umax,
            last_accel: g,
            nnz: 0,
            host_current: true,
            host_dirty: false,
            div_host: vec![0.0; p.len()],
            snap_time: 0.0,
            snap_x_host: Vec::new(),
            amg: None,
            amg_module: None,
            amg_stats: GpuAmgStats::default(),
            x_keep: None,
            x_keep_host: Vec::new(),
            motion: None,
            enc: enclosed::EnclosedState::new(),
            dev,
            kernel,
            opts,
            phys,
            time: 0.0,
            nstep: 0,
            ref_speed,
            wave_speed,
            residual_mode,
        };
        s.upload_state(p)?;
        Ok(s)
    }

    /// What the PPE solve runs, for Run.out: the preconditioner follows `opts.precond`.
    pub fn ppe_description(&self) -> String {
        let pre = match self.opts.precond {
            Precond::Jacobi => "Jacobi".to_string(),
            Precond::Amg => "AMG".to_string(),
            Precond::Auto => format!(
                "AMG from {} unknowns, Jacobi below",
                self.opts.amg_threshold
            ),
        };
        let amg = if self.opts.precond == Precond::Jacobi {
            String::new()
        } else {
            format!(
                "; AMG: smoothed aggregation set up on the CPU from the downloaded GPU matrix \
                 (reused up to {} steps, finest level read live on the GPU), f32 V-cycle on the GPU",
                self.opts.amg_reuse
            )
        };
        format!(
            "f32 BiCGSTAB ({pre}) inside an f64 defect correction (residual in f64 {}){amg}",
            if self.residual_mode == ResidualMode::Device {
                "shaders"
            } else {
                "on the CPU: the adapter has no SHADER_F64"
            }
        )
    }

    /// The adapter this solver runs on (for Run.out).
    pub fn adapter(&self) -> &super::device::AdapterReport {
        &self.dev.report
    }

    /// Number of particles (boundary + fluid).
    pub fn len(&self) -> usize {
        self.host.len()
    }

    pub fn is_empty(&self) -> bool {
        self.host.is_empty()
    }

    pub fn n_bound(&self) -> usize {
        self.host.n_bound
    }

    /// Boundary particles of the case (written to Part files; generated dummies are not).
    pub fn n_case_bound(&self) -> usize {
        self.host.n_case_bound
    }

    /// The current particles and `Div`, copied back from the device only when they changed
    /// since the last call.
    pub fn host_state(&mut self) -> Result<(&Particles, &[f64]), GpuError> {
        self.sync_host()?;
        Ok((&self.host, &self.div_host))
    }

    /// The current particles for modification (restarts); they are uploaded before the next
    /// step.
    pub fn host_state_mut(&mut self) -> Result<&mut Particles, GpuError> {
        self.sync_host()?;
        self.host_dirty = true;
        Ok(&mut self.host)
    }

    fn sync_host(&mut self) -> Result<(), GpuError> {
        if self.host_current {
            return Ok(());
        }
        let mut p = self.host.clone();
        self.download(&mut p)?;
        self.host = p;
        let div = self.read_div_pos();
        self.div_host = div?;
        self.host_current = true;
        Ok(())
    }

    /// The state at the start of the last step (time, particles): what the run loop writes
    /// when a step fails. Kept on the device by three buffer copies per step, so a GPU run
    /// copies nothing back between outputs.
    pub fn snapshot(&mut self) -> Result<(f64, Particles), GpuError> {
        let n = self.len();
        let gp: Vec<GPos> = read(&self.dev, &self.b.snap_pos, n)?;
        let v: Vec<[f32; 4]> = read(&self.dev, &self.b.snap_vel, n)?;
        let mut p = self.host.clone();
        p.pos = gp.iter().map(|g| self.pos_of(g)).collect();
        p.vel = v
            .iter()
            .map(|u| [u[0] as f64, u[1] as f64, u[2] as f64])
            .collect();
        p.press = match (&self.b.snap_x64, self.residual_mode) {
            (Some(x), ResidualMode::Device) => read(&self.dev, x, n)?,
            _ => self.snap_x_host.clone(),
        };
        Ok((self.snap_time, p))
    }

    fn take_snapshot(&mut self) {
        let n = self.len() as u64;
        let b = &self.b;
        let mut enc = self.encoder();
        enc.copy_buffer_to_buffer(&b.pos, 0, &b.snap_pos, 0, n * 32);
        enc.copy_buffer_to_buffer(&b.vel, 0, &b.snap_vel, 0, n * 16);
        match (&b.x64, &b.snap_x64, self.residual_mode) {
            (Some(x), Some(sx), ResidualMode::Device) => {
                enc.copy_buffer_to_buffer(x, 0, sx, 0, n * 8);
            }
            _ => self.snap_x_host.clone_from(&self.x_host),
        }
        self.submit(enc);
        self.snap_time = self.time;
    }

    /// Forces the CPU-side f64 residual (the path of adapters without `SHADER_F64`).
    pub fn set_residual_mode(&mut self, mode: ResidualMode) -> Result<(), GpuError> {
        if mode == ResidualMode::Device && self.st.refine64.is_none() {
            return Err(GpuError::Device("the adapter has no SHADER_F64".into()));
        }
        if mode != self.residual_mode {
            self.x_host = self.read_press64()?;
            if mode == ResidualMode::Device {
                self.upload_x64();
            }
        }
        self.residual_mode = mode;
        Ok(())
    }

    fn to_gpos(&self, r: &[f64; 3]) -> GPos {
        let mut g = GPos::default();
        for (a, &x) in r.iter().enumerate() {
            let q = x - self.origin[a];
            let c = (q / self.cell).floor();
            g.c[a] = c as i32;
            g.o[a] = (q - c * self.cell) as f32;
        }
        g
    }

    fn pos_of(&self, g: &GPos) -> [f64; 3] {
        std::array::from_fn(|a| self.origin[a] + g.c[a] as f64 * self.cell + g.o[a] as f64)
    }

    /// Replaces the device state by `p` (same particle roles; e.g. a restart, or a resync
    /// with the CPU solver).
    pub fn upload(&mut self, p: &Particles) -> Result<(), GpuError> {
        // The time-step rule (and the density source's Δt², `next_dt`) must see these
        // velocities, not the last corrector's.
        self.umax = p.max_fluid_speed();
        self.host = p.clone();
        self.host_dirty = false;
        self.host_current = true;
        self.upload_state(p)
    }

    /// (Re)uploads positions, velocities, pressures and wall data from `p`.
    fn upload_state(&mut self, p: &Particles) -> Result<(), GpuError> {
        let n = p.len();
        let nb = p.n_bound;
        if n != self.prm.n as usize || nb != self.prm.nb as usize {
            self.prm.n = n as u32;
            self.prm.nb = nb as u32;
            self.b = alloc(&self.dev, &self.prm, n, nb, self.b.nnz_cap)?;
        }
        let gp: Vec<GPos> = p.pos.iter().map(|r| self.to_gpos(r)).collect();
        write(&self.dev, &self.b.pos, &gp);
        write(&self.dev, &self.b.pos_s, &gp);
        write(&self.dev, &self.b.vel, &vec4s(&p.vel));
        let walls: Vec<[f32; 8]> = (0..nb)
            .map(|i| {
                let (v, nr) = (
                    self.wall_vel[i],
                    p.wall_normal.get(i).copied().unwrap_or_default(),
                );
                let f = |x: f64| x as f32;
                [
                    f(v[0]),
                    f(v[1]),
                    f(v[2]),
                    0.0,
                    f(nr[0]),
                    f(nr[1]),
                    f(nr[2]),
                    0.0,
                ]
            })
            .collect();
        write(&self.dev, &self.b.walls, &walls);
        write(&self.dev, &self.b.wall_acc, &vec![[0f32; 4]; nb]);
        let pf: Vec<f32> = p.press.iter().map(|&v| v as f32).collect();
        write(&self.dev, &self.b.press, &pf);
        self.x_host = p.press.clone();
        self.upload_x64();
        self.write_params();
        Ok(())
    }

    fn upload_x64(&self) {
        if let Some(x) = &self.b.x64 {
            write(&self.dev, x, &self.x_host);
        }
    }

    fn write_params(&self) {
        write(&self.dev, &self.b.params, std::slice::from_ref(&self.prm));
    }

    fn set_dt(&mut self, dt: f64) {
        self.prm.dt = dt as f32;
        self.write_params();
    }

    fn n(&self) -> u32 {
        self.prm.n
    }

    /// Workgroups of the reductions: one per 256 entries up to NPART. The partial buffers are
    /// reallocated (zeroed) whenever n changes, so slots beyond this count hold zeros.
    fn npart(&self) -> u32 {
        self.n().div_ceil(super::kernels::WG).clamp(1, NPART)
    }

    fn encoder(&self) -> wgpu::CommandEncoder {
        self.dev.device.create_command_encoder(&Default::default())
    }

    fn submit(&self, enc: wgpu::CommandEncoder) {
        self.dev.queue.submit([enc.finish()]);
    }

    /// Time step for the next step (CpuIsph::next_dt's rule, with the speed of the last
    /// corrector).
    pub fn next_dt(&self) -> f64 {
        if self.opts.dt_fixed > 0.0 {
            return self.opts.dt_fixed;
        }
        crate::isph::step::dt_rule(
            &self.opts,
            &self.phys,
            self.kernel.h,
            self.umax,
            self.wave_speed,
            self.last_accel,
        )
    }

    /// One projection step, the stages in CpuIsph::step's order. The stage times of the
    /// report are host wall times: stages without a read-back only enqueue work, so the
    /// waits show up in the next stage that reads back (neighbours, solve, corrector).
    pub fn step(&mut self, dt: f64) -> Result<StepReport, GpuError> {
        let mut rep = StepReport {
            dt,
            ..Default::default()
        };
        if self.host_dirty {
            let p = self.host.clone();
            self.upload(&p)?;
        }
        self.take_snapshot();
        self.host_current = false;
        let t0 = Instant::now();
        self.move_boundaries(dt);
        self.advect(dt);
        self.build_neighbours()?;
        let t1 = Instant::now();
        self.boundary_sweep();
        self.fluid_sweep();
        self.predict(dt);
        let t2 = Instant::now();
        self.assemble_ppe(dt);
        self.pin_pressure()?;
        let t3 = Instant::now();
        let stats = self.solve_ppe()?;
        rep.ppe = Some(stats);
        rep.block_forces = self.block_forces()?;
        let t4 = Instant::now();
        let c = self.correct(dt)?;
        rep.max_speed = c.umax;
        rep.max_accel = c.amax;
        rep.n_free_surface = c.n_free_surface;
        rep.n_uncorrected = c.n_uncorrected;
        rep.n_peaks = c.n_peaks;
        let t5 = Instant::now();
        let shifting = !matches!(self.opts.shift, ShiftForm::None);
        if shifting {
            self.shift(dt);
            self.taylor_velocity();
        }
        rep.excluded = self.finish(shifting)?;
        let t6 = Instant::now();
        rep.timings = StageTimes {
            neighbours: (t1 - t0).as_secs_f64(),
            sweeps: (t2 - t1).as_secs_f64(),
            assemble: (t3 - t2).as_secs_f64(),
            solve: (t4 - t3).as_secs_f64(),
            correct: (t5 - t4).as_secs_f64(),
            shift: (t6 - t5).as_secs_f64(),
        };
        self.time += dt;
        self.nstep += 1;
        Ok(rep)
    }
}

/// The periodic domains the device stages handle: nearest images along the periodic axes
/// alone. A shift of the other coordinates on wrapping (`XPeriodicIncZ` ≠ 0 and the like) would
/// widen the neighbour stencil across the face (CellGrid's `reach`), which the shaders lack.
/// The domain must start at the grid origin, where the shaders put the wrap.
fn check_periodic(phys: &Physics) -> Result<(), GpuError> {
    let per = &phys.periodic;
    for a in (0..3).filter(|&a| per.axis[a]) {
        if (0..3).any(|c| c != a && per.inc[a][c] != 0.0) {
            return Err(GpuError::Unsupported(
                "periodic boundaries with an offset of the other coordinates (*PeriodicInc* ≠ 0)",
            ));
        }
        if per.min[a] != phys.domain_min[a] || per.max[a] != phys.domain_max[a] {
            return Err(GpuError::Unsupported(
                "a periodic domain that differs from the simulation domain",
            ));
        }
    }
    Ok(())
}

/// Idp, position and velocity of the fluid particles a step excluded (as in StepReport).
pub type Excluded = Vec<(u32, [f64; 3], [f64; 3])>;

/// What the corrector reports.
#[derive(Clone, Copy, Debug, Default)]
pub struct CorrectStats {
    pub umax: f64,
    pub amax: f64,
    pub n_free_surface: usize,
    pub n_uncorrected: usize,
    pub n_peaks: usize,
}
