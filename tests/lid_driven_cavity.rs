//! Lid-driven cavity (spec/isph.md §13.6) from `examples_dsph/06_LidDrivenCavity`: a unit
//! square of fluid under a lid sliding at U = 1, no-slip walls (mDBC `SlipMode=2`, the mirrored
//! wall velocity of the Adami boundary), no gravity, no free surface, so the PPE takes the
//! enclosed (pinned) path. The lid is a long moving block driven by `<mvrect>`: its particles
//! slide over the side walls' top ends and most of it lies far from the fluid.
//!
//! Reference: Ghia, Ghia & Shin (1982), Tables I and II — u on the vertical centre line and v
//! on the horizontal one at steady state — in `Ghia1982_centrelines.txt` next to the case.
//! The profiles are sampled as MeasureTool does (Wendland kernel of the run's h, Shepard
//! normalisation) over the fluid and the wall particles with the velocity the fluid sees on
//! them (the no-slip mirror 2 v_w − ū), so points within a kernel support of a wall are not
//! biased towards the interior. The errors are taken over Ghia's interior points (the wall
//! rows are the boundary conditions, not results), relative to U.
//!
//! The CI tests run Re = 100 at 40 particles across to t = 10 s and Re = 1000 at the same
//! spacing to t = 40 s; `tools/validate_cavity.sh
//! [Re] [dp] [tmax]` runs the ignored `cavity_validate` with those settings, prints the
//! convergence to steady state and the errors, and plots the profiles (docs/validation.md);
//! with `ISPH_CAVITY_GPU=1` it steps the GPU solver instead (`isph run -gpu`'s, lavapipe
//! included), whose state is copied back at the checks, and with `ISPH_CAVITY_WCSPH=1` it runs
//! the ignored `cavity_wcsph`, the WCSPH mode on the same case.

use std::path::{Path, PathBuf};
use std::time::Instant;

use isph::case::{BlockKind, Case, Viscosity};
use isph::isph::{setup, CpuIsph};
use isph::post::measuretool::interp::{interpolate, CellGrid, KcRule, Kernel};
use isph::sph::state::Particles;

const U_LID: f64 = 1.0;
const SIDE: f64 = 1.0;

fn case_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples_dsph/06_LidDrivenCavity")
}

/// Ghia's interior centre-line points for one Reynolds number: (y, u) on x = 0.5 and (x, v)
/// on y = 0.5.
struct Reference {
    u: Vec<(f64, f64)>,
    v: Vec<(f64, f64)>,
}

fn reference(re: u32) -> Reference {
    let path = case_dir().join("Ghia1982_centrelines.txt");
    let text = std::fs::read_to_string(&path).expect("Ghia table");
    let col = match re {
        100 => 2,
        1000 => 3,
        _ => panic!(
            "{}: Ghia's tables here hold Re = 100 and 1000, not {re}",
            path.display()
        ),
    };
    let mut r = Reference {
        u: Vec::new(),
        v: Vec::new(),
    };
    for (n, line) in text.lines().enumerate() {
        if line.starts_with('#') || line.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = line.split_whitespace().collect();
        let num = |k: usize| -> f64 {
            f.get(k)
                .and_then(|s| s.parse().ok())
                .unwrap_or_else(|| panic!("{}:{}: expected 4 columns", path.display(), n + 1))
        };
        let (c, val) = (num(1), num(col));
        if c <= 0.0 || c >= SIDE {
            continue; // wall rows
        }
        match f[0] {
            "u" => r.u.push((c, val)),
            "v" => r.v.push((c, val)),
            k => panic!(
                "{}:{}: line kind {k:?}, expected u or v",
                path.display(),
                n + 1
            ),
        }
    }
    assert_eq!((r.u.len(), r.v.len()), (15, 15), "Ghia's interior points");
    r
}

