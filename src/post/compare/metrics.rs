//! Figures of merit of one output folder (see `post::compare` for the definitions).

use crate::io::PartOut;
use crate::post::data::{PartData, RunConsts};
use crate::post::derived;
use crate::post::measuretool::interp::{CellGrid, Kernel};
use crate::post::source;
use std::path::{Path, PathBuf};

/// Height below which fluid particles count for the surge front (m).
pub const FRONT_ZMAX: f64 = 0.03;

/// Time series and totals of one run.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RunSummary {
    /// Folder as given.
    pub dir: PathBuf,
    /// (t, front x).
    pub front: Vec<(f64, f64)>,
    /// (t, kinetic energy of the fluid, J).
    pub kin: Vec<(f64, f64)>,
    /// (t, potential energy of the fluid, J).
    pub pot: Vec<(f64, f64)>,
    /// (t, fluid mass excluded so far, kg).
    pub mass_lost: Vec<(f64, f64)>,
    /// (t, pressure noise, Pa).
    pub noise: Vec<(f64, f64)>,
    /// `Total Runtime` in seconds.
    pub runtime: Option<f64>,
    /// `Steps of simulation`.
    pub steps: Option<u64>,
    /// Whether the Part files carry a `Press` array (ISPH) rather than EOS pressure.
    pub press_array: bool,
}

/// The data folder of an output folder: itself when it holds `Part_Head.ibi4`, else `data/`.
pub fn data_dir(dir: &Path) -> PathBuf {
    if dir.join("Part_Head.ibi4").is_file() {
        dir.to_path_buf()
    } else {
        dir.join("data")
    }
}

/// PART numbers present in `data`, ascending.
fn part_numbers(data: &Path) -> Vec<u32> {
    let mut v: Vec<u32> = std::fs::read_dir(data)
        .map(|rd| {
            rd.flatten()
                .filter_map(|e| {
                    let n = e.file_name().to_string_lossy().into_owned();
                    n.strip_prefix("Part_")?.strip_suffix(".bi4")?.parse().ok()
                })
                .collect()
        })
        .unwrap_or_default();
    v.sort_unstable();
    v
}

/// Reads every PART of `dir` and the run logs next to it.
pub fn summarize(dir: &Path) -> Result<RunSummary, String> {
    let data = data_dir(dir);
    let dstr = data.to_string_lossy().into_owned();
    let head = source::load_head(&dstr).map_err(|e| e.to_string())?;
    let parts = part_numbers(&data);
    if parts.is_empty() {
        return Err(format!("{}: no Part files", data.display()));
    }
    let mut s = RunSummary {
        dir: dir.to_path_buf(),
        ..Default::default()
    };
    for (k, &p) in parts.iter().enumerate() {
        if k == 0 || parts[k - 1] + 1 != p {
            let f = crate::post::front::front_series(&data, p, FRONT_ZMAX)
                .map_err(|e| format!("{}: {e}", data.display()))?;
            s.front.extend(f);
        }
    }
    let out = partout_times(&data);
    let mut consts = head.consts.clone();
    for &p in &parts {
        let path = source::part_path(&dstr, p);
        let part = source::load_part(&path, None, &mut consts).map_err(|e| e.to_string())?;
        s.press_array |= part.array("Press").is_some();
        let (kin, pot) = energies(&part, &consts);
        s.kin.push((part.time, kin));
        s.pot.push((part.time, pot));
        let lost = out.iter().filter(|&&t| t <= part.time + 1e-12).count();
        s.mass_lost
            .push((part.time, lost as f64 * consts.mass_fluid));
        s.noise.push((part.time, press_noise(&part, &consts)));
    }
    let (rt, st) = run_log(dir);
    s.runtime = rt;
    s.steps = st;
    Ok(s)
}

/// Times of every excluded fluid particle (one entry per particle), from all PartOut blocks.
fn partout_times(data: &Path) -> Vec<f64> {
    let mut v = Vec::new();
    for b in 0.. {
        let f = data.join(crate::io::partout::partout_file_name(b));
        let Ok(po) = PartOut::read(&f) else { break };
        let nb = po.header.case_nfixed + po.header.case_nmoving + po.header.case_nfloat;
        for e in &po.entries {
            let n = e.idp.iter().filter(|&&id| u64::from(id) >= nb).count();
            v.extend(std::iter::repeat_n(e.time_step, n));
        }
    }
    v
}

fn fluid(part: &PartData, c: &RunConsts) -> Vec<usize> {
    let t = derived::types(part, c);
    (0..part.np()).filter(|&i| t[i] == 3).collect()
}

