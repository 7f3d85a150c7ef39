//! Legacy VTK writer with the exact layout of PartVTK v5.4 (fixtures/partvtk/README.md, "VTK
//! flavour"): binary big-endian POLYDATA, one vertex per point, the first array as `SCALARS`, the
//! others after one `FIELD FieldData k` line, every binary block followed by `\n`.
//!
//! Unlike DualSPHysics's own writer (which widens everything to short/int/float), PartVTK keeps
//! each array's type, so a `uchar` stays `unsigned_char` and a `double` stays `double`.

use super::data::ArrayData;
use std::fmt;

/// One output array.
#[derive(Debug, Clone, Copy)]
pub struct VtkField<'a> {
    /// Name written in the file.
    pub name: &'a str,
    /// Values, one element per point.
    pub data: &'a ArrayData,
}

/// Why a VTK file cannot be encoded.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum VtkError {
    /// 8-byte integers have no VTK type in PartVTK (its message: "The type of field is invalid.").
    InvalidType(String),
    /// An array does not have one element per point.
    LengthMismatch(String),
}

impl fmt::Display for VtkError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            VtkError::InvalidType(_) => f.write_str("The type of field is invalid."),
            VtkError::LengthMismatch(n) => {
                write!(f, "The number of values of array '{n}' is invalid.")
            }
        }
    }
}

impl std::error::Error for VtkError {}

/// VTK type name and number of components.
pub fn vtk_type(data: &ArrayData) -> Option<(&'static str, usize)> {
    Some(match data {
        ArrayData::I8(_) => ("char", 1),
        ArrayData::U8(_) => ("unsigned_char", 1),
        ArrayData::I16(_) => ("short", 1),
        ArrayData::U16(_) => ("unsigned_short", 1),
        ArrayData::I32(_) => ("int", 1),
        ArrayData::U32(_) => ("unsigned_int", 1),
        ArrayData::F32(_) => ("float", 1),
        ArrayData::F64(_) => ("double", 1),
        ArrayData::I32x3(_) => ("int", 3),
        ArrayData::U32x3(_) => ("unsigned_int", 3),
        ArrayData::F32x3(_) => ("float", 3),
        ArrayData::F64x3(_) => ("double", 3),
        ArrayData::I64(_) | ArrayData::U64(_) => return None,
    })
}

/// Appends the big-endian bytes of `data`.
fn push_be(out: &mut Vec<u8>, data: &ArrayData) {
    match data {
        ArrayData::I8(v) => out.extend(v.iter().map(|x| x.to_be_bytes()[0])),
        ArrayData::U8(v) => out.extend_from_slice(v),
        ArrayData::I16(v) => v
            .iter()
            .for_each(|x| out.extend_from_slice(&x.to_be_bytes())),
        ArrayData::U16(v) => v
            .iter()
            .for_each(|x| out.extend_from_slice(&x.to_be_bytes())),
        ArrayData::I32(v) => v
            .iter()
            .for_each(|x| out.extend_from_slice(&x.to_be_bytes())),
        ArrayData::U32(v) => v
            .iter()
            .for_each(|x| out.extend_from_slice(&x.to_be_bytes())),
        ArrayData::I64(v) => v
            .iter()
            .for_each(|x| out.extend_from_slice(&x.to_be_bytes())),
        ArrayData::U64(v) => v
            .iter()
            .for_each(|x| out.extend_from_slice(&x.to_be_bytes())),
        ArrayData::F32(v) => v
            .iter()
            .for_each(|x| out.extend_from_slice(&x.to_be_bytes())),
        ArrayData::F64(v) => v
            .iter()
            .for_each(|x| out.extend_from_slice(&x.to_be_bytes())),
        ArrayData::I32x3(v) => v
            .iter()
            .flatten()
            .for_each(|x| out.extend_from_slice(&x.to_be_bytes())),
        ArrayData::U32x3(v) => v
            .iter()
            .flatten()
            .for_each(|x| out.extend_from_slice(&x.to_be_bytes())),
        ArrayData::F32x3(v) => v
            .iter()
            .flatten()
            .for_each(|x| out.extend_from_slice(&x.to_be_bytes())),
        ArrayData::F64x3(v) => v
            .iter()
            .flatten()
            .for_each(|x| out.extend_from_slice(&x.to_be_bytes())),
    }
}

