//! Physical parameters of the bot and the shaker, their documented ranges, and validation.

use crate::error::ParamError;
use serde::Serialize;
use std::f64::consts::FRAC_PI_2;

use super::registry::SettingKey;
pub use super::registry::{ParamSpec, AMPLITUDE, ANGLE, ETA, FREQUENCY, FRICTION, GRAVITY};
pub use super::registry::{ABSENT, FRICTION_LIMIT, LENGTH, MASS, STIFFNESS};

/// The bot as a person gives it, in UI units (unchecked; see [`BotParams::from_ui_values`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BotUi {
    /// Body mass M (g).
    pub mass_g: f64,
    /// Bristle free length L (mm).
    pub length_mm: f64,
    /// Friction coefficient mu (s/m).
    pub mu: f64,
    /// Total rotational bristle stiffness k (mN·m).
    pub stiffness_mnm: f64,
    /// Unloaded bristle angle alpha from the vertical (deg).
    pub alpha_deg: f64,
    /// Gravitational acceleration g (m/s²).
    pub gravity: f64,
    /// Friction limit mu_s (1); [`ABSENT`] (infinity) for the paper's law.
    pub friction_limit: f64,
}

impl BotUi {
    /// The bot's settings in the order of its fields (the order in which they are
    /// checked and listed in the CLI's help).
    pub const KEYS: [SettingKey; 7] = [
        SettingKey::Mass,
        SettingKey::Length,
        SettingKey::Friction,
        SettingKey::Stiffness,
        SettingKey::Angle,
        SettingKey::Gravity,
        SettingKey::FrictionLimit,
    ];

    /// The bot whose setting `key` is `value(key)`, each asked in [`BotUi::KEYS`] order;
    /// the first error stops it.
    pub fn try_from_fn<E>(mut value: impl FnMut(SettingKey) -> Result<f64, E>) -> Result<Self, E> {
        let mut ui = BotUi {
            mass_g: 0.0,
            length_mm: 0.0,
            mu: 0.0,
            stiffness_mnm: 0.0,
            alpha_deg: 0.0,
            gravity: 0.0,
            friction_limit: ABSENT,
        };
        for key in BotUi::KEYS {
            ui.set(key, value(key)?);
        }
        Ok(ui)
    }

    /// The field of bot setting `key` ([`Part::Bot`](super::registry::Part::Bot)), `None`
    /// for a setting of the drive or the chart: the one place a setting names its field.
    fn field_mut(&mut self, key: SettingKey) -> Option<&mut f64> {
        match key {
            SettingKey::Stiffness => Some(&mut self.stiffness_mnm),
            SettingKey::Angle => Some(&mut self.alpha_deg),
            SettingKey::Mass => Some(&mut self.mass_g),
            SettingKey::Length => Some(&mut self.length_mm),
            SettingKey::Friction => Some(&mut self.mu),
            SettingKey::Gravity => Some(&mut self.gravity),
            SettingKey::FrictionLimit => Some(&mut self.friction_limit),
            SettingKey::Frequency
            | SettingKey::Eta
            | SettingKey::Amplitude
            | SettingKey::ChartMinFrequency
            | SettingKey::ChartMaxFrequency => None,
        }
    }

    /// The value of bot setting `key` (UI units), `None` for a setting that is not the bot's.
    pub fn get(&self, key: SettingKey) -> Option<f64> {
        let mut copy = *self;
        copy.field_mut(key).map(|v| *v)
    }

    /// Set bot setting `key` to `value` (UI units, unchecked); `false`, and nothing
    /// changed, for a setting that is not the bot's.
    pub fn set(&mut self, key: SettingKey, value: f64) -> bool {
        self.field_mut(key).map(|v| *v = value).is_some()
    }
}

/// The bot: body and bristles, in SI units inside the code.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BotParams {
    /// Body mass M (kg).
    pub mass_kg: f64,
    /// Bristle free length L (m).
    pub length_m: f64,
    /// Friction coefficient mu [s/m], tangential force F = -mu N dP/dt.
    pub mu: f64,
    /// Total rotational stiffness of the bristles k (N·m/rad).
    pub stiffness_nm: f64,
    /// Unloaded bristle inclination from the vertical alpha (rad).
    pub alpha_rad: f64,
    /// Gravitational acceleration g (m/s²).
    pub gravity: f64,
    /// The friction limit mu_s (1): the law becomes F = -mu_s N tanh(mu dP/dt / mu_s);
    /// `None` for the paper's law F = -mu N dP/dt.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub friction_limit: Option<f64>,
}

