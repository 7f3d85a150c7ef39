//! Reader: the normative algorithm of formats.md §1.10.
//!
//! Input is untrusted: every length is checked against the bytes that remain before anything is
//! allocated or sliced, nesting depth is bounded, and every failure is an [`Error::Format`] with
//! the absolute byte offset where the reader stopped making sense of the file.

use super::{Array, ArrayData, Item, JbdFile, ParseReport, TypeCode, Value};
use crate::io::error::{Error, Result};
use std::io::Read;
use std::path::Path;

const TITLE_PREFIX: &[u8] = b"#FileJBD ";
pub(super) const ITEM_TAG: &[u8] = b"\nITEM\n";
pub(super) const VALUES_TAG: &[u8] = b"\nVALUES";
pub(super) const ARRAY_TAG: &[u8] = b"\nARRAY";
/// Deeper trees do not occur in DualSPHysics files (Part_Head has depth 3); the bound keeps a
/// hostile file from exhausting the stack.
const MAX_DEPTH: usize = 64;

/// The 64-byte file header (formats.md §1.3).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Header {
    pub code: String,
    pub si64: bool,
}

/// Reads and checks only the header of a file (used by `append_item` to learn the size mode).
pub fn read_header(path: &Path, expected_code: Option<&str>) -> Result<Header> {
    let mut buf = Vec::with_capacity(64);
    std::fs::File::open(path)
        .and_then(|f| f.take(64).read_to_end(&mut buf))
        .map_err(|e| Error::io(path, e))?;
    parse_header(&buf, &super::display_name(path), expected_code)
}

fn parse_header(b: &[u8], file: &str, expected: Option<&str>) -> Result<Header> {
    parse_header_noting(b, file, expected, &mut Vec::new())
}

/// [`parse_header`] that also records header bytes the writer will not reproduce.
fn parse_header_noting(
    b: &[u8],
    file: &str,
    expected: Option<&str>,
    notes: &mut Vec<(u64, String)>,
) -> Result<Header> {
    let err = |offset: u64, msg: String| Error::Format {
        file: file.to_string(),
        offset,
        msg,
    };
    if b.len() < 64 {
        return Err(err(
            b.len() as u64,
            format!(
                "expected a 64-byte JBinaryData header, file has only {} bytes",
                b.len()
            ),
        ));
    }
    if &b[..9] != TITLE_PREFIX {
        return Err(err(
            0,
            format!(
                "expected title \"#FileJBD \", found {:?}",
                String::from_utf8_lossy(&b[..9])
            ),
        ));
    }
    if std::str::from_utf8(&b[9..58]).is_err() {
        notes.push((9, "file code is not UTF-8 (read lossily)".into()));
    }
    let code = String::from_utf8_lossy(&b[9..58])
        .trim_end_matches(' ')
        .to_string();
    if let Some(exp) = expected {
        // DualSPHysics compares the first 50 title bytes, i.e. a code truncated to 41 chars.
        let exp_cut: String = exp.chars().take(41).collect();
        let code_cut: String = code.chars().take(41).collect();
        if exp_cut != code_cut {
            return Err(err(
                9,
                format!("expected file code \"{exp}\", found \"{code}\""),
            ));
        }
    }
    let si64 = b[61] != 0;
    let order = if si64 { b[60].wrapping_sub(10) } else { b[60] };
    match order {
        0 => {}
        1 => {
            return Err(err(
                60,
                "expected little-endian data (flag 0), found big-endian flag; byte-swapping is not supported".into(),
            ))
        }
        f => {
            return Err(err(
                60,
                format!("expected byte-order flag 0 (or 10 with 64-bit sizes), found {f}"),
            ))
        }
    }
    for (at, want) in [(58usize, b'\n'), (59, 0), (62, 0), (63, 0)] {
        if b[at] != want {
            notes.push((
                at as u64,
                format!("header byte {at} is {}, not {want}", b[at]),
            ));
        }
    }
    if b[61] > 1 {
        notes.push((61, format!("64-bit-size flag is {}, not 1", b[61])));
    }
    Ok(Header { code, si64 })
}