/// The case at spacing `dp` and Reynolds number `re` (ν = U L / Re replaces the case's Visco,
/// as DualSPHysics's `-viscolam` would).
fn load(def: &Path, dp: f64, re: f64) -> Case {
    // One folder per call: the tests run in parallel threads of one process, at the same dp.
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let k = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!(
        "isph_cavity_{}_{k}_{dp}_re{re}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    let (path, _) = isph::cli::gencase::generate_case(def, Some(dp), &dir).expect("gencase");
    let mut case = Case::load(&path).expect("load");
    let _ = std::fs::remove_dir_all(&dir);
    case.params.viscosity = Viscosity::Laminar {
        nu: U_LID * SIDE / re,
    };
    case
}

/// Latest time at which the lid still covers the cavity and the kernel support around the
/// side walls' top ends: the upstream end of the moving block must stay left of the left wall
/// surface (x = dp/2) by more than the support.
fn lid_covers_until(case: &Case, support: f64) -> f64 {
    let mv = case
        .blocks
        .iter()
        .find(|b| b.kind == BlockKind::Moving)
        .expect("a moving lid");
    let xmin = (0..case.n_bound())
        .filter(|&i| case.idp[i] >= mv.begin && case.idp[i] < mv.begin + mv.count)
        .map(|i| case.pos[i][0])
        .fold(f64::INFINITY, f64::min);
    (0.5 * case.dp - support - xmin) / U_LID
}

/// Velocities sampled on the centre lines: u on x = 0.5 at heights `zs`, v on z = 0.5 at
/// abscissae `xs` (cavity coordinates, the wall surfaces at 0 and 1).
/// `seen`: the velocity the fluid sees on each wall particle (the last boundary sweep).
fn sample(
    p: &Particles,
    seen: &[[f64; 3]],
    dp: f64,
    h: f64,
    zs: &[f64],
    xs: &[f64],
) -> (Vec<f64>, Vec<f64>) {
    let nb = p.n_bound;
    let vel = |i: usize| if i < nb { seen[i] } else { p.vel[i] };
    let n = p.len();
    let chan = [
        (0..n).map(|i| vel(i)[0]).collect::<Vec<f64>>(),
        (0..n).map(|i| vel(i)[2]).collect::<Vec<f64>>(),
    ];
    let vol = vec![dp * dp; n];
    let kernel = Kernel::new(h, true);
    let grid = CellGrid::new(&p.pos, kernel.radius(), true);
    // Particle coordinates are the cavity's plus dp/2 (the wall surfaces).
    let o = 0.5 * dp;
    let pu: Vec<[f64; 3]> = zs.iter().map(|&z| [0.5 + o, 0.0, z + o]).collect();
    let pv: Vec<[f64; 3]> = xs.iter().map(|&x| [x + o, 0.0, 0.5 + o]).collect();
    let (_, u) = interpolate(&grid, &kernel, &vol, &chan[..1], &pu, KcRule::default());
    let (_, v) = interpolate(&grid, &kernel, &vol, &chan[1..], &pv, KcRule::default());
    (u.into_iter().next().unwrap(), v.into_iter().next().unwrap())
}

#[derive(Clone, Copy, Debug)]
struct Errors {
    linf: f64,
    rms: f64,
    linf_u: f64,
    linf_v: f64,
}

fn errors(re: &Reference, u: &[f64], v: &[f64]) -> Errors {
    let du: Vec<f64> = re.u.iter().zip(u).map(|(r, x)| (x - r.1) / U_LID).collect();
    let dv: Vec<f64> = re.v.iter().zip(v).map(|(r, x)| (x - r.1) / U_LID).collect();
    let amax = |d: &[f64]| d.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let all: Vec<f64> = du.iter().chain(&dv).copied().collect();
    Errors {
        linf: amax(&all),
        rms: (all.iter().map(|x| x * x).sum::<f64>() / all.len() as f64).sqrt(),
        linf_u: amax(&du),
        linf_v: amax(&dv),
    }
}

struct Outcome {
    /// (t, largest change of the sampled profiles since the previous check / U, errors).
    history: Vec<(f64, f64, Errors)>,
    /// u on x = 0.5 and v on z = 0.5 at z, x = 0, 0.01, …, 1.
    u_line: Vec<f64>,
    v_line: Vec<f64>,
    err: Errors,
    /// Closest approach of a fluid particle to a wall particle row (units of dp).
    closest_wall: f64,
    n_fluid: usize,
    n_bound: usize,
    steps: u64,
    wall_s: f64,
    sweeps_s: f64,
    neighbours_s: f64,
    /// Neighbour pairs listed in the last step.
    pairs: usize,
}

/// Runs the cavity at `dp` and Reynolds number `re` to `tmax`, sampling every `every` s.
fn run(def: &Path, dp: f64, re_num: u32, tmax: f64, every: f64) -> Outcome {
    let re = reference(re_num);
    let case = load(def, dp, re_num as f64);
    setup::check_supported(&case).expect("supported");
    let mut opts = setup::options_for(&case);
    // `ISPH_CAVITY_DENSRC` overrides the case's `IsphDensitySource` (as `-isph_densrc` would).
    if let Ok(a) = std::env::var("ISPH_CAVITY_DENSRC") {
        opts.density_source = a.parse().expect("ISPH_CAVITY_DENSRC: a number");
    }
    // `ISPH_CAVITY_WALLSRC=wall` puts the walls' own velocity in the PPE source (as
    // `-isph_wallsrc:wall` would).
    if let Ok(w) = std::env::var("ISPH_CAVITY_WALLSRC") {
        opts.ppe_wall_velocity = match w.as_str() {
            "wall" => true,
            "mirror" => false,
            _ => panic!("ISPH_CAVITY_WALLSRC: mirror or wall, not {w}"),
        };
    }
    let h = case.h;
    let (mut s, _) = CpuIsph::from_case(&case, opts);
    let mut gpu = (std::env::var("ISPH_CAVITY_GPU").as_deref() == Ok("1")).then(|| {
        let mut g = isph::gpu::try_new_gpu(s.kernel, s.opts.clone(), s.phys.clone(), &s.p)
            .expect("ISPH_CAVITY_GPU=1: a GPU solver");
        g.set_motion(s.motion.clone());
        eprintln!("on the GPU: {}", g.adapter());
        g
    });
    let covers = lid_covers_until(&case, s.kernel.support);
    assert!(
        tmax <= covers + 1e-9,
        "{}: the lid (LidRun) covers the cavity until t = {covers:.2} s, not {tmax} s",
        def.display()
    );
    let n_fluid = s.p.n_fluid();
    let centroid_z = |s: &CpuIsph| {
        s.p.pos[s.p.n_bound..].iter().map(|p| p[2]).sum::<f64>() / s.p.n_fluid() as f64
    };
    let z0 = centroid_z(&s);
    let zs: Vec<f64> = re.u.iter().map(|p| p.0).collect();
    let xs: Vec<f64> = re.v.iter().map(|p| p.0).collect();
    // Wall particle centres: sides at x = 0 and 1 + dp, floor at z = 0, lid from z = 1 + dp.
    let dp = case.dp;
    let inside = |p: &[f64; 3]| p[0] > 0.0 && p[0] < SIDE + dp && p[2] > 0.0 && p[2] < SIDE + dp;
    let mut closest_wall = f64::INFINITY;
    let t0 = Instant::now();
    let (mut sweeps_s, mut neighbours_s) = (0.0, 0.0);
    let mut history = Vec::new();
    let mut last: Option<(Vec<f64>, Vec<f64>)> = None;
    let mut last_seen: Vec<[f64; 3]>;
    let mut t_next = every.min(tmax);
    let trace = std::env::var("ISPH_CAVITY_TRACE").as_deref() == Ok("1");
    loop {
        while s.time < t_next - 1e-12 {
            let rep = match gpu.as_mut() {
                Some(g) => {
                    let dt = g.next_dt().min(t_next - g.time);
                    let rep = g.step(dt).expect("GPU step");
                    s.time = g.time;
                    s.nstep = g.nstep;
                    rep
                }
                None => {
                    let dt = s.next_dt().min(t_next - s.time);
                    s.step(dt).expect("step")
                }
            };
            if trace {
                let ppe = rep.ppe.as_ref();
                let (it, res, ok) = ppe.map_or((0, 0.0, true), |p| {
                    (p.iterations, p.rel_residual, p.converged)
                });
                if rep.max_speed > 1.02 * U_LID || !ok || it > 60 {
                    eprintln!(
                        "    step {} t = {:.4}: dt {:.2e}, fastest {:.3} U, max accel {:.3e}, PPE {it} it, res {res:.1e}{}",
                        s.nstep, s.time, rep.dt, rep.max_speed / U_LID, rep.max_accel,
                        if ok { "" } else { " NOT CONVERGED" }
                    );
                }
            }
            assert_eq!(rep.n_free_surface, 0, "t = {}: enclosed flow", s.time);
            assert!(
                rep.excluded.is_empty(),
                "t = {}: {:?}",
                s.time,
                rep.excluded
            );
            sweeps_s += rep.timings.sweeps;
            neighbours_s += rep.timings.neighbours;
            // The GPU's particles are checked at the checks only (each look is a copy back).
            let at_check = s.time >= t_next - 1e-12;
            if let (Some(g), true) = (gpu.as_mut(), at_check) {
                g.download(&mut s.p).expect("download");
            }
            if gpu.is_some() && !at_check {
                continue;
            }
            for p in &s.p.pos[s.p.n_bound..] {
                assert!(inside(p), "t = {}: fluid at {p:?} left the cavity", s.time);
                let gap = p[0].min(SIDE + dp - p[0]).min(p[2]).min(SIDE + dp - p[2]);
                closest_wall = closest_wall.min(gap);
            }
        }
        let seen = match gpu.as_ref() {
            Some(g) => g.read_boundary_sweep().expect("read back").vel,
            None => s.stage_boundary().vel.clone(),
        };
        let (u, v) = sample(&s.p, &seen, dp, h, &zs, &xs);
        let change = last.as_ref().map_or(f64::NAN, |(lu, lv)| {
            u.iter()
                .zip(lu)
                .chain(v.iter().zip(lv))
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs() / U_LID))
        });
        let e = errors(&re, &u, &v);
        // The fastest fluid particle and where it is: a burst of noise shows here first.
        let (vmax, at) = s.p.vel[s.p.n_bound..]
            .iter()
            .zip(&s.p.pos[s.p.n_bound..])
            .map(|(v, p)| ((v[0] * v[0] + v[2] * v[2]).sqrt(), [p[0], p[2]]))
            .fold((0.0f64, [0.0; 2]), |m, x| if x.0 > m.0 { x } else { m });
        eprintln!(
            "  t = {:5.1} s: change since last {:.4} U; Linf {:.4} (u {:.4}, v {:.4}), RMS {:.4} U; \
             fluid centroid {:+.2} dp; fastest {:.2} U at ({:.3}, {:.3})",
            s.time,
            change,
            e.linf,
            e.linf_u,
            e.linf_v,
            e.rms,
            (centroid_z(&s) - z0) / case.dp,
            vmax / U_LID,
            at[0],
            at[1]
        );
        history.push((s.time, change, e));
        last = Some((u, v));
        last_seen = seen;
        if t_next >= tmax - 1e-12 {
            break;
        }
        t_next = (t_next + every).min(tmax);
    }
    assert_eq!(
        s.p.n_fluid(),
        n_fluid,
        "no fluid particle may leave the cavity"
    );
    let (u, v) = last.unwrap();
    // Dense profiles for the plot.
    let line: Vec<f64> = (0..=100).map(|k| k as f64 / 100.0).collect();
    let (u_line, v_line) = sample(&s.p, &last_seen, dp, h, &line, &line);
    let pairs = match gpu.as_ref() {
        Some(g) => g.read_neighbours().expect("read back").pairs(),
        None => s.stage_neighbours().pairs(),
    };
    Outcome {
        err: errors(&re, &u, &v),
        u_line,
        v_line,
        closest_wall: closest_wall / dp,
        history,
        n_fluid,
        n_bound: s.p.n_bound,
        steps: s.nstep,
        wall_s: t0.elapsed().as_secs_f64(),
        sweeps_s,
        neighbours_s,
        pairs,
    }
}

