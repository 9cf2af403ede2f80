//! `bristlebot optimize`: the fastest forward or backward drift at a frequency or over a
//! band, over one to three parameters, as JSON. Parsed here into the objective, the
//! frequency, the `--vary` list (checked by the jobs layer's optimiser, `jobs::optimize`),
//! the constraints and the bot and drive flags.

use super::{CliError, Given, ValueFlag};
use crate::error::ParamError;
use crate::jobs::map::cli_base;
use crate::jobs::optimize::{
    Constraints, FrequencyTarget, Objective, OptimizeError, OptimizeRequest, VariedRange,
    DEFAULT_CONTACT_MARGIN, DEFAULT_MAX_LOADED_ANGLE_DEG,
};
use crate::model::params::{Amplitude, BotUi};
use crate::model::registry::SettingKey;

/// The flag naming the objective (`max-forward-speed`, `max-backward-speed`).
pub const OBJECTIVE_FLAG: &str = "--objective";
/// The flag of the one frequency (Hz) the speed is wanted at.
pub const AT_FREQ_FLAG: &str = "--at-freq-hz";
/// The flag of the band (`FROM:TO`, Hz) whose worst speed is maximised.
pub const BAND_FLAG: &str = "--band-hz";
/// The flag of the least n_min an optimum in contact keeps.
pub const MIN_N_FLAG: &str = "--min-n";
/// The flag that lets the optimum hop (the hybrid model's speed where contact is lost).
pub const ALLOW_HOPPING_FLAG: &str = "--allow-hopping";
/// The flag of the largest loaded bristle angle (deg).
pub const MAX_ANGLE_FLAG: &str = "--max-loaded-angle-deg";

/// Where the speed is wanted, as given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum OptimizeFrequency {
    /// `--at-freq-hz F`.
    At(f64),
    /// `--band-hz FROM:TO`.
    Band(f64, f64),
}

/// `bristlebot optimize`: what to optimise, before the `--vary` list is checked.
#[derive(Debug, Clone, PartialEq)]
pub struct OptimizeCommand {
    /// `max-forward-speed` or `max-backward-speed`, as given.
    pub objective: String,
    /// Where the speed is wanted.
    pub frequency: OptimizeFrequency,
    /// The `--vary` list as given (`stiffness-mnm,alpha-deg:10:60`).
    pub vary: String,
    /// The least n_min; `None` with `--allow-hopping`.
    pub contact_margin: Option<f64>,
    /// The largest loaded bristle angle (deg).
    pub max_loaded_angle_deg: f64,
    /// The bot flags, each within its range (collapse is checked per design).
    pub bot: BotUi,
    /// The held amplitude (`--eta` or `--amplitude-mm`; eta 0.1 when eta is varied and
    /// neither is given).
    pub amplitude: Amplitude,
}

impl Given {
    /// The optimize command of the flags read.
    pub(super) fn optimize(&self) -> Result<OptimizeCommand, CliError> {
        let objective = self
            .objective
            .clone()
            .ok_or_else(|| CliError::MissingValue(OBJECTIVE_FLAG.into()))?;
        let vary = self
            .vary
            .clone()
            .ok_or_else(|| CliError::MissingValue(super::VARY_FLAG.into()))?;
        let frequency = match (self.get(ValueFlag::AtFrequency), &self.band) {
            (Some(_), Some(_)) => {
                return Err(CliError::Amplitude(format!(
                    "give {AT_FREQ_FLAG} or {BAND_FLAG}, not both"
                )))
            }
            (None, None) => {
                return Err(CliError::MissingValue(format!(
                    "{AT_FREQ_FLAG} (or {BAND_FLAG})"
                )))
            }
            (Some(f), None) => OptimizeFrequency::At(f),
            (None, Some(band)) => parse_band(band)?,
        };
        let margin = self.get(ValueFlag::MinN);
        if margin.is_some() && self.allow_hopping {
            return Err(CliError::Amplitude(format!(
                "give {MIN_N_FLAG} or {ALLOW_HOPPING_FLAG}, not both"
            )));
        }
        let varies_eta = vary
            .split(',')
            .any(|item| item.split(':').next() == Some("eta"));
        let amplitude = match self.amplitude() {
            Err(CliError::Amplitude(_)) if varies_eta && self.no_amplitude_given() => {
                Amplitude::Eta(SettingKey::Eta.range().default)
            }
            other => other?,
        };
        Ok(OptimizeCommand {
            objective,
            frequency,
            vary,
            contact_margin: match self.allow_hopping {
                true => None,
                false => Some(margin.unwrap_or(DEFAULT_CONTACT_MARGIN)),
            },
            max_loaded_angle_deg: self
                .get(ValueFlag::MaxLoadedAngle)
                .unwrap_or(DEFAULT_MAX_LOADED_ANGLE_DEG),
            bot: self.bot_ui()?,
            amplitude,
        })
    }
}

/// `FROM:TO` of `--band-hz`.
fn parse_band(text: &str) -> Result<OptimizeFrequency, CliError> {
    let not_a_band = || CliError::NotANumber {
        flag: BAND_FLAG.into(),
        text: format!("{text} (expected FROM:TO in Hz, e.g. 40:60)"),
    };
    let (a, b) = text.split_once(':').ok_or_else(not_a_band)?;
    let number = |t: &str| t.trim().parse::<f64>().map_err(|_| not_a_band());
    let (a, b) = (number(a)?, number(b)?);
    if !(b > a) {
        return Err(CliError::Invalid {
            flag: BAND_FLAG.into(),
            error: ParamError::OutOfRange {
                name: "band's upper end",
                value: b,
                min: a,
                max: crate::model::params::FREQUENCY.max,
                unit: "Hz",
            },
        });
    }
    Ok(OptimizeFrequency::Band(a, b))
}

impl OptimizeCommand {
    /// The optimiser's request: the objective and `--vary` list checked, the bot flags and
    /// the held amplitude as the base settings.
    pub fn request(&self) -> Result<OptimizeRequest, CliError> {
        let objective = Objective::from_token(&self.objective).ok_or_else(|| {
            CliError::Optimize(format!(
                "{OBJECTIVE_FLAG}: '{}' is not max-forward-speed or max-backward-speed",
                self.objective
            ))
        })?;
        let (target, first_hz) = match self.frequency {
            OptimizeFrequency::At(f) => (FrequencyTarget::At(f), f),
            OptimizeFrequency::Band(a, b) => (FrequencyTarget::Band(a, b), a),
        };
        let optimizer = |e: OptimizeError| CliError::Optimize(e.to_string());
        let vary = self
            .vary
            .split(',')
            .map(|item| VariedRange::parse(item.trim()))
            .collect::<Result<Vec<_>, _>>()
            .map_err(optimizer)?;
        let constraints = Constraints {
            contact_margin: self.contact_margin,
            max_loaded_angle_deg: self.max_loaded_angle_deg,
        };
        let base = cli_base(&self.bot, self.amplitude, first_hz);
        OptimizeRequest::new(objective, target, vary, base, constraints).map_err(optimizer)
    }
}
