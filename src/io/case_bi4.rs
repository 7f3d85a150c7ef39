//! `Case.bi4`, GenCase's particle file (formats.md §2.3), in GenCase's exact layout.
//!
//! The layout (verified on real GenCase v5.4 output, fixtures/gencase/README.md) is the Part
//! layout with GenCase's own choices: `PeriMode` 96, `AxisDiv` 99, full-double constants, no
//! `Symmetry`/`Splitting`, and a `PART_0000` item whose values are all zero except `Npok`.
//! Writing it exactly lets our GenCase replacement produce files indistinguishable from the real one.

use super::error::{Error, Result};
use super::jbd::{display_name, rename_file, Array, ArrayData, Item, JbdFile};
use super::part::{part_from_file, PartData, PartValues, Positions, PART_CODE};
use super::run_header::RunHeader;
use std::path::Path;

/// The content of a Case.bi4: root values plus the particles in Idp order.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseBi4 {
    pub header: RunHeader,
    pub idp: Vec<u32>,
    /// Always double; a file with single-precision `Pos` is widened on read.
    pub pos: Vec<[f64; 3]>,
    pub vel: Vec<[f32; 3]>,
    pub rhop: Vec<f32>,
    /// mDBC normals, one per boundary particle (count = CaseNbound).
    pub bound_nor: Option<Vec<[f32; 3]>>,
    /// Any other arrays of `PART_0000`, in file order (none in GenCase v5.4 output; kept so an
    /// unexpected file still reads and round-trips). Written after `BoundNor`.
    pub extra: Vec<Array>,
}

impl CaseBi4 {
    /// A header with the values GenCase v5.4 always writes the same way; the caller fills in
    /// names, counts, bounding box and constants.
    pub fn gencase_header(app_name: &str, case_name: &str) -> RunHeader {
        RunHeader {
            app_name: app_name.to_string(),
            case_name: case_name.to_string(),
            peri_mode: 96,
            axis_div: 99,
            symmetry: None,
            splitting: None,
            ..RunHeader::default()
        }
    }

    pub fn read(path: &Path) -> Result<CaseBi4> {
        let f = JbdFile::read_plain(path, Some(PART_CODE))?;
        let file = display_name(path);
        Self::from_file(&f, &file)
    }

    /// [`CaseBi4::read`] on a tree already in memory (`file` only names it in errors).
    pub fn from_file(f: &JbdFile, file: &str) -> Result<CaseBi4> {
        if f.root.item("PART_0000").is_none() {
            return Err(Error::content(
                file,
                format!(
                    "item \"{}\": expected child item \"PART_0000\"",
                    f.root.name
                ),
            ));
        }
        let (header, part) = part_from_file(f, file)?;
        if header.piece != 0 || header.npiece != 1 {
            return Err(Error::content(
                file,
                format!(
                    "expected a single-piece case (Piece 0, Npiece 1), found Piece {} Npiece {}",
                    header.piece, header.npiece
                ),
            ));
        }
        if header.case_np != part.idp.len() as u64 {
            return Err(Error::content(
                file,
                format!(
                    "expected CaseNp = Npok, found CaseNp {} and {} particles",
                    header.case_np,
                    part.idp.len()
                ),
            ));
        }
        let PartData {
            idp,
            pos,
            vel,
            rhop,
            extra,
            ..
        } = part;
        let mut bound_nor = None;
        let mut rest = Vec::new();
        for a in extra {
            match a.data {
                ArrayData::Float3(v) if a.name == "BoundNor" && bound_nor.is_none() => {
                    if v.len() as u64 != header.case_nbound() {
                        return Err(Error::content(
                            file,
                            format!(
                                "item \"PART_0000\": array \"BoundNor\": expected CaseNbound = {} elements, found {}",
                                header.case_nbound(),
                                v.len()
                            ),
                        ));
                    }
                    bound_nor = Some(v)
                }
                data => rest.push(Array { data, ..a }),
            }
        }
        Ok(CaseBi4 {
            header,
            idp,
            pos: pos.to_f64(),
            vel,
            rhop,
            bound_nor,
            extra: rest,
        })
    }

