//! `drawfilestl`: an STL surface (ASCII or binary) drawn with the triangle rule, optionally filled
//! (`autofill`) with the nodes inside the closed surface. `drawscale`, `drawrotate`
//! (degrees, about x then y then z) and `drawmove` apply to the file coordinates in that order,
//! then the current transformation.

use super::matrix::Mat;
use super::tri::{draw_triangles, snap};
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

/// Fill the inside of a closed triangle surface: for every (x, y) lattice column the vertical
/// ray's crossings with the triangles (binned by their x-y extent, so the cost is about one pass
/// over the triangles plus the filled nodes) are sorted, and nodes between odd and even crossings
/// are inside. The ray is nudged by a tiny x-y offset so that it never runs exactly through an edge
/// shared by two triangles.
fn fill_inside(en: &mut Engine, tris: &[[V3; 3]]) {
    let dom = en.dom;
    let (nx, ny) = (dom.n[0], dom.n[1]);
    let nudge = [1.37e-7 * dom.dp, 3.11e-7 * dom.dp];
    let mut hits: Vec<Vec<f64>> = vec![Vec::new(); nx * ny];
    let col_range = |ax: usize, lo: f64, hi: f64| -> Option<(usize, usize)> {
        if dom.data2d && ax == 1 {
            return Some((0, 0));
        }
        dom.clamp(
            ax,
            ((lo - dom.origin[ax]) / dom.dp).floor(),
            ((hi - dom.origin[ax]) / dom.dp).ceil(),
        )
    };
    for t in tris {
        let lo = |ax: usize| t[0][ax].min(t[1][ax]).min(t[2][ax]);
        let hi = |ax: usize| t[0][ax].max(t[1][ax]).max(t[2][ax]);
        let (Some(ri), Some(rj)) = (col_range(0, lo(0), hi(0)), col_range(1, lo(1), hi(1))) else {
            continue;
        };
        // Plane z(x, y) and 2-D barycentric test.
        let (a, b, c) = (t[0], t[1], t[2]);
        let det = (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]);
        if det.abs() < 1e-300 {
            continue; // vertical triangle: a vertical ray never crosses it
        }
        for i in ri.0..=ri.1 {
            for j in rj.0..=rj.1 {
                let p = dom.pos([i, j, 0]);
                let (x, y) = (p[0] + nudge[0], p[1] + nudge[1]);
                let u = ((x - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (y - a[1])) / det;
                let v = ((b[0] - a[0]) * (y - a[1]) - (x - a[0]) * (b[1] - a[1])) / det;
                if u < 0.0 || v < 0.0 || u + v > 1.0 {
                    continue;
                }
                hits[i * ny + j].push(a[2] + u * (b[2] - a[2]) + v * (c[2] - a[2]));
            }
        }
    }
    for i in 0..nx {
        for j in 0..ny {
            let h = &mut hits[i * ny + j];
            if h.len() < 2 {
                continue;
            }
            h.sort_by(f64::total_cmp);
            for pair in h.chunks_exact(2) {
                let a = ((pair[0] - dom.origin[2]) / dom.dp).ceil();
                let b = ((pair[1] - dom.origin[2]) / dom.dp).floor();
                if let Some((k0, k1)) = dom.clamp(2, a, b) {
                    for k in k0..=k1 {
                        let l = dom.lin(i, j, k);
                        en.put(l);
                    }
                }
            }
        }
    }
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
        fill_inside(en, &world);
    }
    if !(autofill && mode == Mode::Solid) {
        draw_triangles(en, &snapped);
    }
    Ok(())
}
