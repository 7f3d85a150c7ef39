//! Interpolation points of MeasureTool: `-pointsdef:` definitions and `-points <file>`.
//!
//! `pt=x:y:z` is one point; `ptls[x=b:s:n,y=…,z=…]` a grid given by begin/step/count and
//! `ptels[x=b:s:e,…]` one given by begin/step/end, as in the points file's `POINTSLIST` and
//! `POINTSENDLIST`. Grid points are generated as `begin + k·step` in double (fixture row 12
//! matches this bit for bit, not an accumulated sum) with z varying fastest, so that the points
//! of one vertical line (an eta line of `-elevation`) are consecutive.

/// One regular grid of points.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// First point.
    pub pos0: [f64; 3],
    /// Step per axis.
    pub step: [f64; 3],
    /// Number of points per axis.
    pub count: [usize; 3],
}

impl Grid {
    /// Points, z fastest.
    pub fn points(&self) -> Vec<[f64; 3]> {
        let mut out = Vec::with_capacity(self.count.iter().product());
        for i in 0..self.count[0] {
            for j in 0..self.count[1] {
                for k in 0..self.count[2] {
                    let c = [i, j, k];
                    out.push(std::array::from_fn(|a| {
                        self.pos0[a] + c[a] as f64 * self.step[a]
                    }));
                }
            }
        }
        out
    }
}

/// The interpolation points and how they were defined.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PointSet {
    /// All points in order.
    pub points: Vec<[f64; 3]>,
    /// Grids among the definitions (for the console and the eta lines).
    pub grids: Vec<Grid>,
    /// Index in `points` of the first point of each grid.
    pub grid_starts: Vec<usize>,
}

impl PointSet {
    fn add_grid(&mut self, g: Grid) {
        self.grid_starts.push(self.points.len());
        self.points.extend(g.points());
        self.grids.push(g);
    }
}

fn bad(def: &str) -> String {
    format!("The definition of points '{def}' is invalid.")
}

fn num(s: &str, def: &str) -> Result<f64, String> {
    s.trim()
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| bad(def))
}

/// Number of points from begin to end (inclusive) with `step`; a small tolerance absorbs the
/// rounding of `(end-begin)/step` (2.1/0.02 = 105.00000000000001).
fn count_to_end(b: f64, s: f64, e: f64) -> Option<usize> {
    if s == 0.0 || e == b {
        return Some(1);
    }
    let n = (e - b) / s;
    if !(-1e-9..=1e8).contains(&n) {
        return None;
    }
    Some((n + 1e-6).floor() as usize + 1)
}

/// `x=b:s:n` triples of a grid definition; axes not given are one point at 0.
fn parse_grid(body: &str, ends: bool, def: &str) -> Result<Grid, String> {
    let mut g = Grid {
        pos0: [0.0; 3],
        step: [0.0; 3],
        count: [1; 3],
    };
    for part in body.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (axis, vals) = part.split_once('=').ok_or_else(|| bad(def))?;
        let a = match axis.trim().to_ascii_lowercase().as_str() {
            "x" => 0,
            "y" => 1,
            "z" => 2,
            _ => return Err(bad(def)),
        };
        let v: Vec<&str> = vals.split(':').collect();
        if v.len() != 3 {
            return Err(bad(def));
        }
        let (b, s, t) = (num(v[0], def)?, num(v[1], def)?, num(v[2], def)?);
        g.pos0[a] = b;
        g.step[a] = s;
        g.count[a] = if ends {
            count_to_end(b, s, t).ok_or_else(|| bad(def))?
        } else if t >= 1.0 && t.fract() == 0.0 && t <= 1e8 {
            t as usize
        } else {
            return Err(bad(def));
        };
    }
    if g.count.iter().product::<usize>() > 10_000_000 {
        return Err(bad(def));
    }
    Ok(g)
}

