use super::*;
use crate::io::testutil::shared_dir;

/// Minimal JSON number-list extraction for expected.json (no JSON dependency for tests).
fn json_u64(src: &str, key: &str) -> u64 {
    let k = format!("\"{key}\":");
    let at = src.find(&k).unwrap_or_else(|| panic!("{key} missing")) + k.len();
    src[at..]
        .trim_start()
        .chars()
        .take_while(|c| c.is_ascii_digit())
        .collect::<String>()
        .parse()
        .unwrap()
}

fn json_blocks(src: &str) -> Vec<(u32, u32)> {
    let at = src.find("\"blocks_mk_count\"").unwrap();
    let rest = &src[at..];
    let end = rest
        .find("]\n ]")
        .or_else(|| rest.find("]]"))
        .map(|e| e + 2)
        .unwrap_or(rest.len());
    let nums: Vec<u32> = rest[..end]
        .split(|c: char| !c.is_ascii_digit())
        .filter(|s| !s.is_empty())
        .map(|s| s.parse().unwrap())
        .collect();
    nums.chunks(2).map(|c| (c[0], c[1])).collect()
}

#[test]
fn every_gencase_xml_matches_expected_counts() {
    let dir = shared_dir().join("fixtures/gencase");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap().flatten() {
        let case = e.file_name().to_string_lossy().into_owned();
        let xml = e.path().join(format!("{case}.xml"));
        if !xml.exists() {
            continue;
        }
        n += 1;
        let c = CaseXml::read(&xml).unwrap_or_else(|e| panic!("{e}"));
        let exp = std::fs::read_to_string(e.path().join("expected.json")).unwrap();
        let p = &c.particles;
        assert_eq!(p.np, json_u64(&exp, "np"), "{case}");
        assert_eq!(p.nb, json_u64(&exp, "bound"), "{case}");
        assert_eq!(p.nbf, json_u64(&exp, "fixed"), "{case}");
        assert_eq!(
            p.count_of(BlockKind::Moving),
            json_u64(&exp, "moving"),
            "{case}"
        );
        assert_eq!(
            p.count_of(BlockKind::Floating),
            json_u64(&exp, "floating"),
            "{case}"
        );
        assert_eq!(
            p.count_of(BlockKind::Fluid),
            json_u64(&exp, "fluid"),
            "{case}"
        );
        let blocks: Vec<(u32, u32)> = p.blocks.iter().map(|b| (b.mk, b.count)).collect();
        assert_eq!(blocks, json_blocks(&exp), "{case}");
        assert_eq!(c.case_name, case);
        assert!(c.param("TimeMax").is_some(), "{case}");
    }
    assert!(n >= 27, "{n}");
}

#[test]
fn dambreak_input_xml() {
    let p = shared_dir().join("fixtures/dsph54_dambreak2d/input/CaseDambreakVal2D.xml");
    let c = CaseXml::read(&p).unwrap();
    assert_eq!(c.particles.np, 21001);
    assert_eq!(c.constants.dp, 0.01);
    assert!(c.constants.data2d);
    assert_eq!(c.constants.data2d_posy, Some(0.0));
    assert_eq!(c.constants.gravity, [0.0, 0.0, -9.81]);
    assert_eq!(c.param("StepAlgorithm"), Some("1"));
}

#[test]
fn motion_floating_and_domain() {
    let g = shared_dir().join("fixtures/gencase");
    let m = CaseXml::read(&g.join("motion/motion.xml")).unwrap();
    let refs: Vec<_> = m.particles.blocks.iter().map(|b| b.refmotion).collect();
    assert_eq!(refs, vec![None, Some(0), Some(1), None]);
    let mx = m.motion_xml.unwrap();
    assert!(
        mx.starts_with("<motion>") && mx.ends_with("</motion>"),
        "{mx}"
    );
    let f = CaseXml::read(&g.join("floating/floating.xml")).unwrap();
    let fd = f.particles.blocks[1].floating.as_ref().unwrap();
    assert_eq!(fd.massbody, 17.6);
    assert_eq!(fd.inertia[1][1], 0.08448);
    assert_eq!(fd.center, [0.5, 0.0, 0.3]);
    let s = CaseXml::read(&g.join("simdomain/simdomain.xml")).unwrap();
    let sd = s.simulation_domain.clone().unwrap();
    assert_eq!(sd.posmin[0], "default - 10%");
    assert_eq!(sd.posmax[2], "default + 50%");
    assert_eq!(s.param("Hidden"), None);
    assert!(s.parameters.iter().any(|p| p.key == "Hidden" && !p.active));
}

#[test]
fn param_later_duplicate_wins() {
    let xml = r#"<case><execution><parameters>
        <parameter key="A" value="1"/><parameter key="A" value="2"/>
        <parameter key="A" value="3" active="false"/></parameters>
        <particles np="0" nb="0" nbf="0" mkboundfirst="10" mkfluidfirst="1"/>
        <constants><data2d value="false"/><gravity x="0" y="0" z="-9.81"/><cflnumber value="0.2"/>
        <gamma value="7"/><rhop0 value="1000"/><dp value="0.1"/><h value="0.2"/><b value="1"/>
        <massbound value="1"/><massfluid value="1"/></constants></execution></case>"#;
    let c = CaseXml::parse(xml, "t.xml", "t").unwrap();
    assert_eq!(c.param("A"), Some("2"));
}

#[test]
fn errors_name_file_line_element() {
    let xml = "<case>\n<execution>\n<parameters/>\n<particles np=\"x\" nb=\"0\" nbf=\"0\" mkboundfirst=\"1\" mkfluidfirst=\"1\"/>\n</execution></case>";
    let e = CaseXml::parse(xml, "t.xml", "t").unwrap_err().to_string();
    assert!(
        e.starts_with("t.xml: line 4: <particles>: attribute \"np\""),
        "{e}"
    );
    let e = CaseXml::parse("<case>\n<execution>\n</case>", "t.xml", "t")
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("t.xml: line 3:"), "{e}");
    let bad_order = "<case><execution><parameters/><constants/>\n<particles np=\"2\" nb=\"1\" nbf=\"1\" mkboundfirst=\"1\" mkfluidfirst=\"1\">\n<fluid mkfluid=\"0\" begin=\"0\" count=\"1\"/>\n<fixed mkbound=\"0\" begin=\"1\" count=\"1\"/></particles></execution></case>";
    let e = CaseXml::parse(bad_order, "t.xml", "t")
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("t.xml: line 4: <fixed>: expected blocks ordered"),
        "{e}"
    );
}
