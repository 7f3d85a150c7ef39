//! GenCase v5.4 compatible case generation: `Name_Def.xml` → particles, constants and Case.xml.
//!
//! [`generate`] reads a DualSPHysics case definition and returns what GenCase v5.4.354 produces
//! for it: the particles of every mk block in GenCase's order (fixed → moving → floating → fluid,
//! ascending mk, inside a block x slowest / z fastest), initial density and velocity, the derived
//! constants, floating-body data, the `Case.xml` text ([`GeneratedCase::case_xml`]) and the log
//! ([`GeneratedCase::log_text`]). Writing `Case.bi4` is left to the caller (the `isph` crate).
//!
//! Drawing commands implemented: `setdrawmode`, `setmkfluid`/`setmkbound`/`setmkvoid`,
//! `setshapemode`, `setactive`, `setnormalinvert`, `setboxlimitmode`, `resetdraw`, `runlist`,
//! `move`/`scale`/`rotate`/`rotateline`/`matrixreset`/`matrixsave`/`matrixload`, `shapeout`,
//! variables (`newvar`, `newvarcte`, `setvar` + `str` forms), `drawbox` (boxfill, layers,
//! rotated), `fillbox`, `drawcylinder` (mask, layers), `drawsphere`, `drawellipsoid`, `drawprism`,
//! `drawpyramid`, `drawbeach`, `drawpoint(s)`, `drawline(s)`, `setlinebegin`/`drawlineto`,
//! `drawtriangle`, `drawquadri`, `drawtrianglesstrip`/`fan`, `drawpolygon`, `drawtriangles`,
//! `drawfilestl`, `fillpoint`/`fillvoidpoint`, `mksave`/`mkload`; `<initials>` constant
//! velocities. Every other GenCase command is rejected with an error naming file, row and
//! element ([`draw::KNOWN_UNSUPPORTED`]).
//!
//! Rasterisation rules were calibrated on the real GenCase output in
//! `shared/fixtures/gencase` (see the doc comments of each `draw` module for the evidence).

pub mod case_xml_out;
pub mod constants;
pub mod draw;
pub mod error;
pub mod expr;
pub mod floating;
pub mod lattice;
pub mod log;
pub mod read;
pub mod xml;

use constants::Constants;
use draw::{Engine, MkConfig, VtkFile};
pub use error::{GenCaseError, Result};
use expr::Value;
use lattice::Domain;
use read::Ctx;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// Generation options (GenCase command-line equivalents).
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// `-dp:` override of `<definition dp>`.
    pub dp_override: Option<f64>,
    /// Case name (file-name part of the output path); default: the input name without `_Def`.
    pub case_name: Option<String>,
    /// `date` attribute written on `<case>` ("DD-MM-YYYY HH:MM:SS"); default: now (UTC).
    pub date: Option<String>,
    /// Write `Case.xml` with CRLF line endings, as the Windows GenCase does (default LF).
    pub crlf: bool,
}

/// Particle type of a block.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum BlockKind {
    /// Fixed boundary.
    Fixed,
    /// Moving boundary (`<motion>`).
    Moving,
    /// Floating body.
    Floating,
    /// Fluid.
    Fluid,
}

/// One mk block.
#[derive(Debug, Clone, PartialEq)]
pub struct Block {
    /// Type.
    pub kind: BlockKind,
    /// Type-relative mk (mkbound or mkfluid).
    pub mktype: u32,
    /// Global mk.
    pub mk: u32,
    /// First Idp.
    pub begin: usize,
    /// Number of particles.
    pub count: usize,
    /// Motion reference (moving blocks: 0-based index among the moving blocks).
    pub refmotion: Option<u32>,
}

/// Everything GenCase produces for a case.
#[derive(Debug, Clone)]
pub struct GeneratedCase {
    /// Case name.
    pub name: String,
    /// 2-D case.
    pub data2d: bool,
    /// y of the 2-D plane (0 in 3-D).
    pub data2d_posy: f64,
    /// Derived constants.
    pub constants: Constants,
    /// First global boundary mk.
    pub mkboundfirst: u32,
    /// First global fluid mk.
    pub mkfluidfirst: u32,
    /// Blocks in Idp order.
    pub blocks: Vec<Block>,
    /// Positions, Idp order.
    pub pos: Vec<[f64; 3]>,
    /// Initial velocities, Idp order.
    pub vel: Vec<[f32; 3]>,
    /// Initial densities, Idp order.
    pub rhop: Vec<f32>,
    /// Minimum of all positions.
    pub case_pos_min: [f64; 3],
    /// Maximum of all positions.
    pub case_pos_max: [f64; 3],
    /// Floating bodies (one per floating block).
    pub floatings: Vec<floating::FloatingData>,
    /// The lattice/domain.
    pub domain: Domain,
    /// Shape files registered by `shapeout`.
    pub vtkfiles: Vec<VtkFile>,
    /// Non-fatal warnings in GenCase's wording.
    pub warnings: Vec<String>,
    /// The `Case.xml` text (LF line endings unless [`Options::crlf`]).
    pub case_xml: String,
}

