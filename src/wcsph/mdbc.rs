//! Modified dynamic boundary conditions, mDBC (English et al. 2022, "Modified dynamic boundary
//! conditions (mDBC) for general-purpose smoothed particle hydrodynamics (SPH): application to
//! tank sloshing, dam break and fish pass problems", Comp. Part. Mech. 9, 1–15), DualSPHysics's
//! `Boundary=2`; with `SlipMode=1` the wall particles keep the wall's velocity.
//!
//! Why: with DBC a wall particle's density grows only from its own continuity equation, so
//! the wall pushes back only once the fluid has compressed it: a still column settles onto its
//! floor, whose pressure ends 30 % above the hydrostatic one (`wcsph::tests`), and in flows the
//! fluid stands off the wall (English et al. report a gap of the order of h), so the wall the
//! fluid feels lies further in than the drawn one. mDBC instead gives each wall
//! particle the density the fluid has at the mirror point ("ghost node") of the particle across
//! the wall surface, extrapolated back to the particle with the density gradient there:
//!
//! ```text
//! x_g = x_b + 2 N_b              (N_b: from the particle to the wall surface)
//! [ ΣV W     ΣV W (x_j−x_g)ᵀ  ] [ρ_g ]   [Σ m W ]
//! [ ΣV ∇W    ΣV ∇W (x_j−x_g)ᵀ ] [∇ρ_g] = [Σ m ∇W]     (fluid j within the support of x_g)
//! ρ_b = ρ_g + ∇ρ_g·(x_b − x_g)
//! ```
//!
//! which is exact for a density linear in space, however little of the support holds fluid
//! (Liu & Liu 2006's first-order correction). Where the system is near singular
//! (|det| < 10⁻³, DualSPHysics's limit; the matrix is dimensionless) the Shepard mean
//! Σ m W / Σ V W is used; a ghost with no fluid gives ρ0. DualSPHysics runs the correction
//! before the force sweep of every Verlet step and of the Symplectic predictor
//! (`MDBCCorrector` off, its default), and so do we.
//!
//! Normals: a case from the real GenCase with `<normals>` carries N_b (`BoundNor`), which we
//! use as given. DualSPHysics aborts without them; we infer them instead from the wall lattice
//! ([`offsets`]), so a case drawn for DBC runs with mDBC unchanged. The walls of such cases are
//! often one layer thick, which leaves the support of near-wall fluid half empty: the WCSPH
//! mode then adds the same dummy layers behind the walls as ISPH does
//! ([`crate::sph::wall_layers`]), and they take part in mDBC like drawn wall particles.
//!
//! `SlipMode=2` (no-slip) and `3` (free slip) follow DualSPHysics 5.4's second mDBC variant
//! ("mDBC2"), which also sets the velocity the fluid's viscosity sees at a wall particle:
//!
//! ```text
//! submerged: Σ −V_j (x_g − x_j)·∇W > 0 (some fluid in the ghost's support), else the particle
//!            is off: ρ0, and mass 0 in the fluid's sweep
//! ρ_g:       Σ V W < 0.1: max(ρ0, Shepard); else the first-order ρ_g where |det A| ≥ 10⁻³ and
//!            dp²‖A‖∞‖A⁻¹‖∞ ≤ 50, else Shepard
//! p_b = c0² (ρ_g − ρ0) + ρ0 (g − a_w)·n (x_b − x_g)·n,   ρ_b = ρ0 + p_b / c0²
//! v_g = Σ V W v_j / Σ V W;   v_b = 2 v_w − v_g (no-slip) or v_g (free slip)
//! viscosity sees v_b − (v_b·n) n;  continuity sees v_w
//! ```
//!
//! The wall particles' own continuity (which only feeds the Symplectic half step before the
//! next correction) uses v_w, where DualSPHysics stores v_b in the particle.

use nalgebra::{Matrix3, Matrix4, Vector3, Vector4};

