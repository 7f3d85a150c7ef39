//! printf-compatible number formatting (`%15.7E`, `%20.12E`, `%g`, `%f`), because the text
//! outputs of the DualSPHysics tools are compared byte for byte and Rust's `{:e}` writes
//! `1.5e3` where C writes `1.5E+03`.

/// `%<width>.<prec>E`: mantissa with `prec` decimals, `E`, sign and at least two exponent digits,
/// right-aligned in `width`.
pub fn e(v: f64, width: usize, prec: usize) -> String {
    let s = if v.is_finite() {
        let r = format!("{v:.prec$e}");
        match r.split_once('e') {
            Some((m, ex)) => {
                let ex: i32 = ex.parse().unwrap_or(0);
                let sign = if ex < 0 { '-' } else { '+' };
                format!("{m}E{sign}{:02}", ex.abs())
            }
            None => r,
        }
    } else {
        non_finite(v)
    };
    format!("{s:>width$}")
}

/// `%.<prec>f`.
pub fn f(v: f64, prec: usize) -> String {
    if v.is_finite() {
        format!("{v:.prec$}")
    } else {
        non_finite(v)
    }
}

/// `%g` (precision 6): shortest of `%e`/`%f` with trailing zeros removed, C's rules.
pub fn g(v: f64) -> String {
    g_prec(v, 6)
}

/// `%.<prec>g`.
pub fn g_prec(v: f64, prec: usize) -> String {
    if !v.is_finite() {
        return non_finite(v);
    }
    let p = prec.max(1);
    if v == 0.0 {
        return if v.is_sign_negative() {
            "-0".into()
        } else {
            "0".into()
        };
    }
    // Exponent after rounding to p significant digits.
    let r = format!("{v:.prec$e}", prec = p - 1);
    let x: i32 = r
        .split_once('e')
        .and_then(|(_, ex)| ex.parse().ok())
        .unwrap_or(0);
    if x < -4 || x >= p as i32 {
        let (m, _) = r.split_once('e').unwrap_or((&r, "0"));
        let m = strip_zeros(m);
        let sign = if x < 0 { '-' } else { '+' };
        format!("{m}e{sign}{:02}", x.abs())
    } else {
        let decimals = (p as i32 - 1 - x).max(0) as usize;
        strip_zeros(&format!("{v:.decimals$}")).to_string()
    }
}

fn strip_zeros(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

fn non_finite(v: f64) -> String {
    if v.is_nan() {
        "nan".into()
    } else if v > 0.0 {
        "inf".into()
    } else {
        "-inf".into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn e_matches_c() {
        assert_eq!(e(1000.4128, 15, 7), "  1.0004128E+03");
        assert_eq!(e(0.0, 15, 7), "  0.0000000E+00");
        assert_eq!(e(-5.9422827e-3, 15, 7), " -5.9422827E-03");
        assert_eq!(e(1.0e100, 0, 2), "1.00E+100");
        assert_eq!(e(0.05001562505303113, 20, 12), "  5.001562505303E-02");
    }

    #[test]
    fn g_matches_c() {
        assert_eq!(g(0.05001562505303113), "0.0500156");
        assert_eq!(g(0.01), "0.01");
        assert_eq!(g(0.0), "0");
        assert_eq!(g(123456.0), "123456");
        assert_eq!(g(1234567.0), "1.23457e+06");
        assert_eq!(g(1e-5), "1e-05");
        assert_eq!(g(-9.81), "-9.81");
    }

    #[test]
    fn f_matches_c() {
        assert_eq!(f(0.05001562505303113, 6), "0.050016");
        assert_eq!(f(0.0, 6), "0.000000");
    }
}
