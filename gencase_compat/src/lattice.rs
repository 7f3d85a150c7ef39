//! `<definition>`: the lattice and the domain (gencase.md §6 + Errata).
//!
//! Without `pointref` the lattice origin is `pointmin` and positions are `pointmin + k·dp` (bit-exact
//! with GenCase). With `pointref` the origin moves down to the largest ref-lattice value ≤ pointmin
//! (floor). Points per axis are `floor((pointmax − origin)/dp)` with no tolerance; a 2-D case
//! (`pointmin.y == pointmax.y`) has exactly one y row.

use crate::error::Result;
use crate::read::Ctx;
use crate::xml::Element;

/// The lattice and domain.
#[derive(Debug, Clone, PartialEq)]
pub struct Domain {
    /// Inter-particle distance.
    pub dp: f64,
    /// `pointref` when given.
    pub pointref: Option<[f64; 3]>,
    /// `pointmin` as written.
    pub pointmin: [f64; 3],
    /// `pointmax` as written.
    pub pointmax: [f64; 3],
    /// Lattice origin (the adjusted pointmin, printed as "Case limits").
    pub origin: [f64; 3],
    /// Nodes per axis.
    pub n: [usize; 3],
    /// 2-D case.
    pub data2d: bool,
}

/// Largest domain GenCase-style generation accepts (nodes), to fail cleanly instead of exhausting memory.
pub const MAX_NODES: usize = 200_000_000;

impl Domain {
    /// Read `<definition>`; `dp_override` replaces its `dp` (`-dp:`).
    pub fn read(ctx: &Ctx, def: &Element, dp_override: Option<f64>) -> Result<Domain> {
        ctx.check_attrs(def, &["dp"])?;
        ctx.check_children(def, &["pointref", "pointmin", "pointmax"])?;
        let dp = match dp_override {
            Some(d) => d,
            None => ctx.num(def, "dp")?,
        };
        if !(dp > 0.0 && dp.is_finite()) {
            return Err(ctx.err(def, format!("dp must be a positive number, got {dp}")));
        }
        let pt = |name: &str| -> Result<[f64; 3]> {
            let e = ctx.child(def, name)?;
            ctx.check_attrs(e, &["x", "y", "z"])?;
            ctx.xyz(e, None)
        };
        let pointmin = pt("pointmin")?;
        let pointmax = pt("pointmax")?;
        let pointref = match def.child("pointref") {
            Some(_) => Some(pt("pointref")?),
            None => None,
        };
        let data2d = pointmin[1] == pointmax[1];
        for a in 0..3 {
            if pointmin[a] > pointmax[a] || !(pointmax[a] - pointmin[a]).is_finite() {
                let e = def.child("pointmax").unwrap_or(def);
                return Err(ctx.err(
                    e,
                    format!(
                        "pointmin.{0} = {1} is above pointmax.{0} = {2} (expected pointmin <= pointmax)",
                        ["x", "y", "z"][a],
                        pointmin[a],
                        pointmax[a]
                    ),
                ));
            }
        }
        let mut origin = pointmin;
        if let Some(r) = pointref {
            for a in 0..3 {
                if data2d && a == 1 {
                    continue;
                }
                origin[a] = r[a] + ((pointmin[a] - r[a]) / dp).floor() * dp;
            }
        }
        let mut n = [1usize; 3];
        for a in 0..3 {
            if data2d && a == 1 {
                continue;
            }
            let q = ((pointmax[a] - origin[a]) / dp).floor();
            n[a] = if q >= 1.0 { q as usize } else { 1 };
        }
        let total = n[0].checked_mul(n[1]).and_then(|x| x.checked_mul(n[2]));
        if total.is_none_or(|t| t > MAX_NODES) {
            return Err(ctx.err(
                def,
                format!("domain too large: {} x {} x {} nodes", n[0], n[1], n[2]),
            ));
        }
        Ok(Domain {
            dp,
            pointref,
            pointmin,
            pointmax,
            origin,
            n,
            data2d,
        })
    }

    /// Total nodes.
    pub fn len(&self) -> usize {
        self.n[0] * self.n[1] * self.n[2]
    }

    /// Always false (a domain has at least one node); for clippy's `len` convention.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Dimension (2 or 3).
    pub fn dim(&self) -> usize {
        if self.data2d {
            2
        } else {
            3
        }
    }

    /// Position of lattice index `k` on axis `a`.
    #[inline]
    pub fn coord(&self, a: usize, k: i64) -> f64 {
        self.origin[a] + k as f64 * self.dp
    }

    /// Lattice index of a shape limit: round half up of the double quotient (§6.3).
    #[inline]
    pub fn index_of(&self, a: usize, v: f64) -> f64 {
        ((v - self.origin[a]) / self.dp + 0.5).floor()
    }

    /// Linear node index, x slowest then y then z (the particle order of GenCase).
    #[inline]
    pub fn lin(&self, i: usize, j: usize, k: usize) -> usize {
        (i * self.n[1] + j) * self.n[2] + k
    }

    /// Inverse of [`Domain::lin`].
    #[inline]
    pub fn ijk(&self, l: usize) -> [usize; 3] {
        let k = l % self.n[2];
        let r = l / self.n[2];
        [r / self.n[1], r % self.n[1], k]
    }

    /// Node position.
    #[inline]
    pub fn pos(&self, ijk: [usize; 3]) -> [f64; 3] {
        [
            self.coord(0, ijk[0] as i64),
            if self.data2d {
                self.pointmin[1]
            } else {
                self.coord(1, ijk[1] as i64)
            },
            self.coord(2, ijk[2] as i64),
        ]
    }

    /// Clamp a float index range [lo, hi] to the domain on axis `a`; None when empty.
    pub fn clamp(&self, a: usize, lo: f64, hi: f64) -> Option<(usize, usize)> {
        let top = self.n[a] as f64 - 1.0;
        let lo = lo.max(0.0);
        let hi = hi.min(top);
        if lo > hi || hi.is_nan() || lo.is_nan() {
            None
        } else {
            Some((lo as usize, hi as usize))
        }
    }
}
