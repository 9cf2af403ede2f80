//! Refinement in the number of harmonics: Newton on a growing ladder of grids until the spectrum has decayed.

use super::newton::{newton_with, Converged, NewtonFailure};
use super::workspace::{Unknowns, Workspaces};
use crate::error::{JammingPoint, SolveError};
use crate::model::groups::Groups;
use crate::model::rhs::Model;
use crate::numerics::fourier::Series;
use crate::orbit::effort::Effort;

/// Harmonic amplitudes below this (absolute; theta and w are O(1) at most) are rounding
/// noise. Without this floor a tiny or zero eta, whose oscillation is itself at rounding
/// level, would never look converged.
const ROUNDING_FLOOR: f64 = 1e-14;

/// Relative size of the top third of the spectrum of dtheta and w: the largest harmonic
/// amplitude among the top third, over the largest oscillation amplitude, the worse of the
/// two fields (fields whose tail is below [`ROUNDING_FLOOR`] count as 0).
pub(crate) fn spectral_tail(x: &Unknowns) -> f64 {
    let series = [Series::from_samples(&x.dtheta), Series::from_samples(&x.w)];
    let k = series[0].degree();
    truncated_tail(&series, k)
}

/// [`spectral_tail`] of the fields' series cut to `k` harmonics (k at most their degree):
/// the top third of harmonics 1 to k, over the whole oscillation.
fn truncated_tail(series: &[Series; 2], k: usize) -> f64 {
    let mut worst = 0.0_f64;
    for s in series {
        let tail = s.band_amplitude(2 * k / 3 + 1, k);
        if tail > ROUNDING_FLOOR {
            worst = worst.max(tail / s.oscillation_amplitude().max(ROUNDING_FLOOR));
        }
    }
    worst
}

/// An orbit at a neighbouring frequency, resampled to fewer harmonics, still meets the
/// tail tolerance with this much to spare before a sweep starts its next point there: the
/// next orbit's spectrum is nearly the same, and a start that then fails the tail test
/// costs a Newton solve on the next rung too.
const START_TAIL_MARGIN: f64 = 0.1;

/// Harmonics to start the next point of a sweep at, from the neighbouring orbit `x` (whose
/// spectral tail is `own_tail`): its own K, or the lowest rung of the ladder below it (from [`super::INITIAL_HARMONICS`])
/// where its spectrum cut there meets the effort's tail with [`START_TAIL_MARGIN`] to
/// spare, when the sweep has moved to where fewer harmonics do (past a resonance).
pub(super) fn start_harmonics(x: &Unknowns, own_tail: f64, effort: Effort) -> usize {
    let own = (x.len() / 2).min(effort.max_harmonics);
    // The spectrum decays: where the top third of its own K is not well below the
    // tolerance, the top third of a lower rung (larger harmonics) is not either.
    if own <= super::INITIAL_HARMONICS || own_tail > START_TAIL_MARGIN * effort.tail {
        return own;
    }
    let series = [Series::from_samples(&x.dtheta), Series::from_samples(&x.w)];
    let mut k = super::INITIAL_HARMONICS;
    while k < own {
        if truncated_tail(&series, k) <= START_TAIL_MARGIN * effort.tail {
            return k;
        }
        k = next_harmonics(k, effort.max_harmonics);
    }
    own
}

/// The next number of harmonics to try after `k`: about 1.5 times more (a multiple of 4,
/// at least 4 more), since the cost of a level grows as K³ and the spectrum usually needs
/// only a little more; never more than `max` when `k < max`.
pub(crate) fn next_harmonics(k: usize, max: usize) -> usize {
    let ladder = (k.div_ceil(2) * 3).next_multiple_of(4).max(k + 4);
    ladder.min(max).max(k + 1)
}

/// Smallest n over the grid of the unknowns `x` (a cheap contact indicator).
pub(super) fn grid_n_min(
    workspaces: &mut Workspaces,
    g: &Groups,
    theta_e: f64,
    x: &Unknowns,
) -> f64 {
    force_balance(workspaces, g, theta_e, x).n_min
}

/// The bristle-tip force balance over the grid of an orbit (see [`force_balance`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct ForceBalance {
    /// The least of (S - xi u C) / S: the denominator of n = theta / (S - xi u C) relative
    /// to its value without slip (1 at rest, 0 at the singular set, where n is unbounded).
    pub(super) margin: f64,
    /// Smallest n on the grid.
    pub(super) n_min: f64,
    /// Largest n on the grid.
    pub(super) n_max: f64,
    /// With the friction limit, the jamming condition where the margin is least, when it
    /// holds there ([`Model::jamming_point`]).
    pub(super) jamming: Option<JammingPoint>,
    /// Whether the friction limit is set: then the margin can fall to 0 only where the
    /// jamming condition holds (elsewhere it stays above 1 - mu_s / tan(alpha + phi)).
    pub(super) limited: bool,
}

