//! `isph gencase` on every real GenCase fixture folder: the command succeeds, its Case.bi4 is read
//! by `isph partvtk -filedata`, and, where the
//! fixture keeps GenCase's preview `<case>_Bound.vtk`, ours is byte-identical.

use std::path::PathBuf;

fn shared() -> PathBuf {
    std::env::var("ISPH_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|_| PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared")))
}

#[test]
fn gencase_cli_on_fixtures_writes_case_files_and_gencase_previews() {
    let root = shared().join("fixtures/gencase");
    let tmp = std::env::temp_dir().join(format!("isph_gencase_cli_{}", std::process::id()));
    let mut compared = 0;
    let mut dirs: Vec<_> = std::fs::read_dir(&root)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .collect();
    dirs.sort();
    for dir in dirs.into_iter().filter(|d| d.is_dir()) {
        let case = dir.file_name().unwrap().to_str().unwrap().to_string();
        let def = dir.join(format!("{case}_Def"));
        let out = tmp.join(&case).join(&case);
        let args: Vec<String> = vec![
            def.display().to_string(),
            out.display().to_string(),
            "-save:all".into(),
        ];
        assert_eq!(isph::cli::gencase::main(&args), 0, "{case}");
        for ext in ["xml", "bi4", "out"] {
            assert!(out.with_extension(ext).exists(), "{case}.{ext}");
        }
        // Our Case.bi4 is a valid PART for PartVTK's -filedata.
        let pv: Vec<String> = vec![
            "-filedata".into(),
            out.with_extension("bi4").display().to_string(),
            "-savevtk".into(),
            tmp.join(&case).join("check").display().to_string(),
        ];
        assert_eq!(
            isph::cli::partvtk::partvtk_main(&pv),
            0,
            "{case}: partvtk -filedata"
        );
        let real = dir.join(format!("{case}_Bound.vtk"));
        if real.exists() {
            let ours = std::fs::read(tmp.join(&case).join(format!("{case}_Bound.vtk"))).unwrap();
            assert!(
                ours == std::fs::read(&real).unwrap(),
                "{case}_Bound.vtk differs"
            );
            compared += 1;
        }
    }
    assert!(compared >= 1);
    let _ = std::fs::remove_dir_all(&tmp);
}

#[test]
fn gencase_cli_refuses_bad_arguments_without_writing() {
    let tmp = std::env::temp_dir().join(format!("isph_gencase_bad_{}", std::process::id()));
    let out = tmp.join("X");
    let args = vec!["/no/such/Case_Def".to_string(), out.display().to_string()];
    assert_eq!(isph::cli::gencase::main(&args), 1);
    assert!(!tmp.exists());
}
