//! `PartOut_%03u.obi4`: particles excluded from the simulation, an appendable file
//! (formats.md §3.6), read by PartVTKOut.
//!
//! DualSPHysics creates it at start even when nothing is ever excluded, and appends a hidden
//! `PART_%04u` item only for PARTs that excluded particles; we do the same.

use super::error::{Error, Result};
use super::fields::{put_extra, Fields};
use super::jbd::{append_item_checked, display_name, Array, ArrayData, Item, JbdFile, Value};
use super::part::{part_item_name, Positions};
use std::path::Path;

/// File code and root item name.
pub const PARTOUT_CODE: &str = "JPartOutBi4";
/// `FmtVersion` DualSPHysics v5.4 writes.
pub const PARTOUT_FMT_VERSION: u32 = 180320;
/// Exclusion reasons (`Motive` array).
pub const MOTIVE_POSITION: u8 = 1;
pub const MOTIVE_DENSITY: u8 = 2;
pub const MOTIVE_MOVEMENT: u8 = 3;

/// `PartOut_%03u.obi4` for file (block) number `block`.
pub fn partout_file_name(block: u32) -> String {
    format!("PartOut_{block:03}.obi4")
}

/// DualSPHysics' rollover rule: start block+1 when the current file already holds at least
/// 500 000 excluded particles and adding `adding` would pass 2 500 000.
pub fn partout_needs_new_block(in_file: u64, adding: u64) -> bool {
    in_file >= 500_000 && in_file + adding > 2_500_000
}

/// Root values of a PartOut file, in file order.
#[derive(Debug, Clone, PartialEq)]
pub struct PartOutHeader {
    pub piece: u32,
    pub npiece: u32,
    pub run_code: String,
    pub date: String,
    pub app_name: String,
    pub data2d: bool,
    pub fmt_version: u32,
    pub block: u32,
    pub map_pos_min: [f64; 3],
    pub map_pos_max: [f64; 3],
    /// Density exclusion limits (0/0 when there are none).
    pub rhop_min: f32,
    pub rhop_max: f32,
    pub case_np: u64,
    pub case_nfixed: u64,
    pub case_nmoving: u64,
    pub case_nfloat: u64,
    pub case_nfluid: u64,
    pub extra: Vec<(String, Value)>,
}

/// Particles excluded during one PART.
#[derive(Debug, Clone, PartialEq)]
pub struct PartOutEntry {
    pub cpart: u32,
    pub time_step: f64,
    pub idp: Vec<u32>,
    pub pos: Positions,
    pub vel: Vec<[f32; 3]>,
    pub rhop: Vec<f32>,
    /// One of the `MOTIVE_*` codes per particle.
    pub motive: Vec<u8>,
}

/// The whole content of a PartOut file.
#[derive(Debug, Clone, PartialEq)]
pub struct PartOut {
    pub header: PartOutHeader,
    pub entries: Vec<PartOutEntry>,
}

impl PartOutHeader {
    /// The PartOut root for file `block` of a run described by `h` (RunCode/Date as in the
    /// Part files, i.e. subject to `-nortimes`).
    pub fn from_run(
        h: &super::run_header::RunHeader,
        block: u32,
        rhop_min: f32,
        rhop_max: f32,
    ) -> Self {
        PartOutHeader {
            piece: h.piece,
            npiece: h.npiece,
            run_code: h.run_code.clone(),
            date: h.date.clone(),
            app_name: h.app_name.clone(),
            data2d: h.data2d,
            fmt_version: PARTOUT_FMT_VERSION,
            block,
            map_pos_min: h.map_pos_min,
            map_pos_max: h.map_pos_max,
            rhop_min,
            rhop_max,
            case_np: h.case_np,
            case_nfixed: h.case_nfixed,
            case_nmoving: h.case_nmoving,
            case_nfloat: h.case_nfloat,
            case_nfluid: h.case_nfluid,
            extra: Vec::new(),
        }
    }

