//! The full model's curve on the chart, wherever its points are computed.
//!
//! The curve depends only on the bot, the held amplitude (eta or A) and the chart's
//! frequency range ([`FullCurveKey`]): not on the current frequency f (the sweep holds the
//! amplitude, so moving f only moves the marker) and not on the units (they only rescale
//! it). Against another parameter (the chart's `x` axis, [`ParameterAxis`]) it depends on
//! everything but that parameter's current value, in the same way. A [`FullCurve`] keeps one solved point per frequency of its grid, filled either
//! on the spot, in frequency order, by [`FullCurve::advance`] (the page's main-thread
//! fallback), or from [`SweepShare`]s running elsewhere (Web Workers), whose results cross
//! as small numeric records ([`FullPointRecord`]), never as orbits.

pub mod retry;

use super::hopping::{HoppingOutcome, HoppingPass};
use super::settings::Settings;
use super::vary::{ParameterRange, VariedParameter, VaryError};
use crate::draw::hopping::HoppingSample;
use crate::draw::FullSample;
use crate::error::ParamError;
use crate::model::groups::velocity_scale_mm_s;
use crate::model::params::{Amplitude, BotParams, BotUi, Drive, FREQUENCY};
use crate::report::point::{
    point_report, BotSummary, FullModel, FullStatus, NMinMethod, PointReport,
};
use crate::report::sweep::{SweepJob, SweepPoint};
use crate::report::Units;
use retry::RetryPass;
use std::fmt;
use std::hash::{Hash, Hasher};

/// Frequencies of the full-model sweep shown on the chart.
pub const FULL_CURVE_POINTS: usize = 256;

/// mm/s per unit of normalised w at `f` (1 in normalised units).
pub(crate) fn unit_factor(bot: &BotParams, f: f64, units: Units) -> f64 {
    match units {
        Units::Normalised => 1.0,
        Units::MmPerS => velocity_scale_mm_s(bot, f),
    }
}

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

    /// The numbers that name this axis, for [`FullCurveKey::id`].
    fn bits(&self) -> [u64; 11] {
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
/// prints it: the units line, the header with the varied column first, one row per point
/// (each orbit continued from the previous ones, at the reference effort of `curve`).
pub fn axis_csv(parameter: VariedParameter, points: &[SweepPoint]) -> Result<String, ParamError> {
    let mut job = SweepJob::along(points)?;
    while job.step() {}
    let mut out = format!(
        "{}\n{}\n",
        axis_csv_units(parameter),
        axis_csv_header(parameter)
    );
    for (p, r) in points.iter().zip(job.reports()) {
        out.push_str(&axis_csv_row(p.value, r));
        out.push('\n');
    }
    Ok(out)
}

/// A run of values of the varied parameter where there is no valid bot or drive (for
/// example k below the collapse limit): shown as a gap with its reason, never an error.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisGap {
    /// First invalid value of the run.
    pub from: f64,
    /// Last invalid value of the run.
    pub to: f64,
    /// Why the first of them is invalid.
    pub reason: String,
}

/// What the full-model curve depends on: the bot, the held amplitude and the chart's
/// frequency range; or, against another parameter, its [`ParameterAxis`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FullCurveKey {
    /// The bot (SI units); against another parameter, the current bot with that
    /// parameter's field at 0 (the curve does not depend on its current value).
    pub bot: BotParams,
    /// The amplitude held fixed along the sweep (`Eta(0)` against eta).
    pub amplitude: Amplitude,
    /// Lowest frequency of the chart (Hz); against another parameter, the fixed f.
    pub f_min_hz: f64,
    /// Highest frequency of the chart (Hz); against another parameter, the fixed f.
    pub f_max_hz: f64,
    /// None for the frequency sweep; else the parameter the curve is against.
    pub along: Option<ParameterAxis>,
}

impl FullCurveKey {
    /// The key of `settings`, whose validated bot is `bot`.
    pub fn of(settings: &Settings, bot: &BotParams) -> Self {
        FullCurveKey {
            bot: *bot,
            amplitude: settings.amplitude(),
            f_min_hz: settings.f_min_hz,
            f_max_hz: settings.f_max_hz,
            along: None,
        }
    }

    /// The key of the chart of `settings` (validated bot `bot`) against `x`: the
    /// frequency sweep ([`FullCurveKey::of`]) for f, else the sweep over `x`'s slider range.
    pub fn against(settings: &Settings, bot: &BotParams, x: VariedParameter) -> Self {
        if x == VariedParameter::Frequency {
            return FullCurveKey::of(settings, bot);
        }
        let axis = ParameterAxis::of(settings, x);
        let mut ui = settings.bot_ui();
        let bot = if ui.set(x.key(), 0.0) {
            BotParams::from_ui_unchecked(&ui)
        } else {
            *bot
        };
        FullCurveKey {
            bot,
            amplitude: axis.amplitude,
            f_min_hz: axis.freq_hz,
            f_max_hz: axis.freq_hz,
            along: Some(axis),
        }
    }

    /// The parameter the curve is against.
    pub fn x(&self) -> VariedParameter {
        self.along
            .map_or(VariedParameter::Frequency, |a| a.parameter)
    }

    /// A number naming this curve, the same for equal keys in every instance of the same
    /// build: a 52-bit hash of the key's bits, exact as an f64, so that it can tag the
    /// records crossing from a worker (a record of another curve is refused).
    pub fn id(&self) -> f64 {
        let mut h = std::collections::hash_map::DefaultHasher::new();
        let b = &self.bot;
        for v in [
            b.mass_kg,
            b.length_m,
            b.mu,
            b.stiffness_nm,
            b.alpha_rad,
            b.gravity,
            self.f_min_hz,
            self.f_max_hz,
        ] {
            v.to_bits().hash(&mut h);
        }
        match self.amplitude {
            Amplitude::Eta(e) => (0u8, e.to_bits()).hash(&mut h),
            Amplitude::ShakerMm(a) => (1u8, a.to_bits()).hash(&mut h),
        }
        // Nothing more for the frequency sweep: its ids stay what they were.
        if let Some(axis) = &self.along {
            axis.bits().hash(&mut h);
        }
        (h.finish() & ((1u64 << 52) - 1)) as f64
    }

