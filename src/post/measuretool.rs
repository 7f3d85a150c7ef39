//! `isph measuretool`: DualSPHysics's MeasureTool v5.4 — SPH interpolation of particle data at
//! given points (and free-surface elevation along vertical lines), with the real tool's
//! options, file names, bytes (fixtures/partvtk rows 11, 12, 23, 24) and messages.
//!
//! Flow: parse options and points, read Part_Head and the first PART (it defines the valid
//! variables), print the configuration, then for each PART select the particles
//! (`-onlytype` …), interpolate every variable at every point and append one line per
//! variable CSV, plus one VTK of the points per PART.
//!
//! Established by the fixtures: Wendland kernel with the Part's `h`, volumes `m/ρ`, Shepard
//! normalisation above `kclimit` (0.5) else `kcdummy` (0), `press` from a file `Press` array
//! (else the EOS per particle, then interpolated), CSV layout (CRLF, `%g`), PointsDef/EtaLinesDef
//! VTK layout, grid points as `begin + k·step`, the eta rule (highest crossing of the kernel
//! sum Σ W·m/ρ with the threshold, 0.4 by default, linear between the two points around it:
//! 1.99706 in row 12). Guessed: the order of grid points in 3-D grids (z fastest), `-onlytype`
//! defaulting to all types, the eta of a line that is all fluid or all empty, that
//! `-elevation` alone computes no other variable, `Mass`/`Vol`/`Ace`/`Vor`/`Kcorr`/user array
//! names and units, the elevation VTK, messages of errors no fixture shows. The float bits of
//! the points VTK can differ from the real tool's in the last place (its float summation
//! order is not reproduced; we sum in double), while the `%g` CSV values are identical.

pub mod config;
pub mod interp;
pub mod out;
pub mod points;

use super::cfmt::{f as cf, g};
use super::data::{ArrayData, PartData, RunConsts};
use super::derived;
use super::error::{PostError, PostResult};
use super::filters::FilterInput;
use super::output::{part_file, stem, write_file};
use super::partvtk::fields::PartCtx;
use super::source::{self, RunHead};
use super::vtk_legacy::{self, VtkField};
use crate::cli::args::parse_sign_list;
use config::{Config, DistInter};
use interp::{CellGrid, Kernel};
use out::CsvVar;
use std::io::Write;
use std::path::Path;

/// A variable MeasureTool can interpolate.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub enum MVar {
    /// Velocity.
    Vel,
    /// Density.
    Rhop,
    /// Pressure (file `Press` array, else EOS).
    Press,
    /// Mass.
    Mass,
    /// Volume m/ρ.
    Vol,
    /// Acceleration (PartVTK's Ace, interpolated).
    Ace,
    /// Vorticity (PartVTK's Vor, interpolated).
    Vor,
    /// The kernel sum itself.
    Kcorr,
    /// A float/double (or triple) user array of the Part file.
    User(String),
}

impl MVar {
    fn name(&self) -> String {
        match self {
            MVar::Vel => "Vel".into(),
            MVar::Rhop => "Rhop".into(),
            MVar::Press => "Press".into(),
            MVar::Mass => "Mass".into(),
            MVar::Vol => "Vol".into(),
            MVar::Ace => "Ace".into(),
            MVar::Vor => "Vor".into(),
            MVar::Kcorr => "Kcorr".into(),
            MVar::User(n) => n.clone(),
        }
    }

    fn unit(&self) -> &'static str {
        match self {
            MVar::Vel => "m/s",
            MVar::Rhop => "kg/m^3",
            MVar::Press => "Pa",
            MVar::Mass => "kg",
            MVar::Vol => "m^3",
            MVar::Ace => "m/s^2",
            MVar::Vor => "1/s",
            MVar::Kcorr | MVar::User(_) => "",
        }
    }
}

const BUILTIN: [MVar; 8] = [
    MVar::Vel,
    MVar::Rhop,
    MVar::Press,
    MVar::Mass,
    MVar::Vol,
    MVar::Ace,
    MVar::Vor,
    MVar::Kcorr,
];

