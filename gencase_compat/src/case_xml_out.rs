//! The `Case.xml` text GenCase writes (gencase.md §12): the input document with `app`/`date` on
//! `<case>`, `<casedef>` verbatim, `<parameters>` normalised, then the generated `<particles>`,
//! `<constants>`, `<uservars>`, `<motion>` and `<vtkout>`. Differences from GenCase that remain: the
//! `date` value, and line endings (we write `\n`).

use crate::constants::fmt_natural11 as n11;
use crate::error::Result;
use crate::expr::{fmt_g as g, Value};
use crate::read::Ctx;
use crate::xml::{self, Document, Element, Node};
use crate::{BlockKind, GeneratedCase, Options};

/// GenCase version string written as `app`.
pub const APP_NAME: &str = "GenCase v5.4.354.01 (07-04-2025)";

/// Compact range list: 10,11,20 → "10-11,20".
pub fn range_list(v: &[u32]) -> String {
    let mut s = Vec::new();
    let mut i = 0;
    while i < v.len() {
        let mut j = i;
        while j + 1 < v.len() && v[j + 1] == v[j] + 1 {
            j += 1;
        }
        s.push(if j > i {
            format!("{}-{}", v[i], v[j])
        } else {
            v[i].to_string()
        });
        i = j + 1;
    }
    s.join(",")
}

fn xyz(name: &str, p: [f64; 3]) -> Element {
    Element::new(name)
        .with("x", g(p[0]))
        .with("y", g(p[1]))
        .with("z", g(p[2]))
}

/// Current UTC time as "DD-MM-YYYY HH:MM:SS" (no time crate needed).
pub fn now_string() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs() as i64)
        .unwrap_or(0);
    let days = secs.div_euclid(86400);
    let rem = secs.rem_euclid(86400);
    // Civil-from-days (Howard Hinnant's algorithm).
    let z = days + 719468;
    let era = z.div_euclid(146097);
    let doe = z.rem_euclid(146097);
    let yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
    let y = yoe + era * 400;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = if m <= 2 { y + 1 } else { y };
    format!(
        "{:02}-{:02}-{:04} {:02}:{:02}:{:02}",
        d,
        m,
        y,
        rem / 3600,
        (rem % 3600) / 60,
        rem % 60
    )
}

fn particles(gc: &GeneratedCase) -> Element {
    let nfluid = gc.count(BlockKind::Fluid);
    let np = gc.np();
    let mut p = Element::new("particles")
        .with("np", np.to_string())
        .with("nb", (np - nfluid).to_string())
        .with("nbf", gc.count(BlockKind::Fixed).to_string())
        .with("mkboundfirst", gc.mkboundfirst.to_string())
        .with("mkfluidfirst", gc.mkfluidfirst.to_string());
    let mut sum = Element::new("_summary");
    let mut posi = Element::new("positions").with("units_comment", "metres (m)");
    posi.push(xyz("posmin", gc.case_pos_min));
    posi.push(xyz("posmax", gc.case_pos_max));
    sum.push(posi);
    let kinds = [
        (BlockKind::Fixed, "fixed"),
        (BlockKind::Moving, "moving"),
        (BlockKind::Floating, "floating"),
        (BlockKind::Fluid, "fluid"),
    ];
    for (k, name) in kinds {
        let bs: Vec<_> = gc.blocks.iter().filter(|b| b.kind == k).collect();
        if bs.is_empty() {
            continue;
        }
        let count: usize = bs.iter().map(|b| b.count).sum();
        let first = bs[0].begin;
        let mks: Vec<u32> = bs.iter().map(|b| b.mk).collect();
        sum.push(
            Element::new(name)
                .with("count", count.to_string())
                .with("id", format!("{}-{}", first, first + count - 1))
                .with("mkcount", mks.len().to_string())
                .with("mkvalues", range_list(&mks)),
        );
    }
    p.push(sum);
    for b in &gc.blocks {
        let (name, tk) = match b.kind {
            BlockKind::Fixed => ("fixed", "mkbound"),
            BlockKind::Moving => ("moving", "mkbound"),
            BlockKind::Floating => ("floating", "mkbound"),
            BlockKind::Fluid => ("fluid", "mkfluid"),
        };
        let mut e = Element::new(name)
            .with(tk, b.mktype.to_string())
            .with("mk", b.mk.to_string())
            .with("begin", b.begin.to_string())
            .with("count", b.count.to_string());
        if let Some(r) = b.refmotion {
            e = e.with("refmotion", r.to_string());
        }
        if b.kind == BlockKind::Floating {
            if let Some(f) = gc.floatings.iter().find(|f| f.mk == b.mk) {
                if let Some(pr) = &f.property {
                    e = e.with("property", pr.clone());
                }
                e.push(
                    Element::new("massbody")
                        .with("value", g(f.massbody))
                        .with("units_comment", "kg"),
                );
                e.push(
                    Element::new("masspart")
                        .with("value", g(f.masspart))
                        .with("units_comment", "kg"),
                );
                e.push(xyz("center", f.center).with("units_comment", "metres (m)"));
                let m = f.inertia;
                let diag = m[0][1] == 0.0
                    && m[0][2] == 0.0
                    && m[1][0] == 0.0
                    && m[1][2] == 0.0
                    && m[2][0] == 0.0
                    && m[2][1] == 0.0;
                if diag {
                    e.push(
                        xyz("inertia", [m[0][0], m[1][1], m[2][2]]).with("units_comment", "kg*m^2"),
                    );
                } else {
                    let mut ie = Element::new("inertia").with("units_comment", "kg*m^2");
                    for (i, row) in m.iter().enumerate() {
                        let mut r = Element::new("values");
                        for (j, v) in row.iter().enumerate() {
                            r = r.with(&format!("v{}{}", i + 1, j + 1), g(*v));
                        }
                        ie.push(r);
                    }
                    e.push(ie);
                }
                for x in &f.extra {
                    e.push(x.clone());
                }
            }
        }
        p.push(e);
    }
    p
}

