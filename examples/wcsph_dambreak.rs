//! Validation of the WCSPH mode against the real DualSPHysics 5.4 run of CaseDambreakVal2D.
//!
//! ```text
//! cargo run --release --example wcsph_dambreak -- [--case PATH | --dp DP] [--tmax T]
//!     [--dsph DIR] [--symplectic]
//! ```
//!
//! `--case` loads a GenCase output (default: the real GenCase output at dp = 0.01 under
//! `../shared/fixtures/gencase/CaseDambreakVal2D/CaseDambreakVal2D`); `--dp` builds the same
//! geometry GenCase-like at another spacing. The surge front (max x of fluid with z < 0.03 m)
//! is taken (z < 3 dp at coarser dp) at the first step at or after every 0.01 s, like DualSPHysics's PART times, and
//! compared with `dsph_front.csv` (`front_max`, linear interpolation in time).

use std::path::PathBuf;
use std::time::Instant;

use isph::case::Case;
use isph::wcsph::{cases, options_for, CpuWcsph, TimeStepping};

fn main() {
    if let Err(e) = run() {
        eprintln!("wcsph_dambreak: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), String> {
    let shared = std::env::var("ISPH_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|_| PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared")));
    let mut case_path = shared.join("fixtures/gencase/CaseDambreakVal2D/CaseDambreakVal2D");
    let mut dp: Option<f64> = None;
    let mut tmax = 0.75;
    let mut dsph = shared.join("fixtures/dsph54_dambreak2d");
    let mut symplectic = false;
    let mut csv_out: Option<PathBuf> = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut val = || args.next().ok_or(format!("{a} needs a value"));
        match a.as_str() {
            "--case" => case_path = PathBuf::from(val()?),
            "--dp" => dp = Some(val()?.parse().map_err(|_| "bad --dp")?),
            "--tmax" => tmax = val()?.parse().map_err(|_| "bad --tmax")?,
            "--dsph" => dsph = PathBuf::from(val()?),
            "--csv" => csv_out = Some(PathBuf::from(val()?)),
            "--symplectic" => symplectic = true,
            _ => return Err(format!("unknown argument {a}")),
        }
    }
    let case = match dp {
        Some(dp) => cases::dambreak_val2d(dp),
        None => Case::load(&case_path).map_err(|e| e.to_string())?,
    };
    let mut opts = options_for(&case);
    if symplectic {
        opts.stepping = TimeStepping::Symplectic;
    }
    let reference = read_front(&dsph.join("dsph_front.csv"))?;
    let t_setup = Instant::now();
    let mut s = CpuWcsph::from_case(&case, opts.clone())?;
    println!(
        "case {} dp={} np={} (bound {} fluid {}) h={:.6} Cs0={:.4} B={:.1} {:?} DDT={} threads={}",
        case.name,
        case.dp,
        s.p.len(),
        s.p.n_bound,
        s.p.n_fluid(),
        case.h,
        s.cs0(),
        case.b,
        opts.stepping,
        opts.ddt.name(),
        rayon::current_num_threads()
    );
    let dt0 = s.next_dt();
    let t0 = Instant::now();
    let mut next_out = 0.01;
    let mut rows: Vec<(f64, f64, f64)> = Vec::new();
    let (mut dtmin, mut dtmax) = (f64::INFINITY, 0.0f64);
    println!(
        "{:>9} {:>9} {:>9} {:>9} {:>10}",
        "time", "front", "dsph", "diff", "dt"
    );
    while s.time < tmax - 1e-12 {
        let dt = s.next_dt();
        dtmin = dtmin.min(dt);
        dtmax = dtmax.max(dt);
        s.step(dt).map_err(|e| format!("t = {:.6}: {e}", s.time))?;
        if s.time >= next_out - 1e-12 {
            let f = front(&s);
            let r = interp(&reference, s.time);
            println!(
                "{:9.6} {:9.5} {:9.5} {:+9.5} {:10.3e}",
                s.time,
                f,
                r,
                f - r,
                dt
            );
            rows.push((s.time, f, r));
            while next_out <= s.time + 1e-12 {
                next_out += 0.01;
            }
        }
    }
    let wall = t0.elapsed().as_secs_f64();
    let n = rows.len().max(1) as f64;
    let rms = (rows.iter().map(|r| (r.1 - r.2).powi(2)).sum::<f64>() / n).sqrt();
    let (maxd, tmaxd) = rows
        .iter()
        .map(|r| ((r.1 - r.2).abs(), r.0))
        .fold((0.0, 0.0), |a, b| if b.0 > a.0 { b } else { a });
    let mean = rows.iter().map(|r| r.1 - r.2).sum::<f64>() / n;
    println!(
        "front vs DualSPHysics 5.4 (dp=0.01): rms {rms:.4} m, mean {mean:+.4} m, max |diff| {maxd:.4} m at t={tmaxd:.3}"
    );
    println!(
        "steps {} to t={:.4}: wall {:.1} s ({:.1} steps/s, {:.1} s per physical s; setup {:.2} s), dt first {:.4e} min {:.4e} max {:.4e}, DtModif {}, excluded rhop {} pos {}",
        s.nstep,
        s.time,
        wall,
        s.nstep as f64 / wall,
        wall / s.time,
        (t0 - t_setup).as_secs_f64(),
        dt0,
        dtmin,
        dtmax,
        s.dt_modif,
        s.n_out_rhop,
        s.n_out_pos
    );
    if let Some(p) = csv_out {
        let mut t = String::from("time_s,front_m,dsph_front_m\n");
        for r in &rows {
            t.push_str(&format!("{:.6},{:.6},{:.6}\n", r.0, r.1, r.2));
        }
        std::fs::write(&p, t).map_err(|e| format!("{}: {e}", p.display()))?;
    }
    Ok(())
}

/// Front of the fluid layer on the floor: below z = 0.03 m (3 dp at dp = 0.01, the fixture's
/// definition), and below 3 dp at coarser spacings, where the DBC gap (≈ h) alone lifts the
/// first particle row to about 0.03 m.
fn front(s: &CpuWcsph) -> f64 {
    let zmax = 0.03f64.max(3.0 * s.phys.dp);
    (s.p.n_bound..s.p.len())
        .filter(|&i| s.p.pos[i][2] < zmax)
        .map(|i| s.p.pos[i][0])
        .fold(f64::NEG_INFINITY, f64::max)
}

fn read_front(path: &std::path::Path) -> Result<Vec<(f64, f64)>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("part"))
        .filter_map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            Some((c.get(1)?.parse().ok()?, c.get(3)?.parse().ok()?))
        })
        .collect())
}

fn interp(tab: &[(f64, f64)], t: f64) -> f64 {
    match tab.iter().position(|r| r.0 >= t) {
        Some(0) => tab[0].1,
        Some(k) => {
            let (a, b) = (tab[k - 1], tab[k]);
            a.1 + (b.1 - a.1) * (t - a.0) / (b.0 - a.0)
        }
        None => tab.last().map(|r| r.1).unwrap_or(f64::NAN),
    }
}
