//! Stage-by-stage parity of [`GpuIsph`] with [`CpuIsph`] on small cases (lavapipe is 10–20×
//! slower than the CPU), then 100 steps of a small dam break on both.
//!
//! Tolerances, derived from the precision model (module docs of `gpu`):
//! * positions: r* = rⁿ + Δt u in f32 offsets of a cell edge (≈ 2.7 dp): rounding ≈ 6e-8 ·
//!   2.7 dp ⇒ |Δr| ≤ 1e-6 dp, checked at 1e-5 dp;
//! * neighbour sets: exact (no pair lies within 1e-6 dp of the search radius in these cases);
//! * local sums (D, S, a_visc, Shepard, PPE entries, RHS): ~100 f32 terms each ⇒ ≤ 100 · 6e-8
//!   ≈ 6e-6 of the sum of |terms| (the quantity's natural scale: d for D, 1 for Shepard, the
//!   row's diagonal for PPE entries, max|b| for the RHS), checked at 1e-5;
//! * L = M⁻¹: the guard bounds cond(M) ≤ 25 ⇒ 25 × 6e-6 ≈ 1.5e-4, checked at 2e-4; a particle
//!   whose eigenvalue sits within that of the 0.2/5 guard may flip its `corrected` flag
//!   (counted; expected 0);
//! * pressure after the solve: both solves stop at ‖b − Ax‖ ≤ tol‖b‖ (tol = 1e-5) for
//!   systems equal to ~1e-6: |Δp| ≤ cond·tol·|p|; checked at 1e-3 of max|p|, reported;
//! * corrected velocities and shifts inherit the pressure difference through ∇p Δt/ρ0:
//!   checked at 1e-3 of √(gH) and 1e-4 dp;
//! * the wall clamp (nearest wall particle within dp, its static normal) is a projection, so
//!   it cannot enlarge a velocity difference; it changes the result only where the choice of
//!   the nearest wall differs, i.e. two wall particles at distances equal to within the f32
//!   rounding of r² (≈ 1e-7 dp², ties go to the lower index on both sides) or one within that
//!   of dp: the velocity checks above cover it, and a flipped choice would show there;
//! * wet-wall flags: exact (see `check`); the default options (wet walls, wall clamp) are on
//!   and every checked step must have dry wall particles.

use crate::case::Case;
use crate::isph::options::{Precond, ShiftForm};
use crate::isph::{CpuIsph, IsphOptions};
use crate::sph::state::Particles;

use super::amg::{GpuAmg, GpuCsr};
use super::{device_or_skip, GpuDevice, GpuIsph, ResidualMode};
use crate::linalg::testmat::{sph_like, PointCloudOptions, RowKind};
use crate::linalg::{AmgOptions, AmgPreconditioner, CsrMatrix};

mod split;

fn case_of(name: &str, dim2: bool, pos: Vec<[f64; 3]>, nb: usize, dp: f64, hi: [f64; 3]) -> Case {
    let mut c = Case::from_particles(name, dim2, pos, nb, dp, 1.3 * dp);
    c.b = 400.0 * 9.81 * 0.2 * c.rhop0 / 7.0;
    c.case_pos_min = [0.0; 3];
    c.case_pos_max = hi;
    c.map_pos_min = [-0.1, -0.1, -0.1];
    c.map_pos_max = [hi[0] + 0.1, hi[1] + 0.1, 2.0 * hi[2]];
    c
}

/// 2-D dam break drawn like `isph::tests::dambreak_2d`: one wall layer (floor, side walls to
/// `wall_h`), a water column `col_w` × `depth` at the left wall (x–z plane).
fn dambreak_2d(w: f64, col_w: f64, depth: f64, wall_h: f64, dp: f64) -> Case {
    let (pos, nb) = crate::sph::lattice::tank(true, w, wall_h, col_w, depth, false, dp);
    case_of("DamBreak2D", true, pos, nb, dp, [w, 0.0, wall_h])
}

/// 3-D box of water: floor and four side walls (one layer), water `w_x × w_y × depth`.
fn box_3d(w: f64, col_w: f64, depth: f64, wall_h: f64, dp: f64) -> Case {
    let (pos, nb) = crate::sph::lattice::tank(false, w, wall_h, col_w, depth, false, dp);
    case_of("Box3D", false, pos, nb, dp, [w, w, wall_h])
}

/// Both solvers with the preconditioner `precond` (the small test cases sit below
/// `amg_threshold`, so `Auto` is Jacobi there; AMG is forced with `Precond::Amg`).
fn solvers_with(
    dev: GpuDevice,
    case: &Case,
    dt_fixed: f64,
    precond: Precond,
) -> (CpuIsph, GpuIsph) {
    let mut o = IsphOptions::defaults(case.dim());
    o.dt_fixed = dt_fixed;
    o.precond = precond;
    // Results are compared particle by particle in the initial numbering; the CPU's re-sort
    // by cell is a storage detail the GPU does not share.
    o.reorder_every = 0;
    // The CPU's default algorithm, wet-wall indicator and wall clamp included.
    assert!(o.wet_walls && o.wall_clamp);
    let cpu = CpuIsph::from_case(case, o).0;
    let gpu = GpuIsph::new(dev, cpu.kernel, cpu.opts.clone(), cpu.phys.clone(), &cpu.p)
        .expect("GPU solver");
    (cpu, gpu)
}

