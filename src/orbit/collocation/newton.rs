//! Newton's method with a backtracking line search on the collocation equations of one grid.

use super::workspace::{Unknowns, Workspace};
use super::RESIDUAL_TOLERANCE;
use crate::model::rhs::Model;
use crate::numerics::lu::solve_in_place;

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
pub(super) fn newton(
    ws: &mut Workspace,
    m: &Model,
    theta_e: f64,
    mut x: Unknowns,
    mut observe: impl FnMut(f64),
) -> Result<Converged, NewtonFailure> {
    let n = ws.n;
    let mut res = match ws.evaluate(m, theta_e, &x, true) {
        Some(r) => r,
        None => return Err(NewtonFailure::LeftDomain { iteration: 0 }),
    };
    observe(res);
    let mut step_rhs = vec![0.0; 2 * n];
    let mut trial = x.clone();
    let mut previous_step = f64::INFINITY;
    let mut slow = 0;
    for iteration in 1..=MAX_NEWTON_ITERATIONS {
        for (s, r) in step_rhs.iter_mut().zip(&ws.residual) {
            *s = -r;
        }
        // Any LU failure here is a singular (or numerically singular) Newton matrix: the
        // dimensions always match, 2N for both.
        if solve_in_place(&mut ws.jacobian, &mut step_rhs, 2 * n).is_err() {
            return Err(NewtonFailure::Singular { iteration });
        }
        let step = step_rhs.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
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
        // Fresh residual and Jacobian at the accepted point.
        res = match ws.evaluate(m, theta_e, &x, true) {
            Some(r) => r,
            None => return Err(NewtonFailure::LeftDomain { iteration }),
        };
    }
    Err(NewtonFailure::Stopped {
        residual: res,
        iterations: MAX_NEWTON_ITERATIONS,
    })
}