/// Encodes a point cloud. An empty set is written, as PartVTK does, as one dummy point at the
/// origin whose arrays hold a single zero (ParaView cannot open `POINTS 0` files in a series).
/// With no fields the file stops after the VERTICES block.
pub fn encode(points: &[[f32; 3]], fields: &[VtkField<'_>]) -> Result<Vec<u8>, VtkError> {
    for f in fields {
        if vtk_type(f.data).is_none() {
            return Err(VtkError::InvalidType(f.name.to_string()));
        }
        if f.data.len() != points.len() {
            return Err(VtkError::LengthMismatch(f.name.to_string()));
        }
    }
    if points.is_empty() {
        let zeros: Vec<ArrayData> = fields.iter().map(|f| f.data.zeros_like(1)).collect();
        let dummy: Vec<VtkField<'_>> = fields
            .iter()
            .zip(&zeros)
            .map(|(f, z)| VtkField {
                name: f.name,
                data: z,
            })
            .collect();
        return encode(&[[0.0; 3]], &dummy);
    }
    let n = points.len();
    let bytes_hint: usize =
        200 + n * 20 + fields.iter().map(|f| f.data.len() * 12 + 64).sum::<usize>();
    let mut out = Vec::with_capacity(bytes_hint);
    out.extend_from_slice(b"# vtk DataFile Version 3.0\nvtk output\nBINARY\nDATASET POLYDATA\n");
    out.extend_from_slice(format!("POINTS {n} float\n").as_bytes());
    for p in points {
        for c in p {
            out.extend_from_slice(&c.to_be_bytes());
        }
    }
    out.push(b'\n');
    out.extend_from_slice(format!("VERTICES {n} {}\n", 2 * n).as_bytes());
    for i in 0..n {
        out.extend_from_slice(&1u32.to_be_bytes());
        out.extend_from_slice(&(i as u32).to_be_bytes());
    }
    out.push(b'\n');
    if fields.is_empty() {
        return Ok(out);
    }
    out.extend_from_slice(format!("POINT_DATA {n}\n").as_bytes());
    for (k, f) in fields.iter().enumerate() {
        let (tname, ncomp) =
            vtk_type(f.data).ok_or_else(|| VtkError::InvalidType(f.name.to_string()))?;
        if k == 0 {
            let comp = if ncomp == 3 { " 3" } else { "" };
            out.extend_from_slice(
                format!("SCALARS {} {tname}{comp}\nLOOKUP_TABLE default\n", f.name).as_bytes(),
            );
        } else {
            if k == 1 {
                out.extend_from_slice(format!("FIELD FieldData {}\n", fields.len() - 1).as_bytes());
            }
            out.extend_from_slice(format!("{} {ncomp} {n} {tname}\n", f.name).as_bytes());
        }
        push_be(&mut out, f.data);
        out.push(b'\n');
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_of_two_fields() {
        let idp = ArrayData::U32(vec![7]);
        let ty = ArrayData::U8(vec![3]);
        let f = [
            VtkField {
                name: "Idp",
                data: &idp,
            },
            VtkField {
                name: "Type",
                data: &ty,
            },
        ];
        let b = encode(&[[1.0, 2.0, 3.0]], &f).unwrap();
        let head =
            b"# vtk DataFile Version 3.0\nvtk output\nBINARY\nDATASET POLYDATA\nPOINTS 1 float\n";
        assert!(b.starts_with(head));
        let s = String::from_utf8_lossy(&b);
        assert!(s.contains("SCALARS Idp unsigned_int\nLOOKUP_TABLE default\n"));
        assert!(s.contains("FIELD FieldData 1\nType 1 1 unsigned_char\n"));
        assert_eq!(*b.last().unwrap(), b'\n');
        assert_eq!(&b[b.len() - 2..], &[3u8, b'\n']);
    }

    #[test]
    fn empty_set_is_one_dummy_point() {
        let idp = ArrayData::U32(vec![]);
        let b = encode(
            &[],
            &[VtkField {
                name: "Idp",
                data: &idp,
            }],
        )
        .unwrap();
        let s = String::from_utf8_lossy(&b);
        assert!(s.contains("POINTS 1 float\n"));
        assert!(s.contains("POINT_DATA 1\n"));
    }

    #[test]
    fn wide_ints_are_refused() {
        let v = ArrayData::I64(vec![1]);
        let e = encode(
            &[[0.0; 3]],
            &[VtkField {
                name: "L",
                data: &v,
            }],
        )
        .unwrap_err();
        assert_eq!(e.to_string(), "The type of field is invalid.");
    }
}
