//! Pinned designs: up to [`MAX_PINS`] full-model curves kept on the chart to compare with
//! the current design, each named by what differs from it.
//!
//! A pin is the full-model curve along f of one design (bot, held amplitude, chart range:
//! a [`FullCurveKey`]). Pinning copies the current complete curve ([`Pins::pin_copy`]):
//! nothing is solved again, and no later change of the settings touches it. A pin read
//! from a link ([`parse_pins`]) starts empty and is filled once from records solved
//! elsewhere ([`Pins::push`]), as the page's own curve is.
//!
//! In the URL (key [`PIN_KEY`]) the pins are separated by `;`, and each is the list of its
//! settings that differ from the defaults, `key:value` separated by `,` (URL keys of the
//! registry; the held amplitude as `eta` or `A`; `default` for the defaults themselves):
//! `pin=k:2.5,alpha:40;M:12,A:0.05`.

use super::full_curve::{FullCurve, FullCurveError, FullCurveKey};
use super::query::quote;
use crate::draw::FullSample;
use crate::error::ParamError;
use crate::format::field_text;
use crate::jobs::settings::{AmplitudeMode, Settings};
use crate::model::registry::{SettingKey, ABSENT_TEXT};
use crate::report::Units;
use std::fmt;

/// Most designs pinned at once.
pub const MAX_PINS: usize = 4;

pub use super::query::PIN_KEY;

/// The token of a pin that is the default design itself.
pub const DEFAULT_TOKEN: &str = "default";

/// The settings a pin keeps from its design, in the order its token lists them: the bot,
/// the held amplitude, the chart range (not f, which the curve does not depend on).
const PIN_SETTINGS: [SettingKey; 11] = [
    SettingKey::Stiffness,
    SettingKey::Angle,
    SettingKey::Length,
    SettingKey::Mass,
    SettingKey::Friction,
    SettingKey::Gravity,
    SettingKey::FrictionLimit,
    SettingKey::Eta,
    SettingKey::Amplitude,
    SettingKey::ChartMinFrequency,
    SettingKey::ChartMaxFrequency,
];

/// The settings that name a pin in its legend entry (the curve's physics): all it keeps
/// but the chart range.
const NAMED_SETTINGS: &[SettingKey] = PIN_SETTINGS.split_at(9).0;

/// Why a pin cannot be added or used.
#[derive(Debug, Clone, PartialEq)]
pub enum PinError {
    /// [`MAX_PINS`] designs are pinned already.
    Full {
        /// The limit.
        max: usize,
    },
    /// The current curve is still computing: (solved, total) frequencies.
    Incomplete {
        /// Frequencies solved.
        done: usize,
        /// Frequencies in all.
        total: usize,
    },
    /// The chart's curve is against another parameter than f: pins hold curves along f.
    NotAlongFrequency,
    /// This design is pinned already.
    AlreadyPinned {
        /// Its pin's number (from 1).
        number: usize,
    },
    /// No pin has this id.
    NoSuchPin {
        /// The id asked for.
        id: u32,
    },
    /// Records for a pin were refused.
    Records(FullCurveError),
}

