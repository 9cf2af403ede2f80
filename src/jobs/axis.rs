//! A curve against one parameter other than f, as the page's chart (`x` axis) and
//! `bristlebot curve --vary` make it: the axis, its points, and the CLI's CSV.

use super::settings::Settings;
use super::vary::{ParameterRange, VariedParameter, VaryError};
use crate::error::ParamError;
use crate::model::params::{Amplitude, BotParams, BotUi, Drive, FREQUENCY};
use crate::report::point::{FrictionLaw, PointReport};
use crate::report::sweep::{SweepJob, SweepPoint};
use std::fmt;

/// A curve against one parameter other than f (the chart's `x` axis, `curve --vary`): the
/// bot and the drive with that parameter's value left out (it varies along the curve),
/// over a range of it. Every point is built by [`ParameterAxis::point_at`], the one place
/// the page and the CLI turn a value of the parameter into a bot and a drive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParameterAxis {
    /// The varied parameter (not the frequency: that is the frequency sweep).
    pub parameter: VariedParameter,
    /// The bot as given (UI units), with the varied parameter's field at 0.
    pub base: BotUi,
    /// The shaker frequency, fixed along the curve (Hz).
    pub freq_hz: f64,
    /// The held amplitude; `Eta(0)` when eta is the varied parameter.
    pub amplitude: Amplitude,
    /// First value of the parameter, in its unit.
    pub from: f64,
    /// Last value of the parameter, in its unit.
    pub to: f64,
}

impl ParameterAxis {
    /// The axis of `parameter` from `from` to `to` for the bot `base` (UI units) at
    /// `freq_hz` with `amplitude` held; the parameter's own value in `base` (or in the
    /// amplitude, for eta) is dropped.
    pub fn new(
        parameter: VariedParameter,
        base: BotUi,
        freq_hz: f64,
        amplitude: Amplitude,
        (from, to): (f64, f64),
    ) -> Self {
        let mut axis = ParameterAxis {
            parameter,
            base,
            freq_hz,
            amplitude,
            from,
            to,
        };
        axis.set(0.0);
        axis
    }

    /// The axis of `parameter` over its slider range (the whole valid range without a
    /// slider) for `settings`.
    pub fn of(settings: &Settings, parameter: VariedParameter) -> Self {
        ParameterAxis::new(
            parameter,
            settings.bot_ui(),
            settings.freq_hz(),
            settings.amplitude(),
            parameter.key().setting().page_range(),
        )
    }

    /// Put `value` where the varied parameter goes.
    fn set(&mut self, value: f64) {
        let key = self.parameter.key();
        let mut drive = Drive {
            freq_hz: self.freq_hz,
            amplitude: self.amplitude,
        };
        if !self.base.set(key, value) && drive.set(key, value) {
            (self.freq_hz, self.amplitude) = (drive.freq_hz, drive.amplitude);
        }
    }

    /// The bot and drive at `value` of the parameter, checked as [`Settings::validate`]
    /// checks them (the bot's ranges and collapse, f, eta and a held A); the error names
    /// what is wrong there.
    pub fn point_at(&self, value: f64) -> Result<SweepPoint, ParamError> {
        let mut at = *self;
        at.set(value);
        let bot = BotParams::from_ui_values(&at.base)?;
        FREQUENCY.check(at.freq_hz)?;
        at.amplitude.validate()?;
        let drive = Drive {
            freq_hz: at.freq_hz,
            amplitude: at.amplitude,
        };
        drive.eta(&bot)?;
        Ok(SweepPoint { bot, drive, value })
    }

    /// `n` values evenly spaced over the range, both ends included exactly.
    pub fn values(&self, n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| match i {
                0 => self.from,
                i if i + 1 == n => self.to,
                i => self.from + (self.to - self.from) * i as f64 / (n - 1) as f64,
            })
            .collect()
    }

    /// The numbers that name this axis (a curve's key against the parameter is made of
    /// them).
    pub fn bits(&self) -> [u64; 12] {
        let (tag, amplitude) = match self.amplitude {
            Amplitude::Eta(e) => (0, e),
            Amplitude::ShakerMm(a) => (1, a),
        };
        let b = &self.base;
        [
            VariedParameter::ALL
                .iter()
                .position(|p| *p == self.parameter)
                .unwrap_or(0) as u64,
            b.mass_g.to_bits(),
            b.length_mm.to_bits(),
            b.mu.to_bits(),
            b.stiffness_mnm.to_bits(),
            b.alpha_deg.to_bits(),
            b.gravity.to_bits(),
            self.freq_hz.to_bits(),
            tag,
            amplitude.to_bits(),
            self.from.to_bits() ^ self.to.to_bits().rotate_left(17),
            b.friction_limit.to_bits(),
        ]
    }
}

