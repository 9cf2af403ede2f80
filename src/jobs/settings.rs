//! What the user set, in UI units, and how the held amplitude follows the frequency.

use crate::error::ParamError;
use crate::format::field_text;
use crate::model::params::{Amplitude, BotParams, BotUi, ParamSpec, AMPLITUDE, ETA, FREQUENCY};
use crate::model::registry::{SettingKey, ABSENT, SETTINGS};
use crate::report::Units;
use serde::Serialize;
use std::f64::consts::TAU;

pub use crate::model::registry::{DEFAULT_ETA, DEFAULT_FREQ_HZ};

/// Which amplitude is held fixed when the frequency changes and along the sweep.
/// Serialised as the URL key of the held one, `eta` or `A` (the page's radio values).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum AmplitudeMode {
    /// The dimensionless acceleration eta is held.
    #[serde(rename = "eta")]
    Eta,
    /// The shaker amplitude A is held.
    #[serde(rename = "A")]
    ShakerMm,
}

impl AmplitudeMode {
    /// The setting that is held.
    pub fn held(self) -> SettingKey {
        match self {
            AmplitudeMode::Eta => SettingKey::Eta,
            AmplitudeMode::ShakerMm => SettingKey::Amplitude,
        }
    }

    /// The mode whose token (the held setting's URL key, `eta` or `A`) is `token`.
    pub fn from_token(token: &str) -> Option<AmplitudeMode> {
        [AmplitudeMode::Eta, AmplitudeMode::ShakerMm]
            .into_iter()
            .find(|m| m.held().url_key() == token)
    }
}

/// What the user set, in UI units. `eta` and `amplitude_mm` are kept consistent at
/// `freq_hz` and `gravity`, and `mode` says which one is held: those five are private and
/// change only through [`Settings::set`] and [`Settings::set_mode`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Settings {
    /// Total rotational bristle stiffness k (mN·m).
    pub stiffness_mnm: f64,
    /// Unloaded bristle angle alpha (deg).
    pub alpha_deg: f64,
    freq_hz: f64,
    /// Body mass M (g).
    pub mass_g: f64,
    /// Bristle free length L (mm).
    pub length_mm: f64,
    /// Friction coefficient mu (s/m).
    pub mu: f64,
    gravity: f64,
    /// Friction limit mu_s (1); [`ABSENT`] (infinity, serialised as null) for the paper's
    /// law.
    pub friction_limit: f64,
    eta: f64,
    amplitude_mm: f64,
    mode: AmplitudeMode,
    /// Lowest frequency of the chart (Hz).
    pub f_min_hz: f64,
    /// Highest frequency of the chart (Hz).
    pub f_max_hz: f64,
    /// The chart's units.
    pub units: Units,
}

impl Default for Settings {
    /// The registry's defaults: the paper's prototype at 21 Hz with eta = 0.1, chart over
    /// 1-60 Hz in mm/s.
    fn default() -> Self {
        let mut s = Settings {
            stiffness_mnm: 0.0,
            alpha_deg: 0.0,
            freq_hz: 0.0,
            mass_g: 0.0,
            length_mm: 0.0,
            mu: 0.0,
            gravity: 0.0,
            friction_limit: ABSENT,
            eta: 0.0,
            amplitude_mm: 0.0,
            mode: AmplitudeMode::Eta,
            f_min_hz: 0.0,
            f_max_hz: 0.0,
            units: Units::MmPerS,
        };
        for setting in &SETTINGS {
            if let Some(default) = setting.default {
                *s.field_mut(setting.key) = default;
            }
        }
        s.sync_amplitudes();
        s
    }
}

/// eta = A Omega² / g for A in mm at f in Hz.
pub(crate) fn eta_from_a(a_mm: f64, f_hz: f64, g: f64) -> f64 {
    a_mm * 1e-3 * (TAU * f_hz).powi(2) / g
}

/// A in mm = eta g / Omega² at f in Hz.
pub(crate) fn a_from_eta(eta: f64, f_hz: f64, g: f64) -> f64 {
    eta * g / (TAU * f_hz).powi(2) * 1e3
}

/// One setting's value as the page shows it in its controls.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FieldValue {
    /// Which setting (serialised as its URL key).
    pub key: SettingKey,
    /// Its value in UI units.
    pub value: f64,
    /// The number field's text.
    pub text: String,
}

/// Everything the page's controls show: each setting, the held amplitude and the units.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ControlValues {
    /// Every setting, in registry order.
    pub fields: Vec<FieldValue>,
    /// Which amplitude is held (the `hold` radio value).
    pub mode: AmplitudeMode,
    /// The chart's units (the `units` radio value).
    pub units: Units,
}

impl Settings {
    /// Re-derive the amplitude that is not held.
    fn sync_amplitudes(&mut self) {
        match self.mode {
            AmplitudeMode::Eta => {
                self.amplitude_mm = a_from_eta(self.eta, self.freq_hz, self.gravity)
            }
            AmplitudeMode::ShakerMm => {
                self.eta = eta_from_a(self.amplitude_mm, self.freq_hz, self.gravity)
            }
        }
    }

    fn field_mut(&mut self, key: SettingKey) -> &mut f64 {
        match key {
            SettingKey::Stiffness => &mut self.stiffness_mnm,
            SettingKey::Angle => &mut self.alpha_deg,
            SettingKey::Frequency => &mut self.freq_hz,
            SettingKey::Mass => &mut self.mass_g,
            SettingKey::Length => &mut self.length_mm,
            SettingKey::Friction => &mut self.mu,
            SettingKey::Eta => &mut self.eta,
            SettingKey::Amplitude => &mut self.amplitude_mm,
            SettingKey::Gravity => &mut self.gravity,
            SettingKey::FrictionLimit => &mut self.friction_limit,
            SettingKey::ChartMinFrequency => &mut self.f_min_hz,
            SettingKey::ChartMaxFrequency => &mut self.f_max_hz,
        }
    }

