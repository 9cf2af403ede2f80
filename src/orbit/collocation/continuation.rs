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
/// branch approaches the singular set of the force balance ([`SINGULAR_MARGIN`]), or
/// [`SolveError::Jamming`] where the friction limit is set and the jamming condition holds
/// at the last orbit's point of least margin; else `stopped` itself (also with the limit
/// where the condition fails there: the margin has a floor 1 - mu_s / tan(alpha + phi)
/// above 0 at that point, so the branch does not end there).
fn stopped_or_singular(
    stopped: SolveError,
    last: Option<(f64, ForceBalance)>,
    before: Option<(f64, ForceBalance)>,
    eta_target: f64,
) -> SolveError {
    match (last, before) {
        (Some((eta_reached, b)), Some((_, a)))
            if b.margin < SINGULAR_MARGIN
                && b.margin < a.margin
                && b.n_min > 0.0
                && b.can_be_singular() =>
        {
            SolveError::jamming_or(
                SolveError::ForceBalanceSingular {
                    eta_reached,
                    eta_target,
                    margin: b.margin,
                    n_max: b.n_max,
                    n_min: b.n_min,
                },
                b.jamming,
            )
        }
        _ => stopped,
    }
}

/// How far the continuation in eta has followed the branch of orbits in contact, and what
/// it needs to take the next step: the shared state of [`continue_in_eta`].
struct Branch {
    /// The amplitude eta asked for (the end of the branch followed).
    target: f64,
    /// The last orbit solved lies at eta = `reached` * `target` (0 before the first).
    reached: f64,
    /// The unknowns of the last orbit solved (`None` before the first).
    last: Option<Unknowns>,
    /// The next step in eta, as a fraction of `target`.
    step: f64,
    /// The force balance of the last two orbits solved, with their eta (latest first).
    balances: [Option<(f64, ForceBalance)>; 2],
    /// Failed steps so far whose orbit needed more harmonics than the effort allows.
    unresolved: usize,
    /// Newton iterations spent in total.
    iterations: usize,
}

impl Branch {
    /// The branch at eta = 0, before any orbit, with `iterations` already spent.
    fn start(target: f64, iterations: usize) -> Self {
        Branch {
            target,
            reached: 0.0,
            last: None,
            step: FIRST_STEP,
            balances: [None, None],
            unresolved: 0,
            iterations,
        }
    }

    /// The largest amplitude eta at which an orbit was solved (0 if none).
    fn eta_reached(&self) -> f64 {
        self.target * self.reached
    }

    /// Harmonics K of the last orbit solved (0 if none).
    fn harmonics(&self) -> usize {
        self.last.as_ref().map_or(0, |x| x.len() / 2)
    }

    /// The error for a continuation that cannot go on: `stopped`, or the singular force
    /// balance the branch runs into ([`stopped_or_singular`]).
    fn stopped(&self, stopped: SolveError) -> SolveError {
        stopped_or_singular(stopped, self.balances[0], self.balances[1], self.target)
    }

    /// The starting guess for the orbit at eta = `s` * `target` (problem `gs`): the last
    /// orbit scaled in amplitude, or the linear guess about the loaded equilibrium of `g`
    /// for the first step.
    fn guess(&self, g: &Groups, gs: &Groups, s: f64) -> Result<Unknowns, SolveError> {
        Ok(match &self.last {
            // Coarse: the climb through the low rungs costs little next to Newton
            // iterations at the last orbit's (possibly large) resolution.
            Some(x) => x.resampled(2 * INITIAL_HARMONICS + 1, s / self.reached),
            None => {
                linear_guess(gs, 2 * INITIAL_HARMONICS + 1).ok_or(SolveError::NoStartingGuess {
                    alpha: g.alpha,
                    epsilon: g.epsilon,
                })?
            }
        })
    }

    /// An orbit `x` in contact, with force balance `balance`, solved at amplitude `eta`:
    /// the branch moves there and the next step grows.
    fn advance(&mut self, eta: f64, balance: ForceBalance, x: Unknowns) {
        self.balances = [Some((eta, balance)), self.balances[0]];
        self.last = Some(x);
        self.step = (self.step * STEP_GROWTH).min(MAX_STEP);
    }

