//! `report.md` and the PNG plots of a comparison.

use super::metrics::RunSummary;
use crate::post::front::{front_errors, interpolate, read_experiment};
use crate::post::plot::{line_chart_png, Series, Style};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// What to compare and where to write.
#[derive(Debug, Clone, PartialEq)]
pub struct CompareOptions {
    /// Output folder (created).
    pub out: PathBuf,
    /// Optional experiment file (time, front x).
    pub exp: Option<PathBuf>,
}

const COLOR_A: (u8, u8, u8) = (31, 119, 180);
const COLOR_B: (u8, u8, u8) = (214, 39, 40);
const COLOR_EXP: (u8, u8, u8) = (0, 0, 0);

fn last(s: &[(f64, f64)]) -> Option<f64> {
    s.last().map(|p| p.1)
}

fn num(v: Option<f64>) -> String {
    v.map_or("–".into(), |x| format!("{x:.6}"))
}

/// RMS of `b − a` at the times of `a` that `b` covers; 0 when identical.
fn rms_diff(a: &[(f64, f64)], b: &[(f64, f64)]) -> Option<f64> {
    let d: Vec<f64> = a
        .iter()
        .filter_map(|&(t, x)| interpolate(b, t).map(|y| y - x))
        .filter(|d| d.is_finite())
        .collect();
    (!d.is_empty()).then(|| (d.iter().map(|x| x * x).sum::<f64>() / d.len() as f64).sqrt())
}

fn row(s: &mut String, name: &str, a: Option<f64>, b: Option<f64>, diff: Option<f64>) {
    let _ = writeln!(s, "| {name} | {} | {} | {} |", num(a), num(b), num(diff));
}

/// Writes `report.md` and the plots into `opt.out`; returns the report text.
pub fn write_report(
    a: &RunSummary,
    b: &RunSummary,
    opt: &CompareOptions,
) -> Result<String, String> {
    std::fs::create_dir_all(&opt.out).map_err(|e| format!("{}: {e}", opt.out.display()))?;
    let exp = match &opt.exp {
        Some(p) => Some(read_experiment(p)?),
        None => None,
    };
    let mut s = String::new();
    let _ = writeln!(s, "# Comparison\n");
    let _ = writeln!(s, "* A: `{}`{}", a.dir.display(), kind(a));
    let _ = writeln!(s, "* B: `{}`{}\n", b.dir.display(), kind(b));
    let _ = writeln!(
        s,
        "| quantity | A | B | RMS(B−A) over A's PART times, or B−A |"
    );
    let _ = writeln!(s, "|---|---|---|---|");
    let d = |x: Option<f64>, y: Option<f64>| x.zip(y).map(|(x, y)| y - x);
    row(
        &mut s,
        "final front x [m]",
        last(&a.front),
        last(&b.front),
        rms_diff(&a.front, &b.front),
    );
    row(
        &mut s,
        "final kinetic energy [J]",
        last(&a.kin),
        last(&b.kin),
        rms_diff(&a.kin, &b.kin),
    );
    row(
        &mut s,
        "final potential energy [J]",
        last(&a.pot),
        last(&b.pot),
        rms_diff(&a.pot, &b.pot),
    );
    row(
        &mut s,
        "final mass lost [kg]",
        last(&a.mass_lost),
        last(&b.mass_lost),
        rms_diff(&a.mass_lost, &b.mass_lost),
    );
    row(
        &mut s,
        "final pressure noise [Pa]",
        last(&a.noise),
        last(&b.noise),
        rms_diff(&a.noise, &b.noise),
    );
    row(
        &mut s,
        "run time [s]",
        a.runtime,
        b.runtime,
        d(a.runtime, b.runtime),
    );
    let st = |v: Option<u64>| v.map_or("–".into(), |x| x.to_string());
    let sd = a
        .steps
        .zip(b.steps)
        .map(|(x, y)| i128::from(y) - i128::from(x));
    let _ = writeln!(
        s,
        "| steps | {} | {} | {} |",
        st(a.steps),
        st(b.steps),
        sd.map_or("–".into(), |x| x.to_string())
    );
    if let Some(e) = &exp {
        let _ = writeln!(s, "\n## Surge front against the experiment\n");
        let _ = writeln!(s, "| run | max error [m] | RMS error [m] | points |");
        let _ = writeln!(s, "|---|---|---|---|");
        for (n, r) in [("A", a), ("B", b)] {
            let tmax = r.front.last().map_or(0.0, |p| p.0);
            let (mx, rms, k) = front_errors(&r.front, e, tmax, f64::INFINITY);
            let _ = writeln!(s, "| {n} | {mx:.4} | {rms:.4} | {k} |");
        }
    }
    let _ = writeln!(s, "\n## Plots\n");
    let plots: [Plot; 5] = [
        ("front.png", "Surge front", "front x [m]", |r| &r.front),
        (
            "kinetic.png",
            "Kinetic energy of the fluid",
            "E_kin [J]",
            |r| &r.kin,
        ),
        (
            "potential.png",
            "Potential energy of the fluid",
            "E_pot [J]",
            |r| &r.pot,
        ),
        (
            "mass_lost.png",
            "Fluid mass lost (PartOut)",
            "mass [kg]",
            |r| &r.mass_lost,
        ),
        (
            "press_noise.png",
            "Pressure noise",
            "RMS(p - neighbour mean) [Pa]",
            |r| &r.noise,
        ),
    ];
    for (file, title, ylabel, get) in plots {
        let mut series = vec![
            Series {
                label: "A".into(),
                points: get(a).clone(),
                style: Style::Line,
                color: COLOR_A,
            },
            Series {
                label: "B".into(),
                points: get(b).clone(),
                style: Style::Line,
                color: COLOR_B,
            },
        ];
        if file == "front.png" {
            if let Some(e) = &exp {
                series.push(Series {
                    label: "experiment".into(),
                    points: e.clone(),
                    style: Style::Points,
                    color: COLOR_EXP,
                });
            }
        }
        line_chart_png(&opt.out.join(file), title, "t [s]", ylabel, &series)?;
        let _ = writeln!(s, "![{title}]({file})");
    }
    write_text(&opt.out.join("report.md"), &s)?;
    Ok(s)
}

/// One plot: file, title, y label and the series it shows.
type Plot = (
    &'static str,
    &'static str,
    &'static str,
    fn(&RunSummary) -> &Vec<(f64, f64)>,
);

fn kind(r: &RunSummary) -> &'static str {
    if r.press_array {
        " (Part files with a `Press` array)"
    } else {
        " (pressure from the EOS)"
    }
}

fn write_text(path: &Path, s: &str) -> Result<(), String> {
    crate::io::write_atomic(path, s.as_bytes()).map_err(|e| format!("{}: {e}", path.display()))
}
