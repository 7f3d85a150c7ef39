//! `isph run`: the time loop that ties a case, a solver backend and the DualSPHysics output set
//! together (load → PART 0 → steps → a PART at every TimeOut → logs).

pub mod log;
pub mod output;
pub mod solver;

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

use crate::case::{Case, CaseError};
use crate::isph::options::{IsphOptions, KrylovKind, Laplacian, Precond, ShiftForm, SlipMode};
use crate::isph::setup;
use crate::isph::{CpuIsph, StepError};
use log::{thousands, RunLog, StepsCsv};
use output::{OutputSet, PartStats, APP_NAME};
use solver::{GoodState, Solver};

/// Where `isph run` steps (DualSPHysics's `-cpu` / `-gpu[:id]`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum DeviceChoice {
    /// The best hardware GPU when there is one, else the CPU; software adapters (lavapipe)
    /// are slower than the CPU path and only run when asked for (docs/decisions.md).
    #[default]
    Auto,
    Cpu,
    /// `-gpu` (the preferred adapter, software ones included) or `-gpu:id` (index in the
    /// adapter list).
    Gpu(Option<usize>),
}

/// ISPH settings given on the command line (each overrides the case-derived default).
#[derive(Clone, Debug, Default)]
pub struct IsphOverrides {
    pub fs_threshold: Option<f64>,
    pub shift: Option<ShiftForm>,
    pub laplacian: Option<Laplacian>,
    pub slip: Option<SlipMode>,
    pub krylov: Option<KrylovKind>,
    pub precond: Option<Precond>,
    pub tol: Option<f64>,
    pub max_iter: Option<usize>,
    pub dt_fixed: Option<f64>,
    pub amg_reuse: Option<u32>,
    pub reorder_every: Option<u32>,
    pub density_source: Option<f64>,
    pub surface_scan: Option<bool>,
    pub peak_gradient: Option<bool>,
    pub ppe_wall_velocity: Option<bool>,
}

impl IsphOverrides {
    pub fn apply(&self, o: &mut IsphOptions) {
        if let Some(v) = self.fs_threshold {
            o.fs_threshold = v;
        }
        if let Some(v) = self.shift {
            o.shift = v;
        }
        if let Some(v) = self.laplacian {
            o.laplacian = v;
        }
        if let Some(v) = self.slip {
            o.slip = v;
        }
        if let Some(v) = self.krylov {
            o.krylov = v;
        }
        if let Some(v) = self.precond {
            o.precond = v;
        }
        if let Some(v) = self.tol {
            o.tol = v;
        }
        if let Some(v) = self.max_iter {
            o.max_iter = v;
        }
        if let Some(v) = self.amg_reuse {
            o.amg_reuse = v;
        }
        if let Some(v) = self.reorder_every {
            o.reorder_every = v;
        }
        if let Some(v) = self.dt_fixed {
            o.dt_fixed = v;
        }
        if let Some(v) = self.density_source {
            o.density_source = v;
        }
        if let Some(v) = self.surface_scan {
            o.surface_scan = v;
        }
        if let Some(v) = self.ppe_wall_velocity {
            o.ppe_wall_velocity = v;
        }
        if let Some(v) = self.peak_gradient {
            o.peak_gradient = v;
        }
    }
}

/// Restart point: `-partbegin:begin[:first] dir`.
#[derive(Clone, Debug)]
pub struct PartBegin {
    pub begin: u32,
    pub first: Option<u32>,
    pub dir: PathBuf,
}

#[derive(Clone, Debug)]
pub struct RunConfig {
    /// GenCase output without extension (`<case>.xml` + `<case>.bi4`).
    pub case: PathBuf,
    pub dirout: PathBuf,
    /// Folder of the Part files (DualSPHysics `-dirdataout`, default `data`).
    pub dirdataout: PathBuf,
    pub tmax: Option<f64>,
    pub tout: Option<f64>,
    pub cfl: Option<f64>,
    /// `-viscoart:` / `-viscolam:` (DualSPHysics's overrides of the case's viscosity).
    pub viscosity: Option<crate::case::Viscosity>,
    /// `-viscoboundfactor:`.
    pub visco_bound_factor: Option<f64>,
    pub nsteps: Option<u64>,
    pub isph: IsphOverrides,
    pub partbegin: Option<PartBegin>,
    /// Suppresses console output (Run.out is still written).
    pub quiet: bool,
    pub progress: bool,
    /// Text describing the command line, for Run.out.
    pub command_line: String,
    /// Run DualSPHysics's weakly compressible scheme instead of ISPH (`-wcsph`).
    pub wcsph: bool,
    /// DualSPHysics's formulation options, applied with `-wcsph` only.
    pub wcsph_overrides: crate::wcsph::setup::WcsphOverrides,
    pub device: DeviceChoice,
}