/// Kinetic and potential energy of the fluid.
fn energies(part: &PartData, c: &RunConsts) -> (f64, f64) {
    let vel = part.f32x3("Vel");
    let pos = part.pos_f64();
    let m = c.mass_fluid;
    let g = c.gravity.map(f64::from);
    let (mut kin, mut pot) = (0.0, 0.0);
    for i in fluid(part, c) {
        let v = vel[i].map(f64::from);
        kin += 0.5 * m * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        pot -= m * (g[0] * pos[i][0] + g[1] * pos[i][1] + g[2] * pos[i][2]);
    }
    (kin, pot)
}

/// RMS of each fluid particle's pressure minus the Shepard mean of its fluid neighbours.
fn press_noise(part: &PartData, c: &RunConsts) -> f64 {
    let idx = fluid(part, c);
    if idx.is_empty() || c.h <= 0.0 {
        return 0.0;
    }
    let press = derived::press(part, c);
    let rhop = part.f32s("Rhop");
    let all = part.pos_f64();
    let pos: Vec<[f64; 3]> = idx.iter().map(|&i| all[i]).collect();
    let kernel = Kernel::new(c.h, c.data2d);
    let grid = CellGrid::new(&pos, kernel.radius(), c.data2d);
    let (mut se, mut n) = (0.0, 0usize);
    for (a, &i) in idx.iter().enumerate() {
        let (mut sw, mut sp) = (0.0, 0.0);
        grid.for_near(&pos[a], kernel.radius(), |b, r2| {
            if b != a {
                let j = idx[b];
                let w = kernel.w(r2) * c.mass_fluid / f64::from(rhop[j]);
                sw += w;
                sp += w * f64::from(press[j]);
            }
        });
        if sw > 0.0 {
            let d = f64::from(press[i]) - sp / sw;
            se += d * d;
            n += 1;
        }
    }
    if n == 0 {
        0.0
    } else {
        (se / n as f64).sqrt()
    }
}

/// `Total Runtime` (s) and `Steps of simulation` from `Run.out`, else from `Run.csv`; looked
/// for in `dir` and its parent (a data folder given directly).
pub fn run_log(dir: &Path) -> (Option<f64>, Option<u64>) {
    let cands = [dir.to_path_buf(), dir.join("..")];
    for d in &cands {
        if let Ok(t) = std::fs::read(d.join("Run.out")) {
            let r = parse_run_out(&String::from_utf8_lossy(&t));
            if r.0.is_some() || r.1.is_some() {
                return r;
            }
        }
    }
    for d in &cands {
        if let Ok(t) = std::fs::read(d.join("Run.csv")) {
            return parse_run_csv(&String::from_utf8_lossy(&t));
        }
    }
    (None, None)
}

fn value_after_dots(line: &str) -> Option<&str> {
    let (_, v) = line.split_once(':')?;
    Some(v.trim())
}

/// Parses DualSPHysics's `Total Runtime....: 982.099487 sec.` and `Steps of simulation....: 67,846`.
pub fn parse_run_out(text: &str) -> (Option<f64>, Option<u64>) {
    let (mut rt, mut st) = (None, None);
    for l in text.lines() {
        if l.starts_with("Total Runtime") {
            rt = value_after_dots(l)
                .and_then(|v| v.split_whitespace().next())
                .and_then(|v| v.parse().ok());
        } else if l.starts_with("Steps of simulation") {
            st = value_after_dots(l).and_then(|v| v.replace(',', "").parse().ok());
        }
    }
    (rt, st)
}

/// The `TTotal` and `Steps` columns of `Run.csv` (`;`-separated, `,` thousands separators).
pub fn parse_run_csv(text: &str) -> (Option<f64>, Option<u64>) {
    let mut lines = text.lines();
    let (Some(h), Some(v)) = (lines.next(), lines.next()) else {
        return (None, None);
    };
    let names: Vec<&str> = h.trim_start_matches('#').split(';').collect();
    let vals: Vec<&str> = v.split(';').collect();
    let col = |n: &str| {
        names
            .iter()
            .position(|x| *x == n)
            .and_then(|i| vals.get(i))
            .map(|s| s.replace(',', ""))
    };
    (
        col("TTotal").and_then(|s| s.parse().ok()),
        col("Steps").and_then(|s| s.parse().ok()),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn run_logs() {
        let t = "x\nTotal Runtime....................: 982.099487 sec.\nSteps of simulation..............: 67,846\n";
        assert_eq!(parse_run_out(t), (Some(982.099487), Some(67846)));
        let c = "#RunName;TTotal;Steps\nC;12.5;1,234\n";
        assert_eq!(parse_run_csv(c), (Some(12.5), Some(1234)));
        assert_eq!(parse_run_csv(""), (None, None));
    }
}
