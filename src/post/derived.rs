//! Per-particle variables PartVTK computes rather than reads: Type, Mk, Press, Mass, Vol and the
//! energies. The arithmetic (double vs float, operation order) was derived from the real tool's
//! output (fixtures/partvtk) so that the values are bit-identical, not merely close.

use super::data::{PartData, RunConsts};
use super::source::RunHead;

/// Pressure from the Tait equation of state, `B·((ρ/ρ0)^γ − 1)` in double, rounded to float
/// (bit-exact against PartVTK on every particle of the dam-break fixture).
pub fn press_eos(rhop: f32, c: &RunConsts) -> f32 {
    (c.b * ((f64::from(rhop) / c.rhop0).powf(c.gamma) - 1.0)) as f32
}

/// Particle type of every particle, from Idp ranges.
pub fn types(part: &PartData, c: &RunConsts) -> Vec<u8> {
    part.idp().iter().map(|&id| c.type_of(id)).collect()
}

/// Mk of every particle, from the Part_Head blocks.
pub fn mks(part: &PartData, head: &RunHead) -> Vec<u16> {
    part.idp().iter().map(|&id| head.mk_of(id)).collect()
}

/// Pressure of every particle: the file's `Press` array when there is one (it replaces the
/// EOS, as ISPH output relies on), else the EOS.
pub fn press(part: &PartData, c: &RunConsts) -> Vec<f32> {
    if let Some(p) = part.array("Press") {
        if let Some(v) = as_f32(p) {
            return v;
        }
    }
    part.f32s("Rhop").iter().map(|&r| press_eos(r, c)).collect()
}

/// Mass of every particle: the file's `Mass` array, else MassBound/MassFluid by type.
pub fn mass(part: &PartData, c: &RunConsts, types: &[u8]) -> Vec<f32> {
    if let Some(m) = part.array("Mass") {
        if let Some(v) = as_f32(m) {
            return v;
        }
    }
    let (mb, mf) = (c.mass_bound as f32, c.mass_fluid as f32);
    types
        .iter()
        .map(|&t| if t == 3 { mf } else { mb })
        .collect()
}

fn as_f32(a: &super::data::ArrayData) -> Option<Vec<f32>> {
    use super::data::ArrayData as A;
    match a {
        A::F32(v) => Some(v.clone()),
        A::F64(v) => Some(v.iter().map(|&x| x as f32).collect()),
        _ => None,
    }
}

/// Volume `mass / ρ` in float.
pub fn vol(mass: f32, rhop: f32) -> f32 {
    mass / rhop
}

/// Energies of one particle: kinetic, potential, internal and their sum.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Energy {
    /// ½ m v² (float arithmetic).
    pub kin: f32,
    /// −m g·(x − x0) (double arithmetic, rounded).
    pub pot: f32,
    /// Elastic energy of the Tait EOS (double arithmetic, rounded).
    pub int: f32,
    /// kin + pot + int (float).
    pub tot: f32,
}

/// Energies of a fluid particle (PartVTK writes zeros for the other types).
///
/// The internal energy is `m·B/(ρ0(γ−1))·(1 + (γ−1)y^γ − γy^(γ−1))` with `y = ρ0/ρ`, which
/// reproduces PartVTK bit for bit for ρ > ρ0; for ρ slightly below ρ0 the real tool's rounding
/// differs in the last bits (the value is ~1e-9 J there).
pub fn energy(
    mass: f32,
    pos: [f32; 3],
    vel: [f32; 3],
    rhop: f32,
    c: &RunConsts,
    zero: [f64; 3],
) -> Energy {
    let v2 = vel[0] * vel[0] + vel[1] * vel[1] + vel[2] * vel[2];
    let kin = 0.5f32 * mass * v2;
    let g = c.gravity.map(f64::from);
    let d = [
        f64::from(pos[0]) - zero[0],
        f64::from(pos[1]) - zero[1],
        f64::from(pos[2]) - zero[2],
    ];
    let pot = (f64::from(mass) * -(g[0] * d[0] + g[1] * d[1] + g[2] * d[2])) as f32;
    let gm = c.gamma;
    let y = c.rhop0 / f64::from(rhop);
    let int = (f64::from(mass)
        * (c.b / (c.rhop0 * (gm - 1.0)))
        * (1.0 + (gm - 1.0) * y.powf(gm) - gm * y.powf(gm - 1.0))) as f32;
    Energy {
        kin,
        pot,
        int,
        tot: kin + pot + int,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eos_matches_fixture_value() {
        let c = RunConsts {
            b: 1115537.125,
            rhop0: 1000.0,
            gamma: 7.0,
            ..RunConsts::default()
        };
        assert_eq!(press_eos(1000.412841796875, &c), 3227.77783203125);
    }

    #[test]
    fn energy_matches_fixture_values() {
        let c = RunConsts {
            b: 1115537.125,
            rhop0: 1000.0,
            gamma: 7.0,
            gravity: [0.0, 0.0, -9.8100004196167],
            ..RunConsts::default()
        };
        let m = 0.1f32;
        let e = energy(
            m,
            [0.011971844360232353, 0.0, 0.012626081705093384],
            [-0.005942282732576132, 0.0, 0.02159290201961994],
            1000.6107788085938,
            &c,
            [0.0; 3],
        );
        assert_eq!(e.kin, 2.5078206817852333e-05);
        assert_eq!(e.pot, 0.012386186979711056);
        assert_eq!(e.int, 0.0001451796997571364);
        assert_eq!(e.tot, 0.01255644578486681);
    }
}
