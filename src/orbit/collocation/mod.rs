//! Periodic orbit of the full model by Fourier collocation (spectral harmonic balance) and Newton's method.
//!
//! Unknowns: theta and w at the N = 2K + 1 points of the odd grid tau_j = 2 pi j / N; the
//! orbit is their trigonometric interpolant, periodic by construction, so the periodic
//! solution is solved for directly with no transient to wait out. p = dtheta/dtau and
//! dp/dtau come from exact spectral derivatives. The residuals at each point are the two
//! differential equations of "norm" with n eliminated by its algebraic equation
//! ([`Model::local`]):
//!
//!   R1 = gamma S theta'' + kappa theta'² C + n - 1 + eta sin(tau) = 0
//!   R2 = w' + lambda n (w + theta' C) = 0
//!
//! Newton's method with a dense LU and a backtracking line search solves them; the number
//! of harmonics K grows by about 1.5x until the spectrum's top third is below [`TAIL_TOLERANCE`]
//! (spectral convergence, so the trapezoidal mean `<w>` is exact to that level). If Newton
//! fails from the given guess, the amplitude eta is continued up from zero.
//!
//! One method per file: `workspace` (the equations, their Jacobian, the reusable
//! [`Workspaces`]), `newton`, `refinement` (the harmonic ladder and the spectral tail),
//! `continuation` (in eta, and the half-period mirror); this file holds the entry points.

use crate::error::{ParamError, SolveError};
use crate::model::groups::Groups;
use crate::model::loaded::{loaded_equilibrium_groups, loaded_first_order};
use crate::model::rhs::Model;
use crate::numerics::fourier::{grid, Series};
use crate::orbit::cost::{timed, Stage};
use serde::Serialize;

mod continuation;
mod newton;
mod refinement;
mod settling;
mod workspace;

#[cfg(test)]
mod tests;

pub use crate::orbit::effort::{Effort, INTERACTIVE_TAIL_TOLERANCE, MAX_HARMONICS, TAIL_TOLERANCE};
pub use refinement::OVERSHOOT_WORK;
pub use workspace::{thread_lu_work, Workspaces};

use continuation::{continue_in_eta, mirror};
pub(crate) use refinement::{next_harmonics, spectral_tail};
use refinement::{solve_refined, start_harmonics, Refined};
pub(crate) use workspace::{Unknowns, Workspace};

/// Harmonics of the first attempt when no guess is given.
pub const INITIAL_HARMONICS: usize = 8;
/// Largest residual accepted for a converged orbit (max-norm of R1, R2).
pub const RESIDUAL_TOLERANCE: f64 = 1e-9;

/// A periodic orbit of the full model in permanent contact, sampled on its collocation grid.
#[derive(Debug, Clone, Serialize)]
pub struct PeriodicOrbit {
    /// The dimensionless groups it solves.
    pub groups: Groups,
    /// Loaded equilibrium theta_e = phi_e / eps about which theta oscillates.
    pub theta_e: f64,
    /// Sample times tau_j = 2 pi j / N over one period.
    pub tau: Vec<f64>,
    /// theta = phi / eps at the samples.
    pub theta: Vec<f64>,
    /// p = dtheta/dtau.
    pub p: Vec<f64>,
    /// Normalised horizontal velocity w.
    pub w: Vec<f64>,
    /// Normalised normal force n = N / (M g).
    pub n: Vec<f64>,
    /// Period mean `<w>` (exact trapezoidal mean of the interpolant).
    pub mean_w: f64,
    /// Minimum over the period of the interpolant of n.
    pub n_min: f64,
    /// Where n is smallest.
    pub tau_n_min: f64,
    /// Max-norm of the collocation residuals (R1, R2) at the returned samples.
    pub residual: f64,
    /// Newton iterations spent in total (all harmonic levels and continuation steps).
    pub iterations: usize,
    /// Harmonics K of the returned orbit.
    pub harmonics: usize,
    /// Relative amplitude of the spectrum's top third (see [`TAIL_TOLERANCE`]).
    pub spectral_tail: f64,
}

impl PeriodicOrbit {
    /// The largest bristle angle alpha + phi = alpha + eps theta on the orbit (rad): the
    /// maximum of theta's trigonometric interpolant (scanned at 4 points a grid cell, then
    /// polished). The model's geometry needs it below 90 deg (the attachment point above
    /// the tips).
    pub fn largest_bristle_angle(&self) -> f64 {
        let negative: Vec<f64> = self.theta.iter().map(|t| -t).collect();
        let (_, least) = Series::from_samples(&negative).minimum(4);
        let sampled = self.theta.iter().fold(f64::NEG_INFINITY, |a, &t| a.max(t));
        self.groups.alpha + self.groups.epsilon * sampled.max(-least)
    }