/// The CSV header line of a curve against `parameter`: its column (the CLI flag with
/// underscores, e.g. `stiffness_mnm`) first, then the columns of a frequency curve.
pub fn axis_csv_header(parameter: VariedParameter) -> String {
    format!(
        "{},{}",
        parameter.column_name(),
        crate::report::point::CSV_HEADER
    )
}

/// The comment line naming every column's unit of a curve against `parameter` (in the
/// parameter's unit, \[1\] for a number without one).
pub fn axis_csv_units(parameter: VariedParameter) -> String {
    let unit = match parameter.unit() {
        "" => "1",
        unit => unit,
    };
    format!(
        "# columns: {} [{unit}, varied], f_hz [Hz], eta [1], amplitude_mm [mm], w_star and \
         w_star_loaded [1, the coefficients of eta²], mean_w [1, full model <w>], \
         mean_velocity_mm_s [mm/s, full model], w_star_velocity_mm_s and \
         w_star_loaded_velocity_mm_s [mm/s], n_min [1], contact, status, regime, \
         flight_fraction [1], period_multiple, regime_mean_w [1], regime_mean_velocity_mm_s [mm/s]",
        parameter.column_name()
    )
}

/// One CSV row of a curve against a parameter: its value, then the report's row.
pub fn axis_csv_row(value: f64, report: &PointReport) -> String {
    format!("{},{}", crate::format::csv(value), report.csv_row())
}

/// Why a curve against a parameter cannot be made, for `bristlebot curve --vary`.
#[derive(Debug, Clone, PartialEq)]
pub enum AxisError {
    /// The name is not a parameter that may be varied, or the point count is wrong.
    Vary(VaryError),
    /// An end of the range is outside the parameter's valid range.
    Range {
        /// The varied parameter.
        parameter: VariedParameter,
        /// What is wrong with the end.
        error: ParamError,
    },
    /// No valid bot or drive at one value of the range.
    Point {
        /// The varied parameter.
        parameter: VariedParameter,
        /// The value.
        value: f64,
        /// What is wrong there.
        error: ParamError,
    },
}

impl fmt::Display for AxisError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AxisError::Vary(e) => write!(f, "{e}"),
            AxisError::Range { parameter, error } => {
                write!(f, "{}: {error}", parameter.flag_name())
            }
            AxisError::Point {
                parameter,
                value,
                error,
            } => write!(f, "{} = {value}: {error}", parameter.flag_name()),
        }
    }
}

impl std::error::Error for AxisError {}

/// The points of a curve against the parameter named `name` (a CLI flag without dashes)
/// from `from` to `to` in `points` even steps, for the bot `base` (UI units) at `freq_hz`
/// with `amplitude` held (both replaced where they are the varied parameter): each built
/// by [`ParameterAxis::point_at`], as the page builds its chart's. Every value must give a
/// valid bot and drive.
pub fn axis_points(
    name: &str,
    (from, to, points): (f64, f64, f64),
    base: BotUi,
    freq_hz: f64,
    amplitude: Amplitude,
) -> Result<(VariedParameter, Vec<SweepPoint>), AxisError> {
    let parameter = VariedParameter::from_flag_name(name).ok_or_else(|| {
        AxisError::Vary(VaryError::Unknown {
            given: name.to_string(),
        })
    })?;
    let count = if points.fract() == 0.0 && (0.0..=1e9).contains(&points) {
        points as usize
    } else {
        usize::MAX
    };
    let range = ParameterRange::new(parameter, from, to, count).map_err(|e| match e {
        VaryError::Range(error) => AxisError::Range { parameter, error },
        e => AxisError::Vary(e),
    })?;
    let axis = ParameterAxis::new(parameter, base, freq_hz, amplitude, (from, to));
    let points = range
        .values()
        .into_iter()
        .map(|value| {
            axis.point_at(value).map_err(|error| AxisError::Point {
                parameter,
                value,
                error,
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok((parameter, points))
}

/// The curve along `points` against `parameter` as CSV, as `bristlebot curve --vary`
/// prints it: the friction law's line where the friction limit is set or varied
/// ([`FrictionLaw::csv_comment`]), the units line, the header with the varied column first, one row per point
/// (each orbit continued from the previous ones, at the reference effort of `curve`).
pub fn axis_csv(parameter: VariedParameter, points: &[SweepPoint]) -> Result<String, ParamError> {
    let mut job = SweepJob::along(points)?;
    while job.step() {}
    let law = match (parameter, points.first()) {
        (VariedParameter::FrictionLimit, _) => FrictionLaw::LimitVaried,
        (_, Some(p)) => FrictionLaw::of(p.bot.friction_limit),
        (_, None) => FrictionLaw::Paper,
    };
    let mut out = format!(
        "{}{}\n{}\n",
        law.csv_comment(),
        axis_csv_units(parameter),
        axis_csv_header(parameter)
    );
    for (p, r) in points.iter().zip(job.reports()) {
        out.push_str(&axis_csv_row(p.value, r));
        out.push('\n');
    }
    Ok(out)
}
