//! GPU against CPU on the hard cases: boundary motion (the lid-driven cavity, the moving square,
//! the tilted tank) and enclosed flows (the first two), stepped side by side on coarse
//! versions of the shipped cases (lavapipe is 10–20× slower than the CPU).
//!
//! Tolerances. One step's stages agree to f32 rounding (`gpu::tests`: positions 1e-5 dp, local
//! sums 1e-5, pressures 1e-3 of max|p| after solves to tol = 1e-5). Over N steps the pressure
//! difference of each solve enters the velocity through Δt ∇Δp/ρ0, and the positions through
//! Δt times that; the flows here are smooth and not chaotic over the compared interval (tens of
//! steps), so the differences grow at most linearly: after N ≈ 30 steps ≲ 30 × 1e-3 of the
//! pressure-driven velocity change, i.e. velocities within 1e-2 of the speed scale U.
//! Positions: GenCase's lattice puts the first fluid row exactly dp from the walls, where the
//! wall clamp's reach test r² < dp² is decided by the rounding of r² (`gpu::tests`: "one within
//! that of dp"); a flip there changes that particle's velocity in the first step by at most its
//! normal component and its position by Δt/2 times that, ≤ 0.5 × 0.2 dp × (u_n/U) for the
//! CFL-limited step (the cavity's corner particle: 0.06 U, 6e-3 dp after step 1). So positions
//! within 2e-2 dp: that flip plus the linear growth above (N Δt · 1e-2 U ≤ 1e-2 dp). The
//! velocity difference such a flip leaves is damped by the next solves (the cavity: 6e-2 U after
//! step 1, 2e-3 U after 30). Pressures are compared in relative L2 over the fluid at 2e-2 (twice
//! the 100-step dam-break bound of `gpu::tests`, as in its end-to-end run): ISPH's pressure
//! answers the position differences through ∇·u*/Δt. The moving particles themselves are
//! placed by the same f64 motion on both sides and only rounded to f32 cell offsets on the
//! device: 1e-5 dp. The force on the moving square sums ~10³ pair terms over the same pairs with
//! the compared pressures: within 2e-2 of its largest magnitude (the pressure tolerance); the
//! cavity's lid force is printed, not checked — its pressure part is the small difference of
//! the level under a one-sided wall and follows the first-step flip above for a few steps.

use std::path::{Path, PathBuf};

use crate::case::Case;
use crate::isph::{setup, CpuIsph};

use super::{device_or_skip, GpuDevice, GpuIsph, ResidualMode};

fn example(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("examples_dsph")
        .join(rel)
}

