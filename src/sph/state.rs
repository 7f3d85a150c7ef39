//! Particle state as structure of arrays.
//!
//! Layout: `[case boundary (Idp order) | generated wall dummies | fluid]`. Index ranges decide a
//! particle's role, so no per-particle type test sits in the hot loops: `i < n_bound` is boundary,
//! `i < n_case_bound` is a case particle that is written to Part files.

use crate::case::{BlockKind, Case};

#[derive(Clone, Debug)]
pub struct Particles {
    pub pos: Vec<[f64; 3]>,
    pub vel: Vec<[f64; 3]>,
    pub press: Vec<f64>,
    /// Particle id (Idp) of case particles; `u32::MAX` for generated dummies.
    pub idp: Vec<u32>,
    /// Index of the mk block a particle belongs to (dummies inherit their wall's block).
    pub block: Vec<u16>,
    /// Case boundary particles come first: `0..n_case_bound`.
    pub n_case_bound: usize,
    /// All boundary particles (case + generated): `0..n_bound`; fluid is `n_bound..len()`.
    pub n_bound: usize,
    /// Unit normal of each boundary particle towards the fluid side (dummies take their wall
    /// particle's); zero when unknown. Used to keep fluid from crossing walls.
    pub wall_normal: Vec<[f64; 3]>,
    /// Fluid particles excluded from the run (left the domain); they keep their slot but are
    /// skipped by the neighbour search and never written again.
    pub excluded: Vec<bool>,
}

/// The case's mDBC normals (spec/isph.md §3.2) where it has them, as unit vectors; a zero
/// normal (GenCase writes those deep inside thick walls) keeps the one inferred from the
/// geometry.
fn overlay_case_normals(normals: &mut [[f64; 3]], case_normals: &[[f64; 3]]) {
    for (n, c) in normals.iter_mut().zip(case_normals) {
        let len = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
        if len > 0.0 {
            *n = [c[0] / len, c[1] / len, c[2] / len];
        }
    }
}

impl Particles {
    /// Builds the state from the case and the dummy layers generated for it.
    pub fn from_case(case: &Case, layers: &crate::sph::wall_layers::WallLayers) -> Particles {
        let dummies = &layers.dummies;
        let nb = case.n_bound();
        let n = case.pos.len() + dummies.len();
        let mut pos = Vec::with_capacity(n);
        let mut vel = Vec::with_capacity(n);
        let mut idp = Vec::with_capacity(n);
        let mut block = Vec::with_capacity(n);
        let block_of = |i: usize| -> u16 {
            let id = case.idp[i];
            case.blocks
                .iter()
                .position(|b| id >= b.begin && id < b.begin + b.count)
                .unwrap_or(0) as u16
        };
        let v64 = |v: &[f32; 3]| [v[0] as f64, v[1] as f64, v[2] as f64];
        for i in 0..nb {
            pos.push(case.pos[i]);
            vel.push(v64(&case.vel[i]));
            idp.push(case.idp[i]);
            block.push(block_of(i));
        }
        for (p, parent) in dummies {
            pos.push(*p);
            vel.push(v64(&case.vel[*parent]));
            idp.push(u32::MAX);
            block.push(block_of(*parent));
        }
        for i in nb..case.pos.len() {
            pos.push(case.pos[i]);
            vel.push(v64(&case.vel[i]));
            idp.push(case.idp[i]);
            block.push(block_of(i));
        }
        let mut wall_normal = layers.normals.clone();
        wall_normal.resize(nb, [0.0; 3]);
        if let Some(nor) = &case.bound_normals {
            overlay_case_normals(&mut wall_normal, nor);
        }
        let parent_normals = wall_normal.clone();
        wall_normal.extend(
            dummies
                .iter()
                .map(|(_, parent)| parent_normals.get(*parent).copied().unwrap_or([0.0; 3])),
        );
        Particles {
            wall_normal,
            press: vec![0.0; n],
            excluded: vec![false; n],
            pos,
            vel,
            idp,
            block,
            n_case_bound: nb,
            n_bound: nb + dummies.len(),
        }
    }

