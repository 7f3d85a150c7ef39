//! Copies of the device state back to the host: [`super::GpuIsph::download`] for output and
//! the stage-result read-backs the parity tests compare against [`crate::isph::CpuIsph`].

use crate::isph::adami_boundary::BoundarySweep;
use crate::isph::correction::Sym3;
use crate::isph::step::FluidSweep;
use crate::linalg::CsrMatrix;
use crate::sph::grid::NeighbourList;
use crate::sph::state::Particles;

use super::buffers::{FluidOut, GPos};
use super::ppe::HostCsr;
use super::{GpuIsph, ResidualMode};
use crate::gpu::device::GpuError;
use crate::gpu::kernels::read;

impl GpuIsph {
    /// Copies positions (f64 from cell + offset), velocities and pressures back into `p`
    /// (resized to the current particle set).
    pub fn download(&mut self, p: &mut Particles) -> Result<(), GpuError> {
        let n = self.len();
        let gp: Vec<GPos> = read(&self.dev, &self.b.pos, n)?;
        let v: Vec<[f32; 4]> = read(&self.dev, &self.b.vel, n)?;
        *p = self.host.clone();
        p.pos = gp.iter().map(|g| self.pos_of(g)).collect();
        p.vel = v
            .iter()
            .map(|u| [u[0] as f64, u[1] as f64, u[2] as f64])
            .collect();
        p.press = self.read_press64()?;
        Ok(())
    }

    /// The current f64 pressures (device x, or the host copy).
    pub(super) fn read_press64(&self) -> Result<Vec<f64>, GpuError> {
        match (&self.b.x64, self.residual_mode) {
            (Some(x), ResidualMode::Device) => read(&self.dev, x, self.len()),
            _ => Ok(self.x_host.clone()),
        }
    }

    pub(super) fn read_ppe_raw(&self) -> Result<HostCsr, GpuError> {
        let n = self.len();
        Ok(HostCsr {
            row_start: read(&self.dev, &self.b.row_start, n + 1)?,
            cols: self.b.cols.read(&self.dev, self.nnz)?,
            vals: self.b.vals.read(&self.dev, self.nnz)?,
            rhs: read(&self.dev, &self.b.rhs, n)?,
        })
    }

    // ---- Read-backs of the stage results, for the parity checks against CpuIsph. ----

    /// r* (f64 from cell + offset).
    pub fn read_pos_star(&self) -> Result<Vec<[f64; 3]>, GpuError> {
        let gp: Vec<GPos> = read(&self.dev, &self.b.pos_s, self.len())?;
        Ok(gp.iter().map(|g| self.pos_of(g)).collect())
    }

    /// The neighbour lists (the PPE rows without their diagonal).
    pub fn read_neighbours(&self) -> Result<NeighbourList, GpuError> {
        let m = self.read_ppe_raw()?;
        let n = self.len();
        let mut start = Vec::with_capacity(n + 1);
        let mut idx = Vec::with_capacity(m.cols.len());
        start.push(0u32);
        for i in 0..n {
            let (a, b) = (m.row_start[i] as usize, m.row_start[i + 1] as usize);
            idx.extend_from_slice(&m.cols[a..b - 1]);
            start.push(idx.len() as u32);
        }
        Ok(NeighbourList { start, idx })
    }

    pub fn read_boundary_sweep(&self) -> Result<BoundarySweep, GpuError> {
        let nb = self.n_bound();
        let w: Vec<[f32; 4]> = read(&self.dev, &self.b.bsw, nb)?;
        let wet: Vec<u32> = read(&self.dev, &self.b.wet, nb)?;
        Ok(BoundarySweep {
            active: wet.iter().map(|&v| v != 0).collect(),
            shepard: w.iter().map(|v| v[3] as f64).collect(),
            vel: w
                .iter()
                .map(|v| [v[0] as f64, v[1] as f64, v[2] as f64])
                .collect(),
        })
    }

    pub fn read_fluid_sweep(&self) -> Result<FluidSweep, GpuError> {
        let f: Vec<FluidOut> = read(&self.dev, &self.b.fsw, self.len())?;
        let v3 = |a: &[f32; 4]| [a[0] as f64, a[1] as f64, a[2] as f64];
        Ok(FluidSweep {
            div_pos: f.iter().map(|o| o.l1[2] as f64).collect(),
            lmat: f
                .iter()
                .map(|o| -> Sym3 {
                    [o.l0[0], o.l0[1], o.l0[2], o.l0[3], o.l1[0], o.l1[1]].map(|x| x as f64)
                })
                .collect(),
            corrected: f.iter().map(|o| o.sg[3] as u32 & 1 != 0).collect(),
            a_visc: f.iter().map(|o| v3(&o.av)).collect(),
            grad_sum: f.iter().map(|o| v3(&o.sg)).collect(),
            tau: f.iter().map(|o| o.l1[3] as f64).collect(),
            scanned_surface: f.iter().map(|o| o.av[3] != 0.0).collect(),
            truncated: f.iter().map(|o| o.sg[3] as u32 & 2 != 0).collect(),
        })
    }

    pub fn read_u_star(&self) -> Result<Vec<[f64; 3]>, GpuError> {
        let v: Vec<[f32; 4]> = read(&self.dev, &self.b.ustar, self.len())?;
        Ok(v.iter()
            .map(|u| [u[0] as f64, u[1] as f64, u[2] as f64])
            .collect())
    }

    /// The assembled PPE with its explicit zeros dropped (as the CPU stores it) and the RHS.
    pub fn read_ppe(&self) -> Result<(CsrMatrix, Vec<f64>), GpuError> {
        let m = self.read_ppe_raw()?;
        let n = self.len();
        let mut rp = vec![0usize];
        let (mut ci, mut vs) = (Vec::new(), Vec::new());
        for i in 0..n {
            let (a, b) = (m.row_start[i] as usize, m.row_start[i + 1] as usize);
            let mut row: Vec<(u32, f64)> = (a..b)
                .filter(|&k| m.vals[k] != 0.0 || m.cols[k] as usize == i)
                .map(|k| (m.cols[k], m.vals[k] as f64))
                .collect();
            row.sort_by_key(|e| e.0);
            for (c, v) in row {
                ci.push(c);
                vs.push(v);
            }
            rp.push(ci.len());
        }
        let a = CsrMatrix::from_csr_parts(n, n, rp, ci, vs)
            .map_err(|e| GpuError::Readback(e.to_string()))?;
        Ok((a, m.rhs.iter().map(|&v| v as f64).collect()))
    }

    /// Pressures after the solve (f64 refinement iterate, wall rule applied).
    pub fn read_pressure(&self) -> Result<Vec<f64>, GpuError> {
        self.read_press64()
    }

    /// Position divergence of the last fluid sweep (the `Div` output variable).
    pub fn read_div_pos(&self) -> Result<Vec<f64>, GpuError> {
        Ok(self.read_fluid_sweep()?.div_pos)
    }
}
