//! `drawbox` (with `boxfill` faces and `layers`) and `fillbox` (gencase.md §7.2, §7.3, §7.5).
//! Axis-aligned limits become lattice indices with round-half-up; both ends are inclusive.

use super::{Engine, Mode};
use crate::error::Result;
use crate::xml::Element;
use std::collections::VecDeque;

const LEFT: u8 = 1;
const RIGHT: u8 = 2;
const FRONT: u8 = 4;
const BACK: u8 = 8;
const BOTTOM: u8 = 16;
const TOP: u8 = 32;
const ALL: u8 = 63;

/// Point and far corner of a box element (`point` + `size` or `endpoint`), untransformed.
pub(super) fn box_corners(en: &Engine, e: &Element) -> Result<([f64; 3], [f64; 3])> {
    let ctx = &en.ctx;
    let p = ctx.child(e, "point")?;
    ctx.check_attrs(p, &["x", "y", "z"])?;
    let p0 = ctx.xyz(p, Some(0.0))?;
    let p1 = if let Some(s) = e.child("size") {
        ctx.check_attrs(s, &["x", "y", "z"])?;
        let s = ctx.xyz(s, Some(0.0))?;
        [p0[0] + s[0], p0[1] + s[1], p0[2] + s[2]]
    } else if let Some(s) = e.child("endpoint") {
        ctx.check_attrs(s, &["x", "y", "z"])?;
        ctx.xyz(s, Some(0.0))?
    } else {
        return Err(ctx.err(e, "missing child element <size> or <endpoint>"));
    };
    Ok((p0, p1))
}

/// `<layers vdp="0,1,…"/>` values (default one layer at 0).
pub(super) fn layers(en: &Engine, e: &Element) -> Result<Vec<f64>> {
    let Some(l) = e.child("layers") else {
        return Ok(vec![0.0]);
    };
    en.ctx.check_attrs(l, &["vdp"])?;
    let txt = en.ctx.text(l, "vdp")?;
    let mut out = Vec::new();
    for w in txt.split(',') {
        let w = w.trim();
        if w.ends_with('*') {
            return Err(en
                .ctx
                .err(l, format!("layer value '{w}' with '*' is not supported")));
        }
        let v = crate::expr::eval_num(w, &en.ctx.vars)
            .map_err(|m| en.ctx.err(l, format!("attribute 'vdp': {m}")))?;
        out.push(v);
    }
    Ok(out)
}

fn boxfill(en: &Engine, e: &Element) -> Result<(u8, bool)> {
    let b = en.ctx.child(e, "boxfill")?;
    en.ctx.check_attrs(b, &[])?;
    let mut faces = 0u8;
    let mut solid = false;
    for w in b.text().split('|') {
        match w.trim() {
            "solid" => solid = true,
            "all" => faces |= ALL,
            "left" => faces |= LEFT,
            "right" => faces |= RIGHT,
            "front" => faces |= FRONT,
            "back" => faces |= BACK,
            "bottom" => faces |= BOTTOM,
            "top" => faces |= TOP,
            w => {
                return Err(en.ctx.err(
                    b,
                    format!("unknown boxfill '{w}' (expected solid, all, left, right, front, back, bottom, top)"),
                ))
            }
        }
    }
    if !solid && faces == 0 {
        return Err(en.ctx.err(b, "empty boxfill"));
    }
    Ok((faces, solid))
}

/// Axis-aligned world limits of a box under the current matrix (None if it is rotated).
fn world_box(en: &Engine, p0: [f64; 3], p1: [f64; 3]) -> Option<([f64; 3], [f64; 3])> {
    let m = en.mat();
    if !m.is_axis_aligned() {
        return None;
    }
    let a = m.apply(p0);
    let b = m.apply(p1);
    let mut lo = [0.0; 3];
    let mut hi = [0.0; 3];
    for ax in 0..3 {
        lo[ax] = a[ax].min(b[ax]);
        hi[ax] = a[ax].max(b[ax]);
    }
    Some((lo, hi))
}

