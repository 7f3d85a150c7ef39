//! Poiseuille flow (Morris, Fox & Zhu 1997; spec/isph.md §13.5) from
//! `examples_dsph/03_Poiseuille`: a channel periodic in x between no-slip walls (mDBC
//! `SlipMode=2`, the mirrored wall velocity of the Adami boundary), started from rest by a body
//! force along x given as gravity. The flow is enclosed, so the PPE takes the pinned path.
//!
//! Series solution (z from the lower wall surface, channel width L):
//! u(z,t) = F z (L − z)/(2ν) − Σ_n 4 F L²/(ν π³ (2n+1)³) sin(π z (2n+1)/L) e^{−(2n+1)² π² ν t/L²}.
//!
//! The CI test runs 20 particles across to t = 1 s; `tools/validate_poiseuille.sh` runs the
//! ignored 40-particle version and prints the figures of docs/validation.md. The WCSPH mode
//! runs the same channel with its mDBC walls (`run_wcsph`; CI at 20 across, `-wcsph` in the
//! script for 20 and 40).

use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::time::Instant;

use isph::case::Case;
use isph::isph::{setup, CpuIsph};

const L: f64 = 1e-3;
const NU: f64 = 1e-6;
const F: f64 = 2e-4;

fn umax_steady() -> f64 {
    F * L * L / (8.0 * NU)
}

fn series(z: f64, t: f64) -> f64 {
    let mut u = F / (2.0 * NU) * z * (L - z);
    for n in 0..200 {
        let m = (2 * n + 1) as f64;
        u -= 4.0 * F * L * L / (NU * PI.powi(3) * m.powi(3))
            * (PI * z * m / L).sin()
            * (-m * m * PI * PI * NU * t / (L * L)).exp();
    }
    u
}

struct Profile {
    t: f64,
    /// L∞ error / U_max over the fluid.
    linf: f64,
    /// (z, u) of the fluid particles.
    points: Vec<(f64, f64)>,
}

fn run(dp: f64, times: &[f64]) -> (Vec<Profile>, usize, u64, f64) {
    run_on(dp, times, false)
}

