//! What the user set, in UI units, and how the held amplitude follows the frequency.

use crate::error::ParamError;
use crate::model::params::{Amplitude, BotParams, ParamSpec, AMPLITUDE, ETA, FREQUENCY};
use crate::model::params::{ANGLE, FRICTION, GRAVITY, LENGTH, MASS, STIFFNESS};
use crate::report::Units;
use serde::Serialize;
use std::f64::consts::TAU;

/// Which amplitude is held fixed when the frequency changes and along the sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum AmplitudeMode {
    Eta,
    ShakerMm,
}

/// What the user set, in UI units. `eta` and `amplitude_mm` are kept consistent at
/// `freq_hz`; `mode` says which one is held.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Settings {
    pub stiffness_mnm: f64,
    pub alpha_deg: f64,
    pub freq_hz: f64,
    pub mass_g: f64,
    pub length_mm: f64,
    pub mu: f64,
    pub gravity: f64,
    pub eta: f64,
    pub amplitude_mm: f64,
    pub mode: AmplitudeMode,
    pub f_min_hz: f64,
    pub f_max_hz: f64,
    pub units: Units,
}

/// Default shaker frequency: the paper's second filmed run (Sec. 3.3).
pub const DEFAULT_FREQ_HZ: f64 = 21.0;
/// Default eta: small enough for the linear theories, large enough to see the motion.
pub const DEFAULT_ETA: f64 = 0.1;

impl Default for Settings {
    /// The paper's prototype at 21 Hz with eta = 0.1, chart over 1-60 Hz in mm/s.
    fn default() -> Self {
        let mut s = Settings {
            stiffness_mnm: STIFFNESS.default,
            alpha_deg: ANGLE.default,
            freq_hz: DEFAULT_FREQ_HZ,
            mass_g: MASS.default,
            length_mm: LENGTH.default,
            mu: FRICTION.default,
            gravity: GRAVITY.default,
            eta: DEFAULT_ETA,
            amplitude_mm: 0.0,
            mode: AmplitudeMode::Eta,
            f_min_hz: 1.0,
            f_max_hz: 60.0,
            units: Units::MmPerS,
        };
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

impl Settings {
    /// Re-derive the amplitude that is not held.
    pub(crate) fn sync_amplitudes(&mut self) {
        match self.mode {
            AmplitudeMode::Eta => {
                self.amplitude_mm = a_from_eta(self.eta, self.freq_hz, self.gravity)
            }
            AmplitudeMode::ShakerMm => {
                self.eta = eta_from_a(self.amplitude_mm, self.freq_hz, self.gravity)
            }
        }
    }

    /// Value of a setting by its URL key.
    pub fn get(&self, key: &str) -> Option<f64> {
        Some(match key {
            "k" => self.stiffness_mnm,
            "alpha" => self.alpha_deg,
            "f" => self.freq_hz,
            "M" => self.mass_g,
            "L" => self.length_mm,
            "mu" => self.mu,
            "eta" => self.eta,
            "A" => self.amplitude_mm,
            "g" => self.gravity,
            "fmin" => self.f_min_hz,
            "fmax" => self.f_max_hz,
            _ => return None,
        })
    }

    /// Set a setting by its URL key (no validation; see [`Settings::validate`]). Setting eta
    /// or A updates the other at the current frequency; changing f or g keeps the held one.
    /// Returns false for an unknown key.
    pub fn set(&mut self, key: &str, value: f64) -> bool {
        match key {
            "k" => self.stiffness_mnm = value,
            "alpha" => self.alpha_deg = value,
            "f" => self.freq_hz = value,
            "M" => self.mass_g = value,
            "L" => self.length_mm = value,
            "mu" => self.mu = value,
            "g" => self.gravity = value,
            "fmin" => self.f_min_hz = value,
            "fmax" => self.f_max_hz = value,
            "eta" => {
                self.eta = value;
                self.amplitude_mm = a_from_eta(value, self.freq_hz, self.gravity);
                return true;
            }
            "A" => {
                self.amplitude_mm = value;
                self.eta = eta_from_a(value, self.freq_hz, self.gravity);
                return true;
            }
            _ => return false,
        }
        self.sync_amplitudes();
        true
    }

    pub fn set_mode(&mut self, mode: AmplitudeMode) {
        self.mode = mode;
    }

    /// The held amplitude.
    pub fn amplitude(&self) -> Amplitude {
        match self.mode {
            AmplitudeMode::Eta => Amplitude::Eta(self.eta),
            AmplitudeMode::ShakerMm => Amplitude::ShakerMm(self.amplitude_mm),
        }
    }

    /// Check every value and the combination (collapse, eta range); returns the bot.
    pub fn validate(&self) -> Result<BotParams, ParamError> {
        let bot = BotParams::from_ui(
            self.mass_g,
            self.length_mm,
            self.mu,
            self.stiffness_mnm,
            self.alpha_deg,
            self.gravity,
        )?;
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
        s.set("f", 30.0);
        assert_eq!(s.amplitude_mm, a);
        assert!((s.eta - eta_from_a(a, 30.0, 9.81)).abs() < 1e-15);
        s.set_mode(AmplitudeMode::Eta);
        s.set("f", 10.0);
        assert!((s.amplitude_mm - a_from_eta(s.eta, 10.0, 9.81)).abs() < 1e-15);
    }
}