    /// The `n`-point grid of the curve: its valid points in order and the gaps between
    /// them. For the frequency sweep the gaps (where a fixed A gives an eta out of range)
    /// are left out, as the chart always has.
    pub fn grid(&self, n: usize) -> (Vec<SweepPoint>, Vec<AxisGap>) {
        let Some(axis) = &self.along else {
            let points = self
                .frequencies(n)
                .into_iter()
                .map(|freq_hz| SweepPoint {
                    bot: self.bot,
                    drive: Drive {
                        freq_hz,
                        amplitude: self.amplitude,
                    },
                    value: freq_hz,
                })
                .collect();
            return (points, Vec::new());
        };
        let mut points = Vec::with_capacity(n);
        let mut gaps: Vec<AxisGap> = Vec::new();
        let mut in_gap = false;
        for v in axis.values(n) {
            match axis.point_at(v) {
                Ok(p) => {
                    points.push(p);
                    in_gap = false;
                }
                Err(e) => {
                    match gaps.last_mut() {
                        Some(gap) if in_gap => gap.to = v,
                        _ => gaps.push(AxisGap {
                            from: v,
                            to: v,
                            reason: e.to_string(),
                        }),
                    }
                    in_gap = true;
                }
            }
        }
        (points, gaps)
    }

    /// Frequencies of an `n`-point grid over the chart where the held amplitude gives an
    /// eta in range (a fixed A raises eta as f²).
    pub fn frequencies(&self, n: usize) -> Vec<f64> {
        let (f0, f1) = (self.f_min_hz, self.f_max_hz);
        (0..n)
            .map(|i| f0 + (f1 - f0) * i as f64 / (n - 1) as f64)
            .filter(|&f| self.amplitude.eta_at(f, self.bot.gravity).is_ok())
            .collect()
    }
}

/// Why a full-model point from elsewhere, or a share of the sweep, was refused.
#[derive(Debug, Clone, PartialEq)]
pub enum FullCurveError {
    /// The records' length is not a multiple of [`FullPointRecord::LEN`].
    RecordLength {
        /// Numbers given.
        len: usize,
    },
    /// The record belongs to another curve (older settings).
    OtherCurve {
        /// The id of this curve.
        expected: f64,
        /// The id the record carries.
        got: f64,
    },
    /// The record's grid index is not an index of this curve's grid.
    IndexOutOfRange {
        /// The index given.
        index: f64,
        /// Points on the grid.
        points: usize,
    },
    /// The record's frequency is not the grid's frequency at its index.
    FrequencyMismatch {
        /// The grid index.
        index: usize,
        /// The grid's frequency (Hz).
        expected_hz: f64,
        /// The record's frequency (Hz).
        got_hz: f64,
    },
    /// A field of the record holds an impossible value.
    BadField {
        /// The field's name.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// The settings of a sweep share are invalid.
    Param(ParamError),
}

impl fmt::Display for FullCurveError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FullCurveError::RecordLength { len } => write!(
                f,
                "{len} numbers are not whole full-model records of {} numbers each",
                FullPointRecord::LEN
            ),
            FullCurveError::OtherCurve { expected, got } => write!(
                f,
                "a full-model point of curve {got} arrived for curve {expected}; dropped"
            ),
            FullCurveError::IndexOutOfRange { index, points } => write!(
                f,
                "full-model point index {index} is outside the sweep of {points} frequencies"
            ),
            FullCurveError::FrequencyMismatch {
                index,
                expected_hz,
                got_hz,
            } => write!(
                f,
                "full-model point {index} is at {got_hz} Hz, the sweep has {expected_hz} Hz there"
            ),
            FullCurveError::BadField { field, value } => {
                write!(f, "full-model point field {field} = {value} is impossible")
            }
            FullCurveError::Param(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for FullCurveError {}

impl From<ParamError> for FullCurveError {
    fn from(e: ParamError) -> Self {
        FullCurveError::Param(e)
    }
}

/// One solved point of the full-model sweep as it crosses from a worker: the numbers of
/// the report's full-model part, tagged with its curve and grid index. Everything else of
/// the report (eta, A, the groups, w* and w*_loaded) is closed-form and recomputed where
/// the record arrives; the orbit stays in the worker.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FullPointRecord {
    /// [`FullCurveKey::id`] of the curve.
    pub curve_id: f64,
    /// Index in the curve's grid.
    pub index: usize,
    /// Frequency (Hz), the grid's at `index`.
    pub f_hz: f64,
    /// What became of the full model.
    pub status: FullStatus,
    /// `<w>` (normalised), when in contact.
    pub mean_w: Option<f64>,
    /// n_min of the orbit, when known.
    pub n_min: Option<f64>,
    /// Newton's final residual, when known.
    pub residual: Option<f64>,
    /// Newton iterations used.
    pub iterations: usize,
    /// Fourier harmonics used.
    pub harmonics: usize,
    /// How n_min was obtained.
    pub n_min_method: Option<NMinMethod>,
    /// The hybrid model's motion (or why there is none) at a contact-lost point, once the
    /// worker's hopping pass has reached it ([`super::hopping`]); None before and at
    /// every other point.
    pub hopping: Option<HoppingOutcome>,
}

/// Largest iteration or harmonic count a record may carry (far above any solver budget).
const MAX_COUNT: f64 = 1e7;

impl FullPointRecord {
    /// Numbers per record in [`FullPointRecord::to_numbers`]: curve id, index, f (Hz),
    /// status code (0 ok, 1 contact lost, 2 not converged, 3 invalid, 4 force balance
    /// singular), `<w>`, n_min,
    /// residual (NaN when absent), iterations, harmonics, n_min method (0 collocation,
    /// 1 shooting, NaN none), then the [`HoppingOutcome::LEN`] numbers of the hopping
    /// part (all NaN without one).
    pub const LEN: usize = 10 + HoppingOutcome::LEN;

    /// The grid index a record's numbers carry (its second number), as an unsigned index;
    /// a value that is not a valid index (negative, NaN, too large) gives `u32::MAX`, which
    /// no grid has.
    pub fn grid_index_of(numbers: &[f64]) -> u32 {
        match numbers.get(1) {
            Some(&i) if i >= 0.0 && i < u32::MAX as f64 && i.fract() == 0.0 => i as u32,
            _ => u32::MAX,
        }
    }

    /// The whole report of this record at its grid point, whose bot, bot summary and
    /// drive are `site` (None: the index is outside a grid of `points`): its full-model
    /// numbers with the closed forms at that frequency, computed as the sweep computes
    /// them. A record of another curve than `curve_id`, or at another frequency than the
    /// point's, is refused.
    fn report_at(
        &self,
        curve_id: f64,
        points: usize,
        site: Option<(&BotParams, &BotSummary, Drive)>,
    ) -> Result<PointReport, FullCurveError> {
        if self.curve_id != curve_id {
            return Err(FullCurveError::OtherCurve {
                expected: curve_id,
                got: self.curve_id,
            });
        }
        let (bot, summary, drive) = site.ok_or(FullCurveError::IndexOutOfRange {
            index: self.index as f64,
            points,
        })?;
        if self.f_hz.to_bits() != drive.freq_hz.to_bits() {
            return Err(FullCurveError::FrequencyMismatch {
                index: self.index,
                expected_hz: drive.freq_hz,
                got_hz: self.f_hz,
            });
        }
        Ok(point_report(bot, summary, &drive, |_, scale| {
            self.full_model(scale)
        })?)
    }