    fn from_root(root: &Item, file: &str) -> Result<PartOutHeader> {
        let mut f = Fields::new(root, file);
        let h = PartOutHeader {
            piece: f.req("Piece")?,
            npiece: f.req("Npiece")?,
            run_code: f.req("RunCode")?,
            date: f.req("Date")?,
            app_name: f.req("AppName")?,
            data2d: f.req("Data2d")?,
            fmt_version: f.req("FmtVersion")?,
            block: f.req("Block")?,
            map_pos_min: f.req("MapPosMin")?,
            map_pos_max: f.req("MapPosMax")?,
            rhop_min: f.req("RhopMin")?,
            rhop_max: f.req("RhopMax")?,
            case_np: f.req("CaseNp")?,
            case_nfixed: f.req("CaseNfixed")?,
            case_nmoving: f.req("CaseNmoving")?,
            case_nfloat: f.req("CaseNfloat")?,
            case_nfluid: f.req("CaseNfluid")?,
            extra: Vec::new(),
        };
        Ok(PartOutHeader {
            extra: f.rest(),
            ..h
        })
    }

    fn to_root(&self) -> Item {
        let mut r = Item::new(PARTOUT_CODE);
        r.put("Piece", self.piece);
        r.put("Npiece", self.npiece);
        r.put("RunCode", self.run_code.as_str());
        r.put("Date", self.date.as_str());
        r.put("AppName", self.app_name.as_str());
        r.put("Data2d", self.data2d);
        r.put("FmtVersion", self.fmt_version);
        r.put("Block", self.block);
        r.put("MapPosMin", self.map_pos_min);
        r.put("MapPosMax", self.map_pos_max);
        r.put("RhopMin", self.rhop_min);
        r.put("RhopMax", self.rhop_max);
        r.put("CaseNp", self.case_np);
        r.put("CaseNfixed", self.case_nfixed);
        r.put("CaseNmoving", self.case_nmoving);
        r.put("CaseNfloat", self.case_nfloat);
        r.put("CaseNfluid", self.case_nfluid);
        put_extra(&mut r, &self.extra);
        r
    }
}

impl PartOutEntry {
    fn from_item(it: &Item, file: &str) -> Result<PartOutEntry> {
        let mut f = Fields::new(it, file);
        let cpart: u32 = f.req("Cpart")?;
        let time_step: f64 = f.req("TimeStep")?;
        let nout: u32 = f.req("Nout")?;
        let rest = f.rest();
        let bad = |msg: String| Error::content(file, format!("item \"{}\": {msg}", it.name));
        if let Some((n, _)) = rest.first() {
            return Err(bad(format!("unexpected value \"{n}\"")));
        }
        let miss = |n: &str, t: &str| bad(format!("expected array \"{n}\" of type {t}"));
        let e = PartOutEntry {
            cpart,
            time_step,
            idp: it
                .array_u32("Idp")
                .ok_or_else(|| miss("Idp", "uint"))?
                .to_vec(),
            pos: Positions::from_item(it).ok_or_else(|| miss("Pos", "float3 (or Posd)"))?,
            vel: it
                .array_f32x3("Vel")
                .ok_or_else(|| miss("Vel", "float3"))?
                .to_vec(),
            rhop: it
                .array_f32("Rhop")
                .ok_or_else(|| miss("Rhop", "float"))?
                .to_vec(),
            motive: it
                .array_u8("Motive")
                .ok_or_else(|| miss("Motive", "uchar"))?
                .to_vec(),
        };
        if it.arrays.len() != 5 {
            return Err(bad(format!("expected 5 arrays, found {}", it.arrays.len())));
        }
        e.check_len(nout as usize).map_err(bad)?;
        Ok(e)
    }

    fn check_len(&self, n: usize) -> std::result::Result<(), String> {
        for (name, len) in [
            ("Idp", self.idp.len()),
            ("Pos", self.pos.len()),
            ("Vel", self.vel.len()),
            ("Rhop", self.rhop.len()),
            ("Motive", self.motive.len()),
        ] {
            if len != n {
                return Err(format!(
                    "array \"{name}\": expected Nout = {n} elements, found {len}"
                ));
            }
        }
        Ok(())
    }

