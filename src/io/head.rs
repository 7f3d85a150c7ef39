//! `Part_Head.ibi4`, the header of a run (formats.md §3.4).
//!
//! PartVTK refuses an output folder without it and DualSPHysics needs it to restart, so the
//! project writes it once per run; its mk blocks must match the case XML.

use super::block::BlockKind;
use super::error::{Error, Result};
use super::fields::{put_extra, Fields};
use super::jbd::{display_name, Item, JbdFile, Value};
use std::path::Path;

/// File code and root item name.
pub const HEAD_CODE: &str = "JPartDataHead";
/// `FmtVersion` DualSPHysics v5.4 writes.
pub const HEAD_FMT_VERSION: u32 = 180324;
/// File name inside the data folder.
pub const HEAD_FILE: &str = "Part_Head.ibi4";

/// One mk block as stored in Part_Head (no `Begin`: readers accumulate `count`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HeadMkBlock {
    pub kind: BlockKind,
    /// Global mk.
    pub mk: u32,
    /// mkbound or mkfluid.
    pub mk_type: u32,
    pub count: u32,
}

/// Root values of Part_Head.ibi4 in file order, plus the mk blocks.
#[derive(Debug, Clone, PartialEq)]
pub struct PartHead {
    pub fmt_version: u32,
    pub app_name: String,
    pub date: String,
    pub run_code: String,
    pub case_name: String,
    pub data2d: bool,
    pub data2d_posy: f64,
    pub npiece: u32,
    pub first_part: u32,
    pub case_pos_min: [f64; 3],
    pub case_pos_max: [f64; 3],
    pub np_dynamic: bool,
    pub reuse_ids: bool,
    pub map_pos_min: [f64; 3],
    pub map_pos_max: [f64; 3],
    pub peri_mode: i32,
    pub peri_xinc: [f64; 3],
    pub peri_yinc: [f64; 3],
    pub peri_zinc: [f64; 3],
    /// 1 artificial, 2 laminar+SPS, 3 laminar.
    pub visco_type: u32,
    pub visco_value: f32,
    pub visco_bound_factor: f32,
    pub symmetry: bool,
    pub splitting: bool,
    pub dp: f64,
    pub h: f64,
    pub b: f64,
    pub gamma: f64,
    /// Stored as `RhopZero` (not `Rhop0` as in Part files).
    pub rhop_zero: f64,
    pub mass_bound: f64,
    pub mass_fluid: f64,
    pub gravity: [f32; 3],
    pub case_np: u64,
    pub case_nfixed: u64,
    pub case_nmoving: u64,
    pub case_nfloat: u64,
    pub case_nfluid: u64,
    /// Unknown root values, written after the known ones.
    pub extra: Vec<(String, Value)>,
    pub mk_blocks: Vec<HeadMkBlock>,
}

impl PartHead {
    /// Builds the run header from the values shared with the Part files, so both files carry
    /// identical constants (PartVTK may take `B`/`Gamma`/`RhopZero` from either; formats.md
    /// §5.1). Date and RunCode should be the real ones (Part_Head ignores `-nortimes`).
    #[allow(clippy::too_many_arguments)]
    pub fn from_run(
        h: &super::run_header::RunHeader,
        first_part: u32,
        visco_type: u32,
        visco_value: f32,
        visco_bound_factor: f32,
        gravity: [f32; 3],
        mk_blocks: Vec<HeadMkBlock>,
    ) -> PartHead {
        PartHead {
            fmt_version: HEAD_FMT_VERSION,
            app_name: h.app_name.clone(),
            date: h.date.clone(),
            run_code: h.run_code.clone(),
            case_name: h.case_name.clone(),
            data2d: h.data2d,
            data2d_posy: h.data2d_posy.unwrap_or(0.0),
            npiece: h.npiece,
            first_part,
            case_pos_min: h.case_pos_min,
            case_pos_max: h.case_pos_max,
            np_dynamic: h.np_dynamic.unwrap_or(false),
            reuse_ids: h.reuse_ids.unwrap_or(false),
            map_pos_min: h.map_pos_min,
            map_pos_max: h.map_pos_max,
            peri_mode: h.peri_mode,
            peri_xinc: h.peri_xinc,
            peri_yinc: h.peri_yinc,
            peri_zinc: h.peri_zinc,
            visco_type,
            visco_value,
            visco_bound_factor,
            symmetry: h.symmetry.unwrap_or(false),
            splitting: h.splitting.unwrap_or(false),
            dp: h.dp,
            h: h.h,
            b: h.b,
            gamma: h.gamma,
            rhop_zero: h.rhop0,
            mass_bound: h.mass_bound,
            mass_fluid: h.mass_fluid,
            gravity,
            case_np: h.case_np,
            case_nfixed: h.case_nfixed,
            case_nmoving: h.case_nmoving,
            case_nfloat: h.case_nfloat,
            case_nfluid: h.case_nfluid,
            extra: Vec::new(),
            mk_blocks,
        }
    }