impl ForceBalance {
    /// Whether the margin can reach 0 where it is least: always for the paper's law, only
    /// where the jamming condition holds there with the friction limit.
    pub(super) fn can_be_singular(&self) -> bool {
        !self.limited || self.jamming.is_some()
    }
}

/// The force balance of the unknowns `x` on their grid (NaN entries where n cannot be
/// evaluated).
pub(super) fn force_balance(
    workspaces: &mut Workspaces,
    g: &Groups,
    theta_e: f64,
    x: &Unknowns,
) -> ForceBalance {
    let m = Model::new(g);
    let mut p = vec![0.0; x.len()];
    workspaces.get(x.len()).derivative(x, &mut p);
    let mut balance = ForceBalance {
        margin: f64::INFINITY,
        n_min: f64::INFINITY,
        n_max: f64::NEG_INFINITY,
        jamming: None,
        limited: m.friction_limit.is_some(),
    };
    let mut least = None;
    for ((dtheta, p), w) in x.dtheta.iter().zip(&p).zip(&x.w) {
        let l = m.local(theta_e + dtheta, *p, *w);
        if l.den / l.s < balance.margin {
            balance.margin = l.den / l.s;
            least = Some((theta_e + dtheta, *p, *w));
        }
        balance.n_min = balance.n_min.min(l.n);
        balance.n_max = balance.n_max.max(l.n);
    }
    balance.jamming = least.and_then(|(theta, p, w)| m.jamming_point(theta, p, w));
    balance
}

/// Below this grid minimum of n an under-resolved orbit has certainly lost contact, whatever
/// its resolution error: refining it further (costly, as the orbit sharpens past contact
/// loss) is not needed to know that the model no longer applies.
const CLEARLY_LOST: f64 = -0.02;

/// A converged orbit on its final grid.
pub(super) struct Refined {
    /// The unknowns on the grid whose spectrum has decayed.
    pub(super) x: Unknowns,
    /// Max-norm of the collocation residual there.
    pub(super) residual: f64,
    /// Its spectral tail (at most the effort's).
    pub(super) tail: f64,
}

/// Solve at fixed eta from `x`, refining harmonics until the spectral tail is below the
/// effort's; `iterations` accumulates the Newton iterations spent (also on failure).
/// Ends early with [`SolveError::HarmonicsExhausted`] where the tail forecast at the
/// effort's most harmonics cannot pass ([`needs_more_harmonics`]), and with
/// [`SolveError::WorkBudgetExhausted`] where the budget of LU work is spent (between
/// levels, or within a level's Newton solve past [`OVERSHOOT_WORK`]).
pub(super) fn solve_refined(
    workspaces: &mut Workspaces,
    g: &Groups,
    theta_e: f64,
    mut x: Unknowns,
    iterations: &mut usize,
    effort: Effort,
) -> Result<Refined, SolveError> {
    let m = Model::new(g);
    // The previous level's harmonics and spectral tail (for the forecast).
    let mut previous: Option<(usize, f64)> = None;
    loop {
        let n = x.len();
        let k = n / 2;
        if workspaces.solve_work() > effort.max_work {
            return Err(SolveError::WorkBudgetExhausted {
                work: workspaces.solve_work(),
                max_work: effort.max_work,
                eta_reached: 0.0,
                harmonics: k,
                iterations: *iterations,
            });
        }
        let c = newton_within_budget(workspaces, &m, theta_e, x, iterations, effort)?;
        *iterations += c.iterations;
        let tail = spectral_tail(&c.x);
        if tail <= effort.tail {
            return Ok(Refined {
                x: c.x,
                residual: c.residual,
                tail,
            });
        }
        if grid_n_min(workspaces, g, theta_e, &c.x) < CLEARLY_LOST {
            return Err(SolveError::ContactLost {
                n_min: None,
                eta_reached: g.eta,
                singular_as_near: false,
            });
        }
        if k >= effort.max_harmonics {
            return Err(SolveError::NotConverged {
                residual: c.residual,
                iterations: *iterations,
                harmonics: k,
            });
        }
        if needs_more_harmonics(previous, (k, tail), effort) {
            return Err(SolveError::HarmonicsExhausted {
                eta_reached: 0.0,
                eta_target: g.eta,
                harmonics: effort.max_harmonics,
                iterations: *iterations,
            });
        }
        previous = Some((k, tail));
        x =
            c.x.resampled(2 * next_harmonics(k, effort.max_harmonics) + 1, 1.0);
    }
}

