//! Convex polyhedra: `drawprism` and `drawpyramid`. Faces are drawn with the triangle rule of
//! [`super::tri`] (vertices snapped to nodes); the volume is the nodes inside every face plane.

use super::tri::{draw_triangles, mark_near, point_children};
use super::{Engine, Mode};
use crate::error::Result;
use crate::xml::Element;

type V3 = [f64; 3];

fn plane(a: V3, b: V3, c: V3) -> Option<(V3, f64)> {
    let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
    let n = [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ];
    let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    if l == 0.0 || !l.is_finite() {
        return None;
    }
    let n = [n[0] / l, n[1] / l, n[2] / l];
    Some((n, n[0] * a[0] + n[1] * a[1] + n[2] * a[2]))
}

/// Draw a convex polyhedron given by its vertices and faces (vertex index lists); `shown[f]` says
/// whether face f is drawn as a surface; `surface_only` suppresses the volume.
fn draw(en: &mut Engine, v: &[V3], faces: &[Vec<usize>], shown: &[bool], surface_only: bool) {
    let mode = en.mode();
    let n = v.len() as f64;
    let mut cen = [0.0; 3];
    for p in v {
        for a in 0..3 {
            cen[a] += p[a] / n;
        }
    }
    // Inward-facing planes: (normal, offset) with centroid on the non-negative side.
    let mut planes = Vec::new();
    for f in faces {
        if let Some((nr, d)) = plane(v[f[0]], v[f[1]], v[f[2]]) {
            let s = nr[0] * cen[0] + nr[1] * cen[1] + nr[2] * cen[2] - d;
            planes.push(if s >= 0.0 {
                (nr, d)
            } else {
                ([-nr[0], -nr[1], -nr[2]], -d)
            });
        }
    }
    let volume = !surface_only && matches!(mode, Mode::Full | Mode::Solid);
    if volume {
        let eps = 1e-9 * en.dom.dp;
        mark_near(en, v, 0.0, |q| {
            planes
                .iter()
                .all(|(nr, d)| nr[0] * q[0] + nr[1] * q[1] + nr[2] * q[2] - d >= -eps)
        });
    }
    if mode != Mode::Solid || surface_only {
        let mut tris = Vec::new();
        for (f, s) in faces.iter().zip(shown) {
            if *s {
                for w in f.windows(2).skip(1) {
                    tris.push([v[f[0]], v[w[0]], v[w[1]]]);
                }
            }
        }
        draw_triangles(en, &tris);
    }
}

/// Parse a face mask: plain number = bit set; `a | b` = 1-based part indices.
fn mask_bits(en: &Engine, e: &Element) -> Result<Option<u32>> {
    let Some(m) = e.attr("mask") else {
        return Ok(None);
    };
    let mut bits = 0u32;
    if m.contains('|') {
        for w in m.split('|') {
            let k: u32 = w.trim().parse().map_err(|_| {
                en.ctx
                    .err(e, format!("mask part '{}' is not a number", w.trim()))
            })?;
            if !(1..=31).contains(&k) {
                return Err(en.ctx.err(e, format!("mask part {k} out of range")));
            }
            bits |= 1 << (k - 1);
        }
    } else {
        let v = en.ctx.int(e, "mask")?;
        if !(0..=i64::from(u32::MAX)).contains(&v) {
            return Err(en.ctx.err(e, format!("mask {v} out of range")));
        }
        bits = v as u32;
    }
    Ok(if bits == 0 { None } else { Some(bits) })
}

/// `<drawprism>`: six points, two triangles (0,1,2) and (3,4,5).
pub(super) fn draw_prism(en: &mut Engine, e: &Element) -> Result<()> {
    en.ctx.check_attrs(e, &["mask", "objname"])?;
    en.ctx.check_children(e, &["point"])?;
    let v = point_children(en, e)?;
    if v.len() != 6 {
        return Err(en.ctx.err(
            e,
            format!("expected 6 <point> child elements, found {}", v.len()),
        ));
    }
    let mask = mask_bits(en, e)?;
    if !en.begin_shape(e)? {
        return Ok(());
    }
    let faces = vec![
        vec![0, 1, 2],
        vec![3, 4, 5],
        vec![0, 1, 4, 3],
        vec![1, 2, 5, 4],
        vec![2, 0, 3, 5],
    ];
    let shown: Vec<bool> = (0..faces.len())
        .map(|i| mask.is_none_or(|m| m & (1 << i) == 0))
        .collect();
    draw(en, &v, &faces, &shown, mask.is_some());
    Ok(())
}