    /// The record of `report` at grid `index` of curve `curve_id`.
    pub fn of(curve_id: f64, index: usize, report: &PointReport) -> Self {
        let full = &report.full;
        FullPointRecord {
            curve_id,
            index,
            f_hz: report.f_hz,
            status: full.status,
            mean_w: full.mean_w,
            n_min: full.n_min,
            residual: full.residual,
            iterations: full.iterations,
            harmonics: full.harmonics,
            n_min_method: full.n_min_method,
            hopping: (full.status == FullStatus::ContactLost)
                .then(|| HoppingOutcome::of_report(&full.hybrid))
                .flatten(),
        }
    }

    /// The record as [`FullPointRecord::LEN`] numbers.
    pub fn to_numbers(&self) -> [f64; FullPointRecord::LEN] {
        let opt = |v: Option<f64>| v.unwrap_or(f64::NAN);
        let mut n = [f64::NAN; FullPointRecord::LEN];
        n[10..].copy_from_slice(&HoppingOutcome::to_numbers(self.hopping.as_ref()));
        n[..10].copy_from_slice(&[
            self.curve_id,
            self.index as f64,
            self.f_hz,
            match self.status {
                FullStatus::Ok => 0.0,
                FullStatus::ContactLost => 1.0,
                FullStatus::NotConverged => 2.0,
                FullStatus::Invalid => 3.0,
                FullStatus::ForceBalanceSingular => 4.0,
            },
            opt(self.mean_w),
            opt(self.n_min),
            opt(self.residual),
            self.iterations as f64,
            self.harmonics as f64,
            match self.n_min_method {
                Some(NMinMethod::Collocation) => 0.0,
                Some(NMinMethod::Shooting) => 1.0,
                None => f64::NAN,
            },
        ]);
        n
    }

    /// The report's full-model part these numbers describe (`scale`: mm/s per unit of
    /// w at the point). The solver's own message stays in the worker: the message says
    /// what became of the point.
    pub fn full_model(&self, scale: f64) -> FullModel {
        FullModel {
            status: self.status,
            mean_w: self.mean_w,
            mean_velocity_mm_s: self.mean_w.map(|w| w * scale),
            n_min: self.n_min,
            contact: self.status == FullStatus::Ok,
            residual: self.residual,
            iterations: self.iterations,
            harmonics: self.harmonics,
            n_min_method: self.n_min_method,
            message: (self.status != FullStatus::Ok)
                .then(|| format!("{} (solved in a sweep worker)", self.status)),
            hybrid: match &self.hopping {
                Some(h) => h.to_report(scale),
                None => crate::report::hopping::HybridReport::of_contact_orbit(self.mean_w, scale),
            },
        }
    }

    /// Read one record from `n` (untrusted: every field is checked).
    pub fn from_numbers(n: &[f64; FullPointRecord::LEN]) -> Result<Self, FullCurveError> {
        let count = |field: &'static str, v: f64| {
            if (0.0..=MAX_COUNT).contains(&v) && v.fract() == 0.0 {
                Ok(v as usize)
            } else {
                Err(FullCurveError::BadField { field, value: v })
            }
        };
        let finite_or_none = |field: &'static str, v: f64| {
            if v.is_nan() {
                Ok(None)
            } else if v.is_finite() {
                Ok(Some(v))
            } else {
                Err(FullCurveError::BadField { field, value: v })
            }
        };
        let status = match n[3] {
            0.0 => FullStatus::Ok,
            1.0 => FullStatus::ContactLost,
            2.0 => FullStatus::NotConverged,
            3.0 => FullStatus::Invalid,
            4.0 => FullStatus::ForceBalanceSingular,
            c => {
                return Err(FullCurveError::BadField {
                    field: "status",
                    value: c,
                })
            }
        };
        let mean_w = finite_or_none("mean_w", n[4])?;
        // <w> is there exactly when the orbit stays in contact.
        if mean_w.is_some() != (status == FullStatus::Ok) {
            return Err(FullCurveError::BadField {
                field: "mean_w",
                value: n[4],
            });
        }
        let n_min_method = match n[9] {
            m if m.is_nan() => None,
            0.0 => Some(NMinMethod::Collocation),
            1.0 => Some(NMinMethod::Shooting),
            m => {
                return Err(FullCurveError::BadField {
                    field: "n_min_method",
                    value: m,
                })
            }
        };
        let mut h = [0.0; HoppingOutcome::LEN];
        h.copy_from_slice(&n[10..]);
        let hopping = HoppingOutcome::from_numbers(&h)
            .map_err(|(field, value)| FullCurveError::BadField { field, value })?;
        // Only a contact-lost point has a hopping part.
        if hopping.is_some() && status != FullStatus::ContactLost {
            return Err(FullCurveError::BadField {
                field: "regime",
                value: n[10],
            });
        }
        Ok(FullPointRecord {
            curve_id: n[0],
            index: count("index", n[1])?,
            f_hz: n[2],
            status,
            mean_w,
            n_min: finite_or_none("n_min", n[5])?,
            residual: finite_or_none("residual", n[6])?,
            iterations: count("iterations", n[7])?,
            harmonics: count("harmonics", n[8])?,
            n_min_method,
            hopping,
        })
    }
}

/// The part of the sweep one worker computes: its own grid indices, in order, each orbit
/// the starting guess at its next point (continuation along its own points), at the same
/// interactive effort and with the same code as the main-thread sweep; then, when asked for
/// ([`SweepShare::with_retry_pass`], as the page's sweep workers do), the retry pass over
/// the points it left not converged ([`RetryPass`]: each solved as the CLI solves it), then
/// the hopping pass over its contact-lost points ([`HoppingPass`]), one point per call as
/// well.
#[derive(Debug, Clone)]
pub struct SweepShare {
    curve_id: f64,
    indices: Vec<usize>,
    /// The bot and drive at each of the share's points.
    sites: Vec<SweepPoint>,
    job: SweepJob,
    /// Whether the retry pass follows the contact pass.
    retries: bool,
    /// Whether the share runs only the slow passes [`SweepShare::redo`] gave it (no
    /// contact pass).
    slow_passes_only: bool,
    /// The retry pass, once the contact pass is done.
    retry: Option<RetryPass>,
    /// The hopping pass, once the retry pass is done.
    hopping: Option<HoppingPass>,
}

