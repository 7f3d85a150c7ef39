//! Device buffers and the uniform parameters of [`super::GpuIsph`]: their layouts (which the
//! shaders mirror), the sizing of every buffer before the first step, and the PPE's storage
//! estimate.

use crate::isph::options::{IsphOptions, Laplacian, ShiftForm, SlipMode};
use crate::isph::Physics;
use crate::sph::kernel::{Kernel, KernelKind};

use crate::gpu::device::{GpuDevice, GpuError};
use crate::gpu::kernels::{storage, uniform, write, Chunked, NPART};

/// Uniform parameters, laid out as `struct Params` in `shaders/common.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub(super) struct Params {
    pub(super) n: u32,
    pub(super) nb: u32,
    pub(super) dim2: u32,
    pub(super) kind: u32,
    pub(super) h: f32,
    pub(super) alpha: f32,
    pub(super) support2: f32,
    pub(super) cell: f32,
    pub(super) rad2: f32,
    pub(super) vol_b: f32,
    pub(super) vol_f: f32,
    pub(super) nu: f32,
    pub(super) nu_b: f32,
    pub(super) eta2: f32,
    pub(super) rho0: f32,
    pub(super) dp2: f32,
    pub(super) gx: f32,
    pub(super) gy: f32,
    pub(super) gz: f32,
    pub(super) dt: f32,
    pub(super) fs_thr: f32,
    pub(super) slip: u32,
    pub(super) schwaiger: u32,
    pub(super) wall_nonneg: u32,
    pub(super) dimx: u32,
    pub(super) dimy: u32,
    pub(super) dimz: u32,
    pub(super) ncells: u32,
    pub(super) tensile_r: f32,
    pub(super) tensile_n: u32,
    pub(super) w_dp: f32,
    pub(super) shift_kind: u32,
    pub(super) shift_coef: f32,
    pub(super) shift_cap: f32,
    pub(super) band: f32,
    pub(super) use_shift: u32,
    pub(super) lenx: f32,
    pub(super) leny: f32,
    pub(super) lenz: f32,
    pub(super) wet_walls: u32,
    pub(super) upx: f32,
    pub(super) upy: f32,
    pub(super) upz: f32,
    pub(super) clamp2: f32,
    pub(super) wall_clamp: u32,
    /// The flow was found enclosed: no particle is free surface (CpuIsph::enclosed).
    pub(super) enclosed: u32,
    /// Periodic axes (bits x 1, y 2, z 4), and each periodic length as `nl` whole cells plus
    /// the rest `rl` ∈ [0, cell): the shaders subtract a length from the integer cells and the
    /// f32 offsets separately, keeping the offsets' precision (shaders/common.wgsl `rij`).
    pub(super) per: u32,
    /// The density-invariance source α(1 − σ_i/σ0)/Δt² (CpuIsph::assemble_ppe): α, and σ0
    /// the kernel sum of a full support on the case's lattice (`step::lattice_kernel_sum`).
    pub(super) dens_alpha: f32,
    pub(super) nl: [i32; 3],
    pub(super) sigma0: f32,
    pub(super) rl: [f32; 3],
    /// The source's Δt² ([`crate::isph::step::density_source_dt2`]), set with each assembly.
    pub(super) dens_dt2: f32,
    /// Marrone et al.'s surface scan on (IsphOptions::surface_scan), and its spray bound on D.
    pub(super) scan: u32,
    pub(super) spray: f32,
    /// The truncated-peak pressure gradient on (IsphOptions::peak_gradient).
    pub(super) peak: u32,
    /// The walls' own velocity in the PPE source (IsphOptions::ppe_wall_velocity).
    pub(super) wall_src: u32,
}

/// `struct Pos` of the shaders: f32 offset in the cell, integer cell.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub(super) struct GPos {
    pub(super) o: [f32; 3],
    pub(super) _p: f32,
    pub(super) c: [i32; 3],
    pub(super) _q: i32,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub(super) struct ScanArgs {
    pub(super) len: u32,
    pub(super) add: u32,
    pub(super) _a: u32,
    pub(super) _b: u32,
}

/// `struct FluidOut` of the shaders.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub(super) struct FluidOut {
    pub(super) l0: [f32; 4],
    pub(super) l1: [f32; 4],
    pub(super) sg: [f32; 4],
    pub(super) av: [f32; 4],
}

