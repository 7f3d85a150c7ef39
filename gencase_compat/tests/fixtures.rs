//! Walks every folder under `<shared>/fixtures/gencase` (new fixtures are picked up without code
//! change) and compares our generation with the real GenCase v5.4 output: block counts (expected.json
//! and .bi4), positions in order (1e-9·dp; bit-exact count reported), Rhop, root constants of the .bi4,
//! and the `<particles>`, `<constants>`, `<motion>` sections of Case.xml.

mod common;

use gencase_compat::{generate, Options};
use std::path::Path;

/// Fixtures whose shapes are not implemented yet, with the reason (printed, not silently skipped).
const NOT_YET_SUPPORTED: &[(&str, &str)] = &[];

fn section(xml: &str, tag: &str) -> Option<String> {
    let open = format!("<{tag}");
    let mut from = 0;
    while let Some(p) = xml[from..].find(&open) {
        let s = from + p;
        let after = xml.as_bytes().get(s + open.len()).copied().unwrap_or(b' ');
        if after == b' ' || after == b'>' || after == b'/' {
            let line_start = xml[..s].rfind('\n').map(|x| x + 1).unwrap_or(0);
            let head_end = s + xml[s..].find('>')?;
            if xml[..head_end].ends_with('/') {
                return Some(xml[line_start..=head_end].to_string());
            }
            let close = format!("</{tag}>");
            let e = s + xml[s..].find(&close)? + close.len();
            return Some(xml[line_start..e].to_string());
        }
        from = s + 1;
    }
    None
}

/// (mk, begin, count) of the real Case.xml blocks.
fn real_blocks(dir: &Path, name: &str) -> Vec<(u32, usize, usize)> {
    let x = std::fs::read_to_string(dir.join(format!("{name}.xml"))).unwrap_or_default();
    let mut out = Vec::new();
    for l in x.lines() {
        let l = l.trim();
        if !(l.starts_with("<fixed mkbound")
            || l.starts_with("<moving")
            || l.starts_with("<floating mkbound")
            || l.starts_with("<fluid mkfluid"))
        {
            continue;
        }
        let get = |k: &str| -> usize {
            let p = l
                .find(&format!(" {k}=\""))
                .map(|p| p + k.len() + 3)
                .unwrap_or(0);
            l[p..].split('"').next().unwrap_or("0").parse().unwrap_or(0)
        };
        out.push((get("mk") as u32, get("begin"), get("count")));
    }
    out
}

/// Debug aid (GENCASE_DIFF=<case>): nodes missing/extra per mk, in lattice units.
fn dump_diff(gc: &gencase_compat::GeneratedCase, bi: &common::Bi4, real: &[(u32, usize, usize)]) {
    let d = &gc.domain;
    let key = |p: &[f64; 3]| -> [i64; 3] {
        [0, 1, 2].map(|a| ((p[a] - d.origin[a]) / d.dp).round() as i64)
    };
    for &(mk, b, c) in real {
        let r: std::collections::BTreeSet<[i64; 3]> = bi.posd[b..b + c].iter().map(key).collect();
        let o: std::collections::BTreeSet<[i64; 3]> = gc
            .blocks
            .iter()
            .filter(|x| x.mk == mk)
            .flat_map(|x| gc.pos[x.begin..x.begin + x.count].iter().map(key))
            .collect();
        let missing: Vec<_> = r.difference(&o).collect();
        let extra: Vec<_> = o.difference(&r).collect();
        println!(
            "mk {mk}: missing {} {:?}",
            missing.len(),
            &missing[..missing.len().min(60)]
        );
        println!(
            "mk {mk}: extra   {} {:?}",
            extra.len(),
            &extra[..extra.len().min(60)]
        );
    }
    let c = &gc.constants;
    let mut shown = 0;
    for i in 0..gc.np().min(bi.rhop.len()) {
        if gc.rhop[i] != bi.rhop[i] && shown < 40 {
            shown += 1;
            let depth =
                |r: f32| ((r as f64 / c.rhop0).powf(c.gamma) - 1.0) * c.b / (c.rhop0 * 9.81) / d.dp;
            println!(
                "rhop idp {i} at {:?}: ours {} (d {:.3}) real {} (d {:.3})",
                key(&gc.pos[i]),
                gc.rhop[i],
                depth(gc.rhop[i]),
                bi.rhop[i],
                depth(bi.rhop[i])
            );
        }
    }
}

