//! Golden tests against the real MeasureTool v5.4 (shared/fixtures/partvtk).
//!
//! The README's command table is parsed at run time: every row whose tool is MeasureTool is run
//! from a temporary copy of the fixture folder (so the command's relative paths work as they
//! did for the real tool) and every output file is compared with the real one.
//!
//! Known deviation: the float arrays of the points VTK (`-savevtk`, row 11) may differ from the
//! real tool in the last bit (observed: 1 ulp on 2 of 8 values). The real tool's float
//! summation order over its own cell lists could not be reproduced; we sum in double. The CSV
//! files, which print `%g`, are identical. Such VTK files are compared value by value with a
//! relative tolerance of 4 ulp (5e-7) after checking that their headers are identical.

use std::path::{Path, PathBuf};

fn fixture_dir() -> PathBuf {
    std::env::var_os("ISPH_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared")))
        .join("fixtures/partvtk")
}

fn tmp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("isph_mt_{}_{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// (row, command) of the MeasureTool rows; "same as 23 on X (`-savecsv Y`)" rows are expanded.
fn rows() -> Vec<(u32, String)> {
    let text = std::fs::read_to_string(fixture_dir().join("README.md")).expect("fixture README");
    let mut all: Vec<(u32, String, String)> = Vec::new();
    for l in text.lines() {
        let cells: Vec<&str> = l.split('|').map(str::trim).collect();
        if cells.len() < 4 {
            continue;
        }
        let Ok(num) = cells[1].parse::<u32>() else {
            continue;
        };
        all.push((num, cells[2].to_string(), cells[3].to_string()));
    }
    let mut out = Vec::new();
    for (num, cmd, _) in &all {
        if let Some(c) = cmd.strip_prefix('`').and_then(|c| c.strip_suffix('`')) {
            if c.starts_with("MeasureTool ") {
                out.push((*num, c.to_string()));
            }
        } else if let Some(rest) = cmd.strip_prefix("same as ") {
            // `same as 23 on `dir` (`-savecsv base`)`
            let base_row: u32 = rest
                .split_whitespace()
                .next()
                .unwrap_or("")
                .parse()
                .unwrap_or(0);
            let ticks: Vec<&str> = cmd.split('`').skip(1).step_by(2).collect();
            let Some(orig) = all.iter().find(|r| r.0 == base_row) else {
                continue;
            };
            let orig = orig.1.trim_matches('`');
            if !orig.starts_with("MeasureTool ") || ticks.len() < 2 {
                continue;
            }
            let dir = ticks[0];
            let save = ticks[1].split_whitespace().collect::<Vec<_>>();
            let mut words: Vec<String> = orig.split_whitespace().map(String::from).collect();
            for i in 0..words.len().saturating_sub(1) {
                if words[i] == "-dirdata" {
                    words[i + 1] = dir.to_string();
                }
                if save.len() == 2 && words[i].eq_ignore_ascii_case(save[0]) {
                    words[i + 1] = save[1].to_string();
                }
            }
            out.push((*num, words.join(" ")));
        }
    }
    out
}

fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap().flatten() {
        let p = e.path();
        let name = e.file_name();
        if p.is_dir() {
            // Real outputs are not copied: we must produce our own.
            if !name.to_string_lossy().starts_with("out_") && name != "logs" {
                copy_tree(&p, &to.join(&name));
            }
        } else {
            std::fs::copy(&p, to.join(&name)).unwrap();
        }
    }
}

/// Output paths of a command (`-savecsv B` → B_*.csv/B_PointsDef.vtk, `-savevtk B` → B_*.vtk).
fn output_bases(cmd: &str) -> Vec<String> {
    let w: Vec<&str> = cmd.split_whitespace().collect();
    w.windows(2)
        .filter(|p| ["-savecsv", "-savevtk"].contains(&p[0].to_ascii_lowercase().as_str()))
        .map(|p| p[1].to_string())
        .collect()
}

/// Text lines and binary blocks `(element type, bytes)` of a VTK file.
type VtkParts = (Vec<String>, Vec<(String, Vec<u8>)>);