/// Device buffers sized for `n` particles.
pub(super) struct Buffers {
    pub(super) params: wgpu::Buffer,
    pub(super) scan_cells: wgpu::Buffer,
    pub(super) scan_rows: wgpu::Buffer,
    pub(super) pos: wgpu::Buffer,
    pub(super) pos_s: wgpu::Buffer,
    pub(super) vel: wgpu::Buffer,
    pub(super) ustar: wgpu::Buffer,
    /// `struct Wall` per boundary particle: prescribed velocity and normal (static).
    pub(super) walls: wgpu::Buffer,
    pub(super) wall_acc: wgpu::Buffer,
    pub(super) bsw: wgpu::Buffer,
    /// Wet flag per boundary particle (boundary sweep).
    pub(super) wet: wgpu::Buffer,
    pub(super) fsw: wgpu::Buffer,
    pub(super) cell_of: wgpu::Buffer,
    pub(super) cell_start: wgpu::Buffer,
    pub(super) cell_fill: wgpu::Buffer,
    pub(super) sorted: wgpu::Buffer,
    pub(super) row_start: wgpu::Buffer,
    /// The PPE's columns and values: the only arrays that grow with the stored entries, so
    /// the only ones split into chunks when they exceed the binding limit.
    pub(super) cols: Chunked,
    pub(super) vals: Chunked,
    pub(super) nnz_cap: usize,
    pub(super) rhs: wgpu::Buffer,
    pub(super) press: wgpu::Buffer,
    // BiCGSTAB vectors.
    pub(super) r: wgpu::Buffer,
    pub(super) rhat: wgpu::Buffer,
    pub(super) p: wgpu::Buffer,
    pub(super) v: wgpu::Buffer,
    pub(super) phat: wgpu::Buffer,
    pub(super) shat: wgpu::Buffer,
    pub(super) t: wgpu::Buffer,
    pub(super) d: wgpu::Buffer,
    pub(super) sc: wgpu::Buffer,
    pub(super) part: wgpu::Buffer,
    pub(super) x64: Option<wgpu::Buffer>,
    pub(super) part64: Option<wgpu::Buffer>,
    pub(super) stats: wgpu::Buffer,
    // The state at the start of the step (GpuIsph::snapshot).
    pub(super) snap_pos: wgpu::Buffer,
    pub(super) snap_vel: wgpu::Buffer,
    pub(super) snap_x64: Option<wgpu::Buffer>,
}

/// The kernel's normalisation α_d (as in `sph::kernel`, where it is private).
pub(super) fn alpha_d(k: &Kernel) -> f64 {
    use std::f64::consts::PI;
    let h = k.h;
    match (k.kind, k.dim) {
        (KernelKind::Wendland, 2) => 7.0 / (4.0 * PI * h * h),
        (KernelKind::Wendland, _) => 21.0 / (16.0 * PI * h * h * h),
        (KernelKind::Cubic, 2) => 10.0 / (7.0 * PI * h * h),
        (KernelKind::Cubic, _) => 1.0 / (PI * h * h * h),
    }
}

pub(super) fn vec4s(v: &[[f64; 3]]) -> Vec<[f32; 4]> {
    v.iter()
        .map(|u| [u[0] as f32, u[1] as f32, u[2] as f32, 0.0])
        .collect()
}

