//! `isph compare DIR_A DIR_B [-out DIR] [-exp FILE]`: writes `DIR/report.md` and its plots.
//! Bad input is reported on stderr with exit code 1, never a panic.

use crate::post::compare::{summarize, write_report, CompareOptions};
use std::path::PathBuf;

fn usage() -> i32 {
    eprintln!("usage: isph compare DIR_A DIR_B [-out DIR] [-exp FILE]");
    1
}

/// Entry point; returns the exit code.
pub fn main(args: &[String]) -> i32 {
    let mut dirs = Vec::new();
    let mut opt = CompareOptions {
        out: PathBuf::from("."),
        exp: None,
    };
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.to_ascii_lowercase().as_str() {
            "-out" => match it.next() {
                Some(v) => opt.out = PathBuf::from(v),
                None => return usage(),
            },
            "-exp" => match it.next() {
                Some(v) => opt.exp = Some(PathBuf::from(v)),
                None => return usage(),
            },
            s if s.starts_with('-') => return usage(),
            _ => dirs.push(PathBuf::from(a)),
        }
    }
    let [a, b] = dirs.as_slice() else {
        return usage();
    };
    let r = summarize(a)
        .and_then(|sa| summarize(b).map(|sb| (sa, sb)))
        .and_then(|(sa, sb)| write_report(&sa, &sb, &opt));
    match r {
        Ok(text) => {
            print!("{text}");
            println!(
                "\nReport written to {}",
                opt.out.join("report.md").display()
            );
            0
        }
        Err(e) => {
            eprintln!("compare: {e}");
            1
        }
    }
}
