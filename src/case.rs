//! The in-memory case: what a run needs from `Case.xml` + `Case.bi4`, with DualSPHysics's
//! parameter names already interpreted (spec/isph.md §11 gives the ISPH meaning of each key).
//!
//! Built by [`Case::load`] from the files GenCase (ours or the real one) writes; the solver never
//! sees XML or JBinaryData.

use std::path::{Path, PathBuf};

use crate::io::{CaseBi4, CaseXml};
use crate::sph::kernel::KernelKind;

pub use crate::io::BlockKind;

/// One mk block: a contiguous Idp range of one particle type.
#[derive(Clone, Debug, PartialEq)]
pub struct MkBlock {
    pub kind: BlockKind,
    /// `mkbound` or `mkfluid` (type-relative label).
    pub mktype: u32,
    /// Global mk.
    pub mk: u32,
    pub begin: u32,
    pub count: u32,
    /// Index of the motion object driving a moving block.
    pub refmotion: Option<u32>,
}

/// How DualSPHysics's `ViscoTreatment` is turned into a kinematic viscosity for ISPH.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Viscosity {
    /// `ViscoTreatment=1`: `Visco` is Monaghan's α; converted to ν = α h c0 / (2(d+2)).
    Artificial { alpha: f64 },
    /// `ViscoTreatment=2/3`: `Visco` is ν (the SPS part of 2 is not modelled).
    Laminar { nu: f64 },
}

/// Execution parameters of the case (`<parameters>` keys with their DualSPHysics defaults).
#[derive(Clone, Debug)]
pub struct RunParameters {
    pub kernel: KernelKind,
    pub viscosity: Viscosity,
    pub visco_bound_factor: f64,
    pub time_max: f64,
    pub time_out: f64,
    pub dt_ini: f64,
    pub dt_min: f64,
    pub dt_fixed: f64,
    pub dt_all_particles: bool,
    /// DualSPHysics `Boundary`: 1 DBC, 2 mDBC.
    pub boundary: u32,
    /// DualSPHysics `SlipMode` (mDBC): 1 "none", 2 no-slip, 3 free-slip.
    pub slip_mode: u32,
    pub save_pos_double: bool,
    pub rhop_out: Option<(f32, f32)>,
    pub min_fluid_stop: f64,
    /// WCSPH only (DualSPHysics keys, same defaults). `DensityDT`: 0 none, 1 Molteni,
    /// 2 Fourtakas (inner), 3 Fourtakas (full); the legacy `DeltaSPH` > 0 means 1 with that δ.
    pub density_dt: u32,
    /// `DensityDTvalue` δ (default 0.1).
    pub density_dt_value: f64,
    /// `StepAlgorithm`: 1 Verlet, 2 Symplectic.
    pub step_algorithm: u32,
    /// `VerletSteps` (default 40).
    pub verlet_steps: u32,
    /// `Shifting`: 0 none, 1 ignore bound, 2 ignore fixed, 3 full.
    pub shifting: u32,
    /// `ShiftCoef` A (< 0; default −2).
    pub shift_coef: f64,
    /// `ShiftTFS` free-surface threshold of shifting (0 = off).
    pub shift_tfs: f64,
    /// `CoefDtMin`: DtMin = CoefDtMin·h/Cs0 when `DtMin` is 0 (default 0.05).
    pub coef_dt_min: f64,
    /// Periodicity keys (`XPeriodicIncZ`, `XZPeriodic`, …).
    pub periodic: PeriodicKeys,
    /// Our own ISPH keys (spec/isph.md §11: namespaced `Isph…`, never a DualSPHysics key
    /// reinterpreted). `IsphFreeSurface`: free-surface threshold on the position divergence
    /// (0 turns the detection off: enclosed flows, where a transient void must not become a
    /// Dirichlet surface).
    pub isph_free_surface: Option<f64>,
    /// `IsphShiftCs`: Δt-independent shifting D = C_s h² instead of Lind's A h |u| Δt, which
    /// vanishes at stagnation points (the saddles of a Taylor–Green vortex).
    pub isph_shift_cs: Option<f64>,
    /// `IsphDensitySource`: relaxation α of the density-invariance source (`-isph_densrc`,
    /// between 0 and 1), for a case whose volume drift the projection alone lets grow (the
    /// closed Re = 1000 cavity; docs/decisions.md). The command-line option wins.
    pub isph_density_source: Option<f64>,
    /// `<execution><motion>` of a case with moving blocks (read with the parameters because it
    /// belongs to `<execution>` too; `None` when nothing moves).
    pub motion: Option<crate::motion::Motion>,
}