pub(super) fn make_params(
    k: &Kernel,
    o: &IsphOptions,
    ph: &Physics,
    cell: f64,
    n: usize,
    nb: usize,
) -> Params {
    let mut dims = [1u32; 3];
    let mut len = [0f32; 3];
    for a in 0..3 {
        let ext = ph.domain_max[a] - ph.domain_min[a];
        len[a] = ext as f32;
        if ph.dim2 && a == 1 {
            continue;
        }
        dims[a] = (ext / cell).floor().max(0.0) as u32 + 1;
    }
    let mut nl = [0i32; 3];
    let mut rl = [0f32; 3];
    for a in 0..3 {
        if ph.periodic.axis[a] {
            let l = ph.periodic.length(a);
            let k = (l / cell).floor();
            nl[a] = k as i32;
            rl[a] = (l - k * cell) as f32;
        }
    }
    // Unit vector against gravity, as CpuIsph::new (zero without gravity).
    let g = ph.gravity;
    let gn = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
    let up = if gn > 0.0 {
        [-g[0] / gn, -g[1] / gn, -g[2] / gn]
    } else {
        [0.0; 3]
    };
    let (shift_kind, shift_coef) = match o.shift {
        ShiftForm::None => (0, 0.0),
        ShiftForm::ConstantCs(c) => (1, c),
        ShiftForm::Lind(a) => (2, a),
    };
    Params {
        n: n as u32,
        nb: nb as u32,
        dim2: ph.dim2 as u32,
        kind: match k.kind {
            KernelKind::Wendland => 0,
            KernelKind::Cubic => 1,
        },
        h: k.h as f32,
        alpha: alpha_d(k) as f32,
        support2: k.support2 as f32,
        cell: cell as f32,
        rad2: (cell * cell) as f32,
        vol_b: ph.vol_bound as f32,
        vol_f: ph.vol_fluid as f32,
        nu: ph.nu as f32,
        nu_b: (ph.nu * ph.nu_bound_factor) as f32,
        eta2: (o.eta2_coef * k.h * k.h) as f32,
        rho0: ph.rho0 as f32,
        dp2: (ph.dp * ph.dp) as f32,
        gx: ph.gravity[0] as f32,
        gy: ph.gravity[1] as f32,
        gz: ph.gravity[2] as f32,
        dt: 0.0,
        fs_thr: o.fs_threshold as f32,
        slip: match o.slip {
            SlipMode::WallVelocity => 0,
            SlipMode::NoSlip => 1,
            SlipMode::FreeSlip => 2,
        },
        schwaiger: (o.laplacian == Laplacian::Schwaiger) as u32,
        wall_nonneg: o.wall_p_nonneg as u32,
        dimx: dims[0],
        dimy: dims[1],
        dimz: dims[2],
        ncells: dims[0] * dims[1] * dims[2],
        tensile_r: o.tensile_r as f32,
        tensile_n: o.tensile_n.max(0) as u32,
        w_dp: k.w(ph.dp) as f32,
        shift_kind,
        shift_coef: shift_coef as f32,
        shift_cap: (o.shift_cap * ph.dp) as f32,
        band: (o.fs_threshold + o.shift_band) as f32,
        use_shift: 0,
        lenx: len[0],
        leny: len[1],
        lenz: len[2],
        wet_walls: o.wet_walls as u32,
        upx: up[0] as f32,
        upy: up[1] as f32,
        upz: up[2] as f32,
        clamp2: if o.wall_clamp {
            (ph.dp * ph.dp) as f32
        } else {
            0.0
        },
        wall_clamp: o.wall_clamp as u32,
        enclosed: 0,
        per: ph.periodic.mode() as u32,
        dens_alpha: o.density_source as f32,
        nl,
        sigma0: crate::isph::step::lattice_kernel_sum(k, ph.dp, ph.vol_fluid, ph.dim2) as f32,
        rl,
        dens_dt2: 0.0,
        scan: o.surface_scan as u32,
        spray: crate::isph::free_surface::spray_bound(o.fs_threshold) as f32,
        peak: o.peak_gradient as u32,
        wall_src: o.ppe_wall_velocity as u32,
    }
}

