//! The one registry of user-facing settings: every setting of the explorer and the CLI is
//! declared here once, with its symbol, long and short name, unit (plain and as the page
//! writes it), valid range and meaning, page range (slider), map range, URL key, DOM ids,
//! CLI flag, CSV column and default. The URL parser and writer, the CLI's parsing and
//! help, the [`Settings`](crate::jobs::settings::Settings) access, the page's controls
//! (through the wasm boundary), the chart's and the map's axis titles, the pins' legends
//! and the CSV headers are all driven by [`SETTINGS`]; `tests/registry.rs` checks that the
//! registry is complete and consistent and that `www/index.html` agrees with it.
//!
//! # Adding a setting
//!
//! A setting is added in three places, and nowhere else:
//!
//! 1. **Here**: a [`SettingKey`] variant (in URL order), its [`ParamSpec`] constant (name,
//!    unit, range, the CLI's default, meaning), its [`Setting`] entry in [`SETTINGS`] at the
//!    same position (symbol, names, unit sign, URL key, DOM ids, CLI flag, CSV column,
//!    [`Part`], `optional`, map range, page default, slider) and the key in
//!    [`SettingKey::ALL`]; the arrays' lengths follow.
//! 2. **The model**: its field in [`BotUi`](crate::model::BotUi) and
//!    [`BotParams`](crate::model::BotParams) (a [`Part::Bot`] setting), its key in
//!    `BotUi::KEYS` and its arm in `BotUi::field_mut` (behind `BotUi::get` / `BotUi::set`,
//!    the one way a value is read and set, used by the CLI, sweeps, maps, sensitivities
//!    and designs), its check in `BotParams::from_ui_values` and `validate` and its
//!    conversion in `BotParams::from_ui_unchecked`; or its arm in `Drive::set` (a
//!    [`Part::Drive`] setting); and the explorer's stored value in `Settings` (`get` and
//!    `field_mut`).
//! 3. **The code that uses its value**: the equations that the new parameter changes.
//!
//! Everything else follows from the registry: the URL both ways, the CLI's flags and
//! help, the page's controls and read-outs, the axis titles, the pins' legends, the CSV
//! columns. An optional setting (absent means the effect is not there, for example a
//! friction limit) is declared with `optional: true` and `default: None`, stored as an
//! `Option<f64>` in [`BotParams`](crate::model::BotParams) and as a number that is
//! [`ABSENT`] (infinity, written `none`) in the UI layers; it is left out of the URL and
//! the CLI when absent.

use crate::error::ParamError;
use serde::{Serialize, Serializer};

/// One user-facing parameter's physical side: its name (as in the error messages), unit,
/// allowed range and the paper's prototype value (the CLI's default). Ranges are inclusive
/// and in UI units. Each setting's spec is declared in [`crate::model::registry`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ParamSpec {
    /// Name in error messages, e.g. "mass".
    pub name: &'static str,
    /// UI unit, e.g. "g"; empty for dimensionless values.
    pub unit: &'static str,
    /// Smallest allowed value.
    pub min: f64,
    /// Largest allowed value.
    pub max: f64,
    /// The paper's prototype value, used by the CLI when the flag is not given.
    pub default: f64,
    /// What it is, in words.
    pub meaning: &'static str,
}

impl ParamSpec {
    /// Check that `value` is finite and inside `[min, max]`.
    pub fn check(&self, value: f64) -> Result<f64, ParamError> {
        if !value.is_finite() {
            return Err(ParamError::NotFinite {
                name: self.name,
                value,
            });
        }
        if value < self.min || value > self.max {
            return Err(ParamError::OutOfRange {
                name: self.name,
                value,
                min: self.min,
                max: self.max,
                unit: self.unit,
            });
        }
        Ok(value)
    }
}

