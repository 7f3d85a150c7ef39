//! The stages of the step that are one or a few dispatches each: advection, the neighbour
//! lists, the sweeps, predictor, PPE assembly, corrector, shifting and the end-of-step
//! bookkeeping. (The PPE solve is in [`super::ppe`].)

use crate::isph::{Physics, StepError};
use crate::sph::state::Particles;

use super::{CorrectStats, Excluded, GpuIsph};
use crate::gpu::device::{GpuDevice, GpuError};
use crate::gpu::kernels::{dispatch, groups, read, read_at, Bindable, Chunked, Module};

/// The solver's shaders, by file name (the split rule, [`max_chunks`], reads them all).
const SOURCES: &[(&str, &str)] = &[
    ("advect.wgsl", include_str!("../../../shaders/advect.wgsl")),
    (
        "cell_count.wgsl",
        include_str!("../../../shaders/cell_count.wgsl"),
    ),
    ("scan.wgsl", include_str!("../../../shaders/scan.wgsl")),
    (
        "cell_scatter.wgsl",
        include_str!("../../../shaders/cell_scatter.wgsl"),
    ),
    (
        "cell_sort.wgsl",
        include_str!("../../../shaders/cell_sort.wgsl"),
    ),
    (
        "neighbours.wgsl",
        include_str!("../../../shaders/neighbours.wgsl"),
    ),
    (
        "boundary_sweep.wgsl",
        include_str!("../../../shaders/boundary_sweep.wgsl"),
    ),
    (
        "fluid_sweep.wgsl",
        include_str!("../../../shaders/fluid_sweep.wgsl"),
    ),
    (
        "predict.wgsl",
        include_str!("../../../shaders/predict.wgsl"),
    ),
    (
        "assemble_ppe.wgsl",
        include_str!("../../../shaders/assemble_ppe.wgsl"),
    ),
    (
        "bicgstab.wgsl",
        include_str!("../../../shaders/bicgstab.wgsl"),
    ),
    (
        "refine64.wgsl",
        include_str!("../../../shaders/refine64.wgsl"),
    ),
    (
        "correct.wgsl",
        include_str!("../../../shaders/correct.wgsl"),
    ),
    ("shift.wgsl", include_str!("../../../shaders/shift.wgsl")),
    ("finish.wgsl", include_str!("../../../shaders/finish.wgsl")),
    ("forces.wgsl", include_str!("../../../shaders/forces.wgsl")),
    (
        "enclosed.wgsl",
        include_str!("../../../shaders/enclosed.wgsl"),
    ),
    ("taylor.wgsl", include_str!("../../../shaders/taylor.wgsl")),
];

/// Most chunks the PPE's columns and values may be split into on `dev`: what every shader
/// that binds them (the AMG V-cycle's included) fits within the adapter's storage buffers
/// per shader stage.
pub(super) fn max_chunks(dev: &GpuDevice) -> u32 {
    let mut all: Vec<&str> = SOURCES.iter().map(|s| s.1).collect();
    all.push(crate::gpu::amg::SOURCE);
    crate::gpu::kernels::max_chunks(dev, &all)
}

/// The compiled stages.
pub(super) struct Stages {
    /// Chunks per split array the modules were compiled for.
    pub(super) chunks: u32,
    pub(super) advect: Module,
    pub(super) cell_count: Module,
    pub(super) scan: Module,
    pub(super) cell_scatter: Module,
    pub(super) cell_sort: Module,
    pub(super) neighbours: Module,
    pub(super) bsweep: Module,
    pub(super) fsweep: Module,
    pub(super) predict: Module,
    pub(super) assemble: Module,
    pub(super) bicg: Module,
    pub(super) refine64: Option<Module>,
    pub(super) correct: Module,
    pub(super) shift: Module,
    pub(super) finish: Module,
    /// Body forces per wall particle (`super::motion`).
    pub(super) forces: Module,
    /// The free-surface census of enclosed flows (`super::enclosed`).
    pub(super) enclosed: Module,
    /// C_s shifting's Taylor velocity correction (`super::taylor`).
    pub(super) taylor: Module,
}