/// Float arrays of the file other than the standard ones (they can be interpolated).
fn user_arrays(part: &PartData) -> Vec<(String, bool)> {
    part.arrays
        .iter()
        .filter(|a| {
            !["Idp", "Pos", "Posd", "Vel", "Rhop", "Press", "Mass"].contains(&a.name.as_str())
        })
        .filter(|a| {
            matches!(
                a.data,
                ArrayData::F32(_) | ArrayData::F64(_) | ArrayData::F32x3(_) | ArrayData::F64x3(_)
            )
        })
        .map(|a| (a.name.clone(), a.data.is_triple()))
        .collect()
}

/// Resolves the `-vars:` lists (default `vel,rhop,press`; none with `-elevation`).
pub fn select_vars(lists: &[String], part: &PartData, elevation: bool) -> PostResult<Vec<MVar>> {
    let mut sel: Vec<MVar> = if elevation {
        Vec::new()
    } else {
        vec![MVar::Vel, MVar::Rhop, MVar::Press]
    };
    let users = user_arrays(part);
    for list in lists {
        for it in parse_sign_list(list) {
            let low = it.name.to_ascii_lowercase();
            let found: Vec<MVar> = match low.as_str() {
                "all" => BUILTIN
                    .iter()
                    .cloned()
                    .chain(users.iter().map(|u| MVar::User(u.0.clone())))
                    .collect(),
                _ => {
                    let b = BUILTIN
                        .iter()
                        .find(|b| b.name().to_ascii_lowercase() == low);
                    let u = users.iter().find(|u| u.0.to_ascii_lowercase() == low);
                    match (b, u) {
                        (Some(b), _) => vec![b.clone()],
                        (None, Some(u)) => vec![MVar::User(u.0.clone())],
                        (None, None) => {
                            let mut valid: Vec<String> = BUILTIN
                                .iter()
                                .map(|b| b.name().to_ascii_lowercase())
                                .collect();
                            valid.extend(users.iter().map(|u| u.0.clone()));
                            return Err(PostError::new(format!(
                                "Variable '{}' is not defined in list of valid variables [{}].",
                                it.name,
                                valid.join(",")
                            )));
                        }
                    }
                }
            };
            for v in found {
                sel.retain(|x| *x != v);
                if it.add {
                    sel.push(v);
                }
            }
        }
    }
    sel.sort();
    Ok(sel)
}

fn say(log: &mut dyn Write, s: &str) {
    let _ = writeln!(log, "{s}");
}

/// Runs MeasureTool with `args` (without program name); log lines go to `log`.
pub fn run(args: &[String], log: &mut dyn Write) -> PostResult<()> {
    let cfg = config::parse(args)?;
    run_config(&cfg, log)
}

/// An eta line: indices of its points (z ascending).
struct EtaLine {
    idx: Vec<usize>,
}

/// Vertical lines of the grids (one per x,y column).
fn eta_lines(cfg: &Config) -> Vec<EtaLine> {
    let mut lines = Vec::new();
    for (gr, &base) in cfg.points.grids.iter().zip(&cfg.points.grid_starts) {
        let nz = gr.count[2];
        for col in 0..gr.count[0] * gr.count[1] {
            lines.push(EtaLine {
                idx: (0..nz).map(|k| base + col * nz + k).collect(),
            });
        }
    }
    lines
}

/// Per-output accumulated text (one CSV per variable).
struct CsvState {
    var: CsvVar,
    file: String,
    text: String,
}

