//! Numbers in labels: a fixed count of significant digits and the unit, so a label reads
//! "188 µm", never "188.49999959366255 µm".

/// Significant digits of a label value.
pub const LABEL_DIGITS: usize = 3;

/// `value` rounded to `sig` significant digits (at least 1): plain notation for
/// 10⁻³ ≤ |value| < 10⁵, scientific (`5.65e-7`) outside; `0` for zero, `–` for a value that is
/// not finite (a label never shows NaN).
///
/// ```
/// use microlancet::record::fmt_sig;
/// assert_eq!(fmt_sig(188.49999959366255, 3), "188");
/// assert_eq!(fmt_sig(0.019_04, 3), "0.0190");
/// assert_eq!(fmt_sig(9.9996, 3), "10.0");
/// assert_eq!(fmt_sig(5.65e-7, 3), "5.65e-7");
/// ```
pub fn fmt_sig(value: f64, sig: usize) -> String {
    if !value.is_finite() {
        return "–".into();
    }
    if value == 0.0 {
        return "0".into();
    }
    let sig = sig.max(1);
    // Round first: 9.9996 to three digits is 10.0, whose exponent is one more than 9.9996's.
    let rounded = round_sig(value, sig);
    let exponent = rounded.abs().log10().floor() as i32;
    if (-3..5).contains(&exponent) {
        let decimals = (sig as i32 - 1 - exponent).max(0) as usize;
        format!("{rounded:.decimals$}")
    } else {
        format!("{:.*e}", sig - 1, rounded)
    }
}

/// `value` to `sig` significant digits (`value` must be finite and non-zero).
fn round_sig(value: f64, sig: usize) -> f64 {
    let exponent = value.abs().log10().floor() as i32;
    let scale = 10f64.powi(sig as i32 - 1 - exponent);
    let r = (value * scale).round() / scale;
    if r.is_finite() {
        r
    } else {
        value
    }
}

/// `value` with [`LABEL_DIGITS`] significant digits and its unit: `fmt_qty(0.0190, "mN")` is
/// `"0.0190 mN"`.
///
/// ```
/// use microlancet::record::fmt_qty;
/// assert_eq!(fmt_qty(-15.0, "µm"), "-15.0 µm");
/// assert_eq!(fmt_qty(20.0, "µm"), "20.0 µm");
/// ```
pub fn fmt_qty(value: f64, unit: &str) -> String {
    format!("{} {unit}", fmt_sig(value, LABEL_DIGITS))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn significant_digits_in_plain_and_scientific_notation() {
        assert_eq!(fmt_sig(1.599_123, 3), "1.60");
        assert_eq!(fmt_sig(-0.000_512_4, 3), "-5.12e-4");
        assert_eq!(fmt_sig(0.001_234, 3), "0.00123");
        assert_eq!(fmt_sig(12_345.6, 3), "12300");
        assert_eq!(fmt_sig(123_456.0, 3), "1.23e5");
        assert_eq!(fmt_sig(0.000_099_96, 3), "1.00e-4");
        assert_eq!(fmt_sig(999.6, 3), "1000");
        assert_eq!(fmt_sig(0.5, 1), "0.5");
        assert_eq!(fmt_sig(f64::NAN, 3), "–");
        assert_eq!(fmt_sig(f64::INFINITY, 3), "–");
        assert_eq!(fmt_sig(-0.0, 3), "0");
    }

    #[test]
    fn every_label_value_keeps_its_magnitude() {
        // The printed number parses back to the value within half a unit of its last digit.
        for &v in &[188.499_999_593_662_55, 0.019_04, 4.83, 5.65e-7, -204.662, 1e9, 3.3e-12] {
            let s = fmt_sig(v, 3);
            let back: f64 = s.parse().expect("a number");
            assert!((back - v).abs() <= 0.5e-2 * v.abs() + 1e-300, "{v} -> {s}");
        }
    }
}