fn report(dp: f64, re: u32, o: &Outcome) {
    eprintln!(
        "Re {re}, dp {dp} ({} across): {} fluid, {} boundary particles, {} steps, {:.1} s wall \
         (neighbours {:.1} s, sweeps {:.1} s); {} neighbour pairs; closest fluid-wall \
         approach {:.2} dp",
        (SIDE / dp).round(),
        o.n_fluid,
        o.n_bound,
        o.steps,
        o.wall_s,
        o.neighbours_s,
        o.sweeps_s,
        o.pairs,
        o.closest_wall
    );
    eprintln!(
        "errors against Ghia et al. (1982), interior points, relative to U: Linf {:.4} \
         (u {:.4}, v {:.4}), RMS {:.4}",
        o.err.linf, o.err.linf_u, o.err.linf_v, o.err.rms
    );
}

/// Re = 100 at 40 particles across to t = 10 s (about 15 s in release on two cores).
/// Measured (docs/validation.md, with the case's `IsphDensitySource` = 0.05): Linf 0.015 U,
/// RMS 0.0065 U, the profiles changing by 0.010 U over the last 2 s; 30 across 0.023 U and 100
/// across 0.01 U at t = 20 s.
/// Bounds: Linf < 0.03 U, RMS < 0.015 U — twice the measurement, since the sampled profiles
/// carry about 0.01 U of particle noise between checks. Without the density source the case
/// fails them (Linf 0.050, RMS 0.030 U: the volume drift), and so does the wall velocity
/// without the no-slip mirror (`SlipMode=1`: Linf 0.082 U, the flow under the lid too slow);
/// a still or free-slip lid by far (no drive: the profiles stay near 0). Steady: less than
/// 0.02 U change over the last 2 s. No fluid particle may come closer than 0.3 dp to a wall
/// row (measured 0.62 dp): the clamp and the shifting need the normals of the lid particles
/// that slide in over the cavity, which were dry at the start.
#[test]
fn cavity_re100_40_across_follows_ghia() {
    let dp = 0.025;
    let def = case_dir().join("LidDrivenCavity_Def.xml");
    let case = load(&def, dp, 100.0);
    assert_eq!(
        setup::options_for(&case).slip,
        isph::isph::options::SlipMode::NoSlip
    );
    assert_eq!(setup::options_for(&case).density_source, 0.05);
    let o = run(&def, dp, 100, 10.0, 2.0);
    report(dp, 100, &o);
    assert!(o.err.linf < 0.03 && o.err.rms < 0.015, "{:?}", o.err);
    let last_change = o.history.last().unwrap().1;
    assert!(last_change < 0.02, "not steady: {last_change} U over 2 s");
    assert!(
        o.closest_wall > 0.3,
        "fluid {} dp from a wall",
        o.closest_wall
    );
}

