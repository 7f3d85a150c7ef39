//! Ace and Vor of PartVTK: one SPH interaction of each selected particle with its neighbours,
//! Wendland kernel, artificial viscosity, Part_Head's gravity.
//!
//! Formulas and arithmetic were derived from the real tool's output (fixture rows 2, 3 and 16,
//! bit-exact on every value):
//! * pairs within `2h`, excluding boundary–boundary pairs; kernel gradient factor
//!   `fac = bwen·(1 − q/2)³` with `bwen = −2.7852/h⁴` (2-D) or `−2.08891/h⁵` (3-D), DualSPHysics's
//!   Wendland constants;
//! * `ace_a = Σ −m_b·(p_a + p_b)/(ρ_a ρ_b)·fac·r_ab − Σ Π_ab·fac·r_ab (+ g for fluid)`, where the
//!   pressures are the EOS values *before* rounding to float, and the artificial viscosity is
//!   DualSPHysics's `Π = −α c0 μ / ρ̄ · m_b` with `μ = 2h·(r·v)/(r² + (0.1h)²)` (PartVTK uses twice
//!   the solver's `h` here) for approaching pairs only; `α` is scaled by ViscoBoundFactor when
//!   the neighbour is a boundary particle;
//! * `vor_a = Σ (m_b/ρ_a)·(v_a − v_b) × fac·r_ab`;
//! * everything in double, summed over neighbours in file order, rounded to float at the end.

use crate::post::partvtk::fields::PartCtx;
use std::collections::HashMap;

/// Acceleration and vorticity of the selected particles.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Forces {
    /// Acceleration.
    pub ace: Vec<[f32; 3]>,
    /// Vorticity.
    pub vor: Vec<[f32; 3]>,
}

/// Uniform grid of cell size `2h` over the particle positions.
struct Grid {
    cell: f64,
    cells: HashMap<(i64, i64, i64), Vec<usize>>,
}

impl Grid {
    fn new(pos: &[[f64; 3]], cell: f64) -> Self {
        let mut cells: HashMap<(i64, i64, i64), Vec<usize>> = HashMap::new();
        for (i, p) in pos.iter().enumerate() {
            cells.entry(Self::key(p, cell)).or_default().push(i);
        }
        Self { cell, cells }
    }

    fn key(p: &[f64; 3], cell: f64) -> (i64, i64, i64) {
        let c = |x: f64| (x / cell).floor().clamp(-1e15, 1e15) as i64;
        (c(p[0]), c(p[1]), c(p[2]))
    }

    /// Candidate neighbours of `p` (the 27 surrounding cells), in file order.
    fn around(&self, p: &[f64; 3]) -> Vec<usize> {
        let (x, y, z) = Self::key(p, self.cell);
        let mut v = Vec::new();
        for dz in -1..=1 {
            for dy in -1..=1 {
                for dx in -1..=1 {
                    if let Some(c) = self.cells.get(&(x + dx, y + dy, z + dz)) {
                        v.extend_from_slice(c);
                    }
                }
            }
        }
        v.sort_unstable();
        v
    }
}

/// Computes Ace and Vor for the particles `idx`.
pub fn compute(ctx: &PartCtx<'_>, idx: &[usize]) -> Forces {
    let c = ctx.consts;
    let part = ctx.part;
    let pos: Vec<[f64; 3]> = ctx.pos.iter().map(|p| p.map(f64::from)).collect();
    let vel: Vec<[f64; 3]> = part.f32x3("Vel").iter().map(|v| v.map(f64::from)).collect();
    let rho: Vec<f64> = part.f32s("Rhop").iter().map(|&r| f64::from(r)).collect();
    let press: Vec<f64> = match part.array("Press") {
        Some(a) => (0..a.len()).map(|i| a.get_f64(i)[0]).collect(),
        None => rho
            .iter()
            .map(|&r| c.b * ((r / c.rhop0).powf(c.gamma) - 1.0))
            .collect(),
    };
    let mass: Vec<f64> = crate::post::derived::mass(part, c, &ctx.types)
        .iter()
        .map(|&m| f64::from(m))
        .collect();
    let n = pos
        .len()
        .min(vel.len())
        .min(rho.len())
        .min(press.len())
        .min(mass.len())
        .min(ctx.types.len());
    let h = c.h;
    let mut out = Forces {
        ace: Vec::with_capacity(idx.len()),
        vor: Vec::with_capacity(idx.len()),
    };
    if n == 0 || h.is_nan() || h <= 0.0 {
        out.ace = vec![[0.0; 3]; idx.len()];
        out.vor = vec![[0.0; 3]; idx.len()];
        return out;
    }
    let bwen = if c.data2d {
        -2.7852 / h.powi(4)
    } else {
        -2.08891 / h.powi(5)
    };
    let ks2 = 4.0 * h * h;
    let eta2 = (0.1 * h) * (0.1 * h);
    let cs0 = (c.b * c.gamma / c.rhop0).sqrt();
    let visco = f64::from(c.visco_value);
    let visco_bound = visco * f64::from(c.visco_bound_factor);
    let grav = c.gravity.map(f64::from);
    let grid = Grid::new(&pos[..n], 2.0 * h);
    for &a in idx {
        if a >= n {
            out.ace.push([0.0; 3]);
            out.vor.push([0.0; 3]);
            continue;
        }
        let fluid_a = ctx.types[a] == 3;
        let (pa, va, ra) = (pos[a], vel[a], rho[a]);
        let mut ace = [0.0f64; 3];
        let mut vor = [0.0f64; 3];
        for b in grid.around(&pa) {
            let fluid_b = ctx.types[b] == 3;
            if b == a || (!fluid_a && !fluid_b) {
                continue;
            }
            let dr = [pa[0] - pos[b][0], pa[1] - pos[b][1], pa[2] - pos[b][2]];
            let rr2 = dr[0] * dr[0] + dr[1] * dr[1] + dr[2] * dr[2];
            if rr2 > ks2 || rr2 < 1e-18 {
                continue;
            }
            let qq = rr2.sqrt() / h;
            let w1 = 1.0 - 0.5 * qq;
            let fac = bwen * w1 * w1 * w1;
            let fr = [fac * dr[0], fac * dr[1], fac * dr[2]];
            let prs = (press[a] + press[b]) / (ra * rho[b]);
            let p_vpm = -prs * mass[b];
            for k in 0..3 {
                ace[k] += p_vpm * fr[k];
            }
            let dv = [va[0] - vel[b][0], va[1] - vel[b][1], va[2] - vel[b][2]];
            let dot = dr[0] * dv[0] + dr[1] * dv[1] + dr[2] * dv[2];
            if dot < 0.0 {
                let amubar = 2.0 * h * dot / (rr2 + eta2);
                let robar = (ra + rho[b]) * 0.5;
                let vis = if fluid_b { visco } else { visco_bound };
                let pi_visc = (-vis * cs0 * amubar / robar) * mass[b];
                for k in 0..3 {
                    ace[k] -= pi_visc * fr[k];
                }
            }
            let cr = [
                dv[1] * fr[2] - dv[2] * fr[1],
                dv[2] * fr[0] - dv[0] * fr[2],
                dv[0] * fr[1] - dv[1] * fr[0],
            ];
            let vol = mass[b] / ra;
            for k in 0..3 {
                vor[k] += vol * cr[k];
            }
        }
        if fluid_a {
            for k in 0..3 {
                ace[k] += grav[k];
            }
        }
        out.ace.push(ace.map(|x| x as f32));
        out.vor.push(vor.map(|x| x as f32));
    }
    out
}
