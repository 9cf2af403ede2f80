//! Largest shaking amplitude that keeps contact: the root of n_min(eta) = 0 on the full model's orbits.
//!
//! n_min(0) = 1 and n_min falls as the shaker shakes harder; the first eta where it reaches
//! zero is where the bot starts to hop. The loaded linearisation gives a first estimate,
//! n = 1 + eta Re(N e^{i tau}) so n_min = 1 - eta |N| and eta_lin = 1 / |N|; the full model's
//! root is bracketed from there and refined by the Illinois variant of regula falsi
//! (bisection where the upper end has no orbit).

use crate::error::SolveError;
use crate::model::groups::Groups;
use crate::model::loaded::loaded_first_order;
use crate::model::params::ETA;
use crate::orbit::collocation::{
    periodic_orbit_allowing_contact_loss_with, Effort, PeriodicOrbit, Workspaces,
};
use serde::Serialize;

/// Relative width of the final bracket on eta, for the CLI-grade answer.
pub const ETA_TOLERANCE: f64 = 1e-6;
/// A coarser bracket for the page's curve: 0.1% is far below what a plot can show.
pub const DISPLAY_TOLERANCE: f64 = 1e-3;
const MAX_EVALUATIONS: usize = 40;

/// Contact limit at one frequency.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ContactLimit {
    /// The eta where n_min reaches zero (midpoint of the final bracket, whose relative
    /// width is the requested tolerance); None if contact holds up to eta = 5.
    pub eta_max: Option<f64>,
    /// The loaded linearisation's estimate 1 / |N| (infinite if N = 0).
    pub eta_linear: f64,
    /// Orbits solved.
    pub evaluations: usize,
}

/// eta_lin = 1 / |N| from the loaded first-order solution (see module docs).
pub fn linear_contact_limit(g: &Groups) -> Option<f64> {
    let fo = loaded_first_order(g)?;
    let amp = fo.n.norm();
    Some(if amp > 0.0 { 1.0 / amp } else { f64::INFINITY })
}

/// The full model's contact limit at the frequency of `g` (its eta is ignored), bracketed
/// to `tolerance` relative ([`ETA_TOLERANCE`] or [`DISPLAY_TOLERANCE`]). Errors:
/// [`SolveError::NoStartingGuess`] without a loaded equilibrium (no linear estimate to
/// start from); [`SolveError::ContactLimitNotBracketed`] when contact still holds after
/// the budget of orbit solves. The orbits share one [`Workspaces`].
pub fn contact_limit(g: &Groups, tolerance: f64) -> Result<ContactLimit, SolveError> {
    let eta_linear = linear_contact_limit(g).ok_or(SolveError::NoStartingGuess {
        alpha: g.alpha,
        epsilon: g.epsilon,
    })?;
    let mut workspaces = Workspaces::new();
    let mut evaluations = 0;
    let mut guess: Option<PeriodicOrbit> = None;
    // lo: in contact (n > 0); hi: contact lost (n <= 0, or no orbit: None).
    let mut lo = (0.0_f64, 1.0_f64);
    let mut hi: Option<(f64, Option<f64>)> = None;
    let mut eta = (0.9 * eta_linear).min(ETA.max);
    while hi.is_none() {
        match n_min_at(&mut workspaces, g, eta, &mut guess, &mut evaluations) {
            Some(n) if n > 0.0 => {
                lo = (eta, n);
                if eta >= ETA.max {
                    return Ok(ContactLimit {
                        eta_max: None,
                        eta_linear,
                        evaluations,
                    });
                }
                eta = (eta * 1.25).min(ETA.max);
            }
            other => hi = Some((eta, other)),
        }
        if evaluations > MAX_EVALUATIONS {
            break;
        }
    }
    let Some(mut hi) = hi else {
        return Err(SolveError::ContactLimitNotBracketed {
            eta_in_contact: lo.0,
            evaluations,
        });
    };
    // Illinois: halve the retained end's value when the same end is kept twice.
    let mut side = 0i8;
    let (mut lo_n, mut hi_n) = (lo.1, hi.1);
    while hi.0 - lo.0 > tolerance * hi.0 && evaluations < MAX_EVALUATIONS {
        let mid = match hi_n {
            Some(hn) if hn < 0.0 && lo_n > 0.0 => {
                let x = lo.0 + (hi.0 - lo.0) * lo_n / (lo_n - hn);
                // keep strictly inside the bracket
                x.clamp(lo.0 + 0.01 * (hi.0 - lo.0), hi.0 - 0.01 * (hi.0 - lo.0))
            }
            _ => 0.5 * (lo.0 + hi.0),
        };
        match n_min_at(&mut workspaces, g, mid, &mut guess, &mut evaluations) {
            Some(n) if n > 0.0 => {
                lo = (mid, n);
                lo_n = n;
                if side == 1 {
                    hi_n = hi_n.map(|v| 0.5 * v);
                }
                side = 1;
            }
            other => {
                hi = (mid, other);
                hi_n = other;
                if side == -1 {
                    lo_n *= 0.5;
                }
                side = -1;
            }
        }
    }
    Ok(ContactLimit {
        eta_max: Some(0.5 * (lo.0 + hi.0)),
        eta_linear,
        evaluations,
    })
}

/// n_min of the orbit at `eta` (None if no orbit is found); keeps in-contact orbits as the
/// next guess.
fn n_min_at(
    workspaces: &mut Workspaces,
    g: &Groups,
    eta: f64,
    guess: &mut Option<PeriodicOrbit>,
    evaluations: &mut usize,
) -> Option<f64> {
    *evaluations += 1;
    match periodic_orbit_allowing_contact_loss_with(
        workspaces,
        &g.with_eta(eta),
        guess.as_ref(),
        Effort::CONTACT_SEARCH,
    ) {
        Ok(o) => {
            let n = o.n_min;
            if n > 0.0 {
                *guess = Some(o);
            }
            Some(n)
        }
        Err(_) => None,
    }
}