/// Splits a legacy binary VTK (PartVTK/MeasureTool flavour) into text lines and binary blocks
/// `(element type, bytes)`.
fn vtk_blocks(b: &[u8]) -> Option<VtkParts> {
    let size = |t: &str| match t {
        "float" | "int" | "unsigned_int" => Some(4),
        "double" => Some(8),
        "unsigned_char" | "char" => Some(1),
        "short" | "unsigned_short" => Some(2),
        _ => None,
    };
    let (mut lines, mut blocks, mut i, mut npts) = (Vec::new(), Vec::new(), 0usize, 0usize);
    let mut pending: Option<(String, usize)> = None;
    while i < b.len() {
        if let Some((t, len)) = pending.take() {
            blocks.push((t, b.get(i..i + len)?.to_vec()));
            i += len + 1;
            continue;
        }
        let end = i + b[i..].iter().position(|&c| c == b'\n')?;
        let line = String::from_utf8(b[i..end].to_vec()).ok()?;
        i = end + 1;
        let w: Vec<&str> = line.split_whitespace().collect();
        let n = |k: usize| w.get(k).and_then(|x| x.parse::<usize>().ok());
        pending = match w.first().copied() {
            Some("POINTS") => {
                npts = n(1)?;
                Some((w[2].to_string(), npts * 3 * size(w[2])?))
            }
            Some("VERTICES") | Some("LINES") => Some(("int".into(), n(2)? * 4)),
            Some("POINT_DATA") | Some("CELL_DATA") => {
                npts = n(1)?;
                None
            }
            Some("LOOKUP_TABLE") => {
                let sc: Vec<&str> = lines
                    .last()
                    .map(|l: &String| l.split_whitespace().collect())?;
                let nc = sc.get(3).and_then(|x| x.parse::<usize>().ok()).unwrap_or(1);
                Some((sc[2].to_string(), npts * nc * size(sc[2])?))
            }
            Some("SCALARS") | Some("FIELD") | Some("#") | Some("vtk") | Some("BINARY")
            | Some("DATASET") => None,
            _ if w.len() == 4 => Some((w[3].to_string(), n(1)? * n(2)? * size(w[3])?)),
            _ => return None,
        };
        lines.push(line);
    }
    Some((lines, blocks))
}

/// Same text and integer data, float values within 4 ulp (relative 5e-7).
fn vtk_close(ours: &[u8], real: &[u8]) -> Result<(), String> {
    let (Some((la, ba)), Some((lb, bb))) = (vtk_blocks(ours), vtk_blocks(real)) else {
        return Err("not a legacy VTK file".into());
    };
    if la != lb || ba.len() != bb.len() {
        return Err("VTK structure differs".into());
    }
    for ((ta, da), (_, db)) in ba.iter().zip(&bb) {
        if ta != "float" || da.len() != db.len() {
            if da != db {
                return Err(format!("{ta} block differs"));
            }
            continue;
        }
        for (x, y) in da.chunks_exact(4).zip(db.chunks_exact(4)) {
            let f = |c: &[u8]| f32::from_be_bytes([c[0], c[1], c[2], c[3]]);
            let (a, b) = (f(x), f(y));
            if !(a.is_finite() && (a - b).abs() <= 5e-7 * b.abs().max(1e-30)) {
                return Err(format!("float {a} vs {b}"));
            }
        }
    }
    Ok(())
}