/// Re = 1000 at 40 particles across to t = 40 s (about 60 s in release on two cores): the
/// case that stopped at t ≈ 4 s when the projection alone let the fluid's volume drift away
/// from the lid (docs/decisions.md, "Density-invariance source term"). Measured: Linf 0.136 U,
/// RMS 0.075 U at 40 s, still falling by 0.015 U every 4 s (40 across under-resolves Re = 1000:
/// 0.077 U at 67 across, 0.025 U at 100 across, docs/validation.md).
/// Bounds: Linf < 0.18 U, RMS < 0.10 U — the measurement plus a third, for the particle noise
/// of the profiles (0.01 U) and the flow's slow approach to its steady state; the profiles at
/// t = 20 s (Linf 0.23 U) or a run that stops fail them. No fluid particle may come closer
/// than 0.3 dp to a wall row (measured 0.67 dp).
#[test]
fn cavity_re1000_40_across_runs_and_approaches_ghia() {
    let dp = 0.025;
    let def = case_dir().join("LidDrivenCavity_Def.xml");
    let o = run(&def, dp, 1000, 40.0, 4.0);
    report(dp, 1000, &o);
    assert!(o.err.linf < 0.18 && o.err.rms < 0.10, "{:?}", o.err);
    assert!(
        o.closest_wall > 0.3,
        "fluid {} dp from a wall",
        o.closest_wall
    );
}