impl RunConfig {
    pub fn new(case: &Path, dirout: &Path) -> RunConfig {
        RunConfig {
            case: case.to_path_buf(),
            dirout: dirout.to_path_buf(),
            dirdataout: PathBuf::from("data"),
            tmax: None,
            tout: None,
            cfl: None,
            viscosity: None,
            visco_bound_factor: None,
            nsteps: None,
            isph: IsphOverrides::default(),
            partbegin: None,
            quiet: false,
            progress: true,
            command_line: String::new(),
            wcsph: false,
            wcsph_overrides: Default::default(),
            device: DeviceChoice::Auto,
        }
    }
}

/// What a finished run reports (also in Run.out / Run.csv).
#[derive(Clone, Debug, Default)]
pub struct RunSummary {
    pub steps: u64,
    pub last_part: u32,
    pub sim_time: f64,
    pub wall_seconds: f64,
    pub particles_out: u64,
    pub ppe_iterations: u64,
    /// Particle-steps whose pressure gradient was the truncated peak's (`CpuIsph::correct`).
    pub truncated_peaks: u64,
    pub n_fluid: usize,
    pub n_bound: usize,
    pub n_dummies: usize,
    pub interrupted: bool,
    /// Seconds per stage over the whole run (Run.out's timer block, like DualSPHysics's).
    pub stage_times: crate::isph::StageTimes,
}

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Case(#[from] CaseError),
    #[error(transparent)]
    Io(#[from] crate::io::Error),
    #[error("{0}")]
    Unsupported(String),
    #[error("{0}")]
    Backend(#[from] StepError),
    #[error("{path}: {source}")]
    Os {
        path: String,
        source: std::io::Error,
    },
    #[error("step {step} (t = {time:.6} s): {source}; the last good state was written to {part}")]
    Step {
        step: u64,
        time: f64,
        part: String,
        source: StepError,
    },
}

/// Set by Ctrl-C: the loop writes the current PART and stops.
pub fn interrupt_flag() -> Arc<AtomicBool> {
    static FLAG: std::sync::OnceLock<Arc<AtomicBool>> = std::sync::OnceLock::new();
    FLAG.get_or_init(|| Arc::new(AtomicBool::new(false)))
        .clone()
}

fn now_string() -> String {
    // dd-mm-yyyy hh:mm:ss in UTC, like DualSPHysics's log dates.
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    let days = (secs / 86400) as i64;
    let (y, m, d) = civil_from_days(days);
    let s = secs % 86400;
    format!(
        "{d:02}-{m:02}-{y:04} {:02}:{:02}:{:02}",
        s / 3600,
        (s / 60) % 60,
        s % 60
    )
}

/// Days since 1970-01-01 to a proleptic Gregorian date (Howard Hinnant's algorithm).
fn civil_from_days(z: i64) -> (i64, u32, u32) {
    let z = z + 719468;
    let era = z.div_euclid(146097);
    let doe = z - era * 146097;
    let yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
    let y = yoe + era * 400;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    (if m <= 2 { y + 1 } else { y }, m, d)
}

fn run_code() -> String {
    let t = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos())
        .unwrap_or(0);
    let mut x = (t as u64) ^ 0x9E37_79B9_7F4A_7C15;
    let alphabet = b"0123456789abcdefghijklmnopqrstuvwxyz";
    (0..8)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            alphabet[(x % 36) as usize] as char
        })
        .collect()
}