pub(super) fn parse_file(
    bytes: &[u8],
    file: &str,
    expected_code: Option<&str>,
    appended: bool,
) -> Result<(JbdFile, ParseReport)> {
    let mut notes = Vec::new();
    let h = parse_header_noting(bytes, file, expected_code, &mut notes)?;
    if !h.si64 && bytes.len() as u64 > u32::MAX as u64 {
        return Err(Error::Format {
            file: file.to_string(),
            offset: 61,
            msg: "expected 64-bit sizes for a file larger than 4 GiB".into(),
        });
    }
    let mut c = Cursor {
        b: bytes,
        pos: 64,
        end: bytes.len(),
        file,
        si64: h.si64,
        notes,
    };
    let root = c.item(0)?;
    let mut items = Vec::new();
    if appended {
        while c.pos < c.end {
            items.push(c.item(0)?);
        }
    }
    let report = ParseReport {
        consumed: c.pos,
        normalized: c.notes,
    };
    let f = JbdFile {
        code: h.code,
        si64: h.si64,
        root,
        appended: items,
    };
    Ok((f, report))
}

struct Cursor<'a> {
    b: &'a [u8],
    pos: usize,
    /// Reading never goes past `end` (narrowed while inside a values block).
    end: usize,
    file: &'a str,
    si64: bool,
    /// See [`ParseReport::normalized`].
    notes: Vec<(u64, String)>,
}

