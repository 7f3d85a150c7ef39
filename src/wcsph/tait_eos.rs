//! Tait equation of state, the weak-compressibility closure of DualSPHysics.
//!
//! Monaghan, J. J. (1994), "Simulating free surface flows with SPH", J. Comput. Phys. 110,
//! 399–406 (after Batchelor 1967); as used in Domínguez et al. (2022), "DualSPHysics: from fluid
//! dynamics to multiphysics problems", Comp. Part. Mech. 9, 867–895, eq. (5):
//!
//! ```text
//! p = B ((ρ/ρ0)^γ − 1),   B = c0² ρ0 / γ,   c0 = sqrt(γ B / ρ0)   (DualSPHysics's Cs0)
//! ```

/// The equation of state bound to the case constants (`b`, `gamma`, `rhop0`).
#[derive(Clone, Copy, Debug)]
pub struct TaitEos {
    pub b: f64,
    pub gamma: f64,
    pub rho0: f64,
    inv_rho0: f64,
    inv_gamma: f64,
}

impl TaitEos {
    pub fn new(b: f64, gamma: f64, rho0: f64) -> TaitEos {
        TaitEos {
            b,
            gamma,
            rho0,
            inv_rho0: 1.0 / rho0,
            inv_gamma: 1.0 / gamma,
        }
    }

    /// Reference speed of sound c0 = sqrt(γB/ρ0) (DualSPHysics `Cs0`).
    pub fn cs0(&self) -> f64 {
        (self.gamma * self.b * self.inv_rho0).sqrt()
    }

    /// Pressure of density `rho`.
    #[inline]
    pub fn pressure(&self, rho: f64) -> f64 {
        self.b * ((rho * self.inv_rho0).powf(self.gamma) - 1.0)
    }

    /// Density of pressure `p` (the inverse; p ≤ −B has no density and gives 0).
    #[inline]
    pub fn density(&self, p: f64) -> f64 {
        let x = 1.0 + p / self.b;
        if x <= 0.0 {
            0.0
        } else {
            self.rho0 * x.powf(self.inv_gamma)
        }
    }

    /// Hydrostatic density difference ρ_i − ρ_j of two points of a still column,
    /// ρ0((1 + ρ0 g·r_ij / B)^{1/γ} − 1) (Fourtakas et al. 2019, eq. 10), where
    /// `g_dot_rij` = g·(r_i − r_j) with g the gravity vector (g_z < 0).
    #[inline]
    pub fn hydrostatic_drho(&self, g_dot_rij: f64) -> f64 {
        // ρ0 g·r_ij is the hydrostatic p_i − p_j (positive when i is deeper).
        let x = self.rho0 * g_dot_rij / self.b;
        if x.abs() < 1e-3 {
            // (1+x)^a − 1 by its series: |x| ≤ ρ0 g 2h / B ≈ 5e-4 in practice, and the cubic
            // truncation error (< x⁴ ≈ 1e-12) is far below f64 round-off of the powf form.
            let a = self.inv_gamma;
            self.rho0 * x * (a + x * (a * (a - 1.0) / 2.0 + x * (a * (a - 1.0) * (a - 2.0) / 6.0)))
        } else {
            self.rho0 * ((1.0 + x).max(1e-12).powf(self.inv_gamma) - 1.0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eos_round_trip_and_dualsphysics_constants() {
        // CaseDambreakVal2D: B = 1115537.1429 Pa, γ = 7 → Cs0 = 88.36718777 m/s (Run.out).
        let e = TaitEos::new(1115537.1429, 7.0, 1000.0);
        assert!((e.cs0() - 88.367_187_77).abs() < 1e-6);
        assert_eq!(e.pressure(1000.0), 0.0);
        for rho in [990.0, 1000.0, 1002.48, 1030.0] {
            assert!((e.density(e.pressure(rho)) - rho).abs() < 1e-9);
        }
        // A point 1 m deeper than another: ρ difference matching p = ρ0 g Δz.
        let d = e.hydrostatic_drho(-9.81 * -1.0);
        let exact = e.density(1000.0 * 9.81) - 1000.0;
        assert!((d - exact).abs() < 1e-9, "{d} vs {exact}");
        assert!(d > 0.0);
        // Series and powf branches agree at small arguments.
        let x = 0.9e-3 * e.b / 1000.0;
        let series = e.hydrostatic_drho(x);
        let exact = 1000.0 * ((1.0f64 + 0.9e-3).powf(1.0 / 7.0) - 1.0);
        assert!((series - exact).abs() < 1e-10, "{series} vs {exact}");
    }
}