/// Runs a case to its TimeMax (or the overrides), writing the DualSPHysics output set.
pub fn run(cfg: &RunConfig) -> Result<RunSummary, RunError> {
    let t_start = Instant::now();
    let mut case = Case::load(&cfg.case)?;
    if cfg.wcsph {
        cfg.wcsph_overrides.apply(&mut case.params);
        crate::wcsph::setup::check_supported(&case).map_err(RunError::Unsupported)?;
    }
    if let Some(c) = cfg.cfl {
        case.cfl = c;
    }
    if let Some(v) = cfg.viscosity {
        case.params.viscosity = v;
    }
    if let Some(f) = cfg.visco_bound_factor {
        case.params.visco_bound_factor = f;
    }
    if cfg.wcsph && cfg.partbegin.is_some() {
        return Err(RunError::Unsupported(
            "-partbegin is not supported with -wcsph yet".into(),
        ));
    }
    let tmax = cfg.tmax.unwrap_or(case.params.time_max);
    let tout = cfg.tout.unwrap_or(case.params.time_out);
    std::fs::create_dir_all(&cfg.dirout).map_err(|e| RunError::Os {
        path: cfg.dirout.display().to_string(),
        source: e,
    })?;
    let data_dir = if cfg.dirdataout.as_os_str() == "." {
        cfg.dirout.clone()
    } else {
        cfg.dirout.join(&cfg.dirdataout)
    };
    let mut log = RunLog::create(&cfg.dirout, cfg.quiet).map_err(|e| RunError::Os {
        path: cfg.dirout.join("Run.out").display().to_string(),
        source: e,
    })?;
    let date = now_string();
    let code = run_code();
    log.line(APP_NAME);
    log.line(&"=".repeat(APP_NAME.len()));
    log.line(&format!("[Initialising JSphCpuSingle (ISPH)  {date}]"));
    log.line(&format!(
        "ProgramFile=\"{}\"",
        std::env::args().next().unwrap_or_default()
    ));
    log.line(&format!("XmlFile=\"{}.xml\"", cfg.case.display()));
    log.line(&format!("OutputDir=\"{}\"", cfg.dirout.display()));
    log.line(&format!("OutputDataDir=\"{}\"", data_dir.display()));
    if !cfg.command_line.is_empty() {
        log.line(&format!("CommandLine=\"{}\"", cfg.command_line));
    }
    log.line("**Basic case configuration is loaded");

    let mut opts = setup::options_for(&case);
    cfg.isph.apply(&mut opts);
    let mut scheme_lines = Vec::new();
    let mut cpart = 0u32;
    let (mut solver, n_dummies, device): (Box<dyn Solver>, usize, String) = if cfg.wcsph {
        let mut o = crate::wcsph::options_for(&case);
        o.mdbc2_wall_normal = cfg.wcsph_overrides.mdbc2_wall_normal.unwrap_or(false);
        scheme_lines = crate::wcsph::setup::log_lines(&case, &o);
        let s = crate::wcsph::CpuWcsph::from_case(&case, o).map_err(RunError::Unsupported)?;
        if let Some(m) = &s.mdbc {
            scheme_lines.push(format!(
                "  mDBC-WallDummies={} (completing the kernel support behind the walls)",
                thousands((s.p.n_bound - s.p.n_case_bound) as u64)
            ));
            scheme_lines.push(format!(
                "  mDBC-CorrectedParticles={}",
                thousands(m.n_corrected() as u64)
            ));
        }
        if matches!(cfg.device, DeviceChoice::Gpu(_)) {
            let msg = "-wcsph runs on the CPU only: ignoring -gpu";
            eprintln!("*** WARNING: {msg}.");
            log.line(&format!("*** {msg}."));
        }
        (Box::new(s), 0, cpu_device())
    } else {
        let (mut s, nd) = CpuIsph::from_case(&case, opts.clone());
        if let Some(pb) = &cfg.partbegin {
            restart_from(&mut s, pb)?;
            cpart = pb.first.unwrap_or(pb.begin);
        }
        let (solver, device) = choose_backend(s, cfg.device, &mut log)?;
        (solver, nd, device)
    };
    log.line(&format!(
        "Loaded particles: {}",
        thousands(case.pos.len() as u64)
    ));
    log.line(&format!(
        "MapRealPos(final)=({:.6},{:.6},{:.6})-({:.6},{:.6},{:.6})",
        case.map_pos_min[0],
        case.map_pos_min[1],
        case.map_pos_min[2],
        case.map_pos_max[0],
        case.map_pos_max[1],
        case.map_pos_max[2]
    ));
    log.line(&format!("**{}D-Simulation parameters:", case.dim()));
    log.line(&format!("CaseName=\"{}\"", case.name));
    for l in &scheme_lines {
        log.line(l);
    }
    if !cfg.wcsph {
        log.line("StepAlgorithm=\"ISPH projection (Cummins & Rudman 1999)\"");
        log.line(&format!("Kernel=\"{:?}\"", case.params.kernel));
        log.line(&format!(
        "Viscosity=\"Laminar (Morris 1997), nu={:.6e} m^2/s{}\"",
        case.nu(),
        match case.params.viscosity {
            crate::case::Viscosity::Artificial { alpha } =>
                format!(" converted from artificial alpha={alpha} (nu = alpha h c0 / (2(d+2)))"),
            _ => String::new(),
        }
    ));
        log.line(&format!("Laplacian=\"{:?}\"", opts.laplacian));
        log.line(&format!("Shifting=\"{:?}\"", opts.shift));
        log.line(&format!(
            "PPE=\"{:?}, {:?} preconditioner, tol={:e}, maxiter={}, AMG reuse={} steps\"",
            opts.krylov, opts.precond, opts.tol, opts.max_iter, opts.amg_reuse
        ));
        log.line(&format!("FreeSurfaceThreshold={}", opts.fs_threshold));
        log.line(&if opts.surface_scan {
            format!(
                "FreeSurfaceScan=\"Marrone et al. 2010 umbrella where lambda_min(M) <= {}\"",
                crate::isph::free_surface::SCAN_LAMBDA
            )
        } else {
            "FreeSurfaceScan=\"off\"".to_string()
        });
        log.line(if opts.peak_gradient {
            "PeakGradient=\"truncated positive peaks: air at p = 0 in the empty support\""
        } else {
            "PeakGradient=\"off\""
        });
        log.line(if opts.ppe_wall_velocity {
            "PpeWallVelocity=\"walls' own velocity in the PPE source\""
        } else {
            "PpeWallVelocity=\"mirrored, as the viscous term\""
        });
        log.line(&if opts.density_source > 0.0 {
            format!(
                "DensitySource=\"alpha={} (Shao & Lo 2003, relaxed as Asai et al. 2012)\"",
                opts.density_source
            )
        } else {
            "DensitySource=\"off\"".to_string()
        });
        log.line(&format!(
            "WallBoundary=\"Adami et al. 2012 extrapolation, {:?}\"",
            opts.slip
        ));
        log.line(&format!(
            "WallDummiesGenerated={} (completing the kernel support behind the walls)",
            thousands(n_dummies as u64)
        ));
        log.line(if case.bound_normals.is_some() {
            "WallNormals=\"from the case (mDBC BoundNor)\""
        } else {
            "WallNormals=\"inferred from the wall geometry\""
        });
    }
    log.line(&format!("CaseNp={}", thousands(case.pos.len() as u64)));
    log.line(&format!("CaseNbound={}", thousands(case.n_bound() as u64)));
    let (n_case_bound, n_fluid0) = solver.counts();
    log.line(&format!("CaseNfluid={}", thousands(n_fluid0 as u64)));
    log.line(&format!("Dp={}", case.dp));
    log.line(&format!("KernelH={:.6}", case.h));
    log.line(&format!("KernelSize={:.6}", 2.0 * case.h));
    log.line(&format!("RhopZero={}", case.rhop0));
    log.line(&format!("CFLnumber={}", opts.cfl));
    log.line(&format!("TimeMax={tmax}"));
    log.line(&format!("TimePart={tout}"));
    log.line(&format!(
        "Gravity=({:.6},{:.6},{:.6})",
        case.gravity[0], case.gravity[1], case.gravity[2]
    ));
    log.line(&format!("Threads={}", rayon::current_num_threads()));
    log.line(&format!("Device=\"{device}\""));

    let out = OutputSet::create(&data_dir, &case, &code, &date, cpart)?;
    let mut stats = PartStats::default();
    let t0 = solver.time();
    let keeps_good = solver.keeps_good_state();
    let mut last_good: Option<GoodState> = None;
    let p0 = {
        let v = solver.output()?;
        if !keeps_good {
            last_good = Some(GoodState {
                time: t0,
                particles: v.particles.clone(),
                density: v.density.map(<[f64]>::to_vec),
            });
        }
        out.write_part(cpart, t0, v.particles, v.div, v.density, 0, &stats)?
    };
    log.line(&format!(
        "{}        {} particles successfully stored",
        p0.file_stem().and_then(|s| s.to_str()).unwrap_or("Part"),
        thousands((n_case_bound + n_fluid0) as u64)
    ));
    let motion_ref = motion_refs(&case, solver.output()?.particles);
    if let Some(blocks) = &motion_ref {
        let path = data_dir.join(crate::io::partmotionref::PARTMOTIONREF_FILE);
        let first = case
            .blocks
            .iter()
            .find(|b| b.kind.is_bound())
            .map_or(0, |b| b.mk - b.mktype);
        crate::io::partmotionref::create(&path, APP_NAME, tout, first as u16, blocks)?;
        let t = solver.time();
        append_motion_ref(&data_dir, blocks, cpart, t, 0, solver.output()?.particles)?;
    }
    log.line(&format!(
        "[Initialising simulation ({code})  {}]",
        now_string()
    ));
    log.line(
        "PART   PartTime   TotalSteps   Steps    Particles    PPE-iters   Time/Sec   Finish time",
    );
    log.line("=====  =========  ===========  =======  ===========  ==========  =========  ===================");

    let mut steps_csv = StepsCsv::create(&cfg.dirout).map_err(|e| RunError::Os {
        path: cfg.dirout.join("RunSteps.csv").display().to_string(),
        source: e,
    })?;
    let bar = if cfg.progress && !cfg.quiet {
        let b = indicatif::ProgressBar::new(((tmax - solver.time()).max(0.0) * 1e3) as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} t={msg} s  [{elapsed_precise} < {eta_precise}]",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        Some(b)
    } else {
        None
    };
    let interrupted = interrupt_flag();
    let t_sim = Instant::now();
    let mut next_out = ((solver.time() / tout).floor() + 1.0) * tout;
    let mut gone: Vec<(u32, [f64; 3], [f64; 3])> = Vec::new();
    let mut summary = RunSummary {
        n_fluid: n_fluid0,
        n_bound: n_case_bound,
        n_dummies,
        ..Default::default()
    };
    let mut forces: Option<std::io::BufWriter<std::fs::File>> = None;
    let mut part_iters = 0u64;
    let mut part_start = Instant::now();
    stats.dtmin = f64::INFINITY;
    loop {
        if solver.time() >= tmax - 1e-12 {
            break;
        }
        if let Some(n) = cfg.nsteps {
            if summary.steps >= n {
                break;
            }
        }
        let stop = interrupted.load(Ordering::SeqCst);
        let dt = solver.next_dt();
        let t0 = Instant::now();
        let result = if stop { None } else { Some(solver.step(dt)) };
        match result {
            Some(Ok(rep)) => {
                let (iters, res) = rep
                    .ppe
                    .map(|s| (s.iterations, s.rel_residual))
                    .unwrap_or((0, 0.0));
                summary.steps += 1;
                summary.ppe_iterations += iters as u64;
                summary.truncated_peaks += rep.n_peaks as u64;
                part_iters += iters as u64;
                stats.steps += 1;
                stats.nsteps_part += 1;
                stats.dtsum += dt;
                stats.dtmin = stats.dtmin.min(dt);
                stats.dtmax = stats.dtmax.max(dt);
                steps_csv.row(
                    summary.steps,
                    solver.time(),
                    dt,
                    iters,
                    res,
                    rep.n_free_surface,
                    rep.n_peaks,
                    rep.max_speed,
                    t0.elapsed().as_secs_f64(),
                    &rep.timings,
                );
                summary.stage_times += rep.timings;
                if !rep.block_forces.is_empty() {
                    forces_csv(
                        &mut forces,
                        &cfg.dirout,
                        &case,
                        solver.time(),
                        summary.steps,
                        &rep,
                    )?;
                }
                gone.extend(rep.excluded);
                if let Some(b) = &bar {
                    b.set_position((solver.time() * 1e3) as u64);
                    b.set_message(format!("{:.4}", solver.time()));
                }
            }
            Some(Err(e)) => {
                // Write the last good state as the next PART, then report.
                cpart += 1;
                let good = match solver.good_state() {
                    Some(g) => g?,
                    None => last_good.take().ok_or_else(|| {
                        RunError::Unsupported("no state kept before the failed step".into())
                    })?,
                };
                let last_time = good.time;
                let div = vec![0.0; good.particles.len()];
                let path = out.write_part(
                    cpart,
                    last_time,
                    &good.particles,
                    &div,
                    good.density.as_deref(),
                    0,
                    &stats,
                )?;
                if let Some(b) = &bar {
                    b.abandon();
                }
                log.line(&format!("*** Exception: {e}"));
                log.flush();
                steps_csv.flush();
                return Err(RunError::Step {
                    step: summary.steps + 1,
                    time: last_time,
                    part: path.display().to_string(),
                    source: e,
                });
            }
            None => {}
        }
        if stop || solver.time() >= next_out - 1e-12 || solver.time() >= tmax - 1e-12 {
            cpart += 1;
            stats.timesim = t_sim.elapsed().as_secs_f64();
            stats.run_time = part_start.elapsed().as_secs_f64();
            if stats.dtmin == f64::INFINITY {
                stats.dtmin = 0.0;
            }
            let t = solver.time();
            {
                let v = solver.output()?;
                out.write_part(
                    cpart,
                    t,
                    v.particles,
                    v.div,
                    v.density,
                    gone.len() as u32,
                    &stats,
                )?;
                if let Some(blocks) = &motion_ref {
                    append_motion_ref(
                        &data_dir,
                        blocks,
                        cpart,
                        t,
                        summary.steps as u32,
                        v.particles,
                    )?;
                }
            }
            if !gone.is_empty() {
                out.write_out(cpart, solver.time(), &gone)?;
                summary.particles_out += gone.len() as u64;
            }
            let elapsed = t_sim.elapsed().as_secs_f64();
            let rate = if solver.time() > 0.0 {
                elapsed / solver.time()
            } else {
                0.0
            };
            let row = format!(
                "{:05}  {:9.6}  {:>11}  {:>7}  {:>11}  {:>10.1}  {:9.2}  {}",
                cpart,
                solver.time(),
                thousands(summary.steps),
                thousands(stats.nsteps_part),
                thousands({
                    let (b, f) = solver.counts();
                    (b + f) as u64
                }),
                part_iters as f64 / stats.nsteps_part.max(1) as f64,
                rate,
                finish_estimate(rate * (tmax - solver.time()))
            );
            if let Some(b) = &bar {
                // Printed above the bar; Run.out gets it too.
                b.println(&row);
                log.line_file_only(&row);
            } else {
                log.line(&row);
            }
            if !gone.is_empty() {
                log.line(&format!(
                    "  Particles out: {}  (total out: {})",
                    gone.len(),
                    summary.particles_out
                ));
            }
            gone.clear();
            stats.nsteps_part = 0;
            stats.dtsum = 0.0;
            stats.dtmin = f64::INFINITY;
            stats.dtmax = 0.0;
            part_iters = 0;
            part_start = Instant::now();
            while next_out <= solver.time() + 1e-12 {
                next_out += tout;
            }
            if stop {
                summary.interrupted = true;
                break;
            }
        }
        if !keeps_good {
            let t = solver.time();
            let v = solver.output()?;
            let g = last_good.get_or_insert_with(|| GoodState {
                time: t,
                particles: v.particles.clone(),
                density: None,
            });
            g.time = t;
            g.particles.clone_from(v.particles);
            match (v.density, g.density.as_mut()) {
                (Some(d), Some(keep)) => {
                    keep.clear();
                    keep.extend_from_slice(d);
                }
                (d, _) => g.density = d.map(<[f64]>::to_vec),
            }
        }
    }
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    summary.last_part = cpart;
    summary.sim_time = solver.time();
    summary.wall_seconds = t_start.elapsed().as_secs_f64();
    let tsim = t_sim.elapsed().as_secs_f64();
    log.line("");
    log.line(&format!(
        "[Simulation {}  {}]",
        if summary.interrupted {
            "INTERRUPTED"
        } else {
            "finished"
        },
        now_string()
    ));
    log.line(&format!(
        "Particles of simulation (initial)....: {}",
        thousands((n_case_bound + summary.n_fluid) as u64)
    ));
    log.line(&format!(
        "Excluded particles...................: {}",
        thousands(summary.particles_out)
    ));
    log.line(&format!(
        "Total Runtime........................: {:.6} sec.",
        summary.wall_seconds
    ));
    log.line(&format!(
        "Simulation Runtime...................: {tsim:.6} sec."
    ));
    if solver.time() > 0.0 {
        log.line(&format!(
            "Runtime per physical second..........: {:.6} sec.",
            tsim / solver.time()
        ));
    }
    log.line(&format!(
        "Steps per second.....................: {:.6}",
        summary.steps as f64 / tsim.max(1e-12)
    ));
    log.line(&format!(
        "Steps of simulation..................: {}",
        thousands(summary.steps)
    ));
    log.line(&format!(
        "PPE iterations per step (mean)........: {:.2}",
        summary.ppe_iterations as f64 / summary.steps.max(1) as f64
    ));
    if !cfg.wcsph {
        log.line(&format!(
            "Truncated peaks (particle-steps).....: {}",
            thousands(summary.truncated_peaks)
        ));
    }
    if let Some(s) = solver.preconditioner_setups() {
        log.line(&format!("GPU AMG set-ups.......................: {s}"));
    }
    log.line(&format!(
        "PART files...........................: {}",
        cpart + 1
    ));
    let st = &summary.stage_times;
    log.line("");
    log.line("[Stage times]");
    for (name, v) in [
        ("Neighbours (advect, cells)", st.neighbours),
        ("Sweeps (walls, fluid, predictor)", st.sweeps),
        ("PPE assembly", st.assemble),
        ("PPE solve", st.solve),
        ("Corrector", st.correct),
        ("Shifting, exclusion", st.shift),
    ] {
        log.line(&format!(
            "{:.<37}: {:.3} sec. ({:.1}%)",
            format!("{name} "),
            v,
            100.0 * v / tsim.max(1e-12)
        ));
    }
    log.line("");
    log.line("[Output files]");
    log.line("- Part_Head.ibi4....: Header of simulation data with mk blocks.");
    log.line("- Part_XXXX.bi4.....: Particle data (Idp, Pos, Vel, Rhop=rho0, Press, Div).");
    log.line("- PartInfo.ibi4.....: Information of each PART.");
    log.line("- PartOut_000.obi4..: Particles excluded from the domain.");
    log.line("- RunSteps.csv......: Time step and PPE statistics of every step.");
    log.line("");
    log.line(&format!(
        "Finished execution (code={}).",
        if summary.interrupted { 1 } else { 0 }
    ));
    log.flush();
    steps_csv.flush();
    if let Some(w) = forces.as_mut() {
        let _ = std::io::Write::flush(w);
    }
    let _ = log::write_run_csv(
        &cfg.dirout,
        &case.name,
        &format!("{code}-{APP_NAME}"),
        &date,
        case.pos.len() as u64,
        tsim,
        summary.wall_seconds,
        summary.steps,
        solver.time(),
        cpart,
        summary.particles_out,
        &device,
        &format!(
            "{} - {}D - ISPH - {:?}",
            case.name,
            case.dim(),
            case.params.kernel
        ),
        case.n_bound() as u64,
        case.count_of(crate::case::BlockKind::Fixed),
        case.dp,
        case.h,
    );
    Ok(summary)
}

