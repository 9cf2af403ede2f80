//! Paths to the orbit when Newton cannot start from the guess: natural-parameter continuation in eta, and the half-period mirror.

use super::refinement::{force_balance, solve_refined, ForceBalance};
use super::workspace::{Unknowns, Workspaces};
use super::{finish, linear_guess, solve_inner, Contact, PeriodicOrbit, Start, INITIAL_HARMONICS};
use crate::error::SolveError;
use crate::model::groups::Groups;
use crate::numerics::fourier::{grid, Series};
use crate::orbit::effort::Effort;

/// Smallest continuation step, as a fraction of the target eta: 1e-4 of the way is far
/// below any fold the branch of orbits in contact has, so a step this small that still
/// fails means Newton cannot follow the branch any further.
const MIN_STEP: f64 = 1e-4;
/// First continuation step, as a fraction of the target eta.
const FIRST_STEP: f64 = 0.2;
/// Largest continuation step, as a fraction of the target eta.
const MAX_STEP: f64 = 0.5;
/// Growth of the step after each success.
const STEP_GROWTH: f64 = 1.5;

/// The branch of orbits is taken to run into the singular set of the force balance when
/// the continuation cannot go on and the last orbit's margin (S - xi u C) / S is below
/// this and still falling: n is then more than ten times its value without slip, and
/// rising without bound as eta grows.
pub(super) const SINGULAR_MARGIN: f64 = 0.1;

/// Most continuation steps in a row that fail because the orbit needs more harmonics than
/// the effort allows (Newton converged, spectrum not decayed at the most harmonics): the
/// orbits ahead sharpen past the grid, and smaller steps at the largest grid (each Newton
/// iteration there costs (2N)³ / 3 multiply-adds, N = 513: about 0.1 s) rarely get far.
const MAX_UNRESOLVED_STEPS: usize = 2;

/// The error for a continuation that cannot go on (`stopped`, with the last two orbits'
/// force balances, `last` the more recent): [`SolveError::ForceBalanceSingular`] when the
/// branch approaches the singular set of the force balance ([`SINGULAR_MARGIN`]), else
/// `stopped` itself.
fn stopped_or_singular(
    stopped: SolveError,
    last: Option<(f64, ForceBalance)>,
    before: Option<(f64, ForceBalance)>,
    eta_target: f64,
) -> SolveError {
    match (last, before) {
        (Some((eta_reached, b)), Some((_, a)))
            if b.margin < SINGULAR_MARGIN && b.margin < a.margin && b.n_min > 0.0 =>
        {
            SolveError::ForceBalanceSingular {
                eta_reached,
                eta_target,
                margin: b.margin,
                n_max: b.n_max,
                n_min: b.n_min,
            }
        }
        _ => stopped,
    }
}

