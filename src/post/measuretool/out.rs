//! MeasureTool's output files, byte for byte as the real tool writes them (fixture rows 11, 12,
//! 23, 24): one CSV per variable with CRLF line ends (the Windows tool writes text mode) and
//! `%g` numbers, the `_PointsDef.vtk` of the interpolation points (double coordinates, `Idx`),
//! and the `_EtaLinesDef.vtk` of the elevation lines.

use crate::post::cfmt::g;

/// Line end of the real tool's text files.
pub const EOL: &str = "\r\n";

/// One measured variable: name, unit and components (1 or 3).
#[derive(Debug, Clone, PartialEq)]
pub struct CsvVar {
    /// File suffix and column name (`Vel`, `Press`, `Elevation`).
    pub name: String,
    /// Unit shown in brackets (`m/s`); empty for none.
    pub unit: String,
    /// 1 or 3.
    pub ncomp: usize,
}

fn unit(u: &str) -> String {
    if u.is_empty() {
        String::new()
    } else {
        format!(" [{u}]")
    }
}

/// Header of a variable's CSV: the point positions (unless `nopos`) and the column line.
pub fn csv_header(v: &CsvVar, points: &[[f64; 3]], sep: char, nopos: bool) -> String {
    let mut s = String::new();
    if !nopos {
        if v.ncomp == 3 {
            s.push_str(&format!(" {sep}Pos X/Y/Z [m]:"));
            for p in points {
                for c in p {
                    s.push_str(&format!("{sep}{}", g(*c)));
                }
            }
            s.push_str(EOL);
        } else {
            for (a, name) in ["PosX", "PosY", "PosZ"].iter().enumerate() {
                s.push_str(&format!(" {sep}{name} [m]:"));
                for p in points {
                    s.push_str(&format!("{sep}{}", g(p[a])));
                }
                s.push_str(EOL);
            }
        }
    }
    s.push_str(&format!("Part{sep}Time [s]"));
    let u = unit(&v.unit);
    for i in 0..points.len() {
        if v.ncomp == 3 {
            for c in ["x", "y", "z"] {
                s.push_str(&format!("{sep}{}_{i}.{c}{u}", v.name));
            }
        } else {
            s.push_str(&format!("{sep}{}_{i}{u}", v.name));
        }
    }
    s.push_str(EOL);
    s
}

/// One line of values (`values.len()` = points × components).
pub fn csv_line(part: u32, time: f64, values: &[f32], sep: char) -> String {
    let mut s = format!("{part}{sep}{}", g(time));
    for v in values {
        s.push_str(&format!("{sep}{}", g(f64::from(*v))));
    }
    s.push_str(EOL);
    s
}

const VTK_HEAD: &[u8] = b"# vtk DataFile Version 3.0\nvtk output\nBINARY\nDATASET POLYDATA\n";

fn push_u32s(out: &mut Vec<u8>, v: impl IntoIterator<Item = u32>) {
    for x in v {
        out.extend_from_slice(&x.to_be_bytes());
    }
    out.push(b'\n');
}

/// `_PointsDef.vtk`: the points in double, one vertex each, and their index `Idx`.
pub fn points_def_vtk(points: &[[f64; 3]]) -> Vec<u8> {
    let n = points.len();
    let mut out = VTK_HEAD.to_vec();
    out.extend_from_slice(format!("POINTS {n} double\n").as_bytes());
    for c in points.iter().flatten() {
        out.extend_from_slice(&c.to_be_bytes());
    }
    out.push(b'\n');
    out.extend_from_slice(format!("VERTICES {n} {}\n", 2 * n).as_bytes());
    push_u32s(&mut out, (0..n as u32).flat_map(|i| [1, i]));
    out.extend_from_slice(
        format!("POINT_DATA {n}\nSCALARS Idx unsigned_int\nLOOKUP_TABLE default\n").as_bytes(),
    );
    push_u32s(&mut out, 0..n as u32);
    out
}

/// `_EtaLinesDef.vtk`: one line cell per eta line from its lowest to its highest point
/// (float coordinates), cell data `Id` (1-based) and `ObjId` (0-based).
pub fn eta_lines_vtk(lines: &[([f64; 3], [f64; 3])]) -> Vec<u8> {
    let n = lines.len();
    let mut out = VTK_HEAD.to_vec();
    out.extend_from_slice(format!("POINTS {} float\n", 2 * n).as_bytes());
    for (a, b) in lines {
        for c in a.iter().chain(b) {
            out.extend_from_slice(&(*c as f32).to_be_bytes());
        }
    }
    out.push(b'\n');
    out.extend_from_slice(format!("LINES {n} {}\n", 3 * n).as_bytes());
    push_u32s(&mut out, (0..n as u32).flat_map(|i| [2, 2 * i, 2 * i + 1]));
    out.extend_from_slice(
        format!("CELL_DATA {n}\nSCALARS Id int\nLOOKUP_TABLE default\n").as_bytes(),
    );
    push_u32s(&mut out, 1..=n as u32);
    out.extend_from_slice(format!("FIELD FieldData 1\nObjId 1 {n} int\n").as_bytes());
    push_u32s(&mut out, 0..n as u32);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scalar_csv_layout() {
        let v = CsvVar {
            name: "Press".into(),
            unit: "Pa".into(),
            ncomp: 1,
        };
        let pts = [[0.2, 0.0, 0.2], [0.4, 0.0, 0.2]];
        let s = csv_header(&v, &pts, ';', false)
            + &csv_line(5, 0.05001562505303113, &[123.5, 1.0], ';');
        assert_eq!(
            s,
            " ;PosX [m]:;0.2;0.4\r\n ;PosY [m]:;0;0\r\n ;PosZ [m]:;0.2;0.2\r\n\
             Part;Time [s];Press_0 [Pa];Press_1 [Pa]\r\n5;0.0500156;123.5;1\r\n"
        );
    }
}
