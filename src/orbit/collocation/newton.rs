//! Newton's method with a backtracking line search on the collocation equations of one grid.

use super::workspace::{Steps, Unknowns, Workspace};
use super::RESIDUAL_TOLERANCE;
use crate::model::rhs::Model;
use crate::numerics::dot;

/// Newton ends when a full step's max-norm is below this, relative to 1 + |x|: Newton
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
/// rho s / (1 - rho). Chord Newton ends when that is below 3e-14, the rounding level of
/// the solution itself (what an exact Newton step below [`STEP_TOLERANCE`] leaves too: an
/// error of order its square, under the rounding of the samples).
const CHORD_ERROR_TOLERANCE: f64 = 3e-14;
/// Most Broyden updates kept on top of the kept LU factors (see [`Broyden`]); a chord
/// solve that needs more starts the updates again from the factors alone.
const MAX_BROYDEN_UPDATES: usize = 24;
/// A Broyden step is `z / (1 - s·z / |s|²)` for the corrected chord step z and the last
/// step s; a denominator this close to zero (the update nearly singular) drops the updates
/// for that step instead.
const MIN_BROYDEN_DENOMINATOR: f64 = 0.1;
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
    /// The next exact step needs an LU factorisation past the most the caller allows (the
    /// solve's budget of LU work, [`crate::orbit::effort::Effort::max_work`]): `residual`
    /// at the last accepted iterate, after `iterations`.
    WorkSpent { residual: f64, iterations: usize },
}