fn constants(gc: &GeneratedCase) -> Element {
    let c = &gc.constants;
    let mut e = Element::new("constants");
    e.push(Element::new("data2d").with("value", if gc.data2d { "true" } else { "false" }));
    if gc.data2d {
        e.push(
            Element::new("data2dposy")
                .with("value", g(gc.data2d_posy))
                .with("units_comment", "metres (m)"),
        );
    }
    e.push(xyz("gravity", c.gravity).with("units_comment", "m/s^2"));
    e.push(Element::new("cflnumber").with("value", g(c.cflnumber)));
    e.push(Element::new("gamma").with("value", g(c.gamma)));
    e.push(
        Element::new("rhop0")
            .with("value", g(c.rhop0))
            .with("units_comment", "kg/m^3"),
    );
    if let Some(eps) = c.eps {
        e.push(
            Element::new("eps")
                .with("value", g(eps))
                .with("units_comment", "m/s^2"),
        );
    }
    e.push(
        Element::new("dp")
            .with("value", g(c.dp))
            .with("units_comment", "metres (m)"),
    );
    e.push(
        Element::new("h")
            .with("value", n11(c.h))
            .with("units_comment", "metres (m)"),
    );
    e.push(
        Element::new("b")
            .with("value", n11(c.b))
            .with("units_comment", "Pascal (Pa)"),
    );
    e.push(
        Element::new("massbound")
            .with("value", n11(c.massbound))
            .with("units_comment", "kg"),
    );
    e.push(
        Element::new("massfluid")
            .with("value", n11(c.massfluid))
            .with("units_comment", "kg"),
    );
    e
}

fn uservars(ctx: &Ctx) -> Element {
    let mut e = Element::new("uservars");
    for (name, v) in &ctx.vars.map {
        if !v.user && name != "VResId" {
            continue;
        }
        match &v.value {
            Value::Num(x) => e.push(
                Element::new("varnum")
                    .with("name", name.clone())
                    .with("value", g(*x)),
            ),
            Value::Str(s) => e.push(
                Element::new("varstr")
                    .with("name", name.clone())
                    .with("value", s.clone()),
            ),
        }
    }
    e
}

/// units_comment GenCase adds to motion velocity/acceleration elements (parent, child, unit).
fn motion_unit(parent: &str, child: &str, radians: bool) -> Option<&'static str> {
    let rot = matches!(parent, "mvrot" | "mvrotace" | "mvcir" | "mvcirace");
    match (child, rot) {
        ("vel", false) | ("velini", false) => Some("m/s"),
        ("ace", false) => Some("m/s^2"),
        ("vel", true) | ("velini", true) => Some(if radians { "radians/s" } else { "degrees/s" }),
        ("ace", true) => Some(if radians {
            "radians/s^2"
        } else {
            "degrees/s^2"
        }),
        _ => None,
    }
}