/// The lid drawn for 40 s of travel (over 6600 particles, most far from the fluid) against
/// the same case with a lid for 2 s: the steps must cost about the same, since walls with no
/// fluid in reach get no neighbour list (`CellGrid::neighbours_wet`). Prints both;
/// `tools/cavity_lid_cost.sh`.
#[test]
#[ignore]
fn cavity_long_lid_cost() {
    let dp: f64 = env_or("ISPH_CAVITY_DP", 0.025);
    let tmax: f64 = env_or("ISPH_CAVITY_TMAX", 1.5);
    let def = case_dir().join("LidDrivenCavity_Def.xml");
    let text = std::fs::read_to_string(&def).unwrap();
    assert!(text.contains("LidRun=\"40\""), "{}: LidRun", def.display());
    let short =
        std::env::temp_dir().join(format!("isph_cavity_short_{}_Def.xml", std::process::id()));
    std::fs::write(&short, text.replace("LidRun=\"40\"", "LidRun=\"2\"")).unwrap();
    for (what, d) in [("lid for 2 s ", &short), ("lid for 40 s", &def)] {
        let o = run(d, dp, 100, tmax, tmax);
        eprintln!(
            "{what}: {} boundary, {} fluid particles, {} steps, {:.2} ms a step \
             (neighbours and motion {:.2} ms), {} neighbour pairs; Linf {:.4} U",
            o.n_bound,
            o.n_fluid,
            o.steps,
            1e3 * o.wall_s / o.steps as f64,
            1e3 * o.neighbours_s / o.steps as f64,
            o.pairs,
            o.err.linf
        );
    }
    let _ = std::fs::remove_file(&short);
}

