//! Rounded shapes: `drawcylinder` and `drawsphere`.
//!
//! GenCase's tolerances for curved shapes are not published (`setdpctes`); the rules here were
//! calibrated on the real fixtures: a node is *inside* when its exact distance to the axis/centre is
//! ≤ r; the *surface* is the band |d − r| ≤ `BAND`·dp (covers: the plane band within the disk
//! r + band). `full` = inside ∪ surface, `face` = surface, `solid` = inside. A non-zero cylinder
//! `mask` hides parts (1 = first cover, 2 = second cover, 4 = tube) and draws the surface only.

use super::boxes::layers;
use super::{Engine, Mode};
use crate::error::Result;
use crate::xml::Element;

/// Cylinder tube band: outward / inward reach from the radius, in dp (calibrated: outward in
/// [0.403, 0.428) and inward in [0.566, 0.615) on `cylinder_z`, `mkvoid`, `circle_2d`).
const TUBE_OUT: f64 = 0.42;
const TUBE_IN: f64 = 0.59;
/// Sphere band (3-D), both directions, in dp (calibrated: [0.5574, 0.6055) on `sphere`, `mkvoid`).
const SPHERE_BAND: f64 = 0.58;
/// Half thickness of a cylinder cover, in dp.
const COVER: f64 = 0.5;
/// Ellipsoid surface band outward / inward (exact distance to the spheroid), in dp: fits all four
/// blocks of the ellipsoid fixture, but only in a narrow window (outward (0.3, 0.4), inward
/// (0.40, 0.41]) — weakly established.
const BOUT: f64 = 0.35;
const BIN: f64 = 0.41;
/// Band of a cylinder whose axis is not along a lattice axis, both directions and covers, in dp
/// (`cylinder_x` tilted axis: radial deviations −0.6…+0.6 and covers ±0.6).
const TILTED: f64 = 0.6;

fn points(en: &Engine, e: &Element, n: usize) -> Result<Vec<[f64; 3]>> {
    let pts: Vec<&Element> = e.active_elements().filter(|c| c.name == "point").collect();
    if pts.len() != n {
        return Err(en.ctx.err(
            e,
            format!("expected {n} <point> child element(s), found {}", pts.len()),
        ));
    }
    let mut out = Vec::new();
    // GenCase snaps the defining points of rounded shapes to the nearest lattice node
    // (fillbox_2d: a disk centred half-way between two nodes is drawn around the upper one).
    let dom = en.dom;
    for p in pts {
        en.ctx.check_attrs(p, &["x", "y", "z"])?;
        let w = en.mat().apply(en.ctx.xyz(p, Some(0.0))?);
        let mut q = w;
        for ax in 0..3 {
            if !(dom.data2d && ax == 1) {
                q[ax] = dom.coord(ax, dom.index_of(ax, w[ax]) as i64);
            }
        }
        out.push(q);
    }
    Ok(out)
}

/// Parse a cylinder mask: a plain number is the raw bit set; `a | b` lists part indices 1, 2, 3.
fn parse_mask(en: &Engine, e: &Element) -> Result<u8> {
    let Some(m) = e.attr("mask") else {
        return Ok(0);
    };
    if m.contains('|') {
        let mut bits = 0u8;
        for w in m.split('|') {
            match w.trim() {
                "1" => bits |= 1,
                "2" => bits |= 2,
                "3" => bits |= 4,
                w => {
                    return Err(en.ctx.err(
                        e,
                        format!("mask part '{w}' is invalid (expected 1, 2 or 3)"),
                    ))
                }
            }
        }
        return Ok(bits);
    }
    let v = en.ctx.int(e, "mask")?;
    if !(0..=7).contains(&v) {
        return Err(en
            .ctx
            .err(e, format!("mask {v} is invalid (expected 0..7)")));
    }
    Ok(v as u8)
}

/// Visit the nodes of the index bounding box of [lo, hi] (world coordinates).
fn for_nodes(en: &mut Engine, lo: [f64; 3], hi: [f64; 3], mut f: impl FnMut([f64; 3]) -> bool) {
    let dom = en.dom;
    let mut r = [(0usize, 0usize); 3];
    for ax in 0..3 {
        let a = ((lo[ax] - dom.origin[ax]) / dom.dp).floor();
        let b = ((hi[ax] - dom.origin[ax]) / dom.dp).ceil();
        match dom.clamp(ax, a, b) {
            Some(x) => r[ax] = x,
            None => return,
        }
    }
    for i in r[0].0..=r[0].1 {
        for j in r[1].0..=r[1].1 {
            for k in r[2].0..=r[2].1 {
                if f(dom.pos([i, j, k])) {
                    let l = dom.lin(i, j, k);
                    en.put(l);
                }
            }
        }
    }
}

