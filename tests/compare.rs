//! `isph compare` on the real DualSPHysics dam break against itself: every difference is zero,
//! the run-log values are the real ones, and the report and plots are written.

use isph::post::compare::{summarize, write_report, CompareOptions};
use std::path::PathBuf;

fn shared() -> PathBuf {
    std::env::var_os("ISPH_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared")))
}

#[test]
fn a_run_against_itself_has_zero_difference() {
    let dir = shared().join("fixtures/dsph54_dambreak2d/output");
    let a = summarize(&dir).expect("summary");
    assert_eq!(a.runtime, Some(982.099487));
    assert_eq!(a.steps, Some(67846));
    assert_eq!(a.kin.len(), 9);
    assert!(!a.press_array);
    // 561 fluid particles of 0.1 kg were excluded by t = 2 s (fixture README).
    let lost = a.mass_lost.last().unwrap().1;
    assert!((lost - 56.1).abs() < 1e-6, "{lost}");
    assert!(a.noise.iter().all(|p| p.1.is_finite() && p.1 >= 0.0));
    let out = std::env::temp_dir().join(format!("isph_compare_{}", std::process::id()));
    let opt = CompareOptions {
        out: out.clone(),
        exp: Some(shared().join("fixtures/experiments/dambreak_front_koshizuka_oka_1996.txt")),
    };
    let text = write_report(&a, &a.clone(), &opt).expect("report");
    for line in text.lines().filter(|l| {
        l.starts_with("| final") || l.starts_with("| run time") || l.starts_with("| steps")
    }) {
        let last = line.trim_end_matches(" |").rsplit("| ").next().unwrap();
        assert_eq!(last.parse::<f64>().unwrap(), 0.0, "{line}");
    }
    assert!(text.contains("## Surge front against the experiment"));
    for f in [
        "report.md",
        "front.png",
        "kinetic.png",
        "potential.png",
        "mass_lost.png",
        "press_noise.png",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn bad_folders_are_errors_not_panics() {
    assert!(summarize(std::path::Path::new("/nonexistent/isph")).is_err());
    let code = isph::cli::compare::main(&["/nonexistent/a".into(), "/nonexistent/b".into()]);
    assert_eq!(code, 1);
    assert_eq!(isph::cli::compare::main(&["only_one".into()]), 1);
}
