//! The read-outs next to the chart and under the pointer, with the text people read. The
//! page puts each read-out's `text` and `value` into the DOM as they are.

use super::format::{field_text, fixed, frequency_text, precision, significant, speak_speed};
use crate::report::point::{FullStatus, PointReport};
use crate::report::Units;
use serde::Serialize;
use std::fmt;

/// Which way the bot drifts, as the `#direction` read-out's `data-value` tokens:
/// `forward`, `backward`, `contact-lost`, `force-balance-singular`, `not-converged`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Direction {
    /// Positive mean velocity (toward where the bristle tips point).
    Forward,
    /// Negative mean velocity.
    Backward,
    /// The orbit loses contact: no motion in the model.
    ContactLost,
    /// The force balance at the bristle tip becomes singular (the normal force grows
    /// without bound): beyond the model's reach, no motion in the model.
    ForceBalanceSingular,
    /// The full model's orbit was not found.
    NotConverged,
}

impl Direction {
    /// The `data-value` token, e.g. `contact-lost`.
    pub fn token(self) -> &'static str {
        match self {
            Direction::Forward => "forward",
            Direction::Backward => "backward",
            Direction::ContactLost => "contact-lost",
            Direction::ForceBalanceSingular => "force-balance-singular",
            Direction::NotConverged => "not-converged",
        }
    }

    /// The words shown, e.g. "contact lost".
    pub fn text(self) -> &'static str {
        match self {
            Direction::Forward => "forward",
            Direction::Backward => "backward",
            Direction::ContactLost => "contact lost",
            Direction::ForceBalanceSingular => "force balance singular",
            Direction::NotConverged => "not converged",
        }
    }
}

impl fmt::Display for Direction {
    /// The words shown, e.g. "contact lost".
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.text())
    }
}

impl PartialEq<&str> for Direction {
    /// Compares with the `data-value` token.
    fn eq(&self, token: &&str) -> bool {
        self.token() == *token
    }
}

/// A read-out's `data-value`: its full-precision number, a token, or nothing.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(untagged)]
pub enum ReadoutValue {
    /// A number in the read-out's unit.
    Number(f64),
    /// The direction's token.
    Direction(Direction),
    /// No value (serialised as null; the page writes an empty `data-value`).
    Empty,
}

/// One read-out as the page shows it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Readout {
    /// The id of its element on the page.
    pub id: &'static str,
    /// Its `data-value`.
    pub value: ReadoutValue,
    /// Its text.
    pub text: String,
    /// Its `data-state`, where it has one (the full model's status on `#mean-velocity`).
    pub state: Option<FullStatus>,
}

impl Readout {
    fn number(id: &'static str, value: f64, text: String) -> Self {
        Readout {
            id,
            value: ReadoutValue::Number(value),
            text,
            state: None,
        }
    }

    fn maybe(id: &'static str, value: Option<f64>, text: String) -> Self {
        Readout {
            value: value.map_or(ReadoutValue::Empty, ReadoutValue::Number),
            ..Readout::number(id, 0.0, text)
        }
    }
}

/// The read-outs next to the chart.
#[derive(Debug, Clone, Serialize)]
pub struct Readouts {
    /// All three models at the current point.
    #[serde(flatten)]
    pub point: PointReport,
    /// Which way the bot drifts (or why it does not).
    pub direction: Direction,
    /// A plain-language summary such as "At 21 Hz this bot moves backward at 0.13 mm/s."
    pub sentence: String,
    /// What the screen-reader live region announces once the values settle.
    pub announcement: String,
    /// Every read-out element's value and text.
    pub shown: Vec<Readout>,
}

/// How the full model's result at the pointer stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum HoverStatus {
    /// A value, interpolated between computed samples.
    Ok,
    /// The sweep has not reached this frequency yet.
    Computing,
    /// The frequency lies outside the computed sweep.
    OutsideSweep,
    /// Contact is lost next to this frequency.
    ContactLost,
    /// The force balance is singular next to this frequency.
    ForceBalanceSingular,
    /// The orbit was not found next to this frequency.
    NotConverged,
}

impl HoverStatus {
    /// The words shown instead of a number.
    pub fn text(self) -> &'static str {
        match self {
            HoverStatus::Ok => "ok",
            HoverStatus::Computing => "computing",
            HoverStatus::OutsideSweep => "outside the sweep",
            HoverStatus::ContactLost => "contact lost",
            HoverStatus::ForceBalanceSingular => "force balance singular",
            HoverStatus::NotConverged => "not converged",
        }
    }
}

/// Values under the pointer on the chart, in the chart's units.
#[derive(Debug, Clone, Serialize)]
pub struct HoverValues {
    /// Frequency under the pointer (Hz).
    pub f_hz: f64,
    /// The paper's eta² w* there.
    pub paper: f64,
    /// The loaded linearisation's eta² w*_loaded there.
    pub loaded: f64,
    /// Linear interpolation between computed full-model samples; None where contact is
    /// lost, not yet computed, or not converged.
    pub full: Option<f64>,
    /// How the full model's value stands.
    pub full_status: HoverStatus,
    /// The chart's units.
    pub units: Units,
    /// The lines of the hover box, as shown.
    pub lines: Vec<String>,
}