/// `<drawcylinder radius mask>` with two `<point>` (axis end centres) and optional `<layers>`.
pub(super) fn draw_cylinder(en: &mut Engine, e: &Element) -> Result<()> {
    en.ctx.check_attrs(e, &["radius", "mask", "objname"])?;
    en.ctx.check_children(e, &["point", "layers"])?;
    let radius = en.ctx.num(e, "radius")? * en.mat().scale_factor();
    let mask = parse_mask(en, e)?;
    let p = points(en, e, 2)?;
    let lays = layers(en, e)?;
    if radius.is_nan() || radius <= 0.0 {
        return Err(en.ctx.err(e, "radius must be positive"));
    }
    let axis = [p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]];
    let len = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
    if len == 0.0 || !len.is_finite() {
        return Err(en.ctx.err(e, "the two cylinder points coincide"));
    }
    let u = [axis[0] / len, axis[1] / len, axis[2] / len];
    // In 2-D (a disk in the x-z plane) the same ±0.6 band holds (circle_2d, fillbox_2d).
    let aligned = u.iter().filter(|c| c.abs() < 1e-12).count() == 2 && !en.dom.data2d;
    if !en.begin_shape(e)? {
        return Ok(());
    }
    let dp = en.dom.dp;
    // With <layers> a full shape is drawn as one shell per layer (sphere fixture: full + layers -1
    // gives only the r − dp shell).
    let mode = match (en.mode(), e.child("layers").is_some()) {
        (Mode::Full, true) => Mode::Face,
        (m, _) => m,
    };
    for v in lays {
        // Layers change the radius only; the covers stay where they are.
        let r = radius + v * dp;
        let (t0, t1) = (0.0, len);
        let (tout, tin, cov) = if aligned {
            (TUBE_OUT, TUBE_IN, COVER)
        } else {
            (TILTED, TILTED, TILTED)
        };
        let reach = r + tout * dp + dp;
        let mut lo = [0.0; 3];
        let mut hi = [0.0; 3];
        for ax in 0..3 {
            let a0 = p[0][ax] + u[ax] * t0;
            let a1 = p[0][ax] + u[ax] * t1;
            lo[ax] = a0.min(a1) - reach;
            hi[ax] = a0.max(a1) + reach;
        }
        let p0 = p[0];
        for_nodes(en, lo, hi, |q| {
            let w = [q[0] - p0[0], q[1] - p0[1], q[2] - p0[2]];
            let t = w[0] * u[0] + w[1] * u[1] + w[2] * u[2];
            let rr = [w[0] - t * u[0], w[1] - t * u[1], w[2] - t * u[2]];
            let d = (rr[0] * rr[0] + rr[1] * rr[1] + rr[2] * rr[2]).sqrt();
            let inside = d <= r && t >= t0 && t <= t1;
            let tube =
                d - r <= tout * dp && r - d <= tin * dp && t >= t0 && t <= t1 && mask & 4 == 0;
            let disk = d <= r;
            let c1 = disk && (t - t0).abs() <= cov * dp && mask & 1 == 0;
            let c2 = disk && (t - t1).abs() <= cov * dp && mask & 2 == 0;
            let surf = tube || c1 || c2;
            if mask != 0 {
                return surf;
            }
            match mode {
                Mode::Full => inside || surf,
                Mode::Face | Mode::Wire => surf,
                Mode::Solid => inside,
            }
        });
    }
    Ok(())
}

/// `<drawsphere radius>` with one `<point>` (centre) and optional `<layers>`.
pub(super) fn draw_sphere(en: &mut Engine, e: &Element) -> Result<()> {
    en.ctx.check_attrs(e, &["radius", "objname"])?;
    en.ctx.check_children(e, &["point", "layers"])?;
    let radius = en.ctx.num(e, "radius")? * en.mat().scale_factor();
    let c = points(en, e, 1)?[0];
    let lays = layers(en, e)?;
    if radius.is_nan() || radius <= 0.0 {
        return Err(en.ctx.err(e, "radius must be positive"));
    }
    if !en.begin_shape(e)? {
        return Ok(());
    }
    let dp = en.dom.dp;
    // With <layers> a full shape is drawn as one shell per layer (sphere fixture: full + layers -1
    // gives only the r − dp shell).
    let mode = match (en.mode(), e.child("layers").is_some()) {
        (Mode::Full, true) => Mode::Face,
        (m, _) => m,
    };
    // In 2-D a sphere is a disk and follows the cylinder (circle) tolerances.
    let (bout, bin) = if en.dom.data2d {
        (TILTED, TILTED)
    } else {
        (SPHERE_BAND, SPHERE_BAND)
    };
    for v in lays {
        let r = radius + v * dp;
        let reach = r + bout * dp + dp;
        let lo = [c[0] - reach, c[1] - reach, c[2] - reach];
        let hi = [c[0] + reach, c[1] + reach, c[2] + reach];
        for_nodes(en, lo, hi, |q| {
            let w = [q[0] - c[0], q[1] - c[1], q[2] - c[2]];
            let d = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
            let inside = d <= r;
            let surf = d - r <= bout * dp && r - d <= bin * dp;
            match mode {
                Mode::Full => inside || surf,
                Mode::Face | Mode::Wire => surf,
                Mode::Solid => inside,
            }
        });
    }
    Ok(())
}

