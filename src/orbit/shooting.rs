//! Periodic orbit by single shooting: Newton on the one-period map of a fixed-step RK4 integration.
//!
//! A second, independent method for the full model's periodic solution: it integrates the
//! ODE [`Model::rhs`] in time instead of balancing harmonics, so agreement with
//! [`crate::orbit::collocation`] checks both. Slower and only fourth-order accurate; used by the
//! tests and by `bristlebot point --check`.

use crate::error::{ParamError, SolveError};
use crate::model::groups::Groups;
use crate::model::loaded::loaded_first_order;
use crate::model::rhs::Model;
use crate::numerics::lu::solve_in_place;
use crate::numerics::rk4;
/// The classical RK4 integrator the shooting method uses, for independent checks.
pub use crate::numerics::rk4::integrate as rk4_integrate;
use crate::orbit::adaptive_map::{adaptive_period, AlongOrbit, MAP_MAX_EVALUATIONS};
use crate::orbit::variational::period_map_with_jacobian;
use std::f64::consts::TAU;

/// Result of shooting.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShootingOrbit {
    /// Periodic initial state (theta, p, w) at tau = 0.
    pub y0: [f64; 3],
    /// Period mean `<w>` from the integration's quadrature of w.
    pub mean_w: f64,
    /// Smallest n over the period: with RK4, refined by a parabola through the three
    /// smallest samples; on the adaptive map, [`AlongOrbit::n_min`].
    pub n_min: f64,
    /// |y(2 pi) - y(0)|_inf at the returned state.
    pub residual: f64,
    /// Newton iterations spent.
    pub iterations: usize,
    /// The orbit's extremes along the period, where it was found on the adaptive map
    /// ([`PeriodJacobian::Adaptive`]; `None` with RK4).
    pub along: Option<AlongOrbit>,
}

/// Fewest RK4 steps per period shooting accepts: n_min is refined by a parabola through
/// three neighbouring samples, which needs three distinct ones.
pub const MIN_SHOOTING_STEPS: usize = 3;
/// Most RK4 steps per period: the samples of n over one period are kept (8 bytes a step),
/// so this bounds memory at 8 MB; the tests' finest resolution is 20 000 steps.
pub const MAX_SHOOTING_STEPS: usize = 1_000_000;
/// Newton iterations on the one-period map before shooting gives up: from the linear
/// guess or a neighbouring orbit it converges quadratically in well under ten.
pub const MAX_SHOOTING_ITERATIONS: usize = 30;
/// Smallest continuation step in eta, as a fraction of the target.
pub const MIN_SHOOTING_STEP: f64 = 1.0 / 64.0;

/// `steps` as an RK4 resolution, or the range error naming it.
fn check_steps(steps: usize) -> Result<(), SolveError> {
    if (MIN_SHOOTING_STEPS..=MAX_SHOOTING_STEPS).contains(&steps) {
        Ok(())
    } else {
        Err(ParamError::OutOfRange {
            name: "steps",
            value: steps as f64,
            min: MIN_SHOOTING_STEPS as f64,
            max: MAX_SHOOTING_STEPS as f64,
            unit: "",
        }
        .into())
    }
}

/// One period from `y0` with `steps` RK4 steps; returns (y(2 pi), `<w>`, n_min). With
/// `steps` = 0 there is no step to take and every value returned is NaN.
pub fn one_period(m: &Model, y0: [f64; 3], steps: usize) -> ([f64; 3], f64, f64) {
    if steps == 0 {
        return ([f64::NAN; 3], f64::NAN, f64::NAN);
    }
    let h = TAU / steps as f64;
    let f = |t: f64, y: &[f64; 4]| {
        let d = m.rhs(t, [y[0], y[1], y[2]]);
        [d[0], d[1], d[2], y[2]]
    };
    let mut samples = Vec::with_capacity(steps + 1);
    let y = rk4::integrate(f, 0.0, [y0[0], y0[1], y0[2], 0.0], h, steps, |_, y| {
        samples.push(m.local(y[0], y[1], y[2]).n)
    });
    let (i_min, _) =
        samples[..steps]
            .iter()
            .enumerate()
            .fold(
                (0, f64::INFINITY),
                |best, (i, &v)| if v < best.1 { (i, v) } else { best },
            );
    let at = |i: isize| samples[i.rem_euclid(steps as isize) as usize];
    let (a, b, c) = (
        at(i_min as isize - 1),
        at(i_min as isize),
        at(i_min as isize + 1),
    );
    let curvature = a - 2.0 * b + c;
    let n_min = if curvature > 0.0 {
        b - (c - a).powi(2) / (8.0 * curvature)
    } else {
        b
    };
    ([y[0], y[1], y[2]], y[3] / TAU, n_min)
}