/// Body mass M (g). Paper prototype: 10.5 g.
pub const MASS: ParamSpec = ParamSpec {
    name: "mass",
    unit: "g",
    min: 0.01,
    max: 10_000.0,
    default: 10.5,
    meaning: "body mass M",
};
/// Bristle free length L (mm). Paper prototype: 8 mm.
pub const LENGTH: ParamSpec = ParamSpec {
    name: "length",
    unit: "mm",
    min: 0.01,
    max: 1_000.0,
    default: 8.0,
    meaning: "bristle free length L",
};
/// Friction coefficient mu in F = -mu N dP/dt (s/m). Paper prototype: 5.
pub const FRICTION: ParamSpec = ParamSpec {
    name: "friction",
    unit: "s/m",
    min: 1e-3,
    max: 1e4,
    default: 5.0,
    meaning: "friction coefficient mu (F = -mu N dP/dt)",
};
/// Total rotational stiffness of the bristles k (mN·m/rad). Paper prototype: 3.5 mN·m.
pub const STIFFNESS: ParamSpec = ParamSpec {
    name: "stiffness",
    unit: "mN·m",
    min: 1e-3,
    max: 1e5,
    default: 3.5,
    meaning: "total rotational bristle stiffness k",
};
/// Unloaded bristle inclination from the vertical alpha (deg). Paper prototype: 35.2 deg.
pub const ANGLE: ParamSpec = ParamSpec {
    name: "angle",
    unit: "deg",
    min: 0.5,
    max: 89.0,
    default: 35.2,
    meaning: "unloaded bristle inclination alpha from the vertical",
};
/// Gravitational acceleration g (m/s²). Default 9.81.
pub const GRAVITY: ParamSpec = ParamSpec {
    name: "gravity",
    unit: "m/s²",
    min: 0.01,
    max: 1_000.0,
    default: 9.81,
    meaning: "gravitational acceleration g",
};
/// Friction limit mu_s (dimensionless) of the saturated law F = -mu_s N tanh(mu dP/dt /
/// mu_s): at most mu_s N, the paper's F = -mu N dP/dt at slow slip. Optional: absent (the
/// value [`ABSENT`]) is the paper's law. Its `default` is only the end of its range, never
/// used: an optional setting is absent unless given.
pub const FRICTION_LIMIT: ParamSpec = ParamSpec {
    name: "friction limit",
    unit: "",
    min: 0.01,
    max: 1e12,
    default: 1e12,
    meaning: "friction limit mu_s (F = -mu_s N tanh(mu dP/dt / mu_s)), or none for the paper's law",
};
/// The value an optional setting has where the UI layers hold it as a number and it is
/// absent (its effect not there): infinity, which for the friction limit is exactly the
/// paper's law (g(u) -> u as mu_s -> infinity). Written `none` in the URL and the CLI.
pub const ABSENT: f64 = f64::INFINITY;
/// How an absent optional setting is written (URL value, CLI value, number field).
pub const ABSENT_TEXT: &str = "none";

/// Shaker frequency f (Hz); the default is the CLI's.
pub const FREQUENCY: ParamSpec = ParamSpec {
    name: "frequency",
    unit: "Hz",
    min: 0.1,
    max: 2_000.0,
    default: 14.0,
    meaning: "shaker frequency f",
};
/// Dimensionless shaker acceleration eta = A Omega² / g.
pub const ETA: ParamSpec = ParamSpec {
    name: "eta",
    unit: "",
    min: -5.0,
    max: 5.0,
    default: 0.1,
    meaning: "dimensionless shaker acceleration eta = A (2 pi f)^2 / g",
};
/// Shaker amplitude A (mm) (vertical motion A sin(Omega t)).
pub const AMPLITUDE: ParamSpec = ParamSpec {
    name: "amplitude",
    unit: "mm",
    min: -1_000.0,
    max: 1_000.0,
    default: 0.127,
    meaning: "shaker amplitude A (motion A sin(2 pi f t))",
};

/// The explorer's default shaker frequency: the paper's second filmed run (Sec. 3.3).
pub const DEFAULT_FREQ_HZ: f64 = 21.0;
/// The explorer's default eta: small enough for the linear theories, large enough to see
/// the motion.
pub const DEFAULT_ETA: f64 = 0.1;

