//! 2-D Taylor–Green vortex (spec/isph.md §13.4) from `examples_dsph/02_TaylorGreen`: our
//! gencase → `isph initvel` (the analytic field) → ISPH on the doubly periodic unit square with
//! no walls, so every step takes the enclosed (pinned) PPE path through the periodic
//! neighbour search.
//!
//! Exact solution (U = 1, ν = 0.01, b = −8π²ν = −0.78957 s⁻¹):
//! u = −e^{bt} cos 2πx sin 2πz, w = e^{bt} sin 2πx cos 2πz.
//!
//! The CI test runs 40² particles to t = 2 s; `tools/validate_taylor_green.sh` runs the
//! ignored `taylor_green_convergence` (25², 50², 100²) and prints the figures of
//! docs/validation.md; `-wcsph` runs the ignored `taylor_green_wcsph`, the same vortex in the
//! WCSPH mode.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::time::Instant;

use isph::case::Case;
use isph::isph::{setup, CpuIsph};

const NU: f64 = 0.01;

fn decay() -> f64 {
    -8.0 * PI * PI * NU
}

fn exact(r: &[f64; 3], t: f64) -> [f64; 3] {
    let e = (decay() * t).exp();
    let (x, z) = (2.0 * PI * r[0], 2.0 * PI * r[2]);
    [-e * x.cos() * z.sin(), 0.0, e * x.sin() * z.cos()]
}

/// What one run measured.
struct TgRun {
    n: usize,
    steps: u64,
    wall: f64,
    /// (t, |u|max of the particles).
    umax: Vec<(f64, f64)>,
    /// Mean |u − u_exact| / U over the particles at tmax.
    l1: f64,
    /// Largest |u − u_exact| / U at tmax.
    linf: f64,
    /// Decay rate fitted to ln |u|max over t ≥ 0.25 s, relative error against b.
    rate_err: f64,
}

fn generate(dp: f64, dir: &Path) -> PathBuf {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let def = root.join("examples_dsph/02_TaylorGreen/CaseTaylorGreen_Def.xml");
    let _ = std::fs::remove_dir_all(dir);
    let (case, gc) = isph::cli::gencase::generate_case(&def, Some(dp), dir).expect("gencase");
    let n = isph::cli::initvel::apply(
        &case,
        &[
            Some("-cos(2*pi()*x)*sin(2*pi()*z)".into()),
            None,
            Some("sin(2*pi()*x)*cos(2*pi()*z)".into()),
        ],
        None,
    )
    .expect("initvel");
    assert_eq!(n, gc.pos.len());
    case
}

fn run_tg(dp: f64, tmax: f64) -> TgRun {
    run_tg_on(dp, tmax, false)
}

/// `run_tg` on the CPU, or on the GPU (`-gpu`'s solver, from the CPU solver's set-up as
/// `isph run` builds it) when `gpu`.
fn run_tg_on(dp: f64, tmax: f64, gpu: bool) -> TgRun {
    let dir = std::env::temp_dir().join(format!("isph_tg_{}_{}", std::process::id(), dp));
    let case = Case::load(&generate(dp, &dir)).expect("load");
    let per = case.periodic();
    assert_eq!(per.mode(), 5, "XZPeriodic must give PeriMode 5");
    assert!((per.length(0) - 1.0).abs() < 1e-9 && (per.length(2) - 1.0).abs() < 1e-9);
    setup::check_supported(&case).expect("supported");
    let (mut s, nd) = CpuIsph::from_case(&case, setup::options_for(&case));
    assert_eq!(nd, 0);
    let mut g = gpu.then(|| {
        let dev = isph::gpu::GpuDevice::new().expect("a GPU adapter");
        eprintln!("dp {dp}: GPU {}", dev.report);
        isph::gpu::GpuIsph::new(dev, s.kernel, s.opts.clone(), s.phys.clone(), &s.p)
            .expect("GPU solver")
    });
    let t0 = Instant::now();
    let mut umax = vec![(0.0, 1.0)];
    let mut time = 0.0;
    let mut nstep = 0;
    while time < tmax - 1e-12 {
        let rep = match g.as_mut() {
            Some(g) => {
                let dt = g.next_dt().min(tmax - g.time);
                g.step(dt).expect("gpu step")
            }
            None => {
                let dt = s.next_dt().min(tmax - s.time);
                s.step(dt).expect("step")
            }
        };
        time += rep.dt;
        nstep += 1;
        // IsphFreeSurface = 0: the enclosed (pinned) PPE path every step.
        assert_eq!(rep.n_free_surface, 0);
        assert!(rep
            .ppe
            .is_some_and(|p| p.converged || p.rel_residual < 1e-3));
        umax.push((time, rep.max_speed));
    }
    let wall = t0.elapsed().as_secs_f64();
    if let Some(g) = g.as_mut() {
        let mut p = s.p.clone();
        g.download(&mut p).expect("download");
        s.p = p;
    }
    let _ = std::fs::remove_dir_all(&dir);
    let nb = s.p.n_bound;
    errors(&s.p.pos[nb..], &s.p.vel[nb..], time, umax, nstep, wall)
}

