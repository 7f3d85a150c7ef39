//! The drawing engine (gencase.md §7–8): one mk value per lattice node, commands of `<mainlist>` run
//! in order, the last writer wins. The occupancy grid is dense (one `u16` per node, 0 = void), so
//! every shape costs only the nodes of its bounding box — no per-particle searches.

mod boxes;
pub mod matrix;
mod poly;
mod round;
pub mod stl;
mod tri;

use crate::error::Result;
use crate::expr::Value;
use crate::lattice::Domain;
use crate::read::Ctx;
use crate::xml::Element;
use matrix::Mat;
use std::collections::{BTreeSet, HashMap};

/// What the next draw writes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Cur {
    /// No setmk* yet.
    Unset,
    /// Erase (`setmkvoid`).
    Void,
    /// Global mk.
    Mk(u16),
}

/// `setdrawmode`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mode {
    /// Volume and surface.
    Full,
    /// Surface only.
    Face,
    /// Interior without the surface.
    Solid,
    /// Edges only.
    Wire,
}

/// A `<shapeout>` registration for `<vtkout>`.
#[derive(Debug, Clone, PartialEq)]
pub struct VtkFile {
    /// File name `<Case>_<file>_<Mode>.vtk`.
    pub name: String,
    /// Global mks of the shapes in it.
    pub mks: BTreeSet<u16>,
}

/// Mk numbering of `<mkconfig>`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MkConfig {
    /// Number of boundary mks.
    pub boundcount: u32,
    /// Number of fluid mks.
    pub fluidcount: u32,
}

impl MkConfig {
    /// First global boundary mk (fluidcount + 1).
    pub fn mkboundfirst(&self) -> u32 {
        self.fluidcount + 1
    }
    /// First global fluid mk (always 1).
    pub fn mkfluidfirst(&self) -> u32 {
        1
    }
    /// Whether a global mk is a fluid mk.
    pub fn is_fluid(&self, mk: u16) -> bool {
        (mk as u32) >= 1 && (mk as u32) <= self.fluidcount
    }
}

#[derive(Debug, Clone, Copy, Default)]
struct ShapeMode {
    dp: bool,
    actual: bool,
    bound: bool,
    fluid: bool,
}

/// Engine state.
pub struct Engine<'a> {
    /// Reading context (variables change while commands run).
    pub ctx: &'a mut Ctx,
    /// Domain.
    pub dom: &'a Domain,
    /// One global mk per node (0 = void), index [`Domain::lin`].
    pub grid: Vec<u16>,
    /// Mk numbering.
    pub mkcfg: MkConfig,
    /// Registered shape files.
    pub vtkfiles: Vec<VtkFile>,
    /// Case name (for shapeout names).
    pub case_name: String,
    /// A fillbox ran (GenCase then writes `_dbg-fillbox.vtk`).
    pub fillbox_ran: bool,
    cur: Cur,
    mode: Mode,
    mat: Mat,
    mstack: Vec<Mat>,
    drawpoints: bool,
    drawshapes: bool,
    shapemode: ShapeMode,
    collected: BTreeSet<u16>,
    lists: HashMap<String, Element>,
    depth: usize,
    line_pos: Option<[f64; 3]>,
    mk_stack: Vec<Cur>,
}

impl<'a> Engine<'a> {
    /// New engine with an empty (void) grid.
    pub fn new(ctx: &'a mut Ctx, dom: &'a Domain, mkcfg: MkConfig, case_name: &str) -> Self {
        Engine {
            ctx,
            dom,
            grid: vec![0; dom.len()],
            mkcfg,
            vtkfiles: Vec::new(),
            case_name: case_name.to_string(),
            fillbox_ran: false,
            cur: Cur::Unset,
            mode: Mode::Full,
            mat: Mat::identity(),
            mstack: Vec::new(),
            drawpoints: true,
            drawshapes: true,
            shapemode: ShapeMode {
                dp: true,
                actual: false,
                bound: true,
                fluid: true,
            },
            collected: BTreeSet::new(),
            lists: HashMap::new(),
            depth: 0,
            line_pos: None,
            mk_stack: Vec::new(),
        }
    }

