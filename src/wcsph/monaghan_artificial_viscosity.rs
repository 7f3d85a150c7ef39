//! Artificial viscosity of Monaghan (1992), in DualSPHysics's form.
//!
//! Monaghan, J. J. (1992), "Smoothed particle hydrodynamics", Annu. Rev. Astron. Astrophys. 30,
//! 543–574; DualSPHysics form in Domínguez et al. (2022), Comp. Part. Mech. 9, eqs. (6)–(7):
//!
//! ```text
//! Π_ij = −α c̄ μ_ij / ρ̄_ij   if v_ij·r_ij < 0, else 0
//! μ_ij = h v_ij·r_ij / (r_ij² + η²),  η² = 0.01 h²,  ρ̄_ij = (ρ_i + ρ_j)/2,  c̄ = Cs0
//! a_i  −= Σ_j m_j Π_ij ∇_i W_ij
//! ```
//!
//! α is `Visco`; fluid–boundary pairs use α·`ViscoBoundFactor`. DualSPHysics uses the constant
//! reference speed Cs0 for c̄.

/// Coefficient `m_j Π_ij` of the pair, to be multiplied by ∇_i W_ij and subtracted from a_i.
/// `vr` = v_ij·r_ij, `r2` = |r_ij|².
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn pair_coefficient(
    alpha: f64,
    cs0: f64,
    h: f64,
    eta2: f64,
    vr: f64,
    r2: f64,
    rho_i: f64,
    rho_j: f64,
    m_j: f64,
) -> f64 {
    if vr >= 0.0 {
        return 0.0;
    }
    let mu = h * vr / (r2 + eta2);
    let rho_bar = 0.5 * (rho_i + rho_j);
    -alpha * cs0 * mu / rho_bar * m_j
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn acts_only_on_approaching_pairs_and_is_dissipative() {
        // Approaching pair (v_ij·r_ij < 0): Π > 0, so −Π ∇W = −Π F′ r_ij pushes i away from j
        // (F′ < 0), i.e. it opposes the approach.
        let c = pair_coefficient(0.02, 88.0, 0.014, 2e-6, -0.01, 1e-4, 1000.0, 1000.0, 0.1);
        assert!(c > 0.0);
        assert_eq!(
            pair_coefficient(0.02, 88.0, 0.014, 2e-6, 0.01, 1e-4, 1000.0, 1000.0, 0.1),
            0.0
        );
    }
}
