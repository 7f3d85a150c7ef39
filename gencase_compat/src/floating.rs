//! Floating bodies (gencase.md §10.2): massbody, masspart, centre and inertia computed from the final
//! particles of the block unless given.

#![allow(clippy::needless_range_loop)] // index loops read like the matrix formulas

use crate::constants::Constants;
use crate::error::Result;
use crate::read::Ctx;
use crate::xml::Element;
use crate::{Block, BlockKind};

/// The computed properties of one floating block.
#[derive(Debug, Clone, PartialEq)]
pub struct FloatingData {
    /// Type-relative mk.
    pub mkbound: u32,
    /// Global mk.
    pub mk: u32,
    /// First Idp.
    pub begin: usize,
    /// Particles.
    pub count: usize,
    /// Body mass.
    pub massbody: f64,
    /// Particle mass (massbound).
    pub masspart: f64,
    /// Centre of mass.
    pub center: [f64; 3],
    /// Inertia tensor about the centre.
    pub inertia: [[f64; 3]; 3],
    /// Whether the inertia was given as a diagonal (`<inertia x y z>`).
    pub inertia_given_diag: bool,
    /// `property` attribute.
    pub property: Option<String>,
    /// Children copied verbatim into Case.xml (DOFs, initial/imposed velocities, forces).
    pub extra: Vec<Element>,
}

/// Compute the floating data for every floating block.
pub fn compute(
    ctx: &Ctx,
    floatings: &Element,
    blocks: &[Block],
    pos: &[[f64; 3]],
    c: &Constants,
    mkboundfirst: u32,
    dim: usize,
) -> Result<Vec<FloatingData>> {
    let mut out = Vec::new();
    for b in blocks.iter().filter(|b| b.kind == BlockKind::Floating) {
        let mb = b.mk - mkboundfirst;
        let Some(f) = floatings
            .active_elements()
            .find(|f| f.name == "floating" && ctx.int(f, "mkbound").ok() == Some(mb as i64))
        else {
            continue;
        };
        ctx.check_attrs(f, &["mkbound", "rhopbody", "property"])?;
        let pts = &pos[b.begin..b.begin + b.count];
        let n = b.count as f64;
        let dpd = if dim == 2 {
            c.dp * c.dp
        } else {
            c.dp * c.dp * c.dp
        };
        let massbody = match f.child("massbody") {
            Some(m) => ctx.num(m, "value")?,
            None => {
                let rho = ctx.num_opt(f, "rhopbody")?.ok_or_else(|| {
                    ctx.err(f, "missing attribute 'rhopbody' (or child <massbody>)")
                })?;
                rho * dpd * n
            }
        };
        let center = match f.child("center") {
            Some(e) => ctx.xyz(e, None)?,
            None => {
                let mut s = [0.0; 3];
                for p in pts {
                    for a in 0..3 {
                        s[a] += p[a];
                    }
                }
                [s[0] / n, s[1] / n, s[2] / n]
            }
        };
        let mut inertia_given_diag = false;
        let inertia = if let Some(e) = f.child("inertia") {
            inertia_given_diag = true;
            let d = ctx.xyz(e, None)?;
            [[d[0], 0.0, 0.0], [0.0, d[1], 0.0], [0.0, 0.0, d[2]]]
        } else if let Some(e) = f.child("inertiafull") {
            let rows: Vec<&Element> = e.active_elements().filter(|r| r.name == "values").collect();
            if rows.len() != 3 {
                return Err(ctx.err(e, "inertiafull needs three <values> rows"));
            }
            let mut m = [[0.0; 3]; 3];
            for (i, r) in rows.iter().enumerate() {
                for j in 0..3 {
                    m[i][j] = ctx.num(r, &format!("v{}{}", i + 1, j + 1))?;
                }
            }
            m
        } else {
            // Sums of the products first, times the particle mass last (GenCase's round-off:
            // the floating fixture's −5.55112e-19 off-diagonal term).
            let mp = massbody / n;
            let mut q = [[0.0; 3]; 3];
            for p in pts {
                let d = [p[0] - center[0], p[1] - center[1], p[2] - center[2]];
                q[0][0] += d[1] * d[1] + d[2] * d[2];
                q[1][1] += d[0] * d[0] + d[2] * d[2];
                q[2][2] += d[0] * d[0] + d[1] * d[1];
                q[0][1] += d[0] * d[1];
                q[0][2] += d[0] * d[2];
                q[1][2] += d[1] * d[2];
            }
            let mut s = [[0.0; 3]; 3];
            for i in 0..3 {
                s[i][i] = q[i][i] * mp;
            }
            s[0][1] = 0.0 - q[0][1] * mp;
            s[0][2] = 0.0 - q[0][2] * mp;
            s[1][2] = 0.0 - q[1][2] * mp;
            s[1][0] = s[0][1];
            s[2][0] = s[0][2];
            s[2][1] = s[1][2];
            s
        };
        let extra = f
            .active_elements()
            .filter(|e| {
                !["massbody", "masspart", "center", "inertia", "inertiafull"]
                    .contains(&e.name.as_str())
            })
            .cloned()
            .collect();
        out.push(FloatingData {
            mkbound: mb,
            mk: b.mk,
            begin: b.begin,
            count: b.count,
            massbody,
            masspart: c.massbound,
            center,
            inertia,
            inertia_given_diag,
            property: f.attr("property").map(str::to_string),
            extra,
        });
    }
    Ok(out)
}
