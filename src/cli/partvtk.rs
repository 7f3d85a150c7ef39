//! `isph partvtk` and `isph partvtkout`: command-line entry points of the PartVTK-compatible
//! tools. Errors are printed as DualSPHysics prints its exceptions and give exit code 1.

use crate::post::{partvtk, partvtkout, PostResult};
use std::io::Write;

fn finish(name: &str, r: PostResult<()>) -> i32 {
    let _ = std::io::stdout().flush();
    match r {
        Ok(()) => {
            println!("\nFinished execution (code=0).");
            0
        }
        Err(e) => {
            let rep = e.report();
            println!("{rep}");
            eprintln!("{name}: {}", e.text);
            1
        }
    }
}

/// `isph partvtk <options>` (PartVTK v5.4 options); returns the exit code.
pub fn partvtk_main(args: &[String]) -> i32 {
    println!("isph partvtk (compatible with PartVTK v5.4)\n");
    let mut out = std::io::stdout();
    finish("partvtk", partvtk::run(args, &mut out))
}

/// `isph partvtkout <options>` (PartVTKOut v5.4 options); returns the exit code.
pub fn partvtkout_main(args: &[String]) -> i32 {
    println!("isph partvtkout (compatible with PartVTKOut v5.4)\n");
    let mut out = std::io::stdout();
    finish("partvtkout", partvtkout::run(args, &mut out))
}