/// Natural-parameter continuation in eta from 0 to g.eta, with adaptive steps. Stops with
/// [`SolveError::ContactLost`] as soon as an orbit on the way has n <= 0: past that point
/// the model no longer applies, whatever happens at larger eta; with
/// [`SolveError::ForceBalanceSingular`] when it cannot go on because the branch reaches
/// the singular set of the force balance ([`stopped_or_singular`]); otherwise with
/// [`SolveError::ContinuationStalled`] when the step falls below [`MIN_STEP`] (or
/// [`SolveError::HarmonicsExhausted`] after [`MAX_UNRESOLVED_STEPS`] steps the grid cannot
/// resolve), and with
/// [`SolveError::IterationBudgetExhausted`] past the effort's Newton iterations.
pub(super) fn continue_in_eta(
    workspaces: &mut Workspaces,
    g: &Groups,
    theta_e: f64,
    mut iterations: usize,
    contact: Contact,
    effort: Effort,
) -> Result<PeriodicOrbit, SolveError> {
    let target = g.eta;
    let mut reached = 0.0_f64;
    let mut last: Option<Unknowns> = None;
    let mut step = FIRST_STEP;
    let harmonics_of = |last: &Option<Unknowns>| last.as_ref().map_or(0, |x| x.len() / 2);
    // The force balance of the last two orbits solved, with their eta (latest first).
    let mut balances: [Option<(f64, ForceBalance)>; 2] = [None, None];
    let mut unresolved = 0;
    loop {
        if iterations > effort.max_iterations {
            let stopped = SolveError::IterationBudgetExhausted {
                iterations,
                max_iterations: effort.max_iterations,
                eta_reached: target * reached,
                harmonics: harmonics_of(&last),
            };
            return Err(stopped_or_singular(
                stopped,
                balances[0],
                balances[1],
                target,
            ));
        }
        let s = (reached + step).min(1.0);
        let gs = g.with_eta(target * s);
        let guess = match &last {
            // Coarse: the climb through the low rungs costs little next to Newton
            // iterations at the last orbit's (possibly large) resolution.
            Some(x) => x.resampled(2 * INITIAL_HARMONICS + 1, s / reached),
            None => {
                linear_guess(&gs, 2 * INITIAL_HARMONICS + 1).ok_or(SolveError::NoStartingGuess {
                    alpha: g.alpha,
                    epsilon: g.epsilon,
                })?
            }
        };
        match solve_refined(workspaces, &gs, theta_e, guess, &mut iterations, effort) {
            Ok(refined) => {
                reached = s;
                if reached >= 1.0 {
                    return finish(workspaces, g, theta_e, refined, iterations, contact);
                }
                let x = refined.x;
                let balance = force_balance(workspaces, &gs, theta_e, &x);
                if contact == Contact::Required && !(balance.n_min > 0.0) {
                    return Err(SolveError::ContactLost {
                        n_min: None,
                        eta_reached: gs.eta,
                    });
                }
                balances = [Some((gs.eta, balance)), balances[0]];
                last = Some(x);
                step = (step * STEP_GROWTH).min(MAX_STEP);
            }
            Err(SolveError::ContactLost { .. }) => {
                return Err(SolveError::ContactLost {
                    n_min: None,
                    eta_reached: gs.eta,
                })
            }
            Err(e) => {
                if matches!(e, SolveError::NotConverged { harmonics, .. } if harmonics >= effort.max_harmonics)
                {
                    unresolved += 1;
                }
                step *= 0.5;
                if unresolved >= MAX_UNRESOLVED_STEPS {
                    let stopped = SolveError::HarmonicsExhausted {
                        eta_reached: target * reached,
                        eta_target: target,
                        harmonics: effort.max_harmonics,
                        iterations,
                    };
                    return Err(stopped_or_singular(
                        stopped,
                        balances[0],
                        balances[1],
                        target,
                    ));
                }
                if step < MIN_STEP {
                    let stopped = SolveError::ContinuationStalled {
                        eta_reached: target * reached,
                        eta_target: target,
                        step,
                        min_step: MIN_STEP,
                        iterations,
                        harmonics: harmonics_of(&last),
                    };
                    return Err(stopped_or_singular(
                        stopped,
                        balances[0],
                        balances[1],
                        target,
                    ));
                }
            }
        }
    }
}

/// The orbit for -eta shifted by half a period is the orbit for eta (tau -> tau + pi maps
/// sin(tau) to -sin(tau) and leaves the rest of "norm" unchanged). When Newton cannot reach
/// the orbit for eta along its own path, try the mirrored problem, shift its solution, and
/// polish it with Newton at eta (one iteration if the symmetry holds, as it must). `None`
/// when the mirrored problem has no orbit either.
pub(super) fn mirror(
    workspaces: &mut Workspaces,
    g: &Groups,
    theta_e: f64,
    contact: Contact,
    effort: Effort,
) -> Option<Result<PeriodicOrbit, SolveError>> {
    let other = solve_inner(
        workspaces,
        &g.with_eta(-g.eta),
        Start::Linear,
        contact,
        effort,
        true,
    )
    .ok()?;
    let n = other.tau.len();
    let shift = |v: &[f64]| -> Vec<f64> {
        let series = Series::from_samples(v);
        grid(n)
            .into_iter()
            .map(|t| series.eval(t + std::f64::consts::PI))
            .collect()
    };
    let x = Unknowns {
        dtheta: shift(&other.theta)
            .into_iter()
            .map(|t| t - theta_e)
            .collect(),
        w: shift(&other.w),
    };
    let mut iterations = other.iterations;
    let refined = solve_refined(workspaces, g, theta_e, x, &mut iterations, effort).ok()?;
    Some(finish(workspaces, g, theta_e, refined, iterations, contact))
}
