//! The page side of the full-model sweep: the curve of one [`FullCurveKey`], one point per
//! grid value ([`FullCurve`]), filled in any order from the shares' records
//! ([`FullCurve::push`]) or on the spot in grid order ([`FullCurve::advance`]).
//!
//! Each grid point is in one [`PointState`]; a record that arrives is, for its point, one
//! of the [`Arrival`]s ([`FullCurve::arrival`] says which; [`FullCurve::push`] applies it):
//!
//! | point | a record of it is | and the point becomes |
//! |-------|-------------------|-----------------------|
//! | `Missing` | [`Arrival::New`] | `AwaitingRetry` if not converged, else `Solved` |
//! | `AwaitingRetry` | [`Arrival::Retry`], whatever its status | `Retried`, the record's report replacing the first |
//! | `Solved`, `Retried` | [`Arrival::Hopping`] if it has a hopping part and the point is contact-lost | the same, with the record's hybrid-model part |
//! | `Solved`, `Retried` | [`Arrival::Repeat`] otherwise | unchanged |
//!
//! A share sends each point's contact-pass record once, and only its retry pass sends a
//! not-converged point again, so that the one record after a not-converged one is its
//! retry ([`super::share`]). The main thread's [`FullCurve::advance`] fills a `Missing`
//! point as a first record does. What the page's pool reads from the states: the points
//! still awaiting their retry ([`FullCurve::retry_waiting`]) and the contact-lost points
//! without a hopping part ([`FullCurve::hopping_waiting`]), which a trapped worker's
//! replacement redoes; and the curve's [`FullCurve::revision`], which changes once, when no
//! point awaits its retry any more.