use crate::sph::grid::{dot, sub, CellGrid};
use crate::sph::kernel::Kernel;
use crate::sph::periodic::Periodic;
use crate::sph::state::Particles;
use crate::sph::wall_layers::WallLayers;

/// DualSPHysics's limit on |det A| for the first-order extrapolation.
const DETERMINANT_LIMIT: f64 = 1e-3;
/// mDBC2: below this Σ V W the ghost's support is too empty for the first-order density.
const MDBC2_MIN_KERNEL_SUM: f64 = 0.1;
/// mDBC2: the largest scaled condition number dp²‖A‖∞‖A⁻¹‖∞ for the first-order density.
const MDBC2_MAX_CONDITION: f64 = 50.0;

/// DualSPHysics's `SlipMode` of mDBC.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MdbcSlip {
    /// 1, "DBC vel=0": the wall particles keep the wall's velocity.
    Vel0,
    /// 2: the viscosity sees the tangential part of 2 v_w − v_g.
    NoSlip,
    /// 3: the viscosity sees the tangential part of v_g.
    FreeSlip,
}

impl MdbcSlip {
    /// From the case's `SlipMode` (1, 2, 3).
    pub fn from_param(slip_mode: u32) -> Option<MdbcSlip> {
        match slip_mode {
            1 => Some(MdbcSlip::Vel0),
            2 => Some(MdbcSlip::NoSlip),
            3 => Some(MdbcSlip::FreeSlip),
            _ => None,
        }
    }

    /// DualSPHysics's name in Run.out.
    pub fn name(self) -> &'static str {
        match self {
            MdbcSlip::Vel0 => "DBC vel=0",
            MdbcSlip::NoSlip => "No-slip",
            MdbcSlip::FreeSlip => "Free slip",
        }
    }
}

/// What no-slip and free-slip walls give the fluid's force sweep, per boundary particle.
#[derive(Clone, Debug, Default)]
pub struct WallVelocities {
    /// The velocity the viscosity sees (tangential to the wall).
    pub visc_vel: Vec<[f64; 3]>,
    /// False where the ghost node has no fluid: the particle is off (mass 0 in the sweep).
    pub on: Vec<bool>,
}

/// What the correction reads from the run.
pub struct GhostInputs<'a> {
    pub kernel: &'a Kernel,
    pub dim2: bool,
    pub dp: f64,
    pub pos: &'a [[f64; 3]],
    /// Velocities of every particle (a wall particle's is its wall's).
    pub vel: &'a [[f64; 3]],
    /// Unit normals of the boundary particles (`Particles::wall_normal`).
    pub normal: &'a [[f64; 3]],
    /// The neighbour-list grid: every particle within half a cell margin of `pos`.
    pub grid: &'a CellGrid,
    pub periodic: &'a Periodic,
    pub mass_fluid: f64,
    pub rho0: f64,
    pub cs0: f64,
    pub gravity: [f64; 3],
    /// Acceleration of every boundary particle (zero on fixed walls); mDBC2's pressure clone
    /// uses g − a_w.
    pub wall_acc: &'a [[f64; 3]],
}

/// The mDBC state of a run: each boundary particle's distance to the wall surface. The
/// direction is `Particles::wall_normal`, which the boundary motion turns with the body.
#[derive(Clone, Debug)]
pub struct Mdbc {
    /// |N_b| per boundary particle (case particles and dummies); 0: not corrected (deep in a
    /// thick wall, or nothing known), such a particle keeps its DBC density and, with mDBC2,
    /// the wall's velocity.
    dist: Vec<f64>,
    slip: MdbcSlip,
    /// mDBC2: the viscosity velocity keeps the wall's own normal velocity (our option).
    wall_normal: bool,
    /// mDBC2's wall velocities (empty with `Vel0`).
    walls: WallVelocities,
}