/// Draw the nodes of one index box [a, b] according to faces / solid / draw mode.
fn raster(en: &mut Engine, a: [i64; 3], b: [i64; 3], faces: u8, solid: bool) {
    let dom = en.dom;
    let mode = en.mode();
    let mut r = [(0usize, 0usize); 3];
    for ax in 0..3 {
        match dom.clamp(ax, a[ax] as f64, b[ax] as f64) {
            Some(x) => r[ax] = x,
            None => return,
        }
    }
    // Which nodes: volume, selected faces, interior, or edges.
    let faces_used = if solid { ALL } else { faces };
    let volume = solid && mode == Mode::Full;
    let interior = solid && mode == Mode::Solid;
    let wire = mode == Mode::Wire;
    for i in r[0].0..=r[0].1 {
        for j in r[1].0..=r[1].1 {
            let base = dom.lin(i, j, 0);
            for k in r[2].0..=r[2].1 {
                let c = [i as i64, j as i64, k as i64];
                let on = |ax: usize, lo: u8, hi: u8| -> (bool, bool) {
                    (
                        c[ax] == a[ax] && faces_used & lo != 0,
                        c[ax] == b[ax] && faces_used & hi != 0,
                    )
                };
                let x = on(0, LEFT, RIGHT);
                let y = on(1, FRONT, BACK);
                let z = on(2, BOTTOM, TOP);
                let nface = (x.0 || x.1) as u8 + (y.0 || y.1) as u8 + (z.0 || z.1) as u8;
                let draw = if volume {
                    true
                } else if interior {
                    (0..3).all(|ax| c[ax] > a[ax] && c[ax] < b[ax])
                } else if wire {
                    nface >= 2
                } else {
                    nface >= 1
                };
                if draw {
                    en.put(base + k);
                }
            }
        }
    }
    if solid && matches!(mode, Mode::Wire | Mode::Solid) {
        diagonal(en, a, b, mode);
    }
}

/// GenCase splits a solid box along the diagonal (xmin, ymax) → (xmax, ymin) of its bottom face
/// (drawmode_box fixture): `wire` also draws that diagonal on the bottom and top faces, and `solid`
/// also draws the vertical diagonal plane at the interior z levels (both with the line/triangle
/// tolerance).
fn diagonal(en: &mut Engine, a: [i64; 3], b: [i64; 3], mode: Mode) {
    let dom = en.dom;
    let c = |ax: usize, k: i64| dom.coord(ax, k);
    let (xa, xb, ya, yb) = (c(0, a[0]), c(0, b[0]), c(1, a[1]), c(1, b[1]));
    let (za, zb) = (c(2, a[2]), c(2, b[2]));
    let y = |v: f64| if dom.data2d { dom.pointmin[1] } else { v };
    if mode == Mode::Wire {
        let segs = [
            ([xa, y(yb), za], [xb, y(ya), za]),
            ([xa, y(yb), zb], [xb, y(ya), zb]),
        ];
        super::tri::draw_segments(en, &segs);
        return;
    }
    let t = super::tri::TOL * dom.dp;
    let (p0, p1) = ([xa, y(yb), za], [xb, y(ya), za]);
    let d = [p1[0] - p0[0], p1[1] - p0[1]];
    let l = (d[0] * d[0] + d[1] * d[1]).sqrt();
    if l == 0.0 {
        return;
    }
    let n = [d[1] / l, -d[0] / l];
    let mut rng = [(0usize, 0usize); 3];
    for ax in 0..3 {
        let (lo, hi) = if ax == 2 {
            (a[2] + 1, b[2] - 1)
        } else {
            (a[ax], b[ax])
        };
        match dom.clamp(ax, lo as f64, hi as f64) {
            Some(x) => rng[ax] = x,
            None => return,
        }
    }
    for i in rng[0].0..=rng[0].1 {
        for j in rng[1].0..=rng[1].1 {
            for k in rng[2].0..=rng[2].1 {
                let q = dom.pos([i, j, k]);
                if (n[0] * (q[0] - p0[0]) + n[1] * (q[1] - p0[1])).abs() <= t {
                    let l = dom.lin(i, j, k);
                    en.put(l);
                }
            }
        }
    }
}

