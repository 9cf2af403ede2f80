//! Axis ticks people can read: "nice" steps (1, 2 or 5 times a power of ten), the fewest
//! digits that tell the ticks apart (no trailing zeros, a true minus sign), and a power of
//! ten moved into the axis title when the numbers would get long.

use crate::format::chart_number;
pub use crate::format::MINUS;

/// Ticks of one axis: the values, in axis units, and the step between them.
#[derive(Debug, Clone, PartialEq)]
pub struct Ticks {
    /// Tick values in ascending order, all within the axis range.
    pub values: Vec<f64>,
    /// Distance between neighbouring ticks (1, 2 or 5 times a power of ten; on a log
    /// axis, the smallest distance in decades).
    pub step: f64,
    /// Whether the axis is logarithmic: the values are then log10 of the quantity, and
    /// the labels show the quantity ([`log_ticks`]).
    pub log: bool,
}

/// The smallest step of 1, 2 or 5 times a power of ten that cuts `span` into at most
/// `max_count` intervals (at least one).
pub fn nice_step(span: f64, max_count: usize) -> f64 {
    let span = if span.is_finite() && span > 0.0 {
        span
    } else {
        1.0
    };
    let raw = span / max_count.max(1) as f64;
    let magnitude = 10f64.powf(raw.log10().floor());
    for m in [1.0, 2.0, 5.0, 10.0] {
        if m * magnitude >= raw * (1.0 - 1e-9) {
            return m * magnitude;
        }
    }
    10.0 * magnitude
}

/// Ticks on `lo..=hi` with a nice step, at most about `max_count` of them (at least two
/// intervals are tried for, one is accepted on a very short axis).
pub fn nice_ticks(lo: f64, hi: f64, max_count: usize) -> Ticks {
    let (lo, hi) = if hi > lo {
        (lo, hi)
    } else {
        (lo - 1.0, lo + 1.0)
    };
    let step = nice_step(hi - lo, max_count.max(1));
    let first = (lo / step - 1e-9).ceil();
    let last = (hi / step + 1e-9).floor();
    let values = (0..=((last - first).max(0.0) as usize).min(1000))
        .map(|i| {
            let v = (first + i as f64) * step;
            if v.abs() < 1e-9 * step {
                0.0
            } else {
                v
            }
        })
        .collect();
    Ticks {
        values,
        step,
        log: false,
    }
}

/// Ticks on a log axis from `10^lo` to `10^hi` (`lo`, `hi` in decades), at most about
/// `max_count`: at 1, 2 and 5 times the powers of ten, else at 1 and 3 times them, else at
/// the powers of ten alone (every other, every fifth, ... on long axes); the values are the
/// ticks' log10. An axis shorter than two such ticks gets the linear axis's nice ticks of
/// the quantity, placed at their log10.
pub fn log_ticks(lo: f64, hi: f64, max_count: usize) -> Ticks {
    let (lo, hi) = if hi > lo {
        (lo, hi)
    } else {
        (lo - 1.0, lo + 1.0)
    };
    let in_range = |v: f64| v >= lo - 1e-9 && v <= hi + 1e-9;
    let decades = (lo.floor() as i32)..=(hi.ceil() as i32);
    let with = |mantissas: &[f64], every: i32| -> Vec<f64> {
        decades
            .clone()
            .filter(|d| d.rem_euclid(every) == 0)
            .flat_map(|d| mantissas.iter().map(move |m| (m * 10f64.powi(d)).log10()))
            .filter(|&v| in_range(v))
            .collect()
    };
    let max_count = max_count.max(2);
    for mantissas in [&[1.0, 2.0, 5.0][..], &[1.0, 3.0][..]] {
        let values = with(mantissas, 1);
        if values.len() >= 2 && values.len() <= max_count {
            return Ticks {
                values,
                step: 2f64.log10().min(3f64.log10()),
                log: true,
            };
        }
        if values.len() < 2 {
            break;
        }
    }
    for every in [1, 2, 5, 10, 20, 50] {
        let values = with(&[1.0], every);
        if values.len() >= 2 && values.len() <= max_count {
            return Ticks {
                values,
                step: every as f64,
                log: true,
            };
        }
    }
    let linear = nice_ticks(10f64.powf(lo), 10f64.powf(hi), max_count.min(4));
    Ticks {
        values: linear
            .values
            .iter()
            .filter(|v| **v > 0.0)
            .map(|v| v.log10())
            .collect(),
        step: 0.0,
        log: true,
    }
}

/// Decimal places that a step of `step` needs (0 for steps of 1 and more).
pub fn step_decimals(step: f64) -> usize {
    if !(step > 0.0) || !step.is_finite() {
        return 0;
    }
    (-(step.log10() + 1e-9).floor()).clamp(0.0, 15.0) as usize
}

/// A chart label with `decimals` places: [`crate::format::chart_number`], under
/// the name the drawings used before it moved there.
pub use crate::format::chart_number as format_number;

/// A power of ten taken out of an axis's numbers so that they stay short.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AxisExponent(pub i32);

impl AxisExponent {
    /// The exponent (a multiple of 3) for ticks of `ticks`: none while the largest tick is
    /// between 0.01 and 9999 in size.
    pub fn for_ticks(ticks: &Ticks) -> Self {
        if ticks.log {
            return AxisExponent(0);
        }
        let biggest = ticks.values.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        if !(biggest > 0.0) || (0.01..10_000.0).contains(&biggest) {
            return AxisExponent(0);
        }
        AxisExponent(3 * (biggest.log10() / 3.0).floor() as i32)
    }