impl Default for BotParams {
    /// The paper's prototype: M = 10.5 g, L = 8 mm, mu = 5, k = 3.5e-3 N·m,
    /// alpha = 35.2°, g = 9.81 m/s² (Cicconofri et al., caption of Fig. 2).
    fn default() -> Self {
        BotParams {
            mass_kg: MASS.default * 1e-3,
            length_m: LENGTH.default * 1e-3,
            mu: FRICTION.default,
            stiffness_nm: STIFFNESS.default * 1e-3,
            alpha_rad: ANGLE.default.to_radians(),
            gravity: GRAVITY.default,
            friction_limit: None,
        }
    }
}

impl BotParams {
    /// Build from UI units and validate (see [`BotUi`]).
    pub fn from_ui_values(ui: &BotUi) -> Result<Self, ParamError> {
        MASS.check(ui.mass_g)?;
        LENGTH.check(ui.length_mm)?;
        FRICTION.check(ui.mu)?;
        STIFFNESS.check(ui.stiffness_mnm)?;
        ANGLE.check(ui.alpha_deg)?;
        GRAVITY.check(ui.gravity)?;
        SettingKey::FrictionLimit
            .setting()
            .check(ui.friction_limit)?;
        let bot = BotParams::from_ui_unchecked(ui);
        bot.validate()?;
        Ok(bot)
    }

    /// `ui` in SI units, unchecked (a field of 0 stays 0): the one conversion from UI
    /// units, which [`BotParams::from_ui_values`] checks first.
    pub fn from_ui_unchecked(ui: &BotUi) -> Self {
        BotParams {
            mass_kg: ui.mass_g * 1e-3,
            length_m: ui.length_mm * 1e-3,
            mu: ui.mu,
            stiffness_nm: ui.stiffness_mnm * 1e-3,
            alpha_rad: ui.alpha_deg.to_radians(),
            gravity: ui.gravity,
            friction_limit: (ui.friction_limit != ABSENT).then_some(ui.friction_limit),
        }
    }

    /// As [`BotParams::from_ui_values`], positionally (g, mm, s/m, mN·m, deg, m/s²); kept
    /// for the tests that list bots this way.
    pub fn from_ui(
        mass_g: f64,
        length_mm: f64,
        mu: f64,
        stiffness_mnm: f64,
        alpha_deg: f64,
        gravity: f64,
    ) -> Result<Self, ParamError> {
        Self::from_ui_values(&BotUi {
            mass_g,
            length_mm,
            mu,
            stiffness_mnm,
            alpha_deg,
            gravity,
            friction_limit: ABSENT,
        })
    }

    /// Validate every field against its range (in UI units) and check that a stable loaded
    /// equilibrium exists (see [`crate::model::loaded::loaded_equilibrium`]).
    pub fn validate(&self) -> Result<(), ParamError> {
        MASS.check(self.mass_kg * 1e3)?;
        LENGTH.check(self.length_m * 1e3)?;
        FRICTION.check(self.mu)?;
        STIFFNESS.check(self.stiffness_nm * 1e3)?;
        ANGLE.check(self.alpha_rad.to_degrees())?;
        GRAVITY.check(self.gravity)?;
        if let Some(mu_s) = self.friction_limit {
            FRICTION_LIMIT.check(mu_s)?;
        }
        let min_stiffness = self.collapse_stiffness_nm();
        if self.stiffness_nm <= min_stiffness * (1.0 + COLLAPSE_MARGIN) {
            return Err(ParamError::BristlesCollapse {
                stiffness_nm: self.stiffness_nm,
                min_stiffness_nm: min_stiffness * (1.0 + COLLAPSE_MARGIN),
            });
        }
        Ok(())
    }

