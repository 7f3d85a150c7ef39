//! `isph gencase` / `GenCase_linux64`: GenCase's command line (formats.md §4.2) on top of
//! `gencase_compat`; writes `<out>.xml`, `<out>.bi4` and the log `<out>.out`, each atomically,
//! so a failed run leaves nothing half-written.

use std::path::{Path, PathBuf};

use gencase_compat::{BlockKind, GeneratedCase, Options};

use super::args::{self, Token};
use crate::io::{self, CaseBi4};

pub const APP_NAME: &str = concat!(
    "isph-gencase v",
    env!("CARGO_PKG_VERSION"),
    " (GenCase v5.4 compatible)"
);

const HELP: &str = "\
Usage: isph gencase <def> <out> [options]    (also: GenCase_linux64 ...)
  <def>   case definition without .xml (e.g. CaseDambreak_Def)
  <out>   output path without extension (e.g. CaseDambreak_out/CaseDambreak)
Options: -dp:<float> -save:<list> -threads:<n> -createdirs:<0/1> -crlf
";

pub fn main(argv: &[String]) -> i32 {
    match run(argv) {
        Ok(Some(msg)) => {
            print!("{msg}");
            0
        }
        Ok(None) => {
            print!("{HELP}");
            0
        }
        Err(msg) => {
            eprintln!("\n*** Exception: {msg}\n");
            eprintln!("Finished execution (code=1).");
            1
        }
    }
}

fn with_ext(p: &Path, ext: &str) -> PathBuf {
    let mut s = p.as_os_str().to_owned();
    s.push(".");
    s.push(ext);
    PathBuf::from(s)
}

fn run(argv: &[String]) -> Result<Option<String>, String> {
    let toks = args::parse(argv, &[]).map_err(|e| e.message)?;
    let mut pos = Vec::new();
    let mut opts = Options::default();
    let mut createdirs = true;
    for t in toks {
        match t {
            Token::Positional(p) => pos.push(p),
            Token::Opt(o) => match o.key.as_str() {
                "h" | "help" => return Ok(None),
                "dp" => {
                    let v: f64 = o
                        .arg(0)
                        .and_then(|s| s.parse().ok())
                        .filter(|v: &f64| *v > 0.0)
                        .ok_or_else(|| {
                            format!("Option '{}': a positive number was expected.", o.text)
                        })?;
                    opts.dp_override = Some(v);
                }
                "createdirs" => createdirs = o.bool_value().map_err(|e| e.message)?,
                "crlf" => opts.crlf = true,
                // Preview output and threading do not change the case.
                "save" | "threads" | "save3vtk" | "debug" | "clean" | "evars" => {}
                _ => return Err(format!("Parameter \"{}\" unrecognised or invalid.", o.text)),
            },
        }
    }
    let (def, out) = match pos.as_slice() {
        [] => return Ok(None),
        [d] => (PathBuf::from(format!("{d}_Def")), PathBuf::from(d)),
        [d, o] => (PathBuf::from(d), PathBuf::from(o)),
        _ => return Err(format!("Unexpected argument \"{}\".", pos[2])),
    };
    let def_xml = with_ext(&def, "xml");
    if !def_xml.exists() {
        return Err(format!("Cannot open the file '{}'.", def_xml.display()));
    }
    let name = out
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("Case")
        .to_string();
    opts.case_name = Some(name);
    let gc = gencase_compat::generate(&def_xml, &opts).map_err(|e| e.to_string())?;
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        if createdirs {
            std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        }
    }
    write_case(&gc, &out).map_err(|e| e.to_string())?;
    let log = gc.log_text();
    io::write_atomic(&with_ext(&out, "out"), log.as_bytes()).map_err(|e| e.to_string())?;
    Ok(Some(format!("{log}\nFinished execution (code=0).\n")))
}

/// Writes `<out>.xml` and `<out>.bi4` in GenCase's layout.
pub fn write_case(gc: &GeneratedCase, out: &Path) -> io::Result<()> {
    let c = &gc.constants;
    let mut h = CaseBi4::gencase_header(APP_NAME, &gc.name);
    h.data2d = gc.data2d;
    h.data2d_posy = Some(gc.data2d_posy);
    h.case_np = gc.np() as u64;
    h.case_nfixed = gc.count(BlockKind::Fixed) as u64;
    h.case_nmoving = gc.count(BlockKind::Moving) as u64;
    h.case_nfloat = gc.count(BlockKind::Floating) as u64;
    h.case_nfluid = gc.count(BlockKind::Fluid) as u64;
    h.case_pos_min = gc.case_pos_min;
    h.case_pos_max = gc.case_pos_max;
    h.dp = c.dp;
    h.h = c.h;
    h.b = c.b;
    h.rhop0 = c.rhop0;
    h.gamma = c.gamma;
    h.mass_bound = c.massbound;
    h.mass_fluid = c.massfluid;
    let bi4 = CaseBi4 {
        header: h,
        idp: (0..gc.np() as u32).collect(),
        pos: gc.pos.clone(),
        vel: gc.vel.clone(),
        rhop: gc.rhop.clone(),
        bound_nor: None,
    };
    io::write_atomic(&with_ext(out, "xml"), gc.case_xml.as_bytes())?;
    bi4.write(&with_ext(out, "bi4"))
}