/// `run` on the CPU, or on the GPU (`-gpu`'s solver, from the CPU solver's set-up as `isph
/// run` builds it) when `gpu`.
fn run_on(dp: f64, times: &[f64], gpu: bool) -> (Vec<Profile>, usize, u64, f64) {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let def = root.join("examples_dsph/03_Poiseuille/CasePoiseuille_Def.xml");
    let dir = std::env::temp_dir().join(format!("isph_pois_{}_{dp}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let (path, _) = isph::cli::gencase::generate_case(&def, Some(dp), &dir).expect("gencase");
    let case = Case::load(&path).expect("load");
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(
        case.periodic().mode(),
        1,
        "XPeriodicIncZ must make x periodic"
    );
    setup::check_supported(&case).expect("supported");
    let opts = setup::options_for(&case);
    assert_eq!(opts.slip, isph::isph::options::SlipMode::NoSlip);
    let (mut s, nd) = CpuIsph::from_case(&case, opts);
    // Dummies behind both walls along the whole (periodic) length, none capping the ends.
    let nx = (5e-4 / dp).round() as usize;
    assert!(nd > 0 && nd % nx == 0, "{nd} dummies for {nx} columns");
    let mut g = gpu.then(|| {
        let dev = isph::gpu::GpuDevice::new().expect("a GPU adapter");
        eprintln!("dp {dp}: GPU {}", dev.report);
        isph::gpu::GpuIsph::new(dev, s.kernel, s.opts.clone(), s.phys.clone(), &s.p)
            .expect("GPU solver")
    });
    let t0 = Instant::now();
    let mut out = Vec::new();
    let mut nstep = 0;
    for &t in times {
        let mut time = g.as_ref().map_or(s.time, |g| g.time);
        while time < t - 1e-12 {
            let rep = match g.as_mut() {
                Some(g) => {
                    let dt = g.next_dt().min(t - g.time);
                    g.step(dt).expect("gpu step")
                }
                None => {
                    let dt = s.next_dt().min(t - s.time);
                    s.step(dt).expect("step")
                }
            };
            assert_eq!(rep.n_free_surface, 0);
            time += rep.dt;
            nstep += 1;
        }
        let p = match g.as_mut() {
            Some(g) => g.host_state().expect("download").0,
            None => &s.p,
        };
        out.push(profile(&p.pos[p.n_bound..], &p.vel[p.n_bound..], dp, time));
    }
    (out, s.p.n_fluid(), nstep, t0.elapsed().as_secs_f64())
}

/// The fluid's profile at `time` and its L∞ error against the series solution.
fn profile(pos: &[[f64; 3]], vel: &[[f64; 3]], dp: f64, time: f64) -> Profile {
    let mut linf = 0.0f64;
    let mut points = Vec::new();
    for (r, v) in pos.iter().zip(vel) {
        // Wall surfaces lie half a spacing inside the wall particles (z = 0, L + dp).
        let z = r[2] - 0.5 * dp;
        linf = linf.max((v[0] - series(z, time)).abs() / umax_steady());
        points.push((z, v[0]));
    }
    Profile {
        t: time,
        linf,
        points,
    }
}

/// The same channel in the WCSPH mode with the case's walls: mDBC with `SlipMode=2`
/// (DualSPHysics 5.4's no-slip mDBC2), laminar viscosity, through the same periodic faces. Two
/// settings the case leaves to the user: the Symplectic integrator (the case's default Verlet
/// is a leapfrog, unstable for a flow dominated by viscous diffusion) and `DtFixed` =
/// 0.1 h²/ν (DualSPHysics's Δt rule has no viscous-diffusion limit: its CFL Δt, 0.2 h/c0, is
/// 1.2 h²/ν at 20 across and 2.5 h²/ν at 40, far above the explicit limit of about 0.25 h²/ν,
/// and the run loses its fluid).
fn run_wcsph(dp: f64, times: &[f64], slip: u32) -> (Vec<Profile>, usize, u64, f64) {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let def = root.join("examples_dsph/03_Poiseuille/CasePoiseuille_Def.xml");
    let dir = std::env::temp_dir().join(format!("isph_poisw_{}_{dp}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let (path, _) = isph::cli::gencase::generate_case(&def, Some(dp), &dir).expect("gencase");
    let mut case = Case::load(&path).expect("load");
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!((case.params.boundary, case.params.slip_mode), (2, 2));
    case.params.slip_mode = slip;
    case.params.step_algorithm = 2;
    case.params.dt_fixed = wcsph_dt_fixed(case.h);
    isph::wcsph::setup::check_supported(&case).expect("supported");
    let mut s = isph::wcsph::CpuWcsph::from_case(&case, isph::wcsph::options_for(&case))
        .expect("WCSPH solver");
    let t0 = Instant::now();
    let mut out = Vec::new();
    let mut nstep = 0;
    for &t in times {
        while s.time < t - 1e-12 {
            let dt = s.next_dt().min(t - s.time);
            let rep = s.step(dt).expect("step");
            assert!(rep.excluded.is_empty(), "fluid excluded at t = {}", s.time);
            nstep += 1;
        }
        let nb = s.p.n_bound;
        out.push(profile(&s.p.pos[nb..], &s.p.vel[nb..], dp, s.time));
    }
    (out, s.p.n_fluid(), nstep, t0.elapsed().as_secs_f64())
}

/// `DtFixed` of the WCSPH runs: 0.1 h²/ν, below the explicit viscous limit (see `run_wcsph`).
fn wcsph_dt_fixed(h: f64) -> f64 {
    0.1 * h * h / NU
}

/// The WCSPH mode's mDBC walls, 20 across to t = 1 s. No-slip (`SlipMode=2`): L∞ below 3 % of
/// U_max at t = 0.1, 0.2 and 1 s; measured 1.07, 1.53, 1.78 % (40 across: 0.71, 1.51, 2.62 %; it
/// does not fall with dp because the Morris operator's lattice moment at h = 1.3 dp, −4.9 % on a
/// shear wave in `wcsph::tests`, does not). `SlipMode=1` (the wall velocity at the particle)
/// gives 7.1, 9.7, 15.3 % and fails it. Free slip (`SlipMode=3`): the walls hold nothing back,
/// so the whole channel accelerates at F: every particle at F t within 1 % at t = 0.2 s.
#[test]
fn poiseuille_wcsph_mdbc_no_slip_and_free_slip() {
    let r = run_wcsph(5e-5, &[0.1, 0.2, 1.0], 2);
    report(5e-5, &r);
    for p in &r.0 {
        assert!(
            p.linf < 0.03,
            "no-slip: t = {}: Linf {} of Umax",
            p.t,
            p.linf
        );
    }
    let r = run_wcsph(5e-5, &[0.2], 3);
    let p = &r.0[0];
    for &(z, u) in &p.points {
        assert!(
            (u / (F * p.t) - 1.0).abs() < 0.01,
            "free slip: u = {u} at z = {z}, F t = {}",
            F * p.t
        );
    }
}

/// The WCSPH figures of docs/validation.md: 20 and 40 across to t = 1 s
/// (`tools/validate_poiseuille.sh -wcsph`).
#[test]
#[ignore]
fn poiseuille_wcsph() {
    let slips: Vec<u32> = std::env::var("ISPH_POIS_SLIP")
        .map(|v| v.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .unwrap_or_else(|_| vec![2]);
    for slip in slips {
        for dp in [5e-5, 2.5e-5] {
            let r = run_wcsph(dp, &[0.1, 0.2, 1.0], slip);
            eprintln!("SlipMode={slip}:");
            report(dp, &r);
        }
    }
}

fn report(dp: f64, r: &(Vec<Profile>, usize, u64, f64)) {
    eprintln!(
        "dp {dp} ({} across): {} fluid particles, {} steps, {:.1} s wall",
        (L / dp).round(),
        r.1,
        r.2,
        r.3
    );
    for p in &r.0 {
        let umax = p.points.iter().map(|q| q.1).fold(f64::MIN, f64::max);
        eprintln!(
            "  t = {:.2} s: Linf error {:.3} % of Umax; largest speed {:.4e} m/s (series {:.4e})",
            p.t,
            100.0 * p.linf,
            umax,
            series(0.5 * L, p.t)
        );
    }
}

/// 20 particles across to t = 1 s. Target: L∞ below 1 % of U_max at t = 0.1, 0.2 and 1 s —
/// spec §13.5 asks 2 % at 40 across; measured here 0.41–0.48 % (docs/validation.md), so the
/// bound keeps a 2× margin while a viscous operator off by the 4 % lattice moment (what the
/// Schwaiger normalisation removes), free-slip walls or a missing periodic pair fail it.
#[test]
fn poiseuille_20_across_follows_the_series_solution() {
    let r = run(5e-5, &[0.1, 0.2, 1.0]);
    report(5e-5, &r);
    for p in &r.0 {
        assert!(p.linf < 0.01, "t = {}: Linf {} of Umax", p.t, p.linf);
    }
}

/// The GPU row of docs/validation.md: 20 across to t = 1 s on the GPU (`-gpu`'s solver) and on
/// the CPU; `tools/validate_poiseuille.sh -gpu`. Same bound as the CPU's CI test.
#[test]
#[ignore]
fn poiseuille_gpu() {
    for gpu in [false, true] {
        let r = run_on(5e-5, &[0.1, 0.2, 1.0], gpu);
        eprint!("{} ", if gpu { "GPU" } else { "CPU" });
        report(5e-5, &r);
        for p in &r.0 {
            assert!(p.linf < 0.01, "t = {}: Linf {} of Umax", p.t, p.linf);
        }
    }
}

/// 40 particles across (spec §13.5), with the velocity profiles plotted against the series
/// solution; `tools/validate_poiseuille.sh`.
#[test]
#[ignore]
fn poiseuille_40_across() {
    let dp = 2.5e-5;
    let r = run(dp, &[0.1, 0.2, 1.0]);
    report(dp, &r);
    if let Ok(png) = std::env::var("ISPH_POIS_PNG") {
        use isph::post::plot::{line_chart_png, Series, Style};
        let colors = [(220, 50, 50), (50, 120, 220), (40, 160, 60)];
        let mut series_v = Vec::new();
        for (k, p) in r.0.iter().enumerate() {
            series_v.push(Series {
                label: format!("series t = {} s", p.t),
                points: (0..=100)
                    .map(|m| {
                        let z = L * m as f64 / 100.0;
                        (z * 1e3, series(z, p.t) * 1e6)
                    })
                    .collect(),
                style: Style::Line,
                color: colors[k],
            });
            series_v.push(Series {
                label: format!("ISPH t = {} s", p.t),
                points: p.points.iter().map(|&(z, u)| (z * 1e3, u * 1e6)).collect(),
                style: Style::Points,
                color: colors[k],
            });
        }
        line_chart_png(
            Path::new(&png),
            "Poiseuille flow, 40 particles across",
            "z (mm)",
            "u (um/s)",
            &series_v,
        )
        .unwrap();
        eprintln!("plot: {png}");
    }
}

/// `isph run` on the periodic case writes DualSPHysics's periodicity into Part_Head and the
/// Part files (PeriMode 1 = x, PeriXinc = (−length, 0, XPeriodicIncZ)), and so does `-wcsph`.
#[test]
fn periodic_run_writes_peri_mode() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let def = root.join("examples_dsph/03_Poiseuille/CasePoiseuille_Def.xml");
    let dir = std::env::temp_dir().join(format!("isph_pois_run_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let dp = 5e-5;
    let (case, _) = isph::cli::gencase::generate_case(&def, Some(dp), &dir).expect("gencase");
    let mut cfg = isph::run::RunConfig::new(&case, &dir.join("out"));
    cfg.quiet = true;
    cfg.progress = false;
    cfg.nsteps = Some(3);
    isph::run::run(&cfg).expect("run");
    let head = isph::io::PartHead::read(&dir.join("out/data/Part_Head.ibi4")).unwrap();
    assert_eq!(head.peri_mode, 1);
    let len = 10.0 * dp; // 5e-4 m at dp 5e-5: 10 columns
    assert!(
        (head.peri_xinc[0] + len).abs() < 1e-12,
        "{:?}",
        head.peri_xinc
    );
    assert_eq!(&head.peri_xinc[1..], &[0.0, 0.0]);
    assert_eq!(head.peri_zinc, [0.0; 3]);
    let (hdr, _) = isph::io::read_part(&dir.join("out/data/Part_0000.bi4")).unwrap();
    assert_eq!(hdr.peri_mode, 1);
    cfg.wcsph = true;
    cfg.nsteps = Some(1);
    let _ = std::fs::remove_dir_all(dir.join("out"));
    isph::run::run(&cfg).expect("-wcsph run");
    let head = isph::io::PartHead::read(&dir.join("out/data/Part_Head.ibi4")).unwrap();
    assert_eq!(head.peri_mode, 1);
    assert!((head.peri_xinc[0] + len).abs() < 1e-12);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The Poiseuille Def with its two walls made one body of zero velocity (so that
/// `BlockForces.csv` reports the fluid's force on them) and `edit` applied, generated at `dp`
/// and run to `tmax` in a fresh temporary folder `tag`: the case, the run's stats, the folder,
/// and the walls' viscous force F_v,x of every row of `BlockForces.csv` as (t, F_v,x).
fn run_with_walls_as_body(
    tag: &str,
    edit: impl Fn(String) -> String,
    dp: f64,
    tmax: f64,
    wcsph: bool,
) -> (Case, isph::run::RunSummary, PathBuf, Vec<(f64, f64)>) {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let def =
        std::fs::read_to_string(root.join("examples_dsph/03_Poiseuille/CasePoiseuille_Def.xml"))
            .expect("the Def");
    let walls = "<setmkbound mk=\"0\" />";
    assert_eq!(def.matches(walls).count(), 1);
    let def = edit(def.replace(walls, "<setmkbound mk=\"1\" />")).replace(
        "</casedef>",
        "<motion><objreal ref=\"1\"><begin mov=\"1\" start=\"0\" />\
         <mvrect id=\"1\" duration=\"100\"><vel x=\"0\" y=\"0\" z=\"0\" /></mvrect>\
         </objreal></motion></casedef>",
    );
    let dir = std::env::temp_dir().join(format!("isph_{tag}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("Walls_Def.xml"), def).unwrap();
    let (path, _) = isph::cli::gencase::generate_case(&dir.join("Walls_Def.xml"), Some(dp), &dir)
        .expect("gencase");
    let case = Case::load(&path).expect("load");
    let mut cfg = isph::run::RunConfig::new(&path, &dir.join("out"));
    cfg.quiet = true;
    cfg.progress = false;
    cfg.tmax = Some(tmax);
    cfg.tout = Some(tmax / 2.0);
    cfg.wcsph = wcsph;
    let stats = isph::run::run(&cfg).expect("run");
    let csv = std::fs::read_to_string(dir.join("out/BlockForces.csv")).expect("BlockForces.csv");
    let head: Vec<&str> = csv.lines().next().unwrap().split(';').collect();
    let col = head.iter().position(|h| h.starts_with("Fvx")).expect("Fvx");
    let rows = csv
        .lines()
        .skip(1)
        .map(|l| {
            let v: Vec<&str> = l.split(';').collect();
            (v[0].parse().unwrap(), v[col].parse().unwrap())
        })
        .collect();
    (case, stats, dir, rows)
}

/// The viscous force of the fluid on a wall, as `BlockForces.csv` reports it for a moving body
/// (`CpuIsph::block_forces`), checked where the answer is exact: in steady Poiseuille flow the
/// walls carry the whole body force, Σ F_v,x = n_fluid m_f F. The case's two walls become one
/// body with a motion of zero velocity (the only change to the Def). At t = 1 s the slowest
/// transient is down by e^(−π²) = 5e-5. Measured: 0.954 of the exact force at 20 across and
/// 0.976 at 40 (2 s, by hand), a first-order convergence; 0.919 at 20 across when the body's
/// viscous sum leaves out the fluid's τ factor (`step::visc_tau_factor`, the fix of
/// 2026-12-15). The bound, 6 %, passes the first and fails the second; the flow is laminar and
/// steady, so the figure does not drift with the platform. (SPHERIC Test 6's viscous part is
/// 30 % low, docs/validation.md: whatever that is, it is not this sum on a flat wall.)
#[test]
fn poiseuille_walls_carry_the_body_force() {
    let ratio = walls_force_over_body_force("pois_walls", |d| d, false);
    assert!((ratio - 1.0).abs() < 0.06, "{ratio}");
}

/// The walls' viscous force at t = 1 s over the body force n m F, 20 across.
fn walls_force_over_body_force(tag: &str, edit: impl Fn(String) -> String, wcsph: bool) -> f64 {
    let (case, s, dir, rows) = run_with_walls_as_body(tag, edit, 5e-5, 1.0, wcsph);
    let fv = rows.last().expect("a BlockForces row").1;
    let exact = s.n_fluid as f64 * case.massfluid * F;
    eprintln!(
        "{} walls' viscous force {fv:.4e} N against n m F = {exact:.4e} N: {:.5}",
        if wcsph { "WCSPH" } else { "ISPH" },
        fv / exact
    );
    let _ = std::fs::remove_dir_all(&dir);
    fv / exact
}

/// The same balance in the WCSPH mode (`-wcsph`, mDBC no-slip walls, with `run_wcsph`'s
/// Symplectic and `DtFixed`): its momentum equation is pairwise antisymmetric, so in the steady
/// state the walls' viscous force is the body force up to the transient (e^(−π²) at 1 s) and
/// the run's noise. Measured 0.99998 at 20 across; the bound, 1 %, is loose on purpose: it
/// checks that the block force sums the terms the fluid felt (the velocity the viscosity sees
/// on the wall, the pairs across the periodic faces), not the transient.
#[test]
fn poiseuille_walls_carry_the_body_force_wcsph() {
    let edit = |def: String| {
        let key = "<parameter key=\"TimeMax\"";
        assert_eq!(def.matches(key).count(), 1);
        def.replace(
            key,
            &format!(
                "<parameter key=\"StepAlgorithm\" value=\"2\" />\
                 <parameter key=\"DtFixed\" value=\"{}\" />{key}",
                wcsph_dt_fixed(1.3 * 5e-5)
            ),
        )
    };
    let ratio = walls_force_over_body_force("pois_walls_w", edit, true);
    assert!((ratio - 1.0).abs() < 0.01, "{ratio}");
}

/// Stokes' first problem on the same channel: the fluid starts at U along x between walls at
/// rest (no body force), and each wall's shear is ρ U √(ν/(π t)) while the two boundary layers,
/// of thickness √(νt), stay apart. It checks the wall's viscous force where the velocity
/// profile is curved and changing, as at a body that starts to move (SPHERIC Test 6), not only
/// the steady balance above. The Def's changes: gravity off, the fluid's initial velocity, and
/// the walls a body of zero velocity. At t = 0.01 s, √(νt) = 4 dp at 40 particles across and the
/// layers' overlap at the centre line is erfc(L/(4√(νt))) = 4e-4. Measured: 0.989 of the exact
/// force at t = 0.005 s and 0.983 at 0.01 s (0.972 and 0.975 with `SlipMode=1`, the walls
/// carrying their own velocity: the fluid's near-wall profile adapts, so this checks the
/// force sum and the viscosity, not the choice of mirror). The bound, 6 %, is the steady
/// test's above.
#[test]
fn stokes_first_problem_wall_shear() {
    const U: f64 = 1e-4;
    let gravity = "<gravity x=\"2e-4\"";
    let edit = |def: String| {
        assert_eq!(def.matches(gravity).count(), 1);
        def.replace(gravity, "<gravity x=\"0\"").replace(
            "</casedef>",
            &format!(
                "<initials><velocity mkfluid=\"0\" x=\"{U}\" y=\"0\" z=\"0\" /></initials>\
                 </casedef>"
            ),
        )
    };
    let (case, _, dir, rows) = run_with_walls_as_body("stokes1", edit, 2.5e-5, 0.01, false);
    let per = case.periodic();
    assert!(per.axis[0], "periodic in x");
    let lx = per.max[0] - per.min[0];
    for t in [0.005, 0.01] {
        let &(tr, fv) = rows
            .iter()
            .min_by(|a, b| (a.0 - t).abs().total_cmp(&(b.0 - t).abs()))
            .unwrap();
        // Two walls, each of length lx, per unit depth (2-D), ρ0 = 1000.
        let exact = 2.0 * lx * 1000.0 * U * (NU / (PI * tr)).sqrt();
        eprintln!(
            "t = {tr:.5} s: walls' viscous force {fv:.4e} N against {exact:.4e} N: {:.4}",
            fv / exact
        );
        assert!(
            (fv / exact - 1.0).abs() < 0.06,
            "t = {tr}: {fv} against {exact}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