/// `<drawellipsoid radius>` with two `<point>`: the points act as foci and `radius` as the sum of
/// the distances to them (fits the extents of the ellipsoid fixture). Inside: |q − f1| + |q − f2|
/// ≤ radius; surface: exact distance to the spheroid within `BOUT`/`BIN`.
pub(super) fn draw_ellipsoid(en: &mut Engine, e: &Element) -> Result<()> {
    en.ctx.check_attrs(e, &["radius", "objname"])?;
    en.ctx.check_children(e, &["point", "layers"])?;
    let radius = en.ctx.num(e, "radius")? * en.mat().scale_factor();
    let p = points(en, e, 2)?;
    if radius.is_nan() || radius <= 0.0 {
        return Err(en.ctx.err(e, "radius must be positive"));
    }
    if !en.begin_shape(e)? {
        return Ok(());
    }
    let dp = en.dom.dp;
    let (bout, bin) = (BOUT * dp, BIN * dp);
    let mode = en.mode();
    let (f1, f2) = (p[0], p[1]);
    let reach = radius / 2.0 + bout + dp;
    let mut lo = [0.0; 3];
    let mut hi = [0.0; 3];
    for ax in 0..3 {
        let c = 0.5 * (f1[ax] + f2[ax]);
        lo[ax] = c - reach;
        hi[ax] = c + reach;
    }
    let cc = [
        0.5 * (f1[0] + f2[0]),
        0.5 * (f1[1] + f2[1]),
        0.5 * (f1[2] + f2[2]),
    ];
    let fd = [f2[0] - f1[0], f2[1] - f1[1], f2[2] - f1[2]];
    let fl = (fd[0] * fd[0] + fd[1] * fd[1] + fd[2] * fd[2]).sqrt();
    let u = if fl > 0.0 {
        [fd[0] / fl, fd[1] / fl, fd[2] / fl]
    } else {
        [1.0, 0.0, 0.0]
    };
    let sa = radius / 2.0;
    let sb = (sa * sa - (fl / 2.0) * (fl / 2.0)).max(0.0).sqrt();
    for_nodes(en, lo, hi, |q| {
        let a = [q[0] - f1[0], q[1] - f1[1], q[2] - f1[2]];
        let b = [q[0] - f2[0], q[1] - f2[1], q[2] - f2[2]];
        let la = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        let lb = (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]).sqrt();
        let f = la + lb - radius;
        let inside = f <= 0.0;
        let w = [q[0] - cc[0], q[1] - cc[1], q[2] - cc[2]];
        let x = w[0] * u[0] + w[1] * u[1] + w[2] * u[2];
        let pp = [w[0] - x * u[0], w[1] - x * u[1], w[2] - x * u[2]];
        let perp = (pp[0] * pp[0] + pp[1] * pp[1] + pp[2] * pp[2]).sqrt();
        let dist = ellipse_distance(sa, sb, x.abs(), perp);
        let sd = if inside { -dist } else { dist };
        let surf = sd <= bout && -sd <= bin;
        match mode {
            Mode::Full => inside || surf,
            Mode::Face | Mode::Wire => surf,
            Mode::Solid => inside,
        }
    });
    Ok(())
}

/// Distance from (x, y) (first quadrant) to the ellipse x²/a² + y²/b² = 1 (a ≥ b), by bisection
/// on the Lagrange parameter (Eberly's method).
fn ellipse_distance(a: f64, b: f64, x: f64, y: f64) -> f64 {
    if b <= 0.0 {
        return ((x - x.min(a)).powi(2) + y * y).sqrt();
    }
    if y > 0.0 {
        if x > 0.0 {
            let z0 = x / a;
            let z1 = y / b;
            let g = z0 * z0 + z1 * z1 - 1.0;
            if g == 0.0 {
                return 0.0;
            }
            let r0 = (a / b) * (a / b);
            let n0 = r0 * z0;
            let mut s0 = z1 - 1.0;
            let mut s1 = if g < 0.0 {
                0.0
            } else {
                (n0 * n0 + z1 * z1).sqrt() - 1.0
            };
            let mut s = 0.0;
            for _ in 0..200 {
                s = 0.5 * (s0 + s1);
                if s == s0 || s == s1 {
                    break;
                }
                let ra = n0 / (s + r0);
                let rb = z1 / (s + 1.0);
                let gg = ra * ra + rb * rb - 1.0;
                if gg > 0.0 {
                    s0 = s;
                } else if gg < 0.0 {
                    s1 = s;
                } else {
                    break;
                }
            }
            let px = r0 * x / (s + r0);
            let py = y / (s + 1.0);
            return ((x - px).powi(2) + (y - py).powi(2)).sqrt();
        }
        return (y - b).abs();
    }
    let numer = a * x;
    let denom = a * a - b * b;
    if numer < denom {
        let xd = numer / denom;
        let px = a * xd;
        let py = b * (1.0 - xd * xd).max(0.0).sqrt();
        return ((px - x).powi(2) + py * py).sqrt();
    }
    (x - a).abs()
}
