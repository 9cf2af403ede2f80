//! The full model's own inversion frequencies: the zeros of its mean velocity `<w>`(f) at a
//! held amplitude (eta or A), found by a root finder on the full model itself, not read
//! off a sweep's grid (docs/MODEL.md, "Full-model inversion frequencies").
//!
//! 1. A sweep (the page's interactive one, or [`full_inversion`]'s own) gives `<w>` on a
//!    grid; [`sign_changes`] lists the neighbouring grid points in contact where `<w>`
//!    changes sign ([`SignChange::Bracket`]), and the runs of points without an orbit in
//!    contact across which it changes sign ([`SignChange::Gap`]).
//! 2. [`CrossingSearch::refine`] solves both ends of each bracket again at reference
//!    accuracy ([`Effort::REFERENCE`]) and refines it by the Illinois variant of regula
//!    falsi on f -> `<w>`(f), each evaluation an orbit solved from the nearest orbit
//!    already solved, until the bracket is narrower than [`CROSSING_TOLERANCE`] relative.
//!    An evaluation that loses contact or does not converge ends that bracket as
//!    [`Outcome::Interrupted`], never as a crossing.

use crate::error::{ParamError, SolveError};
use crate::model::asymptotic::inversion_frequency;
use crate::model::groups::Groups;
use crate::model::loaded::inversion_frequency_loaded;
use crate::model::params::{Amplitude, BotParams, FREQUENCY};
use crate::orbit::collocation::{periodic_orbit_bounded_with, Effort, PeriodicOrbit, Workspaces};
use crate::report::point::{FullStatus, PointReport};
use crate::report::sweep::SweepJob;
use serde::Serialize;
use std::fmt;

/// Relative width (of f) below which a bracket of a crossing counts as refined: 1e-9, a
/// thousand times below the 1e-6 relative accuracy promised for each crossing, and still
/// well above the level where the reference `<w>` (absolute error about 1e-13) no longer
/// tells the signs apart for eta >= 0.05.
pub const CROSSING_TOLERANCE: f64 = 1e-9;

/// Most orbit evaluations spent on refining one bracket (Illinois converges
/// superlinearly: a grid cell of 0.2 Hz refines to 1e-9 relative in about 8).
pub const MAX_REFINEMENT_EVALUATIONS: usize = 80;

/// Frequencies of [`full_inversion`]'s bracketing sweep: the page's grid
/// (`explorer::FULL_CURVE_POINTS`), so the CLI brackets the crossings the page shows.
pub const BRACKETING_POINTS: usize = 256;

/// Where the sweep says `<w>` changes sign.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum SignChange {
    /// `<w>` has opposite signs (or is zero) at two neighbouring grid points in contact.
    Bracket {
        /// Lower frequency (Hz).
        lo_hz: f64,
        /// Upper frequency (Hz).
        hi_hz: f64,
    },
    /// `<w>` has opposite signs at the grid points in contact on either side of a run of
    /// points without an orbit in contact: the curve may cross zero where the model does
    /// not apply.
    Gap {
        /// Last frequency in contact before the run (Hz).
        from_hz: f64,
        /// First frequency in contact after the run (Hz).
        to_hz: f64,
        /// What the full model gave at the run's first point (`contact_lost` or
        /// `not_converged`).
        status: FullStatus,
    },
}

/// What became of one sign change.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Outcome {
    /// A zero of the full model's `<w>`(f), refined to [`CROSSING_TOLERANCE`].
    Crossing {
        /// The crossing frequency f (Hz).
        f_hz: f64,
        /// Orbits solved to refine it.
        evaluations: usize,
    },
    /// The curve changes sign across frequencies where the full model has no orbit in
    /// contact (a [`SignChange::Gap`] of the sweep, or an evaluation of the refinement
    /// that lost contact or did not converge): no crossing is claimed.
    Interrupted {
        /// Lower end of the interval of the sign change (Hz).
        from_hz: f64,
        /// Upper end (Hz).
        to_hz: f64,
        /// Where the full model failed (Hz).
        at_hz: f64,
        /// How it failed (`contact_lost` or `not_converged`).
        status: FullStatus,
    },
}

