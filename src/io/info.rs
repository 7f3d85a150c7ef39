//! `isph info FILE`: a human-readable dump of any JBinaryData file.
//!
//! Meant for debugging files from either program, so it shows everything the container holds
//! (flags, types, counts) and summarises arrays by min/max instead of printing them.

use super::error::Result;
use super::jbd::{display_name, ArrayData, Item, JbdFile, TypeCode};
use std::fmt::Write;
use std::path::Path;

/// Renders the whole tree of the file at `path`, appended items included.
pub fn describe(path: &Path) -> Result<String> {
    let f = JbdFile::read(path, None)?;
    let mut s = String::new();
    let size = std::fs::metadata(path).map(|m| m.len()).unwrap_or(0);
    let _ = writeln!(
        s,
        "{}: JBinaryData code \"{}\", {} bytes, {}-bit sizes, {} appended item(s)",
        display_name(path),
        f.code,
        size,
        if f.si64 { 64 } else { 32 },
        f.appended.len()
    );
    describe_item(&f.root, 0, &mut s);
    for it in &f.appended {
        describe_item(it, 0, &mut s);
    }
    Ok(s)
}

fn describe_item(it: &Item, depth: usize, s: &mut String) {
    let ind = "  ".repeat(depth);
    let mut flags = String::new();
    if it.hide {
        flags.push_str(" hide");
    }
    if it.hidevalues {
        flags.push_str(" hidevalues");
    }
    let _ = writeln!(
        s,
        "{ind}ITEM \"{}\"{flags} ({} values, {} arrays, {} items)",
        it.name,
        it.values.len(),
        it.arrays.len(),
        it.items.len()
    );
    for (n, v) in &it.values {
        let _ = writeln!(
            s,
            "{ind}  val {n:<20} {:<8} {}",
            v.type_code().name(),
            v.display()
        );
    }
    for a in &it.arrays {
        let hide = if a.hide { " hide" } else { "" };
        let _ = write!(
            s,
            "{ind}  arr {:<20} {:<8} count={}{hide}",
            a.name,
            a.data.type_code().name(),
            a.data.len()
        );
        let _ = writeln!(s, "{}", range(&a.data));
    }
    for c in &it.items {
        describe_item(c, depth + 1, s);
    }
}

/// ` min=.. max=..` over all elements; per component `(x, y, z)` for triples.
fn range(d: &ArrayData) -> String {
    let c = d.components_f64();
    let ncomp = if matches!(
        d.type_code(),
        TypeCode::Int3 | TypeCode::UInt3 | TypeCode::Float3 | TypeCode::Double3
    ) {
        3
    } else {
        1
    };
    if c.is_empty() {
        return String::new();
    }
    let mut lo = vec![f64::INFINITY; ncomp];
    let mut hi = vec![f64::NEG_INFINITY; ncomp];
    for (k, x) in c.iter().enumerate() {
        lo[k % ncomp] = lo[k % ncomp].min(*x);
        hi[k % ncomp] = hi[k % ncomp].max(*x);
    }
    let show = |v: &[f64]| {
        if v.len() == 1 {
            v[0].to_string()
        } else {
            format!("({}, {}, {})", v[0], v[1], v[2])
        }
    };
    format!(" min={} max={}", show(&lo), show(&hi))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::testutil::shared_dir;

    #[test]
    fn describes_min_part() {
        let s = describe(&shared_dir().join("spec/examples/min_part.bi4")).unwrap();
        assert!(s.contains("ITEM \"PART_0000\""), "{s}");
        assert!(s.contains("val Npok"), "{s}");
        assert!(
            s.contains("arr Rhop") && s.contains("min=1000 max=1000.5"),
            "{s}"
        );
    }

    #[test]
    fn describes_triples_per_component_and_appended_items() {
        let s = describe(&shared_dir().join("spec/examples/PartOut_000.obi4")).unwrap();
        assert!(s.contains("1 appended item"), "{s}");
        assert!(s.contains("ITEM \"PART_0002\" hide"), "{s}");
        assert!(
            s.contains("arr Vel") && s.contains("min=(0.30000001192092896, 0, 0)"),
            "{s}"
        );
        assert!(describe(&shared_dir().join("no/such/file.bi4")).is_err());
    }

    /// Debugging aid: `ISPH_DUMP=file cargo test dump_env_file -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn dump_env_file() {
        if let Some(p) = std::env::var_os("ISPH_DUMP") {
            for f in std::env::split_paths(&p) {
                println!("{}", describe(&f).unwrap_or_else(|e| e.to_string()));
            }
        }
    }
}
