//! One parameter varied over a range with the others held: the axis of an any-parameter
//! sweep (the chart's `#x-axis`, `bristlebot curve --vary`) and of the design map.
//!
//! The varied parameter is applied to a full [`Settings`] through [`Settings::set`], so the
//! amplitude rule of the chart carries over: varying f keeps whichever of eta and A is held;
//! varying eta holds eta.

use std::fmt;

use super::settings::{AmplitudeMode, Settings};
use crate::error::{num, ParamError};
use crate::model::registry::SettingKey;

/// A parameter a sweep or a map may vary: the settings that change the physics of one
/// operating point (not g, which the page does not offer, nor A, which follows eta).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum VariedParameter {
    /// Shaker frequency f (Hz).
    Frequency,
    /// Total rotational bristle stiffness k (mN·m).
    Stiffness,
    /// Unloaded bristle angle alpha (deg).
    Angle,
    /// Bristle free length L (mm).
    Length,
    /// Body mass M (g).
    Mass,
    /// Friction coefficient mu (s/m).
    Friction,
    /// Dimensionless shaker acceleration eta.
    Eta,
    /// Friction limit mu_s of the saturated law (1); varying it sets it at every point.
    FrictionLimit,
}

impl VariedParameter {
    /// Every parameter that may be varied, in the order the page lists them.
    pub const ALL: [VariedParameter; 8] = [
        VariedParameter::Frequency,
        VariedParameter::Stiffness,
        VariedParameter::Angle,
        VariedParameter::Length,
        VariedParameter::Mass,
        VariedParameter::Friction,
        VariedParameter::Eta,
        VariedParameter::FrictionLimit,
    ];

    /// The registry setting this parameter is.
    pub const fn key(self) -> SettingKey {
        match self {
            VariedParameter::Frequency => SettingKey::Frequency,
            VariedParameter::Stiffness => SettingKey::Stiffness,
            VariedParameter::Angle => SettingKey::Angle,
            VariedParameter::Length => SettingKey::Length,
            VariedParameter::Mass => SettingKey::Mass,
            VariedParameter::Friction => SettingKey::Friction,
            VariedParameter::Eta => SettingKey::Eta,
            VariedParameter::FrictionLimit => SettingKey::FrictionLimit,
        }
    }

    /// The varied parameter that is registry setting `key`, if it may be varied.
    pub fn from_key(key: SettingKey) -> Option<VariedParameter> {
        Self::ALL.into_iter().find(|p| p.key() == key)
    }

    /// The parameter with URL key `key` (`f`, `k`, `alpha`, `L`, `M`, `mu`, `eta`, `mus`).
    pub fn from_url_key(key: &str) -> Option<VariedParameter> {
        SettingKey::from_url_key(key).and_then(Self::from_key)
    }

    /// The parameter named by its CLI flag, with or without the leading dashes
    /// (`freq-hz`, `--alpha-deg`, `stiffness-mnm`, ...).
    pub fn from_flag_name(name: &str) -> Option<VariedParameter> {
        let bare = name.trim_start_matches('-');
        Self::ALL
            .into_iter()
            .find(|p| p.key().cli_flag().trim_start_matches('-') == bare)
    }