impl fmt::Display for PinError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PinError::Full { max } => write!(
                f,
                "at most {max} designs can be pinned: remove one to pin this design"
            ),
            PinError::Incomplete { done, total } => write!(
                f,
                "the full model's curve is still computing ({done} of {total} frequencies)"
            ),
            PinError::NotAlongFrequency => f.write_str(
                "pins compare curves against frequency: switch the chart's axis to f to pin",
            ),
            PinError::AlreadyPinned { number } => {
                write!(f, "this design is pinned already (pin {number})")
            }
            PinError::NoSuchPin { id } => write!(f, "no pinned design has id {id}"),
            PinError::Records(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for PinError {}

/// A problem with the `pin` value of a link: that pin (or the rest) is left out.
#[derive(Debug, Clone, PartialEq)]
pub enum PinUrlError {
    /// More than [`MAX_PINS`] pins.
    TooMany {
        /// Pins given.
        given: usize,
    },
    /// A `key:value` item without its colon, or a key that a pin does not keep.
    UnknownItem {
        /// The pin's number (from 1).
        number: usize,
        /// The item as given.
        item: String,
    },
    /// A value that is not a number or is out of range.
    BadValue {
        /// The pin's number (from 1).
        number: usize,
        /// The URL key.
        key: &'static str,
        /// What is wrong.
        error: String,
    },
    /// The pin's settings together are impossible (e.g. collapsing bristles).
    Invalid {
        /// The pin's number (from 1).
        number: usize,
        /// Why.
        error: ParamError,
    },
}

impl fmt::Display for PinUrlError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PinUrlError::TooMany { given } => write!(
                f,
                "{PIN_KEY}: {given} pinned designs given, at most {MAX_PINS} are kept; the rest \
                 are ignored"
            ),
            PinUrlError::UnknownItem { number, item } => write!(
                f,
                "{PIN_KEY}: pin {number} has {}, not a setting as key:value ({}); that pin is \
                 left out",
                quote(item),
                PIN_SETTINGS.map(|k| k.url_key()).join(", ")
            ),
            PinUrlError::BadValue { number, key, error } => write!(
                f,
                "{PIN_KEY}: pin {number}, {key}: {error}; that pin is left out"
            ),
            PinUrlError::Invalid { number, error } => {
                write!(f, "{PIN_KEY}: pin {number}: {error}; that pin is left out")
            }
        }
    }
}

impl std::error::Error for PinUrlError {}

/// The settings of one pin's token (`k:2.5,alpha:40`, or `default`), pin `number`.
fn parse_pin(number: usize, token: &str) -> Result<Settings, PinUrlError> {
    let mut settings = Settings::default();
    let token = token.trim();
    if token == DEFAULT_TOKEN {
        return Ok(settings);
    }
    for item in token.split(',') {
        let unknown = || PinUrlError::UnknownItem {
            number,
            item: item.to_string(),
        };
        let (key, value) = item.split_once(':').ok_or_else(unknown)?;
        let key = SettingKey::from_url_key(key.trim())
            .filter(|k| PIN_SETTINGS.contains(k))
            .ok_or_else(unknown)?;
        let bad = |error: String| PinUrlError::BadValue {
            number,
            key: key.url_key(),
            error,
        };
        let v: f64 = key
            .setting()
            .read(value)
            .ok_or_else(|| bad(format!("{} is not a number", quote(value))))?;
        key.setting().check(v).map_err(|e| bad(e.to_string()))?;
        if key == SettingKey::Amplitude {
            settings.set_mode(AmplitudeMode::ShakerMm);
        }
        settings.set(key, v);
    }
    settings
        .validate()
        .map_err(|error| PinUrlError::Invalid { number, error })?;
    Ok(settings)
}

/// The designs of a link's `pin` value (untrusted, decoded): the valid ones, at most
/// [`MAX_PINS`], in order, and a problem for each one left out.
pub fn parse_pins(text: &str) -> (Vec<Settings>, Vec<PinUrlError>) {
    let tokens: Vec<&str> = text.split(';').filter(|t| !t.trim().is_empty()).collect();
    let mut problems = Vec::new();
    if tokens.len() > MAX_PINS {
        problems.push(PinUrlError::TooMany {
            given: tokens.len(),
        });
    }
    let mut designs = Vec::new();
    for (i, token) in tokens.into_iter().take(MAX_PINS).enumerate() {
        match parse_pin(i + 1, token) {
            Ok(s) => designs.push(s),
            Err(e) => problems.push(e),
        }
    }
    (designs, problems)
}