impl SweepShare {
    /// The share of the curve of `key` at grid `indices` (each an index of
    /// [`FullCurveKey::frequencies`] with [`FULL_CURVE_POINTS`]).
    pub fn new(key: &FullCurveKey, indices: &[usize]) -> Result<Self, FullCurveError> {
        let (grid, _) = key.grid(FULL_CURVE_POINTS);
        let mut points = Vec::with_capacity(indices.len());
        for &i in indices {
            let p = grid.get(i).ok_or(FullCurveError::IndexOutOfRange {
                index: i as f64,
                points: grid.len(),
            })?;
            points.push(*p);
        }
        let job = match key.along {
            None => {
                let frequencies = points.iter().map(|p| p.drive.freq_hz).collect();
                SweepJob::new(&key.bot, key.amplitude, frequencies)?
            }
            Some(_) => SweepJob::along(&points)?,
        };
        Ok(SweepShare {
            curve_id: key.id(),
            indices: indices.to_vec(),
            sites: points,
            job: job.interactive(),
            retries: false,
            slow_passes_only: false,
            retry: None,
            hopping: None,
        })
    }

    /// The same share with the retry pass after the contact pass: each point it leaves not
    /// converged is solved again as the CLI's `point` solves it ([`RetryPass`]; 0.1 s to
    /// seconds a point), its record replacing the not-converged one.
    pub fn with_retry_pass(mut self) -> Self {
        self.enable_retry_pass();
        self
    }

    /// Ask for the retry pass (see [`SweepShare::with_retry_pass`]) on a share in place.
    pub fn enable_retry_pass(&mut self) {
        self.retries = true;
    }

    /// Make the share the slow passes that a worker which trapped left undone, given to
    /// its replacement with the same share: the retry pass over the grid indices `retry`
    /// (their contact-pass records arrived not converged, their retry records did not)
    /// and the hopping pass over the contact-lost points whose contact-pass records are
    /// `records` (numbers of [`FullPointRecord`]s one after another, as
    /// [`FullCurve::records_at`] gives them; their hopping records did not arrive). No
    /// contact pass. Each point keeps its position in the share, so that a run of
    /// consecutive contact-lost points shares its motions as in the pass it replaces.
    /// An index that is not the share's, or a record of another curve or frequency or not
    /// contact-lost, is an error and changes nothing.
    pub fn redo(&mut self, retry: &[usize], records: &[f64]) -> Result<(), FullCurveError> {
        let position_of = |index: usize| {
            (self.indices.iter().position(|&i| i == index)).ok_or(FullCurveError::IndexOutOfRange {
                index: index as f64,
                points: self.indices.len(),
            })
        };
        let retry_positions =
            (retry.iter().map(|&i| position_of(i))).collect::<Result<Vec<_>, _>>()?;
        let mut lost = Vec::new();
        for numbers in records.chunks(FullPointRecord::LEN) {
            let numbers: &[f64; FullPointRecord::LEN] = numbers
                .try_into()
                .map_err(|_| FullCurveError::RecordLength { len: records.len() })?;
            let record = FullPointRecord::from_numbers(numbers)?;
            if record.status != FullStatus::ContactLost {
                return Err(FullCurveError::BadField {
                    field: "status",
                    value: numbers[3],
                });
            }
            let position = position_of(record.index)?;
            let site = self.sites[position];
            let summary = BotSummary::new(&site.bot)?;
            let at = Some((&site.bot, &summary, site.drive));
            let report = record.report_at(self.curve_id, self.indices.len(), at)?;
            lost.push((position, report, site.bot));
        }
        lost.sort_by_key(|(position, _, _)| *position);
        let sites = &self.sites;
        self.retry = Some(RetryPass::at(&retry_positions, |i| sites.get(i).copied()));
        self.hopping = Some(HoppingPass::at(lost));
        self.retries = true;
        self.slow_passes_only = true;
        Ok(())
    }

    /// [`FullCurveKey::id`] of the curve this share belongs to.
    pub fn curve_id(&self) -> f64 {
        self.curve_id
    }

    /// Points of this share not solved yet: of the contact pass, then of the retry and
    /// the hopping pass (each counted once it has started).
    pub fn remaining(&self) -> usize {
        let contact = if self.slow_passes_only {
            0
        } else {
            self.indices.len()
        };
        contact - self.job.reports().len()
            + self.retry.as_ref().map_or(0, RetryPass::remaining)
            + self.hopping.as_ref().map_or(0, HoppingPass::remaining)
    }

    /// Whether every point of the share's contact pass is solved (the retry and hopping
    /// passes, if any, come next): the records so far complete the share's part of the
    /// curve.
    pub fn contact_pass_done(&self) -> bool {
        self.slow_passes_only || self.job.reports().len() == self.indices.len()
    }

    /// Whether the contact pass is done and some of its points have `status`.
    fn contact_pass_left(&self, status: FullStatus) -> bool {
        self.contact_pass_done() && (self.job.reports().iter()).any(|r| r.full.status == status)
    }

    /// Whether a retry pass follows the finished contact pass: some point did not
    /// converge and the pass has not run through yet.
    pub fn retry_pass_ahead(&self) -> bool {
        match &self.retry {
            None => self.retries && self.contact_pass_left(FullStatus::NotConverged),
            Some(pass) => pass.remaining() > 0,
        }
    }

    /// Whether a hopping pass follows the finished contact pass: some point lost contact
    /// and the pass has not run through yet.
    pub fn hopping_pass_ahead(&self) -> bool {
        match &self.hopping {
            None => !self.slow_passes_only && self.contact_pass_left(FullStatus::ContactLost),
            Some(pass) => pass.remaining() > 0,
        }
    }

    /// Whether points that are not interrupted follow the finished contact pass (the
    /// retry pass, 0.1 s to seconds a point, or the hopping pass, 50-300 ms a point): the
    /// worker says so, and the page keeps a standby worker for the next curve meanwhile.
    pub fn slow_pass_ahead(&self) -> bool {
        self.retry_pass_ahead() || self.hopping_pass_ahead()
    }

    /// Solve the next point of the share (the contact pass, then the retry pass, whose
    /// records replace a not-converged point's, then the hopping pass, whose records
    /// repeat a contact-lost point's with its hopping part); None once all are done.
    pub fn solve_next(&mut self) -> Option<FullPointRecord> {
        if self.slow_passes_only {
            // Its hopping pass, if any, is the one [`SweepShare::redo`] made.
            return (self.solve_next_retry()).or_else(|| self.solve_next_hopping());
        }
        if !self.job.step() {
            return self
                .solve_next_retry()
                .or_else(|| self.solve_next_hopping());
        }
        let done = self.job.reports().len();
        let report = self.job.reports().last()?;
        Some(FullPointRecord::of(
            self.curve_id,
            self.indices[done - 1],
            report,
        ))
    }

