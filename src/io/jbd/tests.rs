use super::*;
use crate::io::testutil::{files_with_ext, scratch, shared_dir};

fn all_jbd_files() -> Vec<std::path::PathBuf> {
    let s = shared_dir();
    let mut v = files_with_ext(&s.join("spec/examples"), &["bi4", "ibi4", "obi4"]);
    v.extend(files_with_ext(
        &s.join("fixtures"),
        &["bi4", "ibi4", "obi4"],
    ));
    v
}

#[test]
fn round_trip_every_shared_file() {
    let files = all_jbd_files();
    assert!(
        files.len() >= 40,
        "fixtures not found under {:?}",
        shared_dir()
    );
    for p in &files {
        let bytes = std::fs::read(p).unwrap();
        let f = JbdFile::from_bytes(&bytes, &p.display().to_string(), None, true)
            .unwrap_or_else(|e| panic!("{e}"));
        let out = f.to_bytes().unwrap();
        assert!(out == bytes, "{}: re-encoded bytes differ", p.display());
    }
}

fn min_part() -> Vec<u8> {
    std::fs::read(shared_dir().join("spec/examples/min_part.bi4")).unwrap()
}

fn err_of(b: &[u8], code: Option<&str>) -> String {
    JbdFile::from_bytes(b, "t.bi4", code, true)
        .unwrap_err()
        .to_string()
}

#[test]
fn min_part_tree() {
    let f = JbdFile::from_bytes(&min_part(), "min_part.bi4", Some("JPartDataBi4"), true).unwrap();
    assert_eq!(f.root.value_u32("Npiece"), Some(1));
    let p = f.root.item("PART_0000").unwrap();
    assert_eq!(p.value_u32("Npok"), Some(2));
    assert_eq!(p.array_u32("Idp"), Some(&[0u32, 1][..]));
    assert_eq!(p.array_f32("Rhop"), Some(&[1000.0f32, 1000.5][..]));
    // Building the same tree by hand gives the same bytes.
    let mut part = Item::new("PART_0000").with("Npok", Value::UInt(2));
    part.set_array("Idp", ArrayData::UInt(vec![0, 1]));
    part.set_array("Rhop", ArrayData::Float(vec![1000.0, 1000.5]));
    let mut root = Item::new("JPartDataBi4").with("Npiece", Value::UInt(1));
    root.items.push(part);
    assert_eq!(JbdFile::new(root).to_bytes().unwrap(), min_part());
}

#[test]
fn truncated_files_never_panic_and_name_offset() {
    let b = min_part();
    for n in 0..b.len() {
        let e = err_of(&b[..n], None);
        assert!(e.starts_with("t.bi4: byte "), "{e}");
    }
    assert!(err_of(&b[..10], None).contains("64-byte"));
}

#[test]
fn corrupted_bytes_never_panic() {
    let b = min_part();
    for i in 0..b.len() {
        for x in [0u8, 0xFF, 0x7F, 1] {
            let mut c = b.clone();
            c[i] = x;
            let _ = JbdFile::from_bytes(&c, "t", None, true);
        }
    }
}

#[test]
fn bad_item_tag() {
    let mut b = min_part();
    b[0x48] = b'X';
    let e = err_of(&b, None);
    assert!(
        e.starts_with("t.bi4: byte 68: expected item tag \"\\nITEM\\n\""),
        "{e}"
    );
}

#[test]
fn unknown_type_code() {
    let mut b = min_part();
    b[0x9C] = 17; // type of value Npiece
    let e = err_of(&b, None);
    assert!(e.contains("byte 156") && e.contains("found 17"), "{e}");
}

#[test]
fn array_past_end() {
    let mut b = min_part();
    // Idp: count 2 -> 200, data_size 8 -> 800 (consistent, but past the end).
    b[0x120] = 200;
    b[0x124] = 0x20;
    b[0x125] = 0x03;
    let e = err_of(&b, None);
    assert!(e.contains("expected 800 data bytes"), "{e}");
}

