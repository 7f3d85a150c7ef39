//! `drawfilestl`: an STL surface (ASCII or binary) drawn with the triangle rule, optionally filled
//! (`autofill`) with the nodes inside the closed surface. `drawscale`, `drawrotate`
//! (degrees, about x then y then z) and `drawmove` apply to the file coordinates in that order,
//! then the current transformation.

use super::matrix::Mat;
use super::tri::{draw_triangles, mark_near, snap};
use super::{Engine, Mode};
use crate::error::Result;
use crate::xml::Element;
use std::path::Path;

type V3 = [f64; 3];

/// Read an STL file's triangles.
pub fn read_stl(path: &Path) -> std::result::Result<Vec<[V3; 3]>, String> {
    let bytes = std::fs::read(path)
        .map_err(|e| format!("cannot read STL file '{}': {e}", path.display()))?;
    let text_like = bytes.starts_with(b"solid") && bytes.windows(5).any(|w| w == b"facet");
    if text_like {
        let s = String::from_utf8_lossy(&bytes);
        let mut verts = Vec::new();
        for (ln, line) in s.lines().enumerate() {
            let mut it = line.split_whitespace();
            if it.next() == Some("vertex") {
                let mut v = [0.0; 3];
                for c in v.iter_mut() {
                    *c = it
                        .next()
                        .and_then(|t| t.parse::<f64>().ok())
                        .ok_or_else(|| {
                            format!("{}(row:{}): malformed vertex", path.display(), ln + 1)
                        })?;
                }
                verts.push(v);
            }
        }
        if verts.len() % 3 != 0 {
            return Err(format!(
                "{}: vertex count {} is not a multiple of 3",
                path.display(),
                verts.len()
            ));
        }
        return Ok(verts.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect());
    }
    if bytes.len() < 84 {
        return Err(format!("{}: not an STL file (too short)", path.display()));
    }
    let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
    if bytes.len() < 84 + n.saturating_mul(50) {
        return Err(format!(
            "{}: binary STL truncated ({n} triangles announced)",
            path.display()
        ));
    }
    let f =
        |o: usize| f32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]) as f64;
    Ok((0..n)
        .map(|t| {
            let o = 84 + t * 50 + 12;
            [
                [f(o), f(o + 4), f(o + 8)],
                [f(o + 12), f(o + 16), f(o + 20)],
                [f(o + 24), f(o + 28), f(o + 32)],
            ]
        })
        .collect())
}

/// Whether q is inside a closed triangle surface (ray parity along a slightly skewed direction).
fn inside(q: V3, tris: &[[V3; 3]]) -> bool {
    let d = [0.000_123_7, 0.000_311_3, 1.0];
    let mut n = 0;
    for t in tris {
        // Möller–Trumbore.
        let e1 = [t[1][0] - t[0][0], t[1][1] - t[0][1], t[1][2] - t[0][2]];
        let e2 = [t[2][0] - t[0][0], t[2][1] - t[0][1], t[2][2] - t[0][2]];
        let p = [
            d[1] * e2[2] - d[2] * e2[1],
            d[2] * e2[0] - d[0] * e2[2],
            d[0] * e2[1] - d[1] * e2[0],
        ];
        let det = e1[0] * p[0] + e1[1] * p[1] + e1[2] * p[2];
        if det.abs() < 1e-300 {
            continue;
        }
        let s = [q[0] - t[0][0], q[1] - t[0][1], q[2] - t[0][2]];
        let u = (s[0] * p[0] + s[1] * p[1] + s[2] * p[2]) / det;
        if !(0.0..=1.0).contains(&u) {
            continue;
        }
        let qv = [
            s[1] * e1[2] - s[2] * e1[1],
            s[2] * e1[0] - s[0] * e1[2],
            s[0] * e1[1] - s[1] * e1[0],
        ];
        let v = (d[0] * qv[0] + d[1] * qv[1] + d[2] * qv[2]) / det;
        if v < 0.0 || u + v > 1.0 {
            continue;
        }
        let tt = (e2[0] * qv[0] + e2[1] * qv[1] + e2[2] * qv[2]) / det;
        if tt > 0.0 {
            n += 1;
        }
    }
    n % 2 == 1
}

/// `<drawfilestl file autofill>` with optional `drawscale`/`drawrotate`/`drawmove` children.
pub(super) fn draw_stl(en: &mut Engine, e: &Element) -> Result<()> {
    en.ctx
        .check_attrs(e, &["file", "autofill", "objname", "advanced", "reverse"])?;
    en.ctx
        .check_children(e, &["drawmove", "drawrotate", "drawscale", "drawcenter"])?;
    let file = en.ctx.text(e, "file")?;
    let autofill = en.ctx.bool_or(e, "autofill", false)?;
    if en.ctx.bool_or(e, "advanced", false)? {
        return Err(en.ctx.err(
            e,
            "drawfilestl advanced=\"true\" is not supported yet by gencase_compat",
        ));
    }
    if e.child("drawcenter").is_some() {
        return Err(en.ctx.err(
            e,
            "drawfilestl <drawcenter> is not supported yet by gencase_compat",
        ));
    }
    let base = en
        .ctx
        .file
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_default();
    let path = base.join(&file);
    if !path.is_file() {
        return Err(en
            .ctx
            .err(e, format!("STL file '{}' not found", path.display())));
    }
    let raw = read_stl(&path).map_err(|m| en.ctx.err(e, m))?;
    // Local transformation: scale, then rotate (x, y, z), then move.
    let mut local = Mat::identity();
    if let Some(m) = e.child("drawmove") {
        en.ctx.check_attrs(m, &["x", "y", "z"])?;
        local = local.mul(&Mat::translation(en.ctx.xyz(m, Some(0.0))?));
    }
    if let Some(r) = e.child("drawrotate") {
        en.ctx.check_attrs(r, &["angx", "angy", "angz"])?;
        let ax = en.ctx.num_or(r, "angx", 0.0)?;
        let ay = en.ctx.num_or(r, "angy", 0.0)?;
        let az = en.ctx.num_or(r, "angz", 0.0)?;
        let rz = Mat::rotation(az, [0.0, 0.0, 1.0], [0.0; 3]).unwrap_or_default();
        let ry = Mat::rotation(ay, [0.0, 1.0, 0.0], [0.0; 3]).unwrap_or_default();
        let rx = Mat::rotation(ax, [1.0, 0.0, 0.0], [0.0; 3]).unwrap_or_default();
        local = local.mul(&rz).mul(&ry).mul(&rx);
    }
    if let Some(s) = e.child("drawscale") {
        en.ctx.check_attrs(s, &["x", "y", "z"])?;
        local = local.mul(&Mat::scaling(en.ctx.xyz(s, Some(1.0))?));
    }
    let m = en.mat().mul(&local);
    if !en.begin_shape(e)? {
        return Ok(());
    }
    let world: Vec<[V3; 3]> = raw
        .iter()
        .map(|t| [m.apply(t[0]), m.apply(t[1]), m.apply(t[2])])
        .collect();
    let snapped: Vec<[V3; 3]> = world
        .iter()
        .map(|t| [snap(en, t[0]), snap(en, t[1]), snap(en, t[2])])
        .collect();
    let mode = en.mode();
    if autofill && matches!(mode, Mode::Full | Mode::Solid) {
        let pts: Vec<V3> = world.iter().flat_map(|t| t.iter().copied()).collect();
        mark_near(en, &pts, 0.0, |q| inside(q, &world));
    }
    if !(autofill && mode == Mode::Solid) {
        draw_triangles(en, &snapped);
    }
    Ok(())
}
