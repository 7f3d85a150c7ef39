//! The invariants the `jbd_read` fuzz target (`fuzz/`) and the smoke test
//! `tests/io_fuzz_smoke.rs` check on arbitrary bytes. Kept in the library so both drive the
//! very same code; not part of the supported API.
//!
//! For any input: no reader panics (container or typed), and when the container parses:
//! * the writer either encodes the tree or refuses it for a reason formats.md gives (bool
//!   arrays, value names outside 1..=120 bytes);
//! * what it writes reads back with nothing normalised and encodes to the same bytes;
//! * when the reader normalised nothing, the output equals the bytes the reader used (the
//!   whole input for a file with no trailing bytes).

use super::case_bi4::CaseBi4;
use super::head::PartHead;
use super::jbd::{ArrayData, Item, JbdFile, ParseReport};
use super::part::part_from_file;
use super::partinfo::PartInfo;
use super::partout::PartOut;
use super::run_header::RunHeader;

const NAME: &str = "fuzz.bi4";

/// Runs every check on `data`; panics (with the reason) when an invariant breaks.
pub fn check_bytes(data: &[u8]) {
    // Plain file: header + root, trailing bytes ignored (Part, Part_Head, Case.bi4).
    if let Ok((f, rep)) = JbdFile::parse(data, NAME, None, false) {
        let _ = RunHeader::from_item(&f.root, NAME);
        let _ = part_from_file(&f, NAME);
        let _ = PartHead::from_root(&f.root, NAME);
        let _ = CaseBi4::from_file(&f, NAME);
        check_round_trip(&f, &rep, data);
    }
    // Appendable file: items after the root until the end (PartInfo, PartOut).
    if let Ok((f, rep)) = JbdFile::parse(data, NAME, None, true) {
        assert_eq!(
            rep.consumed,
            data.len(),
            "appendable read must use every byte"
        );
        let _ = PartInfo::from_file(&f, NAME);
        let _ = PartOut::from_file(&f, NAME);
        check_round_trip(&f, &rep, data);
    }
}

fn check_round_trip(f: &JbdFile, rep: &ParseReport, data: &[u8]) {
    assert!(rep.consumed >= 64 && rep.consumed <= data.len());
    let out = match f.to_bytes() {
        Ok(out) => out,
        Err(e) => {
            let unwritable = unwritable(&f.root) || f.appended.iter().any(unwritable);
            assert!(unwritable, "writer refused a tree the reader built: {e}");
            return;
        }
    };
    let (g, rep2) = JbdFile::parse(&out, NAME, None, true)
        .unwrap_or_else(|e| panic!("writer output does not read back: {e}"));
    assert!(
        rep2.normalized.is_empty(),
        "writer output is not standard: {:?}",
        rep2.normalized
    );
    assert_eq!(rep2.consumed, out.len());
    let out2 = g.to_bytes().expect("re-encoding the writer's output");
    assert!(out2 == out, "encode(read(encode(tree))) differs");
    if rep.normalized.is_empty() {
        assert!(
            out[..] == data[..rep.consumed],
            "round trip differs from the input ({} bytes used, {} written)",
            rep.consumed,
            out.len()
        );
    }
}

/// Trees the writer must refuse (formats.md §1.2, §1.5).
fn unwritable(it: &Item) -> bool {
    it.values.iter().any(|(n, _)| n.is_empty() || n.len() > 120)
        || it
            .arrays
            .iter()
            .any(|a| matches!(a.data, ArrayData::Bool(_)))
        || it.items.iter().any(unwritable)
}