    /// Newton failed with `e` from the last orbit: halve the step, or end when the orbits
    /// ahead need more harmonics than `effort` allows ([`SolveError::HarmonicsExhausted`])
    /// or the step falls below [`MIN_STEP`] ([`SolveError::ContinuationStalled`]).
    fn retreat(&mut self, e: &SolveError, effort: Effort) -> Result<(), SolveError> {
        if matches!(e, SolveError::NotConverged { harmonics, .. } if *harmonics >= effort.max_harmonics)
        {
            self.unresolved += 1;
        }
        self.step *= 0.5;
        if self.unresolved >= MAX_UNRESOLVED_STEPS {
            return Err(self.stopped(SolveError::HarmonicsExhausted {
                eta_reached: self.eta_reached(),
                eta_target: self.target,
                harmonics: effort.max_harmonics,
                iterations: self.iterations,
            }));
        }
        if self.step < MIN_STEP {
            return Err(self.stopped(SolveError::ContinuationStalled {
                eta_reached: self.eta_reached(),
                eta_target: self.target,
                step: self.step,
                min_step: MIN_STEP,
                iterations: self.iterations,
                harmonics: self.harmonics(),
            }));
        }
        Ok(())
    }

    /// The error once the effort's Newton iterations are spent.
    fn budget_exhausted(&self, effort: Effort) -> SolveError {
        self.stopped(SolveError::IterationBudgetExhausted {
            iterations: self.iterations,
            max_iterations: effort.max_iterations,
            eta_reached: self.eta_reached(),
            harmonics: self.harmonics(),
        })
    }
}

/// Natural-parameter continuation in eta from 0 to g.eta, with adaptive steps. Ends with
/// [`SolveError::ContactLost`] as soon as an orbit on the way has n <= 0: past that point
/// the model no longer applies, whatever happens at larger eta; with
/// [`SolveError::ForceBalanceSingular`] when it cannot go on because the branch reaches
/// the singular set of the force balance ([`stopped_or_singular`]); otherwise with
/// [`SolveError::ContinuationStalled`] when the step falls below [`MIN_STEP`] (or
/// [`SolveError::HarmonicsExhausted`] after [`MAX_UNRESOLVED_STEPS`] steps the grid cannot
/// resolve, or at the first step whose spectrum is forecast not to decay within the
/// effort's harmonics), and with
/// [`SolveError::IterationBudgetExhausted`] past the effort's Newton iterations.
pub(super) fn continue_in_eta(
    workspaces: &mut Workspaces,
    g: &Groups,
    theta_e: f64,
    iterations: usize,
    contact: Contact,
    effort: Effort,
) -> Result<PeriodicOrbit, SolveError> {
    let mut branch = Branch::start(g.eta, iterations);
    loop {
        if branch.iterations > effort.max_iterations {
            return Err(branch.budget_exhausted(effort));
        }
        if workspaces.solve_work() > effort.max_work {
            return Err(branch.stopped(SolveError::WorkBudgetExhausted {
                work: workspaces.solve_work(),
                max_work: effort.max_work,
                eta_reached: branch.eta_reached(),
                harmonics: branch.harmonics(),
                iterations: branch.iterations,
            }));
        }
        let s = (branch.reached + branch.step).min(1.0);
        let gs = g.with_eta(branch.target * s);
        let guess = branch.guess(g, &gs, s)?;
        let lost = || SolveError::ContactLost {
            n_min: None,
            eta_reached: gs.eta,
            singular_as_near: false,
        };
        match solve_refined(
            workspaces,
            &gs,
            theta_e,
            guess,
            &mut branch.iterations,
            effort,
        ) {
            Ok(refined) => {
                branch.reached = s;
                if branch.reached >= 1.0 {
                    return finish(workspaces, g, theta_e, refined, branch.iterations, contact);
                }
                let x = refined.x;
                let balance = force_balance(workspaces, &gs, theta_e, &x);
                if contact == Contact::Required && !(balance.n_min > 0.0) {
                    return Err(lost());
                }
                branch.advance(gs.eta, balance, x);
            }
            Err(SolveError::ContactLost { .. }) => return Err(lost()),
            // The orbits ahead need more harmonics than the effort allows (forecast from
            // the spectrum): smaller steps only get nearer, and the orbits they resolve
            // can end the branch at the wrong boundary (coverage sample index 3745, an
            // orbit lost), so the continuation hands over to RK4 shooting here.
            Err(SolveError::HarmonicsExhausted { .. }) => {
                return Err(branch.stopped(SolveError::HarmonicsExhausted {
                    eta_reached: branch.eta_reached(),
                    eta_target: branch.target,
                    harmonics: effort.max_harmonics,
                    iterations: branch.iterations,
                }));
            }
            Err(SolveError::WorkBudgetExhausted { work, max_work, .. }) => {
                return Err(branch.stopped(SolveError::WorkBudgetExhausted {
                    work,
                    max_work,
                    eta_reached: branch.eta_reached(),
                    harmonics: branch.harmonics(),
                    iterations: branch.iterations,
                }))
            }
            Err(e) => branch.retreat(&e, effort)?,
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