    /// The factor the numbers are divided by.
    pub fn factor(self) -> f64 {
        10f64.powi(self.0)
    }

    /// "×10³" style text for the axis title, empty for no exponent.
    pub fn times_ten(self) -> String {
        if self.0 == 0 {
            String::new()
        } else {
            format!("×10{}", superscript(self.0))
        }
    }
}

/// `n` in superscript digits (with a superscript minus).
pub fn superscript(n: i32) -> String {
    n.to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            '4' => '⁴',
            '5' => '⁵',
            '6' => '⁶',
            '7' => '⁷',
            '8' => '⁸',
            _ => '⁹',
        })
        .collect()
}

/// The tick labels of `ticks` after dividing by `exponent`'s factor: the fewest digits
/// that tell them apart.
pub fn tick_labels(ticks: &Ticks, exponent: AxisExponent) -> Vec<String> {
    if ticks.log {
        // Each label with the places its own value needs (0.5, 2, 50, 0.03).
        return ticks
            .values
            .iter()
            .map(|v| {
                let q = 10f64.powf(*v);
                let digits = crate::format::significant(q, 3);
                let decimals = digits
                    .split_once('.')
                    .map_or(0, |(_, d)| d.trim_end_matches('0').len());
                chart_number(q, decimals)
            })
            .collect();
    }
    let factor = exponent.factor();
    let decimals = step_decimals(ticks.step / factor);
    ticks
        .values
        .iter()
        .map(|v| chart_number(v / factor, decimals))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_ticks_fall_on_one_two_five_and_label_the_quantity() {
        let t = log_ticks(0.5f64.log10(), 50f64.log10(), 10);
        let labels = tick_labels(&t, AxisExponent::for_ticks(&t));
        assert_eq!(labels, ["0.5", "1", "2", "5", "10", "20", "50"]);
        let t = log_ticks(0.5f64.log10(), 50f64.log10(), 4);
        assert_eq!(tick_labels(&t, AxisExponent(0)), ["1", "3", "10", "30"]);
        let t = log_ticks(0.5f64.log10(), 50f64.log10(), 3);
        assert_eq!(tick_labels(&t, AxisExponent(0)), ["1", "10"]);
        // Less than a decade: the quantity's own nice ticks, placed at their log10.
        let t = log_ticks(2f64.log10(), 4f64.log10(), 5);
        let labels = tick_labels(&t, AxisExponent(0));
        assert!(labels.len() >= 2, "{labels:?}");
    }

    fn labels(lo: f64, hi: f64, n: usize) -> Vec<String> {
        let t = nice_ticks(lo, hi, n);
        tick_labels(&t, AxisExponent::for_ticks(&t))
    }

    #[test]
    fn steps_are_one_two_five() {
        assert_eq!(nice_step(10.0, 5), 2.0);
        assert_eq!(nice_step(1.0, 10), 0.1);
        assert_eq!(nice_step(59.0, 10), 10.0);
        assert_eq!(nice_step(0.37, 4), 0.1);
        assert_eq!(nice_step(2000.0, 4), 500.0);
        assert_eq!(nice_step(3.0, 4), 1.0);
    }

    #[test]
    fn labels_have_no_trailing_zeros_and_a_true_minus() {
        assert_eq!(
            labels(-0.25, 0.45, 8),
            ["−0.2", "−0.1", "0", "0.1", "0.2", "0.3", "0.4"]
        );
        assert_eq!(labels(0.0, 10.0, 5), ["0", "2", "4", "6", "8", "10"]);
        assert_eq!(labels(-90.0, 15.0, 6), ["−80", "−60", "−40", "−20", "0"]);
        assert_eq!(
            labels(0.0, 8000.0, 4),
            ["0", "2000", "4000", "6000", "8000"]
        );
        assert_eq!(labels(0.0, 1.6, 4), ["0", "0.5", "1", "1.5"]);
        for l in labels(-3.3, 2.7, 7) {
            assert!(!l.contains('-'), "{l}");
        }
    }

    #[test]
    fn long_numbers_move_a_power_of_ten_to_the_title() {
        let t = nice_ticks(0.0, 0.0042, 5);
        let e = AxisExponent::for_ticks(&t);
        assert_eq!(e, AxisExponent(-3));
        assert_eq!(e.times_ten(), "×10⁻³");
        assert_eq!(tick_labels(&t, e), ["0", "1", "2", "3", "4"]);
        let t = nice_ticks(-50_000.0, 20_000.0, 8);
        let e = AxisExponent::for_ticks(&t);
        assert_eq!(e, AxisExponent(3));
        assert_eq!(tick_labels(&t, e)[0], "−50");
        assert_eq!(
            AxisExponent::for_ticks(&nice_ticks(0.0, 200.0, 5)),
            AxisExponent(0)
        );
    }

    #[test]
    fn labels_tell_ticks_apart() {
        for (lo, hi) in [
            (0.0, 1e-5),
            (-7.3, 0.2),
            (1.0, 60.0),
            (1.0, 2000.0),
            (0.3, 0.31),
        ] {
            for n in [3, 5, 8, 12] {
                let l = labels(lo, hi, n);
                assert!(l.len() >= 2 || hi - lo < 1e-3, "{lo}..{hi}/{n}: {l:?}");
                for pair in l.windows(2) {
                    assert_ne!(pair[0], pair[1], "{lo}..{hi}/{n}: {l:?}");
                }
                for s in &l {
                    assert!(s.len() <= 8, "{s}");
                    if s.contains('.') {
                        assert!(!s.ends_with('0'), "{s}");
                    }
                }
            }
        }
    }
}
