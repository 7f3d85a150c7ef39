//! Part file I/O for one million particles (Idp, Pos float3, Vel, Rhop, Press), the size of a
//! mid-sized 3D case. Run: `cargo bench --bench part_io` (see docs/benchmarks.md).
//!
//! * `encode` / `decode`: in memory (`PartData` -> bytes, bytes -> `PartData`), no file system.
//! * `write_part` / `read_part`: the real calls. `write_part` writes atomically (temp file,
//!   fsync, rename), so it includes the fsync; `read_part` reads from the page cache.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use isph::io::part::{part_file, part_from_file};
use isph::io::RunHeader;
use isph::io::{read_part, write_part, Array, ArrayData, JbdFile, PartData, PartValues, Positions};
use std::hint::black_box;
use std::time::Duration;

const N: usize = 1_000_000;

fn sample() -> (RunHeader, PartData) {
    let header = RunHeader {
        case_name: "Bench".into(),
        case_np: N as u64,
        case_nfluid: N as u64,
        dp: 0.01,
        ..RunHeader::default()
    };
    let f = |k: usize, s: f32| (k as f32 * s).sin();
    let part = PartData {
        values: PartValues {
            cpart: 1,
            time_step: 0.1,
            npok: N as u32,
            ..PartValues::default()
        },
        idp: (0..N as u32).collect(),
        pos: Positions::F32((0..N).map(|k| [f(k, 0.1), f(k, 0.2), f(k, 0.3)]).collect()),
        vel: (0..N).map(|k| [f(k, 0.4), 0.0, f(k, 0.5)]).collect(),
        rhop: (0..N).map(|k| 1000.0 + f(k, 0.6)).collect(),
        extra: vec![Array::new(
            "Press",
            ArrayData::Float((0..N).map(|k| 1e4 * f(k, 0.7)).collect()),
        )],
    };
    (header, part)
}

fn part_io(c: &mut Criterion) {
    let (header, part) = sample();
    let bytes = part_file(&header, &part).unwrap().to_bytes().unwrap();
    let dir = std::env::temp_dir().join(format!("isph-bench-part-io-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = write_part(&dir, &header, &part).unwrap();

    let mut g = c.benchmark_group("part_io_1M");
    g.throughput(Throughput::Bytes(bytes.len() as u64));
    g.bench_function("encode", |b| {
        b.iter(|| {
            part_file(&header, black_box(&part))
                .unwrap()
                .to_bytes()
                .unwrap()
        })
    });
    g.bench_function("decode", |b| {
        b.iter(|| {
            let f = JbdFile::from_bytes(black_box(&bytes), "bench", None, false).unwrap();
            part_from_file(&f, "bench").unwrap()
        })
    });
    g.bench_function("write_part", |b| {
        b.iter(|| write_part(&dir, &header, black_box(&part)).unwrap())
    });
    g.bench_function("read_part", |b| {
        b.iter(|| read_part(black_box(&path)).unwrap())
    });
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4));
    targets = part_io
}
criterion_main!(benches);