/// `<drawpyramid>`: apex then the base polygon points.
pub(super) fn draw_pyramid(en: &mut Engine, e: &Element) -> Result<()> {
    en.ctx.check_attrs(e, &["mask", "objname"])?;
    en.ctx.check_children(e, &["point"])?;
    let v = point_children(en, e)?;
    if v.len() < 4 {
        return Err(en.ctx.err(
            e,
            format!(
                "expected an apex and at least 3 base points, found {} points",
                v.len()
            ),
        ));
    }
    let mask = mask_bits(en, e)?;
    if !en.begin_shape(e)? {
        return Ok(());
    }
    let nb = v.len() - 1;
    // Face 0 = base, faces 1.. = sides.
    let mut faces = vec![(1..=nb).collect::<Vec<_>>()];
    for i in 0..nb {
        faces.push(vec![0, 1 + i, 1 + (i + 1) % nb]);
    }
    let shown: Vec<bool> = (0..faces.len())
        .map(|i| mask.is_none_or(|m| m & (1 << i) == 0))
        .collect();
    draw(en, &v, &faces, &shown, mask.is_some());
    Ok(())
}

/// Even-odd point-in-polygon in the x-z plane.
fn in_polygon_xz(x: f64, z: f64, poly: &[V3]) -> bool {
    let mut c = false;
    let n = poly.len();
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        if (a[2] > z) != (b[2] > z) {
            let xi = a[0] + (z - a[2]) / (b[2] - a[2]) * (b[0] - a[0]);
            if x <= xi {
                c = !c;
            }
        }
    }
    c
}

/// `<drawbeach mask>`: the closed x-z profile of its points extruded along y from y = 0 to the
/// points' y (fits the beach fixture; the extrusion range is inferred). Parts: 1 = cap at y = 0,
/// 2 = cap at the points' y, 3 = the extruded sides; any non-zero mask draws the surface only.
pub(super) fn draw_beach(en: &mut Engine, e: &Element) -> Result<()> {
    en.ctx.check_attrs(e, &["mask", "objname"])?;
    en.ctx.check_children(e, &["point"])?;
    let p = point_children(en, e)?;
    if p.len() < 3 {
        return Err(en.ctx.err(
            e,
            format!(
                "expected at least 3 <point> child elements, found {}",
                p.len()
            ),
        ));
    }
    let mask = mask_bits(en, e)?;
    if !en.begin_shape(e)? {
        return Ok(());
    }
    let y1 = p[0][1];
    let y0 = if en.dom.data2d {
        y1
    } else {
        super::tri::snap(en, [0.0, 0.0, 0.0])[1]
    };
    let (ya, yb) = (y0.min(y1), y0.max(y1));
    let at = |q: V3, y: f64| [q[0], y, q[2]];
    let show = |bit: u32| mask.is_none_or(|m| m & bit == 0);
    let n = p.len();
    let mut tris = Vec::new();
    if show(4) {
        for i in 0..n {
            let (a, b) = (p[i], p[(i + 1) % n]);
            tris.push([at(a, y0), at(b, y0), at(b, y1)]);
            tris.push([at(a, y0), at(b, y1), at(a, y1)]);
        }
    }
    for (bit, y) in [(1u32, y0), (2u32, y1)] {
        if show(bit) {
            for w in p.windows(2).skip(1) {
                tris.push([at(p[0], y), at(w[0], y), at(w[1], y)]);
            }
        }
    }
    let mode = en.mode();
    if mask.is_none() && matches!(mode, Mode::Full | Mode::Solid) {
        let eps = 1e-9 * en.dom.dp;
        let mut ext: Vec<V3> = p.iter().map(|q| at(*q, ya)).collect();
        ext.extend(p.iter().map(|q| at(*q, yb)));
        mark_near(en, &ext, 0.0, |q| {
            q[1] >= ya - eps && q[1] <= yb + eps && in_polygon_xz(q[0], q[2], &p)
        });
    }
    if mask.is_some() || mode != Mode::Solid {
        draw_triangles(en, &tris);
    }
    Ok(())
}