    pub fn read(path: &Path) -> Result<PartHead> {
        let f = JbdFile::read_plain(path, Some(HEAD_CODE))?;
        Self::from_root(&f.root, &display_name(path))
    }

    pub fn from_root(root: &Item, file: &str) -> Result<PartHead> {
        let mut f = Fields::new(root, file);
        let mut h = PartHead {
            fmt_version: f.req("FmtVersion")?,
            app_name: f.req("AppName")?,
            date: f.req("Date")?,
            run_code: f.req("RunCode")?,
            case_name: f.req("CaseName")?,
            data2d: f.req("Data2d")?,
            data2d_posy: f.req("Data2dPosY")?,
            npiece: f.req("Npiece")?,
            first_part: f.req("FirstPart")?,
            case_pos_min: f.req("CasePosMin")?,
            case_pos_max: f.req("CasePosMax")?,
            np_dynamic: f.req("NpDynamic")?,
            reuse_ids: f.req("ReuseIds")?,
            map_pos_min: f.req("MapPosMin")?,
            map_pos_max: f.req("MapPosMax")?,
            peri_mode: f.req("PeriMode")?,
            peri_xinc: f.req("PeriXinc")?,
            peri_yinc: f.req("PeriYinc")?,
            peri_zinc: f.req("PeriZinc")?,
            visco_type: f.req("ViscoType")?,
            visco_value: f.req("ViscoValue")?,
            visco_bound_factor: f.req("ViscoBoundFactor")?,
            symmetry: f.req("Symmetry")?,
            splitting: f.req("Splitting")?,
            dp: f.req("Dp")?,
            h: f.req("H")?,
            b: f.req("B")?,
            gamma: f.req("Gamma")?,
            rhop_zero: f.req("RhopZero")?,
            mass_bound: f.req("MassBound")?,
            mass_fluid: f.req("MassFluid")?,
            gravity: f.req("Gravity")?,
            case_np: f.req("CaseNp")?,
            case_nfixed: f.req("CaseNfixed")?,
            case_nmoving: f.req("CaseNmoving")?,
            case_nfloat: f.req("CaseNfloat")?,
            case_nfluid: f.req("CaseNfluid")?,
            extra: Vec::new(),
            mk_blocks: Vec::new(),
        };
        h.extra = f.rest();
        let blocks = root.item("MkBlocks").ok_or_else(|| {
            Error::content(
                file,
                format!("item \"{}\": expected child item \"MkBlocks\"", root.name),
            )
        })?;
        let mut bf = Fields::new(blocks, file);
        let count: u32 = bf.req("Count")?;
        for k in 0..count {
            let name = format!("MkBlock_{k:03}");
            let b = blocks.item(&name).ok_or_else(|| {
                Error::content(
                    file,
                    format!("item \"MkBlocks\": expected child item \"{name}\" (Count = {count})"),
                )
            })?;
            let mut f = Fields::new(b, file);
            let t: String = f.req("Type")?;
            let kind = BlockKind::from_head_name(&t).ok_or_else(|| {
                Error::content(
                    file,
                    format!("item \"{name}\": expected Type Fixed, Moving, Floating or Fluid, found \"{t}\""),
                )
            })?;
            h.mk_blocks.push(HeadMkBlock {
                kind,
                mk: f.req("Mk")?,
                mk_type: f.req("MkType")?,
                count: f.req("Count")?,
            });
        }
        Ok(h)
    }