fn motion_copy(e: &Element, gc: &GeneratedCase, mbf: u32) -> Element {
    let mut o = Element {
        name: e.name.clone(),
        attrs: e.attrs.clone(),
        children: Vec::new(),
        line: e.line,
    };
    if e.name == "objreal" {
        if let Some(r) = e.attr("ref").and_then(|r| r.trim().parse::<u32>().ok()) {
            if let Some(b) = gc
                .blocks
                .iter()
                .find(|b| b.kind == BlockKind::Moving && b.mk == r + mbf)
            {
                o.set_attr("ref", b.refmotion.unwrap_or(0).to_string());
            }
        }
    }
    let radians = e.attr("anglesunits").is_some_and(|a| a.trim() == "radians");
    for c in &e.children {
        match c {
            Node::Element(ce) => {
                let mut cc = motion_copy(ce, gc, mbf);
                if let Some(u) = motion_unit(&e.name, &ce.name, radians) {
                    if cc.attr("units_comment").is_none() {
                        cc.attrs.push(("units_comment".into(), u.into()));
                    }
                }
                o.children.push(Node::Element(cc));
            }
            other => o.children.push(other.clone()),
        }
    }
    o
}

fn vtkout(gc: &GeneratedCase) -> Element {
    let mut e = Element::new("vtkout")
        .with("mkboundfirst", gc.mkboundfirst.to_string())
        .with("mkfluidfirst", gc.mkfluidfirst.to_string());
    for f in &gc.vtkfiles {
        let mks: Vec<u32> = f.mks.iter().map(|&m| m as u32).collect();
        let bound: Vec<u32> = mks
            .iter()
            .filter(|&&m| m >= gc.mkboundfirst)
            .map(|m| m - gc.mkboundfirst)
            .collect();
        let fluid: Vec<u32> = mks
            .iter()
            .filter(|&&m| m < gc.mkboundfirst)
            .map(|m| m - gc.mkfluidfirst)
            .collect();
        let mut v = Element::new("vtkfile")
            .with("name", f.name.clone())
            .with("mk", range_list(&mks));
        if !bound.is_empty() {
            v = v.with("mkbound", range_list(&bound));
        }
        if !fluid.is_empty() {
            v = v.with("mkfluid", range_list(&fluid));
        }
        e.push(v);
    }
    e
}

const DEPRECATED: [&str; 6] = [
    "IncZ",
    "DeltaSPH",
    "PosDouble",
    "PartsOutMax",
    "DomainFixed",
    "DomainParticles",
];

fn is_deprecated(key: &str) -> bool {
    DEPRECATED.iter().any(|d| {
        if *d == "DomainFixed" || *d == "DomainParticles" {
            key.starts_with(d)
        } else {
            key == *d
        }
    })
}

/// One `<simulationdomain>` component re-printed the way GenCase does.
fn simdomain_value(ctx: &Ctx, e: &Element, name: &str, is_min: bool) -> Result<String> {
    let Some(raw) = e.attr(name) else {
        return Ok("default".into());
    };
    let t: String = raw
        .chars()
        .filter(|c| *c != ' ' && *c != '\t')
        .collect::<String>()
        .to_lowercase();
    if t == "default" {
        return Ok(t);
    }
    if let Some(rest) = t.strip_prefix("default") {
        let op = rest.chars().next().unwrap_or(' ');
        if (op == '-' && is_min) || (op == '+' && !is_min) {
            let num = &rest[1..];
            let (num, pct) = match num.strip_suffix('%') {
                Some(n) => (n, "%"),
                None => (num, ""),
            };
            let v = crate::expr::eval_num(num, &ctx.vars)
                .map_err(|m| ctx.err(e, format!("attribute '{name}': {m}")))?;
            return Ok(format!("default {op} {}{pct}", g(v)));
        }
        let exp = if is_min { "default - v" } else { "default + v" };
        return Err(ctx.err(
            e,
            format!(
                "attribute '{name}': '{raw}' is invalid (expected default, a number or {exp}[%])"
            ),
        ));
    }
    let v = crate::expr::eval_num(&t, &ctx.vars)
        .map_err(|m| ctx.err(e, format!("attribute '{name}': {m}")))?;
    Ok(g(v))
}