struct Outcome {
    ok: bool,
    notes: Vec<String>,
}

fn check_case(dir: &Path) -> Result<Outcome, String> {
    let name = dir.file_name().unwrap().to_string_lossy().to_string();
    let def = dir.join(format!("{name}_Def.xml"));
    let gc = generate(&def, &Options::default()).map_err(|e| e.to_string())?;
    let mut notes = Vec::new();
    let mut ok = true;
    let mut fail = |m: String, notes: &mut Vec<String>| {
        ok = false;
        notes.push(m);
    };
    // Counts per mk block vs expected.json.
    let ours: Vec<(u32, usize)> = gc.blocks.iter().map(|b| (b.mk, b.count)).collect();
    if let Ok(j) = std::fs::read_to_string(dir.join("expected.json")) {
        let exp = common::expected_blocks(&j);
        if exp != ours {
            fail(format!("blocks {ours:?} != expected {exp:?}"), &mut notes);
        }
        let mut w = gc.warnings.clone();
        w.sort();
        let ew = common::expected_warnings(&j);
        if w != ew {
            fail(format!("warnings {w:?} != expected {ew:?}"), &mut notes);
        }
    }
    // The real .bi4.
    let bytes = std::fs::read(dir.join(format!("{name}.bi4"))).map_err(|e| e.to_string())?;
    let bi = common::read_bi4(&bytes)?;
    if std::env::var("GENCASE_DIFF").ok().as_deref() == Some(name.as_str()) {
        dump_diff(&gc, &bi, &real_blocks(dir, &name));
    }
    if bi.posd.len() != gc.np() {
        fail(
            format!("np {} != bi4 {}", gc.np(), bi.posd.len()),
            &mut notes,
        );
    } else {
        let dp = gc.constants.dp;
        let mut exact = 0;
        let mut bad = 0;
        let mut first_bad = None;
        for (i, (a, b)) in gc.pos.iter().zip(&bi.posd).enumerate() {
            if a == b {
                exact += 1;
            } else if (0..3).any(|k| (a[k] - b[k]).abs() > 1e-9 * dp) {
                bad += 1;
                first_bad.get_or_insert(i);
            }
        }
        if bad > 0 {
            let i = first_bad.unwrap_or(0);
            fail(
                format!(
                    "{bad} positions differ (first idp {i}: ours {:?} real {:?})",
                    gc.pos[i], bi.posd[i]
                ),
                &mut notes,
            );
        }
        notes.push(format!("pos bit-exact {exact}/{}", gc.np()));
        let mut rexact = 0;
        let mut rbad = 0;
        for (a, b) in gc.rhop.iter().zip(&bi.rhop) {
            if a == b {
                rexact += 1;
            } else if (a - b).abs() > b.abs() * 2.0 * f32::EPSILON {
                rbad += 1;
            }
        }
        if rbad > 0 {
            fail(format!("{rbad} Rhop values differ"), &mut notes);
        }
        notes.push(format!("rhop bit-exact {rexact}/{}", gc.np()));
        if bi.idp.iter().enumerate().any(|(i, &v)| v as usize != i) {
            notes.push("real Idp is not 0..N-1".into());
        }
    }
    use common::Val;
    let c = &gc.constants;
    for (k, v) in [
        ("H", c.h),
        ("B", c.b),
        ("MassBound", c.massbound),
        ("MassFluid", c.massfluid),
        ("Dp", c.dp),
    ] {
        match bi.root.get(k) {
            Some(Val::F64(r)) => {
                if *r != v {
                    let rel = ((r - v) / r.abs().max(1e-300)).abs();
                    if rel > 1e-12 {
                        fail(format!("{k} {v:e} != bi4 {r:e}"), &mut notes);
                    } else {
                        notes.push(format!("{k} differs in the last bits ({v:e} vs {r:e})"));
                    }
                }
            }
            _ => fail(format!("bi4 lacks {k}"), &mut notes),
        }
    }
    for (k, v) in [
        ("CasePosMin", gc.case_pos_min),
        ("CasePosMax", gc.case_pos_max),
    ] {
        if let Some(Val::D3(r)) = bi.root.get(k) {
            if (0..3).any(|a| (r[a] - v[a]).abs() > 1e-9 * c.dp) {
                fail(format!("{k} {v:?} != bi4 {r:?}"), &mut notes);
            }
        }
    }
    // Case.xml sections.
    let real = std::fs::read_to_string(dir.join(format!("{name}.xml")))
        .map_err(|e| e.to_string())?
        .replace("\r\n", "\n");
    for tag in [
        "particles",
        "constants",
        "motion",
        "uservars",
        "vtkout",
        "parameters",
    ] {
        let ex = section(real.split("<execution>").nth(1).unwrap_or(""), tag);
        let ou = section(gc.case_xml.split("<execution>").nth(1).unwrap_or(""), tag);
        if ex != ou {
            let core = ["particles", "constants", "motion"].contains(&tag);
            let msg = format!(
                "Case.xml <{tag}> differs:\n--- real\n{}\n--- ours\n{}",
                ex.unwrap_or_default(),
                ou.unwrap_or_default()
            );
            if core {
                fail(msg, &mut notes);
            } else {
                notes.push(msg);
            }
        }
    }
    // Log lines we print must appear verbatim in GenCase's log (reported, not fatal).
    if let Ok(out) = std::fs::read_to_string(dir.join(format!("{name}.out"))) {
        let out = out.replace("\r\n", "\n");
        let real: std::collections::HashSet<&str> = out.lines().map(str::trim_end).collect();
        let ours = gc.log_text();
        let missing: Vec<&str> = ours
            .lines()
            .filter(|l| !l.trim().is_empty() && !real.contains(l.trim_end()))
            .collect();
        if missing.is_empty() {
            notes.push("log lines all found in .out".into());
        } else {
            notes.push(format!(
                "{} log lines not in .out: {:?}",
                missing.len(),
                missing
            ));
        }
    }
    // Whole document below the <case ...> line.
    let body = |s: &str| s.lines().skip(2).collect::<Vec<_>>().join("\n");
    if body(&real) == body(&gc.case_xml) {
        notes.push("Case.xml identical apart from the <case app date> line".into());
    } else {
        notes.push("Case.xml differs elsewhere".into());
    }
    Ok(Outcome { ok, notes })
}