/// A user-facing setting, in the order of [`SETTINGS`] (which is the URL's order).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SettingKey {
    /// Total rotational bristle stiffness k (mN·m), URL key `k`.
    Stiffness,
    /// Unloaded bristle angle alpha (deg), URL key `alpha`.
    Angle,
    /// Shaker frequency f (Hz), URL key `f`.
    Frequency,
    /// Body mass M (g), URL key `M`.
    Mass,
    /// Bristle free length L (mm), URL key `L`.
    Length,
    /// Friction coefficient mu (s/m), URL key `mu`.
    Friction,
    /// Dimensionless shaker acceleration eta, URL key `eta`.
    Eta,
    /// Shaker amplitude A (mm), URL key `A`.
    Amplitude,
    /// Gravitational acceleration g (m/s²), URL key `g`.
    Gravity,
    /// Friction limit mu_s (1), URL key `mus`; optional (absent: the paper's law).
    FrictionLimit,
    /// Lowest frequency of the chart or curve (Hz), URL key `fmin`.
    ChartMinFrequency,
    /// Highest frequency of the chart or curve (Hz), URL key `fmax`.
    ChartMaxFrequency,
}

/// A range slider next to a setting's number field, in the setting's unit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Slider {
    /// Left end of the slider.
    pub min: f64,
    /// Right end of the slider.
    pub max: f64,
    /// Slider step.
    pub step: f64,
    /// When the slider can switch to a log scale over the same span (checkbox
    /// `` `<dom_id>-log` ``), its step there in decades.
    pub log_step: Option<f64>,
}

/// Which part of the problem a setting belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Part {
    /// The bot: a field of [`BotUi`](crate::model::BotUi) (and of
    /// [`BotParams`](crate::model::BotParams) in SI units).
    Bot,
    /// The shaker's drive: f, or the held amplitude eta or A (a
    /// [`Drive`](crate::model::Drive)).
    Drive,
    /// The chart's view (its frequency range), no physics.
    Chart,
}

/// The range the design map spans a setting over when the page maps it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MapRange {
    /// From the first value to the second, in the setting's unit.
    Between(f64, f64),
    /// The chart's frequency range (`fmin` to `fmax`), for f.
    ChartFrequencies,
}

/// Everything known about one setting.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Setting {
    /// Which setting this is (serialised as its URL key).
    pub key: SettingKey,
    /// Its symbol as the page writes it (`k`, `α`, `f min`).
    pub symbol: &'static str,
    /// What it is, in words, for titles and sentences (`bristle stiffness`).
    pub name: &'static str,
    /// A shorter name for narrow charts (`stiffness`).
    pub short_name: &'static str,
    /// Its unit as the page writes it after a number (`mN·m`, `°`; empty for eta): see
    /// [`Setting::with_unit`]. [`ParamSpec::unit`] is the plain-text unit of messages, CSV
    /// comments and the map's titles (`deg`).
    pub unit_sign: &'static str,
    /// Its CSV column and JSON field (`stiffness_mnm`): the CLI flag with underscores.
    pub csv_column: &'static str,
    /// The bot, the drive or the chart.
    pub part: Part,
    /// Whether it may be absent (left out of the URL and the CLI; absent means the
    /// effect it stands for is not there). Such a setting has no `default`.
    pub optional: bool,
    /// The design map's range over it, `None` where it cannot be mapped nor varied.
    pub map_range: Option<MapRange>,
    /// What the page calls it.
    pub label: &'static str,
    /// Its key in the URL query.
    pub url_key: &'static str,
    /// The id of its range input, or of its number field when it has no slider.
    pub dom_id: &'static str,
    /// The id of its number field.
    pub field_id: &'static str,
    /// Its CLI flag, if the CLI takes it.
    pub cli_flag: Option<&'static str>,
    /// Unit, valid range, meaning and the CLI's default (the paper's prototype).
    pub range: ParamSpec,
    /// The explorer's default; `None` when it follows from other settings (A follows eta).
    pub default: Option<f64>,
    /// The range slider, if it has one.
    pub slider: Option<Slider>,
}

