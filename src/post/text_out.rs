//! PartVTK's text outputs: `-savecsv` (per-PART CSV plus `_stats.csv`), `-saveascii` and
//! `-saveenergy`. Formats follow the real tool byte for byte: `;` separators with a trailing
//! `;`, CRLF line ends in the CSV/ASCII files (the tool is a Windows program writing in text
//! mode) but LF in the energy file, `%15.7E` floats, `%20.12E` doubles and statistics.

use super::cfmt;
use super::data::ArrayData;

/// One output column group (an array and its name).
#[derive(Debug, Clone, Copy)]
pub struct Column<'a> {
    /// Name in the header.
    pub name: &'a str,
    /// Values.
    pub data: &'a ArrayData,
}

/// Particle counts of the written selection, for the two-line header.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counts {
    /// Fixed boundary particles.
    pub fixed: u32,
    /// Moving boundary particles.
    pub moving: u32,
    /// Floating particles.
    pub floating: u32,
    /// Fluid particles.
    pub fluid: u32,
}

impl Counts {
    /// Counts types (0 fixed, 1 moving, 2 floating, 3 fluid).
    pub fn from_types(types: &[u8]) -> Self {
        let mut c = Counts::default();
        for &t in types {
            match t {
                0 => c.fixed += 1,
                1 => c.moving += 1,
                2 => c.floating += 1,
                _ => c.fluid += 1,
            }
        }
        c
    }

    /// All particles.
    pub fn total(&self) -> u32 {
        self.fixed + self.moving + self.floating + self.fluid
    }
}

const CRLF: &str = "\r\n";

/// Units PartVTK appends to a header name (those of DualSPHysics's data arrays).
pub fn units(name: &str) -> &'static str {
    match name.to_ascii_lowercase().as_str() {
        "pos" => " [m]",
        "vel" => " [m/s]",
        "rhop" => " [kg/m^3]",
        "mass" => " [kg]",
        "press" => " [Pa]",
        "vol" => " [m^3]",
        "ace" => " [m/s^2]",
        "vor" => " [1/s]",
        _ => "",
    }
}

/// The three header lines shared by the CSV and stats files.
fn count_header(time: f64, c: &Counts) -> String {
    format!(
        "TimeStep [s];Np;Nbound;Nfixed;Nmoving;Nfloat;Nfluid{CRLF}{};{};{};{};{};{};{}{CRLF}{CRLF}",
        cfmt::g(time),
        c.total(),
        c.fixed + c.moving + c.floating,
        c.fixed,
        c.moving,
        c.floating,
        c.fluid
    )
}

/// Text of one element in the CSV style (`%u`, `%d`, `%15.7E`, `%20.12E`), components
/// separated by `sep`.
fn value_text(d: &ArrayData, i: usize, sep: &str, float_w: usize) -> String {
    let e7 = |x: f64| cfmt::e(x, float_w, 7);
    let e12 = |x: f64| cfmt::e(x, if float_w == 0 { 0 } else { 20 }, 12);
    match d {
        ArrayData::I8(v) => v.get(i).map_or(String::new(), |x| x.to_string()),
        ArrayData::U8(v) => v.get(i).map_or(String::new(), |x| x.to_string()),
        ArrayData::I16(v) => v.get(i).map_or(String::new(), |x| x.to_string()),
        ArrayData::U16(v) => v.get(i).map_or(String::new(), |x| x.to_string()),
        ArrayData::I32(v) => v.get(i).map_or(String::new(), |x| x.to_string()),
        ArrayData::U32(v) => v.get(i).map_or(String::new(), |x| x.to_string()),
        ArrayData::I64(v) => v.get(i).map_or(String::new(), |x| x.to_string()),
        ArrayData::U64(v) => v.get(i).map_or(String::new(), |x| x.to_string()),
        ArrayData::F32(v) => v.get(i).map_or(String::new(), |&x| e7(f64::from(x))),
        ArrayData::F64(v) => v.get(i).map_or(String::new(), |&x| e12(x)),
        ArrayData::I32x3(v) => v
            .get(i)
            .map_or(String::new(), |e| e.map(|x| x.to_string()).join(sep)),
        ArrayData::U32x3(v) => v
            .get(i)
            .map_or(String::new(), |e| e.map(|x| x.to_string()).join(sep)),
        ArrayData::F32x3(v) => v
            .get(i)
            .map_or(String::new(), |e| e.map(|x| e7(f64::from(x))).join(sep)),
        ArrayData::F64x3(v) => v.get(i).map_or(String::new(), |e| e.map(e12).join(sep)),
    }
}