impl GeneratedCase {
    /// Total particles.
    pub fn np(&self) -> usize {
        self.pos.len()
    }
    /// Particles of one kind.
    pub fn count(&self, k: BlockKind) -> usize {
        self.blocks
            .iter()
            .filter(|b| b.kind == k)
            .map(|b| b.count)
            .sum()
    }
    /// The log GenCase prints (the essential lines of `<case>.out`).
    pub fn log_text(&self) -> String {
        log::log_text(self)
    }
}

fn default_name(def_path: &Path) -> String {
    let stem = def_path
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("Case");
    stem.strip_suffix("_Def").unwrap_or(stem).to_string()
}

fn mkconfig(ctx: &Ctx, cd: &xml::Element) -> Result<MkConfig> {
    let Some(m) = cd.child("mkconfig") else {
        return Ok(MkConfig {
            boundcount: 240,
            fluidcount: 9,
        });
    };
    ctx.check_attrs(m, &["boundcount", "fluidcount"])?;
    let b = ctx.int(m, "boundcount")?;
    let f = ctx.int(m, "fluidcount")?;
    if b < 0 || f < 0 || b + f > 65534 {
        return Err(ctx.err(
            m,
            "boundcount and fluidcount must be >= 0 with a sum below 65535",
        ));
    }
    for c in m.active_elements() {
        if c.name != "mkorientbound" && c.name != "mkorientfluid" {
            return Err(ctx.err(
                c,
                "unknown element in <mkconfig> (expected mkorientbound, mkorientfluid)",
            ));
        }
    }
    Ok(MkConfig {
        boundcount: b as u32,
        fluidcount: f as u32,
    })
}

/// mkbound values named by `<motion>` (`objreal ref`, recursively inside `obj`).
fn motion_refs(ctx: &Ctx, e: &xml::Element, out: &mut Vec<(u32, usize)>) -> Result<()> {
    for c in e.active_elements() {
        match c.name.as_str() {
            "objreal" => {
                let r = ctx.int(c, "ref")?;
                if r < 0 {
                    return Err(ctx.err(c, "ref must be a mkbound >= 0"));
                }
                out.push((r as u32, c.line));
                motion_refs(ctx, c, out)?;
            }
            "obj" => motion_refs(ctx, c, out)?,
            _ => {}
        }
    }
    Ok(())
}

fn set_predefined(ctx: &mut Ctx, name: &str, cdef: &constants::ConstDef) {
    let v = &mut ctx.vars;
    v.set_predef("Gravity_x", Value::Num(cdef.gravity[0]));
    v.set_predef("Gravity_y", Value::Num(cdef.gravity[1]));
    v.set_predef("Gravity_z", Value::Num(cdef.gravity[2]));
    v.set_predef("Rhop0", Value::Num(cdef.rhop0));
    v.set_predef("VResId", Value::Num(0.0));
    v.set_predef("CaseName", Value::Str(name.to_string()));
}