const fn slider(min: f64, max: f64, step: f64) -> Option<Slider> {
    Some(Slider {
        min,
        max,
        step,
        log_step: None,
    })
}

/// Every setting, in [`SettingKey`] order (the order of the keys in the URL).
pub const SETTINGS: [Setting; 12] = [
    Setting {
        key: SettingKey::Stiffness,
        symbol: "k",
        name: "bristle stiffness",
        short_name: "stiffness",
        unit_sign: "mN·m",
        csv_column: "stiffness_mnm",
        part: Part::Bot,
        optional: false,
        map_range: Some(MapRange::Between(0.5, 50.0)),
        label: "Bristle stiffness k",
        url_key: "k",
        dom_id: "stiffness",
        field_id: "stiffness-value",
        cli_flag: Some("--stiffness-mnm"),
        range: STIFFNESS,
        default: Some(STIFFNESS.default),
        slider: Some(Slider {
            min: 0.5,
            max: 50.0,
            step: 0.01,
            log_step: Some(0.001),
        }),
    },
    Setting {
        key: SettingKey::Angle,
        symbol: "α",
        name: "bristle angle",
        short_name: "angle",
        unit_sign: "°",
        csv_column: "alpha_deg",
        part: Part::Bot,
        optional: false,
        map_range: Some(MapRange::Between(5.0, 75.0)),
        label: "Bristle angle α (from vertical, unloaded)",
        url_key: "alpha",
        dom_id: "angle",
        field_id: "angle-value",
        cli_flag: Some("--alpha-deg"),
        range: ANGLE,
        default: Some(ANGLE.default),
        slider: slider(5.0, 75.0, 0.1),
    },
    Setting {
        key: SettingKey::Frequency,
        symbol: "f",
        name: "shaker frequency",
        short_name: "frequency",
        unit_sign: "Hz",
        csv_column: "freq_hz",
        part: Part::Drive,
        optional: false,
        map_range: Some(MapRange::ChartFrequencies),
        label: "Shaker frequency f",
        url_key: "f",
        dom_id: "frequency",
        field_id: "frequency-value",
        cli_flag: Some("--freq-hz"),
        range: FREQUENCY,
        default: Some(DEFAULT_FREQ_HZ),
        slider: slider(0.5, 100.0, 0.1),
    },
    Setting {
        key: SettingKey::Mass,
        symbol: "M",
        name: "body mass",
        short_name: "mass",
        unit_sign: "g",
        csv_column: "mass_g",
        part: Part::Bot,
        optional: false,
        map_range: Some(MapRange::Between(1.0, 100.0)),
        label: "Body mass M",
        url_key: "M",
        dom_id: "mass",
        field_id: "mass-value",
        cli_flag: Some("--mass-g"),
        range: MASS,
        default: Some(MASS.default),
        slider: slider(1.0, 100.0, 0.1),
    },
    Setting {
        key: SettingKey::Length,
        symbol: "L",
        name: "bristle length",
        short_name: "length",
        unit_sign: "mm",
        csv_column: "length_mm",
        part: Part::Bot,
        optional: false,
        map_range: Some(MapRange::Between(1.0, 30.0)),
        label: "Bristle length L",
        url_key: "L",
        dom_id: "length",
        field_id: "length-value",
        cli_flag: Some("--length-mm"),
        range: LENGTH,
        default: Some(LENGTH.default),
        slider: slider(1.0, 30.0, 0.1),
    },
    Setting {
        key: SettingKey::Friction,
        symbol: "μ",
        name: "friction coefficient",
        short_name: "friction",
        unit_sign: "s/m",
        csv_column: "mu",
        part: Part::Bot,
        optional: false,
        map_range: Some(MapRange::Between(0.1, 50.0)),
        label: "Friction coefficient μ",
        url_key: "mu",
        dom_id: "friction",
        field_id: "friction-value",
        cli_flag: Some("--mu"),
        range: FRICTION,
        default: Some(FRICTION.default),
        slider: slider(0.1, 50.0, 0.1),
    },
    Setting {
        key: SettingKey::Eta,
        symbol: "η",
        name: "shaker acceleration",
        short_name: "acceleration",
        unit_sign: "",
        csv_column: "eta",
        part: Part::Drive,
        optional: false,
        map_range: Some(MapRange::Between(0.0, 1.5)),
        label: "Shaker acceleration η = AΩ²/g",
        url_key: "eta",
        dom_id: "eta",
        field_id: "eta-value",
        cli_flag: Some("--eta"),
        range: ETA,
        default: Some(DEFAULT_ETA),
        slider: slider(0.0, 1.5, 0.005),
    },
    Setting {
        key: SettingKey::Amplitude,
        symbol: "A",
        name: "shaker amplitude",
        short_name: "amplitude",
        unit_sign: "mm",
        csv_column: "amplitude_mm",
        part: Part::Drive,
        optional: false,
        map_range: None,
        label: "Shaker amplitude A",
        url_key: "A",
        dom_id: "amplitude",
        field_id: "amplitude-value",
        cli_flag: Some("--amplitude-mm"),
        range: AMPLITUDE,
        default: None,
        slider: slider(0.0, 2.0, 0.001),
    },
    Setting {
        key: SettingKey::Gravity,
        symbol: "g",
        name: "gravitational acceleration",
        short_name: "gravity",
        unit_sign: "m/s²",
        csv_column: "gravity",
        part: Part::Bot,
        optional: false,
        map_range: None,
        label: "Gravity g",
        url_key: "g",
        dom_id: "gravity",
        field_id: "gravity-value",
        cli_flag: Some("--gravity"),
        range: GRAVITY,
        default: Some(GRAVITY.default),
        slider: slider(0.5, 30.0, 0.01),
    },
    Setting {
        key: SettingKey::FrictionLimit,
        symbol: "μs",
        name: "friction limit",
        short_name: "friction limit",
        unit_sign: "",
        csv_column: "friction_limit",
        part: Part::Bot,
        optional: true,
        map_range: Some(MapRange::Between(0.1, 2.0)),
        label: "Friction limit μs (none: the paper's law)",
        url_key: "mus",
        dom_id: "friction-limit",
        field_id: "friction-limit-value",
        cli_flag: Some("--friction-limit"),
        range: FRICTION_LIMIT,
        default: None,
        slider: slider(0.1, 2.0, 0.01),
    },
    Setting {
        key: SettingKey::ChartMinFrequency,
        symbol: "f min",
        name: "lowest chart frequency",
        short_name: "chart from",
        unit_sign: "Hz",
        csv_column: "f_min_hz",
        part: Part::Chart,
        optional: false,
        map_range: None,
        label: "Chart from",
        url_key: "fmin",
        dom_id: "fmin",
        field_id: "fmin",
        cli_flag: Some("--f-min-hz"),
        range: FREQUENCY,
        default: Some(1.0),
        slider: None,
    },
    Setting {
        key: SettingKey::ChartMaxFrequency,
        symbol: "f max",
        name: "highest chart frequency",
        short_name: "chart to",
        unit_sign: "Hz",
        csv_column: "f_max_hz",
        part: Part::Chart,
        optional: false,
        map_range: None,
        label: "Chart to",
        url_key: "fmax",
        dom_id: "fmax",
        field_id: "fmax",
        cli_flag: Some("--f-max-hz"),
        range: FREQUENCY,
        default: Some(60.0),
        slider: None,
    },
];

