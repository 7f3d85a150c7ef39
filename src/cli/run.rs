//! `isph run` / `DualSPHysics5.4CPU_linux64`: DualSPHysics's command line (formats.md §4.3)
//! plus our `-isph_*` options.

use std::path::PathBuf;

use super::args::{self, Opt, Token};
use crate::case::Viscosity;
use crate::isph::options::{KrylovKind, Laplacian, Precond, ShiftForm, SlipMode};
use crate::run::{self, PartBegin, RunConfig};

pub const HELP: &str = "\
Usage: isph run [case [dirout]] [options]     (also: DualSPHysics5.4CPU_linux64 ...)
  case      GenCase output without extension (<case>.xml + <case>.bi4)
  dirout    output folder (default: current folder)
DualSPHysics options understood:
  -name <case> -dirout <dir> -dirdataout <dir> -runname <name>
  -cpu -gpu[:id] -ompthreads:<n> -tmax:<t> -tout:<t> -cfl:<c> -nsteps:<n>
  -partbegin:<begin>[:<first>] <dir>   restart from <dir>/Part_<begin>.bi4
  -sv:<formats> -svres[:0/1] -svtimers -nortimes ...  accepted (binx output is always written)
  WCSPH formulation options (-dbc -mdbc -verlet -symplectic -ddt ... -shifting ...) apply
  to -wcsph runs; ISPH accepts them with a warning: the projection method replaces them.