    pub fn to_file(&self) -> JbdFile {
        let mut r = Item::new(HEAD_CODE);
        r.put("FmtVersion", self.fmt_version);
        r.put("AppName", self.app_name.as_str());
        r.put("Date", self.date.as_str());
        r.put("RunCode", self.run_code.as_str());
        r.put("CaseName", self.case_name.as_str());
        r.put("Data2d", self.data2d);
        r.put("Data2dPosY", self.data2d_posy);
        r.put("Npiece", self.npiece);
        r.put("FirstPart", self.first_part);
        r.put("CasePosMin", self.case_pos_min);
        r.put("CasePosMax", self.case_pos_max);
        r.put("NpDynamic", self.np_dynamic);
        r.put("ReuseIds", self.reuse_ids);
        r.put("MapPosMin", self.map_pos_min);
        r.put("MapPosMax", self.map_pos_max);
        r.put("PeriMode", self.peri_mode);
        r.put("PeriXinc", self.peri_xinc);
        r.put("PeriYinc", self.peri_yinc);
        r.put("PeriZinc", self.peri_zinc);
        r.put("ViscoType", self.visco_type);
        r.put("ViscoValue", self.visco_value);
        r.put("ViscoBoundFactor", self.visco_bound_factor);
        r.put("Symmetry", self.symmetry);
        r.put("Splitting", self.splitting);
        r.put("Dp", self.dp);
        r.put("H", self.h);
        r.put("B", self.b);
        r.put("Gamma", self.gamma);
        r.put("RhopZero", self.rhop_zero);
        r.put("MassBound", self.mass_bound);
        r.put("MassFluid", self.mass_fluid);
        r.put("Gravity", self.gravity);
        r.put("CaseNp", self.case_np);
        r.put("CaseNfixed", self.case_nfixed);
        r.put("CaseNmoving", self.case_nmoving);
        r.put("CaseNfloat", self.case_nfloat);
        r.put("CaseNfluid", self.case_nfluid);
        put_extra(&mut r, &self.extra);
        let mut blocks = Item::new("MkBlocks");
        blocks.put("Count", self.mk_blocks.len() as u32);
        for (k, b) in self.mk_blocks.iter().enumerate() {
            let mut it = Item::new(&format!("MkBlock_{k:03}"));
            it.put("Type", b.kind.head_name());
            it.put("Mk", b.mk);
            it.put("MkType", b.mk_type);
            it.put("Count", b.count);
            blocks.items.push(it);
        }
        r.items.push(blocks);
        JbdFile::new(r)
    }

    /// Writes the file atomically (normally `<data>/Part_Head.ibi4`).
    pub fn write(&self, path: &Path) -> Result<()> {
        self.to_file().write(path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::testutil::{files_with_ext, scratch, shared_dir};

    #[test]
    fn every_part_head_round_trips_through_struct() {
        let files: Vec<_> = files_with_ext(&shared_dir(), &["ibi4"])
            .into_iter()
            .filter(|p| display_name(p) == HEAD_FILE)
            .collect();
        assert!(files.len() >= 3, "{files:?}");
        let d = scratch("head");
        for p in &files {
            let h = PartHead::read(p).unwrap_or_else(|e| panic!("{e}"));
            assert!(h.extra.is_empty());
            let out = d.join(HEAD_FILE);
            h.write(&out).unwrap();
            assert!(
                std::fs::read(p).unwrap() == std::fs::read(&out).unwrap(),
                "{}",
                p.display()
            );
        }
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn head_from_run_matches_real_file() {
        let d = shared_dir().join("fixtures/dsph54_dambreak2d/output/data");
        let real = PartHead::read(&d.join(HEAD_FILE)).unwrap();
        // PartInfo carries the real RunCode/Date, like Part_Head.
        let info = crate::io::partinfo::PartInfo::read(&d.join("PartInfo.ibi4")).unwrap();
        let built = PartHead::from_run(
            &info.header,
            0,
            real.visco_type,
            real.visco_value,
            real.visco_bound_factor,
            real.gravity,
            real.mk_blocks.clone(),
        );
        assert_eq!(built, real);
    }

    #[test]
    fn real_head_blocks() {
        let p = shared_dir().join("fixtures/dsph54_dambreak2d/output/data/Part_Head.ibi4");
        let h = PartHead::read(&p).unwrap();
        assert_eq!(h.fmt_version, HEAD_FMT_VERSION);
        assert_eq!(
            h.mk_blocks,
            vec![
                HeadMkBlock {
                    kind: BlockKind::Fixed,
                    mk: 10,
                    mk_type: 0,
                    count: 1001
                },
                HeadMkBlock {
                    kind: BlockKind::Fluid,
                    mk: 1,
                    mk_type: 0,
                    count: 20000
                },
            ]
        );
    }
}
