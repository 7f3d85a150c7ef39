//! Robustness: mutated fixture definitions (numbers replaced by extreme or invalid values) must give
//! `Ok` or `Err`, never a panic.

use gencase_compat::{generate, Options};

const VALUES: [&str; 8] = ["0", "-1", "1e300", "-1e300", "nan", "1e-300", "abc", "#1/0"];

#[test]
fn mutated_fixtures_do_not_panic() {
    let root = gencase_compat::shared_dir().join("fixtures/gencase");
    let Ok(rd) = std::fs::read_dir(&root) else {
        return;
    };
    let tmp = std::env::temp_dir().join(format!("gencase_nopanic_{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let mut runs = 0;
    let mut dirs: Vec<_> = rd
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.is_dir())
        .collect();
    dirs.sort();
    for d in dirs {
        let name = d.file_name().unwrap().to_string_lossy().to_string();
        let Ok(src) = std::fs::read_to_string(d.join(format!("{name}_Def.xml"))) else {
            continue;
        };
        for f in std::fs::read_dir(&d).unwrap().filter_map(|e| e.ok()) {
            if f.path().extension().is_some_and(|x| x == "stl") {
                let _ = std::fs::copy(f.path(), tmp.join(f.file_name()));
            }
        }
        // Mutate the k-th quoted numeric attribute value inside <geometry> and <constantsdef>.
        let positions: Vec<usize> = src
            .match_indices("=\"")
            .map(|(i, _)| i + 2)
            .filter(|&i| {
                src[i..]
                    .chars()
                    .next()
                    .is_some_and(|c| c.is_ascii_digit() || c == '-')
            })
            .collect();
        for (n, &p) in positions.iter().enumerate().step_by(3) {
            let end = p + src[p..].find('"').unwrap_or(0);
            let v = VALUES[n % VALUES.len()];
            let mutated = format!("{}{}{}", &src[..p], v, &src[end..]);
            let path = tmp.join(format!("{name}_Def.xml"));
            std::fs::write(&path, mutated).unwrap();
            let r = std::panic::catch_unwind(|| generate(&path, &Options::default()));
            assert!(r.is_ok(), "panic in {name} with value {v} at byte {p}");
            runs += 1;
        }
    }
    let _ = std::fs::remove_dir_all(&tmp);
    println!("{runs} mutated definitions, no panic");
}
