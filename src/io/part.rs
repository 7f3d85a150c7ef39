//! `Part_%04u.bi4`: the particle state DualSPHysics saves at every PART (formats.md §3.2).
//!
//! Values DualSPHysics writes only in some runs (Symplectic, DEM, info output, GPU) are
//! `Option`s, and anything unknown is kept in `extra`, so a real file read into [`PartData`]
//! and written back is byte-identical while new output can be produced from typed fields.

use super::error::{Error, Result};
use super::fields::{put_extra, put_opt, Fields};
use super::jbd::{display_name, rename_file, Array, ArrayData, Item, JbdFile, Value};
use super::run_header::RunHeader;
use std::path::{Path, PathBuf};

/// File code and root item name of Part files (and of PartInfo's root item).
pub const PART_CODE: &str = "JPartDataBi4";

/// `Part_%04u.bi4` (more digits above 9999, as DualSPHysics).
pub fn part_file_name(cpart: u32) -> String {
    format!("Part_{cpart:04}.bi4")
}

/// `PART_%04u`, the name of the item holding one PART.
pub fn part_item_name(cpart: u32) -> String {
    format!("PART_{cpart:04}")
}

/// Positions as stored: `Pos` (float3, DualSPHysics' default) or `Posd` (double3).
#[derive(Debug, Clone, PartialEq)]
pub enum Positions {
    F32(Vec<[f32; 3]>),
    F64(Vec<[f64; 3]>),
}

impl Positions {
    pub fn len(&self) -> usize {
        match self {
            Positions::F32(v) => v.len(),
            Positions::F64(v) => v.len(),
        }
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Positions widened to double.
    pub fn to_f64(&self) -> Vec<[f64; 3]> {
        match self {
            Positions::F32(v) => v
                .iter()
                .map(|p| [p[0] as f64, p[1] as f64, p[2] as f64])
                .collect(),
            Positions::F64(v) => v.clone(),
        }
    }
    pub(crate) fn to_array(&self) -> Array {
        match self {
            Positions::F32(v) => Array::new("Pos", ArrayData::Float3(v.clone())),
            Positions::F64(v) => Array::new("Posd", ArrayData::Double3(v.clone())),
        }
    }
    /// Takes `Pos` or `Posd` from an item (DualSPHysics tests `Pos` first).
    pub(crate) fn from_item(it: &Item) -> Option<Positions> {
        if let Some(p) = it.array_f32x3("Pos") {
            return Some(Positions::F32(p.to_vec()));
        }
        it.array_f64x3("Posd").map(|p| Positions::F64(p.to_vec()))
    }
}

/// GPU-only allocation counters of the info values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct GpuAlloc {
    pub nctalloc: i64,
    pub nctused: i64,
    pub npalloc: i64,
    pub npused: i64,
}

/// The *info* values of a PART (written when info output is on, DualSPHysics' default).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PartInfoValues {
    pub dtmean: f64,
    pub dtmin: f64,
    pub dtmax: f64,
    /// Only with a fixed-dt file.
    pub dterror: Option<f64>,
    pub timesim: f64,
    pub nct: u32,
    pub nctsize: u32,
    pub npsim: u32,
    pub npsize: u32,
    pub npnormal: u32,
    pub npsave: u32,
    pub npnew: u32,
    pub noutpos: u32,
    pub noutrho: u32,
    pub noutmov: u32,
    pub npbin: u32,
    pub npbout: u32,
    pub npf: u32,
    pub npbper: u32,
    pub npfper: u32,
    pub cpualloc: i64,
    pub gpu: Option<GpuAlloc>,
}

