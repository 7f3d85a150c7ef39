//! Physics checks of the WCSPH mode on coarse 2-D cases laid out as GenCase does (walls of one
//! layer drawn over the fluid box, hydrostatic initial density, B from hswl with coefsound 20).

use std::path::PathBuf;

use crate::case::{Case, Viscosity};

use super::cases::gencase_tank_2d;
use super::setup::options_for;
use super::step::CpuWcsph;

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

/// Largest x of fluid with z < 0.03 m (the `front_max` definition of the fixture, 3 dp at
/// dp = 0.01), or z < 3 dp at coarser spacings: the DBC gap (≈ h) alone lifts the first row
/// to about 0.03 m at dp = 0.02.
pub fn front(s: &CpuWcsph) -> f64 {
    let zmax = 0.03f64.max(3.0 * s.phys.dp);
    (s.p.n_bound..s.p.len())
        .filter(|&i| s.p.pos[i][2] < zmax)
        .map(|i| s.p.pos[i][0])
        .fold(f64::NEG_INFINITY, f64::max)
}

fn solver(case: &Case) -> CpuWcsph {
    CpuWcsph::from_case(case, options_for(case)).expect("supported case")
}

/// Still water in a closed tank (0.5 m × 0.5 m deep, dp = 0.02) for 1 s, from the GenCase
/// hydrostatic start: the time-averaged bulk pressure must be ρ0 g (depth) and the water still.
///
/// Tolerances: GenCase starts DBC walls at ρ0 under a hydrostatic fluid, so the column settles
/// onto the floor and rings in its acoustic modes (p' ~ ρ0 c0 |v|, c0 = 20 √(gH): a residual
/// speed of 1e-3 √(gH) is already 2 % of ρ0 g H), which α = 0.02 damps slowly. We therefore
/// compare the pressure averaged over t ∈ [0.5, 1] s (> 10 acoustic periods 4H/c0): measured
/// L2 error 0.67 % of ρ0 g H with both integrators; required < 2 %. The instantaneous speed
/// is a ringing snapshot (measured 1.6–1.7 % of √(gH), required < 5 %); the mean surface
/// moves −0.07 dp (DBC gap), required within dp/4.
#[test]
fn hydrostatic_column_settles_to_rho0_g_depth() {
    hydrostatic_column(1, 1);
}

/// The same with the Symplectic integrator (`StepAlgorithm=2`).
#[test]
fn hydrostatic_column_settles_with_symplectic() {
    hydrostatic_column(2, 1);
}

/// The same with mDBC walls (`Boundary=2`) and both integrators. mDBC starts the walls at
/// the fluid's extrapolated density, so the column does not settle: the floor's wall
/// particles must carry the hydrostatic pressure at their own depth, ρ0 g (H + dp/2)
/// (measured +1.4 % with both integrators, required within 3 %; DBC: +30 %), the speed stay
/// below 1 % of √(gH) (measured 0.21–0.24 %; DBC 1.6–1.7 %) and the surface within dp/20
/// (measured −0.002 dp; DBC −0.07 dp).
#[test]
fn hydrostatic_column_settles_with_mdbc() {
    hydrostatic_column(1, 2);
    hydrostatic_column(2, 2);
}

/// The same with the no-slip mDBC (`SlipMode=2`, DualSPHysics 5.4's variant), whose wall
/// density is the ghost's pressure plus the hydrostatic step ρ0 (g − a_w)·n (x_b − x_g)·n cloned
/// to the particle: the same bounds as SlipMode 1 (the floor carries ρ0 g (H + dp/2) within
/// 3 %), which a clone with the wrong sign (2 ρ0 g dp off at the floor) fails.
#[test]
fn hydrostatic_column_settles_with_mdbc_no_slip() {
    hydrostatic_column_slip(2, 2, 2);
}

fn hydrostatic_column(step_algorithm: u32, boundary: u32) {
    hydrostatic_column_slip(step_algorithm, boundary, 1);
}

