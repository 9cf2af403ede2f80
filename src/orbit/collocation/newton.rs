//! Newton's method with a backtracking line search on the collocation equations of one grid.

use super::workspace::{Steps, Unknowns, Workspace};
use super::RESIDUAL_TOLERANCE;
use crate::model::rhs::Model;

/// Newton stops when a full step's max-norm is below this, relative to 1 + |x|: Newton
/// converges quadratically, so the error left after such a step is of order its square,
/// 1e-20, far below rounding.
const STEP_TOLERANCE: f64 = 1e-10;
/// A full step this small (relative to 1 + |x|) that no longer shrinks, or that the line
/// search cannot improve on, means the iteration has reached the rounding floor.
const ROUNDING_STEP: f64 = 1e-9;
/// Residuals at or below this are rounding level: any step that keeps them there is taken.
const ROUNDING_RESIDUAL: f64 = 1e-14;
/// Newton from a guess inside its basin converges quadratically in a handful of steps; more
/// than this means the guess is outside it, and continuation is the better use of time.
const MAX_NEWTON_ITERATIONS: usize = 20;
/// Most steps (chord and exact) of one chord Newton solve: a chord step kept without a
/// refresh contracts the residual at least fourfold ([`MAX_CHORD_CONTRACTION`]), so the
/// budget of exact Newton leaves room for about as many chord steps again.
const MAX_CHORD_ITERATIONS: usize = 2 * MAX_NEWTON_ITERATIONS;
/// A chord step (reused LU factors) must shrink the residual, and the step, at least this
/// much; otherwise the Jacobian is refreshed at the new iterate.
const MAX_CHORD_CONTRACTION: f64 = 0.25;
/// Chord steps converge linearly: after a step of length s (relative to 1 + |x|) with
/// contraction rho (at most [`MAX_CHORD_CONTRACTION`]) the error left is about
/// rho s / (1 - rho). Chord Newton stops when that is below 3e-14, the rounding level of
/// the solution itself (what an exact Newton step below [`STEP_TOLERANCE`] leaves too: an
/// error of order its square, under the rounding of the samples).
const CHORD_ERROR_TOLERANCE: f64 = 3e-14;
/// Residuals above this are far enough above rounding level (about 1e-14 here) for the
/// ratio of two of them to measure a chord step's contraction.
const RESIDUAL_RATIO_FLOOR: f64 = 1e-11;

/// What a fresh Jacobian and LU factorisation on a grid of `n` points cost, in chord steps:
/// the factorisation is (2n)³ / 3 multiply-adds, a chord step about 11 n² (a residual, with
/// its three circulant products, and two triangular solves of order 2n), so the ratio is
/// about n / 4; and a fresh factorisation saves the two or so exact Newton steps that then
/// finish the solve. Chord steps continue while fewer than this many are still needed.
fn refresh_cost_in_steps(n: usize) -> f64 {
    2.0 + n as f64 / 4.0
}
/// Give up when this many consecutive iterations each fail to halve the residual.
const MAX_SLOW_ITERATIONS: usize = 5;
/// Most halvings of the step in the line search (down to 1/4096 of the Newton step).
const MAX_LINE_SEARCH_HALVINGS: usize = 12;
/// Armijo constant: a step of length t must reduce the residual by at least this times t.
const SUFFICIENT_DECREASE: f64 = 1e-4;

/// Outcome of Newton's method at one grid size.
pub(super) struct Converged {
    /// The converged unknowns.
    pub(super) x: Unknowns,
    /// Max-norm of the residual there.
    pub(super) residual: f64,
    /// Newton iterations spent.
    pub(super) iterations: usize,
}

/// Why Newton's method stopped without converging.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum NewtonFailure {
    /// No acceptable decrease along the Newton direction, too many slow iterations, or the
    /// iteration budget spent: `residual` at the last accepted iterate.
    Stopped { residual: f64, iterations: usize },
    /// The Newton matrix had a zero or non-finite pivot at `iteration`.
    Singular { iteration: usize },
    /// The equations could not be evaluated at the iterate of `iteration` (0: the start).
    LeftDomain { iteration: usize },
}

impl NewtonFailure {
    /// Newton iterations spent before the failure.
    pub(super) fn iterations(&self) -> usize {
        match *self {
            NewtonFailure::Stopped { iterations, .. } => iterations,
            NewtonFailure::Singular { iteration } | NewtonFailure::LeftDomain { iteration } => {
                iteration
            }
        }
    }
}