impl<'a> Cursor<'a> {
    fn err(&self, offset: usize, msg: String) -> Error {
        Error::Format {
            file: self.file.to_string(),
            offset: offset as u64,
            msg,
        }
    }

    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8]> {
        let left = self.end - self.pos;
        if n > left {
            return Err(self.err(
                self.pos,
                format!("expected {what} ({n} bytes), only {left} bytes left"),
            ));
        }
        let s = &self.b[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }

    fn fixed<const N: usize>(&mut self, what: &str) -> Result<[u8; N]> {
        let s = self.take(N, what)?;
        let mut a = [0u8; N];
        a.copy_from_slice(s);
        Ok(a)
    }

    fn u32(&mut self, what: &str) -> Result<u32> {
        Ok(u32::from_le_bytes(self.fixed(what)?))
    }
    fn i32(&mut self, what: &str) -> Result<i32> {
        Ok(i32::from_le_bytes(self.fixed(what)?))
    }
    /// A bool stored as i32; anything but 0/1 is accepted as true (formats.md §1.1) and noted.
    fn flag(&mut self, what: &str) -> Result<bool> {
        let at = self.pos;
        let v = self.i32(what)?;
        if v != 0 && v != 1 {
            self.notes
                .push((at as u64, format!("{what} is {v}, read as true")));
        }
        Ok(v != 0)
    }
    fn u64(&mut self, what: &str) -> Result<u64> {
        Ok(u64::from_le_bytes(self.fixed(what)?))
    }

    fn bytes_str(&mut self, what: &str) -> Result<&'a [u8]> {
        let at = self.pos;
        let n = self.u32(what)? as usize;
        let left = self.end - self.pos;
        if n > left {
            return Err(self.err(
                at,
                format!("expected {what} of length {n}, only {left} bytes left"),
            ));
        }
        self.take(n, what)
    }

    fn string(&mut self, what: &str) -> Result<String> {
        let at = self.pos;
        let s = self.bytes_str(what)?;
        String::from_utf8(s.to_vec()).map_err(|_| {
            self.err(
                at,
                format!("expected {what} as UTF-8 text, found invalid bytes"),
            )
        })
    }

    fn tag(&mut self, tag: &[u8], what: &str) -> Result<()> {
        let at = self.pos;
        let found = self.bytes_str(what)?;
        if found != tag {
            return Err(self.err(
                at,
                format!(
                    "expected {what} {:?}, found {:?}",
                    String::from_utf8_lossy(tag),
                    String::from_utf8_lossy(found)
                ),
            ));
        }
        Ok(())
    }

    fn type_code(&mut self, what: &str) -> Result<TypeCode> {
        let at = self.pos;
        let code = self.i32(what)?;
        TypeCode::from_i32(code).ok_or_else(|| {
            self.err(
                at,
                format!("expected a type code (1-12, 20-23) for {what}, found {code}"),
            )
        })
    }

    fn item(&mut self, depth: usize) -> Result<Item> {
        if depth > MAX_DEPTH {
            return Err(self.err(
                self.pos,
                format!("expected at most {MAX_DEPTH} nested items"),
            ));
        }
        let at = self.pos;
        let def_size = self.u32("item def_size")? as usize;
        let start = self.pos;
        self.tag(ITEM_TAG, "item tag")?;
        let name = self.string("item name")?;
        let hide = self.flag("item hide flag")?;
        let hidevalues = self.flag("item hidevalues flag")?;
        let fmt_float = self.string("float format")?;
        let fmt_double = self.string("double format")?;
        let narrays = self.u32("narrays")?;
        let nitems = self.u32("nitems")?;
        let values_size = self.u32("values_size")? as usize;
        if self.pos - start != def_size {
            return Err(self.err(
                at,
                format!(
                    "item \"{name}\": expected def_size {}, found {def_size}",
                    self.pos - start
                ),
            ));
        }
        let mut it = Item::new(&name);
        it.hide = hide;
        it.hidevalues = hidevalues;
        it.fmt_float = fmt_float;
        it.fmt_double = fmt_double;
        if values_size == 0 {
            it.no_values_block = true;
        } else {
            it.values = self.values(values_size, &name)?;
        }
        for _ in 0..narrays {
            it.arrays.push(self.array(&name)?);
        }
        for _ in 0..nitems {
            it.items.push(self.item(depth + 1)?);
        }
        Ok(it)
    }

    fn values(&mut self, size: usize, item: &str) -> Result<Vec<(String, Value)>> {
        let start = self.pos;
        let left = self.end - self.pos;
        if size > left {
            return Err(self.err(
                start,
                format!("item \"{item}\": expected a values block of {size} bytes, only {left} bytes left"),
            ));
        }
        let outer_end = self.end;
        self.end = start + size;
        let r = self.values_inner(item);
        self.end = outer_end;
        let vals = r?;
        if self.pos != start + size {
            return Err(self.err(
                self.pos,
                format!(
                    "item \"{item}\": expected the values block to end at byte {}, it ends at byte {}",
                    start + size,
                    self.pos
                ),
            ));
        }
        Ok(vals)
    }

    fn values_inner(&mut self, item: &str) -> Result<Vec<(String, Value)>> {
        self.tag(VALUES_TAG, "values tag")?;
        let n = self.u32("nvalues")?;
        let mut out = Vec::new();
        for _ in 0..n {
            let name = self.string("value name")?;
            let t = self.type_code(&format!("value \"{name}\" of item \"{item}\""))?;
            let w = format!("value \"{name}\"");
            let v = match t {
                TypeCode::Text => Value::Text(self.bytes_str(&w)?.to_vec()),
                TypeCode::Bool => Value::Bool(self.flag(&w)?),
                TypeCode::Char => Value::Char(i8::from_le_bytes(self.fixed(&w)?)),
                TypeCode::UChar => Value::UChar(u8::from_le_bytes(self.fixed(&w)?)),
                TypeCode::Short => Value::Short(i16::from_le_bytes(self.fixed(&w)?)),
                TypeCode::UShort => Value::UShort(u16::from_le_bytes(self.fixed(&w)?)),
                TypeCode::Int => Value::Int(self.i32(&w)?),
                TypeCode::UInt => Value::UInt(self.u32(&w)?),
                TypeCode::LLong => Value::LLong(i64::from_le_bytes(self.fixed(&w)?)),
                TypeCode::ULLong => Value::ULLong(self.u64(&w)?),
                TypeCode::Float => Value::Float(f32::from_le_bytes(self.fixed(&w)?)),
                TypeCode::Double => Value::Double(f64::from_le_bytes(self.fixed(&w)?)),
                TypeCode::Int3 => Value::Int3(triple(self.take(12, &w)?, i32::from_le_bytes)),
                TypeCode::UInt3 => Value::UInt3(triple(self.take(12, &w)?, u32::from_le_bytes)),
                TypeCode::Float3 => Value::Float3(triple(self.take(12, &w)?, f32::from_le_bytes)),
                TypeCode::Double3 => Value::Double3(triple(self.take(24, &w)?, f64::from_le_bytes)),
            };
            out.push((name, v));
        }
        Ok(out)
    }

    fn array(&mut self, item: &str) -> Result<Array> {
        let at = self.pos;
        let def_size = self.u32("array def_size")? as usize;
        let start = self.pos;
        self.tag(ARRAY_TAG, "array tag")?;
        let name = self.string("array name")?;
        let hide = self.flag("array hide flag")?;
        let t = self.type_code(&format!("array \"{name}\" of item \"{item}\""))?;
        let (count, size) = if self.si64 {
            (self.u64("array count")?, self.u64("array data_size")?)
        } else {
            (
                self.u32("array count")? as u64,
                self.u32("array data_size")? as u64,
            )
        };
        if self.pos - start != def_size {
            return Err(self.err(
                at,
                format!(
                    "array \"{name}\": expected def_size {}, found {def_size}",
                    self.pos - start
                ),
            ));
        }
        let data_at = self.pos;
        if let Some(es) = t.elem_size() {
            let want = count.checked_mul(es as u64);
            if want != Some(size) {
                return Err(self.err(
                    data_at - if self.si64 { 16 } else { 8 },
                    format!(
                        "array \"{name}\": expected data_size = count x {es} = {}, found {size}",
                        want.map_or("overflow".to_string(), |w| w.to_string())
                    ),
                ));
            }
        }
        let left = (self.end - self.pos) as u64;
        if size > left {
            return Err(self.err(
                data_at,
                format!("array \"{name}\": expected {size} data bytes, only {left} bytes left"),
            ));
        }
        // size <= left, so it fits in usize and count is bounded by it.
        let d = self.take(size as usize, "array data")?;
        let data = decode_array(t, count as usize, d)
            .map_err(|(off, msg)| self.err(data_at + off, format!("array \"{name}\": {msg}")))?;
        Ok(Array { name, hide, data })
    }
}

