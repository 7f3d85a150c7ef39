//! Physics checks of the CPU step on small synthetic cases (the DualSPHysics-case versions,
//! through gencase, live in tests/).

use crate::case::{Case, Viscosity};

use super::options::IsphOptions;
use super::step::CpuIsph;

/// A 2-D tank of width `w` drawn like a DualSPHysics DBC case (one wall layer: floor and side
/// walls up to `wall_h`), filled with water to depth `depth`, on a dp lattice (x–z plane).
pub fn tank_2d(w: f64, depth: f64, wall_h: f64, dp: f64) -> Case {
    dambreak_2d(
        w,
        w,
        depth,
        wall_h,
        dp,
        1.3,
        Viscosity::Laminar { nu: 1e-6 },
    )
}

/// Like [`tank_2d`], with the water column only `col_w` wide (a dam break when < `w`).
pub fn dambreak_2d(
    w: f64,
    col_w: f64,
    depth: f64,
    wall_h: f64,
    dp: f64,
    coefh: f64,
    viscosity: Viscosity,
) -> Case {
    let (pos, nb) = crate::sph::lattice::tank(true, w, wall_h, col_w, depth, false, dp);
    let mut c = Case::from_particles("Tank2D", true, pos, nb, dp, coefh * dp);
    c.b = 400.0 * 9.81 * depth * c.rhop0 / 7.0;
    c.params.viscosity = viscosity;
    c.case_pos_min = [0.0, 0.0, 0.0];
    c.case_pos_max = [w, 0.0, wall_h];
    c.map_pos_min = [-1.0, -1.0, -1.0];
    c.map_pos_max = [w + 1.0, 1.0, 2.0 * wall_h];
    c
}

pub fn solver_for(case: &Case) -> CpuIsph {
    let mut o = IsphOptions::defaults(case.dim());
    if std::env::var("NOSHIFT").is_ok() {
        o.shift = super::options::ShiftForm::None;
    }
    CpuIsph::from_case(case, o).0
}

/// Still water must stay still with a hydrostatic pressure (spec/isph.md §13.1): bulk L2 error
/// below 1 % of ρ0 g H, no drift above 0.1 dp, no spurious speed above 1e-3 √(gH).
#[test]
fn hydrostatic_tank_2d_stays_at_rest_with_hydrostatic_pressure() {
    let (w, depth, dp) = (0.5, 0.25, 0.0125);
    let case = tank_2d(w, depth, 0.35, dp);
    let mut s = solver_for(&case);
    let nb = s.p.n_bound;
    // By Idp: the solver re-sorts its fluid by cell.
    let start: std::collections::HashMap<u32, [f64; 3]> =
        (nb..s.p.len()).map(|i| (s.p.idp[i], s.p.pos[i])).collect();
    let g = 9.81;
    let vref = (g * depth).sqrt();
    let tmax = 1.0;
    let mut max_iters = 0;
    while s.time < tmax - 1e-12 {
        let dt = s.next_dt().min(tmax - s.time);
        let rep = s.step(dt).expect("step");
        max_iters = max_iters.max(rep.ppe.map(|p| p.iterations).unwrap_or(0));
    }
    // Effective surface: the top particle row (p = 0 is imposed there).
    let zs = depth;
    let (mut e2, mut n) = (0.0, 0usize);
    let mut umax = 0.0f64;
    let mut drift = 0.0f64;
    for i in nb..s.p.len() {
        let r = s.p.pos[i];
        let u = s.p.vel[i];
        umax = umax.max((u[0] * u[0] + u[2] * u[2]).sqrt());
        let d0 = start[&s.p.idp[i]];
        drift = drift.max(((r[0] - d0[0]).powi(2) + (r[2] - d0[2]).powi(2)).sqrt());
        // Bulk: away from the surface rows.
        if r[2] < zs - 3.0 * dp {
            let exact = 1000.0 * g * (zs - r[2]);
            e2 += (s.p.press[i] - exact).powi(2);
            n += 1;
        }
    }
    let l2 = (e2 / n as f64).sqrt() / (1000.0 * g * depth);
    eprintln!(
        "L2 = {l2:.4e}, umax/vref = {:.3e}, drift/dp = {:.3}, max PPE iters {max_iters}",
        umax / vref,
        drift / dp
    );
    assert!(l2 < 0.01, "pressure L2 error {l2}");
    assert!(drift < 0.1 * dp, "drift {drift}");
    assert!(umax < 1e-3 * vref, "spurious speed {umax}");
}