/// Shooting for the periodic orbit with `steps` RK4 steps per period, starting from the
/// loaded-equilibrium linear solution. The 3x3 Jacobian of y0 -> y(2 pi) - y0 comes from
/// central differences. `steps` outside [`MIN_SHOOTING_STEPS`] to [`MAX_SHOOTING_STEPS`]
/// is a [`SolveError::Param`] error; no loaded equilibrium is [`SolveError::NoStartingGuess`].
pub fn periodic_orbit_shooting(g: &Groups, steps: usize) -> Result<ShootingOrbit, SolveError> {
    let mut budget = Rk4Budget::UNBOUNDED;
    shoot_linear(g, steps, PeriodJacobian::CentralDifferences, &mut budget)
}

/// As [`periodic_orbit_shooting`], with the Newton matrix from `jacobian`, its RK4 steps
/// charged to `budget`.
fn shoot_linear(
    g: &Groups,
    steps: usize,
    jacobian: PeriodJacobian,
    budget: &mut Rk4Budget,
) -> Result<ShootingOrbit, SolveError> {
    check_steps(steps)?;
    let fo = loaded_first_order(g).ok_or(SolveError::NoStartingGuess {
        alpha: g.alpha,
        epsilon: g.epsilon,
    })?;
    // theta1(0) = Re(Th), theta1'(0) = Re(i Th) = -Im(Th), w1(0) = Re(W).
    let start = [
        fo.equilibrium.theta_e + g.eta * fo.theta.re,
        -g.eta * fo.theta.im,
        g.eta * fo.w.re,
    ];
    shoot_charged(g, steps, start, MAX_SHOOTING_ITERATIONS, jacobian, budget)
}

/// Shooting continued in eta: solves at a rising sequence of amplitudes up to g.eta, each
/// from the previous orbit, halving the step on failure (a step's Newton method gives up
/// as soon as its step grows: from the previous orbit it converges quadratically, so a
/// growing step means the orbit is out of reach). For strongly nonlinear orbits (past
/// contact loss) that Newton cannot reach from the linear guess. Errors as
/// [`periodic_orbit_shooting`], and [`SolveError::ContinuationStalled`] when the step falls
/// below 1/64 of the way.
pub fn periodic_orbit_shooting_continued(
    g: &Groups,
    steps: usize,
) -> Result<ShootingOrbit, SolveError> {
    shooting_continued_from(g, steps, None).map_err(|stalled| stalled.error)
}

/// Where a shooting continuation in eta stopped: the error, and the last orbit it solved
/// on the way (`None` if it solved none).
#[derive(Debug, Clone, PartialEq)]
pub struct ShootingStalled {
    /// Why it stopped (as [`periodic_orbit_shooting_continued`]'s error).
    pub error: SolveError,
    /// The orbit at the largest eta reached, and that eta.
    pub last: Option<(ShootingOrbit, f64)>,
    /// Whether it stopped because its [`Rk4Budget`] was spent (`error` is then the
    /// continuation's state at that moment, not a stall).
    pub budget_spent: bool,
}

/// RK4 steps spent by shooting and the most allowed: a bound on its cost that does not
/// depend on the machine. A step of the variational system (12-dimensional) counts as
/// one, as does a step of the model's (3-dimensional): a Newton iteration with central
/// differences costs 7 periods of steps, one with the variational matrix 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rk4Budget {
    /// RK4 steps spent so far.
    pub spent: usize,
    /// The most RK4 steps allowed (`usize::MAX`: unbounded).
    pub max: usize,
}

impl Rk4Budget {
    /// A budget of `max` RK4 steps, none spent.
    pub const fn new(max: usize) -> Self {
        Rk4Budget { spent: 0, max }
    }

    /// No bound.
    pub const UNBOUNDED: Rk4Budget = Rk4Budget::new(usize::MAX);

    /// Whether the steps allowed are spent.
    pub fn is_spent(&self) -> bool {
        self.spent >= self.max
    }