    /// The stiffness below which the bristles collapse:
    ///
    ///   k_c = M g L / (pi/2 - alpha)   (N·m/rad)
    ///
    /// g(phi) = k phi - M g L sin(alpha + phi) is convex on [0, pi/2 - alpha] and negative at
    /// phi = 0, so the loaded equilibrium k phi_e = M g L sin(alpha + phi_e) (docs/MODEL.md,
    /// "Collapse condition") has a root there, which is then automatically stable
    /// (g'(phi_e) > 0), exactly when g(pi/2 - alpha) > 0, i.e. k > k_c.
    pub fn collapse_stiffness_nm(&self) -> f64 {
        self.mass_kg * self.gravity * self.length_m / (FRAC_PI_2 - self.alpha_rad)
    }
}

/// Bots within this relative margin of the collapse stiffness are rejected too: there the
/// loaded bristle lies almost flat, the linearisation's restoring stiffness
/// k - M g L cos(alpha_e) is nearly zero and every model in this crate is ill-conditioned.
pub const COLLAPSE_MARGIN: f64 = 1e-3;

/// How the shaker's amplitude is held: as the dimensionless acceleration eta = A Omega²/g,
/// or as the displacement amplitude A. Both are real ways to run a shaker; in a frequency
/// sweep the held quantity stays fixed and the other follows.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum Amplitude {
    /// eta = A Omega² / g (dimensionless).
    Eta(f64),
    /// A (mm).
    ShakerMm(f64),
}

impl Amplitude {
    /// Validate the given value against its own range.
    pub fn validate(&self) -> Result<(), ParamError> {
        match *self {
            Amplitude::Eta(e) => ETA.check(e).map(|_| ()),
            Amplitude::ShakerMm(a) => AMPLITUDE.check(a).map(|_| ()),
        }
    }

    /// eta at frequency `freq_hz`: eta = A (2 pi f)² / g; validated against eta's range.
    pub fn eta_at(&self, freq_hz: f64, gravity: f64) -> Result<f64, ParamError> {
        match *self {
            Amplitude::Eta(e) => ETA.check(e),
            Amplitude::ShakerMm(a_mm) => {
                AMPLITUDE.check(a_mm)?;
                let omega = 2.0 * std::f64::consts::PI * freq_hz;
                let eta = a_mm * 1e-3 * omega * omega / gravity;
                if !(ETA.min..=ETA.max).contains(&eta) {
                    return Err(ParamError::Amplitude(format!(
                        "amplitude = {a_mm} mm at {freq_hz} Hz gives eta = A (2 pi f)^2 / g = \
                         {eta:.6}, out of range: eta must lie in {} to {}",
                        ETA.min, ETA.max
                    )));
                }
                Ok(eta)
            }
        }
    }

    /// A (mm) at frequency `freq_hz`: A = eta g / (2 pi f)².
    pub fn amplitude_mm_at(&self, freq_hz: f64, gravity: f64) -> f64 {
        match *self {
            Amplitude::Eta(e) => {
                let omega = 2.0 * std::f64::consts::PI * freq_hz;
                e * gravity / (omega * omega) * 1e3
            }
            Amplitude::ShakerMm(a) => a,
        }
    }
}

/// The operating point: shaker frequency and amplitude.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Drive {
    /// Shaker frequency f (Hz), Omega = 2 pi f.
    pub freq_hz: f64,
    /// Shaker amplitude, held as eta or as A.
    pub amplitude: Amplitude,
}

impl Drive {
    /// Set drive setting `key`: f, or the held amplitude (eta or A, which is then the one
    /// held) to `value` (UI units, unchecked); `false`, and nothing changed, for a setting
    /// that is not the drive's.
    pub fn set(&mut self, key: SettingKey, value: f64) -> bool {
        match key {
            SettingKey::Frequency => self.freq_hz = value,
            SettingKey::Eta => self.amplitude = Amplitude::Eta(value),
            SettingKey::Amplitude => self.amplitude = Amplitude::ShakerMm(value),
            _ => return false,
        }
        true
    }

    /// Validate the frequency and amplitude; returns eta.
    pub fn eta(&self, bot: &BotParams) -> Result<f64, ParamError> {
        FREQUENCY.check(self.freq_hz)?;
        self.amplitude.eta_at(self.freq_hz, bot.gravity)
    }
}
