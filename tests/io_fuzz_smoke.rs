//! A few seconds of deterministic random mutation over the JBinaryData readers, with the same
//! invariants as the `jbd_read` libFuzzer target (`isph::io::fuzzcheck`), so that plain
//! `cargo test` on stable exercises them too. The real fuzzing is `cargo +nightly fuzz run
//! jbd_read` (docs/fuzzing.md).

use isph::io::fuzzcheck::check_bytes;
use isph::io::part::part_file;
use isph::io::{Array, ArrayData, PartData, PartValues, Positions, RunHeader};
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Fixed so a failure reproduces; the loop count is fixed too, the time cap only guards CI.
const SEED: u64 = 0x15F4_2026_0001;
const ITERATIONS: usize = 20_000;
const TIME_CAP: Duration = Duration::from_secs(8);

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        // xorshift64*
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

fn shared_dir() -> PathBuf {
    match std::env::var_os("ISPH_SHARED") {
        Some(p) => PathBuf::from(p),
        None => PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared")),
    }
}

/// The small spec example files plus one Part file built here (so the test means something
/// even without shared/).
fn seeds() -> Vec<Vec<u8>> {
    let mut v = Vec::new();
    if let Ok(rd) = std::fs::read_dir(shared_dir().join("spec/examples")) {
        let mut paths: Vec<_> = rd.filter_map(|e| e.ok().map(|e| e.path())).collect();
        paths.sort();
        for p in paths {
            let ext = p.extension().and_then(|e| e.to_str()).unwrap_or("");
            if matches!(ext, "bi4" | "ibi4" | "obi4") {
                v.push(std::fs::read(&p).unwrap());
            }
        }
    }
    let n = 3;
    let part = PartData {
        values: PartValues {
            cpart: 2,
            npok: n as u32,
            ..PartValues::default()
        },
        idp: vec![0, 1, 2],
        pos: Positions::F32(vec![[0.0, 0.5, 1.0]; n]),
        vel: vec![[0.25; 3]; n],
        rhop: vec![1000.0; n],
        extra: vec![Array::new("Press", ArrayData::Float(vec![1.0, 2.0, 3.0]))],
    };
    v.push(
        part_file(&RunHeader::default(), &part)
            .unwrap()
            .to_bytes()
            .unwrap(),
    );
    v
}

const INTERESTING_U32: [u32; 8] = [0, 1, 2, 6, 7, 0x7FFF_FFFF, 0x8000_0000, u32::MAX];

fn mutate(rng: &mut Rng, seeds: &[Vec<u8>], d: &mut Vec<u8>) {
    for _ in 0..1 + rng.below(4) {
        let len = d.len();
        match rng.below(8) {
            0 if len > 0 => {
                let i = rng.below(len);
                d[i] ^= 1 << rng.below(8);
            }
            1 if len > 0 => {
                let i = rng.below(len);
                d[i] = [0u8, 1, 0x7F, 0x80, 0xFF][rng.below(5)];
            }
            2 if len >= 4 => {
                // A length, count or type code (all little-endian u32/i32) set to an edge value.
                let i = rng.below(len - 3);
                let v = INTERESTING_U32[rng.below(INTERESTING_U32.len())];
                d[i..i + 4].copy_from_slice(&v.to_le_bytes());
            }
            3 if len >= 4 => {
                let i = rng.below(len - 3);
                let v = u32::from_le_bytes(d[i..i + 4].try_into().unwrap());
                let dv = rng.below(9) as u32;
                let v = if rng.below(2) == 0 {
                    v.wrapping_add(dv)
                } else {
                    v.wrapping_sub(dv)
                };
                d[i..i + 4].copy_from_slice(&v.to_le_bytes());
            }
            4 => d.truncate(rng.below(len + 1)),
            5 => {
                let i = rng.below(len + 1);
                let k = 1 + rng.below(16);
                let ins: Vec<u8> = (0..k).map(|_| rng.next() as u8).collect();
                d.splice(i..i, ins);
            }
            6 if len > 0 => {
                let i = rng.below(len);
                let k = 1 + rng.below((len - i).min(64));
                d.drain(i..i + k);
            }
            _ => {
                // Splice: keep a prefix, continue with a piece of another seed.
                let o = &seeds[rng.below(seeds.len())];
                let i = rng.below(len + 1);
                let j = rng.below(o.len() + 1);
                d.truncate(i);
                d.extend_from_slice(&o[j..]);
            }
        }
    }
}

#[test]
fn seeds_hold_the_invariants() {
    let seeds = seeds();
    assert!(!seeds.is_empty());
    for s in &seeds {
        check_bytes(s);
    }
}

#[test]
fn random_mutations_hold_the_invariants() {
    let seeds = seeds();
    let mut rng = Rng(SEED);
    let start = Instant::now();
    let mut ran = 0usize;
    for k in 0..ITERATIONS {
        if start.elapsed() > TIME_CAP {
            break;
        }
        let mut d = seeds[k % seeds.len()].clone();
        mutate(&mut rng, &seeds, &mut d);
        check_bytes(&d);
        ran += 1;
    }
    eprintln!(
        "io_fuzz_smoke: {ran} mutated inputs, no invariant broken ({:.1} s)",
        start.elapsed().as_secs_f64()
    );
    assert!(ran >= 1000, "only {ran} inputs ran within {TIME_CAP:?}");
}