/// DualSPHysics's periodicity keys (formats.md §2.4.2): the presence of an active key enables
/// its axis; `XPeriodicIncZ`'s value is the z offset a particle gets when it wraps along x.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PeriodicKeys {
    pub axis: [bool; 3],
    /// `cross[a][c]`: offset of coordinate c on wrapping along axis a (`cross[a][a]` = 0).
    pub cross: [[f64; 3]; 3],
}

impl PeriodicKeys {
    pub fn any(&self) -> bool {
        self.axis.iter().any(|a| *a)
    }
}

impl Default for RunParameters {
    fn default() -> Self {
        RunParameters {
            kernel: KernelKind::Wendland,
            viscosity: Viscosity::Laminar { nu: 1e-6 },
            visco_bound_factor: 1.0,
            time_max: 1.0,
            time_out: 0.01,
            dt_ini: 0.0,
            dt_min: 0.0,
            dt_fixed: 0.0,
            dt_all_particles: false,
            boundary: 1,
            slip_mode: 1,
            save_pos_double: false,
            rhop_out: Some((700.0, 1300.0)),
            min_fluid_stop: 0.0,
            density_dt: 0,
            density_dt_value: 0.1,
            step_algorithm: 1,
            verlet_steps: 40,
            shifting: 0,
            shift_coef: -2.0,
            shift_tfs: 0.0,
            coef_dt_min: 0.05,
            periodic: PeriodicKeys::default(),
            isph_free_surface: None,
            isph_shift_cs: None,
            isph_density_source: None,
            motion: None,
        }
    }
}

/// Everything a run needs, in SI units.
#[derive(Clone, Debug)]
pub struct Case {
    pub name: String,
    pub data2d: bool,
    pub data2d_posy: f64,
    pub gravity: [f64; 3],
    pub rhop0: f64,
    pub dp: f64,
    pub h: f64,
    pub b: f64,
    pub gamma: f64,
    pub cfl: f64,
    pub massbound: f64,
    pub massfluid: f64,
    pub blocks: Vec<MkBlock>,
    pub params: RunParameters,
    /// Initial particles in Idp order (boundary blocks first).
    pub idp: Vec<u32>,
    pub pos: Vec<[f64; 3]>,
    pub vel: Vec<[f32; 3]>,
    pub rhop: Vec<f32>,
    pub case_pos_min: [f64; 3],
    pub case_pos_max: [f64; 3],
    /// Simulation domain (particles leaving it are excluded, as in DualSPHysics).
    pub map_pos_min: [f64; 3],
    pub map_pos_max: [f64; 3],
    /// mDBC normals (`BoundNor` of Case.bi4), one per boundary particle in Idp order: from the
    /// particle to the boundary limit, length = distance to it (spec/isph.md §3.2). GenCase
    /// writes them for `Boundary=2` cases; they replace the normals the solver infers from
    /// the wall geometry, which are a guess where walls are thin or curved.
    pub bound_normals: Option<Vec<[f64; 3]>>,
}

impl Case {
    /// A case built in code rather than read from GenCase output (tests, synthetic validation
    /// cases): `nb` fixed boundary particles (mk 10) first, then fluid (mk 1) — the layout
    /// GenCase gives a tank with one fluid block. ρ0 = 1000, g = (0, 0, −9.81), laminar
    /// ν = 1e-6, particles at rest at ρ0, the case box the particles' bounding box and the
    /// domain that box ± 1 m; callers adjust the fields their case needs.
    pub fn from_particles(
        name: &str,
        data2d: bool,
        pos: Vec<[f64; 3]>,
        nb: usize,
        dp: f64,
        h: f64,
    ) -> Case {
        let np = pos.len();
        let rhop0 = 1000.0;
        let mass = rhop0 * dp.powi(if data2d { 2 } else { 3 });
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in &pos {
            for a in 0..3 {
                lo[a] = lo[a].min(p[a]);
                hi[a] = hi[a].max(p[a]);
            }
        }
        if pos.is_empty() {
            (lo, hi) = ([0.0; 3], [0.0; 3]);
        }
        let block = |kind, mk, begin: usize, count: usize| MkBlock {
            kind,
            mktype: 0,
            mk,
            begin: begin as u32,
            count: count as u32,
            refmotion: None,
        };
        Case {
            name: name.into(),
            data2d,
            data2d_posy: 0.0,
            gravity: [0.0, 0.0, -9.81],
            rhop0,
            dp,
            h,
            b: 1e5,
            gamma: 7.0,
            cfl: 0.2,
            massbound: mass,
            massfluid: mass,
            blocks: vec![
                block(BlockKind::Fixed, 10, 0, nb),
                block(BlockKind::Fluid, 1, nb, np - nb),
            ],
            params: RunParameters {
                viscosity: Viscosity::Laminar { nu: 1e-6 },
                ..Default::default()
            },
            idp: (0..np as u32).collect(),
            pos,
            vel: vec![[0.0; 3]; np],
            rhop: vec![rhop0 as f32; np],
            case_pos_min: lo,
            case_pos_max: hi,
            map_pos_min: [lo[0] - 1.0, lo[1] - 1.0, lo[2] - 1.0],
            map_pos_max: [hi[0] + 1.0, hi[1] + 1.0, hi[2] + 1.0],
            bound_normals: None,
        }
    }

