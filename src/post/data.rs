//! In-memory particle data as the post-processing tools see it: named, typed arrays in file
//! order plus the run constants they need. Kept independent of the container reader so that the
//! writers and the variable logic can be tested with plain vectors.

/// Typed array contents. Element types are those of the JBinaryData type table (formats.md §1.2)
/// that may appear as Part arrays; PartVTK keeps them as they are (no widening) in its output.
#[derive(Debug, Clone, PartialEq)]
pub enum ArrayData {
    /// `char`
    I8(Vec<i8>),
    /// `uchar`
    U8(Vec<u8>),
    /// `short`
    I16(Vec<i16>),
    /// `ushort`
    U16(Vec<u16>),
    /// `int`
    I32(Vec<i32>),
    /// `uint`
    U32(Vec<u32>),
    /// `llong` (PartVTK refuses it)
    I64(Vec<i64>),
    /// `ullong` (PartVTK refuses it)
    U64(Vec<u64>),
    /// `float`
    F32(Vec<f32>),
    /// `double`
    F64(Vec<f64>),
    /// `int3`
    I32x3(Vec<[i32; 3]>),
    /// `uint3`
    U32x3(Vec<[u32; 3]>),
    /// `float3`
    F32x3(Vec<[f32; 3]>),
    /// `double3`
    F64x3(Vec<[f64; 3]>),
}

impl ArrayData {
    /// Number of elements (triples count as one).
    pub fn len(&self) -> usize {
        match self {
            ArrayData::I8(v) => v.len(),
            ArrayData::U8(v) => v.len(),
            ArrayData::I16(v) => v.len(),
            ArrayData::U16(v) => v.len(),
            ArrayData::I32(v) => v.len(),
            ArrayData::U32(v) => v.len(),
            ArrayData::I64(v) => v.len(),
            ArrayData::U64(v) => v.len(),
            ArrayData::F32(v) => v.len(),
            ArrayData::F64(v) => v.len(),
            ArrayData::I32x3(v) => v.len(),
            ArrayData::U32x3(v) => v.len(),
            ArrayData::F32x3(v) => v.len(),
            ArrayData::F64x3(v) => v.len(),
        }
    }

    /// True when there are no elements.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// True for the triple types.
    pub fn is_triple(&self) -> bool {
        matches!(
            self,
            ArrayData::I32x3(_) | ArrayData::U32x3(_) | ArrayData::F32x3(_) | ArrayData::F64x3(_)
        )
    }

    /// True for the 8-byte integer types, which PartVTK's writers do not support.
    pub fn is_wide_int(&self) -> bool {
        matches!(self, ArrayData::I64(_) | ArrayData::U64(_))
    }

    /// A new array holding the elements at `idx` (in that order).
    pub fn select(&self, idx: &[usize]) -> ArrayData {
        fn s<T: Copy>(v: &[T], idx: &[usize]) -> Vec<T> {
            idx.iter().filter_map(|&i| v.get(i).copied()).collect()
        }
        match self {
            ArrayData::I8(v) => ArrayData::I8(s(v, idx)),
            ArrayData::U8(v) => ArrayData::U8(s(v, idx)),
            ArrayData::I16(v) => ArrayData::I16(s(v, idx)),
            ArrayData::U16(v) => ArrayData::U16(s(v, idx)),
            ArrayData::I32(v) => ArrayData::I32(s(v, idx)),
            ArrayData::U32(v) => ArrayData::U32(s(v, idx)),
            ArrayData::I64(v) => ArrayData::I64(s(v, idx)),
            ArrayData::U64(v) => ArrayData::U64(s(v, idx)),
            ArrayData::F32(v) => ArrayData::F32(s(v, idx)),
            ArrayData::F64(v) => ArrayData::F64(s(v, idx)),
            ArrayData::I32x3(v) => ArrayData::I32x3(s(v, idx)),
            ArrayData::U32x3(v) => ArrayData::U32x3(s(v, idx)),
            ArrayData::F32x3(v) => ArrayData::F32x3(s(v, idx)),
            ArrayData::F64x3(v) => ArrayData::F64x3(s(v, idx)),
        }
    }