    /// Count `steps` more RK4 steps (also in [`thread_shooting_rk4_steps`]).
    fn charge(&mut self, steps: usize) {
        self.spent = self.spent.saturating_add(steps);
        THREAD_RK4_STEPS.with(|total| total.set(total.get().saturating_add(steps)));
    }
}

thread_local! {
    /// The RK4 steps of every shooting Newton iteration on this thread.
    static THREAD_RK4_STEPS: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// The RK4 steps of every shooting Newton iteration on this thread so far (as charged to
/// an [`Rk4Budget`]): a measure of cost that does not depend on the machine's load (the
/// coverage tests print it per point).
pub fn thread_shooting_rk4_steps() -> usize {
    THREAD_RK4_STEPS.with(std::cell::Cell::get)
}

/// As [`periodic_orbit_shooting_continued`], continued from `start` (an orbit already
/// solved at a smaller eta, with that eta) instead of from the linear solution at rest;
/// on failure it also gives the last orbit reached ([`ShootingStalled`], boxed: it is
/// large next to the orbit).
pub fn shooting_continued_from(
    g: &Groups,
    steps: usize,
    start: Option<(ShootingOrbit, f64)>,
) -> Result<ShootingOrbit, Box<ShootingStalled>> {
    shooting_continued_within(g, steps, start, MAX_SHOOTING_ITERATIONS)
}

/// As [`shooting_continued_from`], each step's Newton method giving up after
/// `max_iterations` iterations ([`shoot_within`]).
pub fn shooting_continued_within(
    g: &Groups,
    steps: usize,
    start: Option<(ShootingOrbit, f64)>,
    max_iterations: usize,
) -> Result<ShootingOrbit, Box<ShootingStalled>> {
    shooting_continued_with(
        g,
        steps,
        start,
        max_iterations,
        PeriodJacobian::CentralDifferences,
    )
}

/// As [`shooting_continued_within`], each Newton method's matrix from `jacobian`
/// ([`shoot_with`]).
pub fn shooting_continued_with(
    g: &Groups,
    steps: usize,
    start: Option<(ShootingOrbit, f64)>,
    max_iterations: usize,
    jacobian: PeriodJacobian,
) -> Result<ShootingOrbit, Box<ShootingStalled>> {
    let mut budget = Rk4Budget::UNBOUNDED;
    shooting_continued_charged(g, steps, start, max_iterations, jacobian, &mut budget)
}

/// As [`shooting_continued_with`], its RK4 steps charged to `budget`: once it is spent
/// the continuation ends before its next step ([`ShootingStalled::budget_spent`]).
pub fn shooting_continued_charged(
    g: &Groups,
    steps: usize,
    start: Option<(ShootingOrbit, f64)>,
    max_iterations: usize,
    jacobian: PeriodJacobian,
    budget: &mut Rk4Budget,
) -> Result<ShootingOrbit, Box<ShootingStalled>> {
    let stalled = |error| {
        Box::new(ShootingStalled {
            error,
            last: None,
            budget_spent: false,
        })
    };
    if start.is_none() {
        match shoot_linear(g, steps, jacobian, budget) {
            Ok(o) => return Ok(o),
            Err(e @ (SolveError::Param(_) | SolveError::NoStartingGuess { .. })) => {
                return Err(stalled(e))
            }
            Err(_) => {}
        }
    } else {
        check_steps(steps).map_err(stalled)?;
    }
    // Fractions of the way from the start's eta (0 without one) to g.eta.
    let eta_start = start.as_ref().map_or(0.0, |(_, eta)| *eta);
    let mut last = start.map(|(o, _)| o);
    let mut reached = 0.0_f64;
    let mut step = 0.25;
    let mut iterations = 0;
    let eta_at = |s: f64| eta_start + (g.eta - eta_start) * s;
    let mut budget_spent = false;
    while step >= MIN_SHOOTING_STEP {
        if budget.is_spent() {
            budget_spent = true;
            break;
        }
        let s = (reached + step).min(1.0);
        let gs = g.with_eta(eta_at(s));
        let attempt = match &last {
            Some(o) => newton_on_period_map(
                &gs,
                (steps, jacobian),
                o.y0,
                max_iterations,
                Divergence::GiveUp,
                budget,
            ),
            None => shoot_linear(&gs, steps, jacobian, budget),
        };
        match attempt {
            Ok(o) if s >= 1.0 => return Ok(o),
            Ok(o) => {
                iterations += o.iterations;
                reached = s;
                last = Some(o);
                step = (step * 1.5).min(0.25);
            }
            Err(_) => step *= 0.5,
        }
    }
    let eta_reached = eta_at(reached);
    Err(Box::new(ShootingStalled {
        error: SolveError::ContinuationStalled {
            eta_reached,
            eta_target: g.eta,
            step,
            min_step: MIN_SHOOTING_STEP,
            iterations,
            harmonics: 0,
        },
        last: last.map(|o| (o, eta_reached)),
        budget_spent,
    }))
}

/// Newton on y0 -> y(2 pi) - y0 from `start`. Errors: `steps` out of range
/// ([`SolveError::Param`]); the trajectory leaving the model's domain
/// ([`SolveError::LeftDomain`]); a singular 3x3 Jacobian
/// ([`SolveError::SingularNewtonMatrix`]); no convergence within 30 iterations
/// ([`SolveError::NotConverged`], with the last residual).
pub fn shoot_from(g: &Groups, steps: usize, start: [f64; 3]) -> Result<ShootingOrbit, SolveError> {
    shoot_within(g, steps, start, MAX_SHOOTING_ITERATIONS)
}

/// As [`shoot_from`], giving up after `max_iterations` Newton iterations (a continuation
/// whose steps start near the orbit needs 3 to 5; a failing step then costs less).
pub fn shoot_within(
    g: &Groups,
    steps: usize,
    start: [f64; 3],
    max_iterations: usize,
) -> Result<ShootingOrbit, SolveError> {
    shoot_with(
        g,
        steps,
        start,
        max_iterations,
        PeriodJacobian::CentralDifferences,
    )
}

/// Where the Newton matrix of y0 -> y(2 pi) - y0 comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PeriodJacobian {
    /// Central differences of the RK4 one-period map (perturbation 1e-6 (1 + |y0|)):
    /// seven periods an iteration, independent of the variational equations (the
    /// cross-check's).
    CentralDifferences,
    /// The exact derivative of the RK4 one-period map from the variational equations
    /// integrated alongside ([`period_map_with_jacobian`]): one period of the 12-dimensional
    /// system an iteration, about a third of the cost (the fallback's). An iterate whose
    /// trajectory meets the singular set of the force balance (S - xi u C <= 0) has left
    /// the model's domain ([`SolveError::LeftDomain`]).
    Variational,
    /// The one-period map of adaptive DOP853 and its variational matrix
    /// ([`adaptive_period`]) instead of the RK4 map at `steps`: the step follows the
    /// orbit's sharp features, so an iteration costs a few thousand evaluations where the
    /// RK4 map at 20 000 steps costs 80 000, and it stays stable where the orbit stiffens.
    /// Newton stops at a step below [`ADAPTIVE_NEWTON_TOLERANCE`] (the map is smooth only
    /// to its tolerance); the orbit's `<w>`, n_min and residual are the adaptive map's too
    /// (`steps` is not used).
    Adaptive,
}

