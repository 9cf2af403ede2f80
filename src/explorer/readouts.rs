//! The read-outs next to the chart and under the pointer, with the text people read. The
//! page puts each read-out's `text` and `value` into the DOM as they are.

use super::hopping::NoMotion;
use crate::format::{field_text, fixed, frequency_text, precision, significant, speak_speed};
use crate::model::registry::SettingKey;
use crate::report::point::{FullStatus, PointReport};
use crate::report::Units;
use serde::Serialize;
use std::fmt;

/// Which way the bot drifts, as the `#direction` read-out's `data-value` tokens:
/// `forward`, `backward`, `hopping`, `contact-lost`, `force-balance-singular`,
/// `not-converged`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Direction {
    /// Positive mean velocity (toward where the bristle tips point).
    Forward,
    /// Negative mean velocity.
    Backward,
    /// The orbit loses contact and the hybrid model's bot hops (flight phases), with a
    /// mean velocity of its own: beyond the paper's assumption.
    Hopping,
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
            Direction::Hopping => "hopping",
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
            Direction::Hopping => "hopping",
            Direction::ContactLost => "contact lost",
            Direction::ForceBalanceSingular => "no motion in the model",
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
    /// The technical detail behind the sentence (the model used, the solver's own words
    /// with its values), shown behind a "details" disclosure; None when there is none.
    pub sentence_detail: Option<String>,
    /// What the screen-reader live region announces once the values settle.
    pub announcement: String,
    /// Every read-out element's value and text.
    pub shown: Vec<Readout>,
    /// Where one of the model's limits leaves the bot without a motion: what it is, in
    /// plain words and in the solver's, and the setting that continues past it.
    pub limit: Option<ModelLimit>,
}

/// A friction limit typical of paper on metal, offered where the paper's friction law
/// asks for an unbounded force (docs/MODEL.md, "A typical value": dry friction of paper
/// on steel or aluminium is about 0.2 to 0.4 in standard engineering friction tables).
pub const TYPICAL_FRICTION_LIMIT: f64 = 0.4;

/// Which of the model's limits leaves the current point without a motion, as the
/// `#model-limit` element's `data-kind` tokens.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum LimitKind {
    /// The paper's friction law, F = -mu N dP/dt, asks for an unbounded normal force
    /// (its force balance is singular, in contact or at a touchdown).
    UnboundedForce,
    /// Under a friction limit mu_s >= tan(alpha + phi) the bristles wedge against the
    /// shaker (jamming).
    Jamming,
    /// The bristle angle reaches 90 deg: the body would reach the shaker.
    BristleReachesShaker,
}

impl LimitKind {
    /// The limit met at `point` (with the friction limit `friction_limit`, None for the
    /// paper's law), if one left it without a motion: the full model's singular force
    /// balance in contact, or the hybrid model's reason past contact loss.
    pub fn of(point: &PointReport, friction_limit: Option<f64>) -> Option<Self> {
        // A friction limit keeps the force balance regular unless the bristles jam
        // (docs/MODEL.md, "Jamming"): under it a singular force balance is jamming.
        let singular = if friction_limit.is_some() {
            LimitKind::Jamming
        } else {
            LimitKind::UnboundedForce
        };
        match point.full.status {
            FullStatus::ForceBalanceSingular => Some(singular),
            FullStatus::Jamming => Some(LimitKind::Jamming),
            FullStatus::BristleReachesShaker => Some(LimitKind::BristleReachesShaker),
            FullStatus::ContactLost if hopping_speed(point).is_none() => {
                let why = point.full.hybrid.regime_message.as_deref()?;
                match NoMotion::of_message(why) {
                    NoMotion::ForceBalanceSingular => Some(singular),
                    NoMotion::Jamming => Some(LimitKind::Jamming),
                    NoMotion::BristleReachesShaker => Some(LimitKind::BristleReachesShaker),
                    _ => None,
                }
            }
            _ => None,
        }
    }