    /// Trigonometric series of theta, p, w and n, for evaluation at any tau.
    pub fn series(&self) -> [Series; 4] {
        [
            Series::from_samples(&self.theta),
            Series::from_samples(&self.p),
            Series::from_samples(&self.w),
            Series::from_samples(&self.n),
        ]
    }
}

/// The linear (first-order loaded) solution as a guess on `n` points:
/// dtheta = eta Re(Th e^{i tau}), w = eta Re(W e^{i tau}) + eta² w*_loaded.
fn linear_guess(g: &Groups, n: usize) -> Option<Unknowns> {
    let fo = loaded_first_order(g)?;
    let mean = -0.5 * (fo.n * fo.u.conj()).re;
    let tau = grid(n);
    let re = |c: crate::numerics::complex::Complex, t: f64| c.re * t.cos() - c.im * t.sin();
    Some(Unknowns {
        dtheta: tau.iter().map(|&t| g.eta * re(fo.theta, t)).collect(),
        w: tau
            .iter()
            .map(|&t| g.eta * re(fo.w, t) + g.eta * g.eta * mean)
            .collect(),
    })
}

/// Validate the groups (finite, positive, alpha below pi/2, a loaded equilibrium exists)
/// and return the loaded equilibrium's theta_e.
fn check_groups(g: &Groups) -> Result<f64, SolveError> {
    let finite = [g.alpha, g.epsilon, g.xi, g.lambda, g.gamma, g.eta];
    let names = ["alpha", "epsilon", "xi", "lambda", "gamma", "eta"];
    for (v, name) in finite.iter().zip(names) {
        if !v.is_finite() {
            return Err(ParamError::NotFinite { name, value: *v }.into());
        }
    }
    let positive = [
        ("alpha", g.alpha),
        ("epsilon", g.epsilon),
        ("xi", g.xi),
        ("lambda", g.lambda),
        ("gamma", g.gamma),
    ];
    for (name, v) in positive {
        if !(v > 0.0) {
            return Err(ParamError::OutOfRange {
                name,
                value: v,
                min: f64::MIN_POSITIVE,
                max: f64::MAX,
                unit: "",
            }
            .into());
        }
    }
    if g.alpha >= std::f64::consts::FRAC_PI_2 {
        return Err(ParamError::OutOfRange {
            name: "alpha",
            value: g.alpha,
            min: 0.0,
            max: std::f64::consts::FRAC_PI_2,
            unit: "rad",
        }
        .into());
    }
    loaded_equilibrium_groups(g.alpha, g.epsilon)
        .map(|eq| eq.theta_e)
        .ok_or_else(|| {
            SolveError::Param(ParamError::OutOfRange {
                name: "epsilon",
                value: g.epsilon,
                min: 0.0,
                max: g.alpha.sin() * (std::f64::consts::FRAC_PI_2 - g.alpha),
                unit: "",
            })
        })
}

/// Assemble the reported orbit from converged unknowns; Err if contact is lost.
fn finish(
    workspaces: &mut Workspaces,
    g: &Groups,
    theta_e: f64,
    refined: Refined,
    iterations: usize,
    contact: Contact,
) -> Result<PeriodicOrbit, SolveError> {
    let Refined { x, residual, tail } = refined;
    let n_points = x.len();
    let m = Model::new(g);
    let mut p = vec![0.0; n_points];
    workspaces.get(n_points).derivative(&x, &mut p);
    let theta: Vec<f64> = x.dtheta.iter().map(|d| theta_e + d).collect();
    let n: Vec<f64> = (0..n_points)
        .map(|i| m.local(theta[i], p[i], x.w[i]).n)
        .collect();
    let (tau_n_min, n_min) = Series::from_samples(&n).minimum(4);
    let mean_w = x.w.iter().sum::<f64>() / n_points as f64;
    if !(n_min > 0.0) && contact == Contact::Required {
        return Err(SolveError::ContactLost {
            n_min: Some(n_min),
            eta_reached: g.eta,
            singular_as_near: false,
        });
    }
    Ok(PeriodicOrbit {
        groups: *g,
        theta_e,
        tau: grid(n_points),
        theta,
        p,
        w: x.w,
        n,
        mean_w,
        n_min,
        tau_n_min,
        residual,
        iterations,
        harmonics: n_points / 2,
        spectral_tail: tail,
    })
}

