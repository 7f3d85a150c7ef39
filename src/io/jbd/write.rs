//! Writer: formats.md §1.3–§1.8, always little-endian, 32-bit sizes unless the tree reaches the
//! §1.8 threshold (or the file was read in 64-bit mode).
//!
//! Sizes are computed up front rather than patched afterwards so that the threshold decision is
//! made before anything is encoded, exactly as DualSPHysics decides it.

use super::read::{ARRAY_TAG, ITEM_TAG, VALUES_TAG};
use super::{read_header, Array, ArrayData, Item, JbdFile, Value, SI64_THRESHOLD};
use crate::io::error::{Error, Result};
use std::io::Write;
use std::path::{Path, PathBuf};

const MEM: &str = "(in memory)";

fn invalid(msg: String) -> Error {
    Error::content(MEM, msg)
}

fn values_size(it: &Item) -> u64 {
    if it.values.is_empty() && it.no_values_block {
        return 0;
    }
    15 + it
        .values
        .iter()
        .map(|(n, v)| 8 + n.len() as u64 + v.payload_size() as u64)
        .sum::<u64>()
}

fn item_def_size(it: &Item) -> u64 {
    42 + (it.name.len() + it.fmt_float.len() + it.fmt_double.len()) as u64
}

fn array_size(a: &Array, si64: bool) -> u64 {
    4 + (if si64 { 38 } else { 30 }) + a.name.len() as u64 + a.data.data_size()
}

/// Full serialised size of an item record (children included).
fn item_size(it: &Item, si64: bool) -> u64 {
    4 + item_def_size(it)
        + values_size(it)
        + it.arrays.iter().map(|a| array_size(a, si64)).sum::<u64>()
        + it.items.iter().map(|c| item_size(c, si64)).sum::<u64>()
}

fn check(it: &Item) -> Result<()> {
    for (n, _) in &it.values {
        if n.is_empty() || n.len() > 120 {
            return Err(invalid(format!(
                "item \"{}\": value name \"{n}\" must have 1 to 120 characters",
                it.name
            )));
        }
    }
    for a in &it.arrays {
        if matches!(a.data, ArrayData::Bool(_)) {
            return Err(invalid(format!(
                "item \"{}\": array \"{}\": bool arrays cannot be written (formats.md §1.2)",
                it.name, a.name
            )));
        }
    }
    it.items.iter().try_for_each(check)
}

fn header(code: &str, si64: bool) -> [u8; 64] {
    let mut h = [b' '; 64];
    let title = format!("#FileJBD {code}");
    // Truncated to 58 bytes, at a character boundary so the title stays UTF-8 (DualSPHysics'
    // codes are ASCII, where this is its plain byte cut).
    let mut n = title.len().min(58);
    while !title.is_char_boundary(n) {
        n -= 1;
    }
    h[..n].copy_from_slice(&title.as_bytes()[..n]);
    h[58] = b'\n';
    h[59] = 0;
    h[60] = if si64 { 10 } else { 0 };
    h[61] = si64 as u8;
    h[62] = 0;
    h[63] = 0;
    h
}

pub(super) fn encode_file(f: &JbdFile) -> Result<Vec<u8>> {
    check(&f.root)?;
    f.appended.iter().try_for_each(check)?;
    let total32: u64 =
        item_size(&f.root, false) + f.appended.iter().map(|i| item_size(i, false)).sum::<u64>();
    let si64 = f.si64 || total32 >= SI64_THRESHOLD;
    let total = if si64 {
        item_size(&f.root, true) + f.appended.iter().map(|i| item_size(i, true)).sum::<u64>()
    } else {
        total32
    };
    let cap = usize::try_from(64 + total)
        .map_err(|_| invalid("tree too large for this machine".into()))?;
    let mut out = Vec::with_capacity(cap);
    out.extend_from_slice(&header(&f.code, si64));
    encode_item(&f.root, si64, &mut out);
    for it in &f.appended {
        encode_item(it, si64, &mut out);
    }
    debug_assert_eq!(out.len() as u64, 64 + total);
    Ok(out)
}