/// The same vortex in the WCSPH mode (`isph run -wcsph`: DualSPHysics's scheme with the case's
/// settings, Verlet, laminar viscosity, no density diffusion, no shifting), through the same
/// periodic faces. `ISPH_TG_WCSPH_SHIFTING`, `…_DDT` and `…_STEP` replace the case's
/// `Shifting`, `DensityDT` and `StepAlgorithm`, as `-shifting:`, `-ddt:` and `-symplectic`
/// would. Prints L1, |u|max against the exact and the mean density at t = 0.1, 0.2, 0.5, 1 s.
fn run_tg_wcsph(dp: f64, tmax: f64) -> TgRun {
    let dir = std::env::temp_dir().join(format!("isph_tgw_{}_{}", std::process::id(), dp));
    let mut case = Case::load(&generate(dp, &dir)).expect("load");
    let env = |k: &str| std::env::var(k).ok().map(|v| v.parse::<u32>().expect(k));
    if let Some(v) = env("ISPH_TG_WCSPH_SHIFTING") {
        case.params.shifting = v;
    }
    if let Some(v) = env("ISPH_TG_WCSPH_DDT") {
        case.params.density_dt = v;
    }
    if let Some(v) = env("ISPH_TG_WCSPH_STEP") {
        case.params.step_algorithm = v;
    }
    isph::wcsph::setup::check_supported(&case).expect("supported");
    let mut s = isph::wcsph::CpuWcsph::from_case(&case, isph::wcsph::options_for(&case))
        .expect("WCSPH solver");
    let t0 = Instant::now();
    let mut umax = vec![(0.0, 1.0)];
    let mut nstep = 0;
    let mut checks = [0.1, 0.2, 0.5, 1.0].into_iter().peekable();
    while s.time < tmax - 1e-12 {
        let stop = checks.peek().copied().unwrap_or(tmax).min(tmax);
        let dt = s.next_dt().min(stop - s.time);
        let rep = s.step(dt).expect("step");
        assert!(
            rep.excluded.is_empty(),
            "no particle may leave a periodic box"
        );
        nstep += 1;
        umax.push((s.time, rep.max_speed));
        if checks.peek().is_some_and(|&t| s.time >= t - 1e-12) {
            checks.next();
            let nb = s.p.n_bound;
            let e = errors(&s.p.pos[nb..], &s.p.vel[nb..], s.time, vec![], 0, 0.0);
            let rho = s.density()[nb..].iter().sum::<f64>() / s.p.n_fluid() as f64;
            eprintln!(
                "  dp {dp} t = {:.2} s: L1 {:.2} % of U, |u|max {:.3} of the exact, mean density {rho:.4}",
                s.time,
                100.0 * e.l1,
                rep.max_speed / (decay() * s.time).exp()
            );
        }
    }
    let wall = t0.elapsed().as_secs_f64();
    let _ = std::fs::remove_dir_all(&dir);
    let (pos, vel) = (&s.p.pos[s.p.n_bound..], &s.p.vel[s.p.n_bound..]);
    errors(pos, vel, s.time, umax, nstep, wall)
}

/// L1/L∞ errors at time `t` and the decay rate fitted to |u|max over t ≥ 0.25 s.
fn errors(
    pos: &[[f64; 3]],
    vel: &[[f64; 3]],
    t: f64,
    umax: Vec<(f64, f64)>,
    steps: u64,
    wall: f64,
) -> TgRun {
    let nf = pos.len();
    let (mut l1, mut linf) = (0.0, 0.0f64);
    for (r, u) in pos.iter().zip(vel) {
        let ue = exact(r, t);
        let e = ((u[0] - ue[0]).powi(2) + (u[2] - ue[2]).powi(2)).sqrt();
        l1 += e / nf as f64;
        linf = linf.max(e);
    }
    let fit: Vec<(f64, f64)> = umax
        .iter()
        .filter(|(t, _)| *t >= 0.25)
        .map(|&(t, u)| (t, u.ln()))
        .collect();
    let m = fit.len() as f64;
    let (st, sy) = fit.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0, a.1 + p.1));
    let (mt, my) = (st / m, sy / m);
    let (num, den) = fit.iter().fold((0.0, 0.0), |a, p| {
        (a.0 + (p.0 - mt) * (p.1 - my), a.1 + (p.0 - mt).powi(2))
    });
    let rate = num / den;
    TgRun {
        n: nf,
        steps,
        wall,
        umax,
        l1,
        linf,
        rate_err: (rate - decay()) / decay().abs(),
    }
}