    /// Its URL key (`f`, `k`, ...).
    pub const fn url_key(self) -> &'static str {
        self.key().url_key()
    }

    /// Its CLI flag without the dashes (`freq-hz`, `alpha-deg`, ...).
    pub fn flag_name(self) -> &'static str {
        self.key().cli_flag().trim_start_matches('-')
    }

    /// Its CSV column as the registry names it (`freq_hz`, `alpha_deg`, `stiffness_mnm`).
    pub fn column_name(self) -> String {
        self.key().setting().csv_column.to_string()
    }

    /// Its unit as the registry states it (empty for eta).
    pub const fn unit(self) -> &'static str {
        self.key().range().unit
    }

    /// What the page calls it (the registry's label).
    pub const fn label(self) -> &'static str {
        self.key().setting().label
    }

    /// Whether it spans decades and is mapped, scanned and optimised on a log scale (k, M
    /// and mu: their sliders run over two to three decades).
    pub const fn logarithmic(self) -> bool {
        matches!(
            self,
            VariedParameter::Stiffness | VariedParameter::Mass | VariedParameter::Friction
        )
    }

    /// The list of flag names, for error messages.
    fn flag_names() -> String {
        Self::ALL
            .iter()
            .map(|p| p.flag_name())
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// The settings of one point of a sweep or map: `base` with `parameter` set to `value`
/// (unchecked: call [`Settings::validate`] on the result). Varying eta holds eta.
pub fn settings_at(base: &Settings, parameter: VariedParameter, value: f64) -> Settings {
    let mut settings = base.clone();
    if parameter == VariedParameter::Eta {
        settings.set_mode(AmplitudeMode::Eta);
    }
    settings.set(parameter.key(), value);
    settings
}

/// Fewest and most points along one varied parameter.
pub const POINTS_RANGE: (usize, usize) = (2, 4096);

/// A varied parameter with its range and number of (evenly spaced) points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParameterRange {
    /// Which parameter varies.
    pub parameter: VariedParameter,
    /// First value, in the parameter's unit.
    pub from: f64,
    /// Last value, in the parameter's unit.
    pub to: f64,
    /// Number of points, both ends included.
    pub points: usize,
    /// Whether the points are spaced evenly in the logarithm (a geometric series), as the
    /// map spaces k, M and mu ([`VariedParameter::logarithmic`]).
    pub log: bool,
}

impl ParameterRange {
    /// A checked range: both ends within the parameter's valid range, distinct, and
    /// `points` within [`POINTS_RANGE`].
    pub fn new(
        parameter: VariedParameter,
        from: f64,
        to: f64,
        points: usize,
    ) -> Result<ParameterRange, VaryError> {
        let spec = parameter.key().range();
        spec.check(from).map_err(VaryError::Range)?;
        spec.check(to).map_err(VaryError::Range)?;
        if from == to {
            return Err(VaryError::EmptyRange {
                parameter,
                value: from,
            });
        }
        if !(POINTS_RANGE.0..=POINTS_RANGE.1).contains(&points) {
            return Err(VaryError::Points { parameter, points });
        }
        Ok(ParameterRange {
            parameter,
            from,
            to,
            points,
            log: false,
        })
    }

    /// This range spaced evenly in the logarithm (`log`), or evenly (not `log`); a log
    /// range needs two positive ends.
    pub fn spaced(self, log: bool) -> Result<ParameterRange, VaryError> {
        if log && !(self.from > 0.0 && self.to > 0.0) {
            return Err(VaryError::LogRange {
                parameter: self.parameter,
                value: self.from.min(self.to),
            });
        }
        Ok(ParameterRange { log, ..self })
    }

    /// Parse `NAME:FROM:TO:POINTS`, e.g. `freq-hz:1:60:64` (the map's `--x` and `--y`),
    /// or `NAME:FROM:TO:POINTS:log` for points spaced evenly in the logarithm.
    pub fn parse(spec: &str) -> Result<ParameterRange, VaryError> {
        let parts: Vec<&str> = spec.split(':').collect();
        let malformed = || VaryError::Malformed {
            given: spec.to_string(),
        };
        let (name, from, to, points, log) = match parts[..] {
            [name, from, to, points] => (name, from, to, points, false),
            [name, from, to, points, "log"] => (name, from, to, points, true),
            _ => return Err(malformed()),
        };
        let parameter = VariedParameter::from_flag_name(name).ok_or(VaryError::Unknown {
            given: name.to_string(),
        })?;
        let from: f64 = from.trim().parse().map_err(|_| malformed())?;
        let to: f64 = to.trim().parse().map_err(|_| malformed())?;
        let points: usize = points.trim().parse().map_err(|_| malformed())?;
        ParameterRange::new(parameter, from, to, points)?.spaced(log)
    }

    /// The values from `from` to `to` (both included exactly), evenly spaced, or evenly
    /// in the logarithm for a log range.
    pub fn values(&self) -> Vec<f64> {
        let last = (self.points - 1) as f64;
        (0..self.points)
            .map(|i| match i {
                0 => self.from,
                i if i + 1 == self.points => self.to,
                i if self.log => self.from * (self.to / self.from).powf(i as f64 / last),
                i => self.from + (self.to - self.from) * i as f64 / last,
            })
            .collect()
    }
}

