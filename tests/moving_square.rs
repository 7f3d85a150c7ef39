//! SPHERIC Test 6 (spec isph.md §13.3) at CI size: `examples_dsph/05_MovingSquare` at
//! dp = 0.05 (L/dp = 20) through the start-up and past it, t ≤ 2 s, with the force read back
//! from the run's `BlockForces.csv`.
//!
//! The start-up drag peak (reference: C_D = 8.92 at t = 0.561 s, of which pressure 8.31) is the
//! added-mass response of the enclosed fluid to the prescribed acceleration: the pressure that
//! makes the fluid get out of the body's way. It needs the motion (the Gaussian ramp as
//! mvrectace segments), the wall acceleration in the wall pressure rows (g − a_w: without it the
//! pressure jump across the body vanishes), the enclosed-flow PPE and the force sum.
//! Tolerances: peak within 10 % — measured +4.6 % here and +6.6 % at dp = 0.1, from the one
//! no-slip particle layer (the viscous part is 0.75 against 0.62) and the piecewise-constant
//! ramp; before the Def drew its particles dp/2 inside the physical walls the square was
//! effectively L + dp wide and the peak 16 % high, which this bound catches. Peak time within
//! 0.05 s (5 steps; the ramp's acceleration peaks at 0.526 s).
//!
//! Past the start-up the run exercises the enclosed-flow PPE with moving walls: before the
//! exact compatibility of the pinned system (src/isph/enclosed.rs) it stopped at t = 1.05 s (a
//! jet out of the pinned particle), with it but with the free-surface normal removal still in
//! the shifting at 1.12 s (a void above the square), with the shifting fix alone at 1.81 s. So
//! the run must reach t = 2 s with a bounded flow — largest fluid speed below 2 U (the
//! fluid around the square reaches about 1.6 U; the failing runs passed 50 U) — and a drag at
//! the reference's level: mean C_D over 1.5–2 s within 10 % of the reference's mean over the
//! same window (examples_dsph/05_MovingSquare/Force_Re100_Colagrossi.csv; measured +0.4 %
//! here and −3.7 % over 2–7 s, docs/validation.md; the step-to-step noise, σ ≈ 0.14, averages
//! to ±0.02 over the window's ~50 steps; +13 % with the old geometry and the force's old
//! dependence on the enclosed flow's pressure level).

use std::path::PathBuf;

use isph::run::{run, RunConfig};

/// `examples_dsph/05_MovingSquare` at its dp (0.05) run to `tmax` in a fresh folder: the
/// run's summary, the folder, and (t, C_D pressure, C_D viscous) of every step, C_D =
/// −F_x / (½ ρ U² L) with ρ = U = L = 1. `wall_source`: `IsphOptions::ppe_wall_velocity`.
fn run_square(
    tag: &str,
    tmax: f64,
    wall_source: bool,
) -> (isph::run::RunSummary, PathBuf, Vec<(f64, f64, f64)>) {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let def = root.join("examples_dsph/05_MovingSquare/MovingSquare_Def.xml");
    let out = std::env::temp_dir().join(format!("isph_{tag}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let (case, _) = isph::cli::gencase::generate_case(&def, None, &out).expect("gencase");
    let mut cfg = RunConfig::new(&case, &out);
    cfg.quiet = true;
    cfg.progress = false;
    cfg.tmax = Some(tmax);
    cfg.isph.ppe_wall_velocity = Some(wall_source);
    let s = run(&cfg).expect("run");
    assert!(s.sim_time >= tmax - 1e-9);
    let csv = std::fs::read_to_string(out.join("BlockForces.csv")).expect("BlockForces.csv");
    let rows = csv
        .lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(';').map(|x| x.parse().unwrap()).collect();
            (v[0], -2.0 * v[4], -2.0 * v[7])
        })
        .collect();
    (s, out, rows)
}

/// The reference's (t, C_D pressure, C_D viscous) rows.
fn reference_rows() -> Vec<(f64, f64, f64)> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(root.join("examples_dsph/05_MovingSquare/Force_Re100_Colagrossi.csv"))
        .expect("reference file")
        .lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(';').map(|x| x.parse().unwrap()).collect();
            (v[0], v[1], v[2])
        })
        .collect()
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