impl Mdbc {
    /// Takes the offsets N_b of every boundary particle (see [`offsets`]) and stores their
    /// directions in `p.wall_normal`, so that they turn with moving walls.
    pub fn new(offsets: &[[f64; 3]], p: &mut Particles, slip: MdbcSlip) -> Mdbc {
        let mut dist = vec![0.0; p.n_bound];
        for (b, n) in offsets.iter().enumerate().take(p.n_bound) {
            let d = dot(n, n).sqrt();
            if d > 0.0 {
                dist[b] = d;
                p.wall_normal[b] = [n[0] / d, n[1] / d, n[2] / d];
            } else {
                p.wall_normal[b] = [0.0; 3];
            }
        }
        let walls = if slip == MdbcSlip::Vel0 {
            WallVelocities::default()
        } else {
            WallVelocities {
                visc_vel: p.vel[..p.n_bound].to_vec(),
                on: vec![true; p.n_bound],
            }
        };
        Mdbc {
            dist,
            slip,
            wall_normal: false,
            walls,
        }
    }

    /// With `true`, mDBC2's viscosity velocity keeps the wall's own normal velocity
    /// (`WcsphOptions::mdbc2_wall_normal`).
    pub fn with_wall_normal(mut self, on: bool) -> Mdbc {
        self.wall_normal = on;
        self
    }

    /// Boundary particles that get a density from their ghost node.
    pub fn n_corrected(&self) -> usize {
        self.dist.iter().filter(|&&d| d > 0.0).count()
    }

    /// The wall velocities of the last correction; `None` with `SlipMode=1`.
    pub fn wall_velocities(&self) -> Option<&WallVelocities> {
        (self.slip != MdbcSlip::Vel0).then_some(&self.walls)
    }

    /// Replaces the density of every corrected boundary particle by its ghost node's value
    /// (and, with mDBC2, sets the wall velocities the fluid sees).
    pub fn correct(&mut self, inp: &GhostInputs<'_>, rho: &mut [f64]) {
        use rayon::prelude::*;
        let nb = self.dist.len();
        let (bound, fluid_rho) = rho.split_at_mut(nb);
        let fluid = FluidNear {
            grid: inp.grid,
            nb,
            pos: &inp.pos[nb..],
            vel: &inp.vel[nb..],
            rho: fluid_rho,
            periodic: inp.periodic,
        };
        let dist = &self.dist;
        let (slip, wall_normal) = (self.slip, self.wall_normal);
        // (ρ_b, viscosity velocity, on) per boundary particle.
        let out: Vec<Option<(f64, [f64; 3], bool)>> = (0..nb)
            .into_par_iter()
            .with_min_len(64)
            .map(|b| {
                let d = dist[b];
                if d == 0.0 {
                    return None;
                }
                let n = inp.normal[b];
                let xb = inp.pos[b];
                let dpos = [-2.0 * d * n[0], -2.0 * d * n[1], -2.0 * d * n[2]];
                let mut g = [xb[0] - dpos[0], xb[1] - dpos[1], xb[2] - dpos[2]];
                inp.periodic.wrap(&mut g);
                let sums = GhostSums::gather(inp.kernel, inp.dim2, &g, &fluid, inp.mass_fluid);
                Some(match slip {
                    MdbcSlip::Vel0 => (sums.extrapolated_density(&dpos, inp.rho0), [0.0; 3], true),
                    _ => mdbc2_wall(inp, &sums, b, &n, &dpos, slip, wall_normal),
                })
            })
            .collect();
        for (b, o) in out.into_iter().enumerate() {
            if let Some((r, v, on)) = o {
                bound[b] = r;
                if slip != MdbcSlip::Vel0 {
                    self.walls.visc_vel[b] = v;
                    self.walls.on[b] = on;
                }
            } else if slip != MdbcSlip::Vel0 {
                self.walls.visc_vel[b] = inp.vel[b];
            }
        }
    }
}