    pub fn dim(&self) -> usize {
        if self.data2d {
            2
        } else {
            3
        }
    }

    /// Number of boundary particles (fixed + moving + floating) of the case.
    pub fn n_bound(&self) -> usize {
        self.blocks
            .iter()
            .filter(|b| b.kind != BlockKind::Fluid)
            .map(|b| b.count as usize)
            .sum()
    }

    pub fn count_of(&self, kind: BlockKind) -> u64 {
        self.blocks
            .iter()
            .filter(|b| b.kind == kind)
            .map(|b| b.count as u64)
            .sum()
    }

    /// Speed of sound of the WCSPH case, used only to convert artificial viscosity.
    pub fn cs0(&self) -> f64 {
        (self.gamma * self.b / self.rhop0).sqrt()
    }

    /// The periodic wrap of the simulation domain (none when the case has no periodic key).
    pub fn periodic(&self) -> crate::sph::periodic::Periodic {
        let k = &self.params.periodic;
        if !k.any() {
            return crate::sph::periodic::Periodic::none();
        }
        crate::sph::periodic::Periodic::new(k.axis, self.map_pos_min, self.map_pos_max, k.cross)
    }

    /// Kinematic viscosity for the ISPH viscous term (spec/isph.md §11, Monaghan 2005).
    pub fn nu(&self) -> f64 {
        match self.params.viscosity {
            Viscosity::Laminar { nu } => nu,
            Viscosity::Artificial { alpha } => {
                alpha * self.h * self.cs0() / (2.0 * (self.dim() as f64 + 2.0))
            }
        }
    }
}

/// Why a case could not be loaded: always names the file and what was wrong.
#[derive(Debug, thiserror::Error)]
pub enum CaseError {
    #[error(transparent)]
    Io(#[from] crate::io::Error),
    #[error("{file}: {msg}")]
    Invalid { file: String, msg: String },
    /// A `<motion>` error (the message names file, line and element).
    #[error("{0}")]
    Motion(String),
}

fn invalid(file: &Path, msg: impl Into<String>) -> CaseError {
    CaseError::Invalid {
        file: file.display().to_string(),
        msg: msg.into(),
    }
}

impl Case {
    /// Loads `<case>.xml` + `<case>.bi4` (the GenCase output pair; `case` has no extension),
    /// checking them against each other as DualSPHysics does.
    pub fn load(case: &Path) -> Result<Case, CaseError> {
        let xml_path = with_ext(case, "xml");
        let bi4_path = with_ext(case, "bi4");
        let xml = CaseXml::read(&xml_path)?;
        let bi4 = CaseBi4::read(&bi4_path)?;
        Case::from_files(&xml, &bi4, &xml_path, &bi4_path)
    }