/// Splits at commas outside brackets.
fn split_top(s: &str) -> Vec<&str> {
    let (mut out, mut depth, mut start) = (Vec::new(), 0i32, 0);
    for (i, c) in s.char_indices() {
        match c {
            '[' => depth += 1,
            ']' => depth -= 1,
            ',' if depth == 0 => {
                out.push(&s[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    out.push(&s[start..]);
    out
}

/// Parses a `-pointsdef:` value and appends its points to `set`.
pub fn parse_def(def: &str, set: &mut PointSet) -> Result<(), String> {
    for item in split_top(def).into_iter().map(str::trim) {
        if item.is_empty() {
            continue;
        }
        let low = item.to_ascii_lowercase();
        if let Some(v) = low.strip_prefix("pt=") {
            let c: Vec<&str> = v.split(':').collect();
            if c.len() != 3 {
                return Err(bad(item));
            }
            set.points
                .push([num(c[0], item)?, num(c[1], item)?, num(c[2], item)?]);
        } else if let Some(body) = bracket(&low, "ptls") {
            set.add_grid(parse_grid(body, false, item)?);
        } else if let Some(body) = bracket(&low, "ptels") {
            set.add_grid(parse_grid(body, true, item)?);
        } else {
            return Err(bad(item));
        }
    }
    if set.points.is_empty() {
        return Err(bad(def));
    }
    Ok(())
}

fn bracket<'a>(s: &'a str, name: &str) -> Option<&'a str> {
    s.strip_prefix(name)?.strip_prefix('[')?.strip_suffix(']')
}

/// Reads a points file: sections `POINTS` (one `x y z` per line), `POINTSLIST` (lines begin,
/// step, count) and `POINTSENDLIST` (begin, step, end); `#` starts a comment; numbers may be
/// separated by spaces, tabs, `,` or `;`. Transformations (MOVE, ROTATEAXIS, SCALE) are refused.
pub fn parse_file(text: &str, file: &str, set: &mut PointSet) -> Result<(), String> {
    let bad_file = || format!("The file of points '{file}' is invalid.");
    #[derive(PartialEq)]
    enum Sec {
        None,
        Points,
        List(bool),
    }
    let mut sec = Sec::None;
    let mut rows: Vec<[f64; 3]> = Vec::new();
    let flush = |sec: &Sec, rows: &mut Vec<[f64; 3]>, set: &mut PointSet| -> Result<(), String> {
        if let Sec::List(ends) = sec {
            if rows.len() != 3 {
                return Err(bad_file());
            }
            let (b, s, t) = (rows[0], rows[1], rows[2]);
            let mut count = [1usize; 3];
            for a in 0..3 {
                count[a] = if *ends {
                    count_to_end(b[a], s[a], t[a]).ok_or_else(bad_file)?
                } else if t[a] >= 1.0 && t[a].fract() == 0.0 && t[a] <= 1e8 {
                    t[a] as usize
                } else {
                    return Err(bad_file());
                };
            }
            set.add_grid(Grid {
                pos0: b,
                step: s,
                count,
            });
        }
        rows.clear();
        Ok(())
    };
    for line in text.lines() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let key = line.to_ascii_uppercase();
        let next = match key.as_str() {
            "POINTS" => Some(Sec::Points),
            "POINTSLIST" => Some(Sec::List(false)),
            "POINTSENDLIST" => Some(Sec::List(true)),
            _ if key.starts_with(|c: char| c.is_ascii_alphabetic()) => return Err(bad_file()),
            _ => None,
        };
        if let Some(n) = next {
            flush(&sec, &mut rows, set)?;
            sec = n;
            continue;
        }
        let v: Vec<f64> = line
            .split(|c: char| c.is_whitespace() || c == ',' || c == ';')
            .filter(|t| !t.is_empty())
            .map(|t| t.parse::<f64>().ok().filter(|x| x.is_finite()))
            .collect::<Option<_>>()
            .ok_or_else(bad_file)?;
        let p: [f64; 3] = v.as_slice().try_into().map_err(|_| bad_file())?;
        match sec {
            Sec::None => return Err(bad_file()),
            Sec::Points => set.points.push(p),
            Sec::List(_) => rows.push(p),
        }
    }
    flush(&sec, &mut rows, set)?;
    if set.points.is_empty() {
        return Err(bad_file());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pointsdef_of_the_fixtures() {
        let mut s = PointSet::default();
        parse_def("pt=0.2:0:0.2,pt=0.4:0:0.2", &mut s).unwrap();
        assert_eq!(s.points, vec![[0.2, 0.0, 0.2], [0.4, 0.0, 0.2]]);
        let mut s = PointSet::default();
        parse_def("ptels[x=0.2:0:0.2,y=0:0:0,z=0:0.02:2.1]", &mut s).unwrap();
        assert_eq!(s.points.len(), 106);
        assert_eq!(s.grids[0].count, [1, 1, 106]);
        assert_eq!(s.points[105][2], 105.0 * 0.02);
        let mut s = PointSet::default();
        parse_def("pt=1:2:3,ptls[x=0:0.1:3,z=1:0:1]", &mut s).unwrap();
        assert_eq!(s.points.len(), 4);
        assert_eq!(s.grid_starts, vec![1]);
    }

    #[test]
    fn malformed_pointsdef_is_refused() {
        for d in [
            "pt=1:2",
            "ptls[x=0:1:0.5]",
            "abc",
            "ptels[q=0:1:2]",
            "pt=a:b:c",
            "",
        ] {
            assert!(parse_def(d, &mut PointSet::default()).is_err(), "{d}");
        }
    }

    #[test]
    fn points_file() {
        let mut s = PointSet::default();
        let t = "# pts\nPOINTS\n0 0 0.1\n1,0,0.2\nPOINTSLIST\n0 0 0\n0.5 0 0\n3 1 1\n";
        parse_file(t, "f", &mut s).unwrap();
        assert_eq!(s.points.len(), 5);
        assert_eq!(s.points[4], [1.0, 0.0, 0.0]);
        assert!(parse_file("MOVE\n1 2 3\n", "f", &mut PointSet::default()).is_err());
    }
}
