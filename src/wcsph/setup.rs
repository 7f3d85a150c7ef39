//! From a loaded case to a ready WCSPH solver, with DualSPHysics's parameter meanings.

use crate::case::{BlockKind, Case, Viscosity};
use crate::sph::kernel::Kernel;
use crate::sph::state::Particles;

use super::dualsphysics_shifting::{ShiftMode, Shifting};
use super::fourtakas_ddt::DensityDiffusion;
use super::interaction::WcsphViscosity;
use super::mdbc::{self, Mdbc, MdbcSlip};
use super::step::{CpuWcsph, TimeStepping, WcsphOptions, WcsphPhysics};

/// DualSPHysics's formulation options of the command line that the WCSPH mode honours
/// (`-ddt:`, `-ddtvalue:`, `-shifting:`, `-symplectic`, `-verlet[:steps]`, `-wendland`,
/// `-cubic`): like DualSPHysics, they replace the case's `<parameters>` before the run. ISPH has
/// its own formulation and ignores them, saying so.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct WcsphOverrides {
    pub density_dt: Option<u32>,
    pub density_dt_value: Option<f64>,
    pub shifting: Option<u32>,
    /// `StepAlgorithm`: 1 Verlet, 2 Symplectic.
    pub step_algorithm: Option<u32>,
    pub verlet_steps: Option<u32>,
    pub kernel: Option<crate::sph::kernel::KernelKind>,
    /// `-dbc` (Boundary 1), `-mdbc` (2 with SlipMode 1), `-mdbc_noslip` / `-mdbc_freeslip`
    /// (2 with SlipMode 2 / 3): (Boundary, SlipMode).
    pub boundary: Option<(u32, u32)>,
    /// `-wcsph_mdbc2visc:tangential|wallnormal` (ours): [`WcsphOptions::mdbc2_wall_normal`].
    pub mdbc2_wall_normal: Option<bool>,
    /// The options as given, for the warning when ISPH runs.
    pub given: Vec<String>,
}

impl WcsphOverrides {
    pub fn apply(&self, p: &mut crate::case::RunParameters) {
        if let Some(v) = self.density_dt {
            p.density_dt = v;
        }
        if let Some(v) = self.density_dt_value {
            p.density_dt_value = v;
        }
        if let Some(v) = self.shifting {
            p.shifting = v;
        }
        if let Some(v) = self.step_algorithm {
            p.step_algorithm = v;
        }
        if let Some(v) = self.verlet_steps {
            p.verlet_steps = v;
        }
        if let Some(k) = self.kernel {
            p.kernel = k;
        }
        if let Some((b, slip)) = self.boundary {
            p.boundary = b;
            p.slip_mode = slip;
        }
    }
}

/// WCSPH options from the case's `<parameters>` (DualSPHysics defaults where absent).
pub fn options_for(case: &Case) -> WcsphOptions {
    let cs0 = case.cs0();
    let h = case.h;
    let p = &case.params;
    WcsphOptions {
        stepping: match p.step_algorithm {
            2 => TimeStepping::Symplectic,
            _ => TimeStepping::Verlet {
                steps: p.verlet_steps.max(1),
            },
        },
        ddt: DensityDiffusion::from_params(p.density_dt, p.density_dt_value),
        viscosity: match p.viscosity {
            Viscosity::Artificial { alpha } => WcsphViscosity::Artificial { alpha },
            Viscosity::Laminar { nu } => WcsphViscosity::Laminar { nu },
        },
        visco_bound_factor: p.visco_bound_factor,
        cfl: case.cfl,
        dt_ini: if p.dt_ini > 0.0 { p.dt_ini } else { h / cs0 },
        dt_min: if p.dt_min > 0.0 {
            p.dt_min
        } else {
            p.coef_dt_min * h / cs0
        },
        dt_fixed: p.dt_fixed.max(0.0),
        rhop_out: p.rhop_out.map(|(a, b)| (a as f64, b as f64)),
        mdbc2_wall_normal: false,
        shifting: match ShiftMode::from_param(p.shifting) {
            ShiftMode::None => None,
            mode => Some(Shifting {
                mode,
                coef: p.shift_coef,
                tfs: p.shift_tfs,
            }),
        },
    }
}

