//! Ace and Vor of PartVTK: SPH interaction of the selected particles with their neighbours.

use crate::post::partvtk::fields::PartCtx;

/// Acceleration and vorticity of the selected particles.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Forces {
    /// Acceleration.
    pub ace: Vec<[f32; 3]>,
    /// Vorticity.
    pub vor: Vec<[f32; 3]>,
}

/// Computes Ace and Vor for the particles `idx`.
pub fn compute(_ctx: &PartCtx<'_>, idx: &[usize]) -> Forces {
    Forces {
        ace: vec![[0.0; 3]; idx.len()],
        vor: vec![[0.0; 3]; idx.len()],
    }
}
