//! `bristlebot map`: the full model's mean velocity over two parameters at once, as CSV.
//! Parsed here into the two axis specs (`NAME:FROM:TO:POINTS`, checked by the jobs
//! layer's map, `jobs::map`, which the parser does not import) and the bot and drive flags.

use super::{CliError, Given, ValueFlag};
use crate::model::params::{Amplitude, BotUi};
use crate::model::registry::SettingKey;

/// The flag of the map's parameter across (`NAME:FROM:TO:POINTS`).
pub const X_FLAG: &str = "--x";
/// The flag of the map's parameter up (`NAME:FROM:TO:POINTS`).
pub const Y_FLAG: &str = "--y";

/// `bristlebot map`: what to map, before the axis specs are checked.
#[derive(Debug, Clone, PartialEq)]
pub struct MapCommand {
    /// The `--x` spec as given (e.g. `freq-hz:1:60:64`).
    pub x: String,
    /// The `--y` spec as given (e.g. `alpha-deg:10:60:64`).
    pub y: String,
    /// The bot flags, each within its range (the collapse of the bristles is checked per
    /// cell: it depends on the varied parameters).
    pub bot: BotUi,
    /// The held shaker amplitude (`--eta` or `--amplitude-mm`).
    pub amplitude: Amplitude,
    /// The shaker frequency (Hz) where f is not varied (`--freq-hz`, default 21).
    pub freq_hz: f64,
}

impl Given {
    /// Whether neither `--eta` nor `--amplitude-mm` was given.
    pub(super) fn no_amplitude_given(&self) -> bool {
        [SettingKey::Eta, SettingKey::Amplitude]
            .iter()
            .all(|&key| self.get(ValueFlag::Setting(key)).is_none())
    }

    /// The map command of the flags read: both axes, the bot, the amplitude.
    pub(super) fn map(&self) -> Result<MapCommand, CliError> {
        let axis = |value: &Option<String>, flag: &str| {
            value
                .clone()
                .ok_or_else(|| CliError::MissingValue(flag.to_string()))
        };
        let x = axis(&self.map_axes.0, X_FLAG)?;
        let y = axis(&self.map_axes.1, Y_FLAG)?;
        let frequency = SettingKey::Frequency;
        let varies = |name: &str| {
            [&x, &y]
                .iter()
                .any(|s| s.split(':').next().map(|n| n.trim_start_matches('-')) == Some(name))
        };
        // Varying eta holds eta: no amplitude flag is needed then.
        let amplitude = match self.amplitude() {
            Err(CliError::Amplitude(_)) if varies("eta") && self.no_amplitude_given() => {
                Amplitude::Eta(SettingKey::Eta.range().default)
            }
            other => other?,
        };
        if varies("freq-hz") && self.get(ValueFlag::Setting(frequency)).is_some() {
            return Err(CliError::UnknownFlag {
                command: "map".into(),
                flag: "--freq-hz (the map varies f: give its range in --x or --y)".into(),
            });
        }
        Ok(MapCommand {
            x,
            y,
            bot: self.bot_ui()?,
            amplitude,
            freq_hz: self.checked(frequency)?,
        })
    }
}
