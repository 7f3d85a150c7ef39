//! The projection step on the CPU (rayon), in the spec's stage order (spec/isph.md §4):
//!
//! ```text
//! advect r* → neighbours → boundary sweep → fluid sweep (ν∇²u, D, L) → u* → PPE → solve
//!   → corrector (∇p, g) → r^{n+1} → shifting → exclusion → next Δt
//! ```
//!
//! Each stage is a method so the GPU backend can be checked against it stage by stage.

use rayon::prelude::*;
use std::time::Instant;

use crate::linalg::{
    bicgstab, gmres, AmgOptions, AmgPreconditioner, CsrMatrix, JacobiPreconditioner,
    KrylovWorkspace, Preconditioner, SolveStats, SolverOptions,
};
use crate::sph::grid::{dot, sub, CellGrid, NeighbourList};
use crate::sph::kernel::Kernel;
use crate::sph::periodic::Periodic;
use crate::sph::state::Particles;

use super::adami_boundary::{self, BoundarySweep};
use super::correction::{self, Sym3};
use super::enclosed;
use super::free_surface;
use super::lind_shifting;
use super::options::{IsphOptions, KrylovKind, Laplacian, Precond};

/// Physical constants the step needs, taken from the case.
#[derive(Clone, Debug)]
pub struct Physics {
    pub dim2: bool,
    pub dp: f64,
    pub rho0: f64,
    pub gravity: [f64; 3],
    pub nu: f64,
    pub nu_bound_factor: f64,
    pub vol_bound: f64,
    pub vol_fluid: f64,
    /// Simulation domain; fluid leaving it is excluded.
    pub domain_min: [f64; 3],
    pub domain_max: [f64; 3],
    /// Periodic faces of the domain (wrap instead of exclusion).
    pub periodic: Periodic,
}

/// What one step did, for the logs (Run.csv, per-step PPE statistics).
#[derive(Clone, Debug, Default)]
pub struct StepReport {
    pub dt: f64,
    pub ppe: Option<SolveStats>,
    pub n_free_surface: usize,
    pub n_uncorrected: usize,
    /// Fluid particles whose pressure gradient was the truncated peak's ([`CpuIsph::correct`]).
    pub n_peaks: usize,
    pub max_speed: f64,
    pub max_accel: f64,
    /// Ids, positions and velocities of fluid particles excluded in this step.
    pub excluded: Vec<(u32, [f64; 3], [f64; 3])>,
    pub timings: StageTimes,
    /// Forces on the moving blocks (empty when nothing moves).
    pub block_forces: Vec<BlockForce>,
}

/// Force of the fluid on one moving block over a step, split as the momentum equation splits
/// it (spec §13.3 reports both parts).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BlockForce {
    /// Motion reference (`objreal ref`) of the block.
    pub reference: u32,
    pub pressure: [f64; 3],
    pub viscous: [f64; 3],
}

/// Seconds spent in each stage of the step.
#[derive(Clone, Copy, Debug, Default)]
pub struct StageTimes {
    pub neighbours: f64,
    pub sweeps: f64,
    pub assemble: f64,
    pub solve: f64,
    pub correct: f64,
    pub shift: f64,
}

impl std::ops::AddAssign for StageTimes {
    fn add_assign(&mut self, o: StageTimes) {
        self.neighbours += o.neighbours;
        self.sweeps += o.sweeps;
        self.assemble += o.assemble;
        self.solve += o.solve;
        self.correct += o.correct;
        self.shift += o.shift;
    }
}

/// Why a step could not be completed.
#[derive(Debug, thiserror::Error)]
pub enum StepError {
    #[error("non-finite value in the {stage} stage (particle Idp {idp})")]
    NonFinite { stage: &'static str, idp: u32 },
    #[error("fluid speed {speed:.3e} m/s exceeds {limit:.3e} m/s (particle Idp {idp}): the run is unstable")]
    Exploded { speed: f64, limit: f64, idp: u32 },
    #[error(
        "the PPE solve did not converge: relative residual {res:.3e} after {iters} iterations"
    )]
    PpeDiverged { res: f64, iters: usize },
    #[error("building the PPE failed: {0}")]
    Linalg(#[from] crate::linalg::LinalgError),
    /// The GPU backend failed for a reason of its own (read-back, device lost, buffer limit).
    #[error("GPU backend: {0}")]
    Device(String),
}

/// Per-fluid-particle quantities of the fluid sweep at r*.
#[derive(Clone, Debug, Default)]
pub struct FluidSweep {
    pub div_pos: Vec<f64>,
    pub lmat: Vec<Sym3>,
    pub corrected: Vec<bool>,
    pub a_visc: Vec<[f64; 3]>,
    /// S_i = Σ_j V_j ∇W_ij (uncorrected; zero for full support), for the Schwaiger Laplacian.
    pub grad_sum: Vec<[f64; 3]>,
    /// Schwaiger's normalisation τ_i (1 for full support).
    pub tau: Vec<f64>,
    /// Surface particles found by the geometric scan of [`free_surface`] that the divergence
    /// test missed (`D_i > FS`).
    pub scanned_surface: Vec<bool>,
    /// λ_min(M_i) ≤ SCAN_LAMBDA: a support cut by the free surface.
    pub truncated: Vec<bool>,
}

/// The CPU ISPH solver: particle state plus the scratch its stages reuse.
pub struct CpuIsph {
    pub kernel: Kernel,
    pub opts: IsphOptions,
    pub phys: Physics,
    pub p: Particles,
    /// Prescribed velocity of boundary particles (zero for fixed walls).
    pub wall_vel: Vec<[f64; 3]>,
    /// Wall acceleration (g − a_w enters the wall pressure).
    pub wall_acc: Vec<[f64; 3]>,
    pub time: f64,
    pub nstep: u64,
    /// Reference speed for the explosion guard.
    pub ref_speed: f64,
    /// Gravity-wave speed √(|g| H) of the initial fluid column (0 without gravity).
    pub wave_speed: f64,
    /// Set when the first step finds no free surface: the fluid fills a closed container and
    /// stays so. Particles in the wake of a moving body lose neighbours for a few steps; as
    /// p = 0 rows they would switch the PPE between its enclosed and free-surface forms and
    /// jump the pressure level (seen as ±8 spikes in the moving square's C_D at dp = L/10).
    pub enclosed: bool,
    /// Moving blocks and their motion; `None` when nothing moves (no motion pass at all).
    pub motion: Option<crate::motion::MovingBoundary>,
    /// Unit vector against gravity (zero without gravity: then every wall is "below").
    up: [f64; 3],
    // Scratch reused every step.
    pos_star: Vec<[f64; 3]>,
    u_star: Vec<[f64; 3]>,
    nl: NeighbourList,
    /// F′(r_ij) of every pair of `nl` at r* (0 outside the support), aligned with `nl.idx`:
    /// the fluid sweep, the PPE assembly and the corrector all need it, and the square root
    /// and kernel polynomial were a tenth of the step when each recomputed it.
    pair_fp: Vec<f64>,
    bsweep: BoundarySweep,
    fsweep: FluidSweep,
    ws: KrylovWorkspace,
    amg: Option<AmgCache>,
    last_accel: f64,
    /// Fluid particle whose pressure is pinned this step: set when no fluid row is free
    /// surface (enclosed flow, singular PPE; see [`enclosed`]).
    pinned: Option<usize>,
    /// Fluid particles the last corrector treated as truncated peaks ([`CpuIsph::correct`]).
    peaks: usize,
    /// The pinned particle's own equation, set by the assembly for the solve.
    dropped: Option<enclosed::DroppedRow>,
    /// Warm start of the enclosed solve's second (unit-source) system.
    source_response: Option<enclosed::SourceResponse>,
    /// Kernel sum Σ_j V_j W_ij of a full support on the initial lattice: the reference of the
    /// density-invariance source ([`IsphOptions::density_source`]).
    sigma0: f64,
}

