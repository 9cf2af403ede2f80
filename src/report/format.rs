//! Numbers as the page shows them. Every read-out's text is made here (the page's script
//! only puts these strings into the DOM), with the rules of JavaScript's `toPrecision`,
//! `toExponential` and `toFixed` that the page used before.

/// `v` with `digits` significant digits, exponent notation outside 1e-3 to 1e5; "–" when
/// not finite.
pub fn significant(v: f64, digits: usize) -> String {
    if !v.is_finite() {
        return "–".to_string();
    }
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e5).contains(&a) {
        exponential(v, digits.saturating_sub(1))
    } else {
        precision(v, digits)
    }
}

/// `v` with `decimals` digits after the point (JavaScript's `toFixed`).
pub fn fixed(v: f64, decimals: usize) -> String {
    // + 0.0 turns -0 into +0, which JavaScript prints without a sign.
    format!("{:.decimals$}", v + 0.0)
}

/// `v` in exponent notation with `decimals` digits after the point, as `1.23e+4`
/// (JavaScript's `toExponential`).
pub fn exponential(v: f64, decimals: usize) -> String {
    let (mantissa, exponent) = split_exponent(v + 0.0, decimals);
    js_exponent(&mantissa, exponent)
}

/// `v` with `digits` significant digits (JavaScript's `toPrecision`): fixed notation
/// unless the exponent is below -6 or at least `digits`.
pub fn precision(v: f64, digits: usize) -> String {
    let digits = digits.max(1);
    let v = v + 0.0;
    if v == 0.0 {
        return fixed(0.0, digits - 1);
    }
    let (mantissa, exponent) = split_exponent(v, digits - 1);
    if exponent < -6 || exponent >= digits as i32 {
        js_exponent(&mantissa, exponent)
    } else {
        let decimals = (digits as i32 - 1 - exponent).max(0) as usize;
        fixed(v, decimals)
    }
}

/// A setting's number-field text: six significant digits, trailing zeros dropped; empty
/// when not finite.
pub fn field_text(v: f64) -> String {
    if !v.is_finite() {
        return String::new();
    }
    let rounded: f64 = precision(v, 6).parse().unwrap_or(v);
    format!("{}", rounded + 0.0)
}

/// A frequency with at most two decimals, trailing zeros dropped ("21", "17.5").
pub fn frequency_text(f: f64) -> String {
    let s = format!("{f:.2}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// A speed's magnitude with two significant digits (at least two decimals), as people
/// say it.
pub fn speak_speed(v: f64) -> String {
    let a = v.abs();
    if a >= 0.1 || a == 0.0 {
        format!("{a:.2}")
    } else {
        let digits = (1 - a.log10().floor() as i32).clamp(2, 12) as usize;
        format!("{a:.digits$}")
    }
}

/// Rust's rounded scientific form of `v`: mantissa text and decimal exponent.
fn split_exponent(v: f64, decimals: usize) -> (String, i32) {
    let s = format!("{v:.decimals$e}");
    match s.split_once('e') {
        Some((m, e)) => (m.to_string(), e.parse().unwrap_or(0)),
        None => (s, 0),
    }
}

fn js_exponent(mantissa: &str, exponent: i32) -> String {
    let sign = if exponent < 0 { '-' } else { '+' };
    format!("{mantissa}e{sign}{}", exponent.abs())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn like_javascript() {
        // Values checked against node: (x).toPrecision(n), toExponential, toFixed.
        assert_eq!(precision(0.1, 4), "0.1000");
        assert_eq!(precision(123.456, 4), "123.5");
        assert_eq!(precision(12345.6, 4), "1.235e+4");
        assert_eq!(precision(-0.0012345, 3), "-0.00123");
        assert_eq!(precision(9.9996, 4), "10.00");
        assert_eq!(precision(0.0, 3), "0.00");
        assert_eq!(exponential(0.00012345, 2), "1.23e-4");
        assert_eq!(exponential(-123456.0, 2), "-1.23e+5");
        assert_eq!(fixed(14.056281, 2), "14.06");
        assert_eq!(fixed(-0.0, 2), "0.00");
        assert_eq!(significant(f64::NAN, 3), "–");
        assert_eq!(significant(0.00012345, 3), "1.23e-4");
        assert_eq!(significant(-0.1282, 3), "-0.128");
        assert_eq!(field_text(0.056352), "0.056352");
        assert_eq!(field_text(0.0563521234), "0.0563521");
        assert_eq!(field_text(17.5), "17.5");
        assert_eq!(field_text(f64::INFINITY), "");
        assert_eq!(frequency_text(21.0), "21");
        assert_eq!(frequency_text(17.25), "17.25");
    }

    #[test]
    fn speeds_are_spoken_with_two_significant_digits() {
        assert_eq!(speak_speed(-0.1282), "0.13");
        assert_eq!(speak_speed(0.0123), "0.012");
        assert_eq!(speak_speed(2.345), "2.35");
        assert_eq!(speak_speed(0.000456), "0.00046");
    }
}