/// The status a failed solve reports (as in the CLI's and the page's `status`).
pub fn status_of(error: &SolveError) -> FullStatus {
    match error {
        SolveError::ContactLost { .. } => FullStatus::ContactLost,
        SolveError::ForceBalanceSingular { .. } => FullStatus::ForceBalanceSingular,
        SolveError::Jamming { .. } => FullStatus::Jamming,
        SolveError::Param(_) => FullStatus::Invalid,
        _ => FullStatus::NotConverged,
    }
}

/// The sign changes of a sweep's `<w>`, in frequency order, from its reports (frequency
/// order). A sample with `<w>` = 0 exactly counts as a sign change with its neighbour in
/// contact on the right; runs without contact whose two sides have the same sign, or
/// that reach an end of the sweep, are not sign changes.
pub fn sign_changes<'a>(reports: impl IntoIterator<Item = &'a PointReport>) -> Vec<SignChange> {
    let mut out = Vec::new();
    // The last sample in contact, and the status of the first failure after it.
    let mut last: Option<(f64, f64)> = None;
    let mut failed_since: Option<FullStatus> = None;
    for r in reports {
        match r.full.mean_w {
            Some(w) => {
                if let Some((f0, w0)) = last {
                    let changes = w0 == 0.0 || w0.signum() != w.signum();
                    match failed_since {
                        None if changes => out.push(SignChange::Bracket {
                            lo_hz: f0,
                            hi_hz: r.f_hz,
                        }),
                        Some(status) if changes && w0 != 0.0 => out.push(SignChange::Gap {
                            from_hz: f0,
                            to_hz: r.f_hz,
                            status,
                        }),
                        _ => {}
                    }
                }
                last = Some((r.f_hz, w));
                failed_since = None;
            }
            None => {
                failed_since.get_or_insert(r.full.status);
            }
        }
    }
    out
}

/// Orbits of the full model solved one after the other at reference accuracy, each from
/// the nearest one solved before (by a key: the frequency, or the design parameter).
#[derive(Debug)]
pub(crate) struct OrbitChain {
    workspaces: Workspaces,
    effort: Effort,
    solved: Vec<(f64, PeriodicOrbit)>,
    /// Orbits solved so far (successful or not).
    pub(crate) evaluations: usize,
}

/// Orbits an [`OrbitChain`] keeps as starting guesses (the most recent ones).
const KEPT_ORBITS: usize = 16;

impl OrbitChain {
    /// A chain at `effort`.
    pub(crate) fn new(effort: Effort) -> Self {
        OrbitChain {
            workspaces: Workspaces::new(),
            effort,
            solved: Vec::new(),
            evaluations: 0,
        }
    }

    /// `<w>` of the orbit for `groups`, started from the kept orbit whose key is nearest
    /// `key`.
    pub(crate) fn mean_w(&mut self, key: f64, groups: &Groups) -> Result<f64, SolveError> {
        self.evaluations += 1;
        let guess = self
            .solved
            .iter()
            .min_by(|a, b| (a.0 - key).abs().total_cmp(&(b.0 - key).abs()))
            .map(|(_, o)| o);
        let orbit = periodic_orbit_bounded_with(&mut self.workspaces, groups, guess, self.effort)?;
        let mean_w = orbit.mean_w;
        if self.solved.len() >= KEPT_ORBITS {
            self.solved.remove(0);
        }
        self.solved.push((key, orbit));
        Ok(mean_w)
    }
}

/// Where a root search on a function that may fail stopped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum RootError<E> {
    /// The function failed at this argument.
    Failed(f64, E),
}

