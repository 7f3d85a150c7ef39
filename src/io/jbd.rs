//! The JBinaryData container (formats.md §1): a tree of items holding named values, arrays and
//! child items, behind a 64-byte header.
//!
//! The tree is kept generic (no knowledge of Part files here) so that any DualSPHysics file,
//! including kinds we do not model yet, can be read, inspected and written back byte for byte.
//! File-kind modules (`case_bi4`, `part`, ...) map between this tree and typed structs.

mod read;
mod value;
mod write;

pub use read::{read_header, Header};
pub use value::{ArrayData, FromValue, TypeCode, Value};
pub use write::{append_item, append_item_checked, write_atomic};

use super::error::{Error, Result};
use std::path::Path;

/// printf format DualSPHysics stores in every item for float XML dumps.
pub const FMT_FLOAT: &str = "%.7E";
/// printf format DualSPHysics stores in every item for double XML dumps.
pub const FMT_DOUBLE: &str = "%.15E";
/// Serialised tree size (32-bit layout, header excluded) from which the writer must switch to
/// 64-bit array sizes (formats.md §1.8).
pub const SI64_THRESHOLD: u64 = 4_228_102_018;

/// One named array of an item.
#[derive(Debug, Clone, PartialEq)]
pub struct Array {
    pub name: String,
    pub hide: bool,
    pub data: ArrayData,
}

impl Array {
    pub fn new(name: &str, data: ArrayData) -> Array {
        Array {
            name: name.to_string(),
            hide: false,
            data,
        }
    }
}

/// One item of the tree. Order of `values`, `arrays` and `items` is the file order.
#[derive(Debug, Clone, PartialEq)]
pub struct Item {
    pub name: String,
    pub hide: bool,
    pub hidevalues: bool,
    pub fmt_float: String,
    pub fmt_double: String,
    pub values: Vec<(String, Value)>,
    pub arrays: Vec<Array>,
    pub items: Vec<Item>,
    /// True when the file had `values_size = 0` (no values block at all, as DualSPHysics writes
    /// for hidden-values items in visible-only mode). Kept only so such files round-trip; a
    /// writer ignores it when `values` is non-empty.
    pub no_values_block: bool,
}

impl Item {
    /// An empty item with DualSPHysics' standard formats and flags cleared.
    pub fn new(name: &str) -> Item {
        Item {
            name: name.to_string(),
            hide: false,
            hidevalues: false,
            fmt_float: FMT_FLOAT.to_string(),
            fmt_double: FMT_DOUBLE.to_string(),
            values: Vec::new(),
            arrays: Vec::new(),
            items: Vec::new(),
            no_values_block: false,
        }
    }

    /// Sets a value; an existing value of that name keeps its position (as DualSPHysics does).
    pub fn set_value(&mut self, name: &str, v: Value) {
        match self.values.iter_mut().find(|(n, _)| n == name) {
            Some(slot) => slot.1 = v,
            None => self.values.push((name.to_string(), v)),
        }
    }

    /// [`Item::set_value`] for any Rust type with a natural on-disk type (`u32` → uint, ...).
    pub fn put(&mut self, name: &str, v: impl Into<Value>) {
        self.set_value(name, v.into());
    }

    /// Builder form of [`Item::set_value`].
    pub fn with(mut self, name: &str, v: Value) -> Item {
        self.set_value(name, v);
        self
    }

    /// Appends an array (replacing one of the same name in place).
    pub fn set_array(&mut self, name: &str, data: ArrayData) {
        match self.arrays.iter_mut().find(|a| a.name == name) {
            Some(a) => a.data = data,
            None => self.arrays.push(Array::new(name, data)),
        }
    }

    pub fn value(&self, name: &str) -> Option<&Value> {
        self.values.iter().find(|(n, _)| n == name).map(|(_, v)| v)
    }
    pub fn array(&self, name: &str) -> Option<&Array> {
        self.arrays.iter().find(|a| a.name == name)
    }
    /// First child item with this name.
    pub fn item(&self, name: &str) -> Option<&Item> {
        self.items.iter().find(|i| i.name == name)
    }
    pub fn item_mut(&mut self, name: &str) -> Option<&mut Item> {
        self.items.iter_mut().find(|i| i.name == name)
    }
}

macro_rules! getters {
    ($( $fn_v:ident $fn_req:ident : $variant:ident => $t:ty ),* $(,)?) => {
        impl Item {
            $(
                #[doc = concat!("The value `name` if present with type `", stringify!($variant), "`.")]
                pub fn $fn_v(&self, name: &str) -> Option<$t> {
                    match self.value(name) {
                        Some(Value::$variant(v)) => Some(*v),
                        _ => None,
                    }
                }
                #[doc = concat!("Like [`Item::", stringify!($fn_v), "`] but a missing or mistyped value is an error naming `file`.")]
                pub fn $fn_req(&self, name: &str, file: &str) -> Result<$t> {
                    self.$fn_v(name).ok_or_else(|| self.missing(name, TypeCode::$variant, file))
                }
            )*
        }
    };
}

getters! {
    value_bool req_bool: Bool => bool,
    value_i32 req_i32: Int => i32,
    value_u32 req_u32: UInt => u32,
    value_i64 req_i64: LLong => i64,
    value_u64 req_u64: ULLong => u64,
    value_f32 req_f32: Float => f32,
    value_f64 req_f64: Double => f64,
    value_f32x3 req_f32x3: Float3 => [f32; 3],
    value_f64x3 req_f64x3: Double3 => [f64; 3],
}

