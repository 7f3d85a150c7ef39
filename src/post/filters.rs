//! Particle filters of PartVTK (`-onlytype`, `-onlymk`, `-onlyid`, `-onlypos`, `-onlyvel`).
//! A particle is written when it passes every filter given; particles keep file order.

use crate::cli::args::{parse_ranges, parse_sign_list};

/// Bits of the type mask, by particle type (0 fixed, 1 moving, 2 floating, 3 fluid).
const ALL_TYPES: u8 = 0b1111;

/// The filter state that applies to one output.
#[derive(Debug, Clone, PartialEq)]
pub struct Filters {
    /// Bit `t` set: particles of type `t` pass.
    pub types: u8,
    /// Inclusive Idp ranges.
    pub ids: Option<Vec<(u64, u64)>>,
    /// Inclusive mk ranges.
    pub mks: Option<Vec<(u64, u64)>>,
    /// Inclusive box (min, max).
    pub pos: Option<([f64; 3], [f64; 3])>,
    /// Speed range (min, max).
    pub vel: Option<(f64, f64)>,
}

impl Default for Filters {
    fn default() -> Self {
        Self {
            types: ALL_TYPES,
            ids: None,
            mks: None,
            pos: None,
            vel: None,
        }
    }
}

/// The per-particle data a filter looks at.
pub struct FilterInput<'a> {
    /// Idp of every particle.
    pub idp: &'a [u32],
    /// Type of every particle.
    pub types: &'a [u8],
    /// Mk of every particle.
    pub mks: &'a [u16],
    /// Position of every particle.
    pub pos: &'a [[f32; 3]],
    /// Velocity of every particle.
    pub vel: &'a [[f32; 3]],
}

impl Filters {
    /// Applies `-onlytype:<list>` (`±all, ±bound, ±fixed, ±moving, ±floating, ±fluid`).
    pub fn set_types(&mut self, list: &str) -> Result<(), String> {
        for it in parse_sign_list(list) {
            let bits = match it.name.to_ascii_lowercase().as_str() {
                "all" => ALL_TYPES,
                "bound" => 0b0111,
                "fixed" => 0b0001,
                "moving" => 0b0010,
                "floating" => 0b0100,
                "fluid" => 0b1000,
                _ => return Err(format!("Type of particle '{}' is invalid.", it.name)),
            };
            if it.add {
                self.types |= bits;
            } else {
                self.types &= !bits;
            }
        }
        Ok(())
    }

    /// Applies `-onlyid:<ranges>`.
    pub fn set_ids(&mut self, list: &str) -> Result<(), String> {
        self.ids = Some(
            parse_ranges(list).ok_or_else(|| format!("The list of Idp '{list}' is invalid."))?,
        );
        Ok(())
    }

    /// Applies `-onlymk:<ranges>`.
    pub fn set_mks(&mut self, list: &str) -> Result<(), String> {
        self.mks =
            Some(parse_ranges(list).ok_or_else(|| format!("The list of mk '{list}' is invalid."))?);
        Ok(())
    }

    /// Applies `-onlypos:xmin:ymin:zmin:xmax:ymax:zmax`.
    pub fn set_pos(&mut self, args: &[String]) -> Result<(), String> {
        let v: Option<Vec<f64>> = args.iter().map(|a| a.trim().parse().ok()).collect();
        match v.as_deref() {
            Some([a, b, c, d, e, f]) => {
                self.pos = Some(([*a, *b, *c], [*d, *e, *f]));
                Ok(())
            }
            _ => Err("The limits of -onlypos are invalid.".into()),
        }
    }

    /// Applies `-onlyvel:vmin:vmax`.
    pub fn set_vel(&mut self, args: &[String]) -> Result<(), String> {
        let v: Option<Vec<f64>> = args.iter().map(|a| a.trim().parse().ok()).collect();
        match v.as_deref() {
            Some([a, b]) => {
                self.vel = Some((*a, *b));
                Ok(())
            }
            _ => Err("The limits of -onlyvel are invalid.".into()),
        }
    }

    /// Indices of the particles that pass, in file order.
    pub fn select(&self, d: &FilterInput<'_>) -> Vec<usize> {
        let inr = |r: &[(u64, u64)], v: u64| r.iter().any(|&(a, b)| v >= a && v <= b);
        (0..d.idp.len())
            .filter(|&i| {
                let t = d.types.get(i).copied().unwrap_or(3);
                if self.types & (1 << t.min(3)) == 0 {
                    return false;
                }
                if let Some(r) = &self.ids {
                    if !inr(r, u64::from(d.idp[i])) {
                        return false;
                    }
                }
                if let Some(r) = &self.mks {
                    if !inr(r, u64::from(d.mks.get(i).copied().unwrap_or(0))) {
                        return false;
                    }
                }
                if let Some((lo, hi)) = &self.pos {
                    let p = d.pos.get(i).copied().unwrap_or([0.0; 3]);
                    if (0..3).any(|c| f64::from(p[c]) < lo[c] || f64::from(p[c]) > hi[c]) {
                        return false;
                    }
                }
                if let Some((lo, hi)) = self.vel {
                    let v = d.vel.get(i).copied().unwrap_or([0.0; 3]);
                    let s = v
                        .iter()
                        .map(|&x| f64::from(x) * f64::from(x))
                        .sum::<f64>()
                        .sqrt();
                    if s < lo || s > hi {
                        return false;
                    }
                }
                true
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn type_and_id_filters() {
        let mut f = Filters::default();
        f.set_types("-all,+fluid").unwrap();
        f.set_ids("1-5").unwrap();
        let idp = [0, 1, 2, 9];
        let types = [0, 3, 3, 3];
        let z = [[0.0f32; 3]; 4];
        let d = FilterInput {
            idp: &idp,
            types: &types,
            mks: &[1; 4],
            pos: &z,
            vel: &z,
        };
        assert_eq!(f.select(&d), vec![1, 2]);
        assert!(f.set_types("+water").is_err());
    }
}
