//! Numbers as text: the one formatter of the crate, below every layer, for CSV cells, CLI
//! and error messages, the page's read-outs and the charts' labels.
//!
//! Each purpose has its own named function, and all of them are built on the same few
//! rules, so that two outputs that show a number the same way share the code:
//!
//! | purpose | function | 0.0000123456 | -1234.5 |
//! |---|---|---|---|
//! | CSV cell, shortest text that reads back the same `f64` | [`csv`] | `0.0000123456` | `-1234.5` |
//! | messages (errors, CLI), exponent outside 1e-4 to 1e7 | [`plain`] | `1.23456e-5` | `-1234.5` |
//! | read-outs, `digits` significant (JavaScript's `toPrecision` rules) | [`significant`] | `1.23e-5` | `-1.23e+3` |
//! | a setting's number field, six significant digits | [`field_text`] | `0.0000123456` | `-1234.5` |
//! | chart labels, `decimals` places, trailing zeros dropped, U+2212 minus | [`chart_number`] | | `−1234.5` |
//!
//! (with `digits` = 3 and `decimals` = 1 where they apply).

/// The minus sign of chart labels (U+2212), wider than a hyphen.
pub const MINUS: char = '\u{2212}';

/// A CSV cell: the shortest text that reads back as the same `f64` (Rust's `Display`),
/// every digit there is.
pub fn csv(v: f64) -> String {
    v.to_string()
}

/// A CSV cell that may be empty: [`csv`] of the value, nothing for `None`.
pub fn csv_opt(v: Option<f64>) -> String {
    v.map(csv).unwrap_or_default()
}

/// A number as a person would write it in a sentence: [`csv`] for ordinary magnitudes,
/// exponent notation for huge or tiny ones (so 1e308 is not printed with 309 digits).
pub fn plain(v: f64) -> String {
    let a = v.abs();
    if v.is_finite() && a != 0.0 && !(1e-4..1e7).contains(&a) {
        format!("{v:e}")
    } else {
        csv(v)
    }
}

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
    csv(rounded + 0.0)
}

/// A frequency with at most two decimals, trailing zeros dropped ("21", "17.5").
pub fn frequency_text(f: f64) -> String {
    trim_zeros(format!("{f:.2}"))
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

/// The decimals that show `v` to `digits` significant digits, at most `max_decimals`
/// (none for zero or a non-finite value).
pub fn significant_decimals(v: f64, digits: i32, max_decimals: usize) -> usize {
    if v == 0.0 || !v.is_finite() {
        return 0;
    }
    (digits - 1 - v.abs().log10().floor() as i32).clamp(0, max_decimals as i32) as usize
}

/// `v` with `decimals` places and the trailing zeros (and a trailing point) dropped,
/// with a hyphen-minus.
pub fn trimmed(v: f64, decimals: usize) -> String {
    trim_zeros(format!("{v:.decimals$}"))
}

/// A chart label: `v` with `decimals` places, trailing zeros (and a trailing point)
/// dropped, "-0" shown as "0" and a negative sign written as [`MINUS`].
pub fn chart_number(v: f64, decimals: usize) -> String {
    let s = trimmed(v, decimals);
    let s = if s == "-0" { "0".to_string() } else { s };
    s.replace('-', &MINUS.to_string())
}

/// A chart label with `digits` significant digits, at most `max_decimals` places
/// ([`chart_number`] with [`significant_decimals`]).
pub fn chart_significant(v: f64, digits: i32, max_decimals: usize) -> String {
    chart_number(v, significant_decimals(v, digits, max_decimals))
}

/// `s` without the trailing zeros of its fraction, nor a point left at the end.
fn trim_zeros(mut s: String) -> String {
    if s.contains('.') {
        while s.ends_with('0') {
            s.pop();
        }
        if s.ends_with('.') {
            s.pop();
        }
    }
    s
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

    #[test]
    fn the_table_of_the_module_doc_holds() {
        let (small, negative) = (0.0000123456, -1234.5);
        assert_eq!(csv(small), "0.0000123456");
        assert_eq!(csv(negative), "-1234.5");
        assert_eq!(plain(small), "1.23456e-5");
        assert_eq!(plain(negative), "-1234.5");
        assert_eq!(plain(1e308), "1e308");
        assert_eq!(significant(small, 3), "1.23e-5");
        assert_eq!(significant(negative, 3), "-1.23e+3");
        assert_eq!(field_text(small), "0.0000123456");
        assert_eq!(chart_number(negative, 1), "−1234.5");
        assert_eq!(chart_number(-0.001, 1), "0");
        assert_eq!(chart_significant(0.12812, 3, 6), "0.128");
        assert_eq!(trimmed(2.50, 2), "2.5");
        assert_eq!(csv_opt(None), "");
    }
}