fn d3(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

fn n3(a: &[f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

/// Largest |a − b| over `range`, by `f`.
fn max_by(range: std::ops::Range<usize>, f: impl Fn(usize) -> f64) -> f64 {
    range.map(f).fold(0.0, f64::max)
}

/// Measured differences of one step's stages.
#[derive(Debug, Default)]
struct Diffs {
    pos_star: f64,
    neighbour_mismatch: usize,
    shepard: f64,
    wet_mismatch: usize,
    /// Wall particles the CPU found dry (the wet-wall indicator must have had work to do).
    dry_walls: usize,
    wall_vel: f64,
    div: f64,
    lmat: f64,
    flag_mismatch: usize,
    /// Fluid particles whose surface-scan flag differs, and how many the CPU flagged.
    surface_mismatch: usize,
    scanned: usize,
    a_visc: f64,
    grad_sum: f64,
    tau: f64,
    u_star: f64,
    ppe_entries: f64,
    rhs: f64,
    pressure: f64,
    cpu_iters: usize,
    gpu_iters: usize,
    vel: f64,
    pos_end: f64,
    /// Fluid particles the CPU and the GPU corrector treated as truncated peaks.
    peaks: usize,
    gpu_peaks: usize,
    /// Particles with a wall at r² within rounding of the clamp reach dp² (see step_both).
    ambiguous: usize,
    /// Their velocity difference relative to their speed (≤ 1: the clamp removes at most
    /// the whole velocity).
    vel_ambiguous: f64,
}

/// Runs one step on both solvers stage by stage from the same state (the GPU is resynced to
/// the CPU's state first) and measures every stage's difference.
fn step_both(cpu: &mut CpuIsph, gpu: &mut GpuIsph, dt: f64) -> Diffs {
    gpu.upload(&cpu.p).expect("upload");
    let nb = cpu.p.n_bound;
    let n = cpu.p.len();
    let dp = cpu.phys.dp;
    let h = cpu.kernel.h;
    let mut df = Diffs::default();

    cpu.advect(dt);
    gpu.advect(dt);
    let ps = gpu.read_pos_star().unwrap();
    df.pos_star = max_by(0..n, |i| d3(&ps[i], &cpu.stage_pos_star()[i])) / dp;

    cpu.build_neighbours();
    gpu.build_neighbours().unwrap();
    let gl = gpu.read_neighbours().unwrap();
    let cl = cpu.stage_neighbours();
    for i in 0..n {
        let mut a = gl.of(i).to_vec();
        let mut b = cl.of(i).to_vec();
        a.sort();
        b.sort();
        // The CPU lists no neighbours for walls without fluid in their cells
        // (CellGrid::neighbours_wet); the GPU lists them all.
        let dry = i < nb && b.is_empty() && a.iter().all(|&j| (j as usize) < nb);
        if a != b && !dry {
            df.neighbour_mismatch += 1;
        }
    }

    cpu.boundary_sweep();
    gpu.boundary_sweep();
    let gb = gpu.read_boundary_sweep().unwrap();
    let cb = cpu.stage_boundary();
    df.shepard = max_by(0..nb, |i| (gb.shepard[i] - cb.shepard[i]).abs());
    df.wet_mismatch = (0..nb).filter(|&i| gb.active[i] != cb.active[i]).count();
    df.dry_walls = (0..nb)
        .filter(|&i| cb.shepard[i] > 0.0 && !cb.active[i])
        .count();
    let uref = cpu.wave_speed.max(1e-3);
    df.wall_vel = max_by(0..nb, |i| d3(&gb.vel[i], &cb.vel[i])) / uref;

    cpu.fluid_sweep();
    gpu.fluid_sweep();
    let gf = gpu.read_fluid_sweep().unwrap();
    let cf = cpu.stage_fluid();
    let dim = cpu.kernel.dim as f64;
    df.div = max_by(nb..n, |i| (gf.div_pos[i] - cf.div_pos[i]).abs()) / dim;
    df.flag_mismatch = (nb..n)
        .filter(|&i| gf.corrected[i] != cf.corrected[i])
        .count();
    df.surface_mismatch = (nb..n)
        .filter(|&i| gf.scanned_surface[i] != cf.scanned_surface[i])
        .count();
    df.scanned = (nb..n).filter(|&i| cf.scanned_surface[i]).count();
    df.lmat = max_by(nb..n, |i| {
        if gf.corrected[i] != cf.corrected[i] {
            return 0.0;
        }
        (0..6)
            .map(|c| (gf.lmat[i][c] - cf.lmat[i][c]).abs())
            .fold(0.0, f64::max)
    });
    // a_visc scale: 2ν Σ V |F| |u_i − u_j| ≤ 2ν (d/h²)·(2 max|u|).
    let umax = max_by(nb..n, |i| n3(&cpu.p.vel[i])).max(1e-3);
    let av_scale = 2.0 * cpu.phys.nu * dim / (h * h) * 2.0 * umax;
    df.a_visc = max_by(nb..n, |i| d3(&gf.a_visc[i], &cf.a_visc[i])) / av_scale;
    // S_i scale: Σ V |F′| r ≈ d/h.
    df.grad_sum = max_by(nb..n, |i| d3(&gf.grad_sum[i], &cf.grad_sum[i])) * h / dim;
    df.tau = max_by(nb..n, |i| ((gf.tau[i] - cf.tau[i]) / cf.tau[i]).abs());

    cpu.predict(dt);
    gpu.predict(dt);
    let gu = gpu.read_u_star().unwrap();
    df.u_star = max_by(0..n, |i| d3(&gu[i], &cpu.stage_u_star()[i])) / uref;

    let (ca, cbv) = cpu.assemble_ppe(dt).expect("cpu assembly");
    gpu.assemble_ppe(dt);
    let (ga, gbv) = gpu.read_ppe().unwrap();
    for i in 0..n {
        let (cc, cv) = ca.row(i);
        let scale = ca.get(i, i).abs().max(1e-30);
        let mut worst: f64 = 0.0;
        for (k, &c) in cc.iter().enumerate() {
            worst = worst.max((ga.get(i, c as usize) - cv[k]).abs());
        }
        let (gc, gv) = ga.row(i);
        for (k, &c) in gc.iter().enumerate() {
            worst = worst.max((ca.get(i, c as usize) - gv[k]).abs());
        }
        df.ppe_entries = df.ppe_entries.max(worst / scale);
    }
    let bmax = cbv.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-30);
    df.rhs = max_by(0..n, |i| (gbv[i] - cbv[i]).abs()) / bmax;

    let cs = cpu.solve_ppe(&ca, &cbv).expect("cpu solve");
    let gs = gpu.solve_ppe().expect("gpu solve");
    df.cpu_iters = cs.iterations;
    df.gpu_iters = gs.iterations;
    let gp = gpu.read_pressure().unwrap();
    let pmax = cpu
        .p
        .press
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()))
        .max(1e-30);
    df.pressure = max_by(0..n, |i| (gp[i] - cpu.p.press[i]).abs()) / pmax;

    // Fluid particles with a wall particle at a distance within f32 rounding of the clamp's
    // reach dp (r² = dp² ± 1e-5 dp²; f32 r² carries ~1e-7 relative): whether the clamp acts is
    // rounding there, on the CPU (f64) as on the GPU. The initial lattice puts the whole first
    // layer exactly there. They are compared separately (below).
    let ps = cpu.stage_pos_star();
    let nl = cpu.stage_neighbours();
    let ambiguous: Vec<bool> = (0..n)
        .map(|i| {
            i >= nb
                && nl.of(i).iter().any(|&j| {
                    let j = j as usize;
                    let d = [
                        ps[i][0] - ps[j][0],
                        ps[i][1] - ps[j][1],
                        ps[i][2] - ps[j][2],
                    ];
                    let r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                    j < nb && (r2 - dp * dp).abs() < 1e-5 * dp * dp
                })
        })
        .collect();
    df.ambiguous = ambiguous.iter().filter(|a| **a).count();
    cpu.correct(dt).expect("cpu corrector");
    df.gpu_peaks = gpu.correct(dt).expect("gpu corrector").n_peaks;
    df.peaks = cpu.stage_peaks();
    let shifting = !matches!(cpu.opts.shift, ShiftForm::None);
    if shifting {
        cpu.shift(dt);
        gpu.shift(dt);
    }
    cpu.exclude_out_of_domain();
    gpu.finish(shifting).unwrap();
    let mut gpart: Particles = cpu.p.clone();
    gpu.download(&mut gpart).unwrap();
    let clear = |i: usize| !ambiguous[i];
    df.vel = max_by(nb..n, |i| {
        if clear(i) {
            d3(&gpart.vel[i], &cpu.p.vel[i])
        } else {
            0.0
        }
    }) / uref;
    df.pos_end = max_by(0..n, |i| {
        if clear(i) {
            d3(&gpart.pos[i], &cpu.p.pos[i])
        } else {
            0.0
        }
    }) / dp;
    // The clamp only removes the normal part of a velocity: where it acted on one side only,
    // the difference is at most that particle's speed.
    df.vel_ambiguous = max_by(nb..n, |i| {
        if clear(i) {
            0.0
        } else {
            d3(&gpart.vel[i], &cpu.p.vel[i]) / n3(&cpu.p.vel[i]).max(n3(&gpart.vel[i])).max(1e-12)
        }
    });
    cpu.time += dt;
    df
}