impl Stages {
    /// Compiles every stage for PPE arrays of up to `chunks` chunks.
    pub(super) fn new(dev: &GpuDevice, chunks: u32) -> Stages {
        let src = |file: &str| {
            SOURCES
                .iter()
                .find(|s| s.0 == file)
                .expect("shader listed in SOURCES")
                .1
        };
        macro_rules! m {
            ($file:literal, $($e:literal),+) => {
                Module::chunked(dev, $file, src($file), &[$($e),+], chunks)
            };
        }
        Stages {
            chunks,
            advect: m!("advect.wgsl", "main"),
            cell_count: m!("cell_count.wgsl", "main"),
            scan: m!("scan.wgsl", "main"),
            cell_scatter: m!("cell_scatter.wgsl", "main"),
            cell_sort: m!("cell_sort.wgsl", "main"),
            neighbours: m!("neighbours.wgsl", "count", "fill"),
            bsweep: m!("boundary_sweep.wgsl", "main"),
            fsweep: m!("fluid_sweep.wgsl", "main", "scan"),
            predict: m!("predict.wgsl", "main"),
            assemble: m!("assemble_ppe.wgsl", "main"),
            bicg: m!(
                "bicgstab.wgsl",
                "spmv",
                "dot2",
                "sc_rho",
                "sc_alpha",
                "sc_omega",
                "upd_p",
                "upd_s",
                "upd_x"
            ),
            refine64: dev
                .shader_f64
                .then(|| m!("refine64.wgsl", "residual", "update", "press")),
            correct: m!("correct.wgsl", "main"),
            shift: m!("shift.wgsl", "main"),
            finish: m!("finish.wgsl", "main"),
            forces: m!("forces.wgsl", "main"),
            enclosed: m!("enclosed.wgsl", "census"),
            taylor: m!("taylor.wgsl", "main"),
        }
    }
}

impl GpuIsph {
    /// Stage 1a: r* = rⁿ + Δt uⁿ.
    pub fn advect(&mut self, dt: f64) {
        self.set_dt(dt);
        let b = &self.b;
        let mut enc = self.encoder();
        let s = &self.st;
        dispatch(
            &self.dev,
            &mut enc,
            &s.advect,
            "main",
            &[&b.params, &b.pos, &b.vel, &b.pos_s],
            groups(self.n()),
        );
        self.submit(enc);
    }

    /// Counting sort into cells, then the neighbour lists (count, prefix sum, fill).
    pub fn build_neighbours(&mut self) -> Result<(), GpuError> {
        let n = self.n();
        let nc = self.prm.ncells;
        {
            let b = &self.b;
            let s = &self.st;
            let d = &self.dev;
            let mut enc = self.encoder();
            enc.clear_buffer(&b.cell_start, 0, None);
            dispatch(
                d,
                &mut enc,
                &s.cell_count,
                "main",
                &[&b.params, &b.pos_s, &b.cell_of, &b.cell_start],
                groups(n),
            );
            dispatch(
                d,
                &mut enc,
                &s.scan,
                "main",
                &[&b.params, &b.scan_cells, &b.cell_start],
                (1, 1),
            );
            enc.copy_buffer_to_buffer(&b.cell_start, 0, &b.cell_fill, 0, (nc as u64 + 1) * 4);
            dispatch(
                d,
                &mut enc,
                &s.cell_scatter,
                "main",
                &[&b.params, &b.cell_of, &b.cell_fill, &b.sorted],
                groups(n),
            );
            dispatch(
                d,
                &mut enc,
                &s.cell_sort,
                "main",
                &[&b.params, &b.cell_start, &b.sorted],
                groups(nc),
            );
            let nbufs: &[&dyn Bindable] = &[
                &b.params,
                &b.pos_s,
                &b.cell_start,
                &b.sorted,
                &b.row_start,
                &b.cols,
            ];
            dispatch(d, &mut enc, &s.neighbours, "count", nbufs, groups(n));
            dispatch(
                d,
                &mut enc,
                &s.scan,
                "main",
                &[&b.params, &b.scan_rows, &b.row_start],
                (1, 1),
            );
            self.submit(enc);
        }
        // row_start[n] holds the number of stored entries.
        let total: Vec<u32> = read_at(&self.dev, &self.b.row_start, n as usize, 1)?;
        let nnz = total[0] as usize;
        if nnz > self.b.nnz_cap {
            let cap = nnz + nnz / 4;
            let kmax = max_chunks(&self.dev);
            self.b.cols = Chunked::new(&self.dev, "cols", cap, kmax)?;
            self.b.vals = Chunked::new(&self.dev, "vals", cap, kmax)?;
            self.b.nnz_cap = cap;
            // More chunks than the shaders were compiled for: recompile them (and the AMG
            // V-cycle, whose finest level binds these arrays). Rare: the estimate of
            // `GpuIsph::new` has a quarter of headroom.
            let chunks = self.b.cols.chunks();
            if chunks > self.st.chunks {
                self.st = Stages::new(&self.dev, chunks);
                self.amg = None;
                self.amg_module = None;
            }
        }
        self.nnz = nnz;
        let b = &self.b;
        let mut enc = self.encoder();
        let nbufs: &[&dyn Bindable] = &[
            &b.params,
            &b.pos_s,
            &b.cell_start,
            &b.sorted,
            &b.row_start,
            &b.cols,
        ];
        dispatch(
            &self.dev,
            &mut enc,
            &self.st.neighbours,
            "fill",
            nbufs,
            groups(n),
        );
        self.submit(enc);
        Ok(())
    }