/// Generate a case from its definition file.
pub fn generate(def_path: &Path, opts: &Options) -> Result<GeneratedCase> {
    let doc = xml::parse_file(def_path)?;
    let name = opts
        .case_name
        .clone()
        .unwrap_or_else(|| default_name(def_path));
    let mut ctx = Ctx {
        file: def_path.to_path_buf(),
        vars: Default::default(),
    };
    let root = &doc.root;
    if root.name != "case" {
        return Err(ctx.err(root, "the root element must be <case>"));
    }
    let cd = ctx.child(root, "casedef")?;
    let cdef = constants::read(&ctx, ctx.child(cd, "constantsdef")?)?;
    set_predefined(&mut ctx, &name, &cdef);
    let mkcfg = mkconfig(&ctx, cd)?;
    ctx.check_children(
        cd,
        &[
            "constantsdef",
            "mkconfig",
            "geometry",
            "initials",
            "floatings",
            "properties",
            "motion",
            "normals",
            "patterns",
        ],
    )?;
    for sec in ["properties", "normals", "patterns"] {
        if let Some(e) = cd.child(sec) {
            if ctx.active(e)? && e.active_elements().next().is_some() {
                return Err(ctx.err(e, format!("<{sec}> is not supported yet by gencase_compat")));
            }
        }
    }
    let geo = ctx.child(cd, "geometry")?;
    if let Some(pre) = geo.child("predefinition") {
        for c in pre.active_elements() {
            match c.name.as_str() {
                "newvar" | "newvarcte" | "setvar" | "newvarstr" | "newvarstrcte" | "setvarstr" => {
                    draw::define_vars(&mut ctx, c)?
                }
                "exportvar" | "delvar" | "printf" => {}
                _ => return Err(ctx.err(
                    c,
                    "unknown element in <predefinition> (expected newvar, newvarcte, setvar, ...)",
                )),
            }
        }
    }
    let dom = Domain::read(&ctx, ctx.child(geo, "definition")?, opts.dp_override)?;
    let dim = dom.dim();
    let (h, _, _) = constants::smoothing(&cdef, dom.dp, dim);
    let mass = constants::mass(cdef.rhop0, dom.dp, dim);
    {
        let v = &mut ctx.vars;
        v.set_predef("Dp", Value::Num(dom.dp));
        for (a, s) in ["x", "y", "z"].iter().enumerate() {
            v.set_predef(&format!("PosMin_{s}"), Value::Num(dom.origin[a]));
            v.set_predef(&format!("PosMax_{s}"), Value::Num(dom.pointmax[a]));
        }
        v.set_predef("Data2D", Value::Num(if dom.data2d { 1.0 } else { 0.0 }));
        v.set_predef(
            "Data2DPosy",
            Value::Num(if dom.data2d { dom.pointmin[1] } else { 0.0 }),
        );
        v.set_predef("H", Value::Num(h));
        v.set_predef("MassBound", Value::Num(cdef.massbound.unwrap_or(mass)));
        v.set_predef("MassFluid", Value::Num(cdef.massfluid.unwrap_or(mass)));
    }
    let cmds = ctx.child(geo, "commands")?.clone();
    let mut ctx_draw = ctx.clone();
    let (grid, vtkfiles) = {
        let mut en = Engine::new(&mut ctx_draw, &dom, mkcfg, &name);
        en.run_commands(&cmds)?;
        (en.grid, en.vtkfiles)
    };
    let ctx = ctx_draw;

    // Classification of boundary mks (§5.3).
    let mut floating_mk: BTreeSet<u32> = BTreeSet::new();
    let floatings_el = cd.child("floatings");
    if let Some(f) = floatings_el {
        for c in f.active_elements() {
            if c.name != "floating" {
                return Err(ctx.err(c, "unknown element in <floatings> (expected floating)"));
            }
            let mb = ctx.int(c, "mkbound")?;
            if mb < 0 || mb as u32 >= mkcfg.boundcount {
                return Err(ctx.err(c, format!("mkbound {mb} out of range")));
            }
            floating_mk.insert(mb as u32);
        }
    }
    let mut mrefs = Vec::new();
    if let Some(m) = cd.child("motion") {
        motion_refs(&ctx, m, &mut mrefs)?;
    }
    let moving_mk: BTreeSet<u32> = mrefs.iter().map(|r| r.0).collect();

    // Collect node indices per global mk (the grid is already in particle order).
    let mut per_mk: Vec<Vec<u32>> =
        vec![Vec::new(); (mkcfg.boundcount + mkcfg.fluidcount + 2) as usize];
    for (l, &m) in grid.iter().enumerate() {
        if m != 0 {
            if let Some(v) = per_mk.get_mut(m as usize) {
                v.push(l as u32);
            }
        }
    }
    let mbf = mkcfg.mkboundfirst();
    let kind_of = |mk: u32| -> BlockKind {
        if mkcfg.is_fluid(mk as u16) {
            BlockKind::Fluid
        } else {
            let mb = mk - mbf;
            if floating_mk.contains(&mb) {
                BlockKind::Floating
            } else if moving_mk.contains(&mb) {
                BlockKind::Moving
            } else {
                BlockKind::Fixed
            }
        }
    };
    let mut order: Vec<u32> = (1..per_mk.len() as u32)
        .filter(|&m| !per_mk[m as usize].is_empty())
        .collect();
    order.sort_by_key(|&m| (kind_of(m), m));
    let np: usize = order.iter().map(|&m| per_mk[m as usize].len()).sum();
    if np == 0 {
        return Err(GenCaseError {
            file: def_path.to_path_buf(),
            line: cmds.line,
            element: "commands".into(),
            message: "no particles were created in the defined domain".into(),
        });
    }
    let mut blocks = Vec::new();
    let mut pos = Vec::with_capacity(np);
    let mut node_of = Vec::with_capacity(np);
    let mut nmoving = 0u32;
    for &m in &order {
        let kind = kind_of(m);
        let nodes = &per_mk[m as usize];
        let refmotion = if kind == BlockKind::Moving {
            nmoving += 1;
            Some(nmoving - 1)
        } else {
            None
        };
        let mktype = if kind == BlockKind::Fluid {
            m - mkcfg.mkfluidfirst()
        } else {
            m - mbf
        };
        blocks.push(Block {
            kind,
            mktype,
            mk: m,
            begin: pos.len(),
            count: nodes.len(),
            refmotion,
        });
        for &l in nodes {
            let ijk = dom.ijk(l as usize);
            pos.push(dom.pos(ijk));
            node_of.push(ijk);
        }
    }
    let mut pmin = [f64::INFINITY; 3];
    let mut pmax = [f64::NEG_INFINITY; 3];
    for p in &pos {
        for a in 0..3 {
            pmin[a] = pmin[a].min(p[a]);
            pmax[a] = pmax[a].max(p[a]);
        }
    }

    // Automatic depth: the deepest fluid particle below its water-column surface.
    let mut warnings = Vec::new();
    let (surf, ztop) = water_surface(&dom, &blocks, &pos, &node_of);
    let mut nfluid = 0usize;
    // Counted in lattice steps, then × dp (box_rotated: B bit-exact only this way).
    let mut deepest_steps = 0i64;
    for b in blocks.iter().filter(|b| b.kind == BlockKind::Fluid) {
        nfluid += b.count;
        for p in b.begin..b.begin + b.count {
            let steps = ((surf[p] - pos[p][2]) / dom.dp).round() as i64;
            deepest_steps = deepest_steps.max(steps);
        }
    }
    let deepest = deepest_steps as f64 * dom.dp;
    let g = constants::gmag(cdef.gravity);
    let depth = if nfluid == 0 || g == 0.0 {
        0.0
    } else {
        deepest
    };
    // GenCase's order: missing particle kinds, then the depth, then B.
    if nfluid == 0 {
        warnings.push("No fluid particles were created in the defined domain.".to_string());
    }
    if nfluid == np {
        warnings.push("No boundary particles were created in the defined domain.".to_string());
    }
    if cdef.hswl.is_none() {
        if nfluid == 0 {
            warnings.push(
                "Automatic maximum depth is zero since there are no fluid particles.".to_string(),
            );
        } else if g == 0.0 {
            warnings.push("Automatic maximum depth is zero since gravity is zero.".to_string());
        }
    }
    let consts = constants::derive(&cdef, dom.dp, dim, depth);
    if consts.b == 0.0 {
        warnings.push("Constant B is zero.".to_string());
    }

    let rhop = initial_density(&consts, &blocks, &pos, &surf, ztop);
    let vel = match cd.child("initials") {
        Some(i) => initials_velocity(&ctx, i, &blocks, np)?,
        None => vec![[0f32; 3]; np],
    };
    let floatings = match floatings_el {
        Some(f) => floating::compute(&ctx, f, &blocks, &pos, &consts, mbf, dim)?,
        None => Vec::new(),
    };
    let mut out = GeneratedCase {
        name,
        data2d: dom.data2d,
        data2d_posy: if dom.data2d { dom.pointmin[1] } else { 0.0 },
        constants: consts,
        mkboundfirst: mbf,
        mkfluidfirst: mkcfg.mkfluidfirst(),
        blocks,
        pos,
        vel,
        rhop,
        case_pos_min: pmin,
        case_pos_max: pmax,
        floatings,
        domain: dom,
        vtkfiles,
        warnings,
        case_xml: String::new(),
    };
    out.case_xml = case_xml_out::write(&doc, &ctx, &out, opts)?;
    Ok(out)
}