/// Encodes one item record (no header) in the given size mode.
pub(crate) fn encode_item_record(it: &Item, si64: bool) -> Result<Vec<u8>> {
    check(it)?;
    let mut out = Vec::with_capacity(item_size(it, si64) as usize);
    encode_item(it, si64, &mut out);
    Ok(out)
}

fn put_u32(o: &mut Vec<u8>, v: u32) {
    o.extend_from_slice(&v.to_le_bytes());
}
fn put_i32(o: &mut Vec<u8>, v: i32) {
    o.extend_from_slice(&v.to_le_bytes());
}
fn put_str(o: &mut Vec<u8>, s: &[u8]) {
    put_u32(o, s.len() as u32);
    o.extend_from_slice(s);
}

fn encode_item(it: &Item, si64: bool, o: &mut Vec<u8>) {
    put_u32(o, item_def_size(it) as u32);
    put_str(o, ITEM_TAG);
    put_str(o, it.name.as_bytes());
    put_i32(o, it.hide as i32);
    put_i32(o, it.hidevalues as i32);
    put_str(o, it.fmt_float.as_bytes());
    put_str(o, it.fmt_double.as_bytes());
    put_u32(o, it.arrays.len() as u32);
    put_u32(o, it.items.len() as u32);
    let vs = values_size(it);
    put_u32(o, vs as u32);
    if vs > 0 {
        put_str(o, VALUES_TAG);
        put_u32(o, it.values.len() as u32);
        for (n, v) in &it.values {
            put_str(o, n.as_bytes());
            put_i32(o, v.type_code() as i32);
            encode_value(v, o);
        }
    }
    for a in &it.arrays {
        encode_array(a, si64, o);
    }
    for c in &it.items {
        encode_item(c, si64, o);
    }
}

fn encode_value(v: &Value, o: &mut Vec<u8>) {
    match v {
        Value::Text(t) => put_str(o, t),
        Value::Bool(b) => put_i32(o, *b as i32),
        Value::Char(x) => o.extend_from_slice(&x.to_le_bytes()),
        Value::UChar(x) => o.push(*x),
        Value::Short(x) => o.extend_from_slice(&x.to_le_bytes()),
        Value::UShort(x) => o.extend_from_slice(&x.to_le_bytes()),
        Value::Int(x) => o.extend_from_slice(&x.to_le_bytes()),
        Value::UInt(x) => o.extend_from_slice(&x.to_le_bytes()),
        Value::LLong(x) => o.extend_from_slice(&x.to_le_bytes()),
        Value::ULLong(x) => o.extend_from_slice(&x.to_le_bytes()),
        Value::Float(x) => o.extend_from_slice(&x.to_le_bytes()),
        Value::Double(x) => o.extend_from_slice(&x.to_le_bytes()),
        Value::Int3(t) => t.iter().for_each(|x| o.extend_from_slice(&x.to_le_bytes())),
        Value::UInt3(t) => t.iter().for_each(|x| o.extend_from_slice(&x.to_le_bytes())),
        Value::Float3(t) => t.iter().for_each(|x| o.extend_from_slice(&x.to_le_bytes())),
        Value::Double3(t) => t.iter().for_each(|x| o.extend_from_slice(&x.to_le_bytes())),
    }
}

/// Appends array elements as little-endian bytes: one bulk copy on little-endian hosts (the
/// in-memory layout is then the file layout), element by element elsewhere.
macro_rules! put_all {
    ($o:expr, $v:expr) => {
        if cfg!(target_endian = "little") {
            $o.extend_from_slice(bytemuck::cast_slice(&$v[..]));
        } else {
            for x in $v.iter() {
                $o.extend_from_slice(&x.to_le_bytes());
            }
        }
    };
    (3 $o:expr, $v:expr) => {
        if cfg!(target_endian = "little") {
            $o.extend_from_slice(bytemuck::cast_slice(&$v[..]));
        } else {
            for t in $v.iter() {
                for x in t.iter() {
                    $o.extend_from_slice(&x.to_le_bytes());
                }
            }
        }
    };
}