/// `<drawbox>`.
pub(super) fn draw_box(en: &mut Engine, e: &Element) -> Result<()> {
    en.ctx.check_attrs(e, &["objname"])?;
    en.ctx
        .check_children(e, &["boxfill", "point", "size", "endpoint", "layers"])?;
    let (faces, solid) = boxfill(en, e)?;
    let (p0, p1) = box_corners(en, e)?;
    let lays = layers(en, e)?;
    let points = en.begin_shape(e)?;
    if !points {
        return Ok(());
    }
    let Some((lo, hi)) = world_box(en, p0, p1) else {
        return draw_box_rotated(en, e, p0, p1, faces, solid, &lays);
    };
    let dom = en.dom;
    let sel = if solid { ALL } else { faces };
    for v in lays {
        let off = v * dom.dp;
        let mut a = [0i64; 3];
        let mut b = [0i64; 3];
        let masks = [(LEFT, RIGHT), (FRONT, BACK), (BOTTOM, TOP)];
        for ax in 0..3 {
            // Only the selected faces move with the layer offset (open sides stay put).
            let l = if sel & masks[ax].0 != 0 {
                lo[ax] - off
            } else {
                lo[ax]
            };
            let h = if sel & masks[ax].1 != 0 {
                hi[ax] + off
            } else {
                hi[ax]
            };
            let fa = dom.index_of(ax, l);
            let fb = dom.index_of(ax, h);
            if !fa.is_finite() || !fb.is_finite() || fa.abs() > 1e15 || fb.abs() > 1e15 {
                return Err(en.ctx.err(e, "box limits are not finite"));
            }
            a[ax] = fa as i64;
            b[ax] = fb as i64;
        }
        if (0..3).all(|ax| a[ax] <= b[ax]) {
            raster(en, a, b, faces, solid);
        }
    }
    Ok(())
}

/// Kinds a fill may flood (`<modefill>` void | fluid | bound).
#[derive(Debug, Clone, Copy)]
struct FillKinds {
    void: bool,
    fluid: bool,
    bound: bool,
}

fn modefill(en: &Engine, mf: &Element) -> Result<FillKinds> {
    en.ctx.check_attrs(mf, &[])?;
    let mut kinds = FillKinds {
        void: false,
        fluid: false,
        bound: false,
    };
    for w in mf.text().split('|') {
        match w.trim() {
            "void" => kinds.void = true,
            "fluid" => kinds.fluid = true,
            "bound" => kinds.bound = true,
            w => {
                return Err(en.ctx.err(
                    mf,
                    format!("unknown modefill '{w}' (expected void, fluid or bound)"),
                ))
            }
        }
    }
    Ok(kinds)
}

/// `<fillbox x y z>`: flood fill from the seed through nodes of the given kinds inside the box.
pub(super) fn fill_box(en: &mut Engine, e: &Element) -> Result<()> {
    en.ctx.check_attrs(e, &["x", "y", "z", "objname"])?;
    en.ctx
        .check_children(e, &["modefill", "point", "size", "endpoint"])?;
    let seed = en.ctx.xyz(e, Some(0.0))?;
    let mf = en.ctx.child(e, "modefill")?;
    en.ctx.check_attrs(mf, &[])?;
    let kinds = modefill(en, mf)?;
    let (p0, p1) = box_corners(en, e)?;
    let points = en.begin_shape(e)?;
    en.fillbox_ran = true;
    let Some((lo, hi)) = world_box(en, p0, p1) else {
        return Err(en.ctx.err(
            e,
            "fillbox under a rotation is not supported yet by gencase_compat",
        ));
    };
    if !points {
        return Ok(());
    }
    let dom = en.dom;
    let s = en.mat().apply(seed);
    // The fill stays strictly inside the box: nodes on its faces are not filled (fillbox_2d:
    // limits at 0 and 0.3 stop the fill one node before them).
    let mut r = [(0usize, 0usize); 3];
    for ax in 0..3 {
        let (a, b) = if dom.data2d && ax == 1 {
            (0.0, 0.0)
        } else {
            (
                dom.index_of(ax, lo[ax]) + 1.0,
                dom.index_of(ax, hi[ax]) - 1.0,
            )
        };
        match dom.clamp(ax, a, b) {
            Some(x) => r[ax] = x,
            None => return Ok(()),
        }
    }
    flood(en, s, kinds, r, None);
    Ok(())
}