fn parameters(ctx: &Ctx, p: &Element) -> Result<Element> {
    let mut o = Element {
        name: p.name.clone(),
        attrs: p.attrs.clone(),
        children: Vec::new(),
        line: p.line,
    };
    let mut sd: Option<&Element> = None;
    for c in &p.children {
        match c {
            Node::Element(e) if e.name == "parameter" => {
                let mut e = e.clone();
                let key = e.attr("key").unwrap_or("").to_string();
                if let Some(v) = e.attr("value") {
                    if let Some(x) = v.trim_start().strip_prefix('#') {
                        if !x.contains(':') {
                            let val = crate::expr::eval_num(v, &ctx.vars)
                                .map_err(|m| ctx.err(&e, format!("attribute 'value': {m}")))?;
                            e.set_attr("value", g(val));
                        }
                    }
                }
                if is_deprecated(&key) {
                    let cm = e.attr("comment").unwrap_or("").to_string();
                    if !cm.starts_with("**DEPRECATED**") {
                        e.set_attr("comment", format!("**DEPRECATED** {cm}"));
                    }
                }
                o.children.push(Node::Element(e));
            }
            Node::Element(e) if e.name == "simulationdomain" => sd = Some(e),
            Node::Element(e) if e.name.starts_with('_') => o.children.push(c.clone()),
            Node::Element(e) => {
                return Err(ctx.err(
                    e,
                    "unknown element in <parameters> (expected parameter or simulationdomain)",
                ))
            }
            Node::Comment(_) => o.children.push(c.clone()),
            Node::Text(_) => {}
        }
    }
    let empty = Element::new("simulationdomain");
    let sd = sd.unwrap_or(&empty);
    let mut s = Element::new("simulationdomain").with(
        "comment",
        "Defines domain of simulation (default=Uses minimum and maximum position of the generated particles)",
    );
    let pmin = sd
        .child("posmin")
        .cloned()
        .unwrap_or_else(|| Element::new("posmin"));
    let pmax = sd
        .child("posmax")
        .cloned()
        .unwrap_or_else(|| Element::new("posmax"));
    let mut emin = Element::new("posmin");
    let mut emax = Element::new("posmax");
    for a in ["x", "y", "z"] {
        emin = emin.with(a, simdomain_value(ctx, &pmin, a, true)?);
        emax = emax.with(a, simdomain_value(ctx, &pmax, a, false)?);
    }
    s.push(emin.with("comment", "e.g.: x=0.5, y=default-1, z=default-10%"));
    s.push(emax);
    o.push(s);
    Ok(o)
}

/// Build the Case.xml text.
pub fn write(doc: &Document, ctx: &Ctx, gc: &GeneratedCase, opts: &Options) -> Result<String> {
    let mut d = doc.clone();
    d.root.set_attr("app", APP_NAME);
    d.root
        .set_attr("date", opts.date.clone().unwrap_or_else(now_string));
    let motion = doc.root.child("casedef").and_then(|c| c.child("motion"));
    let mut exec = d
        .root
        .child("execution")
        .cloned()
        .unwrap_or_else(|| Element::new("execution"));
    let mut children = Vec::new();
    for c in &exec.children {
        match c {
            Node::Element(e) if e.name == "parameters" => {
                children.push(Node::Element(parameters(ctx, e)?))
            }
            Node::Element(e)
                if ["particles", "constants", "uservars", "motion", "vtkout"]
                    .contains(&e.name.as_str()) => {}
            other => children.push(other.clone()),
        }
    }
    exec.children = children;
    exec.push(particles(gc));
    exec.push(constants(gc));
    exec.push(uservars(ctx));
    exec.push(match motion {
        Some(m) => motion_copy(m, gc, gc.mkboundfirst),
        None => Element::new("motion"),
    });
    exec.push(vtkout(gc));
    match d.root.child_mut("execution") {
        Some(e) => *e = exec,
        None => d.root.push(exec),
    }
    let text = xml::write_document(&d);
    Ok(if opts.crlf {
        text.replace('\n', "\r\n")
    } else {
        text
    })
}
