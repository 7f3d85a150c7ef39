//! XML PolyData (`.vtp`) writer, an isph extension (`-savevtp`) for ParaView users who prefer
//! the XML format (self-describing, readable by VTK's XML readers and Python tools). Same points
//! and arrays as the legacy writer; data are written as ASCII for simplicity and portability.

use super::data::ArrayData;
use super::vtk_legacy::{VtkError, VtkField};
use std::fmt::Write;

fn xml_type(d: &ArrayData) -> Option<(&'static str, usize)> {
    Some(match d {
        ArrayData::I8(_) => ("Int8", 1),
        ArrayData::U8(_) => ("UInt8", 1),
        ArrayData::I16(_) => ("Int16", 1),
        ArrayData::U16(_) => ("UInt16", 1),
        ArrayData::I32(_) => ("Int32", 1),
        ArrayData::U32(_) => ("UInt32", 1),
        ArrayData::F32(_) => ("Float32", 1),
        ArrayData::F64(_) => ("Float64", 1),
        ArrayData::I32x3(_) => ("Int32", 3),
        ArrayData::U32x3(_) => ("UInt32", 3),
        ArrayData::F32x3(_) => ("Float32", 3),
        ArrayData::F64x3(_) => ("Float64", 3),
        ArrayData::I64(_) | ArrayData::U64(_) => return None,
    })
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('"', "&quot;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

fn values(d: &ArrayData) -> String {
    let mut s = String::new();
    for i in 0..d.len() {
        let v = d.get_f64(i);
        let n = if d.is_triple() { 3 } else { 1 };
        for x in v.iter().take(n) {
            match d {
                ArrayData::F32(_) | ArrayData::F32x3(_) => {
                    let _ = write!(s, "{} ", *x as f32);
                }
                _ => {
                    let _ = write!(s, "{x} ");
                }
            }
        }
    }
    s
}

/// Encodes a point cloud as VTK XML PolyData (one vertex per point). Empty sets are written
/// with one dummy point, like the legacy writer.
pub fn encode(points: &[[f32; 3]], fields: &[VtkField<'_>]) -> Result<Vec<u8>, VtkError> {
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
    let mut s = String::new();
    s.push_str("<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n");
    let _ = writeln!(
        s,
        "<PolyData>\n<Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{n}\">"
    );
    s.push_str("<PointData>\n");
    for f in fields {
        let (t, nc) = xml_type(f.data).ok_or_else(|| VtkError::InvalidType(f.name.to_string()))?;
        if f.data.len() != n {
            return Err(VtkError::LengthMismatch(f.name.to_string()));
        }
        let _ = writeln!(
            s,
            "<DataArray type=\"{t}\" Name=\"{}\" NumberOfComponents=\"{nc}\" format=\"ascii\">\n{}\n</DataArray>",
            escape(f.name),
            values(f.data)
        );
    }
    s.push_str("</PointData>\n<Points>\n<DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"ascii\">\n");
    s.push_str(&values(&ArrayData::F32x3(points.to_vec())));
    s.push_str("\n</DataArray>\n</Points>\n<Verts>\n<DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">\n");
    for i in 0..n {
        let _ = write!(s, "{i} ");
    }
    s.push_str("\n</DataArray>\n<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">\n");
    for i in 0..n {
        let _ = write!(s, "{} ", i + 1);
    }
    s.push_str("\n</DataArray>\n</Verts>\n</Piece>\n</PolyData>\n</VTKFile>\n");
    Ok(s.into_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_vtp() {
        let idp = ArrayData::U32(vec![4, 5]);
        let b = encode(
            &[[0.0; 3], [1.0, 2.0, 3.0]],
            &[VtkField {
                name: "Idp",
                data: &idp,
            }],
        )
        .unwrap();
        let s = String::from_utf8(b).unwrap();
        assert!(s.contains("NumberOfPoints=\"2\""));
        assert!(s.contains("Name=\"Idp\""));
        assert!(s.contains("0 0 0 1 2 3"));
    }
}