    pub fn from_files(
        xml: &CaseXml,
        bi4: &CaseBi4,
        xml_path: &Path,
        bi4_path: &Path,
    ) -> Result<Case, CaseError> {
        let c = &xml.constants;
        let parts = &xml.particles;
        let hd = &bi4.header;
        let counts = [
            ("CaseNp", hd.case_np, parts.np),
            (
                "CaseNfixed",
                hd.case_nfixed,
                parts.count_of(BlockKind::Fixed),
            ),
            (
                "CaseNmoving",
                hd.case_nmoving,
                parts.count_of(BlockKind::Moving),
            ),
            (
                "CaseNfloat",
                hd.case_nfloat,
                parts.count_of(BlockKind::Floating),
            ),
            (
                "CaseNfluid",
                hd.case_nfluid,
                parts.count_of(BlockKind::Fluid),
            ),
        ];
        for (name, in_bi4, in_xml) in counts {
            if in_bi4 != in_xml {
                return Err(invalid(
                    bi4_path,
                    format!(
                        "{name} = {in_bi4} does not match {in_xml} in {}",
                        xml_path.display()
                    ),
                ));
            }
        }
        let np = bi4.idp.len();
        if np as u64 != parts.np {
            return Err(invalid(
                bi4_path,
                format!("PART_0000 holds {np} particles, expected np = {}", parts.np),
            ));
        }
        // Idp order (GenCase writes it; we rely on boundary blocks first).
        let mut order: Vec<usize> = (0..np).collect();
        order.sort_by_key(|&i| bi4.idp[i]);
        for (k, &i) in order.iter().enumerate() {
            if bi4.idp[i] as usize != k {
                return Err(invalid(
                    bi4_path,
                    format!(
                        "Idp values are not 0..{}: found {} at position {i}",
                        np - 1,
                        bi4.idp[i]
                    ),
                ));
            }
        }
        if xml
            .particles
            .blocks
            .iter()
            .any(|b| b.kind == BlockKind::Floating)
        {
            return Err(invalid(
                xml_path,
                "floating bodies are not supported by the ISPH solver yet (spec/isph.md §1)",
            ));
        }
        let blocks: Vec<MkBlock> = xml
            .particles
            .blocks
            .iter()
            .map(|b| MkBlock {
                kind: b.kind,
                mktype: b.mktype,
                mk: b.mk,
                begin: b.begin,
                count: b.count,
                refmotion: b.refmotion,
            })
            .collect();
        let params = RunParameters::from_xml(xml, xml_path)?;
        let bound_normals = bound_normals_in_idp_order(bi4, &order, bi4_path)?;
        let data2d = c.data2d;
        let mut case = Case {
            name: xml.case_name.clone(),
            data2d,
            data2d_posy: c.data2d_posy.unwrap_or(0.0),
            gravity: c.gravity,
            rhop0: c.rhop0,
            dp: c.dp,
            h: c.h,
            b: c.b,
            gamma: c.gamma,
            cfl: c.cflnumber,
            massbound: c.massbound,
            massfluid: c.massfluid,
            blocks,
            params,
            idp: order.iter().map(|&i| bi4.idp[i]).collect(),
            pos: order.iter().map(|&i| bi4.pos[i]).collect(),
            vel: order.iter().map(|&i| bi4.vel[i]).collect(),
            rhop: order.iter().map(|&i| bi4.rhop[i]).collect(),
            case_pos_min: hd.case_pos_min,
            case_pos_max: hd.case_pos_max,
            map_pos_min: hd.map_pos_min,
            map_pos_max: hd.map_pos_max,
            bound_normals,
        };
        if hd.map_pos_min == hd.map_pos_max {
            let (lo, hi) = simulation_domain(&case, xml, xml_path)?;
            case.map_pos_min = lo;
            case.map_pos_max = hi;
        }
        Ok(case)
    }
}

/// `BoundNor` is stored for the boundary particles in file order; `order[k]` is the file
/// index of the particle with Idp k, and the boundary particles are Idp 0..CaseNbound.
fn bound_normals_in_idp_order(
    bi4: &CaseBi4,
    order: &[usize],
    bi4_path: &Path,
) -> Result<Option<Vec<[f64; 3]>>, CaseError> {
    let Some(nor) = &bi4.bound_nor else {
        return Ok(None);
    };
    let nb = nor.len();
    let mut rank = vec![usize::MAX; order.len()];
    let mut next = 0;
    for (i, &idp) in bi4.idp.iter().enumerate() {
        if (idp as usize) < nb {
            rank[i] = next;
            next += 1;
        }
    }
    let mut out = Vec::with_capacity(nb);
    for &i in &order[..nb.min(order.len())] {
        let r = rank[i];
        if r >= nb {
            return Err(invalid(
                bi4_path,
                format!("BoundNor has {nb} normals but particle {i} of the boundary has none"),
            ));
        }
        let n = nor[r];
        let n = [n[0] as f64, n[1] as f64, n[2] as f64];
        if !n.iter().all(|v| v.is_finite()) {
            return Err(invalid(
                bi4_path,
                format!(
                    "BoundNor entry {r} (Idp {}) is not finite: {n:?}",
                    bi4.idp[i]
                ),
            ));
        }
        out.push(n);
    }
    Ok(Some(out))
}

fn with_ext(case: &Path, ext: &str) -> PathBuf {
    let mut s = case.as_os_str().to_owned();
    s.push(".");
    s.push(ext);
    PathBuf::from(s)
}

impl RunParameters {
    fn from_xml(xml: &CaseXml, file: &Path) -> Result<RunParameters, CaseError> {
        let num = |key: &str, default: f64| -> Result<f64, CaseError> {
            match xml.param(key) {
                None => Ok(default),
                Some(v) => v.trim().parse::<f64>().map_err(|_| {
                    invalid(
                        file,
                        format!("parameter {key}: expected a number, found {v:?}"),
                    )
                }),
            }
        };
        let req = |key: &str| -> Result<f64, CaseError> {
            if xml.param(key).is_none() {
                return Err(invalid(file, format!("parameter {key} is required")));
            }
            num(key, 0.0)
        };
        let kernel = match num("Kernel", 2.0)? as i64 {
            1 => KernelKind::Cubic,
            2 => KernelKind::Wendland,
            k => {
                return Err(invalid(
                    file,
                    format!("parameter Kernel: expected 1 or 2, found {k}"),
                ))
            }
        };
        let visco = req("Visco")?;
        let viscosity = match num("ViscoTreatment", 1.0)? as i64 {
            1 => Viscosity::Artificial { alpha: visco },
            2 | 3 => Viscosity::Laminar { nu: visco },
            v => {
                return Err(invalid(
                    file,
                    format!("parameter ViscoTreatment: expected 1, 2 or 3, found {v}"),
                ))
            }
        };
        let delta_sph = num("DeltaSPH", 0.0)?;
        let (ddt_default, ddt_value_default) = if delta_sph > 0.0 {
            (1.0, delta_sph)
        } else {
            (0.0, 0.1)
        };
        let density_dt = num("DensityDT", ddt_default)? as i64;
        if !(0..=3).contains(&density_dt) {
            return Err(invalid(
                file,
                format!("parameter DensityDT: expected 0, 1, 2 or 3, found {density_dt}"),
            ));
        }
        let step_algorithm = num("StepAlgorithm", 1.0)? as i64;
        if !(1..=2).contains(&step_algorithm) {
            return Err(invalid(
                file,
                format!("parameter StepAlgorithm: expected 1 or 2, found {step_algorithm}"),
            ));
        }
        let periodic = periodic_keys(xml, file, &num)?;
        let rhop_min = num("RhopOutMin", 700.0)?;
        let rhop_max = num("RhopOutMax", 1300.0)?;
        Ok(RunParameters {
            kernel,
            viscosity,
            visco_bound_factor: num("ViscoBoundFactor", 1.0)?,
            time_max: req("TimeMax")?,
            time_out: req("TimeOut")?,
            dt_ini: num("DtIni", 0.0)?,
            dt_min: num("DtMin", 0.0)?,
            dt_fixed: num("DtFixed", 0.0)?,
            dt_all_particles: num("DtAllParticles", 0.0)? != 0.0,
            boundary: num("Boundary", 1.0)? as u32,
            slip_mode: num("SlipMode", 1.0)? as u32,
            save_pos_double: num("SavePosDouble", 0.0)? != 0.0 || num("PosDouble", 0.0)? == 2.0,
            rhop_out: Some((rhop_min as f32, rhop_max as f32)),
            min_fluid_stop: num("MinFluidStop", 0.0)?,
            density_dt: density_dt as u32,
            density_dt_value: num("DensityDTvalue", ddt_value_default)?,
            step_algorithm: step_algorithm as u32,
            verlet_steps: num("VerletSteps", 40.0)?.max(1.0) as u32,
            shifting: num("Shifting", 0.0)?.clamp(0.0, 3.0) as u32,
            shift_coef: num("ShiftCoef", -2.0)?,
            shift_tfs: num("ShiftTFS", 0.0)?,
            coef_dt_min: num("CoefDtMin", 0.05)?,
            periodic,
            isph_free_surface: xml
                .param("IsphFreeSurface")
                .map(|_| num("IsphFreeSurface", 0.0))
                .transpose()?,
            isph_shift_cs: xml
                .param("IsphShiftCs")
                .map(|_| num("IsphShiftCs", 0.0))
                .transpose()?,
            isph_density_source: match xml.param("IsphDensitySource") {
                None => None,
                Some(_) => {
                    let a = num("IsphDensitySource", 0.0)?;
                    if !(0.0..=1.0).contains(&a) {
                        return Err(invalid(
                            file,
                            format!(
                                "parameter IsphDensitySource: expected a relaxation between 0 \
                                 and 1, found {a}"
                            ),
                        ));
                    }
                    Some(a)
                }
            },
            motion: motion_of(xml, file)?,
        })
    }
}

/// The motion of the moving blocks, checked against them: DualSPHysics links moving block k
/// to `objreal ref=k` and needs one object per moving block.
fn motion_of(xml: &CaseXml, file: &Path) -> Result<Option<crate::motion::Motion>, CaseError> {
    let moving: Vec<_> = xml
        .particles
        .blocks
        .iter()
        .filter(|b| b.kind == BlockKind::Moving)
        .collect();
    let Some(raw) = xml.motion_xml.as_deref() else {
        return Ok(None);
    };
    if moving.is_empty() {
        return Ok(None);
    }
    let name = file.display().to_string();
    let m = crate::motion::Motion::parse(raw, &name, xml.motion_line)
        .map_err(|e| CaseError::Motion(e.0))?;
    if m.n_refs() != moving.len() {
        return Err(invalid(
            file,
            format!(
                "<motion> defines {} objreal object(s) for {} moving block(s)",
                m.n_refs(),
                moving.len()
            ),
        ));
    }
    for b in moving {
        match b.refmotion {
            Some(r) if (r as usize) < m.n_refs() => {}
            r => {
                return Err(invalid(
                    file,
                    format!(
                        "moving block mkbound={} has refmotion {r:?}, but <motion> has refs 0..{}",
                        b.mktype,
                        m.n_refs() - 1
                    ),
                ))
            }
        }
    }
    Ok(Some(m))
}

/// Reads the periodicity keys; y-periodicity in a 2-D case is an error, as in DualSPHysics.
fn periodic_keys(
    xml: &CaseXml,
    file: &Path,
    num: &dyn Fn(&str, f64) -> Result<f64, CaseError>,
) -> Result<PeriodicKeys, CaseError> {
    let mut k = PeriodicKeys::default();
    let names = ["X", "Y", "Z"];
    for a in 0..3 {
        for c in 0..3 {
            if a == c {
                continue;
            }
            let key = format!("{}PeriodicInc{}", names[a], names[c]);
            if xml.param(&key).is_some() {
                k.axis[a] = true;
                k.cross[a][c] = num(&key, 0.0)?;
            }
        }
    }
    for (key, a, b) in [
        ("XYPeriodic", 0, 1),
        ("XZPeriodic", 0, 2),
        ("YZPeriodic", 1, 2),
    ] {
        if xml.param(key).is_some() {
            k.axis[a] = true;
            k.axis[b] = true;
        }
    }
    if xml.constants.data2d {
        if k.axis[1] {
            return Err(invalid(
                file,
                "periodicity in y (YPeriodicInc*, XYPeriodic, YZPeriodic) is not allowed in a 2-D case",
            ));
        }
        for row in &mut k.cross {
            row[1] = 0.0;
        }
    }
    Ok(k)
}

/// DualSPHysics's domain rule (formats.md §2.4.2): the case box ± 0.05 h (± dp/2 on periodic
/// axes, so that the lattice tiles the periodic length), then per axis the percentage
/// enlargement (of that box), the absolute one, and fixed limits; periodic axes keep the
/// unenlarged limits.
fn simulation_domain(
    case: &Case,
    xml: &CaseXml,
    file: &Path,
) -> Result<([f64; 3], [f64; 3]), CaseError> {
    let border = 0.05 * case.h;
    let mut lo = case.case_pos_min;
    let mut hi = case.case_pos_max;
    let periodic = case.params.periodic.axis;
    for a in 0..3 {
        let b = if periodic[a] { 0.5 * case.dp } else { border };
        lo[a] -= b;
        hi[a] += b;
    }
    if case.data2d {
        lo[1] = case.data2d_posy;
        hi[1] = case.data2d_posy;
    }
    let Some(dom) = &xml.simulation_domain else {
        return Ok((lo, hi));
    };
    let base_lo = lo;
    let base_hi = hi;
    for a in 0..3 {
        if (case.data2d && a == 1) || periodic[a] {
            continue;
        }
        let size = base_hi[a] - base_lo[a];
        lo[a] = domain_limit(&dom.posmin[a], base_lo[a], size, false)
            .map_err(|m| invalid(file, format!("simulationdomain posmin: {m}")))?;
        hi[a] = domain_limit(&dom.posmax[a], base_hi[a], size, true)
            .map_err(|m| invalid(file, format!("simulationdomain posmax: {m}")))?;
    }
    Ok((lo, hi))
}

/// One coordinate of `<simulationdomain>`: `default`, `default ± v`, `default ± p%`, or a number.
fn domain_limit(spec: &str, base: f64, size: f64, is_max: bool) -> Result<f64, String> {
    let t: String = spec.chars().filter(|c| !c.is_whitespace()).collect();
    let t = t.to_ascii_lowercase();
    if t.is_empty() || t == "default" {
        return Ok(base);
    }
    if let Some(rest) = t.strip_prefix("default") {
        let (sign, num) = rest.split_at(1);
        let plus = match sign {
            "+" => true,
            "-" => false,
            _ => return Err(format!("expected default+v or default-v, found {spec:?}")),
        };
        if plus != is_max {
            return Err(format!("{spec:?} would shrink the domain"));
        }
        let (val, pct) = match num.strip_suffix('%') {
            Some(p) => (p, true),
            None => (num, false),
        };
        let v: f64 = val
            .parse()
            .map_err(|_| format!("expected a number in {spec:?}"))?;
        let d = if pct { size * v / 100.0 } else { v };
        return Ok(if is_max { base + d } else { base - d });
    }
    let v: f64 = t.parse().map_err(|_| {
        format!("expected default, default±v, default±p% or a number, found {spec:?}")
    })?;
    if (is_max && v < base) || (!is_max && v > base) {
        return Err(format!("fixed limit {v} lies inside the particles' box"));
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fixture(rel: &str) -> PathBuf {
        let base = std::env::var("ISPH_SHARED")
            .map(PathBuf::from)
            .unwrap_or_else(|_| PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared")));
        base.join(rel)
    }

    /// The real GenCase output of CaseDambreakVal2D loads, and its domain top is the
    /// 4.5014 m DualSPHysics reports (fixtures/dsph54_dambreak2d/README.md).
    #[test]
    fn loads_real_gencase_dambreak_2d() {
        let c = Case::load(&fixture(
            "fixtures/gencase/CaseDambreakVal2D/CaseDambreakVal2D",
        ))
        .unwrap();
        assert_eq!(c.pos.len(), 21001);
        assert_eq!(c.n_bound(), 1001);
        assert!(c.data2d);
        assert!(
            (c.map_pos_max[2] - 4.501414).abs() < 1e-5,
            "{:?}",
            c.map_pos_max
        );
        assert!(matches!(c.params.viscosity, Viscosity::Artificial { alpha } if alpha == 0.02));
        assert_eq!(c.params.time_max, 2.0);
        assert_eq!(c.params.density_dt, 2);
        assert_eq!(c.params.density_dt_value, 0.1);
        assert_eq!((c.params.step_algorithm, c.params.verlet_steps), (1, 40));
        assert_eq!(c.params.shifting, 0);
    }

    /// `BoundNor` follows the boundary particles' file order; the case stores it by Idp. The
    /// fixture's particles are reversed in the file so that the two orders differ, and each
    /// normal encodes its particle's Idp.
    #[test]
    fn mdbc_normals_are_read_in_idp_order() {
        let base = fixture("fixtures/gencase/motion/motion");
        let (xml_path, bi4_path) = (with_ext(&base, "xml"), with_ext(&base, "bi4"));
        let xml = CaseXml::read(&xml_path).unwrap();
        let mut bi4 = CaseBi4::read(&bi4_path).unwrap();
        bi4.idp.reverse();
        bi4.pos.reverse();
        bi4.vel.reverse();
        bi4.rhop.reverse();
        let nb = bi4.header.case_nbound() as usize;
        assert!(nb > 1 && nb < bi4.idp.len());
        let nor: Vec<[f32; 3]> = bi4
            .idp
            .iter()
            .filter(|&&id| (id as usize) < nb)
            .map(|&id| [id as f32, 0.0, 1.0])
            .collect();
        bi4.bound_nor = Some(nor);
        let c = Case::from_files(&xml, &bi4, &xml_path, &bi4_path).unwrap();
        let got = c.bound_normals.as_ref().expect("normals kept");
        assert_eq!(got.len(), nb);
        for (k, n) in got.iter().enumerate() {
            assert_eq!(*n, [k as f64, 0.0, 1.0], "Idp {k}");
        }
        // Without BoundNor the solver infers normals from the geometry.
        bi4.bound_nor = None;
        let c = Case::from_files(&xml, &bi4, &xml_path, &bi4_path).unwrap();
        assert!(c.bound_normals.is_none());
    }

    #[test]
    fn domain_limits_follow_dualsphysics_rules() {
        assert_eq!(domain_limit("default", 1.0, 2.0, true), Ok(1.0));
        assert_eq!(domain_limit("default + 50%", 1.0, 2.0, true), Ok(2.0));
        assert_eq!(domain_limit("default-0.5", 1.0, 2.0, false), Ok(0.5));
        assert!(domain_limit("default+0.5", 1.0, 2.0, false).is_err());
        assert!(domain_limit("0.5", 1.0, 2.0, true).is_err());
        assert!(domain_limit("abc", 1.0, 2.0, true).is_err());
    }

    /// `IsphDensitySource` sets the source's α through the case file; a value outside [0, 1]
    /// is refused naming the file and the key, as the command line refuses `-isph_densrc`.
    #[test]
    fn isph_density_source_key_is_read_and_checked() {
        let base = fixture("fixtures/gencase/CaseDambreakVal2D/CaseDambreakVal2D");
        let (xml_path, bi4_path) = (with_ext(&base, "xml"), with_ext(&base, "bi4"));
        let bi4 = CaseBi4::read(&bi4_path).unwrap();
        let with = |value: &str| {
            let mut xml = CaseXml::read(&xml_path).unwrap();
            xml.parameters.push(crate::io::Parameter {
                key: "IsphDensitySource".into(),
                value: value.into(),
                active: true,
            });
            Case::from_files(&xml, &bi4, &xml_path, &bi4_path)
        };
        let c = with("0.05").unwrap();
        assert_eq!(c.params.isph_density_source, Some(0.05));
        assert_eq!(crate::isph::setup::options_for(&c).density_source, 0.05);
        for bad in ["1.5", "-0.1", "x"] {
            let Err(e) = with(bad) else {
                panic!("IsphDensitySource {bad} accepted");
            };
            let e = e.to_string();
            assert!(
                e.contains("IsphDensitySource") && e.contains("CaseDambreakVal2D.xml"),
                "{bad}: {e}"
            );
        }
        let plain = Case::load(&base).unwrap();
        assert_eq!(plain.params.isph_density_source, None);
    }

    /// Periodicity keys: presence enables the axis and the value is the cross offset; the
    /// domain on a periodic axis is the case box ± dp/2 whatever `<simulationdomain>` says
    /// (this case enlarges z by 50 %); y-periodicity in 2-D is refused naming the file.
    #[test]
    fn periodic_keys_enable_axes_and_fix_the_domain() {
        let base = fixture("fixtures/gencase/CaseDambreakVal2D/CaseDambreakVal2D");
        let (xml_path, bi4_path) = (with_ext(&base, "xml"), with_ext(&base, "bi4"));
        let mut xml = CaseXml::read(&xml_path).unwrap();
        let bi4 = CaseBi4::read(&bi4_path).unwrap();
        let add = |xml: &mut CaseXml, key: &str, value: &str, active: bool| {
            xml.parameters.push(crate::io::Parameter {
                key: key.into(),
                value: value.into(),
                active,
            })
        };
        add(&mut xml, "ZPeriodicIncX", "0.25", true);
        add(&mut xml, "XPeriodicIncZ", "0", false);
        let c = Case::from_files(&xml, &bi4, &xml_path, &bi4_path).unwrap();
        assert_eq!(c.params.periodic.axis, [false, false, true]);
        assert_eq!(c.params.periodic.cross[2], [0.25, 0.0, 0.0]);
        assert!((c.map_pos_min[2] - (c.case_pos_min[2] - 0.5 * c.dp)).abs() < 1e-12);
        assert!((c.map_pos_max[2] - (c.case_pos_max[2] + 0.5 * c.dp)).abs() < 1e-12);
        let p = c.periodic();
        assert_eq!(p.mode(), 4);
        let len = c.case_pos_max[2] - c.case_pos_min[2] + c.dp;
        assert!((p.inc[2][2] + len).abs() < 1e-12 && p.inc[2][0] == 0.25);
        add(&mut xml, "YZPeriodic", "1", true);
        let e = Case::from_files(&xml, &bi4, &xml_path, &bi4_path)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("CaseDambreakVal2D.xml") && e.contains("periodicity in y"),
            "{e}"
        );
    }
}
