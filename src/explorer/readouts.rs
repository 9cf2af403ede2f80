//! The read-outs next to the chart and under the pointer, with the text people read.

use crate::report::point::PointReport;
use crate::report::Units;
use serde::Serialize;

/// The read-outs next to the chart.
#[derive(Debug, Clone, Serialize)]
pub struct Readouts {
    #[serde(flatten)]
    pub point: PointReport,
    /// "forward", "backward" or "contact lost" / "not converged".
    pub direction: &'static str,
    /// A plain-language summary such as "At 21 Hz this bot moves backward at 0.13 mm/s."
    pub sentence: String,
}

/// Values under the pointer on the chart, in the chart's units.
#[derive(Debug, Clone, Serialize)]
pub struct HoverValues {
    pub f_hz: f64,
    pub paper: f64,
    pub loaded: f64,
    /// Linear interpolation between computed full-model samples; None where contact is
    /// lost, not yet computed, or not converged.
    pub full: Option<f64>,
    pub full_status: &'static str,
    pub units: Units,
}

/// Format a speed with two significant digits (at least two decimals), as people say it.
pub fn speak_speed(v: f64) -> String {
    let a = v.abs();
    if a >= 0.1 || a == 0.0 {
        format!("{a:.2}")
    } else {
        let digits = (1 - a.log10().floor() as i32).clamp(2, 12) as usize;
        format!("{a:.digits$}")
    }
}

fn format_freq(f: f64) -> String {
    let s = format!("{f:.2}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

impl Readouts {
    pub(crate) fn new(point: PointReport) -> Self {
        let f = format_freq(point.f_hz);
        let (direction, sentence) = match (point.full.status, point.full.mean_velocity_mm_s) {
            ("ok", Some(v)) => {
                let dir = if v >= 0.0 { "forward" } else { "backward" };
                (
                    dir,
                    format!("At {f} Hz this bot moves {dir} at {} mm/s.", speak_speed(v)),
                )
            }
            ("contact_lost", _) => (
                "contact lost",
                format!(
                    "At {f} Hz and eta = {:.3} this bot loses contact with the shaker (it would \
                     hop): the permanent-contact model does not apply.",
                    point.eta
                ),
            ),
            _ => (
                "not converged",
                format!("At {f} Hz the full model's periodic orbit was not found."),
            ),
        };
        Readouts {
            point,
            direction,
            sentence,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn speeds_are_spoken_with_two_significant_digits() {
        assert_eq!(speak_speed(-0.1282), "0.13");
        assert_eq!(speak_speed(0.0123), "0.012");
        assert_eq!(speak_speed(2.345), "2.35");
        assert_eq!(speak_speed(0.000456), "0.00046");
    }
}
