//! Scalar values and typed arrays of the JBinaryData container (formats.md §1.2).
//!
//! Each on-disk type code gets its own variant so that reading and re-writing a file can never
//! change a type (a `uint` stays a `uint` even though it would fit an `int`), which is what makes
//! the byte-exact round trip possible.

/// On-disk type codes (formats.md §1.2). Code 0 (null) is never valid on disk.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TypeCode {
    Text = 1,
    Bool = 2,
    Char = 3,
    UChar = 4,
    Short = 5,
    UShort = 6,
    Int = 7,
    UInt = 8,
    LLong = 9,
    ULLong = 10,
    Float = 11,
    Double = 12,
    Int3 = 20,
    UInt3 = 21,
    Float3 = 22,
    Double3 = 23,
}

impl TypeCode {
    /// Maps a raw code to a type; `None` for 0 (null) and undefined codes.
    pub fn from_i32(code: i32) -> Option<TypeCode> {
        use TypeCode::*;
        Some(match code {
            1 => Text,
            2 => Bool,
            3 => Char,
            4 => UChar,
            5 => Short,
            6 => UShort,
            7 => Int,
            8 => UInt,
            9 => LLong,
            10 => ULLong,
            11 => Float,
            12 => Double,
            20 => Int3,
            21 => UInt3,
            22 => Float3,
            23 => Double3,
            _ => return None,
        })
    }

    /// Fixed element size in bytes; `None` for text (variable length).
    pub fn elem_size(self) -> Option<usize> {
        use TypeCode::*;
        Some(match self {
            Text => return None,
            Char | UChar => 1,
            Short | UShort => 2,
            Bool | Int | UInt | Float => 4,
            LLong | ULLong | Double => 8,
            Int3 | UInt3 | Float3 => 12,
            Double3 => 24,
        })
    }

    /// The name DualSPHysics uses in its XML dumps (`uint`, `float3`, ...).
    pub fn name(self) -> &'static str {
        use TypeCode::*;
        match self {
            Text => "text",
            Bool => "bool",
            Char => "char",
            UChar => "uchar",
            Short => "short",
            UShort => "ushort",
            Int => "int",
            UInt => "uint",
            LLong => "llong",
            ULLong => "ullong",
            Float => "float",
            Double => "double",
            Int3 => "int3",
            UInt3 => "uint3",
            Float3 => "float3",
            Double3 => "double3",
        }
    }
}

/// A named scalar value. Text is kept as raw bytes: the format declares no encoding and the
/// round trip must not depend on the bytes being UTF-8.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Text(Vec<u8>),
    /// Stored as an i32; any non-zero value reads as true (the writer emits 0/1).
    Bool(bool),
    Char(i8),
    UChar(u8),
    Short(i16),
    UShort(u16),
    Int(i32),
    UInt(u32),
    LLong(i64),
    ULLong(u64),
    Float(f32),
    Double(f64),
    Int3([i32; 3]),
    UInt3([u32; 3]),
    Float3([f32; 3]),
    Double3([f64; 3]),
}

impl Value {
    /// Convenience constructor for text values.
    pub fn text(s: &str) -> Value {
        Value::Text(s.as_bytes().to_vec())
    }

    pub fn type_code(&self) -> TypeCode {
        use TypeCode as T;
        match self {
            Value::Text(_) => T::Text,
            Value::Bool(_) => T::Bool,
            Value::Char(_) => T::Char,
            Value::UChar(_) => T::UChar,
            Value::Short(_) => T::Short,
            Value::UShort(_) => T::UShort,
            Value::Int(_) => T::Int,
            Value::UInt(_) => T::UInt,
            Value::LLong(_) => T::LLong,
            Value::ULLong(_) => T::ULLong,
            Value::Float(_) => T::Float,
            Value::Double(_) => T::Double,
            Value::Int3(_) => T::Int3,
            Value::UInt3(_) => T::UInt3,
            Value::Float3(_) => T::Float3,
            Value::Double3(_) => T::Double3,
        }
    }

    /// Size of the payload on disk (text includes its 4-byte length).
    pub fn payload_size(&self) -> usize {
        match self {
            Value::Text(t) => 4 + t.len(),
            v => v.type_code().elem_size().unwrap_or(0),
        }
    }