/// Reference particles of every moving block for `PartMotionRef.ibi4` (`None`: nothing moves).
/// Case boundary particles sit at the index of their Idp.
fn motion_refs(
    case: &Case,
    p: &crate::sph::state::Particles,
) -> Option<Vec<crate::io::partmotionref::BlockRefs>> {
    let blocks: Vec<_> = case
        .blocks
        .iter()
        .filter(|b| b.kind == crate::case::BlockKind::Moving)
        .map(|b| {
            let ids: Vec<u32> = (b.begin..b.begin + b.count).collect();
            let pos: Vec<[f64; 3]> = ids.iter().map(|&i| p.pos[i as usize]).collect();
            crate::io::partmotionref::BlockRefs {
                mkbound: b.mktype as u16,
                refs: crate::io::partmotionref::choose_refs(&ids, &pos),
            }
        })
        .collect();
    (!blocks.is_empty()).then_some(blocks)
}

fn append_motion_ref(
    data_dir: &Path,
    blocks: &[crate::io::partmotionref::BlockRefs],
    cpart: u32,
    time: f64,
    step: u32,
    p: &crate::sph::state::Particles,
) -> Result<(), RunError> {
    let mut posref = vec![[0.0; 3]; 3 * blocks.len()];
    for (b, blk) in blocks.iter().enumerate() {
        for (k, (id, _)) in blk.refs.iter().take(3).enumerate() {
            posref[3 * b + k] = p.pos[*id as usize];
        }
    }
    let path = data_dir.join(crate::io::partmotionref::PARTMOTIONREF_FILE);
    crate::io::partmotionref::append(&path, cpart, time, step, &posref)?;
    Ok(())
}