/// Runs a parsed configuration.
pub fn run_config(cfg: &Config, log: &mut dyn Write) -> PostResult<()> {
    if cfg.elevation.is_some() && cfg.points.grids.is_empty() {
        return Err(PostError::new(
            "Elevation needs lines of points (ptls/ptels or POINTSLIST).",
        ));
    }
    let dir = cfg.dirdata.as_str();
    say(
        log,
        &format!("LoadData> {}", source::join(dir, "Part_Head.ibi4")),
    );
    let head = source::load_head(dir)?;
    let first = cfg.first;
    let first_path = source::part_path(dir, first);
    say(log, &format!("LoadData> {first_path}"));
    if !Path::new(&first_path).is_file() {
        return Err(PostError::file("First file PART is not found.", first_path));
    }
    let mut consts = head.consts.clone();
    let first_part =
        source::load_part(&first_path, Some(&format!("PART_{first:04}")), &mut consts)?;
    let vars = select_vars(&cfg.vars, &first_part, cfg.elevation.is_some())?;
    print_config(cfg, &consts, log);
    let last = match cfg.last {
        Some(l) => l,
        None => {
            let mut l = first;
            while l < u32::MAX && Path::new(&source::part_path(dir, l + 1)).is_file() {
                l += 1;
            }
            say(log, &format!("Automatic last PART selection: {l}"));
            l
        }
    };
    let mut csvs = csv_states(cfg, &vars);
    let lines = eta_lines(cfg);
    if let Some(base) = &cfg.savecsv {
        let b = stem(base);
        write_file(
            &format!("{b}_PointsDef.vtk"),
            &out::points_def_vtk(&cfg.points.points),
            cfg.createdirs,
        )?;
        if cfg.elevation.is_some() {
            let p = &cfg.points.points;
            let ends: Vec<_> = lines
                .iter()
                .map(|l| (p[l.idx[0]], p[l.idx[l.idx.len() - 1]]))
                .collect();
            write_file(
                &format!("{b}_EtaLinesDef.vtk"),
                &out::eta_lines_vtk(&ends),
                cfg.createdirs,
            )?;
        }
    }
    let mut cached = Some(first_part);
    for p in first..=last {
        let path = source::part_path(dir, p);
        let part = match cached.take() {
            Some(part) => part,
            None => {
                if !Path::new(&path).is_file() {
                    return Err(PostError::file("File PART is not found.", path));
                }
                source::load_part(&path, Some(&format!("PART_{p:04}")), &mut consts)?
            }
        };
        say(log, &format!("LoadData> PART_{p:04}"));
        process_part(cfg, &vars, &lines, &part, &consts, &head, p, &mut csvs, log)?;
    }
    if let Some(base) = &cfg.savecsv {
        say(log, &format!("SaveCSV> {}_<Var>.csv", stem(base)));
    }
    Ok(())
}

fn csv_states(cfg: &Config, vars: &[MVar]) -> Vec<CsvState> {
    let Some(base) = &cfg.savecsv else {
        return Vec::new();
    };
    let mut v: Vec<CsvVar> = vars
        .iter()
        .map(|m| CsvVar {
            name: m.name(),
            unit: m.unit().into(),
            ncomp: if is_triple(m) { 3 } else { 1 },
        })
        .collect();
    if cfg.elevation.is_some() {
        v.push(CsvVar {
            name: "Elevation".into(),
            unit: "m".into(),
            ncomp: 1,
        });
    }
    v.into_iter()
        .map(|var| CsvState {
            file: format!("{}_{}.csv", stem(base), var.name),
            var,
            text: String::new(),
        })
        .collect()
}

fn is_triple(m: &MVar) -> bool {
    matches!(m, MVar::Vel | MVar::Ace | MVar::Vor)
}

fn print_config(cfg: &Config, c: &RunConsts, log: &mut dyn Write) {
    say(
        log,
        &format!(
            "Config> Data:{}  Symmetry:No  Splitting:No",
            if c.data2d { "2D" } else { "3D" }
        ),
    );
    if cfg.elevation.is_some() {
        // What the real tool prints in elevation mode (fixture row 12).
        say(log, "Config> KcLimit:3  KcUseDummy:false");
    } else {
        say(
            log,
            &format!(
                "Config> KcLimit:{}  KcUseDummy:{}  KcDummy:{}",
                g(cfg.kc.limit),
                if cfg.kc.use_dummy { "True" } else { "False" },
                cf(cfg.kc.dummy, 6)
            ),
        );
    }
    let np = cfg.points.points.len();
    match cfg.points.grids.as_slice() {
        [gr] if gr.count.iter().product::<usize>() == np => {
            let t = |v: [f64; 3]| format!("({},{},{})", g(v[0]), g(v[1]), g(v[2]));
            say(
                log,
                &format!(
                    "Config> Interpolation points:{np} ({},{},{})  pos0:{}  dp:{}",
                    gr.count[0],
                    gr.count[1],
                    gr.count[2],
                    t(gr.pos0),
                    t(gr.step)
                ),
            );
        }
        _ => say(log, &format!("Config> Interpolation points:{np}")),
    }
    if let Some(th) = cfg.elevation {
        say(
            log,
            &format!(
                "ConfigEta> Kernel sum threshold for Eta calculation is {}",
                g(th)
            ),
        );
        say(log, "ConfigEta> Vars:[eta]");
        say(log, "ConfigEta> Sort mode:Positions X-Y");
        say(log, "ConfigEta> Output mode:Time");
        let lines = eta_lines(cfg);
        let zero = lines.iter().filter(|l| l.idx.len() < 2).count();
        say(
            log,
            &format!("ConfigEta> Eta-lines:{} (zero-size:{zero})", lines.len()),
        );
    }
}