    /// The one sentence a reader sees.
    pub fn sentence(self) -> &'static str {
        match self {
            LimitKind::UnboundedForce => {
                "Shaken this hard, the paper's friction law asks for an unbounded force: the \
                 model has no answer here."
            }
            LimitKind::Jamming => {
                "The bristles wedge against the shaker (jamming): with this much friction \
                 (μs ≥ tan of the bristle angle) the model has no motion."
            }
            LimitKind::BristleReachesShaker => {
                "The bristle would tip past horizontal: the body would reach the shaker, so \
                 the model has no motion here."
            }
        }
    }

    /// What the limit is, for whoever opens the detail.
    fn explanation(self) -> &'static str {
        match self {
            LimitKind::UnboundedForce => {
                "The paper's law F = −μ N dP/dt lets the friction grow with the slip speed \
                 without bound. The normal force is n = θ / (S − ξ u C), and where the tips \
                 slip fast enough (at a hard landing, or in contact) the denominator \
                 S − ξ u C reaches zero: n would have to be unbounded, a Painlevé-type \
                 paradox. A friction limit μs caps the friction at μs N, \
                 F = −μs N tanh(μ dP/dt / μs), which keeps the denominator positive while \
                 μs < tan(α + φ)."
            }
            LimitKind::Jamming => {
                "With the friction limit the denominator of the normal force is \
                 (sin(α + φ) − μs tanh(μ dP/dt / μs) cos(α + φ)) / σ. It can reach zero only \
                 where μs ≥ tan(α + φ): the friction the inclined bristle carries then grows \
                 with the normal force faster than the spring pushes back (Painlevé's paradox \
                 of dry friction on an inclined leg). A smaller μs, or a steeper bristle \
                 (larger α), avoids it."
            }
            LimitKind::BristleReachesShaker => {
                "The model's geometry needs the bristles' attachment above their tips, \
                 α + φ < 90°. On the motion found the bristle angle α + φ reaches 90° or more, \
                 so the body would touch the shaker: not a motion of this model."
            }
        }
    }
}

/// A model limit at the current point, as `#model-limit` shows it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModelLimit {
    /// Which limit (`data-kind`).
    pub kind: LimitKind,
    /// The one sentence shown.
    pub sentence: String,
    /// The technical detail behind a click: the condition and the solver's message with
    /// its values.
    pub detail: String,
    /// The setting the page offers to continue with: the friction limit
    /// [`TYPICAL_FRICTION_LIMIT`] where the paper's law meets its unbounded force (None
    /// elsewhere: a limit already set does not help).
    pub suggestion: Option<Suggestion>,
}

/// A setting and the value offered for it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Suggestion {
    /// The setting (serialised as its URL key, e.g. `mus`).
    pub key: SettingKey,
    /// Its value.
    pub value: f64,
}

impl ModelLimit {
    /// The limit met at `point`, if any (see [`LimitKind::of`]).
    pub fn of(point: &PointReport, friction_limit: Option<f64>) -> Option<Self> {
        let kind = LimitKind::of(point, friction_limit)?;
        let solver = match point.full.status {
            FullStatus::ForceBalanceSingular
            | FullStatus::Jamming
            | FullStatus::BristleReachesShaker => point.full.message.as_deref(),
            _ => point.full.hybrid.regime_message.as_deref(),
        };
        let mut detail = kind.explanation().to_string();
        if let Some(mu_s) = friction_limit {
            detail.push_str(&format!(" Here μs = {}.", significant(mu_s, 3)));
        }
        if let Some(m) = solver {
            detail.push_str(&format!(" The solver: {m}."));
        }
        Some(ModelLimit {
            kind,
            sentence: kind.sentence().to_string(),
            detail,
            suggestion: (kind == LimitKind::UnboundedForce && friction_limit.is_none()).then_some(
                Suggestion {
                    key: SettingKey::FrictionLimit,
                    value: TYPICAL_FRICTION_LIMIT,
                },
            ),
        })
    }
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
            HoverStatus::ContactLost => "hops off (contact lost)",
            HoverStatus::ForceBalanceSingular => {
                "no answer, the force would be unbounded (force balance singular)"
            }
            HoverStatus::NotConverged => "no answer found (not converged)",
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
    /// The read-outs of `point`, solved with the friction limit `friction_limit` (None:
    /// the paper's law).
    pub(crate) fn new(point: PointReport, friction_limit: Option<f64>) -> Self {
        let f = frequency_text(point.f_hz);
        let limit = ModelLimit::of(&point, friction_limit);
        let (direction, sentence, detail) = plain_sentence(&point, &f);
        // Where a limit of the model stops it, its plain sentence is the read-out's (its
        // detail is the limit's own, under the bot, `#model-limit`).
        let (sentence, sentence_detail) = match &limit {
            Some(l) => (l.sentence.clone(), None),
            None => (sentence, detail),
        };
        let announcement = match &limit {
            Some(l) => format!("At {} hertz: {}", field_text(point.f_hz), l.sentence),
            None => announcement(&point, direction),
        };
        Readouts {
            announcement,
            shown: shown(&point, direction),
            point,
            direction,
            sentence,
            sentence_detail,
            limit,
        }
    }
}