/// One row per moving block and step of `BlockForces.csv` (created at the first row): the
/// force of the fluid on the block, pressure and viscous parts, in DualSPHysics's CSV style.
fn forces_csv(
    file: &mut Option<std::io::BufWriter<std::fs::File>>,
    dirout: &Path,
    case: &Case,
    time: f64,
    step: u64,
    rep: &crate::isph::StepReport,
) -> Result<(), RunError> {
    use std::io::Write;
    let path = dirout.join("BlockForces.csv");
    let os = |e: std::io::Error| RunError::Os {
        path: path.display().to_string(),
        source: e,
    };
    if file.is_none() {
        let mut w = std::io::BufWriter::new(std::fs::File::create(&path).map_err(os)?);
        writeln!(
            w,
            "Time [s];Step;Ref;Mk;Fpx [N];Fpy [N];Fpz [N];Fvx [N];Fvy [N];Fvz [N];Fx [N];Fy [N];Fz [N]"
        )
        .map_err(os)?;
        *file = Some(w);
    }
    let Some(w) = file.as_mut() else {
        return Ok(());
    };
    for f in &rep.block_forces {
        let mk = case
            .blocks
            .iter()
            .find(|b| b.refmotion == Some(f.reference))
            .map_or(0, |b| b.mk);
        let (p, v) = (f.pressure, f.viscous);
        writeln!(
            w,
            "{time:.9};{step};{};{mk};{:e};{:e};{:e};{:e};{:e};{:e};{:e};{:e};{:e}",
            f.reference,
            p[0],
            p[1],
            p[2],
            v[0],
            v[1],
            v[2],
            p[0] + v[0],
            p[1] + v[1],
            p[2] + v[2]
        )
        .map_err(os)?;
    }
    Ok(())
}