/// A root of `h` in the bracket (a, b), h(a) h(b) <= 0, by the Illinois variant of regula
/// falsi: the secant point of the bracket, the value kept at an end that stays twice in a
/// row halved (so both ends move and convergence is superlinear). Ends when the bracket
/// is narrower than `tolerance` (absolute, in the argument), when h is exactly zero or
/// after `max_evaluations` of h; returns the secant point of the last bracket.
pub(crate) fn illinois<E>(
    (mut a, mut ha): (f64, f64),
    (mut b, mut hb): (f64, f64),
    tolerance: f64,
    max_evaluations: usize,
    mut h: impl FnMut(f64) -> Result<f64, E>,
) -> Result<f64, RootError<E>> {
    if ha == 0.0 {
        return Ok(a);
    }
    if hb == 0.0 {
        return Ok(b);
    }
    let secant = |a: f64, ha: f64, b: f64, hb: f64| {
        let c = b - hb * (b - a) / (hb - ha);
        let (lo, hi) = (a.min(b), a.max(b));
        if c > lo && c < hi {
            c
        } else {
            0.5 * (a + b)
        }
    };
    for _ in 0..max_evaluations {
        if (b - a).abs() <= tolerance {
            break;
        }
        let c = secant(a, ha, b, hb);
        let hc = h(c).map_err(|e| RootError::Failed(c, e))?;
        if hc == 0.0 {
            return Ok(c);
        }
        if hc.signum() != hb.signum() {
            (a, ha) = (b, hb);
        } else {
            ha *= 0.5;
        }
        (b, hb) = (c, hc);
    }
    Ok(secant(a, ha, b, hb))
}

/// Refines the sign changes of one bot at one held amplitude, solving orbits at reference
/// accuracy.
#[derive(Debug)]
pub struct CrossingSearch {
    bot: BotParams,
    amplitude: Amplitude,
    chain: OrbitChain,
}

impl CrossingSearch {
    /// A search for `bot` (validated here) with `amplitude` held fixed.
    pub fn new(bot: &BotParams, amplitude: Amplitude) -> Result<Self, ParamError> {
        bot.validate()?;
        amplitude.validate()?;
        Ok(CrossingSearch {
            bot: *bot,
            amplitude,
            chain: OrbitChain::new(Effort::REFERENCE),
        })
    }

    /// Orbits solved so far.
    pub fn evaluations(&self) -> usize {
        self.chain.evaluations
    }

    /// `<w>` of the full model at `f_hz` (normalised), at reference accuracy.
    pub fn mean_w_at(&mut self, f_hz: f64) -> Result<f64, SolveError> {
        let eta = self.amplitude.eta_at(f_hz, self.bot.gravity)?;
        self.chain.mean_w(f_hz, &Groups::new(&self.bot, f_hz, eta))
    }

    /// Refine one sign change: a [`SignChange::Bracket`] becomes a crossing (or an
    /// interruption where an orbit of the refinement fails), a [`SignChange::Gap`] stays
    /// an interruption; `None` when the reference-accuracy `<w>` at the bracket's ends
    /// has the same sign (the sweep's sign change was within its own error).
    pub fn refine(&mut self, change: &SignChange) -> Option<Outcome> {
        let (lo, hi) = match *change {
            SignChange::Bracket { lo_hz, hi_hz } => (lo_hz, hi_hz),
            SignChange::Gap {
                from_hz,
                to_hz,
                status,
            } => {
                return Some(Outcome::Interrupted {
                    from_hz,
                    to_hz,
                    at_hz: from_hz,
                    status,
                })
            }
        };
        let start = self.evaluations();
        let interrupted = |at_hz: f64, e: &SolveError| Outcome::Interrupted {
            from_hz: lo,
            to_hz: hi,
            at_hz,
            status: status_of(e),
        };
        let w_lo = match self.mean_w_at(lo) {
            Ok(w) => w,
            Err(e) => return Some(interrupted(lo, &e)),
        };
        let w_hi = match self.mean_w_at(hi) {
            Ok(w) => w,
            Err(e) => return Some(interrupted(hi, &e)),
        };
        if w_lo != 0.0 && w_hi != 0.0 && w_lo.signum() == w_hi.signum() {
            return None;
        }
        let tolerance = CROSSING_TOLERANCE * hi;
        let root = illinois(
            (lo, w_lo),
            (hi, w_hi),
            tolerance,
            MAX_REFINEMENT_EVALUATIONS,
            |f| self.mean_w_at(f),
        );
        Some(match root {
            Ok(f_hz) => Outcome::Crossing {
                f_hz,
                evaluations: self.evaluations() - start,
            },
            Err(RootError::Failed(at, e)) => interrupted(at, &e),
        })
    }