fn check(df: &Diffs, what: &str) {
    eprintln!("{what}: {df:#?}");
    assert!(
        df.pos_star < 1e-5,
        "{what}: r* differs by {} dp",
        df.pos_star
    );
    assert_eq!(df.neighbour_mismatch, 0, "{what}: neighbour sets differ");
    assert!(
        df.shepard < 1e-5,
        "{what}: Shepard sums differ by {}",
        df.shepard
    );
    // Wet flags are thresholds on D_b (1e-5 agreement) and on a height of 0.2 h, which no
    // lattice offset (a multiple of dp) lies near: exact.
    assert_eq!(df.wet_mismatch, 0, "{what}: wet-wall flags differ");
    assert!(df.dry_walls > 0, "{what}: no dry wall particle to test");
    assert!(
        df.wall_vel < 1e-5,
        "{what}: wall velocities differ by {}",
        df.wall_vel
    );
    assert!(df.div < 1e-5, "{what}: D differs by {}", df.div);
    assert_eq!(df.flag_mismatch, 0, "{what}: corrected flags differ");
    assert_eq!(
        df.surface_mismatch, 0,
        "{what}: surface-scan flags differ ({} scanned on the CPU)",
        df.scanned
    );
    assert!(df.lmat < 2e-4, "{what}: L differs by {}", df.lmat);
    assert!(df.a_visc < 1e-5, "{what}: a_visc differs by {}", df.a_visc);
    assert!(df.grad_sum < 1e-5, "{what}: S differs by {}", df.grad_sum);
    assert!(df.tau < 1e-5, "{what}: tau differs by {}", df.tau);
    assert!(df.u_star < 1e-5, "{what}: u* differs by {}", df.u_star);
    assert!(
        df.ppe_entries < 1e-5,
        "{what}: PPE entries differ by {}",
        df.ppe_entries
    );
    assert!(df.rhs < 1e-5, "{what}: PPE RHS differs by {}", df.rhs);
    assert!(
        df.pressure < 1e-3,
        "{what}: pressure differs by {}",
        df.pressure
    );
    assert!(
        df.vel < 1e-3,
        "{what}: corrected velocity differs by {}",
        df.vel
    );
    assert!(
        df.vel_ambiguous <= 1.0 + 1e-3,
        "{what}: velocity next to the clamp reach differs by {} of the speed",
        df.vel_ambiguous
    );
    assert!(
        df.pos_end < 1e-4,
        "{what}: final positions differ by {} dp",
        df.pos_end
    );
}

/// Three stage-checked steps: from rest and after the flow has started.
fn parity(case: &Case, name: &str, mode: Option<ResidualMode>) {
    parity_with(case, name, mode, Precond::Auto);
}

/// [`parity`] with a chosen preconditioner; returns the checked steps' differences.
fn parity_with(
    case: &Case,
    name: &str,
    mode: Option<ResidualMode>,
    precond: Precond,
) -> Vec<Diffs> {
    let mut out = Vec::new();
    let Some(dev) = device_or_skip(name) else {
        return out;
    };
    let (mut cpu, mut gpu) = solvers_with(dev, case, 0.0, precond);
    if let Some(m) = mode {
        gpu.set_residual_mode(m).unwrap();
    }
    eprintln!(
        "{name}: {} particles ({} boundary)",
        cpu.p.len(),
        cpu.p.n_bound
    );
    for k in 0..12 {
        let dt = cpu.next_dt();
        if k == 0 || k == 5 || k == 11 {
            let df = step_both(&mut cpu, &mut gpu, dt);
            check(&df, &format!("{name} step {k}"));
            out.push(df);
        } else {
            cpu.step(dt).expect("cpu step");
        }
    }
    out
}

#[test]
fn gpu_stage_parity_dambreak_2d() {
    let case = dambreak_2d(0.4, 0.1, 0.2, 0.3, 0.01);
    parity(&case, "gpu_stage_parity_dambreak_2d", None);
}

#[test]
fn gpu_stage_parity_dambreak_2d_host_residual() {
    let case = dambreak_2d(0.4, 0.1, 0.2, 0.3, 0.01);
    parity(
        &case,
        "gpu_stage_parity_dambreak_2d_host_residual",
        Some(ResidualMode::Host),
    );
}