    /// The next point of the retry pass (started when first asked for), if there is one.
    fn solve_next_retry(&mut self) -> Option<FullPointRecord> {
        if !self.retries {
            return None;
        }
        let sites = &self.sites;
        let pass = self
            .retry
            .get_or_insert_with(|| RetryPass::new(self.job.reports(), |i| sites.get(i).copied()));
        let (position, report) = pass.solve_next()?;
        Some(FullPointRecord::of(
            self.curve_id,
            *self.indices.get(position)?,
            &report,
        ))
    }

    /// The next point of the hopping pass (started when first asked for).
    fn solve_next_hopping(&mut self) -> Option<FullPointRecord> {
        if self.hopping.is_none() {
            let sites = &self.sites;
            let bot_at = |i: usize| {
                (sites.get(i).or(sites.first()))
                    .map(|p| p.bot)
                    .unwrap_or_default()
            };
            self.hopping = Some(HoppingPass::new(self.job.reports(), bot_at));
        }
        let (position, report) = self.hopping.as_mut()?.solve_next()?;
        Some(FullPointRecord::of(
            self.curve_id,
            *self.indices.get(position)?,
            report,
        ))
    }
}

/// The full-model curve of one [`FullCurveKey`]: one report per grid point, filled in any
/// order.
#[derive(Debug, Clone)]
pub struct FullCurve {
    key: FullCurveKey,
    id: f64,
    summary: BotSummary,
    frequencies: Vec<f64>,
    /// Against another parameter: each grid point's bot, drive and value, with the bot's
    /// summary (empty for the frequency sweep, whose bot is the key's).
    sites: Vec<(SweepPoint, BotSummary)>,
    /// The values of the varied parameter where there is no valid point.
    gaps: Vec<AxisGap>,
    points: Vec<Option<PointReport>>,
    /// Where each point stands in the workers' retry pass.
    retry: Vec<Retry>,
    /// Retried points whose record changed the point (its status or `<w>`).
    retry_changes: usize,
    filled: usize,
    /// The main-thread sweep over the whole grid, in frequency order (see
    /// [`FullCurve::advance`]).
    job: SweepJob,
}

impl FullCurve {
    /// The curve of `key`, with no point solved yet.
    pub fn new(key: FullCurveKey) -> Result<Self, ParamError> {
        if key.along.is_some() {
            return Self::along(key);
        }
        let frequencies = key.frequencies(FULL_CURVE_POINTS);
        let job = SweepJob::new(&key.bot, key.amplitude, frequencies.clone())?.interactive();
        Ok(FullCurve {
            key,
            id: key.id(),
            summary: BotSummary::new(&key.bot)?,
            points: vec![None; frequencies.len()],
            retry: vec![Retry::NotNeeded; frequencies.len()],
            retry_changes: 0,
            frequencies,
            sites: Vec::new(),
            gaps: Vec::new(),
            filled: 0,
            job,
        })
    }

    /// The curve of a key against another parameter: its valid points, continued along
    /// the parameter; its invalid values are gaps. With no valid point at all, the error
    /// of the first.
    fn along(key: FullCurveKey) -> Result<Self, ParamError> {
        let (grid, gaps) = key.grid(FULL_CURVE_POINTS);
        let sites = grid
            .iter()
            .map(|p| BotSummary::new(&p.bot).map(|s| (*p, s)))
            .collect::<Result<Vec<_>, _>>()?;
        let summary = match sites.first() {
            Some((_, s)) => *s,
            None => match key.along.map(|a| a.point_at(a.from)) {
                Some(Err(e)) => return Err(e),
                _ => BotSummary::new(&key.bot)?,
            },
        };
        let job = SweepJob::along(&grid)?.interactive();
        Ok(FullCurve {
            key,
            id: key.id(),
            summary,
            points: vec![None; grid.len()],
            retry: vec![Retry::NotNeeded; grid.len()],
            retry_changes: 0,
            frequencies: grid.iter().map(|p| p.drive.freq_hz).collect(),
            sites,
            gaps,
            filled: 0,
            job,
        })
    }

    /// What the curve depends on.
    pub fn key(&self) -> &FullCurveKey {
        &self.key
    }

    /// [`FullCurveKey::id`] of the curve.
    pub fn id(&self) -> f64 {
        self.id
    }

    /// The grid's frequencies (Hz), in order (all the fixed f against another parameter).
    pub fn frequencies(&self) -> &[f64] {
        &self.frequencies
    }

    /// The parameter the curve is against.
    pub fn x(&self) -> VariedParameter {
        self.key.x()
    }

    /// The grid's values of the varied parameter (its unit; Hz for the frequency sweep).
    pub fn values(&self) -> Vec<f64> {
        if self.sites.is_empty() {
            return self.frequencies.clone();
        }
        self.sites.iter().map(|(p, _)| p.value).collect()
    }

    /// The runs of values without a valid point (none for the frequency sweep).
    pub fn gaps(&self) -> &[AxisGap] {
        &self.gaps
    }

    /// The bot, its summary and the drive at grid point `index`, if it is one.
    fn site(&self, index: usize) -> Option<(&BotParams, &BotSummary, Drive)> {
        if self.key.along.is_some() {
            return self.sites.get(index).map(|(p, s)| (&p.bot, s, p.drive));
        }
        let drive = Drive {
            freq_hz: *self.frequencies.get(index)?,
            amplitude: self.key.amplitude,
        };
        Some((&self.key.bot, &self.summary, drive))
    }

    /// Solve the next frequency of the main-thread sweep (in frequency order, each orbit
    /// seeding the next) and keep it unless that point already arrived from elsewhere;
    /// false once the curve is complete.
    pub fn advance(&mut self) -> bool {
        if self.is_complete() || !self.job.step() {
            return false;
        }
        let index = self.job.reports().len() - 1;
        if let Some(report) = self.job.reports().last() {
            if self.points[index].is_none() {
                self.retry[index] = Retry::first(report);
                self.points[index] = Some(report.clone());
                self.filled += 1;
            }
        }
        !self.is_complete()
    }