    /// Value of a setting.
    pub fn get(&self, key: SettingKey) -> f64 {
        match key {
            SettingKey::Stiffness => self.stiffness_mnm,
            SettingKey::Angle => self.alpha_deg,
            SettingKey::Frequency => self.freq_hz,
            SettingKey::Mass => self.mass_g,
            SettingKey::Length => self.length_mm,
            SettingKey::Friction => self.mu,
            SettingKey::Eta => self.eta,
            SettingKey::Amplitude => self.amplitude_mm,
            SettingKey::Gravity => self.gravity,
            SettingKey::FrictionLimit => self.friction_limit,
            SettingKey::ChartMinFrequency => self.f_min_hz,
            SettingKey::ChartMaxFrequency => self.f_max_hz,
        }
    }

    /// Set a setting (no validation; see [`Settings::validate`]). Setting eta or A updates
    /// the other at the current frequency; changing f or g keeps the held one.
    pub fn set(&mut self, key: SettingKey, value: f64) {
        *self.field_mut(key) = value;
        match key {
            SettingKey::Eta => {
                self.amplitude_mm = a_from_eta(value, self.freq_hz, self.gravity);
            }
            SettingKey::Amplitude => {
                self.eta = eta_from_a(value, self.freq_hz, self.gravity);
            }
            _ => self.sync_amplitudes(),
        }
    }

    /// Whether `other` is these settings with another shaker frequency only (the held
    /// amplitude held, everything else equal).
    pub fn differs_only_in_frequency(&self, other: &Settings) -> bool {
        let mut moved = self.clone();
        moved.set(SettingKey::Frequency, other.freq_hz);
        moved == *other
    }

    /// Hold eta or A fixed from now on.
    pub fn set_mode(&mut self, mode: AmplitudeMode) {
        self.mode = mode;
    }

    /// Which amplitude is held.
    pub fn mode(&self) -> AmplitudeMode {
        self.mode
    }

    /// Shaker frequency f (Hz).
    pub fn freq_hz(&self) -> f64 {
        self.freq_hz
    }

    /// Gravitational acceleration g (m/s²).
    pub fn gravity(&self) -> f64 {
        self.gravity
    }

    /// Dimensionless shaker acceleration eta at f.
    pub fn eta(&self) -> f64 {
        self.eta
    }

    /// Shaker amplitude A (mm) at f.
    pub fn amplitude_mm(&self) -> f64 {
        self.amplitude_mm
    }

    /// The held amplitude.
    pub fn amplitude(&self) -> Amplitude {
        match self.mode {
            AmplitudeMode::Eta => Amplitude::Eta(self.eta),
            AmplitudeMode::ShakerMm => Amplitude::ShakerMm(self.amplitude_mm),
        }
    }

    /// The bot's parameters as given (unchecked).
    pub fn bot_ui(&self) -> BotUi {
        BotUi {
            mass_g: self.mass_g,
            length_mm: self.length_mm,
            mu: self.mu,
            stiffness_mnm: self.stiffness_mnm,
            alpha_deg: self.alpha_deg,
            gravity: self.gravity,
            friction_limit: self.friction_limit,
        }
    }

    /// Every setting with the text of its number field, the mode and the units.
    pub fn control_values(&self) -> ControlValues {
        let fields = SettingKey::ALL
            .into_iter()
            .map(|key| {
                let value = self.get(key);
                let text = if key.setting().is_absent(value) {
                    String::new()
                } else {
                    field_text(value)
                };
                FieldValue { key, value, text }
            })
            .collect();
        ControlValues {
            fields,
            mode: self.mode,
            units: self.units,
        }
    }

    /// Check every value and the combination (collapse, eta range); returns the bot.
    pub fn validate(&self) -> Result<BotParams, ParamError> {
        let bot = BotParams::from_ui_values(&self.bot_ui())?;
        FREQUENCY.check(self.freq_hz)?;
        // The solver needs eta in range whichever is held; A is checked only when it is the
        // held quantity (at 0.1 Hz a modest eta means metres of travel, which is fine).
        ETA.check(self.eta)?;
        if self.mode == AmplitudeMode::ShakerMm {
            AMPLITUDE.check(self.amplitude_mm)?;
        }
        let range = ParamSpec {
            name: "f-min",
            ..FREQUENCY
        };
        range.check(self.f_min_hz)?;
        ParamSpec {
            name: "f-max",
            min: self.f_min_hz + 0.1,
            ..FREQUENCY
        }
        .check(self.f_max_hz)?;
        Ok(bot)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn holding_a_keeps_a_when_f_changes() {
        let mut s = Settings::default();
        s.set_mode(AmplitudeMode::ShakerMm);
        let a = s.amplitude_mm;
        s.set(SettingKey::Frequency, 30.0);
        assert_eq!(s.amplitude_mm, a);
        assert!((s.eta - eta_from_a(a, 30.0, 9.81)).abs() < 1e-15);
        s.set_mode(AmplitudeMode::Eta);
        s.set(SettingKey::Frequency, 10.0);
        assert!((s.amplitude_mm - a_from_eta(s.eta, 10.0, 9.81)).abs() < 1e-15);
    }

    #[test]
    fn modes_serialise_as_their_tokens() {
        for mode in [AmplitudeMode::Eta, AmplitudeMode::ShakerMm] {
            let json = serde_json::to_string(&mode).unwrap_or_default();
            assert_eq!(json, format!("\"{}\"", mode.held().url_key()));
            assert_eq!(AmplitudeMode::from_token(mode.held().url_key()), Some(mode));
        }
    }
}
