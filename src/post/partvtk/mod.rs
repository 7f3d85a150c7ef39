//! `isph partvtk`: DualSPHysics's PartVTK v5.4 — converts Part files to VTK/CSV/ASCII and
//! energy tables with the same file names, bytes, messages and exit codes as the real tool.
//!
//! Flow: read the options (outputs capture the filters before them), read Part_Head, read the
//! first PART (it defines the valid variables), find the last PART, then for each PART and each
//! output select particles, build the arrays and write the file.

pub mod config;
pub mod fields;

use super::data::{ArrayData, PartData, RunConsts};
use super::error::{PostError, PostResult};
use super::filters::FilterInput;
use super::output::{part_file, stem, with_ext, write_file};
use super::source::{self, RunHead};
use super::text_out::{self, Column, Counts};
use super::vars::VarSelection;
use super::vtk_legacy::{self, VtkField};
use config::{Config, Group, OutKind};
use fields::PartCtx;
use std::io::Write;
use std::path::Path;

/// Runs PartVTK with `args` (without program name); log lines go to `log`.
pub fn run(args: &[String], log: &mut dyn Write) -> PostResult<()> {
    let cfg = config::parse(args)?;
    run_config(&cfg, log)
}

/// Per-output state kept across PARTs (stats and energy files grow one line per PART).
struct GroupState {
    vars: VarSelection,
    text: String,
}

fn say(log: &mut dyn Write, s: &str) {
    let _ = writeln!(log, "{s}");
}

/// Runs a parsed configuration.
pub fn run_config(cfg: &Config, log: &mut dyn Write) -> PostResult<()> {
    for w in &cfg.warnings {
        say(log, w);
    }
    if let Some(file) = &cfg.filedata {
        return run_filedata(cfg, file, log);
    }
    let dir = cfg.dirdata.clone().unwrap_or_default();
    let head_path = source::join(&dir, "Part_Head.ibi4");
    say(log, &format!("LoadData> {head_path}"));
    let head = source::load_head(&dir)?;
    let first = cfg.first.unwrap_or(0);
    let first_path = source::part_path(&dir, first);
    say(log, &format!("LoadData> {first_path}"));
    if !Path::new(&first_path).is_file() {
        return Err(PostError::file("First file PART is not found.", first_path));
    }
    let mut consts = head.consts.clone();
    apply_overrides(cfg, &mut consts);
    let first_part =
        source::load_part(&first_path, Some(&format!("PART_{first:04}")), &mut consts)?;
    let mut states = init_states(cfg, &first_part)?;
    let last = match cfg.last {
        Some(l) => l,
        None => {
            let mut l = first;
            while l < u32::MAX && Path::new(&source::part_path(&dir, l + 1)).is_file() {
                l += 1;
            }
            say(log, &format!("Automatic last PART selection: {l}"));
            l
        }
    };
    let mut cached = Some(first_part);
    for p in first..=last {
        let path = source::part_path(&dir, p);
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
        process_part(cfg, &part, &consts, &head, Some(p), &mut states, log)?;
    }
    Ok(())
}

/// `-filedata X.bi4`: one file, no Part_Head (mk data would come from `X.xml`).
fn run_filedata(cfg: &Config, file: &str, log: &mut dyn Write) -> PostResult<()> {
    say(log, &format!("LoadData> {file}"));
    if !Path::new(file).is_file() {
        return Err(PostError::file("File PART is not found.", file));
    }
    let head = RunHead::default();
    let mut consts = head.consts.clone();
    apply_overrides(cfg, &mut consts);
    let part = source::load_part(file, Some("PART_0000"), &mut consts)?;
    let mut states = init_states(cfg, &part)?;
    process_part(cfg, &part, &consts, &head, None, &mut states, log)
}

fn apply_overrides(cfg: &Config, consts: &mut RunConsts) {
    if let Some(g) = cfg.gravity {
        consts.gravity = g;
    }
}

fn init_states(cfg: &Config, first: &PartData) -> PostResult<Vec<GroupState>> {
    cfg.groups
        .iter()
        .map(|g| {
            let mut vars = VarSelection::default_for(first);
            for list in &g.vars {
                vars.apply(list, first).map_err(PostError::new)?;
            }
            Ok(GroupState {
                vars,
                text: String::new(),
            })
        })
        .collect()
}