macro_rules! array_getters {
    ($( $fn_a:ident : $variant:ident => $t:ty ),* $(,)?) => {
        impl Item {
            $(
                #[doc = concat!("The data of array `name` if present with type `", stringify!($variant), "`.")]
                pub fn $fn_a(&self, name: &str) -> Option<&[$t]> {
                    match self.array(name).map(|a| &a.data) {
                        Some(ArrayData::$variant(v)) => Some(v),
                        _ => None,
                    }
                }
            )*
        }
    };
}

array_getters! {
    array_u8: UChar => u8,
    array_i32: Int => i32,
    array_u32: UInt => u32,
    array_f32: Float => f32,
    array_f64: Double => f64,
    array_f32x3: Float3 => [f32; 3],
    array_f64x3: Double3 => [f64; 3],
}

impl Item {
    /// Text value decoded as UTF-8 (`None` when absent, not text, or not UTF-8).
    pub fn value_str(&self, name: &str) -> Option<&str> {
        match self.value(name) {
            Some(Value::Text(t)) => std::str::from_utf8(t).ok(),
            _ => None,
        }
    }

    /// Like [`Item::value_str`] but returns an error naming `file`.
    pub fn req_str(&self, name: &str, file: &str) -> Result<&str> {
        self.value_str(name)
            .ok_or_else(|| self.missing(name, TypeCode::Text, file))
    }

    fn missing(&self, name: &str, t: TypeCode, file: &str) -> Error {
        let found = match self.value(name) {
            None => "it is absent".to_string(),
            Some(v) => format!("found type {}", v.type_code().name()),
        };
        Error::content(
            file,
            format!(
                "item \"{}\": expected value \"{name}\" of type {}, {found}",
                self.name,
                t.name()
            ),
        )
    }
}

/// What a parse learned besides the tree.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct ParseReport {
    /// Bytes used by the header, the root and (when read) the appended items. Smaller than the
    /// input when a plain read ignored trailing bytes.
    pub consumed: usize,
    /// (offset, what) for each byte pattern the reader accepted but the writer writes in its
    /// standard form: header bytes 58-63 other than `\n 0 .. 0`, a non-UTF-8 file code, a
    /// bool stored as neither 0 nor 1. Empty means that `to_bytes`, when it accepts
    /// the tree, gives back exactly `bytes[..consumed]`.
    pub normalized: Vec<(u64, String)>,
}

/// A whole JBinaryData file: header code, size mode, root item and (for appendable "list"
/// files such as PartInfo / PartOut) the top-level items appended after the root.
#[derive(Debug, Clone, PartialEq)]
pub struct JbdFile {
    /// File code from the header (e.g. `JPartDataBi4`, `JPartDataBi4_Info`).
    pub code: String,
    /// 64-bit array sizes. Forces 64-bit mode on write; the writer also switches by itself when
    /// the tree reaches [`SI64_THRESHOLD`].
    pub si64: bool,
    pub root: Item,
    pub appended: Vec<Item>,
}

impl JbdFile {
    /// A plain file whose code is the root's name (the usual case).
    pub fn new(root: Item) -> JbdFile {
        JbdFile {
            code: root.name.clone(),
            si64: false,
            root,
            appended: Vec::new(),
        }
    }

    /// Reads a whole file including appended items. `expected_code`, when given, must match
    /// the header's code.
    pub fn read(path: &Path, expected_code: Option<&str>) -> Result<JbdFile> {
        let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
        JbdFile::from_bytes(&bytes, &display_name(path), expected_code, true)
    }

    /// Reads only the header and root item, ignoring anything after it (what DualSPHysics does
    /// for plain files).
    pub fn read_plain(path: &Path, expected_code: Option<&str>) -> Result<JbdFile> {
        let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
        JbdFile::from_bytes(&bytes, &display_name(path), expected_code, false)
    }

    /// Parses a buffer. `file` only names the source in errors. With `appended` the items
    /// after the root are read until the end of the buffer; without, they are ignored.
    pub fn from_bytes(
        bytes: &[u8],
        file: &str,
        expected_code: Option<&str>,
        appended: bool,
    ) -> Result<JbdFile> {
        read::parse_file(bytes, file, expected_code, appended).map(|(f, _)| f)
    }

    /// [`JbdFile::from_bytes`] that also tells how many bytes were used and what the reader
    /// normalised (so a caller can tell whether [`JbdFile::to_bytes`] will give the input back).
    pub fn parse(
        bytes: &[u8],
        file: &str,
        expected_code: Option<&str>,
        appended: bool,
    ) -> Result<(JbdFile, ParseReport)> {
        read::parse_file(bytes, file, expected_code, appended)
    }

    /// Serialises the file (header, root, appended items) in DualSPHysics' layout.
    pub fn to_bytes(&self) -> Result<Vec<u8>> {
        write::encode_file(self)
    }

    /// Serialises and writes atomically (temp file + rename).
    pub fn write(&self, path: &Path) -> Result<()> {
        let bytes = self.to_bytes().map_err(|e| rename_file(e, path))?;
        write_atomic(path, &bytes)
    }
}

/// Short file name used in error messages (the last path component, as in
/// `Part_0001.bi4: byte 68: ...`; full paths make the one-line messages unreadable).
pub(crate) fn display_name(path: &Path) -> String {
    path.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| path.display().to_string())
}

/// Replaces the placeholder file name of an in-memory error with the real one.
pub(crate) fn rename_file(e: Error, path: &Path) -> Error {
    let name = display_name(path);
    match e {
        Error::Format { offset, msg, .. } => Error::Format {
            file: name,
            offset,
            msg,
        },
        Error::Content { msg, .. } => Error::Content { file: name, msg },
        other => other,
    }
}

#[cfg(test)]
mod tests;
