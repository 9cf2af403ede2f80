//! Refinement in the number of harmonics: Newton on a growing ladder of grids until the spectrum has decayed.

use super::newton::{newton_with, NewtonFailure};
use super::workspace::{Unknowns, Workspaces};
use crate::error::SolveError;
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
    };
    for ((dtheta, p), w) in x.dtheta.iter().zip(&p).zip(&x.w) {
        let l = m.local(theta_e + dtheta, *p, *w);
        balance.margin = balance.margin.min(l.den / l.s);
        balance.n_min = balance.n_min.min(l.n);
        balance.n_max = balance.n_max.max(l.n);
    }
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
pub(super) fn solve_refined(
    workspaces: &mut Workspaces,
    g: &Groups,
    theta_e: f64,
    mut x: Unknowns,
    iterations: &mut usize,
    effort: Effort,
) -> Result<Refined, SolveError> {
    let m = Model::new(g);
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
        let steps = workspaces.steps();
        let result = newton_with(workspaces.get(n), &m, theta_e, x, steps, |_| {});
        let c = result.map_err(|failure| {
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
            }
        })?;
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
            });
        }
        if k >= effort.max_harmonics {
            return Err(SolveError::NotConverged {
                residual: c.residual,
                iterations: *iterations,
                harmonics: k,
            });
        }
        x =
            c.x.resampled(2 * next_harmonics(k, effort.max_harmonics) + 1, 1.0);
    }
}