/// A shipped Def generated at `dp` (the case file path, without extension) in a fresh folder.
fn generated(def: &Path, dp: f64, tag: &str) -> (PathBuf, PathBuf) {
    let dir = std::env::temp_dir().join(format!("isph_gpu_hard_{tag}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let (path, _) = crate::cli::gencase::generate_case(def, Some(dp), &dir).expect("gencase");
    (path, dir)
}

fn load(def: &Path, dp: f64, tag: &str) -> Case {
    let (path, dir) = generated(def, dp, tag);
    let case = Case::load(&path).expect("load");
    let _ = std::fs::remove_dir_all(&dir);
    case
}

/// Both solvers with the case's options (`cs`: C_s shifting instead, as `IsphShiftCs`); the
/// CPU does not re-sort its fluid (results are compared particle by particle in the initial
/// numbering).
fn solvers(dev: GpuDevice, case: &Case, cs: Option<f64>) -> (CpuIsph, GpuIsph) {
    solvers_with(dev, case, cs, false)
}

/// [`solvers`], with `wall_source` for [`IsphOptions::ppe_wall_velocity`].
///
/// [`IsphOptions::ppe_wall_velocity`]: crate::isph::options::IsphOptions::ppe_wall_velocity
fn solvers_with(
    dev: GpuDevice,
    case: &Case,
    cs: Option<f64>,
    wall_source: bool,
) -> (CpuIsph, GpuIsph) {
    let mut o = setup::options_for(case);
    o.reorder_every = 0;
    o.ppe_wall_velocity = wall_source;
    if let Some(c) = cs {
        o.shift = crate::isph::options::ShiftForm::ConstantCs(c);
        // Without the clamp's r² = dp² ties (see the module doc), which C_s shifting would
        // amplify (see `gpu_cavity_cs_shifting_taylor_correction_matches_cpu`).
        o.wall_clamp = false;
    }
    let cpu = CpuIsph::from_case(case, o).0;
    assert!(cpu.motion.is_some(), "{}: a moving case", case.name);
    let mut gpu = GpuIsph::new(dev, cpu.kernel, cpu.opts.clone(), cpu.phys.clone(), &cpu.p)
        .expect("GPU solver");
    gpu.set_motion(cpu.motion.clone());
    (cpu, gpu)
}

fn d3(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

fn n3(a: &[f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

/// What `steps` side-by-side steps measured.
#[derive(Debug, Default)]
struct Compared {
    /// Largest |Δr| of the moving boundary particles, in dp, over all steps.
    moving_pos: f64,
    /// At the end: largest |Δr| of the fluid in dp, largest |Δu| over the speed scale, and
    /// the pressure difference in relative L2 over the fluid.
    pos: f64,
    vel: f64,
    press_l2: f64,
    /// Largest body-force difference relative to the CPU's largest force over the run.
    force: f64,
    max_force: f64,
    /// Steps in which both found no free surface / in which they disagreed on it.
    enclosed_steps: usize,
    fs_mismatch: usize,
    iters: (usize, usize),
}

fn step_both(cpu: &mut CpuIsph, gpu: &mut GpuIsph, steps: usize, speed: f64) -> Compared {
    let mut c = Compared::default();
    let moving: Vec<usize> = cpu
        .motion
        .as_ref()
        .map(|m| m.particle_indices().collect())
        .unwrap_or_default();
    let mut g = cpu.p.clone();
    let mut forces = Vec::new();
    for _ in 0..steps {
        let dt = cpu.next_dt();
        let rc = cpu.step(dt).expect("cpu step");
        // Same time step: the GPU's own rule would differ by the f32 speed in its last digits.
        let rg = gpu.step(dt).expect("gpu step");
        c.iters.0 += rc.ppe.map_or(0, |s| s.iterations);
        c.iters.1 += rg.ppe.map_or(0, |s| s.iterations);
        if rc.n_free_surface == 0 && rg.n_free_surface == 0 {
            c.enclosed_steps += 1;
        }
        c.fs_mismatch += (rc.n_free_surface != rg.n_free_surface) as usize;
        assert_eq!(rc.block_forces.len(), rg.block_forces.len());
        for (a, b) in rc.block_forces.iter().zip(&rg.block_forces) {
            assert_eq!(a.reference, b.reference);
            let tot = |f: &crate::isph::BlockForce| {
                std::array::from_fn::<f64, 3, _>(|k| f.pressure[k] + f.viscous[k])
            };
            forces.push((tot(a), tot(b)));
        }
        gpu.download(&mut g).expect("download");
        for &i in &moving {
            c.moving_pos = c.moving_pos.max(d3(&g.pos[i], &cpu.p.pos[i]) / cpu.phys.dp);
        }
    }
    c.max_force = forces.iter().map(|f| n3(&f.0)).fold(0.0, f64::max);
    c.force = forces.iter().map(|(a, b)| d3(a, b)).fold(0.0, f64::max)
        / c.max_force.max(f64::MIN_POSITIVE);
    let (nb, n) = (cpu.p.n_bound, cpu.p.len());
    assert_eq!(g.len(), n, "no particle may leave");
    let fl = nb..n;
    c.pos = fl
        .clone()
        .map(|i| d3(&g.pos[i], &cpu.p.pos[i]))
        .fold(0.0, f64::max)
        / cpu.phys.dp;
    c.vel = fl
        .clone()
        .map(|i| d3(&g.vel[i], &cpu.p.vel[i]))
        .fold(0.0, f64::max)
        / speed;
    let num: f64 = fl
        .clone()
        .map(|i| (g.press[i] - cpu.p.press[i]).powi(2))
        .sum();
    let den: f64 = fl.map(|i| cpu.p.press[i].powi(2)).sum();
    c.press_l2 = (num / den).sqrt();
    c
}

fn check(c: &Compared, what: &str) {
    eprintln!("{what}: {c:?}");
    assert!(
        c.moving_pos < 1e-5,
        "{what}: moving walls differ by {} dp",
        c.moving_pos
    );
    assert_eq!(c.fs_mismatch, 0, "{what}: free-surface counts differ");
    assert!(
        c.pos < 2e-2,
        "{what}: fluid positions differ by {} dp",
        c.pos
    );
    assert!(c.vel < 1e-2, "{what}: velocities differ by {} U", c.vel);
    assert!(
        c.press_l2 < 2e-2,
        "{what}: pressures differ: rel L2 {}",
        c.press_l2
    );
}

/// The lid-driven cavity at 20 across (400 fluid particles), 30 steps (t = 0.3 s, the
/// vortex forming under the lid): an enclosed flow driven by a moving wall.
#[test]
fn gpu_cavity_moving_lid_enclosed_matches_cpu() {
    cavity("gpu_cavity_moving_lid_enclosed_matches_cpu", None, 30);
}

/// The same with C_s shifting (`IsphShiftCs=0.5`, the Taylor–Green case's): the Taylor
/// velocity correction runs on both sides. C_s shifting moves every particle by up to 0.2 dp a
/// step whatever Δt, a map of the positions that amplifies differences (measured here, without
/// the wall clamp: f32-level 4e-7 dp after one step, 4e-6 dp after 9, then ×1.5 a step to
/// 0.09 dp after 33), so the clamp is off (its first-step ties would seed 3e-3 dp) and 12 steps
/// are compared, at f32 level with a margin for that growth: positions 1e-4 dp, velocities
/// 1e-4 U, pressures 1e-3 (rel L2). The correction itself is up to (δr·∇)u ≈ 0.2 dp × U/dp
/// under the lid, so a missing or wrong one shows by orders of magnitude.
#[test]
fn gpu_cavity_cs_shifting_taylor_correction_matches_cpu() {
    let c = cavity(
        "gpu_cavity_cs_shifting_taylor_correction_matches_cpu",
        Some(0.5),
        12,
    );
    assert!(c.pos < 1e-4, "positions differ by {} dp", c.pos);
    assert!(c.vel < 1e-4, "velocities differ by {} U", c.vel);
    assert!(c.press_l2 < 1e-3, "pressures differ: rel L2 {}", c.press_l2);
}

fn cavity(name: &str, cs: Option<f64>, steps: usize) -> Compared {
    let Some(dev) = device_or_skip(name) else {
        return Compared::default();
    };
    let case = load(
        &example("06_LidDrivenCavity/LidDrivenCavity_Def.xml"),
        0.05,
        name,
    );
    let (mut cpu, mut gpu) = solvers(dev, &case, cs);
    let c = step_both(&mut cpu, &mut gpu, steps, 1.0);
    assert!(
        cpu.enclosed && gpu.is_enclosed(),
        "{name}: the flow is enclosed"
    );
    assert_eq!(c.enclosed_steps, steps, "{name}: every step pinned");
    check(&c, name);
    c
}

/// SPHERIC Test 6 at dp = 0.25 (4 particles across the square), through the start of its
/// acceleration: enclosed, a moving body, and its force.
#[test]
fn gpu_moving_square_force_matches_cpu() {
    moving_square("gpu_moving_square_force_matches_cpu", None);
}

/// The same with the f64 residual on the CPU (adapters without `SHADER_F64`): the pinned
/// system's right-hand side and second solve go through the host copy of the iterate.
#[test]
fn gpu_moving_square_force_matches_cpu_host_residual() {
    moving_square(
        "gpu_moving_square_force_matches_cpu_host_residual",
        Some(ResidualMode::Host),
    );
}

/// The same with the walls' own velocity in the PPE source (`-isph_wallsrc:wall`): the moving
/// body's particles then enter ∇·u* at U, the mirror's 2U − ū no longer.
#[test]
fn gpu_moving_square_force_matches_cpu_wall_source() {
    moving_square_with(
        "gpu_moving_square_force_matches_cpu_wall_source",
        None,
        true,
    );
}

fn moving_square(name: &str, mode: Option<ResidualMode>) {
    moving_square_with(name, mode, false);
}

fn moving_square_with(name: &str, mode: Option<ResidualMode>, wall_source: bool) {
    let Some(dev) = device_or_skip(name) else {
        return;
    };
    let case = load(&example("05_MovingSquare/MovingSquare_Def.xml"), 0.25, name);
    let (mut cpu, mut gpu) = solvers_with(dev, &case, None, wall_source);
    if let Some(m) = mode {
        gpu.set_residual_mode(m).expect("residual mode");
    }
    let c = step_both(&mut cpu, &mut gpu, 20, 1.0);
    assert!(
        cpu.enclosed && gpu.is_enclosed(),
        "{name}: the flow is enclosed"
    );
    check(&c, name);
    assert!(c.max_force > 0.0, "{name}: the fluid pushes the body");
    assert!(
        c.force < 2e-2,
        "{name}: forces differ by {} of max",
        c.force
    );
}

/// The tilted tank of tests/sloshing_2d.rs at dp = 0.02: a moving container with a free
/// surface (no pinning; the moving walls' acceleration enters the wall rows).
#[test]
fn gpu_tilted_tank_free_surface_matches_cpu() {
    let name = "gpu_tilted_tank_free_surface_matches_cpu";
    let Some(dev) = device_or_skip(name) else {
        return;
    };
    let case = load(
        &example("04_Sloshing/CaseSloshingTilt2D_Def.xml"),
        0.02,
        "tilt",
    );
    let (mut cpu, mut gpu) = solvers(dev, &case, None);
    // √(g H) of the 0.1 m layer.
    let c = step_both(&mut cpu, &mut gpu, 30, (9.81f64 * 0.1).sqrt());
    assert!(
        !cpu.enclosed && !gpu.is_enclosed(),
        "{name}: a free surface"
    );
    assert_eq!(c.enclosed_steps, 0, "{name}: nothing pinned");
    check(&c, name);
}

/// `isph run -gpu` on a coarse moving square runs on the GPU (Run.out names the adapter and
/// does not fall back) and writes the body force as the CPU run does.
#[test]
fn gpu_run_moving_square_runs_on_the_gpu() {
    let name = "gpu_run_moving_square_runs_on_the_gpu";
    let Some(dev) = device_or_skip(name) else {
        return;
    };
    drop(dev);
    use crate::run::DeviceChoice;
    let (case, dir) = generated(
        &example("05_MovingSquare/MovingSquare_Def.xml"),
        0.25,
        "run",
    );
    let run = |out: &Path, device| {
        let mut cfg = crate::run::RunConfig::new(&case, out);
        cfg.quiet = true;
        cfg.progress = false;
        cfg.tmax = Some(0.3);
        cfg.tout = Some(0.1);
        cfg.device = device;
        crate::run::run(&cfg).expect("run")
    };
    let (oc, og) = (dir.join("cpu"), dir.join("gpu"));
    let sc = run(&oc, DeviceChoice::Cpu);
    let sg = run(&og, DeviceChoice::Gpu(None));
    let log = std::fs::read_to_string(og.join("Run.out")).expect("Run.out");
    assert!(log.contains("Device=\"GPU 0: "), "Run.out:\n{log}");
    assert!(!log.contains("no GPU used"), "Run.out:\n{log}");
    assert!(log.contains("PPE on the GPU"), "Run.out:\n{log}");
    assert!(sg.sim_time >= 0.3 - 1e-9);
    // Both runs' BlockForces.csv: the same rows, forces within the parity above (the GPU picks
    // its own time steps from its f32 speeds, so rows are matched by step; their times agree to
    // the last digits printed here or close to them).
    let rows = |d: &Path| -> Vec<(f64, f64)> {
        let s = std::fs::read_to_string(d.join("BlockForces.csv")).expect("BlockForces.csv");
        s.lines()
            .skip(1)
            .map(|l| {
                let f: Vec<&str> = l.split(';').collect();
                (f[0].parse().unwrap(), f[10].parse().unwrap())
            })
            .collect()
    };
    let (rc, rg) = (rows(&oc), rows(&og));
    assert_eq!(
        rc.len(),
        rg.len(),
        "same steps ({} / {})",
        sc.steps,
        sg.steps
    );
    let fmax = rc.iter().map(|r| r.1.abs()).fold(0.0, f64::max);
    let worst = rc
        .iter()
        .zip(&rg)
        .map(|(a, b)| (a.1 - b.1).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "{name}: {} rows, max |Fx| {fmax:.4e}, max difference {worst:.3e}",
        rc.len()
    );
    assert!(fmax > 0.0);
    assert!(worst < 2e-2 * fmax, "F_x differs by {worst} of {fmax}");
    let _ = std::fs::remove_dir_all(&dir);
}