fn finish_estimate(remaining: f64) -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs_f64())
        .unwrap_or(0.0)
        + remaining.max(0.0);
    let s = secs as u64;
    let (y, m, d) = civil_from_days((s / 86400) as i64);
    let t = s % 86400;
    format!(
        "{d:02}-{m:02}-{y:04} {:02}:{:02}:{:02}",
        t / 3600,
        (t / 60) % 60,
        t % 60
    )
}

fn cpu_device() -> String {
    format!("CPU {} threads", rayon::current_num_threads())
}

/// Moves the ISPH solver to the GPU when `choice` asks for one (or, for `Auto`, when a
/// hardware adapter is present); says in Run.out (and, where the user asked for the GPU, on
/// stderr) what runs where and why. Returns the solver and the device for Run.out/Run.csv.
fn choose_backend(
    cpu: CpuIsph,
    choice: DeviceChoice,
    log: &mut RunLog,
) -> Result<(Box<dyn Solver>, String), RunError> {
    use crate::gpu::{GpuDevice, GpuError, GpuIsph};
    let opened: Result<Option<(usize, GpuDevice)>, GpuError> = match choice {
        DeviceChoice::Cpu => Ok(None),
        DeviceChoice::Auto => GpuDevice::best_hardware().transpose(),
        DeviceChoice::Gpu(None) => GpuDevice::new().map(|d| Some((0, d))),
        DeviceChoice::Gpu(Some(id)) => GpuDevice::with_id(id).map(|d| Some((id, d))),
    };
    let explicit = matches!(choice, DeviceChoice::Gpu(_));
    let fall_back = |log: &mut RunLog, why: String, cpu: CpuIsph| {
        let msg = format!("no GPU used ({why}); running on the CPU");
        if explicit {
            eprintln!("*** WARNING: {msg}.");
        }
        log.line(&format!("*** {msg}."));
        let adapters = crate::gpu::device::list_adapters();
        log.line(&format!(
            "GPU adapters: {}",
            if adapters.is_empty() {
                "none".to_string()
            } else {
                adapters
                    .iter()
                    .enumerate()
                    .map(|(k, a)| format!("{k}: {a}"))
                    .collect::<Vec<_>>()
                    .join("; ")
            }
        ));
        (Box::new(cpu) as Box<dyn Solver>, cpu_device())
    };
    let (id, dev) = match opened {
        Ok(Some(d)) => d,
        Ok(None) if choice == DeviceChoice::Cpu => return Ok((Box::new(cpu), cpu_device())),
        Ok(None) => {
            let why =
                "no hardware GPU adapter; software adapters such as lavapipe run only with -gpu";
            return Ok(fall_back(log, why.into(), cpu));
        }
        Err(e) => return Ok(fall_back(log, e.to_string(), cpu)),
    };
    let report = dev.report.clone();
    let label = format!("GPU {id}: {report}");
    if let Some(why) = gpu_lacks(&cpu) {
        return Ok(fall_back(log, format!("{}: {why}", report.name), cpu));
    }
    match GpuIsph::new(dev, cpu.kernel, cpu.opts.clone(), cpu.phys.clone(), &cpu.p) {
        Ok(mut g) => {
            g.time = cpu.time;
            g.nstep = cpu.nstep;
            g.set_motion(cpu.motion.clone());
            log.line(&format!("PPE on the GPU: {}", g.ppe_description()));
            log.line(&format!(
                "PPE columns and values on the GPU: {}",
                g.ppe_storage_description()
            ));
            if report.software {
                let msg = format!(
                    "{} is a software adapter, slower than the CPU path",
                    report.name
                );
                eprintln!("*** WARNING: {msg}.");
                log.line(&format!("*** {msg}."));
            }
            Ok((Box::new(g), label))
        }
        // The user asked for this GPU and the case does not fit it: say so and stop.
        Err(e @ GpuError::TooLarge { .. }) if explicit => Err(RunError::Unsupported(format!(
            "the case does not fit {}: {e}",
            report.name
        ))),
        Err(e) => Ok(fall_back(log, format!("{}: {e}", report.name), cpu)),
    }
}