#[test]
#[ignore]
fn debug_first_steps() {
    let (w, depth, dp) = (0.5, 0.25, 0.0125);
    let case = if std::env::var("DIM3").is_ok() {
        tank_3d(0.12, 0.1, 0.13, 0.01)
    } else {
        tank_2d(w, depth, 0.35, dp)
    };
    let mut s = solver_for(&case);
    let nb = s.p.n_bound;
    eprintln!(
        "case bound {} total bound {} fluid {}",
        s.p.n_case_bound,
        nb,
        s.p.n_fluid()
    );
    let nsteps: usize = std::env::var("NSTEPS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(40);
    for step in 0..nsteps {
        let dt = s.next_dt();
        let rep = match s.step(dt) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("step {step}: {e}");
                break;
            }
        };
        let mut umax = (0.0f64, 0usize);
        for i in nb..s.p.len() {
            let u = s.p.vel[i];
            let m = (u[0] * u[0] + u[2] * u[2]).sqrt();
            if m > umax.0 {
                umax = (m, i);
            }
        }
        let i = umax.1;
        eprintln!(
            "step {step} dt {dt:.2e} iters {:?} fs {} unc {} umax {:.3e} at {:?} D={:.3} p={:.1}",
            rep.ppe.map(|p| (p.iterations, p.rel_residual)),
            rep.n_free_surface,
            rep.n_uncorrected,
            umax.0,
            s.p.pos[i],
            s.div_pos()[i],
            s.p.press[i]
        );
        if step == 0 || step + 1 == nsteps {
            // Column at x = 0.25: pressure vs exact.
            let mut col: Vec<(f64, f64, f64)> = (0..s.p.len())
                .filter(|&j| (s.p.pos[j][0] - 0.25).abs() < 0.5 * dp)
                .map(|j| {
                    (
                        s.p.pos[j][2],
                        s.p.press[j],
                        s.div_pos().get(j).copied().unwrap_or(-1.0),
                    )
                })
                .collect();
            col.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap());
            for (z, p, d) in col {
                eprintln!(
                    "  z {z:.4} p {p:9.2} exact {:9.2} D {d:.3}",
                    9810.0 * (depth - z)
                );
            }
        }
    }
}

#[test]
#[ignore]
fn debug_dambreak() {
    let dp: f64 = std::env::var("DP")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(0.02);
    let tmax: f64 = std::env::var("TMAX")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(0.8);
    let case = dambreak_2d(
        4.0,
        1.0,
        2.0,
        3.0,
        dp,
        std::f64::consts::SQRT_2,
        Viscosity::Artificial { alpha: 0.02 },
    );
    let mut s = solver_for(&case);
    eprintln!(
        "nu {:.3e} fluid {} bound {}",
        case.nu(),
        s.p.n_fluid(),
        s.p.n_bound
    );
    let exp = [
        (0.092031603, 1.128),
        (0.190699774, 1.244),
        (0.266343115, 1.464),
        (0.32214447, 1.695),
        (0.368058691, 1.903),
        (0.413950339, 2.123),
        (0.446591422, 2.365),
        (0.495801354, 2.584),
        (0.521851016, 2.804),
        (0.56462754, 3.034),
        (0.594018059, 3.219),
        (0.636591422, 3.462),
        (0.669255079, 3.704),
        (0.70214447, 3.9),
    ];
    let t0 = std::time::Instant::now();
    let mut next = 0usize;
    let mut iters = 0usize;
    let mut nsteps = 0;
    let mut times = crate::isph::step::StageTimes::default();
    let (mut se, mut maxe) = (0.0f64, 0.0f64);
    while s.time < tmax {
        let dt = s.next_dt();
        let rep = match s.step(dt) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("t {}: {e}", s.time);
                break;
            }
        };
        iters += rep.ppe.map(|p| p.iterations).unwrap_or(0);
        nsteps += 1;
        times += rep.timings;
        if next < exp.len() && s.time >= exp[next].0 {
            let nb = s.p.n_bound;
            let front = (nb..s.p.len())
                .filter(|&i| s.p.pos[i][2] < 0.03 + 1e-9)
                .map(|i| s.p.pos[i][0])
                .fold(0.0, f64::max);
            let e = front - exp[next].1;
            se += e * e;
            maxe = maxe.max(e.abs());
            eprintln!("t {:.3} front {front:.3} exp {:.3} err {e:+.3} dt {dt:.2e} avg iters {:.1} umax {:.2}", s.time, exp[next].1, iters as f64 / nsteps as f64, rep.max_speed);
            next += 1;
        }
    }
    eprintln!(
        "steps {nsteps} wall {:.1}s  rms {:.3} max {:.3}  {times:?}",
        t0.elapsed().as_secs_f64(),
        (se / next.max(1) as f64).sqrt(),
        maxe
    );
}