    /// Human-readable rendering used by `isph info` and error messages.
    pub fn display(&self) -> String {
        match self {
            Value::Text(t) => format!("{:?}", String::from_utf8_lossy(t)),
            Value::Bool(b) => b.to_string(),
            Value::Char(v) => v.to_string(),
            Value::UChar(v) => v.to_string(),
            Value::Short(v) => v.to_string(),
            Value::UShort(v) => v.to_string(),
            Value::Int(v) => v.to_string(),
            Value::UInt(v) => v.to_string(),
            Value::LLong(v) => v.to_string(),
            Value::ULLong(v) => v.to_string(),
            Value::Float(v) => format!("{v:?}"),
            Value::Double(v) => format!("{v:?}"),
            Value::Int3(v) => format!("({}, {}, {})", v[0], v[1], v[2]),
            Value::UInt3(v) => format!("({}, {}, {})", v[0], v[1], v[2]),
            Value::Float3(v) => format!("({:?}, {:?}, {:?})", v[0], v[1], v[2]),
            Value::Double3(v) => format!("({:?}, {:?}, {:?})", v[0], v[1], v[2]),
        }
    }
}

/// The data of one array, one variant per type code. Text arrays keep raw bytes per element.
#[derive(Debug, Clone, PartialEq)]
pub enum ArrayData {
    Text(Vec<Vec<u8>>),
    /// Accepted on read as 4-byte i32 elements; the writer refuses it (formats.md §1.2 quirk).
    Bool(Vec<i32>),
    Char(Vec<i8>),
    UChar(Vec<u8>),
    Short(Vec<i16>),
    UShort(Vec<u16>),
    Int(Vec<i32>),
    UInt(Vec<u32>),
    LLong(Vec<i64>),
    ULLong(Vec<u64>),
    Float(Vec<f32>),
    Double(Vec<f64>),
    Int3(Vec<[i32; 3]>),
    UInt3(Vec<[u32; 3]>),
    Float3(Vec<[f32; 3]>),
    Double3(Vec<[f64; 3]>),
}

impl ArrayData {
    pub fn type_code(&self) -> TypeCode {
        use TypeCode as T;
        match self {
            ArrayData::Text(_) => T::Text,
            ArrayData::Bool(_) => T::Bool,
            ArrayData::Char(_) => T::Char,
            ArrayData::UChar(_) => T::UChar,
            ArrayData::Short(_) => T::Short,
            ArrayData::UShort(_) => T::UShort,
            ArrayData::Int(_) => T::Int,
            ArrayData::UInt(_) => T::UInt,
            ArrayData::LLong(_) => T::LLong,
            ArrayData::ULLong(_) => T::ULLong,
            ArrayData::Float(_) => T::Float,
            ArrayData::Double(_) => T::Double,
            ArrayData::Int3(_) => T::Int3,
            ArrayData::UInt3(_) => T::UInt3,
            ArrayData::Float3(_) => T::Float3,
            ArrayData::Double3(_) => T::Double3,
        }
    }

