//! Physics checks of the WCSPH mode on coarse 2-D cases laid out as GenCase does (walls of one
//! layer drawn over the fluid box, hydrostatic initial density, B from hswl with coefsound 20).

use std::path::PathBuf;

use crate::case::{BlockKind, Case, MkBlock, RunParameters, Viscosity};

use super::setup::options_for;
use super::step::CpuWcsph;

/// A GenCase-like 2-D tank `w` × `wall_h` holding a fluid box `col_w` × `depth` at the left
/// wall, on a dp lattice in the x–z plane, with DualSPHysics's constants (coefh 1, h =
/// sqrt(2) dp, coefsound 20, γ 7) and the CaseDambreakVal2D parameters (Verlet 40, Wendland,
/// artificial α 0.02, Fourtakas DDT 0.1, CFL 0.2).
pub fn gencase_tank_2d(w: f64, col_w: f64, depth: f64, wall_h: f64, dp: f64) -> Case {
    let nx = (w / dp).round() as i64;
    let nc = (col_w / dp).round() as i64;
    let nz = (wall_h / dp).round() as i64;
    let nd = (depth / dp).round() as i64;
    let mut pos = Vec::new();
    for i in 0..=nx {
        for k in 0..=nz {
            if k == 0 || i == 0 || i == nx {
                pos.push([i as f64 * dp, 0.0, k as f64 * dp]);
            }
        }
    }
    let nb = pos.len();
    for i in 1..=nc.min(nx - 1) {
        for k in 1..=nd {
            pos.push([i as f64 * dp, 0.0, k as f64 * dp]);
        }
    }
    let np = pos.len();
    let rhop0 = 1000.0;
    let g = 9.81;
    let gamma = 7.0;
    let hswl = (nd - 1) as f64 * dp;
    let cs0 = 20.0 * (g * hswl).sqrt();
    let b = cs0 * cs0 * rhop0 / gamma;
    let ztop = nd as f64 * dp;
    let rhop: Vec<f32> = (0..np)
        .map(|i| {
            if i < nb {
                rhop0 as f32
            } else {
                (rhop0 * (1.0 + rhop0 * g * (ztop - pos[i][2]) / b).powf(1.0 / gamma)) as f32
            }
        })
        .collect();
    let mass = rhop0 * dp * dp;
    let h = std::f64::consts::SQRT_2 * dp;
    Case {
        name: "WcsphTank2D".into(),
        data2d: true,
        data2d_posy: 0.0,
        gravity: [0.0, 0.0, -g],
        rhop0,
        dp,
        h,
        b,
        gamma,
        cfl: 0.2,
        massbound: mass,
        massfluid: mass,
        blocks: vec![
            MkBlock {
                kind: BlockKind::Fixed,
                mktype: 0,
                mk: 10,
                begin: 0,
                count: nb as u32,
                refmotion: None,
            },
            MkBlock {
                kind: BlockKind::Fluid,
                mktype: 0,
                mk: 1,
                begin: nb as u32,
                count: (np - nb) as u32,
                refmotion: None,
            },
        ],
        params: RunParameters {
            viscosity: Viscosity::Artificial { alpha: 0.02 },
            density_dt: 2,
            density_dt_value: 0.1,
            step_algorithm: 1,
            verlet_steps: 40,
            ..Default::default()
        },
        idp: (0..np as u32).collect(),
        pos,
        vel: vec![[0.0; 3]; np],
        rhop,
        case_pos_min: [0.0, 0.0, 0.0],
        case_pos_max: [w, 0.0, wall_h],
        map_pos_min: [-0.05 * h, 0.0, -0.05 * h],
        map_pos_max: [w + 0.05 * h, 0.0, 1.5 * wall_h],
    }
}

fn shared(rel: &str) -> PathBuf {
    std::env::var("ISPH_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|_| PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared")))
        .join(rel)
}

/// `front_max` of DualSPHysics 5.4 (dp = 0.01) against time, from `dsph_front.csv`.
pub fn dsph_front() -> Vec<(f64, f64)> {
    let path = shared("fixtures/dsph54_dambreak2d/dsph_front.csv");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path:?}: {e}"));
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("part"))
        .filter_map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            Some((c.get(1)?.parse().ok()?, c.get(3)?.parse().ok()?))
        })
        .collect()
}

/// Largest x of fluid with z < 0.03 m (the `front_max` definition of the fixture).
pub fn front(s: &CpuWcsph) -> f64 {
    (s.p.n_bound..s.p.len())
        .filter(|&i| s.p.pos[i][2] < 0.03)
        .map(|i| s.p.pos[i][0])
        .fold(f64::NEG_INFINITY, f64::max)
}

fn solver(case: &Case) -> CpuWcsph {
    CpuWcsph::from_case(case, options_for(case)).expect("supported case")
}

