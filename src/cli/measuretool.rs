//! `isph measuretool`: command-line entry point of the MeasureTool-compatible tool. Errors are
//! printed as DualSPHysics prints its exceptions and give exit code 1; console writes ignore
//! failures (a closed pipe must not turn a finished run into a panic).

use crate::post::measuretool;
use std::io::Write;

/// `isph measuretool <options>` (MeasureTool v5.4 options); returns the exit code.
pub fn main(args: &[String]) -> i32 {
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "isph measuretool (compatible with MeasureTool v5.4)\n");
    let t0 = std::time::Instant::now();
    match measuretool::run(args, &mut out) {
        Ok(()) => {
            let _ = writeln!(
                out,
                "\nTime of operation: {:.3} sec.\n\nFinished execution (code=0).",
                t0.elapsed().as_secs_f64()
            );
            let _ = out.flush();
            0
        }
        Err(e) => {
            let _ = writeln!(out, "{}", e.report());
            let _ = out.flush();
            let _ = writeln!(std::io::stderr(), "measuretool: {}", e.text);
            1
        }
    }
}