/// Per-particle values of one variable as channels (1 or 3).
fn channels(m: &MVar, part: &PartData, sel: &[usize], d: &Derived) -> Vec<Vec<f64>> {
    let pick1 = |v: &[f32]| vec![sel.iter().map(|&i| f64::from(v[i])).collect::<Vec<_>>()];
    let pick3 = |v: &[[f32; 3]]| -> Vec<Vec<f64>> {
        (0..3)
            .map(|c| sel.iter().map(|&i| f64::from(v[i][c])).collect())
            .collect()
    };
    match m {
        MVar::Vel => pick3(part.f32x3("Vel")),
        MVar::Rhop => pick1(part.f32s("Rhop")),
        MVar::Press => pick1(&d.press),
        MVar::Mass => pick1(&d.mass),
        MVar::Vol => vec![sel.iter().map(|&i| d.vol[i]).collect()],
        MVar::Ace | MVar::Vor => {
            let f = d.forces.as_ref();
            let v = f.map(|f| if *m == MVar::Ace { &f.ace } else { &f.vor });
            // Forces are computed for `sel` in order.
            (0..3)
                .map(|c| {
                    (0..sel.len())
                        .map(|k| v.and_then(|v| v.get(k)).map_or(0.0, |x| f64::from(x[c])))
                        .collect()
                })
                .collect()
        }
        MVar::Kcorr => vec![vec![1.0; sel.len()]],
        MVar::User(n) => match part.array(n) {
            Some(a) if a.is_triple() => (0..3)
                .map(|c| sel.iter().map(|&i| a.get_f64(i)[c]).collect())
                .collect(),
            Some(a) => vec![sel.iter().map(|&i| a.get_f64(i)[0]).collect()],
            None => vec![vec![0.0; sel.len()]],
        },
    }
}

/// Per-particle values derived once per PART.
struct Derived {
    press: Vec<f32>,
    mass: Vec<f32>,
    vol: Vec<f64>,
    forces: Option<super::forces::Forces>,
}

