//! `isph dropin DIR`: symbolic links with DualSPHysics's binary names, so an unchanged
//! `xCase*.sh` runs our tools when its `dirbin` points at DIR.

use std::path::Path;

use super::TOOL_NAMES;

pub fn main(dir: &Path) -> i32 {
    let exe = match std::env::current_exe() {
        Ok(e) => e,
        Err(e) => {
            eprintln!("*** Exception: cannot locate the isph executable: {e}");
            return 1;
        }
    };
    if let Err(e) = std::fs::create_dir_all(dir) {
        eprintln!("*** Exception: {}: {e}", dir.display());
        return 1;
    }
    for (name, _) in TOOL_NAMES {
        let link = dir.join(name);
        // Replace a stale link from an earlier build.
        let _ = std::fs::remove_file(&link);
        #[cfg(unix)]
        let made = std::os::unix::fs::symlink(&exe, &link);
        #[cfg(not(unix))]
        let made = std::fs::copy(&exe, &link).map(|_| ());
        if let Err(e) = made {
            eprintln!("*** Exception: {}: {e}", link.display());
            return 1;
        }
        println!("{} -> {}", link.display(), exe.display());
    }
    0
}
