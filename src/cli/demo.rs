//! `isph demo` (and `isph` with no arguments): the embedded default job. CaseDambreakVal2D
//! (DualSPHysics's 2-D validation dam break) is generated at dp = 0.02, run in ISPH to t = 1 s,
//! converted to VTK, and its surge front is plotted against Koshizuka & Oka (1996).

use std::path::{Path, PathBuf};

use super::args::{self, Token};
use crate::post::front;
use crate::post::plot::{self, Series, Style};
use crate::run::{self, RunConfig};

static DEF_XML: &str = include_str!("../../examples_dsph/01_DamBreak/CaseDambreakVal2D_Def.xml");
static EXPERIMENT: &[u8] =
    include_bytes!("../../examples_dsph/01_DamBreak/EXP_X-DamTipPosition_Koshizuka&Oka1996.txt");

const HELP: &str = "\
Usage: isph demo [-dp:<dp>] [-tmax:<t>] [-dirout <dir>] [-quiet]
Runs the embedded CaseDambreakVal2D in ISPH (default dp 0.02, t = 1 s, dirout isph_demo) and
writes Part files, VTK of the fluid and front.png (surge front vs Koshizuka & Oka 1996).
";

pub fn main(argv: &[String]) -> i32 {
    match demo(argv) {
        Ok(true) => 0,
        Ok(false) => {
            print!("{HELP}");
            0
        }
        Err(e) => {
            eprintln!("*** Exception: {e}");
            1
        }
    }
}

fn demo(argv: &[String]) -> Result<bool, String> {
    let mut dp = 0.02;
    let mut tmax = 1.0;
    let mut dirout = PathBuf::from("isph_demo");
    let mut quiet = false;
    for t in args::parse(argv, &["dirout"]).map_err(|e| e.message)? {
        match t {
            Token::Opt(o) => match o.key.as_str() {
                "h" | "help" => return Ok(false),
                "dp" => dp = parse_num(&o.text, o.arg(0))?,
                "tmax" => tmax = parse_num(&o.text, o.arg(0))?,
                "dirout" => dirout = PathBuf::from(o.value.unwrap_or_default()),
                "quiet" => quiet = true,
                _ => return Err(format!("Parameter \"{}\" unrecognised or invalid.", o.text)),
            },
            Token::Positional(p) => return Err(format!("Unexpected argument \"{p}\".")),
        }
    }
    std::fs::create_dir_all(&dirout).map_err(|e| format!("{}: {e}", dirout.display()))?;
    let def = dirout.join("CaseDambreakVal2D_Def.xml");
    crate::io::write_atomic(&def, DEF_XML.as_bytes()).map_err(|e| e.to_string())?;
    let opts = gencase_compat::Options {
        dp_override: Some(dp),
        ..Default::default()
    };
    let gc = gencase_compat::generate(&def, &opts).map_err(|e| e.to_string())?;
    let case = dirout.join("CaseDambreakVal2D");
    super::gencase::write_case(&gc, &case).map_err(|e| e.to_string())?;
    println!(
        "[demo] CaseDambreakVal2D at dp = {dp}: {} particles ({} fluid); ISPH to t = {tmax} s",
        gc.np(),
        gc.count(gencase_compat::BlockKind::Fluid)
    );
    let mut cfg = RunConfig::new(&case, &dirout);
    cfg.tmax = Some(tmax);
    cfg.quiet = quiet;
    cfg.command_line = format!("isph demo -dp:{dp} -tmax:{tmax}");
    let summary = run::run(&cfg).map_err(|e| e.to_string())?;
    let data = dirout.join("data");
    let vtk_base = dirout.join("particles").join("PartFluid");
    let pv: Vec<String> = vec![
        "-dirdata".into(),
        data.display().to_string(),
        "-savevtk".into(),
        vtk_base.display().to_string(),
        "-onlytype:-all,+fluid".into(),
    ];
    if super::partvtk::partvtk_main(&pv) != 0 {
        return Err("PartVTK conversion failed".into());
    }
    let png = dirout.join("front.png");
    let (maxe, rms, n) = plot_front(&data, &png, dp, tmax)?;
    println!(
        "[demo] {} steps in {:.1} s; front vs Koshizuka & Oka (t <= {tmax} s, {n} points): max error {maxe:.3} m, RMS {rms:.3} m",
        summary.steps, summary.wall_seconds
    );
    println!(
        "[demo] wrote {}, {}/*.vtk, {}",
        data.display(),
        vtk_base
            .parent()
            .map(Path::display)
            .map(|d| d.to_string())
            .unwrap_or_default(),
        png.display()
    );
    Ok(true)
}

fn parse_num(text: &str, v: Option<&str>) -> Result<f64, String> {
    v.and_then(|s| s.parse::<f64>().ok())
        .filter(|v| *v > 0.0)
        .ok_or_else(|| format!("Option '{text}': a positive number was expected."))
}

/// Writes the front plot; returns (max error, RMS error, points compared).
pub fn plot_front(
    data: &Path,
    png: &Path,
    dp: f64,
    tmax: f64,
) -> Result<(f64, f64, usize), String> {
    let sim = front::front_series(data, 0, 0.03).map_err(|e| e.to_string())?;
    let exp = front::parse_experiment(&String::from_utf8_lossy(EXPERIMENT));
    let (maxe, rms, n) = front::front_errors(&sim, &exp, tmax, 4.0);
    plot::line_chart_png(
        png,
        &format!("CaseDambreakVal2D, ISPH dp = {dp}: surge front"),
        "t [s]",
        "front x [m]",
        &[
            Series {
                label: format!("isph (ISPH, dp = {dp})"),
                points: sim.into_iter().filter(|p| p.1.is_finite()).collect(),
                style: Style::Line,
                color: (20, 90, 200),
            },
            Series {
                label: "Koshizuka & Oka (1996)".into(),
                points: exp.into_iter().filter(|p| p.0 <= tmax).collect(),
                style: Style::Points,
                color: (200, 40, 30),
            },
        ],
    )?;
    Ok((maxe, rms, n))
}