    /// The crossing nearest `f_guess_hz` (Hz), for a bot whose sweep is not known: `<w>`
    /// is evaluated at f_guess (1 ± 0.001·2^i), i = 0, 1, ..., 13 (within the frequency
    /// range and the held amplitude's eta range; each side ends at its first failed
    /// orbit) until two neighbouring points have opposite signs, and the sign change
    /// nearest f_guess is refined. f_guess itself is not a bracket end, so a guess that is
    /// the root (where the sign of `<w>` is rounding noise) still brackets it. `None` when
    /// no sign change is found or the refinement is interrupted.
    pub fn crossing_near(&mut self, f_guess_hz: f64) -> Option<f64> {
        let f0 = f_guess_hz.clamp(FREQUENCY.min, FREQUENCY.max);
        let mut points: Vec<(f64, f64)> = Vec::new();
        let mut alive = [true, true];
        for i in 0..14 {
            let d = 1e-3 * 2f64.powi(i);
            for (side, f) in [(0, f0 * (1.0 + d)), (1, f0 / (1.0 + d))] {
                if !alive[side] || FREQUENCY.check(f).is_err() {
                    alive[side] = false;
                    continue;
                }
                match self.mean_w_at(f) {
                    Ok(w) => points.push((f, w)),
                    Err(_) => alive[side] = false,
                }
            }
            points.sort_by(|a, b| a.0.total_cmp(&b.0));
            let nearest = points
                .windows(2)
                .filter(|p| p[0].1 == 0.0 || p[0].1.signum() != p[1].1.signum())
                .min_by(|a, b| {
                    let mid = |p: &[(f64, f64)]| (0.5 * (p[0].0 + p[1].0) - f0).abs();
                    mid(a).total_cmp(&mid(b))
                })
                .map(|p| (p[0].0, p[1].0));
            if let Some((lo_hz, hi_hz)) = nearest {
                return match self.refine(&SignChange::Bracket { lo_hz, hi_hz })? {
                    Outcome::Crossing { f_hz, .. } => Some(f_hz),
                    Outcome::Interrupted { .. } => None,
                };
            }
            if alive == [false, false] {
                break;
            }
        }
        None
    }

    /// Refine every sign change in order (see [`CrossingSearch::refine`]).
    pub fn refine_all(&mut self, changes: &[SignChange]) -> Vec<Outcome> {
        changes.iter().filter_map(|c| self.refine(c)).collect()
    }
}

/// The full model's inversion frequencies at one held amplitude, with the two closed
/// forms beside them (the CLI's `inversion` JSON).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InversionReport {
    /// Every crossing found, in frequency order (Hz).
    pub crossings_hz: Vec<f64>,
    /// The first crossing (Hz), or null when there is none in the range.
    pub first_crossing_hz: Option<f64>,
    /// The paper's inversion frequency f_inv (Hz), an eta -> 0, eps -> 0 limit.
    pub f_inv_hz: f64,
    /// The loaded linearisation's f_inv,loaded (Hz), an eta -> 0 limit.
    pub f_inv_loaded_hz: f64,
    /// Every outcome in frequency order, interruptions included.
    pub outcomes: Vec<Outcome>,
    /// The frequency range searched (Hz).
    pub f_min_hz: f64,
    /// Upper end of the range searched (Hz).
    pub f_max_hz: f64,
    /// Orbits solved to refine the crossings (after the bracketing sweep).
    pub evaluations: usize,
}

impl InversionReport {
    /// The report of `outcomes` for `bot` over f_min to f_max (Hz).
    pub fn new(
        bot: &BotParams,
        outcomes: Vec<Outcome>,
        (f_min_hz, f_max_hz): (f64, f64),
        evaluations: usize,
    ) -> Result<Self, ParamError> {
        let crossings_hz: Vec<f64> = outcomes
            .iter()
            .filter_map(|o| match o {
                Outcome::Crossing { f_hz, .. } => Some(*f_hz),
                Outcome::Interrupted { .. } => None,
            })
            .collect();
        Ok(InversionReport {
            first_crossing_hz: crossings_hz.first().copied(),
            crossings_hz,
            f_inv_hz: inversion_frequency(bot),
            f_inv_loaded_hz: inversion_frequency_loaded(bot)?,
            outcomes,
            f_min_hz,
            f_max_hz,
            evaluations,
        })
    }
}