fn check_row(num: u32, cmd: &str) -> Vec<String> {
    let work = tmp_dir(&format!("row{num}"));
    copy_tree(&fixture_dir(), &work);
    let args: Vec<String> = cmd.split_whitespace().skip(1).map(String::from).collect();
    let exe = env!("CARGO_BIN_EXE_isph");
    let res = std::process::Command::new(exe)
        .arg("measuretool")
        .args(&args)
        .current_dir(&work)
        .output()
        .expect("run isph");
    let mut problems = Vec::new();
    if !res.status.success() {
        problems.push(format!(
            "exit {:?}: {}",
            res.status.code(),
            String::from_utf8_lossy(&res.stdout)
        ));
        return problems;
    }
    let mut n = 0;
    for base in output_bases(cmd) {
        let (dir, stem) = base.rsplit_once('/').unwrap_or((".", &base));
        let Ok(rd) = std::fs::read_dir(work.join(dir)) else {
            problems.push(format!("{dir}: no output folder"));
            continue;
        };
        for e in rd.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if !name.starts_with(&format!("{stem}_")) {
                continue;
            }
            n += 1;
            let rel = format!("{dir}/{name}");
            let ours = std::fs::read(e.path()).unwrap();
            let Ok(real) = std::fs::read(fixture_dir().join(&rel)) else {
                problems.push(format!("{rel}: not in the fixture"));
                continue;
            };
            if ours == real {
                continue;
            }
            let tolerated = name.ends_with(".vtk") && !name.contains("Def.vtk");
            match (tolerated, vtk_close(&ours, &real)) {
                (true, Ok(())) => {
                    eprintln!("row {num}: {rel} within 4 ulp (float summation order)")
                }
                (_, Err(e)) => problems.push(format!("{rel}: {e}")),
                (false, Ok(())) => problems.push(format!("{rel}: bytes differ")),
            }
        }
    }
    if n == 0 {
        problems.push("no output file".into());
    }
    // Every real output of this command must have been produced.
    for base in output_bases(cmd) {
        let (dir, stem) = base.rsplit_once('/').unwrap_or((".", &base));
        if let Ok(rd) = std::fs::read_dir(fixture_dir().join(dir)) {
            for e in rd.flatten() {
                let name = e.file_name().to_string_lossy().into_owned();
                if name.starts_with(&format!("{stem}_")) && !work.join(dir).join(&name).is_file() {
                    problems.push(format!("{dir}/{name}: not produced"));
                }
            }
        }
    }
    // The configuration lines must be the real tool's.
    let log = String::from_utf8_lossy(&res.stdout);
    if let Some(real) = log_of(num) {
        let pick = |t: &str| -> Vec<String> {
            t.lines()
                .filter(|l| l.starts_with("Config") || l.starts_with("Automatic"))
                .map(String::from)
                .collect()
        };
        if pick(&log) != pick(&real) {
            problems.push(format!("console differs:\n{log}"));
        }
    }
    let _ = std::fs::remove_dir_all(&work);
    problems
}

fn log_of(num: u32) -> Option<String> {
    let prefix = format!("{num:02}_");
    let e = std::fs::read_dir(fixture_dir().join("logs"))
        .ok()?
        .flatten()
        .find(|e| e.file_name().to_string_lossy().starts_with(&prefix))?;
    std::fs::read_to_string(e.path()).ok()
}

#[test]
fn every_measuretool_row_matches_the_real_tool() {
    let rows = rows();
    assert!(rows.len() >= 4, "README rows not parsed: {}", rows.len());
    let mut failures = Vec::new();
    for (num, cmd) in &rows {
        for p in check_row(*num, cmd) {
            failures.push(format!("row {num}: {p}"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

fn run(args: &[&str], cwd: &Path) -> (i32, String) {
    let r = std::process::Command::new(env!("CARGO_BIN_EXE_isph"))
        .arg("measuretool")
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("run isph");
    (
        r.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&r.stdout).into_owned(),
    )
}

#[test]
fn bad_input_gives_messages_and_exit_1() {
    let t = tmp_dir("bad");
    let data = fixture_dir().join("real_dambreak2d");
    let d = data.to_string_lossy().into_owned();
    std::fs::create_dir_all(t.join("nohead")).unwrap();
    std::fs::copy(data.join("Part_0005.bi4"), t.join("nohead/Part_0005.bi4")).unwrap();
    let cases: [(&[&str], &str); 4] = [
        (
            &[
                "-dirdata",
                "nohead",
                "-first:5",
                "-pointsdef:pt=0:0:0",
                "-savecsv",
                "o/A",
            ],
            "Header file of simulation data not found.",
        ),
        (
            &[
                "-dirdata",
                &d,
                "-first:5",
                "-pointsdef:pt=0:0:0",
                "-vars:+nosuch",
                "-savecsv",
                "o/A",
            ],
            "Variable 'nosuch' is not defined",
        ),
        (
            &[
                "-dirdata",
                &d,
                "-first:5",
                "-pointsdef:pt=0:0",
                "-savecsv",
                "o/A",
            ],
            "The definition of points 'pt=0:0' is invalid.",
        ),
        (
            &[
                "-dirdata",
                &d,
                "-first:5",
                "-pointsdef:ptels[x=0:1]",
                "-savecsv",
                "o/A",
            ],
            "The definition of points",
        ),
    ];
    for (args, msg) in cases {
        let (code, out) = run(args, &t);
        assert_eq!(code, 1, "{args:?}: {out}");
        assert!(out.contains(&format!("Text: {msg}")), "{args:?}: {out}");
    }
    let _ = std::fs::remove_dir_all(&t);
}
