//! The sweep workers' retry pass: the points that the interactive contact pass left not
//! converged, each solved again as the CLI's `point` solves it (docs/MODEL.md, "The
//! page's retry pass").
//!
//! The contact pass solves every point at the interactive effort (at most 64 harmonics,
//! no shooting fallback), so that the chart is complete within about a second; where that
//! does not converge, the share then solves the point at the reference effort from no
//! guess ([`evaluate_point`]) and completes it with the CLI's fallbacks
//! ([`complete_regime`]: shooting continued in eta, the hybrid model where contact is
//! lost), exactly the CLI's code path, so that the page's curve ends with the CLI's status
//! and number at that frequency. Such a point costs from about 0.1 s to a few seconds and
//! is not interrupted; the pass takes every [`RETRY_STRIDE`]-th of them first, then the
//! rest, so that a wide gap fills in evenly.

use crate::explorer::hopping::{coarse_first, name_missing_motion};
use crate::report::hopping::complete_regime;
use crate::report::point::{evaluate_point, FullStatus, PointReport};
use crate::report::sweep::SweepPoint;

/// The retry pass takes every this-many-th not-converged point of a share first, then the
/// rest.
pub const RETRY_STRIDE: usize = 4;

/// The retry pass of one share: its not-converged points (positions in the share, in
/// order, with their bot and drive), solved every [`RETRY_STRIDE`]-th first, then the rest.
#[derive(Debug, Clone)]
pub struct RetryPass {
    /// (position in the share, the point's bot and drive) of each not-converged point.
    points: Vec<(usize, SweepPoint)>,
    /// The order of solving: indices into `points`.
    order: Vec<usize>,
    /// How many of `order` are done.
    next: usize,
}

impl RetryPass {
    /// The pass over the not-converged points among `reports` (a share's reports of its
    /// contact pass, in order), the bot and drive of position i being `site_at(i)`.
    pub fn new(reports: &[PointReport], site_at: impl Fn(usize) -> Option<SweepPoint>) -> Self {
        let points: Vec<(usize, SweepPoint)> = reports
            .iter()
            .enumerate()
            .filter(|(_, r)| r.full.status == FullStatus::NotConverged)
            .filter_map(|(i, _)| site_at(i).map(|p| (i, p)))
            .collect();
        RetryPass {
            order: coarse_first(points.len(), RETRY_STRIDE),
            points,
            next: 0,
        }
    }

    /// The pass over the share's points at `positions` (in order): the retries that a
    /// worker which trapped left undone, given to its replacement with the same share
    /// ([`super::SweepShare::redo`]); the bot and drive of position i being `site_at(i)`.
    pub fn at(positions: &[usize], site_at: impl Fn(usize) -> Option<SweepPoint>) -> Self {
        let points: Vec<(usize, SweepPoint)> = positions
            .iter()
            .filter_map(|&i| site_at(i).map(|p| (i, p)))
            .collect();
        RetryPass {
            order: coarse_first(points.len(), RETRY_STRIDE),
            points,
            next: 0,
        }
    }

    /// Points of the pass not solved yet.
    pub fn remaining(&self) -> usize {
        self.order.len() - self.next
    }

    /// Solve the next point: its position in the share and its report as the CLI's
    /// `point` makes it ([`retried_point`]); None once all are done (a point without a
    /// valid bot or drive, which a share's validation excludes, is passed over).
    pub fn solve_next(&mut self) -> Option<(usize, PointReport)> {
        loop {
            let k = *self.order.get(self.next)?;
            self.next += 1;
            let Some((position, point)) = self.points.get(k) else {
                continue;
            };
            if let Some(report) = retried_point(point) {
                return Some((*position, report));
            }
        }
    }
}

/// The report of `point` as the CLI's `point` makes it: the full model at the reference
/// effort from no guess, then, where that leaves it open, [`complete_regime`]'s fallbacks
/// from no previous motion (the orbit by shooting continued in eta where collocation
/// does not converge, the hybrid model's regime where contact is lost). None only for a
/// point without a valid bot or drive (a share's points are validated before).
pub fn retried_point(point: &SweepPoint) -> Option<PointReport> {
    let (mut report, _) = evaluate_point(&point.bot, &point.drive, None).ok()?;
    complete_regime(&mut report, &point.bot, None);
    name_missing_motion(&mut report);
    Some(report)
}
