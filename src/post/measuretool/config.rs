//! MeasureTool's command line (formats.md §4.6) turned into a run configuration.

use super::interp::KcRule;
use super::points::{self, PointSet};
use crate::cli::args::{self, Token};
use crate::post::error::{PostError, PostResult};
use crate::post::filters::Filters;

/// Options that take the next argument as their value.
const WITH_VALUE: &[&str] = &[
    "dirdata",
    "filedata",
    "filexml",
    "points",
    "savevtk",
    "savecsv",
    "saveascii",
    "onlyposfile",
];

/// Everything MeasureTool needs to run.
#[derive(Debug, Clone, PartialEq)]
pub struct Config {
    /// `-dirdata` (default: current folder).
    pub dirdata: String,
    /// `-first:` (default 0).
    pub first: u32,
    /// `-last:` (default: last consecutive file).
    pub last: Option<u32>,
    /// Particles that take part in the interpolation.
    pub filters: Filters,
    /// Interpolation points.
    pub points: PointSet,
    /// `-vars:` lists in order.
    pub vars: Vec<String>,
    /// `-elevation[:threshold]`.
    pub elevation: Option<f64>,
    /// `-isph_wetted` (ours, not MeasureTool's): the elevation as the wetted length of the line
    /// above its lowest point ([`super::interp::wetted_height`]) instead of the highest crossing.
    pub elevation_wetted: bool,
    /// Kernel-correction rule.
    pub kc: KcRule,
    /// `-savevtk` base.
    pub savevtk: Option<String>,
    /// `-savecsv` base.
    pub savecsv: Option<String>,
    /// `-savecsvnopos:1` leaves the position lines out.
    pub csv_nopos: bool,
    /// CSV separator (`-csvsep:1` = `,`).
    pub sep: char,
    /// `-createdirs:` (default 1).
    pub createdirs: bool,
    /// `-distinter_2h:c` / `-distinter:d` interaction distance (default 2h).
    pub distinter: DistInter,
}

/// Interaction distance of the interpolation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DistInter {
    /// Kernel support (2h).
    Default,
    /// `c · 2h`.
    Times2h(f64),
    /// Absolute distance.
    Abs(f64),
}

fn bad_option(text: &str) -> PostError {
    PostError::new(format!("Parameter \"{text}\" unrecognised or invalid."))
}

fn num<T: std::str::FromStr>(o: &args::Opt, i: usize) -> PostResult<T> {
    o.arg(i)
        .and_then(|s| s.trim().parse().ok())
        .ok_or_else(|| bad_option(&o.text))
}

/// Parses MeasureTool's arguments (without the program name).
pub fn parse(argv: &[String]) -> PostResult<Config> {
    let toks = args::parse(argv, WITH_VALUE).map_err(|e| PostError::new(e.message))?;
    let mut c = Config {
        dirdata: String::new(),
        first: 0,
        last: None,
        filters: Filters::default(),
        points: PointSet::default(),
        vars: Vec::new(),
        elevation: None,
        elevation_wetted: false,
        kc: KcRule::default(),
        savevtk: None,
        savecsv: None,
        csv_nopos: false,
        sep: ';',
        createdirs: true,
        distinter: DistInter::Default,
    };
    for t in toks {
        let o = match t {
            Token::Opt(o) => o,
            Token::Positional(p) => return Err(bad_option(&p)),
        };
        let val = || o.value.clone().unwrap_or_default();
        let ferr = |m: String| PostError::new(m);
        let boolv = |o: &args::Opt| o.bool_value().map_err(|e| PostError::new(e.message));
        match o.key.as_str() {
            "dirdata" => c.dirdata = val(),
            "filedata" => {
                return Err(PostError::new(
                    "The option -filedata is not supported by isph measuretool; use -dirdata.",
                ))
            }
            "first" => c.first = num(&o, 0)?,
            "last" => c.last = Some(num(&o, 0)?),
            "pointsdef" => points::parse_def(&o.joined_args(), &mut c.points).map_err(ferr)?,
            "points" => {
                let f = val();
                let text = std::fs::read_to_string(&f)
                    .map_err(|_| PostError::file("File of points not found.", &f))?;
                points::parse_file(&text, &f, &mut c.points).map_err(ferr)?;
            }
            "vars" => c.vars.push(o.joined_args()),
            "elevation" => {
                c.elevation = Some(match o.arg(0) {
                    Some(_) => num::<f64>(&o, 0)?,
                    None => 0.4,
                })
            }
            "isph_wetted" => c.elevation_wetted = true,
            "kclimit" => c.kc.limit = num(&o, 0)?,
            "kcdummy" => c.kc.dummy = num(&o, 0)?,
            "kcusedummy" => c.kc.use_dummy = boolv(&o)?,
            "distinter_2h" => c.distinter = DistInter::Times2h(num(&o, 0)?),
            "distinter" => c.distinter = DistInter::Abs(num(&o, 0)?),
            "savevtk" => c.savevtk = Some(val()),
            "savecsv" => c.savecsv = Some(val()),
            "savecsvnopos" => c.csv_nopos = boolv(&o)?,
            "csvsep" => c.sep = if boolv(&o)? { ',' } else { ';' },
            "createdirs" => c.createdirs = boolv(&o)?,
            "onlytype" => c.filters.set_types(&o.joined_args()).map_err(ferr)?,
            "onlyid" => c.filters.set_ids(&o.joined_args()).map_err(ferr)?,
            "onlymk" => c.filters.set_mks(&o.joined_args()).map_err(ferr)?,
            "onlypos" => c.filters.set_pos(&o.args).map_err(ferr)?,
            // Accepted for compatibility; they do not change this implementation's output.
            "filexml" | "threads" | "savecsvpart" | "elevationoutput" => {}
            _ => return Err(bad_option(&o.text)),
        }
    }
    if c.points.points.is_empty() {
        return Err(PostError::new("There are no points to interpolate."));
    }
    Ok(c)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(v: &[&str]) -> Vec<String> {
        v.iter().map(|x| x.to_string()).collect()
    }

    #[test]
    fn fixture_row_11() {
        let c = parse(&s(&[
            "-dirdata",
            "d",
            "-first:5",
            "-pointsdef:pt=0.2:0:0.2,pt=0.4:0:0.2",
            "-onlytype:-all,+fluid",
            "-vars:-all,vel,press",
            "-savevtk",
            "a",
            "-savecsv",
            "b",
        ]))
        .unwrap();
        assert_eq!(c.points.points.len(), 2);
        assert_eq!(c.filters.types, 0b1000);
        assert_eq!(c.vars, vec!["-all,vel,press"]);
        assert_eq!(c.savecsv.as_deref(), Some("b"));
    }

    #[test]
    fn bad_options_fail() {
        assert!(parse(&s(&["-pointsdef:pt=1:2"])).is_err());
        assert!(parse(&s(&["-dirdata", "d"])).is_err());
        assert!(parse(&s(&["-pointsdef:pt=1:2:3", "-kclimit:x"])).is_err());
    }
}