fn triple<T, const N: usize>(s: &[u8], f: fn([u8; N]) -> T) -> [T; 3] {
    let get = |k: usize| {
        let mut a = [0u8; N];
        a.copy_from_slice(&s[k * N..(k + 1) * N]);
        f(a)
    };
    [get(0), get(1), get(2)]
}

fn pod_copy<T: bytemuck::Pod>(d: &[u8]) -> Vec<T> {
    let mut v = vec![T::zeroed(); d.len() / std::mem::size_of::<T>()];
    bytemuck::cast_slice_mut::<T, u8>(&mut v).copy_from_slice(d);
    v
}

/// Array data to elements. `d.len()` is a multiple of the element size (checked by the caller).
/// On little-endian hosts the file layout is the memory layout: one bulk copy into an aligned
/// vector (the data itself is unaligned in the file).
fn scalars<T: bytemuck::Pod, const N: usize>(d: &[u8], f: fn([u8; N]) -> T) -> Vec<T> {
    if cfg!(target_endian = "little") {
        return pod_copy(d);
    }
    d.chunks_exact(N)
        .map(|c| {
            let mut a = [0u8; N];
            a.copy_from_slice(c);
            f(a)
        })
        .collect()
}

fn triples<T: bytemuck::Pod, const N: usize>(d: &[u8], f: fn([u8; N]) -> T) -> Vec<[T; 3]> {
    if cfg!(target_endian = "little") {
        return pod_copy(d);
    }
    d.chunks_exact(3 * N).map(|c| triple(c, f)).collect()
}

/// Decodes array data whose size has already been checked; errors are (offset in data, message).
fn decode_array(
    t: TypeCode,
    count: usize,
    d: &[u8],
) -> std::result::Result<ArrayData, (usize, String)> {
    use TypeCode as T;
    Ok(match t {
        T::Text => {
            let mut v = Vec::with_capacity(count.min(d.len() / 4));
            let mut p = 0usize;
            for k in 0..count {
                let Some(lb) = d.get(p..p + 4) else {
                    return Err((
                        p,
                        format!("expected text element {k} of {count}, data ends"),
                    ));
                };
                let n = u32::from_le_bytes([lb[0], lb[1], lb[2], lb[3]]) as usize;
                let Some(s) = d.get(p + 4..).and_then(|r| r.get(..n)) else {
                    return Err((
                        p,
                        format!("expected text element {k} of length {n}, data ends"),
                    ));
                };
                v.push(s.to_vec());
                p += 4 + n;
            }
            if p != d.len() {
                return Err((
                    p,
                    format!("expected text data of {} bytes, elements use {p}", d.len()),
                ));
            }
            ArrayData::Text(v)
        }
        T::Bool => ArrayData::Bool(scalars(d, i32::from_le_bytes)),
        T::Char => ArrayData::Char(scalars(d, i8::from_le_bytes)),
        T::UChar => ArrayData::UChar(d.to_vec()),
        T::Short => ArrayData::Short(scalars(d, i16::from_le_bytes)),
        T::UShort => ArrayData::UShort(scalars(d, u16::from_le_bytes)),
        T::Int => ArrayData::Int(scalars(d, i32::from_le_bytes)),
        T::UInt => ArrayData::UInt(scalars(d, u32::from_le_bytes)),
        T::LLong => ArrayData::LLong(scalars(d, i64::from_le_bytes)),
        T::ULLong => ArrayData::ULLong(scalars(d, u64::from_le_bytes)),
        T::Float => ArrayData::Float(scalars(d, f32::from_le_bytes)),
        T::Double => ArrayData::Double(scalars(d, f64::from_le_bytes)),
        T::Int3 => ArrayData::Int3(triples(d, i32::from_le_bytes)),
        T::UInt3 => ArrayData::UInt3(triples(d, u32::from_le_bytes)),
        T::Float3 => ArrayData::Float3(triples(d, f32::from_le_bytes)),
        T::Double3 => ArrayData::Double3(triples(d, f64::from_le_bytes)),
    })
}
