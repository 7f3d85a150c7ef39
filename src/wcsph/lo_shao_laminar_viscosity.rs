//! Laminar viscosity of Lo & Shao (2002), DualSPHysics's `ViscoTreatment` 2/3 (the SPS part of
//! 2 is not modelled).
//!
//! Lo, E. Y. M. & Shao, S. (2002), "Simulation of near-shore solitary wave mechanics by an
//! incompressible SPH method", Appl. Ocean Res. 24, 275–286 (after Morris et al. 1997); as in
//! Domínguez et al. (2022), Comp. Part. Mech. 9, eq. (8):
//!
//! ```text
//! a_i += Σ_j m_j (4 ν r_ij·∇_i W_ij) / ((ρ_i + ρ_j)(r_ij² + η²)) v_ij
//! ```

/// Coefficient multiplying v_ij = v_i − v_j in a_i. `rgw` = r_ij·∇_i W_ij (< 0).
#[inline]
pub fn pair_coefficient(
    nu: f64,
    eta2: f64,
    rgw: f64,
    r2: f64,
    rho_i: f64,
    rho_j: f64,
    m_j: f64,
) -> f64 {
    m_j * 4.0 * nu * rgw / ((rho_i + rho_j) * (r2 + eta2))
}

#[cfg(test)]
mod tests {
    #[test]
    fn opposes_relative_velocity() {
        // r·∇W < 0 → coefficient < 0 → a_i ∝ −v_ij.
        assert!(super::pair_coefficient(1e-6, 2e-6, -1.0, 1e-4, 1000.0, 1000.0, 0.1) < 0.0);
    }
}