/// Flood fill (6-connected; 4 in 2-D) from the node nearest to `s` through nodes of the given kinds
/// (and, if given, only that global mk) inside the index ranges `r`, writing the current mk.
fn flood(
    en: &mut Engine,
    s: [f64; 3],
    kinds: FillKinds,
    r: [(usize, usize); 3],
    only_mk: Option<u16>,
) {
    let dom = en.dom;
    let mut si = [0usize; 3];
    for ax in 0..3 {
        let k = if dom.data2d && ax == 1 {
            0.0
        } else {
            dom.index_of(ax, s[ax])
        };
        if k < r[ax].0 as f64 || k > r[ax].1 as f64 {
            return; // seed outside the fill region: nothing to fill
        }
        si[ax] = k as usize;
    }
    let mkcfg = en.mkcfg;
    let matches = |v: u16| -> bool {
        if only_mk.is_some_and(|m| m != v) {
            return false;
        }
        if v == 0 {
            kinds.void
        } else if mkcfg.is_fluid(v) {
            kinds.fluid
        } else {
            kinds.bound
        }
    };
    let start = dom.lin(si[0], si[1], si[2]);
    if !matches(en.grid[start]) {
        return;
    }
    let mut seen = vec![false; dom.len()];
    let mut q = VecDeque::new();
    seen[start] = true;
    q.push_back(si);
    let mut filled = Vec::new();
    while let Some(c) = q.pop_front() {
        filled.push(dom.lin(c[0], c[1], c[2]));
        for ax in 0..3 {
            for d in [-1i64, 1] {
                let v = c[ax] as i64 + d;
                if v < r[ax].0 as i64 || v > r[ax].1 as i64 {
                    continue;
                }
                let mut n = c;
                n[ax] = v as usize;
                let l = dom.lin(n[0], n[1], n[2]);
                if !seen[l] && matches(en.grid[l]) {
                    seen[l] = true;
                    q.push_back(n);
                }
            }
        }
    }
    for l in filled {
        en.put(l);
    }
}

/// `<fillpoint x y z [mkfluid|mkbound]>` + `<modefill>` and `<fillvoidpoint x y z>`: a flood fill
/// bounded only by the domain (gencase.md §7.5, [D] — no fixture yet).
pub(super) fn fill_point(en: &mut Engine, e: &Element) -> Result<()> {
    let void_only = e.name == "fillvoidpoint";
    if void_only {
        en.ctx.check_attrs(e, &["x", "y", "z", "objname"])?;
        en.ctx.check_children(e, &[])?;
    } else {
        en.ctx
            .check_attrs(e, &["x", "y", "z", "mkfluid", "mkbound", "objname"])?;
        en.ctx.check_children(e, &["modefill"])?;
    }
    let seed = en.ctx.xyz(e, Some(0.0))?;
    let kinds = if void_only {
        FillKinds {
            void: true,
            fluid: false,
            bound: false,
        }
    } else {
        modefill(en, en.ctx.child(e, "modefill")?)?
    };
    let only_mk = match (en.ctx.int_opt(e, "mkfluid")?, en.ctx.int_opt(e, "mkbound")?) {
        (Some(_), Some(_)) => return Err(en.ctx.err(e, "give mkfluid or mkbound, not both")),
        (Some(m), None) => Some(m + en.mkcfg.mkfluidfirst() as i64),
        (None, Some(m)) => Some(m + en.mkcfg.mkboundfirst() as i64),
        (None, None) => None,
    };
    let only_mk = match only_mk {
        Some(m) if !(1..=u16::MAX as i64).contains(&m) => {
            return Err(en.ctx.err(e, format!("mk {m} out of range")))
        }
        m => m.map(|m| m as u16),
    };
    if !en.begin_shape(e)? {
        return Ok(());
    }
    let dom = en.dom;
    let r = [(0, dom.n[0] - 1), (0, dom.n[1] - 1), (0, dom.n[2] - 1)];
    let s = en.mat().apply(seed);
    flood(en, s, kinds, r, only_mk);
    Ok(())
}

