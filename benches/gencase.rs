//! GenCase-compatible generation of the 3-D CaseDambreak (171,496 particles at dp = 0.0085) and
//! of the same case at dp/2 (~1.4 M). Run: `cargo bench --bench gencase` (docs/benchmarks.md).
//! GenCase itself takes seconds on these; the aim is below one second for the first.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;

fn def() -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples_dsph/01_DamBreak/CaseDambreak_Def.xml"
    ))
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("gencase");
    g.sample_size(10).measurement_time(Duration::from_secs(8));
    for (name, dp) in [
        ("CaseDambreak_dp0.0085", None),
        ("CaseDambreak_dp0.00425", Some(0.00425)),
    ] {
        let opts = gencase_compat::Options {
            dp_override: dp,
            ..Default::default()
        };
        let np = gencase_compat::generate(&def(), &opts)
            .map(|g| g.np())
            .unwrap_or(0);
        g.bench_function(format!("{name} ({np} particles)"), |b| {
            b.iter(|| black_box(gencase_compat::generate(&def(), &opts).map(|g| g.np())))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