/// mDBC2's density, viscosity velocity and on/off state of boundary particle `b` (module doc).
fn mdbc2_wall(
    inp: &GhostInputs<'_>,
    sums: &GhostSums,
    b: usize,
    n: &[f64; 3],
    dpos: &[f64; 3],
    slip: MdbcSlip,
    wall_normal: bool,
) -> (f64, [f64; 3], bool) {
    let vw = inp.vel[b];
    let tangential = |v: [f64; 3]| {
        let vn = dot(&v, n);
        [v[0] - vn * n[0], v[1] - vn * n[1], v[2] - vn * n[2]]
    };
    if sums.submerged <= 0.0 {
        return (inp.rho0, tangential(vw), false);
    }
    let rho0 = inp.rho0;
    let shepard = sums.rhs[0] / sums.a[0][0];
    let rho_g = if sums.a[0][0] < MDBC2_MIN_KERNEL_SUM {
        shepard.max(rho0)
    } else {
        sums.first_order(inp.dp).map_or(shepard, |sol| sol[0])
    };
    let force = [
        inp.gravity[0] - inp.wall_acc[b][0],
        inp.gravity[1] - inp.wall_acc[b][1],
        inp.gravity[2] - inp.wall_acc[b][2],
    ];
    let c2 = inp.cs0 * inp.cs0;
    let p_b = c2 * (rho_g - rho0) + rho0 * dot(&force, n) * dot(dpos, n);
    let vg = sums.shepard_velocity(inp.dim2);
    let v_b = match slip {
        MdbcSlip::NoSlip => [
            2.0 * vw[0] - vg[0],
            2.0 * vw[1] - vg[1],
            2.0 * vw[2] - vg[2],
        ],
        _ => vg,
    };
    let mut seen = tangential(v_b);
    if wall_normal {
        let wn = dot(&vw, n);
        for c in 0..3 {
            seen[c] += wn * n[c];
        }
    }
    (rho0 + p_b / c2, seen, true)
}

/// The fluid particles around a point, from the run's cell grid (indices ≥ `nb`).
struct FluidNear<'a> {
    grid: &'a CellGrid,
    nb: usize,
    pos: &'a [[f64; 3]],
    vel: &'a [[f64; 3]],
    rho: &'a [f64],
    periodic: &'a Periodic,
}

impl FluidNear<'_> {
    /// Calls `f(x_p − x_j, v_j, ρ_j)` for the fluid around `p` (nearest images).
    fn for_each(&self, p: &[f64; 3], mut f: impl FnMut(&[f64; 3], &[f64; 3], f64)) {
        self.grid.for_each_near(p, |j| {
            if j >= self.nb {
                let k = j - self.nb;
                f(
                    &self.periodic.rij(p, &self.pos[k]),
                    &self.vel[k],
                    self.rho[k],
                );
            }
        });
    }
}

/// The kernel sums over the fluid around a ghost node (module doc): the matrix A and right-hand
/// side of the first-order system, Σ V W v, and mDBC2's submersion sum.
struct GhostSums {
    /// Rows/columns: 1, then the axes in use (x, z in 2-D; x, y, z in 3-D).
    a: [[f64; 4]; 4],
    rhs: [f64; 4],
    vel: [f64; 3],
    submerged: f64,
    dim2: bool,
}