    /// The tree in GenCase's layout.
    pub fn to_file(&self) -> Result<JbdFile> {
        let n = self.idp.len();
        let part = PartData {
            values: PartValues {
                npok: n as u32,
                ..PartValues::default()
            },
            idp: self.idp.clone(),
            pos: Positions::F64(self.pos.clone()),
            vel: self.vel.clone(),
            rhop: self.rhop.clone(),
            extra: Vec::new(),
        };
        let mut it: Item = part.to_item().map_err(|e| match e {
            Error::Content { msg, .. } => Error::content("Case.bi4", msg),
            e => e,
        })?;
        if let Some(nor) = &self.bound_nor {
            it.arrays
                .push(Array::new("BoundNor", ArrayData::Float3(nor.clone())));
        }
        it.arrays.extend(self.extra.iter().cloned());
        let mut root = Item::new(PART_CODE);
        self.header.put_into(&mut root);
        root.items.push(it);
        Ok(JbdFile::new(root))
    }

    /// Writes the file atomically.
    pub fn write(&self, path: &Path) -> Result<()> {
        self.to_file()
            .map_err(|e| rename_file(e, path))?
            .write(path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::testutil::{files_with_ext, scratch, shared_dir};

    #[test]
    fn gencase_fixtures_round_trip_through_struct() {
        let s = shared_dir();
        let mut files = files_with_ext(&s.join("fixtures/gencase"), &["bi4"]);
        files.extend(files_with_ext(
            &s.join("fixtures/dsph54_dambreak2d/input"),
            &["bi4"],
        ));
        assert!(files.len() >= 27, "{files:?}");
        let d = scratch("case_bi4");
        for p in &files {
            let c = CaseBi4::read(p).unwrap_or_else(|e| panic!("{e}"));
            assert!(c.header.extra.is_empty());
            assert_eq!(c.header.peri_mode, 96, "{}", p.display());
            let out = d.join("Case.bi4");
            c.write(&out).unwrap();
            let (a, b) = (std::fs::read(p).unwrap(), std::fs::read(&out).unwrap());
            assert!(a == b, "{}: bytes differ", p.display());
        }
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn built_case_equals_gencase_file() {
        let p = shared_dir().join("fixtures/gencase/motion/motion.bi4");
        let c = CaseBi4::read(&p).unwrap();
        let mut h = CaseBi4::gencase_header(&c.header.app_name, &c.header.case_name);
        let g = &c.header;
        (h.data2d, h.data2d_posy) = (g.data2d, g.data2d_posy);
        (h.case_np, h.case_nfixed, h.case_nmoving) = (g.case_np, g.case_nfixed, g.case_nmoving);
        (h.case_nfloat, h.case_nfluid) = (g.case_nfloat, g.case_nfluid);
        (h.case_pos_min, h.case_pos_max) = (g.case_pos_min, g.case_pos_max);
        (h.dp, h.h, h.b, h.rhop0, h.gamma) = (g.dp, g.h, g.b, g.rhop0, g.gamma);
        (h.mass_bound, h.mass_fluid) = (g.mass_bound, g.mass_fluid);
        assert_eq!(&h, g);
        let built = CaseBi4 { header: h, ..c };
        assert_eq!(
            built.to_file().unwrap().to_bytes().unwrap(),
            std::fs::read(&p).unwrap()
        );
    }

    #[test]
    fn bound_nor_and_extra_arrays_round_trip() {
        let p = shared_dir().join("fixtures/gencase/motion/motion.bi4");
        let mut c = CaseBi4::read(&p).unwrap();
        let nb = c.header.case_nbound() as usize;
        c.bound_nor = Some(vec![[0.0, 0.0, 1.0]; nb]);
        c.extra
            .push(Array::new("Flag", ArrayData::UChar(vec![1; c.idp.len()])));
        let d = scratch("case_nor");
        let out = d.join("c.bi4");
        c.write(&out).unwrap();
        assert_eq!(CaseBi4::read(&out).unwrap(), c);
        c.bound_nor = Some(vec![[0.0; 3]; nb + 1]);
        c.write(&out).unwrap();
        let e = CaseBi4::read(&out).unwrap_err().to_string();
        assert!(e.contains("BoundNor") && e.contains("CaseNbound"), "{e}");
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn part_file_is_not_a_case() {
        let p = shared_dir().join("fixtures/dsph54_dambreak2d/output/data/Part_0010.bi4");
        let e = CaseBi4::read(&p).unwrap_err().to_string();
        assert!(e.contains("PART_0000"), "{e}");
    }
}
