//! Command lines: `isph <subcommand>` and the DualSPHysics tool names (argv[0] dispatch).

pub mod args;
pub mod partvtk;

/// Entry point of the binary; returns the process exit code.
pub fn main() -> i32 {
    eprintln!("isph: not built yet");
    1
}