/// A 3-D box tank (one wall layer: floor and four sides) of base `w`×`w`, water to `depth`.
pub fn tank_3d(w: f64, depth: f64, wall_h: f64, dp: f64) -> Case {
    let base = tank_2d(w, depth, wall_h, dp);
    let (pos, nb) = crate::sph::lattice::tank(false, w, wall_h, w, depth, false, dp);
    let mut c = Case::from_particles("Tank3D", false, pos, nb, dp, base.h);
    c.b = base.b;
    c.params = base.params;
    c.case_pos_min = [0.0; 3];
    c.case_pos_max = [w, w, wall_h];
    c.map_pos_min = [-1.0, -1.0, -1.0];
    c.map_pos_max = [w + 1.0, w + 1.0, 2.0 * wall_h];
    c
}

/// The 3-D version of the hydrostatic check, with the same targets (spec/isph.md §13.1).
#[test]
fn hydrostatic_tank_3d_stays_at_rest_with_hydrostatic_pressure() {
    let (w, depth, dp) = (0.12, 0.1, 0.01);
    let case = tank_3d(w, depth, 0.13, dp);
    let mut s = solver_for(&case);
    let nb = s.p.n_bound;
    // By Idp: the solver re-sorts its fluid by cell.
    let start: std::collections::HashMap<u32, [f64; 3]> =
        (nb..s.p.len()).map(|i| (s.p.idp[i], s.p.pos[i])).collect();
    let g = 9.81;
    let vref = (g * depth).sqrt();
    while s.time < 1.0 - 1e-12 {
        let dt = s.next_dt().min(1.0 - s.time);
        s.step(dt).expect("step");
    }
    let (mut e2, mut n, mut umax, mut drift) = (0.0, 0usize, 0.0f64, 0.0f64);
    for i in nb..s.p.len() {
        let r = s.p.pos[i];
        let u = s.p.vel[i];
        umax = umax.max((u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt());
        let d = crate::sph::grid::sub(&r, &start[&s.p.idp[i]]);
        drift = drift.max(crate::sph::grid::dot(&d, &d).sqrt());
        if r[2] < depth - 3.0 * dp {
            e2 += (s.p.press[i] - 1000.0 * g * (depth - r[2])).powi(2);
            n += 1;
        }
    }
    let l2 = (e2 / n as f64).sqrt() / (1000.0 * g * depth);
    eprintln!(
        "3-D: L2 = {l2:.4e}, umax/vref = {:.3e}, drift/dp = {:.3}",
        umax / vref,
        drift / dp
    );
    assert!(l2 < 0.01, "pressure L2 error {l2}");
    assert!(drift < 0.1 * dp, "drift {drift}");
    assert!(umax < 1e-3 * vref, "spurious speed {umax}");
}

/// The reference of the density-invariance source: a normalised kernel summed over the lattice
/// GenCase fills must give about 1 (Σ V W is a quadrature of ∫W = 1; at h = 1.3 dp its
/// lattice error is about 1 % in 2-D — measured 1.0105 —, so 2 % still catches a wrong volume
/// or a missing dimension, which are off by factors).
#[test]
fn lattice_kernel_sum_is_one_on_a_full_support() {
    for (case, dim2) in [
        (tank_2d(0.5, 0.25, 0.35, 0.0125), true),
        (tank_3d(0.12, 0.1, 0.13, 0.01), false),
    ] {
        let s = solver_for(&case);
        let sigma0 = super::step::lattice_kernel_sum(&s.kernel, s.phys.dp, s.phys.vol_fluid, dim2);
        eprintln!("2-D {dim2}: sigma0 = {sigma0}");
        assert!((sigma0 - 1.0).abs() < 0.02, "2-D {dim2}: sigma0 = {sigma0}");
    }
}

/// Squeezes the fluid lattice towards the floor by the fraction `squeeze` (a volume error of
/// that fraction) and returns the floor surface, half a spacing under the lowest fluid row
/// (GenCase's layout). Shared by the density-source tests of both backends.
pub(crate) fn squeeze_towards_floor(s: &mut CpuIsph, dp: f64, squeeze: f64) -> f64 {
    let nb = s.p.n_bound;
    let floor = s.p.pos[nb..]
        .iter()
        .map(|r| r[2])
        .fold(f64::INFINITY, f64::min)
        - 0.5 * dp;
    for r in &mut s.p.pos[nb..] {
        r[2] = floor + (r[2] - floor) * (1.0 - squeeze);
    }
    floor
}

/// Mean height of the fluid column after `t` s of a 2-D still tank whose fluid lattice starts
/// squeezed towards the floor by `squeeze` (a volume error of that fraction), with the
/// density-invariance relaxation `alpha`.
fn squeezed_column_height(alpha: f64, squeeze: f64, t: f64) -> (f64, f64) {
    let (w, depth, dp) = (0.3, 0.15, 0.0125);
    let case = tank_2d(w, depth, 0.3, dp);
    let mut o = IsphOptions::defaults(2);
    o.density_source = alpha;
    let mut s = CpuIsph::from_case(&case, o).0;
    let nb = s.p.n_bound;
    let mean_z =
        |s: &CpuIsph| s.p.pos[nb..].iter().map(|r| r[2]).sum::<f64>() / (s.p.len() - nb) as f64;
    let z0 = mean_z(&s);
    let floor = squeeze_towards_floor(&mut s, dp, squeeze);
    while s.time < t - 1e-12 {
        let dt = s.next_dt().min(t - s.time);
        s.step(dt).expect("step");
    }
    (mean_z(&s) - floor, z0 - floor)
}

/// The divergence-free projection keeps a volume error it is given (it only constrains ∇·u);
/// the density-invariance source must undo most of it. A column squeezed by 3 % (0.14 dp at
/// the mean height) must recover at least half of the lost height within 0.5 s with α = 0.05,
/// while without the source at most a quarter comes back (measured: 0.01 without, 1.01 with).
#[test]
fn density_source_restores_a_squeezed_column() {
    let squeeze = 0.03;
    let (h_off, h_rest) = squeezed_column_height(0.0, squeeze, 0.5);
    let (h_on, _) = squeezed_column_height(0.05, squeeze, 0.5);
    let lost = squeeze * h_rest;
    let back = |h: f64| (h - (1.0 - squeeze) * h_rest) / lost;
    eprintln!(
        "squeezed column: recovered {:.2} of the lost height without the source, {:.2} with it",
        back(h_off),
        back(h_on)
    );
    assert!(back(h_off) < 0.25, "without the source: {}", back(h_off));
    assert!(back(h_on) > 0.5, "with the source: {}", back(h_on));
}

/// A step cut short (to land on an output time) must not turn the density source into a
/// burst: the source's Δt² is Δt·max(Δt, Δt_allowed) (`step::density_source_dt2`), so the
/// velocity it induces is that of a full step. With Δt² it was ×40 for a step 40× short, and
/// in the Re = 1000 cavity such steps threw the whole flow off by up to 2.6 U at each check.
/// Bound: the speed after the short step stays within 2× of the full step's (the source is
/// the only driver of this still, squeezed column; gravity adds g·Δt ≈ 0.01 m/s at most).
#[test]
fn density_source_is_no_burst_in_a_short_step() {
    let (w, depth, dp) = (0.3, 0.15, 0.0125);
    let case = tank_2d(w, depth, 0.3, dp);
    let first_step_speed = |shorten: f64| {
        let mut o = IsphOptions::defaults(2);
        o.density_source = 0.05;
        let mut s = CpuIsph::from_case(&case, o).0;
        squeeze_towards_floor(&mut s, dp, 0.03);
        let dt = s.next_dt() / shorten;
        s.step(dt).expect("step").max_speed
    };
    let (full, short) = (first_step_speed(1.0), first_step_speed(40.0));
    eprintln!("first-step speed: full step {full:.4} m/s, step 40x short {short:.4} m/s");
    assert!(full > 0.0);
    assert!(short < 2.0 * full, "short step {short} against full {full}");
}

/// A fluid squeezed to 0.75 dp between rows reads D > FS on its top row, so the divergence test
/// alone gives those surface particles PPE rows of their own (the failure of docs/validation.md's
/// rolled tank, where a compressed run-up sheet did this). Marrone et al.'s scan
/// ([`super::free_surface`]) must find every particle of the top row, and none below the second
/// row (where the umbrella above holds the top rows).
#[test]
fn surface_scan_finds_a_compressed_surface_the_divergence_test_misses() {
    let (w, depth, dp) = (0.3, 0.15, 0.0125);
    let case = tank_2d(w, depth, 0.3, dp);
    let classify = |scan: bool| {
        let mut o = IsphOptions::defaults(2);
        o.surface_scan = scan;
        let mut s = CpuIsph::from_case(&case, o).0;
        squeeze_towards_floor(&mut s, dp, 0.25);
        let dt = s.next_dt();
        s.advect(dt);
        s.build_neighbours();
        s.boundary_sweep();
        s.fluid_sweep();
        let nb = s.p.n_bound;
        let top = s.p.pos[nb..]
            .iter()
            .map(|r| r[2])
            .fold(f64::NEG_INFINITY, f64::max);
        // Rows counted down from the top, at the squeezed spacing.
        let row = |i: usize| ((top - s.p.pos[i][2]) / (0.75 * dp)).round() as usize;
        let mut on_top = (0, 0);
        let mut deep_fs = 0;
        let mut top_d = f64::INFINITY;
        for i in nb..s.p.len() {
            let fs = s.is_free_surface(i);
            match row(i) {
                0 => {
                    on_top.0 += 1;
                    on_top.1 += fs as usize;
                    top_d = top_d.min(s.div_pos()[i]);
                }
                1 => {}
                _ => deep_fs += fs as usize,
            }
        }
        (on_top, deep_fs, top_d)
    };
    let ((n_top, found_plain), deep_plain, top_d) = classify(false);
    eprintln!("divergence test: {found_plain} of {n_top} top-row particles, min D {top_d:.3}");
    // The premise: the squeeze hides the surface from the divergence test.
    assert!(
        top_d > 1.5,
        "top-row D = {top_d}: the case does not test the scan"
    );
    assert!(found_plain < n_top / 2);
    assert_eq!(deep_plain, 0);
    let ((_, found), deep, _) = classify(true);
    eprintln!("with the scan: {found} of {n_top}; deeper than the second row: {deep}");
    assert_eq!(found, n_top, "the scan missed top-row particles");
    assert_eq!(deep, 0, "the scan flagged particles inside the fluid");
}

/// The top row of a 2-D still tank, the particle of it nearest the centre column, and the
/// row's height.
pub(crate) fn top_row(s: &CpuIsph, w: f64, dp: f64) -> (Vec<usize>, usize, f64) {
    let nb = s.p.n_bound;
    let top = s.p.pos[nb..]
        .iter()
        .map(|r| r[2])
        .fold(f64::NEG_INFINITY, f64::max);
    let row: Vec<usize> = (nb..s.p.len())
        .filter(|&i| (s.p.pos[i][2] - top).abs() < 0.1 * dp)
        .collect();
    let off = |i: usize| (s.p.pos[i][0] - 0.5 * w).abs();
    let centre = *row
        .iter()
        .min_by(|&&a, &&b| off(a).total_cmp(&off(b)))
        .expect("a top row");
    (row, centre, top)
}

/// The failure traced in SPHERIC Test 2 at dp = 0.02 (t = 4.19 s): a particle landing on the
/// water, which the surface tests took for interior fluid, got the top of the impact pressure
/// it caused, and the corrected difference gradient at that truncated peak pulled it towards
/// the side with more neighbours, into the water, faster each step (2.9 → 11 → 39 m/s). Here
/// the corrector alone is given that state: a particle 0.6 dp above the top row of a still
/// tank, falling at 3 m/s, with the impact's pressure round it in the water and its top on
/// the particle. With the air-filled gradient at truncated peaks (`CpuIsph::correct`) the water's
/// pressure must push it back (slower out of the step than in); the plain gradient pulls it in.
#[test]
fn a_landing_droplet_is_pushed_back_not_pulled_in() {
    let (w, depth, dp) = (0.3, 0.15, 0.0125);
    let case = tank_2d(w, depth, 0.3, dp);
    let speed = 3.0;
    let run = |peak: bool| {
        let mut o = IsphOptions::defaults(2);
        o.peak_gradient = peak;
        let mut s = CpuIsph::from_case(&case, o).0;
        let (row, centre, top) = top_row(&s, w, dp);
        let k = row[1];
        // 0.6 dp above the row at r*, after the advection below.
        let dt = 0.2 * s.kernel.h / speed;
        s.p.pos[k] = [s.p.pos[centre][0], 0.0, top + 0.6 * dp + speed * dt];
        s.p.vel[k] = [0.0, 0.0, -speed];
        // Hydrostatic, plus the impact's pressure round the lander, which peaks on it.
        let (rho0, g, impact) = (s.phys.rho0, 9.81, 3000.0);
        let surface = top + 0.5 * dp;
        let nb = s.p.n_bound;
        let at = s.p.pos[k];
        for i in nb..s.p.len() {
            let r2: f64 = (0..3).map(|a| (s.p.pos[i][a] - at[a]).powi(2)).sum();
            s.p.press[i] = rho0 * g * (surface - s.p.pos[i][2]).max(0.0)
                + impact * (-r2 / (2.0 * dp * dp)).exp();
        }
        s.p.press[k] = 1.2 * impact;
        s.advect(dt);
        s.build_neighbours();
        s.boundary_sweep();
        s.fluid_sweep();
        s.predict(dt);
        s.correct(dt).expect("corrector");
        let uz = s.p.vel[k][2];
        eprintln!("peak rule {peak}: u_z {uz:.2} m/s (was {:.2})", -speed);
        uz
    };
    let uz_plain = run(false);
    assert!(uz_plain < -speed, "plain gradient: u_z {uz_plain}");
    let uz = run(true);
    assert!(uz > -speed, "with the rule: u_z {uz}");
}

/// Spray does not shield (`isph::free_surface`): on the squeezed tank of
/// `surface_scan_finds_a_compressed_surface_the_divergence_test_misses`, whose top row only the
/// scan finds, a droplet 1.9 dp above the centre particle lies in that particle's umbrella; the
/// scan must still find the particle, because the droplet's own D is spray's. (At 1.6 dp, as in
/// the traced event, the droplet fills M enough that λ_min > 0.75 and the particle is no scan
/// candidate at all.)
#[test]
fn a_droplet_above_the_surface_does_not_hide_it_from_the_scan() {
    const DROP: f64 = 1.9;
    let (w, depth, dp) = (0.3, 0.15, 0.0125);
    let case = tank_2d(w, depth, 0.3, dp);
    let o = IsphOptions::defaults(2);
    let fs = o.fs_threshold;
    let mut s = CpuIsph::from_case(&case, o).0;
    squeeze_towards_floor(&mut s, dp, 0.25);
    let (row, centre, _) = top_row(&s, w, dp);
    let drop = row[1];
    let [x, _, z] = s.p.pos[centre];
    s.p.pos[drop] = [x, 0.0, z + DROP * dp];
    let dt = s.next_dt();
    s.advect(dt);
    s.build_neighbours();
    s.boundary_sweep();
    s.fluid_sweep();
    let h = s.kernel.h;
    let r = [0.0, 0.0, DROP * dp];
    let (dc, dd) = (s.div_pos()[centre], s.div_pos()[drop]);
    eprintln!("centre D {dc:.2}, droplet D {dd:.2}");
    assert!(
        dc > fs,
        "the divergence test alone finds the centre particle"
    );
    assert!(super::free_surface::in_umbrella(&r, &[0.0, 0.0, 1.0], h));
    assert!(dd <= super::free_surface::spray_bound(fs));
    assert!(
        s.is_free_surface(centre),
        "the droplet hid the surface from the scan"
    );
}
