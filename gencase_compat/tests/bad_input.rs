//! Bad definitions must fail with an error naming the file, the row, the element and what was
//! expected — never a panic, never silently ignored.

use gencase_compat::{generate, GenCaseError, Options};
use std::path::PathBuf;

const HEAD: &str = r#"<?xml version="1.0" encoding="UTF-8" ?>
<case>
    <casedef>
        <constantsdef>
            <gravity x="0" y="0" z="-9.81" />
            <rhop0 value="1000" />
            <hswl value="0" auto="true" />
            <gamma value="7" />
            <coefsound value="20" />
            <coefh value="1.0" />
            <cflnumber value="0.2" />
        </constantsdef>
        <mkconfig boundcount="240" fluidcount="9" />
        <geometry>
            <definition dp="0.1">
                <pointmin x="0" y="0" z="0" />
                <pointmax x="POINTMAX" y="1" z="1" />
            </definition>
            <commands>
                <mainlist>
                    <setmkfluid mk="0" />
"#;
const TAIL: &str = r#"                </mainlist>
            </commands>
        </geometry>
    </casedef>
    <execution>
        <parameters>
            <parameter key="TimeMax" value="1" />
        </parameters>
    </execution>
</case>
"#;
/// Row of the first command line (HEAD has 21 lines).
const FIRST_ROW: usize = 22;

fn run(
    name: &str,
    body: &str,
    pointmax: &str,
) -> Result<gencase_compat::GeneratedCase, GenCaseError> {
    let dir = std::env::temp_dir().join(format!("gencase_bad_{}_{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path: PathBuf = dir.join(format!("{name}_Def.xml"));
    std::fs::write(
        &path,
        format!("{}{}{}", HEAD.replace("POINTMAX", pointmax), body, TAIL),
    )
    .unwrap();
    let r = generate(&path, &Options::default());
    let _ = std::fs::remove_dir_all(&dir);
    r
}

const BOX: &str = r#"                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="0" y="0" z="0" />
                        <size x="0.5" y="0.5" z="0.5" />
                    </drawbox>
"#;

fn expect_err(name: &str, body: &str, pointmax: &str, row: usize, element: &str, text: &str) {
    let e = match run(name, body, pointmax) {
        Ok(_) => panic!("{name}: expected an error"),
        Err(e) => e,
    };
    let msg = e.to_string();
    println!("{name}: {msg}");
    assert!(
        e.file
            .to_string_lossy()
            .ends_with(&format!("{name}_Def.xml")),
        "{name}: file in {msg}"
    );
    assert_eq!(e.line, row, "{name}: row in {msg}");
    assert_eq!(e.element, element, "{name}: element in {msg}");
    assert!(msg.contains(text), "{name}: '{text}' not in {msg}");
}

#[test]
fn good_minimal_case_works() {
    let g = run("good", BOX, "1").expect("minimal case");
    assert_eq!(g.np(), 216);
}

#[test]
fn unknown_command() {
    expect_err(
        "unkcmd",
        "                    <drawfoo x=\"1\" />\n",
        "1",
        FIRST_ROW,
        "drawfoo",
        "unknown command <drawfoo>",
    );
}

#[test]
fn unknown_attribute() {
    let body = BOX.replace("<drawbox>", "<drawbox colour=\"red\">");
    expect_err(
        "unkattr",
        &body,
        "1",
        FIRST_ROW,
        "drawbox",
        "unknown attribute 'colour'",
    );
}

#[test]
fn malformed_number() {
    let body = BOX.replace("<size x=\"0.5\"", "<size x=\"0.5.1\"");
    expect_err(
        "badnum",
        &body,
        "1",
        FIRST_ROW + 3,
        "size",
        "'0.5.1' is not a number",
    );
}

#[test]
fn malformed_expression() {
    let body = BOX.replace("<size x=\"0.5\"", "<size x=\"#(0.5+\"");
    expect_err(
        "badexpr",
        &body,
        "1",
        FIRST_ROW + 3,
        "size",
        "attribute 'x'",
    );
}

#[test]
fn unknown_variable() {
    let body = BOX.replace("<size x=\"0.5\"", "<size x=\"#Width/2\"");
    expect_err(
        "unkvar",
        &body,
        "1",
        FIRST_ROW + 3,
        "size",
        "unknown variable 'Width'",
    );
}

#[test]
fn missing_stl() {
    expect_err(
        "nostl",
        "                    <drawfilestl file=\"nothere.stl\" />\n",
        "1",
        FIRST_ROW,
        "drawfilestl",
        "not found",
    );
}

#[test]
fn no_particles() {
    let body = BOX.replace("<point x=\"0\"", "<point x=\"5\"");
    expect_err("noparts", &body, "1", 19, "commands", "no particles");
}

#[test]
fn pointmin_above_pointmax() {
    expect_err("minmax", BOX, "-1", 17, "pointmax", "is above pointmax");
}

#[test]
fn malformed_xml() {
    let e = run("badxml", "                    <drawbox>\n", "1").unwrap_err();
    assert!(
        e.to_string().contains("malformed XML") || e.to_string().contains("not closed"),
        "{e}"
    );
}

#[test]
fn unknown_list() {
    expect_err(
        "unklist",
        "                    <runlist name=\"nope\" />\n",
        "1",
        FIRST_ROW,
        "runlist",
        "unknown list 'nope'",
    );
}

#[test]
fn fillvoidpoint_fills_a_closed_tank() {
    let body = r#"                    <setmkbound mk="0" />
                    <drawbox>
                        <boxfill>all</boxfill>
                        <point x="0" y="0" z="0" />
                        <size x="0.5" y="0.5" z="0.5" />
                    </drawbox>
                    <setmkfluid mk="0" />
                    <mksave />
                    <fillvoidpoint x="0.25" y="0.25" z="0.25" />
                    <mkload />
"#;
    let g = run("fillpoint", body, "1").expect("fillvoidpoint case");
    let fluid: usize = g
        .blocks
        .iter()
        .filter(|b| b.kind == gencase_compat::BlockKind::Fluid)
        .map(|b| b.count)
        .sum();
    assert_eq!(fluid, 64);
    assert_eq!(g.np(), 216);
}
