//! DualSPHysics's variable time step (Monaghan & Kos 1999; Domínguez et al. 2022, Comp. Part.
//! Mech. 9, eq. (9)):
//!
//! ```text
//! Δt = CFL · min( sqrt(h/|f|max),  h / (max(c0, 10|v|max) + h · max_ij |v_ij·r_ij/(r² + η²)|) )
//! ```
//!
//! |f|max is the largest fluid acceleration (gravity excluded, as DualSPHysics's `AceMax`),
//! |v|max the largest fluid speed, c0 = Cs0. A step below `DtMin` is raised to it (DualSPHysics
//! counts these as "DtModif"); `DtFixed` > 0 overrides everything.

/// The inputs of the rule at one instant.
#[derive(Clone, Copy, Debug)]
pub struct DtInputs {
    pub h: f64,
    pub cfl: f64,
    pub cs0: f64,
    pub ace_max: f64,
    pub vel_max: f64,
    pub visc_dt: f64,
}

/// The rule itself, before the DtMin clamp.
pub fn variable_dt(x: &DtInputs) -> f64 {
    let dt1 = if x.ace_max > 0.0 {
        (x.h / x.ace_max).sqrt()
    } else {
        f64::INFINITY
    };
    let dt2 = x.h / (x.cs0.max(10.0 * x.vel_max) + x.h * x.visc_dt);
    x.cfl * dt1.min(dt2)
}

/// The rule with `DtMin` and `DtFixed`: returns (Δt, whether it was clamped to DtMin).
pub fn dt_clamped(x: &DtInputs, dt_min: f64, dt_fixed: f64) -> (f64, bool) {
    if dt_fixed > 0.0 {
        return (dt_fixed, false);
    }
    let dt = variable_dt(x);
    if !dt.is_finite() || dt < dt_min {
        (dt_min, true)
    } else {
        (dt, false)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// CaseDambreakVal2D at rest: 0.2·h/Cs0 = 3.2008e-5 s; DualSPHysics logs ≈ 3.19e-5 s at the
    /// start (viscous term from the first motion) and DtMin = 0.05 h/Cs0 = 8.0019e-6 s.
    #[test]
    fn dambreak_start_dt_matches_dualsphysics() {
        let h = 0.014142135624;
        let cs0 = 88.367_187_773_516_93;
        let x = DtInputs {
            h,
            cfl: 0.2,
            cs0,
            ace_max: 9.81,
            vel_max: 0.0,
            visc_dt: 0.0,
        };
        let dt = variable_dt(&x);
        assert!((dt - 3.2008e-5).abs() < 1e-8, "{dt}");
        assert!(((0.05 * h / cs0) - 8.001916e-6).abs() < 1e-11);
        let (d, clamped) = dt_clamped(&DtInputs { visc_dt: 1e9, ..x }, 8e-6, 0.0);
        assert!(clamped && d == 8e-6);
    }
}