impl CpuIsph {
    pub fn new(kernel: Kernel, opts: IsphOptions, phys: Physics, p: Particles) -> Self {
        let nb = p.n_bound;
        let (wave_speed, ref_speed) = reference_speeds(&p, &phys);
        let sigma0 = lattice_kernel_sum(&kernel, phys.dp, phys.vol_fluid, phys.dim2);
        let g = dot(&phys.gravity, &phys.gravity).sqrt();
        let up = if g > 0.0 {
            [
                -phys.gravity[0] / g,
                -phys.gravity[1] / g,
                -phys.gravity[2] / g,
            ]
        } else {
            [0.0; 3]
        };
        CpuIsph {
            wall_vel: p.vel[..nb].to_vec(),
            wall_acc: vec![[0.0; 3]; nb],
            kernel,
            opts,
            phys,
            p,
            time: 0.0,
            nstep: 0,
            ref_speed,
            wave_speed,
            enclosed: false,
            peaks: 0,
            motion: None,
            up,
            pos_star: Vec::new(),
            u_star: Vec::new(),
            nl: NeighbourList::default(),
            pair_fp: Vec::new(),
            bsweep: BoundarySweep::default(),
            fsweep: FluidSweep::default(),
            ws: KrylovWorkspace::new(),
            amg: None,
            last_accel: g,
            pinned: None,
            dropped: None,
            source_response: None,
            sigma0,
        }
    }

    /// Search radius of the neighbour list: the support plus a skin so that the list built at
    /// r* still holds every pair within the support at r^{n+1} (shifting).
    fn search_radius(&self) -> f64 {
        self.kernel.support + 0.1 * self.phys.dp
    }

    /// Time step for the next step (spec §8, project rule).
    pub fn next_dt(&self) -> f64 {
        if self.opts.dt_fixed > 0.0 {
            return self.opts.dt_fixed;
        }
        dt_rule(
            &self.opts,
            &self.phys,
            self.kernel.h,
            self.p.max_fluid_speed(),
            self.wave_speed,
            self.last_accel,
        )
    }

