//! The worker side of the full-model sweep: one share of the curve's grid, solved pass by
//! pass ([`SweepShare`], one point per [`SweepShare::solve_next`]).
//!
//! A share is in one [`Pass`] at a time; [`SweepShare::solve_next`] solves the next point
//! of that pass and, when the pass has nothing left, moves on (the one place it does:
//! `SweepShare::move_on`), so a pass with no point to solve is passed through at once.
//!
//! | pass | what it solves | what moves it on | what its records are |
//! |------|----------------|------------------|----------------------|
//! | [`Pass::Contact`] | the share's points in order, at the interactive effort, each orbit the guess at the next | its last point solved: to `Retry` if the retry pass was asked for ([`SweepShare::enable_retry_pass`]), else to `Hopping` | each point's first record |
//! | [`Pass::Retry`] | the points the contact pass left not converged, each as the CLI's `point` solves it ([`RetryPass`]), every [`RETRY_STRIDE`]-th first | its last point: to `Hopping` | a record that replaces the not-converged one |
//! | [`Pass::Hopping`] | the hybrid model at the contact pass's contact-lost points ([`HoppingPass`]), every [`HOPPING_STRIDE`]-th first | its last point: to `Done` | a contact-lost point's record again, with its hopping part |
//! | [`Pass::Done`] | nothing | | none ([`SweepShare::solve_next`] gives None) |
//!
//! The orders a share takes: contact only; contact then retry; contact then hopping;
//! contact, retry, hopping. The redo of a worker that trapped in its retry or hopping pass
//! ([`SweepShare::redo`], on a new share of the same points) starts at `Retry` with the
//! retries and the hopping points it left, and has no contact pass. A newer job is not a
//! transition: the worker drops the share between two points and starts a new one.
//!
//! What the worker tells the page from the pass: [`SweepShare::contact_pass_done`] once the
//! contact pass's last record is out (the worker posts its batch at once: the page's curve
//! is complete with it), and [`SweepShare::slow_pass_ahead`] when a retry or hopping point
//! (not interrupted, tens of ms to seconds) follows, so that the page keeps a standby
//! worker for the next curve meanwhile.
//!
//! [`RETRY_STRIDE`]: super::retry::RETRY_STRIDE
//! [`HOPPING_STRIDE`]: crate::explorer::hopping::HOPPING_STRIDE

use super::retry::RetryPass;
use super::{FullCurveError, FullCurveKey, FullPointRecord, FULL_CURVE_POINTS};
use crate::explorer::hopping::HoppingPass;
use crate::report::point::{BotSummary, FullStatus, PointReport};
use crate::report::sweep::{SweepJob, SweepPoint};

/// The pass a [`SweepShare`] is in, with what it holds (the module's table says what each
/// solves and what moves it on).
#[derive(Debug, Clone)]
pub enum Pass {
    /// The share's points in order at the interactive effort (the share's `SweepJob`).
    Contact {
        /// Whether the retry pass follows (else the hopping pass does).
        retry_after: bool,
    },
    /// The points left not converged, solved as the CLI solves them; the hopping pass,
    /// already made from the contact pass's reports, waits behind it.
    Retry {
        /// The retry pass under way.
        retry: RetryPass,
        /// The hopping pass that follows it.
        hopping: HoppingPass,
    },
    /// The hybrid model at the contact-lost points.
    Hopping(HoppingPass),
    /// Every pass is over.
    Done,
}

impl Pass {
    /// The pass's name: `contact`, `retry`, `hopping` or `done`.
    pub fn name(&self) -> &'static str {
        match self {
            Pass::Contact { .. } => "contact",
            Pass::Retry { .. } => "retry",
            Pass::Hopping(_) => "hopping",
            Pass::Done => "done",
        }
    }
}

