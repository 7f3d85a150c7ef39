//! Symplectic position-Verlet time stepping as DualSPHysics does it (Leimkuhler, Reich & Skeel
//! 1996; Domínguez et al. 2022, Comp. Part. Mech. 9, sec. 2.4):
//!
//! ```text
//! predictor:  r^{n+½} = r^n + ½Δt v^n,  v^{n+½} = v^n + ½Δt F^n,  ρ^{n+½} = ρ^n + ½Δt R^n
//! corrector:  v^{n+1} = v^n + Δt F^{n+½},  r^{n+1} = r^n + ½Δt (v^n + v^{n+1}),
//!             ρ^{n+1} = ρ^n (2 − ε)/(2 + ε),  ε = −(R^{n+½}/ρ^{n+½}) Δt
//! ```
//!
//! F includes gravity. DBC boundary particles only update their density, bounded below by ρ0.

use rayon::prelude::*;

/// The level n saved by the predictor.
#[derive(Clone, Debug, Default)]
pub struct SymplecticState {
    pub pos_pre: Vec<[f64; 3]>,
    pub vel_pre: Vec<[f64; 3]>,
    pub rho_pre: Vec<f64>,
}

impl SymplecticState {
    #[allow(clippy::too_many_arguments)]
    pub fn predictor(
        &mut self,
        nb: usize,
        dt: f64,
        gravity: [f64; 3],
        rho0: f64,
        pos: &mut [[f64; 3]],
        vel: &mut [[f64; 3]],
        rho: &mut [f64],
        ace: &[[f64; 3]],
        ar: &[f64],
    ) {
        self.pos_pre.clear();
        self.pos_pre.extend_from_slice(pos);
        self.vel_pre.clear();
        self.vel_pre.extend_from_slice(vel);
        self.rho_pre.clear();
        self.rho_pre.extend_from_slice(rho);
        let h = 0.5 * dt;
        pos.par_iter_mut()
            .zip(vel.par_iter_mut())
            .zip(rho.par_iter_mut())
            .enumerate()
            .for_each(|(i, ((r, v), d))| {
                let d_new = *d + h * ar[i];
                if i < nb {
                    *d = d_new.max(rho0);
                    return;
                }
                *d = d_new;
                for a in 0..3 {
                    r[a] += h * v[a];
                    v[a] += h * (ace[i][a] + gravity[a]);
                }
            });
    }

    #[allow(clippy::too_many_arguments)]
    pub fn corrector(
        &mut self,
        nb: usize,
        dt: f64,
        gravity: [f64; 3],
        rho0: f64,
        pos: &mut [[f64; 3]],
        vel: &mut [[f64; 3]],
        rho: &mut [f64],
        ace: &[[f64; 3]],
        ar: &[f64],
    ) {
        let (pp, vp, dp) = (&self.pos_pre, &self.vel_pre, &self.rho_pre);
        pos.par_iter_mut()
            .zip(vel.par_iter_mut())
            .zip(rho.par_iter_mut())
            .enumerate()
            .for_each(|(i, ((r, v), d))| {
                let eps = -(ar[i] / *d) * dt;
                let d_new = dp[i] * (2.0 - eps) / (2.0 + eps);
                if i < nb {
                    *d = d_new.max(rho0);
                    return;
                }
                *d = d_new;
                for a in 0..3 {
                    v[a] = vp[i][a] + dt * (ace[i][a] + gravity[a]);
                    r[a] = pp[i][a] + 0.5 * dt * (vp[i][a] + v[a]);
                }
            });
    }
}