/// Newton on the adaptive map ([`PeriodJacobian::Adaptive`]) stops at a step below this
/// (relative to 1 + |theta|): a hundred times the map's tolerance
/// ([`crate::orbit::adaptive_map::MAP_TOLERANCE`]), whose changes of step sequence from
/// one iterate to the next move the map by about that much.
pub const ADAPTIVE_NEWTON_TOLERANCE: f64 = 1e-10;

/// The residual y(2 pi) - y and the Newton matrix (row-major) of the one-period map of
/// `m` at `y`, the matrix by `jacobian`, and the cost in RK4 steps (an RK4 step being four
/// evaluations, for the adaptive map).
fn residual_and_jacobian(
    m: &Model,
    y: [f64; 3],
    steps: usize,
    jacobian: PeriodJacobian,
) -> ([f64; 3], [f64; 9], usize) {
    let cost = iteration_steps(steps, jacobian);
    match jacobian {
        PeriodJacobian::CentralDifferences => {
            let mut jac = [0.0; 9];
            let map = |y: [f64; 3]| {
                let (end, _, _) = one_period(m, y, steps);
                [end[0] - y[0], end[1] - y[1], end[2] - y[2]]
            };
            for col in 0..3 {
                let delta = 1e-6 * (1.0 + y[col].abs());
                let (mut plus, mut minus) = (y, y);
                plus[col] += delta;
                minus[col] -= delta;
                let (rp, rm) = (map(plus), map(minus));
                for row in 0..3 {
                    jac[row * 3 + col] = (rp[row] - rm[row]) / (2.0 * delta);
                }
            }
            (map(y), jac, cost)
        }
        PeriodJacobian::Variational => {
            // A trajectory through the singular set (den = S - xi u C <= 0, n unbounded)
            // is outside the contact model: no residual (the iterate left the domain).
            let mut singular = false;
            let (end, phi) = period_map_with_jacobian(m, y, steps, |_, z| {
                singular |= !(m.local(z[0], z[1], z[2]).den > 0.0);
            });
            let r = [end[0] - y[0], end[1] - y[1], end[2] - y[2]];
            let r = if singular { [f64::NAN; 3] } else { r };
            (r, phi_minus_identity(&phi), cost)
        }
        PeriodJacobian::Adaptive => {
            // No map where the trajectory leaves the domain (as the variational RK4 map).
            let Some(period) = adaptive_period(m, y, false) else {
                return ([f64::NAN; 3], [f64::NAN; 9], ADAPTIVE_LEFT_DOMAIN_COST);
            };
            let end = period.end;
            let r = [end[0] - y[0], end[1] - y[1], end[2] - y[2]];
            (
                r,
                phi_minus_identity(&period.phi),
                period.evaluations.div_ceil(4),
            )
        }
    }
}