impl HoverValues {
    /// The values with their text lines.
    pub(crate) fn new(
        f_hz: f64,
        (paper, loaded): (f64, f64),
        (full, full_status): (Option<f64>, HoverStatus),
        units: Units,
    ) -> Self {
        let unit = units.suffix();
        let full_text = match full {
            Some(v) => format!("{}{unit}", significant(v, 3)),
            None => full_status.text().to_string(),
        };
        let lines = vec![
            format!("f = {} Hz", fixed(f_hz, 2)),
            format!("paper: {}{unit}", significant(paper, 3)),
            format!("loaded: {}{unit}", significant(loaded, 3)),
            format!("full: {full_text}"),
        ];
        HoverValues {
            f_hz,
            paper,
            loaded,
            full,
            full_status,
            units,
            lines,
        }
    }
}

impl Readouts {
    pub(crate) fn new(point: PointReport) -> Self {
        let f = frequency_text(point.f_hz);
        let (direction, sentence) = match (point.full.status, point.full.mean_velocity_mm_s) {
            (FullStatus::Ok, Some(v)) => {
                let dir = if v >= 0.0 {
                    Direction::Forward
                } else {
                    Direction::Backward
                };
                (
                    dir,
                    format!("At {f} Hz this bot moves {dir} at {} mm/s.", speak_speed(v)),
                )
            }
            (FullStatus::ContactLost, _) => (
                Direction::ContactLost,
                format!(
                    "At {f} Hz and eta = {:.3} this bot loses contact with the shaker (it would \
                     hop): the permanent-contact model does not apply.",
                    point.eta
                ),
            ),
            (FullStatus::ForceBalanceSingular, _) => (
                Direction::ForceBalanceSingular,
                format!(
                    "At {f} Hz and eta = {:.3} the force balance at the bristle tips becomes \
                     singular: the normal force would grow without bound while the bot is still \
                     in contact, which is beyond the model's reach.",
                    point.eta
                ),
            ),
            _ => (
                Direction::NotConverged,
                format!("At {f} Hz the full model's periodic orbit was not found."),
            ),
        };
        Readouts {
            announcement: announcement(&point, direction),
            shown: shown(&point, direction),
            point,
            direction,
            sentence,
        }
    }
}

/// The live region's sentence.
fn announcement(point: &PointReport, direction: Direction) -> String {
    let f = field_text(point.f_hz);
    match (point.full.status, point.full.mean_velocity_mm_s) {
        (FullStatus::Ok, Some(v)) => format!(
            "Moving {direction} at {} millimetres per second at {f} hertz.",
            significant(v.abs(), 2)
        ),
        (FullStatus::ContactLost, _) => format!("Contact lost at {f} hertz: the bot would hop."),
        (FullStatus::ForceBalanceSingular, _) => {
            format!("At {f} hertz the force balance becomes singular: beyond the model's reach.")
        }
        _ => format!("At {f} hertz the full model found no periodic motion."),
    }
}

/// Every read-out element with its value and text.
fn shown(p: &PointReport, direction: Direction) -> Vec<Readout> {
    let full = &p.full;
    let lost = full.status == FullStatus::ContactLost;
    let mut mean_velocity = match (full.status, full.mean_velocity_mm_s) {
        (FullStatus::Ok, Some(v)) => {
            Readout::number("mean-velocity", v, format!("{} mm/s", significant(v, 3)))
        }
        _ => Readout::maybe("mean-velocity", None, direction.text().to_string()),
    };
    mean_velocity.state = Some(full.status);
    let n_min_text = match (full.n_min, lost) {
        (None, true) => "≤ 0 (contact lost)".to_string(),
        (None, false) => "–".to_string(),
        (Some(n), true) => format!("{} (contact lost)", significant(n, 4)),
        (Some(n), false) => significant(n, 4),
    };
    vec![
        Readout::number("f-inv", p.f_inv_hz, format!("{} Hz", fixed(p.f_inv_hz, 2))),
        Readout::number(
            "f-inv-loaded",
            p.f_inv_loaded_hz,
            format!("{} Hz", fixed(p.f_inv_loaded_hz, 2)),
        ),
        Readout::number(
            "w-star",
            p.w_star,
            format!(
                "{}  (η²w* → {} mm/s)",
                significant(p.w_star, 4),
                significant(p.w_star_velocity_mm_s, 3)
            ),
        ),
        Readout::number(
            "w-star-loaded",
            p.w_star_loaded,
            format!(
                "{}  (→ {} mm/s)",
                significant(p.w_star_loaded, 4),
                significant(p.w_star_loaded_velocity_mm_s, 3)
            ),
        ),
        mean_velocity,
        Readout {
            id: "direction",
            value: ReadoutValue::Direction(direction),
            text: direction.text().to_string(),
            state: None,
        },
        Readout::number("eta-readout", p.eta, significant(p.eta, 4)),
        Readout::number(
            "amplitude-readout",
            p.amplitude_mm,
            format!("{} mm", significant(p.amplitude_mm, 4)),
        ),
        Readout::maybe("n-min", full.n_min, n_min_text),
        Readout::number("eps-readout", p.epsilon, precision(p.epsilon, 3)),
        Readout::number(
            "alpha-e-readout",
            p.loaded_angle_deg,
            fixed(p.loaded_angle_deg, 2),
        ),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn direction_tokens_are_the_serialised_names() {
        for d in [
            Direction::Forward,
            Direction::Backward,
            Direction::ContactLost,
            Direction::ForceBalanceSingular,
            Direction::NotConverged,
        ] {
            let json = serde_json::to_string(&d).unwrap_or_default();
            assert_eq!(json, format!("\"{}\"", d.token()));
            assert_eq!(d, d.token());
        }
    }
}
