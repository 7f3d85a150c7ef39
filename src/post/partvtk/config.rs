//! PartVTK's command line (formats.md §4.4) turned into a run configuration. Options are read in
//! order: every output option captures the filters and `-vars` lists given before it.

use crate::cli::args::{self, Token};
use crate::post::error::{PostError, PostResult};
use crate::post::filters::Filters;

/// Options that take the next argument as their value.
pub const WITH_VALUE: &[&str] = &[
    "dirdata",
    "filedata",
    "filexml",
    "savevtk",
    "savevtp",
    "savecsv",
    "saveascii",
    "saveenergy",
    "savestatscsv",
    "onlyposfile",
];

/// Kind of output.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutKind {
    /// Legacy binary VTK (`-savevtk`).
    Vtk,
    /// XML PolyData for ParaView (`-savevtp`, an isph extension).
    Vtp,
    /// CSV per PART plus statistics (`-savecsv`).
    Csv,
    /// ASCII columns (`-saveascii`).
    Ascii,
    /// One CSV line of energies per PART (`-saveenergy`).
    Energy,
    /// Statistics only (`-savestatscsv`).
    Stats,
}

/// One output with the filters and variable lists that apply to it.
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    /// Kind of output.
    pub kind: OutKind,
    /// Output base path as given.
    pub base: String,
    /// Particle filters.
    pub filters: Filters,
    /// `-vars:` lists in order, resolved once the first PART is known.
    pub vars: Vec<String>,
}

/// Everything PartVTK needs to run.
#[derive(Debug, Clone, PartialEq)]
pub struct Config {
    /// `-dirdata` (default: current folder).
    pub dirdata: Option<String>,
    /// `-filedata` (one file, no Part_Head needed).
    pub filedata: Option<String>,
    /// `-first:` (default 0).
    pub first: Option<u32>,
    /// `-last:` (default: last consecutive file).
    pub last: Option<u32>,
    /// Outputs in command-line order.
    pub groups: Vec<Group>,
    /// `-createdirs:` (default 1).
    pub createdirs: bool,
    /// `-enpotzero:x:y:z` reference position of the potential energy.
    pub enpotzero: [f64; 3],
    /// `-gravity:x:y:z` overriding Part_Head's.
    pub gravity: Option<[f32; 3]>,
    /// Warnings to print before running.
    pub warnings: Vec<String>,
}

fn bad_option(text: &str) -> PostError {
    PostError::new(format!("Parameter \"{text}\" unrecognised or invalid."))
}

fn parse_num<T: std::str::FromStr>(o: &args::Opt, i: usize) -> PostResult<T> {
    o.arg(i)
        .and_then(|s| s.trim().parse().ok())
        .ok_or_else(|| bad_option(&o.text))
}

fn parse_f64s(o: &args::Opt) -> PostResult<Vec<f64>> {
    // `-enpotzero:x,y,z` (help text) and `-enpotzero:x:y:z` are both accepted.
    let joined = o.joined_args().replace(',', ":");
    joined
        .split(':')
        .map(|s| s.trim().parse().map_err(|_| bad_option(&o.text)))
        .collect()
}

/// Parses PartVTK's arguments (without the program name).
pub fn parse(argv: &[String]) -> PostResult<Config> {
    let toks = args::parse(argv, WITH_VALUE).map_err(|e| PostError::new(e.message))?;
    let mut cfg = Config {
        dirdata: None,
        filedata: None,
        first: None,
        last: None,
        groups: Vec::new(),
        createdirs: true,
        enpotzero: [0.0; 3],
        gravity: None,
        warnings: Vec::new(),
    };
    let mut filters = Filters::default();
    let mut vars: Vec<String> = Vec::new();
    for t in toks {
        let o = match t {
            Token::Opt(o) => o,
            Token::Positional(p) => return Err(bad_option(&p)),
        };
        let val = || o.value.clone().unwrap_or_default();
        let out = |kind| Group {
            kind,
            base: val(),
            filters: filters.clone(),
            vars: vars.clone(),
        };
        let ferr = |m: String| PostError::new(m);
        match o.key.as_str() {
            "dirdata" => cfg.dirdata = Some(val()),
            "filedata" => cfg.filedata = Some(val()),
            "filexml" => cfg
                .warnings
                .push("*** WARNING: -filexml option is ignored by current PartVTK tool.".into()),
            "first" => cfg.first = Some(parse_num(&o, 0)?),
            "last" => cfg.last = Some(parse_num(&o, 0)?),
            "savevtk" => cfg.groups.push(out(OutKind::Vtk)),
            "savevtp" => cfg.groups.push(out(OutKind::Vtp)),
            "savecsv" => cfg.groups.push(out(OutKind::Csv)),
            "saveascii" => cfg.groups.push(out(OutKind::Ascii)),
            "saveenergy" => cfg.groups.push(out(OutKind::Energy)),
            "savestatscsv" => cfg.groups.push(out(OutKind::Stats)),
            "onlytype" => filters.set_types(&o.joined_args()).map_err(ferr)?,
            "onlyid" => filters.set_ids(&o.joined_args()).map_err(ferr)?,
            "onlymk" => filters.set_mks(&o.joined_args()).map_err(ferr)?,
            "onlypos" => filters.set_pos(&o.args).map_err(ferr)?,
            "onlyvel" => filters.set_vel(&o.args).map_err(ferr)?,
            "vars" => vars.push(o.joined_args()),
            "createdirs" => {
                cfg.createdirs = o.bool_value().map_err(|e| PostError::new(e.message))?
            }
            "enpotzero" => {
                let v = parse_f64s(&o)?;
                cfg.enpotzero =
                    <[f64; 3]>::try_from(v.as_slice()).map_err(|_| bad_option(&o.text))?;
            }
            "gravity" => {
                let v = parse_f64s(&o)?;
                let g = <[f64; 3]>::try_from(v.as_slice()).map_err(|_| bad_option(&o.text))?;
                cfg.gravity = Some(g.map(|x| x as f32));
            }
            // Accepted for compatibility; they do not change the output of this implementation.
            "threads" | "csvsep" | "continue" | "symparts" | "viscoauto" | "viscoart"
            | "viscolam" | "distinter" | "distinter_2h" => {}
            _ => return Err(bad_option(&o.text)),
        }
    }
    Ok(cfg)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(v: &[&str]) -> Vec<String> {
        v.iter().map(|x| x.to_string()).collect()
    }

    #[test]
    fn groups_capture_earlier_filters() {
        let c = parse(&s(&[
            "-dirdata",
            "d",
            "-first:5",
            "-onlytype:-all,+fluid",
            "-savevtk",
            "a",
            "-vars:+mk",
            "-savecsv",
            "b",
        ]))
        .unwrap();
        assert_eq!(c.first, Some(5));
        assert_eq!(c.groups.len(), 2);
        assert!(c.groups[0].vars.is_empty());
        assert_eq!(c.groups[1].vars, vec!["+mk"]);
        assert_eq!(c.groups[1].filters.types, 0b1000);
    }

    #[test]
    fn unknown_option_fails() {
        assert!(parse(&s(&["-nosuch"])).is_err());
    }
}
