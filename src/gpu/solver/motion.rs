//! Boundary motion on the GPU: the CPU's motion stage, run on the host, and the force on each
//! moving body from the device state.
//!
//! Why on the host and not in a shader: the motion is a handful of rigid transforms per step
//! evaluated in closed form from the initial positions (JMotion semantics, `crate::motion`), in
//! f64. Calling the very same [`MovingBoundary::advance`] the CPU calls keeps the two backends
//! one algorithm by construction — a shader would need a second, f32 implementation of every
//! movement type, and its positions would drift from the CPU's by f32 rounding of the
//! transform. The cost is an upload of the moving particles' span of the boundary arrays
//! (32 + 16 + 32 + 16 bytes per particle) each step, a few kB for the shipped cases, against a
//! step that moves megabytes; the cell-relative positions are built in f64 on the host
//! ([`GpuIsph::to_gpos`]), which renormalises them to their new cell.

use crate::isph::BlockForce;
use crate::motion::boundary::WallKinematics;
use crate::motion::MovingBoundary;

use super::super::device::GpuError;
use super::super::kernels::{dispatch, groups, read, storage, Bindable};
use super::{GPos, GpuIsph};

/// The moving blocks of a GPU run.
pub(super) struct GpuMotion {
    mb: MovingBoundary,
    /// First and one-past-last index of the moving particles: the span re-uploaded each step
    /// (fixed walls inside it are re-sent unchanged).
    span: (usize, usize),
    /// Wall acceleration per boundary particle (the Adami wall rows use g − a_w).
    acc: Vec<[f64; 3]>,
    /// The output of `forces.wgsl`: per wall particle the pressure and viscous sums and the
    /// geometric sum of the pressure level (three vec4).
    out: Option<wgpu::Buffer>,
}

impl GpuIsph {
    /// Gives the solver the case's moving blocks (`CpuIsph::motion`, `None`: nothing moves).
    pub fn set_motion(&mut self, motion: Option<MovingBoundary>) {
        self.motion = motion.map(|mb| {
            let lo = mb.particle_indices().min().unwrap_or(0);
            let hi = mb.particle_indices().max().map_or(0, |i| i + 1);
            GpuMotion {
                mb,
                span: (lo, hi),
                acc: vec![[0.0; 3]; self.n_bound()],
                out: None,
            }
        });
    }

    /// Stage 0 (CpuIsph::move_boundaries): the moving particles, their normals, wall
    /// velocities Δr/Δt and accelerations to t + Δt, on the host copy and then on the device.
    pub(super) fn move_boundaries(&mut self, dt: f64) {
        let f = |v: &[f64; 3]| [v[0] as f32, v[1] as f32, v[2] as f32, 0.0];
        let Some(gm) = self.motion.as_mut() else {
            return;
        };
        gm.mb.advance(
            self.time,
            self.time + dt,
            &mut self.host,
            WallKinematics {
                vel: Some(&mut self.wall_vel),
                acc: Some(&mut gm.acc),
            },
        );
        let (lo, hi) = gm.span;
        let acc: Vec<[f32; 4]> = gm.acc[lo..hi].iter().map(f).collect();
        let h = &self.host;
        let gp: Vec<GPos> = (lo..hi).map(|i| self.to_gpos(&h.pos[i])).collect();
        let vel: Vec<[f32; 4]> = (lo..hi).map(|i| f(&h.vel[i])).collect();
        let walls: Vec<[[f32; 4]; 2]> = (lo..hi)
            .map(|i| [f(&self.wall_vel[i]), f(&h.wall_normal[i])])
            .collect();
        let q = &self.dev.queue;
        let b = &self.b;
        let at = |bytes: usize| (lo * bytes) as u64;
        if hi > lo {
            q.write_buffer(&b.pos, at(32), bytemuck::cast_slice(&gp));
            q.write_buffer(&b.vel, at(16), bytemuck::cast_slice(&vel));
            q.write_buffer(&b.walls, at(32), bytemuck::cast_slice(&walls));
            q.write_buffer(&b.wall_acc, at(16), bytemuck::cast_slice(&acc));
        }
        // As on the CPU: moving walls set the speed scale of the explosion guard.
        let n3 = |v: &[f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        let wmax = self.wall_vel.iter().map(n3).fold(0.0, f64::max);
        self.ref_speed = self.ref_speed.max(wmax);
    }

    /// CpuIsph::block_forces from the device state after the solve: one f32 sum per wall
    /// particle over its fluid neighbours (the same pairs as the CPU's sum over fluid
    /// particles), then per body in f64 on the host.
    pub(super) fn block_forces(&mut self) -> Result<Vec<BlockForce>, GpuError> {
        let nb = self.n_bound();
        let Some(gm) = self.motion.as_mut() else {
            return Ok(Vec::new());
        };
        if gm.out.is_none() {
            gm.out = Some(storage(&self.dev, "forces", nb as u64 * 48)?);
        }
        let Some(gm) = self.motion.as_ref() else {
            return Ok(Vec::new());
        };
        let out = gm.out.as_ref().expect("allocated above");
        let b = &self.b;
        let mut enc = self.encoder();
        let bufs: [&dyn Bindable; 9] = [
            &b.params,
            &b.pos_s,
            &b.vel,
            &b.bsw,
            &b.press,
            &b.row_start,
            &b.cols,
            out,
            &b.fsw,
        ];
        dispatch(
            &self.dev,
            &mut enc,
            &self.st.forces,
            "main",
            &bufs,
            groups(nb as u32),
        );
        self.submit(enc);
        let f: Vec<[[f32; 4]; 3]> = read(&self.dev, out, nb)?;
        let nref = gm.mb.motion().n_refs();
        // As CpuIsph::block_forces: in a pinned (enclosed) step each body's pressures
        // count from the mean over its wet particles, so the force does not move with the
        // pressure level the enclosed PPE leaves free.
        let level = if self.enc.pinned {
            gm.mb
                .mean_wet_pressure(|j| (f[j][1][3] > 0.0).then(|| f[j][0][3] as f64))
        } else {
            vec![0.0; nref]
        };
        let mut sums: Vec<BlockForce> = (0..nref as u32)
            .map(|reference| BlockForce {
                reference,
                pressure: [0.0; 3],
                viscous: [0.0; 3],
            })
            .collect();
        for j in gm.mb.particle_indices() {
            let Some(r) = gm.mb.reference_of(j) else {
                continue;
            };
            let Some(s) = sums.get_mut(r as usize) else {
                continue;
            };
            let [fp, fv, g] = &f[j];
            let lv = level[r as usize];
            for (a, (p, v)) in s.pressure.iter_mut().zip(&mut s.viscous).enumerate() {
                *p += fp[a] as f64 - 2.0 * lv * g[a] as f64;
                *v += fv[a] as f64;
            }
        }
        Ok(sums)
    }
}