/// Values of the `PART_%04u` item, shared by Part files and PartInfo entries.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PartValues {
    pub cpart: u32,
    pub time_step: f64,
    pub npok: u32,
    pub nout: u32,
    pub step: u32,
    /// 0 unless DualSPHysics ran with `-nortimes:0` (real in PartInfo).
    pub run_time: f64,
    pub domain_min: [f64; 3],
    pub domain_max: [f64; 3],
    pub np_total: Option<u64>,
    pub id_max: Option<u64>,
    pub symplectic_dt_pre: Option<f64>,
    pub dem_dt_force: Option<f64>,
    pub info: Option<PartInfoValues>,
    /// Unknown values, in file order, written after the known ones.
    pub extra: Vec<(String, Value)>,
}

impl PartValues {
    /// Reads the values of a `PART_%04u` item.
    pub fn from_item(it: &Item, file: &str) -> Result<PartValues> {
        let mut f = Fields::new(it, file);
        let mut v = PartValues {
            cpart: f.req("Cpart")?,
            time_step: f.req("TimeStep")?,
            npok: f.req("Npok")?,
            nout: f.req("Nout")?,
            step: f.req("Step")?,
            run_time: f.req("RunTime")?,
            domain_min: f.req("DomainMin")?,
            domain_max: f.req("DomainMax")?,
            np_total: f.opt("NpTotal")?,
            id_max: f.opt("IdMax")?,
            symplectic_dt_pre: f.opt("SymplecticDtPre")?,
            dem_dt_force: f.opt("DemDtForce")?,
            info: None,
            extra: Vec::new(),
        };
        if let Some(dtmean) = f.opt("dtmean")? {
            v.info = Some(PartInfoValues {
                dtmean,
                dtmin: f.req("dtmin")?,
                dtmax: f.req("dtmax")?,
                dterror: f.opt("dterror")?,
                timesim: f.req("timesim")?,
                nct: f.req("nct")?,
                nctsize: f.req("nctsize")?,
                npsim: f.req("npsim")?,
                npsize: f.req("npsize")?,
                npnormal: f.req("npnormal")?,
                npsave: f.req("npsave")?,
                npnew: f.req("npnew")?,
                noutpos: f.req("noutpos")?,
                noutrho: f.req("noutrho")?,
                noutmov: f.req("noutmov")?,
                npbin: f.req("npbin")?,
                npbout: f.req("npbout")?,
                npf: f.req("npf")?,
                npbper: f.req("npbper")?,
                npfper: f.req("npfper")?,
                cpualloc: f.req("cpualloc")?,
                gpu: match f.opt("nctalloc")? {
                    None => None,
                    Some(nctalloc) => Some(GpuAlloc {
                        nctalloc,
                        nctused: f.req("nctused")?,
                        npalloc: f.req("npalloc")?,
                        npused: f.req("npused")?,
                    }),
                },
            });
        }
        v.extra = f.rest();
        Ok(v)
    }

    /// Writes the values into `it` in DualSPHysics' order.
    pub fn put_into(&self, it: &mut Item) {
        it.put("Cpart", self.cpart);
        it.put("TimeStep", self.time_step);
        it.put("Npok", self.npok);
        it.put("Nout", self.nout);
        it.put("Step", self.step);
        it.put("RunTime", self.run_time);
        it.put("DomainMin", self.domain_min);
        it.put("DomainMax", self.domain_max);
        put_opt(it, "NpTotal", self.np_total);
        put_opt(it, "IdMax", self.id_max);
        put_opt(it, "SymplecticDtPre", self.symplectic_dt_pre);
        put_opt(it, "DemDtForce", self.dem_dt_force);
        if let Some(i) = &self.info {
            it.put("dtmean", i.dtmean);
            it.put("dtmin", i.dtmin);
            it.put("dtmax", i.dtmax);
            put_opt(it, "dterror", i.dterror);
            it.put("timesim", i.timesim);
            for (n, x) in [
                ("nct", i.nct),
                ("nctsize", i.nctsize),
                ("npsim", i.npsim),
                ("npsize", i.npsize),
                ("npnormal", i.npnormal),
                ("npsave", i.npsave),
                ("npnew", i.npnew),
                ("noutpos", i.noutpos),
                ("noutrho", i.noutrho),
                ("noutmov", i.noutmov),
                ("npbin", i.npbin),
                ("npbout", i.npbout),
                ("npf", i.npf),
                ("npbper", i.npbper),
                ("npfper", i.npfper),
            ] {
                it.put(n, x);
            }
            it.put("cpualloc", i.cpualloc);
            if let Some(g) = &i.gpu {
                it.put("nctalloc", g.nctalloc);
                it.put("nctused", g.nctused);
                it.put("npalloc", g.npalloc);
                it.put("npused", g.npused);
            }
        }
        put_extra(it, &self.extra);
    }