/// What this WCSPH mode does not model yet; refuse clearly instead of running something else.
pub fn check_supported(case: &Case) -> Result<(), String> {
    if case.blocks.iter().any(|b| b.kind == BlockKind::Floating) {
        return Err("floating bodies are not supported by the WCSPH mode yet".into());
    }
    // The search radius of CpuWcsph: the support plus the neighbour list's 0.2 dp skin.
    case.periodic()
        .check_radius(2.0 * case.h + 0.2 * case.dp)
        .map_err(|e| format!("{}: {e}", case.name))?;
    match (case.params.boundary, case.params.slip_mode) {
        (1, _) | (2, 1..=3) => {}
        (2, s) => {
            return Err(format!(
                "SlipMode={s} is not a DualSPHysics mDBC slip mode (1 DBC vel=0, 2 no-slip, \
                 3 free slip)"
            ))
        }
        (b, _) => {
            return Err(format!(
                "Boundary={b} is not a DualSPHysics boundary method (1 DBC, 2 mDBC)"
            ))
        }
    }
    if !(case.b > 0.0 && case.gamma > 0.0 && case.rhop0 > 0.0 && case.h > 0.0) {
        return Err(format!(
            "invalid constants for WCSPH: b={}, gamma={}, rhop0={}, h={}",
            case.b, case.gamma, case.rhop0, case.h
        ));
    }
    if case.rhop.len() != case.pos.len() {
        return Err("the case holds no initial density for every particle".into());
    }
    Ok(())
}

/// Messages about case settings that are read but not modelled (for Run.out).
pub fn warnings(case: &Case) -> Vec<String> {
    let mut w = Vec::new();
    if case.params.kernel == crate::sph::kernel::KernelKind::Cubic {
        w.push("Cubic kernel: the tensile correction of DualSPHysics is not applied".into());
    }
    w
}

pub fn physics(case: &Case) -> WcsphPhysics {
    WcsphPhysics {
        dim2: case.data2d,
        dp: case.dp,
        rho0: case.rhop0,
        b: case.b,
        gamma: case.gamma,
        gravity: case.gravity,
        mass_bound: case.massbound,
        mass_fluid: case.massfluid,
        domain_min: case.map_pos_min,
        domain_max: case.map_pos_max,
        periodic: case.periodic(),
    }
}

impl CpuWcsph {
    /// Builds the solver for `case`; the case density is the initial density. DBC runs on the
    /// case's own wall layers, as DualSPHysics does. mDBC adds the dummy layers of the wall
    /// completion behind walls drawn too thin for the kernel (module doc of [`mdbc`]) and
    /// takes the normals from the case, or infers them.
    pub fn from_case(case: &Case, opts: WcsphOptions) -> Result<CpuWcsph, String> {
        check_supported(case)?;
        let kernel = Kernel::new(case.params.kernel, case.h, case.dim());
        let nb = case.n_bound();
        let mdbc = case.params.boundary == 2;
        let layers = if mdbc {
            crate::sph::wall_layers::generate_periodic(
                &case.pos,
                nb,
                case.dp,
                kernel.support,
                case.data2d,
                &case.periodic(),
            )
        } else {
            crate::sph::wall_layers::WallLayers {
                dummies: Vec::new(),
                normals: vec![[0.0; 3]; nb],
            }
        };
        let mut p = Particles::from_case(case, &layers);
        // Case order is [boundary | fluid]; the state puts the dummies (at ρ0) in between.
        let rho: Vec<f64> = case.rhop[..nb]
            .iter()
            .map(|&r| r as f64)
            .chain(std::iter::repeat_n(case.rhop0, layers.dummies.len()))
            .chain(case.rhop[nb..].iter().map(|&r| r as f64))
            .collect();
        let wall = mdbc.then(|| {
            let off = mdbc::offsets(
                &p,
                &layers,
                case.bound_normals.as_deref(),
                case.dp,
                kernel.support,
                case.data2d,
            );
            let slip = MdbcSlip::from_param(case.params.slip_mode).unwrap_or(MdbcSlip::Vel0);
            Mdbc::new(&off, &mut p, slip).with_wall_normal(opts.mdbc2_wall_normal)
        });
        // After the normals are set: the motion turns them with the body.
        let motion = crate::motion::MovingBoundary::new(case, &p);
        let mut s = CpuWcsph::new(kernel, opts, physics(case), p, rho);
        s.motion = motion;
        if let Some(m) = wall {
            s.set_mdbc(m);
        }
        Ok(s)
    }
}