fn encode_array(a: &Array, si64: bool, o: &mut Vec<u8>) {
    put_u32(o, ((if si64 { 38 } else { 30 }) + a.name.len()) as u32);
    put_str(o, ARRAY_TAG);
    put_str(o, a.name.as_bytes());
    put_i32(o, a.hide as i32);
    put_i32(o, a.data.type_code() as i32);
    let (count, size) = (a.data.len() as u64, a.data.data_size());
    if si64 {
        o.extend_from_slice(&count.to_le_bytes());
        o.extend_from_slice(&size.to_le_bytes());
    } else {
        put_u32(o, count as u32);
        put_u32(o, size as u32);
    }
    match &a.data {
        ArrayData::Text(v) => v.iter().for_each(|s| put_str(o, s)),
        ArrayData::Bool(v) => put_all!(o, v),
        ArrayData::Char(v) => put_all!(o, v),
        ArrayData::UChar(v) => o.extend_from_slice(v),
        ArrayData::Short(v) => put_all!(o, v),
        ArrayData::UShort(v) => put_all!(o, v),
        ArrayData::Int(v) => put_all!(o, v),
        ArrayData::UInt(v) => put_all!(o, v),
        ArrayData::LLong(v) => put_all!(o, v),
        ArrayData::ULLong(v) => put_all!(o, v),
        ArrayData::Float(v) => put_all!(o, v),
        ArrayData::Double(v) => put_all!(o, v),
        ArrayData::Int3(v) => put_all!(3 o, v),
        ArrayData::UInt3(v) => put_all!(3 o, v),
        ArrayData::Float3(v) => put_all!(3 o, v),
        ArrayData::Double3(v) => put_all!(3 o, v),
    }
}

fn tmp_path(path: &Path) -> PathBuf {
    let mut s = path.as_os_str().to_os_string();
    s.push(".tmp");
    PathBuf::from(s)
}

/// Writes `bytes` to `path` so that readers never see a half-written file: the data goes to
/// `path.tmp`, is flushed to disk, and is then renamed over `path` (atomic on POSIX within one
/// file system). Post-processing tools may read Part files while a run is still going.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let tmp = tmp_path(path);
    let r = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()
    })();
    if let Err(e) = r {
        let _ = std::fs::remove_file(&tmp);
        return Err(Error::io(&tmp, e));
    }
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        Error::io(path, e)
    })
}

/// Appends one top-level item record to an existing appendable file (PartInfo, PartOut, ...).
///
/// Choice of atomicity: the record is encoded completely in memory and handed to the OS as a
/// single `write_all` on a file opened in append mode, then synced. Rewriting the file through
/// a temporary copy would cost O(file size) per PART (PartOut files reach tens of MB); with one
/// append, readers never see a partial record unless the machine crashes mid-write, in which
/// case the torn tail is reported by the reader with its byte offset. The size mode (32/64-bit)
/// is taken from the existing header, as formats.md §1.8 requires.
pub fn append_item(path: &Path, item: &Item) -> Result<()> {
    append_item_checked(path, item, None)
}

/// [`append_item`] that first checks the file code (so a PartInfo entry can never land in a
/// PartOut file).
pub fn append_item_checked(path: &Path, item: &Item, expected_code: Option<&str>) -> Result<()> {
    let h = read_header(path, expected_code)?;
    let rec = encode_item_record(item, h.si64).map_err(|e| super::rename_file(e, path))?;
    let mut f = std::fs::OpenOptions::new()
        .append(true)
        .open(path)
        .map_err(|e| Error::io(path, e))?;
    f.write_all(&rec)
        .and_then(|_| f.sync_data())
        .map_err(|e| Error::io(path, e))
}