    /// The item `PART_%04u` holding only these values (as appended to PartInfo).
    pub fn to_item(&self) -> Item {
        let mut it = Item::new(&part_item_name(self.cpart));
        self.put_into(&mut it);
        it
    }
}

/// One PART: its values and particle arrays (in file order, which is not Idp order for
/// DualSPHysics output).
#[derive(Debug, Clone, PartialEq)]
pub struct PartData {
    pub values: PartValues,
    pub idp: Vec<u32>,
    pub pos: Positions,
    pub vel: Vec<[f32; 3]>,
    pub rhop: Vec<f32>,
    /// Arrays after `Rhop` (e.g. the ISPH `Press`), one element per particle.
    pub extra: Vec<Array>,
}

impl PartData {
    /// Builds the `PART_%04u` item; all arrays must hold `values.npok` elements.
    pub fn to_item(&self) -> Result<Item> {
        let n = self.values.npok as usize;
        let lens = [
            ("Idp", self.idp.len()),
            ("Pos", self.pos.len()),
            ("Vel", self.vel.len()),
            ("Rhop", self.rhop.len()),
        ];
        let extra = self.extra.iter().map(|a| (a.name.as_str(), a.data.len()));
        for (name, len) in lens.into_iter().chain(extra) {
            if len != n {
                return Err(Error::content(
                    &part_file_name(self.values.cpart),
                    format!("array \"{name}\": expected Npok = {n} elements, found {len}"),
                ));
            }
        }
        let mut it = Item::new(&part_item_name(self.values.cpart));
        self.values.put_into(&mut it);
        it.arrays
            .push(Array::new("Idp", ArrayData::UInt(self.idp.clone())));
        it.arrays.push(self.pos.to_array());
        it.arrays
            .push(Array::new("Vel", ArrayData::Float3(self.vel.clone())));
        it.arrays
            .push(Array::new("Rhop", ArrayData::Float(self.rhop.clone())));
        it.arrays.extend(self.extra.iter().cloned());
        Ok(it)
    }

    /// Reads a `PART_%04u` item; arrays must match `Npok`.
    pub fn from_item(it: &Item, file: &str) -> Result<PartData> {
        let values = PartValues::from_item(it, file)?;
        let n = values.npok as usize;
        let miss = |name: &str, t: &str| {
            Error::content(
                file,
                format!(
                    "item \"{}\": expected array \"{name}\" of type {t}",
                    it.name
                ),
            )
        };
        let idp = it.array_u32("Idp").ok_or_else(|| miss("Idp", "uint"))?;
        let pos =
            Positions::from_item(it).ok_or_else(|| miss("Pos", "float3 (or Posd double3)"))?;
        let vel = it.array_f32x3("Vel").ok_or_else(|| miss("Vel", "float3"))?;
        let rhop = it.array_f32("Rhop").ok_or_else(|| miss("Rhop", "float"))?;
        let std_names = ["Idp", "Pos", "Posd", "Vel", "Rhop"];
        let extra: Vec<Array> = it
            .arrays
            .iter()
            .filter(|a| !std_names.contains(&a.name.as_str()))
            .cloned()
            .collect();
        for (name, len) in [
            ("Idp", idp.len()),
            ("Pos", pos.len()),
            ("Vel", vel.len()),
            ("Rhop", rhop.len()),
        ] {
            if len != n {
                return Err(Error::content(
                    file,
                    format!(
                        "item \"{}\": array \"{name}\": expected Npok = {n} elements, found {len}",
                        it.name
                    ),
                ));
            }
        }
        Ok(PartData {
            values,
            idp: idp.to_vec(),
            pos,
            vel: vel.to_vec(),
            rhop: rhop.to_vec(),
            extra,
        })
    }