    fn to_item(&self) -> Result<Item> {
        let n = self.idp.len();
        self.check_len(n).map_err(|m| {
            Error::content(
                PARTOUT_CODE,
                format!("item \"{}\": {m}", part_item_name(self.cpart)),
            )
        })?;
        let mut it = Item::new(&part_item_name(self.cpart));
        it.hide = true;
        it.put("Cpart", self.cpart);
        it.put("TimeStep", self.time_step);
        it.put("Nout", n as u32);
        it.arrays
            .push(Array::new("Idp", ArrayData::UInt(self.idp.clone())));
        it.arrays.push(self.pos.to_array());
        it.arrays
            .push(Array::new("Vel", ArrayData::Float3(self.vel.clone())));
        it.arrays
            .push(Array::new("Rhop", ArrayData::Float(self.rhop.clone())));
        it.arrays
            .push(Array::new("Motive", ArrayData::UChar(self.motive.clone())));
        Ok(it)
    }
}

impl PartOut {
    pub fn read(path: &Path) -> Result<PartOut> {
        let f = JbdFile::read(path, Some(PARTOUT_CODE))?;
        Self::from_file(&f, &display_name(path))
    }

    /// [`PartOut::read`] on a tree already in memory (`file` only names it in errors).
    pub fn from_file(f: &JbdFile, file: &str) -> Result<PartOut> {
        Ok(PartOut {
            header: PartOutHeader::from_root(&f.root, file)?,
            entries: f
                .appended
                .iter()
                .map(|it| PartOutEntry::from_item(it, file))
                .collect::<Result<_>>()?,
        })
    }

    pub fn to_file(&self) -> Result<JbdFile> {
        let mut f = JbdFile::new(self.header.to_root());
        f.appended = self
            .entries
            .iter()
            .map(PartOutEntry::to_item)
            .collect::<Result<_>>()?;
        Ok(f)
    }

    /// Writes the whole file atomically.
    pub fn write(&self, path: &Path) -> Result<()> {
        self.to_file()
            .map_err(|e| super::jbd::rename_file(e, path))?
            .write(path)
    }

    /// Starts a file with only the root values (at the start of a run).
    pub fn create(path: &Path, header: &PartOutHeader) -> Result<()> {
        JbdFile::new(header.to_root()).write(path)
    }

    /// Appends the particles excluded during one PART (nothing to do when there are none,
    /// as in DualSPHysics; see [`crate::io::jbd::append_item`] for the atomicity choice).
    pub fn append(path: &Path, entry: &PartOutEntry) -> Result<()> {
        if entry.idp.is_empty() {
            return Ok(());
        }
        let it = entry
            .to_item()
            .map_err(|e| super::jbd::rename_file(e, path))?;
        append_item_checked(path, &it, Some(PARTOUT_CODE))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::testutil::{files_with_ext, scratch, shared_dir};

    #[test]
    fn every_partout_round_trips_through_struct() {
        let files = files_with_ext(&shared_dir(), &["obi4"]);
        assert!(files.len() >= 3, "{files:?}");
        let d = scratch("partout");
        for p in &files {
            let po = PartOut::read(p).unwrap_or_else(|e| panic!("{e}"));
            let out = d.join("out.obi4");
            po.write(&out).unwrap();
            let orig = std::fs::read(p).unwrap();
            assert!(orig == std::fs::read(&out).unwrap(), "{}", p.display());
            let inc = d.join("inc.obi4");
            PartOut::create(&inc, &po.header).unwrap();
            for e in &po.entries {
                PartOut::append(&inc, e).unwrap();
            }
            assert!(orig == std::fs::read(&inc).unwrap(), "{}", p.display());
        }
        let real = PartOut::read(
            &shared_dir().join("fixtures/dsph54_dambreak2d/output/data/PartOut_000.obi4"),
        )
        .unwrap();
        let total: usize = real.entries.iter().map(|e| e.idp.len()).sum();
        assert_eq!(total, 561);
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn header_from_run_matches_real_file() {
        let d = shared_dir().join("fixtures/dsph54_dambreak2d/output/data");
        let real = PartOut::read(&d.join("PartOut_000.obi4")).unwrap();
        let (h, _) = crate::io::part::read_part(&d.join("Part_0000.bi4")).unwrap();
        assert_eq!(PartOutHeader::from_run(&h, 0, 700.0, 1300.0), real.header);
    }

    #[test]
    fn rollover_rule() {
        assert!(!partout_needs_new_block(499_999, 3_000_000));
        assert!(partout_needs_new_block(500_000, 2_000_001));
        assert!(!partout_needs_new_block(500_000, 2_000_000));
    }
}