fn env_or<T: std::str::FromStr>(key: &str, default: T) -> T {
    std::env::var(key)
        .ok()
        .map(|v| {
            v.parse()
                .unwrap_or_else(|_| panic!("{key}={v}: not a number"))
        })
        .unwrap_or(default)
}

/// `tools/validate_cavity.sh`: Re (`ISPH_CAVITY_RE`, 100 or 1000), dp (`ISPH_CAVITY_DP`),
/// end time (`ISPH_CAVITY_TMAX`), check interval (`ISPH_CAVITY_EVERY`), case file
/// (`ISPH_CAVITY_DEF`) and the plot (`ISPH_CAVITY_PNG`).
#[test]
#[ignore]
fn cavity_validate() {
    let re: u32 = env_or("ISPH_CAVITY_RE", 100);
    let dp: f64 = env_or("ISPH_CAVITY_DP", 0.02);
    let tmax: f64 = env_or("ISPH_CAVITY_TMAX", 20.0);
    let every: f64 = env_or("ISPH_CAVITY_EVERY", 2.0);
    let def = std::env::var("ISPH_CAVITY_DEF")
        .map(PathBuf::from)
        .unwrap_or_else(|_| case_dir().join("LidDrivenCavity_Def.xml"));
    let o = run(&def, dp, re, tmax, every);
    report(dp, re, &o);
    if let Ok(png) = std::env::var("ISPH_CAVITY_PNG") {
        use isph::post::plot::{line_chart_png, Series, Style};
        let r = reference(re);
        let red = (220, 50, 50);
        let blue = (50, 120, 220);
        let series = vec![
            Series {
                label: "u(x = 0.5) against z, Ghia et al.".into(),
                points: r.u.clone(),
                style: Style::Points,
                color: red,
            },
            Series {
                label: "u(x = 0.5) against z, ISPH".into(),
                points: (0..=100).map(|k| (k as f64 / 100.0, o.u_line[k])).collect(),
                style: Style::Line,
                color: red,
            },
            Series {
                label: "v(z = 0.5) against x, Ghia et al.".into(),
                points: r.v.clone(),
                style: Style::Points,
                color: blue,
            },
            Series {
                label: "v(z = 0.5) against x, ISPH".into(),
                points: (0..=100).map(|k| (k as f64 / 100.0, o.v_line[k])).collect(),
                style: Style::Line,
                color: blue,
            },
        ];
        line_chart_png(
            Path::new(&png),
            &format!(
                "Lid-driven cavity Re = {re}, {} across, t = {tmax} s",
                (SIDE / dp).round()
            ),
            "position along the centre line (m)",
            "velocity / U",
            &series,
        )
        .unwrap();
        eprintln!("plot: {png}");
    }
}