/// Newton's method with the exact Jacobian and a backtracking (Armijo) line search from
/// `x`, on the grid of `ws`. `observe` is called with the residual's max-norm at the start
/// and at every accepted iterate (the tests check quadratic convergence with it).
#[cfg(test)]
pub(super) fn newton(
    ws: &mut Workspace,
    m: &Model,
    theta_e: f64,
    x: Unknowns,
    observe: impl FnMut(f64),
) -> Result<Converged, NewtonFailure> {
    newton_with(ws, m, theta_e, x, Steps::Exact, observe)
}

/// What the workspace's Newton matrix holds at the start of an iteration.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Factors {
    /// The Jacobian at the current iterate, not yet factorised: an exact Newton step.
    Unfactored,
    /// LU factors of the Jacobian at an earlier iterate (or solve): a chord step.
    Earlier,
}

/// Newton's method from `x` on the grid of `ws`, with exact steps or (`Steps::Chord`) chord
/// steps that reuse the workspace's LU factors. A chord step is a full step with the kept
/// factors; it is taken if it decreases the residual, and the factors are kept while it
/// shrinks the residual and the step at least fourfold ([`MAX_CHORD_CONTRACTION`]) and the
/// chord steps still needed cost less than a fresh factorisation
/// ([`refresh_cost_in_steps`]). Otherwise the Jacobian is refreshed (at the new iterate,
/// or at the old one if the step was rejected) and an exact Newton step with line search
/// follows. The convergence test
/// is as strict either way: residual <= [`RESIDUAL_TOLERANCE`] and a last step below
/// [`STEP_TOLERANCE`] (exact, error ~ its square), or a chord step whose contraction
/// leaves an error below [`CHORD_ERROR_TOLERANCE`], or the exact step's rounding floor.
pub(super) fn newton_with(
    ws: &mut Workspace,
    m: &Model,
    theta_e: f64,
    mut x: Unknowns,
    steps: Steps,
    mut observe: impl FnMut(f64),
) -> Result<Converged, NewtonFailure> {
    let n = ws.n;
    let chord = steps == Steps::Chord;
    // Kept factors (chord steps) need only the residual at the start.
    let mut factors = if chord && ws.has_factors() {
        Factors::Earlier
    } else {
        Factors::Unfactored
    };
    let mut res = match ws.evaluate(m, theta_e, &x, factors == Factors::Unfactored) {
        Some(r) => r,
        None => return Err(NewtonFailure::LeftDomain { iteration: 0 }),
    };
    observe(res);
    let max_iterations = if chord {
        MAX_CHORD_ITERATIONS
    } else {
        MAX_NEWTON_ITERATIONS
    };
    let mut step_rhs = vec![0.0; 2 * n];
    let mut trial = x.clone();
    let mut previous_step = f64::INFINITY;
    let mut slow = 0;
    for iteration in 1..=max_iterations {
        if factors == Factors::Earlier {
            for (s, r) in step_rhs.iter_mut().zip(&ws.residual) {
                *s = -r;
            }
            let chord_step = ws.solve(&mut step_rhs).map(|()| {
                let step = step_rhs.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
                for i in 0..n {
                    trial.dtheta[i] = x.dtheta[i] + step_rhs[i];
                    trial.w[i] = x.w[i] + step_rhs[n + i];
                }
                (step, ws.evaluate(m, theta_e, &trial, false))
            });
            match chord_step {
                Some((step, Some(new_res)))
                    if new_res <= (1.0 - SUFFICIENT_DECREASE) * res
                        || new_res <= ROUNDING_RESIDUAL =>
                {
                    std::mem::swap(&mut x, &mut trial);
                    observe(new_res);
                    slow = if new_res > 0.5 * res { slow + 1 } else { 0 };
                    if slow >= MAX_SLOW_ITERATIONS {
                        return Err(NewtonFailure::Stopped {
                            residual: new_res,
                            iterations: iteration,
                        });
                    }
                    // The contraction is measured by the step ratio (the steps of a chord
                    // iteration shrink by its contraction factor), and by the residual ratio
                    // while the residual is well above rounding level, where that ratio is
                    // noise.
                    let residual_ratio = if new_res > RESIDUAL_RATIO_FLOOR {
                        new_res / res
                    } else {
                        0.0
                    };
                    let contraction = residual_ratio.max(step / previous_step);
                    res = new_res;
                    let target = CHORD_ERROR_TOLERANCE * (1.0 + x.max_abs());
                    let error_left = contraction / (1.0 - contraction) * step;
                    if res <= RESIDUAL_TOLERANCE && contraction < 1.0 && error_left <= target {
                        return Ok(Converged {
                            x,
                            residual: res,
                            iterations: iteration,
                        });
                    }
                    previous_step = step;
                    // Chord steps still needed at this contraction, against what a fresh
                    // factorisation costs in chord steps.
                    let remaining = (target / error_left).ln() / contraction.ln();
                    if contraction > MAX_CHORD_CONTRACTION || remaining > refresh_cost_in_steps(n) {
                        // Poor contraction: a fresh Jacobian at the new iterate.
                        res = match ws.evaluate(m, theta_e, &x, true) {
                            Some(r) => r,
                            None => return Err(NewtonFailure::LeftDomain { iteration }),
                        };
                        factors = Factors::Unfactored;
                    }
                    // Otherwise the residual at x is in the workspace from the trial.
                    continue;
                }
                _ => {
                    // Rejected (no decrease, or outside the domain, or no finite step):
                    // refresh the Jacobian where we are and take an exact step instead.
                    res = match ws.evaluate(m, theta_e, &x, true) {
                        Some(r) => r,
                        None => return Err(NewtonFailure::LeftDomain { iteration }),
                    };
                    factors = Factors::Unfactored;
                }
            }
        }
        if factors == Factors::Unfactored {
            // Any LU failure here is a singular (or numerically singular) Newton matrix: the
            // dimensions always match, 2N for both.
            if ws.factor().is_err() {
                return Err(NewtonFailure::Singular { iteration });
            }
        }
        for (s, r) in step_rhs.iter_mut().zip(&ws.residual) {
            *s = -r;
        }
        if ws.solve(&mut step_rhs).is_none() {
            return Err(NewtonFailure::Singular { iteration });
        }
        let step = step_rhs.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        if chord && res <= RESIDUAL_TOLERANCE && step <= STEP_TOLERANCE * (1.0 + x.max_abs()) {
            // An exact step this small leaves an error of order its square: take it whole,
            // even where rounding noise in the residual would make the line search cut it.
            for i in 0..n {
                trial.dtheta[i] = x.dtheta[i] + step_rhs[i];
                trial.w[i] = x.w[i] + step_rhs[n + i];
            }
            if let Some(r) = ws
                .evaluate(m, theta_e, &trial, false)
                .filter(|&r| r <= RESIDUAL_TOLERANCE)
            {
                observe(r);
                return Ok(Converged {
                    x: trial,
                    residual: r,
                    iterations: iteration,
                });
            }
        }
        let mut t = 1.0;
        let mut accepted = None;
        for _ in 0..=MAX_LINE_SEARCH_HALVINGS {
            for i in 0..n {
                trial.dtheta[i] = x.dtheta[i] + t * step_rhs[i];
                trial.w[i] = x.w[i] + t * step_rhs[n + i];
            }
            if let Some(r) = ws.evaluate(m, theta_e, &trial, false) {
                // Armijo-type sufficient decrease, or already at rounding level.
                if r <= (1.0 - SUFFICIENT_DECREASE * t) * res || r <= ROUNDING_RESIDUAL {
                    accepted = Some(r);
                    break;
                }
            }
            t *= 0.5;
        }
        let Some(new_res) = accepted else {
            // No decrease along the Newton direction: at rounding level this is success.
            if step <= ROUNDING_STEP * (1.0 + x.max_abs()) && res <= RESIDUAL_TOLERANCE {
                return Ok(Converged {
                    x,
                    residual: res,
                    iterations: iteration,
                });
            }
            return Err(NewtonFailure::Stopped {
                residual: res,
                iterations: iteration,
            });
        };
        std::mem::swap(&mut x, &mut trial);
        observe(new_res);
        slow = if new_res > 0.5 * res { slow + 1 } else { 0 };
        if slow >= MAX_SLOW_ITERATIONS {
            return Err(NewtonFailure::Stopped {
                residual: new_res,
                iterations: iteration,
            });
        }
        res = new_res;
        let scale = 1.0 + x.max_abs();
        let tiny_step = t == 1.0 && step <= STEP_TOLERANCE * scale;
        // Rounding floor: the full step stopped shrinking while already tiny.
        let stagnated = t == 1.0 && step <= ROUNDING_STEP * scale && step > 0.5 * previous_step;
        if (tiny_step || stagnated) && res <= RESIDUAL_TOLERANCE {
            return Ok(Converged {
                x,
                residual: res,
                iterations: iteration,
            });
        }
        previous_step = step;
        if chord {
            // Keep the factors for chord steps from here; the residual at the accepted
            // point is in the workspace from the line search's last evaluation.
            factors = Factors::Earlier;
        } else {
            // Fresh residual and Jacobian at the accepted point.
            res = match ws.evaluate(m, theta_e, &x, true) {
                Some(r) => r,
                None => return Err(NewtonFailure::LeftDomain { iteration }),
            };
            factors = Factors::Unfactored;
        }
    }
    Err(NewtonFailure::Stopped {
        residual: res,
        iterations: max_iterations,
    })
}