    /// An array of the same type with `n` zero elements (the dummy point of an empty output).
    pub fn zeros_like(&self, n: usize) -> ArrayData {
        match self {
            ArrayData::I8(_) => ArrayData::I8(vec![0; n]),
            ArrayData::U8(_) => ArrayData::U8(vec![0; n]),
            ArrayData::I16(_) => ArrayData::I16(vec![0; n]),
            ArrayData::U16(_) => ArrayData::U16(vec![0; n]),
            ArrayData::I32(_) => ArrayData::I32(vec![0; n]),
            ArrayData::U32(_) => ArrayData::U32(vec![0; n]),
            ArrayData::I64(_) => ArrayData::I64(vec![0; n]),
            ArrayData::U64(_) => ArrayData::U64(vec![0; n]),
            ArrayData::F32(_) => ArrayData::F32(vec![0.0; n]),
            ArrayData::F64(_) => ArrayData::F64(vec![0.0; n]),
            ArrayData::I32x3(_) => ArrayData::I32x3(vec![[0; 3]; n]),
            ArrayData::U32x3(_) => ArrayData::U32x3(vec![[0; 3]; n]),
            ArrayData::F32x3(_) => ArrayData::F32x3(vec![[0.0; 3]; n]),
            ArrayData::F64x3(_) => ArrayData::F64x3(vec![[0.0; 3]; n]),
        }
    }

    /// Component `c` (0..3) of a triple array as a scalar array of the base type; `None` for
    /// scalar arrays.
    pub fn component(&self, c: usize) -> Option<ArrayData> {
        let c = c.min(2);
        Some(match self {
            ArrayData::I32x3(v) => ArrayData::I32(v.iter().map(|e| e[c]).collect()),
            ArrayData::U32x3(v) => ArrayData::U32(v.iter().map(|e| e[c]).collect()),
            ArrayData::F32x3(v) => ArrayData::F32(v.iter().map(|e| e[c]).collect()),
            ArrayData::F64x3(v) => ArrayData::F64(v.iter().map(|e| e[c]).collect()),
            _ => return None,
        })
    }

    /// Element `i` as doubles (scalars in `[0]`), for statistics.
    pub fn get_f64(&self, i: usize) -> [f64; 3] {
        let z = [0.0; 3];
        let s = |x: f64| [x, 0.0, 0.0];
        match self {
            ArrayData::I8(v) => v.get(i).map_or(z, |&x| s(f64::from(x))),
            ArrayData::U8(v) => v.get(i).map_or(z, |&x| s(f64::from(x))),
            ArrayData::I16(v) => v.get(i).map_or(z, |&x| s(f64::from(x))),
            ArrayData::U16(v) => v.get(i).map_or(z, |&x| s(f64::from(x))),
            ArrayData::I32(v) => v.get(i).map_or(z, |&x| s(f64::from(x))),
            ArrayData::U32(v) => v.get(i).map_or(z, |&x| s(f64::from(x))),
            ArrayData::I64(v) => v.get(i).map_or(z, |&x| s(x as f64)),
            ArrayData::U64(v) => v.get(i).map_or(z, |&x| s(x as f64)),
            ArrayData::F32(v) => v.get(i).map_or(z, |&x| s(f64::from(x))),
            ArrayData::F64(v) => v.get(i).map_or(z, |&x| s(x)),
            ArrayData::I32x3(v) => v.get(i).map_or(z, |e| e.map(f64::from)),
            ArrayData::U32x3(v) => v.get(i).map_or(z, |e| e.map(f64::from)),
            ArrayData::F32x3(v) => v.get(i).map_or(z, |e| e.map(f64::from)),
            ArrayData::F64x3(v) => v.get(i).map_or(z, |&e| e),
        }
    }
}

/// One named array.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedArray {
    /// Name with the file's spelling.
    pub name: String,
    /// Contents.
    pub data: ArrayData,
}

/// One mk block of Part_Head (formats.md §3.4); `begin` is accumulated by the reader.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MkBlock {
    /// 0 fixed, 1 moving, 2 floating, 3 fluid.
    pub kind: u8,
    /// Global mk.
    pub mk: u32,
    /// First Idp of the block.
    pub begin: u64,
    /// Number of particles.
    pub count: u64,
}