/// The token of `settings` in the `pin` value: its kept settings that differ from the
/// defaults, the held amplitude whenever it is A (`default` when nothing differs).
pub fn pin_token(settings: &Settings) -> String {
    let defaults = Settings::default();
    let held = settings.mode().held();
    let items: Vec<String> = PIN_SETTINGS
        .iter()
        .filter(|&&key| match key {
            SettingKey::Eta | SettingKey::Amplitude if key != held => false,
            SettingKey::Amplitude => true,
            _ => settings.get(key) != defaults.get(key),
        })
        .map(|&key| {
            format!(
                "{}:{}",
                key.url_key(),
                pin_value(key, settings.get(key), |v| v.to_string())
            )
        })
        .collect();
    if items.is_empty() {
        DEFAULT_TOKEN.to_string()
    } else {
        items.join(",")
    }
}

/// A kept setting's value as text: `none` for an absent optional setting (the paper's
/// friction law), the number as `number` writes it otherwise.
fn pin_value(key: SettingKey, value: f64, number: fn(f64) -> String) -> String {
    if key.setting().is_absent(value) {
        ABSENT_TEXT.to_string()
    } else {
        number(value)
    }
}

/// What differs in `pinned` from `current`, as "k 2.5 mN·m, α 40°" (the held amplitude
/// when it differs, or when the other one is held); "same as now" when nothing does.
pub fn differences(pinned: &Settings, current: &Settings) -> String {
    let held = pinned.mode().held();
    let parts: Vec<String> = NAMED_SETTINGS
        .iter()
        .filter(|&&key| match key {
            SettingKey::Eta | SettingKey::Amplitude => {
                key == held
                    && (current.mode() != pinned.mode() || pinned.get(key) != current.get(key))
            }
            _ => pinned.get(key) != current.get(key),
        })
        .map(|&key| {
            let setting = key.setting();
            let value = setting.with_unit(&pin_value(key, pinned.get(key), field_text));
            format!("{} {value}", setting.symbol)
        })
        .collect();
    if parts.is_empty() {
        "same as now".to_string()
    } else {
        parts.join(", ")
    }
}

/// One pinned design.
#[derive(Debug, Clone)]
pub struct Pin {
    /// The pin's id (stays while it is pinned; numbers shift when one is removed).
    pub id: u32,
    /// The design's settings (f and the units as they were; the curve ignores them).
    pub settings: Settings,
    /// Its full-model curve.
    pub curve: FullCurve,
}

/// The pinned designs, in pinning order.
#[derive(Debug, Clone, Default)]
pub struct Pins {
    list: Vec<Pin>,
    next_id: u32,
}

impl Pins {
    /// The pins, in order (pin n is `list()[n - 1]`).
    pub fn list(&self) -> &[Pin] {
        &self.list
    }

    /// Pin `settings` with a copy of its complete `curve` (nothing is solved again).
    /// Returns the new pin's id.
    pub fn pin_copy(&mut self, settings: &Settings, curve: &FullCurve) -> Result<u32, PinError> {
        if curve.key().along.is_some() {
            return Err(PinError::NotAlongFrequency);
        }
        if let Some(i) = self.list.iter().position(|p| p.curve.key() == curve.key()) {
            return Err(PinError::AlreadyPinned { number: i + 1 });
        }
        if self.list.len() >= MAX_PINS {
            return Err(PinError::Full { max: MAX_PINS });
        }
        if !curve.is_complete() {
            let (done, total) = curve.progress();
            return Err(PinError::Incomplete { done, total });
        }
        Ok(self.add(settings.clone(), curve.clone()))
    }

    /// Pin `settings` with an empty curve, to be filled by [`Pins::push`]; the id, or an
    /// error when the pins are full, the design is pinned already or it is invalid.
    pub fn pin_empty(&mut self, settings: &Settings) -> Result<u32, PinError> {
        let bot = settings
            .validate()
            .map_err(|e| PinError::Records(FullCurveError::Param(e)))?;
        let key = FullCurveKey::of(settings, &bot);
        if let Some(i) = self.list.iter().position(|p| *p.curve.key() == key) {
            return Err(PinError::AlreadyPinned { number: i + 1 });
        }
        if self.list.len() >= MAX_PINS {
            return Err(PinError::Full { max: MAX_PINS });
        }
        let curve = FullCurve::new(key).map_err(|e| PinError::Records(FullCurveError::Param(e)))?;
        Ok(self.add(settings.clone(), curve))
    }