/// The per-PART CSV (`base_%04u.csv`).
pub fn part_csv(time: f64, counts: &Counts, cols: &[Column<'_>]) -> String {
    let np = cols.first().map_or(0, |c| c.data.len());
    let mut s = count_header(time, counts);
    for c in cols {
        let u = units(c.name);
        if c.data.is_triple() {
            for x in ["x", "y", "z"] {
                s.push_str(&format!("{}.{x}{u};", c.name));
            }
        } else {
            s.push_str(&format!("{}{u};", c.name));
        }
    }
    s.push_str(CRLF);
    for i in 0..np {
        for c in cols {
            s.push_str(&value_text(c.data, i, ";", 15));
            s.push(';');
        }
        s.push_str(CRLF);
    }
    s
}

/// The ASCII file (`base_%04u.asc`): no header, each value preceded by a space, fixed widths by
/// type (`%15.7E` floats, `%10u` uint, `%3u` uchar, `%5u` ushort, `%11d` int, `%20.12E` double).
pub fn part_ascii(cols: &[Column<'_>]) -> String {
    let np = cols.first().map_or(0, |c| c.data.len());
    let mut s = String::new();
    for i in 0..np {
        for c in cols {
            let comps = if c.data.is_triple() { 3 } else { 1 };
            for k in 0..comps {
                s.push(' ');
                s.push_str(&ascii_value(c.data, i, k));
            }
        }
        s.push_str(CRLF);
    }
    s
}

fn ascii_value(d: &ArrayData, i: usize, k: usize) -> String {
    let v = d.get_f64(i)[k];
    match d {
        ArrayData::U8(_) | ArrayData::I8(_) => format!("{:>3}", v as i64),
        ArrayData::U16(_) | ArrayData::I16(_) => format!("{:>5}", v as i64),
        ArrayData::U32(_) | ArrayData::U32x3(_) => format!("{:>10}", v as u64),
        ArrayData::I32(_) | ArrayData::I32x3(_) => format!("{:>11}", v as i64),
        ArrayData::I64(_) | ArrayData::U64(_) => format!("{:>20}", v as i64),
        ArrayData::F32(_) | ArrayData::F32x3(_) => cfmt::e(v, 15, 7),
        ArrayData::F64(_) | ArrayData::F64x3(_) => cfmt::e(v, 20, 12),
    }
}

/// Header of the statistics file (`base_stats.csv`), written once.
pub fn stats_header(time: f64, counts: &Counts, cols: &[Column<'_>]) -> String {
    let mut s = count_header(time, counts);
    s.push_str("Part;Time [s];Count;");
    for c in cols {
        let u = units(c.name);
        let n = c.name;
        if c.data.is_triple() {
            if !n.eq_ignore_ascii_case("pos") {
                s.push_str(&format!("{n}_min{u};{n}_max{u};{n}_mean{u};"));
            }
            for x in ["X", "Y", "Z"] {
                s.push_str(&format!("{n}_{x}min{u};{n}_{x}max{u};{n}_{x}mean{u};"));
            }
        } else {
            s.push_str(&format!("{n}_min{u};{n}_max{u};{n}_mean{u};"));
        }
    }
    s.push_str(CRLF);
    s
}

/// One line of the statistics file: min, max and mean in double (`%20.12E`), and for triples
/// the magnitude first (except for Pos) then each component.
pub fn stats_line(part: u32, time: f64, cols: &[Column<'_>]) -> String {
    let np = cols.first().map_or(0, |c| c.data.len());
    let mut s = format!("{part};{};{np};", cfmt::e(time, 20, 12));
    let fmt3 = |s: &mut String, st: &[f64; 3]| {
        for v in st {
            s.push_str(&cfmt::e(*v, 20, 12));
            s.push(';');
        }
    };
    for c in cols {
        if c.data.is_triple() {
            let mut st = [[0.0f64; 3]; 4];
            for i in 0..np {
                let v = c.data.get_f64(i);
                let m = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                let w = [v[0], v[1], v[2], m];
                for k in 0..4 {
                    if i == 0 {
                        st[k] = [w[k], w[k], 0.0];
                    }
                    st[k][0] = st[k][0].min(w[k]);
                    st[k][1] = st[k][1].max(w[k]);
                    st[k][2] += w[k];
                }
            }
            for st_k in &mut st {
                st_k[2] /= np as f64;
            }
            if !c.name.eq_ignore_ascii_case("pos") {
                fmt3(&mut s, &st[3]);
            }
            for st_k in st.iter().take(3) {
                fmt3(&mut s, st_k);
            }
        } else {
            let mut st = [0.0f64; 3];
            for i in 0..np {
                let v = c.data.get_f64(i)[0];
                if i == 0 {
                    st = [v, v, 0.0];
                }
                st[0] = st[0].min(v);
                st[1] = st[1].max(v);
                st[2] += v;
            }
            st[2] /= np as f64;
            fmt3(&mut s, &st);
        }
    }
    s.push_str(CRLF);
    s
}

/// Header of the energy file.
pub fn energy_header(zero: [f64; 3]) -> String {
    format!(
        "Part;TimeStep [s];Np;E. Kinetic [J];E. Potential [J];E. Internal [J];E. Total [J];;ZeroPos: ({} {} {})\n",
        cfmt::g(zero[0]),
        cfmt::g(zero[1]),
        cfmt::g(zero[2])
    )
}

/// One line of the energy file: sums over the fluid particles of the selection.
pub fn energy_line(part: u32, time: f64, np: usize, sums: [f64; 4]) -> String {
    format!(
        "{part};{};{np};{};{};{};{}\n",
        cfmt::f(time, 6),
        cfmt::f(sums[0], 6),
        cfmt::f(sums[1], 6),
        cfmt::f(sums[2], 6),
        cfmt::f(sums[3], 6)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_layout() {
        let pos = ArrayData::F32x3(vec![[0.0, 0.0, 0.01]]);
        let idp = ArrayData::U32(vec![1]);
        let cols = [
            Column {
                name: "Pos",
                data: &pos,
            },
            Column {
                name: "Idp",
                data: &idp,
            },
        ];
        let c = Counts {
            fixed: 1,
            ..Counts::default()
        };
        let s = part_csv(0.01, &c, &cols);
        assert!(s.starts_with(
            "TimeStep [s];Np;Nbound;Nfixed;Nmoving;Nfloat;Nfluid\r\n0.01;1;1;1;0;0;0\r\n\r\n"
        ));
        assert!(s.contains("Pos.x [m];Pos.y [m];Pos.z [m];Idp;\r\n"));
        assert!(s.ends_with("  0.0000000E+00;  0.0000000E+00;  9.9999998E-03;1;\r\n"));
    }

    #[test]
    fn energy_layout() {
        assert_eq!(
            energy_header([0.0; 3]),
            "Part;TimeStep [s];Np;E. Kinetic [J];E. Potential [J];E. Internal [J];E. Total [J];;ZeroPos: (0 0 0)\n"
        );
        assert_eq!(
            energy_line(5, 0.0500156, 2, [1.0, 2.0, 3.0, 6.0]),
            "5;0.050016;2;1.000000;2.000000;3.000000;6.000000\n"
        );
    }
}