/// The periodic orbit of the full model (paper, system "norm") for the groups `g`.
///
/// `guess` (for example the orbit at a neighbouring frequency in a sweep) is used as the
/// starting point, its oscillation scaled by the ratio of amplitudes; without one, the
/// loaded-equilibrium linear solution is. If Newton fails from there, eta is continued up
/// from zero. Errors: invalid groups; [`SolveError::ContactLost`] when the orbit's n falls
/// to zero or below, or the branch of orbits in contact ends before the requested eta;
/// otherwise one of the "not converged" kinds ([`SolveError::is_not_converged`]). Uses a
/// fresh [`Workspaces`]; sweeps reuse one with [`periodic_orbit_with`].
pub fn periodic_orbit(
    g: &Groups,
    guess: Option<&PeriodicOrbit>,
) -> Result<PeriodicOrbit, SolveError> {
    periodic_orbit_with(&mut Workspaces::new(), g, guess)
}

/// As [`periodic_orbit`], reusing the grids' workspaces in `workspaces`.
pub fn periodic_orbit_with(
    workspaces: &mut Workspaces,
    g: &Groups,
    guess: Option<&PeriodicOrbit>,
) -> Result<PeriodicOrbit, SolveError> {
    solve(workspaces, g, guess, Contact::Required, Effort::REFERENCE)
}

/// As [`periodic_orbit`] within a bounded effort (see [`Effort::INTERACTIVE`]): for the
/// page, where a crafted link must not keep the main thread busy for seconds.
pub fn periodic_orbit_bounded(
    g: &Groups,
    guess: Option<&PeriodicOrbit>,
    effort: Effort,
) -> Result<PeriodicOrbit, SolveError> {
    periodic_orbit_bounded_with(&mut Workspaces::new(), g, guess, effort)
}

/// As [`periodic_orbit_bounded`], reusing the grids' workspaces in `workspaces` (sweeps).
pub fn periodic_orbit_bounded_with(
    workspaces: &mut Workspaces,
    g: &Groups,
    guess: Option<&PeriodicOrbit>,
    effort: Effort,
) -> Result<PeriodicOrbit, SolveError> {
    solve(workspaces, g, guess, Contact::Required, effort)
}

/// The orbits a sweep has found at the frequencies just before the next one, from which
/// [`periodic_orbit_predicted_with`] predicts the next orbit.
#[derive(Debug, Clone, Copy)]
pub struct SweepPredictor<'a> {
    /// The orbit at the last frequency solved, f_i.
    pub last: &'a PeriodicOrbit,
    /// The orbit at the frequency before, f_(i-1), and the secant step ratio
    /// (f_(i+1) - f_i) / (f_i - f_(i-1)); `None` when there is no orbit in contact there.
    pub before: Option<(&'a PeriodicOrbit, f64)>,
    /// The orbit at f_(i-2) and the weights of the quadratic through the three orbits at
    /// f_(i+1) (Lagrange's, for the orbits at f_i, f_(i-1), f_(i-2) in that order); `None`
    /// when any of the three has no orbit in contact.
    pub earlier: Option<(&'a PeriodicOrbit, [f64; 3])>,
}

/// As [`periodic_orbit_bounded_with`] for the next frequency of a sweep, started from the
/// `predictor`'s orbits: the secant extrapolation from the orbits at f_(i-1) and f_i (their
/// oscillations divided by their eta, so that a sweep at fixed A extrapolates the shape,
/// and scaled to this eta), or the orbit at f_i alone (scaled to this eta) when there is
/// no orbit at f_(i-1) or the secant guess has the larger residual. The guess keeps the
/// resolution of the orbit at f_i (or a lower rung of the harmonic ladder where that
/// orbit's spectrum has decayed well below the effort's tail), instead of being cut to
/// [`INITIAL_HARMONICS`]: the refinement ladder only climbs from there. If Newton fails
/// from that guess, the orbit is continued from f_i in smaller frequency steps (where the
/// branch is steep), then solved from the linear solution (past a fold of the branch),
/// then by continuation in eta as for any solve. Without a predictor this is
/// [`periodic_orbit_bounded_with`] without a guess.
pub fn periodic_orbit_predicted_with(
    workspaces: &mut Workspaces,
    g: &Groups,
    predictor: Option<SweepPredictor<'_>>,
    effort: Effort,
) -> Result<PeriodicOrbit, SolveError> {
    let start = predictor.map_or(Start::Linear, Start::Predicted);
    solve_inner(workspaces, g, start, Contact::Required, effort, false)
}

/// As [`periodic_orbit`], but an orbit whose n dips to zero or below is returned too (its
/// `n_min` is then <= 0). Such an orbit is outside the model's validity; it is what the
/// time-series panel shows past contact loss and what the contact-limit search brackets.
/// Orbits far past contact loss that would need very many harmonics are still errors.
pub fn periodic_orbit_allowing_contact_loss(
    g: &Groups,
    guess: Option<&PeriodicOrbit>,
    effort: Effort,
) -> Result<PeriodicOrbit, SolveError> {
    periodic_orbit_allowing_contact_loss_with(&mut Workspaces::new(), g, guess, effort)
}

/// As [`periodic_orbit_allowing_contact_loss`], reusing the grids' workspaces in
/// `workspaces` (root searches that solve many orbits).
pub fn periodic_orbit_allowing_contact_loss_with(
    workspaces: &mut Workspaces,
    g: &Groups,
    guess: Option<&PeriodicOrbit>,
    effort: Effort,
) -> Result<PeriodicOrbit, SolveError> {
    solve(workspaces, g, guess, Contact::MayBeLost, effort)
}

/// Whether an orbit whose n dips to zero or below is an error or a result.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Contact {
    Required,
    MayBeLost,
}

