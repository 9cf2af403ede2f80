//! `bristlebot curve --vary NAME --from X --to Y --points N`: the flags of the curve against
//! any varied parameter (f, k, alpha, L, M, mu, eta or mu_s) with the others fixed. Parsing only:
//! the parameter, its range and each point are checked and built by
//! `jobs::axis::axis_points` (the page's `#x-axis` builds its points the same way), and the
//! CSV is written by `jobs::axis::axis_csv`.

use super::CliError;
use crate::model::params::{Amplitude, BotUi};
use crate::model::registry::SettingKey;

/// The flag naming the varied parameter.
pub const VARY_FLAG: &str = "--vary";
/// The flag giving the varied parameter's first value.
pub const FROM_FLAG: &str = "--from";
/// The flag giving the varied parameter's last value.
pub const TO_FLAG: &str = "--to";

/// The help lines of `curve --vary`.
pub const HELP: &str = "\
  curve --vary NAME --from X --to Y --points N [--freq-hz F] [BOT FLAGS] (--eta E | --amplitude-mm A)\n\
  \x20 the same CSV against NAME (freq-hz, stiffness-mnm, alpha-deg, length-mm, mass-g, mu,\n\
  \x20 eta or friction-limit; the others fixed), its column first (e.g. stiffness_mnm), a\n\
  \x20 '# columns:' line with the units before the header (and a '# friction law:' line\n\
  \x20 before it where --friction-limit is given or varied); --freq-hz is required unless NAME\n\
  \x20 is freq-hz, and no amplitude flag is given when NAME is eta. A value without a valid\n\
  \x20 bot (collapsing bristles, eta out of range) is an error naming the parameter and the\n\
  \x20 value.\n";

/// A `curve --vary` as given: every flag present and in its own range; the parameter's
/// name, its range and the bot at each value are checked where the points are built.
#[derive(Debug, Clone, PartialEq)]
pub struct VaryRequest {
    /// The name after `--vary` (a CLI flag without dashes, e.g. `stiffness-mnm`).
    pub name: String,
    /// First value, in the parameter's unit.
    pub from: f64,
    /// Last value, in the parameter's unit.
    pub to: f64,
    /// Number of points as given (a whole number is checked with the range).
    pub points: f64,
    /// The bot flags (defaults: the prototype; the varied one's own default).
    pub bot: BotUi,
    /// The fixed frequency (Hz; 0 when the frequency is varied).
    pub freq_hz: f64,
    /// The held amplitude (`Eta(0)` when eta is varied).
    pub amplitude: Amplitude,
}

/// What the command line gave for `curve --vary`, before it is checked.
#[derive(Debug, Clone, Copy)]
pub(super) struct VaryFlags<'a> {
    /// The name after `--vary`.
    pub name: &'a str,
    /// `--from` as given.
    pub from: Option<f64>,
    /// `--to` as given.
    pub to: Option<f64>,
    /// `--points` as given.
    pub points: Option<f64>,
    /// `--freq-hz` as given (checked against its range).
    pub freq_hz: Option<f64>,
    /// The bot flags, each checked against its range.
    pub bot: BotUi,
    /// Whether the named parameter's own flag was given too.
    pub own_flag_given: bool,
    /// Whether `--eta` or `--amplitude-mm` was given.
    pub amplitude_given: bool,
}

impl VaryFlags<'_> {
    /// The registry setting the name is the flag of, if any.
    pub(super) fn key(name: &str) -> Option<SettingKey> {
        SettingKey::from_cli_flag(&format!("--{}", name.trim_start_matches('-')))
    }

    /// Check what the command line alone can: the ends and the count given, the
    /// parameter's own flag not given, f given unless varied, no amplitude when eta is.
    pub(super) fn request(
        &self,
        amplitude: impl FnOnce() -> Result<Amplitude, CliError>,
    ) -> Result<VaryRequest, CliError> {
        let key = Self::key(self.name);
        if self.own_flag_given {
            return Err(CliError::Repeated(format!(
                "--{} (it is varied by {VARY_FLAG})",
                self.name.trim_start_matches('-')
            )));
        }
        let need =
            |v: Option<f64>, name: &str| v.ok_or_else(|| CliError::MissingValue(name.into()));
        let (from, to) = (need(self.from, FROM_FLAG)?, need(self.to, TO_FLAG)?);
        let points = need(self.points, super::POINTS_FLAG)?;
        let freq_hz = match (key, self.freq_hz) {
            (Some(SettingKey::Frequency), _) => 0.0,
            (_, Some(f)) => f,
            (_, None) => return Err(CliError::MissingValue("--freq-hz".into())),
        };
        let amplitude = match key {
            Some(SettingKey::Eta) if self.amplitude_given => {
                return Err(CliError::Amplitude(format!(
                    "{VARY_FLAG} eta sets eta at each point: give neither --eta nor --amplitude-mm"
                )))
            }
            Some(SettingKey::Eta) => Amplitude::Eta(0.0),
            _ => amplitude()?,
        };
        Ok(VaryRequest {
            name: self.name.chars().take(40).collect(),
            from,
            to,
            points,
            bot: self.bot,
            freq_hz,
            amplitude,
        })
    }
}
