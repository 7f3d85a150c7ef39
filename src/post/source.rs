//! Loads Part_Head.ibi4 and Part_%04u.bi4 through the generic container tree of `io::jbd` and
//! turns them into the post-processing data model, with PartVTK's checks and messages.
//!
//! The generic tree (not a typed Part struct) is used on purpose: PartVTK must accept any extra
//! array of any type, keep the file's array order, and refuse some names and types with its own
//! messages.

use super::data::{ArrayData, MkBlock, NamedArray, PartData, RunConsts};
use super::error::{PostError, PostResult};
use crate::io::jbd::{ArrayData as JArray, Item, JbdFile};
use std::path::Path;

/// Header information of a run (Part_Head.ibi4).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RunHead {
    /// Constants (may be refined by each Part root).
    pub consts: RunConsts,
    /// Mk blocks with accumulated `begin`.
    pub blocks: Vec<MkBlock>,
}

impl RunHead {
    /// Mk of a particle from its Idp (0 when outside every block).
    pub fn mk_of(&self, idp: u32) -> u16 {
        let id = u64::from(idp);
        self.blocks
            .iter()
            .find(|b| id >= b.begin && id < b.begin + b.count)
            .map_or(0, |b| b.mk.min(u32::from(u16::MAX)) as u16)
    }
}

/// Path of a Part file in `dir` as PartVTK prints it (`dir/Part_0005.bi4`).
pub fn part_path(dir: &str, part: u32) -> String {
    join(dir, &format!("Part_{part:04}.bi4"))
}

/// `dir/name`, without doubling separators and with `.`/empty meaning the current folder.
pub fn join(dir: &str, name: &str) -> String {
    let d = dir.trim_end_matches(['/', '\\']);
    if d.is_empty() {
        if dir.starts_with(['/', '\\']) {
            format!("/{name}")
        } else {
            name.to_string()
        }
    } else {
        format!("{d}/{name}")
    }
}

/// Reads `dir/Part_Head.ibi4`; its absence is PartVTK's "Header file of simulation data not found.".
pub fn load_head(dir: &str) -> PostResult<RunHead> {
    let path = join(dir, "Part_Head.ibi4");
    if !Path::new(&path).is_file() {
        return Err(PostError::file(
            "Header file of simulation data not found.",
            path,
        ));
    }
    let f = JbdFile::read_plain(Path::new(&path), None).map_err(|e| {
        PostError::file(
            format!("Header file of simulation data is invalid ({e})."),
            &path,
        )
    })?;
    head_from_item(&f.root).map_err(|t| PostError::file(t, &path))
}

fn head_from_item(root: &Item) -> Result<RunHead, String> {
    if root.name != "JPartDataHead" {
        return Err("Header file of simulation data is invalid.".into());
    }
    let mut c = RunConsts::default();
    apply_root_consts(&mut c, root);
    if let Some(r) = root.value_f64("RhopZero") {
        c.rhop0 = r;
    }
    if let Some(g) = root.value_f32x3("Gravity") {
        c.gravity = g;
    }
    if let Some(v) = root.value_u32("ViscoType") {
        c.visco_type = v;
    }
    if let Some(v) = root.value_f32("ViscoValue") {
        c.visco_value = v;
    }
    if let Some(v) = root.value_f32("ViscoBoundFactor") {
        c.visco_bound_factor = v;
    }
    let mut blocks = Vec::new();
    if let Some(mkb) = root.item("MkBlocks") {
        let mut begin = 0u64;
        for it in mkb.items.iter().filter(|i| i.name.starts_with("MkBlock_")) {
            let kind = match it.value_str("Type").unwrap_or("") {
                "Fixed" => 0,
                "Moving" => 1,
                "Floating" => 2,
                "Fluid" => 3,
                _ => return Err("Type of mk block is invalid.".into()),
            };
            let count = u64::from(it.value_u32("Count").unwrap_or(0));
            let mk = it.value_u32("Mk").unwrap_or(0);
            blocks.push(MkBlock {
                kind,
                mk,
                begin,
                count,
            });
            begin += count;
        }
    }
    Ok(RunHead { consts: c, blocks })
}

