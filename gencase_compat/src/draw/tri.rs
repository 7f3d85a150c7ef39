//! Points, lines and triangles (gencase.md §8.6). Calibrated on the `lines_points` and `triangles`
//! fixtures: the defining points are snapped to their nearest lattice node; a point marks that
//! node; a segment marks the nodes within `TOL`·dp of it (Euclidean); a triangle marks the nodes
//! whose distance to its plane is ≤ `TOL`·dp and whose projection lies within `TOL`·dp of it.

use super::Engine;
use crate::error::Result;
use crate::xml::Element;

/// Tolerance of lines and triangles, in dp (fits [0.58, 0.62] on the fixtures).
pub(super) const TOL: f64 = 0.6;

type V3 = [f64; 3];

fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Distance from q to segment ab.
pub(super) fn dist_segment(q: V3, a: V3, b: V3) -> f64 {
    let ab = sub(b, a);
    let aq = sub(q, a);
    let l2 = dot(ab, ab);
    let t = if l2 > 0.0 {
        (dot(ab, aq) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let d = [aq[0] - t * ab[0], aq[1] - t * ab[1], aq[2] - t * ab[2]];
    dot(d, d).sqrt()
}

/// (distance to the plane, in-plane distance to the triangle) — None for a degenerate triangle.
pub(super) fn dist_triangle(q: V3, a: V3, b: V3, c: V3) -> Option<(f64, f64)> {
    let n = cross(sub(b, a), sub(c, a));
    let nn = dot(n, n).sqrt();
    if nn == 0.0 || !nn.is_finite() {
        return None;
    }
    let n = [n[0] / nn, n[1] / nn, n[2] / nn];
    let d = dot(sub(q, a), n);
    let p = [q[0] - d * n[0], q[1] - d * n[1], q[2] - d * n[2]];
    let side =
        |x: V3, y: V3, r: V3| dot(cross(sub(y, x), sub(p, x)), cross(sub(y, x), sub(r, x))) >= 0.0;
    let e = if side(a, b, c) && side(b, c, a) && side(c, a, b) {
        0.0
    } else {
        dist_segment(p, a, b)
            .min(dist_segment(p, b, c))
            .min(dist_segment(p, c, a))
    };
    Some((d.abs(), e))
}

/// Snap a (transformed) point to its nearest lattice node.
pub(super) fn snap(en: &Engine, w: V3) -> V3 {
    let dom = en.dom;
    let mut q = w;
    for (ax, v) in q.iter_mut().enumerate() {
        if !(dom.data2d && ax == 1) {
            *v = dom.coord(ax, dom.index_of(ax, w[ax]) as i64);
        }
    }
    q
}

fn read_point(en: &Engine, p: &Element) -> Result<V3> {
    en.ctx.check_attrs(p, &["x", "y", "z"])?;
    Ok(snap(en, en.mat().apply(en.ctx.xyz(p, Some(0.0))?)))
}

/// The `<point>` children of an element, transformed and snapped.
pub(super) fn point_children(en: &Engine, e: &Element) -> Result<Vec<V3>> {
    e.active_elements()
        .filter(|c| c.name == "point")
        .map(|p| read_point(en, p))
        .collect()
}

/// Mark every node for which `f(node position)` holds inside the bounding box [lo − r, hi + r].
pub(super) fn mark_near(en: &mut Engine, pts: &[V3], reach: f64, f: impl Fn(V3) -> bool) {
    if pts.is_empty() {
        return;
    }
    let dom = en.dom;
    let mut rng = [(0usize, 0usize); 3];
    for ax in 0..3 {
        let lo = pts.iter().map(|p| p[ax]).fold(f64::INFINITY, f64::min) - reach;
        let hi = pts.iter().map(|p| p[ax]).fold(f64::NEG_INFINITY, f64::max) + reach;
        let a = ((lo - dom.origin[ax]) / dom.dp).floor();
        let b = ((hi - dom.origin[ax]) / dom.dp).ceil();
        match dom.clamp(ax, a, b) {
            Some(x) => rng[ax] = x,
            None => return,
        }
    }
    for i in rng[0].0..=rng[0].1 {
        for j in rng[1].0..=rng[1].1 {
            for k in rng[2].0..=rng[2].1 {
                if f(dom.pos([i, j, k])) {
                    let l = dom.lin(i, j, k);
                    en.put(l);
                }
            }
        }
    }
}

/// Mark the nodes of a polyline's segments.
pub(super) fn draw_segments(en: &mut Engine, segs: &[(V3, V3)]) {
    let t = TOL * en.dom.dp;
    for &(a, b) in segs {
        mark_near(en, &[a, b], t, |q| dist_segment(q, a, b) <= t);
    }
}

/// Mark the nodes of a list of triangles.
pub(super) fn draw_triangles(en: &mut Engine, tris: &[[V3; 3]]) {
    let t = TOL * en.dom.dp;
    for tr in tris {
        let [a, b, c] = *tr;
        mark_near(en, tr, t, |q| match dist_triangle(q, a, b, c) {
            Some((d, e)) => d <= t && e <= t,
            // Degenerate (collinear) triangle: its edges.
            None => {
                dist_segment(q, a, b)
                    .min(dist_segment(q, b, c))
                    .min(dist_segment(q, c, a))
                    <= t
            }
        });
    }
}

fn mark_point(en: &mut Engine, p: V3) {
    let dom = en.dom;
    let mut ijk = [0usize; 3];
    for ax in 0..3 {
        let k = if dom.data2d && ax == 1 {
            0.0
        } else {
            dom.index_of(ax, p[ax])
        };
        if k < 0.0 || k >= dom.n[ax] as f64 {
            return;
        }
        ijk[ax] = k as usize;
    }
    let l = dom.lin(ijk[0], ijk[1], ijk[2]);
    en.put(l);
}

fn need(en: &Engine, e: &Element, pts: &[V3], n: usize, exact: bool) -> Result<()> {
    if (exact && pts.len() != n) || pts.len() < n {
        let w = if exact { "exactly" } else { "at least" };
        return Err(en.ctx.err(
            e,
            format!(
                "expected {w} {n} <point> child element(s), found {}",
                pts.len()
            ),
        ));
    }
    Ok(())
}

/// Dispatch of the point/line/triangle commands; returns false when `e` is none of them.
pub(super) fn command(en: &mut Engine, e: &Element) -> Result<bool> {
    let name = e.name.as_str();
    match name {
        "drawpoint" | "setlinebegin" | "drawlineto" => {
            en.ctx.check_attrs(e, &["x", "y", "z"])?;
            let p = snap(en, en.mat().apply(en.ctx.xyz(e, Some(0.0))?));
            match name {
                "setlinebegin" => {
                    en.line_pos = Some(p);
                    return Ok(true);
                }
                "drawlineto" => {
                    let a = en.line_pos.ok_or_else(|| {
                        en.ctx.err(e, "drawlineto without a previous setlinebegin")
                    })?;
                    en.line_pos = Some(p);
                    if en.begin_shape(e)? {
                        draw_segments(en, &[(a, p)]);
                    }
                }
                _ => {
                    if en.begin_shape(e)? {
                        mark_point(en, p);
                    }
                }
            }
        }
        "drawpoints" | "drawline" | "drawlines" | "drawtriangle" | "drawquadri"
        | "drawtrianglesstrip" | "drawtrianglesfan" | "drawpolygon" => {
            en.ctx.check_attrs(e, &["objname"])?;
            en.ctx.check_children(e, &["point"])?;
            let p = point_children(en, e)?;
            match name {
                "drawpoints" => need(en, e, &p, 1, false)?,
                "drawline" => need(en, e, &p, 2, true)?,
                "drawlines" => need(en, e, &p, 2, false)?,
                "drawtriangle" => need(en, e, &p, 3, true)?,
                "drawquadri" => need(en, e, &p, 4, true)?,
                _ => need(en, e, &p, 3, false)?,
            }
            if !en.begin_shape(e)? {
                return Ok(true);
            }
            match name {
                "drawpoints" => p.iter().for_each(|&q| mark_point(en, q)),
                "drawline" | "drawlines" => {
                    let segs: Vec<_> = p.windows(2).map(|w| (w[0], w[1])).collect();
                    draw_segments(en, &segs);
                }
                "drawtriangle" => draw_triangles(en, &[[p[0], p[1], p[2]]]),
                "drawquadri" => draw_triangles(en, &[[p[0], p[1], p[2]], [p[0], p[2], p[3]]]),
                "drawtrianglesstrip" => {
                    let t: Vec<_> = p.windows(3).map(|w| [w[0], w[1], w[2]]).collect();
                    draw_triangles(en, &t);
                }
                _ => {
                    // Fan and polygon: triangles around the first point.
                    let t: Vec<_> = p.windows(2).skip(1).map(|w| [p[0], w[0], w[1]]).collect();
                    draw_triangles(en, &t);
                }
            }
        }
        "drawtriangles" => {
            en.ctx.check_attrs(e, &["objname"])?;
            en.ctx.check_children(e, &["points", "triangles"])?;
            let pe = en.ctx.child(e, "points")?;
            en.ctx.check_children(pe, &["point"])?;
            let p = point_children(en, pe)?;
            let te = en.ctx.child(e, "triangles")?;
            en.ctx.check_children(te, &["triangle"])?;
            let mut tris = Vec::new();
            for t in te.active_elements() {
                en.ctx.check_attrs(t, &["x", "y", "z"])?;
                let mut v = [[0.0; 3]; 3];
                for (i, k) in ["x", "y", "z"].iter().enumerate() {
                    let ix = en.ctx.int(t, k)?;
                    if ix < 0 || ix as usize >= p.len() {
                        return Err(en.ctx.err(
                            t,
                            format!("vertex index {ix} out of range (0..{})", p.len()),
                        ));
                    }
                    v[i] = p[ix as usize];
                }
                tris.push(v);
            }
            if en.begin_shape(e)? {
                draw_triangles(en, &tris);
            }
        }
        _ => return Ok(false),
    }
    Ok(true)
}