    /// Run `<commands>`: register the lists, then run `<mainlist>`.
    pub fn run_commands(&mut self, cmds: &Element) -> Result<()> {
        self.ctx.check_attrs(cmds, &[])?;
        let mut main = None;
        for e in cmds.active_elements() {
            match e.name.as_str() {
                "list" => {
                    self.ctx.check_attrs(e, &["name", "printcall"])?;
                    let n = self.ctx.text(e, "name")?;
                    self.lists.insert(n, e.clone());
                }
                "mainlist" => {
                    if main.is_some() {
                        return Err(self.ctx.err(e, "more than one <mainlist>"));
                    }
                    main = Some(e.clone());
                }
                _ => {
                    return Err(self.ctx.err(
                        e,
                        "unknown element in <commands> (expected list or mainlist)",
                    ))
                }
            }
        }
        let main = main.ok_or_else(|| self.ctx.err(cmds, "missing <mainlist>"))?;
        self.ctx.check_attrs(&main, &["printcall"])?;
        self.run_list(&main)
    }

    fn run_list(&mut self, list: &Element) -> Result<()> {
        for c in list.active_elements() {
            self.command(c)?;
        }
        Ok(())
    }

    /// Write the current mk into node `l` (respects `setactive drawpoints`).
    #[inline]
    pub(crate) fn put(&mut self, l: usize) {
        match self.cur {
            Cur::Mk(m) => self.grid[l] = m,
            Cur::Void => self.grid[l] = 0,
            Cur::Unset => {}
        }
    }

    /// Check the draw state before a shape; returns false when the shape must not touch particles.
    pub(crate) fn begin_shape(&mut self, e: &Element) -> Result<bool> {
        if self.cur == Cur::Unset {
            return Err(self
                .ctx
                .err(e, "drawing before any setmkfluid/setmkbound/setmkvoid"));
        }
        if let Cur::Mk(m) = self.cur {
            let is_fluid = self.mkcfg.is_fluid(m);
            if self.drawshapes
                && ((is_fluid && self.shapemode.fluid) || (!is_fluid && self.shapemode.bound))
            {
                self.collected.insert(m);
            }
        }
        Ok(self.drawpoints)
    }

    fn set_mk(&mut self, e: &Element, fluid: bool) -> Result<()> {
        self.ctx.check_attrs(e, &["mk", "name"])?;
        let mk = self.ctx.int(e, "mk")?;
        let count = if fluid {
            self.mkcfg.fluidcount
        } else {
            self.mkcfg.boundcount
        };
        if mk < 0 || mk as u64 >= count as u64 {
            let kind = if fluid { "fluidcount" } else { "boundcount" };
            return Err(self.ctx.err(
                e,
                format!("mk {mk} out of range (expected 0 <= mk < {kind} = {count})"),
            ));
        }
        let first = if fluid {
            self.mkcfg.mkfluidfirst()
        } else {
            self.mkcfg.mkboundfirst()
        };
        let g = first as u64 + mk as u64;
        if g > u16::MAX as u64 {
            return Err(self.ctx.err(e, "global mk above 65535"));
        }
        self.cur = Cur::Mk(g as u16);
        Ok(())
    }