ISPH options (ours):
  -isph_fs:<D>          free-surface threshold on the position divergence (2-D 1.5, 3-D 2.4)
  -isph_shift:none|lind[:A]|cs[:C]   shifting form (default lind:2)
  -isph_laplacian:standard|schwaiger (default schwaiger)
  -isph_slip:wall|noslip|freeslip     wall velocity seen by the fluid (default from SlipMode)
  -isph_solver:bicgstab|gmres  -isph_precond:jacobi|amg|auto  -isph_tol:<t> -isph_maxiter:<n>
  -isph_amgreuse:<n> (steps one AMG hierarchy serves; 0 = rebuild every step)
  -isph_reorder:<n>  (steps between re-sorts of the fluid by cell; 0 = never)
  -isph_dt:<dt>         fixed time step
  -isph_densrc:<a>      density-invariance PPE source a(1 - sigma/sigma0)/dt^2 (default 0 = off)
  -isph_fsscan:0|1      Marrone et al. (2010) geometric scan for surface particles the
                        divergence test misses (default 1)
  -isph_peakgrad:0|1    a positive pressure peak on a support the surface cuts takes its
                        gradient with air at p = 0 in the empty part (default 1)
  -viscoart:<alpha> -viscolam:<nu> -viscoboundfactor:<f>   override the case's viscosity
                        (an artificial alpha becomes nu = alpha h c0 / (2(d+2)) as the case's does)
  -wcsph                run DualSPHysics's weakly compressible scheme instead (comparisons)
  -quiet -noprogress
Device: -cpu runs on the CPU; -gpu[:id] on the preferred (or id-th) wgpu adapter, software
  ones (lavapipe) included; without either, a hardware GPU when present, else the CPU.
  Run.out names the device and why a GPU was not used.
";

/// Options whose value is the next argument.
const WITH_VALUE: &[&str] = &["name", "dirout", "dirdataout", "runname", "partbegin"];

/// WCSPH formulation switches: accepted for drop-in scripts, meaningless for ISPH.
const WCSPH_ONLY: &[&str] = &[
    "viscolamsps",
    "ddtramp",
    "cellmode",
    "cellfixed",
    "stable",
    "rhopout",
    "ftpause",
];

/// Accepted and without effect on our output (binx + info are always written).
const OUTPUT_ONLY: &[&str] = &[
    "sv",
    "svres",
    "svtimers",
    "svdomainvtk",
    "svnormals",
    "svpips",
    "saveposdouble",
    "svextraparts",
    "createdirs",
    "csvsep",
    "nortimes",
    "svsteps",
    "restartchrono",
    "toutx",
];

pub fn main(argv: &[String]) -> i32 {
    match parse(argv) {
        Ok(Parsed::Help) => {
            print!("{HELP}");
            0
        }
        Ok(Parsed::Run(cfg, threads)) => {
            if let Some(n) = threads {
                // Only the first pool configuration counts; a second call is harmless.
                let _ = rayon::ThreadPoolBuilder::new()
                    .num_threads(n)
                    .build_global();
            }
            install_ctrlc();
            // The run loop itself runs on a pool worker: a parallel loop started from a
            // non-pool thread is injected into the pool and the caller sleeps until it ends,
            // two context switches per loop, and a step starts hundreds of loops (every
            // Krylov vector update and AMG level).
            match rayon::scope(|_| run::run(&cfg)) {
                Ok(s) if s.interrupted => {
                    eprintln!("*** Interrupted: PART {} written.", s.last_part);
                    1
                }
                Ok(_) => 0,
                Err(e) => {
                    eprintln!("*** Exception: {e}");
                    eprintln!("Finished execution (code=1).");
                    1
                }
            }
        }
        Err(msg) => {
            eprintln!("*** Exception: {msg}");
            eprintln!("Finished execution (code=1).");
            1
        }
    }
}

fn install_ctrlc() {
    let flag = run::interrupt_flag();
    // Failing to install the handler only loses the graceful Ctrl-C.
    let _ = ctrlc::set_handler(move || {
        flag.store(true, std::sync::atomic::Ordering::SeqCst);
    });
}

pub enum Parsed {
    Help,
    Run(Box<RunConfig>, Option<usize>),
}

fn num(o: &Opt, i: usize) -> Result<f64, String> {
    o.arg(i)
        .and_then(|s| s.trim().parse::<f64>().ok())
        .ok_or_else(|| format!("Option '{}': a number was expected.", o.text))
}

/// A `:0|1` switch; the bare option means on.
fn on_off(o: &Opt) -> Result<bool, String> {
    match o.arg(0).unwrap_or("1") {
        "1" => Ok(true),
        "0" => Ok(false),
        _ => Err(format!("Option '{}': expected 0 or 1.", o.text)),
    }
}

fn nonneg(o: &Opt) -> Result<f64, String> {
    match num(o, 0)? {
        v if v >= 0.0 && v.is_finite() => Ok(v),
        _ => Err(format!("Option '{}': a value >= 0 was expected.", o.text)),
    }
}

/// One of DualSPHysics's formulation options that the WCSPH mode applies (see
/// [`crate::wcsph::setup::WcsphOverrides`]), with DualSPHysics's spellings.
fn wcsph_option(o: &Opt, w: &mut crate::wcsph::setup::WcsphOverrides) -> Result<(), String> {
    use crate::sph::kernel::KernelKind;
    let word = o.arg(0).unwrap_or("").trim().to_ascii_lowercase();
    match o.key.as_str() {
        "ddt" => {
            w.density_dt = Some(match word.as_str() {
                "none" | "0" => 0,
                "1" => 1,
                "2" => 2,
                "3" => 3,
                _ => return Err(format!("Option '{}': expected none, 1, 2 or 3.", o.text)),
            })
        }
        "ddtvalue" => w.density_dt_value = Some(nonneg(o)?),
        "shifting" => {
            w.shifting = Some(match word.as_str() {
                "none" | "0" => 0,
                "nobound" | "1" => 1,
                "nofixed" | "2" => 2,
                "full" | "3" => 3,
                "fulladv" => {
                    return Err(format!(
                        "Option '{}': the advanced shifting (fulladv) is not supported by the \
                         WCSPH mode; use none, nobound, nofixed or full.",
                        o.text
                    ))
                }
                _ => {
                    return Err(format!(
                        "Option '{}': expected none, nobound, nofixed or full.",
                        o.text
                    ))
                }
            })
        }
        "symplectic" => w.step_algorithm = Some(2),
        "verlet" => {
            w.step_algorithm = Some(1);
            if o.arg(0).is_some() {
                match num(o, 0)? {
                    v if v >= 1.0 && v.fract() == 0.0 => w.verlet_steps = Some(v as u32),
                    _ => {
                        return Err(format!(
                            "Option '{}': a step count >= 1 was expected.",
                            o.text
                        ))
                    }
                }
            }
        }
        "dbc" => w.boundary = Some((1, 1)),
        "mdbc" => w.boundary = Some((2, 1)),
        "mdbc_noslip" => w.boundary = Some((2, 2)),
        "mdbc_freeslip" => w.boundary = Some((2, 3)),
        "wcsph_mdbc2visc" => {
            w.mdbc2_wall_normal = Some(match word.as_str() {
                "tangential" => false,
                "wallnormal" => true,
                _ => {
                    return Err(format!(
                        "Option '{}': expected tangential or wallnormal.",
                        o.text
                    ))
                }
            })
        }
        "wendland" => w.kernel = Some(KernelKind::Wendland),
        "cubic" => w.kernel = Some(KernelKind::Cubic),
        _ => {
            return Err(format!(
                "Option '{}' is not a WCSPH formulation option.",
                o.text
            ))
        }
    }
    w.given.push(o.text.clone());
    Ok(())
}

pub fn parse(argv: &[String]) -> Result<Parsed, String> {
    let toks = args::parse(argv, WITH_VALUE).map_err(|e| e.message)?;
    let mut positional: Vec<String> = Vec::new();
    let mut case: Option<PathBuf> = None;
    let mut dirout: Option<PathBuf> = None;
    let mut cfg = RunConfig::new(&PathBuf::new(), &PathBuf::new());
    let mut threads = None;
    for t in toks {
        let o = match t {
            Token::Positional(p) => {
                positional.push(p);
                continue;
            }
            Token::Opt(o) => o,
        };
        let key = o.key.as_str();
        match key {
            "h" | "help" | "-help" => return Ok(Parsed::Help),
            "name" => case = o.value.clone().map(PathBuf::from),
            "dirout" => dirout = o.value.clone().map(PathBuf::from),
            "dirdataout" => {
                cfg.dirdataout = PathBuf::from(o.value.clone().unwrap_or_default());
            }
            "runname" => {}
            "cpu" => cfg.device = run::DeviceChoice::Cpu,
            "gpu" => {
                cfg.device = run::DeviceChoice::Gpu(match o.arg(0) {
                    Some(_) => Some(num(&o, 0)? as usize),
                    None => None,
                })
            }
            "ompthreads" => threads = Some(num(&o, 0)? as usize).filter(|n| *n > 0),
            "tmax" => cfg.tmax = Some(num(&o, 0)?),
            "tout" => cfg.tout = Some(num(&o, 0)?),
            "cfl" => cfg.cfl = Some(num(&o, 0)?),
            // DualSPHysics's viscosity overrides; ISPH converts an artificial α as it does the
            // case's own (spec/isph.md §11).
            "viscoart" => cfg.viscosity = Some(Viscosity::Artificial { alpha: nonneg(&o)? }),
            "viscolam" => cfg.viscosity = Some(Viscosity::Laminar { nu: nonneg(&o)? }),
            "viscoboundfactor" => cfg.visco_bound_factor = Some(nonneg(&o)?),
            "nsteps" => cfg.nsteps = Some(num(&o, 0)? as u64),
            "partbegin" => {
                let begin = num(&o, 0)? as u32;
                let first = if o.arg(1).is_some() {
                    Some(num(&o, 1)? as u32)
                } else {
                    None
                };
                let dir = o
                    .value
                    .clone()
                    .ok_or_else(|| "Option -partbegin needs the folder of the PART.".to_string())?;
                cfg.partbegin = Some(PartBegin {
                    begin,
                    first,
                    dir: PathBuf::from(dir),
                });
            }
            "quiet" => cfg.quiet = true,
            "wcsph" => cfg.wcsph = true,
            "noprogress" => cfg.progress = false,
            "isph_fs" => cfg.isph.fs_threshold = Some(num(&o, 0)?),
            "isph_tol" => cfg.isph.tol = Some(num(&o, 0)?),
            "isph_maxiter" => cfg.isph.max_iter = Some(num(&o, 0)? as usize),
            "isph_amgreuse" => cfg.isph.amg_reuse = Some(num(&o, 0)? as u32),
            "isph_reorder" => cfg.isph.reorder_every = Some(num(&o, 0)? as u32),
            "isph_dt" => cfg.isph.dt_fixed = Some(num(&o, 0)?),
            "isph_densrc" => {
                let a = num(&o, 0)?;
                if !(0.0..=1.0).contains(&a) {
                    return Err(format!(
                        "Option '{}': expected a relaxation between 0 and 1.",
                        o.text
                    ));
                }
                cfg.isph.density_source = Some(a);
            }
            "isph_fsscan" => cfg.isph.surface_scan = Some(on_off(&o)?),
            "isph_peakgrad" => cfg.isph.peak_gradient = Some(on_off(&o)?),
            "isph_wallsrc" => {
                cfg.isph.ppe_wall_velocity =
                    Some(match o.arg(0).unwrap_or("").to_ascii_lowercase().as_str() {
                        "mirror" => false,
                        "wall" => true,
                        _ => return Err(format!("Option '{}': expected mirror or wall.", o.text)),
                    })
            }
            "isph_shift" => {
                cfg.isph.shift = Some(match o.arg(0).unwrap_or("").to_ascii_lowercase().as_str() {
                    "none" | "0" => ShiftForm::None,
                    "lind" => ShiftForm::Lind(if o.arg(1).is_some() { num(&o, 1)? } else { 2.0 }),
                    "cs" => {
                        ShiftForm::ConstantCs(if o.arg(1).is_some() { num(&o, 1)? } else { 0.5 })
                    }
                    _ => {
                        return Err(format!(
                            "Option '{}': expected none, lind[:A] or cs[:C].",
                            o.text
                        ))
                    }
                })
            }
            "isph_laplacian" => {
                cfg.isph.laplacian =
                    Some(match o.arg(0).unwrap_or("").to_ascii_lowercase().as_str() {
                        "standard" => Laplacian::Standard,
                        "schwaiger" => Laplacian::Schwaiger,
                        _ => {
                            return Err(format!(
                                "Option '{}': expected standard or schwaiger.",
                                o.text
                            ))
                        }
                    })
            }
            "isph_slip" => {
                cfg.isph.slip = Some(match o.arg(0).unwrap_or("").to_ascii_lowercase().as_str() {
                    "wall" | "none" => SlipMode::WallVelocity,
                    "noslip" => SlipMode::NoSlip,
                    "freeslip" => SlipMode::FreeSlip,
                    _ => {
                        return Err(format!(
                            "Option '{}': expected wall, noslip or freeslip.",
                            o.text
                        ))
                    }
                })
            }
            "isph_solver" => {
                cfg.isph.krylov = Some(match o.arg(0).unwrap_or("").to_ascii_lowercase().as_str() {
                    "bicgstab" => KrylovKind::BiCgStab,
                    "gmres" => KrylovKind::Gmres,
                    _ => return Err(format!("Option '{}': expected bicgstab or gmres.", o.text)),
                })
            }
            "isph_precond" => {
                cfg.isph.precond =
                    Some(match o.arg(0).unwrap_or("").to_ascii_lowercase().as_str() {
                        "jacobi" => Precond::Jacobi,
                        "amg" => Precond::Amg,
                        "auto" => Precond::Auto,
                        _ => {
                            return Err(format!(
                                "Option '{}': expected jacobi, amg or auto.",
                                o.text
                            ))
                        }
                    })
            }
            "ddt" | "ddtvalue" | "shifting" | "symplectic" | "verlet" | "wendland" | "cubic"
            | "dbc" | "mdbc" | "mdbc_noslip" | "mdbc_freeslip" | "wcsph_mdbc2visc" => {
                wcsph_option(&o, &mut cfg.wcsph_overrides)?
            }
            k if WCSPH_ONLY.contains(&k) => eprintln!(
                "*** WARNING: option '{}' configures the WCSPH scheme and is ignored by ISPH.",
                o.text
            ),
            k if OUTPUT_ONLY.contains(&k) => {}
            _ => {
                return Err(format!(
                    "Parameter \"{}\" unrecognised or invalid. (Level cfg:0, Parameter:{})",
                    o.text, o.text
                ))
            }
        }
    }
    if !cfg.wcsph {
        for o in &cfg.wcsph_overrides.given {
            eprintln!(
                "*** WARNING: option '{o}' configures the WCSPH scheme and is ignored by ISPH."
            );
        }
    }
    let mut pos = positional.into_iter();
    if case.is_none() {
        case = pos.next().map(PathBuf::from);
    }
    if dirout.is_none() {
        dirout = pos.next().map(PathBuf::from);
    }
    if let Some(extra) = pos.next() {
        return Err(format!("Unexpected argument \"{extra}\"."));
    }
    let Some(case) = case else {
        return Ok(Parsed::Help);
    };
    cfg.case = case;
    cfg.dirout = dirout.unwrap_or_else(|| PathBuf::from("."));
    cfg.command_line = argv.join(" ");
    Ok(Parsed::Run(Box::new(cfg), threads))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(v: &[&str]) -> Vec<String> {
        v.iter().map(|x| x.to_string()).collect()
    }

    #[test]
    fn parses_a_dualsphysics_example_line() {
        let Ok(Parsed::Run(c, th)) = parse(&s(&[
            "CaseDambreak_out/CaseDambreak",
            "CaseDambreak_out",
            "-svres",
            "-cpu",
            "-ompthreads:2",
            "-tmax:0.5",
            "-partbegin:10:12",
            "prev/data",
            "-isph_precond:amg",
        ])) else {
            panic!("not a run");
        };
        assert_eq!(c.case, PathBuf::from("CaseDambreak_out/CaseDambreak"));
        assert_eq!(c.dirout, PathBuf::from("CaseDambreak_out"));
        assert_eq!(th, Some(2));
        assert_eq!(c.tmax, Some(0.5));
        let pb = c.partbegin.unwrap();
        assert_eq!((pb.begin, pb.first), (10, Some(12)));
        assert_eq!(c.isph.precond, Some(Precond::Amg));
    }

    /// DualSPHysics's formulation options reach the WCSPH mode's parameters, with its spellings;
    /// the options ISPH cannot honour are refused with the accepted values named.
    #[test]
    fn wcsph_formulation_options_override_the_case() {
        let w = |v: &[&str]| match parse(&s(v)) {
            Ok(Parsed::Run(c, _)) => c.wcsph_overrides,
            _ => panic!("not a run"),
        };
        let o = w(&[
            "c",
            "-wcsph",
            "-ddt:none",
            "-shifting:full",
            "-verlet:30",
            "-cubic",
        ]);
        assert_eq!(o.density_dt, Some(0));
        assert_eq!(o.shifting, Some(3));
        assert_eq!((o.step_algorithm, o.verlet_steps), (Some(1), Some(30)));
        assert_eq!(o.kernel, Some(crate::sph::kernel::KernelKind::Cubic));
        let o = w(&["c", "-wcsph", "-ddt:3", "-ddtvalue:0.05", "-symplectic"]);
        assert_eq!((o.density_dt, o.density_dt_value), (Some(3), Some(0.05)));
        assert_eq!((o.step_algorithm, o.verlet_steps), (Some(2), None));
        let mut p = crate::case::RunParameters::default();
        o.apply(&mut p);
        assert_eq!(
            (p.density_dt, p.density_dt_value, p.step_algorithm),
            (3, 0.05, 2)
        );
        for (opt, want) in [
            ("-dbc", (1, 1)),
            ("-mdbc", (2, 1)),
            ("-mdbc_noslip", (2, 2)),
            ("-mdbc_freeslip", (2, 3)),
        ] {
            let o = w(&["c", "-wcsph", opt]);
            assert_eq!(o.boundary, Some(want), "{opt}");
            let mut p = crate::case::RunParameters::default();
            o.apply(&mut p);
            assert_eq!((p.boundary, p.slip_mode), want, "{opt}");
        }
        let o = w(&["c", "-wcsph", "-mdbc_noslip", "-wcsph_mdbc2visc:wallnormal"]);
        assert_eq!(o.mdbc2_wall_normal, Some(true));
        let o = w(&["c", "-wcsph", "-wcsph_mdbc2visc:tangential"]);
        assert_eq!(o.mdbc2_wall_normal, Some(false));
        for bad in [
            "-wcsph_mdbc2visc:normal",
            "-ddt:4",
            "-shifting:fulladv",
            "-shifting:some",
            "-verlet:0",
            "-ddtvalue:-1",
        ] {
            assert!(parse(&s(&["c", "-wcsph", bad])).is_err(), "{bad} accepted");
        }
    }

    #[test]
    fn device_options_like_dualsphysics() {
        use crate::run::DeviceChoice;
        let dev = |v: &[&str]| match parse(&s(v)) {
            Ok(Parsed::Run(c, _)) => c.device,
            _ => panic!("not a run"),
        };
        assert_eq!(dev(&["c"]), DeviceChoice::Auto);
        assert_eq!(dev(&["c", "-cpu"]), DeviceChoice::Cpu);
        assert_eq!(dev(&["c", "-gpu"]), DeviceChoice::Gpu(None));
        assert_eq!(dev(&["c", "-gpu:1"]), DeviceChoice::Gpu(Some(1)));
        assert!(parse(&s(&["c", "-gpu:x"])).is_err());
    }

    /// DualSPHysics's viscosity overrides reach the run (a convergence study holds ν fixed
    /// with `-viscolam:`, where the case's artificial α would give ν ∝ h).
    #[test]
    fn viscosity_overrides_like_dualsphysics() {
        let cfg = |v: &[&str]| match parse(&s(v)) {
            Ok(Parsed::Run(c, _)) => c,
            _ => panic!("not a run"),
        };
        assert_eq!(cfg(&["c"]).viscosity, None);
        assert_eq!(
            cfg(&["c", "-viscolam:1e-6"]).viscosity,
            Some(Viscosity::Laminar { nu: 1e-6 })
        );
        assert_eq!(
            cfg(&["c", "-viscoart:0.02"]).viscosity,
            Some(Viscosity::Artificial { alpha: 0.02 })
        );
        assert_eq!(
            cfg(&["c", "-viscoboundfactor:0"]).visco_bound_factor,
            Some(0.0)
        );
        assert!(parse(&s(&["c", "-viscolam:-1"])).is_err());
    }

    /// The geometric surface scan can be switched off (to reproduce runs made before it).
    #[test]
    fn surface_scan_option() {
        for (arg, want) in [("-isph_fsscan:0", false), ("-isph_fsscan:1", true)] {
            let Ok(Parsed::Run(c, _)) = parse(&s(&["c", arg])) else {
                panic!("not a run");
            };
            assert_eq!(c.isph.surface_scan, Some(want));
        }
        assert!(parse(&s(&["c", "-isph_fsscan:2"])).is_err());
        for (arg, want) in [("-isph_peakgrad:0", false), ("-isph_peakgrad:1", true)] {
            let Ok(Parsed::Run(c, _)) = parse(&s(&["c", arg])) else {
                panic!("not a run");
            };
            assert_eq!(c.isph.peak_gradient, Some(want));
        }
        assert!(parse(&s(&["c", "-isph_peakgrad:x"])).is_err());
    }

    /// The PPE source's wall velocity: the mirror (the default) or the walls' own.
    #[test]
    fn wall_source_option() {
        for (arg, want) in [
            ("-isph_wallsrc:mirror", false),
            ("-isph_wallsrc:wall", true),
        ] {
            let Ok(Parsed::Run(c, _)) = parse(&s(&["c", arg])) else {
                panic!("not a run");
            };
            assert_eq!(c.isph.ppe_wall_velocity, Some(want));
        }
        assert!(parse(&s(&["c", "-isph_wallsrc:1"])).is_err());
    }

    /// The density-invariance relaxation reaches the run; outside [0, 1] is refused (α = 1
    /// would restore the whole volume error in one step, beyond that it overshoots).
    #[test]
    fn density_source_option() {
        let Ok(Parsed::Run(c, _)) = parse(&s(&["c", "-isph_densrc:0.05"])) else {
            panic!("not a run");
        };
        assert_eq!(c.isph.density_source, Some(0.05));
        assert!(parse(&s(&["c", "-isph_densrc:-0.1"])).is_err());
        assert!(parse(&s(&["c", "-isph_densrc:2"])).is_err());
        assert!(parse(&s(&["c", "-isph_densrc:x"])).is_err());
    }

    #[test]
    fn rejects_unknown_options_and_bad_numbers() {
        assert!(parse(&s(&["c", "-tmax:abc"])).is_err());
        assert!(parse(&s(&["c", "-nosuchoption"])).is_err());
        assert!(matches!(parse(&s(&[])), Ok(Parsed::Help)));
    }
}
