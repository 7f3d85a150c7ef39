//! Test-only helpers: a minimal JBinaryData (`.bi4`) reader (formats.md §1, §2.3) and a tiny
//! extractor for the two fields of `expected.json` the tests need.
#![allow(dead_code)]

use std::collections::HashMap;

/// A scalar value of the root item.
#[derive(Debug, Clone, PartialEq)]
pub enum Val {
    Int(i64),
    F64(f64),
    D3([f64; 3]),
    Text(String),
    Other,
}

/// The parts of a Case.bi4 the tests compare.
#[derive(Debug, Default)]
pub struct Bi4 {
    pub root: HashMap<String, Val>,
    pub idp: Vec<u32>,
    pub posd: Vec<[f64; 3]>,
    pub rhop: Vec<f32>,
}

struct R<'a> {
    b: &'a [u8],
    p: usize,
    si64: bool,
}

impl R<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], String> {
        if self.p + n > self.b.len() {
            return Err("truncated file".into());
        }
        let s = &self.b[self.p..self.p + n];
        self.p += n;
        Ok(s)
    }
    fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().unwrap()))
    }
    fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().unwrap()))
    }
    fn str(&mut self) -> Result<String, String> {
        let n = self.u32()? as usize;
        Ok(String::from_utf8_lossy(self.take(n)?).into_owned())
    }
}

fn elem_size(t: i32) -> usize {
    match t {
        2 | 7 | 8 | 11 => 4,
        3 | 4 => 1,
        5 | 6 => 2,
        9 | 10 | 12 => 8,
        20..=22 => 12,
        23 => 24,
        _ => 0,
    }
}

fn f64s(b: &[u8]) -> Vec<f64> {
    b.chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

/// Read the root item and `PART_0000` arrays.
fn item(r: &mut R, out: &mut Bi4, depth: usize) -> Result<(), String> {
    r.u32()?;
    r.str()?;
    let _name = r.str()?;
    r.u32()?;
    r.u32()?;
    r.str()?;
    r.str()?;
    let na = r.u32()?;
    let ni = r.u32()?;
    let vs = r.u32()?;
    if vs > 0 {
        r.str()?;
        let n = r.u32()?;
        for _ in 0..n {
            let name = r.str()?;
            let t = r.u32()? as i32;
            let v = match t {
                1 => Val::Text(r.str()?),
                2 | 7 => Val::Int(i32::from_le_bytes(r.take(4)?.try_into().unwrap()) as i64),
                8 => Val::Int(r.u32()? as i64),
                9 | 10 => Val::Int(r.u64()? as i64),
                12 => Val::F64(f64s(r.take(8)?)[0]),
                23 => {
                    let v = f64s(r.take(24)?);
                    Val::D3([v[0], v[1], v[2]])
                }
                _ => {
                    let s = elem_size(t);
                    r.take(s)?;
                    Val::Other
                }
            };
            if depth == 0 {
                out.root.insert(name, v);
            }
        }
    }
    for _ in 0..na {
        r.u32()?;
        r.str()?;
        let name = r.str()?;
        r.u32()?;
        let t = r.u32()? as i32;
        let (_count, size) = if r.si64 {
            (r.u64()?, r.u64()?)
        } else {
            (r.u32()? as u64, r.u32()? as u64)
        };
        let data = r.take(size as usize)?;
        match name.as_str() {
            "Idp" if t == 8 => {
                out.idp = data
                    .chunks_exact(4)
                    .map(|c| u32::from_le_bytes(c.try_into().unwrap()))
                    .collect()
            }
            "Posd" if t == 23 => {
                out.posd = f64s(data)
                    .chunks_exact(3)
                    .map(|c| [c[0], c[1], c[2]])
                    .collect()
            }
            "Rhop" if t == 11 => {
                out.rhop = data
                    .chunks_exact(4)
                    .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
                    .collect()
            }
            _ => {}
        }
    }
    for _ in 0..ni {
        item(r, out, depth + 1)?;
    }
    Ok(())
}

/// Parse a Case.bi4.
pub fn read_bi4(bytes: &[u8]) -> Result<Bi4, String> {
    if bytes.len() < 64 || &bytes[..9] != b"#FileJBD " {
        return Err("not a JBinaryData file".into());
    }
    let mut r = R {
        b: bytes,
        p: 64,
        si64: bytes[61] != 0,
    };
    let mut out = Bi4::default();
    item(&mut r, &mut out, 0)?;
    Ok(out)
}

/// `blocks_mk_count` of expected.json as (mk, count) pairs.
pub fn expected_blocks(json: &str) -> Vec<(u32, usize)> {
    let Some(p) = json.find("\"blocks_mk_count\"") else {
        return Vec::new();
    };
    let rest = &json[p..];
    let Some(a) = rest.find('[') else {
        return Vec::new();
    };
    let mut depth = 0;
    let mut end = a;
    for (i, c) in rest[a..].char_indices() {
        match c {
            '[' => depth += 1,
            ']' => {
                depth -= 1;
                if depth == 0 {
                    end = a + i;
                    break;
                }
            }
            _ => {}
        }
    }
    let nums: Vec<u64> = rest[a..end]
        .split(|c: char| !c.is_ascii_digit())
        .filter(|s| !s.is_empty())
        .filter_map(|s| s.parse().ok())
        .collect();
    nums.chunks_exact(2)
        .map(|c| (c[0] as u32, c[1] as usize))
        .collect()
}

/// `warnings` of expected.json (strings, sorted).
pub fn expected_warnings(json: &str) -> Vec<String> {
    let Some(p) = json.find("\"warnings\"") else {
        return Vec::new();
    };
    let rest = &json[p + 10..];
    let (Some(a), Some(b)) = (rest.find('['), rest.find(']')) else {
        return Vec::new();
    };
    let mut v: Vec<String> = rest[a + 1..b]
        .split('"')
        .enumerate()
        .filter(|(i, _)| i % 2 == 1)
        .map(|(_, s)| s.to_string())
        .collect();
    v.sort();
    v
}
