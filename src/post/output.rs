//! Output file naming and writing shared by the post-processing tools.

use super::error::{PostError, PostResult};
use std::path::Path;

/// `base_%04u.ext`: the PART number goes before the extension; `ext` is used when `base` has
/// none (`out/PartFluid` → `out/PartFluid_0005.vtk`). `part = None` writes `base.ext` (single
/// file input).
pub fn part_file(base: &str, part: Option<u32>, ext: &str) -> String {
    let (stem, e) = split_ext(base);
    let e = e.unwrap_or(ext);
    match part {
        Some(p) => format!("{stem}_{p:04}.{e}"),
        None => format!("{stem}.{e}"),
    }
}

/// `base.ext` unless `base` already has an extension.
pub fn with_ext(base: &str, ext: &str) -> String {
    match split_ext(base) {
        (_, Some(_)) => base.to_string(),
        (stem, None) => format!("{stem}.{ext}"),
    }
}

/// Base without its extension.
pub fn stem(base: &str) -> &str {
    split_ext(base).0
}

/// Splits the extension of the last path component (`a.b/c` has none).
fn split_ext(base: &str) -> (&str, Option<&str>) {
    let name_start = base.rfind(['/', '\\']).map_or(0, |i| i + 1);
    match base[name_start..].rfind('.') {
        Some(i) if i > 0 => {
            let at = name_start + i;
            (&base[..at], Some(&base[at + 1..]))
        }
        _ => (base, None),
    }
}

/// Writes `bytes` to `path` atomically (temporary file + rename), creating the parent folder
/// when `createdirs` is set, so a reader (ParaView watching a folder) never sees half a file.
pub fn write_file(path: &str, bytes: &[u8], createdirs: bool) -> PostResult<()> {
    let p = Path::new(path);
    if createdirs {
        if let Some(parent) = p.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent)
                .map_err(|_| PostError::file("Cannot create the directory.", path))?;
        }
    }
    crate::io::write_atomic(p, bytes).map_err(|_| PostError::file("Cannot open the file.", path))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn naming() {
        assert_eq!(
            part_file("out/PartAll", Some(5), "vtk"),
            "out/PartAll_0005.vtk"
        );
        assert_eq!(
            part_file("out/PartAll.vtk", Some(12345), "vtk"),
            "out/PartAll_12345.vtk"
        );
        assert_eq!(part_file("o.d/P", None, "csv"), "o.d/P.csv");
        assert_eq!(with_ext("out/Energy", "csv"), "out/Energy.csv");
        assert_eq!(with_ext("out/E.txt", "csv"), "out/E.txt");
        assert_eq!(stem("out/PartSel.csv"), "out/PartSel");
    }
}