/// The read-outs' sentence at `point` (`f` its frequency as shown) in plain words, the
/// direction it gives, and the technical detail behind it (the model used, eta, the
/// solver's message), None when there is nothing to add.
fn plain_sentence(point: &PointReport, f: &str) -> (Direction, String, Option<String>) {
    let eta = significant(point.eta, 3);
    let solver = |m: Option<&str>| m.map(|m| format!("The solver: {m}."));
    match (point.full.status, point.full.mean_velocity_mm_s) {
        (FullStatus::Ok, Some(v)) => {
            let dir = if v >= 0.0 {
                Direction::Forward
            } else {
                Direction::Backward
            };
            (
                dir,
                format!("At {f} Hz this bot moves {dir} at {} mm/s.", speak_speed(v)),
                None,
            )
        }
        (FullStatus::ContactLost, _) if hopping_speed(point).is_some() => (
            Direction::Hopping,
            hopping_sentence(point, f),
            Some(format!(
                "At η = {eta} the normal force of the steady motion in contact would turn \
                 negative, so the bot leaves the shaker: this is the hybrid model (contact \
                 and flight in turn), beyond the paper's assumption of permanent contact."
            )),
        ),
        (FullStatus::ContactLost, _) => {
            let (sentence, detail) = lost_sentence(point, f, &eta);
            (Direction::ContactLost, sentence, Some(detail))
        }
        (FullStatus::Jamming | FullStatus::BristleReachesShaker, _) => (
            Direction::ForceBalanceSingular,
            format!("At {f} Hz there is no motion in the model."),
            solver(Some(
                point
                    .full
                    .message
                    .as_deref()
                    .unwrap_or(point.full.status.as_str()),
            )),
        ),
        (FullStatus::ForceBalanceSingular, _) => (
            Direction::ForceBalanceSingular,
            format!(
                "At {f} Hz the friction law asks for an unbounded force while the bot is \
                 still on the ground: the model has no answer here."
            ),
            Some(format!(
                "At η = {eta} the force balance at the bristle tips becomes singular: the \
                 normal force would grow without bound."
            )),
        ),
        _ => (
            Direction::NotConverged,
            format!("At {f} Hz the full model found no answer."),
            Some(
                "Newton's method found no periodic orbit within the page's effort budget."
                    .to_string(),
            ),
        ),
    }
}

/// The sentence where the bot loses contact and the hybrid model has no motion for it (or
/// has not run yet), and its detail: why n turns negative, and the solver's message.
fn lost_sentence(point: &PointReport, f: &str, eta: &str) -> (String, String) {
    let sentence = match point.full.hybrid.regime_message.as_deref() {
        Some(why) => format!(
            "At {f} Hz this bot would hop off the shaker, and the model finds no steady \
             motion: {}.",
            NoMotion::of_message(why).plain()
        ),
        None => format!(
            "At {f} Hz this bot would hop off the shaker: the model of a bot that stays \
             on the ground does not apply."
        ),
    };
    let detail = [
        Some(format!(
            "At η = {eta} the normal force n of the orbit in contact would turn negative \
             (n_min < 0)."
        )),
        point
            .full
            .hybrid
            .regime_message
            .as_deref()
            .map(|m| format!("The solver: {m}.")),
    ]
    .into_iter()
    .flatten()
    .collect::<Vec<_>>()
    .join(" ");
    (sentence, detail)
}

/// What `#mean-velocity` and `#direction` say while a point that the interactive effort
/// left not converged is solved again as the CLI solves it (in a worker).
pub const SOLVING_AGAIN: &str = "solving again…";