    /// Stage 1b: Shepard sums and wall velocities.
    pub fn boundary_sweep(&mut self) {
        if self.prm.nb == 0 {
            return;
        }
        let b = &self.b;
        let mut enc = self.encoder();
        let bufs: &[&dyn Bindable] = &[
            &b.params,
            &b.pos_s,
            &b.vel,
            &b.walls,
            &b.row_start,
            &b.cols,
            &b.bsw,
            &b.wet,
        ];
        dispatch(
            &self.dev,
            &mut enc,
            &self.st.bsweep,
            "main",
            bufs,
            groups(self.prm.nb),
        );
        self.submit(enc);
    }

    /// Stage 1c: D, M → L, viscous acceleration, Schwaiger's S and τ; then the surface scan,
    /// which needs every neighbour's D.
    pub fn fluid_sweep(&mut self) {
        let b = &self.b;
        let mut enc = self.encoder();
        let bufs: &[&dyn Bindable] = &[
            &b.params,
            &b.pos_s,
            &b.vel,
            &b.bsw,
            &b.row_start,
            &b.cols,
            &b.fsw,
            &b.wet,
        ];
        for entry in ["main", "scan"] {
            dispatch(
                &self.dev,
                &mut enc,
                &self.st.fsweep,
                entry,
                bufs,
                groups(self.n()),
            );
        }
        self.submit(enc);
    }

    /// u* = uⁿ + Δt a_visc.
    pub fn predict(&mut self, dt: f64) {
        self.set_dt(dt);
        let b = &self.b;
        let mut enc = self.encoder();
        let bufs: &[&dyn Bindable] = &[&b.params, &b.vel, &b.bsw, &b.fsw, &b.ustar, &b.walls];
        dispatch(
            &self.dev,
            &mut enc,
            &self.st.predict,
            "main",
            bufs,
            groups(self.n()),
        );
        self.submit(enc);
    }

    /// Stage 2: PPE matrix and right-hand side.
    pub fn assemble_ppe(&mut self, dt: f64) {
        self.prm.dens_dt2 = crate::isph::step::density_source_dt2(dt, self.next_dt()) as f32;
        self.set_dt(dt);
        let b = &self.b;
        let mut enc = self.encoder();
        let bufs: &[&dyn Bindable] = &[
            &b.params,
            &b.pos_s,
            &b.ustar,
            &b.bsw,
            &b.fsw,
            &b.wall_acc,
            &b.row_start,
            &b.cols,
            &b.vals,
            &b.rhs,
        ];
        dispatch(
            &self.dev,
            &mut enc,
            &self.st.assemble,
            "main",
            bufs,
            groups(self.n()),
        );
        self.submit(enc);
    }

    /// Stage 3: corrector and the step statistics.
    pub fn correct(&mut self, dt: f64) -> Result<CorrectStats, GpuError> {
        self.set_dt(dt);
        {
            let b = &self.b;
            let mut enc = self.encoder();
            enc.clear_buffer(&b.stats, 0, None);
            let bufs: &[&dyn Bindable] = &[
                &b.params,
                &b.pos_s,
                &b.ustar,
                &b.fsw,
                &b.press,
                &b.row_start,
                &b.cols,
                &b.pos,
                &b.vel,
                &b.stats,
                &b.walls,
            ];
            dispatch(
                &self.dev,
                &mut enc,
                &self.st.correct,
                "main",
                bufs,
                groups(self.n()),
            );
            self.submit(enc);
        }
        let s: Vec<u32> = read(&self.dev, &self.b.stats, 8)?;
        if s[0] > 0x7f80_0000 || s[1] > 0x7f80_0000 {
            let idp = self.first_non_finite()?;
            return Err(StepError::NonFinite {
                stage: "corrector",
                idp,
            }
            .into());
        }
        let umax = (f32::from_bits(s[0]) as f64).sqrt();
        let amax = (f32::from_bits(s[1]) as f64).sqrt() / dt;
        let limit = self.opts.max_speed_factor * self.ref_speed;
        if umax > limit {
            let idp = self.fastest()?;
            return Err(StepError::Exploded {
                speed: umax,
                limit,
                idp,
            }
            .into());
        }
        self.umax = umax;
        self.last_accel = amax;
        Ok(CorrectStats {
            umax,
            amax,
            n_free_surface: s[2] as usize,
            n_uncorrected: s[3] as usize,
            n_peaks: s[5] as usize,
        })
    }