#[test]
fn data_size_mismatch() {
    let mut b = min_part();
    b[0x124] = 7;
    let e = err_of(&b, None);
    assert!(
        e.contains("expected data_size = count x 4 = 8, found 7"),
        "{e}"
    );
}

#[test]
fn big_endian_and_code_checks() {
    let mut b = min_part();
    b[60] = 1;
    assert!(err_of(&b, None).contains("byte 60: expected little-endian"));
    let e = err_of(&min_part(), Some("JPartDataHead"));
    assert!(
        e.contains("byte 9: expected file code \"JPartDataHead\", found \"JPartDataBi4\""),
        "{e}"
    );
}

#[test]
fn si64_round_trip_and_bool_array_refused() {
    let mut f = JbdFile::from_bytes(&min_part(), "m", None, true).unwrap();
    f.si64 = true;
    let b = f.to_bytes().unwrap();
    assert_eq!((b[60], b[61]), (10, 1));
    assert_eq!(b.len(), min_part().len() + 16);
    let g = JbdFile::from_bytes(&b, "m", None, true).unwrap();
    assert_eq!(g, f);
    f.root.items[0].set_array("B", ArrayData::Bool(vec![1]));
    assert!(f.to_bytes().is_err());
}

#[test]
fn write_atomic_and_append() {
    let d = scratch("jbd_append");
    let p = d.join("List.ibi4");
    let root = Item::new("JPartDataBi4").with("Npiece", Value::UInt(1));
    let mut f = JbdFile::new(root);
    f.code = "JPartDataBi4_Info".into();
    f.write(&p).unwrap();
    assert!(!d.join("List.ibi4.tmp").exists());
    let mut it = Item::new("PART_0000").with("Cpart", Value::UInt(0));
    it.hide = true;
    append_item_checked(&p, &it, Some("JPartDataBi4_Info")).unwrap();
    append_item(&p, &it).unwrap();
    let g = JbdFile::read(&p, Some("JPartDataBi4_Info")).unwrap();
    assert_eq!(g.appended.len(), 2);
    assert_eq!(g.appended[1], it);
    assert!(append_item_checked(&p, &it, Some("JPartOutBi4")).is_err());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn parse_report_notes_what_the_writer_normalises() {
    let b = min_part();
    let (f, rep) = JbdFile::parse(&b, "m", None, true).unwrap();
    assert_eq!(rep.consumed, b.len());
    assert!(rep.normalized.is_empty());
    assert_eq!(f.to_bytes().unwrap(), b);

    // Root hide flag (after def_size, "\nITEM\n" and "JPartDataBi4") stored as 2; header byte
    // 62 non-zero; three trailing bytes.
    let mut m = b.clone();
    m[94] = 2;
    m[62] = 5;
    m.extend_from_slice(b"xyz");
    let (f, rep) = JbdFile::parse(&m, "m", None, false).unwrap();
    assert!(f.root.hide);
    assert_eq!(rep.consumed, b.len());
    let at: Vec<u64> = rep.normalized.iter().map(|(o, _)| *o).collect();
    assert_eq!(at, [62, 94], "{:?}", rep.normalized);
    assert_eq!(rep.normalized[1].1, "item hide flag is 2, read as true");
    let out = f.to_bytes().unwrap();
    let diff: Vec<usize> = (0..out.len()).filter(|&k| out[k] != m[k]).collect();
    assert_eq!(diff, [62, 94]);
    assert_eq!((out[62], out[94]), (0, 1));
}

#[test]
fn long_non_ascii_code_is_cut_at_a_character_boundary() {
    let mut f = JbdFile::from_bytes(&min_part(), "m", None, true).unwrap();
    f.code = "é".repeat(30);
    let b = f.to_bytes().unwrap();
    let (g, rep) = JbdFile::parse(&b, "m", None, true).unwrap();
    assert!(rep.normalized.is_empty(), "{:?}", rep.normalized);
    assert_eq!(g.code, "é".repeat(24));
}