    /// Record points solved elsewhere: `numbers` is a run of [`FullPointRecord`]s (as
    /// [`FullPointRecord::to_numbers`]). Either every record is taken or, on the first
    /// bad one, none is; a point already known is kept, but takes the hopping part of a
    /// record that has one (the workers' hopping pass), except that a point that arrived
    /// not converged is replaced by the next record of it, whatever its status: a share
    /// sends a point's contact-pass record once, and only its retry pass sends a
    /// not-converged point again ([`retry::RetryPass`], the CLI's solve). Returns how many
    /// were new.
    pub fn push(&mut self, numbers: &[f64]) -> Result<usize, FullCurveError> {
        if numbers.len() % FullPointRecord::LEN != 0 {
            return Err(FullCurveError::RecordLength { len: numbers.len() });
        }
        let mut reports = Vec::with_capacity(numbers.len() / FullPointRecord::LEN);
        for chunk in numbers.chunks_exact(FullPointRecord::LEN) {
            let mut n = [0.0; FullPointRecord::LEN];
            n.copy_from_slice(chunk);
            let record = FullPointRecord::from_numbers(&n)?;
            reports.push((record.index, record.hopping, self.report_of(&record)?));
        }
        let mut new = 0;
        for (index, hopping, report) in reports {
            match &mut self.points[index] {
                None => {
                    self.retry[index] = Retry::first(&report);
                    self.points[index] = Some(report);
                    self.filled += 1;
                    new += 1;
                }
                Some(known) if self.retry[index] == Retry::Waiting => {
                    let same_w =
                        known.full.mean_w.map(f64::to_bits) == report.full.mean_w.map(f64::to_bits);
                    if known.full.status != report.full.status || !same_w {
                        self.retry_changes += 1;
                    }
                    *known = report;
                    self.retry[index] = Retry::Done;
                }
                Some(known) if hopping.is_some() && known.full.status == report.full.status => {
                    known.full.hybrid = report.full.hybrid;
                }
                Some(_) => {}
            }
        }
        Ok(new)
    }

    /// (points retried, points to retry: those that arrived not converged, points not
    /// converged now) of the curve so far: the workers' retry pass solves each point the
    /// contact pass left not converged again, as the CLI does ([`retry::RetryPass`]).
    pub fn retry_progress(&self) -> (usize, usize, usize) {
        let not_converged = (self.reports())
            .filter(|r| r.full.status == FullStatus::NotConverged)
            .count();
        let (done, total) = self.retry.iter().fold((0, 0), |(done, total), r| match r {
            Retry::NotNeeded => (done, total),
            Retry::Waiting => (done, total + 1),
            Retry::Done => (done + 1, total + 1),
        });
        (done, total, not_converged)
    }

    /// Grid indices of the points whose retry record has not arrived yet (they arrived
    /// not converged), in order.
    pub fn retry_waiting(&self) -> Vec<usize> {
        (0..self.retry.len())
            .filter(|&i| self.retry[i] == Retry::Waiting)
            .collect()
    }

    /// The curve's revision for what is derived from it once complete (the full model's
    /// crossings, the branches): 0 until the workers' retry pass is over (every point that
    /// arrived not converged retried), then the number of retried points whose status or
    /// `<w>` the retry changed. So what was found from the curve as the contact pass left
    /// it is found again once, when the retry pass ends, and only if it changed something.
    pub fn revision(&self) -> usize {
        if self.retry.contains(&Retry::Waiting) {
            0
        } else {
            self.retry_changes
        }
    }

    /// Grid indices of the contact-lost points whose hopping record has not arrived: a
    /// sweep worker that trapped in its hopping pass leaves them to its replacement.
    pub fn hopping_waiting(&self) -> Vec<usize> {
        (self.points.iter().enumerate())
            .filter_map(|(i, p)| p.as_ref().map(|r| (i, r)))
            .filter(|(_, r)| r.full.status == FullStatus::ContactLost)
            .filter(|(_, r)| HoppingOutcome::of_report(&r.full.hybrid).is_none())
            .map(|(i, _)| i)
            .collect()
    }

    /// The records (numbers, one after another) of the solved points among grid
    /// `indices`, in the order given; an index not solved or out of the grid is left out.
    pub fn records_at(&self, indices: &[usize]) -> Vec<f64> {
        (indices.iter())
            .filter_map(|&i| self.points.get(i)?.as_ref().map(|r| (i, r)))
            .flat_map(|(i, r)| FullPointRecord::of(self.id, i, r).to_numbers())
            .collect()
    }

    /// (points with the hopping pass's outcome, contact-lost points) of the curve so far.
    pub fn hopping_progress(&self) -> (usize, usize) {
        let lost = self
            .reports()
            .filter(|r| r.full.status == FullStatus::ContactLost);
        lost.fold((0, 0), |(done, total), r| {
            let known = HoppingOutcome::of_report(&r.full.hybrid).is_some();
            (done + usize::from(known), total + 1)
        })
    }

    /// The whole report of a record of this curve: its full-model numbers with the
    /// closed forms at its frequency, computed as the sweep computes them.
    fn report_of(&self, r: &FullPointRecord) -> Result<PointReport, FullCurveError> {
        r.report_at(self.id, self.frequencies.len(), self.site(r.index))
    }

    /// True when every frequency of the grid has been solved.
    pub fn is_complete(&self) -> bool {
        self.filled == self.points.len()
    }

    /// (solved, total) frequencies.
    pub fn progress(&self) -> (usize, usize) {
        (self.filled, self.points.len())
    }

    /// Grid indices not solved yet, in order.
    pub fn missing(&self) -> Vec<usize> {
        (0..self.points.len())
            .filter(|&i| self.points[i].is_none())
            .collect()
    }

    /// The reports solved so far, in frequency order.
    pub fn reports(&self) -> impl Iterator<Item = &PointReport> {
        self.points.iter().flatten()
    }

    /// The solved samples in frequency order, in `units`.
    pub fn samples(&self, units: Units) -> Vec<(f64, FullSample)> {
        if self.key.along.is_some() {
            return self.axis_samples(units);
        }
        self.reports()
            .map(|r| {
                let sample =
                    sample_of(r, super::Session::unit_factor(&self.key.bot, r.f_hz, units));
                (r.f_hz, sample)
            })
            .collect()
    }

    /// Against another parameter: (value, sample) of each solved point, in `units` (mm/s
    /// scaled by each point's own bot).
    fn axis_samples(&self, units: Units) -> Vec<(f64, FullSample)> {
        self.points
            .iter()
            .zip(&self.sites)
            .filter_map(|(r, (p, _))| {
                let r = r.as_ref()?;
                Some((p.value, sample_of(r, unit_factor(&p.bot, r.f_hz, units))))
            })
            .collect()
    }

    /// The hopping pass's points so far, in order and in `units` (mm/s scaled by each
    /// point's own bot): every contact-lost point with the hybrid model's outcome.
    pub fn hopping_samples(&self, units: Units) -> Vec<HoppingSample> {
        let values = self.values();
        self.points
            .iter()
            .enumerate()
            .filter_map(|(i, r)| {
                let r = r.as_ref()?;
                if r.full.status != FullStatus::ContactLost {
                    return None;
                }
                let outcome = HoppingOutcome::of_report(&r.full.hybrid)?;
                let (bot, _, _) = self.site(i)?;
                let unit = unit_factor(bot, r.f_hz, units);
                let x = *values.get(i)?;
                Some(match outcome {
                    HoppingOutcome::Motion {
                        regime,
                        mean_w,
                        mean_w_std_error,
                        period_multiple,
                        ..
                    } => HoppingSample {
                        x,
                        value: mean_w * unit,
                        std_error: mean_w_std_error.map(|e| e * unit),
                        regime: Some(regime),
                        period_multiple,
                    },
                    HoppingOutcome::NoMotion(_) => HoppingSample {
                        x,
                        value: f64::NAN,
                        std_error: None,
                        regime: None,
                        period_multiple: None,
                    },
                })
            })
            .collect()
    }