    fn add(&mut self, settings: Settings, curve: FullCurve) -> u32 {
        let id = self.next_id;
        self.next_id += 1;
        self.list.push(Pin {
            id,
            settings,
            curve,
        });
        id
    }

    /// Remove pin `id`.
    pub fn remove(&mut self, id: u32) -> Result<(), PinError> {
        let i = self.index(id)?;
        self.list.remove(i);
        Ok(())
    }

    /// Remove every pin.
    pub fn clear(&mut self) {
        self.list.clear();
    }

    fn index(&self, id: u32) -> Result<usize, PinError> {
        self.list
            .iter()
            .position(|p| p.id == id)
            .ok_or(PinError::NoSuchPin { id })
    }

    /// Take records solved elsewhere for pin `id` (see [`FullCurve::push`]); whether its
    /// curve is now complete.
    pub fn push(&mut self, id: u32, records: &[f64]) -> Result<bool, PinError> {
        let i = self.index(id)?;
        let curve = &mut self.list[i].curve;
        curve.push(records).map_err(PinError::Records)?;
        Ok(curve.is_complete())
    }

    /// The `pin` value of the URL (empty without pins).
    pub fn url_value(&self) -> String {
        self.list
            .iter()
            .map(|p| pin_token(&p.settings))
            .collect::<Vec<_>>()
            .join(";")
    }

    /// Each pin's legend text against `current`: "pin 1: k 2.5 mN·m, α 40°".
    pub fn labels(&self, current: &Settings) -> Vec<String> {
        self.list
            .iter()
            .enumerate()
            .map(|(i, p)| format!("pin {}: {}", i + 1, differences(&p.settings, current)))
            .collect()
    }

    /// The pins' blocks of a CSV export: per pin a comment line naming it, then its rows
    /// under `pin,f_hz,mean_w,mean_velocity_mm_s,status` (empty without pins).
    pub fn csv_blocks(&self, current: &Settings) -> String {
        let mut out = String::new();
        for (i, (label, p)) in self.labels(current).iter().zip(&self.list).enumerate() {
            let number = i + 1;
            out.push_str(&format!(
                "# {label} ({PIN_KEY} token {}; {} of {} frequencies)\n\
                 pin,f_hz,mean_w,mean_velocity_mm_s,status\n",
                pin_token(&p.settings),
                p.curve.progress().0,
                p.curve.progress().1
            ));
            for r in p.curve.reports() {
                use crate::format::{csv, csv_opt as opt};
                out.push_str(&format!(
                    "{number},{},{},{},{}\n",
                    csv(r.f_hz),
                    opt(r.full.mean_w),
                    opt(r.full.mean_velocity_mm_s),
                    r.full.status
                ));
            }
        }
        out
    }

