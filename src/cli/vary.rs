//! `bristlebot curve --vary NAME --from X --to Y --points N`: the three models against any
//! varied parameter (f, k, alpha, L, M, mu or eta) with the others fixed, as the CSV of
//! `curve` with the varied column first. Each point is built by the page's own
//! [`ParameterAxis::point_at`], so the page's `#x-axis` chart and this command agree.

use super::CliError;
use crate::explorer::full_curve::{axis_csv_header, axis_csv_row, axis_csv_units};
use crate::explorer::{ParameterAxis, ParameterRange, VariedParameter, VaryError};
use crate::model::params::{Amplitude, BotUi};
use crate::report::sweep::{SweepJob, SweepPoint};

/// The flag naming the varied parameter.
pub const VARY_FLAG: &str = "--vary";
/// The flag giving the varied parameter's first value.
pub const FROM_FLAG: &str = "--from";
/// The flag giving the varied parameter's last value.
pub const TO_FLAG: &str = "--to";

/// The help lines of `curve --vary`.
pub const HELP: &str = "\
  curve --vary NAME --from X --to Y --points N [--freq-hz F] [BOT FLAGS] (--eta E | --amplitude-mm A)\n\
  \x20 the same CSV against NAME (freq-hz, stiffness-mnm, alpha-deg, length-mm, mass-g, mu or\n\
  \x20 eta; the others fixed), its column first (e.g. stiffness_mnm), a '# columns:' line with\n\
  \x20 the units before the header; --freq-hz is required unless NAME is freq-hz, and no\n\
  \x20 amplitude flag is given when NAME is eta. A value without a valid bot (collapsing\n\
  \x20 bristles, eta out of range) is an error naming the parameter and the value.\n";

/// A checked `curve --vary`: the parameter and every point of the sweep, in order.
#[derive(Debug, Clone, PartialEq)]
pub struct VaryCommand {
    /// The varied parameter and its range.
    pub range: ParameterRange,
    /// The bot, drive and value at each point.
    pub points: Vec<SweepPoint>,
}

/// What the command line gave for `curve --vary`, before it is checked.
#[derive(Debug, Clone, Copy)]
pub(super) struct VaryFlags<'a> {
    /// The name after `--vary`.
    pub name: &'a str,
    /// `--from`, `--to`, `--points` as given.
    pub from: Option<f64>,
    pub to: Option<f64>,
    pub points: Option<f64>,
    /// `--freq-hz` as given.
    pub freq_hz: Option<f64>,
    /// The bot flags, each checked against its range (the whole bot is checked per point).
    pub bot: BotUi,
    /// Whether the named parameter's own flag was given too.
    pub own_flag_given: bool,
}

impl VaryFlags<'_> {
    /// Check the flags and build every point: the range within the parameter's valid range,
    /// a point count of 2 to 4096, and a valid bot and drive at each value.
    pub(super) fn command(
        &self,
        amplitude: impl FnOnce() -> Result<Amplitude, CliError>,
        amplitude_given: bool,
    ) -> Result<VaryCommand, CliError> {
        let parameter =
            VariedParameter::from_flag_name(self.name).ok_or_else(|| VaryError::Unknown {
                given: self.name.chars().take(40).collect(),
            });
        let parameter = parameter.map_err(CliError::Vary)?;
        let flag = format!("--{}", parameter.flag_name());
        if self.own_flag_given {
            return Err(CliError::Repeated(format!("{flag} (it is varied by {VARY_FLAG})")));
        }
        let need = |v: Option<f64>, name: &str| v.ok_or_else(|| CliError::MissingValue(name.into()));
        let (from, to) = (need(self.from, FROM_FLAG)?, need(self.to, TO_FLAG)?);
        let points = need(self.points, super::POINTS_FLAG)?;
        let count = if points.fract() == 0.0 && points >= 0.0 && points <= 1e9 {
            points as usize
        } else {
            usize::MAX
        };
        let range = ParameterRange::new(parameter, from, to, count).map_err(|e| match e {
            VaryError::Range(error) => CliError::Invalid {
                flag: format!("{VARY_FLAG} {}", parameter.flag_name()),
                error,
            },
            e => CliError::Vary(e),
        })?;
        let freq_hz = match (parameter, self.freq_hz) {
            (VariedParameter::Frequency, Some(_)) => {
                return Err(CliError::Repeated(format!("{flag} (it is varied by {VARY_FLAG})")))
            }
            (VariedParameter::Frequency, None) => 0.0,
            (_, Some(f)) => f,
            (_, None) => return Err(CliError::MissingValue("--freq-hz".into())),
        };
        let amplitude = match parameter {
            VariedParameter::Eta if amplitude_given => {
                return Err(CliError::Amplitude(format!(
                    "{VARY_FLAG} eta sets eta at each point: give neither --eta nor --amplitude-mm"
                )))
            }
            VariedParameter::Eta => Amplitude::Eta(0.0),
            _ => amplitude()?,
        };
        let axis = ParameterAxis::new(parameter, self.bot, freq_hz, amplitude, (from, to));
        let points = range
            .values()
            .into_iter()
            .map(|v| {
                axis.point_at(v).map_err(|error| CliError::Invalid {
                    flag: format!("{VARY_FLAG} {} = {v}", parameter.flag_name()),
                    error,
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(VaryCommand { range, points })
    }
}

/// Run `curve --vary`: the sweep along the points (each orbit continued from the previous
/// ones, at the reference effort of `curve`), as CSV: the units line, the header with the
/// varied column first, one row per point.
pub fn vary_csv(command: &VaryCommand) -> Result<String, String> {
    let mut job = SweepJob::along(&command.points).map_err(|e| e.to_string())?;
    while job.step() {}
    let parameter = command.range.parameter;
    let mut out = format!(
        "{}\n{}\n",
        axis_csv_units(parameter),
        axis_csv_header(parameter)
    );
    for (p, r) in command.points.iter().zip(job.reports()) {
        out.push_str(&axis_csv_row(p.value, r));
        out.push('\n');
    }
    Ok(out)
}