/// The Newton matrix Phi - I (row-major) of y0 -> y(2 pi) - y0 from the period map's
/// derivative Phi.
fn phi_minus_identity(phi: &[[f64; 3]; 3]) -> [f64; 9] {
    std::array::from_fn(|k| {
        let (row, col) = (k / 3, k % 3);
        phi[row][col] - if row == col { 1.0 } else { 0.0 }
    })
}

/// The RK4 steps charged for an adaptive period that left the domain (its evaluations
/// are not returned): the most it may have spent.
const ADAPTIVE_LEFT_DOMAIN_COST: usize = MAP_MAX_EVALUATIONS / 4;

/// As [`shoot_within`], the Newton matrix from `jacobian`.
pub fn shoot_with(
    g: &Groups,
    steps: usize,
    start: [f64; 3],
    max_iterations: usize,
    jacobian: PeriodJacobian,
) -> Result<ShootingOrbit, SolveError> {
    let mut budget = Rk4Budget::UNBOUNDED;
    shoot_charged(g, steps, start, max_iterations, jacobian, &mut budget)
}

/// RK4 steps of one Newton iteration on the period map at `steps` a period with the
/// matrix from `jacobian` (the residual's period included; 0 for the adaptive map, whose
/// cost is known only after it).
fn iteration_steps(steps: usize, jacobian: PeriodJacobian) -> usize {
    match jacobian {
        PeriodJacobian::CentralDifferences => 7 * steps,
        PeriodJacobian::Variational => steps,
        PeriodJacobian::Adaptive => 0,
    }
}

/// As [`shoot_with`], its RK4 steps charged to `budget` (which does not end it: the
/// callers check the budget between solves).
pub fn shoot_charged(
    g: &Groups,
    steps: usize,
    start: [f64; 3],
    max_iterations: usize,
    jacobian: PeriodJacobian,
    budget: &mut Rk4Budget,
) -> Result<ShootingOrbit, SolveError> {
    newton_on_period_map(
        g,
        (steps, jacobian),
        start,
        max_iterations,
        Divergence::Continue,
        budget,
    )
}

/// What Newton on the period map does when its step grows from one iteration to the next.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Divergence {
    /// Go on (a single solve: Newton's step may grow before it converges).
    Continue,
    /// Give up at once ([`SolveError::NotConverged`]): a continuation's step, which starts
    /// near the orbit and converges quadratically from there, so a growing step means the
    /// orbit is out of reach and the step is better halved than iterated to its limit (on
    /// the domain sample of `examples/domain_costs.rs` the Newton iterations of failed
    /// steps fall from 18 900 to 10 300).
    GiveUp,
}