/// Constants common to the Part root and Part_Head (same value names).
fn apply_root_consts(c: &mut RunConsts, root: &Item) {
    if let Some(v) = root.value_bool("Data2d") {
        c.data2d = v;
    }
    let f = |n: &str, d: &mut f64| {
        if let Some(v) = root.value_f64(n) {
            *d = v;
        }
    };
    f("H", &mut c.h);
    f("Dp", &mut c.dp);
    f("B", &mut c.b);
    f("Rhop0", &mut c.rhop0);
    f("Gamma", &mut c.gamma);
    f("MassBound", &mut c.mass_bound);
    f("MassFluid", &mut c.mass_fluid);
    let u = |n: &str, d: &mut u64| {
        if let Some(v) = root.value_u64(n) {
            *d = v;
        }
    };
    u("CaseNfixed", &mut c.case_nfixed);
    u("CaseNmoving", &mut c.case_nmoving);
    u("CaseNfloat", &mut c.case_nfloat);
    u("CaseNfluid", &mut c.case_nfluid);
}

/// Converts a container array to the post data model; text and bool arrays have no place in
/// PartVTK output ("The type of field is invalid.").
fn convert(a: &JArray) -> Option<ArrayData> {
    Some(match a {
        JArray::Char(v) => ArrayData::I8(v.clone()),
        JArray::UChar(v) => ArrayData::U8(v.clone()),
        JArray::Short(v) => ArrayData::I16(v.clone()),
        JArray::UShort(v) => ArrayData::U16(v.clone()),
        JArray::Int(v) => ArrayData::I32(v.clone()),
        JArray::UInt(v) => ArrayData::U32(v.clone()),
        JArray::LLong(v) => ArrayData::I64(v.clone()),
        JArray::ULLong(v) => ArrayData::U64(v.clone()),
        JArray::Float(v) => ArrayData::F32(v.clone()),
        JArray::Double(v) => ArrayData::F64(v.clone()),
        JArray::Int3(v) => ArrayData::I32x3(v.clone()),
        JArray::UInt3(v) => ArrayData::U32x3(v.clone()),
        JArray::Float3(v) => ArrayData::F32x3(v.clone()),
        JArray::Double3(v) => ArrayData::F64x3(v.clone()),
        JArray::Text(_) | JArray::Bool(_) => return None,
    })
}

/// Reads one Part file. `expect_item`, when given, is the required name of its PART item
/// (`PART_0005`); otherwise the first `PART_` item is used. The root constants refine `consts`.
pub fn load_part(
    path: &str,
    expect_item: Option<&str>,
    consts: &mut RunConsts,
) -> PostResult<PartData> {
    let bad = || PostError::file("PART data is invalid.", path);
    let f = JbdFile::read_plain(Path::new(path), None).map_err(|_| bad())?;
    if f.root.name != "JPartDataBi4" {
        return Err(bad());
    }
    apply_root_consts(consts, &f.root);
    let item = match expect_item {
        Some(n) => f.root.item(n),
        None => f.root.items.iter().find(|i| i.name.starts_with("PART_")),
    }
    .ok_or_else(bad)?;
    part_from_item(item, path)
}

fn part_from_item(item: &Item, path: &str) -> PostResult<PartData> {
    let cpart = item.value_u32("Cpart").unwrap_or(0);
    let time = item.value_f64("TimeStep").unwrap_or(0.0);
    let mut arrays = Vec::with_capacity(item.arrays.len());
    for a in &item.arrays {
        if a.name == "Type" || a.name == "Mk" {
            return Err(PostError::file(
                format!(
                    "Array '{}' was found in file BI4. It is not allowed.",
                    a.name
                ),
                path,
            ));
        }
        let data = convert(&a.data)
            .ok_or_else(|| PostError::file("The type of field is invalid.", path))?;
        if data.is_wide_int() {
            return Err(PostError::file("The type of field is invalid.", path));
        }
        arrays.push(NamedArray {
            name: a.name.clone(),
            data,
        });
    }
    let part = PartData {
        cpart,
        time,
        arrays,
    };
    let np = part.np();
    let std_ok = matches!(part.array("Idp"), Some(ArrayData::U32(_)))
        && part.pos_f32().len() == np
        && part.f32x3("Vel").len() == np
        && part.f32s("Rhop").len() == np
        && part.arrays.iter().all(|a| a.data.len() == np);
    if !std_ok {
        return Err(PostError::file("PART data is invalid.", path));
    }
    Ok(part)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn join_paths() {
        assert_eq!(join("a/b/", "x"), "a/b/x");
        assert_eq!(join("a", "x"), "a/x");
        assert_eq!(join("", "x"), "x");
        assert_eq!(part_path("d", 5), "d/Part_0005.bi4");
    }

    #[test]
    fn missing_head_message() {
        let e = load_head("/nonexistent/isph").unwrap_err();
        assert_eq!(e.text, "Header file of simulation data not found.");
    }
}
