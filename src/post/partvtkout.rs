//! `isph partvtkout`: DualSPHysics's PartVTKOut v5.4 — writes the particles excluded during a
//! run (PartOut_%03u.obi4, formats.md §3.6) as one VTK per PART and a summary CSV.
//!
//! Established by the fixture (row 10): with no excluded particle the tool writes
//! `base_0000.vtk` holding one dummy point and no point data, and a resume file with one zero
//! line for PART 0. With excluded particles each PART's file holds every particle excluded up to
//! that PART (only the new ones with `-onlynew`), with Idp, Vel, Rhop and Motive.

use super::cfmt;
use super::data::ArrayData;
use super::error::{PostError, PostResult};
use super::output::{part_file, with_ext, write_file};
use super::source::join;
use super::vtk_legacy::{self, VtkField};
use crate::cli::args::{self, Token};
use crate::io::jbd::{ArrayData as JArray, Item, JbdFile};
use std::io::Write;
use std::path::Path;

/// Particles excluded in one PART.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct OutPart {
    /// PART number.
    pub cpart: u32,
    /// Physical time.
    pub time: f64,
    /// Idp.
    pub idp: Vec<u32>,
    /// Position (float).
    pub pos: Vec<[f32; 3]>,
    /// Velocity.
    pub vel: Vec<[f32; 3]>,
    /// Density.
    pub rhop: Vec<f32>,
    /// Reason: 1 position, 2 density, 3 movement.
    pub motive: Vec<u8>,
}

#[derive(Debug, Default)]
struct Config {
    dirdata: String,
    first: Option<u32>,
    last: Option<u32>,
    savevtk: Option<String>,
    resume: Option<String>,
    onlynew: bool,
    createdirs: bool,
}

const WITH_VALUE: &[&str] = &["dirdata", "filexml", "savevtk", "savecsv", "saveresume"];

fn parse(argv: &[String]) -> PostResult<Config> {
    let toks = args::parse(argv, WITH_VALUE).map_err(|e| PostError::new(e.message))?;
    let mut c = Config {
        createdirs: true,
        ..Config::default()
    };
    for t in toks {
        let o = match t {
            Token::Opt(o) => o,
            Token::Positional(p) => {
                return Err(PostError::new(format!(
                    "Parameter \"{p}\" unrecognised or invalid."
                )))
            }
        };
        let bad = || PostError::new(format!("Parameter \"{}\" unrecognised or invalid.", o.text));
        let num = |i: usize| {
            o.arg(i)
                .and_then(|s| s.trim().parse::<u32>().ok())
                .ok_or_else(bad)
        };
        match o.key.as_str() {
            "dirdata" => c.dirdata = o.value.clone().unwrap_or_default(),
            "first" => c.first = Some(num(0)?),
            "last" => c.last = Some(num(0)?),
            "savevtk" => c.savevtk = o.value.clone(),
            "saveresume" => c.resume = o.value.clone(),
            "onlynew" => c.onlynew = o.bool_value().map_err(|e| PostError::new(e.message))?,
            "createdirs" => c.createdirs = o.bool_value().map_err(|e| PostError::new(e.message))?,
            "filexml" | "csvsep" => {}
            "savecsv" => {
                return Err(PostError::new(
                    "-savecsv is not supported by isph partvtkout yet.",
                ))
            }
            _ => return Err(bad()),
        }
    }
    Ok(c)
}

/// Reads every `PartOut_%03u.obi4` of `dir` (consecutive block numbers from 000).
pub fn load_out_parts(dir: &str, log: &mut dyn Write) -> PostResult<Vec<OutPart>> {
    let mut parts = Vec::new();
    let first = join(dir, "PartOut_000.obi4");
    if !Path::new(&first).is_file() {
        return Err(PostError::file(
            "File with excluded particles was not found.",
            first,
        ));
    }
    for block in 0u32.. {
        let path = join(dir, &format!("PartOut_{block:03}.obi4"));
        if !Path::new(&path).is_file() {
            break;
        }
        let _ = writeln!(log, "Load {path}");
        let f = JbdFile::read(Path::new(&path), Some("JPartOutBi4"))
            .map_err(|_| PostError::file("File with excluded particles is invalid.", &path))?;
        for it in f.appended.iter().filter(|i| i.name.starts_with("PART_")) {
            parts
                .push(out_part(it).ok_or_else(|| PostError::file("PART data is invalid.", &path))?);
        }
    }
    Ok(parts)
}