    /// Keeps the particles whose `keep` flag is set (exclusions, restarts); `keep` covers all
    /// particles and must not drop boundary ones, whose index ranges define their role.
    pub fn retain(&mut self, keep: &[bool]) {
        fn filter<T>(v: &mut Vec<T>, keep: &[bool]) {
            let mut it = keep.iter();
            v.retain(|_| *it.next().unwrap_or(&true));
        }
        debug_assert!(keep[..self.n_bound].iter().all(|k| *k));
        filter(&mut self.pos, keep);
        filter(&mut self.vel, keep);
        filter(&mut self.press, keep);
        filter(&mut self.idp, keep);
        filter(&mut self.block, keep);
        filter(&mut self.excluded, keep);
    }

    /// Puts the fluid particles in the order `order` (absolute indices of every fluid particle,
    /// each once). Why: sweeps gather neighbour data by index, and a fluid segment kept in cell
    /// order (DualSPHysics sorts by cell too) turns those gathers into near-sequential reads
    /// and hands the PPE assembly neighbour rows that are almost sorted already. Output and
    /// restarts go by Idp, so the order is invisible outside the solver.
    pub fn permute_fluid(&mut self, order: &[usize]) {
        let nb = self.n_bound;
        debug_assert_eq!(order.len(), self.len() - nb);
        debug_assert!(order.iter().all(|&i| i >= nb && i < self.len()));
        fn apply<T: Copy>(v: &mut [T], nb: usize, order: &[usize]) {
            let moved: Vec<T> = order.iter().map(|&i| v[i]).collect();
            v[nb..].copy_from_slice(&moved);
        }
        apply(&mut self.pos, nb, order);
        apply(&mut self.vel, nb, order);
        apply(&mut self.press, nb, order);
        apply(&mut self.idp, nb, order);
        apply(&mut self.block, nb, order);
        apply(&mut self.excluded, nb, order);
    }

    pub fn len(&self) -> usize {
        self.pos.len()
    }

    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    pub fn n_fluid(&self) -> usize {
        self.len() - self.n_bound
    }

    /// Largest fluid speed: the time-step rule's |u|max, on both backends.
    pub fn max_fluid_speed(&self) -> f64 {
        use rayon::prelude::*;
        self.vel[self.n_bound..]
            .par_iter()
            .map(|v| v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
            .reduce(|| 0.0, f64::max)
            .sqrt()
    }

    #[inline]
    pub fn is_bound(&self, i: usize) -> bool {
        i < self.n_bound
    }

    /// Block kind of particle `i` (for output and motion).
    pub fn kind(&self, case: &Case, i: usize) -> BlockKind {
        case.blocks[self.block[i] as usize].kind
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sph::wall_layers;

    /// A floor of one layer under a block of fluid: the geometry gives upward normals; a case
    /// normal tilted 30° replaces them where it is non-zero (dummies follow their wall
    /// particle), and a zero case normal keeps the geometric one.
    #[test]
    fn case_mdbc_normals_replace_the_inferred_ones() {
        let dp = 0.1;
        let mut pos = Vec::new();
        for i in 0..10 {
            pos.push([i as f64 * dp, 0.0, 0.0]);
        }
        let nb = pos.len();
        for i in 1..9 {
            for k in 1..4 {
                pos.push([i as f64 * dp, 0.0, k as f64 * dp]);
            }
        }
        let mut case = Case::from_particles("floor", true, pos, nb, dp, 1.3 * dp);
        let layers = wall_layers::generate(&case.pos, nb, dp, 2.6 * dp, true);
        assert!(!layers.dummies.is_empty());
        let geometric = Particles::from_case(&case, &layers).wall_normal;
        assert!((geometric[4][2] - 1.0).abs() < 1e-12, "{:?}", geometric[4]);
        let (s, c) = (30f64.to_radians().sin(), 30f64.to_radians().cos());
        let mut nor = vec![[0.5 * dp * s, 0.0, 0.5 * dp * c]; nb];
        nor[2] = [0.0; 3];
        case.bound_normals = Some(nor);
        let p = Particles::from_case(&case, &layers);
        for (i, (got, geo)) in p.wall_normal.iter().zip(&geometric).take(nb).enumerate() {
            let want = if i == 2 { *geo } else { [s, 0.0, c] };
            let err = (0..3).map(|a| (got[a] - want[a]).abs()).fold(0.0, f64::max);
            assert!(err < 1e-12, "{i}: {got:?}");
        }
        for (k, (_, parent)) in layers.dummies.iter().enumerate() {
            assert_eq!(p.wall_normal[nb + k], p.wall_normal[*parent], "dummy {k}");
        }
    }
}
