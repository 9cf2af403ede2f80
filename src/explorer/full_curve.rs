//! The full model's curve on the chart, wherever its points are computed.
//!
//! The curve depends only on the bot, the held amplitude (eta or A) and the chart's
//! frequency range ([`FullCurveKey`]): not on the current frequency f (the sweep holds the
//! amplitude, so moving f only moves the marker) and not on the units (they only rescale
//! it). Against another parameter (the chart's `x` axis, [`ParameterAxis`]) it depends on
//! everything but that parameter's current value, in the same way.
//!
//! Its points are computed in passes, each written down as a state machine with its table:
//! - the worker side, [`SweepShare`] ([`share`]): one share of the grid, solved by the
//!   contact pass, then the retry pass, then the hopping pass ([`Pass`]);
//! - the page side, [`FullCurve`] ([`curve`]): one point per grid value, filled on the
//!   spot in order by [`FullCurve::advance`] (the page's main-thread fallback) or from the
//!   shares' records ([`FullPointRecord`], small numeric records, never orbits), each record
//!   taken as what it is for its point ([`Arrival`]).

pub mod curve;
mod key;
pub mod retry;
pub mod share;
#[cfg(test)]
mod tests;

pub use curve::{Arrival, FullCurve, PointState};
pub use key::FullCurveKey;
pub use share::{Pass, SweepShare};

use super::hopping::HoppingOutcome;
use crate::error::ParamError;
use crate::jobs::settings::Settings;
use crate::model::params::{BotParams, Drive};
use crate::report::point::{
    point_report, BotSummary, FullModel, FullStatus, NMinMethod, PointReport,
};
use crate::report::Units;
use std::fmt;

/// Frequencies of the full-model sweep shown on the chart.
pub const FULL_CURVE_POINTS: usize = 256;

/// mm/s per unit of normalised w at `f` (1 in normalised units).
pub(crate) fn unit_factor(bot: &BotParams, f: f64, units: Units) -> f64 {
    units.per_normalised_w(bot, f)
}

pub use crate::jobs::axis::{
    axis_csv, axis_csv_header, axis_csv_row, axis_csv_units, axis_points, AxisError, ParameterAxis,
};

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
                FullStatus::Jamming => 5.0,
                FullStatus::BristleReachesShaker => 6.0,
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
            5.0 => FullStatus::Jamming,
            6.0 => FullStatus::BristleReachesShaker,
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