/// A number's text followed by a unit sign as the page writes it: "2.5 mN·m", "40°" (the
/// degree sign set close), "0.1" (no unit).
pub fn with_unit_sign(number: &str, unit_sign: &str) -> String {
    match unit_sign {
        "" => number.to_string(),
        "°" => format!("{number}°"),
        unit => format!("{number} {unit}"),
    }
}

impl Setting {
    /// Read a value as given in the URL or the CLI: a number, or `none` ([`ABSENT`]) for an
    /// optional setting; `None` for text that is neither.
    pub fn read(&self, text: &str) -> Option<f64> {
        let text = text.trim();
        if self.optional && text == ABSENT_TEXT {
            return Some(ABSENT);
        }
        text.parse::<f64>().ok()
    }

    /// Check a value against the valid range; an optional setting may also be absent
    /// ([`ABSENT`]).
    pub fn check(&self, value: f64) -> Result<f64, ParamError> {
        if self.optional && value == ABSENT {
            return Ok(value);
        }
        self.range.check(value)
    }

    /// Whether `value` is an optional setting's absence.
    pub fn is_absent(&self, value: f64) -> bool {
        self.optional && value == ABSENT
    }

    /// A number's text followed by this setting's unit sign: "2.5 mN·m", "40°" (the degree
    /// sign set close), "0.1" (no unit).
    pub fn with_unit(&self, number: &str) -> String {
        with_unit_sign(number, self.unit_sign)
    }