    /// Advances the state by one projection step of length `dt`.
    pub fn step(&mut self, dt: f64) -> Result<StepReport, StepError> {
        let mut rep = StepReport {
            dt,
            ..Default::default()
        };
        let t0 = Instant::now();
        let every = self.opts.reorder_every as u64;
        if every > 0 && self.nstep.is_multiple_of(every) {
            self.reorder_fluid();
        }
        self.move_boundaries(dt);
        self.advect(dt);
        self.build_neighbours();
        let t1 = Instant::now();
        self.boundary_sweep();
        self.fluid_sweep();
        self.predict(dt);
        let t2 = Instant::now();
        rep.n_free_surface = self.count_free_surface();
        if self.nstep == 0 && rep.n_free_surface == 0 {
            self.enclosed = true;
        }
        self.pinned = if rep.n_free_surface == 0 {
            enclosed::choose_pinned(
                &self.pos_star,
                self.p.n_bound,
                &self.nl,
                &self.fsweep.corrected,
            )
        } else {
            None
        };
        let (a, b) = self.assemble_ppe(dt)?;
        rep.n_uncorrected = self.fsweep.corrected[self.p.n_bound..]
            .iter()
            .filter(|c| !**c)
            .count();
        let t3 = Instant::now();
        let stats = self.solve_ppe(&a, &b)?;
        rep.ppe = Some(stats);
        rep.block_forces = self.block_forces();
        let t4 = Instant::now();
        let (umax, amax) = self.correct(dt)?;
        rep.max_speed = umax;
        rep.max_accel = amax;
        rep.n_peaks = self.peaks;
        self.last_accel = amax;
        let t5 = Instant::now();
        if !matches!(self.opts.shift, super::options::ShiftForm::None) {
            self.shift(dt);
        }
        rep.excluded = self.exclude_out_of_domain();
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

    /// Whether the fluid at its current positions has a free surface (the position-divergence
    /// test of a step's sweeps, run once without moving anything). Lets a caller that cannot
    /// handle enclosed flows (the GPU backend has no pinned pressure) find out before the run.
    pub fn has_free_surface_now(&mut self) -> bool {
        self.advect(0.0);
        self.build_neighbours();
        self.boundary_sweep();
        self.fluid_sweep();
        self.count_free_surface() > 0
    }

    /// Sorts the fluid segment by cell (see [`Particles::permute_fluid`]); the AMG hierarchy
    /// of the old numbering is dropped.
    pub fn reorder_fluid(&mut self) {
        let nb = self.p.n_bound;
        let grid = CellGrid::build(&self.p.pos, self.search_radius(), self.phys.dim2);
        let order: Vec<usize> = grid
            .cell_order()
            .iter()
            .map(|&i| i as usize)
            .filter(|&i| i >= nb)
            .collect();
        self.p.permute_fluid(&order);
        self.amg = None;
    }

    /// Stage 0 (spec §4.0): moving blocks, their dummies and normals to t + Δt; their wall
    /// velocity Δr/Δt and acceleration (the wall pressure rows use g − a_w).
    pub fn move_boundaries(&mut self, dt: f64) {
        let Some(m) = &self.motion else {
            return;
        };
        m.advance(
            self.time,
            self.time + dt,
            &mut self.p,
            crate::motion::boundary::WallKinematics {
                vel: Some(&mut self.wall_vel),
                acc: Some(&mut self.wall_acc),
            },
        );
        // Walls that move set the flow's speed scale: the explosion guard must follow them (a
        // body started in still water without gravity would trip it at once).
        let wmax = self
            .wall_vel
            .iter()
            .map(|v| dot(v, v))
            .fold(0.0f64, f64::max)
            .sqrt();
        self.ref_speed = self.ref_speed.max(wmax);
    }

    /// Stage 1a: r* = rⁿ + Δt uⁿ for the fluid; walls stay (moving walls are moved by the
    /// motion stage before this).
    pub fn advect(&mut self, dt: f64) {
        let nb = self.p.n_bound;
        self.pos_star.clear();
        self.pos_star.extend_from_slice(&self.p.pos);
        let vel = &self.p.vel;
        let per = self.phys.periodic;
        self.pos_star[nb..]
            .par_iter_mut()
            .zip(vel[nb..].par_iter())
            .for_each(|(r, u)| {
                for a in 0..3 {
                    r[a] += dt * u[a];
                }
                per.wrap(r);
            });
    }

    pub fn build_neighbours(&mut self) {
        let rad = self.search_radius();
        let grid =
            CellGrid::build_split(&self.pos_star, rad, 2, self.phys.dim2, &self.phys.periodic);
        self.nl = grid.neighbours_wet(&self.pos_star, rad, self.p.n_bound);
        self.pair_fp =
            pair_gradient_factors(&self.kernel, &self.pos_star, &self.nl, &self.phys.periodic);
    }

    /// Stage 1b: Shepard sums and the velocity the fluid sees on each wall particle.
    pub fn boundary_sweep(&mut self) {
        adami_boundary::sweep(
            &self.kernel,
            &self.pos_star,
            &self.p.vel,
            &self.wall_vel,
            self.p.n_bound,
            self.phys.vol_fluid,
            &self.nl,
            self.opts.slip,
            self.phys.vol_bound,
            self.opts.fs_threshold,
            self.up,
            &self.phys.periodic,
            &mut self.bsweep,
        );
        if !self.opts.wet_walls {
            for (a, s) in self.bsweep.active.iter_mut().zip(&self.bsweep.shepard) {
                *a = *s > 0.0;
            }
        }
    }

    /// Velocity of neighbour `j` as seen by the fluid (mirrored on walls).
    #[inline]
    fn vel_seen(&self, j: usize) -> [f64; 3] {
        if j < self.p.n_bound {
            self.bsweep.vel[j]
        } else {
            self.p.vel[j]
        }
    }

    /// Stage 1c: viscous acceleration, position divergence and the correction matrix.
    pub fn fluid_sweep(&mut self) {
        let n = self.p.len();
        let nb = self.p.n_bound;
        let k = &self.kernel;
        let eta2 = self.opts.eta2_coef * k.h * k.h;
        let nu = self.phys.nu;
        let nu_b = nu * self.phys.nu_bound_factor;
        let (vb, vf) = (self.phys.vol_bound, self.phys.vol_fluid);
        let dim2 = self.phys.dim2;
        let pos = &self.pos_star;
        let per = self.phys.periodic;
        let nl = &self.nl;
        let pf = &self.pair_fp;
        let fs_thr = self.opts.fs_threshold;
        let scan = self.opts.surface_scan && !self.enclosed;
        let h = k.h;
        let this = &*self;
        /// One fluid particle's sums, before the scan (which needs every particle's D).
        struct SweepRow {
            d: f64,
            l: Sym3,
            ok: bool,
            av: [f64; 3],
            sg: [f64; 3],
            tau: f64,
            /// The outward normal, for a scan candidate.
            normal: Option<[f64; 3]>,
            truncated: bool,
        }
        let results: Vec<SweepRow> = (nb..n)
            .into_par_iter()
            .map(|i| {
                let mut d = 0.0;
                let mut m = [0.0; 6];
                let mut av = [0.0; 3];
                let mut sg = [0.0; 3];
                let mut fr2 = [0.0; 3];
                let ui = this.p.vel[i];
                let pfi = nl.pair_slice(i, pf);
                for (&j, &fp) in nl.of(i).iter().zip(pfi) {
                    let j = j as usize;
                    let rij = per.rij(&pos[i], &pos[j]);
                    let r2 = dot(&rij, &rij);
                    if r2 >= k.support2 || r2 < 1e-18 {
                        continue;
                    }
                    let (vj, nuj) = if j < nb { (vb, nu_b) } else { (vf, nu) };
                    if nuj > 0.0 {
                        let f = fp * r2 / (r2 + eta2);
                        let uj = this.vel_seen(j);
                        let c = 2.0 * nuj * vj * f;
                        for a in 0..3 {
                            av[a] += c * (ui[a] - uj[a]);
                        }
                    }
                    if j < nb && this.bsweep.shepard[j] <= 0.0 {
                        continue;
                    }
                    if j >= nb || this.bsweep.active[j] {
                        d -= vj * fp * r2;
                    }
                    correction::add_outer(&mut m, -vj * fp, &rij);
                    let f = fp * r2 / (r2 + eta2);
                    for a in 0..3 {
                        sg[a] += vj * fp * rij[a];
                        fr2[a] += vj * f * rij[a] * rij[a];
                    }
                }
                let (l, ok) = correction::invert(&m, dim2);
                let truncated = free_surface::lambda_min(&m, dim2) <= free_surface::SCAN_LAMBDA;
                let normal = (scan && d > fs_thr && truncated)
                    .then(|| free_surface::outward_normal(&l, &sg, dim2))
                    .flatten();
                // Schwaiger (2008) normalisation: τ = −(1/d) Σ_c 1/(Σ_j V_j F_ij r_c²).
                let axes: &[usize] = if dim2 { &[0, 2] } else { &[0, 1, 2] };
                let tau = -axes
                    .iter()
                    .map(|&a| if fr2[a] < 0.0 { 1.0 / fr2[a] } else { -1.0 })
                    .sum::<f64>()
                    / axes.len() as f64;
                SweepRow {
                    d,
                    l,
                    ok,
                    av,
                    sg,
                    tau,
                    normal,
                    truncated,
                }
            })
            .collect();
        // The umbrella scan needs every neighbour's D: spray (D_j below the spray bound) does
        // not shield a particle from the air (isph::free_surface).
        let spray = free_surface::spray_bound(fs_thr);
        let surface: Vec<bool> = results
            .par_iter()
            .enumerate()
            .map(|(off, row)| {
                let i = nb + off;
                let Some(nrm) = row.normal else {
                    return false;
                };
                // Fluid that is no spray and wet walls, the neighbours D counts (a wall
                // standing above the water is no fluid over the surface), as r_ji within
                // the support.
                let matter = nl.of(i).iter().filter_map(|&j| {
                    let j = j as usize;
                    let rji = per.rij(&pos[j], &pos[i]);
                    let counts = j != i
                        && if j >= nb {
                            results[j - nb].d > spray
                        } else {
                            this.bsweep.active[j]
                        };
                    (counts && dot(&rji, &rji) < k.support2).then_some(rji)
                });
                free_surface::umbrella_is_empty(&nrm, h, matter)
            })
            .collect();
        let fs = &mut self.fsweep;
        fs.div_pos.resize(n, 0.0);
        fs.lmat.resize(n, correction::IDENTITY);
        fs.corrected.resize(n, false);
        fs.a_visc.resize(n, [0.0; 3]);
        fs.grad_sum.resize(n, [0.0; 3]);
        fs.tau.resize(n, 1.0);
        fs.scanned_surface.resize(n, false);
        fs.truncated.resize(n, false);
        for (off, (row, surface)) in results.into_iter().zip(surface).enumerate() {
            let i = nb + off;
            let t = visc_tau_factor(&self.opts, row.d, surface, row.tau);
            fs.a_visc[i] = row.av.map(|v| v * t);
            fs.scanned_surface[i] = surface;
            fs.truncated[i] = row.truncated;
            fs.grad_sum[i] = row.sg;
            fs.tau[i] = row.tau;
            fs.div_pos[i] = row.d;
            fs.lmat[i] = row.l;
            fs.corrected[i] = row.ok;
        }
    }

    /// u* = uⁿ + Δt a_visc (gravity enters in the corrector, spec §4.4). Wall particles carry
    /// the velocity the PPE source sees: the mirrored one of the boundary sweep, or their own
    /// with [`IsphOptions::ppe_wall_velocity`].
    ///
    /// [`IsphOptions::ppe_wall_velocity`]: super::options::IsphOptions::ppe_wall_velocity
    pub fn predict(&mut self, dt: f64) {
        let nb = self.p.n_bound;
        self.u_star.clear();
        self.u_star.extend_from_slice(&self.p.vel);
        let walls = if self.opts.ppe_wall_velocity {
            &self.wall_vel
        } else {
            &self.bsweep.vel
        };
        self.u_star[..nb].copy_from_slice(&walls[..nb]);
        let av = &self.fsweep.a_visc;
        self.u_star[nb..]
            .par_iter_mut()
            .zip(av[nb..].par_iter())
            .for_each(|(u, a)| {
                for c in 0..3 {
                    u[c] += dt * a[c];
                }
            });
    }

    pub fn is_free_surface(&self, i: usize) -> bool {
        !self.enclosed
            && (self.fsweep.div_pos[i] <= self.opts.fs_threshold || self.fsweep.scanned_surface[i])
    }

    fn count_free_surface(&self) -> usize {
        (self.p.n_bound..self.p.len())
            .filter(|&i| self.is_free_surface(i))
            .count()
    }

    /// Stage 2: PPE rows (spec §4.6, with the wall rows of [`adami_boundary`]) and the
    /// right-hand side, in one pass over each particle's neighbours (both walk the same pairs
    /// with the same skips). Laplacian rows are negated (positive diagonal) and scaled by
    /// ρ0·dp²/2 so that every row is O(1).
    pub fn assemble_ppe(&mut self, dt: f64) -> Result<(CsrMatrix, Vec<f64>), StepError> {
        use std::sync::atomic::{AtomicU64, Ordering::Relaxed};
        let n = self.p.len();
        let nb = self.p.n_bound;
        let k = &self.kernel;
        let eta2 = self.opts.eta2_coef * k.h * k.h;
        let rho0 = self.phys.rho0;
        let (vb, vf) = (self.phys.vol_bound, self.phys.vol_fluid);
        let dp2 = self.phys.dp * self.phys.dp;
        let g = self.phys.gravity;
        let pos = &self.pos_star;
        let per = self.phys.periodic;
        let nl = &self.nl;
        let pf = &self.pair_fp;
        let schwaiger = self.opts.laplacian == Laplacian::Schwaiger;
        let dens_alpha = self.opts.density_source;
        let dens_dt2 = if dens_alpha > 0.0 {
            density_source_dt2(dt, self.next_dt())
        } else {
            dt * dt
        };
        let dens_band = self.opts.fs_threshold + self.opts.shift_band;
        let hint = nl.of(0).len().max(64) * 2;
        // Each row's closure writes its own b_i exactly once (f64 bits in an atomic: safe
        // shared output without a second pass).
        let b_bits: Vec<AtomicU64> = (0..n).map(|_| AtomicU64::new(0)).collect();
        let dropped = std::sync::Mutex::new(Vec::new());
        let a = CsrMatrix::from_row_fn(n, n, hint, |i, row| {
            if i < nb {
                let s = self.bsweep.shepard[i];
                row.push((i, 1.0));
                if s > 0.0 {
                    let ga = sub(&g, &self.wall_acc[i]);
                    let mut acc = 0.0;
                    for &j in nl.of(i) {
                        let j = j as usize;
                        if j < nb {
                            continue;
                        }
                        let d = per.rij(&pos[i], &pos[j]);
                        let r2 = dot(&d, &d);
                        if r2 >= k.support2 {
                            continue;
                        }
                        let w = k.w(r2.sqrt());
                        row.push((j, -vf * w / s));
                        acc += vf * w / s * rho0 * dot(&ga, &d);
                    }
                    b_bits[i].store(acc.to_bits(), Relaxed);
                }
                return;
            }
            if self.is_free_surface(i) {
                row.push((i, 1.0));
                return;
            }
            let mut diag = 0.0;
            let l = &self.fsweep.lmat[i];
            let sg = self.fsweep.grad_sum[i];
            let tau = if schwaiger { self.fsweep.tau[i] } else { 1.0 };
            let ui = self.u_star[i];
            let mut div = 0.0;
            // The diagonal's slot, kept in column order (the neighbour list is sorted).
            let mut diag_at = None;
            for (&j, &fp) in nl.of(i).iter().zip(nl.pair_slice(i, pf)) {
                let j = j as usize;
                if diag_at.is_none() && j > i {
                    diag_at = Some(row.len());
                    row.push((i, 0.0));
                }
                if j < nb && self.bsweep.shepard[j] <= 0.0 {
                    continue;
                }
                let rij = per.rij(&pos[i], &pos[j]);
                let r2 = dot(&rij, &rij);
                if r2 >= k.support2 || r2 < 1e-18 {
                    continue;
                }
                let vj = if j < nb { vb } else { vf };
                let gw = correction::apply(l, &scale(&rij, fp));
                let mut f = fp * r2 / (r2 + eta2);
                if schwaiger {
                    // F_ij + (L∇W_ij)·S_i: annihilates linear fields on truncated supports.
                    f += dot(&gw, &sg);
                }
                // −c_ij · ρ0 dp²/2 with c_ij = (2 V_j/ρ0) τ_i F_ij.
                let c = -vj * tau * f * dp2;
                diag += c;
                row.push((j, -c));
                let du = sub(&self.u_star[j], &ui);
                div += vj * dot(&du, &gw);
            }
            match diag_at {
                Some(k) => row[k].1 = diag,
                None => row.push((i, diag)),
            }
            // −(ρ0 dp²/2)·(∇·u*)/Δt with the corrected divergence.
            let mut rhs = -0.5 * rho0 * dp2 * div / dt;
            // Density invariance: −(ρ0 dp²/2)·α(1 − σ_i/σ0)/(Δt Δt_a). Only on full supports: a
            // truncated one (the band under a free surface) reads as a deficit that is no
            // volume error and would suck the surface in.
            if dens_alpha > 0.0 && (self.enclosed || self.fsweep.div_pos[i] >= dens_band) {
                let sigma = kernel_sum(k, pos, i, nl, nb, vb, vf, &per);
                rhs -= 0.5 * rho0 * dp2 * dens_alpha * (1.0 - sigma / self.sigma0) / dens_dt2;
            }
            b_bits[i].store(rhs.to_bits(), Relaxed);
            if self.pinned == Some(i) {
                // Kept for the solve, replaced by the identity in the matrix.
                *dropped.lock().unwrap_or_else(|e| e.into_inner()) = std::mem::take(row);
                row.push((i, 1.0));
            }
        })?;
        let mut b: Vec<f64> = b_bits
            .into_iter()
            .map(|v| f64::from_bits(v.into_inner()))
            .collect();
        self.dropped = None;
        if let Some(k) = self.pinned {
            let rhs = b[k];
            let shift = enclosed::make_compatible(&mut b, nb, k);
            // Pinned at its previous value, so the warm start already satisfies this row.
            b[k] = self.p.press.get(k).copied().unwrap_or(0.0);
            self.dropped = Some(enclosed::DroppedRow {
                k,
                entries: dropped.into_inner().unwrap_or_else(|e| e.into_inner()),
                rhs,
                shift,
            });
        }
        Ok((a, b))
    }

    /// Solves the PPE warm-started from the previous pressure; pressures land in `p.press`.
    pub fn solve_ppe(&mut self, a: &CsrMatrix, b: &[f64]) -> Result<SolveStats, StepError> {
        let n = self.p.len();
        let opts = SolverOptions {
            tol: self.opts.tol,
            max_iter: self.opts.max_iter,
            ..Default::default()
        };
        let mut x = std::mem::take(&mut self.p.press);
        x.resize(n, 0.0);
        let use_amg = match self.opts.precond {
            Precond::Amg => true,
            Precond::Jacobi => false,
            // Measured (docs/benchmarks.md, tests/linalg_bench.rs): with the 3-D strength
            // threshold of `AmgOptions::for_dim` the AMG beats Jacobi in 2-D and 3-D alike.
            Precond::Auto => n >= self.opts.amg_threshold,
        };
        let krylov = self.opts.krylov;
        let solve_for = |m: &dyn Preconditioner,
                         b: &[f64],
                         x: &mut Vec<f64>,
                         ws: &mut KrylovWorkspace| match krylov {
            KrylovKind::BiCgStab => bicgstab(a, m, b, x, &opts, ws),
            KrylovKind::Gmres => gmres(a, m, b, x, &opts, ws),
        };
        let solve = |m: &dyn Preconditioner, x: &mut Vec<f64>, ws: &mut KrylovWorkspace| {
            solve_for(m, b, x, ws)
        };
        // Whether `self.amg` holds the hierarchy that solved this matrix.
        let mut amg_used = false;
        let mut ws = std::mem::take(&mut self.ws);
        let x0 = x.clone();
        let mut stats = None;
        // Iterations of failed attempts still count in the step's total.
        let mut spent = 0;
        // A failed attempt's iterate is a better start for the next than x⁰, unless it blew up.
        let restart = |x: &mut Vec<f64>| {
            if !x.iter().all(|v| v.is_finite()) {
                x.clone_from(&x0);
            }
        };
        if use_amg {
            // A reused hierarchy first (when allowed), then a fresh one; Jacobi last.
            let reused = self
                .amg
                .as_mut()
                .and_then(|c| c.reuse(a, self.opts.amg_reuse));
            if let Some(m) = reused {
                let s = solve(m, &mut x, &mut ws);
                if s.converged {
                    self.amg
                        .as_mut()
                        .expect("reused cache")
                        .record(s.iterations, false);
                    stats = Some(s);
                    amg_used = true;
                } else {
                    spent += s.iterations;
                    restart(&mut x);
                }
            }
            if stats.is_none() {
                let dim = if self.phys.dim2 { 2 } else { 3 };
                self.amg = build_amg(a, dim).map(AmgCache::new);
                if let Some(c) = &self.amg {
                    let s = solve(&c.m, &mut x, &mut ws);
                    if s.converged {
                        self.amg
                            .as_mut()
                            .expect("fresh cache")
                            .record(s.iterations, true);
                        stats = Some(s);
                        amg_used = true;
                    } else {
                        // AMG degrades on fragmented surfaces (Chow et al. 2018): fall back to
                        // Jacobi, and rebuild next step.
                        self.amg = None;
                        spent += s.iterations;
                        restart(&mut x);
                    }
                }
            }
        }
        let mut stats = match stats {
            Some(s) => s,
            None => solve(&JacobiPreconditioner::new(a), &mut x, &mut ws),
        };
        stats.iterations += spent;
        if let Some(d) = self.dropped.take() {
            let jacobi;
            let m: &dyn Preconditioner = match (&self.amg, amg_used) {
                (Some(c), true) => &c.m,
                _ => {
                    jacobi = JacobiPreconditioner::new(a);
                    &jacobi
                }
            };
            let second = enclosed::enforce_dropped_row(
                &d,
                b,
                self.p.n_bound,
                &mut x,
                self.opts.tol,
                &self.p.idp,
                &mut self.source_response,
                |c, x1| solve_for(m, c, x1, &mut ws),
            );
            if let Some(s) = second {
                stats.iterations += s.iterations;
                stats.rel_residual = stats.rel_residual.max(s.rel_residual);
                stats.converged &= s.converged;
            }
        }
        self.ws = ws;
        self.p.press = x;
        if self.pinned.is_some() {
            enclosed::zero_mean_level(&mut self.p.press, self.p.n_bound, &self.bsweep.shepard);
        }
        // A solve that stalls just above tol (within 1e3×) is accepted and logged in RunSteps.
        let usable = stats.rel_residual < 1e3 * self.opts.tol;
        if !stats.converged && !usable {
            return Err(StepError::PpeDiverged {
                res: stats.rel_residual,
                iters: stats.iterations,
            });
        }
        // Inactive wall particles carry no pressure; wall particles above the free surface
        // would extrapolate a suction (p_f + ρ0 g·Δz < 0) that pulls surface particles up the
        // walls, so wall pressure is bounded below by zero (the reference's
        // NegativePressureBound = 0).
        for i in 0..self.p.n_bound {
            if self.bsweep.shepard[i] <= 0.0 || (self.opts.wall_p_nonneg && self.p.press[i] < 0.0) {
                self.p.press[i] = 0.0;
            }
        }
        Ok(stats)
    }

    /// Force of the fluid on each moving block, summed over fluid–block pairs. The pressure part
    /// uses the symmetric pair force `V_i V_j (p_i + p_j) ∇W_ij`, the SPH form of ∮ p n dS: the
    /// momentum equation's corrected difference form `(p_j − p_i)` only sees the jump between
    /// a wall particle and its fluid neighbour, so its block-only part misses the pressure
    /// difference across the body (measured: 30× too small an added-mass force on the moving
    /// square). The viscous part is the Morris term the fluid sweep applies, with uⁿ and the
    /// mirrored wall velocities, times the same τ_i factor: the body's reaction must be what
    /// the fluid felt, or momentum leaks (measured: without it the moving square's viscous
    /// drag was 8–16 % low at dp = L/10 to L/40). Called after the PPE solve, at r*.
    ///
    /// In an enclosed flow the pressure is defined up to a constant, and so must be the force.
    /// The pair form is not: a constant c adds `2c Σ V_i V_j ∇W_ij`, which vanishes only when
    /// fluid fills the kernel all round the body, and the depleted wake behind a moving body
    /// breaks that (measured on the moving square at dp = L/10: c = ρU² moved the mean C_D by
    /// 0.48, a quarter of its value). There each block's pressures are taken relative to the
    /// mean over its wet particles, a level that moves with the gauge, so the force is exactly
    /// invariant. With a free surface the pressure is absolute (zero at the surface), and the
    /// missing fluid on a body's dry side rightly counts as zero pressure.
    pub fn block_forces(&self) -> Vec<BlockForce> {
        let Some(mb) = &self.motion else {
            return Vec::new();
        };
        let nref = mb.motion().n_refs();
        let n = self.p.len();
        let nb = self.p.n_bound;
        let k = &self.kernel;
        let eta2 = self.opts.eta2_coef * k.h * k.h;
        let (vb, vf) = (self.phys.vol_bound, self.phys.vol_fluid);
        let m_f = vf * self.phys.rho0;
        let nu_b = self.phys.nu * self.phys.nu_bound_factor;
        let pos = &self.pos_star;
        let press = &self.p.press;
        // See above: measured from each block's wet mean in an enclosed (pinned) step.
        let level = if self.pinned.is_some() {
            let shepard = &self.bsweep.shepard;
            mb.mean_wet_pressure(|j| (shepard[j] > 0.0).then(|| press[j]))
        } else {
            vec![0.0; nref]
        };
        let zero = || vec![([0.0; 3], [0.0; 3]); nref];
        let sums = (nb..n)
            .into_par_iter()
            .fold(zero, |mut acc, i| {
                let ui = self.p.vel[i];
                let fsw = &self.fsweep;
                let visc_scale = visc_tau_factor(
                    &self.opts,
                    fsw.div_pos[i],
                    fsw.scanned_surface[i],
                    fsw.tau[i],
                );
                for &j in self.nl.of(i) {
                    let j = j as usize;
                    if j >= nb {
                        continue;
                    }
                    let Some(r) = mb.reference_of(j) else {
                        continue;
                    };
                    let rij = sub(&pos[i], &pos[j]);
                    let r2 = dot(&rij, &rij);
                    if r2 >= k.support2 || r2 < 1e-18 {
                        continue;
                    }
                    let fp = k.fp(r2.sqrt());
                    let (fpr, fvr) = &mut acc[r as usize];
                    if self.bsweep.shepard[j] > 0.0 {
                        let c = vf * vb * (press[i] + press[j] - 2.0 * level[r as usize]) * fp;
                        for a in 0..3 {
                            fpr[a] += c * rij[a];
                        }
                    }
                    if nu_b > 0.0 {
                        let f = fp * r2 / (r2 + eta2);
                        let uj = self.vel_seen(j);
                        let c = 2.0 * nu_b * vb * f * visc_scale;
                        for a in 0..3 {
                            fvr[a] -= m_f * c * (ui[a] - uj[a]);
                        }
                    }
                }
                acc
            })
            .reduce(zero, |mut a, b| {
                for (x, y) in a.iter_mut().zip(b) {
                    for c in 0..3 {
                        x.0[c] += y.0[c];
                        x.1[c] += y.1[c];
                    }
                }
                a
            });
        sums.into_iter()
            .enumerate()
            .map(|(r, (pressure, viscous))| BlockForce {
                reference: r as u32,
                pressure,
                viscous,
            })
            .collect()
    }

    /// Stage 3: u^{n+1} = u* − Δt(∇p/ρ0 − g), r^{n+1} = rⁿ + Δt(uⁿ + u^{n+1})/2.
    /// Returns the largest fluid speed and acceleration.
    ///
    /// ∇p is the corrected difference form L_i Σ_j V_j (p_j − p_i) ∇W_ij (spec §2.4), except
    /// at a *truncated peak*: a particle whose support the free surface cuts (λ_min(M_i) ≤
    /// SCAN_LAMBDA) and whose positive pressure exceeds every neighbour's. There each pair
    /// term pulls i towards the lower pressure of j, so the sum points to whichever side has
    /// more neighbours: a spray particle landing on the water, at the top of the impact
    /// pressure it causes, was accelerated *into* the water (SPHERIC Test 2 at dp = 0.02,
    /// t = 4.19 s: from 1.3 to 11 m/s downwards in two steps, and its neighbours to 39 m/s;
    /// traced particle by particle, docs/decisions.md). A peak takes instead Σ_j V_j p_j ∇W_ij, uncorrected: the
    /// gradient with the empty part of its support filled with air at p = 0, so that the
    /// neighbours' pressure pushes it back out, as the momentum-conserving pair form does.
    /// Not in enclosed flows, whose pressure level is arbitrary.
    pub fn correct(&mut self, dt: f64) -> Result<(f64, f64), StepError> {
        let n = self.p.len();
        let nb = self.p.n_bound;
        let k = &self.kernel;
        let (vb, vf) = (self.phys.vol_bound, self.phys.vol_fluid);
        let rho0 = self.phys.rho0;
        let g = self.phys.gravity;
        let pos = &self.pos_star;
        let press = &self.p.press;
        let per = self.phys.periodic;
        let nl = &self.nl;
        let pf = &self.pair_fp;
        let fs = &self.fsweep;
        let ustar = &self.u_star;
        let shepard = &self.bsweep.shepard;
        let wall_vel = &self.wall_vel;
        let clamp2 = if self.opts.wall_clamp {
            self.phys.dp * self.phys.dp
        } else {
            0.0
        };
        let normals = &self.p.wall_normal;
        let peak_rule = self.opts.peak_gradient && !self.enclosed;
        let new_vel: Vec<([f64; 3], usize, bool)> = (nb..n)
            .into_par_iter()
            .map(|i| {
                let l = &fs.lmat[i];
                let mut gp = [0.0; 3];
                // Σ_j V_j p_j ∇W_ij and the neighbours' highest pressure, summed only where
                // a truncated peak is possible: the gradient of that peak (below).
                let may_peak = peak_rule && fs.truncated[i] && press[i] > 0.0;
                let mut g_air = [0.0; 3];
                let mut pmax = 0.0f64;
                let mut nearest = (clamp2, usize::MAX);
                for (&j, &fp) in nl.of(i).iter().zip(nl.pair_slice(i, pf)) {
                    let j = j as usize;
                    let rij = per.rij(&pos[i], &pos[j]);
                    let r2 = dot(&rij, &rij);
                    if j < nb {
                        // Ties go to the lower index, so the choice does not depend on the
                        // order of the neighbour list (the GPU's differs).
                        if r2 < clamp2 && (r2 < nearest.0 || (r2 == nearest.0 && j < nearest.1)) {
                            nearest = (r2, j);
                        }
                        if shepard[j] <= 0.0 {
                            continue;
                        }
                    }
                    if r2 >= k.support2 || r2 < 1e-18 {
                        continue;
                    }
                    let vj = if j < nb { vb } else { vf };
                    let c = vj * (press[j] - press[i]) * fp;
                    for a in 0..3 {
                        gp[a] += c * rij[a];
                    }
                    if may_peak {
                        let ca = vj * press[j] * fp;
                        pmax = pmax.max(press[j]);
                        for a in 0..3 {
                            g_air[a] += ca * rij[a];
                        }
                    }
                }
                let peak = may_peak && press[i] > pmax;
                let gp = if peak {
                    g_air
                } else {
                    correction::apply(l, &gp)
                };
                let mut u = ustar[i];
                for a in 0..3 {
                    u[a] -= dt * (gp[a] / rho0 - g[a]);
                }
                // Non-penetration (spec §4.8): within dp of a wall particle, no velocity
                // towards the wall along its normal.
                if nearest.1 != usize::MAX {
                    u = clamp_towards_wall(&u, &wall_vel[nearest.1], &normals[nearest.1]);
                }
                (u, nearest.1, peak)
            })
            .collect();
        self.peaks = new_vel.iter().filter(|v| v.2).count();
        let mut umax2 = 0.0f64;
        let mut amax2 = 0.0f64;
        let mut worst = (0.0f64, 0usize);
        for (off, (u, wall, _)) in new_vel.into_iter().enumerate() {
            let i = nb + off;
            if !u.iter().all(|v| v.is_finite()) {
                return Err(StepError::NonFinite {
                    stage: "corrector",
                    idp: self.p.idp[i],
                });
            }
            let du = sub(&u, &self.p.vel[i]);
            amax2 = amax2.max(dot(&du, &du));
            let s2 = dot(&u, &u);
            if s2 > worst.0 {
                worst = (s2, i);
            }
            umax2 = umax2.max(s2);
            let un = self.p.vel[i];
            let mut avg = [
                0.5 * (un[0] + u[0]),
                0.5 * (un[1] + u[1]),
                0.5 * (un[2] + u[2]),
            ];
            if wall != usize::MAX {
                avg = clamp_towards_wall(&avg, &self.wall_vel[wall], &self.p.wall_normal[wall]);
            }
            for (r, v) in self.p.pos[i].iter_mut().zip(avg) {
                *r += dt * v;
            }
            self.phys.periodic.wrap(&mut self.p.pos[i]);
            self.p.vel[i] = u;
        }
        let limit = self.opts.max_speed_factor * self.ref_speed;
        if umax2.sqrt() > limit {
            return Err(StepError::Exploded {
                speed: umax2.sqrt(),
                limit,
                idp: self.p.idp[worst.1],
            });
        }
        Ok((umax2.sqrt(), amax2.sqrt() / dt))
    }

    /// Stage 4: Fickian shifting at r^{n+1}, reusing the neighbour list (its skin covers the
    /// motion since r*).
    pub fn shift(&mut self, dt: f64) {
        let shifts = lind_shifting::shifts(
            &self.kernel,
            &self.opts,
            &self.phys,
            &self.p,
            &self.nl,
            dt,
            !self.enclosed,
        );
        let nb = self.p.n_bound;
        if matches!(self.opts.shift, super::options::ShiftForm::ConstantCs(_)) {
            let u = lind_shifting::taylor_velocity(
                &self.kernel,
                &self.phys,
                &self.p,
                &self.nl,
                &self.fsweep.lmat,
                &self.bsweep.vel,
                &self.bsweep.shepard,
                &shifts,
            );
            self.p.vel[nb..].copy_from_slice(&u);
        }
        let per = self.phys.periodic;
        self.p.pos[nb..]
            .par_iter_mut()
            .zip(shifts.par_iter())
            .for_each(|(r, d)| {
                for a in 0..3 {
                    r[a] += d[a];
                }
                per.wrap(r);
            });
    }

    /// Removes fluid particles that left the simulation domain (DualSPHysics excludes them and
    /// records them in PartOut).
    pub fn exclude_out_of_domain(&mut self) -> Vec<(u32, [f64; 3], [f64; 3])> {
        let nb = self.p.n_bound;
        let (lo, hi) = (self.phys.domain_min, self.phys.domain_max);
        let axes: &[usize] = if self.phys.dim2 { &[0, 2] } else { &[0, 1, 2] };
        let per = self.phys.periodic.axis;
        let out_of = |r: &[f64; 3]| {
            axes.iter()
                .any(|&a| !per[a] && (r[a] < lo[a] || r[a] > hi[a]))
        };
        if !(nb..self.p.len()).any(|i| out_of(&self.p.pos[i])) {
            return Vec::new();
        }
        let mut gone = Vec::new();
        let keep: Vec<bool> = (0..self.p.len())
            .map(|i| {
                let out = i >= nb && out_of(&self.p.pos[i]);
                if out {
                    gone.push((self.p.idp[i], self.p.pos[i], self.p.vel[i]));
                }
                !out
            })
            .collect();
        self.p.retain(&keep);
        gone
    }

    /// Position divergence of the last fluid sweep (free-surface indicator, written as `Div`).
    pub fn div_pos(&self) -> &[f64] {
        &self.fsweep.div_pos
    }
}

/// F′(r_ij) for every pair of `nl` (see [`CpuIsph::pair_fp`]).
fn pair_gradient_factors(
    k: &Kernel,
    pos: &[[f64; 3]],
    nl: &NeighbourList,
    per: &Periodic,
) -> Vec<f64> {
    let mut out = vec![0.0; nl.idx.len()];
    let n = nl.len();
    let mut chunks: Vec<(usize, &mut [f64])> = Vec::new();
    let mut rest = &mut out[..];
    let mut done = 0;
    const ROWS: usize = 1024;
    for lo in (0..n).step_by(ROWS) {
        let hi = (lo + ROWS).min(n);
        let len = (nl.start[hi] - nl.start[lo]) as usize;
        let (a, b) = rest.split_at_mut(len);
        chunks.push((lo, a));
        rest = b;
        done += len;
    }
    debug_assert_eq!(done, nl.idx.len());
    chunks.into_par_iter().for_each(|(lo, buf)| {
        let base = nl.start[lo] as usize;
        let hi = (lo + ROWS).min(n);
        for i in lo..hi {
            for kk in nl.start[i] as usize..nl.start[i + 1] as usize {
                let d = per.rij(&pos[i], &pos[nl.idx[kk] as usize]);
                let r2 = dot(&d, &d);
                buf[kk - base] = if r2 < k.support2 && r2 >= 1e-18 {
                    k.fp(r2.sqrt())
                } else {
                    0.0
                };
            }
        }
    });
    out
}

/// Σ_j V_j W_ij (self included) of fluid particle `i` over fluid and wall neighbours at `pos`.
#[allow(clippy::too_many_arguments)]
fn kernel_sum(
    k: &Kernel,
    pos: &[[f64; 3]],
    i: usize,
    nl: &NeighbourList,
    nb: usize,
    vb: f64,
    vf: f64,
    per: &Periodic,
) -> f64 {
    let mut s = vf * k.w(0.0);
    for &j in nl.of(i) {
        let j = j as usize;
        let d = per.rij(&pos[i], &pos[j]);
        let r2 = dot(&d, &d);
        if r2 >= k.support2 || r2 < 1e-18 {
            continue;
        }
        s += if j < nb { vb } else { vf } * k.w(r2.sqrt());
    }
    s
}

/// The `Δt²` of the density-invariance source α(1 − σ_i/σ0)/Δt², as `Δt · max(Δt, Δt_a)` with
/// `Δt_a` the step the stability rules allow ([`CpuIsph::next_dt`]).
///
/// The source asks one step to remove the fraction α of the volume error, which takes a
/// velocity of α(1 − σ/σ0)·dp/Δt. A step cut short to land on an output or check time (Δt
/// 40× below Δt_a in the Re = 1000 cavity at 100 across) then gets that velocity ×40, a 1.2 U
/// burst through the whole cavity that the profiles sampled right after it showed as an L∞
/// error of 0.5–2.6 U (docs/decisions.md). With `Δt · Δt_a` the volume error relaxes at the
/// same rate per unit time whatever the step length, and at Δt = Δt_a nothing changes.
pub fn density_source_dt2(dt: f64, dt_allowed: f64) -> f64 {
    dt * dt.max(dt_allowed)
}

/// Kernel sum of a full support on the square (cubic) lattice of spacing `dp`, the arrangement
/// GenCase fills: the rest state the density-invariance source restores, whatever the
/// kernel's discrete normalisation error (1 % in 2-D at h = 1.3 dp).
pub fn lattice_kernel_sum(k: &Kernel, dp: f64, vol: f64, dim2: bool) -> f64 {
    let m = (k.support / dp).ceil() as i64 + 1;
    let ys = if dim2 { 0..=0 } else { -m..=m };
    let mut s = 0.0;
    for a in -m..=m {
        for b in ys.clone() {
            for c in -m..=m {
                let r = dp * ((a * a + b * b + c * c) as f64).sqrt();
                if r < k.support {
                    s += vol * k.w(r);
                }
            }
        }
    }
    s
}

/// Bounds of Schwaiger's τ in the viscous term: a full support on a lattice needs ≈ 1.04.
pub const VISC_TAU_MIN: f64 = 0.8;
pub const VISC_TAU_MAX: f64 = 1.25;

/// The factor on a fluid particle's Morris viscous sum, given its position divergence `d`,
/// its scan flag and Schwaiger's τ_i. The fluid sweep and the block force both use it, so a
/// body's viscous reaction is what its neighbours felt (the GPU's twin: `visc_tau_factor` in
/// shaders/common.wgsl).
///
/// The normalisation makes the Morris viscous Laplacian exact for quadratic fields on full
/// supports: without it the lattice moment Σ V F r_c² ≠ −1 weakens the viscosity by ≈ 4 % at
/// h = 1.3 dp (Poiseuille centre-line speed 4 % high at every resolution, docs/decisions.md).
/// Only below the free surface and bounded: on truncated supports τ grows without limit (a
/// splash particle with few neighbours), which made the dam break explode at t = 1.94 s.
pub fn visc_tau_factor(opts: &IsphOptions, d: f64, scanned_surface: bool, tau: f64) -> f64 {
    let below = d > opts.fs_threshold && !scanned_surface;
    if opts.laplacian == Laplacian::Schwaiger && below {
        tau.clamp(VISC_TAU_MIN, VISC_TAU_MAX)
    } else {
        1.0
    }
}

/// The AMG hierarchy for this step's matrix, or None when it cannot be built (the caller
/// then falls back to Jacobi).
fn build_amg(a: &CsrMatrix, dim: usize) -> Option<AmgPreconditioner> {
    AmgPreconditioner::new(a, &AmgOptions::for_dim(dim)).ok()
}

/// An AMG hierarchy kept across time steps. The set-up (strength graph, aggregation, smoothed
/// prolongator, two sparse products per level) cost about as much as the whole solve, yet the
/// matrix of the next step describes nearly the same particles: the hierarchy is reused with
/// its finest level refreshed ([`AmgPreconditioner::refresh_fine`]) until it ages out, the
/// particle count changes (exclusions reorder the rows) or the iteration count drifts up.
struct AmgCache {
    m: AmgPreconditioner,
    /// Steps served since the set-up.
    age: u32,
    /// Iterations of the solve right after the set-up: the yardstick for drift.
    fresh_iters: usize,
    last_iters: usize,
}

impl AmgCache {
    fn new(m: AmgPreconditioner) -> Self {
        AmgCache {
            m,
            age: 0,
            fresh_iters: 0,
            last_iters: 0,
        }
    }