/// Newton on y0 -> y(2 pi) - y0 from `start` at `steps` a period with the matrix from
/// `jacobian`, [`shoot_charged`]'s method, a growing step handled as `divergence` says.
fn newton_on_period_map(
    g: &Groups,
    (steps, jacobian): (usize, PeriodJacobian),
    start: [f64; 3],
    max_iterations: usize,
    divergence: Divergence,
    budget: &mut Rk4Budget,
) -> Result<ShootingOrbit, SolveError> {
    check_steps(steps)?;
    let m = Model::new(g);
    let mut y = start;
    let mut res = f64::NAN;
    let mut previous_step = f64::INFINITY;
    for iteration in 1..=max_iterations {
        let (r, mut jac, cost) = residual_and_jacobian(&m, y, steps, jacobian);
        budget.charge(cost);
        res = r.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        if !res.is_finite() {
            return Err(SolveError::LeftDomain {
                iteration: iteration - 1,
            });
        }
        if !jac.iter().all(|v| v.is_finite()) {
            // A perturbed trajectory left the domain: the map is not differentiable here.
            return Err(SolveError::LeftDomain {
                iteration: iteration - 1,
            });
        }
        let mut dy = [-r[0], -r[1], -r[2]];
        if solve_in_place(&mut jac, &mut dy, 3).is_err() {
            return Err(SolveError::SingularNewtonMatrix { size: 3, iteration });
        }
        for i in 0..3 {
            y[i] += dy[i];
        }
        let step = dy.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        if divergence == Divergence::GiveUp && step > previous_step {
            return Err(SolveError::NotConverged {
                residual: res,
                iterations: iteration,
                harmonics: 0,
            });
        }
        previous_step = step;
        let tolerance = match jacobian {
            PeriodJacobian::Adaptive => ADAPTIVE_NEWTON_TOLERANCE,
            _ => 1e-12,
        };
        if step <= tolerance * (1.0 + y[0].abs()) {
            let (end, mean_w, n_min, along) = match jacobian {
                PeriodJacobian::Adaptive => {
                    let Some(period) = adaptive_period(&m, y, true) else {
                        return Err(SolveError::LeftDomain { iteration });
                    };
                    budget.charge(period.evaluations.div_ceil(4));
                    let n_min = period.along.map_or(f64::NAN, |a| a.n_min);
                    (period.end, period.mean_w, n_min, period.along)
                }
                _ => {
                    budget.charge(steps);
                    let (end, mean_w, n_min) = one_period(&m, y, steps);
                    (end, mean_w, n_min, None)
                }
            };
            let residual = (0..3).fold(0.0_f64, |a, i| a.max((end[i] - y[i]).abs()));
            return Ok(ShootingOrbit {
                y0: y,
                mean_w,
                n_min,
                residual,
                iterations: iteration,
                along,
            });
        }
    }
    Err(SolveError::NotConverged {
        residual: res,
        iterations: max_iterations,
        harmonics: 0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::params::BotParams;

    /// Zero, too few or absurdly many RK4 steps are a range error naming `steps`, from
    /// every public entry point, instead of a division by zero or a huge allocation.
    #[test]
    fn bad_step_counts_are_range_errors() {
        let g = Groups::new(&BotParams::default(), 14.0, 0.1);
        for steps in [
            0,
            1,
            MIN_SHOOTING_STEPS - 1,
            MAX_SHOOTING_STEPS + 1,
            usize::MAX,
        ] {
            let is_steps_error = |r: Result<ShootingOrbit, SolveError>| {
                matches!(
                    r,
                    Err(SolveError::Param(ParamError::OutOfRange {
                        name: "steps",
                        ..
                    }))
                )
            };
            assert!(
                is_steps_error(periodic_orbit_shooting(&g, steps)),
                "{steps}"
            );
            assert!(is_steps_error(periodic_orbit_shooting_continued(&g, steps)));
            assert!(is_steps_error(shoot_from(&g, steps, [0.0; 3])));
        }
        let (end, mean_w, n_min) = one_period(&Model::new(&g), [0.0; 3], 0);
        assert!(end.iter().chain([&mean_w, &n_min]).all(|v| v.is_nan()));
    }

    /// Groups whose bristles collapse have no loaded equilibrium to start from.
    #[test]
    fn collapsed_bristles_have_no_starting_guess() {
        let g = Groups {
            epsilon: 5.0,
            ..Groups::new(&BotParams::default(), 14.0, 0.1)
        };
        assert_eq!(
            periodic_orbit_shooting(&g, 400),
            Err(SolveError::NoStartingGuess {
                alpha: g.alpha,
                epsilon: 5.0
            })
        );
        assert!(matches!(
            periodic_orbit_shooting_continued(&g, 400),
            Err(SolveError::NoStartingGuess { .. })
        ));
    }
}