/// The cavity in the WCSPH mode (`isph run -wcsph`: DualSPHysics's scheme with the case's walls,
/// mDBC `SlipMode=2`, the 5.4 no-slip variant), sampled as [`run`] samples ISPH (the wall
/// particles with the velocity the fluid's viscosity sees on them, the tangential part of
/// 2 v_w − v_ghost); `tools/validate_cavity.sh` with `ISPH_CAVITY_WCSPH=1`: Re, dp, end
/// time and check interval as [`cavity_validate`] reads them.
#[test]
#[ignore]
fn cavity_wcsph() {
    let re_num: u32 = env_or("ISPH_CAVITY_RE", 100);
    let dp: f64 = env_or("ISPH_CAVITY_DP", 0.025);
    let tmax: f64 = env_or("ISPH_CAVITY_TMAX", 20.0);
    let every: f64 = env_or("ISPH_CAVITY_EVERY", 2.0);
    let re = reference(re_num);
    let case = load(
        &case_dir().join("LidDrivenCavity_Def.xml"),
        dp,
        re_num as f64,
    );
    assert_eq!((case.params.boundary, case.params.slip_mode), (2, 2));
    isph::wcsph::setup::check_supported(&case).expect("supported");
    let mut s = isph::wcsph::CpuWcsph::from_case(&case, isph::wcsph::options_for(&case))
        .expect("WCSPH solver");
    let covers = lid_covers_until(&case, s.kernel.support);
    assert!(
        tmax <= covers + 1e-9,
        "the lid covers the cavity until {covers:.2} s"
    );
    let zs: Vec<f64> = re.u.iter().map(|p| p.0).collect();
    let xs: Vec<f64> = re.v.iter().map(|p| p.0).collect();
    let n_fluid = s.p.n_fluid();
    let t0 = Instant::now();
    let mut t_next = every.min(tmax);
    loop {
        while s.time < t_next - 1e-12 {
            let dt = s.next_dt().min(t_next - s.time);
            let rep = s.step(dt).expect("step");
            assert!(
                rep.excluded.is_empty(),
                "t = {}: {:?}",
                s.time,
                rep.excluded
            );
        }
        let seen = s
            .mdbc
            .as_ref()
            .and_then(|m| m.wall_velocities())
            .expect("mDBC2 wall velocities")
            .visc_vel
            .clone();
        let (u, v) = sample(&s.p, &seen, dp, case.h, &zs, &xs);
        let e = errors(&re, &u, &v);
        eprintln!(
            "  t = {:5.1} s: Linf {:.4} (u {:.4}, v {:.4}), RMS {:.4} U; {} steps, {:.0} s wall",
            s.time,
            e.linf,
            e.linf_u,
            e.linf_v,
            e.rms,
            s.nstep,
            t0.elapsed().as_secs_f64()
        );
        if t_next >= tmax - 1e-12 {
            break;
        }
        t_next = (t_next + every).min(tmax);
    }
    assert_eq!(
        s.p.n_fluid(),
        n_fluid,
        "no fluid particle may leave the cavity"
    );
    eprintln!(
        "WCSPH Re {re_num}, {} across: {n_fluid} fluid, {} boundary particles",
        (SIDE / dp).round(),
        s.p.n_bound
    );
}