impl GhostSums {
    fn axes(&self) -> &'static [usize] {
        if self.dim2 {
            &[0, 2]
        } else {
            &[0, 1, 2]
        }
    }

    fn gather(k: &Kernel, dim2: bool, g: &[f64; 3], fluid: &FluidNear<'_>, m: f64) -> GhostSums {
        let mut s = GhostSums {
            a: [[0.0; 4]; 4],
            rhs: [0.0; 4],
            vel: [0.0; 3],
            submerged: 0.0,
            dim2,
        };
        let axes = s.axes();
        let nd = axes.len() + 1;
        fluid.for_each(g, |rgj, vj, rhoj| {
            let r2 = dot(rgj, rgj);
            if r2 >= k.support2 {
                return;
            }
            let r = r2.sqrt();
            let w = k.w(r);
            // ∇_g W = F′(r) (x_g − x_j); both kernels' F′ is finite at r = 0.
            let fp = k.fp(r);
            let v = m / rhoj;
            let mut row = [0.0f64; 4]; // W, ∇W (axes)
            let mut col = [0.0f64; 4]; // 1, (x_j − x_g) (axes)
            row[0] = w;
            col[0] = 1.0;
            for (c, &ax) in axes.iter().enumerate() {
                row[c + 1] = fp * rgj[ax];
                col[c + 1] = -rgj[ax];
            }
            for ((rhs, a_row), &ri) in s.rhs.iter_mut().zip(&mut s.a).zip(&row).take(nd) {
                *rhs += m * ri;
                for (a, &cj) in a_row.iter_mut().zip(&col).take(nd) {
                    *a += v * ri * cj;
                }
            }
            for (sv, &c) in s.vel.iter_mut().zip(vj) {
                *sv += v * w * c;
            }
            s.submerged -= v * fp * r2;
        });
        s
    }

    /// The solution (ρ_g, ∇ρ_g) of the first-order system where |det A| ≥ 10⁻³ and, when
    /// `cond_dp` is given, dp²‖A‖∞‖A⁻¹‖∞ ≤ 50 (mDBC2's limit; the dp makes it dimensionless).
    fn solve(&self, cond_dp: Option<f64>) -> Option<Vec<f64>> {
        let (a, rhs) = (&self.a, &self.rhs);
        let cond_ok = |norm_a: f64, norm_inv: f64| {
            cond_dp.is_none_or(|dp| dp * dp * norm_a * norm_inv <= MDBC2_MAX_CONDITION)
        };
        if self.dim2 {
            let am = Matrix3::from_fn(|i, j| a[i][j]);
            if am.determinant().abs() < DETERMINANT_LIMIT {
                return None;
            }
            let inv = am.try_inverse()?;
            cond_ok(inf_norm(&am), inf_norm(&inv)).then(|| {
                (inv * Vector3::new(rhs[0], rhs[1], rhs[2]))
                    .as_slice()
                    .to_vec()
            })
        } else {
            let am = Matrix4::from_fn(|i, j| a[i][j]);
            if am.determinant().abs() < DETERMINANT_LIMIT {
                return None;
            }
            let inv = am.try_inverse()?;
            cond_ok(inf_norm(&am), inf_norm(&inv)).then(|| {
                (inv * Vector4::new(rhs[0], rhs[1], rhs[2], rhs[3]))
                    .as_slice()
                    .to_vec()
            })
        }
    }

    /// mDBC2's first-order solution (with its condition-number limit).
    fn first_order(&self, dp: f64) -> Option<Vec<f64>> {
        self.solve(Some(dp))
            .filter(|s| s.iter().all(|x| x.is_finite()))
    }

    /// `SlipMode=1`: ρ_g + ∇ρ_g·(x_b − x_g), the Shepard mean where the system is near
    /// singular, ρ0 without fluid.
    fn extrapolated_density(&self, dpos: &[f64; 3], rho0: f64) -> f64 {
        let solved = self.solve(None).map(|sol| {
            let mut r = sol[0];
            for (c, &ax) in self.axes().iter().enumerate() {
                r += sol[c + 1] * dpos[ax];
            }
            r
        });
        match solved {
            Some(r) if r.is_finite() => r,
            _ if self.a[0][0] > 0.0 => self.rhs[0] / self.a[0][0],
            _ => rho0,
        }
    }

    /// Σ V W v / Σ V W (no y component in 2-D).
    fn shepard_velocity(&self, dim2: bool) -> [f64; 3] {
        let s = self.a[0][0];
        if s <= 0.0 {
            return [0.0; 3];
        }
        [
            self.vel[0] / s,
            if dim2 { 0.0 } else { self.vel[1] / s },
            self.vel[2] / s,
        ]
    }
}

