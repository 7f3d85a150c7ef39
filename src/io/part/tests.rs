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

#[test]
fn sort_by_idp_permutes_every_array() {
    let p = shared_dir().join("fixtures/dsph54_dambreak2d/output/data/Part_0200.bi4");
    let (_, orig) = read_part(&p).unwrap();
    let mut part = orig.clone();
    part.extra.push(Array::new(
        "Press",
        ArrayData::Float(orig.idp.iter().map(|&i| i as f32).collect()),
    ));
    part.sort_by_idp().unwrap();
    assert!(part.idp.windows(2).all(|w| w[0] < w[1]));
    let press = part.extra_f32("Press").unwrap();
    let f32pos = match (&part.pos, &orig.pos) {
        (Positions::F32(a), Positions::F32(b)) => (a, b),
        _ => panic!("Pos expected"),
    };
    for (k, &id) in part.idp.iter().enumerate() {
        assert_eq!(press[k], id as f32);
        let j = orig.idp.iter().position(|&x| x == id).unwrap();
        assert_eq!(f32pos.0[k], f32pos.1[j]);
        assert_eq!(part.vel[k], orig.vel[j]);
        assert_eq!(part.rhop[k], orig.rhop[j]);
        if k > 50 {
            break;
        }
    }
}

/// Random corruption of real and example files through every typed reader: errors only.
#[test]
fn typed_readers_never_panic_on_corruption() {
    use crate::io::{CaseBi4, PartHead, PartInfo, PartOut};
    let s = shared_dir();
    let files = [
        s.join("spec/examples/Part_0001.bi4"),
        s.join("spec/examples/Part_Head.ibi4"),
        s.join("spec/examples/PartInfo.ibi4"),
        s.join("spec/examples/PartOut_000.obi4"),
        s.join("fixtures/gencase/motion/motion.bi4"),
    ];
    let d = scratch("fuzz");
    let mut seed: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut rnd = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    for f in &files {
        let orig = std::fs::read(f).unwrap();
        let t = d.join(f.file_name().unwrap());
        for _ in 0..300 {
            let mut b = orig.clone();
            for _ in 0..1 + rnd() % 3 {
                let i = (rnd() % b.len() as u64) as usize;
                b[i] = rnd() as u8;
            }
            if rnd() % 4 == 0 {
                b.truncate((rnd() % b.len() as u64) as usize);
            }
            std::fs::write(&t, &b).unwrap();
            let _ = read_part(&t);
            let _ = CaseBi4::read(&t);
            let _ = PartHead::read(&t);
            let _ = PartInfo::read(&t);
            let _ = PartOut::read(&t);
            let _ = crate::io::info::describe(&t);
        }
    }
    let _ = std::fs::remove_dir_all(&d);
}
