//! Stability through a wall run-up (issue 7, hard cases): `examples_dsph/04_Sloshing/
//! CaseSloshingRoll2D` (the SPHERIC Test 10 tank section, 0.093 m of water, rolled ±2° at
//! 0.4 Hz, near its first mode) at dp = 0.006, ISPH with the defaults to t = 6 s.
//!
//! Before the free-surface scan (`isph::free_surface`) this run stopped at t = 5.64 s: a
//! compressed run-up sheet on the left wall had surface particles with D = 1.61–1.70 > 1.5,
//! and their own PPE rows drove them to 9.8 m/s (docs/validation.md, "Rolling tank, ISPH
//! against the WCSPH mode"; `tools/rolling_tank.sh 0.006 6 -isph_fsscan:0` shows it). The
//! explosion guard (50 √(gH) = 45 m/s) would end the run with an error, so reaching 6 s is the
//! check. With the scan alone the breaking bore still threw jets of spray (5.8 m/s before 6 s,
//! 9.7 m/s at 6.4 s in the 8 s run); since spray stopped shielding surface particles and
//! truncated peaks take the air-filled gradient (docs/decisions.md "Spray landing on the
//! water") the largest speed is 2.21 m/s. The bound, 5 m/s, is 2.3× that and five times the
//! bore's own speed (≈ √(g h) = 1 m/s), and the jets of the scan alone exceed it.

use std::path::PathBuf;

use isph::run::{run, RunConfig};

#[test]
fn rolled_tank_runs_through_the_wall_run_ups() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let def = root.join("examples_dsph/04_Sloshing/CaseSloshingRoll2D_Def.xml");
    let out = std::env::temp_dir().join(format!("isph_roll_stability_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let (path, _) = isph::cli::gencase::generate_case(&def, Some(0.006), &out).expect("gencase");
    let tmax = 6.0;
    let mut cfg = RunConfig::new(&path, &out);
    cfg.quiet = true;
    cfg.progress = false;
    cfg.tmax = Some(tmax);
    cfg.tout = Some(0.5);
    let s = run(&cfg).expect("the rolled tank must run to t = 6 s");
    assert!(s.sim_time >= tmax - 1e-9, "stopped at {}", s.sim_time);
    assert_eq!(
        s.particles_out, 0,
        "the tank is closed: no particle may leave it"
    );

    // Largest fluid speed of every step (RunSteps.csv).
    let steps = std::fs::read_to_string(out.join("RunSteps.csv")).expect("RunSteps.csv");
    let mut lines = steps.lines();
    let header: Vec<&str> = lines.next().expect("header").split(';').collect();
    let col = header
        .iter()
        .position(|h| h.starts_with("MaxSpeed"))
        .expect("a MaxSpeed column");
    let vmax = lines
        .filter_map(|l| l.split(';').nth(col)?.trim().parse::<f64>().ok())
        .fold(0.0f64, f64::max);
    eprintln!("rolled tank to {tmax} s: largest fluid speed {vmax:.2} m/s");
    assert!(vmax < 5.0, "largest fluid speed {vmax:.2} m/s");

    // The breaking bore lands spray on the water: the truncated-peak gradient
    // (`CpuIsph::correct`) must have acted, and RunSteps.csv and Run.out must agree on how often.
    let col = header
        .iter()
        .position(|h| *h == "TruncatedPeaks")
        .expect("a TruncatedPeaks column");
    let peaks: u64 = steps
        .lines()
        .skip(1)
        .filter_map(|l| l.split(';').nth(col)?.trim().parse::<u64>().ok())
        .sum();
    let run_out = std::fs::read_to_string(out.join("Run.out")).expect("Run.out");
    let logged = run_out
        .lines()
        .find_map(|l| l.strip_prefix("Truncated peaks (particle-steps).....: "))
        .expect("the Run.out line")
        .replace(',', "");
    eprintln!("truncated peaks: {peaks} particle-steps");
    assert!(peaks > 0, "the rule never acted in a breaking bore");
    assert_eq!(logged.trim().parse::<u64>().ok(), Some(peaks));
    let _ = std::fs::remove_dir_all(&out);
}
