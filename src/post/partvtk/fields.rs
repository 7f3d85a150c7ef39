//! Builds the output arrays of one selection from a loaded PART: file arrays are copied with
//! their own type, computed variables are evaluated for the selected particles only.

use crate::post::data::{ArrayData, PartData, RunConsts};
use crate::post::derived;
use crate::post::forces;
use crate::post::source::RunHead;
use crate::post::vars::{Builtin, OutVar};

/// A loaded PART plus the per-particle values every output needs (type, mk, pressure, mass).
pub struct PartCtx<'a> {
    /// The PART.
    pub part: &'a PartData,
    /// Constants (Part root refined).
    pub consts: &'a RunConsts,
    /// Header (mk blocks).
    pub head: &'a RunHead,
    /// Type of every particle.
    pub types: Vec<u8>,
    /// Mk of every particle.
    pub mks: Vec<u16>,
    /// Positions (float).
    pub pos: Vec<[f32; 3]>,
    /// Reference position of the potential energy.
    pub enpotzero: [f64; 3],
}

impl<'a> PartCtx<'a> {
    /// Prepares the per-particle type and mk.
    pub fn new(
        part: &'a PartData,
        consts: &'a RunConsts,
        head: &'a RunHead,
        enpotzero: [f64; 3],
    ) -> Self {
        Self {
            part,
            consts,
            head,
            types: derived::types(part, consts),
            mks: derived::mks(part, head),
            pos: part.pos_f32(),
            enpotzero,
        }
    }
}

/// Values computed for one selection, shared by the arrays that need them.
struct Computed {
    press: Option<Vec<f32>>,
    mass: Option<Vec<f32>>,
    energy: Option<Vec<derived::Energy>>,
    forces: Option<forces::Forces>,
}

fn sel<T: Copy>(v: &[T], idx: &[usize]) -> Vec<T> {
    idx.iter().filter_map(|&i| v.get(i).copied()).collect()
}

fn pick(data: ArrayData, comp: Option<usize>) -> ArrayData {
    match comp {
        None => data,
        Some(c) => data.component(c).unwrap_or(data),
    }
}

/// The arrays of `outs` for the particles `idx`, named as written.
pub fn build(ctx: &PartCtx<'_>, idx: &[usize], outs: &[OutVar]) -> Vec<(String, ArrayData)> {
    let part = ctx.part;
    let mut c = Computed {
        press: None,
        mass: None,
        energy: None,
        forces: None,
    };
    let mut result = Vec::with_capacity(outs.len());
    for o in outs {
        let data = match o {
            OutVar::User(name, comp) => match part.array(name) {
                Some(a) => pick(a.select(idx), *comp),
                None => continue,
            },
            OutVar::Builtin(b, comp) => pick(builtin(ctx, idx, *b, &mut c), *comp),
        };
        result.push((o.name(), data));
    }
    result
}

fn builtin(ctx: &PartCtx<'_>, idx: &[usize], b: Builtin, c: &mut Computed) -> ArrayData {
    let part = ctx.part;
    let rhop = part.f32s("Rhop");
    match b {
        Builtin::Zone => ArrayData::U8(vec![0; idx.len()]),
        Builtin::Idp => ArrayData::U32(sel(part.idp(), idx)),
        Builtin::Vel => ArrayData::F32x3(sel(part.f32x3("Vel"), idx)),
        Builtin::Rhop => ArrayData::F32(sel(rhop, idx)),
        Builtin::Type => ArrayData::U8(sel(&ctx.types, idx)),
        Builtin::Mk => ArrayData::U16(sel(&ctx.mks, idx)),
        Builtin::Press => ArrayData::F32(press(ctx, idx, c).clone()),
        Builtin::Mass => ArrayData::F32(mass(ctx, idx, c).clone()),
        Builtin::Vol => {
            let m = mass(ctx, idx, c).clone();
            ArrayData::F32(
                m.iter()
                    .zip(idx)
                    .map(|(&m, &i)| derived::vol(m, rhop.get(i).copied().unwrap_or(1.0)))
                    .collect(),
            )
        }
        Builtin::Ace | Builtin::Vor => {
            if c.forces.is_none() {
                c.forces = Some(forces::compute(ctx, idx));
            }
            let f = c.forces.as_ref().map(|f| {
                if b == Builtin::Ace {
                    f.ace.clone()
                } else {
                    f.vor.clone()
                }
            });
            ArrayData::F32x3(f.unwrap_or_default())
        }
        Builtin::EnKin | Builtin::EnPot | Builtin::EnInt | Builtin::EnTot => {
            let e = energies(ctx, idx, c);
            ArrayData::F32(
                e.iter()
                    .map(|e| match b {
                        Builtin::EnKin => e.kin,
                        Builtin::EnPot => e.pot,
                        Builtin::EnInt => e.int,
                        _ => e.tot,
                    })
                    .collect(),
            )
        }
    }
}

fn press<'c>(ctx: &PartCtx<'_>, idx: &[usize], c: &'c mut Computed) -> &'c Vec<f32> {
    c.press.get_or_insert_with(|| {
        let all = derived::press(ctx.part, ctx.consts);
        sel(&all, idx)
    })
}

fn mass<'c>(ctx: &PartCtx<'_>, idx: &[usize], c: &'c mut Computed) -> &'c Vec<f32> {
    c.mass.get_or_insert_with(|| {
        let all = derived::mass(ctx.part, ctx.consts, &ctx.types);
        sel(&all, idx)
    })
}

/// Energies of the selected particles (zero for non-fluid particles).
fn energies<'c>(ctx: &PartCtx<'_>, idx: &[usize], c: &'c mut Computed) -> &'c Vec<derived::Energy> {
    if c.energy.is_none() {
        let m = mass(ctx, idx, c).clone();
        c.energy = Some(energy_list(ctx, idx, &m));
    }
    c.energy.get_or_insert_with(Vec::new)
}

/// Energies of the particles `idx` given their masses.
pub fn energy_list(ctx: &PartCtx<'_>, idx: &[usize], mass: &[f32]) -> Vec<derived::Energy> {
    let vel = ctx.part.f32x3("Vel");
    let rhop = ctx.part.f32s("Rhop");
    idx.iter()
        .zip(mass)
        .map(|(&i, &m)| {
            if ctx.types.get(i).copied() != Some(3) {
                return derived::Energy::default();
            }
            derived::energy(
                m,
                ctx.pos.get(i).copied().unwrap_or_default(),
                vel.get(i).copied().unwrap_or_default(),
                rhop.get(i).copied().unwrap_or(1.0),
                ctx.consts,
                ctx.enpotzero,
            )
        })
        .collect()
}

/// Masses of the particles `idx`.
pub fn mass_list(ctx: &PartCtx<'_>, idx: &[usize]) -> Vec<f32> {
    let all = derived::mass(ctx.part, ctx.consts, &ctx.types);
    sel(&all, idx)
}