/// A varied parameter or its range that cannot be used.
#[derive(Debug, Clone, PartialEq)]
pub enum VaryError {
    /// No such parameter may be varied.
    Unknown { given: String },
    /// A `NAME:FROM:TO:POINTS` text that does not have that form.
    Malformed { given: String },
    /// An end of the range outside the parameter's valid range.
    Range(ParamError),
    /// Both ends the same value.
    EmptyRange {
        parameter: VariedParameter,
        value: f64,
    },
    /// Too few or too many points.
    Points {
        parameter: VariedParameter,
        points: usize,
    },
    /// A log range with an end at or below zero.
    LogRange {
        parameter: VariedParameter,
        value: f64,
    },
}

impl fmt::Display for VaryError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            VaryError::Unknown { given } => write!(
                f,
                "'{given}' is not a parameter that can be varied: use one of {}",
                VariedParameter::flag_names()
            ),
            VaryError::Malformed { given } => write!(
                f,
                "'{given}' is not NAME:FROM:TO:POINTS (for example freq-hz:1:60:64)"
            ),
            VaryError::Range(e) => write!(f, "{e}"),
            VaryError::EmptyRange { parameter, value } => write!(
                f,
                "{} runs from {} to {}: the two ends must differ",
                parameter.flag_name(),
                num(*value),
                num(*value)
            ),
            VaryError::LogRange { parameter, value } => write!(
                f,
                "{} reaches {} on a log scale: both ends must be above 0",
                parameter.flag_name(),
                num(*value)
            ),
            VaryError::Points { parameter, points } => write!(
                f,
                "{} has {points} points: allowed {} to {}",
                parameter.flag_name(),
                POINTS_RANGE.0,
                POINTS_RANGE.1
            ),
        }
    }
}

impl std::error::Error for VaryError {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_follow_the_registry() {
        assert_eq!(VariedParameter::Frequency.column_name(), "freq_hz");
        assert_eq!(VariedParameter::Angle.column_name(), "alpha_deg");
        assert_eq!(VariedParameter::Stiffness.column_name(), "stiffness_mnm");
        for p in VariedParameter::ALL {
            assert_eq!(VariedParameter::from_url_key(p.url_key()), Some(p));
            assert_eq!(VariedParameter::from_flag_name(p.flag_name()), Some(p));
            assert_eq!(VariedParameter::from_key(p.key()), Some(p));
        }
        assert_eq!(VariedParameter::from_url_key("g"), None);
        assert_eq!(VariedParameter::from_flag_name("amplitude-mm"), None);
    }

    #[test]
    fn parses_a_range_and_spaces_it_evenly() {
        let range = ParameterRange::parse("alpha-deg:10:60:6");
        assert_eq!(
            range.as_ref().map(|r| r.values()),
            Ok(vec![10.0, 20.0, 30.0, 40.0, 50.0, 60.0])
        );
        assert!(matches!(
            ParameterRange::parse("alpha:10:60:6"),
            Err(VaryError::Unknown { .. })
        ));
        assert!(matches!(
            ParameterRange::parse("freq-hz:1:60"),
            Err(VaryError::Malformed { .. })
        ));
        assert!(matches!(
            ParameterRange::parse("freq-hz:1:6000:8"),
            Err(VaryError::Range(_))
        ));
        assert!(matches!(
            ParameterRange::parse("freq-hz:1:60:1"),
            Err(VaryError::Points { .. })
        ));
        let log = ParameterRange::parse("stiffness-mnm:1:100:3:log").map(|r| r.values());
        assert_eq!(log, Ok(vec![1.0, 10.0, 100.0]));
        assert!(matches!(
            ParameterRange::parse("eta:0:1:3:log"),
            Err(VaryError::LogRange { .. })
        ));
    }

    #[test]
    fn varying_eta_holds_eta_and_varying_f_keeps_the_held_amplitude() {
        let mut base = Settings::default();
        base.set_mode(AmplitudeMode::ShakerMm);
        let a = base.amplitude_mm();
        let at_f = settings_at(&base, VariedParameter::Frequency, 30.0);
        assert_eq!(at_f.amplitude_mm(), a);
        let at_eta = settings_at(&base, VariedParameter::Eta, 0.25);
        assert_eq!(at_eta.mode(), AmplitudeMode::Eta);
        assert_eq!(at_eta.eta(), 0.25);
    }
}
