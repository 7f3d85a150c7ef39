//! `PartInfo.ibi4`: per-PART run information, an appendable file (formats.md §3.5).
//!
//! Created at PART 0 with the Part root values, then one hidden `PART_%04u` item with the
//! PART values (no arrays) is appended per PART, so a crash mid-run keeps every PART so far.

use super::error::{Error, Result};
use super::jbd::{append_item_checked, display_name, Item, JbdFile};
use super::part::{PartValues, PART_CODE};
use super::run_header::RunHeader;
use std::path::Path;

/// Header file code (the root item itself is named `JPartDataBi4`).
pub const PARTINFO_CODE: &str = "JPartDataBi4_Info";
/// File name inside the data folder.
pub const PARTINFO_FILE: &str = "PartInfo.ibi4";

/// The whole content of a PartInfo file.
#[derive(Debug, Clone, PartialEq)]
pub struct PartInfo {
    /// Root values (with the real RunCode and Date: PartInfo ignores `-nortimes`).
    pub header: RunHeader,
    pub parts: Vec<PartValues>,
}

fn root_item(header: &RunHeader) -> Item {
    let mut root = Item::new(PART_CODE);
    header.put_into(&mut root);
    root
}

fn entry_item(part: &PartValues) -> Item {
    let mut it = part.to_item();
    it.hide = true;
    it
}

impl PartInfo {
    pub fn read(path: &Path) -> Result<PartInfo> {
        let f = JbdFile::read(path, Some(PARTINFO_CODE))?;
        Self::from_file(&f, &display_name(path))
    }

    /// [`PartInfo::read`] on a tree already in memory (`file` only names it in errors).
    pub fn from_file(f: &JbdFile, file: &str) -> Result<PartInfo> {
        let header = RunHeader::from_item(&f.root, file)?;
        let parts = f
            .appended
            .iter()
            .map(|it| {
                if !it.arrays.is_empty() || !it.items.is_empty() {
                    return Err(Error::content(
                        file,
                        format!(
                            "item \"{}\": expected values only, found arrays or items",
                            it.name
                        ),
                    ));
                }
                PartValues::from_item(it, file)
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(PartInfo { header, parts })
    }

    pub fn to_file(&self) -> JbdFile {
        let mut f = JbdFile::new(root_item(&self.header));
        f.code = PARTINFO_CODE.to_string();
        f.appended = self.parts.iter().map(entry_item).collect();
        f
    }

    /// Writes the whole file atomically.
    pub fn write(&self, path: &Path) -> Result<()> {
        self.to_file().write(path)
    }

    /// Starts a new file holding only the root values (at PART 0, before its entry).
    pub fn create(path: &Path, header: &RunHeader) -> Result<()> {
        PartInfo {
            header: header.clone(),
            parts: Vec::new(),
        }
        .write(path)
    }

    /// Appends the entry of one PART (see [`crate::io::jbd::append_item`] for the atomicity choice).
    pub fn append(path: &Path, part: &PartValues) -> Result<()> {
        append_item_checked(path, &entry_item(part), Some(PARTINFO_CODE))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::testutil::{files_with_ext, scratch, shared_dir};

    #[test]
    fn real_and_example_partinfo_round_trip() {
        let files: Vec<_> = files_with_ext(&shared_dir(), &["ibi4"])
            .into_iter()
            .filter(|p| display_name(p) == PARTINFO_FILE)
            .collect();
        assert!(files.len() >= 2, "{files:?}");
        let d = scratch("partinfo");
        for p in &files {
            let pi = PartInfo::read(p).unwrap_or_else(|e| panic!("{e}"));
            let out = d.join(PARTINFO_FILE);
            pi.write(&out).unwrap();
            assert!(
                std::fs::read(p).unwrap() == std::fs::read(&out).unwrap(),
                "{}",
                p.display()
            );
            // Building it incrementally gives the same bytes.
            let inc = d.join("inc.ibi4");
            PartInfo::create(&inc, &pi.header).unwrap();
            for part in &pi.parts {
                PartInfo::append(&inc, part).unwrap();
            }
            assert!(
                std::fs::read(p).unwrap() == std::fs::read(&inc).unwrap(),
                "{}",
                p.display()
            );
        }
        let real = PartInfo::read(
            &shared_dir().join("fixtures/dsph54_dambreak2d/output/data/PartInfo.ibi4"),
        )
        .unwrap();
        assert_eq!(real.parts.len(), 201);
        assert_eq!(real.parts[200].cpart, 200);
        let _ = std::fs::remove_dir_all(&d);
    }
}