#[test]
fn moving_square_startup_drag_peak_and_run_past_it() {
    let tmax = 2.0;
    let (s, out, rows) = run_square("movingsquare", tmax, false);
    assert_eq!(
        rows.len() as u64,
        s.steps,
        "one row per step for the one moving block"
    );
    let startup: Vec<_> = rows.iter().copied().filter(|r| r.0 <= 0.65).collect();
    let peak = startup
        .iter()
        .copied()
        .max_by(|a, b| (a.1 + a.2).total_cmp(&(b.1 + b.2)))
        .unwrap();
    let cd = peak.1 + peak.2;
    eprintln!(
        "C_D peak {cd:.3} (pressure {:.3}, viscous {:.3}) at t = {:.3} s; reference 8.92 \
         (8.31 + 0.62) at 0.561 s",
        peak.1, peak.2, peak.0
    );
    assert!((cd / 8.92 - 1.0).abs() < 0.1, "C_D peak {cd}");
    assert!((peak.0 - 0.561).abs() < 0.05, "peak at {} s", peak.0);
    // Both parts resist the motion and pressure dominates, as in the reference (93 %).
    assert!(peak.2 > 0.0 && peak.1 > 0.8 * cd, "{peak:?}");

    // Past the start-up: bounded flow and the reference's drag level.
    let steps = std::fs::read_to_string(out.join("RunSteps.csv")).expect("RunSteps.csv");
    let head: Vec<&str> = steps.lines().next().unwrap().split(';').collect();
    let col = head
        .iter()
        .position(|h| h.starts_with("MaxSpeed"))
        .expect("MaxSpeed column");
    let vmax = steps
        .lines()
        .skip(1)
        .map(|l| l.split(';').nth(col).unwrap().parse::<f64>().unwrap())
        .fold(0.0, f64::max);
    assert!(vmax < 2.0, "largest fluid speed {vmax} m/s (U = 1 m/s)");
    let window = |t: f64| (1.5..=tmax).contains(&t);
    let ours: Vec<f64> = rows
        .iter()
        .filter(|r| window(r.0))
        .map(|r| r.1 + r.2)
        .collect();
    let refs: Vec<f64> = reference_rows()
        .into_iter()
        .filter(|r| window(r.0))
        .map(|r| r.1 + r.2)
        .collect();
    let (m, mr) = (mean(&ours), mean(&refs));
    eprintln!("C_D mean over 1.5-{tmax} s {m:.3}, reference {mr:.3}; largest speed {vmax:.3} m/s");
    assert!((m / mr - 1.0).abs() < 0.1, "C_D mean {m} against {mr}");
    let _ = std::fs::remove_dir_all(&out);
}

/// With the walls' own velocity in the PPE source (`-isph_wallsrc:wall`) the viscous drag
/// follows the reference past the start-up: its mean over 1.5–2 s within 6 % of the
/// reference's (0.284). Measured: 0.275 (−3.3 %); with the default mirror 0.257 (−9.5 %),
/// which fails the bound, and the shortfall grows to a third by t = 7 s (docs/validation.md).
/// Reruns reproduce the window's mean to the printed digits (the part falls smoothly through
/// the window, 0.31 to 0.25, with little step-to-step noise), so the bound's 2.7 % of
/// headroom is margin, not noise.
#[test]
fn moving_square_wall_source_keeps_the_viscous_drag() {
    let tmax = 2.0;
    let (_, out, rows) = run_square("movingsquare_wallsrc", tmax, true);
    let window = |t: f64| (1.5..=tmax).contains(&t);
    let ours: Vec<f64> = rows.iter().filter(|r| window(r.0)).map(|r| r.2).collect();
    let refs: Vec<f64> = reference_rows()
        .into_iter()
        .filter(|r| window(r.0))
        .map(|r| r.2)
        .collect();
    let (m, mr) = (mean(&ours), mean(&refs));
    eprintln!("viscous C_D mean over 1.5-{tmax} s {m:.4}, reference {mr:.4}");
    assert!(
        (m / mr - 1.0).abs() < 0.06,
        "viscous C_D mean {m} against {mr}"
    );
    let _ = std::fs::remove_dir_all(&out);
}
