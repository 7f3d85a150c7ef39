use super::*;
use crate::io::testutil::{files_with_ext, scratch, shared_dir};

fn real_parts() -> Vec<PathBuf> {
    let s = shared_dir();
    let mut v: Vec<PathBuf> = files_with_ext(&s.join("fixtures"), &["bi4"])
        .into_iter()
        .filter(|p| display_name(p).starts_with("Part_"))
        .collect();
    v.push(s.join("spec/examples/Part_0001.bi4"));
    v
}

#[test]
fn real_part_files_round_trip_through_structs() {
    let files = real_parts();
    assert!(files.len() >= 10, "{files:?}");
    let d = scratch("part_rt");
    for p in &files {
        let (h, part) = read_part(p).unwrap_or_else(|e| panic!("{e}"));
        let out = write_part(&d, &h, &part).unwrap();
        let a = std::fs::read(p).unwrap();
        let b = std::fs::read(&out).unwrap();
        assert!(
            a == b,
            "{}: bytes differ after struct round trip",
            p.display()
        );
        assert!(h.extra.is_empty(), "{}: {:?}", p.display(), h.extra);
        assert!(part.values.extra.is_empty(), "{}", p.display());
        std::fs::remove_file(&out).unwrap();
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn real_part_0010_content() {
    let p = shared_dir().join("fixtures/dsph54_dambreak2d/output/data/Part_0010.bi4");
    let (h, part) = read_part(&p).unwrap();
    assert_eq!(h.case_np, 21001);
    assert_eq!(h.h, 0.014142136089503765);
    assert_eq!(part.values.cpart, 10);
    assert!(matches!(part.pos, Positions::F32(_)));
    assert_eq!(part.values.symplectic_dt_pre, None);
    assert_eq!(part.values.info.as_ref().map(|i| i.nct), Some(2982));
}

#[test]
fn spec_example_extra_array() {
    let p = shared_dir().join("spec/examples/Part_0001.bi4");
    let (_, part) = read_part(&p).unwrap();
    let press = part.extra_f32("Pressure").unwrap();
    assert_eq!(&press[..2], &[0.0f32, 245.25]);
    assert_eq!(part.values.symplectic_dt_pre, Some(0.000175));
}

#[test]
fn wrong_lengths_are_errors() {
    let p = shared_dir().join("spec/examples/Part_0001.bi4");
    let (h, mut part) = read_part(&p).unwrap();
    part.rhop.pop();
    let e = write_part(&scratch("part_len"), &h, &part)
        .unwrap_err()
        .to_string();
    assert!(e.contains("Part_0001.bi4") && e.contains("\"Rhop\""), "{e}");
}