/// The part of the sweep one worker computes: its own grid indices, in order, each orbit
/// the starting guess at its next point (continuation along its own points), at the same
/// interactive effort and with the same code as the main-thread sweep; then, when asked for
/// ([`SweepShare::with_retry_pass`], as the page's sweep workers do), the retry pass over
/// the points it left not converged ([`RetryPass`]: each solved as the CLI solves it), then
/// the hopping pass over its contact-lost points ([`HoppingPass`]), one point per call as
/// well (the passes: [`Pass`] and the module's table).
#[derive(Debug, Clone)]
pub struct SweepShare {
    curve_id: f64,
    indices: Vec<usize>,
    /// The bot and drive at each of the share's points.
    sites: Vec<SweepPoint>,
    /// The contact pass's sweep: its reports are the contact pass's, in order.
    job: SweepJob,
    /// The pass under way.
    pass: Pass,
}

impl SweepShare {
    /// The share of the curve of `key` at grid `indices` (each an index of
    /// [`FullCurveKey::frequencies`] with [`FULL_CURVE_POINTS`]), at the start of its
    /// contact pass, with no retry pass.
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
            pass: Pass::Contact { retry_after: false },
        })
    }

    /// The same share with the retry pass after the contact pass: each point it leaves not
    /// converged is solved again as the CLI's `point` solves it ([`RetryPass`]; tenths of
    /// a second to seconds a point), its record replacing the not-converged one.
    pub fn with_retry_pass(mut self) -> Self {
        self.enable_retry_pass();
        self
    }

    /// Ask for the retry pass (see [`SweepShare::with_retry_pass`]) on a share in place,
    /// before its contact pass has moved on (later, nothing changes).
    pub fn enable_retry_pass(&mut self) {
        if let Pass::Contact { retry_after } = &mut self.pass {
            *retry_after = true;
        }
    }

    /// Make the share the slow passes that a worker which trapped left undone, given to
    /// its replacement with the same share: the retry pass over the grid indices `retry`
    /// (their contact-pass records arrived not converged, their retry records did not)
    /// and the hopping pass over the contact-lost points whose contact-pass records are
    /// `records` (numbers of [`FullPointRecord`]s one after another, as
    /// [`FullCurve::records_at`](super::FullCurve::records_at) gives them; their hopping
    /// records did not arrive). The share goes to [`Pass::Retry`] with both: no contact
    /// pass. Each point keeps its position in the share, so that a run of consecutive
    /// contact-lost points shares its motions as in the pass it replaces. An index that is
    /// not the share's, or a record of another curve or frequency or not contact-lost, is
    /// an error and changes nothing.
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
        self.pass = Pass::Retry {
            retry: RetryPass::at(&retry_positions, |i| sites.get(i).copied()),
            hopping: HoppingPass::at(lost),
        };
        Ok(())
    }

    /// [`FullCurveKey::id`] of the curve this share belongs to.
    pub fn curve_id(&self) -> f64 {
        self.curve_id
    }

    /// The pass under way.
    pub fn pass(&self) -> &Pass {
        &self.pass
    }

    /// Points of this share not solved yet, of the passes made so far: the contact pass's
    /// while it runs, then those of the retry and hopping passes that it makes from its
    /// reports when the next [`SweepShare::solve_next`] moves on (so 0 between its last
    /// point and that call), or that [`SweepShare::redo`] made.
    pub fn remaining(&self) -> usize {
        match &self.pass {
            Pass::Contact { .. } => self.indices.len() - self.job.reports().len(),
            Pass::Retry { retry, hopping } => retry.remaining() + hopping.remaining(),
            Pass::Hopping(hopping) => hopping.remaining(),
            Pass::Done => 0,
        }
    }

    /// Whether every point of the share's contact pass is solved (the retry and hopping
    /// passes, if any, come next): the records so far complete the share's part of the
    /// curve. True from the start of a share made to [`SweepShare::redo`].
    pub fn contact_pass_done(&self) -> bool {
        match self.pass {
            Pass::Contact { .. } => self.job.reports().len() == self.indices.len(),
            _ => true,
        }
    }

    /// Whether the contact pass is over and some of its points have `status`.
    fn contact_pass_left(&self, status: FullStatus) -> bool {
        self.contact_pass_done() && (self.job.reports().iter()).any(|r| r.full.status == status)
    }

    /// Whether a retry pass follows the finished contact pass or is under way with points
    /// left: it was asked for and some point did not converge.
    pub fn retry_pass_ahead(&self) -> bool {
        match &self.pass {
            Pass::Contact { retry_after } => {
                *retry_after && self.contact_pass_left(FullStatus::NotConverged)
            }
            Pass::Retry { retry, .. } => retry.remaining() > 0,
            Pass::Hopping(_) | Pass::Done => false,
        }
    }

    /// Whether a hopping pass follows the finished contact pass or is under way with points
    /// left: some point lost contact.
    pub fn hopping_pass_ahead(&self) -> bool {
        match &self.pass {
            Pass::Contact { .. } => self.contact_pass_left(FullStatus::ContactLost),
            Pass::Retry { hopping, .. } | Pass::Hopping(hopping) => hopping.remaining() > 0,
            Pass::Done => false,
        }
    }

    /// Whether points that are not interrupted follow the finished contact pass (the
    /// retry pass, tenths of a second to seconds a point, or the hopping pass, a few
    /// to tens of ms a point): the worker says so, and the page keeps a standby worker
    /// for the next curve meanwhile.
    pub fn slow_pass_ahead(&self) -> bool {
        self.retry_pass_ahead() || self.hopping_pass_ahead()
    }

    /// Solve the next point of the pass under way, moving on to the next pass when this
    /// one has nothing left (see the module's table); None once every pass is over.
    pub fn solve_next(&mut self) -> Option<FullPointRecord> {
        loop {
            match &mut self.pass {
                Pass::Contact { .. } => {
                    if self.job.step() {
                        let reports = self.job.reports();
                        let position = reports.len() - 1;
                        return record(self.curve_id, &self.indices, position, reports.last()?);
                    }
                }
                Pass::Retry { retry, .. } => {
                    if let Some((position, report)) = retry.solve_next() {
                        return record(self.curve_id, &self.indices, position, &report);
                    }
                }
                Pass::Hopping(hopping) => {
                    if let Some((position, report)) = hopping.solve_next() {
                        return record(self.curve_id, &self.indices, position, report);
                    }
                }
                Pass::Done => return None,
            }
            self.move_on();
        }
    }

    /// The transitions: the pass after the one under way, which has nothing left. The
    /// contact pass makes the passes after it from its reports (the retry pass if asked
    /// for, then the hopping pass); the retry pass hands over to the hopping pass behind
    /// it; the hopping pass ends the share.
    fn move_on(&mut self) {
        self.pass = match std::mem::replace(&mut self.pass, Pass::Done) {
            Pass::Contact { retry_after } => {
                let (reports, sites) = (self.job.reports(), &self.sites);
                let bot_at = |i: usize| {
                    (sites.get(i).or(sites.first()))
                        .map(|p| p.bot)
                        .unwrap_or_default()
                };
                let hopping = HoppingPass::new(reports, bot_at);
                if retry_after {
                    let retry = RetryPass::new(reports, |i| sites.get(i).copied());
                    Pass::Retry { retry, hopping }
                } else {
                    Pass::Hopping(hopping)
                }
            }
            Pass::Retry { hopping, .. } => Pass::Hopping(hopping),
            Pass::Hopping(_) | Pass::Done => Pass::Done,
        };
    }
}

/// The record of `report`, solved at `position` of a share of curve `curve_id` whose grid
/// indices are `indices`.
fn record(
    curve_id: f64,
    indices: &[usize],
    position: usize,
    report: &PointReport,
) -> Option<FullPointRecord> {
    Some(FullPointRecord::of(
        curve_id,
        *indices.get(position)?,
        report,
    ))
}