    /// Reorders every array (extras included) into ascending Idp order. DualSPHysics writes
    /// its cell-sorted order; readers must key on Idp, and formats.md §2.1 asks our writer
    /// for ascending Idp (deterministic, and boundary-first for restarts).
    pub fn sort_by_idp(&mut self) -> Result<()> {
        let n = self.idp.len();
        let lens = [
            ("Pos", self.pos.len()),
            ("Vel", self.vel.len()),
            ("Rhop", self.rhop.len()),
        ];
        let extra = self.extra.iter().map(|a| (a.name.as_str(), a.data.len()));
        if let Some((name, len)) = lens.into_iter().chain(extra).find(|&(_, l)| l != n) {
            return Err(Error::content(
                &part_file_name(self.values.cpart),
                format!("array \"{name}\": expected {n} elements (as Idp) to sort, found {len}"),
            ));
        }
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by_key(|&k| self.idp[k]);
        // All lengths are n and `order` is a permutation of 0..n, so indexing cannot fail.
        fn perm<T: Copy>(v: &[T], order: &[usize]) -> Vec<T> {
            order.iter().map(|&i| v[i]).collect()
        }
        self.idp = perm(&self.idp, &order);
        self.vel = perm(&self.vel, &order);
        self.rhop = perm(&self.rhop, &order);
        self.pos = match &self.pos {
            Positions::F32(v) => Positions::F32(perm(v, &order)),
            Positions::F64(v) => Positions::F64(perm(v, &order)),
        };
        for a in &mut self.extra {
            if let Some(d) = a.data.permuted(&order) {
                a.data = d;
            }
        }
        Ok(())
    }

    /// The extra array `name` as floats (e.g. `Press`).
    pub fn extra_f32(&self, name: &str) -> Option<&[f32]> {
        self.extra
            .iter()
            .find(|a| a.name == name)
            .and_then(|a| match &a.data {
                ArrayData::Float(v) => Some(v.as_slice()),
                _ => None,
            })
    }
}

/// The whole Part file tree for `header` + `part`.
pub fn part_file(header: &RunHeader, part: &PartData) -> Result<JbdFile> {
    let mut root = Item::new(PART_CODE);
    header.put_into(&mut root);
    root.items.push(part.to_item()?);
    Ok(JbdFile::new(root))
}

/// Writes `dir/Part_%04u.bi4` atomically and returns its path.
pub fn write_part(dir: &Path, header: &RunHeader, part: &PartData) -> Result<PathBuf> {
    let path = dir.join(part_file_name(part.values.cpart));
    part_file(header, part)
        .map_err(|e| rename_file(e, &path))?
        .write(&path)?;
    Ok(path)
}

/// Reads a Part file (or any JPartDataBi4 file with one `PART_*` item, e.g. a Case.bi4 with
/// `Pos`/`Posd`).
pub fn read_part(path: &Path) -> Result<(RunHeader, PartData)> {
    let f = JbdFile::read_plain(path, Some(PART_CODE))?;
    let file = display_name(path);
    part_from_file(&f, &file)
}

/// [`read_part`] on a tree already in memory (`file` only names it in errors).
pub fn part_from_file(f: &JbdFile, file: &str) -> Result<(RunHeader, PartData)> {
    let header = RunHeader::from_item(&f.root, file)?;
    let it = f
        .root
        .items
        .iter()
        .find(|i| i.name.starts_with("PART_"))
        .ok_or_else(|| {
            Error::content(
                file,
                format!(
                    "item \"{}\": expected a child item \"PART_nnnn\"",
                    f.root.name
                ),
            )
        })?;
    Ok((header, PartData::from_item(it, file)?))
}

#[cfg(test)]
mod tests;