/// The largest absolute row sum.
fn inf_norm<const D: usize>(m: &nalgebra::SMatrix<f64, D, D>) -> f64 {
    m.row_iter()
        .map(|r| r.iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// The offset N_b from every boundary particle of `p` (case particles, then the dummies of
/// `layers`) to the wall surface. A case particle's surface point is its own `BoundNor` end
/// where the case has a non-zero one; otherwise, for a wall particle next to the wet region
/// (unit normal n from the wall completion), the face of its dp cell that n points through,
/// x + (dp/2) n / max|n_i| (flat walls dp/2, convex corners (dp/2, dp/2): GenCase's normals
/// of a wall drawn on the physical lines put the surface dp/2 in front of the particles).
/// Dummies and deeper case particles take the surface point of the nearest wall particle
/// that has one (on a flat wall, the one straight in front: the dummy's parent in the wall
/// completion need not be), and an offset longer than the kernel support is dropped (0): GenCase's `distanceh`
/// default, 2h, is the Wendland support, and such a particle sees no fluid anyway.
pub fn offsets(
    p: &Particles,
    layers: &WallLayers,
    case_normals: Option<&[[f64; 3]]>,
    dp: f64,
    support: f64,
    dim2: bool,
) -> Vec<[f64; 3]> {
    let ncb = p.n_case_bound;
    let surface = |i: usize| -> Option<[f64; 3]> {
        let r = p.pos[i];
        if let Some(c) = case_normals
            .and_then(|c| c.get(i))
            .filter(|c| dot(c, c) > 0.0)
        {
            return Some([r[0] + c[0], r[1] + c[1], r[2] + c[2]]);
        }
        let n = layers.normals.get(i)?;
        let m = n.iter().fold(0.0f64, |a, c| a.max(c.abs()));
        (m > 0.0).then(|| {
            let s = 0.5 * dp / m;
            [r[0] + s * n[0], r[1] + s * n[1], r[2] + s * n[2]]
        })
    };
    let faces: Vec<Option<[f64; 3]>> = (0..ncb).map(surface).collect();
    let face_idx: Vec<usize> = (0..ncb).filter(|&i| faces[i].is_some()).collect();
    let face_pos: Vec<[f64; 3]> = face_idx.iter().map(|&i| p.pos[i]).collect();
    let grid = CellGrid::build(&face_pos, support, dim2);
    let mut out = vec![[0.0; 3]; p.n_bound];
    for (b, o) in out.iter_mut().enumerate() {
        let r = p.pos[b];
        let own = if b < ncb { faces[b] } else { None };
        let s = own.or_else(|| {
            let mut best: Option<(f64, usize)> = None;
            grid.for_each_near(&r, |k| {
                let d = sub(&face_pos[k], &r);
                let d2 = dot(&d, &d);
                if best.is_none_or(|(b2, _)| d2 < b2) {
                    best = Some((d2, face_idx[k]));
                }
            });
            best.and_then(|(_, w)| faces[w])
        });
        if let Some(s) = s {
            let v = sub(&s, &r);
            if dot(&v, &v) <= support * support {
                *o = v;
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::Case;
    use crate::sph::kernel::KernelKind;
    use crate::sph::wall_layers;

    /// Fluid on the dp lattice above z = 0 with a density linear in space: the first-order
    /// extrapolation is exact for a linear field whenever m_j = V_j ρ_j (which holds, V_j being
    /// m/ρ_j), so a wall particle at depth dp/2 or 3dp/2 must get the field's own value to
    /// round-off, although its ghost's support is cut by the surface. A ghost with no fluid
    /// gives ρ0.
    fn linear_field(dim2: bool) {
        let dp = 0.01;
        let h = std::f64::consts::SQRT_2 * dp;
        let k = Kernel::new(KernelKind::Wendland, h, if dim2 { 2 } else { 3 });
        let m = 1000.0 * if dim2 { dp * dp } else { dp * dp * dp };
        let rho = |r: &[f64; 3]| 1000.0 * (1.0 + 0.3 * r[0] + 0.1 * r[1] - 0.5 * r[2]);
        let ny = if dim2 { 0 } else { 6 };
        let mut pos = Vec::new();
        for i in -6i32..=6 {
            for j in -ny..=ny {
                for l in 0..6 {
                    pos.push([i as f64 * dp, j as f64 * dp, (l as f64 + 0.5) * dp]);
                }
            }
        }
        let rho_j: Vec<f64> = pos.iter().map(rho).collect();
        let vel = vec![[0.0; 3]; pos.len()];
        let grid = CellGrid::build(&pos, k.support, dim2);
        let fluid = FluidNear {
            grid: &grid,
            nb: 0,
            pos: &pos,
            vel: &vel,
            rho: &rho_j,
            periodic: &Periodic::none(),
        };
        let density = |g: &[f64; 3], xb: &[f64; 3]| {
            let dpos = sub(xb, g);
            GhostSums::gather(&k, dim2, g, &fluid, m).extrapolated_density(&dpos, 1000.0)
        };
        for d in [0.5 * dp, 1.5 * dp] {
            let xb = [0.3 * dp, 0.0, -d];
            let g = [0.3 * dp, 0.0, d];
            let got = density(&g, &xb);
            let want = rho(&xb);
            assert!(
                (got - want).abs() < 1e-9 * want,
                "dim2 {dim2} depth {d}: {got} against {want}"
            );
        }
        let far = [10.0, 0.0, 10.0];
        assert_eq!(density(&far, &far), 1000.0);
    }

    /// mDBC2 at one wall particle under a uniform fluid (ρ0, no gravity, the wall moving into
    /// the fluid along its normal at 0.5 m/s and the fluid with it, plus 0.2 m/s along the
    /// wall): the density is ρ0; the no-slip velocity the viscosity sees is the tangential part
    /// of 2 v_w − v_g, (−0.2, 0, 0), with nothing along the normal (DualSPHysics 5.4); our
    /// option keeps the wall's own normal velocity, (−0.2, 0, 0.5); free slip sees the fluid's
    /// tangential velocity. A wall particle whose ghost sees no fluid is off, at ρ0 with its
    /// own tangential velocity.
    #[test]
    fn mdbc2_wall_velocities_and_off_particles() {
        let dp = 0.01;
        let h = std::f64::consts::SQRT_2 * dp;
        let k = Kernel::new(KernelKind::Wendland, h, 2);
        let rho0 = 1000.0;
        let m = rho0 * dp * dp;
        // Two wall particles (one under the fluid, one far away), then the fluid.
        let mut pos = vec![[0.3 * dp, 0.0, -0.5 * dp], [10.0, 0.0, 10.0]];
        let mut vel = vec![[0.0, 0.0, 0.5], [0.0, 0.0, 0.5]];
        for i in -6i32..=6 {
            for l in 0..6 {
                pos.push([i as f64 * dp, 0.0, (l as f64 + 0.5) * dp]);
                vel.push([0.2, 0.0, 0.5]);
            }
        }
        let normal = vec![[0.0, 0.0, 1.0]; 2];
        let grid = CellGrid::build(&pos, k.support + 0.2 * dp, true);
        let wall_acc = vec![[0.0; 3]; 2];
        let inp = GhostInputs {
            kernel: &k,
            dim2: true,
            dp,
            pos: &pos,
            vel: &vel,
            normal: &normal,
            grid: &grid,
            periodic: &Periodic::none(),
            mass_fluid: m,
            rho0,
            cs0: 10.0,
            gravity: [0.0; 3],
            wall_acc: &wall_acc,
        };
        let run = |slip: MdbcSlip, wall_normal: bool| {
            let mut md = Mdbc {
                dist: vec![0.5 * dp, 0.5 * dp],
                slip,
                wall_normal,
                walls: WallVelocities {
                    visc_vel: vel[..2].to_vec(),
                    on: vec![true; 2],
                },
            };
            let mut rho = vec![rho0; pos.len()];
            rho[0] = 0.0;
            md.correct(&inp, &mut rho);
            (rho[0], rho[1], md.walls)
        };
        let close = |a: [f64; 3], b: [f64; 3]| (0..3).all(|c| (a[c] - b[c]).abs() < 1e-9);
        let (r0, r1, w) = run(MdbcSlip::NoSlip, false);
        assert!((r0 - rho0).abs() < 1e-9 * rho0, "density {r0}");
        assert!(
            close(w.visc_vel[0], [-0.2, 0.0, 0.0]),
            "{:?}",
            w.visc_vel[0]
        );
        assert!(w.on[0] && !w.on[1], "on/off {:?}", w.on);
        assert_eq!(r1, rho0);
        assert!(close(w.visc_vel[1], [0.0; 3]), "{:?}", w.visc_vel[1]);
        let (_, _, w) = run(MdbcSlip::NoSlip, true);
        assert!(
            close(w.visc_vel[0], [-0.2, 0.0, 0.5]),
            "{:?}",
            w.visc_vel[0]
        );
        let (_, _, w) = run(MdbcSlip::FreeSlip, false);
        assert!(close(w.visc_vel[0], [0.2, 0.0, 0.0]), "{:?}", w.visc_vel[0]);
    }

    #[test]
    fn ghost_extrapolation_is_exact_for_a_linear_density_2d() {
        linear_field(true);
    }

    #[test]
    fn ghost_extrapolation_is_exact_for_a_linear_density_3d() {
        linear_field(false);
    }

    /// A 2-D tank drawn with one wall layer (x = 0..1 m, floor z = 0, dp 0.1), completed with
    /// dummies: the floor's particles point dp/2 up to the surface, the dummy one row below
    /// 3dp/2, the corner (dp/2, dp/2); no offset exceeds the support; a case normal replaces
    /// the inferred one and the dummy straight behind follows it.
    #[test]
    fn offsets_reach_the_surface_dp_over_2_in_front_of_the_wall() {
        let dp = 0.1;
        let (pos, nb) = crate::sph::lattice::tank(true, 1.0, 0.5, 1.0, 0.3, false, dp);
        let mut case = Case::from_particles("tank", true, pos, nb, dp, 1.3 * dp);
        let support = 2.6 * dp;
        let layers = wall_layers::generate(&case.pos, nb, dp, support, true);
        let p = Particles::from_case(&case, &layers);
        let off = offsets(&p, &layers, None, dp, support, true);
        let find = |x: f64, z: f64| {
            (0..p.n_bound)
                .find(|&i| (p.pos[i][0] - x).abs() < 1e-9 && (p.pos[i][2] - z).abs() < 1e-9)
                .unwrap_or_else(|| panic!("no boundary particle at ({x}, {z})"))
        };
        let close = |a: [f64; 3], b: [f64; 3]| (0..3).all(|c| (a[c] - b[c]).abs() < 1e-12);
        let floor = find(0.5, 0.0);
        assert!(close(off[floor], [0.0, 0.0, 0.5 * dp]), "{:?}", off[floor]);
        let below = find(0.5, -dp);
        assert!(
            below >= p.n_case_bound,
            "the row below the floor is a dummy"
        );
        assert!(close(off[below], [0.0, 0.0, 1.5 * dp]), "{:?}", off[below]);
        let corner = find(0.0, 0.0);
        assert!(
            close(off[corner], [0.5 * dp, 0.0, 0.5 * dp]),
            "{:?}",
            off[corner]
        );
        assert!(off.iter().all(|o| dot(o, o) <= support * support + 1e-15));
        assert!(off.iter().filter(|o| dot(o, o) > 0.0).count() > nb);
        let mut nor = vec![[0.0; 3]; nb];
        nor[floor] = [0.0, 0.0, 0.4 * dp];
        case.bound_normals = Some(nor.clone());
        let off = offsets(&p, &layers, Some(&nor), dp, support, true);
        assert!(close(off[floor], [0.0, 0.0, 0.4 * dp]), "{:?}", off[floor]);
        assert!(close(off[below], [0.0, 0.0, 1.4 * dp]), "{:?}", off[below]);
    }
}