/// Still water in a closed tank (0.5 m × 0.5 m deep, dp = 0.02) for 1 s, from the GenCase
/// hydrostatic start: the bulk pressure must stay hydrostatic and the water still.
///
/// Tolerances: WCSPH pressure carries acoustic noise of order ρ0 c0 |v|; with c0 = 20 √(gH) a
/// spurious speed of 1e-3 √(gH) already gives 2 % of ρ0 g H, and DBC walls add a repulsive
/// gap of about h at the floor (Crespo et al. 2007; English et al. 2022), which shifts the
/// column up by a fraction of dp. We require the bulk L2 error below 3 % of ρ0 g H (measured
/// ≈ see the eprintln), the mean free-surface drift below dp/2 and the speed below 2 % of √(gH).
#[test]
fn hydrostatic_column_settles_to_rho0_g_depth() {
    let (w, depth, dp) = (0.5, 0.5, 0.02);
    let case = gencase_tank_2d(w, w, depth, 0.6, dp);
    let mut s = solver(&case);
    let nb = s.p.n_bound;
    let n0 = s.p.n_fluid();
    let vol0: f64 = s.rho[nb..].iter().map(|r| s.phys.mass_fluid / r).sum();
    let g = 9.81;
    let vref = (g * depth).sqrt();
    // DBC walls start at ρ0 (as GenCase writes them) under a hydrostatic fluid, so the column
    // drops onto the floor by a fraction of dp and rings in its acoustic modes (period
    // 4H/c0 ≈ 0.045 s here), which artificial viscosity damps slowly. The check is on the
    // pressure averaged over the last 0.5 s (> 10 periods) and on the final position.
    let n_fl = s.p.len() - nb;
    let mut p_avg = vec![0.0; n_fl];
    let mut z_avg = vec![0.0; n_fl];
    let mut t_avg = 0.0;
    while s.time < 1.0 {
        let dt = s.next_dt();
        s.step(dt).expect("step");
        if s.time > 0.5 {
            for k in 0..n_fl {
                p_avg[k] += dt * s.p.press[nb + k];
                z_avg[k] += dt * s.p.pos[nb + k][2];
            }
            t_avg += dt;
        }
    }
    // Surface: the mean height of the top particle of each column plus dp/2.
    let zs = depth + 0.5 * dp;
    let (mut e2, mut n) = (0.0, 0usize);
    let mut bias = 0.0;
    let mut umax = 0.0f64;
    let mut ztop = std::collections::BTreeMap::new();
    for k in 0..n_fl {
        let i = nb + k;
        let r = s.p.pos[i];
        let u = s.p.vel[i];
        umax = umax.max((u[0] * u[0] + u[2] * u[2]).sqrt());
        let col = (r[0] / dp).round() as i64;
        let e = ztop.entry(col).or_insert(f64::NEG_INFINITY);
        *e = f64::max(*e, r[2]);
        let (p, z) = (p_avg[k] / t_avg, z_avg[k] / t_avg);
        if z > 3.0 * dp && z < depth - 3.0 * dp {
            let exact = 1000.0 * g * (zs - z);
            e2 += (p - exact).powi(2);
            bias += p - exact;
            n += 1;
        }
    }
    let l2 = (e2 / n as f64).sqrt() / (1000.0 * g * depth);
    let bias = bias / n as f64 / (1000.0 * g * depth);
    eprintln!("bias {bias:+.4e}");
    if std::env::var("WCSPH_PROFILE").is_ok() {
        let mut col: Vec<(f64, f64)> = (0..n_fl)
            .filter(|&k| (s.p.pos[nb + k][0] - 0.25).abs() < 0.6 * dp)
            .map(|k| (z_avg[k] / t_avg, p_avg[k] / t_avg))
            .collect();
        col.sort_by(|a, b| a.0.total_cmp(&b.0));
        for (z, p) in col {
            eprintln!("  z {z:.4} p {p:9.1} exact {:9.1}", 1000.0 * g * (zs - z));
        }
    }
    let mean_top = ztop.values().sum::<f64>() / ztop.len() as f64;
    let vol: f64 = s.rho[nb..].iter().map(|r| s.phys.mass_fluid / r).sum();
    eprintln!(
        "hydrostatic: L2 = {l2:.4e} of rho0 g H, umax/sqrt(gH) = {:.3e}, top drift/dp = {:+.3}, volume change {:+.3e}",
        umax / vref,
        (mean_top - depth) / dp,
        vol / vol0 - 1.0
    );
    assert_eq!(s.p.n_fluid(), n0, "no particle may leave a still tank");
    assert!(l2 < 0.03, "pressure L2 error {l2}");
    assert!(
        (mean_top - depth).abs() < 0.5 * dp,
        "surface drift {mean_top}"
    );
    assert!(umax < 0.02 * vref, "spurious speed {umax}");
}