    /// Number of elements (a triple counts as one element).
    pub fn len(&self) -> usize {
        match self {
            ArrayData::Text(v) => v.len(),
            ArrayData::Bool(v) => v.len(),
            ArrayData::Char(v) => v.len(),
            ArrayData::UChar(v) => v.len(),
            ArrayData::Short(v) => v.len(),
            ArrayData::UShort(v) => v.len(),
            ArrayData::Int(v) => v.len(),
            ArrayData::UInt(v) => v.len(),
            ArrayData::LLong(v) => v.len(),
            ArrayData::ULLong(v) => v.len(),
            ArrayData::Float(v) => v.len(),
            ArrayData::Double(v) => v.len(),
            ArrayData::Int3(v) => v.len(),
            ArrayData::UInt3(v) => v.len(),
            ArrayData::Float3(v) => v.len(),
            ArrayData::Double3(v) => v.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Number of data bytes on disk.
    pub fn data_size(&self) -> u64 {
        match self {
            ArrayData::Text(v) => v.iter().map(|s| 4 + s.len() as u64).sum(),
            a => a.len() as u64 * a.type_code().elem_size().unwrap_or(0) as u64,
        }
    }

    /// All components widened to f64, for statistics (`isph info`). Triples are flattened;
    /// text yields nothing.
    pub fn components_f64(&self) -> Vec<f64> {
        fn flat<T: Copy + Into<f64>, const N: usize>(v: &[[T; N]]) -> Vec<f64> {
            v.iter().flat_map(|t| t.iter().map(|&x| x.into())).collect()
        }
        match self {
            ArrayData::Text(_) => Vec::new(),
            ArrayData::Bool(v) => v.iter().map(|&x| x as f64).collect(),
            ArrayData::Char(v) => v.iter().map(|&x| x as f64).collect(),
            ArrayData::UChar(v) => v.iter().map(|&x| x as f64).collect(),
            ArrayData::Short(v) => v.iter().map(|&x| x as f64).collect(),
            ArrayData::UShort(v) => v.iter().map(|&x| x as f64).collect(),
            ArrayData::Int(v) => v.iter().map(|&x| x as f64).collect(),
            ArrayData::UInt(v) => v.iter().map(|&x| x as f64).collect(),
            ArrayData::LLong(v) => v.iter().map(|&x| x as f64).collect(),
            ArrayData::ULLong(v) => v.iter().map(|&x| x as f64).collect(),
            ArrayData::Float(v) => v.iter().map(|&x| x as f64).collect(),
            ArrayData::Double(v) => v.clone(),
            ArrayData::Int3(v) => flat(v),
            ArrayData::UInt3(v) => flat(v),
            ArrayData::Float3(v) => flat(v),
            ArrayData::Double3(v) => flat(v),
        }
    }
}

macro_rules! value_conv {
    ($($t:ty => $variant:ident),* $(,)?) => {
        $(
            impl From<$t> for Value {
                fn from(v: $t) -> Value {
                    Value::$variant(v)
                }
            }
            impl FromValue for $t {
                const TYPE: TypeCode = TypeCode::$variant;
                fn from_value(v: &Value) -> Option<$t> {
                    match v {
                        Value::$variant(x) => Some(*x),
                        _ => None,
                    }
                }
            }
        )*
    };
}

/// Rust types that correspond to exactly one on-disk scalar type, so typed structs can read
/// values generically and a type mismatch is always an error rather than a silent conversion.
pub trait FromValue: Sized {
    const TYPE: TypeCode;
    fn from_value(v: &Value) -> Option<Self>;
}

value_conv! {
    bool => Bool,
    i8 => Char,
    u8 => UChar,
    i16 => Short,
    u16 => UShort,
    i32 => Int,
    u32 => UInt,
    i64 => LLong,
    u64 => ULLong,
    f32 => Float,
    f64 => Double,
    [i32; 3] => Int3,
    [u32; 3] => UInt3,
    [f32; 3] => Float3,
    [f64; 3] => Double3,
}

impl From<&str> for Value {
    fn from(v: &str) -> Value {
        Value::text(v)
    }
}

impl FromValue for String {
    const TYPE: TypeCode = TypeCode::Text;
    fn from_value(v: &Value) -> Option<String> {
        match v {
            Value::Text(t) => String::from_utf8(t.clone()).ok(),
            _ => None,
        }
    }
}

impl ArrayData {
    /// A copy with elements reordered: element `k` of the result is element `order[k]`.
    /// `None` when an index is out of range. Used to put Part arrays in Idp order.
    pub fn permuted(&self, order: &[usize]) -> Option<ArrayData> {
        fn p<T: Clone>(v: &[T], order: &[usize]) -> Option<Vec<T>> {
            order.iter().map(|&i| v.get(i).cloned()).collect()
        }
        Some(match self {
            ArrayData::Text(v) => ArrayData::Text(p(v, order)?),
            ArrayData::Bool(v) => ArrayData::Bool(p(v, order)?),
            ArrayData::Char(v) => ArrayData::Char(p(v, order)?),
            ArrayData::UChar(v) => ArrayData::UChar(p(v, order)?),
            ArrayData::Short(v) => ArrayData::Short(p(v, order)?),
            ArrayData::UShort(v) => ArrayData::UShort(p(v, order)?),
            ArrayData::Int(v) => ArrayData::Int(p(v, order)?),
            ArrayData::UInt(v) => ArrayData::UInt(p(v, order)?),
            ArrayData::LLong(v) => ArrayData::LLong(p(v, order)?),
            ArrayData::ULLong(v) => ArrayData::ULLong(p(v, order)?),
            ArrayData::Float(v) => ArrayData::Float(p(v, order)?),
            ArrayData::Double(v) => ArrayData::Double(p(v, order)?),
            ArrayData::Int3(v) => ArrayData::Int3(p(v, order)?),
            ArrayData::UInt3(v) => ArrayData::UInt3(p(v, order)?),
            ArrayData::Float3(v) => ArrayData::Float3(p(v, order)?),
            ArrayData::Double3(v) => ArrayData::Double3(p(v, order)?),
        })
    }
}