#[test]
fn all_fixtures() {
    let root = gencase_compat::shared_dir().join("fixtures/gencase");
    let mut dirs: Vec<_> = std::fs::read_dir(&root)
        .unwrap_or_else(|e| panic!("cannot list {}: {e}", root.display()))
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.is_dir())
        .collect();
    dirs.sort();
    let verbose = std::env::var_os("GENCASE_VERBOSE").is_some();
    let mut failed = Vec::new();
    println!("{:<20} {:<8} notes", "case", "result");
    for d in &dirs {
        let name = d.file_name().unwrap().to_string_lossy().to_string();
        let unsupported = NOT_YET_SUPPORTED.iter().find(|(n, _)| *n == name);
        let r = check_case(d);
        let (res, notes) = match (&r, unsupported) {
            (Ok(o), _) if o.ok => ("pass", o.notes.clone()),
            (_, Some((_, why))) => ("NOT-YET", vec![format!("not yet supported: {why}")]),
            (Ok(o), None) => ("FAIL", o.notes.clone()),
            (Err(e), None) => ("FAIL", vec![format!("error: {e}")]),
        };
        if res == "FAIL" {
            failed.push(name.clone());
        }
        let short: Vec<&String> = notes
            .iter()
            .filter(|n| verbose || !n.contains('\n'))
            .collect();
        println!(
            "{:<20} {:<8} {}",
            name,
            res,
            short
                .iter()
                .map(|s| s.as_str())
                .collect::<Vec<_>>()
                .join("; ")
        );
        if verbose {
            if let Err(e) = &r {
                println!("    {e}");
            }
        }
    }
    assert!(failed.is_empty(), "fixtures failing: {failed:?}");
}

#[test]
fn dp_override_changes_resolution() {
    let def = gencase_compat::shared_dir()
        .join("fixtures/gencase/CaseDambreakVal2D/CaseDambreakVal2D_Def.xml");
    if !def.is_file() {
        return;
    }
    let opts = Options {
        dp_override: Some(0.02),
        ..Default::default()
    };
    let g = generate(&def, &opts).expect("generation with -dp:0.02");
    assert_eq!(g.constants.dp, 0.02);
    let base = generate(&def, &Options::default()).expect("generation");
    assert!(g.np() < base.np() / 3, "{} vs {}", g.np(), base.np());
}