    /// The range of its page control: the slider's, else the whole valid range.
    pub fn page_range(&self) -> (f64, f64) {
        self.slider
            .map_or((self.range.min, self.range.max), |s| (s.min, s.max))
    }

    /// The design map's axis titles over it, longest first, with the plain-text unit:
    /// "bristle angle α (deg)", "angle α (deg)", "α (deg)".
    pub fn map_titles(&self) -> Vec<String> {
        let unit = match self.range.unit {
            "" => String::new(),
            u => format!(" ({u})"),
        };
        vec![
            format!("{} {}{unit}", self.name, self.symbol),
            format!("{} {}{unit}", self.short_name, self.symbol),
            format!("{}{unit}", self.symbol),
        ]
    }
}

impl SettingKey {
    /// Every key, in the order of [`SETTINGS`].
    pub const ALL: [SettingKey; 12] = [
        SettingKey::Stiffness,
        SettingKey::Angle,
        SettingKey::Frequency,
        SettingKey::Mass,
        SettingKey::Length,
        SettingKey::Friction,
        SettingKey::Eta,
        SettingKey::Amplitude,
        SettingKey::Gravity,
        SettingKey::FrictionLimit,
        SettingKey::ChartMinFrequency,
        SettingKey::ChartMaxFrequency,
    ];

    /// This setting's registry entry.
    pub const fn setting(self) -> &'static Setting {
        &SETTINGS[self as usize]
    }

    /// Its key in the URL query.
    pub const fn url_key(self) -> &'static str {
        self.setting().url_key
    }

    /// Its unit, valid range and meaning.
    pub const fn range(self) -> ParamSpec {
        self.setting().range
    }

    /// The setting with URL key `key` (the one place where key text is looked up).
    pub fn from_url_key(key: &str) -> Option<SettingKey> {
        SETTINGS.iter().find(|s| s.url_key == key).map(|s| s.key)
    }

    /// The setting with CLI flag `flag` (e.g. `--mass-g`).
    pub fn from_cli_flag(flag: &str) -> Option<SettingKey> {
        SETTINGS
            .iter()
            .find(|s| s.cli_flag == Some(flag))
            .map(|s| s.key)
    }

    /// The settings of `part`, in registry order.
    pub fn of_part(part: Part) -> impl Iterator<Item = SettingKey> {
        SETTINGS
            .iter()
            .filter(move |s| s.part == part)
            .map(|s| s.key)
    }

    /// Its CLI flag; the name of its URL key for settings the CLI does not take.
    pub fn cli_flag(self) -> &'static str {
        self.setting().cli_flag.unwrap_or(self.url_key())
    }
}

impl Serialize for SettingKey {
    /// A key serialises as its URL key.
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.url_key())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_index_their_own_entries_and_are_unique() {
        for (i, key) in SettingKey::ALL.iter().enumerate() {
            assert_eq!(SETTINGS[i].key, *key);
            assert_eq!(SettingKey::from_url_key(key.url_key()), Some(*key));
            if let Some(flag) = key.setting().cli_flag {
                assert_eq!(SettingKey::from_cli_flag(flag), Some(*key));
            }
        }
        assert_eq!(SettingKey::from_url_key("units"), None);
    }
}