fn hydrostatic_column_slip(step_algorithm: u32, boundary: u32, slip: u32) {
    let (w, depth, dp) = (0.5, 0.5, 0.02);
    let mut case = gencase_tank_2d(w, w, depth, 0.6, dp);
    case.params.step_algorithm = step_algorithm;
    case.params.boundary = boundary;
    case.params.slip_mode = slip;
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
    // The floor's wall particles away from the corners, and their mean pressure.
    let floor: Vec<usize> = (0..s.p.n_case_bound)
        .filter(|&i| s.p.pos[i][2].abs() < 1e-9 && s.p.pos[i][0] > 0.1 && s.p.pos[i][0] < w - 0.1)
        .collect();
    let mut floor_p = 0.0;
    while s.time < 1.0 {
        let dt = s.next_dt();
        s.step(dt).expect("step");
        if s.time > 0.5 {
            for k in 0..n_fl {
                p_avg[k] += dt * s.p.press[nb + k];
                z_avg[k] += dt * s.p.pos[nb + k][2];
            }
            floor_p += dt * floor.iter().map(|&i| s.p.press[i]).sum::<f64>() / floor.len() as f64;
            t_avg += dt;
        }
    }
    let floor_p = floor_p / t_avg;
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
    let z_low = (0..n_fl)
        .map(|k| z_avg[k] / t_avg)
        .filter(|z| *z < 1.5 * dp)
        .fold((0.0, 0usize), |a, z| (a.0 + z, a.1 + 1));
    eprintln!(
        "floor wall pressure {floor_p:.1} Pa (hydrostatic at the floor particles {:.1}), first fluid row at z = {:.4} dp",
        1000.0 * g * zs,
        z_low.0 / z_low.1.max(1) as f64 / dp
    );
    eprintln!(
        "hydrostatic (StepAlgorithm {step_algorithm}, Boundary {boundary}, SlipMode {slip}): L2 = {l2:.4e} of rho0 g H, umax/sqrt(gH) = {:.3e}, top drift/dp = {:+.3}, volume change {:+.3e}",
        umax / vref,
        (mean_top - depth) / dp,
        vol / vol0 - 1.0
    );
    assert_eq!(s.p.n_fluid(), n0, "no particle may leave a still tank");
    assert!(l2 < 0.02, "pressure L2 error {l2}");
    assert!(
        (mean_top - depth).abs() < 0.5 * dp,
        "surface drift {mean_top}"
    );
    assert!(umax < 0.05 * vref, "spurious speed {umax}");
    if boundary == 2 {
        let exact = 1000.0 * g * zs;
        assert!(
            (floor_p / exact - 1.0).abs() < 0.03,
            "mDBC floor pressure {floor_p} against {exact}"
        );
        assert!(umax < 0.01 * vref, "mDBC spurious speed {umax}");
        assert!(
            (mean_top - depth).abs() < 0.05 * dp,
            "mDBC surface drift {mean_top}"
        );
    }
}

/// Allowed |front − DualSPHysics| (see the dam-break test).
const TOL_FRONT_M: f64 = 0.04;

fn interp(tab: &[(f64, f64)], t: f64) -> f64 {
    match tab.iter().position(|r| r.0 >= t) {
        Some(0) => tab[0].1,
        Some(k) => {
            let (a, b) = (tab[k - 1], tab[k]);
            a.1 + (b.1 - a.1) * (t - a.0) / (b.0 - a.0)
        }
        None => tab.last().map(|r| r.1).unwrap_or(f64::NAN),
    }
}

/// The 2-D dam break (CaseDambreakVal2D geometry and parameters, GenCase-like at dp = 0.02)
/// against the real DualSPHysics 5.4 front at dp = 0.01, up to t = 0.4 s (front at 2.36 m),
/// and mass conservation on the way (no exclusion before the impact, fluid volume Σ m/ρ within
/// 0.5 %: weak compressibility allows ~0.1 % at c0 = 20 √(gH)).
///
/// Tolerance basis: our own WCSPH run at dp = 0.02 differs from our run at dp = 0.01 (real
/// GenCase input, which itself matches DualSPHysics to ≤ 4.8 mm up to t = 0.4 s and ≤ 7.5 mm
/// up to 0.75 s) by up to 0.028 m in this window (measured with
/// tools/validate_wcsph_dambreak.sh with and without `--dp 0.02`; the coarse front lags). The
/// check allows 1.5 × that resolution spread, 0.04 m (2 dp).
#[test]
fn dambreak_2d_front_follows_dualsphysics() {
    let reference = dsph_front();
    let case = super::cases::dambreak_val2d(0.02);
    let mut s = solver(&case);
    let nb = s.p.n_bound;
    let n0 = s.p.n_fluid();
    let vol = |s: &CpuWcsph| -> f64 { s.rho[nb..].iter().map(|r| s.phys.mass_fluid / r).sum() };
    let vol0 = vol(&s);
    let mut next = 0.05;
    let mut worst = 0.0f64;
    while s.time < 0.4 {
        let dt = s.next_dt();
        s.step(dt).expect("step");
        if s.time >= next {
            let f = front(&s);
            let r = interp(&reference, s.time);
            eprintln!(
                "t {:.4} front {f:.4} dsph {r:.4} diff {:+.4}",
                s.time,
                f - r
            );
            worst = worst.max((f - r).abs());
            next += 0.05;
        }
    }
    let dv = vol(&s) / vol0 - 1.0;
    eprintln!("max |front - dsph| = {worst:.4} m, volume change {dv:+.3e}");
    assert_eq!(
        s.p.n_fluid(),
        n0,
        "no fluid may be excluded before the impact"
    );
    assert!(dv.abs() < 5e-3, "fluid volume changed by {dv}");
    assert!(
        worst < TOL_FRONT_M,
        "front differs from DualSPHysics by {worst} m"
    );
}