fn process_part(
    cfg: &Config,
    part: &PartData,
    consts: &RunConsts,
    head: &RunHead,
    num: Option<u32>,
    states: &mut [GroupState],
    log: &mut dyn Write,
) -> PostResult<()> {
    let ctx = PartCtx::new(part, consts, head, cfg.enpotzero);
    let vel = part.f32x3("Vel");
    let input = FilterInput {
        idp: part.idp(),
        types: &ctx.types,
        mks: &ctx.mks,
        pos: &ctx.pos,
        vel,
    };
    for (g, st) in cfg.groups.iter().zip(states.iter_mut()) {
        let idx = g.filters.select(&input);
        write_group(cfg, g, st, &ctx, &idx, num, log)?;
    }
    Ok(())
}

fn write_group(
    cfg: &Config,
    g: &Group,
    st: &mut GroupState,
    ctx: &PartCtx<'_>,
    idx: &[usize],
    num: Option<u32>,
    log: &mut dyn Write,
) -> PostResult<()> {
    let part = ctx.part;
    let outs = st.vars.outputs();
    let np = idx.len();
    match g.kind {
        OutKind::Vtk | OutKind::Vtp => {
            let arrays = fields::build(ctx, idx, &outs);
            let pts: Vec<[f32; 3]> = idx.iter().map(|&i| ctx.pos[i]).collect();
            let fl: Vec<VtkField<'_>> = arrays
                .iter()
                .map(|(n, d)| VtkField { name: n, data: d })
                .collect();
            let (ext, bytes) = if g.kind == OutKind::Vtk {
                (
                    "vtk",
                    vtk_legacy::encode(&pts, &fl).map_err(|e| PostError::new(e.to_string()))?,
                )
            } else {
                (
                    "vtp",
                    super::vtp::encode(&pts, &fl).map_err(|e| PostError::new(e.to_string()))?,
                )
            };
            let file = part_file(&g.base, num, ext);
            write_file(&file, &bytes, cfg.createdirs)?;
            say(log, &format!("SaveVTK> {file}  np:{np}"));
        }
        OutKind::Csv | OutKind::Ascii | OutKind::Stats => {
            let arrays = fields::build(ctx, idx, &outs);
            let pos = pos_array(part, idx);
            let mut cols = vec![Column {
                name: "Pos",
                data: &pos,
            }];
            cols.extend(arrays.iter().map(|(n, d)| Column { name: n, data: d }));
            let types: Vec<u8> = idx.iter().map(|&i| ctx.types[i]).collect();
            let counts = Counts::from_types(&types);
            if g.kind == OutKind::Ascii {
                let file = part_file(&g.base, num, "asc");
                write_file(
                    &file,
                    text_out::part_ascii(&cols).as_bytes(),
                    cfg.createdirs,
                )?;
                say(log, &format!("SaveASCII> {file}  np:{np}"));
                return Ok(());
            }
            if g.kind == OutKind::Csv {
                let file = part_file(&g.base, num, "csv");
                write_file(
                    &file,
                    text_out::part_csv(part.time, &counts, &cols).as_bytes(),
                    cfg.createdirs,
                )?;
                say(log, &format!("SaveCSV> {file}  np:{np}"));
            }
            if st.text.is_empty() {
                st.text = text_out::stats_header(part.time, &counts, &cols);
            }
            st.text
                .push_str(&text_out::stats_line(num.unwrap_or(0), part.time, &cols));
            let file = if g.kind == OutKind::Csv {
                format!("{}_stats.csv", stem(&g.base))
            } else {
                with_ext(&g.base, "csv")
            };
            write_file(&file, st.text.as_bytes(), cfg.createdirs)?;
        }
        OutKind::Energy => {
            let fluid: Vec<usize> = idx.iter().copied().filter(|&i| ctx.types[i] == 3).collect();
            let mass = fields::mass_list(ctx, &fluid);
            let e = fields::energy_list(ctx, &fluid, &mass);
            let mut sums = [0.0f64; 4];
            for x in &e {
                sums[0] += f64::from(x.kin);
                sums[1] += f64::from(x.pot);
                sums[2] += f64::from(x.int);
                sums[3] += f64::from(x.tot);
            }
            if st.text.is_empty() {
                st.text = text_out::energy_header(cfg.enpotzero);
            }
            st.text.push_str(&text_out::energy_line(
                num.unwrap_or(0),
                part.time,
                fluid.len(),
                sums,
            ));
            let file = with_ext(&g.base, "csv");
            write_file(&file, st.text.as_bytes(), cfg.createdirs)?;
        }
    }
    Ok(())
}

/// Positions of the selection with the file's precision (Posd stays double in text outputs).
fn pos_array(part: &PartData, idx: &[usize]) -> ArrayData {
    match part.array("Pos").or_else(|| part.array("Posd")) {
        Some(a) => a.select(idx),
        None => ArrayData::F32x3(Vec::new()),
    }
}