    /// Each pin's samples in `units` (frequency order), with its legend text.
    pub fn samples(
        &self,
        current: &Settings,
        units: Units,
    ) -> Vec<(String, Vec<(f64, FullSample)>)> {
        self.labels(current)
            .into_iter()
            .zip(&self.list)
            .map(|(label, p)| (label, p.curve.samples(units)))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pin_token_lists_what_differs_from_the_defaults_and_reads_back() {
        let mut s = Settings::default();
        assert_eq!(pin_token(&s), "default");
        s.set(SettingKey::Stiffness, 2.5);
        s.set(SettingKey::Angle, 40.0);
        s.set(SettingKey::Frequency, 9.0);
        assert_eq!(pin_token(&s), "k:2.5,alpha:40");
        let mut a = Settings::default();
        a.set_mode(AmplitudeMode::ShakerMm);
        a.set(SettingKey::Mass, 12.0);
        let text = format!("{};{}", pin_token(&s), pin_token(&a));
        let (designs, problems) = parse_pins(&text);
        assert!(problems.is_empty(), "{problems:?}");
        assert_eq!(designs.len(), 2);
        let key = |s: &Settings| FullCurveKey::of(s, &s.validate().expect("valid"));
        assert_eq!(key(&designs[0]), key(&s));
        assert_eq!(key(&designs[1]), key(&a));
        assert_eq!(designs[1].mode(), AmplitudeMode::ShakerMm);
        assert_eq!(parse_pins("default").0.len(), 1);
    }

    /// A pin keeps the friction law: the limit goes into its token and reads back into a
    /// curve key of the same law; against a design without it the difference says `none`.
    #[test]
    fn a_pin_keeps_the_friction_limit() {
        let mut s = Settings::default();
        s.set(SettingKey::FrictionLimit, 0.4);
        assert_eq!(pin_token(&s), "mus:0.4");
        let (designs, problems) = parse_pins(&pin_token(&s));
        assert!(problems.is_empty(), "{problems:?}");
        assert_eq!(designs[0].get(SettingKey::FrictionLimit), 0.4);
        let key = |s: &Settings| FullCurveKey::of(s, &s.validate().expect("valid"));
        assert_eq!(key(&designs[0]), key(&s));
        let paper = Settings::default();
        assert_ne!(key(&paper), key(&s));
        assert_eq!(differences(&s, &paper), "μs 0.4");
        assert_eq!(differences(&paper, &s), "μs none");
    }

    #[test]
    fn bad_pins_are_left_out_with_a_reason_and_extra_ones_ignored() {
        let (designs, problems) = parse_pins("k:2;k:abc;x:1;k:0.1,M:100;k:3;k:4;k:5");
        assert_eq!(designs.len(), 1, "{problems:?}");
        assert!(matches!(problems[0], PinUrlError::TooMany { given: 7 }));
        assert!(matches!(
            problems[1],
            PinUrlError::BadValue { number: 2, .. }
        ));
        assert!(matches!(
            problems[2],
            PinUrlError::UnknownItem { number: 3, .. }
        ));
        assert!(matches!(
            problems[3],
            PinUrlError::Invalid { number: 4, .. }
        ));
        assert!(
            problems[3].to_string().contains("collapse"),
            "{}",
            problems[3]
        );
    }

    #[test]
    fn labels_name_what_differs_from_the_current_design() {
        let current = Settings::default();
        let mut pinned = current.clone();
        pinned.set(SettingKey::Stiffness, 2.5);
        pinned.set(SettingKey::Angle, 40.0);
        assert_eq!(differences(&pinned, &current), "k 2.5 mN·m, α 40°");
        assert_eq!(differences(&current, &current), "same as now");
        let mut held_a = current.clone();
        held_a.set_mode(AmplitudeMode::ShakerMm);
        assert!(differences(&held_a, &current).starts_with("A "));
    }

    #[test]
    fn pinning_copies_a_complete_curve_and_keeps_the_limit() {
        let mut pins = Pins::default();
        let mut s = Settings::default();
        let curve =
            |s: &Settings| FullCurve::new(FullCurveKey::of(s, &s.validate().expect("valid")));
        let partial = curve(&s).expect("a curve");
        assert!(matches!(
            pins.pin_copy(&s, &partial),
            Err(PinError::Incomplete { done: 0, .. })
        ));
        for k in [2.0, 3.0, 4.0, 5.0] {
            s.set(SettingKey::Stiffness, k);
            assert!(pins.pin_empty(&s).is_ok());
        }
        assert_eq!(
            pins.pin_empty(&s),
            Err(PinError::AlreadyPinned { number: 4 })
        );
        s.set(SettingKey::Stiffness, 6.0);
        assert_eq!(pins.pin_empty(&s), Err(PinError::Full { max: MAX_PINS }));
        let first = pins.list()[0].id;
        assert!(pins.remove(first).is_ok());
        assert_eq!(pins.list().len(), 3);
        assert_eq!(pins.remove(first), Err(PinError::NoSuchPin { id: first }));
        assert_eq!(pins.url_value(), "k:3;k:4;k:5");
    }
}
