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
use serde::Serialize;

mod continuation;
mod newton;
mod refinement;
mod workspace;

#[cfg(test)]
mod tests;

pub use crate::orbit::effort::{Effort, INTERACTIVE_TAIL_TOLERANCE, MAX_HARMONICS, TAIL_TOLERANCE};
pub use workspace::Workspaces;

use continuation::{continue_in_eta, mirror};
use refinement::{solve_refined, Refined};
use workspace::Unknowns;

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

fn solve(
    workspaces: &mut Workspaces,
    g: &Groups,
    guess: Option<&PeriodicOrbit>,
    contact: Contact,
    effort: Effort,
) -> Result<PeriodicOrbit, SolveError> {
    solve_inner(workspaces, g, guess, contact, effort, false)
}

/// Newton from the guess (or the linear solution), then continuation in eta, then (for
/// efforts that allow it, and not already `mirrored`) the half-period mirror.
fn solve_inner(
    workspaces: &mut Workspaces,
    g: &Groups,
    guess: Option<&PeriodicOrbit>,
    contact: Contact,
    effort: Effort,
    mirrored: bool,
) -> Result<PeriodicOrbit, SolveError> {
    let theta_e = check_groups(g)?;
    let mut iterations = 0;
    let start = guess
        .filter(|o| o.groups.eta != 0.0 && o.groups.eta.is_finite())
        .map(|o| {
            let x = Unknowns {
                dtheta: o.theta.iter().map(|t| t - o.theta_e).collect(),
                w: o.w.clone(),
            };
            // Start coarse: Newton iterations at the guess's full resolution are costly, and
            // the refinement loop returns to it in one or two iterations per level.
            x.resampled(2 * INITIAL_HARMONICS + 1, g.eta / o.groups.eta)
        })
        .or_else(|| linear_guess(g, 2 * INITIAL_HARMONICS + 1));
    if let Some(x) = start {
        if let Ok(refined) = solve_refined(workspaces, g, theta_e, x, &mut iterations, effort) {
            return finish(workspaces, g, theta_e, refined, iterations, contact);
        }
    }
    let direct = continue_in_eta(workspaces, g, theta_e, iterations, contact, effort);
    match direct {
        Err(ref e) if e.is_not_converged() && g.eta != 0.0 && !mirrored && effort.use_symmetry => {
            mirror(workspaces, g, theta_e, contact, effort).unwrap_or(direct)
        }
        other => other,
    }
}