    /// The hierarchy refreshed for `a`, or None when it must be rebuilt.
    fn reuse(&mut self, a: &CsrMatrix, max_age: u32) -> Option<&AmgPreconditioner> {
        // One extra iteration over the fresh count is the break-even measured in
        // docs/benchmarks.md (a set-up costs about two iterations).
        let drifted = self.last_iters > self.fresh_iters + 1;
        if self.age >= max_age || drifted {
            return None;
        }
        // A matrix of another size (exclusions renumbered the rows) is refused here.
        self.m.refresh_fine(a).ok()?;
        self.age += 1;
        Some(&self.m)
    }

    fn record(&mut self, iters: usize, fresh: bool) {
        if fresh {
            self.fresh_iters = iters;
        }
        self.last_iters = iters;
    }
}

/// Gravity-wave speed √(|g| H0) of the initial fluid column and the reference speed of the
/// explosion guard; shared by the CPU and GPU backends.
pub fn reference_speeds(p: &Particles, phys: &Physics) -> (f64, f64) {
    let (mut zmin, mut zmax, mut umax) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
    for i in p.n_bound..p.len() {
        zmin = zmin.min(p.pos[i][2]);
        zmax = zmax.max(p.pos[i][2]);
        umax = umax.max(dot(&p.vel[i], &p.vel[i]).sqrt());
    }
    let g = dot(&phys.gravity, &phys.gravity).sqrt();
    let depth = if zmax > zmin { zmax - zmin } else { phys.dp };
    let wave_speed = (g * depth).sqrt();
    (wave_speed, wave_speed.max(umax).max(1e-3))
}

/// The time-step rule (spec §8, project rule; docs/decisions.md), shared by both backends:
/// CFL on max(|u|max, √(g H0)) — free surfaces carry gravity waves even at rest —, the viscous
/// limit, the acceleration limit and Δt_max.
pub fn dt_rule(
    opts: &IsphOptions,
    phys: &Physics,
    h: f64,
    umax: f64,
    wave_speed: f64,
    accel: f64,
) -> f64 {
    let mut dt = opts.dt_max;
    let speed = umax.max(wave_speed);
    if speed > 0.0 {
        dt = dt.min(opts.cfl * h / speed);
    }
    if phys.nu > 0.0 {
        dt = dt.min(0.125 * h * h / phys.nu);
    }
    if accel > 0.0 {
        dt = dt.min(0.25 * (h / accel).sqrt());
    }
    dt
}

/// Removes the part of `u` that moves towards a wall of normal `n` (moving at `vw`).
#[inline]
fn clamp_towards_wall(u: &[f64; 3], vw: &[f64; 3], n: &[f64; 3]) -> [f64; 3] {
    let w = dot(&sub(u, vw), n);
    if w < 0.0 {
        [u[0] - w * n[0], u[1] - w * n[1], u[2] - w * n[2]]
    } else {
        *u
    }
}

#[inline]
pub(crate) fn scale(v: &[f64; 3], s: f64) -> [f64; 3] {
    [v[0] * s, v[1] * s, v[2] * s]
}

/// Read-only views of the stage results, for the GPU backend's stage-by-stage parity checks.
impl CpuIsph {
    pub fn stage_pos_star(&self) -> &[[f64; 3]] {
        &self.pos_star
    }
    pub fn stage_neighbours(&self) -> &NeighbourList {
        &self.nl
    }
    pub fn stage_boundary(&self) -> &BoundarySweep {
        &self.bsweep
    }
    pub fn stage_fluid(&self) -> &FluidSweep {
        &self.fsweep
    }
    /// Fluid particles the last corrector treated as truncated peaks.
    pub fn stage_peaks(&self) -> usize {
        self.peaks
    }
    pub fn stage_u_star(&self) -> &[[f64; 3]] {
        &self.u_star
    }
}