/// Water-column surface above every particle (used for `rhopgradient` 2 and the automatic depth).
///
/// Per (x, y) column, walking down: the surface is the first wet node (fluid or floating) below a
/// void; a floating body passes its surface on to the water below it (floating fixture), a fixed or
/// moving boundary node acts as a ceiling at its own height (fillbox_2d: water under a disk;
/// circle_2d: depth 0.38 from the ring above), and a void gap starts a new surface (mkvoid: water
/// under a cavity). Returns the surface z per particle and the highest wet z.
fn water_surface(
    dom: &Domain,
    blocks: &[Block],
    pos: &[[f64; 3]],
    node_of: &[[usize; 3]],
) -> (Vec<f64>, f64) {
    let mut kind = vec![0u8; dom.len()];
    let mut ztop = f64::NEG_INFINITY;
    for b in blocks {
        let wet = b.kind == BlockKind::Fluid || b.kind == BlockKind::Floating;
        for p in b.begin..b.begin + b.count {
            let [i, j, k] = node_of[p];
            kind[dom.lin(i, j, k)] = if wet { 1 } else { 2 };
            if wet {
                ztop = ztop.max(pos[p][2]);
            }
        }
    }
    let mut top = vec![0u32; dom.len()];
    for i in 0..dom.n[0] {
        for j in 0..dom.n[1] {
            let mut state: Option<usize> = None;
            for k in (0..dom.n[2]).rev() {
                let l = dom.lin(i, j, k);
                state = match kind[l] {
                    0 => None,
                    1 => Some(state.unwrap_or(k)),
                    _ => Some(k),
                };
                top[l] = state.unwrap_or(k) as u32;
            }
        }
    }
    let surf = node_of
        .iter()
        .map(|&[i, j, k]| dom.coord(2, top[dom.lin(i, j, k)] as i64))
        .collect();
    (surf, ztop)
}