    pub(super) fn first_non_finite(&self) -> Result<u32, GpuError> {
        let v: Vec<[f32; 4]> = read(&self.dev, &self.b.vel, self.len())?;
        let nb = self.n_bound();
        Ok((nb..self.len())
            .find(|&i| !v[i][..3].iter().all(|x| x.is_finite()))
            .map(|i| self.host.idp[i])
            .unwrap_or(u32::MAX))
    }

    pub(super) fn fastest(&self) -> Result<u32, GpuError> {
        let v: Vec<[f32; 4]> = read(&self.dev, &self.b.vel, self.len())?;
        let nb = self.n_bound();
        let s2 = |i: usize| v[i][0] * v[i][0] + v[i][1] * v[i][1] + v[i][2] * v[i][2];
        Ok((nb..self.len())
            .max_by(|&a, &b| s2(a).total_cmp(&s2(b)))
            .map(|i| self.host.idp[i])
            .unwrap_or(u32::MAX))
    }

    /// Stage 4: shifted positions into the r* buffer (adopted by [`GpuIsph::finish`]).
    pub fn shift(&mut self, dt: f64) {
        self.set_dt(dt);
        let b = &self.b;
        let mut enc = self.encoder();
        let bufs: &[&dyn Bindable] = &[
            &b.params,
            &b.pos,
            &b.vel,
            &b.row_start,
            &b.cols,
            &b.pos_s,
            &b.walls,
        ];
        dispatch(
            &self.dev,
            &mut enc,
            &self.st.shift,
            "main",
            bufs,
            groups(self.n()),
        );
        self.submit(enc);
    }

    /// Adopts the shifted positions and excludes fluid that left the domain (host round trip,
    /// only in steps where some did).
    pub fn finish(&mut self, shifted: bool) -> Result<Excluded, GpuError> {
        self.prm.use_shift = shifted as u32;
        self.write_params();
        {
            let b = &self.b;
            let mut enc = self.encoder();
            let bufs: &[&dyn Bindable] = &[&b.params, &b.pos_s, &b.pos, &b.stats];
            dispatch(
                &self.dev,
                &mut enc,
                &self.st.finish,
                "main",
                bufs,
                groups(self.n()),
            );
            self.submit(enc);
        }
        let s: Vec<u32> = read(&self.dev, &self.b.stats, 8)?;
        if s[4] == 0 {
            return Ok(Vec::new());
        }
        let mut p = self.host.clone();
        self.download(&mut p)?;
        // Div as the CPU keeps it: from this step's sweep, indexed before the exclusion.
        let div = self.read_div_pos()?;
        let gone = exclude_out_of_domain(&mut p, &self.phys);
        self.host = p.clone();
        self.upload_state(&p)?;
        self.div_host = div;
        self.host_current = true;
        Ok(gone)
    }
}

/// CpuIsph::exclude_out_of_domain on a downloaded state.
pub(super) fn exclude_out_of_domain(p: &mut Particles, phys: &Physics) -> Excluded {
    let nb = p.n_bound;
    let (lo, hi) = (phys.domain_min, phys.domain_max);
    let axes: &[usize] = if phys.dim2 { &[0, 2] } else { &[0, 1, 2] };
    let per = phys.periodic.axis;
    let out_of = |r: &[f64; 3]| {
        axes.iter()
            .any(|&a| !per[a] && (r[a] < lo[a] || r[a] > hi[a]))
    };
    let keep: Vec<bool> = (0..p.len()).map(|i| i < nb || !out_of(&p.pos[i])).collect();
    let gone = (nb..p.len())
        .filter(|&i| !keep[i])
        .map(|i| (p.idp[i], p.pos[i], p.vel[i]))
        .collect();
    fn retain<T: Clone>(v: &mut Vec<T>, keep: &[bool]) {
        let mut k = keep.iter();
        v.retain(|_| *k.next().unwrap_or(&true));
    }
    retain(&mut p.pos, &keep);
    retain(&mut p.vel, &keep);
    retain(&mut p.press, &keep);
    retain(&mut p.idp, &keep);
    retain(&mut p.block, &keep);
    retain(&mut p.excluded, &keep);
    gone
}