/// Run.out lines describing the WCSPH configuration, in DualSPHysics's wording, followed by
/// the [`warnings`].
pub fn log_lines(case: &Case, opts: &WcsphOptions) -> Vec<String> {
    let mut l = vec![match opts.stepping {
        TimeStepping::Verlet { steps } => {
            format!("StepAlgorithm=\"Verlet\"\n  VerletSteps={steps}")
        }
        TimeStepping::Symplectic => "StepAlgorithm=\"Symplectic\"".to_string(),
    }];
    if case.params.boundary == 2 {
        let slip = MdbcSlip::from_param(case.params.slip_mode).unwrap_or(MdbcSlip::Vel0);
        l.push(format!("Boundary=\"mDBC\"\n  SlipMode=\"{}\"", slip.name()));
        if slip != MdbcSlip::Vel0 {
            l.push(format!(
                "  mDBC2-ViscosityWallVelocity=\"{}\"",
                if opts.mdbc2_wall_normal {
                    "tangential part of 2v_w-v_g plus the wall's normal velocity (isph option)"
                } else {
                    "tangential part (DualSPHysics 5.4)"
                }
            ));
        }
        l.push(
            if case.bound_normals.is_some() {
                "  mDBC-Normals=\"from the case (BoundNor)\""
            } else {
                "  mDBC-Normals=\"inferred from the wall lattice (the case has no BoundNor)\""
            }
            .into(),
        );
    } else {
        l.push("Boundary=\"DBC\"".into());
    }
    l.push(format!("Kernel=\"{:?}\"", case.params.kernel));
    l.push(match opts.viscosity {
        WcsphViscosity::Artificial { alpha } => {
            format!("Viscosity=\"Artificial\"\n  Visco={alpha}")
        }
        WcsphViscosity::Laminar { nu } => format!("Viscosity=\"Laminar\"\n  Visco={nu}"),
    });
    l.push(format!("  ViscoBoundFactor={}", opts.visco_bound_factor));
    l.push(format!("DensityDiffusion=\"{}\"", opts.ddt.name()));
    if opts.ddt != DensityDiffusion::None {
        l.push(format!("  DensityDiffusionValue={}", opts.ddt.delta()));
    }
    let p = &case.params;
    l.push(match ShiftMode::from_param(p.shifting) {
        ShiftMode::None => "Shifting=\"None\"".into(),
        m => format!(
            "Shifting=\"{m:?}\"  ShiftCoef={}  ShiftTFS={}",
            p.shift_coef, p.shift_tfs
        ),
    });
    l.push(format!("CteB={}", case.b));
    l.push(format!("Gamma={}", case.gamma));
    l.push(format!("RhopZero={}", case.rhop0));
    l.push(format!("Cs0={}", case.cs0()));
    l.push(format!("CFLnumber={}", opts.cfl));
    l.push(format!("DtIni={}", opts.dt_ini));
    l.push(format!("DtMin={}", opts.dt_min));
    if opts.dt_fixed > 0.0 {
        l.push(format!("DtFixed={}", opts.dt_fixed));
    }
    match opts.rhop_out {
        Some((a, b)) => l.push(format!("RhopOut=True\nRhopOutMin={a}\nRhopOutMax={b}")),
        None => l.push("RhopOut=False".into()),
    }
    for w in warnings(case) {
        l.push(format!("*** WARNING: {w}"));
    }
    l
}