/// The full model's crossings at `frequencies` (a sweep's grid, increasing) for `bot` with
/// `amplitude` held: an interactive sweep ([`SweepJob::interactive`], as the page's)
/// brackets them, [`CrossingSearch`] refines them. Errors only for invalid input.
pub fn full_inversion(
    bot: &BotParams,
    amplitude: Amplitude,
    frequencies: Vec<f64>,
) -> Result<InversionReport, ParamError> {
    let range = (
        frequencies.first().copied().unwrap_or(f64::NAN),
        frequencies.last().copied().unwrap_or(f64::NAN),
    );
    let mut job = SweepJob::new(bot, amplitude, frequencies)?.interactive();
    while job.step() {}
    let changes = sign_changes(job.reports());
    let mut search = CrossingSearch::new(bot, amplitude)?;
    let outcomes = search.refine_all(&changes);
    InversionReport::new(bot, outcomes, range, search.evaluations())
}

/// The `n` frequencies of [`full_inversion`]'s grid over f_min to f_max (Hz) at which
/// `amplitude` gives an eta in range (a held A raises eta as f²): the page's grid.
pub fn bracketing_grid(
    bot: &BotParams,
    amplitude: Amplitude,
    (f_min_hz, f_max_hz): (f64, f64),
    n: usize,
) -> Vec<f64> {
    let n = n.max(2);
    (0..n)
        .map(|i| f_min_hz + (f_max_hz - f_min_hz) * i as f64 / (n - 1) as f64)
        .filter(|&f| amplitude.eta_at(f, bot.gravity).is_ok())
        .collect()
}

/// The read-out's sentence on the full model's crossings over f_min to f_max (Hz): the
/// crossings, or that there is none, and where the curve changes sign where the model
/// loses contact or did not converge.
pub fn crossings_sentence(outcomes: &[Outcome], (f_min_hz, f_max_hz): (f64, f64)) -> String {
    let hz = |f: f64| format!("{f:.3} Hz");
    let crossings: Vec<String> = outcomes
        .iter()
        .filter_map(|o| match o {
            Outcome::Crossing { f_hz, .. } => Some(hz(*f_hz)),
            Outcome::Interrupted { .. } => None,
        })
        .collect();
    let mut text = match crossings.len() {
        0 => {
            format!("the full model's <w> does not cross zero between {f_min_hz} and {f_max_hz} Hz")
        }
        1 => crossings[0].clone(),
        _ => format!("{} (first of {})", crossings[0], crossings.join(", ")),
    };
    for o in outcomes {
        if let Outcome::Interrupted {
            from_hz,
            to_hz,
            status,
            ..
        } = o
        {
            let why = match status {
                FullStatus::ContactLost => "loses contact",
                FullStatus::ForceBalanceSingular => "reaches a singular force balance",
                FullStatus::Jamming => "jams (the bristles wedge against the shaker)",
                FullStatus::BristleReachesShaker => "has the body reach the shaker",
                _ => "did not converge",
            };
            text.push_str(&format!(
                "; between {} and {} the curve changes sign where the full model {why}",
                hz(*from_hz),
                hz(*to_hz)
            ));
        }
    }
    text
}

impl fmt::Display for Outcome {
    /// "crossing at 14.530 Hz" or "interrupted between .. and .. Hz (contact_lost at .. Hz)".
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Outcome::Crossing { f_hz, .. } => write!(f, "crossing at {f_hz} Hz"),
            Outcome::Interrupted {
                from_hz,
                to_hz,
                at_hz,
                status,
            } => write!(
                f,
                "sign change between {from_hz} and {to_hz} Hz interrupted ({status} at {at_hz} Hz)"
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn illinois_finds_a_simple_root_to_the_tolerance() {
        let h = |x: f64| Ok::<f64, ()>(x * x - 2.0);
        let root = illinois((1.0, -1.0), (2.0, 2.0), 1e-12, 100, h).unwrap_or(f64::NAN);
        assert!((root - 2f64.sqrt()).abs() < 1e-11, "{root}");
    }

    #[test]
    fn illinois_reports_where_the_function_failed() {
        let h = |x: f64| if x > 1.2 { Err("no") } else { Ok(x - 1.5) };
        let got = illinois((1.0, -0.5), (2.0, 0.5), 1e-12, 100, h);
        assert!(matches!(got, Err(RootError::Failed(x, "no")) if x > 1.2));
    }
}