    fn command(&mut self, e: &Element) -> Result<()> {
        match e.name.as_str() {
            "setdrawmode" => {
                self.ctx.check_attrs(e, &["mode"])?;
                self.mode = match self.ctx.text(e, "mode")?.trim() {
                    "full" => Mode::Full,
                    "face" => Mode::Face,
                    "solid" => Mode::Solid,
                    "wire" => Mode::Wire,
                    m => {
                        return Err(self.ctx.err(
                            e,
                            format!("unknown mode '{m}' (expected full, face, solid or wire)"),
                        ))
                    }
                };
            }
            "setmkfluid" => self.set_mk(e, true)?,
            "setmkbound" => self.set_mk(e, false)?,
            "setmkvoid" => {
                self.ctx.check_attrs(e, &[])?;
                self.cur = Cur::Void;
            }
            "setshapemode" => {
                self.ctx.check_attrs(e, &[])?;
                let mut sm = ShapeMode::default();
                for w in e.text().split('|') {
                    match w.trim() {
                        "dp" => sm.dp = true,
                        "actual" | "real" => sm.actual = true,
                        "bound" => sm.bound = true,
                        "fluid" => sm.fluid = true,
                        "all" => {
                            sm.bound = true;
                            sm.fluid = true;
                        }
                        "void" | "null" | "" => {}
                        w => return Err(self.ctx.err(e, format!("unknown shape mode '{w}' (expected actual, dp, all, bound, fluid, void, null)"))),
                    }
                }
                self.shapemode = sm;
            }
            "setactive" => {
                self.ctx
                    .check_attrs(e, &["drawpoints", "drawshapes", "vtkout"])?;
                if let Some(b) = self.ctx.bool_opt(e, "drawpoints")? {
                    self.drawpoints = b;
                }
                if let Some(b) = self.ctx.bool_opt(e, "drawshapes")? {
                    self.drawshapes = b;
                }
                self.ctx.bool_opt(e, "vtkout")?;
            }
            "setnormalinvert" => {
                self.ctx.check_attrs(e, &["invert"])?;
                self.ctx.bool_opt(e, "invert")?;
            }
            "setboxlimitmode" => {
                self.ctx.check_attrs(e, &["mode"])?;
                match self.ctx.text(e, "mode")?.trim() {
                    "full" | "inner" => {}
                    m => {
                        return Err(self
                            .ctx
                            .err(e, format!("unknown mode '{m}' (expected full or inner)")))
                    }
                }
            }
            "resetdraw" => {
                self.ctx.check_attrs(e, &[])?;
                self.mode = Mode::Full;
                self.mat = Mat::identity();
                self.drawpoints = true;
                self.drawshapes = true;
            }
            "runlist" => {
                self.ctx.check_attrs(e, &["name", "times"])?;
                let n = self.ctx.text(e, "name")?;
                let times = self.ctx.int_opt(e, "times")?.unwrap_or(1);
                let list = self
                    .lists
                    .get(&n)
                    .cloned()
                    .ok_or_else(|| self.ctx.err(e, format!("unknown list '{n}'")))?;
                if self.depth > 64 {
                    return Err(self
                        .ctx
                        .err(e, "runlist nested too deeply (recursive list?)"));
                }
                self.depth += 1;
                for _ in 0..times.max(0) {
                    self.run_list(&list)?;
                }
                self.depth -= 1;
            }
            "move" => {
                self.ctx.check_attrs(e, &["x", "y", "z"])?;
                let t = self.ctx.xyz(e, Some(0.0))?;
                self.mat = self.mat.mul(&Mat::translation(t));
            }
            "scale" => {
                self.ctx.check_attrs(e, &["x", "y", "z"])?;
                let s = self.ctx.xyz(e, Some(1.0))?;
                self.mat = self.mat.mul(&Mat::scaling(s));
            }
            "rotate" => {
                self.ctx.check_attrs(e, &["ang", "x", "y", "z"])?;
                let ang = self.ctx.num(e, "ang")?;
                let a = self.ctx.xyz(e, Some(0.0))?;
                // Right-handed about −(x, y, z), as rotateline (box_rotated fixture).
                let r = Mat::rotation(-ang, a, [0.0; 3])
                    .ok_or_else(|| self.ctx.err(e, "rotation axis (x,y,z) is zero"))?;
                self.mat = self.mat.mul(&r);
            }
            "rotateline" => {
                self.ctx.check_attrs(e, &["ang"])?;
                let ang = self.ctx.num(e, "ang")?;
                let pts: Vec<&Element> =
                    e.active_elements().filter(|c| c.name == "point").collect();
                if pts.len() != 2 {
                    return Err(self.ctx.err(e, "rotateline needs two <point> children"));
                }
                let p1 = self.ctx.xyz(pts[0], Some(0.0))?;
                let p2 = self.ctx.xyz(pts[1], Some(0.0))?;
                let axis = [p2[0] - p1[0], p2[1] - p1[1], p2[2] - p1[2]];
                // Right-handed about p1 − p2 (gencase.md §8.2) = by −ang about p2 − p1.
                let r = Mat::rotation(-ang, axis, p1)
                    .ok_or_else(|| self.ctx.err(e, "rotateline points coincide"))?;
                self.mat = self.mat.mul(&r);
            }
            "matrixreset" => {
                self.ctx.check_attrs(e, &[])?;
                self.mat = Mat::identity();
            }
            "matrixsave" => {
                self.ctx.check_attrs(e, &[])?;
                self.mstack.push(self.mat);
            }
            "matrixload" => {
                self.ctx.check_attrs(e, &[])?;
                self.mat = self
                    .mstack
                    .pop()
                    .ok_or_else(|| self.ctx.err(e, "matrixload without a previous matrixsave"))?;
            }
            "shapeout" => {
                self.ctx
                    .check_attrs(e, &["file", "reset", "format", "savenormal"])?;
                let file = self.ctx.text(e, "file")?;
                let reset = self.ctx.bool_or(e, "reset", true)?;
                let mode = if self.shapemode.actual && !self.shapemode.dp {
                    "Actual"
                } else {
                    "Dp"
                };
                let name = if file.is_empty() {
                    format!("{}_{}.vtk", self.case_name, mode)
                } else {
                    format!("{}_{}_{}.vtk", self.case_name, file, mode)
                };
                if !self.collected.is_empty() {
                    self.vtkfiles.push(VtkFile {
                        name,
                        mks: self.collected.clone(),
                    });
                }
                if reset {
                    self.collected.clear();
                }
            }
            "newvar" | "newvarcte" | "setvar" | "newvarstr" | "newvarstrcte" | "setvarstr" => {
                define_vars(self.ctx, e)?
            }
            "exportvar" | "delvar" | "printf" | "debugout" => {}
            "drawbox" => boxes::draw_box(self, e)?,
            "fillbox" => boxes::fill_box(self, e)?,
            "fillpoint" | "fillvoidpoint" => boxes::fill_point(self, e)?,
            "mksave" => {
                self.ctx.check_attrs(e, &[])?;
                self.mk_stack.push(self.cur);
            }
            "mkload" => {
                self.ctx.check_attrs(e, &[])?;
                self.cur = self
                    .mk_stack
                    .pop()
                    .ok_or_else(|| self.ctx.err(e, "mkload without a previous mksave"))?;
            }
            "drawcylinder" => round::draw_cylinder(self, e)?,
            "drawsphere" => round::draw_sphere(self, e)?,
            "drawprism" => poly::draw_prism(self, e)?,
            "drawbeach" => poly::draw_beach(self, e)?,
            "drawellipsoid" => round::draw_ellipsoid(self, e)?,
            "drawfilestl" => stl::draw_stl(self, e)?,
            "drawpyramid" => poly::draw_pyramid(self, e)?,
            _ if tri::command(self, e)? => {}
            n if KNOWN_UNSUPPORTED.contains(&n) => {
                return Err(self.ctx.err(
                    e,
                    format!("command <{n}> is not supported yet by gencase_compat"),
                ))
            }
            n => return Err(self.ctx.err(e, format!("unknown command <{n}>"))),
        }
        Ok(())
    }