/// Every density-diffusion variant and the laminar viscosity run the early dam break (dp =
/// 0.04, 0.1 s) without exclusions, with the front moving out of the column.
#[test]
fn ddt_variants_and_laminar_viscosity_run() {
    for (ddt, visco) in [
        (0, Viscosity::Artificial { alpha: 0.02 }),
        (1, Viscosity::Artificial { alpha: 0.02 }),
        (3, Viscosity::Artificial { alpha: 0.02 }),
        (2, Viscosity::Laminar { nu: 1e-6 }),
    ] {
        let mut case = super::cases::dambreak_val2d(0.04);
        case.params.density_dt = ddt;
        case.params.viscosity = visco;
        let mut s = solver(&case);
        let n0 = s.p.n_fluid();
        while s.time < 0.1 {
            let dt = s.next_dt();
            s.step(dt).expect("step");
        }
        let f = front(&s);
        eprintln!("DensityDT {ddt} {visco:?}: front {f:.4} at t {:.3}", s.time);
        assert_eq!(s.p.n_fluid(), n0);
        assert!(f > 1.03 && f < 1.3, "front {f}");
    }
}

/// DualSPHysics's shifting (Shifting=2, ShiftCoef −2, ShiftTFS 1.5, its recommended 2-D
/// values) acts on the early dam break without changing its physics: the front stays within one
/// dp (0.04 m) of the unshifted run at t = 0.3 s — shifts are capped at 0.1 dp per step and
/// vanish at the surface — no particle is lost, and the particles did move (the shift is on).
#[test]
fn dualsphysics_shifting_runs_the_dam_break() {
    let run = |shifting: u32| {
        let mut case = super::cases::dambreak_val2d(0.04);
        case.params.shifting = shifting;
        case.params.shift_coef = -2.0;
        case.params.shift_tfs = 1.5;
        let mut s = solver(&case);
        let n0 = s.p.n_fluid();
        while s.time < 0.3 {
            let dt = s.next_dt();
            s.step(dt).expect("step");
        }
        assert_eq!(s.p.n_fluid(), n0, "Shifting={shifting}: fluid lost");
        s
    };
    let (plain, shifted) = (run(0), run(2));
    let (f0, f1) = (front(&plain), front(&shifted));
    let nb = plain.p.n_bound;
    let moved = (nb..plain.p.len())
        .map(|i| {
            let d = crate::sph::grid::sub(&plain.p.pos[i], &shifted.p.pos[i]);
            crate::sph::grid::dot(&d, &d).sqrt()
        })
        .fold(0.0, f64::max);
    eprintln!("front {f0:.4} unshifted, {f1:.4} shifted; max position difference {moved:.2e} m");
    assert!((f1 - f0).abs() < 0.04, "front moved by {}", f1 - f0);
    assert!(moved > 1e-6, "shifting changed nothing");
}

/// Bad input is refused with a message, not a panic.
#[test]
fn unsupported_cases_are_refused() {
    for (boundary, slip) in [(2, 0), (2, 4), (3, 1)] {
        let mut case = super::cases::dambreak_val2d(0.1);
        case.params.boundary = boundary;
        case.params.slip_mode = slip;
        let e = CpuWcsph::from_case(&case, options_for(&case))
            .err()
            .unwrap_or_else(|| panic!("Boundary={boundary} SlipMode={slip} was accepted"));
        assert!(e.contains("SlipMode=") || e.contains("Boundary="), "{e}");
    }
    let mut case = super::cases::dambreak_val2d(0.1);
    case.b = 0.0;
    assert!(CpuWcsph::from_case(&case, options_for(&case)).is_err());
    let mut case = super::cases::dambreak_val2d(0.1);
    case.rhop.pop();
    assert!(CpuWcsph::from_case(&case, options_for(&case)).is_err());
    let case = super::cases::dambreak_val2d(0.1);
    let mut s = solver(&case);
    assert!(s.step(f64::NAN).is_err());
    let log = super::setup::log_lines(&case, &options_for(&case)).join("\n");
    assert!(
        log.contains("DensityDiffusion=\"Fourtakas et al 2019 (inner)\""),
        "{log}"
    );
    assert!(log.contains("VerletSteps=40"), "{log}");
}