fn out_part(it: &Item) -> Option<OutPart> {
    let pos = match it
        .array("Pos")
        .or_else(|| it.array("Posd"))
        .map(|a| &a.data)
    {
        Some(JArray::Float3(v)) => v.clone(),
        Some(JArray::Double3(v)) => v.iter().map(|p| p.map(|x| x as f32)).collect(),
        _ => return None,
    };
    let p = OutPart {
        cpart: it.value_u32("Cpart")?,
        time: it.value_f64("TimeStep").unwrap_or(0.0),
        idp: it.array_u32("Idp")?.to_vec(),
        pos,
        vel: it.array_f32x3("Vel")?.to_vec(),
        rhop: it.array_f32("Rhop")?.to_vec(),
        motive: it
            .array_u8("Motive")
            .map(<[u8]>::to_vec)
            .unwrap_or_default(),
    };
    let n = p.idp.len();
    (p.pos.len() == n && p.vel.len() == n && p.rhop.len() == n).then_some(p)
}

/// Runs PartVTKOut with `args` (without program name).
pub fn run(argv: &[String], log: &mut dyn Write) -> PostResult<()> {
    let cfg = parse(argv)?;
    let parts = load_out_parts(&cfg.dirdata, log)?;
    let total: usize = parts.iter().map(|p| p.idp.len()).sum();
    let _ = writeln!(log, "  Particles loaded: {total}/{total}");
    let last_out = parts.iter().map(|p| p.cpart).max().unwrap_or(0);
    let _ = writeln!(log, "  Last PART with excluded particles: {last_out}\n");
    let first = cfg.first.unwrap_or(0);
    let last = cfg.last.unwrap_or(last_out);
    if let Some(base) = &cfg.savevtk {
        for p in first..=last {
            let sel: Vec<&OutPart> = parts
                .iter()
                .filter(|o| {
                    if cfg.onlynew {
                        o.cpart == p
                    } else {
                        o.cpart <= p
                    }
                })
                .collect();
            let bytes = vtk_of(&sel).map_err(|e| PostError::new(e.to_string()))?;
            let file = part_file(base, Some(p), "vtk");
            write_file(&file, &bytes, cfg.createdirs)?;
            let np: usize = sel.iter().map(|o| o.idp.len()).sum();
            let _ = writeln!(log, "SaveVTK> {file}  np:{np}\n");
        }
    }
    if let Some(base) = &cfg.resume {
        let file = with_ext(base, "csv");
        write_file(&file, resume_csv(&parts).as_bytes(), cfg.createdirs)?;
        let _ = writeln!(log, "SaveResume> {file}\n");
    }
    Ok(())
}

fn vtk_of(sel: &[&OutPart]) -> Result<Vec<u8>, vtk_legacy::VtkError> {
    let pos: Vec<[f32; 3]> = sel.iter().flat_map(|o| o.pos.iter().copied()).collect();
    if pos.is_empty() {
        return vtk_legacy::encode(&[[0.0; 3]], &[]);
    }
    let idp = ArrayData::U32(sel.iter().flat_map(|o| o.idp.iter().copied()).collect());
    let vel = ArrayData::F32x3(sel.iter().flat_map(|o| o.vel.iter().copied()).collect());
    let rhop = ArrayData::F32(sel.iter().flat_map(|o| o.rhop.iter().copied()).collect());
    let mot: Vec<u8> = sel
        .iter()
        .flat_map(|o| (0..o.idp.len()).map(|i| o.motive.get(i).copied().unwrap_or(0)))
        .collect();
    let mot = ArrayData::U8(mot);
    let f = [
        VtkField {
            name: "Idp",
            data: &idp,
        },
        VtkField {
            name: "Vel",
            data: &vel,
        },
        VtkField {
            name: "Rhop",
            data: &rhop,
        },
        VtkField {
            name: "Motive",
            data: &mot,
        },
    ];
    vtk_legacy::encode(&pos, &f)
}

/// The `-SaveResume` CSV: one line per PART with excluded particles and their reasons (a zero
/// line for PART 0 when nothing was excluded).
pub fn resume_csv(parts: &[OutPart]) -> String {
    let mut s = String::from("Part;TimeStep [s];Nout;Nout_Pos;Nout_Rhop;Nout_Vel;Nout_Unknown\n");
    if parts.is_empty() {
        s.push_str("0;0.000000;0;0;0;0;0\n");
    }
    for p in parts {
        let c = |m: u8| p.motive.iter().filter(|&&x| x == m).count();
        let unknown = p.idp.len() - c(1) - c(2) - c(3);
        s.push_str(&format!(
            "{};{};{};{};{};{};{}\n",
            p.cpart,
            cfmt::f(p.time, 6),
            p.idp.len(),
            c(1),
            c(2),
            c(3),
            unknown
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_resume() {
        assert_eq!(resume_csv(&[]), "Part;TimeStep [s];Nout;Nout_Pos;Nout_Rhop;Nout_Vel;Nout_Unknown\n0;0.000000;0;0;0;0;0\n");
    }

    #[test]
    fn empty_vtk_is_one_point_without_data() {
        let b = vtk_of(&[]).unwrap();
        assert_eq!(b.len(), 112);
    }
}