pub(super) fn alloc(
    dev: &GpuDevice,
    prm: &Params,
    n: usize,
    nb: usize,
    nnz_cap: usize,
) -> Result<Buffers, GpuError> {
    let nc = prm.ncells as u64;
    let n64 = n as u64;
    let nb64 = nb.max(1) as u64;
    let nnz_cap = nnz_cap.max(16);
    let f = |name, bytes| storage(dev, name, bytes);
    let kmax = super::stages::max_chunks(dev);
    let scan_cells = uniform(dev, "scan_cells", 16);
    write(
        dev,
        &scan_cells,
        &[ScanArgs {
            len: prm.ncells,
            add: 0,
            _a: 0,
            _b: 0,
        }],
    );
    let scan_rows = uniform(dev, "scan_rows", 16);
    write(
        dev,
        &scan_rows,
        &[ScanArgs {
            len: n as u32,
            add: 1,
            _a: 0,
            _b: 0,
        }],
    );
    Ok(Buffers {
        params: uniform(dev, "params", std::mem::size_of::<Params>() as u64),
        scan_cells,
        scan_rows,
        pos: f("pos", n64 * 32)?,
        pos_s: f("pos_s", n64 * 32)?,
        vel: f("vel", n64 * 16)?,
        ustar: f("ustar", n64 * 16)?,
        walls: f("walls", nb64 * 32)?,
        wall_acc: f("wall_acc", nb64 * 16)?,
        bsw: f("bsw", nb64 * 16)?,
        wet: f("wet", nb64 * 4)?,
        fsw: f("fsw", n64 * 64)?,
        cell_of: f("cell_of", n64 * 4)?,
        cell_start: f("cell_start", (nc + 1) * 4)?,
        cell_fill: f("cell_fill", (nc + 1) * 4)?,
        sorted: f("sorted", n64 * 4)?,
        row_start: f("row_start", (n64 + 1) * 4)?,
        cols: Chunked::new(dev, "cols", nnz_cap, kmax)?,
        vals: Chunked::new(dev, "vals", nnz_cap, kmax)?,
        nnz_cap,
        rhs: f("rhs", n64 * 4)?,
        press: f("press", n64 * 4)?,
        r: f("r", n64 * 4)?,
        rhat: f("rhat", n64 * 4)?,
        p: f("p", n64 * 4)?,
        v: f("v", n64 * 4)?,
        phat: f("phat", n64 * 4)?,
        shat: f("shat", n64 * 4)?,
        t: f("t", n64 * 4)?,
        d: f("d", n64 * 4)?,
        sc: f("sc", 64)?,
        part: f("part", 2 * NPART as u64 * 4)?,
        x64: if dev.shader_f64 {
            Some(f("x64", n64 * 8)?)
        } else {
            None
        },
        part64: if dev.shader_f64 {
            Some(f("part64", 2 * NPART as u64 * 8)?)
        } else {
            None
        },
        stats: f("stats", 32)?,
        snap_pos: f("snap_pos", n64 * 32)?,
        snap_vel: f("snap_vel", n64 * 16)?,
        snap_x64: if dev.shader_f64 {
            Some(f("snap_x64", n64 * 8)?)
        } else {
            None
        },
    })
}

/// Stored PPE entries for `n` particles at the lattice density 1/dp^d: (neighbours within the
/// search radius + the diagonal) per row, with a quarter of headroom for compressed regions.
pub(super) fn estimated_nnz(phys: &Physics, rad: f64, n: usize) -> usize {
    use std::f64::consts::PI;
    let q = rad / phys.dp;
    let per_row = if phys.dim2 {
        PI * q * q
    } else {
        4.0 / 3.0 * PI * q * q * q
    };
    ((per_row + 1.0) * 1.25 * n as f64).ceil() as usize
}

impl super::GpuIsph {
    /// Chunks the PPE's columns and values are split into (1: within the binding limit).
    pub fn ppe_chunks(&self) -> u32 {
        self.b.cols.chunks()
    }

    /// Stored PPE entries the columns and values have room for.
    pub fn ppe_capacity(&self) -> usize {
        self.b.nnz_cap
    }

    /// Replaces the PPE's arrays by ones with room for `cap` entries and recompiles the
    /// shaders for them, so that a test can make the neighbour stage outgrow the compiled
    /// chunk count (`build_neighbours`' recompile path).
    #[cfg(test)]
    pub(crate) fn shrink_ppe_capacity(&mut self, cap: usize) -> Result<(), GpuError> {
        let kmax = super::stages::max_chunks(&self.dev);
        self.b.cols = Chunked::new(&self.dev, "cols", cap, kmax)?;
        self.b.vals = Chunked::new(&self.dev, "vals", cap, kmax)?;
        self.b.nnz_cap = cap;
        self.st = super::stages::Stages::new(&self.dev, self.b.cols.chunks());
        self.amg = None;
        self.amg_module = None;
        Ok(())
    }

    /// Chunks the compiled shaders bind per split array.
    #[cfg(test)]
    pub(crate) fn compiled_chunks(&self) -> u32 {
        self.st.chunks
    }

    /// How the PPE's columns and values are stored, for Run.out: entries, chunks and the
    /// limits that decide them.
    pub fn ppe_storage_description(&self) -> String {
        let mib = |b: u64| b as f64 / 1048576.0;
        let k = self.ppe_chunks();
        format!(
            "room for {} entries ({:.1} MiB per array) in {k} chunk{} of up to {:.1} MiB \
             (binding limit {:.1} MiB; at most {} chunks within the adapter's {} storage \
             buffers per shader stage)",
            self.b.nnz_cap,
            mib(self.b.nnz_cap as u64 * 4),
            if k == 1 { "" } else { "s" },
            mib((1u64 << self.dev.chunk_shift()) * 4),
            mib(self.dev.max_binding()),
            super::stages::max_chunks(&self.dev),
            self.dev.report.max_storage_per_stage
        )
    }
}
