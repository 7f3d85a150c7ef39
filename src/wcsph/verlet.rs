//! Verlet time stepping as DualSPHysics does it (Verlet 1967; Domínguez et al. 2022, Comp.
//! Part. Mech. 9, sec. 2.4):
//!
//! ```text
//! r^{n+1} = r^n + Δt v^n + ½ Δt² F^n
//! v^{n+1} = v^{n−1} + 2Δt F^n,       ρ^{n+1} = ρ^{n−1} + 2Δt R^n
//! ```
//!
//! and, every `VerletSteps` steps, an Euler step that recouples the two chains:
//! `v^{n+1} = v^n + Δt F^n`, `ρ^{n+1} = ρ^n + Δt R^n` (positions as above). F includes gravity.
//! DBC boundary particles only update their density, bounded below by ρ0 so that walls never
//! attract fluid (DualSPHysics does the same).

use rayon::prelude::*;

/// The n−1 level and the step counter.
#[derive(Clone, Debug, Default)]
pub struct VerletState {
    pub vel_m1: Vec<[f64; 3]>,
    pub rho_m1: Vec<f64>,
    pub counter: u32,
    pub steps: u32,
}

impl VerletState {
    pub fn new(vel: &[[f64; 3]], rho: &[f64], steps: u32) -> VerletState {
        VerletState {
            vel_m1: vel.to_vec(),
            rho_m1: rho.to_vec(),
            counter: 0,
            steps: steps.max(1),
        }
    }

    /// Advances the state by `dt`; `ace` excludes gravity. The n−1 level becomes the old n.
    #[allow(clippy::too_many_arguments)]
    pub fn advance(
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
        self.counter += 1;
        let euler = self.counter >= self.steps;
        if euler {
            self.counter = 0;
        }
        let dt2 = if euler { dt } else { 2.0 * dt };
        let half_dt2 = 0.5 * dt * dt;
        pos.par_iter_mut()
            .zip(vel.par_iter_mut())
            .zip(rho.par_iter_mut())
            .zip(self.vel_m1.par_iter_mut())
            .zip(self.rho_m1.par_iter_mut())
            .enumerate()
            .for_each(|(i, ((((r, v), d), vm1), dm1))| {
                let (v_old, d_old) = (*v, *d);
                let d_src = if euler { d_old } else { *dm1 };
                let d_new = d_src + dt2 * ar[i];
                if i < nb {
                    *d = d_new.max(rho0);
                } else {
                    let v_src = if euler { v_old } else { *vm1 };
                    for a in 0..3 {
                        let f = ace[i][a] + gravity[a];
                        r[a] += v_old[a] * dt + f * half_dt2;
                        v[a] = v_src[a] + f * dt2;
                    }
                    *d = d_new;
                }
                *vm1 = v_old;
                *dm1 = d_old;
            });
    }

    /// Keeps the particles whose `keep` flag is set (after exclusions).
    pub fn retain(&mut self, keep: &[bool]) {
        super::step::retain_by(&mut self.vel_m1, keep);
        super::step::retain_by(&mut self.rho_m1, keep);
    }
}