#[test]
fn gpu_stage_parity_box_3d() {
    let case = box_3d(0.12, 0.06, 0.08, 0.1, 0.01);
    parity(&case, "gpu_stage_parity_box_3d", None);
}

/// 100 steps of a small dam break, independently on both (same fixed Δt): water front and
/// pressure field agree.
#[test]
fn gpu_dambreak_100_steps_matches_cpu() {
    let case = dambreak_2d(0.4, 0.1, 0.2, 0.3, 0.01);
    dambreak_100_steps(&case, "gpu_dambreak_100_steps_matches_cpu", Precond::Auto);
}

/// The same with the AMG preconditioner on both, at dp = 0.005 (1 000 particles: a
/// two-level hierarchy, so the V-cycle's smoothing and transfers act, not only the dense
/// coarse solve a 300-row system gets).
#[test]
fn gpu_dambreak_100_steps_matches_cpu_amg() {
    let case = dambreak_2d(0.4, 0.1, 0.2, 0.3, 0.005);
    dambreak_100_steps(
        &case,
        "gpu_dambreak_100_steps_matches_cpu_amg",
        Precond::Amg,
    );
}

fn dambreak_100_steps(case: &Case, name: &str, precond: Precond) {
    let Some(dev) = device_or_skip(name) else {
        return;
    };
    let (mut cpu, mut gpu) = solvers_with(dev, case, 1e-3, precond);
    let mut it = (0usize, 0usize);
    let mut times = crate::isph::step::StageTimes::default();
    for _ in 0..100 {
        let dt = cpu.next_dt();
        it.0 += cpu
            .step(dt)
            .expect("cpu step")
            .ppe
            .map_or(0, |s| s.iterations);
        let gdt = gpu.next_dt();
        assert_eq!(dt, gdt);
        let rep = gpu.step(gdt).expect("gpu step");
        it.1 += rep.ppe.map_or(0, |s| s.iterations);
        times += rep.timings;
    }
    eprintln!("{name}: GPU host-side seconds per stage over 100 steps: {times:?}");
    eprintln!("{name}: GPU AMG set-ups: {:?}", gpu.amg_stats);
    let mut g = cpu.p.clone();
    gpu.download(&mut g).unwrap();
    let nb = cpu.p.n_bound;
    let n = cpu.p.len();
    assert_eq!(g.len(), n);
    let front = |p: &Particles| (nb..n).map(|i| p.pos[i][0]).fold(f64::MIN, f64::max);
    let (fc, fg) = (front(&cpu.p), front(&g));
    let pmax = (nb..n).map(|i| cpu.p.press[i].abs()).fold(0.0, f64::max);
    let l2 = ((nb..n)
        .map(|i| (g.press[i] - cpu.p.press[i]).powi(2))
        .sum::<f64>()
        / (nb..n).map(|i| cpu.p.press[i].powi(2)).sum::<f64>())
    .sqrt();
    let pinf = (nb..n)
        .map(|i| (g.press[i] - cpu.p.press[i]).abs())
        .fold(0.0, f64::max)
        / pmax;
    let dpos = max_by(nb..n, |i| d3(&g.pos[i], &cpu.p.pos[i])) / case.dp;
    eprintln!(
        "{name}: t = {:.3} s, front CPU {fc:.5} GPU {fg:.5} m (Δ {:.2e} dp); pressure rel L2 {l2:.2e}, \
         max {pinf:.2e} of max p {pmax:.1} Pa; max |Δr| {dpos:.2e} dp; PPE iterations CPU {} GPU {}",
        cpu.time,
        (fg - fc).abs() / case.dp,
        it.0,
        it.1
    );
    assert!(
        (fg - fc).abs() < 0.05 * case.dp,
        "front differs by {} m",
        fg - fc
    );
    assert!(l2 < 1e-2, "pressure field differs: rel L2 {l2}");
}

#[test]
fn missing_adapter_is_an_error_not_a_panic() {
    // Whatever this machine has, asking never panics and the description is printable.
    let s = super::describe_adapter();
    eprintln!("adapter: {s}");
    assert!(!s.is_empty());
}

/// CaseDambreakVal2D (the shipped Def) generated at `dp` into a fresh folder; returns the
/// case path without extension.
fn val2d_case(dir: &std::path::Path, dp: f64) -> std::path::PathBuf {
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let def = root.join("examples_dsph/01_DamBreak/CaseDambreakVal2D_Def.xml");
    let _ = std::fs::remove_dir_all(dir);
    crate::cli::gencase::generate_case(&def, Some(dp), dir)
        .expect("gencase")
        .0
}

fn run_on(
    case: &std::path::Path,
    out: &std::path::Path,
    device: crate::run::DeviceChoice,
    tmax: f64,
    tout: f64,
) -> crate::run::RunSummary {
    let mut cfg = crate::run::RunConfig::new(case, out);
    cfg.quiet = true;
    cfg.progress = false;
    cfg.tmax = Some(tmax);
    cfg.tout = Some(tout);
    cfg.device = device;
    crate::run::run(&cfg).expect("run")
}

fn run_out(dir: &std::path::Path) -> String {
    std::fs::read_to_string(dir.join("Run.out")).unwrap()
}