use super::FULL_CURVE_POINTS;
use super::{unit_factor, AxisGap, FullCurveError, FullCurveKey, FullPointRecord};
use crate::draw::hopping::HoppingSample;
use crate::draw::FullSample;
use crate::error::ParamError;
use crate::explorer::hopping::HoppingOutcome;
use crate::jobs::vary::VariedParameter;
use crate::model::params::{BotParams, Drive};
use crate::report::point::{BotSummary, FullStatus, PointReport};
use crate::report::sweep::{SweepJob, SweepPoint};
use crate::report::Units;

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
    /// Each grid point, with its report once one arrived.
    points: Vec<PointState>,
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
            points: vec![PointState::Missing; frequencies.len()],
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
            points: vec![PointState::Missing; grid.len()],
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
            if matches!(self.points[index], PointState::Missing) {
                self.points[index] = PointState::first(report.clone());
                self.filled += 1;
            }
        }
        !self.is_complete()
    }

    /// What `record` is for its point as the curve stands (the module's table); None for
    /// an index outside the grid.
    pub fn arrival(&self, record: &FullPointRecord) -> Option<Arrival> {
        Some(match self.points.get(record.index)? {
            PointState::Missing => Arrival::New,
            PointState::AwaitingRetry(_) => Arrival::Retry,
            PointState::Solved(known) | PointState::Retried(known)
                if record.hopping.is_some() && known.full.status == record.status =>
            {
                Arrival::Hopping
            }
            PointState::Solved(_) | PointState::Retried(_) => Arrival::Repeat,
        })
    }

    /// Record points solved elsewhere: `numbers` is a run of [`FullPointRecord`]s (as
    /// [`FullPointRecord::to_numbers`]). Either every record is taken or, on the first
    /// bad one, none is; each is then taken in turn as the [`Arrival`] it is for its point
    /// ([`FullCurve::arrival`]). Returns how many were new.
    pub fn push(&mut self, numbers: &[f64]) -> Result<usize, FullCurveError> {
        if numbers.len() % FullPointRecord::LEN != 0 {
            return Err(FullCurveError::RecordLength { len: numbers.len() });
        }
        let mut reports = Vec::with_capacity(numbers.len() / FullPointRecord::LEN);
        for chunk in numbers.chunks_exact(FullPointRecord::LEN) {
            let mut n = [0.0; FullPointRecord::LEN];
            n.copy_from_slice(chunk);
            let record = FullPointRecord::from_numbers(&n)?;
            let report = self.report_of(&record)?;
            reports.push((record, report));
        }
        let mut new = 0;
        for (record, report) in reports {
            let Some(arrival) = self.arrival(&record) else {
                continue;
            };
            let point = &mut self.points[record.index];
            match arrival {
                Arrival::New => {
                    *point = PointState::first(report);
                    self.filled += 1;
                    new += 1;
                }
                Arrival::Retry => {
                    if let PointState::AwaitingRetry(known) = point {
                        let same_w = known.full.mean_w.map(f64::to_bits)
                            == report.full.mean_w.map(f64::to_bits);
                        if known.full.status != report.full.status || !same_w {
                            self.retry_changes += 1;
                        }
                    }
                    *point = PointState::Retried(report);
                }
                Arrival::Hopping => {
                    if let PointState::Solved(known) | PointState::Retried(known) = point {
                        known.full.hybrid = report.full.hybrid;
                    }
                }
                Arrival::Repeat => {}
            }
        }
        Ok(new)
    }

    /// (points retried, points to retry: those that arrived not converged, points not
    /// converged now) of the curve so far: the workers' retry pass solves each point the
    /// contact pass left not converged again, as the CLI does ([`RetryPass`](super::retry::RetryPass)).
    pub fn retry_progress(&self) -> (usize, usize, usize) {
        let not_converged = (self.reports())
            .filter(|r| r.full.status == FullStatus::NotConverged)
            .count();
        let (done, total) = self.points.iter().fold((0, 0), |(done, total), p| match p {
            PointState::Missing | PointState::Solved(_) => (done, total),
            PointState::AwaitingRetry(_) => (done, total + 1),
            PointState::Retried(_) => (done + 1, total + 1),
        });
        (done, total, not_converged)
    }

    /// Grid indices of the points whose retry record has not arrived yet (they arrived
    /// not converged), in order.
    pub fn retry_waiting(&self) -> Vec<usize> {
        (0..self.points.len())
            .filter(|&i| matches!(self.points[i], PointState::AwaitingRetry(_)))
            .collect()
    }

    /// The curve's revision for what is derived from it once complete (the full model's
    /// crossings, the branches): 0 until the workers' retry pass is over (every point that
    /// arrived not converged retried), then the number of retried points whose status or
    /// `<w>` the retry changed. So what was found from the curve as the contact pass left
    /// it is found again once, when the retry pass ends, and only if it changed something.
    pub fn revision(&self) -> usize {
        if (self.points.iter()).any(|p| matches!(p, PointState::AwaitingRetry(_))) {
            0
        } else {
            self.retry_changes
        }
    }

    /// Grid indices of the contact-lost points whose hopping record has not arrived: a
    /// sweep worker that trapped in its hopping pass leaves them to its replacement.
    pub fn hopping_waiting(&self) -> Vec<usize> {
        (self.points.iter().enumerate())
            .filter_map(|(i, p)| p.report().map(|r| (i, r)))
            .filter(|(_, r)| r.full.status == FullStatus::ContactLost)
            .filter(|(_, r)| HoppingOutcome::of_report(&r.full.hybrid).is_none())
            .map(|(i, _)| i)
            .collect()
    }

    /// The records (numbers, one after another) of the solved points among grid
    /// `indices`, in the order given; an index not solved or out of the grid is left out.
    pub fn records_at(&self, indices: &[usize]) -> Vec<f64> {
        (indices.iter())
            .filter_map(|&i| self.points.get(i)?.report().map(|r| (i, r)))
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
            .filter(|&i| matches!(self.points[i], PointState::Missing))
            .collect()
    }

    /// The reports solved so far, in frequency order.
    pub fn reports(&self) -> impl Iterator<Item = &PointReport> {
        self.points.iter().filter_map(PointState::report)
    }

    /// The solved samples in frequency order, in `units`.
    pub fn samples(&self, units: Units) -> Vec<(f64, FullSample)> {
        if self.key.along.is_some() {
            return self.axis_samples(units);
        }
        self.reports()
            .map(|r| {
                let sample = sample_of(
                    r,
                    crate::explorer::Session::unit_factor(&self.key.bot, r.f_hz, units),
                );
                (r.f_hz, sample)
            })
            .collect()
    }

    /// As [`FullCurve::samples`], with the points still awaiting their retry record as
    /// [`FullSample::Pending`] (the chart while the workers' retry pass runs).
    pub fn progressive_samples(&self, units: Units) -> Vec<(f64, FullSample)> {
        let pending = self.points.iter().filter_map(|p| match p {
            PointState::Missing => None,
            PointState::AwaitingRetry(_) => Some(true),
            _ => Some(false),
        });
        self.samples(units)
            .into_iter()
            .zip(pending)
            .map(|((x, s), pending)| (x, if pending { FullSample::Pending } else { s }))
            .collect()
    }

    /// Against another parameter: (value, sample) of each solved point, in `units` (mm/s
    /// scaled by each point's own bot).
    fn axis_samples(&self, units: Units) -> Vec<(f64, FullSample)> {
        self.points
            .iter()
            .zip(&self.sites)
            .filter_map(|(r, (p, _))| {
                let r = r.report()?;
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
                let r = r.report()?;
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
            .filter_map(|(r, v)| r.report().map(|r| (v, r)))
            .collect()
    }
}

/// Where a grid point of a [`FullCurve`] stands (the module's table).
#[derive(Debug, Clone, PartialEq)]
pub enum PointState {
    /// No record of it yet.
    Missing,
    /// Solved, and not to be retried: by a share's contact pass or the main thread, in
    /// contact, contact lost or with the force balance singular.
    Solved(PointReport),
    /// Solved not converged; the retry pass's record of it has not arrived.
    AwaitingRetry(PointReport),
    /// Solved not converged, then replaced by its retry record.
    Retried(PointReport),
}

impl PointState {
    /// The state of a point whose first report is `report`.
    fn first(report: PointReport) -> Self {
        match report.full.status {
            FullStatus::NotConverged => PointState::AwaitingRetry(report),
            _ => PointState::Solved(report),
        }
    }

    /// The point's report, once one arrived.
    pub fn report(&self) -> Option<&PointReport> {
        match self {
            PointState::Missing => None,
            PointState::Solved(r) | PointState::AwaitingRetry(r) | PointState::Retried(r) => {
                Some(r)
            }
        }
    }
}

/// What a record that arrives is for its point of a [`FullCurve`] (the module's table):
/// each case is taken by [`FullCurve::push`] as said here.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Arrival {
    /// The point's first record (as a rule, a share's contact pass): the point is taken
    /// as the record says, and is new.
    New,
    /// The record after a not-converged one: the retry pass's, which replaces it whatever
    /// its status (counted in [`FullCurve::revision`] when it changes the status or `<w>`).
    Retry,
    /// The hopping pass's record of a contact-lost point: the point takes its hybrid-model
    /// part (the regime and its `<w>`, or why there is no motion), the rest unchanged.
    Hopping,
    /// Any other record of a point already known (sent again, or of a point the main
    /// thread solved first): the point is kept as it is.
    Repeat,
}

/// What the chart shows of report `r`, scaled by `unit` (mm/s or 1 per normalised w).
fn sample_of(r: &PointReport, unit: f64) -> FullSample {
    match (r.full.status, r.full.mean_w) {
        (FullStatus::Ok, Some(w)) => FullSample::Value(w * unit),
        (FullStatus::ContactLost, _) => FullSample::ContactLost,
        (FullStatus::ForceBalanceSingular | FullStatus::Jamming, _) => {
            FullSample::ForceBalanceSingular
        }
        _ => FullSample::Failed,
    }
}