impl Readouts {
    /// Mark these read-outs of a point not converged at the page's interactive effort as
    /// being solved again as the CLI's `point` solves it: `#mean-velocity` and
    /// `#direction` say [`SOLVING_AGAIN`] (their `data-value` and `data-state` stay
    /// `not-converged`), and the sentence and the announcement say why.
    pub fn solving_again(&mut self) {
        for r in &mut self.shown {
            if r.id == "mean-velocity" || r.id == "direction" {
                r.text = SOLVING_AGAIN.to_string();
            }
        }
        let f = frequency_text(self.point.f_hz);
        self.sentence = format!(
            "At {f} Hz the page's quick solve found no answer: solving again as the \
             command-line tool does…"
        );
        self.sentence_detail = Some(
            "The quick solve's Newton method found no periodic orbit within the page's \
             interactive effort; a worker solves the point again at the reference effort."
                .to_string(),
        );
        self.announcement = format!(
            "At {} hertz the full model is being solved again.",
            field_text(self.point.f_hz)
        );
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
        (FullStatus::ContactLost, _) => match hopping_speed(point) {
            Some(v) => format!(
                "Hopping at {f} hertz: {} millimetres per second {}.",
                significant(v.abs(), 2),
                if v >= 0.0 { "forward" } else { "backward" }
            ),
            None => format!("Contact lost at {f} hertz: the bot would hop."),
        },
        (FullStatus::ForceBalanceSingular, _) => {
            format!("At {f} hertz the force balance becomes singular: beyond the model's reach.")
        }
        (FullStatus::Jamming, _) => format!("At {f} hertz the bristles jam: no motion."),
        (FullStatus::BristleReachesShaker, _) => {
            format!("At {f} hertz the body would reach the shaker: no motion.")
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
        _ => Readout::maybe(
            "mean-velocity",
            None,
            hopping_text(p).unwrap_or_else(|| direction.text().to_string()),
        ),
    };
    mean_velocity.state = Some(full.status);
    let n_min_text = match (full.n_min, lost) {
        (None, true) => "≤ 0 (contact lost)".to_string(),
        (None, false) => "–".to_string(),
        (Some(n), true) => format!("{} (contact lost)", significant(n, 4)),
        (Some(n), false) => significant(n, 4),
    };
    let direction_text = match direction {
        Direction::Hopping => hopping_text(p).unwrap_or_else(|| direction.text().to_string()),
        _ => direction.text().to_string(),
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
            text: direction_text,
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

/// The hybrid model's mean speed (mm/s) at a contact-lost point where the bot hops.
pub fn hopping_speed(p: &PointReport) -> Option<f64> {
    let h = &p.full.hybrid;
    match (p.full.status, h.regime) {
        (FullStatus::ContactLost, Some(_)) => h.regime_mean_velocity_mm_s.filter(|v| v.is_finite()),
        _ => None,
    }
}

/// "hopping: −2.58 mm/s (period 1, in flight 44%)", or at an irregular point the mean and
/// its standard error, "hopping, irregular: 0.31 ± 0.02 mm/s (in flight 20%)".
fn hopping_text(p: &PointReport) -> Option<String> {
    let v = hopping_speed(p)?;
    let h = &p.full.hybrid;
    let flight = format!("in flight {:.0}%", 100.0 * h.flight_fraction.unwrap_or(0.0));
    let scale = h.regime_mean_w.filter(|w| *w != 0.0).map_or(0.0, |w| v / w);
    Some(match (h.period_multiple, h.regime_mean_w_std_error) {
        (None, Some(e)) => format!(
            "hopping, irregular: {} ± {} mm/s ({flight})",
            significant(v, 3),
            significant(e * scale, 2)
        ),
        (Some(m), _) => format!("hopping: {} mm/s (period {m}, {flight})", significant(v, 3)),
        (None, None) => format!("hopping: {} mm/s ({flight})", significant(v, 3)),
    })
}

/// The sentence at a point where the bot hops.
fn hopping_sentence(p: &PointReport, f: &str) -> String {
    let text = hopping_text(p).unwrap_or_default();
    let way = match hopping_speed(p) {
        Some(v) if v < 0.0 => "backward",
        _ => "forward",
    };
    format!(
        "At {f} Hz this bot hops (its bristles leave the shaker for part of each shake) and \
         moves {way}; {text}."
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::explorer::current_hybrid::CurrentHybrid;
    use crate::explorer::current_point::CurrentPointAnswer;
    use crate::explorer::query::parse_query;
    use crate::explorer::session::Session;

    /// The read-outs at `query` once the current point's hybrid motion is in.
    fn settled(query: &str) -> Readouts {
        let (settings, warnings) = parse_query(query);
        assert!(warnings.is_empty(), "{warnings:?}");
        let mut session = Session::new(settings).expect("valid settings");
        CurrentHybrid::solve_here(&mut session).expect("valid settings");
        session.readouts().clone()
    }

    /// Words a student should not meet first: the solver's quantities and names.
    const JARGON: [&str; 10] = [
        "den",
        "S - xi",
        "S − ξ",
        "eta =",
        "p =",
        "Newton",
        "hybrid",
        "periodic orbit",
        "force balance",
        "n_min",
    ];

    /// Plain words first: the read-outs' sentence in contact (21 Hz), at a hopping point
    /// (mu 1, eta 1, 20 Hz: the hybrid model's motion) and past a limit of the model (12
    /// Hz, eta 1.5: the paper's law at a singular touchdown) names none of [`JARGON`]; the
    /// technical words are in its details (the hybrid model, eta) or, past a limit, in the
    /// limit's own detail under the bot (den = S − ξ u C).
    #[test]
    fn the_sentence_is_plain_and_the_solvers_words_are_in_its_details() {
        for query in ["?f=21", "?mu=1&eta=1&f=20", "?f=12&eta=1.5"] {
            let r = settled(query);
            for word in JARGON {
                assert!(
                    !r.sentence.contains(word),
                    "{query}: {word} in {}",
                    r.sentence
                );
            }
        }
        assert_eq!(settled("?f=21").sentence_detail, None);
        let hopping = settled("?mu=1&eta=1&f=20");
        assert_eq!(hopping.direction, Direction::Hopping);
        let detail = hopping.sentence_detail.expect("details");
        assert!(
            detail.contains("hybrid model") && detail.contains("η = 1"),
            "{detail}"
        );
        let limit = settled("?f=12&eta=1.5");
        assert_eq!(
            limit.sentence_detail, None,
            "the limit's detail is under the bot"
        );
        let detail = &limit.limit.as_ref().expect("a limit").detail;
        assert!(detail.contains("S − ξ u C"), "{detail}");
    }

    /// The prototype shaken hard meets a singular touchdown under the paper's law (the
    /// CLI's `point --freq-hz 12 --eta 1.5` says so in its regime_message): the read-outs
    /// name it in their plain sentence and offer the typical friction limit, with which
    /// the bot hops and no limit is named.
    #[test]
    fn the_paper_laws_unbounded_force_is_named_and_a_friction_limit_offered() {
        let paper = settled("?f=12&eta=1.5");
        let limit = paper.limit.as_ref().expect("a limit of the model");
        assert_eq!(limit.kind, LimitKind::UnboundedForce);
        assert_eq!(paper.sentence, LimitKind::UnboundedForce.sentence());
        assert!(
            limit.detail.contains("singular at a touchdown"),
            "{}",
            limit.detail
        );
        let offer = limit.suggestion.expect("an offer");
        assert_eq!(offer.key, SettingKey::FrictionLimit);
        assert_eq!(offer.value, TYPICAL_FRICTION_LIMIT);
        let with_limit = settled("?f=12&eta=1.5&mus=0.4");
        assert_eq!(with_limit.limit, None);
        assert_eq!(with_limit.direction, Direction::Hopping);
    }

    /// Above tan(alpha) = 0.705 at the prototype's landing, mu_s = 1 jams the bristles
    /// (docs/MODEL.md, "Jamming"): named, with nothing offered.
    #[test]
    fn jamming_is_named_without_an_offer() {
        let jammed = settled("?f=12&eta=0.4&mus=1");
        let limit = jammed.limit.as_ref().expect("a limit of the model");
        assert_eq!(limit.kind, LimitKind::Jamming);
        assert_eq!(limit.suggestion, None);
        assert!(limit.detail.contains("Here μs = 1."), "{}", limit.detail);
    }

    #[test]
    fn direction_tokens_are_the_serialised_names() {
        for d in [
            Direction::Forward,
            Direction::Backward,
            Direction::Hopping,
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