/// Run constants the tools need (from the Part root, falling back on Part_Head).
#[derive(Debug, Clone, PartialEq)]
pub struct RunConsts {
    /// 2-D simulation.
    pub data2d: bool,
    /// Smoothing length.
    pub h: f64,
    /// Initial particle distance.
    pub dp: f64,
    /// Tait constant B.
    pub b: f64,
    /// Reference density.
    pub rhop0: f64,
    /// Tait exponent.
    pub gamma: f64,
    /// Mass of boundary particles.
    pub mass_bound: f64,
    /// Mass of fluid particles.
    pub mass_fluid: f64,
    /// Initial case counts.
    pub case_nfixed: u64,
    /// Moving boundary particles.
    pub case_nmoving: u64,
    /// Floating particles.
    pub case_nfloat: u64,
    /// Fluid particles.
    pub case_nfluid: u64,
    /// Gravity (Part_Head, float3).
    pub gravity: [f32; 3],
    /// Viscosity type (1 artificial, 2 laminar+SPS, 3 laminar).
    pub visco_type: u32,
    /// Viscosity value.
    pub visco_value: f32,
    /// Viscosity factor for boundaries.
    pub visco_bound_factor: f32,
}

impl Default for RunConsts {
    fn default() -> Self {
        Self {
            data2d: false,
            h: 0.0,
            dp: 0.0,
            b: 0.0,
            rhop0: 1000.0,
            gamma: 7.0,
            mass_bound: 0.0,
            mass_fluid: 0.0,
            case_nfixed: 0,
            case_nmoving: 0,
            case_nfloat: 0,
            case_nfluid: 0,
            gravity: [0.0, 0.0, -9.81],
            visco_type: 1,
            visco_value: 0.0,
            visco_bound_factor: 1.0,
        }
    }
}

impl RunConsts {
    /// Particle type from its Idp: 0 fixed, 1 moving, 2 floating, 3 fluid (Idp ranges of the
    /// initial case, formats.md §2.1).
    pub fn type_of(&self, idp: u32) -> u8 {
        let id = u64::from(idp);
        let f = self.case_nfixed;
        let m = f + self.case_nmoving;
        let fl = m + self.case_nfloat;
        if id < f {
            0
        } else if id < m {
            1
        } else if id < fl {
            2
        } else {
            3
        }
    }
}

/// One PART as loaded from `Part_%04u.bi4`.
#[derive(Debug, Clone, PartialEq)]
pub struct PartData {
    /// PART number.
    pub cpart: u32,
    /// Physical time.
    pub time: f64,
    /// Arrays in file order (`Idp`, `Pos`/`Posd`, `Vel`, `Rhop`, extra arrays…).
    pub arrays: Vec<NamedArray>,
}

impl PartData {
    /// Array by exact name.
    pub fn array(&self, name: &str) -> Option<&ArrayData> {
        self.arrays.iter().find(|a| a.name == name).map(|a| &a.data)
    }

    /// Number of particles (length of `Idp`).
    pub fn np(&self) -> usize {
        self.array("Idp").map_or(0, ArrayData::len)
    }

    /// Idp values (empty when absent or of an unexpected type).
    pub fn idp(&self) -> &[u32] {
        match self.array("Idp") {
            Some(ArrayData::U32(v)) => v,
            _ => &[],
        }
    }

    /// Positions as float (Posd narrowed, as PartVTK does for its points).
    pub fn pos_f32(&self) -> Vec<[f32; 3]> {
        match self.array("Pos").or_else(|| self.array("Posd")) {
            Some(ArrayData::F32x3(v)) => v.clone(),
            Some(ArrayData::F64x3(v)) => v.iter().map(|p| p.map(|x| x as f32)).collect(),
            _ => Vec::new(),
        }
    }

    /// Positions as double.
    pub fn pos_f64(&self) -> Vec<[f64; 3]> {
        match self.array("Posd").or_else(|| self.array("Pos")) {
            Some(ArrayData::F32x3(v)) => v.iter().map(|p| p.map(f64::from)).collect(),
            Some(ArrayData::F64x3(v)) => v.clone(),
            _ => Vec::new(),
        }
    }

    /// A float3 array (`Vel`), empty when absent.
    pub fn f32x3(&self, name: &str) -> &[[f32; 3]] {
        match self.array(name) {
            Some(ArrayData::F32x3(v)) => v,
            _ => &[],
        }
    }

    /// A float array (`Rhop`), empty when absent.
    pub fn f32s(&self, name: &str) -> &[f32] {
        match self.array(name) {
            Some(ArrayData::F32(v)) => v,
            _ => &[],
        }
    }
}