/// What the case needs that the GPU stages do not have yet, or None. They implement the CPU's
/// whole algorithm (boundary motion, enclosed flows, periodic domains, the density-invariance
/// source); what remains is refused by `GpuIsph::new` itself with its reason (a periodic shift
/// of the other coordinates, buffers above the binding limit), so this is the place for an
/// option the device stages may lack in the future.
fn gpu_lacks(_cpu: &CpuIsph) -> Option<&'static str> {
    None
}

/// `-partbegin`: positions, velocities and pressures from one of our PARTs (keyed by Idp);
/// particles absent from it were excluded and stay out.
fn restart_from(solver: &mut dyn Solver, pb: &PartBegin) -> Result<(), RunError> {
    let path = pb.dir.join(crate::io::part::part_file_name(pb.begin));
    let (_hdr, part) = crate::io::read_part(&path)?;
    let pos = part.pos.to_f64();
    let press = part.extra_f32("Press");
    let mut by_id = std::collections::HashMap::with_capacity(part.idp.len());
    for (k, &id) in part.idp.iter().enumerate() {
        by_id.insert(id, k);
    }
    let p = solver.particles_mut()?;
    let mut keep = vec![true; p.len()];
    for (i, kept) in keep.iter_mut().enumerate() {
        if i >= p.n_case_bound && i < p.n_bound {
            continue; // generated dummies stay where they are
        }
        match by_id.get(&p.idp[i]) {
            Some(&k) => {
                p.pos[i] = pos[k];
                let v = part.vel[k];
                p.vel[i] = [v[0] as f64, v[1] as f64, v[2] as f64];
                if let Some(pr) = press {
                    p.press[i] = pr[k] as f64;
                }
            }
            None if i >= p.n_bound => *kept = false,
            None => {
                return Err(RunError::Unsupported(format!(
                    "{}: boundary particle Idp {} is missing",
                    path.display(),
                    p.idp[i]
                )))
            }
        }
    }
    p.retain(&keep);
    solver.set_time(part.values.time_step, part.values.step as u64);
    Ok(())
}
