//! `cargo run --release -p gencase_compat --example gencase -- <Name_Def.xml> [out.xml]`:
//! generates a case, prints the log and the time, optionally writes Case.xml.

use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let Some(def) = args.get(1) else {
        eprintln!("usage: gencase <Name_Def.xml> [out.xml]");
        std::process::exit(2);
    };
    let t = Instant::now();
    match gencase_compat::generate(std::path::Path::new(def), &Default::default()) {
        Ok(g) => {
            let dt = t.elapsed();
            print!("{}", g.log_text());
            println!(
                "\nGenerated {} particles in {:.3} s",
                g.np(),
                dt.as_secs_f64()
            );
            if let Some(out) = args.get(2) {
                if let Err(e) = std::fs::write(out, &g.case_xml) {
                    eprintln!("cannot write {out}: {e}");
                    std::process::exit(1);
                }
            }
        }
        Err(e) => {
            eprintln!("*** Exception: {e}");
            std::process::exit(1);
        }
    }
}