#[allow(clippy::too_many_arguments)]
fn process_part(
    cfg: &Config,
    vars: &[MVar],
    lines: &[EtaLine],
    part: &PartData,
    consts: &RunConsts,
    head: &RunHead,
    num: u32,
    csvs: &mut [CsvState],
    log: &mut dyn Write,
) -> PostResult<()> {
    let ctx = PartCtx::new(part, consts, head, [0.0; 3]);
    let input = FilterInput {
        idp: part.idp(),
        types: &ctx.types,
        mks: &ctx.mks,
        pos: &ctx.pos,
        vel: part.f32x3("Vel"),
    };
    let sel = cfg.filters.select(&input);
    let press = derived::press(part, consts);
    let mass = derived::mass(part, consts, &ctx.types);
    let rhop = part.f32s("Rhop");
    let vol: Vec<f64> = (0..part.np())
        .map(|i| f64::from(mass[i]) / f64::from(rhop[i]))
        .collect();
    let forces = vars
        .iter()
        .any(|v| matches!(v, MVar::Ace | MVar::Vor))
        .then(|| super::forces::compute(&ctx, &sel));
    let d = Derived {
        press,
        mass,
        vol,
        forces,
    };
    let pos: Vec<[f64; 3]> = {
        let all = part.pos_f64();
        sel.iter().map(|&i| all[i]).collect()
    };
    let svol: Vec<f64> = sel.iter().map(|&i| d.vol[i]).collect();
    let kernel = Kernel::new(consts.h, consts.data2d);
    let radius = match cfg.distinter {
        DistInter::Default => kernel.radius(),
        DistInter::Times2h(c) => c * kernel.radius(),
        DistInter::Abs(r) => r,
    };
    let grid = CellGrid::new(&pos, radius.max(kernel.radius()), consts.data2d);
    // In 2-D data y plays no role in distances (CellGrid ignores it).
    let pts = &cfg.points.points;
    let chans: Vec<Vec<Vec<f64>>> = vars.iter().map(|m| channels(m, part, &sel, &d)).collect();
    let flat: Vec<Vec<f64>> = chans.iter().flatten().cloned().collect();
    // The eta search only uses the kernel sums; other variables keep the kernel-correction rule.
    let (kcs, vals) = interp::interpolate(&grid, &kernel, &svol, &flat, pts, cfg.kc);
    // Results per variable, as float, point-major with interleaved components.
    let mut results: Vec<Vec<f32>> = Vec::new();
    let mut ch = 0;
    for (m, c) in vars.iter().zip(&chans) {
        let n = c.len();
        let mut r = Vec::with_capacity(pts.len() * n);
        for p in 0..pts.len() {
            for k in 0..n {
                r.push(if *m == MVar::Kcorr {
                    kcs[p] as f32
                } else {
                    vals[ch + k][p] as f32
                });
            }
        }
        ch += n;
        results.push(r);
    }
    if let Some(th) = cfg.elevation {
        let eta: Vec<f32> = lines
            .iter()
            .map(|l| {
                let z: Vec<f64> = l.idx.iter().map(|&i| pts[i][2]).collect();
                let k: Vec<f64> = l.idx.iter().map(|&i| kcs[i]).collect();
                if cfg.elevation_wetted {
                    interp::wetted_height(&z, &k, th) as f32
                } else {
                    interp::elevation(&z, &k, th) as f32
                }
            })
            .collect();
        let epts: Vec<[f64; 3]> = lines
            .iter()
            .zip(&eta)
            .map(|(l, e)| {
                let p = pts[l.idx[0]];
                [p[0], p[1], f64::from(*e)]
            })
            .collect();
        if let Some(st) = csvs.iter_mut().find(|s| s.var.name == "Elevation") {
            if st.text.is_empty() {
                st.text = out::csv_header(&st.var, &epts, cfg.sep, cfg.csv_nopos);
            }
            st.text
                .push_str(&out::csv_line(num, part.time, &eta, cfg.sep));
        }
        if let Some(base) = &cfg.savevtk {
            let fp: Vec<[f32; 3]> = epts.iter().map(|p| p.map(|x| x as f32)).collect();
            let a = ArrayData::F32(eta.clone());
            let f = [VtkField {
                name: "Elevation",
                data: &a,
            }];
            let file = part_file(base, Some(num), "vtk");
            let bytes = vtk_legacy::encode(&fp, &f).map_err(|e| PostError::new(e.to_string()))?;
            write_file(&file, &bytes, cfg.createdirs)?;
            say(log, &format!("SaveVTK> {file}"));
        }
    }
    for (m, r) in vars.iter().zip(&results) {
        if let Some(st) = csvs.iter_mut().find(|s| s.var.name == m.name()) {
            if st.text.is_empty() {
                st.text = out::csv_header(&st.var, pts, cfg.sep, cfg.csv_nopos);
            }
            st.text.push_str(&out::csv_line(num, part.time, r, cfg.sep));
        }
    }
    if cfg.elevation.is_none() {
        if let Some(base) = &cfg.savevtk {
            let fp: Vec<[f32; 3]> = pts.iter().map(|p| p.map(|x| x as f32)).collect();
            let arrays: Vec<(String, ArrayData)> = vars
                .iter()
                .zip(&results)
                .map(|(m, r)| {
                    let a = if is_triple(m) {
                        ArrayData::F32x3(r.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect())
                    } else {
                        ArrayData::F32(r.clone())
                    };
                    (m.name(), a)
                })
                .collect();
            let f: Vec<VtkField<'_>> = arrays
                .iter()
                .map(|(n, d)| VtkField { name: n, data: d })
                .collect();
            let file = part_file(base, Some(num), "vtk");
            let bytes = vtk_legacy::encode(&fp, &f).map_err(|e| PostError::new(e.to_string()))?;
            write_file(&file, &bytes, cfg.createdirs)?;
            say(log, &format!("SaveVTK> {file}"));
        }
    }
    for st in csvs.iter() {
        write_file(&st.file, st.text.as_bytes(), cfg.createdirs)?;
    }
    Ok(())
}
