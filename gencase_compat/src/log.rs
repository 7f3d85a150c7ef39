//! The essential lines of the log GenCase prints (`<case>.out`), as text: domain, blocks, particle
//! summary, depth / speed of sound, limits and warnings. Timing and memory lines are omitted.

use crate::case_xml_out::range_list;
use crate::expr::fmt_g as g;
use crate::{BlockKind, GeneratedCase};

fn thousands(n: usize) -> String {
    let s = n.to_string();
    let mut out = String::new();
    for (i, c) in s.chars().enumerate() {
        if i > 0 && (s.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

fn p3(p: [f64; 3]) -> String {
    format!("({},{},{})", g(p[0]), g(p[1]), g(p[2]))
}

/// Build the log text.
pub fn log_text(gc: &GeneratedCase) -> String {
    let d = &gc.domain;
    let c = &gc.constants;
    let mut s = String::new();
    s.push_str(&format!(
        "Case limits: {} - {}\n",
        p3(d.origin),
        p3(d.pointmax)
    ));
    s.push_str(&format!("Distance between points (Dp): {}\n", g(d.dp)));
    if let Some(r) = d.pointref {
        // GenCase abbreviates a reference with equal components (CaseDambreakVal2D: "(x): 0").
        if r[0] == r[1] && r[1] == r[2] {
            s.push_str(&format!("Reference position (x): {}\n", g(r[0])));
        } else {
            s.push_str(&format!("Reference position: {}\n", p3(r)));
        }
    }
    s.push_str(&format!(
        "Case domain: (0,0,0)-({},{},{})\n",
        d.n[0] - 1,
        d.n[1] - 1,
        d.n[2] - 1
    ));
    s.push_str(&format!(
        "Domain points: {} x {} x {} = {}\n\n",
        d.n[0],
        d.n[1],
        d.n[2],
        thousands(d.len())
    ));
    s.push_str("List of Points:\n");
    let kinds = [
        (BlockKind::Fixed, "Fixed-Boundary", "Fixed...."),
        (BlockKind::Moving, "Moving-Boundary", "Moving..."),
        (BlockKind::Floating, "Floating-Boundary", "Floating."),
        (BlockKind::Fluid, "Fluid", "Fluid...."),
    ];
    for (i, b) in gc.blocks.iter().enumerate() {
        if i == 0 || gc.blocks[i - 1].kind != b.kind {
            let k = kinds
                .iter()
                .find(|k| k.0 == b.kind)
                .map(|k| k.1)
                .unwrap_or("");
            s.push_str(&format!("Points -> {k} particles:\n"));
        }
        s.push_str(&format!(
            "  block[{:3}] (mk:{:3}): {:6}  --> {:7}\n",
            i, b.mk, b.count, b.count
        ));
    }
    s.push_str("\nParticle summary:\n");
    for (k, _, label) in kinds {
        let bs: Vec<_> = gc.blocks.iter().filter(|b| b.kind == k).collect();
        if bs.is_empty() {
            s.push_str(&format!("  {label}: 0\n"));
            continue;
        }
        let n: usize = bs.iter().map(|b| b.count).sum();
        let mks: Vec<u32> = bs.iter().map(|b| b.mk).collect();
        s.push_str(&format!(
            "  {label}: {}  id:({}-{})   MKs:{} ({})\n",
            thousands(n),
            bs[0].begin,
            bs[0].begin + n - 1,
            mks.len(),
            range_list(&mks)
        ));
    }
    let (fx, mv, ft, fl) = (
        gc.count(BlockKind::Fixed),
        gc.count(BlockKind::Moving),
        gc.count(BlockKind::Floating),
        gc.count(BlockKind::Fluid),
    );
    let nb = |k: BlockKind| gc.blocks.iter().filter(|b| b.kind == k).count();
    s.push_str(&format!(
        "\nTotal particles: {} (bound={} (fx={} mv={} ft={}) fluid={})\n",
        thousands(gc.np()),
        fx + mv + ft,
        fx,
        mv,
        ft,
        fl
    ));
    s.push_str(&format!(
        "Total MK blocks: {} (bound={} (fx={} mv={} ft={}) fluid={})\n\n",
        gc.blocks.len(),
        nb(BlockKind::Fixed) + nb(BlockKind::Moving) + nb(BlockKind::Floating),
        nb(BlockKind::Fixed),
        nb(BlockKind::Moving),
        nb(BlockKind::Floating),
        nb(BlockKind::Fluid)
    ));
    let auto = if !c.hswl_auto {
        "(fixed)"
    } else if ft > 0 {
        "(automatic from the height of water+floating bodies)"
    } else {
        "(automatic)"
    };
    s.push_str(&format!("Maximum depth: {} {auto}\n", g(c.hswl)));
    let a = |b: bool| if b { "(automatic)" } else { "(fixed)" };
    s.push_str(&format!(
        "Speed of system: {} {}\n",
        g(c.speedsystem),
        a(c.speedsystem_auto)
    ));
    if c.speedsound_auto {
        let gm = crate::constants::gmag(c.gravity);
        s.push_str("Speed of sound: max(coefsound*speedsystem,10*sqrt(g*depth))\n");
        s.push_str(&format!(
            "Speed of sound: {} max({},{})\n",
            g(c.speedsound),
            g(c.coefsound * c.speedsystem),
            g(10.0 * (gm * c.hswl).sqrt())
        ));
    }
    s.push_str(&format!(
        "Speed of sound: {} {}\n\n",
        g(c.speedsound),
        a(c.speedsound_auto)
    ));
    s.push_str(&format!("Coefh:{:.6} (hdp:{:.6})\n\n", c.coefh, c.hdp));
    s.push_str("Particle limits:\n");
    for (i, ax) in ["X", "Y", "Z"].iter().enumerate() {
        s.push_str(&format!(
            "  {ax} range: {} to {} [m]\n",
            g(gc.case_pos_min[i]),
            g(gc.case_pos_max[i])
        ));
    }
    if !gc.warnings.is_empty() {
        s.push_str("\n[WARNINGS]\n");
        for (i, w) in gc.warnings.iter().enumerate() {
            s.push_str(&format!("{}. {w}\n", i + 1));
        }
    }
    s
}
