//! `<constantsdef>` (gencase.md §4): reading every element with its `auto` rule, and the derived
//! constants GenCase computes once the particles are known (h, hswl, speedsystem, c0, B, masses).

use crate::error::Result;
use crate::read::Ctx;
use crate::xml::Element;

/// The definitions as written (None = automatic).
#[derive(Debug, Clone, PartialEq)]
pub struct ConstDef {
    /// Gravity vector (m/s²).
    pub gravity: [f64; 3],
    /// Reference density.
    pub rhop0: f64,
    /// Initial density mode 1, 2 or 3.
    pub rhopgradient: i32,
    /// hswl (None = auto).
    pub hswl: Option<f64>,
    /// Tait exponent.
    pub gamma: f64,
    /// speedsystem (None = auto).
    pub speedsystem: Option<f64>,
    /// coefsound.
    pub coefsound: f64,
    /// speedsound (None = auto).
    pub speedsound: Option<f64>,
    /// coefh (0 when hdp is used).
    pub coefh: f64,
    /// hdp (0 when coefh is used).
    pub hdp: f64,
    /// CFL number.
    pub cflnumber: f64,
    /// Obsolete XSPH eps, only copied.
    pub eps: Option<f64>,
    /// Imposed h.
    pub h: Option<f64>,
    /// Imposed B.
    pub b: Option<f64>,
    /// Imposed boundary mass.
    pub massbound: Option<f64>,
    /// Imposed fluid mass.
    pub massfluid: Option<f64>,
}

/// Final constants of the case.
#[derive(Debug, Clone, PartialEq)]
pub struct Constants {
    /// Inter-particle distance.
    pub dp: f64,
    /// Smoothing length.
    pub h: f64,
    /// Tait B.
    pub b: f64,
    /// Tait exponent.
    pub gamma: f64,
    /// Reference density.
    pub rhop0: f64,
    /// CFL number.
    pub cflnumber: f64,
    /// Gravity.
    pub gravity: [f64; 3],
    /// Boundary particle mass.
    pub massbound: f64,
    /// Fluid particle mass.
    pub massfluid: f64,
    /// Still-water depth.
    pub hswl: f64,
    /// hswl was computed.
    pub hswl_auto: bool,
    /// Characteristic speed.
    pub speedsystem: f64,
    /// speedsystem was computed.
    pub speedsystem_auto: bool,
    /// Speed of sound c0.
    pub speedsound: f64,
    /// c0 was computed.
    pub speedsound_auto: bool,
    /// coefsound.
    pub coefsound: f64,
    /// Solver-side sound speed sqrt(gamma·B/rhop0) (not written by GenCase).
    pub cs0: f64,
    /// Effective coefh (hdp/√dim when hdp was given).
    pub coefh: f64,
    /// h/dp.
    pub hdp: f64,
    /// eps when present in the definition.
    pub eps: Option<f64>,
    /// rhopgradient mode.
    pub rhopgradient: i32,
}

fn auto_value(ctx: &Ctx, cd: &Element, name: &str) -> Result<Option<Option<f64>>> {
    let Some(e) = cd.child(name) else {
        return Ok(None);
    };
    ctx.check_attrs(e, &["value", "auto"])?;
    // Both attributes are mandatory when the element is present (shared JXml reader).
    if e.attr("auto").is_none() {
        return Err(ctx.err(e, "missing attribute 'auto' (true/false)"));
    }
    let auto = ctx.bool_or(e, "auto", true)?;
    let v = ctx.num(e, "value")?;
    Ok(Some(if auto { None } else { Some(v) }))
}

fn value(ctx: &Ctx, cd: &Element, name: &str) -> Result<Option<f64>> {
    let Some(e) = cd.child(name) else {
        return Ok(None);
    };
    ctx.check_attrs(e, &["value"])?;
    Ok(Some(ctx.num(e, "value")?))
}

fn required(ctx: &Ctx, cd: &Element, name: &str) -> Result<f64> {
    value(ctx, cd, name)?.ok_or_else(|| ctx.err(cd, format!("Some element is missing '{name}'")))
}