fn report(dp: f64, r: &TgRun, tmax: f64) {
    let last = r.umax.last().unwrap().1;
    eprintln!(
        "dp {dp}: {} particles, {} steps, {:.1} s wall; |u|max(t={tmax}) {last:.4} (exact {:.4}, {:+.2} %); decay-rate error {:+.2} %; L1 {:.3} % of U, Linf {:.3} %",
        r.n,
        r.steps,
        r.wall,
        (decay() * tmax).exp(),
        100.0 * (last / (decay() * tmax).exp() - 1.0),
        100.0 * r.rate_err,
        100.0 * r.l1,
        100.0 * r.linf
    );
}

/// 40² particles to t = 2 s. Spec §13.4 asks 2 % (decay rate, L1 of U) at 100²; measured
/// here: decay rate −0.20 %, L1 0.23 % (docs/validation.md). The bounds (1 %, 0.5 %) keep a
/// margin of 2× or more, and each ingredient this test guards moves the figures past them:
/// without the Taylor velocity correction of shifting the decay-rate error is −6.5 % (L1
/// 1.6 %), without the Schwaiger-normalised viscosity +3.8 % (L1 0.75 %), and with Lind's
/// |u|-proportional shifting the run blows up at the saddle points before t = 0.3 s.
#[test]
fn taylor_green_40x40_decays_like_the_analytic_vortex() {
    let tmax = 2.0;
    let r = run_tg(0.025, tmax);
    report(0.025, &r, tmax);
    assert_eq!(r.n, 1600);
    assert!(r.rate_err.abs() < 0.01, "decay-rate error {}", r.rate_err);
    assert!(r.l1 < 0.005, "L1 error {} of U", r.l1);
}

/// WCSPH resolution study (`tools/validate_taylor_green.sh -wcsph`).
#[test]
#[ignore]
fn taylor_green_wcsph() {
    let tmax = 2.0;
    let dps: Vec<f64> = std::env::var("ISPH_TG_DPS")
        .map(|v| v.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .unwrap_or_else(|_| vec![0.04, 0.02, 0.01]);
    for dp in dps {
        let r = run_tg_wcsph(dp, tmax);
        report(dp, &r, tmax);
    }
}

/// The resolution study of docs/validation.md (25², 50², 100² to t = 2 s) with the observed
/// order of the L1 error and a plot of |u|max(t); `tools/validate_taylor_green.sh`.
#[test]
#[ignore]
fn taylor_green_convergence() {
    let tmax = 2.0;
    let out = std::env::var("ISPH_TG_PNG").ok();
    let mut series = vec![isph::post::plot::Series {
        label: "exact U e^{bt}".into(),
        points: (0..=100)
            .map(|k| {
                let t = tmax * k as f64 / 100.0;
                (t, (decay() * t).exp())
            })
            .collect(),
        style: isph::post::plot::Style::Line,
        color: (0, 0, 0),
    }];
    let colors = [(220, 50, 50), (50, 120, 220), (40, 160, 60)];
    let mut prev: Option<(f64, f64)> = None;
    for (k, dp) in [0.04, 0.02, 0.01].into_iter().enumerate() {
        let r = run_tg(dp, tmax);
        report(dp, &r, tmax);
        if let Some((dp0, l0)) = prev {
            eprintln!(
                "  observed order of L1 between dp {dp0} and {dp}: {:.2}",
                (l0 / r.l1).ln() / (dp0 / dp).ln()
            );
        }
        prev = Some((dp, r.l1));
        let stride = (r.umax.len() / 60).max(1);
        series.push(isph::post::plot::Series {
            label: format!("ISPH {}² particles", (1.0 / dp).round()),
            points: r.umax.iter().step_by(stride).copied().collect(),
            style: isph::post::plot::Style::Points,
            color: colors[k],
        });
    }
    if let Some(png) = out {
        isph::post::plot::line_chart_png(
            Path::new(&png),
            "Taylor-Green vortex, Re = 100: |u|max",
            "t (s)",
            "|u|max (m/s)",
            &series,
        )
        .unwrap();
        eprintln!("plot: {png}");
    }
}

/// The GPU row of docs/validation.md: 25² and 40² on the GPU (`-gpu`'s solver) and on the CPU,
/// to t = 2 s; `tools/validate_taylor_green.sh -gpu`.
#[test]
#[ignore]
fn taylor_green_gpu() {
    let tmax = 2.0;
    for dp in [0.04, 0.025] {
        for gpu in [false, true] {
            let r = run_tg_on(dp, tmax, gpu);
            eprint!("{} ", if gpu { "GPU" } else { "CPU" });
            report(dp, &r, tmax);
        }
    }
}