    /// The solved reports with the varied parameter's value at each, in order.
    pub fn reports_with_values(&self) -> Vec<(f64, &PointReport)> {
        let values = self.values();
        self.points
            .iter()
            .zip(values)
            .filter_map(|(r, v)| r.as_ref().map(|r| (v, r)))
            .collect()
    }
}

/// Where a point of a [`FullCurve`] stands in the workers' retry pass.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Retry {
    /// Not solved yet, or solved by the contact pass with an answer.
    NotNeeded,
    /// The contact pass left it not converged; its retry record has not arrived.
    Waiting,
    /// Its retry record arrived and replaced the contact pass's.
    Done,
}

impl Retry {
    /// The retry state of a point whose first report is `report`.
    fn first(report: &PointReport) -> Self {
        match report.full.status {
            FullStatus::NotConverged => Retry::Waiting,
            _ => Retry::NotNeeded,
        }
    }
}

/// What the chart shows of report `r`, scaled by `unit` (mm/s or 1 per normalised w).
fn sample_of(r: &PointReport, unit: f64) -> FullSample {
    match (r.full.status, r.full.mean_w) {
        (FullStatus::Ok, Some(w)) => FullSample::Value(w * unit),
        (FullStatus::ContactLost, _) => FullSample::ContactLost,
        (FullStatus::ForceBalanceSingular, _) => FullSample::ForceBalanceSingular,
        _ => FullSample::Failed,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::explorer::query::{parse_query, to_query};
    use crate::explorer::AmplitudeMode;
    use crate::model::registry::SettingKey;

    fn key_of(s: &Settings) -> FullCurveKey {
        FullCurveKey::of(s, &s.validate().unwrap())
    }

    /// The records of every point of `curve`'s grid, solved by `workers` shares taking
    /// interleaved indices (worker i of N: i, i+N, ...).
    fn records_from_shares(key: &FullCurveKey, total: usize, workers: usize) -> Vec<f64> {
        let mut numbers = Vec::new();
        for w in 0..workers {
            let indices: Vec<usize> = (w..total).step_by(workers).collect();
            let mut share = SweepShare::new(key, &indices).unwrap();
            assert_eq!(share.remaining(), indices.len());
            while let Some(r) = share.solve_next() {
                numbers.extend_from_slice(&r.to_numbers());
            }
            assert_eq!(share.remaining(), 0);
        }
        numbers
    }

    #[test]
    fn a_record_crosses_as_numbers_and_back_unchanged() {
        let r = FullPointRecord {
            curve_id: 12345.0,
            index: 7,
            f_hz: 13.5,
            status: FullStatus::Ok,
            mean_w: Some(-0.0123),
            n_min: Some(0.4),
            residual: Some(1e-13),
            iterations: 9,
            harmonics: 24,
            n_min_method: Some(NMinMethod::Collocation),
            hopping: None,
        };
        assert_eq!(FullPointRecord::from_numbers(&r.to_numbers()), Ok(r));
        let lost = FullPointRecord {
            status: FullStatus::ContactLost,
            mean_w: None,
            residual: None,
            n_min_method: None,
            ..r
        };
        assert_eq!(FullPointRecord::from_numbers(&lost.to_numbers()), Ok(lost));
    }

    #[test]
    fn impossible_records_are_refused_with_the_field_named() {
        let good = FullPointRecord {
            curve_id: 1.0,
            index: 0,
            f_hz: 1.0,
            status: FullStatus::Ok,
            mean_w: Some(0.1),
            n_min: Some(0.5),
            residual: None,
            iterations: 3,
            harmonics: 8,
            n_min_method: None,
            hopping: None,
        }
        .to_numbers();
        for (field, position, value) in [
            ("index", 1, -1.0),
            ("index", 1, 0.5),
            ("status", 3, 7.0),
            ("mean_w", 4, f64::NAN),
            ("mean_w", 4, f64::INFINITY),
            ("iterations", 7, f64::NAN),
            ("harmonics", 8, 1e300),
            ("n_min_method", 9, 2.0),
        ] {
            let mut n = good;
            n[position] = value;
            match FullPointRecord::from_numbers(&n) {
                Err(FullCurveError::BadField { field: f, .. }) => assert_eq!(f, field),
                other => panic!("{field} = {value}: {other:?}"),
            }
        }
    }

    /// One share over the whole grid in order is the main-thread sweep: every report
    /// rebuilt from its record equals the sweep's own, bit for bit, except for the
    /// solver's message (which stays in the worker).
    #[test]
    fn one_share_in_order_gives_the_main_thread_reports() {
        for amplitude_mode in [AmplitudeMode::Eta, AmplitudeMode::ShakerMm] {
            let mut s = Settings::default();
            s.set_mode(amplitude_mode);
            let key = key_of(&s);
            let mut main = FullCurve::new(key).unwrap();
            while main.advance() {}
            assert!(main.is_complete());
            let mut pushed = FullCurve::new(key).unwrap();
            let total = pushed.frequencies().len();
            assert_eq!(total, main.frequencies().len());
            let numbers = records_from_shares(&key, total, 1);
            assert_eq!(pushed.push(&numbers), Ok(total));
            assert!(pushed.is_complete());
            let statuses: Vec<FullStatus> = main.reports().map(|r| r.full.status).collect();
            assert!(statuses.contains(&FullStatus::Ok));
            for (a, b) in main.reports().zip(pushed.reports()) {
                let mut b = b.clone();
                b.full.message = a.full.message.clone();
                assert_eq!(a, &b, "{} Hz", a.f_hz);
                assert_eq!(a.csv_row(), b.csv_row());
            }
            for units in Units::ALL {
                assert_eq!(main.samples(units), pushed.samples(units));
            }
        }
    }

    /// Three shares with interleaved points (each continuing along its own points) give
    /// the main-thread curve at interactive accuracy: `<w>` to 1e-6 of the curve's scale,
    /// the same status at every frequency.
    #[test]
    fn interleaved_shares_give_the_main_thread_curve_at_interactive_accuracy() {
        let key = key_of(&Settings::default());
        let mut main = FullCurve::new(key).unwrap();
        while main.advance() {}
        let mut pushed = FullCurve::new(key).unwrap();
        let total = pushed.frequencies().len();
        let numbers = records_from_shares(&key, total, 3);
        assert_eq!(pushed.push(&numbers), Ok(total));
        let scale = main
            .reports()
            .filter_map(|r| r.full.mean_w)
            .fold(0.0_f64, |m, w| m.max(w.abs()));
        assert!(scale > 0.0);
        for (a, b) in main.reports().zip(pushed.reports()) {
            assert_eq!(a.f_hz, b.f_hz);
            assert_eq!(a.full.status, b.full.status, "{} Hz", a.f_hz);
            if let (Some(wa), Some(wb)) = (a.full.mean_w, b.full.mean_w) {
                assert!(
                    (wa - wb).abs() <= 1e-6 * scale,
                    "{} Hz: {wa} vs {wb}",
                    a.f_hz
                );
            }
        }
    }

    #[test]
    fn records_of_another_curve_or_frequency_are_refused_whole() {
        let s = Settings::default();
        let key = key_of(&s);
        let mut other = s.clone();
        other.set(SettingKey::Stiffness, 4.0);
        let other_key = key_of(&other);
        assert_ne!(key.id(), other_key.id());
        let mut share = SweepShare::new(&other_key, &[0, 1]).unwrap();
        let mut numbers = Vec::new();
        while let Some(r) = share.solve_next() {
            numbers.extend_from_slice(&r.to_numbers());
        }
        let mut curve = FullCurve::new(key).unwrap();
        assert!(matches!(
            curve.push(&numbers),
            Err(FullCurveError::OtherCurve { .. })
        ));
        assert_eq!(curve.progress().0, 0);
        // Right curve, wrong frequency: refused; a good record before it is not taken.
        let mut share = SweepShare::new(&key, &[0, 1]).unwrap();
        let first = share.solve_next().unwrap();
        let mut second = share.solve_next().unwrap();
        second.f_hz += 1e-9;
        let mut numbers = first.to_numbers().to_vec();
        numbers.extend_from_slice(&second.to_numbers());
        assert!(matches!(
            curve.push(&numbers),
            Err(FullCurveError::FrequencyMismatch { index: 1, .. })
        ));
        assert_eq!(curve.progress().0, 0);
        assert!(matches!(
            curve.push(&numbers[..5]),
            Err(FullCurveError::RecordLength { len: 5 })
        ));
        // A repeated point is kept once.
        assert_eq!(curve.push(&first.to_numbers()), Ok(1));
        assert_eq!(curve.push(&first.to_numbers()), Ok(0));
        assert_eq!(curve.missing().first(), Some(&1));
        assert!(SweepShare::new(&key, &[FULL_CURVE_POINTS]).is_err());
    }

    /// A worker rebuilds the settings from the page's query: it must find the same curve
    /// (same id, same grid) in both amplitude modes and for values that do not print
    /// short.
    #[test]
    fn the_query_round_trip_names_the_same_curve() {
        for mode in [AmplitudeMode::Eta, AmplitudeMode::ShakerMm] {
            let mut s = Settings::default();
            s.set_mode(mode);
            s.set(SettingKey::Stiffness, 3.0 + 1.0 / 3.0);
            s.set(SettingKey::Frequency, 17.0 + 1.0 / 7.0);
            s.set(SettingKey::ChartMaxFrequency, 45.1);
            let (back, warnings) = parse_query(&to_query(&s));
            assert!(warnings.is_empty(), "{warnings:?}");
            let (a, b) = (key_of(&s), key_of(&back));
            assert_eq!(a, b);
            assert_eq!(a.id(), b.id());
            assert_eq!(
                a.frequencies(FULL_CURVE_POINTS),
                b.frequencies(FULL_CURVE_POINTS)
            );
        }
    }

    /// What the key leaves out: f (with either amplitude held) and the units.
    #[test]
    fn the_key_ignores_f_and_units_but_not_the_held_amplitude() {
        for mode in [AmplitudeMode::Eta, AmplitudeMode::ShakerMm] {
            let mut s = Settings::default();
            s.set_mode(mode);
            let before = key_of(&s);
            s.set(SettingKey::Frequency, 9.0);
            s.units = Units::Normalised;
            assert_eq!(key_of(&s), before);
            assert_eq!(key_of(&s).id(), before.id());
            let held = mode.held();
            s.set(held, s.get(held) * 1.1);
            assert_ne!(key_of(&s), before);
            assert_ne!(key_of(&s).id(), before.id());
        }
    }

    /// Against the stiffness, with a heavy bot whose soft end collapses: the invalid
    /// values are one gap with its reason, the current k is not in the key, and
    /// interleaved shares give the main thread's curve at interactive accuracy.
    #[test]
    fn a_curve_against_k_has_its_collapse_gap_and_shares_like_the_frequency_sweep() {
        let mut s = Settings::default();
        s.set(SettingKey::Mass, 30.0);
        s.set(SettingKey::Stiffness, 12.0);
        let bot = s.validate().unwrap();
        let key = FullCurveKey::against(&s, &bot, VariedParameter::Stiffness);
        let mut moved = s.clone();
        moved.set(SettingKey::Stiffness, 20.0);
        let moved_key = FullCurveKey::against(&moved, &moved.validate().unwrap(), key.x());
        assert_eq!((key, key.id()), (moved_key, moved_key.id()));
        assert_ne!(key.id(), key_of(&s).id());
        let mut main = FullCurve::new(key).unwrap();
        assert_eq!(main.gaps().len(), 1);
        let gap = &main.gaps()[0];
        assert_eq!(gap.from, 0.5);
        assert!(gap.reason.contains("collapse"), "{}", gap.reason);
        let total = main.frequencies().len();
        assert!(total < FULL_CURVE_POINTS && total > FULL_CURVE_POINTS / 2);
        assert!(main.values().iter().all(|&k| k > gap.to));
        while main.advance() {}
        let mut pushed = FullCurve::new(key).unwrap();
        assert_eq!(pushed.push(&records_from_shares(&key, total, 3)), Ok(total));
        let (a, b) = (main.samples(Units::MmPerS), pushed.samples(Units::MmPerS));
        assert_eq!(a.len(), total);
        for ((ka, sa), (kb, sb)) in a.iter().zip(&b) {
            assert_eq!(ka, kb);
            match (sa, sb) {
                (FullSample::Value(x), FullSample::Value(y)) => {
                    assert!(
                        (x - y).abs() <= 1e-6 * x.abs().max(1e-3),
                        "k = {ka}: {x} vs {y}"
                    )
                }
                _ => assert_eq!(sa, sb, "k = {ka}"),
            }
        }
    }
}