/// Where Newton's method starts.
#[derive(Debug, Clone, Copy)]
enum Start<'a> {
    /// The loaded linear solution on [`INITIAL_HARMONICS`].
    Linear,
    /// A neighbouring orbit, its oscillation scaled to this eta, cut to
    /// [`INITIAL_HARMONICS`] (the guess of the `guess: Option<&PeriodicOrbit>` functions).
    Coarsened(&'a PeriodicOrbit),
    /// The next point of a sweep (see [`periodic_orbit_predicted_with`]).
    Predicted(SweepPredictor<'a>),
}

fn solve(
    workspaces: &mut Workspaces,
    g: &Groups,
    guess: Option<&PeriodicOrbit>,
    contact: Contact,
    effort: Effort,
) -> Result<PeriodicOrbit, SolveError> {
    let start = guess.map_or(Start::Linear, Start::Coarsened);
    solve_inner(workspaces, g, start, contact, effort, false)
}

/// The unknowns of an orbit with a usable eta (nonzero and finite, so that its
/// oscillation can be scaled to another eta).
fn unknowns_of(o: &PeriodicOrbit) -> Option<Unknowns> {
    (o.groups.eta != 0.0 && o.groups.eta.is_finite()).then(|| Unknowns::of_orbit(o))
}

/// The starting guess of a sweep's next point (see [`periodic_orbit_predicted_with`]).
fn predicted_guess(
    workspaces: &mut Workspaces,
    g: &Groups,
    theta_e: f64,
    predictor: SweepPredictor<'_>,
    effort: Effort,
) -> Option<Unknowns> {
    let last = unknowns_of(predictor.last)?;
    let n = 2 * start_harmonics(&last, predictor.last.spectral_tail, effort) + 1;
    let eta_last = predictor.last.groups.eta;
    let last = last.resampled(n, 1.0);
    let plain = last.scaled(g.eta / eta_last);
    let secant = predictor.before.and_then(|(before, step_ratio)| {
        let eta_before = before.groups.eta;
        let before = unknowns_of(before)?.resampled(n, 1.0);
        // x(f_(i+1)) = eta (y_i + s (y_i - y_(i-1))) with y = x / eta, on the grid of n.
        let extrapolate = |at_last: &[f64], at_before: &[f64]| -> Vec<f64> {
            at_last
                .iter()
                .zip(at_before)
                .map(|(l, b)| {
                    let (y_last, y_before) = (l / eta_last, b / eta_before);
                    g.eta * (y_last + step_ratio * (y_last - y_before))
                })
                .collect()
        };
        step_ratio.is_finite().then(|| Unknowns {
            dtheta: extrapolate(&last.dtheta, &before.dtheta),
            w: extrapolate(&last.w, &before.w),
        })
    });
    let quadratic = match (predictor.before, predictor.earlier) {
        (Some((before, _)), Some((earlier, weights))) if weights.iter().all(|w| w.is_finite()) => {
            let (eta_before, eta_earlier) = (before.groups.eta, earlier.groups.eta);
            let before = unknowns_of(before)?.resampled(n, 1.0);
            let earlier = unknowns_of(earlier)?.resampled(n, 1.0);
            let combine = |a: &[f64], b: &[f64], c: &[f64]| -> Vec<f64> {
                a.iter()
                    .zip(b)
                    .zip(c)
                    .map(|((a, b), c)| {
                        g.eta
                            * (weights[0] * a / eta_last
                                + weights[1] * b / eta_before
                                + weights[2] * c / eta_earlier)
                    })
                    .collect()
            };
            Some(Unknowns {
                dtheta: combine(&last.dtheta, &before.dtheta, &earlier.dtheta),
                w: combine(&last.w, &before.w, &earlier.w),
            })
        }
        _ => None,
    };
    // The guess with the smallest residual (a guess outside the model's domain has none).
    let m = Model::new(g);
    let ws = workspaces.get(n);
    let mut best = (ws.evaluate(&m, theta_e, &plain, false), plain);
    for candidate in [secant, quadratic].into_iter().flatten() {
        let r = ws.evaluate(&m, theta_e, &candidate, false);
        if let Some(r) = r {
            if best.0.is_none_or(|b| r < b) {
                best = (Some(r), candidate);
            }
        }
    }
    Some(best.1)
}

/// Smallest step of [`continue_in_frequency`], as a fraction of the sweep's frequency
/// step: 1/16 of a step of a 256-point sweep over 1-60 Hz is 0.014 Hz.
const MIN_FREQUENCY_SUBSTEP: f64 = 1.0 / 16.0;

/// The groups a fraction `s` of the way from `from` to `to` in log frequency, for the same
/// bot: xi, lambda, gamma and eta are powers of the frequency (eta constant or, at fixed
/// A, as its square), so interpolating their logarithms linearly is exact. `None` when
/// `from` and `to` are not the same bot (alpha, epsilon) or a group changes sign.
fn groups_between(from: &Groups, to: &Groups, s: f64) -> Option<Groups> {
    let same_bot = from.alpha == to.alpha
        && from.epsilon == to.epsilon
        && from.friction_limit == to.friction_limit;
    let between = |a: f64, b: f64| -> Option<f64> {
        let ratio = b / a;
        (ratio > 0.0 && ratio.is_finite()).then(|| a * ratio.powf(s))
    };
    same_bot.then_some(())?;
    Some(Groups {
        alpha: to.alpha,
        epsilon: to.epsilon,
        xi: between(from.xi, to.xi)?,
        lambda: between(from.lambda, to.lambda)?,
        gamma: between(from.gamma, to.gamma)?,
        eta: between(from.eta, to.eta)?,
        friction_limit: to.friction_limit,
    })
}

/// Natural-parameter continuation in frequency from the orbit `last` (at the previous
/// frequency of a sweep) to the groups `g`, halving the step on failure down to
/// [`MIN_FREQUENCY_SUBSTEP`] of the way: for a sweep's step that is too large where the
/// branch is steep (a weakly damped resonance). `None` when it does not get there within
/// the effort's Newton iterations.
fn continue_in_frequency(
    workspaces: &mut Workspaces,
    last: &PeriodicOrbit,
    g: &Groups,
    theta_e: f64,
    iterations: &mut usize,
    effort: Effort,
) -> Option<Refined> {
    let mut x = unknowns_of(last)?;
    let mut eta_reached = last.groups.eta;
    let (mut reached, mut step) = (0.0_f64, 0.5_f64);
    while *iterations <= effort.max_iterations {
        let s = (reached + step).min(1.0);
        let gs = groups_between(&last.groups, g, s)?;
        let guess = x.scaled(gs.eta / eta_reached);
        match solve_refined(workspaces, &gs, theta_e, guess, iterations, effort) {
            Ok(refined) if s >= 1.0 => return Some(refined),
            Ok(refined) => {
                (x, eta_reached, reached) = (refined.x, gs.eta, s);
            }
            Err(SolveError::ContactLost { .. }) => return None,
            Err(_) => {
                step *= 0.5;
                if step < MIN_FREQUENCY_SUBSTEP {
                    return None;
                }
            }
        }
    }
    None
}

/// Newton iterations a failed solve reports having spent (0 where it does not say).
fn iterations_of(result: &Result<PeriodicOrbit, SolveError>) -> usize {
    match result {
        Ok(o) => o.iterations,
        Err(
            SolveError::NotConverged { iterations, .. }
            | SolveError::IterationBudgetExhausted { iterations, .. }
            | SolveError::ContinuationStalled { iterations, .. }
            | SolveError::HarmonicsExhausted { iterations, .. }
            | SolveError::WorkBudgetExhausted { iterations, .. },
        ) => *iterations,
        Err(_) => 0,
    }
}

/// Newton from the start (or the linear solution), then continuation in eta, then the
/// orbit the bot settles into from rest ([`settling::settle`]), then (for efforts that
/// allow it, and not already `mirrored`) the half-period mirror.
fn solve_inner(
    workspaces: &mut Workspaces,
    g: &Groups,
    start: Start<'_>,
    contact: Contact,
    effort: Effort,
    mirrored: bool,
) -> Result<PeriodicOrbit, SolveError> {
    let stage = match contact {
        Contact::Required => Stage::Collocation,
        Contact::MayBeLost => Stage::CollocationAllowingContactLoss,
    };
    timed(stage, || {
        solve_untimed(workspaces, g, start, contact, effort, mirrored)
    })
}

/// [`solve_inner`] without its cost measured.
fn solve_untimed(
    workspaces: &mut Workspaces,
    g: &Groups,
    start: Start<'_>,
    contact: Contact,
    effort: Effort,
    mirrored: bool,
) -> Result<PeriodicOrbit, SolveError> {
    let theta_e = check_groups(g)?;
    if !mirrored {
        workspaces.begin_solve();
    }
    let mut iterations = 0;
    let start_kind = start;
    let guess = match start {
        Start::Linear => None,
        // Start coarse: Newton iterations at the guess's full resolution are costly, and
        // the refinement loop returns to it in one or two iterations per level.
        Start::Coarsened(o) => {
            unknowns_of(o).map(|x| x.resampled(2 * INITIAL_HARMONICS + 1, g.eta / o.groups.eta))
        }
        Start::Predicted(predictor) => predicted_guess(workspaces, g, theta_e, predictor, effort),
    };
    let start = guess.or_else(|| linear_guess(g, 2 * INITIAL_HARMONICS + 1));
    if let Some(x) = start {
        if let Ok(refined) = solve_refined(workspaces, g, theta_e, x, &mut iterations, effort) {
            return finish(workspaces, g, theta_e, refined, iterations, contact);
        }
    }
    if let Start::Predicted(SweepPredictor { last, .. }) = start_kind {
        // Too far along a steep branch for one step: continue from the last orbit in
        // smaller steps of frequency.
        if let Some(refined) =
            continue_in_frequency(workspaces, last, g, theta_e, &mut iterations, effort)
        {
            return finish(workspaces, g, theta_e, refined, iterations, contact);
        }
        // Past a fold of the branch the sweep followed there is no orbit near the
        // prediction; a fresh solve starts from the linear solution, which can lie in the
        // basin of another branch.
        if let Some(x) = linear_guess(g, 2 * INITIAL_HARMONICS + 1) {
            if let Ok(refined) = solve_refined(workspaces, g, theta_e, x, &mut iterations, effort) {
                return finish(workspaces, g, theta_e, refined, iterations, contact);
            }
        }
    }
    let mut direct = continue_in_eta(workspaces, g, theta_e, iterations, contact, effort);
    // An orbit finer than the grid allows is no better resolved from another path.
    // Nor is one whose solve has spent its LU work.
    let unresolved = matches!(
        direct,
        Err(SolveError::HarmonicsExhausted { .. } | SolveError::WorkBudgetExhausted { .. })
    );
    if matches!(direct, Err(ref e) if e.is_not_converged()) && g.eta != 0.0 && !unresolved {
        // Past a fold of the branch in eta: the orbit the bot settles into from rest.
        let mut iterations = iterations_of(&direct);
        if let Some(refined) = settling::settle(workspaces, g, theta_e, &mut iterations, effort) {
            direct = finish(workspaces, g, theta_e, refined, iterations, contact);
        }
    }
    match direct {
        Err(ref e)
            if e.is_not_converged()
                && g.eta != 0.0
                && !mirrored
                && !unresolved
                && effort.use_symmetry =>
        {
            mirror(workspaces, g, theta_e, contact, effort).unwrap_or(direct)
        }
        other => other,
    }
}
