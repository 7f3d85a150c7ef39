//! Density diffusion terms of the continuity equation: Molteni & Colagrossi (2009) and
//! Fourtakas et al. (2019), DualSPHysics's `DensityDT` 1/2/3 with `DensityDTvalue` δ.
//!
//! Molteni, D. & Colagrossi, A. (2009), "A simple procedure to improve the pressure evaluation in
//! hydrodynamic context using the SPH", Comput. Phys. Commun. 180, 861–872.
//! Fourtakas, G., Domínguez, J. M., Vacondio, R. & Rogers, B. D. (2019), "Local uniform stencil
//! (LUST) boundary condition for arbitrary 3-D boundaries in parallel smoothed particle
//! hydrodynamics (SPH) models", Comput. Fluids 190, 346–361.
//! DualSPHysics form: Domínguez et al. (2022), Comp. Part. Mech. 9, eqs. (3)–(4):
//!
//! ```text
//! D_i = 2 δ h c0 Σ_j (ρ_ji − ρ^H_ji) (r_ji·∇_i W_ij) / (r_ij² + η²) · m_j/ρ_j
//! ρ_ji = ρ_j − ρ_i,   ρ^H_ji = ρ0((1 + ρ0 g·r_ji / B)^{1/γ} − 1)  (Fourtakas; 0 for Molteni)
//! ```
//!
//! `r_ji·∇_i W_ij = −F′ r²` with F′ < 0, so the term diffuses density (smooths ρ_j − ρ_i), less
//! the hydrostatic difference that a still column must keep.
//! * 1 Molteni: no hydrostatic part; a fluid particle with a boundary neighbour gets no term at
//!   all (DualSPHysics drops it there).
//! * 2 Fourtakas "inner": hydrostatic part, fluid–fluid pairs only.
//! * 3 Fourtakas "full": hydrostatic part, also fluid–boundary pairs.

use super::tait_eos::TaitEos;

/// `DensityDT`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DensityDiffusion {
    None,
    Molteni { delta: f64 },
    FourtakasInner { delta: f64 },
    FourtakasFull { delta: f64 },
}

impl DensityDiffusion {
    /// From DualSPHysics's `DensityDT` (0..3) and `DensityDTvalue`.
    pub fn from_params(kind: u32, delta: f64) -> DensityDiffusion {
        if delta <= 0.0 {
            return DensityDiffusion::None;
        }
        match kind {
            1 => DensityDiffusion::Molteni { delta },
            2 => DensityDiffusion::FourtakasInner { delta },
            3 => DensityDiffusion::FourtakasFull { delta },
            _ => DensityDiffusion::None,
        }
    }

    pub fn delta(&self) -> f64 {
        match *self {
            DensityDiffusion::None => 0.0,
            DensityDiffusion::Molteni { delta }
            | DensityDiffusion::FourtakasInner { delta }
            | DensityDiffusion::FourtakasFull { delta } => delta,
        }
    }

    /// Whether the pair (fluid i, neighbour j) contributes; `j_bound` says j is a boundary.
    #[inline]
    pub fn uses_pair(&self, j_bound: bool) -> bool {
        match self {
            DensityDiffusion::None => false,
            DensityDiffusion::Molteni { .. } | DensityDiffusion::FourtakasInner { .. } => !j_bound,
            DensityDiffusion::FourtakasFull { .. } => true,
        }
    }

    /// Molteni drops the whole term of a particle that sees a boundary.
    pub fn drops_near_boundary(&self) -> bool {
        matches!(self, DensityDiffusion::Molteni { .. })
    }

    pub fn hydrostatic(&self) -> bool {
        matches!(
            self,
            DensityDiffusion::FourtakasInner { .. } | DensityDiffusion::FourtakasFull { .. }
        )
    }

    pub fn name(&self) -> &'static str {
        match self {
            DensityDiffusion::None => "None",
            DensityDiffusion::Molteni { .. } => "Molteni and Colagrossi 2009",
            DensityDiffusion::FourtakasInner { .. } => "Fourtakas et al 2019 (inner)",
            DensityDiffusion::FourtakasFull { .. } => "Fourtakas et al 2019 (full)",
        }
    }
}

/// Contribution of the pair to D_i (before the factor 2δhc0, which the caller applies once).
/// `fp` = F′(r_ij), `g_dot_rij` = g·(r_i − r_j).
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn pair_term(
    eos: &TaitEos,
    hydrostatic: bool,
    rho_i: f64,
    rho_j: f64,
    m_j: f64,
    fp: f64,
    r2: f64,
    eta2: f64,
    g_dot_rij: f64,
) -> f64 {
    // ρ^H_ji = −(hydrostatic ρ_i − ρ_j); `hydrostatic_drho` gives ρ_i − ρ_j.
    let drho_h = if hydrostatic {
        -eos.hydrostatic_drho(g_dot_rij)
    } else {
        0.0
    };
    (rho_j - rho_i - drho_h) * (-fp * r2) / (r2 + eta2) * m_j / rho_j
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn diffuses_and_keeps_hydrostatic_column() {
        let e = TaitEos::new(1115537.1429, 7.0, 1000.0);
        // Denser neighbour → positive contribution (ρ_i grows).
        assert!(pair_term(&e, false, 1000.0, 1001.0, 0.1, -1e6, 1e-4, 2e-6, 0.0) > 0.0);
        // Hydrostatic pair: i 0.01 m below j with the hydrostatic densities → zero.
        let dz = 0.01;
        let rho_j = 1000.0;
        let rho_i = e.density(e.pressure(rho_j) + 1000.0 * 9.81 * dz);
        let t = pair_term(&e, true, rho_i, rho_j, 0.1, -1e6, 1e-4, 2e-6, 9.81 * dz);
        let scale = pair_term(&e, false, rho_i, rho_j, 0.1, -1e6, 1e-4, 2e-6, 0.0).abs();
        assert!(t.abs() < 1e-6 * scale, "{t} vs {scale}");
    }
}