/// A doubly periodic unit square of fluid (20² particles, no walls, no gravity) holding the
/// shear wave u_x = U sin 2πz. On the lattice the sums are translation-invariant, so through
/// periodic faces every particle must see the same field: dρ/dt = 0 (the pairs at ±Δx cancel
/// only if the ones across the x faces are found), and a_x / sin 2πz one value for all (the
/// rows next to the z faces would lose a third of their Laplacian otherwise), close to the
/// continuum −ν (2π)² (SPH's Laplacian of a mode with k h = 0.41 on the lattice, h = 1.3 dp:
/// measured −4.9 %, bound 8 %). A uniform flow
/// then carries the particles through the faces for a few dp: none is excluded, all stay in
/// the box, and density and velocity stay uniform.
#[test]
fn periodic_faces_see_the_field_across_and_wrap_the_particles() {
    let (n, dp, nu) = (20usize, 0.05, 0.01);
    let mut pos = Vec::new();
    for k in 0..n {
        for i in 0..n {
            pos.push([i as f64 * dp, 0.0, k as f64 * dp]);
        }
    }
    let mut case = Case::from_particles("PeriodicShear", true, pos, 0, dp, 1.3 * dp);
    case.gravity = [0.0; 3];
    case.params.viscosity = Viscosity::Laminar { nu };
    case.params.density_dt = 0;
    case.params.periodic = crate::case::PeriodicKeys {
        axis: [true, false, true],
        cross: [[0.0; 3]; 3],
    };
    case.map_pos_min = [-0.5 * dp, 0.0, -0.5 * dp];
    case.map_pos_max = [1.0 - 0.5 * dp, 0.0, 1.0 - 0.5 * dp];
    let k2 = (2.0 * std::f64::consts::PI).powi(2);
    case.vel = case
        .pos
        .iter()
        .map(|r| [(2.0 * std::f64::consts::PI * r[2]).sin() as f32, 0.0, 0.0])
        .collect();
    let s = solver(&case);
    let (ace, ar) = s.forces();
    let ar_max = ar.iter().fold(0.0f64, |m, a| m.max(a.abs()));
    assert!(ar_max < 1e-9, "dρ/dt of a divergence-free shear: {ar_max}");
    let ratios: Vec<f64> = (0..s.p.len())
        .filter(|&i| s.p.vel[i][0].abs() > 0.3)
        .map(|i| ace[i][0] / s.p.vel[i][0])
        .collect();
    let (lo, hi) = ratios
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &r| {
            (a.min(r), b.max(r))
        });
    // The velocities are the case's f32: 1e-5 is their rounding, a missed neighbour row is 30 %.
    assert!(
        (hi - lo).abs() < 1e-5 * lo.abs(),
        "a_x/u_x from {lo} to {hi}"
    );
    let want = -nu * k2;
    eprintln!(
        "shear wave: a_x/u_x {lo:.5} against −ν k² {want:.5} ({:+.1} %)",
        100.0 * (lo / want - 1.0)
    );
    assert!(
        (lo / want - 1.0).abs() < 0.08,
        "a_x/u_x {lo} against {want}"
    );
    assert!(
        ace.iter().all(|a| a[2].abs() < 1e-9),
        "no pressure gradient"
    );

    case.vel = vec![[0.7, 0.0, 0.3]; case.pos.len()];
    let mut s = solver(&case);
    for _ in 0..50 {
        let rep = s.step(2e-3).expect("step");
        assert!(rep.excluded.is_empty(), "a particle left the periodic box");
    }
    assert_eq!(s.p.n_fluid(), n * n);
    for (r, v) in s.p.pos.iter().zip(&s.p.vel) {
        for a in [0, 2] {
            assert!(
                r[a] >= case.map_pos_min[a] && r[a] < case.map_pos_max[a],
                "{r:?}"
            );
        }
        assert!(
            (v[0] - 0.7).abs() < 1e-7 && (v[2] - 0.3).abs() < 1e-7,
            "{v:?}"
        );
    }
    let moved = s.p.pos[0][0];
    assert!(
        (moved - 0.07).abs() < 1e-7,
        "particle 0 at {:?}",
        s.p.pos[0]
    );
    assert!(s.density().iter().all(|&d| (d - 1000.0).abs() < 1e-6));
}