impl NewtonFailure {
    /// Newton iterations spent before the failure.
    pub(super) fn iterations(&self) -> usize {
        match *self {
            NewtonFailure::Stopped { iterations, .. }
            | NewtonFailure::WorkSpent { iterations, .. } => iterations,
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
    newton_with(ws, m, theta_e, x, Steps::Exact, usize::MAX, observe)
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
/// At most `max_factorisations` LU factorisations are made: an exact step that needs one
/// more ends the solve ([`NewtonFailure::WorkSpent`]).
pub(super) fn newton_with(
    ws: &mut Workspace,
    m: &Model,
    theta_e: f64,
    x: Unknowns,
    steps: Steps,
    max_factorisations: usize,
    observe: impl FnMut(f64),
) -> Result<Converged, NewtonFailure> {
    let max_iterations = if steps == Steps::Chord {
        MAX_CHORD_ITERATIONS
    } else {
        MAX_NEWTON_ITERATIONS
    };
    let mut newton = Iterate::start(ws, m, theta_e, x, steps, observe)?;
    newton.factorisations_left = max_factorisations;
    for iteration in 1..=max_iterations {
        if let Some(done) = newton.iteration(iteration)? {
            return Ok(newton.converged(done));
        }
    }
    Err(NewtonFailure::Stopped {
        residual: newton.res,
        iterations: max_iterations,
    })
}

/// Convergence at the current iterate: its residual's max-norm and the iterations spent.
struct Done {
    residual: f64,
    iterations: usize,
}

/// What a chord step came to.
enum ChordStep {
    /// Taken, and the solve has converged.
    Converged(Done),
    /// Taken; the next iteration starts from the new iterate (with the kept factors, or a
    /// fresh Jacobian if they contracted poorly).
    Taken,
    /// Rejected: the Jacobian was refreshed at the current iterate for an exact step.
    Rejected,
}

/// Broyden's ("good") rank-one updates of the chord Jacobian, in the inverse form that keeps
/// the LU factors (Kelley, *Iterative Methods for Linear and Nonlinear Equations*, 1995,
/// section 7.3): with H0 the inverse of the factored matrix and full steps s_0, ..., s_m
/// taken since the factors were made,
///
///   H_m = (I + s_m s_(m-1)ᵀ / |s_(m-1)|²) ... (I + s_1 s_0ᵀ / |s_0|²) H0,
///   s_(m+1) = -H_m F(x_(m+1)) / (1 + s_mᵀ H_m F(x_(m+1)) / |s_m|²),
///
/// the secant condition B_(k+1) s_k = F(x_(k+1)) - F(x_k) on each update. The factors then
/// describe the Jacobian at the current iterate better at every step, so chord steps
/// converge superlinearly instead of at the fixed contraction of the old Jacobian, for a
/// few dot products of length 2N per kept step on top of the triangular solves.
#[derive(Debug, Default)]
struct Broyden {
    /// The full steps taken with the kept factors, in order: the first `kept` entries
    /// (the rest are buffers kept for reuse).
    steps: Vec<Vec<f64>>,
    /// Their squared Euclidean norms.
    norms: Vec<f64>,
    /// Steps kept.
    kept: usize,
    /// The chord step being corrected.
    corrected: Vec<f64>,
}

impl Broyden {
    /// Forget every update (the factors are refreshed, or a step was not a full chord step).
    fn clear(&mut self) {
        self.kept = 0;
        self.norms.clear();
    }

    /// Whether any update is kept.
    fn is_empty(&self) -> bool {
        self.kept == 0
    }

    /// Turn the chord step `step` = -H0 F(x) into the Broyden step -H_m F(x) / (1 + ...)
    /// in place. `false` (and the updates forgotten, `step` left the plain chord step) when
    /// an update is degenerate.
    fn correct(&mut self, step: &mut [f64]) -> bool {
        let Some(last) = self.kept.checked_sub(1) else {
            return true;
        };
        if self.norms.iter().any(|&n| !(n.is_finite() && n > 0.0)) {
            self.clear();
            return false;
        }
        // `step` is -H0 F; each factor (I + s_(j+1) s_jᵀ / |s_j|²) applies to it as to H0 F.
        self.corrected.clear();
        self.corrected.extend_from_slice(step);
        for j in 0..last {
            let c = dot(&self.steps[j], &self.corrected) / self.norms[j];
            for (z, s) in self.corrected.iter_mut().zip(&self.steps[j + 1]) {
                *z += c * s;
            }
        }
        let denominator = 1.0 - dot(&self.steps[last], &self.corrected) / self.norms[last];
        if !(denominator.abs() >= MIN_BROYDEN_DENOMINATOR && denominator.is_finite()) {
            self.clear();
            return false;
        }
        for (p, z) in step.iter_mut().zip(&self.corrected) {
            *p = z / denominator;
        }
        true
    }

    /// Keep the full step just taken; past [`MAX_BROYDEN_UPDATES`] forget them all instead,
    /// so that the next step starts again from the factors alone (the first kept step must
    /// be one taken with them).
    fn push(&mut self, step: &[f64]) {
        if self.kept >= MAX_BROYDEN_UPDATES {
            self.clear();
            return;
        }
        self.norms.push(dot(step, step));
        if let Some(buffer) = self.steps.get_mut(self.kept) {
            buffer.clear();
            buffer.extend_from_slice(step);
        } else {
            self.steps.push(step.to_vec());
        }
        self.kept += 1;
    }
}

/// The state the steps of [`newton_with`] share: the iterate and its residual, the trial
/// point and step buffers, and what tells the convergence and refresh tests apart.
struct Iterate<'a, O: FnMut(f64)> {
    ws: &'a mut Workspace,
    m: &'a Model,
    theta_e: f64,
    /// Chord steps allowed (`Steps::Chord`).
    chord: bool,
    /// The current iterate.
    x: Unknowns,
    /// Max-norm of the residual at `x` (the workspace holds the residual itself).
    res: f64,
    /// The trial point of a step.
    trial: Unknowns,
    /// The Newton step, solved in place of the negated residual (length 2N).
    step_rhs: Vec<f64>,
    /// Max-norm of the last accepted step (infinite before the first).
    previous_step: f64,
    /// Consecutive iterations that failed to halve the residual.
    slow: usize,
    /// What the workspace's Newton matrix holds.
    factors: Factors,
    /// Broyden updates of the kept factors (chord steps only).
    broyden: Broyden,
    /// LU factorisations still allowed (see [`newton_with`]).
    factorisations_left: usize,
    observe: O,
}

impl<'a, O: FnMut(f64)> Iterate<'a, O> {
    /// The residual at `x` (and its Jacobian unless chord steps can use kept factors),
    /// observed.
    fn start(
        ws: &'a mut Workspace,
        m: &'a Model,
        theta_e: f64,
        x: Unknowns,
        steps: Steps,
        mut observe: O,
    ) -> Result<Self, NewtonFailure> {
        let n = ws.n;
        let chord = steps == Steps::Chord;
        // Kept factors (chord steps) need only the residual at the start.
        let factors = if chord && ws.has_factors() {
            Factors::Earlier
        } else {
            Factors::Unfactored
        };
        let res = match ws.evaluate(m, theta_e, &x, factors == Factors::Unfactored) {
            Some(r) => r,
            None => return Err(NewtonFailure::LeftDomain { iteration: 0 }),
        };
        observe(res);
        Ok(Iterate {
            ws,
            m,
            theta_e,
            chord,
            trial: x.clone(),
            x,
            res,
            step_rhs: vec![0.0; 2 * n],
            previous_step: f64::INFINITY,
            slow: 0,
            factors,
            broyden: Broyden::default(),
            factorisations_left: usize::MAX,
            observe,
        })
    }

    /// The converged result at the current iterate.
    fn converged(self, done: Done) -> Converged {
        Converged {
            x: self.x,
            residual: done.residual,
            iterations: done.iterations,
        }
    }

    /// Iteration number `iteration`: a chord step while factors are kept, an exact step
    /// with line search otherwise or after a rejected chord step.
    fn iteration(&mut self, iteration: usize) -> Result<Option<Done>, NewtonFailure> {
        if self.factors == Factors::Earlier {
            match self.chord_step(iteration)? {
                ChordStep::Converged(done) => return Ok(Some(done)),
                ChordStep::Taken => return Ok(None),
                ChordStep::Rejected => {}
            }
        }
        self.exact_step(iteration)
    }

    /// The Newton step from the kept factors into `step_rhs`, and its max-norm; `None`
    /// without factors or with a non-finite step.
    fn newton_step(&mut self) -> Option<f64> {
        for (s, r) in self.step_rhs.iter_mut().zip(&self.ws.residual) {
            *s = -r;
        }
        self.ws.solve(&mut self.step_rhs)?;
        Some(self.step_rhs.iter().fold(0.0_f64, |a, v| a.max(v.abs())))
    }

    /// `trial` = x + t step.
    fn set_trial(&mut self, t: f64) {
        let n = self.ws.n;
        for i in 0..n {
            self.trial.dtheta[i] = self.x.dtheta[i] + t * self.step_rhs[i];
            self.trial.w[i] = self.x.w[i] + t * self.step_rhs[n + i];
        }
    }

    /// The residual's max-norm at `trial` (no Jacobian), `None` outside the domain.
    fn evaluate_trial(&mut self) -> Option<f64> {
        self.ws.evaluate(self.m, self.theta_e, &self.trial, false)
    }

    /// A fresh residual and Jacobian at the current iterate, not yet factorised.
    fn refresh(&mut self, iteration: usize) -> Result<(), NewtonFailure> {
        self.res = match self.ws.evaluate(self.m, self.theta_e, &self.x, true) {
            Some(r) => r,
            None => return Err(NewtonFailure::LeftDomain { iteration }),
        };
        self.factors = Factors::Unfactored;
        self.broyden.clear();
        Ok(())
    }

    /// Move to the trial point, whose residual is `new_res`; end when too many iterations
    /// in a row have failed to halve the residual. `res` is left for the caller to update.
    fn accept_trial(&mut self, new_res: f64, iteration: usize) -> Result<(), NewtonFailure> {
        std::mem::swap(&mut self.x, &mut self.trial);
        (self.observe)(new_res);
        self.slow = if new_res > 0.5 * self.res {
            self.slow + 1
        } else {
            0
        };
        if self.slow >= MAX_SLOW_ITERATIONS {
            return Err(NewtonFailure::Stopped {
                residual: new_res,
                iterations: iteration,
            });
        }
        Ok(())
    }

    /// A full step with the kept factors: (its max-norm, the residual there) if it
    /// decreases the residual enough, `None` if it is to be rejected (no decrease, outside
    /// the domain, or no finite step).
    fn trial_chord_step(&mut self) -> Option<(f64, f64)> {
        let mut step = self.newton_step()?;
        if !self.broyden.is_empty() && self.broyden.correct(&mut self.step_rhs) {
            step = self.step_rhs.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
            if !step.is_finite() {
                return None;
            }
        }
        self.set_trial(1.0);
        let new_res = self.evaluate_trial()?;
        (new_res <= (1.0 - SUFFICIENT_DECREASE) * self.res || new_res <= ROUNDING_RESIDUAL)
            .then_some((step, new_res))
    }

    /// A chord step (see [`newton_with`]): taken or rejected, converged, or the factors
    /// refreshed when they contract poorly.
    fn chord_step(&mut self, iteration: usize) -> Result<ChordStep, NewtonFailure> {
        let Some((step, new_res)) = self.trial_chord_step() else {
            // Rejected (no decrease, or outside the domain, or no finite step): refresh
            // the Jacobian where we are and take an exact step instead.
            self.refresh(iteration)?;
            return Ok(ChordStep::Rejected);
        };
        self.accept_trial(new_res, iteration)?;
        self.broyden.push(&self.step_rhs);
        // The contraction is measured by the step ratio (the steps of a chord iteration
        // shrink by its contraction factor), and by the residual ratio while the residual
        // is well above rounding level, where that ratio is noise.
        let residual_ratio = if new_res > RESIDUAL_RATIO_FLOOR {
            new_res / self.res
        } else {
            0.0
        };
        let contraction = residual_ratio.max(step / self.previous_step);
        self.res = new_res;
        let target = CHORD_ERROR_TOLERANCE * (1.0 + self.x.max_abs());
        let error_left = contraction / (1.0 - contraction) * step;
        if self.res <= RESIDUAL_TOLERANCE && contraction < 1.0 && error_left <= target {
            return Ok(ChordStep::Converged(Done {
                residual: self.res,
                iterations: iteration,
            }));
        }
        self.previous_step = step;
        // Chord steps still needed at this contraction, against what a fresh factorisation
        // costs in chord steps.
        let remaining = (target / error_left).ln() / contraction.ln();
        if contraction > MAX_CHORD_CONTRACTION || remaining > refresh_cost_in_steps(self.ws.n) {
            // Poor contraction: a fresh Jacobian at the new iterate.
            self.refresh(iteration)?;
        }
        // Otherwise the residual at x is in the workspace from the trial.
        Ok(ChordStep::Taken)
    }

    /// An exact Newton step: factorise the Jacobian at x if not done, solve, and take the
    /// step whole when tiny (chord solves) or by the line search.
    fn exact_step(&mut self, iteration: usize) -> Result<Option<Done>, NewtonFailure> {
        // Any LU failure here is a singular (or numerically singular) Newton matrix: the
        // dimensions always match, 2N for both.
        if self.factors == Factors::Unfactored {
            if self.factorisations_left == 0 {
                return Err(NewtonFailure::WorkSpent {
                    residual: self.res,
                    iterations: iteration - 1,
                });
            }
            self.factorisations_left -= 1;
            if self.ws.factor().is_err() {
                return Err(NewtonFailure::Singular { iteration });
            }
        }
        let Some(step) = self.newton_step() else {
            return Err(NewtonFailure::Singular { iteration });
        };
        if self.chord
            && self.res <= RESIDUAL_TOLERANCE
            && step <= STEP_TOLERANCE * (1.0 + self.x.max_abs())
        {
            if let Some(done) = self.whole_tiny_step(iteration) {
                return Ok(Some(done));
            }
        }
        let Some((t, new_res)) = self.line_search() else {
            // No decrease along the Newton direction: at rounding level this is success.
            if step <= ROUNDING_STEP * (1.0 + self.x.max_abs()) && self.res <= RESIDUAL_TOLERANCE {
                return Ok(Some(Done {
                    residual: self.res,
                    iterations: iteration,
                }));
            }
            return Err(NewtonFailure::Stopped {
                residual: self.res,
                iterations: iteration,
            });
        };
        self.accept_trial(new_res, iteration)?;
        self.res = new_res;
        let scale = 1.0 + self.x.max_abs();
        let tiny_step = t == 1.0 && step <= STEP_TOLERANCE * scale;
        // Rounding floor: the full step stopped shrinking while already tiny.
        let stagnated =
            t == 1.0 && step <= ROUNDING_STEP * scale && step > 0.5 * self.previous_step;
        if (tiny_step || stagnated) && self.res <= RESIDUAL_TOLERANCE {
            return Ok(Some(Done {
                residual: self.res,
                iterations: iteration,
            }));
        }
        self.previous_step = step;
        if self.chord {
            // Keep the factors for chord steps from here; the residual at the accepted
            // point is in the workspace from the line search's last evaluation.
            self.factors = Factors::Earlier;
        } else {
            // Fresh residual and Jacobian at the accepted point.
            self.refresh(iteration)?;
        }
        Ok(None)
    }

    /// An exact step this small leaves an error of order its square: take it whole (even
    /// where rounding noise in the residual would make the line search cut it) if the
    /// residual there is within tolerance.
    fn whole_tiny_step(&mut self, iteration: usize) -> Option<Done> {
        self.set_trial(1.0);
        let r = self.evaluate_trial().filter(|&r| r <= RESIDUAL_TOLERANCE)?;
        (self.observe)(r);
        std::mem::swap(&mut self.x, &mut self.trial);
        Some(Done {
            residual: r,
            iterations: iteration,
        })
    }

    /// Backtracking from the full step: (t, residual at x + t step) for the first t (1,
    /// 1/2, ...) with sufficient decrease (or at rounding level); `None` if none.
    fn line_search(&mut self) -> Option<(f64, f64)> {
        let mut t = 1.0;
        for _ in 0..=MAX_LINE_SEARCH_HALVINGS {
            self.set_trial(t);
            if let Some(r) = self.evaluate_trial() {
                // Armijo-type sufficient decrease, or already at rounding level.
                if r <= (1.0 - SUFFICIENT_DECREASE * t) * self.res || r <= ROUNDING_RESIDUAL {
                    return Some((t, r));
                }
            }
            t *= 0.5;
        }
        None
    }
}