    /// Current draw mode.
    pub(crate) fn mode(&self) -> Mode {
        self.mode
    }
    /// Current transformation.
    pub(crate) fn mat(&self) -> Mat {
        self.mat
    }
}

/// Commands of the GenCase language this crate recognises but does not implement yet.
pub const KNOWN_UNSUPPORTED: &[&str] = &[
    "drawextrude",
    "drawwave",
    "drawfigure",
    "drawfileply",
    "drawfilevtk",
    "drawfilevtm",
    "drawfilecsv",
    "drawbathymetry",
    "fillfigure",
    "fillprism",
    "redraw",
    "redrawbox",
    "redrawnear",
    "redrawnearbox",
    "rotateadv",
    "statesave",
    "stateload",
    "dpctessave",
    "dpctesload",
    "dpctesreset",
    "setdpctes",
    "varssave",
    "varsload",
    "abort",
    "setmknextfluid",
    "setmknextbound",
    "setmknextauto",
    "setmkbackvoid",
    "setmkbackfluid",
    "setmkbackbound",
    "setmkbackclear",
    "setpattern",
    "setfrdrawmode",
    "clipreset",
    "clipdomain",
    "clipplane",
    "clipbox",
    "cellsout",
    "pointsmkout",
];

/// `newvar`/`newvarcte`/`setvar` (+ `str` forms): each attribute defines one variable.
pub fn define_vars(ctx: &mut Ctx, e: &Element) -> Result<()> {
    let constant = e.name.ends_with("cte");
    let is_str = e.name.contains("str");
    for (k, v) in e.attrs.clone() {
        if k.starts_with('_') || k == "comment" {
            continue;
        }
        let val = if is_str {
            Value::Str(
                crate::expr::substitute(&v, &ctx.vars)
                    .map_err(|m| ctx.err(e, format!("variable '{k}': {m}")))?,
            )
        } else {
            let src = v.trim().strip_prefix('#').unwrap_or(v.trim());
            match crate::expr::eval(src, &ctx.vars) {
                Ok(x) => x,
                Err(m) => return Err(ctx.err(e, format!("variable '{k}': {m}"))),
            }
        };
        ctx.vars
            .set_user(&k, val, constant)
            .map_err(|m| ctx.err(e, m))?;
    }
    Ok(())
}