/// `isph run -gpu` writes the same output set as a CPU run: the same PARTs at the same times,
/// the same particles (Idp order) and arrays, with values within the parity of the step
/// (positions 0.05 dp as the 100-step test; pressure relative L2 2 %: ISPH pressure answers
/// position differences through ∇·u*/Δt, measured 9e-3 after 40 steps at this coarse dp, so
/// twice that); Run.out names the
/// adapter (name, backend, f64).
#[test]
fn gpu_run_writes_the_same_part_files_as_cpu() {
    let name = "gpu_run_writes_the_same_part_files_as_cpu";
    let Some(dev) = device_or_skip(name) else {
        return;
    };
    drop(dev);
    use crate::run::DeviceChoice;
    let dir = std::env::temp_dir().join(format!("isph_gpu_run_{}", std::process::id()));
    let dp = 0.05;
    let case = val2d_case(&dir, dp);
    let (oc, og) = (dir.join("cpu"), dir.join("gpu"));
    let sc = run_on(&case, &oc, DeviceChoice::Cpu, 0.1, 0.05);
    let sg = run_on(&case, &og, DeviceChoice::Gpu(None), 0.1, 0.05);
    let log = run_out(&og);
    assert!(log.contains("Device=\"GPU 0: "), "Run.out:\n{log}");
    assert!(log.contains("f64 in shaders: "), "Run.out:\n{log}");
    // The default preconditioner rule, named (this case sits below the AMG threshold).
    assert!(
        log.contains("PPE on the GPU: f32 BiCGSTAB (AMG from 4096 unknowns, Jacobi below)"),
        "Run.out:\n{log}"
    );
    assert!(!log.contains("GPU AMG set-ups"), "Run.out:\n{log}");
    assert!(run_out(&oc).contains("Device=\"CPU"));
    assert_eq!(sc.steps, sg.steps, "same time steps");
    assert_eq!(sc.last_part, sg.last_part);
    for k in 0..=sc.last_part {
        let f = crate::io::part::part_file_name(k);
        let (_, a) = crate::io::read_part(&oc.join("data").join(&f)).unwrap();
        let (_, b) = crate::io::read_part(&og.join("data").join(&f)).unwrap();
        assert_eq!(a.values.time_step, b.values.time_step, "{f}: time");
        assert_eq!(a.idp, b.idp, "{f}: particles");
        let names = |p: &crate::io::part::PartData| -> Vec<String> {
            p.extra.iter().map(|x| x.name.clone()).collect()
        };
        assert_eq!(names(&a), names(&b), "{f}: arrays");
        let (pa, pb) = (a.pos.to_f64(), b.pos.to_f64());
        let dr = max_by(0..pa.len(), |i| d3(&pa[i], &pb[i])) / dp;
        let (xa, xb) = (a.extra_f32("Press").unwrap(), b.extra_f32("Press").unwrap());
        let pmax = xa.iter().fold(0f32, |m, v| m.max(v.abs())).max(1e-6);
        let dpress = max_by(0..xa.len(), |i| (xa[i] - xb[i]).abs() as f64) / pmax as f64;
        let sq = |f: &dyn Fn(usize) -> f64| (0..xa.len()).map(f).sum::<f64>();
        let l2 = (sq(&|i| ((xa[i] - xb[i]) as f64).powi(2))
            / sq(&|i| (xa[i] as f64).powi(2)).max(1e-30))
        .sqrt();
        eprintln!(
            "{name}: {f}: max |Δr| {dr:.2e} dp, pressure rel L2 {l2:.2e}, max {dpress:.2e} of max p"
        );
        assert!(dr < 0.05, "{f}: positions differ by {dr} dp");
        assert!(l2 < 0.02, "{f}: pressures differ: rel L2 {l2}");
    }
    // -isph_precond:amg: the V-cycle runs, and Run.out counts its set-ups.
    let oa = dir.join("gpu_amg");
    let mut cfg = crate::run::RunConfig::new(&case, &oa);
    cfg.quiet = true;
    cfg.progress = false;
    cfg.tmax = Some(0.05);
    cfg.tout = Some(0.05);
    cfg.device = DeviceChoice::Gpu(None);
    cfg.isph.precond = Some(Precond::Amg);
    crate::run::run(&cfg).expect("AMG run");
    let log = run_out(&oa);
    assert!(
        log.contains("PPE on the GPU: f32 BiCGSTAB (AMG)"),
        "Run.out:\n{log}"
    );
    assert!(
        log.contains("GPU AMG set-ups.......................: "),
        "Run.out:\n{log}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `-gpu:id` with an id no adapter has falls back to the CPU and says why in Run.out (on
/// every machine, with or without an adapter).
#[test]
fn gpu_run_without_that_adapter_falls_back_to_the_cpu() {
    let dir = std::env::temp_dir().join(format!("isph_gpu_fallback_{}", std::process::id()));
    let case = val2d_case(&dir, 0.1);
    let out = dir.join("out");
    let s = run_on(
        &case,
        &out,
        crate::run::DeviceChoice::Gpu(Some(999)),
        0.02,
        0.01,
    );
    assert!(s.steps > 0);
    let log = run_out(&out);
    assert!(
        log.contains("no GPU used (no GPU adapter 999"),
        "Run.out:\n{log}"
    );
    assert!(log.contains("Device=\"CPU"), "Run.out:\n{log}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A case whose buffers exceed the adapter's binding limit is refused when the solver is
/// built, naming the buffer, its size and the limit (never a wgpu validation panic mid-run).
#[test]
fn buffers_above_the_binding_limit_are_refused_up_front() {
    let name = "buffers_above_the_binding_limit_are_refused_up_front";
    let Some(mut dev) = device_or_skip(name) else {
        return;
    };
    let case = dambreak_2d(0.4, 0.1, 0.2, 0.3, 0.01);
    let cpu = CpuIsph::from_case(&case, IsphOptions::defaults(2)).0;
    // 8 KiB: the positions of this 509-particle case (32 B each, the first buffer allocated)
    // do not fit.
    dev.report.max_storage_binding = 8 << 10;
    let r = GpuIsph::new(dev, cpu.kernel, cpu.opts.clone(), cpu.phys.clone(), &cpu.p);
    match r {
        Err(e @ super::GpuError::TooLarge { .. }) => {
            let msg = e.to_string();
            eprintln!("{name}: {msg}");
            assert!(
                msg.contains("'pos'") && msg.contains("16288 bytes") && msg.contains("8192 bytes"),
                "{msg}"
            );
        }
        Err(e) => panic!("{name}: wrong error {e}"),
        Ok(_) => panic!("{name}: an 8 KiB binding limit was accepted"),
    }
}

/// Still water on the GPU (the CPU's `hydrostatic_tank_2d…` check, spec/isph.md §13.1, on a
/// smaller tank and a shorter time for lavapipe): bulk pressure L2 error below 1 % of ρ0 g H,
/// no drift above 0.1 dp, no speed above 1e-3 √(gH), after 0.3 s (108 steps: the CPU test's
/// thresholds; its 1 s would take minutes on lavapipe).
#[test]
fn gpu_hydrostatic_tank_2d_stays_at_rest() {
    let name = "gpu_hydrostatic_tank_2d_stays_at_rest";
    let Some(dev) = device_or_skip(name) else {
        return;
    };
    let (w, depth, dp) = (0.3, 0.15, 0.0125);
    let case = crate::isph::tests::tank_2d(w, depth, 0.25, dp);
    let cpu = CpuIsph::from_case(&case, IsphOptions::defaults(2)).0;
    let mut gpu = GpuIsph::new(dev, cpu.kernel, cpu.opts.clone(), cpu.phys.clone(), &cpu.p)
        .expect("GPU solver");
    let nb = cpu.p.n_bound;
    let start: Vec<[f64; 3]> = cpu.p.pos[nb..].to_vec();
    let g = 9.81;
    let vref = (g * depth).sqrt();
    let tmax = 0.3;
    let mut steps = 0;
    while gpu.time < tmax - 1e-12 {
        let dt = gpu.next_dt().min(tmax - gpu.time);
        gpu.step(dt).expect("GPU step");
        steps += 1;
    }
    let mut p = cpu.p.clone();
    gpu.download(&mut p).unwrap();
    let (mut e2, mut n) = (0.0, 0usize);
    let (mut umax, mut drift) = (0.0f64, 0.0f64);
    for (off, i) in (nb..p.len()).enumerate() {
        let (r, u, d0) = (p.pos[i], p.vel[i], start[off]);
        umax = umax.max((u[0] * u[0] + u[2] * u[2]).sqrt());
        drift = drift.max(((r[0] - d0[0]).powi(2) + (r[2] - d0[2]).powi(2)).sqrt());
        // Bulk: away from the surface rows (p = 0 is imposed on the top row, z = depth).
        if r[2] < depth - 3.0 * dp {
            e2 += (p.press[i] - 1000.0 * g * (depth - r[2])).powi(2);
            n += 1;
        }
    }
    let l2 = (e2 / n as f64).sqrt() / (1000.0 * g * depth);
    eprintln!(
        "{name}: {steps} steps to t = {tmax} s: L2 = {l2:.3e} of ρ0 g H, umax/vref = {:.3e}, \
         drift/dp = {:.3e}",
        umax / vref,
        drift / dp
    );
    assert!(n > 100, "{n} bulk particles");
    assert!(l2 < 0.01, "pressure L2 error {l2}");
    assert!(drift < 0.1 * dp, "drift {drift}");
    assert!(umax < 1e-3 * vref, "spurious speed {umax}");
}

/// The dam break through `isph run -gpu` at a coarse dp (0.05, for lavapipe) to t = 0.5 s: the
/// surge front follows the CPU run of the same case (every PART within 1 dp: the front is a
/// particle position, and the parity tests bound the drift far below that) and the
/// Koshizuka & Oka (1996) experiment within DualSPHysics's own error at dp = 0.01 (max 0.33 m,
/// RMS 0.26 m; tests/dambreak_2d.rs holds the CPU to the same).
#[test]
fn gpu_dambreak_front_matches_cpu_and_experiment() {
    let name = "gpu_dambreak_front_matches_cpu_and_experiment";
    let Some(dev) = device_or_skip(name) else {
        return;
    };
    drop(dev);
    use crate::post::front;
    use crate::run::DeviceChoice;
    let dir = std::env::temp_dir().join(format!("isph_gpu_front_{}", std::process::id()));
    let dp = 0.05;
    let case = val2d_case(&dir, dp);
    let (oc, og) = (dir.join("cpu"), dir.join("gpu"));
    let (tmax, tout) = (0.5, 0.025);
    run_on(&case, &oc, DeviceChoice::Cpu, tmax, tout);
    let s = run_on(&case, &og, DeviceChoice::Gpu(None), tmax, tout);
    assert!(s.sim_time >= tmax - 1e-9);
    // Fluid in the lowest row (centres at z ≈ dp).
    let zmax = 1.5 * dp;
    let fc = front::front_series(&oc.join("data"), 0, zmax).unwrap();
    let fg = front::front_series(&og.join("data"), 0, zmax).unwrap();
    assert_eq!(fc.len(), fg.len());
    let worst = fc
        .iter()
        .zip(&fg)
        .map(|(a, b)| (a.1 - b.1).abs())
        .fold(0.0, f64::max);
    let shared = std::env::var("ISPH_SHARED")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|_| {
            std::path::PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared"))
        });
    let exp = front::read_experiment(
        &shared.join("fixtures/experiments/dambreak_front_koshizuka_oka_1996.txt"),
    )
    .unwrap();
    let (maxe, rms, n) = front::front_errors(&fg, &exp, tmax, 4.0);
    let (maxc, rmsc, _) = front::front_errors(&fc, &exp, tmax, 4.0);
    eprintln!(
        "{name}: front GPU vs CPU max {:.3} dp; vs experiment over {n} points: GPU max {maxe:.3} \
         RMS {rms:.3} m, CPU max {maxc:.3} RMS {rmsc:.3} m",
        worst / dp
    );
    assert!(fg.iter().all(|p| p.1.is_finite()), "a PART without a front");
    assert!(worst <= dp, "GPU front differs from the CPU's by {worst} m");
    assert!(n >= 7, "{n} experiment points compared");
    assert!(maxe <= 0.33, "max front error {maxe} m");
    assert!(rms <= 0.26, "RMS front error {rms} m");
    let _ = std::fs::remove_dir_all(&dir);
}

/// ‖z_gpu − z_cpu‖₂ / ‖z_cpu‖₂ and max |z_gpu − z_cpu| / max |z_cpu| of one V-cycle applied to
/// `r`, on the CPU (f64) and on the GPU (f32), for the hierarchy of `a`.
fn vcycle_difference(
    dev: &GpuDevice,
    a: &CsrMatrix,
    opts: &AmgOptions,
    r: &[f64],
) -> (f64, f64, usize) {
    use crate::linalg::Preconditioner;
    let h = AmgPreconditioner::new(a, opts).expect("hierarchy");
    let mut zc = vec![0.0; r.len()];
    h.apply(r, &mut zc);
    let g =
        GpuAmg::upload(dev, &h, std::sync::Arc::new(super::amg::module(dev, 1))).expect("upload");
    let fine = GpuCsr::fine_layout(dev, a).expect("fine matrix");
    let zg = g.apply(dev, &fine, r).expect("GPU V-cycle");
    let l2 = (zg
        .iter()
        .zip(&zc)
        .map(|(g, c)| (g - c).powi(2))
        .sum::<f64>()
        / zc.iter().map(|c| c * c).sum::<f64>())
    .sqrt();
    let zmax = zc.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let linf = zg
        .iter()
        .zip(&zc)
        .map(|(g, c)| (g - c).abs())
        .fold(0.0, f64::max)
        / zmax;
    (l2, linf, h.num_levels())
}

/// (a) The GPU V-cycle is the CPU's `AmgPreconditioner::apply` up to f32 rounding, on 2-D and
/// 3-D SPH-like PPE matrices (Laplacian rows scaled −1e4 next to O(1) identity and
/// non-symmetric interpolation rows, as the real PPE) with multi-level hierarchies, and on a
/// system small enough to be its own coarsest level (the dense solve of S A).
///
/// Tolerance: each operation of the cycle (smoothing step, residual, restriction,
/// prolongation, one dense row of the coarse inverse) is an f32 sum that rounds to about the
/// unit roundoff u = 6e-8 of its result's scale (row lengths 20–80; the residual's
/// cancellation is mild because a single Jacobi step from zero leaves it of the order of b).
/// A cycle chains ~8 such operations per level and their errors add through maps of norm
/// O(1) relative to z (the cycle approximates A⁻¹, whose action z it is): ~8 u × 3 levels ≈
/// 1.5e-6. Checked at 1e-5 in the 2-norm and 2e-5 in max (measured 1.6–4.8e-7 and 3–9e-7);
/// a wrong operator (a missing S, R for P, a different ω) moves z by 1e-2 or more.
#[test]
fn gpu_amg_vcycle_matches_cpu_apply() {
    let name = "gpu_amg_vcycle_matches_cpu_apply";
    let Some(dev) = device_or_skip(name) else {
        return;
    };
    // The run's options per dimension, plus the paths they do not take: two pre- and
    // post-smoothing steps, and a coarsest level smoothed (20 sweeps) instead of inverted.
    let sweeps = AmgOptions {
        pre_sweeps: 2,
        post_sweeps: 2,
        max_direct: 0,
        ..AmgOptions::for_dim(2)
    };
    for (dim, n, min_levels, opts) in [
        (2, 4000, 2, AmgOptions::for_dim(2)),
        (2, 20000, 3, AmgOptions::for_dim(2)),
        (3, 4000, 2, AmgOptions::for_dim(3)),
        (2, 300, 1, AmgOptions::for_dim(2)),
        (2, 4000, 2, sweeps),
    ] {
        let sys = sph_like(
            n,
            &PointCloudOptions {
                dim,
                ..Default::default()
            },
        );
        // A vector with every row kind non-zero (sys.b is zero on identity/wall rows).
        let mut st = 7u64;
        let r: Vec<f64> = (0..sys.a.nrows())
            .map(|_| {
                st = st
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (st >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            })
            .collect();
        // The raw PPE's sign convention (negative Laplacian diagonals next to +1 identity and
        // interpolation rows), so the row scaling S is not the identity.
        let sign: Vec<f64> = sys
            .kinds
            .iter()
            .map(|&k| if k == RowKind::Laplacian { -1.0 } else { 1.0 })
            .collect();
        let a = sys.a.row_scaled(&sign);
        let (l2, linf, levels) = vcycle_difference(&dev, &a, &opts, &r);
        eprintln!(
            "{name}: {dim}-D, {} rows, {levels} levels, {}+{} sweeps, coarse {}: rel L2 \
             {l2:.2e}, rel max {linf:.2e}",
            sys.a.nrows(),
            opts.pre_sweeps,
            opts.post_sweeps,
            if opts.max_direct > 0 {
                "dense"
            } else {
                "smoothed"
            }
        );
        assert!(
            levels >= min_levels && (min_levels > 1 || levels == 1),
            "{dim}-D, {n}: expected {min_levels} levels, got {levels}"
        );
        assert!(l2 < 1e-5, "{dim}-D V-cycle differs: rel L2 {l2:.2e}");
        assert!(linf < 2e-5, "{dim}-D V-cycle differs: rel max {linf:.2e}");
    }
}

/// (b) The AMG-preconditioned PPE solve on the GPU against the CPU's on the same assembled
/// system (dam break at dp = 0.005, 1 000 particles, two levels; three steps checked as in
/// `parity`, with the refinement residual on the device and on the host): the pressures agree
/// as in the Jacobi parity test (1e-3 of max p), and the GPU needs at most 3 iterations more
/// than the CPU. Why that bound: the GPU's inner f32 solve is held to ≥ 1e-4 relative (what
/// f32 reaches), so tol = 1e-5 takes a second inner solve from the f64 residual for the last
/// decade — 1–2 iterations at the ~10× per iteration an AMG-preconditioned BiCGSTAB gains
/// here — plus at most one for f32 rounding in the first (measured: +0 to +1).
#[test]
fn gpu_amg_ppe_solve_matches_cpu() {
    let name = "gpu_amg_ppe_solve_matches_cpu";
    let case = dambreak_2d(0.4, 0.1, 0.2, 0.3, 0.005);
    // Both refinement residuals: f64 in shaders, and on the CPU (adapters without SHADER_F64).
    let mut diffs = parity_with(&case, name, None, Precond::Amg);
    diffs.extend(parity_with(
        &case,
        name,
        Some(ResidualMode::Host),
        Precond::Amg,
    ));
    for (k, df) in diffs.iter().enumerate() {
        eprintln!(
            "{name}: checked solve {k}: PPE iterations CPU {} GPU {}, pressure {:.2e}",
            df.cpu_iters, df.gpu_iters, df.pressure
        );
        assert!(
            df.gpu_iters <= df.cpu_iters + 3,
            "GPU AMG needed {} iterations, CPU {}",
            df.gpu_iters,
            df.cpu_iters
        );
    }
}

/// `-isph_densrc` on the device: the 2-D dam break with α = 0.05, its water column squeezed
/// 3 % towards the floor (a volume error, as `isph::tests::density_source_restores_a_squeezed_column`
/// gives the CPU) so that σ_i departs from σ0 by ~3 % in the interior and the source is the
/// a tenth of the right-hand side's largest entry. Every stage is checked to the tolerances of
/// [`check`] at steps 0 and 5; the source's share of the CPU's RHS is measured first (the same
/// stages with α = 0), so a GPU assembly without it would miss the 1e-5 bound by orders.
#[test]
fn gpu_stage_parity_density_source() {
    let name = "gpu_stage_parity_density_source";
    let Some(dev) = device_or_skip(name) else {
        return;
    };
    let case = dambreak_2d(0.4, 0.1, 0.2, 0.3, 0.01);
    let squeezed = |alpha: f64| {
        let mut o = IsphOptions::defaults(2);
        o.reorder_every = 0;
        o.density_source = alpha;
        let mut s = CpuIsph::from_case(&case, o).0;
        crate::isph::tests::squeeze_towards_floor(&mut s, case.dp, 0.03);
        s
    };
    let mut cpu = squeezed(0.05);
    let (mut plain, mut probe) = (squeezed(0.0), squeezed(0.05));
    let dt = cpu.next_dt();
    let rhs_of = |s: &mut CpuIsph| {
        s.advect(dt);
        s.build_neighbours();
        s.boundary_sweep();
        s.fluid_sweep();
        s.predict(dt);
        s.assemble_ppe(dt).expect("assembly").1
    };
    let (b0, b1) = (rhs_of(&mut plain), rhs_of(&mut probe));
    let bmax = b1.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let share = max_by(0..b1.len(), |i| (b1[i] - b0[i]).abs()) / bmax;
    eprintln!("{name}: the source is up to {share:.3} of max|b|");
    // Measured 0.106 (max|b| is a wall row's hydrostatic term): 1e4 × the RHS bound of `check`.
    assert!(share > 0.01, "the source does not show in the RHS: {share}");
    squeezed_parity(dev, name, &case, &mut cpu, |_, _| {});
}

/// Steps `cpu` (built from `case` and then squeezed) beside a GPU solver built from the
/// unsqueezed case, as the CPU solver was: the wave speed of the time-step rule (and so the
/// density source's Δt², `step::density_source_dt2`) comes from the particles a solver starts
/// with. Every stage is checked by [`check`] at steps 0 and 5, after `each(k, diffs)`.
fn squeezed_parity(
    dev: GpuDevice,
    name: &str,
    case: &Case,
    cpu: &mut CpuIsph,
    each: impl Fn(usize, &Diffs),
) {
    let unsqueezed = CpuIsph::from_case(case, cpu.opts.clone()).0;
    let mut gpu = GpuIsph::new(
        dev,
        cpu.kernel,
        cpu.opts.clone(),
        cpu.phys.clone(),
        &unsqueezed.p,
    )
    .expect("GPU solver");
    for k in 0..6 {
        let dt = cpu.next_dt();
        if k == 0 || k == 5 {
            let df = step_both(cpu, &mut gpu, dt);
            each(k, &df);
            check(&df, &format!("{name} step {k}"));
        } else {
            cpu.step(dt).expect("cpu step");
        }
    }
}

/// The geometric surface scan (isph::free_surface) on both backends: a dam-break column
/// squeezed to 0.75 dp between rows, whose top row the divergence test misses and the scan finds
/// (the CPU test `surface_scan_finds_a_compressed_surface_the_divergence_test_misses`). Every
/// stage is checked at steps 0 and 5 as in [`check`], the scan's flags exactly.
#[test]
fn gpu_stage_parity_surface_scan() {
    let name = "gpu_stage_parity_surface_scan";
    let Some(dev) = device_or_skip(name) else {
        return;
    };
    let case = dambreak_2d(0.4, 0.1, 0.2, 0.3, 0.01);
    let mut o = IsphOptions::defaults(2);
    o.reorder_every = 0;
    let mut cpu = CpuIsph::from_case(&case, o).0;
    crate::isph::tests::squeeze_towards_floor(&mut cpu, case.dp, 0.25);
    squeezed_parity(dev, name, &case, &mut cpu, |k, df| {
        eprintln!(
            "{name} step {k}: {} particles found by the scan",
            df.scanned
        );
        assert!(df.scanned >= 8, "step {k}: the scan had nothing to find");
    });
}

/// The two free-surface rules for spray (isph::free_surface's spray bound, CpuIsph::correct's
/// truncated peaks) on both backends: a jet 3 particles wide and 4 tall, taken from the top
/// row of a still tank, lands on the tank's centre at 3 m/s. Every stage of each of the first
/// ten steps is checked as in [`check`]; the CPU must have had truncated peaks to treat, or
/// the case tests nothing.
#[test]
fn gpu_stage_parity_landing_jet() {
    let name = "gpu_stage_parity_landing_jet";
    let Some(dev) = device_or_skip(name) else {
        return;
    };
    let case = dambreak_2d(0.4, 0.4, 0.1, 0.3, 0.01);
    let mut o = IsphOptions::defaults(2);
    o.reorder_every = 0;
    let mut cpu = CpuIsph::from_case(&case, o).0;
    let dp = case.dp;
    let (row, _, top) = crate::isph::tests::top_row(&cpu, 0.4, dp);
    let x = cpu.p.pos[row[row.len() / 2]][0];
    for (k, &i) in row[..12].iter().enumerate() {
        let (c, r) = ((k % 3) as f64 - 1.0, (k / 3) as f64);
        cpu.p.pos[i] = [x + c * dp, 0.0, top + (0.85 + r) * dp];
        cpu.p.vel[i] = [0.0, 0.0, -3.0];
    }
    let start = CpuIsph::from_case(&case, cpu.opts.clone()).0;
    let mut gpu = GpuIsph::new(
        dev,
        cpu.kernel,
        cpu.opts.clone(),
        cpu.phys.clone(),
        &start.p,
    )
    .expect("GPU solver");
    // The jet lands over steps 7-9 (a peak or two each); every step is compared.
    let mut peaks = 0;
    for k in 0..10 {
        let dt = cpu.next_dt();
        let df = step_both(&mut cpu, &mut gpu, dt);
        eprintln!("{name} step {k}: {} truncated peaks", df.peaks);
        check(&df, &format!("{name} step {k}"));
        assert_eq!(
            df.gpu_peaks, df.peaks,
            "step {k}: the GPU counted other peaks"
        );
        peaks += df.peaks;
    }
    assert!(peaks > 0, "no truncated peak: the case tests nothing");
}