/// A box under a rotation: its faces are drawn as triangles (two per face, corners snapped to nodes
/// like every other shape) and its volume as the nodes inside the transformed box.
fn draw_box_rotated(
    en: &mut Engine,
    e: &Element,
    p0: [f64; 3],
    p1: [f64; 3],
    faces: u8,
    solid: bool,
    lays: &[f64],
) -> Result<()> {
    let m = en.mat();
    let inv = m
        .inverse()
        .ok_or_else(|| en.ctx.err(e, "the transformation is singular (zero scale)"))?;
    let dp = en.dom.dp;
    let mode = en.mode();
    let sel = if solid { ALL } else { faces };
    for &v in lays {
        let off = v * dp;
        let mut lo = [0.0; 3];
        let mut hi = [0.0; 3];
        let masks = [(LEFT, RIGHT), (FRONT, BACK), (BOTTOM, TOP)];
        for ax in 0..3 {
            let (a, b) = (p0[ax].min(p1[ax]), p0[ax].max(p1[ax]));
            lo[ax] = if sel & masks[ax].0 != 0 { a - off } else { a };
            hi[ax] = if sel & masks[ax].1 != 0 { b + off } else { b };
        }
        let corner = |i: usize| -> [f64; 3] {
            let c = [
                if i & 1 != 0 { hi[0] } else { lo[0] },
                if i & 2 != 0 { hi[1] } else { lo[1] },
                if i & 4 != 0 { hi[2] } else { lo[2] },
            ];
            super::tri::snap(en, m.apply(c))
        };
        let c: Vec<[f64; 3]> = (0..8).map(corner).collect();
        // Face quads as corner indices (bit 0 = x, bit 1 = y, bit 2 = z).
        let quads: [(u8, [usize; 4]); 6] = [
            (LEFT, [0, 2, 6, 4]),
            (RIGHT, [1, 3, 7, 5]),
            (FRONT, [0, 1, 5, 4]),
            (BACK, [2, 3, 7, 6]),
            (BOTTOM, [0, 1, 3, 2]),
            (TOP, [4, 5, 7, 6]),
        ];
        let use_faces = match mode {
            Mode::Full => {
                if solid {
                    ALL
                } else {
                    faces
                }
            }
            Mode::Face | Mode::Wire => {
                if solid {
                    ALL
                } else {
                    faces
                }
            }
            Mode::Solid => {
                if solid {
                    0
                } else {
                    faces
                }
            }
        };
        let mut tris = Vec::new();
        if solid && mode != Mode::Face {
            // The internal split plane (see `diagonal`): visible only where its tolerance band
            // pokes out near the split corners (box_rotated, matrix fixtures).
            tris.push([c[2], c[1], c[5]]);
            tris.push([c[2], c[5], c[6]]);
        }
        for (f, q) in quads {
            if use_faces & f != 0 {
                tris.push([c[q[0]], c[q[1]], c[q[2]]]);
                tris.push([c[q[0]], c[q[2]], c[q[3]]]);
            }
        }
        if solid && matches!(mode, Mode::Full | Mode::Solid) {
            let eps = 1e-9 * dp;
            super::tri::mark_near(en, &c, 0.0, |q| {
                let l = inv.apply(q);
                (0..3).all(|ax| l[ax] >= lo[ax] - eps && l[ax] <= hi[ax] + eps)
            });
        }
        super::tri::draw_triangles(en, &tris);
    }
    Ok(())
}