/// Newton on the grid of `x` (K = n / 2 harmonics) within what is left of the solve's
/// budget of LU work and its overshoot ([`OVERSHOOT_WORK`]), its failure as the solve's
/// error (the budget spent: [`SolveError::WorkBudgetExhausted`]); `iterations`
/// accumulates the Newton iterations of a failure.
fn newton_within_budget(
    workspaces: &mut Workspaces,
    m: &Model,
    theta_e: f64,
    x: Unknowns,
    iterations: &mut usize,
    effort: Effort,
) -> Result<Converged, SolveError> {
    let n = x.len();
    let k = n / 2;
    let steps = workspaces.steps();
    let work_left = effort.max_work + OVERSHOOT_WORK - workspaces.solve_work();
    let ws = workspaces.get(n);
    // The factorisations that fit in what is left of the budget and its overshoot (all,
    // without a budget).
    let max_factorisations = if work_left.is_finite() {
        (work_left / ws.factorisation_work()).floor() as usize
    } else {
        usize::MAX
    };
    newton_with(ws, m, theta_e, x, steps, max_factorisations, |_| {}).map_err(|failure| {
        *iterations += failure.iterations();
        match failure {
            NewtonFailure::Stopped { residual, .. } => SolveError::NotConverged {
                residual,
                iterations: *iterations,
                harmonics: k,
            },
            NewtonFailure::Singular { iteration } => SolveError::SingularNewtonMatrix {
                size: 2 * n,
                iteration,
            },
            NewtonFailure::LeftDomain { iteration } => SolveError::LeftDomain { iteration },
            NewtonFailure::WorkSpent { .. } => SolveError::WorkBudgetExhausted {
                work: workspaces.solve_work(),
                max_work: effort.max_work,
                eta_reached: 0.0,
                harmonics: k,
                iterations: *iterations,
            },
        }
    })
}

/// How far past the solve's budget of LU work ([`Effort::max_work`]) a Newton solve
/// started within it may go, in factorisations of the largest grid's matrix, before it
/// ends ([`SolveError::WorkBudgetExhausted`]): an orbit converging on the top grids can
/// take 6 Newton iterations there (on the coverage sample's index 6998, from 1.7 to 7.7
/// at K = 256, an orbit found only so), while a Newton solve that fails there took up to
/// 5.4 past the budget (index 2344, from 5.9 to 11.4 at K = 248).
pub const OVERSHOOT_WORK: f64 = 2.0;

/// The spectral tail is forecast from this many harmonics on ([`needs_more_harmonics`]):
/// the next levels cost 0.5 factorisations of the largest grid's matrix and more.
pub(super) const FORECAST_FROM_HARMONICS: usize = 108;

/// The forecast tail at the most harmonics must exceed the effort's tail this many times
/// for the ladder to end early ([`needs_more_harmonics`]).
pub(super) const FORECAST_MARGIN: f64 = 10.0;

/// Whether the orbit, converged at `k` harmonics with spectral tail `tail` and at the
/// level before with `previous` (its harmonics and tail), needs more harmonics than the
/// effort allows: the tail, extrapolated geometrically in k from the two levels to the
/// effort's most harmonics, still above [`FORECAST_MARGIN`] times the effort's tail
/// (from [`FORECAST_FROM_HARMONICS`] on). The decay of these spectra slows as k grows
/// (on the coverage sample's costliest points the slope of log tail falls by 5-10% a
/// level), so the forecast is optimistic and the rule errs towards climbing: it saves
/// the largest levels' Newton solves (0.5-1 factorisation of the largest grid each
/// iteration) where the top rung cannot pass anyway.
pub(super) fn needs_more_harmonics(
    previous: Option<(usize, f64)>,
    (k, tail): (usize, f64),
    effort: Effort,
) -> bool {
    if k < FORECAST_FROM_HARMONICS {
        return false;
    }
    forecast_tail(previous, (k, tail), effort.max_harmonics)
        .is_some_and(|forecast| forecast > FORECAST_MARGIN * effort.tail)
}

/// The spectral tail at `max_harmonics`, extrapolated geometrically in the harmonics from
/// two levels' (harmonics, tail): `previous` and the current one. None unless the tail
/// decays from the one to the other.
fn forecast_tail(
    previous: Option<(usize, f64)>,
    (k, tail): (usize, f64),
    max_harmonics: usize,
) -> Option<f64> {
    let (k0, tail0) = previous?;
    if !(tail0 > tail && tail > 0.0 && k > k0) {
        return None;
    }
    let slope = (tail0 / tail).ln() / (k - k0) as f64;
    Some(tail * (-slope * max_harmonics.saturating_sub(k) as f64).exp())
}
