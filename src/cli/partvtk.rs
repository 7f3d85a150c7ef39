//! `isph partvtk` and `isph partvtkout`: command-line entry points of the PartVTK-compatible
//! tools. Errors are printed as DualSPHysics prints its exceptions and give exit code 1.
//! Console writes ignore failures (a closed pipe, as in `isph partvtk … | head`, must not
//! turn a finished conversion into a panic).

use crate::post::{partvtk, partvtkout, PostResult};
use std::io::Write;

fn finish(name: &str, out: &mut dyn Write, r: PostResult<()>) -> i32 {
    match r {
        Ok(()) => {
            let _ = writeln!(out, "\nFinished execution (code=0).");
            let _ = out.flush();
            0
        }
        Err(e) => {
            let _ = writeln!(out, "{}", e.report());
            let _ = out.flush();
            let _ = writeln!(std::io::stderr(), "{name}: {}", e.text);
            1
        }
    }
}

/// `isph partvtk <options>` (PartVTK v5.4 options); returns the exit code.
pub fn partvtk_main(args: &[String]) -> i32 {
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "isph partvtk (compatible with PartVTK v5.4)\n");
    let r = partvtk::run(args, &mut out);
    finish("partvtk", &mut out, r)
}

/// `isph partvtkout <options>` (PartVTKOut v5.4 options); returns the exit code.
pub fn partvtkout_main(args: &[String]) -> i32 {
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "isph partvtkout (compatible with PartVTKOut v5.4)\n");
    let r = partvtkout::run(args, &mut out);
    finish("partvtkout", &mut out, r)
}