/// `rhopgradient` (Errata §4.5): boundaries ρ0; fluid 1 → ρ0, 2 → depth below the surface of its
/// water column, 3 → below the highest fluid/floating particle; float32 of the double formula.
fn initial_density(
    c: &Constants,
    blocks: &[Block],
    pos: &[[f64; 3]],
    surf: &[f64],
    ztop: f64,
) -> Vec<f32> {
    let mut rhop = vec![c.rhop0 as f32; pos.len()];
    if c.rhopgradient == 1 || c.b == 0.0 {
        return rhop;
    }
    let g = c.gravity[2].abs();
    for b in blocks.iter().filter(|b| b.kind == BlockKind::Fluid) {
        for p in b.begin..b.begin + b.count {
            let t = if c.rhopgradient == 2 { surf[p] } else { ztop };
            let d = t - pos[p][2];
            let v = c.rhop0 * (1.0 + c.rhop0 * g * d / c.b).powf(1.0 / c.gamma);
            rhop[p] = v as f32;
        }
    }
    rhop
}

/// `<initials>`: constant `<velocity mkfluid x y z>` per fluid mk; other initial conditions are
/// rejected rather than ignored.
fn initials_velocity(
    ctx: &Ctx,
    ini: &xml::Element,
    blocks: &[Block],
    np: usize,
) -> Result<Vec<[f32; 3]>> {
    let mut vel = vec![[0f32; 3]; np];
    for e in ini.active_elements() {
        if !ctx.active(e)? {
            continue;
        }
        if e.name != "velocity" {
            return Err(ctx.err(
                e,
                format!(
                    "initial condition <{}> is not supported yet by gencase_compat",
                    e.name
                ),
            ));
        }
        ctx.check_attrs(e, &["mkfluid", "x", "y", "z", "active"])?;
        if e.active_elements().next().is_some() {
            return Err(ctx.err(
                e,
                "<velocity> with child elements (profiles, onlypos) is not supported yet",
            ));
        }
        let mk = ctx.int(e, "mkfluid")?;
        let v = ctx.xyz(e, Some(0.0))?;
        for b in blocks
            .iter()
            .filter(|b| b.kind == BlockKind::Fluid && b.mktype as i64 == mk)
        {
            for p in &mut vel[b.begin..b.begin + b.count] {
                *p = [v[0] as f32, v[1] as f32, v[2] as f32];
            }
        }
    }
    Ok(vel)
}

/// Fixture folder helper for tests and tools: `$ISPH_SHARED` or `<crate>/../../shared`.
pub fn shared_dir() -> PathBuf {
    match std::env::var_os("ISPH_SHARED") {
        Some(p) => PathBuf::from(p),
        None => PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../shared")),
    }
}