/// Read `<constantsdef>`.
pub fn read(ctx: &Ctx, cd: &Element) -> Result<ConstDef> {
    ctx.check_attrs(cd, &[])?;
    ctx.check_children(
        cd,
        &[
            "lattice",
            "gravity",
            "rhop0",
            "rhopgradient",
            "hswl",
            "gamma",
            "speedsystem",
            "coefsound",
            "speedsound",
            "coefh",
            "hdp",
            "coefficient",
            "cflnumber",
            "eps",
            "h",
            "b",
            "massbound",
            "massfluid",
        ],
    )?;
    if let Some(l) = cd.child("lattice") {
        ctx.check_attrs(l, &["bound", "fluid"])?;
        for k in ["bound", "fluid"] {
            if ctx.int_opt(l, k)?.unwrap_or(1) != 1 {
                return Err(ctx.err(
                    l,
                    format!("lattice {k}=2 is not supported (only 1, simple cubic)"),
                ));
            }
        }
    }
    let g = ctx.child(cd, "gravity")?;
    ctx.check_attrs(g, &["x", "y", "z"])?;
    let gravity = ctx.xyz(g, None)?;
    let rhop0 = required(ctx, cd, "rhop0")?;
    let rhopgradient = match cd.child("rhopgradient") {
        None => 2,
        Some(e) => {
            ctx.check_attrs(e, &["value"])?;
            let v = ctx.int(e, "value")?;
            if !(1..=3).contains(&v) {
                return Err(ctx.err(
                    e,
                    format!("rhopgradient value {v} is invalid (expected 1, 2 or 3)"),
                ));
            }
            v as i32
        }
    };
    let hswl = auto_value(ctx, cd, "hswl")?
        .ok_or_else(|| ctx.err(cd, "Some element is missing 'hswl'"))?;
    let gamma = required(ctx, cd, "gamma")?;
    let speedsystem = auto_value(ctx, cd, "speedsystem")?.unwrap_or(None);
    let coefsound = required(ctx, cd, "coefsound")?;
    let speedsound = auto_value(ctx, cd, "speedsound")?.unwrap_or(None);
    let mut coefh = value(ctx, cd, "coefh")?;
    if coefh.unwrap_or(0.0) == 0.0 {
        if let Some(c) = value(ctx, cd, "coefficient")? {
            coefh = Some(c);
        }
    }
    let hdp = value(ctx, cd, "hdp")?;
    let (coefh, hdp) = match (coefh, hdp) {
        (Some(c), Some(h)) if c != 0.0 && h != 0.0 => {
            return Err(ctx.err(cd, "Only one constant must be defined (coefh or hdp)"))
        }
        (_, Some(h)) if h != 0.0 => (0.0, h),
        (Some(c), _) => (c, 0.0),
        (None, _) => return Err(ctx.err(cd, "Some element is missing 'coefh'")),
    };
    let cflnumber = required(ctx, cd, "cflnumber")?;
    if cflnumber <= 0.0 || cflnumber > 1.0 {
        let e = cd.child("cflnumber").unwrap_or(cd);
        return Err(ctx.err(
            e,
            format!("cflnumber {cflnumber} is invalid (expected 0 < cflnumber <= 1)"),
        ));
    }
    Ok(ConstDef {
        gravity,
        rhop0,
        rhopgradient,
        hswl,
        gamma,
        speedsystem,
        coefsound,
        speedsound,
        coefh,
        hdp,
        cflnumber,
        eps: value(ctx, cd, "eps")?,
        h: auto_value(ctx, cd, "h")?.unwrap_or(None),
        b: auto_value(ctx, cd, "b")?.unwrap_or(None),
        massbound: auto_value(ctx, cd, "massbound")?.unwrap_or(None),
        massfluid: auto_value(ctx, cd, "massfluid")?.unwrap_or(None),
    })
}

/// Gravity magnitude used by the sound-speed formulas.
pub fn gmag(g: [f64; 3]) -> f64 {
    (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt()
}

/// h from coefh/hdp (needed before drawing: variable `H`).
pub fn smoothing(def: &ConstDef, dp: f64, dim: usize) -> (f64, f64, f64) {
    let (h, coefh) = if def.hdp != 0.0 {
        (def.hdp * dp, def.hdp / (dim as f64).sqrt())
    } else {
        (def.coefh * (dim as f64 * dp * dp).sqrt(), def.coefh)
    };
    let h = def.h.unwrap_or(h);
    (h, coefh, h / dp)
}

/// Particle mass rhop0·dp^dim.
pub fn mass(rhop0: f64, dp: f64, dim: usize) -> f64 {
    if dim == 2 {
        rhop0 * (dp * dp)
    } else {
        rhop0 * (dp * dp * dp)
    }
}

/// Derive every constant; `depth_auto` is the automatic depth from the final particles.
pub fn derive(def: &ConstDef, dp: f64, dim: usize, depth_auto: f64) -> Constants {
    let g = gmag(def.gravity);
    let (h, coefh, hdp) = smoothing(def, dp, dim);
    let hswl = def.hswl.unwrap_or(if g == 0.0 { 0.0 } else { depth_auto });
    let speedsystem = def.speedsystem.unwrap_or((g * hswl).sqrt());
    let speedsound = def
        .speedsound
        .unwrap_or_else(|| (def.coefsound * speedsystem).max(10.0 * (g * hswl).sqrt()));
    let b = def
        .b
        .unwrap_or(speedsound * speedsound * def.rhop0 / def.gamma);
    let m = mass(def.rhop0, dp, dim);
    Constants {
        dp,
        h,
        b,
        gamma: def.gamma,
        rhop0: def.rhop0,
        cflnumber: def.cflnumber,
        gravity: def.gravity,
        massbound: def.massbound.unwrap_or(m),
        massfluid: def.massfluid.unwrap_or(m),
        hswl,
        hswl_auto: def.hswl.is_none(),
        speedsystem,
        speedsystem_auto: def.speedsystem.is_none(),
        speedsound,
        speedsound_auto: def.speedsound.is_none(),
        coefsound: def.coefsound,
        cs0: (def.gamma * b / def.rhop0).sqrt(),
        coefh,
        hdp,
        eps: def.eps,
        rhopgradient: def.rhopgradient,
    }
}

/// GenCase's "natural" number format with 11 significant digits (gencase.md §4.4).
pub fn fmt_natural11(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    let t = format!("{:.11}", v.abs());
    let (ip, fp) = t.split_once('.').unwrap_or((&t, ""));
    let mut ne: i32 = if ip == "0" { 0 } else { ip.len() as i32 };
    if ne == 0 {
        for c in fp.chars() {
            if c == '0' {
                ne -= 1;
            } else {
                break;
            }
        }
    }
    let ndec = (11 - ne).max(0) as usize;
    let s = format!("{:.*}", ndec, v);
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    if s == "-0" {
        "0".into()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::fmt_natural11 as f;
    #[test]
    fn natural11() {
        assert_eq!(f(0.012990381057), "0.012990381057");
        assert_eq!(f(14285.714285714286), "14285.714286");
        assert_eq!(f(0.000421875), "0.000421875");
        assert_eq!(f(162005.14285714287), "162005.14286");
        assert_eq!(f(212.5), "212.5");
        assert_eq!(f(0.0), "0");
        assert_eq!(f(0.004), "0.004");
        assert_eq!(f(0.014722431864335457), "0.014722431864");
    }
}
